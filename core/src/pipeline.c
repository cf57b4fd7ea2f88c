/* The pipeline: a YAML file validated against the core's own tables and every plugin's
 * schema, one resolved plugin set per stage. Nothing runs and nothing is written unless
 * the whole file is valid. */
#include <libgen.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

typedef struct top_cfg {
	long vmflow, seed;
	char output[VM_STRING_MAX];
} top_cfg;

static const vm_param top_params[] = {
	{"vmflow", VM_PARAM_INT, offsetof(top_cfg, vmflow), NULL, 1, 1,
	 "pipeline format version (1)", NULL, 0},
	{"seed", VM_PARAM_INT, offsetof(top_cfg, seed), "1", 0, 9007199254740992.0,
	 "seed of the xoshiro256** generator (start perturbation, stochastic plugins)", NULL, 0},
	{"output", VM_PARAM_STRING, offsetof(top_cfg, output), NULL, 0, 0,
	 "output directory (default out/<file name>; -o overrides)", NULL, VM_PARAM_OPTIONAL},
};

static const char *const top_sections[] = {"tissue", "boundary", "forces",    "dissipation",
					   "integrator", "t1", "stages", "observers",
					   "checkpoint", "watchdog", NULL};

static const char *const defect_actions[] = {"stop", "warn", NULL};

static const vm_param watchdog_params[] = {
	{"enabled", VM_PARAM_BOOL, offsetof(vm_watchdog_opts, enabled), "true", 0, 0,
	 "check the mesh during the run and stop on a defect", NULL, 0},
	{"every", VM_PARAM_INT, offsetof(vm_watchdog_opts, every), "100", 1, 1e15,
	 "steps between checks (and before every checkpoint)", NULL, 0},
	{"area_tolerance", VM_PARAM_DOUBLE, offsetof(vm_watchdog_opts, area_tolerance), "1e-6",
	 1e-15, 1, "largest relative change of the total area", NULL, 0},
	{"on_defect", VM_PARAM_STRING, offsetof(vm_watchdog_opts, on_defect), "stop", 0, 0,
	 "on a self-intersecting cell: stop, or warn (say so, count them in summary.json, carry "
	 "on); any other defect always stops", defect_actions,
	 0},
	{"max_move", VM_PARAM_DOUBLE, offsetof(vm_watchdog_opts, max_move), "0.1", 1e-9, 1e9,
	 "stop when a vertex moves farther than this in one step (checked every step: the "
	 "first sign of a time step beyond the integrator's stability limit)", NULL, 0},
};

static const vm_param ckpt_params[] = {
	{"enabled", VM_PARAM_BOOL, offsetof(vm_ckpt_opts, enabled), "true", 0, 0,
	 "write DIR/checkpoint so that `vmflow run --resume DIR` can continue", NULL, 0},
	{"every", VM_PARAM_INT, offsetof(vm_ckpt_opts, every), "1000000", 1, 1e15,
	 "checkpoint every N steps", NULL, 0},
	{"minutes", VM_PARAM_DOUBLE, offsetof(vm_ckpt_opts, minutes), "10", 0.001, 1e9,
	 "... and at least every this many minutes of wall-clock time", NULL, 0},
};

typedef struct tissue_cfg {
	char lattice[VM_STRING_MAX], state[VM_STRING_MAX];
	vm_typed cells;
	double perturb, cell_area;
} tissue_cfg;

static const char *const lattices[] = {"hexagonal", NULL};

static const vm_param tissue_params[] = {
	{"lattice", VM_PARAM_STRING, offsetof(tissue_cfg, lattice), NULL, 0, 0,
	 "build a lattice (hexagonal); give this or 'state'", lattices, VM_PARAM_OPTIONAL},
	{"state", VM_PARAM_STRING, offsetof(tissue_cfg, state), NULL, 0, 0,
	 "start from this state file (relative to the YAML file)", NULL, VM_PARAM_OPTIONAL},
	{"cells", VM_PARAM_TYPED, offsetof(tissue_cfg, cells), NULL, 1, 100000,
	 "[Nx, Ny]: cells along x and rows across", NULL, VM_PARAM_OPTIONAL},
	{"perturb", VM_PARAM_DOUBLE, offsetof(tissue_cfg, perturb), "0.1", 0, 1,
	 "largest random displacement of each free vertex at the start", NULL, 0},
	{"cell_area", VM_PARAM_DOUBLE, offsetof(tissue_cfg, cell_area), "1", 1e-6, 1e6,
	 "area of each hexagon of the lattice (A0)", NULL, 0},
};

typedef struct stage_cfg {
	char name[VM_STRING_MAX];
	double until, duration;
} stage_cfg;

static const vm_param stage_params[] = {
	{"name", VM_PARAM_STRING, offsetof(stage_cfg, name), NULL, 0, 0, "stage name", NULL,
	 VM_PARAM_OPTIONAL},
	{"until", VM_PARAM_DOUBLE, offsetof(stage_cfg, until), NULL, 0, 1e12,
	 "absolute time at which the stage ends", NULL, VM_PARAM_OPTIONAL},
	{"duration", VM_PARAM_DOUBLE, offsetof(stage_cfg, duration), NULL, 0, 1e12,
	 "length of the stage (instead of until)", NULL, VM_PARAM_OPTIONAL},
};

static const vm_param t1_params[] = {
	{"enabled", VM_PARAM_BOOL, offsetof(vm_t1_opts, enabled), "true", 0, 0,
	 "perform T1 transitions", NULL, 0},
	{"threshold", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, threshold), "0.01", 1e-9, 10,
	 "a junction shorter than this undergoes a T1", NULL, 0},
	{"new_length", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, new_length), "0.011", 1e-9, 10,
	 "length of the junction a T1 creates", NULL, 0},
	{"skin", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, skin), "0.05", 0, 10,
	 "T1 tests only junctions shorter than threshold + 2 skin until a vertex has moved by "
	 "skin (the same T1s, fewer tests); 0 tests every junction at every step", NULL, 0},
	{"log", VM_PARAM_BOOL, offsetof(vm_t1_opts, log), "false", 0, 0,
	 "write every T1 (time, cells) to t1.csv", NULL, 0},
};

static const vm_param obs_common[] = {
	{"every", VM_PARAM_INT, offsetof(vm_slot, every), "100", 1, 1e15,
	 "sample every N steps (and at the end)", NULL, 0},
	{"interval", VM_PARAM_DOUBLE, offsetof(vm_slot, interval), NULL, 1e-12, 1e15,
	 "sample every this much time instead (a whole number of steps)", NULL,
	 VM_PARAM_OPTIONAL},
};
#define N_OBS_COMMON 2

/* window: STAGE | [t0, t1] | {stage: S, from: a, to: b} | {stage: S, last: L} */
static int parse_window(vm_diag *d, const vm_node *w, const char *path, vm_window *out)
{
	char where[512];
	vm_node_where(w, where, sizeof where);
	memset(out, 0, sizeof *out);
	out->b = NAN;
	if (w->type == VM_N_SCALAR) {
		out->kind = 1;
		snprintf(out->stage, sizeof out->stage, "%s", w->text);
		return 0;
	}
	char *end;
	if (w->type == VM_N_SEQ && w->nkid == 2 && w->kid[0]->type == VM_N_SCALAR &&
	    w->kid[1]->type == VM_N_SCALAR) {
		out->kind = 2;
		out->a = strtod(w->kid[0]->text, &end);
		int bad = *end != 0;
		out->b = strtod(w->kid[1]->text, &end);
		bad |= *end != 0;
		if (!bad && out->b > out->a)
			return 0;
	} else if (w->type == VM_N_MAP) {
		const vm_node *st = vm_map_get(w, "stage"), *fr = vm_map_get(w, "from"),
			      *to = vm_map_get(w, "to"), *la = vm_map_get(w, "last");
		int bad = !st || st->type != VM_N_SCALAR || (la && (fr || to)) ||
			  w->nkid != 1 + !!fr + !!to + !!la;
		if (!bad) {
			out->kind = 3;
			snprintf(out->stage, sizeof out->stage, "%s", st->text);
			if (la && la->type == VM_N_SCALAR) {
				out->a = -strtod(la->text, &end);
				bad |= *end || !(out->a < 0);
			}
			if (fr && fr->type == VM_N_SCALAR) {
				out->a = strtod(fr->text, &end);
				bad |= *end || out->a < 0;
			}
			if (to && to->type == VM_N_SCALAR) {
				out->b = strtod(to->text, &end);
				bad |= *end || !(out->b > out->a);
			}
			if (!bad)
				return 0;
		}
	}
	vm_diag_add(d, "%s: error: %s.window: expected a stage name, [t_start, t_end], {stage: "
		    "NAME, from: T, to: T} (times from the stage's start) or {stage: NAME, last: "
		    "T}", where, path);
	return 1;
}

static int resolve_window(vm_diag *d, vm_pipeline *pl, vm_slot *s)
{
	vm_window *w = &s->window;
	w->t0 = -INFINITY;
	w->t1 = INFINITY;
	if (w->kind == 0)
		return 0;
	if (w->kind == 2) {
		w->t0 = w->a;
		w->t1 = w->b;
		return 0;
	}
	double start = 0;
	for (int k = 0; k < pl->nstages; k++) {
		if (!strcmp(pl->stages[k].name, w->stage)) {
			double end = pl->stages[k].until;
			if (w->kind == 1) {
				w->t0 = start;
				w->t1 = end;
			} else if (w->a < 0) {
				w->t0 = end + w->a;
				w->t1 = end;
			} else {
				w->t0 = start + w->a;
				w->t1 = isnan(w->b) ? end : start + w->b;
			}
			return 0;
		}
		start = pl->stages[k].until;
	}
	char names[1024] = "";
	for (int k = 0; k < pl->nstages; k++)
		snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", k ? ", " : "",
			 pl->stages[k].name);
	vm_diag_add(d, "%s: error: %s.window: no stage named '%s' (stages: %s)", s->where, s->path,
		    w->stage, names);
	return 1;
}

static const vm_param integ_common[] = {
	{"dt", VM_PARAM_DOUBLE, offsetof(vm_slot, dt), "0.01", 1e-12, 1e6, "time step", NULL, 0},
};

static void slot_free(vm_slot *s)
{
	free(s->cfg);
	free(s->canon);
	memset(s, 0, sizeof *s);
}

static void stage_free(vm_stage *st)
{
	slot_free(&st->boundary);
	slot_free(&st->dissipation);
	slot_free(&st->integrator);
	for (int i = 0; i < st->nforces; i++)
		slot_free(&st->forces[i]);
	for (int i = 0; i < st->nobservers; i++)
		slot_free(&st->observers[i]);
	free(st->forces);
	free(st->observers);
}

void vm_pipeline_free(vm_pipeline *pl)
{
	if (!pl)
		return;
	for (int i = 0; i < pl->nstages; i++)
		stage_free(&pl->stages[i]);
	free(pl->stages);
	vm_node_free(pl->root);
	free(pl->file);
	free(pl);
}

/* Fill one plugin slot from map (at key path). */
static int fill_slot(vm_pipeline *pl, vm_diag *d, vm_node *map, const char *path, vm_kind want,
		     vm_slot *s)
{
	char where[512], err[2048];
	vm_node_where(map, where, sizeof where);
	snprintf(s->path, sizeof s->path, "%s", path);
	snprintf(s->where, sizeof s->where, "%s", where);
	if (map->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: %s: expected a mapping {plugin: NAME, ...}, got %s", where,
			    path, vm_node_type_name(map->type));
		return 1;
	}
	vm_node *pn = vm_map_get(map, "plugin");
	if (!pn || pn->type != VM_N_SCALAR) {
		vm_diag_add(d, "%s: error: %s: missing 'plugin: NAME' (a %s plugin)", where, path,
			    vm_kind_name(want));
		return 1;
	}
	const vm_plugin *p;
	if (vm_registry_get(pl->reg, pn->text, &p, NULL, err, sizeof err)) {
		vm_node_where(pn, where, sizeof where);
		vm_diag_add(d, "%s: error: %s.plugin: %s", where, path, err);
		return 1;
	}
	/* the forces list takes energies (conservative) and forces (active) alike */
	if (p->kind != want && !(want == VM_KIND_ENERGY && p->kind == VM_KIND_FORCE)) {
		vm_node_where(pn, where, sizeof where);
		vm_diag_add(d, "%s: error: %s.plugin: '%s' is a %s plugin; expected a%s %s plugin",
			    where, path, p->name, vm_kind_name(p->kind),
			    want == VM_KIND_ENERGY || want == VM_KIND_OBSERVER || want == VM_KIND_INTEGRATOR ? "n" : "",
			    want == VM_KIND_ENERGY ? "energy or force" : vm_kind_name(want));
		return 1;
	}
	s->p = p;
	s->cfg = calloc(1, p->config_size ? p->config_size : 1);
	const char *skip[128] = {"plugin", NULL};
	int ns = 1;
	const vm_param *common = want == VM_KIND_OBSERVER     ? obs_common
				 : want == VM_KIND_INTEGRATOR ? integ_common
							      : NULL;
	int ncommon = want == VM_KIND_OBSERVER ? N_OBS_COMMON : 1;
	for (int i = 0; common && i < ncommon; i++)
		skip[ns++] = common[i].name;
	if (want == VM_KIND_OBSERVER)
		skip[ns++] = "window";
	skip[ns] = NULL;
	int nerr = vm_schema_fill(d, map, path, p->params, p->nparams, s->cfg, skip);
	if (common) {
		const char *skip2[130] = {"plugin", "window", NULL};
		int n2 = 2;
		for (int i = 0; i < p->nparams && n2 < 128; i++)
			skip2[n2++] = p->params[i].name;
		skip2[n2] = NULL;
		nerr += vm_schema_fill(d, map, path, common, ncommon, s, skip2);
	}
	if (want == VM_KIND_OBSERVER) {
		vm_node *w = vm_map_get(map, "window");
		s->window.t0 = -INFINITY;
		s->window.t1 = INFINITY;
		if (w)
			nerr += parse_window(d, w, path, &s->window);
	}
	if (!nerr && p->check && p->check(s->cfg, err, sizeof err)) {
		vm_diag_add(d, "%s: error: %s (plugin %s): %s", s->where, path, p->name, err);
		nerr++;
	}
	s->canon = vm_node_flow(map);
	return nerr;
}

static int fill_list(vm_pipeline *pl, vm_diag *d, vm_node *root, const char *key, vm_kind want,
		     vm_slot **out, int *n, int required)
{
	vm_node *seq = vm_map_get(root, key);
	char where[512];
	if (!seq) {
		if (required) {
			vm_diag_add(d, "%s: error: missing section '%s' (a list of %s plugins)",
				    root->file, key, vm_kind_name(want));
			return 1;
		}
		vm_node *empty = vm_node_new_scalar("", root->file, 0, 0);
		empty->type = VM_N_SEQ;
		free(empty->text);
		empty->text = NULL;
		vm_map_set(root, key, empty);
		*n = 0;
		return 0;
	}
	if (seq->type != VM_N_SEQ) {
		vm_node_where(seq, where, sizeof where);
		vm_diag_add(d, "%s: error: %s: expected a list of %s plugins, got %s", where, key,
			    vm_kind_name(want), vm_node_type_name(seq->type));
		return 1;
	}
	*n = seq->nkid;
	*out = calloc(seq->nkid ? seq->nkid : 1, sizeof(vm_slot));
	int nerr = 0;
	for (int i = 0; i < seq->nkid; i++) {
		char path[64];
		snprintf(path, sizeof path, "%s[%d]", key, i);
		nerr += fill_slot(pl, d, seq->kid[i], path, want, &(*out)[i]);
	}
	return nerr;
}

static int fill_one(vm_pipeline *pl, vm_diag *d, vm_node *root, const char *key, vm_kind want,
		    vm_slot *s)
{
	vm_node *m = vm_map_get(root, key);
	if (!m) {
		vm_diag_add(d, "%s: error: missing section '%s' (a %s plugin: {plugin: NAME, ...})",
			    root->file, key, vm_kind_name(want));
		return 1;
	}
	return fill_slot(pl, d, m, key, want, s);
}

/* Validate the plugin sections of tree into st. */
static int fill_stage(vm_pipeline *pl, vm_diag *d, vm_node *tree, vm_stage *st)
{
	int nerr = 0;
	nerr += fill_one(pl, d, tree, "boundary", VM_KIND_BOUNDARY, &st->boundary);
	nerr += fill_list(pl, d, tree, "forces", VM_KIND_ENERGY, &st->forces, &st->nforces, 1);
	nerr += fill_one(pl, d, tree, "dissipation", VM_KIND_DISSIPATION, &st->dissipation);
	nerr += fill_one(pl, d, tree, "integrator", VM_KIND_INTEGRATOR, &st->integrator);
	nerr += fill_list(pl, d, tree, "observers", VM_KIND_OBSERVER, &st->observers,
			  &st->nobservers, 0);
	vm_node *t1 = vm_map_get(tree, "t1");
	if (!t1) {
		t1 = vm_node_new_scalar("", tree->file, 0, 0);
		t1->type = VM_N_MAP;
		free(t1->text);
		t1->text = NULL;
		vm_map_set(tree, "t1", t1);
	}
	if (t1->type != VM_N_MAP) {
		char where[512];
		vm_node_where(t1, where, sizeof where);
		vm_diag_add(d, "%s: error: t1: expected a mapping", where);
		nerr++;
	} else {
		nerr += vm_schema_fill(d, t1, "t1", t1_params, VM_NPARAMS(t1_params), &st->t1,
				       NULL);
	}
	return nerr;
}

static int apply_set(vm_node *root, const char *file, const char *set, vm_diag *d)
{
	const char *eq = strchr(set, '=');
	if (!eq || eq == set) {
		vm_diag_add(d, "--set %s: error: expected key.path=value", set);
		return 1;
	}
	char path[512];
	snprintf(path, sizeof path, "%.*s", (int)(eq - set), set);
	vm_node *val = vm_node_parse("--set", eq + 1, d);
	if (!val)
		return 1;
	char err[1024];
	if (vm_node_set_path(root, path, val, err, sizeof err)) {
		vm_diag_add(d, "--set %s: error: %s (in %s)", set, err, file);
		return 1;
	}
	return 0;
}

vm_pipeline *vm_pipeline_load(const char *file, const char *const *sets, int nsets,
			      vm_registry *reg, vm_diag *d)
{
	return vm_pipeline_load_text(file, NULL, sets, nsets, reg, d);
}

vm_pipeline *vm_pipeline_load_text(const char *file, const char *text, const char *const *sets,
				   int nsets, vm_registry *reg, vm_diag *d)
{
	int d0 = d->n;
	vm_node *root = vm_node_parse(file, text, d);
	if (!root)
		return NULL;
	char where[512];
	if (root->type != VM_N_MAP) {
		vm_diag_add(d, "%s:%d:%d: error: the pipeline must be a mapping of sections", file,
			    root->line, root->col);
		vm_node_free(root);
		return NULL;
	}
	for (int i = 0; i < nsets; i++)
		apply_set(root, file, sets[i], d);
	if (d->n > d0) {
		vm_node_free(root);
		return NULL;
	}
	vm_pipeline *pl = calloc(1, sizeof *pl);
	pl->file = strdup(file);
	pl->root = root;
	pl->reg = reg;

	top_cfg top;
	vm_schema_fill(d, root, "", top_params, VM_NPARAMS(top_params), &top, top_sections);
	pl->seed = top.seed;
	const char *secs[2] = {"checkpoint", "watchdog"};
	for (int k = 0; k < 2; k++)
		if (!vm_map_get(root, secs[k])) {
			vm_node *e = vm_node_new_scalar("", file, 0, 0);
			e->type = VM_N_MAP;
			free(e->text);
			e->text = NULL;
			vm_map_set(root, secs[k], e);
		}
	vm_node *wd = vm_map_get(root, "watchdog");
	if (wd->type != VM_N_MAP) {
		vm_node_where(wd, where, sizeof where);
		vm_diag_add(d, "%s: error: watchdog: expected a mapping {every: N}", where);
	} else {
		vm_schema_fill(d, wd, "watchdog", watchdog_params, VM_NPARAMS(watchdog_params),
			       &pl->watchdog, NULL);
	}
	vm_node *ck = vm_map_get(root, "checkpoint");
	if (!ck) {
		ck = vm_node_new_scalar("", file, 0, 0);
		ck->type = VM_N_MAP;
		free(ck->text);
		ck->text = NULL;
		vm_map_set(root, "checkpoint", ck);
	}
	if (ck->type != VM_N_MAP) {
		vm_node_where(ck, where, sizeof where);
		vm_diag_add(d, "%s: error: checkpoint: expected a mapping {every: N, minutes: M}",
			    where);
	} else {
		vm_schema_fill(d, ck, "checkpoint", ckpt_params, VM_NPARAMS(ckpt_params), &pl->ckpt,
			       NULL);
	}
	snprintf(pl->output, sizeof pl->output, "%s", top.output);

	/* tissue */
	vm_node *tn = vm_map_get(root, "tissue");
	if (!tn || tn->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: missing section 'tissue' ({lattice: hexagonal, cells: "
			    "[Nx, Ny]} or {state: FILE.json})", file);
	} else {
		tissue_cfg tc;
		if (!vm_schema_fill(d, tn, "tissue", tissue_params, VM_NPARAMS(tissue_params), &tc,
				    NULL)) {
			vm_node_where(tn, where, sizeof where);
			if (!!tc.lattice[0] == !!tc.state[0]) {
				vm_diag_add(d, "%s: error: tissue: give exactly one of 'lattice' and "
					    "'state'", where);
			} else if (tc.state[0]) {
				pl->tissue.from_state = 1;
				char *dup = strdup(file);
				if (tc.state[0] == '/')
					snprintf(pl->tissue.state, sizeof pl->tissue.state, "%s",
						 tc.state);
				else
					snprintf(pl->tissue.state, sizeof pl->tissue.state, "%s/%s",
						 dirname(dup), tc.state);
				free(dup);
			} else if (tc.cells.n != 2 || tc.cells.v[0] != floor(tc.cells.v[0]) ||
				   tc.cells.v[1] != floor(tc.cells.v[1])) {
				vm_node *cn = vm_map_get(tn, "cells");
				if (cn)
					vm_node_where(cn, where, sizeof where);
				vm_diag_add(d, "%s: error: tissue.cells: expected [Nx, Ny], two "
					    "whole numbers", where);
			} else {
				pl->tissue.nx = (int)tc.cells.v[0];
				pl->tissue.ny = (int)tc.cells.v[1];
			}
			pl->tissue.perturb = tc.perturb;
			pl->tissue.cell_area = tc.cell_area;
		}
	}

	/* stages: validate the base tree once, then each stage's overridden copy */
	vm_stage base = {0};
	int nerr = fill_stage(pl, d, root, &base);
	vm_node *sn = vm_map_get(root, "stages");
	if (!sn || sn->type != VM_N_SEQ || !sn->nkid) {
		vm_diag_add(d, "%s: error: missing section 'stages' (a list like [{name: run, "
			    "until: 1000}])", file);
		nerr++;
	}
	if (nerr || d->n > d0) {
		stage_free(&base);
		vm_pipeline_free(pl);
		return NULL;
	}
	pl->nstages = sn->nkid;
	pl->stages = calloc(sn->nkid, sizeof(vm_stage));
	double prev = 0;
	for (int s = 0; s < sn->nkid; s++) {
		vm_node *st = sn->kid[s];
		vm_stage *S = &pl->stages[s];
		char path[64];
		snprintf(path, sizeof path, "stages[%d]", s);
		vm_node_where(st, where, sizeof where);
		if (st->type != VM_N_MAP) {
			vm_diag_add(d, "%s: error: %s: expected a mapping {name: .., until: ..}",
				    where, path);
			continue;
		}
		static const char *const skip_set[] = {"set", NULL};
		stage_cfg sc;
		if (vm_schema_fill(d, st, path, stage_params, VM_NPARAMS(stage_params), &sc,
				   skip_set))
			continue;
		if (!sc.name[0])
			snprintf(sc.name, sizeof sc.name, "stage%d", s);
		snprintf(S->name, sizeof S->name, "%s", sc.name);
		if (isnan(sc.until) == isnan(sc.duration)) {
			vm_diag_add(d, "%s: error: %s: give exactly one of 'until' and 'duration'",
				    where, path);
			continue;
		}
		S->until = isnan(sc.until) ? prev + sc.duration : sc.until;
		if (S->until <= prev && !(s == 0 && S->until == 0)) {
			vm_diag_add(d, "%s: error: %s: ends at t = %g, not after the previous stage "
				    "(t = %g)", where, path, S->until, prev);
			continue;
		}
		prev = S->until;
		vm_node *set = vm_map_get(st, "set");
		if (!set) {
			vm_node *copy = vm_node_clone(root);
			fill_stage(pl, d, copy, S);
			vm_node_free(copy);
			continue;
		}
		if (set->type != VM_N_MAP) {
			vm_node_where(set, where, sizeof where);
			vm_diag_add(d, "%s: error: %s.set: expected a mapping of key.path: value",
				    where, path);
			continue;
		}
		vm_node *copy = vm_node_clone(root);
		int bad = 0;
		for (int k = 0; k < set->nkid; k++) {
			char err[1024];
			if (!strncmp(set->kid[k]->key, "stages", 6) ||
			    !strncmp(set->kid[k]->key, "tissue", 6)) {
				vm_node_where(set->kid[k], where, sizeof where);
				vm_diag_add(d, "%s: error: %s.set.%s: a stage can change plugins and "
					    "their parameters, not the tissue or the stages", where,
					    path, set->kid[k]->key);
				bad = 1;
				continue;
			}
			if (vm_node_set_path(copy, set->kid[k]->key, vm_node_clone(set->kid[k]),
					     err, sizeof err)) {
				vm_node_where(set->kid[k], where, sizeof where);
				vm_diag_add(d, "%s: error: %s.set: %s", where, path, err);
				bad = 1;
			}
		}
		if (!bad) {
			fill_stage(pl, d, copy, S);
			if (S->boundary.canon && base.boundary.canon &&
			    strcmp(S->boundary.canon, base.boundary.canon))
				vm_diag_add(d, "%s: error: %s.set: the boundary cannot change between "
					    "stages", where, path);
		}
		vm_node_free(copy);
	}
	stage_free(&base);
	for (int k = 0; k < pl->nstages && d->n == d0; k++) {
		vm_stage *S = &pl->stages[k];
		for (int i = 0; i < S->nobservers; i++) {
			vm_slot *o = &S->observers[i];
			resolve_window(d, pl, o);
			if (!isnan(o->interval)) {
				double n = o->interval / S->integrator.dt;
				if (fabs(n - nearbyint(n)) > 1e-9 * n || nearbyint(n) < 1)
					vm_diag_add(d, "%s: error: %s.interval: %g is not a whole number "
						    "of steps of dt = %g", o->where, o->path,
						    o->interval, S->integrator.dt);
				o->every = (long)nearbyint(n);
			}
		}
	}
	if (d->n > d0) {
		vm_pipeline_free(pl);
		return NULL;
	}
	return pl;
}

void vm_pipeline_emit_resolved(const vm_pipeline *pl, FILE *f)
{
	fprintf(f, "# resolved pipeline of %s: every default filled in\n", pl->file);
	vm_node_emit(f, pl->root, 0);
}

int vm_pipeline_write_resolved(const vm_pipeline *pl, const char *path)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return VM_EIO;
	vm_pipeline_emit_resolved(pl, f);
	return fclose(f) ? VM_EIO : VM_OK;
}

static void describe_table(FILE *f, const char *title, const char *intro, const vm_param *p,
			   int n)
{
	fprintf(f, "### `%s`\n\n%s\n\n| key | type | default | range | meaning |\n"
		   "|---|---|---|---|---|\n", title, intro);
	for (int i = 0; i < n; i++) {
		const vm_param *q = &p[i];
		const char *type = q->type == VM_PARAM_DOUBLE   ? "number"
				   : q->type == VM_PARAM_INT    ? "integer"
				   : q->type == VM_PARAM_BOOL   ? "boolean"
				   : q->type == VM_PARAM_STRING ? "string"
								: "list of numbers";
		char range[128] = "";
		if (q->type == VM_PARAM_DOUBLE || q->type == VM_PARAM_INT ||
		    q->type == VM_PARAM_TYPED)
			snprintf(range, sizeof range, "%g .. %g", q->min, q->max);
		else if (q->choices)
			for (const char *const *c = q->choices; *c; c++)
				snprintf(range + strlen(range), sizeof range - strlen(range), "%s%s",
					 c == q->choices ? "" : ", ", *c);
		fprintf(f, "| `%s` | %s | %s | %s | %s |\n", q->name, type,
			q->def ? q->def : (q->flags & VM_PARAM_OPTIONAL) ? "(optional)" : "(required)",
			range, q->doc);
	}
	fputc('\n', f);
}

void vm_pipeline_describe(FILE *f)
{
	fputs("## Pipeline sections\n\n"
	      "A pipeline file is a YAML mapping with these sections. `boundary`, `dissipation` "
	      "and `integrator` are one plugin each (`{plugin: NAME, ...parameters}`); `forces` "
	      "and `observers` are lists of them. Every key is checked: unknown keys, wrong "
	      "types, values out of range and missing required values are errors with "
	      "file:line:column. `vmflow run --set a.b=VALUE` overrides any value (VALUE is "
	      "YAML: `--set tissue.cells=[24,10]`, `--set dissipation={plugin: internal}`). The "
	      "resolved file, every default filled in, is written to "
	      "`DIR/pipeline.resolved.yaml`.\n\n", f);
	describe_table(f, "top level", "Besides the sections below:", top_params,
		       VM_NPARAMS(top_params));
	describe_table(f, "tissue", "The starting tissue: a lattice or a state file (exactly one).",
		       tissue_params, VM_NPARAMS(tissue_params));
	describe_table(f, "stages[]",
		       "A run is a list of stages, each ending at `until` (absolute time) or after "
		       "`duration`. `set: {key.path: value, ...}` overrides the base file for that "
		       "stage only (stages do not inherit each other's overrides); plugins whose "
		       "resolved parameters change are restarted at the stage boundary, the others "
		       "keep their state. The boundary and the tissue cannot change.",
		       stage_params, VM_NPARAMS(stage_params));
	describe_table(f, "t1", "T1 transitions (SPEC section 4). Junctions with a fixed vertex "
				"never undergo one; boundary plugins may veto others.",
		       t1_params, VM_NPARAMS(t1_params));
	describe_table(f, "checkpoint",
		       "The whole run state is written atomically to DIR/checkpoint (and the "
		       "outputs flushed) on this schedule, on Ctrl-C or SIGTERM and at the end; "
		       "`vmflow run --resume DIR` continues bit for bit.",
		       ckpt_params, VM_NPARAMS(ckpt_params));
	describe_table(f, "watchdog",
		       "Every `every` steps, and before each checkpoint: every coordinate finite, "
		       "every cell of positive area and not self-intersecting, the total area "
		       "unchanged. A defect stops the run with the step, time, cell and vertex, "
		       "and DIR/state_last_good.json holds the last sound state.",
		       watchdog_params, VM_NPARAMS(watchdog_params));
	describe_table(f, "observers[]",
		       "Every observer also takes these, and `window`: when it samples: a stage "
		       "name, `[t_start, t_end]`, `{stage: NAME, from: T, to: T}` (times from the "
		       "stage's start) or `{stage: NAME, last: T}`. Without a window an observer "
		       "samples the whole run, at t = 0 and at the end too.",
		       obs_common, N_OBS_COMMON);
	describe_table(f, "integrator", "Every integrator also takes:", integ_common, 1);
}
