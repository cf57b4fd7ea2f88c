/* A tissue covers its box: what vm_run_create checks of every starting mesh before it runs,
 * beyond vm_mesh_validate's per-cell soundness. A state file can hold cells that are each
 * sound and yet overlap, leave holes, or sit in a box no cell fills; the model (docs/model.md,
 * "Tissue and energy", "Tissues and boundaries") is a confluent tiling, so those are refused here, naming what is off.
 *
 * - The box: each length finite and in (0, VM_BOX_MAX] (a 1e308 box overflows every area).
 * - Periodic in x and y: every junction is shared by exactly two cells, and the cells'
 *   signed areas sum to lx ly.
 * - Periodic in x only, with fixed vertices (a channel): a junction with one cell has both
 *   ends fixed (it lies along a wall), and the areas sum to lx ly, the area between walls
 *   at y = 0 and y = ly (the channel plugin checks that the fixed vertices lie on them).
 * - Anything else (a free tissue): no tiling to check.
 * The areas must agree to VM_TILE_TOL relative: a tiling's signed areas sum to its box's
 * exactly but for round-off (~1e-13 here), while one cell lying over another adds its
 * whole area. */
#include <stdio.h>

#include "tissue/tissue.h"
#include "vmflow/geom.h"

int vm_mesh_check_tiling(const vm_mesh *m, char *err, int errlen)
{
	const vm_box *b = &m->box;
	if (!(b->lx > 0 && b->lx <= VM_BOX_MAX && b->ly > 0 && b->ly <= VM_BOX_MAX)) {
		snprintf(err, errlen, "the box is %g x %g; expected lengths in (0, %g]", b->lx,
			 b->ly, VM_BOX_MAX);
		return VM_EMESH;
	}
	int nfixed = 0;
	for (int i = 0; i < m->nv; i++)
		nfixed += m->fixed[i];
	int walls = b->periodic_x && !b->periodic_y && nfixed > 0;
	if (!(b->periodic_x && b->periodic_y) && !walls)
		return VM_OK;
	for (int e = 0; e < m->ne; e++) {
		int n = vm_junction_cells(m, e), a = m->edge[2 * e], c = m->edge[2 * e + 1];
		if (n == 2 || (n == 1 && walls && m->fixed[a] && m->fixed[c]))
			continue;
		snprintf(err, errlen, "junction %d (vertices %d-%d) belongs to %d cell%s: %s", e, a,
			 c, n, n == 1 ? "" : "s",
			 walls ? "only junctions along a wall (both ends fixed) may have one cell"
			       : "in a periodic box every junction is shared by two cells (a hole "
				 "or an overlap)");
		return VM_EMESH;
	}
	double sum = vm_mesh_total_area(m, m->x), box = b->lx * b->ly;
	if (!(fabs(sum - box) <= VM_TILE_TOL * box)) {
		snprintf(err, errlen, "the cells do not tile the %s: their areas sum to %.12g, the "
			 "%s holds %.12g (relative difference %.3g; at most %g)",
			 walls ? "channel" : "box", sum, walls ? "channel between its walls" : "box",
			 box, fabs(sum - box) / box, VM_TILE_TOL);
		return VM_EMESH;
	}
	return VM_OK;
}
