/* vmflow sweep: parameter sweeps expanded into one resolved pipeline per run, run by an
 * existing workflow engine (workflow/Snakefile: Snakemake, locally or on SLURM), and
 * collected into one tidy CSV.
 *
 *   vmflow sweep expand SWEEP.yaml -o DIR [--max-runs N] [--set KEY=VALUE]...
 *                                           DIR/runs/NAME/pipeline.yaml, DIR/sweep.tsv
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
 *
 * The plan (names, values, the cap, collisions) is sweep_plan.c's; this file checks every
 * run's pipeline, then writes the folder, and reads it back for collect and status. It
 * writes only inside DIR, and never through a symbolic link there.
 */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <time.h>
#include <unistd.h>

#include "sweep.h"

static const char sweep_usage_text[] =
	"usage: vmflow sweep expand SWEEP.yaml -o DIR [--max-runs N] [--set KEY=VALUE]...\n"
	"       vmflow sweep collect DIR\n"
	"       vmflow sweep status DIR [--cores N]\n";

static void sweep_usage(void)
{
	fputs(sweep_usage_text, stderr);
}

static void sweep_help(void)
{
	fputs(sweep_usage_text, stdout);
	fputs("\n"
	      "expand    write one resolved pipeline per run (DIR/runs/NAME/pipeline.yaml) and\n"
	      "          DIR/sweep.tsv; every run is validated first, nothing is written if any\n"
	      "          is not. Run them with Snakemake:\n"
	      "            snakemake -s workflow/Snakefile --config sweep=DIR --cores N\n"
	      "  -o DIR            the sweep folder\n"
	      "  --max-runs N      allow more than 100000 runs (up to 1e9)\n"
	      "  --set KEY=VALUE   applied to every run after all the sweep file says (VALUE is\n"
	      "                    YAML), over what its cases set, e.g.\n"
	      "                    --set 'integrator={plugin: euler, dt: 0.01}'; a key a\n"
	      "                    `key:` entry varies, or the seed the sweep gives, is refused\n"
	      "collect   DIR/results.csv: one row per run, a column per varied key and summary value\n"
	      "status    done / running / stopped / pending / failed, and the time left on N cores\n"
	      "\n"
	      "The sweep file's format and what a sweep promises: docs/sweeps.md.\n",
	      stdout);
}

/* A path inside the sweep folder that vmflow is about to write: absent, or a file or
 * folder of its own, never a symbolic link (that could point anywhere). */
static int not_a_link(const char *path, vm_diag *d)
{
	struct stat st;
	if (lstat(path, &st) || !S_ISLNK(st.st_mode))
		return 0;
	vm_diag_add(d, "%s: error: is a symbolic link; vmflow writes nothing through links in "
		    "a sweep folder", path);
	return 1;
}

static FILE *create(const char *path, vm_diag *d)
{
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
	FILE *f = fd < 0 ? NULL : fdopen(fd, "w");
	if (!f) {
		if (errno == ELOOP)
			not_a_link(path, d);
		else
			vm_diag_add(d, "%s: error: cannot write: %s", path, strerror(errno));
		if (fd >= 0)
			close(fd);
	}
	return f;
}

/* text as one word for a POSIX shell, for the command line printed */
static void put_shell_word(FILE *f, const char *s)
{
	if (*s && !s[strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
			    "._+=-/,:@%")]) {
		fputs(s, f);
		return;
	}
	fputc('\'', f);
	for (; *s; s++)
		fputs(*s == '\'' ? "'\\''" : (char[]){*s, 0}, f);
	fputc('\'', f);
}

/* The Snakefile that runs a sweep, as an absolute path, found the way the binary finds
 * its plugins: beside it when installed (BINDIR/../share/vmflow/workflow), in the source
 * tree of a build tree's binary, else where it was to be installed. */
static void snakefile(char *out, int len)
{
	char exe[4096], cand[3][4200];
	ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
	exe[k > 0 ? k : 0] = 0;
	char *slash = strrchr(exe, '/');
	if (slash)
		*slash = 0;
	snprintf(cand[0], sizeof cand[0], "%s/../share/vmflow/workflow/Snakefile", exe);
	snprintf(cand[1], sizeof cand[1], "%s/Snakefile", VMFLOW_SOURCE_WORKFLOW);
	snprintf(cand[2], sizeof cand[2], "%s/Snakefile", VMFLOW_INSTALL_WORKFLOW);
	for (int i = 0; i < 3; i++) {
		char *abs = realpath(cand[i], NULL);
		if (abs) {
			snprintf(out, len, "%s", abs);
			free(abs);
			return;
		}
	}
	snprintf(out, len, "%s", cand[2]);
}

/* Add rd's messages to d, each once: a broken base fails every run alike. */
static void add_new(vm_diag *d, const vm_diag *rd)
{
	for (int i = 0; i < rd->n; i++) {
		int seen = 0;
		for (int j = 0; j < d->n && !seen; j++)
			seen = !strcmp(d->msg[j], rd->msg[i]);
		if (!seen)
			vm_diag_add(d, "%s", rd->msg[i]);
	}
}

/* The command line's --set overrides: applied to every run after all the sweep file
 * says (an integrator for the whole study, say, over the ones its cases name). */
typedef struct cli_sets {
	const char **v;
	int n;
} cli_sets;

/* Run r's pipeline: the base with r's overrides, validated; its state file, named
 * relative to the base, made absolute so that the run finds it from its own folder. */
static vm_pipeline *load_run(const vm_sweep *sw, long r, const char **sets,
			     const cli_sets *cli, vm_registry *reg, vm_diag *d)
{
	char seedbuf[32];
	int ns = vm_sweep_sets(sw, r, sets, seedbuf);
	for (int i = 0; i < cli->n; i++)
		sets[ns++] = cli->v[i];
	vm_pipeline *pl = vm_pipeline_load(sw->base, sets, ns, reg, d);
	vm_node *tn = pl ? vm_map_get(pl->root, "tissue") : NULL;
	vm_node *st = tn ? vm_map_get(tn, "state") : NULL;
	if (st && pl->tissue.from_state) {
		free(st->text);
		st->text = strdup(pl->tissue.state);
	}
	return pl;
}

#define MAX_BAD 100 /* runs checked after this many invalid ones would say nothing new */
/* sweep.tsv and summary.json are read whole, up to 1 GiB: a sweep of a million runs writes
 * some 100 MB of sweep.tsv, a summary a few kB, so only a file vmflow did not write is
 * refused for its size (never waited on or read without end, as a device would be) */
#define TEXT_MAX ((size_t)1 << 30)

/* 1 if DIR/runs/NAME/pipeline.yaml exists and is not the text pl resolves to: that folder
 * holds a run expanded with other settings (whose checkpoint Snakemake would resume) */
static int stale_run(const char *dir, const char *name, const vm_pipeline *pl)
{
	char path[4400], *now = NULL;
	size_t nnow = 0, nold = 0;
	snprintf(path, sizeof path, "%s/runs/%s/pipeline.yaml", dir, name);
	struct stat st;
	if (lstat(path, &st))
		return 0;
	char err[256];
	char *old = vm_read_input(path, VM_YAML_MAX_BYTES, &nold, err, sizeof err);
	FILE *m = open_memstream(&now, &nnow);
	if (m) {
		vm_pipeline_emit_resolved(pl, m);
		fclose(m);
	}
	int stale = !old || !now || nold != nnow || memcmp(old, now, nnow);
	free(old);
	free(now);
	return stale;
}

static int check_runs(const vm_sweep *sw, const char **sets, const cli_sets *cli,
		      vm_registry *reg, const char *dir, vm_diag *d)
{
	long bad = 0, first = -1, r, stale = 0;
	char names[600] = "";
	for (r = 0; r < sw->nruns && bad < MAX_BAD; r++) {
		vm_diag rd = {0};
		vm_pipeline *pl = load_run(sw, r, sets, cli, reg, &rd);
		if (!pl) {
			add_new(d, &rd);
			first = bad++ ? first : r;
		} else if (stale_run(dir, sw->name[r], pl) && stale++ < 3) {
			size_t at = strlen(names);
			snprintf(names + at, sizeof names - at, "%s%s", at ? ", " : "", sw->name[r]);
		}
		vm_pipeline_free(pl);
		vm_diag_free(&rd);
	}
	if (stale && !bad) {
		vm_diag_add(d, "%s: error: %s/runs holds %ld run%s expanded with other settings (%s%s: "
			    "its pipeline.yaml differs from what %s gives now); Snakemake would "
			    "resume %s checkpoints and report %s results under the new settings: "
			    "expand into a new folder, or remove %s/runs first (nothing was "
			    "written)", dir, dir, stale, stale == 1 ? "" : "s", names,
			    stale > 3 ? ", ..." : "", sw->file, stale == 1 ? "its" : "their",
			    stale == 1 ? "its" : "their", dir);
		return 1;
	}
	if (bad) {
		char *desc = vm_sweep_describe(sw, first);
		vm_diag_add(d, "%s: error: %s%ld of %ld runs %s not valid pipelines (above), the "
			    "first: run %ld %s; nothing was written", sw->file,
			    r < sw->nruns ? "at least " : "", bad, sw->nruns, bad > 1 ? "are" : "is",
			    first + 1, desc ? desc : "");
		free(desc);
	}
	return bad > 0;
}

static void write_row(FILE *tsv, const vm_sweep *sw, long r, long seed, int seedcol)
{
	const char *f[VM_SWEEP_MAXVARY + 2];
	char num[32];
	int idx[VM_SWEEP_MAXVARY], n = 0;
	long s;
	vm_sweep_run(sw, r, idx, &s);
	snprintf(num, sizeof num, "%ld", seed); /* the run's own, from its resolved pipeline */
	f[n++] = sw->name[r];
	for (int i = 0; i < sw->nvary; i++)
		f[n++] = i == seedcol ? num : sw->vary[i].text[idx[i]];
	if (seedcol < 0)
		f[n++] = num;
	vm_table_row(tsv, f, n, '\t');
}

static int write_header(FILE *tsv, const vm_sweep *sw)
{
	const char *f[VM_SWEEP_MAXVARY + 2];
	int n = 0, seedcol = -1;
	f[n++] = "name";
	for (int i = 0; i < sw->nvary; i++) {
		if (sw->vary[i].key && !strcmp(sw->vary[i].key, "seed"))
			seedcol = i; /* the varied seed is the seed column */
		f[n++] = sw->vary[i].column;
	}
	if (seedcol < 0)
		f[n++] = "seed";
	vm_table_row(tsv, f, n, '\t');
	return seedcol;
}

/* some case of the sweep sets the seed */
static int case_seeds(const vm_sweep *sw)
{
	for (int j = 0; j < sw->nvary; j++)
		for (int v = 0; !sw->vary[j].key && v < sw->vary[j].n; v++)
			for (int q = 0; sw->vary[j].kv[v][q]; q++)
				if (!strncmp(sw->vary[j].kv[v][q], "seed=", 5))
					return 1;
	return 0;
}

/* A --set of a key the sweep varies (or above or below one), or of the seed when the
 * sweep gives its runs their seeds, would give every value the same run under different
 * names. (Keys that cases set are overridden: that is what --set is for.) */
static int cli_sets_vary(const vm_sweep *sw, const cli_sets *cli, vm_diag *d)
{
	int bad = 0;
	for (int i = 0; i < cli->n; i++) {
		size_t k = strcspn(cli->v[i], "=");
		if (k == 4 && !strncmp(cli->v[i], "seed", 4) && (sw->seeds > 1 || case_seeds(sw))) {
			vm_diag_add(d, "vmflow sweep expand: error: --set seed: %s gives its runs "
				    "their seeds (%s); a --set of it would make those runs one",
				    sw->file, sw->seeds > 1 ? "seeds:" : "its cases");
			bad = 1;
			continue;
		}
		for (int j = 0; j < sw->nvary; j++) {
			const char *key = sw->vary[j].key;
			size_t n = key ? strlen(key) : 0;
			size_t m = k < n ? k : n;
			if (!key || strncmp(key, cli->v[i], m) || (m < n && key[m] != '.') ||
			    (m < k && cli->v[i][m] != '.'))
				continue;
			vm_diag_add(d, "vmflow sweep expand: error: --set %.*s: the sweep varies "
				    "'%s' (%s, vary[%d]); a --set of it would make those runs one",
				    (int)k, cli->v[i], key, sw->file, j);
			bad = 1;
		}
	}
	return bad;
}

static int cmd_expand(const char *file, const char *dir, long max_runs, const cli_sets *cli)
{
	vm_diag d = {0};
	int rc = 1;
	vm_registry *reg = NULL;
	const char **sets = NULL;
	FILE *tsv = NULL;
	long made = 0;
	char path[4400];
	vm_sweep *sw = vm_sweep_plan(file, NULL, max_runs, &d);
	if (!sw)
		goto out;
	if (strlen(dir) > 3800) {
		vm_diag_add(&d, "%s: error: the sweep folder's path is too long", dir);
		goto out;
	}
	FILE *bf = fopen(sw->base, "r"); /* one message, not one per run */
	if (!bf) {
		char w[512];
		vm_node_where(vm_map_get(sw->root, "base"), w, sizeof w);
		vm_diag_add(&d, "%s: error: base: cannot open %s: %s", w, sw->base, strerror(errno));
		goto out;
	}
	fclose(bf);
	if (cli_sets_vary(sw, cli, &d))
		goto out;
	sets = calloc(sw->maxsets + cli->n, sizeof *sets);
	reg = vm_registry_new();
	if (!sets || !reg || check_runs(sw, sets, cli, reg, dir, &d))
		goto out;
	snprintf(path, sizeof path, "%s/runs", dir);
	if (not_a_link(path, &d))
		goto out;
	if (vm_mkdir_p(path)) {
		vm_diag_add(&d, "%s: error: cannot create: %s", path, strerror(errno));
		goto out;
	}
	snprintf(path, sizeof path, "%s/sweep.tsv", dir);
	if (!(tsv = create(path, &d)))
		goto out;
	int seedcol = write_header(tsv, sw);
	for (long r = 0; r < sw->nruns && !d.n; r++) {
		vm_pipeline *pl = load_run(sw, r, sets, cli, reg, &d);
		snprintf(path, sizeof path, "%s/runs/%s", dir, sw->name[r]);
		if (pl && !not_a_link(path, &d) && mkdir(path, 0777) && errno != EEXIST)
			vm_diag_add(&d, "%s: error: cannot create: %s", path, strerror(errno));
		snprintf(path, sizeof path, "%s/runs/%s/pipeline.yaml", dir, sw->name[r]);
		if (pl && !d.n && !not_a_link(path, &d) && vm_pipeline_write_resolved(pl, path))
			vm_diag_add(&d, "%s: error: cannot write", path);
		if (pl && !d.n) {
			write_row(tsv, sw, r, pl->seed, seedcol);
			made++;
		}
		vm_pipeline_free(pl);
	}
	if (!d.n) { /* the binary that expanded the sweep runs it, unless told otherwise */
		char exe[4096];
		ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
		snprintf(path, sizeof path, "%s/vmflow.path", dir);
		FILE *vf = k > 0 ? create(path, &d) : NULL;
		if (vf) {
			exe[k] = 0;
			int bad = fprintf(vf, "%s\n", exe) < 0;
			if (fclose(vf) || bad)
				vm_diag_add(&d, "%s: error: cannot write", path);
		}
	}
	if (sw->plots && !d.n) { /* the figures Snakemake draws once the runs are collected */
		snprintf(path, sizeof path, "%s/plots.yaml", dir);
		FILE *pf = create(path, &d);
		char *fl = vm_node_flow(sw->plots);
		int bad = pf && (!fl || fprintf(pf, "%s\n", fl) < 0);
		if (pf && (fclose(pf) || bad))
			vm_diag_add(&d, "%s: error: cannot write", path);
		free(fl);
	}
	if (fclose(tsv))
		vm_diag_add(&d, "%s/sweep.tsv: error: cannot write", dir);
	if (!d.n) {
		char snake[4200];
		snakefile(snake, sizeof snake);
		printf("%s: %ld runs in %s/runs; run them with:\n  snakemake -s ", file, made, dir);
		put_shell_word(stdout, snake);
		printf(" --config sweep=");
		put_shell_word(stdout, dir);
		printf(" --cores N\n(runs use this vmflow; --config vmflow=PATH for another)\n");
		rc = 0;
	}
out:
	vm_diag_print(&d, stderr);
	vm_diag_free(&d);
	vm_registry_free(reg);
	free(sets);
	vm_sweep_free(sw);
	return rc;
}

/* DIR/sweep.tsv, checked: a header starting with name, then one row per run, each named
 * as the expander names folders (a hand-edited row cannot lead outside DIR/runs) */
static int read_sweep(const char *dir, vm_table *t)
{
	char path[4200], err[256];
	size_t len;
	snprintf(path, sizeof path, "%s/sweep.tsv", dir);
	struct stat st;
	if (stat(path, &st) && errno == ENOENT) {
		fprintf(stderr, "%s: error: no sweep here (run vmflow sweep expand first)\n", path);
		return 1;
	}
	char *text = vm_read_input(path, TEXT_MAX, &len, err, sizeof err);
	if (!text) {
		fprintf(stderr, "%s: error: %s\n", path, err);
		return 1;
	}
	int rc = vm_table_parse(text, len, '\t', t, err, sizeof err);
	free(text);
	if (rc) {
		fprintf(stderr, "%s: error: %s\n", path, err);
		return 1;
	}
	if (!t->rows || strcmp(t->cell[0], "name")) {
		fprintf(stderr, "%s: error: line 1: expected a header starting with 'name'\n", path);
		vm_table_free(t);
		return 1;
	}
	for (int r = 1; r < t->rows; r++)
		if (!vm_sweep_name_ok(t->cell[r * t->cols])) {
			fprintf(stderr, "%s: error: row %d: '%s' is not a run folder's name (letters, "
				"digits and ._+=-, not starting with '.' or '-')\n", path, r,
				t->cell[r * t->cols]);
			vm_table_free(t);
			return 1;
		}
	return 0;
}

/* A run's summary: NULL if it has none yet; a summary that is there but not a regular
 * file or not a JSON object sets *bad (after saying so) and is NULL too. */
static cJSON *summary_of(const char *dir, const char *name, int *bad)
{
	char path[4400];
	snprintf(path, sizeof path, "%s/runs/%s/summary.json", dir, name);
	struct stat st;
	if (stat(path, &st) && errno == ENOENT)
		return NULL;
	char err[256];
	size_t len;
	char *b = vm_read_input(path, TEXT_MAX, &len, err, sizeof err);
	cJSON *j = b ? cJSON_Parse(b) : NULL;
	free(b);
	if (!cJSON_IsObject(j)) {
		fprintf(stderr, "%s: error: %s; vmflow writes a JSON object there\n", path,
			!b ? err : j ? "not a JSON object" : "not valid JSON");
		cJSON_Delete(j);
		*bad = 1;
		return NULL;
	}
	return j;
}

/* ---- a set of strings, each mapped to its index (collect's columns) ---- */
typedef struct strmap {
	const char **key;
	int *val;
	size_t cap, n;
} strmap;

static size_t strmap_slot(const strmap *m, const char *k)
{
	size_t i = vm_hash64(k, strlen(k), VM_HASH64_INIT) & (m->cap - 1);
	while (m->key[i] && strcmp(m->key[i], k))
		i = (i + 1) & (m->cap - 1);
	return i;
}

static int strmap_get(const strmap *m, const char *k)
{
	if (!m->cap)
		return -1;
	size_t i = strmap_slot(m, k);
	return m->key[i] ? m->val[i] : -1;
}

/* k (not copied: it must outlive the map) -> v; -1 out of memory */
static int strmap_put(strmap *m, const char *k, int v)
{
	if (2 * (m->n + 1) > m->cap) {
		strmap g = {calloc(m->cap ? 2 * m->cap : 64, sizeof(char *)), NULL,
			    m->cap ? 2 * m->cap : 64, 0};
		g.val = malloc(g.cap * sizeof(int));
		if (!g.key || !g.val) {
			free(g.key);
			free(g.val);
			return -1;
		}
		for (size_t i = 0; i < m->cap; i++)
			if (m->key[i]) {
				size_t j = strmap_slot(&g, m->key[i]);
				g.key[j] = m->key[i];
				g.val[j] = m->val[i];
				g.n++;
			}
		free(m->key);
		free(m->val);
		*m = g;
	}
	size_t i = strmap_slot(m, k);
	if (!m->key[i])
		m->n++;
	m->key[i] = k;
	m->val[i] = v;
	return 0;
}

static void strmap_free(strmap *m)
{
	free(m->key);
	free(m->val);
}

/* a summary value as a CSV field: numbers as the shortest text that reads back as them */
static char *summary_text(const cJSON *e)
{
	char num[64];
	if (cJSON_IsNumber(e)) {
		vm_sweep_fmt_num(num, sizeof num, e->valuedouble, 0);
		return strdup(num);
	}
	if (cJSON_IsString(e))
		return strdup(e->valuestring);
	if (cJSON_IsBool(e))
		return strdup(cJSON_IsTrue(e) ? "true" : "false");
	if (!e || cJSON_IsNull(e))
		return strdup("");
	return cJSON_PrintUnformatted(e);
}

static int column_of(const vm_table *t, const char *name)
{
	for (int c = 0; c < t->cols; c++)
		if (!strcmp(t->cell[c], name))
			return c;
	return -1;
}

/* results.csv: sweep.tsv's columns, then the union of the summaries' keys in order of
 * first appearance, one column per name: the summary's seed is sweep.tsv's (a run whose
 * summary says otherwise did not run what the sweep says: an error); another summary key
 * that is a sweep.tsv column too is written as summary.KEY. */
static int cmd_collect(const char *dir)
{
	vm_table t;
	if (read_sweep(dir, &t))
		return 1;
	int nk = 0, kcap = 0, missing = 0, nerr = 0, seedcol = column_of(&t, "seed");
	const char **keys = NULL;
	char **head = NULL;
	strmap kmap = {0}, hmap = {0}; /* key -> its index in keys; header name -> column */
	cJSON **js = calloc(t.rows, sizeof(cJSON *));
	for (int r = 1; js && r < t.rows; r++) {
		const char *name = t.cell[r * t.cols];
		int bad = 0;
		if (!(js[r] = summary_of(dir, name, &bad))) {
			nerr += bad;
			missing += !bad;
			continue;
		}
		/* the seed is checked whatever its type: a string or a missing seed is no
		 * evidence the run used sweep.tsv's */
		const cJSON *s = cJSON_GetObjectItemCaseSensitive(js[r], "seed");
		if (seedcol >= 0 && (!cJSON_IsNumber(s) ||
				     strtod(t.cell[r * t.cols + seedcol], NULL) != s->valuedouble)) {
			char *txt = s ? cJSON_PrintUnformatted(s) : NULL;
			fprintf(stderr, "%s/runs/%s/summary.json: error: seed %s, but sweep.tsv "
				"lists seed %s for this run: it did not run what the sweep says\n",
				dir, name, txt ? txt : "missing", t.cell[r * t.cols + seedcol]);
			free(txt);
			nerr++;
		}
		for (cJSON *e = js[r]->child; e; e = e->next) {
			int have = !e->string || !strcmp(e->string, "vmflow_summary") ||
				   (seedcol >= 0 && !strcmp(e->string, "seed")) ||
				   strmap_get(&kmap, e->string) >= 0;
			if (have)
				continue;
			const char **g = keys;
			if (nk == kcap && (g = realloc(keys, (2 * (size_t)kcap + 64) * sizeof *keys)))
				kcap = 2 * kcap + 64;
			if (g && !strmap_put(&kmap, e->string, nk)) {
				keys = g;
				keys[nk++] = e->string;
			} else {
				keys = g ? g : keys;
				fprintf(stderr, "%s: error: out of memory\n", dir);
				nerr++;
				break;
			}
		}
	}
	char path[4200], tmp[4300];
	snprintf(path, sizeof path, "%s/results.csv", dir);
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	vm_diag d = {0};
	FILE *f = nerr || !js ? NULL : create(tmp, &d);
	head = calloc(t.cols + nk + 1, sizeof(char *));
	if (f && head) {
		for (int c = 0; c < t.cols; c++) {
			head[c] = strdup(t.cell[c]);
			if (head[c] && strmap_get(&hmap, head[c]) < 0)
				strmap_put(&hmap, head[c], c);
		}
		for (int k = 0; k < nk; k++) {
			char *h = strdup(keys[k]);
			while (h && strmap_get(&hmap, h) >= 0) { /* taken: summary.KEY (summary.summary.KEY ..) */
				char *g = malloc(strlen(h) + 9);
				if (g)
					sprintf(g, "summary.%s", h);
				free(h);
				h = g;
			}
			head[t.cols + k] = h;
			if (h)
				strmap_put(&hmap, h, t.cols + k);
		}
		vm_table_row(f, (const char *const *)head, t.cols + nk, ',');
		char **row = calloc(t.cols + nk + 1, sizeof(char *));
		for (int r = 1; row && r < t.rows; r++) {
			for (int c = 0; c < t.cols; c++)
				row[c] = t.cell[r * t.cols + c];
			for (int k = 0; k < nk; k++)
				row[t.cols + k] = NULL;
			/* one pass over the summary (the first of a key written twice counts) */
			for (cJSON *e = js[r] ? js[r]->child : NULL; e; e = e->next) {
				int k = e->string ? strmap_get(&kmap, e->string) : -1;
				if (k >= 0 && !row[t.cols + k])
					row[t.cols + k] = summary_text(e);
			}
			for (int k = 0; k < nk; k++)
				if (!row[t.cols + k])
					row[t.cols + k] = summary_text(NULL);
			vm_table_row(f, (const char *const *)row, t.cols + nk, ',');
			for (int k = 0; k < nk; k++)
				free(row[t.cols + k]);
		}
		free(row);
		int bad = ferror(f);
		if (fclose(f) || bad || rename(tmp, path)) {
			fprintf(stderr, "%s: error: cannot write\n", path);
			nerr++;
		}
	} else if (f) {
		fclose(f);
	}
	if (d.n || (!f && !nerr)) {
		vm_diag_print(&d, stderr);
		nerr++;
	}
	vm_diag_free(&d);
	if (!nerr)
		printf("%s: %d runs, %d without a summary yet\n", path, t.rows - 1, missing);
	for (int c = 0; head && c < t.cols + nk; c++)
		free(head[c]);
	free(head);
	for (int r = 1; js && r < t.rows; r++)
		cJSON_Delete(js[r]);
	free(js);
	free(keys);
	strmap_free(&kmap);
	strmap_free(&hmap);
	vm_table_free(&t);
	return nerr ? 1 : 0;
}

/* The flock locks held on this machine (/proc/locks), as "MAJ:MIN:INODE" of each locked
 * file: a run holds its folder's .vmflow.lock for its life. Read, never taken: a probe
 * that took the lock, even for an instant, could make a run starting then fail. */
static char **held_locks(int *n)
{
	char **out = NULL, line[512];
	*n = 0;
	FILE *f = fopen("/proc/locks", "r");
	while (f && fgets(line, sizeof line, f)) {
		char kind[32], id[128];
		long pid;
		/* "1: FLOCK  ADVISORY  WRITE 1234 08:01:123456 0 EOF" ("->" for a waiter) */
		if (sscanf(line, "%*s %31s %*s %*s %ld %127s", kind, &pid, id) != 3 ||
		    strcmp(kind, "FLOCK"))
			continue;
		char **g = realloc(out, (*n + 1) * sizeof(char *));
		if (!g)
			break;
		out = g;
		out[(*n)++] = strdup(id);
	}
	if (f)
		fclose(f);
	return out;
}

/* a vmflow process works on the run folder now: its lock file is locked (the lock file
 * of this very folder, by device and inode: another sweep's run of the same name is not
 * this one) */
static int folder_locked(const char *path, char **locks, int nlocks)
{
	struct stat st;
	if (stat(path, &st))
		return 0;
	char id[128];
	snprintf(id, sizeof id, "%02x:%02x:%lu", major(st.st_dev), minor(st.st_dev),
		 (unsigned long)st.st_ino);
	for (int k = 0; k < nlocks; k++)
		if (locks[k] && !strcmp(locks[k], id))
			return 1;
	return 0;
}

/* A finished run's wall time: its summary's wall_seconds, which counts every invocation
 * of a resumed run, except where its build counted the last invocation only (builds
 * before wall_seconds added up over resumes: the campaign's "before" sweeps); its summary
 * then holds less than the invocations' own figures in log.csv, whose wall_seconds column
 * starts again at each invocation, and the sum of each invocation's last row is taken
 * instead: a lower bound (an invocation's time after its last row is in no file), *low
 * set. < 0 if neither says. */
static double run_wall(const char *dir, const char *run, const cJSON *w, int *low)
{
	double sw = cJSON_IsNumber(w) && isfinite(w->valuedouble) ? w->valuedouble : -1;
	char path[4400], err[256];
	size_t len;
	*low = 0;
	snprintf(path, sizeof path, "%s/runs/%s/log.csv", dir, run);
	struct stat st;
	if (stat(path, &st))
		return sw;
	char *text = vm_read_input(path, TEXT_MAX, &len, err, sizeof err);
	vm_table t;
	int rc = text ? vm_table_parse(text, len, ',', &t, err, sizeof err) : 1;
	free(text);
	if (rc)
		return sw;
	int col = -1;
	for (int c = 0; c < t.cols && t.rows; c++)
		if (!strcmp(t.cell[c], "wall_seconds"))
			col = c;
	double sum = 0, prev = -1;
	int inv = 0;
	for (int r = 1; col >= 0 && r < t.rows; r++) {
		char *e;
		double v = strtod(t.cell[r * t.cols + col], &e);
		if (e == t.cell[r * t.cols + col] || !isfinite(v))
			continue;
		if (prev >= 0 && v < prev) { /* a resume: the column starts again */
			sum += prev;
			inv++;
		}
		prev = v;
	}
	vm_table_free(&t);
	if (prev >= 0) {
		sum += prev;
		inv++;
	}
	if (inv > 1 && sw < sum) {
		*low = 1;
		return sum;
	}
	return sw;
}

static int cmd_status(const char *dir, int cores)
{
	vm_table t;
	if (read_sweep(dir, &t))
		return 1;
	int nlocks;
	char **locks = held_locks(&nlocks);
	int done = 0, failed = 0, stopped = 0, running = 0, pending = 0, unread = 0;
	int timed = 0, lows = 0; /* finished runs with a wall time; of them, lower bounds */
	double wall = 0, cells0 = -1, cells1 = -1; /* the sizes of the timed runs (two kept) */
	time_t now = time(NULL);
	for (int r = 1; r < t.rows; r++) {
		int bad = 0;
		cJSON *j = summary_of(dir, t.cell[r * t.cols], &bad);
		char path[4400];
		struct stat st;
		if (bad) { /* named above; not a run's own error, nor its result */
			unread++;
			continue;
		}
		if (j) {
			cJSON *s = cJSON_GetObjectItemCaseSensitive(j, "status");
			cJSON *w = cJSON_GetObjectItemCaseSensitive(j, "wall_seconds");
			int fin = cJSON_IsString(s) && !strcmp(s->valuestring, "finished");
			/* interrupted (a signal, Ctrl-C; out of memory, a disk full) or stopped
			 * (--max-steps): its checkpoint resumes it; "failed" is an error of the
			 * run's own, which a rerun repeats (the Snakefile keeps it as the run's
			 * result) */
			int intr = cJSON_IsString(s) && (!strcmp(s->valuestring, "interrupted") ||
							 !strcmp(s->valuestring, "stopped"));
			if (fin) {
				int low;
				double ws = run_wall(dir, t.cell[r * t.cols], w, &low);
				done++;
				if (ws >= 0) {
					cJSON *c = cJSON_GetObjectItemCaseSensitive(j, "cells");
					double nc = cJSON_IsNumber(c) ? c->valuedouble : -1;
					if (nc >= 0 && cells0 < 0)
						cells0 = nc;
					else if (nc >= 0 && nc != cells0 && cells1 < 0)
						cells1 = nc;
					wall += ws;
					timed++;
					lows += low;
				}
			}
			cJSON_Delete(j);
			if (fin)
				continue;
			if (!intr) {
				failed++;
				continue;
			}
		}
		/* running: a vmflow process on this machine holds the folder's lock, or (on a
		 * cluster) the folder's log was written to in the last two minutes */
		snprintf(path, sizeof path, "%s/runs/%s/log.csv", dir, t.cell[r * t.cols]);
		int live = !stat(path, &st) && now - st.st_mtime < 120;
		snprintf(path, sizeof path, "%s/runs/%s/.vmflow.lock", dir, t.cell[r * t.cols]);
		live = live || folder_locked(path, locks, nlocks);
		snprintf(path, sizeof path, "%s/runs/%s/checkpoint", dir, t.cell[r * t.cols]);
		if (live)
			running++;
		else if (!stat(path, &st))
			stopped++; /* stopped with a checkpoint: will resume */
		else
			pending++;
	}
	int total = t.rows - 1;
	printf("%s: %d runs: %d done, %d running, %d stopped (to resume), %d pending, %d failed "
	       "(ended in an error of their own: not run again)", dir, total, done, running,
	       stopped, pending, failed);
	if (unread)
		printf(", %d whose summary.json cannot be read (named above)", unread);
	putchar('\n');
	if (timed && cells1 >= 0 && pending + stopped + running > 0) {
		/* a mean over tissues of other sizes is no run's cost: no time left from it */
		printf("mean wall time per run %s%.0f s, over tissues of other sizes (%.0f and %.0f "
		       "cells among them): no time left from it\n", lows ? "at least " : "",
		       wall / timed, cells0, cells1);
	} else if (timed) {
		double left = wall / timed * (pending + stopped + 0.5 * running) / (cores > 0 ? cores : 1);
		int s = (int)left;
		printf("mean wall time per run %s%.0f s; about %d:%02d:%02d left on %d core%s%s\n",
		       lows ? "at least " : "", wall / timed, s / 3600, s / 60 % 60, s % 60, cores,
		       cores == 1 ? "" : "s", lows ? " (at least)" : "");
	}
	if (timed) {
		if (lows)
			printf("(%d of the %d runs timed from log.csv: their summary.json counts the "
			       "last invocation of a resumed run only, as builds before wall_seconds "
			       "added up over resumes wrote it)\n", lows, timed);
		if (timed < done)
			printf("(%d finished run%s without a wall time, left out of the mean)\n",
			       done - timed, done - timed == 1 ? "" : "s");
	}
	for (int k = 0; k < nlocks; k++)
		free(locks[k]);
	free(locks);
	vm_table_free(&t);
	return 0;
}

static int whole(const char *s, long *out)
{
	char *e;
	errno = 0;
	*out = strtol(s, &e, 10);
	return *s && !*e && !errno && *out >= 1 && *out <= 1000000000;
}

int vm_cli_sweep(int argc, char **argv)
{
	for (int i = 2; i < argc; i++)
		if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
			sweep_help();
			return 0;
		}
	if (argc < 4) {
		sweep_usage();
		return 2;
	}
	const char *what = argv[2];
	if (!strcmp(what, "expand")) {
		const char *file = NULL, *out = NULL;
		long max_runs = VM_SWEEP_MAX_RUNS;
		cli_sets cli = {calloc(argc, sizeof(char *)), 0};
		if (!cli.v) {
			fprintf(stderr, "vmflow sweep expand: error: out of memory\n");
			return 1;
		}
		for (int i = 3; i < argc; i++) {
			if (!strcmp(argv[i], "-o") && i + 1 < argc) {
				out = argv[++i];
			} else if (!strcmp(argv[i], "--max-runs") && i + 1 < argc) {
				if (!whole(argv[++i], &max_runs)) {
					fprintf(stderr, "vmflow sweep expand: error: --max-runs: expected a "
						"whole number from 1 to 1e9, got '%s'\n", argv[i]);
					free(cli.v);
					return 2;
				}
			} else if (!strcmp(argv[i], "--set") && i + 1 < argc) {
				if (!strchr(argv[++i], '=')) {
					fprintf(stderr, "vmflow sweep expand: error: --set '%s': "
						"expected KEY=VALUE\n", argv[i]);
					free(cli.v);
					return 2;
				}
				cli.v[cli.n++] = argv[i];
			} else if (!file && argv[i][0] != '-') {
				file = argv[i];
			} else {
				fprintf(stderr, "vmflow sweep expand: error: unexpected argument '%s'\n",
					argv[i]);
				sweep_usage();
				free(cli.v);
				return 2;
			}
		}
		if (!file || !out) {
			sweep_usage();
			free(cli.v);
			return 2;
		}
		int rc = cmd_expand(file, out, max_runs, &cli);
		free(cli.v);
		return rc;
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
