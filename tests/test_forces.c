/* Forces against central finite differences of the energy; force balance. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

static const char *scene =
	"vmflow: 1\nseed: %d\n"
	"tissue: {lattice: hexagonal, cells: [6, 6], perturb: %g}\n"
	"boundary: {plugin: periodic}\n"
	"forces:\n  - {plugin: area_perimeter, K_A: %s, A0: 1, K_P: %s, p0: %s}\n"
	"dissipation: {plugin: substrate, xi: 1}\n"
	"integrator: {plugin: euler, dt: 0.01}\n"
	"stages: [{until: 1}]\n";

/* max |f + dE/dx| over max |f|, with h the finite-difference step */
static double fd_error(th_run *t, double h)
{
	vm_mesh *m = t->m;
	int n = 2 * m->nv;
	th_eval(t);
	double *f = malloc(n * sizeof(double));
	memcpy(f, m->f, n * sizeof(double));
	double err = 0;
	for (int i = 0; i < n; i++) {
		double x0 = m->x[i];
		m->x[i] = x0 + h;
		double ep = th_eval(t);
		m->x[i] = x0 - h;
		double em = th_eval(t);
		m->x[i] = x0;
		double fd = -(ep - em) / (2 * h);
		if (fabs(fd - f[i]) > err)
			err = fabs(fd - f[i]);
	}
	double scale = th_max_abs(f, n);
	free(f);
	return err / scale;
}

START_TEST(area_perimeter_fd)
{
	const char *cases[][3] = {{"1", "0.02", "3.85"}, {"1", "0.5", "3.5"}, {"2.5", "1", "1"}};
	for (int k = 0; k < 3; k++)
		for (int seed = 1; seed <= 2; seed++) {
			char yaml[2048];
			snprintf(yaml, sizeof yaml, scene, seed, 0.1 + 0.1 * seed, cases[k][0],
				 cases[k][1], cases[k][2]);
			th_run t;
			th_open(&t, yaml, NULL);
			double e = fd_error(&t, 1e-6);
			ck_assert_msg(e <= 1e-6, "case %d seed %d: relative FD error %g", k, seed, e);
			th_close(&t);
		}
}
END_TEST

START_TEST(per_type_fd)
{
	/* per-type parameters: types set by hand, forces still -grad E */
	th_run t;
	th_open(&t,
		"vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.2}\n"
		"boundary: {plugin: periodic}\n"
		"forces: [{plugin: area_perimeter, K_A: [1, 3], A0: [1, 0.7], K_P: [0.02, 0.4], "
		"p0: [3.85, 3.2]}]\n"
		"dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
		"stages: [{until: 1}]\n",
		NULL);
	for (int c = 0; c < t.m->nc; c++)
		t.m->cell_type[c] = (c / 6) % 2;
	t.m->ntypes = 2;
	ck_assert_double_le(fd_error(&t, 1e-6), 1e-6);
	th_close(&t);
}
END_TEST

START_TEST(zero_total_force)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, scene, 5, 0.3, "1", "0.02", "3.85");
	th_run t;
	th_open(&t, yaml, NULL);
	th_eval(&t);
	double sx = 0, sy = 0;
	for (int i = 0; i < t.m->nv; i++) {
		sx += t.m->f[2 * i];
		sy += t.m->f[2 * i + 1];
	}
	double scale = th_max_abs(t.m->f, 2 * t.m->nv);
	ck_assert_double_gt(scale, 1e-3);
	ck_assert_msg(fabs(sx) < 1e-13 * t.m->nv * scale && fabs(sy) < 1e-13 * t.m->nv * scale,
		      "total force (%g, %g) with |f| ~ %g", sx, sy, scale);
	th_close(&t);
}
END_TEST

START_TEST(translation_invariance)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, scene, 9, 0.2, "1", "0.02", "3.85");
	th_run t;
	th_open(&t, yaml, NULL);
	double e0 = th_eval(&t);
	double *f0 = malloc(2 * t.m->nv * sizeof(double));
	memcpy(f0, t.m->f, 2 * t.m->nv * sizeof(double));
	for (int i = 0; i < t.m->nv; i++) {
		t.m->x[2 * i] += 0.731 * t.m->box.lx;
		t.m->x[2 * i + 1] += 0.413 * t.m->box.ly;
	}
	vm_mesh_wrap(t.m);
	double e1 = th_eval(&t);
	ck_assert_double_eq_tol(e0, e1, 1e-12 * (1 + e0));
	for (int i = 0; i < 2 * t.m->nv; i++)
		ck_assert_double_eq_tol(f0[i], t.m->f[i], 1e-12);
	free(f0);
	th_close(&t);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("forces");
	TCase *tc = tcase_create("forces");
	tcase_add_test(tc, area_perimeter_fd);
	tcase_add_test(tc, per_type_fd);
	tcase_add_test(tc, zero_total_force);
	tcase_add_test(tc, translation_invariance);
	suite_add_tcase(s, tc);
	return th_main(s);
}
