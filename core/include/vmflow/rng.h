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
/* A standard normal deviate (Box-Muller on two uniforms; the second of the pair is
 * discarded, so that the state alone is all there is to save). */
double vm_rng_normal(vm_rng *r);
/* Two standard normal deviates from one pair of uniforms. */
void vm_rng_normal2(vm_rng *r, double *z0, double *z1);
/* A generator for one key of a counter-based family: *out depends only on (base, key),
 * and distinct keys give unrelated sequences. For noise that must be the same whenever
 * the same step is taken, however often it is evaluated or resumed. */
void vm_rng_keyed(vm_rng *out, uint64_t base, uint64_t key);

#endif
