/* Hostile input and broken meshes: every bad state file in tests/data/bad_state gives its
 * message; the watchdog stops tangled and exploding runs, names the step, time, cell and
 * cause, keeps the last sound state and never writes a NaN. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"

static char srcdir[4096];

START_TEST(bad_states)
{
	char path[4200], line[1024];
	snprintf(path, sizeof path, "%s/tests/data/bad_state/expect.txt", srcdir);
	FILE *f = fopen(path, "r");
	ck_assert_ptr_nonnull(f);
	int n = 0;
	while (fgets(line, sizeof line, f)) {
		line[strcspn(line, "\n")] = 0;
		char *colon = strstr(line, ": ");
		if (!colon)
			continue;
		*colon = 0;
		char file[4400];
		snprintf(file, sizeof file, "%s/tests/data/bad_state/%s", srcdir, line);
		vm_mesh *m = NULL;
		double t;
		char err[512] = "";
		int rc = vm_state_read(file, &m, &t, err, sizeof err);
		ck_assert_msg(rc != VM_OK, "%s was accepted", line);
		ck_assert_ptr_null(m);
		ck_assert_msg(strstr(err, colon + 2), "%s: expected '%s', got '%s'", line, colon + 2,
			      err);
		n++;
	}
	fclose(f);
	ck_assert_int_ge(n, 15);
}
END_TEST

START_TEST(watchdog_unit)
{
	/* a bow-tie quadrilateral (positive area part cancels) is self-intersecting */
	vm_mesh *m;
	ck_assert_int_eq(vm_mesh_alloc(&m, 4, 1, 8), VM_OK);
	m->box = (vm_box){10, 10, 0, 0};
	double ok[] = {0, 0, 2, 0, 2, 1, 0, 1}, tie[] = {0, 0, 2, 0, 0.5, 1.5, 3, 1.2};
	for (int k = 0; k < 4; k++)
		vm_cell_verts(m, 0)[k] = k;
	m->cell_nv[0] = 4;
	memcpy(m->x, ok, sizeof ok);
	char err[256], msg[1024];
	ck_assert_int_eq(vm_mesh_build_adjacency(m, err, sizeof err), VM_OK);
	ck_assert_int_eq(vm_watchdog_check(m, 2, 1e-9, msg, sizeof msg), 0);
	ck_assert_int_ne(vm_watchdog_check(m, 2.5, 1e-9, msg, sizeof msg), 0);
	ck_assert_ptr_nonnull(strstr(msg, "total area changed"));
	memcpy(m->x, tie, sizeof tie);
	double a = vm_mesh_total_area(m, m->x);
	ck_assert_int_ne(vm_watchdog_check(m, a, 1e-9, msg, sizeof msg), 0);
	ck_assert_msg(strstr(msg, "cell 0 is self-intersecting") || strstr(msg, "inverted"), "%s",
		      msg);
	m->x[3] = NAN;
	ck_assert_int_ne(vm_watchdog_check(m, a, 1e-9, msg, sizeof msg), 0);
	ck_assert_ptr_nonnull(strstr(msg, "vertex 1 has a non-finite coordinate"));
	vm_mesh_free(m);
}
END_TEST

static void no_nan_in(const char *dir)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, "grep -rilE '(^|[,: \\[])-?(nan|inf)' %s --include='*.csv' "
		 "--include='*.json' >/dev/null", dir);
	ck_assert_msg(system(cmd) != 0, "a NaN or inf was written under %s", dir);
}

static void failing_run(const char *sets, int want_rc, const char *want_msg)
{
	char dir[64], yaml[4096], path[256];
	th_tmpdir(dir, sizeof dir);
	/* sets = "zeta|dt|t1" */
	char z[32], dt[32], t1[32];
	ck_assert_int_eq(sscanf(sets, "%31[^|]|%31[^|]|%31s", z, dt, t1), 3);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 4\ntissue: {lattice: hexagonal, cells: [12, 8], perturb: 0.1}\n"
		 "boundary: {plugin: channel}\n"
		 "forces: [{plugin: area_perimeter, K_P: 0.02, p0: 3.85}, {plugin: active_nematic, "
		 "zeta: %s}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler, dt: %s}\n"
		 "t1: {enabled: %s}\nstages: [{until: 200}]\n"
		 "observers: [{plugin: log, every: 10}, {plugin: mean_velocity, every: 10}, "
		 "{plugin: vtk, every: 50}]\n",
		 z, dt, t1);
	th_run t;
	th_open(&t, yaml, dir);
	int rc = vm_run_execute(t.run, &t.d);
	const char *text = th_diag_text(&t.d);
	ck_assert_msg(rc == want_rc, "rc %d (%s), want %d:\n%s", rc, vm_err_name(rc), want_rc, text);
	ck_assert_msg(strstr(text, want_msg) && strstr(text, "step ") && strstr(text, "t = "),
		      "message:\n%s", text);
	th_close(&t);
	/* the last sound state reads back as a valid mesh, and so does the final state */
	const char *names[] = {"state_last_good.json", "state_final.json"};
	for (int k = 0; k < 2; k++) {
		snprintf(path, sizeof path, "%s/%s", dir, names[k]);
		vm_mesh *m;
		double tt;
		char err[512];
		ck_assert_msg(vm_state_read(path, &m, &tt, err, sizeof err) == VM_OK, "%s: %s",
			      names[k], err);
		vm_mesh_free(m);
	}
	no_nan_in(dir);
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	ck_assert_int_eq(system(cmd), 0);
}

START_TEST(watchdog_tangled_mesh)
{
	/* activity far too high with no T1s: a vertex crosses a junction */
	failing_run("3|0.01|false", VM_EMESH, "mesh watchdog");
}
END_TEST

START_TEST(blow_up_large_dt)
{
	/* dt far beyond stability: stopped at the first non-finite value or broken cell */
	failing_run("0.1|1|true", VM_ENUMERIC, "unstable");
}
END_TEST

int main(void)
{
	const char *s = getenv("VMFLOW_SOURCE_DIR");
	snprintf(srcdir, sizeof srcdir, "%s", s ? s : "..");
	Suite *su = suite_create("hostile");
	TCase *tc = tcase_create("hostile");
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, bad_states);
	tcase_add_test(tc, watchdog_unit);
	tcase_add_test(tc, watchdog_tangled_mesh);
	tcase_add_test(tc, blow_up_large_dt);
	suite_add_tcase(su, tc);
	return th_main(su);
}
