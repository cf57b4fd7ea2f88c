/* mean_velocity: net flow over the window (SPEC section 6)
 *
 *   v_bar = sum over all cells of [x_c(t_end) - x_c(t_start)] / (N_c (t_end - t_start))
 *
 * with unwrapped centres. Also writes mean_velocity.csv: at each sample the mean cell
 * velocity <v_c> (x and y) over non-wall cells and v_bar so far. summary.json: v_bar,
 * v_bar_y. */
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct st {
	int nc, n;
	double *x0, t0, t_last, vbar[2];
	FILE *f;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->nc = ctx->mesh->nc;
	s->x0 = malloc(2 * (size_t)s->nc * sizeof(double));
	if (!s->x0)
		return VM_ENOMEM;
	if (!ctx->outdir) /* vmflow check: nothing is sampled */
		return VM_OK;
	s->f = vm_output_open(ctx, "mean_velocity.csv", "time,vx_cells,vy_cells,v_bar\n");
	return s->f ? VM_OK : VM_EIO;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	if (s->f)
		fclose(s->f);
	free(s->x0);
	free(s);
}

static int sample(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	double sx = 0, sy = 0, vx = 0, vy = 0;
	int nw = 0;
	for (int c = 0; c < s->nc; c++) {
		double p[2], v[2];
		vm_cell_centre_unwrapped(m, c, p);
		if (s->n == 0) {
			s->x0[2 * c] = p[0];
			s->x0[2 * c + 1] = p[1];
		}
		sx += p[0] - s->x0[2 * c];
		sy += p[1] - s->x0[2 * c + 1];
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
		s->vbar[0] = sx / (s->nc * T);
		s->vbar[1] = sy / (s->nc * T);
	}
	if (nw) {
		vx /= nw;
		vy /= nw;
	}
	if (T > 0)
		fprintf(s->f, "%.10g,%.10g,%.10g,%.10g\n", ctx->t, vx, vy, s->vbar[0]);
	else
		fprintf(s->f, "%.10g,%.10g,%.10g,\n", ctx->t, vx, vy);
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	double T = s->t_last - s->t0;
	ctx->host->summary(ctx, "v_bar", T > 0 ? s->vbar[0] : NAN);
	ctx->host->summary(ctx, "v_bar_y", T > 0 ? s->vbar[1] : NAN);
	ctx->host->summary(ctx, "v_bar_window", T);
	if (s->f && fflush(s->f))
		return ctx->host->error(ctx, "cannot write mean_velocity.csv");
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	long off = vm_output_mark(s->f);
	if (off < 0)
		return ctx->host->error(ctx, "cannot write mean_velocity.csv");
	return vm_put(f, &off, sizeof off, 1) || vm_put(f, &s->n, sizeof s->n, 1) ||
	       vm_put(f, s->x0, sizeof(double), 2 * (size_t)s->nc) ||
	       vm_put(f, &s->t0, sizeof s->t0, 1) || vm_put(f, &s->t_last, sizeof s->t_last, 1) ||
	       vm_put(f, s->vbar, sizeof s->vbar, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	long off;
	if (vm_get(f, &off, sizeof off, 1) || vm_get(f, &s->n, sizeof s->n, 1) ||
	    vm_get(f, s->x0, sizeof(double), 2 * (size_t)s->nc) ||
	    vm_get(f, &s->t0, sizeof s->t0, 1) || vm_get(f, &s->t_last, sizeof s->t_last, 1) ||
	    vm_get(f, s->vbar, sizeof s->vbar, 1))
		return VM_EIO;
	return vm_output_cut(s->f, off);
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
