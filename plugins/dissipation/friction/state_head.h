/* internal, mixed: the head of the plugin's state, its parameters and the policy's accounts
 * (the counts and predicted costs its decisions rest on, policy.c), and the plugin's one
 * surface for its tests. The state begins with them (friction.h checks it), so a test that
 * holds the state (the run's dissipation.state) reads the accounts to see what was decided,
 * and writes one to force a decision (tests/test_physics.c). Nothing of CHOLMOD's is
 * needed to use them; `ordering` holds CHOLMOD's number for the method (CHOLMOD_AMD,
 * _METIS or _NESDIS) or FR_TREE. The accounts go into a checkpoint (checkpoint.c): a resumed run
 * takes the same decisions. */
#ifndef VMFLOW_FRICTION_STATE_HEAD_H
#define VMFLOW_FRICTION_STATE_HEAD_H

#include "vmflow/plugin.h"

/* the YAML parameters (plugin.c's table) */
typedef struct fr_cfg {
	double eta, xi, reanalyse_growth, reorder_growth, supernodal_flops;
	int update, ordering; /* choice parameters: enum fr_update; the index in plugin.c's orderings */
	int profile;
} fr_cfg;

/* the ordering method that is not CHOLMOD's: nested dissection on a kept separator tree
 * (order.c); the factor itself records it as CHOLMOD_GIVEN */
#define FR_TREE 16

/* kinds of work on the factor */
enum { FR_WORK_SOLVE, FR_WORK_UPDATE, FR_WORK_REFRESH };

typedef struct fr_accounts {
	long factorizations; /* every fresh factorization (refresh or analysis) */
	long orderings;      /* new fill-reducing orderings among them */
	long update_steps;   /* steps whose T1s went to rank-1 updates */
	int ordering;        /* the method of the current ordering */
	int provisional;     /* the ordering was made with no junction deleted yet */
	double lnz_fresh;    /* nnz(L) of the last fresh factorization (refresh or analysis) */
	double lnz_order;    /* ... of the first one with the current ordering */
	double lnz_tree;     /* ... of the first one on the kept separator tree (FR_TREE) */
	double rho[3];       /* each kind of work's predicted cost under AMD's ordering over
			      * that under nested dissection's (the first factorization, for
			      * `ordering: auto`) */
	/* predicted ns (cost.c) */
	double refresh_ns; /* a refresh of the last fresh pattern */
	double work_ns;    /* work on the factor since the last fill check */
	double excess_ns;  /* the share of the work since the last new ordering that its
			    * fill's growth cost */
	double life_ns;    /* work since the last new ordering */
	double work_by[3]; /* ... by kind */
	double stale;      /* nnz(L) of a fresh factor on the kept ordering over lnz_order,
			    * less 1, at the last check */
} fr_accounts;

/* the vector units the supernodal refresh's dense kernels are written for (dense.c); AUTO:
 * the widest the CPU has */
enum fr_simd { FR_SIMD_AUTO, FR_SIMD_SSE2, FR_SIMD_AVX2, FR_SIMD_AVX512 };

/* how the state begins; top_parallel: the multiply-adds from which a supernode above the
 * subtrees is shared by the threads (FR_TOP_PARALLEL; not a parameter: the factor is the
 * same for every value, which tests lower to 0 to share every one); simd: the dense
 * kernels' path (enum fr_simd, from $VMFLOW_SIMD at init; one the CPU lacks runs the widest
 * it has): the factor is the same on every path, which tests compare; solve_fork: what a
 * fork-join of the solves on threads is counted as against the entries of the factor when
 * their partition is chosen (FR_SOLVE_FORK; not a parameter: the solution is the same for
 * every partition, and on one thread; tests lower it below any factor's size to take the
 * threads' path on small factors, which on their own stay on one); column_path: 1 (the
 * default) a supernode of one column goes by its own path in the supernodal refresh, 0 by
 * the general one (supernodal.c; not a parameter: the factor is the same, which tests
 * compare); one_columns: the supernodes that took that path in the last supernodal
 * refresh (written, never read: tests see that the path ran); pattern_path: 1 (the
 * default) the supernodal refresh's pattern pass on one thread goes column by column, 0
 * row by row (symbolic.c; not a parameter: the rows are the same, which tests compare);
 * pattern_copies: the columns the last pass by columns copied from a child's (written,
 * never read); laid_path: 1 (the default) a refresh by supernodes counts, lays out and
 * writes the rows of L in one pass by columns, 0 counts first (symbolic.c; not a
 * parameter: the factor is the same, which tests compare); laid_runs: the refreshes that
 * took that pass (written, never read); laid_share: tests set it between 0 and 1 for the
 * pass to take the factor's storage as that share of its size (0: all of it), so that
 * it gives up part of the way and the refresh counts first on what it left; gather_path:
 * 1 (the default) that pass gathers M again only at the positions whose vertices the
 * T1s since the last gather rewired, 0 at every position (symbolic.c, fr_gather_note;
 * not a parameter: M is the same, which tests compare); gather_notes: the positions
 * gathered again that way (written, never read); laid_short: the one passes that gave up
 * for want of room in the factor's storage (written, never read) */
typedef struct fr_state_head {
	fr_cfg c;
	fr_accounts acc;
	double top_parallel;
	int simd;
	double solve_fork;
	int column_path, one_columns;
	int pattern_path, pattern_copies;
	int laid_path, laid_runs;
	double laid_share;
	int gather_path;
	long gather_notes;
	int laid_short;
} fr_state_head;

#endif
