/* The tissue layer (see base/base.h for the layers): the mesh, its geometry, lattices
 * and T1s, whose interfaces plugins share (vmflow/mesh.h, geom.h, lattice.h, t1.h), and
 * what only the core asks of a mesh: that it tiles its box. Needs only base/. */
#ifndef VMFLOW_TISSUE_H
#define VMFLOW_TISSUE_H

#include "../base/base.h"
#include "vmflow/geom.h"
#include "vmflow/lattice.h"
#include "vmflow/mesh.h"
#include "vmflow/t1.h"

/* ---- the geometry on the run's threads (geom.c) ---- */
/* vm_geom_eval with its cells on pool's threads (NULL: the caller's): the same bits. */
int vm_geom_eval_on(vm_geom *g, const vm_mesh *m, const double *x, vm_pool *pool);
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
 * vm_cell_coef_apply, which it falls back to on one thread, a small mesh, or corners it
 * cannot map. */
void vm_cell_coef_apply_on(const vm_cell_coef *cc, const vm_geom *g, const vm_mesh *m,
			   double *f, vm_corners *vc, vm_pool *pool);

/* ---- the T1 pass on the run's threads (t1.c) ---- */
/* vm_t1_pass_listed with the quick tests of the junctions it tests (their lengths, the
 * turn-over looks that find nothing) made first on pool's threads; then the pass in
 * order as on one thread, taking those results for the junctions no T1 of the pass has
 * come near: the same T1s, in the same order, the same list and counts. */
int vm_t1_pass_listed_on(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
			 double new_len, double turnover, vm_t1_veto_fn veto,
			 vm_t1_place_fn place, void *vdata, vm_t1_done_fn done, void *ddata,
			 vm_pool *pool);

/* ---- the tiling check (tiling.c) ---- */
#define VM_BOX_MAX 1e9   /* the longest box side */
#define VM_TILE_TOL 1e-9 /* cell areas against the box's, relative */
/* VM_OK if m covers its box (see tiling.c), else VM_EMESH with what is off in err. */
int vm_mesh_check_tiling(const vm_mesh *m, char *err, int errlen);

#endif
