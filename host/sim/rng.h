/* The random numbers of the simulator and of the test support (DESIGN.md section 4.9).
 *
 * xoshiro256** (Blackman and Vigna) seeded by SplitMix64, uniforms with 53 random bits, and
 * standard normals by the Marsaglia polar method. The polar method needs one logarithm per pair:
 * it is lib/'s tg8a_log (IEEE-754 +, -, *, / only), and the square root is IEEE's correctly
 * rounded sqrt, so the stream is bit-identical on every machine and libm (C99 mode keeps GCC from
 * contracting a*b+c into an FMA). The same generator serves `tg8a sim` and the simulated records
 * of the C suites (tests/support/tg8a_sim.c links this file), so there is one copy of it.
 */
#ifndef HOST_SIM_RNG_H
#define HOST_SIM_RNG_H

#include <stdint.h>

/** Generator state: the four xoshiro256** words and the polar method's second normal. */
typedef struct {
    uint64_t s[4];
    double spare;
    int has_spare;
} rng_t;

/**
 * \brief Seeds the generator: the four state words are four SplitMix64 outputs from the seed
 *        (any seed, 0 included, gives a state that is not all zero).
 */
void rng_seed(rng_t *r, uint64_t seed);

/** \brief The next 64-bit output of xoshiro256**. */
uint64_t rng_next(rng_t *r);

/** \brief A uniform double in [0, 1): the top 53 bits of the next output times 2^-53. */
double rng_uniform(rng_t *r);

/**
 * \brief A standard normal deviate (Marsaglia polar method: two per accepted pair, the second
 *        kept for the next call).
 */
double rng_gauss(rng_t *r);

/** \brief One SplitMix64 step: advances *state and returns its output (seeding, known answers). */
uint64_t rng_splitmix64(uint64_t *state);

#endif
