/* Validation of YAML maps against plugin parameter tables (nginx-style: name, type,
 * offset into the config struct, default, bounds, doc). */
#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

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
		if (p->choices) {
			int ok = 0, n = 0;
			for (const char *const *c = p->choices; *c; c++, n++)
				ok |= !strcmp(*c, v->text);
			if (!ok) {
				char list[512] = "";
				for (const char *const *c = p->choices; *c; c++)
					snprintf(list + strlen(list), sizeof list - strlen(list),
						 "%s%s", c == p->choices ? "" : ", ", *c);
				const char *s = vm_suggest(v->text, (const char *const *)p->choices, n);
				snprintf(err, errlen, "'%s' is not one of: %s%s%s%s", v->text, list,
					 s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
				return -1;
			}
		}
		strcpy(dst, v->text);
		return 0;
	case VM_PARAM_TYPED: {
		vm_typed *t = (vm_typed *)dst;
		if (v->type == VM_N_SCALAR) {
			if (parse_number(v, &x, err, errlen, "a number or a list of numbers (one "
								   "per cell type)") ||
			    check_range(p, x, v->text, err, errlen))
				return -1;
			t->n = 1;
			t->v[0] = x;
			return 0;
		}
		if (v->type != VM_N_SEQ || v->nkid < 1 || v->nkid > VM_MAX_TYPES) {
			snprintf(err, errlen, "expected a number or a list of 1 to %d numbers (one "
				 "per cell type)", VM_MAX_TYPES);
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

static const char *type_word(vm_param_type t)
{
	switch (t) {
	case VM_PARAM_DOUBLE: return "number";
	case VM_PARAM_INT: return "integer";
	case VM_PARAM_BOOL: return "boolean";
	case VM_PARAM_STRING: return "string";
	case VM_PARAM_TYPED: return "number or per-type list";
	}
	return "?";
}

static int in_skip(const char *key, const char *const *skip)
{
	for (; skip && *skip; skip++)
		if (!strcmp(*skip, key))
			return 1;
	return 0;
}

int vm_schema_fill(vm_diag *d, vm_node *map, const char *path, const vm_param *p, int np,
		   void *cfg, const char *const *skip)
{
	int nerr = 0;
	char where[512], err[1024];
	const char *names[128];
	int nn = 0;
	for (int i = 0; i < np && nn < 120; i++)
		names[nn++] = p[i].name;
	for (const char *const *s = skip; s && *s && nn < 127; s++)
		names[nn++] = *s;
	for (int i = 0; i < map->nkid; i++) {
		const vm_node *k = map->kid[i];
		int known = in_skip(k->key, skip);
		for (int j = 0; j < np && !known; j++)
			known = !strcmp(p[j].name, k->key);
		if (!known) {
			/* a suggestion that would not be printed is not worth its edit distances */
			const char *s = vm_diag_full(d) ? NULL : vm_suggest(k->key, names, nn);
			vm_node_where_key(k, where, sizeof where);
			vm_diag_add(d, "%s: error: %s%s%s: unknown %s '%s'%s%s%s", where, path,
				    *path ? "." : "", k->key, *path ? "parameter" : "key", k->key,
				    s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
			nerr++;
		}
	}
	for (int j = 0; j < np; j++) {
		vm_node *v = vm_map_get(map, p[j].name);
		if (!v) {
			if (!p[j].def) {
				if (p[j].flags & VM_PARAM_OPTIONAL) {
					char *dst = (char *)cfg + p[j].offset;
					if (p[j].type == VM_PARAM_DOUBLE)
						*(double *)dst = NAN;
					else if (p[j].type == VM_PARAM_TYPED)
						((vm_typed *)dst)->n = 0;
					else if (p[j].type == VM_PARAM_STRING)
						dst[0] = 0;
					continue;
				}
				vm_node_where(map, where, sizeof where);
				vm_diag_add(d, "%s: error: %s%smissing required %s '%s' (%s: %s)",
					    where, path, *path ? ": " : "",
					    *path ? "parameter" : "key", p[j].name,
					    type_word(p[j].type), p[j].doc);
				nerr++;
				continue;
			}
			vm_diag dd = {0};
			vm_node *dv = vm_node_parse("<default>", p[j].def, &dd);
			vm_diag_free(&dd);
			if (!dv) {
				vm_diag_add(d, "%s: error: plugin bug: default '%s' of %s.%s is not YAML",
					    map->file, p[j].def, path, p[j].name);
				nerr++;
				continue;
			}
			dv->line = 0;
			vm_map_set(map, p[j].name, dv);
			v = dv;
		}
		if (vm_param_parse(&p[j], v, cfg, err, sizeof err)) {
			vm_node_where(v, where, sizeof where);
			vm_diag_add(d, "%s: error: %s%s%s: %s", where, path, *path ? "." : "",
				    p[j].name, err);
			nerr++;
		}
	}
	return nerr;
}
