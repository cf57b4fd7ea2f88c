/* Plugin instances: a slot of the pipeline started (init, with the dissipation's first
 * topology), kept across a stage boundary when its resolved config is the same, or
 * finished (an observer's finish, then finalize) and started anew; and switching every
 * instance to a stage's slots when the loop starts that stage (it sets the times). */
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

vm_sampling vm_run_sampling(const vm_run *r, const vm_slot *s)
{
	return (vm_sampling){s->window.t0, s->window.t1, s->every * r->ctx.dt, r->final};
}

vm_rng *vm_inst_stream(vm_run *r, inst *in)
{
	if (!in->has_stream) {
		/* FNV-1a of (seed, stage, path) through the seeding's splitmix: a function of
		 * the slot alone, whatever else the run holds or draws */
		uint64_t seed = (uint64_t)r->pl->seed, stage = (uint64_t)r->stage;
		uint64_t h = vm_hash64(&seed, sizeof seed, VM_HASH64_INIT);
		h = vm_hash64(&stage, sizeof stage, h);
		h = vm_hash64(in->slot->path, strlen(in->slot->path), h);
		vm_rng_seed(&in->stream, h);
		in->has_stream = 1;
	}
	return &in->stream;
}

int vm_inst_init(vm_run *r, vm_diag *d, inst *in, const vm_slot *s)
{
	in->slot = s;
	in->state = NULL;
	in->has_stream = 0;
	r->caller = s->p->name;
	r->initing = in;
	int rc = s->p->init ? s->p->init(&in->state, s->cfg, &r->ctx) : VM_OK;
	r->initing = NULL;
	if (rc) {
		if (in->state && s->p->finalize)
			s->p->finalize(in->state);
		in->state = NULL;
		return vm_run_fail(r, d, s, "init", rc);
	}
	in->live = 1;
	in->last = -1;
	return VM_OK;
}

int vm_inst_finish(vm_run *r, vm_diag *d, inst *in)
{
	int rc = VM_OK;
	if (!in->live)
		return rc;
	r->caller = in->slot->p->name;
	if (in->slot->p->kind == VM_KIND_OBSERVER && in->slot->p->finish) {
		vm_sampling smp = vm_run_sampling(r, in->slot);
		rc = in->slot->p->finish(in->state, &r->ctx, &smp);
		if (rc) /* its code as vm_run_fail takes it (memory, not a disk) */
			rc = vm_run_fail(r, d, in->slot, "finish", rc);
	}
	if (in->slot->p->finalize)
		in->slot->p->finalize(in->state);
	in->live = 0;
	in->state = NULL;
	return rc;
}

/* An observer of plugin VM_PLUGIN_CONTINUES restarted with new parameters: the old
 * instance's state (save) for the new one to load, in a temporary file (*f, rewound);
 * NULL f when there is nothing to carry. */
static int carry_save(vm_run *r, vm_diag *d, inst *in, const vm_slot *s, FILE **f)
{
	const vm_plugin *p = s->p;
	*f = NULL;
	if (!in->live || in->slot->p != p || p->kind != VM_KIND_OBSERVER ||
	    !(p->flags & VM_PLUGIN_CONTINUES) || !p->save || !p->load)
		return VM_OK;
	FILE *t = tmpfile();
	if (!t)
		return VM_ENOMEM;
	r->caller = p->name;
	int rc = p->save(in->state, &r->ctx, t);
	if (rc > 0) /* a plugin's `a || b` of vm_put's: a write failed, not a step to retry */
		rc = VM_EIO;
	if (!rc && (fflush(t) || fseek(t, 0, SEEK_SET)))
		rc = VM_EIO;
	if (rc) {
		fclose(t);
		return vm_run_fail(r, d, in->slot, "save (to hand its files over)", rc);
	}
	*f = t;
	return VM_OK;
}

/* Keep an instance whose resolved config did not change; otherwise start it anew. An
 * observer started anew mid-run never loses what it wrote: its streams continue
 * (vm_output_open appends to the run's own files), and one that continues its files
 * (VM_PLUGIN_CONTINUES: frames, series) takes the old instance's state over. */
static int inst_switch(vm_run *r, vm_diag *d, inst *in, const vm_slot *s)
{
	if (in->live && !strcmp(in->slot->canon, s->canon)) {
		in->slot = s;
		return VM_OK;
	}
	FILE *carry = NULL;
	int rc = carry_save(r, d, in, s, &carry);
	if (rc)
		return rc;
	vm_inst_finish(r, d, in);
	int resuming = r->resuming;
	if (carry)
		r->resuming = 1; /* its files are reopened as they are, then loaded */
	rc = vm_inst_init(r, d, in, s);
	if (!rc && carry) {
		r->caller = s->p->name;
		rc = s->p->load(in->state, &r->ctx, carry);
		if (rc > 0) /* likewise of vm_get's */
			rc = VM_EIO;
		if (rc)
			rc = vm_run_fail(r, d, s, "load (taking its files over)", rc);
	}
	r->resuming = resuming;
	if (carry)
		fclose(carry);
	if (!rc && s->p->kind == VM_KIND_DISSIPATION && s->p->topology) {
		r->caller = s->p->name;
		rc = s->p->topology(in->state, &r->ctx, NULL, 0);
		if (rc)
			return vm_run_fail(r, d, s, "topology", rc);
	}
	return rc;
}

static int switch_list(vm_run *r, vm_diag *d, inst **arr, int *n, int *cap, const vm_slot *s,
		       int ns)
{
	if (ns > *cap) {
		inst *na = realloc(*arr, ns * sizeof(inst));
		if (!na) {
			vm_diag_add(d, "%s: error: out of memory for the plugins of stage '%s'",
				    r->pl->file, r->pl->stages[r->ctx.stage].name);
			return VM_ENOMEM;
		}
		memset(na + *cap, 0, (ns - *cap) * sizeof(inst));
		*arr = na;
		*cap = ns;
	}
	for (int i = ns; i < *n; i++)
		vm_inst_finish(r, d, &(*arr)[i]);
	for (int i = 0; i < ns; i++) {
		int rc = inst_switch(r, d, &(*arr)[i], &s[i]);
		if (rc)
			return rc;
	}
	*n = ns;
	return VM_OK;
}

int vm_run_switch_plugins(vm_run *r, vm_diag *d, int s)
{
	const vm_stage *st = &r->pl->stages[s];
	int rc = switch_list(r, d, &r->forces, &r->nforces, &r->cap_forces, st->forces,
			     st->nforces);
	if (!rc)
		rc = inst_switch(r, d, &r->dissipation, &st->dissipation);
	if (!rc)
		rc = inst_switch(r, d, &r->integrator, &st->integrator);
	if (!rc)
		rc = switch_list(r, d, &r->obs, &r->nobs, &r->cap_obs, st->observers,
				 st->nobservers);
	/* what the stage's force plugins need of each evaluation, settled once */
	r->ncoef = r->want_shape = 0;
	for (int i = 0; i < r->nforces; i++) {
		const vm_plugin *p = r->forces[i].slot->p;
		r->ncoef += p->cell_forces != NULL;
		r->want_shape |= (p->geom_needs & VM_GEOM_SHAPE) != 0;
	}
	return rc;
}
