/* vtk: VTK XML PolyData snapshots (vtk/frame_NNNNNN.vtp) and a ParaView time series
 * (tissue.pvd, rewritten at every sample so an interrupted run still opens).
 *
 * Each cell is written as its own polygon, unwrapped around its first vertex and shifted
 * so that its centre lies in the box: cells crossing a periodic edge draw whole.
 * Cell arrays: area, perimeter, type, wall, Q (Qxx, Qxy, 0), director (long axis scaled by
 * |Q| = sqrt(Qxx^2 + Qxy^2)), and when every cell has a polarity angle (self_propulsion)
 * polarity (the angle theta_c, radians) and polarity_direction (cos, sin, 0), for glyphs.
 * Point arrays: velocity, force, vertex (mesh vertex id).
 *
 * format: binary (default) writes every array once, as raw native-endian bytes in the
 * file's AppendedData section, zlib-compressed in 32 kB blocks (vtkZLibDataCompressor,
 * UInt64 headers): about a seventh of the text's size, full doubles; the XML header
 * names the byte order. format: ascii writes the same arrays as text (9 digits). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

static const char *const formats[] = {"binary", "ascii", NULL};
enum format { FORMAT_BINARY, FORMAT_ASCII }; /* the order of formats */

typedef struct cfg {
	int format; /* enum format */
	long level;
} cfg;

static const vm_param params[] = {
	VM_ROW_CHOICE(cfg, format, "binary", formats,
		      "binary: appended, zlib-compressed arrays (small, exact doubles); ascii: "
		      "text"),
	VM_ROW_INT(cfg, level, "6", 1, 9, "zlib compression level (binary)"),
};

typedef struct st {
	cfg c;
	int binary;
	long nframes, cap;
	double *times;
	double *rel;
	int relcap;
	unsigned char *gbuf, *app; /* one frame's arrays; their compressed blocks */
	size_t gcap, app_len, app_cap;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->c = *(const cfg *)c;
	s->binary = s->c.format == FORMAT_BINARY;
	if (!ctx->outdir)
		return VM_OK;
	return vm_output_dir(ctx, "vtk");
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	free(s->times);
	free(s->rel);
	free(s->gbuf);
	free(s->app);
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

/* One data array of a frame, gathered before it is written either way. */
typedef struct arr {
	const char *name; /* NULL for the points */
	int type;         /* 0 Float64, 1 Int32, 2 UInt8 */
	int ncomp;
	long n;           /* tuples */
	void *data;
	unsigned long long offset; /* binary: where its block starts in the appended data */
} arr;

static const char *const type_names[3] = {"Float64", "Int32", "UInt8"};
static const size_t type_size[3] = {8, 4, 1};

static void put_ascii(FILE *f, const arr *a)
{
	for (long i = 0; i < a->n; i++) {
		for (int k = 0; k < a->ncomp; k++) {
			long j = i * a->ncomp + k;
			if (a->type == 0)
				fprintf(f, "%s%.9g", k ? " " : "", ((const double *)a->data)[j]);
			else if (a->type == 1)
				fprintf(f, "%s%d", k ? " " : "", ((const int32_t *)a->data)[j]);
			else
				fprintf(f, "%s%d", k ? " " : "", ((const uint8_t *)a->data)[j]);
		}
		fputc('\n', f);
	}
}

/* vtkZLibDataCompressor's layout, with a UInt64 header: number of blocks, block size,
 * size of the last block, each block's compressed size, then the blocks. */
enum { BLOCK = 1 << 15 };

static int append_zlib(st *s, arr *a)
{
	size_t bytes = (size_t)a->n * a->ncomp * type_size[a->type];
	size_t nb = bytes ? (bytes + BLOCK - 1) / BLOCK : 0;
	size_t need = s->app_len + (3 + nb) * 8 + compressBound(BLOCK) * nb;
	if (need > s->app_cap) {
		unsigned char *p = realloc(s->app, need);
		if (!p)
			return VM_ENOMEM;
		s->app = p;
		s->app_cap = need;
	}
	a->offset = s->app_len;
	uint64_t hdr[3] = {nb, BLOCK, nb ? bytes - (nb - 1) * BLOCK : 0};
	memcpy(s->app + s->app_len, hdr, sizeof hdr); /* blocks have any length: unaligned */
	unsigned char *out = s->app + s->app_len + (3 + nb) * 8;
	for (size_t b = 0; b < nb; b++) {
		size_t len = b + 1 < nb ? BLOCK : bytes - b * BLOCK;
		uLongf clen = compressBound(BLOCK);
		if (compress2(out, &clen, (const Bytef *)a->data + b * BLOCK, len, s->c.level) != Z_OK)
			return VM_ENOMEM;
		uint64_t c = clen;
		memcpy(s->app + s->app_len + (3 + b) * 8, &c, 8);
		out += clen;
	}
	s->app_len = out - s->app;
	return VM_OK;
}

static void put_header(FILE *f, const st *s, const arr *a)
{
	fprintf(f, "<DataArray type=\"%s\"", type_names[a->type]);
	if (a->name)
		fprintf(f, " Name=\"%s\"", a->name);
	if (a->ncomp > 1 || !a->name)
		fprintf(f, " NumberOfComponents=\"%d\"", a->ncomp);
	if (s->binary)
		fprintf(f, " format=\"appended\" offset=\"%llu\"/>\n", a->offset);
	else {
		fputs(" format=\"ascii\">\n", f);
		put_ascii(f, a);
		fputs("</DataArray>\n", f);
	}
}

static int little_endian(void)
{
	const uint16_t one = 1;
	return *(const unsigned char *)&one == 1;
}

/* the frame's arrays: points and point data per cell corner, cell data, polygons */
enum { A_PTS, A_VEL, A_FORCE, A_VERTEX, A_AREA, A_PERIM, A_Q, A_DIR, A_TYPE, A_WALL, A_POL,
       A_PDIR, A_CONN, A_OFFS, NA };

/* every cell has a polarity angle: the frame has the polarity arrays (as a JSON state has
 * "polarity"); an array of no tuples is not written */
static int has_polarity(const vm_mesh *m)
{
	int pol = m->nc > 0;
	for (int c = 0; pol && c < m->nc; c++)
		pol = isfinite(m->cell_polarity[c]) != 0;
	return pol;
}

static int gather(st *s, const vm_mesh *m, arr *a)
{
	long np = 0;
	for (int c = 0; c < m->nc; c++)
		np += m->cell_nv[c];
	static const struct { const char *name; int type, ncomp, per_cell; } spec[NA] = {
		[A_PTS] = {NULL, 0, 3, 0},         [A_VEL] = {"velocity", 0, 3, 0},
		[A_FORCE] = {"force", 0, 3, 0},    [A_VERTEX] = {"vertex", 1, 1, 0},
		[A_AREA] = {"area", 0, 1, 1},      [A_PERIM] = {"perimeter", 0, 1, 1},
		[A_Q] = {"Q", 0, 3, 1},            [A_DIR] = {"director", 0, 3, 1},
		[A_TYPE] = {"type", 1, 1, 1},      [A_WALL] = {"wall", 2, 1, 1},
		[A_POL] = {"polarity", 0, 1, 1},   [A_PDIR] = {"polarity_direction", 0, 3, 1},
		[A_CONN] = {"connectivity", 1, 1, 0}, [A_OFFS] = {"offsets", 1, 1, 1},
	};
	size_t total = 0;
	int pol = has_polarity(m);
	for (int k = 0; k < NA; k++) {
		long n = spec[k].per_cell ? m->nc : np;
		if ((k == A_POL || k == A_PDIR) && !pol)
			n = 0;
		a[k] = (arr){spec[k].name, spec[k].type, spec[k].ncomp, n, NULL, 0};
		total += (size_t)a[k].n * a[k].ncomp * type_size[a[k].type];
	}
	if (total > s->gcap) {
		free(s->gbuf);
		s->gbuf = malloc(total);
		s->gcap = s->gbuf ? total : 0;
		if (!s->gbuf)
			return VM_ENOMEM;
	}
	unsigned char *p = s->gbuf;
	for (int t = 0; t < 3; t++) /* doubles, then int32, then bytes: each array aligned */
		for (int k = 0; k < NA; k++)
			if (a[k].type == t) {
				a[k].data = p;
				p += (size_t)a[k].n * a[k].ncomp * type_size[t];
			}
	double *pts = a[A_PTS].data, *vel = a[A_VEL].data, *frc = a[A_FORCE].data;
	int32_t *vid = a[A_VERTEX].data, *conn = a[A_CONN].data, *offs = a[A_OFFS].data;
	long k = 0;
	for (int c = 0; c < m->nc; c++) {
		int n = vm_cell_polygon(m, m->x, c, s->rel);
		const int *cv = vm_cell_verts(m, c);
		for (int j = 0; j < n; j++, k++) {
			double *q[3] = {pts + 3 * k, vel + 3 * k, frc + 3 * k};
			q[0][0] = s->rel[2 * j];
			q[0][1] = s->rel[2 * j + 1];
			q[1][0] = m->v[2 * cv[j]];
			q[1][1] = m->v[2 * cv[j] + 1];
			q[2][0] = m->f[2 * cv[j]];
			q[2][1] = m->f[2 * cv[j] + 1];
			q[0][2] = q[1][2] = q[2][2] = 0;
			vid[k] = cv[j];
			conn[k] = (int32_t)k;
		}
		offs[c] = (int32_t)k;
	}
	double *area = a[A_AREA].data, *per = a[A_PERIM].data, *Q = a[A_Q].data, *dir = a[A_DIR].data;
	int32_t *type = a[A_TYPE].data;
	uint8_t *wall = a[A_WALL].data;
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geom g;
		vm_cell_geometry(m, m->x, c, 1, &g);
		area[c] = g.area;
		per[c] = g.perim;
		double mag = sqrt(g.q[0] * g.q[0] + g.q[1] * g.q[1]), th = 0.5 * atan2(g.q[1], g.q[0]);
		double qd[6] = {g.q[0], g.q[1], 0, mag * cos(th), mag * sin(th), 0};
		memcpy(Q + 3 * c, qd, 3 * sizeof(double));
		memcpy(dir + 3 * c, qd + 3, 3 * sizeof(double));
		type[c] = m->cell_type[c];
		wall[c] = m->cell_wall[c];
	}
	double *th = a[A_POL].data, *pd = a[A_PDIR].data;
	for (int c = 0; c < a[A_POL].n; c++) {
		th[c] = m->cell_polarity[c];
		pd[3 * c] = cos(th[c]);
		pd[3 * c + 1] = sin(th[c]);
		pd[3 * c + 2] = 0;
	}
	return VM_OK;
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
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
	arr a[NA];
	int rc = gather(s, m, a);
	s->app_len = 0;
	for (int k = 0; !rc && s->binary && k < NA; k++)
		if (a[k].n || (k != A_POL && k != A_PDIR))
			rc = append_zlib(s, &a[k]);
	if (rc)
		return rc;
	char name[64];
	snprintf(name, sizeof name, "vtk/frame_%06ld.vtp", s->nframes);
	FILE *f = vm_output_create(ctx, name);
	if (!f)
		return VM_EIO;
	fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"%s\" "
		"byte_order=\"%s\"%s>\n<PolyData>\n<FieldData><DataArray type=\"Float64\" "
		"Name=\"TIME\" NumberOfTuples=\"1\" format=\"ascii\">%.17g</DataArray></FieldData>\n"
		"<Piece NumberOfPoints=\"%ld\" NumberOfPolys=\"%d\">\n<Points>\n",
		s->binary ? "1.0" : "0.1", little_endian() ? "LittleEndian" : "BigEndian",
		s->binary ? " header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"" : "",
		ctx->t, a[A_PTS].n, m->nc);
	put_header(f, s, &a[A_PTS]);
	fputs("</Points>\n<PointData Vectors=\"velocity\">\n", f);
	for (int k = A_VEL; k <= A_VERTEX; k++)
		put_header(f, s, &a[k]);
	fputs("</PointData>\n<CellData Scalars=\"area\">\n", f);
	for (int k = A_AREA; k <= A_PDIR; k++)
		if (a[k].n || k < A_POL)
			put_header(f, s, &a[k]);
	fputs("</CellData>\n<Polys>\n", f);
	put_header(f, s, &a[A_CONN]);
	put_header(f, s, &a[A_OFFS]);
	fputs("</Polys>\n</Piece>\n</PolyData>\n", f);
	if (s->binary) {
		fputs("<AppendedData encoding=\"raw\">\n_", f);
		fwrite(s->app, 1, s->app_len, f);
		fputs("\n</AppendedData>\n", f);
	}
	fputs("</VTKFile>\n", f);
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
		return ctx->host->error(ctx, VM_EPLUGIN, "%ld frames in the checkpoint, with times for %zu", n,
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
	.flags = VM_PLUGIN_CONTINUES, /* its state is its files' bookkeeping */
	.name = "vtk",
	.doc = "ParaView snapshots: vtk/frame_*.vtp and the time series tissue.pvd",
	.params = params,
	.nparams = VM_NPARAMS(params),
	.config_size = sizeof(cfg),
	.init = init,
	.finalize = finalize,
	.sample = sample,
	.save = save,
	.load = load,
};

VM_PLUGIN_EXPORT(desc)
