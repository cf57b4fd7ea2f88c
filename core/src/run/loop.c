/* The loop: the one owner of time. It starts a run (the t = 0 evaluation and samples),
 * advances it one step at a time (entering each stage in turn, asking the integrator for
 * a step, setting the new time and step count, the T1 pass, then the watchdog, observers
 * and checkpoint when due) and ends it (the last samples, summary.json, the final state).
 * vmflow run, the Python session and the tests all step through vm_run_advance.
 *
 * Time: with a fixed-step integrator t = stage start + k dt, counted in whole steps, so
 * no rounding drifts and a run resumed in mid-stage gets the same doubles as an
 * uninterrupted one; an adaptive integrator's steps add up, and land exactly on each
 * event it was cut to (an observer's sample, the stage's end). */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "run_state.h"

/* t with the digits that tell steps of res apart (at least %g's six): a message at
 * t = 1e5 and on, where the study measures, says "since t = 100005.1", where %g printed
 * the last sound look 10 steps back and the step that failed alike, "100005" */
const char *vm_time_str(char *buf, int len, double t, double res)
{
	int digits = 6;
	if (res > 0 && fabs(t) > res)
		digits = (int)ceil(log10(fabs(t) / res)) + 1;
	snprintf(buf, len, "%.*g", digits < 6 ? 6 : digits > 17 ? 17 : digits, t);
	return buf;
}

/* The origin of the stage's sampling grid: observers sample at origin + k every dt. It is
 * t = 0 whenever the stage starts on the dt grid from t = 0, so a run started from a state
 * samples at the same times as one started from t = 0; a stage that starts off it (a state
 * at t = 168.6 with dt = 0.16) has its grid start with the stage, so that its observers
 * still sample every `every` steps. */
static double grid_origin(const vm_ctx *c)
{
	return vm_steps_whole(c->stage_t0, c->dt, NULL) ? 0 : c->stage_t0;
}

/* The first observer sample or stage end after the current time: an adaptive step must
 * land on it (fixed steps land on the dt grid anyway). */
static double next_event(vm_run *r)
{
	double g0 = grid_origin(&r->ctx);
	double t = r->ctx.t - g0, dt = r->ctx.dt, tol = 1e-9 * dt;
	double next = r->pl->stages[r->stage].until;
	for (int i = 0; r->o.outdir && i < r->nobs; i++) {
		const vm_slot *s = r->obs[i].slot;
		double h = s->every * dt;
		/* the first grid point k h after t and inside the window */
		double k = floor((t + tol) / h) + 1, k0 = ceil((s->window.t0 - g0 - tol) / h);
		double g = g0 + h * (k > k0 ? k : k0);
		if (g <= s->window.t1 + tol && g < next)
			next = g;
	}
	return next;
}

/* The stage's clock from its start and the current time. */
static void stage_clock(vm_run *r)
{
	const vm_stage *st = &r->pl->stages[r->stage];
	double t0 = r->ctx.stage_t0, dt = r->ctx.dt;
	r->on_grid = !(st->integrator.p->flags & VM_PLUGIN_ADAPTIVE);
	r->nsteps = llround((st->until - t0) / dt);
	r->k = llround((r->ctx.t - t0) / dt);
	r->next_event = r->ctx.t; /* found anew before the next step */
}

int vm_run_start_stage(vm_run *r, vm_diag *d, int s, double t0)
{
	const vm_stage *st = &r->pl->stages[s];
	r->stage = s;
	r->ctx.stage = s;
	r->ctx.stage_name = st->name;
	r->ctx.stage_t0 = t0;
	r->ctx.stage_t1 = st->until;
	r->ctx.dt = st->integrator.dt;
	stage_clock(r);
	return vm_run_switch_plugins(r, d, s);
}

/* Has the current stage ended? */
static int stage_over(const vm_run *r)
{
	double until = r->pl->stages[r->stage].until;
	return r->on_grid ? r->k >= r->nsteps : r->ctx.t >= until - 1e-9 * r->ctx.dt;
}

/* The time and step count after a step of length taken. */
static void advance_clock(vm_run *r, double taken)
{
	double t0 = r->ctx.stage_t0, dt = r->ctx.dt, until = r->pl->stages[r->stage].until;
	r->ctx.step++;
	if (r->on_grid && taken == dt) {
		r->k++;
		r->ctx.t = r->k == r->nsteps ? until : t0 + r->k * dt;
		return;
	}
	r->on_grid = 0;
	r->ctx.t += taken;
	if (fabs(r->ctx.t - r->next_event) <= 1e-9 * dt)
		r->ctx.t = r->next_event;
}

/* Every observer whose time has come samples: on its grid (every `every` steps of the
 * grid above), inside its window, once per step; force_all: every one in its window
 * (the start and the end of a run). */
static int observe(vm_run *r, vm_diag *d, int force_all)
{
	if (!r->o.outdir)
		return VM_OK;
	double w0 = vm_now();
	double tol = 1e-6 * r->ctx.dt, k;
	int on_grid = vm_steps_whole(r->ctx.t - grid_origin(&r->ctx), r->ctx.dt, &k);
	long kabs = (long)k;
	for (int i = 0; i < r->nobs; i++) {
		const vm_slot *s = r->obs[i].slot;
		if (!force_all && (!on_grid || kabs % s->every))
			continue;
		if (r->obs[i].last == r->ctx.step)
			continue;
		if (r->ctx.t < s->window.t0 - tol || r->ctx.t > s->window.t1 + tol)
			continue;
		vm_sampling smp = vm_run_sampling(r, s);
		r->caller = s->p->name;
		int rc = s->p->sample(r->obs[i].state, &r->ctx, &smp);
		if (rc)
			return vm_run_fail(r, d, s, "sample", rc);
		r->obs[i].last = r->ctx.step;
	}
	r->tm.observers += vm_now() - w0;
	return VM_OK;
}

static int want_checkpoint(vm_run *r)
{
	const vm_ckpt_opts *c = &r->pl->ckpt;
	if (!r->o.outdir || !c->enabled || r->o.no_checkpoints)
		return 0;
	return r->ctx.step % c->every == 0 || vm_now() - r->last_ckpt >= 60 * c->minutes;
}

int vm_run_begin(vm_run *r, vm_diag *d)
{
	int rc = VM_OK;
	r->wall0 = r->last_ckpt = vm_now();
	double before = r->o.resume ? vm_summary_num(&r->sum, "wall_seconds") : 0;
	r->wall_before = isfinite(before) && before > 0 ? before : 0;
	/* a checkpoint of a vmflow before replay_seconds has none: its replays uncounted */
	before = r->o.resume ? vm_summary_num(&r->sum, "replay_seconds") : 0;
	r->replay_before = isfinite(before) && before > 0 ? fmin(before, r->wall_before) : 0;
	r->t_begin = r->ctx.t; /* the ETA counts from here (a resumed run, a state) */
	r->step_begin = r->ctx.step;
	if (r->pl->watchdog.enabled && (rc = vm_run_watchdog(r, d, r->o.resume)))
		return rc;
	if (!r->o.resume) { /* a resumed run restored f, v and its samples of this step */
		rc = vm_run_eval(r, d);
		if (!rc)
			rc = observe(r, d, 1);
	}
	return rc;
}

int vm_run_advance(vm_run *r, vm_diag *d)
{
	while (stage_over(r)) {
		if (r->stage + 1 >= r->pl->nstages)
			return VM_DONE;
		int rc = vm_run_start_stage(r, d, r->stage + 1, r->ctx.t);
		if (rc)
			return rc;
	}
	double dt = r->ctx.dt, taken;
	if (r->ctx.t >= r->next_event - 1e-9 * dt)
		r->next_event = next_event(r);
	int rc = vm_step_integrate(r, d, dt, r->next_event - r->ctx.t, &taken);
	if (rc)
		return rc;
	advance_clock(r, taken);
	if ((rc = vm_step_t1(r, d)))
		return rc;
	/* the watchdog looks on its schedule and before every checkpoint, so no broken mesh
	 * is ever checkpointed; off-schedule looks (a checkpoint by the clock) count
	 * nothing, so that the defect count does not depend on wall-clock time */
	int ck = want_checkpoint(r);
	int due = r->ctx.step % r->pl->watchdog.every == 0;
	if (r->pl->watchdog.enabled && (ck || due))
		rc = vm_run_watchdog(r, d, !due);
	if (!rc)
		rc = observe(r, d, 0);
	if (!rc && ck)
		rc = vm_ckpt_write(r, d);
	return rc;
}

static void progress(vm_run *r, int done)
{
	double now = vm_now();
	if (!r->o.progress || (!done && now - r->last_progress < 0.5))
		return;
	r->last_progress = now;
	/* the stepping's pace: a replay's seconds are not the run's steps */
	double el = now - r->wall0 - r->tm.replay, t0 = r->t_begin;
	double frac = r->ctx.t_end > t0 ? (r->ctx.t - t0) / (r->ctx.t_end - t0) : 1;
	double eta = frac > 0 ? el * (1 - frac) / frac : 0;
	int es = (int)eta;
	fprintf(stderr, "\r[%s] t = %-10.6g of %-10.6g %5.1f%%  %8.0f steps/s  T1s %-8ld ETA %d:%02d:%02d ",
		r->ctx.stage_name, r->ctx.t, r->ctx.t_end, 100 * frac,
		el > 0 ? (r->ctx.t - t0) / r->ctx.dt / el : 0, r->ctx.t1_count, es / 3600, es / 60 % 60, es % 60);
	if (done)
		fputc('\n', stderr);
	fflush(stderr);
}

static int max_steps_reached(const vm_run *r)
{
	return r->o.limit_steps && r->ctx.step - r->step_begin >= r->o.max_steps;
}

/* A run cut short by --max-steps: say so, and which observers never reached their window
 * (their tables are empty, not wrong). summary.json says "status": "stopped". */
static void report_cut(vm_run *r, vm_diag *d)
{
	char names[1024] = "";
	for (int i = 0; i < r->nobs; i++) {
		const vm_slot *s = r->obs[i].slot;
		if (s->window.t0 > r->ctx.t)
			snprintf(names + strlen(names), sizeof names - strlen(names),
				 "%s%s (window from t = %g)", names[0] ? ", " : "", s->path,
				 s->window.t0);
	}
	vm_diag_add(d, "%s: note: stopped after %ld steps (--max-steps) at t = %g, before the "
		    "end (t = %g)%s%s", r->pl->file, r->ctx.step - r->step_begin, r->ctx.t,
		    r->ctx.t_end, names[0] ? "; never sampled: " : "", names);
	vm_summary_put_text(&r->sum, "stopped_by", "--max-steps");
	if (names[0])
		vm_summary_put_text(&r->sum, "observers_not_sampled", names);
}

/* Ctrl-C or SIGTERM: a checkpoint to continue from, when the run keeps them. The
 * watchdog looks before every other checkpoint, so that none holds a mesh it stops on;
 * a signal comes between its looks, at a step whose mesh may hold a fold the looks on
 * schedule never see (a run that stops on defects refused to resume from it, and the
 * run could not be continued): then the last checkpoint is left as it is, and --resume
 * takes the steps since again, bit for bit. */
int vm_run_interrupted(vm_run *r, vm_diag *d)
{
	const vm_watchdog_opts *w = &r->pl->watchdog;
	const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
	char why[1536];
	int bad = 0;
	if (r->o.outdir && r->pl->ckpt.enabled && !r->o.no_checkpoints && w->enabled) {
		bad = vm_watchdog_check(r->m, r->area0, w->area_tolerance, t1->threshold,
					t1->turnover, why, sizeof why);
		if (bad == 2 && !strcmp(w->on_defect, "warn"))
			bad = 0; /* a resumed run goes on through it, as this one would have */
	}
	char ts[32];
	vm_time_str(ts, sizeof ts, r->ctx.t, r->ctx.dt);
	if (bad)
		vm_diag_add(d, "%s: interrupted at step %ld, t = %s: no checkpoint written at this "
			    "step: a look off the watchdog's schedule finds %s, which a resumed run "
			    "would stop on; %s%s%s", r->pl->file, r->ctx.step, ts, why,
			    r->have_ckpt ? "the last checkpoint is intact: continue with: vmflow "
					   "run --resume "
					 : "there is no earlier checkpoint to continue from",
			    r->have_ckpt ? r->o.outdir : "",
			    r->have_ckpt ? " (it takes the steps since again)" : "");
	else if (r->o.outdir && r->pl->ckpt.enabled && !r->o.no_checkpoints &&
		 !vm_ckpt_write(r, d))
		vm_diag_add(d, "%s: interrupted at step %ld, t = %s: checkpoint written; continue "
			    "with: vmflow run --resume %s", r->pl->file, r->ctx.step, ts,
			    r->o.outdir);
	else
		vm_diag_add(d, "%s: interrupted at step %ld, t = %s: outputs flushed, final state "
			    "written", r->pl->file, r->ctx.step, ts);
	return VM_EINTERRUPT;
}

int vm_run_execute(vm_run *r, vm_diag *d)
{
	int rc = vm_run_begin(r, d);
	while (!rc && !max_steps_reached(r)) {
		rc = vm_run_advance(r, d);
		if (rc == VM_DONE) {
			rc = VM_OK;
			break;
		}
		progress(r, 0);
		if (!rc && !max_steps_reached(r) && r->o.stop && *r->o.stop)
			rc = vm_run_interrupted(r, d);
	}
	progress(r, 1);
	return vm_run_finish(r, rc, d);
}

double vm_run_wall(const vm_run *r)
{
	return r->wall_before + (vm_now() - r->wall0);
}

double vm_run_replay_wall(const vm_run *r)
{
	return r->replay_before + r->tm.replay;
}

/* The run's own figures into the summary, then summary.json. wall_seconds counts every
 * invocation (a resumed one adds its own to what the checkpoint carried), replay_seconds
 * the part of it the watchdog's replays took, and steps_per_second is the steps over the
 * rest, the stepping's: a finished run resumed only to be wrapped up keeps its figures,
 * but for the moment the wrap-up took. */
static int write_summary(vm_run *r, const char *status, char *msg, int len)
{
	double wall = vm_run_wall(r), replay = vm_run_replay_wall(r), stepping = wall - replay;
	vm_summary_put_text(&r->sum, "status", status);
	vm_summary_put_num(&r->sum, "seed", (double)r->pl->seed);
	vm_summary_put_num(&r->sum, "time", r->ctx.t);
	vm_summary_put_num(&r->sum, "steps", (double)r->ctx.step);
	vm_summary_put_num(&r->sum, "t1_count", (double)r->ctx.t1_count);
	vm_summary_put_num(&r->sum, "wall_seconds", wall);
	vm_summary_put_num(&r->sum, "replay_seconds", replay);
	if (stepping > 0 && r->ctx.step > 0)
		vm_summary_put_num(&r->sum, "steps_per_second", r->ctx.step / stepping);
	else /* no pace was measured: not a 0 */
		vm_summary_put_null(&r->sum, "steps_per_second",
				    r->ctx.step > 0 ? "no wall time measured for the stepping"
						    : "no steps taken");
	vm_summary_put_num(&r->sum, "cells", r->m->nc);
	vm_summary_put_num(&r->sum, "vertices", r->m->nv);
	FILE *f = vm_outdir_create(r->out, "summary.json", msg, len);
	if (!f)
		return vm_io_code();
	int lost = r->sum.lost;
	if (lost) /* values are missing: what is true, never a summary short of some */
		fprintf(f, "{\"vmflow_summary\": 1,\n \"status\": \"interrupted\",\n \"stopped_by\": "
			"\"out of memory: values of the summary were lost (stderr says where the run "
			"stopped)\"}\n");
	else
		vm_summary_write(&r->sum, f);
	if (vm_outdir_commit(r->out, f, 0, msg, len))
		return vm_io_code();
	if (lost)
		snprintf(msg, len, "out of memory: values of the summary were lost");
	return lost ? VM_ENOMEM : VM_OK;
}

/* The error that ended the run, for its summary: the last one said before the wrap-up
 * (n0 messages) when the run came to it failing, else the first the wrap-up said; its
 * text after "error: " (it names the file, the plugin, the step), or NULL. */
static const char *cause(const vm_diag *d, int n0, int before)
{
	for (int k = 0; k < d->n; k++) {
		int i = before ? n0 - 1 - k : n0 + k;
		if (i < 0 || i >= d->n)
			break;
		const char *e = strstr(d->msg[i], ": error: ");
		if (e)
			return e + 9;
	}
	return NULL;
}

/* "stopped_by": what, then the cause said on stderr (its first 600 characters) */
static void put_stopped_by(vm_run *r, const char *what, const char *why)
{
	char buf[1024];
	if (why)
		snprintf(buf, sizeof buf, "%s: %.600s%s", what, why, strlen(why) > 600 ? "..." : "");
	else
		snprintf(buf, sizeof buf, "%s (stderr says where)", what);
	vm_summary_put_text(&r->sum, "stopped_by", buf);
}

/* What a stop request was, for stopped_by: the signal vmflow run caught (it sets *stop to
 * its number), else a caller's request (the Python session's, a test's) */
static const char *stop_what(const vm_run *r)
{
	switch (r->o.stop ? *r->o.stop : 0) {
	case SIGINT: return "SIGINT (Ctrl-C)";
	case SIGTERM: return "SIGTERM";
	case SIGHUP: return "SIGHUP (its terminal closed)";
	case SIGPIPE: return "SIGPIPE (the reader of its output gone)";
	}
	return "a stop request";
}

int vm_run_finish(vm_run *r, int rc, vm_diag *d)
{
	const int n0 = d->n, failing = rc != VM_OK && rc != VM_EINTERRUPT;
	/* ended before the last stage's end: by --max-steps (cut), or by the caller of a
	 * session closing it early */
	int early = r->ctx.t < r->ctx.t_end;
	int cut = r->o.limit_steps && max_steps_reached(r) && early;
	/* a finished run checkpoints its end, so --resume redoes only the wrap-up below; a
	 * run cut by --max-steps its stop, so --resume continues from there (checkpointed
	 * before the stop is noted in the summary: the run it continues is not stopped) */
	if (rc == VM_OK && r->o.outdir && r->pl->ckpt.enabled && !r->o.no_checkpoints &&
	    (!early || cut) && !(rc = vm_run_watchdog(r, d, 1)))
		rc = vm_ckpt_write(r, d);
	if (cut)
		report_cut(r, d);
	else if (early && rc == VM_OK)
		vm_summary_put_text(&r->sum, "stopped_by", "closed before the end");
	if (r->defects > 1)
		vm_diag_add(d, "%s: note: %ld watchdog checks found a self-intersecting cell (the "
			    "first is above; watchdog_defects in summary.json)", r->pl->file,
			    r->defects);
	/* whatever happened, observers flush and the last good state is written */
	r->final = 1;
	/* a broken mesh or a failed step is not sampled: observers keep what they had */
	int sound = rc == VM_OK || rc == VM_EINTERRUPT;
	int orc = sound ? observe(r, d, 1) : VM_OK;
	if (!rc) /* a last sample that cannot be written fails the run */
		rc = orc;
	if (!sound)
		vm_run_keep_last_good(r, d);
	for (int i = 0; i < r->nobs; i++) {
		int frc = vm_inst_finish(r, d, &r->obs[i]);
		if (!rc)
			rc = frc;
	}
	r->nobs = 0;
	/* the observers' figures are in: a summary short of some is not the run's */
	if (r->sum.lost && (rc == VM_OK || rc == VM_EINTERRUPT)) {
		vm_diag_add(d, "%s: error: out of memory: values of the summary were lost",
			    r->pl->file);
		rc = VM_ENOMEM;
	}
	if (r->o.outdir) {
		char msg[1500];
		if (r->t1log && (fflush(r->t1log) || ferror(r->t1log))) {
			vm_diag_add(d, "%s: error: cannot write %s/t1.csv (disk full?)", r->pl->file,
				    r->o.outdir);
			rc = rc ? rc : VM_EIO;
		}
		/* a tangled mesh is replaced by the last sound one; after a failed step the
		 * positions are sound but forces may not be: then they are left out */
		char wmsg[1024];
		const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
		int use_good = r->good && (r->tangled || (!sound && vm_watchdog_check(
					     r->m, r->area0, r->pl->watchdog.area_tolerance,
					     t1->threshold, t1->turnover, wmsg, sizeof wmsg)));
		const vm_mesh *fm = use_good ? r->good : r->m;
		double ft = use_good ? r->good_t : r->ctx.t;
		int src = vm_run_write_state(r, "state_final.json", fm, ft, msg, sizeof msg);
		if (src) {
			vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
			rc = rc ? rc : src == VM_ENOMEM ? src : VM_EIO;
		}
		/* stopped by its machine, not by the run: out of memory, a file it could not
		 * write (a disk full): "interrupted" like a signal, as a rerun in a sound
		 * machine goes on from the checkpoint; "failed" is an error of the run's own (a
		 * defect, a step, a plugin), which a rerun repeats and a sweep keeps as the
		 * run's result, and so is a file that is there and cannot be read (VM_EREAD:
		 * not a regular file, changed while read): a rerun reads it again. stopped_by
		 * names the file (the error that ended the run, as stderr said it). */
		int machine = rc == VM_ENOMEM || rc == VM_EIO;
		const char *why = cause(d, n0, failing);
		if (rc == VM_EREAD)
			put_stopped_by(r, "a file that could not be read", why);
		else if (rc == VM_EINTERRUPT) { /* after its checkpoint: a resume does not carry it */
			char ts[32], buf[256];
			snprintf(buf, sizeof buf, "%s at step %ld, t = %s", stop_what(r), r->ctx.step,
				 vm_time_str(ts, sizeof ts, r->ctx.t, r->ctx.dt));
			vm_summary_put_text(&r->sum, "stopped_by", buf);
		} else if (rc && !machine) /* the watchdog's stop, a failed step, a plugin's error */
			put_stopped_by(r, "an error of the run's own (a rerun repeats it)", why);
		if (machine) {
			put_stopped_by(r, rc == VM_ENOMEM ? "out of memory"
					  : "a file that could not be written (disk full?)", why);
			char ck[4200];
			snprintf(ck, sizeof ck, "%s/checkpoint", r->o.outdir);
			int have = access(ck, F_OK) == 0;
			vm_diag_add(d, "%s: note: stopped by the machine (%s), not by the run: %s%s",
				    r->pl->file, rc == VM_ENOMEM ? "out of memory" : "a file it "
				    "could not write", have ? "the last checkpoint is intact: "
				    "once there is room, continue with: vmflow run --resume "
				    : "there is no checkpoint: once there is room, run it again "
				      "(--overwrite)", have ? r->o.outdir : "");
		}
		/* last: summary.json's "finished" is a sweep's mark that the run is done */
		int wrc = write_summary(r, rc == VM_EINTERRUPT || machine ? "interrupted"
					  : rc                           ? "failed"
					  : early                        ? "stopped"
									 : "finished", msg, sizeof msg);
		if (wrc) {
			vm_diag_add(d, "%s: error: %s/summary.json: %s", r->pl->file, r->o.outdir,
				    msg);
			rc = rc ? rc : wrc;
		}
	}
	return rc;
}
