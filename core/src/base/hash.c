/* FNV-1a, 64 bits (vmflow/hash.h). */
#include "base/base.h"

uint64_t vm_hash64(const void *p, size_t n, uint64_t h)
{
	const unsigned char *b = p;
	for (size_t i = 0; i < n; i++)
		h = (h ^ b[i]) * 0x100000001b3ull;
	return h;
}
