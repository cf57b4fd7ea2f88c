/* The core's layers, and what each offers the ones above it. Every folder of core/src has
 * one header of what it offers; a file includes its own layer's header (which brings the
 * layers below) and never one of a layer above:
 *
 *   base/    codes, clock, generator, hashing, memory, diagnostics, the whole-step rule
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
#include "vmflow/rng.h"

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

/* ---- the whole-step rule (steps.c) ---- */
/* A span of time is a whole number of steps of dt when span / dt lies within
 * VM_STEPS_TOL max(1, |span / dt|) of a whole number: relative, because the rounding of
 * times written in decimal (until: 6e5, dt: 0.01) or added up by the loop grows with the
 * number of steps; 1e-9 is millions of roundings, and no real mistake (a fraction of a
 * step in fewer than 1e9 steps) passes it. *n gets span / dt rounded to the nearest whole
 * number (n may be NULL). A stage's length, an observer's interval, the start of a
 * stage's sampling grid and an instant on that grid are all judged by this one rule. */
#define VM_STEPS_TOL 1e-9
int vm_steps_whole(double span, double dt, double *n);

/* ---- clock (clock.c) and hash (hash.c) ---- */
double vm_now(void); /* monotonic seconds */
/* FNV-1a 64 of n bytes, continuing from h (VM_HASH64_INIT to start). */
#define VM_HASH64_INIT 0xcbf29ce484222325ull
uint64_t vm_hash64(const void *p, size_t n, uint64_t h);

#endif
