/* The rule "this mesh is a sound tissue", in one home. Every caller that judges a mesh asks
 * vm_mesh_sound for the parts it needs (tissue.h lists them): a state file read in
 * (VM_SOUND_MESH, through vm_mesh_validate), every starting mesh and a generated tissue
 * (VM_SOUND_START), a checkpoint read back (VM_SOUND_CHECKPOINT), the watchdog
 * (VM_SOUND_WATCH); so what each calls a sound tissue is, part by part, the same function.
 * Each part is one function below; they run in the order of the flags and the first defect
 * ends the look, named in the report.
 *
 * One area: a cell's signed area is the shoelace sum of its vertices unwrapped from its
 * first one (cell_judge), for the positive-area part, the self-intersection part, the total
 * the watchdog holds a run to (vm_mesh_sound_area at the start, the cells' sum at each
 * look) and the sum a tiling must reach. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tissue/tissue.h"

static int say(vm_sound_report *rep, int part, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static int say(vm_sound_report *rep, int part, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(rep->why, sizeof rep->why, fmt, ap);
	va_end(ap);
	rep->part = part;
	return VM_EMESH;
}

/* ---- VM_SOUND_INDICES and the cell lists VM_SOUND_TOPOLOGY reads ---- */
/* cell c lists 3 to cstride vertices, each an index of the mesh */
static int cell_list(const vm_mesh *m, int c, vm_sound_report *rep)
{
	int n = m->cell_nv[c];
	rep->cell = c;
	if (n < 3 || n > m->cstride)
		return say(rep, VM_SOUND_TOPOLOGY, "cell %d: %d vertices (expected 3 to %d, the cell "
			   "stride)", c, n, m->cstride);
	const int *cv = vm_cell_verts(m, c);
	for (int k = 0; k < n; k++)
		if (cv[k] < 0 || cv[k] >= m->nv) {
			rep->vertex = cv[k];
			return say(rep, VM_SOUND_TOPOLOGY, "cell %d lists vertex %d (the mesh has %d)",
				   c, cv[k], m->nv);
		}
	rep->cell = -1;
	return VM_OK;
}

/* Every count, flag and index in range and the adjacency consistent with the junction
 * list: what a mesh read from bytes (a checkpoint) is checked for before any other part
 * follows one of its indices. */
static int indices(const vm_mesh *m, vm_sound_report *rep)
{
	int nv = m->nv, nc = m->nc, ne = m->ne;
	const vm_box *b = &m->box;
	if ((b->periodic_x != 0 && b->periodic_x != 1) ||
	    (b->periodic_y != 0 && b->periodic_y != 1) || !isfinite(b->lx) || !isfinite(b->ly) ||
	    (b->periodic_x && !(b->lx > 0)) || (b->periodic_y && !(b->ly > 0)))
		return say(rep, VM_SOUND_INDICES, "box %g x %g (periodic %d, %d) is not a box",
			   b->lx, b->ly, b->periodic_x, b->periodic_y);
	for (int i = 0; i < nv; i++)
		if (m->fixed[i] > 1 || m->vdeg[i] < 0 || m->vdeg[i] > VM_MAXDEG) {
			rep->vertex = i;
			return say(rep, VM_SOUND_INDICES, "vertex %d: fixed flag %d, %d junctions", i,
				   m->fixed[i], m->vdeg[i]);
		}
	for (int c = 0; c < nc; c++) {
		if (cell_list(m, c, rep)) {
			rep->part = VM_SOUND_INDICES;
			return VM_EMESH;
		}
		if (m->cell_type[c] < 0 || m->cell_type[c] >= VM_MAX_TYPES || m->cell_wall[c] > 1) {
			rep->cell = c;
			return say(rep, VM_SOUND_INDICES, "cell %d: type %d, wall flag %d (expected a "
				   "type 0..%d and a flag 0 or 1)", c, m->cell_type[c],
				   m->cell_wall[c], VM_MAX_TYPES - 1);
		}
	}
	for (int e = 0; e < ne; e++) {
		int a = m->edge[2 * e], bb = m->edge[2 * e + 1];
		if (a < 0 || a >= nv || bb < 0 || bb >= nv || a == bb) {
			rep->junction = e;
			return say(rep, VM_SOUND_INDICES, "junction %d joins vertices %d and %d (the "
				   "mesh has %d)", e, a, bb, nv);
		}
	}
	/* each slot of a vertex up to its degree is a junction of it, each one past it empty,
	 * and each junction is in both ends' lists */
	unsigned char *seen = calloc((size_t)ne, 1);
	if (!seen) {
		say(rep, VM_SOUND_INDICES, "out of memory to check %d junctions", ne);
		return VM_ENOMEM;
	}
	int bad = -1;
	for (int i = 0; i < nv && bad < 0; i++) {
		const int *nb = m->vnb + VM_MAXDEG * i, *ed = m->vedge + VM_MAXDEG * i;
		const int *vc = m->vcell + VM_MAXDEG * i;
		for (int k = 0; k < VM_MAXDEG && bad < 0; k++) {
			if (vc[k] < -1 || vc[k] >= nc)
				bad = i;
			/* a slot past the degree is empty (-1): the T1 pass's looks and its
			 * bookkeeping walk all VM_MAXDEG slots and skip only those */
			if (k >= m->vdeg[i]) {
				if (nb[k] != -1 || ed[k] != -1)
					bad = i;
				continue;
			}
			int e = ed[k];
			if (e < 0 || e >= ne || nb[k] < 0 || nb[k] >= nv || seen[e] >= 2 ||
			    !((m->edge[2 * e] == i && m->edge[2 * e + 1] == nb[k]) ||
			      (m->edge[2 * e + 1] == i && m->edge[2 * e] == nb[k])))
				bad = i;
			else
				seen[e]++;
		}
	}
	for (int e = 0; e < ne && bad < 0; e++)
		if (seen[e] != 2) {
			free(seen);
			rep->junction = e;
			return say(rep, VM_SOUND_INDICES, "junction %d is not listed by both its "
				   "vertices", e);
		}
	free(seen);
	if (bad >= 0) {
		rep->vertex = bad;
		return say(rep, VM_SOUND_INDICES, "the adjacency of vertex %d does not match the "
			   "junctions", bad);
	}
	return VM_OK;
}

/* ---- VM_SOUND_MOTION, VM_SOUND_FINITE ---- */
static int all_finite(const vm_mesh *m, const double *x, int part, const char *what,
		  vm_sound_report *rep)
{
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(x[i])) {
			rep->vertex = i / 2;
			return say(rep, part, "vertex %d has a non-finite %s", i / 2, what);
		}
	return VM_OK;
}

/* ---- VM_SOUND_TOPOLOGY ---- */
/* Each cell: its list in range, no vertex twice, each pair of consecutive vertices a
 * junction, each vertex listing the cell; each junction of one or two cells and in the
 * adjacency of its first end under its own index. */
static int topology(const vm_mesh *m, vm_sound_report *rep)
{
	for (int c = 0; c < m->nc; c++) {
		if (cell_list(m, c, rep))
			return VM_EMESH;
		int n = m->cell_nv[c];
		const int *cv = vm_cell_verts(m, c);
		rep->cell = c;
		for (int k = 0; k < n; k++) {
			int a = cv[k], b = cv[(k + 1) % n];
			rep->vertex = a;
			for (int l = k + 1; l < n; l++)
				if (cv[l] == a)
					return say(rep, VM_SOUND_TOPOLOGY, "cell %d: vertex %d repeated",
						   c, a);
			if (vm_mesh_nb_slot(m, a, b) < 0)
				return say(rep, VM_SOUND_TOPOLOGY, "cell %d: %d-%d is not a junction",
					   c, a, b);
			int found = 0;
			for (int s = 0; s < VM_MAXDEG; s++)
				found |= m->vcell[VM_MAXDEG * a + s] == c;
			if (!found)
				return say(rep, VM_SOUND_TOPOLOGY, "vertex %d does not list its cell %d",
					   a, c);
		}
	}
	rep->cell = rep->vertex = -1;
	for (int e = 0; e < m->ne; e++) {
		int a = m->edge[2 * e], b = m->edge[2 * e + 1], nc = vm_junction_cells(m, e);
		rep->junction = e;
		if (nc < 1 || nc > 2)
			return say(rep, VM_SOUND_TOPOLOGY, "junction %d (%d-%d) is shared by %d cells",
				   e, a, b, nc);
		int s = vm_mesh_nb_slot(m, a, b);
		if (s < 0 || m->vedge[VM_MAXDEG * a + s] != e)
			return say(rep, VM_SOUND_TOPOLOGY, "junction %d (%d-%d) missing from vertex "
				   "adjacency", e, a, b);
	}
	rep->junction = -1;
	return VM_OK;
}

/* ---- VM_SOUND_AREA, VM_SOUND_SIMPLE: one cell ---- */
/* Cell c's signed area (*area) and its defect: VM_CELL_INVERTED if the area is not
 * positive, else (cross) VM_CELL_CROSSED if the junctions starting at its vertices ki < kj
 * cross, else VM_CELL_SOUND. The cell is unwrapped from its first vertex; a cell too long
 * for the stack that finds no memory is judged by its area alone (vm_cell_geometry's). */
static inline int cell_judge(const vm_mesh *m, int c, int cross, double *area, int *ki,
			     int *kj)
{
	int n = m->cell_nv[c], rc = VM_CELL_SOUND;
	double stack[2 * 32], *rel = n <= 32 ? stack : malloc(2 * (size_t)n * sizeof(double));
	if (!rel) /* no room to look: judged by its area alone, below */
		n = 0;
	else
		vm_cell_unwrap(m, m->x, c, rel);
	double a2 = 0;
	for (int k = 0; k < n; k++) {
		int kn = k + 1 < n ? k + 1 : 0;
		a2 += rel[2 * k] * rel[2 * kn + 1] - rel[2 * kn] * rel[2 * k + 1];
	}
	if (!rel) {
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, c, 0, &g);
		a2 = 2 * g.area;
	}
	*area = 0.5 * a2;
	if (!(a2 > 0))
		rc = VM_CELL_INVERTED;
	for (int i = 0; cross && i < n && !rc; i++)
		for (int j = i + 2; j < n && !rc; j++) {
			if (i == 0 && j == n - 1)
				continue;
			if (vm_segments_cross(rel + 2 * i, rel + 2 * (i + 1), rel + 2 * j,
					      rel + 2 * (j + 1 < n ? j + 1 : 0))) {
				rc = VM_CELL_CROSSED;
				*ki = i;
				*kj = j;
			}
		}
	if (rel != stack)
		free(rel);
	return rc;
}

int vm_cell_defect(const vm_mesh *m, int c, double *area, int *ki, int *kj)
{
	double a;
	int i = -1, j = -1, rc = cell_judge(m, c, 1, &a, &i, &j);
	if (area)
		*area = a;
	if (rc == VM_CELL_CROSSED && ki)
		*ki = i;
	if (rc == VM_CELL_CROSSED && kj)
		*kj = j;
	return rc;
}

/* ---- the cells' geometry: VM_SOUND_AREA, VM_SOUND_SIMPLE, and the sum of their areas
 * (rep->total) for VM_SOUND_TOTAL and VM_SOUND_TILING ---- */
static int cells(const vm_mesh *m, unsigned what, vm_sound_report *rep)
{
	int judge = (what & (VM_SOUND_AREA | VM_SOUND_SIMPLE)) != 0;
	int cross = (what & VM_SOUND_SIMPLE) != 0;
	double total = 0;
	for (int c = 0; c < m->nc; c++) {
		double area;
		int ki, kj, bad = cell_judge(m, c, cross, &area, &ki, &kj);
		total += area;
		if (!judge || !bad)
			continue;
		rep->cell = c;
		rep->vertex = vm_cell_verts(m, c)[0];
		rep->area = area;
		if (bad == VM_CELL_INVERTED)
			return say(rep, VM_SOUND_AREA, "cell %d (vertex %d) "
				   "has signed area %g: clockwise or inverted", c, rep->vertex, area);
		const int *cv = vm_cell_verts(m, c);
		int n = m->cell_nv[c];
		rep->ki = ki;
		rep->kj = kj;
		return say(rep, VM_SOUND_SIMPLE, "cell %d is self-intersecting: its junctions %d-%d "
			   "and %d-%d cross", c, cv[ki], cv[(ki + 1) % n], cv[kj], cv[(kj + 1) % n]);
	}
	rep->total = total;
	return VM_OK;
}

/* ---- VM_SOUND_TOTAL ---- */
static int total_area(double total, double area0, double tol, vm_sound_report *rep)
{
	if (fabs(total - area0) > tol * fabs(area0))
		return say(rep, VM_SOUND_TOTAL, "the total area changed from %.12g to %.12g "
			   "(relative %.3g): cells overlap", area0, total, (total - area0) / area0);
	return VM_OK;
}

/* ---- VM_SOUND_TILING ----
 * A tissue covers its box. Cells can each be sound and yet overlap, leave holes, or sit in
 * a box no cell fills; the model (docs/model.md, "Tissue and energy", "Tissues and
 * boundaries") is a confluent tiling, so those are refused here, naming what is off.
 * - The box: each length finite and in (0, VM_BOX_MAX] (a 1e308 box overflows every area).
 * - Periodic in x and y: every junction is shared by exactly two cells, and the cells'
 *   signed areas sum to lx ly.
 * - Periodic in x only, with fixed vertices (a channel): a junction with one cell has both
 *   ends fixed (it lies along a wall), and the areas sum to lx ly, the area between walls
 *   at y = 0 and y = ly (the channel plugin checks that the fixed vertices lie on them).
 * - Anything else (a free tissue): no tiling to check.
 * The areas must agree to VM_TILE_TOL relative: a tiling's signed areas sum to its box's
 * exactly but for round-off (~1e-13 here), while one cell lying over another adds its
 * whole area. total: the cells' areas (cells()). */
static int tiling(const vm_mesh *m, double total, vm_sound_report *rep)
{
	const vm_box *b = &m->box;
	if (!(b->lx > 0 && b->lx <= VM_BOX_MAX && b->ly > 0 && b->ly <= VM_BOX_MAX))
		return say(rep, VM_SOUND_TILING, "the box is %g x %g; expected lengths in (0, %g]",
			   b->lx, b->ly, VM_BOX_MAX);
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
		rep->junction = e;
		return say(rep, VM_SOUND_TILING, "junction %d (vertices %d-%d) belongs to %d cell%s: "
			   "%s", e, a, c, n, n == 1 ? "" : "s",
			   walls ? "only junctions along a wall (both ends fixed) may have one cell"
				 : "in a periodic box every junction is shared by two cells (a hole "
				   "or an overlap)");
	}
	double box = b->lx * b->ly;
	if (!(fabs(total - box) <= VM_TILE_TOL * box))
		return say(rep, VM_SOUND_TILING, "the cells do not tile the %s: their areas sum to "
			   "%.12g, the %s holds %.12g (relative difference %.3g; at most %g)",
			   walls ? "channel" : "box", total,
			   walls ? "channel between its walls" : "box", box, fabs(total - box) / box,
			   VM_TILE_TOL);
	return VM_OK;
}

int vm_mesh_sound(const vm_mesh *m, unsigned what, double area0, double tol,
		  vm_sound_report *rep)
{
	rep->part = 0;
	rep->cell = rep->vertex = rep->junction = rep->ki = rep->kj = -1;
	rep->area = rep->total = NAN;
	rep->why[0] = 0;
	int rc = VM_OK;
	if ((what & VM_SOUND_INDICES) && (rc = indices(m, rep)))
		return rc;
	if ((what & VM_SOUND_MOTION) &&
	    (all_finite(m, m->f, VM_SOUND_MOTION, "force", rep) ||
	     all_finite(m, m->v, VM_SOUND_MOTION, "velocity", rep)))
		return VM_EMESH;
	if ((what & VM_SOUND_FINITE) && all_finite(m, m->x, VM_SOUND_FINITE, "coordinate", rep))
		return VM_EMESH;
	if ((what & VM_SOUND_TOPOLOGY) && topology(m, rep))
		return VM_EMESH;
	if ((what & (VM_SOUND_AREA | VM_SOUND_SIMPLE | VM_SOUND_TOTAL | VM_SOUND_TILING)) &&
	    cells(m, what, rep))
		return VM_EMESH;
	if ((what & VM_SOUND_TOTAL) && total_area(rep->total, area0, tol, rep))
		return VM_EMESH;
	if ((what & VM_SOUND_TILING) && tiling(m, rep->total, rep))
		return VM_EMESH;
	return VM_OK;
}

double vm_mesh_sound_area(const vm_mesh *m)
{
	vm_sound_report rep;
	cells(m, 0, &rep);
	return rep.total;
}

int vm_mesh_validate(const vm_mesh *m, char *err, int errlen)
{
	vm_sound_report rep;
	int rc = vm_mesh_sound(m, VM_SOUND_MESH, 0, 0, &rep);
	if (rc)
		snprintf(err, errlen, "%s", rep.why);
	return rc;
}
