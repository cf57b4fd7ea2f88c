/* M v = f on the factor: both components at once; and the factor applied to a noise vector
 * (B z with M = B B'), what thermal forces need. */
#include "../substrate.h"
#include "friction.h"

/* P M P' = L D L': gather f in the factor's order (x, y interleaved: one pass over L serves
 * both), solve L z = b, D w = z (folded into the forward pass), L' u = w, scatter.
 * Hand-written rather than cholmod_solve2: no permuted copies in between, and a row's x and
 * y are one two-lane vector, which halves the loads and stores of the inner loops that set
 * the pace. Each solve adds its predicted cost to the work the policy accounts (policy.c).
 * With eta = 0 M is diagonal: substrate friction, no factor at all. */
int fr_solve(void *s_, vm_ctx *ctx, const vm_eval *at, const double *f, double *v)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_velocity(m, s->c.xi, f, v);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	/* a row's (x, y) as one two-lane vector: one load, one multiply-add, one store */
	vm_v2d *restrict b = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		b[k] = (vm_v2d){f[2 * i], f[2 * i + 1]};
	}
	for (int j = 0; j < n; j++) {
		int p = Lp[j], end = p + Lnz[j];
		vm_v2d bj = b[j];
		for (p++; p < end; p++)
			b[Li[p]] -= Lx[p] * bj;
		b[j] = bj / Lx[Lp[j]];
	}
	for (int j = n - 1; j >= 0; j--) {
		int p = Lp[j] + 1, end = Lp[j] + Lnz[j];
		vm_v2d b0 = b[j], b1 = {0, 0};
		for (; p + 1 < end; p += 2) {
			b0 -= Lx[p] * b[Li[p]];
			b1 -= Lx[p + 1] * b[Li[p + 1]];
		}
		if (p < end)
			b0 -= Lx[p] * b[Li[p]];
		b[j] = b0 + b1;
	}
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		v[2 * i] = b[k][0];
		v[2 * i + 1] = b[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		v[2 * s->fixedv[k]] = 0;
		v[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}

/* B z for B = P' L D^(1/2) (so B B' = P' L D L' P = M), both components at once: z's
 * entries are independent, so which row of the factor each feeds does not matter; fixed
 * vertices get 0. One pass over L, the cost of half a solve. With eta = 0, sqrt(xi) z. */
int fr_noise(void *s_, vm_ctx *ctx, const vm_eval *at, const double *z, double *out)
{
	(void)at;
	fr_st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->c.eta == 0) {
		substrate_noise(m, s->c.xi, z, out);
		return VM_OK;
	}
	const cholmod_factor *L = s->L;
	if (L->is_ll || L->is_super || L->xtype != CHOLMOD_REAL)
		return ctx->host->error(ctx, VM_EPLUGIN, "the factor is not a real simplicial LDL'");
	fr_work(s, FR_WORK_SOLVE, 0.5 * fr_solve_ns(s));
	int n = s->n;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	const double *Lx = L->x;
	vm_v2d *restrict y = (vm_v2d *)s->b2;
	for (int k = 0; k < n; k++)
		y[k] = (vm_v2d){0, 0};
	/* y = L w, w_j = sqrt(D_j) z_j: column j of L (unit diagonal) times w_j */
	for (int j = 0; j < n; j++) {
		int p = Lp[j], end = p + Lnz[j], i = s->pvert[j];
		vm_v2d w = sqrt(Lx[p]) * (vm_v2d){z[2 * i], z[2 * i + 1]};
		y[j] += w;
		for (p++; p < end; p++)
			y[Li[p]] += Lx[p] * w;
	}
	for (int k = 0; k < n; k++) {
		int i = s->pvert[k];
		out[2 * i] = y[k][0];
		out[2 * i + 1] = y[k][1];
	}
	for (int k = 0; k < s->nfixed; k++) {
		out[2 * s->fixedv[k]] = 0;
		out[2 * s->fixedv[k] + 1] = 0;
	}
	return VM_OK;
}
