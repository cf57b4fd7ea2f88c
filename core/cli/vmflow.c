/* vmflow: the command line. Subcommands run, check, eval, plugins. */
#include <getopt.h>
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

static void on_signal(int sig)
{
	(void)sig;
	stop_flag = 1;
}

static const char usage[] =
	"usage: vmflow <command> [options]\n"
	"\n"
	"Vertex-model simulations of epithelial tissue, composed from YAML pipelines.\n"
	"\n"
	"commands:\n"
	"  run FILE.yaml [-o DIR] [--set KEY=VALUE]... [--state IN.json] [--quiet]\n"
	"        validate FILE, then run every stage; outputs go to DIR (default: the\n"
	"        file's 'output' key, else out/<file name>), which must hold no other run\n"
	"  run --resume DIR\n"
	"        continue an interrupted run from DIR/checkpoint, bit for bit\n"
	"  check FILE.yaml [--set KEY=VALUE]...\n"
	"        validate only; prints every error with file:line:column; writes nothing\n"
	"  eval FILE.yaml --state IN.json --out OUT.json [--set KEY=VALUE]...\n"
	"        forces and velocities of one state under FILE's plugins, no stepping\n"
	"  sweep expand SWEEP.yaml -o DIR | sweep collect DIR | sweep status DIR\n"
	"        parameter sweeps: one pipeline per run, run by workflow/Snakefile\n"
	"  movie DIR [--fps N]\n"
	"        DIR/movie.mp4 from the render observer's DIR/frames (needs ffmpeg)\n"
	"  plugins [NAME] [--markdown]\n"
	"        list the plugins found, or describe one plugin's parameters\n"
	"\n"
	"options:\n"
	"  --set KEY=VALUE   override a value, e.g. --set forces.0.K_P=0.04\n"
	"                    or --set dissipation.plugin=internal (VALUE is YAML)\n"
	"  -o, --output DIR  output directory (locked while the run lasts)\n"
	"  --overwrite       DIR may hold an earlier run: remove the files it wrote\n"
	"                    (listed in DIR/.vmflow-files; nothing else) and run anew\n"
	"  -q, --quiet       no progress line\n"
	"  --max-steps N     end the run cleanly after N steps (a quick look at a config)\n"
	"  -h, --help        this text;  -V, --version  the version\n"
	"\n"
	"environment:\n"
	"  VMFLOW_PLUGIN_PATH  colon-separated folders searched first for NAME.so\n"
	"\n"
	"example:\n"
	"  vmflow run configs/quickstart.yaml -o out/quick --set stages.0.until=50\n";

typedef struct args {
	const char *file, *out, *state, *evalout, *name, *resume;
	const char *sets[256];
	int nsets, quiet, markdown, overwrite;
	long max_steps;
} args;

static int parse_args(int argc, char **argv, args *a)
{
	static const struct option opts[] = {
		{"set", required_argument, 0, 's'},    {"output", required_argument, 0, 'o'},
		{"state", required_argument, 0, 'S'},  {"out", required_argument, 0, 'O'},
		{"quiet", no_argument, 0, 'q'},        {"markdown", no_argument, 0, 'm'},
		{"help", no_argument, 0, 'h'},         {"max-steps", required_argument, 0, 'n'},
		{"resume", required_argument, 0, 'R'}, {"overwrite", no_argument, 0, 'W'},
		{0, 0, 0, 0}};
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
			if (*end || a->max_steps < 1) {
				fprintf(stderr, "vmflow: error: --max-steps %s: expected a whole number "
					">= 1\n", optarg);
				return -1;
			}
			break;
		}
		case 'm': a->markdown = 1; break;
		case 'h': fputs(usage, stdout); exit(0);
		default: fprintf(stderr, "run 'vmflow --help' for the options\n"); return -1;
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

static const char *type_name(vm_param_type t)
{
	switch (t) {
	case VM_PARAM_DOUBLE: return "number";
	case VM_PARAM_INT: return "integer";
	case VM_PARAM_BOOL: return "boolean";
	case VM_PARAM_STRING: return "string";
	case VM_PARAM_TYPED: return "number or per-type list";
	}
	return "?";
}

static void describe(const vm_plugin *p, const char *path, int md)
{
	if (md) {
		printf("### `%s` (%s)\n\n%s\n\n", p->name, vm_kind_name(p->kind), p->doc);
		if (p->kind == VM_KIND_OBSERVER)
			printf("Common key: `every` (integer, default 100): sample every N steps.\n\n");
		if (p->kind == VM_KIND_INTEGRATOR)
			printf("Common key: `dt` (number, default 0.01): the time step.\n\n");
		if (!p->nparams) {
			printf("No parameters.\n\n");
			return;
		}
		printf("| parameter | type | default | range | meaning |\n|---|---|---|---|---|\n");
		for (int i = 0; i < p->nparams; i++) {
			const vm_param *q = &p->params[i];
			char range[128] = "";
			if (q->type == VM_PARAM_DOUBLE || q->type == VM_PARAM_INT ||
			    q->type == VM_PARAM_TYPED)
				snprintf(range, sizeof range, "%g .. %g", q->min, q->max);
			else if (q->choices)
				for (const char *const *c = q->choices; *c; c++)
					snprintf(range + strlen(range), sizeof range - strlen(range),
						 "%s%s", c == q->choices ? "" : ", ", *c);
			printf("| `%s` | %s | %s | %s | %s |\n", q->name, type_name(q->type),
			       q->def ? q->def : (q->flags & VM_PARAM_OPTIONAL) ? "(optional)"
										: "(required)",
			       range, q->doc);
		}
		printf("\n");
		return;
	}
	printf("%s: %s plugin\n  %s\n  file: %s\n", p->name, vm_kind_name(p->kind), p->doc,
	       path ? path : "?");
	if (p->kind == VM_KIND_OBSERVER)
		printf("  every      integer  default 100           sample every N steps\n");
	if (p->kind == VM_KIND_INTEGRATOR)
		printf("  dt         number   default 0.01          the time step\n");
	for (int i = 0; i < p->nparams; i++) {
		const vm_param *q = &p->params[i];
		char def[64];
		snprintf(def, sizeof def, "%s", q->def ? q->def
					     : (q->flags & VM_PARAM_OPTIONAL) ? "(optional)"
									      : "(required)");
		printf("  %-10s %-8s default %-12s", q->name, type_name(q->type), def);
		if (q->type == VM_PARAM_DOUBLE || q->type == VM_PARAM_INT || q->type == VM_PARAM_TYPED)
			printf(" [%g, %g]", q->min, q->max);
		printf("  %s\n", q->doc);
	}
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
		snprintf(resumed, sizeof resumed, "%s/pipeline.resolved.yaml", a->resume);
		a->file = resumed;
		a->out = a->resume;
	}
	if (!a->file) {
		fprintf(stderr, "vmflow: error: missing FILE.yaml\n%s", usage);
		return 2;
	}
	if (a->overwrite && mode != 'r') {
		fprintf(stderr, "vmflow: error: --overwrite is for 'vmflow run' only\n");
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
	if (mode == 'c') {
		/* also build the tissue and initialise the plugins, writing nothing */
		vm_run_opts o = {0};
		vm_run *r;
		if (vm_run_create(&r, pl, &o, &d)) {
			vm_diag_print(&d, stderr);
			rc = 1;
		} else {
			vm_mesh *m = vm_run_mesh(r);
			printf("%s: ok (%d cells, %d vertices, %d stages, ends at t = %g)\n", a->file,
			       m->nc, m->nv, pl->nstages, pl->stages[pl->nstages - 1].until);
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
			 .state_override = a->state,
			 .max_steps = a->max_steps,
			 .resume = a->resume != NULL,
			 .overwrite = a->overwrite};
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
	struct sigaction sa = {0};
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	double w0 = vm_now();
	int er = vm_run_execute(r, &d);
	double wall = vm_now() - w0;
	vm_diag_print(&d, stderr);
	vm_ctx *ctx = vm_run_ctx(r);
	fprintf(stderr, "vmflow: %s at t = %g after %ld steps in %.2f s (%.0f steps/s, %ld T1s)\n",
		er ? "stopped" : "finished", ctx->t, ctx->step, wall,
		wall > 0 ? ctx->step / wall : 0, ctx->t1_count);
	fprintf(stderr, "vmflow: outputs in %s/ (pipeline.resolved.yaml, state_final.json%s)\n",
		outdir, access(outdir, F_OK) == 0 ? ", and each observer's files" : "");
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
		if (!strcmp(argv[i], "--fps") && i + 1 < argc)
			fps = strtol(argv[++i], NULL, 10);
		else if (!dir && argv[i][0] != '-')
			dir = argv[i];
		else {
			fprintf(stderr, "usage: vmflow movie DIR [--fps N]\n");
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
	pid_t pid = fork();
	if (pid == 0) {
		char in[4200], out[4200], rate[32];
		snprintf(in, sizeof in, "%s/frames/frame_%%06d.png", dir);
		snprintf(out, sizeof out, "%s/movie.mp4", dir);
		snprintf(rate, sizeof rate, "%ld", fps);
		execlp("ffmpeg", "ffmpeg", "-loglevel", "error", "-y", "-framerate", rate, "-i", in,
		       "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", out,
		       (char *)NULL);
		_exit(127);
	}
	int status = 0;
	if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status)) {
		fprintf(stderr, "vmflow movie: error: ffmpeg failed on %s/frames\n", dir);
		return 1;
	}
	printf("%s/movie.mp4\n", dir);
	return 0;
}

int vm_cli_sweep(int argc, char **argv);

int main(int argc, char **argv)
{
	if (argc < 2) {
		fputs(usage, stderr);
		return 2;
	}
	const char *cmd = argv[1];
	if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
		fputs(usage, stdout);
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
	args a = {0};
	if (parse_args(argc - 1, argv + 1, &a))
		return 2;
	if (!strcmp(cmd, "run"))
		return cmd_run(&a, 'r');
	if (!strcmp(cmd, "check"))
		return cmd_run(&a, 'c');
	if (!strcmp(cmd, "eval"))
		return cmd_run(&a, 'e');
	if (!strcmp(cmd, "plugins"))
		return cmd_plugins(&a);
	fprintf(stderr, "vmflow: error: unknown command '%s' (run, check, eval, plugins)\n", cmd);
	return 2;
}
