/* Checkpoints: the run state written atomically, read back bit for bit.
 *
 * Layout (native byte order and sizes: a checkpoint resumes on the machine kind that
 * wrote it): "VMFLOWCK", version, mesh sizes, every mesh array, the run scalars and the
 * generator, each observer's last sample step, the summary entries, then per plugin
 * instance (path, name, blob) the bytes of its save() hook, then "VMFLOWND". */
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

#define CK_MAGIC "VMFLOWCK"
#define CK_END "VMFLOWND"
#define CK_VERSION 1u

static int put_str(FILE *f, const char *s)
{
	uint32_t n = (uint32_t)strlen(s);
	return vm_put(f, &n, sizeof n, 1) || vm_put(f, s, 1, n);
}

static int put_mesh(FILE *f, const vm_mesh *m)
{
	int32_t h[5] = {m->nv, m->nc, m->ne, m->cstride, m->ntypes};
	size_t nv = (size_t)m->nv, nc = (size_t)m->nc;
	return vm_put(f, h, sizeof h, 1) || vm_put(f, &m->topo_version, sizeof m->topo_version, 1) ||
	       vm_put(f, &m->box, sizeof m->box, 1) || vm_put(f, m->x, sizeof(double), 2 * nv) ||
	       vm_put(f, m->f, sizeof(double), 2 * nv) || vm_put(f, m->v, sizeof(double), 2 * nv) ||
	       vm_put(f, m->fixed, 1, nv) || vm_put(f, m->image, sizeof(int), 2 * nv) ||
	       vm_put(f, m->cell_nv, sizeof(int), nc) ||
	       vm_put(f, m->cell_v, sizeof(int), nc * m->cstride) ||
	       vm_put(f, m->cell_type, sizeof(int), nc) || vm_put(f, m->cell_wall, 1, nc) ||
	       vm_put(f, m->cell_shift, sizeof(int), 2 * nc) ||
	       vm_put(f, m->edge, sizeof(int), 2 * (size_t)m->ne) ||
	       vm_put(f, m->vdeg, sizeof(int), nv) ||
	       vm_put(f, m->vnb, sizeof(int), VM_MAXDEG * nv) ||
	       vm_put(f, m->vedge, sizeof(int), VM_MAXDEG * nv) ||
	       vm_put(f, m->vcell, sizeof(int), VM_MAXDEG * nv);
}

/* the instances a checkpoint covers, in a fixed order */
static int instances(vm_run *r, inst **out, int max)
{
	int n = 0;
	out[n++] = &r->boundary;
	for (int i = 0; i < r->nforces && n < max; i++)
		out[n++] = &r->forces[i];
	out[n++] = &r->dissipation;
	out[n++] = &r->integrator;
	for (int i = 0; i < r->nobs && n < max; i++)
		out[n++] = &r->obs[i];
	return n;
}

int vm_ckpt_write(vm_run *r, vm_diag *d)
{
	char msg[1500];
	FILE *f = vm_outdir_create(r->out, "checkpoint", msg, sizeof msg);
	if (!f) {
		vm_diag_add(d, "%s: error: cannot write the checkpoint: %s", r->pl->file, msg);
		return VM_EIO;
	}
	int rc = 0;
	uint32_t ver = CK_VERSION;
	rc |= vm_put(f, CK_MAGIC, 1, 8) || vm_put(f, &ver, sizeof ver, 1) || put_mesh(f, r->m);
	vm_ctx *c = &r->ctx;
	double dd[3] = {c->t, c->energy, c->stage_t0};
	long ll[3] = {c->step, c->t1_count, r->defects};
	int32_t stage = r->stage;
	if (r->t1log) {
		fflush(r->t1log);
		r->t1log_offset = ftell(r->t1log);
	}
	rc |= vm_put(f, dd, sizeof dd, 1) || vm_put(f, ll, sizeof ll, 1) ||
	      vm_put(f, &stage, sizeof stage, 1) || vm_put(f, r->rng.s, sizeof r->rng.s, 1) ||
	      vm_put(f, &r->t1log_offset, sizeof r->t1log_offset, 1);
	int32_t nobs = r->nobs;
	rc |= vm_put(f, &nobs, sizeof nobs, 1);
	for (int i = 0; i < r->nobs; i++)
		rc |= vm_put(f, &r->obs[i].last, sizeof(long), 1);
	int32_t nsum = r->nsum;
	rc |= vm_put(f, &nsum, sizeof nsum, 1);
	for (int i = 0; i < r->nsum; i++)
		rc |= put_str(f, r->skeys[i]) || put_str(f, r->svals[i]);
	inst *in[256];
	int ni = instances(r, in, 256);
	int32_t n32 = ni;
	rc |= vm_put(f, &n32, sizeof n32, 1);
	for (int k = 0; k < ni && !rc; k++) {
		char *blob = NULL;
		size_t len = 0;
		if (in[k]->live && in[k]->slot->p->save) {
			FILE *m = open_memstream(&blob, &len);
			c->plugin_name = in[k]->slot->p->name;
			int prc = m ? in[k]->slot->p->save(in[k]->state, c, m) : VM_ENOMEM;
			if (m)
				fclose(m);
			if (prc) {
				vm_diag_add(d, "%s: error: %s (plugin %s) could not save its state: %s",
					    in[k]->slot->where, in[k]->slot->path, in[k]->slot->p->name,
					    r->err[0] ? r->err : vm_strerror(prc));
				free(blob);
				vm_outdir_discard(r->out, f);
				return prc;
			}
		}
		uint64_t l64 = len;
		rc |= put_str(f, in[k]->slot->path) || put_str(f, in[k]->slot->p->name) ||
		      vm_put(f, &l64, sizeof l64, 1) || vm_put(f, blob, 1, len);
		free(blob);
	}
	rc |= vm_put(f, CK_END, 1, 8);
	if (rc) {
		vm_outdir_discard(r->out, f);
		vm_diag_add(d, "%s/checkpoint: error: cannot write the checkpoint (disk full?); "
			    "the previous one is intact", r->o.outdir);
		return VM_EIO;
	}
	/* fsync of the file, rename, fsync of the folder: durable once this returns */
	if (vm_outdir_commit(r->out, f, 1, msg, sizeof msg)) {
		vm_diag_add(d, "%s: error: %s; the previous checkpoint is intact", r->pl->file, msg);
		return VM_EIO;
	}
	r->last_ckpt = vm_now();
	return VM_OK;
}

/* ---- reading ---- */
typedef struct cur {
	const char *b;
	size_t n, p;
	int bad;
} cur;

static void take(cur *c, void *dst, size_t len)
{
	if (c->bad || c->p + len > c->n) {
		c->bad = 1;
		memset(dst, 0, len);
		return;
	}
	memcpy(dst, c->b + c->p, len);
	c->p += len;
}

static char *take_str(cur *c)
{
	uint32_t n = 0;
	take(c, &n, sizeof n);
	if (c->bad || c->p + n > c->n) {
		c->bad = 1;
		return strdup("");
	}
	char *s = malloc(n + 1);
	memcpy(s, c->b + c->p, n);
	s[n] = 0;
	c->p += n;
	return s;
}

int vm_ckpt_read_state(vm_run *r, vm_diag *d)
{
	char path[4200], msg[1500];
	snprintf(path, sizeof path, "%s/checkpoint", r->o.outdir);
	int rc = vm_outdir_slurp(r->out, "checkpoint", &r->ckbuf, &r->cklen, msg, sizeof msg);
	if (rc) {
		vm_diag_add(d, "%s: error: %s", path,
			    rc == VM_ENOTFOUND ? "no checkpoint to resume from" : msg);
		return rc == VM_ENOTFOUND ? VM_EIO : rc;
	}
	long len = (long)r->cklen;
	cur c = {r->ckbuf, r->cklen, 0, 0};
	char magic[8];
	uint32_t ver;
	take(&c, magic, 8);
	take(&c, &ver, sizeof ver);
	if (c.bad || memcmp(magic, CK_MAGIC, 8) || ver != CK_VERSION ||
	    len < 16 || memcmp(r->ckbuf + len - 8, CK_END, 8)) {
		vm_diag_add(d, "%s: error: not a complete vmflow checkpoint (version %u expected)",
			    path, CK_VERSION);
		return VM_ESTATE;
	}
	int32_t h[5];
	take(&c, h, sizeof h);
	if (c.bad || h[0] < 3 || h[1] < 1 || h[2] < 1 || h[3] < 3 || h[3] > 1 << 20) {
		vm_diag_add(d, "%s: error: corrupt checkpoint header", path);
		return VM_ESTATE;
	}
	vm_mesh *m;
	if (vm_mesh_alloc(&m, h[0], h[1], h[3]))
		return VM_ENOMEM;
	m->ne = h[2];
	m->ntypes = h[4];
	size_t nv = (size_t)m->nv, nc = (size_t)m->nc;
	take(&c, &m->topo_version, sizeof m->topo_version);
	take(&c, &m->box, sizeof m->box);
	take(&c, m->x, 2 * nv * sizeof(double));
	take(&c, m->f, 2 * nv * sizeof(double));
	take(&c, m->v, 2 * nv * sizeof(double));
	take(&c, m->fixed, nv);
	take(&c, m->image, 2 * nv * sizeof(int));
	take(&c, m->cell_nv, nc * sizeof(int));
	take(&c, m->cell_v, nc * m->cstride * sizeof(int));
	take(&c, m->cell_type, nc * sizeof(int));
	take(&c, m->cell_wall, nc);
	take(&c, m->cell_shift, 2 * nc * sizeof(int));
	take(&c, m->edge, 2 * (size_t)m->ne * sizeof(int));
	take(&c, m->vdeg, nv * sizeof(int));
	take(&c, m->vnb, VM_MAXDEG * nv * sizeof(int));
	take(&c, m->vedge, VM_MAXDEG * nv * sizeof(int));
	take(&c, m->vcell, VM_MAXDEG * nv * sizeof(int));
	r->m = m;
	double dd[3];
	long ll[3];
	int32_t stage;
	take(&c, dd, sizeof dd);
	take(&c, ll, sizeof ll);
	take(&c, &stage, sizeof stage);
	take(&c, r->rng.s, sizeof r->rng.s);
	take(&c, &r->t1log_offset, sizeof r->t1log_offset);
	r->ctx.t = dd[0];
	r->ctx.energy = dd[1];
	r->ctx.stage_t0 = dd[2];
	r->ctx.step = ll[0];
	r->ctx.t1_count = ll[1];
	r->defects = ll[2];
	r->stage = stage;
	int32_t nobs, nsum;
	take(&c, &nobs, sizeof nobs);
	if (c.bad || nobs < 0 || nobs > 4096) {
		vm_diag_add(d, "%s: error: corrupt checkpoint", path);
		return VM_ESTATE;
	}
	r->ckpos = c.p; /* observers' last steps are read once they exist */
	c.p += nobs * sizeof(long);
	take(&c, &nsum, sizeof nsum);
	for (int i = 0; i < nsum && !c.bad; i++) {
		char *k = take_str(&c), *v = take_str(&c);
		vm_run_summary_put(r, k, v);
		free(k);
		free(v);
	}
	char err[512];
	if (c.bad || stage < 0 || stage >= r->pl->nstages ||
	    vm_mesh_validate(m, err, sizeof err)) {
		vm_diag_add(d, "%s: error: corrupt checkpoint (%s)", path,
			    c.bad ? "truncated" : stage < 0 || stage >= r->pl->nstages
						    ? "stage out of range for this pipeline"
						    : err);
		return VM_ESTATE;
	}
	return VM_OK;
}

int vm_ckpt_read_plugins(vm_run *r, vm_diag *d)
{
	cur c = {r->ckbuf, r->cklen, r->ckpos, 0};
	int32_t nobs;
	memcpy(&nobs, r->ckbuf + r->ckpos - sizeof nobs, sizeof nobs);
	if (nobs != r->nobs) {
		vm_diag_add(d, "%s/checkpoint: error: it has %d observers, the pipeline %d", r->o.outdir,
			    nobs, r->nobs);
		return VM_ESTATE;
	}
	for (int i = 0; i < nobs; i++)
		take(&c, &r->obs[i].last, sizeof(long));
	int32_t nsum;
	take(&c, &nsum, sizeof nsum);
	for (int i = 0; i < nsum; i++) {
		free(take_str(&c));
		free(take_str(&c));
	}
	inst *in[256];
	int ni = instances(r, in, 256);
	int32_t n32;
	take(&c, &n32, sizeof n32);
	if (c.bad || n32 != ni) {
		vm_diag_add(d, "%s/checkpoint: error: it holds %d plugin instances, the pipeline %d",
			    r->o.outdir, n32, ni);
		return VM_ESTATE;
	}
	for (int k = 0; k < ni; k++) {
		char *path = take_str(&c), *name = take_str(&c);
		uint64_t len = 0;
		take(&c, &len, sizeof len);
		int mismatch = strcmp(path, in[k]->slot->path) || strcmp(name, in[k]->slot->p->name);
		if (c.bad || mismatch || c.p + len > c.n) {
			vm_diag_add(d, "%s/checkpoint: error: instance %d is %s (%s), the pipeline has "
				    "%s (%s) there", r->o.outdir, k, path, name, in[k]->slot->path,
				    in[k]->slot->p->name);
			free(path);
			free(name);
			return VM_ESTATE;
		}
		free(path);
		free(name);
		if (len && in[k]->slot->p->load) {
			FILE *f = fmemopen((void *)(c.b + c.p), len, "rb");
			r->ctx.plugin_name = in[k]->slot->p->name;
			int rc = f ? in[k]->slot->p->load(in[k]->state, &r->ctx, f) : VM_ENOMEM;
			if (f)
				fclose(f);
			if (rc) {
				vm_diag_add(d, "%s: error: %s (plugin %s) could not load its state from "
					    "the checkpoint: %s", in[k]->slot->where, in[k]->slot->path,
					    in[k]->slot->p->name, r->err[0] ? r->err : vm_strerror(rc));
				return rc;
			}
		}
		c.p += len;
	}
	vm_ckpt_release(r);
	return VM_OK;
}

void vm_ckpt_release(vm_run *r)
{
	free(r->ckbuf);
	r->ckbuf = NULL;
}
