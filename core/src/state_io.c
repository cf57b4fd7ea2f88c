/* State files: JSON documented in docs/state-format.md. Written with printf (%.17g
 * round-trips every double), read with cJSON. */
#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

int vm_state_fwrite(FILE *f, const vm_mesh *m, double t, int with_fv)
{
	/* JSON has no NaN: a state with one is refused rather than written unreadable */
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(m->x[i]) || (with_fv && (!isfinite(m->f[i]) || !isfinite(m->v[i]))))
			return VM_ENUMERIC;
	if (!isfinite(t))
		return VM_ENUMERIC;
	fprintf(f, "{\"vmflow_state\": 1, \"time\": %.17g,\n", t);
	fprintf(f, "\"box\": {\"lx\": %.17g, \"ly\": %.17g, \"periodic_x\": %s, \"periodic_y\": %s},\n",
		m->box.lx, m->box.ly, m->box.periodic_x ? "true" : "false",
		m->box.periodic_y ? "true" : "false");
	fputs("\"vertices\": [", f);
	for (int i = 0; i < m->nv; i++)
		fprintf(f, "%s[%.17g, %.17g]", i ? ", " : "", m->x[2 * i], m->x[2 * i + 1]);
	fputs("],\n\"fixed\": [", f);
	for (int i = 0; i < m->nv; i++)
		fprintf(f, "%s%d", i ? ", " : "", m->fixed[i]);
	fputs("],\n\"cells\": [", f);
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		fprintf(f, "%s[", c ? ", " : "");
		for (int k = 0; k < m->cell_nv[c]; k++)
			fprintf(f, "%s%d", k ? ", " : "", cv[k]);
		fputc(']', f);
	}
	fputs("],\n\"image\": [", f);
	for (int i = 0; i < m->nv; i++)
		fprintf(f, "%s[%d, %d]", i ? ", " : "", m->image[2 * i], m->image[2 * i + 1]);
	fputs("],\n\"cell_shift\": [", f);
	for (int c = 0; c < m->nc; c++)
		fprintf(f, "%s[%d, %d]", c ? ", " : "", m->cell_shift[2 * c], m->cell_shift[2 * c + 1]);
	fputs("],\n\"cell_type\": [", f);
	for (int c = 0; c < m->nc; c++)
		fprintf(f, "%s%d", c ? ", " : "", m->cell_type[c]);
	fputc(']', f);
	if (with_fv) {
		const double *arr[2] = {m->f, m->v};
		const char *name[2] = {"force", "velocity"};
		for (int a = 0; a < 2; a++) {
			fprintf(f, ",\n\"%s\": [", name[a]);
			for (int i = 0; i < m->nv; i++)
				fprintf(f, "%s[%.17g, %.17g]", i ? ", " : "", arr[a][2 * i],
					arr[a][2 * i + 1]);
			fputc(']', f);
		}
	}
	fputs("}\n", f);
	return fflush(f) || ferror(f) ? VM_EIO : VM_OK;
}

int vm_state_write(const char *path, const vm_mesh *m, double t, int with_fv)
{
	char tmp[4200];
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	FILE *f = fopen(tmp, "w");
	if (!f)
		return VM_EIO;
	int rc = vm_state_fwrite(f, m, t, with_fv);
	if (fclose(f) && !rc)
		rc = VM_EIO;
	if (rc || rename(tmp, path)) {
		remove(tmp);
		return rc ? rc : VM_EIO;
	}
	return VM_OK;
}

static char *slurp(const char *path, long *len)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	*len = ftell(f);
	fseek(f, 0, SEEK_SET);
	char *buf = malloc(*len + 1);
	if (buf && fread(buf, 1, *len, f) != (size_t)*len) {
		free(buf);
		buf = NULL;
	}
	if (buf)
		buf[*len] = 0;
	fclose(f);
	return buf;
}

static int get_num(const cJSON *o, double *x)
{
	if (!cJSON_IsNumber(o) || !isfinite(o->valuedouble))
		return -1;
	*x = o->valuedouble;
	return 0;
}

#define FAIL(...)                                                              \
	do {                                                                   \
		snprintf(err, errlen, __VA_ARGS__);                            \
		goto fail;                                                     \
	} while (0)

int vm_state_read(const char *path, vm_mesh **out, double *t, char *err, int errlen)
{
	long len;
	char *buf = slurp(path, &len);
	if (!buf) {
		snprintf(err, errlen, "cannot read the state file");
		return VM_EIO;
	}
	int rc = vm_state_parse(buf, len, out, t, err, errlen);
	free(buf);
	return rc;
}

int vm_state_parse(const char *data, long len, vm_mesh **out, double *t, char *err, int errlen)
{
	vm_mesh *m = NULL;
	/* cJSON wants a terminated string; the input may hold a NUL of its own */
	char *buf = malloc(len + 1);
	if (!buf) {
		snprintf(err, errlen, "out of memory");
		return VM_ENOMEM;
	}
	memcpy(buf, data, len);
	buf[len] = 0;
	if ((long)strlen(buf) != len) {
		snprintf(err, errlen, "byte %ld: a NUL byte in a JSON file", (long)strlen(buf));
		free(buf);
		return VM_ESTATE;
	}
	const char *end = NULL;
	cJSON *root = cJSON_ParseWithOpts(buf, &end, 1);
	if (!root) {
		int line = 1;
		long off = end ? end - buf : 0;
		for (long i = 0; i < off && i < len; i++)
			line += buf[i] == '\n';
		snprintf(err, errlen, "line %d: malformed JSON near byte %ld", line, off);
		free(buf);
		return VM_ESTATE;
	}
	cJSON *ver = cJSON_GetObjectItemCaseSensitive(root, "vmflow_state");
	cJSON *tm = cJSON_GetObjectItemCaseSensitive(root, "time");
	cJSON *box = cJSON_GetObjectItemCaseSensitive(root, "box");
	cJSON *verts = cJSON_GetObjectItemCaseSensitive(root, "vertices");
	cJSON *fixed = cJSON_GetObjectItemCaseSensitive(root, "fixed");
	cJSON *cells = cJSON_GetObjectItemCaseSensitive(root, "cells");
	cJSON *ctype = cJSON_GetObjectItemCaseSensitive(root, "cell_type");
	double x;
	if (!cJSON_IsNumber(ver) || ver->valueint != 1)
		FAIL("'vmflow_state' must be 1");
	if (get_num(tm, t))
		FAIL("'time' must be a finite number");
	if (!cJSON_IsObject(box))
		FAIL("'box' must be an object {lx, ly, periodic_x, periodic_y}");
	if (!cJSON_IsArray(verts) || !cJSON_IsArray(cells))
		FAIL("'vertices' and 'cells' must be arrays");
	int nv = cJSON_GetArraySize(verts), nc = cJSON_GetArraySize(cells);
	if (nv < 3 || nc < 1)
		FAIL("%d vertices and %d cells: too few", nv, nc);
	int maxn = 3;
	for (cJSON *c = cells->child; c; c = c->next)
		if (cJSON_IsArray(c) && cJSON_GetArraySize(c) > maxn)
			maxn = cJSON_GetArraySize(c);
	int stride = 16;
	while (stride < maxn + 2)
		stride *= 2;
	if (vm_mesh_alloc(&m, nv, nc, stride))
		FAIL("out of memory for %d vertices", nv);
	cJSON *px = cJSON_GetObjectItemCaseSensitive(box, "periodic_x");
	cJSON *py = cJSON_GetObjectItemCaseSensitive(box, "periodic_y");
	if (get_num(cJSON_GetObjectItemCaseSensitive(box, "lx"), &m->box.lx) ||
	    get_num(cJSON_GetObjectItemCaseSensitive(box, "ly"), &m->box.ly) ||
	    !cJSON_IsBool(px) || !cJSON_IsBool(py))
		FAIL("'box' needs numbers lx, ly and booleans periodic_x, periodic_y");
	if (!(m->box.lx > 0) || !(m->box.ly > 0))
		FAIL("box lengths must be > 0 (lx = %g, ly = %g)", m->box.lx, m->box.ly);
	m->box.periodic_x = cJSON_IsTrue(px);
	m->box.periodic_y = cJSON_IsTrue(py);
	int i = 0;
	for (cJSON *v = verts->child; v; v = v->next, i++) {
		if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2 || get_num(v->child, &x))
			FAIL("vertices[%d]: expected [x, y] with finite numbers", i);
		m->x[2 * i] = x;
		if (get_num(v->child->next, &x))
			FAIL("vertices[%d]: expected [x, y] with finite numbers", i);
		m->x[2 * i + 1] = x;
		const double *p = m->x + 2 * i;
		double tol = 1e-9 * (m->box.lx + m->box.ly);
		if ((m->box.periodic_x && (p[0] < -tol || p[0] > m->box.lx + tol)) ||
		    (m->box.periodic_y && (p[1] < -tol || p[1] > m->box.ly + tol)))
			FAIL("vertices[%d] = [%g, %g] lies outside the periodic box %g x %g", i,
			     p[0], p[1], m->box.lx, m->box.ly);
	}
	if (fixed) {
		if (!cJSON_IsArray(fixed) || cJSON_GetArraySize(fixed) != nv)
			FAIL("'fixed' must be an array of %d zeros and ones", nv);
		i = 0;
		for (cJSON *v = fixed->child; v; v = v->next, i++) {
			if (!cJSON_IsNumber(v) || (v->valueint != 0 && v->valueint != 1))
				FAIL("fixed[%d]: expected 0 or 1", i);
			m->fixed[i] = (unsigned char)v->valueint;
		}
	}
	int c = 0;
	for (cJSON *cl = cells->child; cl; cl = cl->next, c++) {
		if (!cJSON_IsArray(cl) || cJSON_GetArraySize(cl) < 3)
			FAIL("cells[%d]: a cell needs at least 3 vertices", c);
		int k = 0;
		int *cv = vm_cell_verts(m, c);
		for (cJSON *v = cl->child; v; v = v->next, k++) {
			if (!cJSON_IsNumber(v) || v->valuedouble != (double)v->valueint ||
			    v->valueint < 0 || v->valueint >= nv)
				FAIL("cells[%d][%d]: vertex index out of range 0..%d", c, k, nv - 1);
			for (int l = 0; l < k; l++)
				if (cv[l] == v->valueint)
					FAIL("cells[%d]: vertex %d is repeated", c, v->valueint);
			cv[k] = v->valueint;
		}
		m->cell_nv[c] = k;
	}
	if (ctype) {
		if (!cJSON_IsArray(ctype) || cJSON_GetArraySize(ctype) != nc)
			FAIL("'cell_type' must be an array of %d integers", nc);
		c = 0;
		for (cJSON *v = ctype->child; v; v = v->next, c++) {
			if (!cJSON_IsNumber(v) || v->valueint < 0 || v->valueint >= VM_MAX_TYPES)
				FAIL("cell_type[%d]: expected 0..%d", c, VM_MAX_TYPES - 1);
			m->cell_type[c] = v->valueint;
		}
	}
	cJSON *img = cJSON_GetObjectItemCaseSensitive(root, "image");
	if (img) {
		if (!cJSON_IsArray(img) || cJSON_GetArraySize(img) != nv)
			FAIL("'image' must be an array of %d [ix, iy] pairs", nv);
		i = 0;
		for (cJSON *v = img->child; v; v = v->next, i++) {
			if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2 ||
			    !cJSON_IsNumber(v->child) || !cJSON_IsNumber(v->child->next))
				FAIL("image[%d]: expected [ix, iy] integers", i);
			m->image[2 * i] = v->child->valueint;
			m->image[2 * i + 1] = v->child->next->valueint;
		}
	}
	cJSON *csh = cJSON_GetObjectItemCaseSensitive(root, "cell_shift");
	if (csh) {
		if (!cJSON_IsArray(csh) || cJSON_GetArraySize(csh) != nc)
			FAIL("'cell_shift' must be an array of %d [sx, sy] pairs", nc);
		c = 0;
		for (cJSON *v = csh->child; v; v = v->next, c++) {
			if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2 ||
			    !cJSON_IsNumber(v->child) || !cJSON_IsNumber(v->child->next))
				FAIL("cell_shift[%d]: expected [sx, sy] integers", c);
			m->cell_shift[2 * c] = v->child->valueint;
			m->cell_shift[2 * c + 1] = v->child->next->valueint;
		}
	}
	char e2[512];
	if (vm_mesh_build_adjacency(m, e2, sizeof e2))
		FAIL("%s", e2);
	for (int v = 0; v < nv; v++)
		if (m->vcell[VM_MAXDEG * v] < 0)
			FAIL("vertex %d belongs to no cell", v);
	if (vm_mesh_validate(m, e2, sizeof e2))
		FAIL("%s", e2);
	const char *arrn[2] = {"force", "velocity"};
	double *arr[2] = {m->f, m->v};
	for (int a = 0; a < 2; a++) {
		cJSON *fv = cJSON_GetObjectItemCaseSensitive(root, arrn[a]);
		if (!fv)
			continue;
		if (!cJSON_IsArray(fv) || cJSON_GetArraySize(fv) != nv)
			FAIL("'%s' must be an array of %d [x, y] pairs", arrn[a], nv);
		i = 0;
		for (cJSON *v = fv->child; v; v = v->next, i++)
			if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2 ||
			    get_num(v->child, &arr[a][2 * i]) ||
			    get_num(v->child->next, &arr[a][2 * i + 1]))
				FAIL("%s[%d]: expected [x, y] with finite numbers", arrn[a], i);
	}
	cJSON_Delete(root);
	free(buf);
	*out = m;
	return VM_OK;
fail:
	cJSON_Delete(root);
	free(buf);
	vm_mesh_free(m);
	return VM_ESTATE;
}
