/* euler: explicit Euler, the study's integrator (docs/model.md, "Dynamics and dissipation")
 *
 *   r(t + dt) = r(t) + dt v(t),   v from the dissipation model at r(t) */
#include "vmflow/plugin.h"

static int step(void *s, vm_ctx *ctx, const vm_rhs *rhs, double *dt, double dt_max)
{
	(void)s;
	(void)dt_max;
	vm_mesh *m = ctx->mesh;
	int rc = rhs->eval(rhs->data, ctx->t, m->x, m->f, m->v);
	if (rc)
		return rc;
	double h = *dt;
	for (int i = 0; i < 2 * m->nv; i++)
		m->x[i] += h * m->v[i];
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_INTEGRATOR,
	.name = "euler",
	.doc = "explicit Euler: r += dt v (first order; the study's choice)",
	.step = step,
};

VM_PLUGIN_EXPORT(desc)
