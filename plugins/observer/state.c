/* state: the JSON state (docs/state-format.md) with forces and velocities, written to
 * states/state_<step>.json at every sample. The core writes state_final.json itself. */
#include <errno.h>
#include <stdio.h>
#include <sys/stat.h>

#include "vmflow/plugin.h"
#include "vmflow/state.h"

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	*out = NULL;
	if (!ctx->outdir)
		return VM_OK;
	char path[4200];
	snprintf(path, sizeof path, "%s/states", ctx->outdir);
	if (mkdir(path, 0777) && errno != EEXIST)
		return ctx->host->error(ctx, "cannot create %s", path);
	return VM_OK;
}

static int sample(void *s, vm_ctx *ctx)
{
	(void)s;
	if (ctx->final) /* the end of a run (or its interruption) is state_final.json */
		return VM_OK;
	char path[4200];
	snprintf(path, sizeof path, "%s/states/state_%09ld.json", ctx->outdir, ctx->step);
	if (vm_state_write(path, ctx->mesh, ctx->t, 1))
		return ctx->host->error(ctx, "cannot write %s", path);
	return VM_OK;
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
