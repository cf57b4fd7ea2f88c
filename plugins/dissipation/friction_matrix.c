/* internal, mixed: vertex-vertex (internal) friction with optional substrate friction,
 * SPEC section 3. Built twice from this file: -DVM_FRICTION_INTERNAL gives `internal`
 * (eta = 1, xi = 1e-5 by default), otherwise `mixed` (xi must be given).
 *
 *   xi v_i + eta sum_{j in star(i)} (v_i - v_j) = f_i,   i.e. M v = f per component,
 *   M = xi I + eta sum_{junctions ij} w_ij w_ij^T,   w_ij = e_i - e_j
 *
 * Fixed vertices have v = 0 and are eliminated: their entries of w are dropped, so their
 * free neighbours keep the full degree on the diagonal and M stays symmetric positive
 * definite. M depends only on the topology. It is factorized once as a simplicial LDL'
 * (CHOLMOD; AMD ordering, METIS from 5000 free vertices) and each step solves x and y together as an n x 2 right-hand
 * side. A T1 swaps junctions a-a1, b-b2 for b-a1, a-b2 and keeps every degree, so M
 * changes by eta (sum of two w w^T) - eta (sum of two w w^T): the factor is updated with
 * cholmod_updown (update first, then downdate), all of a step's T1s in one batch, and
 * junctions that a step rewires and then restores cost nothing. Updates never shrink the
 * pattern: once nnz(L) exceeds `reanalyse_growth` times that of the last fresh
 * factorization, M is analysed and factorized anew with the factor's own permutation
 * (the fill updates left behind goes, the ordering stays: no AMD run), and with a new
 * ordering only once that permutation gives 20% more fill than when it was new. Measured
 * on a flowing 48 x 14 channel (2 T1s per step, bench 2026-12): 1.2 refreshes every ~230
 * steps and beats 1.5 (a larger factor: slower solves and updates) and 1.1 (refreshing
 * every ~50 steps costs more than it saves). `update: refactorize` analyses and
 * factorizes anew at every topology change instead (for comparison). eta = 0 never
 * touches CHOLMOD (M diagonal). */
#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	double eta, xi, reanalyse_growth;
	char update[VM_STRING_MAX], ordering[VM_STRING_MAX];
} cfg;

static const char *const updates[] = {"updown", "refactorize", NULL};
static const char *const orderings[] = {"auto", "amd", "metis", NULL};
/* below this many free vertices AMD gives less fill than nested dissection (METIS) */
#define AUTO_METIS_FROM 5000

static const vm_param params[] = {
#ifdef VM_FRICTION_INTERNAL
	{"eta", VM_PARAM_DOUBLE, offsetof(cfg, eta), "1", 1e-12, 1e12,
	 "vertex-vertex (internal) friction", NULL, 0},
	{"xi", VM_PARAM_DOUBLE, offsetof(cfg, xi), "1e-5", 0, 1e12,
	 "substrate friction (> 0 unless some vertex is fixed)", NULL, 0},
#else
	{"eta", VM_PARAM_DOUBLE, offsetof(cfg, eta), "1", 0, 1e12,
	 "vertex-vertex (internal) friction; 0 = substrate model", NULL, 0},
	{"xi", VM_PARAM_DOUBLE, offsetof(cfg, xi), NULL, 0, 1e12,
	 "substrate friction (> 0 unless some vertex is fixed)", NULL, 0},
#endif
	{"update", VM_PARAM_STRING, offsetof(cfg, update), "updown", 0, 0,
	 "after T1s: update the factor (updown) or factorize anew (refactorize)", updates, 0},
	{"ordering", VM_PARAM_STRING, offsetof(cfg, ordering), "auto", 0, 0,
	 "fill-reducing ordering: amd, metis (nested dissection), or auto (amd below 5000 free "
	 "vertices, metis above)", orderings, 0},
	{"reanalyse_growth", VM_PARAM_DOUBLE, offsetof(cfg, reanalyse_growth), "1.2", 1, 100,
	 "analyse anew when nnz(L) has grown by this factor through updates", NULL, 0},
};

typedef struct st {
	cfg c;
	cholmod_common cc;
	int started;
	cholmod_factor *L;
	int n;           /* free vertices */
	int *row;        /* [nv] vertex -> row of M, -1 for fixed */
	int *vert;       /* [n] row -> vertex */
	int *pinv;       /* [n] row -> position in the factor's permuted order */
	int *pvert;      /* [n] position in the permuted order -> vertex */
	double *b2;      /* [2n] right-hand side, then solution, x and y interleaved */
	int *fixedv, nfixed; /* the fixed vertices (v = 0) */
	int *fedge;      /* [2*ne] junction endpoints as factorized */
	int ne;
	double lnz_fresh;    /* nnz(L) of the last factorization from scratch */
	double lnz_order;    /* ... and of the last one with a new ordering */
	int ordering;        /* CHOLMOD_AMD or CHOLMOD_METIS */
	long refactorizations, updates;
} st;

static double factor_nnz(const cholmod_factor *L)
{
	double s = 0;
	const int *nz = L->nz;
	for (size_t j = 0; j < L->n; j++)
		s += nz[j];
	return s;
}

static void free_factor(st *s)
{
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
}

/* Build M for the current topology, analyse and factorize it. keep_order: analyse with
 * the current factor's permutation instead of a new fill-reducing ordering (the symbolic
 * analysis is still fresh, so the fill that updates left behind is gone); when that
 * ordering has gone stale (20% more fill than when it was new), order anew. */
static int factorize_anew(st *s, vm_ctx *ctx, int keep_order)
{
	const vm_mesh *m = ctx->mesh;
	int n = s->n;
	double eta = s->c.eta, xi = s->c.xi;
	/* upper triangle, column j holds rows i < j and the diagonal */
	int *cnt = calloc(n + 1, sizeof(int));
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i >= 0 && j >= 0)
			cnt[i > j ? i : j]++;
	}
	cholmod_sparse *A = cholmod_allocate_sparse(n, n, (size_t)m->ne + n, 1, 1, 1,
						    CHOLMOD_REAL, &s->cc);
	if (!A) {
		free(cnt);
		return ctx->host->error(ctx, "CHOLMOD could not allocate M (%d x %d)", n, n);
	}
	int *Ap = A->p, *Ai = A->i;
	double *Ax = A->x;
	Ap[0] = 0;
	for (int j = 0; j < n; j++)
		Ap[j + 1] = Ap[j] + cnt[j] + 1;
	int *fill = calloc(n, sizeof(int));
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i < 0 || j < 0)
			continue;
		int lo = i < j ? i : j, hi = i < j ? j : i;
		int p = Ap[hi] + fill[hi]++;
		Ai[p] = lo;
		Ax[p] = -eta;
	}
	for (int j = 0; j < n; j++) {
		int v = s->vert[j], p = Ap[j] + fill[j]++;
		Ai[p] = j;
		Ax[p] = xi + eta * m->vdeg[v];
	}
	free(fill);
	free(cnt);
	cholmod_sort(A, &s->cc);
	int *given = NULL;
	if (keep_order && s->L && (given = malloc(n * sizeof(int))))
		memcpy(given, s->L->Perm, n * sizeof(int));
	free_factor(s);
	if (given) {
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		s->L = cholmod_analyze_p(A, given, NULL, 0, &s->cc);
		s->cc.method[0].ordering = s->ordering;
		free(given);
	} else {
		s->L = cholmod_analyze(A, &s->cc);
	}
	int ok = s->L && cholmod_factorize(A, s->L, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	if (!ok || s->cc.status == CHOLMOD_NOT_POSDEF || (s->L && s->L->minor < (size_t)n)) {
		int minor = s->L ? (int)s->L->minor : -1;
		free_factor(s);
		return ctx->host->error(ctx, "M is not positive definite (row %d of %d)%s", minor, n,
					xi == 0 ? ": xi = 0 needs a fixed vertex in every connected "
						  "part of the tissue"
						: "");
	}
	const int *perm = s->L->Perm;
	for (int k = 0; k < n; k++)
		s->pinv[perm[k]] = k;
	for (int k = 0; k < n; k++)
		s->pvert[k] = s->vert[perm[k]];
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->ne = m->ne;
	s->lnz_fresh = factor_nnz(s->L);
	if (!given)
		s->lnz_order = s->lnz_fresh;
	s->refactorizations++;
	/* the count (not its time: summaries of resumed runs compare byte for byte) */
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	if (given && s->lnz_fresh > 1.2 * s->lnz_order)
		return factorize_anew(s, ctx, 0);
	return VM_OK;
}

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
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
	st *s = ctx->host->alloc(sizeof *s);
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
	if (!s->row || !s->vert || !s->pinv || !s->fedge)
		return VM_ENOMEM;
	int n = 0;
	for (int i = 0; i < m->nv; i++) {
		s->row[i] = m->fixed[i] ? -1 : n;
		if (!m->fixed[i])
			s->vert[n++] = i;
	}
	s->n = n;
	s->ordering = CHOLMOD_AMD;
	if (!strcmp(c->ordering, "metis") || (!strcmp(c->ordering, "auto") && n >= AUTO_METIS_FROM))
		s->ordering = CHOLMOD_METIS;
	s->cc.method[0].ordering = s->ordering;
	return VM_OK; /* the core calls topology() next, which factorizes */
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	if (s->started) {
		free_factor(s);
		cholmod_finish(&s->cc);
	}
	free(s->row);
	free(s->vert);
	free(s->pinv);
	free(s->pvert);
	free(s->b2);
	free(s->fixedv);
	free(s->fedge);
	free(s);
}

typedef struct pair {
	int a, b;
} pair;

static int same(pair p, pair q)
{
	return (p.a == q.a && p.b == q.b) || (p.a == q.b && p.b == q.a);
}

/* n x k matrix sqrt(eta) w for each junction, rows in the factor's order, sorted. */
static cholmod_sparse *columns(st *s, const pair *pr, int k)
{
	cholmod_sparse *C = cholmod_allocate_sparse(s->n, k, 2 * (size_t)k, 1, 1, 0, CHOLMOD_REAL,
						    &s->cc);
	if (!C)
		return NULL;
	int *Cp = C->p, *Ci = C->i, nz = 0;
	double *Cx = C->x, w = sqrt(s->c.eta);
	for (int j = 0; j < k; j++) {
		Cp[j] = nz;
		int ra = s->row[pr[j].a], rb = s->row[pr[j].b];
		int pa = ra >= 0 ? s->pinv[ra] : -1, pb = rb >= 0 ? s->pinv[rb] : -1;
		if (pa >= 0 && pb >= 0 && pb < pa) {
			int t = pa;
			pa = pb;
			pb = t;
			w = -w;
		}
		if (pa >= 0) {
			Ci[nz] = pa;
			Cx[nz++] = w;
		}
		if (pb >= 0) {
			Ci[nz] = pb;
			Cx[nz++] = -w;
		}
		w = fabs(w);
	}
	Cp[k] = nz;
	return C;
}

static int topology(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0)
		return VM_OK;
	if (!s->L || !ctx->t1_edges || strcmp(s->c.update, "refactorize") == 0 || m->ne != s->ne)
		return factorize_anew(s, ctx, 0);
	/* what the step's T1s changed, net of junctions rewired and restored */
	int k = ctx->n_t1_edges;
	pair *add = malloc(k * sizeof(pair)), *del = malloc(k * sizeof(pair));
	int na = 0, nd = 0;
	for (int q = 0; q < k; q++) {
		int e = ctx->t1_edges[q];
		pair old = {s->fedge[2 * e], s->fedge[2 * e + 1]};
		pair now = {m->edge[2 * e], m->edge[2 * e + 1]};
		if (same(old, now))
			continue;
		del[nd++] = old;
		add[na++] = now;
		s->fedge[2 * e] = now.a;
		s->fedge[2 * e + 1] = now.b;
	}
	for (int i = 0; i < na; i++)
		for (int j = 0; j < nd; j++)
			if (same(add[i], del[j])) {
				add[i--] = add[--na];
				del[j] = del[--nd];
				break;
			}
	int rc = VM_OK;
	if (na || nd) {
		cholmod_sparse *Ca = na ? columns(s, add, na) : NULL;
		cholmod_sparse *Cd = nd ? columns(s, del, nd) : NULL;
		int ok = (!na || (Ca && cholmod_updown(1, Ca, s->L, &s->cc))) &&
			 (!nd || (Cd && cholmod_updown(0, Cd, s->L, &s->cc)));
		cholmod_free_sparse(&Ca, &s->cc);
		cholmod_free_sparse(&Cd, &s->cc);
		s->updates++;
		if (!ok || s->cc.status < CHOLMOD_OK || s->L->minor < s->L->n)
			rc = factorize_anew(s, ctx, 0);
		else if (factor_nnz(s->L) > s->c.reanalyse_growth * s->lnz_fresh)
			rc = factorize_anew(s, ctx, 1);
	}
	free(add);
	free(del);
	return rc;
}

static int solve(void *s_, vm_ctx *ctx, const double *f, double *v)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		double inv = 1 / s->c.xi;
		for (int i = 0; i < m->nv; i++) {
			double k = m->fixed[i] ? 0 : inv;
			v[2 * i] = k * f[2 * i];
			v[2 * i + 1] = k * f[2 * i + 1];
		}
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, "the factor is not a real simplicial LDL'");
	/* P M P' = L D L': gather f in the factor's order (x, y interleaved: one pass over
	 * L serves both), solve L z = b, D w = z (folded into the forward pass), L' u = w,
	 * scatter. Hand-written rather than cholmod_solve2: no permuted copies in between,
	 * and a row's x and y are one two-lane vector, which halves the loads and stores of
	 * the inner loops that set the pace (bench: 24.7 -> 19.2 us on the 48 x 14 channel,
	 * 6.8 -> 5.9 ms at 200 x 200). */
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	/* a row's (x, y) as one two-lane vector: one load, one multiply-add, one store */
	vm_v2d *restrict b = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		b[k] = (vm_v2d){f[2 * i], f[2 * i + 1]};
	}
	for (int j = 0; j < n; j++) {
		int p = Lp[j], end = p + Lnz[j];
		vm_v2d bj = b[j];
		for (p++; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
		b[j] = bj / Lx[Lp[j]];
	}
	for (int j = n - 1; j >= 0; j--) {
		int p = Lp[j], end = p + Lnz[j];
		vm_v2d bj = b[j];
		for (p++; p < end; p++)
			bj -= Lx[p] * b[Li[p]];
		b[j] = bj;
	}
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		v[2 * i] = b[k][0];
		v[2 * i + 1] = b[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		v[2 * s->fixedv[k]] = 0;
		v[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}

/* A checkpoint holds the factor itself, not the matrix: a factor reached through many
 * updates differs in the last bits from a fresh one, and a resumed run must continue bit
 * for bit. */
static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	int has = s->L != NULL;
	if (vm_put(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	cholmod_factor *L = s->L;
	size_t n = L->n, nzmax = L->nzmax;
	int meta[4] = {(int)L->minor, L->ordering, L->is_monotonic, (int)n};
	return vm_put(f, meta, sizeof meta, 1) || vm_put(f, &nzmax, sizeof nzmax, 1) ||
	       vm_put(f, L->Perm, sizeof(int), n) || vm_put(f, L->ColCount, sizeof(int), n) ||
	       vm_put(f, L->p, sizeof(int), n + 1) || vm_put(f, L->i, sizeof(int), nzmax) ||
	       vm_put(f, L->x, sizeof(double), nzmax) || vm_put(f, L->nz, sizeof(int), n) ||
	       vm_put(f, L->next, sizeof(int), n + 2) || vm_put(f, L->prev, sizeof(int), n + 2) ||
	       vm_put(f, s->pinv, sizeof(int), n) || vm_put(f, &s->ne, sizeof s->ne, 1) ||
	       vm_put(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	       vm_put(f, &s->lnz_fresh, sizeof s->lnz_fresh, 1) ||
	       vm_put(f, &s->lnz_order, sizeof s->lnz_order, 1) ||
	       vm_put(f, &s->refactorizations, sizeof s->refactorizations, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	int has;
	if (vm_get(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	int meta[4];
	size_t nzmax;
	if (vm_get(f, meta, sizeof meta, 1) || vm_get(f, &nzmax, sizeof nzmax, 1) ||
	    meta[3] != s->n)
		return ctx->host->error(ctx, "the checkpoint's factor does not fit this mesh");
	size_t n = (size_t)s->n;
	free_factor(s);
	cholmod_factor *L = cholmod_allocate_factor(n, &s->cc);
	if (!L || vm_get(f, L->Perm, sizeof(int), n) || vm_get(f, L->ColCount, sizeof(int), n)) {
		if (L)
			cholmod_free_factor(&L, &s->cc);
		return VM_EIO;
	}
	L->ordering = meta[1];
	s->L = L;
	if (!cholmod_change_factor(CHOLMOD_REAL, 0, 0, 1, 1, L, &s->cc) ||
	    (L->nzmax != nzmax && !cholmod_reallocate_factor(nzmax, L, &s->cc)))
		return ctx->host->error(ctx, "CHOLMOD could not allocate the factor");
	if (vm_get(f, L->p, sizeof(int), n + 1) || vm_get(f, L->i, sizeof(int), nzmax) ||
	    vm_get(f, L->x, sizeof(double), nzmax) || vm_get(f, L->nz, sizeof(int), n) ||
	    vm_get(f, L->next, sizeof(int), n + 2) || vm_get(f, L->prev, sizeof(int), n + 2) ||
	    vm_get(f, s->pinv, sizeof(int), n))
		return VM_EIO;
	L->minor = (size_t)meta[0];
	for (size_t k = 0; k < n; k++) {
		int r = ((const int *)L->Perm)[k];
		if (r < 0 || r >= s->n)
			return VM_EIO;
		s->pvert[k] = s->vert[r];
	}
	L->is_monotonic = meta[2];
	if (vm_get(f, &s->ne, sizeof s->ne, 1) || s->ne < 0 || s->ne > 3 * ctx->mesh->nv / 2 + 1)
		return VM_EIO;
	if (vm_get(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	    vm_get(f, &s->lnz_fresh, sizeof s->lnz_fresh, 1) ||
	    vm_get(f, &s->lnz_order, sizeof s->lnz_order, 1) ||
	    vm_get(f, &s->refactorizations, sizeof s->refactorizations, 1))
		return VM_EIO;
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	return VM_OK;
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
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.solve = solve,
	.topology = topology,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
