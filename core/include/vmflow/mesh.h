/* The vertex-model mesh: vertices, junctions, cells (CCW), periodic box.
 *
 * Layout is for tight loops: coordinates, forces and velocities are contiguous
 * interleaved arrays x[2*i], x[2*i+1]. Cells are vertex lists with a common stride.
 * Every vertex has at most VM_MAXDEG junctions (3 in a confluent tissue, 2 on a free
 * tissue edge). The mesh owns all its arrays; plugins read them through a vm_ctx and
 * must not keep pointers across a topology change (topo_version tells them one happened).
 */
#ifndef VMFLOW_MESH_H
#define VMFLOW_MESH_H

#include <limits.h>
#include <math.h>
#include <stdint.h>

#define VM_MAXDEG 3
#define VM_MAX_TYPES 8
/* The largest mesh: vertex, junction and cell ids are ints, and the arrays are indexed
 * with small multiples of them (2 nv, VM_MAXDEG nv, 2 ne = 3 nv); an eighth of INT_MAX
 * leaves every such product in range. */
#define VM_MESH_MAX_VERTICES (INT_MAX / 8)

typedef struct vm_box {
	double lx, ly;         /* box lengths; used in a direction only if it is periodic */
	int periodic_x, periodic_y;
} vm_box;

typedef struct vm_mesh {
	int nv, nc, ne;
	double *x;              /* [2*nv] positions, wrapped into [0, L) in periodic directions */
	double *f;              /* [2*nv] total force of the last evaluation */
	double *v;              /* [2*nv] velocity of the last evaluation */
	unsigned char *fixed;   /* [nv] 1 = the vertex never moves (wall) */
	int *image;             /* [2*nv] periodic images crossed: unwrapped = x + image * L */

	int cstride;            /* capacity of one cell's vertex list */
	int *cell_nv;           /* [nc] number of vertices of each cell */
	int *cell_v;            /* [nc*cstride] vertex ids, counter-clockwise */
	int *cell_type;         /* [nc] 0 .. VM_MAX_TYPES-1 */
	int *cell_shift;        /* [2*nc] boxes added to a cell's unwrapped centre: kept so that
				   it stays continuous when a T1 takes the cell's first vertex */
	unsigned char *cell_wall; /* [nc] 1 = cell has a fixed vertex */

	int *edge;              /* [2*ne] the two vertices of each junction */
	int *vdeg;              /* [nv] number of junctions at each vertex */
	int *vnb;               /* [VM_MAXDEG*nv] neighbour vertices, -1 past vdeg */
	int *vedge;             /* [VM_MAXDEG*nv] junction ids matching vnb */
	int *vcell;             /* [VM_MAXDEG*nv] cells containing the vertex, -1 padded */

	vm_box box;
	int ntypes;             /* 1 + the largest cell type */
	uint64_t topo_version;  /* bumped by every topology change */
	double *cell_polarity;  /* [nc] each cell's polarity angle (self_propulsion keeps it
				   here, so states and checkpoints carry it); NaN: none */
} vm_mesh;

/* d = b - a with the minimum-image convention of the box. Positions are kept wrapped in
 * the box (integrator stages may stray a little past it), so |b - a| < 1.5 L and one
 * conditional shift suffices: no division or rounding call in the hottest loop. */
static inline void vm_box_delta(const vm_box *bx, const double *a, const double *b,
				double d[2])
{
	double dx = b[0] - a[0], dy = b[1] - a[1];
	if (bx->periodic_x) {
		double h = 0.5 * bx->lx;
		dx = dx > h ? dx - bx->lx : dx < -h ? dx + bx->lx : dx;
	}
	if (bx->periodic_y) {
		double h = 0.5 * bx->ly;
		dy = dy > h ? dy - bx->ly : dy < -h ? dy + bx->ly : dy;
	}
	d[0] = dx;
	d[1] = dy;
}

/* An (x, y) pair as one two-lane vector (GCC and clang vector extension), for the hot
 * loops: one load, one multiply-add, one store per vertex. aligned(8): the pairs of any
 * array of doubles (x, f, v, ...) at even indices. */
typedef double vm_v2d __attribute__((vector_size(16), aligned(8)));
typedef long long vm_v2l __attribute__((vector_size(16), aligned(8)));

/* The box for vm_vbox_delta: lengths (0 where not periodic) and half-lengths (infinite
 * where not periodic). */
typedef struct vm_vbox {
	vm_v2d len, half;
} vm_vbox;

static inline vm_vbox vm_vbox_of(const vm_box *b)
{
	vm_vbox v = {{b->periodic_x ? b->lx : 0, b->periodic_y ? b->ly : 0},
		     {b->periodic_x ? 0.5 * b->lx : INFINITY, b->periodic_y ? 0.5 * b->ly : INFINITY}};
	return v;
}

/* vm_box_delta for a pair: the same conditional shift, by masks instead of branches. */
static inline vm_v2d vm_vbox_delta(const vm_vbox *vb, vm_v2d d)
{
	vm_v2l up = d > vb->half, down = d < -vb->half;
	return d - (vm_v2d)((vm_v2l)vb->len & up) + (vm_v2d)((vm_v2l)vb->len & down);
}

static inline int *vm_cell_verts(const vm_mesh *m, int c)
{
	return m->cell_v + (long)c * m->cstride;
}

/* Allocate a mesh with nv vertices and nc cells of capacity cstride (cells empty).
 * VM_EINVAL for counts outside 0 .. VM_MESH_MAX_VERTICES or cstride < 1, VM_ENOMEM. */
int vm_mesh_alloc(vm_mesh **out, int nv, int nc, int cstride);
/* The bytes vm_mesh_alloc takes for such a mesh (to refuse a tissue too large for the
 * memory before allocating it). */
double vm_mesh_bytes(double nv, double nc, int cstride);
void vm_mesh_free(vm_mesh *m);
int vm_mesh_copy(vm_mesh **out, const vm_mesh *src);
/* Copy src into m, reusing m's arrays; VM_EINVAL (nothing copied) unless both have the
 * same vertex and cell counts and cell stride. */
int vm_mesh_assign(vm_mesh *m, const vm_mesh *src);

/* Rebuild junctions and vertex adjacency from the cell lists; also cell_wall and ntypes.
 * Fails (VM_EMESH, message in err) if a vertex would get more than VM_MAXDEG
 * junctions or a junction is shared by more than two cells. */
int vm_mesh_build_adjacency(vm_mesh *m, char *err, int errlen);

/* Recompute cell_wall from the fixed flags. */
void vm_mesh_mark_walls(vm_mesh *m);

/* Wrap every coordinate into [0, L) along periodic directions, counting the images
 * crossed in m->image (so unwrapped trajectories survive the wrapping). */
void vm_mesh_wrap(vm_mesh *m);
void vm_mesh_wrap_vertex(vm_mesh *m, int i);

/* Grow the stride of the cell lists (keeps contents). */
int vm_mesh_restride(vm_mesh *m, int cstride);

/* Check the invariants the model relies on: every coordinate finite, every junction has
 * one or two cells, every cell is CCW with positive area (vm_cell_defect's) and >= 3
 * distinct vertices, and the junction/vertex adjacency matches the cells: the core's
 * soundness rule (tissue/soundness.c) on the parts a state file is read by. Returns VM_OK
 * or VM_EMESH with a message in err naming the cell, vertex or junction. */
int vm_mesh_validate(const vm_mesh *m, char *err, int errlen);

/* Index of vertex v in cell c, or -1. */
int vm_cell_find(const vm_mesh *m, int c, int v);
/* The number of cells holding both ends of junction e (through vcell and the cells'
 * vertex lists): 2 inside a tissue, 1 along its edge or a wall. */
int vm_junction_cells(const vm_mesh *m, int e);

/* Is cell c a simple polygon of positive area? VM_CELL_SOUND if so; VM_CELL_INVERTED if
 * its signed area is not positive (*area says it: the shoelace sum on the cell unwrapped
 * from its first vertex, the area every soundness check takes); VM_CELL_CROSSED if two of
 * its junctions cross: the junctions that start at its vertices ki and kj (ki < kj,
 * positions in the cell's list). ki, kj, area may be NULL. */
enum { VM_CELL_SOUND = 0, VM_CELL_INVERTED = 1, VM_CELL_CROSSED = 2 };
/* Two segments cross when each one's ends lie on either side of the other's line by more
 * than this (a cross product, length^2): a touch or a collinear overlap is not a crossing,
 * and round-off in a degenerate configuration (a straight corner) never decides one. */
#define VM_CROSS_EPS 1e-13
/* twice the signed area of the triangle a, b, c (> 0: counter-clockwise) */
static inline double vm_orient(const double *a, const double *b, const double *c)
{
	return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}
/* do segments p1-p2 and q1-q2 cross, by VM_CROSS_EPS? (the one rule: the watchdog's cell
 * check and the T1 pass's) */
static inline int vm_segments_cross(const double *p1, const double *p2, const double *q1,
				    const double *q2)
{
	double d1 = vm_orient(q1, q2, p1), d2 = vm_orient(q1, q2, p2), e = VM_CROSS_EPS;
	if (!((d1 > e && d2 < -e) || (d1 < -e && d2 > e))) /* most pairs stop here */
		return 0;
	double d3 = vm_orient(p1, p2, q1), d4 = vm_orient(p1, p2, q2);
	return (d3 > e && d4 < -e) || (d3 < -e && d4 > e);
}
int vm_cell_defect(const vm_mesh *m, int c, double *area, int *ki, int *kj);

#endif
