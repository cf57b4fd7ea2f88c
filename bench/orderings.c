/* vmflow_orderings: the fill-reducing orderings of the friction factor compared on one
 * state, what a refresh costs on each, and how each ages as the tissue rewires.
 *
 *   vmflow_orderings FILE.yaml [--set K=V]... [--state S.json[.gz]] [--steps N]
 *                    [--only amd|metis|nesdis|nesdis_tree]
 *
 * Opens the run (its dissipation must be `internal` or `mixed` with eta > 0), then for each
 * method orders M with the junctions that flip, as the plugin does (order.c, compiled into
 * this program), and prints nnz(L) and the refresh's multiply-adds sum_j c_j (c_j - 1) / 2
 * of a fresh factor on it. Then it runs N steps (default 100) as the config says and
 * prints after 12, 24, 48, ... steps, for each method, the fill of a fresh factor on the
 * ordering made at the start (how it aged) and on a new one (made with the junctions T1s
 * deleted meanwhile; nesdis_tree's on its separator tree from the start, repaired), and
 * the run's own account: its orderings, its fresh factors' mean fill and their predicted
 * refresh work (cost.c, from counts: comparable between runs whatever the machine's load).
 * Instruction counts of each method: run under callgrind and read the inclusive cost of
 * order_<method> (callgrind_annotate --inclusive=yes): a function per method for that. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../plugins/dissipation/friction/friction.h"
#include "internal.h"
#include "run/run_state.h"

static const char *const names[] = {"amd", "metis", "nesdis", "nesdis_tree"};
#define NM 4

__attribute__((noinline)) static int order_amd(fr_st *s, const vm_mesh *m, int *p)
{
	return fr_order(s, m, CHOLMOD_AMD, p);
}
__attribute__((noinline)) static int order_metis(fr_st *s, const vm_mesh *m, int *p)
{
	return fr_order(s, m, CHOLMOD_METIS, p);
}
__attribute__((noinline)) static int order_nesdis(fr_st *s, const vm_mesh *m, int *p)
{
	return fr_order(s, m, CHOLMOD_NESDIS, p);
}
/* nesdis_tree on the bench's own tree (the run's stays as the run left it): a new tree at
 * the start, the kept one repaired after */
static int bench_nsets, *bench_cm, *bench_cp;
__attribute__((noinline)) static int order_nesdis_tree(fr_st *s, const vm_mesh *m, int *p)
{
	int *cm = s->tree_cm, *cp = s->tree_cp, ns = s->tree_nsets;
	s->tree_cm = bench_cm, s->tree_cp = bench_cp, s->tree_nsets = bench_nsets;
	int rc = fr_order(s, m, FR_TREE, p);
	bench_nsets = s->tree_nsets;
	s->tree_cm = cm, s->tree_cp = cp, s->tree_nsets = ns;
	return rc;
}
static int (*const order_by[])(fr_st *, const vm_mesh *, int *) = {order_amd, order_metis,
								   order_nesdis, order_nesdis_tree};

/* nnz(L) and the refresh's multiply-adds of a fresh factor on perm; the factor's own
 * permutation restored in the state after */
static void fill_on(fr_st *s, const vm_mesh *m, const int *perm, double *lnz, double *flops)
{
	fr_permute(s, perm);
	*lnz = fr_counts(s, m);
	const int *cnt = s->wk + 4 * s->n;
	double f = 0;
	for (int j = 0; j < s->n; j++)
		f += 0.5 * (double)cnt[j] * (cnt[j] - 1);
	*flops = f;
	fr_permute(s, s->L->Perm);
}

static int valid(const int *perm, int n)
{
	char *seen = calloc(n, 1);
	int ok = seen != NULL;
	for (int k = 0; ok && k < n; k++)
		ok = perm[k] >= 0 && perm[k] < n && !seen[perm[k]]++;
	free(seen);
	return ok;
}

int main(int argc, char **argv)
{
	const char *file = NULL, *state = NULL, *sets[16];
	int nset_args = 0, only = -1;
	long steps = 100;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--set") && i + 1 < argc && nset_args < 16)
			sets[nset_args++] = argv[++i];
		else if (!strcmp(argv[i], "--state") && i + 1 < argc)
			state = argv[++i];
		else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
			steps = atol(argv[++i]);
		else if (!strcmp(argv[i], "--only") && i + 1 < argc) {
			i++;
			for (int k = 0; k < NM; k++)
				if (!strcmp(argv[i], names[k]))
					only = k;
			if (only < 0) {
				fprintf(stderr, "vmflow_orderings: --only %s: expected amd, metis, "
						"nesdis or nesdis_tree\n", argv[i]);
				return 2;
			}
		} else if (argv[i][0] == '-' || file) {
			fprintf(stderr, "usage: vmflow_orderings FILE.yaml [--set K=V]... [--state "
					"S.json[.gz]] [--steps N] [--only METHOD]\n");
			return 2;
		} else
			file = argv[i];
	}
	if (!file) {
		fprintf(stderr, "vmflow_orderings: no config given\n");
		return 2;
	}
	char dir[64] = "/tmp/vmflow-orderings-XXXXXX", plain[128];
	if (!mkdtemp(dir))
		return 1;
	size_t sl = state ? strlen(state) : 0;
	if (sl > 3 && !strcmp(state + sl - 3, ".gz")) {
		char cmd[8400];
		snprintf(plain, sizeof plain, "%s/state.json", dir);
		snprintf(cmd, sizeof cmd, "gzip -dc '%s' > '%s'", state, plain);
		if (system(cmd)) {
			fprintf(stderr, "vmflow_orderings: cannot decompress %s\n", state);
			return 1;
		}
		state = plain;
	}
	vm_diag d = {0};
	vm_registry *reg = vm_registry_new();
	vm_pipeline *pl = vm_pipeline_load(file, sets, nset_args, reg, &d);
	vm_run_opts o = {.state_override = state};
	vm_run *r = NULL;
	if (!pl || vm_run_create(&r, pl, &o, &d) || vm_run_eval(r, &d)) {
		vm_diag_print(&d, stderr);
		return 1;
	}
	fr_st *s = r->dissipation.state;
	vm_mesh *m = vm_run_mesh(r);
	if (!s || !s->L) {
		fprintf(stderr, "vmflow_orderings: %s: the dissipation keeps no factor\n", file);
		return 1;
	}
	int n = s->n, *first = malloc((size_t)NM * n * sizeof(int)), *perm = malloc(n * sizeof(int));
	bench_cm = malloc(n * sizeof(int));
	bench_cp = malloc(n * sizeof(int));
	if (!first || !perm || !bench_cm || !bench_cp)
		return 1;
	printf("%s: %d free vertices, nnz(M) %.0f, t = %g\n", file, n, s->mnz, vm_run_ctx(r)->t);
	printf("%-10s %-22s %12s %14s\n", "method", "when", "nnz(L)", "refresh flops");
	for (int k = 0; k < NM; k++) {
		if (only >= 0 && k != only)
			continue;
		double lnz, fl;
		if (order_by[k](s, m, first + (size_t)k * n) || !valid(first + (size_t)k * n, n)) {
			fprintf(stderr, "vmflow_orderings: %s failed\n", names[k]);
			return 1;
		}
		fill_on(s, m, first + (size_t)k * n, &lnz, &fl);
		printf("%-10s %-22s %12.0f %14.4g\n", names[k], "new, at the start", lnz, fl);
	}
	if (only < 0)
		printf("nesdis_tree's first ordering %s nesdis's\n",
		       memcmp(first + 2 * (size_t)n, first + 3 * (size_t)n, n * sizeof(int)) ? "differs from" : "is");
	long t1 = vm_run_ctx(r)->t1_count, done = 0, refreshes = 0;
	double refresh_ns = 0, fill = 0;
	for (long at = steps > 12 ? 12 : steps; done < steps; at = at * 2 > steps ? steps : at * 2) {
		for (; done < at; done++) {
			long fac = s->acc.factorizations;
			if (vm_run_advance(r, &d)) {
				vm_diag_print(&d, stderr);
				return 1;
			}
			if (s->acc.factorizations > fac) { /* the run's own refreshes, as predicted */
				refreshes += s->acc.factorizations - fac;
				refresh_ns += (s->acc.factorizations - fac) * s->acc.refresh_ns;
				fill += (s->acc.factorizations - fac) * s->acc.lnz_fresh;
			}
		}
		printf("after %ld steps (t = %g, %ld T1s, %d junctions remembered):\n", done,
		       vm_run_ctx(r)->t, vm_run_ctx(r)->t1_count - t1, s->hlen);
		printf("  the run (its ordering %d): %ld orderings, %ld fresh factors, mean nnz(L) %.0f, "
		       "predicted refresh work %.3g ns\n", s->acc.ordering, s->acc.orderings, refreshes,
		       refreshes ? fill / refreshes : 0, refresh_ns);
		for (int k = 0; k < NM; k++) {
			if (only >= 0 && k != only)
				continue;
			double lnz, fl;
			fill_on(s, m, first + (size_t)k * n, &lnz, &fl);
			printf("%-10s %-22s %12.0f %14.4g\n", names[k], "kept from the start", lnz, fl);
			if (order_by[k](s, m, perm) || !valid(perm, n))
				return 1;
			fill_on(s, m, perm, &lnz, &fl);
			printf("%-10s %-22s %12.0f %14.4g\n", names[k], "new", lnz, fl);
		}
	}
	free(first);
	free(perm);
	free(bench_cm);
	free(bench_cp);
	vm_run_free(r);
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	return system(cmd) ? 1 : 0;
}
