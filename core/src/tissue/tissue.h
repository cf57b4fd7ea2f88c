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

/* ---- the tiling check (tiling.c) ---- */
#define VM_BOX_MAX 1e9   /* the longest box side */
#define VM_TILE_TOL 1e-9 /* cell areas against the box's, relative */
/* VM_OK if m covers its box (see tiling.c), else VM_EMESH with what is off in err. */
int vm_mesh_check_tiling(const vm_mesh *m, char *err, int errlen);

#endif
