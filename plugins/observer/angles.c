/* angles: direction of cell velocities relative to the channel (SPEC section 6)
 *
 *   theta_c = angle of v_c to the x axis;  reports |<cos theta_c>| and <theta~_c>,
 *   theta~ = atan2(|v_y|, |v_x|) in [0, pi/2] (0 = along the channel),
 *
 * averaged over non-wall cells and samples (cells at rest are skipped). A fully arrested
 * run (no cell centre ever moves more than 1e-3, i.e. MSD never above 1e-6) reports 0 and
 * pi/4. Writes angles.csv per sample; cos_theta_abs and theta_folded in summary.json. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct st {
	int nc, n, moved;
	double *x0, scos, sth;
	long cnt;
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
	s->f = vm_output_open(ctx, "angles.csv", "time,cos_theta,theta_folded,cells\n");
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
	double sc = 0, sth = 0;
	long n = 0;
	for (int c = 0; c < s->nc; c++) {
		double p[2];
		vm_cell_centre_unwrapped(m, c, p);
		if (s->n == 0) {
			s->x0[2 * c] = p[0];
			s->x0[2 * c + 1] = p[1];
		} else if (!m->cell_wall[c]) {
			double dx = p[0] - s->x0[2 * c], dy = p[1] - s->x0[2 * c + 1];
			if (dx * dx + dy * dy > 1e-6)
				s->moved = 1;
		}
		if (m->cell_wall[c])
			continue;
		double v[2];
		vm_cell_velocity(m, c, v);
		double sp = hypot(v[0], v[1]);
		if (sp == 0)
			continue;
		sc += v[0] / sp;
		sth += atan2(fabs(v[1]), fabs(v[0]));
		n++;
	}
	s->n++;
	s->scos += sc;
	s->sth += sth;
	s->cnt += n;
	if (n)
		fprintf(s->f, "%.10g,%.10g,%.10g,%ld\n", ctx->t, sc / n, sth / n, n);
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	double cosabs, th;
	if (!s->moved || !s->cnt) {
		cosabs = 0; /* SPEC: a fully arrested run reports 0 and pi/4 */
		th = M_PI / 4;
	} else {
		cosabs = fabs(s->scos / s->cnt);
		th = s->sth / s->cnt;
	}
	ctx->host->summary(ctx, "cos_theta_abs", cosabs);
	ctx->host->summary(ctx, "theta_folded", th);
	ctx->host->summary(ctx, "arrested", !s->moved);
	if (s->f && fflush(s->f))
		return ctx->host->error(ctx, "cannot write angles.csv");
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	long off = vm_output_mark(s->f);
	if (off < 0)
		return ctx->host->error(ctx, "cannot write angles.csv");
	return vm_put(f, &off, sizeof off, 1) || vm_put(f, &s->n, sizeof s->n, 1) ||
	       vm_put(f, &s->moved, sizeof s->moved, 1) ||
	       vm_put(f, s->x0, sizeof(double), 2 * (size_t)s->nc) ||
	       vm_put(f, &s->scos, sizeof s->scos, 1) || vm_put(f, &s->sth, sizeof s->sth, 1) ||
	       vm_put(f, &s->cnt, sizeof s->cnt, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	long off;
	if (vm_get(f, &off, sizeof off, 1) || vm_get(f, &s->n, sizeof s->n, 1) ||
	    vm_get(f, &s->moved, sizeof s->moved, 1) ||
	    vm_get(f, s->x0, sizeof(double), 2 * (size_t)s->nc) ||
	    vm_get(f, &s->scos, sizeof s->scos, 1) || vm_get(f, &s->sth, sizeof s->sth, 1) ||
	    vm_get(f, &s->cnt, sizeof s->cnt, 1))
		return VM_EIO;
	return vm_output_cut(s->f, off);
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
