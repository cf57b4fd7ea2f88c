/* The symbolic side of the factor: the permutation it is in, and the rows of L for M on it
 * found without arithmetic (the elimination tree, the column counts, each column's pattern).
 * A refresh counts first (refresh.c's caller knows the fill before any arithmetic and may
 * order anew instead), the supernodal pass needs the patterns before its arithmetic, and
 * the cost model counts the work on a candidate ordering (cost.c). */
#include <stdlib.h>

#include "friction.h"

/* the permutation perm[n] (position -> row of M) as the solves, updates and refreshes use
 * it: pinv (row -> position), pvert (position -> vertex) */
void fr_permute(fr_st *s, const int *perm)
{
	for (int k = 0; k < s->n; k++) {
		s->pinv[perm[k]] = k;
		s->pvert[k] = s->vert[perm[k]];
	}
}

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

/* pattern: row k's entries appended to their columns (the reach of M's row k, the parents
 * of the counts pass) */
static void pattern_row(fr_st *s, const vm_mesh *m, int k)
{
	int n = s->n, *parent = s->wk, *flag = parent + n, *Lp = s->L->p, *Li = s->L->i;
	int *Lnz = s->L->nz, v = s->pvert[k];
	flag[k] = k;
	for (int q = 0; q < m->vdeg[v]; q++) {
		int r = s->row[m->vnb[VM_MAXDEG * v + q]];
		for (int i = r >= 0 ? s->pinv[r] : n; i < k && flag[i] != k; i = parent[i]) {
			flag[i] = k;
			Li[Lp[i] + Lnz[i]++] = k;
		}
	}
}

typedef struct pattern_job {
	fr_st *s;
	const vm_mesh *m;
	const int *list, *lptr;
} pattern_job;

static void pattern_bin(void *arg, int b)
{
	const pattern_job *pj = arg;
	for (int q = pj->lptr[b]; q < pj->lptr[b + 1]; q++)
		pattern_row(pj->s, pj->m, pj->list[q]);
}

/* On several threads by subtrees of the elimination tree (subtrees.c): row k's reach lies
 * in k's subtree, so a subtree's rows go on its own thread in increasing order and the
 * top's after them (each above every subtree it reaches): each column gets its rows in
 * increasing order, the pattern the serial pass makes. */
void fr_pattern(fr_st *s, const vm_mesh *m)
{
	int n = s->n, nb = fr_threads(s);
	nb = nb > 64 ? 64 : nb;
	int *iw = nb > 1 ? malloc((5 * (size_t)n + 132) * sizeof(int)) : NULL;
	double *dw = iw ? malloc((2 * (size_t)n + 1) * sizeof(double)) : NULL;
	if (!dw) { /* one thread (or no memory for the partition: the serial pass) */
		free(iw);
		reach(s, m, 1);
		return;
	}
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	int *flag = s->wk + n, *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz;
	int *owner = iw, *list = iw + 4 * n, *lptr = iw + 5 * n;
	for (int j = 0; j < n; j++) {
		flag[j] = -1;
		Lnz[j] = 1;
		Li[Lp[j]] = j;
		dw[j] = cnt[j];
	}
	fr_subtrees(n, parent, dw, nb, owner, iw + n, dw + n);
	for (int b = 0; b <= nb + 1; b++)
		lptr[b] = 0;
	for (int k = 0; k < n; k++)
		lptr[(owner[k] < 0 ? nb : owner[k]) + 1]++;
	for (int b = 0; b <= nb; b++)
		lptr[b + 1] += lptr[b];
	int *fill = lptr + 66;
	for (int b = 0; b <= nb; b++)
		fill[b] = lptr[b];
	for (int k = 0; k < n; k++)
		list[fill[owner[k] < 0 ? nb : owner[k]]++] = k;
	pattern_job pj = {s, m, list, lptr};
	fr_parallel(s, nb, pattern_bin, &pj);
	for (int q = lptr[nb]; q < n; q++)
		pattern_row(s, m, list[q]);
	free(iw);
	free(dw);
}
