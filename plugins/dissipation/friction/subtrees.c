/* A fixed partition of an elimination tree into subtrees for the run's threads: the
 * supernodal refresh (supernodal.c) works on disjoint subtrees in parallel and on the
 * nodes above them (the top) after them (the solves choose theirs by their own predicted
 * work, solve.c). A node's value depends only
 * on its descendants, so the results do not depend on the partition: it only decides how
 * evenly the threads share the work. The bottom layer: calls nothing of the plugin's. */
#include <stdlib.h>

#include "friction.h"

/* a candidate subtree and its weight: the heavier first, ties by the lower index */
typedef struct by_weight {
	double w;
	int j;
} by_weight;

static int heavier_first(const void *a_, const void *b_)
{
	const by_weight *a = a_, *b = b_;
	if (a->w != b->w)
		return a->w > b->w ? -1 : 1;
	return (a->j > b->j) - (a->j < b->j);
}

/* Nodes 0 .. n-1 in topological order (parent[j] > j, -1 at a root) with weights own[]
 * into nb (1 .. 64) bins of whole subtrees: owner[j] is j's bin, or -1 for the top. The
 * subtree with the most weight is split (its root goes to the top, its children become
 * candidates; down a chain of only children at once) until the largest is at most an
 * eighth of a bin's share, or is a leaf, or the candidates are more than 1024; then the
 * candidates go to the bins, largest first (ties by the lower index), each to the bin
 * with the least weight so far. work: [3n] ints, sub: [n] doubles (each subtree's weight). */
void fr_subtrees(int n, const int *parent, const double *own, int nb, int *owner, int *work,
		 double *sub)
{
	int *kid = work, *sib = work + n, *cand = work + 2 * n, nc = 0;
	double total = 0;
	for (int j = 0; j < n; j++) {
		sub[j] = own[j];
		kid[j] = -1;
	}
	for (int j = 0; j < n; j++) {
		if (parent[j] >= 0)
			sub[parent[j]] += sub[j];
		else
			total += sub[j];
	}
	for (int j = n - 1; j >= 0; j--) {
		owner[j] = -1;
		if (parent[j] >= 0) {
			sib[j] = kid[parent[j]];
			kid[parent[j]] = j;
		} else {
			cand[nc++] = j;
		}
	}
	double limit = total / (8.0 * nb);
	for (;;) {
		int big = -1;
		for (int q = 0; q < nc; q++)
			if (big < 0 || sub[cand[q]] > sub[cand[big]])
				big = q;
		if (big < 0 || sub[cand[big]] <= limit || kid[cand[big]] < 0 || nc > 1024)
			break;
		int j = cand[big];
		cand[big] = cand[--nc];
		while (sib[kid[j]] < 0 && kid[kid[j]] >= 0 && sub[kid[j]] > limit)
			j = kid[j]; /* an only child: the chain goes to the top */
		for (int c = kid[j]; c >= 0; c = sib[c])
			cand[nc++] = c;
	}
	double load[64] = {0};
	by_weight *bw = malloc(((size_t)nc + 1) * sizeof *bw);
	if (bw) { /* sorted in n log n (the selection below is quadratic in ~1000 candidates) */
		for (int q = 0; q < nc; q++)
			bw[q] = (by_weight){sub[cand[q]], cand[q]};
		qsort(bw, nc, sizeof *bw, heavier_first);
		for (int q = 0; q < nc; q++)
			cand[q] = bw[q].j;
		free(bw);
	}
	for (int q = 0; q < nc; q++) {
		int big = q;
		for (int r = q + 1; !bw && r < nc; r++)
			if (sub[cand[r]] > sub[cand[big]] ||
			    (sub[cand[r]] == sub[cand[big]] && cand[r] < cand[big]))
				big = r;
		int j = cand[big], b = 0;
		cand[big] = cand[q];
		cand[q] = j;
		for (int r = 1; r < nb; r++)
			if (load[r] < load[b])
				b = r;
		load[b] += sub[j];
		owner[j] = b;
	}
	/* below a chosen root, its bin (a parent before its children) */
	for (int j = n - 1; j >= 0; j--)
		if (owner[j] < 0 && parent[j] >= 0 && owner[parent[j]] >= 0)
			owner[j] = owner[parent[j]];
}
