/* A run's summary: the scalars and strings plugins and the core report (host->summary),
 * kept as JSON values under their keys in the order of first report, written to
 * DIR/summary.json at the end and carried by checkpoints. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

void vm_summary_put(vm_summary *s, const char *key, const char *json)
{
	for (int i = 0; i < s->n; i++)
		if (!strcmp(s->keys[i], key)) {
			free(s->vals[i]);
			s->vals[i] = strdup(json);
			return;
		}
	char **k = realloc(s->keys, (s->n + 1) * sizeof(char *));
	char **v = k ? realloc(s->vals, (s->n + 1) * sizeof(char *)) : NULL;
	if (k)
		s->keys = k;
	if (!v)
		return;
	s->vals = v;
	s->keys[s->n] = strdup(key);
	s->vals[s->n++] = strdup(json);
}

void vm_summary_put_num(vm_summary *s, const char *key, double value)
{
	char buf[64];
	if (isfinite(value)) /* round-trip digits; JSON has no NaN: null */
		snprintf(buf, sizeof buf, "%.17g", value);
	else
		snprintf(buf, sizeof buf, "null");
	vm_summary_put(s, key, buf);
}

void vm_summary_put_text(vm_summary *s, const char *key, const char *value)
{
	char buf[1024];
	size_t k = 0;
	buf[k++] = '"';
	for (const char *p = value; *p && k < sizeof buf - 4; p++) {
		if (*p == '"' || *p == '\\')
			buf[k++] = '\\';
		buf[k++] = (unsigned char)*p < 32 ? ' ' : *p;
	}
	buf[k++] = '"';
	buf[k] = 0;
	vm_summary_put(s, key, buf);
}

double vm_summary_num(const vm_summary *s, const char *key)
{
	for (int i = 0; i < s->n; i++)
		if (!strcmp(s->keys[i], key))
			return atof(s->vals[i]);
	return NAN;
}

void vm_summary_write(const vm_summary *s, FILE *f)
{
	fputs("{\"vmflow_summary\": 1", f);
	for (int i = 0; i < s->n; i++)
		fprintf(f, ",\n \"%s\": %s", s->keys[i], s->vals[i]);
	fputs("}\n", f);
}

void vm_summary_free(vm_summary *s)
{
	for (int i = 0; i < s->n; i++) {
		free(s->keys[i]);
		free(s->vals[i]);
	}
	free(s->keys);
	free(s->vals);
	memset(s, 0, sizeof *s);
}
