/* Settings of the whole process that a simulation wants, made by the programs that run
 * one (vmflow, the benchmarks, a Python session), never behind their back by the library.
 *
 * Freed memory is kept: a factor refresh allocates and frees a few hundred kB, and by
 * default glibc maps blocks that large afresh (above 128 kB) and hands the top of the heap
 * back to the kernel, so every refresh would fault its pages in again (docs/integrators.md
 * has the measured cost). */
#include <malloc.h>

#include "base/base.h"

void vm_process_tune(void)
{
#ifdef M_MMAP_THRESHOLD
	static int done;
	if (done++)
		return;
	mallopt(M_MMAP_THRESHOLD, 64 << 20);
	mallopt(M_TRIM_THRESHOLD, 128 << 20);
#endif
}
