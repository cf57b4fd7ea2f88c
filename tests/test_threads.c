/* The run's threads: the fork-join pool (every item once, nested and concurrent calls
 * serial), the host's threads and parallel, and the pipeline's `threads` key. The runs
 * that give the same bits for every number of threads are in threads.sh. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "helpers.h"
#include "tissue/tissue.h"
#include "vmflow/lattice.h"
#include "vmflow/rng.h"

typedef struct count_job {
	int n;
	atomic_int *hits;     /* [n]: how often item k ran */
	pthread_t *who;       /* [n]: the thread that ran it */
	vm_pool *pool;        /* nested: the pool to call again from inside an item */
	int inner;            /* ... with this many items */
	atomic_int *inner_hits; /* [n * inner] */
	pthread_t *inner_who;   /* [n * inner] */
	atomic_int running;     /* items running at once, and the most seen */
	atomic_int most;
	int wait_worker;        /* the caller's items wait for a worker to take one */
	pthread_t caller;       /* ... the thread that called vm_pool_run */
	atomic_int by_workers;  /* items begun on another thread than the caller */
} count_job;

/* how long an item of the caller's waits for a worker to join (a hang's limit: on a loaded
 * machine a sleeping worker's wake-up waits for another job's time slice, many ms) */
#define WORKER_WAIT_US 60000000

static void count_item(void *arg, int k)
{
	count_job *j = arg;
	int now = atomic_fetch_add(&j->running, 1) + 1, m = atomic_load(&j->most);
	while (now > m && !atomic_compare_exchange_weak(&j->most, &m, now))
		;
	atomic_fetch_add(&j->hits[k], 1);
	j->who[k] = pthread_self();
	if (!pthread_equal(j->who[k], j->caller))
		atomic_fetch_add(&j->by_workers, 1);
	usleep(200); /* long enough for every worker to take items, on a quiet machine */
	/* items running on two threads at once is what is checked, not whether the workers
	 * came within the caller's 64 x 200 us: the caller's item waits until one has */
	if (j->wait_worker && pthread_equal(j->who[k], j->caller))
		for (long w = 0; w < WORKER_WAIT_US && !atomic_load(&j->by_workers); w += 200)
			usleep(200);
	atomic_fetch_sub(&j->running, 1);
}

static count_job *job_new(int n, int inner)
{
	count_job *j = calloc(1, sizeof *j);
	j->n = n;
	j->hits = calloc(n ? n : 1, sizeof *j->hits);
	j->who = calloc(n ? n : 1, sizeof *j->who);
	j->inner = inner;
	j->inner_hits = calloc(n * inner + 1, sizeof *j->inner_hits);
	j->inner_who = calloc(n * inner + 1, sizeof *j->inner_who);
	return j;
}

static void job_free(count_job *j)
{
	free(j->hits);
	free(j->who);
	free(j->inner_hits);
	free(j->inner_who);
	free(j);
}

START_TEST(every_item_once)
{
	/* for 1, 2, 3 and 8 threads, fewer items than threads, as many, and many more: each
	 * item runs exactly once, and with T > 1 and enough items on more than one thread */
	const int threads[] = {1, 2, 3, 8}, counts[] = {1, 2, 3, 5, 64};
	for (size_t a = 0; a < sizeof threads / sizeof *threads; a++) {
		vm_pool *p = vm_pool_new(threads[a]);
		ck_assert_ptr_nonnull(p);
		ck_assert_int_eq(vm_pool_threads(p), threads[a]);
		for (size_t b = 0; b < sizeof counts / sizeof *counts; b++) {
			int n = counts[b];
			count_job *j = job_new(n, 0);
			j->caller = pthread_self();
			j->wait_worker = threads[a] > 1 && n == 64;
			vm_pool_run(p, n, count_item, j);
			for (int k = 0; k < n; k++)
				ck_assert_msg(atomic_load(&j->hits[k]) == 1,
					      "T = %d, n = %d: item %d ran %d times", threads[a], n,
					      k, atomic_load(&j->hits[k]));
			int others = 0;
			for (int k = 0; k < n; k++)
				others += !pthread_equal(j->who[k], pthread_self());
			if (threads[a] == 1 || n == 1)
				ck_assert_int_eq(others, 0);
			if (threads[a] > 1 && n == 64)
				ck_assert_msg(others > 0 && atomic_load(&j->most) > 1,
					      "T = %d: all 64 items ran on the caller (no worker "
					      "took one in %d s)", threads[a], WORKER_WAIT_US / 1000000);
			ck_assert_int_le(atomic_load(&j->most), threads[a]);
			job_free(j);
		}
		vm_pool_free(p);
	}
}
END_TEST

static void never(void *arg, int k)
{
	(void)k;
	(*(int *)arg)++;
}

START_TEST(no_items_no_calls)
{
	/* n = 0 and n < 0 call nothing, on a pool, a one-thread pool and none */
	int calls = 0;
	vm_pool *p = vm_pool_new(3), *one = vm_pool_new(1);
	vm_pool_run(p, 0, never, &calls);
	vm_pool_run(p, -5, never, &calls);
	vm_pool_run(one, 0, never, &calls);
	vm_pool_run(NULL, 0, never, &calls);
	ck_assert_int_eq(calls, 0);
	/* a NULL pool is the caller alone, in order */
	vm_pool_run(NULL, 4, never, &calls);
	ck_assert_int_eq(calls, 4);
	ck_assert_int_eq(vm_pool_threads(NULL), 1);
	vm_pool *zero = vm_pool_new(0); /* fewer than one: one */
	ck_assert_int_eq(vm_pool_threads(zero), 1);
	vm_pool_free(zero);
	vm_pool_free(p);
	vm_pool_free(one);
	vm_pool_free(NULL);
}
END_TEST

static void inner_item(void *arg, int k)
{
	count_job *j = arg; /* k: outer * inner + i, passed through inner_base */
	atomic_fetch_add(&j->inner_hits[k], 1);
	j->inner_who[k] = pthread_self();
}

typedef struct nest {
	count_job *j;
	int outer;
} nest;

static void inner_shift(void *arg, int k)
{
	nest *s = arg;
	inner_item(s->j, s->outer * s->j->inner + k);
}

static void outer_item(void *arg, int k)
{
	count_job *j = arg;
	atomic_fetch_add(&j->hits[k], 1);
	j->who[k] = pthread_self();
	nest s = {j, k};
	vm_pool_run(j->pool, j->inner, inner_shift, &s);
}

START_TEST(nested_calls_run_serially)
{
	/* a call from inside an item runs all its items on that item's thread, each once,
	 * and the outer call still finishes */
	vm_pool *p = vm_pool_new(3);
	count_job *j = job_new(12, 7);
	j->pool = p;
	vm_pool_run(p, 12, outer_item, j);
	for (int k = 0; k < 12; k++) {
		ck_assert_int_eq(atomic_load(&j->hits[k]), 1);
		for (int i = 0; i < 7; i++) {
			ck_assert_int_eq(atomic_load(&j->inner_hits[k * 7 + i]), 1);
			ck_assert(pthread_equal(j->inner_who[k * 7 + i], j->who[k]));
		}
	}
	/* and the pool takes calls again afterwards */
	count_job *again = job_new(30, 0);
	vm_pool_run(p, 30, count_item, again);
	for (int k = 0; k < 30; k++)
		ck_assert_int_eq(atomic_load(&again->hits[k]), 1);
	job_free(again);
	job_free(j);
	vm_pool_free(p);
}
END_TEST

typedef struct caller {
	vm_pool *p;
	count_job *j;
	int rounds;
} caller;

static void *call_from_thread(void *arg)
{
	caller *c = arg;
	for (int r = 0; r < c->rounds; r++)
		vm_pool_run(c->p, c->j->n, count_item, c->j);
	return NULL;
}

START_TEST(concurrent_callers)
{
	/* two threads calling one pool at once: one call gets the workers, the other runs
	 * its items itself; every item of both runs once per round */
	vm_pool *p = vm_pool_new(2);
	count_job *a = job_new(16, 0), *b = job_new(16, 0);
	caller ca = {p, a, 5}, cb = {p, b, 5};
	pthread_t ta, tb;
	pthread_create(&ta, NULL, call_from_thread, &ca);
	pthread_create(&tb, NULL, call_from_thread, &cb);
	pthread_join(ta, NULL);
	pthread_join(tb, NULL);
	for (int k = 0; k < 16; k++) {
		ck_assert_int_eq(atomic_load(&a->hits[k]), 5);
		ck_assert_int_eq(atomic_load(&b->hits[k]), 5);
	}
	job_free(a);
	job_free(b);
	vm_pool_free(p);
}
END_TEST

typedef struct tally {
	atomic_int *hits;   /* [n]: how often item k ran in this call */
} tally;

static void tally_item(void *arg, int k)
{
	tally *t = arg;
	atomic_fetch_add_explicit(&t->hits[k], 1, memory_order_relaxed);
}

START_TEST(calls_back_to_back_and_apart)
{
	/* the workers watch for the next call a while before they sleep, and the caller for
	 * them to leave: a thousand short calls back to back (a worker still watching takes
	 * the next), then calls with pauses longer than the watch between them (workers
	 * asleep, woken), on 2, 3 and 8 threads (more than this machine's cores): every item
	 * of every call runs once, and each call has returned only when all its items have
	 * (a lost wake-up hangs it) */
	static const int counts[] = {2, 3, 8};
	for (unsigned a = 0; a < sizeof counts / sizeof counts[0]; a++) {
		int threads = counts[a];
		vm_pool *p = vm_pool_new(threads);
		ck_assert_ptr_nonnull(p);
		enum { N = 64 };
		atomic_int hits[N];
		tally t = {hits};
		for (int round = 0; round < 2; round++) {
			int calls = round == 0 ? 1000 : 20;
			for (int c = 0; c < calls; c++) {
				for (int k = 0; k < N; k++)
					atomic_init(&hits[k], 0);
				if (round == 1)
					usleep(300); /* (VM_POOL_SPIN_NS is 50 us) */
				vm_pool_run(p, N, tally_item, &t);
				for (int k = 0; k < N; k++)
					ck_assert_msg(atomic_load(&hits[k]) == 1,
						      "T = %d, round %d, call %d: item %d ran %d "
						      "times",
						      threads, round, c, k, atomic_load(&hits[k]));
			}
		}
		vm_pool_free(p);
	}
}
END_TEST

/* a call's job, poisoned once the call has returned */
typedef struct late_job {
	atomic_int ran, gone;
	atomic_int *after; /* items begun after their call returned */
} late_job;

static void late_item(void *arg, int k)
{
	late_job *j = arg;
	(void)k;
	if (atomic_load(&j->gone))
		atomic_fetch_add(j->after, 1);
	atomic_fetch_add(&j->ran, 1);
}

START_TEST(late_workers_skip_closed_calls)
{
	/* calls of a few tiny items, back to back and after pauses past the watch, on 2, 3
	 * and 8 threads: the caller often takes every item before a worker arrives and
	 * closes the call to it without waiting; a worker that comes late must skip that
	 * call, never run an item of it or read its job after it returned (each call's job
	 * is marked gone at once, then freed two calls later), and every item runs once */
	static const int counts[] = {2, 3, 8};
	atomic_int after;
	atomic_init(&after, 0);
	for (unsigned a = 0; a < sizeof counts / sizeof counts[0]; a++) {
		vm_pool *p = vm_pool_new(counts[a]);
		ck_assert_ptr_nonnull(p);
		late_job *old[2] = {NULL, NULL};
		for (int c = 0; c < 3000; c++) {
			late_job *j = calloc(1, sizeof *j);
			atomic_init(&j->ran, 0);
			atomic_init(&j->gone, 0);
			j->after = &after;
			if (c % 500 == 499)
				usleep(300); /* (VM_POOL_SPIN_NS is 50 us): workers asleep */
			int n = 2 + c % 5;
			vm_pool_run(p, n, late_item, j);
			atomic_store(&j->gone, 1);
			ck_assert_int_eq(atomic_load(&j->ran), n);
			free(old[c & 1]);
			old[c & 1] = j;
		}
		vm_pool_free(p);
		free(old[0]);
		free(old[1]);
	}
	ck_assert_int_eq(atomic_load(&after), 0);
}
END_TEST

/* the process's CPU time, all threads, in seconds */
static double cpu_seconds(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

START_TEST(idle_pool_burns_nothing)
{
	/* between calls the workers watch for the next one for VM_POOL_SPIN_NS (50 us), then
	 * sleep: a pool of 8 threads (more than this machine's cores, each watcher yielding
	 * its core) idle for 0.2 s after a call spends well under a tenth of that in CPU
	 * time, where workers that kept watching would spend a core's worth or more (fails
	 * if the watch never ends, as one timed by a clock that does not advance would) */
	vm_pool *p = vm_pool_new(8);
	ck_assert_ptr_nonnull(p);
	enum { N = 64 };
	atomic_int hits[N];
	tally t = {hits};
	for (int k = 0; k < N; k++)
		atomic_init(&hits[k], 0);
	vm_pool_run(p, N, tally_item, &t);
	usleep(10000); /* every worker past its watch, asleep */
	double c0 = cpu_seconds();
	usleep(200000);
	double idle = cpu_seconds() - c0;
	/* and it wakes for the next call */
	vm_pool_run(p, N, tally_item, &t);
	for (int k = 0; k < N; k++)
		ck_assert_int_eq(atomic_load(&hits[k]), 2);
	/* woken ahead of a call that does not come (vm_pool_wake, twice), the workers watch
	 * once more and sleep again: as little CPU time; then the call comes */
	usleep(10000);
	double w0 = cpu_seconds();
	vm_pool_wake(p);
	vm_pool_wake(p);
	usleep(200000);
	double woken = cpu_seconds() - w0;
	vm_pool_run(p, N, tally_item, &t);
	for (int k = 0; k < N; k++)
		ck_assert_int_eq(atomic_load(&hits[k]), 3);
	vm_pool_free(p);
	vm_pool_wake(NULL); /* nothing to wake */
	vm_pool *one = vm_pool_new(1);
	vm_pool_wake(one);
	vm_pool_free(one);
	ck_assert_msg(idle < 0.02, "an idle pool of 8 threads spent %.3f s of CPU in 0.2 s",
		      idle);
	ck_assert_msg(woken < 0.02, "a pool of 8 threads woken for no call spent %.3f s of "
		      "CPU in 0.2 s", woken);
}
END_TEST

#define RUN(threads)                                                                       \
	"vmflow: 1\nseed: 2\n" threads                                                     \
	"tissue: {lattice: hexagonal, cells: [6, 6], perturb: 0.1}\n"                      \
	"boundary: {plugin: periodic}\n"                                                   \
	"forces: [{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}]\n"         \
	"dissipation: {plugin: substrate, xi: 1}\n"                                        \
	"integrator: {plugin: euler, dt: 0.01}\n"                                          \
	"stages: [{until: 0.05}]\n"

static void square(void *arg, int k)
{
	((double *)arg)[k] = (double)k * k;
}

START_TEST(host_threads_and_parallel)
{
	/* the ctx's host: the run's thread count, and parallel over it */
	th_run t;
	th_open(&t, RUN("threads: 3\n"), NULL);
	ck_assert_int_eq(t.pl->threads, 3);
	ck_assert_int_eq(t.ctx->host->threads(t.ctx), 3);
	double out[100];
	memset(out, 0, sizeof out);
	t.ctx->host->parallel(t.ctx, 100, square, out);
	for (int k = 0; k < 100; k++)
		ck_assert(out[k] == (double)k * k);
	ck_assert(vm_run_summary_num(t.run, "threads") == 3);
	th_close(&t);
	th_open(&t, RUN(""), NULL);
	ck_assert_int_eq(t.ctx->host->threads(t.ctx), 1); /* the default */
	ck_assert(vm_run_summary_num(t.run, "threads") == 1);
	th_close(&t);
}
END_TEST

START_TEST(threads_key_bad_values)
{
	/* each bad value is named with its file:line:col, the key and what is expected */
	static const struct {
		const char *v, *says;
	} bad[] = {{"0", "threads: 0 is out of range; expected 1 <= threads <= 256"},
		   {"-1", "threads: -1 is out of range; expected 1 <= threads <= 256"},
		   {"two", "threads: 'two' is not an integer"},
		   {"1.5", "threads: '1.5' is not an integer"},
		   {"257", "threads: 257 is out of range"},
		   {"[2]", "threads: expected an integer, got a list"}};
	for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
		char yaml[2048], key[64], file[256], where[300];
		snprintf(key, sizeof key, "threads: %s\n", bad[i].v);
		snprintf(yaml, sizeof yaml, RUN("%s"), key);
		vm_registry *reg = vm_registry_new();
		vm_diag d = {0};
		vm_pipeline *pl = th_load(yaml, reg, &d, file, sizeof file);
		ck_assert_msg(pl == NULL, "threads: %s was accepted", bad[i].v);
		const char *text = th_diag_text(&d);
		snprintf(where, sizeof where, "%s:3:10: error: ", file);
		ck_assert_msg(strstr(text, where) && strstr(text, bad[i].says),
			      "threads: %s: %s", bad[i].v, text);
		vm_diag_free(&d);
		vm_registry_free(reg);
	}
}
END_TEST

START_TEST(set_threads_records_them)
{
	/* --threads N (vm_pipeline_set_threads) is what the resolved pipeline says */
	vm_registry *reg = vm_registry_new();
	vm_diag d = {0};
	char file[256];
	vm_pipeline *pl = th_load(RUN("threads: 2\n"), reg, &d, file, sizeof file);
	ck_assert_ptr_nonnull(pl);
	vm_pipeline_set_threads(pl, 5);
	ck_assert_int_eq(pl->threads, 5);
	const vm_node *n = vm_map_get(pl->root, "threads");
	ck_assert_ptr_nonnull(n);
	ck_assert_str_eq(n->text, "5");
	vm_pipeline_free(pl);
	vm_registry_free(reg);
	vm_diag_free(&d);
}
END_TEST


/* ---- the core's force pass on the threads (tissue/geom.c) ---- */

/* made-up coefficients for cell c, added as a plugin adds them (onto the zeroed ones) */
static void add_coef(vm_cell_coef *cc, const vm_geom *g, int nc)
{
	for (int c = 0; c < nc; c++) {
		for (int i = 0; i < 4; i++)
			cc->g[4 * c + i] += 0.1 * (c % 7 - 3) + 0.01 * i + 0.3 * g->area[c];
		cc->h[c] += g->perim[c] - 3.7;
	}
}

/* the force pass as on one thread, serial: geometry, coefficients zeroed and added, the
 * scatter onto f (zeroed first, or onto base) */
static void coef_forces_serial(const vm_mesh *m, const double *base, double *f)
{
	vm_geom g = {0};
	vm_cell_coef cc = {0};
	ck_assert_int_eq(vm_geom_eval(&g, m, m->x), VM_OK);
	ck_assert_int_eq(vm_cell_coef_reset(&cc, m->nc), VM_OK);
	add_coef(&cc, &g, m->nc);
	for (int i = 0; i < 2 * m->nv; i++)
		f[i] = base ? base[i] : 0;
	vm_cell_coef_apply(&cc, &g, m, f);
	vm_geom_free(&g);
	vm_cell_coef_free(&cc);
}

/* The geometry with the coefficients zeroed in its items, and the coefficients' pass as
 * a gather onto f, fresh (f full of NaN: written whole, the corner map made in the
 * gather's items when it is stale) or added to f's forces (the map made first): on 1,
 * 2 and 3 threads the same bits as the serial pass, before and after T1s changed the
 * topology, with the map stale and current; and with a map that cannot be made (a
 * vertex's cells not its cells' vertices), the scatter's bits, NaN-free, all the same.
 * Fails if an item zeroes another's coefficients or misses its own, if a fresh gather
 * reads f, or if a failed map leaves the gather's sums or the NaN in f. */
START_TEST(force_pass_same_bits)
{
	vm_mesh *m;
	char err[256];
	vm_lattice_spec spec = {40, 40, 1.0, 1};
	ck_assert_msg(vm_lattice_hex(&m, &spec, err, sizeof err) == VM_OK, "%s", err);
	vm_rng rng;
	vm_rng_seed(&rng, 7);
	vm_mesh_perturb(m, 0.15, &rng);
	size_t nf = 2 * (size_t)m->nv;
	double *ref = malloc(nf * sizeof(double)), *refb = malloc(nf * sizeof(double));
	double *base = malloc(nf * sizeof(double)), *f = malloc(nf * sizeof(double));
	for (size_t i = 0; i < nf; i++)
		base[i] = 1e-3 * (double)(i % 101) - 0.05;
	int t1s = 0;
	for (int round = 0; round < 3; round++) {
		if (round > 0) /* T1s on every 97th junction that allows one: a new topology */
			for (int e = round; e < m->ne; e += 97) {
				vm_t1_cells cells;
				if (!vm_t1_blocked(m, e, &cells) &&
				    vm_t1_apply(m, e, 0.02, &cells) == VM_OK)
					t1s++;
			}
		coef_forces_serial(m, NULL, ref);
		coef_forces_serial(m, base, refb);
		for (int threads = 1; threads <= 3; threads++) {
			vm_pool *p = vm_pool_new(threads);
			ck_assert_ptr_nonnull(p);
			for (int fresh = 0; fresh < 2; fresh++) {
				vm_geom g = {0};
				vm_cell_coef cc = {0};
				vm_corners vc = {0};
				ck_assert_int_eq(vm_cell_coef_size(&cc, m->nc), VM_OK);
				for (int c = 0; c < m->nc; c++) { /* what a last pass left */
					cc.h[c] = NAN;
					for (int i = 0; i < 4; i++)
						cc.g[4 * c + i] = NAN;
				}
				ck_assert_int_eq(vm_geom_eval_on(&g, m, m->x, &cc, p), VM_OK);
				add_coef(&cc, &g, m->nc);
				for (int pass = 0; pass < 2; pass++) { /* the map stale, current */
					for (size_t i = 0; i < nf; i++)
						f[i] = fresh ? NAN : base[i];
					vm_cell_coef_apply_on(&cc, &g, m, f, fresh, &vc, p);
					ck_assert_msg(!memcmp(f, fresh ? ref : refb, nf * sizeof(double)),
						      "round %d, %d threads, fresh %d, pass %d: forces "
						      "differ from the serial pass's", round, threads,
						      fresh, pass);
				}
				ck_assert_int_eq(vc.ok, threads > 1);
				/* a vertex listing a cell it is not in: the map fails, the
				 * scatter gives the forces */
				int v = vm_cell_verts(m, 0)[0], keep = m->vcell[VM_MAXDEG * v];
				m->vcell[VM_MAXDEG * v] = m->nc / 2;
				m->topo_version++;
				for (size_t i = 0; i < nf; i++)
					f[i] = fresh ? NAN : base[i];
				vm_cell_coef_apply_on(&cc, &g, m, f, fresh, &vc, p);
				ck_assert_msg(!memcmp(f, fresh ? ref : refb, nf * sizeof(double)),
					      "round %d, %d threads, fresh %d: a map that fails "
					      "gives other forces than the scatter's", round,
					      threads, fresh);
				ck_assert_int_eq(vc.ok, 0);
				m->vcell[VM_MAXDEG * v] = keep;
				m->topo_version++;
				vm_corners_free(&vc);
				vm_geom_free(&g);
				vm_cell_coef_free(&cc);
			}
			vm_pool_free(p);
		}
	}
	ck_assert_int_gt(t1s, 20);
	free(ref);
	free(refb);
	free(base);
	free(f);
	vm_mesh_free(m);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("threads");
	TCase *tc = tcase_create("pool");
	tcase_add_test(tc, every_item_once);
	tcase_add_test(tc, no_items_no_calls);
	tcase_add_test(tc, nested_calls_run_serially);
	tcase_add_test(tc, concurrent_callers);
	tcase_add_test(tc, calls_back_to_back_and_apart);
	tcase_add_test(tc, late_workers_skip_closed_calls);
	tcase_add_test(tc, idle_pool_burns_nothing);
	suite_add_tcase(s, tc);
	tc = tcase_create("run");
	tcase_add_test(tc, host_threads_and_parallel);
	tcase_add_test(tc, threads_key_bad_values);
	tcase_add_test(tc, set_threads_records_them);
	suite_add_tcase(s, tc);
	tc = tcase_create("passes");
	tcase_add_test(tc, force_pass_same_bits);
	suite_add_tcase(s, tc);
	return th_main(s);
}
