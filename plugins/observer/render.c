/* render: PNG pictures of the tissue with cairo, frames/frame_NNNNNN.png
 *
 * Cells are filled by colour_by (v_x by default: blue negative, red positive, white 0;
 * or v_y, speed, type, area, perimeter, Q = |Q|) with a colour bar, red director bars
 * along each cell's long axis with length director_scale * |Q| (|Q| = sqrt(Qxx^2+Qxy^2),
 * the director at angle 1/2 atan2(Qxy, Qxx)), wall cells shaded grey with a heavy
 * outline, axes in cell lengths (sqrt A0), and a title naming the scene and the time. The
 * colour bar names the field and its unit (velocities in sqrt A0 per unit time) and tells
 * the range. The range is fitted to the run's first frame and kept for every later one
 * (`scale: run`, the default: the frames of a movie compare; a value beyond it takes the
 * colour of its end), or fitted to each frame (`scale: frame`), or vmin..vmax when given.
 * A fit is symmetric about 0 at the `percentile`th percentile of |value| for velocities,
 * the (100 - p)th to pth percentiles otherwise (a few extreme cells do not wash the
 * others out).
 * The last sample of a run is also written as snapshot_final.png. Cells crossing a
 * periodic edge are drawn on both sides. Make a movie with `vmflow movie DIR`. */
#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "png_rgb.h"
#include "vmflow/output.h"
#include "vmflow/plugin.h"

/* colour_by's values, in the order of enum field (the index the core delivers) */
static const char *const colour_fields[] = {"vx", "vy", "speed", "type", "area", "perimeter",
					    "Q", NULL};
enum field { F_VX, F_VY, F_SPEED, F_TYPE, F_AREA, F_PERIMETER, F_Q };
/* the units of the colour bar: lengths in sqrt A0, time in the model's unit t */
static const char *const field_units[] = {
	[F_VX] = " [\xe2\x88\x9a" "A0/t]", [F_VY] = " [\xe2\x88\x9a" "A0/t]",
	[F_SPEED] = " [\xe2\x88\x9a" "A0/t]", [F_TYPE] = "", [F_AREA] = " [A0]",
	[F_PERIMETER] = " [\xe2\x88\x9a" "A0]", [F_Q] = ""};

static const char *const scales[] = {"run", "frame", NULL};
enum scale { SCALE_RUN, SCALE_FRAME };

typedef struct cfg {
	char title[VM_STRING_MAX];
	int colour_by, scale; /* enum field, enum scale */
	double vmin, vmax, director_scale, percentile;
	long width;
	int directors;
} cfg;

static const vm_param params[] = {
	VM_ROW_CHOICE(cfg, colour_by, "vx", colour_fields, "what colours the cells"),
	VM_ROW_OPTIONAL(DOUBLE, cfg, vmin, -1e12, 1e12,
			"bottom of the colour scale (default: fitted, see scale)"),
	VM_ROW_OPTIONAL(DOUBLE, cfg, vmax, -1e12, 1e12,
			"top of the colour scale (default: fitted, see scale)"),
	VM_ROW_CHOICE(cfg, scale, "run", scales,
		      "run: the colour range fitted to the first frame, kept for the whole run (a "
		      "movie's colours compare); frame: fitted to each frame"),
	VM_ROW_DOUBLE(cfg, percentile, "98", 50, 100,
		      "a fitted range covers this percentile of the frame's cells (100: all of "
		      "them)"),
	VM_ROW_OPTIONAL(STRING, cfg, title, 0, 0,
			"the scene's name in each frame (default: the output folder's name)"),
	VM_ROW_INT(cfg, width, "1400", 100, 20000, "image width in pixels"),
	VM_ROW_BOOL(cfg, directors, "true", "draw the cell directors"),
	VM_ROW_DOUBLE(cfg, director_scale, "3", 0, 1e6,
		      "director length per unit |Q|, in lengths of the model"),
};

typedef struct st {
	cfg c;
	char title[VM_STRING_MAX];
	long frame;
	int have_range;
	double lo, hi;
	double *rel;
	int relcap;
	char *png;     /* the last frame's PNG bytes, for snapshot_final.png */
	size_t png_len;
} st;

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	s->c = *(const cfg *)c;
	*out = s;
	if (!isnan(s->c.vmin) && !isnan(s->c.vmax)) {
		if (!(s->c.vmax > s->c.vmin))
			return ctx->host->error(ctx, VM_EPLUGIN, "vmax (%g) must exceed vmin (%g)", s->c.vmax,
						s->c.vmin);
		s->lo = s->c.vmin;
		s->hi = s->c.vmax;
		s->have_range = 1;
	}
	if (!ctx->outdir)
		return VM_OK;
	const char *name = s->c.title;
	if (!name[0]) { /* the output folder's name: what the user called the scene */
		const char *e = ctx->outdir + strlen(ctx->outdir);
		while (e > ctx->outdir && e[-1] == '/')
			e--;
		const char *b = e;
		while (b > ctx->outdir && b[-1] != '/')
			b--;
		snprintf(s->title, sizeof s->title, "%.*s", (int)(e - b), b);
	} else {
		snprintf(s->title, sizeof s->title, "%s", name);
	}
	return vm_output_dir(ctx, "frames");
}

static void finalize(void *s_)
{
	st *s = s_;
	if (s) {
		free(s->rel);
		free(s->png);
	}
	free(s);
}

static int diverging(int f)
{
	return f == F_VX || f == F_VY;
}

static double field(const st *s, const vm_mesh *m, int c, const vm_cell_geom *g)
{
	double v[2];
	switch ((enum field)s->c.colour_by) {
	case F_TYPE: return m->cell_type[c];
	case F_AREA: return g->area;
	case F_PERIMETER: return g->perim;
	case F_Q: return hypot(g->q[0], g->q[1]);
	case F_VX: case F_VY: case F_SPEED: break;
	}
	vm_cell_velocity(m, c, v);
	return s->c.colour_by == F_VX ? v[0] : s->c.colour_by == F_VY ? v[1] : hypot(v[0], v[1]);
}

/* u in [0, 1] -> colour: blue-white-red for velocities, a viridis-like ramp otherwise */
static void colour(const st *s, double u, double rgb[3])
{
	u = u < 0 ? 0 : u > 1 ? 1 : u;
	if (s->c.colour_by == F_TYPE) {
		static const double pal[8][3] = {{0.75, 0.75, 0.78}, {0.95, 0.55, 0.2},
						 {0.3, 0.6, 0.9},    {0.5, 0.8, 0.4},
						 {0.8, 0.4, 0.7},    {0.9, 0.85, 0.3},
						 {0.4, 0.8, 0.8},    {0.6, 0.5, 0.4}};
		int k = (int)nearbyint(u * (s->hi - s->lo) + s->lo);
		k = k < 0 ? 0 : k > 7 ? 7 : k;
		memcpy(rgb, pal[k], sizeof pal[k]);
		return;
	}
	if (diverging(s->c.colour_by)) {
		static const double lo[3] = {0.23, 0.30, 0.75}, mid[3] = {0.97, 0.97, 0.97},
				    hi[3] = {0.71, 0.02, 0.15};
		const double *a = u < 0.5 ? lo : mid, *b = u < 0.5 ? mid : hi;
		double w = u < 0.5 ? 2 * u : 2 * u - 1;
		for (int k = 0; k < 3; k++)
			rgb[k] = a[k] + w * (b[k] - a[k]);
		return;
	}
	static const double ramp[5][3] = {{0.27, 0.00, 0.33}, {0.23, 0.32, 0.55},
					  {0.13, 0.57, 0.55}, {0.37, 0.79, 0.38},
					  {0.99, 0.91, 0.14}};
	double x = u * 4;
	int k = (int)x;
	if (k > 3)
		k = 3;
	double w = x - k;
	for (int j = 0; j < 3; j++)
		rgb[j] = ramp[k][j] + w * (ramp[k + 1][j] - ramp[k][j]);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* The q-quantile (0..1) of n sorted values, interpolated. */
static double quantile(const double *v, int n, double q)
{
	double k = q * (n - 1);
	int i = (int)floor(k);
	return i + 1 < n ? v[i] + (k - i) * (v[i + 1] - v[i]) : v[n - 1];
}

/* The colour range of this frame (vmin / vmax, when given, override either end). */
static void fit_range(st *s, const double *val, int n)
{
	double lo = 0, hi = 1, p = s->c.percentile / 100;
	double *v = malloc((size_t)(n ? n : 1) * sizeof(double));
	int k = 0;
	for (int c = 0; v && c < n; c++)
		if (isfinite(val[c]))
			v[k++] = diverging(s->c.colour_by) ? fabs(val[c]) : val[c];
	if (s->c.colour_by == F_TYPE) {
		lo = 0;
		hi = 7;
	} else if (k > 0) {
		qsort(v, k, sizeof(double), cmp_double);
		if (diverging(s->c.colour_by)) {
			hi = quantile(v, k, p);
			hi = hi > 0 ? hi : v[k - 1] > 0 ? v[k - 1] : 1e-3;
			lo = -hi;
		} else {
			lo = quantile(v, k, 1 - p);
			hi = quantile(v, k, p);
		}
	}
	free(v);
	s->lo = isnan(s->c.vmin) ? lo : s->c.vmin;
	s->hi = isnan(s->c.vmax) ? hi : s->c.vmax;
	if (!(s->hi > s->lo)) { /* a uniform field, or one end fixed past the other */
		double mid = isnan(s->c.vmin) ? s->hi : s->lo, w = fmax(fabs(mid), 1) * 1e-3;
		s->lo = isnan(s->c.vmin) ? mid - 2 * w : mid;
		s->hi = isnan(s->c.vmin) ? mid : mid + 2 * w;
	}
}

/* A tick spacing of 1, 2 or 5 times a power of ten giving about n ticks over len. */
static double tick_step(double len, int n)
{
	double raw = len / n, p = pow(10, floor(log10(raw))), r = raw / p;
	return (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10) * p;
}

/* Ticks and labels along the bottom and left edges, in cell lengths (sqrt A0). */
static void axes(cairo_t *cr, const vm_mesh *m, double x0, double y0, double H, double sc)
{
	char txt[64];
	cairo_set_source_rgb(cr, 0, 0, 0);
	cairo_set_line_width(cr, 1);
	cairo_rectangle(cr, x0, y0, m->box.lx * sc, H);
	cairo_stroke(cr);
	cairo_set_font_size(cr, 12);
	double dx = tick_step(m->box.lx, 8), dy = tick_step(m->box.ly, 4);
	for (double x = 0; x <= m->box.lx + 1e-9; x += dx) {
		cairo_move_to(cr, x0 + x * sc, y0 + H);
		cairo_line_to(cr, x0 + x * sc, y0 + H + 5);
		cairo_stroke(cr);
		snprintf(txt, sizeof txt, "%g", x);
		cairo_text_extents_t e;
		cairo_text_extents(cr, txt, &e);
		cairo_move_to(cr, x0 + x * sc - 0.5 * e.width, y0 + H + 18);
		cairo_show_text(cr, txt);
	}
	for (double y = 0; y <= m->box.ly + 1e-9; y += dy) {
		cairo_move_to(cr, x0 - 5, y0 + H - y * sc);
		cairo_line_to(cr, x0, y0 + H - y * sc);
		cairo_stroke(cr);
		snprintf(txt, sizeof txt, "%g", y);
		cairo_text_extents_t e;
		cairo_text_extents(cr, txt, &e);
		cairo_move_to(cr, x0 - 8 - e.width, y0 + H - y * sc + 4);
		cairo_show_text(cr, txt);
	}
	cairo_move_to(cr, x0 + 0.5 * m->box.lx * sc - 90, y0 + H + 36);
	cairo_show_text(cr, "x, y in cell lengths (sqrt A0)");
}

/* The picture of the mesh now, as PNG bytes in s->png (replacing the last one). */
static int draw(st *s, vm_ctx *ctx)
{
	const vm_mesh *m = ctx->mesh;
	if (s->relcap < m->cstride) {
		free(s->rel);
		s->relcap = m->cstride;
		s->rel = malloc(2 * (size_t)s->relcap * sizeof(double));
		if (!s->rel)
			return VM_ENOMEM;
	}
	vm_cell_geom *g = malloc((size_t)m->nc * sizeof(vm_cell_geom));
	double *val = malloc((size_t)m->nc * sizeof(double));
	if (!g || !val) {
		free(g);
		free(val);
		return VM_ENOMEM;
	}
	for (int c = 0; c < m->nc; c++) {
		vm_cell_geometry(m, m->x, c, 1, &g[c]);
		val[c] = field(s, m, c, &g[c]);
	}
	if (!s->have_range) {
		fit_range(s, val, m->nc);
		s->have_range = s->c.scale == SCALE_RUN; /* kept from the first frame on */
	}
	double W = (double)s->c.width, left = 46, sc = (W - left - 130) / m->box.lx;
	double top = 46, bottom = 46, H = m->box.ly * sc;
	int iw = (int)W, ih = (int)(H + top + bottom);
	cairo_surface_t *surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, iw, ih);
	cairo_t *cr = cairo_create(surf);
	cairo_set_source_rgb(cr, 1, 1, 1);
	cairo_paint(cr);
	double x0 = left, y0 = top;
	cairo_save(cr);
	cairo_rectangle(cr, x0, y0, m->box.lx * sc, H);
	cairo_clip(cr);
	/* model (x, y) -> pixel (x0 + x sc, y0 + H - y sc) */
	for (int pass = 0; pass < 2; pass++)
		for (int c = 0; c < m->nc; c++) {
			int n = vm_cell_polygon(m, m->x, c, s->rel);
			double minx = 1e300, maxx = -1e300, miny = 1e300, maxy = -1e300;
			for (int k = 0; k < n; k++) {
				double px = s->rel[2 * k], py = s->rel[2 * k + 1];
				minx = fmin(minx, px);
				maxx = fmax(maxx, px);
				miny = fmin(miny, py);
				maxy = fmax(maxy, py);
			}
			for (int ix = -1; ix <= 1; ix++)
				for (int iy = -1; iy <= 1; iy++) {
					double sx = ix * m->box.lx, sy = iy * m->box.ly;
					if ((ix && !m->box.periodic_x) || (iy && !m->box.periodic_y))
						continue;
					if (maxx + sx < 0 || minx + sx > m->box.lx || maxy + sy < 0 ||
					    miny + sy > m->box.ly)
						continue;
					for (int k = 0; k < n; k++) {
						double px = x0 + (s->rel[2 * k] + sx) * sc;
						double py = y0 + H - (s->rel[2 * k + 1] + sy) * sc;
						if (k == 0)
							cairo_move_to(cr, px, py);
						else
							cairo_line_to(cr, px, py);
					}
					cairo_close_path(cr);
					if (pass == 0) {
						double rgb[3];
						colour(s, (val[c] - s->lo) / (s->hi - s->lo), rgb);
						cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
						cairo_fill_preserve(cr);
						if (m->cell_wall[c]) {
							cairo_set_source_rgba(cr, 0.2, 0.2, 0.2, 0.35);
							cairo_fill_preserve(cr);
						}
						cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
						cairo_set_line_width(cr, m->cell_wall[c] ? 1.6 : 0.6);
						cairo_stroke(cr);
					} else {
						cairo_new_path(cr);
						if (!s->c.directors)
							continue;
						double q = hypot(g[c].q[0], g[c].q[1]);
						double th = 0.5 * atan2(g[c].q[1], g[c].q[0]);
						double L = 0.5 * s->c.director_scale * q * sc;
						double px = x0 + (g[c].centre[0] + sx) * sc;
						double py = y0 + H - (g[c].centre[1] + sy) * sc;
						cairo_move_to(cr, px - L * cos(th), py + L * sin(th));
						cairo_line_to(cr, px + L * cos(th), py - L * sin(th));
						cairo_set_source_rgb(cr, 0.85, 0.05, 0.05);
						cairo_set_line_width(cr, 2.0);
						cairo_stroke(cr);
					}
				}
		}
	cairo_restore(cr);
	/* walls */
	if (!m->box.periodic_y) {
		cairo_set_source_rgb(cr, 0, 0, 0);
		cairo_set_line_width(cr, 3);
		cairo_move_to(cr, x0, y0);
		cairo_line_to(cr, x0 + m->box.lx * sc, y0);
		cairo_move_to(cr, x0, y0 + H);
		cairo_line_to(cr, x0 + m->box.lx * sc, y0 + H);
		cairo_stroke(cr);
	}
	/* time and colour bar */
	char txt[128];
	cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
	cairo_set_font_size(cr, 20);
	cairo_set_source_rgb(cr, 0, 0, 0);
	snprintf(txt, sizeof txt, "%s   t = %.6g   %s", s->title, ctx->t,
		 ctx->stage_name ? ctx->stage_name : "");
	cairo_move_to(cr, x0, 30);
	cairo_show_text(cr, txt);
	axes(cr, m, x0, y0, H, sc);
	double bx = x0 + m->box.lx * sc + 25, bw = 22, by = y0, bh = H;
	for (int k = 0; k < 100; k++) {
		double rgb[3];
		colour(s, (k + 0.5) / 100, rgb);
		cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
		cairo_rectangle(cr, bx, by + bh * (1 - (k + 1) / 100.0), bw, bh / 100.0 + 0.5);
		cairo_fill(cr);
	}
	cairo_set_source_rgb(cr, 0, 0, 0);
	cairo_set_line_width(cr, 1);
	cairo_rectangle(cr, bx, by, bw, bh);
	cairo_stroke(cr);
	cairo_set_font_size(cr, 13);
	for (int k = 0; k < 3; k++) {
		double v = s->lo + 0.5 * k * (s->hi - s->lo);
		snprintf(txt, sizeof txt, "%.3g", fabs(v) < 1e-12 * (s->hi - s->lo) ? 0 : v);
		cairo_move_to(cr, bx + bw + 4, by + bh * (1 - 0.5 * k) + 4);
		cairo_show_text(cr, txt);
	}
	cairo_move_to(cr, bx - 2, y0 - 8);
	snprintf(txt, sizeof txt, "%s%s", colour_fields[s->c.colour_by],
		 field_units[s->c.colour_by]);
	cairo_show_text(cr, txt);
	cairo_destroy(cr);
	free(s->png);
	s->png = NULL;
	s->png_len = 0;
	FILE *mem = open_memstream(&s->png, &s->png_len);
	cairo_surface_flush(surf);
	cairo_status_t stt = cairo_surface_status(surf);
	if (stt == CAIRO_STATUS_SUCCESS &&
	    (!mem || !vm_png_rgb(mem, cairo_image_surface_get_data(surf), iw, ih,
				 cairo_image_surface_get_stride(surf))))
		stt = CAIRO_STATUS_NO_MEMORY;
	cairo_surface_destroy(surf);
	free(g);
	free(val);
	if (mem && fclose(mem))
		stt = CAIRO_STATUS_NO_MEMORY;
	if (stt == CAIRO_STATUS_SUCCESS)
		return VM_OK;
	free(s->png);
	s->png = NULL;
	s->png_len = 0;
	return ctx->host->error(ctx, VM_EIO, "cannot draw the frame: %s", cairo_status_to_string(stt));
}

/* The last picture drawn into a file of the run folder. */
static int write_png(const st *s, vm_ctx *ctx, const char *name)
{
	FILE *f = vm_output_create(ctx, name);
	if (!f)
		return VM_EIO;
	if (fwrite(s->png, 1, s->png_len, f) != s->png_len) {
		vm_output_discard(ctx, f);
		return ctx->host->error(ctx, VM_EIO, "cannot write %s/%s", ctx->outdir, name);
	}
	return vm_output_commit(ctx, f) ? VM_EIO : VM_OK;
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	char name[64];
	snprintf(name, sizeof name, "frames/frame_%06ld.png", s->frame);
	int rc = draw(s, ctx);
	if (!rc)
		rc = write_png(s, ctx, name);
	if (!rc)
		s->frame++;
	return rc;
}

/* The run's last picture under a name that does not change: snapshot_final.png, the
 * last frame (the end of a run is sampled, or was on the grid already); a run resumed
 * only to be wrapped up draws its final state anew. Only at the run's end (smp->final):
 * an instance finished at a stage boundary hands its frames over and draws nothing. */
static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	if (!ctx->outdir || s->frame == 0 || !smp->final)
		return VM_OK;
	int rc = s->png ? VM_OK : draw(s, ctx);
	return rc ? rc : write_png(s, ctx, "snapshot_final.png");
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_put(f, &s->frame, sizeof s->frame, 1) ||
	       vm_put(f, &s->have_range, sizeof s->have_range, 1) ||
	       vm_put(f, &s->lo, sizeof s->lo, 1) || vm_put(f, &s->hi, sizeof s->hi, 1);
}

static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	(void)ctx;
	st *s = s_;
	return vm_get(f, &s->frame, sizeof s->frame, 1) ||
	       vm_get(f, &s->have_range, sizeof s->have_range, 1) ||
	       vm_get(f, &s->lo, sizeof s->lo, 1) || vm_get(f, &s->hi, sizeof s->hi, 1);
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.flags = VM_PLUGIN_CONTINUES, /* its state is its files' bookkeeping */
	.name = "render",
	.doc = "PNG frames of the tissue: cells coloured by v_x (or another field), directors",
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
