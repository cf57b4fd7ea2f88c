/* substrate: friction with a fixed substrate only (docs/model.md, "Dynamics and dissipation", eta = 0)
 *
 *   xi v_i = f_i   for free vertices,   v_i = 0 for fixed ones
 *
 * M is diagonal: no linear solve, no CHOLMOD; its noise factor (thermal forces) is
 * sqrt(xi) on free vertices. */
#include "substrate.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	double xi;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, xi, "1", 1e-12, 1e12, "substrate friction"),
};

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)ctx;
	*out = (void *)c; /* the config is all the state; the core keeps it alive */
	return VM_OK;
}

static int solve(void *s, vm_ctx *ctx, const vm_eval *at, const double *f, double *v)
{
	(void)at;
	substrate_velocity(ctx->mesh, ((const cfg *)s)->xi, f, v);
	return VM_OK;
}

static int noise(void *s, vm_ctx *ctx, const vm_eval *at, const double *z, double *out)
{
	(void)at;
	substrate_noise(ctx->mesh, ((const cfg *)s)->xi, z, out);
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_DISSIPATION,
	.name = "substrate",
	.doc = "substrate friction only: xi v = f (diagonal, no solve)",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.solve = solve,
	.noise = noise,
};

VM_PLUGIN_EXPORT(desc)
