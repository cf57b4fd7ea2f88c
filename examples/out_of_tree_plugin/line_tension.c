/* line_tension: a uniform tension on every junction, E = Lambda sum_j l_j.
 * The force on the ends of junction a-b is Lambda t (towards each other), t = unit vector.
 * A complete vmflow plugin: parameter table, init-free, compute adds into f. */

#include "vmflow/plugin.h"

typedef struct cfg {
	double Lambda;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, Lambda, "0.1", -100, 100, "tension per unit junction length"),
};

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)ctx;
	*out = (void *)c;   /* the config block lives as long as the plugin */
	return VM_OK;
}

/* the force at at->x (the positions the integrator evaluates), added into f */
static int compute(void *s, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	const vm_mesh *m = ctx->mesh;
	const double *x = at->x;
	double lam = ((const cfg *)s)->Lambda, e = 0;
	for (int j = 0; j < m->ne; j++) {
		int a = m->edge[2 * j], b = m->edge[2 * j + 1];
		double d[2];
		vm_box_delta(&m->box, x + 2 * a, x + 2 * b, d);   /* minimum image */
		double l = sqrt(d[0] * d[0] + d[1] * d[1]);
		e += lam * l;
		f[2 * a] += lam * d[0] / l;
		f[2 * a + 1] += lam * d[1] / l;
		f[2 * b] -= lam * d[0] / l;
		f[2 * b + 1] -= lam * d[1] / l;
	}
	*energy += e;
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,                 /* the header's ABI version and sizeof(vm_plugin) */
	.kind = VM_KIND_ENERGY,
	.name = "line_tension",         /* must match the file name line_tension.so */
	.doc = "uniform junction tension: E = Lambda * total junction length",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.compute = compute,
};

VM_PLUGIN_EXPORT(desc)
