/* The numeric pass of a refresh for large factors: left-looking supernodal LDL', written
 * into the simplicial storage that the solves and the rank-1 updates use.
 *
 * Nested dissection puts most of the work of a large factor in the dense columns of the
 * separators (200 x 200 box: 90% of the multiply-adds in supernodes at least 16 columns
 * wide). The up-looking pass (refresh.c) does them one entry at a time, reading each
 * column again for every row of it: bound by memory. Here a supernode J (columns f .. l
 * with the same rows below l, T_J) is assembled in a dense panel W (rows R_J = f .. l,
 * T_J), every earlier supernode K whose rows reach J subtracts L_K D_K L_K' on those rows
 * as one dense product, the panel is factorized in place and copied back into its columns.
 * After J, K moves on to the supernode holding its next row (Head/Next lists).
 *
 * In the simplicial storage column f + t of a supernode keeps rows f + t .. l and T: its
 * tail starts (w - t) entries after its diagonal, so the supernode's tail is a dense block
 * whose columns lie apart. Column patterns come first, from the same reach in the
 * elimination tree as the up-looking pass but without arithmetic (symbolic.c, which the
 * caller runs first). */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* C (m1 x m2, leading dimension m1) = A (m1 x k, ld m1) B (k x m2, ld k). The clones
 * compute the same sums in the same order (vectors across rows, no FMA, no reassociation):
 * the factor does not depend on the CPU's vector width. */
__attribute__((target_clones("avx2", "default"))) static void gemm(int m1, int m2, int k,
								     const double *restrict A,
								     const double *restrict B,
								     double *restrict C)
{
	for (int b = 0; b < m2; b++) {
		double *restrict c = C + (size_t)m1 * b;
		memset(c, 0, m1 * sizeof(double));
		int t = 0;
		for (; t + 3 < k; t += 4) {
			const double *a0 = A + (size_t)m1 * t, *a1 = a0 + m1, *a2 = a1 + m1,
				     *a3 = a2 + m1;
			double y0 = B[t + (size_t)k * b], y1 = B[t + 1 + (size_t)k * b];
			double y2 = B[t + 2 + (size_t)k * b], y3 = B[t + 3 + (size_t)k * b];
			for (int a = 0; a < m1; a++)
				c[a] += a0[a] * y0 + a1[a] * y1 + a2[a] * y2 + a3[a] * y3;
		}
		for (; t < k; t++) {
			const double *a0 = A + (size_t)m1 * t;
			double y0 = B[t + (size_t)k * b];
			for (int a = 0; a < m1; a++)
				c[a] += a0[a] * y0;
		}
	}
}

/* the panel's columns c + 1 .. w, rows below: W -= l_c d_c l_c' (right-looking, in place) */
__attribute__((target_clones("avx2", "default"))) static void panel_update(double *restrict W,
									 int ld, int w, int c)
{
	const double *restrict lc = W + (size_t)ld * c;
	double d = lc[c];
	for (int c2 = c + 1; c2 < w; c2++) {
		double f = lc[c2] * d;
		double *restrict x = W + (size_t)ld * c2;
		for (int a = c2; a < ld; a++)
			x[a] -= lc[a] * f;
	}
}

static int grow(double **buf, size_t *cap, size_t need)
{
	if (need <= *cap)
		return 1;
	double *b = realloc(*buf, need * sizeof(double));
	if (!b)
		return 0;
	*buf = b;
	*cap = need;
	return 1;
}

/* W's columns T[0 .. m2) - f (rows mapped by map) -= C's lower part, C m1 x m2 */
static void scatter(double *W, int nr, int f, const int *T, const int *map, int m1, int m2,
		    const double *C)
{
	int dense = map[m1 - 1] - map[0] == m1 - 1; /* K's rows consecutive in J's */
	for (int b = 0; b < m2; b++) {
		double *x = W + (size_t)nr * (T[b] - f);
		const double *cb = C + (size_t)m1 * b;
		if (dense) {
			double *xd = x + map[0];
			for (int a = b; a < m1; a++)
				xd[a] -= cb[a];
		} else {
			for (int a = b; a < m1; a++)
				x[map[a]] -= cb[a];
		}
	}
}

/* The numeric factor on the patterns that fr_pattern() has put in the factor (Li, Lnz),
 * with the parents and column counts of the counts pass in wk. VM_OK, FR_PIVOT if a pivot
 * is not positive, VM_ENOMEM. */
int fr_numeric_supernodal(fr_st *s, const vm_mesh *m)
{
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p, *Li = L->i;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	double *Lx = L->x, eta = s->c.eta, xi = s->c.xi;
	if (!s->swk && !(s->swk = malloc(7 * (size_t)n * sizeof(int) + sizeof(int))))
		return VM_ENOMEM;
	/* supernodes: first columns, column -> supernode, lists, the panels' largest size */
	int *first = s->swk, *sup = first + n + 1, *head = sup + n, *next = head + n;
	int *ptr = next + n, *relpos = ptr + n, *map = relpos + n, ns = 0;
	size_t most = 1;
	for (int j = 0; j < n;) {
		int f = j;
		while (j + 1 < n && parent[j] == j + 1 && cnt[j + 1] == cnt[j] - 1)
			j++;
		first[ns] = f;
		for (int c = f; c <= j; c++)
			sup[c] = ns;
		size_t size = (size_t)cnt[f] * (j - f + 1);
		most = size > most ? size : most;
		head[ns++] = -1;
		j++;
	}
	first[ns] = n;
	if (!grow(&s->sw, &s->sw_cap, 4 * most))
		return VM_ENOMEM;
	double *W = s->sw, *Ld = W + most, *Y = Ld + most, *C = Y + most;
	int ok = 1;
	for (int J = 0; ok && J < ns; J++) {
		int f = first[J], w = first[J + 1] - f, l = f + w - 1, nr = cnt[f];
		const int *R = Li + Lp[f];
		for (int q = 0; q < nr; q++)
			relpos[R[q]] = q;
		/* W = M's columns f .. l, lower part (in P M P' order) */
		memset(W, 0, (size_t)nr * w * sizeof(double));
		for (int c = 0; c < w; c++) {
			int v = s->pvert[f + c];
			W[c + (size_t)nr * c] = xi + eta * m->vdeg[v];
			for (int q = 0; q < m->vdeg[v]; q++) {
				int r = s->row[m->vnb[VM_MAXDEG * v + q]];
				int i = r >= 0 ? s->pinv[r] : -1;
				if (i > f + c)
					W[relpos[i] + (size_t)nr * c] -= eta;
			}
		}
		/* the earlier supernodes whose rows reach f .. l */
		for (int K = head[J]; K >= 0;) {
			int Kn = next[K], fk = first[K], wk = first[K + 1] - fk, tk = cnt[fk] - wk;
			int p = ptr[K], m1 = tk - p, m2 = 0;
			const int *T = Li + Lp[fk] + wk + p; /* K's rows from f on */
			while (m2 < m1 && T[m2] <= l)
				m2++;
			for (int a = 0; a < m1; a++)
				map[a] = relpos[T[a]];
			if (wk == 1) { /* one column: W -= l d l' directly */
				const double *col = Lx + Lp[fk] + 1 + p;
				double d = Lx[Lp[fk]];
				for (int b = 0; b < m2; b++) {
					double *x = W + (size_t)nr * (T[b] - f), y = d * col[b];
					for (int a = b; a < m1; a++)
						x[map[a]] -= col[a] * y;
				}
			} else {
				for (int t = 0; t < wk; t++) {
					const double *col = Lx + Lp[fk + t] + (wk - t) + p;
					double d = Lx[Lp[fk + t]];
					memcpy(Ld + (size_t)m1 * t, col, m1 * sizeof(double));
					for (int b = 0; b < m2; b++)
						Y[t + (size_t)wk * b] = d * col[b];
				}
				gemm(m1, m2, wk, Ld, Y, C);
				scatter(W, nr, f, T, map, m1, m2, C);
			}
			ptr[K] = p + m2;
			if (m2 < m1) {
				int S = sup[T[m2]];
				next[K] = head[S];
				head[S] = K;
			}
			K = Kn;
		}
		/* factorize the panel, copy it back */
		for (int c = 0; c < w; c++) {
			double *lc = W + (size_t)nr * c, d = lc[c];
			if (!(d > 0)) {
				ok = 0;
				break;
			}
			for (int a = c + 1; a < nr; a++)
				lc[a] /= d;
			panel_update(W, nr, w, c);
			double *x = Lx + Lp[f + c];
			x[0] = d;
			memcpy(x + 1, lc + c + 1, (nr - c - 1) * sizeof(double));
		}
		if (ok && nr > w) {
			ptr[J] = 0;
			int S = sup[R[w]];
			next[J] = head[S];
			head[S] = J;
		}
	}
	return ok ? VM_OK : FR_PIVOT;
}
