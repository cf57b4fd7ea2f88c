/* A small streaming JSON reader for state files (json_in.c). A state of 1e7 vertices is
 * ~800 MB of text; a tree of it (cJSON: ~80 bytes per number) took 4.7 GB. This reader
 * holds a 64 kB window of the input and nothing else, so a load costs the mesh it builds:
 * one pass validates the syntax and counts the top-level arrays, a second seeks to each
 * value and reads it straight into the mesh. Every error says where it is ("LINE:COL: "). */
#ifndef VMFLOW_JSON_IN_H
#define VMFLOW_JSON_IN_H

#include <stdio.h>

#define VM_JSON_MAX_DEPTH 16 /* a state needs 3 */
#define VM_JSON_MAX_NUMBER 64 /* characters of one number (%.17g writes at most 24) */

typedef struct vm_jmark {
	long long off;
	int line, col;
} vm_jmark;

typedef struct vm_jin {
	FILE *f;                  /* NULL: the whole input is in buf */
	const unsigned char *buf; /* the input, or the window of it */
	size_t pos, lim;          /* next byte, end of the bytes in buf */
	long long off;            /* input offset of buf[0] */
	int line, col;            /* of buf[pos]; columns count characters */
	char *err;                /* the first error, "LINE:COL: message" */
	int errlen, failed;
	unsigned char win[1 << 16];
} vm_jin;

/* What the first pass found for one key of the root object. */
typedef struct vm_jtop {
	int present;
	char type;          /* '{', '[', '"', '0' (a number), 't', 'f', 'n' */
	vm_jmark key, at;   /* where its key and its value start */
	long long n;        /* elements of an array (members of an object) */
	long long maxsub;   /* the most elements of an array among those elements */
	long long maxsub_i; /* the first element that has them */
	vm_jmark maxsub_at;
} vm_jtop;

void vm_jin_mem(vm_jin *j, const char *data, size_t len, char *err, int errlen);
void vm_jin_file(vm_jin *j, FILE *f, char *err, int errlen);

/* Pass 1: the whole input must be one JSON value, nested at most VM_JSON_MAX_DEPTH deep.
 * For the root object's keys named in keys[], top[k] says what was found (a key given
 * twice is an error). *root is the root value's type. 0, or -1 with the error set. */
int vm_jin_scan(vm_jin *j, const char *const *keys, int nkeys, vm_jtop *top, char *root);

/* Pass 2, on input that pass 1 accepted (but that may have changed since: every reader
 * checks what it gets). */
int vm_jin_seek(vm_jin *j, const vm_jmark *m);
void vm_jin_here(vm_jin *j, vm_jmark *m); /* the next token's place */
int vm_jin_array(vm_jin *j);              /* '[' taken: 0; anything else: -1 */
int vm_jin_more(vm_jin *j);               /* in an array: 1 if an element follows, 0 at ']' */
int vm_jin_num(vm_jin *j, double *x);     /* a number: 0; anything else: -1 */
int vm_jin_bool(vm_jin *j, int *b);
int vm_jin_object(vm_jin *j);             /* '{' taken: 0 */
/* In an object: the next key (truncated to len, its place in *at) and its ':' taken: 1;
 * at '}': 0; -1. */
int vm_jin_key(vm_jin *j, char *key, int len, vm_jmark *at);
int vm_jin_skip(vm_jin *j);               /* one value of any kind */

/* Set the error, at m ("LINE:COL: " first) or, m NULL, at no place, unless one is set
 * already; returns -1. */
int vm_jin_fail(vm_jin *j, const vm_jmark *m, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

#endif
