/* A run made and freed: the boundary shapes the tissue (a lattice, a state file or a
 * checkpoint), the mesh is checked, the run folder is opened and locked, the first stage's
 * plugins start. The loop (loop.c) then drives it. */
#include <stdlib.h>
#include <string.h>

#include "run_state.h"
#include "vmflow/lattice.h"
#include "vmflow/output.h"

vm_mesh *vm_run_mesh(vm_run *r)
{
	return r->m;
}

vm_ctx *vm_run_ctx(vm_run *r)
{
	return &r->ctx;
}

double vm_run_summary_num(const vm_run *r, const char *key)
{
	return vm_summary_num(&r->sum, key);
}

int vm_run_kept_last_good(const vm_run *r)
{
	return r->kept_good;
}

const vm_run_timing *vm_run_timing_get(vm_run *r)
{
	r->tm.steps = r->ctx.step;
	r->tm.t1_count = r->ctx.t1_count;
	return &r->tm;
}

/* A fixed-step integrator's stage is a whole number of steps, at least one: the run
 * would otherwise end a stage at a time other than its `until` (dt = 0.3 in a stage of
 * 1 took 3 steps to t = 0.9 and called it 1) or not at all (dt longer than the stage).
 * Stages from `first` on are checked, the first from the run's start time t. An adaptive
 * integrator (VM_PLUGIN_ADAPTIVE) lands on each stage end by itself. */
static int check_stage_steps(const vm_pipeline *pl, int first, double t, vm_diag *d)
{
	int nerr = 0;
	for (int s = first; s < pl->nstages; s++) {
		const vm_stage *st = &pl->stages[s];
		double t0 = s == first ? t : pl->stages[s - 1].until, dt = st->integrator.dt;
		double n = (st->until - t0) / dt, k;
		int whole = vm_steps_whole(st->until - t0, dt, &k);
		if (st->integrator.p->flags & VM_PLUGIN_ADAPTIVE)
			continue;
		if (n > VM_STEPS_MAX) {
			vm_diag_add(d, "%s: error: stages[%d] ('%s'): from t = %.10g to %.10g is %.3g "
				    "steps of dt = %g, more than %g", st->integrator.where, s,
				    st->name, t0, st->until, n, dt, VM_STEPS_MAX);
			nerr++;
		} else if (k < 1 || !whole) {
			double lo = t0 + floor(n) * dt, hi = t0 + ceil(n) * dt;
			char alt[256];
			if (floor(n) >= 1)
				snprintf(alt, sizeof alt, "until %.10g or %.10g would be", lo, hi);
			else
				snprintf(alt, sizeof alt, "until %.10g would be one", hi);
			vm_diag_add(d, "%s: error: stages[%d] ('%s'): from t = %.10g to %.10g is %.6g "
				    "steps of dt = %g; a fixed-step integrator needs a whole number of "
				    "steps, at least one (%s; or another dt)", st->integrator.where, s,
				    st->name, t0, st->until, n, dt, alt);
			nerr++;
		}
	}
	return nerr ? VM_ECONFIG : VM_OK;
}

/* The bytes a run on nv vertices and nc cells holds at least, to refuse a tissue that
 * cannot fit before building it: the mesh (twice with the watchdog, which keeps the last
 * sound one), the shared cell geometry (area, perimeter, shape sums; a junction vector and
 * inverse length per cell corner, ~3 per vertex) and force coefficients, and, when a stage's
 * dissipation plugin keeps a matrix, its factor: 32 log2(nv) bytes per vertex, measured
 * for friction_matrix's LDL' on hexagonal tissues of 100^2 to 400^2 cells (peak RSS,
 * internal less substrate). Plugins' own arrays (integrator stages, observers) come on top:
 * this is a floor, not a forecast. */
static double run_bytes(const vm_pipeline *pl, double nv, double nc, int stride)
{
	double b = vm_mesh_bytes(nv, nc, stride) * (pl->watchdog.enabled ? 2 : 1);
	b += nc * (sizeof(int) + 5 * sizeof(double) + 5 * sizeof(double));
	b += 3 * nv * 3 * sizeof(double);
	for (int k = 0; k < pl->nstages; k++)
		if (pl->stages[k].dissipation.p && pl->stages[k].dissipation.p->topology) {
			b += 32 * nv * log2(nv > 2 ? nv : 2);
			break;
		}
	return b;
}

/* 1 if an error is among d's messages from the n0-th on */
static int said_error(const vm_diag *d, int n0)
{
	for (int i = n0; i < d->n; i++)
		if (strstr(d->msg[i], "error: "))
			return 1;
	return 0;
}

int vm_run_create(vm_run **out, vm_pipeline *pl, const vm_run_opts *o, vm_diag *d)
{
	vm_run *r = calloc(1, sizeof *r);
	char err[1024];
	int rc;
	const int n0 = d->n;
	if (!r) {
		vm_diag_add(d, "%s: error: out of memory for the run", pl->file);
		return VM_ENOMEM;
	}
	r->pl = pl;
	r->o = *o;
	r->ctx.host = &vm_host_table;
	r->ctx.core = r;
	r->ctx.rng = &r->rng;
	r->ctx.outdir = o->outdir;
	r->ctx.t_end = pl->stages[pl->nstages - 1].until;
	r->wall0 = r->last_ckpt = vm_now(); /* vm_run_execute starts the clocks again */
	vm_rng_seed(&r->rng, (uint64_t)pl->seed);
	const vm_stage *st0 = &pl->stages[0];
	if (!(r->pool = vm_pool_new(pl->threads))) {
		vm_diag_add(d, "%s: error: threads: cannot start %d thread%s (out of memory, or "
			    "the process's limit on threads)", pl->file, pl->threads,
			    pl->threads == 1 ? "" : "s");
		rc = VM_ENOMEM;
		goto fail;
	}

	/* the boundary first: it shapes the tissue */
	rc = vm_inst_init(r, d, &r->boundary, &st0->boundary);
	if (rc)
		goto fail;
	vm_tissue_opts to = {.periodic_x = 1, .periodic_y = 1, .nx = pl->tissue.nx,
			     .ny = pl->tissue.ny};
	const char *state = o->state_override ? o->state_override
			    : pl->tissue.from_state ? pl->tissue.state
						    : NULL;
	to.from_state = state != NULL || o->resume || o->start_mesh;
	const vm_plugin *bp = st0->boundary.p;
	r->caller = bp->name;
	rc = bp->prepare_ctx ? bp->prepare_ctx(r->boundary.state, &r->ctx, &to)
	     : bp->prepare ? bp->prepare(r->boundary.state, &to)
			   : VM_OK;
	r->caller = NULL;
	if (rc) {
		vm_run_fail(r, d, &st0->boundary, "prepare", rc);
		goto fail;
	}
	if (o->resume) {
		/* the folder is locked before anything of it is read: a run still writing
		 * there is refused at once */
		rc = vm_outdir_open(&r->out, o->outdir, VM_OUT_RESUME, d);
		if (!rc)
			rc = vm_ckpt_read_state(r, d);
		if (rc)
			goto fail;
	} else if (o->start_mesh) {
		if ((rc = vm_mesh_copy(&r->m, o->start_mesh))) {
			vm_diag_add(d, "%s: error: no memory for a copy of the mesh", pl->file);
			goto fail;
		}
		r->ctx.t = o->start_t;
	} else if (state) {
		double t0 = 0;
		err[0] = 0;
		rc = vm_state_read(state, &r->m, &t0, err, sizeof err);
		if (rc) {
			vm_state_diag(d, state, err[0] ? err : vm_strerror(rc));
			goto fail;
		}
		r->ctx.t = t0;
		/* the mesh is in memory (the reader judged it); the rest is still to come */
		char what[128];
		snprintf(what, sizeof what, "a run on its %d vertices", r->m->nv);
		rc = vm_mem_check(run_bytes(pl, r->m->nv, r->m->nc, r->m->cstride) -
					  vm_mesh_bytes(r->m->nv, r->m->nc, r->m->cstride),
				  what, err, sizeof err);
		if (rc) {
			vm_diag_add(d, "%s: error: %s", state, err);
			goto fail;
		}
	} else {
		vm_lattice_spec ls = {to.nx, to.ny, pl->tissue.cell_area, to.periodic_y};
		const char *where = pl->tissue.where[0] ? pl->tissue.where : pl->file;
		long long nv, nc;
		vm_lattice_counts(&ls, &nv, &nc);
		char what[128];
		snprintf(what, sizeof what, "a %d x %d lattice (%lld vertices)", ls.nx, ls.ny, nv);
		err[0] = 0;
		rc = VM_OK; /* past the mesh's indices, vm_lattice_hex says so */
		if (nv <= VM_MESH_MAX_VERTICES)
			rc = vm_mem_check(run_bytes(pl, nv, nc, VM_LATTICE_STRIDE), what, err,
					  sizeof err);
		if (!rc)
			rc = pl->tissue.voronoi
				     ? vm_lattice_voronoi(&r->m, &ls, (int)pl->tissue.relax, &r->rng,
							  err, sizeof err)
				     : vm_lattice_hex(&r->m, &ls, err, sizeof err);
		if (rc) {
			vm_diag_add(d, "%s: error: tissue.cells: %s", where,
				    err[0] ? err : vm_strerror(rc));
			goto fail;
		}
	}
	r->ctx.mesh = r->m;
	r->caller = bp->name;
	if (bp->setup && (rc = bp->setup(r->boundary.state, &r->ctx))) {
		vm_run_fail(r, d, &st0->boundary, "setup", rc);
		goto fail;
	}
	vm_mesh_mark_walls(r->m);
	r->m->ntypes = 1;
	for (int c = 0; c < r->m->nc; c++)
		if (r->m->cell_type[c] + 1 > r->m->ntypes)
			r->m->ntypes = r->m->cell_type[c] + 1;
	if (!state && !o->resume && !o->start_mesh)
		vm_mesh_perturb(r->m, pl->tissue.perturb, &r->rng);
	vm_sound_report rep;
	if ((rc = vm_mesh_sound(r->m, VM_SOUND_START, 0, 0, &rep))) {
		vm_diag_add(d, "%s: error: the starting mesh is invalid: %s", state ? state : pl->file,
			    rep.why);
		goto fail;
	}
	if (state && !o->resume && (rc = vm_run_check_state(r, state, d)))
		goto fail;
	if (!o->resume && !(r->ctx.t >= 0 && r->ctx.t <= VM_TIME_MAX)) {
		vm_diag_add(d, "%s: error: the state's time is %g; expected 0 <= time <= %g",
			    state ? state : pl->file, r->ctx.t, VM_TIME_MAX);
		rc = VM_ESTATE;
		goto fail;
	}
	if (r->ctx.t >= r->ctx.t_end && !o->resume && !o->eval_only) {
		vm_diag_add(d, "%s: error: the state starts at t = %g, after the last stage ends "
			    "(t = %g)", pl->file, r->ctx.t, r->ctx.t_end);
		rc = VM_ECONFIG;
		goto fail;
	}
	if (!o->resume) {
		r->stage = 0;
		while (r->stage < pl->nstages - 1 && pl->stages[r->stage].until <= r->ctx.t)
			r->stage++;
		if (!o->eval_only && (rc = check_stage_steps(pl, r->stage, r->ctx.t, d)))
			goto fail;
		if (!o->eval_only) /* a fresh run is told once; a resumed one was told */
			vm_pipeline_check_validated(pl, d);
	}
	if (o->outdir && !o->resume) {
		rc = vm_outdir_open(&r->out, o->outdir,
				    o->overwrite ? VM_OUT_OVERWRITE : VM_OUT_NEW, d);
		if (rc)
			goto fail;
		FILE *f = vm_outdir_create(r->out, "pipeline.resolved.yaml", err, sizeof err);
		if (f)
			vm_pipeline_emit_resolved(pl, f);
		if (!f || vm_outdir_commit(r->out, f, 0, err, sizeof err)) {
			vm_diag_add(d, "%s: error: %s", o->outdir, err);
			rc = VM_EIO;
			goto fail;
		}
	}
	if (o->outdir && pl->stages[0].t1.log) {
		r->t1log = vm_outdir_stream(r->out, "t1.csv", o->resume ? VM_STREAM_RESUME : VM_STREAM_NEW, err, sizeof err);
		/* resuming: cut back to the checkpoint, what follows is redone */
		if (r->t1log && o->resume && vm_output_cut(r->t1log, r->t1log_offset)) {
			snprintf(err, sizeof err, "%s/t1.csv is shorter than at the checkpoint "
				 "(%ld bytes): it was changed since", o->outdir, r->t1log_offset);
			fclose(r->t1log);
			r->t1log = NULL;
		} else if (r->t1log && !o->resume) {
			fprintf(r->t1log, "time,step,junction,a,b,c1,c2,c3,c4\n");
		}
		if (!r->t1log) {
			vm_diag_add(d, "%s: error: %s", pl->file, err);
			rc = VM_EIO;
			goto fail;
		}
	}
	r->resuming = o->resume;
	r->have_ckpt = o->resume;
	if (!o->resume) {
		vm_summary_put_text(&r->sum, "pipeline", pl->file);
		if (pl->watchdog.enabled) /* counted as they are found */
			vm_summary_put_num(&r->sum, "watchdog_defects", 0);
		else
			vm_summary_put_null(&r->sum, "watchdog_defects",
					    "the watchdog is off (watchdog.enabled: false)");
	}
	/* this invocation's (a resumed run may use another number) */
	vm_summary_put_num(&r->sum, "threads", vm_pool_threads(r->pool));
	/* a resumed run continues its stage from the start the checkpoint holds */
	rc = vm_run_start_stage(r, d, r->stage, o->resume ? r->ctx.stage_t0 : r->ctx.t);
	if (!rc && o->resume)
		rc = vm_ckpt_read_plugins(r, d);
	r->resuming = 0;
	if (rc)
		goto fail;
	r->area0 = vm_mesh_sound_area(r->m); /* what the watchdog holds the run to */
	*out = r;
	return VM_OK;
fail:
	/* a run that did not start says why, always: a path that returned its code and
	 * said nothing (out of memory, mostly) is named by the code */
	if (!said_error(d, n0))
		vm_diag_add(d, "%s: error: the run could not start: %s", pl->file,
			    vm_strerror(rc ? rc : VM_EINVAL));
	/* a run that did not start leaves nothing behind: not even a folder a rerun would
	 * have to be told to overwrite */
	if (r->out && !o->resume)
		vm_outdir_remove_own(r->out, d);
	vm_run_free(r);
	return rc ? rc : VM_EINVAL;
}

void vm_run_free(vm_run *r)
{
	if (!r)
		return;
	vm_diag dd = {0};
	for (int i = 0; i < r->nobs; i++)
		vm_inst_finish(r, &dd, &r->obs[i]);
	for (int i = 0; i < r->nforces; i++)
		vm_inst_finish(r, &dd, &r->forces[i]);
	vm_inst_finish(r, &dd, &r->dissipation);
	vm_inst_finish(r, &dd, &r->integrator);
	vm_inst_finish(r, &dd, &r->boundary);
	vm_diag_free(&dd);
	free(r->forces);
	free(r->obs);
	free(r->chg);
	free(r->t1v);
	vm_ckpt_release(r);
	vm_geom_free(&r->geom);
	vm_corners_free(&r->corners);
	vm_cell_coef_free(&r->coef);
	vm_t1_list_free(&r->t1list);
	vm_mesh_free(r->good);
	vm_summary_free(&r->sum);
	if (r->t1log)
		fclose(r->t1log);
	vm_outdir_close(r->out); /* after every file is closed: releases the folder's lock */
	vm_mesh_free(r->m);
	vm_pool_free(r->pool);
	free(r);
}
