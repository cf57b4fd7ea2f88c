/* vtk: VTK XML PolyData snapshots (vtk/frame_NNNNNN.vtp) and a ParaView time series
 * (tissue.pvd, rewritten at every sample so an interrupted run still opens).
 *
 * Each cell is written as its own polygon, unwrapped around its first vertex and shifted
 * so that its centre lies in the box: cells crossing a periodic edge draw whole.
 * Cell arrays: area, perimeter, type, wall, Q (Qxx, Qxy, 0), director (long axis scaled by
 * |Q| = sqrt(Qxx^2 + Qxy^2)). Point arrays: velocity, force, vertex (mesh vertex id). */
#include <stdio.h>
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct st {
	long nframes, cap;
	double *times;
	double *rel;
	int relcap;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	st *s = ctx->host->alloc(sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	return ctx->outdir ? vm_output_dir(ctx, "vtk") : VM_OK;
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	free(s->times);
	free(s->rel);
	free(s);
}

static int write_pvd(st *s, vm_ctx *ctx)
{
	FILE *f = vm_output_create(ctx, "tissue.pvd");
	if (!f)
		return VM_EIO;
	fputs("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
	      "<Collection>\n", f);
	for (long i = 0; i < s->nframes; i++)
		fprintf(f, "<DataSet timestep=\"%.10g\" file=\"vtk/frame_%06ld.vtp\"/>\n",
			s->times[i], i);
	fputs("</Collection>\n</VTKFile>\n", f);
	return vm_output_commit(ctx, f);
}

static int sample(void *s_, vm_ctx *ctx)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (s->relcap < m->cstride) {
		free(s->rel);
		s->relcap = m->cstride;
		s->rel = malloc(2 * (size_t)s->relcap * sizeof(double));
		if (!s->rel)
			return VM_ENOMEM;
	}
	char name[64];
	snprintf(name, sizeof name, "vtk/frame_%06ld.vtp", s->nframes);
	FILE *f = vm_output_create(ctx, name);
	if (!f)
		return VM_EIO;
	long np = 0;
	for (int c = 0; c < m->nc; c++)
		np += m->cell_nv[c];
	fprintf(f, "<?xml version=\"1.0\"?>\n"
		"<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
		"<PolyData>\n<FieldData><DataArray type=\"Float64\" Name=\"TIME\" "
		"NumberOfTuples=\"1\" format=\"ascii\">%.10g</DataArray></FieldData>\n"
		"<Piece NumberOfPoints=\"%ld\" NumberOfPolys=\"%d\">\n<Points>\n"
		"<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
		ctx->t, np, m->nc);
	for (int c = 0; c < m->nc; c++) {
		int n = vm_cell_polygon(m, m->x, c, s->rel);
		for (int k = 0; k < n; k++)
			fprintf(f, "%.9g %.9g 0\n", s->rel[2 * k], s->rel[2 * k + 1]);
	}
	fputs("</DataArray>\n</Points>\n<PointData Vectors=\"velocity\">\n", f);
	const char *names[2] = {"velocity", "force"};
	const double *arr[2] = {m->v, m->f};
	for (int a = 0; a < 2; a++) {
		fprintf(f, "<DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"3\" "
			"format=\"ascii\">\n", names[a]);
		for (int c = 0; c < m->nc; c++) {
			const int *cv = vm_cell_verts(m, c);
			for (int k = 0; k < m->cell_nv[c]; k++)
				fprintf(f, "%.9g %.9g 0\n", arr[a][2 * cv[k]], arr[a][2 * cv[k] + 1]);
		}
		fputs("</DataArray>\n", f);
	}
	fputs("<DataArray type=\"Int32\" Name=\"vertex\" format=\"ascii\">\n", f);
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		for (int k = 0; k < m->cell_nv[c]; k++)
			fprintf(f, "%d\n", cv[k]);
	}
	fputs("</DataArray>\n</PointData>\n<CellData Scalars=\"area\">\n", f);
	double *buf = malloc(7 * (size_t)m->nc * sizeof(double));
	if (!buf) {
		vm_output_discard(ctx, f);
		return VM_ENOMEM;
	}
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, c, 1, &g);
		double *b = buf + 7 * c;
		b[0] = g.area;
		b[1] = g.perim;
		b[2] = g.q[0];
		b[3] = g.q[1];
		double mag = sqrt(g.q[0] * g.q[0] + g.q[1] * g.q[1]);
		double th = 0.5 * atan2(g.q[1], g.q[0]);
		b[4] = mag * cos(th);
		b[5] = mag * sin(th);
	}
	const char *sc[2] = {"area", "perimeter"};
	for (int a = 0; a < 2; a++) {
		fprintf(f, "<DataArray type=\"Float64\" Name=\"%s\" format=\"ascii\">\n", sc[a]);
		for (int c = 0; c < m->nc; c++)
			fprintf(f, "%.9g\n", buf[7 * c + a]);
		fputs("</DataArray>\n", f);
	}
	const char *vc[2] = {"Q", "director"};
	for (int a = 0; a < 2; a++) {
		fprintf(f, "<DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"3\" "
			"format=\"ascii\">\n", vc[a]);
		for (int c = 0; c < m->nc; c++)
			fprintf(f, "%.9g %.9g 0\n", buf[7 * c + 2 + 2 * a], buf[7 * c + 3 + 2 * a]);
		fputs("</DataArray>\n", f);
	}
	free(buf);
	fputs("<DataArray type=\"Int32\" Name=\"type\" format=\"ascii\">\n", f);
	for (int c = 0; c < m->nc; c++)
		fprintf(f, "%d\n", m->cell_type[c]);
	fputs("</DataArray>\n<DataArray type=\"UInt8\" Name=\"wall\" format=\"ascii\">\n", f);
	for (int c = 0; c < m->nc; c++)
		fprintf(f, "%d\n", m->cell_wall[c]);
	fputs("</DataArray>\n</CellData>\n<Polys>\n"
	      "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n", f);
	long off = 0;
	for (int c = 0; c < m->nc; c++) {
		for (int k = 0; k < m->cell_nv[c]; k++)
			fprintf(f, "%ld ", off + k);
		off += m->cell_nv[c];
		fputc('\n', f);
	}
	fputs("</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n", f);
	off = 0;
	for (int c = 0; c < m->nc; c++) {
		off += m->cell_nv[c];
		fprintf(f, "%ld\n", off);
	}
	fputs("</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n", f);
	if (vm_output_commit(ctx, f))
		return VM_EIO;
	if (s->nframes == s->cap) {
		s->cap = s->cap ? 2 * s->cap : 64;
		double *t = realloc(s->times, s->cap * sizeof(double));
		if (!t)
			return VM_ENOMEM;
		s->times = t;
	}
	s->times[s->nframes++] = ctx->t;
	return write_pvd(s, ctx);
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_put(f, &s->nframes, sizeof s->nframes, 1) ||
	       vm_put(f, s->times, sizeof(double), s->nframes);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	long n;
	if (vm_get(f, &n, sizeof n, 1))
		return VM_EIO;
	if (n < 0 || (size_t)n > vm_left(f) / sizeof(double))
		return ctx->host->error(ctx, "%ld frames in the checkpoint, with times for %zu", n,
					vm_left(f) / sizeof(double));
	free(s->times);
	s->cap = n > 64 ? n : 64;
	s->times = malloc(s->cap * sizeof(double));
	if (!s->times)
		return VM_ENOMEM;
	s->nframes = n;
	return vm_get(f, s->times, sizeof(double), n);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.name = "vtk",
	.doc = "ParaView snapshots: vtk/frame_*.vtp and the time series tissue.pvd",
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
