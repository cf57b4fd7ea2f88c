/* The run's threads: a fork-join pool of T - 1 workers and the calling thread, made once
 * per run. vm_pool_run hands out items 0 .. n-1, each thread a share of its own first
 * and then what is left of the others' (take_items); whoever takes item k runs fn(arg,
 * k), so items run in any order and on any thread, and a
 * result is the same for every T only when item k's work depends on k alone (its output
 * in a place of its own, reduced afterwards in a fixed order: the callers' part of the
 * bargain).
 *
 * One call at a time: a call made while another is running (from inside an item, or from
 * a second thread) runs its items itself, in order, on the thread that made it. Between
 * calls a worker first watches for the next one for up to VM_POOL_SPIN_NS, then sleeps
 * on a condition variable. A worker joins a call before it reads anything of it; the
 * caller, its own items done, closes the call to workers that have not joined yet (they
 * skip it) and waits only for those that have, watching as long, then asleep on another
 * condition variable, so that nothing of the call is touched once it returns. A step
 * makes dozens of calls with short serial stretches between them: a worker woken from
 * its sleep for each one came late, its items taken meanwhile by the caller (the 100 x
 * 100 box's solves ran mostly on one thread), and the caller then waited for it to
 * arrive and leave empty-handed: a worker late by a wake-up or, on a loaded machine, by
 * another job's time slice made the call as long as that (perf on the 200 x 200 box, two
 * threads, the machine loaded: the geometry's items 90% on the caller). A watching
 * thread yields its core at every eighth look, so that on a loaded machine (or with more
 * threads than cores) the thread it waits for can run, and pauses the core at the
 * others: a yield enters the kernel (costly in a virtual machine) and, with other jobs
 * waiting for the core, lets them run first. A caller that knows a call is coming wakes
 * the sleeping workers ahead of it (vm_pool_wake: the force pass, at its start), so that
 * their wake-up runs alongside its serial part instead of after the call has begun. */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>

#include "base.h"

/* how long a thread watches for the next call (a worker) or for the workers to leave
 * (the caller) before it sleeps */
#define VM_POOL_SPIN_NS 50000

static long now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000000000L + ts.tv_nsec;
}

/* look i's pause: at every eighth the core to any other thread that wants it (a worker
 * not yet running, another job), which on a loaded machine is what lets the watched one
 * come (on an idle core it returns at once); else the CPU's spin-wait hint */
static inline void relax(int i)
{
	if ((i & 7) == 7)
		sched_yield();
	else
#if defined(__x86_64__) || defined(__i386__)
		__builtin_ia32_pause();
#elif defined(__aarch64__)
		__asm__ __volatile__("yield");
#else
		;
#endif
}

/* after every 8th look: whether VM_POOL_SPIN_NS have passed since the first (*t0) */
static int watched_enough(int i, long *t0)
{
	if ((i & 7) != 7)
		return 0;
	long t = now_ns();
	if (!*t0)
		*t0 = t;
	return t - *t0 > VM_POOL_SPIN_NS;
}

struct vm_pool {
	int threads;             /* T: the workers and the caller */
	int nworkers;            /* workers started (T - 1 unless a start failed) */
	pthread_t *worker;
	pthread_mutex_t mu;
	pthread_cond_t go, done; /* a call begins; the last worker has left it */
	atomic_long gen;         /* calls begun (workers wait for it to change) */
	atomic_int quit;
	/* the current call's doors: its number (gen) above JOIN_SHIFT, JOIN_CLOSED once the
	 * caller has closed it, and the workers inside it below */
	atomic_ullong join;
	atomic_int busy;         /* a call is running: another one runs serially */
	atomic_int sleeping;     /* workers asleep on go */
	long poke;               /* wake-ups ahead of a call (under mu) */
	/* the current call */
	void (*fn)(void *arg, int k);
	void *arg;
	struct range *range;     /* [threads]: each thread's share of its items */
	atomic_int wid;          /* worker indices handed out (1 .. T - 1; the caller is 0) */
};

/* Thread t's share of a call's items, [lo, hi) in one word (lo in the low half, hi in the
 * high), on a cache line of its own: the two ends are taken by compare-and-swap, the
 * front by t, the back by a thread that has run out of its own */
typedef struct range {
	_Alignas(64) atomic_ullong lohi;
	char pad[64 - sizeof(atomic_ullong)];
} range;

#define JOIN_SHIFT 32
#define JOIN_CLOSED (1ull << 31)
#define JOIN_INSIDE (JOIN_CLOSED - 1)

/* Thread t (the caller 0, the workers 1 .. T - 1, the same for the pool's life) takes the
 * items of its own share of every call, items n t / T .. n (t + 1) / T - 1, from the
 * front, in runs of a quarter of what is left of it (at least one); then, its share done,
 * the other shares' from the back, in the same runs. So the same thread works on the same
 * items call after call, and the memory they write stays in its core's caches: on a
 * machine whose cores are far apart (here a cache line takes ~200 ns from one core to the
 * other, the time of a read from memory) a thread that took whatever items came next
 * wrote, at every call, lines the other core had written at the last one, and the 200 x
 * 200 box's force pass on two threads took 4.0 ms a step instead of 3.1-3.3
 * (docs/integrators.md, "Where the two cores are"). A worker that comes late (asleep, or its core
 * taken by another job) finds its share taken from the back meanwhile, as it found its
 * items taken before. Which thread runs an item changes no result (the callers' part of
 * the bargain, above). */
static void take_items(vm_pool *p, int self)
{
	int T = p->threads;
	for (int q = 0; q < T; q++) {
		int own = q == 0;
		range *r = p->range + (self + q) % T;
		unsigned long long v = atomic_load_explicit(&r->lohi, memory_order_relaxed);
		for (;;) {
			unsigned lo = (unsigned)v, hi = (unsigned)(v >> 32);
			if (lo >= hi)
				break;
			unsigned run = (hi - lo) / 4 ? (hi - lo) / 4 : 1;
			unsigned long long w = own ? v + run : v - ((unsigned long long)run << 32);
			if (!atomic_compare_exchange_weak_explicit(&r->lohi, &v, w,
								   memory_order_relaxed,
								   memory_order_relaxed))
				continue; /* v is the share now */
			for (unsigned k = own ? lo : hi - run, k1 = k + run; k < k1; k++)
				p->fn(p->arg, (int)k);
			v = atomic_load_explicit(&r->lohi, memory_order_relaxed);
		}
	}
}

/* a worker: whether a call after the one it saw has begun (or the pool quits), watched for
 * a while, then asleep; woken ahead of a call (vm_pool_wake), watched for again */
static void wait_call(vm_pool *p, long seen)
{
	for (;;) {
		long t0 = 0;
		for (int i = 0;; i++) {
			if (atomic_load_explicit(&p->gen, memory_order_acquire) != seen ||
			    atomic_load_explicit(&p->quit, memory_order_relaxed))
				return;
			relax(i);
			if (watched_enough(i, &t0))
				break;
		}
		pthread_mutex_lock(&p->mu);
		long poked = p->poke;
		atomic_fetch_add(&p->sleeping, 1);
		while (atomic_load(&p->gen) == seen && !atomic_load(&p->quit) && p->poke == poked)
			pthread_cond_wait(&p->go, &p->mu);
		atomic_fetch_sub(&p->sleeping, 1);
		pthread_mutex_unlock(&p->mu);
	}
}

/* the caller: the call closed to workers not yet in it, then until every worker in it
 * has left, watched for a while, then asleep */
static void wait_left(vm_pool *p)
{
	unsigned long long in = atomic_fetch_or(&p->join, JOIN_CLOSED);
	if (!(in & JOIN_INSIDE))
		return;
	long t0 = 0;
	for (int i = 0; atomic_load_explicit(&p->join, memory_order_acquire) & JOIN_INSIDE; i++) {
		relax(i);
		if (watched_enough(i, &t0)) {
			pthread_mutex_lock(&p->mu);
			while (atomic_load(&p->join) & JOIN_INSIDE)
				pthread_cond_wait(&p->done, &p->mu);
			pthread_mutex_unlock(&p->mu);
			return;
		}
	}
}

/* a worker: into call g unless it is closed (or a later one has begun): 1 if in */
static int join_call(vm_pool *p, long g)
{
	unsigned long long v = atomic_load(&p->join);
	for (;;) {
		if ((long)(v >> JOIN_SHIFT) != (g & 0xffffffffL) || (v & JOIN_CLOSED))
			return 0;
		if (atomic_compare_exchange_weak(&p->join, &v, v + 1))
			return 1;
	}
}

static void *worker_main(void *data)
{
	vm_pool *p = data;
	long seen = 0;
	int self = 1 + atomic_fetch_add(&p->wid, 1);
	for (;;) {
		wait_call(p, seen);
		if (atomic_load(&p->quit))
			break;
		seen = atomic_load_explicit(&p->gen, memory_order_acquire);
		if (!join_call(p, seen))
			continue; /* closed: the caller did its items without this worker */
		take_items(p, self);
		unsigned long long v = atomic_fetch_sub(&p->join, 1);
		if ((v & JOIN_INSIDE) == 1 && (v & JOIN_CLOSED)) { /* the last out, the caller waiting */
			pthread_mutex_lock(&p->mu);
			pthread_cond_signal(&p->done);
			pthread_mutex_unlock(&p->mu);
		}
	}
	return NULL;
}

vm_pool *vm_pool_new(int threads)
{
	vm_pool *p = calloc(1, sizeof *p);
	if (!p)
		return NULL;
	p->threads = threads < 1 ? 1 : threads;
	atomic_init(&p->busy, 0);
	atomic_init(&p->wid, 0);
	atomic_init(&p->gen, 0);
	atomic_init(&p->quit, 0);
	atomic_init(&p->join, JOIN_CLOSED);
	atomic_init(&p->sleeping, 0);
	if (p->threads == 1)
		return p;
	p->worker = calloc((size_t)p->threads - 1, sizeof *p->worker);
	p->range = aligned_alloc(_Alignof(range), (size_t)p->threads * sizeof(range));
	if (!p->worker || !p->range || pthread_mutex_init(&p->mu, NULL)) {
		free(p->worker);
		free(p->range);
		free(p);
		return NULL;
	}
	for (int t = 0; t < p->threads; t++)
		atomic_init(&p->range[t].lohi, 0);
	pthread_cond_init(&p->go, NULL);
	pthread_cond_init(&p->done, NULL);
	for (int i = 0; i < p->threads - 1; i++) {
		if (pthread_create(&p->worker[i], NULL, worker_main, p))
			break;
		p->nworkers++;
	}
	if (p->nworkers < p->threads - 1) {
		vm_pool_free(p);
		return NULL;
	}
	return p;
}

int vm_pool_threads(const vm_pool *p)
{
	return p ? p->threads : 1;
}

void vm_pool_run(vm_pool *p, int n, void (*fn)(void *arg, int k), void *arg)
{
	if (n <= 0)
		return;
	int idle = 0;
	if (!p || p->nworkers == 0 || n == 1 ||
	    !atomic_compare_exchange_strong(&p->busy, &idle, 1)) {
		for (int k = 0; k < n; k++)
			fn(arg, k);
		return;
	}
	pthread_mutex_lock(&p->mu);
	p->fn = fn;
	p->arg = arg;
	for (int t = 0; t < p->threads; t++) { /* (the doors below publish the shares) */
		unsigned long long lo = (unsigned long long)n * t / p->threads;
		unsigned long long hi = (unsigned long long)n * (t + 1) / p->threads;
		atomic_store_explicit(&p->range[t].lohi, lo | hi << 32, memory_order_relaxed);
	}
	/* the doors open for this call (seq_cst: a worker that joins sees the call's fields) */
	long g = atomic_load_explicit(&p->gen, memory_order_relaxed) + 1;
	atomic_store(&p->join, (unsigned long long)(g & 0xffffffffL) << JOIN_SHIFT);
	atomic_store_explicit(&p->gen, g, memory_order_release);
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->mu);
	take_items(p, 0);
	wait_left(p);
	atomic_store(&p->busy, 0);
}

void vm_pool_wake(vm_pool *p)
{
	if (!p || p->nworkers == 0 || !atomic_load(&p->sleeping))
		return;
	pthread_mutex_lock(&p->mu);
	p->poke++;
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->mu);
}

void vm_pool_free(vm_pool *p)
{
	if (!p)
		return;
	if (p->threads > 1) {
		pthread_mutex_lock(&p->mu);
		atomic_store(&p->quit, 1);
		pthread_cond_broadcast(&p->go);
		pthread_mutex_unlock(&p->mu);
		for (int i = 0; i < p->nworkers; i++)
			pthread_join(p->worker[i], NULL);
		pthread_cond_destroy(&p->go);
		pthread_cond_destroy(&p->done);
		pthread_mutex_destroy(&p->mu);
	}
	free(p->worker);
	free(p->range);
	free(p);
}
