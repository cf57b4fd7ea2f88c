/* Cell geometry shared by plugins and observers (docs/model.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tissue.h"

/* the square roots and divisions of the whole mesh, as wide as the machine allows
 * (chosen once at load time; the default build is plain x86-64) */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(VM_NO_CLONES)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
static void inverse_lengths(double *restrict il, long slots)
{
	for (long k = 0; k < slots; k++) {
		double l2 = il[k];
		il[k] = 1 / sqrt(l2 > 1e-300 ? l2 : 1e-300);
	}
}

/* the cells of one item of the geometry pass: a fixed number, so that the items (and
 * whatever a caller reduces over them) are the same for every number of threads */
#define GEOM_CHUNK 64

typedef struct geom_job {
	vm_geom *g;
	const vm_mesh *m;
	const double *x;
	vm_vbox vb;
	vm_cell_coef *zero; /* NULL, or coefficients to zero cell by cell */
} geom_job;

/* Cells k GEOM_CHUNK .. of the geometry: each cell writes its own slots and entries,
 * and reads nothing another cell writes, so any partition gives the same bits. */
static void geom_cells(void *arg, int item)
{
	const geom_job *j = arg;
	vm_geom *g = j->g;
	const vm_mesh *m = j->m;
	const vm_vbox vb = j->vb;
	int c0 = item * GEOM_CHUNK, c1 = c0 + GEOM_CHUNK < m->nc ? c0 + GEOM_CHUNK : m->nc;
	if (j->zero) { /* the items' cells' coefficients, on the item's thread */
		memset(j->zero->g + 4 * (long)c0, 0, 4 * (size_t)(c1 - c0) * sizeof(double));
		memset(j->zero->h + c0, 0, (size_t)(c1 - c0) * sizeof(double));
	}
	/* (x, y) pairs as two-lane vectors; the minimum image by masks, no branches */
	const vm_v2d *X = (const vm_v2d *)j->x;
	double *restrict il = g->inv_l;
	vm_v2d *restrict dd = (vm_v2d *)g->d;
	/* 1: junction vectors and areas (a walk of the unwrapped polygon from vertex 0);
	 *    inv_l holds |d|^2 for now */
	for (int c = c0; c < c1; c++) {
		const int *cv = vm_cell_verts(m, c);
		int n = m->cell_nv[c];
		vm_v2d *d = dd + g->off[c];
		double *q = il + g->off[c];
		vm_v2d sum = {0, 0}, a = X[cv[0]];
		double a2 = 0;
		for (int k = 0; k < n; k++) {
			vm_v2d b = X[cv[k + 1 == n ? 0 : k + 1]], e = vm_vbox_delta(&vb, b - a);
			d[k] = e;
			q[k] = e[0] * e[0] + e[1] * e[1];
			a2 += sum[0] * e[1] - sum[1] * e[0];
			sum += e;
			a = b;
		}
		g->area[c] = 0.5 * a2;
	}
	/* 2: inverse lengths over the item's slots at once, branch-free so that the
	 *    compiler vectorizes it; a junction of zero length gets a huge 1/|d| times
	 *    d = 0 (each slot on its own: the same bits for any range) */
	inverse_lengths(il + g->off[c0], g->off[c1] - g->off[c0]);
	/* 3: perimeters, |d| = |d|^2 / |d|, and when asked the shape sums d (x) d / |d| */
	if (!g->want_shape) {
		for (int c = c0; c < c1; c++) {
			const double *d = g->d + 2 * (long)g->off[c], *q = il + g->off[c];
			double per = 0;
			for (int k = 0; k < m->cell_nv[c]; k++)
				per += (d[2 * k] * d[2 * k] + d[2 * k + 1] * d[2 * k + 1]) * q[k];
			g->perim[c] = per;
		}
		return;
	}
	for (int c = c0; c < c1; c++) {
		const vm_v2d *D = dd + g->off[c];
		const double *q = il + g->off[c];
		vm_v2d sxx_xy = {0, 0}; /* (xx, xy) */
		double syy = 0, per = 0;
		for (int k = 0; k < m->cell_nv[c]; k++) {
			vm_v2d w = D[k] * q[k];
			per += (D[k][0] * D[k][0] + D[k][1] * D[k][1]) * q[k]; /* as above */
			sxx_xy += D[k][0] * w;
			syy += D[k][1] * w[1];
		}
		g->perim[c] = per;
		g->shape[3 * c] = sxx_xy[0];
		g->shape[3 * c + 1] = sxx_xy[1];
		g->shape[3 * c + 2] = syy;
	}
}

int vm_geom_eval_on(vm_geom *g, const vm_mesh *m, const double *x, vm_cell_coef *zero,
		    vm_pool *pool)
{
	if (g->cap_cells < m->nc || (g->want_shape && !g->shape)) {
		int want = g->want_shape;
		vm_geom_free(g);
		g->want_shape = want;
		g->off = malloc(((size_t)m->nc + 1) * sizeof(int));
		g->area = malloc((size_t)m->nc * sizeof(double));
		g->perim = malloc((size_t)m->nc * sizeof(double));
		g->shape = want ? malloc(3 * (size_t)m->nc * sizeof(double)) : NULL;
		if (!g->off || !g->area || !g->perim || (want && !g->shape)) {
			vm_geom_free(g);
			return VM_ENOMEM;
		}
		g->cap_cells = m->nc;
	}
	long slots = 0;
	for (int c = 0; c < m->nc; c++) {
		g->off[c] = (int)slots;
		slots += m->cell_nv[c];
	}
	g->off[m->nc] = (int)slots;
	if (g->cap < slots) {
		long cap = slots + slots / 8 + 16; /* T1s move sides between cells */
		double *d = realloc(g->d, 2 * (size_t)cap * sizeof(double));
		if (d)
			g->d = d;
		double *il = d ? realloc(g->inv_l, (size_t)cap * sizeof(double)) : NULL;
		if (!il)
			return VM_ENOMEM;
		g->inv_l = il;
		g->cap = cap;
	}
	if (zero && vm_cell_coef_size(zero, m->nc))
		return VM_ENOMEM;
	geom_job j = {g, m, x, vm_vbox_of(&m->box), zero};
	vm_pool_run(pool, (m->nc + GEOM_CHUNK - 1) / GEOM_CHUNK, geom_cells, &j);
	return VM_OK;
}

int vm_geom_eval(vm_geom *g, const vm_mesh *m, const double *x)
{
	return vm_geom_eval_on(g, m, x, NULL, NULL);
}

void vm_geom_free(vm_geom *g)
{
	free(g->off);
	free(g->d);
	free(g->inv_l);
	free(g->area);
	free(g->perim);
	free(g->shape);
	memset(g, 0, sizeof *g);
}

int vm_cell_coef_size(vm_cell_coef *cc, int nc)
{
	if (cc->cap < nc) {
		vm_cell_coef_free(cc);
		cc->g = malloc(4 * (size_t)nc * sizeof(double));
		cc->h = malloc((size_t)nc * sizeof(double));
		if (!cc->g || !cc->h) {
			vm_cell_coef_free(cc);
			return VM_ENOMEM;
		}
		cc->cap = nc;
	}
	return VM_OK;
}

int vm_cell_coef_reset(vm_cell_coef *cc, int nc)
{
	if (vm_cell_coef_size(cc, nc))
		return VM_ENOMEM;
	memset(cc->g, 0, 4 * (size_t)nc * sizeof(double));
	memset(cc->h, 0, (size_t)nc * sizeof(double));
	return VM_OK;
}

void vm_cell_coef_free(vm_cell_coef *cc)
{
	free(cc->g);
	free(cc->h);
	memset(cc, 0, sizeof *cc);
}

/* One pass for every plugin that gives coefficients: a vertex's force is read, added to
 * and written once per cell, however many terms there are. */
void vm_cell_coef_apply(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m, double *f)
{
	vm_v2d *F = (vm_v2d *)f;
	const vm_v2d *dd = (const vm_v2d *)g->d;
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		int n = m->cell_nv[c];
		const vm_v2d *D = dd + g->off[c];
		const double *il = g->inv_l + g->off[c], *G = cc->g + 4 * (long)c;
		/* G s = s_x (Gxx, Gyx) + s_y (Gxy, Gyy) */
		vm_v2d g0 = {G[0], G[2]}, g1 = {G[1], G[3]};
		double h = cc->h[c];
		vm_v2d pd = D[n - 1], pu = pd * il[n - 1];
		for (int k = 0; k < n; k++) {
			vm_v2d dk = D[k], uk = dk * il[k], s = pd + dk;
			F[cv[k]] += s[0] * g0 + s[1] * g1 + h * (pu - uk);
			pd = dk;
			pu = uk;
		}
	}
}

/* the vertices of one item of the corner map and of the gather */
#define CORNER_CHUNK 128

/* vertices v0 .. v1 - 1 of the corner map; corners found into count[0], those not found
 * in their cell (a stale adjacency) into count[1] */
static void corner_range(vm_corners *vc, const vm_mesh *m, const vm_geom *g, int v0, int v1,
			 long *count)
{
	long found = 0, bad = 0;
	for (int v = v0; v < v1; v++) {
		int cs[VM_MAXDEG], n = 0;
		for (int s = 0; s < VM_MAXDEG; s++) { /* its cells, in increasing order */
			int c = m->vcell[VM_MAXDEG * v + s];
			if (c < 0)
				continue;
			int at = n++;
			while (at > 0 && cs[at - 1] > c) {
				cs[at] = cs[at - 1];
				at--;
			}
			cs[at] = c;
		}
		int *cell = vc->cell + VM_MAXDEG * (long)v, *slot = vc->slot + 2 * VM_MAXDEG * (long)v;
		for (int s = 0; s < VM_MAXDEG; s++) {
			cell[s] = -1;
			if (s >= n)
				continue;
			int c = cs[s], nk = m->cell_nv[c], k = 0;
			const int *cv = vm_cell_verts(m, c);
			while (k < nk && cv[k] != v) /* vm_cell_find, inline */
				k++;
			if (k == nk) {
				bad++;
				continue;
			}
			cell[s] = c;
			found++;
			slot[2 * s] = g->off[c] + (k ? k - 1 : nk - 1); /* the side before v */
			slot[2 * s + 1] = g->off[c] + k;                /* and after */
		}
	}
	count[0] = found;
	count[1] = bad;
}

typedef struct corner_job {
	vm_corners *vc;
	const vm_mesh *m;
	const vm_geom *g;
	long *count; /* [2 items]: corner_range's, item by item */
} corner_job;

static void corner_vertices(void *arg, int item)
{
	const corner_job *j = arg;
	int v0 = item * CORNER_CHUNK, v1 = v0 + CORNER_CHUNK < j->m->nv ? v0 + CORNER_CHUNK : j->m->nv;
	corner_range(j->vc, j->m, j->g, v0, v1, j->count + 2 * item);
}

/* whether vc is m's map at g's slots */
static int corners_current(const vm_corners *vc, const vm_mesh *m, const vm_geom *g)
{
	return vc->mesh == m && vc->version == m->topo_version && vc->nv == m->nv &&
	       vc->nc == m->nc && vc->slots == g->off[m->nc];
}

/* room for m's map and the items' counts (*count, freed by corners_made) */
static int corners_room(vm_corners *vc, const vm_mesh *m, long **count)
{
	if (vc->cap < m->nv) {
		free(vc->cell);
		free(vc->slot);
		vc->cell = malloc(VM_MAXDEG * (size_t)(m->nv ? m->nv : 1) * sizeof(int));
		vc->slot = malloc(2 * VM_MAXDEG * (size_t)(m->nv ? m->nv : 1) * sizeof(int));
		vc->cap = vc->cell && vc->slot ? m->nv : 0;
		if (!vc->cap) {
			vm_corners_free(vc);
			return VM_ENOMEM;
		}
	}
	int items = (m->nv + CORNER_CHUNK - 1) / CORNER_CHUNK;
	*count = calloc(2 * (size_t)(items ? items : 1), sizeof(long));
	return *count ? VM_OK : VM_ENOMEM;
}

/* the map made: the items' counts summed (and freed), whether it holds */
static int corners_made(vm_corners *vc, const vm_mesh *m, const vm_geom *g, long *count)
{
	long found = 0, nbad = 0, slots = g->off[m->nc];
	for (int i = 0; i < (m->nv + CORNER_CHUNK - 1) / CORNER_CHUNK; i++) {
		found += count[2 * i];
		nbad += count[2 * i + 1];
	}
	free(count);
	vc->mesh = m;
	vc->version = m->topo_version;
	vc->nv = m->nv;
	vc->nc = m->nc;
	vc->slots = slots;
	/* every corner of every cell once: else the vertex adjacency is not the cells' */
	vc->ok = !nbad && found == slots;
	return vc->ok ? VM_OK : VM_EMESH;
}

int vm_corners_update(vm_corners *vc, const vm_mesh *m, const vm_geom *g, vm_pool *pool)
{
	if (corners_current(vc, m, g))
		return vc->ok ? VM_OK : VM_EMESH;
	long *count;
	if (corners_room(vc, m, &count))
		return VM_ENOMEM;
	corner_job j = {vc, m, g, count};
	vm_pool_run(pool, (m->nv + CORNER_CHUNK - 1) / CORNER_CHUNK, corner_vertices, &j);
	return corners_made(vc, m, g, count);
}

void vm_corners_free(vm_corners *vc)
{
	free(vc->cell);
	free(vc->slot);
	memset(vc, 0, sizeof *vc);
}

typedef struct gather_job {
	const vm_cell_coef *cc;
	const vm_geom *g;
	const vm_mesh *m;
	vm_corners *vc;
	double *f;
	int fresh;   /* f holds nothing yet: each vertex's sum starts from zero */
	long *count; /* not NULL: each item maps its vertices' corners first (corner_range) */
} gather_job;

/* Vertices k CORNER_CHUNK .. of vm_cell_coef_apply, as a gather: each vertex adds its
 * cells' terms in increasing cell order, the order the scatter over cells adds them in,
 * each term computed as the scatter computes it: the same sums, bit for bit (from a
 * zero of its own when f is fresh: +0, as the scatter's zeroed f). */
static void gather_vertices(void *arg, int item)
{
	const gather_job *j = arg;
	const vm_mesh *m = j->m;
	const vm_v2d *dd = (const vm_v2d *)j->g->d;
	const double *il = j->g->inv_l;
	vm_v2d *F = (vm_v2d *)j->f;
	int v0 = item * CORNER_CHUNK, v1 = v0 + CORNER_CHUNK < m->nv ? v0 + CORNER_CHUNK : m->nv;
	if (j->count)
		corner_range(j->vc, m, j->g, v0, v1, j->count + 2 * item);
	for (int v = v0; v < v1; v++) {
		const int *cell = j->vc->cell + VM_MAXDEG * (long)v;
		const int *slot = j->vc->slot + 2 * VM_MAXDEG * (long)v;
		vm_v2d fv = j->fresh ? (vm_v2d){0, 0} : F[v];
		for (int s = 0; s < VM_MAXDEG; s++) {
			int c = cell[s];
			if (c < 0)
				continue;
			const double *G = j->cc->g + 4 * (long)c;
			vm_v2d g0 = {G[0], G[2]}, g1 = {G[1], G[3]};
			double h = j->cc->h[c];
			int p = slot[2 * s], k = slot[2 * s + 1];
			vm_v2d pd = dd[p], pu = pd * il[p], dk = dd[k], uk = dk * il[k], sk = pd + dk;
			fv += sk[0] * g0 + sk[1] * g1 + h * (pu - uk);
		}
		F[v] = fv;
	}
}

/* the scatter, on f zeroed first when it is fresh */
static void apply_serial(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m,
			 double *f, int fresh)
{
	if (fresh)
		memset(f, 0, 2 * (size_t)m->nv * sizeof(double));
	vm_cell_coef_apply(cc, g, m, f);
}

void vm_cell_coef_apply_on(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m,
			   double *f, int fresh, vm_corners *vc, vm_pool *pool)
{
	int items = (m->nv + CORNER_CHUNK - 1) / CORNER_CHUNK;
	gather_job j = {cc, g, m, vc, f, fresh, NULL};
	if (vm_pool_threads(pool) < 2) {
		apply_serial(cc, g, m, f, fresh);
		return;
	}
	if (!corners_current(vc, m, g)) {
		/* a fresh f is written whole by the gather or the scatter after it: the map
		 * made in the gather's items, each vertex's just before its sum (one call,
		 * the map in cache); else first, so that a map that fails adds nothing */
		if (!fresh || corners_room(vc, m, &j.count)) {
			if (vm_corners_update(vc, m, g, pool))
				apply_serial(cc, g, m, f, fresh);
			else
				vm_pool_run(pool, items, gather_vertices, &j);
			return;
		}
		vm_pool_run(pool, items, gather_vertices, &j);
		if (corners_made(vc, m, g, j.count))
			apply_serial(cc, g, m, f, fresh);
		return;
	}
	if (!vc->ok) {
		apply_serial(cc, g, m, f, fresh);
		return;
	}
	vm_pool_run(pool, items, gather_vertices, &j);
}

void vm_box_wrap_point(const vm_box *b, double p[2])
{
	if (b->periodic_x) {
		p[0] -= b->lx * floor(p[0] / b->lx);
		if (p[0] >= b->lx)
			p[0] = 0;
	}
	if (b->periodic_y) {
		p[1] -= b->ly * floor(p[1] / b->ly);
		if (p[1] >= b->ly)
			p[1] = 0;
	}
}

void vm_cell_centre_unwrapped(const vm_mesh *m, int c, double out[2])
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c], v0 = cv[0];
	double sx = 0, sy = 0, px = 0, py = 0;
	for (int k = 1; k < n; k++) {
		double d[2];
		vm_box_delta(&m->box, m->x + 2 * cv[k - 1], m->x + 2 * cv[k], d);
		px += d[0];
		py += d[1];
		sx += px;
		sy += py;
	}
	out[0] = m->x[2 * v0] + (m->image[2 * v0] + m->cell_shift[2 * c]) * m->box.lx + sx / n;
	out[1] = m->x[2 * v0 + 1] + (m->image[2 * v0 + 1] + m->cell_shift[2 * c + 1]) * m->box.ly +
		 sy / n;
}

void vm_cell_velocity(const vm_mesh *m, int c, double out[2])
{
	const int *cv = vm_cell_verts(m, c);
	int n = 0;
	out[0] = out[1] = 0;
	for (int k = 0; k < m->cell_nv[c]; k++) {
		int v = cv[k];
		if (m->fixed[v])
			continue;
		out[0] += m->v[2 * v];
		out[1] += m->v[2 * v + 1];
		n++;
	}
	if (n) {
		out[0] /= n;
		out[1] /= n;
	}
}

int vm_cell_unwrap(const vm_mesh *m, const double *x, int c, double *rel)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
	rel[0] = rel[1] = 0;
	for (int k = 1; k < n; k++) {
		double d[2];
		vm_box_delta(&m->box, x + 2 * cv[k - 1], x + 2 * cv[k], d);
		rel[2 * k] = rel[2 * k - 2] + d[0];
		rel[2 * k + 1] = rel[2 * k - 1] + d[1];
	}
	return n;
}

int vm_cell_polygon(const vm_mesh *m, const double *x, int c, double *pts)
{
	int n = vm_cell_unwrap(m, x, c, pts);
	double mean[2] = {0, 0};
	for (int k = 0; k < n; k++) {
		mean[0] += pts[2 * k] / n;
		mean[1] += pts[2 * k + 1] / n;
	}
	const int *cv = vm_cell_verts(m, c);
	double centre[2] = {x[2 * cv[0]] + mean[0], x[2 * cv[0] + 1] + mean[1]};
	vm_box_wrap_point(&m->box, centre);
	for (int k = 0; k < n; k++) {
		pts[2 * k] += centre[0] - mean[0];
		pts[2 * k + 1] += centre[1] - mean[1];
	}
	return n;
}

void vm_cell_geometry(const vm_mesh *m, const double *x, int c, int want_q, vm_cell_geom *g)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
	double px = 0, py = 0, sx = 0, sy = 0, a2 = 0, per = 0;
	double qxx = 0, qxy = 0, qyy = 0;
	for (int k = 0; k < n; k++) {
		double d[2];
		vm_box_delta(&m->box, x + 2 * cv[k], x + 2 * cv[(k + 1) % n], d);
		double l = sqrt(d[0] * d[0] + d[1] * d[1]);
		/* shoelace on positions relative to the first vertex */
		a2 += px * d[1] - py * d[0];
		per += l;
		if (want_q && l > 0) {
			/* l t (x) t = d (x) d / l */
			qxx += d[0] * d[0] / l;
			qxy += d[0] * d[1] / l;
			qyy += d[1] * d[1] / l;
		}
		sx += px;
		sy += py;
		px += d[0];
		py += d[1];
	}
	g->area = 0.5 * a2;
	g->perim = per;
	g->centre[0] = x[2 * cv[0]] + sx / n;
	g->centre[1] = x[2 * cv[0] + 1] + sy / n;
	vm_box_wrap_point(&m->box, g->centre);
	if (want_q && per > 0) {
		g->q[0] = qxx / per - 0.5;
		g->q[1] = qxy / per;
		g->q[2] = qyy / per - 0.5;
	} else {
		g->q[0] = g->q[1] = g->q[2] = 0;
	}
}

double vm_mesh_total_area(const vm_mesh *m, const double *x)
{
	double a = 0;
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geom g;
		vm_cell_geometry(m, x, c, 0, &g);
		a += g.area;
	}
	return a;
}
