/* A fresh factor on the kept ordering, in the factor's own storage. */
#include <string.h>

#include "friction.h"


/* Refresh the factor in place: factorize M anew with the factor's own permutation into
 * the factor's own storage, on the pattern that M needs now. Updates only ever add fill
 * (a downdate leaves zeros in place), and that pattern is a subset of what the updates
 * built up, so every column fits where it is: nothing is allocated and no symbolic
 * analysis runs. Row by row (up-looking): row k of L is the reach of M's column k in the
 * elimination tree, whose parents are found on the way; each row is appended to its
 * columns, which stay sorted. Returns 0 when a column does not fit or a pivot is not
 * positive (the caller then goes through CHOLMOD). Measured on the 48 x 14 channel: ~60 us
 * where cholmod_analyze_p and cholmod_factorize took ~0.4-0.9 ms, mostly allocation. */
static int refresh_in_place(fr_st *s, const vm_mesh *m)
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
int fr_refresh(fr_st *s, vm_ctx *ctx)
{
	if (!refresh_in_place(s, ctx->mesh)) {
		ctx->host->log(ctx, "the factor could not be refreshed in place; factorizing "
				    "anew through CHOLMOD");
		return fr_factorize_anew(s, ctx, 1);
	}
	s->lnz = s->lnz_fresh = fr_nnz(s->L);
	s->refactorizations++;
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	if (s->lnz_fresh > 1.2 * s->lnz_order)
		return fr_factorize_anew(s, ctx, 0);
	return VM_OK;
}
