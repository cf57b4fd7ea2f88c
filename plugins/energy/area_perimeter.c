/* area_perimeter: the canonical vertex-model energy (docs/model.md, "Tissue and energy")
 *
 *   E = sum_c [ K_A/2 (A_c - A0)^2 + K_P/2 (P_c - P0)^2 ],   P0 = p0 sqrt(A0) unless given
 *
 * Every parameter may be one number or a list with one number per cell type.
 * Force on vertex i of cell c (r_{i+-1} its CCW neighbours in c, d_k = r_{k+1} - r_k):
 *   -dE/dr_i = -K_A (A - A0) 1/2 (d_{i-1} + d_i) x z  -  K_P (P - P0) (d_{i-1}/l_{i-1} - d_i/l_i)
 */
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/plugin.h"


typedef struct cfg {
	vm_typed K_A, A0, K_P, p0, P0;
} cfg;

static const vm_param params[] = {
	VM_ROW_TYPED(cfg, K_A, "1", 0, 1e9, "area stiffness"),
	VM_ROW_TYPED(cfg, A0, "1", 1e-9, 1e9, "preferred area"),
	VM_ROW_TYPED(cfg, K_P, "0.02", 0, 1e9, "perimeter stiffness"),
	VM_ROW_OPTIONAL(TYPED, cfg, p0, 0, 100,
			"shape index P0/sqrt(A0); 3.85 when neither p0 nor P0 is given"),
	VM_ROW_OPTIONAL(TYPED, cfg, P0, 0, 1e9, "preferred perimeter (instead of p0)"),
};

typedef struct st {
	double ka[VM_MAX_TYPES], a0[VM_MAX_TYPES], kp[VM_MAX_TYPES], pp0[VM_MAX_TYPES];
	double *ec; /* [cap] each cell's energy, on more than one thread */
	int cap;
} st;

static int check_ctx(const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	if (c->p0.n && c->P0.n)
		return ctx->host->error(ctx, VM_ECONFIG, "give p0 or P0, not both");
	return VM_OK;
}

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	const vm_typed *all[] = {&c->K_A, &c->A0, &c->K_P, c->P0.n ? &c->P0 : &c->p0};
	const char *names[] = {"K_A", "A0", "K_P", c->P0.n ? "P0" : "p0"};
	int nt = ctx->mesh->ntypes;
	for (int k = 0; k < 4; k++)
		if (all[k]->n > 1 && all[k]->n < nt)
			return ctx->host->error(ctx, VM_EPLUGIN, "%s has %d values but the tissue has %d cell "
						"types", names[k], all[k]->n, nt);
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	for (int t = 0; t < VM_MAX_TYPES; t++) {
		int tt = t;
		s->ka[t] = vm_typed_get(&c->K_A, tt);
		s->a0[t] = vm_typed_get(&c->A0, tt);
		s->kp[t] = vm_typed_get(&c->K_P, tt);
		s->pp0[t] = c->P0.n ? vm_typed_get(&c->P0, tt)
			    : c->p0.n ? vm_typed_get(&c->p0, tt) * sqrt(s->a0[t])
				      : 3.85 * sqrt(s->a0[t]);
	}
	*out = s;
	return VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (s)
		free(s->ec);
	free(s);
}

/* cells per item on the run's threads (a fixed number; each cell writes only its own
 * coefficients and energy) */
#define CHUNK 256

typedef struct job {
	const st *s;
	const vm_mesh *m;
	const vm_geom *g;
	vm_cell_coef *cc;
	double *ec;
} job;

/* cells CHUNK k .. of cell_forces, each cell's energy into ec[c] */
static void cells(void *arg, int k)
{
	const job *j = arg;
	const st *s = j->s;
	const vm_mesh *m = j->m;
	const vm_geom *g = j->g;
	vm_cell_coef *cc = j->cc;
	int c1 = (k + 1) * CHUNK < m->nc ? (k + 1) * CHUNK : m->nc;
	for (int c = k * CHUNK; c < c1; c++) {
		int t = m->cell_type[c];
		double da = g->area[c] - s->a0[t], dp = g->perim[c] - s->pp0[t];
		j->ec[c] = 0.5 * s->ka[t] * da * da + 0.5 * s->kp[t] * dp * dp;
		double ga = 0.5 * s->ka[t] * da; /* (dE/dA) / 2 */
		cc->g[4 * c + 1] -= ga;
		cc->g[4 * c + 2] += ga;
		cc->h[c] -= s->kp[t] * dp;
	}
}

/* Per cell: G = -(dE/dA) J / 2, h = -dE/dP (geom.h); the core applies them. On more than
 * one thread the cells' energies are summed afterwards in cell order, as on one: the
 * same E, bit for bit. */
static int cell_forces(void *s_, vm_ctx *ctx, const vm_eval *at, vm_cell_coef *cc,
		       double *energy)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	const vm_geom *g = at->geom;
	if (!g)
		return ctx->host->error(ctx, VM_EPLUGIN, "called without the core's cell geometry");
	double e = 0;
	if (ctx->host->threads(ctx) > 1 && m->nc > CHUNK) {
		if (s->cap < m->nc) {
			double *ec = realloc(s->ec, (size_t)m->nc * sizeof(double));
			if (!ec)
				return ctx->host->error(ctx, VM_ENOMEM, "out of memory for %d cells' "
							"energies", m->nc);
			s->ec = ec;
			s->cap = m->nc;
		}
		job j = {s, m, g, cc, s->ec};
		ctx->host->parallel(ctx, (m->nc + CHUNK - 1) / CHUNK, cells, &j);
		for (int c = 0; c < m->nc; c++)
			e += s->ec[c];
		*energy += e;
		return VM_OK;
	}
	for (int c = 0; c < m->nc; c++) {
		int t = m->cell_type[c];
		double da = g->area[c] - s->a0[t], dp = g->perim[c] - s->pp0[t];
		e += 0.5 * s->ka[t] * da * da + 0.5 * s->kp[t] * dp * dp;
		double ga = 0.5 * s->ka[t] * da; /* (dE/dA) / 2 */
		cc->g[4 * c + 1] -= ga;
		cc->g[4 * c + 2] += ga;
		cc->h[c] -= s->kp[t] * dp;
	}
	*energy += e;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_ENERGY,
	.name = "area_perimeter",
	.doc = "area and perimeter elasticity: K_A/2 (A-A0)^2 + K_P/2 (P-P0)^2 per cell",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.check_ctx = check_ctx,
	.init = init,
	.finalize = finalize,
	.cell_forces = cell_forces,
};

VM_PLUGIN_EXPORT(desc)
