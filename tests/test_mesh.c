/* Lattice builders, shared geometry, mesh invariants, T1 invariants. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"
#include "tissue/tissue.h"
#include "vmflow/lattice.h"
#include "vmflow/t1.h"

static vm_mesh *lattice(int nx, int ny, int pery)
{
	vm_mesh *m;
	char err[256];
	vm_lattice_spec s = {nx, ny, 1.0, pery};
	ck_assert_msg(vm_lattice_hex(&m, &s, err, sizeof err) == VM_OK, "%s", err);
	return m;
}

/* Every vertex of m (and of also, its twin, if given) circles with a phase of its own, by up
 * to 0.2 from where it started, at angular speed w: the move from step to step + 1. Returns
 * the largest vertex move. */
static double jostle(vm_mesh *m, vm_mesh *also, const double *phase, int step, double w)
{
	double moved = 0;
	for (int i = 0; i < m->nv; i++) {
		double ph = phase[i];
		double dx = 0.2 * (cos(w * (step + 1) + ph) - cos(w * step + ph));
		double dy = 0.2 * (sin(w * (step + 1) + 2 * ph) - sin(w * step + 2 * ph));
		moved = hypot(dx, dy) > moved ? hypot(dx, dy) : moved;
		m->x[2 * i] += dx;
		m->x[2 * i + 1] += dy;
		if (also) {
			also->x[2 * i] += dx;
			also->x[2 * i + 1] += dy;
		}
	}
	return moved;
}

START_TEST(unit_hexagon)
{
	vm_mesh *m = lattice(6, 4, 1);
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, c, 1, &g);
		ck_assert_double_eq_tol(g.area, 1.0, 1e-12);
		ck_assert_double_eq_tol(g.perim, sqrt(8 * sqrt(3.0)), 1e-12);
		/* a regular polygon has Q = 0 */
		ck_assert_double_eq_tol(g.q[0], 0, 1e-12);
		ck_assert_double_eq_tol(g.q[1], 0, 1e-12);
	}
	vm_mesh_free(m);
}
END_TEST

START_TEST(periodic_invariants)
{
	int sizes[][2] = {{3, 4}, {6, 4}, {12, 10}, {48, 14}};
	for (unsigned k = 0; k < 4; k++) {
		vm_mesh *m = lattice(sizes[k][0], sizes[k][1], 1);
		int nc = sizes[k][0] * sizes[k][1];
		ck_assert_int_eq(m->nc, nc);
		ck_assert_int_eq(m->nv, 2 * nc);
		ck_assert_int_eq(m->ne, 3 * nc);
		/* a torus: V - E + F = 0 */
		ck_assert_int_eq(m->nv - m->ne + m->nc, 0);
		for (int i = 0; i < m->nv; i++)
			ck_assert_int_eq(m->vdeg[i], 3);
		char err[256];
		ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
		ck_assert_double_eq_tol(vm_mesh_total_area(m, m->x), nc, 1e-9);
		ck_assert_double_eq_tol(m->box.lx * m->box.ly, nc, 1e-9);
		vm_mesh_free(m);
	}
}
END_TEST

START_TEST(open_invariants)
{
	vm_mesh *m = lattice(8, 5, 0);
	ck_assert_int_eq(m->nc, 40);
	ck_assert_int_eq(m->nv, 2 * 8 * 6);
	/* a cylinder (periodic x, open y): V - E + F = 0 as well */
	ck_assert_int_eq(m->nv - m->ne + m->nc, 0);
	int deg2 = 0;
	for (int i = 0; i < m->nv; i++)
		deg2 += m->vdeg[i] == 2;
	ck_assert_int_eq(deg2, 2 * 8); /* one tip per edge cell, top and bottom */
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	vm_mesh_free(m);
}
END_TEST

START_TEST(junction_cells_count)
{
	/* a torus: every junction between two cells; a cylinder of hexagons: 6 nc = 2 ne - B
	 * junction sides, B of them (two per edge cell, top and bottom) with one cell */
	vm_mesh *m = lattice(6, 4, 1);
	for (int e = 0; e < m->ne; e++)
		ck_assert_int_eq(vm_junction_cells(m, e), 2);
	vm_mesh_free(m);
	m = lattice(8, 5, 0);
	int one = 0;
	for (int e = 0; e < m->ne; e++) {
		int n = vm_junction_cells(m, e);
		ck_assert(n == 1 || n == 2);
		one += n == 1;
		/* one cell: both ends on the edge of the tissue (a tip has two junctions) */
		if (n == 1)
			ck_assert(m->vdeg[m->edge[2 * e]] == 2 || m->vdeg[m->edge[2 * e + 1]] == 2);
	}
	ck_assert_int_eq(one, 2 * 2 * 8);
	ck_assert_int_eq(one, 2 * m->ne - 6 * m->nc);
	vm_mesh_free(m);
}
END_TEST

/* vm_cell_find is the first slot of the vertex among the cell's first cell_nv, -1 past
 * them: after T1s that shortened cells (a removed slot leaves a copy of the last vertex
 * past the end), in cells as long as the stride (no slot read past it is looked at) and
 * for vertices not in the cell. Fails if a slot past cell_nv is taken for one. */
START_TEST(cell_find_looks_within_the_cell)
{
	vm_mesh *m = lattice(6, 4, 1);
	vm_rng r;
	vm_rng_seed(&r, 3);
	int t1s = 0, past = 0, full = 0;
	for (int round = 0; round < 40; round++) {
		vm_t1_cells cc;
		int e = (int)(vm_rng_uniform(&r) * m->ne);
		t1s += !vm_t1_blocked(m, e, &cc) && vm_t1_apply(m, e, 0.1, NULL) == VM_OK;
		for (int c = 0; c < m->nc; c++) {
			const int *cv = vm_cell_verts(m, c);
			int n = m->cell_nv[c];
			full += n == m->cstride;
			for (int v = 0; v < m->nv; v++) {
				int k = -1;
				for (int q = n - 1; q >= 0; q--)
					k = cv[q] == v ? q : k;
				past += k < 0 && n < m->cstride && cv[n] == v;
				ck_assert_int_eq(vm_cell_find(m, c, v), k);
			}
		}
	}
	ck_assert_int_gt(t1s, 20);
	ck_assert_int_gt(past, 0);
	vm_mesh_free(m);
	/* cells filling their stride: a stride of 6 for hexagons */
	vm_lattice_spec sp = {4, 4, 1.0, 1};
	char err[256];
	ck_assert_msg(vm_lattice_hex(&m, &sp, err, sizeof err) == VM_OK, "%s", err);
	vm_mesh *tight;
	ck_assert_int_eq(vm_mesh_alloc(&tight, m->nv, m->nc, 6), VM_OK);
	memcpy(tight->x, m->x, 2 * m->nv * sizeof(double));
	tight->box = m->box;
	for (int c = 0; c < m->nc; c++) {
		ck_assert_int_eq(m->cell_nv[c], 6);
		tight->cell_nv[c] = 6;
		memcpy(vm_cell_verts(tight, c), vm_cell_verts(m, c), 6 * sizeof(int));
	}
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(tight, c);
		for (int q = 0; q < 6; q++)
			ck_assert_int_eq(vm_cell_find(tight, c, cv[q]), q);
		full++;
	}
	ck_assert_int_gt(full, 0);
	vm_mesh_free(tight);
	vm_mesh_free(m);
}
END_TEST

START_TEST(perturb_seeded)
{
	vm_mesh *a = lattice(6, 4, 1), *b = lattice(6, 4, 1);
	vm_rng r1, r2;
	vm_rng_seed(&r1, 7);
	vm_rng_seed(&r2, 7);
	vm_mesh_perturb(a, 0.1, &r1);
	vm_mesh_perturb(b, 0.1, &r2);
	vm_mesh *ref = lattice(6, 4, 1);
	double maxd = 0;
	for (int i = 0; i < a->nv; i++) {
		ck_assert(a->x[2 * i] == b->x[2 * i] && a->x[2 * i + 1] == b->x[2 * i + 1]);
		double d[2];
		vm_box_delta(&a->box, ref->x + 2 * i, a->x + 2 * i, d);
		double l = hypot(d[0], d[1]);
		ck_assert_double_le(l, 0.1 + 1e-12);
		if (l > maxd)
			maxd = l;
	}
	ck_assert_double_gt(maxd, 0.05); /* it did move them */
	vm_mesh_free(a);
	vm_mesh_free(b);
	vm_mesh_free(ref);
}
END_TEST

START_TEST(rectangle_q)
{
	/* docs/model.md: a 2 x 1 rectangle along x has Q_xx = 1/6 */
	vm_mesh *m;
	ck_assert_int_eq(vm_mesh_alloc(&m, 4, 1, 8), VM_OK);
	double xy[] = {-1, -0.5, 1, -0.5, 1, 0.5, -1, 0.5};
	for (int i = 0; i < 8; i++)
		m->x[i] = xy[i] + 5;
	m->box = (vm_box){20, 20, 0, 0};
	int *cv = vm_cell_verts(m, 0);
	for (int k = 0; k < 4; k++)
		cv[k] = k;
	m->cell_nv[0] = 4;
	char err[256];
	ck_assert_int_eq(vm_mesh_build_adjacency(m, err, sizeof err), VM_OK);
	vm_cell_geom g;
	vm_cell_geometry(m, m->x, 0, 1, &g);
	ck_assert_double_eq_tol(g.area, 2, 1e-14);
	ck_assert_double_eq_tol(g.perim, 6, 1e-14);
	ck_assert_double_eq_tol(g.q[0], 1.0 / 6, 1e-14);
	ck_assert_double_eq_tol(g.q[1], 0, 1e-14);
	ck_assert_double_eq_tol(g.q[2], -1.0 / 6, 1e-14);
	ck_assert_double_eq_tol(g.centre[0], 5, 1e-14);
	vm_mesh_free(m);
}
END_TEST

START_TEST(cell_across_boundary)
{
	/* a cell straddling the periodic edge has the same geometry as an interior one */
	vm_mesh *m = lattice(6, 4, 1);
	vm_cell_geom g0, g1;
	vm_cell_geometry(m, m->x, 7, 1, &g0);
	for (int i = 0; i < m->nv; i++) {
		m->x[2 * i] += 0.37 * m->box.lx;
		m->x[2 * i + 1] += 0.61 * m->box.ly;
	}
	vm_mesh_wrap(m);
	vm_cell_geometry(m, m->x, 7, 1, &g1);
	ck_assert_double_eq_tol(g0.area, g1.area, 1e-12);
	ck_assert_double_eq_tol(g0.perim, g1.perim, 1e-12);
	double d[2];
	double c0[2] = {g0.centre[0] + 0.37 * m->box.lx, g0.centre[1] + 0.61 * m->box.ly};
	vm_box_delta(&m->box, c0, g1.centre, d);
	ck_assert_double_eq_tol(hypot(d[0], d[1]), 0, 1e-12);
	vm_mesh_free(m);
}
END_TEST

START_TEST(t1_invariants)
{
	/* T1s on random junctions whose four cells no earlier T1 touched (so each acts on
	 * regular hexagons and the geometry stays valid) keep counts, CCW orientation,
	 * junction sharing and the tiling; a second T1 on each junction undoes the first. */
	vm_mesh *m = lattice(16, 16, 1);
	vm_rng r;
	vm_rng_seed(&r, 3);
	double area0 = vm_mesh_total_area(m, m->x);
	unsigned char *used = calloc(m->nc, 1);
	int *done = calloc(m->ne, sizeof(int)), ndone = 0;
	for (int it = 0; it < 4000; it++) {
		int e = (int)(vm_rng_uniform(&r) * m->ne);
		vm_t1_cells cc;
		if (vm_t1_blocked(m, e, &cc) || used[cc.c1] || used[cc.c2] || used[cc.c3] ||
		    used[cc.c4])
			continue;
		int na[4] = {m->cell_nv[cc.c1], m->cell_nv[cc.c2], m->cell_nv[cc.c3],
			     m->cell_nv[cc.c4]};
		ck_assert_int_eq(vm_t1_apply(m, e, 0.1, &cc), VM_OK);
		ck_assert_int_eq(m->cell_nv[cc.c1], na[0] - 1);
		ck_assert_int_eq(m->cell_nv[cc.c2], na[1] - 1);
		ck_assert_int_eq(m->cell_nv[cc.c3], na[2] + 1);
		ck_assert_int_eq(m->cell_nv[cc.c4], na[3] + 1);
		used[cc.c1] = used[cc.c2] = used[cc.c3] = used[cc.c4] = 1;
		done[ndone++] = e;
	}
	ck_assert_int_gt(ndone, 20);
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	ck_assert_int_eq(m->nv, 512);
	ck_assert_int_eq(m->ne, 768);
	ck_assert_int_eq(m->nc, 256);
	/* the cells still tile the torus: their areas add up to the box */
	ck_assert_double_eq_tol(vm_mesh_total_area(m, m->x), area0, 1e-9);
	/* incremental adjacency equals adjacency rebuilt from the cells */
	vm_mesh *c;
	ck_assert_int_eq(vm_mesh_copy(&c, m), VM_OK);
	ck_assert_int_eq(vm_mesh_build_adjacency(c, err, sizeof err), VM_OK);
	ck_assert_int_eq(c->ne, m->ne);
	for (int i = 0; i < m->nv; i++)
		ck_assert_int_eq(c->vdeg[i], m->vdeg[i]);
	vm_mesh_free(c);
	/* undo: every cell is a hexagon again */
	for (int k = 0; k < ndone; k++)
		ck_assert_int_eq(vm_t1_apply(m, done[k], 0.1, NULL), VM_OK);
	for (int k = 0; k < m->nc; k++)
		ck_assert_int_eq(m->cell_nv[k], 6);
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	free(used);
	free(done);
	vm_mesh_free(m);
}
END_TEST

/* the T1 pass measures junctions by the minimum image: a junction shortened across the
 * periodic x edge, and one across the y edge, are found; no long one is */
START_TEST(t1_pass_across_boundaries)
{
	vm_mesh *m = lattice(8, 8, 1);
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 0);
	int pick[2] = {-1, -1};
	unsigned char *near = calloc(m->nc, 1);
	for (int axis = 0; axis < 2; axis++) {
		double len = axis ? m->box.ly : m->box.lx;
		for (int e = 0; e < m->ne && pick[axis] < 0; e++) {
			int a = m->edge[2 * e], b = m->edge[2 * e + 1];
			vm_t1_cells cc;
			double d[2];
			vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
			if (fabs(m->x[2 * b + axis] - m->x[2 * a + axis]) < 0.5 * len ||
			    fabs(d[axis]) < 0.3 * hypot(d[0], d[1]) ||
			    vm_t1_blocked(m, e, &cc) || near[cc.c1] || near[cc.c2] || near[cc.c3] ||
			    near[cc.c4])
				continue;
			pick[axis] = e;
			near[cc.c1] = near[cc.c2] = near[cc.c3] = near[cc.c4] = 1;
		}
		ck_assert_msg(pick[axis] >= 0, "no junction crosses the %s edge", axis ? "y" : "x");
	}
	for (int k = 0; k < 2; k++) { /* shrink it to 0.004, centred on the box edge */
		int a = m->edge[2 * pick[k]], b = m->edge[2 * pick[k] + 1];
		double d[2], c[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		double l = hypot(d[0], d[1]);
		c[0] = m->x[2 * a] + 0.5 * d[0];
		c[1] = m->x[2 * a + 1] + 0.5 * d[1];
		c[k] = 0;
		for (int j = 0; j < 2; j++) {
			m->x[2 * a + j] = c[j] - 0.002 * d[j] / l;
			m->x[2 * b + j] = c[j] + 0.002 * d[j] / l;
		}
		vm_mesh_wrap_vertex(m, a);
		vm_mesh_wrap_vertex(m, b);
		/* the raw coordinates are a box apart: only the minimum image sees it short */
		ck_assert(fabs(m->x[2 * b + k] - m->x[2 * a + k]) > 1);
	}
	ck_assert_int_eq(vm_t1_pass(m, 0.01, 0.011, 0.1, NULL, NULL, NULL, NULL, NULL), 2);
	for (int k = 0; k < 2; k++) {
		int a = m->edge[2 * pick[k]], b = m->edge[2 * pick[k] + 1];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		ck_assert_double_eq_tol(hypot(d[0], d[1]), 0.011, 1e-12);
	}
	char err[256];
	ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
	free(near);
	vm_mesh_free(m);
}
END_TEST

START_TEST(t1_twice_restores)
{
	/* two T1s on the same junction restore the original topology, with the junction's
	 * two vertices swapped (the junction turned by 180 degrees) */
	vm_mesh *m = lattice(6, 4, 1);
	vm_mesh *orig;
	ck_assert_int_eq(vm_mesh_copy(&orig, m), VM_OK);
	vm_t1_cells cc;
	ck_assert_ptr_null(vm_t1_blocked(m, 5, &cc));
	int va = m->edge[10], vb = m->edge[11];
	ck_assert_int_eq(vm_t1_apply(m, 5, 0.5, &cc), VM_OK);
	ck_assert_int_eq(vm_t1_apply(m, 5, 0.5, &cc), VM_OK);
	for (int c = 0; c < m->nc; c++) {
		ck_assert_int_eq(m->cell_nv[c], orig->cell_nv[c]);
		/* same cyclic sequence */
		const int *a = vm_cell_verts(m, c), *b = vm_cell_verts(orig, c);
		int n = m->cell_nv[c];
		int a0 = a[0] == va ? vb : a[0] == vb ? va : a[0];
		int s = vm_cell_find(orig, c, a0);
		ck_assert_int_ge(s, 0);
		for (int k = 0; k < n; k++) {
			int ak = a[k] == va ? vb : a[k] == vb ? va : a[k];
			ck_assert_int_eq(ak, b[(s + k) % n]);
		}
	}
	vm_mesh_free(orig);
	vm_mesh_free(m);
}
END_TEST

START_TEST(t1_blocked_on_fixed)
{
	vm_mesh *m = lattice(6, 4, 1);
	m->fixed[m->edge[0]] = 1;
	vm_t1_cells cc;
	ck_assert_ptr_nonnull(vm_t1_blocked(m, 0, &cc));
	vm_mesh_free(m);
}
END_TEST

START_TEST(unwrapped_centres_survive_t1s)
{
	/* a 4 x 4 box: many cells straddle an edge, and their vertices' image counts differ.
	 * T1s that take a cell's first vertex must not make its unwrapped centre jump by a
	 * box length (the MSD would explode). */
	vm_mesh *m = lattice(4, 4, 1);
	for (int i = 0; i < m->nv; i++) { /* shift everything so cells cross the edges */
		m->x[2 * i] += 0.45 * m->box.lx;
		m->x[2 * i + 1] += 0.3 * m->box.ly;
	}
	vm_mesh_wrap(m);
	memset(m->image, 0, 2 * (size_t)m->nv * sizeof(int));
	double *before = malloc(2 * m->nc * sizeof(double));
	int anchors = 0;
	for (int it = 0; it < 400; it++) {
		for (int c = 0; c < m->nc; c++)
			vm_cell_centre_unwrapped(m, c, before + 2 * c);
		int e = it % m->ne;
		vm_t1_cells cc;
		if (vm_t1_blocked(m, e, &cc))
			continue;
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		anchors += vm_cell_verts(m, cc.c1)[0] == a || vm_cell_verts(m, cc.c2)[0] == b;
		ck_assert_int_eq(vm_t1_apply(m, e, 0.05, &cc), VM_OK);
		for (int c = 0; c < m->nc; c++) {
			double p[2];
			vm_cell_centre_unwrapped(m, c, p);
			/* a T1 moves a centre by a fraction of a cell, never by a box */
			ck_assert_msg(hypot(p[0] - before[2 * c], p[1] - before[2 * c + 1]) < 0.5,
				      "T1 %d: cell %d centre jumped by (%g, %g)", it, c,
				      p[0] - before[2 * c], p[1] - before[2 * c + 1]);
		}
		/* undo it so the mesh stays sound */
		ck_assert_int_eq(vm_t1_apply(m, e, 0.05, NULL), VM_OK);
	}
	ck_assert_int_gt(anchors, 10);
	free(before);
	vm_mesh_free(m);
}
END_TEST

/* the vertex of cell c before v */
static int before_in_cell(const vm_mesh *m, int c, int v)
{
	int n = m->cell_nv[c], k = 0;
	while (vm_cell_verts(m, c)[k] != v)
		k++;
	return vm_cell_verts(m, c)[(k + n - 1) % n];
}

/* The listed pass (a Verlet list) does the T1s of the full pass, to the bit, and among
 * them those on junctions that a T1 of the same pass lists (list_mark_t1): too long to be
 * listed when the list was built, brought under the threshold by the T1 that moved their
 * end. Junction e (0.35, listed) shrinks to 0.29 within the skin; a1, its end a's
 * neighbour in c1, sits 0.15 from where e's T1 puts b (new length 0.5) and 0.45 from a
 * (not listed): e's T1 makes b-a1 0.15 long, and the full pass gives it its T1 next. */
START_TEST(listed_pass_follows_its_t1s_as_the_full_pass)
{
	int cascades = 0;
	for (int e = 0; e < 108; e++) {
		vm_mesh *m = lattice(6, 6, 1), *ref;
		vm_t1_cells cc;
		if (vm_t1_blocked(m, e, &cc)) {
			vm_mesh_free(m);
			continue;
		}
		int a = m->edge[2 * e], b = m->edge[2 * e + 1], a1 = before_in_cell(m, cc.c1, a), f = -1;
		for (int k = 0; k < m->vdeg[a]; k++)
			if (m->vnb[VM_MAXDEG * a + k] == a1)
				f = m->vedge[VM_MAXDEG * a + k];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		double l = hypot(d[0], d[1]), u[2] = {d[0] / l, d[1] / l}, p[2] = {-u[1], u[0]};
		double mid[2] = {m->x[2 * a] + 0.5 * d[0], m->x[2 * a + 1] + 0.5 * d[1]};
		double land[2] = {mid[0] + 0.25 * p[0], mid[1] + 0.25 * p[1]}, w[2];
		for (int k = 0; k < 2; k++) {
			m->x[2 * a + k] = mid[k] - 0.175 * u[k];
			m->x[2 * b + k] = mid[k] + 0.175 * u[k];
			w[k] = land[k] - m->x[2 * a + k];
		}
		double wl = hypot(w[0], w[1]);
		double near_a1[2] = {land[0] + 0.15 * w[0] / wl, land[1] + 0.15 * w[1] / wl};
		vm_box_delta(&m->box, m->x + 2 * a1, near_a1, d); /* a1 moved, in its own frame */
		m->x[2 * a1] += d[0];
		m->x[2 * a1 + 1] += d[1];
		vm_mesh_wrap(m);
		ck_assert_int_eq(vm_mesh_copy(&ref, m), VM_OK);
		vm_t1_list lst = {.skin = 0.05};
		int n = vm_t1_pass_listed(m, &lst, INFINITY, 0.3, 0.5, 0, NULL, NULL, NULL, NULL, NULL);
		ck_assert_int_eq(vm_t1_pass(ref, 0.3, 0.5, 0, NULL, NULL, NULL, NULL, NULL), n);
		/* e shrinks to 0.29: a and b move by 0.03, within the skin */
		for (int k = 0; n == 0 && k < 2; k++) {
			m->x[2 * a + k] += 0.03 * u[k];
			m->x[2 * b + k] -= 0.03 * u[k];
			ref->x[2 * a + k] += 0.03 * u[k];
			ref->x[2 * b + k] -= 0.03 * u[k];
		}
		vm_mesh_wrap(m);
		vm_mesh_wrap(ref);
		if (n == 0) {
			n = vm_t1_pass_listed(m, &lst, 0.03, 0.3, 0.5, 0, NULL, NULL, NULL, NULL, NULL);
			ck_assert_int_eq(vm_t1_pass(ref, 0.3, 0.5, 0, NULL, NULL, NULL, NULL, NULL), n);
			/* the case asked for: f after e in the same word of the list */
			cascades += n >= 2 && f > e && f >> 6 == e >> 6;
		}
		ck_assert_mem_eq(m->x, ref->x, 2 * m->nv * sizeof(double));
		ck_assert_mem_eq(m->edge, ref->edge, 2 * m->ne * sizeof(int));
		vm_t1_list_free(&lst);
		vm_mesh_free(m);
		vm_mesh_free(ref);
	}
	ck_assert_int_gt(cascades, 3);
}
END_TEST

/* The listed pass measures a junction again only once it may have changed sides of
 * threshold or turnover (its calm), and measures anew those at a T1's ends: a jostled
 * tissue whose vertices each move by up to the bound the pass is told, at every step,
 * with T1s back and forth, gets the full pass's T1s to the bit; then the rule changes
 * (a larger threshold and turnover, as a later stage may have), and junctions the old
 * rule called calm are short under the new one. Fails if a T1 leaves its neighbours'
 * calm as it was, if the calm reads a length as less than twice the moves from its side,
 * or if a new rule keeps the old list. */
START_TEST(listed_pass_measures_what_may_have_moved)
{
	vm_mesh *m = lattice(8, 8, 1), *ref;
	vm_rng r;
	vm_rng_seed(&r, 31);
	vm_mesh_perturb(m, 0.15, &r);
	ck_assert_int_eq(vm_mesh_copy(&ref, m), VM_OK);
	vm_t1_list lst = {.skin = 0.05};
	long total = 0;
	double moved = INFINITY, *phase = malloc(m->nv * sizeof(double));
	for (int i = 0; i < m->nv; i++)
		phase[i] = 2 * M_PI * vm_rng_uniform(&r);
	for (int step = 0; step < 400; step++) {
		int late = step >= 200;
		double th = late ? 0.6 : 0.25, to = late ? 0.7 : 0.45, nl = late ? 0.65 : 0.3;
		int n = vm_t1_pass_listed(m, &lst, moved, th, nl, to, NULL, NULL, NULL, NULL, NULL);
		ck_assert_int_eq(vm_t1_pass(ref, th, nl, to, NULL, NULL, NULL, NULL, NULL), n);
		ck_assert_mem_eq(m->x, ref->x, 2 * m->nv * sizeof(double));
		ck_assert_mem_eq(m->edge, ref->edge, 2 * m->ne * sizeof(int));
		total += n;
		/* every vertex circles with a phase of its own, by up to 0.2 from where it
		 * started and 0.01 a step; none before the new rule's first pass, at which
		 * every junction is as calm as the old rule left it */
		moved = step != 199 ? jostle(m, ref, phase, step, 0.05) : 0;
		vm_mesh_wrap(m);
		vm_mesh_wrap(ref);
	}
	ck_assert_int_gt(total, 50);
	free(phase);
	vm_t1_list_free(&lst);
	vm_mesh_free(m);
	vm_mesh_free(ref);
}
END_TEST

/* A pass's T1s as they come: after the T1 of e, the squared lengths of the junctions at
 * its ends (the only ones it changes) and the junction the pass was at (the largest e
 * so far: a T1 done with another, of a lower junction, comes after the other's) */
typedef struct t1_snap {
	const vm_mesh *m;
	int n, at, e[512], f[512];
	double len2[512];
} t1_snap;

static double len2_of(const vm_mesh *m, int e)
{
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * m->edge[2 * e], m->x + 2 * m->edge[2 * e + 1], d);
	return d[0] * d[0] + d[1] * d[1];
}

static void snap_t1_ends(void *data, int e, const vm_t1_cells *c)
{
	t1_snap *t = data;
	(void)c;
	t->at = e > t->at ? e : t->at;
	for (int q = 0; q < 2; q++) {
		int v = t->m->edge[2 * e + q];
		for (int s = 0; s < t->m->vdeg[v]; s++) {
			ck_assert_int_lt(t->n, 512);
			int f = t->m->vedge[VM_MAXDEG * v + s];
			t->e[t->n] = t->at;
			t->f[t->n] = f;
			t->len2[t->n++] = len2_of(t->m, f);
		}
	}
}

/* The listed pass counts every junction it reaches between threshold and turnover long
 * once, as a look made or a look skipped (by its calm or by its due), whichever of its
 * ways decides it (the calm's masks of a word, taken again after a T1 for the rest of the
 * word; the test in full): per pass, looks + skipped grow by the number of junctions that
 * long when the pass reached them, in index order (a junction at a T1's ends: as the
 * last T1 of a lower junction left it, else as before the pass). A jostled tissue whose
 * 240 junctions end within a word (the lanes past the last junction are padding), T1s
 * back and forth. Fails if a skipped look is counted twice or not at all, or counted by
 * a word's masks from before a T1 of the word that made the junction's calm say nothing
 * (tried: both fail). */
START_TEST(listed_pass_counts_each_junction_between_once)
{
	vm_mesh *m = lattice(10, 8, 1);
	ck_assert_int_eq(m->ne % 64 != 0, 1);
	vm_rng r;
	vm_rng_seed(&r, 7);
	vm_mesh_perturb(m, 0.15, &r);
	vm_t1_list lst = {.skin = 0.05};
	const double th = 0.25, to = 0.45, nl = 0.3;
	double moved = INFINITY, *phase = malloc(m->nv * sizeof(double));
	double *before = malloc(m->ne * sizeof(double));
	t1_snap *t = calloc(1, sizeof *t);
	t->m = m;
	for (int i = 0; i < m->nv; i++)
		phase[i] = 2 * M_PI * vm_rng_uniform(&r);
	long t1s = 0, t1_passes = 0;
	for (int step = 0; step < 300; step++) {
		long was = lst.looks + lst.skipped;
		for (int e = 0; e < m->ne; e++)
			before[e] = len2_of(m, e);
		t->n = 0;
		t->at = -1;
		int n = vm_t1_pass_listed(m, &lst, moved, th, nl, to, NULL, NULL, NULL, snap_t1_ends,
					  t);
		ck_assert_int_ge(n, 0);
		long between = 0;
		for (int e = 0; e < m->ne; e++) {
			double l2 = before[e];
			for (int k = 0; k < t->n; k++)
				if (t->f[k] == e && t->e[k] < e)
					l2 = t->len2[k];
			between += l2 >= th * th && l2 < to * to;
		}
		ck_assert_msg(lst.looks + lst.skipped - was == between,
			      "step %d: %ld looks and skips, %ld junctions between threshold and "
			      "turnover (%d T1s)", step, lst.looks + lst.skipped - was, between, n);
		t1s += n;
		t1_passes += n > 0;
		moved = jostle(m, NULL, phase, step, 0.05);
		vm_mesh_wrap(m);
	}
	/* passes with T1s and without, and most looks skipped */
	ck_assert_int_gt(t1s, 50);
	ck_assert_int_gt(t1_passes, 20);
	ck_assert_int_lt(t1_passes, 280);
	ck_assert_int_gt(lst.skipped, lst.looks);
	free(phase);
	free(before);
	free(t);
	vm_t1_list_free(&lst);
	vm_mesh_free(m);
}
END_TEST

/* squared distance from p to segment q1-q2 */
static double point_seg2(const double *p, const double *q1, const double *q2)
{
	double dx = q2[0] - q1[0], dy = q2[1] - q1[1], l2 = dx * dx + dy * dy;
	double t = l2 > 0 ? ((p[0] - q1[0]) * dx + (p[1] - q1[1]) * dy) / l2 : 0;
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	double ex = q1[0] + t * dx - p[0], ey = q1[1] + t * dy - p[1];
	return ex * ex + ey * ey;
}

/* squared distance between segments p1-p2 and q1-q2 (0 if they cross) */
static double seg_seg2(const double *p1, const double *p2, const double *q1, const double *q2)
{
	if (vm_orient(p1, p2, q1) * vm_orient(p1, p2, q2) < 0 &&
	    vm_orient(q1, q2, p1) * vm_orient(q1, q2, p2) < 0)
		return 0;
	double d = point_seg2(p1, q1, q2);
	d = fmin(d, point_seg2(p2, q1, q2));
	d = fmin(d, point_seg2(q1, p1, p2));
	return fmin(d, point_seg2(q2, p1, p2));
}

/* the position of vertex w seen from vertex v's unwrapped place at: at + (w - v) */
static void from(const vm_mesh *m, const double *at, int v, int w, double *out)
{
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * v, m->x + 2 * w, d);
	out[0] = at[0] + d[0];
	out[1] = at[1] + d[1];
}

/* The squared distance, measured exactly, between the nearest pair of junctions a
 * turn-over look of junction e compares: each junction at a against each at b, and the
 * junctions beyond a neighbour junction of either end against the other end's, those
 * beyond a neighbour longer than to counting as no nearer than what it has to shrink by
 * to be short; *beyond (if given) counts the pairs beyond a neighbour nearer than the
 * direct ones. 0 for a junction whose look its adjacency rules out (INFINITY gap). */
static double look_nearest2(const vm_mesh *m, int e, double to, long *beyond)
{
	int ab[2] = {m->edge[2 * e], m->edge[2 * e + 1]};
	double at[2][2] = {{0, 0}, {0, 0}}, nb[2][3][2];
	from(m, at[0], ab[0], ab[1], at[1]);
	int nv[2][3], nn[2] = {0, 0};
	for (int q = 0; q < 2; q++)
		for (int k = 0; k < m->vdeg[ab[q]]; k++) {
			int u = m->vnb[VM_MAXDEG * ab[q] + k];
			if (u == ab[1 - q])
				continue;
			nv[q][nn[q]] = u;
			from(m, at[q], ab[q], u, nb[q][nn[q]++]);
		}
	double best = INFINITY, best_direct = INFINITY;
	for (int i = 0; i < nn[0]; i++)
		for (int j = 0; j < nn[1]; j++)
			best_direct = fmin(best_direct, seg_seg2(at[0], nb[0][i], at[1], nb[1][j]));
	best = best_direct;
	for (int q = 0; q < 2; q++)
		for (int i = 0; i < nn[q]; i++) {
			int v = nv[q][i];
			double dx = nb[q][i][0] - at[q][0], dy = nb[q][i][1] - at[q][1];
			double len = hypot(dx, dy), sh = len < to ? 0 : (len - to) * (len - to);
			for (int k = 0; k < m->vdeg[v]; k++) {
				int w = m->vnb[VM_MAXDEG * v + k];
				if (w == ab[q])
					continue;
				double pw[2];
				from(m, nb[q][i], v, w, pw);
				for (int j = 0; j < nn[1 - q]; j++) {
					double d2 = seg_seg2(nb[q][i], pw, at[1 - q], nb[1 - q][j]);
					d2 = fmax(d2, sh);
					if (d2 < best_direct && beyond)
						(*beyond)++;
					best = fmin(best, d2);
				}
			}
		}
	return best;
}

/* The gap a turn-over look notes (how far a vertex must move before a look can find a
 * crossing; due - seen after a listed pass) is at most half the distance between the
 * pairs of junctions it compares, measured exactly (look_nearest2). Jostled lattices with
 * every neighbour short and some not. Fails if a look passes over pairs nearer than twice
 * the gap it notes (the box cut in may_have_turned skipping pairs whose boxes are nearer
 * than the gap so far). */
START_TEST(look_gap_is_no_more_than_half_the_nearest_pair)
{
	long checked = 0, beyond = 0;
	for (int round = 0; round < 6; round++) {
		vm_mesh *m = lattice(10, 10, 1);
		vm_rng r;
		vm_rng_seed(&r, 40 + round);
		vm_mesh_perturb(m, 0.1 + 0.05 * round, &r);
		double to = round % 2 ? 0.75 : 1.3;
		vm_t1_list lst = {.skin = 0.05, .no_cert = 1}; /* the looks themselves */
		vm_t1_pass_listed(m, &lst, INFINITY, 1e-6, 2e-6, to, NULL, NULL, NULL, NULL, NULL);
		ck_assert_int_eq(lst.ne, m->ne);
		for (int e = 0; e < m->ne; e++) {
			double gap = lst.due[e] - lst.seen[e];
			if (!(lst.seen[e] == lst.total) || !isfinite(gap))
				continue; /* no look, or its adjacency ruled one out */
			double best = look_nearest2(m, e, to, &beyond);
			ck_assert_msg(gap <= 0.5 * sqrt(best) + 1e-12, "round %d, junction %d: gap %g, "
				      "half the nearest pair %g", round, e, gap, 0.5 * sqrt(best));
			checked++;
		}
		vm_t1_list_free(&lst);
		vm_mesh_free(m);
	}
	ck_assert_msg(checked > 1000 && beyond > 20, "%ld looks checked, %ld pairs beyond a "
		      "neighbour nearer than the direct ones", checked, beyond);
}
END_TEST

/* What the listed pass skips on stays a bound through moves and T1s: after every pass,
 * a junction whose look is not due (due > total) has its nearest pair (look_nearest2,
 * with the adjacency as it is now) at least twice due - total away, so that no look
 * skipped until then can find a crossing. A jostled tissue whose vertices circle, with
 * T1s back and forth whose new junctions (0.6) are twice the threshold, so that a T1
 * moves its two vertices by more than most gaps. Fails if a T1 brings a look that reads
 * a moved vertex less far forward than the move (tried: bringing none forward fails at
 * step 181 of the first round). */
START_TEST(skipped_looks_stay_bounds_through_t1s)
{
	long checked = 0, t1s = 0;
	for (int round = 0; round < 2; round++) {
		vm_mesh *m = lattice(8, 8, 1);
		vm_rng r;
		vm_rng_seed(&r, 31 + round);
		vm_mesh_perturb(m, 0.15, &r);
		vm_t1_list lst = {.skin = 0.05, .no_cert = 1}; /* the looks themselves */
		double moved = INFINITY, th = 0.3, to = 1.0, nl = 0.6;
		double *phase = malloc(m->nv * sizeof(double));
		for (int i = 0; i < m->nv; i++)
			phase[i] = 2 * M_PI * vm_rng_uniform(&r);
		for (int step = 0; step < 300; step++) {
			t1s += vm_t1_pass_listed(m, &lst, moved, th, nl, to, NULL, NULL, NULL, NULL,
						 NULL);
			for (int e = 0; e < m->ne; e++) {
				double ahead = lst.due[e] - lst.total;
				if (!(ahead > 0) || !isfinite(ahead))
					continue;
				double half = 0.5 * sqrt(look_nearest2(m, e, to, NULL));
				ck_assert_msg(half >= ahead - 1e-12, "round %d, step %d, junction %d: "
					      "look due in %g, half the nearest pair %g", round, step,
					      e, ahead, half);
				checked++;
			}
			moved = jostle(m, NULL, phase, step, 0.05);
			vm_mesh_wrap(m);
		}
		free(phase);
		vm_t1_list_free(&lst);
		vm_mesh_free(m);
	}
	ck_assert_msg(t1s > 50 && checked > 5000, "%ld T1s, %ld skippable looks checked", t1s,
		      checked);
}
END_TEST

/* A cell the listed pass knows simple (cert[c] above its total: its vertices have moved
 * less than its margin since) is simple, and the looks it puts off change nothing: a
 * jostled tissue whose vertices circle (cells crossed before a pass at many steps), T1s
 * back and forth, threshold 0.1, new length 0.12, turnover 0.45. After every pass each
 * known cell is sound; one whose time was set in the pass, or whose list a T1 changed,
 * is known for no more than its margin now (vm_t1_cell_margin); a look put off by its
 * cells (seen NaN) is put off no later than either is known; and the pass gives the full
 * pass's T1s, to the bit (the full pass looks at every junction). Fails if a T1 left its
 * four cells' times as they were (tried: at step 41 a T1's cell, with no margin, is known
 * for 0.004 more), or did not bring the looks put off by them forward to their new times
 * (tried: at step 75 of the fourth round a junction is put off past its cell's time;
 * twelve rounds, since due_mark_t1 brings most of those looks forward anyway). */
START_TEST(cells_known_simple_stay_simple)
{
	long known = 0, crossed_steps = 0, t1s = 0, held = 0, fresh = 0;
	for (int round = 0; round < 12; round++) {
		vm_mesh *m = lattice(8, 8, 1), *ref;
		vm_rng r;
		vm_rng_seed(&r, 71 + round);
		vm_mesh_perturb(m, 0.2, &r);
		ck_assert_int_eq(vm_mesh_copy(&ref, m), VM_OK);
		vm_t1_list lst = {.skin = 0.05};
		double moved = INFINITY, th = 0.1, to = 0.45, nl = 0.12;
		double *phase = malloc(m->nv * sizeof(double));
		for (int i = 0; i < m->nv; i++)
			phase[i] = 2 * M_PI * vm_rng_uniform(&r);
		for (int step = 0; step < 300; step++) {
			int crossed = 0;
			for (int c = 0; c < ref->nc; c++)
				crossed += vm_cell_defect(ref, c, NULL, NULL, NULL) != VM_CELL_SOUND;
			crossed_steps += crossed > 0;
			/* the cells' lists and times before the pass */
			int *was_nv = malloc(m->nc * sizeof(int)), *was_v = malloc((size_t)m->nc * m->cstride * sizeof(int));
			double *was_cert = malloc(m->nc * sizeof(double));
			for (int c = 0; c < m->nc; c++) {
				was_nv[c] = m->cell_nv[c];
				memcpy(was_v + (size_t)m->cstride * c, vm_cell_verts(m, c), m->cell_nv[c] * sizeof(int));
				was_cert[c] = lst.cert ? lst.cert[c] : -INFINITY;
			}
			int n = vm_t1_pass_listed(m, &lst, moved, th, nl, to, NULL, NULL, NULL, NULL,
						  NULL);
			ck_assert_int_eq(vm_t1_pass(ref, th, nl, to, NULL, NULL, NULL, NULL, NULL), n);
			ck_assert_mem_eq(m->x, ref->x, 2 * (size_t)m->nv * sizeof(double));
			ck_assert_mem_eq(m->edge, ref->edge, 2 * (size_t)m->ne * sizeof(int));
			t1s += n;
			for (int c = 0; c < m->nc; c++) {
				if (!(lst.cert[c] > lst.total))
					continue;
				ck_assert_msg(vm_cell_defect(m, c, NULL, NULL, NULL) == VM_CELL_SOUND,
					      "round %d, step %d: cell %d known simple until %g (total "
					      "%g) is not", round, step, c, lst.cert[c], lst.total);
				known++;
				/* a time set in this pass, or a cell a T1 changed: its margin now */
				int changed = was_nv[c] != m->cell_nv[c] ||
					      memcmp(was_v + (size_t)m->cstride * c, vm_cell_verts(m, c),
						     m->cell_nv[c] * sizeof(int));
				if (changed || lst.cert[c] != was_cert[c]) {
					double d = vm_t1_cell_margin(m, c);
					ck_assert_msg(lst.cert[c] - lst.total <= d + 1e-12, "round %d, "
						      "step %d: cell %d%s known simple for %g more, its "
						      "margin %g", round, step, c, changed ? " (a T1's)" :
						      "", lst.cert[c] - lst.total, d);
					fresh++;
				}
			}
			/* a look put off by its cells: by no longer than either is known simple */
			for (int e = 0; e < m->ne; e++) {
				if (!(isnan(lst.seen[e]) && lst.due[e] > lst.total))
					continue;
				held++;
				int a = m->edge[2 * e], b = m->edge[2 * e + 1];
				for (int i = 0; i < VM_MAXDEG; i++)
					for (int j = 0; j < VM_MAXDEG; j++) {
						int c = m->vcell[VM_MAXDEG * a + i];
						if (c < 0 || c != m->vcell[VM_MAXDEG * b + j])
							continue;
						ck_assert_msg(lst.due[e] <= lst.cert[c], "round %d, step "
							      "%d: junction %d put off until %g, its cell %d "
							      "known simple until %g", round, step, e,
							      lst.due[e], c, lst.cert[c]);
					}
			}
			free(was_nv);
			free(was_v);
			free(was_cert);
			moved = jostle(m, ref, phase, step, 0.05);
			vm_mesh_wrap(m);
			vm_mesh_wrap(ref);
		}
		free(phase);
		vm_t1_list_free(&lst);
		vm_mesh_free(m);
		vm_mesh_free(ref);
	}
	ck_assert_msg(t1s > 50 && known > 5000 && fresh > 1000 && held > 5000 &&
		      crossed_steps > 30, "%ld T1s, %ld known cells checked (%ld set in their pass), "
		      "%ld looks put off by them, %ld steps with a crossed cell before the pass",
		      t1s, known, fresh, held, crossed_steps);
}
END_TEST

/* The walk vm_t1_due_mark replaced (commit 7426420's due_mark_t1), branch by branch:
 * the reference its packed slots and writes to a sink must equal, bit for bit. */
static void due_mark_walk(const vm_mesh *m, double *due, double total, double to, int e,
			  const vm_t1_cells *cc, const double old[2][2])
{
	const int t[4] = {m->edge[2 * e], m->edge[2 * e + 1], m->edge[2 * cc->e1 + 1],
			  m->edge[2 * cc->e2 + 1]};
	double moved = 0;
	for (int i = 0; i < 2; i++) {
		double d[2];
		vm_box_delta(&m->box, old[i], m->x + 2 * t[i], d);
		double l = sqrt(d[0] * d[0] + d[1] * d[1]);
		moved = l > moved ? l : moved;
	}
	for (int i = 0; i < 2; i++)
		for (int s = 0; s < 3; s++) {
			int u = m->vnb[VM_MAXDEG * t[i] + s];
			if (u == t[1 - i])
				continue;
			int four = u == t[2] || u == t[3];
			const int *un = m->vnb + VM_MAXDEG * u, *ue = m->vedge + VM_MAXDEG * u;
			for (int q = 0; q < VM_MAXDEG; q++) {
				int w = un[q];
				if (w < 0 || w == t[i])
					continue;
				if (!four)
					due[ue[q]] -= moved;
				const int *wn = m->vnb + VM_MAXDEG * w, *we = m->vedge + VM_MAXDEG * w;
				for (int z = 0; z < VM_MAXDEG; z++)
					if (wn[z] >= 0 && wn[z] != u)
						due[we[z]] -= moved;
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
			if (u == t[0] || u == t[1] || u == t[2] || u == t[3])
				continue;
			double l = NAN;
			const int *ue = m->vedge + VM_MAXDEG * u;
			for (int q = 0; q < VM_MAXDEG; q++) {
				int g = ue[q];
				if (g < 0 || due[g] == -INFINITY)
					continue;
				if (isnan(l)) {
					double d[2];
					vm_box_delta(&m->box, m->x + 2 * v, m->x + 2 * u, d);
					l = sqrt(d[0] * d[0] + d[1] * d[1]) - 1e-9;
				}
				if (!(l >= to + 2 * (due[g] - total)))
					due[g] = -INFINITY;
			}
		}
	}
}

/* The bookkeeping after a T1 leaves every due as the walk it replaced does, to the bit:
 * T1s at every junction that may have one, of a periodic tissue and of one with free
 * edges (vertices of degree 2, whose empty slots the walk passes over), jostled, with
 * dues that are due, ahead, behind, NaN, and on both sides of the rewired neighbour's
 * rule. Fails if the packed slots skip or add a slot, or a write the walk does not make
 * reaches a due. */
START_TEST(due_bookkeeping_is_the_walks)
{
	long brought = 0, made_due = 0, t1s = 0;
	for (int per = 0; per < 2; per++) {
		vm_mesh *m = lattice(8, 8, per);
		vm_rng r;
		vm_rng_seed(&r, 57 + per);
		vm_mesh_perturb(m, 0.15, &r);
		double *phase = malloc(m->nv * sizeof(double));
		/* a guard of 64 dues either side, which no write may reach */
		const int G = 64, n = m->ne + 2 * G;
		double *ours_g = malloc(n * sizeof(double)), *walk_g = malloc(n * sizeof(double));
		double *ours = ours_g + G, *walk = walk_g + G, *in = malloc(m->ne * sizeof(double));
		for (int f = 0; f < n; f++)
			ours_g[f] = walk_g[f] = 1.5;
		for (int i = 0; i < m->nv; i++)
			phase[i] = 2 * M_PI * vm_rng_uniform(&r);
		const double total = 3.25, to = 0.4;
		for (int round = 0; round < 6; round++) {
			for (int e = 0; e < m->ne; e++) {
				vm_t1_cells cc;
				if (vm_t1_blocked(m, e, &cc))
					continue;
				int a = m->edge[2 * e], b = m->edge[2 * e + 1];
				const double old[2][2] = {{m->x[2 * a], m->x[2 * a + 1]},
							  {m->x[2 * b], m->x[2 * b + 1]}};
				ck_assert_int_eq(vm_t1_apply(m, e, 0.3, &cc), VM_OK);
				for (int f = 0; f < m->ne; f++) {
					double u = vm_rng_uniform(&r);
					ours[f] = u < 0.1 ? -INFINITY : u < 0.15 ? NAN
						: total + 2 * (vm_rng_uniform(&r) - 0.5);
					walk[f] = in[f] = ours[f];
				}
				vm_t1_due_mark(m, ours, total, to, e, &cc, old);
				due_mark_walk(m, walk, total, to, e, &cc, old);
				ck_assert_msg(memcmp(ours_g, walk_g, n * sizeof(double)) == 0,
					      "periodic %d, round %d, T1 of junction %d: a due differs "
					      "from the walk's", per, round, e);
				for (int f = 0; f < m->ne; f++) { /* what the case exercised */
					brought += isfinite(walk[f]) && walk[f] != in[f];
					made_due += walk[f] == -INFINITY && in[f] != -INFINITY;
				}
				t1s++;
			}
			jostle(m, NULL, phase, round, 0.3);
			vm_mesh_wrap(m);
		}
		free(phase);
		free(ours_g);
		free(walk_g);
		free(in);
		vm_mesh_free(m);
	}
	ck_assert_msg(t1s > 500 && made_due > 0 && brought > 0, "%ld T1s, %ld made due, %ld "
		      "brought forward", t1s, made_due, brought);
}
END_TEST

/* the four vertices of each T1 of a pass (a, b, a1, b2), as the done hook sees them */
typedef struct t1_fours {
	const vm_mesh *m;
	int n, v[256][4];
} t1_fours;

static void note_four(void *data, int e, const vm_t1_cells *c)
{
	t1_fours *f = data;
	const vm_mesh *m = f->m;
	if (f->n == 256)
		return;
	int *t = f->v[f->n++];
	t[0] = m->edge[2 * e];
	t[1] = m->edge[2 * e + 1];
	t[2] = m->edge[2 * c->e1 + 1];
	t[3] = m->edge[2 * c->e2 + 1];
}

/* What a T1 leaves of the looks next to the vertices it rewired stays a bound whatever
 * the rewiring put beyond them: after every pass, each junction g at a neighbour u of one
 * of a T1's four vertices v (u not one of them, g not u-v), looked at in no later pass
 * than before (seen below the total) and not due, is ahead by no more than half of what
 * u-v has to shrink by to be shorter than turnover (before that no look compares what
 * lies beyond it): were the new junctions beyond v right against g's other end, its
 * skipped look would still find nothing. A jostled tissue (vertices circling slowly)
 * with T1s back and forth whose new junctions are little longer than the threshold, as
 * the study's, and a turnover above most of its junction lengths. Fails if the rewired
 * neighbour's rule keeps a look that is ahead by more (tried: keeping those ahead by up
 * to two thirds of the shrink fails at step 103 of the first round). */
START_TEST(rewired_neighbours_looks_stay_bounds_whatever_lies_beyond)
{
	long checked = 0, t1s = 0;
	for (int round = 0; round < 4; round++) {
		vm_mesh *m = lattice(8, 8, 1);
		vm_rng r;
		vm_rng_seed(&r, 51 + round);
		vm_mesh_perturb(m, 0.3, &r);
		vm_t1_list lst = {.skin = 0.05, .no_cert = 1}; /* the looks themselves */
		double moved = INFINITY, th = 0.1, to = 0.8, nl = 0.12;
		double *phase = malloc(m->nv * sizeof(double));
		for (int i = 0; i < m->nv; i++)
			phase[i] = 2 * M_PI * vm_rng_uniform(&r);
		t1_fours *f = malloc(sizeof *f);
		f->m = m;
		for (int step = 0; step < 300; step++) {
			f->n = 0;
			t1s += vm_t1_pass_listed(m, &lst, moved, th, nl, to, NULL, NULL, NULL,
						 note_four, f);
			ck_assert_int_lt(f->n, 256);
			for (int k = 0; k < f->n; k++)
				for (int i = 0; i < 4; i++) {
					int v = f->v[k][i];
					for (int s = 0; s < m->vdeg[v]; s++) {
						int u = m->vnb[VM_MAXDEG * v + s], four = 0;
						for (int j = 0; j < 4; j++)
							four |= u == f->v[k][j];
						if (four)
							continue;
						double d[2];
						vm_box_delta(&m->box, m->x + 2 * v, m->x + 2 * u, d);
						double shrink = hypot(d[0], d[1]) - to;
						for (int q = 0; q < m->vdeg[u]; q++) {
							int g = m->vedge[VM_MAXDEG * u + q];
							double ahead = lst.due[g] - lst.total;
							if (m->vnb[VM_MAXDEG * u + q] == v ||
							    !(lst.seen[g] < lst.total) || !(ahead > 0) ||
							    !isfinite(ahead))
								continue;
							ck_assert_msg(0.5 * shrink >= ahead - 1e-12,
								      "round %d, step %d, junction %d next "
								      "to rewired vertex %d: look due in "
								      "%g, half the shrink %g", round,
								      step, g, v, ahead, 0.5 * shrink);
							checked++;
						}
					}
				}
			moved = jostle(m, NULL, phase, step, 0.02);
			vm_mesh_wrap(m);
		}
		free(f);
		free(phase);
		vm_t1_list_free(&lst);
		vm_mesh_free(m);
	}
	ck_assert_msg(t1s > 50 && checked > 50, "%ld T1s, %ld kept looks checked", t1s, checked);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("mesh");
	TCase *tc = tcase_create("mesh");
	tcase_add_test(tc, unit_hexagon);
	tcase_add_test(tc, periodic_invariants);
	tcase_add_test(tc, open_invariants);
	tcase_add_test(tc, perturb_seeded);
	tcase_add_test(tc, rectangle_q);
	tcase_add_test(tc, cell_across_boundary);
	tcase_add_test(tc, t1_invariants);
	tcase_add_test(tc, t1_pass_across_boundaries);
	tcase_add_test(tc, t1_twice_restores);
	tcase_add_test(tc, t1_blocked_on_fixed);
	tcase_add_test(tc, unwrapped_centres_survive_t1s);
	tcase_add_test(tc, listed_pass_follows_its_t1s_as_the_full_pass);
	tcase_add_test(tc, listed_pass_measures_what_may_have_moved);
	tcase_add_test(tc, listed_pass_counts_each_junction_between_once);
	tcase_add_test(tc, look_gap_is_no_more_than_half_the_nearest_pair);
	tcase_add_test(tc, skipped_looks_stay_bounds_through_t1s);
	tcase_add_test(tc, cells_known_simple_stay_simple);
	tcase_add_test(tc, due_bookkeeping_is_the_walks);
	tcase_add_test(tc, rewired_neighbours_looks_stay_bounds_whatever_lies_beyond);
	tcase_add_test(tc, junction_cells_count);
	tcase_add_test(tc, cell_find_looks_within_the_cell);
	suite_add_tcase(s, tc);
	return th_main(s);
}
