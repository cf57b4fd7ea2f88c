/* Noise (docs/stochastic.md): the integrators' weak order with one increment per step
 * (Ornstein-Uhlenbeck), the per-plugin streams, brownian's diffusion (MSD = 4 T t / xi,
 * every fixed-step integrator, walls still) and its equilibrium: the mean excess energy of
 * a solid tissue near its minimum at the equipartition value, under substrate, internal
 * and mixed friction alike. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"
#include "run/run_state.h"

/* ---- the schemes: an Ornstein-Uhlenbeck process dx = -lam x dt + sqrt(2 D) dW ---- */

/* each coordinate's right-hand side is -lam x + eta, eta the step's noise force, fixed
 * for every stage of the step (what a stochastic force gives) */
typedef struct ou {
	double lam, eta;
} ou;

static int ou_eval(void *data, double t, const double *x, double *f, double *v)
{
	(void)t;
	const ou *o = data;
	f[0] = v[0] = -o->lam * x[0] + o->eta;
	f[1] = v[1] = 0;
	return VM_OK;
}

static void ou_trying(void *data, double dt)
{
	(void)data;
	(void)dt;
}

/* One step of the integrator on x' = -lam x + eta is x1 = A x0 + B eta (the schemes are
 * linear): A and B measured by two steps of the real plugin. */
static void ou_map(const char *integ, double lam, double h, double *A, double *B)
{
	char yaml[512];
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {lattice: hexagonal, cells: [4, 4]}\n"
		 "boundary: {plugin: periodic}\nforces: [{plugin: area_perimeter}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: %s, dt: %g}\n"
		 "stages: [{until: %g}]\n", integ, h, 10 * h);
	th_run t;
	th_open(&t, yaml, NULL);
	vm_run *r = t.run;
	const vm_plugin *p = r->integrator.slot->p;
	ou o = {lam, 0};
	vm_rhs rhs = {ou_eval, &o, ou_trying};
	int nv = t.m->nv;
	double *x0 = malloc(2 * nv * sizeof(double));
	memcpy(x0, t.m->x, 2 * nv * sizeof(double));
	double dt = h;
	t.m->x[0] = 1;
	t.m->x[1] = 0;
	ck_assert_int_eq(p->step(r->integrator.state, t.ctx, &rhs, &dt, h), VM_OK);
	*A = t.m->x[0];
	t.m->x[0] = 0;
	o.eta = 1;
	ck_assert_int_eq(p->step(r->integrator.state, t.ctx, &rhs, &dt, h), VM_OK);
	*B = t.m->x[0];
	memcpy(t.m->x, x0, 2 * nv * sizeof(double));
	free(x0);
	th_close(&t);
}

/* The stationary variance over its exact value D / lam, with eta = sqrt(2 D) dW / h,
 * Var eta = 2 D / h: Var x = B^2 (2 D / h) / (1 - A^2). And E x(T)^2 from x(0) = 0 over
 * its exact D / lam (1 - exp(-2 lam T)). */
static void ou_moments(const char *integ, double lam, double h, double T, double *stat,
		       double *trans)
{
	double A, B;
	ou_map(integ, lam, h, &A, &B);
	*stat = B * B * 2 * lam / (h * (1 - A * A));
	long n = lround(T / h);
	*trans = B * B * 2 / h * (1 - pow(A, 2 * n)) / (1 - A * A) * lam /
		 (1 - exp(-2 * lam * T));
}

START_TEST(weak_orders)
{
	/* lam = 1; h from 0.4 to 0.05: the error of both moments halves (euler: weak order
	 * 1) or quarters (heun, rk4: order 2 for additive noise with one increment per
	 * step; rk4 is no better than heun, as it freezes the noise over the step) */
	const char *names[] = {"euler", "heun", "rk4"};
	const double order[] = {1, 2, 2};
	for (int k = 0; k < 3; k++) {
		double es[4], et[4], h = 0.4;
		for (int j = 0; j < 4; j++, h /= 2) {
			double s, tr;
			ou_moments(names[k], 1, h, 2, &s, &tr);
			es[j] = fabs(s - 1);
			et[j] = fabs(tr - 1);
			printf("weak order %s: h = %g: stationary variance ratio %.6f, E x(2)^2 ratio "
			       "%.6f\n", names[k], h, s, tr);
		}
		double ps = log2(es[2] / es[3]), pt = log2(et[2] / et[3]);
		printf("weak order %s: %.3f (stationary), %.3f (at T = 2)\n", names[k], ps, pt);
		ck_assert_msg(fabs(ps - order[k]) < 0.1 && fabs(pt - order[k]) < 0.1,
			      "%s: weak orders %g, %g; expected %g", names[k], ps, pt, order[k]);
	}
}
END_TEST

/* ---- brownian ---- */

static const char *thermal =
	"vmflow: 1\nseed: %d\ntissue: {lattice: hexagonal, cells: [%d, %d], perturb: %g}\n"
	"boundary: {plugin: %s}\nforces:\n%s  - {plugin: brownian, T: %g}\n"
	"dissipation: %s\nintegrator: {plugin: %s, dt: %g}\nt1: {enabled: false}\n"
	"stages: [{until: %g}]\n";

static void open_thermal(th_run *t, int seed, int n, double perturb, const char *bnd,
			 const char *energy, double T, const char *diss, const char *integ,
			 double dt, double until)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, thermal, seed, n, n, perturb, bnd, energy, T, diss, integ, dt,
		 until);
	th_open(t, yaml, NULL);
}

/* the noise force at the start (any force before it gives none) */
static double *noise_at_start(int seed, double perturb, const char *before)
{
	th_run t;
	open_thermal(&t, seed, 6, perturb, "periodic", before, 0.01, "{plugin: substrate}",
		     "euler", 0.01, 1);
	th_eval(&t);
	int n = 2 * t.m->nv;
	double *f = malloc(n * sizeof(double));
	memcpy(f, t.m->f, n * sizeof(double));
	th_close(&t);
	return f;
}

START_TEST(streams_are_the_slots_own)
{
	/* the perturbation draws from the run's generator before any plugin starts: the
	 * noise of brownian's slot does not move with it, but does with the seed and slot */
	double *a = noise_at_start(3, 0, ""), *b = noise_at_start(3, 0.2, ""),
	       *c = noise_at_start(4, 0, "");
	int n = 2 * 2 * 36, same = 1, diff = 0;
	for (int i = 0; i < n; i++) {
		same &= a[i] == b[i];
		diff += a[i] != c[i];
	}
	ck_assert_msg(same, "brownian's noise changed with the run generator's draws");
	ck_assert_int_eq(diff, n);
	/* another slot (forces[1] behind a force that gives none here): another stream */
	double *d = noise_at_start(3, 0, "  - {plugin: active_nematic, zeta: 0}\n");
	diff = 0;
	for (int i = 0; i < n; i++)
		diff += a[i] != d[i];
	ck_assert_int_eq(diff, n);
	/* the moments of one step's noise force: mean 0, variance 2 T xi / dt = 2 */
	double s1 = 0, s2 = 0;
	for (int i = 0; i < n; i++) {
		s1 += a[i];
		s2 += a[i] * a[i];
	}
	ck_assert_double_lt(fabs(s1 / n), 4 * sqrt(2.0 / n));
	ck_assert_double_lt(fabs(s2 / n / 2 - 1), 4 * sqrt(2.0 / n));
	free(a);
	free(b);
	free(c);
	free(d);
}
END_TEST

/* Free vertices under substrate friction xi = 2 and no other force: each a random walk,
 * MSD(t) = 4 T t / xi, with every fixed-step integrator (heun with the noise drawn at
 * every stage would give half, rk4 a quarter); in a channel the walls never move. */
START_TEST(free_diffusion)
{
	const char *names[] = {"euler", "heun", "rk4"};
	double T = 0.005, xi = 2, until = 2;
	for (int k = 0; k < 3; k++) {
		for (int ch = 0; ch < 2; ch++) {
			th_run t;
			open_thermal(&t, 11 + k, 40, 0, ch ? "channel" : "periodic", "", T,
				     "{plugin: substrate, xi: 2}", names[k], 0.02, until);
			int nv = t.m->nv;
			double *x0 = malloc(2 * nv * sizeof(double));
			memcpy(x0, t.m->x, 2 * nv * sizeof(double));
			ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
			double s = 0, s2 = 0;
			int nfree = 0, moved_wall = 0;
			for (int i = 0; i < nv; i++) {
				double d[2];
				vm_box_delta(&t.m->box, x0 + 2 * i, t.m->x + 2 * i, d);
				double q = d[0] * d[0] + d[1] * d[1];
				if (t.m->fixed[i]) {
					moved_wall += q != 0;
					continue;
				}
				s += q;
				s2 += q * q;
				nfree++;
			}
			double msd = s / nfree, err = sqrt((s2 / nfree - msd * msd) / nfree);
			double want = 4 * T * until / xi;
			printf("free diffusion %s%s: MSD %.5g +- %.2g, 4 T t / xi = %.5g (ratio %.4f, "
			       "%d free vertices)\n", names[k], ch ? " (channel)" : "", msd, err,
			       want, msd / want, nfree);
			ck_assert_int_eq(moved_wall, 0);
			ck_assert_msg(fabs(msd - want) < 4 * err, "%s: MSD %g +- %g, expected %g",
				      names[k], msd, err, want);
			free(x0);
			th_close(&t);
		}
	}
}
END_TEST

/* The dissipation plugins' noise factor: B B' = M to round-off, per component, with M =
 * xi I + eta (graph Laplacian) on the free vertices (a free vertex next to a wall keeps
 * its full degree on the diagonal) and nothing on fixed ones; B's columns from unit
 * vectors through the plugin's own noise hook. */
START_TEST(noise_factor_is_M)
{
	const char *diss[] = {"{plugin: internal, eta: 1, xi: 0.01}", "{plugin: mixed, eta: 2, xi: 0.5}",
			      "{plugin: substrate, xi: 3}", "{plugin: mixed, eta: 0, xi: 0.7}",
			      "{plugin: internal, eta: 1, xi: 0.01}"};
	const double xi[] = {0.01, 0.5, 3, 0.7, 0.01}, eta[] = {1, 2, 0, 0, 1};
	for (int k = 0; k < 5; k++) {
		th_run t;
		/* the last: after an active run's T1s, on the factor their updates kept */
		if (k < 4)
			open_thermal(&t, 2, 6, 0.1, "channel", "", 0.01, diss[k], "euler", 0.01, 1);
		else
			th_open(&t,
				"vmflow: 1\nseed: 2\ntissue: {lattice: hexagonal, cells: [12, 8]}\n"
				"boundary: {plugin: channel}\nforces:\n"
				"  - {plugin: area_perimeter, K_P: 0.02, p0: 3.85}\n"
				"  - {plugin: active_nematic, zeta: 0.2}\n"
				"  - {plugin: brownian, T: 0.001}\n"
				"dissipation: {plugin: internal, eta: 1, xi: 0.01}\n"
				"integrator: {plugin: euler, dt: 0.01}\n"
				"watchdog: {on_defect: warn}\nstages: [{until: 30}]\n",
				NULL);
		if (k == 4) {
			vm_run_execute(t.run, &t.d); /* watchdog warnings or not: the factor counts */
			ck_assert_int_gt(t.ctx->t1_count, 10);
		}
		th_eval(&t);
		vm_run *r = t.run;
		const vm_plugin *p = r->dissipation.slot->p;
		ck_assert_ptr_nonnull(p->noise);
		int nv = t.m->nv;
		double *Bm = calloc((size_t)nv * nv, sizeof(double)), *z = calloc(2 * nv, sizeof(double)),
		       *o = calloc(2 * nv, sizeof(double));
		vm_eval at = {0, t.m->x, NULL, 0.01, 0};
		for (int j = 0; j < nv; j++) {
			memset(z, 0, 2 * nv * sizeof(double));
			z[2 * j] = 1;
			z[2 * j + 1] = -2; /* the y lane: the same factor, so -2 times the column */
			ck_assert_int_eq(p->noise(r->dissipation.state, t.ctx, &at, z, o), VM_OK);
			for (int i = 0; i < nv; i++) {
				Bm[(size_t)i * nv + j] = o[2 * i];
				ck_assert_double_eq_tol(o[2 * i + 1], -2 * o[2 * i], 1e-12);
			}
		}
		double worst = 0;
		for (int i = 0; i < nv; i++)
			for (int j = 0; j < nv; j++) {
				double c = 0, m = 0;
				for (int l = 0; l < nv; l++)
					c += Bm[(size_t)i * nv + l] * Bm[(size_t)j * nv + l];
				if (!t.m->fixed[i] && !t.m->fixed[j]) {
					if (i == j)
						m = xi[k] + eta[k] * t.m->vdeg[i];
					for (int s = 0; s < t.m->vdeg[i]; s++)
						m -= (t.m->vnb[VM_MAXDEG * i + s] == j) * eta[k];
				}
				worst = fmax(worst, fabs(c - m));
			}
		printf("noise factor %s%s: max |B B' - M| = %.2g\n", p->name,
		       k == 4 ? " (after T1s)" : "", worst);
		ck_assert_msg(worst < 1e-12 * (xi[k] + 3 * eta[k]), "%s: |B B' - M| = %g", diss[k], worst);
		free(Bm);
		free(z);
		free(o);
		th_close(&t);
	}
}
END_TEST

/* ---- equilibrium ---- */

/* The Hessian of the energy at the current positions by central differences of the
 * force, and the count of its positive eigenvalues (cyclic Jacobi): the harmonic modes,
 * each holding T / 2 on average at equilibrium. */
static double lam_modes[256];

static int harmonic_modes(th_run *t)
{
	int n = 2 * t->m->nv;
	double *H = calloc((size_t)n * n, sizeof(double)), h = 1e-5, *fp = malloc(n * sizeof(double));
	for (int j = 0; j < n; j++) {
		double x0 = t->m->x[j];
		t->m->x[j] = x0 + h;
		th_eval(t);
		memcpy(fp, t->m->f, n * sizeof(double));
		t->m->x[j] = x0 - h;
		th_eval(t);
		t->m->x[j] = x0;
		for (int i = 0; i < n; i++)
			H[i * n + j] = -(fp[i] - t->m->f[i]) / (2 * h);
	}
	for (int i = 0; i < n; i++)
		for (int j = 0; j < i; j++)
			H[i * n + j] = H[j * n + i] = 0.5 * (H[i * n + j] + H[j * n + i]);
	for (int sweep = 0; sweep < 60; sweep++) {
		double off = 0;
		for (int p = 0; p < n; p++)
			for (int q = p + 1; q < n; q++)
				off += H[p * n + q] * H[p * n + q];
		if (off < 1e-22)
			break;
		for (int p = 0; p < n; p++)
			for (int q = p + 1; q < n; q++) {
				double apq = H[p * n + q];
				if (fabs(apq) < 1e-300)
					continue;
				double th = (H[q * n + q] - H[p * n + p]) / (2 * apq);
				double tt = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
				double c = 1 / sqrt(tt * tt + 1), s = tt * c;
				for (int k = 0; k < n; k++) {
					double akp = H[k * n + p], akq = H[k * n + q];
					H[k * n + p] = c * akp - s * akq;
					H[k * n + q] = s * akp + c * akq;
				}
				for (int k = 0; k < n; k++) {
					double apk = H[p * n + k], aqk = H[q * n + k];
					H[p * n + k] = c * apk - s * aqk;
					H[q * n + k] = s * apk + c * aqk;
				}
			}
	}
	double top = 0;
	for (int i = 0; i < n; i++)
		top = fmax(top, fabs(H[i * n + i]));
	int pos = 0, neg = 0;
	double lo = INFINITY;
	for (int i = 0; i < n; i++) {
		double l = H[i * n + i];
		if (l > 1e-6 * top) {
			if (pos < 256)
				lam_modes[pos] = l;
			pos++;
			lo = fmin(lo, l);
		}
		neg += l < -1e-6 * top;
	}
	printf("equipartition: Hessian of %d coordinates: %d positive eigenvalues (%.3g to "
	       "%.3g), %d negative\n", n, pos, lo, top, neg);
	ck_assert_int_eq(neg, 0);
	free(H);
	free(fp);
	th_eval(t);
	return pos;
}

static const char *solid = "  - {plugin: area_perimeter, K_A: 1, K_P: 1, p0: 3.6}\n";

/* The mean of E - E_min over a run from the minimum, and its error from blocks of the
 * series (each block much longer than the slowest mode's relaxation time). */
static void excess_energy(const char *diss, const char *integ, double T, double dt,
			  double until, double *mean, double *err, int *modes)
{
	th_run t;
	open_thermal(&t, 21, 4, 0, "periodic", solid, T, diss, integ, dt, until);
	double emin = th_eval(&t) - 0; /* brownian adds no energy */
	*modes = harmonic_modes(&t);
	vm_run *r = t.run;
	ck_assert_int_eq(vm_run_begin(r, &t.d), VM_OK);
	enum { NB = 20 };
	double blk[NB] = {0};
	long nsamp[NB] = {0}, total = lround(until / dt), k = 0;
	int rc;
	while ((rc = vm_run_advance(r, &t.d)) == VM_OK) {
		k++;
		if (k % 5 || k < total / 10) /* a tenth to come to equilibrium */
			continue;
		double e = th_eval(&t) - emin;
		int b = (int)((k - total / 10) * NB / (total - total / 10 + 1));
		blk[b] += e;
		nsamp[b]++;
	}
	ck_assert_msg(rc == VM_DONE, "%s", th_diag_text(&t.d));
	double s = 0, s2 = 0;
	for (int b = 0; b < NB; b++) {
		blk[b] /= nsamp[b];
		s += blk[b];
		s2 += blk[b] * blk[b];
	}
	*mean = s / NB;
	*err = sqrt((s2 / NB - *mean * *mean) / (NB - 1));
	th_close(&t);
}

/* What a scheme with one increment per step makes of a harmonic mode of stiffness lam
 * under substrate friction 1: its mean energy over T / 2 (the stationary variance ratio
 * of the Ornstein-Uhlenbeck test, z = lam dt). */
static double mode_ratio(const char *integ, double z)
{
	if (!strcmp(integ, "euler"))
		return 1 / (1 - z / 2);
	double a = 1 - z + z * z / 2; /* heun: x1 = a x0 + (1 - z / 2) dt eta */
	return 2 * z * (1 - z / 2) * (1 - z / 2) / (1 - a * a);
}

START_TEST(equipartition_bias)
{
	/* the whole pipeline at a step where the schemes' bias is large: the mean excess
	 * energy is the sum over the Hessian's modes of what each scheme gives that mode */
	const char *integ[] = {"euler", "heun"};
	const double dts[] = {0.05, 0.1};
	for (int k = 0; k < 2; k++) {
		double mean, err, T = 1e-4;
		int modes;
		excess_energy("{plugin: substrate, xi: 1}", integ[k], T, dts[k], 600, &mean, &err,
			      &modes);
		double pred = 0;
		for (int i = 0; i < modes; i++)
			pred += mode_ratio(integ[k], lam_modes[i] * dts[k]);
		pred *= 0.5 * T;
		double want = 0.5 * T * modes;
		printf("equipartition bias %s dt %g: <E - E_min> / (n T / 2) = %.4f +- %.4f, the "
		       "scheme's prediction %.4f\n", integ[k], dts[k], mean / want, err / want,
		       pred / want);
		fflush(stdout);
		ck_assert_msg(fabs(mean - pred) < 4 * err + 0.01 * want, "%s: %g +- %g, predicted %g",
			      integ[k], mean, err, pred);
		ck_assert_double_gt(fabs(pred - want), 4 * err); /* the bias is there, and seen */
	}
}
END_TEST

START_TEST(equipartition)
{
	const char *models[] = {"{plugin: substrate, xi: 1}", "{plugin: internal, xi: 0.05}",
				"{plugin: mixed, xi: 1, eta: 1}"};
	const char *names[] = {"substrate", "internal", "mixed"};
	double T = 1e-4;
	for (int k = 0; k < 3; k++) {
		double mean, err;
		int modes;
		excess_energy(models[k], "heun", T, 0.02, 600, &mean, &err, &modes);
		double want = 0.5 * T * modes;
		printf("equipartition %s (heun, dt 0.02, T %g): <E - E_min> = %.5g +- %.2g, "
		       "%d modes x T / 2 = %.5g (ratio %.4f +- %.4f)\n", names[k], T, mean, err,
		       modes, want, mean / want, err / want);
		ck_assert_msg(fabs(mean - want) < 4 * err + 0.02 * want,
			      "%s: <E - E_min> = %g +- %g, expected %g", names[k], mean, err, want);
	}
}
END_TEST

/* ---- self_propulsion ---- */

/* 400 isolated square cells in an open box, no other force, substrate friction: each
 * cell an active Brownian particle, MSD(t) = (2 v0^2 / Dr^2) (Dr t - 1 + exp(-Dr t)) */
START_TEST(active_brownian)
{
	char dir[64], state[128], yaml[1024];
	th_tmpdir(dir, sizeof dir);
	snprintf(state, sizeof state, "%s/squares.json", dir);
	FILE *f = fopen(state, "w");
	ck_assert_ptr_nonnull(f);
	enum { N = 20 };
	fputs("{\"vmflow_state\": 1, \"time\": 0, \"box\": {\"lx\": 4000, \"ly\": 4000, "
	      "\"periodic_x\": false, \"periodic_y\": false}, \"vertices\": [", f);
	for (int c = 0; c < N * N; c++) {
		double x0 = 1000 + 100 * (c % N), y0 = 1000 + 100 * (c / N);
		fprintf(f, "%s[%g, %g], [%g, %g], [%g, %g], [%g, %g]", c ? ", " : "", x0, y0,
			x0 + 1, y0, x0 + 1, y0 + 1, x0, y0 + 1);
	}
	fputs("], \"cells\": [", f);
	for (int c = 0; c < N * N; c++)
		fprintf(f, "%s[%d, %d, %d, %d]", c ? ", " : "", 4 * c, 4 * c + 1, 4 * c + 2,
			4 * c + 3);
	fputs("]}\n", f);
	fclose(f);
	double v0 = 0.5, Dr = 0.5, dt = 0.01;
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 9\ntissue: {state: %s}\nboundary: {plugin: freebox}\nforces:\n"
		 "  - {plugin: self_propulsion, v0: %g, Dr: %g, xi: 2}\n"
		 "dissipation: {plugin: substrate, xi: 2}\nintegrator: {plugin: heun, dt: %g}\n"
		 "t1: {enabled: false}\nwatchdog: {enabled: false}\nstages: [{until: 8}]\n", state,
		 v0, Dr, dt);
	char plug[4200];
	snprintf(plug, sizeof plug, "%s/tests/plugins", getenv("VMFLOW_BUILD_DIR"));
	setenv("VMFLOW_PLUGIN_PATH", plug, 1);
	th_run t;
	th_open(&t, yaml, NULL);
	unsetenv("VMFLOW_PLUGIN_PATH");
	int nc = t.m->nc;
	double *c0 = malloc(2 * nc * sizeof(double));
	for (int c = 0; c < nc; c++)
		vm_cell_centre_unwrapped(t.m, c, c0 + 2 * c);
	ck_assert_int_eq(vm_run_begin(t.run, &t.d), VM_OK);
	const double at[] = {0.5, 1, 2, 4, 8};
	int next = 0, rc;
	long k = 0;
	while ((rc = vm_run_advance(t.run, &t.d)) == VM_OK || rc == VM_DONE) {
		k += rc == VM_OK;
		if (next < 5 && fabs(k * dt - at[next]) < 1e-9) {
			double s = 0, s2 = 0, tt = at[next];
			for (int c = 0; c < nc; c++) {
				double p[2];
				vm_cell_centre_unwrapped(t.m, c, p);
				double q = (p[0] - c0[2 * c]) * (p[0] - c0[2 * c]) +
					   (p[1] - c0[2 * c + 1]) * (p[1] - c0[2 * c + 1]);
				s += q;
				s2 += q * q;
			}
			double msd = s / nc, err = sqrt((s2 / nc - msd * msd) / nc);
			double want = 2 * v0 * v0 / (Dr * Dr) * (Dr * tt - 1 + exp(-Dr * tt));
			printf("active brownian: t = %g: MSD %.5g +- %.2g, formula %.5g (ratio %.4f)\n",
			       tt, msd, err, want, msd / want);
			ck_assert_msg(fabs(msd - want) < 4 * err, "t = %g: MSD %g +- %g, expected %g", tt,
				      msd, err, want);
			next++;
		}
		if (rc == VM_DONE)
			break;
	}
	ck_assert_int_eq(next, 5);
	free(c0);
	th_close(&t);
	unlink(state);
	rmdir(dir);
}
END_TEST

/* The polarity angles are part of the state: written to a state file, read back to the
 * bit, and a run started from that state goes on with them. */
START_TEST(polarity_in_states)
{
	char dir[64], state[128], yaml[1024];
	th_tmpdir(dir, sizeof dir);
	snprintf(state, sizeof state, "%s/motile.json", dir);
	const char *fmt = "vmflow: 1\nseed: 3\ntissue: %s\nboundary: {plugin: periodic}\n"
			  "forces:\n  - {plugin: area_perimeter, K_P: 1, p0: 3.6}\n"
			  "  - {plugin: self_propulsion, v0: 0.1, Dr: 1}\n"
			  "dissipation: {plugin: substrate}\nintegrator: {plugin: euler, dt: 0.01}\n"
			  "stages: [{until: %g}]\n";
	snprintf(yaml, sizeof yaml, fmt, "{lattice: hexagonal, cells: [6, 6]}", 1.0);
	th_run t;
	th_open(&t, yaml, NULL);
	ck_assert_int_eq(vm_run_execute(t.run, &t.d), VM_OK);
	int nc = t.m->nc;
	double *pol = malloc(nc * sizeof(double));
	memcpy(pol, t.m->cell_polarity, nc * sizeof(double));
	for (int c = 0; c < nc; c++)
		ck_assert(isfinite(pol[c]));
	ck_assert_int_eq(vm_state_write(state, t.m, t.ctx->t, 1), VM_OK);
	th_close(&t);
	vm_mesh *m = NULL;
	double t0;
	char err[512];
	ck_assert_int_eq(vm_state_read(state, &m, &t0, err, sizeof err), VM_OK);
	ck_assert_int_eq(memcmp(m->cell_polarity, pol, nc * sizeof(double)), 0);
	vm_mesh_free(m);
	char tissue[256];
	snprintf(tissue, sizeof tissue, "{state: %s}", state);
	snprintf(yaml, sizeof yaml, fmt, tissue, 2.0);
	th_open(&t, yaml, NULL);
	ck_assert_int_eq(memcmp(t.m->cell_polarity, pol, nc * sizeof(double)), 0);
	th_close(&t);
	/* a tissue without them: no "polarity" key is written */
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
		 "boundary: {plugin: periodic}\nforces: [{plugin: area_perimeter}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\n"
		 "stages: [{until: 1}]\n");
	th_open(&t, yaml, NULL);
	ck_assert_int_eq(vm_state_write(state, t.m, 0, 0), VM_OK);
	th_close(&t);
	FILE *f = fopen(state, "r");
	char buf[65536];
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = 0;
	fclose(f);
	ck_assert_ptr_null(strstr(buf, "polarity"));
	free(pol);
	unlink(state);
	rmdir(dir);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("noise");
	TCase *tc = tcase_create("noise");
	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, weak_orders);
	tcase_add_test(tc, streams_are_the_slots_own);
	tcase_add_test(tc, noise_factor_is_M);
	tcase_add_test(tc, free_diffusion);
	tcase_add_test(tc, equipartition);
	tcase_add_test(tc, equipartition_bias);
	tcase_add_test(tc, active_brownian);
	tcase_add_test(tc, polarity_in_states);
	suite_add_tcase(s, tc);
	return th_main(s);
}
