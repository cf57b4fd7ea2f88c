/* The right-hand side: velocities v at positions x (docs/model.md, "Dynamics and dissipation"). Every force plugin
 * adds its force into f through one shared geometry pass (a plugin giving per-cell
 * coefficients has them applied in one pass with the others), then the dissipation
 * plugin solves M v = f. A non-finite value never leaves: it is traced to the plugin
 * that made it and reported as VM_RETRY: an adaptive integrator shrinks its step, the
 * loop stops a fixed-step one there. Integrators call it through vm_rhs
 * once per stage; the run (vm_run_eval) and the tests take the same path. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

/* The force at positions x into f (zeroed first), E into *energy: every force plugin, or
 * only forces[only] when only >= 0 (to find which one gave a non-finite force). */
static int forces_eval(vm_run *r, const vm_eval *at, double *f, double *energy, int only)
{
	vm_mesh *m = r->m;
	double e = 0;
	/* the geometry's call comes after a serial part (here, and the orderings or the T1
	 * pass before the step's first evaluation): workers asleep wake meanwhile */
	vm_pool_wake(r->pool);
	/* what the force plugins need of the geometry, and whether any gives coefficients:
	 * settled when the stage was entered, or now for the one plugin asked for */
	const vm_plugin *one = only >= 0 ? r->forces[only].slot->p : NULL;
	int ncoef = one ? one->cell_forces != NULL : r->ncoef;
	/* no plugin adds into f itself: the coefficients' pass writes it whole (fresh),
	 * else f is zeroed here; the coefficients are zeroed with the geometry, each item
	 * its cells' (both were serial passes over the whole mesh before the threads') */
	int fresh = ncoef && (one || ncoef == r->nforces);
	if (!fresh)
		memset(f, 0, 2 * (size_t)m->nv * sizeof(double));
	r->geom.want_shape = one ? (one->geom_needs & VM_GEOM_SHAPE) != 0 : r->want_shape;
	if (vm_geom_eval_on(&r->geom, m, at->x, ncoef ? &r->coef : NULL, r->pool)) {
		snprintf(r->err, sizeof r->err, "out of memory for the cell geometry");
		if (fresh) /* f as a failed pass leaves it: zero, as before any force */
			memset(f, 0, 2 * (size_t)m->nv * sizeof(double));
		return VM_ENOMEM;
	}
	for (int i = 0; i < r->nforces; i++) {
		const vm_plugin *p = r->forces[i].slot->p;
		if (only >= 0 && i != only)
			continue;
		r->caller = p->name;
		/* a force (not an energy) has no energy: it gets a zero of its own, which
		 * must stay zero, so that E is the energies' alone */
		double none = 0, *pe = p->kind == VM_KIND_ENERGY ? &e : &none;
		int rc = p->cell_forces ? p->cell_forces(r->forces[i].state, &r->ctx, at, &r->coef, pe)
					: p->compute(r->forces[i].state, &r->ctx, at, f, pe);
		if (!rc && none != 0)
			rc = r->ctx.host->error(&r->ctx, VM_EPLUGIN, "the force plugin %s changed "
						"*energy (to %g): a force has no energy, only an "
						"energy plugin reports one", p->name, none);
		if (rc) {
			if (fresh)
				memset(f, 0, 2 * (size_t)m->nv * sizeof(double));
			if (!r->err[0])
				snprintf(r->err, sizeof r->err, "%s", vm_strerror(rc));
			char tmp[2048];
			snprintf(tmp, sizeof tmp, "%s: %s", r->forces[i].slot->path, r->err);
			snprintf(r->err, sizeof r->err, "%s", tmp);
			return rc;
		}
	}
	if (ncoef)
		vm_cell_coef_apply_on(&r->coef, &r->geom, m, f, fresh, &r->corners, r->pool);
	*energy = e;
	return VM_OK;
}

/* After a non-finite value at coordinate i: say which plugin gave it. Each force plugin is
 * evaluated alone at x (the failure path only; the step is lost anyway); if all give
 * finite forces there, the dissipation solve made the velocity non-finite. */
static int blame_nonfinite(vm_run *r, const vm_eval *at, const double *f, int i)
{
	const vm_mesh *m = r->m;
	int v = i / 2, cell = m->vcell[VM_MAXDEG * v];
	const vm_slot *culprit = NULL;
	if (!isfinite(f[i])) {
		double *g = malloc(2 * (size_t)m->nv * sizeof(double)), e;
		for (int k = 0; g && k < r->nforces && !culprit; k++)
			if (!forces_eval(r, at, g, &e, k) && !isfinite(g[i]))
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
	return VM_RETRY; /* a shorter step may not meet it */
}

int vm_rhs_eval(void *data, double t, const double *x, double *f, double *v)
{
	vm_run *r = data;
	vm_mesh *m = r->m;
	vm_eval at = {t, x, &r->geom, r->step_dt, r->ctx.step};
	double w0 = vm_now();
	int rc = forces_eval(r, &at, f, &r->ctx.energy, -1);
	if (rc)
		return rc;
	r->caller = r->dissipation.slot->p->name;
	double w1 = vm_now();
	r->tm.forces += w1 - w0;
	rc = r->dissipation.slot->p->solve(r->dissipation.state, &r->ctx, &at, f, v);
	r->tm.solve += vm_now() - w1;
	if (rc) {
		char tmp[2048];
		snprintf(tmp, sizeof tmp, "dissipation: %s", r->err[0] ? r->err : vm_strerror(rc));
		snprintf(r->err, sizeof r->err, "%s", tmp);
		return rc;
	}
	/* never let a non-finite value reach the positions or the outputs: -DBL_MAX <= x <=
	 * DBL_MAX is false exactly for inf and NaN; one pass of compares, counted (no chain
	 * of dependent operations, no branch), over v, which a non-finite force makes
	 * non-finite too (v = 0 only on fixed vertices, whose force no one reads), a second
	 * pass only to name the culprit */
	const vm_v2d *V = (const vm_v2d *)v, big = {DBL_MAX, DBL_MAX};
	vm_v2l within = {0, 0}; /* -1 per compare that holds: a vertex's two at once */
	for (int i = 0; i < m->nv; i++)
		within += (V[i] <= big) + (V[i] >= -big);
	if (within[0] + within[1] == -4 * (long long)m->nv)
		return VM_OK;
	/* a non-finite force anywhere makes velocities non-finite everywhere through the
	 * solve: the force is the cause if there is one */
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(f[i]))
			return blame_nonfinite(r, &at, f, i);
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(v[i]))
			return blame_nonfinite(r, &at, f, i);
	return VM_RETRY;
}

int vm_run_eval(vm_run *r, vm_diag *d)
{
	r->step_dt = r->ctx.dt; /* outside a step: the next one's */
	int rc = vm_rhs_eval(r, r->ctx.t, r->m->x, r->m->f, r->m->v);
	if (rc)
		vm_diag_add(d, "%s: error: evaluating forces and velocities at t = %g: %s",
			    r->pl->file, r->ctx.t, r->err);
	r->err[0] = 0;
	return rc;
}
