/* A plugin built for ABI 1 (the major before this one): refused, pointing at the guide's
 * list of what changed. Only the version fields are read before the refusal. */
#include "vmflow/plugin.h"
static const vm_plugin desc = {.abi_major = 1, .abi_minor = 4, .size = sizeof(vm_plugin),
			       .kind = VM_KIND_ENERGY, .name = "oldabi", .doc = "test"};
VM_PLUGIN_EXPORT(desc)
