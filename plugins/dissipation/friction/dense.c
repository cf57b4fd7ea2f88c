/* The dense kernels of the supernodal refresh (supernodal.c): a panel's update by an
 * earlier supernode (gemm_sub), the panel's factorization (panel_factor) and its rows below
 * the diagonal block (panel_rows); one version per vector unit, chosen at run time.
 *
 * Each kernel is written once (the _body functions, always inlined) and compiled three
 * times: for the build's own target (SSE2 on x86-64: two doubles a register, a v4d in two
 * halves), for AVX2 (four doubles) and for AVX-512F (eight: rows in blocks of eight where
 * the others take four). The vectors run along rows, and the rows of a panel are
 * independent: every entry is the same products and sums in the same order in each
 * version, only how many entries go side by side differs. No FMA: a fused multiply-add
 * rounds once where a product and a sum round twice, so this file is compiled with
 * -ffp-contract=off (plugins/CMakeLists.txt; AVX-512F implies FMA in GCC, and GCC fuses
 * `a * b + c` by default where the target has it), and tests/simd.sh checks the
 * plugin's code for fused instructions. Every machine thus computes the same factor to the
 * bit (tests/test_physics.c, `refresh_paths`).
 *
 * The path: the widest the CPU (and the OS, for AVX-512's registers) supports, unless
 * $VMFLOW_SIMD names another (plugin.c reads it at init; README.md). */
#include <string.h>

#include "friction.h"

#if defined(__GNUC__) && defined(__x86_64__) && !defined(VM_NO_CLONES)
#define FR_X86_PATHS 1
#endif

typedef double v4d __attribute__((vector_size(32)));
typedef double v8d __attribute__((vector_size(64)));

/* a vector of type V (four or eight adjacent doubles), whatever their alignment (macros:
 * a function returning a vector would pass it differently in each version) */
#define ldv(V, x) ({ \
	V v_; \
	memcpy(&v_, (x), sizeof v_); \
	v_; \
})
#define stv(V, x, v) do { \
	V s_ = (v); \
	memcpy((x), &s_, sizeof s_); \
} while (0)

/* Each kernel's register block is written once, for a vector type V of NW doubles, and
 * used twice: by eight rows (v8d, on the wide path only), then by four (v4d) for the rows
 * left; the rows after them go one by one. */

#define FR_INLINE static inline __attribute__((always_inline))

/* gemm_sub's block: columns b0 .. b0 + 3 (their B in y0 .. y3, their W in w0 .. w3) by
 * NW rows from a on, while NW rows are left and `more` */
#define GEMM_ROWS4(V, NW, more) \
	for (; (more) && a + NW - 1 < m1; a += NW) { \
		V c0 = {0}, c1 = c0, c2 = c0, c3 = c0; \
		int t = 0; \
		for (; t + 3 < k; t += 4) { \
			V x0 = ldv(V, A[t] + a), x1 = ldv(V, A[t + 1] + a); \
			V x2 = ldv(V, A[t + 2] + a), x3 = ldv(V, A[t + 3] + a); \
			c0 += x0 * y0[t] + x1 * y0[t + 1] + x2 * y0[t + 2] + x3 * y0[t + 3]; \
			c1 += x0 * y1[t] + x1 * y1[t + 1] + x2 * y1[t + 2] + x3 * y1[t + 3]; \
			c2 += x0 * y2[t] + x1 * y2[t + 1] + x2 * y2[t + 2] + x3 * y2[t + 3]; \
			c3 += x0 * y3[t] + x1 * y3[t + 1] + x2 * y3[t + 2] + x3 * y3[t + 3]; \
		} \
		for (; t < k; t++) { \
			V x0 = ldv(V, A[t] + a); \
			c0 += x0 * y0[t]; \
			c1 += x0 * y1[t]; \
			c2 += x0 * y2[t]; \
			c3 += x0 * y3[t]; \
		} \
		if (dense && a >= b0 + 3) { \
			int r = map[0] + a; \
			stv(V, w0 + r, ldv(V, w0 + r) - c0); \
			stv(V, w1 + r, ldv(V, w1 + r) - c1); \
			stv(V, w2 + r, ldv(V, w2 + r) - c2); \
			stv(V, w3 + r, ldv(V, w3 + r) - c3); \
			continue; \
		} \
		for (int q = 0; q < NW; q++) { /* (rows a + q >= column b0 + c only) */ \
			int r = map[a + q], aq = a + q - b0; \
			w0[r] -= c0[q]; \
			if (aq >= 1) \
				w1[r] -= c1[q]; \
			if (aq >= 2) \
				w2[r] -= c2[q]; \
			if (aq >= 3) \
				w3[r] -= c3[q]; \
		} \
	}

/* ... the last columns' block: column b0 (y0, w0) by NW rows */
#define GEMM_ROWS1(V, NW, more) \
	for (; (more) && a + NW - 1 < m1; a += NW) { \
		V c0 = {0}; \
		int t = 0; \
		for (; t + 3 < k; t += 4) \
			c0 += ldv(V, A[t] + a) * y0[t] + ldv(V, A[t + 1] + a) * y0[t + 1] + \
			      ldv(V, A[t + 2] + a) * y0[t + 2] + ldv(V, A[t + 3] + a) * y0[t + 3]; \
		for (; t < k; t++) \
			c0 += ldv(V, A[t] + a) * y0[t]; \
		if (dense) { \
			int r = map[0] + a; \
			stv(V, w0 + r, ldv(V, w0 + r) - c0); \
		} else { \
			for (int q = 0; q < NW; q++) \
				w0[map[a + q]] -= c0[q]; \
		} \
	}

/* W -= A B on the lower part, as J's panel receives an earlier supernode's update: A's
 * column t (A[t], m1 rows) is column t of L_K from K's first row in J on, B (k x m2, ld
 * k) is D_K L_K' on J's columns; C = A B's column b goes to the panel column at W +
 * off[b] (the factor's values and a column's offset from them), row a to row map[a]
 * (map[a] = map[0] + a when dense), rows a >= b only.
 * Each entry of A B is sum_t A[t][a] B[t, b] by terms in groups of four, ((a0 b0 + a1 b1) +
 * a2 b2) + a3 b3, added in order to a sum from 0, the rest one by one, and subtracted
 * from W once. Register blocks of four columns by four rows (eight with `wide`): each
 * load of A feeds four columns. */
FR_INLINE void gemm_sub_body(int m1, int m2, int k, const double *const *restrict A,
			     const double *restrict B, double *restrict W,
			     const size_t *restrict off, const int *restrict map, int dense,
			     int wide)
{
	int b0 = 0;
	for (; b0 + 3 < m2; b0 += 4) {
		const double *y0 = B + (size_t)k * b0, *y1 = y0 + k, *y2 = y1 + k, *y3 = y2 + k;
		double *w0 = W + off[b0], *w1 = W + off[b0 + 1], *w2 = W + off[b0 + 2],
		       *w3 = W + off[b0 + 3];
		int a = b0;
		GEMM_ROWS4(v8d, 8, wide);
		GEMM_ROWS4(v4d, 4, 1);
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
		GEMM_ROWS1(v8d, 8, wide);
		GEMM_ROWS1(v4d, 4, 1);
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

/* NW rows from a on of four columns in registers X0 .. X3 take the updates of the panel's
 * columns c_lo .. c_hi - 1 in order, column c's multipliers for them at fc (the blocks of
 * panel_factor, panel_rows and panel_update) */
#define TAKE_UPDATES(V, c_lo, c_hi, fc) \
	for (int c = (c_lo); c < (c_hi); c++) { \
		V l = ldv(V, P[c] + a); \
		const double *f = (fc); \
		X0 -= l * f[0]; \
		X1 -= l * f[1]; \
		X2 -= l * f[2]; \
		X3 -= l * f[3]; \
	}

/* panel_factor's block: the updates of columns c_from .. c2 - 1 (their multipliers in F) to
 * the block's four columns x0 .. x3, NW rows from a on kept in registers */
#define FACTOR_ROWS(V, NW, more) \
	for (; (more) && a + NW - 1 < rows; a += NW) { \
		V X0 = ldv(V, x0 + a), X1 = ldv(V, x1 + a); \
		V X2 = ldv(V, x2 + a), X3 = ldv(V, x3 + a); \
		TAKE_UPDATES(V, c_from, c2, F + 4 * c); \
		stv(V, x0 + a, X0); \
		stv(V, x1 + a, X1); \
		stv(V, x2 + a, X2); \
		stv(V, x3 + a, X3); \
	}

/* Rows a0 .. a1 - 1 of the four columns x0 .. x3 (block columns c2 .. c2 + 3) take the
 * updates of columns c_lo .. c_hi - 1 (column c's multipliers for them at fc), one by one,
 * each only where it lies in the panel's lower part (row a of column c2 + i, a >= c2 + i):
 * the rows of the block's own diagonal, where the vector blocks would reach above it */
#define TAKE_UPDATES_LOWER(a0, a1, c_lo, c_hi, fc) \
	for (int r_ = (a0), r1_ = (a1); r_ < r1_; r_++) \
		for (int c = (c_lo); c < (c_hi); c++) { \
			double l = P[c][r_]; \
			const double *f = (fc); \
			x0[r_] -= l * f[0]; \
			if (r_ >= c2 + 1) \
				x1[r_] -= l * f[1]; \
			if (r_ >= c2 + 2) \
				x2[r_] -= l * f[2]; \
			if (r_ >= c2 + 3) \
				x3[r_] -= l * f[3]; \
		}

/* The panel (its nr rows and w columns; row a of column c at P[c][a], a >= c: the
 * factor's own columns f .. f + w - 1, column c from its diagonal on at P[c] + c)
 * factorized in place, L D L' of its lower part: the pivot d_c at row c of column c, l_ac
 * = w_ac / d_c below it. Nothing above a column's diagonal is read or written (there lie
 * the columns before it). Entry (a, c') receives w_ac' -= l_ac (l_c'c d_c) for c = 0 ..
 * c' - 1 in that order, then the division by its pivot: the right-looking order, by
 * blocks of four columns that first take the updates of every column before them with
 * four (eight) rows of each in registers (each load of l_c feeds four columns), then
 * factorize themselves. The same operations on the same numbers in the same order as one
 * column at a time. Rows 0 .. rows - 1 only (rows = nr: the whole panel; rows = w: its
 * diagonal block, panel_rows() doing the rest). Columns c_from .. w - 1 only (c_from a
 * multiple of 4; 0: all), those before factorized and their updates to these taken
 * already (panel_update()): each entry then receives the terms c = c_from .. c' - 1. F:
 * [4w] workspace. The first column whose pivot is not positive, or w. */
FR_INLINE int panel_factor_body(double *const *restrict P, int rows, int w, int c_from,
				double *restrict F, int wide)
{
	for (int c2 = c_from; c2 < w; c2 += 4) {
		int nbk = w - c2 < 4 ? w - c2 : 4;
		double *x0 = P[c2];
		for (int c = c_from; c < c2; c++) { /* f = l_c'c d_c for the block's columns c' */
			const double *lc = P[c];
			for (int i = 0; i < nbk; i++)
				F[4 * c + i] = lc[c2 + i] * lc[c];
		}
		if (nbk == 4 && c2 > c_from) {
			double *x1 = P[c2 + 1], *x2 = P[c2 + 2], *x3 = P[c2 + 3];
			int a = c2 + 3 < rows ? c2 + 3 : rows;
			TAKE_UPDATES_LOWER(c2, a, c_from, c2, F + 4 * c);
			FACTOR_ROWS(v8d, 8, wide);
			FACTOR_ROWS(v4d, 4, 1);
			for (; a < rows; a++)
				for (int c = c_from; c < c2; c++) {
					double l = P[c][a];
					const double *f = F + 4 * c;
					x0[a] -= l * f[0];
					x1[a] -= l * f[1];
					x2[a] -= l * f[2];
					x3[a] -= l * f[3];
				}
		} else {
			for (int i = 0; i < nbk; i++) {
				double *xi = P[c2 + i];
				for (int c = c_from; c < c2; c++) {
					const double *lc = P[c];
					double f = F[4 * c + i];
					for (int a = c2 + i; a < rows; a++)
						xi[a] -= lc[a] * f;
				}
			}
		}
		for (int c = c2; c < c2 + nbk; c++) { /* the block itself, right-looking */
			double *lc = P[c], d = lc[c];
			if (!(d > 0))
				return c;
			for (int a = c + 1; a < rows; a++)
				lc[a] /= d;
			for (int c3 = c + 1; c3 < c2 + nbk; c3++) {
				double f = lc[c3] * d, *xc = P[c3];
				for (int a = c3; a < rows; a++)
					xc[a] -= lc[a] * f;
			}
		}
	}
	return w;
}

/* panel_rows' block: NW rows from a on of the four columns x0 .. x3 (pivots d0 .. d3),
 * the updates of the columns before them, then their own, in registers */
#define ROWS_ROWS(V, NW, more) \
	for (; (more) && a + NW - 1 < a_hi; a += NW) { \
		V X0 = ldv(V, x0 + a), X1 = ldv(V, x1 + a); \
		V X2 = ldv(V, x2 + a), X3 = ldv(V, x3 + a); \
		TAKE_UPDATES(V, c_from, c2, Ff + (size_t)w * c + c2); \
		X0 = X0 / d0; \
		X1 -= X0 * f0[c2 + 1]; \
		X2 -= X0 * f0[c2 + 2]; \
		X3 -= X0 * f0[c2 + 3]; \
		X1 = X1 / d1; \
		X2 -= X1 * f1[c2 + 2]; \
		X3 -= X1 * f1[c2 + 3]; \
		X2 = X2 / d2; \
		X3 -= X2 * f2[c2 + 3]; \
		X3 = X3 / d3; \
		stv(V, x0 + a, X0); \
		stv(V, x1 + a, X1); \
		stv(V, x2 + a, X2); \
		stv(V, x3 + a, X3); \
	}

/* Rows a_lo .. a_hi - 1 (all below the diagonal block, a_lo >= w) of the panel whose
 * diagonal block panel_factor() has factorized, in place (P as there), with its
 * multipliers Ff[c w + c'] = l_c'c d_c: each row's entries receive the operations
 * panel_factor() gives them on the whole panel, in the same order (rows below the
 * diagonal block depend only on their own row and on that block). Columns c_from .. w - 1
 * only, as in panel_factor(). */
FR_INLINE void panel_rows_body(double *const *restrict P, int w, int c_from, int a_lo,
			       int a_hi, const double *restrict Ff, int wide)
{
	for (int c2 = c_from; c2 < w; c2 += 4) {
		int nbk = w - c2 < 4 ? w - c2 : 4, a = a_lo;
		double *x0 = P[c2];
		if (nbk == 4) {
			double *x1 = P[c2 + 1], *x2 = P[c2 + 2], *x3 = P[c2 + 3];
			const double *f0 = Ff + (size_t)w * c2, *f1 = f0 + w, *f2 = f1 + w;
			double d0 = x0[c2], d1 = x1[c2 + 1], d2 = x2[c2 + 2], d3 = x3[c2 + 3];
			ROWS_ROWS(v8d, 8, wide);
			ROWS_ROWS(v4d, 4, 1);
		}
		for (; a < a_hi; a++) /* the last rows (or a narrow block), one by one */
			for (int i = 0; i < nbk; i++) {
				double *xi = P[c2 + i];
				int ci = c2 + i;
				for (int c = c_from; c < ci; c++)
					xi[a] -= P[c][a] * Ff[(size_t)w * c + ci];
				xi[a] /= xi[ci];
			}
	}
}

/* panel_update's block: NW rows from a on of the four columns x0 .. x3 take the updates of
 * columns 0 .. k - 1 */
#define UPDATE_ROWS(V, NW, more) \
	for (; (more) && a + NW - 1 < a_hi; a += NW) { \
		V X0 = ldv(V, x0 + a), X1 = ldv(V, x1 + a); \
		V X2 = ldv(V, x2 + a), X3 = ldv(V, x3 + a); \
		TAKE_UPDATES(V, 0, k, Fu + (size_t)ldu * c + (c2 - c_lo)); \
		stv(V, x0 + a, X0); \
		stv(V, x1 + a, X1); \
		stv(V, x2 + a, X2); \
		stv(V, x3 + a, X3); \
	}

/* Columns c_lo .. c_hi - 1 of the panel (c_lo >= k; in place, P as in panel_factor())
 * take the updates of its columns 0 .. k - 1, factorized: entry (a, c') -= l_ac
 * Fu[ldu c + c' - c_lo] for c = 0 .. k - 1 in that order, Fu[ldu c + c' - c_lo] = l_c'c d_c;
 * rows a_lo .. a_hi - 1, those at or below each column's diagonal only. The first k terms
 * of each entry as panel_factor() and panel_rows() give them on the whole panel: with
 * c_from = k they add the rest, so a large panel's diagonal block can go in two halves
 * with the rows between them on the threads (supernodal.c). */
FR_INLINE void panel_update_body(double *const *restrict P, int k, int c_lo, int c_hi,
				 int a_lo, int a_hi, const double *restrict Fu, int ldu, int wide)
{
	for (int c2 = c_lo; c2 < c_hi; c2 += 4) {
		int nbk = c_hi - c2 < 4 ? c_hi - c2 : 4, a = a_lo > c2 ? a_lo : c2;
		double *x0 = P[c2];
		if (nbk == 4) {
			double *x1 = P[c2 + 1], *x2 = P[c2 + 2], *x3 = P[c2 + 3];
			int a3 = c2 + 3 < a_hi ? c2 + 3 : a_hi;
			if (a < a3) {
				TAKE_UPDATES_LOWER(a, a3, 0, k, Fu + (size_t)ldu * c + (c2 - c_lo));
				a = a3;
			}
			UPDATE_ROWS(v8d, 8, wide);
			UPDATE_ROWS(v4d, 4, 1);
		}
		for (; a < a_hi; a++) /* the last rows (or a narrow block), one by one */
			for (int i = 0; i < nbk; i++)
				if (a >= c2 + i)
					for (int c = 0; c < k; c++)
						P[c2 + i][a] -= P[c][a] * Fu[(size_t)ldu * c + c2 - c_lo + i];
	}
}

/* one set of kernels for the target TGT (a string for the target attribute, or empty for
 * the build's own), rows by eight when WIDE */
#define FR_DENSE_SET(SUFFIX, TGT, WIDE) \
	TGT static void gemm_sub_##SUFFIX(int m1, int m2, int k, const double *const *A, \
					  const double *B, double *W, const size_t *off, \
					  const int *map, int dense) \
	{ \
		gemm_sub_body(m1, m2, k, A, B, W, off, map, dense, WIDE); \
	} \
	TGT static int panel_factor_##SUFFIX(double *const *P, int rows, int w, int c_from, \
					     double *F) \
	{ /* (c_from 0 a constant in its own copy: the whole panel's loops as they were) */ \
		if (!c_from) \
			return panel_factor_body(P, rows, w, 0, F, WIDE); \
		return panel_factor_body(P, rows, w, c_from, F, WIDE); \
	} \
	TGT static void panel_rows_##SUFFIX(double *const *P, int w, int c_from, int a_lo, \
					    int a_hi, const double *Ff) \
	{ \
		if (!c_from) \
			panel_rows_body(P, w, 0, a_lo, a_hi, Ff, WIDE); \
		else \
			panel_rows_body(P, w, c_from, a_lo, a_hi, Ff, WIDE); \
	} \
	TGT static void panel_update_##SUFFIX(double *const *P, int k, int c_lo, int c_hi, \
					      int a_lo, int a_hi, const double *Fu, int ldu) \
	{ \
		panel_update_body(P, k, c_lo, c_hi, a_lo, a_hi, Fu, ldu, WIDE); \
	}

FR_DENSE_SET(sse2, , 0)
#ifdef FR_X86_PATHS
FR_DENSE_SET(avx2, __attribute__((target("avx2"))), 0)
FR_DENSE_SET(avx512, __attribute__((target("avx512f"))), 1)
#endif

static const fr_dense sets[] = {
	[FR_SIMD_SSE2] = {"sse2", gemm_sub_sse2, panel_factor_sse2, panel_rows_sse2,
			  panel_update_sse2},
#ifdef FR_X86_PATHS
	[FR_SIMD_AVX2] = {"avx2", gemm_sub_avx2, panel_factor_avx2, panel_rows_avx2,
			  panel_update_avx2},
	[FR_SIMD_AVX512] = {"avx512", gemm_sub_avx512, panel_factor_avx512, panel_rows_avx512,
			    panel_update_avx512},
#endif
};

int fr_dense_widest(void)
{
#ifdef FR_X86_PATHS
	__builtin_cpu_init();
	if (__builtin_cpu_supports("avx512f"))
		return FR_SIMD_AVX512;
	if (__builtin_cpu_supports("avx2"))
		return FR_SIMD_AVX2;
#endif
	return FR_SIMD_SSE2;
}

int fr_dense_path(const char *name)
{
	if (!name || !*name || !strcmp(name, "auto"))
		return FR_SIMD_AUTO;
	for (int p = FR_SIMD_SSE2; p <= FR_SIMD_AVX512; p++)
		if (!strcmp(name, fr_dense_name(p)))
			return p;
	return -1;
}

const char *fr_dense_name(int path)
{
	static const char *names[] = {"auto", "sse2", "avx2", "avx512"};
	return path >= 0 && path <= FR_SIMD_AVX512 ? names[path] : "?";
}

const fr_dense *fr_dense_kernels(int path)
{
	int widest = fr_dense_widest();
	if (path <= FR_SIMD_AUTO || path > widest)
		path = widest;
	return &sets[path];
}
