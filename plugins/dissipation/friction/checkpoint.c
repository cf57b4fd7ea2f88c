#include "friction.h"


/* A checkpoint holds the factor itself, not the matrix: a factor reached through many
 * updates differs in the last bits from a fresh one, and a resumed run must continue bit
 * for bit. */
int fr_save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	fr_st *s = s_;
	int has = s->L != NULL;
	if (vm_put(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	cholmod_factor *L = s->L;
	size_t n = L->n, nzmax = L->nzmax;
	int meta[4] = {(int)L->minor, L->ordering, L->is_monotonic, (int)n};
	return vm_put(f, meta, sizeof meta, 1) || vm_put(f, &nzmax, sizeof nzmax, 1) ||
	       vm_put(f, L->Perm, sizeof(int), n) || vm_put(f, L->ColCount, sizeof(int), n) ||
	       vm_put(f, L->p, sizeof(int), n + 1) || vm_put(f, L->i, sizeof(int), nzmax) ||
	       vm_put(f, L->x, sizeof(double), nzmax) || vm_put(f, L->nz, sizeof(int), n) ||
	       vm_put(f, L->next, sizeof(int), n + 2) || vm_put(f, L->prev, sizeof(int), n + 2) ||
	       vm_put(f, s->pinv, sizeof(int), n) || vm_put(f, &s->ne, sizeof s->ne, 1) ||
	       vm_put(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	       vm_put(f, &s->lnz_fresh, sizeof s->lnz_fresh, 1) ||
	       vm_put(f, &s->lnz_order, sizeof s->lnz_order, 1) ||
	       vm_put(f, &s->refactorizations, sizeof s->refactorizations, 1);
}

int fr_load(void *s_, vm_ctx *ctx, FILE *f)
{
	fr_st *s = s_;
	int has;
	if (vm_get(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	int meta[4];
	size_t nzmax;
	if (vm_get(f, meta, sizeof meta, 1) || vm_get(f, &nzmax, sizeof nzmax, 1) ||
	    meta[3] != s->n)
		return ctx->host->error(ctx, "the checkpoint's factor does not fit this mesh");
	size_t n = (size_t)s->n;
	fr_free_factor(s);
	cholmod_factor *L = cholmod_allocate_factor(n, &s->cc);
	if (!L || vm_get(f, L->Perm, sizeof(int), n) || vm_get(f, L->ColCount, sizeof(int), n)) {
		if (L)
			cholmod_free_factor(&L, &s->cc);
		return VM_EIO;
	}
	L->ordering = meta[1];
	s->L = L;
	if (!cholmod_change_factor(CHOLMOD_REAL, 0, 0, 1, 1, L, &s->cc) ||
	    (L->nzmax != nzmax && !cholmod_reallocate_factor(nzmax, L, &s->cc)))
		return ctx->host->error(ctx, "CHOLMOD could not allocate the factor");
	if (vm_get(f, L->p, sizeof(int), n + 1) || vm_get(f, L->i, sizeof(int), nzmax) ||
	    vm_get(f, L->x, sizeof(double), nzmax) || vm_get(f, L->nz, sizeof(int), n) ||
	    vm_get(f, L->next, sizeof(int), n + 2) || vm_get(f, L->prev, sizeof(int), n + 2) ||
	    vm_get(f, s->pinv, sizeof(int), n))
		return VM_EIO;
	L->minor = (size_t)meta[0];
	for (size_t k = 0; k < n; k++) {
		int r = ((const int *)L->Perm)[k];
		if (r < 0 || r >= s->n)
			return VM_EIO;
		s->pvert[k] = s->vert[r];
	}
	L->is_monotonic = meta[2];
	if (vm_get(f, &s->ne, sizeof s->ne, 1) || s->ne < 0 || s->ne > 3 * ctx->mesh->nv / 2 + 1)
		return VM_EIO;
	if (vm_get(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	    vm_get(f, &s->lnz_fresh, sizeof s->lnz_fresh, 1) ||
	    vm_get(f, &s->lnz_order, sizeof s->lnz_order, 1) ||
	    vm_get(f, &s->refactorizations, sizeof s->refactorizations, 1))
		return VM_EIO;
	s->lnz = fr_nnz(L);
	ctx->host->summary(ctx, "factorizations", (double)s->refactorizations);
	return VM_OK;
}
