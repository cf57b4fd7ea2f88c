/* failalloc: an LD_PRELOAD library that makes allocations fail, so that every way a run
 * can run out of memory is met on purpose (tests/oom_sweep.sh). VMFLOW_FAIL_ALLOC=N fails
 * the N-th call of malloc, calloc or realloc (counted from 1) from the moment the command
 * line calls vm_run_create (the run: its tissue or state file, folder, plugins, steps,
 * observers, checkpoints, end; the pipeline's parsing before it is not counted), and no
 * other; N+ fails it and every one after it (memory gone for good). VMFLOW_ALLOC_COUNT=FILE
 * writes the number of calls counted into FILE at exit. glibc routes its own allocations
 * (strdup, fopen, getline) through these symbols; the memory comes from __libc_malloc and
 * friends, so free() needs no wrapper. Allocations inside dlopen and dlclose are neither
 * counted nor failed: there the constructors of other people's libraries run
 * (libgfortran, under CHOLMOD's BLAS, aborts the process when its own start-up is out of
 * memory), which no code of vmflow can answer for. Test only, never installed. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>
#include <dlfcn.h>
#include <execinfo.h>
#include <fcntl.h>

extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t k, size_t n);
extern void *__libc_realloc(void *p, size_t n);

static long calls, fail_at = -1;
static int fail_after, ready, loading, trace;

static void setup(void)
{
	ready = 1;
	const char *s = getenv("VMFLOW_FAIL_ALLOC");
	if (s && *s) {
		char *e;
		fail_at = strtol(s, &e, 10);
		fail_after = *e == '+';
	}
	/* VMFLOW_FAIL_TRACE=1: the failing call's stack on stderr (to find who made it) */
	trace = getenv("VMFLOW_FAIL_TRACE") != NULL;
	void *warm[2];
	backtrace(warm, 2); /* loads what it needs now, traced or not: the same count */
}

/* 1 if this call is to fail */
static int fails(void)
{
	if (!ready || loading)
		return 0;
	calls++;
	if (fail_at > 0 && (calls == fail_at || (fail_after && calls > fail_at))) {
		if (trace && calls == fail_at) {
			void *f[24];
			backtrace_symbols_fd(f, backtrace(f, 24), 2);
		}
		errno = ENOMEM;
		return 1;
	}
	return 0;
}

void *malloc(size_t n)
{
	return fails() ? NULL : __libc_malloc(n);
}

void *calloc(size_t k, size_t n)
{
	return fails() ? NULL : __libc_calloc(k, n);
}

void *realloc(void *p, size_t n)
{
	return fails() ? NULL : __libc_realloc(p, n);
}

/* the run starts: counting starts (the CLI calls it through its PLT: this one) */
struct vm_run;
int vm_run_create(struct vm_run **out, void *pl, const void *o, void *d)
{
	static int (*real)(struct vm_run **, void *, const void *, void *);
	if (!real)
		real = (int (*)(struct vm_run **, void *, const void *, void *))dlsym(
			RTLD_NEXT, "vm_run_create");
	if (!ready)
		setup();
	return real(out, pl, o, d);
}

void *dlopen(const char *file, int mode)
{
	static void *(*real)(const char *, int);
	if (!real)
		real = (void *(*)(const char *, int))dlsym(RTLD_NEXT, "dlopen");
	loading++;
	void *h = real(file, mode);
	loading--;
	return h;
}

int dlclose(void *h)
{
	static int (*real)(void *);
	if (!real)
		real = (int (*)(void *))dlsym(RTLD_NEXT, "dlclose");
	loading++;
	int rc = real(h);
	loading--;
	return rc;
}

__attribute__((destructor)) static void report(void)
{
	const char *path = getenv("VMFLOW_ALLOC_COUNT");
	if (!path)
		return;
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (fd < 0)
		return;
	char buf[32];
	int k = snprintf(buf, sizeof buf, "%ld\n", calls);
	if (write(fd, buf, k) != k)
		(void)0;
	close(fd);
}
