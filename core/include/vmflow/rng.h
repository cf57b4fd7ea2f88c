/* Seeded random numbers: xoshiro256** (Blackman & Vigna), state seeded by splitmix64.
 * The whole generator state is the four words below, so a checkpoint can save it. */
#ifndef VMFLOW_RNG_H
#define VMFLOW_RNG_H

#include <stdint.h>

typedef struct vm_rng {
	uint64_t s[4];
} vm_rng;

void vm_rng_seed(vm_rng *r, uint64_t seed);
uint64_t vm_rng_next(vm_rng *r);
/* Uniform in [0, 1) with 53 random bits. */
double vm_rng_uniform(vm_rng *r);

#endif
