/* A run's summary: the scalars and strings plugins and the core report (host->summary),
 * kept as JSON values under their keys in the order of first report, written to
 * DIR/summary.json at the end and carried by checkpoints.
 *
 * A value not measured is reported as a non-finite number (written null) and its reason
 * as text under KEY_reason (VM_SUMMARY_REASON); a number measured later for KEY drops
 * KEY_reason, so a reason stands beside a null and nowhere else. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "run/run.h"

/* the slot of key, appended if new; -1 out of memory */
static int slot(vm_summary *s, const char *key)
{
	for (int i = 0; i < s->n; i++)
		if (!strcmp(s->keys[i], key))
			return i;
	char **k = realloc(s->keys, (s->n + 1) * sizeof(char *));
	if (k)
		s->keys = k;
	char **v = k ? realloc(s->vals, (s->n + 1) * sizeof(char *)) : NULL;
	if (v)
		s->vals = v;
	double *x = v ? realloc(s->num, (s->n + 1) * sizeof(double)) : NULL;
	if (x)
		s->num = x;
	char *name = x ? strdup(key) : NULL;
	if (!name) {
		s->lost = 1;
		return -1;
	}
	s->keys[s->n] = name;
	s->vals[s->n] = NULL;
	s->num[s->n] = 0;
	return s->n++;
}

void vm_summary_put(vm_summary *s, const char *key, const char *json)
{
	int i = slot(s, key);
	if (i < 0)
		return;
	char *v = strdup(json);
	if (!v) {
		s->lost = 1;
		return;
	}
	free(s->vals[i]);
	s->vals[i] = v;
}

/* kept as a number and written out when asked for: plugins report counters every step
 * (a profiled factor, its timings), and formatting 17 digits costs more than the count */
/* Remove key (if there). */
static void drop(vm_summary *s, const char *key)
{
	for (int i = 0; i < s->n; i++)
		if (!strcmp(s->keys[i], key)) {
			free(s->keys[i]);
			free(s->vals[i]);
			memmove(s->keys + i, s->keys + i + 1, (s->n - i - 1) * sizeof(char *));
			memmove(s->vals + i, s->vals + i + 1, (s->n - i - 1) * sizeof(char *));
			memmove(s->num + i, s->num + i + 1, (s->n - i - 1) * sizeof(double));
			s->n--;
			return;
		}
}

void vm_summary_put_num(vm_summary *s, const char *key, double value)
{
	int i = slot(s, key);
	if (i < 0)
		return;
	free(s->vals[i]);
	s->vals[i] = NULL;
	s->num[i] = value;
	size_t k = strlen(key);
	if (isfinite(value) && k + sizeof VM_SUMMARY_REASON <= 256) {
		char why[256];
		snprintf(why, sizeof why, "%s" VM_SUMMARY_REASON, key);
		drop(s, why);
	}
}

void vm_summary_put_null(vm_summary *s, const char *key, const char *reason)
{
	char why[256];
	vm_summary_put_num(s, key, NAN);
	snprintf(why, sizeof why, "%s" VM_SUMMARY_REASON, key);
	vm_summary_put_text(s, why, reason);
}

const char *vm_summary_val(const vm_summary *s, int i, char buf[64])
{
	if (s->vals[i])
		return s->vals[i];
	if (isfinite(s->num[i])) /* round-trip digits; JSON has no NaN: null */
		snprintf(buf, 64, "%.17g", s->num[i]);
	else
		snprintf(buf, 64, "null");
	return buf;
}

void vm_summary_put_text(vm_summary *s, const char *key, const char *value)
{
	char buf[1024];
	size_t k = 0;
	buf[k++] = '"';
	for (const char *p = value; *p && k < sizeof buf - 4; p++) {
		if (*p == '"' || *p == '\\')
			buf[k++] = '\\';
		buf[k++] = (unsigned char)*p < 32 ? ' ' : *p;
	}
	buf[k++] = '"';
	buf[k] = 0;
	vm_summary_put(s, key, buf);
}

double vm_summary_num(const vm_summary *s, const char *key)
{
	for (int i = 0; i < s->n; i++)
		if (!strcmp(s->keys[i], key)) /* as its digits would read back; null as 0 */
			return s->vals[i] ? atof(s->vals[i]) : isfinite(s->num[i]) ? s->num[i] : 0;
	return NAN;
}

void vm_summary_write(const vm_summary *s, FILE *f)
{
	fputs("{\"vmflow_summary\": 1", f);
	char buf[64];
	for (int i = 0; i < s->n; i++)
		fprintf(f, ",\n \"%s\": %s", s->keys[i], vm_summary_val(s, i, buf));
	fputs("}\n", f);
}

void vm_summary_free(vm_summary *s)
{
	for (int i = 0; i < s->n; i++) {
		free(s->keys[i]);
		free(s->vals[i]);
	}
	free(s->keys);
	free(s->vals);
	free(s->num);
	memset(s, 0, sizeof *s);
}
