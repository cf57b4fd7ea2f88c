/* A numeric factorization of M on the factor's own ordering, into the factor's own storage:
 * no symbolic analysis through CHOLMOD and no allocation (unless the factor must grow).
 *
 * Three passes over P M P' (P the kept permutation), all row by row (up-looking): row k of
 * L is the reach of M's column k in the elimination tree, whose parents are found on the
 * way (Liu's row subtrees).
 *   1. counts: the column counts c_j of the fresh factor (O(nnz(L))), so its fill is known
 *      before any arithmetic: the policy may order anew instead (policy.c);
 *   2. layout: every column gets room for grow1 c_j + grow2 entries (CHOLMOD's slack for
 *      fill from later updates), columns in their natural order, the arrays grown when
 *      they are too small. Updates may have moved columns to the end of the storage
 *      (cholmod_reallocate_column); this puts them back in order, which the solves'
 *      memory traffic likes;
 *   3. numeric: each row's entries appended to their columns, sum_j c_j (c_j - 1) / 2
 *      multiply-adds in all; for large factors by supernodes instead (supernodal.c).
 * No allocation and no symbolic analysis when the storage fits, which is what makes a
 * refresh cheaper than CHOLMOD's analyse-and-factorize (docs/integrators.md). */
#include <string.h>

#include "friction.h"

/* The rows of L, row by row: row k is the reach in the elimination tree of M's row k (its
 * entries left of the diagonal and their ancestors below k), the parents found on the
 * way. pattern = 0 (pass 1): parents into wk[0, n), column counts into wk[4n, 5n),
 * returns nnz(L). pattern = 1 (after pass 2, with those parents): each column's rows into
 * the factor, sorted, and Lnz (the supernodal pass needs them before its arithmetic). */
static double reach(fr_st *s, const vm_mesh *m, int pattern)
{
	int n = s->n, *parent = s->wk, *flag = parent + n, *cnt = parent + 4 * n;
	int *Lp = pattern ? s->L->p : NULL, *Li = pattern ? s->L->i : NULL;
	int *Lnz = pattern ? s->L->nz : NULL; /* no factor yet when ordering methods compete */
	double nnz = n;
	for (int j = 0; j < n; j++) {
		flag[j] = -1;
		if (pattern) {
			Lnz[j] = 1;
			Li[Lp[j]] = j;
		} else {
			parent[j] = -1;
			cnt[j] = 1;
		}
	}
	for (int k = 0; k < n; k++) {
		int v = s->pvert[k];
		flag[k] = k;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			int i = r >= 0 ? s->pinv[r] : n;
			for (; i < k && flag[i] != k; i = parent[i]) {
				flag[i] = k;
				if (pattern) {
					Li[Lp[i] + Lnz[i]++] = k;
					continue;
				}
				if (parent[i] < 0)
					parent[i] = k;
				cnt[i]++;
				nnz++;
			}
		}
	}
	return nnz;
}

double fr_counts(fr_st *s, const vm_mesh *m)
{
	return reach(s, m, 0);
}

void fr_pattern(fr_st *s, const vm_mesh *m)
{
	reach(s, m, 1);
}

/* pass 2 */
static int layout(fr_st *s)
{
	cholmod_factor *L = s->L;
	int n = s->n;
	const int *cnt = s->wk + 4 * n;
	double g1 = s->cc.grow1 >= 1 ? s->cc.grow1 : 1;
	size_t g2 = s->cc.grow1 >= 1 ? s->cc.grow2 : 0, total = 0;
	int *Lp = L->p, *next = L->next, *prev = L->prev;
	for (int j = 0; j < n; j++) {
		size_t room = (size_t)(g1 * cnt[j]) + g2, most = (size_t)(n - j);
		room = room < most ? room : most;
		Lp[j] = (int)total;
		total += room > (size_t)cnt[j] ? room : (size_t)cnt[j];
	}
	if (total > L->nzmax && !cholmod_reallocate_factor((size_t)(1.2 * total), L, &s->cc))
		return VM_ENOMEM;
	/* CHOLMOD's list of columns in memory order: head n + 1, tail n, Lp[n] the start
	 * of the free space */
	Lp[n] = (int)total;
	for (int j = 0; j < n; j++) {
		next[j] = j + 1;
		prev[j] = j - 1;
	}
	prev[0] = n + 1;
	next[n + 1] = 0;
	prev[n + 1] = -1;
	next[n] = -1;
	prev[n] = n - 1;
	L->is_monotonic = 1;
	return VM_OK;
}

/* pass 3: 1, or 0 if a pivot is not positive */
static int numeric(fr_st *s, const vm_mesh *m)
{
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	double *Lx = L->x, *y = s->wy, eta = s->c.eta, xi = s->c.xi;
	int *parent = s->wk, *flag = parent + n, *pat = flag + n, *stack = pat + n;
	for (int j = 0; j < n; j++) {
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
				stack[len++] = i;
				flag[i] = k;
			}
			while (len > 0)
				pat[--top] = stack[--len];
		}
		/* the row's pattern in topological order: each entry is final when reached */
		for (int t = top; t < n; t++) {
			int i = pat[t], p0 = Lp[i], end = p0 + Lnz[i];
			double yi = y[i];
			y[i] = 0;
			for (int p = p0 + 1; p < end; p++)
				y[Li[p]] -= Lx[p] * yi;
			double lki = yi / Lx[p0];
			d -= lki * yi;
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

/* passes 2 and 3 after pass 1 found nnz(L) = lnz; CHOLMOD's analysis and factorization
 * if a pivot is not positive (and its error then) */
static int kept(fr_st *s, vm_ctx *ctx, double lnz)
{
	const vm_mesh *m = ctx->mesh;
	if (layout(s))
		return ctx->host->error(ctx, VM_EPLUGIN, "CHOLMOD could not grow the factor to %.0f entries", lnz);
	const int *cnt = s->wk + 4 * s->n;
	int ok = fr_use_supernodal(s, cnt) ? fr_numeric_supernodal(s, m) : numeric(s, m);
	if (ok < 0)
		return ctx->host->error(ctx, VM_ENOMEM, "out of memory refreshing the factor");
	if (!ok) {
		ctx->host->log(ctx, "a pivot of the refreshed factor is not positive; factorizing "
				    "anew through CHOLMOD");
		return fr_factorize_anew(s, ctx, 0);
	}
	memcpy(s->L->ColCount, s->wk + 4 * s->n, s->n * sizeof(int));
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->lnz = s->lnz_fresh = lnz;
	s->refresh_ns = fr_refresh_ns(s, s->wk + 4 * s->n);
	s->factorizations++;
	fr_count(s, ctx);
	return VM_OK;
}

/* profile: true: the time since w0 to the refreshes, and the summary brought up to date */
static int spent(fr_st *s, vm_ctx *ctx, double w0, int rc)
{
	if (s->c.profile) {
		s->tm_refresh += fr_clock() - w0;
		fr_count(s, ctx);
	}
	return rc;
}

int fr_refactor(fr_st *s, vm_ctx *ctx)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	return spent(s, ctx, w0, kept(s, ctx, fr_counts(s, ctx->mesh)));
}

int fr_refresh(fr_st *s, vm_ctx *ctx)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	double lnz = fr_counts(s, ctx->mesh);
	fr_work(s, FR_WORK_REFRESH, fr_refresh_ns(s, s->wk + 4 * s->n));
	if (fr_reorder_due(s, lnz)) {
		spent(s, ctx, w0, VM_OK);
		return fr_order(s, ctx, fr_next_method(s));
	}
	return spent(s, ctx, w0, kept(s, ctx, lnz));
}
