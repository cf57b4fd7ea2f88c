/* internal, mixed: vertex-vertex (internal) friction with optional substrate friction,
 * SPEC section 3. Built twice from this file: -DVM_FRICTION_INTERNAL gives `internal` (eta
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
#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	double eta, xi, reanalyse_growth;
	char update[VM_STRING_MAX], ordering[VM_STRING_MAX];
} cfg;

static const char *const updates[] = {"updown", "cholmod_updown", "refactorize", NULL};
static const char *const orderings[] = {"auto", "amd", "metis", "nesdis", NULL};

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
	 "after T1s: update the factor (updown; cholmod_updown does it with CHOLMOD's routine, "
	 "for comparison) or factorize anew (refactorize)", updates, 0},
	{"ordering", VM_PARAM_STRING, offsetof(cfg, ordering), "auto", 0, 0,
	 "fill-reducing ordering: amd, metis (nested dissection), nesdis (CHOLMOD's nested "
	 "dissection: METIS with constrained AMD) or auto (nesdis; amd with update: "
	 "refactorize)", orderings, 0},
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
	double lnz;          /* nnz(L) now */
	double lnz_fresh;    /* nnz(L) of the last factorization from scratch */
	double lnz_order;    /* ... and of the last one with a new ordering */
	int ordering;        /* CHOLMOD_AMD, CHOLMOD_METIS or CHOLMOD_NESDIS */
	long refactorizations;
	int *wk;         /* [4n] workspace: refresh (parent, flag, pattern, stack), update */
	double *wy, *wy2; /* [n] workspace: the row being eliminated, the update columns */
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
	s->lnz = s->lnz_fresh = factor_nnz(s->L);
	if (!given)
		s->lnz_order = s->lnz_fresh;
	s->refactorizations++;
	/* the count (not its time: summaries of resumed runs compare byte for byte) */
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	if (given && s->lnz_fresh > 1.2 * s->lnz_order)
		return factorize_anew(s, ctx, 0);
	return VM_OK;
}

/* Refresh the factor in place: factorize M anew with the factor's own permutation into
 * the factor's own storage, on the pattern that M needs now. Updates only ever add fill
 * (a downdate leaves zeros in place), and that pattern is a subset of what the updates
 * built up, so every column fits where it is: nothing is allocated and no symbolic
 * analysis runs. Row by row (up-looking): row k of L is the reach of M's column k in the
 * elimination tree, whose parents are found on the way; each row is appended to its
 * columns, which stay sorted. Returns 0 when a column does not fit or a pivot is not
 * positive (the caller then goes through CHOLMOD). Measured on the 48 x 14 channel: ~60 us
 * where cholmod_analyze_p and cholmod_factorize took ~0.4-0.9 ms, mostly allocation. */
static int refresh_in_place(st *s, const vm_mesh *m)
{
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p, *Li = L->i, *Lnz = L->nz, *next = L->next;
	double *Lx = L->x, *y = s->wy, eta = s->c.eta, xi = s->c.xi;
	int *parent = s->wk, *flag = parent + n, *pat = flag + n, *stack = pat + n;
	for (int j = 0; j < n; j++) {
		parent[j] = -1;
		flag[j] = -1;
		Lnz[j] = 1;
	}
	for (int k = 0; k < n; k++) {
		int v = s->pvert[k], top = n;
		double d = xi + eta * m->vdeg[v];
		flag[k] = k;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			int i = r >= 0 ? s->pinv[r] : n;
			if (i >= k)
				continue;
			y[i] -= eta;
			int len = 0;
			for (; flag[i] != k; i = parent[i]) {
				if (parent[i] < 0)
					parent[i] = k;
				stack[len++] = i;
				flag[i] = k;
			}
			while (len > 0)
				pat[--top] = stack[--len];
		}
		for (int t = top; t < n; t++) {
			int i = pat[t], p0 = Lp[i], end = p0 + Lnz[i];
			double yi = y[i];
			y[i] = 0;
			for (int p = p0 + 1; p < end; p++)
				y[Li[p]] -= Lx[p] * yi;
			double lki = yi / Lx[p0];
			d -= lki * yi;
			/* a column's room ends where the next one in memory starts (Lp[n] past
			 * the last one: free space CHOLMOD hands to columns it moves) */
			int room = Lp[next[i]] - p0;
			if (Lnz[i] >= room) {
				while (++t < n)
					y[pat[t]] = 0;
				return 0;
			}
			Li[end] = k;
			Lx[end] = lki;
			Lnz[i]++;
		}
		if (!(d > 0))
			return 0;
		Li[Lp[k]] = k;
		Lx[Lp[k]] = d;
	}
	return 1;
}

/* After updates: a fresh factor for the same ordering, in place when it fits (it does
 * unless something is badly off), through CHOLMOD otherwise; a new ordering once the
 * kept one gives 20% more fill than when it was new. */
static int refresh(st *s, vm_ctx *ctx)
{
	if (!refresh_in_place(s, ctx->mesh)) {
		ctx->host->log(ctx, "the factor could not be refreshed in place; factorizing "
				    "anew through CHOLMOD");
		return factorize_anew(s, ctx, 1);
	}
	s->lnz = s->lnz_fresh = factor_nnz(s->L);
	s->refactorizations++;
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	if (s->lnz_fresh > 1.2 * s->lnz_order)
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
	free(s->wk);
	free(s->wy);
	free(s->wy2);
	free(s);
}

typedef struct pair {
	int a, b;
} pair;

static int same(pair p, pair q)
{
	return (p.a == q.a && p.b == q.b) || (p.a == q.b && p.b == q.a);
}

/* One column of an update: up to four vertices with their coefficients. */
typedef struct col {
	int v[4];
	double c[4];
	int n;
} col;

/* n x k matrix of the columns, rows in the factor's order and sorted, fixed vertices
 * dropped (their rows are not in M). */
static cholmod_sparse *columns(st *s, const col *cl, int k)
{
	cholmod_sparse *C = cholmod_allocate_sparse(s->n, k, 4 * (size_t)k, 1, 1, 0, CHOLMOD_REAL,
						    &s->cc);
	if (!C)
		return NULL;
	int *Cp = C->p, *Ci = C->i, nz = 0;
	double *Cx = C->x;
	for (int j = 0; j < k; j++) {
		Cp[j] = nz;
		for (int q = 0; q < cl[j].n; q++) {
			int r = s->row[cl[j].v[q]];
			if (r < 0)
				continue;
			/* insertion into the column's sorted rows (at most four) */
			int p = s->pinv[r], at = nz;
			while (at > Cp[j] && Ci[at - 1] > p) {
				Ci[at] = Ci[at - 1];
				Cx[at] = Cx[at - 1];
				at--;
			}
			Ci[at] = p;
			Cx[at] = cl[j].c[q];
			nz++;
		}
	}
	Cp[k] = nz;
	return C;
}

static col junction(pair p, double w)
{
	return (col){{p.a, p.b}, {w, -w}, 2};
}

static int other(pair p, int v)
{
	return p.a == v ? p.b : p.b == v ? p.a : -1;
}

/* Split the net change of M into columns to add (up) and to take away (down). A T1 turns
 * junctions X-q1, Y-q2 into Y-q1, X-q2 and keeps every degree: with x = e_X - e_Y and
 * y = e_q1 - e_q2, M changes by eta (x y' + y x') = (eta/2) ((x+y)(x+y)' - (x-y)(x-y)'),
 * one column each way instead of two (the diagonal terms of the four junctions cancel).
 * Changes that do not form such a cycle go one junction per column. */
static int split(st *s, pair *add, int na, pair *del, int nd, col *up, int *nup, col *down,
		 int *ndown)
{
	double w = sqrt(s->c.eta), h = sqrt(0.5 * s->c.eta);
	*nup = *ndown = 0;
	for (int i = 0; i < nd; i++) {
		int found = 0;
		/* del X-q1 (both ways round), add Y-q1, del Y-q2, add X-q2 */
		for (int o = 0; o < 2 && !found; o++) {
			int X = o ? del[i].b : del[i].a, q1 = other(del[i], X);
			for (int j = 0; j < na && !found; j++) {
				int Y = other(add[j], q1);
				if (Y < 0 || Y == X)
					continue;
				for (int k = 0; k < nd && !found; k++) {
					int q2 = k == i ? -1 : other(del[k], Y);
					if (q2 < 0 || q2 == q1)
						continue;
					for (int l = 0; l < na && !found; l++) {
						if (l == j || other(add[l], X) != q2)
							continue;
						up[(*nup)++] = (col){{X, Y, q1, q2}, {h, -h, h, -h}, 4};
						down[(*ndown)++] = (col){{X, Y, q1, q2}, {h, -h, -h, h}, 4};
						/* drop the four: larger index first */
						int a1 = j > l ? j : l, a2 = j > l ? l : j;
						add[a1] = add[--na];
						add[a2] = add[--na];
						int d1 = i > k ? i : k, d2 = i > k ? k : i;
						del[d1] = del[--nd];
						del[d2] = del[--nd];
						found = 1;
					}
				}
			}
		}
		if (found)
			i = -1; /* the lists changed: start over (they hold a few entries) */
	}
	int npair = *nup; /* up[q] and down[q] for q < npair: one T1 each */
	for (int j = 0; j < na; j++)
		up[(*nup)++] = junction(add[j], w);
	for (int j = 0; j < nd; j++)
		down[(*ndown)++] = junction(del[j], w);
	return npair;
}

/* One column's pivot in method C1: d' = d + a p^2, g = a p / d', a *= d / d'. 0 if d' is
 * not positive (the updated matrix would not be positive definite). */
static int pivot(double *d, double *a, double p, double *g)
{
	double dn = *d + *a * p * p;
	if (!(dn > 0))
		return 0;
	*g = *a * p / dn;
	*a *= *d / dn;
	*d = dn;
	return 1;
}

/* L D L' + sigma w w' in place (Gill, Golub, Murray and Saunders' method C1, on the sparse
 * factor): w has nw distinct rows wi (the factor's order) with values wx. Column j of the
 * path takes p = w_j: d_j' = d_j + a p^2, then w_i -= p l_ij and l_ij += (a p / d_j') w_i
 * for every row i of the column, a *= d_j / d_j'; the path goes on at the column's first
 * row, where w is now nonzero. Fill: the rows of w still ahead are merged into the column
 * first (new entries start at 0; a column without room moves to the end of the factor,
 * cholmod_reallocate_column). The pattern stays chordal (each column's rows below its
 * first lie in that row's column), so once a column needs no new rows none further up the
 * path does: only the first few columns are merged. For a T1, whose two columns have the
 * same four rows, the downdate after the update adds no fill at all. Written here rather
 * than calling cholmod_updown: that spends most of its time (15 us per T1 step on the
 * 48 x 14 channel) on workspace and the symbolic pass, where this needs ~3 us. Returns 0
 * if a pivot is not positive or memory runs out (the caller factorizes anew). */
static int rank1(st *s, const int *wi, const double *wx, const double *wx2, int nw,
		 double sigma, double sigma2)
{
	cholmod_factor *L = s->L;
	int *rows = s->wk, nrow = 0;
	double *w = s->wy, *w2 = s->wy2, a = sigma, a2 = sigma2;
	for (int q = 0; q < nw; q++) { /* sorted (at most four) */
		int at = nrow++;
		while (at > 0 && rows[at - 1] > wi[q]) {
			rows[at] = rows[at - 1];
			at--;
		}
		rows[at] = wi[q];
		w[wi[q]] += wx[q];
		if (wx2)
			w2[wi[q]] += wx2[q];
	}
	if (!nrow)
		return 1;
	int j = rows[0], merging = 1;
	/* rows[1 .. nrow-1]: the rows of w ahead of j, while they may still bring fill */
	memmove(rows, rows + 1, (nrow - 1) * sizeof(int));
	nrow--;
	for (;;) {
		int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
		if (merging) {
			int p0 = Lp[j], r = Lnz[j] - 1, add = 0;
			const int *R = Li + p0 + 1;
			for (int k1 = 0, k2 = 0; k2 < nrow;) {
				if (k1 < r && R[k1] < rows[k2])
					k1++;
				else if (k1 < r && R[k1] == rows[k2])
					k1++, k2++;
				else
					add++, k2++;
			}
			if (add) {
				int need = Lnz[j] + add;
				if (need > Lp[((const int *)L->next)[j]] - p0) {
					if (!cholmod_reallocate_column(j, need, L, &s->cc))
						return 0;
					Lp = L->p;
					Li = L->i;
					p0 = Lp[j];
				}
				double *Lx = L->x;
				/* merge from the back, in place */
				int i1 = r - 1, i2 = nrow - 1, out = p0 + r + add;
				while (i2 >= 0) {
					if (i1 >= 0 && Li[p0 + 1 + i1] >= rows[i2]) {
						if (Li[p0 + 1 + i1] == rows[i2])
							i2--;
						Li[out] = Li[p0 + 1 + i1];
						Lx[out--] = Lx[p0 + 1 + i1--];
					} else {
						Li[out] = rows[i2--];
						Lx[out--] = 0;
					}
				}
				Lnz[j] = need;
				s->lnz += add;
			} else {
				merging = 0;
			}
		}
		int p0 = Lp[j], end = p0 + Lnz[j];
		double *Lx = L->x, p = w[j], g;
		w[j] = 0;
		if (!pivot(&Lx[p0], &a, p, &g))
			return 0;
		if (!wx2) {
			for (int q = p0 + 1; q < end; q++) {
				int i = Li[q];
				double wi_ = w[i] - p * Lx[q];
				w[i] = wi_;
				Lx[q] += g * wi_;
			}
		} else {
			/* the second column (same rows) on the column just updated by the first:
			 * what applying it after the first one along the whole path would do */
			double p2 = w2[j], g2;
			w2[j] = 0;
			if (!pivot(&Lx[p0], &a2, p2, &g2))
				return 0;
			for (int q = p0 + 1; q < end; q++) {
				int i = Li[q];
				double l = Lx[q], u = w[i] - p * l;
				l += g * u;
				double u2 = w2[i] - p2 * l;
				w[i] = u;
				w2[i] = u2;
				Lx[q] = l + g2 * u2;
			}
		}
		if (end == p0 + 1)
			break;
		j = Li[p0 + 1];
		if (merging) {
			nrow = end - p0 - 2;
			memcpy(rows, Li + p0 + 2, nrow * sizeof(int));
		}
	}
	return 1;
}

/* A column of the update in the factor's order (row, value pairs), and with c2 (the
 * same vertices: a T1's downdate after its update) a second one along the same path. */
static int rank1_col(st *s, const col *c, const col *c2, double sigma, double sigma2)
{
	int wi[4], nw = 0;
	double wx[4], wx2[4];
	for (int q = 0; q < c->n; q++) {
		int r = s->row[c->v[q]];
		if (r < 0)
			continue;
		wi[nw] = s->pinv[r];
		wx2[nw] = c2 ? c2->c[q] : 0;
		wx[nw++] = c->c[q];
	}
	return rank1(s, wi, wx, c2 ? wx2 : NULL, nw, sigma, sigma2);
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
	col *up = malloc(k * sizeof(col)), *down = malloc(k * sizeof(col));
	if (!add || !del || !up || !down) {
		free(add);
		free(del);
		free(up);
		free(down);
		return VM_ENOMEM;
	}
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
	int nup, ndown, rc = VM_OK;
	int npair = split(s, add, na, del, nd, up, &nup, down, &ndown);
	if ((nup || ndown) && strcmp(s->c.update, "cholmod_updown") == 0) {
		cholmod_sparse *Cu = nup ? columns(s, up, nup) : NULL;
		cholmod_sparse *Cd = ndown ? columns(s, down, ndown) : NULL;
		int ok = (!nup || (Cu && cholmod_updown(1, Cu, s->L, &s->cc))) &&
			 (!ndown || (Cd && cholmod_updown(0, Cd, s->L, &s->cc)));
		cholmod_free_sparse(&Cu, &s->cc);
		cholmod_free_sparse(&Cd, &s->cc);
		s->lnz = factor_nnz(s->L);
		if (!ok || s->cc.status < CHOLMOD_OK || s->L->minor < s->L->n)
			rc = factorize_anew(s, ctx, 0);
		else if (s->lnz > s->c.reanalyse_growth * s->lnz_fresh)
			rc = refresh(s, ctx);
	} else if (nup || ndown) {
		/* updates first: every intermediate matrix stays positive definite */
		/* each T1's update and downdate in one pass; then lone junctions, updates
		 * first: every intermediate matrix is that of a valid tissue, or larger */
		int ok = 1;
		for (int q = 0; q < npair && ok; q++)
			ok = rank1_col(s, &up[q], &down[q], 1, -1);
		for (int q = npair; q < nup && ok; q++)
			ok = rank1_col(s, &up[q], NULL, 1, 0);
		for (int q = npair; q < ndown && ok; q++)
			ok = rank1_col(s, &down[q], NULL, -1, 0);
		if (!ok) {
			memset(s->wy, 0, s->n * sizeof(double));
			memset(s->wy2, 0, s->n * sizeof(double));
			rc = factorize_anew(s, ctx, 0);
		} else if (s->lnz > s->c.reanalyse_growth * s->lnz_fresh) {
			rc = refresh(s, ctx);
		}
	}
	free(add);
	free(del);
	free(up);
	free(down);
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
		int p = Lp[j] + 1, end = Lp[j] + Lnz[j];
		vm_v2d b0 = b[j], b1 = {0, 0};
		for (; p + 1 < end; p += 2) {
			b0 -= Lx[p] * b[Li[p]];
			b1 -= Lx[p + 1] * b[Li[p + 1]];
		}
		if (p < end)
			b0 -= Lx[p] * b[Li[p]];
		b[j] = b0 + b1;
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
	/* counts against the bytes that follow, before CHOLMOD allocates for them */
	if (nzmax < n || nzmax > vm_left(f) / (sizeof(int) + sizeof(double)) || meta[0] < 0 ||
	    meta[0] > s->n || meta[1] < CHOLMOD_NATURAL || meta[1] > CHOLMOD_POSTORDERED ||
	    (meta[2] != 0 && meta[2] != 1))
		return ctx->host->error(ctx, "the checkpoint's factor is corrupt (%zu entries in "
					"%zu bytes, minor %d, ordering %d)", nzmax, vm_left(f),
					meta[0], meta[1]);
	free_factor(s);
	cholmod_factor *L = cholmod_allocate_factor(n, &s->cc);
	if (!L || vm_get(f, L->Perm, sizeof(int), n) || vm_get(f, L->ColCount, sizeof(int), n)) {
		if (L)
			cholmod_free_factor(&L, &s->cc);
		return VM_EIO;
	}
	L->ordering = meta[1];
	s->L = L;
	/* CHOLMOD sizes the columns from these: column k has 1 .. n - k entries */
	for (size_t k = 0; k < n; k++) {
		int cc = ((const int *)L->ColCount)[k];
		if (cc < 1 || (size_t)cc > n - k)
			return ctx->host->error(ctx, "the checkpoint's factor is corrupt "
						"(column %zu of %zu has %d entries)", k, n, cc);
	}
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
	int good = cholmod_check_factor(L, &s->cc);
	for (size_t k = 0; k < n && good; k++)
		good = s->pinv[((const int *)L->Perm)[k]] == (int)k;
	if (!good)
		return ctx->host->error(ctx, "the checkpoint's factor is corrupt (CHOLMOD rejects "
					"its structure, or its permutation)");
	/* fedge holds the 3 nv / 2 junctions a mesh can have at most */
	int nv = ctx->mesh->nv;
	if (vm_get(f, &s->ne, sizeof s->ne, 1) || s->ne < 0 || s->ne > 3 * nv / 2)
		return VM_EIO;
	if (vm_get(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	    vm_get(f, &s->lnz_fresh, sizeof s->lnz_fresh, 1) ||
	    vm_get(f, &s->lnz_order, sizeof s->lnz_order, 1) ||
	    vm_get(f, &s->refactorizations, sizeof s->refactorizations, 1))
		return VM_EIO;
	for (int e = 0; e < 2 * s->ne; e++)
		if (s->fedge[e] < 0 || s->fedge[e] >= nv)
			return ctx->host->error(ctx, "the checkpoint's junction %d has vertex %d "
						"(the mesh has %d)", e / 2, s->fedge[e], nv);
	s->lnz = factor_nnz(L);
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
