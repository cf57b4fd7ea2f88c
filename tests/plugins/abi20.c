/* A plugin built for ABI 2.0 (abi_minor 0): it loads; the slots that ABI 2.1 and 2.2 named
 * `noise` and `confine` were reserved then, and the flags 2.1 added meant nothing, so the
 * loader ignores them (set here to what a careless 2.0 build might leave there). */
#include "vmflow/plugin.h"
static int solve(void *s, vm_ctx *c, const vm_eval *at, const double *f, double *v)
{
	return VM_OK;
}
static int noise(void *s, vm_ctx *c, const vm_eval *at, const double *z, double *out)
{
	return VM_OK;
}
static int confine(void *s, vm_ctx *c, double dt)
{
	return VM_OK;
}
static const vm_plugin desc = {.abi_major = VM_ABI_MAJOR, .abi_minor = 0,
			       .size = sizeof(vm_plugin), .kind = VM_KIND_DISSIPATION,
			       .name = "abi20", .doc = "test", .solve = solve, .noise = noise,
			       .confine = confine,
			       .flags = VM_PLUGIN_STOCHASTIC};
VM_PLUGIN_EXPORT(desc)
