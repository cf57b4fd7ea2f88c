/* The watchdog's replay: when a look finds a cell self-intersecting, the steps since the
 * last sound look are taken again, in memory, from the copy of that mesh the watchdog
 * keeps (state_last_good), at dt / 4 and at dt / 16, with a look at every step.
 * Whether the same stretch stays sound at the smaller step tells the step's size (the
 * fold is gone) from the forces or the state (it folds at every dt), so the message
 * names the cause it measured instead of guessing (docs/reliability.md, "The step, the
 * forces or the start").
 *
 * It costs nothing while no defect happens: it runs on the failure path only (the look
 * that stops a run, or the first of a run that goes on with on_defect: warn), in a run
 * of its own made from the same pipeline, which writes nothing and shares nothing with
 * the run but the pipeline's plugins and configs (read only): the run's mesh, time, random
 * streams, plugin states and files are untouched, so what it computed is kept and a run
 * that goes on steps exactly as it would have. The replay's plugins start afresh from
 * the last sound mesh: a plugin's own state (a polarity, the noise's stream) starts as a
 * new run's would, so for a stochastic force the replay is another realization of the
 * same stretch. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

/* The longest stretch replayed: at dt/4 and dt/16, each as long again after it, that is
 * 80,000 steps at most, on the failure path only */
#define VM_REPLAY_MAX_STEPS 2000

/* How far a replay goes: the stretch since the last sound look and as long again after
 * it (at least 10 steps of dt), so that a fold the forces make a little later at a smaller
 * step (the same fold, its time moved by the step's error) is not taken for one the
 * smaller step avoids; the run's end at most (a replay's run stops there). */
static double replay_end(const vm_run *r, double now)
{
	return fmin(now + fmax(now - r->good_t, 10 * r->ctx.dt), r->ctx.t_end);
}

/* The stretch from the last sound look, taken again at dt / f with a look at every
 * step: 0 if it stays sound (and every move within watchdog.max_move) to replay_end; 1 if
 * it does not (what happened, and when, in what: "cell 59 folds at t = 0.2275"); -1 if
 * the replay could not be made or failed otherwise (the first line it said in what). */
static int replay_at(const vm_run *r, double now, int f, char *what, int wlen)
{
	vm_pipeline pl = *r->pl;
	vm_stage *st = malloc(sizeof *st * (size_t)pl.nstages);
	if (!st) {
		snprintf(what, wlen, "no memory for it");
		return -1;
	}
	memcpy(st, r->pl->stages, sizeof *st * (size_t)pl.nstages);
	for (int s = 0; s < pl.nstages; s++) {
		st[s].integrator.dt /= f;
		st[s].nobservers = 0;
		st[s].t1.log = 0;
	}
	pl.stages = st;
	pl.watchdog.every = 1;
	snprintf(pl.watchdog.on_defect, sizeof pl.watchdog.on_defect, "stop");
	pl.ckpt.enabled = 0;
	vm_run_opts o = {.start_mesh = r->good, .start_t = r->good_t, .replay = 1,
			 .no_checkpoints = 1, .stop = r->o.stop};
	vm_diag d = {0};
	vm_run *q = NULL;
	int rc = vm_run_create(&q, &pl, &o, &d);
	if (!rc)
		rc = vm_run_begin(q, &d);
	double tol = 1e-9 * r->ctx.dt, until = replay_end(r, now);
	while (!rc && q->ctx.t < until - tol) {
		if (o.stop && *o.stop) { /* Ctrl-C, SIGTERM: the run stops as it would have */
			rc = VM_EINTERRUPT;
			vm_diag_add(&d, "a stop was asked for (a signal)");
			break;
		}
		rc = vm_run_advance(q, &d);
	}
	int out = 0;
	vm_sound_report rep;
	char ts[32];
	if (q)
		vm_time_str(ts, sizeof ts, q->ctx.t, q->ctx.dt);
	/* a replay that failed to start (its start refused: a mesh the look passes and a
	 * start does not, cells overlapping within watchdog.area_tolerance) has no run q */
	if (rc == VM_EMESH && q) {
		if (vm_mesh_sound(q->m, VM_SOUND_WATCH, q->area0, pl.watchdog.area_tolerance, &rep) &&
		    rep.cell >= 0)
			snprintf(what, wlen, "cell %d folds at t = %s", rep.cell, ts);
		else
			snprintf(what, wlen, "a look finds a defect at t = %s", ts);
		out = 1;
	} else if (rc == VM_ENUMERIC && q && q->tangled) { /* the move check (step.c) */
		snprintf(what, wlen, "a step moves a vertex farther than watchdog.max_move at "
			 "t = %s", ts);
		out = 1;
	} else if (rc && rc != VM_DONE) {
		const char *m = d.n ? d.msg[0] : vm_strerror(rc);
		snprintf(what, wlen, "%.*s", (int)strcspn(m, "\n"), m);
		out = -1;
	}
	vm_run_free(q);
	vm_diag_free(&d);
	free(st);
	return out;
}

/* the replays' verdict on the stretch from the last sound look to now, appended to msg */
static void replay_say(const vm_run *r, double now, char *msg, int len)
{
	size_t at = strlen(msg);
	if (r->o.replay || !r->good || at + 1 >= (size_t)len)
		return;
	double dt = r->ctx.dt;
	/* from: a state file's whole name (a sweep's paths are long) */
	char from[1280], f4[512], f16[512], t0[32], t1[32], t2[32];
	/* the stretch from the run's first look: its starting state. A checkpoint is the run's
	 * own state, as it was at that step of the run it continues, whose verdict it gets */
	int first = r->good_step == r->step_begin, start = first && !r->o.resume;
	if (first)
		snprintf(from, sizeof from, "the starting state (t = %s, %s)",
			 vm_time_str(t0, sizeof t0, r->good_t, dt),
			 r->o.state_override ? r->o.state_override
			 : r->o.resume	     ? "the checkpoint"
					     : "the pipeline's tissue");
	else
		snprintf(from, sizeof from, "the last sound look (t = %s)",
			 vm_time_str(t0, sizeof t0, r->good_t, dt));
	const char *to = vm_time_str(t1, sizeof t1, now, dt), *on = vm_time_str(t2, sizeof t2,
								 replay_end(r, now), dt);
	long steps = r->ctx.step - r->good_step;
	if (steps > VM_REPLAY_MAX_STEPS) { /* a replay costs 40 times the stretch at most */
		snprintf(msg + at, len - at, "; not replayed at a smaller dt: the %ld steps since "
			 "the last sound look are more than %d (watchdog.every: %d or fewer lets "
			 "the run replay them)", steps, VM_REPLAY_MAX_STEPS, VM_REPLAY_MAX_STEPS);
		return;
	}
	if (!r->on_grid) { /* an adaptive step is its own step control */
		snprintf(msg + at, len - at, "; not replayed at a smaller dt (%s chooses its "
			 "own steps)", r->integrator.slot->p->name);
		return;
	}
	int a = replay_at(r, now, 4, f4, sizeof f4);
	if (a < 0) {
		snprintf(msg + at, len - at, "; not replayed at a smaller dt: %s", f4);
		return;
	}
	/* dt/16 as well when dt/4 stays sound: where the forces fold cells the trajectory is
	 * chaotic, and a smaller step can pass by one fold and meet another (a p0 = 1 channel
	 * collapsing under substrate friction: sound at dt/4 over the stretch, a cell folded
	 * at dt/16 within it); only a stretch sound at both is the step's */
	int b = replay_at(r, now, 16, f16, sizeof f16);
	if (a == 0 && b == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at dt = %g (dt/4) and at dt = %g (dt/16) the same stretch stays "
			 "sound to t = %s and on to %s: the step is the cause, dt = %g is too large "
			 "here (docs/reliability.md, \"The step, the forces or the start\")", from,
			 dt / 4, dt / 16, to, on, dt);
		return;
	}
	if (a == 0 && b > 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at dt = %g (dt/4) the same stretch stays sound to t = %s and on to "
			 "%s, but at dt = %g (dt/16) %s: a smaller step folds a cell too, so the "
			 "step's size is not the cause: the forces fold cells from %s at small "
			 "steps (%s: docs/reliability.md, \"The step, the forces or the start\")",
			 from, dt / 4, to, on, dt / 16, f16,
			 start ? "the starting state" : "that state",
			 start ? "the start, far from what its forces hold, or the model at it"
			       : "the model's dynamics there");
		return;
	}
	if (a == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s at dt = %g (dt/4), a "
			 "look at every step, the same stretch stays sound to t = %s and on to %s "
			 "(not replayed at dt/16: %s): the step is the likely cause, dt = %g is too "
			 "large here (docs/reliability.md, \"The step, the forces or the start\")",
			 from, dt / 4, to, on, f16, dt);
		return;
	}
	if (b == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at dt = %g (dt/4) %s, at dt = %g (dt/16) the same stretch stays "
			 "sound to t = %s and on to %s: the step is the cause, dt = %g is too large "
			 "here (docs/reliability.md, \"The step, the forces or the start\")", from,
			 dt / 4, f4, dt / 16, to, on, dt);
		return;
	}
	if (b < 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s at dt = %g (dt/4): %s; "
			 "not replayed at dt/16: %s", from, dt / 4, f4, f16);
		return;
	}
	snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every step: at "
		 "dt = %g (dt/4) %s, at dt = %g (dt/16) %s: not the step's size: the forces "
		 "fold a cell from %s at every dt (%s: docs/reliability.md, \"The step, the "
		 "forces or the start\")", from, dt / 4, f4, dt / 16, f16,
		 start ? "the starting state" : "that state",
		 start ? "the start, far from what its forces hold, or the model at it"
		       : "the model's dynamics there");
}

void vm_run_replay(const vm_run *r, char *msg, int len)
{
	if (r->ctx.step > r->good_step)
		replay_say(r, r->ctx.t, msg, len);
}

void vm_run_replay_move(const vm_run *r, char *msg, int len)
{
	/* on_defect: warn: a look since the last sound one found a defect the run went on
	 * through; a replay from there stops at that defect (it looks at every step, on_defect
	 * stop) and would give its verdict for this step's */
	size_t at = strlen(msg);
	char t0[32], t1[32];
	if (r->good && r->bad_step > r->good_step && at + 1 < (size_t)len) {
		snprintf(msg + at, len - at, "; not replayed at a smaller dt: the look at step %ld "
			 "(t = %s) found a defect the run went on through (watchdog.on_defect: "
			 "warn), so the steps since the last sound look (t = %s) hold that "
			 "defect's cause as well as this step's", r->bad_step,
			 vm_time_str(t0, sizeof t0, r->bad_t, r->ctx.dt), vm_time_str(t1, sizeof t1, r->good_t,
									r->ctx.dt));
		return;
	}
	replay_say(r, r->ctx.t + r->ctx.dt, msg, len); /* through the step that failed */
}
