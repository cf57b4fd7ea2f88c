/* Finding, loading and validating plugin shared objects.
 * Search order: $VMFLOW_PLUGIN_PATH (colon-separated), then next to libvmflow
 * (<libdir>/plugins in the build tree, <libdir>/vmflow/plugins when installed), then the
 * configured install directory. A plugin NAME lives in the file NAME.so, and NAME is an
 * identifier, so a pipeline can only name plugins, never paths. Every folder on the search
 * path is trusted code: loading runs the object's constructors. Folders are made absolute
 * when the registry is created (a relative entry of $VMFLOW_PLUGIN_PATH is taken against
 * the working directory once, not again after a chdir) and empty entries are skipped. */
#define _GNU_SOURCE
#include <ctype.h>
#include <dirent.h>
#include <dlfcn.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config/config.h"

#ifndef VMFLOW_INSTALL_PLUGIN_DIR
#define VMFLOW_INSTALL_PLUGIN_DIR "/usr/local/lib/vmflow/plugins"
#endif

/* A loaded plugin. desc is the core's own copy of its descriptor, settled at load: the
 * fields of the ABI it was built against, and zeros (no hook) for those it predates; the
 * core calls the plugin only through it. */
typedef struct lib {
	char *path;
	void *handle;
	vm_plugin *desc;
} lib;

struct vm_registry {
	lib *libs;
	int nlibs;
	char **dirs;
	int ndirs;
	char **names;
	int nnames;
};

const char *vm_kind_name(vm_kind k)
{
	switch (k) {
	case VM_KIND_ENERGY: return "energy";
	case VM_KIND_FORCE: return "force";
	case VM_KIND_DISSIPATION: return "dissipation";
	case VM_KIND_BOUNDARY: return "boundary";
	case VM_KIND_OBSERVER: return "observer";
	case VM_KIND_INTEGRATOR: return "integrator";
	}
	return "unknown";
}

static void add_dir(vm_registry *r, const char *d)
{
	if (!*d)
		return;
	for (int i = 0; i < r->ndirs; i++)
		if (!strcmp(r->dirs[i], d))
			return;
	r->dirs = realloc(r->dirs, (r->ndirs + 2) * sizeof(char *));
	r->dirs[r->ndirs++] = strdup(d);
	r->dirs[r->ndirs] = NULL;
}

vm_registry *vm_registry_new(void)
{
	vm_registry *r = calloc(1, sizeof(*r));
	const char *env = getenv("VMFLOW_PLUGIN_PATH");
	if (env) {
		char *copy = strdup(env), *save = NULL;
		for (char *t = strtok_r(copy, ":", &save); t; t = strtok_r(NULL, ":", &save)) {
			char *abs = realpath(t, NULL);
			if (abs)
				add_dir(r, abs);
			free(abs);
		}
		free(copy);
	}
	Dl_info info;
	if (dladdr((void *)&vm_registry_new, &info) && info.dli_fname) {
		char buf[4096];
		snprintf(buf, sizeof buf, "%s", info.dli_fname);
		char *slash = strrchr(buf, '/');
		if (slash) {
			*slash = 0;
			char d[4200];
			snprintf(d, sizeof d, "%s/plugins", buf);
			if (access(d, R_OK) == 0)
				add_dir(r, d);
			snprintf(d, sizeof d, "%s/vmflow/plugins", buf);
			if (access(d, R_OK) == 0)
				add_dir(r, d);
		}
	}
	add_dir(r, VMFLOW_INSTALL_PLUGIN_DIR);
	if (!r->dirs) {
		r->dirs = calloc(1, sizeof(char *));
	}
	return r;
}

void vm_registry_free(vm_registry *r)
{
	if (!r)
		return;
	for (int i = 0; i < r->nlibs; i++) {
		free(r->libs[i].path);
		free(r->libs[i].desc);
		/* handles stay open until exit: the plugins' strings and tables are theirs */
	}
	free(r->libs);
	for (int i = 0; i < r->ndirs; i++)
		free(r->dirs[i]);
	free(r->dirs);
	for (int i = 0; i < r->nnames; i++)
		free(r->names[i]);
	free(r->names);
	free(r);
}

const char *const *vm_registry_dirs(vm_registry *r)
{
	return (const char *const *)r->dirs;
}

static int fn_needed(const vm_plugin *p, const char **missing)
{
	switch (p->kind) {
	case VM_KIND_ENERGY:
	case VM_KIND_FORCE:
		*missing = "compute or cell_forces";
		return p->compute != NULL || p->cell_forces != NULL;
	case VM_KIND_DISSIPATION:
		*missing = "solve";
		return p->solve != NULL;
	case VM_KIND_OBSERVER:
		*missing = "sample";
		return p->sample != NULL;
	case VM_KIND_INTEGRATOR:
		*missing = "step";
		return p->step != NULL;
	case VM_KIND_BOUNDARY:
		*missing = "";
		return 1;
	}
	*missing = "a valid kind";
	return 0;
}

/* The slot keys the core fills beside every plugin's own parameters */
static const char *const core_keys[] = {"plugin", "every", "interval", "window", "dt", NULL};

static int validate(const vm_plugin *p, const char *path, char *err, int errlen)
{
	if (p->abi_major != VM_ABI_MAJOR || p->abi_minor > VM_ABI_MINOR) {
		snprintf(err, errlen, "%s: plugin built for vmflow ABI %u.%u; this vmflow has "
			 "ABI %d.%d (rebuild the plugin against this vmflow%s)",
			 path, p->abi_major, p->abi_minor, VM_ABI_MAJOR, VM_ABI_MINOR,
			 p->abi_major < VM_ABI_MAJOR ? "; docs/plugin-guide.md, \"From ABI 1 to 2\", "
						       "says what to change in its source"
						     : "");
		return VM_EABI;
	}
	/* the descriptor as long as its minor's: 2.0 to 2.2 end where check_ctx is, 2.3 and
	 * 2.4 where confine_at is (in what was their first reserved slot) */
	size_t minsize = p->abi_minor < 3   ? offsetof(vm_plugin, check_ctx)
			 : p->abi_minor < 5 ? offsetof(vm_plugin, confine_at)
					    : offsetof(vm_plugin, reserved);
	if (p->size < minsize) {
		snprintf(err, errlen, "%s: descriptor size %u is smaller than ABI %d.%d needs (%zu)",
			 path, p->size, VM_ABI_MAJOR, p->abi_minor, minsize);
		return VM_EABI;
	}
	if (!p->name || !*p->name || !p->doc || !*p->doc) {
		snprintf(err, errlen, "%s: descriptor has an empty name or doc", path);
		return VM_EPLUGIN;
	}
	const char *missing;
	if (!fn_needed(p, &missing)) {
		snprintf(err, errlen, "%s: %s plugin '%s' has no %s function", path,
			 vm_kind_name(p->kind), p->name, missing);
		return VM_EPLUGIN;
	}
	/* confine_at stands in for confine after a T1 pass only, on the vertices the pass
	 * moved: the step's confine must have held every other */
	if (p->abi_minor >= 5 && p->confine_at && !p->confine) {
		snprintf(err, errlen, "%s: %s plugin '%s' has confine_at but no confine function "
			 "(confine_at holds only the vertices a T1 pass moved; confine, after "
			 "each step, all of them)", path, vm_kind_name(p->kind), p->name);
		return VM_EPLUGIN;
	}
	if (p->nparams < 0 || (p->nparams > 0 && (!p->params || !p->config_size))) {
		snprintf(err, errlen, "%s: parameter table of '%s' is inconsistent", path, p->name);
		return VM_EPLUGIN;
	}
	for (int i = 0; i < p->nparams; i++) {
		const vm_param *q = &p->params[i];
		size_t need = q->type == VM_PARAM_DOUBLE   ? sizeof(double)
			      : q->type == VM_PARAM_INT    ? sizeof(long)
			      : q->type == VM_PARAM_BOOL   ? sizeof(int)
			      : q->type == VM_PARAM_STRING ? VM_STRING_MAX
			      : q->type == VM_PARAM_CHOICE ? sizeof(int)
							   : sizeof(vm_typed);
		/* the types of the plugin's ABI: CHOICE is 2.3's */
		vm_param_type last = p->abi_minor < 3 ? VM_PARAM_TYPED : VM_PARAM_CHOICE;
		if (!q->name || !*q->name || !q->doc || q->type < VM_PARAM_DOUBLE ||
		    q->type > last || q->offset + need > p->config_size) {
			snprintf(err, errlen, "%s: parameter %d of '%s' is malformed", path, i,
				 p->name);
			return VM_EPLUGIN;
		}
		if (q->type == VM_PARAM_CHOICE && (!q->choices || !q->choices[0])) {
			snprintf(err, errlen, "%s: parameter '%s' of '%s' is a choice with no "
				 "choices (a NULL-terminated list of strings)", path, q->name,
				 p->name);
			return VM_EPLUGIN;
		}
		for (const char *const *k = core_keys; *k; k++)
			if (!strcmp(q->name, *k)) {
				snprintf(err, errlen, "%s: parameter '%s' of '%s' is a key the core "
					 "fills for every plugin; name it otherwise", path, *k,
					 p->name);
				return VM_EPLUGIN;
			}
	}
	return VM_OK;
}

int vm_registry_load_file(vm_registry *r, const char *path, const vm_plugin **out, char *err,
			  int errlen)
{
	for (int i = 0; i < r->nlibs; i++)
		if (!strcmp(r->libs[i].path, path)) {
			*out = r->libs[i].desc;
			return VM_OK;
		}
	dlerror();
	void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
	if (!h) {
		const char *e = dlerror();
		snprintf(err, errlen, "%s: cannot load plugin: %s", path, e ? e : "dlopen failed");
		return VM_EPLUGIN;
	}
	void *sym = dlsym(h, VM_PLUGIN_ENTRY_SYMBOL);
	if (!sym) {
		snprintf(err, errlen, "%s: not a vmflow plugin: no symbol '%s' (use VM_PLUGIN_EXPORT)",
			 path, VM_PLUGIN_ENTRY_SYMBOL);
		dlclose(h);
		return VM_EPLUGIN;
	}
	vm_plugin_entry_fn fn;
	memcpy(&fn, &sym, sizeof fn);
	const vm_plugin *p = fn();
	if (!p) {
		snprintf(err, errlen, "%s: %s() returned NULL", path, VM_PLUGIN_ENTRY_SYMBOL);
		dlclose(h);
		return VM_EPLUGIN;
	}
	int rc = validate(p, path, err, errlen);
	if (rc) {
		dlclose(h);
		return rc;
	}
	vm_plugin *hooks = calloc(1, sizeof *hooks);
	char *dup = strdup(path); /* every later load compares it */
	lib *grown = hooks && dup ? realloc(r->libs, (r->nlibs + 1) * sizeof(lib)) : NULL;
	if (!grown) {
		free(hooks);
		free(dup);
		dlclose(h);
		snprintf(err, errlen, "%s: out of memory", path);
		return VM_ENOMEM;
	}
	memcpy(hooks, p, p->size < sizeof *hooks ? p->size : sizeof *hooks);
	if (p->abi_minor < 1) /* hooks of ABI 2.1, in slots that were reserved before */
		hooks->noise = NULL;
	if (p->abi_minor < 2) /* ABI 2.2's, likewise */
		hooks->confine = NULL;
	if (p->abi_minor < 3) { /* ABI 2.3's, in what were 2.2's reserved slots */
		hooks->check_ctx = NULL;
		hooks->prepare_ctx = NULL;
	}
	if (p->abi_minor < 5) /* ABI 2.5's, in what was 2.4's first reserved slot */
		hooks->confine_at = NULL;
	hooks->flags &= p->abi_minor < 1 ? VM_PLUGIN_ADAPTIVE : ~0ull;
	r->libs = grown;
	r->libs[r->nlibs++] = (lib){dup, h, hooks};
	*out = hooks; /* the core's copy from the first load on, as for every later one */
	return VM_OK;
}

int vm_plugin_name_ok(const char *name)
{
	size_t n = 0;
	for (; name[n]; n++)
		if (!(isalnum((unsigned char)name[n]) || name[n] == '_'))
			return 0;
	return n > 0 && n <= VM_PLUGIN_NAME_MAX;
}

/* "A, B and C" of the search path, for messages */
static void dirs_text(const vm_registry *r, char *buf, size_t len)
{
	buf[0] = 0;
	for (int d = 0; d < r->ndirs; d++)
		snprintf(buf + strlen(buf), len - strlen(buf), "%s%s",
			 d == 0 ? "" : d == r->ndirs - 1 ? " and " : ", ", r->dirs[d]);
	if (!r->ndirs)
		snprintf(buf, len, "no folder");
}

int vm_registry_get(vm_registry *r, const char *name, const vm_plugin **out, const char **path,
		    char *err, int errlen)
{
	/* checked before any file is looked at: a name is never a path */
	if (!vm_plugin_name_ok(name)) {
		snprintf(err, errlen, "'%s' is not a plugin name: letters, digits and '_' only "
			 "(at most %d), never a path", name, VM_PLUGIN_NAME_MAX);
		return VM_EINVAL;
	}
	for (int i = 0; i < r->nlibs; i++)
		if (!strcmp(r->libs[i].desc->name, name)) {
			*out = r->libs[i].desc;
			if (path)
				*path = r->libs[i].path;
			return VM_OK;
		}
	for (int d = 0; d < r->ndirs; d++) {
		char file[4400];
		snprintf(file, sizeof file, "%s/%s.so", r->dirs[d], name);
		if (access(file, F_OK) != 0)
			continue;
		int rc = vm_registry_load_file(r, file, out, err, errlen);
		if (rc)
			return rc;
		if (strcmp((*out)->name, name)) {
			snprintf(err, errlen, "%s: file is named for plugin '%s' but declares '%s'",
				 file, name, (*out)->name);
			return VM_EPLUGIN;
		}
		if (path)
			*path = r->libs[r->nlibs - 1].path;
		return VM_OK;
	}
	const char **names;
	int n = vm_registry_list(r, (const char *const **)&names);
	const char *s = vm_suggest(name, names, n);
	char list[1024] = "";
	for (int i = 0; i < n; i++)
		snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "",
			 names[i]);
	char dirs[2048];
	dirs_text(r, dirs, sizeof dirs);
	snprintf(err, errlen, "unknown plugin '%s'%s%s%s; known: %s (searched %s: the search path "
		 "is $VMFLOW_PLUGIN_PATH, then the plugins next to libvmflow, then the install "
		 "folder)", name, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "",
		 n ? list : "none", dirs);
	return VM_ENOTFOUND;
}

static int cmpstr(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

int vm_registry_list(vm_registry *r, const char *const **names)
{
	for (int i = 0; i < r->nnames; i++)
		free(r->names[i]);
	r->nnames = 0;
	for (int d = 0; d < r->ndirs; d++) {
		DIR *dir = opendir(r->dirs[d]);
		if (!dir)
			continue;
		struct dirent *e;
		while ((e = readdir(dir))) {
			size_t l = strlen(e->d_name);
			if (l < 4 || strcmp(e->d_name + l - 3, ".so"))
				continue;
			char nm[256];
			snprintf(nm, sizeof nm, "%.*s", (int)(l - 3), e->d_name);
			if (!vm_plugin_name_ok(nm))
				continue;
			int dup = 0;
			for (int i = 0; i < r->nnames; i++)
				dup |= !strcmp(r->names[i], nm);
			if (dup)
				continue;
			char **grown = realloc(r->names, (r->nnames + 1) * sizeof(char *));
			char *s = grown ? strdup(nm) : NULL;
			if (grown)
				r->names = grown;
			if (s) /* out of memory: the list is the names it could keep */
				r->names[r->nnames++] = s;
		}
		closedir(dir);
	}
	qsort(r->names, r->nnames, sizeof(char *), cmpstr);
	*names = (const char *const *)r->names;
	return r->nnames;
}
