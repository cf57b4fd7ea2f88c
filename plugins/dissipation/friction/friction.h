/* internal, mixed: what the files of the friction-matrix plugin share. Nothing here is
 * exported: the plugin is built with hidden visibility, and only plugin.c's descriptor
 * leaves the .so. */
#ifndef VMFLOW_FRICTION_H
#define VMFLOW_FRICTION_H

#include <cholmod.h>

#include "vmflow/plugin.h"

typedef struct fr_cfg {
	double eta, xi, reanalyse_growth;
	char update[VM_STRING_MAX], ordering[VM_STRING_MAX];
} fr_cfg;

typedef struct fr_st {
	fr_cfg c;
	cholmod_common cc;
	int started;
	cholmod_factor *L;
	int n;           /* free vertices */
	int *row;        /* [nv] vertex -> row of M, -1 for fixed */
	int *vert;       /* [n] row -> vertex */
	int *pinv;       /* [n] row -> position in the factor's permuted order */
	int *pvert;      /* [n] position in the permuted order -> vertex */
	double *b2;      /* [2n] right-hand side, then solution, x and y interleaved */
	int *fixedv, nfixed; /* the fixed vertices (v = 0) */
	int *fedge;      /* [2*ne] junction endpoints as factorized */
	int ne;
	double lnz;          /* nnz(L) now */
	double lnz_fresh;    /* nnz(L) of the last factorization from scratch */
	double lnz_order;    /* ... and of the last one with a new ordering */
	int ordering;        /* CHOLMOD_AMD, CHOLMOD_METIS or CHOLMOD_NESDIS */
	long refactorizations;
	int *wk;         /* [4n] workspace: refresh (parent, flag, pattern, stack), update */
	double *wy, *wy2; /* [n] workspace: the row being eliminated, the update columns */
} fr_st;

/* assemble.c */
double fr_nnz(const cholmod_factor *L);
void fr_free_factor(fr_st *s);
int fr_factorize_anew(fr_st *s, vm_ctx *ctx, int keep_order);

/* refresh.c */
int fr_refresh(fr_st *s, vm_ctx *ctx);

/* update.c */
int fr_update_t1s(fr_st *s, vm_ctx *ctx);

/* solve.c */
int fr_solve(void *s_, vm_ctx *ctx, const double *f, double *v);

/* checkpoint.c */
int fr_save(void *s_, vm_ctx *ctx, FILE *f);
int fr_load(void *s_, vm_ctx *ctx, FILE *f);

#endif
