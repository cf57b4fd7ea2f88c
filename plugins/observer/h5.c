/* h5: the whole run in one HDF5 file (tissue.h5), chunked and compressed, for Python
 * (h5py), ParaView-free analysis and archiving. One frame per sample:
 *
 *   time [F], step [F]                      model time and step of each frame
 *   positions, velocities, forces [F][nv][2] vertex positions (wrapped into the box),
 *                                           velocities and forces of the last evaluation
 *   images [F][nv][2]                       periodic images crossed (unwrapped = x + image L)
 *   cell_centres [F][nc][2]                 cell centres (mean of the vertices), unwrapped
 *   cell_types [F][nc]
 *   polarity [F][nc]                        each cell's polarity angle in radians
 *                                           (self_propulsion), when every cell has one at
 *                                           the start (the rule of the JSON state's
 *                                           "polarity"); absent otherwise
 *   cell_offsets [F][nc + 1], frame_start [F], cell_vertices [...]
 *                                           the topology of every frame (T1s change it):
 *                                           frame f's cell c is cell_vertices[frame_start[f]
 *                                           + cell_offsets[f][c] ..  + cell_offsets[f][c+1]),
 *                                           counter-clockwise
 *   fixed [nv]                              1 = wall vertex (never moves)
 *   attributes of /: vmflow_h5 (layout version 1), pipeline (pipeline.resolved.yaml),
 *                    box [lx, ly], periodic [x, y], vertices, cells
 *
 * Every dataset but fixed grows by one frame per sample; chunks hold about 64 kB (one
 * frame of a large tissue, several of a small one), shuffled and deflated.
 *
 * Safe under kill -9 (HDF5 rewrites its metadata and partly filled chunks in place, so a
 * file killed mid-write can lose frames written long before): HDF5 works on a hidden
 * copy, .FILE.tmp, and FILE itself is only ever replaced whole, at every checkpoint and
 * at the end, by a flushed, fsynced copy renamed over it. FILE therefore always holds
 * the frames of a checkpoint (or of the end), complete. The checkpoint records the frame
 * count, the list length and a hash of every dataset's frames; a resumed run copies FILE
 * back into the working copy, checks that it holds those frames with those hashes
 * (refusing a file cut short, zeroed or changed since), and cuts the datasets back to
 * them, so its datasets equal an uninterrupted run's. A reader holding FILE open never
 * blocks the run (it keeps the copy it opened). Layout: docs/state-format.md. The only
 * plugin that links libhdf5. */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <unistd.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmflow/hash.h"
#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	char file[VM_STRING_MAX];
	long compression;
	int forces;
} cfg;

static const vm_param params[] = {
	VM_ROW_STRING(cfg, file, "tissue.h5",
		      "file name in the output directory, ending in .h5 or .hdf5"),
	VM_ROW_INT(cfg, compression, "4", 0, 9,
		   "deflate level (0 = none; 4 is nearly as small as 9 and much faster)"),
	VM_ROW_BOOL(cfg, forces, "true",
		    "store the forces too (the velocities are always stored)"),
};

/* the datasets that grow by a frame, in the order of the table below */
enum { D_TIME, D_STEP, D_POS, D_VEL, D_FORCE, D_IMAGE, D_CENTRE, D_TYPE, D_OFFS, D_START, D_POL,
       ND };

typedef struct st {
	cfg c;
	hid_t file, ds[ND], verts; /* verts: cell_vertices, grows by a frame's list */
	long nframes, nverts;      /* written so far (at the last checkpoint after load) */
	int nv, nc;
	int pol;                   /* the cells have polarity angles: dataset polarity */
	double *buf;               /* [2 max(nv, nc)] scratch */
	int *ibuf;                 /* [2 nv + nc + 1] scratch */
	int *vbuf;                 /* [vcap] one frame's vertex list */
	long vcap;
	vm_ctx *ctx;               /* the run's, for finalize */
	FILE *work;                /* the working copy HDF5 has open (.FILE.tmp, never committed) */
	char wname[VM_STRING_MAX + 2]; /* its name before ".tmp": "." FILE */
	int broken;                /* a write to the working copy failed: never published */
	int dirty;                 /* the working copy changed since FILE was replaced */
	uint64_t sum[ND + 1];      /* FNV-1a of each dataset's frames so far; [ND]: cell_vertices */
} st;

#define H5_SUM_MAGIC 0x3253484356464d56ull /* "VMFVCHS2": the checkpoint record holds hashes */
/* "VMFVCHS1": the record before dataset polarity (refused with that reason) */
#define H5_SUM_MAGIC1 0x3153484356464d56ull

static const struct {
	const char *name;
	int per; /* 0 scalar per frame, 1 per vertex, 2 per cell, 3 per cell + 1 */
	int comp; /* components of each entry (1 or 2) */
	int isint; /* 0 double, 1 int32, 2 int64 */
} tab[ND] = {
	[D_TIME] = {"time", 0, 1, 0},         [D_STEP] = {"step", 0, 1, 2},
	[D_POS] = {"positions", 1, 2, 0},     [D_VEL] = {"velocities", 1, 2, 0},
	[D_FORCE] = {"forces", 1, 2, 0},      [D_IMAGE] = {"images", 1, 2, 1},
	[D_CENTRE] = {"cell_centres", 2, 2, 0}, [D_TYPE] = {"cell_types", 2, 1, 1},
	[D_OFFS] = {"cell_offsets", 3, 1, 1}, [D_START] = {"frame_start", 0, 1, 2},
	[D_POL] = {"polarity", 2, 1, 0},
};

/* the datasets a run may lack: forces on request, polarity without polarity angles */
static int absent(const st *s, int d)
{
	return (d == D_FORCE && !s->c.forces) || (d == D_POL && !s->pol);
}

static size_t size_of(int isint)
{
	return isint == 1 ? 4 : 8;
}

static hid_t type_of(int isint)
{
	return isint == 0 ? H5T_NATIVE_DOUBLE : isint == 1 ? H5T_NATIVE_INT32 : H5T_NATIVE_INT64;
}

static hid_t file_type_of(int isint)
{
	return isint == 0 ? H5T_IEEE_F64LE : isint == 1 ? H5T_STD_I32LE : H5T_STD_I64LE;
}

/* rank and the dimensions of one frame's row (dims[0] is the frame count) */
static int row_dims(const st *s, int d, hsize_t dims[3])
{
	long n = tab[d].per == 1 ? s->nv : tab[d].per == 2 ? s->nc : tab[d].per == 3 ? s->nc + 1 : 1;
	dims[0] = 1;
	dims[1] = dims[2] = 0;
	if (tab[d].per == 0)
		return 1;
	dims[1] = (hsize_t)n;
	dims[2] = 2;
	return tab[d].comp == 2 ? 3 : 2;
}

/* bytes of one frame's row of dataset d in memory */
static size_t row_bytes(const st *s, int d)
{
	hsize_t row[3];
	int rank = row_dims(s, d, row);
	size_t n = size_of(tab[d].isint);
	for (int k = 1; k < rank; k++)
		n *= (size_t)row[k];
	return n;
}

static hid_t make_dataset(st *s, const char *name, int rank, const hsize_t *chunk, hid_t ftype)
{
	hsize_t dims[3] = {0, chunk[1], chunk[2]}, maxd[3] = {H5S_UNLIMITED, chunk[1], chunk[2]};
	hid_t sp = H5Screate_simple(rank, dims, maxd), pl = H5Pcreate(H5P_DATASET_CREATE);
	H5Pset_chunk(pl, rank, chunk);
	if (s->c.compression > 0) {
		H5Pset_shuffle(pl);
		H5Pset_deflate(pl, (unsigned)s->c.compression);
	}
	hid_t ds = H5Dcreate2(s->file, name, ftype, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
	H5Pclose(pl);
	H5Sclose(sp);
	return ds;
}

static int put_attr(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t n,
		    const void *val)
{
	hid_t sp = H5Screate_simple(1, &n, NULL);
	hid_t a = H5Acreate2(obj, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
	herr_t e = a < 0 ? -1 : H5Awrite(a, mtype, val);
	if (a >= 0)
		H5Aclose(a);
	H5Sclose(sp);
	return e < 0 ? -1 : 0;
}

/* the resolved pipeline the core wrote before the plugins started, as one string */
static int put_pipeline(st *s, vm_ctx *ctx)
{
	char *text = NULL;
	size_t len = 0;
	int rc = vm_output_read(ctx, "pipeline.resolved.yaml", &text, &len);
	if (rc) /* said; unreadable is not a disk full (vmflow/error.h) */
		return rc;
	hid_t ty = H5Tcopy(H5T_C_S1);
	H5Tset_size(ty, len + 1);
	H5Tset_cset(ty, H5T_CSET_UTF8);
	hid_t sp = H5Screate(H5S_SCALAR);
	hid_t a = H5Acreate2(s->file, "pipeline", ty, sp, H5P_DEFAULT, H5P_DEFAULT);
	herr_t e = a < 0 ? -1 : H5Awrite(a, ty, text);
	if (a >= 0)
		H5Aclose(a);
	H5Sclose(sp);
	H5Tclose(ty);
	free(text);
	return e < 0 ? ctx->host->error(ctx, VM_EIO, "cannot write the pipeline attribute") : VM_OK;
}

/* A new file: the growing datasets, the static ones and the attributes. */
static int create_layout(st *s, vm_ctx *ctx)
{
	const vm_mesh *m = ctx->mesh;
	for (int d = 0; d < ND; d++) {
		hsize_t chunk[3];
		int rank = row_dims(s, d, chunk);
		/* about 64 kB to a chunk: several frames of a small tissue, one of a big one */
		size_t bytes = (size_t)chunk[1 < rank ? 1 : 0] * (rank == 3 ? 2 : 1) * 8;
		chunk[0] = tab[d].per == 0 ? 1024 : bytes >= 65536 ? 1 : 65536 / bytes;
		if (absent(s, d)) {
			s->ds[d] = -1;
			continue;
		}
		s->ds[d] = make_dataset(s, tab[d].name, rank, chunk, file_type_of(tab[d].isint));
		if (s->ds[d] < 0)
			return ctx->host->error(ctx, VM_EIO, "cannot create dataset %s", tab[d].name);
	}
	long nlist = 0;
	for (int c = 0; c < m->nc; c++)
		nlist += m->cell_nv[c];
	hsize_t vchunk[3] = {(hsize_t)(nlist > 1024 ? nlist : 1024), 0, 0};
	s->verts = make_dataset(s, "cell_vertices", 1, vchunk, H5T_STD_I32LE);
	if (s->verts < 0)
		return ctx->host->error(ctx, VM_EIO, "cannot create dataset cell_vertices");
	hsize_t nv = (hsize_t)m->nv;
	hid_t sp = H5Screate_simple(1, &nv, NULL);
	hid_t fx = H5Dcreate2(s->file, "fixed", H5T_STD_U8LE, sp, H5P_DEFAULT, H5P_DEFAULT,
			      H5P_DEFAULT);
	herr_t e = fx < 0 ? -1 : H5Dwrite(fx, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, m->fixed);
	if (fx >= 0)
		H5Dclose(fx);
	H5Sclose(sp);
	int version = 1, per[2] = {m->box.periodic_x, m->box.periodic_y}, cnt[2] = {m->nv, m->nc};
	double box[2] = {m->box.lx, m->box.ly};
	if (e < 0 || put_attr(s->file, "vmflow_h5", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &version) ||
	    put_attr(s->file, "box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, box) ||
	    put_attr(s->file, "periodic", H5T_STD_I32LE, H5T_NATIVE_INT, 2, per) ||
	    put_attr(s->file, "vertices", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &cnt[0]) ||
	    put_attr(s->file, "cells", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &cnt[1]))
		return ctx->host->error(ctx, VM_EIO, "cannot write the static datasets of %s", s->c.file);
	return put_pipeline(s, ctx);
}

/* Read back the first n rows of dataset ds (of the given rank and row, in memory type
 * mtype, rowbytes a row) and chain their hash onto *h: 0; 1 if ds holds fewer than n rows
 * or rows of another shape; -1 if they cannot be read (damaged). n = -1: every row, and
 * *n_out = how many. */
static int hash_rows(hid_t ds, int rank, const hsize_t *row, hid_t mtype, size_t rowbytes,
		     long n, long *n_out, uint64_t *h)
{
	hsize_t dims[3] = {0, 0, 0};
	hid_t fs = H5Dget_space(ds);
	if (fs < 0)
		return -1;
	int bad = H5Sget_simple_extent_ndims(fs) != rank ||
		  H5Sget_simple_extent_dims(fs, dims, NULL) < 0;
	for (int k = 1; !bad && k < rank; k++)
		bad = dims[k] != row[k];
	if (n < 0)
		n = (long)dims[0];
	if (n_out)
		*n_out = n;
	if (bad || dims[0] < (hsize_t)n) {
		H5Sclose(fs);
		return 1;
	}
	/* blocks of about 4 MB */
	hsize_t blk = rowbytes >= (1u << 22) ? 1 : (1u << 22) / rowbytes;
	if (blk > (hsize_t)n)
		blk = n ? (hsize_t)n : 1;
	void *buf = malloc(blk * rowbytes);
	int rc = buf ? 0 : -1;
	for (hsize_t at = 0; !rc && at < (hsize_t)n; at += blk) {
		hsize_t k = (hsize_t)n - at < blk ? (hsize_t)n - at : blk;
		hsize_t start[3] = {at, 0, 0}, count[3] = {k, row[1], row[2]};
		hid_t ms = H5Screate_simple(rank, count, NULL);
		if (H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
		    H5Dread(ds, mtype, ms, fs, H5P_DEFAULT, buf) < 0)
			rc = -1;
		H5Sclose(ms);
		if (!rc)
			*h = vm_hash64(buf, k * rowbytes, *h);
	}
	free(buf);
	H5Sclose(fs);
	return rc;
}

/* The hashes of the first nframes frames (and nverts list entries) of the open file into
 * sum; nframes = -1: of all it holds (then nframes, nverts are set from the file). 0, or
 * nonzero after saying why. */
static int rehash(st *s, vm_ctx *ctx, long *nframes, long *nverts, uint64_t *sum)
{
	const char *dir = ctx->outdir;
	long n = -1;
	for (int d = 0; d <= ND; d++) {
		sum[d] = VM_HASH64_INIT;
		if (d < ND && s->ds[d] < 0)
			continue;
		hsize_t row[3] = {1, 0, 0};
		int rank = d < ND ? row_dims(s, d, row) : 1;
		long want = d < ND ? *nframes : *nverts, got = 0;
		int rc = d < ND ? hash_rows(s->ds[d], rank, row, type_of(tab[d].isint),
					      row_bytes(s, d), want, &got, &sum[d])
				: hash_rows(s->verts, 1, row, H5T_NATIVE_INT, sizeof(int), want,
					    &got, &sum[d]);
		const char *name = d < ND ? tab[d].name : "cell_vertices";
		if (rc < 0)
			return ctx->host->error(ctx, VM_ESTATE, "%s/%s: dataset %s cannot be read back "
						"(the file was damaged since the checkpoint); restore "
						"it, or start the run anew (--overwrite)", dir,
						s->c.file, name);
		if (rc > 0 && want < 0)
			return ctx->host->error(ctx, VM_ESTATE, "%s/%s: dataset %s has rows of another "
						"shape than this run's tissue (%d vertices, %d cells): "
						"not this run's file; restore it, or start the run anew "
						"(--overwrite)", dir, s->c.file, name, s->nv, s->nc);
		if (rc > 0)
			return ctx->host->error(ctx, VM_ESTATE, "%s/%s: dataset %s holds fewer entries "
						"than the checkpoint's %ld (the file was cut short or "
						"replaced since); restore it, or start the run anew "
						"(--overwrite)", dir, s->c.file, name, want);
		/* every per-frame dataset holds as many frames as the first */
		if (d < ND && *nframes < 0) {
			if (n >= 0 && got != n)
				return ctx->host->error(ctx, VM_ESTATE, "%s/%s: dataset %s holds %ld "
							"frames, dataset time %ld: not a file vmflow "
							"wrote whole",
							dir, s->c.file, name, got, n);
			n = got;
		}
		if (d == ND && *nverts < 0)
			*nverts = got;
	}
	if (*nframes < 0)
		*nframes = n;
	return VM_OK;
}

/* A resumed run: the datasets of the copy of the existing file; nframes, nverts and the
 * hashes are those of all it holds until load() cuts it back to the checkpoint's. */
static int open_layout(st *s, vm_ctx *ctx)
{
	for (int d = 0; d < ND; d++) {
		s->ds[d] = -1;
		if (absent(s, d))
			continue;
		s->ds[d] = H5Dopen2(s->file, tab[d].name, H5P_DEFAULT);
		if (s->ds[d] < 0)
			return ctx->host->error(ctx, VM_EPLUGIN, "%s has no dataset %s: not this run's file?",
						s->c.file, tab[d].name);
	}
	s->verts = H5Dopen2(s->file, "cell_vertices", H5P_DEFAULT);
	if (s->verts < 0)
		return ctx->host->error(ctx, VM_EPLUGIN, "%s has no dataset cell_vertices", s->c.file);
	s->nframes = s->nverts = -1;
	return rehash(s, ctx, &s->nframes, &s->nverts, s->sum);
}

/* every byte of descriptor from (from its start) appended to descriptor to */
static int copy_fd(int from, int to)
{
	char buf[1 << 16];
	for (off_t at = 0;;) {
		ssize_t k = pread(from, buf, sizeof buf, at);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return k < 0 ? -1 : 0;
		for (ssize_t done = 0; done < k;) {
			ssize_t w = write(to, buf + done, (size_t)(k - done));
			if (w < 0 && errno == EINTR)
				continue;
			if (w <= 0) {
				if (!w)
					errno = ENOSPC;
				return -1;
			}
			done += w;
		}
		at += k;
	}
}

/* FILE replaced whole by the working copy as it is now (flushed; fsynced if durable,
 * the folder's fsync then comes with the checkpoint's): FILE never holds half a write. */
static int publish(st *s, vm_ctx *ctx, int durable)
{
	if (s->file < 0 || !s->dirty)
		return VM_OK;
	if (s->broken)
		return ctx->host->error(ctx, VM_EIO, "%s/%s: not updated after a failed write (it keeps "
					"the frames of the last checkpoint)", ctx->outdir, s->c.file);
	if (H5Fflush(s->file, H5F_SCOPE_GLOBAL) < 0 || fflush(s->work)) {
		s->broken = 1;
		return ctx->host->error(ctx, VM_EIO, "cannot write %s/%s (disk full?)", ctx->outdir,
					s->wname);
	}
	char path[64];
	snprintf(path, sizeof path, "/proc/self/fd/%d", fileno(s->work));
	int in = open(path, O_RDONLY | O_CLOEXEC);
	if (in < 0)
		return ctx->host->error(ctx, VM_EIO, "cannot read %s/%s.tmp back: %s", ctx->outdir,
					s->wname, strerror(errno));
	FILE *out = vm_output_create(ctx, s->c.file);
	if (!out) {
		close(in);
		return VM_EIO;
	}
	int bad = copy_fd(in, fileno(out)) || (durable && fsync(fileno(out)));
	int err = errno;
	close(in);
	if (bad) {
		vm_output_discard(ctx, out);
		return ctx->host->error(ctx, VM_EIO, "cannot write %s/%s: %s (disk full?); it keeps "
					"the frames of the last checkpoint", ctx->outdir, s->c.file,
					strerror(err));
	}
	if (vm_output_commit(ctx, out))
		return VM_EIO;
	s->dirty = 0;
	return VM_OK;
}

/* The one place the file is created or reopened: the working copy is made through the
 * run folder (without following links, listed among the run's files) and handed to HDF5
 * as /proc/self/fd/N; resuming, it starts as a copy of FILE. */
static int open_file(st *s, vm_ctx *ctx)
{
	snprintf(s->wname, sizeof s->wname, ".%s", s->c.file);
	int resuming = vm_output_resuming(ctx);
	FILE *in = resuming ? vm_output_open(ctx, s->c.file, NULL) : NULL;
	if (resuming && !in)
		return VM_EIO;
	s->work = vm_output_create(ctx, s->wname);
	if (!s->work) {
		if (in)
			fclose(in);
		return VM_EIO;
	}
	if (in) {
		int bad = copy_fd(fileno(in), fileno(s->work));
		int err = errno;
		fclose(in);
		if (bad)
			return ctx->host->error(ctx, VM_EIO, "cannot copy %s/%s to %s.tmp to resume: %s "
						"(disk full?)", ctx->outdir, s->c.file, s->wname,
						strerror(err));
	}
	char path[64];
	snprintf(path, sizeof path, "/proc/self/fd/%d", fileno(s->work));
	if (resuming) {
		s->file = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
		if (s->file < 0)
			return ctx->host->error(ctx, VM_ESTATE, "%s/%s is not a readable HDF5 file (cut "
						"short or damaged since the checkpoint); restore it, "
						"or start the run anew (--overwrite)", ctx->outdir,
						s->c.file);
		return open_layout(s, ctx);
	}
	s->file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
	if (s->file < 0)
		return ctx->host->error(ctx, VM_EIO, "cannot create %s/%s", ctx->outdir, s->wname);
	for (int d = 0; d <= ND; d++)
		s->sum[d] = VM_HASH64_INIT;
	int rc = create_layout(s, ctx);
	/* FILE exists from the start (an empty layout): a name taken is refused now */
	s->dirty = 1;
	return rc ? rc : publish(s, ctx, 1);
}

static int init(void **out, const void *c, vm_ctx *ctx)
{
	st *s = calloc(1, sizeof *s);
	if (!s)
		return VM_ENOMEM;
	*out = s;
	s->c = *(const cfg *)c;
	s->ctx = ctx;
	s->file = s->verts = -1;
	for (int d = 0; d < ND; d++)
		s->ds[d] = -1;
	if (!s->c.file[0] || strchr(s->c.file, '/') || !strcmp(s->c.file, "..") ||
	    !strcmp(s->c.file, ".") || s->c.file[0] == '.')
		return ctx->host->error(ctx, VM_EPLUGIN, "file '%s': expected a file name (no folders, "
					"not starting with '.')", s->c.file);
	/* an HDF5 name: never another observer's table, frame or movie, nor a file of the
	 * core's (the pipeline check refuses those too, with the key's place) */
	size_t n = strlen(s->c.file);
	if (!(n > 3 && !strcmp(s->c.file + n - 3, ".h5")) &&
	    !(n > 5 && !strcmp(s->c.file + n - 5, ".hdf5")))
		return ctx->host->error(ctx, VM_EPLUGIN, "file '%s': expected a name ending in .h5 "
					"or .hdf5 (other names are other observers' files)",
					s->c.file);
	const vm_mesh *m = ctx->mesh;
	s->nv = m->nv;
	s->nc = m->nc;
	/* decided once, from the mesh as the run starts (a resumed run: the checkpoint's) */
	s->pol = m->nc > 0;
	for (int k = 0; k < m->nc; k++)
		s->pol &= isfinite(m->cell_polarity[k]) != 0;
	size_t nb = 2 * (size_t)(m->nv > m->nc ? m->nv : m->nc);
	s->buf = malloc(nb * sizeof(double));
	s->ibuf = malloc((2 * (size_t)m->nv + m->nc + 1) * sizeof(int));
	if (!s->buf || !s->ibuf)
		return VM_ENOMEM;
	if (!ctx->outdir)
		return VM_OK;
	/* No clean-up of HDF5 at exit: a file whose close failed (disk full) stays in the
	 * library's table, and closing it again at exit crashes the library; the working copy
	 * is thrown away anyway. (Refused, harmlessly, once the library has started.) */
	H5dont_atexit();
	/* errors are reported through ctx->host->error, not printed by the library */
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
	return open_file(s, ctx);
}

static void finalize(void *s_)
{
	st *s = s_;
	if (!s)
		return;
	for (int d = 0; d < ND; d++)
		if (s->ds[d] >= 0)
			H5Dclose(s->ds[d]);
	if (s->verts >= 0)
		H5Dclose(s->verts);
	if (s->file >= 0)
		H5Fclose(s->file);
	/* the working copy is never committed: FILE is what publish() made */
	if (s->work)
		vm_output_discard(s->ctx, s->work);
	free(s->buf);
	free(s->ibuf);
	free(s->vbuf);
	free(s);
}

/* Write n entries of row (of a dataset of the given rank) at index `at` of its first
 * dimension, growing it to at + n. */
static int put_rows(hid_t ds, int rank, const hsize_t *row, hsize_t at, hsize_t n, hid_t mtype,
		    const void *buf)
{
	hsize_t size[3] = {at + n, row[1], row[2]}, start[3] = {at, 0, 0}, count[3] = {n, row[1], row[2]};
	if (H5Dset_extent(ds, size) < 0)
		return -1;
	hid_t fs = H5Dget_space(ds), ms = H5Screate_simple(rank, count, NULL);
	herr_t e = H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
	if (e >= 0)
		e = H5Dwrite(ds, mtype, ms, fs, H5P_DEFAULT, buf);
	H5Sclose(ms);
	H5Sclose(fs);
	return e < 0 ? -1 : 0;
}

static int put_frame(st *s, int d, const void *buf)
{
	if (s->ds[d] < 0)
		return 0;
	hsize_t row[3];
	int rank = row_dims(s, d, row);
	s->sum[d] = vm_hash64(buf, row_bytes(s, d), s->sum[d]);
	return put_rows(s->ds[d], rank, row, (hsize_t)s->nframes, 1, type_of(tab[d].isint), buf);
}

static int sample(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	const vm_mesh *m = ctx->mesh;
	if (m->nv != s->nv || m->nc != s->nc)
		return ctx->host->error(ctx, VM_EPLUGIN, "the mesh changed size (%d vertices, %d cells; %d, %d "
					"at the start)", m->nv, m->nc, s->nv, s->nc);
	if (s->broken)
		return ctx->host->error(ctx, VM_EIO, "%s: an earlier write failed", s->c.file);
	for (int c = 0; s->pol && c < m->nc; c++)
		if (!isfinite(m->cell_polarity[c]))
			return ctx->host->error(ctx, VM_EPLUGIN, "cell %d's polarity angle is %g at t = %g; "
						"every cell had a finite one at the start", c,
						m->cell_polarity[c], ctx->t);
	long nlist = 0;
	for (int c = 0; c < m->nc; c++)
		nlist += m->cell_nv[c];
	if (nlist > s->vcap) {
		free(s->vbuf);
		s->vcap = nlist;
		s->vbuf = malloc((size_t)nlist * sizeof(int));
		if (!s->vbuf)
			return VM_ENOMEM;
	}
	int *offs = s->ibuf;
	offs[0] = 0;
	for (int c = 0; c < m->nc; c++) {
		const int *cv = vm_cell_verts(m, c);
		memcpy(s->vbuf + offs[c], cv, (size_t)m->cell_nv[c] * sizeof(int));
		offs[c + 1] = offs[c] + m->cell_nv[c];
	}
	long step = ctx->step, start = s->nverts;
	int bad = put_frame(s, D_TIME, &ctx->t) || put_frame(s, D_STEP, &step) ||
		  put_frame(s, D_POS, m->x) || put_frame(s, D_VEL, m->v) ||
		  put_frame(s, D_FORCE, m->f) || put_frame(s, D_IMAGE, m->image) ||
		  put_frame(s, D_OFFS, offs) || put_frame(s, D_START, &start) ||
		  put_frame(s, D_TYPE, m->cell_type) || put_frame(s, D_POL, m->cell_polarity);
	for (int c = 0; !bad && c < m->nc; c++)
		vm_cell_centre_unwrapped(m, c, s->buf + 2 * c);
	hsize_t row1[3] = {1, 0, 0};
	bad = bad || put_frame(s, D_CENTRE, s->buf) ||
	      put_rows(s->verts, 1, row1, (hsize_t)s->nverts, (hsize_t)nlist, H5T_NATIVE_INT,
		       s->vbuf);
	if (bad) {
		/* the working copy may be half written: FILE keeps the last checkpoint's */
		s->broken = 1;
		return ctx->host->error(ctx, VM_EIO, "cannot write frame %ld to %s/%s (disk full?); "
					"%s keeps the frames of the last checkpoint", s->nframes,
					ctx->outdir, s->wname, s->c.file);
	}
	s->sum[ND] = vm_hash64(s->vbuf, (size_t)nlist * sizeof(int), s->sum[ND]);
	s->dirty = 1;
	s->nframes++;
	s->nverts += nlist;
	return VM_OK;
}

static int finish(void *s_, vm_ctx *ctx, const vm_sampling *smp)
{
	st *s = s_;
	return s->broken ? VM_OK : publish(s, ctx, 1); /* nothing to do if not dirty */
}

/* cut every growing dataset back to nframes frames and the list to nverts entries */
static int cut(st *s)
{
	for (int d = 0; d < ND; d++) {
		if (s->ds[d] < 0)
			continue;
		hsize_t row[3];
		row_dims(s, d, row);
		row[0] = (hsize_t)s->nframes;
		if (H5Dset_extent(s->ds[d], row) < 0)
			return -1;
	}
	hsize_t n = (hsize_t)s->nverts;
	return H5Dset_extent(s->verts, &n) < 0 ? -1 : 0;
}

static int save(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	uint64_t magic = H5_SUM_MAGIC;
	int rc = publish(s, ctx, 1);
	if (rc)
		return rc;
	return vm_put(f, &s->nframes, sizeof s->nframes, 1) ||
	       vm_put(f, &s->nverts, sizeof s->nverts, 1) || vm_put(f, &magic, sizeof magic, 1) ||
	       vm_put(f, s->sum, sizeof *s->sum, ND + 1);
}

static int load_checked(st *s, vm_ctx *ctx, FILE *f)
{
	long nframes, nverts;
	uint64_t magic = 0, sum[ND + 1];
	if (vm_get(f, &nframes, sizeof nframes, 1) || vm_get(f, &nverts, sizeof nverts, 1) ||
	    nframes < 0 || nverts < 0)
		return VM_EIO;
	if (!vm_get(f, &magic, sizeof magic, 1) && magic == H5_SUM_MAGIC1)
		return ctx->host->error(ctx, VM_ESTATE, "the checkpoint's record of %s is of the layout "
					"before dataset polarity (an older vmflow wrote it): the file "
					"cannot be checked; start the run anew (--overwrite)",
					s->c.file);
	if (magic != H5_SUM_MAGIC || vm_get(f, sum, sizeof *sum, ND + 1))
		return ctx->host->error(ctx, VM_ESTATE, "the checkpoint holds no hashes of %s's frames "
					"(an older vmflow wrote it): the file cannot be checked; "
					"start the run anew (--overwrite)", s->c.file);
	if (s->file < 0) {
		s->nframes = nframes;
		s->nverts = nverts;
		memcpy(s->sum, sum, sizeof sum);
		return VM_OK;
	}
	const char *dir = ctx->outdir;
	if (nframes > s->nframes || nverts > s->nverts)
		return ctx->host->error(ctx, VM_ESTATE, "%s/%s holds %ld frames, the checkpoint %ld (the "
					"file was cut short or replaced since); restore it, or "
					"start the run anew (--overwrite)", dir, s->c.file,
					s->nframes, nframes);
	uint64_t have[ND + 1];
	if (nframes == s->nframes && nverts == s->nverts)
		memcpy(have, s->sum, sizeof have);
	else if (rehash(s, ctx, &nframes, &nverts, have))
		return VM_ESTATE;
	for (int d = 0; d <= ND; d++)
		if (have[d] != sum[d])
			return ctx->host->error(ctx, VM_ESTATE, "%s/%s: the frames of dataset %s differ "
						"from those the checkpoint recorded (the file was "
						"changed since); restore it, or start the run anew "
						"(--overwrite)", dir, s->c.file,
						d < ND ? tab[d].name : "cell_vertices");
	s->nframes = nframes;
	s->nverts = nverts;
	memcpy(s->sum, sum, sizeof sum);
	s->dirty = 1; /* FILE may hold frames after the checkpoint's: replaced at the next */
	if (cut(s))
		return ctx->host->error(ctx, VM_EPLUGIN, "cannot cut %s back to the checkpoint's %ld frames",
					s->c.file, s->nframes);
	return VM_OK;
}

/* A resume refused here leaves FILE as it is: the working copy is never published. */
static int load(void *s_, vm_ctx *ctx, FILE *f)
{
	st *s = s_;
	int rc = load_checked(s, ctx, f);
	if (rc)
		s->broken = 1;
	return rc;
}

static const vm_plugin desc = {
	VM_PLUGIN_INIT,
	.kind = VM_KIND_OBSERVER,
	.flags = VM_PLUGIN_CONTINUES, /* its state is its files' bookkeeping */
	.name = "h5",
	.doc = "the run in one HDF5 file: every frame's positions, velocities, topology, centres",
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
