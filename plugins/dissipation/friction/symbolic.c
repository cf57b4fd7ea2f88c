/* The symbolic side of the factor: the permutation it is in, and the rows of L for M on it
 * found without arithmetic (the elimination tree, the column counts, each column's pattern).
 * A refresh counts first (refresh.c's caller knows the fill before any arithmetic and may
 * order anew instead), the supernodal pass needs the patterns before its arithmetic, and
 * the cost model counts the work on a candidate ordering (cost.c). */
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

void fr_pattern(fr_st *s, const vm_mesh *m)
{
	reach(s, m, 1);
}
