/* A step's T1s as a change of M, and the rank-1 updates of the factor that follow it. */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

typedef struct pair {
	int a, b;
} pair;

static int same(pair p, pair q)
{
	return (p.a == q.a && p.b == q.b) || (p.a == q.b && p.b == q.a);
}

/* One column of an update: up to four vertices with their coefficients. */
typedef struct fr_col {
	int v[4];
	double c[4];
	int n;
} fr_col;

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

static fr_col junction(pair p, double w)
{
	return (fr_col){{p.a, p.b}, {w, -w}, 2};
}

static int other(pair p, int v)
{
	return p.a == v ? p.b : p.b == v ? p.a : -1;
}

/* Split the net change of M into columns to add (up) and to take away (down). A T1 turns
 * junctions X-q1, Y-q2 into Y-q1, X-q2 and keeps every degree: with x = e_X - e_Y and
 * y = e_q1 - e_q2, M changes by eta (x y' + y x') = (eta/2) ((x+y)(x+y)' - (x-y)(x-y)'),
 * one column each way instead of two (the diagonal terms of the four junctions cancel).
 * Changes that do not form such a cycle go one junction per column. */
static int split(fr_st *s, pair *add, int na, pair *del, int nd, fr_col *up, int *nup, fr_col *down,
		 int *ndown)
{
	double w = sqrt(s->c.eta), h = sqrt(0.5 * s->c.eta);
	*nup = *ndown = 0;
	for (int i = 0; i < nd; i++) {
		int found = 0;
		/* del X-q1 (both ways round), add Y-q1, del Y-q2, add X-q2 */
		for (int o = 0; o < 2 && !found; o++) {
			int X = o ? del[i].b : del[i].a, q1 = other(del[i], X);
			for (int j = 0; j < na && !found; j++) {
				int Y = other(add[j], q1);
				if (Y < 0 || Y == X)
					continue;
				for (int k = 0; k < nd && !found; k++) {
					int q2 = k == i ? -1 : other(del[k], Y);
					if (q2 < 0 || q2 == q1)
						continue;
					for (int l = 0; l < na && !found; l++) {
						if (l == j || other(add[l], X) != q2)
							continue;
						up[(*nup)++] = (fr_col){{X, Y, q1, q2}, {h, -h, h, -h}, 4};
						down[(*ndown)++] = (fr_col){{X, Y, q1, q2}, {h, -h, -h, h}, 4};
						/* drop the four: larger index first */
						int a1 = j > l ? j : l, a2 = j > l ? l : j;
						add[a1] = add[--na];
						add[a2] = add[--na];
						int d1 = i > k ? i : k, d2 = i > k ? k : i;
						del[d1] = del[--nd];
						del[d2] = del[--nd];
						found = 1;
					}
				}
			}
		}
		if (found)
			i = -1; /* the lists changed: start over (they hold a few entries) */
	}
	int npair = *nup; /* up[q] and down[q] for q < npair: one T1 each */
	for (int j = 0; j < na; j++)
		up[(*nup)++] = junction(add[j], w);
	for (int j = 0; j < nd; j++)
		down[(*ndown)++] = junction(del[j], w);
	return npair;
}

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

/* L D L' + sigma w w' in place (Gill, Golub, Murray and Saunders' method C1, on the sparse
 * factor): w has nw distinct rows wi (the factor's order) with values wx. Column j of the
 * path takes p = w_j: d_j' = d_j + a p^2, then w_i -= p l_ij and l_ij += (a p / d_j') w_i
 * for every row i of the column, a *= d_j / d_j'; the path goes on at the column's first
 * row, where w is now nonzero. Fill: the rows of w still ahead are merged into the column
 * first (new entries start at 0; a column without room moves to the end of the factor,
 * cholmod_reallocate_column). The pattern stays chordal (each column's rows below its
 * first lie in that row's column), so once a column needs no new rows none further up the
 * path does: only the first few columns are merged. For a T1, whose two columns have the
 * same four rows, the downdate after the update adds no fill at all. Written here rather
 * than calling cholmod_updown: that spends most of its time (15 us per T1 step on the
 * 48 x 14 channel) on workspace and the symbolic pass, where this needs ~3 us. Returns 0
 * if a pivot is not positive or memory runs out (the caller factorizes anew). */
static int rank1(fr_st *s, const int *wi, const double *wx, const double *wx2, int nw,
		 double sigma, double sigma2)
{
	cholmod_factor *L = s->L;
	int *rows = s->wk, nrow = 0;
	double *w = s->wy, *w2 = s->wy2, a = sigma, a2 = sigma2;
	for (int q = 0; q < nw; q++) { /* sorted (at most four) */
		int at = nrow++;
		while (at > 0 && rows[at - 1] > wi[q]) {
			rows[at] = rows[at - 1];
			at--;
		}
		rows[at] = wi[q];
		w[wi[q]] += wx[q];
		if (wx2)
			w2[wi[q]] += wx2[q];
	}
	if (!nrow)
		return 1;
	int j = rows[0], merging = 1;
	/* rows[1 .. nrow-1]: the rows of w ahead of j, while they may still bring fill */
	memmove(rows, rows + 1, (nrow - 1) * sizeof(int));
	nrow--;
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
						return 0;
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
		double *Lx = L->x, p = w[j], g;
		w[j] = 0;
		if (!pivot(&Lx[p0], &a, p, &g))
			return 0;
		if (!wx2) {
			for (int q = p0 + 1; q < end; q++) {
				int i = Li[q];
				double wi_ = w[i] - p * Lx[q];
				w[i] = wi_;
				Lx[q] += g * wi_;
			}
		} else {
			/* the second column (same rows) on the column just updated by the first:
			 * what applying it after the first one along the whole path would do */
			double p2 = w2[j], g2;
			w2[j] = 0;
			if (!pivot(&Lx[p0], &a2, p2, &g2))
				return 0;
			for (int q = p0 + 1; q < end; q++) {
				int i = Li[q];
				double l = Lx[q], u = w[i] - p * l;
				l += g * u;
				double u2 = w2[i] - p2 * l;
				w[i] = u;
				w2[i] = u2;
				Lx[q] = l + g2 * u2;
			}
		}
		if (end == p0 + 1)
			break;
		j = Li[p0 + 1];
		if (merging) {
			nrow = end - p0 - 2;
			memcpy(rows, Li + p0 + 2, nrow * sizeof(int));
		}
	}
	return 1;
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

/* The factor after a step's T1s (ctx->t1_edges): updated, refreshed once the updates
 * have grown it by reanalyse_growth, or factorized anew if an update fails. */
int fr_update_t1s(fr_st *s, vm_ctx *ctx)
{
	const vm_mesh *m = ctx->mesh;
	/* what the step's T1s changed, net of junctions rewired and restored */
	int k = ctx->n_t1_edges;
	pair *add = malloc(k * sizeof(pair)), *del = malloc(k * sizeof(pair));
	fr_col *up = malloc(k * sizeof(fr_col)), *down = malloc(k * sizeof(fr_col));
	if (!add || !del || !up || !down) {
		free(add);
		free(del);
		free(up);
		free(down);
		return VM_ENOMEM;
	}
	int na = 0, nd = 0;
	for (int q = 0; q < k; q++) {
		int e = ctx->t1_edges[q];
		pair old = {s->fedge[2 * e], s->fedge[2 * e + 1]};
		pair now = {m->edge[2 * e], m->edge[2 * e + 1]};
		if (same(old, now))
			continue;
		del[nd++] = old;
		add[na++] = now;
		s->fedge[2 * e] = now.a;
		s->fedge[2 * e + 1] = now.b;
	}
	for (int i = 0; i < na; i++)
		for (int j = 0; j < nd; j++)
			if (same(add[i], del[j])) {
				add[i--] = add[--na];
				del[j] = del[--nd];
				break;
			}
	int nup, ndown, rc = VM_OK;
	int npair = split(s, add, na, del, nd, up, &nup, down, &ndown);
	if ((nup || ndown) && strcmp(s->c.update, "cholmod_updown") == 0) {
		cholmod_sparse *Cu = nup ? columns(s, up, nup) : NULL;
		cholmod_sparse *Cd = ndown ? columns(s, down, ndown) : NULL;
		int ok = (!nup || (Cu && cholmod_updown(1, Cu, s->L, &s->cc))) &&
			 (!ndown || (Cd && cholmod_updown(0, Cd, s->L, &s->cc)));
		cholmod_free_sparse(&Cu, &s->cc);
		cholmod_free_sparse(&Cd, &s->cc);
		s->lnz = fr_nnz(s->L);
		if (!ok || s->cc.status < CHOLMOD_OK || s->L->minor < s->L->n)
			rc = fr_factorize_anew(s, ctx, 0);
		else if (s->lnz > s->c.reanalyse_growth * s->lnz_fresh)
			rc = fr_refresh(s, ctx);
	} else if (nup || ndown) {
		/* updates first: every intermediate matrix stays positive definite */
		/* each T1's update and downdate in one pass; then lone junctions, updates
		 * first: every intermediate matrix is that of a valid tissue, or larger */
		int ok = 1;
		for (int q = 0; q < npair && ok; q++)
			ok = rank1_col(s, &up[q], &down[q], 1, -1);
		for (int q = npair; q < nup && ok; q++)
			ok = rank1_col(s, &up[q], NULL, 1, 0);
		for (int q = npair; q < ndown && ok; q++)
			ok = rank1_col(s, &down[q], NULL, -1, 0);
		if (!ok) {
			memset(s->wy, 0, s->n * sizeof(double));
			memset(s->wy2, 0, s->n * sizeof(double));
			rc = fr_factorize_anew(s, ctx, 0);
		} else if (s->lnz > s->c.reanalyse_growth * s->lnz_fresh) {
			rc = fr_refresh(s, ctx);
		}
	}
	free(add);
	free(del);
	free(up);
	free(down);
	return rc;
}
