/* profiles: plaquette averages of v_x and Q (docs/model.md, "Measurements")
 *
 * The box is cut into nx x ny plaquettes; a plaquette's value is the average over all
 * (cell, sample) pairs whose centre lies in it. nx = ny = 0 (default) takes the lattice's
 * own grid: nx = Lx / w, ny = Ly / h for hexagons of the mean cell area (w = sqrt 3 s,
 * h = 1.5 s), i.e. one plaquette per cell of the starting lattice. Row profiles use ny
 * rows across the full width.
 *   profile_grid.csv: ix, iy, x, y, samples, vx, vy, Qxx, Qxy
 *   profile_rows.csv: row, y, samples, vx, vy, Qxx, Qxy, Q (= |Q|), director (radians)
 * Plaquettes no cell centre visited have empty value fields. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	long nx, ny;
} cfg;

static const vm_param params[] = {
	VM_ROW_INT(cfg, nx, "0", 0, 1e6, "plaquettes along x (0 = one per lattice cell)"),
	VM_ROW_INT(cfg, ny, "0", 0, 1e6,
		   "plaquettes along y, also the rows of the row profile (0 = one per "
		   "lattice row)"),
};

enum { NF = 5 }; /* count, vx, vy, qxx, qxy */

typedef struct st {
	int nx, ny;
	double *grid, *rows;
} st;

static int init(void **out, const void *c_, vm_ctx *ctx)
{
	const cfg *c = c_;
	const vm_mesh *m = ctx->mesh;
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	double side = sqrt(2 * (m->box.lx * m->box.ly / m->nc) / (3 * sqrt(3.0)));
	s->nx = c->nx ? (int)c->nx : (int)fmax(1, nearbyint(m->box.lx / (sqrt(3.0) * side)));
	s->ny = c->ny ? (int)c->ny : (int)fmax(1, nearbyint(m->box.ly / (1.5 * side)));
	s->grid = calloc(1, (size_t)s->nx * s->ny * NF * sizeof(double));
	s->rows = calloc(1, (size_t)s->ny * NF * sizeof(double));
	if (!s->grid || !s->rows)
		return VM_ENOMEM;
	return VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	free(s->grid);
	free(s->rows);
	free(s);
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geom g;
		double v[2];
		vm_cell_geometry(m, m->x, c, 1, &g);
		vm_cell_velocity(m, c, v);
		int ix = (int)floor(g.centre[0] / m->box.lx * s->nx);
		int iy = (int)floor(g.centre[1] / m->box.ly * s->ny);
		ix = ix < 0 ? 0 : ix >= s->nx ? s->nx - 1 : ix;
		iy = iy < 0 ? 0 : iy >= s->ny ? s->ny - 1 : iy;
		double val[NF] = {1, v[0], v[1], g.q[0], g.q[1]};
		double *a = s->grid + ((size_t)iy * s->nx + ix) * NF, *b = s->rows + (size_t)iy * NF;
		for (int k = 0; k < NF; k++) {
			a[k] += val[k];
			b[k] += val[k];
		}
	}
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	FILE *f = vm_output_create(ctx, "profile_grid.csv");
	if (!f)
		return VM_EIO;
	fputs("ix,iy,x,y,samples,vx,vy,Qxx,Qxy\n", f);
	for (int iy = 0; iy < s->ny; iy++)
		for (int ix = 0; ix < s->nx; ix++) {
			const double *a = s->grid + ((size_t)iy * s->nx + ix) * NF;
			double x = (ix + 0.5) * m->box.lx / s->nx, y = (iy + 0.5) * m->box.ly / s->ny;
			if (a[0] > 0)
				fprintf(f, "%d,%d,%.8g,%.8g,%.0f,%.10g,%.10g,%.10g,%.10g\n", ix, iy, x, y,
					a[0], a[1] / a[0], a[2] / a[0], a[3] / a[0], a[4] / a[0]);
			else
				fprintf(f, "%d,%d,%.8g,%.8g,0,,,,\n", ix, iy, x, y);
		}
	if (vm_output_commit(ctx, f) || !(f = vm_output_create(ctx, "profile_rows.csv")))
		return VM_EIO;
	fputs("row,y,samples,vx,vy,Qxx,Qxy,Q,director\n", f);
	for (int iy = 0; iy < s->ny; iy++) {
		const double *a = s->rows + (size_t)iy * NF;
		double y = (iy + 0.5) * m->box.ly / s->ny;
		if (a[0] > 0) {
			double qxx = a[3] / a[0], qxy = a[4] / a[0];
			fprintf(f, "%d,%.8g,%.0f,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", iy, y, a[0],
				a[1] / a[0], a[2] / a[0], qxx, qxy, hypot(qxx, qxy),
				0.5 * atan2(qxy, qxx));
		} else {
			fprintf(f, "%d,%.8g,0,,,,,,\n", iy, y);
		}
	}
	ctx->host->summary(ctx, "profile_nx", s->nx);
	ctx->host->summary(ctx, "profile_ny", s->ny);
	return vm_output_commit(ctx, f);
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_put(f, s->grid, sizeof(double), (size_t)s->nx * s->ny * NF) ||
	       vm_put(f, s->rows, sizeof(double), (size_t)s->ny * NF);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_get(f, s->grid, sizeof(double), (size_t)s->nx * s->ny * NF) ||
	       vm_get(f, s->rows, sizeof(double), (size_t)s->ny * NF);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "profiles",
	.doc = "plaquette maps and row profiles of v_x, v_y and Q averaged over the window",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.finish = finish,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
