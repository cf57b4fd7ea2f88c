/* The streaming JSON reader of json_in.h: RFC 8259 syntax, a window over a file or the
 * whole input in memory, one byte of lookahead, no recursion. */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "json_in.h"

void vm_jin_mem(vm_jin *j, const char *data, size_t len, char *err, int errlen)
{
	j->f = NULL;
	j->buf = (const unsigned char *)data;
	j->pos = 0;
	j->lim = len;
	j->off = 0;
	j->line = j->col = 1;
	j->err = err;
	j->errlen = errlen;
	j->failed = 0;
}

void vm_jin_file(vm_jin *j, FILE *f, char *err, int errlen)
{
	vm_jin_mem(j, NULL, 0, err, errlen);
	j->f = f;
	j->buf = j->win;
}

static int refill(vm_jin *j)
{
	if (!j->f)
		return -1;
	j->off += (long long)j->lim;
	j->pos = 0;
	j->lim = fread(j->win, 1, sizeof j->win, j->f);
	return j->lim ? 0 : -1;
}

/* The next byte (-1 at the end), not taken. */
static inline int peek(vm_jin *j)
{
	if (j->pos == j->lim && refill(j))
		return -1;
	return j->buf[j->pos];
}

static inline void take(vm_jin *j)
{
	unsigned char c = j->buf[j->pos++];
	if (c == '\n') {
		j->line++;
		j->col = 1;
	} else if ((c & 0xc0) != 0x80) { /* a UTF-8 continuation byte is no new column */
		j->col++;
	}
}

/* Skip white space; the next byte. */
static int ws(vm_jin *j)
{
	for (;;) {
		int c = peek(j);
		if (c != ' ' && c != '\t' && c != '\n' && c != '\r')
			return c;
		take(j);
	}
}

static void mark_now(const vm_jin *j, vm_jmark *m)
{
	m->off = j->off + (long long)j->pos;
	m->line = j->line;
	m->col = j->col;
}

void vm_jin_here(vm_jin *j, vm_jmark *m)
{
	ws(j);
	mark_now(j, m);
}

static int vfail(vm_jin *j, const vm_jmark *m, const char *fmt, va_list ap)
{
	if (j->failed)
		return -1;
	int k = m ? snprintf(j->err, j->errlen, "%d:%d: ", m->line, m->col) : 0;
	if (k >= 0 && k < j->errlen)
		vsnprintf(j->err + k, j->errlen - k, fmt, ap);
	j->failed = 1;
	return -1;
}

int vm_jin_fail(vm_jin *j, const vm_jmark *m, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vfail(j, m, fmt, ap);
	va_end(ap);
	return -1;
}

/* An error at the next byte. */
static int __attribute__((format(printf, 2, 3))) fail_here(vm_jin *j, const char *fmt, ...)
{
	vm_jmark here;
	mark_now(j, &here);
	va_list ap;
	va_start(ap, fmt);
	vfail(j, &here, fmt, ap);
	va_end(ap);
	return -1;
}

int vm_jin_seek(vm_jin *j, const vm_jmark *m)
{
	if (j->f) {
		if (fseeko(j->f, (off_t)m->off, SEEK_SET))
			return vm_jin_fail(j, m, "cannot seek in the file");
		j->off = m->off;
		j->pos = j->lim = 0;
	} else {
		j->pos = (size_t)m->off;
	}
	j->line = m->line;
	j->col = m->col;
	return 0;
}

/* "expected WHAT" at the next byte c, naming what is there instead. */
static int unexpected(vm_jin *j, int c, const char *what)
{
	if (c < 0)
		return fail_here(j, "malformed JSON: the input ends where %s was expected",
				   what);
	if (c == 0)
		return fail_here(j, "a NUL byte in a JSON file");
	if (c < 0x20 || c > 0x7e)
		return fail_here(j, "malformed JSON: expected %s, found byte 0x%02x", what,
				   c);
	return fail_here(j, "malformed JSON: expected %s, found '%c'", what, c);
}

static int hexval(int c)
{
	return c >= '0' && c <= '9' ? c - '0'
	       : c >= 'a' && c <= 'f' ? c - 'a' + 10
	       : c >= 'A' && c <= 'F' ? c - 'A' + 10
				      : -1;
}

/* A string at '"': into out (len bytes with its NUL; longer strings are cut, non-ASCII
 * escapes become 0xff, so neither can equal an ASCII key), or skipped when out is NULL. */
static int string(vm_jin *j, char *out, int len)
{
	vm_jmark open;
	vm_jin_here(j, &open);
	take(j);
	int k = 0;
	for (;;) {
		int c = peek(j);
		if (c < 0)
			return vm_jin_fail(j, &open, "malformed JSON: a string that never ends");
		if (c == 0)
			return fail_here(j, "a NUL byte in a JSON file");
		if (c < 0x20)
			return fail_here(j, "malformed JSON: control character 0x%02x in "
				           "a string (write it as \\u%04x)", c, c);
		take(j);
		if (c == '"')
			break;
		if (c == '\\') {
			int e = peek(j);
			const char *esc = "\"\\/bfnrt", *dec = "\"\\/\b\f\n\r\t", *p;
			if (e > 0 && (p = strchr(esc, e))) {
				take(j);
				c = dec[p - esc];
			} else if (e == 'u') {
				take(j);
				int u = 0;
				for (int h = 0; h < 4; h++) {
					int v = hexval(peek(j));
					if (v < 0)
						return fail_here(j, "malformed JSON: \\u needs "
								   "four hex digits");
					take(j);
					u = 16 * u + v;
				}
				c = u && u < 0x80 ? u : 0xff;
			} else {
				return fail_here(j, "malformed JSON: unknown escape in a "
						   "string");
			}
		}
		if (out && k < len - 1)
			out[k++] = (char)c;
	}
	if (out)
		out[k] = 0;
	return 0;
}

/* -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)? */
static int number_ok(const char *s)
{
	if (*s == '-')
		s++;
	if (*s == '0')
		s++;
	else if (*s >= '1' && *s <= '9')
		while (*s >= '0' && *s <= '9')
			s++;
	else
		return 0;
	if (*s == '.') {
		if (!(*++s >= '0' && *s <= '9'))
			return 0;
		while (*s >= '0' && *s <= '9')
			s++;
	}
	if (*s == 'e' || *s == 'E') {
		s++;
		if (*s == '+' || *s == '-')
			s++;
		if (!(*s >= '0' && *s <= '9'))
			return 0;
		while (*s >= '0' && *s <= '9')
			s++;
	}
	return !*s;
}

/* A number at its first byte; *x = its value (inf beyond the doubles) if x. */
static int number(vm_jin *j, double *x)
{
	char buf[VM_JSON_MAX_NUMBER + 1];
	vm_jmark at;
	vm_jin_here(j, &at);
	int k = 0, c;
	while ((c = peek(j)) >= 0 && ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' ||
				      c == 'e' || c == 'E')) {
		if (k == VM_JSON_MAX_NUMBER)
			return vm_jin_fail(j, &at, "a number longer than %d characters",
					   VM_JSON_MAX_NUMBER);
		buf[k++] = (char)c;
		take(j);
	}
	buf[k] = 0;
	if (!number_ok(buf))
		return vm_jin_fail(j, &at, "malformed JSON: '%s' is not a number", buf);
	if (x)
		*x = strtod(buf, NULL); /* JSON numbers are what strtod reads in the C locale */
	return 0;
}

static int literal(vm_jin *j, const char *word)
{
	vm_jmark at;
	vm_jin_here(j, &at);
	for (const char *p = word; *p; p++) {
		if (peek(j) != *p)
			return vm_jin_fail(j, &at, "malformed JSON: expected a value (a number, "
					   "string, [...], {...}, true, false or null)");
		take(j);
	}
	return 0;
}

static char type_of(int c)
{
	return c == '{' || c == '[' || c == '"' || c == 't' || c == 'f' || c == 'n' ? (char)c
	       : c == '-' || (c >= '0' && c <= '9')				 ? '0'
										 : 0;
}

/* One value, iteratively (a hostile file may nest 1e5 deep). With keys, the root must be
 * the value scanned, and its object's keys named in keys[] are described in top[]. */
static int scan(vm_jin *j, const char *const *keys, int nkeys, vm_jtop *top, char *root)
{
	struct {
		char close;
		long long n;
		vm_jmark at;
	} st[VM_JSON_MAX_DEPTH + 1];
	int depth = 0, c;
	vm_jtop *t = NULL;
	char key[64];
value:
	c = ws(j);
	if (depth)
		st[depth].n++;
	if (!depth && root)
		*root = type_of(c);
	if (depth == 1 && t) {
		t->type = type_of(c);
		vm_jin_here(j, &t->at);
	}
	switch (type_of(c)) {
	case '{':
	case '[':
		if (depth == VM_JSON_MAX_DEPTH)
			return fail_here(j, "JSON nesting deeper than %d levels",
					   VM_JSON_MAX_DEPTH);
		depth++;
		st[depth].close = c == '{' ? '}' : ']';
		st[depth].n = 0;
		vm_jin_here(j, &st[depth].at);
		take(j);
		if (ws(j) == st[depth].close) {
			take(j);
			goto close;
		}
		if (c == '{')
			goto key;
		goto value;
	case '"':
		if (string(j, NULL, 0))
			return -1;
		break;
	case '0':
		if (number(j, NULL))
			return -1;
		break;
	case 't':
	case 'f':
	case 'n':
		if (literal(j, c == 't' ? "true" : c == 'f' ? "false" : "null"))
			return -1;
		break;
	default:
		if (c < 0 && !depth && keys)
			return fail_here(j, "malformed JSON: no JSON value (the input is "
					   "empty)");
		return unexpected(j, c, "a value (a number, string, [...], {...}, true, false "
				  "or null)");
	}
after:
	c = ws(j);
	if (!depth) {
		if (keys && c >= 0)
			return unexpected(j, c, "the end of the input after the JSON value");
		return 0;
	}
	if (c == ',') {
		take(j);
		if (st[depth].close == '}')
			goto key;
		goto value;
	}
	if (c == st[depth].close) {
		take(j);
		goto close;
	}
	if (c < 0)
		return vm_jin_fail(j, &st[depth].at, "malformed JSON: this %s is never closed",
				   st[depth].close == '}' ? "{" : "[");
	return unexpected(j, c, st[depth].close == '}' ? "',' or '}' after an object member"
						      : "',' or ']' after an array element");
close:
	if (t && depth == 3 && st[2].close == ']' && st[3].close == ']' && st[3].n > t->maxsub) {
		t->maxsub = st[3].n;
		t->maxsub_i = st[2].n - 1;
		t->maxsub_at = st[3].at;
	}
	if (t && depth == 2)
		t->n = st[2].n;
	depth--;
	goto after;
key:
	c = ws(j);
	if (c != '"')
		return unexpected(j, c, "a \"key\" string");
	if (keys && depth == 1) { /* a key of the root: is it one to describe? */
		vm_jmark km;
		vm_jin_here(j, &km);
		if (string(j, key, sizeof key))
			return -1;
		int k;
		for (k = 0; k < nkeys && strcmp(keys[k], key); k++)
			;
		t = NULL;
		if (k < nkeys) {
			t = &top[k];
			if (t->present)
				return vm_jin_fail(j, &km, "'%s' is given twice (first on line %d)",
						   key, t->key.line);
			memset(t, 0, sizeof *t);
			t->present = 1;
			t->key = km;
		}
	} else if (string(j, NULL, 0)) {
		return -1;
	}
	c = ws(j);
	if (c != ':')
		return unexpected(j, c, "':' after the key");
	take(j);
	goto value;
}

int vm_jin_scan(vm_jin *j, const char *const *keys, int nkeys, vm_jtop *top, char *root)
{
	memset(top, 0, nkeys * sizeof *top);
	*root = 0;
	return scan(j, keys, nkeys, top, root);
}

int vm_jin_skip(vm_jin *j)
{
	return scan(j, NULL, 0, NULL, NULL);
}

int vm_jin_array(vm_jin *j)
{
	if (ws(j) != '[')
		return -1;
	take(j);
	return 0;
}

int vm_jin_object(vm_jin *j)
{
	if (ws(j) != '{')
		return -1;
	take(j);
	return 0;
}

int vm_jin_more(vm_jin *j)
{
	int c = ws(j);
	if (c == ']') {
		take(j);
		return 0;
	}
	if (c == ',')
		take(j);
	return 1;
}

int vm_jin_num(vm_jin *j, double *x)
{
	if (type_of(ws(j)) != '0')
		return -1;
	return number(j, x);
}

int vm_jin_bool(vm_jin *j, int *b)
{
	int c = ws(j);
	if (c != 't' && c != 'f')
		return -1;
	*b = c == 't';
	return literal(j, *b ? "true" : "false");
}

int vm_jin_key(vm_jin *j, char *key, int len, vm_jmark *at)
{
	int c = ws(j);
	if (c == '}') {
		take(j);
		return 0;
	}
	if (c == ',') {
		take(j);
		c = ws(j);
	}
	mark_now(j, at);
	if (c != '"' || string(j, key, len))
		return -1;
	if (ws(j) != ':')
		return -1;
	take(j);
	return 1;
}
