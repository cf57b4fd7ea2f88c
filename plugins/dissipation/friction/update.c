/* Rank-1 updates and downdates of the factor by a step's change of M (change.c): the
 * numeric kernel of `update: updown` and of `auto`'s update steps, and the same change
 * through CHOLMOD's cholmod_updown (`update: cholmod_updown`, for comparison). What they
 * cost is predicted in cost.c; whether they run, the policy decides. */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* One column's pivot in method C1: d' = d + a p^2, g = a p / d', a *= d / d'. 0 if d' is
 * not positive (the updated matrix would not be positive definite). */
static int pivot(double *d, double *a, double p, double *g)
{
	double dn = *d + *a * p * p;
	if (!(dn > 0))
		return 0;
	*g = *a * p / dn;
	*a *= *d / dn;
	*d = dn;
	return 1;
}

/* column j's pivots for the path: p (and p2, the second lane) = w_j, which the path
 * then leaves; 0 if one is not positive */
static inline int pivots(cholmod_factor *L, vm_v2d *w, int j, double *a, double *a2, int two,
			 double *p, double *p2, double *g, double *g2)
{
	double *d = (double *)L->x + ((const int *)L->p)[j];
	*p = w[j][0];
	*p2 = w[j][1];
	w[j] = (vm_v2d){0, 0};
	return pivot(d, a, *p, g) && (!two || pivot(d, a2, *p2, g2));
}

/* row q of a column (row i = Li[q]): w_i -= p l_qi, l_qi += g w_i; with the second lane
 * (a T1's downdate) after the first */
static inline void row1(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, double p,
			double g)
{
	int i = Li[q];
	double x = w[i][0] - p * Lx[q];
	w[i][0] = x;
	Lx[q] += g * x;
}

static inline void row2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, double p,
			double g, double p2, double g2)
{
	int i = Li[q];
	vm_v2d wv = w[i];
	double l = Lx[q], u = wv[0] - p * l;
	l += g * u;
	double u2 = wv[1] - p2 * l;
	w[i] = (vm_v2d){u, u2};
	Lx[q] = l + g2 * u2;
}

/* two adjacent entries of L (their load and store, whatever their alignment) */
static inline vm_v2d load2(const double *x)
{
	vm_v2d v;
	memcpy(&v, x, sizeof v);
	return v;
}

static inline void store2(double *x, vm_v2d v)
{
	memcpy(x, &v, sizeof v);
}

/* Rows q0 .. q1 - 1 of a column, two rows to a vector op (the rows of a column are
 * distinct, so are their w's): each lane does row1's or row2's operations on its row, the
 * same numbers to the bit in half the instructions. */
static void rows1(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q0, int q1, double p,
		  double g)
{
	const vm_v2d P = {p, p}, G = {g, g};
	int q = q0;
	for (; q + 1 < q1; q += 2) {
		int i0 = Li[q], i1 = Li[q + 1];
		vm_v2d x = (vm_v2d){w[i0][0], w[i1][0]} - P * load2(Lx + q);
		w[i0][0] = x[0];
		w[i1][0] = x[1];
		store2(Lx + q, load2(Lx + q) + G * x);
	}
	if (q < q1)
		row1(Lx, w, Li, q, p, g);
}

/* rows q and q + 1 for row2's two lanes: the vectors hold the two rows' values of a lane */
static inline void pair2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, vm_v2d P,
			 vm_v2d G, vm_v2d P2, vm_v2d G2)
{
	int i0 = Li[q], i1 = Li[q + 1];
	vm_v2d a = w[i0], b = w[i1], l = load2(Lx + q);
	vm_v2d u = (vm_v2d){a[0], b[0]} - P * l;
	l += G * u;
	vm_v2d u2 = (vm_v2d){a[1], b[1]} - P2 * l;
	w[i0] = (vm_v2d){u[0], u2[0]};
	w[i1] = (vm_v2d){u[1], u2[1]};
	store2(Lx + q, l + G2 * u2);
}

static void rows2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q0, int q1, double p,
		  double g, double p2, double g2)
{
	const vm_v2d P = {p, p}, G = {g, g}, P2 = {p2, p2}, G2 = {g2, g2};
	int q = q0;
	for (; q + 3 < q1; q += 4) { /* four rows an iteration: 2% off the updates */
		pair2(Lx, w, Li, q, P, G, P2, G2);
		pair2(Lx, w, Li, q + 2, P, G, P2, G2);
	}
	if (q + 1 < q1) {
		pair2(Lx, w, Li, q, P, G, P2, G2);
		q += 2;
	}
	if (q < q1)
		row2(Lx, w, Li, q, p, g, p2, g2);
}

/* The next columns of a path start where nothing predicts them (the factor is in L2,
 * not L1): their first entries are asked for a column or two ahead. A hint only. */
static inline void prefetch_column(const cholmod_factor *L, int j)
{
	int p = ((const int *)L->p)[j];
	const double *x = (const double *)L->x + p;
	const int *i = (const int *)L->i + p;
	__builtin_prefetch(x);
	__builtin_prefetch(x + 8);
	__builtin_prefetch(i);
}

static inline void prefetch_path(const cholmod_factor *L, int j)
{
	prefetch_column(L, j);
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	if (Lnz[j] > 1)
		prefetch_column(L, Li[Lp[j] + 1]);
}

/* L D L' + sigma w w' in place (Gill, Golub, Murray and Saunders' method C1, on the sparse
 * factor): w has nw distinct rows wi (the factor's order) with values wx. Column j of the
 * path takes p = w_j: d_j' = d_j + a p^2, then w_i -= p l_ij and l_ij += (a p / d_j') w_i
 * for every row i of the column, a *= d_j / d_j'; the path goes on at the column's first
 * row, where w is now nonzero. Fill: the rows of w still ahead are merged into the column
 * first (new entries start at 0; a column without room moves to the end of the factor,
 * cholmod_reallocate_column). The pattern stays chordal (each column's rows below its
 * first lie in that row's column), so once a column needs no new rows none further up the
 * path does: only the first few columns are merged. With wx2 (a T1's downdate, sigma2, on
 * the same rows) the second column is applied on each column just updated by the first:
 * what applying it after the first along the whole path would do, in one pass. Written
 * here rather than calling cholmod_updown, which spends most of its time on workspace
 * and its symbolic pass for updates this small (update: cholmod_updown keeps it for
 * comparison). VM_OK, FR_PIVOT if a pivot is not positive, VM_ENOMEM. */
static int rank1(fr_st *s, const int *wi, const double *wx, const double *wx2, int nw,
		 double sigma, double sigma2)
{
	cholmod_factor *L = s->L;
	int *rows = s->wk, nrow = 0;
	/* the two columns as one two-lane vector per row: one load and one store each */
	vm_v2d *restrict w = s->ww;
	double a = sigma, a2 = sigma2;
	for (int q = 0; q < nw; q++) { /* sorted (at most four) */
		int at = nrow++;
		while (at > 0 && rows[at - 1] > wi[q]) {
			rows[at] = rows[at - 1];
			at--;
		}
		rows[at] = wi[q];
		w[wi[q]] += (vm_v2d){wx[q], wx2 ? wx2[q] : 0};
	}
	if (!nrow)
		return VM_OK;
	int j = rows[0], merging = 1;
	/* rows[1 .. nrow-1]: the rows of w ahead of j, while they may still bring fill */
	memmove(rows, rows + 1, (nrow - 1) * sizeof(int));
	nrow--;
	double p, p2, g, g2 = 0;
	if (!pivots(L, w, j, &a, &a2, wx2 != NULL, &p, &p2, &g, &g2))
		return FR_PIVOT;
	for (;;) {
		int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
		if (merging) {
			int p0 = Lp[j], r = Lnz[j] - 1, add = 0;
			const int *R = Li + p0 + 1;
			for (int k1 = 0, k2 = 0; k2 < nrow;) {
				if (k1 < r && R[k1] < rows[k2])
					k1++;
				else if (k1 < r && R[k1] == rows[k2])
					k1++, k2++;
				else
					add++, k2++;
			}
			if (add) {
				int need = Lnz[j] + add;
				if (need > Lp[((const int *)L->next)[j]] - p0) {
					if (!cholmod_reallocate_column(j, need, L, &s->cc))
						return VM_ENOMEM;
					Lp = L->p;
					Li = L->i;
					p0 = Lp[j];
				}
				double *Lx = L->x;
				/* merge from the back, in place */
				int i1 = r - 1, i2 = nrow - 1, out = p0 + r + add;
				while (i2 >= 0) {
					if (i1 >= 0 && Li[p0 + 1 + i1] >= rows[i2]) {
						if (Li[p0 + 1 + i1] == rows[i2])
							i2--;
						Li[out] = Li[p0 + 1 + i1];
						Lx[out--] = Lx[p0 + 1 + i1--];
					} else {
						Li[out] = rows[i2--];
						Lx[out--] = 0;
					}
				}
				Lnz[j] = need;
				s->lnz += add;
			} else {
				merging = 0;
			}
		}
		int p0 = Lp[j], end = p0 + Lnz[j];
		if (end == p0 + 1)
			break;
		/* the column's first row is the next column of the path: its w is final once
		 * that row is done, so the next pivots (a chain of divisions) are taken before
		 * the column's other rows, which do not need them, rather than after */
		double *Lx = L->x, pn, p2n, gn, g2n = 0;
		int jn = Li[p0 + 1];
		prefetch_path(L, jn);
		if (!wx2) {
			row1(Lx, w, Li, p0 + 1, p, g);
			if (!pivots(L, w, jn, &a, &a2, 0, &pn, &p2n, &gn, &g2n))
				return FR_PIVOT;
			rows1(Lx, w, Li, p0 + 2, end, p, g);
		} else {
			row2(Lx, w, Li, p0 + 1, p, g, p2, g2);
			if (!pivots(L, w, jn, &a, &a2, 1, &pn, &p2n, &gn, &g2n))
				return FR_PIVOT;
			rows2(Lx, w, Li, p0 + 2, end, p, g, p2, g2);
		}
		if (merging) {
			nrow = end - p0 - 2;
			memcpy(rows, Li + p0 + 2, nrow * sizeof(int));
		}
		j = jn, p = pn, p2 = p2n, g = gn, g2 = g2n;
	}
	return VM_OK;
}

/* A column of the update in the factor's order (row, value pairs), and with c2 (the
 * same vertices: a T1's downdate after its update) a second one along the same path. */
static int rank1_col(fr_st *s, const fr_col *c, const fr_col *c2, double sigma, double sigma2)
{
	int wi[4], nw = 0;
	double wx[4], wx2[4];
	for (int q = 0; q < c->n; q++) {
		int r = s->row[c->v[q]];
		if (r < 0)
			continue;
		wi[nw] = s->pinv[r];
		wx2[nw] = c2 ? c2->c[q] : 0;
		wx[nw++] = c->c[q];
	}
	return rank1(s, wi, wx, c2 ? wx2 : NULL, nw, sigma, sigma2);
}

/* Each T1's update and downdate in one pass; then lone junctions, updates first: every
 * intermediate matrix is that of a valid tissue, or larger. VM_OK, or FR_PIVOT or
 * VM_ENOMEM with the factor half updated (the caller factorizes anew) and the workspace
 * clean again. */
int fr_updown(fr_st *s, const fr_change *ch)
{
	int rc = VM_OK;
	s->updated++;
	for (int q = 0; q < ch->npair && !rc; q++)
		rc = rank1_col(s, &ch->up[q], &ch->down[q], 1, -1);
	for (int q = ch->npair; q < ch->nup && !rc; q++)
		rc = rank1_col(s, &ch->up[q], NULL, 1, 0);
	for (int q = ch->npair; q < ch->ndown && !rc; q++)
		rc = rank1_col(s, &ch->down[q], NULL, -1, 0);
	if (rc) /* a path cut short leaves its columns' w behind */
		memset(s->ww, 0, s->n * sizeof(vm_v2d));
	return rc;
}

/* n x k matrix of the columns, rows in the factor's order and sorted, fixed vertices
 * dropped (their rows are not in M). */
static cholmod_sparse *columns(fr_st *s, const fr_col *cl, int k)
{
	cholmod_sparse *C = cholmod_allocate_sparse(s->n, k, 4 * (size_t)k, 1, 1, 0, CHOLMOD_REAL,
						    &s->cc);
	if (!C)
		return NULL;
	int *Cp = C->p, *Ci = C->i, nz = 0;
	double *Cx = C->x;
	for (int j = 0; j < k; j++) {
		Cp[j] = nz;
		for (int q = 0; q < cl[j].n; q++) {
			int r = s->row[cl[j].v[q]];
			if (r < 0)
				continue;
			/* insertion into the column's sorted rows (at most four) */
			int p = s->pinv[r], at = nz;
			while (at > Cp[j] && Ci[at - 1] > p) {
				Ci[at] = Ci[at - 1];
				Cx[at] = Cx[at - 1];
				at--;
			}
			Ci[at] = p;
			Cx[at] = cl[j].c[q];
			nz++;
		}
	}
	Cp[k] = nz;
	return C;
}

/* The same change through CHOLMOD's cholmod_updown (for comparison): all updates, then all
 * downdates. VM_OK, FR_PIVOT or VM_ENOMEM (as fr_updown). */
int fr_cholmod_updown(fr_st *s, const fr_change *ch)
{
	s->updated++;
	cholmod_sparse *Cu = ch->nup ? columns(s, ch->up, ch->nup) : NULL;
	cholmod_sparse *Cd = ch->ndown ? columns(s, ch->down, ch->ndown) : NULL;
	int ok = (!ch->nup || (Cu && cholmod_updown(1, Cu, s->L, &s->cc))) &&
		 (!ch->ndown || (Cd && cholmod_updown(0, Cd, s->L, &s->cc)));
	int nomem = (ch->nup && !Cu) || (ch->ndown && !Cd) || s->cc.status == CHOLMOD_OUT_OF_MEMORY;
	cholmod_free_sparse(&Cu, &s->cc);
	cholmod_free_sparse(&Cd, &s->cc);
	s->lnz = fr_nnz(s->L);
	if (ok && s->cc.status >= CHOLMOD_OK && s->L->minor >= s->L->n)
		return VM_OK;
	return nomem ? VM_ENOMEM : FR_PIVOT;
}
