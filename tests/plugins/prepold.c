/* A boundary with ABI 2.0's prepare (no ctx), which later ABIs still call: it adds two
 * rows to the lattice. */
#include "vmflow/plugin.h"

static int prepare(void *s, vm_tissue_opts *opts)
{
	opts->ny += 2;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "prepold",
	.doc = "test only: a boundary's prepare of ABI 2.0",
	.prepare = prepare,
};

VM_PLUGIN_EXPORT(desc)
