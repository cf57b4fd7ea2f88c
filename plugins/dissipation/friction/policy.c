/* Every decision about the factor, and the accounts they rest on (state_head.h): how it
 * follows a step's T1s, when it is ordered anew and by which method, what follows when a
 * kernel fails. Chosen by predicted cost (cost.c: nanoseconds from counts of the factor,
 * never from clocks, so a resumed run takes the same decisions and no trajectory depends
 * on the machine's load). The kernels below (change.c, update.c, refresh.c, order.c,
 * refactorize.c) only do what they are asked and return a status.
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
 *     that flip (order.c), and goes as soon as F > reorder_growth F0. Orderings that do
 *     know them hold in a T1 storm (48 x 14 storm scene, 50 time units: F within 3% of F0
 *     at the median check, two new orderings; 200 x 200: within 4% after the second),
 *     where an ordering of M alone gave F ~ 1.4 F0 one step later and one new ordering per
 *     step. A flowing channel really rearranges: one ordering per ~30 time units.
 *   - the ordering method under `ordering: auto`: the first factorization measures how
 *     much dearer each kind of work would be on AMD's ordering than on nested
 *     dissection's (a solve, an update's path, a refresh: 1.06, 1.62 and 1.10 on the
 *     48 x 14 storm, 1.29, 2.28 and 1.79 at 200 x 200), and rho weighs them by the work
 *     done since the last ordering (in a storm stepped by Euler, mostly updates). If the
 *     fill keeps growing at the rate the last ordering saw (g = its staleness over the work it served), the rule
 *     above orders anew after sqrt(2 C / g) of work for an ordering that costs C, so the
 *     ordering and the work lost to its growing fill cost sqrt(2 C g) per unit of work.
 *     AMD costs about a tenth of nested dissection (C) but adds rho - 1 to every unit of
 *     work: it is chosen when sqrt(2 C_amd g) + rho - 1 < sqrt(2 C_nd g), that is when
 *     orderings are frequent and AMD's fill is nearly as good (small meshes). From
 *     FR_TREE_ROWS free vertices on, nested dissection is FR_TREE: nesdis once, then CAMD
 *     on its kept separator tree, repaired (order.c; C_nd a fifth of nesdis's at
 *     200 x 200), and a new tree when an ordering on the kept one has reorder_growth
 *     times the fill of the tree's first. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "friction.h"

void fr_work(fr_st *s, int kind, double ns)
{
	s->acc.work_ns += ns;
	s->acc.work_by[kind] += ns;
}

/* Report the counts that summary.json shows (counts only: the summaries of a resumed and
 * an uninterrupted run compare byte for byte; the times only with `profile: true`). */
void fr_report(fr_st *s, vm_ctx *ctx)
{
	ctx->host->summary(ctx, "factorizations", (double)s->acc.factorizations);
	ctx->host->summary(ctx, "orderings", (double)s->acc.orderings);
	if (s->c.profile) {
		ctx->host->summary(ctx, "profile_update_steps", (double)s->acc.update_steps);
		ctx->host->summary(ctx, "profile_update_seconds", s->tm_update);
		ctx->host->summary(ctx, "profile_refresh_seconds", s->tm_refresh);
		ctx->host->summary(ctx, "profile_order_seconds", s->tm_order);
	}
}

/* how much dearer the work done since the last ordering would have been on AMD's */
static double rho(const fr_accounts *a)
{
	double w = 0, r = 0;
	for (int k = 0; k < 3; k++) {
		w += a->work_by[k];
		r += a->work_by[k] * a->rho[k];
	}
	return w > 0 ? r / w : (a->rho[0] + a->rho[1] + a->rho[2]) / 3;
}

/* the method of the next ordering (the rule at the top) */
static int next_method(const fr_st *s)
{
	const fr_accounts *a = &s->acc;
	if (s->fixed_ordering)
		return s->fixed_ordering;
	int nd = s->n >= FR_TREE_ROWS ? FR_TREE : CHOLMOD_NESDIS;
	double g = a->life_ns > 0 && a->stale > 0 ? a->stale / a->life_ns : 0;
	double amd = sqrt(2 * fr_order_ns(s, CHOLMOD_AMD) * g) + rho(a) - 1;
	return amd < sqrt(2 * fr_order_ns(s, nd) * g) ? CHOLMOD_AMD : nd;
}

/* At a refresh, the fresh fill on the kept ordering (lnz_kept, counted before any
 * arithmetic): the work since the last check is charged what the fill's growth cost. */
static void charge_fill(fr_accounts *a, double lnz_kept)
{
	double f0 = a->lnz_order;
	a->stale = lnz_kept > f0 ? lnz_kept / f0 - 1 : 0;
	a->life_ns += a->work_ns;
	a->excess_ns += a->work_ns * a->stale;
	a->work_ns = 0;
}

/* ... and whether the kept ordering goes (after charge_fill): past reorder_growth, whose
 * excess over 1 is scaled by the next ordering's cost against nesdis's when that ordering
 * is on a kept separator tree (a fifth at 200 x 200: 1.035 for 1.2); the tree's cheap
 * orderings are worth making at that smaller growth (the box, 100 steps from t = 168: a
 * fresh fill of 1.83M on average against 1.91M at 1.2, and 1.87M by nesdis) */
static int reorder_due(const fr_st *s, double lnz_kept)
{
	int next = next_method(s);
	double growth = s->c.reorder_growth;
	if (next == FR_TREE && s->tree_nsets > 0)
		growth = 1 + (growth - 1) * fr_order_ns(s, FR_TREE) / fr_order_ns(s, CHOLMOD_NESDIS);
	if (!(lnz_kept > growth * s->acc.lnz_order))
		return 0;
	return s->acc.provisional || s->acc.excess_ns >= fr_order_ns(s, next);
}

/* A new ordering starts a new account of what its fill costs. */
static void ordered(fr_st *s, vm_ctx *ctx, int method)
{
	fr_accounts *a = &s->acc;
	a->ordering = method;
	a->lnz_order = a->lnz_fresh;
	if (method == FR_TREE && a->lnz_tree == 0) /* a new tree */
		a->lnz_tree = a->lnz_fresh;
	a->orderings++;
	a->excess_ns = a->life_ns = a->work_ns = a->stale = 0;
	a->work_by[0] = a->work_by[1] = a->work_by[2] = 0;
	a->provisional = s->hlen == 0;
	fr_report(s, ctx);
}

/* A fresh factor (its column counts: count) in the accounts. */
static void fresh(fr_st *s, const int *count)
{
	s->acc.lnz_fresh = s->lnz;
	s->acc.refresh_ns = fr_refresh_ns(s, count);
	s->acc.factorizations++;
}

static int not_posdef(fr_st *s, vm_ctx *ctx, int minor)
{
	return ctx->host->error(ctx, VM_ENUMERIC, "M is not positive definite (row %d of %d)%s", minor, s->n,
				s->c.xi == 0 ? ": xi = 0 needs a fixed vertex in every connected "
					       "part of the tissue"
					     : "");
}

static int no_memory(fr_st *s, vm_ctx *ctx)
{
	/* out of memory is the machine's (VM_ENOMEM: a rerun may go on), not the run's */
	if (s->cc.status == CHOLMOD_OUT_OF_MEMORY)
		return ctx->host->error(ctx, VM_ENOMEM, "out of memory: CHOLMOD could not order "
					"or factorize M (%d x %d)", s->n, s->n);
	return ctx->host->error(ctx, VM_EPLUGIN, "CHOLMOD could not order or factorize M (%d x %d): status %d",
				s->n, s->n, s->cc.status);
}

static int refactorize(fr_st *s, vm_ctx *ctx);

/* profile: true: the time since w0 to the refreshes, and the summary brought up to date */
static void spent(fr_st *s, vm_ctx *ctx, double w0)
{
	if (s->c.profile) {
		s->tm_refresh += fr_clock() - w0;
		fr_report(s, ctx);
	}
}

/* The factor on the kept ordering, whose counts (fr_counts_laid) found nnz(L) = lnz: refreshed
 * (refresh.c; by supernodes above supernodal_flops), or anew through CHOLMOD if a pivot is
 * not positive (an error then only if CHOLMOD finds one too). */
static int kept(fr_st *s, vm_ctx *ctx, double lnz)
{
	const int *count = s->wk + 4 * s->n;
	int rc = fr_refresh(s, ctx->mesh, lnz, fr_use_supernodal(s, count));
	if (rc == FR_PIVOT) {
		ctx->host->log(ctx, "a pivot of the refreshed factor is not positive; factorizing "
				    "anew through CHOLMOD");
		return refactorize(s, ctx);
	}
	if (rc)
		return ctx->host->error(ctx, VM_ENOMEM, "out of memory refreshing the factor (%.0f "
					"entries)", lnz);
	fresh(s, count);
	fr_report(s, ctx);
	return VM_OK;
}

/* kept() on the ordering just made, timed with the refreshes */
static int refresh_new(fr_st *s, vm_ctx *ctx)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	int rc = kept(s, ctx, fr_counts_laid(s, ctx->mesh));
	spent(s, ctx, w0);
	return rc;
}

/* A new fill-reducing ordering (method) for the factor, and the factor refreshed on it in
 * its own storage: no numeric factor is allocated. On a kept separator tree (FR_TREE)
 * whose fill has grown past reorder_growth times the fill of the tree's first ordering
 * (the tissue has moved on from it), a new tree by nested dissection instead. */
static int reorder(fr_st *s, vm_ctx *ctx, int method)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	int kept_tree = method == FR_TREE && s->tree_nsets > 0;
	double lnz = 0;
	for (int pass = 0; pass < 2; pass++) {
		if (fr_order(s, ctx->mesh, method, s->L->Perm))
			return ctx->host->error(ctx, VM_EPLUGIN, "CHOLMOD could not order M (%d x %d): "
						"status %d", s->n, s->n, s->cc.status);
		fr_permute(s, s->L->Perm);
		lnz = fr_counts_laid(s, ctx->mesh);
		if (!kept_tree || !(lnz > s->c.reorder_growth * s->acc.lnz_tree))
			break;
		s->tree_nsets = 0; /* (the next pass makes a new tree) */
		s->acc.lnz_tree = 0;
		kept_tree = 0;
	}
	s->L->ordering = fr_factor_ordering(method);
	if (s->c.profile)
		s->tm_order += fr_clock() - w0;
	long done = s->acc.orderings;
	w0 = s->c.profile ? fr_clock() : 0;
	int rc = kept(s, ctx, lnz);
	spent(s, ctx, w0);
	if (rc)
		return rc;
	if (s->acc.orderings == done) /* (CHOLMOD's fallback after a failed pivot has ordered) */
		ordered(s, ctx, method);
	return VM_OK;
}

/* The refresh of a step with T1s: the fresh fill on the kept ordering first (counts only),
 * which charges the work since the last check; then the refresh, or a new ordering if the
 * kept one is due. */
static int refresh(fr_st *s, vm_ctx *ctx)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	double lnz = fr_counts_laid(s, ctx->mesh);
	fr_work(s, FR_WORK_REFRESH, fr_refresh_ns(s, s->wk + 4 * s->n));
	charge_fill(&s->acc, lnz);
	if (reorder_due(s, lnz)) {
		spent(s, ctx, w0);
		return reorder(s, ctx, next_method(s));
	}
	int rc = kept(s, ctx, lnz);
	spent(s, ctx, w0);
	return rc;
}

/* The ordering of a factor anew, into perm: by the current method; the first one under
 * `ordering: auto` also orders with AMD to measure how much dearer each kind of work would
 * be on AMD's ordering (rho), and keeps AMD if it is cheaper. VM_OK or VM_ENOMEM. */
static int new_ordering(fr_st *s, const vm_mesh *m, int *perm)
{
	fr_accounts *a = &s->acc;
	s->tree_nsets = 0; /* a factor anew: a new separator tree too */
	a->lnz_tree = 0;
	if (fr_order(s, m, a->ordering, perm))
		return VM_ENOMEM;
	if (s->fixed_ordering || a->rho[FR_WORK_SOLVE] != 0)
		return VM_OK;
	int *amd = malloc(s->n * sizeof(int));
	if (!amd || fr_order(s, m, CHOLMOD_AMD, amd)) {
		free(amd);
		return VM_ENOMEM;
	}
	double nd[3], am[3], mean = 0;
	fr_costs_on(s, m, perm, nd);
	fr_costs_on(s, m, amd, am);
	for (int k = 0; k < 3; k++)
		mean += (a->rho[k] = nd[k] > 0 ? am[k] / nd[k] : 1) / 3;
	if (mean < 1) {
		memcpy(perm, amd, s->n * sizeof(int));
		a->ordering = CHOLMOD_AMD;
	}
	free(amd);
	return VM_OK;
}

/* A factor of M anew by CHOLMOD (refactorize.c): on a new ordering (new_ordering()), or
 * under `update: refactorize` on CHOLMOD's own ordering of M, as that comparison always
 * did. What `update: refactorize` does at every step with T1s, and the fallback when an
 * update or a refresh meets a pivot that is not positive (M not positive definite is an
 * error only if CHOLMOD finds it so too). */
static int refactorize(fr_st *s, vm_ctx *ctx)
{
	const vm_mesh *m = ctx->mesh;
	double w0 = s->c.profile ? fr_clock() : 0;
	int rc, minor = -1;
	if (s->update == FR_REFACTORIZE && s->acc.ordering != FR_TREE) {
		rc = fr_refactorize(s, m, s->acc.ordering, NULL, &minor);
	} else {
		int *perm = malloc(s->n * sizeof(int));
		rc = perm ? new_ordering(s, m, perm) : VM_ENOMEM;
		if (!rc)
			rc = fr_refactorize(s, m, 0, perm, &minor);
		free(perm);
	}
	if (rc == FR_PIVOT)
		return not_posdef(s, ctx, minor);
	if (rc)
		return no_memory(s, ctx);
	fresh(s, s->L->nz);
	if (s->c.profile)
		s->tm_order += fr_clock() - w0;
	ordered(s, ctx, s->acc.ordering);
	return VM_OK;
}

/* A factor of M anew, for the first factorization and whenever the T1s of a step are not
 * known: a new ordering (new_ordering()) and a refresh on it into storage made for it
 * (CHOLMOD's factorization only under `update: refactorize`). */
static int anew(fr_st *s, vm_ctx *ctx)
{
	if (s->update == FR_REFACTORIZE)
		return refactorize(s, ctx);
	const vm_mesh *m = ctx->mesh;
	double w0 = s->c.profile ? fr_clock() : 0;
	int *perm = malloc(s->n * sizeof(int));
	int rc = perm ? new_ordering(s, m, perm) : VM_ENOMEM;
	if (!rc)
		rc = fr_refresh_storage(s, perm, fr_factor_ordering(s->acc.ordering));
	free(perm);
	if (rc)
		return no_memory(s, ctx);
	if (s->c.profile)
		s->tm_order += fr_clock() - w0;
	long done = s->acc.orderings;
	if ((rc = refresh_new(s, ctx)))
		return rc;
	if (s->acc.orderings == done) /* (as in reorder()) */
		ordered(s, ctx, s->acc.ordering);
	return VM_OK;
}

/* A step's T1s as ch, the net change of M: rank-1 updates, or a refresh, whichever is
 * predicted cheaper (or as `update` says); a refresh after updates that grew the factor by
 * reanalyse_growth; CHOLMOD's factorization anew if the updates fail. */
static int step(fr_st *s, vm_ctx *ctx, const fr_change *ch)
{
	if (!ch->nup && !ch->ndown)
		return VM_OK;
	double up_ns = 0;
	int by_update = s->update != FR_REFRESH;
	if (s->update == FR_AUTO) {
		up_ns = fr_update_ns(s, ch);
		by_update = up_ns < s->acc.refresh_ns;
	} else if (by_update) {
		up_ns = fr_update_ns(s, ch); /* for the accounts only */
	}
	if (!by_update)
		return refresh(s, ctx);
	double w0 = s->c.profile ? fr_clock() : 0;
	int rc = s->update == FR_CHOLMOD_UPDOWN ? fr_cholmod_updown(s, ch) : fr_updown(s, ch);
	if (s->c.profile)
		s->tm_update += fr_clock() - w0;
	if (rc) /* a pivot not positive (round-off in a downdate), or no memory */
		return refactorize(s, ctx);
	fr_work(s, FR_WORK_UPDATE, up_ns);
	s->acc.update_steps++;
	if (s->c.profile)
		fr_report(s, ctx);
	if (s->lnz > s->c.reanalyse_growth * s->acc.lnz_fresh)
		return refresh(s, ctx);
	return VM_OK;
}

int fr_follow(fr_st *s, vm_ctx *ctx, const int *rewired, int n)
{
	const vm_mesh *m = ctx->mesh;
	if (!s->L || !rewired || s->update == FR_REFACTORIZE || m->ne != s->ne) {
		if (s->L && !s->fixed_ordering)
			s->acc.ordering = next_method(s);
		return anew(s, ctx);
	}
	fr_change ch;
	if (fr_change_of_step(s, m, rewired, n, &ch))
		return ctx->host->error(ctx, VM_ENOMEM, "out of memory for the change of M by %d "
					"rewired junctions", n);
	int rc = step(s, ctx, &ch);
	fr_change_free(&ch);
	return rc;
}
