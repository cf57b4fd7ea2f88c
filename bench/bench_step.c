/* bench_step: microseconds per time step, split by phase, and peak memory.
 *
 *   vmflow_bench                       the standard scenes (48 x 14 channel, substrate and
 *                                      internal with the three T1 update paths; 200 x 200 box)
 *   vmflow_bench FILE.yaml [--set K=V]... [--steps N] [--warmup W] [--outputs]
 *
 * Each scene warms up W steps (T1s start once the tissue has left the lattice), then times
 * N steps one by one: median and mean per step, and the share of forces, solve, T1 pass,
 * factor updates (topology, including re-analyses: fac/1k counts the factorizations per
 * 1000 steps), observers (obs) and the mesh watchdog (wdog). --outputs writes observer files to a
 * scratch folder and lets them sample when due, so that their cost is counted (the
 * standard scenes do, with their configs' observers). Figures go to stdout as a table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "internal.h"
#include "run_state.h"

typedef struct scene {
	const char *label, *file;
	const char *sets[8];
	long warmup, steps;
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

static int bench(const scene *s, const char *srcdir, int outputs)
{
	char file[4096];
	snprintf(file, sizeof file, "%s%s%s", s->file[0] == '/' ? "" : srcdir,
		 s->file[0] == '/' ? "" : "/", s->file);
	int nsets = 0;
	while (nsets < 8 && s->sets[nsets])
		nsets++;
	vm_diag d = {0};
	vm_registry *reg = vm_registry_new();
	vm_pipeline *pl = vm_pipeline_load(file, s->sets, nsets, reg, &d);
	if (!pl) {
		vm_diag_print(&d, stderr);
		return 1;
	}
	char dir[64] = "";
	if (outputs) {
		snprintf(dir, sizeof dir, "/tmp/vmflow-bench-XXXXXX");
		if (!mkdtemp(dir))
			return 1;
	}
	vm_run_opts o = {.outdir = outputs ? dir : NULL};
	vm_run *r;
	double w0 = vm_now();
	if (vm_run_create(&r, pl, &o, &d) || vm_run_eval(r, &d)) {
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
	vm_run_timing t0 = *vm_run_timing_get(r);
	double f0 = vm_run_summary_num(r, "factorizations");
	double *dt = malloc(s->steps * sizeof(double));
	double tot0 = vm_now();
	for (long k = 0; k < s->steps; k++) {
		double a = vm_now();
		if (vm_run_advance(r, &d) || vm_run_watch(r, &d) ||
		    (outputs && vm_run_observe(r, &d))) {
			vm_diag_print(&d, stderr);
			return 1;
		}
		dt[k] = vm_now() - a;
	}
	double total = vm_now() - tot0;
	vm_run_timing t1 = *vm_run_timing_get(r);
	double refac = vm_run_summary_num(r, "factorizations") - f0;
	qsort(dt, s->steps, sizeof(double), cmpd);
	double n = (double)s->steps, us = 1e6 / n;
	printf("%-40s %6d %7.1f %7.1f | %6.1f %6.1f %6.1f %6.1f %5.2f %5.1f | %6.2f %6.1f %8.1f "
	       "%7ld\n",
	       s->label, m->nv, 1e6 * dt[s->steps / 2], 1e6 * total / n,
	       us * (t1.forces - t0.forces), us * (t1.solve - t0.solve), us * (t1.t1 - t0.t1),
	       us * (t1.topology - t0.topology), us * (t1.observers - t0.observers),
	       us * (t1.watchdog - t0.watchdog), (t1.t1_count - t0.t1_count) / n,
	       isnan(refac) ? 0 : 1000 * refac / n, 1e3 * setup, peak_rss_kb() / 1024);
	fflush(stdout);
	free(dt);
	vm_run_free(r);
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	if (outputs) {
		char cmd[128];
		snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
		if (system(cmd))
			return 1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	vm_process_tune();
	const char *src = getenv("VMFLOW_SOURCE_DIR");
	char srcdir[4096];
	snprintf(srcdir, sizeof srcdir, "%s", src ? src : VMFLOW_SOURCE_DIR);
	scene user = {"", NULL, {0}, 2000, 2000};
	int outputs = 0, ns = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--set") && i + 1 < argc && ns < 7)
			user.sets[ns++] = argv[++i];
		else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
			user.steps = atol(argv[++i]);
		else if (!strcmp(argv[i], "--warmup") && i + 1 < argc)
			user.warmup = atol(argv[++i]);
		else if (!strcmp(argv[i], "--outputs"))
			outputs = 1;
		else if (argv[i][0] == '-') {
			fprintf(stderr, "usage: vmflow_bench [FILE.yaml [--set K=V]... [--steps N] "
					"[--warmup W] [--outputs]]\n");
			return 2;
		} else
			user.file = user.label = argv[i];
	}
	if (user.steps < 1)
		user.steps = 1;
	printf("%-40s %6s %7s %7s | %6s %6s %6s %6s %5s %5s | %6s %6s %8s %7s\n",
	       "scene (us per step)", "nv", "median", "mean", "forces", "solve", "T1", "update", "obs",
	       "wdog", "T1/stp", "fac/1k", "setup_ms", "RSS_MB");
	if (user.file)
		return bench(&user, srcdir, outputs);
	const scene std[] = {
		{"channel 48x14 substrate", "configs/channel_substrate.yaml", {0}, 20000, 20000},
		{"channel 48x14 internal (updown)", "configs/channel_internal.yaml", {0}, 20000, 20000},
		{"channel 48x14 internal (cholmod_updown)", "configs/channel_internal.yaml",
		 {"dissipation.update=cholmod_updown"}, 20000, 20000},
		{"channel 48x14 internal (refactor)", "configs/channel_internal.yaml",
		 {"dissipation.update=refactorize"}, 20000, 20000},
		{"periodic 200x200 internal", "configs/periodic_internal.yaml",
		 {"tissue.cells=[200, 200]"}, 200, 200},
	};
	for (unsigned k = 0; k < sizeof std / sizeof std[0]; k++)
		if (bench(&std[k], srcdir, 1))
			return 1;
	return 0;
}
