/* An energy plugin without its compute function: must be refused. */
#include "vmflow/plugin.h"
static const vm_plugin desc = {VM_PLUGIN_INIT, .kind = VM_KIND_ENERGY, .name = "nocompute",
			       .doc = "test"};
VM_PLUGIN_EXPORT(desc)
