/* The plugin ABI, version 2.5 (docs/plugin-guide.md; "From ABI 1 to 2" there lists what
 * changed, "What each ABI minor added" the rest: 2.1 random streams and the step, 2.2 the
 * boundary's confine, 2.3 choice parameters, row macros and the hooks check_ctx and
 * prepare_ctx, 2.4 the run's threads in vm_host, 2.5 the boundary's confine_at). Every
 * addition is at the end of its struct or enum, so a plugin built for 2.0 to 2.4 builds
 * and loads unchanged.
 *
 * A plugin is a shared object exporting one symbol, VM_PLUGIN_ENTRY_SYMBOL, that returns a
 * pointer to a const vm_plugin descriptor (use VM_PLUGIN_EXPORT). The descriptor says which
 * ABI it was built against, its size (the struct only grows at the end), its kind and name,
 * a parameter table and its hooks. The loader checks it once and keeps the hooks this
 * version of the ABI knows in a table of its own; the core calls nothing else.
 *
 * Ownership: the core owns the mesh, the configs (filled from YAML through the parameter
 * table into a block of config_size bytes) and the output directory. A plugin owns the state
 * it allocates in init (with malloc/calloc) and frees in finalize. Plugins keep no globals,
 * do no I/O except observers (through vmflow/output.h), and never keep mesh pointers
 * across calls. What a hook needs of the moment it is called in (the positions being
 * evaluated, the junctions a T1 rewired, an observer's window) comes as its arguments;
 * vm_ctx holds only what is true of the run at any time.
 *
 * Return values: VM_OK, or a vm error code after ctx->host->error() has said why:
 * negative is fatal; VM_RETRY (positive) from a right-hand side means the positions asked
 * for gave a non-finite force or velocity, so that a shorter step may succeed.
 */
#ifndef VMFLOW_PLUGIN_H
#define VMFLOW_PLUGIN_H

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#include "vmflow/error.h"
#include "vmflow/geom.h"
#include "vmflow/mesh.h"
#include "vmflow/rng.h"

#define VM_ABI_MAJOR 2
#define VM_ABI_MINOR 5
#define VM_PLUGIN_ENTRY_SYMBOL "vmflow_plugin_entry"

/* A source may say which ABI it is written for (vmflow_add_plugin's ABI argument defines
 * these): another major, or a newer minor than this header's, stops the build here rather
 * than making a plugin that misreads its arguments. */
#if defined(VM_PLUGIN_ABI_MAJOR) && VM_PLUGIN_ABI_MAJOR != VM_ABI_MAJOR
#error "this plugin is written for another vmflow plugin ABI major version than this vmflow's VM_ABI_MAJOR: docs/plugin-guide.md, \"From ABI 1 to 2\", says what to change in its source"
#endif
#if defined(VM_PLUGIN_ABI_MINOR) && VM_PLUGIN_ABI_MINOR > VM_ABI_MINOR
#error "this plugin is written for a newer vmflow plugin ABI minor version than this vmflow's: build it against a newer vmflow"
#endif

typedef enum vm_kind {
	VM_KIND_ENERGY = 1,      /* conservative force -grad E; reports E */
	VM_KIND_FORCE = 2,       /* non-conservative force (e.g. active stress) */
	VM_KIND_DISSIPATION = 3, /* maps forces to velocities: M v = f */
	VM_KIND_BOUNDARY = 4,    /* shapes the tissue, fixes vertices, vetoes T1s */
	VM_KIND_OBSERVER = 5,    /* samples the run and writes outputs */
	VM_KIND_INTEGRATOR = 6,  /* advances positions by one step */
} vm_kind;

const char *vm_kind_name(vm_kind k);

typedef enum vm_param_type {
	VM_PARAM_DOUBLE = 1, /* double */
	VM_PARAM_INT = 2,    /* long */
	VM_PARAM_BOOL = 3,   /* int 0/1 */
	VM_PARAM_STRING = 4, /* char[VM_STRING_MAX]; with choices, one of them */
	VM_PARAM_TYPED = 5,  /* vm_typed: a number, or a list with one number per cell type */
	VM_PARAM_CHOICE = 6, /* ABI 2.3. int: the index in choices of the string given */
} vm_param_type;

#define VM_STRING_MAX 256

/* A per-cell-type number: n = 1 applies to every type; types past a list's end take its
 * last entry (plugins reject lists shorter than the tissue's number of types at init). */
typedef struct vm_typed {
	int n;
	double v[VM_MAX_TYPES];
} vm_typed;

static inline double vm_typed_get(const vm_typed *t, int type)
{
	return t->v[type < t->n ? type : t->n - 1];
}

enum {
	/* may be absent (no default): doubles read NaN, strings "", typed n = 0, choices -1 */
	VM_PARAM_OPTIONAL = 1,
};

typedef struct vm_param {
	const char *name;          /* YAML key, equal to the C field it fills */
	vm_param_type type;
	size_t offset;             /* offsetof into the plugin's config struct */
	const char *def;           /* default as YAML text; NULL = required (unless OPTIONAL) */
	double min, max;           /* inclusive bounds for numbers (every entry of a TYPED) */
	const char *doc;           /* one line */
	const char *const *choices; /* NULL-terminated allowed values for strings, or NULL */
	unsigned flags;
} vm_param;

/* ABI 2.3: rows of a parameter table, one macro per type. T is the plugin's config struct
 * and f its field, whose name is the YAML key; def is the default as YAML text, NULL for
 * a required parameter; lo, hi the inclusive bounds of numbers (of every entry of a
 * TYPED). A CHOICE fills an int with the index in choices (a NULL-terminated list of
 * strings) of the value given. VM_ROW_OPTIONAL(TYPE, T, f, lo, hi, doc) is a parameter
 * that may be absent (VM_PARAM_OPTIONAL; its choices, for a CHOICE, in
 * VM_ROW_OPTIONAL_CHOICE). The rows are the same structs as written out in full, so a
 * table may mix both. */
#define VM_ROW_(T, f, type, def, lo, hi, doc, choices, flags)                  \
	{#f, type, offsetof(T, f), def, lo, hi, doc, choices, flags}
#define VM_ROW_DOUBLE(T, f, def, lo, hi, doc)                                  \
	VM_ROW_(T, f, VM_PARAM_DOUBLE, def, lo, hi, doc, NULL, 0)
#define VM_ROW_INT(T, f, def, lo, hi, doc)                                     \
	VM_ROW_(T, f, VM_PARAM_INT, def, lo, hi, doc, NULL, 0)
#define VM_ROW_BOOL(T, f, def, doc) VM_ROW_(T, f, VM_PARAM_BOOL, def, 0, 0, doc, NULL, 0)
#define VM_ROW_STRING(T, f, def, doc)                                          \
	VM_ROW_(T, f, VM_PARAM_STRING, def, 0, 0, doc, NULL, 0)
#define VM_ROW_TYPED(T, f, def, lo, hi, doc)                                   \
	VM_ROW_(T, f, VM_PARAM_TYPED, def, lo, hi, doc, NULL, 0)
#define VM_ROW_CHOICE(T, f, def, choices, doc)                                 \
	VM_ROW_(T, f, VM_PARAM_CHOICE, def, 0, 0, doc, choices, 0)
#define VM_ROW_OPTIONAL(TYPE, T, f, lo, hi, doc)                               \
	VM_ROW_(T, f, VM_PARAM_##TYPE, NULL, lo, hi, doc, NULL, VM_PARAM_OPTIONAL)
#define VM_ROW_OPTIONAL_CHOICE(T, f, choices, doc)                             \
	VM_ROW_(T, f, VM_PARAM_CHOICE, NULL, 0, 0, doc, choices, VM_PARAM_OPTIONAL)

struct vm_ctx;
struct vm_eval;

/* Functions the core lends to plugins (SQLite-style). */
typedef struct vm_host {
	/* Record why the plugin failed, and return code (one of vm's codes, say VM_ENOMEM,
	 * VM_EIO, VM_ECONFIG, VM_ENUMERIC, VM_EPLUGIN), so that a hook can end with
	 * `return ctx->host->error(ctx, VM_EIO, "cannot write %s", name);`. */
	int (*error)(struct vm_ctx *ctx, int code, const char *fmt, ...)
		__attribute__((format(printf, 3, 4)));
	void (*log)(struct vm_ctx *ctx, const char *fmt, ...)
		__attribute__((format(printf, 2, 3)));
	/* Add a scalar or a string to the run's summary.json (non-finite numbers are written
	 * as null). Later calls with the same key replace earlier ones. A value not measured
	 * is never a placeholder: report it with vm_summary_null (below), null and its reason
	 * under KEY_reason; a number reported for KEY later drops KEY_reason. */
	void (*summary)(struct vm_ctx *ctx, const char *key, double value);
	void (*summary_text)(struct vm_ctx *ctx, const char *key, const char *value);

	/* ABI 2.1. The calling instance's own random stream, derived from the run's seed, the
	 * stage the instance starts in and its slot (so independent of other plugins, of the
	 * order of inits and of how many numbers another draws); the core saves it in
	 * checkpoints and restores it after init on resume. Call it in init and keep the
	 * pointer until finalize; elsewhere it returns NULL. */
	vm_rng *(*stream)(struct vm_ctx *ctx);
	/* ABI 2.1. A force whose covariance is the run's friction matrix: out[2 nv] = B xi
	 * with M = B B' (per component), xi[2 nv] given, zero on fixed vertices; what a
	 * thermal force needs (the dissipation plugin's noise hook). VM_EPLUGIN after saying
	 * why when the dissipation plugin has none. */
	int (*friction_noise)(struct vm_ctx *ctx, const struct vm_eval *at, const double *xi,
			      double *out);

	/* ABI 2.4. The run's threads (`threads:` in the pipeline, `vmflow run --threads N`; 1
	 * by default). parallel runs fn(arg, k) for every k in 0 .. n-1, on the run's threads,
	 * and returns when all are done; items may run in any order and on any thread, so a
	 * result is the same for every number of threads when item k's work depends only on
	 * k (write each item's output to its own place; reduce afterwards in a fixed order). */
	int (*threads)(struct vm_ctx *ctx);
	void (*parallel)(struct vm_ctx *ctx, int n, void (*fn)(void *arg, int k), void *arg);
} vm_host;

/* What a plugin sees of the run: true of the run at any time. The time, step and stage
 * are those of the mesh's positions; the loop alone changes them, between steps. */
typedef struct vm_ctx {
	const vm_host *host;
	vm_mesh *mesh;
	double t;            /* time of the mesh's positions */
	double dt;           /* the current stage's integrator step */
	long step;           /* steps taken since the start of the run */
	int stage;           /* index of the current stage */
	const char *stage_name;
	double stage_t0, stage_t1; /* start and end time of the current stage */
	double t_end;        /* end time of the whole run */
	const char *outdir;  /* where observers write; NULL = write nothing */
	double energy;       /* total energy of the last force evaluation */
	long t1_count;       /* T1 transitions so far */
	vm_rng *rng;
	void *core;          /* the core's private run data; plugins ignore it */
} vm_ctx;

/* The suffix of the key that says why KEY is null in summary.json. */
#define VM_SUMMARY_REASON "_reason"

/* KEY not measured: null in summary.json, and why (a sentence) under KEY_reason. */
static inline void vm_summary_null(vm_ctx *ctx, const char *key, const char *why)
{
	char k[256];
	snprintf(k, sizeof k, "%s" VM_SUMMARY_REASON, key);
	ctx->host->summary(ctx, key, __builtin_nan(""));
	ctx->host->summary_text(ctx, k, why);
}

/* An observer's window in words, for messages: "t = 10 to 20", "from t = 10", "the whole
 * run" (its unbounded ends are infinities, which no text should show). */
static inline void vm_window_text(double t0, double t1, char *buf, size_t n)
{
	int lo = t0 > -1e300, hi = t1 < 1e300;
	if (lo && hi)
		snprintf(buf, n, "t = %g to %g", t0, t1);
	else if (lo)
		snprintf(buf, n, "from t = %g", t0);
	else if (hi)
		snprintf(buf, n, "up to t = %g", t1);
	else
		snprintf(buf, n, "the whole run");
}

/* Where a right-hand side is evaluated: the time of an integrator's stage (t + c dt),
 * the positions there, and every cell's geometry at them (computed once by the core for
 * all force plugins; geom->shape only when some force plugin asks for it). */
typedef struct vm_eval {
	double t;
	const double *x;     /* [2 nv] */
	const vm_geom *geom;
	/* ABI 2.1: the step being taken (or, by an adaptive integrator, tried) and its noise
	 * key: the same for every stage of one step, another at the next step (the step's
	 * index in the run; a resumed run gives the same keys). An evaluation outside a step
	 * (the run's start) has the next step's dt and key. */
	double dt;
	long key;
} vm_eval;

/* The right-hand side an integrator calls: the force f[2 nv] and velocity v[2 nv] at time
 * t and positions x. VM_RETRY: non-finite there (a shorter step may do). */
typedef struct vm_rhs {
	int (*eval)(void *data, double t, const double *x, double *f, double *v);
	void *data;
	/* ABI 2.1: an adaptive integrator says the step it is about to try, before that
	 * trial's stages, so that forces see it in at->dt */
	void (*trying)(void *data, double dt);
} vm_rhs;

/* An observer's sampling: its window [t0, t1] (from its `window` key; -inf, +inf
 * without one), its interval in time units, and whether this is the run's last call. */
typedef struct vm_sampling {
	double t0, t1, interval;
	int final;
} vm_sampling;

/* The parameters of the tissue as boundary plugins may adjust them before it is built. */
typedef struct vm_tissue_opts {
	int from_state;             /* 1: the tissue comes from a state file (read only) */
	int periodic_x, periodic_y; /* lattice only: a boundary may turn periodic_y off */
	int nx, ny;                 /* lattice only: cells per row and rows; a boundary may add rows */
} vm_tissue_opts;

typedef struct vm_plugin {
	uint16_t abi_major, abi_minor;
	uint32_t size;       /* sizeof(vm_plugin) the plugin was built with */
	vm_kind kind;
	const char *name;
	const char *doc;     /* one line */
	const vm_param *params;
	int nparams;
	size_t config_size;
	uint64_t flags;      /* VM_PLUGIN_* properties */

	/* All kinds. check: cross-parameter validation before anything runs; write a message
	 * into err and return nonzero to reject (check_ctx, ABI 2.3, does the same through
	 * ctx->host->error and is called instead when set). init/finalize: own state; if init
	 * fails after setting *state, the core still calls finalize(*state). */
	int (*check)(const void *cfg, char *err, size_t errlen);
	int (*init)(void **state, const void *cfg, vm_ctx *ctx);
	void (*finalize)(void *state);

	/* Any kind: write / read the plugin's state for a checkpoint (plain bytes into f). A
	 * resumed run calls init, then load; the result must continue bit for bit as if never
	 * interrupted. Stream observers flush their files in save and remember the offset,
	 * so load can cut them back to it (vmflow/output.h). NULL: the plugin has no state
	 * that outlives a call. */
	int (*save)(void *state, vm_ctx *ctx, FILE *f);
	int (*load)(void *state, vm_ctx *ctx, FILE *f);

	/* energy, force: ADD the force at `at` into f[2 nv]; energy adds E to *energy, and a
	 * force leaves *energy alone (it has none: the core refuses a change there). Or,
	 * instead, cell_forces: forces that each cell's own shape sets, as per-cell
	 * coefficients added into cc (vm_cell_coef in geom.h), which the core applies for all
	 * such plugins in one pass. geom_needs asks for optional parts of the geometry
	 * (VM_GEOM_SHAPE: at->geom->shape). */
	int (*compute)(void *state, vm_ctx *ctx, const vm_eval *at, double *f, double *energy);
	int (*cell_forces)(void *state, vm_ctx *ctx, const vm_eval *at, vm_cell_coef *cc,
			   double *energy);
	uint64_t geom_needs;

	/* dissipation: solve M v = f for v at `at`. topology: the mesh's junctions changed.
	 * rewired lists the n junction ids a T1 pass rewired (their endpoints in mesh->edge
	 * are new); NULL (n = 0) when the whole mesh must be taken anew (after init, too). */
	int (*solve)(void *state, vm_ctx *ctx, const vm_eval *at, const double *f, double *v);
	int (*topology)(void *state, vm_ctx *ctx, const int *rewired, int n);

	/* boundary: prepare before the lattice is built (prepare_ctx, ABI 2.3, the same with
	 * the ctx, called instead when set); setup once the mesh exists (fix vertices, set
	 * types); veto returns 1 to forbid a T1 on junction e. */
	int (*prepare)(void *state, vm_tissue_opts *opts);
	int (*setup)(void *state, vm_ctx *ctx);
	int (*veto)(void *state, const vm_ctx *ctx, int e);

	/* observer: sample now; finish flushes and closes (also on interrupt). */
	int (*sample)(void *state, vm_ctx *ctx, const vm_sampling *s);
	int (*finish)(void *state, vm_ctx *ctx, const vm_sampling *s);

	/* integrator: advance ctx->mesh->x from time ctx->t by one step of *dt, evaluating the
	 * right-hand side through rhs, and leave the step's force and mean velocity
	 * (x_new - x_old) / dt in mesh->f and mesh->v. A fixed-step integrator takes *dt; an
	 * adaptive one (VM_PLUGIN_ADAPTIVE) may take less, never more than dt_max (the time
	 * to the next observer sample or stage end), and says what it took in *dt. */
	int (*step)(void *state, vm_ctx *ctx, const vm_rhs *rhs, double *dt, double dt_max);

	/* dissipation, ABI 2.1, optional: out[2 nv] = B xi for a factor B of the friction
	 * matrix at `at` (M = B B', per component), zero on fixed vertices: a force with
	 * covariance M for unit normal xi[2 nv]. What host->friction_noise calls. */
	int (*noise)(void *state, vm_ctx *ctx, const vm_eval *at, const double *xi, double *out);

	/* boundary, ABI 2.2, optional: the domain's walls. After each step (the integrator's
	 * new positions, before they are wrapped into the box and before the T1 pass), put
	 * every free vertex the step took out of the domain back inside: change
	 * ctx->mesh->x, and ctx->mesh->v by the same displacement over dt, so that v stays
	 * the step's mean velocity (x_new - x_old) / dt. Called again after a T1 pass that
	 * rewired something, with dt = 0: positions only (v carries no T1's move either;
	 * confine_at, ABI 2.5, below, instead when the boundary has it).
	 * A function of the positions alone (no state, no random numbers), so a resumed run
	 * does the same. Returns how many vertices it moved (0: none), or a negative vm
	 * error code after ctx->host->error() has said why. */
	int (*confine)(void *state, vm_ctx *ctx, double dt);

	/* All kinds, ABI 2.3, optional: check (above) reporting as every other hook does,
	 * `return ctx->host->error(ctx, VM_ECONFIG, "...")`. Only ctx->host is of use here:
	 * nothing runs yet (ctx->mesh is NULL, summary and stream do nothing). */
	int (*check_ctx)(const void *cfg, vm_ctx *ctx);
	/* boundary, ABI 2.3, optional: prepare (above) with the run's ctx, before the tissue
	 * exists (ctx->mesh is NULL); errors through ctx->host->error. */
	int (*prepare_ctx)(void *state, vm_ctx *ctx, vm_tissue_opts *opts);

	/* boundary, ABI 2.5, optional, with confine: confine with dt = 0 (positions only) on
	 * the n vertices verts lists (a vertex may be listed more than once), leaving every
	 * other vertex alone; the same return convention, each vertex it moved counted once.
	 * After a T1 pass the core calls it on the vertices the pass's T1s moved instead of
	 * confine(state, ctx, 0), and within the pass on those so far and a T1's two when it
	 * judges that T1 again where the domain holds them: the others were confined after
	 * the step already, so the result must be what confine with dt = 0 would give.
	 * Without it the core calls confine (a pass over every vertex); with it and without
	 * confine a plugin is refused at load. */
	int (*confine_at)(void *state, vm_ctx *ctx, const int *verts, int n);

	void *reserved[3]; /* room to grow within ABI 2 */
} vm_plugin;

#define VM_GEOM_SHAPE 1u

/* vm_plugin.flags: each bit is read for one kind of plugin only (the core asks an
 * integrator whether it is adaptive, a force whether it draws noise, an observer whether
 * it continues), so the kinds' bits may share values; a plugin sets only its own kind's. */

/* An integrator that chooses its own steps (it may take less than ctx->dt and lands on
 * each event); a fixed-step one takes dt, and its stages must be whole numbers of steps. */
#define VM_PLUGIN_ADAPTIVE 1u
/* A force that draws noise (ABI 2.1): it draws once per step (keyed on at->key) and every
 * stage of the step sees the same increment. A fixed-step integrator then is a stochastic
 * scheme (docs/stochastic.md); an adaptive one is refused. */
#define VM_PLUGIN_STOCHASTIC 2u

/* An observer whose state is the bookkeeping of its files (frame numbers, the frames a
 * series lists, a stream's offset), not a measurement: when its parameters change at a
 * stage boundary, the new instance takes the old one's state over (the old one's save,
 * then the new one's init, resuming as after a checkpoint, and load), so that its frames
 * keep their numbers and its series lists every frame. Without it a restarted observer
 * measures anew (its streams still continue: appended, not truncated). */
#define VM_PLUGIN_CONTINUES 2u

#define VM_PLUGIN_INIT                                                         \
	.abi_major = VM_ABI_MAJOR, .abi_minor = VM_ABI_MINOR,                  \
	.size = sizeof(vm_plugin)

#define VM_PLUGIN_EXPORT(desc)                                                 \
	__attribute__((visibility("default"))) const vm_plugin                 \
		*vmflow_plugin_entry(void);                                    \
	const vm_plugin *vmflow_plugin_entry(void) { return &(desc); }

typedef const vm_plugin *(*vm_plugin_entry_fn)(void);

#define VM_NPARAMS(tab) ((int)(sizeof(tab) / sizeof((tab)[0])))

/* Checkpoint helpers: write / read n objects, VM_OK or VM_EIO. */
static inline int vm_put(FILE *f, const void *p, size_t size, size_t n)
{
	return n == 0 || fwrite(p, size, n, f) == n ? VM_OK : VM_EIO;
}
static inline int vm_get(FILE *f, void *p, size_t size, size_t n)
{
	return n == 0 || fread(p, size, n, f) == n ? VM_OK : VM_EIO;
}
/* Bytes left to read in a load() hook's f: a count read from the checkpoint is checked
 * against it before anything is allocated for it (0 if f cannot tell). */
static inline size_t vm_left(FILE *f)
{
	long at = ftell(f), end;
	if (at < 0 || fseek(f, 0, SEEK_END) || (end = ftell(f)) < at || fseek(f, at, SEEK_SET))
		return 0;
	return (size_t)(end - at);
}

#endif
