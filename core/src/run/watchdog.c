/* The mesh watchdog: catches a tangled or broken mesh before it reaches the outputs.
 * vm_watchdog_check judges one mesh; the run's watchdog looks on its schedule (and
 * before every checkpoint), keeps a copy of the last sound mesh, and writes it out when
 * the run fails. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "run_state.h"

/* Cell c's junctions starting at its vertices ki and kj cross, and each has a wall vertex
 * (a wall cell's two sides, where the model allows no T1): which free end went across the
 * other side (the one nearer the crossing), the free junctions between them, the way
 * round the cell that does not run along the wall, and how far the forces drew the cell
 * up from its base (the segment between the sides' wall vertices). Such a fold is the
 * forces' own: no T1 touches a side, and the T1 pass leaves no cell of its T1s crossed.
 * Whether the dynamics or the step folded it the message does not say (the watchdog knows
 * no dt): it says how to tell, a smaller dt from the last sound state.
 * Two straight sides from the ends of a base b that meet at the height h hold b h / 2
 * below them, so a cell of area A drawn up to about 2 A / b (a triangle of its area on
 * its base) has its sides' free ends together, under the few free junctions above:
 * that is how the extensile active stress folds a wall cell (docs/reliability.md, "A
 * wall cell folded by the forces"). */
static void wall_sides_closed(const vm_mesh *m, int c, int ki, int kj, char *msg, int len)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
	const int end[2][2] = {{cv[ki], cv[(ki + 1) % n]}, {cv[kj], cv[(kj + 1) % n]}};
	double p[2][2][2]; /* the two junctions' ends, relative to the first's first */
	for (int q = 0; q < 2; q++)
		for (int k = 0; k < 2; k++)
			vm_box_delta(&m->box, m->x + 2 * end[0][0], m->x + 2 * end[q][k], p[q][k]);
	double u[2] = {p[0][1][0] - p[0][0][0], p[0][1][1] - p[0][0][1]};
	double w[2] = {p[1][1][0] - p[1][0][0], p[1][1][1] - p[1][0][1]};
	double r[2] = {p[1][0][0] - p[0][0][0], p[1][0][1] - p[0][0][1]};
	double den = u[0] * w[1] - u[1] * w[0];
	/* the crossing at s along the first, t along the second */
	double s = den != 0 ? (r[0] * w[1] - r[1] * w[0]) / den : 0.5;
	double t = den != 0 ? (r[0] * u[1] - r[1] * u[0]) / den : 0.5;
	double lu = hypot(u[0], u[1]), lw = hypot(w[0], w[1]), best = INFINITY;
	int v = -1, o = 0;
	for (int q = 0; q < 2; q++)
		for (int k = 0; k < 2; k++) {
			double along = q ? t : s, dist = fabs(along - k) * (q ? lw : lu);
			if (!m->fixed[end[q][k]] && dist < best) {
				best = dist;
				v = end[q][k];
				o = !q;
			}
		}
	/* the way round from the end of one to the start of the other that is not wall */
	int from = (ki + 1) % n, steps = (kj - ki - 1 + n) % n, wall = 0;
	for (int k = 0; k < steps; k++)
		wall |= m->fixed[cv[(from + k) % n]] && m->fixed[cv[(from + k + 1) % n]];
	if (wall) {
		from = (kj + 1) % n;
		steps = n - 2 - steps;
	}
	double chain = 0;
	for (int k = 0; k < steps; k++) {
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * cv[(from + k) % n], m->x + 2 * cv[(from + k + 1) % n],
			     d);
		chain += hypot(d[0], d[1]);
	}
	/* the base between the two wall vertices, and the cell's reach from its line */
	int wa = m->fixed[end[0][0]] ? end[0][0] : end[0][1];
	int wb = m->fixed[end[1][0]] ? end[1][0] : end[1][1];
	double b[2], area = 0, reach = 0;
	vm_box_delta(&m->box, m->x + 2 * wa, m->x + 2 * wb, b);
	double base = hypot(b[0], b[1]);
	vm_cell_defect(m, c, &area, NULL, NULL);
	for (int k = 0; k < n && base > 0; k++) {
		double e[2];
		vm_box_delta(&m->box, m->x + 2 * wa, m->x + 2 * cv[k], e);
		reach = fmax(reach, fabs(b[0] * e[1] - b[1] * e[0]) / base);
	}
	snprintf(msg, len, "cell %d is self-intersecting: its junctions %d-%d and %d-%d cross: the "
		 "model's forces folded the wall cell: they drew it up %.3g from its base of %.3g "
		 "on the wall (a triangle of its area, %.3g, on that base would reach %.3g), and its "
		 "two sides, each ending at a wall vertex, where the model allows no T1, closed on "
		 "each other: vertex %d went across the other side, %d-%d, and the %d free "
		 "junctions between them (%.3g long) folded over, and no T1 can repair it (if a "
		 "smaller dt folds it as well, the fold is the model's own dynamics, not the "
		 "step's size: docs/reliability.md, \"A wall cell folded by the forces\")", c, end[0][0], end[0][1], end[1][0], end[1][1], reach, base,
		 area, base > 0 ? 2 * area / base : INFINITY, v, end[o][0], end[o][1], steps, chain);
}

/* A wall cell's two sides (its junctions with one wall vertex) that cross: 1 and their
 * starting places in the cell in *ki < *kj, else 0. Once the forces have closed them,
 * the rest of the cell folds on (its free junctions across a side or each other, a short
 * one among them that no T1 leaves simple), and the pair the soundness check finds
 * first is often one of those; the sides' crossing is where it came from. */
static int sides_crossed(const vm_mesh *m, int c, int *ki, int *kj)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c], side[8], ns = 0;
	for (int k = 0; k < n && ns < 8; k++)
		if (m->fixed[cv[k]] != m->fixed[cv[(k + 1) % n]])
			side[ns++] = k;
	if (ns < 2 || n > 32)
		return 0;
	double rel[2 * 32];
	vm_cell_unwrap(m, m->x, c, rel);
	for (int p = 0; p < ns; p++)
		for (int q = p + 1; q < ns; q++) {
			int a = side[p], b = side[q];
			if (b == a + 1 || (a == 0 && b == n - 1))
				continue; /* adjacent: they share their vertex */
			if (vm_segments_cross(rel + 2 * a, rel + 2 * ((a + 1) % n), rel + 2 * b,
					      rel + 2 * ((b + 1) % n))) {
				*ki = a;
				*kj = b;
				return 1;
			}
		}
	return 0;
}

/* A knot at a corner of a cell (say_crossed): the vertices between the two junctions that
 * cross, along the way round that has a junction shorter than the T1 threshold (the first
 * 32 of them) */
typedef struct knot {
	int n, v[32];
	double span; /* the largest distance between two of them */
} knot;

/* how many of the gap junctions of cell c from its vertex from on are shorter than
 * threshold; their length in all in *chain (if not NULL); how many of those short ones
 * the T1 rule does not allow in *blocked, the first one's reason in *why (if not NULL) */
static int short_ones(const vm_mesh *m, int c, int from, int gap, double threshold,
		      double *chain, int *blocked, const char **why)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c], ns = 0;
	double sum = 0;
	for (int q = 0; q < gap; q++) {
		int a = cv[(from + q) % n], b = cv[(from + q + 1) % n];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		sum += hypot(d[0], d[1]);
		if (!(d[0] * d[0] + d[1] * d[1] < threshold * threshold))
			continue;
		ns++;
		int s = vm_mesh_nb_slot(m, a, b);
		vm_t1_cells cc;
		const char *no = s >= 0 ? vm_t1_blocked(m, m->vedge[VM_MAXDEG * a + s], &cc) : NULL;
		if (no && why) {
			if (!(*blocked)++)
				*why = no;
		}
	}
	if (chain)
		*chain = sum;
	return ns;
}

/* What is wrong with cell c, whose junctions starting at its vertices ki and kj cross,
 * in words that name the geometry: a free vertex past a wall, a wall cell whose sides the
 * forces closed, a junction that turned over (and why the T1 pass left it), a knot of
 * short junctions at a corner of the cell folded across it (its vertices in *kn, else
 * kn->n = 0), or a vertex across a junction of its own cell. threshold and turnover: the
 * T1 pass's, to say why it left a junction. */
static void say_crossed(const vm_mesh *m, int c, int ki, int kj, double threshold,
			double turnover, char *msg, int len, knot *kn)
{
	kn->n = 0;
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
	int i0 = cv[ki], i1 = cv[(ki + 1) % n], j0 = cv[kj], j1 = cv[(kj + 1) % n];
	int wi = m->fixed[i0] && m->fixed[i1], wj = m->fixed[j0] && m->fixed[j1];
	if (wi || wj) { /* one of them is a stretch of wall */
		/* the free junction's end nearer the wall junction around the cell */
		int ahead = kj - ki - 1, behind = n - 2 - ahead;
		int v = wi ? (ahead <= behind ? j0 : j1) : (ahead <= behind ? i1 : i0);
		snprintf(msg, len, "cell %d is self-intersecting: its junctions %d-%d and %d-%d "
			 "cross: free vertex %d went past the wall junction %d-%d, where the "
			 "model allows no T1 (the channel boundary let it leave the channel)",
			 c, i0, i1, j0, j1, v, wi ? i0 : j0, wi ? i1 : j1);
		return;
	}
	if (((m->fixed[i0] || m->fixed[i1]) && (m->fixed[j0] || m->fixed[j1])) ||
	    sides_crossed(m, c, &ki, &kj)) {
		wall_sides_closed(m, c, ki, kj, msg, len);
		return;
	}
	/* the shorter way round the cell between the two junctions */
	int gap = kj - ki - 1, other = n - 2 - gap, from = ki + 1;
	if (other < gap) {
		gap = other;
		from = kj + 1;
	}
	double chain = 0;
	for (int k = 0; k < gap; k++) {
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * cv[(from + k) % n], m->x + 2 * cv[(from + k + 1) % n],
			     d);
		chain += sqrt(d[0] * d[0] + d[1] * d[1]);
	}
	if (gap >= 1 && gap <= 2) {
		int u = cv[from % n], w = cv[(from + gap) % n];
		snprintf(msg, len, "cell %d is self-intersecting: its junctions %d-%d and %d-%d "
			 "cross: the %s between them (%d to %d, %.3g long) turned over, a corner "
			 "of the cell closed through zero; %s", c, i0, i1, j0, j1,
			 gap == 1 ? "junction" : "two junctions", u, w, chain,
			 chain >= turnover ? "it is longer than t1.turnover, so the T1 pass "
					     "leaves it to the forces"
					   : "its T1 would have crossed another junction, so the "
					     "T1 pass deferred it");
		return;
	}
	/* a knot: a way round between them with a junction shorter than the threshold (the
	 * fewer junctions, or the shorter if both have one), at a corner the two crossing
	 * junctions make (the angle between them, each pointing away from it) */
	int nb = 0, onb = 0;
	const char *why = NULL, *owhy = NULL;
	int nshort = short_ones(m, c, from, gap, threshold, NULL, &nb, &why);
	double ochain;
	int ofrom = from == ki + 1 ? kj + 1 : ki + 1, ogap = n - 2 - gap;
	int oshort = short_ones(m, c, ofrom, ogap, threshold, &ochain, &onb, &owhy);
	if ((oshort && (!nshort || ochain < chain)) || (!nshort && ochain < chain)) {
		/* (with no knot either way, the fold is named along the shorter way) */
		nshort = oshort;
		from = ofrom;
		gap = ogap;
		chain = ochain;
		nb = onb;
		why = owhy;
	}
	if (nshort) {
		kn->n = gap + 1 < 32 ? gap + 1 : 32;
		kn->span = 0;
		for (int q = 0; q < kn->n; q++) {
			kn->v[q] = cv[(from + q) % n];
			for (int p = 0; p < q; p++) {
				double d[2];
				vm_box_delta(&m->box, m->x + 2 * kn->v[p], m->x + 2 * kn->v[q], d);
				kn->span = fmax(kn->span, hypot(d[0], d[1]));
			}
		}
		/* the corner: from the knot's first vertex back along one junction, from its
		 * last on along the other */
		int near0 = cv[from % n], near1 = cv[(from + gap) % n];
		int far0 = cv[(from + n - 1) % n], far1 = cv[(from + gap + 1) % n];
		double u[2], w[2];
		vm_box_delta(&m->box, m->x + 2 * near0, m->x + 2 * far0, u);
		vm_box_delta(&m->box, m->x + 2 * near1, m->x + 2 * far1, w);
		double angle = atan2(fabs(u[0] * w[1] - u[1] * w[0]), u[0] * w[0] + u[1] * w[1]);
		int at = snprintf(msg, len, "cell %d is self-intersecting: its junctions %d-%d "
				  "and %d-%d cross: a knot of %d vertices %.2g across at a corner "
				  "of the cell (the two junctions %.0f degrees apart) folded over "
				  "it: of the %d junctions between them (%.3g long in all), %d %s "
				  "shorter than t1.threshold", c, i0, i1, j0, j1, gap + 1, kn->span,
				  angle * (180 / M_PI), gap, chain, nshort, nshort == 1 ? "is" : "are");
		if (at < 0 || at >= len)
			return;
		if (nb < nshort)
			at += snprintf(msg + at, len - at, ", but a T1 of %s would have crossed "
				       "another junction, so the T1 pass deferred %s",
				       nshort - nb == 1 ? "it" : "each", nshort - nb == 1 ? "it" : "them");
		if (nb && at < len)
			snprintf(msg + at, len - at, "%s %d of them %s no T1 (%s)",
				 nb < nshort ? ";" : ", but", nb, nb == 1 ? "has" : "have", why);
		return;
	}
	snprintf(msg, len, "cell %d is self-intersecting: its junctions %d-%d and %d-%d cross: "
		 "the concave cell folded over itself, %d junctions (%.3g long) apart; no "
		 "junction of it is short enough for a T1", c, i0, i1, j0, j1, gap, chain);
}

/* the soundness rule's VM_SOUND_WATCH parts (tissue/soundness.c), a crossing in words,
 * a knot's vertices in *k */
static int look(const vm_mesh *m, double area0, double tol, double threshold, double turnover,
		char *msg, int len, knot *k)
{
	vm_sound_report rep;
	k->n = 0;
	if (!vm_mesh_sound(m, VM_SOUND_WATCH, area0, tol, &rep))
		return 0;
	if (rep.part != VM_SOUND_SIMPLE) {
		snprintf(msg, len, "%s", rep.why);
		return 1;
	}
	say_crossed(m, rep.cell, rep.ki, rep.kj, threshold, turnover, msg, len, k);
	return 2;
}

int vm_watchdog_check(const vm_mesh *m, double area0, double tol, double threshold,
		      double turnover, char *msg, int len)
{
	knot k;
	return look(m, area0, tol, threshold, turnover, msg, len, &k);
}

/* A knot the run's look found folded: what the steps since the last sound look (good) did
 * to it, added to msg. Its vertices are the same vertices there (a T1 renumbers none).
 * At zeta = 0.2 in a flowing channel a corner of 20 to 40 degrees holds a knot of four
 * or five vertices within 0.01 to 0.02 that exchange neighbours at every step; heun at
 * dt = 0.16 moves them by 0.006 to 0.011 a step, half the knot's span to more than it, and
 * now and then carries one across the corner's side, while the same 0.16 time units in
 * heun steps of 0.04, or Euler's of 0.01, keep the cell simple, with the T1s or without
 * any (docs/reliability.md, "Knots at a sharp corner, folded by the step"). What is
 * measured here is the knot's change of shape: each vertex's move less the knot's mean
 * move (a translation folds nothing), over the steps since the last sound look. Only
 * when that is one step is it the step's move; the run does not try a smaller dt, so the
 * step is named as what can fold such a knot, not as what folded this one. */
static void say_step(const vm_run *r, const knot *k, char *msg, int len)
{
	size_t at = strlen(msg);
	if (!r->good || k->n < 1 || at + 1 >= (size_t)len)
		return;
	double d[32][2], mean[2] = {0, 0}, top = 0;
	for (int q = 0; q < k->n; q++) {
		vm_box_delta(&r->m->box, r->good->x + 2 * k->v[q], r->m->x + 2 * k->v[q], d[q]);
		mean[0] += d[q][0] / k->n;
		mean[1] += d[q][1] / k->n;
	}
	for (int q = 0; q < k->n; q++)
		top = fmax(top, hypot(d[q][0] - mean[0], d[q][1] - mean[1]));
	long steps = r->ctx.step - r->good_step;
	const char *name = r->integrator.slot->p->name;
	double ratio = k->span > 0 ? top / k->span : INFINITY;
	char g[32];
	vm_time_str(g, sizeof g, r->good_t, r->ctx.dt);
	if (steps == 1)
		snprintf(msg + at, len - at, "; the one step of %s at dt = %g since the last sound "
			 "look (t = %s) moved the knot's vertices by up to %.2g against one "
			 "another, %.2g times its span: a step that moves a knot by about its span "
			 "can fold it, and a smaller dt may keep the corner simple "
			 "(docs/reliability.md, \"Knots at a sharp corner, folded by the step\")",
			 name, r->step_dt, g, top, ratio);
	else
		snprintf(msg + at, len - at, "; in the %ld steps of %s (dt = %g now) since the "
			 "last sound look (t = %s) the knot's vertices moved by up to %.2g against "
			 "one another, %.2g times its span; which step folded it, and by how much, "
			 "is not measured (watchdog.every: 1 looks at every step; "
			 "docs/reliability.md, \"Knots at a sharp corner, folded by the step\")",
			 steps, name, r->step_dt, g, top, ratio);
}

/* A starting state read from the file state, judged by the watchdog's rule before any
 * step: the state is blamed, by its file's name */
int vm_run_check_state(vm_run *r, const char *state, vm_diag *d)
{
	char msg[1024];
	const vm_watchdog_opts *w = &r->pl->watchdog;
	const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
	int bad = vm_watchdog_check(r->m, vm_mesh_sound_area(r->m), 1, t1->threshold,
				    t1->turnover, msg, sizeof msg);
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
	double w0 = vm_now(), rp = r->tm.replay;
	char msg[2560];
	const vm_t1_opts *t1 = &r->pl->stages[r->stage].t1;
	knot k;
	int bad = look(r->m, r->area0, w->area_tolerance, t1->threshold, t1->turnover, msg,
		       sizeof msg, &k);
	if (bad == 2 && k.n && r->ctx.step > r->step_begin)
		say_step(r, &k, msg, sizeof msg);
	/* the defect that is said (the one that stops the run, or the first a run that goes
	 * on prints) is told from the step or the forces by a replay at a smaller dt */
	int warn = !strcmp(w->on_defect, "warn");
	if (bad == 2 && (!warn || (!quiet && r->defects == 0)))
		vm_run_replay(r, msg, sizeof msg);
	if (!bad) { /* keep it as the last good state, in place when it fits */
		if (!r->good || vm_mesh_assign(r->good, r->m)) {
			vm_mesh_free(r->good);
			if (vm_mesh_copy(&r->good, r->m))
				r->good = NULL;
		}
		r->good_t = r->ctx.t;
		r->good_step = r->ctx.step;
	} else { /* a run that goes on carries it: no stretch from good holds a later step's cause */
		r->bad_t = r->ctx.t;
		r->bad_step = r->ctx.step;
	}
	r->tm.watchdog += vm_now() - w0 - (r->tm.replay - rp); /* the looks alone */
	if (!bad)
		return VM_OK;
	char ts[32], gs[32]; /* the times, to the step */
	vm_time_str(ts, sizeof ts, r->ctx.t, r->ctx.dt);
	vm_time_str(gs, sizeof gs, r->good_t, r->ctx.dt);
	if (bad == 2 && !strcmp(w->on_defect, "warn")) {
		if (quiet) /* a resumed run's first look: the checkpoint counted it already */
			return VM_OK;
		/* the first is printed as it happens, the others counted (and the count said
		 * when the run ends): the same twist found again and again is no news */
		if (r->defects++ == 0)
			vm_diag_add(d, "%s: warning: mesh watchdog at step %ld, t = %s: %s "
				    "(watchdog.on_defect: warn: the run goes on; later ones are "
				    "counted in summary.json, watchdog_defects)", r->pl->file,
				    r->ctx.step, ts, msg);
		vm_summary_put_num(&r->sum, "watchdog_defects", (double)r->defects);
		return VM_OK;
	}
	r->tangled = 1;
	if (bad == 2) /* the one that stopped the run counts too */
		vm_summary_put_num(&r->sum, "watchdog_defects", (double)++r->defects);
	/* where it came from: the state the run started from, or the steps since the last
	 * sound look (the forces' motion and the T1 pass: no plugin failed, or the step would
	 * have said so) */
	if (r->ctx.step == r->step_begin)
		vm_diag_add(d, "%s: error: mesh watchdog: the starting state (t = %s, %s) is not a "
			    "valid tissue: %s", r->pl->file, ts,
			    r->o.state_override ? r->o.state_override
			    : r->o.resume	 ? "the checkpoint"
						 : "the pipeline's tissue",
			    msg);
	else
		vm_diag_add(d, "%s: error: mesh watchdog at step %ld, t = %s (stage '%s'), after "
			    "the steps since t = %s, the last sound look: %s", r->pl->file,
			    r->ctx.step, ts, r->ctx.stage_name, gs, msg);
	return VM_EMESH;
}

/* After a failure: the last state the watchdog passed, for a look or a restart. */
void vm_run_keep_last_good(vm_run *r, vm_diag *d)
{
	if (!r->o.outdir || !r->good)
		return;
	char msg[1500], gs[32];
	vm_time_str(gs, sizeof gs, r->good_t, r->ctx.dt);
	if (vm_run_write_state(r, "state_last_good.json", r->good, r->good_t, msg, sizeof msg)) {
		vm_diag_add(d, "%s: error: %s", r->pl->file, msg);
		return;
	}
	r->kept_good = 1;
	vm_diag_add(d, "%s: note: the last sound state (t = %s) is in %s/state_last_good.json%s",
		    r->pl->file, gs, r->o.outdir,
		    r->have_ckpt ? "; the last checkpoint is intact" : "");
}
