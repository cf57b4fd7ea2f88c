/* failalloc: an LD_PRELOAD library that makes allocations fail, so that every way a run
 * can run out of memory is met on purpose (tests/oom_sweep.sh). VMFLOW_FAIL_ALLOC=N fails
 * the N-th call of malloc, calloc or realloc (counted from 1) from the moment the command
 * line calls vm_run_create (the run: its tissue or state file, folder, plugins, steps,
 * observers, checkpoints, end; the pipeline's parsing before it is not counted), and no
 * other; N+ fails it and every one after it (memory gone for good). VMFLOW_FAIL_PARSE=1
 * counts the pipeline's parsing instead, and only it: the calls made from the moment the
 * command line calls vm_pipeline_load (the YAML, --set, the schemas, the plugins' tables,
 * the validation) to its return, and none of the run's. VMFLOW_ALLOC_COUNT=FILE
 * writes the number of calls counted, and of call sites met, into FILE at exit;
 * VMFLOW_ALLOC_LIVE=FILE the number of the counted allocations never freed (a leak of the
 * code under test, whatever failed), or -1 if there were too many to follow.
 * VMFLOW_FAIL_SITE=K fails the first call made from the K-th call site the run meets, and
 * no other: a sweep over K fails each site once, however rarely it allocates (one every
 * N-th call misses an allocation made once, a list grown at its 65th T1). A site is the
 * stack's return addresses above the allocator, SITE_DEPTH of them (a strdup's is its
 * caller's, not libc's). glibc routes its own allocations
 * (strdup, fopen, getline) through these symbols; the memory comes from __libc_malloc and
 * friends (free() is wrapped only to follow VMFLOW_ALLOC_LIVE's blocks). Allocations
 * inside dlopen and dlclose are neither counted nor failed: there the constructors of other people's libraries run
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
extern void __libc_free(void *p);

static long calls, fail_at = -1, fail_site = -1, sites;
static int fail_after, ready, loading, trace, in_site, count_sites, parse_only;
static int track, track_lost; /* VMFLOW_ALLOC_LIVE: blocks followed; too many of them */

/* the sites met, by a hash of their return addresses: open addressing, no allocation */
enum { SITE_DEPTH = 2, NSLOT = 1 << 14 };
static unsigned long long seen[NSLOT];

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
	track = getenv("VMFLOW_ALLOC_LIVE") != NULL;
	void *warm[2];
	backtrace(warm, 2); /* loads what it needs now, traced or not: the same count */
	/* sites from here on: backtrace is warm, and so allocates nothing (new_site_fails) */
	count_sites = getenv("VMFLOW_ALLOC_COUNT") != NULL;
	s = getenv("VMFLOW_FAIL_SITE");
	if (s && *s)
		fail_site = strtol(s, NULL, 10);
}

/* 1 if this call is the first of a call site not met before, and that site the fail_site-th
 * (sites are counted whenever VMFLOW_ALLOC_COUNT or VMFLOW_FAIL_SITE asks) */
static int new_site_fails(void *ra)
{
	void *f[SITE_DEPTH + 8];
	in_site = 1; /* backtrace is warm (setup) and allocates nothing; never recurse */
	int n = backtrace(f, SITE_DEPTH + 8), i = 0;
	in_site = 0;
	while (i < n && f[i] != ra) /* this library's own frames, however inlined */
		i++;
	if (i == n)
		i = 0;
	unsigned long long h = 1469598103934665603ull;
	for (int e = i + SITE_DEPTH; i < n && i < e; i++)
		h = (h ^ (unsigned long long)(size_t)f[i]) * 1099511628211ull;
	h |= 1; /* 0 is an empty slot */
	unsigned k = (unsigned)(h >> 17) & (NSLOT - 1);
	while (seen[k] && seen[k] != h)
		k = (k + 1) & (NSLOT - 1);
	if (seen[k] || sites >= NSLOT / 2)
		return 0;
	seen[k] = h;
	return ++sites == fail_site;
}

/* VMFLOW_ALLOC_LIVE: the counted allocations not yet freed, by address (open addressing,
 * TOMB for a freed slot; no allocation of its own) */
enum { NLIVE = 1 << 16 };
#define TOMB ((void *)1)
static void *live[NLIVE];
static long nlive, nused;

static size_t live_slot(void *p)
{
	return (size_t)(((unsigned long long)(size_t)p >> 4) * 11400714819323198485ull >> 48) &
	       (NLIVE - 1);
}

static void live_add(void *p)
{
	if (!p)
		return;
	if (nused >= NLIVE / 2) {
		track_lost = 1;
		return;
	}
	size_t k = live_slot(p);
	while (live[k] && live[k] != TOMB)
		k = (k + 1) & (NLIVE - 1);
	if (!live[k])
		nused++;
	live[k] = p;
	nlive++;
}

static void live_drop(void *p)
{
	if (!p || !nlive)
		return;
	for (size_t k = live_slot(p); live[k]; k = (k + 1) & (NLIVE - 1))
		if (live[k] == p) {
			live[k] = TOMB;
			nlive--;
			return;
		}
}

/* a counted call that succeeded: its block is followed until freed */
static void *counted(void *p)
{
	if (track && ready && !loading && !in_site)
		live_add(p);
	return p;
}

/* 1 if this call is to fail */
static int fails(void *ra)
{
	if (!ready || loading || in_site)
		return 0;
	calls++;
	if ((fail_site > 0 || count_sites) && new_site_fails(ra)) {
		if (trace) {
			void *f[24];
			backtrace_symbols_fd(f, backtrace(f, 24), 2);
		}
		errno = ENOMEM;
		return 1;
	}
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
	return fails(__builtin_return_address(0)) ? NULL : counted(__libc_malloc(n));
}

void *calloc(size_t k, size_t n)
{
	return fails(__builtin_return_address(0)) ? NULL : counted(__libc_calloc(k, n));
}

void *realloc(void *p, size_t n)
{
	if (fails(__builtin_return_address(0)))
		return NULL;
	void *q = __libc_realloc(p, n);
	if (q || !n) /* p is gone: moved, or freed by a realloc to 0 */
		live_drop(p);
	return counted(q);
}

void free(void *p)
{
	live_drop(p);
	__libc_free(p);
}

/* the run starts: counting starts (the CLI calls it through its PLT: this one), unless
 * only the parsing is counted */
struct vm_run;
int vm_run_create(struct vm_run **out, void *pl, const void *o, void *d)
{
	static int (*real)(struct vm_run **, void *, const void *, void *);
	if (!real)
		real = (int (*)(struct vm_run **, void *, const void *, void *))dlsym(
			RTLD_NEXT, "vm_run_create");
	if (!ready && !getenv("VMFLOW_FAIL_PARSE"))
		setup();
	return real(out, pl, o, d);
}

/* VMFLOW_FAIL_PARSE: the pipeline's parsing is counted, from here to its return (a second
 * load, none in vmflow run, would be counted on from there) */
struct vm_pipeline;
struct vm_pipeline *vm_pipeline_load(const char *file, const char *const *sets, int nsets,
				     void *reg, void *d)
{
	static struct vm_pipeline *(*real)(const char *, const char *const *, int, void *, void *);
	if (!real)
		real = (struct vm_pipeline * (*)(const char *, const char *const *, int, void *,
						 void *))dlsym(RTLD_NEXT, "vm_pipeline_load");
	int parse = getenv("VMFLOW_FAIL_PARSE") != NULL;
	if (parse) {
		if (!parse_only)
			setup();
		parse_only = ready = 1;
	}
	struct vm_pipeline *pl = real(file, sets, nsets, reg, d);
	if (parse)
		ready = 0; /* the run's allocations are not counted */
	return pl;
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

static void report_live(void)
{
	const char *path = getenv("VMFLOW_ALLOC_LIVE");
	if (!path)
		return;
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (fd < 0)
		return;
	char buf[32];
	int k = snprintf(buf, sizeof buf, "%ld\n", track_lost ? -1L : nlive);
	if (write(fd, buf, k) != k)
		(void)0;
	close(fd);
}

__attribute__((destructor)) static void report(void)
{
	report_live();
	const char *path = getenv("VMFLOW_ALLOC_COUNT");
	if (!path)
		return;
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (fd < 0)
		return;
	char buf[48];
	int k = snprintf(buf, sizeof buf, "%ld %ld\n", calls, sites);
	if (write(fd, buf, k) != k)
		(void)0;
	close(fd);
}
