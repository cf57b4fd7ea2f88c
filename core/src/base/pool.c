/* The run's threads: a fork-join pool of T - 1 workers and the calling thread, made once
 * per run. vm_pool_run hands out items 0 .. n-1 through one atomic counter; whoever takes
 * item k runs fn(arg, k), so items run in any order and on any thread, and a result is
 * the same for every T only when item k's work depends on k alone (its output in a place
 * of its own, reduced afterwards in a fixed order: the callers' part of the bargain).
 *
 * One call at a time: a call made while another is running (from inside an item, or from
 * a second thread) runs its items itself, in order, on the thread that made it. Workers
 * sleep on a condition variable between calls; the caller waits on another until every
 * worker has left the call, so that nothing of it is touched once it returns. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "base.h"

struct vm_pool {
	int threads;             /* T: the workers and the caller */
	int nworkers;            /* workers started (T - 1 unless a start failed) */
	pthread_t *worker;
	pthread_mutex_t mu;
	pthread_cond_t go, done; /* a call begins; the last worker has left it */
	long gen;                /* calls begun (workers wait for it to change) */
	int quit;
	int active;              /* workers still inside the current call */
	atomic_int busy;         /* a call is running: another one runs serially */
	/* the current call */
	void (*fn)(void *arg, int k);
	void *arg;
	int n;
	atomic_int next;         /* the next item to take */
};

/* Items are taken in runs of consecutive ones (an eighth of a thread's share): one thread
 * then walks neighbouring items' memory in order, and two threads meet at the ends of runs,
 * not at every item's. */
static void take_items(vm_pool *p)
{
	int run = p->n / (8 * p->threads);
	run = run < 1 ? 1 : run;
	for (;;) {
		int k = atomic_fetch_add_explicit(&p->next, run, memory_order_relaxed);
		if (k >= p->n)
			return;
		int k1 = k + run < p->n ? k + run : p->n;
		for (; k < k1; k++)
			p->fn(p->arg, k);
	}
}

static void *worker_main(void *data)
{
	vm_pool *p = data;
	long seen = 0;
	pthread_mutex_lock(&p->mu);
	for (;;) {
		while (p->gen == seen && !p->quit)
			pthread_cond_wait(&p->go, &p->mu);
		if (p->quit)
			break;
		seen = p->gen;
		pthread_mutex_unlock(&p->mu);
		take_items(p);
		pthread_mutex_lock(&p->mu);
		if (--p->active == 0)
			pthread_cond_signal(&p->done);
	}
	pthread_mutex_unlock(&p->mu);
	return NULL;
}

vm_pool *vm_pool_new(int threads)
{
	vm_pool *p = calloc(1, sizeof *p);
	if (!p)
		return NULL;
	p->threads = threads < 1 ? 1 : threads;
	atomic_init(&p->busy, 0);
	atomic_init(&p->next, 0);
	if (p->threads == 1)
		return p;
	p->worker = calloc((size_t)p->threads - 1, sizeof *p->worker);
	if (!p->worker || pthread_mutex_init(&p->mu, NULL)) {
		free(p->worker);
		free(p);
		return NULL;
	}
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
	p->n = n;
	atomic_store_explicit(&p->next, 0, memory_order_relaxed);
	p->active = p->nworkers;
	p->gen++;
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->mu);
	take_items(p);
	pthread_mutex_lock(&p->mu);
	while (p->active > 0)
		pthread_cond_wait(&p->done, &p->mu);
	pthread_mutex_unlock(&p->mu);
	atomic_store(&p->busy, 0);
}

void vm_pool_free(vm_pool *p)
{
	if (!p)
		return;
	if (p->threads > 1) {
		pthread_mutex_lock(&p->mu);
		p->quit = 1;
		pthread_cond_broadcast(&p->go);
		pthread_mutex_unlock(&p->mu);
		for (int i = 0; i < p->nworkers; i++)
			pthread_join(p->worker[i], NULL);
		pthread_cond_destroy(&p->go);
		pthread_cond_destroy(&p->done);
		pthread_mutex_destroy(&p->mu);
	}
	free(p->worker);
	free(p);
}
