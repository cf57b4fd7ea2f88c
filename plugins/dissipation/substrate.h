/* Friction with a fixed substrate alone, M = xi I on free vertices (docs/model.md,
 * "Dynamics and dissipation" with eta = 0): what substrate.c is, and what the friction
 * plugins (friction/) do when eta = 0. Fixed vertices get v = 0 and no noise. */
#ifndef VMFLOW_PLUGIN_SUBSTRATE_H
#define VMFLOW_PLUGIN_SUBSTRATE_H

#include <math.h>

#include "vmflow/mesh.h"

/* v = f / xi on free vertices, 0 on fixed ones. */
static inline void substrate_velocity(const vm_mesh *m, double xi, const double *f, double *v)
{
	double inv = 1 / xi;
	for (int i = 0; i < m->nv; i++) {
		double k = m->fixed[i] ? 0 : inv;
		v[2 * i] = k * f[2 * i];
		v[2 * i + 1] = k * f[2 * i + 1];
	}
}

/* The noise factor: out = sqrt(xi) z on free vertices, 0 on fixed ones (a force of
 * covariance xi I from unit normal z). */
static inline void substrate_noise(const vm_mesh *m, double xi, const double *z, double *out)
{
	double k0 = sqrt(xi);
	for (int i = 0; i < m->nv; i++) {
		double k = m->fixed[i] ? 0 : k0;
		out[2 * i] = k * z[2 * i];
		out[2 * i + 1] = k * z[2 * i + 1];
	}
}

#endif
