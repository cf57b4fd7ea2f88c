/* The run state: everything a checkpoint holds lives in struct vm_run (run.c drives it,
 * checkpoint.c writes and reads it). Private to the core. */
#ifndef VMFLOW_RUN_STATE_H
#define VMFLOW_RUN_STATE_H

#include "internal.h"
#include "vmflow/t1.h"

typedef struct inst {
	const vm_slot *slot;
	void *state;
	int live;
	long last; /* observers: step of the last sample */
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
	char err[2048];
	FILE *t1log;
	double wall0, last_progress;
	char **skeys, **svals; /* summary.json entries, values already JSON */
	int nsum;
	int *chg; /* junctions rewired by this step's T1s */
	int nchg, capchg;
	vm_run_timing tm;
	vm_geom geom;
	vm_cell_coef coef; /* cell force coefficients (ABI 1.3 plugins) */
	vm_t1_list t1list; /* junctions the T1 pass tests */
	double step_move;  /* how far the last step moved any vertex (at most) */
	double next_event; /* time of the next observer sample or stage end */
	double last_dt;    /* the step the integrator took last */ /* cell geometry of the positions being evaluated, shared by the forces */
	double last_ckpt;  /* wall clock of the last checkpoint */
	long t1log_offset; /* t1.csv length at the last checkpoint */
	vm_mesh *good;     /* copy of the mesh at the last sound watchdog check */
	double good_t, area0, t_begin;
	long step_begin;   /* ctx.step when vm_run_execute started (a resumed run's is > 0) */
	int tangled;       /* the watchdog stopped the run */
	long defects;      /* watchdog checks that failed (on_defect: warn) */
	vm_outdir *out;    /* the run folder (NULL without outputs) */
	struct ck_index *ck; /* resuming: the checkpoint read and parsed by phase 1 */
};

void vm_run_summary_put(vm_run *r, const char *key, const char *json);
/* A numeric summary value so far (what summary.json will say), NAN if absent. */
double vm_run_summary_num(const vm_run *r, const char *key);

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

/* The run folder, for output.c (NULL without outputs). */
vm_outdir *vm_run_outdir(vm_run *r);

#endif
