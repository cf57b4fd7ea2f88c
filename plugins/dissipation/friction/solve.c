/* M v = f on the factor: both components at once; and the factor applied to a noise vector
 * (B z with M = B B'), what thermal forces need. */
#include <stdlib.h>

#include "../substrate.h"
#include "friction.h"

/* P M P' = L D L': gather f in the factor's order (x, y interleaved: one pass over L serves
 * both), solve L z = b, D w = z (folded into the forward pass), L' u = w, scatter.
 * Hand-written rather than cholmod_solve2: no permuted copies in between, and a row's x and
 * y are one two-lane vector, which halves the loads and stores of the inner loops that set
 * the pace. Each solve adds its predicted cost to the work the policy accounts (policy.c).
 * With eta = 0 M is diagonal: substrate friction, no factor at all. On one thread, after a
 * refresh by supernodes, by its supernodes (solve_supernodes()).
 *
 * On several threads, by subtrees of the factor's elimination tree (parent of column j:
 * its first row below the diagonal; the rows of every column are sorted, as CHOLMOD and
 * every kernel here keep them): a subtree's rows receive only from its own columns, so the
 * subtrees go forward in parallel, each column's entries in rows above its subtree (its
 * deferred tail) waiting; then, in the serial order of the columns, the deferred tails and
 * the columns of the top. Backward the other way: the top first, then the subtrees. Each
 * row receives the same terms in the same order as in the serial pass: the solution has
 * the same bits for every number of threads (tests/test_physics.c, `refresh_threads`). */

#define LV FR_SOLVE_LEVELS

/* the partition's arrays in s->spart: level[j] (0 .. LV - 1, LV: the serial top), bin[j]
 * (within its level; -1 at the top), cut[k n + j] (the end of column j's entries applied
 * at level k or below: those in rows of level <= k), the lists of the levels' bins and
 * the top's, lptr[k nb + b] */
typedef struct part {
	int *level, *bin, *cut, *list, *lptr;
} part;

static part part_of(const fr_st *s)
{
	int n = s->n, *sp = s->spart;
	return (part){sp, sp + n, sp + 2 * (size_t)n, sp + (2 + (size_t)LV) * n,
		      sp + (3 + 2 * (size_t)LV) * n};
}

/* The levels and bins made a partition of the tree parent[] into subtrees again, if they
 * are no longer one: each column's parent must be above its level, or in its level's bin,
 * or both at the top; a parent that is not goes to the top with its ancestors (its other
 * children stay where they are, roots of their subtrees now). The top's columns. */
static int repair_subtrees(int n, const int *parent, int *level, int *bin)
{
	int top = 0;
	for (int j = 0; j < n; j++) {
		int p = parent[j];
		if (p >= 0 && level[p] <= level[j] &&
		    (level[p] < level[j] || (level[j] < LV && bin[p] != bin[j])))
			for (int q = p; q >= 0 && level[q] != LV; q = parent[q]) {
				level[q] = LV;
				bin[q] = -1;
			}
	}
	for (int j = 0; j < n; j++)
		top += level[j] == LV;
	return top;
}

/* The levels anew: level 0's bins are whole subtrees of the tree (fr_subtrees, each
 * column weighing its entries), the rest is the top; each further level splits the top's
 * own forest the same way, its rows weighing the entries that land in them (a row receives
 * all its terms at its own level), while more than 1 / FR_SOLVE_REST of all entries lands
 * in the top. 0 if out of memory. */
static int levels_anew(fr_st *s, int nb, const int *parent, part pt)
{
	const cholmod_factor *L = s->L;
	int n = s->n, nlev = 1;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	int *wk = malloc((5 * (size_t)n + 1) * sizeof(int));
	double *own = calloc(2 * (size_t)n + 1, sizeof(double));
	if (!wk || !own) {
		free(wk);
		free(own);
		return 0;
	}
	int *idx = wk + 3 * n, *tpar = wk + 4 * n;
	double total = 0;
	for (int j = 0; j < n; j++) {
		own[j] = Lnz[j];
		total += Lnz[j];
	}
	fr_subtrees(n, parent, own, nb, pt.bin, wk, own + n);
	for (int j = 0; j < n; j++)
		pt.level[j] = pt.bin[j] >= 0 ? 0 : LV;
	/* each top row's entries: from the first row of each column at the top on */
	for (int j = 0; j < n; j++)
		own[j] = 0;
	for (int j = 0; j < n; j++) {
		int end = Lp[j] + Lnz[j], q = end;
		while (q > Lp[j] + 1 && pt.level[Li[q - 1]] == LV)
			q--;
		for (; q < end; q++)
			own[Li[q]]++;
	}
	int most = s->solve_levels_most < 1 ? 1 : s->solve_levels_most > LV ? LV
									  : s->solve_levels_most;
	for (; nlev < most; nlev++) {
		int m = 0;
		double top = 0;
		for (int j = 0; j < n; j++)
			if (pt.level[j] == LV) {
				idx[j] = m++;
				top += own[j];
			}
		if (m < 2 * nb || top * FR_SOLVE_REST < total)
			break;
		/* the top's forest, compact, in the same order (its parents are at the top) */
		double *tw = own + n;
		for (int j = 0, q = 0; j < n; j++)
			if (pt.level[j] == LV) {
				tpar[q] = parent[j] >= 0 ? idx[parent[j]] : -1;
				tw[q++] = own[j];
			}
		int *tmp = malloc(((size_t)m + 1) * sizeof(int));
		double *tsub = malloc(((size_t)m + 1) * sizeof(double));
		if (!tmp || !tsub) {
			free(tmp);
			free(tsub);
			free(wk);
			free(own);
			return 0;
		}
		fr_subtrees(m, tpar, tw, nb, tmp, wk, tsub);
		for (int j = 0, q = 0; j < n; j++)
			if (pt.level[j] == LV && tmp[q++] >= 0) {
				pt.level[j] = nlev;
				pt.bin[j] = tmp[q - 1];
			}
		free(tmp);
		free(tsub);
	}
	s->solve_levels = nlev;
	free(wk);
	free(own);
	return 1;
}

/* the cuts and lists of the partition, by PART_RANGES ranges of columns */
#define PART_RANGES 8

typedef struct part_job {
	fr_st *s;
	part pt;
	int nb;
	int cnt[PART_RANGES][64 * LV + 1]; /* each range's columns in each list, then its
					    * first slot there */
} part_job;

/* the lists column j goes in, in increasing order of level (the top's last): at level k,
 * bin b, list k nb + b if j is its own or has entries in its rows; the top's, LV nb, if j
 * is at the top or has entries there. Their number. */
static int lists_of(const fr_st *s, part pt, int nb, int j, int *q)
{
	const int *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz;
	int n = s->n, start = Lp[j] + 1, nq = 0;
	for (int k = 0; k < LV; k++) {
		int c = pt.cut[(size_t)k * n + j];
		if (k == pt.level[j])
			q[nq++] = k * nb + pt.bin[j];
		else if (k > pt.level[j] && c > start)
			q[nq++] = k * nb + pt.bin[Li[start]];
		start = c;
	}
	if (pt.level[j] == LV || start < Lp[j] + Lnz[j])
		q[nq++] = LV * nb;
	return nq;
}

/* range r: its columns' cuts (rows sorted go up the tree, their levels never down), and
 * its count in each list */
static void cuts_range(void *arg, int r)
{
	part_job *pj = arg;
	const fr_st *s = pj->s;
	const int *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz;
	int n = s->n, *cnt = pj->cnt[r], q[LV + 1];
	part pt = pj->pt;
	for (int j = (int)((long)n * r / PART_RANGES); j < (long)n * (r + 1) / PART_RANGES; j++) {
		int p = Lp[j] + Lnz[j];
		for (int k = LV - 1; k >= 0; k--) {
			if (k < pt.level[j]) {
				pt.cut[(size_t)k * n + j] = Lp[j] + 1;
				continue;
			}
			while (p > Lp[j] + 1 && pt.level[Li[p - 1]] > k)
				p--;
			pt.cut[(size_t)k * n + j] = p;
		}
		for (int u = lists_of(s, pt, pj->nb, j, q) - 1; u >= 0; u--)
			cnt[q[u]]++;
	}
}

/* range r: its columns into the lists from its first slots */
static void lists_range(void *arg, int r)
{
	part_job *pj = arg;
	int n = pj->s->n, *at = pj->cnt[r], q[LV + 1];
	for (int j = (int)((long)n * r / PART_RANGES); j < (long)n * (r + 1) / PART_RANGES; j++)
		for (int u = lists_of(pj->s, pj->pt, pj->nb, j, q) - 1; u >= 0; u--)
			pj->pt.list[at[q[u]]++] = j;
}

/* the partition of the columns for nb bins in s->spart (part_of()), made once per pattern:
 * the levels and bins of the last partition are kept, repaired where they are no longer
 * whole subtrees of the factor's tree (a T1's updates or a refresh on the kept ordering
 * change the tree only here and there; any such bins give the same bits, only the balance
 * drifts), until the repairs have grown the serial top by FR_SOLVE_GROWTH; then made anew.
 * The cuts and lists always. VM_OK or VM_ENOMEM. */
static int partition(fr_st *s, int nb)
{
	const cholmod_factor *L = s->L;
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	size_t size = (3 + 2 * (size_t)LV) * n + 64 * LV + 2;
	if (!s->spart && !(s->spart = malloc(size * sizeof(int))))
		return VM_ENOMEM;
	if (!s->sv && !(s->sv = malloc(((size_t)n + 1) * sizeof(vm_v2d))))
		return VM_ENOMEM;
	part pt = part_of(s);
	int *parent = malloc(((size_t)n + 1) * sizeof(int));
	if (!parent)
		return VM_ENOMEM;
	for (int j = 0; j < n; j++)
		parent[j] = Lnz[j] > 1 ? Li[Lp[j] + 1] : -1;
	if (s->solve_bins != nb ||
	    repair_subtrees(n, parent, pt.level, pt.bin) > FR_SOLVE_GROWTH * s->solve_top0 + 16) {
		s->solve_bins = 0;
		if (!levels_anew(s, nb, parent, pt)) {
			free(parent);
			return VM_ENOMEM;
		}
		s->solve_top0 = 0;
		for (int j = 0; j < n; j++)
			s->solve_top0 += pt.level[j] == LV;
	}
	free(parent);
	/* the cuts and the lists by ranges of columns on the threads: each range counts its
	 * columns in each list, the counts become each range's first slot in the list */
	part_job pj = {s, pt, nb, {{0}}};
	int nl = LV * nb + 1;
	fr_parallel(s, PART_RANGES, cuts_range, &pj);
	pt.lptr[0] = 0;
	for (int q = 0; q < nl; q++) {
		int at = pt.lptr[q];
		for (int r = 0; r < PART_RANGES; r++) {
			int c = pj.cnt[r][q];
			pj.cnt[r][q] = at;
			at += c;
		}
		pt.lptr[q + 1] = at;
	}
	fr_parallel(s, PART_RANGES, lists_range, &pj);
	s->solve_bins = nb;
	s->solve_gen = s->gen;
	return VM_OK;
}
typedef struct solve_job {
	fr_st *s;
	vm_v2d *b;
	int k; /* the level now */
} solve_job;

/* level k's bin forward: its list's columns in increasing order; a column of its own up to
 * the rows above its level, keeping the value before the pivot for them, the others' (of
 * lower levels) their entries in its rows, from their values kept */
static void forward_bin(void *arg, int bn)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i;
	const double *Lx = L->x;
	part pt = part_of(s);
	int n = s->n, k = sj->k, q = k * s->solve_bins + bn;
	const int *cut = pt.cut + (size_t)k * n, *below = k > 0 ? cut - n : NULL;
	vm_v2d *restrict b = sj->b, *restrict sv = s->sv;
	for (int u = pt.lptr[q]; u < pt.lptr[q + 1]; u++) {
		int j = pt.list[u], end = cut[j];
		if (pt.level[j] == k) {
			vm_v2d bj = b[j];
			for (int p = Lp[j] + 1; p < end; p++)
				b[Li[p]] -= Lx[p] * bj;
			sv[j] = bj;
			b[j] = bj / Lx[Lp[j]];
			continue;
		}
		vm_v2d bj = sv[j];
		for (int p = below[j]; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
	}
}

/* column j of L' u = w: row j from the rows below it, two sums of alternate entries */
static inline void backward_col(const int *Lp, const int *Li, const int *Lnz, const double *Lx,
				vm_v2d *restrict b, int j)
{
	int p = Lp[j] + 1, end = Lp[j] + Lnz[j];
	vm_v2d b0 = b[j], b1 = {0, 0};
	for (; p + 1 < end; p += 2) {
		b0 -= Lx[p] * b[Li[p]];
		b1 -= Lx[p + 1] * b[Li[p + 1]];
	}
	if (p < end)
		b0 -= Lx[p] * b[Li[p]];
	b[j] = b0 + b1;
}

/* The serial solve on the supernodes of the refresh that made the factor (supernodal.c):
 * the columns f .. l of a supernode have rows c + 1 .. l, then the same rows T below l,
 * so each column's row numbers are known without reading its own (the first column's
 * T serves all). The same operations in the same order as column by column, only fewer
 * loads: 72% of the 200 x 200 box's entries are in a supernode's later columns, and a
 * solve streams the factor from memory (12 bytes an entry, of which the row is 4). A
 * column whose count is not its supernode's goes by its own rows. */
static void solve_supernodes(const fr_st *s, vm_v2d *restrict b)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz, *first = s->sn_first;
	const double *Lx = L->x;
	for (int J = 0; J < s->sn_ns; J++) {
		int f = first[J], l = first[J + 1] - 1;
		if (f == l) { /* one column (most supernodes): its own rows */
			int p = Lp[f], end = p + Lnz[f];
			vm_v2d bf = b[f];
			for (p++; p < end; p++)
				b[Li[p]] -= Lx[p] * bf;
			b[f] = bf / Lx[Lp[f]];
			continue;
		}
		int nt = Lnz[f] - (l - f + 1);
		const int *T = Li + Lp[f] + (l - f + 1);
		for (int c = f; c <= l; c++) {
			int p = Lp[c], k = l - c;
			const double *x = Lx + p + 1;
			vm_v2d bc = b[c];
			if (Lnz[c] != k + nt + 1) {
				for (int q = p + 1; q < p + Lnz[c]; q++)
					b[Li[q]] -= Lx[q] * bc;
			} else {
				for (int i = 0; i < k; i++)
					b[c + 1 + i] -= x[i] * bc;
				for (int i = 0; i < nt; i++)
					b[T[i]] -= x[k + i] * bc;
			}
			b[c] = bc / Lx[p];
		}
	}
	/* backward: column c's row from the rows below it, entries at even positions into
	 * b0 and odd into b1 (backward_col's sums) */
	for (int J = s->sn_ns - 1; J >= 0; J--) {
		int f = first[J], l = first[J + 1] - 1;
		if (f == l) {
			backward_col(Lp, Li, Lnz, Lx, b, f);
			continue;
		}
		int nt = Lnz[f] - (l - f + 1);
		const int *T = Li + Lp[f] + (l - f + 1);
		for (int c = l; c >= f; c--) {
			int k = l - c, q = 0, i = 0;
			if (Lnz[c] != k + nt + 1) {
				backward_col(Lp, Li, Lnz, Lx, b, c);
				continue;
			}
			const double *x = Lx + Lp[c] + 1, *y = x + k;
			vm_v2d b0 = b[c], b1 = {0, 0};
			for (; q + 1 < k; q += 2) {
				b0 -= x[q] * b[c + 1 + q];
				b1 -= x[q + 1] * b[c + 2 + q];
			}
			if (q < k) { /* k odd: the tail begins at an odd position */
				b0 -= x[q] * b[c + 1 + q];
				if (nt > 0) {
					b1 -= y[0] * b[T[0]];
					i = 1;
				}
			}
			for (; i + 1 < nt; i += 2) {
				b0 -= y[i] * b[T[i]];
				b1 -= y[i + 1] * b[T[i + 1]];
			}
			if (i < nt)
				b0 -= y[i] * b[T[i]];
			b[c] = b0 + b1;
		}
	}
}

/* level k's bin backward: its own columns in decreasing order, after the levels above */
static void backward_bin(void *arg, int bn)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	part pt = part_of(s);
	int k = sj->k, q = k * s->solve_bins + bn;
	for (int u = pt.lptr[q + 1] - 1; u >= pt.lptr[q]; u--)
		if (pt.level[pt.list[u]] == k)
			backward_col(L->p, L->i, L->nz, L->x, sj->b, pt.list[u]);
}

/* The forward and backward passes on nb > 1 threads (the partition made): forward, the
 * levels from 0 up, each level's bins in parallel, then the top in the serial order (its
 * own columns whole, the others' entries in its rows); backward the other way. Each row
 * receives all its terms at its own level from columns in increasing order, as in the
 * serial pass. */
static void solve_parallel(fr_st *s, vm_v2d *restrict b, int nb)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	part pt = part_of(s);
	int n = s->n, nl = LV * nb;
	const int *cut = pt.cut + (size_t)(LV - 1) * n;
	solve_job sj = {s, b, 0};
	for (sj.k = 0; sj.k < s->solve_levels; sj.k++)
		fr_parallel(s, nb, forward_bin, &sj);
	for (int u = pt.lptr[nl]; u < pt.lptr[nl + 1]; u++) {
		int j = pt.list[u], end = Lp[j] + Lnz[j];
		if (pt.level[j] == LV) {
			vm_v2d bj = b[j];
			for (int p = Lp[j] + 1; p < end; p++)
				b[Li[p]] -= Lx[p] * bj;
			b[j] = bj / Lx[Lp[j]];
			continue;
		}
		vm_v2d bj = s->sv[j];
		for (int p = cut[j]; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
	}
	for (int u = pt.lptr[nl + 1] - 1; u >= pt.lptr[nl]; u--)
		if (pt.level[pt.list[u]] == LV)
			backward_col(Lp, Li, Lnz, Lx, b, pt.list[u]);
	for (sj.k = s->solve_levels - 1; sj.k >= 0; sj.k--)
		fr_parallel(s, nb, backward_bin, &sj);
}

int fr_solve(void *s_, vm_ctx *ctx, const vm_eval *at, const double *f, double *v)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_velocity(m, s->c.xi, f, v);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	/* a row's (x, y) as one two-lane vector: one load, one multiply-add, one store */
	vm_v2d *restrict b = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		b[k] = (vm_v2d){f[2 * i], f[2 * i + 1]};
	}
	s->ctx = ctx; /* the run's threads, for this call */
	int nb = fr_threads(s), rc = VM_OK;
	nb = nb > 64 ? 64 : nb;
	if (nb > 1 && (s->solve_gen != s->gen || s->solve_bins != nb))
		rc = partition(s, nb);
	if (rc) {
		rc = ctx->host->error(ctx, VM_ENOMEM, "out of memory partitioning the factor for "
				      "%d threads", nb);
	} else if (nb > 1) {
		solve_parallel(s, b, nb);
	} else if (s->solve_supernodes && s->sn_valid && s->sn_gen == s->gen) {
		solve_supernodes(s, b);
	} else {
		for (int j = 0; j < n; j++) {
			int p = Lp[j], end = p + Lnz[j];
			vm_v2d bj = b[j];
			for (p++; p < end; p++)
				b[Li[p]] -= Lx[p] * bj;
			b[j] = bj / Lx[Lp[j]];
		}
		for (int j = n - 1; j >= 0; j--)
			backward_col(Lp, Li, Lnz, Lx, b, j);
	}
	s->ctx = NULL;
	if (rc)
		return rc;
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		v[2 * i] = b[k][0];
		v[2 * i + 1] = b[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		v[2 * s->fixedv[k]] = 0;
		v[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}

/* B z for B = P' L D^(1/2) (so B B' = P' L D L' P = M), both components at once: z's
 * entries are independent, so which row of the factor each feeds does not matter; fixed
 * vertices get 0. One pass over L, the cost of half a solve. With eta = 0, sqrt(xi) z. */
int fr_noise(void *s_, vm_ctx *ctx, const vm_eval *at, const double *z, double *out)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_noise(m, s->c.xi, z, out);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, 0.5 * fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	vm_v2d *restrict y = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++)
		y[k] = (vm_v2d){0, 0};
	/* y = L w, w_j = sqrt(D_j) z_j: column j of L (unit diagonal) times w_j */
	for (int j = 0; j < n; j++) {
		int p = Lp[j], end = p + Lnz[j], i = s->pvert[j];
		vm_v2d w = sqrt(Lx[p]) * (vm_v2d){z[2 * i], z[2 * i + 1]};
		y[j] += w;
		for (p++; p < end; p++)
			y[Li[p]] += Lx[p] * w;
	}
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		out[2 * i] = y[k][0];
		out[2 * i + 1] = y[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		out[2 * s->fixedv[k]] = 0;
		out[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}
