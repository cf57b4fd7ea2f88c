/* Mesh storage, copies, wrapping into the box, and the adjacency built from the cell lists.
 * What a sound mesh is, is soundness.c's. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tissue/tissue.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

double vm_mesh_bytes(double nv, double nc, int cstride)
{
	/* x f v, fixed, image, vdeg, vnb vedge vcell, edge; cell_nv, cell_v, type, shift, wall */
	double per_v = 6 * sizeof(double) + 1 + 2 * sizeof(int) + sizeof(int) +
		       4 * VM_MAXDEG * sizeof(int);
	double per_c = sizeof(int) * (1.0 + cstride + 1 + 2) + 1;
	return sizeof(vm_mesh) + nv * per_v + nc * per_c;
}

int vm_mesh_alloc(vm_mesh **out, int nv, int nc, int cstride)
{
	if (nv < 0 || nc < 0 || nv > VM_MESH_MAX_VERTICES || nc > VM_MESH_MAX_VERTICES ||
	    cstride < 1)
		return VM_EINVAL;
	vm_mesh *m = calloc(1, sizeof(*m));
	if (!m)
		return VM_ENOMEM;
	m->nv = nv;
	m->nc = nc;
	m->cstride = cstride;
	m->x = calloc(2 * (size_t)nv, sizeof(double));
	m->f = calloc(2 * (size_t)nv, sizeof(double));
	m->v = calloc(2 * (size_t)nv, sizeof(double));
	m->fixed = calloc((size_t)nv, 1);
	m->image = calloc(2 * (size_t)nv, sizeof(int));
	m->cell_nv = calloc((size_t)nc, sizeof(int));
	m->cell_v = calloc((size_t)nc * cstride, sizeof(int));
	m->cell_type = calloc((size_t)nc, sizeof(int));
	m->cell_shift = calloc(2 * (size_t)nc, sizeof(int));
	m->cell_wall = calloc((size_t)nc, 1);
	m->cell_polarity = malloc((size_t)(nc ? nc : 1) * sizeof(double));
	for (int c = 0; m->cell_polarity && c < nc; c++)
		m->cell_polarity[c] = NAN;
	m->vdeg = calloc((size_t)nv, sizeof(int));
	m->vnb = malloc(VM_MAXDEG * (size_t)nv * sizeof(int));
	m->vedge = malloc(VM_MAXDEG * (size_t)nv * sizeof(int));
	m->vcell = malloc(VM_MAXDEG * (size_t)nv * sizeof(int));
	m->edge = malloc(VM_MAXDEG * (size_t)nv * sizeof(int) + sizeof(int));
	m->ntypes = 1;
	if (!m->x || !m->f || !m->v || !m->fixed || !m->image || !m->cell_nv || !m->cell_v ||
	    !m->cell_type || !m->cell_shift || !m->cell_wall || !m->cell_polarity || !m->vdeg || !m->vnb || !m->vedge ||
	    !m->vcell || !m->edge) {
		vm_mesh_free(m);
		return VM_ENOMEM;
	}
	*out = m;
	return VM_OK;
}

void vm_mesh_free(vm_mesh *m)
{
	if (!m)
		return;
	free(m->x);
	free(m->f);
	free(m->v);
	free(m->fixed);
	free(m->image);
	free(m->cell_nv);
	free(m->cell_v);
	free(m->cell_type);
	free(m->cell_shift);
	free(m->cell_wall);
	free(m->cell_polarity);
	free(m->vdeg);
	free(m->vnb);
	free(m->vedge);
	free(m->vcell);
	free(m->edge);
	free(m);
}

int vm_mesh_assign(vm_mesh *m, const vm_mesh *s)
{
	if (m->nv != s->nv || m->nc != s->nc || m->cstride != s->cstride)
		return VM_EINVAL;
	size_t nv = (size_t)s->nv, nc = (size_t)s->nc;
	memcpy(m->x, s->x, 2 * nv * sizeof(double));
	memcpy(m->f, s->f, 2 * nv * sizeof(double));
	memcpy(m->v, s->v, 2 * nv * sizeof(double));
	memcpy(m->fixed, s->fixed, nv);
	memcpy(m->image, s->image, 2 * nv * sizeof(int));
	memcpy(m->cell_nv, s->cell_nv, nc * sizeof(int));
	memcpy(m->cell_v, s->cell_v, nc * s->cstride * sizeof(int));
	memcpy(m->cell_type, s->cell_type, nc * sizeof(int));
	memcpy(m->cell_shift, s->cell_shift, 2 * nc * sizeof(int));
	memcpy(m->cell_wall, s->cell_wall, nc);
	memcpy(m->cell_polarity, s->cell_polarity, nc * sizeof(double));
	memcpy(m->vdeg, s->vdeg, nv * sizeof(int));
	memcpy(m->vnb, s->vnb, VM_MAXDEG * nv * sizeof(int));
	memcpy(m->vedge, s->vedge, VM_MAXDEG * nv * sizeof(int));
	memcpy(m->vcell, s->vcell, VM_MAXDEG * nv * sizeof(int));
	memcpy(m->edge, s->edge, 2 * (size_t)s->ne * sizeof(int));
	m->ne = s->ne;
	m->box = s->box;
	m->ntypes = s->ntypes;
	m->topo_version = s->topo_version;
	return VM_OK;
}

int vm_mesh_copy(vm_mesh **out, const vm_mesh *s)
{
	vm_mesh *m;
	int rc = vm_mesh_alloc(&m, s->nv, s->nc, s->cstride);
	if (rc)
		return rc;
	vm_mesh_assign(m, s);
	*out = m;
	return VM_OK;
}

int vm_mesh_restride(vm_mesh *m, int cstride)
{
	if (cstride <= m->cstride)
		return VM_OK;
	int *nv = calloc((size_t)m->nc * cstride, sizeof(int));
	if (!nv)
		return VM_ENOMEM;
	for (int c = 0; c < m->nc; c++)
		memcpy(nv + (size_t)c * cstride, m->cell_v + (size_t)c * m->cstride,
		       m->cell_nv[c] * sizeof(int));
	free(m->cell_v);
	m->cell_v = nv;
	m->cstride = cstride;
	return VM_OK;
}

/* The first slot of v: with SSE2, four slots a compare into a mask, for the slots up to
 * the cell's length rounded up to four (within the stride: read, not looked at past the
 * length), so that the loop's count is the cell's quarter-length, the same for most
 * cells, and not where v is, which differs at every call (the T1 pass asks ~200 times a
 * step, and a branch on the slot missed at nearly every one). */
int vm_cell_find(const vm_mesh *m, int c, int v)
{
	const int *cv = vm_cell_verts(m, c);
	int n = m->cell_nv[c];
#if defined(__SSE2__)
	if (n <= 32 && ((n + 3) & ~3) <= m->cstride) {
		const __m128i vv = _mm_set1_epi32(v);
		uint32_t hit = 0;
		for (int k = 0; k < n; k += 4) {
			__m128i q = _mm_cmpeq_epi32(_mm_loadu_si128((const __m128i *)(cv + k)), vv);
			hit |= (uint32_t)_mm_movemask_ps(_mm_castsi128_ps(q)) << k;
		}
		hit &= n < 32 ? (1u << n) - 1 : ~0u;
		return hit ? __builtin_ctz(hit) : -1;
	}
#endif
	for (int k = 0; k < n; k++)
		if (cv[k] == v)
			return k;
	return -1;
}

int vm_junction_cells(const vm_mesh *m, int e)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1], n = 0;
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = m->vcell[VM_MAXDEG * a + s];
		n += c >= 0 && vm_cell_find(m, c, b) >= 0;
	}
	return n;
}

void vm_mesh_mark_walls(vm_mesh *m)
{
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		m->cell_wall[c] = 0;
		for (int k = 0; k < m->cell_nv[c]; k++)
			if (m->fixed[cv[k]])
				m->cell_wall[c] = 1;
	}
}

/* image counts saturate far beyond any real run: an exploding position (caught by the
 * watchdog) must not overflow them */
static void add_image(int *img, double k)
{
	double v = (double)*img + k;
	*img = v > 1e9 ? 1000000000 : v < -1e9 ? -1000000000 : (int)v;
}

void vm_mesh_wrap_vertex(vm_mesh *m, int i)
{
	double *p = m->x + 2 * i;
	if (m->box.periodic_x && (p[0] < 0 || p[0] >= m->box.lx)) {
		double k = floor(p[0] / m->box.lx);
		p[0] -= k * m->box.lx;
		if (p[0] >= m->box.lx) /* -tiny / L rounds to -1 and back to L */
			p[0] = 0;
		add_image(&m->image[2 * i], k);
	}
	if (m->box.periodic_y && (p[1] < 0 || p[1] >= m->box.ly)) {
		double k = floor(p[1] / m->box.ly);
		p[1] -= k * m->box.ly;
		if (p[1] >= m->box.ly)
			p[1] = 0;
		add_image(&m->image[2 * i + 1], k);
	}
}

void vm_mesh_wrap(vm_mesh *m)
{
	/* 64 vertices at a time, tested without branches (a vertex's two compares in one
	 * vector op, counted); a block with a vertex outside the box gives each of its
	 * vertices the call, which wraps only those outside (NaN compares false: as the
	 * per-vertex test, it is not wrapped) */
	const vm_v2d lo = {m->box.periodic_x ? 0 : -INFINITY, m->box.periodic_y ? 0 : -INFINITY};
	const vm_v2d hi = {m->box.periodic_x ? m->box.lx : INFINITY,
			   m->box.periodic_y ? m->box.ly : INFINITY};
	const vm_v2d *X = (const vm_v2d *)m->x;
	for (int b = 0; b < m->nv; b += 64) {
		int e = b + 64 < m->nv ? b + 64 : m->nv;
		vm_v2l out = {0, 0};
		for (int i = b; i < e; i++)
			out -= (X[i] < lo) + (X[i] >= hi);
		if (out[0] | out[1])
			for (int i = b; i < e; i++)
				vm_mesh_wrap_vertex(m, i);
	}
}

int vm_mesh_build_adjacency(vm_mesh *m, char *err, int errlen)
{
	int nv = m->nv;
	unsigned char *dir = calloc(VM_MAXDEG * (size_t)nv, 1);
	if (!dir) {
		snprintf(err, errlen, "out of memory for the adjacency of %d vertices", nv);
		return VM_ENOMEM;
	}
	for (int i = 0; i < VM_MAXDEG * nv; i++)
		m->vnb[i] = m->vedge[i] = m->vcell[i] = -1;
	memset(m->vdeg, 0, nv * sizeof(int));
	m->ne = 0;
	m->ntypes = 1;
	int rc = VM_OK;
	for (int c = 0; c < m->nc && !rc; c++) {
		const int *cv = vm_cell_verts(m, c);
		int n = m->cell_nv[c];
		if (m->cell_type[c] < 0 || m->cell_type[c] >= VM_MAX_TYPES) {
			snprintf(err, errlen, "cell %d has type %d; expected 0..%d", c,
				 m->cell_type[c], VM_MAX_TYPES - 1);
			rc = VM_EMESH;
			break;
		}
		if (m->cell_type[c] + 1 > m->ntypes)
			m->ntypes = m->cell_type[c] + 1;
		for (int k = 0; k < n; k++) {
			int a = cv[k], b = cv[(k + 1) % n];
			int *vc = m->vcell + VM_MAXDEG * a, s;
			for (s = 0; s < VM_MAXDEG && vc[s] >= 0; s++)
				;
			if (s == VM_MAXDEG) {
				snprintf(err, errlen, "vertex %d belongs to more than %d cells", a,
					 VM_MAXDEG);
				rc = VM_EMESH;
				break;
			}
			vc[s] = c;
			int sa = vm_mesh_nb_slot(m, a, b);
			if (sa < 0) {
				if (m->vdeg[a] == VM_MAXDEG || m->vdeg[b] == VM_MAXDEG) {
					snprintf(err, errlen,
						 "vertex %d has more than %d junctions",
						 m->vdeg[a] == VM_MAXDEG ? a : b, VM_MAXDEG);
					rc = VM_EMESH;
					break;
				}
				int e = m->ne++;
				m->edge[2 * e] = a;
				m->edge[2 * e + 1] = b;
				sa = m->vdeg[a]++;
				int sb = m->vdeg[b]++;
				m->vnb[VM_MAXDEG * a + sa] = b;
				m->vedge[VM_MAXDEG * a + sa] = e;
				m->vnb[VM_MAXDEG * b + sb] = a;
				m->vedge[VM_MAXDEG * b + sb] = e;
			}
			if (dir[VM_MAXDEG * a + sa]) {
				snprintf(err, errlen,
					 "junction %d-%d is traversed a->b by two cells "
					 "(cells not consistently counter-clockwise)",
					 a, b);
				rc = VM_EMESH;
				break;
			}
			dir[VM_MAXDEG * a + sa] = 1;
		}
	}
	free(dir);
	vm_mesh_mark_walls(m);
	m->topo_version++;
	return rc;
}
