/* Core-internal interfaces: config tree, diagnostics, schema validation, plugin registry,
 * pipeline, run loop, state I/O. Not installed; plugins see only include/vmflow. */
#ifndef VMFLOW_INTERNAL_H
#define VMFLOW_INTERNAL_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "vmflow/plugin.h"
#include "vmflow/state.h"

/* ---- diagnostics: collect every error, print them all, then stop ---- */
/* A message equal to one already collected is dropped: a mistake in the part of the file
 * that every stage shares is validated once per stage, and reported once. Every other
 * message is kept; vm_diag_print (and echo) show the first VM_DIAG_PRINT, then "... and N
 * more", so that a file with 200,000 errors prints a screenful. */
#define VM_DIAG_PRINT 100
typedef struct vm_diag {
	char **msg;
	int n, cap;
	FILE *echo; /* if set, messages are also printed as they come */
	int echo_clear; /* ... after clearing the terminal line (a progress line is there) */
	uint64_t *seen; /* [seen_cap] hashes of the messages (open addressing, 0 = empty) */
	int *seen_at;   /* [seen_cap] ... and their index in msg */
	int seen_cap;
} vm_diag;

void vm_diag_add(vm_diag *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Nothing more will be printed: callers may skip costly detail (suggestions). */
int vm_diag_full(const vm_diag *d);
void vm_diag_print(const vm_diag *d, FILE *f);
void vm_diag_free(vm_diag *d);

/* ---- input files ---- */
/* Open a regular file for reading: a directory, FIFO, device or socket is refused with
 * what it is ("is a directory"), an unopenable file with strerror; err says which.
 * *size is the file's length in bytes. */
FILE *vm_open_input(const char *path, long long *size, char *err, int errlen);
/* Read a whole regular file (NUL-terminated, *len bytes, which may hold NULs of their own);
 * an empty file or one longer than max bytes is refused. malloc'd; NULL with err. */
char *vm_read_input(const char *path, size_t max, size_t *len, char *err, int errlen);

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
vm_node *vm_node_clone(const vm_node *n);
vm_node *vm_node_new_scalar(const char *text, const char *file, int line, int col);
vm_node *vm_map_get(const vm_node *map, const char *key);
/* Replace or add map[key] = val (takes ownership of val). */
void vm_map_set(vm_node *map, const char *key, vm_node *val);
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
/* A warning into d for each stage whose integrator and dt lie outside what
 * docs/integrators.md validated for its dissipation model (config/validated.c); the
 * number of warnings. */
int vm_pipeline_check_validated(const vm_pipeline *pl, vm_diag *d);
int vm_pipeline_write_resolved(const vm_pipeline *pl, const char *path);
/* The same text into f (the run folder's pipeline.resolved.yaml). */
void vm_pipeline_emit_resolved(const vm_pipeline *pl, FILE *f);
/* Markdown reference of the core's own sections (docs/config-reference.md). */
void vm_pipeline_describe(FILE *f);

/* ---- the run: mesh, plugins, stages, time loop ---- */
#define VM_TIME_MAX 1e12  /* the latest time a stage may end at, or a state start from */
#define VM_STEPS_MAX 1e15 /* the most steps a stage may take */
typedef struct vm_run vm_run;

typedef struct vm_run_opts {
	const char *outdir;             /* NULL = write nothing */
	volatile sig_atomic_t *stop;    /* set asynchronously to end the run cleanly */
	int progress;                   /* print progress with an ETA to stderr */
	const char *state_override;     /* start from this state file instead of the tissue */
	int limit_steps;                /* 1: end cleanly after max_steps steps of this call of */
	long max_steps;                 /* vm_run_execute (0: none; t = 0 is still written) */
	int resume;                     /* continue from outdir/checkpoint */
	int eval_only;                  /* no steps will be taken: a state may lie at or after
					   the last stage's end (vmflow eval) */
	int overwrite;                  /* outdir may hold an earlier run: remove its files */
	int no_checkpoints;             /* write none (a session stepped from Python) */
} vm_run_opts;

/* Wall time spent in each phase since the run started (seconds). */
typedef struct vm_run_timing {
	double forces, solve, t1, topology, observers, watchdog;
	long steps, t1_count;
} vm_run_timing;

/* Make a run of pl: the tissue, the run folder (locked), the first stage's plugins; or,
 * with o->resume, all of it from the folder's checkpoint. Errors go to d. */
int vm_run_create(vm_run **out, vm_pipeline *pl, const vm_run_opts *o, vm_diag *d);
/* The whole run: vm_run_begin, vm_run_advance until every stage has ended (or
 * --max-steps, or a stop request), vm_run_finish. */
int vm_run_execute(vm_run *r, vm_diag *d);
/* Before the first step: the clocks, the watchdog's first look, the forces and velocities
 * at the start and the observers' first samples (a resumed run has those already). */
int vm_run_begin(vm_run *r, vm_diag *d);
/* One step of the run (loop.c): VM_OK; VM_DONE, with nothing done, once the last stage
 * has ended; or an error, said in d. */
int vm_run_advance(vm_run *r, vm_diag *d);
/* The end of a run that rc ended (VM_OK, VM_EINTERRUPT or a failure): the final
 * checkpoint, the observers' last sample and finish, summary.json, state_final.json.
 * Returns rc, or a failure of the wrap-up itself. */
int vm_run_finish(vm_run *r, int rc, vm_diag *d);
/* Forces and velocities at the current positions into mesh->f, mesh->v. */
int vm_run_eval(vm_run *r, vm_diag *d);
vm_mesh *vm_run_mesh(vm_run *r);
vm_ctx *vm_run_ctx(vm_run *r);
const vm_run_timing *vm_run_timing_get(vm_run *r);
/* A numeric summary value so far (what summary.json will say), NAN if absent. */
double vm_run_summary_num(const vm_run *r, const char *key);
void vm_run_free(vm_run *r);

/* ---- the summary (summary.c): JSON values under keys, in the order first put ---- */
typedef struct vm_summary {
	char **keys, **vals; /* vals[i] NULL: a number, num[i], not yet written out */
	double *num;
	int n;
} vm_summary;
/* json is a JSON value's text; a key put again is replaced where it stands. */
void vm_summary_put(vm_summary *s, const char *key, const char *json);
void vm_summary_put_num(vm_summary *s, const char *key, double value); /* null if not finite */
void vm_summary_put_text(vm_summary *s, const char *key, const char *value);
/* key: null, and why under KEY_reason (a number put for key later drops the reason) */
void vm_summary_put_null(vm_summary *s, const char *key, const char *reason);
double vm_summary_num(const vm_summary *s, const char *key); /* NAN if absent */
/* value i as JSON text: vals[i], or num[i] written into buf */
const char *vm_summary_val(const vm_summary *s, int i, char buf[64]);
void vm_summary_write(const vm_summary *s, FILE *f);          /* as summary.json */
void vm_summary_free(vm_summary *s);

/* ---- the process (process.c): settings a program that runs simulations makes once ---- */
void vm_process_tune(void);

/* ---- the mesh watchdog ---- */
/* Check finite coordinates, positive areas, simple (not self-intersecting) cells and the
 * total area against area0. 0 if sound; 2 for a self-intersecting cell (on_defect: warn
 * lets a run carry on through those), 1 for anything else; msg names the cell or vertex
 * and what happened to it (turnover: the T1 pass's t1.turnover, to say why it left a
 * junction that turned over). */
int vm_watchdog_check(const vm_mesh *m, double area0, double tol, double turnover, char *msg,
		      int len);

/* ---- the tiling check (tiling.c) ---- */
#define VM_BOX_MAX 1e9   /* the longest box side */
#define VM_TILE_TOL 1e-9 /* cell areas against the box's, relative */
/* VM_OK if m covers its box (see tiling.c), else VM_EMESH with what is off in err. */
int vm_mesh_check_tiling(const vm_mesh *m, char *err, int errlen);

/* ---- state files ---- */
/* Add a state reader's message about path to d: "path:LINE:COL: error: ..." when the
 * message starts with its place, "path: error: ..." otherwise. */
void vm_state_diag(vm_diag *d, const char *path, const char *err);

/* ---- memory ---- */
/* Bytes this process may still take: the least of MemAvailable, the address-space limit
 * (RLIMIT_AS) less what is mapped, and the cgroup v2 memory.max less memory.current of
 * its cgroup and their ancestors; what names the one that binds. INFINITY if unknown. */
double vm_mem_available(char *what, int len);
/* "7.52 GB" into buf. */
const char *vm_mem_format(double bytes, char *buf, int len);
/* VM_OK, or VM_ENOMEM with "WHAT needs about N of memory; this process may use M (why)". */
int vm_mem_check(double need, const char *what, char *err, int errlen);

/* ---- the run folder (outdir.c) ----
 * Every file a run writes in its folder is made relative to one descriptor of the
 * folder, never through a symbolic link, and listed (as it is made) in DIR/.vmflow-files;
 * the folder is locked (flock on DIR/.vmflow.lock) until vm_outdir_close. Names are
 * relative ("log.csv", "vtk/frame_000001.vtp"); missing subfolders are made. Functions
 * with msg write one sentence naming the file into it on failure. */
typedef struct vm_outdir vm_outdir;
enum {
	VM_OUT_NEW,       /* refuse a folder holding an earlier run's files */
	VM_OUT_OVERWRITE, /* remove the files an earlier run listed, then as NEW */
	VM_OUT_RESUME,    /* continue the run whose files these are */
};
/* Make (unless resuming) and lock the folder path; every refusal goes to d. */
int vm_outdir_open(vm_outdir **out, const char *path, int mode, vm_diag *d);
/* Discards files not committed, releases the lock. NULL is fine. */
void vm_outdir_close(vm_outdir *o);
/* A file that grows sample by sample. VM_STREAM_NEW: made new (a name this run made
 * already is emptied); VM_STREAM_RESUME: opened as it is, at its start (the caller cuts
 * it back); VM_STREAM_APPEND: a name this run made already is continued at its end
 * (an observer started anew at a stage boundary), another is made new. */
enum { VM_STREAM_NEW, VM_STREAM_RESUME, VM_STREAM_APPEND };
FILE *vm_outdir_stream(vm_outdir *o, const char *name, int mode, char *msg, int len);
int vm_outdir_mkdir(vm_outdir *o, const char *name, char *msg, int len);
/* A file written whole: a stream on NAME.tmp; commit flushes, closes and renames it
 * over NAME (durable: fsync of the file and, after the rename, of its folder); discard
 * closes and removes it. A NAME that exists and is not this run's is never replaced. */
FILE *vm_outdir_create(vm_outdir *o, const char *name, char *msg, int len);
int vm_outdir_commit(vm_outdir *o, FILE *f, int durable, char *msg, int len);
void vm_outdir_discard(vm_outdir *o, FILE *f);
/* The whole of a file of the folder (malloc'd, NUL-terminated); VM_ENOTFOUND if absent. */
int vm_outdir_slurp(vm_outdir *o, const char *name, char **buf, size_t *n, char *msg, int len);
/* Remove everything this run made (a run that failed to start leaves nothing). */
void vm_outdir_remove_own(vm_outdir *o, vm_diag *d);

/* ---- helpers ---- */
int vm_mkdir_p(const char *path);
double vm_now(void); /* monotonic seconds */
/* FNV-1a 64 of n bytes, continuing from h (VM_HASH64_INIT to start). */
#define VM_HASH64_INIT 0xcbf29ce484222325ull
uint64_t vm_hash64(const void *p, size_t n, uint64_t h);

#endif
