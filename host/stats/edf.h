/* Equivalent degrees of freedom of the Allan-family estimators, for their chi-squared confidence
 * intervals (ci.h).
 *
 * adev, oadev, mdev, tdev, hdev, ohdev: Greenhall & Riley, "Uncertainty of stability variances
 * based on finite differences" (35th PTTI, 2003), for noise S_y(f) ~ f^alpha, alpha = 2 (white
 * PM) .. -4. With N phase points, difference order d (2 Allan, 3 Hadamard), filter factor F (m
 * unmodified, 1 modified) and stride factor S (m overlapped, 1 non-overlapped):
 *     L = m/F + m d,   M = 1 + floor(S (N - L) / m)   (= the number of terms),
 *     J = min(M, (d+1) S),
 *     BasicSum = sz(0)^2 + (1 - J/M) sz(J/S)^2 + 2 sum_{j=1}^{J-1} (1 - j/M) sz(j/S)^2,
 *     edf = sz(0)^2 M / BasicSum,
 *     sz(t) = sum_{k=-d}^{d} (-1)^k C(2d, d+k) sx(t+k),
 *     sx(t) = F^2 (2 sw(t) - sw(t - 1/F) - sw(t + 1/F)), or sw(t; alpha + 2) for F = infinity,
 *     sw(t; alpha): 2: -|t|; 1: t^2 ln|t|; 0: |t|^3; -1: t^4 ln|t|; -2: |t|^5; -3: t^6 ln|t|;
 *                   -4: |t|^7 (the log forms are 0 at t = 0).
 * An unmodified variance with m (d+1) > 100 (the paper's J_max) uses F = infinity in sx: that
 * is what Stable32 does (its PHASE.DAT oadev limits at m = 64, 128 agree only then). sw(t;
 * alpha + 2) is defined for alpha <= 0 only, so white and flicker PM keep F = m.
 *
 * The sum has J - 1 terms, up to 4m for the overlapped statistics. Up to EDF_JCAP terms it is
 * summed directly. Beyond, the summand (1 - j/M) sz(j/S)^2 is smooth except within one step of
 * the multiples of S (where sx has its kinks), so those windows (EDF_WINDOW points either side)
 * are summed directly, and every stretch between them by the Euler-Maclaurin formula: Gauss-
 * Legendre on panels graded geometrically away from the kinks, plus the end corrections. The
 * tests compare this with direct sums (ref/ci_ref.py, tests/vectors/ci/edf.vec): 1e-9 relative.
 *
 * totdev: NIST SP 1065 (section 5.2.11), edf = b T/tau - c with T/tau = L/m (L rate samples):
 * white FM (alpha 0) b = 1.50, c = 0; flicker FM (-1) 1.17, 0.22; random walk FM (-2) 0.93,
 * 0.36. The table has no PM rows; Stable32's totdev limits of the OCXO record at its alpha = 1
 * rows (edf 12345, 10965, 8160 at m = 1, 2, 8, within the 5 digits it prints) are those of SP
 * 1065's simple approximations for the overlapping Allan variance (section 5.3.2), so those are
 * used, N = L + 1: white PM (N+1)(N-2m) / (2(N-m)); flicker PM
 * exp(sqrt(ln((N-1)/(2m)) ln((2m+1)(N-1)/4))). alpha < -2 cannot occur for a second difference.
 *
 * Records with several segments: each segment's estimate has its own edf, and the pooled variance
 * (sum of squares over all terms / all terms) has edf = (sum n_i)^2 / sum(n_i^2 / edf_i), n_i the
 * segment's terms (independent segments).
 */
#ifndef HOST_STATS_EDF_H
#define HOST_STATS_EDF_H

#include <stddef.h>
#include <stdint.h>

#include "stats/engine.h"

/** Terms summed directly before the quadrature takes over. */
#define EDF_JCAP 16384u
/** Points summed directly either side of each kink (a multiple of S) above EDF_JCAP. */
#define EDF_WINDOW 64u

/**
 * \brief Greenhall & Riley's edf. d = 2 or 3; modified: F = 1 (else m, or infinity as above);
 *        overlapped: S = m (else 1); n_phase = N phase points. jcap = the direct-sum limit
 *        (EDF_JCAP; tests pass others). NaN if the parameters leave no term or are invalid.
 */
double edf_gr(int alpha, int d, uint64_t m, int modified, int overlapped, uint64_t n_phase,
              uint64_t jcap);

/** \brief The edf of statistic s at m, noise alpha, for one segment of L rate samples. */
double edf_stat(eng_stat_t s, int alpha, uint64_t m, uint64_t L);

/**
 * \brief The edf of statistic s at m over segments of the given lengths (rate samples): one
 *        segment's edf, or the pooled edf of several (see above). NaN when no segment has a term.
 */
double edf_segments(eng_stat_t s, int alpha, uint64_t m, const eng_seg_t *seg, size_t n_seg);

/** \brief The alpha range the statistic's edf accepts: [lo, 2]; lo = -2 (Allan), -4 (Hadamard). */
int edf_alpha_min(eng_stat_t s);

#endif
