/* M for the current topology, analysed and factorized through CHOLMOD. */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

double fr_nnz(const cholmod_factor *L)
{
	double s = 0;
	const int *nz = L->nz;
	for (size_t j = 0; j < L->n; j++)
		s += nz[j];
	return s;
}

void fr_free_factor(fr_st *s)
{
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
}

/* Build M for the current topology, analyse and factorize it. keep_order: analyse with
 * the current factor's permutation instead of a new fill-reducing ordering (the symbolic
 * analysis is still fresh, so the fill that updates left behind is gone); when that
 * ordering has gone stale (20% more fill than when it was new), order anew. */
int fr_factorize_anew(fr_st *s, vm_ctx *ctx, int keep_order)
{
	const vm_mesh *m = ctx->mesh;
	int n = s->n;
	double eta = s->c.eta, xi = s->c.xi;
	/* upper triangle, column j holds rows i < j and the diagonal */
	int *cnt = calloc(n + 1, sizeof(int));
	for (int e = 0; e < m->ne; e++) {
		int i = s->row[m->edge[2 * e]], j = s->row[m->edge[2 * e + 1]];
		if (i >= 0 && j >= 0)
			cnt[i > j ? i : j]++;
	}
	cholmod_sparse *A = cholmod_allocate_sparse(n, n, (size_t)m->ne + n, 1, 1, 1,
						    CHOLMOD_REAL, &s->cc);
	if (!A) {
		free(cnt);
		return ctx->host->error(ctx, "CHOLMOD could not allocate M (%d x %d)", n, n);
	}
	int *Ap = A->p, *Ai = A->i;
	double *Ax = A->x;
	Ap[0] = 0;
	for (int j = 0; j < n; j++)
		Ap[j + 1] = Ap[j] + cnt[j] + 1;
	int *fill = calloc(n, sizeof(int));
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
	int *given = NULL;
	if (keep_order && s->L && (given = malloc(n * sizeof(int))))
		memcpy(given, s->L->Perm, n * sizeof(int));
	fr_free_factor(s);
	if (given) {
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		s->L = cholmod_analyze_p(A, given, NULL, 0, &s->cc);
		s->cc.method[0].ordering = s->ordering;
		free(given);
	} else {
		s->L = cholmod_analyze(A, &s->cc);
	}
	int ok = s->L && cholmod_factorize(A, s->L, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	if (!ok || s->cc.status == CHOLMOD_NOT_POSDEF || (s->L && s->L->minor < (size_t)n)) {
		int minor = s->L ? (int)s->L->minor : -1;
		fr_free_factor(s);
		return ctx->host->error(ctx, "M is not positive definite (row %d of %d)%s", minor, n,
					xi == 0 ? ": xi = 0 needs a fixed vertex in every connected "
						  "part of the tissue"
						: "");
	}
	const int *perm = s->L->Perm;
	for (int k = 0; k < n; k++)
		s->pinv[perm[k]] = k;
	for (int k = 0; k < n; k++)
		s->pvert[k] = s->vert[perm[k]];
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->ne = m->ne;
	s->lnz = s->lnz_fresh = fr_nnz(s->L);
	if (!given)
		s->lnz_order = s->lnz_fresh;
	s->refactorizations++;
	/* the count (not its time: summaries of resumed runs compare byte for byte) */
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	if (given && s->lnz_fresh > 1.2 * s->lnz_order)
		return fr_factorize_anew(s, ctx, 0);
	return VM_OK;
}
