/* Delimited tables with RFC 4180 quoting: sweep.tsv (tabs) and results.csv (commas).
 * Whatever a label, case name or value holds (the separator, quotes, newlines), the
 * writer quotes it and the reader gives it back byte for byte. */
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

static void field(FILE *f, const char *s, char sep, int lone)
{
	char special[] = {sep, '"', '\n', '\r', 0};
	if (!s[strcspn(s, special)] && (*s || !lone)) {
		fputs(s, f);
		return;
	}
	/* quoted; an empty lone field too, else its row would read as a blank line */
	fputc('"', f);
	for (; *s; s++) {
		if (*s == '"')
			fputc('"', f);
		fputc(*s, f);
	}
	fputc('"', f);
}

void vm_table_row(FILE *f, const char *const *fields, int n, char sep)
{
	for (int i = 0; i < n; i++) {
		if (i)
			fputc(sep, f);
		field(f, fields[i], sep, n == 1);
	}
	fputc('\n', f);
}

/* a growing byte string */
typedef struct buf {
	char *s;
	size_t n, cap;
} buf;

static int put(buf *b, char c)
{
	if (b->n + 1 >= b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 64;
		char *s = realloc(b->s, cap);
		if (!s)
			return -1;
		b->s = s;
		b->cap = cap;
	}
	b->s[b->n++] = c;
	b->s[b->n] = 0;
	return 0;
}

/* append one field (taken) to the row being read */
static int push(char ***row, int *n, int *cap, buf *b)
{
	if (*n == *cap) {
		int c = *cap ? 2 * *cap : 8;
		char **r = realloc(*row, (size_t)c * sizeof(char *));
		if (!r)
			return -1;
		*row = r;
		*cap = c;
	}
	(*row)[(*n)++] = b->s ? b->s : strdup("");
	memset(b, 0, sizeof *b);
	return (*row)[*n - 1] ? 0 : -1;
}

int vm_table_parse(const char *text, size_t len, char sep, vm_table *t, char *err, int errlen)
{
	memset(t, 0, sizeof *t);
	size_t i = 0, cap = 0;
	int line = 1;
	buf b = {0};
	char **row = NULL;
	int nrow = 0, rowcap = 0;
	while (i < len) {
		int start = line; /* the row's first line, for messages */
		nrow = 0;
		if (text[i] == '\n' || (text[i] == '\r' && i + 1 < len && text[i + 1] == '\n')) {
			i += text[i] == '\r' ? 2 : 1; /* a blank line: no row */
			line++;
			continue;
		}
		for (;;) { /* one field per turn */
			if (i < len && text[i] == '"') {
				for (i++;; i++) {
					if (i >= len) {
						snprintf(err, errlen, "line %d: a quoted field is not closed",
							 start);
						goto fail;
					}
					if (text[i] == '"' && (i + 1 >= len || text[i + 1] != '"'))
						break;
					if (text[i] == '"')
						i++; /* "" is one quote */
					if (!text[i]) {
						snprintf(err, errlen, "line %d: a NUL byte", line);
						goto fail;
					}
					line += text[i] == '\n';
					if (put(&b, text[i]))
						goto nomem;
				}
				i++; /* the closing quote */
				if (i < len && text[i] != sep && text[i] != '\n' &&
				    !(text[i] == '\r' && i + 1 < len && text[i + 1] == '\n')) {
					snprintf(err, errlen,
						 "line %d: '%c' after a closing quote (expected the "
						 "separator or the end of the line)", line, text[i]);
					goto fail;
				}
			} else {
				while (i < len && text[i] != sep && text[i] != '\n' &&
				       !(text[i] == '\r' && i + 1 < len && text[i + 1] == '\n')) {
					if (!text[i]) {
						snprintf(err, errlen, "line %d: a NUL byte", line);
						goto fail;
					}
					if (put(&b, text[i++]))
						goto nomem;
				}
			}
			if (push(&row, &nrow, &rowcap, &b))
				goto nomem;
			if (i < len && text[i] == sep) {
				i++;
				continue;
			}
			if (i < len) /* the end of the line: LF or CR LF */
				i += text[i] == '\r' ? 2 : 1;
			line++;
			break;
		}
		if (!t->rows)
			t->cols = nrow;
		if (nrow != t->cols) {
			snprintf(err, errlen, "line %d: %d fields, the header has %d", start, nrow,
				 t->cols);
			goto fail;
		}
		if ((size_t)(t->rows + 1) * (size_t)t->cols > cap) {
			size_t c = cap ? 2 * cap : (size_t)t->cols * 16;
			char **cell = realloc(t->cell, c * sizeof(char *));
			if (!cell)
				goto nomem;
			t->cell = cell;
			cap = c;
		}
		memcpy(t->cell + (size_t)t->rows * t->cols, row, (size_t)nrow * sizeof(char *));
		t->rows++;
		nrow = 0;
	}
	free(row);
	return 0;
nomem:
	snprintf(err, errlen, "line %d: out of memory", line);
fail:
	for (int k = 0; k < nrow; k++)
		free(row[k]);
	free(row);
	free(b.s);
	vm_table_free(t);
	return -1;
}

void vm_table_free(vm_table *t)
{
	for (long k = 0; k < (long)t->rows * t->cols; k++)
		free(t->cell[k]);
	free(t->cell);
	memset(t, 0, sizeof *t);
}
