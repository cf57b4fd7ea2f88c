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

/* Geometric nested dissection (FR_GEOMETRIC): the rows of M cut in two at the median of
 * their vertices' x or y, whichever the part spans more of; the separator the smallest set
 * of vertices that touches every junction across the cut (a minimum vertex cover of the
 * cut's bipartite graph, from a maximum matching: Koenig); each side cut again until a part
 * has FR_GEO_LEAF rows or fewer; then CAMD orders the whole pattern with each part and
 * separator a constraint set, children before parents (what CHOLMOD's nesdis does with
 * METIS's separators). The cuts cost O(n log n) and need no graph partitioner: a tissue is
 * a planar mesh whose vertices know where they are. Positions are wrapped into the box, so
 * the first cut of a periodic direction also cuts its seam, which the cover takes in
 * (neighbours across the seam are on the other side). Deterministic: the same mesh gives
 * the same permutation. */

typedef struct geo {
	const int *ap, *aj; /* the pattern, both triangles, no diagonal (CSR) */
	const double *xy;   /* [2n] each row's position */
	int *mark;          /* [n] 2 tag + side while a part is cut */
	int *mate;          /* [n] the matched row across the cut, -1 none (this cut's) */
	int *seen;          /* [n] visit stamps of the matching's searches */
	int *reach;         /* [n] tag: reached by an alternating path (Koenig) */
	int *cmem;          /* [n] constraint set of each row */
	int *tmp;           /* [n] scratch: the partition, the searches' stack */
	int tag, nset, stamp;
} geo;

/* reorder r[0 .. len) so that the k-th (from 0) by key xy[2 r + axis] is at k, none
 * before it larger, none after it smaller (Hoare's selection, median-of-three pivot) */
static void select_rows(int *r, int len, int k, const double *xy, int axis)
{
	int lo = 0, hi = len - 1;
	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;
		double a = xy[2 * r[lo] + axis], b = xy[2 * r[mid] + axis], c = xy[2 * r[hi] + axis];
		double piv = a < b ? (b < c ? b : a < c ? c : a) : (a < c ? a : b < c ? c : b);
		int i = lo, j = hi;
		while (i <= j) {
			while (xy[2 * r[i] + axis] < piv)
				i++;
			while (xy[2 * r[j] + axis] > piv)
				j--;
			if (i <= j) {
				int t = r[i];
				r[i++] = r[j];
				r[j--] = t;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			return;
	}
}

/* an augmenting path from row u of side 0 (Kuhn's search, depth first) */
static int augment(geo *g, int u, int other)
{
	for (int p = g->ap[u]; p < g->ap[u + 1]; p++) {
		int w = g->aj[p];
		if (g->mark[w] != other || g->seen[w] == g->stamp)
			continue;
		g->seen[w] = g->stamp;
		if (g->mate[w] < 0 || augment(g, g->mate[w], other)) {
			g->mate[w] = u;
			g->mate[u] = w;
			return 1;
		}
	}
	return 0;
}

/* Koenig: from the unmatched rows of side 0 along alternating paths (any junction across
 * to side 1, the matched one back); the reached rows of side 1 and the unreached rows of
 * side 0 with a junction across are a minimum cover */
static void alternate(geo *g, int u0, int other)
{
	int *stack = g->tmp, top = 0;
	g->reach[u0] = g->tag;
	stack[top++] = u0;
	while (top) {
		int u = stack[--top];
		for (int p = g->ap[u]; p < g->ap[u + 1]; p++) {
			int w = g->aj[p];
			if (g->mark[w] != other || g->reach[w] == g->tag)
				continue;
			g->reach[w] = g->tag;
			int x = g->mate[w];
			if (x >= 0 && g->reach[x] != g->tag) {
				g->reach[x] = g->tag;
				stack[top++] = x;
			}
		}
	}
}

/* whether row v of the part being cut has a junction across the cut */
static int across(const geo *g, int v)
{
	int other = g->mark[v] ^ 1;
	for (int p = g->ap[v]; p < g->ap[v + 1]; p++)
		if (g->mark[g->aj[p]] == other)
			return 1;
	return 0;
}

/* the constraint sets of the part r[0 .. len): its two sides' first, then its separator */
static void dissect(geo *g, int *r, int len)
{
	if (len <= 0)
		return;
	if (len <= FR_GEO_LEAF) {
		for (int i = 0; i < len; i++)
			g->cmem[r[i]] = g->nset;
		g->nset++;
		return;
	}
	double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
	for (int i = 0; i < len; i++)
		for (int k = 0; k < 2; k++) {
			double x = g->xy[2 * r[i] + k];
			lo[k] = x < lo[k] ? x : lo[k];
			hi[k] = x > hi[k] ? x : hi[k];
		}
	int axis = hi[1] - lo[1] > hi[0] - lo[0], h = len / 2, tag = ++g->tag;
	int side0 = 2 * tag, side1 = side0 + 1;
	select_rows(r, len, h, g->xy, axis);
	for (int i = 0; i < len; i++) {
		g->mark[r[i]] = side0 + (i >= h);
		g->mate[r[i]] = -1;
	}
	/* a maximum matching of the junctions across: greedy, then augmenting paths */
	for (int i = 0; i < h; i++)
		for (int p = g->ap[r[i]]; p < g->ap[r[i] + 1] && g->mate[r[i]] < 0; p++) {
			int w = g->aj[p];
			if (g->mark[w] == side1 && g->mate[w] < 0) {
				g->mate[w] = r[i];
				g->mate[r[i]] = w;
			}
		}
	for (int i = 0; i < h; i++)
		if (g->mate[r[i]] < 0 && across(g, r[i])) {
			g->stamp++;
			augment(g, r[i], side1);
		}
	for (int i = 0; i < h; i++)
		if (g->mate[r[i]] < 0 && g->reach[r[i]] != tag)
			alternate(g, r[i], side1);
	/* [side 0][side 1][separator] in tmp, each in r's order */
	int na = 0, nb = 0, ns = 0;
	for (int i = 0; i < len; i++) {
		int v = r[i], side = g->mark[v] & 1;
		int cut = side ? g->reach[v] == tag : g->reach[v] != tag && across(g, v);
		g->mate[v] = cut ? -2 : side; /* (the matching is done with) */
		ns += cut;
		na += !cut && !side;
		nb += !cut && side;
	}
	int pa = 0, pb = na, ps = na + nb;
	for (int i = 0; i < len; i++) {
		int v = r[i];
		g->tmp[g->mate[v] == -2 ? ps++ : g->mate[v] ? pb++ : pa++] = v;
	}
	memcpy(r, g->tmp, len * sizeof(int));
	dissect(g, r, na);
	dissect(g, r + na, nb);
	if (ns) {
		for (int i = na + nb; i < len; i++)
			g->cmem[r[i]] = g->nset;
		g->nset++;
	}
}

/* The geometric ordering of the pattern C (upper triangle) into perm[n], not yet
 * postordered. VM_OK or VM_ENOMEM. */
static int geometric(fr_st *s, const vm_mesh *m, cholmod_sparse *C, int *perm)
{
	int n = s->n;
	const int *Cp = C->p, *Ci = C->i;
	int *ap = calloc(n + 1, sizeof(int)), *aj = malloc(2 * (size_t)Cp[n] * sizeof(int) + 1);
	int *w = malloc(8 * (size_t)n * sizeof(int));
	double *xy = malloc(2 * (size_t)n * sizeof(double));
	int rc = VM_ENOMEM;
	if (!ap || !aj || !w || !xy)
		goto out;
	for (int j = 0; j < n; j++)
		for (int p = Cp[j]; p < Cp[j + 1]; p++)
			if (Ci[p] != j)
				ap[Ci[p] + 1]++, ap[j + 1]++;
	for (int j = 0; j < n; j++)
		ap[j + 1] += ap[j];
	int *fill = w;
	memcpy(fill, ap, n * sizeof(int));
	for (int j = 0; j < n; j++)
		for (int p = Cp[j]; p < Cp[j + 1]; p++)
			if (Ci[p] != j) {
				aj[fill[Ci[p]]++] = j;
				aj[fill[j]++] = Ci[p];
			}
	for (int j = 0; j < n; j++) {
		xy[2 * j] = m->x[2 * s->vert[j]];
		xy[2 * j + 1] = m->x[2 * s->vert[j] + 1];
	}
	geo g = {.ap = ap, .aj = aj, .xy = xy, .mark = w, .mate = w + n, .seen = w + 2 * n,
		 .reach = w + 3 * n, .cmem = w + 4 * n, .tmp = w + 5 * n};
	int *rows = w + 6 * n;
	for (int j = 0; j < n; j++) {
		rows[j] = j;
		g.mark[j] = g.seen[j] = g.reach[j] = 0;
	}
	dissect(&g, rows, n);
	rc = cholmod_camd(C, NULL, 0, g.cmem, perm, &s->cc) ? VM_OK : VM_ENOMEM;
out:
	free(ap);
	free(aj);
	free(w);
	free(xy);
	return rc;
}

/* A fill-reducing ordering (method: CHOLMOD_AMD, _METIS, _NESDIS or FR_GEOMETRIC) of
 * ordering_pattern() into perm[n], postordered. VM_OK or VM_ENOMEM. */
int fr_order(fr_st *s, const vm_mesh *m, int method, int *perm)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	if (!A)
		return VM_ENOMEM;
	int *given = NULL;
	if (method == FR_GEOMETRIC) {
		given = malloc(s->n * sizeof(int));
		if (!given || geometric(s, m, A, given)) {
			free(given);
			cholmod_free_sparse(&A, &s->cc);
			return VM_ENOMEM;
		}
	}
	/* (the analysis postorders the ordering, a given one too) */
	s->cc.method[0].ordering = given ? CHOLMOD_GIVEN : method;
	cholmod_factor *S = cholmod_analyze_p(A, given, NULL, 0, &s->cc);
	free(given);
	cholmod_free_sparse(&A, &s->cc);
	if (!S)
		return VM_ENOMEM;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return VM_OK;
}

/* CHOLMOD's nested dissection with its separator tree kept: perm[n] as fr_order's
 * CHOLMOD_NESDIS gives it (the same permutation), each row's set into cm[n] and each set's
 * parent into cp[n] (-1: a root; sets are numbered children before parents). Returns the
 * number of sets, or -1 without memory. */
int fr_order_tree(fr_st *s, const vm_mesh *m, int *perm, int *cm, int *cp)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	if (!A)
		return -1;
	int *nd = malloc(s->n * sizeof(int));
	long nsets = nd ? cholmod_nested_dissection(A, NULL, 0, nd, cp, cm, &s->cc) : -1;
	cholmod_factor *S = NULL;
	if (nsets > 0) {
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		S = cholmod_analyze_p(A, nd, NULL, 0, &s->cc);
	}
	free(nd);
	cholmod_free_sparse(&A, &s->cc);
	if (!S)
		return -1;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return (int)nsets;
}

/* A new ordering on a kept separator tree (cm, cp, nsets from fr_order_tree): a junction
 * between two sets neither of which is the other's ancestor (a T1 joined them) moves one of
 * its rows into the sets' lowest common ancestor, which keeps every other junction of the
 * row as it was (within a set and its ancestors); then CAMD on the constraints. cm is
 * updated. Returns the rows moved, or -1 without memory. */
int fr_order_kept_tree(fr_st *s, const vm_mesh *m, int *cm, const int *cp, int nsets, int *perm)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	int *depth = A ? malloc(nsets * sizeof(int)) : NULL, *given = malloc(s->n * sizeof(int));
	if (!depth || !given) {
		free(depth);
		free(given);
		cholmod_free_sparse(&A, &s->cc);
		return -1;
	}
	for (int c = nsets - 1; c >= 0; c--)
		depth[c] = cp[c] < 0 ? 0 : depth[cp[c]] + 1;
	const int *Ap = A->p, *Ai = A->i;
	int moved = 0;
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
				continue; /* (a < 0: two trees, two parts of the tissue) */
			cm[i] = a;
			moved++;
		}
	free(depth);
	int ok = cholmod_camd(A, NULL, 0, cm, given, &s->cc);
	cholmod_factor *S = NULL;
	if (ok) {
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		S = cholmod_analyze_p(A, given, NULL, 0, &s->cc);
	}
	free(given);
	cholmod_free_sparse(&A, &s->cc);
	if (!S)
		return -1;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return moved;
}
