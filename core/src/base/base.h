/* The core's layers, and what each offers the ones above it. Every folder of core/src has
 * one header of what it offers; a file includes its own layer's header (which brings the
 * layers below) and never one of a layer above:
 *
 *   base/    codes, clock, generator, hashing, memory, diagnostics, the whole-step rule,
 *            the run's threads
 *   tissue/  the mesh, its geometry, lattices, T1s, the tiling check      (base)
 *   io/      files in and out: input files, state files, the run folder   (tissue, base)
 *   config/  the pipeline file: YAML tree, schemas, plugin registry       (io, ...)
 *   run/     a run: its plugins, loop, watchdog, checkpoint, the plugins'
 *            file service (vmflow/output.h) and the Python session      (config, ...)
 *
 * A layer's header includes the one below it by a path relative to itself, so that it
 * reads the same from any include path (the CLI's, a test's).
 * Folder-private headers (run/run_state.h, config/pipeline_parts.h, io/json_in.h) say
 * what the files of one folder share. Nothing here is installed: plugins see only
 * include/vmflow. Programs built on the core (the CLI, tests, benchmarks) include
 * internal.h, which is run/run.h.
 *
 * This header: the bottom layer, which needs nothing of the others. */
#ifndef VMFLOW_BASE_H
#define VMFLOW_BASE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "vmflow/error.h"
#include "vmflow/hash.h"  /* vm_hash64 (hash.c), shared with plugins */
#include "vmflow/rng.h"
#include "vmflow/steps.h" /* the whole-step rule (steps.c), shared with plugins */

/* ---- diagnostics (diag.c): collect every error, print them all, then stop ---- */
/* A message equal to one already collected is dropped: a mistake in the part of the file
 * that every stage shares is validated once per stage, and reported once. Every other
 * message is kept; vm_diag_print (and echo) show the first VM_DIAG_PRINT, then "... and N
 * more", so that a file with 200,000 errors prints a screenful. */
#define VM_DIAG_PRINT 100
typedef struct vm_diag {
	char **msg;
	int n, cap;
	FILE *echo; /* if set, messages are also printed as they come */
	int echo_clear; /* ... after clearing the terminal line (a progress line is there) */
	uint64_t *seen; /* [seen_cap] hashes of the messages (open addressing, 0 = empty) */
	int *seen_at;   /* [seen_cap] ... and their index in msg */
	int seen_cap;
} vm_diag;

void vm_diag_add(vm_diag *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Nothing more will be printed: callers may skip costly detail (suggestions). */
int vm_diag_full(const vm_diag *d);
void vm_diag_print(const vm_diag *d, FILE *f);
void vm_diag_free(vm_diag *d);

/* ---- the process (process.c): settings a program that runs simulations makes once ---- */
void vm_process_tune(void);

/* ---- memory (memlimit.c) ---- */
/* Bytes this process may still take: the least of MemAvailable, the address-space limit
 * (RLIMIT_AS) less what is mapped, and the cgroup v2 memory.max less memory.current of
 * its cgroup and their ancestors; what names the one that binds. INFINITY if unknown. */
double vm_mem_available(char *what, int len);
/* "7.52 GB" into buf. */
const char *vm_mem_format(double bytes, char *buf, int len);
/* VM_OK, or VM_ENOMEM with "WHAT needs about N of memory; this process may use M (why)". */
int vm_mem_check(double need, const char *what, char *err, int errlen);

/* ---- the run's threads (pool.c): a fork-join pool, made once per run ---- */
/* The most threads a run may ask for (the pipeline's `threads`, `--threads N`). */
#define VM_THREADS_MAX 256
typedef struct vm_pool vm_pool;
/* A pool of threads - 1 workers besides the caller (threads < 1 counts as 1: no workers);
 * NULL if a thread could not be started. */
vm_pool *vm_pool_new(int threads);
/* The pool's threads, the caller's included (1 for NULL). */
int vm_pool_threads(const vm_pool *p);
/* fn(arg, k) for every k in 0 .. n-1 (none for n <= 0), on the pool's threads; returns
 * when all are done. Items run in any order, on any thread: a result is the same for
 * every number of threads when item k's work depends only on k (its output in its own
 * place, reduced afterwards in a fixed order). A call made while another runs (from an
 * item, or from another thread) and a NULL pool run the items in order on the caller. */
void vm_pool_run(vm_pool *p, int n, void (*fn)(void *arg, int k), void *arg);
/* A call comes soon: workers asleep (idle past their watch) wake and watch for it, so
 * that they are there when it begins rather than a wake-up later; those that see no call
 * within their watch sleep again. A hint, for the start of a serial stretch that ends in
 * a call (NULL, one thread, or none asleep: nothing). */
void vm_pool_wake(vm_pool *p);
/* Stop and join the workers (NULL: nothing). */
void vm_pool_free(vm_pool *p);

/* ---- clock (clock.c) ---- */
double vm_now(void); /* monotonic seconds */

#endif
