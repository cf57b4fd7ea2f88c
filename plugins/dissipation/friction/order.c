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

/* The separator tree of a nested dissection, kept (FR_TREE): each row's set tree_cm, each
 * set's parent tree_cp (-1: a root; children are numbered before their parents), from
 * CHOLMOD's nesdis on the pattern of the time. A T1 rewires a tissue within a few cells, so
 * the tree stays a good one as the tissue rewires, where the ordering made on it does not
 * (the 200 x 200 box: a fresh factor on a 100-step-old nesdis ordering has 1.7 times the
 * fill, one made on its tree, repaired, 1.03 times a new nesdis's). A new ordering on the
 * kept tree repairs it and orders by CAMD on its constraints: what nesdis does after METIS,
 * without METIS, which is two thirds of nesdis's cost. */

/* Repair: a junction between two sets neither of which is the other's ancestor (a T1
 * joined them) moves one of its rows into their lowest common ancestor, which keeps every
 * other junction of that row as it was (within a set and its ancestors). Returns the rows
 * moved. */
static int repair(fr_st *s, const cholmod_sparse *A, int *depth)
{
	int *cm = s->tree_cm, moved = 0;
	const int *cp = s->tree_cp, *Ap = A->p, *Ai = A->i;
	for (int c = s->tree_nsets - 1; c >= 0; c--)
		depth[c] = cp[c] < 0 ? 0 : depth[cp[c]] + 1;
	for (int j = 0; j < s->n; j++)
		for (int p = Ap[j]; p < Ap[j + 1]; p++) {
			int i = Ai[p], a = cm[i], b = cm[j];
			if (a == b)
				continue;
			while (depth[a] > depth[b])
				a = cp[a];
			while (depth[b] > depth[a])
				b = cp[b];
			while (a != b && a >= 0 && b >= 0)
				a = cp[a], b = cp[b];
			if (a < 0 || a == cm[i] || a == cm[j])
				continue; /* (a < 0: two trees, for two parts of the tissue) */
			cm[i] = a;
			moved++;
		}
	return moved;
}

/* FR_TREE's ordering of A into given[n] (not postordered): on the kept tree, repaired,
 * if there is one, else a new tree by nesdis (whose ordering it is). VM_OK or VM_ENOMEM. */
static int tree_order(fr_st *s, cholmod_sparse *A, int *given)
{
	if (s->tree_nsets > 0) {
		int *depth = malloc(s->tree_nsets * sizeof(int));
		if (!depth)
			return VM_ENOMEM;
		repair(s, A, depth);
		free(depth);
		return cholmod_camd(A, NULL, 0, s->tree_cm, given, &s->cc) ? VM_OK : VM_ENOMEM;
	}
	long nsets = cholmod_nested_dissection(A, NULL, 0, given, s->tree_cp, s->tree_cm, &s->cc);
	if (nsets <= 0)
		return VM_ENOMEM;
	s->tree_nsets = (int)nsets;
	return VM_OK;
}

/* A fill-reducing ordering (method: CHOLMOD_AMD, _METIS, _NESDIS or FR_TREE) of
 * ordering_pattern() into perm[n], postordered. FR_TREE orders on the kept separator tree
 * if there is one (s->tree_nsets > 0), repairing it; else it makes the tree by nesdis,
 * with nesdis's ordering. VM_OK or VM_ENOMEM. */
int fr_order(fr_st *s, const vm_mesh *m, int method, int *perm)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	if (!A)
		return VM_ENOMEM;
	int *given = NULL;
	if (method == FR_TREE) {
		given = malloc(s->n * sizeof(int));
		if (!given || tree_order(s, A, given)) {
			free(given);
			cholmod_free_sparse(&A, &s->cc);
			return VM_ENOMEM;
		}
	}
	/* (the analysis postorders the ordering, a given one too, as nesdis's own) */
	const int asked = given ? CHOLMOD_GIVEN : method; /* (given is freed below) */
	s->cc.method[0].ordering = asked;
	cholmod_factor *S = cholmod_analyze_p(A, given, NULL, 0, &s->cc);
	free(given);
	cholmod_free_sparse(&A, &s->cc);
	if (S && fr_ordering_fell_back(S, asked))
		cholmod_free_factor(&S, &s->cc);
	if (!S)
		return VM_ENOMEM;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return VM_OK;
}
