/* The whole-step rule (vmflow/steps.h): the one test of "a whole number of steps" that the
 * pipeline's stages and observer intervals and the loop's sampling grid all use. */
#include <math.h>

#include "base/base.h"

int vm_steps_whole(double span, double dt, double *n)
{
	double x = span / dt, k = nearbyint(x);
	if (n)
		*n = k;
	return fabs(x - k) <= VM_STEPS_TOL * fmax(1, fabs(x));
}
