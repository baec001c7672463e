/* Bias, temperature and noise statistics of `tg8a analyze`, all from the library's own code on
 * the counts the analysis's second pass quantized (analysis.h):
 *
 *   bias, temperature   tg8a_runstats (exact integer sums; offset and scale in its config, so a
 *                       record quantized around its first value still reads its absolute bias);
 *   noise terms         tg8a_noise from the P-phase octave Allan curve of the same tg8a_oct_t
 *                       cascade (tg8a_noise_points_from_oct), so the host reports exactly what the
 *                       sensor computes from the same samples. Both methods: the weighted NNLS fit
 *                       (the JSON contract's `noise`) and the IEEE 952 read-off (`noise_readoff`).
 *
 * Units: a term is in the record's rate unit u combined with seconds (Q u*s, N u*sqrt(s), B u,
 * K u/sqrt(s), R u/s). The interval [lo, hi] is value -+ 2 standard uncertainties (about 95 %;
 * lo clipped at 0). When u is an angular rate the table adds the conventional units (deg/sqrt(h),
 * deg/h, deg/h/sqrt(h)).
 */
#ifndef HOST_ANALYZE_ANSTATS_H
#define HOST_ANALYZE_ANSTATS_H

#include "analyze/analysis.h"

/** Coverage factor of the reported noise intervals. */
#define AN_NOISE_K 2.0

/** JSON key of each term, in tg8a_noise_term_t order. */
extern const char *const an_noise_key[TG8A_NOISE_TERMS];

/** \brief Computes both noise methods from the analysis's octave cascade into d->noise. */
void an_noise(an_data_t *d);

/** \brief The interval of an observed term: value -+ AN_NOISE_K unc, lo at least 0. */
void an_term_interval(const tg8a_noise_est_t *e, double *lo, double *hi);

#endif
