/* The cost model: each kind of work on the factor as predicted nanoseconds, from counts of
 * the factor only (friction.h has the constants and how they were fitted), never from
 * clocks: a resumed run takes the same decisions, and no trajectory depends on the
 * machine's load. Predictions only; policy.c decides with them. */
#include <math.h>
#include <string.h>

#include "friction.h"

static double flops(const int *count, int n, double *nnz)
{
	double f = 0;
	*nnz = 0;
	for (int j = 0; j < n; j++) {
		double c = count[j];
		f += 0.5 * c * (c - 1);
		*nnz += c;
	}
	return f;
}

int fr_use_supernodal(const fr_st *s, const int *count)
{
	double nnz;
	return flops(count, s->n, &nnz) > s->c.supernodal_flops;
}

double fr_refresh_ns(const fr_st *s, const int *count)
{
	int n = s->n;
	double nnz, f = flops(count, n, &nnz);
	if (f > s->c.supernodal_flops)
		return FR_NS_SUPER_FLOP * f + FR_NS_SUPER_ENTRY * nnz + FR_NS_SUPER_COL * n;
	return FR_NS_REFRESH_FLOP * f + FR_NS_REFRESH_ENTRY * nnz + FR_NS_REFRESH_COL * n;
}

/* the cost of an entry of L, between its cost in cache and from memory by the share of
 * the factor that does not fit the cache */
static double entry_ns(const fr_st *s, double cache, double mem)
{
	double out = 1 - FR_CACHE_BYTES / (12 * s->lnz);
	return out > 0 ? cache + out * (mem - cache) : cache;
}

double fr_solve_ns(const fr_st *s)
{
	return entry_ns(s, FR_NS_SOLVE_ENTRY, FR_NS_SOLVE_ENTRY_MEM) * s->lnz;
}

/* of M's upper triangle (T1s keep its number of entries) */
double fr_order_ns(const fr_st *s, int method)
{
	double z = s->mnz > 2 ? s->mnz : 2, lz = log2(z);
	if (method == FR_TREE && s->tree_nsets > 0)
		return FR_NS_ORDER_TREE * z * lz;
	return method == CHOLMOD_AMD ? FR_NS_ORDER_AMD * z * lz : FR_NS_ORDER_ND * z * lz * lz;
}

/* The entries of L on the path in the elimination tree from column j to the root (a
 * column's first row below the diagonal is its parent), into root[] for every column on
 * it. The step's paths meet within a few columns: a path is climbed only up to a column
 * that an earlier one of the same call (stamp) has summed, the rest is its sum. -1 once
 * more than *budget new columns have been climbed in all. */
static double path_entries(fr_st *s, int j, long *budget)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	int *stack = s->wk, top = 0;
	unsigned *stamp = s->wstamp, now = s->stamp;
	double *root = s->wroot, above = 0;
	for (int c = j;;) {
		if (stamp[c] == now) {
			above = root[c];
			break;
		}
		if (--*budget < 0)
			return -1;
		stack[top++] = c;
		if (Lnz[c] <= 1)
			break;
		c = Li[Lp[c] + 1];
	}
	while (top > 0) { /* the same integer sums, summed from the root down */
		int c = stack[--top];
		root[c] = above = Lnz[c] + (Lnz[c] > 1 ? above : 0);
		stamp[c] = now;
	}
	return root[j];
}

/* root[j]: the entries of L from column j to the root, for every column, in one pass,
 * children before parents */
static void all_roots(const cholmod_factor *L, double *root)
{
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	for (int j = (int)L->n - 1; j >= 0; j--)
		root[j] = Lnz[j] + (Lnz[j] > 1 ? root[Li[Lp[j] + 1]] : 0);
}

/* The predicted cost of applying ch by rank-1 updates (ns, friction.h): per column of the
 * update, the entries of L on the path from its first row to the root (the paths from its
 * other rows join it, once the update has merged them: fill only lengthens a path). A
 * step's few paths are walked (a chain of dependent loads each); when they would visit
 * more than a quarter of the factor's columns (many T1s, judged by the last walk's path
 * length, or found on the way), the entries from every column to the root come instead
 * from one pass over the factor, children before parents. Either way the same integer
 * sums: the choice changes nothing but the time. */
double fr_update_ns(fr_st *s, const fr_change *ch)
{
	const cholmod_factor *L = s->L;
	double *root = s->wroot, ns = 0, per = FR_NS_PAIR_ENTRY;
	int ncol = ch->nup + ch->ndown - ch->npair, walks = 0;
	long budget0 = s->n / 4, budget = budget0;
	int pass = ncol * s->path_cols > budget0;
	if (!pass && ++s->stamp == 0) { /* a new stamp for this call's walks */
		memset(s->wstamp, 0, s->n * sizeof(unsigned));
		s->stamp = 1;
	}
	if (pass)
		all_roots(L, root);
	for (int q = 0; q < ncol; q++) {
		const fr_col *c = q < ch->nup ? &ch->up[q] : &ch->down[q - ch->nup + ch->npair];
		int first = s->n;
		for (int r = 0; r < c->n; r++) {
			int row = s->row[c->v[r]];
			if (row >= 0 && s->pinv[row] < first)
				first = s->pinv[row];
		}
		if (first >= s->n)
			continue;
		double e = -1;
		if (!pass) {
			walks++;
			e = path_entries(s, first, &budget);
		}
		if (e < 0 && !pass) { /* the walks would cost more than the pass: take it */
			all_roots(L, root);
			pass = 1;
		}
		if (pass)
			e = root[first];
		ns += (q < ch->npair ? per : FR_LONE_SHARE * per) * e;
	}
	/* columns per path, for the next step's choice (a walk cut short counts as the
	 * budget spread over the walks begun, enough to choose the pass for as many) */
	if (walks)
		s->path_cols = (double)(budget0 - (budget > 0 ? budget : 0)) / walks;
	return ns;
}

/* The predicted cost of each kind of work on a fresh factor for perm (out[FR_WORK_SOLVE]:
 * nnz(L), _UPDATE: the mean entries from a column to the root, _REFRESH: a refresh), from
 * the counts pass of a refresh. Leaves the permutation in pinv, pvert and the counts in
 * wk (symbolic.c). */
void fr_costs_on(fr_st *s, const vm_mesh *m, const int *perm, double out[3])
{
	fr_permute(s, perm);
	int n = s->n;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	out[FR_WORK_SOLVE] = fr_counts(s, m);
	out[FR_WORK_REFRESH] = fr_refresh_ns(s, cnt);
	double *root = s->wroot, sum = 0;
	for (int j = n - 1; j >= 0; j--)
		sum += root[j] = cnt[j] + (parent[j] >= 0 ? root[parent[j]] : 0);
	out[FR_WORK_UPDATE] = sum / n;
}
