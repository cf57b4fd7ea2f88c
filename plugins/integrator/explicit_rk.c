/* heun, rk4: explicit Runge-Kutta methods from their Butcher tableaus. Built twice from
 * this file: -DVM_RK_HEUN gives `heun` (RK2, the explicit trapezoidal rule), otherwise
 * `rk4` (the classical fourth-order method).
 *
 *   k_j = v(r + dt sum_{l<j} a_jl k_l),   r(t + dt) = r + dt sum_j b_j k_j
 *
 * Each stage is one force evaluation and one solve with the same dissipation factor (the
 * topology only changes in the T1 pass between steps). Both tableaus here only look back
 * one stage (a_jl = 0 for l < j-1), so one stage vector and one running sum suffice.
 * After the step mesh->v is the step's mean velocity sum_j b_j k_j and mesh->f the force
 * at the start, as for euler. */
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

#ifdef VM_RK_HEUN
#define NSTAGE 2
static const double c_prev[NSTAGE] = {0, 1};     /* a_{j,j-1}, = c_j (the stage's time) */
static const double b[NSTAGE] = {0.5, 0.5};
#define NAME "heun"
#define DOC "Heun's method (RK2): two force evaluations and solves per step, second order"
#else
#define NSTAGE 4
static const double c_prev[NSTAGE] = {0, 0.5, 0.5, 1};
static const double b[NSTAGE] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
#define NAME "rk4"
#define DOC "classical Runge-Kutta: four force evaluations and solves per step, fourth order"
#endif

typedef struct st {
	double *x0, *k, *acc, *f1; /* f1: the later stages' forces (read by no one) */
	int n;
} st;

static int init(void **out, const void *cfg, vm_ctx *ctx)
{
	(void)cfg;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->n = 2 * ctx->mesh->nv;
	s->x0 = malloc(4 * (size_t)s->n * sizeof(double));
	if (!s->x0) {
		free(s);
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

/* coordinates per item on the run's threads: a fixed number (each coordinate's update is
 * its own, so the bits are the same for any number of threads) */
#define CHUNK 512

typedef struct job {
	st *s;
	vm_mesh *m;
	int j;
	double h;
} job;

/* coordinates CHUNK k .. of stage j's update: the running sum, and in the same pass the
 * next stage's positions or, after the last stage, the step's */
static void update(void *arg, int item)
{
	const job *jb = arg;
	st *s = jb->s;
	double *x = jb->m->x, *v = jb->m->v, h = jb->h;
	int j = jb->j, i0 = item * CHUNK, i1 = i0 + CHUNK < s->n ? i0 + CHUNK : s->n;
	double bj = b[j], b0 = b[0];
	if (j + 1 < NSTAGE) {
		double cn = c_prev[j + 1];
		for (int i = i0; i < i1; i++) {
			s->acc[i] = j ? s->acc[i] + bj * s->k[i] : b0 * s->k[i];
			x[i] = s->x0[i] + cn * h * s->k[i];
		}
	} else
		for (int i = i0; i < i1; i++) {
			double a = j ? s->acc[i] + bj * s->k[i] : b0 * s->k[i];
			x[i] = s->x0[i] + h * a;
			v[i] = a;
		}
}

static int step(void *s_, vm_ctx *ctx, const vm_rhs *rhs, double *dt, double dt_max)
{
	(void)dt_max;
	st *s = s_;
	vm_mesh *m = ctx->mesh;
	double h = *dt, *x = m->x;
	int n = s->n, rc;
	memcpy(s->x0, x, n * sizeof(double));
	for (int j = 0; j < NSTAGE; j++) {
		/* one step back in the tableau: stage j is at t + c_j h with c_j = a_{j,j-1};
		 * the first stage's force is the step's (mesh->f), the others' go to f1 */
		if ((rc = rhs->eval(rhs->data, ctx->t + c_prev[j] * h, x, j ? s->f1 : m->f, s->k))) {
			memcpy(x, s->x0, n * sizeof(double));
			return rc;
		}
		job jb = {s, m, j, h};
		ctx->host->parallel(ctx, (n + CHUNK - 1) / CHUNK, update, &jb);
	}
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_INTEGRATOR,
	.name = NAME,
	.doc = DOC,
	.init = init,
	.finalize = finalize,
	.step = step,
};

VM_PLUGIN_EXPORT(desc)
