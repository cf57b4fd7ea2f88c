/* The mesh watchdog: catches a tangled or broken mesh before it reaches the outputs.
 * vm_watchdog_check judges one mesh; the run's watchdog looks on its schedule (and
 * before every checkpoint), keeps a copy of the last sound mesh, and writes it out when
 * the run fails. */
#include <stdio.h>
#include <string.h>

#include "run_state.h"

static double orient(const double *a, const double *b, const double *c)
{
	return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* do segments p1-p2 and q1-q2 cross (properly)? */
static int crosses(const double *p1, const double *p2, const double *q1, const double *q2)
{
	double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
	double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
	return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/* The likely cause of each finding in a running simulation (a state read from a file
 * is blamed itself instead) */
#define CAUSE_NONFINITE "likely cause: the time step is too large for these forces"
#define CAUSE_INVERTED "likely cause: time step too large, or activity too high for the T1 rule"
#define CAUSE_CROSSED "likely cause: activity too high for the T1 rule, a vertex crossed a " \
		      "junction; or dt too large"
#define CAUSE_AREA "likely cause: the mesh tangled; lower dt or activity"

int vm_watchdog_judge(const vm_mesh *m, double area0, double tol, char *msg, int len,
		      const char **cause)
{
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(m->x[i])) {
			snprintf(msg, len, "vertex %d has a non-finite coordinate", i / 2);
			*cause = CAUSE_NONFINITE;
			return 1;
		}
	double rel[2 * 64], total = 0;
	for (int c = 0; c < m->nc; c++) {
		int n = m->cell_nv[c];
		if (n > 64)
			continue;
		vm_cell_unwrap(m, m->x, c, rel);
		double a2 = 0;
		for (int k = 0; k < n; k++) {
			int kn = (k + 1) % n;
			a2 += rel[2 * k] * rel[2 * kn + 1] - rel[2 * kn] * rel[2 * k + 1];
		}
		total += 0.5 * a2;
		if (!(a2 > 0)) {
			snprintf(msg, len, "cell %d (vertex %d) has signed area %g: inverted", c,
				 vm_cell_verts(m, c)[0], 0.5 * a2);
			*cause = CAUSE_INVERTED;
			return 1;
		}
		for (int i = 0; i < n; i++)
			for (int j = i + 2; j < n; j++) {
				if (i == 0 && j == n - 1)
					continue;
				if (crosses(rel + 2 * i, rel + 2 * ((i + 1) % n), rel + 2 * j,
					    rel + 2 * ((j + 1) % n))) {
					snprintf(msg, len, "cell %d is self-intersecting: its junctions "
						 "%d-%d and %d-%d cross", c, vm_cell_verts(m, c)[i],
						 vm_cell_verts(m, c)[(i + 1) % n], vm_cell_verts(m, c)[j],
						 vm_cell_verts(m, c)[(j + 1) % n]);
					*cause = CAUSE_CROSSED;
					return 2;
				}
			}
	}
	if (fabs(total - area0) > tol * fabs(area0)) {
		snprintf(msg, len, "the total area changed from %.12g to %.12g (relative %.3g): cells "
			 "overlap", area0, total, (total - area0) / area0);
		*cause = CAUSE_AREA;
		return 1;
	}
	return 0;
}

int vm_watchdog_check(const vm_mesh *m, double area0, double tol, char *msg, int len)
{
	const char *cause = "";
	int bad = vm_watchdog_judge(m, area0, tol, msg, len, &cause);
	size_t k = strlen(msg);
	if (bad && k + 4 < (size_t)len)
		snprintf(msg + k, len - k, " (%s)", cause);
	return bad;
}

int vm_run_check_state(vm_run *r, const char *state, vm_diag *d)
{
	char msg[1024];
	const char *cause;
	const vm_watchdog_opts *w = &r->pl->watchdog;
	int bad = vm_watchdog_judge(r->m, vm_mesh_total_area(r->m, r->m->x), 1, msg, sizeof msg,
				    &cause);
	if (!bad)
		return VM_OK;
	/* the run's own rule: a defect a run would carry on through (on_defect: warn, or
	 * no watchdog) is a state such a run writes, and is read back with a warning */
	if (bad == 2 && (!w->enabled || !strcmp(w->on_defect, "warn"))) {
		vm_diag_add(d, "%s: warning: the state is not sound: %s (the pipeline's watchdog "
			    "%s: the run goes on)", state, msg,
			    w->enabled ? "has on_defect: warn" : "is off");
		return VM_OK;
	}
	vm_diag_add(d, "%s: error: the state is not a sound tissue: %s; a run starting from it "
		    "would fail at its first step (%s)", state, msg,
		    bad == 2 ? "watchdog.on_defect: warn would let it go on" : "not a mesh to run");
	return VM_ESTATE;
}

/* The run's look at its mesh: VM_OK, or VM_EMESH after saying what is wrong; a sound mesh
 * is kept as the last good one. quiet: a look off the schedule (a checkpoint by the
 * clock, a resumed run's first look) counts no warn-only defect. */
int vm_run_watchdog(vm_run *r, vm_diag *d, int quiet)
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
		vm_summary_put_num(&r->sum, "watchdog_defects", (double)r->defects);
		return VM_OK;
	}
	r->tangled = 1;
	if (bad == 2) /* the one that stopped the run counts too */
		vm_summary_put_num(&r->sum, "watchdog_defects", (double)++r->defects);
	vm_diag_add(d, "%s: error: mesh watchdog at step %ld, t = %g (stage '%s'): %s", r->pl->file,
		    r->ctx.step, r->ctx.t, r->ctx.stage_name, msg);
	return VM_EMESH;
}

int vm_run_watch(vm_run *r, vm_diag *d)
{
	if (!r->pl->watchdog.enabled || r->ctx.step % r->pl->watchdog.every)
		return VM_OK;
	return vm_run_watchdog(r, d, 0);
}

/* After a failure: the last state the watchdog passed, for a look or a restart. */
void vm_run_keep_last_good(vm_run *r, vm_diag *d)
{
	if (!r->o.outdir || !r->good)
		return;
	char msg[1500];
	if (!vm_run_write_state(r, "state_last_good.json", r->good, r->good_t, msg, sizeof msg))
		vm_diag_add(d, "%s: note: the last sound state (t = %g) is in "
			    "%s/state_last_good.json%s", r->pl->file, r->good_t, r->o.outdir,
			    r->have_ckpt ? "; the last checkpoint is intact" : "");
	else
		vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
}
