/* A force of ABI 2.3: its table is written with the row macros, `mode` is a choice
 * delivered as its index, `side` an optional one (-1 when absent), check_ctx reports
 * through host->error; the force it adds says what it was given (x: mode's index, y:
 * side's), and with `leak: true` it writes into *energy, which a force must not. */
#include "vmflow/plugin.h"

typedef struct cfg {
	int mode, side, leak;
	double gain;
} cfg;

static const char *const modes[] = {"zero", "one", "two", NULL};
static const char *const sides[] = {"left", "right", NULL};

static const vm_param params[] = {
	VM_ROW_CHOICE(cfg, mode, "one", modes, "which index to add"),
	VM_ROW_OPTIONAL_CHOICE(cfg, side, sides, "an optional choice"),
	VM_ROW_DOUBLE(cfg, gain, "1", -10, 10, "force per index"),
	VM_ROW_BOOL(cfg, leak, "false", "write into *energy"),
};

static int check_ctx(const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	if (c->mode == 0 && c->gain != 1)
		return ctx->host->error(ctx, VM_ECONFIG, "gain %g means nothing with mode zero",
					c->gain);
	return VM_OK;
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	*out = (void *)c;
	return VM_OK;
}

static int compute(void *s, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	const cfg *c = s;
	for (int i = 0; i < ctx->mesh->nv; i++) {
		f[2 * i] += c->gain * c->mode;
		f[2 * i + 1] += c->gain * c->side;
	}
	if (c->leak)
		*energy += 1;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "abi23",
	.doc = "test only: choices, row macros, check_ctx",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.check_ctx = check_ctx,
	.init = init,
	.compute = compute,
};

VM_PLUGIN_EXPORT(desc)
