/* The integrators: convergence orders against a fine rk4 reference (euler 1, heun 2,
 * rk4 4), the adaptive bs32 meeting its tolerance, shrinking its step where euler blows up,
 * and never stepping over a junction's zero length; a blow-up stops with the step, time,
 * vertex and cell named. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

/* a 12 x 8 internal channel, no T1s: a smooth trajectory over [0, until] */
static const char *scene =
	"vmflow: 1\nseed: 5\ntissue: {lattice: hexagonal, cells: [12, 8], perturb: 0.1}\n"
	"boundary: {plugin: channel}\n"
	"forces:\n  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
	"  - {plugin: active_nematic, zeta: 0.1}\n"
	"dissipation: %s\nintegrator: %s\nt1: {enabled: %s}\n"
	"watchdog: {on_defect: warn, max_move: %g}\nstages: [{until: %g}]\n";

static void open_int(th_run *t, const char *diss, const char *integ, int t1, double max_move,
		     double until, const char *outdir)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, scene, diss, integ, t1 ? "true" : "false", max_move, until);
	th_open(t, yaml, outdir);
}

/* final positions of a run to `until` */
static double *run_to(const char *integ, double until)
{
	th_run t;
	open_int(&t, "{plugin: internal}", integ, 0, 0.1, until, NULL);
	int rc = vm_run_execute(t.run, &t.d);
	ck_assert_msg(rc == VM_OK, "%s: %s", integ, th_diag_text(&t.d));
	ck_assert_double_eq_tol(t.ctx->t, until, 1e-9);
	double *x = malloc(2 * t.m->nv * sizeof(double));
	memcpy(x, t.m->x, 2 * t.m->nv * sizeof(double));
	th_close(&t);
	return x;
}

static int nv_of_scene(void)
{
	th_run t;
	open_int(&t, "{plugin: internal}", "{plugin: euler}", 0, 0.1, 1, NULL);
	int nv = t.m->nv;
	th_close(&t);
	return nv;
}

/* largest distance between the two position sets (x periodic, box 12 wide) */
static double dist(const double *a, const double *b, int nv)
{
	double e = 0, lx = 12 * sqrt(2 / sqrt(3.0)); /* hexagons of area 1 */
	for (int i = 0; i < nv; i++) {
		double dx = a[2 * i] - b[2 * i], dy = a[2 * i + 1] - b[2 * i + 1];
		dx -= lx * round(dx / lx);
		double d = hypot(dx, dy);
		e = d > e ? d : e;
	}
	return e;
}

START_TEST(convergence_orders)
{
	const double T = 2;
	int nv = nv_of_scene();
	double *ref = run_to("{plugin: rk4, dt: 0.002}", T);
	struct {
		const char *name;
		double order, dt;
	} m[] = {{"euler", 1, 0.05}, {"heun", 2, 0.1}, {"rk4", 4, 0.25}};
	for (int k = 0; k < 3; k++) {
		char a[128], b[128];
		snprintf(a, sizeof a, "{plugin: %s, dt: %g}", m[k].name, m[k].dt);
		snprintf(b, sizeof b, "{plugin: %s, dt: %g}", m[k].name, m[k].dt / 2);
		double *xa = run_to(a, T), *xb = run_to(b, T);
		double ea = dist(xa, ref, nv), eb = dist(xb, ref, nv), p = log2(ea / eb);
		fprintf(stderr, "%s: error %.3g at dt %g, %.3g at dt %g: order %.2f\n", m[k].name,
			ea, m[k].dt, eb, m[k].dt / 2, p);
		ck_assert_msg(eb > 1e-13, "%s: error %g is round-off: no measurement", m[k].name, eb);
		ck_assert_msg(fabs(p - m[k].order) < 0.3, "%s: order %.2f, expected %g", m[k].name, p,
			      m[k].order);
		free(xa);
		free(xb);
	}
	/* the adaptive pair: within a small multiple of its tolerance, tighter is better */
	double *l = run_to("{plugin: bs32, dt: 0.01, atol: 1e-6, rtol: 0}", T);
	double *s = run_to("{plugin: bs32, dt: 0.01, atol: 1e-9, rtol: 0}", T);
	double el = dist(l, ref, nv), es = dist(s, ref, nv);
	fprintf(stderr, "bs32: error %.3g at atol 1e-6, %.3g at atol 1e-9\n", el, es);
	ck_assert_msg(el < 1e-4 && es < 1e-7 && es < el / 10, "bs32 errors %g, %g", el, es);
	free(l);
	free(s);
	free(ref);
}
END_TEST

START_TEST(blow_up_stops_adaptive_shrinks)
{
	/* substrate friction, dt = 1.6: euler moves a vertex past max_move on the first step */
	char dir[64];
	th_tmpdir(dir, sizeof dir);
	th_run t;
	open_int(&t, "{plugin: substrate}", "{plugin: euler, dt: 1.6}", 1, 0.1, 51.2, dir); /* 32 steps */
	int rc = vm_run_execute(t.run, &t.d);
	const char *msg = th_diag_text(&t.d);
	ck_assert_int_eq(rc, VM_ENUMERIC);
	ck_assert_msg(strstr(msg, "unstable: vertex") && strstr(msg, "of cell") &&
			      strstr(msg, "step 1, t = 0") && strstr(msg, "stability limit"),
		      "%s", msg);
	/* the cause measured, not guessed: the same steps at dt/4 (replay.c) */
	ck_assert_msg(strstr(msg, "replayed in memory from the starting state (t = 0, the "
				  "pipeline's tissue), a look at every step: at dt = 0.4 (dt/4) and "
				  "at dt = 0.1 (dt/16) the same stretch stays sound") &&
		      strstr(msg, "the step is the cause, dt = 1.6 is too large here"), "%s", msg);
	th_close(&t);
	char path[256];
	snprintf(path, sizeof path, "%s/state_last_good.json", dir);
	vm_mesh *m;
	double tt;
	char err[256];
	ck_assert_msg(vm_state_read(path, &m, &tt, err, sizeof err) == VM_OK, "%s", err);
	vm_mesh_free(m);
	/* bs32 from the same dt rejects, shrinks and carries on to the end */
	th_tmpdir(dir, sizeof dir);
	open_int(&t, "{plugin: substrate}", "{plugin: bs32, dt: 1.6, max_dt: 1.6, atol: 1e-4}", 1,
		 0.1, 50, dir);
	rc = vm_run_execute(t.run, &t.d);
	ck_assert_msg(rc == VM_OK, "%s", th_diag_text(&t.d));
	ck_assert_double_eq_tol(t.ctx->t, 50, 1e-9);
	th_close(&t);
	snprintf(path, sizeof path, "%s/summary.json", dir);
	FILE *f = fopen(path, "r");
	ck_assert_ptr_nonnull(f);
	char buf[8192] = "";
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = 0;
	fclose(f);
	char *p = strstr(buf, "\"bs32_rejected_steps\": ");
	ck_assert_msg(p && atof(p + 23) >= 1, "no rejected step recorded:\n%s", buf);
}
END_TEST

/* steps each run to `until` taking, counting steps over which a junction turned through
 * zero length (T1s off, so junctions keep their vertices) */
static int flips_in(const char *integ, double until)
{
	th_run t;
	open_int(&t, "{plugin: substrate}", integ, 0, 1e9, until, NULL);
	vm_mesh *m = t.m;
	double *x0 = malloc(2 * m->nv * sizeof(double));
	int flips = 0;
	while (t.ctx->t < until - 1e-9) {
		memcpy(x0, m->x, 2 * m->nv * sizeof(double));
		ck_assert_msg(vm_run_advance(t.run, &t.d) == VM_OK, "%s", th_diag_text(&t.d));
		for (int e = 0; e < m->ne; e++) {
			int i = m->edge[2 * e], j = m->edge[2 * e + 1];
			double a[2], b[2];
			vm_box_delta(&m->box, x0 + 2 * i, x0 + 2 * j, a);
			vm_box_delta(&m->box, m->x + 2 * i, m->x + 2 * j, b);
			flips += a[0] * b[0] + a[1] * b[1] <= 0;
		}
	}
	free(x0);
	th_close(&t);
	return flips;
}

START_TEST(adaptive_never_steps_over_a_t1)
{
	/* at high activity junctions shrink through zero: coarse euler steps jump over it */
	const char *coarse = "{plugin: euler, dt: 0.5}";
	const char *loose = "{plugin: bs32, dt: 0.5, max_dt: 0.5, atol: 1, rtol: 1}";
	int fe = flips_in(coarse, 40), fb = flips_in(loose, 40);
	fprintf(stderr, "junctions stepped through zero: euler %d, bs32 %d\n", fe, fb);
	ck_assert_msg(fe > 0, "the scene never flips a junction: the test would prove nothing");
	ck_assert_int_eq(fb, 0);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("integrators");
	TCase *tc = tcase_create("integrators");
	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, convergence_orders);
	tcase_add_test(tc, blow_up_stops_adaptive_shrinks);
	tcase_add_test(tc, adaptive_never_steps_over_a_t1);
	suite_add_tcase(s, tc);
	return th_main(s);
}
