/* angles: direction of cell velocities relative to the channel (docs/model.md, "Measurements")
 *
 *   theta_c = angle of v_c to the x axis;  reports |<cos theta_c>| and <theta~_c>,
 *   theta~ = atan2(|v_y|, |v_x|) in [0, pi/2] (0 = along the channel),
 *
 * averaged over non-wall cells and samples (cells at rest are skipped). A fully arrested
 * run (no cell centre ever moves more than 1e-3 over two samples or more, i.e. MSD never
 * above 1e-6) reports 0 and pi/4 and arrested = 1. Fewer than two samples in the window
 * measure nothing: the three keys are null, with their reasons. Writes angles.csv per
 * sample; cos_theta_abs, theta_folded and arrested in summary.json. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cell_track.h"
#include "vmflow/plugin.h"

typedef struct st {
	vm_cell_track tr;
	int moved;
	double scos, sth;
	long cnt, ns; /* cell velocities and samples taken */
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	return vm_cell_track_init(&s->tr, ctx, "angles.csv", "time,cos_theta,theta_folded,cells\n");
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	vm_cell_track_free(&s->tr);
	free(s);
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	double sc = 0, sth = 0;
	long n = 0;
	vm_cell_track_centres(&s->tr, m);
	for (int c = 0; c < m->nc; c++) {
		if (m->cell_wall[c])
			continue;
		double dx = s->tr.c[2 * c] - s->tr.x0[2 * c];
		double dy = s->tr.c[2 * c + 1] - s->tr.x0[2 * c + 1];
		if (dx * dx + dy * dy > 1e-6)
			s->moved = 1;
		double v[2];
		vm_cell_velocity(m, c, v);
		double sp = hypot(v[0], v[1]);
		if (sp == 0)
			continue;
		sc += v[0] / sp;
		sth += atan2(fabs(v[1]), fabs(v[0]));
		n++;
	}
	s->scos += sc;
	s->sth += sth;
	s->cnt += n;
	s->ns++;
	if (n)
		fprintf(s->tr.f, "%.10g,%.10g,%.10g,%ld\n", ctx->t, sc / n, sth / n, n);
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	static const char *const keys[3] = {"cos_theta_abs", "theta_folded", "arrested"};
	if (s->ns < 2) {
		char why[200];
		char win[96];
		vm_window_text(smp->t0, smp->t1, win, sizeof win);
		snprintf(why, sizeof why, "%ld sample%s in the window (%s): whether cells move "
			 "takes two", s->ns, s->ns == 1 ? "" : "s", win);
		for (int k = 0; k < 3; k++)
			vm_summary_null(ctx, keys[k], why);
		return vm_cell_track_flush(&s->tr, ctx);
	}
	double cosabs, th;
	if (!s->moved || !s->cnt) {
		cosabs = 0; /* the study's rule: a fully arrested run reports 0 and pi/4 */
		th = M_PI / 4;
	} else {
		cosabs = fabs(s->scos / s->cnt);
		th = s->sth / s->cnt;
	}
	ctx->host->summary(ctx, keys[0], cosabs);
	ctx->host->summary(ctx, keys[1], th);
	ctx->host->summary(ctx, keys[2], !s->moved);
	return vm_cell_track_flush(&s->tr, ctx);
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	return vm_cell_track_save(&s->tr, ctx, f) || vm_put(f, &s->moved, sizeof s->moved, 1) ||
	       vm_put(f, &s->scos, sizeof s->scos, 1) || vm_put(f, &s->sth, sizeof s->sth, 1) ||
	       vm_put(f, &s->cnt, sizeof s->cnt, 1) || vm_put(f, &s->ns, sizeof s->ns, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	return vm_cell_track_load(&s->tr, ctx, f) || vm_get(f, &s->moved, sizeof s->moved, 1) ||
	       vm_get(f, &s->scos, sizeof s->scos, 1) || vm_get(f, &s->sth, sizeof s->sth, 1) ||
	       vm_get(f, &s->cnt, sizeof s->cnt, 1) || vm_get(f, &s->ns, sizeof s->ns, 1)
		       ? VM_EIO
		       : VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "angles",
	.doc = "|<cos theta>| and <theta~> of cell velocities to the channel axis",
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
