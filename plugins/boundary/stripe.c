/* stripe: a fully periodic tissue with a horizontal stripe of cells of another type
 * (docs/model.md, "Tissues and boundaries"). Cells whose centre lies within width/2 rows of the box's mid-line
 * (|y_c - Ly/2| < width * 1.5 s / 2, s the side of a hexagon of the mean cell area) get type
 * stripe_type, the others type 0. With per-type parameters in the force plugins
 * (e.g. p0: [1, 3.85], zeta: [0, 0.1]) the stripe is soft and active in a solid,
 * passive bulk. Nothing is fixed and no T1 is vetoed. */
#include <stdlib.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	long width, stripe_type;
} cfg;

static const vm_param params[] = {
	VM_ROW_INT(cfg, width, "4", 1, 100000, "rows of cells in the stripe"),
	VM_ROW_INT(cfg, stripe_type, "1", 1, VM_MAX_TYPES - 1,
		   "cell type of the stripe (the bulk is type 0)"),
};

typedef struct st {
	cfg c;
	int from_state;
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

/* a state (or a checkpoint) carries its cell types: they are not assigned again */
static int prepare_ctx(void *s_, vm_ctx *ctx, vm_tissue_opts *o)
{
	((st *)s_)->from_state = o->from_state;
	return VM_OK;
}

static int setup(void *s_, vm_ctx *ctx)
{
	const cfg *c = &((st *)s_)->c;
	vm_mesh *m = ctx->mesh;
	if (!m->box.periodic_x || !m->box.periodic_y)
		return ctx->host->error(ctx, VM_EPLUGIN, "the stripe tissue needs a fully periodic box");
	if (((st *)s_)->from_state)
		return VM_OK;
	/* hexagon side from the mean cell area; a row is 1.5 sides high */
	double side = sqrt(2 * (m->box.lx * m->box.ly / m->nc) / (3 * sqrt(3.0)));
	double half = 0.5 * c->width * 1.5 * side;
	int n = 0;
	for (int k = 0; k < m->nc; k++) {
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, k, 0, &g);
		int in = fabs(g.centre[1] - 0.5 * m->box.ly) < half;
		m->cell_type[k] = in ? (int)c->stripe_type : 0;
		n += in;
	}
	if (!n || n == m->nc)
		return ctx->host->error(ctx, VM_EPLUGIN, "the stripe holds %d of %d cells; choose a width "
					"between 1 and the number of rows - 1", n, m->nc);
	ctx->host->log(ctx, "%d of %d cells in the stripe (type %ld)", n, m->nc, c->stripe_type);
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "stripe",
	.doc = "periodic tissue with a horizontal stripe of cells of another type",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.prepare_ctx = prepare_ctx,
	.setup = setup,
};

VM_PLUGIN_EXPORT(desc)
