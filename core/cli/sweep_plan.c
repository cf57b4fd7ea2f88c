/* The sweep expander: a sweep file in, every run's folder name and overrides out
 * (docs/sweeps.md). What it guarantees, whatever the file holds:
 *  - a run folder's name is one path component from [A-Za-z0-9._+=-], never starting
 *    with '.' or '-', at most 255 bytes; two runs never share one (that is an error
 *    naming both);
 *  - a run gets exactly the values sweep.tsv lists: a value of `values:` is handed on as
 *    its YAML text (refused if that text would read back as something else), a point of
 *    range / logrange as the decimal sweep.tsv shows; no override silently undoes another;
 *  - the number of runs is capped (max_runs) before anything is allocated per run. */
#include <float.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

#define PART_MAX 64 /* a label's or value's folder-name form; longer ones are abbreviated */

static int name_char(int c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
	       (c && strchr("._+=-", c));
}

int vm_sweep_name_ok(const char *s)
{
	size_t n = strlen(s);
	if (!n || n > VM_SWEEP_NAME_MAX || *s == '.' || *s == '-')
		return 0;
	for (; *s; s++)
		if (!name_char((unsigned char)*s))
			return 0;
	return 1;
}

/* The folder-name form of a label or value: brackets, braces, quotes and spaces dropped,
 * ',' ':' '/' as 'x' ([48, 14] -> 48x14), any other byte outside the alphabet as '-'.
 * Past PART_MAX bytes, the first ones and a hash of the whole text, so that long values
 * that start alike stay apart. May be empty. */
static char *fold(const char *in)
{
	size_t n = strlen(in);
	char *out = malloc((n > PART_MAX ? n : PART_MAX) + 1);
	size_t k = 0;
	if (!out)
		return NULL;
	for (const char *p = in; *p; p++) {
		unsigned char c = (unsigned char)*p;
		if (strchr(" []{}\"'", c))
			continue;
		out[k++] = (c == ',' || c == ':' || c == '/') ? 'x' : name_char(c) ? (char)c : '-';
	}
	out[k] = 0;
	if (k > PART_MAX) {
		uint32_t h = 2166136261u; /* FNV-1a */
		for (const char *p = in; *p; p++)
			h = (h ^ (unsigned char)*p) * 16777619u;
		snprintf(out + PART_MAX - 9, 10, "+%08x", (unsigned)h);
	}
	return out;
}

/* 'text' with control bytes, quotes and backslashes escaped: user text in one message line */
static char *quoted(const char *s)
{
	size_t n = strlen(s);
	char *out = malloc(4 * n + 3), *o = out;
	if (!out)
		return NULL;
	*o++ = '\'';
	for (; *s; s++) {
		unsigned char c = (unsigned char)*s;
		if (c == '\n' || c == '\t' || c == '\r' || c == '\\' || c == '\'') {
			*o++ = '\\';
			*o++ = c == '\n' ? 'n' : c == '\t' ? 't' : c == '\r' ? 'r' : (char)c;
		} else if (c < 32 || c == 127) {
			o += sprintf(o, "\\x%02x", c);
		} else {
			*o++ = (char)c;
		}
	}
	*o++ = '\'';
	*o = 0;
	return out;
}

void vm_sweep_fmt_num(char *buf, int len, double x, double tol)
{
	if (fabs(x) <= tol)
		x = 0; /* also turns -0 into 0 */
	int p = 1;
	while (p <= 10 && (snprintf(buf, len, "%.*g", p, x), fabs(strtod(buf, NULL) - x) > tol))
		p++; /* a short decimal within tol */
	for (p = p > 10 ? 1 : 18; p <= 17; p++) { /* else x itself */
		snprintf(buf, len, "%.*g", p, x);
		if (strtod(buf, NULL) == x)
			break;
	}
	double y = strtod(buf, NULL);
	if (y == floor(y) && fabs(y) < 1e15)
		snprintf(buf, len, "%.0f", y); /* a whole number in digits: 10, not 1e+01 */
}

/* a and b hold the same values. A scalar's quotes matter only where the flow writer leaves
 * the text plain: there "1" and 1 are a string and a number; other text it quotes anyway. */
static int same_value(const vm_node *a, const vm_node *b)
{
	if (a->type != b->type || a->nkid != b->nkid)
		return 0;
	if (a->type == VM_N_SCALAR)
		return !strcmp(a->text, b->text) &&
		       (a->quoted == b->quoted || !vm_scalar_plain(a->text));
	for (int i = 0; i < a->nkid; i++)
		if ((a->type == VM_N_MAP && strcmp(a->kid[i]->key, b->kid[i]->key)) ||
		    !same_value(a->kid[i], b->kid[i]))
			return 0;
	return 1;
}

/* "key=TEXT" where TEXT is v's YAML flow text, which the pipeline loader parses as it
 * parses --set; NULL with an error if that text would not read back as v */
static char *override(const char *key, const vm_node *v, vm_diag *d)
{
	char *fv = vm_node_flow(v);
	vm_diag scratch = {0};
	vm_node *back = fv ? vm_node_parse("--set", fv, &scratch) : NULL;
	int same = back && same_value(v, back);
	vm_node_free(back);
	vm_diag_free(&scratch);
	char *kv = same ? malloc(strlen(key) + strlen(fv) + 2) : NULL;
	if (kv) {
		sprintf(kv, "%s=%s", key, fv);
	} else {
		char w[512], *q = quoted(fv ? fv : "");
		vm_node_where(v, w, sizeof w);
		vm_diag_add(d, "%s: error: %s: this value cannot be handed to the run exactly: its "
			    "YAML text %s reads back as another value (write it plainly, or quote it)",
			    w, key, q ? q : "");
		free(q);
	}
	free(fv);
	return kv;
}

/* 1 if key is a key path (the grammar of --set, config/key_path.c); else 0 after an error
 * at 'at' (its key's place if key is at's key, else its value's) */
static int key_path(const vm_node *at, const char *key, const char *what, vm_diag *d)
{
	char w[512], err[1024], *q;
	if (vm_key_path_ok(key, err, sizeof err))
		return 1;
	q = quoted(key);
	if (at->key == key)
		vm_node_where_key(at, w, sizeof w);
	else
		vm_node_where(at, w, sizeof w);
	vm_diag_add(d, "%s: error: %s: %s is not a key path (%s)", w, what, q ? q : "", err);
	free(q);
	return 0;
}

static const vm_node *get(const vm_node *map, const char *key)
{
	return map && map->type == VM_N_MAP ? vm_map_get(map, key) : NULL;
}

static int known_key(const char *const *known, const char *key)
{
	while (*known && strcmp(key, *known))
		known++;
	return *known != NULL;
}

/* The keys of map that are not in known (NULL-terminated), each an error "PREFIXunknown
 * NOUN 'x' (expected a, b, ..)" at its place; returns their number. */
static int unknown_keys(const vm_node *map, const char *const *known, const char *prefix,
			const char *noun, vm_diag *d)
{
	char list[512] = "";
	int nerr = 0;
	for (int j = 0; known[j]; j++) {
		size_t at = strlen(list);
		snprintf(list + at, sizeof list - at, "%s%s", j ? ", " : "", known[j]);
	}
	for (int k = 0; k < map->nkid; k++) {
		const char *key = map->kid[k]->key;
		if (known_key(known, key))
			continue;
		char w[512], *q = quoted(key);
		vm_node_where_key(map->kid[k], w, sizeof w);
		vm_diag_add(d, "%s: error: %sunknown %s %s (expected %s)", w, prefix, noun,
			    q ? q : "", list);
		free(q);
		nerr++;
	}
	return nerr;
}

static int is_number(const vm_node *n, double *x)
{
	char *end;
	if (!n || n->type != VM_N_SCALAR || n->quoted)
		return 0;
	*x = strtod(n->text, &end);
	return end != n->text && !*end && isfinite(*x);
}

/* ---- the vary entries: first their sizes (nothing allocated), then their values ---- */

/* The number of values of vary entry v (its shape checked), or -1 after an error. */
static long vary_count(const vm_node *v, int i, long max_runs, vm_diag *d)
{
	char w[512];
	vm_node_where(v, w, sizeof w);
	const vm_node *cs = get(v, "cases");
	static const char *const entry_keys[] = {"key", "label", "values", "range", "logrange",
						 NULL};
	static const char *const case_keys[] = {"label", "cases", NULL};
	char prefix[32];
	if (v->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: vary[%d]: each entry is {key: PATH, values: [..]} (or "
			    "range / logrange: [from, to, n]; optional label: NAME), or {label: "
			    "NAME, cases: {..}}", w, i);
		return -1;
	}
	snprintf(prefix, sizeof prefix, "vary[%d]: ", i);
	if (unknown_keys(v, cs ? case_keys : entry_keys, prefix, "key", d))
		return -1;
	const vm_node *lb = get(v, "label");
	if (lb && lb->type != VM_N_SCALAR) {
		vm_node_where(lb, w, sizeof w);
		vm_diag_add(d, "%s: error: vary[%d].label: expected a name", w, i);
		return -1;
	}
	if (cs) {
		if (cs->type != VM_N_MAP || !cs->nkid) {
			vm_node_where(cs, w, sizeof w);
			vm_diag_add(d, "%s: error: vary[%d].cases: a case list is {label: NAME, "
				    "cases: {NAME: {key.path: value, ..}, ..}}", w, i);
			return -1;
		}
		return cs->nkid;
	}
	const vm_node *k = get(v, "key"), *vals = get(v, "values"), *rg = get(v, "range"),
		      *lg = get(v, "logrange");
	if (!k || k->type != VM_N_SCALAR) {
		vm_diag_add(d, "%s: error: vary[%d]: missing 'key: PATH' (the key varied, like "
			    "forces.1.zeta)", w, i);
		return -1;
	}
	if (!!vals + !!rg + !!lg != 1) {
		vm_diag_add(d, "%s: error: vary.%s: give exactly one of values, range, logrange",
			    w, k->text);
		return -1;
	}
	if (vals) {
		if (vals->type != VM_N_SEQ || !vals->nkid) {
			vm_node_where(vals, w, sizeof w);
			vm_diag_add(d, "%s: error: vary.%s.values: expected a non-empty list", w,
				    k->text);
			return -1;
		}
		return vals->nkid;
	}
	const vm_node *r = rg ? rg : lg;
	double a, b, n;
	vm_node_where(r, w, sizeof w);
	if (r->type != VM_N_SEQ || r->nkid != 3 || !is_number(r->kid[0], &a) ||
	    !is_number(r->kid[1], &b) || !is_number(r->kid[2], &n) || n < 1 || n != floor(n) ||
	    (lg && (a <= 0 || b <= 0))) {
		vm_diag_add(d, "%s: error: vary.%s.%s: expected [from, to, n]: finite numbers%s, "
			    "n a whole number >= 1", w, k->text, rg ? "range" : "logrange",
			    lg ? " > 0" : "");
		return -1;
	}
	if (n > (double)max_runs) {
		vm_diag_add(d, "%s: error: vary.%s.%s: %.15g points, more than the cap of %ld runs "
			    "(vmflow sweep expand SWEEP -o DIR --max-runs N raises it)", w, k->text,
			    rg ? "range" : "logrange", n, max_runs);
		return -1;
	}
	return (long)n;
}

static int vary_alloc(vm_sweep_vary *v, long n)
{
	v->n = (int)n;
	v->text = calloc(n, sizeof(char *));
	v->part = calloc(n, sizeof(char *));
	v->kv = calloc(n, sizeof(char **));
	return v->text && v->part && v->kv ? 0 : -1;
}

/* the i-th of n points from a to b, evenly or log-spaced; the ends exactly as given */
static double point(double a, double b, int i, int n, int lg)
{
	if (i == 0)
		return a;
	if (i == n - 1)
		return b;
	double u = (double)i / (n - 1);
	return lg ? pow(10, log10(a) + u * (log10(b) - log10(a))) : a + u * (b - a);
}

/* at: where the value was given */
static int value_part(vm_sweep_vary *v, int i, const vm_node *at, vm_diag *d)
{
	v->part[i] = fold(v->text[i]);
	if (v->part[i] && *v->part[i])
		return 0;
	char w[512], *q = quoted(v->text[i]);
	vm_node_where(at, w, sizeof w);
	vm_diag_add(d, "%s: error: vary.%s: the value %s has nothing to name a folder by "
		    "(letters, digits, ._+=-); name it in a case list instead", w, v->column,
		    q ? q : "");
	free(q);
	return 1;
}

static int vary_fill(vm_sweep_vary *v, long n, vm_diag *d)
{
	const vm_node *e = v->at, *cs = get(e, "cases"), *lb = get(e, "label");
	int nerr = 0;
	if (vary_alloc(v, n)) {
		vm_diag_add(d, "%s: error: out of memory", v->at->file);
		return 1;
	}
	if (cs) {
		v->column = strdup(lb ? lb->text : "case");
		for (int i = 0; i < cs->nkid; i++) {
			const vm_node *c = cs->kid[i];
			v->text[i] = strdup(c->key);
			nerr += value_part(v, i, c, d);
			if (c->type != VM_N_MAP) {
				char w[512], *q = quoted(c->key);
				vm_node_where(c, w, sizeof w);
				vm_diag_add(d, "%s: error: vary.cases.%s: expected a mapping of "
					    "key.path: value", w, q ? q : "");
				free(q);
				nerr++;
				continue;
			}
			if (!(v->kv[i] = calloc(c->nkid + 1, sizeof(char *)))) {
				vm_diag_add(d, "%s: error: out of memory", e->file);
				return nerr + 1;
			}
			for (int k = 0; k < c->nkid; k++) {
				if (!key_path(c->kid[k], c->kid[k]->key, "vary.cases", d))
					nerr++;
				else if (!(v->kv[i][k] = override(c->kid[k]->key, c->kid[k], d)))
					nerr++;
				if (!v->kv[i][k])
					break; /* the list stays NULL-terminated */
			}
		}
		return nerr;
	}
	const vm_node *k = get(e, "key"), *vals = get(e, "values"), *lg = get(e, "logrange");
	v->key = strdup(k->text);
	v->column = strdup(k->text);
	if (!key_path(k, k->text, "vary.key", d))
		return 1;
	for (int i = 0; i < v->n; i++) {
		if (vals) {
			const vm_node *x = vals->kid[i]; /* a scalar as its text, else its flow */
			v->text[i] = x->type == VM_N_SCALAR ? strdup(x->text) : vm_node_flow(x);
			char *kv = override(v->key, vals->kid[i], d);
			v->kv[i] = calloc(2, sizeof(char *));
			if (!kv || !v->kv[i]) {
				free(kv);
				nerr++;
				continue;
			}
			v->kv[i][0] = kv;
		} else {
			const vm_node *r = lg ? lg : get(e, "range");
			double a = strtod(r->kid[0]->text, NULL), b = strtod(r->kid[1]->text, NULL);
			double x = point(a, b, i, v->n, !!lg), tol;
			/* a short decimal (<= 10 digits) within the rounding error of computing
			 * the point (a few units in the last place) is the point the user
			 * means: range [0, 0.2, 9] gives 0.075, not 0.07500000000000001; any
			 * other point is written as the double computed, exactly */
			if (lg)
				tol = fabs(x) * DBL_EPSILON *
				      (1 + 8 * (fabs(log10(a)) + fabs(log10(b))));
			else
				tol = 4 * DBL_EPSILON * fmax(fabs(a), fabs(b));
			char num[64];
			vm_sweep_fmt_num(num, sizeof num, x, tol);
			v->text[i] = strdup(num);
			v->kv[i] = calloc(2, sizeof(char *));
			if (v->kv[i] && (v->kv[i][0] = malloc(strlen(v->key) + strlen(num) + 2)))
				sprintf(v->kv[i][0], "%s=%s", v->key, num);
		}
		if (!v->text[i] || !v->kv[i] || !v->kv[i][0]) {
			vm_diag_add(d, "%s: error: out of memory", e->file);
			return nerr + 1;
		}
		nerr += value_part(v, i, vals ? vals->kid[i] : lg ? lg : get(e, "range"), d);
	}
	return nerr;
}

static void vary_free(vm_sweep_vary *v)
{
	for (int i = 0; i < v->n; i++) {
		free(v->text ? v->text[i] : NULL);
		free(v->part ? v->part[i] : NULL);
		for (int k = 0; v->kv && v->kv[i] && v->kv[i][k]; k++)
			free(v->kv[i][k]);
		free(v->kv ? v->kv[i] : NULL);
	}
	free(v->text);
	free(v->part);
	free(v->kv);
	free(v->key);
	free(v->column);
	free(v->label);
}

/* ---- no override undoes another ---- */

/* One key set by set: (owner -1), or by vary entry `owner` (for a case list, case grp). */
typedef struct keyuse {
	const char *key;
	int owner, grp, seq;
	const vm_node *at;
} keyuse;

static int by_block_key(const void *pa, const void *pb)
{
	const keyuse *a = pa, *b = pb;
	if (a->owner != b->owner)
		return a->owner - b->owner;
	if (a->grp != b->grp)
		return a->grp - b->grp;
	int c = strcmp(a->key, b->key);
	return c ? c : a->seq - b->seq;
}

static int by_key_owner(const void *pa, const void *pb)
{
	const keyuse *a = pa, *b = pb;
	int c = strcmp(a->key, b->key);
	return c ? c : a->owner - b->owner;
}

/* e is l, or l's descendant (l.x.y) */
static int covers(const char *l, const char *e)
{
	size_t n = strlen(l);
	return !strncmp(l, e, n) && (!e[n] || e[n] == '.');
}

static void owner_name(const vm_sweep *sw, const keyuse *u, char *buf, int len)
{
	if (u->owner < 0) {
		snprintf(buf, len, "set:");
		return;
	}
	const vm_sweep_vary *v = &sw->vary[u->owner];
	char *q = v->key ? NULL : quoted(v->text[u->grp]);
	if (v->key)
		snprintf(buf, len, "vary[%d]", u->owner);
	else
		snprintf(buf, len, "case %s of vary[%d]", q ? q : "", u->owner);
	free(q);
}

static int report_overwrite(const vm_sweep *sw, const keyuse *l, const keyuse *e, vm_diag *d)
{
	char lw[512], ew[512], lo[300], eo[300];
	vm_node_where_key(l->at, lw, sizeof lw);
	vm_node_where_key(e->at, ew, sizeof ew);
	owner_name(sw, l, lo, sizeof lo);
	owner_name(sw, e, eo, sizeof eo);
	vm_diag_add(d, "%s: error: %s sets '%s', which would undo '%s' set before it by %s (%s): "
		    "the run would not get the value sweep.tsv lists; set the broader key first, "
		    "or drop one", lw, lo, l->key, e->key, eo, ew);
	return 1;
}

/* A later override that names the same key, or a key above it (forces above
 * forces.1.zeta), would silently replace an earlier one. Overrides apply in the order
 * set:, then the vary entries in the file's order, each case's keys in its order; the
 * cases of one list are alternatives and never meet. Sorting keeps this near-linear. */
static int check_overwrites(const vm_sweep *sw, const vm_node *set, vm_diag *d)
{
	long n = set && set->type == VM_N_MAP ? set->nkid : 0;
	for (int i = 0; i < sw->nvary; i++) {
		const vm_node *cs = get(sw->vary[i].at, "cases");
		for (int c = 0; cs && c < cs->nkid; c++)
			n += cs->kid[c]->nkid;
		n += !cs;
	}
	keyuse *u = calloc(n ? n : 1, sizeof *u), *w = NULL;
	int nerr = 0;
	long m = 0;
	if (!u)
		return 0;
	for (int k = 0; set && set->type == VM_N_MAP && k < set->nkid; k++)
		u[m++] = (keyuse){set->kid[k]->key, -1, 0, k, set->kid[k]};
	for (int i = 0; i < sw->nvary; i++) {
		const vm_node *e = sw->vary[i].at, *cs = get(e, "cases");
		if (!cs)
			u[m++] = (keyuse){sw->vary[i].key, i, 0, 0, get(e, "key")};
		for (int c = 0; cs && c < cs->nkid; c++)
			for (int k = 0; k < cs->kid[c]->nkid; k++)
				u[m++] = (keyuse){cs->kid[c]->kid[k]->key, i, c, k, cs->kid[c]->kid[k]};
	}
	/* within one block (set:, or one case): a later key covering an earlier one */
	qsort(u, m, sizeof *u, by_block_key);
	for (long a = 0; a < m && nerr < 10; a++)
		for (long b = a + 1; b < m && u[b].owner == u[a].owner && u[b].grp == u[a].grp &&
				     covers(u[a].key, u[b].key) && nerr < 10; b++)
			if (!strcmp(u[a].key, u[b].key)) /* b comes later */
				nerr += report_overwrite(sw, &u[b], &u[a], d);
			else if (u[b].seq < u[a].seq)
				nerr += report_overwrite(sw, &u[a], &u[b], d);
	/* across blocks: each key once per owner, then a later owner covering an earlier */
	qsort(u, m, sizeof *u, by_key_owner);
	w = u;
	long k = 0;
	for (long a = 0; a < m; a++)
		if (!k || strcmp(w[k - 1].key, u[a].key) || w[k - 1].owner != u[a].owner)
			w[k++] = u[a];
	for (long a = 0; a < k && nerr < 10; a++)
		for (long b = a + 1; b < k && covers(w[a].key, w[b].key) && nerr < 10; b++)
			if (!strcmp(w[a].key, w[b].key)) /* owners ascend: b comes later */
				nerr += report_overwrite(sw, &w[b], &w[a], d);
			else if (w[b].owner < w[a].owner)
				nerr += report_overwrite(sw, &w[a], &w[b], d);
	free(u);
	return nerr;
}

/* ---- plots ---- */

static int figure_name_ok(const char *s)
{
	static const char *const ext[] = {".png", ".pdf", ".svg", ".eps", ".ps", ".jpg",
					  ".jpeg", ".tif", ".tiff", ".webp", NULL};
	size_t n = strlen(s);
	if (!vm_sweep_name_ok(s))
		return 0;
	for (int i = 0; ext[i]; i++) {
		size_t e = strlen(ext[i]);
		if (n > e && !strcmp(s + n - e, ext[i]))
			return 1;
	}
	return 0;
}

static int printable(const char *s)
{
	for (; *s; s++)
		if ((unsigned char)*s < 32 || *s == 127)
			return 0;
	return 1;
}

/* plots: [{out: NAME.png, OPTION: value, ..}]: the options of tools/plot_sweep.py, handed
 * to it as --OPTION=value arguments by the Snakefile (never through a shell) */
static int check_plots(const vm_node *plots, vm_diag *d)
{
	static const char *const opts[] = {"out", "x", "y", "group", "where", "phase",
					   "msd", "profile", "corr", "threshold", "abs",
					   "logx", "logy", "title", NULL};
	char w[512];
	int nerr = 0;
	if (plots->type != VM_N_SEQ || plots->nkid > 1000) {
		vm_node_where(plots, w, sizeof w);
		vm_diag_add(d, "%s: error: plots: expected a list of up to 1000 {out: NAME.png, x: "
			    "COLUMN, y: KEY, ..} (options of tools/plot_sweep.py)", w);
		return 1;
	}
	for (int k = 0; k < plots->nkid && nerr < 10; k++) {
		const vm_node *p = plots->kid[k], *o = get(p, "out");
		vm_node_where(p, w, sizeof w);
		if (!o || o->type != VM_N_SCALAR) {
			vm_diag_add(d, "%s: error: plots[%d]: expected {out: NAME.png, x: COLUMN, "
				    "y: KEY, ..} (options of tools/plot_sweep.py)", w, k);
			nerr++;
			continue;
		}
		if (!figure_name_ok(o->text)) {
			char *q = quoted(o->text);
			vm_node_where(o, w, sizeof w);
			vm_diag_add(d, "%s: error: plots[%d].out: %s is not a figure's file name in "
				    "the sweep folder (expected NAME.png, .pdf, .svg, .eps, .jpg, "
				    ".tif or .webp: letters, digits and ._+=-, not starting with '.' "
				    "or '-')", w, k, q ? q : "");
			free(q);
			nerr++;
		}
		for (int j = 0; j < k && figure_name_ok(o->text); j++) {
			const vm_node *oj = get(plots->kid[j], "out");
			if (oj && oj->type == VM_N_SCALAR && !strcmp(oj->text, o->text)) {
				vm_node_where(o, w, sizeof w);
				vm_diag_add(d, "%s: error: plots[%d].out: '%s' is plots[%d]'s too", w, k,
					    o->text, j);
				nerr++;
				break;
			}
		}
		snprintf(w, sizeof w, "plots[%d]: ", k);
		nerr += unknown_keys(p, opts, w, "option", d);
		for (int j = 0; j < p->nkid; j++) {
			const vm_node *e = p->kid[j];
			if (!known_key(opts, e->key))
				continue;
			/* scalars without control bytes: plots.yaml is read by PyYAML */
			int scalars = (e->type == VM_N_SCALAR && printable(e->text)) ||
				      (e->type == VM_N_SEQ && e->nkid);
			for (int i = 0; e->type == VM_N_SEQ && i < e->nkid; i++)
				scalars &= e->kid[i]->type == VM_N_SCALAR &&
					   printable(e->kid[i]->text);
			vm_node_where_key(e, w, sizeof w);
			if (!scalars) {
				vm_diag_add(d, "%s: error: plots[%d].%s: expected a value or a list of "
					    "values, without control characters", w, k, e->key);
				nerr++;
			}
		}
	}
	return nerr;
}

/* ---- runs ---- */

void vm_sweep_run(const vm_sweep *sw, long r, int *idx, long *seed)
{
	long s = sw->seeds ? sw->seeds : 1, c = r / s, rem = c;
	*seed = sw->seeds ? r % s + 1 : 0;
	for (int i = sw->nvary - 1; i >= 0; i--) {
		idx[i] = sw->zip ? (int)c : (int)(rem % sw->vary[i].n);
		rem /= sw->vary[i].n;
	}
}

int vm_sweep_sets(const vm_sweep *sw, long r, const char **sets, char *seedbuf)
{
	int idx[VM_SWEEP_MAXVARY], ns = 0;
	long seed;
	vm_sweep_run(sw, r, idx, &seed);
	for (int k = 0; k < sw->nfixed; k++)
		sets[ns++] = sw->fixed[k];
	for (int i = 0; i < sw->nvary; i++)
		for (int k = 0; sw->vary[i].kv[idx[i]][k]; k++)
			sets[ns++] = sw->vary[i].kv[idx[i]][k];
	if (seed) {
		snprintf(seedbuf, 32, "seed=%ld", seed);
		sets[ns++] = seedbuf;
	}
	return ns;
}

char *vm_sweep_describe(const vm_sweep *sw, long r)
{
	int idx[VM_SWEEP_MAXVARY];
	long seed;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	if (!f)
		return NULL;
	vm_sweep_run(sw, r, idx, &seed);
	fputc('{', f);
	for (int i = 0; i < sw->nvary; i++) {
		char *q = quoted(sw->vary[i].text[idx[i]]);
		fprintf(f, "%s%s: %s", i ? ", " : "", sw->vary[i].column, q ? q : "");
		free(q);
	}
	if (seed)
		fprintf(f, ", seed: %ld", seed);
	fputc('}', f);
	fclose(f);
	return buf;
}

typedef struct named {
	const char *name;
	long run;
} named;

static int by_name(const void *pa, const void *pb)
{
	const named *a = pa, *b = pb;
	int c = strcmp(a->name, b->name);
	return c ? c : (a->run > b->run) - (a->run < b->run);
}

/* every run's folder name; two runs in one folder is an error naming both */
static int make_names(vm_sweep *sw, const vm_node *va, vm_diag *d)
{
	char w[512];
	vm_node_where(va, w, sizeof w);
	sw->name = calloc(sw->nruns, sizeof(char *));
	named *byn = calloc(sw->nruns, sizeof *byn);
	int nerr = 0;
	if (!sw->name || !byn) {
		vm_diag_add(d, "%s: error: out of memory for %ld runs", w, sw->nruns);
		free(byn);
		return 1;
	}
	for (long r = 0; r < sw->nruns; r++) {
		int idx[VM_SWEEP_MAXVARY];
		long seed;
		char buf[VM_SWEEP_MAXVARY * (2 * PART_MAX + 2) + 64];
		size_t k = 0;
		vm_sweep_run(sw, r, idx, &seed);
		for (int i = 0; i < sw->nvary; i++)
			k += snprintf(buf + k, sizeof buf - k, "%s%s=%s", i ? "_" : "",
				      sw->vary[i].label, sw->vary[i].part[idx[i]]);
		if (seed)
			snprintf(buf + k, sizeof buf - k, "_seed=%ld", seed);
		if (*buf == '.' || *buf == '-')
			*buf = '_'; /* never a hidden folder, never an option */
		if (strlen(buf) > VM_SWEEP_NAME_MAX) {
			char *desc = vm_sweep_describe(sw, r);
			vm_diag_add(d, "%s: error: vary: run %s would be in a folder named by %zu "
				    "bytes, more than %d: shorten the labels, or name long values in "
				    "a case list", w, desc ? desc : "", strlen(buf), VM_SWEEP_NAME_MAX);
			free(desc);
			free(byn);
			return 1;
		}
		if (!(sw->name[r] = strdup(buf))) {
			vm_diag_add(d, "%s: error: out of memory for %ld runs", w, sw->nruns);
			free(byn);
			return 1;
		}
		byn[r] = (named){sw->name[r], r};
	}
	qsort(byn, sw->nruns, sizeof *byn, by_name);
	for (long r = 1; r < sw->nruns && nerr < 10; r++)
		if (!strcmp(byn[r].name, byn[r - 1].name)) {
			char *a = vm_sweep_describe(sw, byn[r - 1].run),
			     *b = vm_sweep_describe(sw, byn[r].run);
			vm_diag_add(d, "%s: error: vary: runs %ld %s and %ld %s would share the folder "
				    "runs/%s (folder names keep letters, digits and ._+=- only): make "
				    "their values or labels differ there, or drop the repeated one",
				    w, byn[r - 1].run + 1, a ? a : "", byn[r].run + 1, b ? b : "",
				    byn[r].name);
			free(a);
			free(b);
			nerr++;
		}
	free(byn);
	return nerr;
}

/* ---- the sweep file ---- */

static int seed_error(const vm_node *sd, const vm_node *at, const char *how, vm_diag *d)
{
	char w[512], aw[512];
	vm_node_where_key(sd, w, sizeof w);
	vm_node_where(at, aw, sizeof aw);
	int digits = sd->type == VM_N_SCALAR && *sd->text && !sd->text[strspn(sd->text, "0123456789")];
	vm_diag_add(d, "%s: error: seeds: %s and %s (%s) both set the seed: drop seeds:, or "
		    "that entry", w, digits ? sd->text : "..", how, aw);
	return 1;
}

/* the seed: seeds: N, or set by set:, a vary entry or a case; not two of these */
static int plan_seeds(vm_sweep *sw, const vm_node *set, const vm_node *sd, vm_diag *d)
{
	int nerr = 0, own = 0;
	char how[300];
	const vm_node *s = get(set, "seed");
	if (s) {
		own = 1;
		nerr += sd ? seed_error(sd, s, "set: {seed: ..}", d) : 0;
	}
	for (int i = 0; i < sw->nvary; i++) {
		const vm_node *e = sw->vary[i].at, *cs = get(e, "cases"), *k = get(e, "key");
		if (!cs && k && k->type == VM_N_SCALAR && !strcmp(k->text, "seed")) {
			own = 1;
			snprintf(how, sizeof how, "vary[%d] (key: seed)", i);
			nerr += sd ? seed_error(sd, e, how, d) : 0;
		}
		for (int c = 0; cs && c < cs->nkid; c++)
			if ((s = get(cs->kid[c], "seed"))) {
				char *q = quoted(cs->kid[c]->key);
				own = 1;
				snprintf(how, sizeof how, "case %s of vary[%d]", q ? q : "", i);
				free(q);
				nerr += sd ? seed_error(sd, s, how, d) : 0;
				break;
			}
	}
	sw->seeds = 0; /* without seeds: N, the base's own seed (or set:'s, vary's) */
	if (sd && !own) {
		char *e, w[512];
		long n = sd->type == VM_N_SCALAR ? strtol(sd->text, &e, 10) : 0;
		vm_node_where(sd, w, sizeof w);
		if (sd->type != VM_N_SCALAR || sd->quoted || !*sd->text || *e || n < 1 ||
		    n == LONG_MAX) {
			vm_diag_add(d, "%s: error: seeds: expected a whole number >= 1 (runs with "
				    "seed 1, 2, .., N)", w);
			return nerr + 1;
		}
		sw->seeds = n;
	}
	return nerr;
}

/* labels for folder names and columns for sweep.tsv: each one once */
static int plan_labels(vm_sweep *sw, vm_diag *d)
{
	int nerr = 0;
	for (int i = 0; i < sw->nvary; i++) {
		vm_sweep_vary *v = &sw->vary[i];
		const vm_node *lb = get(v->at, "label");
		const char *last = v->key ? strrchr(v->key, '.') : NULL;
		char w[512];
		vm_node_where(v->at, w, sizeof w);
		v->label = fold(lb ? lb->text : last ? last + 1 : v->key ? v->key : v->column);
		if (!v->label || !*v->label) {
			char *q = quoted(lb ? lb->text : "");
			vm_diag_add(d, "%s: error: vary[%d].label: %s has nothing to name a folder by "
				    "(letters, digits, ._+=-)", w, i, q ? q : "");
			free(q);
			nerr++;
			continue;
		}
		for (int j = 0; j < i; j++)
			if (sw->vary[j].label && !strcmp(v->label, sw->vary[j].label) && v->key) {
				/* two keys end alike: label by the whole key */
				free(v->label);
				v->label = fold(v->key);
				break;
			}
		int reserved = !strcmp(v->column, "name") ||
			       (!strcmp(v->column, "seed") && !(v->key && !strcmp(v->key, "seed")));
		for (int j = 0; j < i && !reserved; j++)
			if (!strcmp(v->column, sw->vary[j].column)) {
				char *q = quoted(v->column);
				vm_diag_add(d, "%s: error: vary[%d]: %s is vary[%d]'s too: sweep.tsv "
					    "would have two columns of that name", w, i, q ? q : "", j);
				free(q);
				nerr++;
				break;
			}
		if (reserved) {
			vm_diag_add(d, "%s: error: vary[%d].label: '%s' is a column of sweep.tsv of "
				    "its own; choose another label", w, i, v->column);
			nerr++;
		}
	}
	return nerr;
}

/* every run: their number first (capped), then values, labels and folder names */
static int plan_runs(vm_sweep *sw, const vm_node *va, long max_runs, vm_diag *d)
{
	long n[VM_SWEEP_MAXVARY], total = 1;
	double approx = 1;
	int over = 0;
	char w[512], how[512] = "";
	size_t hk = 0;
	vm_node_where(va, w, sizeof w);
	for (int i = 0; i < sw->nvary; i++) /* every entry's shape is reported */
		over |= (n[i] = vary_count(va->kid[i], i, max_runs, d)) < 0;
	if (over)
		return 1;
	for (int i = 0; i < sw->nvary; i++) {
		if (sw->zip && n[i] != n[0]) {
			vm_diag_add(d, "%s: error: combine: zip needs lists of one length (vary[%d] "
				    "has %ld, vary[0] %ld)", w, i, n[i], n[0]);
			return 1;
		}
		if (sw->zip && i) {
			if (i == 1)
				hk += snprintf(how + hk, sizeof how - hk, " zipped");
			continue;
		}
		hk += snprintf(how + hk, sizeof how - hk, "%s%ld", i ? " x " : "", n[i]);
		approx *= (double)n[i];
		over = over || total > max_runs / n[i];
		total = over ? total : total * n[i];
	}
	sw->ncombo = total;
	if (sw->seeds > 1) {
		snprintf(how + hk, sizeof how - hk, " x %ld seeds", sw->seeds);
		approx *= (double)sw->seeds;
		over = over || total > max_runs / sw->seeds;
		total = over ? total : total * sw->seeds;
	}
	if (over) {
		vm_diag_add(d, "%s: error: vary: the sweep has %.*g runs (%s), more than the cap of "
			    "%ld (vmflow sweep expand SWEEP -o DIR --max-runs N raises it)", w,
			    approx < 1e15 ? 15 : 3, approx, how, max_runs);
		return 1;
	}
	sw->nruns = total;
	int nerr = 0, maxkv = 0;
	for (int i = 0; i < sw->nvary; i++) {
		nerr += vary_fill(&sw->vary[i], n[i], d);
		int most = 0;
		for (int j = 0; j < sw->vary[i].n && sw->vary[i].kv; j++) {
			int c = 0;
			while (sw->vary[i].kv[j] && sw->vary[i].kv[j][c])
				c++;
			most = c > most ? c : most;
		}
		maxkv += most;
	}
	sw->maxsets = sw->nfixed + maxkv + 1;
	if (nerr)
		return nerr;
	nerr += plan_labels(sw, d);
	return nerr ? nerr : make_names(sw, va, d);
}

vm_sweep *vm_sweep_plan(const char *file, const char *text, long max_runs, vm_diag *d)
{
	int d0 = d->n;
	vm_node *root = vm_node_parse(file, text, d);
	if (!root) {
		if (d->n == d0)
			vm_diag_add(d, "%s: error: cannot read the sweep file", file);
		return NULL;
	}
	vm_sweep *sw = calloc(1, sizeof *sw);
	char w[512];
	if (!sw) {
		vm_node_free(root);
		vm_diag_add(d, "%s: error: out of memory", file);
		return NULL;
	}
	sw->root = root;
	sw->file = strdup(file);
	vm_node_where(root, w, sizeof w);
	if (root->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: a sweep file is a mapping (vmflow_sweep: 1, base: "
			    "PIPELINE.yaml, vary: [..], ..)", w);
		goto fail;
	}
	static const char *const known[] = {"vmflow_sweep", "base", "set", "vary", "combine",
					    "seeds", "plots", NULL};
	unknown_keys(root, known, "", "key", d);
	const vm_node *ver = get(root, "vmflow_sweep"), *base = get(root, "base");
	const vm_node *set = get(root, "set"), *va = get(root, "vary");
	const vm_node *comb = get(root, "combine"), *sd = get(root, "seeds");
	const vm_node *plots = get(root, "plots");
	if (!ver || ver->type != VM_N_SCALAR || strcmp(ver->text, "1"))
		vm_diag_add(d, "%s: error: missing 'vmflow_sweep: 1'", file);
	if (!base || base->type != VM_N_SCALAR || !*base->text)
		vm_diag_add(d, "%s: error: missing 'base: PIPELINE.yaml'", file);
	if (set && set->type != VM_N_MAP) {
		vm_node_where(set, w, sizeof w);
		vm_diag_add(d, "%s: error: set: expected a mapping of key.path: value", w);
	}
	if (!va || va->type != VM_N_SEQ || !va->nkid || va->nkid > VM_SWEEP_MAXVARY) {
		if (va)
			vm_node_where(va, w, sizeof w);
		vm_diag_add(d, "%s: error: vary: expected a list of 1 to %d parameters",
			    va ? w : file, VM_SWEEP_MAXVARY);
	}
	if (comb && (comb->type != VM_N_SCALAR || (strcmp(comb->text, "zip") &&
						   strcmp(comb->text, "cross")))) {
		vm_node_where(comb, w, sizeof w);
		vm_diag_add(d, "%s: error: combine: expected cross or zip", w);
	}
	sw->zip = comb && comb->type == VM_N_SCALAR && !strcmp(comb->text, "zip");
	if (plots)
		check_plots(plots, d);
	if (d->n > d0)
		goto fail;
	sw->plots = plots;
	if (base->text[0] == '/') {
		sw->base = strdup(base->text);
	} else {
		char *dup = strdup(file);
		const char *dir = dup ? dirname(dup) : ".";
		sw->base = malloc(strlen(dir) + strlen(base->text) + 2);
		if (sw->base)
			sprintf(sw->base, "%s/%s", dir, base->text);
		free(dup);
	}
	if (!sw->base || strlen(sw->base) >= 4000) {
		vm_node_where(base, w, sizeof w);
		vm_diag_add(d, "%s: error: base: the path is too long", w);
		goto fail;
	}
	/* the fixed overrides, first of all */
	sw->fixed = calloc(set ? set->nkid + 1 : 1, sizeof(char *));
	for (int k = 0; set && sw->fixed && k < set->nkid; k++) {
		if (key_path(set->kid[k], set->kid[k]->key, "set", d) &&
		    (sw->fixed[sw->nfixed] = override(set->kid[k]->key, set->kid[k], d)))
			sw->nfixed++;
	}
	sw->nvary = va->nkid;
	for (int i = 0; i < sw->nvary; i++)
		sw->vary[i].at = va->kid[i];
	/* the seeds first: they multiply the count */
	if (d->n > d0 || plan_seeds(sw, set, sd, d) || plan_runs(sw, va, max_runs, d) ||
	    check_overwrites(sw, set, d))
		goto fail;
	return sw;
fail:
	vm_sweep_free(sw);
	return NULL;
}

void vm_sweep_free(vm_sweep *sw)
{
	if (!sw)
		return;
	for (int i = 0; i < sw->nvary; i++)
		vary_free(&sw->vary[i]);
	for (int k = 0; sw->fixed && k < sw->nfixed; k++)
		free(sw->fixed[k]);
	free(sw->fixed);
	for (long r = 0; sw->name && r < sw->nruns; r++)
		free(sw->name[r]);
	free(sw->name);
	free(sw->file);
	free(sw->base);
	vm_node_free(sw->root);
	free(sw);
}
