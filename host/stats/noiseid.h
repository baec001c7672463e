/* Power-law noise identification at each averaging factor m, for the confidence intervals: which
 * alpha (S_y(f) ~ f^alpha; 2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM, -2 random walk
 * FM, -3, -4) dominates at m. The rules are Stable32's:
 *
 *  - at least 30 points in the series at m: the lag-1 autocorrelation method of Riley &
 *    Greenhall (EFTF 2004). The series is the rate averaged over blocks of m samples (rate
 *    input), or the phase decimated by m (angle input); it is detrended (least squares line for
 *    rate, parabola for phase), then: r1 = lag-1 autocorrelation, delta = r1 / (1 + r1); while
 *    delta >= 0.25 and d < dmax (2 Allan family, 3 Hadamard) take the next difference; then
 *    p = -2 (delta + d) and alpha = round(p) (+2 for phase).
 *  - fewer points: the B1 bias ratio (Barnes; Howe, Beard, Greenhall & Riley, PTTI 2000): the
 *    standard variance of the m-averages over their non-overlapped Allan variance, compared with
 *    its expectation B1(N, mu) for each mu (sigma^2 ~ tau^mu) at the geometric means between
 *    neighbours (arithmetic between mu 2 and 1); mu 2, 1, 0, -1 -> alpha -3, -2, -1, 0. mu = -2
 *    (PM: B1 cannot tell white from flicker PM, nor a noisy white FM estimate) is decided by
 *    R(n) = MVAR / AVAR against its expectations 1/m (white PM), 3.37 / (1.04 + 3 ln(pi m))
 *    (flicker PM, bandwidth 1/(2 tau0)) and 1/2 (white FM), boundaries at the geometric means.
 *    N, as far as Stable32's tables show: the statistic's number of terms for the non-overlapped
 *    adev and hdev, the number of rate samples for the overlapped statistics. With these rules
 *    21 of the 23 short-series Alpha entries of the OCXO and pink tables and PHASE.DAT's all
 *    come out as Stable32 prints them (the two others: adev and hdev of the OCXO at m = 2048,
 *    B1 2.27 over 8 and 7 terms, flicker FM here, random walk FM in Stable32).
 * B1's standard variance is that of the plain averages (as in Stable32, which expects drift
 * removed beforehand): a drift raises it and pushes the short-series alpha negative, while the
 * lag-1 method detrends and is immune to a rate offset and ramp (or a phase parabola).
 * alpha is then clamped to what the statistic's edf admits: [-2, 2], Hadamard [-4, 2].
 *
 * Streaming: the series at every m = b 2^k sharing an odd base b come from one block cascade
 * over the record's counts, so memory is constant whatever the record's length. Rate records:
 * ONE sequential read per segment, gathering exact integer sums at each level (sum v, sum j v,
 * the sums of squares of v and of its differences of order 1..4; v the block sums less an
 * offset), from which the least-squares line, the residuals' sums and every lag-1 sum follow
 * exactly in big integers, one division each at the end (noiseid.c, "rate records"). The
 * B1 sums are the same integers. Angle records (and rate records with m >= 2^32): two reads
 * per segment (pass A: the trend fit and the B1 sums; pass B: the residuals and the lag-1
 * sums of their differences of order 0..3, in double). With two engine threads the lowest
 * wanted level and the others are summed on two threads, the same values. Segments (gaps,
 * invalid samples) are detrended separately; no difference or lag spans two of them, and the
 * sums are pooled.
 */
#ifndef HOST_STATS_NOISEID_H
#define HOST_STATS_NOISEID_H

#include <stddef.h>
#include <stdint.h>

#include "stats/engine.h"

/** Below this many points the lag-1 method gives way to B1 (Stable32's rule). */
#define NID_MIN_POINTS 30u

typedef enum {
    NID_NONE = 0,    /* not identified (white FM assumed) */
    NID_LAG1 = 1,    /* lag-1 autocorrelation */
    NID_B1 = 2,      /* B1 ratio */
    NID_B1_RN = 3    /* B1 ratio, white/flicker PM split by R(n) */
} nid_method_t;

/** The sums of one series, reduced. */
typedef struct {
    uint64_t m;
    uint64_t n_points; /* points of the series over all segments */
    double r1[4];      /* lag-1 autocorrelation of the d-th difference of the detrended series
                        * (NaN when undefined) */
    double b1;         /* standard variance of the m-averages / their Allan variance: only for
                        * series of fewer than NID_MIN_POINTS points (else NaN) */
    double avar;       /* that Allan variance of the m-averages, in (rate units)^2 (or NaN) */
    double mvar;       /* the modified Allan variance at m, for R(n): set by the caller (NaN) */
} nid_series_t;

/**
 * \brief Computes the series sums at each m of ms (n_m values, any order, duplicates allowed)
 *        from the engine's spooled counts. phase: the input is angle (phase) data. dmax: the
 *        highest difference order any statistic needs (2 Allan family, 3 Hadamard; r1[d] for
 *        d > dmax is NaN). out[i] is for ms[i]. Progress goes to the engine's progress_t
 *        (counts read so far of the total). Returns 0, or -1 with a message
 *        (spool read error, no memory).
 */
int nid_run(eng_t *e, int phase, int dmax, const uint64_t *ms, size_t n_m, nid_series_t *out,
            char *msg, size_t msglen);

/** \brief 1 if the series at m takes the B1 rule (fewer than NID_MIN_POINTS points). */
int nid_uses_b1(const nid_series_t *ser);

/** \brief 1 if nid_alpha will need ser->mvar (the B1 rule says PM: R(n) decides). */
int nid_needs_mvar(const nid_series_t *ser, eng_stat_t s, uint64_t n_terms, uint64_t n_samples);

/**
 * \brief alpha of statistic s from the series at its m (ser->mvar set when nid_uses_b1):
 *        n_terms is the statistic's number of terms there, n_samples the record's rate samples
 *        (B1's N, see above). *method says how (NID_NONE: white FM, 0, as a default).
 */
int nid_alpha(const nid_series_t *ser, eng_stat_t s, uint64_t n_terms, uint64_t n_samples,
              int phase, nid_method_t *method);

/** \brief R(n)'s decision for mu = -2 at m: 2 (white PM), 1 (flicker PM) or 0 (white FM). */
int nid_rn_alpha(double rn, double m);

/** \brief The lag-1 rule alone: alpha from r1[0..dmax] (NaN entries stop it: returns 99). */
int nid_lag1_alpha(const double r1[4], int dmax, int phase, double *p_out);

/** \brief The B1 rule alone: mu for a B1 ratio b1 over N terms. */
int nid_b1_mu(double b1, double N);

/** \brief The expected B1 ratio for N samples and tau exponent mu (Howe et al. 2000). */
double nid_b1_theory(double N, int mu);

#endif
