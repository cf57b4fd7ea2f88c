/* an ABI 1 energy plugin, unported: compute takes the positions, the geometry was in ctx */
#include <math.h>
#include "vmflow/plugin.h"
static int compute(void *s, vm_ctx *ctx, const double *x, double *f, double *energy)
{
	const vm_mesh *m = ctx->mesh;
	for (int j = 0; j < m->ne; j++) {
		int a = m->edge[2 * j], b = m->edge[2 * j + 1];
		double d[2];
		vm_box_delta(&m->box, x + 2 * a, x + 2 * b, d);
		double l = sqrt(d[0] * d[0] + d[1] * d[1]);
		*energy += l;
		f[2 * a] += d[0] / l;
		f[2 * a + 1] += d[1] / l;
		f[2 * b] -= d[0] / l;
		f[2 * b + 1] -= d[1] / l;
	}
	return VM_OK;
}
static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_ENERGY,
	.name = "old_tension",
	.doc = "an ABI 1 source",
	.compute = compute,
};
VM_PLUGIN_EXPORT(desc)
