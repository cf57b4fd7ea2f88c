/* internal, mixed: vertex-vertex (internal) friction with optional substrate friction,
 * SPEC section 3. Built twice from these files (plugins/dissipation/friction/): -DVM_FRICTION_INTERNAL gives `internal` (eta
 * = 1, xi = 1e-5 by default), otherwise `mixed` (xi must be given).
 *
 *   xi v_i + eta sum_{j in star(i)} (v_i - v_j) = f_i,   i.e. M v = f per component,
 *   M = xi I + eta sum_{junctions ij} w_ij w_ij^T,   w_ij = e_i - e_j
 *
 * Fixed vertices have v = 0 and are eliminated: their entries of w are dropped, so their
 * free neighbours keep the full degree on the diagonal and M stays symmetric positive
 * definite. M depends only on the topology. It is factorized once as a simplicial LDL'
 * (CHOLMOD, nested dissection ordering) and each step solves x and y together as an n x 2
 * right-hand side. Nested dissection (CHOLMOD's NESDIS) rather than AMD even on the small
 * 48 x 14 channel: about as much fill (10.7k against 11.1k), and the factor grows more
 * slowly under T1 updates (9 refreshes per 1000 steps against 23; bench, 2026-12). A T1
 * swaps junctions a-a1, b-b2 for b-a1, a-b2 and keeps every degree, so M changes by eta (x
 * y' + y x') with x = e_a - e_b, y = e_a1 - e_b2: one rank-1 update (x + y) and one rank-1
 * downdate (x - y), half the columns of updating the four junctions one by one (rank1()
 * below; all updates of a step first, then the downdates), and junctions that a step
 * rewires and then restores cost nothing. Updates never shrink the pattern: once nnz(L)
 * exceeds `reanalyse_growth` times that of the last fresh factorization, the factor is
 * refreshed in place (M factorized anew with the factor's permutation into the factor's
 * own storage: no allocation, no symbolic analysis), and M is ordered anew only once that
 * permutation gives 20% more fill than when it was new. `update: refactorize` analyses and
 * factorizes anew at every topology change instead (for comparison). eta = 0 never touches
 * CHOLMOD (M diagonal). */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

static const char *const updates[] = {"updown", "cholmod_updown", "refactorize", NULL};
static const char *const orderings[] = {"auto", "amd", "metis", "nesdis", NULL};

static const vm_param params[] = {
#ifdef VM_FRICTION_INTERNAL
	{"eta", VM_PARAM_DOUBLE, offsetof(fr_cfg, eta), "1", 1e-12, 1e12,
	 "vertex-vertex (internal) friction", NULL, 0},
	{"xi", VM_PARAM_DOUBLE, offsetof(fr_cfg, xi), "1e-5", 0, 1e12,
	 "substrate friction (> 0 unless some vertex is fixed)", NULL, 0},
#else
	{"eta", VM_PARAM_DOUBLE, offsetof(fr_cfg, eta), "1", 0, 1e12,
	 "vertex-vertex (internal) friction; 0 = substrate model", NULL, 0},
	{"xi", VM_PARAM_DOUBLE, offsetof(fr_cfg, xi), NULL, 0, 1e12,
	 "substrate friction (> 0 unless some vertex is fixed)", NULL, 0},
#endif
	{"update", VM_PARAM_STRING, offsetof(fr_cfg, update), "updown", 0, 0,
	 "after T1s: update the factor (updown; cholmod_updown does it with CHOLMOD's routine, "
	 "for comparison) or factorize anew (refactorize)", updates, 0},
	{"ordering", VM_PARAM_STRING, offsetof(fr_cfg, ordering), "auto", 0, 0,
	 "fill-reducing ordering: amd, metis (nested dissection), nesdis (CHOLMOD's nested "
	 "dissection: METIS with constrained AMD) or auto (nesdis; amd with update: "
	 "refactorize)", orderings, 0},
	{"reanalyse_growth", VM_PARAM_DOUBLE, offsetof(fr_cfg, reanalyse_growth), "1.2", 1, 100,
	 "analyse anew when nnz(L) has grown by this factor through updates", NULL, 0},
};

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const fr_cfg *c = c_;
	const vm_mesh *m = ctx->mesh;
	int nfixed = 0;
	for (int i = 0; i < m->nv; i++)
		nfixed += m->fixed[i];
	if (c->xi == 0 && nfixed == 0)
		return ctx->host->error(ctx, "xi = 0 with no fixed vertex: M = eta L is singular "
					"(a uniform velocity costs nothing); use xi > 0, e.g. the "
					"study's 1e-5");
	if (c->eta == 0 && c->xi == 0)
		return ctx->host->error(ctx, "eta = xi = 0: no dissipation at all");
	fr_st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *c;
	*out = s;
	if (c->eta == 0)
		return VM_OK; /* diagonal: the substrate model, no CHOLMOD */
	cholmod_start(&s->cc);
	s->started = 1;
	s->cc.print = 0;
	s->cc.supernodal = CHOLMOD_SIMPLICIAL;
	s->cc.final_ll = 0;   /* LDL': what cholmod_updown works on */
	s->cc.final_pack = 0; /* leave room in each column for fill from updates */
	s->cc.nmethods = 1;
	s->cc.method[0].ordering = CHOLMOD_AMD;
	s->row = malloc(m->nv * sizeof(int));
	s->vert = malloc(m->nv * sizeof(int));
	s->pinv = malloc(m->nv * sizeof(int));
	s->pvert = malloc(m->nv * sizeof(int));
	s->b2 = malloc(2 * (size_t)m->nv * sizeof(double));
	s->fixedv = malloc(m->nv * sizeof(int));
	if (!s->pvert || !s->b2 || !s->fixedv)
		return VM_ENOMEM;
	for (int i = 0; i < m->nv; i++)
		if (m->fixed[i])
			s->fixedv[s->nfixed++] = i;
	s->fedge = malloc(3 * (size_t)m->nv * sizeof(int));
	s->wk = malloc(4 * (size_t)m->nv * sizeof(int));
	s->wy = calloc(m->nv, sizeof(double));
	s->wy2 = calloc(m->nv, sizeof(double));
	if (!s->row || !s->vert || !s->pinv || !s->fedge || !s->wk || !s->wy || !s->wy2)
		return VM_ENOMEM;
	int n = 0;
	for (int i = 0; i < m->nv; i++) {
		s->row[i] = m->fixed[i] ? -1 : n;
		if (!m->fixed[i])
			s->vert[n++] = i;
	}
	s->n = n;
	s->ordering = CHOLMOD_AMD;
	/* auto: nested dissection, but AMD when every T1 orders anew (refactorize: AMD's
	 * ordering costs a tenth of nested dissection's, 0.8 against 2.6 ms per T1 step) */
	if (!strcmp(c->ordering, "metis"))
		s->ordering = CHOLMOD_METIS;
	else if (!strcmp(c->ordering, "nesdis") ||
		 (!strcmp(c->ordering, "auto") && strcmp(c->update, "refactorize")))
		s->ordering = CHOLMOD_NESDIS;
	s->cc.method[0].ordering = s->ordering;
	return VM_OK; /* the core calls topology() next, which factorizes */
}

static void finalize(void *s_)
{
	fr_st *s = s_;
	if (!s)
		return;
	if (s->started) {
		fr_free_factor(s);
		cholmod_finish(&s->cc);
	}
	free(s->row);
	free(s->vert);
	free(s->pinv);
	free(s->pvert);
	free(s->b2);
	free(s->fixedv);
	free(s->fedge);
	free(s->wk);
	free(s->wy);
	free(s->wy2);
	free(s);
}

static int topology(void *s_, vm_ctx *ctx)
{
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0)
		return VM_OK;
	if (!s->L || !ctx->t1_edges || strcmp(s->c.update, "refactorize") == 0 || m->ne != s->ne)
		return fr_factorize_anew(s, ctx, 0);
	return fr_update_t1s(s, ctx);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_DISSIPATION,
#ifdef VM_FRICTION_INTERNAL
	.name = "internal",
	.doc = "internal (vertex-vertex) friction eta with a small substrate term xi (CHOLMOD)",
#else
	.name = "mixed",
	.doc = "internal friction eta plus substrate friction xi; eta = 0 is the substrate model",
#endif
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(fr_cfg),
	.init = init,
	.finalize = finalize,
	.solve = fr_solve,
	.topology = topology,
	.save = fr_save,
	.load = fr_load,
};

VM_PLUGIN_EXPORT(desc)
