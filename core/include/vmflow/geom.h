/* Shared cell geometry (docs/model.md): area, perimeter, centre, shape tensor.
 * All functions unwrap the cell across periodic boundaries by walking its junction
 * vectors (minimum image) from its first vertex. Positions come from the array x
 * ([2*nv]) so that integrators can evaluate at trial positions. */
#ifndef VMFLOW_GEOM_H
#define VMFLOW_GEOM_H

#include "vmflow/mesh.h"

typedef struct vm_cell_geom {
	double area;      /* signed area: > 0 for a CCW cell */
	double perim;
	double centre[2]; /* geometric centre = mean of the vertices, wrapped into the box */
	double q[3];      /* shape tensor Q_c: q[0] = Qxx, q[1] = Qxy (= -Qyy by tracelessness), q[2] = Qyy */
} vm_cell_geom;

/* The geometry of every cell at positions x, computed once per force evaluation by the
 * core and shared by every force plugin (at->geom of the vm_eval their hooks get). Cell
 * c's sides are slots off[c] .. off[c+1]-1, in the order of its vertices: side k (slot
 * off[c] + k) is the junction vector d = r_{k+1} - r_k (minimum image) with 1/|d|; per
 * cell its signed area and perimeter. */
typedef struct vm_geom {
	int *off;      /* [nc + 1] first slot of each cell */
	double *d;     /* [2 * slots] */
	double *inv_l; /* [slots]; finite (1e150) for a junction of zero length */
	double *area;  /* [nc] */
	double *perim; /* [nc] */
	long cap;      /* slots allocated */
	int cap_cells;
	/* per cell the sum over its sides of d (x) d / |d| ([3 * nc]: xx, xy, yy; the shape
	 * tensor of docs/model.md, "Active nematic stress", before dividing by the
	 * perimeter), computed only when some force plugin asks for it (VM_GEOM_SHAPE in its
	 * geom_needs); else NULL */
	double *shape;
	int want_shape; /* set by the core */
} vm_geom;

/* Fill g for positions x (grows g's arrays as needed); returns VM_OK or VM_ENOMEM. */
int vm_geom_eval(vm_geom *g, const vm_mesh *m, const double *x);
void vm_geom_free(vm_geom *g);

/* Forces that a cell's own shape sets, as two coefficients per cell that the
 * core applies to the cell's vertices in one pass for all plugins that give them
 * (cell_forces in vm_plugin):
 *   f_k += G_c s_k + h_c (u_{k-1} - u_k),   s_k = d_{k-1} + d_k,   u_k = d_k / |d_k|,
 * d_{k-1} and d_k the sides before and after vertex k. With J = [[0, 1], [-1, 0]]:
 * dA/dr_k = J s_k / 2 and dP/dr_k = u_{k-1} - u_k, so an energy E(A, P) gives
 * G = -(dE/dA) J / 2 and h = -dE/dP, and a cell stress sigma (f_k = -sigma J s_k / 2)
 * gives G = -sigma J / 2. */
typedef struct vm_cell_coef {
	double *g; /* [4 * nc]: G_c row-major (xx, xy, yx, yy) */
	double *h; /* [nc] */
	int cap;
} vm_cell_coef;

/* Zeroed coefficients for nc cells (grows cc as needed); VM_OK or VM_ENOMEM. */
int vm_cell_coef_reset(vm_cell_coef *cc, int nc);
void vm_cell_coef_free(vm_cell_coef *cc);
/* Add the coefficients' forces at the geometry g into f[2 * nv]. */
void vm_cell_coef_apply(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m, double *f);

/* Fill g for cell c. want_q = 0 skips the shape tensor. */
void vm_cell_geometry(const vm_mesh *m, const double *x, int c, int want_q, vm_cell_geom *g);

/* Unwrapped vertex positions of cell c relative to its first vertex into rel[2*nv];
 * returns the number of vertices. rel must hold 2*m->cstride doubles. */
int vm_cell_unwrap(const vm_mesh *m, const double *x, int c, double *rel);

/* The cell's vertices as one unbroken polygon placed so that its centre lies in the box
 * (for drawing: a cell across a periodic edge stays whole); pts as for vm_cell_unwrap. */
int vm_cell_polygon(const vm_mesh *m, const double *x, int c, double *pts);

/* Wrap a point into the box. */
void vm_box_wrap_point(const vm_box *b, double p[2]);

/* Centre of cell c (mean of its vertices) unwrapped with the mesh's image counts: a
 * continuous trajectory across periodic boundaries (docs/model.md, "Measurements"). */
void vm_cell_centre_unwrapped(const vm_mesh *m, int c, double out[2]);

/* Cell velocity: mean of m->v over the cell's non-fixed vertices (docs/model.md, "Measurements"). */
void vm_cell_velocity(const vm_mesh *m, int c, double out[2]);

/* Sum of signed cell areas. */
double vm_mesh_total_area(const vm_mesh *m, const double *x);

#endif
