/* Plugin loading errors, and a conformance pass over every built plugin. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"

static char testplug[4096];

static void expect_load_error(const char *file, const char *want)
{
	vm_registry *r = vm_registry_new();
	char path[4300], err[2048];
	snprintf(path, sizeof path, "%s/%s", testplug, file);
	const vm_plugin *p;
	ck_assert_int_ne(vm_registry_load_file(r, path, &p, err, sizeof err), VM_OK);
	ck_assert_msg(strstr(err, path) && strstr(err, want), "%s: got '%s'", file, err);
	ck_assert_ptr_null(strchr(err, '\n')); /* one line */
	vm_registry_free(r);
}

START_TEST(load_errors)
{
	char notso[4300];
	snprintf(notso, sizeof notso, "%s/notso.so", testplug);
	FILE *f = fopen(notso, "w");
	fputs("this is not an ELF file\n", f);
	fclose(f);
	expect_load_error("notso.so", "cannot load plugin");
	expect_load_error("nosym.so", "no symbol 'vmflow_plugin_entry'");
	char want[128];
	snprintf(want, sizeof want, "plugin built for vmflow ABI %d.%d; this vmflow has ABI %d.%d",
		 VM_ABI_MAJOR, VM_ABI_MINOR + 1, VM_ABI_MAJOR, VM_ABI_MINOR);
	expect_load_error("newabi.so", want);
	snprintf(want, sizeof want, "plugin built for vmflow ABI %d.0", VM_ABI_MAJOR + 1);
	expect_load_error("badmajor.so", want);
	/* a plugin of the ABI before: its author is told what to change */
	snprintf(want, sizeof want, "plugin built for vmflow ABI 1.4; this vmflow has ABI %d.%d "
		 "(rebuild the plugin against this vmflow; docs/plugin-guide.md, \"From ABI 1 "
		 "to 2\"", VM_ABI_MAJOR, VM_ABI_MINOR);
	expect_load_error("oldabi.so", want);
	expect_load_error("nocompute.so", "energy plugin 'nocompute' has no compute or cell_forces function");
	expect_load_error("atonly.so", "boundary plugin 'atonly' has confine_at but no confine "
			  "function");
	unlink(notso);
}
END_TEST

/* A plugin built for ABI 2.0 loads; what sits in the slots that 2.1 and 2.2 took from
 * `reserved` (the noise and confine hooks) and the flags 2.1 added are not believed. */
START_TEST(abi20_loads)
{
	vm_registry *r = vm_registry_new();
	char path[4300], err[2048];
	snprintf(path, sizeof path, "%s/abi20.so", testplug);
	const vm_plugin *p;
	ck_assert_msg(vm_registry_load_file(r, path, &p, err, sizeof err) == VM_OK, "%s", err);
	ck_assert_int_eq(p->abi_minor, 0);
	ck_assert_ptr_null(p->noise);
	ck_assert_ptr_null(p->confine);
	ck_assert_ptr_null(p->check_ctx);
	ck_assert_ptr_null(p->prepare_ctx);
	ck_assert_ptr_null(p->confine_at);
	ck_assert_uint_eq(p->flags, 0);
	ck_assert_ptr_nonnull(p->solve);
	/* the same settled copy again, by name too */
	const vm_plugin *again;
	ck_assert_int_eq(vm_registry_load_file(r, path, &again, err, sizeof err), VM_OK);
	ck_assert_ptr_eq(again, p);
	ck_assert_ptr_null(again->check_ctx);
	vm_registry_free(r);
}
END_TEST

/* A run of one abi23 force (tests/plugins/abi23.c) with SET in its entry: NULL and the
 * diagnostics in err when it does not load. */
static vm_pipeline *abi23_load(vm_registry *reg, const char *set, vm_diag *d, char *file)
{
	char yaml[1024];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
		 "boundary: {plugin: periodic}\nforces: [{plugin: abi23%s}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
		 "stages: [{until: 1}]\n",
		 set);
	return th_load(yaml, reg, d, file, 256);
}

/* ABI 2.3's choice parameters: an index delivered, -1 for an optional one absent, the
 * resolved pipeline keeps the text; a value off the list is refused at file:line:col
 * naming the choices; check_ctx reports through host->error. */
START_TEST(choices_and_check_ctx)
{
	setenv("VMFLOW_PLUGIN_PATH", testplug, 1);
	vm_registry *reg = vm_registry_new();
	char file[256];
	struct {
		const char *set;
		double fx, fy;
	} ok[] = {{"", 1, -1}, {", mode: two, side: right", 2, 1}, {", mode: zero", 0, -1},
		  {", side: left, gain: 3", 3, 0}};
	for (size_t k = 0; k < sizeof ok / sizeof ok[0]; k++) {
		vm_diag d = {0};
		vm_pipeline *pl = abi23_load(reg, ok[k].set, &d, file);
		ck_assert_msg(pl != NULL, "'%s': %s", ok[k].set, th_diag_text(&d));
		vm_run *run;
		vm_run_opts o = {0};
		ck_assert_int_eq(vm_run_create(&run, pl, &o, &d), VM_OK);
		ck_assert_msg(vm_run_eval(run, &d) == VM_OK, "%s", th_diag_text(&d));
		double e = vm_run_ctx(run)->energy;
		const vm_mesh *m = vm_run_mesh(run);
		ck_assert_msg(m->f[0] == ok[k].fx && m->f[1] == ok[k].fy && e == 0,
			      "'%s': f = (%g, %g), E = %g", ok[k].set, m->f[0], m->f[1], e);
		vm_run_free(run);
		vm_pipeline_free(pl);
		vm_diag_free(&d);
		unlink(file);
	}
	struct {
		const char *set, *want;
	} bad[] = {
		{", mode: tow", ":4:32: error: forces[0].mode: 'tow' is not one of: zero, one, two "
			       "(did you mean 'two'?)"},
		{", side: [left]", "forces[0].side: expected a string, got a list"},
		{", mode: zero, gain: 2", ":4:10: error: forces[0] (plugin abi23): gain 2 means "
					  "nothing with mode zero"},
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		vm_diag d = {0};
		vm_pipeline *pl = abi23_load(reg, bad[k].set, &d, file);
		const char *t = th_diag_text(&d);
		ck_assert_msg(pl == NULL && strstr(t, bad[k].want), "'%s': %s", bad[k].set, t);
		vm_diag_free(&d);
		unlink(file);
	}
	vm_registry_free(reg);
	unsetenv("VMFLOW_PLUGIN_PATH");
}
END_TEST

/* The check of ABI 2.0, a message into a buffer, still runs (prescribed.c has it), and
 * its message reaches the user as check_ctx's does. */
START_TEST(old_check_still_called)
{
	setenv("VMFLOW_PLUGIN_PATH", testplug, 1);
	vm_registry *reg = vm_registry_new();
	char file[256];
	vm_diag d = {0};
	vm_pipeline *pl = th_load("vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
				  "boundary: {plugin: periodic}\nforces: []\n"
				  "dissipation: {plugin: prescribed, sigma: 0.5}\n"
				  "integrator: {plugin: euler}\nstages: [{until: 1}]\n",
				  reg, &d, file, sizeof file);
	const char *t = th_diag_text(&d);
	ck_assert_msg(pl == NULL && strstr(t, ":5:14: error: dissipation (plugin prescribed): "
					  "sigma 0.5 means nothing in mode uniform"),
		      "%s", t);
	vm_diag_free(&d);
	unlink(file);
	vm_registry_free(reg);
	unsetenv("VMFLOW_PLUGIN_PATH");
}
END_TEST

/* A force plugin that writes into *energy is stopped, named (a force has no energy). */
START_TEST(force_energy_refused)
{
	setenv("VMFLOW_PLUGIN_PATH", testplug, 1);
	vm_registry *reg = vm_registry_new();
	char file[256];
	vm_diag d = {0};
	vm_pipeline *pl = abi23_load(reg, ", leak: true", &d, file);
	ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
	vm_run *run;
	vm_run_opts o = {0};
	int rc = vm_run_create(&run, pl, &o, &d);
	if (rc == VM_OK) {
		rc = vm_run_eval(run, &d);
		vm_run_free(run);
	}
	const char *t = th_diag_text(&d);
	ck_assert_msg(rc != VM_OK && strstr(t, "the force plugin abi23 changed *energy (to 1): a "
					  "force has no energy"),
		      "%d: %s", rc, t);
	vm_pipeline_free(pl);
	vm_diag_free(&d);
	unlink(file);
	vm_registry_free(reg);
	unsetenv("VMFLOW_PLUGIN_PATH");
}
END_TEST

/* ABI 2.3's prepare_ctx is called instead of prepare, with the ctx and before the mesh;
 * its error goes through host->error and names the plugin. A plugin with prepare alone
 * still has it called. */
START_TEST(prepare_ctx_called)
{
	setenv("VMFLOW_PLUGIN_PATH", testplug, 1);
	vm_registry *reg = vm_registry_new();
	char file[256];
	for (int refuse = 0; refuse < 2; refuse++) {
		vm_diag d = {0};
		char yaml[1024];
		snprintf(yaml, sizeof yaml,
			 "vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
			 "boundary: {plugin: prepctx, rows: 2, refuse: %s}\n"
			 "forces: [{plugin: area_perimeter}]\n"
			 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
			 "stages: [{until: 1}]\n",
			 refuse ? "true" : "false");
		vm_pipeline *pl = th_load(yaml, reg, &d, file, sizeof file);
		ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
		vm_run *run;
		vm_run_opts o = {0};
		int rc = vm_run_create(&run, pl, &o, &d);
		if (refuse) {
			const char *t = th_diag_text(&d);
			ck_assert_msg(rc != VM_OK && strstr(t, ":3:11: error: boundary (plugin "
							  "prepctx) prepare failed") &&
					      strstr(t, "refusing in prepare_ctx"),
				      "%s", t);
		} else {
			ck_assert_msg(rc == VM_OK, "%s", th_diag_text(&d));
			/* 6 x (6 + 2) cells: prepare_ctx's rows, not prepare's 100 */
			ck_assert_int_eq(vm_run_mesh(run)->nc, 48);
			vm_run_free(run);
		}
		vm_pipeline_free(pl);
		vm_diag_free(&d);
		unlink(file);
	}
	/* ABI 2.0's prepare, without the ctx, still runs (prepold.c: two rows more) */
	vm_diag d = {0};
	vm_pipeline *pl = th_load("vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
				  "boundary: {plugin: prepold}\nforces: [{plugin: area_perimeter}]\n"
				  "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
				  "stages: [{until: 1}]\n",
				  reg, &d, file, sizeof file);
	ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
	vm_run *run;
	vm_run_opts o = {0};
	ck_assert_msg(vm_run_create(&run, pl, &o, &d) == VM_OK, "%s", th_diag_text(&d));
	ck_assert_int_eq(vm_run_mesh(run)->nc, 48);
	vm_run_free(run);
	vm_pipeline_free(pl);
	vm_diag_free(&d);
	unlink(file);
	vm_registry_free(reg);
	unsetenv("VMFLOW_PLUGIN_PATH");
}
END_TEST

START_TEST(unknown_name)
{
	vm_registry *r = vm_registry_new();
	const vm_plugin *p;
	char err[2048];
	ck_assert_int_eq(vm_registry_get(r, "area_perimetr", &p, NULL, err, sizeof err),
			 VM_ENOTFOUND);
	ck_assert_ptr_nonnull(strstr(err, "unknown plugin 'area_perimetr' (did you mean "
					  "'area_perimeter'?)"));
	vm_registry_free(r);
}
END_TEST

START_TEST(init_failure_names_plugin)
{
	setenv("VMFLOW_PLUGIN_PATH", testplug, 1);
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	char file[256];
	vm_pipeline *pl = th_load("vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
				  "boundary: {plugin: periodic}\nforces: [{plugin: failinit}]\n"
				  "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
				  "stages: [{until: 1}]\n",
				  reg, &d, file, sizeof file);
	ck_assert_msg(pl != NULL, "%s", th_diag_text(&d));
	vm_run *run;
	vm_run_opts o = {0};
	ck_assert_int_ne(vm_run_create(&run, pl, &o, &d), VM_OK);
	const char *t = th_diag_text(&d);
	ck_assert_msg(strstr(t, ":4:10: error: forces[0] (plugin failinit) init failed") &&
			      strstr(t, "refusing on purpose"),
		      "%s", t);
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	unlink(file);
	unsetenv("VMFLOW_PLUGIN_PATH");
}
END_TEST

/* Every plugin of the build: descriptor fields, defaults valid, and for energies
 * force = -grad E by finite differences; for forces, no net force. */
START_TEST(conformance)
{
	vm_registry *r = vm_registry_new();
	const char *const *names;
	int n = vm_registry_list(r, &names);
	ck_assert_int_ge(n, 7);
	char **copy = calloc(n, sizeof(char *));
	for (int i = 0; i < n; i++)
		copy[i] = strdup(names[i]);
	int checked_energy = 0;
	for (int i = 0; i < n; i++) {
		const vm_plugin *p;
		char err[2048];
		ck_assert_msg(vm_registry_get(r, copy[i], &p, NULL, err, sizeof err) == VM_OK, "%s",
			      err);
		ck_assert_str_eq(p->name, copy[i]);
		ck_assert_int_eq(p->abi_major, VM_ABI_MAJOR);
		ck_assert_uint_ge(p->size, offsetof(vm_plugin, reserved));
		ck_assert(strlen(p->doc) > 10 && !strchr(p->doc, '\n'));
		void *cfg = calloc(1, p->config_size + 1);
		for (int k = 0; k < p->nparams; k++) {
			const vm_param *q = &p->params[k];
			ck_assert_msg(q->doc && strlen(q->doc) > 3, "%s.%s: no doc", p->name, q->name);
			if (!q->def)
				continue;
			vm_diag d = {0};
			vm_node *v = vm_node_parse("<default>", q->def, &d);
			ck_assert_ptr_nonnull(v);
			ck_assert_msg(vm_param_parse(q, v, cfg, err, sizeof err) == 0,
				      "%s.%s: default '%s' invalid: %s", p->name, q->name, q->def, err);
			vm_node_free(v);
		}
		free(cfg);
		if (p->kind != VM_KIND_ENERGY && p->kind != VM_KIND_FORCE)
			continue;
		/* required numbers get 0.1 (clamped into their range) */
		char extra[512] = "";
		for (int k = 0; k < p->nparams; k++) {
			const vm_param *q = &p->params[k];
			if (q->def || (q->flags & VM_PARAM_OPTIONAL))
				continue;
			ck_assert_msg(q->type == VM_PARAM_DOUBLE || q->type == VM_PARAM_TYPED,
				      "%s.%s: conformance cannot fill this required parameter", p->name,
				      q->name);
			double v = q->min > 0.1 ? q->min : q->max < 0.1 ? q->max : 0.1;
			snprintf(extra + strlen(extra), sizeof extra - strlen(extra), ", %s: %g",
				 q->name, v);
		}
		char yaml[1024];
		snprintf(yaml, sizeof yaml,
			 "vmflow: 1\nseed: 5\ntissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.25}\n"
			 "boundary: {plugin: periodic}\nforces: [{plugin: %s%s}]\n"
			 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
			 "stages: [{until: 1}]\n",
			 p->name, extra);
		th_run t;
		th_open(&t, yaml, NULL);
		int nn = 2 * t.m->nv;
		th_eval(&t);
		double *f = malloc(nn * sizeof(double)), sx = 0, sy = 0;
		memcpy(f, t.m->f, nn * sizeof(double));
		double scale = th_max_abs(f, nn) + 1e-300;
		for (int k = 0; k < t.m->nv; k++) {
			sx += f[2 * k];
			sy += f[2 * k + 1];
		}
		if (p->flags & VM_PLUGIN_STOCHASTIC) {
			/* noise has a net force; what it owes is one increment per step: the
			 * same force at every evaluation of the step, finite and not zero */
			th_eval(&t);
			for (int k = 0; k < nn; k++)
				ck_assert_msg(t.m->f[k] == f[k] && isfinite(f[k]),
					      "%s: coordinate %d: %g then %g in one step", p->name,
					      k, f[k], t.m->f[k]);
			ck_assert_msg(scale > 1e-3, "%s: no noise", p->name);
		} else
			ck_assert_msg(fabs(sx) + fabs(sy) < 1e-12 * t.m->nv * scale,
				      "%s: net force %g %g", p->name, sx, sy);
		if (p->kind == VM_KIND_ENERGY) {
			double h = 1e-6, e = 0;
			for (int k = 0; k < nn; k++) {
				double x0 = t.m->x[k];
				t.m->x[k] = x0 + h;
				double ep = th_eval(&t);
				t.m->x[k] = x0 - h;
				double em = th_eval(&t);
				t.m->x[k] = x0;
				double fd = -(ep - em) / (2 * h);
				if (fabs(fd - f[k]) > e)
					e = fabs(fd - f[k]);
			}
			ck_assert_msg(e <= 1e-6 * scale, "%s: FD error %g of %g", p->name, e, scale);
			checked_energy++;
		}
		free(f);
		th_close(&t);
	}
	ck_assert_int_ge(checked_energy, 1);
	for (int i = 0; i < n; i++)
		free(copy[i]);
	free(copy);
	vm_registry_free(r);
}
END_TEST

int main(void)
{
	const char *b = getenv("VMFLOW_BUILD_DIR");
	snprintf(testplug, sizeof testplug, "%s/tests/plugins", b ? b : ".");
	Suite *s = suite_create("plugins");
	TCase *tc = tcase_create("plugins");
	tcase_add_test(tc, load_errors);
	tcase_add_test(tc, abi20_loads);
	tcase_add_test(tc, choices_and_check_ctx);
	tcase_add_test(tc, old_check_still_called);
	tcase_add_test(tc, force_energy_refused);
	tcase_add_test(tc, prepare_ctx_called);
	tcase_add_test(tc, unknown_name);
	tcase_add_test(tc, init_failure_names_plugin);
	tcase_add_test(tc, conformance);
	suite_add_tcase(s, tc);
	return th_main(s);
}
