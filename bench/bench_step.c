/* bench_step: time per step against its floor, split by phase, and peak memory.
 *
 *   vmflow_bench [--scenes DIR]        the standard scenes: the 48 x 14 channel from the
 *                                      lattice (internal with each way of following
 *                                      T1s), the developed states of DIR (default
 *                                      $VMFLOW_SCENES, else BUILD/scenes, made by
 *                                      bench/make_scenes.sh: the substrate channel, the
 *                                      T1 storm, the flowing channel, the 200 x 200 box;
 *                                      a .json.gz state is decompressed into a scratch
 *                                      folder), 200 x 200 box
 *   vmflow_bench FILE.yaml [--set K=V]... [--state S.json] [--steps N] [--warmup W]
 *                [--outputs]
 *
 * Each scene warms up W steps, then times N steps one by one: median and mean per step.
 * Interleaved with them (after every tenth of the steps), the floor: the same mesh with a
 * fresh factor, timed for one right-hand side (the force pass and the two-column LDL'
 * solve, no T1s, no observers) times the integrator's right-hand sides per step; under a
 * dissipation that keeps no factor (substrate friction: M diagonal, no topology hook) the
 * force pass alone, its solve being a division per coordinate; "x" is the mean over the
 * floor. Per unit of simulated time: milliseconds, T1s,
 * factorizations and new orderings. Where the time goes, per step: forces, solve, the T1
 * pass, and the factor's upkeep (topology) as rank-1 updates, refreshes on the kept
 * ordering and new orderings (the plugin's `profile: true`). --outputs writes observer
 * files to a scratch folder and lets them sample when due, so that their cost is counted
 * (the standard scenes do, with their configs' observers). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"
#include "run/run_state.h"
#include "vmflow/state.h"

typedef struct scene {
	const char *label, *file;
	const char *sets[10];
	long warmup, steps;
	const char *state; /* a developed state in the scenes folder, or NULL */
} scene;

static int cmpd(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static long peak_rss_kb(void)
{
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	return ru.ru_maxrss;
}

/* right-hand sides per step of the fixed-step integrators (0: not known) */
static int evals_per_step(const vm_run *r)
{
	const char *name = r->integrator.slot->p->name;
	return !strcmp(name, "euler") ? 1 : !strcmp(name, "heun") ? 2 : !strcmp(name, "rk4") ? 4 : 0;
}

static double num(vm_run *r, const char *key)
{
	double v = vm_run_summary_num(r, key);
	return isnan(v) ? 0 : v;
}

static vm_run *open_run(vm_pipeline *pl, const char *state, const char *outdir, vm_diag *d)
{
	vm_run_opts o = {.outdir = outdir, .state_override = state};
	vm_run *r;
	if (vm_run_create(&r, pl, &o, d) || vm_run_eval(r, d))
		return NULL;
	return r;
}

static int bench(const scene *s, const char *srcdir, const char *scenes, int outputs)
{
	char file[4096], state[4096] = "";
	snprintf(file, sizeof file, "%s%s%s", s->file[0] == '/' ? "" : srcdir,
		 s->file[0] == '/' ? "" : "/", s->file);
	if (s->state) {
		struct stat st;
		snprintf(state, sizeof state, "%s%s%s", s->state[0] == '/' ? "" : scenes,
			 s->state[0] == '/' ? "" : "/", s->state);
		if (stat(state, &st)) {
			printf("%-44s (no %s: skipped)\n", s->label, state);
			return 0;
		}
	}
	int nsets = 0;
	while (nsets < 10 && s->sets[nsets])
		nsets++;
	vm_diag d = {0};
	vm_registry *reg = vm_registry_new();
	vm_pipeline *pl = vm_pipeline_load(file, s->sets, nsets, reg, &d);
	if (!pl) {
		vm_diag_print(&d, stderr);
		return 1;
	}
	char dir[64] = "", warm[96];
	snprintf(dir, sizeof dir, "/tmp/vmflow-bench-XXXXXX");
	if (!mkdtemp(dir))
		return 1;
	snprintf(warm, sizeof warm, "%s/warm.json", dir);
	size_t sl = strlen(state);
	if (sl > 3 && !strcmp(state + sl - 3, ".gz")) {
		char cmd[8400], plain[96];
		snprintf(plain, sizeof plain, "%s/state.json", dir);
		snprintf(cmd, sizeof cmd, "gzip -dc '%s' > '%s'", state, plain);
		if (system(cmd)) {
			fprintf(stderr, "vmflow_bench: cannot decompress %s\n", state);
			return 1;
		}
		snprintf(state, sizeof state, "%s", plain);
	}
	double w0 = vm_now();
	vm_run *r = open_run(pl, state[0] ? state : NULL, outputs ? dir : NULL, &d);
	if (!r) {
		vm_diag_print(&d, stderr);
		return 1;
	}
	double setup = vm_now() - w0;
	vm_mesh *m = vm_run_mesh(r);
	for (long k = 0; k < s->warmup; k++)
		if (vm_run_advance(r, &d)) {
			vm_diag_print(&d, stderr);
			return 1;
		}
	/* the floor: the warmed-up mesh with a fresh factor (T1s never run on it) */
	vm_run *fl = NULL;
	int evals = evals_per_step(r), force_only = !r->dissipation.slot->p->topology;
	if (evals && !vm_state_write(warm, m, vm_run_ctx(r)->t, 0))
		fl = open_run(pl, warm, NULL, &d);
	vm_run_timing t0 = *vm_run_timing_get(r);
	double f0 = num(r, "factorizations"), o0 = num(r, "orderings"), time0 = vm_run_ctx(r)->t;
	double u0 = num(r, "profile_update_seconds"), r0 = num(r, "profile_refresh_seconds");
	double p0 = num(r, "profile_order_seconds");
	double *dt = malloc(s->steps * sizeof(double)), *fdt = malloc(s->steps * sizeof(double));
	long nf = 0, every = s->steps / 10 > 0 ? s->steps / 10 : 1;
	double total = 0;
	for (long k = 0; k < s->steps; k++) {
		double a = vm_now();
		/* a step as vmflow run takes it: the watchdog and the observers on their
		 * schedules are part of vm_run_advance */
		if (vm_run_advance(r, &d)) {
			vm_diag_print(&d, stderr);
			return 1;
		}
		dt[k] = vm_now() - a;
		total += dt[k];
		/* the floor, interleaved: as many right-hand sides as steps, in ten bursts */
		for (long q = 0; fl && (k + 1) % every == 0 && q < every && nf < s->steps; q++) {
			double b = vm_now(), fb = vm_run_timing_get(fl)->forces;
			if (vm_run_eval(fl, &d)) {
				vm_diag_print(&d, stderr);
				return 1;
			}
			double one = force_only ? vm_run_timing_get(fl)->forces - fb : vm_now() - b;
			fdt[nf++] = one * evals;
		}
	}
	vm_run_timing t1 = *vm_run_timing_get(r);
	double sim = vm_run_ctx(r)->t - time0, n = (double)s->steps, us = 1e6 / n;
	qsort(dt, s->steps, sizeof(double), cmpd);
	qsort(fdt, nf, sizeof(double), cmpd);
	double floor_us = nf ? 1e6 * fdt[nf / 2] : NAN, mean_us = 1e6 * total / n;
	double upd = num(r, "profile_update_seconds") - u0, ref = num(r, "profile_refresh_seconds") - r0;
	double ord = num(r, "profile_order_seconds") - p0, topo = t1.topology - t0.topology;
	printf("%-44s %6d %8.1f %8.1f %8.1f %5.2f | %8.2f %7.0f %6.1f %5.2f | %7.1f %7.1f %6.1f "
	       "%7.1f %7.1f %7.1f %6.1f %5.2f %5.1f | %7.1f %7ld\n",
	       s->label, m->nv, 1e6 * dt[s->steps / 2], mean_us, floor_us, mean_us / floor_us,
	       1e3 * total / sim, (t1.t1_count - t0.t1_count) / sim,
	       (num(r, "factorizations") - f0) / sim, (num(r, "orderings") - o0) / sim,
	       us * (t1.forces - t0.forces), us * (t1.solve - t0.solve), us * (t1.t1 - t0.t1),
	       us * upd, us * ref, us * ord, us * (topo - upd - ref - ord),
	       us * (t1.observers - t0.observers), us * (t1.watchdog - t0.watchdog), 1e3 * setup,
	       peak_rss_kb() / 1024);
	fflush(stdout);
	free(dt);
	free(fdt);
	if (fl)
		vm_run_free(fl);
	vm_run_free(r);
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	return system(cmd) ? 1 : 0;
}

int main(int argc, char **argv)
{
	vm_process_tune();
	const char *src = getenv("VMFLOW_SOURCE_DIR"), *sc = getenv("VMFLOW_SCENES");
	char srcdir[4096], scenes[4096];
	snprintf(srcdir, sizeof srcdir, "%s", src ? src : VMFLOW_SOURCE_DIR);
	snprintf(scenes, sizeof scenes, "%s", sc ? sc : "");
	if (!sc)
		snprintf(scenes, sizeof scenes, "%s", VMFLOW_SCENES_DIR);
	scene user = {"", NULL, {0}, 2000, 2000, NULL};
	int outputs = 0, ns = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--set") && i + 1 < argc && ns < 9)
			user.sets[ns++] = argv[++i];
		else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
			user.steps = atol(argv[++i]);
		else if (!strcmp(argv[i], "--warmup") && i + 1 < argc)
			user.warmup = atol(argv[++i]);
		else if (!strcmp(argv[i], "--state") && i + 1 < argc)
			user.state = argv[++i];
		else if (!strcmp(argv[i], "--scenes") && i + 1 < argc)
			snprintf(scenes, sizeof scenes, "%s", argv[++i]);
		else if (!strcmp(argv[i], "--outputs"))
			outputs = 1;
		else if (argv[i][0] == '-') {
			fprintf(stderr, "usage: vmflow_bench [--scenes DIR] | FILE.yaml [--set K=V]... "
					"[--state S.json] [--steps N] [--warmup W] [--outputs]\n");
			return 2;
		} else
			user.file = user.label = argv[i];
	}
	if (user.steps < 1)
		user.steps = 1;
	printf("%-44s %6s %8s %8s %8s %5s | %8s %7s %6s %5s | %7s %7s %6s %7s %7s %7s %6s %5s "
	       "%5s | %7s %7s\n",
	       "scene (us per step; per unit of time)", "nv", "median", "mean", "floor", "x",
	       "ms/time", "T1s", "fac", "ord", "forces", "solve", "T1", "updates", "refresh",
	       "order", "other", "obs", "wdog", "setupms", "RSS_MB");
	if (user.file) {
		user.warmup = user.state && user.warmup == 2000 ? 0 : user.warmup;
		return bench(&user, srcdir, ".", outputs);
	}
#define PROFILE "dissipation.profile=true"
#define STORM "forces.1.zeta=0.04"
#define EULER "integrator={plugin: euler, dt: 0.01}" /* the study's; configs default to heun */
	const scene std[] = {
		/* substrate friction developed (bench/make_scenes.sh, t = 2000): 200 time units
		 * at the study's Euler 0.01, ~30 T1s a step; its floor is the force pass alone */
		{"substrate 48x14 t2000 euler 0.01", "configs/channel_substrate.yaml", {0}, 0, 20000,
		 "channel48x14_substrate_t2000.json"},
		{"channel 48x14 internal (auto)", "configs/channel_internal.yaml", {PROFILE, EULER}, 20000,
		 20000, NULL},
		{"channel 48x14 internal (updown)", "configs/channel_internal.yaml",
		 {PROFILE, EULER, "dissipation.update=updown"}, 20000, 20000, NULL},
		{"channel 48x14 internal (cholmod_updown)", "configs/channel_internal.yaml",
		 {PROFILE, EULER, "dissipation.update=cholmod_updown"}, 20000, 20000, NULL},
		{"channel 48x14 internal (refactorize)", "configs/channel_internal.yaml",
		 {PROFILE, EULER, "dissipation.update=refactorize"}, 20000, 20000, NULL},
		/* developed states (bench/make_scenes.sh): 50 time units each, the flowing channel
		 * 250 (a long run's steady cost: the first ordering of a loaded state and the
		 * provisional one after it are paid once a run) */
		{"storm 48x14 heun 0.08 (auto)", "configs/channel_internal.yaml",
		 {PROFILE, STORM, "integrator={plugin: heun, dt: 0.08}"}, 0, 625,
		 "channel48x14_zeta0.04_t1storm.json"},
		{"storm 48x14 heun 0.08 (refactorize)", "configs/channel_internal.yaml",
		 {PROFILE, STORM, "integrator={plugin: heun, dt: 0.08}",
		  "dissipation.update=refactorize"},
		 0, 625, "channel48x14_zeta0.04_t1storm.json"},
		{"storm 48x14 euler 0.01 (auto)", "configs/channel_internal.yaml",
		 {PROFILE, STORM, EULER}, 0, 5000, "channel48x14_zeta0.04_t1storm.json"},
		{"storm 48x14 euler 0.01 (refactorize)", "configs/channel_internal.yaml",
		 {PROFILE, STORM, EULER, "dissipation.update=refactorize"}, 0, 5000,
		 "channel48x14_zeta0.04_t1storm.json"},
		{"flowing 48x14 heun 0.16 (auto)", "configs/channel_internal.yaml",
		 {PROFILE, "integrator={plugin: heun, dt: 0.16}"},
		 0, 1563, "channel48x14_zeta0.1_flowing.json"},
		{"flowing 48x14 euler 0.01 (auto)", "configs/channel_internal.yaml",
		 {PROFILE, EULER}, 0, 25000,
		 "channel48x14_zeta0.1_flowing.json"},
		{"box 200x200 t168 heun 0.16 (auto)", "configs/periodic_internal.yaml",
		 {PROFILE, "tissue.cells=[200, 200]",
		  "integrator={plugin: heun, dt: 0.16}"},
		 0, 12, "periodic200x200_zeta0.1_t168.json.gz"},
		{"box 200x200 t168 heun 0.16 (refactorize)", "configs/periodic_internal.yaml",
		 {PROFILE, "tissue.cells=[200, 200]",
		  "integrator={plugin: heun, dt: 0.16}", "dissipation.update=refactorize"},
		 0, 12, "periodic200x200_zeta0.1_t168.json.gz"},
		{"box 200x200 lattice euler 0.01", "configs/periodic_internal.yaml",
		 {PROFILE, "tissue.cells=[200, 200]"}, 200, 200, NULL},
	};
	for (unsigned k = 0; k < sizeof std / sizeof std[0]; k++)
		if (bench(&std[k], srcdir, scenes, 1))
			return 1;
	return 0;
}
