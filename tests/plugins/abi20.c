/* A plugin built for ABI 2.0 (abi_minor 0), its descriptor as long as 2.0's was: it loads;
 * the slots that ABI 2.1, 2.2 and 2.3 named `noise`, `confine`, `check_ctx` and
 * `prepare_ctx` were reserved then, and the flags 2.1 added meant nothing, so the loader
 * ignores them (set here to what a careless 2.0 build might leave there). */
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
static int check_ctx(const void *cfg, vm_ctx *c)
{
	return VM_ECONFIG;
}
static int prepare_ctx(void *s, vm_ctx *c, vm_tissue_opts *o)
{
	return VM_ECONFIG;
}
/* 2.0 to 2.2 ended with two reserved slots after confine */
static const vm_plugin desc = {.abi_major = VM_ABI_MAJOR, .abi_minor = 0,
			       .size = offsetof(vm_plugin, check_ctx) + 2 * sizeof(void *),
			       .kind = VM_KIND_DISSIPATION, .name = "abi20", .doc = "test",
			       .solve = solve, .noise = noise, .confine = confine,
			       .check_ctx = check_ctx, .prepare_ctx = prepare_ctx,
			       .flags = VM_PLUGIN_STOCHASTIC};
VM_PLUGIN_EXPORT(desc)
