/* A boundary of ABI 2.5 with confine_at but no confine: refused at load (confine_at holds
 * only the vertices a T1 pass moved, which is right only where confine held every vertex
 * after the step). */
#include "vmflow/plugin.h"
static int confine_at(void *s, vm_ctx *ctx, const int *verts, int n)
{
	return 0;
}
static const vm_plugin desc = {VM_PLUGIN_INIT, .kind = VM_KIND_BOUNDARY, .name = "atonly",
			       .doc = "test", .confine_at = confine_at};
VM_PLUGIN_EXPORT(desc)
