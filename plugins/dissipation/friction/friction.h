/* internal, mixed: what the files of the friction-matrix plugin share (README.md beside this
 * file has the equations and the tunables). Nothing here is exported: the plugin is built
 * with hidden visibility, and only plugin.c's descriptor leaves the .so; state_head.h is what
 * its tests see.
 *
 * The files in layers (a bar between two): a file calls only into the layers below its own,
 * never up nor beside it (tests/friction_layers.sh checks the objects against this table),
 * and a kernel returns a status (VM_OK, FR_PIVOT, VM_ENOMEM) and lets its caller decide:
 *
 *   plugin.c        parameters, init / finalize, the descriptor with its hooks;
 *                   topology() hands each T1 pass to the policy
 *        |
 *   solve.c         the solve and the noise: hooks that use the factor as it is and charge
 *                   their work to the accounts
 *   checkpoint.c    the factor, its layout and the accounts in a checkpoint
 *        |
 *   policy.c        every decision and the accounts it keeps (state_head.h): after a step's
 *                   T1s updates or a refresh, when to order anew and by which method, what
 *                   follows when a kernel fails
 *        |
 *   cost.c          the cost model: each kind of work's predicted ns, from counts only
 *        |
 *   change.c        a step's T1s as a change of M (combinatorics: cycles and walks)
 *   update.c        rank-1 updates and downdates of the factor (`update: updown`, and
 *                   `cholmod_updown`)
 *   refresh.c       a numeric factorization on the kept ordering, in the factor's own
 *                   storage (`update: refresh`)
 *   order.c         a new fill-reducing ordering, for M and the junctions that flip
 *   refactorize.c   CHOLMOD's analysis and factorization anew (`update: refactorize`)
 *        |
 *   reach.c         measurement only (-DFR_REACH_PROBES, empty otherwise): how much of a
 *                   refresh a refresh of its dirty columns could skip
 *        |
 *   symbolic.c      the permutation, elimination tree, column counts, layout and patterns
 *   supernodal.c    the numeric pass by dense supernodal blocks (for refresh.c)
 *   matrix.c        M's entries for CHOLMOD, nnz of M and L
 *        |
 *   subtrees.c      a partition of an elimination tree into subtrees for the threads
 *   dense.c         the supernodal pass's dense kernels, one set per vector unit
 */
#ifndef VMFLOW_FRICTION_H
#define VMFLOW_FRICTION_H

#include <cholmod.h>
#include <stddef.h>
#include <time.h>

#include "state_head.h"
#include "vmflow/plugin.h"

/* wall seconds, for `profile: true` only (never for a decision) */
static inline double fr_clock(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* update: how the factor follows the T1s of a step (the YAML names, in their order) */
enum fr_update {
	FR_AUTO,           /* per step, the cheaper of FR_UPDOWN and FR_REFRESH (predicted) */
	FR_UPDOWN,         /* rank-1 updates (update.c), a refresh once they grew the factor */
	FR_CHOLMOD_UPDOWN, /* the same with cholmod_updown, for comparison */
	FR_REFRESH,        /* a numeric factorization on the kept ordering (refresh.c) */
	FR_REFACTORIZE,    /* analyse and factorize anew through CHOLMOD (refactorize.c), for
			    * comparison */
};

/* a kernel's status besides VM_OK and VM_ENOMEM: a pivot is not positive (round-off in a
 * downdate, or M itself not positive definite); the caller decides what follows */
#define FR_PIVOT 1

/* The cost model: predicted nanoseconds of each kind of work, from counts of the factor
 * only, never from clocks (a resumed run must take the same decisions, and trajectories
 * must not depend on the machine's load). Fitted to the CPU time of each kind of work
 * inside runs of the 48 x 14 storm and flowing scenes and of the 200 x 200 box, and of
 * refreshes of boxes from 20 x 20 to 120 x 120 (docs/integrators.md, "Factor
 * maintenance", has the fit and the machine). Each decision compares two predictions, so
 * only the ratios matter. */
/* a T1's rank-1 update and downdate in one pass, per entry of L on the path (as much on
 * the 200 x 200 box as on the 48 x 14 channel: the columns near the root, which every
 * path crosses, stay in cache) */
#define FR_NS_PAIR_ENTRY 2.2
/* a lone rank-1 update or downdate (a junction change that is not a T1's four) costs this
 * share of a pair's pass */
#define FR_LONE_SHARE 0.55
/* one two-column solve, per entry of L: in cache, from memory */
#define FR_NS_SOLVE_ENTRY 1.5
#define FR_NS_SOLVE_ENTRY_MEM 3.4
/* the factor's bytes (12 per entry) that stay in cache; beyond, entries come from memory */
#define FR_CACHE_BYTES 1e6
/* a refresh: per multiply-add (sum_j c_j (c_j - 1) / 2 over the column counts c_j), per
 * entry of L, per column (two elimination-tree passes and the layout) */
#define FR_NS_REFRESH_FLOP 1.0
#define FR_NS_REFRESH_ENTRY 10.0
#define FR_NS_REFRESH_COL 40.0
/* ... supernodal (supernodal.c), used above `supernodal_flops` multiply-adds (default: the
 * crossover here, between the 20 x 20 and 40 x 40 boxes' 1.3e5 and 1.2e6) */
#define FR_NS_SUPER_FLOP 0.3
#define FR_NS_SUPER_ENTRY 15.0
#define FR_NS_SUPER_COL 60.0
/* a new ordering with its symbolic analysis (cholmod_analyze) of a matrix with z entries:
 * AMD z log2 z, nested dissection (METIS, then CAMD) z (log2 z)^2 */
#define FR_NS_ORDER_AMD 20.0
#define FR_NS_ORDER_ND 6.8
/* ... on a kept separator tree (FR_TREE: the tree repaired, CAMD, the analysis), z log2 z */
#define FR_NS_ORDER_TREE 21.0
/* `ordering: auto` orders by nested dissection on a kept tree from this many free vertices
 * on (the 100 x 100 box has 20,000, the 48 x 14 channel 1,300) */
#define FR_TREE_ROWS 10000

/* a supernode above the subtrees (the top separators) with at least this many
 * multiply-adds, its panel's and its updates', is shared by the threads (supernodal.c):
 * two fork-joins, a few microseconds, against ~0.1 ms of work */
#define FR_TOP_PARALLEL 2e5

/* the solves on threads (solve.c) go by subtrees of the factor's tree in parallel, then the
 * columns above them serially; the partition into subtrees is made anew once the repairs
 * where the factor's tree has moved across it have grown its serial top by this factor */
#define FR_SOLVE_GROWTH 1.25
/* ... whose subtrees are chosen by the work they predict, in entries of the factor: the
 * serial top's, the busiest thread's, and this much for each of a solve's two fork-joins */
#define FR_SOLVE_FORK 2000

/* the counts and pattern passes (symbolic.c) go by at most this many ranges of rows, each
 * with two ints per column of its own */
#define FR_ROW_BINS 16

/* what a new ordering is made for besides M (order.c): the junctions T1s deleted
 * lately, FR_HISTORY per free vertex, and those a T1 would make from the shortest
 * FR_PROSPECT of all junctions */
#define FR_HISTORY 1
#define FR_PROSPECT 0.05

/* the ints of a position in fr_st.padj: its degree and VM_MAXDEG neighbours */
#define FR_ADJ (1 + VM_MAXDEG)

typedef struct fr_st {
	fr_cfg c;        /* these three first: what tests see (state_head.h) */
	fr_accounts acc;
	double top_parallel;
	int simd;     /* enum fr_simd */
	double solve_fork;
	int column_path, one_columns;
	int pattern_path, pattern_copies;
	int laid_path, laid_runs;
	double laid_share;
	int gather_path;
	long gather_notes;
	int laid_short;
	int update;   /* enum fr_update */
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
	double mnz;      /* nnz of M's upper triangle (T1s keep it), at its last assembly */
	int *ecount;     /* [ne] occurrences of a junction in the step's T1 list */
	double lnz;      /* nnz(L) now (updates add fill, never remove it) */
	int fixed_ordering; /* CHOLMOD_AMD, _METIS, _NESDIS or FR_TREE: ordering given;
			     * 0: auto */
	/* the junctions that T1s deleted most recently, a ring of FR_HISTORY per free vertex
	 * (vertex pairs), written by change.c: a new ordering is made for M and these
	 * together (order.c) */
	int *hist, hcap, hlen, hpos;
	/* FR_TREE: the separator tree of the last nested dissection, kept (order.c): each row's
	 * set [n], each set's parent [n] (-1 a root), tree_nsets sets (0: none) */
	int *tree_cm, *tree_cp, tree_nsets;
	/* profile: true, the wall time of each kind of maintenance (not in checkpoints) */
	double tm_update, tm_refresh, tm_order;
	int *wk;   /* [6n] workspace: symbolic (parent, flag, pattern, stack, counts; the
		    * children's lists' tails), update rows */
	int laid;  /* fr_counts_laid() has laid out the factor and written its rows, for the
		    * refresh that follows (refresh.c), and brought padj up to date */
	int last_super; /* the last refresh went by supernodes (the next counts with the rows) */
	int *padj; /* [FR_ADJ n] M in the permuted order for the refresh's numeric pass: each
		    * position's degree and its neighbours' positions (symbolic.c, fr_gather) */
	/* padj is M on the current permutation but at the positions in gdirty (ngdirty of
	 * them, room for gdirty_cap): those whose vertices the T1s since the last gather
	 * rewired (fr_gather_note); padj_ok 0: nothing in it to go by (a new permutation,
	 * a checkpoint's factor, too many notes) */
	int padj_ok, *gdirty, ngdirty, gdirty_cap;
	/* the steps whose change rank-1 updates followed since the last refresh: the next
	 * layout leaves room for their fill only then (symbolic.c, room_of) */
	long updated;
	double *wy;       /* [n] workspace: the row being eliminated (refresh.c) */
	unsigned *wstamp; /* [n] the update's cost prediction: columns summed in this call */
	unsigned stamp;   /* ... this call's stamp */
	vm_v2d *ww;       /* [n] workspace: the update's columns, a row's two as a pair (zero
			   * between updates) */
	double *wroot;    /* [n] entries of L from each column to the root (cost.c) */
	double path_cols; /* columns on a path to the root, at the last walk (cost.c) */
	double *sw;       /* supernodal refresh: each thread's products D_K L_K' and the top's
			   * multipliers (a panel is the factor's own columns) */
	size_t sw_cap;
	int *swk;         /* its supernodes, schedule lists, partition and row maps */
	size_t swk_cap;
	/* the run's context at the hook now running (topology, solve): the kernels reach the
	 * run's threads through it (fr_threads, fr_parallel); set by each hook, never kept
	 * for use after it returns */
	vm_ctx *ctx;
	/* the solves' partition into subtrees (solve.c), valid while the factor's pattern is
	 * that of generation gen: topology and a checkpoint's load move it on */
	unsigned gen, solve_gen;
	int *spart;       /* [5 n + 66]: each column's bin, where its deferred tail begins,
			   * the bins' lists and the top's */
	int solve_bins;   /* bins of spart (0: none made) */
	int solve_top0;   /* its top's columns when it was made anew */
	int solve_one;    /* the bins predicted no faster than one thread: the solves on one */
	double solve_lnz0; /* nnz(L) when the bins were made anew */
	vm_v2d *sv;       /* [n] the forward solve's column values before the pivot */
	/* the counts and pattern passes by ranges of rows on the run's threads (symbolic.c):
	 * each row's entries in L at the last counts pass that recorded them (rowcnt, the
	 * weights of the next cuts; rowcnt_ok once there is one), the ranges of the last counts
	 * pass (row_bins, 0: it ran serially) and their cuts, and per range [2n] its flags and
	 * its share of each column's count, then that column's cursor for the pattern pass */
	int *rowcnt, rowcnt_ok, row_bins, row_cut[FR_ROW_BINS + 1];
	int *rwk;
	size_t rwk_cap;
#ifdef FR_REACH_PROBES
	/* measurement only (refresh.c): the last refresh's M, tree, counts and factor, and at
	 * a refresh each column's mark, 1 if it may differ from the last refresh's (dirty),
	 * which supernodal.c's probes split the supernodes by */
	struct fr_reach *reach;
	unsigned char *dirty;
	int clean_only; /* symbolic.c's pattern pass on the clean columns alone */
#endif
} fr_st;

/* the run's threads (1 outside a hook) */
static inline int fr_threads(const fr_st *s)
{
	return s->ctx ? s->ctx->host->threads(s->ctx) : 1;
}

/* fn(arg, k) for k in 0 .. n-1 on the run's threads, in any order (the host's parallel) */
static inline void fr_parallel(fr_st *s, int n, void (*fn)(void *arg, int k), void *arg)
{
	if (s->ctx && n > 1) {
		s->ctx->host->parallel(s->ctx, n, fn, arg);
		return;
	}
	for (int k = 0; k < n; k++)
		fn(arg, k);
}

_Static_assert(offsetof(fr_st, c) == offsetof(fr_state_head, c) &&
		       offsetof(fr_st, acc) == offsetof(fr_state_head, acc) &&
		       offsetof(fr_st, top_parallel) == offsetof(fr_state_head, top_parallel) &&
		       offsetof(fr_st, simd) == offsetof(fr_state_head, simd) &&
		       offsetof(fr_st, solve_fork) == offsetof(fr_state_head, solve_fork) &&
		       offsetof(fr_st, column_path) == offsetof(fr_state_head, column_path) &&
		       offsetof(fr_st, one_columns) == offsetof(fr_state_head, one_columns) &&
		       offsetof(fr_st, pattern_path) == offsetof(fr_state_head, pattern_path) &&
		       offsetof(fr_st, pattern_copies) == offsetof(fr_state_head, pattern_copies) &&
		       offsetof(fr_st, laid_path) == offsetof(fr_state_head, laid_path) &&
		       offsetof(fr_st, gather_path) == offsetof(fr_state_head, gather_path) &&
		       offsetof(fr_st, gather_notes) == offsetof(fr_state_head, gather_notes) &&
		       offsetof(fr_st, laid_short) == offsetof(fr_state_head, laid_short),
	       "tests read the state's head as state_head.h has it");

/* One column of a change of M: up to four vertices with their coefficients. */
typedef struct fr_col {
	int v[4];
	double c[4];
	int n;
} fr_col;

/* The net change of M in a step: npair T1s (up[q] then down[q] in one pass, q < npair),
 * then lone junction columns: up[npair .. nup), down[npair .. ndown). */
typedef struct fr_change {
	fr_col *up, *down;
	int npair, nup, ndown;
} fr_change;

/* policy.c: after each T1 pass (rewired NULL: the step's T1s are not known), the factor
 * brought up to date; the work of the hooks charged; the counts into summary.json */
int fr_follow(fr_st *s, vm_ctx *ctx, const int *rewired, int n);
void fr_work(fr_st *s, int kind, double ns);
void fr_report(fr_st *s, vm_ctx *ctx);

/* cost.c (predicted ns) */
double fr_refresh_ns(const fr_st *s, const int *count);
int fr_use_supernodal(const fr_st *s, const int *count);
double fr_solve_ns(const fr_st *s);
double fr_order_ns(const fr_st *s, int method);
double fr_update_ns(fr_st *s, const fr_change *ch);
void fr_costs_on(fr_st *s, const vm_mesh *m, const int *perm, double out[3]);

/* change.c */
int fr_change_of_step(fr_st *s, const vm_mesh *m, const int *rewired, int n, fr_change *ch);
void fr_change_free(fr_change *ch);

/* update.c: VM_OK, FR_PIVOT or VM_ENOMEM */
int fr_updown(fr_st *s, const fr_change *ch);
int fr_cholmod_updown(fr_st *s, const fr_change *ch);

/* refresh.c: VM_OK, FR_PIVOT or VM_ENOMEM */
int fr_refresh_storage(fr_st *s, const int *perm, int method);
int fr_refresh(fr_st *s, const vm_mesh *m, double lnz, int supernodal);
#ifdef FR_REACH_PROBES
/* reach.c, measurement only: the marks before the layout (0: none, out of memory), the
 * report after the numeric pass */
int fr_reach_mark(fr_st *s, const vm_mesh *m);
void fr_reach_report(fr_st *s, const vm_mesh *m, double lnz, int supernodal);
void fr_reach_free(fr_st *s);
#endif

/* order.c: VM_OK or VM_ENOMEM */
int fr_order(fr_st *s, const vm_mesh *m, int method, int *perm);
/* the method as the factor records it (CHOLMOD's number; FR_TREE's is CHOLMOD_GIVEN) */
static inline int fr_factor_ordering(int method)
{
	return method == FR_TREE ? CHOLMOD_GIVEN : method;
}

/* 1 if CHOLMOD's analysis L used another ordering than the nesdis asked (a CHOLMOD
 * number): nesdis out of memory falls back to AMD, saying nothing (status OK), and a
 * factor of another ordering has another round-off: the run would go on off its
 * trajectory, where out of memory is to stop it (docs/reliability.md). Not for metis,
 * which CHOLMOD also swaps for AMD by design (Common->metis_memory). */
static inline int fr_ordering_fell_back(const cholmod_factor *L, int asked)
{
	return asked == CHOLMOD_NESDIS && L->ordering != asked;
}

/* refactorize.c: VM_OK, FR_PIVOT (*minor: the row) or VM_ENOMEM */
int fr_refactorize(fr_st *s, const vm_mesh *m, int method, const int *perm, int *minor);

/* symbolic.c */
void fr_permute(fr_st *s, const int *perm);
double fr_counts(fr_st *s, const vm_mesh *m);
double fr_counts_laid(fr_st *s, const vm_mesh *m);
int fr_layout(fr_st *s);
void fr_gather(fr_st *s, const vm_mesh *m);
void fr_gather_note(fr_st *s, const vm_mesh *m, const int *rewired, int n);
void fr_pattern(fr_st *s, const vm_mesh *m);
#ifdef FR_REACH_PROBES
void fr_pattern_clean(fr_st *s, const vm_mesh *m);
#endif

/* supernodal.c: VM_OK, FR_PIVOT or VM_ENOMEM */
int fr_numeric_supernodal(fr_st *s);

/* subtrees.c */
void fr_subtrees(int n, const int *parent, const double *own, int nb, int *owner, int *work,
		 double *sub);

/* dense.c: the supernodal pass's dense kernels for one vector unit (their contracts in
 * dense.c); every set computes the same bits */
typedef struct fr_dense {
	const char *name;
	void (*gemm_sub)(int m1, int m2, int k, const double *const *A, const double *B,
			 double *W, const size_t *off, const int *map, int dense);
	/* the panel's columns P[c] in the factor (row a of column c at P[c][a], a >= c) */
	int (*panel_factor)(double *const *P, int rows, int w, int c_from, double *F);
	void (*panel_rows)(double *const *P, int w, int c_from, int a_lo, int a_hi,
			   const double *Ff);
	void (*panel_update)(double *const *P, int k, int c_lo, int c_hi, int a_lo, int a_hi,
			     const double *Fu, int ldu);
} fr_dense;
/* the set of path (enum fr_simd); AUTO or a path the CPU lacks: the widest it has */
const fr_dense *fr_dense_kernels(int path);
/* the widest path the CPU (and the OS) runs */
int fr_dense_widest(void);
/* "auto", "sse2", "avx2", "avx512" (NULL or "": auto) -> enum fr_simd, -1 for any other */
int fr_dense_path(const char *name);
const char *fr_dense_name(int path);

/* matrix.c */
cholmod_sparse *fr_matrix(fr_st *s, const vm_mesh *m);
double fr_nnz(const cholmod_factor *L);

/* solve.c */
int fr_solve(void *s_, vm_ctx *ctx, const vm_eval *at, const double *f, double *v);
int fr_noise(void *s_, vm_ctx *ctx, const vm_eval *at, const double *z, double *out);

/* checkpoint.c */
int fr_save(void *s_, vm_ctx *ctx, FILE *f);
int fr_load(void *s_, vm_ctx *ctx, FILE *f);

#endif
