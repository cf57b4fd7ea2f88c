/* periodic: a fully periodic box (docs/model.md, "Tissues and boundaries"); junction vectors use the minimum image.
 * Nothing is fixed and no T1 is vetoed. */
#include "vmflow/plugin.h"

static int setup(void *s, vm_ctx *ctx)
{
	(void)s;
	const vm_mesh *m = ctx->mesh;
	if (!m->box.periodic_x || !m->box.periodic_y)
		return ctx->host->error(ctx, VM_EPLUGIN, "the tissue's box is not periodic in %s; use a "
					"periodic state or the channel boundary",
					m->box.periodic_x ? "y" : "x");
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "periodic",
	.doc = "periodic in x and y (minimum-image junctions)",
	.setup = setup,
};

VM_PLUGIN_EXPORT(desc)
