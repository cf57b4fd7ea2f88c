/* M v = f on the factor: both components at once; and the factor applied to a noise vector
 * (B z with M = B B'), what thermal forces need. */
#include <stdlib.h>

#include "../substrate.h"
#include "friction.h"

/* P M P' = L D L': gather f in the factor's order (x, y interleaved: one pass over L serves
 * both), solve L z = b, D w = z (folded into the forward pass), L' u = w, scatter.
 * Hand-written rather than cholmod_solve2: no permuted copies in between, and a row's x and
 * y are one two-lane vector, which halves the loads and stores of the inner loops that set
 * the pace. Each solve adds its predicted cost to the work the policy accounts (policy.c).
 * With eta = 0 M is diagonal: substrate friction, no factor at all.
 *
 * On several threads, by subtrees of the factor's elimination tree (parent of column j:
 * its first row below the diagonal; the rows of every column are sorted, as CHOLMOD and
 * every kernel here keep them): a subtree's rows receive only from its own columns, so the
 * subtrees go forward in parallel, each column's entries in rows above its subtree (its
 * deferred tail) waiting; then, in the serial order of the columns, the deferred tails and
 * the columns of the top. Backward the other way: the top first, then the subtrees. Each
 * row receives the same terms in the same order as in the serial pass: the solution has
 * the same bits for every number of threads (tests/test_physics.c, `refresh_threads`). */

/* whether owner[] (bins of whole subtrees, the top above them) is still a partition of the
 * tree parent[] into subtrees: a column's parent is in its bin or in the top */
static int still_subtrees(int n, const int *parent, const int *owner)
{
	for (int j = 0; j < n; j++)
		if (parent[j] >= 0 && owner[parent[j]] >= 0 && owner[parent[j]] != owner[j])
			return 0;
	return 1;
}

/* the partition of the columns for nb bins, made once per pattern, in s->spart: owner[j]
 * (bin or -1), tail[j] (the start of column j's deferred tail), each bin's columns in
 * increasing order in list[lptr[b] .. lptr[b + 1]), then the top's pass (the top's columns
 * and those with a deferred tail, increasing) to lptr[nb + 1]. The bins of the last
 * partition are kept while they are still whole subtrees of the factor's tree (a T1's
 * updates or a refresh on the kept ordering change the tree only here and there; any
 * such bins give the same bits, only the balance may drift until the tree moves), else
 * made anew (fr_subtrees). VM_OK or VM_ENOMEM. */
static int partition(fr_st *s, int nb)
{
	const cholmod_factor *L = s->L;
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	if (!s->spart && !(s->spart = malloc((4 * (size_t)n + 66) * sizeof(int))))
		return VM_ENOMEM;
	if (!s->sv && !(s->sv = malloc(((size_t)n + 1) * sizeof(vm_v2d))))
		return VM_ENOMEM;
	int *owner = s->spart, *tail = owner + n, *list = tail + n, *lptr = list + 2 * n;
	int *wk = malloc((5 * (size_t)n + 1) * sizeof(int)), *parent = wk + 3 * n;
	int *root = wk + 4 * n;
	double *own = malloc((2 * (size_t)n + 1) * sizeof(double));
	if (!wk || !own) {
		free(wk);
		free(own);
		return VM_ENOMEM;
	}
	for (int j = 0; j < n; j++) {
		parent[j] = Lnz[j] > 1 ? Li[Lp[j] + 1] : -1;
		own[j] = Lnz[j];
	}
	if (s->solve_bins != nb || !still_subtrees(n, parent, owner))
		fr_subtrees(n, parent, own, nb, owner, wk, own + n);
	/* each column's subtree root: rows above it are the deferred tail */
	for (int j = n - 1; j >= 0; j--) {
		if (owner[j] < 0)
			root[j] = -1;
		else if (parent[j] < 0 || owner[parent[j]] < 0)
			root[j] = j;
		else
			root[j] = root[parent[j]];
	}
	int *cnt = lptr; /* [nb + 2] */
	for (int b = 0; b <= nb + 1; b++)
		cnt[b] = 0;
	for (int j = 0; j < n; j++) {
		int end = Lp[j] + Lnz[j], q = end;
		if (owner[j] >= 0) {
			while (q > Lp[j] + 1 && Li[q - 1] > root[j])
				q--;
			cnt[owner[j]]++;
		}
		tail[j] = q;
		if (owner[j] < 0 || q < end)
			cnt[nb]++;
	}
	for (int b = 0, acc = 0; b <= nb; b++) {
		int c = cnt[b];
		cnt[b] = acc;
		acc += c;
	}
	for (int j = 0; j < n; j++) {
		if (owner[j] >= 0)
			list[cnt[owner[j]]++] = j;
		if (owner[j] < 0 || tail[j] < Lp[j] + Lnz[j])
			list[cnt[nb]++] = j;
	}
	for (int b = nb + 1; b > 0; b--)
		lptr[b] = cnt[b - 1];
	lptr[0] = 0;
	free(wk);
	free(own);
	s->solve_bins = nb;
	s->solve_gen = s->gen;
	return VM_OK;
}

typedef struct solve_job {
	fr_st *s;
	vm_v2d *b;
} solve_job;

/* bin k forward: its columns in increasing order, each up to its deferred tail, the value
 * before the pivot kept for the tail */
static void forward_bin(void *arg, int k)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *list = s->spart + 2 * s->n, *tail = s->spart + s->n;
	const int *lptr = list + 2 * s->n;
	const double *Lx = L->x;
	vm_v2d *restrict b = sj->b, *restrict sv = s->sv;
	for (int q = lptr[k]; q < lptr[k + 1]; q++) {
		int j = list[q], p = Lp[j], end = tail[j];
		vm_v2d bj = b[j];
		for (p++; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
		sv[j] = bj;
		b[j] = bj / Lx[Lp[j]];
	}
}

/* column j of L' u = w: row j from the rows below it, two sums of alternate entries */
static inline void backward_col(const int *Lp, const int *Li, const int *Lnz, const double *Lx,
				vm_v2d *restrict b, int j)
{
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

/* bin k backward: its columns in decreasing order, after the top's */
static void backward_bin(void *arg, int k)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	const int *list = s->spart + 2 * s->n, *lptr = list + 2 * s->n;
	for (int q = lptr[k + 1] - 1; q >= lptr[k]; q--)
		backward_col(L->p, L->i, L->nz, L->x, sj->b, list[q]);
}

/* the forward and backward passes on nb > 1 threads (the partition made) */
static void solve_parallel(fr_st *s, vm_v2d *restrict b, int nb)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz, *owner = s->spart;
	const int *tail = owner + s->n, *list = tail + s->n, *lptr = list + 2 * s->n;
	const double *Lx = L->x;
	solve_job sj = {s, b};
	fr_parallel(s, nb, forward_bin, &sj);
	for (int q = lptr[nb]; q < lptr[nb + 1]; q++) {
		int j = list[q], p = owner[j] >= 0 ? tail[j] : Lp[j] + 1, end = Lp[j] + Lnz[j];
		vm_v2d bj = owner[j] >= 0 ? s->sv[j] : b[j];
		for (; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
		if (owner[j] < 0)
			b[j] = bj / Lx[Lp[j]];
	}
	for (int q = lptr[nb + 1] - 1; q >= lptr[nb]; q--)
		if (owner[list[q]] < 0)
			backward_col(Lp, Li, Lnz, Lx, b, list[q]);
	fr_parallel(s, nb, backward_bin, &sj);
}

int fr_solve(void *s_, vm_ctx *ctx, const vm_eval *at, const double *f, double *v)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_velocity(m, s->c.xi, f, v);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	/* a row's (x, y) as one two-lane vector: one load, one multiply-add, one store */
	vm_v2d *restrict b = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		b[k] = (vm_v2d){f[2 * i], f[2 * i + 1]};
	}
	s->ctx = ctx; /* the run's threads, for this call */
	int nb = fr_threads(s), rc = VM_OK;
	nb = nb > 64 ? 64 : nb;
	if (nb > 1 && (s->solve_gen != s->gen || s->solve_bins != nb))
		rc = partition(s, nb);
	if (rc) {
		rc = ctx->host->error(ctx, VM_ENOMEM, "out of memory partitioning the factor for "
				      "%d threads", nb);
	} else if (nb > 1) {
		solve_parallel(s, b, nb);
	} else {
		for (int j = 0; j < n; j++) {
			int p = Lp[j], end = p + Lnz[j];
			vm_v2d bj = b[j];
			for (p++; p < end; p++)
				b[Li[p]] -= Lx[p] * bj;
			b[j] = bj / Lx[Lp[j]];
		}
		for (int j = n - 1; j >= 0; j--)
			backward_col(Lp, Li, Lnz, Lx, b, j);
	}
	s->ctx = NULL;
	if (rc)
		return rc;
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

/* B z for B = P' L D^(1/2) (so B B' = P' L D L' P = M), both components at once: z's
 * entries are independent, so which row of the factor each feeds does not matter; fixed
 * vertices get 0. One pass over L, the cost of half a solve. With eta = 0, sqrt(xi) z. */
int fr_noise(void *s_, vm_ctx *ctx, const vm_eval *at, const double *z, double *out)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_noise(m, s->c.xi, z, out);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, 0.5 * fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	vm_v2d *restrict y = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++)
		y[k] = (vm_v2d){0, 0};
	/* y = L w, w_j = sqrt(D_j) z_j: column j of L (unit diagonal) times w_j */
	for (int j = 0; j < n; j++) {
		int p = Lp[j], end = p + Lnz[j], i = s->pvert[j];
		vm_v2d w = sqrt(Lx[p]) * (vm_v2d){z[2 * i], z[2 * i + 1]};
		y[j] += w;
		for (p++; p < end; p++)
			y[Li[p]] += Lx[p] * w;
	}
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		out[2 * i] = y[k][0];
		out[2 * i + 1] = y[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		out[2 * s->fixedv[k]] = 0;
		out[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}
