/* The numeric pass of a refresh for large factors: left-looking supernodal LDL', written
 * into the simplicial storage that the solves and the rank-1 updates use; on the run's
 * threads by independent subtrees, the same bits for every number of threads.
 *
 * Nested dissection puts most of the work of a large factor in the dense columns of the
 * separators (200 x 200 box: 90% of the multiply-adds in supernodes at least 16 columns
 * wide). The up-looking pass (refresh.c) does them one entry at a time, reading each
 * column again for every row of it: bound by memory. Here a supernode J (columns f .. l
 * with the same rows below l, T_J) is assembled as a dense panel (rows R_J = f .. l,
 * T_J), every earlier supernode K whose rows reach J subtracts L_K D_K L_K' on those rows
 * as one dense product, and the panel is factorized in place (the dense kernels, in
 * dense.c for each vector unit).
 *
 * In the simplicial storage column f + t of a supernode keeps rows f + t .. l and T: its
 * tail starts (w - t) entries after its diagonal, so the supernode's tail is a dense block
 * whose columns lie apart. The panel is those columns themselves: its column t from row t
 * on, row a at P[t][a] (panel_of), the part above each diagonal never touched, so that
 * nothing is copied (a panel apart and its copy back were 0.2-0.4 ms of the 200 x 200
 * box's 30 ms refresh, one thread). Column patterns come first, from the same reach in the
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

#ifdef FR_REACH_PROBES /* (split further by the refresh's marks: reach.c) */
#define FR_KIND_PROBES
#endif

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
	size_t *off;       /* [widest] a column's offset from the factor's values */
	const double **A;  /* [widest] K's columns */
	double **P;        /* [widest] J's panel, its columns in the factor: row a (a >= c) of
			    * column c at P[c][a] */
	double *F;         /* [4 widest] the panel's multipliers */
	double *Y;         /* [most] D_K L_K' */
	int ok, columns;   /* columns: its supernodes done by one_column() */
} bin;

typedef struct job {
	fr_st *s;
	const int *first, *sup, *cnt, *list, *lptr;
	/* J's updates: scnt[J] of them from sbeg[J] on in the schedule of J's bin (owner[J],
	 * the top's: nb) */
	const int *owner, *sbeg, *scnt;
	upd *const *sched;
	int nb;
	bin *bins;
	const fr_dense *dk; /* the dense kernels (dense.c) */
} job;

/* J's updates in the schedule's order */
static const upd *updates_of(const job *jb, int J)
{
	int b = jb->owner[J] < 0 ? jb->nb : jb->owner[J];
	return jb->sched[b] + jb->sbeg[J];
}

/* Columns c_lo .. c_hi - 1 of J's panel P (its columns in the factor, nr rows; J's rows'
 * positions in relpos): M's entries, then the updates of J's schedule in its order,
 * restricted to those columns (the rows of K from the first in them on): each entry
 * receives the same operations as on the whole panel. bn: the map, column pointers and
 * products. */
static void panel_cols(const job *jb, bin *bn, double *const *P, const int *relpos, int J,
		       int c_lo, int c_hi)
{
	fr_st *s = jb->s;
	cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *first = jb->first, *cnt = jb->cnt;
	double *Lx = L->x, eta = s->c.eta, xi = s->c.xi, *Y = bn->Y;
	int *map = bn->map, f = first[J], nr = cnt[f];
	/* the panel = M's columns, lower part (in P M P' order) */
	for (int c = c_lo; c < c_hi; c++) {
		const int *a = s->padj + FR_ADJ * (size_t)(f + c);
		memset(P[c] + c, 0, (size_t)(nr - c) * sizeof(double));
		P[c][c] = xi + eta * a[0];
		for (int q = 0; q < a[0]; q++)
			if (a[1 + q] > f + c)
				P[c][relpos[a[1 + q]]] -= eta;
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
		if (wk == 1) { /* one column: the panel -= l d l' directly */
			const double *col = Lx + Lp[fk] + 1 + p;
			double d = Lx[Lp[fk]];
			for (int b = b0; b < m2; b++) {
				double *x = P[T[b] - f], y = d * col[b];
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
			bn->off[b - b0] = (size_t)(P[T[b] - f] - Lx);
		jb->dk->gemm_sub(m1 - b0, m2 - b0, wk, bn->A, Y, Lx, bn->off, map,
			 map[m1 - 1 - b0] - map[0] == m1 - 1 - b0);
	}
}

/* the panel of the supernode of columns f .. f + w - 1: its columns in the factor, column
 * c from its diagonal (row c of the panel) on, with the supernode's rows in the panel's
 * order (a supernode's columns share their rows below it), so that row a is at P[c][a] */
static void panel_of(const cholmod_factor *L, int f, int w, double **P)
{
	const int *Lp = L->p;
	for (int c = 0; c < w; c++)
		P[c] = (double *)L->x + Lp[f + c] - c;
}

/* Supernode J of one column from the updates in its schedule, on the factor's column
 * itself: 0 if the pivot is not positive. A panel of one column is the column (rows f and
 * T_J, in its pattern's order), so the assembly and the updates go straight into its
 * entries, a one-column K's rows find theirs as they are used (no map), and the
 * factorization is the division by the pivot, with nothing to copy back. Each entry
 * receives the operations one() gives it on the panel, in the same order: M's entry,
 * then each K's term (one product l d l' from a one-column K; from a wider K the sum of
 * its columns' products that gemm_sub() forms), then the division (tests/test_physics.c,
 * `refresh_one_column`, compares the two). Most supernodes of a large factor are one
 * column (60,604 of 64,670 on the 200 x 200 box), each with a few updates: one()'s
 * bookkeeping around them (the panel's zeroing, the maps, the two kernels' calls) is
 * what this leaves out. */
static int one_column(const job *jb, bin *bn, int J)
{
	fr_st *s = jb->s;
	cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *first = jb->first, *cnt = jb->cnt;
	int *relpos = bn->relpos, *map = bn->map, f = first[J], nr = cnt[f];
	double *Lx = L->x, *x = Lx + Lp[f], eta = s->c.eta, *Y = bn->Y;
	const int *R = Li + Lp[f];
	for (int q = 0; q < nr; q++)
		relpos[R[q]] = q;
	const int *adj = s->padj + FR_ADJ * (size_t)f;
	memset(x, 0, (size_t)nr * sizeof(double));
	x[0] = s->c.xi + eta * adj[0];
	for (int q = 0; q < adj[0]; q++)
		if (adj[1 + q] > f)
			x[relpos[adj[1 + q]]] -= eta;
	/* each K's rows from f on (T[0] = f: its one row in J, m2 = 1) */
	const upd *su = updates_of(jb, J);
	for (int u = 0; u < jb->scnt[J]; u++) {
		int K = su[u].K, p = su[u].p, fk = first[K], wk = first[K + 1] - fk;
		int m1 = cnt[fk] - wk - p;
		const int *T = Li + Lp[fk] + wk + p;
		if (wk == 1) {
			const double *col = Lx + Lp[fk] + 1 + p;
			double y = Lx[Lp[fk]] * col[0];
			for (int a = 0; a < m1; a++)
				x[relpos[T[a]]] -= col[a] * y;
			continue;
		}
		for (int t = 0; t < wk; t++) {
			const double *col = Lx + Lp[fk + t] + (wk - t) + p;
			bn->A[t] = col;
			Y[t] = Lx[Lp[fk + t]] * col[0];
		}
		for (int a = 0; a < m1; a++)
			map[a] = relpos[T[a]];
		bn->off[0] = 0;
		jb->dk->gemm_sub(m1, 1, wk, bn->A, Y, x, bn->off, map,
				 map[m1 - 1] - map[0] == m1 - 1);
	}
	double d = x[0];
	if (!(d > 0))
		return 0;
	for (int a = 1; a < nr; a++)
		x[a] /= d;
	return 1;
}

/* Supernode J from the updates in its schedule: 0 if a pivot is not positive. */
static int one(const job *jb, bin *bn, int J)
{
	cholmod_factor *L = jb->s->L;
	const int *Lp = L->p, *Li = L->i;
	int f = jb->first[J], w = jb->first[J + 1] - f, nr = jb->cnt[f];
	if (w == 1 && jb->s->column_path) {
		bn->columns++;
		return one_column(jb, bn, J);
	}
	const int *R = Li + Lp[f];
	for (int q = 0; q < nr; q++)
		bn->relpos[R[q]] = q;
	panel_of(L, f, w, bn->P);
	panel_cols(jb, bn, bn->P, bn->relpos, J, 0, w);
	return jb->dk->panel_factor(bn->P, nr, w, 0, bn->F) == w;
}

#ifdef FR_KIND_PROBES
/* Measurement only (built with -DFR_KIND_PROBES): each supernode's numeric step, and below
 * its step of the schedule's walk, through a function of its kind, one column, narrow
 * (2 .. 15 columns) or wide (16 on), so that callgrind's inclusive counts and perf's
 * call graphs split the refresh by kind (the friction README, "The supernodal refresh by
 * kind of supernode"). The empty asm after each call keeps it a call, not a jump. */
#define ONE_PROBE(kind) \
	static __attribute__((noinline, no_icf)) int one_##kind(const job *jb, bin *bn, \
								int J) \
	{ \
		int r = one(jb, bn, J); \
		__asm__ volatile("" ::: "memory"); \
		return r; \
	}
ONE_PROBE(col)
ONE_PROBE(narrow)
ONE_PROBE(wide)
#ifdef FR_REACH_PROBES
/* ... and with -DFR_REACH_PROBES the clean supernodes (no column marked dirty: the marks
 * are closed towards the root, so the last column tells) through functions of their own */
ONE_PROBE(col_clean)
ONE_PROBE(narrow_clean)
ONE_PROBE(wide_clean)
#endif
static int one_probed(const job *jb, bin *bn, int J)
{
	int w = jb->first[J + 1] - jb->first[J];
#ifdef FR_REACH_PROBES
	if (jb->s->dirty && !(jb->s->dirty[jb->first[J + 1] - 1] & 1))
		return w == 1 ? one_col_clean(jb, bn, J)
		       : w < 16 ? one_narrow_clean(jb, bn, J) : one_wide_clean(jb, bn, J);
#endif
	return w == 1 ? one_col(jb, bn, J) : w < 16 ? one_narrow(jb, bn, J) : one_wide(jb, bn, J);
}
#define one one_probed
#endif

/* a large supernode of the top on the threads: its panel's columns in nb ranges (the
 * assembly and the updates); its diagonal block's first h columns alone, their rows below
 * them in nb ranges, and those rows' updates to the columns h .. w - 1 in nb ranges; the
 * rest of the diagonal block alone; then the rows below it in nb ranges. Serially, the
 * diagonal block alone takes a quarter of the multiply-adds it takes whole. */
typedef struct top_job {
	const job *jb;
	int J, nb, cut[65];
	double *Ff;
	int a0, w, c_from, update; /* the rows from a0 on; panel_rows' w and c_from, or
				    * panel_update()'s k = w (update) */
} top_job;

static void top_cols(void *arg, int k)
{
	const top_job *tj = arg;
	const bin *b0 = tj->jb->bins;
	panel_cols(tj->jb, tj->jb->bins + k, b0->P, b0->relpos, tj->J, tj->cut[k], tj->cut[k + 1]);
}

static void top_rows(void *arg, int k)
{
	const top_job *tj = arg;
	int f = tj->jb->first[tj->J], w = tj->jb->first[tj->J + 1] - f, nr = tj->jb->cnt[f];
	int lo = tj->a0 + (int)((long)(nr - tj->a0) * k / tj->nb);
	int hi = tj->a0 + (int)((long)(nr - tj->a0) * (k + 1) / tj->nb);
	if (hi <= lo)
		return;
	if (tj->update)
		tj->jb->dk->panel_update(tj->jb->bins->P, tj->w, tj->w, w, lo, hi, tj->Ff,
					 w - tj->w);
	else
		tj->jb->dk->panel_rows(tj->jb->bins->P, tj->w, tj->c_from, lo, hi, tj->Ff);
}

/* Ff[ld c + c3 - o] = l_c3,c d_c for the columns c in [c_lo, c_hi) and c3 in (c, c3_hi),
 * c3 >= o (the multipliers of panel_rows and panel_update) */
static void multipliers(double *const *P, int c_lo, int c_hi, int c3_hi, int o, int ld,
			double *Ff)
{
	for (int c = c_lo; c < c_hi; c++)
		for (int c3 = c + 1 > o ? c + 1 : o; c3 < c3_hi; c3++)
			Ff[(size_t)ld * c + c3 - o] = P[c][c3] * P[c][c];
}

static int one_parallel(const job *jb, int J, int nb, double *Ff)
{
	fr_st *s = jb->s;
	bin *bn = jb->bins;
	const int *Lp = s->L->p, *Li = s->L->i;
	int f = jb->first[J], w = jb->first[J + 1] - f, nr = jb->cnt[f];
	const int *R = Li + Lp[f];
	double *const *P = bn->P;
	for (int q = 0; q < nr; q++)
		bn->relpos[R[q]] = q;
	panel_of(s->L, f, w, bn->P);
	top_job tj = {jb, J, nb, {0}, Ff, 0, 0, 0, 0};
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
	int h = (w / 2) & ~3; /* (a multiple of 4: the kernels' blocks; 0 below 8 columns) */
	if (h > 0) {
		if (jb->dk->panel_factor(P, h, h, 0, bn->F) != h)
			return 0;
		multipliers(P, 0, h, h, 0, h, Ff);
		tj.a0 = h, tj.w = h, tj.c_from = 0, tj.update = 0;
		fr_parallel(s, nb, top_rows, &tj);
		multipliers(P, 0, h, w, h, w - h, Ff);
		tj.update = 1;
		fr_parallel(s, nb, top_rows, &tj);
	}
	if (jb->dk->panel_factor(P, w, w, h, bn->F) != w)
		return 0;
	multipliers(P, h, w, w, 0, w, Ff);
	tj.a0 = w, tj.w = w, tj.c_from = h, tj.update = 0;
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

#ifdef FR_KIND_PROBES
#define WALK_PROBE(kind) \
	static __attribute__((noinline, no_icf)) void walk_##kind(const sched_job *sj, \
								  walk *wl, int b, int J) \
	{ \
		walk_one(sj, wl, b, J); \
		__asm__ volatile("" ::: "memory"); \
	}
WALK_PROBE(col)
WALK_PROBE(narrow)
WALK_PROBE(wide)
#ifdef FR_REACH_PROBES
WALK_PROBE(col_clean)
WALK_PROBE(narrow_clean)
WALK_PROBE(wide_clean)
#endif
static void walk_probed(const sched_job *sj, walk *wl, int b, int J)
{
	int w = sj->first[J + 1] - sj->first[J];
#ifdef FR_REACH_PROBES
	if (sj->s->dirty && !(sj->s->dirty[sj->first[J + 1] - 1] & 1)) {
		if (w == 1)
			walk_col_clean(sj, wl, b, J);
		else if (w < 16)
			walk_narrow_clean(sj, wl, b, J);
		else
			walk_wide_clean(sj, wl, b, J);
		return;
	}
#endif
	if (w == 1)
		walk_col(sj, wl, b, J);
	else if (w < 16)
		walk_narrow(sj, wl, b, J);
	else
		walk_wide(sj, wl, b, J);
}
#define walk_one walk_probed
#endif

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

/* The numeric factor on the patterns that fr_pattern() or fr_counts_laid() has put in the
 * factor (Li, Lnz), with the parents and column counts in wk and M gathered in padj
 * (symbolic.c). VM_OK, FR_PIVOT if a pivot is not positive, VM_ENOMEM. */
int fr_numeric_supernodal(fr_st *s)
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
	/* each bin's products D_K L_K': room for the largest panel of its own supernodes
	 * (the panels themselves are the factor's columns), the largest of all when the
	 * top's large supernodes use every bin's */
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
		dtot += (nb > 1 ? all : most[b]) + 1;
	dtot += ftop;
	size_t pbytes = (size_t)nb * wmax * 7 * sizeof(double); /* off, A, P, F (4 each) */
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
		bins[b].P = (double **)((size_t *)pw + 2 * (size_t)nb * wmax) + (size_t)b * wmax;
		bins[b].F = (double *)((size_t *)pw + 3 * (size_t)nb * wmax) + 4 * (size_t)b * wmax;
		bins[b].Y = dw;
		dw += (nb > 1 ? all : most[b]) + 1;
		bins[b].ok = 1;
		bins[b].columns = 0;
	}
	job jb = {s, first, sup, cnt, list, lptr, owner, sbeg, scnt, sched, nb, bins,
		  fr_dense_kernels(s->simd)};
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
	s->one_columns = 0;
	for (int b = 0; b < nb; b++)
		s->one_columns += bins[b].columns;
	rc = ok ? VM_OK : FR_PIVOT;
out:
	free(pw);
	free(own);
	for (int b = 0; b <= nb; b++)
		free(wl[b].u);
	return rc;
}
