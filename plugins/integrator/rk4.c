/* rk4: the classical fourth-order Runge-Kutta method
 *
 *   k1 = v(r), k2 = v(r + dt/2 k1), k3 = v(r + dt/2 k2), k4 = v(r + dt k3)
 *   r(t + dt) = r + dt/6 (k1 + 2 k2 + 2 k3 + k4)
 *
 * Four force evaluations and four solves per step, one factor (the topology only changes
 * in the T1 pass between steps). */
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct st {
	double *x0, *k, *acc, *f1;
	int n;
} st;

static int init(void **out, const void *cfg, vm_ctx *ctx)
{
	(void)cfg;
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->n = 2 * ctx->mesh->nv;
	s->x0 = malloc(4 * (size_t)s->n * sizeof(double));
	if (!s->x0) {
		ctx->host->free(s);
		return VM_ENOMEM;
	}
	s->k = s->x0 + s->n;
	s->acc = s->k + s->n;
	s->f1 = s->acc + s->n;
	*out = s;
	return VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (s)
		free(s->x0);
	free(s);
}

static int step(void *s_, vm_ctx *ctx, const vm_rhs *rhs, double *dt)
{
	st *s = s_;
	vm_mesh *m = ctx->mesh;
	double h = *dt, *x = m->x;
	int n = s->n, rc;
	static const double c[4] = {0, 0.5, 0.5, 1}, w[4] = {1, 2, 2, 1};
	memcpy(s->x0, x, n * sizeof(double));
	for (int j = 0; j < 4; j++) {
		if (j)
			for (int i = 0; i < n; i++)
				x[i] = s->x0[i] + c[j] * h * s->k[i];
		if ((rc = rhs->eval(rhs->data, x, j ? m->f : s->f1, s->k))) {
			memcpy(x, s->x0, n * sizeof(double));
			return rc;
		}
		for (int i = 0; i < n; i++)
			s->acc[i] = j ? s->acc[i] + w[j] * s->k[i] : s->k[i];
	}
	for (int i = 0; i < n; i++) {
		double v = s->acc[i] / 6;
		x[i] = s->x0[i] + h * v;
		m->v[i] = v;
	}
	memcpy(m->f, s->f1, n * sizeof(double)); /* the force at the start, as for euler */
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_INTEGRATOR,
	.name = "rk4",
	.doc = "classical Runge-Kutta: four force evaluations and solves per step, fourth order",
	.init = init,
	.finalize = finalize,
	.step = step,
};

VM_PLUGIN_EXPORT(desc)
