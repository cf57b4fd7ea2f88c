/* Diagnostics: every error of an input collected, each message once, then printed
 * together (base/base.h). The messages of a run's whole life go through here: the config
 * file's, a state file's, the run folder's and the plugins'. */
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/base.h"

/* A message's hash for the table of those seen (0 marks an empty slot). */
static uint64_t text_hash(const char *s)
{
	uint64_t h = vm_hash64(s, strlen(s), VM_HASH64_INIT);
	return h ? h : 1;
}

/* 1 if d holds msg already (a repeat); otherwise msg is recorded as message d->n, the one
 * about to be added. The table keeps each message's hash and index (open addressing). */
static int diag_seen(vm_diag *d, const char *msg)
{
	uint64_t h = text_hash(msg);
	if (2 * (d->n + 1) > d->seen_cap) { /* grow, keep the load below one half */
		int cap = d->seen_cap ? 2 * d->seen_cap : 64;
		uint64_t *t = calloc(cap, sizeof *t);
		int *ix = calloc(cap, sizeof *ix);
		if (!t || !ix) {
			free(t);
			free(ix);
			return 0;
		}
		for (int i = 0; i < d->seen_cap; i++)
			for (uint64_t k = d->seen[i], j = k % cap; k; j = (j + 1) % cap)
				if (!t[j]) {
					t[j] = k;
					ix[j] = d->seen_at[i];
					break;
				}
		free(d->seen);
		free(d->seen_at);
		d->seen = t;
		d->seen_at = ix;
		d->seen_cap = cap;
	}
	for (uint64_t j = h % d->seen_cap;; j = (j + 1) % d->seen_cap) {
		if (!d->seen[j]) {
			d->seen[j] = h;
			d->seen_at[j] = d->n;
			return 0;
		}
		if (d->seen[j] == h && d->seen_at[j] < d->n && !strcmp(d->msg[d->seen_at[j]], msg))
			return 1;
	}
}

/* what stands for a message that could not be kept for want of memory: it still counts
 * (a caller's "no errors since" is d->n unchanged), and is never freed */
static char lost[] = "error: a message was lost: out of memory";
static char *lost_list[1] = {lost}; /* the list of a diag that never had room for one */

/* vm_diag_add's message, formatted. A slot is kept spare, so that a message met out of
 * memory is still counted: one that cannot be copied is `lost`; once even the spare slot
 * is taken, the last message is replaced by `lost`. */
static void vm_diag_put(vm_diag *d, const char *buf)
{
	if (diag_seen(d, buf))
		return;
	if (d->echo && d->n < VM_DIAG_PRINT)
		fprintf(d->echo, "%s%s\n", d->echo_clear ? "\r\033[K" : "", buf);
	if (d->n + 1 >= d->cap) {
		int own = d->msg != lost_list, cap = own && d->cap ? 2 * d->cap : 8;
		char **m = realloc(own ? d->msg : NULL, cap * sizeof(char *));
		if (m) {
			if (!own)
				m[0] = lost;
			d->msg = m;
			d->cap = cap;
		}
	}
	if (!d->cap) {
		d->msg = lost_list;
		d->cap = d->n = 1;
		return;
	}
	if (d->n == d->cap) {
		if (d->msg[d->n - 1] != lost)
			free(d->msg[d->n - 1]);
		d->msg[d->n - 1] = lost;
		return;
	}
	char *s = strdup(buf);
	d->msg[d->n++] = s ? s : lost;
}

void vm_diag_add(vm_diag *d, const char *fmt, ...)
{
	/* a message longer than the buffer is made whole on the heap (the watchdog's, with a
	 * state file's name and the replay's verdict, can pass 2 kB): none is cut */
	char small[2048], *buf = small;
	va_list ap, aq;
	va_start(ap, fmt);
	va_copy(aq, ap);
	int n = vsnprintf(small, sizeof small, fmt, ap);
	va_end(ap);
	if (n >= (int)sizeof small && (buf = malloc((size_t)n + 1)))
		vsnprintf(buf, (size_t)n + 1, fmt, aq);
	else
		buf = small;
	va_end(aq);
	vm_diag_put(d, buf);
	if (buf != small)
		free(buf);
}

int vm_diag_full(const vm_diag *d)
{
	return d->n >= VM_DIAG_PRINT;
}

void vm_diag_print(const vm_diag *d, FILE *f)
{
	int k = d->n < VM_DIAG_PRINT ? d->n : VM_DIAG_PRINT;
	for (int i = 0; i < k; i++)
		fprintf(f, "%s\n", d->msg[i]);
	if (d->n > k)
		fprintf(f, "... and %d more message%s (only the first %d are shown)\n", d->n - k,
			d->n - k == 1 ? "" : "s", k);
}

void vm_diag_free(vm_diag *d)
{
	for (int i = 0; i < d->n; i++)
		if (d->msg[i] != lost)
			free(d->msg[i]);
	if (d->msg != lost_list)
		free(d->msg);
	free(d->seen);
	free(d->seen_at);
	d->msg = NULL;
	d->seen = NULL;
	d->seen_at = NULL;
	d->n = d->cap = d->seen_cap = 0;
}
