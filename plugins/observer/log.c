/* log: one CSV row per sample in log.csv: time, step, stage, energy, T1 count, the mean
 * x velocity and the rms speed of the free vertices (a glance at the net flow), steps per
 * second since the previous sample, wall-clock seconds since the observer started. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "vmflow/plugin.h"

typedef struct st {
	FILE *f;
	double wall0, wall_prev;
	long step_prev;
} st;

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	if (!ctx->outdir)
		return VM_OK;
	char path[4200];
	snprintf(path, sizeof path, "%s/log.csv", ctx->outdir);
	s->f = fopen(path, "w");
	if (!s->f)
		return ctx->host->error(ctx, "cannot write %s", path);
	fputs("time,step,stage,energy,t1_count,vx_mean,v_rms,steps_per_second,wall_seconds\n",
	      s->f);
	s->wall0 = s->wall_prev = now();
	s->step_prev = ctx->step;
	return VM_OK;
}

static int sample(void *s_, vm_ctx *ctx)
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
	fprintf(s->f, "%.10g,%ld,%s,%.17g,%ld,%.9g,%.9g,%.6g,%.6g\n", ctx->t, ctx->step,
		ctx->stage_name, ctx->energy, ctx->t1_count, vx, v2, sps, w - s->wall0);
	s->wall_prev = w;
	s->step_prev = ctx->step;
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	if (s->f && fflush(s->f))
		return ctx->host->error(ctx, "cannot write log.csv (disk full?)");
	return VM_OK;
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
	.name = "log",
	.doc = "log.csv: time, step, energy, T1 count, steps per second",
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
};

VM_PLUGIN_EXPORT(desc)
