/* A plugin built against another major ABI: must be refused. */
#include "vmflow/plugin.h"
static int solve(void *s, vm_ctx *c, const vm_eval *at, const double *f, double *v)
{
	return VM_OK;
}
static const vm_plugin desc = {.abi_major = VM_ABI_MAJOR + 1, .abi_minor = 0,
			       .size = sizeof(vm_plugin), .kind = VM_KIND_DISSIPATION,
			       .name = "badmajor", .doc = "test", .solve = solve};
VM_PLUGIN_EXPORT(desc)
