/* Confidence intervals of every deviation `tg8a analyze` reports: the noise type at each m
 * (noiseid.h), the equivalent degrees of freedom for it (edf.h) and the chi-squared interval of
 * the deviation (chi2.h): lo = dev sqrt(edf / chi2_ppf((1 + P)/2, edf)),
 * hi = dev sqrt(edf / chi2_ppf((1 - P)/2, edf)).
 *
 * The default confidence is one standard deviation, P = erf(1/sqrt 2) = 0.6826894921. Stable32
 * labels its limits "Confidence Factor = 0.683"; with edf and alpha as Stable32 prints them, the
 * exact one-sigma value reproduces its PHASE.DAT limits to 4.2e-4 (worst of 46 rows), 0.683
 * to 5.6e-4 (ref/ci_ref.py --selftest), so the exact value is the default.
 */
#ifndef HOST_STATS_CI_H
#define HOST_STATS_CI_H

#include <stddef.h>

#include "stats/engine.h"

#define CI_ONE_SIGMA 0.68268949213708590

/**
 * \brief Fills alpha, alpha_method, edf, ci_lo and ci_hi of every row of r that has a value.
 *        phase: the record is angle (phase) data, which changes the noise identification.
 *        conf: the confidence level, 0 < conf < 1. Returns 0, or -1 with a message (a spool read
 *        error, no memory).
 */
int ci_fill(eng_t *e, int phase, eng_rows_t *r, double conf, char *msg, size_t msglen);

/** \brief The name of a nid_method_t for output ("lag1", "b1", "b1_rn", "none"). */
const char *ci_method_name(int method);

#endif
