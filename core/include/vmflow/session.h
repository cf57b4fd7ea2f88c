/* A run driven from outside, one step at a time: the C API behind the Python package's
 * vmflow.Simulation (python/vmflow/simulation.py, through ctypes).
 *
 * A session is an opaque handle on a validated pipeline and its run. It steps exactly as
 * `vmflow run` does (same integrator calls, time grid, stage switches, T1 passes,
 * watchdog and observer samples), so a session's trajectory is the command line's bit
 * for bit; it writes no checkpoints. Every call that can fail returns VM_OK or a
 * negative vm error code, and vm_session_errors() then says why in the command line's
 * words (file:line:col for a bad pipeline).
 *
 * Arrays are copied out, never lent: the mesh changes with every step and T1. */
#ifndef VMFLOW_SESSION_H
#define VMFLOW_SESSION_H

#include "vmflow/error.h"

typedef struct vm_session vm_session;

/* Load the pipeline file with --set style overrides ("forces.1.zeta=0.2"), build the
 * tissue (or read state, a JSON state file, when not NULL) and start the plugins.
 * outdir NULL: observers are not run and nothing is written; otherwise observers write
 * below outdir as in `vmflow run -o outdir`. The forces and velocities at the start are
 * evaluated and the observers take their t = 0 sample.
 * *out is set even on failure (NULL only when out of memory), so that
 * vm_session_errors() can say what went wrong; close it in every case. */
int vm_session_open(vm_session **out, const char *file, const char *const *sets, int nsets,
		    const char *state, const char *outdir);

/* Everything reported so far (errors, warnings, notes), one per line; "" when nothing.
 * Owned by the session, valid until the next call on it. */
const char *vm_session_errors(vm_session *s);

/* The model time of the positions, the steps taken, the current stage (0-based), the
 * end time of the last stage. */
double vm_session_time(const vm_session *s);
long vm_session_steps(const vm_session *s);
int vm_session_stage(const vm_session *s);
double vm_session_end_time(const vm_session *s);
/* Vertex and cell counts (they do not change during a run: T1s rewire, never add). */
int vm_session_nv(const vm_session *s);
int vm_session_nc(const vm_session *s);
/* Box lengths and periodicity (len[2], periodic[2]). */
void vm_session_box(const vm_session *s, double len[2], int periodic[2]);

typedef enum vm_session_array {
	VM_SESSION_POSITIONS = 1, /* double [2 nv], wrapped into the box */
	VM_SESSION_FORCES,        /* double [2 nv], of the last evaluation */
	VM_SESSION_VELOCITIES,    /* double [2 nv], of the last evaluation (mean of a step) */
	VM_SESSION_FIXED,         /* int [nv], 1 = never moves */
	VM_SESSION_IMAGE,         /* int [2 nv], periodic images crossed */
	VM_SESSION_CELL_OFFSETS,  /* int [nc + 1], cell c is vertices[offsets[c] .. offsets[c+1]) */
	VM_SESSION_CELL_VERTICES, /* int [offsets[nc]], counter-clockwise */
	VM_SESSION_CELL_TYPE,     /* int [nc] */
	VM_SESSION_CELL_SHIFT,    /* int [2 nc], boxes added to each unwrapped centre */
} vm_session_array;

/* The number of elements of an array now (-1 for an unknown array). */
long vm_session_size(const vm_session *s, vm_session_array which);
/* Copy an array into buf of n elements; VM_EINVAL (nothing copied) unless n equals
 * vm_session_size(). */
int vm_session_copy(vm_session *s, vm_session_array which, void *buf, long n);

/* Forces and velocities at the current positions (what `vmflow eval` writes). */
int vm_session_eval(vm_session *s);
/* Take n steps (n >= 0), each followed by the watchdog and observers when due; stops
 * early, with VM_OK, when the last stage ends (vm_session_done() then says 1). */
int vm_session_step(vm_session *s, long n);
/* Step until the time reaches t (within 1e-9 dt) or the last stage ends. */
int vm_session_run_until(vm_session *s, double t);
/* 1 once the last stage has ended. */
int vm_session_done(const vm_session *s);
/* End the run as `vmflow run` ends one: the observers' last sample and finish,
 * summary.json and state_final.json (with an output directory). Later steps fail. */
int vm_session_finish(vm_session *s);
/* Free everything (finishing the run first when it has an output directory and was
 * not finished). NULL is allowed. */
void vm_session_close(vm_session *s);

#endif
