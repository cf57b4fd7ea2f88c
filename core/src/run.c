/* The event loop: owns the mesh and the run state, drives stages, the integrator, the
 * T1 pass and the observers. One time step, file by file, is in docs/architecture.md. */
#include <errno.h>
#include <malloc.h>
#include <stdarg.h>
#include <stdlib.h>
#include <float.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "run_state.h"
#include "vmflow/lattice.h"
#include "vmflow/output.h"
#include "vmflow/t1.h"

double vm_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int vm_mkdir_p(const char *path)
{
	char buf[4096];
	snprintf(buf, sizeof buf, "%s", path);
	for (char *p = buf + 1; *p; p++)
		if (*p == '/') {
			*p = 0;
			if (mkdir(buf, 0777) && errno != EEXIST)
				return -1;
			*p = '/';
		}
	if (mkdir(buf, 0777) && errno != EEXIST)
		return -1;
	return 0;
}

static int host_error(vm_ctx *ctx, const char *fmt, ...)
{
	vm_run *r = ctx->core;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(r->err, sizeof r->err, fmt, ap);
	va_end(ap);
	return VM_EPLUGIN;
}

static void host_log(vm_ctx *ctx, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof buf, fmt, ap);
	va_end(ap);
	fprintf(stderr, "vmflow: %s: %s\n", ctx->plugin_name ? ctx->plugin_name : "core", buf);
}

static void *host_alloc(size_t n)
{
	return calloc(1, n);
}

double vm_run_summary_num(const vm_run *r, const char *key)
{
	for (int i = 0; i < r->nsum; i++)
		if (!strcmp(r->skeys[i], key))
			return atof(r->svals[i]);
	return NAN;
}

void vm_run_summary_put(vm_run *r, const char *key, const char *json)
{
	for (int i = 0; i < r->nsum; i++)
		if (!strcmp(r->skeys[i], key)) {
			free(r->svals[i]);
			r->svals[i] = strdup(json);
			return;
		}
	char **k = realloc(r->skeys, (r->nsum + 1) * sizeof(char *));
	char **v = k ? realloc(r->svals, (r->nsum + 1) * sizeof(char *)) : NULL;
	if (k)
		r->skeys = k;
	if (!v)
		return;
	r->svals = v;
	r->skeys[r->nsum] = strdup(key);
	r->svals[r->nsum++] = strdup(json);
}

static void host_summary(vm_ctx *ctx, const char *key, double value)
{
	char buf[64];
	if (isfinite(value))
		snprintf(buf, sizeof buf, "%.17g", value);
	else
		snprintf(buf, sizeof buf, "null");
	vm_run_summary_put(ctx->core, key, buf);
}

static void host_summary_text(vm_ctx *ctx, const char *key, const char *value)
{
	char buf[1024];
	size_t k = 0;
	buf[k++] = '"';
	for (const char *p = value; *p && k < sizeof buf - 4; p++) {
		if (*p == '"' || *p == '\\')
			buf[k++] = '\\';
		buf[k++] = (unsigned char)*p < 32 ? ' ' : *p;
	}
	buf[k++] = '"';
	buf[k] = 0;
	vm_run_summary_put(ctx->core, key, buf);
}

static const vm_host host = {host_error, host_log,     host_alloc,
			     free,       host_summary, host_summary_text};

vm_outdir *vm_run_outdir(vm_run *r)
{
	return r->out;
}

/* A state file of the run folder, with forces and velocities if they are finite;
 * VM_OK, or nonzero with the reason in msg. */
static int write_state(vm_run *r, const char *name, const vm_mesh *m, double t, char *msg,
		       int len)
{
	for (int with_fv = 1; with_fv >= 0; with_fv--) {
		FILE *f = vm_outdir_create(r->out, name, msg, len);
		if (!f)
			return VM_EIO;
		int rc = vm_state_fwrite(f, m, t, with_fv);
		if (rc == VM_ENUMERIC) {
			vm_outdir_discard(r->out, f);
			snprintf(msg, len, "%s/%s: the state holds a non-finite value",
				 r->o.outdir, name);
			continue;
		}
		if (rc) {
			vm_outdir_discard(r->out, f);
			snprintf(msg, len, "cannot write %s/%s (disk full?)", r->o.outdir, name);
			return rc;
		}
		return vm_outdir_commit(r->out, f, 0, msg, len);
	}
	return VM_ENUMERIC;
}

static int write_summary(vm_run *r, const char *status, char *msg, int len)
{
	double wall = vm_now() - r->wall0;
	host_summary_text(&r->ctx, "status", status);
	host_summary(&r->ctx, "seed", (double)r->pl->seed);
	host_summary(&r->ctx, "time", r->ctx.t);
	host_summary(&r->ctx, "steps", (double)r->ctx.step);
	host_summary(&r->ctx, "t1_count", (double)r->ctx.t1_count);
	host_summary(&r->ctx, "wall_seconds", wall);
	host_summary(&r->ctx, "steps_per_second",
		     wall > 0 ? (r->ctx.step - r->step_begin) / wall : 0);
	host_summary(&r->ctx, "cells", r->m->nc);
	host_summary(&r->ctx, "vertices", r->m->nv);
	FILE *f = vm_outdir_create(r->out, "summary.json", msg, len);
	if (!f)
		return VM_EIO;
	fputs("{\"vmflow_summary\": 1", f);
	for (int i = 0; i < r->nsum; i++)
		fprintf(f, ",\n \"%s\": %s", r->skeys[i], r->svals[i]);
	fputs("}\n", f);
	return vm_outdir_commit(r->out, f, 0, msg, len);
}

vm_mesh *vm_run_mesh(vm_run *r)
{
	return r->m;
}

vm_ctx *vm_run_ctx(vm_run *r)
{
	return &r->ctx;
}

const vm_run_timing *vm_run_timing_get(vm_run *r)
{
	r->tm.steps = r->ctx.step;
	r->tm.t1_count = r->ctx.t1_count;
	return &r->tm;
}

/* Report a failing plugin call: where it is configured, what it said. */
static int plugin_fail(vm_run *r, vm_diag *d, const vm_slot *s, const char *what, int rc)
{
	vm_diag_add(d, "%s: error: %s (plugin %s) %s failed at step %ld, t = %g: %s", s->where,
		    s->path, s->p->name, what, r->ctx.step, r->ctx.t,
		    r->err[0] ? r->err : vm_strerror(rc));
	r->err[0] = 0;
	return rc ? rc : VM_EPLUGIN;
}

static int inst_init(vm_run *r, vm_diag *d, inst *in, const vm_slot *s)
{
	in->slot = s;
	in->state = NULL;
	r->ctx.plugin_name = s->p->name;
	int rc = s->p->init ? s->p->init(&in->state, s->cfg, &r->ctx) : VM_OK;
	if (rc) {
		if (in->state && s->p->finalize)
			s->p->finalize(in->state);
		in->state = NULL;
		return plugin_fail(r, d, s, "init", rc);
	}
	in->live = 1;
	in->last = -1;
	return VM_OK;
}

static int inst_finish(vm_run *r, vm_diag *d, inst *in)
{
	int rc = VM_OK;
	if (!in->live)
		return rc;
	r->ctx.plugin_name = in->slot->p->name;
	if (in->slot->p->kind == VM_KIND_OBSERVER && in->slot->p->finish) {
		rc = in->slot->p->finish(in->state, &r->ctx);
		if (rc)
			plugin_fail(r, d, in->slot, "finish", rc);
	}
	if (in->slot->p->finalize)
		in->slot->p->finalize(in->state);
	in->live = 0;
	in->state = NULL;
	return rc;
}

/* Keep an instance whose resolved config did not change; otherwise start it anew. */
static int inst_switch(vm_run *r, vm_diag *d, inst *in, const vm_slot *s)
{
	if (in->live && !strcmp(in->slot->canon, s->canon)) {
		in->slot = s;
		return VM_OK;
	}
	inst_finish(r, d, in);
	int rc = inst_init(r, d, in, s);
	if (!rc && s->p->kind == VM_KIND_DISSIPATION && s->p->topology) {
		r->ctx.t1_edges = NULL;
		r->ctx.n_t1_edges = 0;
		rc = s->p->topology(in->state, &r->ctx);
		if (rc)
			return plugin_fail(r, d, s, "topology", rc);
	}
	return rc;
}

static int switch_list(vm_run *r, vm_diag *d, inst **arr, int *n, int *cap, const vm_slot *s,
		       int ns)
{
	if (ns > *cap) {
		inst *na = realloc(*arr, ns * sizeof(inst));
		if (!na)
			return VM_ENOMEM;
		memset(na + *cap, 0, (ns - *cap) * sizeof(inst));
		*arr = na;
		*cap = ns;
	}
	for (int i = ns; i < *n; i++)
		inst_finish(r, d, &(*arr)[i]);
	for (int i = 0; i < ns; i++) {
		int rc = inst_switch(r, d, &(*arr)[i], &s[i]);
		if (rc)
			return rc;
	}
	*n = ns;
	return VM_OK;
}

static int enter_stage(vm_run *r, vm_diag *d, int s)
{
	const vm_stage *st = &r->pl->stages[s];
	r->stage = s;
	r->ctx.stage = s;
	r->ctx.stage_name = st->name;
	r->ctx.stage_t0 = r->ctx.t;
	r->ctx.stage_t1 = st->until;
	r->ctx.dt = st->integrator.dt;
	int rc = switch_list(r, d, &r->forces, &r->nforces, &r->cap_forces, st->forces,
			     st->nforces);
	if (!rc)
		rc = inst_switch(r, d, &r->dissipation, &st->dissipation);
	if (!rc)
		rc = inst_switch(r, d, &r->integrator, &st->integrator);
	if (!rc)
		rc = switch_list(r, d, &r->obs, &r->nobs, &r->cap_obs, st->observers,
				 st->nobservers);
	return rc;
}

/* The force at positions x into f (zeroed first), E into *energy: every force plugin, or
 * only forces[only] when only >= 0 (to find which one gave a non-finite force). The
 * geometry is computed once and shared; the cell coefficients of all plugins that give
 * them are applied in one pass. */
static int forces_eval(vm_run *r, const double *x, double *f, double *energy, int only)
{
	vm_mesh *m = r->m;
	memset(f, 0, 2 * (size_t)m->nv * sizeof(double));
	double e = 0;
	/* what the force plugins need of the geometry, and whether any gives coefficients */
	int ncoef = 0;
	r->geom.want_shape = 0;
	for (int i = 0; i < r->nforces; i++) {
		const vm_plugin *p = r->forces[i].slot->p;
		if (only >= 0 && i != only)
			continue;
		ncoef += vm_plugin_cell_forces(p) != NULL;
		r->geom.want_shape |= p->abi_minor >= 3 && (p->geom_needs & VM_GEOM_SHAPE);
	}
	if (vm_geom_eval(&r->geom, m, x) || (ncoef && vm_cell_coef_reset(&r->coef, m->nc))) {
		snprintf(r->err, sizeof r->err, "out of memory for the cell geometry");
		return VM_ENOMEM;
	}
	r->ctx.geom = &r->geom;
	for (int i = 0; i < r->nforces; i++) {
		const vm_plugin *p = r->forces[i].slot->p;
		if (only >= 0 && i != only)
			continue;
		r->ctx.plugin_name = p->name;
		int rc = vm_plugin_cell_forces(p)
				 ? p->cell_forces(r->forces[i].state, &r->ctx, &r->coef, &e)
				 : p->compute(r->forces[i].state, &r->ctx, x, f, &e);
		if (rc) {
			if (!r->err[0])
				snprintf(r->err, sizeof r->err, "%s", vm_strerror(rc));
			char tmp[2048];
			snprintf(tmp, sizeof tmp, "%s: %s", r->forces[i].slot->path, r->err);
			snprintf(r->err, sizeof r->err, "%s", tmp);
			r->ctx.geom = NULL;
			return rc;
		}
	}
	if (ncoef)
		vm_cell_coef_apply(&r->coef, &r->geom, m, f);
	r->ctx.geom = NULL;
	*energy = e;
	return VM_OK;
}

/* After a non-finite value at coordinate i: say which plugin gave it. Each force plugin is
 * evaluated alone at x (the failure path only; the step is lost anyway); if all give
 * finite forces there, the dissipation solve made the velocity non-finite. */
static int blame_nonfinite(vm_run *r, const double *x, const double *f, int i)
{
	const vm_mesh *m = r->m;
	int v = i / 2, cell = m->vcell[VM_MAXDEG * v];
	const vm_slot *culprit = NULL;
	if (!isfinite(f[i])) {
		double *g = malloc(2 * (size_t)m->nv * sizeof(double)), e;
		for (int k = 0; g && k < r->nforces && !culprit; k++)
			if (!forces_eval(r, x, g, &e, k) && !isfinite(g[i]))
				culprit = r->forces[k].slot;
		free(g);
		r->err[0] = 0;
	} else {
		culprit = r->dissipation.slot;
	}
	snprintf(r->err, sizeof r->err,
		 "non-finite %s at vertex %d of cell %d, from %s (plugin %s) (likely cause: the "
		 "time step is too large, or the activity too high for this mesh)",
		 isfinite(f[i]) ? "velocity" : "force", v, cell, culprit ? culprit->path : "forces",
		 culprit ? culprit->p->name : "?");
	return VM_ENUMERIC;
}

/* f and v at positions x: sum of every force plugin, then the dissipation solve. */
static int rhs_eval(void *data, const double *x, double *f, double *v)
{
	vm_run *r = data;
	vm_mesh *m = r->m;
	double w0 = vm_now();
	int rc = forces_eval(r, x, f, &r->ctx.energy, -1);
	if (rc)
		return rc;
	r->ctx.plugin_name = r->dissipation.slot->p->name;
	double w1 = vm_now();
	r->tm.forces += w1 - w0;
	rc = r->dissipation.slot->p->solve(r->dissipation.state, &r->ctx, f, v);
	r->tm.solve += vm_now() - w1;
	if (rc) {
		char tmp[2048];
		snprintf(tmp, sizeof tmp, "dissipation: %s", r->err[0] ? r->err : vm_strerror(rc));
		snprintf(r->err, sizeof r->err, "%s", tmp);
		return rc;
	}
	/* never let a non-finite value reach the positions or the outputs: |x| <= DBL_MAX
	 * is false exactly for inf and NaN; one pass of compares and integer ors (no chain
	 * of dependent operations) over v, which a non-finite force makes non-finite too
	 * (v = 0 only on fixed vertices, whose force no one reads), a second pass only to
	 * name the culprit */
	int nonfinite = 0;
	for (int i = 0; i < 2 * m->nv; i++)
		nonfinite |= !(fabs(v[i]) <= DBL_MAX);
	if (!nonfinite)
		return VM_OK;
	/* a non-finite force anywhere makes velocities non-finite everywhere through the
	 * solve: the force is the cause if there is one */
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(f[i]))
			return blame_nonfinite(r, x, f, i);
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(v[i]))
			return blame_nonfinite(r, x, f, i);
	return VM_ENUMERIC;
}

static int boundary_veto(void *data, int e)
{
	vm_run *r = data;
	const vm_plugin *p = r->boundary.slot->p;
	return p->veto ? p->veto(r->boundary.state, &r->ctx, e) : 0;
}

static void t1_done(void *data, int e, const vm_t1_cells *c)
{
	vm_run *r = data;
	r->ctx.t1_count++;
	if (r->nchg + 2 > r->capchg) {
		int cap = r->capchg ? 2 * r->capchg : 64;
		int *n = realloc(r->chg, cap * sizeof(int));
		if (n) {
			r->chg = n;
			r->capchg = cap;
		}
	}
	if (r->nchg + 2 <= r->capchg) {
		r->chg[r->nchg++] = c->e1;
		r->chg[r->nchg++] = c->e2;
	}
	if (r->t1log)
		fprintf(r->t1log, "%.10g,%ld,%d,%d,%d,%d,%d,%d,%d\n", r->ctx.t, r->ctx.step, e,
			r->m->edge[2 * e], r->m->edge[2 * e + 1], c->c1, c->c2, c->c3, c->c4);
}

int vm_run_eval(vm_run *r, vm_diag *d)
{
	int rc = rhs_eval(r, r->m->x, r->m->f, r->m->v);
	if (rc)
		vm_diag_add(d, "%s: error: evaluating forces and velocities at t = %g: %s",
			    r->pl->file, r->ctx.t, r->err);
	r->err[0] = 0;
	return rc;
}

/* The origin of the stage's sampling grid: observers sample at origin + k every dt. It is
 * t = 0 whenever the stage starts on the dt grid from t = 0, so a run started from a state
 * samples at the same times as one started from t = 0; a stage that starts off it (a state
 * at t = 168.6 with dt = 0.16) has its grid start with the stage, so that its observers
 * still sample every `every` steps. */
static double grid_origin(const vm_ctx *c)
{
	double n = c->stage_t0 / c->dt;
	return fabs(n - nearbyint(n)) <= 1e-9 * fmax(1, fabs(n)) ? 0 : c->stage_t0;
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

/* A vertex that moved farther than watchdog.max_move in one step: the integrator is past
 * its stability limit (or about to be). Names the vertex, its cell and the move. */
static int check_moves(vm_run *r, double dt, vm_diag *d)
{
	const vm_mesh *m = r->m;
	const double *v = m->v;
	/* one pass of compares and integer ors: a move beyond the limit, or NaN (for which
	 * <= is false); the culprit is looked for only then */
	double lim = r->pl->watchdog.max_move, lim2 = (lim / dt) * (lim / dt), top = 0;
	int bad = 0;
	for (int i = 0; i < m->nv; i++) {
		double s2 = v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
		bad |= !(s2 <= lim2);
		top = s2 > top ? s2 : top;
	}
	/* v is the step's mean velocity (plugin.h): no vertex moved farther (T1 pass) */
	r->step_move = sqrt(top) * dt;
	if (!bad)
		return VM_OK;
	double worst = -1;
	int at = 0; /* the culprit, for the message */
	for (int i = 0; i < m->nv; i++) {
		double s2 = v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
		if (!(s2 <= worst)) {
			worst = s2;
			at = i;
			if (!isfinite(s2))
				break;
		}
	}
	r->tangled = 1; /* this step's positions are not to be trusted: keep the last good */
	vm_diag_add(d, "%s: error: step %ld, t = %g (stage '%s'): unstable: vertex %d of cell %d "
		    "moved %.3g in one step (watchdog.max_move = %g); likely cause: dt = %g is "
		    "beyond the stability limit of %s with %s dissipation (docs/integrators.md "
		    "lists the largest stable dt), or the activity is too high for this mesh",
		    r->pl->file, r->ctx.step + 1, r->ctx.t, r->ctx.stage_name, at,
		    m->vcell[VM_MAXDEG * at], sqrt(worst) * dt, lim, dt,
		    r->integrator.slot->p->name, r->dissipation.slot->p->name);
	return VM_ENUMERIC;
}

int vm_run_step(vm_run *r, vm_diag *d)
{
	vm_mesh *m = r->m;
	vm_rhs rhs = {rhs_eval, r};
	double dt = r->ctx.dt;
	if (r->ctx.t >= r->next_event - 1e-9 * dt)
		r->next_event = next_event(r);
	r->ctx.dt_max = r->next_event - r->ctx.t;
	r->ctx.plugin_name = r->integrator.slot->p->name;
	int rc = r->integrator.slot->p->step(r->integrator.state, &r->ctx, &rhs, &dt);
	if (rc) {
		vm_diag_add(d, "%s: error: step %ld, t = %g (stage '%s'): %s", r->pl->file,
			    r->ctx.step + 1, r->ctx.t, r->ctx.stage_name,
			    r->err[0] ? r->err : vm_strerror(rc));
		r->err[0] = 0;
		return rc;
	}
	if ((rc = check_moves(r, dt, d)))
		return rc;
	r->last_dt = dt;
	vm_mesh_wrap(m);
	r->ctx.step++;
	r->ctx.t += dt;
	const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
	if (t1->enabled) {
		double w0 = vm_now();
		r->nchg = 0;
		r->t1list.skin = t1->skin;
		int n = t1->skin > 0 ? vm_t1_pass_listed(m, &r->t1list, r->step_move, t1->threshold,
							 t1->new_length, boundary_veto, r, t1_done,
							 r)
				     : vm_t1_pass(m, t1->threshold, t1->new_length, boundary_veto, r,
						  t1_done, r);
		double w1 = vm_now();
		r->tm.t1 += w1 - w0;
		if (n < 0) {
			vm_diag_add(d, "%s: error: T1 pass at step %ld: %s", r->pl->file,
				    r->ctx.step, vm_strerror(n));
			return n;
		}
		if (n > 0 && r->dissipation.slot->p->topology) {
			r->ctx.t1_edges = r->nchg == 2 * n ? r->chg : NULL;
			r->ctx.n_t1_edges = r->nchg;
			rc = r->dissipation.slot->p->topology(r->dissipation.state, &r->ctx);
			r->ctx.t1_edges = NULL;
			r->tm.topology += vm_now() - w1;
			if (rc)
				return plugin_fail(r, d, r->dissipation.slot, "topology", rc);
		}
	}
	return VM_OK;
}

static int observe(vm_run *r, vm_diag *d, int force_all)
{
	if (!r->o.outdir)
		return VM_OK;
	double w0 = vm_now();
	double tol = 1e-6 * r->ctx.dt;
	double g0 = grid_origin(&r->ctx);
	long kabs = (long)llround((r->ctx.t - g0) / r->ctx.dt);
	for (int i = 0; i < r->nobs; i++) {
		const vm_slot *s = r->obs[i].slot;
		if (!force_all &&
		    (kabs % s->every || fabs(r->ctx.t - (g0 + kabs * r->ctx.dt)) > tol))
			continue;
		if (r->obs[i].last == r->ctx.step)
			continue;
		if (r->ctx.t < s->window.t0 - tol || r->ctx.t > s->window.t1 + tol)
			continue;
		r->ctx.window_t0 = s->window.t0;
		r->ctx.window_t1 = s->window.t1;
		r->ctx.interval = s->every * r->ctx.dt;
		r->ctx.plugin_name = s->p->name;
		int rc = s->p->sample(r->obs[i].state, &r->ctx);
		if (rc)
			return plugin_fail(r, d, s, "sample", rc);
		r->obs[i].last = r->ctx.step;
	}
	r->tm.observers += vm_now() - w0;
	return VM_OK;
}

int vm_run_observe(vm_run *r, vm_diag *d)
{
	return observe(r, d, 0);
}

int vm_run_observe_all(vm_run *r, vm_diag *d)
{
	return observe(r, d, 1);
}

int vm_run_enter_stage(vm_run *r, vm_diag *d, int s)
{
	return enter_stage(r, d, s);
}

double vm_run_last_step(const vm_run *r, double *next_event)
{
	if (next_event)
		*next_event = r->next_event;
	return r->last_dt;
}

static void progress(vm_run *r, int done)
{
	double now = vm_now();
	if (!r->o.progress || (!done && now - r->last_progress < 0.5))
		return;
	r->last_progress = now;
	double el = now - r->wall0, t0 = r->t_begin;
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

/* A factor refresh allocates and frees a few hundred kB. By default glibc maps blocks
 * that large afresh (above 128 kB) and hands the top of the heap back to the kernel, so
 * every refresh faults its pages in again: on the 48 x 14 channel a CHOLMOD factorization
 * took 0.62 ms that way and 0.17 ms with the memory kept (standalone, 2026-12). The
 * setting is the process's; a simulation run is what the process is for. */
static void keep_freed_memory(void)
{
#ifdef M_MMAP_THRESHOLD
	static int done;
	if (done++)
		return;
	mallopt(M_MMAP_THRESHOLD, 64 << 20);
	mallopt(M_TRIM_THRESHOLD, 128 << 20);
#endif
}

/* A fixed-step integrator's stage is a whole number of steps, at least one: the run
 * would otherwise end a stage at a time other than its `until` (dt = 0.3 in a stage of
 * 1 took 3 steps to t = 0.9 and called it 1) or not at all (dt longer than the stage).
 * Stages from `first` on are checked, the first from the run's start time t. An adaptive
 * integrator (VM_PLUGIN_ADAPTIVE) lands on each stage end by itself. */
static int check_stage_steps(const vm_pipeline *pl, int first, double t, vm_diag *d)
{
	int nerr = 0;
	for (int s = first; s < pl->nstages; s++) {
		const vm_stage *st = &pl->stages[s];
		double t0 = s == first ? t : pl->stages[s - 1].until, dt = st->integrator.dt;
		double n = (st->until - t0) / dt, k = nearbyint(n);
		if (vm_plugin_flags(st->integrator.p) & VM_PLUGIN_ADAPTIVE)
			continue;
		if (n > VM_STEPS_MAX) {
			vm_diag_add(d, "%s: error: stages[%d] ('%s'): from t = %.10g to %.10g is %.3g "
				    "steps of dt = %g, more than %g", st->integrator.where, s,
				    st->name, t0, st->until, n, dt, VM_STEPS_MAX);
			nerr++;
		} else if (k < 1 || fabs(n - k) > 1e-9 * k) {
			double lo = t0 + floor(n) * dt, hi = t0 + ceil(n) * dt;
			char alt[256];
			if (floor(n) >= 1)
				snprintf(alt, sizeof alt, "until %.10g or %.10g would be", lo, hi);
			else
				snprintf(alt, sizeof alt, "until %.10g would be one", hi);
			vm_diag_add(d, "%s: error: stages[%d] ('%s'): from t = %.10g to %.10g is %.6g "
				    "steps of dt = %g; a fixed-step integrator needs a whole number of "
				    "steps, at least one (%s; or another dt)", st->integrator.where, s,
				    st->name, t0, st->until, n, dt, alt);
			nerr++;
		}
	}
	return nerr ? VM_ECONFIG : VM_OK;
}

/* The bytes a run on nv vertices and nc cells holds at least, to refuse a tissue that
 * cannot fit before building it: the mesh (twice with the watchdog, which keeps the last
 * sound one), the shared cell geometry (area, perimeter, shape sums; a junction vector and
 * inverse length per cell corner, ~3 per vertex) and force coefficients, and, when a stage's
 * dissipation plugin keeps a matrix, its factor: 32 log2(nv) bytes per vertex, measured
 * for friction_matrix's LDL' on hexagonal tissues of 100^2 to 400^2 cells (peak RSS,
 * internal less substrate). Plugins' own arrays (integrator stages, observers) come on top:
 * this is a floor, not a forecast. */
static double run_bytes(const vm_pipeline *pl, double nv, double nc, int stride)
{
	double b = vm_mesh_bytes(nv, nc, stride) * (pl->watchdog.enabled ? 2 : 1);
	b += nc * (sizeof(int) + 5 * sizeof(double) + 5 * sizeof(double));
	b += 3 * nv * 3 * sizeof(double);
	for (int k = 0; k < pl->nstages; k++)
		if (pl->stages[k].dissipation.p && pl->stages[k].dissipation.p->topology) {
			b += 32 * nv * log2(nv > 2 ? nv : 2);
			break;
		}
	return b;
}

int vm_run_create(vm_run **out, vm_pipeline *pl, const vm_run_opts *o, vm_diag *d)
{
	keep_freed_memory();
	vm_run *r = calloc(1, sizeof *r);
	char err[1024];
	int rc;
	r->pl = pl;
	r->o = *o;
	r->ctx.host = &host;
	r->ctx.core = r;
	r->ctx.rng = &r->rng;
	r->ctx.outdir = o->outdir;
	r->ctx.t_end = pl->stages[pl->nstages - 1].until;
	r->wall0 = r->last_ckpt = vm_now(); /* vm_run_execute starts the clocks again */
	vm_rng_seed(&r->rng, (uint64_t)pl->seed);
	const vm_stage *st0 = &pl->stages[0];

	/* the boundary first: it shapes the tissue */
	rc = inst_init(r, d, &r->boundary, &st0->boundary);
	if (rc)
		goto fail;
	vm_tissue_opts to = {.periodic_x = 1, .periodic_y = 1, .nx = pl->tissue.nx,
			     .ny = pl->tissue.ny};
	const char *state = o->state_override ? o->state_override
			    : pl->tissue.from_state ? pl->tissue.state
						    : NULL;
	to.from_state = state != NULL || o->resume;
	const vm_plugin *bp = st0->boundary.p;
	if (bp->prepare && (rc = bp->prepare(r->boundary.state, &to))) {
		plugin_fail(r, d, &st0->boundary, "prepare", rc);
		goto fail;
	}
	if (o->resume) {
		/* the folder is locked before anything of it is read: a run still writing
		 * there is refused at once */
		rc = vm_outdir_open(&r->out, o->outdir, VM_OUT_RESUME, d);
		if (!rc)
			rc = vm_ckpt_read_state(r, d);
		if (rc)
			goto fail;
	} else if (state) {
		double t0 = 0;
		err[0] = 0;
		rc = vm_state_read(state, &r->m, &t0, err, sizeof err);
		if (rc) {
			vm_state_diag(d, state, err[0] ? err : vm_strerror(rc));
			goto fail;
		}
		r->ctx.t = t0;
		/* the mesh is in memory (the reader judged it); the rest is still to come */
		char what[128];
		snprintf(what, sizeof what, "a run on its %d vertices", r->m->nv);
		rc = vm_mem_check(run_bytes(pl, r->m->nv, r->m->nc, r->m->cstride) -
					  vm_mesh_bytes(r->m->nv, r->m->nc, r->m->cstride),
				  what, err, sizeof err);
		if (rc) {
			vm_diag_add(d, "%s: error: %s", state, err);
			goto fail;
		}
	} else {
		vm_lattice_spec ls = {to.nx, to.ny, pl->tissue.cell_area, to.periodic_y};
		const char *where = pl->tissue.where[0] ? pl->tissue.where : pl->file;
		long long nv, nc;
		vm_lattice_counts(&ls, &nv, &nc);
		char what[128];
		snprintf(what, sizeof what, "a %d x %d lattice (%lld vertices)", ls.nx, ls.ny, nv);
		err[0] = 0;
		rc = VM_OK; /* past the mesh's indices, vm_lattice_hex says so */
		if (nv <= VM_MESH_MAX_VERTICES)
			rc = vm_mem_check(run_bytes(pl, nv, nc, VM_LATTICE_STRIDE), what, err,
					  sizeof err);
		if (!rc)
			rc = vm_lattice_hex(&r->m, &ls, err, sizeof err);
		if (rc) {
			vm_diag_add(d, "%s: error: tissue.cells: %s", where,
				    err[0] ? err : vm_strerror(rc));
			goto fail;
		}
	}
	r->ctx.mesh = r->m;
	r->ctx.plugin_name = bp->name;
	if (bp->setup && (rc = bp->setup(r->boundary.state, &r->ctx))) {
		plugin_fail(r, d, &st0->boundary, "setup", rc);
		goto fail;
	}
	vm_mesh_mark_walls(r->m);
	r->m->ntypes = 1;
	for (int c = 0; c < r->m->nc; c++)
		if (r->m->cell_type[c] + 1 > r->m->ntypes)
			r->m->ntypes = r->m->cell_type[c] + 1;
	if (!state && !o->resume)
		vm_mesh_perturb(r->m, pl->tissue.perturb, &r->rng);
	rc = vm_mesh_validate(r->m, err, sizeof err);
	if (!rc)
		rc = vm_mesh_check_tiling(r->m, err, sizeof err);
	if (rc) {
		vm_diag_add(d, "%s: error: the starting mesh is invalid: %s", state ? state : pl->file,
			    err);
		goto fail;
	}
	if (!o->resume && !(r->ctx.t >= 0 && r->ctx.t <= VM_TIME_MAX)) {
		vm_diag_add(d, "%s: error: the state's time is %g; expected 0 <= time <= %g",
			    state ? state : pl->file, r->ctx.t, VM_TIME_MAX);
		rc = VM_ESTATE;
		goto fail;
	}
	if (r->ctx.t >= r->ctx.t_end && !o->resume && !o->eval_only) {
		vm_diag_add(d, "%s: error: the state starts at t = %g, after the last stage ends "
			    "(t = %g)", pl->file, r->ctx.t, r->ctx.t_end);
		rc = VM_ECONFIG;
		goto fail;
	}
	if (!o->resume) {
		r->stage = 0;
		while (r->stage < pl->nstages - 1 && pl->stages[r->stage].until <= r->ctx.t)
			r->stage++;
		if (!o->eval_only && (rc = check_stage_steps(pl, r->stage, r->ctx.t, d)))
			goto fail;
	}
	if (o->outdir && !o->resume) {
		rc = vm_outdir_open(&r->out, o->outdir,
				    o->overwrite ? VM_OUT_OVERWRITE : VM_OUT_NEW, d);
		if (rc)
			goto fail;
		FILE *f = vm_outdir_create(r->out, "pipeline.resolved.yaml", err, sizeof err);
		if (f)
			vm_pipeline_emit_resolved(pl, f);
		if (!f || vm_outdir_commit(r->out, f, 0, err, sizeof err)) {
			vm_diag_add(d, "%s: error: %s", o->outdir, err);
			rc = VM_EIO;
			goto fail;
		}
	}
	if (o->outdir && pl->stages[0].t1.log) {
		r->t1log = vm_outdir_stream(r->out, "t1.csv", o->resume, err, sizeof err);
		/* resuming: cut back to the checkpoint, what follows is redone */
		if (r->t1log && o->resume && vm_output_cut(r->t1log, r->t1log_offset)) {
			snprintf(err, sizeof err, "%s/t1.csv is shorter than at the checkpoint "
				 "(%ld bytes): it was changed since", o->outdir, r->t1log_offset);
			fclose(r->t1log);
			r->t1log = NULL;
		} else if (r->t1log && !o->resume) {
			fprintf(r->t1log, "time,step,junction,a,b,c1,c2,c3,c4\n");
		}
		if (!r->t1log) {
			vm_diag_add(d, "%s: error: %s", pl->file, err);
			rc = VM_EIO;
			goto fail;
		}
	}
	double t_saved = r->ctx.t, stage_t0 = r->ctx.stage_t0;
	r->ctx.resuming = o->resume;
	if (!o->resume)
		host_summary_text(&r->ctx, "pipeline", pl->file);
	rc = enter_stage(r, d, r->stage);
	if (o->resume) {
		r->ctx.stage_t0 = stage_t0;
		r->ctx.t = t_saved;
		if (!rc)
			rc = vm_ckpt_read_plugins(r, d);
	}
	r->ctx.resuming = 0;
	if (rc)
		goto fail;
	r->area0 = vm_mesh_total_area(r->m, r->m->x); /* what the watchdog holds the run to */
	*out = r;
	return VM_OK;
fail:
	/* a run that did not start leaves nothing behind: not even a folder a rerun would
	 * have to be told to overwrite */
	if (r->out && !o->resume)
		vm_outdir_remove_own(r->out, d);
	vm_run_free(r);
	return rc ? rc : VM_EINVAL;
}

/* Returns VM_OK or VM_EMESH after saying what is wrong; keeps the last sound mesh. */
static int watchdog(vm_run *r, vm_diag *d, int quiet)
{
	const vm_watchdog_opts *w = &r->pl->watchdog;
	if (!w->enabled)
		return VM_OK;
	double w0 = vm_now();
	char msg[1024];
	int bad = vm_watchdog_check(r->m, r->area0, w->area_tolerance, msg, sizeof msg);
	if (!bad) { /* keep it as the last good state, in place when it fits */
		if (!r->good || vm_mesh_assign(r->good, r->m)) {
			vm_mesh_free(r->good);
			if (vm_mesh_copy(&r->good, r->m))
				r->good = NULL;
		}
		r->good_t = r->ctx.t;
	}
	r->tm.watchdog += vm_now() - w0;
	if (!bad)
		return VM_OK;
	if (bad == 2 && !strcmp(w->on_defect, "warn")) {
		if (quiet) /* a resumed run's first look: the checkpoint counted it already */
			return VM_OK;
		/* the first is printed as it happens, the others counted (and the count said
		 * when the run ends): the same twist found again and again is no news */
		if (r->defects++ == 0)
			vm_diag_add(d, "%s: warning: mesh watchdog at step %ld, t = %g: %s "
				    "(watchdog.on_defect: warn: the run goes on; later ones are "
				    "counted in summary.json, watchdog_defects)", r->pl->file,
				    r->ctx.step, r->ctx.t, msg);
		host_summary(&r->ctx, "watchdog_defects", (double)r->defects);
		return VM_OK;
	}
	r->tangled = 1;
	vm_diag_add(d, "%s: error: mesh watchdog at step %ld, t = %g (stage '%s'): %s", r->pl->file,
		    r->ctx.step, r->ctx.t, r->ctx.stage_name, msg);
	return VM_EMESH;
}

int vm_run_watch(vm_run *r, vm_diag *d)
{
	if (!r->pl->watchdog.enabled || r->ctx.step % r->pl->watchdog.every)
		return VM_OK;
	return watchdog(r, d, 0);
}

/* After a failure: the last state the watchdog passed, for a look or a restart. */
static void keep_last_good(vm_run *r, vm_diag *d)
{
	if (!r->o.outdir || !r->good)
		return;
	char msg[1500];
	if (!write_state(r, "state_last_good.json", r->good, r->good_t, msg, sizeof msg))
		vm_diag_add(d, "%s: note: the last sound state (t = %g) is in "
			    "%s/state_last_good.json; the last checkpoint is intact", r->pl->file,
			    r->good_t, r->o.outdir);
	else
		vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
}

static int want_checkpoint(vm_run *r)
{
	const vm_ckpt_opts *c = &r->pl->ckpt;
	if (!r->o.outdir || !c->enabled)
		return 0;
	return r->ctx.step % c->every == 0 || vm_now() - r->last_ckpt >= 60 * c->minutes;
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
	host_summary_text(&r->ctx, "stopped_by", "--max-steps");
	if (names[0])
		host_summary_text(&r->ctx, "observers_not_sampled", names);
}

int vm_run_execute(vm_run *r, vm_diag *d)
{
	int rc = VM_OK;
	r->wall0 = r->last_ckpt = vm_now();
	r->t_begin = r->ctx.t; /* the ETA counts from here (a resumed run, a state) */
	r->step_begin = r->ctx.step;
	if (r->pl->watchdog.enabled && (rc = watchdog(r, d, r->o.resume)))
		return rc;
	if (!r->o.resume) { /* a resumed run restored f, v and its samples of this step */
		rc = vm_run_eval(r, d);
		if (!rc)
			rc = observe(r, d, 1);
	}
	for (int s = max_steps_reached(r) ? r->pl->nstages : r->stage; s < r->pl->nstages && !rc;
	     s++) {
		if (s != r->stage && (rc = enter_stage(r, d, s)))
			break;
		/* t = stage start + k dt, computed in whole steps so no drift accumulates and
		 * so that a run resumed in mid-stage gets the same doubles as an uninterrupted
		 * one; an adaptive integrator's steps add up, and land exactly on each event */
		double t0 = r->ctx.stage_t0, until = r->pl->stages[s].until, dt = r->ctx.dt;
		long nsteps = (long)llround((until - t0) / dt);
		long k = (long)llround((r->ctx.t - t0) / dt);
		int grid = 1;
		while (!rc && (grid ? k < nsteps : r->ctx.t < until - 1e-9 * dt)) {
			rc = vm_run_step(r, d); /* advances t by the step taken */
			if (rc)
				break;
			if (grid && r->last_dt == dt) {
				k++;
				r->ctx.t = k == nsteps ? until : t0 + k * dt;
			} else { /* adaptive: exactly on the event the step was cut to */
				grid = 0;
				if (fabs(r->ctx.t - r->next_event) <= 1e-9 * dt)
					r->ctx.t = r->next_event;
			}
			/* the watchdog looks on its schedule and before every checkpoint,
			 * so no broken mesh is ever checkpointed */
			int ck = want_checkpoint(r);
			int due = r->ctx.step % r->pl->watchdog.every == 0;
			/* off-schedule looks (a checkpoint by the clock) count nothing, so the
			 * defect count does not depend on wall-clock time */
			if (r->pl->watchdog.enabled && (ck || due))
				rc = watchdog(r, d, !due);
			if (!rc)
				rc = observe(r, d, 0);
			if (!rc && ck)
				rc = vm_ckpt_write(r, d);
			progress(r, 0);
			if (max_steps_reached(r)) {
				s = r->pl->nstages;
				break;
			}
			if (!rc && r->o.stop && *r->o.stop) {
				rc = VM_EINTERRUPT;
				if (r->o.outdir && r->pl->ckpt.enabled && !vm_ckpt_write(r, d))
					vm_diag_add(d, "%s: interrupted at step %ld, t = %g: checkpoint "
						    "written; continue with: vmflow run --resume %s",
						    r->pl->file, r->ctx.step, r->ctx.t, r->o.outdir);
				else
					vm_diag_add(d, "%s: interrupted at step %ld, t = %g: outputs "
						    "flushed, final state written", r->pl->file,
						    r->ctx.step, r->ctx.t);
			}
		}
	}
	progress(r, 1);
	return vm_run_finish(r, rc, d);
}

int vm_run_finish(vm_run *r, int rc, vm_diag *d)
{
	/* a finished run checkpoints its end, so --resume redoes only the wrap-up below */
	int cut = r->o.limit_steps && max_steps_reached(r) && r->ctx.t < r->ctx.t_end;
	if (cut)
		report_cut(r, d);
	if (rc == VM_OK && r->o.outdir && r->pl->ckpt.enabled && !cut &&
	    !(rc = watchdog(r, d, 1)))
		rc = vm_ckpt_write(r, d);
	if (r->defects > 1)
		vm_diag_add(d, "%s: note: %ld watchdog checks found a self-intersecting cell (the "
			    "first is above; watchdog_defects in summary.json)", r->pl->file,
			    r->defects);
	/* whatever happened, observers flush and the last good state is written */
	r->ctx.final = 1;
	/* a broken mesh or a failed step is not sampled: observers keep what they had */
	int sound = rc == VM_OK || rc == VM_EINTERRUPT;
	int orc = sound ? observe(r, d, 1) : VM_OK;
	if (!rc) /* a last sample that cannot be written fails the run */
		rc = orc;
	if (!sound)
		keep_last_good(r, d);
	for (int i = 0; i < r->nobs; i++) {
		r->ctx.window_t0 = r->obs[i].slot->window.t0;
		r->ctx.window_t1 = r->obs[i].slot->window.t1;
		r->ctx.interval = r->obs[i].slot->every * r->ctx.dt;
		int frc = inst_finish(r, d, &r->obs[i]);
		if (!rc)
			rc = frc;
	}
	r->nobs = 0;
	if (r->o.outdir) {
		char msg[1500];
		if (write_summary(r, rc == VM_EINTERRUPT ? "interrupted"
				     : rc                ? "failed"
				     : cut               ? "stopped"
							 : "finished", msg, sizeof msg)) {
			vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
			rc = rc ? rc : VM_EIO;
		}
		/* a tangled mesh is replaced by the last sound one; after a failed step the
		 * positions are sound but forces may not be: then they are left out */
		char wmsg[1024];
		int use_good = r->good && (r->tangled || (!sound && vm_watchdog_check(
					     r->m, r->area0, r->pl->watchdog.area_tolerance, wmsg,
					     sizeof wmsg)));
		const vm_mesh *fm = use_good ? r->good : r->m;
		double ft = use_good ? r->good_t : r->ctx.t;
		if (write_state(r, "state_final.json", fm, ft, msg, sizeof msg)) {
			vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
			rc = rc ? rc : VM_EIO;
		}
	}
	return rc;
}

void vm_run_free(vm_run *r)
{
	if (!r)
		return;
	vm_diag dd = {0};
	for (int i = 0; i < r->nobs; i++)
		inst_finish(r, &dd, &r->obs[i]);
	for (int i = 0; i < r->nforces; i++)
		inst_finish(r, &dd, &r->forces[i]);
	inst_finish(r, &dd, &r->dissipation);
	inst_finish(r, &dd, &r->integrator);
	inst_finish(r, &dd, &r->boundary);
	vm_diag_free(&dd);
	free(r->forces);
	free(r->obs);
	free(r->chg);
	vm_ckpt_release(r);
	vm_geom_free(&r->geom);
	vm_cell_coef_free(&r->coef);
	vm_t1_list_free(&r->t1list);
	vm_mesh_free(r->good);
	for (int i = 0; i < r->nsum; i++) {
		free(r->skeys[i]);
		free(r->svals[i]);
	}
	free(r->skeys);
	free(r->svals);
	if (r->t1log)
		fclose(r->t1log);
	vm_outdir_close(r->out); /* after every file is closed: releases the folder's lock */
	vm_mesh_free(r->m);
	free(r);
}
