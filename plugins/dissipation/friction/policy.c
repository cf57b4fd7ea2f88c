/* How the factor follows a step's T1s: chosen by predicted cost (friction.h: nanoseconds
 * from counts of the factor, never from clocks, so a resumed run takes the same decisions
 * and no trajectory depends on the machine's load).
 *
 *   - rank-1 updates while they cost less than a refresh: the updates' cost is the entries
 *     of L along each column's path (fr_update_ns), a refresh's sum_j c_j (c_j - 1) / 2
 *     multiply-adds plus its passes over L (fr_refresh_ns, for the last fresh pattern);
 *   - a refresh (a numeric factorization on the kept ordering, refresh.c) otherwise, and
 *     once updates have grown nnz(L) by reanalyse_growth over the last fresh factor;
 *   - a new fill-reducing ordering only when the kept one has really degraded: at each
 *     refresh the fresh fill F on the kept ordering is known before any arithmetic, and
 *     the work done since the last check (solves, updates, refreshes, predicted) is
 *     charged (F / F0 - 1) of itself as the cost of the stale ordering (F0: the fill when
 *     the ordering was new). A new ordering comes once F > reorder_growth F0 and what the
 *     stale ordering has cost exceeds what a new one would (ski rental: never more than
 *     twice the better of ordering now and never ordering again). An ordering made before
 *     any junction was deleted (the first) is provisional: it cannot know the junctions
 *     that flip (assemble.c), and goes as soon as F > reorder_growth F0. Orderings that do
 *     know them hold in a T1 storm (48 x 14 storm scene, 50 time units: F within 3% of F0
 *     at the median check, two new orderings; 200 x 200: within 4% after the second),
 *     where an ordering of M alone gave F ~ 1.4 F0 one step later and one new ordering per
 *     step. A flowing channel really rearranges: one ordering per ~30 time units.
 *   - the ordering method under `ordering: auto`: the first factorization measures how
 *     much dearer each kind of work would be on AMD's ordering than on nested
 *     dissection's (a solve, an update's path, a refresh: 1.06, 1.62 and 1.10 on the
 *     48 x 14 storm, 1.29, 2.28 and 1.79 at 200 x 200), and rho weighs them by the work
 *     done since the last ordering (in a storm stepped by Euler, mostly updates). If the
 *     fill keeps growing at the
 *     rate the last ordering saw (g = its staleness over the work it served), the rule
 *     above orders anew after sqrt(2 C / g) of work for an ordering that costs C, so the
 *     ordering and the work lost to its growing fill cost sqrt(2 C g) per unit of work.
 *     AMD costs about a tenth of nested dissection (C) but adds rho - 1 to every unit of
 *     work: it is chosen when sqrt(2 C_amd g) + rho - 1 < sqrt(2 C_nd g), that is when
 *     orderings are frequent and AMD's fill is nearly as good (small meshes). */
#include <math.h>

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
	return method == CHOLMOD_AMD ? FR_NS_ORDER_AMD * z * lz : FR_NS_ORDER_ND * z * lz * lz;
}

void fr_work(fr_st *s, int kind, double ns)
{
	s->work_ns += ns;
	s->work_by[kind] += ns;
}

/* how much dearer the work done since the last ordering would have been on AMD's */
static double rho(const fr_st *s)
{
	double w = 0, r = 0;
	for (int k = 0; k < 3; k++) {
		w += s->work_by[k];
		r += s->work_by[k] * s->rho[k];
	}
	return w > 0 ? r / w : (s->rho[0] + s->rho[1] + s->rho[2]) / 3;
}

int fr_next_method(const fr_st *s)
{
	if (s->fixed_ordering)
		return s->fixed_ordering;
	double g = s->life_ns > 0 && s->stale > 0 ? s->stale / s->life_ns : 0;
	double amd = sqrt(2 * fr_order_ns(s, CHOLMOD_AMD) * g) + rho(s) - 1;
	return amd < sqrt(2 * fr_order_ns(s, CHOLMOD_NESDIS) * g) ? CHOLMOD_AMD : CHOLMOD_NESDIS;
}

int fr_reorder_due(fr_st *s, double lnz_kept)
{
	double f0 = s->lnz_order;
	s->stale = lnz_kept > f0 ? lnz_kept / f0 - 1 : 0;
	s->life_ns += s->work_ns;
	s->excess_ns += s->work_ns * s->stale;
	s->work_ns = 0;
	if (!(lnz_kept > s->c.reorder_growth * f0))
		return 0;
	return s->provisional || s->excess_ns >= fr_order_ns(s, fr_next_method(s));
}

/* After the step's T1s: ch is their net change of M. */
int fr_maintain(fr_st *s, vm_ctx *ctx, const fr_change *ch)
{
	if (!ch->nup && !ch->ndown)
		return VM_OK;
	double up_ns = 0;
	int by_update = s->update != FR_REFRESH;
	if (s->update == FR_AUTO) {
		up_ns = fr_update_ns(s, ch);
		by_update = up_ns < s->refresh_ns;
	} else if (by_update) {
		up_ns = fr_update_ns(s, ch); /* for the accounts only */
	}
	if (!by_update)
		return fr_refresh(s, ctx);
	int ok = s->update == FR_CHOLMOD_UPDOWN ? fr_cholmod_updown(s, ch) : fr_update(s, ch);
	if (!ok) /* a pivot not positive (round-off in a downdate), or no memory */
		return fr_factorize_anew(s, ctx, 0);
	fr_work(s, FR_WORK_UPDATE, up_ns);
	s->update_steps++;
	if (s->c.profile)
		fr_count(s, ctx);
	if (s->lnz > s->c.reanalyse_growth * s->lnz_fresh)
		return fr_refresh(s, ctx);
	return VM_OK;
}
