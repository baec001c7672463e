/* Limits that fit the test time (`tg8a selftest --check-limits`, and a warning on every run):
 * from the noise model, the shortest measuring time at which each check can decide at its limit.
 *
 * The model unit: for the check of a term, that term at a margin (default 0.8) of its limit
 * (ARW N = margin * arw_max, bias instability B = margin * bias_instability_max); the other terms
 * at the simulator's defaults (docs/DESIGN.md section 4.9: N 0.2 deg/sqrt(h), B 2 deg/h, rate
 * random walk 1 deg/h/sqrt(h)), or at the margin of their own limit where that is lower. Its
 * expected Allan curve
 * sigma^2(tau) = N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 is laid on the octave grid the library
 * computes for a run of T seconds, with the library's own term counts and edf, and judged by the
 * library's own rules: the ARW check's upper 68 % end at the octave nearest 1 s, the bias
 * instability read-off (tg8a_noise_readoff: the flat region observed with value + uncertainty,
 * or else its bound), and for the bias the mean's standard error (the Allan deviation at
 * tau = T) twice over the margin left to the limit. A check "can decide" at T when that model
 * unit passes at T: a shorter run fails good units, because the guard band or the bound alone is
 * above the limit. Counting checks (temperature, invalid, saturation, frame errors) need no
 * particular length.
 *
 * Rates are taken in deg/s (the simulator's and the LMP layout's unit): the default K, N and B
 * above are converted to it.
 */
#ifndef HOST_SELFTEST_ST_FIT_H
#define HOST_SELFTEST_ST_FIT_H

#include <stddef.h>

#include "selftest/st_limits.h"

/** One key's verdict. */
typedef struct {
    int key;          /* lim_key_t of the limit (ARW, BIAS, BIAS_INSTABILITY) */
    int given;        /* the key is in the limits file */
    double limit;
    double t_min;     /* shortest measuring time that decides, s (INFINITY: none up to 1e6 s) */
    int fits;         /* duration_min_s >= t_min */
} stfit_key_t;

typedef struct {
    double duration;  /* duration_min_s of the file (0: none) */
    double margin;
    stfit_key_t k[3]; /* bias, arw, bias_instability */
} stfit_t;

/**
 * \brief Evaluates the limits at sample rate rate_hz with the model unit at margin (0 < margin
 *        < 1; 0: 0.8) of the limits. Returns the number of keys that do not fit (0: all fit).
 */
int stfit_check(const lim_t *lim, double rate_hz, double margin, stfit_t *out);

/** \brief The measuring time a key needs as text ("312 s", "more than 1e6 s"). */
void stfit_time_text(double t, char *buf, size_t len);

#endif
