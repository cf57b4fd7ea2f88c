/* The pipeline: a YAML file validated against the core's own tables and every plugin's
 * schema, one resolved plugin set per stage. Nothing runs and nothing is written unless
 * the whole file is valid. This file reads the run-wide sections (the top level, tissue,
 * checkpoint, watchdog) and the stages; stage.c fills a stage's plugins, window.c says
 * when observers sample. */
#include <libgen.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_parts.h"
#include "vmflow/lattice.h"

typedef struct top_cfg {
	long vmflow, seed, threads;
	char output[VM_STRING_MAX];
} top_cfg;

static const vm_param top_params[] = {
	{"vmflow", VM_PARAM_INT, offsetof(top_cfg, vmflow), NULL, 1, 1,
	 "pipeline format version (1)", NULL, 0},
	{"seed", VM_PARAM_INT, offsetof(top_cfg, seed), "1", 0, 9007199254740992.0,
	 "seed of the xoshiro256** generator (start perturbation, stochastic plugins)", NULL, 0},
	{"output", VM_PARAM_STRING, offsetof(top_cfg, output), NULL, 0, 0,
	 "output directory (default out/<file name>; -o overrides)", NULL, VM_PARAM_OPTIONAL},
	{"threads", VM_PARAM_INT, offsetof(top_cfg, threads), "1", 1, VM_THREADS_MAX,
	 "threads the run's steps use (`vmflow run --threads N` overrides); the results are "
	 "the same bit for bit for every number, and a checkpoint resumes with any", NULL, 0},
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
	long relax;
} tissue_cfg;

static const char *const lattices[] = {"hexagonal", "voronoi", NULL};

static const vm_param tissue_params[] = {
	{"lattice", VM_PARAM_STRING, offsetof(tissue_cfg, lattice), NULL, 0, 0,
	 "build a lattice (hexagonal, or voronoi: random cells); give this or 'state'",
	 lattices, VM_PARAM_OPTIONAL},
	{"state", VM_PARAM_STRING, offsetof(tissue_cfg, state), NULL, 0, 0,
	 "start from this state file (relative to the YAML file)", NULL, VM_PARAM_OPTIONAL},
	{"cells", VM_PARAM_TYPED, offsetof(tissue_cfg, cells), NULL, 1, 100000,
	 "[Nx, Ny]: cells along x and rows across", NULL, VM_PARAM_OPTIONAL},
	{"perturb", VM_PARAM_DOUBLE, offsetof(tissue_cfg, perturb), "0.1", 0, 1,
	 "largest random displacement of each free vertex at the start (lattice: voronoi: 0 "
	 "unless given)", NULL, 0},
	{"cell_area", VM_PARAM_DOUBLE, offsetof(tissue_cfg, cell_area), "1", 1e-6, 1e6,
	 "area of each hexagon of the lattice (A0; a Voronoi tissue's mean cell area)", NULL,
	 0},
	/* optional, not defaulted: a resolved pipeline without it stays the one that
	 * checkpoints written before it existed recorded, so they still resume */
	{"relax", VM_PARAM_INT, offsetof(tissue_cfg, relax), NULL, 0, 10000,
	 "lattice: voronoi: Lloyd iterations, each point to its cell's centroid (absent: 0)",
	 NULL, VM_PARAM_OPTIONAL},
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

/* ---- the run-wide sections ---- */

/* root's section key as a mapping: an absent one is added empty (to be filled with its
 * defaults); NULL, after an error at its place, when it is not a mapping. */
static vm_node *section(vm_diag *d, vm_node *root, const char *key, const char *shape)
{
	vm_node *n = vm_map_get(root, key);
	if (!n && !(n = vm_cfg_add_empty(d, root, key, VM_N_MAP, key)))
		return NULL;
	if (n->type == VM_N_MAP)
		return n;
	char where[512];
	vm_node_where(n, where, sizeof where);
	vm_diag_add(d, "%s: error: %s: expected a mapping %s", where, key, shape);
	return NULL;
}

/* ---- a top-level key that belongs in a section: its indentation was lost ---- */

static int table_has(const vm_param *p, int n, const char *key)
{
	for (int i = 0; i < n; i++)
		if (!strcmp(p[i].name, key))
			return 1;
	return 0;
}

/* The keys a top-level section takes: its own table, or the keys of its kind of slot and
 * its plugin's (the last entry's, for the lists), found once per file. */
typedef struct sec_keys {
	const vm_param *p[3];
	int n[3];
	int plugin; /* takes `plugin:` */
} sec_keys;

static void section_keys(vm_pipeline *pl, const char *sec, const vm_node *val, sec_keys *k)
{
	memset(k, 0, sizeof *k);
	if (!strcmp(sec, "tissue"))
		k->p[0] = tissue_params, k->n[0] = VM_NPARAMS(tissue_params);
	else if (!strcmp(sec, "checkpoint"))
		k->p[0] = ckpt_params, k->n[0] = VM_NPARAMS(ckpt_params);
	else if (!strcmp(sec, "watchdog"))
		k->p[0] = watchdog_params, k->n[0] = VM_NPARAMS(watchdog_params);
	else if (!strcmp(sec, "t1"))
		k->p[0] = vm_t1_params(&k->n[0]);
	else if (!strcmp(sec, "stages"))
		k->p[0] = stage_params, k->n[0] = VM_NPARAMS(stage_params);
	if (k->p[0])
		return;
	vm_kind kind = !strcmp(sec, "boundary")      ? VM_KIND_BOUNDARY
		       : !strcmp(sec, "dissipation") ? VM_KIND_DISSIPATION
		       : !strcmp(sec, "integrator")  ? VM_KIND_INTEGRATOR
		       : !strcmp(sec, "observers")   ? VM_KIND_OBSERVER
		       : !strcmp(sec, "forces")      ? VM_KIND_FORCE
						     : 0;
	if (!kind)
		return;
	k->plugin = 1;
	k->p[1] = vm_slot_common(kind, &k->n[1]);
	if (val && val->type == VM_N_SEQ)
		val = val->nkid ? val->kid[val->nkid - 1] : NULL;
	const vm_node *pn = val && val->type == VM_N_MAP ? vm_map_get(val, "plugin") : NULL;
	const vm_plugin *pg;
	char err[1024];
	if (pn && pn->type == VM_N_SCALAR && vm_plugin_name_ok(pn->text) &&
	    !vm_registry_get(pl->reg, pn->text, &pg, NULL, err, sizeof err))
		k->p[2] = pg->params, k->n[2] = pg->nparams;
}

static int section_takes(const sec_keys *k, const char *key)
{
	if (k->plugin && !strcmp(key, "plugin"))
		return 1;
	for (int i = 0; i < 3; i++)
		if (k->p[i] && table_has(k->p[i], k->n[i], key))
			return 1;
	return 0;
}

/* A key at the top level that is no top-level key but a key of a section, as when a line
 * lost its indentation: said so (the key of the section right above, or the section that
 * takes it), instead of a spelling suggestion. The keys explained are added to skip (which
 * starts as top_sections) so that they are not reported again. */
static void misplaced_keys(vm_pipeline *pl, vm_diag *d, const char **skip, int cap)
{
	const vm_node *root = pl->root;
	int ns = 0;
	while (skip[ns])
		ns++;
	char where[512];
	enum { NSEC = 10 };
	sec_keys keys[NSEC];
	const vm_node *vals[NSEC] = {0}; /* looked up once: a hostile file has 1e5 keys */
	for (int t = 0; t < NSEC && top_sections[t]; t++) {
		vals[t] = vm_map_get(root, top_sections[t]);
		section_keys(pl, top_sections[t], vals[t], &keys[t]);
	}
	for (int i = 0; i < root->nkid && ns + 1 < cap && !vm_diag_full(d); i++) {
		const char *key = root->kid[i]->key;
		if (table_has(top_params, VM_NPARAMS(top_params), key))
			continue;
		int top = 0;
		for (const char *const *t = top_sections; *t && !top; t++)
			top = !strcmp(*t, key);
		if (top)
			continue;
		vm_node_where_key(root->kid[i], where, sizeof where);
		const vm_node *above = NULL;
		for (int j = i - 1; j >= 0 && !above; j--)
			if (root->kid[j]->kline > 0 && root->kid[j]->kline < root->kid[i]->kline)
				above = root->kid[j];
		int ia = -1;
		for (int t = 0; above && t < NSEC && top_sections[t] && ia < 0; t++)
			if (!strcmp(top_sections[t], above->key))
				ia = t;
		if (ia >= 0 && section_takes(&keys[ia], key)) {
			vm_diag_add(d, "%s: error: %s: unknown key '%s' at the top level; it looks like "
				    "a key of '%s' above (line %d) that lost its indentation: indent "
				    "it like the other keys of %s%s", where, key, key, above->key,
				    above->kline, above->type == VM_N_SEQ ? "the last entry of " : "",
				    above->key);
			skip[ns++] = key;
			continue;
		}
		char secs[256] = "";
		int nsec = 0, line = 0;
		for (int t = 0; t < NSEC && top_sections[t]; t++) {
			const vm_node *v = vals[t];
			if (!section_takes(&keys[t], key))
				continue;
			snprintf(secs + strlen(secs), sizeof secs - strlen(secs), "%s%s",
				 nsec ? " or " : "", top_sections[t]);
			if (!nsec++ && v && (v->kline > 0 || v->line > 0))
				line = v->kline > 0 ? v->kline : v->line;
		}
		if (!nsec)
			continue;
		if (nsec == 1 && line)
			vm_diag_add(d, "%s: error: %s: unknown key '%s' at the top level; '%s' is a key "
				    "of '%s' (line %d): indent it under %s", where, key, key, key, secs,
				    line, secs);
		else
			vm_diag_add(d, "%s: error: %s: unknown key '%s' at the top level; '%s' is a key "
				    "of %s: put it under the one it belongs to, indented", where, key,
				    key, key, secs);
		skip[ns++] = key;
	}
	skip[ns] = NULL;
}

/* The top-level keys (vmflow, seed, output), checkpoint and watchdog. */
static void fill_run(vm_pipeline *pl, vm_diag *d)
{
	top_cfg top;
	const char *skip[64];
	int ns = 0;
	for (const char *const *t = top_sections; *t; t++)
		skip[ns++] = *t;
	skip[ns] = NULL;
	misplaced_keys(pl, d, skip, 64);
	vm_schema_fill(d, pl->root, "", top_params, VM_NPARAMS(top_params), &top, skip);
	pl->seed = top.seed;
	pl->threads = (int)top.threads;
	snprintf(pl->output, sizeof pl->output, "%s", top.output);
	vm_node *ck = section(d, pl->root, "checkpoint", "{every: N, minutes: M}");
	if (ck)
		vm_schema_fill(d, ck, "checkpoint", ckpt_params, VM_NPARAMS(ckpt_params), &pl->ckpt,
			       NULL);
	vm_node *wd = section(d, pl->root, "watchdog", "{every: N}");
	if (wd)
		vm_schema_fill(d, wd, "watchdog", watchdog_params, VM_NPARAMS(watchdog_params),
			       &pl->watchdog, NULL);
}

/* tissue.cells: two whole numbers, and a lattice a mesh can hold (the memory it needs is
 * judged when the run is created, knowing the boundary) */
static void fill_cells(vm_pipeline *pl, vm_diag *d, const vm_node *tn, const tissue_cfg *tc)
{
	const vm_node *cn = vm_map_get(tn, "cells");
	char where[512];
	vm_node_where(cn ? cn : tn, where, sizeof where);
	if (tc->cells.n != 2 || tc->cells.v[0] != floor(tc->cells.v[0]) ||
	    tc->cells.v[1] != floor(tc->cells.v[1])) {
		vm_diag_add(d, "%s: error: tissue.cells: expected [Nx, Ny], two whole numbers",
			    where);
		return;
	}
	pl->tissue.nx = (int)tc->cells.v[0];
	pl->tissue.ny = (int)tc->cells.v[1];
	/* the larger count (open y adds a row of vertices) */
	vm_lattice_spec ls = {pl->tissue.nx, pl->tissue.ny, 1, 0};
	long long nv, nc;
	vm_lattice_counts(&ls, &nv, &nc);
	if (nv > VM_MESH_MAX_VERTICES)
		vm_diag_add(d, "%s: error: tissue.cells: a %d x %d lattice has %lld vertices; a "
			    "mesh holds at most %d", where, ls.nx, ls.ny, nv, VM_MESH_MAX_VERTICES);
	snprintf(pl->tissue.where, sizeof pl->tissue.where, "%s", where);
}

/* tissue: a lattice, or a state file named relative to the pipeline's folder. */
static void fill_tissue(vm_pipeline *pl, vm_diag *d)
{
	vm_node *tn = vm_map_get(pl->root, "tissue");
	if (!tn || tn->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: missing section 'tissue' ({lattice: hexagonal, cells: "
			    "[Nx, Ny]} or {state: FILE.json})", pl->file);
		return;
	}
	tissue_cfg tc = {.relax = 0};
	if (vm_schema_fill(d, tn, "tissue", tissue_params, VM_NPARAMS(tissue_params), &tc, NULL))
		return;
	char where[512];
	vm_node_where(tn, where, sizeof where);
	snprintf(pl->tissue.where, sizeof pl->tissue.where, "%s", where);
	pl->tissue.perturb = tc.perturb;
	pl->tissue.cell_area = tc.cell_area;
	if (!!tc.lattice[0] == !!tc.state[0]) {
		vm_diag_add(d, "%s: error: tissue: give exactly one of 'lattice' and 'state'", where);
	} else if (tc.lattice[0]) {
		fill_cells(pl, d, tn, &tc);
		pl->tissue.voronoi = !strcmp(tc.lattice, "voronoi");
		pl->tissue.relax = tc.relax;
		/* a random tissue is a random start already, and its shortest junctions are far
		 * shorter than 0.1: the default would turn some over and the start be refused.
		 * Its default is 0, written so into the resolved file. */
		const vm_node *pn = vm_map_get(tn, "perturb");
		if (pl->tissue.voronoi && pn && pn->line == 0) {
			if (vm_map_set(tn, "perturb", vm_node_new_scalar("0", "<default>", 0, 0)))
				vm_diag_add(d, "%s: error: tissue.perturb: out of memory", pl->file);
			pl->tissue.perturb = 0;
		}
		if (tc.relax && !pl->tissue.voronoi) {
			const vm_node *rn = vm_map_get(tn, "relax");
			char rw[512];
			vm_node_where(rn ? rn : tn, rw, sizeof rw);
			vm_diag_add(d, "%s: error: tissue.relax: %ld Lloyd iterations, but the lattice "
				    "is %s; relax applies to lattice: voronoi", rw, tc.relax,
				    tc.lattice);
		}
	} else {
		char *dup = strdup(pl->file);
		pl->tissue.from_state = 1;
		snprintf(pl->tissue.state, sizeof pl->tissue.state, "%s%s%s",
			 tc.state[0] == '/' ? "" : dirname(dup), tc.state[0] == '/' ? "" : "/",
			 tc.state);
		free(dup);
	}
}

/* ---- stages ---- */

/* A stage's set: may change what a stage runs, not what the run is. The boundary may be
 * named (unchanged: checked once the stage is filled). */
static int stage_may_set(const char *key)
{
	static const char *const ok[] = {"forces", "dissipation", "integrator", "observers",
					 "t1", "boundary", NULL};
	size_t n = strcspn(key, ".");
	for (const char *const *k = ok; *k; k++)
		if (strlen(*k) == n && !strncmp(key, *k, n))
			return 1;
	return 0;
}

/* Stage names appear in windows, messages, the progress line and the resolved file: no
 * control characters, and no two stages alike (a window names one). */
static int stage_name_ok(vm_diag *d, const vm_node *st, const char *path, const char *name,
			 const vm_stage *stages, int s)
{
	char where[512];
	const vm_node *nn = vm_map_get(st, "name");
	vm_node_where(nn ? nn : st, where, sizeof where);
	for (const char *p = name; *p; p++)
		if ((unsigned char)*p < 32 || *p == 127) {
			vm_diag_add(d, "%s: error: %s.name: a stage name may not hold control "
				    "characters (byte %d of it is 0x%02x)", where, path,
				    (int)(p - name), (unsigned char)*p);
			return 0;
		}
	for (int k = 0; k < s; k++)
		if (!strcmp(stages[k].name, name)) {
			vm_diag_add(d, "%s: error: %s.name: '%s' is also the name of stages[%d]; "
				    "stage names must differ (windows name them)", where, path, name,
				    k);
			return 0;
		}
	return 1;
}

/* Stage s's name and end (until, or duration after the previous end *prev). */
static int stage_header(vm_pipeline *pl, vm_diag *d, vm_node *st, int s, double *prev)
{
	vm_stage *S = &pl->stages[s];
	char path[64], where[512];
	snprintf(path, sizeof path, "stages[%d]", s);
	vm_node_where(st, where, sizeof where);
	if (st->type != VM_N_MAP) {
		vm_diag_add(d, "%s: error: %s: expected a mapping {name: .., until: ..}", where,
			    path);
		return 1;
	}
	static const char *const elsewhere[] = {"set", NULL};
	stage_cfg sc;
	if (vm_schema_fill(d, st, path, stage_params, VM_NPARAMS(stage_params), &sc, elsewhere))
		return 1;
	if (!sc.name[0])
		snprintf(sc.name, sizeof sc.name, "stage%d", s);
	snprintf(S->name, sizeof S->name, "%s", sc.name);
	if (!stage_name_ok(d, st, path, S->name, pl->stages, s))
		return 1;
	if (isnan(sc.until) == isnan(sc.duration)) {
		vm_diag_add(d, "%s: error: %s: give exactly one of 'until' and 'duration'", where,
			    path);
		return 1;
	}
	S->until = isnan(sc.until) ? *prev + sc.duration : sc.until;
	if (S->until > VM_TIME_MAX) {
		vm_diag_add(d, "%s: error: %s: ends at t = %g, after the latest time %g", where, path,
			    S->until, VM_TIME_MAX);
		return 1;
	}
	if (S->until <= *prev && !(s == 0 && S->until == 0)) {
		vm_diag_add(d, "%s: error: %s: ends at t = %g, not after the previous stage (t = %g)",
			    where, path, S->until, *prev);
		return 1;
	}
	*prev = S->until;
	return 0;
}

/* The pipeline as stage s sees it: a copy of the file with the stage's set applied;
 * NULL after an error. */
static vm_node *stage_tree(vm_pipeline *pl, vm_diag *d, vm_node *st, int s)
{
	vm_node *set = vm_map_get(st, "set");
	char where[512], err[1024];
	if (set && set->type != VM_N_MAP) {
		vm_node_where(set, where, sizeof where);
		vm_diag_add(d, "%s: error: stages[%d].set: expected a mapping of key.path: value",
			    where, s);
		return NULL;
	}
	vm_node *copy = vm_node_clone(pl->root);
	if (!copy) {
		vm_diag_add(d, "%s: error: stages[%d]: out of memory for the stage's copy of the "
			    "pipeline", pl->file, s);
		return NULL;
	}
	int bad = 0;
	for (int k = 0; set && k < set->nkid; k++) {
		const vm_node *kv = set->kid[k];
		if (!stage_may_set(kv->key)) {
			vm_node_where_key(kv, where, sizeof where);
			vm_diag_add(d, "%s: error: stages[%d].set.%s: a stage can change plugins and "
				    "their parameters (forces, dissipation, integrator, observers, "
				    "t1), not the run's own keys (seed, output, threads, tissue, "
				    "stages, checkpoint, watchdog, vmflow)", where, s, kv->key);
			bad = 1;
		} else if (vm_node_set_path(copy, kv->key, vm_node_clone(kv), err, sizeof err)) {
			vm_node_where(kv, where, sizeof where);
			vm_diag_add(d, "%s: error: stages[%d].set: %s", where, s, err);
			bad = 1;
		}
	}
	if (!bad)
		return copy;
	vm_node_free(copy);
	return NULL;
}

/* The plugins of the file as written, then each stage's own resolved set. The file's
 * own sections are validated once, so that their mistakes are reported at their place
 * even when no stage could be read; the stages are validated even when the file has
 * errors (a mistake in one place does not hide those in others; repeats are dropped). */
static void fill_stages(vm_pipeline *pl, vm_diag *d)
{
	vm_stage base = {0};
	vm_stage_fill(pl, d, pl->root, &base);
	vm_node *sn = vm_map_get(pl->root, "stages");
	char where[512];
	if (!sn || sn->type != VM_N_SEQ || !sn->nkid) {
		vm_diag_add(d, "%s: error: missing section 'stages' (a list like [{name: run, "
			    "until: 1000}])", pl->file);
	} else if (sn->nkid > VM_MAX_STAGES) {
		/* each is validated on its own copy of the file: not one of them */
		vm_node_where(sn, where, sizeof where);
		vm_diag_add(d, "%s: error: stages: %d stages; at most %d", where, sn->nkid,
			    VM_MAX_STAGES);
	} else {
		pl->stages = calloc(sn->nkid, sizeof(vm_stage));
		pl->nstages = pl->stages ? sn->nkid : 0;
		if (!pl->stages)
			vm_diag_add(d, "%s: error: stages: out of memory for %d stages", pl->file,
				    sn->nkid);
		double prev = 0;
		for (int s = 0; s < pl->nstages; s++) {
			vm_stage *S = &pl->stages[s];
			vm_node *tree = stage_header(pl, d, sn->kid[s], s, &prev)
					? NULL
					: stage_tree(pl, d, sn->kid[s], s);
			if (!tree)
				continue;
			vm_stage_fill(pl, d, tree, S);
			vm_node_free(tree);
			if (S->boundary.canon && base.boundary.canon &&
			    strcmp(S->boundary.canon, base.boundary.canon)) {
				vm_node_where(sn->kid[s], where, sizeof where);
				vm_diag_add(d, "%s: error: stages[%d].set: the boundary cannot change "
					    "between stages", where, s);
			}
		}
	}
	vm_stage_free(&base);
}

/* ---- the whole file ---- */

/* The file's tree with the --set overrides applied; NULL after errors. */
static vm_node *load_tree(const char *file, const char *text, const char *const *sets,
			  int nsets, vm_diag *d)
{
	int d0 = d->n;
	vm_node *root = vm_node_parse(file, text, d);
	if (!root)
		return NULL;
	if (root->type != VM_N_MAP) {
		vm_diag_add(d, "%s:%d:%d: error: the pipeline must be a mapping of sections", file,
			    root->line, root->col);
		vm_node_free(root);
		return NULL;
	}
	for (int i = 0; i < nsets; i++) {
		const char *eq = strchr(sets[i], '=');
		char path[512], err[1024];
		if (!eq || eq == sets[i]) {
			vm_diag_add(d, "--set %s: error: expected key.path=value", sets[i]);
			continue;
		}
		snprintf(path, sizeof path, "%.*s", (int)(eq - sets[i]), sets[i]);
		vm_node *val = vm_node_parse("--set", eq + 1, d);
		if (val && vm_node_set_path(root, path, val, err, sizeof err))
			vm_diag_add(d, "--set %s: error: %s (in %s)", sets[i], err, file);
	}
	if (d->n == d0)
		return root;
	vm_node_free(root);
	return NULL;
}

vm_pipeline *vm_pipeline_load(const char *file, const char *const *sets, int nsets,
			      vm_registry *reg, vm_diag *d)
{
	return vm_pipeline_load_text(file, NULL, sets, nsets, reg, d);
}

/* The names the core writes in a run folder: no observer's file may be one of them. */
static const char *const core_files[] = {
	"checkpoint", "summary.json", "state_final.json", "state_last_good.json",
	"pipeline.resolved.yaml", "log.csv", "t1.csv", NULL,
};

/* why an observer may not write a file of that name, or NULL */
static const char *file_name_problem(const char *f)
{
	if (!f[0] || strchr(f, '/'))
		return "expected a file name (no folders)";
	if (f[0] == '.')
		return "a hidden name (vmflow keeps its own bookkeeping in those)";
	for (int c = 0; core_files[c]; c++)
		if (!strcmp(f, core_files[c]))
			return "a file vmflow writes itself";
	return NULL;
}

/* an observer plugin's file-name parameter ("file"), or NULL if its names are fixed */
static const vm_param *file_param(const vm_plugin *p)
{
	for (int k = 0; k < p->nparams; k++)
		if (p->params[k].type == VM_PARAM_STRING && !strcmp(p->params[k].name, "file"))
			return &p->params[k];
	return NULL;
}

/* Observers' files: two observers of one plugin in a stage would write the same files
 * (interleaved rows, one's frames over the other's) unless their `file:` differ; a
 * `file:` may not name a file the core writes, or a hidden one (.vmflow-files ..).
 * Each problem once, at the observer's file:line:col. */
static void check_observer_files(vm_pipeline *pl, vm_diag *d)
{
	int n = 0;
	for (int k = 0; k < pl->nstages; k++)
		n = pl->stages[k].nobservers > n ? pl->stages[k].nobservers : n;
	char *said = calloc(n ? n : 1, 1);
	for (int k = 0; said && k < pl->nstages; k++) {
		const vm_stage *st = &pl->stages[k];
		for (int j = 0; j < st->nobservers; j++) {
			const vm_slot *b = &st->observers[j];
			const vm_param *fp = file_param(b->p);
			const char *fb = fp ? (const char *)b->cfg + fp->offset : NULL;
			int bad = 0;
			const char *why = fb ? file_name_problem(fb) : NULL;
			if (why && !said[j]) {
				vm_diag_add(d, "%s: error: %s.file: '%s': %s; choose another name "
					    "(default %s)", b->where, b->path, fb, why,
					    fp->def ? fp->def : "");
				bad = 1;
			}
			for (int i = 0; !bad && !said[j] && i < j; i++) {
				const vm_slot *a = &st->observers[i];
				if (a->p != b->p)
					continue;
				const char *fa = fp ? (const char *)a->cfg + fp->offset : NULL;
				if (fa && strcmp(fa, fb))
					continue;
				vm_diag_add(d, "%s: error: %s (plugin %s) would write the same files as "
					    "%s (%s)%s%s: two observers of one plugin overwrite each "
					    "other's; %s", b->where, b->path, b->p->name, a->path,
					    a->where, k ? " in stage " : "", k ? st->name : "",
					    fp ? "give each its own file:" : "keep one");
				bad = 1;
			}
			said[j] |= bad;
		}
	}
	free(said);
}

vm_pipeline *vm_pipeline_load_text(const char *file, const char *text, const char *const *sets,
				   int nsets, vm_registry *reg, vm_diag *d)
{
	int d0 = d->n;
	vm_node *root = load_tree(file, text, sets, nsets, d);
	if (!root)
		return NULL;
	vm_pipeline *pl = calloc(1, sizeof *pl);
	if (!pl || !(pl->file = strdup(file))) {
		vm_diag_add(d, "%s: error: out of memory for the pipeline", file);
		free(pl);
		vm_node_free(root);
		return NULL;
	}
	pl->root = root;
	pl->reg = reg;
	fill_run(pl, d);
	fill_tissue(pl, d);
	fill_stages(pl, d);
	if (d->n == d0)
		vm_observers_resolve(d, pl);
	if (d->n == d0)
		check_observer_files(pl, d);
	if (d->n == d0)
		return pl;
	vm_pipeline_free(pl);
	return NULL;
}

void vm_pipeline_free(vm_pipeline *pl)
{
	if (!pl)
		return;
	for (int i = 0; i < pl->nstages; i++)
		vm_stage_free(&pl->stages[i]);
	free(pl->stages);
	vm_node_free(pl->root);
	free(pl->file);
	free(pl);
}

int vm_pipeline_set_threads(vm_pipeline *pl, int threads)
{
	char text[32];
	snprintf(text, sizeof text, "%d", threads);
	pl->threads = threads;
	return vm_map_set(pl->root, "threads", vm_node_new_scalar(text, "--threads", 0, 0));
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
	fprintf(f, "### `%s`\n\n%s\n\n", title, intro);
	vm_params_describe(f, p, n, 1);
	fputc('\n', f);
}

void vm_pipeline_describe(FILE *f)
{
	int n;
	const vm_param *p;
	fprintf(f, "## Pipeline sections\n\n"
		"A pipeline file is a YAML mapping with these sections. `boundary`, `dissipation` "
		"and `integrator` are one plugin each (`{plugin: NAME, ...parameters}`); `forces` "
		"and `observers` are lists of them. Every key is checked: unknown keys, wrong "
		"types, values out of range and missing required values are errors with "
		"file:line:column. `vmflow run --set a.b=VALUE` overrides any value (VALUE is "
		"YAML: `--set tissue.cells=[24,10]`, `--set dissipation={plugin: internal}`); "
		"`a.b` is a key path, keys and list indices without a leading zero joined by "
		"single dots (`forces.0.K_P`), at most %d characters, the same grammar a stage's "
		"`set:` and a sweep file take. The resolved file, every default filled in, is "
		"written to `DIR/pipeline.resolved.yaml`.\n\n", VM_KEY_PATH_MAX);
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
	p = vm_t1_params(&n);
	describe_table(f, "t1", "T1 transitions (docs/model.md). Junctions with a fixed vertex "
				"never undergo one; boundary plugins may veto others.", p, n);
	describe_table(f, "checkpoint",
		       "The whole run state is written atomically to DIR/checkpoint (and the "
		       "outputs flushed) on this schedule, on Ctrl-C, SIGTERM, SIGHUP or SIGPIPE, "
		       "at a --max-steps stop and at the end; "
		       "`vmflow run --resume DIR` continues bit for bit.",
		       ckpt_params, VM_NPARAMS(ckpt_params));
	describe_table(f, "watchdog",
		       "Every `every` steps, and before each checkpoint: every coordinate finite, "
		       "every cell of positive area and not self-intersecting, the total area "
		       "unchanged. A defect stops the run with the step, time, cell and vertex, "
		       "and DIR/state_last_good.json holds the last sound state.",
		       watchdog_params, VM_NPARAMS(watchdog_params));
	p = vm_slot_common(VM_KIND_OBSERVER, &n);
	describe_table(f, "observers[]",
		       "Every observer also takes these (one of `every` and `interval`), and "
		       "`window`: when it samples: a stage name, `[t_start, t_end]`, `{stage: NAME, "
		       "from: T, to: T}` (times from the stage's start) or `{stage: NAME, last: T}`. "
		       "Without a window an observer samples the whole run, at t = 0 and at the end "
		       "too.", p, n);
	p = vm_slot_common(VM_KIND_INTEGRATOR, &n);
	describe_table(f, "integrator", "Every integrator also takes:", p, n);
}
