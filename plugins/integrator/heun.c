/* heun: Heun's method (explicit trapezoidal rule, RK2), second order
 *
 *   k1 = v(r),  k2 = v(r + dt k1),  r(t + dt) = r + dt/2 (k1 + k2)
 *
 * Two force evaluations and two solves per step (the dissipation factor is reused: the
 * topology only changes in the T1 pass between steps). */
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct st {
	double *x0, *k1, *f1;
	int n;
} st;

static int init(void **out, const void *cfg, vm_ctx *ctx)
{
	(void)cfg;
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->n = 2 * ctx->mesh->nv;
	s->x0 = malloc(3 * (size_t)s->n * sizeof(double));
	if (!s->x0) {
		ctx->host->free(s);
		return VM_ENOMEM;
	}
	s->k1 = s->x0 + s->n;
	s->f1 = s->k1 + s->n;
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
	int n = s->n;
	int rc = rhs->eval(rhs->data, x, s->f1, s->k1);
	if (rc)
		return rc;
	memcpy(s->x0, x, n * sizeof(double));
	for (int i = 0; i < n; i++)
		x[i] = s->x0[i] + h * s->k1[i];
	if ((rc = rhs->eval(rhs->data, x, m->f, m->v))) {
		memcpy(x, s->x0, n * sizeof(double));
		return rc;
	}
	for (int i = 0; i < n; i++) {
		double v = 0.5 * (s->k1[i] + m->v[i]);
		x[i] = s->x0[i] + h * v;
		m->v[i] = v;
	}
	memcpy(m->f, s->f1, n * sizeof(double)); /* the force at the start, as for euler */
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_INTEGRATOR,
	.name = "heun",
	.doc = "Heun's method (RK2): two force evaluations and solves per step, second order",
	.init = init,
	.finalize = finalize,
	.step = step,
};

VM_PLUGIN_EXPORT(desc)
