/* Equivalent degrees of freedom; see edf.h. */
#include "stats/edf.h"

#include <math.h>

/* The paper's J_max: unmodified variances with m (d + 1) above it use F = infinity. */
#define EDF_J_MAX 100u

typedef struct {
    int alpha, d;
    int f_inf;  /* sx uses sw(t; alpha + 2) */
    double F;   /* filter factor when finite */
    double S;   /* stride factor */
    double M;   /* terms */
    double c[7]; /* (-1)^k C(2d, d+k), k = -d..d */
} gr_t;

static double sw(double t, int alpha)
{
    t = fabs(t);
    double lg = t > 0.0 ? log(t) : 0.0;
    switch (alpha) {
    case 2:
        return -t;
    case 1:
        return t * t * lg;
    case 0:
        return t * t * t;
    case -1:
        return t * t * t * t * lg;
    case -2:
        return t * t * t * t * t;
    case -3:
        return t * t * t * t * t * t * lg;
    default: /* -4 */
        return t * t * t * t * t * t * t;
    }
}

/* F^2 (2 sw(t) - sw(t-h) - sw(t+h)), h = 1/F, loses F^2 eps to cancellation: 4e-8 at F = 2e4.
 * The two noises that keep a large finite F have exact forms: white PM (-|t|) is a tent,
 * 2 F^2 (h - |t|) inside |t| < h and 0 outside; flicker PM (t^2 ln|t|) is, for |t| > 4h, the
 * Taylor series -(2 ln|t| + 3) + sum_{k>=2} 4 r^(k-1) / ((2k)(2k-1)(2k-2)), r = (h/t)^2
 * (from f^(2k)(t) = -2 (2k-3)! / t^(2k-2) for k >= 2). */
static double sx(const gr_t *g, double t)
{
    if (g->f_inf) {
        return sw(t, g->alpha + 2);
    }
    double h = 1.0 / g->F, at = fabs(t);
    if (g->alpha == 2) {
        return at < h ? 2.0 * g->F * g->F * (h - at) : 0.0;
    }
    if (g->alpha == 1 && at > 4.0 * h) {
        double r = (h / t) * (h / t), rk = r, s = -(2.0 * log(at) + 3.0);
        for (int k = 2; k < 40; k++) {
            double add = 4.0 * rk / ((2.0 * k) * (2.0 * k - 1.0) * (2.0 * k - 2.0));
            s += add;
            if (add < 1e-17 * fabs(s)) {
                break;
            }
            rk *= r;
        }
        return s;
    }
    return g->F * g->F * (2.0 * sw(t, g->alpha) - sw(t - h, g->alpha) - sw(t + h, g->alpha));
}

static double sz(const gr_t *g, double t)
{
    double s = 0.0;
    for (int k = -g->d; k <= g->d; k++) {
        s += g->c[k + g->d] * sx(g, t + (double)k);
    }
    return s;
}

/* The summand of the basic sum at (real) index j. */
static double phi(const gr_t *g, double j)
{
    double z = sz(g, j / g->S);
    return (1.0 - j / g->M) * z * z;
}

/* sum_{j=a}^{b} phi(j), directly */
static double direct(const gr_t *g, uint64_t a, uint64_t b)
{
    double s = 0.0;
    for (uint64_t j = a; j <= b; j++) {
        s += phi(g, (double)j);
    }
    return s;
}

/* Gauss-Legendre, 8 points on [-1, 1] (nodes +-x_i, weights w_i). */
static const double gl_x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                               0.9602898564975363};
static const double gl_w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                               0.1012285362903763};

static double gauss(const gr_t *g, double x0, double x1)
{
    double c = 0.5 * (x0 + x1), h = 0.5 * (x1 - x0), s = 0.0;
    for (int i = 0; i < 4; i++) {
        s += gl_w[i] * (phi(g, c - h * gl_x[i]) + phi(g, c + h * gl_x[i]));
    }
    return h * s;
}

/* integral of phi over [a, b], on panels that grow geometrically away from both ends (the kinks
 * lie just beyond them): each panel at most 0.3 times its distance from the nearer end, plus a
 * floor of EDF_WINDOW / 2 */
static double integral(const gr_t *g, double a, double b)
{
    const double floor_w = 0.5 * EDF_WINDOW, ratio = 0.3, dist0 = EDF_WINDOW;
    double mid = 0.5 * (a + b), s = 0.0;
    for (double x = a; x < mid;) {
        double w = fmax(floor_w, ratio * (x - a + dist0));
        double nx = fmin(mid, x + w);
        s += gauss(g, x, nx);
        x = nx;
    }
    for (double x = b; x > mid;) {
        double w = fmax(floor_w, ratio * (b - x + dist0));
        double nx = fmax(mid, x - w);
        s += gauss(g, nx, x);
        x = nx;
    }
    return s;
}

/* sum_{j=a}^{b} phi(j) by Euler-Maclaurin: integral + (phi(a) + phi(b))/2 +
 * (phi'(b) - phi'(a))/12; the next term, -(phi'''(b) - phi'''(a))/720, is below 1e-8 of the
 * summand at EDF_WINDOW points from a kink. */
static double smooth_sum(const gr_t *g, uint64_t a, uint64_t b)
{
    if (b - a < 4u * EDF_WINDOW) {
        return direct(g, a, b);
    }
    double fa = (double)a, fb = (double)b;
    double da = 0.5 * (phi(g, fa + 1.0) - phi(g, fa - 1.0));
    double db = 0.5 * (phi(g, fb + 1.0) - phi(g, fb - 1.0));
    return integral(g, fa, fb) + 0.5 * (phi(g, fa) + phi(g, fb)) + (db - da) / 12.0;
}

/* sum_{j=1}^{J-1} phi(j): direct up to jcap terms, else windows around the multiples of S
 * summed directly and the stretches between them by smooth_sum. */
static double inner_sum(const gr_t *g, uint64_t J, uint64_t S, uint64_t jcap)
{
    if (J < 2) {
        return 0.0;
    }
    if (J - 1 <= jcap || S <= 4u * EDF_WINDOW) {
        return direct(g, 1, J - 1);
    }
    double s = 0.0;
    uint64_t pos = 1; /* next index not yet summed */
    for (uint64_t k = 0; pos <= J - 1; k++) {
        uint64_t kink = k * S;
        uint64_t lo = kink > EDF_WINDOW ? kink - EDF_WINDOW : 0;
        uint64_t hi = kink + EDF_WINDOW;
        if (lo > J - 1) {
            lo = J; /* past the end: the last stretch runs to J - 1 */
        }
        if (lo > pos) {
            s += smooth_sum(g, pos, lo - 1);
            pos = lo;
        }
        if (pos > J - 1) {
            break;
        }
        if (hi > J - 1) {
            hi = J - 1;
        }
        if (hi >= pos) {
            s += direct(g, pos, hi);
            pos = hi + 1;
        }
    }
    return s;
}

double edf_gr(int alpha, int d, uint64_t m, int modified, int overlapped, uint64_t n_phase,
              uint64_t jcap)
{
    if ((d != 2 && d != 3) || alpha > 2 || alpha < 2 - 2 * d || m == 0 || m > ((uint64_t)1 << 50)) {
        return NAN;
    }
    gr_t g;
    g.alpha = alpha;
    g.d = d;
    uint64_t Ff = modified ? 1 : m; /* F in L */
    uint64_t S = overlapped ? m : 1;
    uint64_t L = m / Ff + m * (uint64_t)d;
    if (n_phase < L) {
        return NAN;
    }
    uint64_t M = 1 + (S * (n_phase - L)) / m; /* S (N - L) / m: S is 1 or m, no overflow */
    uint64_t J = M < (uint64_t)(d + 1) * S ? M : (uint64_t)(d + 1) * S;
    g.f_inf = !modified && m * (uint64_t)(d + 1) > EDF_J_MAX && alpha <= 0;
    g.F = (double)Ff;
    g.S = (double)S;
    g.M = (double)M;
    /* (-1)^k C(2d, d+k) */
    static const double c2[5] = {1, -4, 6, -4, 1};
    static const double c3[7] = {-1, 6, -15, 20, -15, 6, -1};
    for (int i = 0; i <= 2 * d; i++) {
        g.c[i] = d == 2 ? c2[i] : c3[i];
    }
    double z0 = sz(&g, 0.0);
    double s0 = z0 * z0;
    double zJ = sz(&g, (double)J / g.S);
    double total = s0 + (1.0 - (double)J / g.M) * zJ * zJ + 2.0 * inner_sum(&g, J, S, jcap);
    if (!(total > 0.0) || !(s0 > 0.0)) {
        return NAN;
    }
    return s0 * g.M / total;
}

int edf_alpha_min(eng_stat_t s)
{
    return (s == ENG_HDEV || s == ENG_OHDEV) ? -4 : -2;
}

double edf_stat(eng_stat_t s, int alpha, uint64_t m, uint64_t L)
{
    const uint64_t N = L + 1;
    switch (s) {
    case ENG_ADEV:
        return edf_gr(alpha, 2, m, 0, 0, N, EDF_JCAP);
    case ENG_OADEV:
        return edf_gr(alpha, 2, m, 0, 1, N, EDF_JCAP);
    case ENG_MDEV:
    case ENG_TDEV:
        return edf_gr(alpha, 2, m, 1, 1, N, EDF_JCAP);
    case ENG_HDEV:
        return edf_gr(alpha, 3, m, 0, 0, N, EDF_JCAP);
    case ENG_OHDEV:
        return edf_gr(alpha, 3, m, 0, 1, N, EDF_JCAP);
    case ENG_TOTDEV: {
        if (m == 0 || L < 2 || L < 2 * m || alpha > 2 || alpha < -2) {
            return NAN;
        }
        const double n = (double)N, dm = (double)m;
        if (alpha == 2) {
            return (n + 1.0) * (n - 2.0 * dm) / (2.0 * (n - dm));
        }
        if (alpha == 1) {
            return exp(sqrt(log((n - 1.0) / (2.0 * dm)) * log((2.0 * dm + 1.0) * (n - 1.0) / 4.0)));
        }
        static const double b[3] = {1.50, 1.17, 0.93}, c[3] = {0.0, 0.22, 0.36};
        int i = -alpha; /* 0 white FM, 1 flicker FM, 2 random walk FM */
        return b[i] * (double)L / (double)m - c[i];
    }
    default:
        return NAN;
    }
}

double edf_segments(eng_stat_t s, int alpha, uint64_t m, const eng_seg_t *seg, size_t n_seg)
{
    double n_sum = 0.0, w_sum = 0.0, only = NAN;
    size_t used = 0;
    for (size_t i = 0; i < n_seg; i++) {
        uint64_t n = eng_seg_terms(s, m, seg[i].len);
        if (n == 0) {
            continue;
        }
        double e = edf_stat(s, alpha, m, seg[i].len);
        if (!(e > 0.0)) {
            return NAN;
        }
        double dn = (double)n;
        n_sum += dn;
        w_sum += dn * dn / e;
        only = e;
        used++;
    }
    if (used == 0) {
        return NAN;
    }
    return used == 1 ? only : n_sum * n_sum / w_sum;
}
