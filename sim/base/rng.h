/* rng.h -- the seeded noise source of the virtual rig.
 *
 * xoshiro256** (Blackman & Vigna 2018) seeded from one uint64 by splitmix64,
 * as its authors recommend, so that every seed (0 included) gives a
 * well-mixed, non-zero state.  Normal deviates by Marsaglia's polar method,
 * which makes them in pairs: the second is cached in the struct, so the
 * stream of a given seed depends only on the sequence of calls.
 *
 * The struct is caller-owned and plain data: copying it forks the stream.
 * No allocation, no global state; one generator per thread. */
#ifndef FR_RNG_H
#define FR_RNG_H

#include <stdint.h>

struct rng {
	uint64_t s[4];
	int      have_spare;  /* 1: spare holds the second deviate of a pair */
	double   spare;
};

/* State from splitmix64(seed), spare cleared. */
void     rng_seed(struct rng *r, uint64_t seed);

/* The next 64 random bits. */
uint64_t rng_next_u64(struct rng *r);

/* Uniform on the open interval (0, 1): never exactly 0 or 1 (53-bit grid
 * offset by half a step). */
double   rng_uniform(struct rng *r);

/* Standard normal N(0, 1). */
double   rng_normal(struct rng *r);

#endif
