/* vmflow_membw: how fast this machine's cores read memory, on one thread and on several,
 * for arrays from cache-sized to beyond the last-level cache: the ceiling of what more
 * threads can gain in a pass that streams its data (docs/integrators.md, "Large tissues":
 * the 200 x 200 box's factor is ~21 MB of rows and values).
 *
 *   vmflow_membw [THREADS [MB...]]     (default 2 threads; 1 8 21 64 256 MB)
 *
 * For each size, each thread sums an array of its own of that size (four sums at a time, so
 * that a core's adds do not bound it), over and over for about half a second; printed: the
 * bytes read a second by one thread alone, then by THREADS at once (in all and per thread),
 * and their ratio. Then, on two threads or more, how long a cache line takes from one
 * thread's core to another's: two threads hand a counter back and forth, each waiting
 * for the other's write; half the round trip is one way. That is what a pass pays for
 * each line another core wrote last (docs/integrators.md, "Where the two cores are").
 * A wall-clock figure: the machine as it was while it ran (run it with nothing else
 * running). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec + 1e-9 * t.tv_nsec;
}

typedef struct {
	double *a, sum;
	size_t n;
	int reps;
} job;

static void *stream(void *p)
{
	job *j = p;
	double s = 0;
	for (int r = 0; r < j->reps; r++) {
		double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
		for (size_t i = 0; i + 3 < j->n; i += 4) {
			s0 += j->a[i];
			s1 += j->a[i + 1];
			s2 += j->a[i + 2];
			s3 += j->a[i + 3];
		}
		s += s0 + s1 + s2 + s3;
	}
	j->sum = s;
	return NULL;
}

/* GB read a second by th threads on their arrays of n doubles; < 0 if a thread would not start */
static double rate(job *js, int th, size_t n, int reps)
{
	pthread_t t[64];
	for (int k = 0; k < th; k++)
		js[k].reps = reps;
	double t0 = now();
	int made = 0;
	for (; made < th; made++)
		if (pthread_create(&t[made], NULL, stream, &js[made]))
			break;
	for (int k = 0; k < made; k++)
		pthread_join(t[k], NULL);
	if (made < th)
		return -1;
	return (double)th * n * sizeof(double) * reps / (now() - t0) / 1e9;
}

/* the counter the two threads hand back and forth, on a cache line of its own */
static _Alignas(64) atomic_long baton;
#define HANDS 1000000L

/* the other thread: takes the baton at each odd value, hands it back at the even one */
static void *hand_back(void *arg)
{
	(void)arg;
	for (long i = 0; i < HANDS; i++) {
		while (atomic_load_explicit(&baton, memory_order_acquire) != 2 * i + 1)
			;
		atomic_store_explicit(&baton, 2 * i + 2, memory_order_release);
	}
	return NULL;
}

/* ns one way for a cache line between two threads' cores, < 0 if the thread would not start */
static double line_ns(void)
{
	pthread_t t;
	atomic_store(&baton, 0);
	if (pthread_create(&t, NULL, hand_back, NULL))
		return -1;
	double t0 = now();
	for (long i = 0; i < HANDS; i++) {
		atomic_store_explicit(&baton, 2 * i + 1, memory_order_release);
		while (atomic_load_explicit(&baton, memory_order_acquire) != 2 * i + 2)
			;
	}
	double dt = now() - t0;
	pthread_join(t, NULL);
	return 0.5e9 * dt / HANDS;
}

/* a whole number from lo to hi, else -1 */
static long whole(const char *a, long lo, long hi)
{
	char *end;
	long v = strtol(a, &end, 10);
	return end != a && !*end && v >= lo && v <= hi ? v : -1;
}

int main(int argc, char **argv)
{
	int th = argc > 1 ? (int)whole(argv[1], 1, 64) : 2;
	if (th < 0) {
		fprintf(stderr, "vmflow_membw: THREADS is '%s': expected a whole number from 1 to 64\n", argv[1]);
		return 2;
	}
	static const int dflt[] = {1, 8, 21, 64, 256};
	int nsz = argc > 2 ? argc - 2 : 5;
	for (int q = 2; q < argc; q++)
		if (whole(argv[q], 1, 1 << 20) < 0) {
			fprintf(stderr, "vmflow_membw: MB is '%s': expected a whole number of megabytes from 1\n", argv[q]);
			return 2;
		}
	printf("%8s %16s %18s %18s %8s\n", "MB", "1 thread GB/s", "threads GB/s", "per thread GB/s", "gain");
	for (int q = 0; q < nsz; q++) {
		int mb = argc > 2 ? (int)whole(argv[q + 2], 1, 1 << 20) : dflt[q];
		size_t n = (size_t)mb * 1024 * 1024 / sizeof(double);
		job js[64];
		for (int k = 0; k < th; k++) {
			js[k].n = n;
			if (!(js[k].a = malloc(n * sizeof(double)))) {
				fprintf(stderr, "vmflow_membw: out of memory for %d arrays of %d MB\n", th, mb);
				return 1;
			}
			for (size_t i = 0; i < n; i++)
				js[k].a[i] = 1e-9 * (double)i;
		}
		/* about half a second on one thread at ~40 GB/s */
		int reps = (int)(20e9 / ((double)n * sizeof(double))) + 1;
		rate(js, 1, n, 1); /* warm */
		double one = rate(js, 1, n, reps), all = rate(js, th, n, reps);
		if (one < 0 || all < 0) {
			fprintf(stderr, "vmflow_membw: could not start %d threads\n", th);
			return 1;
		}
		printf("%8d %16.1f %18.1f %18.1f %7.2fx\n", mb, one, all, all / th, all / one);
		for (int k = 0; k < th; k++)
			free(js[k].a);
	}
	if (th >= 2) {
		double ns = line_ns();
		if (ns < 0) {
			fprintf(stderr, "vmflow_membw: could not start a second thread\n");
			return 1;
		}
		printf("a cache line from one thread's core to another's: %.0f ns one way\n", ns);
	}
	return 0;
}
