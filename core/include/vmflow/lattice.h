/* Tissue builders (docs/model.md, "Tissues and boundaries"). */
#ifndef VMFLOW_LATTICE_H
#define VMFLOW_LATTICE_H

#include "vmflow/mesh.h"
#include "vmflow/rng.h"

typedef struct vm_lattice_spec {
	int nx, ny;        /* cells along x (periodic) and rows along y */
	double cell_area;  /* area of each regular hexagon (A0) */
	int periodic_y;    /* 0: open top and bottom edges (a channel) */
} vm_lattice_spec;

/* Regular pointy-top hexagons, rows along x, odd rows shifted by half a cell. Periodic
 * in x; in y periodic (ny even, >= 4) or open (ny >= 1). With open y the lattice spans
 * y in [-s/4, 1.5 s ny + s/4] (s = hexagon side), its edge vertices alternating between
 * the two heights; the channel boundary puts them on y = 0 and y = 1.5 s ny, which keeps
 * every edge cell's area. Cell ids run row by row from the bottom (cell = row*nx + col). */
int vm_lattice_hex(vm_mesh **out, const vm_lattice_spec *s, char *err, int errlen);
/* The vertices and cells vm_lattice_hex would build (without overflow for any ints), and
 * the cell stride it gives the mesh. */
void vm_lattice_counts(const vm_lattice_spec *s, long long *nv, long long *nc);
#define VM_LATTICE_STRIDE 16

/* A random tissue (tissue: {lattice: voronoi}): nx ny points uniform in the box of the
 * hexagonal lattice of the same counts (so cells of mean area cell_area), drawn from r,
 * relaxed by `relax` Lloyd iterations, their Voronoi tessellation with three-fold
 * vertices only (voronoi.c). Periodic in x; in y periodic, or open (a channel: the box
 * 0 <= y <= 1.5 s ny, cells clipped by its two wall lines, each corner on a wall two
 * cells' and exactly on the line, where the channel boundary fixes it). */
int vm_lattice_voronoi(vm_mesh **out, const vm_lattice_spec *s, int relax, vm_rng *r,
		       char *err, int errlen);

/* Move every non-fixed vertex by a displacement of magnitude uniform in [0, amp] in a
 * uniformly random direction (docs/model.md, "Tissues and boundaries"), then wrap into the
 * box. In a box open in y (a channel) a move that would take a vertex past y = 0 or
 * y = ly has its y reflected off that line: nothing of a tissue lies beyond its walls. */
void vm_mesh_perturb(vm_mesh *m, double amp, vm_rng *r);

#endif
