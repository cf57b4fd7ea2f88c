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
 * and their ratio. A wall-clock figure: the machine as it was while it ran (run it with
 * nothing else running). */
#include <pthread.h>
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
	return 0;
}
