/* The channel's walls as a plugin built for ABI 2.4 has them: plugins/boundary/channel.c
 * itself, its descriptor saying 2.4, and in the slot that 2.5 named confine_at (one of
 * 2.4's reserved slots) a function that fails if it is ever called, as a careless 2.4
 * build might leave there: the loader must not believe it, and the core holds a T1's
 * vertices with confine, as before 2.5 (tests/test_tangles.c). */
#include "vmflow/plugin.h"

#undef VM_PLUGIN_EXPORT
#define VM_PLUGIN_EXPORT(d) /* the channel's entry is this file's, below */
#include "../../plugins/boundary/channel.c"

static int reserved_slot(void *s, vm_ctx *ctx, const int *verts, int n)
{
	return ctx->host->error(ctx, VM_EPLUGIN, "a 2.4 descriptor's reserved slot was called");
}

static vm_plugin desc24;

__attribute__((visibility("default"))) const vm_plugin *vmflow_plugin_entry(void);
const vm_plugin *vmflow_plugin_entry(void)
{
	desc24 = desc;
	desc24.abi_minor = 4;
	desc24.name = "channel24";
	desc24.doc = "test only: the channel built for ABI 2.4";
	desc24.confine_at = reserved_slot;
	return &desc24;
}
