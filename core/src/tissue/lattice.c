/* Hexagonal tissue builder and the seeded start perturbation. */
#include <stdio.h>
#include <string.h>

#include "tissue/tissue.h"
#include "vmflow/error.h"
#include "vmflow/lattice.h"

typedef struct hexgrid {
	int nx, ny, pery;
} hexgrid;

/* Each cell (i, r) owns two vertices: its top T (k = 0) and its upper-right UR (k = 1).
 * With open y a phantom row r = -1 supplies the bottom vertices of row 0. */
static int vid(const hexgrid *g, int i, int r, int k)
{
	i = ((i % g->nx) + g->nx) % g->nx;
	int base = g->pery ? ((r % g->ny) + g->ny) % g->ny : r + 1;
	return 2 * (base * g->nx + i) + k;
}

void vm_lattice_counts(const vm_lattice_spec *s, long long *nv, long long *nc)
{
	/* each count below 2^31: the products fit a long long whatever the ints are */
	long long nx = s->nx > 0 ? s->nx : 0, ny = s->ny > 0 ? s->ny : 0;
	*nv = 2 * nx * (s->periodic_y ? ny : ny + 1);
	*nc = nx * ny;
}

int vm_lattice_hex(vm_mesh **out, const vm_lattice_spec *s, char *err, int errlen)
{
	if (s->nx < 3) {
		snprintf(err, errlen, "a periodic lattice needs at least 3 cells along x, got %d",
			 s->nx);
		return VM_EINVAL;
	}
	if (s->periodic_y ? (s->ny < 4 || s->ny % 2) : s->ny < 1) {
		snprintf(err, errlen, "%d rows: a periodic lattice needs an even number >= 4 of rows, "
			 "a channel at least 1", s->ny);
		return VM_EINVAL;
	}
	if (!(s->cell_area > 0)) {
		snprintf(err, errlen, "cell area must be > 0, got %g", s->cell_area);
		return VM_EINVAL;
	}
	long long nvl, ncl;
	vm_lattice_counts(s, &nvl, &ncl);
	if (nvl > VM_MESH_MAX_VERTICES) {
		snprintf(err, errlen, "a %d x %d lattice has %lld vertices; a mesh holds at most %d",
			 s->nx, s->ny, nvl, VM_MESH_MAX_VERTICES);
		return VM_EINVAL;
	}
	hexgrid g = {s->nx, s->ny, s->periodic_y};
	int nv = (int)nvl, nc = (int)ncl;
	vm_mesh *m;
	int rc = vm_mesh_alloc(&m, nv, nc, VM_LATTICE_STRIDE);
	if (rc) {
		char b[32];
		snprintf(err, errlen, "out of memory for a %d x %d lattice (%d vertices, %s)", s->nx,
			 s->ny, nv, vm_mem_format(vm_mesh_bytes(nv, nc, VM_LATTICE_STRIDE), b,
						  sizeof b));
		return rc;
	}
	/* A = (3 sqrt 3 / 2) s^2; width w = sqrt 3 s; row spacing 1.5 s */
	double side = sqrt(2 * s->cell_area / (3 * sqrt(3.0)));
	double w = sqrt(3.0) * side, h = 1.5 * side;
	m->box.lx = s->nx * w;
	m->box.ly = s->ny * h;
	m->box.periodic_x = 1;
	m->box.periodic_y = s->periodic_y;
	for (int r = s->periodic_y ? 0 : -1; r < s->ny; r++)
		for (int i = 0; i < s->nx; i++) {
			double cx = (i + 0.5 + 0.5 * (r & 1)) * w, cy = (r + 0.5) * h;
			int t = vid(&g, i, r, 0), u = vid(&g, i, r, 1);
			m->x[2 * t] = cx;
			m->x[2 * t + 1] = cy + side;
			m->x[2 * u] = cx + 0.5 * w;
			m->x[2 * u + 1] = cy + 0.5 * side;
		}
	for (int r = 0; r < s->ny; r++)
		for (int i = 0; i < s->nx; i++) {
			int c = r * s->nx + i, p = r & 1;
			int se = i + p, sw = i + p - 1;
			int *cv = vm_cell_verts(m, c);
			cv[0] = vid(&g, i, r, 0);          /* top */
			cv[1] = vid(&g, i - 1, r, 1);      /* upper left */
			cv[2] = vid(&g, sw, r - 1, 0);     /* lower left */
			cv[3] = vid(&g, sw, r - 1, 1);     /* bottom */
			cv[4] = vid(&g, se, r - 1, 0);     /* lower right */
			cv[5] = vid(&g, i, r, 1);          /* upper right */
			m->cell_nv[c] = 6;
		}
	vm_mesh_wrap(m);
	memset(m->image, 0, 2 * (size_t)nv * sizeof(int)); /* the lattice is the origin */
	rc = vm_mesh_build_adjacency(m, err, errlen);
	if (rc) {
		vm_mesh_free(m);
		return rc;
	}
	*out = m;
	return VM_OK;
}

void vm_mesh_perturb(vm_mesh *m, double amp, vm_rng *r)
{
	for (int i = 0; i < m->nv; i++) {
		if (m->fixed[i])
			continue;
		double a = amp * vm_rng_uniform(r), th = 2 * M_PI * vm_rng_uniform(r);
		double ly = m->box.ly, *y = m->x + 2 * i + 1;
		m->x[2 * i] += a * cos(th);
		*y += a * sin(th);
		while (!m->box.periodic_y && (*y < 0 || *y > ly)) /* (more than once: amp > ly) */
			*y = *y < 0 ? -*y : 2 * ly - *y;
	}
	vm_mesh_wrap(m);
}
