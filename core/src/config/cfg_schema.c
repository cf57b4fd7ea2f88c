/* Validation of YAML maps against plugin parameter tables (nginx-style: name, type,
 * offset into the config struct, default, bounds, doc). */
#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "config/config.h"

static int lev(const char *a, const char *b)
{
	int la = (int)strlen(a), lb = (int)strlen(b);
	if (la > 63 || lb > 63)
		return 99;
	int d[64][64];
	for (int i = 0; i <= la; i++)
		d[i][0] = i;
	for (int j = 0; j <= lb; j++)
		d[0][j] = j;
	for (int i = 1; i <= la; i++)
		for (int j = 1; j <= lb; j++) {
			int cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
			int v = d[i - 1][j] + 1;
			if (d[i][j - 1] + 1 < v)
				v = d[i][j - 1] + 1;
			if (d[i - 1][j - 1] + cost < v)
				v = d[i - 1][j - 1] + cost;
			d[i][j] = v;
		}
	return d[la][lb];
}

const char *vm_suggest(const char *bad, const char *const *names, int n)
{
	const char *best = NULL;
	int bd = 3;
	for (int i = 0; i < n; i++) {
		int dd = lev(bad, names[i]);
		if (!strcasecmp(bad, names[i]))
			dd = 0;
		/* "kp" vs "K_P": also compare with underscores removed */
		char b1[64] = "", b2[64] = "";
		int k = 0;
		for (const char *p = bad; *p && k < 63; p++)
			if (*p != '_')
				b1[k++] = *p;
		b1[k] = 0;
		k = 0;
		for (const char *p = names[i]; *p && k < 63; p++)
			if (*p != '_')
				b2[k++] = *p;
		b2[k] = 0;
		if (!strcasecmp(b1, b2))
			dd = 0;
		if (dd < bd) {
			bd = dd;
			best = names[i];
		}
	}
	return best;
}

static int parse_number(const vm_node *v, double *out, char *err, int errlen, const char *what)
{
	if (v->type != VM_N_SCALAR) {
		snprintf(err, errlen, "expected %s, got %s", what, vm_node_type_name(v->type));
		return -1;
	}
	char *end;
	errno = 0;
	double x = strtod(v->text, &end);
	if (v->quoted || end == v->text || *end || errno == ERANGE) {
		snprintf(err, errlen, "'%s' is not %s", v->text, what);
		return -1;
	}
	if (!isfinite(x)) {
		snprintf(err, errlen, "'%s' is not finite; expected %s", v->text, what);
		return -1;
	}
	*out = x;
	return 0;
}

static int check_range(const vm_param *p, double x, const char *text, char *err, int errlen)
{
	if (x < p->min || x > p->max) {
		snprintf(err, errlen, "%s is out of range; expected %g <= %s <= %g", text, p->min,
			 p->name, p->max);
		return -1;
	}
	return 0;
}

/* The index of v's text in p->choices, or -1 after saying what the choices are. */
static int choice_index(const vm_param *p, const vm_node *v, char *err, int errlen)
{
	if (v->type != VM_N_SCALAR) {
		snprintf(err, errlen, "expected a string, got %s", vm_node_type_name(v->type));
		return -1;
	}
	int n = 0;
	for (const char *const *c = p->choices; *c; c++, n++)
		if (!strcmp(*c, v->text))
			return n;
	char list[512] = "";
	for (const char *const *c = p->choices; *c; c++)
		snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
			 c == p->choices ? "" : ", ", *c);
	const char *s = vm_suggest(v->text, (const char *const *)p->choices, n);
	snprintf(err, errlen, "'%s' is not one of: %s%s%s%s", v->text, list,
		 s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
	return -1;
}

int vm_param_parse(const vm_param *p, const vm_node *v, void *cfg, char *err, int errlen)
{
	char *dst = (char *)cfg + p->offset;
	double x;
	switch (p->type) {
	case VM_PARAM_DOUBLE:
		if (parse_number(v, &x, err, errlen, "a number") ||
		    check_range(p, x, v->text, err, errlen))
			return -1;
		*(double *)dst = x;
		return 0;
	case VM_PARAM_INT: {
		if (parse_number(v, &x, err, errlen, "an integer"))
			return -1;
		char *end;
		errno = 0;
		long l = strtol(v->text, &end, 10);
		if (*end || errno) {
			snprintf(err, errlen, "'%s' is not an integer", v->text);
			return -1;
		}
		if (check_range(p, (double)l, v->text, err, errlen))
			return -1;
		*(long *)dst = l;
		return 0;
	}
	case VM_PARAM_BOOL:
		if (v->type == VM_N_SCALAR && !v->quoted) {
			if (!strcmp(v->text, "true") || !strcmp(v->text, "yes")) {
				*(int *)dst = 1;
				return 0;
			}
			if (!strcmp(v->text, "false") || !strcmp(v->text, "no")) {
				*(int *)dst = 0;
				return 0;
			}
		}
		snprintf(err, errlen, "'%s' is not a boolean; expected true or false",
			 v->type == VM_N_SCALAR ? v->text : vm_node_type_name(v->type));
		return -1;
	case VM_PARAM_STRING:
		if (v->type != VM_N_SCALAR) {
			snprintf(err, errlen, "expected a string, got %s", vm_node_type_name(v->type));
			return -1;
		}
		if (strlen(v->text) >= VM_STRING_MAX) {
			snprintf(err, errlen, "string longer than %d characters", VM_STRING_MAX - 1);
			return -1;
		}
		if (p->choices && choice_index(p, v, err, errlen) < 0)
			return -1;
		strcpy(dst, v->text);
		return 0;
	case VM_PARAM_CHOICE: {
		int k = choice_index(p, v, err, errlen);
		if (k < 0)
			return -1;
		*(int *)dst = k;
		return 0;
	}
	case VM_PARAM_TYPED: {
		vm_typed *t = (vm_typed *)dst;
		/* a list that is not one per cell type says what it is in its doc:
		 * tissue.cells, "[Nx, Ny]: ..." */
		const char *what = p->doc && p->doc[0] == '['
					   ? p->doc
					   : "a number or a list of numbers (one per cell type)";
		if (v->type == VM_N_SCALAR) {
			if (parse_number(v, &x, err, errlen, what) ||
			    check_range(p, x, v->text, err, errlen))
				return -1;
			t->n = 1;
			t->v[0] = x;
			return 0;
		}
		if (v->type != VM_N_SEQ || v->nkid < 1 || v->nkid > VM_MAX_TYPES) {
			if (what == p->doc)
				snprintf(err, errlen, "expected %s", what);
			else
				snprintf(err, errlen, "expected a number or a list of 1 to %d numbers "
					 "(one per cell type)", VM_MAX_TYPES);
			return -1;
		}
		for (int i = 0; i < v->nkid; i++)
			if (parse_number(v->kid[i], &t->v[i], err, errlen, "a number") ||
			    check_range(p, t->v[i], v->kid[i]->text, err, errlen))
				return -1;
		t->n = v->nkid;
		return 0;
	}
	}
	snprintf(err, errlen, "parameter '%s' has an unknown type", p->name);
	return -1;
}

const char *vm_param_type_word(vm_param_type t)
{
	switch (t) {
	case VM_PARAM_DOUBLE: return "number";
	case VM_PARAM_INT: return "integer";
	case VM_PARAM_BOOL: return "boolean";
	case VM_PARAM_STRING: return "string";
	case VM_PARAM_TYPED: return "number or per-type list";
	case VM_PARAM_CHOICE: return "string"; /* to the YAML, a string of the list */
	}
	return "?";
}

/* The names a map may use: every part's parameters and the keys validated elsewhere. */
static int known_names(const vm_schema *parts, int nparts, const char *const *skip,
		       const char **names, int max)
{
	int n = 0;
	for (int k = 0; k < nparts; k++)
		for (int i = 0; i < parts[k].n && n < max; i++)
			names[n++] = parts[k].params[i].name;
	for (; skip && *skip && n < max; skip++)
		names[n++] = *skip;
	return n;
}

/* Fill one parameter: its value in map, or its default written into map (so that the
 * tree becomes the resolved pipeline); 1 after an error. */
static int fill_param(vm_diag *d, vm_node *map, const char *path, const vm_param *q, void *cfg)
{
	char where[512], err[1024];
	vm_node *v = vm_map_get(map, q->name);
	if (!v && !q->def) {
		if (q->flags & VM_PARAM_OPTIONAL) {
			char *dst = (char *)cfg + q->offset;
			if (q->type == VM_PARAM_DOUBLE)
				*(double *)dst = NAN;
			else if (q->type == VM_PARAM_TYPED)
				((vm_typed *)dst)->n = 0;
			else if (q->type == VM_PARAM_STRING)
				dst[0] = 0;
			else if (q->type == VM_PARAM_CHOICE)
				*(int *)dst = -1;
			return 0;
		}
		vm_node_where(map, where, sizeof where);
		vm_diag_add(d, "%s: error: %s%smissing required %s '%s' (%s: %s)", where, path,
			    *path ? ": " : "", *path ? "parameter" : "key", q->name,
			    vm_param_type_word(q->type), q->doc);
		return 1;
	}
	if (!v) {
		vm_diag dd = {0};
		v = vm_node_parse("<default>", q->def, &dd);
		/* out of memory is the machine's, not the plugin's */
		int oom = 0;
		for (int i = 0; i < dd.n; i++)
			oom |= strstr(dd.msg[i], "out of memory") != NULL;
		vm_diag_free(&dd);
		if (!v) {
			if (oom)
				vm_diag_add(d, "%s: error: %s%s%s: out of memory for its default",
					    map->file, path, *path ? "." : "", q->name);
			else
				vm_diag_add(d, "%s: error: plugin bug: default '%s' of %s.%s is not "
					    "YAML", map->file, q->def, path, q->name);
			return 1;
		}
		v->line = 0;
		if (vm_map_set(map, q->name, v)) {
			vm_diag_add(d, "%s: error: %s%s%s: out of memory for its default", map->file,
				    path, *path ? "." : "", q->name);
			return 1;
		}
	}
	if (vm_param_parse(q, v, cfg, err, sizeof err)) {
		vm_node_where(v, where, sizeof where);
		vm_diag_add(d, "%s: error: %s%s%s: %s", where, path, *path ? "." : "", q->name, err);
		return 1;
	}
	return 0;
}

int vm_schema_fill_parts(vm_diag *d, vm_node *map, const char *path, const vm_schema *parts,
			 int nparts, const char *const *skip)
{
	int nerr = 0;
	char where[512];
	const char *names[256];
	int nn = known_names(parts, nparts, skip, names, 256);
	for (int i = 0; i < map->nkid; i++) {
		const vm_node *k = map->kid[i];
		int known = 0;
		for (int j = 0; j < nn && !known; j++)
			known = !strcmp(names[j], k->key);
		if (known)
			continue;
		/* a suggestion that would not be printed is not worth its edit distances */
		const char *s = vm_diag_full(d) ? NULL : vm_suggest(k->key, names, nn);
		vm_node_where_key(k, where, sizeof where);
		vm_diag_add(d, "%s: error: %s%s%s: unknown %s '%s'%s%s%s", where, path,
			    *path ? "." : "", k->key, *path ? "parameter" : "key", k->key,
			    s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
		nerr++;
	}
	for (int k = 0; k < nparts; k++)
		for (int j = 0; j < parts[k].n; j++)
			nerr += fill_param(d, map, path, &parts[k].params[j], parts[k].cfg);
	return nerr;
}

int vm_schema_fill(vm_diag *d, vm_node *map, const char *path, const vm_param *p, int np,
		   void *cfg, const char *const *skip)
{
	vm_schema part = {p, np, cfg};
	return vm_schema_fill_parts(d, map, path, &part, 1, skip);
}

/* ---- describing parameters (docs/config-reference.md, vmflow plugins NAME) ---- */
static void range_text(const vm_param *q, char *buf, size_t len)
{
	buf[0] = 0;
	if (q->type == VM_PARAM_DOUBLE || q->type == VM_PARAM_INT || q->type == VM_PARAM_TYPED)
		snprintf(buf, len, "%g .. %g", q->min, q->max);
	else if (q->choices)
		for (const char *const *c = q->choices; *c; c++)
			snprintf(buf + strlen(buf), len - strlen(buf), "%s%s",
				 c == q->choices ? "" : ", ", *c);
}

void vm_params_describe(FILE *f, const vm_param *p, int n, int markdown)
{
	if (markdown && n > 0)
		fputs("| key | type | default | range | meaning |\n|---|---|---|---|---|\n", f);
	for (int i = 0; i < n; i++) {
		const vm_param *q = &p[i];
		char range[256];
		range_text(q, range, sizeof range);
		const char *def = q->def ? q->def
				  : (q->flags & VM_PARAM_OPTIONAL) ? "(optional)"
								   : "(required)";
		if (markdown)
			fprintf(f, "| `%s` | %s | %s | %s | %s |\n", q->name,
				vm_param_type_word(q->type), def, range, q->doc);
		else
			fprintf(f, "  %-16s %-10s default %-12s%s%s%s  %s\n", q->name,
				vm_param_type_word(q->type), def, range[0] ? " [" : "", range,
				range[0] ? "]" : "", q->doc);
	}
}
