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

/* The most a replay costs, in vertex-steps: the tissue's vertices times the steps taken
 * at dt/4 and dt/16 together. A step's cost grows with the vertices (the forces, the
 * dissipation's solve), so the bound it had in steps (2,000 of stretch, 80,000 replayed)
 * let a 200 x 200 box with internal dissipation replay for a quarter of an hour (on a
 * loaded machine), a 400 x 400 one for longer. This one keeps what a 48 x 14 channel
 * (1,440 vertices) replayed (2,083 steps of stretch now), replays a 100 x 100 box's
 * default stretch (100 steps, half a minute on a shared machine) and a 200 x 200 box's
 * of 37 steps at most (a minute and a half): docs/reliability.md, "The step, the forces
 * or the start", has the measurements */
#define VM_REPLAY_MAX_WORK 1.2e8
/* a replay whose run is estimated to take longer (seconds, at the run's own pace so far)
 * says on stderr that it runs, so that a run that found a defect does not seem to hang */
#define VM_REPLAY_SAY_SECONDS 3.0

/* How far a replay goes: the stretch since the last sound look and as long again after
 * it (at least 10 steps of dt), so that a fold the forces make a little later at a smaller
 * step (the same fold, its time moved by the step's error) is not taken for one the
 * smaller step avoids; the run's end at most (a replay's run stops there). */
static double replay_end(const vm_run *r, double now)
{
	return fmin(now + fmax(now - r->good_t, 10 * r->ctx.dt), r->ctx.t_end);
}

/* The time stage s holds: from the end of the one before (the first: from any start) to
 * its until */
static double stage_from(const vm_pipeline *pl, int s)
{
	return s ? pl->stages[s - 1].until : -INFINITY;
}

/* The part of stage s from a to b, in time (0 if none: a part shorter than a millionth of
 * its step is a boundary met, not a part) */
static double stage_part(const vm_pipeline *pl, int s, double a, double b)
{
	double lo = fmax(a, stage_from(pl, s)), hi = fmin(b, pl->stages[s].until);
	return hi - lo > 1e-6 * pl->stages[s].integrator.dt ? hi - lo : 0;
}

/* The steps from a to b, each stage's part in steps of its own dt (a stretch that crosses
 * a stage boundary: the replay divides every stage's dt); *res the smallest of those dt
 * (the times' digits in messages) */
static double stretch_steps(const vm_run *r, double a, double b, double *res)
{
	const vm_pipeline *pl = r->pl;
	double n = 0;
	*res = r->ctx.dt;
	for (int s = 0; s < pl->nstages; s++) {
		double part = stage_part(pl, s, a, b), dt = pl->stages[s].integrator.dt;
		if (part > 0) {
			n += part / dt;
			*res = fmin(*res, dt);
		}
	}
	return n;
}

/* The step of the stretch from a to b at dt / f, for the message: "dt = 0.0025 (dt/4)"
 * where it lies in stages of one dt, "dt/4 (0.0025 in stage 'relax', 0.005 in 'flow')"
 * where it crosses stages of different dt; f = 1, the step named as the cause: "dt = 0.01
 * is", or "dt = 0.01 in stage 'relax' and 0.02 in 'flow' are" */
static const char *stretch_dt(const vm_run *r, double a, double b, int f, char *buf, int len)
{
	const vm_pipeline *pl = r->pl;
	int n = 0, one = 1;
	double dt0 = r->ctx.dt;
	for (int s = 0; s < pl->nstages; s++)
		if (stage_part(pl, s, a, b) > 0) {
			if (n++ == 0)
				dt0 = pl->stages[s].integrator.dt;
			else if (pl->stages[s].integrator.dt != dt0)
				one = 0;
		}
	if (one) {
		if (f == 1)
			snprintf(buf, len, "dt = %g is", dt0);
		else
			snprintf(buf, len, "dt = %g (dt/%d)", dt0 / f, f);
		return buf;
	}
	int at = f == 1 ? snprintf(buf, len, "dt = ") : snprintf(buf, len, "dt/%d (", f);
	for (int s = 0, k = 0; s < pl->nstages && at < len; s++) {
		if (!(stage_part(pl, s, a, b) > 0))
			continue;
		const char *sep = k == 0 ? "" : f == 1 && k == n - 1 ? " and " : ", ";
		at += snprintf(buf + at, len - at, "%s%g in %s'%s'", sep,
			       pl->stages[s].integrator.dt / f, k == 0 ? "stage " : "",
			       pl->stages[s].name);
		k++;
	}
	if (at < len)
		snprintf(buf + at, len - at, f == 1 ? " are" : ")");
	return buf;
}

/* The largest watchdog.every whose stretch a replay takes within VM_REPLAY_MAX_WORK, at
 * the step dt of now, in a tissue of nv vertices: k steps are replayed at dt/4 and dt/16,
 * each on as long again (10 steps at least), 20 (k + max(k, 10)) steps; 0 if none is */
static long replay_every(int nv)
{
	double k = floor(VM_REPLAY_MAX_WORK / (40.0 * nv));
	if (k < 10)
		k = floor(VM_REPLAY_MAX_WORK / (20.0 * nv)) - 10;
	return k > 0 ? (long)k : 0;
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

/* the replays' verdict on the stretch from the last sound look to now, appended to msg;
 * the replays' wall time counted in r->tm.replay */
static void replay_say(vm_run *r, double now, char *msg, int len)
{
	size_t at = strlen(msg);
	if (r->o.replay || !r->good || at + 1 >= (size_t)len)
		return;
	double res, end = replay_end(r, now);
	/* steps at each stage's dt, from the last sound look to the replay's end */
	double n = stretch_steps(r, r->good_t, end, &res);
	/* from: a state file's whole name (a sweep's paths are long) */
	char from[1280], f4[512], f16[512], t0[32], t1[32], t2[32], d4[160], d16[160], d1[160];
	/* the stretch from the run's first look: its starting state. A checkpoint is the run's
	 * own state, as it was at that step of the run it continues, whose verdict it gets */
	int first = r->good_step == r->step_begin, start = first && !r->o.resume;
	if (first)
		snprintf(from, sizeof from, "the starting state (t = %s, %s)",
			 vm_time_str(t0, sizeof t0, r->good_t, res),
			 r->o.state_override ? r->o.state_override
			 : r->o.resume	     ? "the checkpoint"
					     : "the pipeline's tissue");
	else
		snprintf(from, sizeof from, "the last sound look (t = %s)",
			 vm_time_str(t0, sizeof t0, r->good_t, res));
	const char *to = vm_time_str(t1, sizeof t1, now, res), *on = vm_time_str(t2, sizeof t2,
								 end, res);
	if (!r->on_grid) { /* an adaptive step is its own step control */
		snprintf(msg + at, len - at, "; not replayed at a smaller dt (%s chooses its "
			 "own steps)", r->integrator.slot->p->name);
		return;
	}
	long steps = r->ctx.step - r->good_step;
	int nv = r->good->nv;
	double work = 20 * n * nv; /* vertex-steps at dt/4 and dt/16 together */
	if (work > VM_REPLAY_MAX_WORK) { /* said, never skipped silently */
		long k = replay_every(nv);
		at += snprintf(msg + at, len - at, "; not replayed at a smaller dt: the %ld steps "
			       "since %s, taken again at dt/4 and dt/16 and on to t = %s, would be "
			       "%.0f steps of %d vertices, %.2g vertex-steps, more than a replay's "
			       "%.2g (docs/reliability.md, \"The step, the forces or the start\"); ",
			       steps, from, on, 20 * n, nv, work, VM_REPLAY_MAX_WORK);
		if (at + 1 >= (size_t)len)
			return;
		if (k > 0 && r->o.outdir)
			snprintf(msg + at, len - at, "watchdog.every: %ld or fewer lets the run "
				 "replay them (a run from its state_last_good.json with --set "
				 "watchdog.every=%ld looks at this stretch again and replays the part "
				 "a defect is found in)", k, k);
		else if (k > 0)
			snprintf(msg + at, len - at, "watchdog.every: %ld or fewer lets the run "
				 "replay them", k);
		else
			snprintf(msg + at, len - at, "a tissue of %d vertices is replayed at no "
				 "watchdog.every (a stretch of one step is %.2g vertex-steps)", nv,
				 20.0 * 11 * nv);
		return;
	}
	double w0 = vm_now();
	/* a replay of more than a few seconds at the run's pace says so as it starts */
	double stepped = w0 - r->wall0 - r->tm.replay;
	long done = r->ctx.step - r->step_begin;
	double guess = done > 0 ? stepped / ((double)done * r->m->nv) * work : 0;
	if (r->o.notes && guess > VM_REPLAY_SAY_SECONDS) {
		fprintf(stderr, "%s%s: note: at step %ld, t = %s: replaying in memory the %ld "
			"steps since %s at dt/4 and dt/16, %.0f steps of %d vertices (about %.0f s "
			"at this run's pace), to tell the step from the forces\n",
			r->o.progress ? "\r\033[K" : "", r->pl->file, r->ctx.step,
			vm_time_str(t1, sizeof t1, r->ctx.t, res), steps, from, 20 * n, nv, guess);
		fflush(stderr);
	}
	stretch_dt(r, r->good_t, end, 4, d4, sizeof d4);
	stretch_dt(r, r->good_t, end, 16, d16, sizeof d16);
	stretch_dt(r, r->good_t, end, 1, d1, sizeof d1);
	int a = replay_at(r, now, 4, f4, sizeof f4);
	/* dt/16 as well when dt/4 stays sound: where the forces fold cells the trajectory is
	 * chaotic, and a smaller step can pass by one fold and meet another (a p0 = 1 channel
	 * collapsing under substrate friction: sound at dt/4 over the stretch, a cell folded
	 * at dt/16 within it); only a stretch sound at both is the step's */
	int b = a < 0 ? -1 : replay_at(r, now, 16, f16, sizeof f16);
	r->tm.replay += vm_now() - w0;
	if (a < 0) {
		snprintf(msg + at, len - at, "; not replayed at a smaller dt: %s", f4);
		return;
	}
	if (a == 0 && b == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at %s and at %s the same stretch stays sound to t = %s and on to "
			 "%s: the step is the cause, %s too large here (docs/reliability.md, \"The "
			 "step, the forces or the start\")", from, d4, d16, to, on, d1);
		return;
	}
	if (a == 0 && b > 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at %s the same stretch stays sound to t = %s and on to %s, but at "
			 "%s %s: a smaller step folds a cell too, so the step's size is not the "
			 "cause: the forces fold cells from %s at small steps (%s: "
			 "docs/reliability.md, \"The step, the forces or the start\")",
			 from, d4, to, on, d16, f16,
			 start ? "the starting state" : "that state",
			 start ? "the start, far from what its forces hold, or the model at it"
			       : "the model's dynamics there");
		return;
	}
	if (a == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s at %s, a look at every "
			 "step, the same stretch stays sound to t = %s and on to %s (not replayed "
			 "at dt/16: %s): the step is the likely cause, %s too large here "
			 "(docs/reliability.md, \"The step, the forces or the start\")",
			 from, d4, to, on, f16, d1);
		return;
	}
	if (b == 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every "
			 "step: at %s %s, at %s the same stretch stays sound to t = %s and on to "
			 "%s: the step is the cause, %s too large here (docs/reliability.md, \"The "
			 "step, the forces or the start\")", from, d4, f4, d16, to, on, d1);
		return;
	}
	if (b < 0) {
		snprintf(msg + at, len - at, "; replayed in memory from %s at %s: %s; not "
			 "replayed at dt/16: %s", from, d4, f4, f16);
		return;
	}
	snprintf(msg + at, len - at, "; replayed in memory from %s, a look at every step: at "
		 "%s %s, at %s %s: not the step's size: the forces fold a cell from %s at every "
		 "dt (%s: docs/reliability.md, \"The step, the forces or the start\")", from,
		 d4, f4, d16, f16, start ? "the starting state" : "that state",
		 start ? "the start, far from what its forces hold, or the model at it"
		       : "the model's dynamics there");
}

void vm_run_replay(vm_run *r, char *msg, int len)
{
	if (r->ctx.step > r->good_step)
		replay_say(r, r->ctx.t, msg, len);
}

void vm_run_replay_move(vm_run *r, char *msg, int len)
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
