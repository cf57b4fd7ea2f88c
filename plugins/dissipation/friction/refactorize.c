/* A factor of M anew through CHOLMOD's symbolic analysis and numeric factorization: what
 * `update: refactorize` does at every step with T1s (the comparison the other ways are
 * checked against), and the fallback when an update or a refresh meets a pivot that is not
 * positive (an error only if CHOLMOD finds one too). */
#include <string.h>

#include "friction.h"

/* The factor of M on perm (from order.c), or with perm NULL on CHOLMOD's ordering by
 * method, replacing any factor before. VM_OK (the factor, its permutation, junctions and
 * nnz up to date), FR_PIVOT (M is not positive definite: no factor, *minor the row where
 * CHOLMOD found it, -1 if none) or VM_ENOMEM. */
int fr_refactorize(fr_st *s, const vm_mesh *m, int method, const int *perm, int *minor)
{
	cholmod_sparse *A = fr_matrix(s, m);
	if (!A)
		return VM_ENOMEM;
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
	s->last_super = 0; /* (CHOLMOD's storage: the next refresh counts first) */
	if (perm) {
		s->cc.method[0].ordering = CHOLMOD_GIVEN;
		s->L = cholmod_analyze_p(A, (int *)perm, NULL, 0, &s->cc);
	} else {
		s->cc.method[0].ordering = method;
		s->L = cholmod_analyze(A, &s->cc);
	}
	if (s->L && fr_ordering_fell_back(s->L, perm ? CHOLMOD_GIVEN : method)) {
		cholmod_free_factor(&s->L, &s->cc);
		cholmod_free_sparse(&A, &s->cc);
		return VM_ENOMEM;
	}
	int ok = s->L && cholmod_factorize(A, s->L, &s->cc);
	cholmod_free_sparse(&A, &s->cc);
	if (!ok && s->cc.status == CHOLMOD_OUT_OF_MEMORY) { /* not M's fault */
		if (s->L)
			cholmod_free_factor(&s->L, &s->cc);
		return VM_ENOMEM;
	}
	if (!ok || s->cc.status == CHOLMOD_NOT_POSDEF || s->L->minor < (size_t)s->n) {
		*minor = s->L ? (int)s->L->minor : -1;
		if (s->L)
			cholmod_free_factor(&s->L, &s->cc);
		return FR_PIVOT;
	}
	fr_permute(s, s->L->Perm);
	memcpy(s->fedge, m->edge, 2 * (size_t)m->ne * sizeof(int));
	s->ne = m->ne;
	s->lnz = fr_nnz(s->L);
	return VM_OK;
}
