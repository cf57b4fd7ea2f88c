/* active_nematic: active nematic cell stress (docs/model.md, "Active nematic stress"), extensile for zeta > 0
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
	VM_ROW_TYPED(cfg, zeta, NULL, -100, 100,
		     "activity (> 0 extensile, < 0 contractile), one value or one per cell "
		     "type"),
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
		return ctx->host->error(ctx, VM_EPLUGIN, "zeta has %d values but the tissue has %d cell types",
					c->zeta.n, nt);
	st *s = calloc(1, sizeof *s);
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

/* cells per item on the run's threads (a fixed number: each cell writes only its own
 * coefficients, so the bits are the same for any number of threads) */
#define CHUNK 256

typedef struct job {
	const st *s;
	const vm_mesh *m;
	const vm_geom *g;
	vm_cell_coef *cc;
} job;

/* cells CHUNK k .. of cell_forces */
static void cells(void *arg, int k)
{
	const job *j = arg;
	const vm_mesh *m = j->m;
	const vm_geom *g = j->g;
	int c1 = (k + 1) * CHUNK < m->nc ? (k + 1) * CHUNK : m->nc;
	for (int c = k * CHUNK; c < c1; c++) {
		double z = j->s->zeta[m->cell_type[c]];
		if (z == 0 || g->perim[c] <= 0)
			continue;
		const double *q = g->shape + 3 * c;
		double zp = z / g->perim[c];
		/* zeta Q, traceless */
		double qxx = zp * q[0] - 0.5 * z, qxy = zp * q[1], qyy = zp * q[2] - 0.5 * z;
		/* Q J = [[-qxy, qxx], [-qyy, qxy]] */
		double *G = j->cc->g + 4 * c;
		G[0] -= 0.5 * qxy;
		G[1] += 0.5 * qxx;
		G[2] -= 0.5 * qyy;
		G[3] += 0.5 * qxy;
	}
}

/* f_k = zeta Q r~_k with r~_k = J s_k / 2 (docs/model.md, "Active nematic stress"): per cell G = zeta Q J / 2,
 * from the shape sums the core computes for this plugin (VM_GEOM_SHAPE). Active forces do
 * no work on a potential: the energy is unchanged. */
static int cell_forces(void *s_, vm_ctx *ctx, const vm_eval *at, vm_cell_coef *cc,
		       double *energy)
{
	(void)energy;
	st *s = s_;
	if (!s->any)
		return VM_OK;
	const vm_mesh *m = ctx->mesh;
	const vm_geom *g = at->geom;
	if (!g || !g->shape)
		return ctx->host->error(ctx, VM_EPLUGIN, "called without the core's cell shape sums");
	job j = {s, m, g, cc};
	ctx->host->parallel(ctx, (m->nc + CHUNK - 1) / CHUNK, cells, &j);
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
	.cell_forces = cell_forces,
	.geom_needs = VM_GEOM_SHAPE,
};

VM_PLUGIN_EXPORT(desc)
