/* state: the JSON state (docs/state-format.md) with forces and velocities, written to
 * states/state_<step>.json at every sample. The core writes state_final.json itself. */
#include <stdio.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"
#include "vmflow/state.h"

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	*out = NULL;
	return ctx->outdir ? vm_output_dir(ctx, "states") : VM_OK;
}

static int sample(void *s, vm_ctx *ctx, const vm_sampling *smp)
{
	(void)s;
	if (smp->final) /* the end of a run (or its interruption) is state_final.json */
		return VM_OK;
	char name[64];
	snprintf(name, sizeof name, "states/state_%09ld.json", ctx->step);
	FILE *f = vm_output_create(ctx, name);
	if (!f)
		return VM_EIO;
	int rc = vm_state_fwrite(f, ctx->mesh, ctx->t, 1);
	if (rc) {
		vm_output_discard(ctx, f);
		return ctx->host->error(ctx, VM_EIO, "cannot write %s/%s: %s", ctx->outdir, name,
					rc == VM_ENUMERIC ? "a value is not finite" : "disk full?");
	}
	return vm_output_commit(ctx, f);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "state",
	.doc = "JSON state files states/state_<step>.json (restartable, with f and v)",
	.init = init,
	.sample = sample,
};

VM_PLUGIN_EXPORT(desc)
