/* The run layer (see base/base.h for the layers): a run of a pipeline. Making it, its
 * loop, the summary, the mesh watchdog; the rest (plugins' instances, the loop's clock,
 * the checkpoint, the plugins' file service of vmflow/output.h) is shared inside run/
 * through run_state.h. The top layer: needs config/ and everything below. */
#ifndef VMFLOW_RUN_H
#define VMFLOW_RUN_H

#include <signal.h>

#include "../config/config.h"

/* ---- the run: mesh, plugins, stages, time loop ---- */
typedef struct vm_run vm_run;

typedef struct vm_run_opts {
	const char *outdir;             /* NULL = write nothing */
	volatile sig_atomic_t *stop;    /* set asynchronously to end the run cleanly (to a
					 * signal's number: stopped_by names it) */
	int progress;                   /* print progress with an ETA to stderr */
	const char *state_override;     /* start from this state file instead of the tissue */
	int limit_steps;                /* 1: end cleanly after max_steps steps of this call of */
	long max_steps;                 /* vm_run_execute (0: none; t = 0 is still written) */
	int resume;                     /* continue from outdir/checkpoint */
	int eval_only;                  /* no steps will be taken: a state may lie at or after
					   the last stage's end (vmflow eval) */
	int overwrite;                  /* outdir may hold an earlier run: remove its files */
	int no_checkpoints;             /* write none (a session stepped from Python) */
	const vm_mesh *start_mesh;      /* start from a copy of this mesh at start_t instead of
					   the tissue (the watchdog's replay, replay.c) */
	double start_t;
	int replay;                     /* this run is a replay: its watchdog replays nothing */
	int notes;                      /* say on stderr what takes long as it starts (a replay
					   of more than a few seconds): the run does not hang */
} vm_run_opts;

/* Wall time spent in each phase since the run started (seconds); replay: the watchdog's
 * replays (replay.c), which are not the run's stepping (watchdog is its looks alone). */
typedef struct vm_run_timing {
	double forces, solve, t1, topology, observers, watchdog, replay;
	long steps, t1_count;
} vm_run_timing;

/* Make a run of pl: the tissue, the run folder (locked), the first stage's plugins; or,
 * with o->resume, all of it from the folder's checkpoint. Errors go to d. */
int vm_run_create(vm_run **out, vm_pipeline *pl, const vm_run_opts *o, vm_diag *d);
/* The whole run: vm_run_begin, vm_run_advance until every stage has ended (or
 * --max-steps, or a stop request), vm_run_finish. */
int vm_run_execute(vm_run *r, vm_diag *d);
/* Before the first step: the clocks, the watchdog's first look, the forces and velocities
 * at the start and the observers' first samples (a resumed run has those already). */
int vm_run_begin(vm_run *r, vm_diag *d);
/* One step of the run (loop.c): VM_OK; VM_DONE, with nothing done, once the last stage
 * has ended; or an error, said in d. */
int vm_run_advance(vm_run *r, vm_diag *d);
/* The end of a run that rc ended (VM_OK, VM_EINTERRUPT or a failure): the final
 * checkpoint, the observers' last sample and finish, summary.json, state_final.json.
 * Returns rc, or a failure of the wrap-up itself. */
int vm_run_finish(vm_run *r, int rc, vm_diag *d);
/* Forces and velocities at the current positions into mesh->f, mesh->v. */
int vm_run_eval(vm_run *r, vm_diag *d);
vm_mesh *vm_run_mesh(vm_run *r);
vm_ctx *vm_run_ctx(vm_run *r);
const vm_run_timing *vm_run_timing_get(vm_run *r);
/* A numeric summary value so far (what summary.json will say), NAN if absent. */
double vm_run_summary_num(const vm_run *r, const char *key);
/* 1 if this invocation wrote DIR/state_last_good.json (its run failed); one there
 * otherwise is an earlier attempt's, which a resume that went on keeps */
int vm_run_kept_last_good(const vm_run *r);
void vm_run_free(vm_run *r);

/* ---- the summary (summary.c): JSON values under keys, in the order first put ---- */
typedef struct vm_summary {
	char **keys, **vals; /* vals[i] NULL: a number, num[i], not yet written out */
	double *num;
	int n;
	int lost; /* a value could not be kept for want of memory: the summary is not whole,
		     and is never written out or checkpointed as if it were (loop.c) */
} vm_summary;
/* json is a JSON value's text; a key put again is replaced where it stands. */
void vm_summary_put(vm_summary *s, const char *key, const char *json);
void vm_summary_put_num(vm_summary *s, const char *key, double value); /* null if not finite */
void vm_summary_put_text(vm_summary *s, const char *key, const char *value);
/* key: null, and why under KEY_reason (a number put for key later drops the reason) */
void vm_summary_put_null(vm_summary *s, const char *key, const char *reason);
double vm_summary_num(const vm_summary *s, const char *key); /* NAN if absent */
/* value i as JSON text: vals[i], or num[i] written into buf */
const char *vm_summary_val(const vm_summary *s, int i, char buf[64]);
void vm_summary_write(const vm_summary *s, FILE *f);          /* as summary.json */
void vm_summary_free(vm_summary *s);

/* ---- the mesh watchdog (watchdog.c) ---- */
/* The soundness rule's VM_SOUND_WATCH parts (tissue/soundness.c): finite coordinates,
 * positive areas, simple (not self-intersecting) cells and the total area against area0
 * within tol. 0 if sound; 2 for a self-intersecting cell (on_defect: warn
 * lets a run carry on through those), 1 for anything else; msg names the cell or vertex
 * and what happened to it (threshold, turnover: the T1 pass's t1.threshold and
 * t1.turnover, to say why it left a junction short or one that turned over). */
int vm_watchdog_check(const vm_mesh *m, double area0, double tol, double threshold,
		      double turnover, char *msg, int len);

#endif
