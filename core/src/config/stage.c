/* One stage's plugins: each section of the (stage's copy of the) pipeline becomes a slot,
 * a plugin found by name with its config filled from its parameter table, and the core's
 * own keys of that kind of slot (an observer's every, interval and window, an
 * integrator's dt) filled beside it in the same pass. */
#include <stdlib.h>
#include <string.h>

#include "pipeline_parts.h"

static const vm_param obs_common[] = {
	{"every", VM_PARAM_INT, offsetof(vm_slot, every), "100", 1, 1e15,
	 "sample every N steps (and at the end)", NULL, 0},
	{"interval", VM_PARAM_DOUBLE, offsetof(vm_slot, interval), NULL, 1e-12, 1e15,
	 "sample every this much time instead (a whole number of steps)", NULL,
	 VM_PARAM_OPTIONAL},
};

static const vm_param integ_common[] = {
	{"dt", VM_PARAM_DOUBLE, offsetof(vm_slot, dt), "0.01", 1e-12, 1e6, "time step", NULL, 0},
};

static const vm_param t1_params[] = {
	{"enabled", VM_PARAM_BOOL, offsetof(vm_t1_opts, enabled), "true", 0, 0,
	 "perform T1 transitions", NULL, 0},
	{"threshold", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, threshold), "0.01", 1e-9, 10,
	 "a junction shorter than this undergoes a T1", NULL, 0},
	{"new_length", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, new_length), "0.011", 1e-9, 10,
	 "length of the junction a T1 creates", NULL, 0},
	{"turnover", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, turnover), "0.5", 0, 10,
	 "a junction shorter than this whose cell's junctions on either side of it cross (it "
	 "swung across a neighbour before getting shorter than threshold) undergoes its T1; "
	 "0: only threshold", NULL, 0},
	{"skin", VM_PARAM_DOUBLE, offsetof(vm_t1_opts, skin), "0.05", 0, 10,
	 "T1 tests only junctions shorter than threshold + 2 skin until a vertex has moved by "
	 "skin (the same T1s, fewer tests); 0 tests every junction at every step, as a box "
	 "with a periodic side under 8 always does", NULL, 0},
	{"log", VM_PARAM_BOOL, offsetof(vm_t1_opts, log), "false", 0, 0,
	 "write every T1 (time, cells) to t1.csv", NULL, 0},
};

const vm_param *vm_slot_common(vm_kind k, int *n)
{
	*n = k == VM_KIND_OBSERVER ? VM_NPARAMS(obs_common)
	     : k == VM_KIND_INTEGRATOR ? VM_NPARAMS(integ_common)
					: 0;
	return k == VM_KIND_OBSERVER ? obs_common : k == VM_KIND_INTEGRATOR ? integ_common : NULL;
}

const vm_param *vm_t1_params(int *n)
{
	*n = VM_NPARAMS(t1_params);
	return t1_params;
}

vm_node *vm_node_new_map(const char *file)
{
	vm_node *e = vm_node_new_scalar("", file, 0, 0);
	if (!e)
		return NULL;
	e->type = VM_N_MAP;
	free(e->text);
	e->text = NULL;
	return e;
}

vm_node *vm_cfg_add_empty(vm_diag *d, vm_node *map, const char *key, int type, const char *what)
{
	vm_node *e = vm_node_new_map(map->file);
	if (e)
		e->type = type;
	if (vm_map_set(map, key, e)) { /* e is freed */
		vm_diag_add(d, "%s: error: out of memory for %s", map->file, what);
		return NULL;
	}
	return e;
}

static void slot_free(vm_slot *s)
{
	free(s->cfg);
	free(s->canon);
	memset(s, 0, sizeof *s);
}

void vm_stage_free(vm_stage *st)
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

/* The plugin map's `plugin: NAME`, loaded and of the kind the section wants (the forces
 * list takes energies and active forces alike); NULL after an error. */
/* "a" or "an" before a kind's name ("an integrator plugin") */
static const char *article(const char *w)
{
	return strchr("aeiou", w[0]) ? "an" : "a";
}

static const vm_plugin *slot_plugin(vm_pipeline *pl, vm_diag *d, const vm_node *map,
				    const char *path, vm_kind want)
{
	char where[512], err[2048];
	vm_node_where(map, where, sizeof where);
	if (map->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: %s: expected a mapping {plugin: NAME, ...}, got %s", where,
			    path, vm_node_type_name(map->type));
		return NULL;
	}
	const vm_node *pn = vm_map_get(map, "plugin");
	if (!pn || pn->type != VM_N_SCALAR) {
		vm_diag_add(d, "%s: error: %s: missing 'plugin: NAME' (%s %s plugin)", where, path,
			    article(vm_kind_name(want)), vm_kind_name(want));
		return NULL;
	}
	vm_node_where(pn, where, sizeof where);
	const vm_plugin *p;
	if (vm_registry_get(pl->reg, pn->text, &p, NULL, err, sizeof err)) {
		vm_diag_add(d, "%s: error: %s.plugin: %s", where, path, err);
		return NULL;
	}
	if (p->kind != want && !(want == VM_KIND_ENERGY && p->kind == VM_KIND_FORCE)) {
		const char *w = want == VM_KIND_ENERGY ? "energy or force" : vm_kind_name(want);
		vm_diag_add(d, "%s: error: %s.plugin: '%s' is a %s plugin; expected %s %s plugin",
			    where, path, p->name, vm_kind_name(p->kind), article(w), w);
		return NULL;
	}
	return p;
}

/* Fill slot s from the plugin map at key path. */
static int fill_slot(vm_pipeline *pl, vm_diag *d, vm_node *map, const char *path, vm_kind want,
		     vm_slot *s)
{
	char where[512], err[2048];
	snprintf(s->path, sizeof s->path, "%s", path);
	vm_node_where(map, s->where, sizeof s->where);
	const vm_plugin *p = slot_plugin(pl, d, map, path, want);
	if (!p)
		return 1;
	s->p = p;
	s->cfg = calloc(1, p->config_size ? p->config_size : 1);
	if (!s->cfg) {
		vm_diag_add(d, "%s: error: %s: out of memory for the config of plugin %s", s->where,
			    path, p->name);
		return 1;
	}
	s->window.t0 = -INFINITY;
	s->window.t1 = INFINITY;
	int nerr = 0, ncommon;
	const vm_param *common = vm_slot_common(want, &ncommon);
	const vm_node *ev = vm_map_get(map, "every"), *iv = vm_map_get(map, "interval");
	if (want == VM_KIND_OBSERVER && iv && !ev) {
		/* every is derived from the interval once the stages are known, and is not
		 * written into the resolved file, which must load again as it is */
		common++;
		ncommon--;
	}
	/* both written by the user (a default has no line: stages re-validate filled trees) */
	if (ev && iv && ev->line > 0 && iv->line > 0) {
		vm_node_where_key(iv, where, sizeof where);
		vm_diag_add(d, "%s: error: %s: give one of 'every' (steps) and 'interval' (time), "
			    "not both", where, path);
		nerr++;
	}
	/* keys filled here but not through a table: the plugin's name, an observer's window */
	static const char *const obs_keys[] = {"plugin", "window", NULL}, *const keys[] = {
		"plugin", NULL};
	vm_schema parts[2] = {{p->params, p->nparams, s->cfg}, {common, ncommon, s}};
	nerr += vm_schema_fill_parts(d, map, path, parts, 2,
				     want == VM_KIND_OBSERVER ? obs_keys : keys);
	const vm_node *w = want == VM_KIND_OBSERVER ? vm_map_get(map, "window") : NULL;
	if (w)
		nerr += vm_window_parse(d, w, path, &s->window);
	if (!nerr && vm_plugin_check(p, s->cfg, err, sizeof err)) {
		vm_diag_add(d, "%s: error: %s (plugin %s): %s", s->where, path, p->name, err);
		nerr++;
	}
	/* the stages compare their plugins by it: without it they could not */
	if (!(s->canon = vm_node_flow(map))) {
		vm_diag_add(d, "%s: error: %s: out of memory", s->where, path);
		nerr++;
	}
	return nerr;
}

/* A section holding a list of plugins (forces, observers); an absent optional one becomes
 * an empty list in the resolved file. */
static int fill_list(vm_pipeline *pl, vm_diag *d, vm_node *root, const char *key, vm_kind want,
		     vm_slot **out, int *n, int required)
{
	vm_node *seq = vm_map_get(root, key);
	char where[512];
	*n = 0;
	if (!seq && required) {
		vm_diag_add(d, "%s: error: missing section '%s' (a list of %s plugins)", root->file,
			    key, vm_kind_name(want));
		return 1;
	}
	if (!seq) /* an empty list in the resolved file */
		return vm_cfg_add_empty(d, root, key, VM_N_SEQ, key) ? 0 : 1;
	vm_node_where(seq, where, sizeof where);
	if (seq->type != VM_N_SEQ) {
		vm_diag_add(d, "%s: error: %s: expected a list of %s plugins, got %s", where, key,
			    vm_kind_name(want), vm_node_type_name(seq->type));
		return 1;
	}
	if (seq->nkid > VM_MAX_PLUGINS) { /* every stage validates every plugin again */
		vm_diag_add(d, "%s: error: %s: %d plugins; at most %d", where, key, seq->nkid,
			    VM_MAX_PLUGINS);
		return 1;
	}
	*out = calloc(seq->nkid ? seq->nkid : 1, sizeof(vm_slot));
	if (!*out) {
		vm_diag_add(d, "%s: error: %s: out of memory for %d plugins", where, key, seq->nkid);
		return 1;
	}
	*n = seq->nkid;
	int nerr = 0;
	for (int i = 0; i < seq->nkid; i++) {
		char path[64];
		snprintf(path, sizeof path, "%s[%d]", key, i);
		nerr += fill_slot(pl, d, seq->kid[i], path, want, &(*out)[i]);
	}
	return nerr;
}

/* A section holding one plugin (boundary, dissipation, integrator). */
static int fill_one(vm_pipeline *pl, vm_diag *d, vm_node *root, const char *key, vm_kind want,
		    vm_slot *s)
{
	vm_node *m = vm_map_get(root, key);
	if (m)
		return fill_slot(pl, d, m, key, want, s);
	vm_diag_add(d, "%s: error: missing section '%s' (%s %s plugin: {plugin: NAME, ...})",
		    root->file, key, article(vm_kind_name(want)), vm_kind_name(want));
	return 1;
}

/* A stochastic force draws one increment per step and every stage of the step sees it:
 * an adaptive integrator, which rejects and retries steps and reuses a step's last
 * evaluation as the next one's first, would mix one step's noise into another's and
 * weigh it by a trial step it then refuses (docs/stochastic.md). Each side is named at
 * its 'plugin:' key in tree, which is where a stage's set put it if it did. */
static int stochastic_ok(vm_diag *d, vm_node *tree, const vm_stage *st)
{
	const vm_plugin *ip = st->integrator.p;
	if (!ip || !(ip->flags & VM_PLUGIN_ADAPTIVE))
		return 0;
	char iw[512], fw[512];
	const vm_node *im = vm_map_get(tree, "integrator"), *fs = vm_map_get(tree, "forces");
	const vm_node *ipn = im ? vm_map_get(im, "plugin") : NULL;
	snprintf(iw, sizeof iw, "%s", st->integrator.where);
	if (ipn)
		vm_node_where(ipn, iw, sizeof iw);
	int nerr = 0;
	for (int i = 0; i < st->nforces; i++) {
		const vm_plugin *p = st->forces[i].p;
		if (!p || !(p->flags & VM_PLUGIN_STOCHASTIC))
			continue;
		const vm_node *fpn = fs && fs->type == VM_N_SEQ && i < fs->nkid
					     ? vm_map_get(fs->kid[i], "plugin")
					     : NULL;
		snprintf(fw, sizeof fw, "%s", st->forces[i].where);
		if (fpn)
			vm_node_where(fpn, fw, sizeof fw);
		vm_diag_add(d, "%s: error: integrator.plugin: %s adapts its step, which a "
			    "stochastic force cannot follow: %s (plugin %s, %s) draws noise once per "
			    "step; use a fixed-step integrator (euler, heun or rk4) with it", iw,
			    ip->name, st->forces[i].path, p->name, fw);
		nerr++;
	}
	return nerr;
}

int vm_stage_fill(vm_pipeline *pl, vm_diag *d, vm_node *tree, vm_stage *st)
{
	int nerr = fill_one(pl, d, tree, "boundary", VM_KIND_BOUNDARY, &st->boundary) +
		   fill_list(pl, d, tree, "forces", VM_KIND_ENERGY, &st->forces, &st->nforces, 1) +
		   fill_one(pl, d, tree, "dissipation", VM_KIND_DISSIPATION, &st->dissipation) +
		   fill_one(pl, d, tree, "integrator", VM_KIND_INTEGRATOR, &st->integrator) +
		   fill_list(pl, d, tree, "observers", VM_KIND_OBSERVER, &st->observers,
			     &st->nobservers, 0);
	nerr += stochastic_ok(d, tree, st);
	vm_node *t1 = vm_map_get(tree, "t1");
	if (!t1 && !(t1 = vm_cfg_add_empty(d, tree, "t1", VM_N_MAP, "the t1 section")))
		return nerr + 1;
	if (t1->type == VM_N_MAP)
		return nerr + vm_schema_fill(d, t1, "t1", t1_params, VM_NPARAMS(t1_params), &st->t1,
					     NULL);
	char where[512];
	vm_node_where(t1, where, sizeof where);
	vm_diag_add(d, "%s: error: t1: expected a mapping", where);
	return nerr + 1;
}
