/* active_nematic: active nematic cell stress (SPEC section 2), extensile for zeta > 0
 *
 *   Q_c = (1/P_c) sum_{junctions j of c} l_j t_j (x) t_j - I/2,     sigma_c = -zeta_c Q_c
 *   f_i += -r~_i . sigma_c = zeta_c r~_i . Q_c,   r~_i = 1/2 (r_{i+1} - r_{i-1}) x z_hat
 *
 * with a x z_hat = (a_y, -a_x): r~_i is the outward area gradient of a CCW cell. The forces
 * of one cell sum to zero (sum_i r~_i = 0): no self-propulsion. zeta is one number or one
 * per cell type; cells whose zeta is 0 are skipped entirely. */
#include <stdlib.h>

#include "vmflow/plugin.h"


typedef struct cfg {
	vm_typed zeta;
} cfg;

static const vm_param params[] = {
	{"zeta", VM_PARAM_TYPED, offsetof(cfg, zeta), NULL, -100, 100,
	 "activity (> 0 extensile, < 0 contractile), one value or one per cell type", NULL, 0},
};

typedef struct st {
	double zeta[VM_MAX_TYPES];
	int any;
} st;

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	int nt = ctx->mesh->ntypes;
	if (c->zeta.n > 1 && c->zeta.n < nt)
		return ctx->host->error(ctx, "zeta has %d values but the tissue has %d cell types",
					c->zeta.n, nt);
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	for (int t = 0; t < VM_MAX_TYPES; t++) {
		s->zeta[t] = vm_typed_get(&c->zeta, t);
		s->any |= s->zeta[t] != 0;
	}
	*out = s;
	return VM_OK;
}

static void finalize(void *s)
{
	free(s);
}

static int compute(void *s_, vm_ctx *ctx, const double *x, double *f, double *energy)
{
	(void)energy; /* active forces do no work on a potential: E is unchanged */
	(void)x;      /* the core's shared geometry pass has read the positions */
	st *s = s_;
	if (!s->any)
		return VM_OK;
	const vm_mesh *m = ctx->mesh;
	const vm_geom *g = ctx->geom;
	if (!g)
		return ctx->host->error(ctx, "called without the core's cell geometry");
	for (int c = 0; c < m->nc; c++) {
		double z = s->zeta[m->cell_type[c]];
		if (z == 0 || g->perim[c] <= 0)
			continue;
		const int *cv = vm_cell_verts(m, c);
		const double *d = g->d + 2 * (long)g->off[c];
		const double *il = g->inv_l + g->off[c];
		int n = m->cell_nv[c];
		/* (x, y) pairs as two-lane vectors: q0 = (Qxx, Qxy), q1 = (Qxy, Qyy) */
		const vm_v2d *D = (const vm_v2d *)d;
		vm_v2d *F = (vm_v2d *)f;
		vm_v2d q0 = {0, 0};
		double qyy = 0;
		for (int k = 0; k < n; k++) {
			vm_v2d w = D[k] * il[k];
			q0 += D[k][0] * w;
			qyy += D[k][1] * w[1];
		}
		double ip = 1 / g->perim[c];
		/* zeta Q, traceless */
		double qxx = z * (q0[0] * ip - 0.5), qxy = z * q0[1] * ip;
		qyy = z * (qyy * ip - 0.5);
		vm_v2d Q0 = {qxx, qxy}, Q1 = {qxy, qyy};
		/* f_k = zeta Q r~_k, r~_k = 1/2 (ay, -ax), a = r_{k+1} - r_{k-1} = d_{k-1} + d_k */
		vm_v2d pd = D[n - 1];
		for (int k = 0; k < n; k++) {
			vm_v2d a2 = pd + D[k];
			F[cv[k]] += 0.5 * a2[1] * Q0 - 0.5 * a2[0] * Q1;
			pd = D[k];
		}
	}
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "active_nematic",
	.doc = "active nematic cell stress sigma = -zeta Q (extensile for zeta > 0)",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.compute = compute,
};

VM_PLUGIN_EXPORT(desc)
