/* Hostile input and broken meshes: every bad state file in tests/data/bad_state gives its
 * message; inputs too big to commit (nested 50,000 deep, 200,000 keys, a 200,000-vertex
 * cell, tissues past the memory) are generated here and refused at once, with their place;
 * the watchdog stops tangled and exploding runs, names the step, time, cell and cause,
 * keeps the last sound state and never writes a NaN. */
#include <dirent.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "helpers.h"
#include "vmflow/lattice.h"

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif

static char srcdir[4096];

START_TEST(bad_states)
{
	char path[4200], line[1024];
	snprintf(path, sizeof path, "%s/tests/data/bad_state/expect.txt", srcdir);
	FILE *f = fopen(path, "r");
	ck_assert_ptr_nonnull(f);
	int n = 0;
	while (fgets(line, sizeof line, f)) {
		line[strcspn(line, "\n")] = 0;
		char *colon = strstr(line, ": ");
		if (!colon)
			continue;
		*colon = 0;
		char file[4400];
		snprintf(file, sizeof file, "%s/tests/data/bad_state/%s", srcdir, line);
		vm_mesh *m = NULL;
		double t;
		char err[512] = "";
		int rc = vm_state_read(file, &m, &t, err, sizeof err);
		ck_assert_msg(rc != VM_OK, "%s was accepted", line);
		ck_assert_ptr_null(m);
		ck_assert_msg(strstr(err, colon + 2), "%s: expected '%s', got '%s'", line, colon + 2,
			      err);
		n++;
	}
	fclose(f);
	ck_assert_int_ge(n, 15);
}
END_TEST

START_TEST(watchdog_unit)
{
	/* a bow-tie quadrilateral (positive area part cancels) is self-intersecting */
	vm_mesh *m;
	ck_assert_int_eq(vm_mesh_alloc(&m, 4, 1, 8), VM_OK);
	m->box = (vm_box){10, 10, 0, 0};
	double ok[] = {0, 0, 2, 0, 2, 1, 0, 1}, tie[] = {0, 0, 2, 0, 0.5, 1.5, 3, 1.2};
	for (int k = 0; k < 4; k++)
		vm_cell_verts(m, 0)[k] = k;
	m->cell_nv[0] = 4;
	memcpy(m->x, ok, sizeof ok);
	char err[256], msg[1024];
	ck_assert_int_eq(vm_mesh_build_adjacency(m, err, sizeof err), VM_OK);
	ck_assert_int_eq(vm_watchdog_check(m, 2, 1e-9, 0.01, 0.3, msg, sizeof msg), 0);
	ck_assert_int_ne(vm_watchdog_check(m, 2.5, 1e-9, 0.01, 0.3, msg, sizeof msg), 0);
	ck_assert_ptr_nonnull(strstr(msg, "total area changed"));
	memcpy(m->x, tie, sizeof tie);
	double a = vm_mesh_total_area(m, m->x);
	ck_assert_int_ne(vm_watchdog_check(m, a, 1e-9, 0.01, 0.3, msg, sizeof msg), 0);
	ck_assert_msg(strstr(msg, "cell 0 is self-intersecting") || strstr(msg, "inverted"), "%s",
		      msg);
	m->x[3] = NAN;
	ck_assert_int_ne(vm_watchdog_check(m, a, 1e-9, 0.01, 0.3, msg, sizeof msg), 0);
	ck_assert_ptr_nonnull(strstr(msg, "vertex 1 has a non-finite coordinate"));
	vm_mesh_free(m);
}
END_TEST

static void no_nan_in(const char *dir)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, "grep -rilE '(^|[,: \\[])-?(nan|inf)' %s --include='*.csv' "
		 "--include='*.json' >/dev/null", dir);
	ck_assert_msg(system(cmd) != 0, "a NaN or inf was written under %s", dir);
}

static void failing_run(const char *sets, int want_rc, const char *want_msg)
{
	char dir[64], yaml[4096], path[256];
	th_tmpdir(dir, sizeof dir);
	/* sets = "zeta|dt|t1" */
	char z[32], dt[32], t1[32];
	ck_assert_int_eq(sscanf(sets, "%31[^|]|%31[^|]|%31s", z, dt, t1), 3);
	snprintf(yaml, sizeof yaml,
		 "vmflow: 1\nseed: 4\ntissue: {lattice: hexagonal, cells: [12, 8], perturb: 0.1}\n"
		 "boundary: {plugin: channel}\n"
		 "forces: [{plugin: area_perimeter, K_P: 0.02, p0: 3.85}, {plugin: active_nematic, "
		 "zeta: %s}]\n"
		 "dissipation: {plugin: substrate}\nintegrator: {plugin: euler, dt: %s}\n"
		 "t1: {enabled: %s}\nstages: [{until: 200}]\n"
		 "observers: [{plugin: log, every: 10}, {plugin: mean_velocity, every: 10}, "
		 "{plugin: vtk, every: 50}]\n",
		 z, dt, t1);
	th_run t;
	th_open(&t, yaml, dir);
	int rc = vm_run_execute(t.run, &t.d);
	const char *text = th_diag_text(&t.d);
	ck_assert_msg(rc == want_rc, "rc %d (%s), want %d:\n%s", rc, vm_err_name(rc), want_rc, text);
	ck_assert_msg(strstr(text, want_msg) && strstr(text, "step ") && strstr(text, "t = "),
		      "message:\n%s", text);
	th_close(&t);
	/* the last sound state reads back as a valid mesh, and so does the final state */
	const char *names[] = {"state_last_good.json", "state_final.json"};
	for (int k = 0; k < 2; k++) {
		snprintf(path, sizeof path, "%s/%s", dir, names[k]);
		vm_mesh *m;
		double tt;
		char err[512];
		ck_assert_msg(vm_state_read(path, &m, &tt, err, sizeof err) == VM_OK, "%s: %s",
			      names[k], err);
		vm_mesh_free(m);
	}
	no_nan_in(dir);
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	ck_assert_int_eq(system(cmd), 0);
}

START_TEST(watchdog_tangled_mesh)
{
	/* activity far too high with no T1s: a vertex crosses a junction */
	failing_run("3|0.01|false", VM_EMESH, "mesh watchdog");
}
END_TEST

START_TEST(blow_up_large_dt)
{
	/* dt far beyond stability: stopped at the first non-finite value or broken cell */
	failing_run("0.1|1|true", VM_ENUMERIC, "unstable");
}
END_TEST

/* A growing string for generated inputs. */
typedef struct sbuf {
	char *s;
	size_t n, cap;
} sbuf;

static void sb_put(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_put(sbuf *b, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	int k = vsnprintf(NULL, 0, fmt, ap);
	va_end(ap);
	if (b->n + k + 1 > b->cap) {
		b->cap = 2 * (b->n + k + 1);
		b->s = realloc(b->s, b->cap);
		ck_assert_ptr_nonnull(b->s);
	}
	va_start(ap, fmt);
	vsnprintf(b->s + b->n, k + 1, fmt, ap);
	va_end(ap);
	b->n += k;
}

static void sb_rep(sbuf *b, const char *s, int n)
{
	for (int i = 0; i < n; i++)
		sb_put(b, "%s", s);
}

/* Load YAML text as a pipeline; it must be refused with want in the messages. */
static void yaml_refused(const char *text, const char *want)
{
	static vm_registry *reg;
	if (!reg)
		reg = vm_registry_new();
	vm_diag d = {0};
	vm_pipeline *pl = vm_pipeline_load_text("gen.yaml", text, NULL, 0, reg, &d);
	ck_assert_ptr_null(pl);
	ck_assert_msg(strstr(th_diag_text(&d), want), "expected '%s', got:\n%s", want,
		      th_diag_text(&d));
	vm_diag_free(&d);
}

START_TEST(yaml_deep_nesting)
{
	/* the tree is built recursively: 50,000 levels crashed it (stack overflow) */
	sbuf b = {0};
	sb_put(&b, "vmflow: 1\nseed: ");
	sb_rep(&b, "[", 50000);
	sb_rep(&b, "]", 50000);
	yaml_refused(b.s, "gen.yaml:2:70: error: YAML nesting deeper than 64 levels");
	b.n = 0;
	sb_put(&b, "vmflow: 1\nseed: ");
	sb_rep(&b, "{a: ", 50000);
	sb_rep(&b, "}", 50000);
	yaml_refused(b.s, "gen.yaml:2:259: error: YAML nesting deeper than 64 levels");
	b.n = 0; /* block style, by indentation */
	for (int i = 0; i < 100; i++)
		sb_put(&b, "%*sk:\n", 2 * i, "");
	sb_put(&b, "%*s1\n", 200, "");
	yaml_refused(b.s, "gen.yaml:65:129: error: YAML nesting deeper than 64 levels");
	free(b.s);
}
END_TEST

START_TEST(yaml_many_keys)
{
	/* duplicates are found through a hash set: a linear scan per key took minutes here */
	sbuf b = {0};
	for (int i = 0; i < 200000; i++)
		sb_put(&b, "k%d: 1\n", i);
	size_t n = b.n;
	sb_put(&b, "k123: 2\n");
	yaml_refused(b.s, "gen.yaml:200001:1: error: duplicate key 'k123'");
	/* 200,000 unknown keys: every one reported, the first 100 printed, each found without
	 * a suggestion search once nothing more is printed */
	b.s[n] = 0;
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	ck_assert_ptr_null(vm_pipeline_load_text("gen.yaml", b.s, NULL, 0, reg, &d));
	ck_assert_int_ge(d.n, 200000);
	ck_assert_ptr_nonnull(strstr(d.msg[0], "gen.yaml:1:1: error: k0: unknown key 'k0'"));
	ck_assert_ptr_nonnull(strstr(d.msg[199999], "error: k199999: unknown key 'k199999'"));
	char *out = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&out, &len);
	vm_diag_print(&d, f);
	fclose(f);
	char tail[128];
	snprintf(tail, sizeof tail, "... and %d more messages (only the first %d are shown)\n",
		 d.n - VM_DIAG_PRINT, VM_DIAG_PRINT);
	ck_assert_msg(len > strlen(tail) && !strcmp(out + len - strlen(tail), tail), "%s",
		      out + (len > 300 ? len - 300 : 0));
	free(out);
	vm_diag_free(&d);
	vm_registry_free(reg);
	free(b.s);
}
END_TEST

START_TEST(yaml_long_lists)
{
	/* each stage re-validates every plugin on its own copy of the file: bounded lists
	 * keep a 4 MB file of stages and observers from taking hours */
	sbuf b = {0};
	sb_put(&b, "vmflow: 1\ntissue: {lattice: hexagonal, cells: [6, 6]}\n"
		   "boundary: {plugin: periodic}\nforces: [{plugin: area_perimeter}]\n"
		   "dissipation: {plugin: substrate}\nintegrator: {plugin: euler}\nstages:\n");
	for (int i = 0; i <= VM_MAX_STAGES; i++)
		sb_put(&b, "  - {until: %d}\n", i + 1);
	sb_put(&b, "observers:\n");
	for (int i = 0; i <= VM_MAX_PLUGINS; i++)
		sb_put(&b, "  - {plugin: log}\n");
	yaml_refused(b.s, "gen.yaml:8:3: error: stages: 1001 stages; at most 1000");
	yaml_refused(b.s, "gen.yaml:1010:3: error: observers: 65 plugins; at most 64");
	free(b.s);
}
END_TEST

START_TEST(input_file_kinds)
{
	/* what is wrong with the file itself, for pipelines and states alike */
	char dir[64], path[128], err[512];
	th_tmpdir(dir, sizeof dir);
	struct {
		const char *name, *want;
	} cases[] = {{"adir", "is a directory"},
		     {"fifo", "is a FIFO (named pipe), not a regular file"},
		     {"empty", "the file is empty"},
		     {"missing", "cannot open: No such file or directory"},
		     {"unreadable", "cannot open: Permission denied"}};
	snprintf(path, sizeof path, "%s/adir", dir);
	ck_assert_int_eq(mkdir(path, 0777), 0);
	snprintf(path, sizeof path, "%s/fifo", dir);
	ck_assert_int_eq(mkfifo(path, 0666), 0); /* opening it must not wait for a writer */
	snprintf(path, sizeof path, "%s/empty", dir);
	fclose(fopen(path, "w"));
	snprintf(path, sizeof path, "%s/unreadable", dir);
	fclose(fopen(path, "w"));
	ck_assert_int_eq(chmod(path, 0), 0);
	int n = geteuid() ? 5 : 4; /* root reads anything */
	for (int i = 0; i < n; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, cases[i].name);
		vm_registry *reg = vm_registry_new();
		vm_diag d = {0};
		ck_assert_ptr_null(vm_pipeline_load(path, NULL, 0, reg, &d));
		char want[256];
		snprintf(want, sizeof want, "%s: error: %s", path, cases[i].want);
		ck_assert_msg(strstr(th_diag_text(&d), want), "%s: got %s", want,
			      th_diag_text(&d));
		vm_diag_free(&d);
		vm_registry_free(reg);
		vm_mesh *m = NULL;
		double t;
		err[0] = 0;
		ck_assert_int_ne(vm_state_read(path, &m, &t, err, sizeof err), VM_OK);
		ck_assert_ptr_null(m);
		ck_assert_msg(!strcmp(err, cases[i].want), "%s: got %s", cases[i].want, err);
	}
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	ck_assert_int_eq(system(cmd), 0);
}
END_TEST

static void state_refused(const sbuf *b, const char *want)
{
	vm_mesh *m = NULL;
	double t;
	char err[512] = "";
	ck_assert_int_ne(vm_state_parse(b->s, (long)b->n, &m, &t, err, sizeof err), VM_OK);
	ck_assert_ptr_null(m);
	ck_assert_msg(strstr(err, want), "expected '%s', got '%s'", want, err);
}

START_TEST(state_hostile)
{
	/* one cell of 200,000 vertices: refused from its size at once (it took 30 s to
	 * find a repeated vertex, and would have given every cell its stride) */
	sbuf b = {0};
	sb_put(&b, "{\"vmflow_state\": 1, \"time\": 0,\n\"box\": {\"lx\": 100, \"ly\": 100, "
		   "\"periodic_x\": false, \"periodic_y\": false},\n\"vertices\": [");
	for (int i = 0; i < 200000; i++)
		sb_put(&b, "%s[%g, %g]", i ? ", " : "", 50 + 40 * cos(i * 3.14159265e-5),
		       50 + 40 * sin(i * 3.14159265e-5));
	sb_put(&b, "],\n\"cells\": [[0, 1, 2], [");
	size_t col = strlen("\"cells\": [[0, 1, 2], ") + 1; /* where the big cell starts */
	for (int i = 0; i < 200000; i++)
		sb_put(&b, "%s%d", i ? ", " : "", i);
	sb_put(&b, "]]}\n");
	char want[128];
	snprintf(want, sizeof want, "4:%zu: cells[1]: a cell of 200000 vertices; a cell has "
		 "at most %d", col, VM_STATE_CELL_MAX);
	state_refused(&b, want);
	/* nested 1e5 deep: the reader keeps its own stack, of VM_JSON_MAX_DEPTH */
	b.n = 0;
	sb_put(&b, "{\"vmflow_state\": 1,\n \"x\": ");
	sb_rep(&b, "[", 100000);
	sb_rep(&b, "]", 100000);
	sb_put(&b, "}");
	state_refused(&b, "2:22: JSON nesting deeper than 16 levels");
	/* the same deep nesting under a key the reader knows */
	b.n = 0;
	sb_put(&b, "{\"cells\": ");
	sb_rep(&b, "[", 100000);
	state_refused(&b, "1:26: JSON nesting deeper than 16 levels");
	free(b.s);
}
END_TEST

START_TEST(lattice_sizes)
{
	/* counts past the int indices are refused with the count, never overflowed */
	vm_mesh *m = NULL;
	char err[512] = "";
	vm_lattice_spec big = {100000, 100000, 1, 1};
	ck_assert_int_eq(vm_lattice_hex(&m, &big, err, sizeof err), VM_EINVAL);
	ck_assert_str_eq(err, "a 100000 x 100000 lattice has 20000000000 vertices; a mesh holds "
			      "at most 268435455");
	vm_lattice_spec huge = {2147483647, 2147483646, 1, 0};
	ck_assert_int_eq(vm_lattice_hex(&m, &huge, err, sizeof err), VM_EINVAL);
	ck_assert_ptr_nonnull(strstr(err, "lattice has 9223372028264841218 vertices"));
	ck_assert_ptr_null(m);
	ck_assert_int_eq(vm_mesh_alloc(&m, -1, 1, 16), VM_EINVAL);
	ck_assert_int_eq(vm_mesh_alloc(&m, 10, VM_MESH_MAX_VERTICES + 1, 16), VM_EINVAL);
	ck_assert_ptr_null(m);
	/* more memory than any machine has: refused with the estimate and the limit */
	ck_assert_int_eq(vm_mem_check(1e30, "a test", err, sizeof err), VM_ENOMEM);
	ck_assert_msg(strstr(err, "a test needs about 1e+12 EB of memory; this process may use "),
		      "%s", err);
	ck_assert_int_eq(vm_mem_check(1, "a test", err, sizeof err), VM_OK);
}
END_TEST

/* "VmSize:" of this process, bytes */
static double vm_size(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	double kb = 0;
	while (f && fgets(line, sizeof line, f))
		if (!strncmp(line, "VmSize:", 7))
			kb = atof(line + 7);
	if (f)
		fclose(f);
	return 1024 * kb;
}

START_TEST(tissue_past_memory)
{
#ifdef UNDER_ASAN
	/* AddressSanitizer maps terabytes of shadow memory: no address-space limit fits */
	return;
#endif
	/* under a 512 MB address-space limit a 5000 x 5000 tissue is refused up front with
	 * what it needs and what there is (it failed halfway, naming "stages[0]" from an
	 * uninitialised buffer); the lattice builder alone says it ran out of memory */
	pid_t pid = fork();
	ck_assert_int_ge(pid, 0);
	if (pid == 0) {
		struct rlimit rl = {(rlim_t)(vm_size() + 512e6), RLIM_INFINITY};
		rl.rlim_max = rl.rlim_cur;
		if (setrlimit(RLIMIT_AS, &rl))
			_exit(10);
		vm_registry *reg = vm_registry_new();
		vm_diag d = {0};
		vm_pipeline *pl = vm_pipeline_load_text(
			"big.yaml",
			"vmflow: 1\ntissue: {lattice: hexagonal, cells: [5000, 5000]}\n"
			"boundary: {plugin: periodic}\nforces: [{plugin: area_perimeter}]\n"
			"dissipation: {plugin: internal}\nintegrator: {plugin: euler}\n"
			"stages: [{until: 1}]\n",
			NULL, 0, reg, &d);
		if (!pl)
			_exit(11);
		vm_run_opts o = {0};
		vm_run *r = NULL;
		if (vm_run_create(&r, pl, &o, &d) == VM_OK)
			_exit(12);
		const char *text = th_diag_text(&d);
		if (!strstr(text, "big.yaml:2:37: error: tissue.cells: a 5000 x 5000 lattice "
				  "(50000000 vertices) needs about ") ||
		    !strstr(text, "of memory; this process may use ") ||
		    !strstr(text, "(the address-space limit, ulimit -v)")) {
			fprintf(stderr, "%s", text);
			_exit(13);
		}
		vm_mesh *m;
		char err[512] = "";
		vm_lattice_spec ls = {5000, 5000, 1, 1};
		if (vm_lattice_hex(&m, &ls, err, sizeof err) != VM_ENOMEM ||
		    !strstr(err, "out of memory for a 5000 x 5000 lattice (50000000 vertices, ")) {
			fprintf(stderr, "%s\n", err);
			_exit(14);
		}
		_exit(0);
	}
	int st;
	ck_assert_int_eq(waitpid(pid, &st, 0), pid);
	ck_assert_msg(WIFEXITED(st) && WEXITSTATUS(st) == 0, "child: status %d", st);
}
END_TEST

int main(void)
{
	const char *s = getenv("VMFLOW_SOURCE_DIR");
	snprintf(srcdir, sizeof srcdir, "%s", s ? s : "..");
	Suite *su = suite_create("hostile");
	TCase *tc = tcase_create("hostile");
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, bad_states);
	tcase_add_test(tc, watchdog_unit);
	tcase_add_test(tc, watchdog_tangled_mesh);
	tcase_add_test(tc, blow_up_large_dt);
	tcase_add_test(tc, yaml_deep_nesting);
	tcase_add_test(tc, yaml_many_keys);
	tcase_add_test(tc, yaml_long_lists);
	tcase_add_test(tc, input_file_kinds);
	tcase_add_test(tc, state_hostile);
	tcase_add_test(tc, lattice_sizes);
	tcase_add_test(tc, tissue_past_memory);
	suite_add_tcase(su, tc);
	return th_main(su);
}
