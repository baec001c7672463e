/* Autocorrelation of the rate, streamed over the engine's spooled counts in constant memory,
 * and its first-order Gauss-Markov fits.
 *
 * R(k) = (1/N) sum_n (x_n - mean)(x_{n+k} - mean), k = 0 .. K-1, over the pairs inside each
 * segment (N = all rate samples, the mean over all of them): the biased estimator, what
 * numpy.correlate(x - mean, x - mean, 'full')[N-1:N-1+K] / N gives for one segment. Exact, not
 * windowed: every block of B = nfft/2 samples is correlated with itself and the K samples that
 * follow it by one FFT of nfft >= 2K points (the block and its continuation as the real and
 * imaginary parts, zero padded, so no product wraps around), cost O(log nfft) per sample.
 *
 * Fits, on the lags k >= 1 (lag 0 carries the white noise) of a log-thinned set (every lag
 * below 64, then 32 per octave: each octave weighs about the same), unweighted least squares:
 *  - one process, R(tau) = sigma^2 exp(-|tau|/T_c): for fixed T_c sigma^2 is linear; T_c from
 *    a scan of 256 log-spaced values in [tau0/4, 64 K tau0], refined by golden section;
 *  - three processes, R = sum_i sigma_i^2 exp(-|tau|/T_i): every triple of 32 log-spaced time
 *    constants in the same range with non-negative amplitudes (a 3-term NNLS, all 7 subsets),
 *    the best triple refined by golden-section sweeps over each log T_i in turn (at most 40,
 *    until none moves). Components fit
 *    to zero amplitude are reported as absent.
 * A T_c at the upper end of the range means the correlation outlasts the lags computed.
 */
#ifndef HOST_STATS_ACF_H
#define HOST_STATS_ACF_H

#include <stddef.h>
#include <stdint.h>

#include "stats/engine.h"

#define ACF_LAGS_DEFAULT 4096u
#define ACF_LAGS_MAX 1048576u

typedef struct {
    double sigma; /* rate units */
    double tc;    /* s */
} acf_gm_t;

typedef struct {
    size_t n_lags;      /* K */
    size_t nfft;
    double tau0;
    double mean;        /* rate units */
    double *r;          /* R(k), k = 0 .. K-1, rate units^2 */
    size_t n_fit;       /* the thinned lags */
    size_t *fit_k;
    acf_gm_t gm;        /* one process */
    int gm_at_limit;    /* T_c at the top of the search range */
    acf_gm_t gm3[3];    /* three processes, by increasing T (sigma 0: absent) */
    double rms_gm, rms_gm3; /* rms residuals of the fits, rate units^2 */
} acf_result_t;

/** \brief The default number of lags: ACF_LAGS_DEFAULT, or a quarter of the longest segment. */
size_t acf_default_lags(const eng_t *e);

/**
 * \brief Computes R(k) for k < lags (2 <= lags <= ACF_LAGS_MAX and below the longest segment)
 *        and the fits. Returns 0, or -1 with a message. acf_free releases r.
 */
int acf_compute(eng_t *e, size_t lags, acf_result_t *r, char *msg, size_t msglen);

void acf_free(acf_result_t *r);

/**
 * \brief The fits alone, on R at the lags k[0..n-1] (>= 1) with spacing tau0: fills gm, gm3,
 *        rms_* and gm_at_limit of r; max_lag sets the search range. For tests and acf_compute.
 */
void acf_fit(const double *R, const size_t *k, size_t n, double tau0, size_t max_lag,
             acf_result_t *r);

/** \brief The log-thinned lag set of 1 .. K-1 (every lag below 64, then 32 per octave). */
size_t acf_thin(size_t K, size_t *out);

#endif
