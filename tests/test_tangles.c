/* A tissue stays a tissue: each way a cell was seen to become self-intersecting or
 * inverted in the study's scenes, as a small mesh that the T1 pass must leave with every
 * cell a simple polygon of positive area (docs/physics.md, "T1s that keep every cell
 * simple"), and the scenes themselves, watched at every step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"
#include "run/run_state.h"
#include "vmflow/lattice.h"
#include "vmflow/t1.h"

static int junction_of(const vm_mesh *m, int u, int v);

static vm_mesh *lattice(int nx, int ny)
{
	vm_mesh *m;
	char err[256];
	vm_lattice_spec s = {nx, ny, 1.0, 1};
	ck_assert_msg(vm_lattice_hex(&m, &s, err, sizeof err) == VM_OK, "%s", err);
	return m;
}

static int unsound(const vm_mesh *m)
{
	int bad = 0;
	for (int c = 0; c < m->nc; c++)
		bad += vm_cell_defect(m, c, NULL, NULL, NULL) != VM_CELL_SOUND;
	return bad;
}

/* the vertex of cell c after (step +1) or before (step -1) vertex v */
static int around(const vm_mesh *m, int c, int v, int step)
{
	int n = m->cell_nv[c], k = vm_cell_find(m, c, v);
	return vm_cell_verts(m, c)[(k + n + step) % n];
}

/* put a and b of junction e at mid -/+ h (dx, dy) about the junction's midpoint */
static void place(vm_mesh *m, int e, double h, double dx, double dy)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	double mid[2] = {m->x[2 * a] + 0.5 * d[0], m->x[2 * a + 1] + 0.5 * d[1]};
	m->x[2 * a] = mid[0] - h * dx;
	m->x[2 * a + 1] = mid[1] - h * dy;
	m->x[2 * b] = mid[0] + h * dx;
	m->x[2 * b + 1] = mid[1] + h * dy;
	vm_mesh_wrap_vertex(m, a);
	vm_mesh_wrap_vertex(m, b);
}

static void unit_of(const vm_mesh *m, int e, double u[2])
{
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * m->edge[2 * e], m->x + 2 * m->edge[2 * e + 1], d);
	double l = hypot(d[0], d[1]);
	u[0] = d[0] / l;
	u[1] = d[1] / l;
}

/* Junction e (a-b, its T1's cells cc) shortened to 0.002 about its midpoint, with c1's
 * vertex two after b pulled to 0.002 of that midpoint on c1's side and c4's vertex two
 * after b put on the junction's line 0.002 beyond b: wherever and at whatever angle the T1
 * puts its new vertex, it lands across one of their junctions. */
static void crowd_junction(vm_mesh *m, int e, const vm_t1_cells *cc)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	double u[2], d[2];
	unit_of(m, e, u);
	place(m, e, 0.002, u[0], u[1]);
	int w = around(m, cc->c1, b, 2);
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	m->x[2 * w] = m->x[2 * a] + 0.5 * d[0] - 0.002 * u[1];
	m->x[2 * w + 1] = m->x[2 * a + 1] + 0.5 * d[1] + 0.002 * u[0];
	vm_mesh_wrap_vertex(m, w);
	int w2 = around(m, cc->c4, b, 2);
	m->x[2 * w2] = m->x[2 * b] + 0.002 * u[0];
	m->x[2 * w2 + 1] = m->x[2 * b + 1] + 0.002 * u[1];
	vm_mesh_wrap_vertex(m, w2);
}

/* m is keep to the bit: positions, images, junctions, adjacency, cells and their shifts */
static void ck_mesh_same(const vm_mesh *m, const vm_mesh *keep)
{
	ck_assert_mem_eq(m->x, keep->x, 2 * (size_t)m->nv * sizeof(double));
	ck_assert_mem_eq(m->image, keep->image, 2 * (size_t)m->nv * sizeof(int));
	ck_assert_mem_eq(m->edge, keep->edge, 2 * (size_t)m->ne * sizeof(int));
	ck_assert_mem_eq(m->vnb, keep->vnb, VM_MAXDEG * (size_t)m->nv * sizeof(int));
	ck_assert_mem_eq(m->vedge, keep->vedge, VM_MAXDEG * (size_t)m->nv * sizeof(int));
	ck_assert_mem_eq(m->vcell, keep->vcell, VM_MAXDEG * (size_t)m->nv * sizeof(int));
	ck_assert_mem_eq(m->cell_nv, keep->cell_nv, (size_t)m->nc * sizeof(int));
	ck_assert_mem_eq(m->cell_shift, keep->cell_shift, 2 * (size_t)m->nc * sizeof(int));
	for (int c = 0; c < m->nc; c++)
		ck_assert_mem_eq(vm_cell_verts(m, c), vm_cell_verts(keep, c),
				 m->cell_nv[c] * sizeof(int));
}

/* crowd_junction about e, then: the four cells are simple, the plain rule's T1 would
 * tangle them, and the pass defers it, leaving m bit for bit as it was (positions,
 * images, cells, junctions, topology version) */
static void crowd_and_defer(vm_mesh *m, int e, const vm_t1_cells *cc)
{
	crowd_junction(m, e, cc);
	ck_assert_int_eq(unsound(m), 0);
	vm_mesh *plain, *keep;
	ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
	ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
	ck_assert_int_gt(unsound(plain), 0); /* the plain rule tangles it */
	ck_assert_int_eq(vm_mesh_copy(&keep, m), VM_OK);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL), 0);
	ck_assert_int_eq(unsound(m), 0);
	ck_assert_uint_eq(m->topo_version, keep->topo_version);
	ck_mesh_same(m, keep);
	vm_mesh_free(plain);
	vm_mesh_free(keep);
}

/* Mechanism 1 (configs/quickstart.yaml at t = 45, a 20 x 20 periodic tissue at
 * zeta = 0.2 at t = 40, before any T1): a junction 0.04 long, four times the threshold,
 * swings about one of its vertices across the next junction of its cell; the cell's
 * corner there closes through zero and the junctions on either side of it cross. No
 * junction is shorter than the threshold, so the plain rule does nothing. The pass gives
 * it the T1 the collapse stands for and leaves every cell simple. */
START_TEST(turned_over_junction_gets_its_t1)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7, a = m->edge[2 * e], b = m->edge[2 * e + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	/* a swings about b until it lies 5 degrees past b's next junction in c1 */
	int b1 = around(m, cc.c1, b, 1);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * b, m->x + 2 * b1, d);
	double l = hypot(d[0], d[1]), t = -5 * M_PI / 180;
	double ux = d[0] / l, uy = d[1] / l;
	m->x[2 * a] = m->x[2 * b] + 0.04 * (ux * cos(t) - uy * sin(t));
	m->x[2 * a + 1] = m->x[2 * b + 1] + 0.04 * (ux * sin(t) + uy * cos(t));
	vm_mesh_wrap_vertex(m, a);
	/* what the watchdog saw: c1 self-intersecting, the junction well above threshold */
	ck_assert_int_eq(vm_cell_defect(m, cc.c1, NULL, NULL, NULL), VM_CELL_CROSSED);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0, NULL, NULL, NULL, NULL, NULL), 0);
	ck_assert_int_eq(vm_cell_defect(m, cc.c1, NULL, NULL, NULL), VM_CELL_CROSSED);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 1);
	ck_assert_int_eq(unsound(m), 0);
	/* it was the T1 of that junction: c1 and c2 no longer share it */
	ck_assert_int_lt(vm_cell_find(m, cc.c1, a) >= 0 && vm_cell_find(m, cc.c1, b) >= 0 ? 0 : -1, 0);
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	/* and only junctions that turned over: a sound mesh gets none */
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 0);
	vm_mesh_free(m);
}
END_TEST

/* Mechanism 1 with two short junctions (the 20 x 20 tissue at t = 70): a spike of a cell,
 * junctions a-b (0.04) and b-b1 (0.048), folds back past the cell's junction before it;
 * neither is shorter than the threshold. The pass gives the spike its T1s and leaves
 * every cell simple. */
START_TEST(turned_over_spike_gets_its_t1s)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7, a = m->edge[2 * e], b = m->edge[2 * e + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	int a1 = around(m, cc.c1, a, -1), b1 = around(m, cc.c1, b, 1);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a1, m->x + 2 * a, d);
	double l = hypot(d[0], d[1]), ux = d[0] / l, uy = d[1] / l;
	double t1 = M_PI / 2, t2 = t1 + 158 * M_PI / 180;
	m->x[2 * b] = m->x[2 * a] + 0.04 * (ux * cos(t1) - uy * sin(t1));
	m->x[2 * b + 1] = m->x[2 * a + 1] + 0.04 * (ux * sin(t1) + uy * cos(t1));
	m->x[2 * b1] = m->x[2 * b] + 0.048 * (ux * cos(t2) - uy * sin(t2));
	m->x[2 * b1 + 1] = m->x[2 * b + 1] + 0.048 * (ux * sin(t2) + uy * cos(t2));
	vm_mesh_wrap(m);
	ck_assert_int_eq(vm_cell_defect(m, cc.c1, NULL, NULL, NULL), VM_CELL_CROSSED);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0, NULL, NULL, NULL, NULL, NULL), 0);
	ck_assert_int_gt(unsound(m), 0);
	ck_assert_int_ge(vm_t1_pass(m, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL), 1);
	ck_assert_int_eq(unsound(m), 0);
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	vm_mesh_free(m);
}
END_TEST

/* Mechanism 2 (the flowing channels, many T1s per step): a junction shrinks through zero
 * within a step, so that a->b points backwards when the pass finds it 0.004 long. The
 * rule's "+90 degrees from a->b" then puts b into c2 and a into c1: both cells cross. The
 * T1 puts each end on its own cells' side. */
START_TEST(junction_reversed_within_a_step)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7;
	double u[2];
	unit_of(m, e, u);
	place(m, e, -0.002, u[0], u[1]); /* a and b swapped past each other */
	ck_assert_int_eq(unsound(m), 2); /* c1 and c2 are bow ties, 0.004 across */
	vm_mesh *plain;
	ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
	ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
	ck_assert_int_gt(unsound(plain), 0); /* the plain rotation tangles it */
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 1);
	ck_assert_int_eq(unsound(m), 0);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * m->edge[2 * e], m->x + 2 * m->edge[2 * e + 1], d);
	/* the new junction: length 0.011, perpendicular to the old one */
	ck_assert_double_eq_tol(hypot(d[0], d[1]), 0.011, 1e-12);
	ck_assert_double_eq_tol(d[0] * u[0] + d[1] * u[1], 0, 1e-12);
	vm_mesh_free(plain);
	vm_mesh_free(m);
}
END_TEST

/* Mechanism 2 among close neighbours (channel_internal at zeta = 0.2, Euler 0.01, t = 66.85;
 * heun 0.16 at t = 485): the junction shrank through zero within a step, to 1e-4, and a
 * vertex of c1 lies within 0.01 of it: both perpendiculars and the axis between its cells
 * put a new vertex across one of that vertex's junctions. The direction of a junction
 * 1e-4 long is round-off of the step's moves; the pass turns the new junction from the
 * perpendicular until its cells are simple, about the same midpoint, 0.011 long. */
START_TEST(reversed_junction_beside_a_close_vertex)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7, a = m->edge[2 * e], b = m->edge[2 * e + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	double u[2], d[2];
	unit_of(m, e, u);
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	const double mid[2] = {m->x[2 * a] + 0.5 * d[0], m->x[2 * a + 1] + 0.5 * d[1]};
	place(m, e, -0.002, u[0], u[1]); /* a and b swapped past each other */
	/* c1's vertex two after b, 0.004 along the junction from its midpoint, 0.002 to c1's side */
	int w = around(m, cc.c1, b, 2);
	m->x[2 * w] = mid[0] + 0.004 * u[0] - 0.002 * u[1];
	m->x[2 * w + 1] = mid[1] + 0.004 * u[1] + 0.002 * u[0];
	vm_mesh_wrap_vertex(m, w);
	ck_assert_int_eq(unsound(m), 2); /* c1 and c2 bow ties, as the step left them */
	/* the rule's perpendicular either way round crosses w's junctions */
	double dirs[2][2] = {{-u[1], u[0]}, {u[1], -u[0]}};
	for (int k = 0; k < 2; k++) {
		vm_mesh *plain;
		ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
		ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
		place(plain, e, 0.0055, dirs[k][0], dirs[k][1]);
		ck_assert_int_gt(unsound(plain), 0);
		vm_mesh_free(plain);
	}
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL), 1);
	ck_assert_int_eq(unsound(m), 0);
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	/* the study's T1: a-b now between c3 and c4, 0.011 long, about the old midpoint */
	ck_assert_int_ge(vm_cell_find(m, cc.c3, a), 0);
	ck_assert_int_ge(vm_cell_find(m, cc.c3, b), 0);
	ck_assert_int_lt(vm_cell_find(m, cc.c1, a), 0);
	ck_assert_int_lt(vm_cell_find(m, cc.c2, b), 0);
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	ck_assert_double_eq_tol(hypot(d[0], d[1]), 0.011, 1e-12);
	double c[2];
	vm_box_delta(&m->box, mid, m->x + 2 * a, c);
	ck_assert_double_eq_tol(c[0] + 0.5 * d[0], 0, 1e-12);
	ck_assert_double_eq_tol(c[1] + 0.5 * d[1], 0, 1e-12);
	vm_mesh_free(m);
}
END_TEST

/* Mechanism 3 (a 20 x 20 periodic tissue at zeta = 0.2, t = 44; clusters of short
 * junctions in the substrate channel): a junction much shorter than its neighbours'
 * moves turns about its midpoint, here by 135 degrees with every cell still simple, so
 * that its axis no longer says where its cells are; the perpendicular then puts a new
 * vertex across a neighbour's junction. The pass puts the new junction where it leaves
 * every cell simple. */
START_TEST(junction_turned_among_its_neighbours)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7;
	double u[2];
	unit_of(m, e, u);
	double t = 135 * M_PI / 180;
	place(m, e, 0.002, u[0] * cos(t) - u[1] * sin(t), u[0] * sin(t) + u[1] * cos(t));
	ck_assert_int_eq(unsound(m), 0);
	vm_mesh *plain;
	ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
	ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
	ck_assert_int_gt(unsound(plain), 0);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 1);
	ck_assert_int_eq(unsound(m), 0);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * m->edge[2 * e], m->x + 2 * m->edge[2 * e + 1], d);
	ck_assert_double_eq_tol(hypot(d[0], d[1]), 0.011, 1e-12);
	vm_mesh_free(plain);
	vm_mesh_free(m);
}
END_TEST

/* Mechanism 4 (flip-flops in the substrate channel, three or more vertices within 0.01 at
 * zeta = 0.2): vertices of the T1's cells lie so close to the short junction, one beside
 * its midpoint and one beyond its end, that a new vertex lands across one of their
 * junctions whichever way the T1 is put, at any angle. The T1 is not carried out: the
 * mesh is left bit for bit as it was (positions, images, cells, junctions, topology
 * version) and the junction is tried again at the next pass. */
START_TEST(t1_that_would_cross_is_deferred)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7;
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	crowd_and_defer(m, e, &cc);
	vm_mesh_free(m);
}
END_TEST

/* The undo of a deferred T1 for every junction of a periodic tissue, as built and moved
 * across the box's edges twice: the geometry of t1_that_would_cross_is_deferred built
 * about each junction in turn (those at which the pass then defers the T1), after which
 * the mesh is as it was, bit for bit. The undo record keeps only what a T1 changes (where
 * a and b sat in their cells, not the lists): among these are T1s whose c1 or c2 starts
 * at a or b, T1s across the box's edges (images) and T1s that re-anchor a cell's centre
 * there (its shift). Fails if the undo misses anything a T1 changes (tried: c2's shift
 * left as the T1 made it fails). */
START_TEST(every_deferred_t1_leaves_the_mesh_as_it_was)
{
	vm_mesh *m0 = lattice(6, 4);
	int deferred = 0, first = 0, images = 0, shifts = 0;
	/* the tissue as built, then moved across the box's edges, so that other cells of
	 * the T1s straddle them */
	for (int k = 0; k < 3 * m0->ne; k++) {
		int e = k % m0->ne;
		if (k && !e) {
			for (int i = 0; i < m0->nv; i++) {
				m0->x[2 * i] += 0.37;
				m0->x[2 * i + 1] += 0.29;
			}
			vm_mesh_wrap(m0);
		}
		vm_mesh *m;
		ck_assert_int_eq(vm_mesh_copy(&m, m0), VM_OK);
		vm_t1_cells cc;
		if (vm_t1_blocked(m, e, &cc)) {
			vm_mesh_free(m);
			continue;
		}
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		double u[2], d[2];
		unit_of(m, e, u);
		place(m, e, 0.002, u[0], u[1]);
		int w = around(m, cc.c1, b, 2), w2 = around(m, cc.c4, b, 2);
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		m->x[2 * w] = m->x[2 * a] + 0.5 * d[0] - 0.002 * u[1];
		m->x[2 * w + 1] = m->x[2 * a + 1] + 0.5 * d[1] + 0.002 * u[0];
		vm_mesh_wrap_vertex(m, w);
		m->x[2 * w2] = m->x[2 * b] + 0.002 * u[0];
		m->x[2 * w2 + 1] = m->x[2 * b + 1] + 0.002 * u[1];
		vm_mesh_wrap_vertex(m, w2);
		vm_mesh *keep, *plain;
		ck_assert_int_eq(vm_mesh_copy(&keep, m), VM_OK);
		ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
		ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
		int moved_image = memcmp(plain->image, m->image, 2 * (size_t)m->nv * sizeof(int));
		int moved_shift = memcmp(plain->cell_shift, m->cell_shift, 2 * (size_t)m->nc * sizeof(int));
		if (unsound(m) || vm_t1_pass(m, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL)) {
			vm_mesh_free(plain);
			vm_mesh_free(keep);
			vm_mesh_free(m);
			continue;
		}
		deferred++;
		first += vm_cell_verts(m, cc.c1)[0] == a || vm_cell_verts(m, cc.c2)[0] == b;
		images += moved_image != 0;
		shifts += moved_shift != 0;
		ck_assert_uint_eq(m->topo_version, keep->topo_version);
		ck_mesh_same(m, keep);
		vm_mesh_free(plain);
		vm_mesh_free(keep);
		vm_mesh_free(m);
	}
	ck_assert_msg(deferred >= 20 && first > 0 && images > 0 && shifts > 0, "%d T1s deferred, "
		      "%d with a cell starting at a or b, %d across the box's edges, %d that "
		      "re-anchor a cell's centre across them", deferred, first, images, shifts);
	vm_mesh_free(m0);
}
END_TEST

/* The deferral of t1_that_would_cross_is_deferred when one of the T1's cells is long:
 * c3's junction opposite a (its vertices two and three after a) cut into 61 by 60
 * vertices on its line, which makes c3 and the cell across that junction 66-gons. The
 * T1 is checked as any other, deferred, and leaves the mesh bit for bit as it was. Fails
 * if a T1 at a cell of 64 vertices or more goes unchecked (the pass then makes the T1
 * that tangles the tissue). */
START_TEST(t1_at_a_long_cell_is_checked_and_deferred)
{
	const int cut = 60;
	vm_mesh *m0 = lattice(6, 4);
	int e0 = 7, a = m0->edge[2 * e0], b = m0->edge[2 * e0 + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m0, e0, &cc));
	int p = around(m0, cc.c3, a, 2), q = around(m0, cc.c3, a, 3);
	ck_assert(p != b && q != b);
	vm_mesh *m;
	ck_assert_int_eq(vm_mesh_alloc(&m, m0->nv + cut, m0->nc, 128), VM_OK);
	m->box = m0->box;
	memcpy(m->x, m0->x, 2 * (size_t)m0->nv * sizeof(double));
	memcpy(m->image, m0->image, 2 * (size_t)m0->nv * sizeof(int));
	memcpy(m->cell_shift, m0->cell_shift, 2 * (size_t)m0->nc * sizeof(int));
	memcpy(m->cell_type, m0->cell_type, (size_t)m0->nc * sizeof(int));
	double d[2];
	vm_box_delta(&m0->box, m0->x + 2 * p, m0->x + 2 * q, d);
	for (int i = 0; i < cut; i++) {
		int v = m0->nv + i;
		for (int k = 0; k < 2; k++) {
			m->x[2 * v + k] = m0->x[2 * p + k] + (i + 1.0) / (cut + 1) * d[k];
			m->image[2 * v + k] = m0->image[2 * p + k];
		}
		vm_mesh_wrap_vertex(m, v);
	}
	int longest = 0;
	for (int c = 0; c < m0->nc; c++) {
		const int *cv = vm_cell_verts(m0, c);
		int n = m0->cell_nv[c], *out = vm_cell_verts(m, c), o = 0;
		for (int k = 0; k < n; k++) {
			out[o++] = cv[k];
			/* p-q in c3, q-p in the cell across it */
			if (cv[k] == p && cv[(k + 1) % n] == q)
				for (int i = 0; i < cut; i++)
					out[o++] = m0->nv + i;
			if (cv[k] == q && cv[(k + 1) % n] == p)
				for (int i = cut - 1; i >= 0; i--)
					out[o++] = m0->nv + i;
		}
		m->cell_nv[c] = o;
		longest = o > longest ? o : longest;
	}
	ck_assert_int_eq(m->cell_nv[cc.c3], m0->cell_nv[cc.c3] + cut);
	ck_assert_int_ge(longest, 64);
	char err[256];
	ck_assert_msg(vm_mesh_build_adjacency(m, err, sizeof err) == VM_OK, "%s", err);
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	/* the deferral's geometry about a-b, as in t1_that_would_cross_is_deferred */
	int e = junction_of(m, a, b);
	ck_assert_int_ge(e, 0);
	m->edge[2 * e] = a; /* a-b as in m0, so that c1 is the same cell */
	m->edge[2 * e + 1] = b;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	ck_assert_int_eq(m->cell_nv[cc.c3], 6 + cut);
	crowd_and_defer(m, e, &cc);
	vm_mesh_free(m);
	vm_mesh_free(m0);
}
END_TEST

/* A defect the pass leaves is named for what it is, not blamed on activity or dt: a
 * junction that turned over (deferred, or longer than turnover), a vertex past a wall. */
START_TEST(watchdog_names_what_happened)
{
	vm_mesh *m = lattice(6, 4);
	int e = 7, a = m->edge[2 * e], b = m->edge[2 * e + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	int b1 = around(m, cc.c1, b, 1);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * b, m->x + 2 * b1, d);
	double l = hypot(d[0], d[1]), t = -5 * M_PI / 180;
	double ux = d[0] / l, uy = d[1] / l;
	m->x[2 * a] = m->x[2 * b] + 0.04 * (ux * cos(t) - uy * sin(t));
	m->x[2 * a + 1] = m->x[2 * b + 1] + 0.04 * (ux * sin(t) + uy * cos(t));
	vm_mesh_wrap_vertex(m, a);
	double area = vm_mesh_total_area(m, m->x);
	char msg[1024];
	ck_assert_int_eq(vm_watchdog_check(m, area, 1e-6, 0.01, 0.3, msg, sizeof msg), 2);
	ck_assert_msg(strstr(msg, "turned over") && strstr(msg, "deferred"), "%s", msg);
	ck_assert_msg(!strstr(msg, "activity") && !strstr(msg, "dt"), "%s", msg);
	ck_assert_int_eq(vm_watchdog_check(m, area, 1e-6, 0.01, 0.02, msg, sizeof msg), 2);
	ck_assert_msg(strstr(msg, "longer than t1.turnover"), "%s", msg);
	m->fixed[b] = m->fixed[b1] = 1; /* b-b1 a stretch of wall: a went past it */
	ck_assert_int_eq(vm_watchdog_check(m, area, 1e-6, 0.01, 0.3, msg, sizeof msg), 2);
	char want[64];
	snprintf(want, sizeof want, "free vertex %d went past the wall", a);
	ck_assert_msg(strstr(msg, want), "%s", msg);
	vm_mesh_free(m);
}
END_TEST

/* begin t's run and step it until it stops (the rc it stopped with) */
static int run_to_stop(th_run *t)
{
	int rc = vm_run_begin(t->run, &t->d);
	while (!rc)
		rc = vm_run_advance(t->run, &t->d);
	return rc;
}

/* t's run to its stop, which must be rc at step (the run's messages) */
static const char *stops_at(th_run *t, int rc_want, long step)
{
	int rc = run_to_stop(t);
	const char *msg = th_diag_text(&t->d);
	ck_assert_msg(rc == rc_want && t->ctx->step == step, "rc %d at step %ld: %s", rc,
		      t->ctx->step, msg);
	return msg;
}

/* The wall's junction: in a channel a wall cell's free vertex driven straight at the wall
 * (the substrate channels' defect: under the forces it went a few 1e-5 past the wall line,
 * past the wall junction next to it, where no T1 is allowed) stops on the wall's inside,
 * y = 1e-9, sliding along it; every cell stays simple (the watchdog looks at every step
 * and stops the run at a defect) and the step's velocity says how it moved. */
START_TEST(wall_keeps_its_cells_inside)
{
	const char *fmt = "vmflow: 1\nseed: 1\n"
			  "tissue: {lattice: hexagonal, cells: [8, 4], perturb: 0}\n"
			  "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter}]\n"
			  "dissipation: {plugin: prescribed, mode: one, vertex: %d, vx: %g, vy: %g}\n"
			  "integrator: {plugin: euler, dt: 0.01}\nt1: {enabled: false}\n"
			  "watchdog: {every: 1}\nstages: [{name: push, until: 2}]\n";
	char yaml[1024];
	for (int top = 0; top < 2; top++) {
		/* the free vertex on the wall junction's end: a shoulder of two wall cells */
		snprintf(yaml, sizeof yaml, fmt, 0, 0.0, 0.0);
		th_run t;
		th_open(&t, yaml, NULL);
		const vm_mesh *m = t.m;
		int n = -1;
		double best = 1e300, ly = m->box.ly;
		for (int e = 0; e < m->ne; e++) {
			int a = m->edge[2 * e], b = m->edge[2 * e + 1];
			if (m->fixed[a] == m->fixed[b])
				continue;
			int f = m->fixed[a] ? b : a;
			double h = top ? ly - m->x[2 * f + 1] : m->x[2 * f + 1];
			if (h < best) {
				best = h;
				n = f;
			}
		}
		ck_assert_int_ge(n, 0);
		double x0 = m->x[2 * n];
		th_close(&t);
		/* at speed 1 it reaches the wall line within t = 1 and is pushed on for t >= 1 */
		ck_assert_double_lt(best, 1);
		snprintf(yaml, sizeof yaml, fmt, n, 0.1, top ? 1.0 : -1.0);
		th_open(&t, yaml, NULL);
		int rc = run_to_stop(&t);
		ck_assert_msg(rc == VM_DONE, "stopped at t = %g: %s", t.ctx->t, th_diag_text(&t.d));
		m = t.m;
		ck_assert_double_eq(m->x[2 * n + 1], top ? ly - 1e-9 : 1e-9);
		ck_assert_double_eq_tol(m->x[2 * n], x0 + 0.1 * 2, 1e-12); /* free along the wall */
		ck_assert_double_eq_tol(m->v[2 * n + 1], 0, 1e-9); /* at rest across it */
		ck_assert_double_eq_tol(m->v[2 * n], 0.1, 1e-12);
		ck_assert_int_eq(unsound(m), 0);
		for (int i = 0; i < m->nv; i++)
			ck_assert(m->fixed[i] || (m->x[2 * i + 1] > 0 && m->x[2 * i + 1] < ly));
		th_close(&t);
	}
}
END_TEST

/* Mechanism 6 (configs/channel_internal.yaml at zeta = 0.2, heun dt = 0.16, seed 3: 44 of
 * its 47 defects): a wall cell's free vertices pressed onto the wall line, 1e-9 inside,
 * where the walls hold them, with the junction between them short. Unless the T1 lies
 * along the wall line, one new vertex lands past it and its junction crosses the wall
 * junction, so the pass judged those directions unsound: it turned the T1 along the line
 * (here, where that is sound) or, where that crosses too (seed 3, t = 950, a third vertex
 * 0.001 above the line), deferred it step after step while the cells folded further
 * (channel_at_zeta_0_2_fast_setting_seed_3). The walls put such a vertex back 1e-9 inside
 * (confine) after the pass anyway: a T1 that leaves a cell unsound is judged again with
 * its new vertices where the walls hold them, and the first direction is sound. Here with the
 * channel's own walls, in a run whose vertices do not move (prescribed velocity 0): its
 * first step's T1 pass. */
START_TEST(t1_on_the_wall_line_judged_where_the_wall_holds_it)
{
	th_run t;
	th_open(&t, "vmflow: 1\nseed: 1\n"
		    "tissue: {lattice: hexagonal, cells: [8, 4], perturb: 0}\n"
		    "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter}]\n"
		    "dissipation: {plugin: prescribed, mode: uniform, vx: 0, vy: 0}\n"
		    "integrator: {plugin: euler, dt: 0.01}\n"
		    "watchdog: {every: 1}\nstages: [{name: still, until: 0.01}]\n",
		NULL);
	vm_mesh *m = t.m;
	/* a free junction of a bottom wall cell: both ends free, one of them next to a wall
	 * vertex */
	int e = -1;
	for (int f = 0; f < m->ne && e < 0; f++) {
		int a = m->edge[2 * f], b = m->edge[2 * f + 1];
		vm_t1_cells cc;
		if (vm_t1_blocked(m, f, &cc) || m->x[2 * a + 1] > 1.2 || m->x[2 * b + 1] > 1.2)
			continue;
		for (int s = 0; s < m->vdeg[b]; s++)
			if (m->fixed[m->vnb[VM_MAXDEG * b + s]])
				e = f;
	}
	ck_assert_int_ge(e, 0);
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	/* both pressed onto the wall line, 0.005 apart along it, a third of the way from b's
	 * wall vertex to a's */
	int w = -1;
	for (int s = 0; s < m->vdeg[b]; s++)
		if (m->fixed[m->vnb[VM_MAXDEG * b + s]])
			w = m->vnb[VM_MAXDEG * b + s];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * w, m->x + 2 * a, d);
	double xm = m->x[2 * w] + d[0] / 3, sg = d[0] > 0 ? 1 : -1;
	m->x[2 * a] = xm + sg * 0.0025;
	m->x[2 * b] = xm - sg * 0.0025;
	m->x[2 * a + 1] = m->x[2 * b + 1] = 1e-9;
	vm_mesh_wrap_vertex(m, a);
	vm_mesh_wrap_vertex(m, b);
	ck_assert_int_eq(unsound(m), 0);
	/* the plain T1 puts one past the wall and crosses a wall junction */
	vm_mesh *plain;
	ck_assert_int_eq(vm_mesh_copy(&plain, m), VM_OK);
	ck_assert_int_eq(vm_t1_apply(plain, e, 0.011, NULL), VM_OK);
	ck_assert_int_gt(unsound(plain), 0);
	ck_assert(plain->x[2 * a + 1] < 0 || plain->x[2 * b + 1] < 0);
	vm_mesh_free(plain);
	int rc = run_to_stop(&t);
	ck_assert_msg(rc == VM_DONE, "stopped at t = %g: %s", t.ctx->t, th_diag_text(&t.d));
	m = t.m;
	ck_assert_int_eq((int)t.ctx->t1_count, 1);
	ck_assert_int_eq(unsound(m), 0);
	/* the ordinary direction, across the wall, with its lower vertex where the wall
	 * holds it: half the new length above the other (the pass judged every direction
	 * past the wall unsound before, and turned this one to lie along the wall line) */
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	ck_assert_double_eq_tol(d[0], 0, 1e-12);
	ck_assert_double_eq_tol(fabs(d[1]), 0.0055, 1e-12);
	ck_assert_double_eq(fmin(m->x[2 * a + 1], m->x[2 * b + 1]), 1e-9);
	for (int i = 0; i < m->nv; i++)
		ck_assert(m->fixed[i] || (m->x[2 * i + 1] > 0 && m->x[2 * i + 1] < m->box.ly));
	th_close(&t);
}
END_TEST

/* A free junction of a wall cell at the bottom (top 0) or top wall, both ends free and
 * one next to a wall vertex, its ends pressed onto the wall line where the walls hold a
 * vertex (1e-9 inside), 0.005 apart along it (as in the test above): the plain T1 of it
 * puts one new vertex past the wall. The junction, or -1. */
static int press_on_wall(vm_mesh *m, int top)
{
	double ly = m->box.ly, line = top ? ly - 1e-9 : 1e-9;
	int e = -1, w = -1;
	for (int f = 0; f < m->ne && e < 0; f++) {
		int a = m->edge[2 * f], b = m->edge[2 * f + 1];
		vm_t1_cells cc;
		double ha = fabs(m->x[2 * a + 1] - line), hb = fabs(m->x[2 * b + 1] - line);
		if (vm_t1_blocked(m, f, &cc) || ha > 1.2 || hb > 1.2)
			continue;
		for (int s = 0; s < m->vdeg[b]; s++)
			if (m->fixed[m->vnb[VM_MAXDEG * b + s]]) {
				e = f;
				w = m->vnb[VM_MAXDEG * b + s];
			}
	}
	if (e < 0)
		return -1;
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * w, m->x + 2 * a, d);
	double xm = m->x[2 * w] + d[0] / 3, sg = d[0] > 0 ? 1 : -1;
	m->x[2 * a] = xm + sg * 0.0025;
	m->x[2 * b] = xm - sg * 0.0025;
	m->x[2 * a + 1] = m->x[2 * b + 1] = line;
	vm_mesh_wrap_vertex(m, a);
	vm_mesh_wrap_vertex(m, b);
	return e;
}

/* ABI 2.5's confine_at, which the core calls after a T1 pass instead of confine: the
 * step's confine held every vertex, a T1 moves only its junction's two ends, so confine_at
 * on those gives the mesh that confine's pass over every vertex gives, with the same
 * count. Here two plain T1s of junctions pressed onto the wall lines, one at each wall,
 * each with a new vertex past its wall; then a vertex planted past a wall that no T1
 * moved, which confine_at (rightly) leaves: the one difference from confine, seen. */
/* two copies of m, each with a ctx of its own (ctx's, on that copy): what confine and
 * confine_at are compared on */
static void two_copies(const vm_mesh *m, const vm_ctx *ctx, vm_mesh **a, vm_ctx *ca, vm_mesh **b,
		       vm_ctx *cb)
{
	ck_assert_int_eq(vm_mesh_copy(a, m), VM_OK);
	ck_assert_int_eq(vm_mesh_copy(b, m), VM_OK);
	*ca = *cb = *ctx;
	ca->mesh = *a;
	cb->mesh = *b;
}

START_TEST(confine_at_holds_what_the_t1s_moved)
{
	th_run t;
	th_open(&t, "vmflow: 1\nseed: 1\n"
		    "tissue: {lattice: hexagonal, cells: [8, 4], perturb: 0}\n"
		    "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter}]\n"
		    "dissipation: {plugin: prescribed, mode: uniform, vx: 0, vy: 0}\n"
		    "integrator: {plugin: euler, dt: 0.01}\nstages: [{name: still, until: 0.01}]\n",
		NULL);
	const vm_plugin *p = t.run->boundary.slot->p;
	void *st = t.run->boundary.state;
	ck_assert_ptr_nonnull(p->confine_at);
	vm_mesh *m = t.m;
	double ly = m->box.ly;
	int moved[8], past[2];
	for (int top = 0; top < 2; top++) {
		int e = press_on_wall(m, top);
		ck_assert_int_ge(e, 0);
		ck_assert_int_eq(vm_t1_apply(m, e, 0.011, NULL), VM_OK);
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		double ya = m->x[2 * a + 1], yb = m->x[2 * b + 1];
		past[top] = top ? (ya > yb ? a : b) : (ya < yb ? a : b);
		ck_assert(top ? m->x[2 * past[top] + 1] > ly : m->x[2 * past[top] + 1] < 0);
		moved[2 * top] = a;
		moved[2 * top + 1] = b;
	}
	/* the T1s' vertices, listed once and twice (a vertex two T1s moved is listed twice) */
	for (int k = 0; k < 4; k++)
		moved[4 + k] = moved[k];
	for (int twice = 0; twice < 2; twice++) {
		vm_mesh *full, *at;
		vm_ctx cf, ca;
		two_copies(m, t.ctx, &full, &cf, &at, &ca);
		ck_assert_int_eq(p->confine(st, &cf, 0), 2);
		ck_assert_int_eq(p->confine_at(st, &ca, moved, twice ? 8 : 4), 2);
		ck_assert_mem_eq(full->x, at->x, 2 * (size_t)m->nv * sizeof(double));
		ck_assert_mem_eq(full->v, at->v, 2 * (size_t)m->nv * sizeof(double));
		ck_assert_double_eq(at->x[2 * past[0] + 1], 1e-9);
		ck_assert_double_eq(at->x[2 * past[1] + 1], ly - 1e-9);
		vm_mesh_free(full);
		vm_mesh_free(at);
	}
	/* a free vertex past the bottom wall that no T1 moved: confine puts it back,
	 * confine_at on the T1s' vertices does not, and nothing else differs */
	int w = -1;
	for (int i = 0; i < m->nv && w < 0; i++) {
		int listed = 0;
		for (int k = 0; k < 4; k++)
			listed |= moved[k] == i;
		if (!m->fixed[i] && !listed && m->x[2 * i + 1] < 0.5 * ly)
			w = i;
	}
	ck_assert_int_ge(w, 0);
	m->x[2 * w + 1] = -0.001;
	vm_mesh *full, *at;
	vm_ctx cf, ca;
	two_copies(m, t.ctx, &full, &cf, &at, &ca);
	ck_assert_int_eq(p->confine(st, &cf, 0), 3);
	ck_assert_int_eq(p->confine_at(st, &ca, moved, 4), 2);
	int diff = 0;
	for (int i = 0; i < 2 * m->nv; i++)
		if (full->x[i] != at->x[i]) {
			ck_assert_int_eq(i, 2 * w + 1);
			diff++;
		}
	ck_assert_int_eq(diff, 1);
	ck_assert_double_eq(full->x[2 * w + 1], 1e-9);
	ck_assert_double_eq(at->x[2 * w + 1], -0.001);
	/* a listed vertex that is not the mesh's: an error that names it, nothing moved */
	int bad[2] = {w, m->nv};
	ck_assert_int_lt(p->confine_at(st, &ca, bad, 2), 0);
	ck_assert_msg(strstr(t.run->err, "entry 1 of the list is vertex") != NULL, "%s",
		      t.run->err);
	ck_assert_double_eq(at->x[2 * w + 1], -0.001);
	vm_mesh_free(full);
	vm_mesh_free(at);
	th_close(&t);
}
END_TEST

/* The still channel's first step with a junction at each wall pressed onto the wall line
 * (press_on_wall), walls by boundary plugin `wall`: its mesh at the end, and its T1s */
static vm_mesh *pressed_run(const char *wall, long *t1s, int *hook)
{
	char yaml[1024];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 1\n"
		 "tissue: {lattice: hexagonal, cells: [8, 4], perturb: 0}\n"
		 "boundary: {plugin: %s}\nforces: [{plugin: area_perimeter}]\n"
		 "dissipation: {plugin: prescribed, mode: uniform, vx: 0, vy: 0}\n"
		 "integrator: {plugin: euler, dt: 0.01}\n"
		 "watchdog: {every: 1}\nstages: [{name: still, until: 0.01}]\n",
		 wall);
	th_run t;
	th_open(&t, yaml, NULL);
	*hook = t.run->boundary.slot->p->confine_at != NULL;
	for (int top = 0; top < 2; top++)
		ck_assert_int_ge(press_on_wall(t.m, top), 0);
	int rc = run_to_stop(&t);
	ck_assert_msg(rc == VM_DONE, "%s: stopped at t = %g: %s", wall, t.ctx->t,
		      th_diag_text(&t.d));
	*t1s = t.ctx->t1_count;
	vm_mesh *m;
	ck_assert_int_eq(vm_mesh_copy(&m, t.m), VM_OK);
	th_close(&t);
	return m;
}

/* A boundary built for ABI 2.4 has no confine_at (what its descriptor left in that slot,
 * reserved then, is not believed: tests/plugins/channel24.c puts a function there that
 * fails if called), and the core holds the T1s' vertices with confine after the pass and
 * within it (t1_place), as before: the pressed junctions' T1s, judged where the walls
 * hold their vertices, end in the same mesh, bit for bit, as the channel's with its
 * confine_at. */
START_TEST(channel_of_abi_2_4_holds_the_same)
{
	long n, n24;
	int hook, hook24;
	vm_mesh *m = pressed_run("channel", &n, &hook);
	vm_mesh *m24 = pressed_run("channel24", &n24, &hook24);
	ck_assert_int_eq(hook, 1);
	ck_assert_int_eq(hook24, 0);
	ck_assert_int_eq(n, 2);
	ck_assert_int_eq(n24, n);
	ck_assert_int_eq(m24->nv, m->nv);
	ck_assert_mem_eq(m24->x, m->x, 2 * (size_t)m->nv * sizeof(double));
	ck_assert_mem_eq(m24->edge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	/* each T1's lower (upper) vertex where its wall holds it */
	int on[2] = {0, 0};
	for (int i = 0; i < m->nv; i++) {
		on[0] += !m->fixed[i] && m->x[2 * i + 1] == 1e-9;
		on[1] += !m->fixed[i] && m->x[2 * i + 1] == m->box.ly - 1e-9;
	}
	ck_assert_int_ge(on[0], 1);
	ck_assert_int_ge(on[1], 1);
	ck_assert_int_eq(unsound(m), 0);
	vm_mesh_free(m);
	vm_mesh_free(m24);
}
END_TEST

/* Mechanism 7 (channel_internal at zeta = 0.2, heun 0.16, seed 1, t = 1296.8, cell 2):
 * a wall cell drawn up into a narrow spike, its two sides (junctions 185-2 and 4-101,
 * each ending at a wall vertex, where the model allows no T1) 2 and 1.9 long, the four
 * free junctions of its tip (0.04 to 0.24) above them. The forces close the spike's neck
 * slowly (1e-4 a step against moves of 5e-4: not the step's size): vertex 101, the free
 * end of one side, goes across the other side near its free end 185, and the sides
 * cross. No junction of the neck can have a T1, and the tip's are far longer than the
 * threshold: the watchdog names it so (before, it said the wall junctions between the
 * sides had turned over and were longer than t1.turnover). */
START_TEST(wall_cell_sides_closing_are_named)
{
	th_run t;
	th_open(&t, "vmflow: 1\nseed: 1\n"
		    "tissue: {lattice: hexagonal, cells: [8, 4], perturb: 0}\n"
		    "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter}]\n"
		    "dissipation: {plugin: prescribed, mode: uniform, vx: 0, vy: 0}\n"
		    "integrator: {plugin: euler, dt: 0.01}\n"
		    "stages: [{name: still, until: 0.01}]\n",
		NULL);
	vm_mesh *m = t.m;
	/* the first cell on the bottom wall: its side into the wall (f_in to w_in) and out
	 * of it (w_out to f_out), counter-clockwise */
	int c = -1, f_in = -1, w_in = -1, w_out = -1, f_out = -1;
	for (int q = 0; q < m->nc && c < 0; q++) {
		const int *cv = vm_cell_verts(m, q);
		int n = m->cell_nv[q];
		for (int k = 0; k < n; k++) {
			int u = cv[k], w = cv[(k + 1) % n];
			if (!m->fixed[u] && m->fixed[w] && m->x[2 * w + 1] < 1e-9)
				f_in = u, w_in = w, c = q;
			if (m->fixed[u] && !m->fixed[w] && m->x[2 * u + 1] < 1e-9)
				w_out = u, f_out = w;
		}
		if (f_out < 0)
			c = -1;
	}
	ck_assert_int_ge(c, 0);
	ck_assert_int_ne(w_in, w_out);
	double area = vm_mesh_total_area(m, m->x);
	char msg[1024];
	ck_assert_int_eq(vm_watchdog_check(m, area, 1, 0.01, 0.5, msg, sizeof msg), 0);
	/* f_out 1e-4 across the side f_in-w_in, at 0.97 of it from its wall vertex */
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * w_in, m->x + 2 * f_in, d);
	double l = hypot(d[0], d[1]), nx = -d[1] / l, ny = d[0] / l; /* away from c */
	m->x[2 * f_out] = m->x[2 * w_in] + 0.97 * d[0] + 1e-4 * nx;
	m->x[2 * f_out + 1] = m->x[2 * w_in + 1] + 0.97 * d[1] + 1e-4 * ny;
	vm_mesh_wrap_vertex(m, f_out);
	ck_assert_int_eq(vm_cell_defect(m, c, NULL, NULL, NULL), VM_CELL_CROSSED);
	ck_assert_int_eq(vm_watchdog_check(m, area, 1, 0.01, 0.5, msg, sizeof msg), 2);
	char want[128];
	snprintf(want, sizeof want, "cell %d is self-intersecting", c);
	ck_assert_msg(strstr(msg, want), "%s", msg);
	snprintf(want, sizeof want, "vertex %d went across the other side, %d-%d", f_out, f_in, w_in);
	ck_assert_msg(strstr(msg, want), "%s", msg);
	ck_assert_msg(strstr(msg, "wall cell") && strstr(msg, "no T1"), "%s", msg);
	ck_assert_msg(strstr(msg, "the model's forces folded the wall cell"), "%s", msg);
	ck_assert_msg(!strstr(msg, "turned over") && !strstr(msg, "activity too high") &&
		      !strstr(msg, "dt too large"), "%s", msg);
	th_close(&t);
}
END_TEST

/* Mechanism 7, the model's own: tests/data/wall_fold_48x14.json is channel_internal.yaml
 * at zeta = 0.2, heun dt = 0.16, seed 1, at t = 1280, where wall cell 2 has been drawn up
 * into a spike 2.1 high on its base of 1.07 (its sides 185-2 and 4-101, each ending at a
 * wall vertex, 2.06 and 1.91 long; no T1 on either is allowed), vertex 101 0.01 inside
 * the line of side 185-2. From it the study's Euler dt = 0.01 folds the cell at
 * t = 1289.8, and half that step at the same time (the continuous dynamics, not the step's
 * size): 101 goes across 185-2, no T1 touching the cell. At zeta = 0 and 0.1 the same
 * state opens its neck instead. The watchdog names the forces as the cause. */
static void open_wall_fold(th_run *t, double zeta, const char *integrator, int every,
			   const char *on_defect)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 1\n"
		 "tissue: {state: %s/tests/data/wall_fold_48x14.json}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
		 "  - {plugin: active_nematic, zeta: %g}\n"
		 "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
		 "integrator: %s\nwatchdog: {every: %d, on_defect: %s}\n"
		 "stages: [{name: fold, until: 1400}]\n",
		 src ? src : ".", zeta, integrator, every, on_defect);
	th_open(t, yaml, NULL);
}

/* how far vertex 101 is inside cell 2 from the line of its side 2 -> 185 (< 0: across) */
static double neck(const vm_mesh *m)
{
	double u[2], w[2];
	vm_box_delta(&m->box, m->x + 2 * 2, m->x + 2 * 185, u);
	vm_box_delta(&m->box, m->x + 2 * 2, m->x + 2 * 101, w);
	return (u[1] * w[0] - u[0] * w[1]) / hypot(u[0], u[1]);
}

/* the time at which the run's watchdog stopped it at cell 2's fold (its message in msg) */
static double wall_fold_time(double zeta, const char *integrator, char *msg, int len)
{
	th_run t;
	open_wall_fold(&t, zeta, integrator, 1, "stop");
	ck_assert_double_gt(neck(t.m), 0.005);
	/* no T1 touches the cell on the way: it keeps its vertices */
	int n = t.m->cell_nv[2], was[8];
	ck_assert_int_eq(n, 8);
	memcpy(was, vm_cell_verts(t.m, 2), sizeof was);
	int rc = run_to_stop(&t);
	ck_assert_int_eq(t.m->cell_nv[2], n);
	ck_assert(!memcmp(was, vm_cell_verts(t.m, 2), sizeof was));
	ck_assert_msg(rc == VM_EMESH, "rc %d at t = %g: %s", rc, t.ctx->t, th_diag_text(&t.d));
	snprintf(msg, len, "%s", th_diag_text(&t.d));
	double when = t.ctx->t;
	th_close(&t);
	return when;
}

START_TEST(wall_cell_folded_by_the_forces)
{
	char msg[4096];
	double euler = wall_fold_time(0.2, "{plugin: euler, dt: 0.01}", msg, sizeof msg);
	ck_assert_msg(euler > 1288 && euler < 1292, "folded at t = %g", euler);
	ck_assert_msg(strstr(msg, "cell 2 is self-intersecting: its junctions 185-2 and 4-101 "
				  "cross: the model's forces folded the wall cell"), "%s", msg);
	ck_assert_msg(strstr(msg, "vertex 101 went across the other side, 185-2"), "%s", msg);
	ck_assert_msg(strstr(msg, "drew it up 2.1") && strstr(msg, "base of 1.07"), "%s", msg);
	/* (the watchdog knows no dt: it says how to tell the dynamics from the step, never
	 * which it was) */
	ck_assert_msg(strstr(msg, "no T1 can repair it (if a smaller dt folds it as well") &&
		      !strstr(msg, "at this activity, not the step's size"), "%s", msg);
	ck_assert_msg(!strstr(msg, "turned over") && !strstr(msg, "dt too large"), "%s", msg);
	/* half the step folds it at the same time, to a tenth of a time unit */
	double half = wall_fold_time(0.2, "{plugin: euler, dt: 0.005}", msg, sizeof msg);
	ck_assert_msg(fabs(half - euler) < 0.1, "dt 0.01: t = %g, dt 0.005: t = %g", euler, half);
	ck_assert_msg(strstr(msg, "vertex 101 went across the other side, 185-2"), "%s", msg);
	/* at lower activity the same state opens its neck, and every cell stays simple */
	const double zetas[] = {0, 0.1};
	for (int k = 0; k < 2; k++) {
		th_run t;
		open_wall_fold(&t, zetas[k], "{plugin: euler, dt: 0.01}", 10, "stop");
		double before = neck(t.m);
		int rc = vm_run_begin(t.run, &t.d);
		while (!rc && t.ctx->t < 1300)
			rc = vm_run_advance(t.run, &t.d);
		ck_assert_msg(rc == VM_OK, "zeta %g: rc %d at t = %g: %s", zetas[k], rc, t.ctx->t,
			      th_diag_text(&t.d));
		ck_assert_int_eq(unsound(t.m), 0);
		ck_assert_msg(neck(t.m) > before + 0.05, "zeta %g: neck %g to %g", zetas[k], before,
			      neck(t.m));
		th_close(&t);
	}
}
END_TEST

/* The fold goes on after the sides have crossed (seed 1: 58 checks, t = 1297.6 to 1389):
 * the cap of free junctions above them folds across a side and over itself, a junction of
 * it shrinks below the threshold where no T1 leaves the cell simple. Whatever pair of its
 * junctions the soundness check finds crossed first, the watchdog names the cell's fold
 * by its cause, the sides the forces closed, for as long as they are crossed. */
START_TEST(wall_fold_named_by_its_cause_as_it_goes_on)
{
	th_run t;
	open_wall_fold(&t, 0.2, "{plugin: heun, dt: 0.16}", 1000000, "warn");
	double area = vm_mesh_total_area(t.m, t.m->x);
	char msg[1024];
	int rc = vm_run_begin(t.run, &t.d), folded = 0, first = 0;
	while (!rc && t.ctx->t < 1400) {
		rc = vm_run_advance(t.run, &t.d);
		int ki, kj;
		if (vm_cell_defect(t.m, 2, NULL, &ki, &kj) != VM_CELL_CROSSED)
			continue;
		/* cell 2's sides cross (the same test as the check's) */
		const int *cv = vm_cell_verts(t.m, 2);
		int n = t.m->cell_nv[2], a = -1, b = -1;
		for (int k = 0; k < n; k++)
			if (t.m->fixed[cv[k]] != t.m->fixed[cv[(k + 1) % n]])
				*(a < 0 ? &a : &b) = k;
		double rel[64];
		vm_cell_unwrap(t.m, t.m->x, 2, rel);
		if (!vm_segments_cross(rel + 2 * a, rel + 2 * (a + 1), rel + 2 * b,
				       rel + 2 * ((b + 1) % n)))
			continue;
		folded++;
		first += ki == a && kj == b;
		ck_assert_int_eq(vm_watchdog_check(t.m, area, 1, 0.01, 0.5, msg, sizeof msg), 2);
		if (!strstr(msg, "cell 2 is"))
			continue; /* another cell found before it */
		ck_assert_msg(strstr(msg, "the model's forces folded the wall cell") &&
			      strstr(msg, "185-2") && strstr(msg, "4-101"), "t = %g: %s", t.ctx->t,
			      msg);
	}
	ck_assert_msg(rc == VM_OK, "rc %d: %s", rc, th_diag_text(&t.d));
	/* the sides stay crossed for a while, and most of it some other pair comes first */
	ck_assert_msg(folded > 100 && first < folded / 2, "%d steps folded, %d found first",
		      folded, first);
	th_close(&t);
}
END_TEST

/* channel_internal.yaml at zeta = 0.2, Euler dt = 0.01, seed 3, from its state at
 * t = 395.78 (tests/data/turn_over_off_middle_48x14.json, forces and velocities left out):
 * cell 420's junction 937-1031, 0.111 long, has turned over (its corner at 1031 closed
 * through zero: a spike of the cell), and vertex 941, 0.011 from 937 on a junction of
 * cells 421 and 422, lies beyond every new junction about the old one's midpoint: each
 * direction there leaves 941-937 across 1031-840 in cell 421. The pass deferred the T1
 * and the watchdog stopped the run at the next step (t = 395.79). About the point a
 * quarter of the way from 937 a direction leaves every cell simple. */
START_TEST(turn_over_given_its_t1_off_the_middle)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 3\n"
		 "tissue: {state: %s/tests/data/turn_over_off_middle_48x14.json}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
		 "  - {plugin: active_nematic, zeta: 0.2}\n"
		 "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: 1}\n"
		 "stages: [{name: flow, until: 396}]\n",
		 src ? src : ".");
	th_run t;
	th_open(&t, yaml, NULL);
	ck_assert_int_eq(unsound(t.m), 0);
	/* the scene as described: 937-1031 of cell 420, 941 just off 937 */
	int e = junction_of(t.m, 937, 1031), f = junction_of(t.m, 937, 941);
	ck_assert_int_ge(e, 0);
	ck_assert_int_ge(f, 0);
	double d[2];
	vm_box_delta(&t.m->box, t.m->x + 2 * 937, t.m->x + 2 * 1031, d);
	ck_assert_double_gt(hypot(d[0], d[1]), 0.1);
	ck_assert_double_lt(hypot(d[0], d[1]), 0.12);
	vm_box_delta(&t.m->box, t.m->x + 2 * 937, t.m->x + 2 * 941, d);
	ck_assert_double_lt(hypot(d[0], d[1]), 0.012);
	ck_assert_int_ge(vm_cell_find(t.m, 420, 937), 0);
	int rc = vm_run_begin(t.run, &t.d), step = 0;
	while (!rc && t.ctx->t < 395.795) {
		rc = vm_run_advance(t.run, &t.d);
		step++;
	}
	ck_assert_msg(rc == VM_OK, "step %d, t = %g: %s", step, t.ctx->t, th_diag_text(&t.d));
	/* the T1 of 937-1031 is done: 937 left cell 420, which keeps 1031, and every cell
	 * is simple */
	ck_assert_int_lt(vm_cell_find(t.m, 420, 937), 0);
	ck_assert_int_ge(vm_cell_find(t.m, 420, 1031), 0);
	ck_assert_int_eq(unsound(t.m), 0);
	while (!rc && t.ctx->t < 396)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_msg(rc == VM_OK || rc == VM_DONE, "t = %g: %s", t.ctx->t, th_diag_text(&t.d));
	th_close(&t);
}
END_TEST

/* Mechanism 9, the step's: channel_internal.yaml at zeta = 0.2, heun dt = 0.16 (the fast
 * setting), seed 1, from its state at t = 2148 (tests/data/knot_fold_48x14.json, forces
 * and velocities left out). Cell 229 is a spike: its sides 357-552 and 1043-348, 1.97 and
 * 1.84 long, meet 21 degrees apart at a knot of four vertices (552, 644, 440, 1043) whose
 * junctions, 0.011 to 0.014 long, are the new ones of the T1s the cells about the tip
 * exchange at every step. One heun step of 0.16 moves the knot's vertices by up to
 * 0.0066 and folds it across side 1043-348 (the T1 pass then finds each of its junctions,
 * 0.0035 to 0.0037 now, with no T1 that leaves every cell simple, and defers them); the
 * same 0.16 time units in 16 Euler steps of 0.01, or 4 heun steps of 0.04, leave the cell
 * simple, the T1s made or none at all. The watchdog names the knot and the step. */
static void open_knot(th_run *t, const char *integrator, double threshold, double until)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 1\n"
		 "tissue: {state: %s/tests/data/knot_fold_48x14.json}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
		 "  - {plugin: active_nematic, zeta: 0.2}\n"
		 "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
		 "integrator: %s\nwatchdog: {every: 1}\n"
		 "t1: {threshold: %g, new_length: %g}\n"
		 "stages: [{name: knot, until: %g}]\n",
		 src ? src : ".", integrator, threshold, 1.1 * threshold, until);
	th_open(t, yaml, NULL);
}

START_TEST(knot_at_a_sharp_corner_folded_by_the_step)
{
	th_run t;
	open_knot(&t, "{plugin: heun, dt: 0.16}", 0.01, 2150.08);
	ck_assert_int_eq(unsound(t.m), 0);
	/* the scene as described: the knot at the tip of cell 229, between its sides */
	const int knot[4] = {552, 644, 440, 1043};
	int k0 = vm_cell_find(t.m, 229, 357);
	ck_assert_int_ge(k0, 0);
	for (int q = 0; q < 4; q++) {
		ck_assert_int_eq(vm_cell_verts(t.m, 229)[(k0 + 1 + q) % t.m->cell_nv[229]], knot[q]);
		if (q == 0)
			continue;
		double d[2];
		vm_box_delta(&t.m->box, t.m->x + 2 * knot[q - 1], t.m->x + 2 * knot[q], d);
		ck_assert_double_gt(hypot(d[0], d[1]), 0.0105);
		ck_assert_double_lt(hypot(d[0], d[1]), 0.014);
	}
	int rc = run_to_stop(&t);
	ck_assert_msg(rc == VM_EMESH && fabs(t.ctx->t - 2148.16) < 1e-9, "rc %d at t = %g: %s",
		      rc, t.ctx->t, th_diag_text(&t.d));
	const char *msg = th_diag_text(&t.d);
	ck_assert_msg(strstr(msg, "cell 229 is self-intersecting: its junctions 357-552 and "
				  "1043-348 cross: a knot of 4 vertices"), "%s", msg);
	ck_assert_msg(strstr(msg, "21 degrees apart") && strstr(msg, "3 are shorter than "
		      "t1.threshold") && strstr(msg, "so the T1 pass deferred them"), "%s", msg);
	/* the knot's change of shape in the one step (0.0066 with its translation) */
	ck_assert_msg(strstr(msg, "the one step of heun at dt = 0.16 since the last sound look "
				  "(t = 2148) moved the knot's vertices by up to 0.0063 against one "
				  "another, 1.7 times its span: a step that moves a knot by about its "
				  "span can fold it"), "%s", msg);
	/* (before, the watchdog called it a concave fold with no junction short enough) */
	ck_assert_msg(!strstr(msg, "no junction of it is short enough"), "%s", msg);
	/* a short junction of the knot that the rule gives no T1 is not called deferred:
	 * with 644 held, 552-644 and 644-440 touch a fixed vertex */
	t.m->fixed[644] = 1;
	char say[1024];
	ck_assert_int_eq(vm_watchdog_check(t.m, vm_mesh_total_area(t.m, t.m->x), 1, 0.01, 0.5, say,
					   sizeof say), 2);
	ck_assert_msg(strstr(say, "a knot of 4 vertices") &&
		      strstr(say, "but a T1 of it would have crossed another junction, so the T1 "
				  "pass deferred it; 2 of them have no T1 (junction touches a fixed "
				  "vertex)"), "%s", say);
	t.m->fixed[644] = 0;
	th_close(&t);
	/* looked at every 5 steps, the fold (made by the first step) is found at the fifth: what
	 * moved is 5 steps' motion, and no one step is named as what folded it */
	open_knot(&t, "{plugin: heun, dt: 0.16}", 0.01, 2150.08);
	t.pl->watchdog.every = 5;
	rc = run_to_stop(&t);
	msg = th_diag_text(&t.d);
	ck_assert_msg(rc == VM_EMESH && fabs(t.ctx->t - 2148.8) < 1e-9, "rc %d at t = %g: %s", rc,
		      t.ctx->t, msg);
	ck_assert_msg(strstr(msg, "a knot of 4 vertices") && strstr(msg, "in the 5 steps of heun "
		      "(dt = 0.16 now) since the last sound look (t = 2148)") && strstr(msg, "which "
		      "step folded it, and by how much, is not measured"), "%s", msg);
	ck_assert_msg(!strstr(msg, "the step folded it") && !strstr(msg, "the one step"), "%s", msg);
	th_close(&t);
	/* the same time in smaller steps: every cell simple at every step, T1s made */
	const char *finer[] = {"{plugin: euler, dt: 0.01}", "{plugin: heun, dt: 0.04}"};
	for (int q = 0; q < 2; q++) {
		open_knot(&t, finer[q], 0.01, 2150.08);
		rc = run_to_stop(&t);
		ck_assert_msg(rc == VM_DONE, "%s: rc %d at t = %g: %s", finer[q], rc, t.ctx->t,
			      th_diag_text(&t.d));
		ck_assert_int_eq(unsound(t.m), 0);
		ck_assert_int_gt((int)t.ctx->t1_count, 0);
		th_close(&t);
	}
	/* and the step's motion alone (no T1 at all: a threshold of 1e-9) folds cell 229 at
	 * dt = 0.16 and not in steps of 0.01 */
	const char *both[] = {"{plugin: heun, dt: 0.16}", "{plugin: euler, dt: 0.01}"};
	for (int q = 0; q < 2; q++) {
		open_knot(&t, both[q], 1e-9, 2148.16);
		rc = vm_run_begin(t.run, &t.d);
		while (!rc && vm_cell_defect(t.m, 229, NULL, NULL, NULL) == VM_CELL_SOUND)
			rc = vm_run_advance(t.run, &t.d);
		ck_assert_int_eq((int)t.ctx->t1_count, 0);
		ck_assert_int_eq(vm_cell_defect(t.m, 229, NULL, NULL, NULL) == VM_CELL_CROSSED, !q);
		ck_assert_msg(q ? rc == VM_DONE : fabs(t.ctx->t - 2148.16) < 1e-9, "%s: rc %d at t = "
			      "%g: %s", both[q], rc, t.ctx->t, th_diag_text(&t.d));
		th_close(&t);
	}
}
END_TEST

/* The random start of configs/voronoi_tissue.yaml at p0 = 4: with the perimeter term
 * pulling junctions longer, the first steps from the Voronoi tessellation (junctions far
 * below the threshold next to long ones) turn a junction of cell 59 over where its T1
 * would cross another junction. At Euler dt = 0.01 the look at t = 1 finds it; the same
 * start at dt = 0.0025 stays sound. configs/voronoi_tissue.yaml is seed 11, relax 5;
 * extra: more of the pipeline (a force). */
static void open_voronoi(th_run *t, double p0, int seed, int relax, const char *watchdog,
			const char *extra)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: %d\n"
		 "tissue: {lattice: voronoi, cells: [20, 20], relax: %d, perturb: 0}\n"
		 "boundary: {plugin: periodic}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: %g}\n%s"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\n"
		 "watchdog: %s\nstages: [{name: relax, until: 50}]\n", seed, relax, p0, extra,
		 watchdog);
	th_open(t, yaml, NULL);
}

/* the pipeline of the p0 = 1 channel collapsing under substrate friction at zeta = 1, from
 * tests/data/p0_1_collapse_48x14.json (experiment 8's sweep, seed 2, 5 time units after its
 * switch from internal dissipation), a look every `every` steps */
static void collapse_yaml(char *yaml, size_t len, int every)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	snprintf(yaml, len,
		 "vmflow: 1\nseed: 2\n"
		 "tissue: {state: %s/tests/data/p0_1_collapse_48x14.json}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 1}\n"
		 "  - {plugin: active_nematic, zeta: 1}\n"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: %d}\n"
		 "stages: [{name: collapse, until: 100030}]\n",
		 src ? src : ".", every);
}

/* A defect the watchdog finds is told from the step or the forces by taking the steps
 * since the last sound look again, in memory, at a smaller dt: the Voronoi start above
 * is the step's (gone at dt/4), the wall cell of wall_cell_folded_by_the_forces the
 * forces' (it folds at dt/4 and dt/16). Before, the message named neither. The replay
 * changes nothing of the run: one that goes on (on_defect: warn) ends in the same mesh,
 * to the bit, with the replay as without it, a stochastic force's stream included. */
START_TEST(replay_tells_the_step_from_the_forces)
{
	th_run t;
	open_voronoi(&t, 4, 11, 5, "{every: 100}", "");
	const char *msg = stops_at(&t, VM_EMESH, 100);
	ck_assert_msg(strstr(msg, "cell 59 is self-intersecting"), "%s", msg);
	ck_assert_msg(strstr(msg, "replayed in memory from the starting state (t = 0, the "
				  "pipeline's tissue), a look at every step: at dt = 0.0025 (dt/4) and "
				  "at dt = 0.000625 (dt/16) the same stretch stays sound to t = 1 and "
				  "on to 2: the step is the cause, dt = 0.01 is too large here"),
		      "%s", msg);
	th_close(&t);
	/* the Poisson-Voronoi start of seed 4 (relax: 0): cell 348 folds in the first tenth
	 * of a time unit at dt = 0.01, dt/4 and dt/16: the start, not the step */
	open_voronoi(&t, 4, 4, 0, "{every: 10}", "");
	msg = stops_at(&t, VM_EMESH, 10);
	ck_assert_msg(strstr(msg, "at dt = 0.0025 (dt/4) cell 348 folds at t = 0.115") &&
		      strstr(msg, "at dt = 0.000625 (dt/16) cell 348 folds at t = 0.11") &&
		      strstr(msg, "not the step's size: the forces fold a cell from the starting "
				  "state at every dt (the start, far from what its forces hold"),
		      "%s", msg);
	th_close(&t);
	/* the tense Poisson-Voronoi start at p0 = 1 (seed 3): its second step moves a vertex
	 * 0.112, past watchdog.max_move; at dt/4 the same steps stay within it */
	open_voronoi(&t, 1, 3, 0, "{every: 10}", "");
	int rc = run_to_stop(&t);
	msg = th_diag_text(&t.d);
	ck_assert_msg(rc == VM_ENUMERIC && strstr(msg, "step 2, t = 0.01") &&
		      strstr(msg, "unstable: vertex 243 of cell 45 moved 0.112"), "%s", msg);
	ck_assert_msg(strstr(msg, "at dt = 0.0025 (dt/4) and at dt = 0.000625 (dt/16) the same "
				  "stretch stays sound to t = 0.02 and on to 0.12: the step is the "
				  "cause, dt = 0.01 is too large here") &&
		      !strstr(msg, "activity"), "%s", msg);
	th_close(&t);
	char fold[4096];
	wall_fold_time(0.2, "{plugin: euler, dt: 0.01}", fold, sizeof fold);
	ck_assert_msg(strstr(fold, "at dt = 0.0025 (dt/4) cell 2 folds at t = 1289.8") &&
		      strstr(fold, "at dt = 0.000625 (dt/16) cell 2 folds at t = 1289.8") &&
		      strstr(fold, "not the step's size: the forces fold a cell from that state "
				   "at every dt (the model's dynamics there"), "%s", fold);
	/* the p0 = 1 channel collapsing under substrate friction at zeta = 1 (experiment 8's
	 * sweep, seed 2, 5 time units after its switch from internal dissipation): the
	 * stretch stays sound at dt/4, but at dt/16 another cell folds within it; a verdict
	 * from dt/4 alone called it the step's, and the run folds at dt/4 too 3 time units on */
	{
		char yaml[2048];
		collapse_yaml(yaml, sizeof yaml, 100);
		th_open(&t, yaml, NULL);
		msg = stops_at(&t, VM_EMESH, 200);
		ck_assert_msg(strstr(msg, "at dt = 0.0025 (dt/4) the same stretch stays sound to "
					  "t = 100007 and on to 100008, but at dt = 0.000625 (dt/16) "
					  "cell 571 folds at t = 100006.82: a smaller step folds a cell too, "
					  "so the step's size is not the cause") &&
			      !strstr(msg, "the step is the cause"), "%s", msg);
		th_close(&t);
	}
	/* a run that goes on: the same mesh with the replay at its first defect as without */
	vm_mesh *keep = NULL;
	for (int replay = 1; replay >= 0; replay--) {
		open_voronoi(&t, 4, 11, 5, "{every: 10, on_defect: warn}",
				  "  - {plugin: brownian, T: 0.001}\n");
		t.run->o.replay = !replay; /* a replay's own run replays nothing */
		rc = vm_run_begin(t.run, &t.d);
		while (!rc && t.ctx->t < 2)
			rc = vm_run_advance(t.run, &t.d);
		ck_assert_msg(rc == VM_OK, "rc %d: %s", rc, th_diag_text(&t.d));
		ck_assert_double_gt(vm_run_summary_num(t.run, "watchdog_defects"), 0);
		ck_assert_msg(!strstr(th_diag_text(&t.d), "replayed") == !replay, "%s",
			      th_diag_text(&t.d));
		if (replay)
			ck_assert_int_eq(vm_mesh_copy(&keep, t.m), 0);
		else
			ck_mesh_same(t.m, keep);
		th_close(&t);
	}
	vm_mesh_free(keep);
}
END_TEST

/* A run that goes on through a defect (on_defect: warn) and is then stopped by the move
 * check: the steps since the last sound look hold the defect the run went on through, so
 * a replay from there stops at that fold and gave its verdict ("not the step's size: the
 * forces fold a cell") for a step of Euler dt = 0.25, far past the stability limit. The
 * message now says why the stretch is not replayed. */
START_TEST(replay_of_a_move_after_a_defect_the_run_went_on_through)
{
	th_run t;
	th_open(&t, "vmflow: 1\nseed: 11\n"
		    "tissue: {lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}\n"
		    "boundary: {plugin: periodic}\n"
		    "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 5}\n"
		    "dissipation: {plugin: substrate, xi: 1}\n"
		    "integrator: {plugin: euler, dt: 0.01}\n"
		    "watchdog: {every: 100, on_defect: warn}\n"
		    "stages: [{name: a, until: 1.5}, {name: b, until: 50, set: {integrator: "
		    "{plugin: euler, dt: 0.25}}}]\n",
		NULL);
	int rc = run_to_stop(&t);
	const char *msg = th_diag_text(&t.d);
	ck_assert_msg(rc == VM_ENUMERIC && strstr(msg, "step 151, t = 1.5 (stage 'b'): unstable"),
		      "rc %d: %s", rc, msg);
	ck_assert_double_eq(vm_run_summary_num(t.run, "watchdog_defects"), 1);
	const char *mv = strstr(msg, "unstable");
	ck_assert_msg(strstr(mv, "not replayed at a smaller dt: the look at step 100 (t = 1) "
				 "found a defect the run went on through (watchdog.on_defect: "
				 "warn)") &&
		      !strstr(mv, "not the step's size"), "%s", msg);
	th_close(&t);
}
END_TEST

/* The replay's message from a state the study develops (t = 1e5 and on, from a sweep's
 * folder): the state's whole name, where a 96-byte buffer cut it, and fold times to the
 * step, where %g printed the fold 0.24 after the start as the start's time, 100005. The
 * p0 = 1 channel of replay_tells_the_step_from_the_forces, a look every 200 steps: from
 * its start, cell 472 folds at dt/4 and dt/16 within a quarter of a time unit. */
START_TEST(replay_names_the_state_and_the_fold_times_in_full)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char dir[512], state[1024], in[1024], yaml[2048];
	th_tmpdir(dir, sizeof dir);
	snprintf(state, sizeof state, "%s/p0_1_channel_developed_for_experiment_8_at_zeta_1_"
		 "seed_2_t_100005.json", dir);
	snprintf(in, sizeof in, "%s/tests/data/p0_1_collapse_48x14.json", src ? src : ".");
	FILE *f = fopen(in, "rb"), *g = fopen(state, "wb");
	ck_assert(f && g);
	char buf[65536];
	size_t n;
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		ck_assert_uint_eq(fwrite(buf, 1, n, g), n);
	fclose(f);
	ck_assert_int_eq(fclose(g), 0);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 2\ntissue: {lattice: hexagonal, cells: [48, 14]}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 1}\n"
		 "  - {plugin: active_nematic, zeta: 1}\n"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: 200}\n"
		 "stages: [{name: collapse, until: 100030}]\n");
	th_run t = {0};
	t.reg = vm_registry_new();
	t.pl = th_load(yaml, t.reg, &t.d, t.file, sizeof t.file);
	ck_assert_msg(t.pl != NULL, "%s", th_diag_text(&t.d));
	vm_run_opts o = {.state_override = state};
	ck_assert_msg(!vm_run_create(&t.run, t.pl, &o, &t.d), "%s", th_diag_text(&t.d));
	t.ctx = vm_run_ctx(t.run);
	const char *msg = stops_at(&t, VM_EMESH, 200);
	char want[1200];
	snprintf(want, sizeof want, "replayed in memory from the starting state (t = 100005, "
		 "%s), a look at every step: at dt = 0.0025 (dt/4) cell 472 folds at t = "
		 "100005.24, at dt = 0.000625 (dt/16) cell 472 folds at t = 100005.21: ", state);
	ck_assert_msg(strstr(msg, want), "%s", msg);
	th_close(&t);
	unlink(state);
	rmdir(dir);
}
END_TEST

/* a small periodic box under substrate friction whose mesh stays sound, looked at every
 * 1000 steps (its stages follow): the replay tests call vm_run_replay as a look would */
#define SMALL_SOUND_BOX                                                                  \
	"vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"                           \
	"boundary: {plugin: periodic}\n"                                                     \
	"forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 3.7}\n"             \
	"dissipation: {plugin: substrate, xi: 1}\n"                                          \
	"integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: 1000}\n"

/* A replay whose run cannot start says why, where it read the run it never made (a
 * crash): the look judges a mesh's coordinates, its cells' simplicity and their total area,
 * a start its topology and tiling too, so a last sound mesh can be one a start refuses.
 * Here the last sound mesh's vertex 0 is made to list a cell it is not in. */
START_TEST(replay_that_cannot_start_says_why)
{
	th_run t;
	th_open(&t, SMALL_SOUND_BOX
		    "stages: [{name: s, until: 50}]\n",
		NULL);
	int rc = vm_run_begin(t.run, &t.d);
	for (int k = 0; !rc && k < 5; k++)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_int_eq(rc, VM_OK);
	ck_assert_ptr_nonnull(t.run->good);
	vm_mesh *g = t.run->good;
	g->vcell[0] = (g->vcell[0] + 7) % g->nc;
	char msg[2560] = "cell 0 is self-intersecting";
	vm_run_replay(t.run, msg, sizeof msg);
	ck_assert_msg(strstr(msg, "; not replayed at a smaller dt: ") &&
		      strstr(msg, "the starting mesh is invalid"), "%s", msg);
	th_close(&t);
}
END_TEST

/* A stretch since the last sound look that crosses a stage boundary whose stages have
 * different dt: the replay divides each stage's dt, and the message named the current
 * stage's alone ("dt = 0.005 (dt/4)" for a stretch of 50 steps at 0.01 and 10 at 0.02).
 * It names each stage's, and the one dt of a stretch within one stage as before. Here the
 * mesh is sound (a look every 1000 steps); the replay is called as a look would call it. */
START_TEST(replay_names_each_stages_dt)
{
	th_run t;
	th_open(&t, SMALL_SOUND_BOX
		    "stages: [{name: a, until: 0.5}, {name: b, until: 50, set: {integrator: "
		    "{plugin: euler, dt: 0.02}}}]\n",
		NULL);
	int rc = vm_run_begin(t.run, &t.d);
	for (int k = 0; !rc && k < 20; k++)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_int_eq(rc, VM_OK);
	char msg[2560] = "cell 0 is self-intersecting";
	vm_run_replay(t.run, msg, sizeof msg); /* 0 to 0.2 and on to 0.4: stage a alone */
	ck_assert_msg(strstr(msg, "at dt = 0.0025 (dt/4) and at dt = 0.000625 (dt/16) the same "
				  "stretch stays sound to t = 0.2 and on to 0.4: the step is the cause, "
				  "dt = 0.01 is too large here"), "%s", msg);
	for (int k = 0; !rc && k < 40; k++)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_msg(rc == VM_OK && t.ctx->step == 60 && !strcmp(t.ctx->stage_name, "b"), "%s",
		      th_diag_text(&t.d));
	snprintf(msg, sizeof msg, "cell 0 is self-intersecting");
	vm_run_replay(t.run, msg, sizeof msg); /* 0 to 0.7 and on to 1.4: a and b */
	ck_assert_msg(strstr(msg, "at dt/4 (0.0025 in stage 'a', 0.005 in 'b') and at dt/16 "
				  "(0.000625 in stage 'a', 0.00125 in 'b') the same stretch stays "
				  "sound to t = 0.7 and on to 1.4: the step is the cause, dt = 0.01 in "
				  "stage 'a' and 0.02 in 'b' are too large here"), "%s", msg);
	th_close(&t);
}
END_TEST

/* The replay is bounded by its work, the tissue's vertices times the steps it takes: a
 * stretch of 2,000 steps was replayed at any size, minutes to an hour for a 200 x 200 or
 * 400 x 400 box with internal dissipation. A 100 x 100 box (20,000 vertices) after 200
 * steps would replay 8,000 steps, 1.6e8 vertex-steps: it says so, what it would cost and
 * the watchdog.every that lets it replay (150, where 20 (k + k) 20,000 is 1.2e8), and
 * takes no step of it. A replay of more than a few seconds at the run's pace says on
 * stderr that it runs (here the pace is made slow: the run's clock set back). */
START_TEST(replay_bounded_by_its_work_and_said)
{
	th_run t;
	const char *yaml = "vmflow: 1\ntissue: {lattice: hexagonal, cells: [%d, %d]}\n"
			   "boundary: {plugin: periodic}\n"
			   "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 3.7}\n"
			   "dissipation: {plugin: substrate, xi: 1}\n"
			   "integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: 100000}\n"
			   "stages: [{name: s, until: 50}]\n";
	char y[1024];
	snprintf(y, sizeof y, yaml, 100, 100);
	th_open(&t, y, NULL);
	int rc = vm_run_begin(t.run, &t.d);
	for (int k = 0; !rc && k < 200; k++)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_int_eq(rc, VM_OK);
	char msg[2560] = "cell 0 is self-intersecting";
	vm_run_replay(t.run, msg, sizeof msg);
	ck_assert_msg(strstr(msg, "; not replayed at a smaller dt: the 200 steps since the "
				  "starting state (t = 0, the pipeline's tissue), taken again at dt/4 "
				  "and dt/16 and on to t = 4, would be 8000 steps of 20000 vertices, "
				  "1.6e+08 vertex-steps, more than a replay's 1.2e+08") &&
		      strstr(msg, "watchdog.every: 150 or fewer lets the run replay them"),
		      "%s", msg);
	ck_assert_double_eq(vm_run_timing_get(t.run)->replay, 0);
	th_close(&t);
	/* a 6 x 6 box's replay of 20 steps, made slow at the run's pace: said as it starts */
	snprintf(y, sizeof y, yaml, 6, 6);
	char path[] = "/tmp/vmflow-test-notes-XXXXXX";
	int fd = mkstemp(path), keep = dup(2);
	ck_assert(fd >= 0 && keep >= 0);
	for (int notes = 0; notes <= 1; notes++) {
		th_open(&t, y, NULL);
		t.run->o.notes = notes;
		rc = vm_run_begin(t.run, &t.d);
		for (int k = 0; !rc && k < 20; k++)
			rc = vm_run_advance(t.run, &t.d);
		ck_assert_int_eq(rc, VM_OK);
		t.run->wall0 -= 1e4; /* 20 steps in 10^4 s: the replay's 800 would take hours */
		snprintf(msg, sizeof msg, "cell 0 is self-intersecting");
		fflush(stderr);
		dup2(fd, 2);
		vm_run_replay(t.run, msg, sizeof msg);
		fflush(stderr);
		dup2(keep, 2);
		ck_assert_msg(strstr(msg, "the step is the cause"), "%s", msg);
		ck_assert_double_gt(vm_run_timing_get(t.run)->replay, 0);
		th_close(&t);
	}
	char said[2048] = "";
	ck_assert(pread(fd, said, sizeof said - 1, 0) >= 0);
	close(fd);
	close(keep);
	unlink(path);
	ck_assert_msg(strstr(said, ": note: at step 20, t = 0.2: replaying in memory the 20 steps "
				   "since the starting state (t = 0, the pipeline's tissue) at dt/4 "
				   "and dt/16, 800 steps of 72 vertices (about ") &&
		      strstr(said, "to tell the step from the forces\n") &&
		      !strstr(strstr(said, "note:") + 1, "note:"), "%s", said); /* once: notes 1 */
}
END_TEST

/* The replay's wall time is not the run's stepping: summary.json's wall_seconds is the
 * run's wall time, replay_seconds the part of it the replays took, steps_per_second the
 * steps over the rest (it counted the replay's minutes as the run's: 3 steps in 2.4 s
 * said "1 steps/s" in a 50 x 50 box). A run with no defect replays nothing: 0; a resumed
 * run carries what its checkpoint's invocation replayed. */
START_TEST(replay_seconds_apart_from_the_steps)
{
	char dir[512];
	for (int defect = 0; defect <= 1; defect++) {
		th_tmpdir(dir, sizeof dir);
		char yaml[2048];
		snprintf(yaml, sizeof yaml,
			 "vmflow: 1\nseed: 11\n"
			 "tissue: {lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}\n"
			 "boundary: {plugin: periodic}\n"
			 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: %g}\n"
			 "dissipation: {plugin: substrate, xi: 1}\n"
			 "integrator: {plugin: euler, dt: 0.01}\n"
			 "watchdog: {every: 100}\nstages: [{name: relax, until: 1.5}]\n",
			 defect ? 4.0 : 3.7);
		th_run t;
		th_open(&t, yaml, dir);
		int rc = vm_run_execute(t.run, &t.d);
		ck_assert_msg(rc == (defect ? VM_EMESH : VM_OK), "rc %d: %s", rc, th_diag_text(&t.d));
		double wall = vm_run_summary_num(t.run, "wall_seconds"),
		       replay = vm_run_summary_num(t.run, "replay_seconds"),
		       sps = vm_run_summary_num(t.run, "steps_per_second"),
		       steps = vm_run_summary_num(t.run, "steps");
		ck_assert_double_eq(steps, defect ? 100 : 150);
		if (defect)
			ck_assert_msg(replay > 0 && replay < wall, "%g of %g", replay, wall);
		else
			ck_assert_double_eq(replay, 0);
		ck_assert_double_eq_tol(sps * (wall - replay), steps, 1e-9 * steps);
		ck_assert_double_eq(replay, vm_run_timing_get(t.run)->replay);
		th_close(&t);
		char cmd[700];
		snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
		ck_assert_int_eq(system(cmd), 0);
	}
	/* a resumed run carries it, as it does wall_seconds: a run that goes on (warn) replays
	 * at its first defect (step 100), is cut at step 120 and resumed to its end */
	th_tmpdir(dir, sizeof dir);
	const char *warn = "vmflow: 1\nseed: 11\n"
			   "tissue: {lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}\n"
			   "boundary: {plugin: periodic}\n"
			   "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 4}\n"
			   "dissipation: {plugin: substrate, xi: 1}\n"
			   "integrator: {plugin: euler, dt: 0.01}\n"
			   "watchdog: {every: 100, on_defect: warn}\n"
			   "stages: [{name: relax, until: 1.5}]\n";
	th_run t;
	th_run_into(&t, warn, dir, 120, 0);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	double r1 = vm_run_summary_num(t.run, "replay_seconds");
	ck_assert_msg(r1 > 0 && strstr(th_diag_text(&t.d), "replayed in memory"), "%s",
		      th_diag_text(&t.d));
	th_close(&t);
	th_run_into(&t, warn, dir, 0, 1);
	ck_assert_msg(vm_run_execute(t.run, &t.d) == VM_OK, "%s", th_diag_text(&t.d));
	double wall = vm_run_summary_num(t.run, "wall_seconds"),
	       replay = vm_run_summary_num(t.run, "replay_seconds");
	ck_assert_double_eq_tol(replay, r1, 1e-12 * r1);
	ck_assert_double_eq_tol(vm_run_summary_num(t.run, "steps_per_second") * (wall - replay),
				150, 1e-9 * 150);
	th_close(&t);
	char cmd[700];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	ck_assert_int_eq(system(cmd), 0);
}
END_TEST

/* Ctrl-C between the watchdog's looks, at a step whose mesh holds a fold: the checkpoint
 * the signal wrote held it, and --resume refused it ("the starting state (t = 0.25, the
 * checkpoint) is not a valid tissue"), so the run could not be continued at all. Now the
 * last checkpoint is kept (every 10 steps here, each after a sound look) and the resumed
 * run takes the steps since again, to the same mesh bit for bit. The Voronoi start at
 * p0 = 5 folds cells between looks within its first time unit. */
START_TEST(interrupt_between_looks_leaves_a_checkpoint_to_resume)
{
	char out[512], yaml[2048];
	th_tmpdir(out, sizeof out);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 11\n"
		 "tissue: {lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}\n"
		 "boundary: {plugin: periodic}\n"
		 "forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 5}\n"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\n"
		 "watchdog: {every: 100}\ncheckpoint: {every: 10}\n"
		 "stages: [{name: relax, until: 50}]\n");
	th_run t;
	th_run_into(&t, yaml, out, 0, 0);
	int rc = vm_run_begin(t.run, &t.d);
	const vm_t1_opts *t1 = &t.pl->stages[0].t1;
	char why[1536];
	while (!rc && !(t.run->have_ckpt && vm_watchdog_check(t.m, t.run->area0, 1e-6,
							       t1->threshold, t1->turnover, why,
							       sizeof why)))
		rc = vm_run_advance(t.run, &t.d);
	long at = t.ctx->step;
	ck_assert_msg(rc == VM_OK && at % 10 && at < 100, "rc %d at step %ld: %s", rc, at,
		      th_diag_text(&t.d));
	vm_mesh *keep = NULL;
	ck_assert_int_eq(vm_mesh_copy(&keep, t.m), 0);
	rc = vm_run_interrupted(t.run, &t.d);
	ck_assert_int_eq(rc, VM_EINTERRUPT);
	const char *msg = th_diag_text(&t.d);
	ck_assert_msg(strstr(msg, "no checkpoint written at this step: a look off the "
				  "watchdog's schedule finds cell ") &&
		      strstr(msg, "the last checkpoint is intact: continue with: vmflow run "
				  "--resume "), "%s", msg);
	vm_run_finish(t.run, rc, &t.d);
	th_close(&t);
	th_run_into(&t, yaml, out, 0, 1);
	rc = vm_run_begin(t.run, &t.d);
	ck_assert_msg(rc == VM_OK && t.ctx->step == at / 10 * 10, "rc %d at step %ld: %s", rc,
		      t.ctx->step, th_diag_text(&t.d));
	while (!rc && t.ctx->step < at)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_int_eq(rc, VM_OK);
	ck_mesh_same(t.m, keep);
	th_close(&t);
	vm_mesh_free(keep);
}
END_TEST

/* A run the watchdog stops before its first checkpoint: the note on state_last_good.json
 * said "the last checkpoint is intact" of a checkpoint never written. */
START_TEST(stop_before_a_checkpoint_claims_none)
{
	char out[512];
	th_tmpdir(out, sizeof out);
	th_run t;
	th_run_into(&t, "vmflow: 1\nseed: 4\n"
			"tissue: {lattice: voronoi, cells: [20, 20], relax: 0, perturb: 0}\n"
			"boundary: {plugin: periodic}\n"
			"forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 1, p0: 4}\n"
			"dissipation: {plugin: substrate, xi: 1}\n"
			"integrator: {plugin: euler, dt: 0.01}\nwatchdog: {every: 10}\n"
			"stages: [{name: relax, until: 50}]\n",
		    out, 0, 0);
	int rc = vm_run_execute(t.run, &t.d);
	const char *msg = th_diag_text(&t.d);
	ck_assert_msg(rc == VM_EMESH && strstr(msg, "/state_last_good.json") &&
		      !strstr(msg, "checkpoint is intact"), "rc %d: %s", rc, msg);
	th_close(&t);
}
END_TEST

/* A resumed run's replay from its checkpoint: the checkpoint is the run's own state at
 * that step, not a start given to it, so the verdict is the uninterrupted run's ("the
 * model's dynamics there"), where it blamed "the start, far from what its forces hold".
 * The p0 = 1 channel of replay_tells_the_step_from_the_forces, a look every 200 steps,
 * stopped by a signal at step 10 and resumed: cell 472 folds at dt/4 and dt/16. The
 * watchdog's own times are given to the step as well. */
START_TEST(replay_from_a_checkpoint_is_the_runs_own_state)
{
	char out[512], yaml[2048];
	th_tmpdir(out, sizeof out);
	collapse_yaml(yaml, sizeof yaml, 200);
	th_run t;
	th_run_into(&t, yaml, out, 0, 0);
	int rc = vm_run_begin(t.run, &t.d);
	for (int k = 0; !rc && k < 10; k++)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_int_eq(rc, VM_OK);
	rc = vm_run_interrupted(t.run, &t.d);
	ck_assert_msg(rc == VM_EINTERRUPT && strstr(th_diag_text(&t.d), "checkpoint written"),
		      "%s", th_diag_text(&t.d));
	vm_run_finish(t.run, rc, &t.d);
	th_close(&t);
	th_run_into(&t, yaml, out, 0, 1);
	rc = run_to_stop(&t);
	ck_assert_msg(rc == VM_EMESH && t.ctx->step == 200, "rc %d at step %ld: %s", rc,
		      t.ctx->step, th_diag_text(&t.d));
	vm_run_finish(t.run, rc, &t.d);
	const char *msg = th_diag_text(&t.d);
	/* the times to the step, where %g printed both 100005 and 100007 at 6 digits */
	ck_assert_msg(strstr(msg, "mesh watchdog at step 200, t = 100007 (stage 'collapse'), "
				  "after the steps since t = 100005.1, the last sound look") &&
		      strstr(msg, "the last sound state (t = 100005.1) is in "), "%s", msg);
	ck_assert_msg(strstr(msg, "replayed in memory from the starting state (t = 100005.1, "
				  "the checkpoint), a look at every step: at dt = 0.0025 (dt/4) "
				  "cell 472 folds at t = ") &&
		      strstr(msg, "from that state at every dt (the model's dynamics there") &&
		      !strstr(msg, "far from what its forces hold"), "%s", msg);
	th_close(&t);
}
END_TEST

/* A message past 2 kB is kept whole: vm_diag_add cut every message at 2047 bytes, and the
 * watchdog's (the look, the knot's account, a state file's name and the replay's verdict,
 * each in buffers of its own) can pass that, losing its tail. */
START_TEST(long_messages_are_kept_whole)
{
	char path[3001];
	for (int i = 0; i < 3000; i++)
		path[i] = i % 100 == 99 ? '/' : 'a' + i % 26;
	path[3000] = 0;
	vm_diag d = {0};
	vm_diag_add(&d, "%s: note: the last sound state is in %s/state_last_good.json", "p.yaml",
		    path);
	ck_assert_int_eq(d.n, 1);
	ck_assert_uint_eq(strlen(d.msg[0]), strlen("p.yaml: note: the last sound state is in ") +
						    3000 + strlen("/state_last_good.json"));
	ck_assert(strstr(d.msg[0], "/state_last_good.json") != NULL);
	vm_diag_free(&d);
}
END_TEST

/* The scenes: watched at every step, the issue's reproducers run to past the time they
 * tangled at and find no defect (a defect stops the run: the watchdog's default). */
static void scene(const char *yaml, double until)
{
	th_run t;
	th_open(&t, yaml, NULL);
	int rc = vm_run_begin(t.run, &t.d);
	while (!rc && t.ctx->t < until)
		rc = vm_run_advance(t.run, &t.d);
	ck_assert_msg(rc == VM_OK || rc == VM_DONE, "stopped at t = %g: %s", t.ctx->t,
		      th_diag_text(&t.d));
	ck_assert_int_gt((int)t.ctx->t1_count, 0);
	th_close(&t);
}

START_TEST(quickstart_watched_every_step)
{
	scene("vmflow: 1\nseed: 42\n"
	      "tissue: {lattice: hexagonal, cells: [24, 10], perturb: 0.1}\n"
	      "boundary: {plugin: channel, ny_includes_wall_rows: true}\n"
	      "forces:\n"
	      "  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
	      "  - {plugin: active_nematic, zeta: 0.15}\n"
	      "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
	      "integrator: {plugin: euler, dt: 0.01}\n"
	      "watchdog: {every: 1}\n"
	      "stages: [{name: flow, until: 120}]\n",
	      120);
}
END_TEST

/* channel_internal.yaml at zeta = 0.2 and the study's Euler dt = 0.01: at t = 66.85 a
 * junction reversed to 1e-4 beside a close vertex (reversed_junction_beside_a_close_vertex),
 * which the three directions left crossed */
START_TEST(channel_at_zeta_0_2_watched_every_step)
{
	scene("vmflow: 1\nseed: 1\n"
	      "tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}\n"
	      "boundary: {plugin: channel, ny_includes_wall_rows: true}\n"
	      "forces:\n"
	      "  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
	      "  - {plugin: active_nematic, zeta: 0.2}\n"
	      "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
	      "integrator: {plugin: euler, dt: 0.01}\n"
	      "watchdog: {every: 1}\n"
	      "stages: [{name: flow, until: 75}]\n",
	      75);
}
END_TEST

/* channel_internal.yaml at zeta = 0.2 at the fast setting (heun dt = 0.16), seed 3,
 * checked every 10 steps: at t = 950.4 a wall cell's free vertices 380, 474 and 188 were
 * pressed onto the wall line (t1_on_the_wall_line_judged_where_the_wall_holds_it) and the
 * deferred T1 left cell 285 crossed; the run (on_defect: stop) ended there */
START_TEST(channel_at_zeta_0_2_fast_setting_seed_3)
{
	scene("vmflow: 1\nseed: 3\n"
	      "tissue: {lattice: hexagonal, cells: [48, 14], perturb: 0.1}\n"
	      "boundary: {plugin: channel, ny_includes_wall_rows: true}\n"
	      "forces:\n"
	      "  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
	      "  - {plugin: active_nematic, zeta: 0.2}\n"
	      "dissipation: {plugin: internal, eta: 1, xi: 1e-5}\n"
	      "integrator: {plugin: heun, dt: 0.16}\n"
	      "watchdog: {every: 10}\n"
	      "stages: [{name: flow, until: 960}]\n",
	      960);
}
END_TEST

/* The listed pass looks for a turn-over only where a vertex may have moved far enough
 * since the last look to close the gap; a junction 0.04 long swinging about one end by
 * 0.5 degrees a step across its neighbour gets its T1 at the step the full pass gives
 * it, to the bit, with most looks skipped on the way. */
START_TEST(listed_pass_skips_looks_not_turn_overs)
{
	vm_mesh *m = lattice(6, 4), *ref;
	ck_assert_int_eq(vm_mesh_copy(&ref, m), VM_OK);
	vm_t1_list l = {.skin = 0.05};
	int e = 7, a = m->edge[2 * e], b = m->edge[2 * e + 1], step = 0, n = 0;
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	int b1 = around(m, cc.c1, b, 1);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * b, m->x + 2 * b1, d);
	double len = hypot(d[0], d[1]), ux = d[0] / len, uy = d[1] / len, prev[2];
	for (; step < 80 && !n; step++) {
		double t = (30 - 0.5 * step) * M_PI / 180;
		for (int k = 0; k < 2; k++) {
			vm_mesh *q = k ? ref : m;
			memcpy(prev, q->x + 2 * a, sizeof prev);
			q->x[2 * a] = q->x[2 * b] + 0.04 * (ux * cos(t) - uy * sin(t));
			q->x[2 * a + 1] = q->x[2 * b + 1] + 0.04 * (ux * sin(t) + uy * cos(t));
			vm_mesh_wrap_vertex(q, a);
		}
		vm_box_delta(&m->box, prev, m->x + 2 * a, d);
		double moved = step ? hypot(d[0], d[1]) : INFINITY;
		n = vm_t1_pass_listed(m, &l, moved, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL);
		ck_assert_int_eq(vm_t1_pass(ref, 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL), n);
		ck_assert_mem_eq(m->x, ref->x, 2 * m->nv * sizeof(double));
		ck_assert_mem_eq(m->edge, ref->edge, 2 * m->ne * sizeof(int));
	}
	/* the T1 came when the corner at b closed (past 0 degrees), not before */
	ck_assert_int_eq(n, 1);
	ck_assert_int_gt(step, 60);
	ck_assert_int_eq(unsound(m), 0);
	/* at a gap of 0.04 sin(30 deg) / 2 and moves of 0.00035 a step, most looks wait */
	ck_assert_int_gt(l.skipped, 2 * l.looks);
	vm_t1_list_free(&l);
	vm_mesh_free(m);
	vm_mesh_free(ref);
}
END_TEST

/* A domain's hold on a T1's new vertices (t1_place: the channel's confine) puts back
 * every vertex outside the domain, not only the T1's: one an earlier T1 of the pass left
 * past a wall, say. This one moves a far vertex, to where its junction has turned over. */
typedef struct far_hold {
	int v;
	double x[2];
} far_hold;

static int hold_far(void *data, vm_mesh *m, int e)
{
	(void)e;
	const far_hold *h = data;
	if (m->x[2 * h->v] == h->x[0] && m->x[2 * h->v + 1] == h->x[1])
		return 0;
	m->x[2 * h->v] = h->x[0];
	m->x[2 * h->v + 1] = h->x[1];
	vm_mesh_wrap_vertex(m, h->v);
	return 1;
}

/* A vertex the pass's place moves besides the T1's two moves by an amount no look's
 * bound counts: the looks after it in the pass are due, and every look at the next pass.
 * Junction e (0.0104 long at the first pass) reverses to 0.002 by moves of 0.0062; its
 * T1's first direction crosses its cells, so place is asked, and it swings a vertex of a
 * far junction f (0.04 long, 30 degrees before its corner closes, a look's gap of 0.01
 * noted at the first pass) past the corner. The full pass then gives f its T1 in the same
 * pass; the listed one must too (it skipped f's look: the move was in no bound). */
START_TEST(listed_pass_counts_what_place_moved)
{
	vm_mesh *m = lattice(8, 6), *ref;
	int e = 7, f = -1;
	double ue[2];
	unit_of(m, e, ue);
	const double *xe = m->x + 2 * m->edge[2 * e];
	vm_t1_cells cc, fc;
	ck_assert_ptr_null(vm_t1_blocked(m, e, &cc));
	for (int g = e + 1; g < m->ne && f < 0; g++) {
		double d[2][2];
		vm_box_delta(&m->box, xe, m->x + 2 * m->edge[2 * g], d[0]);
		vm_box_delta(&m->box, xe, m->x + 2 * m->edge[2 * g + 1], d[1]);
		if (!vm_t1_blocked(m, g, &fc) && hypot(d[0][0], d[0][1]) > 3.5 &&
		    hypot(d[1][0], d[1][1]) > 3.5)
			f = g;
	}
	ck_assert_int_ge(f, 0);
	int a = m->edge[2 * f], b = m->edge[2 * f + 1], b1 = around(m, fc.c1, b, 1);
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * b, m->x + 2 * b1, d);
	double len = hypot(d[0], d[1]), ux = d[0] / len, uy = d[1] / len;
	far_hold h = {a, {0, 0}};
	for (int k = 0; k < 2; k++) { /* a 30 degrees before b's next junction; held 5 past */
		double t = (k ? -5 : 30) * M_PI / 180;
		double *x = k ? h.x : m->x + 2 * a;
		x[0] = m->x[2 * b] + 0.04 * (ux * cos(t) - uy * sin(t));
		x[1] = m->x[2 * b + 1] + 0.04 * (ux * sin(t) + uy * cos(t));
	}
	vm_mesh_wrap_vertex(m, a);
	place(m, e, 0.0052, ue[0], ue[1]);
	ck_assert_int_eq(unsound(m), 0);
	ck_assert_int_eq(vm_mesh_copy(&ref, m), VM_OK);
	/* and the same pass on two threads (its quick tests scanned first, then taken unless
	 * a T1 came near or place moved any other vertex) */
	vm_mesh *m2;
	ck_assert_int_eq(vm_mesh_copy(&m2, m), VM_OK);
	vm_pool *pool = vm_pool_new(2);
	ck_assert_ptr_nonnull(pool);
	vm_t1_list l = {.skin = 0.05}, l2 = {.skin = 0.05};
	ck_assert_int_eq(vm_t1_pass_listed(m, &l, INFINITY, 0.01, 0.011, 0.5, NULL, hold_far, &h,
					   NULL, NULL), 0);
	ck_assert_int_eq(vm_t1_pass_listed_on(m2, &l2, INFINITY, 0.01, 0.011, 0.5, NULL, hold_far,
					      &h, NULL, NULL, pool), 0);
	ck_assert_int_eq(vm_t1_pass(ref, 0.01, 0.011, 0.5, NULL, hold_far, &h, NULL, NULL), 0);
	ck_assert_double_gt(l.due[f], 0.0062);
	/* e reversed within the step: each end moved 0.0062 */
	place(m, e, -0.001, ue[0], ue[1]);
	place(ref, e, -0.001, ue[0], ue[1]);
	ck_assert_int_eq(vm_t1_pass(ref, 0.01, 0.011, 0.5, NULL, hold_far, &h, NULL, NULL), 2);
	ck_assert_int_eq(vm_t1_pass_listed(m, &l, 0.0062 + 1e-12, 0.01, 0.011, 0.5, NULL, hold_far,
					   &h, NULL, NULL), 2);
	place(m2, e, -0.001, ue[0], ue[1]);
	ck_assert_int_eq(vm_t1_pass_listed_on(m2, &l2, 0.0062 + 1e-12, 0.01, 0.011, 0.5, NULL,
					      hold_far, &h, NULL, NULL, pool), 2);
	ck_assert_mem_eq(m->x, ref->x, 2 * (size_t)m->nv * sizeof(double));
	ck_assert_mem_eq(m->edge, ref->edge, 2 * (size_t)m->ne * sizeof(int));
	ck_assert_mem_eq(m2->x, ref->x, 2 * (size_t)m->nv * sizeof(double));
	ck_assert_mem_eq(m2->edge, ref->edge, 2 * (size_t)m->ne * sizeof(int));
	ck_assert_int_eq(unsound(m), 0);
	/* and the next pass looks at every junction afresh */
	ck_assert(!(l.moved < INFINITY));
	ck_assert(!(l2.moved < INFINITY));
	vm_t1_list_free(&l);
	vm_t1_list_free(&l2);
	vm_pool_free(pool);
	vm_mesh_free(m2);
	vm_mesh_free(m);
	vm_mesh_free(ref);
}
END_TEST

/* A stage without T1s (t1.enabled false) moves the vertices with no pass to count the
 * moves: the listed pass's bounds (the junctions' calm, the looks' gaps, the cells known
 * simple) are void after it, and the next stage's passes make the full pass's T1s. The
 * 12 x 10 channel in its T1 storm (tests/data/storm_12x10.json, heun 0.08), T1s off for
 * 10 steps between two stages with them, the listed pass (skin 0.05) against the full
 * one (skin 0): the same final positions and T1s, to the bit. Fails if the list kept its
 * bounds over the stage (tried: the positions differ). */
START_TEST(a_stage_without_t1s_leaves_the_list_void)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	th_run t[2];
	for (int k = 0; k < 2; k++) {
		char yaml[2048];
		snprintf(yaml, sizeof yaml,
			 "vmflow: 1\nseed: 1\n"
			 "tissue: {state: %s/tests/data/storm_12x10.json}\n"
			 "boundary: {plugin: channel}\n"
			 "forces:\n  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
			 "  - {plugin: active_nematic, zeta: 0.06}\n"
			 "dissipation: {plugin: internal}\n"
			 "integrator: {plugin: heun, dt: 0.08}\n"
			 "t1: {skin: %s}\nwatchdog: {on_defect: warn}\n"
			 "stages: [{name: a, until: 6004}, {name: b, until: 6004.8, set: "
			 "{t1.enabled: false}}, {name: c, until: 6012}]\n",
			 src ? src : ".", k ? "0" : "0.05");
		th_open(&t[k], yaml, NULL);
		int rc = vm_run_begin(t[k].run, &t[k].d);
		while (!rc)
			rc = vm_run_advance(t[k].run, &t[k].d);
		ck_assert_msg(rc == VM_DONE, "%s", th_diag_text(&t[k].d));
	}
	ck_assert_int_gt((int)t[0].ctx->t1_count, 50);
	ck_assert_int_eq((int)t[0].ctx->t1_count, (int)t[1].ctx->t1_count);
	ck_assert_mem_eq(t[0].m->x, t[1].m->x, 2 * (size_t)t[0].m->nv * sizeof(double));
	th_close(&t[0]);
	th_close(&t[1]);
}
END_TEST

/* In a box with a periodic side under 8 a run takes the full pass (step.c): the listed
 * pass's bounds speak of walks within 2 of a junction or a cell's centre, which there can
 * meet another image of where they started. Substrate boxes under the study's T1 rule,
 * each a case where the listed pass made other T1s than the full one before (3 x 6 at
 * zeta = 0.2, seed 3: 256 T1s to the watchdog's stop at an inverted cell, against 4,764
 * and a later stop; 3 x 4 at 0.1, seed 1: finished with 13,206 T1s, against a stop after
 * 5,831; 4 x 6, 4.3 wide, at 0.2, seed 3: 68,390 against 69,598). Boxes that small fold
 * cells either way (a cell of 3 columns' box reaches round it); what is asserted is that
 * the default skin and skin 0 now give the same run, to its end, to the bit. */
START_TEST(small_periodic_boxes_take_the_full_pass)
{
	const char *cells[3] = {"[3, 6]", "[3, 4]", "[4, 6]"};
	const char *zeta[3] = {"0.2", "0.1", "0.2"};
	const int seed[3] = {3, 1, 3};
	for (int i = 0; i < 3; i++) {
		th_run t[2];
		int rc[2];
		for (int k = 0; k < 2; k++) {
			char yaml[1024];
			snprintf(yaml, sizeof yaml,
				 "vmflow: 1\nseed: %d\n"
				 "tissue: {lattice: hexagonal, cells: %s, perturb: 0.1}\n"
				 "boundary: {plugin: periodic}\n"
				 "forces:\n  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
				 "  - {plugin: active_nematic, zeta: %s}\n"
				 "dissipation: {plugin: substrate, xi: 1}\n"
				 "integrator: {plugin: euler, dt: 0.01}\n"
				 "t1: {threshold: 0.01, new_length: 0.011%s}\n"
				 "watchdog: {every: 100, on_defect: warn}\n"
				 "stages: [{name: run, until: 300}]\n",
				 seed[i], cells[i], zeta[i], k ? ", skin: 0" : "");
			th_open(&t[k], yaml, NULL);
			rc[k] = vm_run_begin(t[k].run, &t[k].d);
			while (!rc[k])
				rc[k] = vm_run_advance(t[k].run, &t[k].d);
		}
		ck_assert_int_gt((int)t[1].ctx->t1_count, 200);
		ck_assert_msg(rc[0] == rc[1] && t[0].ctx->step == t[1].ctx->step &&
				      t[0].ctx->t1_count == t[1].ctx->t1_count,
			      "box %s, zeta %s, seed %d: listed %ld T1s, ended at step %ld (%d); "
			      "in full %ld, step %ld (%d)", cells[i], zeta[i], seed[i],
			      (long)t[0].ctx->t1_count, (long)t[0].ctx->step, rc[0],
			      (long)t[1].ctx->t1_count, (long)t[1].ctx->step, rc[1]);
		ck_assert_mem_eq(t[0].m->x, t[1].m->x, 2 * (size_t)t[0].m->nv * sizeof(double));
		/* and by the full pass, not a listed one that happened to agree: no listed look
		 * was made or skipped (common_translation_makes_no_look_due has a box of 8 x 10,
		 * 8.6 by 9.3, make and skip them) */
		ck_assert_int_eq(t[0].run->t1list.looks + t[0].run->t1list.skipped, 0);
		th_close(&t[0]);
		th_close(&t[1]);
	}
}
END_TEST

/* The listed pass's bound is on each vertex's move relative to the mean velocity of the
 * step before: a tissue carried along as a whole (prescribed uniform velocity, a periodic
 * box) changes no length and no crossing, so after its first steps no turn-over look
 * comes due again, however far it goes; a bound on the moves themselves (0.05 a step
 * here, against gaps of about 0.1) would make every look due every few steps. */
START_TEST(common_translation_makes_no_look_due)
{
	th_run t;
	th_open(&t, "vmflow: 1\nseed: 1\n"
		    "tissue: {lattice: hexagonal, cells: [8, 10], perturb: 0.1}\n"
		    "boundary: {plugin: periodic}\nforces: [{plugin: area_perimeter}]\n"
		    "dissipation: {plugin: prescribed, mode: uniform, vx: 3, vy: 4}\n"
		    "integrator: {plugin: euler, dt: 0.01}\n"
		    "stages: [{name: carried, until: 1}]\n",
		NULL);
	int rc = vm_run_begin(t.run, &t.d);
	t.run->t1list.no_cert = 1; /* the looks themselves, not the cells known simple */
	long looks = -1;
	for (int k = 0; !rc; k++) {
		rc = vm_run_advance(t.run, &t.d);
		if (k == 2) /* the first step's bound is on the moves themselves */
			looks = t.run->t1list.looks;
	}
	ck_assert_msg(rc == VM_DONE, "%s", th_diag_text(&t.d));
	ck_assert_int_eq((int)t.ctx->t1_count, 0);
	ck_assert_int_gt(looks, 0);
	ck_assert_int_eq(t.run->t1list.looks, looks);
	ck_assert_int_gt(t.run->t1list.skipped, 50 * looks);
	th_close(&t);
}
END_TEST

/* the junction joining u and v, -1 if none */
static int junction_of(const vm_mesh *m, int u, int v)
{
	for (int s = 0; s < m->vdeg[u]; s++)
		if (m->vnb[VM_MAXDEG * u + s] == v)
			return m->vedge[VM_MAXDEG * u + s];
	return -1;
}

static int veto_one(void *data, int e)
{
	return e == *(const int *)data;
}

/* The chain v5 u x y s of cell c of junction z-u (the 8 x 6 lattice's junction 4), z
 * and u at mid -/+ dz along z-u, x, y and s at at[k] (along t, along n) from mid, t
 * toward v5 and n into c; then three passes alike (listed, listed on two threads, full):
 * the first gives z-u its T1 (u the neighbour v5 of z); x moves toward u until x-u is
 * 0.497, y by ymove across u-v5; the second. Returns the second pass's T1s (-1: not such
 * a case: a cell unsound at the start, or another first pass), the three passes asserted
 * alike to the bit; *slack: the gap f = x-y's look notes at the start (a listed pass
 * without the T1) less the moves of the T1 and of the step after it (> 0: no vertex
 * moved as far as that look's gap, had nothing else made it due). */
static int rewired_chain(double dz, const double at[3][2], double ymove, vm_pool *pool,
			 double *slack)
{
	vm_mesh *m = lattice(8, 6), *q[3];
	int et = 4, z = m->edge[2 * et], u = m->edge[2 * et + 1];
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, et, &cc));
	int c = cc.c1, v5 = around(m, c, z, -1), x = around(m, c, u, 1), y = around(m, c, x, 1);
	int s = around(m, c, y, 1), f = junction_of(m, x, y);
	ck_assert_int_lt(f, et); /* f's look comes before the T1 in the pass */
	/* a frame at the midpoint of z-u: t toward v5, n into c */
	double o[2] = {m->x[2 * v5], m->x[2 * v5 + 1]}, pz[2], pu[2], px[2];
	vm_box_delta(&m->box, o, m->x + 2 * z, pz);
	vm_box_delta(&m->box, o, m->x + 2 * u, pu);
	vm_box_delta(&m->box, o, m->x + 2 * x, px);
	double mid[2] = {0.5 * (pz[0] + pu[0]), 0.5 * (pz[1] + pu[1])}, t[2], n[2], du[2];
	double lt = hypot(mid[0], mid[1]), lu = hypot(pu[0] - pz[0], pu[1] - pz[1]);
	t[0] = -mid[0] / lt;
	t[1] = -mid[1] / lt;
	n[0] = -t[1];
	n[1] = t[0];
	if ((px[0] - mid[0]) * n[0] + (px[1] - mid[1]) * n[1] < 0) {
		n[0] = -n[0];
		n[1] = -n[1];
	}
	du[0] = (pu[0] - pz[0]) / lu;
	du[1] = (pu[1] - pz[1]) / lu;
	const int vs[5] = {z, u, x, y, s};
	for (int k = 0; k < 5; k++) {
		for (int i = 0; i < 2; i++)
			m->x[2 * vs[k] + i] = o[i] + mid[i] + (k < 2 ? (2 * k - 1) * dz * du[i]
							   : at[k - 2][0] * t[i] + at[k - 2][1] * n[i]);
		vm_mesh_wrap_vertex(m, vs[k]);
	}
	int rc = -1;
	vm_t1_list l[2] = {{.skin = 0.05}, {.skin = 0.05}};
	q[0] = m;
	ck_assert_int_eq(vm_mesh_copy(&q[1], m), VM_OK);
	ck_assert_int_eq(vm_mesh_copy(&q[2], m), VM_OK);
	if (unsound(m))
		goto done;
	vm_mesh *nt;
	vm_t1_list lnt = {.skin = 0.05};
	ck_assert_int_eq(vm_mesh_copy(&nt, m), VM_OK);
	ck_assert_int_eq(vm_t1_pass_listed(nt, &lnt, INFINITY, 0.01, 0.011, 0.5, veto_one, NULL,
					   &et, NULL, NULL), 0);
	double look = lnt.due[f] - lnt.total, told[2] = {m->x[2 * u], m->x[2 * u + 1]};
	vm_t1_list_free(&lnt);
	vm_mesh_free(nt);
	int n1 = vm_t1_pass_listed(q[0], &l[0], INFINITY, 0.01, 0.011, 0.5, NULL, NULL, NULL,
				   NULL, NULL);
	ck_assert_int_eq(vm_t1_pass_listed_on(q[1], &l[1], INFINITY, 0.01, 0.011, 0.5, NULL, NULL,
					      NULL, NULL, NULL, pool), n1);
	ck_assert_int_eq(vm_t1_pass(q[2], 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL), n1);
	/* the T1 rewired u to v5 and kept x */
	if (n1 != 1 || junction_of(m, u, v5) < 0 || junction_of(m, u, x) < 0 || unsound(m))
		goto done;
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * x, m->x + 2 * u, d);
	double lxu = hypot(d[0], d[1]), mx = lxu - 0.497;
	double moved = mx > ymove ? mx : ymove, dt[2];
	vm_box_delta(&m->box, told, m->x + 2 * u, dt);
	*slack = look - 2 * hypot(dt[0], dt[1]) - moved; /* z moved as far as u */
	for (int k = 0; k < 3; k++) {
		for (int i = 0; i < 2; i++) {
			q[k]->x[2 * x + i] += mx * d[i] / lxu;
			q[k]->x[2 * y + i] -= ymove * n[i];
		}
		vm_mesh_wrap_vertex(q[k], x);
		vm_mesh_wrap_vertex(q[k], y);
	}
	rc = vm_t1_pass(q[2], 0.01, 0.011, 0.5, NULL, NULL, NULL, NULL, NULL);
	ck_assert_int_eq(vm_t1_pass_listed(q[0], &l[0], moved, 0.01, 0.011, 0.5, NULL, NULL,
					   NULL, NULL, NULL), rc);
	ck_assert_int_eq(vm_t1_pass_listed_on(q[1], &l[1], moved, 0.01, 0.011, 0.5, NULL, NULL,
					      NULL, NULL, NULL, pool), rc);
	for (int k = 0; k < 2; k++) {
		ck_assert_mem_eq(q[k]->x, q[2]->x, 2 * (size_t)m->nv * sizeof(double));
		ck_assert_mem_eq(q[k]->edge, q[2]->edge, 2 * (size_t)m->ne * sizeof(int));
	}
done:
	for (int k = 0; k < 3; k++)
		vm_mesh_free(q[k]);
	vm_t1_list_free(&l[0]);
	vm_t1_list_free(&l[1]);
	return rc;
}

/* A look across a neighbour junction longer than turnover does not compare the pairs
 * beyond it, yet its gap may rest on them (the pairs there count as no nearer than that
 * junction's shrinking to turnover, or as near as they are if farther). A T1 that rewires
 * the far end of that junction puts other junctions beyond it, and the look's gap no
 * longer holds: its look is due. Here (rewired_chain) z-u is 0.004, x-u 0.54 long, f =
 * x-y 0.40, and y lies 0.009 inside u's junction to v5 after the T1; f's look, before the
 * T1, saw none of that and noted a gap of 0.11. Then x moves 0.042 toward u and y 0.013
 * across u-v5: f has turned over, and the full pass gives it its T1; the listed pass must
 * too (on the old bound it skipped the look and left c crossed). */
START_TEST(listed_pass_looks_again_past_a_rewired_neighbour)
{
	vm_pool *pool = vm_pool_new(2);
	ck_assert_ptr_nonnull(pool);
	const double at[3][2] = {{0.47, 0.275}, {0.74, 0.009}, {1.05, 0.69}};
	double slack = NAN;
	ck_assert_int_eq(rewired_chain(0.002, at, 0.013, pool, &slack), 1);
	vm_pool_free(pool);
}
END_TEST

/* The same family drawn at random (x, y and s about the cell, z-u 0.001 to 0.01 long, y
 * 0.003 to 0.03 inside u-v5): in every case the listed pass gives the T1s of the full one
 * (rewired_chain asserts it); and the family reaches the case: f's T1 comes in the second
 * pass in many, with moves that are within the gap its look noted before the T1 in some
 * (the old bound skipped those looks). */
START_TEST(listed_pass_agrees_on_rewired_chains)
{
	vm_pool *pool = vm_pool_new(2);
	ck_assert_ptr_nonnull(pool);
	uint64_t st = 0x9e3779b97f4a7c15ull;
	int cases = 0, turned = 0, within = 0;
	for (int k = 0; k < 20000; k++) {
		double r[7];
		for (int i = 0; i < 7; i++) { /* xorshift64*: the same draws everywhere */
			st ^= st >> 12;
			st ^= st << 25;
			st ^= st >> 27;
			r[i] = (double)((st * 0x2545f4914f6cdd1dull) >> 11) * 0x1p-53;
		}
		const double at[3][2] = {{0.8 * r[0], 0.02 + 0.58 * r[1]},
					 {0.15 + 0.65 * r[2], 0.003 + 0.027 * r[3]},
					 {1.2 * r[4], 0.05 + 0.75 * r[5]}};
		double lxu = hypot(at[0][0], at[0][1]);
		double lxy = hypot(at[0][0] - at[1][0], at[0][1] - at[1][1]);
		if (lxu < 0.53 || lxu > 0.56 || lxy > 0.45 || lxy < 0.03)
			continue;
		double slack = NAN;
		int n = rewired_chain(0.0005 + 0.0045 * r[6], at, at[1][1] + 0.004, pool, &slack);
		cases += n >= 0;
		turned += n > 0;
		within += n > 0 && slack > 0;
	}
	ck_assert_int_gt(cases, 100);
	ck_assert_int_gt(turned, 100);
	ck_assert_int_gt(within, 30);
	vm_pool_free(pool);
}
END_TEST

int main(void)
{
	const char *b = getenv("VMFLOW_BUILD_DIR");
	char p[4096];
	snprintf(p, sizeof p, "%s/tests/plugins", b ? b : ".");
	setenv("VMFLOW_PLUGIN_PATH", p, 1); /* the prescribed motion */
	Suite *s = suite_create("tangles");
	TCase *tc = tcase_create("tangles");
	tcase_add_test(tc, turned_over_junction_gets_its_t1);
	tcase_add_test(tc, turned_over_spike_gets_its_t1s);
	tcase_add_test(tc, junction_reversed_within_a_step);
	tcase_add_test(tc, reversed_junction_beside_a_close_vertex);
	tcase_add_test(tc, junction_turned_among_its_neighbours);
	tcase_add_test(tc, t1_that_would_cross_is_deferred);
	tcase_add_test(tc, every_deferred_t1_leaves_the_mesh_as_it_was);
	tcase_add_test(tc, t1_at_a_long_cell_is_checked_and_deferred);
	tcase_add_test(tc, listed_pass_skips_looks_not_turn_overs);
	tcase_add_test(tc, common_translation_makes_no_look_due);
	tcase_add_test(tc, a_stage_without_t1s_leaves_the_list_void);
	tcase_add_test(tc, small_periodic_boxes_take_the_full_pass);
	tcase_add_test(tc, listed_pass_counts_what_place_moved);
	tcase_add_test(tc, listed_pass_looks_again_past_a_rewired_neighbour);
	tcase_add_test(tc, listed_pass_agrees_on_rewired_chains);
	tcase_add_test(tc, watchdog_names_what_happened);
	tcase_add_test(tc, wall_keeps_its_cells_inside);
	tcase_add_test(tc, t1_on_the_wall_line_judged_where_the_wall_holds_it);
	tcase_add_test(tc, confine_at_holds_what_the_t1s_moved);
	tcase_add_test(tc, channel_of_abi_2_4_holds_the_same);
	tcase_add_test(tc, wall_cell_sides_closing_are_named);
	tcase_add_test(tc, wall_cell_folded_by_the_forces);
	tcase_add_test(tc, wall_fold_named_by_its_cause_as_it_goes_on);
	tcase_add_test(tc, turn_over_given_its_t1_off_the_middle);
	tcase_add_test(tc, knot_at_a_sharp_corner_folded_by_the_step);
	tcase_add_test(tc, replay_tells_the_step_from_the_forces);
	tcase_add_test(tc, replay_of_a_move_after_a_defect_the_run_went_on_through);
	tcase_add_test(tc, replay_names_the_state_and_the_fold_times_in_full);
	tcase_add_test(tc, replay_that_cannot_start_says_why);
	tcase_add_test(tc, replay_names_each_stages_dt);
	tcase_add_test(tc, replay_bounded_by_its_work_and_said);
	tcase_add_test(tc, replay_seconds_apart_from_the_steps);
	tcase_add_test(tc, interrupt_between_looks_leaves_a_checkpoint_to_resume);
	tcase_add_test(tc, stop_before_a_checkpoint_claims_none);
	tcase_add_test(tc, replay_from_a_checkpoint_is_the_runs_own_state);
	tcase_add_test(tc, long_messages_are_kept_whole);
	tcase_add_test(tc, quickstart_watched_every_step);
	tcase_add_test(tc, channel_at_zeta_0_2_watched_every_step);
	tcase_add_test(tc, channel_at_zeta_0_2_fast_setting_seed_3);
	suite_add_tcase(s, tc);
	return th_main(s);
}
