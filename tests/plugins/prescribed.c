/* prescribed: a test-only "dissipation" that ignores the forces and sets a known velocity
 * field, so observers can be checked against exact answers through the real run loop.
 *   mode uniform: v = (vx, vy);  shear: v_x = gamma (y - Ly/2);  random: every component
 *   an independent normal of standard deviation sigma each step;  zero: v = 0;  one: vertex
 *   `vertex` moves at (vx, vy), every other one rests.
 * Fixed vertices always get v = 0. Its table is written out in full, mode a string with
 * choices and check the buffer kind, as plugins built for ABI 2.0 to 2.2 have them. */
#include <math.h>
#include <string.h>

#include "vmflow/plugin.h"

typedef struct cfg {
	char mode[VM_STRING_MAX];
	double vx, vy, gamma, sigma;
	long vertex;
} cfg;

static const char *const modes[] = {"uniform", "shear", "random", "zero", "one", NULL};

static const vm_param params[] = {
	{"mode", VM_PARAM_STRING, offsetof(cfg, mode), "uniform", 0, 0, "velocity field", modes, 0},
	{"vx", VM_PARAM_DOUBLE, offsetof(cfg, vx), "0", -1e3, 1e3, "uniform x velocity", NULL, 0},
	{"vy", VM_PARAM_DOUBLE, offsetof(cfg, vy), "0", -1e3, 1e3, "uniform y velocity", NULL, 0},
	{"gamma", VM_PARAM_DOUBLE, offsetof(cfg, gamma), "0", -1e3, 1e3, "shear rate", NULL, 0},
	{"sigma", VM_PARAM_DOUBLE, offsetof(cfg, sigma), "0", 0, 1e3, "random speed scale", NULL, 0},
	{"vertex", VM_PARAM_INT, offsetof(cfg, vertex), "0", 0, 1e9, "the vertex mode one moves", NULL, 0},
};

/* the check of ABI 2.0 (a message into err), which later ABIs still call */
static int check(const void *c_, char *err, size_t n)
{
	const cfg *c = c_;
	if (c->sigma > 0 && strcmp(c->mode, "random")) {
		snprintf(err, n, "sigma %g means nothing in mode %s", c->sigma, c->mode);
		return 1;
	}
	return 0;
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	*out = (void *)c;
	return VM_OK;
}

static int solve(void *s, vm_ctx *ctx, const vm_eval *at, const double *f, double *v)
{
	const cfg *c = s;
	const vm_mesh *m = ctx->mesh;
	for (int i = 0; i < m->nv; i++) {
		double a = 0, b = 0;
		if (!strcmp(c->mode, "uniform")) {
			a = c->vx;
			b = c->vy;
		} else if (!strcmp(c->mode, "one")) {
			a = i == c->vertex ? c->vx : 0;
			b = i == c->vertex ? c->vy : 0;
		} else if (!strcmp(c->mode, "shear")) {
			a = c->gamma * (m->x[2 * i + 1] - 0.5 * m->box.ly);
		} else if (!strcmp(c->mode, "random")) {
			/* Box-Muller from the run's generator */
			double u1 = vm_rng_uniform(ctx->rng), u2 = vm_rng_uniform(ctx->rng);
			double r = sqrt(-2 * log(1 - u1));
			a = c->sigma * r * cos(2 * M_PI * u2);
			b = c->sigma * r * sin(2 * M_PI * u2);
		}
		v[2 * i] = m->fixed[i] ? 0 : a;
		v[2 * i + 1] = m->fixed[i] ? 0 : b;
	}
	return VM_OK;
}

static const vm_plugin desc = {VM_PLUGIN_INIT,
			       .kind = VM_KIND_DISSIPATION,
			       .name = "prescribed",
			       .doc = "test only: a prescribed velocity field",
			       .params = params,
			       .nparams = VM_NPARAMS(params),
			       .config_size = sizeof(cfg),
			       .check = check,
			       .init = init,
			       .solve = solve};
VM_PLUGIN_EXPORT(desc)
