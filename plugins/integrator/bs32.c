/* bs32: adaptive Bogacki-Shampine 3(2) embedded pair with step-size control
 *
 *   k1 = v(r), k2 = v(r + h/2 k1), k3 = v(r + 3h/4 k2)
 *   r(t + h) = r + h (2/9 k1 + 1/3 k2 + 4/9 k3)                       (third order)
 *   k4 = v(r(t + h)),  error = h (-5/72 k1 + 1/12 k2 + 1/9 k3 - 1/8 k4)  (vs second order)
 *
 * A step is accepted when max_i |error_i| / (atol + rtol |h v_i|) <= 1 (v the step's
 * velocity: the tolerance is on positions, relative to the step's own displacement, since
 * absolute positions in a box carry no scale), and when no junction has turned through
 * zero length inside it (T1 detection: such a step would hide a T1 from the T1 pass).
 * Otherwise, and when a trial position gives a non-finite force or velocity, the step
 * shrinks and is retried. The next step grows by 0.9 err^(-1/3), at most 5x. Steps never
 * exceed max_dt nor overrun the next observer sample or stage end (dt_max). k4 is
 * the next step's k1 (first same as last) unless a T1, a stage change or anything else
 * touched the mesh in between. The first step tries the integrator's dt. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	double atol, rtol, max_dt, min_dt;
} cfg;

static const vm_param params[] = {
	VM_ROW_DOUBLE(cfg, atol, "1e-6", 1e-15, 1,
		      "absolute tolerance on each coordinate's error per step (length units)"),
	VM_ROW_DOUBLE(cfg, rtol, "1e-3", 0, 1,
		      "tolerance relative to each coordinate's move in the step"),
	VM_ROW_DOUBLE(cfg, max_dt, "1", 1e-12, 1e6, "largest step"),
	VM_ROW_DOUBLE(cfg, min_dt, "1e-9", 1e-15, 1,
		      "smallest step: below it the run stops (the mesh is too stiff or "
		      "tangled)"),
};

typedef struct st {
	cfg c;
	int n;
	double *x0, *k1, *k2, *k3, *k4, *f1, *f4;
	/* saved in checkpoints: the step size and the first-same-as-last stage */
	double h;
	int fsal;
	long fsal_step, fsal_t1;
	int fsal_stage;
	double rejected;
} st;

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *(const cfg *)c_;
	s->n = 2 * ctx->mesh->nv;
	s->x0 = malloc(7 * (size_t)s->n * sizeof(double));
	if (!s->x0) {
		free(s);
		return VM_ENOMEM;
	}
	s->k1 = s->x0 + s->n;
	s->k2 = s->k1 + s->n;
	s->k3 = s->k2 + s->n;
	s->k4 = s->k3 + s->n;
	s->f1 = s->k4 + s->n;
	s->f4 = s->f1 + s->n;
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

/* 1 if some junction turned through zero length between positions a and b */
static int junction_flipped(const vm_mesh *m, const double *a, const double *b)
{
	for (int e = 0; e < m->ne; e++) {
		int i = m->edge[2 * e], j = m->edge[2 * e + 1];
		double da[2], db[2];
		vm_box_delta(&m->box, a + 2 * i, a + 2 * j, da);
		vm_box_delta(&m->box, b + 2 * i, b + 2 * j, db);
		if (da[0] * db[0] + da[1] * db[1] <= 0)
			return 1;
	}
	return 0;
}

static int step(void *s_, vm_ctx *ctx, const vm_rhs *rhs, double *dt, double dt_max)
{
	st *s = s_;
	vm_mesh *m = ctx->mesh;
	double *x = m->x;
	int n = s->n, rc;
	if (s->h <= 0)
		s->h = *dt;
	memcpy(s->x0, x, n * sizeof(double));
	if (s->fsal && s->fsal_step == ctx->step && s->fsal_t1 == ctx->t1_count &&
	    s->fsal_stage == ctx->stage) {
		memcpy(s->k1, s->k4, n * sizeof(double));
		memcpy(s->f1, s->f4, n * sizeof(double));
	} else if ((rc = rhs->eval(rhs->data, ctx->t, x, s->f1, s->k1))) {
		return rc;
	}
	s->fsal = 0;
	for (;;) {
		double h = s->h < s->c.max_dt ? s->h : s->c.max_dt;
		int last = 0;
		if (dt_max > 0 && h >= dt_max * (1 - 1e-12)) {
			h = dt_max;
			last = 1;
		}
		if (h < s->c.min_dt) {
			memcpy(x, s->x0, n * sizeof(double));
			return ctx->host->error(ctx, VM_EPLUGIN, "step size %g fell below min_dt = %g at t = %g "
						"(the mesh is too stiff or tangled for the "
						"tolerances)", h, s->c.min_dt, ctx->t);
		}
		double err = INFINITY;
		rhs->trying(rhs->data, h); /* the trial's step, for the forces' at->dt */
		for (int i = 0; i < n; i++)
			x[i] = s->x0[i] + 0.5 * h * s->k1[i];
		rc = rhs->eval(rhs->data, ctx->t + 0.5 * h, x, m->f, s->k2);
		if (!rc) {
			for (int i = 0; i < n; i++)
				x[i] = s->x0[i] + 0.75 * h * s->k2[i];
			rc = rhs->eval(rhs->data, ctx->t + 0.75 * h, x, m->f, s->k3);
		}
		if (!rc) {
			for (int i = 0; i < n; i++)
				x[i] = s->x0[i] + h * (2.0 / 9 * s->k1[i] + 1.0 / 3 * s->k2[i] +
						       4.0 / 9 * s->k3[i]);
			rc = rhs->eval(rhs->data, ctx->t + h, x, s->f4, s->k4);
		}
		if (!rc) {
			err = 0;
			for (int i = 0; i < n; i++) {
				double e = h * (-5.0 / 72 * s->k1[i] + 1.0 / 12 * s->k2[i] +
						1.0 / 9 * s->k3[i] - 1.0 / 8 * s->k4[i]);
				double sc = s->c.atol + s->c.rtol * fabs(x[i] - s->x0[i]);
				double r = fabs(e) / sc;
				if (!(r <= err))
					err = r; /* NaN too */
			}
			if (err <= 1 && junction_flipped(m, s->x0, x))
				err = 2; /* a T1 hidden inside the step: retry with half the step */
		} else if (rc != VM_RETRY) { /* a non-finite trial: shrink below; else give up */
			memcpy(x, s->x0, n * sizeof(double));
			return rc;
		}
		if (err <= 1) {
			for (int i = 0; i < n; i++)
				m->v[i] = (x[i] - s->x0[i]) / h;
			memcpy(m->f, s->f1, n * sizeof(double));
			double grow = err > 0 ? 0.9 * pow(err, -1.0 / 3) : 5;
			/* a step cut short by an event says nothing about the next one */
			if (!last || h >= s->h)
				s->h = h * (grow < 5 ? grow : 5);
			*dt = h;
			s->fsal = 1;
			s->fsal_step = ctx->step + 1;
			s->fsal_t1 = ctx->t1_count;
			s->fsal_stage = ctx->stage;
			return VM_OK;
		}
		/* rejected: shrink (a non-finite trial by 4x) and retry from the start */
		double shrink = isfinite(err) ? 0.9 * pow(err, -1.0 / 3) : 0.25;
		s->h = h * (shrink > 0.2 ? shrink : 0.2);
		s->rejected++;
		ctx->host->summary(ctx, "bs32_rejected_steps", s->rejected);
		memcpy(x, s->x0, n * sizeof(double));
	}
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_put(f, &s->h, sizeof s->h, 1) || vm_put(f, &s->fsal, sizeof s->fsal, 1) ||
	       vm_put(f, &s->fsal_step, sizeof s->fsal_step, 1) ||
	       vm_put(f, &s->fsal_t1, sizeof s->fsal_t1, 1) ||
	       vm_put(f, &s->fsal_stage, sizeof s->fsal_stage, 1) ||
	       vm_put(f, &s->rejected, sizeof s->rejected, 1) ||
	       vm_put(f, s->k4, sizeof(double), s->n) || vm_put(f, s->f4, sizeof(double), s->n);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	if (vm_get(f, &s->h, sizeof s->h, 1) || vm_get(f, &s->fsal, sizeof s->fsal, 1) ||
	    vm_get(f, &s->fsal_step, sizeof s->fsal_step, 1) ||
	    vm_get(f, &s->fsal_t1, sizeof s->fsal_t1, 1) ||
	    vm_get(f, &s->fsal_stage, sizeof s->fsal_stage, 1) ||
	    vm_get(f, &s->rejected, sizeof s->rejected, 1) ||
	    vm_get(f, s->k4, sizeof(double), s->n) || vm_get(f, s->f4, sizeof(double), s->n))
		return VM_EIO;
	if (!isfinite(s->h))
		return ctx->host->error(ctx, VM_EPLUGIN, "step size %g in the checkpoint", s->h);
	return VM_OK;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_INTEGRATOR,
	.flags = VM_PLUGIN_ADAPTIVE,
	.name = "bs32",
	.doc = "adaptive Bogacki-Shampine 3(2): error-controlled steps with T1 detection",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.step = step,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
