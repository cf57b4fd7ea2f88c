/* One step of the tissue, as the loop (loop.c) asks for it: the integrator advances the
 * positions by one step, every vertex's move is checked against watchdog.max_move, the
 * boundary puts back what left its domain (a channel's walls), the positions are wrapped
 * into the box; after the loop has set the new time, the T1 pass
 * rewires short junctions and the dissipation plugin updates its factor from what was
 * rewired. Nothing here sets the time or counts steps: the loop owns both. */
#include <stdlib.h>
#include <string.h>

#include "run_state.h"
#include "vmflow/t1.h"

/* A vertex that moved farther than watchdog.max_move in one step: the integrator is past
 * its stability limit (or about to be). Names the vertex, its cell and the move. */
static int check_moves(vm_run *r, double dt, vm_diag *d)
{
	const vm_mesh *m = r->m;
	const double *v = m->v;
	/* one pass of compares and integer ors: a move beyond the limit, or NaN (for which
	 * <= is false); the culprit is looked for only then */
	double lim = r->pl->watchdog.max_move, lim2 = (lim / dt) * (lim / dt), top = 0;
	int bad = 0, i = 0;
	/* two vertices to a vector op: the compares within the limit counted (NaN is not),
	 * the largest squared speed relative to U per lane by a compare and select, the sum
	 * of the velocities. For the T1 pass's bounds, which read differences of positions
	 * only (junction lengths, crossings), a common translation moves nothing: the bound
	 * is on the moves relative to U dt, U the mean velocity of the step before (any U is
	 * sound; that one is near the tissue's flow, and the bound 1.7 times tighter than on
	 * the moves themselves in the flowing channel) */
	const vm_v2d *V = (const vm_v2d *)v, L2 = {lim2, lim2}, U = {r->drift[0], r->drift[1]};
	vm_v2d top2[2] = {{0, 0}, {0, 0}}; /* two running maxima: two chains of selects */
	vm_v2d sum[2] = {{0, 0}, {0, 0}};
	vm_v2l ok = {0, 0};
	for (; i + 3 < m->nv; i += 4)
		for (int k = 0; k < 2; k++) {
			vm_v2d a = V[i + 2 * k] * V[i + 2 * k], b = V[i + 2 * k + 1] * V[i + 2 * k + 1];
			vm_v2d s2 = (vm_v2d){a[0], b[0]} + (vm_v2d){a[1], b[1]};
			ok -= s2 <= L2;
			vm_v2d p = V[i + 2 * k] - U, q = V[i + 2 * k + 1] - U;
			p *= p;
			q *= q;
			vm_v2d t2 = (vm_v2d){p[0], q[0]} + (vm_v2d){p[1], q[1]};
			vm_v2l gt = t2 > top2[k];
			top2[k] = (vm_v2d)(((vm_v2l)t2 & gt) | ((vm_v2l)top2[k] & ~gt));
			sum[k] += V[i + 2 * k] + V[i + 2 * k + 1];
		}
	bad = ok[0] + ok[1] != i;
	for (int k = 0; k < 4; k++)
		top = top2[k / 2][k % 2] > top ? top2[k / 2][k % 2] : top;
	double sx = sum[0][0] + sum[1][0], sy = sum[0][1] + sum[1][1];
	for (; i < m->nv; i++) {
		double s2 = v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
		double px = v[2 * i] - U[0], py = v[2 * i + 1] - U[1], t2 = px * px + py * py;
		bad |= !(s2 <= lim2);
		top = t2 > top ? t2 : top;
		sx += v[2 * i];
		sy += v[2 * i + 1];
	}
	/* v is the step's mean velocity (plugin.h): no vertex moved farther from where U dt
	 * would have taken it (T1 pass) */
	r->step_move = sqrt(top) * dt;
	r->drift[0] = m->nv && isfinite(sx) ? sx / m->nv : 0;
	r->drift[1] = m->nv && isfinite(sy) ? sy / m->nv : 0;
	if (!bad)
		return VM_OK;
	double worst = -1;
	int at = 0; /* the culprit, for the message */
	for (i = 0; i < m->nv; i++) {
		double s2 = v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
		if (!(s2 <= worst)) {
			worst = s2;
			at = i;
			if (!isfinite(s2))
				break;
		}
	}
	r->tangled = 1; /* this step's positions are not to be trusted: keep the last good */
	/* what the same stretch does at a smaller dt, measured (replay.c) */
	char why[1536] = "", ts[32];
	vm_run_replay_move(r, why, sizeof why);
	vm_diag_add(d, "%s: error: step %ld, t = %s (stage '%s'): unstable: vertex %d of cell %d "
		    "moved %.3g in one step (watchdog.max_move = %g): dt = %g may be beyond the "
		    "stability limit of %s with %s dissipation (docs/integrators.md lists the "
		    "largest stable dt), or the forces move it that fast at any step%s",
		    r->pl->file, r->ctx.step + 1, vm_time_str(ts, sizeof ts, r->ctx.t, dt),
		    r->ctx.stage_name, at,
		    m->vcell[VM_MAXDEG * at], sqrt(worst) * dt, lim, dt,
		    r->integrator.slot->p->name, r->dissipation.slot->p->name, why);
	return VM_ENUMERIC;
}

/* The boundary puts back what left its domain: after the integrator's move (dt: the
 * step's, so that v goes with it; no vertex ends farther from where it started than the
 * step took it, so the T1 list's bound holds) and after the T1 pass's (dt = 0: positions
 * only, v does not carry the T1s' moves either; a vertex moved then is a move the T1
 * list's bounds do not know of, so the list is built anew at the next pass, and every
 * turn-over look is due: a look skipped for the T1's move alone could miss one). Within the
 * pass, a T1 that would leave a cell unsound is judged again where the boundary holds its
 * new vertices (t1_place). */
static int confine(vm_run *r, vm_diag *d, double dt)
{
	const vm_plugin *bp = r->boundary.slot->p;
	if (!bp->confine)
		return VM_OK;
	r->caller = bp->name;
	/* after the T1 pass only the T1s' vertices can be outside: the step's confine held
	 * every other (vm_t1_place_fn), so confine_at on them does what confine would */
	int at = dt == 0 && bp->confine_at && !r->t1v_lost;
	int rc = at ? bp->confine_at(r->boundary.state, &r->ctx, r->t1v, r->nt1v)
		    : bp->confine(r->boundary.state, &r->ctx, dt);
	if (rc < 0)
		return vm_run_fail(r, d, r->boundary.slot, at ? "confine_at" : "confine", rc);
	if (rc > 0 && dt == 0) { /* and every turn-over look is due: total unknown */
		r->t1list.moved = INFINITY;
		r->t1list.total = NAN;
	}
	return VM_OK;
}

/* rhs.trying: an adaptive integrator's trial step, for vm_eval.dt */
static void step_trying(void *data, double dt)
{
	((vm_run *)data)->step_dt = dt;
}

int vm_step_integrate(vm_run *r, vm_diag *d, double dt, double dt_max, double *taken)
{
	vm_rhs rhs = {vm_rhs_eval, r, step_trying};
	r->step_dt = dt;
	r->caller = r->integrator.slot->p->name;
	int rc = r->integrator.slot->p->step(r->integrator.state, &r->ctx, &rhs, &dt, dt_max);
	if (rc) {
		/* a step that a shorter one might have saved (VM_RETRY) ends the run too: a
		 * fixed-step integrator cannot shorten, an adaptive one already tried */
		char ts[32];
		vm_diag_add(d, "%s: error: step %ld, t = %s (stage '%s'): %s", r->pl->file,
			    r->ctx.step + 1, vm_time_str(ts, sizeof ts, r->ctx.t, r->ctx.dt),
			    r->ctx.stage_name,
			    r->err[0] ? r->err : vm_strerror(rc));
		r->err[0] = 0;
		return rc > 0 ? VM_ENUMERIC : rc;
	}
	if ((rc = check_moves(r, dt, d)))
		return rc;
	if ((rc = confine(r, d, dt)))
		return rc;
	vm_mesh_wrap(r->m);
	*taken = dt;
	return VM_OK;
}

static int boundary_veto(void *data, int e)
{
	vm_run *r = data;
	const vm_plugin *p = r->boundary.slot->p;
	return p->veto ? p->veto(r->boundary.state, &r->ctx, e) : 0;
}

/* Room in r->t1v for n more vertices: 0 when there is none (out of memory) */
static int t1v_room(vm_run *r, int n)
{
	if (r->nt1v + n <= r->capt1v)
		return 1;
	int cap = r->capt1v ? 2 * r->capt1v : 64;
	while (cap < r->nt1v + n)
		cap *= 2;
	int *grown = realloc(r->t1v, cap * sizeof(int));
	if (!grown)
		return 0;
	r->t1v = grown;
	r->capt1v = cap;
	return 1;
}

/* vm_t1_place_fn: the walls hold a T1's new vertices as they hold a step's, with dt = 0
 * (positions only: v, the step's mean velocity, carries no T1's move): a T1 that would
 * leave a cell unsound, judged again with a vertex past a wall line 1e-9 inside, where
 * the walls put it. The T1's move, confined, is the move the T1 list's bookkeeping
 * counts. Only e's ends and the vertices of the pass's T1s before it can be outside (the
 * step's confine held every other): a boundary with confine_at confines those (e's ends
 * put past the list's end, not counted in it: the T1 may yet be undone), the same
 * positions and count as confine's pass over every vertex. A failure is kept for
 * vm_step_t1 to report. */
static int t1_place(void *data, vm_mesh *m, int e)
{
	vm_run *r = data;
	const vm_plugin *p = r->boundary.slot->p;
	r->caller = p->name;
	int rc, at = p->confine_at && !r->t1v_lost && t1v_room(r, 2);
	if (at) {
		r->t1v[r->nt1v] = m->edge[2 * e];
		r->t1v[r->nt1v + 1] = m->edge[2 * e + 1];
		rc = p->confine_at(r->boundary.state, &r->ctx, r->t1v, r->nt1v + 2);
	} else {
		rc = p->confine(r->boundary.state, &r->ctx, 0);
	}
	if (rc < 0) {
		r->place_rc = rc;
		r->place_hook = at ? "confine_at (a T1's new vertices)"
				   : "confine (a T1's new vertices)";
	}
	return rc;
}

/* A T1 done: counted, its two rewired junctions noted for the factor update, its two
 * vertices (the only ones it moved) for confine_at, logged. */
static void t1_done(void *data, int e, const vm_t1_cells *c)
{
	vm_run *r = data;
	r->ctx.t1_count++;
	if (t1v_room(r, 2)) {
		r->t1v[r->nt1v++] = r->m->edge[2 * e];
		r->t1v[r->nt1v++] = r->m->edge[2 * e + 1];
	} else {
		r->t1v_lost = 1;
	}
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

int vm_step_t1(vm_run *r, vm_diag *d)
{
	const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
	/* The listed pass's bounds (a look's gap, a cell's margin) speak of walks within 2
	 * of a junction or a cell's centre, which in a box with a periodic side under 8 can
	 * meet another image of where they started: with a side under 4 (3 columns, 4 rows)
	 * the listed pass missed T1s the full pass made (docs/physics.md, "Boxes with a
	 * periodic side under 8"). A run there takes the full pass, every junction looked at
	 * each step: cheap in a box small both ways, 1.6 times the step in a thin long one
	 * (6 x 1000 cells). */
	const vm_vbox vb = vm_vbox_of(&r->m->box);
	int listed = t1->skin > 0 && vm_t1_box_roomy(&vb);
	if (!t1->enabled || !listed) {
		/* no listed pass counts this step's moves: the list's bounds (the junctions'
		 * calm, the looks' gaps, the cells known simple) do not hold after it, and it is
		 * built anew at its next pass (a later stage's) */
		r->t1list.moved = INFINITY;
		r->t1list.total = NAN;
	}
	if (!t1->enabled)
		return VM_OK;
	vm_mesh *m = r->m;
	double w0 = vm_now();
	r->nchg = 0;
	r->nt1v = 0;
	r->t1v_lost = 0;
	if (r->t1list.skin != t1->skin) /* a list built with another skin lists too few */
		r->t1list.moved = INFINITY;
	r->t1list.skin = t1->skin;
	r->place_rc = 0;
	vm_t1_place_fn place = r->boundary.slot->p->confine ? t1_place : NULL;
	int n = listed ? vm_t1_pass_listed_on(m, &r->t1list, r->step_move, t1->threshold,
						    t1->new_length, t1->turnover, boundary_veto,
						    place, r, t1_done, r, r->pool)
			     : vm_t1_pass(m, t1->threshold, t1->new_length, t1->turnover,
					  boundary_veto, place, r, t1_done, r);
	double w1 = vm_now();
	r->tm.t1 += w1 - w0;
	if (n < 0 && r->place_rc < 0)
		return vm_run_fail(r, d, r->boundary.slot, r->place_hook, n);
	if (n < 0) {
		vm_diag_add(d, "%s: error: T1 pass at step %ld: %s", r->pl->file, r->ctx.step,
			    vm_strerror(n));
		return n;
	}
	if (n == 0)
		return VM_OK;
	/* a rewired junction that could not be noted (out of memory for the list): the
	 * factor would be made anew for all of them, whose round-off is not the update's,
	 * and the run would go on quietly off its trajectory: it stops instead, as out of
	 * memory anywhere does (its last checkpoint is before this step) */
	if (r->nchg != 2 * n && r->dissipation.slot->p->topology) {
		vm_diag_add(d, "%s: error: T1 pass at step %ld: out of memory for the list of "
			    "the junctions it rewired", r->pl->file, r->ctx.step);
		return VM_ENOMEM;
	}
	/* a T1 whose new vertex landed past a wall: the wall holds it as it holds a step's
	 * (the T1 pass keeps its four cells simple, not the others near a wall); confine_at
	 * on the T1s' vertices when the boundary has it (confine above) */
	int rc = confine(r, d, 0);
	if (rc || !r->dissipation.slot->p->topology)
		return rc;
	/* the list of rewired junctions (whole: above) */
	r->caller = r->dissipation.slot->p->name;
	rc = r->dissipation.slot->p->topology(r->dissipation.state, &r->ctx, r->chg, r->nchg);
	r->tm.topology += vm_now() - w1;
	return rc ? vm_run_fail(r, d, r->dissipation.slot, "topology", rc) : VM_OK;
}
