/* vmflow sweep: parameter sweeps expanded into one resolved pipeline per run, run by an
 * existing workflow engine (workflow/Snakefile: Snakemake, locally or on SLURM), and
 * collected into one tidy CSV.
 *
 *   vmflow sweep expand SWEEP.yaml -o DIR   DIR/runs/NAME/pipeline.yaml, DIR/sweep.tsv
 *   vmflow sweep collect DIR                DIR/results.csv: one row per run
 *   vmflow sweep status DIR [--cores N]     done / running / failed / pending, time left
 *
 * A sweep file:
 *   vmflow_sweep: 1
 *   base: ../channel_internal.yaml          (relative to the sweep file)
 *   set: {stages.1.until: 2000}             (fixed overrides, optional)
 *   vary:
 *     - {key: forces.1.zeta, values: [0, 0.05, 0.1]}
 *     - {key: dissipation.xi, logrange: [1e-5, 1, 6]}     (n points, log-spaced)
 *     - {key: tissue.cells, values: [[48, 8], [48, 14]]}
 *     - {key: forces.0.p0, range: [3.7, 4.0, 4]}          (n points, evenly spaced)
 *   combine: cross                          (every combination; zip: element by element)
 *   seeds: 3                                (each combination with seed = 1, 2, 3)
 */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <libgen.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "../src/internal.h"

#define MAXVARY 16

typedef struct vary {
	char key[256], label[64]; /* a case list's key is its label */
	int n;
	char **disp; /* per value: its text in folder names and sweep.tsv */
	char ***kv;  /* per value: NULL-terminated "key.path=value" overrides */
} vary;

static void vary_value(vary *v, int i, char *disp, const char *key, const char *val)
{
	v->disp[i] = disp;
	v->kv[i] = calloc(2, sizeof(char *));
	v->kv[i][0] = malloc(strlen(key) + strlen(val) + 2);
	sprintf(v->kv[i][0], "%s=%s", key, val);
}

static void vary_alloc(vary *v, int n)
{
	v->n = n;
	v->disp = calloc(n, sizeof(char *));
	v->kv = calloc(n, sizeof(char **));
}

static void vary_free(vary *v)
{
	for (int i = 0; i < v->n; i++) {
		free(v->disp[i]);
		for (int k = 0; v->kv[i] && v->kv[i][k]; k++)
			free(v->kv[i][k]);
		free(v->kv[i]);
	}
	free(v->disp);
	free(v->kv);
}

/* {label: NAME, cases: {case1: {key.path: value, ..}, case2: {..}}}: runs that differ in
 * several keys at once (a dissipation model with its own durations, a start protocol) */
static int parse_cases(const vm_node *v, const vm_node *cs, vary *out, vm_diag *d,
		       const char *where)
{
	const vm_node *lb = vm_map_get(v, "label");
	snprintf(out->key, sizeof out->key, "%s", lb && lb->type == VM_N_SCALAR ? lb->text : "case");
	snprintf(out->label, sizeof out->label, "%s", out->key);
	if ((int)v->nkid != 1 + !!lb || cs->type != VM_N_MAP || !cs->nkid) {
		vm_diag_add(d, "%s: error: vary: a case list is {label: NAME, cases: {NAME: {key.path: "
			    "value, ..}, ..}} and nothing else", where);
		return 1;
	}
	vary_alloc(out, cs->nkid);
	for (int i = 0; i < cs->nkid; i++) {
		const vm_node *c = cs->kid[i];
		out->disp[i] = strdup(c->key);
		if (c->type != VM_N_MAP) {
			char w[512];
			vm_node_where(c, w, sizeof w);
			vm_diag_add(d, "%s: error: vary.cases.%s: expected a mapping of key.path: value",
				    w, c->key);
			return 1;
		}
		out->kv[i] = calloc(c->nkid + 1, sizeof(char *));
		for (int k = 0; k < c->nkid; k++) {
			char *fv = vm_node_flow(c->kid[k]);
			out->kv[i][k] = malloc(strlen(c->kid[k]->key) + strlen(fv) + 2);
			sprintf(out->kv[i][k], "%s=%s", c->kid[k]->key, fv);
			free(fv);
		}
	}
	return 0;
}

static void sweep_usage(void)
{
	fprintf(stderr, "usage: vmflow sweep expand SWEEP.yaml -o DIR\n"
			"       vmflow sweep collect DIR\n"
			"       vmflow sweep status DIR [--cores N]\n");
}

static char *fmt_num(double x)
{
	char b[64];
	snprintf(b, sizeof b, "%.6g", x);
	return strdup(b);
}

static int parse_vary(const vm_node *v, vary *out, vm_diag *d)
{
	char where[512];
	vm_node_where(v, where, sizeof where);
	const vm_node *cs = v->type == VM_N_MAP ? vm_map_get(v, "cases") : NULL;
	if (cs)
		return parse_cases(v, cs, out, d, where);
	const vm_node *k = vm_map_get(v, "key"), *lb = vm_map_get(v, "label");
	if (v->type != VM_N_MAP || !k || k->type != VM_N_SCALAR ||
	    (lb && lb->type != VM_N_SCALAR)) {
		vm_diag_add(d, "%s: error: vary: each entry is {key: PATH, values: [..]} (or range "
			    "/ logrange: [from, to, n]; optional label: NAME), or {label: NAME, "
			    "cases: {..}}", where);
		return 1;
	}
	snprintf(out->key, sizeof out->key, "%s", k->text);
	const char *last = strrchr(k->text, '.');
	snprintf(out->label, sizeof out->label, "%s", lb ? lb->text : last ? last + 1 : k->text);
	const vm_node *vals = vm_map_get(v, "values"), *rg = vm_map_get(v, "range"),
		      *lg = vm_map_get(v, "logrange");
	if (!!vals + !!rg + !!lg != 1 || (int)v->nkid != 2 + !!lb) {
		vm_diag_add(d, "%s: error: vary.%s: give exactly one of values, range, logrange",
			    where, out->key);
		return 1;
	}
	if (vals) {
		if (vals->type != VM_N_SEQ || !vals->nkid) {
			vm_diag_add(d, "%s: error: vary.%s.values: expected a non-empty list", where,
				    out->key);
			return 1;
		}
		vary_alloc(out, vals->nkid);
		for (int i = 0; i < out->n; i++) {
			char *fv = vm_node_flow(vals->kid[i]);
			vary_value(out, i, fv, out->key, fv);
		}
		return 0;
	}
	const vm_node *r = rg ? rg : lg;
	double a, b, n;
	char *e1, *e2, *e3;
	if (r->type != VM_N_SEQ || r->nkid != 3 || r->kid[0]->type != VM_N_SCALAR ||
	    r->kid[1]->type != VM_N_SCALAR || r->kid[2]->type != VM_N_SCALAR ||
	    ((a = strtod(r->kid[0]->text, &e1)), *e1) || ((b = strtod(r->kid[1]->text, &e2)), *e2) ||
	    ((n = strtod(r->kid[2]->text, &e3)), *e3) || n < 1 || n != floor(n) || n > 10000 ||
	    (lg && (a <= 0 || b <= 0))) {
		vm_diag_add(d, "%s: error: vary.%s.%s: expected [from, to, n] with n >= 1 whole%s",
			    where, out->key, rg ? "range" : "logrange", lg ? " and from, to > 0" : "");
		return 1;
	}
	vary_alloc(out, (int)n);
	for (int i = 0; i < out->n; i++) {
		double u = out->n == 1 ? 0 : (double)i / (out->n - 1);
		char *fv = fmt_num(rg ? a + u * (b - a) : exp(log(a) + u * (log(b) - log(a))));
		vary_value(out, i, fv, out->key, fv);
	}
	return 0;
}

/* a file-name friendly rendering of a value */
static void clean(const char *in, char *out, int len)
{
	int k = 0;
	for (const char *p = in; *p && k < len - 1; p++) {
		char c = *p;
		if (c == ' ' || c == '[' || c == ']' || c == '{' || c == '}' || c == '"')
			continue;
		out[k++] = (c == ',' || c == ':' || c == '/') ? 'x' : c;
	}
	out[k] = 0;
}

static int cmd_expand(const char *file, const char *dir)
{
	vm_diag d = {.echo = NULL};
	vm_node *root = vm_node_parse(file, NULL, &d);
	int rc = 1;
	vary vy[MAXVARY];
	memset(vy, 0, sizeof vy);
	int nv = 0;
	if (!root)
		goto out;
	char where[512];
	vm_node_where(root, where, sizeof where);
	const vm_node *ver = vm_map_get(root, "vmflow_sweep"), *base = vm_map_get(root, "base");
	const vm_node *set = vm_map_get(root, "set"), *va = vm_map_get(root, "vary");
	const vm_node *comb = vm_map_get(root, "combine"), *sd = vm_map_get(root, "seeds");
	const vm_node *plots = vm_map_get(root, "plots");
	static const char *const known[] = {"vmflow_sweep", "base", "set", "vary", "combine",
					    "seeds", "plots", NULL};
	for (int k = 0; root->type == VM_N_MAP && k < root->nkid; k++) {
		int ok = 0;
		for (int j = 0; known[j] && !ok; j++)
			ok = !strcmp(root->kid[k]->key, known[j]);
		if (!ok) {
			vm_node_where_key(root->kid[k], where, sizeof where);
			vm_diag_add(&d, "%s: error: unknown key '%s' (expected vmflow_sweep, base, set, "
				    "vary, combine, seeds, plots)", where, root->kid[k]->key);
		}
	}
	for (int k = 0; plots && k < (plots->type == VM_N_SEQ ? plots->nkid : 1); k++) {
		const vm_node *p = plots->type == VM_N_SEQ ? plots->kid[k] : plots;
		const vm_node *o = p->type == VM_N_MAP ? vm_map_get(p, "out") : NULL;
		if (plots->type != VM_N_SEQ || !o || o->type != VM_N_SCALAR || strchr(o->text, '/')) {
			vm_node_where(p, where, sizeof where);
			vm_diag_add(&d, "%s: error: plots: expected a list of {out: NAME.png, x: COLUMN, "
				    "y: KEY, ..} (options of tools/plot_sweep.py; out is a file name in "
				    "the sweep folder)", where);
			break;
		}
	}
	if (!ver || ver->type != VM_N_SCALAR || strcmp(ver->text, "1"))
		vm_diag_add(&d, "%s: error: missing 'vmflow_sweep: 1'", file);
	if (!base || base->type != VM_N_SCALAR)
		vm_diag_add(&d, "%s: error: missing 'base: PIPELINE.yaml'", file);
	if (set && set->type != VM_N_MAP)
		vm_diag_add(&d, "%s: error: set: expected a mapping of key.path: value", file);
	if (!va || va->type != VM_N_SEQ || !va->nkid || va->nkid > MAXVARY)
		vm_diag_add(&d, "%s: error: vary: expected a list of 1 to %d parameters", file, MAXVARY);
	int zip = comb && comb->type == VM_N_SCALAR && !strcmp(comb->text, "zip");
	if (comb && (comb->type != VM_N_SCALAR || (strcmp(comb->text, "zip") && strcmp(comb->text, "cross"))))
		vm_diag_add(&d, "%s: error: combine: expected cross or zip", file);
	long seeds = 1;
	if (sd) {
		char *e;
		seeds = sd->type == VM_N_SCALAR ? strtol(sd->text, &e, 10) : 0;
		if (sd->type != VM_N_SCALAR || *e || seeds < 1 || seeds > 100000)
			vm_diag_add(&d, "%s: error: seeds: expected a whole number >= 1", file);
	}
	for (int i = 0; root && va && va->type == VM_N_SEQ && i < va->nkid && i < MAXVARY; i++, nv++)
		parse_vary(va->kid[i], &vy[i], &d);
	for (int i = 0; i < nv; i++)
		for (int j = 0; j < i; j++)
			if (!strcmp(vy[i].label, vy[j].label)) {
				/* two keys end alike: label by the whole key */
				char whole[sizeof vy[i].key];
				memcpy(whole, vy[i].key, sizeof whole);
				snprintf(vy[i].label, sizeof vy[i].label, "%s", whole);
			}
	long combos = 1;
	for (int i = 0; i < nv; i++) {
		if (zip && vy[i].n != vy[0].n)
			vm_diag_add(&d, "%s: error: combine: zip needs lists of one length (%s has %d, "
				    "%s %d)", file, vy[i].key, vy[i].n, vy[0].key, vy[0].n);
		combos = zip ? vy[0].n : combos * vy[i].n;
	}
	if (d.n)
		goto out;
	char basepath[4096];
	char *dup = strdup(file);
	if (base->text[0] == '/')
		snprintf(basepath, sizeof basepath, "%s", base->text);
	else
		snprintf(basepath, sizeof basepath, "%s/%s", dirname(dup), base->text);
	free(dup);
	char path[4400];
	snprintf(path, sizeof path, "%s/runs", dir);
	if (vm_mkdir_p(path)) {
		vm_diag_add(&d, "%s: error: cannot create: %s", path, strerror(errno));
		goto out;
	}
	snprintf(path, sizeof path, "%s/sweep.tsv", dir);
	FILE *tsv = fopen(path, "w");
	if (!tsv) {
		vm_diag_add(&d, "%s: error: cannot write", path);
		goto out;
	}
	fprintf(tsv, "name");
	for (int i = 0; i < nv; i++)
		fprintf(tsv, "\t%s", vy[i].key);
	fprintf(tsv, "\tseed\n");
	vm_registry *reg = vm_registry_new();
	long made = 0;
	for (long c = 0; c < combos && !d.n; c++)
		for (long s = 1; s <= seeds && !d.n; s++) {
			const char *sets[MAXVARY * 16 + 130];
			char *own[MAXVARY * 16 + 130];
			int ns = 0, idx[MAXVARY];
			char name[1024] = "";
			long rem = c;
			for (int i = nv - 1; i >= 0; i--) {
				idx[i] = zip ? (int)c : (int)(rem % vy[i].n);
				if (!zip)
					rem /= vy[i].n;
			}
			/* the fixed overrides first, then the varied ones in the file's order */
			for (int k = 0; set && k < set->nkid && ns < 120; k++) {
				char *fv = vm_node_flow(set->kid[k]);
				char *kv = malloc(strlen(set->kid[k]->key) + strlen(fv) + 2);
				sprintf(kv, "%s=%s", set->kid[k]->key, fv);
				free(fv);
				own[ns] = kv;
				sets[ns++] = kv;
			}
			for (int i = 0; i < nv; i++)
				for (int k = 0; vy[i].kv[idx[i]][k] && ns < MAXVARY * 16 + 120; k++) {
					own[ns] = NULL;
					sets[ns++] = vy[i].kv[idx[i]][k];
				}
			for (int i = 0; i < nv; i++) {
				char cv[128];
				clean(vy[i].disp[idx[i]], cv, sizeof cv);
				snprintf(name + strlen(name), sizeof name - strlen(name), "%s%s=%s",
					 i ? "_" : "", vy[i].label, cv);
			}
			snprintf(name + strlen(name), sizeof name - strlen(name), "_seed=%ld", s);
			char seedset[64];
			snprintf(seedset, sizeof seedset, "seed=%ld", s);
			own[ns] = NULL;
			sets[ns++] = seedset;
			vm_pipeline *pl = vm_pipeline_load(basepath, sets, ns, reg, &d);
			if (pl) {
				/* a state file named relative to the base must still be found */
				vm_node *tn = vm_map_get(pl->root, "tissue");
				vm_node *st = tn ? vm_map_get(tn, "state") : NULL;
				if (st && pl->tissue.from_state) {
					free(st->text);
					st->text = strdup(pl->tissue.state);
				}
				snprintf(path, sizeof path, "%s/runs/%s", dir, name);
				vm_mkdir_p(path);
				snprintf(path, sizeof path, "%s/runs/%s/pipeline.yaml", dir, name);
				if (vm_pipeline_write_resolved(pl, path))
					vm_diag_add(&d, "%s: error: cannot write", path);
				fprintf(tsv, "%s", name);
				for (int i = 0; i < nv; i++)
					fprintf(tsv, "\t%s", vy[i].disp[idx[i]]);
				fprintf(tsv, "\t%ld\n", s);
				made++;
				vm_pipeline_free(pl);
			} else {
				vm_diag_add(&d, "%s: error: run %s is not a valid pipeline (above)", file,
					    name);
			}
			for (int k = 0; k < ns; k++)
				free(own[k]);
		}
	vm_registry_free(reg);
	if (!d.n) { /* the binary that expanded the sweep runs it, unless told otherwise */
		char exe[4096];
		ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
		snprintf(path, sizeof path, "%s/vmflow.path", dir);
		FILE *vf = k > 0 ? fopen(path, "w") : NULL;
		if (vf) {
			exe[k] = 0;
			fprintf(vf, "%s\n", exe);
			fclose(vf);
		}
	}
	if (plots && !d.n) { /* the figures Snakemake draws once the runs are collected */
		snprintf(path, sizeof path, "%s/plots.yaml", dir);
		FILE *pf = fopen(path, "w");
		char *fl = vm_node_flow(plots);
		if (!pf || fprintf(pf, "%s\n", fl) < 0 || fclose(pf))
			vm_diag_add(&d, "%s: error: cannot write", path);
		free(fl);
	}
	if (fclose(tsv))
		vm_diag_add(&d, "%s/sweep.tsv: error: cannot write", dir);
	if (!d.n) {
		printf("%s: %ld runs in %s/runs; run them with:\n  snakemake -s %s --config "
		       "sweep=%s --cores N\n(runs use this vmflow; --config vmflow=PATH for "
		       "another)\n",
		       file, made, dir, "workflow/Snakefile", dir);
		rc = 0;
	}
out:
	vm_diag_print(&d, stderr);
	vm_diag_free(&d);
	vm_node_free(root);
	for (int i = 0; i < nv; i++)
		vary_free(&vy[i]);
	return rc;
}

/* the rows of sweep.tsv: fields split on tabs */
typedef struct table {
	char **cell;
	int rows, cols;
} table;

static int read_tsv(const char *dir, table *t)
{
	char path[4200], line[8192];
	snprintf(path, sizeof path, "%s/sweep.tsv", dir);
	FILE *f = fopen(path, "r");
	if (!f) {
		fprintf(stderr, "%s: error: no sweep here (run vmflow sweep expand first)\n", path);
		return 1;
	}
	memset(t, 0, sizeof *t);
	while (fgets(line, sizeof line, f)) {
		line[strcspn(line, "\n")] = 0;
		int cols = 0;
		char *save = NULL;
		t->cell = realloc(t->cell, (size_t)(t->rows + 1) * 64 * sizeof(char *));
		for (char *tok = strtok_r(line, "\t", &save); tok && cols < 64;
		     tok = strtok_r(NULL, "\t", &save))
			t->cell[t->rows * 64 + cols++] = strdup(tok);
		if (!t->rows)
			t->cols = cols;
		t->rows++;
	}
	fclose(f);
	return 0;
}

static void free_table(table *t)
{
	for (int r = 0; r < t->rows; r++)
		for (int c = 0; c < t->cols; c++)
			free(t->cell[r * 64 + c]);
	free(t->cell);
}

static char *slurp(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fseek(f, 0, SEEK_SET);
	char *b = malloc(n + 1);
	if (b && fread(b, 1, n, f) != (size_t)n) {
		free(b);
		b = NULL;
	}
	if (b)
		b[n] = 0;
	fclose(f);
	return b;
}

static cJSON *summary_of(const char *dir, const char *name)
{
	char path[4400];
	snprintf(path, sizeof path, "%s/runs/%s/summary.json", dir, name);
	char *b = slurp(path);
	cJSON *j = b ? cJSON_Parse(b) : NULL;
	free(b);
	return j;
}

static int cmd_collect(const char *dir)
{
	table t;
	if (read_tsv(dir, &t))
		return 1;
	/* the union of summary keys, in order of first appearance */
	char *keys[512];
	int nk = 0, missing = 0;
	cJSON **js = calloc(t.rows, sizeof(cJSON *));
	for (int r = 1; r < t.rows; r++) {
		js[r] = summary_of(dir, t.cell[r * 64]);
		if (!js[r]) {
			missing++;
			continue;
		}
		for (cJSON *e = js[r]->child; e; e = e->next) {
			int have = 0;
			for (int k = 0; k < nk && !have; k++)
				have = !strcmp(keys[k], e->string);
			if (!have && nk < 512 && strcmp(e->string, "vmflow_summary"))
				keys[nk++] = e->string;
		}
	}
	char path[4200];
	snprintf(path, sizeof path, "%s/results.csv", dir);
	FILE *f = fopen(path, "w");
	if (!f) {
		fprintf(stderr, "%s: error: cannot write\n", path);
		free_table(&t);
		return 1;
	}
	for (int c = 0; c < t.cols; c++)
		fprintf(f, "%s%s", c ? "," : "", t.cell[c]);
	for (int k = 0; k < nk; k++)
		fprintf(f, ",%s", keys[k]);
	fputc('\n', f);
	for (int r = 1; r < t.rows; r++) {
		for (int c = 0; c < t.cols; c++) {
			const char *v = t.cell[r * 64 + c];
			fprintf(f, "%s", c ? "," : "");
			if (strchr(v, ','))
				fprintf(f, "\"%s\"", v);
			else
				fputs(v, f);
		}
		for (int k = 0; k < nk; k++) {
			cJSON *e = js[r] ? cJSON_GetObjectItemCaseSensitive(js[r], keys[k]) : NULL;
			fputc(',', f);
			if (cJSON_IsNumber(e))
				fprintf(f, "%.10g", e->valuedouble);
			else if (cJSON_IsString(e))
				fprintf(f, "%s", e->valuestring);
		}
		fputc('\n', f);
	}
	fclose(f);
	printf("%s: %d runs, %d without a summary yet\n", path, t.rows - 1, missing);
	for (int r = 1; r < t.rows; r++)
		cJSON_Delete(js[r]);
	free(js);
	free_table(&t);
	return 0;
}

/* The command lines of this machine's processes, joined with spaces (one string each):
 * a local run shows up there even when it writes nothing for minutes. */
static char **proc_cmdlines(int *n)
{
	char **out = NULL;
	*n = 0;
	DIR *dp = opendir("/proc");
	struct dirent *e;
	while (dp && (e = readdir(dp))) {
		if (e->d_name[0] < '0' || e->d_name[0] > '9')
			continue;
		char path[300], buf[8192];
		snprintf(path, sizeof path, "/proc/%s/cmdline", e->d_name);
		FILE *f = fopen(path, "rb");
		if (!f)
			continue;
		size_t k = fread(buf, 1, sizeof buf - 1, f);
		fclose(f);
		for (size_t i = 0; i < k; i++)
			if (!buf[i])
				buf[i] = ' ';
		buf[k] = 0;
		if (!strstr(buf, "vmflow"))
			continue;
		char **g = realloc(out, (*n + 1) * sizeof(char *));
		if (!g)
			break;
		out = g;
		out[(*n)++] = strdup(buf);
	}
	if (dp)
		closedir(dp);
	return out;
}

static int cmd_status(const char *dir, int cores)
{
	table t;
	if (read_tsv(dir, &t))
		return 1;
	int nproc;
	char **procs = proc_cmdlines(&nproc);
	int done = 0, failed = 0, running = 0, pending = 0;
	double wall = 0;
	time_t now = time(NULL);
	for (int r = 1; r < t.rows; r++) {
		cJSON *j = summary_of(dir, t.cell[r * 64]);
		char path[4400];
		struct stat st;
		if (j) {
			cJSON *s = cJSON_GetObjectItemCaseSensitive(j, "status");
			cJSON *w = cJSON_GetObjectItemCaseSensitive(j, "wall_seconds");
			if (cJSON_IsString(s) && !strcmp(s->valuestring, "finished")) {
				done++;
				wall += cJSON_IsNumber(w) ? w->valuedouble : 0;
			} else {
				failed++;
			}
			cJSON_Delete(j);
			continue;
		}
		/* running: a vmflow process on this machine works on the folder, or (on a
		 * cluster) the folder's log was written to in the last two minutes */
		snprintf(path, sizeof path, "%s/runs/%s/log.csv", dir, t.cell[r * 64]);
		int live = !stat(path, &st) && now - st.st_mtime < 120;
		char dirarg[300], filearg[300]; /* "-o .../runs/NAME" or ".../runs/NAME/..." */
		snprintf(dirarg, sizeof dirarg, "/runs/%s ", t.cell[r * 64]);
		snprintf(filearg, sizeof filearg, "/runs/%s/", t.cell[r * 64]);
		for (int k = 0; k < nproc && !live; k++)
			live = strstr(procs[k], dirarg) || strstr(procs[k], filearg);
		snprintf(path, sizeof path, "%s/runs/%s/checkpoint", dir, t.cell[r * 64]);
		if (live)
			running++;
		else if (!stat(path, &st))
			failed++; /* stopped with a checkpoint: will resume */
		else
			pending++;
	}
	int total = t.rows - 1;
	printf("%s: %d runs: %d done, %d running, %d failed or stopped, %d pending\n", dir, total,
	       done, running, failed, pending);
	if (done) {
		double left = wall / done * (pending + failed + 0.5 * running) / (cores > 0 ? cores : 1);
		int s = (int)left;
		printf("mean wall time per run %.0f s; about %d:%02d:%02d left on %d core%s\n",
		       wall / done, s / 3600, s / 60 % 60, s % 60, cores, cores == 1 ? "" : "s");
	}
	for (int k = 0; k < nproc; k++)
		free(procs[k]);
	free(procs);
	free_table(&t);
	return 0;
}

int vm_cli_sweep(int argc, char **argv)
{
	if (argc < 4) {
		sweep_usage();
		return 2;
	}
	const char *what = argv[2];
	if (!strcmp(what, "expand")) {
		const char *file = NULL, *out = NULL;
		for (int i = 3; i < argc; i++) {
			if (!strcmp(argv[i], "-o") && i + 1 < argc)
				out = argv[++i];
			else if (!file)
				file = argv[i];
		}
		if (!file || !out) {
			sweep_usage();
			return 2;
		}
		return cmd_expand(file, out);
	}
	if (!strcmp(what, "collect"))
		return cmd_collect(argv[3]);
	if (!strcmp(what, "status")) {
		int cores = 1;
		for (int i = 4; i + 1 < argc; i++)
			if (!strcmp(argv[i], "--cores"))
				cores = atoi(argv[i + 1]);
		return cmd_status(argv[3], cores);
	}
	sweep_usage();
	return 2;
}
