/* Observer windows and sampling intervals: when an observer samples, resolved into
 * absolute times once the stages are known.
 *
 *   window: STAGE                          the whole stage
 *           [t_start, t_end]               absolute times
 *           {stage: S, from: a, to: b}     times from S's start (to: defaults to its end)
 *           {stage: S, last: L}            the last L of S
 *   interval: T                            every T time units, a whole number of steps */
#include <stdlib.h>
#include <string.h>

#include "pipeline_parts.h"

static int number(const vm_node *n, double *x)
{
	char *end;
	if (!n || n->type != VM_N_SCALAR)
		return -1;
	*x = strtod(n->text, &end);
	return *end || end == n->text ? -1 : 0;
}

int vm_window_parse(vm_diag *d, const vm_node *w, const char *path, vm_window *out)
{
	memset(out, 0, sizeof *out);
	out->b = NAN;
	out->t0 = -INFINITY;
	out->t1 = INFINITY;
	if (w->type == VM_N_SCALAR) {
		out->kind = VM_WINDOW_STAGE;
		snprintf(out->stage, sizeof out->stage, "%s", w->text);
		return 0;
	}
	int ok = 0;
	if (w->type == VM_N_SEQ && w->nkid == 2) {
		out->kind = VM_WINDOW_TIMES;
		ok = !number(w->kid[0], &out->a) && !number(w->kid[1], &out->b) && out->b > out->a;
	} else if (w->type == VM_N_MAP) {
		const vm_node *st = vm_map_get(w, "stage"), *fr = vm_map_get(w, "from"),
			      *to = vm_map_get(w, "to"), *la = vm_map_get(w, "last");
		double last;
		out->kind = VM_WINDOW_IN_STAGE;
		ok = st && st->type == VM_N_SCALAR && !(la && (fr || to)) &&
		     w->nkid == 1 + !!fr + !!to + !!la;
		if (ok)
			snprintf(out->stage, sizeof out->stage, "%s", st->text);
		if (ok && la) /* a = -last: counted back from the stage's end */
			ok = !number(la, &last) && last > 0 && ((out->a = -last), 1);
		if (ok && fr)
			ok = !number(fr, &out->a) && out->a >= 0;
		if (ok && to)
			ok = !number(to, &out->b) && out->b > out->a;
	}
	if (ok)
		return 0;
	char where[512];
	vm_node_where(w, where, sizeof where);
	vm_diag_add(d, "%s: error: %s.window: expected a stage name, [t_start, t_end], {stage: "
		    "NAME, from: T, to: T} (times from the stage's start) or {stage: NAME, last: "
		    "T}", where, path);
	return 1;
}

/* The window's absolute [t0, t1] from the stages' ends. */
static int resolve_window(vm_diag *d, const vm_pipeline *pl, vm_slot *s)
{
	vm_window *w = &s->window;
	if (w->kind == VM_WINDOW_NONE)
		return 0;
	if (w->kind == VM_WINDOW_TIMES) {
		w->t0 = w->a;
		w->t1 = w->b;
		return 0;
	}
	double start = 0;
	for (int k = 0; k < pl->nstages; start = pl->stages[k++].until) {
		if (strcmp(pl->stages[k].name, w->stage))
			continue;
		double end = pl->stages[k].until;
		w->t0 = w->kind == VM_WINDOW_STAGE ? start : w->a < 0 ? end + w->a : start + w->a;
		w->t1 = w->kind == VM_WINDOW_STAGE || isnan(w->b) ? end : start + w->b;
		return 0;
	}
	char names[1024] = "";
	for (int k = 0; k < pl->nstages; k++)
		snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", k ? ", " : "",
			 pl->stages[k].name);
	vm_diag_add(d, "%s: error: %s.window: no stage named '%s' (stages: %s)", s->where, s->path,
		    w->stage, names);
	return 1;
}

/* every from interval: a whole number of the stage's steps */
static int resolve_interval(vm_diag *d, const vm_stage *st, vm_slot *o)
{
	if (isnan(o->interval))
		return 0;
	double n;
	int whole = vm_steps_whole(o->interval, st->integrator.dt, &n);
	o->every = (long)n;
	if (whole && n >= 1)
		return 0;
	vm_diag_add(d, "%s: error: %s.interval: %g is not a whole number of steps of dt = %g",
		    o->where, o->path, o->interval, st->integrator.dt);
	return 1;
}

int vm_observers_resolve(vm_diag *d, vm_pipeline *pl)
{
	int nerr = 0;
	for (int k = 0; k < pl->nstages; k++)
		for (int i = 0; i < pl->stages[k].nobservers; i++) {
			vm_slot *o = &pl->stages[k].observers[i];
			nerr += resolve_window(d, pl, o) + resolve_interval(d, &pl->stages[k], o);
		}
	return nerr;
}
