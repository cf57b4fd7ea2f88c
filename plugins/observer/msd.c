/* msd: mean squared displacement of cell centres (docs/model.md, "Measurements")
 *
 *   MSD(tau) = < |r_c(t + tau) - r_c(t)|^2 >  over cells not attached to a wall and start
 *              times t on the sampling grid of the window, t + tau inside it
 *
 * Centres are unwrapped across periodic boundaries (image counts). Fit MSD = a tau^beta by
 * least squares in log-log on 0 < tau <= fit_fraction * T (T the window length; the study
 * uses T/2; docs/model.md). If MSD never exceeds 1e-6, beta = 0 (arrested). Fewer than 3
 * samples in the window measure nothing: msd_beta, msd_a, msd_at_half_window and msd_window
 * are null, each with its reason (msd_beta_reason, ...), and the classification
 * "undetermined". Classification: non-motile if
 * MSD(T/2) < 1, ballistic if beta > 1.9, else sub-ballistic. Writes msd.csv
 * (tau, msd, pairs: the (cell, start time) pairs averaged at that lag, fit) and msd_* keys
 * in summary.json. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"
#include "vmflow/steps.h"

typedef struct cfg {
	double fit_fraction, motile_threshold, ballistic_beta;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, fit_fraction, "0.5", 0.01, 1,
		      "fit a tau^beta on 0 < tau <= fit_fraction * window length"),
	VM_ROW_DOUBLE(cfg, motile_threshold, "1", 0, 1e12,
		      "non-motile if MSD at half the window is below this"),
	VM_ROW_DOUBLE(cfg, ballistic_beta, "1.9", 0, 3, "ballistic if beta exceeds this"),
};

typedef struct st {
	cfg c;
	int nc, ns, cap;
	double *pos;   /* [ns][nc][2] unwrapped centres */
	double *times; /* [ns] */
	unsigned char *use;
	double t_grid0;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *(const cfg *)c;
	s->nc = ctx->mesh->nc;
	s->use = calloc(1, s->nc);
	*out = s;
	if (!s->use)
		return VM_ENOMEM;
	for (int k = 0; k < s->nc; k++)
		s->use[k] = !ctx->mesh->cell_wall[k];
	return VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	free(s->pos);
	free(s->times);
	free(s->use);
	free(s);
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	/* samples on the core's grid (multiples of the interval from t = 0) only: a start
	 * or a final sample off it (a run from a state at any time, an interrupted run)
	 * would break equal spacing */
	if (!vm_steps_whole(ctx->t, smp->interval, NULL))
		return VM_OK;
	if (s->ns == 0)
		s->t_grid0 = ctx->t;
	if (s->ns == s->cap) {
		int cap = s->cap ? 2 * s->cap : 64;
		double *p = realloc(s->pos, (size_t)cap * s->nc * 2 * sizeof(double));
		double *t = p ? realloc(s->times, cap * sizeof(double)) : NULL;
		if (p)
			s->pos = p;
		if (!t)
			return VM_ENOMEM;
		s->times = t;
		s->cap = cap;
	}
	double *p = s->pos + (size_t)s->ns * s->nc * 2;
	for (int c = 0; c < s->nc; c++)
		vm_cell_centre_unwrapped(ctx->mesh, c, p + 2 * c);
	s->times[s->ns++] = ctx->t;
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	int ns = s->ns, nuse = 0;
	for (int c = 0; c < s->nc; c++)
		nuse += s->use[c];
	static const char *const keys[4] = {"msd_beta", "msd_a", "msd_at_half_window",
					     "msd_window"};
	ctx->host->summary(ctx, "msd_samples", ns);
	if (ns < 3 || !nuse) {
		char why[200];
		if (!nuse)
			snprintf(why, sizeof why, "no cell free of the walls");
		else {
			char win[96];
			vm_window_text(smp->t0, smp->t1, win, sizeof win);
			snprintf(why, sizeof why, "%d sample%s in the window (%s): an MSD fit takes "
				 "three", ns, ns == 1 ? "" : "s", win);
		}
		for (int k = 0; k < 4; k++)
			vm_summary_null(ctx, keys[k], why);
		ctx->host->summary_text(ctx, "classification", "undetermined");
		return VM_OK;
	}
	double *msd = calloc(ns, sizeof(double));
	long *cnt = calloc(ns, sizeof(long));
	if (!msd || !cnt) {
		free(msd);
		free(cnt);
		return ctx->host->error(ctx, VM_ENOMEM, "out of memory for the MSD of %d samples",
					ns);
	}
	for (int k = 1; k < ns; k++)
		for (int j = 0; j + k < ns; j++) {
			const double *a = s->pos + (size_t)j * s->nc * 2;
			const double *b = s->pos + (size_t)(j + k) * s->nc * 2;
			double sum = 0;
			for (int c = 0; c < s->nc; c++)
				if (s->use[c]) {
					double dx = b[2 * c] - a[2 * c], dy = b[2 * c + 1] - a[2 * c + 1];
					sum += dx * dx + dy * dy;
				}
			msd[k] += sum;
			cnt[k] += nuse;
		}
	double maxmsd = 0;
	for (int k = 1; k < ns; k++) {
		msd[k] /= cnt[k];
		if (msd[k] > maxmsd)
			maxmsd = msd[k];
	}
	double T = s->times[ns - 1] - s->times[0], dtau = T / (ns - 1);
	/* least squares of log msd on log tau over 0 < tau <= fit_fraction T */
	double sx = 0, sy = 0, sxx = 0, sxy = 0;
	int nf = 0;
	for (int k = 1; k < ns; k++) {
		double tau = k * dtau;
		if (tau > s->c.fit_fraction * T * (1 + 1e-9) || msd[k] <= 0)
			continue;
		double lx = log(tau), ly = log(msd[k]);
		sx += lx;
		sy += ly;
		sxx += lx * lx;
		sxy += lx * ly;
		nf++;
	}
	double beta = NAN, a = NAN;
	if (maxmsd <= 1e-6) {
		beta = 0;
		a = 0;
	} else if (nf >= 2) {
		beta = (nf * sxy - sx * sy) / (nf * sxx - sx * sx);
		a = exp((sy - beta * sx) / nf);
	}
	int khalf = (int)nearbyint(0.5 * (ns - 1));
	double half = msd[khalf];
	const char *cls = half < s->c.motile_threshold ? "non-motile"
			  : isnan(beta)                 ? "undetermined"
			  : beta > s->c.ballistic_beta  ? "ballistic"
							: "sub-ballistic";
	FILE *f = vm_output_create(ctx, "msd.csv");
	if (!f) {
		free(msd);
		free(cnt);
		return VM_EIO;
	}
	fprintf(f, "tau,msd,pairs,fit\n");
	for (int k = 1; k < ns; k++) {
		double tau = k * dtau;
		if (isfinite(beta) && isfinite(a) && a > 0)
			fprintf(f, "%.10g,%.10g,%ld,%.10g\n", tau, msd[k], cnt[k], a * pow(tau, beta));
		else
			fprintf(f, "%.10g,%.10g,%ld,\n", tau, msd[k], cnt[k]);
	}
	int rc = vm_output_commit(ctx, f);
	if (isnan(beta)) {
		vm_summary_null(ctx, "msd_beta", "fewer than 2 lags with MSD > 0 in the fit range "
				"(0 < tau <= fit_fraction * window)");
		vm_summary_null(ctx, "msd_a", "fewer than 2 lags with MSD > 0 in the fit range "
				"(0 < tau <= fit_fraction * window)");
	} else {
		ctx->host->summary(ctx, "msd_beta", beta);
		ctx->host->summary(ctx, "msd_a", a);
	}
	ctx->host->summary(ctx, "msd_at_half_window", half);
	ctx->host->summary(ctx, "msd_window", T);
	ctx->host->summary_text(ctx, "classification", cls);
	free(msd);
	free(cnt);
	return rc;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_put(f, &s->ns, sizeof s->ns, 1) || vm_put(f, &s->t_grid0, sizeof s->t_grid0, 1) ||
	       vm_put(f, s->use, 1, s->nc) || vm_put(f, s->times, sizeof(double), s->ns) ||
	       vm_put(f, s->pos, sizeof(double), (size_t)s->ns * s->nc * 2);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	int ns;
	if (vm_get(f, &ns, sizeof ns, 1) || vm_get(f, &s->t_grid0, sizeof s->t_grid0, 1) ||
	    vm_get(f, s->use, 1, s->nc))
		return VM_EIO;
	/* each sample: its time and every cell's centre */
	size_t per = (1 + 2 * (size_t)s->nc) * sizeof(double);
	if (ns < 0 || (size_t)ns > vm_left(f) / per)
		return ctx->host->error(ctx, VM_EPLUGIN, "%d samples in the checkpoint, with data for %zu", ns,
					vm_left(f) / per);
	free(s->pos);
	free(s->times);
	s->cap = ns > 0 ? ns : 1;
	s->pos = malloc((size_t)s->cap * s->nc * 2 * sizeof(double));
	s->times = malloc(s->cap * sizeof(double));
	if (!s->pos || !s->times)
		return VM_ENOMEM;
	s->ns = ns;
	return vm_get(f, s->times, sizeof(double), ns) ||
	       vm_get(f, s->pos, sizeof(double), (size_t)ns * s->nc * 2);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "msd",
	.doc = "mean squared displacement of non-wall cells, a tau^beta fit, classification",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
