/* The wall clock of the run's timings, progress line and checkpoint schedule. */
#include <time.h>

#include "base/base.h"

double vm_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
