/* The config tree: YAML parsed with libyaml's event API into nodes that remember their
 * file:line:col, so every later error can point at the text that caused it. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "config/config.h"

const char *vm_node_type_name(int type)
{
	return type == VM_N_SCALAR ? "a scalar" : type == VM_N_SEQ ? "a list" : "a mapping";
}

/* The file name lives in the node's own block: one allocation per value, not two. */
static vm_node *node_new(int type, const char *file, int line, int col)
{
	size_t fl = strlen(file ? file : "") + 1;
	vm_node *n = calloc(1, sizeof(*n) + fl);
	if (!n)
		return NULL;
	n->type = type;
	n->file = memcpy((char *)(n + 1), file ? file : "", fl);
	n->line = line;
	n->col = col;
	return n;
}

vm_node *vm_node_new_scalar(const char *text, const char *file, int line, int col)
{
	vm_node *n = node_new(VM_N_SCALAR, file, line, col);
	if (n && !(n->text = strdup(text))) {
		free(n);
		n = NULL;
	}
	return n;
}

void vm_node_free(vm_node *n)
{
	if (!n)
		return;
	for (int i = 0; i < n->nkid; i++)
		vm_node_free(n->kid[i]);
	free(n->kid);
	free(n->key);
	free(n->text);
	free(n);
}

vm_node *vm_node_clone(const vm_node *n)
{
	vm_node *c = node_new(n->type, n->file, n->line, n->col);
	if (!c)
		return NULL;
	c->quoted = n->quoted;
	c->key = n->key ? strdup(n->key) : NULL;
	c->kline = n->kline;
	c->kcol = n->kcol;
	c->text = n->text ? strdup(n->text) : NULL;
	/* a copy short of a key, a text or an entry would be another tree: none at all */
	int bad = (n->key && !c->key) || (n->text && !c->text);
	for (int i = 0; i < n->nkid && !bad; i++) {
		vm_node *k = vm_node_clone(n->kid[i]);
		if (!k || vm_seq_append(c, k)) {
			vm_node_free(k);
			bad = 1;
		}
	}
	if (bad) {
		vm_node_free(c);
		return NULL;
	}
	return c;
}

int vm_seq_append(vm_node *seq, vm_node *val)
{
	if (seq->nkid == seq->kcap) { /* doubling: a list of 1e6 entries is not 1e12 copies */
		if (seq->kcap > INT_MAX / 4)
			return -1;
		int cap = seq->kcap ? 2 * seq->kcap : 4;
		vm_node **k = realloc(seq->kid, cap * sizeof(vm_node *));
		if (!k)
			return -1;
		seq->kid = k;
		seq->kcap = cap;
	}
	seq->kid[seq->nkid++] = val;
	return 0;
}

vm_node *vm_map_get(const vm_node *map, const char *key)
{
	if (!map || map->type != VM_N_MAP)
		return NULL;
	for (int i = 0; i < map->nkid; i++)
		if (!strcmp(map->kid[i]->key, key))
			return map->kid[i];
	return NULL;
}

int vm_map_set(vm_node *map, const char *key, vm_node *val)
{
	char *k = val ? strdup(key) : NULL;
	if (!k) {
		vm_node_free(val);
		return -1;
	}
	free(val->key);
	val->key = k;
	for (int i = 0; i < map->nkid; i++)
		if (!strcmp(map->kid[i]->key, key)) {
			vm_node_free(map->kid[i]);
			map->kid[i] = val;
			return 0;
		}
	if (vm_seq_append(map, val)) {
		vm_node_free(val);
		return -1;
	}
	return 0;
}

void vm_node_where(const vm_node *n, char *buf, int len)
{
	if (n->line > 0)
		snprintf(buf, len, "%s:%d:%d", n->file, n->line, n->col);
	else
		snprintf(buf, len, "%s", n->file);
}

void vm_node_where_key(const vm_node *n, char *buf, int len)
{
	if (n->kline > 0)
		snprintf(buf, len, "%s:%d:%d", n->file, n->kline, n->kcol);
	else
		vm_node_where(n, buf, len);
}

/* ---- parsing ---- */
typedef struct yparse {
	yaml_parser_t p;
	const char *file;
	const unsigned char *in; /* the whole input, for positions of reader errors */
	size_t len;
	vm_diag *d;
	int failed;
} yparse;

/* The line and column (1-based, columns in characters) of byte off of the input. */
static void where_offset(const yparse *y, size_t off, int *line, int *col)
{
	int l = 1, c = 1;
	for (size_t i = 0; i < off && i < y->len; i++) {
		unsigned char b = y->in[i];
		if (b == '\n' || (b == '\r' && (i + 1 >= y->len || y->in[i + 1] != '\n'))) {
			l++;
			c = 1;
		} else if ((b & 0xc0) != 0x80 && b != '\r') {
			c++;
		}
	}
	*line = l;
	*col = c;
}

/* Line l (0-based) of the input: its start and length (without the line break); NULL past
 * the end. */
static const char *input_line(const yparse *y, int l, int *len)
{
	size_t i = 0;
	for (int k = 0; k < l; k++) {
		while (i < y->len && y->in[i] != '\n')
			i++;
		if (i >= y->len)
			return NULL;
		i++;
	}
	size_t e = i;
	while (e < y->len && y->in[e] != '\n' && y->in[e] != '\r')
		e++;
	*len = (int)(e - i);
	return (const char *)y->in + i;
}

static int indent_of(const char *t, int n)
{
	int i = 0;
	while (i < n && t[i] == ' ')
		i++;
	return i;
}

static int blank_or_comment(const char *t, int n)
{
	int i = indent_of(t, n);
	return i == n || t[i] == '#';
}

/* The nearest line before l that holds YAML (not blank, not a comment), or -1. */
static int line_before(const yparse *y, int l)
{
	int n;
	const char *t;
	while (--l >= 0)
		if ((t = input_line(y, l, &n)) && !blank_or_comment(t, n))
			return l;
	return -1;
}

/* What a syntax error at line l, column col (0-based) probably means, when the cause is the
 * layout: a value holding ': ', or a line indented deeper than a `key: value` above it (it
 * then reads as more of that value), often because that line above lost its indentation.
 * Empty when nothing fits. */
static void layout_hint(const yparse *y, int l, int col, char *buf, int len)
{
	int nl, np, nq;
	const char *tl = input_line(y, l, &nl), *tp, *tq;
	buf[0] = 0;
	if (!tl)
		return;
	int il = indent_of(tl, nl);
	/* key: a: b on one line */
	for (int i = il; i < col && i + 1 < nl; i++)
		if (tl[i] == ':' && tl[i + 1] == ' ' && col > i + 1 && col < nl && tl[col] == ':') {
			snprintf(buf, len, " (a plain value cannot hold ': ': for a mapping inside a "
				 "mapping write it in braces, {%.*s}, or on the lines below, indented; "
				 "for text, quote it)", (int)(nl - i - 2 > 60 ? 60 : nl - i - 2),
				 tl + i + 2);
			return;
		}
	int p = line_before(y, l);
	if (p < 0 || !(tp = input_line(y, p, &np)))
		return;
	int ip = indent_of(tp, np);
	if (il <= ip)
		return;
	/* line p: `key: value` with a plain value on the line (not a block opener, not a
	 * flow collection that could go on) */
	int k = ip + (np > ip + 1 && tp[ip] == '-' && tp[ip + 1] == ' ' ? 2 : 0), c = -1;
	for (int i = k; i + 1 < np && c < 0; i++)
		if (tp[i] == ':' && tp[i + 1] == ' ')
			c = i;
	if (c < 0)
		return;
	int v = c + 1;
	while (v < np && tp[v] == ' ')
		v++;
	int e = np;
	while (e > v && tp[e - 1] == ' ')
		e--;
	/* a flow collection counts when it closes on its line */
	int flow = v < np && strchr("[{", tp[v]) && e > v && strchr("]}", tp[e - 1]);
	if (v >= np || (!flow && strchr("#[{|>&*!", tp[v])))
		return;
	int q = line_before(y, p), iq = -1;
	if (q >= 0 && (tq = input_line(y, q, &nq)))
		iq = indent_of(tq, nq);
	if (iq == il && ip < il)
		snprintf(buf, len, " (line %d, '%.*s', is indented less than the lines around it: it "
			 "ends the mapping they are in, and line %d, indented deeper, cannot follow "
			 "it; line %d probably lost its indentation: indent it by %d like its "
			 "neighbours)", p + 1, c - k > 40 ? 40 : c - k, tp + k, l + 1, p + 1, il);
	else if (!flow)
		snprintf(buf, len, " (line %d is indented deeper than '%.*s' on line %d, so it reads "
			 "as more of that key's value; to make it another key of the same mapping, "
			 "indent it like '%.*s', by %d)", l + 1, c - k > 40 ? 40 : c - k, tp + k,
			 p + 1, c - k > 40 ? 40 : c - k, tp + k, k);
}

static int yaml_next(yparse *y, yaml_event_t *ev)
{
	if (yaml_parser_parse(&y->p, ev))
		return 0;
	y->failed = 1;
	const yaml_parser_t *p = &y->p;
	if (p->error == YAML_READER_ERROR) {
		/* the reader knows only the byte offset, not the mark */
		int line, col;
		where_offset(y, p->problem_offset, &line, &col);
		if (p->problem_value >= 0)
			vm_diag_add(y->d, "%s:%d:%d: error: YAML input: %s (0x%02x); the file "
				    "must be UTF-8 text", y->file, line, col,
				    p->problem ? p->problem : "unreadable", p->problem_value);
		else
			vm_diag_add(y->d, "%s:%d:%d: error: YAML input: %s", y->file, line, col,
				    p->problem ? p->problem : "unreadable");
		return -1;
	}
	if (p->error == YAML_MEMORY_ERROR) {
		vm_diag_add(y->d, "%s: error: out of memory parsing the YAML", y->file);
		return -1;
	}
	char hint[512];
	layout_hint(y, (int)p->problem_mark.line, (int)p->problem_mark.column, hint, sizeof hint);
	vm_diag_add(y->d, "%s:%zu:%zu: error: YAML syntax: %s%s%s%s", y->file,
		    p->problem_mark.line + 1, p->problem_mark.column + 1,
		    p->problem ? p->problem : "malformed YAML", p->context ? " " : "",
		    p->context ? p->context : "", hint);
	return -1;
}

/* Keys of one map while it is parsed: an open-addressing set of indices into the map's
 * entries, so that a map of 200,000 keys finds its duplicates in linear time. Small maps
 * (every real one) are scanned instead. */
typedef struct keyset {
	int *slot; /* entry index + 1; 0 = free */
	size_t cap;
} keyset;

#define KEYSET_FROM 16

static uint64_t key_hash(const char *s)
{
	return vm_hash64(s, strlen(s), VM_HASH64_INIT);
}

/* Insert entry i of map (whose key is set); 1 if the key was there already, -1 out of
 * memory. */
static int keyset_add(keyset *ks, const vm_node *map, int i)
{
	if (2 * (size_t)map->nkid >= ks->cap) { /* rehash at half load */
		size_t cap = ks->cap ? 2 * ks->cap : 64;
		int *slot = calloc(cap, sizeof(int));
		if (!slot)
			return -1;
		free(ks->slot);
		ks->slot = slot;
		ks->cap = cap;
		for (int j = 0; j < i; j++)
			if (keyset_add(ks, map, j) < 0)
				return -1;
	}
	const char *key = map->kid[i]->key;
	for (size_t h = key_hash(key) & (ks->cap - 1);; h = (h + 1) & (ks->cap - 1)) {
		int e = ks->slot[h];
		if (!e) {
			ks->slot[h] = i + 1;
			return 0;
		}
		if (!strcmp(map->kid[e - 1]->key, key))
			return 1;
	}
}

/* Is the key of the map's last entry a duplicate? */
static int last_key_repeated(keyset *ks, const vm_node *map)
{
	int i = map->nkid - 1;
	if (map->nkid < KEYSET_FROM) {
		for (int j = 0; j < i; j++)
			if (!strcmp(map->kid[j]->key, map->kid[i]->key))
				return 1;
		return 0;
	}
	return keyset_add(ks, map, i);
}

static void oom(yparse *y, int line, int col)
{
	vm_diag_add(y->d, "%s:%d:%d: error: out of memory parsing the YAML", y->file, line, col);
	y->failed = 1;
}

static vm_node *parse_node(yparse *y, yaml_event_t *ev, int depth);

/* The entries of the list or map n, up to its end event. */
static int parse_entries(yparse *y, vm_node *n, int depth)
{
	keyset ks = {0};
	int rc = -1;
	for (;;) {
		yaml_event_t e;
		if (yaml_next(y, &e))
			goto out;
		int line = (int)e.start_mark.line + 1, col = (int)e.start_mark.column + 1;
		if (e.type == YAML_SEQUENCE_END_EVENT || e.type == YAML_MAPPING_END_EVENT) {
			yaml_event_delete(&e);
			rc = 0;
			goto out;
		}
		char *key = NULL;
		if (n->type == VM_N_MAP) {
			if (e.type != YAML_SCALAR_EVENT) {
				vm_diag_add(y->d, "%s:%d:%d: error: a mapping key must be a plain "
					    "scalar", y->file, line, col);
				y->failed = 1;
				yaml_event_delete(&e);
				goto out;
			}
			key = strdup((const char *)e.data.scalar.value);
			yaml_event_delete(&e);
			if (!key) {
				oom(y, line, col);
				goto out;
			}
			if (yaml_next(y, &e)) {
				free(key);
				goto out;
			}
		}
		vm_node *v = parse_node(y, &e, depth + 1);
		if (!v) {
			free(key);
			goto out;
		}
		v->key = key;
		v->kline = key ? line : 0;
		v->kcol = key ? col : 0;
		if (vm_seq_append(n, v)) {
			vm_node_free(v);
			oom(y, line, col);
			goto out;
		}
		if (key) {
			int dup = last_key_repeated(&ks, n);
			if (dup < 0) {
				oom(y, line, col);
				goto out;
			}
			if (dup) { /* say so and read on: later errors are reported too */
				vm_diag_add(y->d, "%s:%d:%d: error: duplicate key '%s'", y->file,
					    line, col, key);
				y->failed = 1;
			}
		}
	}
out:
	free(ks.slot);
	return rc;
}

/* Build the node whose first event is ev (consumed); depth 1 is the document's root. */
static vm_node *parse_node(yparse *y, yaml_event_t *ev, int depth)
{
	int line = (int)ev->start_mark.line + 1, col = (int)ev->start_mark.column + 1;
	vm_node *n = NULL;
	switch (ev->type) {
	case YAML_SCALAR_EVENT:
		n = node_new(VM_N_SCALAR, y->file, line, col);
		if (n)
			n->text = strdup((const char *)ev->data.scalar.value);
		if (!n || !n->text) {
			vm_node_free(n);
			oom(y, line, col);
			n = NULL;
		} else {
			n->quoted = ev->data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
				    ev->data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
		}
		yaml_event_delete(ev);
		return n;
	case YAML_ALIAS_EVENT:
		vm_diag_add(y->d, "%s:%d:%d: error: YAML aliases (*name) are not supported; "
			    "write the value out", y->file, line, col);
		y->failed = 1;
		yaml_event_delete(ev);
		return NULL;
	case YAML_SEQUENCE_START_EVENT:
	case YAML_MAPPING_START_EVENT: {
		int type = ev->type == YAML_MAPPING_START_EVENT ? VM_N_MAP : VM_N_SEQ;
		yaml_event_delete(ev);
		/* the tree is built (and freed, cloned, printed) recursively: bound the depth
		 * before a hostile file exhausts the stack */
		if (depth > VM_YAML_MAX_DEPTH) {
			vm_diag_add(y->d, "%s:%d:%d: error: YAML nesting deeper than %d levels",
				    y->file, line, col, VM_YAML_MAX_DEPTH);
			y->failed = 1;
			return NULL;
		}
		n = node_new(type, y->file, line, col);
		if (!n) {
			oom(y, line, col);
			return NULL;
		}
		if (parse_entries(y, n, depth)) {
			vm_node_free(n);
			return NULL;
		}
		return n;
	}
	default:
		yaml_event_delete(ev);
		vm_diag_add(y->d, "%s:%d:%d: error: unexpected YAML event", y->file, line, col);
		y->failed = 1;
		return NULL;
	}
}

vm_node *vm_node_parse(const char *file, const char *text, vm_diag *d)
{
	yparse y = {.file = file, .d = d};
	char *buf = NULL;
	if (text) {
		y.in = (const unsigned char *)text;
		y.len = strlen(text);
	} else {
		char err[512];
		buf = vm_read_input(file, VM_YAML_MAX_BYTES, &y.len, err, sizeof err);
		if (!buf) {
			vm_diag_add(d, "%s: error: %s", file, err);
			return NULL;
		}
		y.in = (const unsigned char *)buf;
	}
	if (y.len > VM_YAML_MAX_BYTES) {
		vm_diag_add(d, "%s: error: the YAML text has %zu bytes; at most %u are read", file,
			    y.len, VM_YAML_MAX_BYTES);
		free(buf);
		return NULL;
	}
	if (!yaml_parser_initialize(&y.p)) { /* its buffers are all it allocates */
		vm_diag_add(d, "%s: error: out of memory to start the YAML parser", file);
		free(buf);
		return NULL;
	}
	/* the whole length: a NUL in the file is an error at its place, not the end */
	yaml_parser_set_input_string(&y.p, y.in, y.len);
	vm_node *root = NULL;
	yaml_event_t ev;
	/* stream start, document start, node, document end */
	while (!yaml_next(&y, &ev)) {
		yaml_event_type_t t = ev.type;
		if (t == YAML_STREAM_END_EVENT) {
			yaml_event_delete(&ev);
			break;
		}
		if (t == YAML_STREAM_START_EVENT || t == YAML_DOCUMENT_START_EVENT ||
		    t == YAML_DOCUMENT_END_EVENT) {
			yaml_event_delete(&ev);
			continue;
		}
		if (root) {
			vm_diag_add(d, "%s:%zu:%zu: error: more than one YAML document", file,
				    ev.start_mark.line + 1, ev.start_mark.column + 1);
			yaml_event_delete(&ev);
			y.failed = 1;
			break;
		}
		root = parse_node(&y, &ev, 1);
		if (!root)
			break;
	}
	yaml_parser_delete(&y.p);
	free(buf);
	if (y.failed) {
		vm_node_free(root);
		return NULL;
	}
	if (!root)
		root = node_new(VM_N_MAP, file, 1, 1);
	if (!root)
		vm_diag_add(d, "%s: error: out of memory parsing the YAML", file);
	return root;
}

/* ---- paths ---- */
static int set_path(vm_node *root, const char *path, vm_node *val, char *err, int errlen)
{
	char buf[VM_KEY_PATH_MAX + 1];
	if (!vm_key_path_ok(path, err, errlen))
		return -1;
	snprintf(buf, sizeof buf, "%s", path);
	vm_node *cur = root;
	char *save = NULL, *tok = strtok_r(buf, ".", &save);
	while (tok) {
		char *next = strtok_r(NULL, ".", &save);
		if (cur->type == VM_N_SEQ) {
			char *end;
			long i = strtol(tok, &end, 10);
			if (*end || !isdigit((unsigned char)tok[0]) || i < 0 || i >= cur->nkid) {
				snprintf(err, errlen, "'%s': no list entry '%s' (the list has %d)",
					 path, tok, cur->nkid);
				return -1;
			}
			if (!next) {
				vm_node_free(cur->kid[i]);
				cur->kid[i] = val;
				return 0;
			}
			cur = cur->kid[i];
		} else if (cur->type == VM_N_MAP) {
			if (!next) {
				if (!vm_map_set(cur, tok, val))
					return 0;
				snprintf(err, errlen, "'%s': out of memory", path);
				return 1; /* val is freed */
			}
			vm_node *k = vm_map_get(cur, tok);
			if (!k) {
				/* a section the file leaves to its defaults: start it empty (the
				 * schema check still judges the key) */
				k = node_new(VM_N_MAP, val->file, val->line, val->col);
				if (!k || vm_map_set(cur, tok, k)) {
					snprintf(err, errlen, "'%s': out of memory", path);
					return -1;
				}
			}
			cur = k;
		} else {
			snprintf(err, errlen, "'%s': '%s' is a scalar, it has no keys", path,
				 cur->key ? cur->key : tok);
			return -1;
		}
		tok = next;
	}
	snprintf(err, errlen, "empty key path");
	return -1;
}

/* takes val in every case: on failure it is freed */
int vm_node_set_path(vm_node *root, const char *path, vm_node *val, char *err, int errlen)
{
	if (!val) { /* the value could not be made */
		snprintf(err, errlen, "'%s': out of memory", path);
		return -1;
	}
	int rc = set_path(root, path, val, err, errlen);
	if (rc < 0)
		vm_node_free(val);
	return rc ? -1 : 0; /* 1: val was freed already */
}

/* ---- emitting ---- */
int vm_scalar_plain(const char *s)
{
	if (!*s)
		return 0;
	for (const char *p = s; *p; p++)
		if (!(isalnum((unsigned char)*p) || strchr("_.+-/", *p)))
			return 0;
	return 1;
}

static void emit_scalar(FILE *f, const vm_node *n)
{
	if (!n->quoted && vm_scalar_plain(n->text)) {
		fputs(n->text, f);
		return;
	}
	/* double-quoted, every control character escaped: reads back to the same text */
	fputc('"', f);
	for (const char *p = n->text; *p; p++) {
		unsigned char c = (unsigned char)*p;
		if (c == '"' || c == '\\')
			fprintf(f, "\\%c", c);
		else if (c == '\n')
			fputs("\\n", f);
		else if (c == '\t')
			fputs("\\t", f);
		else if (c < 32 || c == 127)
			fprintf(f, "\\x%02x", c);
		else
			fputc(c, f);
	}
	fputc('"', f);
}

static int all_scalars(const vm_node *n)
{
	for (int i = 0; i < n->nkid; i++)
		if (n->kid[i]->type != VM_N_SCALAR)
			return 0;
	return 1;
}

static void emit_flow(FILE *f, const vm_node *n)
{
	if (n->type == VM_N_SCALAR) {
		emit_scalar(f, n);
		return;
	}
	fputc(n->type == VM_N_SEQ ? '[' : '{', f);
	for (int i = 0; i < n->nkid; i++) {
		if (i)
			fputs(", ", f);
		if (n->type == VM_N_MAP)
			fprintf(f, "%s: ", n->kid[i]->key);
		emit_flow(f, n->kid[i]);
	}
	fputc(n->type == VM_N_SEQ ? ']' : '}', f);
}

char *vm_node_flow(const vm_node *n)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	if (!f)
		return NULL;
	emit_flow(f, n);
	/* a stream that could not grow holds part of the text: none is returned */
	if (ferror(f) | fclose(f)) {
		free(buf);
		return NULL;
	}
	return buf;
}

/* Block style with flow style for lists of scalars and for maps of scalars inside lists
 * (one plugin per line), which reads like the files users write. */
static int emits_inline(const vm_node *n)
{
	return n->type == VM_N_SCALAR || (n->type != VM_N_MAP && all_scalars(n)) || !n->nkid;
}

void vm_node_emit(FILE *f, const vm_node *n, int indent)
{
	if (emits_inline(n)) {
		emit_flow(f, n);
		fputc('\n', f);
		return;
	}
	if (n->type == VM_N_SEQ) {
		fputc('\n', f);
		for (int i = 0; i < n->nkid; i++) {
			fprintf(f, "%*s- ", indent, "");
			const vm_node *k = n->kid[i];
			if (k->type == VM_N_MAP && all_scalars(k)) {
				emit_flow(f, k);
				fputc('\n', f);
			} else {
				vm_node_emit(f, k, indent + 2);
			}
		}
		return;
	}
	if (indent)
		fputc('\n', f);
	for (int i = 0; i < n->nkid; i++) {
		fprintf(f, "%*s%s:%s", indent, "", n->kid[i]->key,
			emits_inline(n->kid[i]) ? " " : "");
		vm_node_emit(f, n->kid[i], indent + 2);
	}
}
