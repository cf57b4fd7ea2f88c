/* xoshiro256** seeded through splitmix64: fast, 256-bit state, passes BigCrush.
 * Written from the published algorithm description. */
#include <math.h>

#include "vmflow/rng.h"

static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

void vm_rng_seed(vm_rng *r, uint64_t seed)
{
	for (int i = 0; i < 4; i++)
		r->s[i] = splitmix64(&seed);
}

static inline uint64_t rotl(uint64_t x, int k)
{
	return (x << k) | (x >> (64 - k));
}

uint64_t vm_rng_next(vm_rng *r)
{
	uint64_t *s = r->s;
	uint64_t out = rotl(s[1] * 5, 7) * 9;
	uint64_t t = s[1] << 17;
	s[2] ^= s[0];
	s[3] ^= s[1];
	s[1] ^= s[2];
	s[0] ^= s[3];
	s[2] ^= t;
	s[3] = rotl(s[3], 45);
	return out;
}

double vm_rng_uniform(vm_rng *r)
{
	return (double)(vm_rng_next(r) >> 11) * 0x1.0p-53;
}

void vm_rng_normal2(vm_rng *r, double *z0, double *z1)
{
	/* u1 in (0, 1]: log never sees 0 */
	double u1 = 1.0 - vm_rng_uniform(r), u2 = vm_rng_uniform(r);
	double rad = sqrt(-2.0 * log(u1)), a = 6.283185307179586 * u2;
	*z0 = rad * cos(a);
	*z1 = rad * sin(a);
}

double vm_rng_normal(vm_rng *r)
{
	double z0, z1;
	vm_rng_normal2(r, &z0, &z1);
	return z0;
}

void vm_rng_keyed(vm_rng *out, uint64_t base, uint64_t key)
{
	/* the key through one round of splitmix's finalizer before it meets the base, so that
	 * keys k and k + 1 do not give seeds one splitmix increment apart (whose sequences
	 * would be the same words shifted by one) */
	uint64_t k = key + 0x9e3779b97f4a7c15ULL;
	k = (k ^ (k >> 30)) * 0xbf58476d1ce4e5b9ULL;
	k = (k ^ (k >> 27)) * 0x94d049bb133111ebULL;
	k ^= k >> 31;
	vm_rng_seed(out, base ^ k);
}
