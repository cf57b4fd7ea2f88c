/* The study's physics: active nematic forces, the three dissipation models, T1s in long
 * active runs, channel walls, stripe types, and the flow that internal dissipation allows. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dlfcn.h>

#include <cholmod.h> /* CHOLMOD_AMD, CHOLMOD_NESDIS: the accounts' ordering methods */

#include "../plugins/dissipation/friction/state_head.h"
#include "helpers.h"
#include "run/run_state.h"
#include "vmflow/t1.h"

static const char *head =
	"vmflow: 1\nseed: %d\ntissue: {lattice: hexagonal, cells: [%d, %d], perturb: 0.1}\n"
	"boundary: {plugin: %s}\n"
	"forces:\n  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
	"  - {plugin: active_nematic, zeta: %g}\n"
	"dissipation: %s\nintegrator: {plugin: euler, dt: 0.01}\n"
	/* under substrate friction a free vertex can be pushed past a wall vertex, where no T1
	 * may repair it (docs/reliability.md): these tests are about forces, solves and
	 * topology, so they carry on through that */
	"watchdog: {on_defect: warn}\n"
	"stages: [{until: %g}]\n";

static void open_scene(th_run *t, int seed, int nx, int ny, const char *bnd, double zeta,
		       const char *diss, double until)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, head, seed, nx, ny, bnd, zeta, diss, until);
	th_open(t, yaml, NULL);
}

/* (M v)_i = xi v_i + eta sum_j (v_i - v_j) over free vertices, v = 0 on fixed ones */
static double residual(const vm_mesh *m, double xi, double eta, const double *f,
		       const double *v)
{
	double rmax = 0, fmax = th_max_abs(f, 2 * m->nv);
	for (int i = 0; i < m->nv; i++) {
		if (m->fixed[i])
			continue;
		for (int k = 0; k < 2; k++) {
			double mv = xi * v[2 * i + k];
			for (int s = 0; s < m->vdeg[i]; s++)
				mv += eta * (v[2 * i + k] - v[2 * m->vnb[3 * i + s] + k]);
			double r = fabs(mv - f[2 * i + k]);
			if (r > rmax)
				rmax = r;
		}
	}
	return rmax / fmax;
}

static void *no_memory(size_t n)
{
	(void)n;
	return NULL;
}

START_TEST(cholmod_out_of_memory_is_said)
{
	/* CHOLMOD out of memory is the machine's, not the run's: VM_ENOMEM (a sweep runs it
	 * again), where it was "M is not positive definite (row -1 ...)" (a failed run, kept
	 * as its result). The friction plugin's CHOLMOD allocates through the
	 * SuiteSparse_config the plugin loaded: made to fail for a factor anew (the topology
	 * hook with the rewired junctions unknown, as after a T1 under update: refactorize) */
	th_run t;
	open_scene(&t, 5, 12, 10, "channel", 0.15, "{plugin: internal, update: refactorize}", 1);
	void *lib = dlopen("libsuitesparseconfig.so.5", RTLD_NOW | RTLD_NOLOAD);
	if (!lib)
		lib = dlopen("libsuitesparseconfig.so", RTLD_NOW | RTLD_NOLOAD);
	ck_assert_msg(lib != NULL, "the plugin's SuiteSparse_config is not loaded: %s", dlerror());
	void *(**mf)(size_t) = dlsym(lib, "SuiteSparse_config"); /* its first member */
	ck_assert_ptr_nonnull(mf);
	vm_run *r = t.run;
	void *(*m0)(size_t) = *mf;
	*mf = no_memory;
	int rc = r->dissipation.slot->p->topology(r->dissipation.state, &r->ctx, NULL, 0);
	*mf = m0;
	dlclose(lib);
	ck_assert_msg(rc == VM_ENOMEM && !strstr(r->err, "positive definite"), "rc %d: %s", rc,
		      r->err);
	/* memory back, the factor is made again */
	ck_assert_int_eq(r->dissipation.slot->p->topology(r->dissipation.state, &r->ctx, NULL, 0),
			 VM_OK);
	th_close(&t);
}
END_TEST

START_TEST(rectangle_extensile)
{
	/* docs/model.md: a 2 x 1 rectangle along x, zeta = 0.1: corner (1, 0.5) feels
	 * (+0.00833, -0.01667); x-extreme vertices pushed outward along x; sum zero. One cell
	 * in an open box, through the run's own right-hand side. */
	char dir[64], state[128], yaml[1024];
	th_tmpdir(dir, sizeof dir);
	snprintf(state, sizeof state, "%s/rect.json", dir);
	FILE *f = fopen(state, "w");
	ck_assert_ptr_nonnull(f);
	fputs("{\"vmflow_state\": 1, \"time\": 0, \"box\": {\"lx\": 10, \"ly\": 10, "
	      "\"periodic_x\": false, \"periodic_y\": false}, \"vertices\": [[-1, -0.5], [1, "
	      "-0.5], [1, 0.5], [-1, 0.5]], \"cells\": [[0, 1, 2, 3]]}\n", f);
	fclose(f);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {state: %s}\nboundary: {plugin: freebox}\nforces:\n"
		 "  - {plugin: active_nematic, zeta: 0.1}\ndissipation: {plugin: substrate}\n"
		 "integrator: {plugin: euler, dt: 0.01}\nstages: [{until: 1}]\n", state);
	char plug[4200];
	snprintf(plug, sizeof plug, "%s/tests/plugins", getenv("VMFLOW_BUILD_DIR"));
	setenv("VMFLOW_PLUGIN_PATH", plug, 1);
	th_run t;
	th_open(&t, yaml, NULL);
	unsetenv("VMFLOW_PLUGIN_PATH");
	th_eval(&t);
	const double *fo = t.m->f;
	ck_assert_double_eq_tol(fo[4], 0.1 / 12, 1e-15);
	ck_assert_double_eq_tol(fo[5], -0.1 / 6, 1e-15);
	ck_assert_double_gt(fo[2], 0); /* (1, -0.5) pushed to +x */
	ck_assert_double_lt(fo[0], 0); /* (-1, -0.5) pushed to -x */
	double sx = fo[0] + fo[2] + fo[4] + fo[6], sy = fo[1] + fo[3] + fo[5] + fo[7];
	ck_assert_double_eq_tol(sx, 0, 1e-16);
	ck_assert_double_eq_tol(sy, 0, 1e-16);
	th_close(&t);
}
END_TEST

START_TEST(active_sums_per_cell)
{
	/* every cell's active forces sum to zero: with one active cell, the total is zero */
	th_run t;
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 4\ntissue: {lattice: hexagonal, cells: [8, 8], perturb: 0.3}\n"
		 "boundary: {plugin: periodic}\nforces: [{plugin: active_nematic, zeta: [0, 1]}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
		 "stages: [{until: 1}]\n");
	th_open(&t, yaml, NULL);
	for (int c = 0; c < t.m->nc; c++) {
		for (int k = 0; k < t.m->nc; k++)
			t.m->cell_type[k] = k == c;
		t.m->ntypes = 2;
		th_eval(&t);
		double sx = 0, sy = 0, mx = th_max_abs(t.m->f, 2 * t.m->nv);
		for (int i = 0; i < t.m->nv; i++) {
			sx += t.m->f[2 * i];
			sy += t.m->f[2 * i + 1];
		}
		ck_assert_double_gt(mx, 1e-4);
		ck_assert_msg(fabs(sx) < 1e-15 && fabs(sy) < 1e-15, "cell %d: %g %g", c, sx, sy);
	}
	th_close(&t);
}
END_TEST

START_TEST(total_force_zero)
{
	th_run t;
	open_scene(&t, 6, 10, 10, "periodic", 0.2, "{plugin: substrate}", 1);
	th_eval(&t);
	double sx = 0, sy = 0, mx = th_max_abs(t.m->f, 2 * t.m->nv);
	for (int i = 0; i < t.m->nv; i++) {
		sx += t.m->f[2 * i];
		sy += t.m->f[2 * i + 1];
	}
	ck_assert_msg(fabs(sx) + fabs(sy) < 1e-14 * mx * t.m->nv, "%g %g of %g", sx, sy, mx);
	th_close(&t);
}
END_TEST

START_TEST(internal_residual_and_momentum)
{
	/* periodic box, xi = 1e-5: residual tiny, mean velocity at round-off of typical v,
	 * including after T1s have updated the factor */
	th_run t;
	open_scene(&t, 2, 12, 12, "periodic", 0.2, "{plugin: internal, eta: 1, xi: 1e-5}", 100);
	for (int rep = 0; rep < 3; rep++) {
		th_eval(&t);
		double r = residual(t.m, 1e-5, 1, t.m->f, t.m->v);
		ck_assert_msg(r <= 1e-10, "residual %g", r);
		double mx = 0, my = 0, rms = 0;
		for (int i = 0; i < t.m->nv; i++) {
			mx += t.m->v[2 * i] / t.m->nv;
			my += t.m->v[2 * i + 1] / t.m->nv;
			rms += (t.m->v[2 * i] * t.m->v[2 * i] + t.m->v[2 * i + 1] * t.m->v[2 * i + 1]) /
			       t.m->nv;
		}
		rms = sqrt(rms);
		ck_assert_msg(hypot(mx, my) < 1e-8 * rms, "mean v %g vs rms %g", hypot(mx, my), rms);
		for (int k = 0; k < 3000; k++)
			ck_assert_int_eq(vm_run_advance(t.run, &t.d), VM_OK);
	}
	th_close(&t);
}
END_TEST

START_TEST(channel_residual_fixed_still)
{
	const char *models[] = {"{plugin: internal}", "{plugin: mixed, eta: 1, xi: 0.3}",
				"{plugin: mixed, eta: 1, xi: 0}",
				"{plugin: internal, update: refactorize}"};
	double xis[] = {1e-5, 0.3, 0, 1e-5};
	for (int k = 0; k < 4; k++) {
		th_run t;
		open_scene(&t, 3, 12, 8, "channel", 0.1, models[k], 5);
		double *x0 = malloc(2 * t.m->nv * sizeof(double));
		memcpy(x0, t.m->x, 2 * t.m->nv * sizeof(double));
		int nfixed = 0;
		for (int i = 0; i < t.m->nv; i++)
			nfixed += t.m->fixed[i];
		ck_assert_int_eq(nfixed, 2 * 2 * 12); /* two walls, one vertex per half cell */
		for (int s = 0; s < 500; s++) {
			ck_assert_int_eq(vm_run_advance(t.run, &t.d), VM_OK);
			if (s % 100 == 0) {
				double r = residual(t.m, xis[k], 1, t.m->f, t.m->v);
				ck_assert_msg(r <= 1e-10, "%s: residual %g", models[k], r);
			}
		}
		for (int i = 0; i < t.m->nv; i++)
			if (t.m->fixed[i]) {
				ck_assert(t.m->x[2 * i] == x0[2 * i]);
				ck_assert(t.m->x[2 * i + 1] == x0[2 * i + 1]);
				ck_assert(t.m->x[2 * i + 1] == 0 || t.m->x[2 * i + 1] == t.m->box.ly);
			}
		free(x0);
		th_close(&t);
	}
}
END_TEST

START_TEST(mixed_eta0_is_substrate)
{
	th_run a, b;
	open_scene(&a, 9, 12, 8, "channel", 0.1, "{plugin: substrate, xi: 0.7}", 5);
	open_scene(&b, 9, 12, 8, "channel", 0.1, "{plugin: mixed, eta: 0, xi: 0.7}", 5);
	ck_assert_int_eq(vm_run_execute(a.run, &a.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(b.run, &b.d), VM_OK);
	for (int i = 0; i < 2 * a.m->nv; i++)
		ck_assert_double_eq_tol(a.m->x[i], b.m->x[i], 1e-13);
	ck_assert_int_eq(a.ctx->t1_count, b.ctx->t1_count);
	th_close(&a);
	th_close(&b);
}
END_TEST

START_TEST(updown_matches_refactorize)
{
	/* the updated factor gives the trajectory of factorizing anew at every T1; so do
	 * one refreshed in place whenever an update has added any fill (growth 1) and one
	 * updated by CHOLMOD's own routine */
	th_run a, b, c, e;
	open_scene(&a, 5, 12, 10, "channel", 0.15, "{plugin: internal}", 150);
	open_scene(&b, 5, 12, 10, "channel", 0.15, "{plugin: internal, update: refactorize}", 150);
	open_scene(&c, 5, 12, 10, "channel", 0.15, "{plugin: internal, reanalyse_growth: 1}", 150);
	open_scene(&e, 5, 12, 10, "channel", 0.15, "{plugin: internal, update: cholmod_updown}",
		   150);
	ck_assert_int_eq(vm_run_execute(e.run, &e.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(a.run, &a.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(b.run, &b.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(c.run, &c.d), VM_OK);
	ck_assert_int_gt(a.ctx->t1_count, 10);
	ck_assert_int_eq(a.ctx->t1_count, b.ctx->t1_count);
	ck_assert_int_eq(c.ctx->t1_count, b.ctx->t1_count);
	ck_assert_int_eq(e.ctx->t1_count, b.ctx->t1_count);
	for (int i = 0; i < 2 * a.m->nv; i++) {
		ck_assert_double_eq_tol(a.m->x[i], b.m->x[i], 1e-9);
		ck_assert_double_eq_tol(c.m->x[i], b.m->x[i], 1e-9);
		ck_assert_double_eq_tol(e.m->x[i], b.m->x[i], 1e-9);
	}
	/* c refreshed many times (and in place: a fallback would say so in the log) */
	double fa = vm_run_summary_num(a.run, "factorizations");
	double fc = vm_run_summary_num(c.run, "factorizations");
	ck_assert_msg(fc > fa + 5, "factorizations %g (growth 1) vs %g", fc, fa);
	th_close(&a);
	th_close(&b);
	th_close(&c);
	th_close(&e);
}
END_TEST

/* A T1 storm: the 12 x 10 channel (p0 3.85, internal dissipation) at zeta 0.06, near its
 * flow threshold, in tests/data/storm_12x10.json (configs/channel_internal.yaml with
 * tissue.cells = [12, 10], forces.1.zeta = 0.06, heun dt 0.08 from the lattice to
 * t = 6000): ~10 T1s per heun step, 99.5% of them undone by the next T1 on the junction
 * (docs/physics.md). */
static void open_storm_on(th_run *t, const char *diss, double duration, int threads)
{
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char yaml[2048];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 1\nthreads: %d\n"
		 "tissue: {state: %s/tests/data/storm_12x10.json}\n"
		 "boundary: {plugin: channel}\n"
		 "forces:\n  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
		 "  - {plugin: active_nematic, zeta: 0.06}\n"
		 "dissipation: %s\nintegrator: {plugin: heun, dt: 0.08}\n"
		 "watchdog: {on_defect: warn}\nstages: [{until: %g}]\n",
		 threads, src ? src : ".", diss, 6000 + duration);
	th_open(t, yaml, NULL);
}

static void open_storm(th_run *t, const char *diss, double duration)
{
	open_storm_on(t, diss, duration, 1);
}

/* the friction plugin's accounts, in the head of its state (state_head.h) */
static fr_accounts *friction_accounts(th_run *t)
{
	return &((fr_state_head *)t->run->dissipation.state)->acc;
}

/* the accounts of t's factor set so that its next T1 step orders anew */
static void order_at_next_t1(th_run *t)
{
	fr_accounts *f = friction_accounts(t);
	f->refresh_ns = 0;
	f->lnz_order = 1;
	f->excess_ns = HUGE_VAL;
}

static void assert_same_trajectory(th_run *a, th_run *b, const char *what)
{
	ck_assert_msg(a->ctx->t1_count == b->ctx->t1_count, "%s: %ld T1s against %ld", what,
		      a->ctx->t1_count, b->ctx->t1_count);
	double worst = 0;
	for (int i = 0; i < 2 * a->m->nv; i++)
		worst = fmax(worst, fabs(a->m->x[i] - b->m->x[i]));
	ck_assert_msg(worst <= 1e-9, "%s: positions differ by %g", what, worst);
}

START_TEST(storm_matches_refactorize)
{
	/* in a storm every way of following the T1s gives the trajectory of factorizing anew
	 * at every T1 step: the default (per step, updates or a refresh), always updates,
	 * always a refresh on the kept ordering, a refresh whenever an update added fill,
	 * CHOLMOD's updates, AMD orderings */
	const char *ways[] = {"{plugin: internal}",
			      "{plugin: internal, update: updown}",
			      "{plugin: internal, update: refresh}",
			      "{plugin: internal, reanalyse_growth: 1}",
			      "{plugin: internal, update: cholmod_updown}",
			      "{plugin: internal, ordering: amd}",
			      "{plugin: internal, update: refresh, supernodal_flops: 0}"};
	th_run ref;
	open_storm(&ref, "{plugin: internal, update: refactorize}", 20);
	ck_assert_int_eq(vm_run_execute(ref.run, &ref.d), VM_OK);
	ck_assert_int_gt(ref.ctx->t1_count, 2000);
	for (unsigned k = 0; k < sizeof ways / sizeof ways[0]; k++) {
		th_run t;
		open_storm(&t, ways[k], 20);
		ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
		assert_same_trajectory(&t, &ref, ways[k]);
		fr_accounts *s = friction_accounts(&t);
		if (k == 2 || k == 6) /* a refresh at every T1 step */
			ck_assert_int_eq(s->update_steps, 0);
		else if (k != 4)
			ck_assert_int_gt(s->update_steps, 0);
		th_close(&t);
	}
	th_close(&ref);
}
END_TEST

/* the dissipation's state as its checkpoint has it (the factor: permutation, layout,
 * patterns and values; the accounts), as bytes */
static char *saved_factor(th_run *t, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	ck_assert_ptr_nonnull(f);
	ck_assert_int_eq(t->run->dissipation.slot->p->save(t->run->dissipation.state, t->ctx, f),
			 VM_OK);
	ck_assert_int_eq(fclose(f), 0);
	return buf;
}

START_TEST(refresh_threads)
{
	/* the factor and the solves on 1, 2 and 3 threads: refreshes by supernodes on
	 * independent subtrees (at every T1 step; every supernode above them shared by the
	 * threads, however small), and the default's updates and refreshes column by column,
	 * with the solves by subtrees (on one thread column by column), the first also on 65
	 * threads; the factor saved at the end, every position and the last velocities after
	 * a storm of T1s are the same bits */
	const char *ways[] = {"{plugin: internal, update: refresh, supernodal_flops: 0}",
			      "{plugin: internal}"};
	for (unsigned k = 0; k < sizeof ways / sizeof ways[0]; k++) {
		th_run one;
		size_t len1, len;
		open_storm_on(&one, ways[k], 8, 1);
		ck_assert_int_eq(vm_run_execute(one.run, &one.d), VM_OK);
		ck_assert_int_gt(one.ctx->t1_count, 500);
		char *f1 = saved_factor(&one, &len1);
		/* (65: more than the 64 bins the refresh and the solves cut the tree into, on
		 * a machine with fewer cores: their caps, and the pool's wait, on a path) */
		static const int counts[] = {2, 3, 65};
		for (unsigned c = 0; c < sizeof counts / sizeof counts[0] - k; c++) {
			int threads = counts[c];
			th_run t;
			open_storm_on(&t, ways[k], 8, threads);
			((fr_state_head *)t.run->dissipation.state)->top_parallel = 0;
			/* (the solves by subtrees, which a factor this small would not take) */
			((fr_state_head *)t.run->dissipation.state)->solve_fork = -1e12;
			ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
			ck_assert_int_eq(t.ctx->t1_count, one.ctx->t1_count);
			ck_assert_msg(!memcmp(t.m->x, one.m->x, 2 * sizeof(double) * one.m->nv),
				      "%s on %d threads: positions differ from 1 thread's", ways[k],
				      threads);
			/* (the last solve's own bits: a velocity's last bits are lost in x + dt v) */
			ck_assert_msg(!memcmp(t.m->v, one.m->v, 2 * sizeof(double) * one.m->nv),
				      "%s on %d threads: velocities differ from 1 thread's", ways[k],
				      threads);
			char *f = saved_factor(&t, &len);
			ck_assert_msg(len == len1 && !memcmp(f, f1, len),
				      "%s on %d threads: the factor differs from 1 thread's", ways[k],
				      threads);
			free(f);
			th_close(&t);
		}
		free(f1);
		th_close(&one);
	}
}
END_TEST

/* the run's dissipation state's head (state_head.h): what tests read and force */
static fr_state_head *friction_head(th_run *t)
{
	return t->run->dissipation.state;
}

/* whether this CPU runs a path of the dense kernels (the plugin falls back to the widest
 * it has, so a path compared here must really run) */
static int cpu_runs(int path)
{
#if defined(__GNUC__) && defined(__x86_64__)
	__builtin_cpu_init();
	if (path == FR_SIMD_AVX512)
		return __builtin_cpu_supports("avx512f");
	if (path == FR_SIMD_AVX2)
		return __builtin_cpu_supports("avx2");
#endif
	return path == FR_SIMD_SSE2;
}

START_TEST(refresh_one_column)
{
	/* the supernodal refresh's own path for supernodes of one column against its general
	 * path (the panel, the maps, the dense kernels) on a factor where nearly every
	 * supernode is one column: a refresh at every T1 step of a storm, on one thread and
	 * on two with every supernode above the subtrees shared; the factor saved at the
	 * end, every position and the last velocities the same bits. An operation in another
	 * order, or one left out, on the one-column path changes them. */
	const char *way = "{plugin: internal, update: refresh, supernodal_flops: 0}";
	for (int threads = 1; threads <= 2; threads++) {
		th_run gen, col;
		size_t len_gen, len_col;
		open_storm_on(&gen, way, 8, threads);
		open_storm_on(&col, way, 8, threads);
		ck_assert_int_eq(friction_head(&col)->column_path, 1); /* the default */
		friction_head(&gen)->column_path = 0;
		friction_head(&gen)->top_parallel = 0;
		friction_head(&col)->top_parallel = 0;
		ck_assert_int_eq(vm_run_execute(gen.run, &gen.d), VM_OK);
		ck_assert_int_eq(vm_run_execute(col.run, &col.d), VM_OK);
		ck_assert_int_gt(gen.ctx->t1_count, 500);
		ck_assert_int_eq(col.ctx->t1_count, gen.ctx->t1_count);
		/* the last refresh's one-column supernodes: most of the factor's columns, each
		 * through the path on `col` and through none on `gen` */
		ck_assert_int_gt(friction_head(&col)->one_columns, col.m->nv / 2);
		ck_assert_int_eq(friction_head(&gen)->one_columns, 0);
		ck_assert_msg(!memcmp(col.m->x, gen.m->x, 2 * sizeof(double) * gen.m->nv),
			      "one-column path on %d threads: positions differ", threads);
		ck_assert_msg(!memcmp(col.m->v, gen.m->v, 2 * sizeof(double) * gen.m->nv),
			      "one-column path on %d threads: velocities differ", threads);
		char *fg = saved_factor(&gen, &len_gen), *fc = saved_factor(&col, &len_col);
		ck_assert_msg(len_gen == len_col && !memcmp(fg, fc, len_gen),
			      "one-column path on %d threads: the factor differs from the general "
			      "path's", threads);
		free(fg);
		free(fc);
		th_close(&gen);
		th_close(&col);
	}
}
END_TEST

START_TEST(refresh_pattern_columns)
{
	/* the supernodal refresh's pattern pass column by column on one thread (each
	 * column's rows merged from M's and its children's, or copied from a child's) against
	 * the row by row pass it replaced (the state head's pattern_path = 0): a refresh at
	 * every T1 step of a storm, the factor saved at the end (each column's rows in their
	 * order, and their count), every position and the last velocities the same bits. A
	 * row missing, one too many, or rows out of order change the factor or the
	 * trajectory. (On threads the pass goes by ranges of rows, but for the first refresh
	 * of a run, which has no ranges yet: the factor the runs open with, by columns on
	 * both.) */
	const char *way = "{plugin: internal, update: refresh, supernodal_flops: 0}";
	th_run row, col;
	size_t len_row, len_col;
	open_storm_on(&row, way, 8, 1);
	open_storm_on(&col, way, 8, 1);
	ck_assert_int_eq(friction_head(&col)->pattern_path, 1); /* the default */
	ck_assert_int_gt(friction_head(&col)->pattern_copies, 0);
	friction_head(&row)->pattern_path = 0;
	/* the pass by columns on its own, after the counts (refresh_counts_laid has it
	 * with the counts) */
	friction_head(&row)->laid_path = friction_head(&col)->laid_path = 0;
	friction_head(&row)->pattern_copies = friction_head(&col)->pattern_copies = 0;
	ck_assert_int_eq(vm_run_execute(row.run, &row.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(col.run, &col.d), VM_OK);
	ck_assert_int_gt(row.ctx->t1_count, 500);
	ck_assert_int_eq(col.ctx->t1_count, row.ctx->t1_count);
	/* the pass by columns ran on `col` and copied columns (supernodes' and chains'),
	 * and never ran on `row` */
	ck_assert_int_gt(friction_head(&col)->pattern_copies, 0);
	ck_assert_int_eq(friction_head(&row)->pattern_copies, 0);
	ck_assert_msg(!memcmp(col.m->x, row.m->x, 2 * sizeof(double) * row.m->nv),
		      "pattern by columns: positions differ");
	ck_assert_msg(!memcmp(col.m->v, row.m->v, 2 * sizeof(double) * row.m->nv),
		      "pattern by columns: velocities differ");
	char *fr = saved_factor(&row, &len_row), *fc = saved_factor(&col, &len_col);
	ck_assert_msg(len_row == len_col && !memcmp(fr, fc, len_row),
		      "pattern by columns: the factor differs from the row by row pass's");
	free(fr);
	free(fc);
	th_close(&row);
	th_close(&col);
}
END_TEST

/* t's saved factor is f[len] and its positions are ref's, to the bit */
static void same_factor_positions(th_run *t, const char *f, size_t len, const th_run *ref,
				  const char *what, const char *way)
{
	size_t lt;
	char *ft = saved_factor(t, &lt);
	ck_assert_msg(lt == len && !memcmp(ft, f, len) &&
		      !memcmp(ref->m->x, t->m->x, 2 * sizeof(double) * t->m->nv),
		      "%s (%s): the factor or the positions differ", what, way);
	free(ft);
}

START_TEST(refresh_counts_laid)
{
	/* a refresh that counts, lays out and writes the rows of L in one pass
	 * column by column (fr_counts_laid: each column's count from the union of its rows,
	 * its parent from its first row below the diagonal) against the counts pass, the
	 * layout and the pass by columns after them (the state head's laid_path = 0): a
	 * refresh at every T1 step of a storm by supernodes, also with an ordering every few
	 * steps, the factor saved at the end (each column's rows in their order, their count
	 * and the layout's room) and every position the same bits. A count, a parent or a
	 * place off by one changes the factor, the trajectory, or the fill the policy decides
	 * on. Column by column (a small factor), the refresh counts first. */
	const char *ways[] = {"{plugin: internal, update: refresh, supernodal_flops: 0}",
			      "{plugin: internal, update: refresh, supernodal_flops: 0, "
			      "reorder_growth: 1.001}",
			      "{plugin: internal, update: refresh, supernodal_flops: 1e30}"};
	for (int w = 0; w < 3; w++) {
		th_run cnt, one;
		size_t len_cnt, len_one;
		open_storm_on(&cnt, ways[w], 8, 1);
		open_storm_on(&one, ways[w], 8, 1);
		ck_assert_int_eq(friction_head(&one)->laid_path, 1); /* the default */
		friction_head(&cnt)->laid_path = 0;
		friction_head(&cnt)->laid_runs = friction_head(&one)->laid_runs = 0;
		ck_assert_int_eq(vm_run_execute(cnt.run, &cnt.d), VM_OK);
		ck_assert_int_eq(vm_run_execute(one.run, &one.d), VM_OK);
		ck_assert_int_gt(cnt.ctx->t1_count, 500);
		ck_assert_int_eq(one.ctx->t1_count, cnt.ctx->t1_count);
		/* by supernodes, the one pass took every refresh but the run's first (a factor
		 * made anew, no room in its storage yet), those on new orderings among them,
		 * and those it gave up for want of room (a layout without room for updates
		 * that never came fills the storage: the refresh then counts first and lays
		 * out anew); column by column (the last way), none: that refresh writes its
		 * own rows; never with laid_path 0 */
		long fresh = friction_head(&one)->acc.factorizations;
		int laid = friction_head(&one)->laid_runs, shorts = friction_head(&one)->laid_short;
		fprintf(stderr, "refresh_counts_laid: %d of %ld refreshes in one pass (%d short of "
			"room), %ld orderings\n", laid, fresh, shorts,
			friction_head(&one)->acc.orderings);
		ck_assert_int_gt(fresh, 50);
		ck_assert_int_eq(laid + shorts, w < 2 ? fresh - 1 : 0);
		ck_assert_int_le(shorts, fresh / 10);
		ck_assert_int_eq(friction_head(&cnt)->laid_runs, 0);
		ck_assert_int_eq(friction_head(&one)->acc.orderings,
				 friction_head(&cnt)->acc.orderings);
		ck_assert_msg(!memcmp(one.m->x, cnt.m->x, 2 * sizeof(double) * cnt.m->nv),
			      "counts with the rows (%s): positions differ", ways[w]);
		ck_assert_msg(!memcmp(one.m->v, cnt.m->v, 2 * sizeof(double) * cnt.m->nv),
			      "counts with the rows (%s): velocities differ", ways[w]);
		char *fc = saved_factor(&cnt, &len_cnt), *fo = saved_factor(&one, &len_one);
		ck_assert_msg(len_cnt == len_one && !memcmp(fc, fo, len_cnt),
			      "counts with the rows (%s): the factor differs", ways[w]);
		/* the one pass giving up half way (its storage taken as half its size: what
		 * it wrote so far left for the refresh to write again, counting first) gives
		 * the same */
		th_run half;
		open_storm_on(&half, ways[w], 8, 1);
		friction_head(&half)->laid_share = 0.5;
		friction_head(&half)->laid_runs = 0;
		ck_assert_int_eq(vm_run_execute(half.run, &half.d), VM_OK);
		ck_assert_int_eq(friction_head(&half)->laid_runs, 0);
		same_factor_positions(&half, fo, len_one, &one, "the one pass given up half way",
				      ways[w]);
		th_close(&half);
		/* M gathered anew at every position at every refresh (gather_path 0) gives the
		 * same as gathered again only where the T1s since the last gather rewired it
		 * (the default, which by supernodes gathered again at the positions of the
		 * rewired junctions' ends, and column by column never gathers) */
		th_run all;
		open_storm_on(&all, ways[w], 8, 1);
		ck_assert_int_eq(friction_head(&all)->gather_path, 1); /* the default */
		friction_head(&all)->gather_path = 0;
		ck_assert_int_eq(vm_run_execute(all.run, &all.d), VM_OK);
		ck_assert_int_eq(all.ctx->t1_count, cnt.ctx->t1_count);
		ck_assert_int_eq(friction_head(&all)->gather_notes, 0);
		fprintf(stderr, "refresh_counts_laid: %ld positions gathered again for %ld T1s\n",
			friction_head(&one)->gather_notes, (long)cnt.ctx->t1_count);
		if (w == 0) /* (four ends a T1, less those on the walls and the first factor's) */
			ck_assert_int_ge(friction_head(&one)->gather_notes, 2 * cnt.ctx->t1_count);
		else if (w == 1) /* (a new ordering gathers every position) */
			ck_assert_int_gt(friction_head(&one)->gather_notes, 0);
		else
			ck_assert_int_eq(friction_head(&one)->gather_notes, 0);
		same_factor_positions(&all, fo, len_one, &one, "M gathered anew at every refresh",
				      ways[w]);
		th_close(&all);
		/* on two threads the counts and rows by ranges of rows (laid_path 0; the one
		 * pass is serial on any number) give the same */
		th_run two;
		open_storm_on(&two, ways[w], 8, 2);
		friction_head(&two)->laid_path = 0;
		ck_assert_int_eq(vm_run_execute(two.run, &two.d), VM_OK);
		ck_assert_int_eq(two.ctx->t1_count, cnt.ctx->t1_count);
		same_factor_positions(&two, fo, len_one, &one,
				      "counts and rows by ranges on two threads", ways[w]);
		free(fc);
		free(fo);
		th_close(&two);
		th_close(&cnt);
		th_close(&one);
	}
}
END_TEST

START_TEST(refresh_paths)
{
	/* the supernodal refresh's dense kernels on each vector unit this CPU has (dense.c:
	 * SSE2, AVX2, AVX-512F), on one thread and on two with every supernode above the
	 * subtrees shared (its rows below the diagonal block by their own kernel): a refresh
	 * at every T1 step of a storm, the factor saved at the end and every position the
	 * same bits as SSE2's on one thread. A fused multiply-add, or a sum in another order,
	 * on any path changes them. */
	static const char *names[] = {"", "sse2", "avx2", "avx512"};
	const char *way = "{plugin: internal, update: refresh, supernodal_flops: 0}";
	th_run ref;
	size_t len1, len;
	open_storm_on(&ref, way, 8, 1);
	friction_head(&ref)->simd = FR_SIMD_SSE2;
	ck_assert_int_eq(vm_run_execute(ref.run, &ref.d), VM_OK);
	ck_assert_int_gt(ref.ctx->t1_count, 500);
	char *f1 = saved_factor(&ref, &len1);
	int compared = 0;
	for (int path = FR_SIMD_SSE2; path <= FR_SIMD_AVX512; path++) {
		if (!cpu_runs(path)) {
			fprintf(stderr, "refresh_paths: this CPU has no %s, not compared\n",
				names[path]);
			continue;
		}
		for (int threads = path == FR_SIMD_SSE2 ? 2 : 1; threads <= 2; threads++) {
			th_run t;
			open_storm_on(&t, way, 8, threads);
			friction_head(&t)->simd = path;
			friction_head(&t)->top_parallel = 0;
			friction_head(&t)->solve_fork = -1e12;
			ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
			ck_assert_int_eq(t.ctx->t1_count, ref.ctx->t1_count);
			ck_assert_msg(!memcmp(t.m->x, ref.m->x, 2 * sizeof(double) * ref.m->nv),
				      "%s on %d threads: positions differ from sse2's", names[path],
				      threads);
			ck_assert_msg(!memcmp(t.m->v, ref.m->v, 2 * sizeof(double) * ref.m->nv),
				      "%s on %d threads: velocities differ from sse2's", names[path],
				      threads);
			char *f = saved_factor(&t, &len);
			ck_assert_msg(len == len1 && !memcmp(f, f1, len),
				      "%s on %d threads: the factor differs from sse2's",
				      names[path], threads);
			free(f);
			th_close(&t);
			compared++;
		}
	}
	ck_assert_int_ge(compared, 1);
	free(f1);
	th_close(&ref);
}
END_TEST

START_TEST(supernodal_periodic)
{
	/* refreshes by supernodes (supernodal.c, forced on a small box) in a periodic box,
	 * where M is nearly singular (xi = 1e-5): the trajectory of factorizing anew. To
	 * t = 36 (2,500 T1s): the tissue, whose cells stay simple, then flows, and from
	 * t ~ 40 on the two factors' round-off grows past the 1e-9 compared below. */
	th_run a, b;
	open_scene(&a, 2, 12, 12, "periodic", 0.3,
		   "{plugin: internal, update: refresh, supernodal_flops: 0}", 36);
	open_scene(&b, 2, 12, 12, "periodic", 0.3, "{plugin: internal, update: refactorize}", 36);
	ck_assert_int_eq(vm_run_execute(a.run, &a.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(b.run, &b.d), VM_OK);
	ck_assert_int_gt(a.ctx->t1_count, 1000);
	assert_same_trajectory(&a, &b, "supernodal");
	th_close(&a);
	th_close(&b);
}
END_TEST

START_TEST(storm_ordering_holds)
{
	/* ordered for both sides of the junctions that flip (order.c), the fill of a fresh
	 * factor on the first ordering stays near what it was: no new ordering in 20 time
	 * units of storm, ~2,500 T1s */
	th_run t;
	open_storm(&t, "{plugin: internal, update: refresh}", 20);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	fr_accounts *s = friction_accounts(&t);
	ck_assert_int_eq(s->orderings, 1);
	ck_assert_msg(s->lnz_fresh < 1.1 * s->lnz_order, "fill %g, %g when ordered", s->lnz_fresh,
		      s->lnz_order);
	th_close(&t);
}
END_TEST

/* advance every run to the next step with T1s of the first (the others step alike) */
static void step_all_to_t1(th_run **r, int nr)
{
	long n = r[0]->ctx->t1_count;
	while (r[0]->ctx->t1_count == n)
		for (int k = 0; k < nr; k++)
			ck_assert_int_eq(vm_run_advance(r[k]->run, &r[k]->d), VM_OK);
}

START_TEST(tree_ordering)
{
	/* ordering: nesdis_tree (order.c) on a 30 x 30 box that rearranges (~300 T1s per unit
	 * time): its first ordering is nesdis's; every new one after is made on that
	 * separator tree, repaired where T1s crossed it, without a new nested dissection; its
	 * fresh fill stays within 1.15 times that of a new nesdis ordering made at the same
	 * step, and the solve on it is AMD's to rounding. The three runs are kept on the same
	 * positions (the orderings round differently). */
	th_run t, nd, amd, *all[3] = {&t, &nd, &amd};
	open_scene(&t, 2, 30, 30, "periodic", 0.3, "{plugin: internal, ordering: nesdis_tree}", 100);
	open_scene(&nd, 2, 30, 30, "periodic", 0.3, "{plugin: internal, ordering: nesdis}", 100);
	open_scene(&amd, 2, 30, 30, "periodic", 0.3, "{plugin: internal, ordering: amd}", 100);
	fr_accounts *a = friction_accounts(&t), *b = friction_accounts(&nd);
	ck_assert_int_eq(a->ordering, FR_TREE);
	ck_assert_double_eq(a->lnz_fresh, b->lnz_fresh); /* nesdis's ordering */
	double tree = a->lnz_tree, worst = 0;
	ck_assert_double_eq(tree, a->lnz_fresh);
	long t1 = t.ctx->t1_count;
	for (int round = 0; round < 6; round++) {
		for (int k = 0; k < 150; k++)
			for (int q = 0; q < 3; q++)
				ck_assert_int_eq(vm_run_advance(all[q]->run, &all[q]->d), VM_OK);
		long ord = a->orderings, ordn = b->orderings;
		for (int q = 0; q < 2; q++)
			order_at_next_t1(all[q]);
		step_all_to_t1(all, 3);
		ck_assert_int_eq(a->orderings, ord + 1);
		ck_assert_int_eq(b->orderings, ordn + 1);
		ck_assert_int_eq(a->ordering, FR_TREE);
		ck_assert_double_eq(a->lnz_tree, tree); /* on the kept tree */
		worst = fmax(worst, a->lnz_fresh / b->lnz_fresh);
		ck_assert_msg(a->lnz_fresh <= 1.15 * b->lnz_fresh, "round %d: fill %g, nesdis %g", round,
			      a->lnz_fresh, b->lnz_fresh);
		/* the same positions and junctions in all three: the solves compared */
		ck_assert_int_eq(t.ctx->t1_count, amd.ctx->t1_count);
		ck_assert_int_eq(t.ctx->t1_count, nd.ctx->t1_count);
		for (int q = 1; q < 3; q++)
			memcpy(all[q]->m->x, t.m->x, 2 * (size_t)t.m->nv * sizeof(double));
		for (int q = 0; q < 3; q++)
			th_eval(all[q]);
		double dv = 0, vmax = th_max_abs(amd.m->v, 2 * amd.m->nv);
		for (int i = 0; i < 2 * t.m->nv; i++)
			dv = fmax(dv, fabs(t.m->v[i] - amd.m->v[i]));
		ck_assert_msg(dv <= 1e-10 * vmax, "round %d: |v - v_amd| %g of %g", round, dv, vmax);
		double r = residual(t.m, 1e-5, 1, t.m->f, t.m->v);
		ck_assert_msg(r <= 1e-10, "round %d: residual %g", round, r);
	}
	ck_assert_int_gt(t.ctx->t1_count - t1, 1000);
	fprintf(stderr, "tree_ordering: fill at most %.3f times nesdis's, %ld T1s\n", worst,
		t.ctx->t1_count - t1);
	for (int q = 0; q < 3; q++)
		th_close(all[q]);
}
END_TEST

START_TEST(tree_ordering_resumes)
{
	/* the kept separator tree goes into the checkpoint (checkpoint.c): a run stopped after
	 * its first ordering (nesdis, whose tree is kept) resumes with the tree, orders on it
	 * (forced at the next T1 step, in both runs), and ends where an uninterrupted run
	 * ends, bit for bit (a new tree after the resume orders differently) */
	char yaml[2048], dir[64], out[128];
	snprintf(yaml, sizeof yaml, head, 2, 30, 30, "periodic", 0.4,
		 "{plugin: internal, ordering: nesdis_tree}", 25.0);
	strcat(yaml, "checkpoint: {every: 100}\n");
	th_run ref, t;
	th_tmpdir(dir, sizeof dir);
	snprintf(out, sizeof out, "%s/ref", dir);
	th_run_into(&ref, yaml, out, 0, 0);
	snprintf(out, sizeof out, "%s/run", dir);
	th_run_into(&t, yaml, out, 1500, 0);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	th_close(&t);
	th_run_into(&t, yaml, out, 0, 1);
	ck_assert_int_eq(t.ctx->step, 1500);
	while (ref.ctx->step < 1500)
		ck_assert_int_eq(vm_run_advance(ref.run, &ref.d), VM_OK);
	fr_accounts *a = friction_accounts(&ref), *b = friction_accounts(&t);
	double tree = a->lnz_tree;
	ck_assert_int_eq(a->ordering, FR_TREE);
	ck_assert_double_eq(b->lnz_tree, tree);
	long ord = a->orderings;
	ck_assert_int_eq(b->orderings, ord);
	th_run *both[2] = {&ref, &t};
	for (int q = 0; q < 2; q++)
		order_at_next_t1(both[q]);
	step_all_to_t1(both, 2);
	ck_assert_int_eq(a->orderings, ord + 1);
	ck_assert_double_eq(a->lnz_tree, tree); /* on the kept tree */
	ck_assert_int_eq(vm_run_execute(ref.run, &ref.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(t.ctx->step, ref.ctx->step);
	ck_assert_int_eq(b->orderings, a->orderings);
	ck_assert_int_eq(memcmp(ref.m->x, t.m->x, 2 * (size_t)t.m->nv * sizeof(double)), 0);
	th_close(&t);
	th_close(&ref);
}
END_TEST

/* steps until a step with T1s has been taken */
static void step_to_t1(th_run *t, th_run *ref)
{
	long n = t->ctx->t1_count;
	while (t->ctx->t1_count == n) {
		ck_assert_int_eq(vm_run_advance(t->run, &t->d), VM_OK);
		ck_assert_int_eq(vm_run_advance(ref->run, &ref->d), VM_OK);
	}
}

/* the next T1 step refreshes, finds the kept ordering stale in fill and in cost, and
 * orders anew; rho: how much dearer AMD's ordering would make every kind of work */
static void force_reorder(th_run *t, th_run *ref, double rho)
{
	fr_accounts *s = friction_accounts(t);
	s->refresh_ns = 0;
	s->lnz_order = 1;
	s->excess_ns = HUGE_VAL;
	s->rho[0] = s->rho[1] = s->rho[2] = rho;
	step_to_t1(t, ref);
}

START_TEST(maintenance_branches)
{
	/* each decision of the default forced once on a storm (policy.c), against a run that
	 * factorizes anew at every T1 step: the trajectory stays the same */
	th_run t, ref;
	open_storm(&t, "{plugin: internal}", 10);
	open_storm(&ref, "{plugin: internal, update: refactorize}", 10);
	fr_accounts *s = friction_accounts(&t);
	ck_assert_double_gt(s->rho[FR_WORK_UPDATE], 0); /* measured at the first factorization */
	for (int k = 0; k < 20; k++)
		step_to_t1(&t, &ref);
	/* here updates are cheaper than a refresh */
	long up = s->update_steps, fac = s->factorizations, ord = s->orderings;
	ck_assert_int_ge(up, 19);
	/* a refresh that costs nothing: chosen over the updates */
	s->refresh_ns = 0;
	step_to_t1(&t, &ref);
	ck_assert_int_eq(s->update_steps, up);
	ck_assert_int_eq(s->factorizations, fac + 1);
	/* updates, then a refresh because they grew the factor */
	s->lnz_fresh = 1;
	step_to_t1(&t, &ref);
	ck_assert_int_eq(s->update_steps, up + 1);
	ck_assert_int_eq(s->factorizations, fac + 2);
	ck_assert_int_eq(s->orderings, ord);
	/* a kept ordering that has cost more than a new one: ordered anew, by nested
	 * dissection when AMD's fill is dearer, by AMD when it is cheaper */
	force_reorder(&t, &ref, 100);
	ck_assert_int_eq(s->orderings, ord + 1);
	ck_assert_int_eq(s->ordering, CHOLMOD_NESDIS);
	ck_assert_double_eq(s->excess_ns, 0);
	force_reorder(&t, &ref, 0.5);
	ck_assert_int_eq(s->orderings, ord + 2);
	ck_assert_int_eq(s->ordering, CHOLMOD_AMD);
	/* an ordering 30% stale in fill but not yet in what that has cost is kept */
	s->refresh_ns = 0;
	s->lnz_order = s->lnz_fresh / 1.3;
	step_to_t1(&t, &ref);
	ck_assert_int_eq(s->orderings, ord + 2);
	ck_assert_double_gt(s->excess_ns, 0);
	/* the rest of the run as it comes */
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	ck_assert_int_eq(vm_run_execute(ref.run, &ref.d), VM_OK);
	assert_same_trajectory(&t, &ref, "forced branches");
	th_close(&t);
	th_close(&ref);
}
END_TEST

START_TEST(t1_skin_same_trajectory)
{
	/* testing only the listed junctions (skin) gives the T1s of testing all of them at
	 * every step, to the bit: an active channel and box with thousands of T1s */
	const char *bnd[] = {"channel", "periodic"};
	for (int k = 0; k < 2; k++) {
		th_run a, b;
		char yaml[2048];
		snprintf(yaml, sizeof yaml, head, 8, 12, 10, bnd[k], 0.15, "{plugin: internal}", 100.0);
		th_open(&a, yaml, NULL);
		strcat(yaml, "t1: {skin: 0}\n");
		th_open(&b, yaml, NULL);
		ck_assert_int_eq(vm_run_execute(a.run, &a.d), VM_OK);
		ck_assert_int_eq(vm_run_execute(b.run, &b.d), VM_OK);
		ck_assert_int_gt(a.ctx->t1_count, 1000);
		ck_assert_int_eq(a.ctx->t1_count, b.ctx->t1_count);
		ck_assert_mem_eq(a.m->x, b.m->x, 2 * a.m->nv * sizeof(double));
		ck_assert_mem_eq(a.m->edge, b.m->edge, 2 * a.m->ne * sizeof(int));
		th_close(&a);
		th_close(&b);
	}
}
END_TEST

START_TEST(xi_zero_periodic_rejected)
{
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	char yaml[2048], file[256];
	snprintf(yaml, sizeof yaml, head, 1, 6, 6, "periodic", 0.1,
		 "{plugin: internal, eta: 1, xi: 0}", 1.0);
	vm_pipeline *pl = th_load(yaml, reg, &d, file, sizeof file);
	ck_assert_ptr_nonnull(pl);
	vm_run *r;
	vm_run_opts o = {0};
	ck_assert_int_ne(vm_run_create(&r, pl, &o, &d), VM_OK);
	ck_assert_ptr_nonnull(strstr(th_diag_text(&d), "xi = 0 with no fixed vertex: M = eta L is "
						      "singular"));
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	unlink(file);
}
END_TEST

START_TEST(t1_invariants_long_active_run)
{
	/* thousands of T1s in an active channel and box: counts, CCW, sharing all hold, and
	 * the T1 log shows no T1 on a junction with a wall vertex */
	const char *bnd[] = {"channel", "periodic"};
	for (int k = 0; k < 2; k++) {
		char dir[64], yaml[2048], path[128];
		th_tmpdir(dir, sizeof dir);
		snprintf(yaml, sizeof yaml, head, 7, 16, 10, bnd[k], 0.2, "{plugin: substrate}", 40.0);
		strcat(yaml, "t1: {log: true}\n");
		th_run t;
		th_open(&t, yaml, dir);
		int nv = t.m->nv, ne = t.m->ne, nc = t.m->nc;
		ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
		ck_assert_int_gt(t.ctx->t1_count, 2000);
		char err[256];
		ck_assert_msg(vm_mesh_validate(t.m, err, sizeof err) == VM_OK, "%s: %s", bnd[k], err);
		ck_assert_int_eq(t.m->nv, nv);
		ck_assert_int_eq(t.m->ne, ne);
		ck_assert_int_eq(t.m->nc, nc);
		unsigned char *fixed = malloc(nv);
		memcpy(fixed, t.m->fixed, nv);
		long count = t.ctx->t1_count;
		vm_run_free(t.run); /* closes t1.csv */
		t.run = NULL;
		snprintf(path, sizeof path, "%s/t1.csv", dir);
		FILE *f = fopen(path, "r");
		ck_assert_ptr_nonnull(f);
		char line[256];
		long rows = 0;
		ck_assert_ptr_nonnull(fgets(line, sizeof line, f));
		while (fgets(line, sizeof line, f)) {
			double tt;
			long st;
			int e, a, b;
			ck_assert_int_eq(sscanf(line, "%lf,%ld,%d,%d,%d", &tt, &st, &e, &a, &b), 5);
			ck_assert_msg(!fixed[a] && !fixed[b], "T1 on wall junction %d-%d", a, b);
			rows++;
		}
		fclose(f);
		ck_assert_int_eq(rows, count);
		free(fixed);
		th_close(&t);
		char cmd[160];
		snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
		ck_assert_int_eq(system(cmd), 0);
	}
}
END_TEST

START_TEST(stripe_types)
{
	th_run t;
	th_open(&t,
		"vmflow: 1\ntissue: {lattice: hexagonal, cells: [8, 12]}\n"
		"boundary: {plugin: stripe, width: 4}\n"
		"forces: [{plugin: area_perimeter, p0: [1, 3.85]}, {plugin: active_nematic, zeta: [0, 0.1]}]\n"
		"dissipation: {plugin: internal}\nintegrator: {plugin: euler}\nstages: [{until: 1}]\n",
		NULL);
	int n1 = 0;
	for (int c = 0; c < t.m->nc; c++)
		n1 += t.m->cell_type[c] == 1;
	ck_assert_int_eq(n1, 4 * 8);
	ck_assert_int_eq(t.m->ntypes, 2);
	th_close(&t);
}
END_TEST

/* mean x velocity of cells not on a wall, averaged over the last `window` of steps */
static double net_flow(const char *diss, int seed)
{
	th_run t;
	open_scene(&t, seed, 24, 10, "channel", 0.1, diss, 400);
	double sum = 0;
	int n = 0;
	long steps = 40000;
	for (long s = 1; s <= steps; s++) {
		ck_assert_int_eq(vm_run_advance(t.run, &t.d), VM_OK);
		if (s > steps / 2 && s % 100 == 0) {
			double vx = 0;
			int nn = 0;
			for (int i = 0; i < t.m->nv; i++)
				if (!t.m->fixed[i]) {
					vx += t.m->v[2 * i];
					nn++;
				}
			sum += vx / nn;
			n++;
		}
	}
	th_close(&t);
	return fabs(sum / n);
}

START_TEST(internal_flows_substrate_does_not)
{
	double fi = net_flow("{plugin: internal}", 1), fs = net_flow("{plugin: substrate}", 1);
	fprintf(stderr, "net flow |<v_x>| over t in [200, 400]: internal %.4g, substrate %.4g\n",
		fi, fs);
	ck_assert_double_gt(fi, 5 * fs);
	ck_assert_double_gt(fi, 1e-3);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("physics");
	TCase *tc = tcase_create("physics");
	tcase_set_timeout(tc, 600);
	tcase_add_test(tc, rectangle_extensile);
	tcase_add_test(tc, active_sums_per_cell);
	tcase_add_test(tc, total_force_zero);
	tcase_add_test(tc, internal_residual_and_momentum);
	tcase_add_test(tc, channel_residual_fixed_still);
	tcase_add_test(tc, mixed_eta0_is_substrate);
	tcase_add_test(tc, updown_matches_refactorize);
	tcase_add_test(tc, storm_matches_refactorize);
	tcase_add_test(tc, refresh_threads);
	tcase_add_test(tc, storm_ordering_holds);
	tcase_add_test(tc, supernodal_periodic);
	tcase_add_test(tc, maintenance_branches);
	tcase_add_test(tc, t1_skin_same_trajectory);
	tcase_add_test(tc, xi_zero_periodic_rejected);
	tcase_add_test(tc, t1_invariants_long_active_run);
	tcase_add_test(tc, stripe_types);
	tcase_add_test(tc, internal_flows_substrate_does_not);
	tcase_add_test(tc, cholmod_out_of_memory_is_said);
	suite_add_tcase(s, tc);
	/* the orderings of large factors (CK_RUN_CASE=orderings runs them alone) */
	TCase *to = tcase_create("orderings");
	tcase_set_timeout(to, 600);
	tcase_add_test(to, tree_ordering);
	tcase_add_test(to, tree_ordering_resumes);
	suite_add_tcase(s, to);
	/* the dense kernels on each vector unit (CK_RUN_CASE=simd runs them alone) */
	TCase *tv = tcase_create("simd");
	tcase_set_timeout(tv, 600);
	tcase_add_test(tv, refresh_paths);
	tcase_add_test(tv, refresh_one_column);
	tcase_add_test(tv, refresh_pattern_columns);
	tcase_add_test(tv, refresh_counts_laid);
	suite_add_tcase(s, tv);
	return th_main(s);
}
