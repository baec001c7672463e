/* Power spectral density of the rate by Welch's method, streamed over the engine's spooled
 * counts in constant memory, and the IEEE 952 noise terms read from it.
 *
 * Welch: windows of nfft samples (a power of two) inside each segment, 50 % overlap, each one
 * mean-removed and multiplied by the periodic Hann window w_j = (1 - cos(2 pi j / nfft)) / 2;
 * the one-sided density P_k = c |X_k|^2 / (fs sum w^2), c = 2 except at k = 0 and nfft/2,
 * averaged over every window of every segment (what scipy.signal.welch computes with
 * window='hann', noverlap=nfft/2, detrend='constant', scaling='density'). Units: rate^2 / Hz.
 * Two windows share one complex FFT (real and imaginary parts).
 *
 * Display: log-binned, 10 bins per decade of the bin index: FFT bin k >= 1 goes to bin
 * floor(10 log10 k + 1e-9); a bin reports the geometric mean of its frequencies and the
 * arithmetic mean of its densities (empty bins are left out).
 *
 * IEEE Std 952-1997 Annex C gives the rate PSD of each noise term TWO-SIDED (its
 * sigma^2(tau) = 4 int_0^inf S(f) sin^4(pi f tau) / (pi f tau)^2 df: white rate N^2 gives
 * N^2 / tau), so the one-sided density measured here is twice it:
 *     S1(f) = 2 (2 pi f)^2 tau0 Q^2 + 2 N^2 + B^2 / (pi f) + 2 K^2 / (2 pi f)^2
 *             + 2 R^2 / (2 pi f)^3
 * (quantization, angle random walk, bias instability, rate random walk, rate ramp). The
 * coefficients are fitted to the log bins with f <= fs/4 (where the quantization form, a small
 * frequency approximation of 4 sin^2(pi f tau0) / tau0^2, is within 20 %) by non-negative least
 * squares (every subset of terms solved, the best feasible kept) on the residuals
 * (model - S) / sqrt(model S), iteratively reweighted: close to a fit of ln S, so each decade
 * weighs the same and an overshoot costs what an undershoot does; a term fitted to zero is not
 * observed.
 */
#ifndef HOST_STATS_PSD_H
#define HOST_STATS_PSD_H

#include <stddef.h>
#include <stdint.h>

#include "stats/engine.h"

#define PSD_NFFT_DEFAULT 16384u
#define PSD_NFFT_MIN 16u
#define PSD_NFFT_MAX 1048576u
#define PSD_BINS_PER_DECADE 10

/* The IEEE 952 terms, in this order. */
enum { PSD_Q = 0, PSD_N = 1, PSD_B = 2, PSD_K = 3, PSD_R = 4, PSD_NTERMS = 5 };

typedef struct {
    int observed[PSD_NTERMS];
    double value[PSD_NTERMS]; /* Q (unit s), N (unit sqrt(s)), B (unit), K (unit/sqrt(s)),
                               * R (unit/s); 0 when not observed */
    double coef[PSD_NTERMS];  /* the fitted one-sided coefficients of f^2, 1, 1/f, 1/f^2, 1/f^3 */
    double f_lo, f_hi;        /* the fitted band, Hz */
    size_t n_bins;            /* log bins fitted */
} psd_terms_t;

typedef struct {
    size_t nfft;
    double fs;            /* sampling rate, Hz */
    uint64_t n_windows;   /* windows averaged */
    double *psd;          /* nfft/2 + 1 one-sided densities, rate^2/Hz; f_k = k fs / nfft */
    size_t n_bins;        /* log bins */
    double *bin_f, *bin_v;
    psd_terms_t terms;
} psd_result_t;

/** \brief The default nfft: PSD_NFFT_DEFAULT, or the largest power of two <= L/8 of the longest
 *         segment when that is smaller (at least 15 half-overlapped windows), >= PSD_NFFT_MIN. */
size_t psd_default_nfft(const eng_t *e);

/**
 * \brief Welch's PSD of the engine's record (rate units = counts * scale). nfft must be a power
 *        of two in [PSD_NFFT_MIN, PSD_NFFT_MAX] no longer than the longest segment. Fills r
 *        (psd_free releases it). Returns 0, or -1 with a message.
 */
int psd_compute(eng_t *e, size_t nfft, psd_result_t *r, char *msg, size_t msglen);

void psd_free(psd_result_t *r);

/** \brief The log bins of densities psd[0..nfft/2] (k >= 1); returns the number of bins. */
size_t psd_log_bins(const double *psd, size_t nfft, double fs, double *bin_f, double *bin_v);

/** \brief The IEEE 952 fit to n (f, S) points (S > 0), see above. tau0 = 1/fs. */
void psd_fit_ieee952(const double *f, const double *S, size_t n, double tau0, double f_max,
                     psd_terms_t *t);

#endif
