/* Random tissues (tissue: {lattice: voronoi}): every tessellation tiles the box with
 * three-fold vertices (2 n vertices, 3 n junctions on the torus), its cells' mean area is
 * A0, it follows the seed, and Lloyd iterations make it more regular (the share of
 * hexagons rises with relax); a run starts from one. In a channel the tessellation fills
 * the box between the walls, its wall junctions cover both wall lines with their
 * vertices on them, and the study's channel runs from it with every cell kept simple. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"
#include "vmflow/lattice.h"

static double hexagons(const vm_mesh *m)
{
	int h = 0;
	for (int c = 0; c < m->nc; c++)
		h += m->cell_nv[c] == 6;
	return (double)h / m->nc;
}

static vm_mesh *make_in(int seed, int nx, int ny, double a0, int relax, int periodic_y)
{
	vm_lattice_spec ls = {nx, ny, a0, periodic_y};
	vm_rng r;
	vm_rng_seed(&r, seed);
	vm_mesh *m = NULL;
	char err[512] = "";
	int rc = vm_lattice_voronoi(&m, &ls, relax, &r, err, sizeof err);
	ck_assert_msg(rc == VM_OK, "seed %d, relax %d: %s", seed, relax, err);
	return m;
}

static vm_mesh *make(int seed, int nx, int ny, double a0, int relax)
{
	return make_in(seed, nx, ny, a0, relax, 1);
}

/* the junctions of one cell (a tissue's edge) */
static int edge_cells(const vm_mesh *m, int e)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1], n = 0;
	for (int k = 0; k < VM_MAXDEG; k++) {
		int c = m->vcell[VM_MAXDEG * a + k];
		n += c >= 0 && vm_cell_find(m, c, b) >= 0;
	}
	return n;
}

/* A channel's tissue as the channel boundary expects it: the ends of every junction of
 * one cell lie exactly on y = 0 or y = ly, every other vertex strictly between; each wall
 * line is covered once by its junctions (their lengths sum to lx, each along the line);
 * every vertex is three junctions', on a wall two cells' and inside three. Returns the
 * number of wall vertices. */
static int check_channel_tissue(const vm_mesh *m)
{
	double lx = m->box.lx, ly = m->box.ly, len[2] = {0, 0};
	char *wall = calloc(m->nv, 1);
	int nw[2] = {0, 0}, nj[2] = {0, 0};
	for (int e = 0; e < m->ne; e++) {
		int n = edge_cells(m, e);
		ck_assert_int_ge(n, 1);
		if (n != 1)
			continue;
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		double ya = m->x[2 * a + 1], yb = m->x[2 * b + 1];
		ck_assert_msg((ya == 0 || ya == ly) && ya == yb, "wall junction %d: y %g, %g", e, ya,
			      yb);
		double dx = fabs(m->x[2 * a] - m->x[2 * b]);
		len[ya == ly] += dx < 0.5 * lx ? dx : lx - dx;
		nj[ya == ly]++;
		wall[a] = wall[b] = 1;
	}
	for (int i = 0; i < m->nv; i++) {
		double y = m->x[2 * i + 1];
		int z = 0;
		for (int k = 0; k < VM_MAXDEG; k++)
			z += m->vcell[VM_MAXDEG * i + k] >= 0;
		ck_assert_int_eq(m->vdeg[i], 3);
		if (wall[i]) {
			nw[y == ly]++;
			ck_assert_int_eq(z, 2);
		} else {
			ck_assert_msg(y > 0 && y < ly, "vertex %d at y = %g, inside", i, y);
			ck_assert_int_eq(z, 3);
		}
	}
	for (int w = 0; w < 2; w++) {
		ck_assert_int_ge(nw[w], 3);
		ck_assert_int_eq(nj[w], nw[w]); /* a closed chain along the periodic wall */
		ck_assert_double_eq_tol(len[w], lx, 1e-9 * lx);
	}
	free(wall);
	return nw[0] + nw[1];
}

START_TEST(tiles_three_fold)
{
	const int relax[] = {0, 2, 10, 40};
	double share[4] = {0};
	for (int k = 0; k < 4; k++) {
		for (int seed = 1; seed <= 6; seed++) {
			vm_mesh *m = make(seed, 16, 14, 1.7, relax[k]);
			char err[512];
			vm_sound_report rep;
			ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
			ck_assert_msg(vm_mesh_sound(m, VM_SOUND_TILING, 0, 0, &rep) == VM_OK, "%s",
				      rep.why);
			ck_assert_int_eq(m->nc, 16 * 14);
			ck_assert_int_eq(m->nv, 2 * m->nc);
			ck_assert_int_eq(m->ne, 3 * m->nc);
			for (int i = 0; i < m->nv; i++)
				ck_assert_int_eq(m->vdeg[i], 3);
			double box = m->box.lx * m->box.ly, tot = vm_mesh_total_area(m, m->x);
			ck_assert_double_eq_tol(tot, box, 1e-9 * box);
			ck_assert_double_eq_tol(tot / m->nc, 1.7, 1e-9);
			share[k] += hexagons(m) / 6;
			vm_mesh_free(m);
		}
		printf("voronoi 16 x 14, relax %d: %.3f of the cells are hexagons (6 seeds)\n",
		       relax[k], share[k]);
	}
	/* Poisson-Voronoi: 0.295 hexagons; Lloyd's iterations raise it */
	ck_assert_double_lt(fabs(share[0] - 0.295), 0.06);
	for (int k = 1; k < 4; k++)
		ck_assert_double_gt(share[k], share[k - 1]);
	ck_assert_double_gt(share[3], 0.6);
}
END_TEST

START_TEST(follows_the_seed)
{
	vm_mesh *a = make(7, 10, 8, 1, 3), *b = make(7, 10, 8, 1, 3), *c = make(8, 10, 8, 1, 3);
	ck_assert_int_eq(a->nv, b->nv);
	ck_assert_int_eq(memcmp(a->x, b->x, 2 * a->nv * sizeof(double)), 0);
	ck_assert(c->nv != a->nv || memcmp(a->x, c->x, 2 * a->nv * sizeof(double)));
	vm_mesh_free(a);
	vm_mesh_free(b);
	vm_mesh_free(c);
	/* a small box, where cells meet their own images' neighbours */
	for (int seed = 1; seed <= 100; seed++) {
		vm_mesh *m = make(seed, 3 + seed % 2, 3 + seed % 3, 1, seed % 4);
		char err[512];
		vm_sound_report rep;
		ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
		ck_assert_msg(vm_mesh_sound(m, VM_SOUND_TILING, 0, 0, &rep) == VM_OK, "%s",
			      rep.why);
		ck_assert_int_eq(m->nv, 2 * m->nc);
		vm_mesh_free(m);
	}
}
END_TEST

START_TEST(runs_from_yaml)
{
	th_run t;
	th_open(&t,
		"vmflow: 1\nseed: 5\ntissue: {lattice: voronoi, cells: [8, 8], relax: 4, "
		"cell_area: 2}\nboundary: {plugin: periodic}\n"
		"forces: [{plugin: area_perimeter, A0: 2, K_P: 0.5, p0: 3.7}]\n"
		"dissipation: {plugin: substrate}\nintegrator: {plugin: euler, dt: 0.01}\n"
		"stages: [{until: 5}]\n",
		NULL);
	ck_assert_int_eq(t.m->nc, 64);
	ck_assert_double_eq_tol(vm_mesh_total_area(t.m, t.m->x) / 64, 2, 1e-9);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	th_close(&t);
}
END_TEST

/* A Voronoi tissue's perturb defaults to 0 (the default 0.1 turns over its shortest
 * junctions: 19 of 20 random starts of 20 x 20 cells were refused with it), written so
 * into the resolved file; one given is kept, and the hexagonal lattice keeps 0.1. */
START_TEST(voronoi_perturb_default)
{
	static const char *const tissue[] = {"{lattice: voronoi, cells: [8, 8]}",
					     "{lattice: voronoi, cells: [8, 8], perturb: 0.05}",
					     "{lattice: hexagonal, cells: [8, 8]}"};
	const double want[] = {0, 0.05, 0.1};
	for (int k = 0; k < 3; k++) {
		char yaml[1024];
		snprintf(yaml, sizeof yaml, "vmflow: 1\ntissue: %s\nboundary: {plugin: periodic}\n"
			 "forces: [{plugin: area_perimeter}]\ndissipation: {plugin: substrate}\n"
			 "integrator: {plugin: euler}\nstages: [{until: 1}]\n", tissue[k]);
		vm_registry *reg = vm_registry_new();
		vm_diag d = {0};
		vm_pipeline *pl = th_load(yaml, reg, &d, NULL, 0);
		ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
		ck_assert_double_eq(pl->tissue.perturb, want[k]);
		char *text = NULL;
		size_t len = 0;
		FILE *f = open_memstream(&text, &len);
		vm_pipeline_emit_resolved(pl, f);
		fclose(f);
		char line[64];
		snprintf(line, sizeof line, "perturb: %g\n", want[k]);
		ck_assert_msg(strstr(text, line), "%s", text);
		free(text);
		vm_pipeline_free(pl);
		vm_registry_free(reg);
		vm_diag_free(&d);
	}
}
END_TEST

START_TEST(channel_tiles)
{
	for (int seed = 1; seed <= 40; seed++) {
		int nx = 6 + seed % 11, ny = 3 + seed % 8, relax = (seed % 4) * 3;
		double a0 = seed % 3 ? 1 : 2.5;
		vm_mesh *m = make_in(seed, nx, ny, a0, relax, 0);
		char err[512];
		vm_sound_report rep;
		ck_assert(m->box.periodic_x && !m->box.periodic_y);
		ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
		ck_assert_msg(vm_mesh_sound(m, VM_SOUND_TILING, 0, 0, &rep) == VM_OK, "%s",
			      rep.why);
		ck_assert_int_eq(m->nc, nx * ny);
		ck_assert_int_eq(m->nv, 2 * m->nc);
		for (int c = 0; c < m->nc; c++)
			ck_assert_int_eq(vm_cell_defect(m, c, NULL, NULL, NULL), VM_CELL_SOUND);
		/* the hexagonal channel's box: Ny rows of spacing 1.5 s */
		double side = sqrt(2 * a0 / (3 * sqrt(3.0)));
		ck_assert_double_eq_tol(m->box.ly, 1.5 * side * ny, 1e-12 * m->box.ly);
		double box = m->box.lx * m->box.ly, tot = vm_mesh_total_area(m, m->x);
		ck_assert_double_eq_tol(tot, box, 1e-9 * box);
		ck_assert_double_eq_tol(tot / m->nc, a0, 1e-9 * a0);
		check_channel_tissue(m);
		vm_mesh_free(m);
	}
	/* it follows the seed in a channel too */
	vm_mesh *a = make_in(9, 12, 6, 1, 2, 0), *b = make_in(9, 12, 6, 1, 2, 0);
	ck_assert_int_eq(a->nv, b->nv);
	ck_assert_int_eq(memcmp(a->x, b->x, 2 * a->nv * sizeof(double)), 0);
	vm_mesh_free(a);
	vm_mesh_free(b);
}
END_TEST

/* The start perturbation never takes a vertex past a wall: a hexagonal channel whose
 * free vertices next to the walls (1.25 s = 0.39 from them) are moved by up to 1 (a
 * fifth of them would cross) */
START_TEST(perturb_stays_inside)
{
	vm_lattice_spec ls = {32, 6, 0.25, 0};
	vm_mesh *m;
	char err[512];
	ck_assert_int_eq(vm_lattice_hex(&m, &ls, err, sizeof err), VM_OK);
	double side = sqrt(2 * 0.25 / (3 * sqrt(3.0))), ly = m->box.ly;
	for (int i = 0; i < m->nv; i++) { /* the channel's walls (plugins/boundary/channel.c) */
		double *y = m->x + 2 * i + 1;
		if (*y < 0.5 * side || *y > ly - 0.5 * side) {
			*y = *y < 0.5 * side ? 0 : ly;
			m->fixed[i] = 1;
		}
	}
	vm_rng r;
	vm_rng_seed(&r, 4);
	vm_mesh_perturb(m, 1.0, &r);
	for (int i = 0; i < m->nv; i++)
		ck_assert_msg(m->x[2 * i + 1] >= 0 && m->x[2 * i + 1] <= m->box.ly,
			      "vertex %d at y = %g, outside [0, %g]", i, m->x[2 * i + 1], m->box.ly);
	vm_mesh_free(m);
}
END_TEST

/* The study's channel (48 x 14 there; 24 x 8 here) from a random tissue (perturb: 0: its
 * shortest junctions are far shorter than the default perturbation, which would turn them
 * over): the channel boundary fixes exactly the wall vertices, and a short active run under substrate and
 * internal friction keeps every cell simple (the watchdog, every 10 steps, stops at a
 * defect), the walls where they were and every free vertex inside. */
START_TEST(channel_runs)
{
	static const char *const diss[] = {"{plugin: substrate, xi: 1}",
					   "{plugin: internal, eta: 1, xi: 1e-3}"};
	for (int k = 0; k < 2; k++) {
		char yaml[2048];
		snprintf(yaml, sizeof yaml,
			 "vmflow: 1\nseed: %d\ntissue: {lattice: voronoi, cells: [24, 8], relax: 5, "
			 "perturb: 0}\n"
			 "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter, K_A: 1, A0: 1, "
			 "K_P: 0.02, p0: 3.85}, {plugin: active_nematic, zeta: 0.1}]\n"
			 "dissipation: %s\nintegrator: {plugin: euler, dt: 0.01}\n"
			 "watchdog: {every: 10}\nstages: [{until: 40}]\n", 2 + k, diss[k]);
		th_run t;
		th_open(&t, yaml, NULL);
		vm_mesh *m = t.m;
		ck_assert(!m->box.periodic_y);
		int nw = check_channel_tissue(m), nfix = 0;
		double *x0 = malloc(2 * m->nv * sizeof(double));
		memcpy(x0, m->x, 2 * m->nv * sizeof(double));
		for (int i = 0; i < m->nv; i++) {
			double y = m->x[2 * i + 1];
			nfix += m->fixed[i];
			ck_assert_int_eq(m->fixed[i], y == 0 || y == m->box.ly);
		}
		ck_assert_int_eq(nfix, nw);
		int nwall = 0;
		for (int c = 0; c < m->nc; c++)
			nwall += m->cell_wall[c];
		ck_assert_int_eq(nwall, nw); /* each wall vertex is two cells', each wall cell has two */
		ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
		m = t.m;
		char err[512];
		vm_sound_report rep;
		ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
		ck_assert_msg(vm_mesh_sound(m, VM_SOUND_TILING, 0, 0, &rep) == VM_OK, "%s",
			      rep.why);
		double moved = 0;
		for (int i = 0; i < m->nv; i++) {
			double y = m->x[2 * i + 1];
			if (m->fixed[i]) {
				ck_assert(m->x[2 * i] == x0[2 * i] && y == x0[2 * i + 1]);
				continue;
			}
			ck_assert_msg(y > 0 && y < m->box.ly, "vertex %d at y = %g", i, y);
			moved = fmax(moved, fabs(y - x0[2 * i + 1]));
		}
		ck_assert_double_gt(moved, 0.01); /* it ran */
		for (int c = 0; c < m->nc; c++)
			ck_assert_int_eq(vm_cell_defect(m, c, NULL, NULL, NULL), VM_CELL_SOUND);
		double box = m->box.lx * m->box.ly;
		ck_assert_double_eq_tol(vm_mesh_total_area(m, m->x), box, 1e-9 * box);
		free(x0);
		th_close(&t);
	}
}
END_TEST

int main(void)
{
	Suite *s = suite_create("voronoi");
	TCase *tc = tcase_create("voronoi");
	tcase_add_test(tc, tiles_three_fold);
	tcase_add_test(tc, follows_the_seed);
	tcase_add_test(tc, runs_from_yaml);
	tcase_add_test(tc, voronoi_perturb_default);
	tcase_add_test(tc, channel_tiles);
	tcase_add_test(tc, perturb_stays_inside);
	tcase_add_test(tc, channel_runs);
	suite_add_tcase(s, tc);
	return th_main(s);
}
