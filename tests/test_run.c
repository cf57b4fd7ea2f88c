/* The run loop: relaxation, determinism, stages, state files, interruption. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"

#define PASSIVE(seed, extra)                                                               \
	"vmflow: 1\nseed: " #seed "\n"                                                     \
	"tissue: {lattice: hexagonal, cells: [8, 8], perturb: 0.1}\n"                      \
	"boundary: {plugin: periodic}\n"                                                   \
	"forces: [{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}]\n"         \
	"dissipation: {plugin: substrate, xi: 1}\n"                                        \
	"integrator: {plugin: euler, dt: 0.01}\n" extra

START_TEST(relaxation_lowers_energy)
{
	th_run t;
	th_open(&t, PASSIVE(4, "stages: [{until: 20}]\n"), NULL);
	double e_prev = th_eval(&t), e0 = e_prev;
	for (int k = 0; k < 2000; k++) {
		ck_assert_int_eq(vm_run_advance(t.run, &t.d), VM_OK);
		/* the energy of a step is E(x_k) evaluated inside it */
		double e = t.ctx->energy;
		ck_assert_msg(e <= e_prev + 1e-15, "E rose at step %d: %.17g -> %.17g", k, e_prev, e);
		e_prev = e;
	}
	ck_assert_double_lt(e_prev, 0.5 * e0);
	th_close(&t);
}
END_TEST

static void final_positions(const char *yaml, double **x, int *n)
{
	th_run t;
	th_open(&t, yaml, NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	*n = 2 * t.m->nv;
	*x = malloc(*n * sizeof(double));
	memcpy(*x, t.m->x, *n * sizeof(double));
	th_close(&t);
}

START_TEST(same_seed_same_trajectory)
{
	double *a, *b, *c;
	int n;
	final_positions(PASSIVE(11, "stages: [{until: 5}]\n"), &a, &n);
	final_positions(PASSIVE(11, "stages: [{until: 5}]\n"), &b, &n);
	final_positions(PASSIVE(12, "stages: [{until: 5}]\n"), &c, &n);
	ck_assert_int_eq(memcmp(a, b, n * sizeof(double)), 0);
	ck_assert_int_ne(memcmp(a, c, n * sizeof(double)), 0);
	free(a);
	free(b);
	free(c);
}
END_TEST

START_TEST(stage_overrides_apply)
{
	/* stage b doubles K_A and K_P: at its first step the positions are those of the run
	 * without stage b at t = 1, so its energy is exactly twice theirs */
	th_run t;
	th_open(&t,
		PASSIVE(3, "stages:\n  - {name: a, until: 1}\n"
			   "  - {name: b, until: 1.01, set: {forces.0.K_P: 0.04, forces.0.K_A: 2}}\n"),
		NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(t.ctx->step, 101);
	ck_assert_double_eq_tol(t.ctx->t, 1.01, 1e-12);
	ck_assert_str_eq(t.ctx->stage_name, "b");
	double e_stage = t.ctx->energy; /* E at t = 1.00 under stage b's parameters */
	th_close(&t);

	th_run u;
	th_open(&u, PASSIVE(3, "stages: [{until: 1}]\n"), NULL);
	ck_assert_int_eq(vm_run_execute(u.run, &u.d), VM_OK);
	double e_base = th_eval(&u);
	th_close(&u);
	ck_assert_double_eq_tol(e_stage, 2 * e_base, 1e-12 * e_base);
}
END_TEST

START_TEST(state_round_trip)
{
	th_run t;
	th_open(&t, PASSIVE(8, "stages: [{until: 2}]\n"), NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	th_eval(&t);
	char dir[64], path[128];
	th_tmpdir(dir, sizeof dir);
	snprintf(path, sizeof path, "%s/s.json", dir);
	t.m->cell_type[3] = 2;
	t.m->fixed[5] = 1;
	ck_assert_int_eq(vm_state_write(path, t.m, 2.0, 1), VM_OK);
	vm_mesh *m;
	double time;
	char err[512];
	ck_assert_msg(vm_state_read(path, &m, &time, err, sizeof err) == VM_OK, "%s", err);
	ck_assert_double_eq(time, 2.0);
	ck_assert_int_eq(m->nv, t.m->nv);
	ck_assert_int_eq(m->nc, t.m->nc);
	ck_assert_int_eq(m->ne, t.m->ne);
	ck_assert_int_eq(memcmp(m->x, t.m->x, 2 * m->nv * sizeof(double)), 0);
	ck_assert_int_eq(memcmp(m->f, t.m->f, 2 * m->nv * sizeof(double)), 0);
	ck_assert_int_eq(memcmp(m->v, t.m->v, 2 * m->nv * sizeof(double)), 0);
	ck_assert_int_eq(memcmp(m->fixed, t.m->fixed, m->nv), 0);
	ck_assert_int_eq(memcmp(m->cell_type, t.m->cell_type, m->nc * sizeof(int)), 0);
	for (int c = 0; c < m->nc; c++) {
		ck_assert_int_eq(m->cell_nv[c], t.m->cell_nv[c]);
		ck_assert_int_eq(memcmp(vm_cell_verts(m, c), vm_cell_verts(t.m, c),
					m->cell_nv[c] * sizeof(int)), 0);
	}
	ck_assert(m->box.lx == t.m->box.lx && m->box.ly == t.m->box.ly);
	ck_assert_int_eq(m->box.periodic_x, 1);
	ck_assert_int_eq(m->ntypes, 3);
	vm_mesh_free(m);
	unlink(path);
	rmdir(dir);
	th_close(&t);
}
END_TEST

START_TEST(run_from_state_continues)
{
	/* running 0 -> 2 equals running 0 -> 1, saving, and running 1 -> 2 from the file */
	double *a, *b;
	int n;
	final_positions(PASSIVE(21, "stages: [{until: 2}]\n"), &a, &n);
	char dir[64], path[128];
	th_tmpdir(dir, sizeof dir);
	snprintf(path, sizeof path, "%s/mid.json", dir);
	th_run t;
	th_open(&t, PASSIVE(21, "stages: [{until: 1}]\n"), NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(vm_state_write(path, t.m, t.ctx->t, 0), VM_OK);
	th_close(&t);
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {state: %s}\nboundary: {plugin: periodic}\n"
		 "forces: [{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}]\n"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nstages: [{until: 2}]\n",
		 path);
	th_open(&t, yaml, NULL);
	ck_assert_double_eq(t.ctx->t, 1.0);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	b = t.m->x;
	for (int i = 0; i < n; i++)
		ck_assert_double_eq_tol(a[i], b[i], 1e-12);
	th_close(&t);
	free(a);
	unlink(path);
	rmdir(dir);
}
END_TEST

START_TEST(interrupt_writes_final_state)
{
	char dir[64], path[256];
	th_tmpdir(dir, sizeof dir);
	th_run t;
	memset(&t, 0, sizeof t);
	t.reg = vm_registry_new();
	t.pl = th_load(PASSIVE(2, "stages: [{until: 1000}]\nobservers: [{plugin: log, every: 10}]\n"),
		       t.reg, &t.d, t.file, sizeof t.file);
	ck_assert_ptr_nonnull(t.pl);
	volatile sig_atomic_t stop = 1; /* already asked to stop: one step, then out */
	vm_run_opts o = {.outdir = dir, .stop = &stop};
	ck_assert_int_eq(vm_run_create(&t.run, t.pl, &o, &t.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_EINTERRUPT);
	ck_assert_int_eq(vm_run_ctx(t.run)->step, 1);
	snprintf(path, sizeof path, "%s/state_final.json", dir);
	vm_mesh *m;
	double time;
	char err[256];
	ck_assert_msg(vm_state_read(path, &m, &time, err, sizeof err) == VM_OK, "%s", err);
	ck_assert_double_eq_tol(time, 0.01, 1e-15);
	vm_mesh_free(m);
	snprintf(path, sizeof path, "%s/log.csv", dir);
	int lines = th_count_lines(path);
	ck_assert_int_eq(lines, 3); /* header, t = 0, the final sample at t = 0.01 */
	th_close(&t);
}
END_TEST

START_TEST(whole_steps_rule)
{
	/* one rule for stages, intervals and the sampling grid: relative to the steps */
	double n;
	ck_assert(vm_steps_whole(6e5, 0.01, &n));
	ck_assert_double_eq(n, 6e7);
	ck_assert(vm_steps_whole(0.3, 0.1, &n)); /* 2.9999999999999996 */
	ck_assert_double_eq(n, 3);
	ck_assert(vm_steps_whole(168.64, 0.16, &n));
	ck_assert_double_eq(n, 1054);
	ck_assert(!vm_steps_whole(168.6, 0.16, &n)); /* 1053.75 */
	ck_assert(!vm_steps_whole(1, 0.3, &n));
	ck_assert_double_eq(n, 3);
	ck_assert(!vm_steps_whole(1, 2, NULL));      /* half a step */
	ck_assert(vm_steps_whole(0, 0.01, &n));      /* zero steps: callers ask for >= 1 */
	ck_assert_double_eq(n, 0);
	/* a millionth of a step off: a mistake at a thousand steps, rounding at 1e10 */
	ck_assert(!vm_steps_whole(1000.000001 * 0.01, 0.01, NULL));
	ck_assert(vm_steps_whole((1e10 + 1e-6) * 0.01, 0.01, NULL));
}
END_TEST

START_TEST(observers_sample_far_from_t0)
{
	/* At t = 1e8 the times t0 + k dt are rounded to ~1e-8, more than a millionth of a
	 * step of 0.01: an observer every 10 steps still samples every 10 steps. */
	char dir[64], out[128], path[256], yaml[2048];
	th_tmpdir(dir, sizeof dir);
	snprintf(path, sizeof path, "%s/far.json", dir);
	snprintf(out, sizeof out, "%s/out", dir);
	th_run t;
	th_open(&t, PASSIVE(5, "stages: [{until: 0.1}]\n"), NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(vm_state_write(path, t.m, 1e8, 0), VM_OK);
	th_close(&t);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {state: %s}\nboundary: {plugin: periodic}\n"
		 "forces: [{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}]\n"
		 "dissipation: {plugin: substrate, xi: 1}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nstages: [{until: 100000002}]\n"
		 "observers: [{plugin: log, every: 10}]\n",
		 path);
	th_open(&t, yaml, out);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(t.ctx->step, 200);
	th_close(&t);
	snprintf(path, sizeof path, "%s/log.csv", out);
	int lines = th_count_lines(path);
	ck_assert_int_eq(lines, 1 + 21); /* header, t0 and every 10th of 200 steps */
}
END_TEST

START_TEST(resume_keeps_stage_start)
{
	/* stopped in its second stage, a run resumes with that stage's start, t = 1, not the
	 * time it stopped at (the stage start owns the stage's times, the checkpoint's when
	 * resuming), and ends where an uninterrupted run ends, bit for bit */
	const char *yaml = PASSIVE(31, "stages: [{name: a, until: 1}, {name: b, until: 2}]\n");
	double *a;
	int n;
	final_positions(yaml, &a, &n);
	char dir[64], out[128];
	th_tmpdir(dir, sizeof dir);
	snprintf(out, sizeof out, "%s/run", dir);
	th_run t;
	th_run_into(&t, yaml, out, 150, 0);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(t.ctx->step, 150);
	th_close(&t);
	th_run_into(&t, yaml, out, 0, 1);
	ck_assert_int_eq(t.ctx->stage, 1);
	ck_assert_double_eq(t.ctx->stage_t0, 1.0);
	ck_assert_double_eq_tol(t.ctx->t, 1.5, 1e-12);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(t.ctx->step, 200);
	ck_assert_int_eq(memcmp(a, t.m->x, n * sizeof(double)), 0);
	th_close(&t);
	free(a);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("run");
	TCase *tc = tcase_create("run");
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, relaxation_lowers_energy);
	tcase_add_test(tc, same_seed_same_trajectory);
	tcase_add_test(tc, stage_overrides_apply);
	tcase_add_test(tc, state_round_trip);
	tcase_add_test(tc, run_from_state_continues);
	tcase_add_test(tc, interrupt_writes_final_state);
	tcase_add_test(tc, whole_steps_rule);
	tcase_add_test(tc, observers_sample_far_from_t0);
	tcase_add_test(tc, resume_keeps_stage_start);
	suite_add_tcase(s, tc);
	return th_main(s);
}
