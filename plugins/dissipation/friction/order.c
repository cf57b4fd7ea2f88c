/* A new fill-reducing ordering, made for M together with the junctions that flip: those T1s
 * deleted lately (the ring that change.c keeps) and those a T1 on the shortest junctions
 * would make. Only the permutation: the factor on it comes from a refresh (refresh.c) or
 * CHOLMOD's factorization (refactorize.c), as the policy decides. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "friction.h"
#include "vmflow/t1.h"

static int adjacent(const vm_mesh *m, int a, int b)
{
	for (int q = 0; q < m->vdeg[a]; q++)
		if (m->vnb[VM_MAXDEG * a + q] == b)
			return 1;
	return 0;
}

/* the k-th smallest of x[0 .. n) (k from 0), reordering x: Hoare's selection, the
 * median of three as pivot; the same value a sort would put at k */
static double select_kth(double *x, int n, int k)
{
	int lo = 0, hi = n - 1;
	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;
		double a = x[lo], b = x[mid], c = x[hi];
		double piv = a < b ? (b < c ? b : a < c ? c : a) : (a < c ? a : b < c ? c : b);
		int i = lo, j = hi;
		while (i <= j) {
			while (x[i] < piv)
				i++;
			while (x[j] > piv)
				j--;
			if (i <= j) {
				double t = x[i];
				x[i++] = x[j];
				x[j--] = t;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			return x[k];
	}
	return x[k];
}

/* The junctions a T1 would make from the shortest FR_PROSPECT of the junctions that can
 * undergo one: for a-b, the pairs b-a1 and a-b2 (core/src/t1.c); into out[4 k], returns
 * the number of pairs, or -1 without memory. */
static int prospective(fr_st *s, const vm_mesh *m, int *out)
{
	double *len = malloc((m->ne + 1) * sizeof(double)), *pick = malloc((m->ne + 1) * sizeof(double));
	int k = (int)(FR_PROSPECT * m->ne), np = 0, nl = 0;
	if (!len || !pick) {
		free(len);
		free(pick);
		return -1;
	}
	for (int e = 0; e < m->ne; e++) {
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		len[e] = s->row[a] >= 0 && s->row[b] >= 0 ? d[0] * d[0] + d[1] * d[1] : HUGE_VAL;
		if (len[e] < HUGE_VAL)
			pick[nl++] = len[e];
	}
	if (k > nl)
		k = nl;
	if (k > 0) {
		double top = select_kth(pick, nl, k - 1);
		for (int e = 0; e < m->ne && np < 2 * k; e++) {
			vm_t1_cells cc;
			if (!(len[e] <= top) || vm_t1_blocked(m, e, &cc))
				continue;
			int a = m->edge[2 * e], b = m->edge[2 * e + 1];
			const int *v1 = vm_cell_verts(m, cc.c1), *v2 = vm_cell_verts(m, cc.c2);
			int n1 = m->cell_nv[cc.c1], n2 = m->cell_nv[cc.c2];
			int a1 = v1[(vm_cell_find(m, cc.c1, a) + n1 - 1) % n1];
			int b2 = v2[(vm_cell_find(m, cc.c2, b) + n2 - 1) % n2];
			out[2 * np] = b, out[2 * np + 1] = a1, np++;
			out[2 * np] = a, out[2 * np + 1] = b2, np++;
		}
	}
	free(len);
	free(pick);
	return np;
}

/* What an ordering is made for: the pattern of M with two kinds of junctions that are not
 * in it, those T1s deleted lately and those a T1 on one of the shortest junctions would
 * make. Near the flow threshold junctions flip back and forth (docs/physics.md): an
 * ordering made for one side of each flip gives far more fill on the other, and the flips
 * are too many and too fast for orderings to keep up (the 48 x 14 storm scene: 9.5k
 * entries fresh, 13-16k one step later on the kept ordering, so that a new ordering lasts
 * one step; at 200 x 200, 1.6M and 3.7M). Ordered for both sides, the fill of either
 * stays near that of a fresh ordering for as long as the storm lasts (10.8k). NULL if
 * CHOLMOD runs out of memory. */
static cholmod_sparse *ordering_pattern(fr_st *s, const vm_mesh *m)
{
	cholmod_sparse *A = fr_matrix(s, m);
	int k = (int)(FR_PROSPECT * m->ne) + 1;
	int *pro = A ? malloc(4 * (size_t)k * sizeof(int)) : NULL;
	int np = pro ? prospective(s, m, pro) : -1;
	cholmod_triplet *T = np >= 0 ? cholmod_allocate_triplet(s->n, s->n, s->hlen + np, 1,
								CHOLMOD_PATTERN, &s->cc)
				     : NULL;
	if (!T) {
		free(pro);
		cholmod_free_sparse(&A, &s->cc);
		return NULL;
	}
	int *Ti = T->i, *Tj = T->j, nt = 0;
	for (int q = 0; q < s->hlen + np; q++) {
		const int *ab = q < s->hlen ? s->hist + 2 * q : pro + 2 * (q - s->hlen);
		int i = s->row[ab[0]], j = s->row[ab[1]];
		if (i < 0 || j < 0 || adjacent(m, ab[0], ab[1]))
			continue; /* a fixed vertex (not in M), or a junction now (in M already) */
		Ti[nt] = i < j ? i : j;
		Tj[nt++] = i < j ? j : i;
	}
	free(pro);
	T->nnz = nt;
	cholmod_sparse *B = cholmod_triplet_to_sparse(T, nt, &s->cc);
	cholmod_sparse *C = B ? cholmod_add(A, B, NULL, NULL, 0, 1, &s->cc) : NULL;
	cholmod_free_triplet(&T, &s->cc);
	cholmod_free_sparse(&B, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	return C;
}

/* A fill-reducing ordering (method: CHOLMOD_AMD, _METIS or _NESDIS) of ordering_pattern()
 * into perm[n], postordered. VM_OK or VM_ENOMEM. */
int fr_order(fr_st *s, const vm_mesh *m, int method, int *perm)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	if (!A)
		return VM_ENOMEM;
	s->cc.method[0].ordering = method;
	cholmod_factor *S = cholmod_analyze(A, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	if (!S)
		return VM_ENOMEM;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return VM_OK;
}
