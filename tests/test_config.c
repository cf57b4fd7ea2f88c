/* YAML pipelines: every bad-input case in tests/data/bad gives its diagnostic; good files
 * resolve with defaults filled in; --set overrides; the resolved file loads again. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"

static char srcdir[4096];

static void run_bad_case(const char *path)
{
	FILE *f = fopen(path, "r");
	ck_assert_ptr_nonnull(f);
	char line[1024], expect[16][1024], *sets[16];
	int ne = 0, ns = 0;
	while (fgets(line, sizeof line, f)) {
		line[strcspn(line, "\n")] = 0;
		if (!strncmp(line, "# expect: ", 10) && ne < 16) {
			/* FILE stands for the case's own path */
			char *p = strstr(line + 10, "FILE");
			if (p)
				snprintf(expect[ne++], 1024, "%.*s%s%s", (int)(p - line - 10), line + 10,
					 path, p + 4);
			else
				snprintf(expect[ne++], 1024, "%s", line + 10);
		} else if (!strncmp(line, "# set: ", 7) && ns < 16) {
			sets[ns++] = strdup(line + 7);
		}
	}
	fclose(f);
	ck_assert_msg(ne > 0, "%s has no '# expect:' line", path);
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	vm_pipeline *pl = vm_pipeline_load(path, (const char *const *)sets, ns, reg, &d);
	ck_assert_msg(pl == NULL, "%s: loaded although it is bad", path);
	const char *text = th_diag_text(&d);
	for (int i = 0; i < ne; i++)
		ck_assert_msg(strstr(text, expect[i]), "%s:\n  expected: %s\n  got:\n%s", path,
			      expect[i], text);
	/* every error once: a mistake in what the stages share is not repeated per stage */
	for (int i = 0; i < d.n; i++)
		for (int j = 0; j < i; j++)
			ck_assert_msg(strcmp(d.msg[i], d.msg[j]), "%s: reported twice: %s", path,
				      d.msg[i]);
	for (int i = 0; i < ns; i++)
		free(sets[i]);
	vm_diag_free(&d);
	vm_registry_free(reg);
}

START_TEST(bad_inputs)
{
	char dir[4200];
	snprintf(dir, sizeof dir, "%s/tests/data/bad", srcdir);
	DIR *dd = opendir(dir);
	ck_assert_ptr_nonnull(dd);
	struct dirent *e;
	int n = 0;
	while ((e = readdir(dd))) {
		size_t l = strlen(e->d_name);
		if (l < 6 || strcmp(e->d_name + l - 5, ".yaml"))
			continue;
		char path[8400];
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		run_bad_case(path);
		n++;
	}
	closedir(dd);
	ck_assert_int_ge(n, 20);
}
END_TEST

static const char *good =
	"vmflow: 1\n"
	"tissue: {lattice: hexagonal, cells: [6, 6]}\n"
	"boundary: {plugin: periodic}\n"
	"forces: [{plugin: area_perimeter, p0: 3.9}]\n"
	"dissipation: {plugin: substrate}\n"
	"integrator: {plugin: euler}\n"
	"stages: [{until: 1}, {duration: 2, set: {dissipation.xi: 2}}]\n";

START_TEST(defaults_resolved)
{
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	char file[256];
	vm_pipeline *pl = th_load(good, reg, &d, file, sizeof file);
	ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
	ck_assert_int_eq(pl->nstages, 2);
	ck_assert_double_eq(pl->stages[1].until, 3);
	ck_assert_int_eq(pl->seed, 1);
	ck_assert_double_eq(pl->tissue.perturb, 0.1);
	ck_assert_double_eq(pl->stages[0].integrator.dt, 0.01);
	ck_assert_double_eq(pl->stages[0].t1.threshold, 0.01);
	ck_assert_double_eq(pl->stages[0].t1.new_length, 0.011);
	ck_assert_double_eq(*(double *)pl->stages[0].dissipation.cfg, 1);
	ck_assert_double_eq(*(double *)pl->stages[1].dissipation.cfg, 2);
	/* defaults appear in the resolved tree */
	vm_node *f0 = vm_map_get(pl->root, "forces")->kid[0];
	ck_assert_str_eq(vm_map_get(f0, "K_P")->text, "0.02");
	ck_assert_str_eq(vm_map_get(vm_map_get(pl->root, "t1"), "new_length")->text, "0.011");
	/* the resolved file loads again to the same plugin configs */
	char out[300];
	snprintf(out, sizeof out, "%s.resolved.yaml", file);
	ck_assert_int_eq(vm_pipeline_write_resolved(pl, out), VM_OK);
	vm_pipeline *p2 = vm_pipeline_load(out, NULL, 0, reg, &d);
	ck_assert_msg(p2 != NULL, "%s", th_diag_text(&d));
	for (int s = 0; s < 2; s++) {
		ck_assert_str_eq(p2->stages[s].forces[0].canon, pl->stages[s].forces[0].canon);
		ck_assert_str_eq(p2->stages[s].dissipation.canon, pl->stages[s].dissipation.canon);
	}
	vm_pipeline_free(p2);
	vm_pipeline_free(pl);
	unlink(out);
	unlink(file);
	vm_diag_free(&d);
	vm_registry_free(reg);
}
END_TEST

START_TEST(set_overrides)
{
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	char file[256];
	vm_pipeline *pl = th_load(good, reg, &d, file, sizeof file);
	ck_assert_ptr_nonnull(pl);
	vm_pipeline_free(pl);
	const char *sets[] = {"seed=77", "tissue.cells=[8, 4]", "forces.0.K_P=0.5",
			      "integrator={plugin: euler, dt: 0.005}"};
	pl = vm_pipeline_load(file, sets, 4, reg, &d);
	ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
	ck_assert_int_eq(pl->seed, 77);
	ck_assert_int_eq(pl->tissue.nx, 8);
	ck_assert_int_eq(pl->tissue.ny, 4);
	ck_assert_double_eq(pl->stages[0].integrator.dt, 0.005);
	ck_assert_str_eq(vm_map_get(vm_map_get(pl->root, "forces")->kid[0], "K_P")->text, "0.5");
	vm_pipeline_free(pl);
	/* a bad --set value is reported at --set */
	const char *bad[] = {"forces.0.K_P=-3"};
	pl = vm_pipeline_load(file, bad, 1, reg, &d);
	ck_assert_ptr_null(pl);
	ck_assert_ptr_nonnull(strstr(th_diag_text(&d), "--set:1:1: error: forces[0].K_P: -3 is out of range"));
	vm_diag_free(&d);
	unlink(file);
	vm_registry_free(reg);
}
END_TEST

/* the one key-path grammar (--set, stage set:, and the sweep's set:, vary: and cases:, whose
 * refusals tests/sweep_hostile.sh checks against the set_path_* cases in tests/data/bad) */
START_TEST(key_paths)
{
	static const char *const ok_paths[] = {"seed", "forces.0.K_P", "forces.10.zeta", "_x.a1",
					   "stages.0.set.dissipation.xi", "0", NULL};
	static const char *const bad[] = {"", ".seed", "seed.", "seed..x", "forces. 0", "a-b",
					  "1a", "forces.01", "00", "forces.0x1", "forces.0.K P",
					  "forces.-1", NULL};
	char err[1024], longest[VM_KEY_PATH_MAX + 2];
	for (int i = 0; ok_paths[i]; i++)
		ck_assert_msg(vm_key_path_ok(ok_paths[i], err, sizeof err), "'%s' refused: %s",
			      ok_paths[i], err);
	for (int i = 0; bad[i]; i++) {
		err[0] = 0;
		ck_assert_msg(!vm_key_path_ok(bad[i], err, sizeof err), "'%s' taken", bad[i]);
		ck_assert_msg(err[0], "'%s' refused without a reason", bad[i]);
	}
	memset(longest, 'a', VM_KEY_PATH_MAX);
	longest[VM_KEY_PATH_MAX] = 0;
	ck_assert(vm_key_path_ok(longest, err, sizeof err));
	strcat(longest, "a");
	ck_assert(!vm_key_path_ok(longest, err, sizeof err));
	ck_assert_str_eq(err, "key path longer than 255 characters");
}
END_TEST

int main(void)
{
	const char *s = getenv("VMFLOW_SOURCE_DIR");
	snprintf(srcdir, sizeof srcdir, "%s", s ? s : "..");
	Suite *su = suite_create("config");
	TCase *tc = tcase_create("config");
	tcase_add_test(tc, bad_inputs);
	tcase_add_test(tc, defaults_resolved);
	tcase_add_test(tc, set_overrides);
	tcase_add_test(tc, key_paths);
	suite_add_tcase(su, tc);
	return th_main(su);
}
