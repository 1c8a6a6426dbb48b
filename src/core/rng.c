/*
 * xoshiro256** 1.0 (Blackman and Vigna, "Scrambled linear pseudorandom number
 * generators", 2018), seeded with splitmix64 as its authors recommend. Not for
 * cryptography.
 */
#include "catacal/rng.h"

#include "cmath.h"

static uint64_t rotl(uint64_t x, int k)
{
	return (x << k) | (x >> (64 - k));
}

static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += 0x9e3779b97f4a7c15ull);

	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

void catacal_rng_seed(struct catacal_rng *r, uint64_t seed)
{
	int i;

	for (i = 0; i < 4; i++)
		r->s[i] = splitmix64(&seed);
	r->spare = 0.0;
	r->has_spare = 0;
}

uint64_t catacal_rng_u64(struct catacal_rng *r)
{
	uint64_t *s = r->s;
	const uint64_t result = rotl(s[1] * 5, 7) * 9;
	const uint64_t t = s[1] << 17;

	s[2] ^= s[0];
	s[3] ^= s[1];
	s[1] ^= s[2];
	s[0] ^= s[3];
	s[2] ^= t;
	s[3] = rotl(s[3], 45);
	return result;
}

uint32_t catacal_rng_below(struct catacal_rng *r, uint32_t n)
{
	/* Lemire's multiply-and-reject */
	uint64_t m;
	uint32_t lo, threshold;

	if (n <= 1)
		return 0;
	m = (uint64_t)(uint32_t)(catacal_rng_u64(r) >> 32) * n;
	lo = (uint32_t)m;
	if (lo < n) {
		threshold = (uint32_t)(-n) % n;
		while (lo < threshold) {
			m = (uint64_t)(uint32_t)(catacal_rng_u64(r) >> 32) * n;
			lo = (uint32_t)m;
		}
	}
	return (uint32_t)(m >> 32);
}

double catacal_rng_uniform(struct catacal_rng *r)
{
	return (double)(catacal_rng_u64(r) >> 11) * (1.0 / 9007199254740992.0);
}

double catacal_rng_range(struct catacal_rng *r, double lo, double hi)
{
	return lo + (hi - lo) * catacal_rng_uniform(r);
}

double catacal_rng_normal(struct catacal_rng *r)
{
	double u1, u2, rad;

	if (r->has_spare) {
		r->has_spare = 0;
		return r->spare;
	}
	do
		u1 = catacal_rng_uniform(r);
	while (u1 <= 0.0);
	u2 = catacal_rng_uniform(r);
	rad = cc_sqrt(-2.0 * log(u1));
	r->spare = rad * sin(2.0 * CC_PI * u2);
	r->has_spare = 1;
	return rad * cos(2.0 * CC_PI * u2);
}
