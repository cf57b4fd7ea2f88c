/* T1 transitions on the cell-list mesh.
 *
 * Junction a->b with c1 on its left (holds a->b) and c2 on its right (holds b->a); a1
 * precedes a in c1, b1 follows b in c1, a2 follows a in c2, b2 precedes b in c2; c3 is a's
 * third cell, c4 b's. After the rotation b sits on c1's side and a on c2's:
 *   c1: a1 a b b1 -> a1 b b1       c3: a2 a a1 -> a2 a b a1
 *   c2: b2 b a a2 -> b2 a a2       c4: b1 b b2 -> b1 b a b2
 * junction a-a1 becomes b-a1, junction b-b2 becomes a-b2, a-b now separates c3 and c4. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tissue.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* The checks (the turn-over looks, the soundness of a T1's cells, its undo record and the
 * looks it makes due) are functions of their own, never inlined, so that callgrind counts
 * them apart (bench/checks_cost.sh, docs/physics.md "What the checks cost"); a call costs
 * a few instructions against their hundreds. */
#define T1_CHECK __attribute__((noinline))

/* The T1 pass's small searches (a vertex's cell or neighbour slot, a cell's neighbour of
 * a slot) take the answer by selects over every slot, not a branch at the one found:
 * which slot it is differs at every call, and a branch on it is missed at about every
 * other one. A neighbour slot is k + 1 < n ? k + 1 : 0, not (k + 1) % n: a division
 * on the path to the compare is tens of cycles. */

/* the vertex before slot k (0 <= k < n) of the cell list cv of n vertices */
static inline int vert_before(const int *cv, int k, int n)
{
	return cv[k > 0 ? k - 1 : n - 1];
}

/* v's first cell other than ca and cb, -1 if none */
static int third_cell(const vm_mesh *m, int v, int ca, int cb)
{
	int third = -1;
	for (int s = VM_MAXDEG - 1; s >= 0; s--) {
		int c = m->vcell[VM_MAXDEG * v + s];
		third = (c >= 0) & (c != ca) & (c != cb) ? c : third;
	}
	return third;
}

const char *vm_t1_blocked(const vm_mesh *m, int e, vm_t1_cells *cc)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	if (m->fixed[a] || m->fixed[b])
		return "junction touches a fixed vertex";
	if (m->vdeg[a] != 3 || m->vdeg[b] != 3)
		return "vertex of degree < 3 (tissue edge)";
	int c1 = -1, c2 = -1;
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = m->vcell[VM_MAXDEG * a + s];
		if (c < 0)
			continue;
		int k = vm_cell_find(m, c, a), n = m->cell_nv[c];
		const int *cv = vm_cell_verts(m, c);
		/* (k + 1) % n and (k + n - 1) % n by masks, k = -1 (a not in c) included */
		int nx = k + 1, pv = k - 1;
		nx -= n & -(nx >= n);
		pv += n & -(pv < 0);
		int is1 = cv[nx] == b, is2 = (is1 ^ 1) & (cv[pv] == b);
		c1 = is1 ? c : c1;
		c2 = is2 ? c : c2;
	}
	if (c1 < 0 || c2 < 0)
		return "junction on a free edge";
	int c3 = third_cell(m, a, c1, c2), c4 = third_cell(m, b, c1, c2);
	if (c3 < 0 || c4 < 0 || c3 == c4)
		return "degenerate neighbourhood";
	if (m->cell_nv[c1] <= 3 || m->cell_nv[c2] <= 3)
		return "a neighbouring cell is a triangle";
	cc->c1 = c1;
	cc->c2 = c2;
	cc->c3 = c3;
	cc->c4 = c4;
	return NULL;
}

/* Cell c is about to lose its first vertex: its second becomes the anchor of its unwrapped
 * centre. The two vertices' image counts need not agree across a periodic edge (each
 * counts its own crossings), so record the whole boxes that keep the centre continuous. */
static void reanchor(vm_mesh *m, int c)
{
	const int *cv = vm_cell_verts(m, c);
	int o = cv[0], nw = cv[1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * o, m->x + 2 * nw, d);
	const double L[2] = {m->box.lx, m->box.ly};
	const int per[2] = {m->box.periodic_x, m->box.periodic_y};
	for (int k = 0; k < 2; k++) {
		if (!per[k])
			continue;
		double u_old = m->x[2 * o + k] + (m->image[2 * o + k] + m->cell_shift[2 * c + k]) * L[k];
		double own = m->x[2 * nw + k] + m->image[2 * nw + k] * L[k];
		m->cell_shift[2 * c + k] = (int)nearbyint((u_old + d[k] - own) / L[k]);
	}
}

/* take the vertex at place k out of cell c */
static void cell_remove_at(vm_mesh *m, int c, int k)
{
	int *cv = vm_cell_verts(m, c), n = m->cell_nv[c];
	memmove(cv + k, cv + k + 1, (n - k - 1) * sizeof(int));
	m->cell_nv[c] = n - 1;
}

static void cell_remove(vm_mesh *m, int c, int v)
{
	cell_remove_at(m, c, vm_cell_find(m, c, v));
}

/* insert v right after u in cell c */
static void cell_insert_after(vm_mesh *m, int c, int u, int v)
{
	int *cv = vm_cell_verts(m, c), n = m->cell_nv[c], k = vm_cell_find(m, c, u);
	memmove(cv + k + 2, cv + k + 1, (n - k - 1) * sizeof(int));
	cv[k + 1] = v;
	m->cell_nv[c] = n + 1;
}

/* the first of v's junction slots that leads to nb, -1 if none */
static int slot_of(const vm_mesh *m, int v, int nb)
{
	int d = m->vdeg[v], k = -1;
	for (int s = VM_MAXDEG - 1; s >= 0; s--)
		k = (s < d) & (m->vnb[VM_MAXDEG * v + s] == nb) ? s : k;
	return k;
}

static void replace_cell(vm_mesh *m, int v, int from, int to)
{
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = m->vcell[VM_MAXDEG * v + s];
		m->vcell[VM_MAXDEG * v + s] = c == from ? to : c;
	}
}

/* the T1 of junction e, whose cells vm_t1_blocked found (cc, completed with the rewired
 * junctions). The new junction runs from a to b along the unit vector dir about the point
 * f of the way from a to b on the old one (apply: its midpoint); NULL: a->b turned by +90
 * degrees, which puts b on c1's side and a on c2's for a junction that shrank the
 * ordinary way. */
static int apply_at(vm_mesh *m, int e, double new_len, const double *dir, double f,
		    vm_t1_cells *cc_)
{
	vm_t1_cells cc = *cc_;
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	int grow = m->cell_nv[cc.c3] + 1 > m->cstride || m->cell_nv[cc.c4] + 1 > m->cstride;
	if (grow && vm_mesh_restride(m, 2 * m->cstride))
		return VM_ENOMEM;
	const int *v1 = vm_cell_verts(m, cc.c1), *v2 = vm_cell_verts(m, cc.c2);
	int n1 = m->cell_nv[cc.c1], n2 = m->cell_nv[cc.c2];
	int ka = vm_cell_find(m, cc.c1, a), kb = vm_cell_find(m, cc.c2, b);
	int a1 = vert_before(v1, ka, n1), b2 = vert_before(v2, kb, n2);

	/* cells about to lose their first vertex keep their unwrapped centre continuous */
	if (v1[0] == a)
		reanchor(m, cc.c1);
	if (v2[0] == b)
		reanchor(m, cc.c2);

	/* geometry: rotate a->b by +90 degrees about its midpoint, or along dir */
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	double l = sqrt(d[0] * d[0] + d[1] * d[1]);
	double ux = l > 0 ? d[0] / l : 1, uy = l > 0 ? d[1] / l : 0;
	/* each vertex moves in its own frame (a to mid - p, b to mid + p), so that wrapping
	 * counts a periodic image only when a vertex really crosses an edge */
	double px = -uy * 0.5 * new_len, py = ux * 0.5 * new_len;
	if (dir) {
		px = dir[0] * 0.5 * new_len;
		py = dir[1] * 0.5 * new_len;
	}
	m->x[2 * a] += f * d[0] - px;
	m->x[2 * a + 1] += f * d[1] - py;
	m->x[2 * b] += -(1 - f) * d[0] + px;
	m->x[2 * b + 1] += -(1 - f) * d[1] + py;
	vm_mesh_wrap_vertex(m, a);
	vm_mesh_wrap_vertex(m, b);

	/* cells */
	cell_remove_at(m, cc.c1, ka); /* where a and b sit: reanchor leaves the lists alone */
	cell_remove_at(m, cc.c2, kb);
	cell_insert_after(m, cc.c3, a, b);
	cell_insert_after(m, cc.c4, b, a);

	/* junctions: a-a1 -> b-a1, b-b2 -> a-b2 */
	int sa = slot_of(m, a, a1), sb = slot_of(m, b, b2);
	int e_aa1 = m->vedge[VM_MAXDEG * a + sa], e_bb2 = m->vedge[VM_MAXDEG * b + sb];
	m->vnb[VM_MAXDEG * a + sa] = b2;
	m->vedge[VM_MAXDEG * a + sa] = e_bb2;
	m->vnb[VM_MAXDEG * b + sb] = a1;
	m->vedge[VM_MAXDEG * b + sb] = e_aa1;
	m->vnb[VM_MAXDEG * a1 + slot_of(m, a1, a)] = b;
	m->vnb[VM_MAXDEG * b2 + slot_of(m, b2, b)] = a;
	m->edge[2 * e_aa1] = b;
	m->edge[2 * e_aa1 + 1] = a1;
	m->edge[2 * e_bb2] = a;
	m->edge[2 * e_bb2 + 1] = b2;
	replace_cell(m, a, cc.c1, cc.c4);
	replace_cell(m, b, cc.c2, cc.c3);
	m->topo_version++;
	cc.e1 = e_aa1;
	cc.e2 = e_bb2;
	*cc_ = cc;
	return VM_OK;
}

static int apply(vm_mesh *m, int e, double new_len, const double *dir, vm_t1_cells *cc)
{
	return apply_at(m, e, new_len, dir, 0.5, cc);
}

/* What a T1 changes, kept to put it back: where a sat in c1 and b in c2 (apply_at takes
 * each out of its list and puts it after the other in c3 and c4, which is all it does to
 * the lists) and c1's and c2's centre shifts, the positions of a, b and their neighbours
 * a1 (in c1) and b2 (in c2), their adjacency (a's and b's junctions and cells, a1's and
 * b2's neighbours) and the two junctions it rewires. Written before every checked T1, so
 * kept to what the T1 changes: the cells' lists are not copied, and a T1 at a cell of any
 * length is checked. */
typedef struct t1_undo {
	int c[4], k[2], shift[2][2];
	int v[4], image[4][2], vnb[4][VM_MAXDEG], vedge[2][VM_MAXDEG], vcell[2][VM_MAXDEG];
	double x[4][2];
	int e[2], ev[2][2];
	uint64_t version;
} t1_undo;

T1_CHECK static void undo_save(const vm_mesh *m, int e, const vm_t1_cells *cc, t1_undo *u)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	const int c[4] = {cc->c1, cc->c2, cc->c3, cc->c4};
	for (int k = 0; k < 4; k++)
		u->c[k] = c[k];
	const int *v1 = vm_cell_verts(m, cc->c1), *v2 = vm_cell_verts(m, cc->c2);
	int n1 = m->cell_nv[cc->c1], n2 = m->cell_nv[cc->c2];
	int ka = vm_cell_find(m, cc->c1, a), kb = vm_cell_find(m, cc->c2, b);
	u->k[0] = ka;
	u->k[1] = kb;
	for (int k = 0; k < 2; k++) {
		u->shift[k][0] = m->cell_shift[2 * c[k]];
		u->shift[k][1] = m->cell_shift[2 * c[k] + 1];
	}
	u->v[0] = a;
	u->v[1] = b;
	u->v[2] = vert_before(v1, ka, n1);
	u->v[3] = vert_before(v2, kb, n2);
	for (int k = 0; k < 4; k++) {
		int v = u->v[k];
		for (int q = 0; q < 2; q++) {
			u->x[k][q] = m->x[2 * v + q];
			u->image[k][q] = m->image[2 * v + q];
		}
		memcpy(u->vnb[k], m->vnb + VM_MAXDEG * v, sizeof u->vnb[k]);
	}
	for (int k = 0; k < 2; k++) {
		int v = u->v[k], f = m->vedge[VM_MAXDEG * v + slot_of(m, v, u->v[k + 2])];
		memcpy(u->vedge[k], m->vedge + VM_MAXDEG * v, sizeof u->vedge[k]);
		memcpy(u->vcell[k], m->vcell + VM_MAXDEG * v, sizeof u->vcell[k]);
		u->e[k] = f;
		u->ev[k][0] = m->edge[2 * f];
		u->ev[k][1] = m->edge[2 * f + 1];
	}
	u->version = m->topo_version;
}

/* insert v at place k of cell c */
static void cell_put(vm_mesh *m, int c, int k, int v)
{
	int *cv = vm_cell_verts(m, c), n = m->cell_nv[c];
	memmove(cv + k + 1, cv + k, (n - k) * sizeof(int));
	cv[k] = v;
	m->cell_nv[c] = n + 1;
}

/* the mesh as before the T1 u was saved for (the T1 done since, and nothing else on the
 * four cells' lists) */
static void undo_apply(vm_mesh *m, const t1_undo *u)
{
	cell_remove(m, u->c[2], u->v[1]);
	cell_remove(m, u->c[3], u->v[0]);
	cell_put(m, u->c[0], u->k[0], u->v[0]);
	cell_put(m, u->c[1], u->k[1], u->v[1]);
	for (int k = 0; k < 2; k++) {
		m->cell_shift[2 * u->c[k]] = u->shift[k][0];
		m->cell_shift[2 * u->c[k] + 1] = u->shift[k][1];
	}
	for (int k = 0; k < 4; k++) {
		int v = u->v[k];
		for (int q = 0; q < 2; q++) {
			m->x[2 * v + q] = u->x[k][q];
			m->image[2 * v + q] = u->image[k][q];
		}
		memcpy(m->vnb + VM_MAXDEG * v, u->vnb[k], sizeof u->vnb[k]);
	}
	for (int k = 0; k < 2; k++) {
		int v = u->v[k];
		memcpy(m->vedge + VM_MAXDEG * v, u->vedge[k], sizeof u->vedge[k]);
		memcpy(m->vcell + VM_MAXDEG * v, u->vcell[k], sizeof u->vcell[k]);
		m->edge[2 * u->e[k]] = u->ev[k][0];
		m->edge[2 * u->e[k] + 1] = u->ev[k][1];
	}
	m->topo_version = u->version;
}

/* lane by lane the lesser and the greater of a and b (b where they compare false: a NaN
 * in b is taken, one in a is not). The look's boxes are vmin(new, extreme), as the
 * per-lane tests they replaced (new < lo ? new : lo): a NaN is dropped as those dropped
 * it, and the boxes, so the pairs the look compares and the gap it notes, are theirs. */
static inline vm_v2d vmin(vm_v2d a, vm_v2d b)
{
#if defined(__SSE2__)
	return (vm_v2d)_mm_min_pd((__m128d)a, (__m128d)b);
#else
	return (vm_v2d){a[0] < b[0] ? a[0] : b[0], a[1] < b[1] ? a[1] : b[1]};
#endif
}

static inline vm_v2d vmax(vm_v2d a, vm_v2d b)
{
#if defined(__SSE2__)
	return (vm_v2d)_mm_max_pd((__m128d)a, (__m128d)b);
#else
	return (vm_v2d){a[0] > b[0] ? a[0] : b[0], a[1] > b[1] ? a[1] : b[1]};
#endif
}

/* the most a cell's margin counts (cell_star): what bounds d^2 by cap d */
#define T1_MARGIN_CAP 0.1
/* how far the moves add up before a cell that did not pass is asked again (its shape
 * seldom changes sooner; a cost, not a bound: its junctions' looks are made meanwhile) */
#define T1_ASK_AGAIN 0.01

/* The quick sound cell: is cell c, unwrapped as vm_cell_defect unwraps it, star-shaped
 * from the mean of its vertices p (every junction seen counter-clockwise from p by more
 * than VM_CROSS_EPS, and wound once about it) and within 2 of p? Then its junctions cut
 * the turn about p into sectors in order, each junction within its own, so that two that
 * are not neighbours lie in disjoint sectors and do not meet; within 2 of p a cross
 * product of differences of its vertices is off by a few 1e-14 at most, so none of those
 * vm_cell_defect compares has the wrong sign beyond VM_CROSS_EPS: it finds no crossing.
 * Its area, the sum of the n triangles' about p, is more than n VM_CROSS_EPS / 2, where
 * its shoelace sum is off by less than n 1e-14: positive there too. A convex cell is
 * star-shaped from p; so are most of a T1's cells that are not convex (a corner bent in):
 * vm_cell_defect, all pairs of junctions, is asked about the others only. With margin,
 * also how far its vertices may move (below): the same tests and the same answer, but
 * for the closing test of the walk in a small periodic box. */
static inline __attribute__((always_inline)) double cell_star(const vm_mesh *m,
							      const vm_vbox *vb, int c,
							      int margin)
{
	int n = m->cell_nv[c];
	double rel[2 * 32];
	if (n < 3 || n > 32)
		return -1;
	/* vm_cell_unwrap's sums of vm_box_delta, a vertex to a vector op (vm_vbox_delta: the
	 * same shifts, a zero's sign aside, which no compare below sees) */
	const int *cv = vm_cell_verts(m, c);
	const vm_v2d *X = (const vm_v2d *)m->x;
	vm_v2d *R = (vm_v2d *)rel, at = {0, 0}, sum = {0, 0}, lo = at, hi = at;
	R[0] = at;
	for (int k = 1; k < n; k++) {
		at += vm_vbox_delta(vb, X[cv[k]] - X[cv[k - 1]]);
		R[k] = at;
		sum += at;
		lo = vmin(lo, at);
		hi = vmax(hi, at);
	}
	/* a margin speaks of the polygon turned_over walks, junction by junction: the walk
	 * must close (in a periodic box with a side under twice a junction's length, that
	 * junction's shortest offset runs the other way round). It does where every periodic
	 * side is 8 or more: within 2 of p (below) the closing offset is under 4, half a
	 * side, and is the walk's own. */
	if (margin && !vm_t1_box_roomy(vb)) {
		vm_v2d shut = at + vm_vbox_delta(vb, X[cv[0]] - X[cv[n - 1]]);
		if (!(fabs(shut[0]) < 1e-6 && fabs(shut[1]) < 1e-6))
			return -1;
	}
	const vm_v2d p = sum / (vm_v2d){n, n};
	/* every vertex within 2 of p: the extremes' differences from p are the extremes of
	 * the differences (a rounded difference is monotonic in its operand) */
	vm_v2d dlo = lo - p, dhi = hi - p;
	if (!(dlo[0] > -2 && dlo[1] > -2 && dhi[0] < 2 && dhi[1] < 2))
		return -1;
	vm_v2d s = R[n - 1] - p;
	int up = 0;
	double dmin = T1_MARGIN_CAP, rs = sqrt(s[0] * s[0] + s[1] * s[1]);
	for (int k = 0; k < n; k++) {
		vm_v2d t = R[k] - p;
		double cr = s[0] * t[1] - s[1] * t[0];
		if (!(cr > VM_CROSS_EPS))
			return -1;
		up += s[1] < 0 && t[1] >= 0;
		if (margin) {
			double rt = sqrt(t[0] * t[0] + t[1] * t[1]);
			double dk = (cr - 1e-12) / (rs + rt + T1_MARGIN_CAP);
			dmin = dk < dmin ? dk : dmin;
			rs = rt;
		}
		s = t;
	}
	if (up != 1)
		return -1;
	if (!margin)
		return 1;
	/* Moves of at most d each (less a common translation, p carried with it) change the
	 * cross product cr of a junction's ends s and t about p by at most d (|s| + |t|) +
	 * d^2 <= d (|s| + |t| + cap) for d <= cap: while that is below cr, less 1e-12 for
	 * round-off, every one stays positive, so the turn about p stays wound once (it
	 * changes continuously, by sectors of less than a half turn each) and the cell
	 * star-shaped from p: simple. And within 2 of p, as above, so that no rounding puts a
	 * crossing where there is none. */
	double ext = -dlo[0];
	ext = -dlo[1] > ext ? -dlo[1] : ext;
	ext = dhi[0] > ext ? dhi[0] : ext;
	ext = dhi[1] > ext ? dhi[1] : ext;
	double d = 2 - ext < dmin ? 2 - ext : dmin;
	d -= 1e-9;
	return d > 0 ? d : 0;
}

static int cell_quick_sound(const vm_mesh *m, const vm_vbox *vb, int c)
{
	return cell_star(m, vb, c, 0) > 0;
}

/* ... and how far every vertex of the quick sound cell c may move (relative to a common
 * translation) while it stays a simple polygon: >= 0 (0: not far enough to count), or
 * -1 if it is not quick sound (nothing known) */
static double cell_margin(const vm_mesh *m, const vm_vbox *vb, int c)
{
	return cell_star(m, vb, c, 1);
}

int vm_t1_cell_quick_sound(const vm_mesh *m, int c)
{
	const vm_vbox vb = vm_vbox_of(&m->box);
	return cell_quick_sound(m, &vb, c);
}

double vm_t1_cell_margin(const vm_mesh *m, int c)
{
	const vm_vbox vb = vm_vbox_of(&m->box);
	return cell_margin(m, &vb, c);
}

/* how many of the T1's four cells are not simple polygons of positive area; with mg,
 * each cell's margin there too (cell_margin: -1 or 0 where none is known) */
T1_CHECK static int unsound_cells(const vm_mesh *m, const vm_t1_cells *cc, double *mg)
{
	const int c[4] = {cc->c1, cc->c2, cc->c3, cc->c4};
	const vm_vbox vb = vm_vbox_of(&m->box);
	int bad = 0;
	for (int k = 0; k < 4; k++) {
		int quick;
		if (mg)
			quick = (mg[k] = cell_margin(m, &vb, c[k])) >= 0;
		else
			quick = cell_quick_sound(m, &vb, c[k]);
		bad += !quick && vm_cell_defect(m, c[k], NULL, NULL, NULL) != VM_CELL_SOUND;
	}
	return bad;
}

/* The directions a T1 of junction e may give its new junction (from a to b), in the
 * order tried: perpendicular to the old one with b on c1's side of a->b (the ordinary
 * case), the same with b on the other side (a junction that shrank through zero within a
 * step points backwards, and +90 degrees from it would put b in c2), and, when the old
 * junction's direction no longer says where its cells are (it is shorter than the moves
 * that turned it, or its neighbours turned around it), the axis from the middle of c2's
 * corner at the junction to the middle of c1's: b, which is to join a1 and b1, toward
 * c1's, a toward c2's. t1_dirs gives the first two; t1_axis the third, 0 if there is
 * none (most T1s keep the first: the axis is found only when asked for, with the mesh as
 * t1_dirs saw it). */
static void t1_dirs(const vm_mesh *m, int e, double dir[3][2])
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	double l = sqrt(d[0] * d[0] + d[1] * d[1]);
	double ux = l > 0 ? d[0] / l : 1, uy = l > 0 ? d[1] / l : 0;
	dir[0][0] = -uy;
	dir[0][1] = ux;
	dir[1][0] = uy;
	dir[1][1] = -ux;
}

static int t1_axis(const vm_mesh *m, int e, const vm_t1_cells *cc, double axis[2])
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	const int *v1 = vm_cell_verts(m, cc->c1), *v2 = vm_cell_verts(m, cc->c2);
	int n1 = m->cell_nv[cc->c1], n2 = m->cell_nv[cc->c2];
	int ka = vm_cell_find(m, cc->c1, a), kb = vm_cell_find(m, cc->c2, b);
	/* c1's corner runs counter-clockwise from b1 to a1 about the midpoint, c2's from a2
	 * to b2 (either may be reflex) */
	const int nb[4] = {v1[(ka + 2) % n1], v1[(ka + n1 - 1) % n1], v2[(kb + 2) % n2],
			   v2[(kb + n2 - 1) % n2]}; /* b1, a1 (c1); a2, b2 (c2) */
	double th[4], w[2] = {0, 0};
	for (int k = 0; k < 4; k++) {
		double r[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * nb[k], r);
		r[0] -= 0.5 * d[0];
		r[1] -= 0.5 * d[1];
		if (!(r[0] * r[0] + r[1] * r[1] > 0))
			return 0;
		th[k] = atan2(r[1], r[0]);
	}
	for (int q = 0; q < 2; q++) {
		double arc = fmod(th[2 * q + 1] - th[2 * q] + 4 * M_PI, 2 * M_PI);
		double mid = th[2 * q] + 0.5 * arc;
		w[0] += q ? -cos(mid) : cos(mid);
		w[1] += q ? -sin(mid) : sin(mid);
	}
	double wl = sqrt(w[0] * w[0] + w[1] * w[1]);
	if (!(wl > 0))
		return 0;
	axis[0] = w[0] / wl;
	axis[1] = w[1] / wl;
	return 1;
}

/* One T1 pass's rule and callbacks. */
typedef struct t1_rule {
	double th2, to2, new_len; /* squared threshold and turnover; new length */
	vm_t1_veto_fn veto;
	vm_t1_place_fn place; /* with vdata */
	void *vdata;
	vm_t1_done_fn done;
	void *ddata;
	uint64_t *near; /* the listed pass's list, or NULL */
	double *due, *seen, total, to; /* the listed pass's turn-over looks (vm_t1_list) */
	long *looks; /* its counts: looks done, then skipped */
	int *blind; /* set when place moved a vertex the looks' bounds do not know of */
	uint32_t *dirty, stamp; /* the scanned pass: vertices a T1 of this pass came near */
	double *calm; /* the listed pass's bounds on lengths (vm_t1_list), or NULL */
	unsigned char *under;
	double th, to_len; /* threshold and turnover */
	double *cert; /* the listed pass's cells known simple (vm_t1_list), or NULL */
	double *retry; /* ... and not asked again before (cert + nc) */
} t1_rule;

/* The T1 of junction e along dir, judged: *bad = how many of its four cells it leaves
 * unsound. One that leaves some is judged again with its new vertices where the domain
 * holds them (r->place: a new vertex past a wall line crosses its wall cell's wall
 * junction, and the walls put it back anyway), and kept there if that is better. Only
 * such a T1 pays for place (a pass over the mesh); one sound as it is keeps its vertices
 * as the rule put them, and the step's confine after the pass holds them. */
static int apply_judged(vm_mesh *m, int e, const t1_rule *r, const double *dir,
			vm_t1_cells *cc, int *bad, double *mg)
{
	int rc = apply(m, e, r->new_len, dir, cc);
	if (rc)
		return rc;
	*bad = unsound_cells(m, cc, mg);
	if (!*bad || !r->place)
		return VM_OK;
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	const double xa[2] = {m->x[2 * a], m->x[2 * a + 1]}, xb[2] = {m->x[2 * b], m->x[2 * b + 1]};
	if ((rc = r->place(r->vdata, m, e)) < 0)
		return rc;
	if (rc > 0)
		*bad = unsound_cells(m, cc, mg);
	/* place holds every vertex of the mesh: one it moved besides a and b (an earlier
	 * T1's, which this pass left outside the domain as the rule put it) moved by an
	 * amount no look's bound counts, so every look is due from here on (this pass and,
	 * through the list, the next). a's and b's moves are counted by the T1's own
	 * bookkeeping (t1_kept, from where they were before it to where they end). */
	int ab = (m->x[2 * a] != xa[0] || m->x[2 * a + 1] != xa[1]) +
		 (m->x[2 * b] != xb[0] || m->x[2 * b + 1] != xb[1]);
	if (rc > ab && r->blind)
		*r->blind = 1;
	return VM_OK;
}

/* the junctions at the two vertices of a T1 moved with them: test them from now on, and
 * measure them anew (calm; they are all the junctions whose length the T1 changed) */
static void list_mark_t1(const vm_mesh *m, uint64_t *near, double *calm, int e)
{
	for (int q = 0; q < 2; q++) {
		int v = m->edge[2 * e + q];
		for (int s = 0; s < m->vdeg[v]; s++) {
			int f = m->vedge[VM_MAXDEG * v + s];
			near[f >> 6] |= 1ull << (f & 63);
			calm[f] = -INFINITY;
		}
	}
}

/* due + k where c (0 or 1) holds, else sink: by masks, so that no branch is taken on c */
static inline double *due_or_sink(double *due, int k, int c, double *sink)
{
	uintptr_t mk = -(uintptr_t)c;
	return (double *)(((uintptr_t)(due + (k & (int)mk)) & mk) | ((uintptr_t)sink & ~mk));
}

/* A T1 moved a and b (from old) and rewired a, b, a1 and b2. A turn-over look reads the
 * positions within two junctions of its junction's ends: the looks of the junctions
 * there are due as much earlier as a or b moved. It reads the adjacency of its ends and
 * of their neighbours: the looks of the junctions at one of the four are due. So are
 * those of the junctions next to them, unless their junction to the rewired vertex is
 * no shorter than turnover plus twice how far the look is still ahead: a look compares
 * what lies beyond a neighbour junction only once that is shorter than turnover, and
 * counts it as no nearer than what the junction has to shrink by until then, so that
 * the junction's shrinking alone bounds the rest of the gap, whatever the rewiring put
 * beyond it. */
static void due_mark_t1(const vm_mesh *m, const t1_rule *r, int e, const vm_t1_cells *cc,
			const double old[2][2])
{
	/* The walks below branch on no slot's content: which slot holds a vertex to pass
	 * over, whether one is empty, whether a neighbour is one of the four, differ at
	 * every T1 and were missed about 40 times a T1 (callgrind's branch simulation in the
	 * substrate channel). The slots to visit are packed first (each slot written, the
	 * count moved on past those kept: the same slots in the same order), so the loops
	 * run their fixed counts; a write that the walk makes only sometimes goes to sink
	 * where it does not. The same subtractions and stores on every due, in the same
	 * order: the same bits. */
	double *due = r->due, sink = 0;
	const int t[4] = {m->edge[2 * e], m->edge[2 * e + 1], m->edge[2 * cc->e1 + 1],
			  m->edge[2 * cc->e2 + 1]};
	double moved = 0;
	for (int i = 0; i < 2; i++) {
		double d[2];
		vm_box_delta(&m->box, old[i], m->x + 2 * t[i], d);
		double l = sqrt(d[0] * d[0] + d[1] * d[1]);
		moved = l > moved ? l : moved;
	}
	/* each junction with an end within two junctions of a or b once (more only where
	 * the tissue's loops are that short), but those at the four, due below: each
	 * neighbour u's others but for a1's and b2's, then each of u's other neighbours'
	 * others (the paths a-b-u and b-a-u reach a's and b's neighbours, which are b's and
	 * a's too). The slots by their count, VM_MAXDEG, not the degree (a vertex's slots
	 * past its degree hold -1) */
	for (int i = 0; i < 2; i++) {
		int us[VM_MAXDEG], nu = 0;
		for (int s = 0; s < VM_MAXDEG; s++) {
			int u = m->vnb[VM_MAXDEG * t[i] + s];
			us[nu] = u;
			nu += u != t[1 - i];
		}
		for (int k = 0; k < nu; k++) {
			int u = us[k], near = (u != t[2]) & (u != t[3]);
			const int *un = m->vnb + VM_MAXDEG * u, *ue = m->vedge + VM_MAXDEG * u;
			int ws[VM_MAXDEG], gs[VM_MAXDEG], nw = 0;
			for (int q = 0; q < VM_MAXDEG; q++) {
				int w = un[q];
				ws[nw] = w;
				gs[nw] = ue[q];
				nw += (w >= 0) & (w != t[i]);
			}
			for (int j = 0; j < nw; j++) {
				*due_or_sink(due, gs[j], near, &sink) -= moved;
				const int *wn = m->vnb + VM_MAXDEG * ws[j];
				const int *we = m->vedge + VM_MAXDEG * ws[j];
				int fs[VM_MAXDEG], nf = 0;
				for (int z = 0; z < VM_MAXDEG; z++) {
					fs[nf] = we[z];
					nf += (wn[z] >= 0) & (wn[z] != u);
				}
				for (int z = 0; z < nf; z++)
					due[fs[z]] -= moved;
			}
		}
	}
	for (int i = 0; i < 4; i++) {
		int v = t[i];
		const int *vn = m->vnb + VM_MAXDEG * v, *ve = m->vedge + VM_MAXDEG * v;
		for (int s = 0; s < VM_MAXDEG; s++) {
			int u = vn[s];
			if (u < 0)
				continue;
			due[ve[s]] = -INFINITY;
			/* u one of the four: its junctions are all due (at its own turn) */
			if (u == t[0] || u == t[1] || u == t[2] || u == t[3])
				continue;
			/* u's other junctions: what lies beyond u-v counts for their looks as
			 * no nearer than u-v has to shrink by to be shorter than turnover
			 * (before that no look compares it), so that a look ahead by less than
			 * half that stays a bound whatever the T1 put there. u-v measured once
			 * one of them is not due already (nothing to decide there). */
			double l = NAN;
			const int *ue = m->vedge + VM_MAXDEG * u;
			for (int q = 0; q < VM_MAXDEG; q++) {
				int g = ue[q]; /* -1 where vnb is: an empty slot */
				if (g < 0 || due[g] == -INFINITY)
					continue;
				if (isnan(l)) {
					double d[2];
					vm_box_delta(&m->box, m->x + 2 * v, m->x + 2 * u, d);
					l = sqrt(d[0] * d[0] + d[1] * d[1]) - 1e-9;
				}
				if (!(l >= r->to + 2 * (due[g] - r->total)))
					due[g] = -INFINITY;
			}
		}
	}
}

void vm_t1_due_mark(const vm_mesh *m, double *due, double total, double turnover, int e,
		    const vm_t1_cells *cc, const double old[2][2])
{
	const t1_rule r = {.due = due, .total = total, .to = turnover};
	due_mark_t1(m, &r, e, cc, old);
}

/* The scan's results no longer hold near a T1 of junction e: a junction's quick tests
 * (t1_try short of a candidate: its length, its look's due, may_have_turned) read the
 * positions within two junctions of its ends and the adjacency within one, and the T1
 * moved e's ends and rewired them and their neighbours a1 and b2 (the distance to the
 * four is the same before and after), and due_mark_t1 changed the dues of the junctions
 * with an end within two junctions of the four: every vertex within three junctions of
 * e's ends is stamped, and a junction with a stamped end is tested anew. */
static void scan_mark_t1(const vm_mesh *m, uint32_t *dirty, uint32_t stamp, int e)
{
	int ring[128], n = 0; /* at degree 3 at most 2 + 6 + 18 + 54 */
	for (int q = 0; q < 2; q++)
		if (dirty[m->edge[2 * e + q]] != stamp) {
			dirty[m->edge[2 * e + q]] = stamp;
			ring[n++] = m->edge[2 * e + q];
		}
	for (int hop = 0, from = 0; hop < 3; hop++) {
		int to = n;
		for (int i = from; i < to; i++)
			for (int s = 0; s < m->vdeg[ring[i]]; s++) {
				int u = m->vnb[VM_MAXDEG * ring[i] + s];
				if (u < 0 || dirty[u] == stamp)
					continue;
				dirty[u] = stamp;
				ring[n++] = u;
			}
		from = to;
	}
}

/* The four cells of a T1 changed (their lists, and a's and b's places): each is known
 * simple anew as far as its margin in the state kept says (mg, from the soundness check
 * that kept it; NULL: not known), and no look that its cells put off (seen NaN,
 * cells_simple) waits past that. Every junction whose cells the T1 changed is one of
 * theirs after it (a-b of c3 and c4, a1-b of c1 and c3, a-b2 of c2 and c4, the others
 * where they were), and each junction at one of their vertices is put off no longer than
 * the cell's new time: a look put off waits for the first of its two cells' times, and
 * the one the T1 did not change keeps its own, so the lesser of the wait and the new
 * time is no later than either. A look's own gap (seen a total) is due_mark_t1's. */
T1_CHECK static void cells_renew(const vm_mesh *m, const t1_rule *r, const vm_t1_cells *cc,
				 const double *mg)
{
	const int cl[4] = {cc->c1, cc->c2, cc->c3, cc->c4};
	for (int q = 0; q < 4; q++) {
		int c = cl[q], n = m->cell_nv[c];
		double until = mg && mg[q] > 0 ? r->total + mg[q] : -INFINITY, was = r->cert[c];
		const int *cv = vm_cell_verts(m, c);
		r->cert[c] = until;
		r->retry[c] = until > -INFINITY ? -INFINITY : r->total + T1_ASK_AGAIN;
		/* a look c put off waits no later than c's old time: nothing to bring forward
		 * if that has passed or the new time is no earlier */
		if (!(was > r->total) || until >= was)
			continue;
		/* by selects, not branches: whether a slot is empty, its look put off and its
		 * due later differ slot by slot and were mispredicted (the loop ran at under
		 * one instruction a cycle in the substrate channel). An empty slot reads and
		 * writes back junction 0's due unchanged; the same dues as the branches. Serial
		 * only (t1_kept, in the pass's serial part): on threads that store to due[0]
		 * could undo another thread's. */
		double *due = r->due;
		const double *seen = r->seen;
		for (int k = 0; k < n; k++) {
			const int *ve = m->vedge + VM_MAXDEG * cv[k];
			for (int s = 0; s < VM_MAXDEG; s++) {
				int f = ve[s], ok = f >= 0, fi = f & -ok;
				double d = due[fi], sn = seen[fi];
				uint64_t mk = -(uint64_t)(ok & (sn != sn) & !(d <= until)), bu, bd;
				memcpy(&bu, &until, sizeof bu);
				memcpy(&bd, &d, sizeof bd);
				bd = (bu & mk) | (bd & ~mk);
				memcpy(due + fi, &bd, sizeof bd);
			}
		}
	}
}

/* a T1 of junction e kept, its ends' positions before it in old */
T1_CHECK static void t1_kept(const t1_rule *r, const vm_mesh *m, int e, const vm_t1_cells *cc,
		    const double old[2][2], const double *mg)
{
	if (r->done)
		r->done(r->ddata, e, cc);
	if (r->near)
		list_mark_t1(m, r->near, r->calm, e);
	if (r->due)
		due_mark_t1(m, r, e, cc, old);
	if (r->dirty)
		scan_mark_t1(m, r->dirty, r->stamp, e);
	if (r->cert) /* the four cells' lists and a's and b's places changed */
		cells_renew(m, r, cc, mg);
}


/* vm_segments_cross(p1, p2, q1, q2), the same test; with g, a pair that does not cross lowers *g
 * to a lower bound on the squared distance between the two segments, if that is less:
 * 0 if they touch or cross, else from the side of each line the other segment keeps to
 * (its ends' distances to that line, which no point of it is nearer) */
static inline int cross_gap(const double *p1, const double *p2, const double *q1,
			    const double *q2, double *g)
{
	double d1 = vm_orient(q1, q2, p1), d2 = vm_orient(q1, q2, p2), e = VM_CROSS_EPS;
	int opp = (d1 > e && d2 < -e) || (d1 < -e && d2 > e);
	if (!opp && !g) /* most pairs stop here */
		return 0;
	double h = 0;
	if (!opp && d1 * d2 > 0) {
		/* q's line keeps p1-p2 to one side: by the nearer end's distance */
		double qx = q2[0] - q1[0], qy = q2[1] - q1[1], d = fabs(d1) < fabs(d2) ? d1 : d2;
		double l2 = qx * qx + qy * qy;
		if (d * d >= *g * l2)
			return 0; /* cannot lower *g */
		h = d * d / l2;
	}
	double d3 = vm_orient(p1, p2, q1), d4 = vm_orient(p1, p2, q2);
	if (opp && ((d3 > e && d4 < -e) || (d3 < -e && d4 > e)))
		return 1;
	if (!g)
		return 0;
	if (d3 * d4 > 0) {
		double px = p2[0] - p1[0], py = p2[1] - p1[1], d = fabs(d3) < fabs(d4) ? d3 : d4;
		double k = d * d / (px * px + py * py);
		h = k > h ? k : h;
	}
	*g = h < *g ? h : *g;
	return 0;
}

/* cross_gap(p1, o, q1, q2, g), o the origin, given what the look's four pairs share: d2 =
 * vm_orient(q1, q2, o), d3 = vm_orient(p1, o, q1), ql2 and pl2 the squared lengths of q2 -
 * q1 and o - p1 */
static inline int pair_gap(const double *p1, const double *q1, const double *q2, double d2,
			   double d3, double ql2, double pl2, double *g)
{
	const double o[2] = {0, 0};
	double d1 = vm_orient(q1, q2, p1), e = VM_CROSS_EPS;
	int opp = (d1 > e && d2 < -e) || (d1 < -e && d2 > e);
	if (!opp && !g)
		return 0;
	double h = 0;
	if (!opp && d1 * d2 > 0) {
		double d = fabs(d1) < fabs(d2) ? d1 : d2;
		if (d * d >= *g * ql2)
			return 0;
		h = d * d / ql2;
	}
	double d4 = vm_orient(p1, o, q2);
	if (opp && ((d3 > e && d4 < -e) || (d3 < -e && d4 > e)))
		return 1;
	if (!g)
		return 0;
	if (d3 * d4 > 0) {
		double d = fabs(d3) < fabs(d4) ? d3 : d4;
		double k = d * d / pl2;
		h = k > h ? k : h;
	}
	*g = h < *g ? h : *g;
	return 0;
}

/* Has junction a-b turned over in one of its cells: do the cell's junctions on either
 * side of it cross (a1-a with b-b1 in c1, b2-b with a-a2 in c2)? That is a cell's
 * corner at a or b closed through zero: the junction swung across its neighbour. With a
 * neighbour shorter than turnover too, the two short junctions may have swung across
 * together: the junctions on either side of the pair are compared as well. */
T1_CHECK static int turned_over(const vm_mesh *m, int e, const vm_t1_cells *cc, double to2)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	const int cl[2] = {cc->c1, cc->c2}, from[2] = {a, b};
	for (int q = 0; q < 2; q++) {
		const int *cv = vm_cell_verts(m, cl[q]);
		int n = m->cell_nv[cl[q]], k = vm_cell_find(m, cl[q], from[q]);
		/* the cell's corners k-2 .. k+3 relative to a (k, k+1 the junction) */
		double r[6][2];
		r[2][0] = r[2][1] = 0;
		for (int j = 3; j < 6; j++)
			vm_box_delta(&m->box, m->x + 2 * cv[(k + j - 3) % n],
				     m->x + 2 * cv[(k + j - 2) % n], r[j]);
		for (int j = 3; j < 6; j++) {
			r[j][0] += r[j - 1][0];
			r[j][1] += r[j - 1][1];
		}
		for (int j = 1; j >= 0; j--) {
			vm_box_delta(&m->box, m->x + 2 * cv[(k + j + 1 - 2 + n) % n],
				     m->x + 2 * cv[(k + j - 2 + n) % n], r[j]);
			r[j][0] += r[j + 1][0];
			r[j][1] += r[j + 1][1];
		}
		if (vm_segments_cross(r[1], r[2], r[3], r[4]))
			return 1;
		if (n < 5)
			continue;
		double lb = (r[4][0] - r[3][0]) * (r[4][0] - r[3][0]) +
			    (r[4][1] - r[3][1]) * (r[4][1] - r[3][1]);
		double la = (r[2][0] - r[1][0]) * (r[2][0] - r[1][0]) +
			    (r[2][1] - r[1][1]) * (r[2][1] - r[1][1]);
		if ((lb < to2 && vm_segments_cross(r[1], r[2], r[4], r[5])) ||
		    (la < to2 && vm_segments_cross(r[0], r[1], r[3], r[4])))
			return 1;
	}
	return 0;
}

/* d's two lanes into p */
static inline void vset(double *p, vm_v2d d)
{
	p[0] = d[0];
	p[1] = d[1];
}

/* may_have_turned's pairs beyond v, a neighbour of from (a-b's end a on side 0, b on side
 * 1), v at rv and from at rf relative to a: the junctions beyond v against the other
 * side's two (pa: a's, sb: b's; ob: the other side's box, low and high corners). 1 if
 * one crosses beyond a short v-from; else, if the look wants its gap, *g (squared)
 * lowered as the gap asks. Inlined with a constant side, so that the look picks no side at run time. */
static inline int look_beyond(const vm_mesh *m, const vm_vbox *vb, int side, int v, int from,
			      const double *rv, const double *rf, const double pa[2][2],
			      const double sb[2][2], const double *rb, const double ob[2][2],
			      double to2, double to, int want, double *g)
{
	const double o[2] = {0, 0};
	double dx = rv[0] - rf[0], dy = rv[1] - rf[1], l2 = dx * dx + dy * dy;
	int is_short = l2 < to2;
	/* a longer one's pairs are compared once it is short, not before it has shrunk by
	 * sh: they count for the gap as no nearer than that */
	double sh = 0, gv = *g;
	if (!is_short) {
		if (!want)
			return 0;
		sh = sqrt(l2) - to;
		sh *= sh;
		if (sh >= *g)
			return 0;
	}
	const vm_v2d *X = (const vm_v2d *)m->x, at = {rv[0], rv[1]};
	double rws[3][2];
	vm_v2d vlo = at, vhi = at;
	int nw = 0;
	/* the two junctions beyond v packed without a branch on the slot that holds from
	 * (it differs from look to look): every slot's is written and the count moves on
	 * past the ones kept; a slot passed over (from, or empty: -1, read as vertex 0)
	 * leaves the box as it was, since vmin(at, vlo) is vlo (vlo is no greater than at,
	 * or a NaN's lane, which minpd keeps), and so for vmax */
	for (int k = 0; k < 3; k++) {
		int w = m->vnb[VM_MAXDEG * v + k], keep = (w != from) & (w >= 0);
		vm_v2d rw = vm_vbox_delta(vb, X[w & ~(w >> 31)] - X[v]) + at;
		vset(rws[nw], rw);
		nw += keep;
		const vm_v2l mk = {-(long)keep, -(long)keep};
		rw = (vm_v2d)(((vm_v2l)rw & mk) | ((vm_v2l)at & ~mk));
		vlo = vmin(rw, vlo);
		vhi = vmax(rw, vhi);
	}
	/* the boxes of the junctions beyond v and of the other side's apart by no less than
	 * gv: none of their pairs crosses or lowers gv */
	/* lane by lane x > y ? x : y, then that > 0 ? it : 0: maxpd's rule (its second
	 * operand where the compare is false), the same numbers as those ternaries */
	const vm_v2d bl = {ob[0][0], ob[0][1]}, bh = {ob[1][0], ob[1][1]};
	const vm_v2d od = vmax(vmax(vlo - bh, bl - vhi), (vm_v2d){0, 0});
	double b2 = od[0] * od[0] + od[1] * od[1];
	if (b2 > 0 && (!want || b2 >= gv))
		nw = 0;
	for (int k = 0; k < nw; k++) {
		double *rw = rws[k];
		for (int j = 0; j < 2; j++) {
			/* beyond a's neighbour: against b's junctions; beyond b's: against a's */
			if (side ? cross_gap(pa[j], o, rv, rw, want ? &gv : NULL)
				 : cross_gap(rw, rv, rb, sb[j], want ? &gv : NULL)) {
				if (is_short)
					return 1;
				gv = 0;
			}
		}
	}
	gv = gv > sh ? gv : sh;
	*g = gv < *g ? gv : *g;
	return 0;
}

/* The cheap look before turned_over, from the vertex adjacency alone (no cell lists):
 * could the junctions on either side of a-b, or of a-b and a short neighbour, cross in
 * some cell? Every pair turned_over tests is among the pairs tested here (the pairs
 * beyond a neighbour are passed over together when the box of the two junctions beyond
 * it lies apart from the box of the other side's two, by more than the gap so far: none
 * of them can cross, nor be nearer than that). With gap, a
 * look that finds none says how far a vertex must move before one can (*gap: half the
 * smallest distance between the pairs compared, and between the pairs a neighbour
 * junction longer than to would bring, at least half what it has to shrink by to be
 * short; less 1e-9 for round-off), or INFINITY if its adjacency rules a look out. */
T1_CHECK static int may_have_turned(const vm_mesh *m, const vm_vbox *vb, int e, double to2, double to,
			   double *gap)
{
	const vm_v2d *X = (const vm_v2d *)m->x;
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	if (gap)
		*gap = INFINITY;
	if (m->vdeg[a] != 3 || m->vdeg[b] != 3)
		return 0;
	double o[2] = {0, 0}, rb[2], pa[3][2], sb[3][2];
	int pv[3], sv[3], np = 0, ns = 0;
	vset(rb, vm_vbox_delta(vb, X[b] - X[a]));
	/* a's junctions but a-b, and b's but b-a, packed without a branch on the slot that
	 * holds the other end (it differs from look to look): every slot's is written (a
	 * and b are of degree 3, so none is empty) and the count moves on past the ones
	 * kept; the same operations on the kept ones */
	for (int k = 0; k < 3; k++) {
		int u = m->vnb[VM_MAXDEG * a + k], w = m->vnb[VM_MAXDEG * b + k];
		pv[np] = u;
		vset(pa[np], vm_vbox_delta(vb, X[u] - X[a]));
		np += u != b;
		sv[ns] = w;
		vset(sb[ns], vm_vbox_delta(vb, X[w] - X[b]));
		sb[ns][0] += rb[0];
		sb[ns][1] += rb[1];
		ns += w != a;
	}
	if (np != 2 || ns != 2)
		return 0;
	double g = INFINITY; /* squared */
	/* cross_gap(pa[i], o, rb, sb[j]) for the four pairs, what depends on one of i and j
	 * made once: o's side of b's junction j, rb's side of a's junction i, their squared
	 * lengths (the same operations on the same operands: the same bits) */
	double d2[2], d3[2], ql2[2], pl2[2];
	for (int k = 0; k < 2; k++) {
		double qx = sb[k][0] - rb[0], qy = sb[k][1] - rb[1];
		double px = o[0] - pa[k][0], py = o[1] - pa[k][1];
		d2[k] = vm_orient(rb, sb[k], o);
		d3[k] = vm_orient(pa[k], o, rb);
		ql2[k] = qx * qx + qy * qy;
		pl2[k] = px * px + py * py;
	}
	for (int i = 0; i < 2; i++)
		for (int j = 0; j < 2; j++) {
			if (pair_gap(pa[i], rb, sb[j], d2[j], d3[i], ql2[j], pl2[i], gap ? &g : NULL))
				return 1;
		}
	/* the boxes of a's junctions (0) and b's (1): low and high corners */
	double bx[2][2][2];
	{
		const vm_v2d z = {0, 0}, r = {rb[0], rb[1]}, p0 = {pa[0][0], pa[0][1]},
			     p1 = {pa[1][0], pa[1][1]}, s0 = {sb[0][0], sb[0][1]},
			     s1 = {sb[1][0], sb[1][1]};
		vset(bx[0][0], vmin(p1, vmin(p0, z)));
		vset(bx[0][1], vmax(p1, vmax(p0, z)));
		vset(bx[1][0], vmin(s1, vmin(s0, r)));
		vset(bx[1][1], vmax(s1, vmax(s0, r)));
	}
	/* a short junction next to a-b: the junctions beyond it against the other side */
	int want = gap != NULL;
	if (look_beyond(m, vb, 0, pv[0], a, pa[0], o, pa, sb, rb, bx[1], to2, to, want, &g) ||
	    look_beyond(m, vb, 0, pv[1], a, pa[1], o, pa, sb, rb, bx[1], to2, to, want, &g) ||
	    look_beyond(m, vb, 1, sv[0], b, sb[0], rb, pa, sb, rb, bx[0], to2, to, want, &g) ||
	    look_beyond(m, vb, 1, sv[1], b, sb[1], rb, pa, sb, rb, bx[0], to2, to, want, &g))
		return 1;
	if (gap)
		*gap = 0.5 * sqrt(g) - 1e-9;
	return 0;
}

/* a junction of cell c other than e, shorter than turnover, turned over, that may have
 * its T1 (its cells in fc); -1 if none */
static int turned_in_cell(const vm_mesh *m, const t1_rule *r, int c, int e, vm_t1_cells *fc)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
	for (int k = 0; k < n; k++) {
		int a = cv[k], b = cv[(k + 1) % n], s = slot_of(m, a, b);
		if (s < 0)
			continue;
		int f = m->vedge[VM_MAXDEG * a + s];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		if (f == e || !(d[0] * d[0] + d[1] * d[1] < r->to2) || vm_t1_blocked(m, f, fc) ||
		    !turned_over(m, f, fc, r->to2) || (r->veto && r->veto(r->vdata, f)))
			continue;
		return f;
	}
	return -1;
}

/* The directions t1_turned tries after t1_dirs and t1_axis: turned from the first by 1
 * degree, 2, ... either way round, up to 179. */
#define T1_TURN_STEPS 179

/* None of t1_dirs and t1_axis leaves the T1's four cells simple (the mesh is as u saved
 * it): the T1 about the point f of the way along the junction (apply_at) along the
 * direction nearest dir0 that does, kept (1), if there is one (at f = 0.5 dir0 itself
 * was tried already); else the mesh is left as it was and 0 returned; < 0 on error. A
 * junction that shrank through zero within a step, to 1e-4 (flowing channels at zeta =
 * 0.2), has a direction that is round-off of the moves, and a neighbour within 0.01 can
 * lie across both perpendiculars and the axis while a direction between them is clear. */
static int t1_turned(vm_mesh *m, int e, const t1_rule *r, vm_t1_cells *cc, const t1_undo *u,
		     const double dir0[2], double f)
{
	for (int j = f == 0.5; j <= T1_TURN_STEPS; j++)
		for (int sg = -1; sg <= 1; sg += 2) {
			if (!j && sg > 0)
				continue;
			double th = sg * j * (M_PI / 180), c = cos(th), s = sin(th);
			double d[2] = {c * dir0[0] - s * dir0[1], s * dir0[0] + c * dir0[1]};
			int rc = apply_at(m, e, r->new_len, d, f, cc);
			if (rc)
				return rc;
			double mg[4];
			if (!unsound_cells(m, cc, r->cert ? mg : NULL)) {
				t1_kept(r, m, e, cc, u->x, r->cert ? mg : NULL);
				return 1;
			}
			undo_apply(m, u);
		}
	return 0;
}

/* The T1 of junction e as the pass carries it out: the first direction of t1_dirs that
 * leaves its four cells simple polygons of positive area. A direction that leaves one of
 * them crossed only by a junction of its own that has turned over (a spike of two short
 * junctions: the T1 shortens it to one, which then points the wrong way) is kept with
 * that junction's T1 too, if the two leave all their cells simple. If none does, the
 * direction nearest the first that does (t1_turned), about the junction's midpoint, else
 * about the points a quarter of the way from either end, else about either end: a
 * junction that turned over while longer than the threshold (up to turnover) has no
 * midpoint the rule singles out, and a neighbour of its cells can lie across every new
 * junction about its middle while one nearer an end is clear (channel_internal at zeta =
 * 0.2, Euler 0.01, seed 3, t = 395.79: junction 937-1031, 0.111 long, a spike of cell
 * 420, and vertex 941, 0.011 from 937, beyond every new junction about its middle); if
 * there is none, the one of
 * t1_dirs that leaves the fewest cells unsound if that is fewer than before; else the T1 is
 * undone, exactly, and 0 returned: the junction stays short and is tried again after the
 * next step, when its neighbours have moved. Returns the number of T1s kept (0, 1, 2). */
static int apply_checked(vm_mesh *m, int e, const t1_rule *r, vm_t1_cells *cc)
{
	t1_undo u, u2;
	double mg[4], *mgp = r->cert ? mg : NULL; /* the kept state's margins */
	undo_save(m, e, cc, &u);
	double dir[3][2];
	int best = -1, fewest = 5;
	t1_dirs(m, e, dir);
	for (int k = 0; k < 3; k++) {
		if (k == 2 && !t1_axis(m, e, cc, dir[2]))
			break;
		int bad, rc = apply_judged(m, e, r, dir[k], cc, &bad, mgp);
		if (rc)
			return rc;
		if (!bad) {
			t1_kept(r, m, e, cc, u.x, mgp);
			return 1;
		}
		const int cl[4] = {cc->c1, cc->c2, cc->c3, cc->c4};
		for (int q = 0; q < 4; q++) {
			vm_t1_cells fc;
			int f;
			if (vm_cell_defect(m, cl[q], NULL, NULL, NULL) == VM_CELL_SOUND ||
			    (f = turned_in_cell(m, r, cl[q], e, &fc)) < 0)
				continue;
			undo_save(m, f, &fc, &u2);
			double fdir[3][2];
			t1_dirs(m, f, fdir);
			for (int j = 0; j < 3; j++) {
				if (j == 2 && !t1_axis(m, f, &fc, fdir[2]))
					break;
				if ((rc = apply(m, f, r->new_len, fdir[j], &fc)))
					return rc;
				double mf[4];
				if (!unsound_cells(m, cc, mgp) &&
				    !unsound_cells(m, &fc, mgp ? mf : NULL)) {
					t1_kept(r, m, e, cc, u.x, mgp);
					t1_kept(r, m, f, &fc, u2.x, mgp ? mf : NULL);
					return 2;
				}
				undo_apply(m, &u2);
			}
			break;
		}
		if (bad < fewest) {
			fewest = bad;
			best = k;
		}
		undo_apply(m, &u);
	}
	/* the midpoint first, then the points a quarter of the way from either end, then
	 * the ends themselves */
	static const double centre[5] = {0.5, 0.25, 0.75, 0, 1};
	int rc = 0;
	for (int q = 0; q < 5 && !rc; q++)
		rc = t1_turned(m, e, r, cc, &u, dir[0], centre[q]);
	if (rc)
		return rc;
	if (unsound_cells(m, cc, NULL) > fewest) {
		int bad;
		rc = apply_judged(m, e, r, dir[best], cc, &bad, mgp);
		if (rc)
			return rc;
		t1_kept(r, m, e, cc, u.x, mgp);
		return 1;
	}
	return 0;
}

int vm_t1_apply(vm_mesh *m, int e, double new_len, vm_t1_cells *out)
{
	vm_t1_cells cc;
	if (vm_t1_blocked(m, e, &cc))
		return VM_EINVAL;
	int rc = apply(m, e, new_len, NULL, &cc);
	if (!rc && out)
		*out = cc;
	return rc;
}


void vm_t1_list_free(vm_t1_list *l)
{
	free(l->near);
	free(l->due);
	free(l->seen);
	free(l->scan);
	free(l->scan_len2);
	free(l->scan_gap);
	free(l->dirty);
	free(l->calm);
	free(l->under);
	free(l->cert);
	memset(l, 0, sizeof *l);
}

/* The listed pass measured junction e (len2, squared): how long it stays on its side of
 * threshold and turnover. Its length changes by at most twice the sum of the moves since
 * (both ends), so that it is no shorter than l - 2 (total' - total) and no longer than
 * l + 2 (total' - total) at a later pass's total': longer than both while that is more
 * than max(threshold, turnover); between them while it is within both; a candidate
 * (shorter than threshold) is measured at every pass. Less 1e-9 for round-off, as the
 * looks' gaps. */
static inline void calm_note(const t1_rule *r, int e, double len2)
{
	if (len2 < r->th2) {
		r->calm[e] = -INFINITY;
		return;
	}
	double l = sqrt(len2);
	if (len2 >= r->to2) {
		double top = r->th > r->to_len ? r->th : r->to_len;
		r->calm[e] = r->total + 0.5 * (l - top) - 1e-9;
		r->under[e] = 0;
	} else {
		double room = l - r->th < r->to_len - l ? l - r->th : r->to_len - l;
		r->calm[e] = r->total + 0.5 * room - 1e-9;
		r->under[e] = 1;
	}
}

/* Are both cells of junction e known simple polygons (r->cert), so that e has not turned
 * over (turned_over compares junctions of one of its cells) and its look cannot change
 * what the pass does? A cell not known is asked (cell_margin) and, if it passes, known
 * from then on while the moves since add up to less than its margin. Degree 3 at both
 * ends only (a look at another is none). With `ask` 0, nothing is written (the scan). */
static inline int cells_known(const vm_mesh *m, const vm_vbox *vb, const t1_rule *r, int e,
			      int ask, double *until)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	if (m->vdeg[a] != 3 || m->vdeg[b] != 3)
		return 0;
	const int *ca = m->vcell + VM_MAXDEG * a, *cb = m->vcell + VM_MAXDEG * b;
	int both = 0;
	double u = INFINITY;
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = ca[s];
		if (c < 0 || (c != cb[0] && c != cb[1] && c != cb[2]))
			continue;
		both++;
		if (!(r->total < r->cert[c])) {
			double d;
			if (!ask || r->total < r->retry[c])
				return 0;
			if (!((d = cell_margin(m, vb, c)) > 0)) {
				r->retry[c] = r->total + T1_ASK_AGAIN;
				return 0;
			}
			r->cert[c] = r->total + d;
		}
		u = r->cert[c] < u ? r->cert[c] : u;
	}
	if (until)
		*until = u;
	return both == 2;
}

/* ... asking: then e's look is put off until the first of its cells is no longer known
 * (due[e], with seen[e] NaN: no look made, no gap noted; a T1 at either cell brings it
 * forward to that cell's new time, t1_kept) */
T1_CHECK static int cells_simple(const vm_mesh *m, const vm_vbox *vb, const t1_rule *r, int e)
{
	double until;
	if (!cells_known(m, vb, r, e, 1, &until))
		return 0;
	r->due[e] = until;
	r->seen[e] = NAN;
	return 1;
}

/* t1_try's result for the listed junctions of word w in bits, from lane k0 on (k0 even),
 * from their calm alone: those it says nothing of, to be tested (a T1's place moved a
 * vertex no bound counts: every junction is). The others are longer than both, nothing
 * to do, or between them with their looks not due, looks skipped: *skipped (which of
 * bits). A junction's answer is three compares (total < calm, under, total < due), each
 * taken or not as its data say: a branch on them misses at every third listed junction.
 * So they are made for the word's lanes at once, two by two, into masks (the list's
 * arrays are padded to whole words), and the pass branches only on the junctions left
 * to test. */
static inline uint64_t calm_todo(const t1_rule *r, int w, int k0, uint64_t bits,
				 uint64_t *skipped)
{
	*skipped = 0;
	if (*r->blind)
		return bits;
	const double *calm = r->calm + 64 * w, *due = r->due + 64 * w;
	const unsigned char *under = r->under + 64 * w;
	uint64_t c = 0, d = 0, nu = 0; /* calm holds; look not due; not under */
#if defined(__SSE2__)
	const __m128d t = _mm_set1_pd(r->total);
	for (int k = k0; k < 64; k += 2) {
		c |= (uint64_t)_mm_movemask_pd(_mm_cmplt_pd(t, _mm_loadu_pd(calm + k))) << k;
		d |= (uint64_t)_mm_movemask_pd(_mm_cmplt_pd(t, _mm_loadu_pd(due + k))) << k;
	}
	const __m128i z = _mm_setzero_si128();
	for (int k = k0 & ~15; k < 64; k += 16) {
		__m128i u = _mm_loadu_si128((const __m128i *)(under + k));
		nu |= (uint64_t)(unsigned)_mm_movemask_epi8(_mm_cmpeq_epi8(u, z)) << k;
	}
#else
	for (int k = k0; k < 64; k++) {
		c |= (uint64_t)(r->total < calm[k]) << k;
		d |= (uint64_t)(r->total < due[k]) << k;
		nu |= (uint64_t)(under[k] == 0) << k;
	}
#endif
	*skipped = bits & c & ~nu & d;
	return bits & ~(c & (nu | d));
}

/* junction e: a T1 if it is shorter than the threshold (the length test as in the geometry
 * pass: pairs, the minimum image by masks), or shorter than turnover and turned over, and
 * neither blocked nor vetoed, as apply_checked carries it out: the number of T1s done, <
 * 0 on error. *len2 = its squared length. */
/* t1_try past the junction's length and its look's due: the look, and a T1 if it finds a
 * turn-over or the junction is a candidate. Out of line: most junctions the pass
 * measures stop short of it, and its frame would be theirs. */
static __attribute__((noinline)) int t1_look_apply(vm_mesh *m, const vm_vbox *vb, int e,
						   const t1_rule *r, double len2)
{
	if (len2 >= r->th2) {
		if (r->cert && !*r->blind && cells_simple(m, vb, r, e)) {
			r->looks[1]++;
			return 0;
		}
		if (r->due)
			r->looks[0]++;
		double gap;
		if (!may_have_turned(m, vb, e, r->to2, r->to, r->due ? &gap : NULL)) {
			if (r->due) {
				r->due[e] = r->total + gap;
				r->seen[e] = r->total;
			}
			return 0;
		}
	}
	vm_t1_cells cc;
	if (vm_t1_blocked(m, e, &cc) || (len2 >= r->th2 && !turned_over(m, e, &cc, r->to2)) ||
	    (r->veto && r->veto(r->vdata, e)))
		return 0;
	return apply_checked(m, e, r, &cc); /* the cells just found: not looked for again */
}

static inline int t1_try(vm_mesh *m, const vm_vbox *vb, int e, const t1_rule *r,
			 double *len2)
{
	const vm_v2d *X = (const vm_v2d *)m->x;
	vm_v2d d = vm_vbox_delta(vb, X[m->edge[2 * e + 1]] - X[m->edge[2 * e]]);
	*len2 = d[0] * d[0] + d[1] * d[1];
	if (r->calm)
		calm_note(r, e, *len2);
	if (*len2 >= r->th2 && *len2 >= r->to2)
		return 0;
	/* the turn-over look, unless no vertex has moved far enough since the last one to
	 * make it find a crossing */
	if (*len2 >= r->th2 && r->due && r->total < r->due[e] && !*r->blind) {
		r->looks[1]++;
		return 0;
	}
	return t1_look_apply(m, vb, e, r, *len2);
}

int vm_t1_pass(vm_mesh *m, double threshold, double new_len, double turnover,
	       vm_t1_veto_fn veto, vm_t1_place_fn place, void *vdata, vm_t1_done_fn done,
	       void *ddata)
{
	int count = 0;
	double len2;
	const t1_rule r = {threshold * threshold, turnover * turnover, new_len, veto, place, vdata,
			   done, ddata, NULL, NULL, NULL, 0, turnover, NULL, NULL, NULL, 0, NULL,
			   NULL, threshold, turnover, NULL, NULL};
	const vm_vbox vb = vm_vbox_of(&m->box);
	for (int e = 0; e < m->ne; e++) {
		int rc = t1_try(m, &vb, e, &r, &len2);
		if (rc < 0)
			return rc;
		count += rc;
	}
	return count;
}

/* ---- the scan: the turn-over looks a pass makes, on the threads ---- */
/* A pass's serial part measures only the junctions its calm does not settle, and a
 * length costs it no more than reading a scanned one would (two positions against two
 * stamps and the scan's own arrays, written on another core): what pays on the threads
 * is the look (may_have_turned, hundreds of instructions), due for a few junctions a
 * pass. So the scan makes the looks the pass would make at its start, for the junctions
 * no calm skips then, and leaves every other junction to the pass's own t1_try. */
enum {
	SCAN_NONE,  /* no look scanned: tested in full (t1_try), as on one thread */
	SCAN_NONE_FOUND, /* a look that found no turn-over: its due and seen set, counted */
};

/* junctions per item of the scan: 16 words of the list (a fixed size, so that the
 * items do not depend on the thread count; each junction's result is its own anyway) */
#define SCAN_WORDS 16

typedef struct scan_job {
	const vm_mesh *m;
	const vm_vbox *vb;
	const t1_rule *r;
	const uint64_t *near; /* NULL: every junction */
	vm_t1_list *l;
} scan_job;

/* for the junctions of words 16 k .. at the pass's start, the look t1_try would make
 * (between threshold and turnover long, its look due, no calm settling it), reading
 * nothing the pass writes before it and writing only l's scan */
static void scan_words(void *arg, int item)
{
	const scan_job *j = arg;
	const vm_mesh *m = j->m;
	const t1_rule *r = j->r;
	vm_t1_list *l = j->l;
	const vm_v2d *X = (const vm_v2d *)m->x;
	int w1 = (item + 1) * SCAN_WORDS < l->nwords ? (item + 1) * SCAN_WORDS : l->nwords;
	for (int w = item * SCAN_WORDS; w < w1; w++) {
		int left = m->ne - 64 * w; /* junctions in this word */
		uint64_t bits = j->near ? j->near[w] : ~0ull;
		if (left < 64)
			bits &= (1ull << left) - 1;
		memset(l->scan + 64 * w, SCAN_NONE, (size_t)(left < 64 ? left : 64));
		while (bits) {
			int b = __builtin_ctzll(bits), e = 64 * w + b;
			bits &= bits - 1;
			/* calm_todo at the pass's start (nothing blind yet) */
			if (r->total < r->calm[e] && (!r->under[e] || r->total < r->due[e]))
				continue;
			if (r->total < r->due[e])
				continue; /* a look not due: t1_try skips it */
			if (r->cert && cells_known(m, j->vb, r, e, 0, NULL))
				continue; /* t1_try skips its look too */
			vm_v2d d = vm_vbox_delta(j->vb, X[m->edge[2 * e + 1]] - X[m->edge[2 * e]]);
			double len2 = d[0] * d[0] + d[1] * d[1], gap;
			if (len2 >= r->th2 && len2 < r->to2 &&
			    !may_have_turned(m, j->vb, e, r->to2, r->to, &gap)) {
				l->scan[e] = SCAN_NONE_FOUND;
				l->scan_len2[e] = len2;
				l->scan_gap[e] = gap;
			}
		}
	}
}

/* t1_try for junction e: a look scanned for it while no T1 of this pass came near it
 * and no place moved a vertex besides its T1's two (blind: any position may have
 * changed), else the test in full; the same result, side effects and counts either way */
static inline int t1_next(vm_mesh *m, const vm_vbox *vb, int e, const t1_rule *r,
		   const vm_t1_list *l, double *len2)
{
	if (!l->scan || l->scan[e] != SCAN_NONE_FOUND || *r->blind ||
	    r->dirty[m->edge[2 * e]] == r->stamp || r->dirty[m->edge[2 * e + 1]] == r->stamp)
		return t1_try(m, vb, e, r, len2);
	/* t1_try's path to a look that finds nothing, with the look's gap scanned */
	*len2 = l->scan_len2[e];
	calm_note(r, e, *len2);
	r->looks[0]++;
	r->due[e] = r->total + l->scan_gap[e];
	r->seen[e] = r->total;
	return 0;
}

/* the scan's arrays for m (NULL scan: no scan this pass, out of memory) */
static void scan_alloc(vm_t1_list *l, const vm_mesh *m)
{
	if (l->scan_ne < m->ne || l->scan_nv < m->nv) {
		free(l->scan);
		free(l->scan_len2);
		free(l->scan_gap);
		free(l->dirty);
		l->scan = malloc((size_t)m->ne + 1);
		l->scan_len2 = malloc(((size_t)m->ne + 1) * sizeof(double));
		l->scan_gap = malloc(((size_t)m->ne + 1) * sizeof(double));
		l->dirty = calloc((size_t)m->nv + 1, sizeof(uint32_t));
		l->stamp = 0;
		l->scan_ne = m->ne;
		l->scan_nv = m->nv;
		if (!l->scan || !l->scan_len2 || !l->scan_gap || !l->dirty) {
			free(l->scan);
			free(l->scan_len2);
			free(l->scan_gap);
			free(l->dirty);
			l->scan = NULL;
			l->scan_len2 = l->scan_gap = NULL;
			l->dirty = NULL;
			l->scan_ne = l->scan_nv = 0;
			return;
		}
	}
	if (++l->stamp == 0) { /* wrapped: stamps of 2^32 passes ago would match */
		memset(l->dirty, 0, ((size_t)m->nv + 1) * sizeof(uint32_t));
		l->stamp = 1;
	}
}

int vm_t1_pass_listed(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
		      double new_len, double turnover, vm_t1_veto_fn veto,
		      vm_t1_place_fn place, void *vdata, vm_t1_done_fn done, void *ddata)
{
	return vm_t1_pass_listed_on(m, l, moved, threshold, new_len, turnover, veto, place,
				    vdata, done, ddata, NULL);
}

int vm_t1_pass_listed_on(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
			 double new_len, double turnover, vm_t1_veto_fn veto,
			 vm_t1_place_fn place, void *vdata, vm_t1_done_fn done, void *ddata,
			 vm_pool *pool)
{
	double skin = l->skin;
	const vm_vbox vb = vm_vbox_of(&m->box);
	l->moved += moved;
	l->total += moved;
	/* a junction off the list was >= max(threshold, turnover) + 2 skin long, and each end
	 * has moved less than skin since: it is still longer than both (NaN compares false:
	 * rebuild) */
	int rules = l->threshold != threshold || l->turnover != turnover;
	int rebuild = l->mesh != m || l->ne != m->ne || l->version != m->topo_version ||
		      !l->near || !(l->moved < 0.999 * skin) || rules || l->cert_nc != m->nc;
	int count = 0;
	if (rebuild) {
		if (l->mesh != m || l->ne != m->ne || !l->near || l->cert_nc != m->nc) {
			double keep_skin = l->skin;
			int keep_nc = l->no_cert;
			vm_t1_list_free(l);
			l->skin = keep_skin;
			l->no_cert = keep_nc;
			l->nwords = (m->ne + 63) / 64;
			/* due, calm and under padded to whole words for calm_todo: the lanes past
			 * the last junction say nothing (no bit of near stands for them) */
			size_t np = 64 * (size_t)(l->nwords ? l->nwords : 1);
			l->near = malloc((size_t)(l->nwords ? l->nwords : 1) * sizeof(uint64_t));
			l->due = malloc(np * sizeof(double));
			l->seen = malloc((size_t)(m->ne ? m->ne : 1) * sizeof(double));
			l->calm = malloc(np * sizeof(double));
			l->under = malloc(np);
			l->cert = malloc(2 * (size_t)(m->nc ? m->nc : 1) * sizeof(double));
			if (!l->near || !l->due || !l->seen || !l->calm || !l->under || !l->cert) {
				vm_t1_list_free(l);
				l->skin = keep_skin;
				l->no_cert = keep_nc;
				return VM_ENOMEM;
			}
			for (size_t e = (size_t)m->ne; e < np; e++) {
				l->due[e] = l->calm[e] = -INFINITY;
				l->under[e] = 0;
			}
			l->mesh = m;
			l->ne = m->ne;
			l->cert_nc = m->nc;
			l->total = NAN; /* every look due */
		}
		/* positions or topology changed in an unknown way, or the rule (a look's gap
		 * reads turnover): every look is due; else the looks' dues are rebased to a
		 * total of 0 (keeping its round-off small). Every junction is measured. */
		int fresh = l->version != m->topo_version || !isfinite(l->total) || rules;
		for (int e = 0; e < m->ne; e++) {
			l->due[e] = fresh ? -INFINITY : l->due[e] - l->total;
			l->seen[e] = fresh ? 0 : l->seen[e] - l->total;
			l->calm[e] = -INFINITY;
		}
		for (int c = 0; c < 2 * m->nc; c++) /* a cell known simple as a look's gap is */
			l->cert[c] = fresh ? -INFINITY : l->cert[c] - l->total;
		l->threshold = threshold;
		l->turnover = turnover;
		l->total = 0;
		l->moved = 0;
		memset(l->near, 0, (size_t)l->nwords * sizeof(uint64_t));
	}
	long looks[2] = {0, 0};
	int blind = 0;
	/* on more than one thread, the turn-over looks due at the pass's start first, on
	 * the threads; then the pass in order, as on one, taking a junction's scanned look
	 * while no T1 of this pass has come near it (scan_mark_t1) */
	int scanned = vm_pool_threads(pool) > 1 && m->ne > 0;
	if (scanned)
		scan_alloc(l, m);
	scanned = scanned && l->scan;
	vm_t1_list *sl = scanned ? l : &(vm_t1_list){0};
	const t1_rule r = {threshold * threshold, turnover * turnover, new_len, veto, place, vdata,
			   done, ddata, l->near, l->due, l->seen, l->total, turnover, looks, &blind,
			   scanned ? l->dirty : NULL, l->stamp, l->calm, l->under, threshold,
			   turnover, l->no_cert ? NULL : l->cert, l->cert + m->nc};
	if (scanned) {
		scan_job j = {m, &vb, &r, rebuild ? NULL : l->near, l};
		vm_pool_run(pool, (l->nwords + SCAN_WORDS - 1) / SCAN_WORDS, scan_words, &j);
	}
	if (rebuild) {
		double top = (threshold > turnover ? threshold : turnover) + 2 * skin;
		double keep = top * top;
		for (int e = 0; e < m->ne; e++) {
			double len2;
			int rc = t1_next(m, &vb, e, &r, sl, &len2);
			if (rc < 0)
				return rc;
			if (len2 < keep)
				l->near[e >> 6] |= 1ull << (e & 63);
			count += rc;
		}
	} else {
		/* the listed junctions in index order; a T1 may list later ones of this word
		 * or of later words (list_mark_t1), which this pass then tests too (as
		 * vm_t1_pass would): the word is read again after one, and its calm answers
		 * taken again for the junctions after it (after a place that made the pass
		 * blind, too); a junction's answer counts as the pass reaches it */
		for (int w = 0; w < l->nwords; w++) {
			uint64_t bits = l->near[w], skipped;
			uint64_t todo = calm_todo(&r, w, 0, bits, &skipped);
			while (todo) {
				int b = __builtin_ctzll(todo), e = 64 * w + b;
				double len2;
				int rc = t1_next(m, &vb, e, &r, sl, &len2);
				if (rc < 0)
					return rc;
				count += rc;
				/* the bits above b (2 << 63 is 0: none) */
				uint64_t above = ~((2ull << b) - 1), again;
				todo &= above;
				if (rc || blind) {
					bits = (rc ? l->near[w] : bits) & above;
					todo = calm_todo(&r, w, (b + 1) & ~1, bits, &again);
					skipped = (skipped & ~above) | again;
				}
			}
			looks[1] += __builtin_popcountll(skipped);
		}
	}
	l->version = m->topo_version;
	if (blind) { /* every look due at the next pass too, the list built anew */
		l->moved = INFINITY;
		l->total = NAN;
	}
	l->looks += looks[0];
	l->skipped += looks[1];
	return count;
}
