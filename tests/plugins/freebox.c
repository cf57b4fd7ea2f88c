/* freebox: a test-only boundary for tissues with a free edge in an open box (a single
 * cell, say): nothing is fixed, nothing vetoed, nothing checked. */
#include "vmflow/plugin.h"

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "freebox",
	.doc = "test only: a free tissue in an open box",
};

VM_PLUGIN_EXPORT(desc)
