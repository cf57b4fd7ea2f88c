/* A plugin built against a newer minor ABI than the host's: must be refused. */
#include "vmflow/plugin.h"
static int solve(void *s, vm_ctx *c, const vm_eval *at, const double *f, double *v)
{
	return VM_OK;
}
static const vm_plugin desc = {.abi_major = VM_ABI_MAJOR, .abi_minor = VM_ABI_MINOR + 1,
			       .size = sizeof(vm_plugin), .kind = VM_KIND_DISSIPATION,
			       .name = "newabi", .doc = "test", .solve = solve};
VM_PLUGIN_EXPORT(desc)
