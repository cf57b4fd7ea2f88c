/* State files: JSON documented in docs/state-format.md. Written with printf (%.17g
 * round-trips every double), read with json_in.c straight into the mesh. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"
#include "json_in.h"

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
	int pol = m->nc > 0; /* the polarity angles, when every cell has one */
	for (int c = 0; c < m->nc; c++)
		pol &= isfinite(m->cell_polarity[c]) != 0;
	if (pol) {
		fputs(",\n\"polarity\": [", f);
		for (int c = 0; c < m->nc; c++)
			fprintf(f, "%s%.17g", c ? ", " : "", m->cell_polarity[c]);
		fputc(']', f);
	}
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

/* The keys of a state read, in the order they are checked. */
enum { K_VER, K_TIME, K_BOX, K_VERTS, K_CELLS, K_FIXED, K_TYPE, K_IMAGE, K_SHIFT, K_FORCE,
       K_VEL, K_POL, NKEYS };
static const char *const state_keys[NKEYS] = {
	"vmflow_state", "time",	      "box",   "vertices", "cells",   "fixed",
	"cell_type",	"image", "cell_shift", "force",	  "velocity", "polarity"};

/* An integer field's number: 0 and the integer in *out if x is one, exactly, within
 * [lo, hi]; -1 otherwise (0.5, 1.9 or 1e300 are refused, never truncated or saturated). */
static int int_in(double x, int lo, int hi, int *out)
{
	if (!(x >= lo && x <= hi) || x != floor(x))
		return -1;
	*out = (int)x;
	return 0;
}

#define IMAGE_MAX (1 << 30) /* boxes a vertex or a cell centre may have crossed */

static const vm_jmark *at(const vm_jtop *t)
{
	return t->present ? &t->at : NULL;
}

/* The number that is top[k]'s value. */
static int num_at(vm_jin *j, const vm_jtop *t, double *x)
{
	return !t->present || t->type != '0' || vm_jin_seek(j, &t->at) || vm_jin_num(j, x) ? -1
											   : 0;
}

/* [a, b] with two numbers. */
static int read_pair(vm_jin *j, double ab[2])
{
	if (vm_jin_array(j))
		return -1;
	for (int k = 0; k < 2; k++)
		if (!vm_jin_more(j) || vm_jin_num(j, &ab[k]))
			return -1;
	return vm_jin_more(j) ? -1 : 0;
}

/* Position j at the array that is t's value, of n elements. */
static int array_at(vm_jin *j, const vm_jtop *t, long long n)
{
	return t->type != '[' || t->n != n || vm_jin_seek(j, &t->at) || vm_jin_array(j) ? -1 : 0;
}

#define FAIL(m, ...)                                                           \
	do {                                                                   \
		vm_jin_fail(j, m, __VA_ARGS__);                                \
		goto fail;                                                     \
	} while (0)

/* The element loop of an array of n (pass 1's count): i counts, em is where element i
 * starts. The input may have changed between the passes: never past n. */
#define EACH(i, n, em)                                                         \
	for (i = 0; vm_jin_more(j) && (vm_jin_here(j, &em), 1); i++)           \
		if (i >= (n))                                                  \
			FAIL(&em, "the file changed while it was read");       \
		else

static int load(vm_jin *j, vm_mesh **out, double *t)
{
	vm_mesh *m = NULL;
	vm_jtop top[NKEYS];
	char root;
	int rc = VM_ESTATE;
	vm_jmark start, em, ev;
	vm_jin_here(j, &start);
	if (vm_jin_scan(j, state_keys, NKEYS, top, &root))
		return VM_ESTATE;
	if (root != '{')
		FAIL(&start, "a state is a JSON object {\"vmflow_state\": 1, ...}");
	double x, xy[2];
	int iv;
	if (num_at(j, &top[K_VER], &x) || int_in(x, 1, 1, &iv))
		FAIL(at(&top[K_VER]), "'vmflow_state' must be 1");
	if (num_at(j, &top[K_TIME], t) || !isfinite(*t))
		FAIL(at(&top[K_TIME]), "'time' must be a finite number");
	if (top[K_BOX].type != '{')
		FAIL(at(&top[K_BOX]), "'box' must be an object {lx, ly, periodic_x, periodic_y}");
	const vm_jtop *tv = &top[K_VERTS], *tc = &top[K_CELLS];
	if (tv->type != '[' || tc->type != '[')
		FAIL(tv->type != '[' ? at(tv) : at(tc), "'vertices' and 'cells' must be arrays");
	long long nv = tv->n, nc = tc->n;
	if (nv < 3 || nc < 1)
		FAIL(NULL, "%lld vertices and %lld cells: too few", nv, nc);
	if (nv > VM_MESH_MAX_VERTICES || nc > VM_MESH_MAX_VERTICES)
		FAIL(nv > nc ? at(tv) : at(tc), "%lld %s: a mesh holds at most %d",
		     nv > nc ? nv : nc, nv > nc ? "vertices" : "cells", VM_MESH_MAX_VERTICES);
	/* one stride for all cells: a huge cell would cost its size times every cell */
	if (tc->maxsub > VM_STATE_CELL_MAX)
		FAIL(&tc->maxsub_at, "cells[%lld]: a cell of %lld vertices; a cell has at most %d",
		     tc->maxsub_i, tc->maxsub, VM_STATE_CELL_MAX);
	int stride = 16;
	while (stride < tc->maxsub + 2)
		stride *= 2;
	char what[128];
	snprintf(what, sizeof what, "a state of %lld vertices and %lld cells", nv, nc);
	if (vm_mem_check(vm_mesh_bytes(nv, nc, stride) + VM_MAXDEG * nv, what, j->err,
			 j->errlen)) {
		rc = VM_ENOMEM;
		goto fail;
	}
	if (vm_mesh_alloc(&m, (int)nv, (int)nc, stride)) {
		rc = VM_ENOMEM;
		FAIL(NULL, "out of memory for %s", what);
	}

	/* box: {lx, ly, periodic_x, periodic_y} in any order, other keys ignored */
	int seen = 0, px = 0, py = 0;
	char key[32];
	vm_jin_seek(j, &top[K_BOX].at);
	vm_jin_object(j);
	for (int r; (r = vm_jin_key(j, key, sizeof key, &ev));) {
		static const char *const bk[4] = {"lx", "ly", "periodic_x", "periodic_y"};
		if (r < 0)
			FAIL(&ev, "the file changed while it was read");
		int k = 0;
		while (k < 4 && strcmp(key, bk[k]))
			k++;
		if (k < 4 && (seen & 1 << k))
			FAIL(&ev, "'box': '%s' is given twice", key);
		seen |= k < 4 ? 1 << k : 0;
		double *len = k == 0 ? &m->box.lx : k == 1 ? &m->box.ly : NULL;
		vm_jin_here(j, &ev);
		if (len ? vm_jin_num(j, len) || !isfinite(*len)
			: k < 4 ? vm_jin_bool(j, k == 2 ? &px : &py) : vm_jin_skip(j))
			FAIL(&ev, "'box' needs numbers lx, ly and booleans periodic_x, periodic_y");
	}
	if (seen != 15)
		FAIL(at(&top[K_BOX]), "'box' needs numbers lx, ly and booleans periodic_x, "
		     "periodic_y");
	if (!(m->box.lx > 0 && m->box.lx <= VM_BOX_MAX) || !(m->box.ly > 0 && m->box.ly <= VM_BOX_MAX))
		FAIL(at(&top[K_BOX]), "the box is %g x %g; expected lengths in (0, %g]", m->box.lx,
		     m->box.ly, VM_BOX_MAX);
	m->box.periodic_x = px;
	m->box.periodic_y = py;

	int i, c;
	double tol = 1e-9 * (m->box.lx + m->box.ly);
	array_at(j, tv, nv);
	EACH(i, nv, em) {
		if (read_pair(j, xy) || !isfinite(xy[0]) || !isfinite(xy[1]))
			FAIL(&em, "vertices[%d]: expected [x, y] with finite numbers", i);
		if ((m->box.periodic_x && (xy[0] < -tol || xy[0] > m->box.lx + tol)) ||
		    (m->box.periodic_y && (xy[1] < -tol || xy[1] > m->box.ly + tol)))
			FAIL(&em, "vertices[%d] = [%g, %g] lies outside the periodic box %g x %g",
			     i, xy[0], xy[1], m->box.lx, m->box.ly);
		m->x[2 * i] = xy[0];
		m->x[2 * i + 1] = xy[1];
	}
	if (i != nv)
		FAIL(at(tv), "the file changed while it was read");

	array_at(j, tc, nc);
	EACH(c, nc, em) {
		int *cv = vm_cell_verts(m, c), k;
		if (vm_jin_array(j))
			FAIL(&em, "cells[%d]: a cell needs at least 3 vertices", c);
		EACH(k, stride, ev) {
			if (vm_jin_num(j, &x) || int_in(x, 0, (int)nv - 1, &iv))
				FAIL(&ev, "cells[%d][%d]: vertex index out of range 0..%lld", c, k,
				     nv - 1);
			for (int l = 0; l < k; l++) /* a cell has at most VM_STATE_CELL_MAX */
				if (cv[l] == (int)x)
					FAIL(&ev, "cells[%d]: vertex %d is repeated", c, (int)x);
			cv[k] = (int)x;
		}
		if (k < 3)
			FAIL(&em, "cells[%d]: a cell needs at least 3 vertices", c);
		m->cell_nv[c] = k;
	}
	if (c != nc)
		FAIL(at(tc), "the file changed while it was read");

	const vm_jtop *tt = &top[K_FIXED];
	if (tt->present) {
		if (array_at(j, tt, nv))
			FAIL(at(tt), "'fixed' must be an array of %lld zeros and ones", nv);
		EACH(i, nv, em) {
			if (vm_jin_num(j, &x) || int_in(x, 0, 1, &iv))
				FAIL(&em, "fixed[%d]: expected 0 or 1", i);
			m->fixed[i] = (unsigned char)iv;
		}
	}
	tt = &top[K_TYPE];
	if (tt->present) {
		if (array_at(j, tt, nc))
			FAIL(at(tt), "'cell_type' must be an array of %lld integers", nc);
		EACH(c, nc, em) {
			if (vm_jin_num(j, &x) || int_in(x, 0, VM_MAX_TYPES - 1, &iv))
				FAIL(&em, "cell_type[%d]: expected an integer 0..%d", c,
				     VM_MAX_TYPES - 1);
			m->cell_type[c] = iv;
		}
	}
	tt = &top[K_POL];
	if (tt->present) {
		if (array_at(j, tt, nc))
			FAIL(at(tt), "'polarity' must be an array of %lld angles (radians)", nc);
		EACH(c, nc, em) {
			if (vm_jin_num(j, &x) || !isfinite(x))
				FAIL(&em, "polarity[%d]: expected a finite angle in radians", c);
			m->cell_polarity[c] = x;
		}
	}
	/* image per vertex, cell_shift per cell: [ix, iy] integers */
	for (int a = 0; a < 2; a++) {
		tt = &top[a ? K_SHIFT : K_IMAGE];
		long long n = a ? nc : nv;
		int *dst = a ? m->cell_shift : m->image;
		const char *name = a ? "cell_shift" : "image", *p = a ? "[sx, sy]" : "[ix, iy]";
		if (!tt->present)
			continue;
		if (array_at(j, tt, n))
			FAIL(at(tt), "'%s' must be an array of %lld %s pairs", name, n, p);
		EACH(i, n, em) {
			if (read_pair(j, xy) || int_in(xy[0], -IMAGE_MAX, IMAGE_MAX, &dst[2 * i]) ||
			    int_in(xy[1], -IMAGE_MAX, IMAGE_MAX, &dst[2 * i + 1]))
				FAIL(&em, "%s[%d]: expected %s integers (|n| <= %d)", name, i, p,
				     IMAGE_MAX);
		}
	}

	char e2[512];
	if (vm_mesh_build_adjacency(m, e2, sizeof e2))
		FAIL(NULL, "%s", e2);
	for (int v = 0; v < nv; v++)
		if (m->vcell[VM_MAXDEG * v] < 0)
			FAIL(NULL, "vertex %d belongs to no cell", v);
	if (vm_mesh_validate(m, e2, sizeof e2))
		FAIL(NULL, "%s", e2);

	for (int a = 0; a < 2; a++) {
		tt = &top[a ? K_VEL : K_FORCE];
		const char *name = a ? "velocity" : "force";
		double *dst = a ? m->v : m->f;
		if (!tt->present)
			continue;
		if (array_at(j, tt, nv))
			FAIL(at(tt), "'%s' must be an array of %lld [x, y] pairs", name, nv);
		EACH(i, nv, em) {
			if (read_pair(j, xy) || !isfinite(xy[0]) || !isfinite(xy[1]))
				FAIL(&em, "%s[%d]: expected [x, y] with finite numbers", name, i);
			dst[2 * i] = xy[0];
			dst[2 * i + 1] = xy[1];
		}
	}
	*out = m;
	return VM_OK;
fail:
	vm_mesh_free(m);
	return rc;
}

int vm_state_read(const char *path, vm_mesh **out, double *t, char *err, int errlen)
{
	long long size;
	FILE *f = vm_open_input(path, &size, err, errlen);
	if (!f)
		return VM_EIO;
	vm_jin *j = size ? malloc(sizeof *j) : NULL;
	int rc = VM_ESTATE;
	if (!size)
		snprintf(err, errlen, "the file is empty");
	else if (!j)
		snprintf(err, errlen, "out of memory");
	if (j) {
		vm_jin_file(j, f, err, errlen);
		rc = load(j, out, t);
	}
	free(j);
	fclose(f);
	return rc;
}

int vm_state_parse(const char *data, long len, vm_mesh **out, double *t, char *err, int errlen)
{
	vm_jin *j = malloc(sizeof *j);
	if (!j) {
		snprintf(err, errlen, "out of memory");
		return VM_ENOMEM;
	}
	vm_jin_mem(j, data, len > 0 ? (size_t)len : 0, err, errlen);
	int rc = load(j, out, t);
	free(j);
	return rc;
}

void vm_state_diag(vm_diag *d, const char *path, const char *err)
{
	int line, col, k = 0;
	if (sscanf(err, "%d:%d: %n", &line, &col, &k) == 2 && k > 0)
		vm_diag_add(d, "%s:%d:%d: error: %s", path, line, col, err + k);
	else
		vm_diag_add(d, "%s: error: %s", path, err);
}
