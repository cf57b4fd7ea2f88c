/* The config layer (see base/base.h for the layers): the pipeline file. The YAML tree
 * with every node's file:line:col, the schemas that fill config structs from it, the
 * plugin registry that finds the plugins a file names, and the validated pipeline.
 * Needs io/ (input files), tissue/ (lattice sizes) and base/ (diagnostics). */
#ifndef VMFLOW_CONFIG_H
#define VMFLOW_CONFIG_H

#include "../io/io.h"
#include "vmflow/plugin.h"

#define VM_TIME_MAX 1e12  /* the latest time a stage may end at, or a state start from */
#define VM_STEPS_MAX 1e15 /* the most steps a stage may take */

/* ---- the config tree: YAML with positions ---- */
enum { VM_N_SCALAR = 1, VM_N_SEQ, VM_N_MAP };

typedef struct vm_node {
	int type;
	char *key;    /* set for entries of a map */
	char *text;   /* scalars */
	int quoted;   /* scalar was quoted in the source: a string, never a number */
	struct vm_node **kid;
	int nkid;
	char *file;   /* where the value came from ("<default>", "--set", a path); held in
			 the node's own allocation, never freed or replaced on its own */
	int line, col; /* 1-based; 0 = not from a file */
	int kline, kcol; /* position of the key, for entries of a map */
	int kcap;     /* capacity of kid */
} vm_node;

/* Limits of a YAML input: a pipeline is a few kB nested < 10 deep; these stop a hostile
 * file from exhausting the stack or the memory. */
#define VM_YAML_MAX_DEPTH 64
#define VM_YAML_MAX_BYTES (4u << 20)
/* Each stage is validated on its own copy of the file, plugin by plugin: these keep that
 * (stages x plugins) bounded, far above what a protocol needs. */
#define VM_MAX_STAGES 1000
#define VM_MAX_PLUGINS 64 /* per list: forces, observers */

/* Parse a YAML file (or a string when text != NULL, named by file) into a tree.
 * Errors go to d with file:line:col. Nesting deeper than VM_YAML_MAX_DEPTH, a file
 * longer than VM_YAML_MAX_BYTES, a directory or other non-regular file, an empty file and
 * duplicate keys are errors. */
vm_node *vm_node_parse(const char *file, const char *text, vm_diag *d);
void vm_node_free(vm_node *n);
/* A copy of n and all below it, or NULL out of memory (then nothing of it is kept). */
vm_node *vm_node_clone(const vm_node *n);
/* A scalar holding a copy of text, or NULL out of memory. */
vm_node *vm_node_new_scalar(const char *text, const char *file, int line, int col);
vm_node *vm_map_get(const vm_node *map, const char *key);
/* Replace or add map[key] = val (takes ownership of val, NULL included: out of memory
 * where it was made). 0, or -1 out of memory: then val is freed and map is as it was. */
int vm_map_set(vm_node *map, const char *key, vm_node *val);
/* Append val to a list or map's entries (-1 out of memory: val is not taken). */
int vm_seq_append(vm_node *seq, vm_node *val);
#define VM_KEY_PATH_MAX 255
/* 1 if path is a key path ("forces.0.K_P": keys and list indices joined by single dots,
 * config/key_path.c has the grammar), else 0 with the reason, quoting path, in err. */
int vm_key_path_ok(const char *path, char *err, int errlen);
/* Set a key path in root to val (taken: freed on failure); returns 0 or -1 with a
 * message. */
int vm_node_set_path(vm_node *root, const char *path, vm_node *val, char *err, int errlen);
/* Write YAML (block style) / one-line flow text. */
void vm_node_emit(FILE *f, const vm_node *n, int indent);
char *vm_node_flow(const vm_node *n); /* malloc'd */
/* 1 if the emitters write text s unquoted: letters, digits and _.+-/, not empty. Such
 * text may still read back as a number or a boolean; any other text is quoted. */
int vm_scalar_plain(const char *s);
const char *vm_node_type_name(int type);

/* ---- schema: fill config structs from a map, checking it ---- */
/* One parameter table and the struct it fills. */
typedef struct vm_schema {
	const vm_param *params;
	int n;
	void *cfg;
} vm_schema;
/* Fill the structs of parts[0 .. nparts) from map: every key of map must be a parameter
 * of some part or one of skip (keys validated elsewhere; NULL-terminated). path is the
 * key path for messages ("forces[0]"). Missing parameters with defaults are added to the
 * map, so the tree becomes the resolved pipeline. Returns the number of errors added. */
int vm_schema_fill_parts(vm_diag *d, vm_node *map, const char *path, const vm_schema *parts,
			 int nparts, const char *const *skip);
/* The same for one table. */
int vm_schema_fill(vm_diag *d, vm_node *map, const char *path, const vm_param *p, int np,
		   void *cfg, const char *const *skip);
/* The parameters as a markdown table or as aligned text lines (vmflow plugins NAME). */
void vm_params_describe(FILE *f, const vm_param *p, int n, int markdown);
/* "number", "integer", "boolean", "string", "number or per-type list" */
const char *vm_param_type_word(vm_param_type t);
/* Parse one value; returns 0 or -1 with "expected ..." in err. */
int vm_param_parse(const vm_param *p, const vm_node *val, void *cfg, char *err, int errlen);
/* "file:line:col" of a node (or "file" when it has no line); _key: of its key. */
void vm_node_where(const vm_node *n, char *buf, int len);
void vm_node_where_key(const vm_node *n, char *buf, int len);
/* Closest name within edit distance 2 (case-insensitive), or NULL. */
const char *vm_suggest(const char *bad, const char *const *names, int n);

/* ---- plugin registry ---- */
typedef struct vm_registry vm_registry;
vm_registry *vm_registry_new(void);
void vm_registry_free(vm_registry *r);
/* A plugin name is an identifier: letters, digits and '_', 1 to VM_PLUGIN_NAME_MAX of them
 * (never a path: the name is all a pipeline says of where code comes from). */
#define VM_PLUGIN_NAME_MAX 64
int vm_plugin_name_ok(const char *name);
/* Find and load the plugin NAME (NAME.so on the search path); a name that is not an
 * identifier is refused before any file is looked at. err gets one line on failure.
 * *out is the core's copy of the descriptor, settled at load: the hooks of the ABI the
 * plugin was built for, NULL for those it predates. */
int vm_registry_get(vm_registry *r, const char *name, const vm_plugin **out, const char **path,
		    char *err, int errlen);
/* Load one shared object by path and validate its descriptor. */
int vm_registry_load_file(vm_registry *r, const char *path, const vm_plugin **out, char *err,
			  int errlen);
/* The directories searched, in order (NULL-terminated, owned by r). */
const char *const *vm_registry_dirs(vm_registry *r);
/* Every plugin name found on the search path (sorted, owned by r). */
int vm_registry_list(vm_registry *r, const char *const **names);

/* ---- pipeline: the validated YAML ---- */
enum vm_window_kind {
	VM_WINDOW_NONE,     /* the whole run */
	VM_WINDOW_STAGE,    /* a stage, by name */
	VM_WINDOW_TIMES,    /* absolute [a, b] */
	VM_WINDOW_IN_STAGE, /* relative to a stage (window.c) */
};

typedef struct vm_window {
	int kind;         /* enum vm_window_kind */
	char stage[VM_STRING_MAX];
	double a, b;      /* kind 3: offsets from the stage start (b NAN = stage end), or
			     a = -last (from the stage end) */
	double t0, t1;    /* resolved absolute window */
} vm_window;

typedef struct vm_slot {
	const vm_plugin *p;
	void *cfg;        /* config_size bytes filled from the YAML */
	char path[64];    /* "forces[0]" */
	char where[512];  /* file:line:col of the plugin's map */
	char *canon;      /* flow text of the resolved map, to see what a stage changes */
	long every;       /* observers: sample every N steps */
	double interval;  /* observers: ... or every `interval` time units (NAN = use every) */
	vm_window window; /* observers: when to sample */
	double dt;        /* integrators: the step */
} vm_slot;

typedef struct vm_t1_opts {
	int enabled;
	double threshold, new_length, turnover, skin;
	int log;
} vm_t1_opts;

typedef struct vm_stage {
	char name[VM_STRING_MAX];
	double until;     /* absolute end time */
	vm_slot boundary, dissipation, integrator;
	vm_slot *forces, *observers;
	int nforces, nobservers;
	vm_t1_opts t1;
} vm_stage;

typedef struct vm_tissue_spec {
	int from_state;
	char state[4096]; /* path of the state file (resolved against the YAML's folder) */
	int nx, ny;
	double cell_area, perturb;
	int voronoi;      /* lattice: voronoi (random points, their tessellation) */
	long relax;       /* ... relaxed by this many Lloyd iterations */
	char where[512];  /* file:line:col of tissue.cells (or of the section), for messages */
} vm_tissue_spec;

typedef struct vm_ckpt_opts {
	int enabled;
	long every;     /* steps */
	double minutes; /* wall clock */
} vm_ckpt_opts;

typedef struct vm_watchdog_opts {
	int enabled;
	long every;           /* steps between checks */
	double area_tolerance; /* relative change of the total area allowed */
	char on_defect[VM_STRING_MAX]; /* stop | warn */
	double max_move;      /* largest move of a vertex in one step (blow-up detection) */
} vm_watchdog_opts;

typedef struct vm_pipeline {
	char *file;
	vm_node *root;    /* resolved tree (defaults filled) */
	long seed;
	int threads;      /* the run's threads (not state: a checkpoint resumes with any) */
	vm_tissue_spec tissue;
	char output[4096];
	vm_ckpt_opts ckpt;
	vm_watchdog_opts watchdog;
	vm_stage *stages;
	int nstages;
	vm_registry *reg;
} vm_pipeline;

/* The keys every slot of a kind takes besides its plugin's (observers: every, interval;
 * integrators: dt), for docs; NULL and 0 for other kinds. */
const vm_param *vm_slot_common(vm_kind k, int *n);

/* Load, apply --set overrides ("a.b=value"), validate everything against the schemas.
 * On failure returns NULL with every error in d. */
vm_pipeline *vm_pipeline_load(const char *file, const char *const *sets, int nsets,
			      vm_registry *reg, vm_diag *d);
/* The same from YAML text in memory (named file in messages; a state path in it is
 * resolved against file's folder). */
vm_pipeline *vm_pipeline_load_text(const char *file, const char *text, const char *const *sets,
				   int nsets, vm_registry *reg, vm_diag *d);
void vm_pipeline_free(vm_pipeline *pl);
/* The run's threads, 1 .. VM_THREADS_MAX (`vmflow run --threads N`): pl->threads and the
 * resolved tree's top-level `threads`, so that the resolved file records them. 0, or -1
 * out of memory (the tree could not record them). */
int vm_pipeline_set_threads(vm_pipeline *pl, int threads);
/* A warning into d for each stage whose integrator and dt lie outside what
 * docs/integrators.md validated for its dissipation model (config/validated.c); the
 * number of warnings. */
int vm_pipeline_check_validated(const vm_pipeline *pl, vm_diag *d);
int vm_pipeline_write_resolved(const vm_pipeline *pl, const char *path);
/* The same text into f (the run folder's pipeline.resolved.yaml). */
void vm_pipeline_emit_resolved(const vm_pipeline *pl, FILE *f);
/* Markdown reference of the core's own sections (docs/config-reference.md). */
void vm_pipeline_describe(FILE *f);

#endif
