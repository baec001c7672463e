/* Autocorrelation and Gauss-Markov fits; see acf.h. */
#include "stats/acf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/fft.h"
#include "base/progress.h"

#define ACF_CHUNK 65536u
#define ACF_SCAN 256
#define ACF_GRID 32
#define ACF_SWEEPS 40

size_t acf_default_lags(const eng_t *e)
{
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    uint64_t longest = 0;
    for (size_t i = 0; i < n_seg; i++) {
        longest = seg[i].len > longest ? seg[i].len : longest;
    }
    uint64_t k = longest / 4;
    if (k > ACF_LAGS_DEFAULT) {
        k = ACF_LAGS_DEFAULT;
    }
    return k < 2 ? 2 : (size_t)k;
}

size_t acf_thin(size_t K, size_t *out)
{
    size_t n = 0;
    for (size_t k = 1; k < K && k < 64; k++) {
        out[n++] = k;
    }
    for (size_t base = 64; base < K; base *= 2) {
        for (size_t i = 0; i < 32; i++) {
            size_t k = base + base * i / 32;
            if (k >= K) {
                break;
            }
            if (n == 0 || out[n - 1] != k) {
                out[n++] = k;
            }
        }
    }
    return n;
}

/* ---- R(k) over the spool ------------------------------------------------------------------- */

typedef struct {
    fft_plan_t plan;
    size_t nfft, B, K;
    double *buf; /* x[p .. p + nfft) minus the mean, zero beyond the segment */
    double *re, *im, *ar, *ai, *br, *bi;
    double *R;
} acfw_t;

static void acfw_free(acfw_t *w)
{
    fft_free(&w->plan);
    free(w->buf);
    free(w->re);
    free(w->im);
    free(w->ar);
    free(w->ai);
    free(w->br);
    free(w->bi);
}

/* The block at the start of buf (valid samples: na of a, nb of b). */
static void block(acfw_t *w, size_t na, size_t nb)
{
    const size_t n = w->nfft;
    for (size_t i = 0; i < n; i++) {
        w->re[i] = i < na ? w->buf[i] : 0.0;
        w->im[i] = i < nb ? w->buf[i] : 0.0;
    }
    fft_forward(&w->plan, w->re, w->im);
    fft_split_two_real(&w->plan, w->re, w->im, w->ar, w->ai, w->br, w->bi);
    /* C_k = conj(A_k) B_k, Hermitian: the inverse is real */
    for (size_t k = 0; k <= n / 2; k++) {
        double cr = w->ar[k] * w->br[k] + w->ai[k] * w->bi[k];
        double ci = w->ar[k] * w->bi[k] - w->ai[k] * w->br[k];
        w->re[k] = cr;
        w->im[k] = ci;
        if (k > 0 && k < n / 2) {
            w->re[n - k] = cr;
            w->im[n - k] = -ci;
        }
    }
    fft_inverse(&w->plan, w->re, w->im);
    for (size_t k = 0; k < w->K; k++) {
        w->R[k] += w->re[k] / (double)n;
    }
}

static int mean_of(eng_t *e, int32_t *chunk, double *mean, char *msg, size_t msglen)
{
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    s128_t sum = 0;
    uint64_t n_all = 0;
    for (size_t s = 0; s < n_seg; s++) {
        for (uint64_t off = 0; off < seg[s].len;) {
            size_t n = seg[s].len - off > ACF_CHUNK ? ACF_CHUNK : (size_t)(seg[s].len - off);
            if (eng_read(e, seg[s].start + off, chunk, n, msg, msglen) != 0) {
                return -1;
            }
            for (size_t i = 0; i < n; i++) {
                sum += chunk[i];
            }
            off += n;
        }
        n_all += seg[s].len;
    }
    *mean = n_all ? (double)((long double)(int64_t)(sum >> 32) * 0x1p32L +
                             (long double)(uint32_t)sum) /
                        (double)n_all
                  : 0.0;
    return 0;
}

int acf_compute(eng_t *e, size_t lags, acf_result_t *r, char *msg, size_t msglen)
{
    memset(r, 0, sizeof *r);
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    uint64_t longest = 0;
    for (size_t i = 0; i < n_seg; i++) {
        longest = seg[i].len > longest ? seg[i].len : longest;
    }
    if (lags < 2 || lags > ACF_LAGS_MAX || (uint64_t)lags >= longest) {
        snprintf(msg, msglen,
                 "--acf-lags must be from 2 to %u and below the longest run of valid samples "
                 "(%llu), not %zu",
                 ACF_LAGS_MAX, (unsigned long long)longest, lags);
        return -1;
    }
    acfw_t w;
    memset(&w, 0, sizeof w);
    size_t nfft = 2;
    while (nfft < 2 * lags) {
        nfft *= 2;
    }
    w.nfft = nfft;
    w.K = lags;
    w.B = nfft - lags;
    int32_t *chunk = malloc(ACF_CHUNK * sizeof *chunk);
    size_t h = nfft / 2 + 1;
    r->r = calloc(lags, sizeof *r->r);
    r->fit_k = malloc(lags * sizeof *r->fit_k);
    w.buf = malloc(nfft * sizeof *w.buf);
    w.re = malloc(nfft * sizeof *w.re);
    w.im = malloc(nfft * sizeof *w.im);
    w.ar = malloc(h * sizeof *w.ar);
    w.ai = malloc(h * sizeof *w.ai);
    w.br = malloc(h * sizeof *w.br);
    w.bi = malloc(h * sizeof *w.bi);
    int rc = -1;
    if (!chunk || !r->r || !r->fit_k || !w.buf || !w.re || !w.im || !w.ar || !w.ai || !w.br ||
        !w.bi || fft_init(&w.plan, nfft) != 0) {
        snprintf(msg, msglen, "out of memory (autocorrelation, %zu lags)", lags);
        goto out;
    }
    w.R = r->r;
    double mean;
    if (mean_of(e, chunk, &mean, msg, msglen) != 0) {
        goto out;
    }
    const double scale = e->scale;
    const uint64_t total = eng_n_samples(e);
    uint64_t done = 0;
    for (size_t s = 0; s < n_seg; s++) {
        const uint64_t L = seg[s].len;
        size_t fill = 0;   /* valid samples in buf */
        uint64_t off = 0;  /* next sample of the segment to read */
        for (;;) {
            /* fill the buffer up to nfft samples (or the segment's end) */
            while (fill < nfft && off < L) {
                size_t want = nfft - fill;
                if (want > ACF_CHUNK) {
                    want = ACF_CHUNK;
                }
                if ((uint64_t)want > L - off) {
                    want = (size_t)(L - off);
                }
                if (eng_read(e, seg[s].start + off, chunk, want, msg, msglen) != 0) {
                    goto out;
                }
                for (size_t i = 0; i < want; i++) {
                    w.buf[fill + i] = ((double)chunk[i] - mean) * scale;
                }
                fill += want;
                off += want;
                done += want;
                progress_report(&e->progress, "autocorrelation", done, total);
            }
            if (fill == 0) {
                break;
            }
            size_t na = fill < w.B ? fill : w.B;
            block(&w, na, fill);
            if (fill <= w.B) {
                break; /* the segment's last block */
            }
            memmove(w.buf, w.buf + w.B, (fill - w.B) * sizeof *w.buf);
            fill -= w.B;
        }
    }
    progress_end(&e->progress);
    for (size_t k = 0; k < lags; k++) {
        r->r[k] /= (double)total;
    }
    r->n_lags = lags;
    r->nfft = nfft;
    r->tau0 = e->tau0;
    r->mean = mean * scale;
    r->n_fit = acf_thin(lags, r->fit_k);
    {
        double *Rk = malloc((r->n_fit ? r->n_fit : 1) * sizeof *Rk);
        if (Rk == NULL) {
            snprintf(msg, msglen, "out of memory (autocorrelation fit)");
            goto out;
        }
        for (size_t i = 0; i < r->n_fit; i++) {
            Rk[i] = r->r[r->fit_k[i]];
        }
        acf_fit(Rk, r->fit_k, r->n_fit, e->tau0, lags, r);
        free(Rk);
    }
    rc = 0;
out:
    acfw_free(&w);
    free(chunk);
    if (rc != 0) {
        acf_free(r);
    }
    return rc;
}

void acf_free(acf_result_t *r)
{
    free(r->r);
    free(r->fit_k);
    r->r = NULL;
    r->fit_k = NULL;
}

/* ---- the fits ------------------------------------------------------------------------------ */

typedef struct {
    const double *R;
    const size_t *k;
    size_t n;
    double tau0;
} data_t;

/* One process: the residual sum of squares at T (sigma^2 solved), and sigma^2. */
static double rss1(const data_t *d, double T, double *s2)
{
    double se = 0, ee = 0, rr = 0;
    for (size_t i = 0; i < d->n; i++) {
        double ex = exp(-(double)d->k[i] * d->tau0 / T);
        se += d->R[i] * ex;
        ee += ex * ex;
        rr += d->R[i] * d->R[i];
    }
    if (!(se > 0.0) || !(ee > 0.0)) {
        *s2 = 0.0;
        return rr;
    }
    *s2 = se / ee;
    return rr - se * se / ee;
}

/* golden section for the minimum of f(log T) on [a, b] */
typedef double (*fun_t)(void *ctx, double lt);

static double golden(fun_t f, void *ctx, double a, double b)
{
    const double g = 0.6180339887498949;
    double c = b - g * (b - a), dd = a + g * (b - a);
    double fc = f(ctx, c), fd = f(ctx, dd);
    for (int it = 0; it < 80 && b - a > 1e-10; it++) {
        if (fc < fd) {
            b = dd;
            dd = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(ctx, c);
        } else {
            a = c;
            c = dd;
            fc = fd;
            dd = a + g * (b - a);
            fd = f(ctx, dd);
        }
    }
    return fc < fd ? c : dd;
}

static double f1(void *ctx, double lt)
{
    double s2;
    return rss1(ctx, exp(lt), &s2);
}

/* Three processes: NNLS over 3 basis vectors given their Gram matrix G and projections h;
 * returns the residual sum of squares (rr - 2 x.h + x.G.x) and fills x. */
static double nnls3(double G[3][3], const double h[3], double rr, double x[3])
{
    double best = INFINITY;
    double bx[3] = {0, 0, 0};
    for (unsigned mask = 1; mask < 8; mask++) {
        int idx[3], k = 0;
        for (int j = 0; j < 3; j++) {
            if (mask & (1u << j)) {
                idx[k++] = j;
            }
        }
        double v[3] = {0, 0, 0};
        int ok = 1;
        if (k == 1) {
            v[0] = h[idx[0]] / G[idx[0]][idx[0]];
        } else if (k == 2) {
            double a = G[idx[0]][idx[0]], b = G[idx[0]][idx[1]], c = G[idx[1]][idx[1]];
            double det = a * c - b * b;
            if (!(fabs(det) > 1e-12 * a * c)) {
                ok = 0;
            } else {
                v[0] = (c * h[idx[0]] - b * h[idx[1]]) / det;
                v[1] = (a * h[idx[1]] - b * h[idx[0]]) / det;
            }
        } else {
            /* Cramer's rule on the 3x3 system */
            double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
                         G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                         G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
            if (!(fabs(det) > 1e-12 * G[0][0] * G[1][1] * G[2][2])) {
                ok = 0;
            } else {
                for (int c2 = 0; c2 < 3; c2++) {
                    double M[3][3];
                    memcpy(M, G, sizeof M);
                    for (int r2 = 0; r2 < 3; r2++) {
                        M[r2][c2] = h[r2];
                    }
                    v[c2] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                             M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) /
                            det;
                }
            }
        }
        double xx[3] = {0, 0, 0};
        for (int a = 0; a < k && ok; a++) {
            if (!(v[a] > 0.0)) {
                ok = 0;
            }
            xx[idx[a]] = v[a];
        }
        if (!ok) {
            continue;
        }
        double rss = rr;
        for (int a = 0; a < 3; a++) {
            rss -= 2.0 * xx[a] * h[a];
            for (int b = 0; b < 3; b++) {
                rss += xx[a] * G[a][b] * xx[b];
            }
        }
        if (rss < best) {
            best = rss;
            memcpy(bx, xx, sizeof bx);
        }
    }
    memcpy(x, bx, sizeof bx);
    if (!isfinite(best)) {
        best = rr;
    }
    return best;
}

typedef struct {
    const data_t *d;
    double T[3];
    int which; /* the one being refined */
} ctx3_t;

static double rss3(const data_t *d, const double T[3], double x[3])
{
    double G[3][3] = {{0}}, h[3] = {0}, rr = 0;
    for (size_t i = 0; i < d->n; i++) {
        double e3[3];
        for (int a = 0; a < 3; a++) {
            e3[a] = exp(-(double)d->k[i] * d->tau0 / T[a]);
        }
        for (int a = 0; a < 3; a++) {
            h[a] += d->R[i] * e3[a];
            for (int b = 0; b < 3; b++) {
                G[a][b] += e3[a] * e3[b];
            }
        }
        rr += d->R[i] * d->R[i];
    }
    return nnls3(G, h, rr, x);
}

static double f3(void *ctx, double lt)
{
    ctx3_t *c = ctx;
    double T[3] = {c->T[0], c->T[1], c->T[2]}, x[3];
    T[c->which] = exp(lt);
    return rss3(c->d, T, x);
}

void acf_fit(const double *R, const size_t *k, size_t n, double tau0, size_t max_lag,
             acf_result_t *r)
{
    memset(&r->gm, 0, sizeof r->gm);
    memset(r->gm3, 0, sizeof r->gm3);
    r->gm_at_limit = 0;
    r->rms_gm = r->rms_gm3 = NAN;
    if (n < 3) {
        return;
    }
    data_t d = {R, k, n, tau0};
    const double lo = log(0.25 * tau0), hi = log(64.0 * (double)max_lag * tau0);
    /* one process: scan, then golden section around the best */
    int best = 0;
    double best_rss = INFINITY, s2;
    for (int i = 0; i < ACF_SCAN; i++) {
        double lt = lo + (hi - lo) * i / (ACF_SCAN - 1);
        double v = rss1(&d, exp(lt), &s2);
        if (v < best_rss) {
            best_rss = v;
            best = i;
        }
    }
    double step = (hi - lo) / (ACF_SCAN - 1);
    double a = lo + step * (best > 0 ? best - 1 : 0), b = lo + step * (best < ACF_SCAN - 1 ? best + 1 : best);
    double lt = golden(f1, &d, a, b);
    double rss = rss1(&d, exp(lt), &s2);
    r->gm.tc = exp(lt);
    r->gm.sigma = sqrt(s2);
    r->gm_at_limit = best == ACF_SCAN - 1;
    r->rms_gm = sqrt(fmax(rss, 0.0) / (double)n);
    /* three processes: every triple of a log grid */
    double Tg[ACF_GRID];
    double (*E)[ACF_GRID] = malloc(n * sizeof *E);
    if (E == NULL) {
        return;
    }
    double hg[ACF_GRID] = {0}, Gg[ACF_GRID][ACF_GRID], rr = 0;
    memset(Gg, 0, sizeof Gg);
    for (int g = 0; g < ACF_GRID; g++) {
        Tg[g] = exp(lo + (hi - lo) * g / (ACF_GRID - 1));
    }
    for (size_t i = 0; i < n; i++) {
        for (int g = 0; g < ACF_GRID; g++) {
            E[i][g] = exp(-(double)k[i] * tau0 / Tg[g]);
        }
        rr += R[i] * R[i];
    }
    for (size_t i = 0; i < n; i++) {
        for (int g = 0; g < ACF_GRID; g++) {
            hg[g] += R[i] * E[i][g];
            for (int q = g; q < ACF_GRID; q++) {
                Gg[g][q] += E[i][g] * E[i][q];
            }
        }
    }
    free(E);
    double bT[3] = {Tg[0], Tg[1], Tg[2]}, brss = INFINITY;
    for (int i = 0; i < ACF_GRID; i++) {
        for (int j = i + 1; j < ACF_GRID; j++) {
            for (int l = j + 1; l < ACF_GRID; l++) {
                int id[3] = {i, j, l};
                double G[3][3], h[3], x[3];
                for (int p = 0; p < 3; p++) {
                    h[p] = hg[id[p]];
                    for (int q = 0; q < 3; q++) {
                        int u = id[p] < id[q] ? id[p] : id[q], v = id[p] < id[q] ? id[q] : id[p];
                        G[p][q] = Gg[u][v];
                    }
                }
                double v = nnls3(G, h, rr, x);
                if (v < brss) {
                    brss = v;
                    bT[0] = Tg[i];
                    bT[1] = Tg[j];
                    bT[2] = Tg[l];
                }
            }
        }
    }
    /* local refinement: golden section on each log T in turn, within a grid step either side */
    ctx3_t c = {&d, {bT[0], bT[1], bT[2]}, 0};
    const double gstep = (hi - lo) / (ACF_GRID - 1);
    double prev_rss = INFINITY;
    for (int sweep = 0; sweep < ACF_SWEEPS; sweep++) {
        double moved = 0.0;
        for (int q = 0; q < 3; q++) {
            c.which = q;
            double l0 = log(c.T[q]);
            double aa = fmax(lo, l0 - gstep), bb = fmin(hi, l0 + gstep);
            double cand = golden(f3, &c, aa, bb);
            if (f3(&c, cand) <= f3(&c, l0)) {
                c.T[q] = exp(cand);
                moved = fmax(moved, fabs(cand - l0));
            }
        }
        double now = f3(&c, log(c.T[0]));
        if (moved < 1e-9 || !(now < prev_rss)) {
            break;
        }
        prev_rss = now;
    }
    double x[3];
    double v = rss3(&d, c.T, x);
    r->rms_gm3 = sqrt(fmax(v, 0.0) / (double)n); /* rr - 2 x.h + x.G.x may round below 0 */
    /* sort by T */
    int ord[3] = {0, 1, 2};
    for (int p = 0; p < 3; p++) {
        for (int q = p + 1; q < 3; q++) {
            if (c.T[ord[q]] < c.T[ord[p]]) {
                int t = ord[p];
                ord[p] = ord[q];
                ord[q] = t;
            }
        }
    }
    for (int p = 0; p < 3; p++) {
        r->gm3[p].tc = c.T[ord[p]];
        r->gm3[p].sigma = sqrt(x[ord[p]]);
    }
}
