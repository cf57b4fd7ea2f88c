/* Measurement only, built with -DFR_REACH_PROBES (empty otherwise): how much of a refresh
 * (refresh.c) a refresh of its dirty columns alone could skip. fr_refresh calls
 * fr_reach_mark before its layout and fr_reach_report after its numeric pass; the friction
 * README, "How much of a refresh is dirty", has what they measured, bench/reach.py reads
 * their lines. */
#ifdef FR_REACH_PROBES
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* Measurement only (built with -DFR_REACH_PROBES): how much of a refresh a refresh of its
 * dirty columns alone could skip (the friction README, "How much of a refresh is dirty").
 * Column j of L is M's column j (rows j on) less the terms of the columns k with
 * L_jk != 0, all of them descendants of j in the elimination tree. Between two refreshes
 * on the same ordering, j is marked dirty (bit 1) when M's column j changed (its vertex's
 * free neighbours are others) or when it is an ancestor, in the new tree or in the old
 * one, of a dirty column: one sweep in increasing order, parents being later. An unmarked
 * column then has the old pattern and, in exact arithmetic, the old values (every column
 * that updates it, in either factor, is unmarked too). The old tree is needed: a column
 * that left j's subtree changes j without being in its new subtree. The paths' mark
 * (bit 2), the new tree's paths from the changed columns and from those whose parent or
 * count changed, is counted beside it. Each refresh prints one line to stderr, key=value,
 * compared with the last refresh's factor column by column (bench/reach.py reads them). */
typedef struct fr_reach {
	int n, nv, have;
	long refreshes, updates0;
	int *perm, *parent, *cnt; /* [n] the last refresh's */
	int *nb, *deg;            /* [VM_MAXDEG nv] free neighbours, sorted, -1 padded; [nv] */
	int *Lp, *Li;             /* [n + 1] its columns, compact, rows and values */
	double *Lx;
	size_t cap;
	/* this refresh: M's columns changed, parent or count changed; clean columns of the
	 * factor as it stands before the refresh (rank-1 updates since the last?) whose rows
	 * or bits are not the last refresh's */
	int changed, seeds, kept_differ;
} fr_reach;

void fr_reach_free(fr_st *s)
{
	fr_reach *r = s->reach;
	if (r) {
		free(r->perm);
		free(r->parent);
		free(r->cnt);
		free(r->nb);
		free(r->deg);
		free(r->Lp);
		free(r->Li);
		free(r->Lx);
		free(r);
	}
	free(s->dirty);
	s->reach = NULL;
	s->dirty = NULL;
}

/* vertex v's free neighbours' rows of M, sorted, -1 padded */
static void free_neighbours(const fr_st *s, const vm_mesh *m, int v, int *out)
{
	int k = 0;
	for (int q = 0; q < m->vdeg[v]; q++) {
		int r = s->row[m->vnb[VM_MAXDEG * v + q]], t = k;
		if (r < 0)
			continue;
		k++;
		for (; t > 0 && out[t - 1] > r; t--)
			out[t] = out[t - 1];
		out[t] = r;
	}
	for (; k < VM_MAXDEG; k++)
		out[k] = -1;
}

/* the marks, before the layout (the counts pass's parents and counts in wk); 0 if out of
 * memory (no line then) */
__attribute__((noinline)) int fr_reach_mark(fr_st *s, const vm_mesh *m)
{
	int n = s->n, nv = m->nv;
	fr_reach *r = s->reach;
	if (!r && !(r = s->reach = calloc(1, sizeof *r)))
		return 0;
	if (r->have && (r->n != n || r->nv != nv)) {
		fr_reach_free(s);
		return fr_reach_mark(s, m);
	}
	if (!r->perm) {
		r->n = n, r->nv = nv;
		r->perm = malloc(n * sizeof(int));
		r->parent = malloc(n * sizeof(int));
		r->cnt = malloc(n * sizeof(int));
		r->nb = malloc(VM_MAXDEG * (size_t)nv * sizeof(int));
		r->deg = malloc(nv * sizeof(int));
		r->Lp = malloc((n + 1) * sizeof(int));
		s->dirty = malloc(n);
		if (!r->perm || !r->parent || !r->cnt || !r->nb || !r->deg || !r->Lp || !s->dirty)
			return 0;
	}
	const int *parent = s->wk, *cnt = s->wk + 4 * n, *perm = s->L->Perm;
	unsigned char *d = s->dirty;
	int same = r->have && !memcmp(r->perm, perm, n * sizeof(int));
	r->changed = r->seeds = 0;
	memset(d, same ? 0 : 3, n);
	if (!same)
		return 1;
	for (int v = 0; v < nv; v++) {
		int nb[VM_MAXDEG];
		if (s->row[v] < 0)
			continue;
		free_neighbours(s, m, v, nb);
		if (m->vdeg[v] != r->deg[v] || memcmp(nb, r->nb + VM_MAXDEG * (size_t)v, sizeof nb)) {
			d[s->pinv[s->row[v]]] = 3;
			r->changed++;
		}
	}
	for (int j = 0; j < n; j++)
		if (parent[j] != r->parent[j] || cnt[j] != r->cnt[j]) {
			d[j] |= 2;
			r->seeds++;
		}
	for (int j = 0; j < n; j++) {
		if ((d[j] & 1) && parent[j] >= 0)
			d[parent[j]] |= 1;
		if ((d[j] & 1) && r->parent[j] >= 0)
			d[r->parent[j]] |= 1;
		if ((d[j] & 2) && parent[j] >= 0)
			d[parent[j]] |= 2;
	}
	/* what a refresh of the dirty columns alone would keep: the clean columns as they
	 * stand, after any rank-1 updates since the last refresh */
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	r->kept_differ = 0;
	for (int j = 0; j < n; j++)
		if (!(d[j] & 1))
			r->kept_differ += Lnz[j] != r->cnt[j] ||
					  memcmp(Li + Lp[j], r->Li + r->Lp[j], Lnz[j] * sizeof(int)) ||
					  memcmp(Lx + Lp[j], r->Lx + r->Lp[j], Lnz[j] * sizeof(double));
	return 1;
}

/* after the numeric pass: the marks counted and checked against the last refresh's factor,
 * one line, and this factor kept for the next */
__attribute__((noinline)) void fr_reach_report(fr_st *s, const vm_mesh *m, double lnz,
					     int supernodal)
{
	fr_reach *r = s->reach;
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *cnt = s->wk + 4 * s->n, *parent = s->wk;
	const double *Lx = L->x;
	const unsigned char *d = s->dirty;
	int n = s->n, same = r->have && !memcmp(r->perm, L->Perm, n * sizeof(int));
	if (same && supernodal && s->row_bins < 2 && s->pattern_path)
		fr_pattern_clean(s, m); /* (the same rows again: for callgrind's count) */
	/* columns, entries and multiply-adds: all, dirty, the paths' mark */
	double col[3] = {0}, nz[3] = {0}, fl[3] = {0};
	/* supernodes by kind (one column, 2 .. 15, 16 on): count, clean; their multiply-adds,
	 * clean; their entries, clean */
	double sn[3][6] = {{0}};
	int moved = 0, pat_differ = 0, bits_differ = 0, dirty_same = 0;
	double maxrel = 0;
	for (int j = 0; j < n; j++) {
		double c = cnt[j], f = 0.5 * c * (c - 1);
		for (int b = 0; b < 3; b++) {
			int on = b == 0 || (b == 1 ? d[j] & 1 : d[j] & 2);
			col[b] += on;
			nz[b] += on ? c : 0;
			fl[b] += on ? f : 0;
		}
		if (!same)
			continue;
		int equal = cnt[j] == r->cnt[j] &&
			    !memcmp(Li + Lp[j], r->Li + r->Lp[j], cnt[j] * sizeof(int));
		int bits = equal && !memcmp(Lx + Lp[j], r->Lx + r->Lp[j], cnt[j] * sizeof(double));
		if (d[j] & 1) {
			dirty_same += bits;
			continue;
		}
		pat_differ += !equal;
		bits_differ += equal && !bits;
		for (int q = 0; equal && q < cnt[j]; q++) {
			double a = Lx[Lp[j] + q], o = r->Lx[r->Lp[j] + q];
			double rel = o != 0 ? (a - o) / o : a;
			rel = rel < 0 ? -rel : rel;
			maxrel = rel > maxrel ? rel : maxrel;
		}
	}
	/* fundamental supernodes as supernodal.c makes them; a clean one is clean in its last
	 * column (the marks are closed towards the root); moved: a clean one that was not a
	 * supernode of the last refresh (its columns were split or joined otherwise) */
	for (int j = 0; j < n;) {
		int f = j;
		while (j + 1 < n && parent[j] == j + 1 && cnt[j + 1] == cnt[j] - 1)
			j++;
		int w = j - f + 1, k = w == 1 ? 0 : w < 16 ? 1 : 2, clean = !(d[j] & 1);
		double fs = 0, ns = 0;
		for (int c = f; c <= j; c++) {
			fs += 0.5 * (double)cnt[c] * (cnt[c] - 1);
			ns += cnt[c];
		}
		sn[k][0]++;
		sn[k][1] += clean;
		sn[k][2] += fs;
		sn[k][3] += clean ? fs : 0;
		sn[k][4] += ns;
		sn[k][5] += clean ? ns : 0;
		if (clean && same) {
			int was = 1;
			const int *op = r->parent, *oc = r->cnt;
			if (f > 0 && op[f - 1] == f && oc[f] == oc[f - 1] - 1)
				was = 0;
			for (int c = f; was && c < j; c++)
				was = op[c] == c + 1 && oc[c + 1] == oc[c] - 1;
			if (j + 1 < n && op[j] == j + 1 && oc[j + 1] == oc[j] - 1)
				was = 0;
			moved += !was;
		}
		j++;
	}
	fprintf(stderr,
		"fr_reach refresh=%ld same=%d updates=%ld supernodal=%d n=%d changed=%d seeds=%d "
		"dirty=%.0f dirty_paths=%.0f lnz=%.0f dirty_lnz=%.0f dirty_paths_lnz=%.0f "
		"flops=%.0f dirty_flops=%.0f dirty_paths_flops=%.0f",
		r->refreshes, same, s->acc.update_steps - r->updates0, supernodal, n, r->changed,
		r->seeds, col[1], col[2], lnz, nz[1], nz[2], fl[0], fl[1], fl[2]);
	static const char *kind[3] = {"col", "narrow", "wide"};
	for (int k = 0; k < 3; k++)
		fprintf(stderr, " sn_%s=%.0f clean_%s=%.0f flops_%s=%.0f clean_flops_%s=%.0f "
			"lnz_%s=%.0f clean_lnz_%s=%.0f", kind[k], sn[k][0], kind[k], sn[k][1],
			kind[k], sn[k][2], kind[k], sn[k][3], kind[k], sn[k][4], kind[k], sn[k][5]);
	fprintf(stderr, " clean_moved=%d clean_pattern_differ=%d clean_bits_differ=%d "
		"clean_maxrel=%.3g dirty_same_bits=%d kept_differ=%d\n", moved, pat_differ,
		bits_differ, maxrel, dirty_same, same ? r->kept_differ : 0);
	/* this factor for the next refresh */
	size_t tot = 0;
	for (int j = 0; j < n; j++)
		tot += cnt[j];
	if (tot > r->cap) {
		free(r->Li);
		free(r->Lx);
		r->Li = malloc(tot * sizeof(int));
		r->Lx = malloc(tot * sizeof(double));
		r->cap = r->Li && r->Lx ? tot : 0;
		if (!r->cap) {
			r->have = 0;
			return;
		}
	}
	for (int j = 0, p = 0; j < n; p += cnt[j++]) {
		r->Lp[j] = p;
		memcpy(r->Li + p, Li + Lp[j], cnt[j] * sizeof(int));
		memcpy(r->Lx + p, Lx + Lp[j], cnt[j] * sizeof(double));
	}
	memcpy(r->perm, L->Perm, n * sizeof(int));
	memcpy(r->parent, parent, n * sizeof(int));
	memcpy(r->cnt, cnt, n * sizeof(int));
	for (int v = 0; v < r->nv; v++) {
		r->deg[v] = m->vdeg[v];
		if (s->row[v] >= 0)
			free_neighbours(s, m, v, r->nb + VM_MAXDEG * (size_t)v);
	}
	r->have = 1;
	r->refreshes++;
	r->updates0 = s->acc.update_steps;
}
#else
typedef int fr_reach_none; /* (ISO C wants a translation unit to declare something) */
#endif
