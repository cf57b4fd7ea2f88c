/* An energy plugin whose init fails: the run must not start, and say why. */
#include "vmflow/plugin.h"
static int init(void **s, const void *c, vm_ctx *ctx)
{
	return ctx->host->error(ctx, VM_EPLUGIN, "refusing on purpose");
}
static int compute(void *s, vm_ctx *c, const vm_eval *at, double *f, double *e)
{
	return VM_OK;
}
static const vm_plugin desc = {VM_PLUGIN_INIT, .kind = VM_KIND_ENERGY, .name = "failinit",
			       .doc = "test", .init = init, .compute = compute};
VM_PLUGIN_EXPORT(desc)
