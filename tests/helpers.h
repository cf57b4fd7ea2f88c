/* Test helpers: build pipelines and runs from YAML text through the same code path as
 * `vmflow run`. */
#ifndef VMFLOW_TEST_HELPERS_H
#define VMFLOW_TEST_HELPERS_H

#include <check.h>

#include "../core/src/internal.h"

typedef struct th_run {
	vm_registry *reg;
	vm_pipeline *pl;
	vm_run *run;
	vm_mesh *m;
	vm_ctx *ctx;
	char file[256];
	vm_diag d;
} th_run;

/* Write yaml to a temporary file and load it; on failure *diag gets the messages and
 * NULL is returned. */
vm_pipeline *th_load(const char *yaml, vm_registry *reg, vm_diag *d, char *file, int flen);
/* Load and create a run (no output directory unless outdir); fails the test on error. */
void th_open(th_run *t, const char *yaml, const char *outdir);
/* th_open into out, stopped after max_steps (0: none), resumed from out's checkpoint if
 * resume. */
void th_run_into(th_run *t, const char *yaml, const char *out, long max_steps, int resume);
void th_close(th_run *t);
/* The number of lines of file path (fails the test if it cannot be opened). */
int th_count_lines(const char *path);
/* Energy and force at the current positions. */
double th_eval(th_run *t);
/* Joined diagnostics, for assertions. */
const char *th_diag_text(const vm_diag *d);
/* Make a fresh temporary directory. */
void th_tmpdir(char *buf, int len);
double th_max_abs(const double *a, int n);
/* Run a suite, print Check's report; the process exit status. */
int th_main(Suite *s);

#endif
