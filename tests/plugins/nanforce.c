/* nanforce: a test-only force that turns vertex `vertex`'s force non-finite from time
 * `after` on, so that the run's message can be checked to name this plugin. */
#include <math.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	long vertex;
	double after;
} cfg;

static const vm_param params[] = {
	{"vertex", VM_PARAM_INT, offsetof(cfg, vertex), "0", 0, 1e9, "the vertex", NULL, 0},
	{"after", VM_PARAM_DOUBLE, offsetof(cfg, after), "0", 0, 1e12, "from this time on",
	 NULL, 0},
};

static int init(void **out, const void *c, vm_ctx *ctx)
{
	*out = (void *)c;
	return VM_OK;
}

static int compute(void *s, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	const cfg *c = s;
	if (at->t >= c->after && c->vertex < ctx->mesh->nv)
		f[2 * c->vertex] += NAN;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "nanforce",
	.doc = "test only: a non-finite force on one vertex",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.compute = compute,
};

VM_PLUGIN_EXPORT(desc)
