/**
 * @file catacal/rng.h
 * @brief A small seeded random generator (core): xoshiro256** seeded by splitmix64.
 *
 * Thread safety: a generator is a caller-owned value; give each thread its own.
 *
 * Everything random in catacal (renders, cross-validation, benchmarks, tests) draws from
 * this generator so that the same seed gives the same bytes on every platform.
 */
#ifndef CATACAL_RNG_H
#define CATACAL_RNG_H

#include <stdint.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Generator state; a caller-owned value. */
struct catacal_rng {
	uint64_t s[4];     /**< xoshiro256** state */
	double spare;      /**< second normal deviate of the last Box-Muller pair */
	int has_spare;     /**< 1 if spare is valid */
};

/** Seed the generator (any seed, 0 included, is fine). */
CATACAL_API void catacal_rng_seed(struct catacal_rng *r, uint64_t seed);

/** Next 64 random bits. */
CATACAL_API uint64_t catacal_rng_u64(struct catacal_rng *r);

/** Uniform integer in [0, n), n >= 1, without modulo bias. */
CATACAL_API uint32_t catacal_rng_below(struct catacal_rng *r, uint32_t n);

/** Uniform double in [0, 1) with 53 random bits. */
CATACAL_API double catacal_rng_uniform(struct catacal_rng *r);

/** Uniform double in [lo, hi). */
CATACAL_API double catacal_rng_range(struct catacal_rng *r, double lo, double hi);

/** Standard normal deviate (Box-Muller). */
CATACAL_API double catacal_rng_normal(struct catacal_rng *r);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_RNG_H */
