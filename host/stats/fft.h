/* Radix-2 complex FFT in double precision (Debian's KISS FFT package is float-only): iterative,
 * in place on split real/imaginary arrays, decimation in time after a bit-reversal permutation,
 * with a twiddle table computed point by point (cos/sin of 2 pi k / n, no recurrence, so the
 * table is accurate to an ulp and the transform to ~log2(n) ulp).
 * Sign convention: forward X_k = sum_j x_j exp(-2 pi i j k / n); inverse without 1/n.
 */
#ifndef HOST_STATS_FFT_H
#define HOST_STATS_FFT_H

#include <stddef.h>

typedef struct {
    size_t n;
    unsigned log2n;
    double *cosv, *sinv; /* n/2 twiddles */
} fft_plan_t;

/** \brief Prepares a transform of size n (a power of two, 2 .. 2^26). Returns 0 or -1. */
int fft_init(fft_plan_t *p, size_t n);

/** \brief Frees the plan's tables. */
void fft_free(fft_plan_t *p);

/** \brief In-place forward transform of re[0..n-1] + i im[0..n-1]. */
void fft_forward(const fft_plan_t *p, double *re, double *im);

/** \brief In-place inverse transform (unnormalised: n times the inverse DFT). */
void fft_inverse(const fft_plan_t *p, double *re, double *im);

/**
 * \brief Two real sequences a, b of length n at the price of one complex transform: with
 *        z = a + i b transformed in re/im, A_k = (Z_k + conj Z_{n-k}) / 2 and
 *        B_k = (Z_k - conj Z_{n-k}) / 2i. Fills A and B for k = 0 .. n/2 (n/2 + 1 values each).
 */
void fft_split_two_real(const fft_plan_t *p, const double *re, const double *im, double *a_re,
                        double *a_im, double *b_re, double *b_im);

#endif
