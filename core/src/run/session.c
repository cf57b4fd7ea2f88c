/* A run driven step by step from outside (vmflow/session.h): the loop's own calls
 * (vm_run_begin, vm_run_advance, vm_run_finish), so that a session steps exactly as
 * vmflow run does; the run writes no checkpoints here. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "run/run.h"
#include "vmflow/session.h"

struct vm_session {
	vm_registry *reg;
	vm_pipeline *pl;
	vm_run *r;
	vm_diag d;
	char *text;   /* d joined, for vm_session_errors */
	int done;     /* the last stage has ended */
	int finished; /* vm_session_finish ran */
	int rc;       /* the first failure of a step, VM_OK until then */
};

int vm_session_open(vm_session **out, const char *file, const char *const *sets, int nsets,
		    const char *state, const char *outdir)
{
	vm_session *s = calloc(1, sizeof *s);
	*out = s;
	if (!s)
		return VM_ENOMEM;
	if (!file) {
		vm_diag_add(&s->d, "error: no pipeline file given");
		return s->rc = VM_EINVAL;
	}
	vm_process_tune();
	s->reg = vm_registry_new();
	s->pl = vm_pipeline_load(file, sets, nsets, s->reg, &s->d);
	if (!s->pl)
		return s->rc = VM_ECONFIG;
	vm_run_opts o = {.outdir = outdir, .state_override = state, .no_checkpoints = 1};
	int rc = vm_run_create(&s->r, s->pl, &o, &s->d);
	if (rc) {
		s->r = NULL;
		return s->rc = rc;
	}
	return s->rc = vm_run_begin(s->r, &s->d);
}

const char *vm_session_errors(vm_session *s)
{
	size_t len = 1;
	for (int i = 0; i < s->d.n; i++)
		len += strlen(s->d.msg[i]) + 1;
	char *t = realloc(s->text, len);
	if (!t)
		return "out of memory";
	s->text = t;
	t[0] = 0;
	for (int i = 0; i < s->d.n; i++) {
		strcat(t, s->d.msg[i]);
		if (i + 1 < s->d.n)
			strcat(t, "\n");
	}
	return t;
}

double vm_session_time(const vm_session *s)
{
	return s->r ? vm_run_ctx(s->r)->t : NAN;
}

long vm_session_steps(const vm_session *s)
{
	return s->r ? vm_run_ctx(s->r)->step : 0;
}

int vm_session_stage(const vm_session *s)
{
	return s->r ? vm_run_ctx(s->r)->stage : -1;
}

double vm_session_end_time(const vm_session *s)
{
	return s->pl ? s->pl->stages[s->pl->nstages - 1].until : NAN;
}

int vm_session_nv(const vm_session *s)
{
	return s->r ? vm_run_mesh(s->r)->nv : 0;
}

int vm_session_nc(const vm_session *s)
{
	return s->r ? vm_run_mesh(s->r)->nc : 0;
}

void vm_session_box(const vm_session *s, double len[2], int periodic[2])
{
	const vm_box *b = s->r ? &vm_run_mesh(s->r)->box : NULL;
	len[0] = b ? b->lx : NAN;
	len[1] = b ? b->ly : NAN;
	periodic[0] = b ? b->periodic_x : 0;
	periodic[1] = b ? b->periodic_y : 0;
}

long vm_session_size(const vm_session *s, vm_session_array which)
{
	if (!s->r)
		return 0;
	const vm_mesh *m = vm_run_mesh(s->r);
	long nverts = 0;
	switch (which) {
	case VM_SESSION_POSITIONS:
	case VM_SESSION_FORCES:
	case VM_SESSION_VELOCITIES:
	case VM_SESSION_IMAGE: return 2L * m->nv;
	case VM_SESSION_FIXED: return m->nv;
	case VM_SESSION_CELL_OFFSETS: return m->nc + 1L;
	case VM_SESSION_CELL_VERTICES:
		for (int c = 0; c < m->nc; c++)
			nverts += m->cell_nv[c];
		return nverts;
	case VM_SESSION_CELL_TYPE: return m->nc;
	case VM_SESSION_CELL_SHIFT: return 2L * m->nc;
	}
	return -1;
}

int vm_session_copy(vm_session *s, vm_session_array which, void *buf, long n)
{
	long want = vm_session_size(s, which);
	if (!s->r || want < 0 || n != want) {
		vm_diag_add(&s->d, "error: vm_session_copy: array %d has %ld elements, not %ld",
			    (int)which, want, n);
		return VM_EINVAL;
	}
	const vm_mesh *m = vm_run_mesh(s->r);
	double *dv = buf;
	int *iv = buf;
	switch (which) {
	case VM_SESSION_POSITIONS: memcpy(dv, m->x, n * sizeof(double)); break;
	case VM_SESSION_FORCES: memcpy(dv, m->f, n * sizeof(double)); break;
	case VM_SESSION_VELOCITIES: memcpy(dv, m->v, n * sizeof(double)); break;
	case VM_SESSION_IMAGE: memcpy(iv, m->image, n * sizeof(int)); break;
	case VM_SESSION_CELL_TYPE: memcpy(iv, m->cell_type, n * sizeof(int)); break;
	case VM_SESSION_CELL_SHIFT: memcpy(iv, m->cell_shift, n * sizeof(int)); break;
	case VM_SESSION_FIXED:
		for (long i = 0; i < n; i++)
			iv[i] = m->fixed[i];
		break;
	case VM_SESSION_CELL_OFFSETS:
		iv[0] = 0;
		for (int c = 0; c < m->nc; c++)
			iv[c + 1] = iv[c] + m->cell_nv[c];
		break;
	case VM_SESSION_CELL_VERTICES:
		for (int c = 0, k = 0; c < m->nc; c++)
			for (int j = 0; j < m->cell_nv[c]; j++)
				iv[k++] = vm_cell_verts(m, c)[j];
		break;
	}
	return VM_OK;
}

/* A session that failed (or finished) refuses to go on, saying why. */
static int refuse(vm_session *s, const char *what)
{
	if (!s->r) {
		vm_diag_add(&s->d, "error: %s: the simulation did not start", what);
		return s->rc ? s->rc : VM_EINVAL;
	}
	if (s->finished) {
		vm_diag_add(&s->d, "error: %s: the simulation was finished", what);
		return VM_EINVAL;
	}
	if (s->rc) {
		vm_diag_add(&s->d, "error: %s: the simulation failed earlier (see above)", what);
		return s->rc;
	}
	return VM_OK;
}

int vm_session_eval(vm_session *s)
{
	int rc = refuse(s, "evaluate");
	return rc ? rc : vm_run_eval(s->r, &s->d);
}

/* One step, or none once the run has ended; a failure is kept: the session stops there. */
static int advance(vm_session *s)
{
	int rc = vm_run_advance(s->r, &s->d);
	if (rc == VM_DONE) {
		s->done = 1;
		return VM_OK;
	}
	if (rc)
		s->rc = rc;
	return rc;
}

int vm_session_step(vm_session *s, long n)
{
	int rc = refuse(s, "step");
	for (long i = 0; !rc && i < n && !s->done; i++)
		rc = advance(s);
	return rc;
}

int vm_session_run_until(vm_session *s, double t)
{
	int rc = refuse(s, "run_until");
	if (!rc && !isfinite(t)) {
		vm_diag_add(&s->d, "error: run_until: t = %g is not a finite time", t);
		return VM_EINVAL;
	}
	while (!rc && !s->done) {
		const vm_ctx *c = vm_run_ctx(s->r);
		if (c->t >= t - 1e-9 * c->dt)
			break;
		rc = advance(s);
	}
	return rc;
}

int vm_session_done(const vm_session *s)
{
	return s->done;
}

int vm_session_finish(vm_session *s)
{
	if (!s->r || s->finished)
		return refuse(s, "finish");
	s->finished = 1;
	int rc = vm_run_finish(s->r, s->rc, &s->d);
	return rc == s->rc ? VM_OK : rc;
}

void vm_session_close(vm_session *s)
{
	if (!s)
		return;
	if (s->r && !s->finished && vm_run_ctx(s->r)->outdir)
		vm_session_finish(s);
	vm_run_free(s->r);
	vm_pipeline_free(s->pl);
	vm_registry_free(s->reg);
	vm_diag_free(&s->d);
	free(s->text);
	free(s);
}
