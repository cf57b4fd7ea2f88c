/* accuracy: speed against accuracy for every integrator, and where each fails.
 *
 *   vmflow_accuracy STATE.json [STATE2.json ...] [-o DIR] [--window T] [--quick]
 *
 * STATEs are flowing 48 x 14 internal channels (zeta = 0.1; one per seed). Three parts,
 * each a CSV in DIR (default docs/figures/accuracy):
 *
 *  trajectory.csv  from the first state, T1s off, over 0.2 time units (no junction
 *                  reaches zero length): the largest vertex distance to an rk4
 *                  dt = 1/2560 reference, and the wall time per
 *                  unit of simulated time, for each method over a range of dt (bs32: atol)
 *  observables.csv from every state, T1s on, over a window of --window (default 1000):
 *                  v_bar and the MSD exponent beta per method and setting and state, and
 *                  the wall time per unit time with the study's observers sampling
 *  stability.csv   the largest dt that runs to t = 200 from the first state without a
 *                  blow-up, by bisection in log dt, for each integrator and dissipation
 *                  model (the adaptive bs32: whether it carries on with max_dt = 4)
 *
 * tools/plot_accuracy.py draws the chart from them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"
#include "run/run_state.h"

static const char *scene =
	"vmflow: 1\nseed: 1\ntissue: {state: %s}\n"
	"boundary: {plugin: channel, ny_includes_wall_rows: true}\n"
	"forces:\n  - {plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}\n"
	"  - {plugin: active_nematic, zeta: 0.1}\n"
	"dissipation: %s\nintegrator: %s\n"
	"t1: {enabled: %s, threshold: 0.01, new_length: 0.011}\n"
	"watchdog: {every: 100, on_defect: warn}\ncheckpoint: {enabled: false}\n"
	"stages: [{name: measure, until: %.17g}]\n%s";
/* the observables part samples every 8 time units (a whole number of steps of every dt) */
static const char *observers =
	"observers:\n  - {plugin: msd, interval: 8, window: measure}\n  - {plugin: mean_velocity, interval: 8, window: measure}\n";

typedef struct result {
	int ok;
	double wall, t, steps, v_bar, beta;
	double *x; /* final positions (when asked) */
	int nv;
	char err[512];
} result;

/* one run from state to time `until` (the state's own time + duration) */
static result run(const char *state, const char *diss, const char *integ, int t1,
		  double duration, int keep_x, int observe)
{
	result res = {0};
	vm_diag d = {0};
	vm_registry *reg = vm_registry_new();
	vm_mesh *m0;
	double t0;
	char err[256];
	if (vm_state_read(state, &m0, &t0, err, sizeof err)) {
		fprintf(stderr, "%s: %s\n", state, err);
		exit(1);
	}
	vm_mesh_free(m0);
	char yaml[4096], dir[64] = "/tmp/vmflow-accuracy-XXXXXX";
	snprintf(yaml, sizeof yaml, scene, state, diss, integ, t1 ? "true" : "false",
		 t0 + duration, observe ? observers : "observers: []\n");
	vm_pipeline *pl = vm_pipeline_load_text("accuracy.yaml", yaml, NULL, 0, reg, &d);
	if (!pl || !mkdtemp(dir)) {
		vm_diag_print(&d, stderr);
		exit(1);
	}
	/* only the observables part writes (and times) observers */
	vm_run_opts o = {.outdir = observe ? dir : NULL};
	vm_run *r;
	if (vm_run_create(&r, pl, &o, &d)) {
		vm_diag_print(&d, stderr);
		exit(1);
	}
	double w0 = vm_now();
	int rc = vm_run_execute(r, &d);
	res.wall = vm_now() - w0;
	res.ok = rc == VM_OK;
	res.t = r->ctx.t - t0;
	res.steps = (double)r->ctx.step;
	res.v_bar = vm_run_summary_num(r, "v_bar");
	res.beta = vm_run_summary_num(r, "msd_beta");
	for (int i = 0; !res.ok && i < d.n && !res.err[0]; i++) /* the first error */
		if (strstr(d.msg[i], "error:"))
			snprintf(res.err, sizeof res.err, "%s", d.msg[i]);
	if (keep_x) {
		vm_mesh *m = vm_run_mesh(r);
		res.nv = m->nv;
		res.x = malloc(2 * m->nv * sizeof(double));
		memcpy(res.x, m->x, 2 * m->nv * sizeof(double));
	}
	vm_run_free(r);
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	if (system(cmd))
		fprintf(stderr, "could not remove %s\n", dir);
	return res;
}

static FILE *open_csv(const char *dir, const char *name, const char *header)
{
	char path[4200];
	snprintf(path, sizeof path, "%s/%s.csv", dir, name);
	FILE *f = fopen(path, "w");
	if (!f) {
		perror(path);
		exit(1);
	}
	fprintf(f, "%s\n", header);
	return f;
}

static double dist(const result *a, const result *b, double lx)
{
	double e = 0;
	for (int i = 0; i < a->nv; i++) {
		double dx = a->x[2 * i] - b->x[2 * i], dy = a->x[2 * i + 1] - b->x[2 * i + 1];
		dx -= lx * round(dx / lx);
		double h = hypot(dx, dy);
		e = h > e ? h : e;
	}
	return e;
}

typedef struct setting {
	const char *method;
	double value; /* dt, or atol for bs32 */
} setting;

static void integ_text(const setting *s, char *buf, int n)
{
	if (!strcmp(s->method, "bs32"))
		snprintf(buf, n, "{plugin: bs32, dt: 0.01, atol: %g, rtol: 0, max_dt: 1}", s->value);
	else
		snprintf(buf, n, "{plugin: %s, dt: %g}", s->method, s->value);
}

static const char *internal = "{plugin: internal, eta: 1, xi: 1e-5}";

static void trajectory(const char *state, const char *dir, int quick)
{
	FILE *f = open_csv(dir, "trajectory", "method,setting,error,wall_per_time,steps");
	/* short enough that no junction shrinks through zero: T1s are off, and a junction
	 * passing through zero length is where the forces are not smooth */
	const double T = 0.2;
	result ref = run(state, internal, "{plugin: rk4, dt: 0.000390625}", 0, T, 1, 0);
	vm_mesh *m;
	double t0;
	char err[256];
	vm_state_read(state, &m, &t0, err, sizeof err);
	double lx = m->box.lx;
	vm_mesh_free(m);
	setting all[] = {
		{"euler", 0.04}, {"euler", 0.02}, {"euler", 0.01}, {"euler", 0.005}, {"euler", 0.0025},
		{"heun", 0.1}, {"heun", 0.05}, {"heun", 0.025}, {"heun", 0.0125}, {"heun", 0.00625},
		{"rk4", 0.2}, {"rk4", 0.1}, {"rk4", 0.05}, {"rk4", 0.025},
		{"bs32", 1e-4}, {"bs32", 1e-5}, {"bs32", 1e-6}, {"bs32", 1e-7}, {"bs32", 1e-8},
	};
	int n = sizeof all / sizeof all[0];
	for (int k = 0; k < n; k++) {
		char it[256];
		integ_text(&all[k], it, sizeof it);
		double best = INFINITY;
		result r = {0};
		for (int rep = 0; rep < (quick ? 1 : 3); rep++) { /* the fastest of three */
			free(r.x);
			r = run(state, internal, it, 0, T, 1, 0);
			best = r.wall < best ? r.wall : best;
		}
		if (!r.ok) {
			fprintf(stderr, "trajectory %s %g failed: %s\n", all[k].method, all[k].value,
				r.err);
			continue;
		}
		double e = dist(&r, &ref, lx);
		fprintf(f, "%s,%g,%.6g,%.6g,%.0f\n", all[k].method, all[k].value, e, best / T, r.steps);
		printf("trajectory  %-6s %-8g error %9.3g  wall/time %8.4f s  steps %.0f\n",
		       all[k].method, all[k].value, e, best / T, r.steps);
		fflush(stdout);
		free(r.x);
	}
	free(ref.x);
	fclose(f);
}

static void observables(char **states, int ns, const char *dir, double window, int quick)
{
	FILE *f = open_csv(dir, "observables", "method,setting,state,v_bar,msd_beta,wall_per_time,steps,status");
	setting all[] = {
		{"euler", 0.01}, {"euler", 0.02}, {"euler", 0.04}, {"euler", 0.08},
		{"heun", 0.04}, {"heun", 0.08}, {"heun", 0.16},
		{"rk4", 0.1}, {"rk4", 0.2}, {"rk4", 0.4},
		{"bs32", 1e-3}, {"bs32", 1e-4}, {"bs32", 1e-5},
	};
	int n = quick ? 4 : (int)(sizeof all / sizeof all[0]);
	for (int k = 0; k < n; k++) {
		char it[256];
		integ_text(&all[k], it, sizeof it);
		for (int s = 0; s < ns; s++) {
			result r = run(states[s], internal, it, 1, window, 0, 1);
			fprintf(f, "%s,%g,%d,%.8g,%.6g,%.6g,%.0f,%s\n", all[k].method, all[k].value,
				s + 1, r.v_bar, r.beta, r.wall / window, r.steps,
				r.ok ? "finished" : "failed");
			printf("observables %-6s %-8g state %d  v_bar %10.6f  beta %6.3f  wall/time "
			       "%8.4f s%s%s\n",
			       all[k].method, all[k].value, s + 1, r.v_bar, r.beta, r.wall / window,
			       r.ok ? "" : "  FAILED: ", r.ok ? "" : r.err);
			fflush(stdout);
		}
	}
	fclose(f);
}

static int stable(const char *state, const char *diss, const char *method, double dt)
{
	char it[256];
	if (!strcmp(method, "bs32"))
		snprintf(it, sizeof it, "{plugin: bs32, dt: %g, max_dt: %g}", dt, dt);
	else
		snprintf(it, sizeof it, "{plugin: %s, dt: %g}", method, dt);
	result r = run(state, diss, it, 1, 200, 0, 0);
	return r.ok;
}

static void stability(const char *state, const char *dir, int quick)
{
	FILE *f = open_csv(dir, "stability", "method,dissipation,largest_stable_dt,smallest_unstable_dt");
	const char *methods[] = {"euler", "heun", "rk4", "bs32"};
	const char *diss[][2] = {{"substrate", "{plugin: substrate, xi: 1}"},
				 {"internal", "{plugin: internal, eta: 1, xi: 1e-5}"},
				 {"mixed_xi0.1", "{plugin: mixed, eta: 1, xi: 0.1}"}};
	for (int di = 0; di < 3; di++)
		for (int mi = 0; mi < 4; mi++) {
			double lo = 0.01, hi = 4;
			if (!stable(state, diss[di][1], methods[mi], lo)) {
				fprintf(f, "%s,%s,<0.01,0.01\n", methods[mi], diss[di][0]);
				continue;
			}
			if (stable(state, diss[di][1], methods[mi], hi)) {
				fprintf(f, "%s,%s,>=%g,\n", methods[mi], diss[di][0], hi);
				printf("stability   %-6s %-12s stable up to dt = %g (the largest tried)\n",
				       methods[mi], diss[di][0], hi);
				continue;
			}
			for (int it = 0; it < (quick ? 4 : 8); it++) {
				double mid = sqrt(lo * hi);
				if (stable(state, diss[di][1], methods[mi], mid))
					lo = mid;
				else
					hi = mid;
			}
			fprintf(f, "%s,%s,%.4g,%.4g\n", methods[mi], diss[di][0], lo, hi);
			printf("stability   %-6s %-12s largest stable dt %.4g (fails at %.4g)\n",
			       methods[mi], diss[di][0], lo, hi);
			fflush(stdout);
		}
	fclose(f);
}

int main(int argc, char **argv)
{
	vm_process_tune();
	char *states[16];
	int ns = 0, quick = 0;
	const char *dir = NULL, *parts = "tos";
	double window = 1000;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o") && i + 1 < argc)
			dir = argv[++i];
		else if (!strcmp(argv[i], "--window") && i + 1 < argc)
			window = atof(argv[++i]);
		else if (!strcmp(argv[i], "--parts") && i + 1 < argc)
			parts = argv[++i];
		else if (!strcmp(argv[i], "--quick"))
			quick = 1;
		else if (argv[i][0] == '-' || ns == 16) {
			fprintf(stderr, "usage: vmflow_accuracy STATE.json [STATE.json ...] [-o DIR] "
					"[--window T] [--parts tos] [--quick]\n");
			return 2;
		} else
			states[ns++] = argv[i];
	}
	if (!ns) {
		fprintf(stderr, "vmflow_accuracy: give at least one flowing state (see "
				"docs/integrators.md for how to make one)\n");
		return 2;
	}
	char def[4200];
	if (!dir) {
		snprintf(def, sizeof def, "%s/docs/figures/accuracy", VMFLOW_SOURCE_DIR);
		dir = def;
	}
	mkdir(dir, 0755);
	if (strchr(parts, 't'))
		trajectory(states[0], dir, quick);
	if (strchr(parts, 'o'))
		observables(states, ns, dir, window, quick);
	if (strchr(parts, 's'))
		stability(states[0], dir, quick);
	return 0;
}
