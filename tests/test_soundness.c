/* The soundness rule (tissue/soundness.c): each part finds its own defect and names the
 * cell, vertex or junction, asks nothing of the parts not asked for, and every caller
 * that judges a mesh (a state read in, a checkpoint read back, the watchdog, the starting
 * mesh's tiling) reaches the same verdict on it, down to the last bit of a cell's area. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"
#include "tissue/tissue.h"
#include "vmflow/lattice.h"

static vm_mesh *lattice(int nx, int ny, int pery)
{
	vm_mesh *m;
	char err[256];
	vm_lattice_spec s = {nx, ny, 1.0, pery};
	ck_assert_msg(vm_lattice_hex(&m, &s, err, sizeof err) == VM_OK, "%s", err);
	return m;
}

/* one cell of n vertices at xy, in a box no cell reaches across */
static vm_mesh *one_cell(const double *xy, int n)
{
	vm_mesh *m;
	char err[256];
	ck_assert_int_eq(vm_mesh_alloc(&m, n, 1, n), VM_OK);
	m->box = (vm_box){10, 10, 0, 0};
	m->cell_nv[0] = n;
	for (int k = 0; k < n; k++)
		vm_cell_verts(m, 0)[k] = k;
	memcpy(m->x, xy, 2 * n * sizeof(double));
	ck_assert_msg(vm_mesh_build_adjacency(m, err, sizeof err) == VM_OK, "%s", err);
	return m;
}

#define ALL (VM_SOUND_CHECKPOINT | VM_SOUND_START | VM_SOUND_WATCH)

/* m fails the parts what, at part, with why starting with want */
static void fails(const vm_mesh *m, unsigned what, int part, const char *want,
		  vm_sound_report *rep)
{
	ck_assert_int_eq(vm_mesh_sound(m, what, vm_mesh_total_area(m, m->x), 1e-6, rep), VM_EMESH);
	ck_assert_msg(rep->part == part, "part %d, expected %d: %s", rep->part, part, rep->why);
	ck_assert_msg(!strncmp(rep->why, want, strlen(want)), "'%s', expected '%s...'", rep->why,
		      want);
}

static void passes(const vm_mesh *m, unsigned what)
{
	vm_sound_report rep;
	ck_assert_msg(vm_mesh_sound(m, what, vm_mesh_total_area(m, m->x), 1e-6, &rep) == VM_OK,
		      "%s", rep.why);
	ck_assert_int_eq(rep.part, 0);
	ck_assert_int_eq(rep.cell, -1);
}

START_TEST(a_lattice_is_sound)
{
	vm_mesh *m = lattice(6, 4, 1);
	passes(m, ALL);
	vm_sound_report rep;
	vm_mesh_sound(m, VM_SOUND_START, 0, 0, &rep);
	ck_assert_double_eq_tol(rep.total, 24, 1e-12); /* 24 cells of area 1 */
	vm_mesh_free(m);
}
END_TEST

/* the counts and indices of a mesh from bytes (a checkpoint's) */
START_TEST(indices_name_the_index)
{
	vm_mesh *s = lattice(6, 4, 1), *m;
	vm_sound_report rep;
	char want[128];

	vm_mesh_copy(&m, s);
	vm_cell_verts(m, 2)[1] = m->nv + 4;
	snprintf(want, sizeof want, "cell 2 lists vertex %d (the mesh has %d)", m->nv + 4, m->nv);
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, want, &rep);
	ck_assert_int_eq(rep.cell, 2);
	ck_assert_int_eq(rep.vertex, m->nv + 4);
	/* the topology reads the same lists, and checks them by the same rule */
	fails(m, VM_SOUND_TOPOLOGY, VM_SOUND_TOPOLOGY, want, &rep);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s);
	m->cell_nv[1] = 2;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "cell 1: 2 vertices (expected 3 to", &rep);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s);
	m->cell_type[5] = VM_MAX_TYPES;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "cell 5: type 8", &rep);
	ck_assert_int_eq(rep.cell, 5);
	passes(m, VM_SOUND_START | VM_SOUND_WATCH); /* a type is the indices' part alone */
	vm_mesh_free(m);

	vm_mesh_copy(&m, s);
	m->edge[2 * 7 + 1] = -1;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "junction 7 joins vertices", &rep);
	ck_assert_int_eq(rep.junction, 7);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s);
	m->vdeg[3] = VM_MAXDEG + 1;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "vertex 3: fixed flag 0", &rep);
	ck_assert_int_eq(rep.vertex, 3);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s); /* a vertex's slot names another vertex's junction */
	m->vedge[VM_MAXDEG * 4] = m->vedge[VM_MAXDEG * 9];
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "the adjacency of vertex 4 does not match",
	      &rep);
	ck_assert_int_eq(rep.vertex, 4);
	vm_mesh_free(m);

	/* a slot past a vertex's degree that names a junction (a checkpoint's bytes): the T1
	 * pass would walk it as a junction of the vertex */
	vm_mesh *bare = lattice(6, 4, 0);
	int two = -1;
	for (int i = 0; i < bare->nv && two < 0; i++)
		two = bare->vdeg[i] < VM_MAXDEG ? i : -1;
	ck_assert_int_ge(two, 0);
	passes(bare, ALL);
	vm_mesh_copy(&m, bare);
	m->vnb[VM_MAXDEG * two + VM_MAXDEG - 1] = m->vnb[VM_MAXDEG * two];
	m->vedge[VM_MAXDEG * two + VM_MAXDEG - 1] = m->vedge[VM_MAXDEG * two];
	snprintf(want, sizeof want, "the adjacency of vertex %d does not match", two);
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, want, &rep);
	ck_assert_int_eq(rep.vertex, two);
	vm_mesh_free(m);
	vm_mesh_free(bare);

	vm_mesh_copy(&m, s);
	m->box.periodic_x = 2;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_INDICES, "box 6", &rep);
	vm_mesh_free(m);
	vm_mesh_free(s);
}
END_TEST

START_TEST(values_name_the_vertex)
{
	vm_mesh *s = lattice(6, 4, 1), *m;
	vm_sound_report rep;
	vm_mesh_copy(&m, s);
	m->f[2 * 5 + 1] = INFINITY;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_MOTION, "vertex 5 has a non-finite force", &rep);
	ck_assert_int_eq(rep.vertex, 5);
	passes(m, VM_SOUND_START | VM_SOUND_WATCH); /* a force is the checkpoint's to check */
	m->f[2 * 5 + 1] = 0;
	m->v[2 * 6] = NAN;
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_MOTION, "vertex 6 has a non-finite velocity", &rep);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s);
	m->x[2 * 7] = NAN;
	fails(m, VM_SOUND_WATCH, VM_SOUND_FINITE, "vertex 7 has a non-finite coordinate", &rep);
	fails(m, VM_SOUND_START, VM_SOUND_FINITE, "vertex 7 has a non-finite coordinate", &rep);
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_FINITE, "vertex 7 has a non-finite coordinate",
	      &rep);
	ck_assert_int_eq(rep.vertex, 7);
	passes(m, VM_SOUND_INDICES | VM_SOUND_TOPOLOGY);
	vm_mesh_free(m);
	vm_mesh_free(s);
}
END_TEST

START_TEST(topology_names_the_cell)
{
	vm_mesh *s = lattice(6, 4, 1), *m;
	vm_sound_report rep;
	char want[128];

	vm_mesh_copy(&m, s); /* a vertex twice */
	int *cv = vm_cell_verts(m, 3);
	cv[2] = cv[0];
	snprintf(want, sizeof want, "cell 3: vertex %d repeated", cv[0]);
	fails(m, VM_SOUND_START, VM_SOUND_TOPOLOGY, want, &rep);
	ck_assert_int_eq(rep.cell, 3);
	vm_mesh_free(m);

	vm_mesh_copy(&m, s); /* two vertices of a cell swapped: a side that is no junction */
	cv = vm_cell_verts(m, 3);
	int t = cv[1];
	cv[1] = cv[2];
	cv[2] = t;
	fails(m, VM_SOUND_START, VM_SOUND_TOPOLOGY, "cell 3: ", &rep);
	ck_assert_ptr_nonnull(strstr(rep.why, "is not a junction"));
	vm_mesh_free(m);

	vm_mesh_copy(&m, s); /* a vertex forgets a cell */
	int v = vm_cell_verts(m, 8)[0];
	for (int k = 0; k < VM_MAXDEG; k++)
		if (m->vcell[VM_MAXDEG * v + k] == 8)
			m->vcell[VM_MAXDEG * v + k] = -1;
	snprintf(want, sizeof want, "vertex %d does not list its cell 8", v);
	fails(m, VM_SOUND_START, VM_SOUND_TOPOLOGY, want, &rep);
	ck_assert_int_eq(rep.vertex, v);
	passes(m, VM_SOUND_WATCH); /* the watchdog trusts the topology of a running mesh */
	vm_mesh_free(m);
	vm_mesh_free(s);
}
END_TEST

START_TEST(geometry_names_the_cell)
{
	vm_mesh *m = lattice(6, 4, 1);
	vm_sound_report rep;
	char want[128], msg[1024];
	/* cell 4 listed clockwise: its sides are still junctions, its area is -1 */
	int *cv = vm_cell_verts(m, 4), n = m->cell_nv[4];
	for (int k = 1; k < n - k; k++) {
		int t = cv[k];
		cv[k] = cv[n - k];
		cv[n - k] = t;
	}
	snprintf(want, sizeof want, "cell 4 (vertex %d) has signed area -1: clockwise or inverted",
		 cv[0]);
	fails(m, VM_SOUND_START, VM_SOUND_AREA, want, &rep);
	ck_assert_int_eq(rep.cell, 4);
	ck_assert_int_eq(rep.vertex, cv[0]);
	ck_assert_double_eq_tol(rep.area, -1, 1e-12);
	fails(m, VM_SOUND_CHECKPOINT, VM_SOUND_AREA, want, &rep);
	fails(m, VM_SOUND_WATCH, VM_SOUND_AREA, want, &rep);
	/* the watchdog says it in the same words, as a defect that stops a run */
	ck_assert_int_eq(vm_watchdog_check(m, 24, 1, 0.01, 0.3, msg, sizeof msg), 1);
	ck_assert_str_eq(msg, rep.why);
	passes(m, VM_SOUND_INDICES | VM_SOUND_TOPOLOGY);
	vm_mesh_free(m);

	/* a folded pentagon of positive area: its junctions 0-1 and 2-3 cross */
	double fold[] = {0, 0, 3, 0, 3, 3, 2, -1, 0, 3};
	m = one_cell(fold, 5);
	passes(m, VM_SOUND_CHECKPOINT | VM_SOUND_START); /* a run on on_defect: warn writes it */
	fails(m, VM_SOUND_WATCH, VM_SOUND_SIMPLE, "cell 0 is self-intersecting: its junctions "
	      "0-1 and 2-3 cross", &rep);
	ck_assert_int_eq(rep.cell, 0);
	ck_assert_int_eq(rep.ki, 0);
	ck_assert_int_eq(rep.kj, 2);
	ck_assert_double_eq_tol(rep.area, 3, 1e-12);
	int ki, kj;
	ck_assert_int_eq(vm_cell_defect(m, 0, NULL, &ki, &kj), VM_CELL_CROSSED);
	ck_assert_int_eq(ki, rep.ki);
	ck_assert_int_eq(kj, rep.kj);
	/* the watchdog's words begin with the rule's, and it is the warnable kind */
	ck_assert_int_eq(vm_watchdog_check(m, 3, 1e-6, 0.01, 0.3, msg, sizeof msg), 2);
	ck_assert_msg(!strncmp(msg, rep.why, strlen(rep.why)), "%s", msg);
	vm_mesh_free(m);
}
END_TEST

START_TEST(totals_and_tilings)
{
	vm_mesh *m = lattice(6, 4, 1);
	vm_sound_report rep;
	ck_assert_int_eq(vm_mesh_sound(m, VM_SOUND_WATCH, 24 * 1.001, 1e-6, &rep), VM_EMESH);
	ck_assert_int_eq(rep.part, VM_SOUND_TOTAL);
	ck_assert_ptr_nonnull(strstr(rep.why, "the total area changed from 24.024 to 24 "));
	ck_assert_double_eq_tol(rep.total, 24, 1e-12);
	ck_assert_int_eq(vm_mesh_sound(m, VM_SOUND_WATCH, 24 * 1.001, 1e-2, &rep), VM_OK);

	vm_mesh_free(m);

	/* a box too long for its areas to be sums: the one cell in it is sound */
	double sq[] = {0, 0, 1, 0, 1, 1, 0, 1};
	m = one_cell(sq, 4);
	m->box.lx = 2e9;
	fails(m, VM_SOUND_START, VM_SOUND_TILING, "the box is 2e+09 x 10; expected lengths in (0, "
	      "1e+09]", &rep);
	passes(m, VM_SOUND_CHECKPOINT | VM_SOUND_WATCH);
	vm_mesh_free(m);

	/* a channel with one fixed vertex: the open edges are no walls */
	m = lattice(8, 5, 0);
	passes(m, ALL); /* periodic in x, open in y, nothing fixed: a free strip */
	m->fixed[0] = 1;
	fails(m, VM_SOUND_START, VM_SOUND_TILING, "junction ", &rep);
	ck_assert_ptr_nonnull(strstr(rep.why, "belongs to 1 cell: only junctions along a wall "
					       "(both ends fixed) may have one cell"));
	ck_assert_int_eq(vm_junction_cells(m, rep.junction), 1);
	passes(m, VM_SOUND_CHECKPOINT | VM_SOUND_WATCH);
	vm_mesh_free(m);
}
END_TEST

/* Triangles a hair from straight, where the two shoelace sums the core holds
 * (vm_cell_geometry's, from the junctions' deltas, and the one on the cell unwrapped from
 * its first vertex) round to areas of opposite sign: a rule with two areas passes such a
 * cell in one place and refuses it in another (a state that loads, then fails its
 * watchdog look; a checkpoint the watchdog would have refused). One area, one verdict. */
START_TEST(one_area_one_verdict)
{
	double tri[][6] = {
		{0.9239697889070817, 0.39843666665183225, 0.81476689633669652,
		 0.68421852527382709, 0.82448900809388748, 0.65877594676419649},
		{0.016300571624329581, 0.24288677062973696, 0.13723157678601872,
		 0.80417675422699042, 0.035247931375644033, 0.3308291740671947},
		{0.11911128094378452, 0.58963670841866955, 0.57863484722498559,
		 0.52989921929775696, 0.39254859940381331, 0.55409019886977351},
		{0, 0, 1, 0, 0.5, 0.5}, /* a plain one, sound everywhere */
	};
	int nsound = 0;
	for (unsigned t = 0; t < sizeof tri / sizeof tri[0]; t++) {
		vm_mesh *m = one_cell(tri[t], 3);
		char err[512], msg[1024];
		vm_sound_report rep;
		double area;
		int cell = vm_cell_defect(m, 0, &area, NULL, NULL) == VM_CELL_SOUND;
		int loads = vm_mesh_validate(m, err, sizeof err) == VM_OK;
		int starts = vm_mesh_sound(m, VM_SOUND_START, 0, 0, &rep) == VM_OK;
		int resumes = vm_mesh_sound(m, VM_SOUND_CHECKPOINT, 0, 0, &rep) == VM_OK;
		int watched = vm_watchdog_check(m, area, 1, 0.01, 0.3, msg, sizeof msg) == 0;
		ck_assert_msg(loads == cell && starts == cell && resumes == cell && watched == cell,
			      "triangle %u (area %g): cell %d, state %d, start %d, checkpoint %d, "
			      "watchdog %d", t, area, cell, loads, starts, resumes, watched);
		if (vm_mesh_sound(m, VM_SOUND_WATCH, area, 1, &rep) == VM_OK)
			ck_assert(rep.total == area); /* the sum of the same areas, bit for bit */
		else
			ck_assert(rep.area == area && rep.part == VM_SOUND_AREA);
		nsound += cell;
		vm_mesh_free(m);
	}
	ck_assert_int_eq(nsound >= 1, 1);

	/* a jostled tissue: every total is the sum of the cells' own areas, so a run's first
	 * look finds its area unchanged to the last bit (tol 0) */
	vm_mesh *m = lattice(12, 10, 1);
	vm_rng r;
	vm_rng_seed(&r, 7); /* on x86-64, vm_mesh_total_area differs here in its last bit */
	vm_mesh_perturb(m, 0.2, &r);
	double sum = 0;
	for (int c = 0; c < m->nc; c++) {
		double a;
		vm_cell_defect(m, c, &a, NULL, NULL);
		sum += a;
	}
	vm_sound_report rep;
	ck_assert_int_eq(vm_mesh_sound(m, VM_SOUND_START, 0, 0, &rep), VM_OK);
	ck_assert(rep.total == sum);
	ck_assert(vm_mesh_sound_area(m) == sum); /* the watchdog's area0 */
	ck_assert_int_eq(vm_mesh_sound(m, VM_SOUND_WATCH, vm_mesh_sound_area(m), 0, &rep), VM_OK);
	ck_assert(rep.total == sum);
	ck_assert_double_eq_tol(sum, m->box.lx * m->box.ly, 1e-9 * sum);
	vm_mesh_free(m);
}
END_TEST

/* The T1 pass's quick look at a cell (vm_t1_cell_quick_sound, star-shaped from the mean
 * of its vertices) calls a cell sound only where vm_cell_defect does: random polygons of
 * 4 to 9 vertices, simple, bent in, crossed, wound twice and inverted, some across a
 * periodic edge (fails if the look lets a crossed or inverted cell through, as one that
 * dropped its winding or its turn test would). It passes most cells that are bent in without asking
 * vm_cell_defect, which is what it is for. */
START_TEST(quick_look_never_passes_an_unsound_cell)
{
	vm_rng r;
	vm_rng_seed(&r, 26);
	int quick = 0, sound = 0, bent = 0, bent_quick = 0, unsound = 0;
	for (int t = 0; t < 40000; t++) {
		int n = 4 + t % 6;
		double xy[2 * 9], cx = t % 2 ? 5 : 0.3, cy = t % 3 ? 5 : 9.8;
		double jitter = (t % 4) * 0.6; /* of the angles, in sectors: 0 keeps them in order */
		int wind = n % 2 && t % 11 == 0 ? 2 : 1; /* a star of n / 2: wound twice */
		for (int k = 0; k < n; k++) {
			double th = 2 * M_PI * (wind * k + jitter * (vm_rng_uniform(&r) - 0.5)) / n;
			double rad = 0.02 + (t % 5 == 0 ? 1.5 : 1.0) * vm_rng_uniform(&r);
			xy[2 * k] = cx + rad * cos(th);
			xy[2 * k + 1] = cy + rad * sin(th);
		}
		if (t % 7 == 0) /* the other way round: inverted */
			for (int k = 0; k < n / 2; k++)
				for (int q = 0; q < 2; q++) {
					double tmp = xy[2 * k + q];
					xy[2 * k + q] = xy[2 * (n - 1 - k) + q];
					xy[2 * (n - 1 - k) + q] = tmp;
				}
		vm_mesh *m = one_cell(xy, n);
		if (cx < 1 || cy > 9) { /* across the edges of a periodic box, wrapped */
			m->box = (vm_box){10, 10, 1, 1};
			vm_mesh_wrap(m);
		}
		int q = vm_t1_cell_quick_sound(m, 0);
		int ok = vm_cell_defect(m, 0, NULL, NULL, NULL) == VM_CELL_SOUND;
		ck_assert_msg(!q || ok, "polygon %d (%d vertices): the quick look passes a cell "
			      "vm_cell_defect finds unsound", t, n);
		/* bent in: a corner turning right */
		int right = 0;
		for (int k = 0; k < n; k++) {
			const double *a = xy + 2 * k, *b = xy + 2 * ((k + 1) % n), *c = xy + 2 * ((k + 2) % n);
			right |= vm_orient(a, b, c) < 0;
		}
		quick += q;
		sound += ok;
		unsound += !ok;
		bent += ok && right;
		bent_quick += q && right;
	}
	ck_assert_msg(unsound > 5000 && bent > 5000, "%d unsound, %d bent in: the polygons do "
		      "not test the look", unsound, bent);
	ck_assert_msg(2 * bent_quick > bent && 2 * quick > sound, "the quick look passes %d of "
		      "%d sound cells, %d of the %d bent in", quick, sound, bent_quick, bent);
}
END_TEST

/* The quick look's reach: it speaks only of cells within 2 of the mean of their vertices
 * p (where its cross products are off by a few 1e-14 at most), on each side of p in each
 * coordinate. A convex pentagon with a tip at x = X (p at X / 5: the tip 0.8 X from it),
 * turned to point along +x, +y, -x and -y, is passed with its tip 1.92 from p and not at
 * 2.08, though sound at both (fails if the test on the lowest or the highest vertex, of
 * either coordinate, is the wrong way round or missing). */
START_TEST(quick_look_keeps_to_cells_within_two_of_their_centre)
{
	for (int turn = 0; turn < 4; turn++)
		for (int far = 0; far < 2; far++) {
			double X = far ? 2.6 : 2.4, c = cos(turn * M_PI / 2), s = sin(turn * M_PI / 2);
			const double base[10] = {-0.5, -0.5, 0.5, -0.5, X, 0, 0.5, 0.5, -0.5, 0.5};
			double xy[10];
			for (int k = 0; k < 5; k++) {
				xy[2 * k] = 5 + c * base[2 * k] - s * base[2 * k + 1];
				xy[2 * k + 1] = 5 + s * base[2 * k] + c * base[2 * k + 1];
			}
			vm_mesh *m = one_cell(xy, 5);
			ck_assert_int_eq(vm_cell_defect(m, 0, NULL, NULL, NULL), VM_CELL_SOUND);
			ck_assert_msg(vm_t1_cell_quick_sound(m, 0) == !far, "tip %g from p, turned %d "
				      "quarters: the quick look says %d", 0.8 * X, turn,
				      vm_t1_cell_quick_sound(m, 0));
			vm_mesh_free(m);
		}
}
END_TEST

/* The margin the listed T1 pass knows a cell simple by (vm_t1_cell_margin): every vertex
 * of the cell moved by that much, in any direction, and the whole cell carried along,
 * leaves it a simple polygon of positive area. Random star-shaped polygons of 4 to 9
 * vertices, some with a junction of 0.01 (the study's threshold), some across a periodic
 * edge; each moved ten ways: at random, and against the junction whose cross product
 * about the centre is the least (each of its ends moved to shrink it the most), the
 * others at random. The margin is found exactly where the quick look passes the cell,
 * and is not too much to mean something: it stays below half a short junction's length,
 * the move that turns that junction over (its ends moved towards each other by 0.6 of
 * it leave the cell crossed where both its corners are convex). Fails if the margin were
 * half as much again (tried: a polygon of the first ten moved by 1.5 times it is crossed),
 * or left out the junctions' distances from the centre (tried: cr / cap is 0.05 with a
 * junction of 0.01). */
START_TEST(cell_margin_is_a_move_the_cell_survives)
{
	vm_rng r;
	vm_rng_seed(&r, 61);
	int known = 0, moved = 0, short_known = 0, swapped = 0;
	for (int t = 0; t < 6000; t++) {
		int n = 4 + t % 6, has_short = t % 3 == 0;
		double xy[2 * 9], cx = t % 2 ? 5 : 0.3, cy = t % 5 ? 5 : 9.8;
		for (int k = 0; k < n; k++) {
			double th = 2 * M_PI * (k + 0.6 * (vm_rng_uniform(&r) - 0.5)) / n;
			double rad = 0.2 + 0.8 * vm_rng_uniform(&r);
			xy[2 * k] = cx + rad * cos(th);
			xy[2 * k + 1] = cy + rad * sin(th);
		}
		if (has_short) { /* vertex 1 at 0.01 from vertex 0, on a line through it */
			double dx = xy[2] - xy[0], dy = xy[3] - xy[1], l = hypot(dx, dy);
			xy[2] = xy[0] + 0.01 * dx / l;
			xy[3] = xy[1] + 0.01 * dy / l;
		}
		vm_mesh *m = one_cell(xy, n);
		if (cx < 1 || cy > 9) {
			m->box = (vm_box){10, 10, 1, 1};
			vm_mesh_wrap(m);
		}
		double d = vm_t1_cell_margin(m, 0);
		ck_assert_msg((d >= 0) == vm_t1_cell_quick_sound(m, 0), "polygon %d: margin %g, "
			      "quick look %d", t, d, vm_t1_cell_quick_sound(m, 0));
		if (!(d > 0)) {
			vm_mesh_free(m);
			continue;
		}
		known++;
		/* the cell unwrapped about vertex 0, and its centre */
		double u[2 * 9], p[2] = {0, 0};
		for (int k = 0; k < n; k++) {
			double dk[2];
			vm_box_delta(&m->box, m->x, m->x + 2 * k, dk);
			u[2 * k] = m->x[0] + dk[0];
			u[2 * k + 1] = m->x[1] + dk[1];
			p[0] += u[2 * k] / n;
			p[1] += u[2 * k + 1] / n;
		}
		if (has_short) {
			short_known++;
			ck_assert_msg(d < 0.005, "polygon %d: margin %g with a junction of 0.01", t, d);
		}
		/* the junction of least cross product about p: k0 -> k0 + 1 */
		int k0 = 0;
		double least = INFINITY;
		for (int k = 0; k < n; k++) {
			const double *a = u + 2 * k, *b = u + 2 * ((k + 1) % n);
			double cr = (a[0] - p[0]) * (b[1] - p[1]) - (a[1] - p[1]) * (b[0] - p[0]);
			if (cr < least) {
				least = cr;
				k0 = k;
			}
		}
		for (int way = 0; way < 10; way++) {
			vm_mesh *w;
			ck_assert_int_eq(vm_mesh_copy(&w, m), VM_OK);
			double tx = 0.3 * (vm_rng_uniform(&r) - 0.5), ty = 0.3 * (vm_rng_uniform(&r) - 0.5);
			for (int k = 0; k < n; k++) {
				double a = 2 * M_PI * vm_rng_uniform(&r), mx = cos(a), my = sin(a);
				int k1 = (k0 + 1) % n;
				if (way >= 5 && (k == k0 || k == k1)) {
					/* s = u_k0 - p, t = u_k1 - p: s moved by -d (t_y, -t_x) / |t|, t by
					 * -d (-s_y, s_x) / |s|: the cross product shrinks by d (|s| + |t|) */
					const double *o = u + 2 * (k == k0 ? k1 : k0);
					double ox = o[0] - p[0], oy = o[1] - p[1], ol = hypot(ox, oy);
					mx = k == k0 ? -oy / ol : oy / ol;
					my = k == k0 ? ox / ol : -ox / ol;
				}
				w->x[2 * k] += d * mx + tx;
				w->x[2 * k + 1] += d * my + ty;
			}
			vm_mesh_wrap(w);
			ck_assert_msg(vm_cell_defect(w, 0, NULL, NULL, NULL) == VM_CELL_SOUND,
				      "polygon %d (%d vertices%s), margin %g, moved the %s way: "
				      "not simple", t, n, has_short ? ", a short junction" : "", d,
				      way >= 5 ? "worst" : "random");
			moved++;
			vm_mesh_free(w);
		}
		const double *vp = u + 2 * (n - 1), *v2 = u + 4;
		if (has_short && vm_orient(vp, u, u + 2) > 0 && vm_orient(u, u + 2, v2) > 0) {
			/* the short junction's ends towards each other, 0.6 of it: at two convex
			 * corners its neighbours then cross */
			swapped++;
			vm_mesh *w;
			ck_assert_int_eq(vm_mesh_copy(&w, m), VM_OK);
			double dx = u[2] - u[0], dy = u[3] - u[1];
			w->x[0] += 0.6 * dx;
			w->x[1] += 0.6 * dy;
			w->x[2] -= 0.6 * dx;
			w->x[3] -= 0.6 * dy;
			vm_mesh_wrap(w);
			ck_assert_int_ne(vm_cell_defect(w, 0, NULL, NULL, NULL), VM_CELL_SOUND);
			vm_mesh_free(w);
		}
		vm_mesh_free(m);
	}
	ck_assert_msg(known > 3000 && short_known > 800 && swapped > 400, "%d cells with a "
		      "margin, %d of them with a short junction (%d at two convex corners)", known,
		      short_known, swapped);
	ck_assert_int_eq(moved, 10 * known);
}
END_TEST

/* A cell whose walk by the shortest offsets from vertex to vertex does not close has no
 * margin: in a periodic box under twice a junction's length that junction's offset runs
 * the other way round, and the walk the quick look reads is not the polygon turned_over
 * compares junction by junction. A triangle with a junction of 1.6 in a box 3 wide, both
 * ways round: no margin, though the quick look passes one of them; the same triangle in a
 * box 10 wide has its margin. Fails without the walk's closing test (tried: the reversed
 * triangle gets a margin). */
START_TEST(cell_margin_needs_a_closed_walk)
{
	const double ccw[6] = {0.2, 5, 1.8, 5, 1.0, 6}, cw[6] = {1.0, 6, 1.8, 5, 0.2, 5};
	int quick = 0;
	for (int k = 0; k < 2; k++) {
		vm_mesh *m = one_cell(k ? cw : ccw, 3);
		m->box = (vm_box){3, 10, 1, 0};
		vm_mesh_wrap(m);
		ck_assert_msg(vm_t1_cell_margin(m, 0) == -1, "%s: margin %g in a box 3 wide",
			      k ? "clockwise" : "counter-clockwise", vm_t1_cell_margin(m, 0));
		quick += vm_t1_cell_quick_sound(m, 0);
		vm_mesh_free(m);
	}
	ck_assert_int_eq(quick, 1);
	vm_mesh *m = one_cell(ccw, 3);
	m->box = (vm_box){10, 10, 1, 0};
	vm_mesh_wrap(m);
	ck_assert_double_gt(vm_t1_cell_margin(m, 0), 0.05);
	vm_mesh_free(m);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("soundness");
	TCase *tc = tcase_create("soundness");
	tcase_add_test(tc, a_lattice_is_sound);
	tcase_add_test(tc, cell_margin_is_a_move_the_cell_survives);
	tcase_add_test(tc, cell_margin_needs_a_closed_walk);
	tcase_add_test(tc, indices_name_the_index);
	tcase_add_test(tc, values_name_the_vertex);
	tcase_add_test(tc, topology_names_the_cell);
	tcase_add_test(tc, geometry_names_the_cell);
	tcase_add_test(tc, totals_and_tilings);
	tcase_add_test(tc, one_area_one_verdict);
	tcase_add_test(tc, quick_look_never_passes_an_unsound_cell);
	tcase_add_test(tc, quick_look_keeps_to_cells_within_two_of_their_centre);
	suite_add_tcase(s, tc);
	return th_main(s);
}
