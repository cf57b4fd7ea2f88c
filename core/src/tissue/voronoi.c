/* Random tissues: the Voronoi tessellation of random points in a periodic box, or in a
 * channel (periodic in x between the walls y = 0 and y = ly), relaxed by Lloyd iterations
 * (each point moved to its cell's centroid), as the tissue to start from (tissue:
 * {lattice: voronoi}; docs/stochastic.md).
 *
 * Each cell is a square clipped by the perpendicular bisectors between its point p and
 * the other points q (periodic images included) within a radius R, taken from a grid of
 * bins ring by ring until R is at least twice the cell's farthest corner from p: no
 * point farther than that can cut the cell, so the cell is exact. A corner where the
 * bisectors with q_a and q_b meet is the circumcentre of (p, q_a, q_b): that triple, with
 * the images made relative to one of its members, names the vertex for every cell that
 * has it. Points so close to a degenerate configuration (four on a circle) that a corner
 * is not three cells' are moved by a tiny random amount and the tessellation made
 * again, so that every vertex is three-fold.
 *
 * In a channel there are no images in y, and each cell is clipped by the two wall lines
 * too: a wall cell's edge on a wall is one junction of that cell alone, from one corner
 * where a bisector meets the wall to the next. Such a corner is two cells' (named by
 * their two points and the wall) and lies exactly on the wall line, where the channel
 * boundary fixes it (plugins/boundary/channel.c fixes the ends of every junction of one
 * cell). */
#include <stdlib.h>
#include <string.h>

#include "tissue/tissue.h"
#include "vmflow/error.h"
#include "vmflow/lattice.h"

#define VOR_MAXP 64 /* corners a clipped cell may have while it is being cut */
#define VOR_BOX -1  /* edge labels: the starting square's side, */
#define VOR_LOW -2  /* the wall y = 0, */
#define VOR_HIGH -3 /* the wall y = ly (a channel) */

typedef struct cand {
	int id, sx, sy;     /* the point and its image (in box lengths) */
	double q[2];        /* its position relative to p */
} cand;

typedef struct poly {
	int n;
	double x[VOR_MAXP][2]; /* corners relative to p, counter-clockwise */
	int lab[VOR_MAXP];     /* the candidate whose bisector carries edge k -> k+1 (< 0:
				  VOR_BOX, VOR_LOW, VOR_HIGH) */
} poly;

typedef struct vor {
	int n;
	int open;           /* a channel: no images in y, walls at y = 0 and y = ly */
	double lx, ly, *p;  /* [2n] the points */
	int nbx, nby, *bstart, *bpts; /* bins: points of bin b are bpts[bstart[b] .. bstart[b+1]) */
	double bw, bh;
	cand *c;            /* candidates of the current cell */
	int nc, capc;
} vor;

static int bins_make(vor *v)
{
	double a = v->lx * v->ly / v->n;
	v->nbx = (int)(v->lx / sqrt(2 * a));
	v->nby = (int)(v->ly / sqrt(2 * a));
	v->nbx = v->nbx < 1 ? 1 : v->nbx;
	v->nby = v->nby < 1 ? 1 : v->nby;
	v->bw = v->lx / v->nbx;
	v->bh = v->ly / v->nby;
	int nb = v->nbx * v->nby;
	free(v->bstart);
	free(v->bpts);
	v->bstart = calloc(nb + 1, sizeof(int));
	v->bpts = malloc(v->n * sizeof(int));
	if (!v->bstart || !v->bpts)
		return VM_ENOMEM;
	int *bin = malloc(v->n * sizeof(int));
	if (!bin)
		return VM_ENOMEM;
	for (int i = 0; i < v->n; i++) {
		int bx = (int)(v->p[2 * i] / v->bw), by = (int)(v->p[2 * i + 1] / v->bh);
		bx = bx < 0 ? 0 : bx >= v->nbx ? v->nbx - 1 : bx;
		by = by < 0 ? 0 : by >= v->nby ? v->nby - 1 : by;
		bin[i] = by * v->nbx + bx;
		v->bstart[bin[i] + 1]++;
	}
	for (int b = 0; b < nb; b++)
		v->bstart[b + 1] += v->bstart[b];
	int *fill = malloc(nb * sizeof(int));
	if (!fill) {
		free(bin);
		return VM_ENOMEM;
	}
	memcpy(fill, v->bstart, nb * sizeof(int));
	for (int i = 0; i < v->n; i++)
		v->bpts[fill[bin[i]]++] = i;
	free(fill);
	free(bin);
	return VM_OK;
}

static int floordiv(int a, int b)
{
	return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/* the points of every bin within `ring` bins of p's (images as they fall) */
static int gather(vor *v, int i, int ring)
{
	const double *p = v->p + 2 * i;
	int bx = (int)(p[0] / v->bw), by = (int)(p[1] / v->bh);
	bx = bx >= v->nbx ? v->nbx - 1 : bx;
	by = by >= v->nby ? v->nby - 1 : by;
	v->nc = 0;
	for (int dy = -ring; dy <= ring; dy++)
		for (int dx = -ring; dx <= ring; dx++) {
			int ux = bx + dx, uy = by + dy;
			if (v->open && (uy < 0 || uy >= v->nby))
				continue; /* beyond a wall: nothing */
			int sx = floordiv(ux, v->nbx), sy = floordiv(uy, v->nby);
			int b = (uy - sy * v->nby) * v->nbx + (ux - sx * v->nbx);
			for (int k = v->bstart[b]; k < v->bstart[b + 1]; k++) {
				int j = v->bpts[k];
				if (j == i && sx == 0 && sy == 0)
					continue;
				if (v->nc == v->capc) {
					int cap = v->capc ? 2 * v->capc : 64;
					cand *nc = realloc(v->c, cap * sizeof(cand));
					if (!nc)
						return VM_ENOMEM;
					v->c = nc;
					v->capc = cap;
				}
				cand *c = &v->c[v->nc++];
				c->id = j;
				c->sx = sx;
				c->sy = sy;
				c->q[0] = v->p[2 * j] + sx * v->lx - p[0];
				c->q[1] = v->p[2 * j + 1] + sy * v->ly - p[1];
			}
		}
	return VM_OK;
}

/* keep the half plane y . q <= h (for q's bisector, h = |q|^2 / 2: the side that holds p,
 * the origin); the new edge is labelled lab */
static int clip(poly *P, const double q[2], double h, int lab)
{
	poly out;
	out.n = 0;
	for (int k = 0; k < P->n; k++) {
		const double *a = P->x[k], *b = P->x[(k + 1) % P->n];
		double da = a[0] * q[0] + a[1] * q[1] - h, db = b[0] * q[0] + b[1] * q[1] - h;
		int ina = da <= 0, inb = db <= 0;
		if (out.n + 2 > VOR_MAXP)
			return -1;
		if (ina) {
			out.x[out.n][0] = a[0];
			out.x[out.n][1] = a[1];
			out.lab[out.n++] = P->lab[k];
		}
		if (ina != inb) {
			double t = da / (da - db);
			out.x[out.n][0] = a[0] + t * (b[0] - a[0]);
			out.x[out.n][1] = a[1] + t * (b[1] - a[1]);
			out.lab[out.n++] = ina ? lab : P->lab[k];
		}
	}
	*P = out;
	return 0;
}

/* Cell i, exact: clipped by the candidates of ever wider rings until no farther point
 * can cut it. Corners relative to p_i; labels index v->c. */
static int cell(vor *v, int i, poly *P)
{
	double L = v->lx > v->ly ? v->lx : v->ly;
	for (int ring = 1;; ring++) {
		int rc = gather(v, i, ring);
		if (rc)
			return rc;
		P->n = 4;
		double sq[4][2] = {{-L, -L}, {L, -L}, {L, L}, {-L, L}};
		for (int k = 0; k < 4; k++) {
			P->x[k][0] = sq[k][0];
			P->x[k][1] = sq[k][1];
			P->lab[k] = VOR_BOX;
		}
		for (int k = 0; k < v->nc; k++) {
			const double *q = v->c[k].q;
			if (clip(P, q, 0.5 * (q[0] * q[0] + q[1] * q[1]), k))
				return VM_ENUMERIC;
		}
		const double *p = v->p + 2 * i, down[2] = {0, -1}, up[2] = {0, 1};
		if (v->open && (clip(P, down, p[1], VOR_LOW) || clip(P, up, v->ly - p[1], VOR_HIGH)))
			return VM_ENUMERIC;
		double far = 0;
		int boxed = 0;
		for (int k = 0; k < P->n; k++) {
			double d = hypot(P->x[k][0], P->x[k][1]);
			far = d > far ? d : far;
			boxed |= P->lab[k] == VOR_BOX;
		}
		double reach = ring * (v->bw < v->bh ? v->bw : v->bh);
		if (!boxed && 2 * far <= reach)
			return VM_OK;
		if (reach > 4 * L) /* every image that could matter is in: cannot happen */
			return VM_ENUMERIC;
	}
}

static void centroid(const poly *P, double c[2], double *area)
{
	double a = 0, cx = 0, cy = 0;
	for (int k = 0; k < P->n; k++) {
		const double *u = P->x[k], *w = P->x[(k + 1) % P->n];
		double cr = u[0] * w[1] - w[0] * u[1];
		a += cr;
		cx += (u[0] + w[0]) * cr;
		cy += (u[1] + w[1]) * cr;
	}
	*area = 0.5 * a;
	c[0] = cx / (3 * a);
	c[1] = cy / (3 * a);
}

static double wrap1(double x, double l)
{
	x -= l * floor(x / l);
	return x >= l ? 0 : x;
}

/* a coordinate into the box: wrapped if periodic, else (a channel's y) kept in [0, l] */
static double put1(double x, double l, int periodic)
{
	return periodic ? wrap1(x, l) : x < 0 ? 0 : x > l ? l : x;
}

/* ---- naming corners: (point, image) triples up to a common translation; a wall
 * (id VOR_LOW or VOR_HIGH) is one member whatever the translation ---- */
typedef struct key {
	int k[9];
} key;

static int trip_cmp(const int *a, const int *b)
{
	for (int i = 0; i < 3; i++)
		if (a[i] != b[i])
			return a[i] < b[i] ? -1 : 1;
	return 0;
}

static key make_key(const int m[3][3])
{
	key best;
	int have = 0;
	for (int o = 0; o < 3; o++) {
		int t[3][3];
		if (m[o][0] < 0)
			continue; /* a wall has no image to be relative to */
		for (int r = 0; r < 3; r++) {
			int wall = m[r][0] < 0;
			t[r][0] = m[r][0];
			t[r][1] = wall ? 0 : m[r][1] - m[o][1];
			t[r][2] = wall ? 0 : m[r][2] - m[o][2];
		}
		for (int a = 0; a < 3; a++) /* sort the three members */
			for (int b = a + 1; b < 3; b++)
				if (trip_cmp(t[b], t[a]) < 0)
					for (int z = 0; z < 3; z++) {
						int s = t[a][z];
						t[a][z] = t[b][z];
						t[b][z] = s;
					}
		key k;
		memcpy(k.k, t, sizeof k.k);
		if (!have || memcmp(k.k, best.k, sizeof k.k) < 0) /* any fixed total order */
			best = k;
		have = 1;
	}
	return best;
}

typedef struct table {
	key *keys;
	int *val, cap, n;
} table;

static uint64_t key_hash(const key *k)
{
	return vm_hash64(k->k, sizeof k->k, VM_HASH64_INIT);
}

/* the index of k, inserted as n if new (*fresh = 1); -1 out of memory */
static int table_get(table *t, const key *k, int *fresh)
{
	uint64_t h = key_hash(k);
	for (uint64_t s = h % t->cap;; s = (s + 1) % t->cap) {
		if (t->val[s] < 0) {
			t->keys[s] = *k;
			t->val[s] = t->n++;
			*fresh = 1;
			return t->val[s];
		}
		if (!memcmp(t->keys[s].k, k->k, sizeof k->k)) {
			*fresh = 0;
			return t->val[s];
		}
	}
}

/* One tessellation into a mesh: VM_OK, 1 if degenerate (a corner not three-fold, or on
 * a wall not two cells', a cell past the stride), 2 if the mesh cannot hold it, or an
 * error. */
static int build(vor *v, vm_mesh **out, char *err, int errlen)
{
	int n = v->n, rc;
	table t = {0};
	t.cap = 8 * n + 16;
	t.keys = malloc(t.cap * sizeof(key));
	t.val = malloc(t.cap * sizeof(int));
	int *cv = malloc((size_t)n * VM_LATTICE_STRIDE * sizeof(int)), *cnv = malloc(n * sizeof(int));
	double *xv = malloc(2 * (size_t)(2 * n + 8) * sizeof(double));
	int *uses = calloc(2 * n + 8, sizeof(int)), *onwall = calloc(2 * n + 8, sizeof(int));
	rc = t.keys && t.val && cv && cnv && xv && uses && onwall ? VM_OK : VM_ENOMEM;
	if (!rc)
		for (int s = 0; s < t.cap; s++)
			t.val[s] = -1;
	double eps = 1e-7 * sqrt(v->lx * v->ly / n);
	for (int i = 0; i < n && !rc; i++) {
		poly P;
		if ((rc = cell(v, i, &P)))
			break;
		if (P.n > VM_LATTICE_STRIDE) {
			rc = 1;
			break;
		}
		cnv[i] = P.n;
		for (int k = 0; k < P.n; k++) {
			const double *a = P.x[k], *b = P.x[(k + 1) % P.n];
			if (hypot(a[0] - b[0], a[1] - b[1]) < eps) { /* four points nearly cocircular */
				rc = 1;
				break;
			}
			/* corner k: where the edges k - 1 and k meet (a bisector and a wall at most) */
			int la = P.lab[(k + P.n - 1) % P.n], lb = P.lab[k], m[3][3] = {{i, 0, 0}};
			if ((la < 0 && lb < 0) || la == VOR_BOX || lb == VOR_BOX) {
				rc = 1; /* two walls meet only in a channel thinner than a cell */
				break;
			}
			int ms[2] = {la, lb};
			for (int z = 0; z < 2; z++) {
				const cand *cz = ms[z] >= 0 ? &v->c[ms[z]] : NULL;
				m[1 + z][0] = cz ? cz->id : ms[z];
				m[1 + z][1] = cz ? cz->sx : 0;
				m[1 + z][2] = cz ? cz->sy : 0;
			}
			int wall = la < 0 ? la : lb < 0 ? lb : 0;
			key kk = make_key(m);
			int fresh, id = t.n < 2 * n + 8 ? table_get(&t, &kk, &fresh) : -1;
			if (id < 0 || id >= 2 * n + 8) {
				rc = 1; /* more corners than a three-fold tessellation has */
				break;
			}
			if (fresh) {
				xv[2 * id] = wrap1(v->p[2 * i] + a[0], v->lx);
				xv[2 * id + 1] = put1(v->p[2 * i + 1] + a[1], v->ly, !v->open);
				if (wall) /* on the wall line exactly */
					xv[2 * id + 1] = wall == VOR_LOW ? 0 : v->ly;
				onwall[id] = wall != 0;
			}
			uses[id]++;
			cv[(size_t)i * VM_LATTICE_STRIDE + k] = id;
		}
	}
	/* on a torus a tessellation of n cells with three-fold corners has 2n corners; on a
	 * channel's cylinder too, when each corner on a wall is two cells' (and three
	 * junctions'): V - E + F = 0 with 2E = 3V */
	if (!rc && t.n != 2 * n)
		rc = 1;
	for (int k = 0; !rc && k < t.n; k++)
		if (uses[k] != (onwall[k] ? 2 : 3))
			rc = 1;
	vm_mesh *m = NULL;
	if (!rc)
		rc = vm_mesh_alloc(&m, t.n, n, VM_LATTICE_STRIDE);
	if (!rc) {
		m->box.lx = v->lx;
		m->box.ly = v->ly;
		m->box.periodic_x = 1;
		m->box.periodic_y = !v->open;
		memcpy(m->x, xv, 2 * (size_t)t.n * sizeof(double));
		for (int c = 0; c < n; c++) {
			m->cell_nv[c] = cnv[c];
			memcpy(vm_cell_verts(m, c), cv + (size_t)c * VM_LATTICE_STRIDE,
			       cnv[c] * sizeof(int));
		}
		vm_mesh_wrap(m);
		memset(m->image, 0, 2 * (size_t)t.n * sizeof(int));
		if (vm_mesh_build_adjacency(m, err, errlen)) {
			vm_mesh_free(m);
			m = NULL;
			rc = 2; /* not a mesh (a tiny box): points to be drawn anew */
		}
	}
	free(t.keys);
	free(t.val);
	free(cv);
	free(cnv);
	free(xv);
	free(uses);
	free(onwall);
	*out = m;
	return rc;
}

/* relax Lloyd iterations: each point to its cell's centroid */
static int relax_points(vor *v, int relax)
{
	int rc = VM_OK;
	for (int it = 0; it < relax && !rc; it++) {
		if ((rc = bins_make(v)))
			break;
		double *np = malloc(2 * (size_t)v->n * sizeof(double));
		if (!np)
			return VM_ENOMEM;
		memcpy(np, v->p, 2 * (size_t)v->n * sizeof(double));
		for (int i = 0; i < v->n && !rc; i++) {
			poly P;
			double c[2], a;
			if ((rc = cell(v, i, &P)))
				break;
			centroid(&P, c, &a);
			np[2 * i] = wrap1(v->p[2 * i] + c[0], v->lx);
			np[2 * i + 1] = put1(v->p[2 * i + 1] + c[1], v->ly, !v->open);
		}
		free(v->p);
		v->p = np;
	}
	return rc;
}

/* The mesh of the points' tessellation; a degenerate one (four points nearly on a
 * circle) has every point moved by ~1e-6 cell sizes and is made again. */
static int tessellate(vor *v, vm_rng *r, double a0, vm_mesh **out, char *err, int errlen)
{
	double jig = 1e-6 * sqrt(a0);
	for (int attempt = 0;; attempt++) {
		int rc = bins_make(v);
		if (!rc)
			rc = build(v, out, err, errlen);
		if (rc != 1)
			return rc;
		if (attempt == 20) {
			snprintf(err, errlen, "no three-fold Voronoi tessellation after %d small moves "
				 "of the points", attempt);
			return VM_ENUMERIC;
		}
		for (int i = 0; i < v->n; i++) {
			v->p[2 * i] = wrap1(v->p[2 * i] + jig * (2 * vm_rng_uniform(r) - 1), v->lx);
			v->p[2 * i + 1] = put1(v->p[2 * i + 1] + jig * (2 * vm_rng_uniform(r) - 1),
					       v->ly, !v->open);
		}
	}
}

int vm_lattice_voronoi(vm_mesh **out, const vm_lattice_spec *s, int relax, vm_rng *r,
		       char *err, int errlen)
{
	if (s->nx < 3 || s->ny < 3) {
		snprintf(err, errlen, "a Voronoi tissue needs at least 3 x 3 cells, got %d x %d",
			 s->nx, s->ny);
		return VM_EINVAL;
	}
	if (!(s->cell_area > 0)) {
		snprintf(err, errlen, "cell area must be > 0, got %g", s->cell_area);
		return VM_EINVAL;
	}
	if ((long long)s->nx * s->ny * 2 > VM_MESH_MAX_VERTICES) {
		snprintf(err, errlen, "a %d x %d Voronoi tissue has %lld vertices; a mesh holds at "
			 "most %d", s->nx, s->ny, 2LL * s->nx * s->ny, VM_MESH_MAX_VERTICES);
		return VM_EINVAL;
	}
	/* the box of the hexagonal lattice of the same counts: n cells of mean area A0 */
	double side = sqrt(2 * s->cell_area / (3 * sqrt(3.0)));
	vor v = {0};
	v.n = s->nx * s->ny;
	v.open = !s->periodic_y;
	v.lx = s->nx * sqrt(3.0) * side;
	v.ly = s->ny * 1.5 * side;
	v.p = malloc(2 * (size_t)v.n * sizeof(double));
	if (!v.p)
		return VM_ENOMEM;
	int rc = VM_OK;
	/* in a box a few cells wide a cell can meet another through two images (two
	 * junctions between the same two vertices), which a mesh cannot hold: such a draw is
	 * refused by the mesh's own checks and the points drawn anew */
	for (int draw = 0; draw < 20; draw++) {
		for (int i = 0; i < v.n; i++) {
			v.p[2 * i] = v.lx * vm_rng_uniform(r);
			v.p[2 * i + 1] = v.ly * vm_rng_uniform(r);
		}
		if (!(rc = relax_points(&v, relax)))
			rc = tessellate(&v, r, s->cell_area, out, err, errlen);
		if (rc && rc != 2)
			break;
		vm_sound_report rep;
		if (!rc && !vm_mesh_sound(*out, VM_SOUND_START, 0, 0, &rep))
			break;
		if (!rc) {
			snprintf(err, errlen, "%s", rep.why);
			vm_mesh_free(*out);
		}
		*out = NULL;
		rc = VM_ENUMERIC; /* err says why, if this was the last draw */
	}
	if (rc && !err[0])
		snprintf(err, errlen, "%s", vm_strerror(rc));
	free(v.p);
	free(v.bstart);
	free(v.bpts);
	free(v.c);
	return rc;
}
