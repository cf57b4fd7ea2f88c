/* mean_velocity: net flow over the window (docs/model.md, "Measurements")
 *
 *   v_bar = sum over all cells of [x_c(t_end) - x_c(t_start)] / (N_c (t_end - t_start))
 *
 * with unwrapped centres. Also writes mean_velocity.csv: at each sample the mean cell
 * velocity <v_c> (x and y) over non-wall cells and v_bar so far. summary.json: v_bar,
 * v_bar_y. */
#include <stdio.h>
#include <stdlib.h>

#include "cell_track.h"
#include "vmflow/plugin.h"

typedef struct st {
	vm_cell_track tr;
	int n;
	double t0, t_last, vbar[2];
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	return vm_cell_track_init(&s->tr, ctx, "mean_velocity.csv",
				  "time,vx_cells,vy_cells,v_bar\n");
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
	double sx = 0, sy = 0, vx = 0, vy = 0;
	int nw = 0;
	vm_cell_track_centres(&s->tr, m);
	for (int c = 0; c < m->nc; c++) {
		double v[2];
		sx += s->tr.c[2 * c] - s->tr.x0[2 * c];
		sy += s->tr.c[2 * c + 1] - s->tr.x0[2 * c + 1];
		if (!m->cell_wall[c]) {
			vm_cell_velocity(m, c, v);
			vx += v[0];
			vy += v[1];
			nw++;
		}
	}
	if (s->n == 0)
		s->t0 = ctx->t;
	s->n++;
	s->t_last = ctx->t;
	double T = ctx->t - s->t0;
	if (T > 0) {
		s->vbar[0] = sx / (m->nc * T);
		s->vbar[1] = sy / (m->nc * T);
	}
	if (nw) {
		vx /= nw;
		vy /= nw;
	}
	if (T > 0)
		fprintf(s->tr.f, "%.10g,%.10g,%.10g,%.10g\n", ctx->t, vx, vy, s->vbar[0]);
	else
		fprintf(s->tr.f, "%.10g,%.10g,%.10g,\n", ctx->t, vx, vy);
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	double T = s->t_last - s->t0;
	if (s->n < 2 || !(T > 0)) {
		char why[200];
		char win[96];
		vm_window_text(smp->t0, smp->t1, win, sizeof win);
		snprintf(why, sizeof why, "%ld sample%s in the window (%s): a mean velocity takes "
			 "two", (long)s->n, s->n == 1 ? "" : "s", win);
		vm_summary_null(ctx, "v_bar", why);
		vm_summary_null(ctx, "v_bar_y", why);
		vm_summary_null(ctx, "v_bar_window", why);
		return vm_cell_track_flush(&s->tr, ctx);
	}
	ctx->host->summary(ctx, "v_bar", s->vbar[0]);
	ctx->host->summary(ctx, "v_bar_y", s->vbar[1]);
	ctx->host->summary(ctx, "v_bar_window", T);
	return vm_cell_track_flush(&s->tr, ctx);
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	return vm_cell_track_save(&s->tr, ctx, f) || vm_put(f, &s->n, sizeof s->n, 1) ||
	       vm_put(f, &s->t0, sizeof s->t0, 1) || vm_put(f, &s->t_last, sizeof s->t_last, 1) ||
	       vm_put(f, s->vbar, sizeof s->vbar, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	return vm_cell_track_load(&s->tr, ctx, f) || vm_get(f, &s->n, sizeof s->n, 1) ||
	       vm_get(f, &s->t0, sizeof s->t0, 1) || vm_get(f, &s->t_last, sizeof s->t_last, 1) ||
	       vm_get(f, s->vbar, sizeof s->vbar, 1)
		       ? VM_EIO
		       : VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "mean_velocity",
	.doc = "net flow v_bar from unwrapped cell displacements over the window",
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
