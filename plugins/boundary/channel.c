/* channel: periodic in x between two straight no-slip walls (docs/model.md, "Tissues and boundaries").
 *
 * The lattice is built open in y. Its edge vertices (those on a junction that only one
 * cell has) alternate between two heights along the top and bottom rows: the wall line is
 * put half way between them, at y = 0 and y = H = 1.5 s Ny (s = hexagon side), which keeps
 * every wall cell's area at A0 and spaces the wall vertices evenly, half a cell apart, as
 * in the starting lattice. These vertices are fixed; the other vertices of the wall cells
 * stay free, so wall cells can elongate and tilt. Cells with a fixed vertex are marked as
 * wall cells (cell_wall) for observers. T1s on junctions with a fixed vertex are vetoed.
 *
 * The walls are impenetrable: the tissue fills the channel 0 <= y <= H and nothing of it
 * lies beyond. After each step (and each T1 pass) a free vertex taken to y < WALL_GAP (or
 * y > H - WALL_GAP) is put back onto y = WALL_GAP (H - WALL_GAP), its x unchanged: the wall's
 * normal reaction (after a T1 pass only the vertices its T1s moved are looked at:
 * confine_at), as a hard wall in Brownian dynamics is carried out (docs/physics.md,
 * "Channel walls").
 *
 * Ny and the wall rows: with ny_includes_wall_rows = true (default) the Ny rows of
 * tissue.cells include the two rows of wall cells (Ny - 2 rows are free of walls);
 * false adds the two wall rows to Ny. The run log states which. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	int ny_includes_wall_rows;
} cfg;

static const vm_param params[] = {
	VM_ROW_BOOL(cfg, ny_includes_wall_rows, "true",
		    "the Ny rows of tissue.cells include the top and bottom rows of wall "
		    "cells"),
};

typedef struct st {
	cfg c;
	int from_state, rows;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *(const cfg *)c;
	*out = s;
	return VM_OK;
}

static void finalize(void *s)
{
	free(s);
}

static int prepare_ctx(void *s_, vm_ctx *ctx, vm_tissue_opts *o)
{
	st *s = s_;
	s->from_state = o->from_state;
	if (o->from_state)
		return VM_OK;
	o->periodic_y = 0;
	if (!s->c.ny_includes_wall_rows)
		o->ny += 2;
	s->rows = o->ny;
	return VM_OK;
}

/* A channel read from a state: its fixed vertices are its walls, so each lies on one of
 * the wall lines y = 0 and y = ly (within WALL_TOL, in cell lengths), and both walls have
 * vertices. (That the cells fill the channel is the core's tiling check; that none is
 * folded, its watchdog's.) A free vertex past the wall line is not refused here, nor moved:
 * a state written before the walls confined their tissue (vmflow before ABI 2.2) may hold
 * one, and a run starting from it gets it back inside at its first step (confine), as an
 * uninterrupted run would; a checkpoint of this vmflow holds none, and its resume moves
 * nothing it would not have moved. The watchdog judges such a state by its rule. */
#define WALL_TOL 1e-6
static int check_walls(vm_ctx *ctx, const vm_mesh *m)
{
	double ly = m->box.ly;
	int on[2] = {0, 0};
	for (int i = 0; i < m->nv; i++) {
		double y = m->x[2 * i + 1];
		if (!m->fixed[i])
			continue;
		int top = fabs(y - ly) <= WALL_TOL;
		if (!top && !(fabs(y) <= WALL_TOL))
			return ctx->host->error(ctx, VM_EPLUGIN, "vertex %d is fixed but lies at y = %.10g, not "
						"on a wall (y = 0 or y = %.10g, within %g): a "
						"channel's fixed vertices are its walls", i, y, ly,
						WALL_TOL);
		on[top]++;
	}
	if (!on[0] || !on[1])
		return ctx->host->error(ctx, VM_EPLUGIN, "the state has no fixed vertices on the %s wall "
					"(y = %.10g): a channel needs both walls",
					on[0] ? "top" : "bottom", on[0] ? ly : 0.0);
	return VM_OK;
}

static int setup(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	vm_mesh *m = ctx->mesh;
	if (!m->box.periodic_x || m->box.periodic_y)
		return ctx->host->error(ctx, VM_EPLUGIN, "a channel needs a box periodic in x and open in y");
	if (s->from_state)
		return check_walls(ctx, m);
	if (s->rows < 3)
		return ctx->host->error(ctx, VM_EPLUGIN, "a channel needs at least 3 rows of cells (2 of them "
					"wall rows), got %d", s->rows);
	/* junctions with one cell lie on the tissue's edge */
	double mid = 0.5 * m->box.ly;
	int nfix = 0;
	for (int e = 0; e < m->ne; e++) {
		int a = m->edge[2 * e], b = m->edge[2 * e + 1];
		if (vm_junction_cells(m, e) != 1)
			continue;
		int ends[2] = {a, b};
		for (int k = 0; k < 2; k++) {
			int v = ends[k];
			if (m->fixed[v])
				continue;
			m->x[2 * v + 1] = m->x[2 * v + 1] < mid ? 0 : m->box.ly;
			m->fixed[v] = 1;
			nfix++;
		}
	}
	/* a random (Voronoi) tissue has no rows: its wall cells are those at the walls */
	int nwall = 0;
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		int on = 0;
		for (int k = 0; k < m->cell_nv[c]; k++)
			on |= m->fixed[cv[k]];
		nwall += on;
	}
	ctx->host->log(ctx, "%d rows of cells, the outer two are wall rows (%d wall cells, %d fixed "
		       "vertices on y = 0 and y = %.6g)", s->rows, nwall, nfix, m->box.ly);
	return VM_OK;
}

/* How far inside the wall line a free vertex is put back: far above round-off at y = H
 * (~1e-15) and in the watchdog's crossing test (VM_CROSS_EPS, a cross product of a wall
 * junction of length ~0.5 with this height), far below every length of the model (the T1
 * threshold 0.01), so that the vertex lies strictly inside, and a junction from it never
 * touches the wall's junctions. */
#define WALL_GAP 1e-9

/* The wall's reaction: a free vertex past y = WALL_GAP (H - WALL_GAP) is put onto it,
 * along y, and the step's mean velocity changed with it (plugin.h, confine). x is left
 * as it is: the wall takes no tangential momentum that it does not already take through
 * its fixed vertices. 1 if vertex i was moved. */
static inline int hold(vm_mesh *m, int i, double lo, double hi, double dt)
{
	double *y = m->x + 2 * i + 1, to;
	if (m->fixed[i] || !(*y < lo || *y > hi)) /* NaN too: the watchdog names it */
		return 0;
	to = *y < lo ? lo : hi;
	if (dt > 0)
		m->v[2 * i + 1] += (to - *y) / dt;
	*y = to;
	return 1;
}

static int confine(void *s, vm_ctx *ctx, double dt)
{
	(void)s;
	vm_mesh *m = ctx->mesh;
	double lo = WALL_GAP, hi = m->box.ly - WALL_GAP;
	int moved = 0;
	for (int i = 0; i < m->nv; i++)
		moved += hold(m, i, lo, hi, dt);
	return moved;
}

/* The same hold on the listed vertices only (after a T1 pass: those its T1s moved), with
 * dt = 0. Each vertex is held on its own, so the listed ones end where confine would put
 * them; one listed twice is inside at its second turn, and counted once. */
static int confine_at(void *s, vm_ctx *ctx, const int *verts, int n)
{
	(void)s;
	vm_mesh *m = ctx->mesh;
	double lo = WALL_GAP, hi = m->box.ly - WALL_GAP;
	int moved = 0;
	for (int k = 0; k < n; k++) /* all of them first: an error moves nothing */
		if (verts[k] < 0 || verts[k] >= m->nv)
			return ctx->host->error(ctx, VM_EPLUGIN, "confine_at: entry %d of the list "
						"is vertex %d, and the mesh has vertices 0 to %d",
						k, verts[k], m->nv - 1);
	for (int k = 0; k < n; k++)
		moved += hold(m, verts[k], lo, hi, 0);
	return moved;
}

static int veto(void *s, const vm_ctx *ctx, int e)
{
	(void)s;
	const vm_mesh *m = ctx->mesh;
	return m->fixed[m->edge[2 * e]] || m->fixed[m->edge[2 * e + 1]];
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "channel",
	.doc = "periodic in x, impenetrable no-slip walls of fixed vertices at y = 0 and y = H",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.prepare_ctx = prepare_ctx,
	.setup = setup,
	.veto = veto,
	.confine = confine,
	.confine_at = confine_at,
};

VM_PLUGIN_EXPORT(desc)
