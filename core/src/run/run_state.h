/* The run state: everything a checkpoint holds lives in struct vm_run, and the core's
 * files that work on it declare here what they share: run.c makes it, loop.c drives
 * it, instance.c starts and switches its plugins, rhs.c and step.c evaluate and step it,
 * watchdog.c watches it, checkpoint.c writes and reads it, output.c lends its folder to
 * the plugins. Private to the core. */
#ifndef VMFLOW_RUN_STATE_H
#define VMFLOW_RUN_STATE_H

#include "run.h"
#include "vmflow/t1.h"

typedef struct inst {
	const vm_slot *slot;
	void *state;
	int live;
	long last; /* observers: step of the last sample */
	vm_rng stream;  /* its own random stream (host->stream), if it asked for one */
	int has_stream;
} inst;

struct vm_run {
	vm_pipeline *pl;
	vm_mesh *m;
	vm_ctx ctx;
	vm_rng rng;
	vm_run_opts o;
	int stage;
	inst boundary, dissipation, integrator;
	inst *forces, *obs;
	int nforces, nobs, cap_forces, cap_obs;
	char err[2048];    /* what the plugin being called said (host->error) */
	int io_code;       /* what the plugins' file service last failed for (output.c), since
			      the last plugin failure was reported: VM_ENOMEM, VM_EREAD or 0 */
	const char *caller; /* the plugin being called, for host->log (NULL: the core) */
	inst *initing;     /* the instance whose init is running (host->stream) */
	double step_dt;    /* the step being taken or tried (vm_eval.dt) */
	int resuming;      /* 1 while a resumed run sets up: observers reopen their files */
	int final;         /* 1 from the run's last samples on */
	FILE *t1log;
	double wall0, last_progress;
	double wall_before; /* wall-clock seconds of earlier invocations (to their checkpoint) */
	double replay_before; /* ... of them, the watchdog's replays' (replay.c) */
	vm_summary sum;    /* summary.json so far */
	int *chg;          /* junctions rewired by this step's T1s */
	int nchg, capchg;
	int *t1v;          /* vertices this step's T1s moved (two a T1), for confine_at */
	int nt1v, capt1v;
	int t1v_lost;      /* one could not be noted (out of memory): confine stands in */
	vm_run_timing tm;
	vm_geom geom;      /* cell geometry of the positions being evaluated, shared by forces */
	vm_corners corners; /* each vertex's cells, for applying coef on the threads */
	vm_cell_coef coef; /* cell force coefficients (plugins with cell_forces) */
	int ncoef, want_shape; /* the stage's force plugins: how many give coefficients, and
				  whether any needs the shape sums (settled at stage entry) */
	vm_t1_list t1list; /* junctions the T1 pass tests */
	double step_move;  /* how far the last step moved any vertex from where a common
			      translation, drift dt, would have taken it (at most) */
	double drift[2];   /* the mean velocity of the vertices at the last step */
	int place_rc;      /* the boundary's confine failed in the T1 pass: its code */
	const char *place_hook; /* ... and which hook, for the message */
	/* the stage's clock (loop.c): k steps of dt from the stage's start, of nsteps, while
	 * on_grid (a fixed-step integrator); the next event an adaptive step must land on */
	long k, nsteps;
	int on_grid;
	double next_event;
	double last_ckpt;  /* wall clock of the last checkpoint */
	int have_ckpt;     /* DIR/checkpoint holds this run (written, or resumed from) */
	long t1log_offset; /* t1.csv length at the last checkpoint */
	vm_mesh *good;     /* copy of the mesh at the last sound watchdog check */
	double good_t, area0, t_begin;
	long good_step;    /* ctx.step at the last sound watchdog check */
	long bad_step;     /* ctx.step at the last check that found a defect (0: none) */
	double bad_t;
	long step_begin;   /* ctx.step when the loop started (a resumed run's is > 0) */
	int tangled;       /* the watchdog stopped the run */
	int kept_good;     /* this invocation wrote DIR/state_last_good.json */
	long defects;      /* watchdog checks that failed (on_defect: warn) */
	vm_outdir *out;    /* the run folder (NULL without outputs) */
	struct ck_index *ck; /* resuming: the checkpoint read and parsed by phase 1 */
	vm_pool *pool;     /* the run's threads (pl->threads; not state: a checkpoint resumes
			      with any number) */
};

/* ---- host.c: the table lent to plugins, and a plugin's failure reported ---- */
extern const vm_host vm_host_table;
/* "WHERE: error: PATH (plugin NAME) WHAT failed at step N, t = T: what it said"; returns
 * rc (VM_EPLUGIN if rc is 0). */
int vm_run_fail(vm_run *r, vm_diag *d, const vm_slot *s, const char *what, int rc);

/* ---- instance.c: plugin instances and stages ---- */
/* What an observer is told of its sampling now (its window, interval; the run's end). */
vm_sampling vm_run_sampling(const vm_run *r, const vm_slot *s);
int vm_inst_init(vm_run *r, vm_diag *d, inst *in, const vm_slot *s);
/* The instance's own stream, seeded from the run's seed, the current stage and its slot's
 * path (host->stream during its init). */
vm_rng *vm_inst_stream(vm_run *r, inst *in);
int vm_inst_finish(vm_run *r, vm_diag *d, inst *in);
/* Switch every instance to stage s's slots: keep those whose config did not change, start
 * the others anew (they see the stage in ctx, set by vm_run_start_stage); settle what the
 * stage's forces need of each evaluation. Time is not changed. */
int vm_run_switch_plugins(vm_run *r, vm_diag *d, int s);

/* ---- rhs.c: the right-hand side (a vm_rhs eval; data is the run) ---- */
int vm_rhs_eval(void *data, double t, const double *x, double *f, double *v);

/* ---- step.c: one step of the tissue ---- */
/* The integrator's step of dt (an adaptive one may take less, never more than dt_max),
 * every move checked, positions wrapped; *taken the step taken. Time is not changed. */
int vm_step_integrate(vm_run *r, vm_diag *d, double dt, double dt_max, double *taken);
/* The T1 pass at the current positions and time, and the dissipation's factor update. */
int vm_step_t1(vm_run *r, vm_diag *d);

/* ---- loop.c: the one owner of time ---- */
/* Start stage s at t0 (the current time; a resumed run: the stage start its checkpoint
 * holds): the stage and its times in ctx, the stage's clock, then its plugins
 * (vm_run_switch_plugins). The only place a stage's times are set. */
int vm_run_start_stage(vm_run *r, vm_diag *d, int s, double t0);
/* Ctrl-C or SIGTERM (vm_run_execute): a checkpoint to continue from when the run keeps
 * them and its mesh is one a resumed run goes on from; VM_EINTERRUPT. */
int vm_run_interrupted(vm_run *r, vm_diag *d);
/* t in buf with the digits that tell steps of res (a dt) apart: for messages */
const char *vm_time_str(char *buf, int len, double t, double res);
/* Wall-clock seconds the run has taken: this invocation's and those it resumes. */
double vm_run_wall(const vm_run *r);
/* Of them, the seconds the watchdog's replays took (replay.c): not the run's stepping. */
double vm_run_replay_wall(const vm_run *r);

/* ---- output.c: the run folder's files, lent to plugins (vmflow/output.h) ---- */
/* A state file of the run folder (state_final.json, state_last_good.json), with forces
 * and velocities if they are finite; VM_OK, or nonzero with the reason in msg. */
int vm_run_write_state(vm_run *r, const char *name, const vm_mesh *m, double t, char *msg,
		       int len);

/* ---- watchdog.c: the run's watchdog ---- */
/* Look at the mesh now: VM_OK, or VM_EMESH after saying what is wrong; a sound mesh is kept
 * as the last good one. quiet: a look off the schedule, which counts no warn-only defect. */
int vm_run_watchdog(vm_run *r, vm_diag *d, int quiet);
/* After a failure: the last sound state into DIR/state_last_good.json. */
void vm_run_keep_last_good(vm_run *r, vm_diag *d);
/* A starting state read from the file state, judged by the watchdog's rule before any
 * step: refused (VM_ESTATE, the file and the cell named) when a run would stop on it. */
int vm_run_check_state(vm_run *r, const char *state, vm_diag *d);

/* ---- replay.c: the steps since the last sound look, taken again at a smaller dt ---- */
/* After a look found a cell self-intersecting: the stretch since the last sound look
 * replayed in memory from r->good at dt/4 and dt/16, in a run of its own that changes
 * nothing of r but r->tm.replay (its wall time); what it found (the step: sound at both
 * or folded at dt/4 only; else the forces) appended to msg, or why it was not made (a
 * stretch beyond its bound of work, an adaptive step). Nothing for a replay's own run, or
 * with no stretch to replay. */
void vm_run_replay(vm_run *r, char *msg, int len);
/* The same after a step that moved a vertex farther than watchdog.max_move (step.c): the
 * stretch from the last sound look through the step that failed. */
void vm_run_replay_move(vm_run *r, char *msg, int len);

/* ---- checkpoint.c ---- */
/* Write DIR/checkpoint atomically (temporary file, fsync, rename): mesh, time, stage,
 * generator, summary so far and every plugin's save() blob. Observers flush first. */
int vm_ckpt_write(vm_run *r, vm_diag *d);
/* Resume, phase 1: read r->out's checkpoint, check its checksum, that it was written
 * with this pipeline (key by key against r->pl), and every count and index in it; the
 * mesh and run scalars into r (r->m is allocated here). */
int vm_ckpt_read_state(vm_run *r, vm_diag *d);
/* Resume, phase 2: hand each live plugin instance its blob (after init). */
int vm_ckpt_read_plugins(vm_run *r, vm_diag *d);
/* Free what phase 1 kept for phase 2 (vm_run_free calls it). */
void vm_ckpt_release(vm_run *r);
/* Recompute the checksum at the end of a checkpoint's len bytes: for tests and the
 * fuzzer, which change bytes on purpose and want the parser behind it to see them. */
void vm_ckpt_seal(char *buf, size_t len);

#endif
