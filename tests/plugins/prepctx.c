/* A boundary of ABI 2.3 with prepare_ctx: it gets the run's ctx (no mesh yet), adds
 * `rows` rows to the lattice, and with `refuse: true` fails through host->error. */
#include "vmflow/plugin.h"

typedef struct cfg {
	long rows;
	int refuse;
} cfg;

static const vm_param params[] = {
	VM_ROW_INT(cfg, rows, "0", 0, 10, "rows to add"),
	VM_ROW_BOOL(cfg, refuse, "false", "fail in prepare_ctx"),
};

static int init(void **out, const void *c, vm_ctx *ctx)
{
	*out = (void *)c;
	return VM_OK;
}

static int prepare_ctx(void *s, vm_ctx *ctx, vm_tissue_opts *opts)
{
	const cfg *c = s;
	if (ctx->mesh)
		return ctx->host->error(ctx, VM_EPLUGIN, "a mesh before the tissue is built");
	if (c->refuse)
		return ctx->host->error(ctx, VM_ECONFIG, "refusing in prepare_ctx");
	opts->ny += (int)c->rows;
	return VM_OK;
}

/* never called: prepare_ctx is */
static int prepare(void *s, vm_tissue_opts *opts)
{
	opts->ny += 100;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_BOUNDARY,
	.name = "prepctx",
	.doc = "test only: a boundary's prepare_ctx",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.prepare = prepare,
	.prepare_ctx = prepare_ctx,
};

VM_PLUGIN_EXPORT(desc)
