/* correlations: spatial correlations of cell velocity and shape (docs/model.md, "Measurements")
 *
 *   C_v(R) = < v_c . v_c' >_{pairs with |r_c - r_c'| in (R-1, R]} / < v_c . v_c >_cells
 *   C_Q(R) likewise with Q_c : Q_c' = Qxx Qxx' + 2 Qxy Qxy' + Qyy Qyy'
 *
 * minimum-image distances between wrapped centres, bins of width 1 up to r_max, sums
 * accumulated over all samples of the window before dividing (C(0) = 1). Cells on a wall
 * are left out. Pairs are found with a cell list of bins at least r_max wide, so a sample
 * costs O(N r_max^2), not O(N^2). Writes correlations.csv: R, C_v, C_Q, pairs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	double r_max;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, r_max, "20", 1, 1e6, "largest distance R (bins of width 1)"),
};

typedef struct st {
	int nbin;
	double rmax;
	double *sv, *sq, *cnt; /* [nbin + 1] */
	double *cx, *cv, *cq;  /* per-sample scratch: centres, velocities, Q */
	int *head, *next, cap, capb;
} st;

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->rmax = c->r_max;
	s->nbin = (int)ceil(c->r_max);
	s->sv = calloc(1, (s->nbin + 1) * sizeof(double));
	s->sq = calloc(1, (s->nbin + 1) * sizeof(double));
	s->cnt = calloc(1, (s->nbin + 1) * sizeof(double));
	if (!s->sv || !s->sq || !s->cnt)
		return VM_ENOMEM;
	return VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	free(s->sv);
	free(s->sq);
	free(s->cnt);
	free(s->cx);
	free(s->cv);
	free(s->cq);
	free(s->head);
	free(s->next);
	free(s);
}

static void pair(st *s, const vm_box *b, int i, int j)
{
	double d[2];
	vm_box_delta(b, s->cx + 2 * i, s->cx + 2 * j, d);
	double r2 = d[0] * d[0] + d[1] * d[1];
	if (r2 > s->rmax * s->rmax)
		return;
	int k = (int)ceil(sqrt(r2));
	if (k < 1)
		k = 1; /* two distinct centres at distance 0 count with (0, 1] */
	if (k > s->nbin)
		return;
	s->sv[k] += s->cv[2 * i] * s->cv[2 * j] + s->cv[2 * i + 1] * s->cv[2 * j + 1];
	s->sq[k] += s->cq[3 * i] * s->cq[3 * j] + 2 * s->cq[3 * i + 1] * s->cq[3 * j + 1] +
		    s->cq[3 * i + 2] * s->cq[3 * j + 2];
	s->cnt[k] += 1;
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->cap < m->nc) {
		s->cap = m->nc;
		free(s->cx);
		free(s->cv);
		free(s->cq);
		free(s->next);
		s->cx = malloc(2 * (size_t)m->nc * sizeof(double));
		s->cv = malloc(2 * (size_t)m->nc * sizeof(double));
		s->cq = malloc(3 * (size_t)m->nc * sizeof(double));
		s->next = malloc((size_t)m->nc * sizeof(int));
		if (!s->cx || !s->cv || !s->cq || !s->next)
			return VM_ENOMEM;
	}
	int n = 0;
	for (int c = 0; c < m->nc; c++) {
		if (m->cell_wall[c])
			continue;
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, c, 1, &g);
		s->cx[2 * n] = g.centre[0];
		s->cx[2 * n + 1] = g.centre[1];
		vm_cell_velocity(m, c, s->cv + 2 * n);
		s->cq[3 * n] = g.q[0];
		s->cq[3 * n + 1] = g.q[1];
		s->cq[3 * n + 2] = g.q[2];
		s->sv[0] += s->cv[2 * n] * s->cv[2 * n] + s->cv[2 * n + 1] * s->cv[2 * n + 1];
		s->sq[0] += g.q[0] * g.q[0] + 2 * g.q[1] * g.q[1] + g.q[2] * g.q[2];
		s->cnt[0] += 1;
		n++;
	}
	/* cell list: bins at least r_max wide; with fewer than 3 bins along a periodic
	 * direction every bin is a neighbour, so fall back to all pairs there */
	int bx = (int)floor(m->box.lx / s->rmax), by = (int)floor(m->box.ly / s->rmax);
	if (bx < 3)
		bx = 1;
	if (by < 3)
		by = 1;
	if (s->capb < bx * by) {
		free(s->head);
		s->capb = bx * by;
		s->head = malloc((size_t)s->capb * sizeof(int));
		if (!s->head)
			return VM_ENOMEM;
	}
	for (int k = 0; k < bx * by; k++)
		s->head[k] = -1;
	for (int i = 0; i < n; i++) {
		int ix = (int)(s->cx[2 * i] / m->box.lx * bx), iy = (int)(s->cx[2 * i + 1] / m->box.ly * by);
		ix = ix < 0 ? 0 : ix >= bx ? bx - 1 : ix;
		iy = iy < 0 ? 0 : iy >= by ? by - 1 : iy;
		s->next[i] = s->head[iy * bx + ix];
		s->head[iy * bx + ix] = i;
	}
	for (int iy = 0; iy < by; iy++)
		for (int ix = 0; ix < bx; ix++) {
			int b0 = iy * bx + ix;
			/* half of the neighbour stencil plus the bin itself: each pair once */
			static const int off[5][2] = {{0, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};
			for (int o = 0; o < 5; o++) {
				if ((bx == 1 && off[o][0]) || (by == 1 && off[o][1]))
					continue;
				int jx = ix + off[o][0], jy = iy + off[o][1];
				if (jx < 0 || jx >= bx) {
					if (!m->box.periodic_x)
						continue;
					jx = (jx + bx) % bx;
				}
				if (jy < 0 || jy >= by) {
					if (!m->box.periodic_y)
						continue;
					jy = (jy + by) % by;
				}
				int b1 = jy * bx + jx;
				for (int i = s->head[b0]; i >= 0; i = s->next[i])
					for (int j = o == 0 ? s->next[i] : s->head[b1]; j >= 0;
					     j = s->next[j])
						pair(s, &m->box, i, j);
			}
		}
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	FILE *f = vm_output_create(ctx, "correlations.csv");
	if (!f)
		return VM_EIO;
	fputs("R,C_v,C_Q,pairs\n", f);
	double v0 = s->cnt[0] > 0 ? s->sv[0] / s->cnt[0] : 0;
	double q0 = s->cnt[0] > 0 ? s->sq[0] / s->cnt[0] : 0;
	for (int k = 0; k <= s->nbin; k++) {
		if (s->cnt[k] == 0)
			continue;
		double cv = v0 > 0 ? s->sv[k] / s->cnt[k] / v0 : NAN;
		double cq = q0 > 0 ? s->sq[k] / s->cnt[k] / q0 : NAN;
		fprintf(f, "%d,", k);
		if (isfinite(cv))
			fprintf(f, "%.10g", cv);
		fputc(',', f);
		if (isfinite(cq))
			fprintf(f, "%.10g", cq);
		fprintf(f, ",%.0f\n", s->cnt[k]);
	}
	return vm_output_commit(ctx, f);
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	size_t n = s->nbin + 1;
	return vm_put(f, s->sv, sizeof(double), n) || vm_put(f, s->sq, sizeof(double), n) ||
	       vm_put(f, s->cnt, sizeof(double), n);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	size_t n = s->nbin + 1;
	return vm_get(f, s->sv, sizeof(double), n) || vm_get(f, s->sq, sizeof(double), n) ||
	       vm_get(f, s->cnt, sizeof(double), n);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "correlations",
	.doc = "velocity and shape correlations C_v(R), C_Q(R) with a cell list",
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
