/* libFuzzer target: the sweep expander (vm_sweep_plan, core/cli/sweep_plan.c) and the
 * sweep.tsv / results.csv codec on arbitrary bytes. Besides never crashing, hanging or
 * leaking, and never refusing an input without a message, every accepted plan must keep
 * the expander's promises, which are checked here and abort otherwise:
 *  - no more runs than the cap; every run folder's name from [A-Za-z0-9._+=-], not
 *    starting with '.' or '-', at most 255 bytes, and no two alike;
 *  - every override "key.path=value", with a key of names and indices joined by dots;
 *  - sweep.tsv's header and rows, and the same as CSV, read back exactly as written. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

#define CAP 2000       /* runs per input: keeps each input fast; the cap path is the same */
#define DESCRIBED 50   /* runs whose one-line description is made */

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);

static int by_str(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

static int key_path_like(const char *s, size_t n)
{
	if (!n || s[0] == '.' || s[n - 1] == '.')
		return 0;
	for (size_t i = 0; i < n; i++)
		if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
		      (s[i] >= '0' && s[i] <= '9') || s[i] == '_' ||
		      (s[i] == '.' && s[i + 1] != '.')))
			return 0;
	return 1;
}

/* rows (n fields each) written with sep and parsed back must be the same fields */
static void round_trip(const char **cells, int rows, int n, char sep)
{
	char *buf = NULL, err[256];
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	if (!f)
		return;
	for (int r = 0; r < rows; r++)
		vm_table_row(f, cells + (size_t)r * n, n, sep);
	fclose(f);
	vm_table t;
	if (vm_table_parse(buf, len, sep, &t, err, sizeof err) || t.rows != rows || t.cols != n)
		abort();
	for (long k = 0; k < (long)rows * n; k++)
		if (strcmp(t.cell[k], cells[k]))
			abort();
	vm_table_free(&t);
	free(buf);
}

static void check_plan(const vm_sweep *sw)
{
	if (sw->nruns < 1 || sw->nruns > CAP)
		abort();
	char **names = malloc(sw->nruns * sizeof(char *));
	const char **sets = malloc(sw->maxsets * sizeof(char *));
	int n = sw->nvary + 2, rows = (int)sw->nruns + 1;
	const char **cells = calloc((size_t)rows * n, sizeof(char *));
	char (*seeds)[32] = calloc(rows, 32);
	cells[0] = "name";
	for (int i = 0; i < sw->nvary; i++)
		cells[1 + i] = sw->vary[i].column;
	cells[n - 1] = "seed";
	for (long r = 0; r < sw->nruns; r++) {
		if (!vm_sweep_name_ok(sw->name[r]))
			abort();
		names[r] = sw->name[r];
		char seedbuf[32];
		int ns = vm_sweep_sets(sw, r, sets, seedbuf);
		if (ns > sw->maxsets)
			abort();
		for (int k = 0; k < ns; k++) {
			const char *eq = strchr(sets[k], '=');
			if (!eq || !key_path_like(sets[k], (size_t)(eq - sets[k])))
				abort();
		}
		if (r < DESCRIBED)
			free(vm_sweep_describe(sw, r));
		int idx[VM_SWEEP_MAXVARY];
		long seed;
		vm_sweep_run(sw, r, idx, &seed);
		cells[(r + 1) * n] = sw->name[r];
		for (int i = 0; i < sw->nvary; i++)
			cells[(r + 1) * n + 1 + i] = sw->vary[i].text[idx[i]];
		snprintf(seeds[r + 1], 32, "%ld", seed);
		cells[(r + 1) * n + n - 1] = seeds[r + 1];
	}
	qsort(names, sw->nruns, sizeof(char *), by_str);
	for (long r = 1; r < sw->nruns; r++)
		if (!strcmp(names[r], names[r - 1]))
			abort();
	round_trip(cells, rows, n, '\t');
	round_trip(cells, rows, n, ',');
	free(seeds);
	free(cells);
	free(sets);
	free(names);
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	char *text = malloc(size + 1);
	memcpy(text, data, size);
	text[size] = 0;
	vm_diag d = {0};
	vm_sweep *sw = vm_sweep_plan("fuzz_sweep.yaml", text, CAP, &d);
	if (!sw && d.n == 0)
		abort(); /* refused without saying why */
	if (sw)
		check_plan(sw);
	vm_sweep_free(sw);
	vm_diag_free(&d);
	/* the codec alone, on the raw bytes as a table */
	vm_table t;
	char err[256];
	if (!vm_table_parse(text, size, '\t', &t, err, sizeof err)) {
		round_trip((const char **)t.cell, t.rows, t.cols, '\t');
		vm_table_free(&t);
	}
	free(text);
	return 0;
}
