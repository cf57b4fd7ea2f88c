/* Random tissues (tissue: {lattice: voronoi}): every tessellation tiles the box with
 * three-fold vertices (2 n vertices, 3 n junctions on the torus), its cells' mean area is
 * A0, it follows the seed, and Lloyd iterations make it more regular (the share of
 * hexagons rises with relax); a run starts from one. */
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

static vm_mesh *make(int seed, int nx, int ny, double a0, int relax)
{
	vm_lattice_spec ls = {nx, ny, a0, 1};
	vm_rng r;
	vm_rng_seed(&r, seed);
	vm_mesh *m = NULL;
	char err[512] = "";
	int rc = vm_lattice_voronoi(&m, &ls, relax, &r, err, sizeof err);
	ck_assert_msg(rc == VM_OK, "seed %d, relax %d: %s", seed, relax, err);
	return m;
}

START_TEST(tiles_three_fold)
{
	const int relax[] = {0, 2, 10, 40};
	double share[4] = {0};
	for (int k = 0; k < 4; k++) {
		for (int seed = 1; seed <= 6; seed++) {
			vm_mesh *m = make(seed, 16, 14, 1.7, relax[k]);
			char err[512];
			ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
			ck_assert_msg(vm_mesh_check_tiling(m, err, sizeof err) == VM_OK, "%s", err);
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
		ck_assert_msg(vm_mesh_validate(m, err, sizeof err) == VM_OK, "%s", err);
		ck_assert_msg(vm_mesh_check_tiling(m, err, sizeof err) == VM_OK, "%s", err);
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
	/* a channel: refused with the reason, before anything runs */
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	vm_pipeline *pl = th_load("vmflow: 1\ntissue: {lattice: voronoi, cells: [8, 8]}\n"
				  "boundary: {plugin: channel}\nforces: [{plugin: area_perimeter}]\n"
				  "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
				  "stages: [{until: 1}]\n", reg, &d, NULL, 0);
	ck_assert_ptr_nonnull(pl);
	vm_run *r = NULL;
	vm_run_opts o = {0};
	ck_assert_int_ne(vm_run_create(&r, pl, &o, &d), VM_OK);
	ck_assert_msg(strstr(th_diag_text(&d), "a Voronoi tissue is periodic in x and y only"),
		      "%s", th_diag_text(&d));
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("voronoi");
	TCase *tc = tcase_create("voronoi");
	tcase_add_test(tc, tiles_three_fold);
	tcase_add_test(tc, follows_the_seed);
	tcase_add_test(tc, runs_from_yaml);
	suite_add_tcase(s, tc);
	return th_main(s);
}
