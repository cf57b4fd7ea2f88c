/* libFuzzer target: the checkpoint reader, through the real resume (vm_run_create with
 * resume = 1 on a run folder), on arbitrary bytes. Each input is resumed twice:
 *   - as it is: unless its checksum is right, it must be refused before any byte is used;
 *   - sealed (its checksum recomputed), so that the parser behind the checksum sees the
 *     changed bytes: every count, index and plugin state is checked there.
 * An accepted checkpoint must give a valid mesh that takes two steps without a crash; a
 * refused one must say why. The run folder comes from one real run of PIPELINE, made
 * once per process (its append-only files are put back before every input, so that
 * plugins see the lengths their state expects); corpus/checkpoint holds the checkpoint
 * of that run (VMFLOW_FUZZ_SEED=FILE writes it there) and every input that ever failed;
 * VMFLOW_FUZZ_VERBOSE=1 prints what each resume said. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "run/run_state.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* every plugin that saves state but render (its state is four plain fields, and its
 * fonts would be all the fuzzer sees), two stages, a T1 log: a small periodic tissue */
static const char PIPELINE[] =
	"vmflow: 1\nseed: 3\ntissue: {lattice: hexagonal, cells: [4, 4], perturb: 0.1}\n"
	"boundary: {plugin: periodic}\n"
	"forces: [{plugin: area_perimeter, p0: 3.85}, {plugin: active_nematic, zeta: 0.1}]\n"
	"dissipation: {plugin: internal}\n"
	"integrator: {plugin: bs32, dt: 0.01, atol: 1e-5}\n"
	"t1: {log: true}\n"
	"stages: [{name: warm, until: 0.1}, {name: measure, until: 0.3}]\n"
	"observers:\n"
	"  - {plugin: log, every: 5, timing: false}\n"
	"  - {plugin: msd, every: 5, window: measure}\n"
	"  - {plugin: mean_velocity, every: 5, window: measure}\n"
	"  - {plugin: angles, every: 5, window: measure}\n"
	"  - {plugin: profiles, every: 5, window: measure}\n"
	"  - {plugin: correlations, every: 10, window: measure, r_max: 2}\n"
	"  - {plugin: vtk, every: 10}\n"
	"  - {plugin: state, every: 100}\n";

static const char *const STREAMS[] = {"log.csv", "mean_velocity.csv", "angles.csv", "t1.csv"};
#define NSTREAMS (sizeof STREAMS / sizeof STREAMS[0])

static struct {
	char dir[256];
	vm_registry *reg;
	vm_pipeline *pl;
	char *stream[NSTREAMS];
	size_t len[NSTREAMS];
} F;

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *b = NULL;
	*len = 0;
	if (f && !fseek(f, 0, SEEK_END)) {
		long n = ftell(f);
		rewind(f);
		b = n >= 0 ? malloc((size_t)n + 1) : NULL;
		if (b && fread(b, 1, (size_t)n, f) == (size_t)n)
			*len = (size_t)n;
	}
	if (f)
		fclose(f);
	return b;
}

static void put_file(const char *name, const void *b, size_t len)
{
	char path[512];
	snprintf(path, sizeof path, "%s/%s", F.dir, name);
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(b, 1, len, f) != len)
		abort();
	fclose(f);
}

static char base[64];

static void cleanup(void)
{
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
	if (system(cmd))
		fprintf(stderr, "fuzz_checkpoint: could not remove %s\n", base);
}

static void setup(void)
{
	/* in memory where there is a tmpfs: a disk file system flushes data on every
	 * truncate and rename over a file, which would be most of the time of an input */
	struct stat st;
	snprintf(base, sizeof base, "%s/vmflow-fuzz-ckpt-XXXXXX",
		 stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) ? "/dev/shm" : "/tmp");
	if (!mkdtemp(base))
		abort();
	atexit(cleanup);
	snprintf(F.dir, sizeof F.dir, "%s/run", base);
	vm_diag d = {0};
	F.reg = vm_registry_new();
	F.pl = vm_pipeline_load_text("fuzz_checkpoint.yaml", PIPELINE, NULL, 0, F.reg, &d);
	vm_run_opts o = {.outdir = F.dir};
	vm_run *r = NULL;
	if (!F.pl || vm_run_create(&r, F.pl, &o, &d) || vm_run_execute(r, &d)) {
		vm_diag_print(&d, stderr);
		abort();
	}
	vm_run_free(r);
	vm_diag_free(&d);
	char path[512];
	for (size_t i = 0; i < NSTREAMS; i++) {
		snprintf(path, sizeof path, "%s/%s", F.dir, STREAMS[i]);
		F.stream[i] = slurp(path, &F.len[i]);
		if (!F.stream[i])
			abort();
	}
	const char *seed = getenv("VMFLOW_FUZZ_SEED");
	if (seed) {
		size_t n;
		snprintf(path, sizeof path, "%s/checkpoint", F.dir);
		char *b = slurp(path, &n);
		FILE *f = fopen(seed, "wb");
		if (!b || !f || fwrite(b, 1, n, f) != n)
			abort();
		fclose(f);
		free(b);
	}
}

/* Resume from these bytes; 1 if accepted. Aborts on a refusal without a message. */
static int resume(const unsigned char *data, size_t size)
{
	char path[512];
	for (size_t i = 0; i < NSTREAMS; i++) { /* only those a resume has cut back */
		struct stat st;
		snprintf(path, sizeof path, "%s/%s", F.dir, STREAMS[i]);
		if (stat(path, &st) || (size_t)st.st_size != F.len[i])
			put_file(STREAMS[i], F.stream[i], F.len[i]);
	}
	put_file("checkpoint", data, size);
	vm_diag d = {0};
	vm_run_opts o = {.outdir = F.dir, .resume = 1};
	vm_run *r = NULL;
	int rc = vm_run_create(&r, F.pl, &o, &d);
	if (getenv("VMFLOW_FUZZ_VERBOSE")) { /* what an input does, for a look at one */
		vm_diag_print(&d, stderr);
		fprintf(stderr, "fuzz_checkpoint: %zu bytes %s\n", size,
			rc ? "refused" : "accepted");
	}
	if (rc) {
		if (!d.n)
			abort(); /* refused without a word */
		vm_diag_free(&d);
		return 0;
	}
	char err[512];
	if (vm_mesh_validate(vm_run_mesh(r), err, sizeof err))
		abort(); /* accepted an invalid mesh */
	/* the restored plugin states are used: forces, the factor's solve, T1 updates */
	if (!vm_run_eval(r, &d))
		for (int k = 0; k < 2 && !vm_run_advance(r, &d); k++)
			;
	vm_run_free(r);
	vm_diag_free(&d);
	return 1;
}

/* libFuzzer calls this once before any input; replay.c does not, hence the check below */
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	setup();
	return 0;
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	if (!F.pl)
		setup();
	unsigned char *sealed = malloc(size ? size : 1);
	if (!sealed)
		return 0;
	memcpy(sealed, data, size);
	vm_ckpt_seal((char *)sealed, size);
	int same = !memcmp(sealed, data, size);
	if (resume(data, size) && !same)
		abort(); /* the checksum let a changed file through */
	if (!same)
		resume(sealed, size);
	free(sealed);
	return 0;
}
