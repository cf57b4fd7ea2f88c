/* The tissue layer (see base/base.h for the layers): the mesh, its geometry, lattices
 * and T1s, whose interfaces plugins share (vmflow/mesh.h, geom.h, lattice.h, t1.h), and
 * what only the core asks of a mesh: the soundness rule, in parts. Needs only base/. */
#ifndef VMFLOW_TISSUE_H
#define VMFLOW_TISSUE_H

#include "../base/base.h"
#include "vmflow/geom.h"
#include "vmflow/lattice.h"
#include "vmflow/mesh.h"
#include "vmflow/t1.h"

/* ---- the geometry on the run's threads (geom.c) ---- */
/* vm_geom_eval with its cells on pool's threads (NULL: the caller's): the same bits; with
 * zero, those cells' coefficients zeroed too, cell by cell (zero sized for m first:
 * VM_ENOMEM if it cannot be), the serial pass vm_cell_coef_reset would make on the
 * threads. */
int vm_geom_eval_on(vm_geom *g, const vm_mesh *m, const double *x, vm_cell_coef *zero,
		    vm_pool *pool);
/* Room for nc cells' coefficients, their values left as they are: VM_OK or VM_ENOMEM. */
int vm_cell_coef_size(vm_cell_coef *cc, int nc);
/* Each vertex's corners: the cells it is in, in increasing order, and the slots of the
 * geometry (vm_geom.off) of the sides before and after it there; what a gather over
 * vertices reads. Rebuilt when the mesh, its topology (topo_version) or its counts
 * change. Zero-initialise; free with vm_corners_free. */
typedef struct vm_corners {
	const vm_mesh *mesh;
	uint64_t version;
	int nv, nc, cap, ok;
	long slots;
	int *cell; /* [VM_MAXDEG nv], -1 past the vertex's cells */
	int *slot; /* [2 VM_MAXDEG nv] */
} vm_corners;
/* VM_OK; VM_EMESH when the vertices' cells (vcell) are not the cells' vertices;
 * VM_ENOMEM. */
int vm_corners_update(vm_corners *vc, const vm_mesh *m, const vm_geom *g, vm_pool *pool);
void vm_corners_free(vm_corners *vc);
/* vm_cell_coef_apply as a gather over vertices on pool's threads, each vertex adding its
 * cells' terms in the order the scatter over cells does: the same bits as
 * vm_cell_coef_apply, which it falls back to on one thread or corners it cannot map.
 * fresh: f holds nothing yet (not even zeros): the forces are written, not added, as
 * if onto f zeroed first; the corner map, when it must be made anew, is then made in
 * the gather's own items. */
void vm_cell_coef_apply_on(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m,
			   double *f, int fresh, vm_corners *vc, vm_pool *pool);

/* ---- the T1 pass on the run's threads (t1.c) ---- */
/* vm_t1_pass_listed with the turn-over looks due at its start (of the junctions no calm
 * settles) made first on pool's threads; then the pass in order as on one thread,
 * taking a look that found nothing for the junctions no T1 of the pass has come near:
 * the same T1s, in the same order, the same list and counts. */
int vm_t1_pass_listed_on(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
			 double new_len, double turnover, vm_t1_veto_fn veto,
			 vm_t1_place_fn place, void *vdata, vm_t1_done_fn done, void *ddata,
			 vm_pool *pool);
/* The listed pass's bookkeeping after a T1 of junction e (its cells and rewired junctions
 * cc, its ends at old before it): the looks' dues (due, at the pass's total; turnover)
 * brought forward or made due as the pass does after a kept T1. For the test that holds
 * it to the walk it replaced, bit for bit. */
void vm_t1_due_mark(const vm_mesh *m, double *due, double total, double turnover, int e,
		    const vm_t1_cells *cc, const double old[2][2]);
/* The T1 pass's quick look at cell c: 1 only if vm_cell_defect finds it sound (it is
 * star-shaped from the mean of its vertices, by a margin above round-off); 0 says
 * nothing, and the pass asks vm_cell_defect. */
int vm_t1_cell_quick_sound(const vm_mesh *m, int c);
/* how far every vertex of cell c may move (relative to a common translation) while c
 * stays a simple polygon, as the listed T1 pass knows it (> 0), 0 if too little to count,
 * -1 if the quick look does not pass c (tests) */
double vm_t1_cell_margin(const vm_mesh *m, int c);

/* ---- the soundness rule (soundness.c) ----
 * "m is a sound tissue", in parts a caller asks for by flags. Each part is one function
 * of soundness.c; they run in this order and the first defect ends the look. The geometric
 * parts (AREA to TILING) and TOPOLOGY follow the cells' vertex lists: TOPOLOGY checks
 * those in range itself, the others trust them (ask INDICES or TOPOLOGY with them for a
 * mesh not built by vm_mesh_build_adjacency). */
enum {
	/* every count, flag and index in range, the box a box (flags 0 or 1, lengths finite,
	 * positive where periodic), each vertex's adjacency slots agreeing with the junction
	 * list: a mesh from bytes, before any other part follows an index */
	VM_SOUND_INDICES = 1 << 0,
	VM_SOUND_MOTION = 1 << 1,   /* every force and velocity finite */
	VM_SOUND_FINITE = 1 << 2,   /* every coordinate finite */
	/* each cell 3 or more distinct vertices, consecutive ones joined by a junction, each
	 * listing the cell; each junction of one or two cells, listed by its first end */
	VM_SOUND_TOPOLOGY = 1 << 3,
	VM_SOUND_AREA = 1 << 4,     /* each cell of positive signed area (counter-clockwise) */
	/* each cell of positive area and simple: no two of its junctions cross (by
	 * VM_CROSS_EPS, vm_segments_cross); the watchdog lets a run warn and go on past this */
	VM_SOUND_SIMPLE = 1 << 5,
	VM_SOUND_TOTAL = 1 << 6,    /* the cells' areas sum to area0, within tol relative */
	VM_SOUND_TILING = 1 << 7,   /* the cells tile the box (soundness.c says how) */
};
/* what vm_mesh_validate asks: a mesh whose model terms are defined */
#define VM_SOUND_MESH (VM_SOUND_FINITE | VM_SOUND_TOPOLOGY | VM_SOUND_AREA)
/* a mesh a run starts from (a pipeline's tissue, a state file, a checkpoint's) */
#define VM_SOUND_START (VM_SOUND_MESH | VM_SOUND_TILING)
/* a checkpoint's mesh read back from its bytes */
#define VM_SOUND_CHECKPOINT (VM_SOUND_INDICES | VM_SOUND_MOTION | VM_SOUND_MESH)
/* the watchdog's look at a running mesh (vm_watchdog_check) */
#define VM_SOUND_WATCH (VM_SOUND_FINITE | VM_SOUND_SIMPLE | VM_SOUND_TOTAL)
#define VM_BOX_MAX 1e9   /* the longest box side */
#define VM_TILE_TOL 1e-9 /* cell areas against the box's, relative */
/* What vm_mesh_sound found: part is the VM_SOUND_* flag of the part that failed (0:
 * sound); cell, vertex and junction name what is wrong (-1 where none: a defective cell
 * names its first vertex); ki, kj: for a self-intersecting cell, the positions in its list
 * of the vertices starting the two junctions that cross; area: a defective cell's signed
 * area; total: the cells' areas summed (NAN if no geometric part ran). why says it in
 * words: "cell 3 (vertex 7) has signed area -0.2: clockwise or inverted". */
typedef struct {
	int part, cell, vertex, junction, ki, kj;
	double area, total;
	char why[512];
} vm_sound_report;
/* Check the parts what of the rule on m (area0, tol: for VM_SOUND_TOTAL only). VM_OK if
 * sound; else VM_EMESH (VM_ENOMEM if no room to look) with *rep saying what. Changes
 * nothing of m. */
int vm_mesh_sound(const vm_mesh *m, unsigned what, double area0, double tol,
		  vm_sound_report *rep);
/* The cells' signed areas summed as the rule sums them (rep.total): the area0 a run's
 * watchdog holds it to. */
double vm_mesh_sound_area(const vm_mesh *m);

/* Slot of b among the neighbours of a, or -1. */
static inline int vm_mesh_nb_slot(const vm_mesh *m, int a, int b)
{
	for (int k = 0; k < m->vdeg[a]; k++)
		if (m->vnb[VM_MAXDEG * a + k] == b)
			return k;
	return -1;
}

#endif
