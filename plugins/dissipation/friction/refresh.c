/* A numeric factorization of M on the factor's own ordering, into the factor's own storage:
 * no symbolic analysis through CHOLMOD and no allocation (unless the factor must grow).
 * `update: refresh` is this at every step with T1s.
 *
 * Three passes over P M P' (P the kept permutation), all row by row (up-looking): row k of
 * L is the reach of M's column k in the elimination tree, whose parents are found on the
 * way (Liu's row subtrees).
 *   1. counts (symbolic.c, by the caller): the column counts c_j of the fresh factor
 *      (O(nnz(L))), so its fill is known before any arithmetic: the policy may order anew
 *      instead (policy.c);
 *   2. layout: every column gets room for grow1 c_j + grow2 entries (CHOLMOD's slack for
 *      fill from later updates; none in a refresh by supernodes that no update followed:
 *      symbolic.c, room_of), columns in their natural order, the arrays grown when
 *      they are too small. Updates may have moved columns to the end of the storage
 *      (cholmod_reallocate_column); this puts them back in order, which the solves'
 *      memory traffic likes;
 *   3. numeric: each row's entries appended to their columns, sum_j c_j (c_j - 1) / 2
 *      multiply-adds in all; for large factors by supernodes instead (supernodal.c).
 * No allocation and no symbolic analysis when the storage fits, which is what makes a
 * refresh cheaper than CHOLMOD's analyse-and-factorize (docs/integrators.md). */
#include <string.h>

#include "friction.h"

/* A factor with no entries yet on perm (method: how perm was made), for the first refresh
 * on a new ordering to fill (layout() sizes it); any factor before is freed. VM_OK or
 * VM_ENOMEM. */
int fr_refresh_storage(fr_st *s, const int *perm, int method)
{
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
	s->L = cholmod_allocate_factor(s->n, &s->cc);
	if (!s->L || !cholmod_change_factor(CHOLMOD_REAL, 0, 0, 0, 1, s->L, &s->cc))
		return VM_ENOMEM;
	memcpy(s->L->Perm, perm, s->n * sizeof(int));
	s->L->ordering = method;
	s->last_super = 0; /* (no room for the one pass: the refresh counts first) */
	fr_permute(s, perm);
	return VM_OK;
}

/* pass 3: VM_OK, or FR_PIVOT if a pivot is not positive */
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
			return FR_PIVOT;
		Li[Lp[k]] = k;
		Lx[Lp[k]] = d;
	}
	return VM_OK;
}


/* Passes 2 and 3, after pass 1 (fr_counts) found nnz(L) = lnz with the column counts in
 * wk[4n, 5n), or after fr_counts_laid() has done pass 2's layout and rows with it
 * (s->laid): the factor of M on the kept ordering, by supernodes or column by column.
 * VM_OK (the factor is M's: its counts, nnz and junctions up to date), FR_PIVOT (a pivot is
 * not positive; the factor is garbage) or VM_ENOMEM. */
int fr_refresh(fr_st *s, const vm_mesh *m, double lnz, int supernodal)
{
#ifdef FR_REACH_PROBES
	int probe = fr_reach_mark(s, m);
#endif
	int laid = s->laid;
	s->laid = 0;
	s->laid_runs += laid;
	s->last_super = supernodal;
	/* a refresh by columns after the one pass lays out again: that pass gave no room
	 * (symbolic.c, room_of), and the pass by columns writes its own rows */
	if ((!laid || !supernodal) && fr_layout(s))
		return VM_ENOMEM;
	int rc;
	if (supernodal) {
		if (!laid) { /* the supernodal pass needs the rows before its arithmetic, and M */
			fr_pattern(s, m);
			fr_gather(s, m);
		}
		rc = fr_numeric_supernodal(s);
	} else {
		rc = numeric(s, m);
	}
	if (rc)
		return rc;
#ifdef FR_REACH_PROBES
	if (probe)
		fr_reach_report(s, m, lnz, supernodal);
#endif
	s->updated = 0; /* (the next layout leaves no room unless updates follow) */
	memcpy(s->L->ColCount, s->wk + 4 * s->n, s->n * sizeof(int));
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->ne = m->ne;
	s->lnz = lnz;
	return VM_OK;
}
