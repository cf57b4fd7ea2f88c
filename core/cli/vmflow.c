/* vmflow: the command line. Subcommands run, check, eval, plugins. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <libgen.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../src/internal.h"

#ifndef VMFLOW_VERSION
#define VMFLOW_VERSION "0.0.0"
#endif

static volatile sig_atomic_t stop_flag;

/* the signal's number: summary.json's stopped_by names it */
static void on_signal(int sig)
{
	stop_flag = sig;
}

static const char usage[] =
	"usage: vmflow <command> [options]\n"
	"\n"
	"Vertex-model simulations of epithelial tissue, composed from YAML pipelines.\n"
	"\n"
	"commands (vmflow COMMAND --help for each one's options):\n"
	"  run FILE.yaml [-o DIR] [--set KEY=VALUE]...   run every stage of a pipeline\n"
	"  run --resume DIR                              continue a stopped run, bit for bit\n"
	"  check FILE.yaml [--set KEY=VALUE]...          validate only; writes nothing\n"
	"  eval FILE.yaml --state IN.json --out OUT.json forces and velocities of one state\n"
	"  sweep expand|collect|status ...               parameter sweeps (docs/sweeps.md)\n"
	"  movie DIR [--fps N]                           DIR/movie.mp4 from rendered frames\n"
	"  plugins [NAME] [--markdown]                   the plugins found, or one's parameters\n"
	"\n"
	"  -h, --help        this text;  -V, --version  the version\n"
	"\n"
	"environment:\n"
	"  VMFLOW_PLUGIN_PATH  colon-separated folders searched first for NAME.so (trusted\n"
	"                      code: see docs/plugin-guide.md)\n"
	"\n"
	"example:\n"
	"  vmflow run configs/quickstart.yaml -o out/quick --set stages.0.until=50\n";

#define SET_HELP                                                                 \
	"  --set KEY=VALUE   override a value (VALUE is YAML), e.g. --set forces.0.K_P=0.04,\n" \
	"                    --set dissipation.plugin=internal, --set tissue.cells=[24,10];\n" \
	"                    KEY is keys and list indices joined by dots\n"

static const char help_run[] =
	"usage: vmflow run FILE.yaml [-o DIR] [--set KEY=VALUE]... [--state IN.json] [options]\n"
	"       vmflow run --resume DIR [options]\n"
	"\n"
	"Validate FILE, then run every stage. Outputs go to DIR (default: the file's 'output'\n"
	"key, else out/<file name>): pipeline.resolved.yaml, summary.json, state_final.json,\n"
	"a checkpoint, and each observer's files. Ctrl-C, SIGTERM, SIGHUP or SIGPIPE ends the\n"
	"run cleanly with a checkpoint (exit 130); --resume DIR continues it.\n"
	"\n"
	"options:\n"
	"  -o, --output DIR  output directory: a new or empty folder, or one holding only\n"
	"                    files of your own; locked while the run lasts\n"
	"  --overwrite       DIR may hold an earlier run: remove the files it wrote (listed\n"
	"                    in DIR/.vmflow-files; nothing else) and run anew\n" SET_HELP
	"  --state IN.json   start from this state instead of the pipeline's tissue\n"
	"  --resume DIR      continue the run in DIR from DIR/checkpoint (no FILE, -o, --set);\n"
	"                    a finished run is left as it is (exit 0, nothing written)\n"
	"  --threads N       run on N threads, overriding the pipeline's 'threads' key (default\n"
	"                    1); the results are the same bit for bit for every N, and\n"
	"                    --resume DIR --threads N continues a run on another number\n"
	"  --max-steps N     end cleanly after N steps of this invocation (0: write the starting\n"
	"                    state only); summary.json then says \"status\": \"stopped\"\n"
	"  -q, --quiet       no progress line\n"
	"  -h, --help        this text\n";

static const char help_check[] =
	"usage: vmflow check FILE.yaml [--set KEY=VALUE]... [--state IN.json]\n"
	"\n"
	"Validate FILE and every plugin it names, build the tissue and start the plugins, and\n"
	"print every error with file:line:column. Writes nothing.\n"
	"\n"
	"options:\n" SET_HELP
	"  --state IN.json   check against this starting state\n"
	"  -h, --help        this text\n";

static const char help_eval[] =
	"usage: vmflow eval FILE.yaml --state IN.json --out OUT.json [--set KEY=VALUE]...\n"
	"\n"
	"The forces and velocities of one state under the plugins of the stage its time falls\n"
	"in (the last stage for a state at or after the end), written as a state with force\n"
	"and velocity. No step is taken.\n"
	"\n"
	"options:\n"
	"  --state IN.json   the state\n"
	"  --out OUT.json    where to write it\n" SET_HELP
	"  -h, --help        this text\n";

static const char help_plugins[] =
	"usage: vmflow plugins [NAME] [--markdown]\n"
	"\n"
	"List the plugins found on the search path, by kind, with the folders searched; with\n"
	"NAME, that plugin's parameters (type, default, range, meaning).\n"
	"\n"
	"options:\n"
	"  --markdown        the configuration reference (docs/config-reference.md)\n"
	"  -h, --help        this text\n";

static const char help_movie[] =
	"usage: vmflow movie DIR [--fps N]\n"
	"\n"
	"DIR/movie.mp4 from the render observer's frames in DIR/frames, with ffmpeg.\n"
	"\n"
	"options:\n"
	"  --fps N           frames per second, 1 to 240 (default 10)\n"
	"  -h, --help        this text\n";

typedef struct args {
	const char *file, *out, *state, *evalout, *name, *resume;
	const char *sets[256];
	int nsets, quiet, markdown, overwrite;
	long max_steps; /* -1: no limit */
	int threads;    /* --threads N; 0: the pipeline's */
} args;

static int parse_args(int argc, char **argv, args *a, const char *help)
{
	static const struct option opts[] = {
		{"set", required_argument, 0, 's'},    {"output", required_argument, 0, 'o'},
		{"state", required_argument, 0, 'S'},  {"out", required_argument, 0, 'O'},
		{"quiet", no_argument, 0, 'q'},        {"markdown", no_argument, 0, 'm'},
		{"help", no_argument, 0, 'h'},         {"max-steps", required_argument, 0, 'n'},
		{"resume", required_argument, 0, 'R'}, {"overwrite", no_argument, 0, 'W'},
		{"threads", required_argument, 0, 'T'}, {0, 0, 0, 0}};
	int c;
	optind = 1;
	while ((c = getopt_long(argc, argv, "o:qh", opts, NULL)) != -1) {
		switch (c) {
		case 's':
			if (a->nsets == 256) {
				fprintf(stderr, "vmflow: error: more than 256 --set options\n");
				return -1;
			}
			a->sets[a->nsets++] = optarg;
			break;
		case 'o': a->out = optarg; break;
		case 'S': a->state = optarg; break;
		case 'O': a->evalout = optarg; break;
		case 'q': a->quiet = 1; break;
		case 'R': a->resume = optarg; break;
		case 'W': a->overwrite = 1; break;
		case 'n': {
			char *end;
			a->max_steps = strtol(optarg, &end, 10);
			if (*end || end == optarg || a->max_steps < 0) {
				fprintf(stderr, "vmflow: error: --max-steps %s: expected a whole number "
					">= 0 (0: write the starting state and samples only)\n", optarg);
				return -1;
			}
			break;
		}
		case 'T': {
			char *end;
			long n = strtol(optarg, &end, 10);
			if (*end || end == optarg || n < 1 || n > VM_THREADS_MAX) {
				fprintf(stderr, "vmflow: error: --threads %s: expected a whole number "
					"from 1 to %d\n", optarg, VM_THREADS_MAX);
				return -1;
			}
			a->threads = (int)n;
			break;
		}
		case 'm': a->markdown = 1; break;
		case 'h': fputs(help, stdout); exit(0);
		default: fputs(help, stderr); return -1;
		}
	}
	if (optind < argc)
		a->file = argv[optind++];
	if (optind < argc) {
		fprintf(stderr, "vmflow: error: unexpected argument '%s'\n", argv[optind]);
		return -1;
	}
	return 0;
}

/* One plugin's parameters as the reference's markdown (where the keys every plugin of
 * its kind takes have their own table) or as text lines (with those keys). */
static void describe(const vm_plugin *p, const char *path, int md)
{
	int nc;
	const vm_param *common = vm_slot_common(p->kind, &nc);
	if (md) {
		printf("### `%s` (%s)\n\n%s\n\n", p->name, vm_kind_name(p->kind), p->doc);
		if (nc)
			printf("Besides the keys of every %s (above):\n\n", vm_kind_name(p->kind));
		if (!p->nparams)
			printf("No parameters of its own.\n\n");
		vm_params_describe(stdout, p->params, p->nparams, 1);
		if (p->nparams)
			printf("\n");
		return;
	}
	printf("%s: %s plugin\n  %s\n  file: %s\n", p->name, vm_kind_name(p->kind), p->doc,
	       path ? path : "?");
	vm_params_describe(stdout, common, nc, 0);
	if (p->kind == VM_KIND_OBSERVER)
		printf("  %-16s %-10s default %-12s  when it samples: a stage name, [t_start, "
		       "t_end], {stage, from, to} or {stage, last}\n", "window", "window",
		       "(the run)");
	vm_params_describe(stdout, p->params, p->nparams, 0);
}

static int cmd_plugins(args *a)
{
	vm_registry *r = vm_registry_new();
	const char *const *names;
	int n = vm_registry_list(r, &names);
	int rc = 0;
	char err[2048];
	if (a->file) {
		const vm_plugin *p;
		const char *path;
		if (vm_registry_get(r, a->file, &p, &path, err, sizeof err)) {
			fprintf(stderr, "vmflow: error: %s\n", err);
			rc = 1;
		} else {
			describe(p, path, a->markdown);
		}
		vm_registry_free(r);
		return rc;
	}
	if (a->markdown) {
		printf("# Configuration reference\n\n"
		       "Generated by `vmflow plugins --markdown` (`make docs`) from the core's "
		       "tables and every plugin's own parameter table; a test fails when this "
		       "file is stale. A type \"number or per-type list\" takes one number for "
		       "every cell type or a list with one per type (`p0: [1, 3.85]`).\n\n");
		vm_pipeline_describe(stdout);
	} else {
		printf("plugins found in:");
		for (const char *const *d = vm_registry_dirs(r); *d; d++)
			printf(" %s", *d);
		printf("\n");
	}
	/* copy the names: loading a plugin may not touch the list, but be safe */
	char **copy = calloc(n ? n : 1, sizeof(char *));
	for (int i = 0; i < n; i++)
		copy[i] = strdup(names[i]);
	for (int k = VM_KIND_ENERGY; k <= VM_KIND_INTEGRATOR; k++) {
		int header = 0;
		for (int i = 0; i < n; i++) {
			const vm_plugin *p;
			const char *path;
			if (vm_registry_get(r, copy[i], &p, &path, err, sizeof err)) {
				if (k == VM_KIND_ENERGY)
					fprintf(stderr, "vmflow: warning: %s\n", err);
				continue;
			}
			if ((int)p->kind != k)
				continue;
			if (a->markdown) {
				if (!header)
					printf("## %s plugins\n\n", vm_kind_name(p->kind));
				describe(p, path, 1);
			} else {
				if (!header)
					printf("%s:\n", vm_kind_name(p->kind));
				printf("  %-16s %s\n", p->name, p->doc);
			}
			header = 1;
		}
	}
	for (int i = 0; i < n; i++)
		free(copy[i]);
	free(copy);
	vm_registry_free(r);
	return 0;
}

static void default_outdir(const vm_pipeline *pl, const char *file, char *buf, size_t len)
{
	if (pl->output[0]) {
		snprintf(buf, len, "%s", pl->output);
		return;
	}
	char *dup = strdup(file);
	char *b = basename(dup), *dot = strrchr(b, '.');
	if (dot)
		*dot = 0;
	snprintf(buf, len, "out/%s", b);
	free(dup);
}

/* The run's closing line: what its folder holds now, however the run ended (a file it
 * could not write, a state a stopped run never reached, an observer that made nothing is
 * not named). The core's files first, then the observers' files counted and named by
 * their entries at the top of the folder; read from the folder's own list of what vmflow
 * made there (.vmflow-files) with lstat, never assumed. A state_last_good.json that this
 * invocation did not write (kept_good 0) is an earlier attempt's, which failed there and was
 * resumed since: kept (nothing finished is erased), and said to be that attempt's, not
 * this run's end. */
static void say_outputs(const char *dir, int kept_good)
{
	static const char *const core[] = {"pipeline.resolved.yaml", "checkpoint", "summary.json",
					   "state_final.json", "state_last_good.json"};
	enum { NCORE = sizeof core / sizeof core[0], NTOP = 6 };
	char names[1024] = "", tops[NTOP][64], path[8192];
	struct stat st;
	size_t at = 0;
	int ntop = 0, nobs = 0;
	for (int i = 0; i < NCORE; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, core[i]);
		if (!lstat(path, &st) && S_ISREG(st.st_mode))
			at += snprintf(names + at, sizeof names - at, "%s%s%s", at ? ", " : "", core[i],
				       !strcmp(core[i], "state_last_good.json") && !kept_good
					       ? " (an earlier attempt's last sound state)"
					       : "");
	}
	snprintf(path, sizeof path, "%s/.vmflow-files", dir);
	FILE *f = fopen(path, "r");
	char *line = NULL;
	size_t cap = 0;
	ssize_t k;
	while (f && (k = getline(&line, &cap, f)) > 0) {
		if (line[k - 1] == '\n')
			line[--k] = 0;
		int own = 0;
		for (int i = 0; i < NCORE; i++)
			own |= !strcmp(line, core[i]);
		/* folders, temporaries of writes that never finished, lines not of this
		 * folder (the list is as editable as the folder) */
		if (!k || own || line[k - 1] == '/' || line[0] == '/' || strstr(line, "..") ||
		    (k > 4 && !strcmp(line + k - 4, ".tmp")))
			continue;
		snprintf(path, sizeof path, "%s/%s", dir, line);
		if (lstat(path, &st) || !S_ISREG(st.st_mode))
			continue;
		nobs++;
		size_t n = strcspn(line, "/");
		if (line[n])
			n++; /* a folder: "frames/" */
		int seen = 0;
		for (int i = 0; i < ntop && !seen; i++)
			seen = strlen(tops[i]) == n && !strncmp(tops[i], line, n);
		if (!seen && ntop < NTOP && n < sizeof tops[0])
			snprintf(tops[ntop++], sizeof tops[0], "%.*s", (int)n, line);
		else if (!seen)
			ntop = NTOP + 1; /* more than are named */
	}
	free(line);
	if (f)
		fclose(f);
	if (nobs) {
		at += snprintf(names + at, sizeof names - at, "%s%d more file%s: ",
			       at ? ", and " : "", nobs, nobs == 1 ? "" : "s");
		for (int i = 0; i < ntop && i < NTOP; i++)
			at += snprintf(names + at, sizeof names - at, "%s%s", i ? ", " : "",
				       tops[i]);
		if (ntop > NTOP)
			snprintf(names + at, sizeof names - at, ", ...");
	}
	if (names[0])
		fprintf(stderr, "vmflow: outputs in %s/ (%s)\n", dir, names);
	else
		fprintf(stderr, "vmflow: no outputs in %s/\n", dir);
}

/* 1 if the run in dir is finished: its summary.json, written last, says "status":
 * "finished". Its files are then final, and --resume writes none of them (not the
 * summary's clock figures, not the checkpoint, not the lock file's note of who holds the
 * folder). Read without taking the folder's lock: taking it, even for an instant, could
 * make a run starting there then fail (sweep.c's held_locks says so too), and a run at
 * work in the folder has no summary that says "finished" until its last write. Anything
 * else (no summary, one that does not parse, another status) is left to --resume, which
 * says what it finds. So is a summary that says "finished" and names what stopped the run
 * (stopped_by, which a finished run's never has: a hand-edited status): the checkpoint,
 * not the summary, says where the run is, and a warning says why it goes on. */
static int run_finished(const char *dir)
{
	char path[4200], err[256];
	struct stat st;
	size_t len;
	snprintf(path, sizeof path, "%s/summary.json", dir);
	if (lstat(path, &st) || !S_ISREG(st.st_mode))
		return 0;
	char *text = vm_read_input(path, (size_t)1 << 24, &len, err, sizeof err);
	cJSON *j = text ? cJSON_Parse(text) : NULL;
	const cJSON *s = cJSON_GetObjectItemCaseSensitive(j, "status");
	int fin = cJSON_IsString(s) && !strcmp(s->valuestring, "finished");
	const cJSON *by = cJSON_GetObjectItemCaseSensitive(j, "stopped_by");
	if (fin && by) {
		char *said = cJSON_PrintUnformatted(by);
		fprintf(stderr, "vmflow: warning: %s: \"status\": \"finished\" beside "
				"\"stopped_by\": %s (a finished run names no stop; was it edited?): "
				"not taken as finished; resuming from its checkpoint\n",
			path, said ? said : "(out of memory)");
		free(said);
		fin = 0;
	}
	cJSON_Delete(j);
	free(text);
	return fin;
}

static int cmd_run(args *a, int mode)
{
	char resumed[4200];
	if (a->resume) {
		if (mode != 'r' || a->file || a->nsets || a->out || a->state || a->overwrite) {
			fprintf(stderr, "vmflow: error: --resume DIR takes no FILE, -o, --set, "
					"--state or --overwrite: the run continues with "
					"DIR/pipeline.resolved.yaml\n");
			return 2;
		}
		/* nothing finished is rewritten: a finished run resumed (a sweep's rule run
		 * again, a script that resumes every folder) is told so and left as it is */
		if (run_finished(a->resume)) {
			fprintf(stderr, "vmflow: %s: the run is finished (its summary.json says so): "
					"nothing was done, no file of it changed (to run it again: "
					"vmflow run %s/pipeline.resolved.yaml -o ANOTHER_DIR)\n",
				a->resume, a->resume);
			return 0;
		}
		snprintf(resumed, sizeof resumed, "%s/pipeline.resolved.yaml", a->resume);
		a->file = resumed;
		a->out = a->resume;
	}
	if (!a->file) {
		fprintf(stderr, "vmflow: error: missing FILE.yaml\n%s",
			mode == 'c' ? help_check : mode == 'e' ? help_eval : help_run);
		return 2;
	}
	if (a->overwrite && mode != 'r') {
		fprintf(stderr, "vmflow: error: --overwrite is for 'vmflow run' only\n");
		return 2;
	}
	if (a->threads && mode != 'r') {
		fprintf(stderr, "vmflow: error: --threads is for 'vmflow run' only\n");
		return 2;
	}
	if (mode == 'e' && (!a->state || !a->evalout)) {
		fprintf(stderr, "vmflow: error: eval needs --state IN.json and --out OUT.json\n");
		return 2;
	}
	vm_diag d = {0};
	vm_registry *reg = vm_registry_new();
	vm_pipeline *pl = vm_pipeline_load(a->file, a->sets, a->nsets, reg, &d);
	int rc = 0;
	if (!pl) {
		vm_diag_print(&d, stderr);
		fprintf(stderr, "vmflow: %d error%s in %s; nothing was run\n", d.n, d.n == 1 ? "" : "s",
			a->file);
		rc = 1;
		goto out;
	}
	if (a->threads && vm_pipeline_set_threads(pl, a->threads)) {
		fprintf(stderr, "vmflow: error: --threads %d: out of memory; nothing was run\n",
			a->threads);
		rc = 1;
		goto out;
	}
	if (mode == 'c') {
		/* also build the tissue and initialise the plugins, writing nothing */
		vm_run_opts o = {.state_override = a->state};
		vm_run *r;
		if (vm_run_create(&r, pl, &o, &d)) {
			vm_diag_print(&d, stderr);
			rc = 1;
		} else {
			vm_diag_print(&d, stderr); /* its warnings: what a run would be told */
			vm_mesh *m = vm_run_mesh(r);
			printf("%s: ok (%d cells, %d vertices, %d stage%s, ends at t = %g)\n", a->file,
			       m->nc, m->nv, pl->nstages, pl->nstages == 1 ? "" : "s",
			       pl->stages[pl->nstages - 1].until);
			vm_run_free(r);
		}
		goto out;
	}
	char outdir[4096];
	if (a->out)
		snprintf(outdir, sizeof outdir, "%s", a->out);
	else
		default_outdir(pl, a->file, outdir, sizeof outdir);
	vm_run_opts o = {.outdir = mode == 'r' ? outdir : NULL,
			 .stop = &stop_flag,
			 .progress = mode == 'r' && !a->quiet && isatty(2),
			 .notes = mode == 'r' && !a->quiet,
			 .state_override = a->state,
			 .limit_steps = a->max_steps >= 0,
			 .max_steps = a->max_steps,
			 .resume = a->resume != NULL,
			 .eval_only = mode == 'e',
			 .overwrite = a->overwrite};
	/* Ctrl-C, SIGTERM, a closed terminal (SIGHUP) or a reader gone from the pipe it
	 * writes to (SIGPIPE: `vmflow run ... | head -1`) end the run cleanly, with a
	 * checkpoint; caught from before the folder is made, so that a signal during the
	 * start-up stops the run after its first step with a folder --resume accepts */
	struct sigaction sa = {0};
	sa.sa_handler = on_signal;
	if (mode == 'r') {
		sigaction(SIGINT, &sa, NULL);
		sigaction(SIGTERM, &sa, NULL);
		sigaction(SIGHUP, &sa, NULL);
		sigaction(SIGPIPE, &sa, NULL);
	}
	vm_run *r;
	if (vm_run_create(&r, pl, &o, &d)) {
		vm_diag_print(&d, stderr);
		rc = 1;
		goto out;
	}
	if (mode == 'e') {
		if (vm_run_eval(r, &d) || vm_state_write(a->evalout, vm_run_mesh(r),
							  vm_run_ctx(r)->t, 1)) {
			vm_diag_print(&d, stderr);
			if (!d.n)
				fprintf(stderr, "%s: error: cannot write\n", a->evalout);
			rc = 1;
		}
		vm_run_free(r);
		goto out;
	}
	/* what comes now is printed when it happens (a warning at step 3000 of a long run,
	 * not at its end), above the progress line */
	vm_diag_print(&d, stderr);
	vm_diag_free(&d);
	d.echo = stderr;
	d.echo_clear = o.progress;
	vm_ctx *ctx = vm_run_ctx(r);
	long s0 = ctx->step, n0 = ctx->t1_count;
	double w0 = vm_now();
	int er = vm_run_execute(r, &d);
	double wall = vm_now() - w0;
	/* the steps' pace is the stepping's: the watchdog's replay is said apart */
	double replay = vm_run_timing_get(r)->replay, stepping = wall - replay;
	long steps = ctx->step - s0;
	char rp[96] = "", pace[48] = "no steps";
	if (replay > 0)
		snprintf(rp, sizeof rp, ", %.2f s of them the watchdog's replay", replay);
	if (steps > 0 && stepping > 0) /* (no pace where nothing was stepped: not a 0) */
		snprintf(pace, sizeof pace, "%.0f steps/s", steps / stepping);
	/* this invocation's steps, time and T1s; a resumed run's counts before it are the
	 * checkpoint's (summary.json has the run's) */
	fprintf(stderr, "vmflow: %s at t = %g after %ld steps in %.2f s%s (%s, %ld T1s)\n",
		er || ctx->t < pl->stages[pl->nstages - 1].until ? "stopped" : "finished", ctx->t,
		steps, wall, rp, pace, ctx->t1_count - n0);
	say_outputs(outdir, vm_run_kept_last_good(r));
	vm_run_free(r);
	rc = er == VM_EINTERRUPT ? 130 : er ? 1 : 0;
out:
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
	return rc;
}

/* ffmpeg does the encoding: a well-kept tool, found on PATH, never reimplemented */
static int cmd_movie(int argc, char **argv)
{
	const char *dir = NULL;
	long fps = 10;
	for (int i = 2; i < argc; i++) {
		if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
			fputs(help_movie, stdout);
			return 0;
		}
		if (!strcmp(argv[i], "--fps") && i + 1 < argc)
			fps = strtol(argv[++i], NULL, 10);
		else if (!dir && argv[i][0] != '-')
			dir = argv[i];
		else {
			fputs(help_movie, stderr);
			return 2;
		}
	}
	if (!dir || fps < 1 || fps > 240) {
		fprintf(stderr, "usage: vmflow movie DIR [--fps N] (1 <= N <= 240)\n");
		return 2;
	}
	char first[4200];
	snprintf(first, sizeof first, "%s/frames/frame_000000.png", dir);
	if (access(first, R_OK)) {
		fprintf(stderr, "%s: error: no frames (add {plugin: render, every: N} to the "
				"pipeline's observers)\n", first);
		return 1;
	}
	/* ffmpeg opens the file by name: at least never write through a link put there */
	char movie[4200];
	struct stat st;
	snprintf(movie, sizeof movie, "%s/movie.mp4", dir);
	if (!lstat(movie, &st) && !S_ISREG(st.st_mode)) {
		fprintf(stderr, "%s: error: exists and is not a regular file (%s); vmflow writes "
				"no file through a link: remove it\n", movie,
			S_ISLNK(st.st_mode) ? "a symbolic link" : "a folder or device");
		return 1;
	}
	if (system("command -v ffmpeg >/dev/null 2>&1")) {
		fprintf(stderr, "vmflow movie: error: ffmpeg not found; install it (apt-get install "
				"ffmpeg) or run:\n  ffmpeg -framerate %ld -i '%s/frames/frame_%%06d.png' "
				"-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -pix_fmt yuv420p '%s/movie.mp4'\n",
			fps, dir, dir);
		return 1;
	}
	/* ffmpeg reads a name as a URL when it looks like one (a folder named "http:"
	 * would be fetched): every name it gets is "file:" and an absolute path, and only
	 * the file protocol is allowed. It writes a temporary file, renamed over movie.mp4
	 * once complete: a movie.mp4 hard-linked elsewhere is replaced, never written into. */
	char abs[PATH_MAX], in[2 * PATH_MAX + 64], tmp[PATH_MAX + 64];
	if (!realpath(dir, abs)) {
		fprintf(stderr, "%s: error: %s\n", dir, strerror(errno));
		return 1;
	}
	/* the input is a pattern: a '%' of the folder's own name is written '%%' */
	size_t k = 0;
	k += snprintf(in, sizeof in, "file:");
	for (const char *c = abs; *c && k + 2 < sizeof in - 32; c++) {
		if (*c == '%')
			in[k++] = '%';
		in[k++] = *c;
	}
	snprintf(in + k, sizeof in - k, "/frames/frame_%%06d.png");
	snprintf(tmp, sizeof tmp, "%s/movie.mp4.tmp", abs);
	if (!lstat(tmp, &st) && (!S_ISREG(st.st_mode) || unlink(tmp))) {
		fprintf(stderr, "%s: error: exists and cannot be replaced; remove it\n", tmp);
		return 1;
	}
	pid_t pid = fork();
	if (pid == 0) {
		char out[PATH_MAX + 80], rate[32];
		snprintf(out, sizeof out, "file:%s", tmp);
		snprintf(rate, sizeof rate, "%ld", fps);
		execlp("ffmpeg", "ffmpeg", "-nostdin", "-loglevel", "error", "-protocol_whitelist",
		       "file", "-framerate", rate, "-i", in, "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
		       "-pix_fmt", "yuv420p", "-f", "mp4", "-n", out, (char *)NULL);
		_exit(127);
	}
	int status = 0;
	if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) ||
	    lstat(tmp, &st) || !S_ISREG(st.st_mode) || rename(tmp, movie)) {
		fprintf(stderr, "vmflow movie: error: ffmpeg failed on %s/frames\n", dir);
		unlink(tmp);
		return 1;
	}
	printf("%s/movie.mp4\n", dir);
	return 0;
}

int vm_cli_sweep(int argc, char **argv);

int main(int argc, char **argv)
{
	vm_process_tune();
	if (argc < 2) {
		fputs(usage, stderr);
		return 2;
	}
	const char *cmd = argv[1];
	if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
		const char *topic = argc > 2 ? argv[2] : "";
		fputs(!strcmp(topic, "run")	  ? help_run
		      : !strcmp(topic, "check")   ? help_check
		      : !strcmp(topic, "eval")	  ? help_eval
		      : !strcmp(topic, "plugins") ? help_plugins
		      : !strcmp(topic, "movie")	  ? help_movie
						  : usage,
		      stdout);
		return 0;
	}
	if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
		printf("vmflow %s (plugin ABI %d.%d)\n", VMFLOW_VERSION, VM_ABI_MAJOR, VM_ABI_MINOR);
		return 0;
	}
	if (!strcmp(cmd, "movie"))
		return cmd_movie(argc, argv);
	if (!strcmp(cmd, "sweep"))
		return vm_cli_sweep(argc, argv);
	static const struct {
		const char *name, *help;
		int mode;
	} cmds[] = {{"run", help_run, 'r'},
		    {"check", help_check, 'c'},
		    {"eval", help_eval, 'e'},
		    {"plugins", help_plugins, 'p'}};
	for (size_t k = 0; k < sizeof cmds / sizeof cmds[0]; k++) {
		if (strcmp(cmd, cmds[k].name))
			continue;
		args a = {.max_steps = -1};
		if (parse_args(argc - 1, argv + 1, &a, cmds[k].help))
			return 2;
		return cmds[k].mode == 'p' ? cmd_plugins(&a) : cmd_run(&a, cmds[k].mode);
	}
	fprintf(stderr, "vmflow: error: unknown command '%s' (run, check, eval, sweep, movie, "
			"plugins; vmflow --help)\n", cmd);
	return 2;
}
