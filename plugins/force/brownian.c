/* brownian: thermal noise consistent with the run's dissipation model (docs/stochastic.md)
 *
 *   f_noise = sqrt(2 T / dt) B z,   M = B B',   z ~ N(0, 1) per coordinate, one z per step
 *
 * so that the noise force has covariance 2 T M / dt and the velocity it gives, M^-1 f_noise,
 * has covariance 2 T M^-1 / dt: the fluctuation-dissipation relation for substrate
 * (B = sqrt(xi) I: D = T / xi per coordinate), internal and mixed friction alike. B comes
 * from the dissipation plugin (host->friction_noise: its factor of M), so the velocity
 * still costs one solve. Fixed vertices get none (B is zero there).
 *
 * One increment per step: z is a function of (the plugin's base, the step's noise key)
 * only, drawn at the first evaluation of a step and kept for its other stages, so that
 * euler, heun and rk4 see one increment per step and a resumed run draws the same z.
 * The base is the first number of the instance's own stream, saved in checkpoints. */
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	double T;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, T, NULL, 0, 1e6, "temperature in energy units (k_B = 1)"),
};

typedef struct st {
	double T;
	uint64_t base;   /* the counter-based family's base (from the instance's stream) */
	double *z, *g;   /* [2 nv] this step's normals, and its noise force */
	int nv;
	long key;        /* the step g was made for, with its dt and topology */
	double dt;
	uint64_t topo;
	int have;
} st;

static void finalize(void *s_)
{
	st *s = s_;
	if (s)
		free(s->z);
	free(s);
}

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	vm_rng *r = ctx->host->stream(ctx);
	if (!r)
		return ctx->host->error(ctx, VM_EPLUGIN, "no random stream");
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->T = c->T;
	s->base = vm_rng_next(r);
	s->nv = ctx->mesh->nv;
	s->z = malloc(4 * (size_t)(s->nv ? s->nv : 1) * sizeof(double));
	if (!s->z)
		return VM_ENOMEM;
	s->g = s->z + 2 * s->nv;
	return VM_OK;
}

static int compute(void *s_, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	(void)energy;
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	int n = 2 * m->nv;
	if (s->T == 0)
		return VM_OK;
	if (m->nv != s->nv)
		return ctx->host->error(ctx, VM_EPLUGIN, "the mesh has %d vertices, not %d", m->nv,
					s->nv);
	if (!s->have || at->key != s->key || at->dt != s->dt || m->topo_version != s->topo) {
		vm_rng r;
		vm_rng_keyed(&r, s->base, (uint64_t)at->key);
		for (int i = 0; i < n; i += 2)
			vm_rng_normal2(&r, &s->z[i], &s->z[i + 1]);
		int rc = ctx->host->friction_noise(ctx, at, s->z, s->g);
		if (rc)
			return rc;
		double amp = sqrt(2 * s->T / at->dt);
		for (int i = 0; i < n; i++)
			s->g[i] *= amp;
		s->key = at->key;
		s->dt = at->dt;
		s->topo = m->topo_version;
		s->have = 1;
	}
	for (int i = 0; i < n; i++)
		f[i] += s->g[i];
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	return vm_put(f, &((st *)s_)->base, sizeof(uint64_t), 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	s->have = 0;
	return vm_get(f, &s->base, sizeof s->base, 1);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "brownian",
	.doc = "thermal noise of temperature T with covariance 2 T M / dt (M: the friction matrix)",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.flags = VM_PLUGIN_STOCHASTIC,
	.init = init,
	.finalize = finalize,
	.compute = compute,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
