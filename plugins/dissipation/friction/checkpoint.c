/* A checkpoint holds the factor itself, not the matrix: a factor reached through many
 * updates differs in the last bits from a fresh one, and a resumed run must continue bit
 * for bit. With it go its layout (where each column sits and how much room it has: an
 * update that runs out of room moves a column) and the policy's accounts, since they
 * decide what the next steps do. */
#include <string.h>

#include "friction.h"

#define FR_CHECKPOINT_MAGIC 0x46524333 /* "FRC3": this layout */
/* "FRC2": the layout before the kept separator tree (no lnz_tree, tree_nsets, tree arrays):
 * read as a factor with no tree, which its next ordering by nesdis makes */
#define FR_CHECKPOINT_MAGIC_2 0x46524332

static int put_columns(FILE *f, const cholmod_factor *L, size_t size, const char *a)
{
	const int *Lp = L->p, *Lnz = L->nz;
	for (size_t j = 0; j < L->n; j++)
		if (vm_put(f, a + size * Lp[j], size, Lnz[j]))
			return VM_EIO;
	return VM_OK;
}

static int get_columns(FILE *f, cholmod_factor *L, size_t size, char *a)
{
	const int *Lp = L->p, *Lnz = L->nz;
	for (size_t j = 0; j < L->n; j++) {
		if (Lnz[j] < 1 || (size_t)Lp[j] + Lnz[j] > L->nzmax)
			return VM_EIO;
		if (vm_get(f, a + size * Lp[j], size, Lnz[j]))
			return VM_EIO;
	}
	return VM_OK;
}

/* the scalars, in one place for both directions (FRC2's, then what FRC3 added) */
#define FR_SCALARS_2(X)                                                             \
	X(s->ne) X(s->mnz) X(a->lnz_fresh) X(a->lnz_order) X(a->ordering)          \
	X(a->factorizations) X(a->orderings) X(a->update_steps) X(a->refresh_ns)    \
	X(a->work_ns) X(a->excess_ns) X(a->life_ns) X(a->rho) X(a->work_by)         \
	X(a->stale) X(s->hlen) X(s->hpos) X(a->provisional)
#define FR_SCALARS(X) FR_SCALARS_2(X) X(a->lnz_tree) X(s->tree_nsets)

int fr_save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	fr_st *s = s_;
	fr_accounts *a = &s->acc;
	int has = s->L != NULL, magic = FR_CHECKPOINT_MAGIC;
	if (vm_put(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	cholmod_factor *L = s->L;
	size_t n = L->n, nzmax = L->nzmax;
	int meta[4] = {(int)L->minor, L->ordering, L->is_monotonic, (int)n};
#define PUT(x) || vm_put(f, &(x), sizeof(x), 1)
	if (vm_put(f, &magic, sizeof magic, 1) FR_SCALARS(PUT))
		return VM_EIO;
#undef PUT
	return vm_put(f, meta, sizeof meta, 1) || vm_put(f, &nzmax, sizeof nzmax, 1) ||
	       vm_put(f, L->Perm, sizeof(int), n) || vm_put(f, L->ColCount, sizeof(int), n) ||
	       vm_put(f, L->p, sizeof(int), n + 1) || vm_put(f, L->nz, sizeof(int), n) ||
	       vm_put(f, L->next, sizeof(int), n + 2) || vm_put(f, L->prev, sizeof(int), n + 2) ||
	       put_columns(f, L, sizeof(int), L->i) || put_columns(f, L, sizeof(double), L->x) ||
	       vm_put(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	       vm_put(f, s->hist, sizeof(int), 2 * (size_t)s->hlen) ||
	       vm_put(f, s->tree_cm, sizeof(int), s->tree_nsets ? (size_t)n : 0) ||
	       vm_put(f, s->tree_cp, sizeof(int), (size_t)s->tree_nsets);
}

int fr_load(void *s_, vm_ctx *ctx, FILE *f)
{
	fr_st *s = s_;
	fr_accounts *a = &s->acc;
	int has, magic;
	s->padj_ok = 0; /* (M gathered anew on the factor loaded) */
	if (vm_get(f, &has, sizeof has, 1))
		return VM_EIO;
	if (!has)
		return VM_OK;
	if (vm_get(f, &magic, sizeof magic, 1) ||
	    (magic != FR_CHECKPOINT_MAGIC && magic != FR_CHECKPOINT_MAGIC_2))
		return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor was written by another "
					     "version of this plugin");
#define GET(x) || vm_get(f, &(x), sizeof(x), 1)
	if (magic == FR_CHECKPOINT_MAGIC ? (0 FR_SCALARS(GET)) : (0 FR_SCALARS_2(GET)))
		return VM_EIO;
#undef GET
	if (magic == FR_CHECKPOINT_MAGIC_2) {
		a->lnz_tree = 0;
		s->tree_nsets = 0;
	}
	int meta[4];
	size_t nzmax;
	/* fedge holds the 3 nv / 2 junctions a mesh can have at most */
	if (vm_get(f, meta, sizeof meta, 1) || vm_get(f, &nzmax, sizeof nzmax, 1) ||
	    meta[3] != s->n || s->ne < 0 || s->ne > 3 * ctx->mesh->nv / 2 || s->hlen < 0 ||
	    s->tree_nsets < 0 || s->tree_nsets > s->n ||
	    s->hlen > s->hcap || s->hpos < 0 || s->hpos >= (s->hcap > 0 ? s->hcap : 1))
		return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor does not fit this mesh");
	size_t n = (size_t)s->n;
	/* counts against what they can be, before CHOLMOD allocates for them: a factor has at
	 * most the n (n + 1) / 2 entries of a full triangle, and its columns follow */
	if (nzmax < n || nzmax > n * (n + 1) / 2 + n || n > vm_left(f) / sizeof(int) ||
	    meta[0] < 0 || meta[0] > s->n || meta[1] < CHOLMOD_NATURAL ||
	    meta[1] > CHOLMOD_POSTORDERED || (meta[2] != 0 && meta[2] != 1))
		return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor is corrupt (%zu entries for "
					"%zu rows, minor %d, ordering %d)", nzmax, n, meta[0],
					meta[1]);
	if (s->L)
		cholmod_free_factor(&s->L, &s->cc);
	cholmod_factor *L = cholmod_allocate_factor(n, &s->cc);
	if (!L || vm_get(f, L->Perm, sizeof(int), n) || vm_get(f, L->ColCount, sizeof(int), n)) {
		if (L)
			cholmod_free_factor(&L, &s->cc);
		return VM_EIO;
	}
	L->ordering = meta[1];
	s->L = L;
	s->gen++; /* a new pattern: the solves partition anew */
	s->last_super = 0; /* (the next refresh counts first: symbolic.c's one pass) */
	/* CHOLMOD sizes the columns from these: column k has 1 .. n - k entries */
	for (size_t k = 0; k < n; k++) {
		int cc = ((const int *)L->ColCount)[k];
		if (cc < 1 || (size_t)cc > n - k)
			return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor is corrupt (column %zu "
						"of %zu has %d entries)", k, n, cc);
	}
	if (!cholmod_change_factor(CHOLMOD_REAL, 0, 0, 1, 1, L, &s->cc) ||
	    (L->nzmax != nzmax && !cholmod_reallocate_factor(nzmax, L, &s->cc)))
		return ctx->host->error(ctx, VM_ENOMEM, "CHOLMOD could not allocate the factor");
	if (vm_get(f, L->p, sizeof(int), n + 1) || vm_get(f, L->nz, sizeof(int), n) ||
	    vm_get(f, L->next, sizeof(int), n + 2) || vm_get(f, L->prev, sizeof(int), n + 2) ||
	    get_columns(f, L, sizeof(int), L->i) || get_columns(f, L, sizeof(double), L->x) ||
	    vm_get(f, s->fedge, sizeof(int), 2 * (size_t)s->ne) ||
	    vm_get(f, s->hist, sizeof(int), 2 * (size_t)s->hlen) ||
	    vm_get(f, s->tree_cm, sizeof(int), s->tree_nsets ? n : 0) ||
	    vm_get(f, s->tree_cp, sizeof(int), (size_t)s->tree_nsets))
		return VM_EIO;
	/* the kept separator tree (order.c): each row in a set, each set's parent after it */
	for (size_t k = 0; s->tree_nsets && k < n; k++)
		if (s->tree_cm[k] < 0 || s->tree_cm[k] >= s->tree_nsets)
			return VM_EIO;
	for (int c = 0; c < s->tree_nsets; c++)
		if (s->tree_cp[c] < -1 || s->tree_cp[c] >= s->tree_nsets ||
		    (s->tree_cp[c] >= 0 && s->tree_cp[c] <= c))
			return VM_EIO;
	for (int q = 0; q < 2 * s->hlen; q++)
		if (s->hist[q] < 0 || s->hist[q] >= ctx->mesh->nv)
			return VM_EIO;
	for (int e = 0; e < 2 * s->ne; e++)
		if (s->fedge[e] < 0 || s->fedge[e] >= ctx->mesh->nv)
			return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's junction %d has vertex %d (the "
						"mesh has %d)", e / 2, s->fedge[e], ctx->mesh->nv);
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	for (size_t j = 0; j < n; j++) /* the diagonal first, rows below it */
		for (int q = 0; q < Lnz[j]; q++)
			if (Li[Lp[j] + q] < (q ? (int)j + 1 : (int)j) || Li[Lp[j] + q] >= s->n ||
			    (q == 0 && Li[Lp[j]] != (int)j))
				return VM_EIO;
	L->minor = (size_t)meta[0];
	L->is_monotonic = meta[2];
	const int *perm = L->Perm;
	for (size_t k = 0; k < n; k++)
		s->pinv[k] = -1;
	for (size_t k = 0; k < n; k++) { /* a permutation: each row once */
		if (perm[k] < 0 || perm[k] >= s->n || s->pinv[perm[k]] >= 0)
			return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor is corrupt (its "
						"permutation)");
		s->pinv[perm[k]] = (int)k;
		s->pvert[k] = s->vert[perm[k]];
	}
	if (!cholmod_check_factor(L, &s->cc))
		return ctx->host->error(ctx, VM_EPLUGIN, "the checkpoint's factor is corrupt (CHOLMOD rejects "
					"its structure)");
	s->lnz = fr_nnz(L);
	fr_report(s, ctx);
	return VM_OK;
}
