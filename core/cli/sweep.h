/* The sweep expander and the tables of a sweep folder, apart from the commands that write
 * files (sweep.c), so that a fuzzer can drive them (tests/fuzz/fuzz_sweep.c).
 *
 * vm_sweep_plan reads a sweep file and decides every run: its folder name and the
 * "key.path=value" overrides it applies to the base pipeline. It opens no file but the
 * sweep file itself (none at all when given the text) and writes nothing. */
#ifndef VMFLOW_SWEEP_H
#define VMFLOW_SWEEP_H

#include <stdio.h>

#include "../src/internal.h"

#define VM_SWEEP_MAXVARY 16
#define VM_SWEEP_MAX_RUNS 100000 /* the default cap on runs; --max-runs N raises it */
#define VM_SWEEP_NAME_MAX 255    /* a run folder's name: one path component */

typedef struct vm_sweep_vary {
	const vm_node *at; /* the entry in the sweep file (owned by the sweep's tree) */
	char *key;         /* the key path varied; NULL for a case list */
	char *column;      /* its sweep.tsv column: the key path, or the case list's label */
	char *label;       /* its folder-name form */
	int n;
	char **text; /* per value: as sweep.tsv shows it (a scalar's text, a list's or map's
		      * YAML flow text, a case's name) */
	char **part; /* per value: its folder-name form */
	char ***kv;  /* per value: NULL-terminated "key.path=value" overrides */
} vm_sweep_vary;

typedef struct vm_sweep {
	char *file; /* the sweep file */
	char *base; /* the base pipeline, resolved against the sweep file's folder */
	vm_node *root;
	vm_sweep_vary vary[VM_SWEEP_MAXVARY];
	int nvary, zip;
	long seeds; /* runs per combination, seed = 1..seeds (seeds: N); 0: the seed is not the
		     * sweep's to set (the base's own, or set by set:, vary or a case) */
	long ncombo, nruns;
	char **fixed; /* set: as "key.path=value", applied before the varied ones */
	int nfixed, maxsets;
	const vm_node *plots; /* NULL, or the checked list of plots */
	char **name;          /* per run: its folder in DIR/runs */
} vm_sweep;

/* Read and check a sweep file (or text, named file in messages) and plan every run; more
 * than max_runs runs is an error found before anything is allocated per run. On failure
 * returns NULL with every error found in d. */
vm_sweep *vm_sweep_plan(const char *file, const char *text, long max_runs, vm_diag *d);
void vm_sweep_free(vm_sweep *sw);
/* Run r (0 <= r < nruns): the index of its value in each vary entry, and its seed (0 when
 * the sweep sets the seed through set, vary or a case). */
void vm_sweep_run(const vm_sweep *sw, long r, int *idx, long *seed);
/* Run r's overrides in the order they apply, into sets (room for sw->maxsets; seedbuf,
 * 32 bytes, holds "seed=N"). Returns their number. */
int vm_sweep_sets(const vm_sweep *sw, long r, const char **sets, char *seedbuf);
/* "{column: 'value', .., seed: N}": run r's settings in one line, for messages (malloc'd). */
char *vm_sweep_describe(const vm_sweep *sw, long r);
/* s is a name the expander could have made: [A-Za-z0-9._+=-], not starting with '.' or
 * '-', 1 to VM_SWEEP_NAME_MAX bytes. */
int vm_sweep_name_ok(const char *s);
/* x as the shortest decimal of at most 10 digits within tol of it, else (and for tol = 0)
 * as the shortest decimal that reads back as x exactly; never "-0". */
void vm_sweep_fmt_num(char *buf, int len, double x, double tol);

/* ---- delimited tables: sweep.tsv (sep '\t') and results.csv (sep ',') ---- */
/* RFC 4180 quoting: a field holding sep, '"', CR or LF is written in double quotes with its
 * quotes doubled, which Python's csv module (the Snakefile, tools/plot_sweep.py) reads back. */
typedef struct vm_table {
	char **cell; /* cell[r * cols + c]; row 0 is the header */
	int rows, cols;
} vm_table;

void vm_table_row(FILE *f, const char *const *fields, int n, char sep);
/* Parse text (len bytes) into t: every row as wide as the header. Returns 0, or -1 with
 * "line N: what is wrong" in err. */
int vm_table_parse(const char *text, size_t len, char sep, vm_table *t, char *err, int errlen);
void vm_table_free(vm_table *t);

#endif
