/* Deterministic gyro record simulator for the tests: a noise model with known IEEE 952
 * coefficients (Q, N, B, K, R), producing integer counts. Its random numbers are the host
 * simulator's generator (host/sim/rng.h: xoshiro256**, polar Gaussians with lib's tg8a_log), linked
 * into every C suite; the suites that need plain random numbers call rng_seed/rng_next/rng_uniform
 * directly.
 *
 * The model integrates the rate into an angle and outputs, per sample, the change of
 * floor(angle / delta): the count stream of a gyro whose angle is quantized to delta (the rate
 * unit per count is delta / tau0). So the counts are exact integers and the quantization is part
 * of the model: it adds delta^2 / 12 to Q^2 (tsim_truth() reports the total).
 *   - quantization/white angle noise Q: a white angle error of standard deviation q_white is added
 *     to the angle before quantizing (sigma^2 = 3 Q^2 / tau^2 exactly for discrete data);
 *   - angle random walk N: white rate samples of standard deviation N / sqrt(tau0);
 *   - bias instability B: a sum of first-order Gauss-Markov processes with time constants
 *     gm_lo * rho^j up to gm_hi, each of variance B^2 ln(rho) / pi, whose summed spectrum is
 *     B^2 / (2 pi f) (the IEEE flicker spectrum) between 1/(2 pi gm_hi) and 1/(2 pi gm_lo). Slow
 *     processes are updated every 2^j samples (exactly, with a^(2^j)) and held in between, which
 *     keeps the cost at a few Gaussians per sample; the hold only changes the process at averaging
 *     times below 1/16 of its time constant, where it is far below the other terms;
 *   - rate random walk K: a random walk with increments of standard deviation K sqrt(tau0);
 *   - rate ramp R: R * t; a constant bias; and a temperature channel (optional) in counts.
 */
#ifndef TG8A_SIM_H
#define TG8A_SIM_H

#include <stdint.h>

#include "sim/rng.h"

/* Gauss-Markov processes at most (not the host simulator's SIM_MAX_GM: a model of its own). */
#define TSIM_MAX_GM 16

typedef struct {
    double tau0;    /* s */
    double delta;   /* angle quantum (units * s); rate scale per count = delta / tau0 */
    double q_white; /* white angle noise std, units * s */
    double N;       /* units * sqrt(s) */
    double B;       /* units */
    double gm_lo, gm_hi, rho; /* GM time constants (s) and their ratio (default 4) */
    double K;       /* units / sqrt(s) */
    double R;       /* units / s */
    double bias;    /* units */
} tsim_model_t;

typedef struct {
    tsim_model_t m;
    rng_t rng;
    double angle;      /* integrated rate, units * s */
    double prev_floor; /* floor((angle + e) / delta) of the previous sample */
    double rrw;        /* rate random walk state */
    uint64_t n;        /* samples produced */
    int n_gm;
    double gm_x[TSIM_MAX_GM], gm_a[TSIM_MAX_GM], gm_w[TSIM_MAX_GM];
    uint64_t gm_hold[TSIM_MAX_GM]; /* update period in samples (a power of two) */
} tsim_t;

/** Initialises the model and seeds its generator (rng_seed). */
void tsim_init(tsim_t *g, const tsim_model_t *m, uint64_t seed);
/** Next sample in counts. */
int32_t tsim_next(tsim_t *g);
/** Rate units per count. */
double tsim_scale(const tsim_t *g);
/** The true coefficients Q, N, B, K, R (Q including the quantization's delta / sqrt 12). */
void tsim_truth(const tsim_model_t *m, double truth[5]);

#endif
