/* Welch PSD and the IEEE 952 fit; see psd.h. */
#include "stats/psd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/fft.h"
#include "base/progress.h"

#define PSD_CHUNK 65536u

size_t psd_default_nfft(const eng_t *e)
{
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    uint64_t longest = 0;
    for (size_t i = 0; i < n_seg; i++) {
        if (seg[i].len > longest) {
            longest = seg[i].len;
        }
    }
    size_t nfft = PSD_NFFT_DEFAULT;
    while (nfft > PSD_NFFT_MIN && (uint64_t)nfft * 8u > longest) {
        nfft >>= 1;
    }
    return nfft;
}

typedef struct {
    fft_plan_t plan;
    size_t nfft;
    double *win;          /* Hann */
    double *buf;          /* the window being filled (raw rate values) */
    size_t fill;
    double *re, *im;      /* the pair of windows in flight */
    int pending;          /* a window waits in re for its partner */
    double *ar, *ai, *br, *bi;
    double *acc;          /* sum |X_k|^2 */
    uint64_t n_windows;
} welch_t;

/* Mean-removed, windowed copy of buf into dst. */
static void prepare(const welch_t *w, double *dst)
{
    double mean = 0.0;
    for (size_t i = 0; i < w->nfft; i++) {
        mean += w->buf[i];
    }
    mean /= (double)w->nfft;
    for (size_t i = 0; i < w->nfft; i++) {
        dst[i] = (w->buf[i] - mean) * w->win[i];
    }
}

static void flush_pair(welch_t *w, int two)
{
    const size_t n = w->nfft;
    if (!two) {
        memset(w->im, 0, n * sizeof *w->im);
    }
    fft_forward(&w->plan, w->re, w->im);
    fft_split_two_real(&w->plan, w->re, w->im, w->ar, w->ai, w->br, w->bi);
    for (size_t k = 0; k <= n / 2; k++) {
        w->acc[k] += w->ar[k] * w->ar[k] + w->ai[k] * w->ai[k];
        if (two) {
            w->acc[k] += w->br[k] * w->br[k] + w->bi[k] * w->bi[k];
        }
    }
    w->n_windows += two ? 2u : 1u;
    w->pending = 0;
}

static void window_done(welch_t *w)
{
    if (!w->pending) {
        prepare(w, w->re);
        w->pending = 1;
    } else {
        prepare(w, w->im);
        flush_pair(w, 1);
    }
    /* 50 % overlap: the second half becomes the first */
    size_t hop = w->nfft / 2;
    memmove(w->buf, w->buf + hop, hop * sizeof *w->buf);
    w->fill = hop;
}

static void welch_free(welch_t *w)
{
    fft_free(&w->plan);
    free(w->win);
    free(w->buf);
    free(w->re);
    free(w->im);
    free(w->ar);
    free(w->ai);
    free(w->br);
    free(w->bi);
    free(w->acc);
}

static int welch_init(welch_t *w, size_t nfft)
{
    memset(w, 0, sizeof *w);
    w->nfft = nfft;
    if (fft_init(&w->plan, nfft) != 0) {
        return -1;
    }
    size_t h = nfft / 2 + 1;
    w->win = malloc(nfft * sizeof *w->win);
    w->buf = malloc(nfft * sizeof *w->buf);
    w->re = malloc(nfft * sizeof *w->re);
    w->im = malloc(nfft * sizeof *w->im);
    w->ar = malloc(h * sizeof *w->ar);
    w->ai = malloc(h * sizeof *w->ai);
    w->br = malloc(h * sizeof *w->br);
    w->bi = malloc(h * sizeof *w->bi);
    w->acc = calloc(h, sizeof *w->acc);
    if (!w->win || !w->buf || !w->re || !w->im || !w->ar || !w->ai || !w->br || !w->bi ||
        !w->acc) {
        welch_free(w);
        return -1;
    }
    for (size_t i = 0; i < nfft; i++) {
        w->win[i] = 0.5 - 0.5 * cos(2.0 * M_PI * (double)i / (double)nfft);
    }
    return 0;
}

int psd_compute(eng_t *e, size_t nfft, psd_result_t *r, char *msg, size_t msglen)
{
    memset(r, 0, sizeof *r);
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    uint64_t longest = 0;
    for (size_t i = 0; i < n_seg; i++) {
        longest = seg[i].len > longest ? seg[i].len : longest;
    }
    if (nfft < PSD_NFFT_MIN || nfft > PSD_NFFT_MAX || (nfft & (nfft - 1)) != 0) {
        snprintf(msg, msglen, "--psd-nfft must be a power of two from %u to %u, not %zu",
                 PSD_NFFT_MIN, PSD_NFFT_MAX, nfft);
        return -1;
    }
    if ((uint64_t)nfft > longest) {
        snprintf(msg, msglen,
                 "a PSD of nfft %zu needs %zu valid samples in a row; the longest run has %llu "
                 "(--psd-nfft sets nfft)",
                 nfft, nfft, (unsigned long long)longest);
        return -1;
    }
    welch_t w;
    int32_t *chunk = malloc(PSD_CHUNK * sizeof *chunk);
    if (chunk == NULL || welch_init(&w, nfft) != 0) {
        free(chunk);
        snprintf(msg, msglen, "out of memory (PSD, nfft %zu)", nfft);
        return -1;
    }
    const double scale = e->scale;
    const uint64_t total = eng_n_samples(e);
    uint64_t done = 0;
    int rc = -1;
    for (size_t s = 0; s < n_seg; s++) {
        w.fill = 0;
        for (uint64_t off = 0; off < seg[s].len;) {
            size_t n = seg[s].len - off > PSD_CHUNK ? PSD_CHUNK : (size_t)(seg[s].len - off);
            if (eng_read(e, seg[s].start + off, chunk, n, msg, msglen) != 0) {
                goto out;
            }
            for (size_t i = 0; i < n; i++) {
                w.buf[w.fill++] = (double)chunk[i] * scale;
                if (w.fill == nfft) {
                    window_done(&w);
                }
            }
            off += n;
            done += n;
            progress_report(&e->progress, "PSD", done, total);
        }
    }
    if (w.pending) {
        flush_pair(&w, 0);
    }
    progress_end(&e->progress);
    r->nfft = nfft;
    r->fs = 1.0 / e->tau0;
    r->n_windows = w.n_windows;
    r->psd = malloc((nfft / 2 + 1) * sizeof *r->psd);
    r->bin_f = malloc((nfft / 2 + 1) * sizeof *r->bin_f);
    r->bin_v = malloc((nfft / 2 + 1) * sizeof *r->bin_v);
    if (r->psd == NULL || r->bin_f == NULL || r->bin_v == NULL) {
        snprintf(msg, msglen, "out of memory (PSD)");
        psd_free(r);
        goto out;
    }
    double s2 = 0.0;
    for (size_t i = 0; i < nfft; i++) {
        s2 += w.win[i] * w.win[i];
    }
    for (size_t k = 0; k <= nfft / 2; k++) {
        double c = (k == 0 || k == nfft / 2) ? 1.0 : 2.0;
        r->psd[k] = c * w.acc[k] / (r->fs * s2 * (double)w.n_windows);
    }
    r->n_bins = psd_log_bins(r->psd, nfft, r->fs, r->bin_f, r->bin_v);
    psd_fit_ieee952(r->bin_f, r->bin_v, r->n_bins, e->tau0, 0.25 * r->fs, &r->terms);
    rc = 0;
out:
    welch_free(&w);
    free(chunk);
    return rc;
}

void psd_free(psd_result_t *r)
{
    free(r->psd);
    free(r->bin_f);
    free(r->bin_v);
    r->psd = r->bin_f = r->bin_v = NULL;
    r->n_bins = 0;
}

size_t psd_log_bins(const double *psd, size_t nfft, double fs, double *bin_f, double *bin_v)
{
    size_t n = 0;
    long cur = -1;
    double lnf = 0.0, sum = 0.0;
    size_t cnt = 0;
    for (size_t k = 1; k <= nfft / 2; k++) {
        long b = (long)floor(PSD_BINS_PER_DECADE * log10((double)k) + 1e-9);
        if (b != cur && cnt > 0) {
            bin_f[n] = exp(lnf / (double)cnt);
            bin_v[n] = sum / (double)cnt;
            n++;
            lnf = sum = 0.0;
            cnt = 0;
        }
        cur = b;
        lnf += log((double)k * fs / (double)nfft);
        sum += psd[k];
        cnt++;
    }
    if (cnt > 0) {
        bin_f[n] = exp(lnf / (double)cnt);
        bin_v[n] = sum / (double)cnt;
        n++;
    }
    return n;
}

/* ---- the IEEE 952 fit ---------------------------------------------------------------------- */

static const double psd_pow[PSD_NTERMS] = {2.0, 0.0, -1.0, -2.0, -3.0};

/* Solves the least squares problem of the columns in mask with residuals (model - S) / ref;
 * returns the residual sum of squares, or -1 if singular or a coefficient is not positive. */
static double solve_subset(const double *f, const double *S, const double *ref, size_t n,
                           unsigned mask, double x[PSD_NTERMS])
{
    int idx[PSD_NTERMS], k = 0;
    for (int j = 0; j < PSD_NTERMS; j++) {
        if (mask & (1u << j)) {
            idx[k++] = j;
        }
    }
    /* column norms, for conditioning: the columns span many decades */
    double nrm[PSD_NTERMS] = {0};
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < k; a++) {
            double c = pow(f[i], psd_pow[idx[a]]) / ref[i];
            nrm[a] += c * c;
        }
    }
    double G[PSD_NTERMS][PSD_NTERMS + 1];
    memset(G, 0, sizeof G);
    for (size_t i = 0; i < n; i++) {
        double c[PSD_NTERMS];
        for (int a = 0; a < k; a++) {
            c[a] = pow(f[i], psd_pow[idx[a]]) / ref[i] / sqrt(nrm[a]);
        }
        for (int a = 0; a < k; a++) {
            for (int b = 0; b < k; b++) {
                G[a][b] += c[a] * c[b];
            }
            G[a][k] += c[a] * S[i] / ref[i];
        }
    }
    /* Gaussian elimination with partial pivoting */
    for (int col = 0; col < k; col++) {
        int piv = col;
        for (int r = col + 1; r < k; r++) {
            if (fabs(G[r][col]) > fabs(G[piv][col])) {
                piv = r;
            }
        }
        if (!(fabs(G[piv][col]) > 1e-14)) {
            return -1.0;
        }
        for (int c2 = 0; c2 <= k; c2++) {
            double t = G[col][c2];
            G[col][c2] = G[piv][c2];
            G[piv][c2] = t;
        }
        for (int r = 0; r < k; r++) {
            if (r != col) {
                double q = G[r][col] / G[col][col];
                for (int c2 = col; c2 <= k; c2++) {
                    G[r][c2] -= q * G[col][c2];
                }
            }
        }
    }
    for (int j = 0; j < PSD_NTERMS; j++) {
        x[j] = 0.0;
    }
    for (int a = 0; a < k; a++) {
        double v = G[a][k] / G[a][a] / sqrt(nrm[a]);
        if (!(v > 0.0)) {
            return -1.0;
        }
        x[idx[a]] = v;
    }
    double rss = 0.0;
    for (size_t i = 0; i < n; i++) {
        double model = 0.0;
        for (int j = 0; j < PSD_NTERMS; j++) {
            model += x[j] * pow(f[i], psd_pow[j]);
        }
        double d = (model - S[i]) / ref[i];
        rss += d * d;
    }
    return rss;
}

void psd_fit_ieee952(const double *f, const double *S, size_t n, double tau0, double f_max,
                     psd_terms_t *t)
{
    memset(t, 0, sizeof *t);
    size_t m = 0;
    while (m < n && f[m] <= f_max) {
        m++;
    }
    t->n_bins = m;
    if (m < 2) {
        return;
    }
    t->f_lo = f[0];
    t->f_hi = f[m - 1];
    double *ref = malloc(m * sizeof *ref);
    if (ref == NULL) {
        return;
    }
    for (size_t i = 0; i < m; i++) {
        ref[i] = S[i];
    }
    /* iteratively reweighted: residuals relative to sqrt(model S), a symmetric stand-in for
     * ln(model / S) (plain (model - S) / S would rather undershoot than overshoot) */
    double bx[PSD_NTERMS] = {0};
    for (int iter = 0; iter < 30; iter++) {
        double best = -1.0, x[PSD_NTERMS], nx[PSD_NTERMS] = {0};
        for (unsigned mask = 1; mask < (1u << PSD_NTERMS); mask++) {
            size_t k = 0;
            for (unsigned j = 0; j < PSD_NTERMS; j++) {
                k += (mask >> j) & 1u;
            }
            if (k > m) {
                continue;
            }
            double rss = solve_subset(f, S, ref, m, mask, x);
            if (rss >= 0.0 && (best < 0.0 || rss < best)) {
                best = rss;
                memcpy(nx, x, sizeof nx);
            }
        }
        double change = 0.0;
        for (int j = 0; j < PSD_NTERMS; j++) {
            double d = fabs(nx[j] - bx[j]);
            change = fmax(change, nx[j] > 0.0 ? d / nx[j] : d > 0.0);
        }
        memcpy(bx, nx, sizeof bx);
        for (size_t i = 0; i < m; i++) {
            double model = 0.0;
            for (int j = 0; j < PSD_NTERMS; j++) {
                model += bx[j] * pow(f[i], psd_pow[j]);
            }
            ref[i] = model > 0.0 ? sqrt(model * S[i]) : S[i];
        }
        if (change < 1e-9) {
            break;
        }
    }
    free(ref);
    const double tp = 2.0 * M_PI;
    for (int j = 0; j < PSD_NTERMS; j++) {
        t->coef[j] = bx[j];
        t->observed[j] = bx[j] > 0.0;
    }
    /* the one-sided coefficients back to the IEEE 952 terms */
    t->value[PSD_Q] = sqrt(bx[PSD_Q] / (2.0 * tp * tp * tau0));
    t->value[PSD_N] = sqrt(bx[PSD_N] / 2.0);
    t->value[PSD_B] = sqrt(M_PI * bx[PSD_B]);
    t->value[PSD_K] = tp * sqrt(bx[PSD_K] / 2.0);
    t->value[PSD_R] = sqrt(bx[PSD_R] * tp * tp * tp / 2.0);
}
