/* M's entries for CHOLMOD (the analysis, CHOLMOD's factorization, an ordering's pattern) and
 * the counts of M and L that the cost model reads. The bottom layer: calls nothing of the
 * plugin's. */
#include <stdlib.h>

#include "friction.h"

double fr_nnz(const cholmod_factor *L)
{
	double s = 0;
	const int *nz = L->nz;
	for (size_t j = 0; j < L->n; j++)
		s += nz[j];
	return s;
}

/* M's upper triangle (column j holds rows i < j and the diagonal), sorted, in the rows of
 * M (unpermuted), its number of entries into s->mnz (what the cost model orders; T1s keep
 * it); NULL if CHOLMOD cannot allocate it. */
cholmod_sparse *fr_matrix(fr_st *s, const vm_mesh *m)
{
	int n = s->n;
	double eta = s->c.eta, xi = s->c.xi;
	int *cnt = calloc(n + 1, sizeof(int)), *fill = calloc(n, sizeof(int));
	cholmod_sparse *A = cnt && fill ? cholmod_allocate_sparse(n, n, (size_t)m->ne + n, 1, 1,
								  1, CHOLMOD_REAL, &s->cc)
					: NULL;
	if (!A) {
		free(cnt);
		free(fill);
		return NULL;
	}
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i >= 0 && j >= 0)
			cnt[i > j ? i : j]++;
	}
	int *Ap = A->p, *Ai = A->i;
	double *Ax = A->x;
	Ap[0] = 0;
	for (int j = 0; j < n; j++)
		Ap[j + 1] = Ap[j] + cnt[j] + 1;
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
	s->mnz = Ap[n];
	cholmod_sort(A, &s->cc);
	return A;
}
