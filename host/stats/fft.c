/* Radix-2 FFT; see fft.h. */
#include "stats/fft.h"

#include <math.h>
#include <stdlib.h>

int fft_init(fft_plan_t *p, size_t n)
{
    p->n = 0;
    p->cosv = p->sinv = NULL;
    if (n < 2 || (n & (n - 1)) != 0 || n > ((size_t)1 << 26)) {
        return -1;
    }
    unsigned lg = 0;
    while (((size_t)1 << lg) < n) {
        lg++;
    }
    p->cosv = malloc(n / 2 * sizeof *p->cosv);
    p->sinv = malloc(n / 2 * sizeof *p->sinv);
    if (p->cosv == NULL || p->sinv == NULL) {
        fft_free(p);
        return -1;
    }
    for (size_t k = 0; k < n / 2; k++) {
        double a = 2.0 * M_PI * (double)k / (double)n;
        p->cosv[k] = cos(a);
        p->sinv[k] = sin(a);
    }
    p->n = n;
    p->log2n = lg;
    return 0;
}

void fft_free(fft_plan_t *p)
{
    free(p->cosv);
    free(p->sinv);
    p->cosv = p->sinv = NULL;
    p->n = 0;
}

static void bit_reverse(size_t n, double *re, double *im)
{
    for (size_t i = 1, j = 0; i < n; i++) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) {
            j ^= bit;
        }
        j ^= bit;
        if (i < j) {
            double t = re[i];
            re[i] = re[j];
            re[j] = t;
            t = im[i];
            im[i] = im[j];
            im[j] = t;
        }
    }
}

/* sign = -1 forward, +1 inverse */
static void transform(const fft_plan_t *p, double *re, double *im, double sign)
{
    const size_t n = p->n;
    bit_reverse(n, re, im);
    for (size_t len = 2; len <= n; len <<= 1) {
        const size_t half = len >> 1, step = n / len;
        for (size_t s = 0; s < n; s += len) {
            for (size_t k = 0; k < half; k++) {
                double wr = p->cosv[k * step], wi = sign * p->sinv[k * step];
                size_t a = s + k, b = a + half;
                double tr = re[b] * wr - im[b] * wi;
                double ti = re[b] * wi + im[b] * wr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
    }
}

void fft_forward(const fft_plan_t *p, double *re, double *im)
{
    transform(p, re, im, -1.0);
}

void fft_inverse(const fft_plan_t *p, double *re, double *im)
{
    transform(p, re, im, 1.0);
}

void fft_split_two_real(const fft_plan_t *p, const double *re, const double *im, double *a_re,
                        double *a_im, double *b_re, double *b_im)
{
    const size_t n = p->n;
    for (size_t k = 0; k <= n / 2; k++) {
        size_t r = (n - k) & (n - 1); /* n - k, and 0 for k = 0 */
        double zr = re[k], zi = im[k], cr = re[r], ci = -im[r]; /* conj Z_{n-k} */
        a_re[k] = 0.5 * (zr + cr);
        a_im[k] = 0.5 * (zi + ci);
        /* (Z - conj Z') / 2i = (dr + i di) / 2i = (di - i dr) / 2 */
        double dr = zr - cr, di = zi - ci;
        b_re[k] = 0.5 * di;
        b_im[k] = -0.5 * dr;
    }
}
