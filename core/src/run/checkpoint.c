/* Checkpoints: the run state written atomically, read back bit for bit, or refused.
 *
 * Layout, format 3 (native byte order and sizes: a checkpoint resumes on the machine kind
 * that wrote it; a long is 8 bytes, strings are a u32 length and their bytes):
 *   "VMFLOWCK", u32 format, u32 0
 *   the resolved pipeline: the text of its tree (vm_node_emit)
 *   i32 nv, nc, ne, cstride, ntypes; u64 topo_version; the box; every mesh array (the
 *     cells' polarity angles last, from format 3 on)
 *   f64 t, energy, stage_t0; long step, t1_count, defects; i32 stage; the generator;
 *   long length of t1.csv
 *   i32 nobs, each observer's last sample step (long)
 *   i32 nsum, each summary entry as key and value strings
 *   i32 ninst, each plugin instance as path, name, u64 length and the bytes of its save(),
 *     then i32 1 and its own random stream (4 u64; host->stream), or i32 0
 *   "VMFLOWND", u64 FNV-1a-64 of every byte before it.
 * The reader checks the checksum before it uses any byte, then every count against the
 * bytes that follow and every index against its range, so that garbage is refused with a
 * message and never reaches the mesh code; the pipeline is compared key by key with
 * pipeline.resolved.yaml, so a checkpoint only continues the run that wrote it. Format 2
 * (no instance streams: no plugin had one) is read too.
 *
 * The run's generator and the instances' streams are restored after the plugins' inits
 * (phase 2), which run again on resume and may draw from them. */
#include <libgen.h>
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

#define CK_MAGIC "VMFLOWCK"
#define CK_END "VMFLOWND"
#define CK_VERSION 3u
#define CK_VERSION_OLDEST 2u /* without instance streams */
#define CK_HEAD 16            /* magic, format, reserved */
#define CK_TAIL 16            /* end mark, checksum */
#define CK_MAX_INST 256       /* plugin instances of one stage */
#define CK_MAX_OBS 4096
#define CK_MAX_SUMMARY 65536
#define CK_MAX_DIFFS 20       /* pipeline keys named before "and N more" */

/* ---- writing: every byte goes through the checksum ---- */
typedef struct wr {
	FILE *f;
	uint64_t h;
	int bad;
} wr;

static void put(wr *w, const void *p, size_t size, size_t n)
{
	if (w->bad || !n)
		return;
	w->h = vm_hash64(p, size * n, w->h);
	w->bad = fwrite(p, size, n, w->f) != n;
}

static void put_strn(wr *w, const char *s, size_t n)
{
	uint32_t n32 = (uint32_t)n;
	put(w, &n32, sizeof n32, 1);
	put(w, s, 1, n);
}

static void put_str(wr *w, const char *s)
{
	put_strn(w, s, strlen(s));
}

static void put_mesh(wr *w, const vm_mesh *m)
{
	int32_t h[5] = {m->nv, m->nc, m->ne, m->cstride, m->ntypes};
	size_t nv = (size_t)m->nv, nc = (size_t)m->nc;
	put(w, h, sizeof h, 1);
	put(w, &m->topo_version, sizeof m->topo_version, 1);
	put(w, &m->box, sizeof m->box, 1);
	put(w, m->x, sizeof(double), 2 * nv);
	put(w, m->f, sizeof(double), 2 * nv);
	put(w, m->v, sizeof(double), 2 * nv);
	put(w, m->fixed, 1, nv);
	put(w, m->image, sizeof(int), 2 * nv);
	put(w, m->cell_nv, sizeof(int), nc);
	put(w, m->cell_v, sizeof(int), nc * m->cstride);
	put(w, m->cell_type, sizeof(int), nc);
	put(w, m->cell_wall, 1, nc);
	put(w, m->cell_shift, sizeof(int), 2 * nc);
	put(w, m->edge, sizeof(int), 2 * (size_t)m->ne);
	put(w, m->vdeg, sizeof(int), nv);
	put(w, m->vnb, sizeof(int), VM_MAXDEG * nv);
	put(w, m->vedge, sizeof(int), VM_MAXDEG * nv);
	put(w, m->vcell, sizeof(int), VM_MAXDEG * nv);
	put(w, m->cell_polarity, sizeof(double), nc);
}

/* the instances a checkpoint covers, in a fixed order; -1 if more than max */
static int instances(vm_run *r, inst **out, int max)
{
	int n = 0;
	if (r->nforces + r->nobs + 3 > max)
		return -1;
	out[n++] = &r->boundary;
	for (int i = 0; i < r->nforces; i++)
		out[n++] = &r->forces[i];
	out[n++] = &r->dissipation;
	out[n++] = &r->integrator;
	for (int i = 0; i < r->nobs; i++)
		out[n++] = &r->obs[i];
	return n;
}

/* the resolved pipeline as the checkpoint records it (malloc'd) */
static char *pipeline_text(const vm_pipeline *pl, size_t *len)
{
	char *text = NULL;
	FILE *m = open_memstream(&text, len);
	if (!m)
		return NULL;
	vm_node_emit(m, pl->root, 0);
	if (fclose(m)) {
		free(text);
		return NULL;
	}
	return text;
}

int vm_ckpt_write(vm_run *r, vm_diag *d)
{
	char msg[1500];
	inst *in[CK_MAX_INST];
	int ni = instances(r, in, CK_MAX_INST);
	if (ni < 0) {
		vm_diag_add(d, "%s: error: cannot checkpoint more than %d plugin instances",
			    r->pl->file, CK_MAX_INST);
		return VM_EINVAL;
	}
	if (r->sum.lost) { /* a resume would carry a summary with values missing */
		vm_diag_add(d, "%s: error: cannot write the checkpoint: out of memory (values of "
			    "the summary were lost)%s", r->pl->file,
			    r->have_ckpt ? "; the previous one is intact" : "");
		return VM_ENOMEM;
	}
	size_t plen;
	char *ptext = pipeline_text(r->pl, &plen);
	FILE *f = ptext ? vm_outdir_create(r->out, "checkpoint", msg, sizeof msg) : NULL;
	if (!f) {
		int code = ptext ? vm_io_code() : VM_ENOMEM;
		vm_diag_add(d, "%s: error: cannot write the checkpoint: %s", r->pl->file,
			    ptext ? msg : "out of memory");
		free(ptext);
		return code;
	}
	wr w = {f, VM_HASH64_INIT, 0};
	uint32_t head[2] = {CK_VERSION, 0};
	put(&w, CK_MAGIC, 1, 8);
	put(&w, head, sizeof head, 1);
	put_strn(&w, ptext, plen);
	free(ptext);
	put_mesh(&w, r->m);
	vm_ctx *c = &r->ctx;
	double dd[3] = {c->t, c->energy, c->stage_t0};
	long ll[3] = {c->step, c->t1_count, r->defects};
	int32_t stage = r->stage;
	if (r->t1log) {
		fflush(r->t1log);
		r->t1log_offset = ftell(r->t1log);
	}
	put(&w, dd, sizeof dd, 1);
	put(&w, ll, sizeof ll, 1);
	put(&w, &stage, sizeof stage, 1);
	put(&w, r->rng.s, sizeof r->rng.s, 1);
	put(&w, &r->t1log_offset, sizeof r->t1log_offset, 1);
	int32_t nobs = r->nobs;
	put(&w, &nobs, sizeof nobs, 1);
	for (int i = 0; i < r->nobs; i++)
		put(&w, &r->obs[i].last, sizeof(long), 1);
	/* the wall clock so far rides in the summary, so a resumed run adds to it */
	vm_summary_put_num(&r->sum, "wall_seconds", vm_run_wall(r));
	vm_summary_put_num(&r->sum, "replay_seconds", vm_run_replay_wall(r));
	int32_t nsum = r->sum.n;
	put(&w, &nsum, sizeof nsum, 1);
	for (int i = 0; i < r->sum.n; i++) {
		char buf[64];
		put_str(&w, r->sum.keys[i]);
		put_str(&w, vm_summary_val(&r->sum, i, buf));
	}
	int32_t n32 = ni;
	put(&w, &n32, sizeof n32, 1);
	for (int k = 0; k < ni && !w.bad; k++) {
		char *blob = NULL;
		size_t len = 0;
		if (in[k]->live && in[k]->slot->p->save) {
			FILE *m = open_memstream(&blob, &len);
			r->caller = in[k]->slot->p->name;
			int prc = m ? in[k]->slot->p->save(in[k]->state, c, m) : VM_ENOMEM;
			/* a write to memory fails only for want of it; a plugin's `a || b` of
			 * vm_put's is 1 (VM_RETRY), which means nothing here */
			if (m && prc > 0)
				prc = VM_EIO;
			if (m && prc == VM_EIO && (ferror(m) || errno == ENOMEM))
				prc = VM_ENOMEM;
			if (m && fclose(m) && !prc)
				prc = VM_ENOMEM;
			if (prc) {
				const vm_slot *sl = in[k]->slot;
				vm_diag_add(d, "%s: error: %s (plugin %s) could not save its "
					    "state: %s", sl->where, sl->path, sl->p->name,
					    r->err[0] ? r->err : vm_strerror(prc));
				r->err[0] = 0;
				free(blob);
				vm_outdir_discard(r->out, f);
				return prc;
			}
		}
		uint64_t l64 = len;
		put_str(&w, in[k]->slot->path);
		put_str(&w, in[k]->slot->p->name);
		put(&w, &l64, sizeof l64, 1);
		put(&w, blob, 1, len);
		free(blob);
		int32_t has = in[k]->live && in[k]->has_stream;
		put(&w, &has, sizeof has, 1);
		if (has)
			put(&w, in[k]->stream.s, sizeof in[k]->stream.s, 1);
	}
	put(&w, CK_END, 1, 8);
	uint64_t sum = w.h; /* not itself summed */
	if (w.bad || fwrite(&sum, sizeof sum, 1, f) != 1) {
		vm_outdir_discard(r->out, f);
		vm_diag_add(d, "%s/checkpoint: error: cannot write the checkpoint (disk full?)%s",
			    r->o.outdir, r->have_ckpt ? "; the previous one is intact" : "");
		return VM_EIO;
	}
	/* fsync of the file, rename, fsync of the folder: durable once this returns */
	if (vm_outdir_commit(r->out, f, 1, msg, sizeof msg)) {
		int code = vm_io_code();
		vm_diag_add(d, "%s: error: %s%s", r->pl->file, msg,
			    r->have_ckpt ? "; the previous checkpoint is intact" : "");
		return code;
	}
	r->last_ckpt = vm_now();
	r->have_ckpt = 1;
	return VM_OK;
}

void vm_ckpt_seal(char *buf, size_t len)
{
	if (len < CK_TAIL)
		return;
	uint64_t sum = vm_hash64(buf, len - 8, VM_HASH64_INIT);
	memcpy(buf + len - 8, &sum, sizeof sum);
}

/* ---- reading ---- */
typedef struct blob {
	const char *path, *name; /* not NUL-terminated: plen, nlen bytes */
	uint32_t plen, nlen;
	size_t off, len;
	int has_stream;
	vm_rng stream;
} blob;

struct ck_index {
	char *buf;
	size_t len;
	char where[4200]; /* DIR/checkpoint, for messages */
	size_t obs;       /* where the observers' last sample steps are */
	int nobs, ninst;
	blob *inst;
	uint32_t version;
	vm_rng rng;       /* the run's generator, restored after the inits (phase 2) */
};

void vm_ckpt_release(vm_run *r)
{
	if (!r->ck)
		return;
	free(r->ck->buf);
	free(r->ck->inst);
	free(r->ck);
	r->ck = NULL;
}

/* A cursor that never reads past n: a read past it sets bad and yields zeros. */
typedef struct cur {
	const char *b;
	size_t n, p;
	int bad;
} cur;

static size_t left(const cur *c)
{
	return c->bad ? 0 : c->n - c->p;
}

static const char *take_bytes(cur *c, size_t len)
{
	if (len > left(c)) {
		c->bad = 1;
		return NULL;
	}
	const char *s = c->b + c->p;
	c->p += len;
	return s;
}

static void take(cur *c, void *dst, size_t len)
{
	const char *s = take_bytes(c, len);
	if (s)
		memcpy(dst, s, len);
	else
		memset(dst, 0, len);
}

static const char *take_str(cur *c, uint32_t *len)
{
	take(c, len, sizeof *len);
	return take_bytes(c, *len);
}

static void truncated(vm_diag *d, const struct ck_index *x, const char *what)
{
	vm_diag_add(d, "%s: error: corrupt checkpoint: it ends inside %s", x->where, what);
}

/* ---- the pipeline it was written with, against pipeline.resolved.yaml ---- */
typedef struct diffs {
	vm_diag *d;
	const char *file, *base; /* pipeline.resolved.yaml: full path, and its name */
	int n;
} diffs;

static int same_scalar(const char *a, const char *b)
{
	if (!strcmp(a, b))
		return 1;
	char *ea, *eb;
	double x = strtod(a, &ea), y = strtod(b, &eb);
	return *a && *b && !*ea && !*eb && x == y; /* 0.02 and 2e-2 are one value */
}

static void show(const vm_node *n, char *buf, size_t len)
{
	if (!n) {
		snprintf(buf, len, "absent");
		return;
	}
	if (n->type == VM_N_SCALAR) {
		snprintf(buf, len, "%s", n->text ? n->text : "");
		return;
	}
	char *flow = vm_node_flow(n);
	snprintf(buf, len, "%s", flow ? flow : "?");
	if (flow && strlen(flow) >= len && len > 4)
		strcpy(buf + len - 4, "...");
	free(flow);
}

static void report(diffs *x, const char *path, const vm_node *a, const vm_node *b)
{
	if (x->n++ >= CK_MAX_DIFFS)
		return;
	char where[600], va[100], vb[100];
	if (b)
		vm_node_where(b, where, sizeof where);
	else
		snprintf(where, sizeof where, "%s", x->file);
	show(a, va, sizeof va);
	show(b, vb, sizeof vb);
	vm_diag_add(x->d, "%s: error: %s: %s in the checkpoint, %s in %s", where,
		    *path ? path : "(the whole file)", va, vb, x->base);
}

/* a: the checkpoint's tree, b: the file's; path: "forces[0].K_P" */
static void diff_nodes(diffs *x, const vm_node *a, const vm_node *b, char *path, size_t cap)
{
	size_t at = strlen(path);
	const char *ta = a && a->text ? a->text : "", *tb = b && b->text ? b->text : "";
	if (!a || !b || a->type != b->type || (a->type == VM_N_SCALAR && !same_scalar(ta, tb))) {
		report(x, path, a, b);
		return;
	}
	if (a->type == VM_N_SEQ) {
		int n = a->nkid > b->nkid ? a->nkid : b->nkid;
		for (int i = 0; i < n; i++) {
			snprintf(path + at, cap - at, "[%d]", i);
			const vm_node *ka = i < a->nkid ? a->kid[i] : NULL;
			diff_nodes(x, ka, i < b->nkid ? b->kid[i] : NULL, path, cap);
		}
	} else if (a->type == VM_N_MAP) {
		for (int pass = 0; pass < 2; pass++) {
			const vm_node *from = pass ? b : a, *to = pass ? a : b;
			for (int i = 0; i < from->nkid; i++) {
				const vm_node *k = from->kid[i], *o = vm_map_get(to, k->key);
				if (pass && o) /* seen from a's side */
					continue;
				if (!at && !strcmp(k->key, "threads"))
					continue; /* not state: the results are the same for any */
				snprintf(path + at, cap - at, "%s%s", at ? "." : "", k->key);
				if (pass)
					diff_nodes(x, NULL, k, path, cap);
				else
					diff_nodes(x, k, o, path, cap);
			}
		}
	}
	path[at] = 0;
}

static int check_pipeline(vm_run *r, struct ck_index *x, const char *text, uint32_t len,
			  vm_diag *d)
{
	char *copy = malloc((size_t)len + 1);
	if (!copy)
		return VM_ENOMEM;
	memcpy(copy, text, len);
	copy[len] = 0;
	vm_diag dd = {0};
	vm_node *saved = memchr(text, 0, len) ? NULL : vm_node_parse(x->where, copy, &dd);
	vm_diag_free(&dd);
	free(copy);
	if (!saved) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: the pipeline it holds does not "
			    "parse", x->where);
		return VM_ESTATE;
	}
	char *dup = strdup(r->pl->file);
	diffs df = {d, r->pl->file, dup ? basename(dup) : r->pl->file, 0};
	char path[2048] = "";
	diff_nodes(&df, saved, r->pl->root, path, sizeof path);
	vm_node_free(saved);
	if (df.n > CK_MAX_DIFFS)
		vm_diag_add(d, "%s: error: ... and %d more keys that differ", r->pl->file,
			    df.n - CK_MAX_DIFFS);
	if (df.n)
		vm_diag_add(d, "%s: error: it was written by a run of another pipeline (%d key%s "
			    "differ%s from %s): a resume continues the same run; restore %s, or "
			    "start a new run (another -o, or --overwrite)", x->where, df.n,
			    df.n == 1 ? "" : "s", df.n == 1 ? "s" : "", df.base, df.base);
	free(dup);
	return df.n ? VM_ECONFIG : VM_OK;
}

/* ---- the mesh ---- */
static int read_mesh(struct ck_index *x, cur *c, vm_mesh **out, vm_diag *d)
{
	int32_t h[5];
	take(c, h, sizeof h);
	if (c->bad) {
		truncated(d, x, "the mesh header");
		return VM_ESTATE;
	}
	long long nv = h[0], nc = h[1], ne = h[2], cs = h[3], nt = h[4];
	if (nv < 3 || nc < 1 || nc > nv || ne < 1 || ne > VM_MAXDEG * nv / 2 || cs < 3 ||
	    cs > 1 << 20 || nt < 1 || nt > VM_MAX_TYPES) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: its mesh header (%lld vertices, "
			    "%lld cells, %lld junctions, cell stride %lld, %lld cell types) "
			    "describes no tissue", x->where, nv, nc, ne, cs, nt);
		return VM_ESTATE;
	}
	/* what the arrays take, from counts that are at most 2^31: no overflow in 64 bits */
	uint64_t per_v = 6 * sizeof(double) + 1 + 2 * sizeof(int) + sizeof(int) +
			 3 * VM_MAXDEG * sizeof(int);
	uint64_t per_c = sizeof(int) + (uint64_t)cs * sizeof(int) + sizeof(int) + 1 +
			 2 * sizeof(int) + (x->version >= 3 ? sizeof(double) : 0);
	uint64_t need = sizeof(uint64_t) + sizeof(vm_box) + nv * per_v + nc * per_c +
			ne * 2 * sizeof(int);
	if (need > left(c)) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: its mesh header gives %lld "
			    "vertices, %lld cells and %lld junctions, whose arrays take %llu "
			    "bytes, but only %zu bytes follow", x->where, nv, nc, ne,
			    (unsigned long long)need, left(c));
		return VM_ESTATE;
	}
	vm_mesh *m;
	if (vm_mesh_alloc(&m, (int)nv, (int)nc, (int)cs)) {
		vm_diag_add(d, "%s: error: out of memory for a mesh of %lld vertices", x->where,
			    nv);
		return VM_ENOMEM;
	}
	m->ne = (int)ne;
	m->ntypes = (int)nt;
	size_t v = (size_t)nv, k = (size_t)nc;
	take(c, &m->topo_version, sizeof m->topo_version);
	take(c, &m->box, sizeof m->box);
	take(c, m->x, 2 * v * sizeof(double));
	take(c, m->f, 2 * v * sizeof(double));
	take(c, m->v, 2 * v * sizeof(double));
	take(c, m->fixed, v);
	take(c, m->image, 2 * v * sizeof(int));
	take(c, m->cell_nv, k * sizeof(int));
	take(c, m->cell_v, k * m->cstride * sizeof(int));
	take(c, m->cell_type, k * sizeof(int));
	take(c, m->cell_wall, k);
	take(c, m->cell_shift, 2 * k * sizeof(int));
	take(c, m->edge, 2 * (size_t)m->ne * sizeof(int));
	take(c, m->vdeg, v * sizeof(int));
	take(c, m->vnb, VM_MAXDEG * v * sizeof(int));
	take(c, m->vedge, VM_MAXDEG * v * sizeof(int));
	take(c, m->vcell, VM_MAXDEG * v * sizeof(int));
	if (x->version >= 3) /* before: no polarity (NaN, as allocated) */
		take(c, m->cell_polarity, k * sizeof(double));
	/* its counts and indices first (the other parts follow them), then what any mesh
	 * read in must be; run.c asks the tiling of it as of every starting mesh */
	vm_sound_report rep;
	int rc = vm_mesh_sound(m, VM_SOUND_CHECKPOINT, 0, 0, &rep);
	if (rc == VM_ENOMEM)
		vm_diag_add(d, "%s: error: %s", x->where, rep.why);
	else if (rc)
		vm_diag_add(d, "%s: error: corrupt checkpoint: its mesh is invalid: %s", x->where,
			    rep.why);
	if (rc) {
		vm_mesh_free(m);
		return rc == VM_ENOMEM ? VM_ENOMEM : VM_ESTATE;
	}
	*out = m;
	return VM_OK;
}

/* ---- the summary so far: JSON scalars under plain keys, as the host wrote them ---- */
static int summary_ok(const char *k, uint32_t kn, const char *v, uint32_t vn)
{
	if (!kn || kn > 128 || !vn || vn > 2048)
		return 0;
	for (uint32_t i = 0; i < kn; i++)
		if (!(k[i] == '_' || k[i] == '.' || k[i] == '-' || (k[i] >= '0' && k[i] <= '9') ||
		      (k[i] >= 'a' && k[i] <= 'z') || (k[i] >= 'A' && k[i] <= 'Z')))
			return 0;
	if (v[0] == '"') { /* a string: host_summary_text escapes only '"' and '\' */
		if (vn < 2 || v[vn - 1] != '"')
			return 0;
		for (uint32_t i = 1; i + 1 < vn; i++) {
			if ((unsigned char)v[i] < 0x20 || v[i] == '"')
				return 0;
			if (v[i] == '\\' && (i + 2 >= vn || (v[i + 1] != '"' && v[i + 1] != '\\')))
				return 0;
			i += v[i] == '\\';
		}
		return 1;
	}
	char num[64], *end;
	if (vn >= sizeof num)
		return 0;
	memcpy(num, v, vn);
	num[vn] = 0;
	if (!strcmp(num, "null"))
		return 1;
	double val = strtod(num, &end);
	return !*end && isfinite(val) && (num[0] == '-' || (num[0] >= '0' && num[0] <= '9'));
}

static int read_summary(vm_run *r, struct ck_index *x, cur *c, vm_diag *d)
{
	int32_t nsum;
	take(c, &nsum, sizeof nsum);
	/* each entry takes at least 8 bytes (two lengths) */
	if (c->bad || nsum < 0 || nsum > CK_MAX_SUMMARY || (size_t)nsum * 8 > left(c)) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: %d summary entries", x->where, nsum);
		return VM_ESTATE;
	}
	for (int i = 0; i < nsum; i++) {
		uint32_t kn, vn;
		const char *k = take_str(c, &kn), *v = take_str(c, &vn);
		if (!k || !v) {
			truncated(d, x, "the summary");
			return VM_ESTATE;
		}
		if (!summary_ok(k, kn, v, vn)) {
			vm_diag_add(d, "%s: error: corrupt checkpoint: summary entry %d is not "
				    "a key and a JSON scalar", x->where, i);
			return VM_ESTATE;
		}
		char key[129], *val = malloc((size_t)vn + 1);
		if (!val) {
			vm_diag_add(d, "%s: error: out of memory for its summary", x->where);
			return VM_ENOMEM;
		}
		memcpy(key, k, kn);
		key[kn] = 0;
		memcpy(val, v, vn);
		val[vn] = 0;
		vm_summary_put(&r->sum, key, val);
		free(val);
	}
	return VM_OK;
}

static int read_instances(struct ck_index *x, cur *c, vm_diag *d)
{
	int32_t ni;
	take(c, &ni, sizeof ni);
	/* each takes at least 16 bytes (two string lengths and a blob length) */
	if (c->bad || ni < 0 || ni > CK_MAX_INST || (size_t)ni * 16 > left(c)) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: %d plugin instances", x->where, ni);
		return VM_ESTATE;
	}
	x->ninst = ni;
	x->inst = calloc(ni ? ni : 1, sizeof(blob));
	if (!x->inst) {
		vm_diag_add(d, "%s: error: out of memory for its %d plugin instances", x->where,
			    ni);
		return VM_ENOMEM;
	}
	for (int k = 0; k < ni; k++) {
		blob *b = &x->inst[k];
		uint64_t len = 0;
		b->path = take_str(c, &b->plen);
		b->name = take_str(c, &b->nlen);
		take(c, &len, sizeof len);
		if (c->bad || len > left(c)) {
			truncated(d, x, "the plugins' states");
			return VM_ESTATE;
		}
		b->off = c->p;
		b->len = (size_t)len;
		c->p += b->len;
		if (x->version < 3)
			continue;
		int32_t has = 0;
		take(c, &has, sizeof has);
		if (has)
			take(c, b->stream.s, sizeof b->stream.s);
		if (c->bad || (has != 0 && has != 1)) {
			truncated(d, x, "the plugins' random streams");
			return VM_ESTATE;
		}
		b->has_stream = has;
	}
	if (c->p != c->n) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: %zu unknown bytes after the "
			    "plugins' states", x->where, c->n - c->p);
		return VM_ESTATE;
	}
	return VM_OK;
}

/* The checksum first, before any byte is believed; then the format. */
static int check_whole(struct ck_index *x, vm_diag *d)
{
	const char *b = x->buf;
	size_t n = x->len;
	if (n < CK_HEAD + CK_TAIL || memcmp(b, CK_MAGIC, 8)) {
		vm_diag_add(d, "%s: error: not a vmflow checkpoint (%zu bytes)", x->where, n);
		return VM_ESTATE;
	}
	uint32_t ver;
	uint64_t sum;
	memcpy(&ver, b + 8, sizeof ver);
	memcpy(&sum, b + n - 8, sizeof sum);
	int whole = vm_hash64(b, n - 8, VM_HASH64_INIT) == sum && !memcmp(b + n - 16, CK_END, 8);
	if (!whole && ver == 1) { /* format 1 had no checksum */
		vm_diag_add(d, "%s: error: written by an earlier vmflow (checkpoint format 1); "
			    "this one reads format %u only: start the run again (--overwrite)",
			    x->where, CK_VERSION);
		return VM_ESTATE;
	}
	if (!whole) {
		vm_diag_add(d, "%s: error: the checkpoint is damaged: its checksum does not match "
			    "its %zu bytes (changed or cut short after it was written), so nothing "
			    "of it is used; resume from an intact copy, or start the run again "
			    "(--overwrite)", x->where, n);
		return VM_ESTATE;
	}
	if (ver < CK_VERSION_OLDEST || ver > CK_VERSION) {
		vm_diag_add(d, "%s: error: checkpoint format %u; this vmflow reads formats %u to "
			    "%u", x->where, ver, CK_VERSION_OLDEST, CK_VERSION);
		return VM_ESTATE;
	}
	x->version = ver;
	return VM_OK;
}

int vm_ckpt_read_state(vm_run *r, vm_diag *d)
{
	struct ck_index *x = calloc(1, sizeof *x);
	if (!x) {
		vm_diag_add(d, "%s/checkpoint: error: out of memory to read it", r->o.outdir);
		return VM_ENOMEM;
	}
	r->ck = x;
	snprintf(x->where, sizeof x->where, "%s/checkpoint", r->o.outdir);
	char msg[1500];
	int rc = vm_outdir_slurp(r->out, "checkpoint", &x->buf, &x->len, msg, sizeof msg);
	if (rc == VM_ENOTFOUND) {
		vm_diag_add(d, "%s: error: no checkpoint to resume from (the run ended before its "
			    "first; to run it again from its start: vmflow run FILE.yaml -o %s "
			    "--overwrite)", x->where, r->o.outdir);
		return VM_EIO;
	}
	if (rc) {
		vm_diag_add(d, "%s: error: %s", x->where, msg);
		return rc;
	}
	if ((rc = check_whole(x, d)))
		return rc;
	cur c = {x->buf, x->len - CK_TAIL, CK_HEAD, 0};
	uint32_t plen;
	const char *ptext = take_str(&c, &plen);
	if (!ptext) {
		truncated(d, x, "the pipeline");
		return VM_ESTATE;
	}
	if ((rc = check_pipeline(r, x, ptext, plen, d)) || (rc = read_mesh(x, &c, &r->m, d)))
		return rc;
	double dd[3];
	long ll[3];
	int32_t stage;
	take(&c, dd, sizeof dd);
	take(&c, ll, sizeof ll);
	take(&c, &stage, sizeof stage);
	take(&c, x->rng.s, sizeof x->rng.s);
	r->rng = x->rng; /* and again after the inits (phase 2) */
	take(&c, &r->t1log_offset, sizeof r->t1log_offset);
	if (c.bad) {
		truncated(d, x, "the run's clock");
		return VM_ESTATE;
	}
	/* the time lies in its stage: [the time the stage began, its end] */
	int in_stage = stage >= 0 && stage < r->pl->nstages && dd[2] <= dd[0];
	if (in_stage) {
		double end = r->pl->stages[stage].until;
		double prev = stage ? r->pl->stages[stage - 1].until : -INFINITY;
		in_stage = dd[0] <= end + 1e-9 * (1 + fabs(end)) &&
			   (!stage || dd[2] >= prev - 1e-9 * (1 + fabs(prev)));
	}
	if (!isfinite(dd[0]) || !isfinite(dd[1]) || !isfinite(dd[2]) || ll[0] < 0 || ll[1] < 0 ||
	    ll[2] < 0 || r->t1log_offset < 0 || !in_stage) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: t = %g in stage %d of %d (begun "
			    "at t = %g), step %ld, %ld T1s, %ld defects, t1.csv at %ld bytes",
			    x->where, dd[0], stage, r->pl->nstages, dd[2], ll[0], ll[1], ll[2],
			    r->t1log_offset);
		return VM_ESTATE;
	}
	r->ctx.t = dd[0];
	r->ctx.energy = dd[1];
	r->ctx.stage_t0 = dd[2];
	r->ctx.step = ll[0];
	r->ctx.t1_count = ll[1];
	r->defects = ll[2];
	r->stage = stage;
	int32_t nobs;
	take(&c, &nobs, sizeof nobs);
	if (c.bad || nobs < 0 || nobs > CK_MAX_OBS || (size_t)nobs * sizeof(long) > left(&c)) {
		vm_diag_add(d, "%s: error: corrupt checkpoint: %d observers", x->where, nobs);
		return VM_ESTATE;
	}
	x->nobs = nobs;
	x->obs = c.p; /* read once the observers exist (phase 2) */
	c.p += (size_t)nobs * sizeof(long);
	if ((rc = read_summary(r, x, &c, d)) || (rc = read_instances(x, &c, d)))
		return rc;
	return VM_OK;
}

int vm_ckpt_read_plugins(vm_run *r, vm_diag *d)
{
	struct ck_index *x = r->ck;
	if (x->nobs != r->nobs) {
		vm_diag_add(d, "%s: error: it has %d observers, the pipeline %d", x->where, x->nobs,
			    r->nobs);
		return VM_ESTATE;
	}
	for (int i = 0; i < x->nobs; i++) {
		long last;
		memcpy(&last, x->buf + x->obs + i * sizeof(long), sizeof last);
		if (last < -1 || last > r->ctx.step) {
			vm_diag_add(d, "%s: error: corrupt checkpoint: observer %d last sampled "
				    "at step %ld, the run is at step %ld", x->where, i, last,
				    r->ctx.step);
			return VM_ESTATE;
		}
		r->obs[i].last = last;
	}
	r->rng = x->rng; /* as it was, whatever the inits drew from it */
	inst *in[CK_MAX_INST];
	int ni = instances(r, in, CK_MAX_INST);
	if (x->ninst != ni) {
		vm_diag_add(d, "%s: error: it holds %d plugin instances, the pipeline %d", x->where,
			    x->ninst, ni);
		return VM_ESTATE;
	}
	for (int k = 0; k < ni; k++) {
		const blob *b = &x->inst[k];
		const vm_slot *s = in[k]->slot;
		if (b->plen != strlen(s->path) || memcmp(b->path, s->path, b->plen) ||
		    b->nlen != strlen(s->p->name) || memcmp(b->name, s->p->name, b->nlen)) {
			int pl = b->plen > 64 ? 64 : (int)b->plen;
			int nl = b->nlen > 64 ? 64 : (int)b->nlen;
			vm_diag_add(d, "%s: error: instance %d is %.*s (%.*s), the pipeline has %s "
				    "(%s) there", x->where, k, pl, b->path, nl, b->name, s->path,
				    s->p->name);
			return VM_ESTATE;
		}
		if (b->has_stream) {
			in[k]->stream = b->stream;
			in[k]->has_stream = 1;
		}
		if (!b->len)
			continue;
		if (!s->p->load) {
			vm_diag_add(d, "%s: error: %s (plugin %s) has %zu bytes of state in the "
				    "checkpoint but cannot load any", x->where, s->path, s->p->name,
				    b->len);
			return VM_ESTATE;
		}
		FILE *f = fmemopen(x->buf + b->off, b->len, "rb");
		r->caller = s->p->name;
		int rc = f ? s->p->load(in[k]->state, &r->ctx, f) : VM_ENOMEM;
		if (rc > 0) /* `a || b` of vm_get's: bytes short, not a step to retry */
			rc = VM_EIO;
		long used = f ? ftell(f) : 0;
		if (f)
			fclose(f);
		if (!rc && used != (long)b->len) {
			snprintf(r->err, sizeof r->err, "it read %ld of the %zu bytes it saved "
				 "(the plugin is not the one that wrote them)", used, b->len);
			rc = VM_ESTATE;
		}
		if (rc) {
			const char *why = rc != VM_ESTATE ? vm_strerror(rc)
					  : "it does not fit the run (a file it appends to is "
					    "shorter than at the checkpoint?)";
			if (r->err[0])
				why = r->err;
			vm_diag_add(d, "%s: error: %s (plugin %s) could not load its state from "
				    "%s: %s", s->where, s->path, s->p->name, x->where, why);
			r->err[0] = 0;
			return rc;
		}
	}
	vm_ckpt_release(r);
	return VM_OK;
}
