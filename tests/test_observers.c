/* The study's observers on synthetic motion with known answers, through the real run
 * loop: a test-only dissipation plugin (tests/plugins/prescribed.c) imposes the velocity
 * field, the observers measure it. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "helpers.h"

static char dir[64];

static cJSON *run_scene(const char *bnd, int nx, int ny, const char *field, const char *window,
			double until, const char *extra_obs)
{
	char yaml[4096];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 3\ntissue: {lattice: hexagonal, cells: [%d, %d], perturb: 0.1}\n"
		 "boundary: {plugin: %s}\nforces: [{plugin: area_perimeter}]\n"
		 "dissipation: {plugin: prescribed, %s}\nintegrator: {plugin: euler, dt: 0.01}\n"
		 "t1: {enabled: false}\nstages: [{name: warm, until: 1}, {name: measure, until: %g}]\n"
		 "observers:\n"
		 "  - {plugin: msd, interval: 1, window: %s}\n"
		 "  - {plugin: mean_velocity, interval: 1, window: %s}\n"
		 "  - {plugin: angles, interval: 1, window: %s}\n"
		 "  - {plugin: profiles, interval: 1, window: %s}\n%s",
		 nx, ny, bnd, field, until, window, window, window, window, extra_obs);
	th_tmpdir(dir, sizeof dir);
	th_run t;
	th_open(&t, yaml, dir);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	th_close(&t);
	char path[128];
	snprintf(path, sizeof path, "%s/summary.json", dir);
	FILE *f = fopen(path, "r");
	ck_assert_ptr_nonnull(f);
	char buf[8192];
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = 0;
	fclose(f);
	cJSON *j = cJSON_Parse(buf);
	ck_assert_msg(j != NULL, "summary.json does not parse:\n%s", buf);
	return j;
}

static double num(cJSON *j, const char *k)
{
	cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
	ck_assert_msg(cJSON_IsNumber(v), "summary has no number '%s'", k);
	return v->valuedouble;
}

static const char *str(cJSON *j, const char *k)
{
	cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
	ck_assert_msg(cJSON_IsString(v), "summary has no string '%s'", k);
	return v->valuestring;
}

static void cleanup(void)
{
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	ck_assert_int_eq(system(cmd), 0);
}

/* read column col of a CSV into out (rows with an empty field are skipped) */
static int read_col(const char *file, int col, double *out, int max)
{
	char path[256], line[1024];
	snprintf(path, sizeof path, "%s/%s", dir, file);
	FILE *f = fopen(path, "r");
	ck_assert_msg(f != NULL, "no %s", path);
	int n = 0;
	ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
	while (n < max && fgets(line, sizeof line, f)) {
		char *p = line;
		for (int k = 0; k < col && p; k++) {
			p = strchr(p, ',');
			if (p)
				p++;
		}
		if (!p || *p == ',' || *p == '\n')
			continue;
		out[n++] = strtod(p, NULL);
	}
	fclose(f);
	return n;
}

START_TEST(ballistic_translation)
{
	/* v = (0.3, 0.1) everywhere for t in [1, 101] in an 8.6-wide periodic box: every cell
	 * crosses the x boundary ~3.5 times and the y boundary ~1.2 times */
	cJSON *j = run_scene("periodic", 8, 8, "mode: uniform, vx: 0.3, vy: 0.1", "measure", 101,
			     "  - {plugin: correlations, interval: 1, window: measure, r_max: 4}\n");
	ck_assert_double_eq_tol(num(j, "msd_beta"), 2, 1e-9);
	ck_assert_double_eq_tol(num(j, "msd_a"), 0.1, 1e-9);
	ck_assert_double_eq_tol(num(j, "msd_window"), 100, 1e-9);
	ck_assert_str_eq(str(j, "classification"), "ballistic");
	ck_assert_double_eq_tol(num(j, "v_bar"), 0.3, 1e-9);
	ck_assert_double_eq_tol(num(j, "v_bar_y"), 0.1, 1e-9);
	ck_assert_double_eq_tol(num(j, "cos_theta_abs"), 0.3 / sqrt(0.1), 1e-9);
	ck_assert_double_eq_tol(num(j, "theta_folded"), atan2(0.1, 0.3), 1e-9);
	double c[64];
	int n = read_col("correlations.csv", 1, c, 64);
	ck_assert_int_ge(n, 4);
	for (int k = 0; k < n; k++) /* uniform translation: C_v = 1 at every R, C(0) = 1 */
		ck_assert_double_eq_tol(c[k], 1, 1e-12);
	double vx[128];
	n = read_col("profile_grid.csv", 5, vx, 128);
	ck_assert_int_ge(n, 32);
	for (int k = 0; k < n; k++)
		ck_assert_double_eq_tol(vx[k], 0.3, 1e-12);
	cJSON_Delete(j);
	cleanup();
}
END_TEST

START_TEST(random_walk)
{
	/* every vertex an independent random walk: each centre (a mean of vertices) walks
	 * too, MSD = (2/6) sigma^2 dt tau. sigma is small so that no cell stretches past half
	 * the box, where a cell's own vertices would no longer unwrap around each other. */
	cJSON *j = run_scene("periodic", 8, 8, "mode: random, sigma: 0.1", "measure", 201, "");
	double beta = num(j, "msd_beta");
	ck_assert_msg(fabs(beta - 1) < 0.1, "beta = %g", beta);
	ck_assert_str_eq(str(j, "classification"), "non-motile"); /* MSD(T/2) ~ 3e-3 < 1 */
	cJSON_Delete(j);
	cleanup();
}
END_TEST

START_TEST(shear_profile)
{
	/* v_x = gamma (y - H/2) in a channel: interior rows follow the line, walls excluded */
	double gamma = 0.02;
	cJSON *j = run_scene("channel", 12, 8, "mode: shear, gamma: 0.02", "measure", 21, "");
	double y[16], vx[16];
	int n = read_col("profile_rows.csv", 1, y, 16);
	ck_assert_int_eq(read_col("profile_rows.csv", 3, vx, 16), n);
	ck_assert_int_eq(n, 8);
	double H = 8 * 1.5 * sqrt(2 / (3 * sqrt(3.0)));
	for (int k = 1; k < n - 1; k++) {
		ck_assert_msg(fabs(vx[k] - gamma * (y[k] - H / 2)) < 0.15 * gamma,
			      "row %d: vx %g, expected %g", k, vx[k], gamma * (y[k] - H / 2));
		ck_assert_double_gt(vx[k], vx[k - 1]);
	}
	ck_assert_double_eq_tol(num(j, "v_bar"), 0, 1e-3 * gamma * H);
	cJSON_Delete(j);
	cleanup();
}
END_TEST

START_TEST(arrested)
{
	cJSON *j = run_scene("periodic", 6, 6, "mode: zero", "measure", 11, "");
	ck_assert_double_eq(num(j, "msd_beta"), 0);
	ck_assert_str_eq(str(j, "classification"), "non-motile");
	ck_assert_double_eq(num(j, "cos_theta_abs"), 0);
	ck_assert_double_eq_tol(num(j, "theta_folded"), M_PI / 4, 1e-15);
	ck_assert_double_eq(num(j, "arrested"), 1);
	cJSON_Delete(j);
	cleanup();
}
END_TEST

START_TEST(window_relative_to_stage)
{
	/* {stage: measure, last: 10}: 11 samples, the window is [91, 101] */
	cJSON *j = run_scene("periodic", 6, 6, "mode: uniform, vx: 0.5",
			     "{stage: measure, last: 10}", 101, "");
	ck_assert_double_eq(num(j, "msd_samples"), 11);
	ck_assert_double_eq_tol(num(j, "msd_window"), 10, 1e-9);
	ck_assert_double_eq_tol(num(j, "v_bar"), 0.5, 1e-9);
	cJSON_Delete(j);
	cleanup();
}
END_TEST

int main(void)
{
	const char *b = getenv("VMFLOW_BUILD_DIR");
	char p[4096];
	snprintf(p, sizeof p, "%s/tests/plugins", b ? b : ".");
	setenv("VMFLOW_PLUGIN_PATH", p, 1);
	Suite *s = suite_create("observers");
	TCase *tc = tcase_create("observers");
	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, ballistic_translation);
	tcase_add_test(tc, random_walk);
	tcase_add_test(tc, shear_profile);
	tcase_add_test(tc, arrested);
	tcase_add_test(tc, window_relative_to_stage);
	suite_add_tcase(s, tc);
	return th_main(s);
}
