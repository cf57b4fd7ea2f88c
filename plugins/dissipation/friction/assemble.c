/* M for the current topology, and the factorizations that go through CHOLMOD's analysis:
 * the first one, `update: refactorize`, the fallback when a cheaper path fails, and a new
 * fill-reducing ordering (fr_order). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "friction.h"
#include "vmflow/t1.h"

double fr_nnz(const cholmod_factor *L)
{
	double s = 0;
	const int *nz = L->nz;
	for (size_t j = 0; j < L->n; j++)
		s += nz[j];
	return s;
}

/* Report the counts that summary.json shows (counts only: the summaries of a resumed and
 * an uninterrupted run compare byte for byte; the times only with `profile: true`). */
void fr_count(fr_st *s, vm_ctx *ctx)
{
	ctx->host->summary(ctx, "factorizations", (double)s->factorizations);
	ctx->host->summary(ctx, "orderings", (double)s->orderings);
	if (s->c.profile) {
		ctx->host->summary(ctx, "profile_update_steps", (double)s->update_steps);
		ctx->host->summary(ctx, "profile_update_seconds", s->tm_update);
		ctx->host->summary(ctx, "profile_refresh_seconds", s->tm_refresh);
		ctx->host->summary(ctx, "profile_order_seconds", s->tm_order);
	}
}

/* M's upper triangle (column j holds rows i < j and the diagonal), sorted, in the rows of
 * M (unpermuted); NULL if CHOLMOD cannot allocate it. */
cholmod_sparse *fr_matrix(fr_st *s, const vm_mesh *m)
{
	int n = s->n;
	double eta = s->c.eta, xi = s->c.xi;
	int *cnt = calloc(n + 1, sizeof(int)), *fill = calloc(n, sizeof(int));
	cholmod_sparse *A = cnt && fill ? cholmod_allocate_sparse(n, n, (size_t)m->ne + n, 1, 1,
								  1, CHOLMOD_REAL, &s->cc)
					: NULL;
	if (!A) {
		free(cnt);
		free(fill);
		return NULL;
	}
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i >= 0 && j >= 0)
			cnt[i > j ? i : j]++;
	}
	int *Ap = A->p, *Ai = A->i;
	double *Ax = A->x;
	Ap[0] = 0;
	for (int j = 0; j < n; j++)
		Ap[j + 1] = Ap[j] + cnt[j] + 1;
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i < 0 || j < 0)
			continue;
		int lo = i < j ? i : j, hi = i < j ? j : i;
		int p = Ap[hi] + fill[hi]++;
		Ai[p] = lo;
		Ax[p] = -eta;
	}
	for (int j = 0; j < n; j++) {
		int v = s->vert[j], p = Ap[j] + fill[j]++;
		Ai[p] = j;
		Ax[p] = xi + eta * m->vdeg[v];
	}
	free(fill);
	free(cnt);
	cholmod_sort(A, &s->cc);
	return A;
}

/* Remember a junction a-b that a T1 deleted (the oldest one is forgotten). */
void fr_deleted(fr_st *s, int a, int b)
{
	if (!s->hcap || s->row[a] < 0 || s->row[b] < 0)
		return;
	s->hist[2 * s->hpos] = a;
	s->hist[2 * s->hpos + 1] = b;
	s->hpos = (s->hpos + 1) % s->hcap;
	if (s->hlen < s->hcap)
		s->hlen++;
}

static int adjacent(const vm_mesh *m, int a, int b)
{
	for (int q = 0; q < m->vdeg[a]; q++)
		if (m->vnb[VM_MAXDEG * a + q] == b)
			return 1;
	return 0;
}

/* the k-th smallest of x[0 .. n) (k from 0), reordering x: Hoare's selection, the
 * median of three as pivot; the same value a sort would put at k */
static double select_kth(double *x, int n, int k)
{
	int lo = 0, hi = n - 1;
	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;
		double a = x[lo], b = x[mid], c = x[hi];
		double piv = a < b ? (b < c ? b : a < c ? c : a) : (a < c ? a : b < c ? c : b);
		int i = lo, j = hi;
		while (i <= j) {
			while (x[i] < piv)
				i++;
			while (x[j] > piv)
				j--;
			if (i <= j) {
				double t = x[i];
				x[i++] = x[j];
				x[j--] = t;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			return x[k];
	}
	return x[k];
}

/* The junctions a T1 would make from the shortest FR_PROSPECT of the junctions that can
 * undergo one: for a-b, the pairs b-a1 and a-b2 (core/src/t1.c); into out[4 k], returns
 * the number of pairs, or -1 without memory. */
static int prospective(fr_st *s, const vm_mesh *m, int *out)
{
	double *len = malloc((m->ne + 1) * sizeof(double)), *pick = malloc((m->ne + 1) * sizeof(double));
	int k = (int)(FR_PROSPECT * m->ne), np = 0, nl = 0;
	if (!len || !pick) {
		free(len);
		free(pick);
		return -1;
	}
	for (int e = 0; e < m->ne; e++) {
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
		len[e] = s->row[a] >= 0 && s->row[b] >= 0 ? d[0] * d[0] + d[1] * d[1] : HUGE_VAL;
		if (len[e] < HUGE_VAL)
			pick[nl++] = len[e];
	}
	if (k > nl)
		k = nl;
	if (k > 0) {
		double top = select_kth(pick, nl, k - 1);
		for (int e = 0; e < m->ne && np < 2 * k; e++) {
			vm_t1_cells cc;
			if (!(len[e] <= top) || vm_t1_blocked(m, e, &cc))
				continue;
			int a = m->edge[2 * e], b = m->edge[2 * e + 1];
			const int *v1 = vm_cell_verts(m, cc.c1), *v2 = vm_cell_verts(m, cc.c2);
			int n1 = m->cell_nv[cc.c1], n2 = m->cell_nv[cc.c2];
			int a1 = v1[(vm_cell_find(m, cc.c1, a) + n1 - 1) % n1];
			int b2 = v2[(vm_cell_find(m, cc.c2, b) + n2 - 1) % n2];
			out[2 * np] = b, out[2 * np + 1] = a1, np++;
			out[2 * np] = a, out[2 * np + 1] = b2, np++;
		}
	}
	free(len);
	free(pick);
	return np;
}

/* What an ordering is made for: the pattern of M with two kinds of junctions that are not
 * in it, those T1s deleted lately and those a T1 on one of the shortest junctions would
 * make. Near the flow threshold junctions flip back and forth (docs/physics.md): an
 * ordering made for one side of each flip gives far more fill on the other, and the flips
 * are too many and too fast for orderings to keep up (the 48 x 14 storm scene: 9.5k
 * entries fresh, 13-16k one step later on the kept ordering, so that a new ordering lasts
 * one step; at 200 x 200, 1.6M and 3.7M). Ordered for both sides, the fill of either
 * stays near that of a fresh ordering for as long as the storm lasts (10.8k). NULL if
 * CHOLMOD runs out of memory. */
static cholmod_sparse *ordering_pattern(fr_st *s, const vm_mesh *m)
{
	cholmod_sparse *A = fr_matrix(s, m);
	int k = (int)(FR_PROSPECT * m->ne) + 1;
	int *pro = A ? malloc(4 * (size_t)k * sizeof(int)) : NULL;
	int np = pro ? prospective(s, m, pro) : -1;
	cholmod_triplet *T = np >= 0 ? cholmod_allocate_triplet(s->n, s->n, s->hlen + np, 1,
								CHOLMOD_PATTERN, &s->cc)
				     : NULL;
	if (!T) {
		free(pro);
		cholmod_free_sparse(&A, &s->cc);
		return NULL;
	}
	int *Ti = T->i, *Tj = T->j, nt = 0;
	for (int q = 0; q < s->hlen + np; q++) {
		const int *ab = q < s->hlen ? s->hist + 2 * q : pro + 2 * (q - s->hlen);
		int i = s->row[ab[0]], j = s->row[ab[1]];
		if (i < 0 || j < 0 || adjacent(m, ab[0], ab[1]))
			continue; /* a fixed vertex (not in M), or a junction now (in M already) */
		Ti[nt] = i < j ? i : j;
		Tj[nt++] = i < j ? j : i;
	}
	free(pro);
	T->nnz = nt;
	cholmod_sparse *B = cholmod_triplet_to_sparse(T, nt, &s->cc);
	cholmod_sparse *C = B ? cholmod_add(A, B, NULL, NULL, 0, 1, &s->cc) : NULL;
	cholmod_free_triplet(&T, &s->cc);
	cholmod_free_sparse(&B, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	return C;
}

/* A fill-reducing ordering (method) of ordering_pattern() into perm[n], postordered.
 * VM_OK or VM_ENOMEM. */
static int order(fr_st *s, const vm_mesh *m, int method, int *perm)
{
	cholmod_sparse *A = ordering_pattern(s, m);
	if (!A)
		return VM_ENOMEM;
	s->cc.method[0].ordering = method;
	cholmod_factor *S = cholmod_analyze(A, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	if (!S)
		return VM_ENOMEM;
	memcpy(perm, S->Perm, s->n * sizeof(int));
	cholmod_free_factor(&S, &s->cc);
	return VM_OK;
}

/* the permutation as the solves, updates and refreshes use it */
static void take_permutation(fr_st *s, const int *perm)
{
	for (int k = 0; k < s->n; k++) {
		s->pinv[perm[k]] = k;
		s->pvert[k] = s->vert[perm[k]];
	}
}

/* The predicted cost of each kind of work on a fresh factor for perm (solve: nnz(L),
 * update: the mean entries from a column to the root, refresh: a refresh), from the
 * counts pass of a refresh. Leaves the permutation in pinv, pvert. */
static void measure(fr_st *s, const vm_mesh *m, const int *perm, double out[3])
{
	take_permutation(s, perm);
	int n = s->n;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	out[FR_WORK_SOLVE] = fr_counts(s, m);
	out[FR_WORK_REFRESH] = fr_refresh_ns(s, cnt);
	double *root = s->wroot, sum = 0;
	for (int j = n - 1; j >= 0; j--)
		sum += root[j] = cnt[j] + (parent[j] >= 0 ? root[parent[j]] : 0);
	out[FR_WORK_UPDATE] = sum / n;
}

/* A new ordering starts a new account of what its fill costs (policy.c). */
static void ordered(fr_st *s, vm_ctx *ctx, int method)
{
	s->ordering = method;
	s->lnz_order = s->lnz_fresh;
	s->orderings++;
	s->excess_ns = s->life_ns = s->work_ns = s->stale = 0;
	s->work_by[0] = s->work_by[1] = s->work_by[2] = 0;
	s->provisional = s->hlen == 0;
	fr_count(s, ctx);
}

static int not_posdef(fr_st *s, vm_ctx *ctx, int minor)
{
	return ctx->host->error(ctx, VM_ENUMERIC, "M is not positive definite (row %d of %d)%s", minor, s->n,
				s->c.xi == 0 ? ": xi = 0 needs a fixed vertex in every connected "
					       "part of the tissue"
					     : "");
}

/* A new factor of M on a new ordering (of ordering_pattern(), except for `update:
 * refactorize`, which orders M itself as it always did). own: the numeric factorization
 * of a refresh (refresh.c, supernodal.c) into a factor allocated here, for the first
 * factorization and whenever the T1s of a step are not known; otherwise CHOLMOD's, for
 * `update: refactorize` and as the fallback when an update or a refresh fails (a
 * non-positive pivot there is an error only if CHOLMOD finds one too). The first one
 * under `ordering: auto` also orders with AMD, to measure how much dearer each kind of
 * work would be on AMD's ordering (rho, policy.c), and keeps AMD if it is cheaper. */
int fr_factorize_anew(fr_st *s, vm_ctx *ctx, int own)
{
	const vm_mesh *m = ctx->mesh;
	double w0 = s->c.profile ? fr_clock() : 0;
	memset(s->ww, 0, s->n * sizeof(vm_v2d)); /* a failed update may leave it dirty */
	cholmod_sparse *A = fr_matrix(s, m);
	int *perm = malloc(s->n * sizeof(int)), *amd = malloc(s->n * sizeof(int)), rc = VM_OK;
	if (!A || !perm || !amd) {
		rc = VM_ENOMEM;
		goto out;
	}
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
	s->mnz = ((const int *)A->p)[s->n];
	if (s->update == FR_REFACTORIZE) {
		s->cc.method[0].ordering = s->ordering;
		s->L = cholmod_analyze(A, &s->cc);
	} else {
		if ((rc = order(s, m, s->ordering, perm)))
			goto out;
		if (!s->fixed_ordering && s->rho[FR_WORK_SOLVE] == 0) {
			double nd[3], am[3], mean = 0;
			if ((rc = order(s, m, CHOLMOD_AMD, amd)))
				goto out;
			measure(s, m, perm, nd);
			measure(s, m, amd, am);
			for (int k = 0; k < 3; k++)
				mean += (s->rho[k] = nd[k] > 0 ? am[k] / nd[k] : 1) / 3;
			if (mean < 1) {
				memcpy(perm, amd, s->n * sizeof(int));
				s->ordering = CHOLMOD_AMD;
			}
		}
		if (own) {
			/* an empty numeric factor with the permutation; layout() sizes it */
			s->L = cholmod_allocate_factor(s->n, &s->cc);
			if (!s->L || !cholmod_change_factor(CHOLMOD_REAL, 0, 0, 0, 1, s->L, &s->cc)) {
				rc = VM_ENOMEM;
				goto out;
			}
			memcpy(s->L->Perm, perm, s->n * sizeof(int));
			s->L->ordering = s->ordering;
			take_permutation(s, perm);
			s->ne = m->ne;
			if (s->c.profile)
				s->tm_order += fr_clock() - w0;
			long done = s->orderings;
			if ((rc = fr_refactor(s, ctx)))
				goto out;
			if (s->orderings == done) /* (not through CHOLMOD after a failed pivot) */
				ordered(s, ctx, s->ordering);
			goto out;
		}
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		s->L = cholmod_analyze_p(A, perm, NULL, 0, &s->cc);
	}
	int ok = s->L && cholmod_factorize(A, s->L, &s->cc);
	if (!ok || s->cc.status == CHOLMOD_NOT_POSDEF || s->L->minor < (size_t)s->n) {
		int minor = s->L ? (int)s->L->minor : -1;
		if (s->L)
			cholmod_free_factor(&s->L, &s->cc);
		rc = not_posdef(s, ctx, minor);
		goto out;
	}
	take_permutation(s, s->L->Perm);
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->ne = m->ne;
	s->lnz = s->lnz_fresh = fr_nnz(s->L);
	s->refresh_ns = fr_refresh_ns(s, s->L->nz);
	s->factorizations++;
	if (s->c.profile)
		s->tm_order += fr_clock() - w0;
	ordered(s, ctx, s->ordering);
out:
	free(perm);
	free(amd);
	cholmod_free_sparse(&A, &s->cc);
	if (rc == VM_ENOMEM)
		return ctx->host->error(ctx, VM_EPLUGIN, "CHOLMOD could not order or factorize M (%d x %d): "
					"status %d", s->n, s->n, s->cc.status);
	return rc;
}

/* A new fill-reducing ordering (method) for the factor, of ordering_pattern(): the
 * factor is then refactorized on it in its own storage (fr_refactor), so no numeric
 * factor is allocated. */
int fr_order(fr_st *s, vm_ctx *ctx, int method)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	if (order(s, ctx->mesh, method, s->L->Perm))
		return ctx->host->error(ctx, VM_EPLUGIN, "CHOLMOD could not order M (%d x %d): status %d", s->n,
					s->n, s->cc.status);
	s->L->ordering = method;
	take_permutation(s, s->L->Perm);
	if (s->c.profile)
		s->tm_order += fr_clock() - w0;
	int rc = fr_refactor(s, ctx);
	if (rc)
		return rc;
	ordered(s, ctx, method);
	return VM_OK;
}
