/* The mesh watchdog: catches a tangled or broken mesh before it reaches the outputs. */
#include <stdio.h>

#include "internal.h"

static double orient(const double *a, const double *b, const double *c)
{
	return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* do segments p1-p2 and q1-q2 cross (properly)? */
static int crosses(const double *p1, const double *p2, const double *q1, const double *q2)
{
	double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
	double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
	return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

int vm_watchdog_check(const vm_mesh *m, double area0, double tol, char *msg, int len)
{
	for (int i = 0; i < 2 * m->nv; i++)
		if (!isfinite(m->x[i])) {
			snprintf(msg, len, "vertex %d has a non-finite coordinate (likely cause: the "
				 "time step is too large for these forces)", i / 2);
			return 1;
		}
	double rel[2 * 64], total = 0;
	for (int c = 0; c < m->nc; c++) {
		int n = m->cell_nv[c];
		if (n > 64)
			continue;
		vm_cell_unwrap(m, m->x, c, rel);
		double a2 = 0;
		for (int k = 0; k < n; k++) {
			int kn = (k + 1) % n;
			a2 += rel[2 * k] * rel[2 * kn + 1] - rel[2 * kn] * rel[2 * k + 1];
		}
		total += 0.5 * a2;
		if (!(a2 > 0)) {
			snprintf(msg, len, "cell %d (vertex %d) has signed area %g: inverted (likely "
				 "cause: time step too large, or activity too high for the T1 rule)",
				 c, vm_cell_verts(m, c)[0], 0.5 * a2);
			return 1;
		}
		for (int i = 0; i < n; i++)
			for (int j = i + 2; j < n; j++) {
				if (i == 0 && j == n - 1)
					continue;
				if (crosses(rel + 2 * i, rel + 2 * ((i + 1) % n), rel + 2 * j,
					    rel + 2 * ((j + 1) % n))) {
					snprintf(msg, len, "cell %d is self-intersecting: its junctions "
						 "%d-%d and %d-%d cross (likely cause: activity too high "
						 "for the T1 rule, a vertex crossed a junction; or dt too "
						 "large)", c, vm_cell_verts(m, c)[i],
						 vm_cell_verts(m, c)[(i + 1) % n], vm_cell_verts(m, c)[j],
						 vm_cell_verts(m, c)[(j + 1) % n]);
					return 2;
				}
			}
	}
	if (fabs(total - area0) > tol * fabs(area0)) {
		snprintf(msg, len, "the total area changed from %.12g to %.12g (relative %.3g): cells "
			 "overlap (likely cause: the mesh tangled; lower dt or activity)", area0,
			 total, (total - area0) / area0);
		return 1;
	}
	return 0;
}
