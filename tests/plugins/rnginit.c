/* rnginit: a test-only stochastic force that draws from the run's generator (ctx->rng) in
 * init, as plugins written for ABI 2.0 did, and once per step (keyed on at->key) a small
 * random force from it: a resumed run, whose inits run again, must still continue bit for
 * bit (the core restores the run's generator after the inits). */
#include <stdlib.h>

#include "vmflow/plugin.h"

typedef struct st {
	double shift; /* from the init draws */
	long key;
	double fx, fy;
	int vertex;
} st;

static void finalize(void *s)
{
	free(s);
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	for (int i = 0; i < 100; i++) /* init draws: not part of what a checkpoint holds */
		s->shift += vm_rng_uniform(ctx->rng);
	s->vertex = (int)(s->shift) % (ctx->mesh->nv ? ctx->mesh->nv : 1);
	s->key = -1;
	return VM_OK;
}

static int compute(void *s_, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	(void)energy;
	st *s = s_;
	if (at->key != s->key) {
		s->fx = 1e-3 * (vm_rng_uniform(ctx->rng) - 0.5);
		s->fy = 1e-3 * (vm_rng_uniform(ctx->rng) - 0.5);
		s->key = at->key;
	}
	for (int i = 0; i < ctx->mesh->nv; i++) {
		f[2 * i] += s->fx;
		f[2 * i + 1] += s->fy;
	}
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	int rc = vm_put(f, &s->key, sizeof s->key, 1);
	if (!rc)
		rc = vm_put(f, &s->fx, sizeof s->fx, 1);
	return rc ? rc : vm_put(f, &s->fy, sizeof s->fy, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	int rc = vm_get(f, &s->key, sizeof s->key, 1);
	if (!rc)
		rc = vm_get(f, &s->fx, sizeof s->fx, 1);
	return rc ? rc : vm_get(f, &s->fy, sizeof s->fy, 1);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "rnginit",
	.doc = "test only: draws from the run's generator in init and once per step",
	.flags = VM_PLUGIN_STOCHASTIC,
	.init = init,
	.finalize = finalize,
	.compute = compute,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
