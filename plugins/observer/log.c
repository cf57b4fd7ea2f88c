/* log: one CSV row per sample in log.csv: time, step, stage, energy, T1 count, T1 rate (per
 * unit time since the previous row), the mean
 * x velocity and the rms speed of the free vertices (a glance at the net flow), steps per
 * second since the previous sample, wall-clock seconds since the observer started (in this
 * invocation: a resumed run's column starts again from 0). The first row's rate and pace,
 * with no interval before them, are empty cells: not measured. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	int timing;
} cfg;

static const vm_param params[] = {
	VM_ROW_BOOL(cfg, timing, "true",
		    "write steps_per_second and wall_seconds (wall-clock figures differ "
		    "between runs)"),
};

typedef struct st {
	FILE *f;
	double wall0, wall_prev;
	long step_prev, t1_prev;
	double t_prev;
	int timing;
	long offset; /* length of log.csv at the last checkpoint */
} st;

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->timing = ((const cfg *)c)->timing;
	if (!ctx->outdir)
		return VM_OK;
	s->f = vm_output_open(ctx, "log.csv",
			      s->timing ? "time,step,stage,energy,t1_count,t1_rate,vx_mean,v_rms,"
					  "steps_per_second,wall_seconds\n"
					: "time,step,stage,energy,t1_count,t1_rate,vx_mean,v_rms\n");
	if (!s->f)
		return VM_EIO;
	s->wall0 = s->wall_prev = now();
	s->step_prev = ctx->step;
	s->t1_prev = ctx->t1_count;
	s->t_prev = ctx->t;
	return VM_OK;
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	double w = now();
	double sps = w > s->wall_prev ? (ctx->step - s->step_prev) / (w - s->wall_prev) : 0;
	const vm_mesh *m = ctx->mesh;
	double vx = 0, v2 = 0;
	int n = 0;
	for (int i = 0; i < m->nv; i++)
		if (!m->fixed[i]) {
			vx += m->v[2 * i];
			v2 += m->v[2 * i] * m->v[2 * i] + m->v[2 * i + 1] * m->v[2 * i + 1];
			n++;
		}
	if (n) {
		vx /= n;
		v2 = sqrt(v2 / n);
	}
	/* T1s per unit time since the previous sample; at the first sample (no interval yet)
	 * neither it nor the pace is measured: empty cells (a null), not 0 */
	int rated = ctx->t > s->t_prev, paced = w > s->wall_prev && ctx->step > s->step_prev;
	double rate = rated ? (ctx->t1_count - s->t1_prev) / (ctx->t - s->t_prev) : 0;
	s->t1_prev = ctx->t1_count;
	s->t_prev = ctx->t;
	fprintf(s->f, "%.10g,%ld,%s,%.17g,%ld,", ctx->t, ctx->step, ctx->stage_name, ctx->energy,
		ctx->t1_count);
	if (rated)
		fprintf(s->f, "%.6g", rate);
	fprintf(s->f, ",%.9g,%.9g", vx, v2);
	if (s->timing) {
		fputc(',', s->f);
		if (paced)
			fprintf(s->f, "%.6g", sps);
		fprintf(s->f, ",%.6g", w - s->wall0);
	}
	fputc('\n', s->f);
	s->wall_prev = w;
	s->step_prev = ctx->step;
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	if (s->f && fflush(s->f))
		return ctx->host->error(ctx, VM_EIO, "cannot write log.csv (disk full?)");
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	s->offset = s->f ? vm_output_mark(s->f) : 0;
	if (s->offset < 0)
		return ctx->host->error(ctx, VM_EIO, "cannot write log.csv");
	return vm_put(f, &s->offset, sizeof s->offset, 1) ||
	       vm_put(f, &s->step_prev, sizeof s->step_prev, 1) ||
	       vm_put(f, &s->t1_prev, sizeof s->t1_prev, 1) || vm_put(f, &s->t_prev, sizeof s->t_prev, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	if (vm_get(f, &s->offset, sizeof s->offset, 1) ||
	    vm_get(f, &s->step_prev, sizeof s->step_prev, 1) ||
	    vm_get(f, &s->t1_prev, sizeof s->t1_prev, 1) || vm_get(f, &s->t_prev, sizeof s->t_prev, 1))
		return VM_EIO;
	return s->f ? vm_output_cut(s->f, s->offset) : VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (s && s->f)
		fclose(s->f);
	free(s);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.flags = VM_PLUGIN_CONTINUES, /* its state is its files' bookkeeping */
	.name = "log",
	.doc = "log.csv: time, step, stage, energy, T1 count and rate, mean v_x, rms speed, steps per second, wall seconds of this invocation (empty: not measured, as the first row's rate and pace)",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.save = save,
	.load = load,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
};

VM_PLUGIN_EXPORT(desc)
