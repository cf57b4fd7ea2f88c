/* M v = f on the factor: both components at once; and the factor applied to a noise vector
 * (B z with M = B B'), what thermal forces need. */
#include <stdlib.h>
#include <string.h>

#include "../substrate.h"
#include "friction.h"

/* P M P' = L D L': gather f in the factor's order (x, y interleaved: one pass over L serves
 * both), solve L z = b, D w = z (folded into the forward pass), L' u = w, scatter.
 * Hand-written rather than cholmod_solve2: no permuted copies in between, and a row's x and
 * y are one two-lane vector, which halves the loads and stores of the inner loops that set
 * the pace. Each solve adds its predicted cost to the work the policy accounts (policy.c).
 * With eta = 0 M is diagonal: substrate friction, no factor at all.
 *
 * On several threads, by subtrees of the factor's elimination tree (parent of column j:
 * its first row below the diagonal; the rows of every column are sorted, as CHOLMOD and
 * every kernel here keep them): a subtree's rows receive only from its own columns, so the
 * subtrees go forward in parallel, each column's entries in rows above its subtree (its
 * deferred tail) waiting; then, in the serial order of the columns, the deferred tails and
 * the columns of the top. Backward the other way: the top first, then the subtrees. Each
 * row receives the same terms in the same order as in the serial pass: the solution has
 * the same bits for every number of threads (tests/test_physics.c, `refresh_threads`). */

/* the partition's arrays in s->spart: bin[j] (0 .. nb - 1, -1: the serial top), cut[j]
 * (the end of column j's entries in rows of its own bin: its deferred tail follows), the
 * lists of the bins and the top's (2n at most: a column with a tail is in both), list b
 * from lptr[b] to lptr[b + 1] (the top's: b = nb) */
typedef struct part {
	int *bin, *cut, *list, *lptr;
} part;

static part part_of(const fr_st *s)
{
	int n = s->n, *sp = s->spart;
	return (part){sp, sp + n, sp + 2 * (size_t)n, sp + 4 * (size_t)n};
}

/* The bins made a partition of the tree parent[] into subtrees again, if they are no
 * longer one: each column's parent must be in its bin or at the top; a parent that is not
 * goes to the top with its ancestors (its other children stay where they are, roots of
 * their subtrees now). The top's columns. */
static int repair_subtrees(int n, const int *parent, int *bin)
{
	int top = 0;
	for (int j = 0; j < n; j++) {
		int p = parent[j];
		if (p >= 0 && bin[p] >= 0 && bin[p] != bin[j])
			for (int q = p; q >= 0 && bin[q] >= 0; q = parent[q])
				bin[q] = -1;
	}
	for (int j = 0; j < n; j++)
		top += bin[j] < 0;
	return top;
}

/* the cuts and lists of the partition, by PART_RANGES ranges of columns */
#define PART_RANGES 8

typedef struct part_job {
	fr_st *s;
	part pt;
	int nb;
	int cnt[PART_RANGES][64 + 1]; /* each range's columns in each list, then its first
				       * slot there */
} part_job;

/* range r: its columns' cuts (rows sorted go up the tree: a bin's column has rows of its
 * bin, then of the top), and its count in each list: a bin's for its own columns, the
 * top's for the top's and for those with a deferred tail */
static void cuts_range(void *arg, int r)
{
	part_job *pj = arg;
	const fr_st *s = pj->s;
	const int *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz;
	int n = s->n, nb = pj->nb, *cnt = pj->cnt[r];
	part pt = pj->pt;
	for (int j = (int)((long)n * r / PART_RANGES); j < (long)n * (r + 1) / PART_RANGES; j++) {
		int p = Lp[j] + Lnz[j];
		if (pt.bin[j] < 0) {
			pt.cut[j] = Lp[j] + 1;
			cnt[nb]++;
			continue;
		}
		while (p > Lp[j] + 1 && pt.bin[Li[p - 1]] < 0)
			p--;
		pt.cut[j] = p;
		cnt[pt.bin[j]]++;
		if (p < Lp[j] + Lnz[j])
			cnt[nb]++;
	}
}

/* range r: its columns into the lists from its first slots */
static void lists_range(void *arg, int r)
{
	part_job *pj = arg;
	const fr_st *s = pj->s;
	const int *Lp = s->L->p, *Lnz = s->L->nz;
	int n = s->n, nb = pj->nb, *at = pj->cnt[r];
	part pt = pj->pt;
	for (int j = (int)((long)n * r / PART_RANGES); j < (long)n * (r + 1) / PART_RANGES; j++) {
		if (pt.bin[j] >= 0)
			pt.list[at[pt.bin[j]]++] = j;
		if (pt.bin[j] < 0 || pt.cut[j] < Lp[j] + Lnz[j])
			pt.list[at[nb]++] = j;
	}
}

/* a candidate subtree by its work (its entries forward and backward less its tail's
 * forward, which the top does) */
typedef struct cand_w {
	double w;
	int j;
} cand_w;

/* the heavier first, ties by the lower root */
static int heavier(cand_w a, cand_w b)
{
	return a.w > b.w || (a.w == b.w && a.j < b.j);
}

/* The predicted work of a solve on nb threads, in entries of the factor, with the
 * candidates c[0 .. nc) (heaviest first) as the bins' subtrees, each to the bin with the
 * least work so far (bin[] set when bin is not NULL): the serial top's (its columns
 * forward and backward, the bins' deferred tails forward: serial) plus the busiest bin's
 * and two fork-joins' (fork each). */
static double predicted(int nc, const cand_w *c, double serial, int nb, double fork, int *bin)
{
	double load[64] = {0}, most = 0;
	for (int q = 0; q < nc; q++) {
		int b = 0;
		for (int r = 1; r < nb; r++)
			if (load[r] < load[b])
				b = r;
		load[b] += c[q].w;
		if (bin)
			bin[c[q].j] = b;
	}
	for (int b = 0; b < nb; b++)
		most = load[b] > most ? load[b] : most;
	return serial + most + 2 * fork;
}

/* each row's entries below the diagonal (rc), by PART_RANGES ranges of columns on the
 * threads into counts of their own (rcr: [PART_RANGES n]), then summed by ranges of rows */
typedef struct rows_job {
	const fr_st *s;
	int *rcr;
	double *rc;
} rows_job;

static void rows_count(void *arg, int r)
{
	const rows_job *rj = arg;
	const cholmod_factor *L = rj->s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	int n = rj->s->n, *cnt = rj->rcr + (size_t)r * n;
	for (int i = 0; i < n; i++)
		cnt[i] = 0;
	for (int j = (int)((long)n * r / PART_RANGES); j < (long)n * (r + 1) / PART_RANGES; j++)
		for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; p++)
			cnt[Li[p]]++;
}

static void rows_sum(void *arg, int r)
{
	const rows_job *rj = arg;
	int n = rj->s->n;
	for (int i = (int)((long)n * r / PART_RANGES); i < (long)n * (r + 1) / PART_RANGES; i++) {
		int c = 0;
		for (int q = 0; q < PART_RANGES; q++)
			c += rj->rcr[(size_t)q * n + i];
		rj->rc[i] = c;
	}
}

/* The bins anew (bin[j]: -1 the top) for the tree parent[], the subtrees that minimize the
 * predicted work (predicted()): from the tree's roots, the heaviest subtree is split (its
 * root to the top, down a chain of only children at once, its children candidates) while
 * the serial top's work alone is below the best so far (each split adds to it), and the
 * best of these partitions is taken. A column weighs its entries; a column's entries in
 * the rows above its subtree are its deferred tail. *work: the predicted work, at most
 * that of one thread. 1, or 0 if out of memory. */
static int bins_anew(fr_st *s, int nb, const int *parent, int *bin, double *work)
{
	const cholmod_factor *L = s->L;
	int n = s->n;
	const int *Lnz = L->nz;
	int *iw = malloc(((2 + PART_RANGES) * (size_t)n + 1) * sizeof(int));
	double *dw = calloc(3 * (size_t)n + 1, sizeof(double));
	cand_w *c = calloc(2 * ((size_t)n + 1), sizeof *c), *best = c + n + 1;
	if (!iw || !dw || !c) {
		free(iw);
		free(dw);
		free(c);
		return 0;
	}
	int *kid = iw, *sib = iw + n, nc = 0;
	/* S: each subtree's entries, E: those in rows above it, rc: each row's entries */
	double *S = dw, *E = dw + n, *rc = dw + 2 * n, total = 0;
	rows_job rj = {s, iw + 2 * n, rc};
	fr_parallel(s, PART_RANGES, rows_count, &rj);
	fr_parallel(s, PART_RANGES, rows_sum, &rj);
	for (int j = 0; j < n; j++) { /* (children before their parent) */
		S[j] += Lnz[j];
		E[j] += Lnz[j] - 1 - rc[j];
		total += Lnz[j];
		kid[j] = -1;
		if (parent[j] >= 0) {
			S[parent[j]] += S[j];
			E[parent[j]] += E[j];
		}
	}
	double top = 0, tails = 0;
	for (int j = n - 1; j >= 0; j--) {
		bin[j] = -1;
		if (parent[j] >= 0) {
			sib[j] = kid[parent[j]];
			kid[parent[j]] = j;
			continue;
		}
		cand_w x = {2 * S[j] - E[j], j}; /* a root: in order, by insertion */
		int q = nc++;
		for (; q > 0 && heavier(x, c[q - 1]); q--)
			c[q] = c[q - 1];
		c[q] = x;
		tails += E[j];
	}
	double tbest = predicted(nc, c, 2 * top + tails, nb, s->solve_fork, NULL);
	int nbest = nc;
	memcpy(best, c, nc * sizeof *c);
	while (nc > 0 && kid[c[0].j] >= 0 && nc <= 1024) {
		int j = c[0].j;
		memmove(c, c + 1, --nc * sizeof *c);
		tails -= E[j];
		for (;;) { /* j and a chain of only children below it to the top */
			top += Lnz[j];
			if (kid[j] < 0 || sib[kid[j]] >= 0 || kid[kid[j]] < 0)
				break;
			j = kid[j];
		}
		for (int k = kid[j]; k >= 0; k = sib[k]) {
			cand_w x = {2 * S[k] - E[k], k};
			int lo = 0, hi = nc; /* its place in the order: after every heavier one */
			while (lo < hi) {
				int mid = (lo + hi) / 2;
				if (heavier(c[mid], x))
					lo = mid + 1;
				else
					hi = mid;
			}
			memmove(c + lo + 1, c + lo, (nc - lo) * sizeof *c);
			c[lo] = x;
			nc++;
			tails += E[k];
		}
		double serial = 2 * top + tails;
		if (serial + 2 * s->solve_fork >= tbest)
			break;
		double t = predicted(nc, c, serial, nb, s->solve_fork, NULL);
		if (t < tbest) {
			tbest = t;
			nbest = nc;
			memcpy(best, c, nc * sizeof *c);
		}
	}
	predicted(nbest, best, 0, nb, 0, bin);
	/* below a chosen root, its bin (a parent before its children) */
	for (int j = n - 1; j >= 0; j--)
		if (bin[j] < 0 && parent[j] >= 0 && bin[parent[j]] >= 0)
			bin[j] = bin[parent[j]];
	free(iw);
	free(dw);
	free(c);
	*work = tbest < 2 * total ? tbest : 2 * total;
	return 1;
}

/* the partition of the columns for nb bins in s->spart (part_of()), made once per pattern:
 * the bins of the last partition are kept, repaired where they are no longer whole
 * subtrees of the factor's tree (a T1's updates or a refresh on the kept ordering change
 * the tree only here and there; any such bins give the same bits, only the balance
 * drifts), until the repairs have grown the serial top by FR_SOLVE_GROWTH; then made anew
 * (bins_anew()). Where the bins are predicted to take no less than one thread, the
 * solves go on one (solve_one; the same bits), until the factor's entries have changed
 * by FR_SOLVE_GROWTH. The cuts and lists always. VM_OK or VM_ENOMEM. */
static int partition(fr_st *s, int nb)
{
	const cholmod_factor *L = s->L;
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	size_t size = 5 * (size_t)n + 64 + 2;
	if (!s->spart && !(s->spart = malloc(size * sizeof(int))))
		return VM_ENOMEM;
	if (!s->sv && !(s->sv = malloc(((size_t)n + 1) * sizeof(vm_v2d))))
		return VM_ENOMEM;
	part pt = part_of(s);
	if (s->solve_bins == nb && s->solve_one && s->lnz < FR_SOLVE_GROWTH * s->solve_lnz0 &&
	    FR_SOLVE_GROWTH * s->lnz > s->solve_lnz0) {
		s->solve_gen = s->gen;
		return VM_OK;
	}
	int *parent = malloc(((size_t)n + 1) * sizeof(int));
	if (!parent)
		return VM_ENOMEM;
	for (int j = 0; j < n; j++)
		parent[j] = Lnz[j] > 1 ? Li[Lp[j] + 1] : -1;
	if (s->solve_bins != nb || s->solve_one ||
	    repair_subtrees(n, parent, pt.bin) > FR_SOLVE_GROWTH * s->solve_top0 + 16) {
		s->solve_bins = 0;
		double t;
		if (!bins_anew(s, nb, parent, pt.bin, &t)) {
			free(parent);
			return VM_ENOMEM;
		}
		s->solve_one = !(t < 2 * s->lnz);
		s->solve_lnz0 = s->lnz;
		s->solve_top0 = 0;
		for (int j = 0; j < n; j++)
			s->solve_top0 += pt.bin[j] < 0;
	}
	free(parent);
	s->solve_bins = nb;
	s->solve_gen = s->gen;
	if (s->solve_one)
		return VM_OK;
	/* the cuts and the lists by ranges of columns on the threads: each range counts its
	 * columns in each list, the counts become each range's first slot in the list */
	part_job pj = {s, pt, nb, {{0}}};
	fr_parallel(s, PART_RANGES, cuts_range, &pj);
	pt.lptr[0] = 0;
	for (int q = 0; q <= nb; q++) {
		int at = pt.lptr[q];
		for (int r = 0; r < PART_RANGES; r++) {
			int c = pj.cnt[r][q];
			pj.cnt[r][q] = at;
			at += c;
		}
		pt.lptr[q + 1] = at;
	}
	fr_parallel(s, PART_RANGES, lists_range, &pj);
	return VM_OK;
}
typedef struct solve_job {
	fr_st *s;
	vm_v2d *b;
} solve_job;

/* bin bn forward: its columns in increasing order, each up to the rows of the top,
 * keeping the value before the pivot for them */
static void forward_bin(void *arg, int bn)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i;
	const double *Lx = L->x;
	part pt = part_of(s);
	vm_v2d *restrict b = sj->b, *restrict sv = s->sv;
	for (int u = pt.lptr[bn]; u < pt.lptr[bn + 1]; u++) {
		int j = pt.list[u], end = pt.cut[j];
		vm_v2d bj = b[j];
		for (int p = Lp[j] + 1; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
		sv[j] = bj;
		b[j] = bj / Lx[Lp[j]];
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

/* bin bn backward: its columns in decreasing order, after the top */
static void backward_bin(void *arg, int bn)
{
	const solve_job *sj = arg;
	const fr_st *s = sj->s;
	const cholmod_factor *L = s->L;
	part pt = part_of(s);
	for (int u = pt.lptr[bn + 1] - 1; u >= pt.lptr[bn]; u--)
		backward_col(L->p, L->i, L->nz, L->x, sj->b, pt.list[u]);
}

/* The forward and backward passes on nb > 1 threads (the partition made): forward, the
 * bins in parallel, then the top in the serial order (its own columns whole, the bins'
 * deferred tails in its rows); backward the other way. Each row receives all its terms
 * from columns in increasing order, as in the serial pass. */
static void solve_parallel(fr_st *s, vm_v2d *restrict b, int nb)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	part pt = part_of(s);
	solve_job sj = {s, b};
	fr_parallel(s, nb, forward_bin, &sj);
	for (int u = pt.lptr[nb]; u < pt.lptr[nb + 1]; u++) {
		int j = pt.list[u], end = Lp[j] + Lnz[j];
		if (pt.bin[j] < 0) {
			vm_v2d bj = b[j];
			for (int p = Lp[j] + 1; p < end; p++)
				b[Li[p]] -= Lx[p] * bj;
			b[j] = bj / Lx[Lp[j]];
			continue;
		}
		vm_v2d bj = s->sv[j];
		for (int p = pt.cut[j]; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
	}
	for (int u = pt.lptr[nb + 1] - 1; u >= pt.lptr[nb]; u--)
		if (pt.bin[pt.list[u]] < 0)
			backward_col(Lp, Li, Lnz, Lx, b, pt.list[u]);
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
	} else if (nb > 1 && !s->solve_one) {
		solve_parallel(s, b, nb);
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
