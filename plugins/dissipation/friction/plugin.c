/* internal, mixed: vertex-vertex (internal) friction with optional substrate friction,
 * docs/model.md, "Dynamics and dissipation". Built twice from these files: -DVM_FRICTION_INTERNAL gives `internal`
 * (eta = 1, xi = 1e-5 by default), otherwise `mixed` (xi must be given).
 *
 *   xi v_i + eta sum_{j in star(i)} (v_i - v_j) = f_i,   i.e. M v = f per component,
 *   M = xi I + eta sum_{junctions ij} w_ij w_ij^T,   w_ij = e_i - e_j
 *
 * Fixed vertices have v = 0 and are eliminated: their entries of w are dropped, so their
 * free neighbours keep the full degree on the diagonal and M stays symmetric positive
 * definite. M depends only on the topology. It is factorized as a simplicial LDL' (CHOLMOD)
 * and each step solves x and y together (solve.c). After a step's T1s the factor follows
 * M by rank-1 updates (update.c), a refresh on the kept ordering (refresh.c) or, rarely,
 * a new ordering (order.c), whichever the cost model predicts cheaper: topology() hands
 * each T1 pass to the policy (policy.c), which decides. friction.h has the files' layers,
 * README.md in this folder the cost model and the tunables. eta = 0 never touches CHOLMOD
 * (M diagonal). */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* update's values in the order of enum fr_update (the index the core delivers) */
static const char *const updates[] = {"auto",    "updown",      "cholmod_updown",
				      "refresh", "refactorize", NULL};
/* ordering's values, and the CHOLMOD method each fixes (0: auto, none fixed) */
static const char *const orderings[] = {"auto", "amd", "metis", "nesdis", "nesdis_tree", NULL};
static const int ordering_methods[] = {0, CHOLMOD_AMD, CHOLMOD_METIS, CHOLMOD_NESDIS, FR_TREE};

static const vm_param params[] = {
#ifdef VM_FRICTION_INTERNAL
	VM_ROW_DOUBLE(fr_cfg, eta, "1", 1e-12, 1e12, "vertex-vertex (internal) friction"),
	VM_ROW_DOUBLE(fr_cfg, xi, "1e-5", 0, 1e12,
	              "substrate friction (> 0 unless some vertex is fixed)"),
#else
	VM_ROW_DOUBLE(fr_cfg, eta, "1", 0, 1e12,
	              "vertex-vertex (internal) friction; 0 = substrate model"),
	VM_ROW_DOUBLE(fr_cfg, xi, NULL, 0, 1e12,
	              "substrate friction (> 0 unless some vertex is fixed)"),
#endif
	VM_ROW_CHOICE(fr_cfg, update, "auto", updates,
		      "after a step's T1s: auto (per step, rank-1 updates or a refresh on the kept "
		      "ordering, whichever is predicted cheaper), updown (always updates), refresh "
		      "(always refresh), cholmod_updown (updates by CHOLMOD's routine) or "
		      "refactorize (analyse and factorize anew); the last two for comparison"),
	VM_ROW_CHOICE(fr_cfg, ordering, "auto", orderings,
		      "fill-reducing ordering: amd, metis (nested dissection), nesdis (CHOLMOD's "
		      "nested dissection: METIS with constrained AMD), nesdis_tree (nesdis once, then "
		      "constrained AMD on its separator tree, repaired where T1s cross it) or auto "
		      "(nesdis, nesdis_tree from 10,000 free vertices, amd when "
		      "orderings are frequent; amd with update: refactorize)"),
	VM_ROW_DOUBLE(fr_cfg, reanalyse_growth, "1.2", 1, 100,
	              "refresh the factor once updates have grown nnz(L) by this factor"),
	VM_ROW_DOUBLE(fr_cfg, reorder_growth, "1.2", 1, 100,
	              "no new ordering before a fresh factor on the kept one has this "
	              "factor more fill than when it was new (and the extra fill has cost "
	              "more than an ordering)"),
	VM_ROW_DOUBLE(fr_cfg, supernodal_flops, "4e5", 0, 1e300,
	              "refresh factors that need more multiply-adds than this by supernodes "
	              "(dense blocks), smaller ones column by column"),
	VM_ROW_BOOL(fr_cfg, profile, "false",
	            "time updates, refreshes and orderings into summary.json "
	            "(profile_*_seconds; wall-clock figures, so such summaries differ "
	            "between runs)"),
};

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const fr_cfg *c = c_;
	const vm_mesh *m = ctx->mesh;
	int nfixed = 0;
	for (int i = 0; i < m->nv; i++)
		nfixed += m->fixed[i];
	if (c->xi == 0 && nfixed == 0)
		return ctx->host->error(ctx, VM_EPLUGIN, "xi = 0 with no fixed vertex: M = eta L is singular "
					"(a uniform velocity costs nothing); use xi > 0, e.g. the "
					"study's 1e-5");
	if (c->eta == 0 && c->xi == 0)
		return ctx->host->error(ctx, VM_EPLUGIN, "eta = xi = 0: no dissipation at all");
	/* the dense kernels' vector unit: the widest the CPU has, or the one $VMFLOW_SIMD
	 * names (the factor is the same on each; README.md) */
	const char *want = getenv("VMFLOW_SIMD");
	int simd = fr_dense_path(want);
	if (simd < 0)
		return ctx->host->error(ctx, VM_EPLUGIN, "$VMFLOW_SIMD: unknown vector unit '%s' "
					"(expected auto, sse2, avx2 or avx512)", want);
	if (simd > fr_dense_widest())
		return ctx->host->error(ctx, VM_EPLUGIN, "$VMFLOW_SIMD: this CPU has no %s (its "
					"widest is %s)", want, fr_dense_name(fr_dense_widest()));
	fr_st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *c;
	s->top_parallel = FR_TOP_PARALLEL;
	s->solve_fork = FR_SOLVE_FORK;
	s->column_path = 1;
	s->pattern_path = 1;
#ifdef FR_REACH_PROBES
	s->laid_path = 0; /* the probes measure the refresh's passes apart (reach.c) */
#else
	s->laid_path = 1;
#endif
	s->gather_path = 1;
	s->simd = simd;
	*out = s;
	if (c->eta == 0)
		return VM_OK; /* diagonal: the substrate model, no CHOLMOD */
	s->update = c->update;
	cholmod_start(&s->cc);
	s->started = 1;
	s->cc.print = 0;
	s->cc.supernodal = CHOLMOD_SIMPLICIAL;
	s->cc.final_ll = 0;   /* LDL': what the updates work on */
	s->cc.final_pack = 0; /* leave room in each column for fill from updates */
	s->cc.nmethods = 1;
	s->row = malloc(m->nv * sizeof(int));
	s->vert = malloc(m->nv * sizeof(int));
	s->pinv = malloc(m->nv * sizeof(int));
	s->pvert = malloc(m->nv * sizeof(int));
	s->b2 = malloc(2 * (size_t)m->nv * sizeof(double));
	s->fixedv = malloc(m->nv * sizeof(int));
	s->fedge = malloc(3 * (size_t)m->nv * sizeof(int));
	s->ecount = calloc(3 * (size_t)m->nv / 2 + 1, sizeof(int));
	s->wk = calloc(6 * (size_t)m->nv, sizeof(int));
	s->padj = calloc(FR_ADJ * (size_t)m->nv, sizeof(int));
	s->wroot = calloc(m->nv, sizeof(double));
	s->wy = calloc(m->nv, sizeof(double));
	s->ww = calloc(m->nv, sizeof(vm_v2d));
	s->wstamp = calloc(m->nv, sizeof(unsigned));
	if (!s->row || !s->vert || !s->pinv || !s->pvert || !s->b2 || !s->fixedv || !s->fedge ||
	    !s->ecount || !s->wk || !s->padj || !s->wy || !s->ww || !s->wstamp || !s->wroot)
		return VM_ENOMEM;
	int n = 0;
	for (int i = 0; i < m->nv; i++) {
		if (m->fixed[i])
			s->fixedv[s->nfixed++] = i;
		s->row[i] = m->fixed[i] ? -1 : n;
		if (!m->fixed[i])
			s->vert[n++] = i;
	}
	s->n = n;
	s->hcap = FR_HISTORY * n;
	s->hist = malloc((2 * (size_t)s->hcap + 1) * sizeof(int));
	s->tree_cm = malloc((size_t)n * sizeof(int) + 1);
	s->tree_cp = malloc((size_t)n * sizeof(int) + 1);
	if (!s->hist || !s->tree_cm || !s->tree_cp)
		return VM_ENOMEM;
	if (ordering_methods[c->ordering])
		s->fixed_ordering = ordering_methods[c->ordering];
	else if (s->update == FR_REFACTORIZE)
		/* every T1 step orders anew: AMD orders far faster than nested
		 * dissection, whose better fill would not outlive the step */
		s->fixed_ordering = CHOLMOD_AMD;
	s->acc.ordering = s->fixed_ordering ? s->fixed_ordering
			  : n >= FR_TREE_ROWS ? FR_TREE
					      : CHOLMOD_NESDIS;
	return VM_OK; /* the core calls topology() next, which factorizes */
}

static void finalize(void *s_)
{
	fr_st *s = s_;
	if (!s)
		return;
	if (s->started) {
		if (s->L)
			cholmod_free_factor(&s->L, &s->cc);
		cholmod_finish(&s->cc);
	}
	free(s->row);
	free(s->vert);
	free(s->pinv);
	free(s->pvert);
	free(s->b2);
	free(s->fixedv);
	free(s->fedge);
	free(s->ecount);
	free(s->hist);
	free(s->tree_cm);
	free(s->tree_cp);
	free(s->wk);
	free(s->padj);
	free(s->gdirty);
	free(s->wy);
	free(s->ww);
	free(s->wstamp);
	free(s->wroot);
	free(s->sw);
	free(s->swk);
	free(s->spart);
	free(s->sv);
	free(s->rowcnt);
	free(s->rwk);
#ifdef FR_REACH_PROBES
	fr_reach_free(s);
#endif
	free(s);
}

static int topology(void *s_, vm_ctx *ctx, const int *rewired, int n)
{
	fr_st *s = s_;
	if (s->c.eta == 0)
		return VM_OK;
	s->ctx = ctx;
	s->gen++; /* the factor's pattern may change: the solves partition anew */
	fr_gather_note(s, ctx->mesh, rewired, n);
	int rc = fr_follow(s, ctx, rewired, n);
	s->ctx = NULL;
	return rc;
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
	.noise = fr_noise,
	.topology = topology,
	.save = fr_save,
	.load = fr_load,
};

VM_PLUGIN_EXPORT(desc)
