/* The numeric pass of a refresh for large factors: left-looking supernodal LDL', written
 * into the simplicial storage that the solves and the rank-1 updates use; on the run's
 * threads by independent subtrees, the same bits for every number of threads.
 *
 * Nested dissection puts most of the work of a large factor in the dense columns of the
 * separators (200 x 200 box: 90% of the multiply-adds in supernodes at least 16 columns
 * wide). The up-looking pass (refresh.c) does them one entry at a time, reading each
 * column again for every row of it: bound by memory. Here a supernode J (columns f .. l
 * with the same rows below l, T_J) is assembled in a dense panel W (rows R_J = f .. l,
 * T_J), every earlier supernode K whose rows reach J subtracts L_K D_K L_K' on those rows
 * as one dense product, the panel is factorized in place and copied back into its columns.
 *
 * In the simplicial storage column f + t of a supernode keeps rows f + t .. l and T: its
 * tail starts (w - t) entries after its diagonal, so the supernode's tail is a dense block
 * whose columns lie apart. Column patterns come first, from the same reach in the
 * elimination tree as the up-looking pass but without arithmetic (symbolic.c, which the
 * caller runs first).
 *
 * The order of the sums. Which K update J, and in which order, is the schedule: K moves
 * on to the supernode holding its next row after each J it updates (Head/Next lists, the
 * classic left-looking bookkeeping), and the lists depend on the pattern only, so they are
 * walked once without arithmetic (schedule(), by the same subtrees on the threads) and
 * each J then applies its updates in that order. J's value depends only on its
 * descendants in the supernodal elimination tree: disjoint subtrees (a fixed partition,
 * fr_subtrees()) are factorized on the threads in any order, then the supernodes above
 * them (the top separators) in order. Every entry is the same
 * sum in the same order whatever the threads and the partition: the factor has the same
 * bits for 1, 2 or 64 threads (tests/test_physics.c, `refresh_threads`). */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

typedef double v4d __attribute__((vector_size(32)));

/* four adjacent doubles, whatever their alignment (macros: a function returning a v4d
 * would pass it differently in the two clones) */
#define ld4(x) ({ \
	v4d v_; \
	memcpy(&v_, (x), sizeof v_); \
	v_; \
})
#define st4(x, v) do { \
	v4d s_ = (v); \
	memcpy((x), &s_, sizeof s_); \
} while (0)

/* W -= A B on the lower part, as J's panel receives an earlier supernode's update: A's
 * column t (A[t], m1 rows) is column t of L_K from K's first row in J on, B (k x m2, ld
 * k) is D_K L_K' on J's columns; C = A B's column b goes to W's column off[b] / nr
 * (W + off[b]), row a to row map[a] (map[a] = map[0] + a when dense), rows a >= b only.
 * Each entry of A B is sum_t A[t][a] B[t, b] by terms in groups of four, ((a0 b0 + a1 b1) +
 * a2 b2) + a3 b3, added in order to a sum from 0, the rest one by one, and subtracted
 * from W once: the clones compute the same sums in the same order (no FMA, no
 * reassociation), so the factor does not depend on the CPU's vector width. Register
 * blocks of four rows by four columns: each load of A feeds four columns. */
__attribute__((target_clones("avx2", "default"))) static void
gemm_sub(int m1, int m2, int k, const double *const *restrict A, const double *restrict B,
	 double *restrict W, const size_t *restrict off, const int *restrict map, int dense)
{
	int b0 = 0;
	for (; b0 + 3 < m2; b0 += 4) {
		const double *y0 = B + (size_t)k * b0, *y1 = y0 + k, *y2 = y1 + k, *y3 = y2 + k;
		double *w0 = W + off[b0], *w1 = W + off[b0 + 1], *w2 = W + off[b0 + 2],
		       *w3 = W + off[b0 + 3];
		int a = b0;
		for (; a + 3 < m1; a += 4) {
			v4d c0 = {0, 0, 0, 0}, c1 = c0, c2 = c0, c3 = c0;
			int t = 0;
			for (; t + 3 < k; t += 4) {
				v4d x0 = ld4(A[t] + a), x1 = ld4(A[t + 1] + a);
				v4d x2 = ld4(A[t + 2] + a), x3 = ld4(A[t + 3] + a);
				c0 += x0 * y0[t] + x1 * y0[t + 1] + x2 * y0[t + 2] + x3 * y0[t + 3];
				c1 += x0 * y1[t] + x1 * y1[t + 1] + x2 * y1[t + 2] + x3 * y1[t + 3];
				c2 += x0 * y2[t] + x1 * y2[t + 1] + x2 * y2[t + 2] + x3 * y2[t + 3];
				c3 += x0 * y3[t] + x1 * y3[t + 1] + x2 * y3[t + 2] + x3 * y3[t + 3];
			}
			for (; t < k; t++) {
				v4d x0 = ld4(A[t] + a);
				c0 += x0 * y0[t];
				c1 += x0 * y1[t];
				c2 += x0 * y2[t];
				c3 += x0 * y3[t];
			}
			if (dense && a >= b0 + 3) {
				int r = map[0] + a;
				st4(w0 + r, ld4(w0 + r) - c0);
				st4(w1 + r, ld4(w1 + r) - c1);
				st4(w2 + r, ld4(w2 + r) - c2);
				st4(w3 + r, ld4(w3 + r) - c3);
				continue;
			}
			for (int q = 0; q < 4; q++) { /* (rows a + q >= column b0 + c only) */
				int r = map[a + q], aq = a + q - b0;
				w0[r] -= c0[q];
				if (aq >= 1)
					w1[r] -= c1[q];
				if (aq >= 2)
					w2[r] -= c2[q];
				if (aq >= 3)
					w3[r] -= c3[q];
			}
		}
		for (; a < m1; a++) { /* the last rows, one by one: the same sums */
			double c[4] = {0, 0, 0, 0};
			const double *y[4] = {y0, y1, y2, y3};
			for (int q = 0; q < 4; q++) {
				int t = 0;
				for (; t + 3 < k; t += 4)
					c[q] += A[t][a] * y[q][t] + A[t + 1][a] * y[q][t + 1] +
						A[t + 2][a] * y[q][t + 2] +
						A[t + 3][a] * y[q][t + 3];
				for (; t < k; t++)
					c[q] += A[t][a] * y[q][t];
			}
			int r = map[a], aq = a - b0;
			w0[r] -= c[0];
			if (aq >= 1)
				w1[r] -= c[1];
			if (aq >= 2)
				w2[r] -= c[2];
			if (aq >= 3)
				w3[r] -= c[3];
		}
	}
	for (; b0 < m2; b0++) { /* the last columns, one by one */
		const double *y0 = B + (size_t)k * b0;
		double *w0 = W + off[b0];
		int a = b0;
		for (; a + 3 < m1; a += 4) {
			v4d c0 = {0, 0, 0, 0};
			int t = 0;
			for (; t + 3 < k; t += 4)
				c0 += ld4(A[t] + a) * y0[t] + ld4(A[t + 1] + a) * y0[t + 1] +
				      ld4(A[t + 2] + a) * y0[t + 2] + ld4(A[t + 3] + a) * y0[t + 3];
			for (; t < k; t++)
				c0 += ld4(A[t] + a) * y0[t];
			if (dense) {
				int r = map[0] + a;
				st4(w0 + r, ld4(w0 + r) - c0);
			} else {
				for (int q = 0; q < 4; q++)
					w0[map[a + q]] -= c0[q];
			}
		}
		for (; a < m1; a++) {
			double c = 0;
			int t = 0;
			for (; t + 3 < k; t += 4)
				c += A[t][a] * y0[t] + A[t + 1][a] * y0[t + 1] +
				     A[t + 2][a] * y0[t + 2] + A[t + 3][a] * y0[t + 3];
			for (; t < k; t++)
				c += A[t][a] * y0[t];
			w0[map[a]] -= c;
		}
	}
}

/* The panel (nr rows, w columns, leading dimension nr) factorized in place, L D L' of its
 * lower part, and copied back into the factor's columns f .. f + w - 1 (Lx at x[c]): the
 * pivot d_c at row c of column c, l_ac = w_ac / d_c below it. Entry (a, c') receives
 * w_ac' -= l_ac (l_c'c d_c) for c = 0 .. c' - 1 in that order, then the division by its
 * pivot: the right-looking order, by blocks of four columns that first take the updates
 * of every column before them with four columns of rows in registers (each load of l_c
 * feeds four columns), then factorize themselves. The same operations on the same
 * numbers in the same order as one column at a time. Rows 0 .. rows - 1 only (rows = nr:
 * the whole panel; rows = w: its diagonal block, panel_rows() doing the rest). F: [4w]
 * workspace. The first column whose pivot is not positive, or w. */
__attribute__((target_clones("avx2", "default"))) static int
panel_factor(double *restrict W, int nr, int rows, int w, double *restrict F,
	     double *const *restrict x)
{
	for (int c2 = 0; c2 < w; c2 += 4) {
		int nbk = w - c2 < 4 ? w - c2 : 4;
		double *x0 = W + (size_t)nr * c2;
		for (int c = 0; c < c2; c++) { /* f = l_c'c d_c for the block's columns c' */
			const double *lc = W + (size_t)nr * c;
			for (int i = 0; i < nbk; i++)
				F[4 * c + i] = lc[c2 + i] * lc[c];
		}
		if (nbk == 4 && c2 > 0) {
			double *x1 = x0 + nr, *x2 = x1 + nr, *x3 = x2 + nr;
			int a = c2; /* (rows above a column's diagonal get values nothing reads) */
			for (; a + 3 < rows; a += 4) {
				v4d X0 = ld4(x0 + a), X1 = ld4(x1 + a);
				v4d X2 = ld4(x2 + a), X3 = ld4(x3 + a);
				for (int c = 0; c < c2; c++) {
					v4d l = ld4(W + (size_t)nr * c + a);
					const double *f = F + 4 * c;
					X0 -= l * f[0];
					X1 -= l * f[1];
					X2 -= l * f[2];
					X3 -= l * f[3];
				}
				st4(x0 + a, X0);
				st4(x1 + a, X1);
				st4(x2 + a, X2);
				st4(x3 + a, X3);
			}
			for (; a < rows; a++)
				for (int c = 0; c < c2; c++) {
					double l = W[(size_t)nr * c + a];
					const double *f = F + 4 * c;
					x0[a] -= l * f[0];
					x1[a] -= l * f[1];
					x2[a] -= l * f[2];
					x3[a] -= l * f[3];
				}
		} else {
			for (int i = 0; i < nbk; i++) {
				double *xi = x0 + (size_t)nr * i;
				for (int c = 0; c < c2; c++) {
					const double *lc = W + (size_t)nr * c;
					double f = F[4 * c + i];
					for (int a = c2 + i; a < rows; a++)
						xi[a] -= lc[a] * f;
				}
			}
		}
		for (int c = c2; c < c2 + nbk; c++) { /* the block itself, right-looking */
			double *lc = W + (size_t)nr * c, d = lc[c];
			if (!(d > 0))
				return c;
			for (int a = c + 1; a < rows; a++)
				lc[a] /= d;
			for (int c3 = c + 1; c3 < c2 + nbk; c3++) {
				double f = lc[c3] * d, *xc = W + (size_t)nr * c3;
				for (int a = c3; a < rows; a++)
					xc[a] -= lc[a] * f;
			}
			x[c][0] = d;
			memcpy(x[c] + 1, lc + c + 1, (rows - c - 1) * sizeof(double));
		}
	}
	return w;
}


/* Rows a_lo .. a_hi - 1 (all below the diagonal block, a_lo >= w) of the panel whose
 * diagonal block panel_factor() has factorized, with its multipliers Ff[c w + c'] =
 * l_c'c d_c: each row's entries receive the operations panel_factor() gives them on the
 * whole panel, in the same order (rows below the diagonal block depend only on their own
 * row and on that block), and go into the factor's columns x[c]. */
__attribute__((target_clones("avx2", "default"))) static void
panel_rows(double *restrict W, int nr, int w, int a_lo, int a_hi, const double *restrict Ff,
	   double *const *restrict x)
{
	for (int c2 = 0; c2 < w; c2 += 4) {
		int nbk = w - c2 < 4 ? w - c2 : 4, a = a_lo;
		double *x0 = W + (size_t)nr * c2;
		if (nbk == 4) {
			double *x1 = x0 + nr, *x2 = x1 + nr, *x3 = x2 + nr;
			const double *f0 = Ff + (size_t)w * c2, *f1 = f0 + w, *f2 = f1 + w;
			double d0 = x0[c2], d1 = x1[c2 + 1], d2 = x2[c2 + 2], d3 = x3[c2 + 3];
			for (; a + 3 < a_hi; a += 4) {
				v4d X0 = ld4(x0 + a), X1 = ld4(x1 + a);
				v4d X2 = ld4(x2 + a), X3 = ld4(x3 + a);
				for (int c = 0; c < c2; c++) {
					v4d l = ld4(W + (size_t)nr * c + a);
					const double *f = Ff + (size_t)w * c + c2;
					X0 -= l * f[0];
					X1 -= l * f[1];
					X2 -= l * f[2];
					X3 -= l * f[3];
				}
				X0 = X0 / d0;
				X1 -= X0 * f0[c2 + 1];
				X2 -= X0 * f0[c2 + 2];
				X3 -= X0 * f0[c2 + 3];
				X1 = X1 / d1;
				X2 -= X1 * f1[c2 + 2];
				X3 -= X1 * f1[c2 + 3];
				X2 = X2 / d2;
				X3 -= X2 * f2[c2 + 3];
				X3 = X3 / d3;
				st4(x0 + a, X0);
				st4(x1 + a, X1);
				st4(x2 + a, X2);
				st4(x3 + a, X3);
			}
		}
		for (; a < a_hi; a++) /* the last rows (or a narrow block), one by one */
			for (int i = 0; i < nbk; i++) {
				double *xi = x0 + (size_t)nr * i;
				int ci = c2 + i;
				for (int c = 0; c < ci; c++)
					xi[a] -= W[(size_t)nr * c + a] * Ff[(size_t)w * c + ci];
				xi[a] /= xi[ci];
			}
	}
	for (int c = 0; c < w; c++)
		memcpy(x[c] + (a_lo - c), W + (size_t)nr * c + a_lo,
		       (a_hi - a_lo) * sizeof(double));
}

static int grow(void **buf, size_t *cap, size_t need, size_t size)
{
	if (need <= *cap)
		return 1;
	void *b = realloc(*buf, need * size);
	if (!b)
		return 0;
	*buf = b;
	*cap = need;
	return 1;
}

/* one update of J's panel in the schedule: supernode K, its rows from its p-th below its
 * own columns on, m2 of them in J */
typedef struct upd {
	int K, p, m2;
} upd;

_Static_assert(sizeof(size_t) == sizeof(double) && sizeof(double *) == sizeof(double),
	       "a bin's offsets, pointers and multipliers share one array of 8-byte slots");

/* what the workers share, and each bin's own workspace */
typedef struct bin {
	int *relpos, *map; /* [n] J's row -> panel row; [n] K's rows -> J's panel rows */
	size_t *off;       /* [widest] J's column -> its offset in W */
	const double **A;  /* [widest] K's columns */
	double **x;        /* [widest] J's columns in the factor */
	double *F;         /* [4 widest] the panel's multipliers */
	double *W, *Y;     /* [most] the panel; [most] D_K L_K' */
	int ok;
} bin;

typedef struct job {
	fr_st *s;
	const vm_mesh *m;
	const int *first, *sup, *cnt, *list, *lptr;
	/* J's updates: scnt[J] of them from sbeg[J] on in the schedule of J's bin (owner[J],
	 * the top's: nb) */
	const int *owner, *sbeg, *scnt;
	upd *const *sched;
	int nb;
	bin *bins;
} job;

/* J's updates in the schedule's order */
static const upd *updates_of(const job *jb, int J)
{
	int b = jb->owner[J] < 0 ? jb->nb : jb->owner[J];
	return jb->sched[b] + jb->sbeg[J];
}

/* Columns c_lo .. c_hi - 1 of J's panel W (nr rows; J's rows' positions in relpos):
 * M's entries, then the updates of J's schedule in its order, restricted to those
 * columns (the rows of K from the first in them on): each entry receives the same
 * operations as on the whole panel. bn: the map, column pointers and products. */
static void panel_cols(const job *jb, bin *bn, double *W, const int *relpos, int J, int c_lo,
		       int c_hi)
{
	fr_st *s = jb->s;
	const vm_mesh *m = jb->m;
	cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *first = jb->first, *cnt = jb->cnt;
	double *Lx = L->x, eta = s->c.eta, xi = s->c.xi, *Y = bn->Y;
	int *map = bn->map, f = first[J], nr = cnt[f];
	/* W = M's columns, lower part (in P M P' order) */
	memset(W + (size_t)nr * c_lo, 0, (size_t)nr * (c_hi - c_lo) * sizeof(double));
	for (int c = c_lo; c < c_hi; c++) {
		int v = s->pvert[f + c];
		W[c + (size_t)nr * c] = xi + eta * m->vdeg[v];
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			int i = r >= 0 ? s->pinv[r] : -1;
			if (i > f + c)
				W[relpos[i] + (size_t)nr * c] -= eta;
		}
	}
	/* the earlier supernodes whose rows reach f .. l, in the schedule's order */
	const upd *su = updates_of(jb, J);
	for (int u = 0; u < jb->scnt[J]; u++) {
		int K = su[u].K, p = su[u].p, m2 = su[u].m2;
		int fk = first[K], wk = first[K + 1] - fk, m1 = cnt[fk] - wk - p, b0 = 0;
		const int *T = Li + Lp[fk] + wk + p; /* K's rows from f on */
		while (b0 < m2 && T[b0] - f < c_lo)
			b0++;
		while (m2 > b0 && T[m2 - 1] - f >= c_hi)
			m2--;
		if (b0 == m2)
			continue;
		for (int a = b0; a < m1; a++)
			map[a - b0] = relpos[T[a]];
		if (wk == 1) { /* one column: W -= l d l' directly */
			const double *col = Lx + Lp[fk] + 1 + p;
			double d = Lx[Lp[fk]];
			for (int b = b0; b < m2; b++) {
				double *x = W + (size_t)nr * (T[b] - f), y = d * col[b];
				for (int a = b; a < m1; a++)
					x[map[a - b0]] -= col[a] * y;
			}
			continue;
		}
		for (int t = 0; t < wk; t++) {
			const double *col = Lx + Lp[fk + t] + (wk - t) + p;
			double d = Lx[Lp[fk + t]];
			bn->A[t] = col + b0;
			for (int b = b0; b < m2; b++)
				Y[t + (size_t)wk * (b - b0)] = d * col[b];
		}
		for (int b = b0; b < m2; b++)
			bn->off[b - b0] = (size_t)nr * (T[b] - f);
		gemm_sub(m1 - b0, m2 - b0, wk, bn->A, Y, W, bn->off, map,
			 map[m1 - 1 - b0] - map[0] == m1 - 1 - b0);
	}
}

/* Supernode J from the updates in its schedule: 0 if a pivot is not positive. */
static int one(const job *jb, bin *bn, int J)
{
	cholmod_factor *L = jb->s->L;
	const int *Lp = L->p, *Li = L->i;
	int f = jb->first[J], w = jb->first[J + 1] - f, nr = jb->cnt[f];
	const int *R = Li + Lp[f];
	for (int q = 0; q < nr; q++)
		bn->relpos[R[q]] = q;
	panel_cols(jb, bn, bn->W, bn->relpos, J, 0, w);
	for (int c = 0; c < w; c++)
		bn->x[c] = (double *)L->x + Lp[f + c];
	return panel_factor(bn->W, nr, nr, w, bn->F, bn->x) == w;
}

/* a large supernode of the top on the threads: its panel's columns in nb ranges (the
 * assembly and the updates), its diagonal block alone, then its rows below in nb ranges */
typedef struct top_job {
	const job *jb;
	int J, nb, cut[65];
	double *Ff;
} top_job;

static void top_cols(void *arg, int k)
{
	const top_job *tj = arg;
	const bin *b0 = tj->jb->bins;
	panel_cols(tj->jb, tj->jb->bins + k, b0->W, b0->relpos, tj->J, tj->cut[k], tj->cut[k + 1]);
}

static void top_rows(void *arg, int k)
{
	const top_job *tj = arg;
	int f = tj->jb->first[tj->J], w = tj->jb->first[tj->J + 1] - f, nr = tj->jb->cnt[f];
	int lo = w + (int)((long)(nr - w) * k / tj->nb);
	int hi = w + (int)((long)(nr - w) * (k + 1) / tj->nb);
	if (hi > lo)
		panel_rows(tj->jb->bins->W, nr, w, lo, hi, tj->Ff, tj->jb->bins->x);
}

static int one_parallel(const job *jb, int J, int nb, double *Ff)
{
	fr_st *s = jb->s;
	bin *bn = jb->bins;
	const int *Lp = s->L->p, *Li = s->L->i;
	int f = jb->first[J], w = jb->first[J + 1] - f, nr = jb->cnt[f];
	const int *R = Li + Lp[f];
	double *W = bn->W;
	for (int q = 0; q < nr; q++)
		bn->relpos[R[q]] = q;
	top_job tj = {jb, J, nb, {0}, Ff};
	/* column ranges of about equal area of the lower trapezoid (column c: nr - c rows) */
	double area = 0, total = (double)w * nr - 0.5 * (double)w * (w - 1);
	for (int c = 0, k = 1; c < w && k < nb; c++) {
		area += nr - c;
		while (k < nb && area >= total * k / nb)
			tj.cut[k++] = c + 1;
	}
	for (int k = 1; k < nb; k++)
		tj.cut[k] = tj.cut[k] > tj.cut[k - 1] ? tj.cut[k] : tj.cut[k - 1];
	tj.cut[nb] = w;
	fr_parallel(s, nb, top_cols, &tj);
	for (int c = 0; c < w; c++)
		bn->x[c] = (double *)s->L->x + Lp[f + c];
	if (panel_factor(W, nr, w, w, bn->F, bn->x) != w)
		return 0;
	for (int c = 0; c < w; c++)
		for (int c3 = c + 1; c3 < w; c3++)
			Ff[(size_t)w * c + c3] = W[c3 + (size_t)nr * c] * W[c + (size_t)nr * c];
	if (nr > w)
		fr_parallel(s, nb, top_rows, &tj);
	return 1;
}

/* bin k's supernodes, in increasing order (each after its descendants) */
static void run_bin(void *arg, int k)
{
	const job *jb = arg;
	bin *bn = jb->bins + k;
	for (int q = jb->lptr[k]; bn->ok && q < jb->lptr[k + 1]; q++)
		bn->ok = one(jb, bn, jb->list[q]);
}

/* The schedule: for each J, the earlier supernodes that update it, in the order of the
 * Head/Next lists of the serial left-looking pass (K waits in the list of the supernode
 * holding its next row, the lists last in first out). Symbolic: the lists depend on the
 * pattern only. On the threads by the bins: K and every supernode it updates below the
 * top lie in K's subtree, so a bin walks its own supernodes in increasing order and each
 * of its lists receives what it receives in the serial walk, in the same order; a move of
 * K into the list of a top supernode is recorded instead (rs, rj: the list and the step,
 * rlist the bin's moves in order), and the top's walk replays them at their steps among
 * its own, in the serial order of the steps: the same lists, the same schedule. */
typedef struct walk {
	upd *u;
	size_t nu, cap;
	int nrec, ok;
} walk;

typedef struct sched_job {
	fr_st *s;
	const int *first, *sup, *spar, *owner, *list, *lptr;
	int *head, *next, *ptr, *sbeg, *scnt, *rs, *rj, *rlist;
	walk *wl;
} sched_job;

/* K into S's list, or (S in the top, the walker a bin b >= 0) recorded for the top's walk */
static void move_to(const sched_job *sj, walk *wl, int b, int K, int S, int J)
{
	if (b < 0 || sj->owner[S] >= 0) {
		sj->next[K] = sj->head[S];
		sj->head[S] = K;
		return;
	}
	sj->rs[K] = S;
	sj->rj[K] = J;
	sj->rlist[sj->lptr[b] + wl->nrec++] = K;
}

/* J's step of the walk (the walker: bin b, or the top, b = -1): its updates into wl */
static void walk_one(const sched_job *sj, walk *wl, int b, int J)
{
	const fr_st *s = sj->s;
	const int *Lp = s->L->p, *Li = s->L->i, *cnt = s->wk + 4 * s->n, *first = sj->first;
	int f = first[J], w = first[J + 1] - f, l = f + w - 1, nr = cnt[f];
	sj->sbeg[J] = (int)wl->nu;
	for (int K = sj->head[J]; K >= 0;) {
		int Kn = sj->next[K], fk = first[K], wk = first[K + 1] - fk, tk = cnt[fk] - wk;
		int p = sj->ptr[K], m1 = tk - p, m2 = 0;
		const int *T = Li + Lp[fk] + wk + p;
		while (m2 < m1 && T[m2] <= l)
			m2++;
		if (wl->nu == wl->cap) {
			size_t c2 = wl->cap ? 2 * wl->cap : 1024;
			upd *g = realloc(wl->u, c2 * sizeof *g);
			if (!g) {
				wl->ok = 0;
				return;
			}
			wl->u = g;
			wl->cap = c2;
		}
		wl->u[wl->nu++] = (upd){K, p, m2};
		sj->ptr[K] = p + m2;
		if (m2 < m1)
			move_to(sj, wl, b, K, sj->sup[T[m2]], J);
		K = Kn;
	}
	sj->scnt[J] = (int)wl->nu - sj->sbeg[J];
	if (nr > w) {
		sj->ptr[J] = 0;
		move_to(sj, wl, b, J, sj->spar[J], J);
	}
}

/* bin b's walk: its supernodes in increasing order */
static void walk_bin(void *arg, int b)
{
	const sched_job *sj = arg;
	walk *wl = sj->wl + b;
	for (int q = sj->lptr[b]; wl->ok && q < sj->lptr[b + 1]; q++)
		walk_one(sj, wl, b, sj->list[q]);
}

/* the whole schedule: the bins' walks on the threads, then the top's (wl[nb]) replaying
 * the bins' moves into it step by step; 0 if out of memory */
static int schedule(const sched_job *sj, int ns, int nb)
{
	for (int J = 0; J < ns; J++)
		sj->head[J] = -1;
	for (int b = 0; b <= nb; b++)
		sj->wl[b] = (walk){NULL, 0, 0, 0, 1};
	fr_parallel(sj->s, nb, walk_bin, (void *)sj);
	int ok = 1, cur[64] = {0};
	for (int b = 0; b < nb; b++)
		ok &= sj->wl[b].ok;
	if (!ok || sj->lptr[nb] == ns)
		return ok;
	walk *top = sj->wl + nb;
	for (int J = 0; top->ok && J < ns; J++) {
		int b = sj->owner[J];
		if (b < 0) {
			walk_one(sj, top, -1, J);
			continue;
		}
		const int *rl = sj->rlist + sj->lptr[b];
		for (; cur[b] < sj->wl[b].nrec && sj->rj[rl[cur[b]]] == J; cur[b]++) {
			int K = rl[cur[b]], S = sj->rs[K];
			sj->next[K] = sj->head[S];
			sj->head[S] = K;
		}
	}
	return top->ok;
}

/* The numeric factor on the patterns that fr_pattern() has put in the factor (Li, Lnz),
 * with the parents and column counts of the counts pass in wk. VM_OK, FR_PIVOT if a pivot
 * is not positive, VM_ENOMEM. */
int fr_numeric_supernodal(fr_st *s, const vm_mesh *m)
{
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p, *Li = L->i;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	int nb = fr_threads(s);
	nb = nb < 1 ? 1 : nb > 64 ? 64 : nb;
	/* ints: first [n + 1], sup, spar, head, next, ptr, sbeg, scnt, rs, rj, rlist, owner,
	 * kid [3n] (fr_subtrees' work), list, lptr [65], then per bin relpos and map */
	size_t nint = 16 * (size_t)n + 1 + 65 + 2 * (size_t)nb * n;
	if (!grow((void **)&s->swk, &s->swk_cap, nint, sizeof(int)))
		return VM_ENOMEM;
	int *first = s->swk, *sup = first + n + 1, *spar = sup + n, *head = spar + n;
	int *next = head + n, *ptr = next + n, *sbeg = ptr + n, *scnt = sbeg + n;
	int *rs = scnt + n, *rj = rs + n, *rlist = rj + n, *owner = rlist + n;
	int *kid = owner + n, *list = kid + 3 * n;
	int *lptr = list + n, *binint = lptr + 65, ns = 0;
	/* supernodes: first columns, column -> supernode */
	for (int j = 0; j < n;) {
		int f = j;
		while (j + 1 < n && parent[j] == j + 1 && cnt[j + 1] == cnt[j] - 1)
			j++;
		first[ns] = f;
		for (int c = f; c <= j; c++)
			sup[c] = ns;
		ns++;
		j++;
	}
	first[ns] = n;
	/* the supernodal tree and each supernode's work for the bins: its panel and the
	 * multiply-adds of the updates it makes, (w t (t + 1) / 2 for its t rows below), close
	 * to those it receives summed over a subtree (the schedule is not known yet) */
	double *own = malloc((2 * (size_t)ns + 1) * sizeof(double));
	if (!own)
		return VM_ENOMEM;
	for (int J = 0; J < ns; J++) {
		int f = first[J], w = first[J + 1] - f, nr = cnt[f];
		double t = nr - w;
		spar[J] = nr > w ? sup[Li[Lp[f] + w]] : -1;
		own[J] = 0.5 * w * (double)w * nr + 0.5 * w * t * (t + 1);
	}
	if (nb > 1)
		fr_subtrees(ns, spar, own, nb, owner, kid, own + ns);
	else
		for (int J = 0; J < ns; J++)
			owner[J] = 0;
	/* bins' lists (increasing), the top's after them in list[lptr[nb] ..) */
	for (int b = 0; b <= nb; b++)
		lptr[b] = 0;
	for (int J = 0; J < ns; J++)
		lptr[owner[J] < 0 ? nb : owner[J]]++;
	for (int b = 0, acc = 0; b <= nb; b++) {
		int c = lptr[b];
		lptr[b] = acc;
		acc += c;
	}
	for (int J = 0; J < ns; J++)
		list[lptr[owner[J] < 0 ? nb : owner[J]]++] = J;
	for (int b = nb; b > 0; b--)
		lptr[b] = lptr[b - 1];
	lptr[0] = 0;
	walk wl[65];
	upd *sched[65];
	sched_job sj = {s,     first, sup,  spar, owner, list, lptr, head, next,
			ptr,   sbeg,  scnt, rs,   rj,    rlist, wl};
	int rc = VM_ENOMEM, have = schedule(&sj, ns, nb);
	for (int b = 0; b <= nb; b++)
		sched[b] = wl[b].u;
	char *pw = NULL;
	if (!have)
		goto out;
	/* the top's supernodes' own work, exactly: their panels and the updates they receive
	 * (those above top_parallel go on every thread) */
	for (int q = lptr[nb]; q < ns; q++) {
		int J = list[q], f = first[J], w = first[J + 1] - f, nr = cnt[f];
		const upd *su = sched[nb] + sbeg[J];
		own[J] = 0.5 * w * (double)w * nr;
		for (int u = 0; u < scnt[J]; u++) {
			int K = su[u].K, fk = first[K], wk = first[K + 1] - fk;
			own[J] += (double)wk * su[u].m2 * (cnt[fk] - wk - su[u].p);
		}
	}
	/* each bin's panel: the largest of its own supernodes (the top uses bin 0's); the
	 * products: the largest of all when the top's large supernodes use every bin's */
	size_t most[65] = {0}, dtot = 0, wmax = 1, all = 1, ftop = 1;
	for (int J = 0; J < ns; J++) {
		int b = owner[J] < 0 ? 0 : owner[J], w = first[J + 1] - first[J];
		size_t size = (size_t)cnt[first[J]] * w;
		most[b] = size > most[b] ? size : most[b];
		all = size > all ? size : all;
		wmax = (size_t)w > wmax ? (size_t)w : wmax;
		if (owner[J] < 0 && nb > 1 && own[J] >= s->top_parallel)
			ftop = (size_t)w * w > ftop ? (size_t)w * w : ftop;
	}
	for (int b = 0; b < nb; b++)
		dtot += most[b] + (nb > 1 ? all : most[b]) + 2;
	dtot += ftop;
	size_t pbytes = (size_t)nb * wmax * 7 * sizeof(double); /* off, A, x, F (4 each) */
	bin bins[64];
	pw = malloc(pbytes);
	if (!pw || !grow((void **)&s->sw, &s->sw_cap, dtot, sizeof(double)))
		goto out;
	double *dw = s->sw, *Ff = s->sw + dtot - ftop;
	for (int b = 0; b < nb; b++) {
		bins[b].relpos = binint + 2 * (size_t)b * n;
		bins[b].map = bins[b].relpos + n;
		bins[b].off = (size_t *)pw + (size_t)b * wmax;
		bins[b].A = (const double **)((size_t *)pw + (size_t)nb * wmax) + (size_t)b * wmax;
		bins[b].x = (double **)((size_t *)pw + 2 * (size_t)nb * wmax) + (size_t)b * wmax;
		bins[b].F = (double *)((size_t *)pw + 3 * (size_t)nb * wmax) + 4 * (size_t)b * wmax;
		bins[b].W = dw;
		bins[b].Y = dw + most[b] + 1;
		dw += most[b] + (nb > 1 ? all : most[b]) + 2;
		bins[b].ok = 1;
	}
	job jb = {s, m, first, sup, cnt, list, lptr, owner, sbeg, scnt, sched, nb, bins};
	if (nb > 1)
		fr_parallel(s, nb, run_bin, &jb);
	else
		run_bin(&jb, 0);
	int ok = 1;
	for (int b = 0; b < nb; b++)
		ok &= bins[b].ok;
	for (int q = lptr[nb]; ok && q < ns; q++) {
		int J = list[q];
		ok = nb > 1 && own[J] >= s->top_parallel ? one_parallel(&jb, J, nb, Ff)
							  : one(&jb, bins, J);
	}
	rc = ok ? VM_OK : FR_PIVOT;
out:
	free(pw);
	free(own);
	for (int b = 0; b <= nb; b++)
		free(wl[b].u);
	return rc;
}
