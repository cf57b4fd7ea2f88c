/* self_propulsion: motile cells, the active vertex model's self-propulsion
 * (docs/stochastic.md)
 *
 *   f_i += xi v0 (1 / z_i) sum_{cells c at vertex i} n_c,   n_c = (cos theta_c, sin theta_c)
 *   theta_c(step k) = theta_c(step k - 1) + sqrt(2 Dr dt) z_{c,k},   z ~ N(0, 1)
 *
 * z_i is the number of cells at vertex i, so that under substrate friction xi a vertex
 * moves with the mean of its cells' v0 n_c and an isolated cell with v0 n_c: an active
 * Brownian particle of speed v0 and rotational diffusion Dr. With internal friction the
 * same forces enter the friction solve. xi here is the friction that turns v0 into a
 * force (give the dissipation's xi). Wall cells (cells with a fixed vertex: a channel's
 * wall rows) are not driven: they are held by the wall, and driving one outward would
 * push its free vertices across the wall line.
 *
 * The polarity angles live in the mesh (mesh->cell_polarity), so that state files and
 * checkpoints carry them: a run from a state that has them goes on with them, and cells
 * without one (NaN) start with an angle uniform in [0, 2 pi) from the instance's own
 * stream. Each step's increments are a function of (the plugin's base, the step's noise
 * key): the angles of a step are the same at each of its stages, and a resumed run draws
 * the same ones. One self_propulsion per pipeline: two would share the angles. */
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	double v0, Dr, xi;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, v0, NULL, 0, 1e6, "self-propulsion speed of an isolated cell"),
	VM_ROW_DOUBLE(cfg, Dr, NULL, 0, 1e6, "rotational diffusion of the polarity angles"),
	VM_ROW_DOUBLE(cfg, xi, "1", 1e-12, 1e12,
		      "friction that turns v0 into a force (the dissipation's xi)"),
};

typedef struct st {
	cfg c;
	uint64_t base;
	int nc;
	long key;        /* the step the mesh's angles are of */
	int have;        /* n holds the mesh's angles */
	double *n;       /* [2 nc] their unit vectors */
} st;

static void finalize(void *s_)
{
	st *s = s_;
	if (s)
		free(s->n);
	free(s);
}

static void directions(st *s, const double *theta)
{
	for (int c = 0; c < s->nc; c++) {
		s->n[2 * c] = cos(theta[c]);
		s->n[2 * c + 1] = sin(theta[c]);
	}
}

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	vm_rng *r = ctx->host->stream(ctx);
	if (!r)
		return ctx->host->error(ctx, VM_EPLUGIN, "no random stream");
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->c = *(const cfg *)c_;
	s->nc = ctx->mesh->nc;
	s->n = malloc(2 * (s->nc ? s->nc : 1) * sizeof(double));
	if (!s->n)
		return VM_ENOMEM;
	s->base = vm_rng_next(r);
	double *theta = ctx->mesh->cell_polarity;
	for (int c = 0; c < s->nc; c++) {
		double u = vm_rng_uniform(r); /* drawn for every cell: the same stream either way */
		if (!isfinite(theta[c]))
			theta[c] = 6.283185307179586 * u;
	}
	s->key = ctx->step; /* the angles of the run's next step */
	directions(s, theta);
	s->have = 1;
	return VM_OK;
}

static int compute(void *s_, vm_ctx *ctx, const vm_eval *at, double *f, double *energy)
{
	(void)energy;
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (m->nc != s->nc)
		return ctx->host->error(ctx, VM_EPLUGIN, "the mesh has %d cells, not %d", m->nc, s->nc);
	if (at->key < s->key)
		return ctx->host->error(ctx, VM_EPLUGIN, "asked for the angles of step %ld after "
					"those of step %ld", at->key, s->key);
	double *theta = m->cell_polarity;
	if (at->key > s->key) {
		double amp = sqrt(2 * s->c.Dr * at->dt);
		for (long k = s->key + 1; k <= at->key; k++) {
			vm_rng r;
			vm_rng_keyed(&r, s->base, (uint64_t)k);
			for (int c = 0; c + 1 < s->nc; c += 2) {
				double z0, z1;
				vm_rng_normal2(&r, &z0, &z1);
				theta[c] += amp * z0;
				theta[c + 1] += amp * z1;
			}
			if (s->nc % 2)
				theta[s->nc - 1] += amp * vm_rng_normal(&r);
		}
		s->key = at->key;
		directions(s, theta);
	} else if (!s->have) {
		directions(s, theta); /* after a load: the mesh's angles */
	}
	s->have = 1;
	double f0 = s->c.xi * s->c.v0;
	for (int i = 0; i < m->nv; i++) {
		double sx = 0, sy = 0;
		int z = 0;
		for (int k = 0; k < VM_MAXDEG; k++) {
			int c = m->vcell[VM_MAXDEG * i + k];
			if (c < 0)
				continue;
			z++;
			if (m->cell_wall[c])
				continue;
			sx += s->n[2 * c];
			sy += s->n[2 * c + 1];
		}
		if (z) {
			f[2 * i] += f0 * sx / z;
			f[2 * i + 1] += f0 * sy / z;
		}
	}
	return VM_OK;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	int rc = vm_put(f, &s->base, sizeof s->base, 1);
	return rc ? rc : vm_put(f, &s->key, sizeof s->key, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	int rc = vm_get(f, &s->base, sizeof s->base, 1);
	if (!rc)
		rc = vm_get(f, &s->key, sizeof s->key, 1);
	s->have = 0; /* the angles are the checkpoint's mesh's */
	return rc;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_FORCE,
	.name = "self_propulsion",
	.doc = "motile cells: force xi v0 n_c shared by each cell's vertices, polarity diffusing with Dr",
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
