/* Noise identification; see noiseid.h. */
#include "stats/noiseid.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NID_LEVELS 64
#define NID_CHUNK 65536u

/* Running sums of one difference order: values w, and lag-1 pairs (w_prev, w) in a segment.
 * Double suffices here: the w are detrended residuals (and their differences), centred on 0,
 * and the autocorrelation only has to decide a rounding of p. The trend fit itself (pass A)
 * and the residual are in long double: phase points can be ~2^62 with a trend. */
typedef struct {
    uint64_t n, np;
    double s, ss; /* sum w, sum w^2 */
    double sp;    /* sum w_prev w over pairs */
    double spp;   /* sum (w_prev + w) over pairs */
} lag_acc_t;

/* A signed integer of up to NID_BIG 64-bit limbs (magnitude and sign), for the exact sums of
 * rate records and what is formed from them (see "rate records" below). */
#define NID_BIG 12 /* limbs of 64 bits: the largest value formed, below 2^600 (seg_end_rate) */

typedef struct {
    int neg;
    int ovf; /* a result did not fit: the value is unknown (NaN) */
    unsigned len; /* limbs in use, d[len - 1] != 0 (0 for zero) */
    uint64_t d[NID_BIG];
} big_t;

/* The pooled sums of one difference order of a rate record (as lag_acc_t; each segment's part
 * computed exactly and rounded once). */
typedef struct {
    uint64_t n, np;
    long double s, ss, sp, spp;
} rate_acc_t;

/* One level (m = base 2^k) of the cascade. */
typedef struct {
    int wanted;
    int b1;            /* fewer than NID_MIN_POINTS points in all: collect B1's sums */
    uint64_t m;
    /* the cascade */
    int have_half;
    s128_t half;       /* the first of two blocks of this level waiting for its pair */
    /* the current segment */
    uint64_t n_seg;    /* points of this level in the segment */
    uint64_t j;        /* next point index */
    long double z0;    /* value of the segment's first point (subtracted: offsets cancel) */
    long double a0, a1, a2; /* pass A: sum z' P_k(t') */
    long double c0, c1, c2; /* the fit, for pass B */
    /* rate data: the same in integers (pass A exact and fast) and doubles (pass B) */
    s128_t iz0, ia0, ia1;   /* first block sum; sum z'; sum z' (2j - n + 1) = 2 sum z' t' */
    double dc0, dc1;
    long double prev_z;            /* pass A, phase: the previous phase point */
    long double prev_y; int have_y; /* pass A: the previous block sum (B1's Allan sums) */
    double hist[4]; int n_hist;    /* pass B: last value of each difference order */
    /* pooled over segments */
    int have_ref;
    long double y_ref;
    uint64_t ny, npair;
    double sy, syy, sdd;           /* B1: of y - y_ref, and of successive differences */
    lag_acc_t acc[4];
    /* rate records (one pass): the segment's first point, v_0 .. v_3, v_{j-1} .. v_{j-4} */
    int64_t ref;
    s128_t vf[4], vh[4];
    big_t mS, mT, mQ0, mXX[4];         /* the segment's exact sums */
    big_t zs, zss, dd;                 /* B1: sum z, sum z^2, sum (Dz)^2, pooled */
    rate_acc_t racc[4];
} level_t;

typedef struct {
    int phase;
    int orders; /* difference orders accumulated: dmax + 1 (3 or 4) */
    int pass; /* 0 = A, 1 = B */
    uint64_t base;
    int top; /* highest level used */
    int k32; /* rate records: the highest level whose m max|count| < 2^23 (-1: none) */
    uint64_t maxabs; /* max |count| */
    level_t lv[NID_LEVELS];
    /* level-0 block in progress */
    uint64_t cnt;
    s128_t sum;
    s128_t x; /* phase (running sum of counts) since the segment start */
} cascade_t;

/* s128 -> long double through int64 where it fits: libgcc's direct conversion adds the two
 * 64-bit halves, which is exact with x87's 64-bit mantissa but not under valgrind (53 bits),
 * where a small negative value came out as 0. */
static long double ld_of(s128_t v)
{
    if (v >= INT64_MIN && v <= INT64_MAX) {
        return (long double)(int64_t)v;
    }
    u128_t mag = v < 0 ? -(u128_t)v : (u128_t)v;
    long double r = (long double)(uint64_t)(mag >> 64) * 0x1p64L + (long double)(uint64_t)mag;
    return v < 0 ? -r : r;
}

/* P_1 = t', P_2 = t'^2 - (n^2 - 1)/12 with t' = j - (n - 1)/2: orthogonal over j = 0..n-1 */
static inline void basis(const level_t *l, long double *p1, long double *p2)
{
    double n = (double)l->n_seg;
    double t = (double)l->j - 0.5 * (n - 1.0);
    *p1 = t;
    *p2 = (long double)(t * t) - (long double)(n * n - 1.0) / 12.0L;
}

static inline void lag_add(lag_acc_t *a, double w, int have_prev, double prev)
{
    a->n++;
    a->s += w;
    a->ss += w * w;
    if (have_prev) {
        a->np++;
        a->sp += prev * w;
        a->spp += prev + w;
    }
}

static inline void b1_add(level_t *l, long double y);

/* Pass A at one point: the fit sums, and B1's sums of the frequency block sums y (rate: z
 * itself; phase: the differences of successive points). */
static inline void point_a(const cascade_t *c, level_t *l, long double zp, long double z)
{
    long double p1, p2;
    basis(l, &p1, &p2);
    l->a0 += zp;
    l->a1 += zp * p1;
    l->a2 += zp * p2;
    long double y = z;
    if (c->phase) {
        y = z - l->prev_z;
        l->prev_z = z;
        if (l->j == 0) {
            return; /* the first phase point starts the first block */
        }
    }
    if (l->b1) {
        b1_add(l, y);
    }
}

/* B1's sums of one frequency block sum y. */
static inline void b1_add(level_t *l, long double y)
{
    if (!l->have_ref) {
        l->y_ref = y;
        l->have_ref = 1;
    }
    double yr = (double)(y - l->y_ref);
    l->ny++;
    l->sy += yr;
    l->syy += yr * yr;
    if (l->have_y) {
        double dy = (double)(y - l->prev_y);
        l->npair++;
        l->sdd += dy * dy;
    }
    l->prev_y = y;
    l->have_y = 1;
}

/* Pass B at one point: the residual, and the lag sums of it and its differences. */
static inline void point_b(level_t *l, long double zp, int orders)
{
    long double p1, p2;
    basis(l, &p1, &p2);
    double w = (double)(zp - (l->c0 + l->c1 * p1 + l->c2 * p2));
    /* the difference chain: w0 = e, w_d = w_{d-1} - previous w_{d-1} */
    for (int d = 0; d < orders; d++) {
        int have = l->n_hist > d;
        double prev = l->hist[d];
        lag_add(&l->acc[d], w, have, prev);
        l->hist[d] = w;
        if (!have) {
            break;
        }
        w = w - prev;
    }
    if (l->n_hist < 4) {
        l->n_hist++;
    }
}

/* One block sum y of level l of a rate record: pass A in exact integers (t' (2j - n + 1)/2 is
 * a half-integer; |z'| < 2^32 m and the sum of |z'| |2j - n + 1| < 2^33 m n^2 <= 2^113 for
 * records up to 2^40 samples), pass B in doubles (the trend c0 + c1 t' is at most the series'
 * own excursion, so its rounding is ~1e-16 of that). */
static inline void point_freq(level_t *l, int pass, int orders, s128_t y)
{
    if (l->j == 0) {
        l->iz0 = y;
    }
    s128_t zp = y - l->iz0;
    int64_t t2 = (int64_t)(2 * l->j) - (int64_t)l->n_seg + 1; /* 2 t' */
    if (pass == 0) {
        l->ia0 += zp;
        l->ia1 += zp * t2;
        if (l->b1) {
            b1_add(l, ld_of(y));
        }
    } else {
        double zd = (zp >= INT64_MIN && zp <= INT64_MAX) ? (double)(int64_t)zp : (double)ld_of(zp);
        double w = zd - (l->dc0 + l->dc1 * 0.5 * (double)t2);
        for (int d = 0; d < orders; d++) {
            int have = l->n_hist > d;
            double prev = l->hist[d];
            lag_add(&l->acc[d], w, have, prev);
            l->hist[d] = w;
            if (!have) {
                break;
            }
            w = w - prev;
        }
        if (l->n_hist < 4) {
            l->n_hist++;
        }
    }
    l->j++;
}

/* One point z of level l (the phase, for angle data). */
static inline void point(cascade_t *c, level_t *l, long double z)
{
    if (l->j == 0) {
        l->z0 = z;
    }
    long double zp = z - l->z0;
    if (c->pass == 0) {
        point_a(c, l, zp, z);
    } else {
        point_b(l, zp, c->orders);
    }
    l->j++;
}

/* A block of level k ended with sum y (its last sample's phase is c->x). */
static void block(cascade_t *c, int k, s128_t y)
{
    while (k <= c->top) {
        level_t *l = &c->lv[k];
        if (l->wanted) {
            if (c->phase) {
                point(c, l, ld_of(c->x));
            } else {
                point_freq(l, c->pass, c->orders, y);
            }
        }
        if (k == c->top) {
            return;
        }
        if (!l->have_half) {
            l->half = y;
            l->have_half = 1;
            return;
        }
        l->have_half = 0;
        y += l->half;
        k++;
    }
}

static void seg_begin(cascade_t *c, uint64_t L)
{
    c->cnt = 0;
    c->sum = 0;
    c->x = 0;
    for (int k = 0; k <= c->top; k++) {
        level_t *l = &c->lv[k];
        l->have_half = 0;
        l->j = 0;
        l->n_seg = L / l->m + (c->phase ? 1u : 0u);
        l->have_y = 0;
        l->n_hist = 0;
        l->mS = l->mT = l->mQ0 = (big_t){0, 0, 0, {0}};
        for (int d = 0; d < 4; d++) {
            l->mXX[d] = l->mS;
        }
        if (c->pass == 0) {
            l->a0 = l->a1 = l->a2 = 0.0L;
            l->ia0 = l->ia1 = 0;
        }
        if (c->phase && l->wanted && l->n_seg > 1) {
            point(c, l, 0.0L); /* the phase at the segment start */
        }
    }
}

/* End of a segment in pass A: the least-squares fit of this segment's points. */
static void seg_fit(cascade_t *c)
{
    for (int k = 0; k <= c->top; k++) {
        level_t *l = &c->lv[k];
        long double n = (long double)l->n_seg;
        l->c0 = l->c1 = l->c2 = 0.0L;
        if (!l->wanted || l->n_seg == 0) {
            continue;
        }
        if (!c->phase) {
            l->a0 = ld_of(l->ia0);
            l->a1 = 0.5L * ld_of(l->ia1);
        }
        l->c0 = l->a0 / n;
        if (l->n_seg >= 2) {
            l->c1 = l->a1 / (n * (n * n - 1.0L) / 12.0L);
        }
        if (c->phase && l->n_seg >= 3) {
            l->c2 = l->a2 / (n * (n * n - 1.0L) * (n * n - 4.0L) / 180.0L);
        }
        l->dc0 = (double)l->c0;
        l->dc1 = (double)l->c1;
    }
}

/* ---- rate records: one pass, exact integer sums ---------------------------------------------
 *
 * The lag-1 sums of a rate series need no trend fit before them. Let v_j = z_j - z_0 be a
 * level's points in a segment (j = 0 .. n-1; any offset will do: r1 does not change),
 * t_j = 2j - n + 1, S = sum v, T = sum j v, Q0 = sum v^2, and XX_d = sum x_j^2 for the
 * differences x = D^d v (d = 1 .. 4; the d-th difference, at j = d .. n-1). All are integers,
 * summed exactly in one pass, and the least-squares line and everything r1 needs follow from
 * them and the first and last four v (in exact big integers, then one division): with
 * Stt = sum t^2 = n (n^2 - 1) / 3, U = sum v t = 2T - (n - 1) S, G = n Stt and
 * e_j = v_j - S/n - (U/Stt) t_j the residual,
 *     sum e = 0,   G sum e^2 = Stt (n Q0 - S^2) - n U^2,   G e_0, G e_{n-1} integers,
 *     sum e_{j-1} e_j = (2 sum e^2 - e_0^2 - e_{n-1}^2 - sum (De)^2) / 2,
 * and De = Dv - b with b = 2U/Stt (the line's step): the first difference's sums are those of
 * Dv shifted by b; from the second on the line is gone, the sums are those of D^d v. The lag-1
 * sum of a difference comes from its squares: x_j - x_{j-1} is the next difference, so
 *     sum x_j x_{j-1} = (2 XX_d - x_first^2 - x_last^2 - XX_{d+1}) / 2   (lag_sum).
 * The points of a level come a chunk at a time in an array (the level-0 block sums of the
 * chunk, then each level the pairwise sums of the one below, the pending half carried between
 * chunks). A chunk whose points are all within 2^23 of z_0 is summed in 64-bit integers (each
 * |x| <= 16 |v| < 2^27, so every product is below 2^54; the loop is cut in runs short enough
 * that no 64-bit sum can pass 2^62), in a loop the compiler vectorises; the levels whose
 * m max|count| is below 2^23 so, straight from the cascade's 32-bit arrays with z_0 taken as 0
 * (level_direct). Within 2^39 the same loop with each point split in 16-bit limbs (kern2_body:
 * counts of float input, up to 2^30, and their block sums up to m = 2^8); within 2^51 in
 * 128-bit integers (runs of at most 2^16 products below 2^110); beyond (2^20 counts of 2^31),
 * point by point in big integers. Each run's sums are added to the level's big integers. */

static void big_trim(big_t *a)
{
    while (a->len > 0 && a->d[a->len - 1] == 0) {
        a->len--;
    }
    if (a->len == 0) {
        a->neg = 0;
    }
}

static void big_s128(big_t *r, s128_t v)
{
    u128_t mag = v < 0 ? -(u128_t)v : (u128_t)v;
    r->neg = v < 0;
    r->ovf = 0;
    r->d[0] = (uint64_t)mag;
    r->d[1] = (uint64_t)(mag >> 64);
    r->len = 2;
    big_trim(r);
}

static int mag_cmp(const big_t *a, const big_t *b)
{
    if (a->len != b->len) {
        return a->len < b->len ? -1 : 1;
    }
    for (unsigned i = a->len; i-- > 0;) {
        if (a->d[i] != b->d[i]) {
            return a->d[i] < b->d[i] ? -1 : 1;
        }
    }
    return 0;
}

/* r = a + b (sub: a - b); r may be a or b */
static void big_add(big_t *r, const big_t *a, const big_t *b, int sub)
{
    big_t t;
    int bneg = b->len > 0 && (b->neg ^ sub);
    t.ovf = a->ovf | b->ovf;
    if (a->neg == bneg || a->len == 0 || b->len == 0) {
        unsigned n = a->len > b->len ? a->len : b->len;
        uint64_t carry = 0;
        for (unsigned i = 0; i < n; i++) {
            u128_t s = (u128_t)(i < a->len ? a->d[i] : 0u) + (i < b->len ? b->d[i] : 0u) + carry;
            t.d[i] = (uint64_t)s;
            carry = (uint64_t)(s >> 64);
        }
        if (carry != 0) {
            if (n < NID_BIG) {
                t.d[n++] = carry;
            } else {
                t.ovf = 1;
            }
        }
        t.len = n;
        t.neg = a->len > 0 ? a->neg : bneg;
    } else {
        const big_t *x = a, *y = b; /* |x| >= |y|, the sign of x */
        int neg = a->neg;
        if (mag_cmp(a, b) < 0) {
            x = b;
            y = a;
            neg = bneg;
        }
        uint64_t borrow = 0;
        for (unsigned i = 0; i < x->len; i++) {
            uint64_t yi = i < y->len ? y->d[i] : 0u;
            uint64_t di = x->d[i] - yi - borrow;
            borrow = (x->d[i] < yi || (x->d[i] == yi && borrow)) ? 1u : 0u;
            t.d[i] = di;
        }
        t.len = x->len;
        t.neg = neg;
    }
    big_trim(&t);
    *r = t;
}

/* r = a b (r may be a or b) */
static void big_mul(big_t *r, const big_t *a, const big_t *b)
{
    big_t t;
    memset(t.d, 0, sizeof t.d);
    t.ovf = a->ovf | b->ovf;
    t.neg = a->neg ^ b->neg;
    for (unsigned i = 0; i < a->len; i++) {
        uint64_t carry = 0;
        for (unsigned k = 0; k < b->len; k++) {
            if (i + k >= NID_BIG) {
                t.ovf |= (a->d[i] != 0 && b->d[k] != 0) || carry != 0;
                carry = 0;
                break;
            }
            u128_t p = (u128_t)a->d[i] * b->d[k] + t.d[i + k] + carry;
            t.d[i + k] = (uint64_t)p;
            carry = (uint64_t)(p >> 64);
        }
        if (carry != 0) {
            if (i + b->len < NID_BIG) {
                t.d[i + b->len] = carry;
            } else {
                t.ovf = 1;
            }
        }
    }
    t.len = a->len + b->len < NID_BIG ? a->len + b->len : NID_BIG;
    big_trim(&t);
    *r = t;
}

/* a /= 2 (a even) */
static void big_half(big_t *a)
{
    for (unsigned i = 0; i < a->len; i++) {
        a->d[i] = (a->d[i] >> 1) | (i + 1 < a->len ? a->d[i + 1] << 63 : 0u);
    }
    big_trim(a);
}

/* acc += v */
static void big_acc(big_t *acc, s128_t v)
{
    big_t t;
    big_s128(&t, v);
    big_add(acc, acc, &t, 0);
}

/* acc += a b */
static void big_accmul(big_t *acc, s128_t a, s128_t b)
{
    big_t x, y;
    big_s128(&x, a);
    big_s128(&y, b);
    big_mul(&x, &x, &y);
    big_add(acc, acc, &x, 0);
}

/* r = a b c (small factors) */
static void big_mul3(big_t *r, const big_t *a, const big_t *b, const big_t *c)
{
    big_mul(r, a, b);
    big_mul(r, r, c);
}

static long double big_ld(const big_t *a)
{
    if (a->ovf) {
        return (long double)NAN;
    }
    long double r = 0.0L;
    unsigned lo = a->len > 3 ? a->len - 3 : 0;
    for (unsigned i = a->len; i-- > lo;) {
        r = r * 0x1p64L + (long double)a->d[i];
    }
    r = ldexpl(r, (int)(64 * lo));
    return a->neg ? -r : r;
}

/* One point v of a level (the generic path: the first four points of a segment, and levels
 * whose points are too far from the first for 128-bit products). */
static void pt_gen(level_t *l, s128_t v)
{
    const uint64_t j = l->j;
    const s128_t *h = l->vh;
    if (j < 4) {
        l->vf[j] = v;
    }
    big_acc(&l->mS, v);
    big_accmul(&l->mT, v, (s128_t)j);
    big_accmul(&l->mQ0, v, v);
    /* the differences x_d = D^d v at j, d = 1 .. min(j, 4) */
    s128_t x[5] = {v, h[0], h[1], h[2], h[3]};
    for (uint64_t d = 1; d <= 4 && d <= j; d++) {
        for (uint64_t k = 0; k + d <= 4; k++) {
            x[k] = x[k] - x[k + 1];
        }
        big_accmul(&l->mXX[d - 1], x[0], x[0]);
    }
    l->vh[3] = h[2];
    l->vh[2] = h[1];
    l->vh[1] = h[0];
    l->vh[0] = v;
    l->j = j + 1;
}

/* x86-64: one copy of each vectorised loop for AVX2 beside the generic one, picked at load time
 * by the CPU (as engine.c does, see ENG_VEC_CLONES there); the sums are integers, so the values
 * do not depend on which runs. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define NID_VEC_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NID_VEC_CLONES
#endif

/* The sums of one run: s, t (sum i v with i from 0 in the run), q0 = sum v^2, xx[d-1] =
 * sum (D^d v)^2. (The lag-1 sums of the differences follow from these: see seg_end_rate.) */
typedef struct {
    int64_t s, t, q0, xx[4];
} sum64_t;

typedef struct {
    s128_t s, t, q0, xx[4];
} sum128_t;

/* A run of n points a[4 .. n+4) with the four before them in a[0 .. 4): the sums of one run in
 * lanes of type tacc from values of type tv; four: D^4 v too (Hadamard's third difference needs
 * its lag-1 sum), else xx[3] = 0. (Always inlined in its callers: the constant drops x4.) The
 * index is 32-bit (n <= 2^16), so that it multiplies in the same lanes as the others. */
#define NID_KERN(name, tv, tacc, tsum)                                                          \
    static inline __attribute__((always_inline)) void name(const tv *restrict a, size_t n,     \
                                                           tsum *o, const int four)           \
    {                                                                                          \
        tacc s = 0, t = 0, q0 = 0, xx1 = 0, xx2 = 0, xx3 = 0, xx4 = 0;                         \
        const int32_t m = (int32_t)n;                                                          \
        for (int32_t i = 0; i < m; i++) {                                                      \
            tv v0 = a[i + 4], v1 = a[i + 3], v2 = a[i + 2], v3 = a[i + 1], v4 = a[i];          \
            tv x1 = v0 - v1, x1p = v1 - v2, x1q = v2 - v3, x1r = v3 - v4;                      \
            tv x2 = x1 - x1p, x2p = x1p - x1q, x2q = x1q - x1r;                                \
            tv x3 = x2 - x2p, x3p = x2p - x2q;                                                 \
            s += v0;                                                                           \
            t += (tacc)i * v0;                                                                 \
            q0 += (tacc)v0 * v0;                                                               \
            xx1 += (tacc)x1 * x1;                                                              \
            xx2 += (tacc)x2 * x2;                                                              \
            xx3 += (tacc)x3 * x3;                                                              \
            if (four) {                                                                        \
                tv x4 = x3 - x3p;                                                              \
                xx4 += (tacc)x4 * x4;                                                          \
            }                                                                                  \
        }                                                                                      \
        *o = (tsum){s, t, q0, {xx1, xx2, xx3, xx4}};                                           \
    }

/* 64-bit sums of 32-bit points (|a| < 2^23, n small enough for the bound in level_rate) */
NID_KERN(kern32_body, int32_t, int64_t, sum64_t)
/* 128-bit sums of 64-bit points (|a| < 2^51, n <= 2^16: each square below 2^110) */
NID_KERN(kern64_body, int64_t, s128_t, sum128_t)

NID_VEC_CLONES static void kern32_4(const int32_t *restrict a, size_t n, sum64_t *o)
{
    kern32_body(a, n, o, 1);
}

NID_VEC_CLONES static void kern32_3(const int32_t *restrict a, size_t n, sum64_t *o)
{
    kern32_body(a, n, o, 0);
}

/* kern32 for orders difference orders (3 or 4) */
static void kern32(const int32_t *restrict a, size_t n, sum64_t *o, int orders)
{
    if (orders == 4) {
        kern32_4(a, n, o);
    } else {
        kern32_3(a, n, o);
    }
}

/* the same in 128 bits (scalar: GCC has no 64 x 64 -> 128 lanes) */
static void kern64(const int64_t *a, size_t n, sum128_t *o, int orders)
{
    if (orders == 4) {
        kern64_body(a, n, o, 1);
    } else {
        kern64_body(a, n, o, 0);
    }
}

/* the three limb products of the e-th square: high x high, high x low, low x low */
#define NID_LIMBS(e, x, y)                                                                     \
    do {                                                                                       \
        hh[e] += (int64_t)(x) * (x);                                                           \
        hl[e] += (int64_t)(x) * (y);                                                           \
        ll[e] += (int64_t)(y) * (y);                                                           \
    } while (0)

/* Points v = h 2^16 + l (0 <= l < 2^16, |v| < 2^39 so |h| <= 2^23) as two arrays laid out as
 * kern32's: D^d v = D^d h 2^16 + D^d l with |D^d h| <= 2^27 and |D^d l| < 2^20, so
 *     (D^d v)^2 = (D^d h)^2 2^32 + 2 (D^d h)(D^d l) 2^16 + (D^d l)^2,
 * each product in a 64-bit lane; the sums run in 64 bits over runs of B points (the caller's
 * B keeps every one below 2^62: t's i |h| < 2^16 2^23 too) and in 128 bits between them. */
static inline __attribute__((always_inline)) void kern2_body(const int32_t *restrict ah,
                                                              const int32_t *restrict al,
                                                              size_t n, size_t B, sum128_t *o,
                                                              const int four)
{
    s128_t S = 0, T = 0, sq[5] = {0};
    for (size_t o0 = 0; o0 < n; o0 += B) {
        const int32_t m = (int32_t)(n - o0 < B ? n - o0 : B);
        const int32_t *h = ah + o0, *l = al + o0;
        int64_t sh = 0, sl = 0, th = 0, tl = 0, hh[5] = {0}, hl[5] = {0}, ll[5] = {0};
        for (int32_t i = 0; i < m; i++) {
            int32_t h0 = h[i + 4], h1 = h[i + 3], h2 = h[i + 2], h3 = h[i + 1], h4 = h[i];
            int32_t l0 = l[i + 4], l1 = l[i + 3], l2 = l[i + 2], l3 = l[i + 1], l4 = l[i];
            int32_t a1 = h0 - h1, a1p = h1 - h2, a1q = h2 - h3, a1r = h3 - h4;
            int32_t a2 = a1 - a1p, a2p = a1p - a1q, a2q = a1q - a1r;
            int32_t a3 = a2 - a2p, a3p = a2p - a2q;
            int32_t b1 = l0 - l1, b1p = l1 - l2, b1q = l2 - l3, b1r = l3 - l4;
            int32_t b2 = b1 - b1p, b2p = b1p - b1q, b2q = b1q - b1r;
            int32_t b3 = b2 - b2p, b3p = b2p - b2q;
            sh += h0;
            sl += l0;
            th += (int64_t)i * h0;
            tl += (int64_t)i * l0;
            NID_LIMBS(0, h0, l0);
            NID_LIMBS(1, a1, b1);
            NID_LIMBS(2, a2, b2);
            NID_LIMBS(3, a3, b3);
            if (four) {
                int32_t a4 = a3 - a3p, b4 = b3 - b3p;
                NID_LIMBS(4, a4, b4);
            }
        }
        const s128_t s_run = (s128_t)sh * 65536 + sl;
        S += s_run;
        T += (s128_t)th * 65536 + tl + (s128_t)o0 * s_run; /* i from the run's start */
        for (int e = 0; e < 5; e++) {
            sq[e] += (s128_t)hh[e] * ((s128_t)1 << 32) + (s128_t)hl[e] * 131072 + ll[e];
        }
    }
    o->s = S;
    o->t = T;
    o->q0 = sq[0];
    for (int d = 0; d < 4; d++) {
        o->xx[d] = sq[d + 1];
    }
}

NID_VEC_CLONES static void kern2_4(const int32_t *restrict ah, const int32_t *restrict al,
                                   size_t n, size_t B, sum128_t *o)
{
    kern2_body(ah, al, n, B, o, 1);
}

NID_VEC_CLONES static void kern2_3(const int32_t *restrict ah, const int32_t *restrict al,
                                   size_t n, size_t B, sum128_t *o)
{
    kern2_body(ah, al, n, B, o, 0);
}

/* Adds a run's sums (its first point the level's j0-th) to the level's. */
static void run_add(level_t *l, uint64_t j0, const sum128_t *r)
{
    big_acc(&l->mS, r->s);
    big_acc(&l->mT, (s128_t)j0 * r->s + r->t); /* j0 < 2^48, |s| < 2^68 */
    big_acc(&l->mQ0, r->q0);
    for (int d = 0; d < 4; d++) {
        big_acc(&l->mXX[d], r->xx[d]);
    }
}

static s128_t abs128(s128_t v)
{
    return v < 0 ? -v : v;
}

/* The points y[0 .. n) (n <= NID_CHUNK) of level l of a rate record; s32, s32b and s64 hold
 * NID_CHUNK + 4 values each. */
NID_VEC_CLONES static void level_rate(level_t *l, const int64_t *y, size_t n, int32_t *s32,
                                      int32_t *s32b, int64_t *s64, int orders)
{
    size_t i = 0;
    for (; i < n && l->j < 4; i++) {
        if (l->j == 0) {
            l->ref = y[i];
        }
        pt_gen(l, (s128_t)y[i] - l->ref);
    }
    if (i == n) {
        return;
    }
    const size_t cnt = n - i;
    const int64_t ref = l->ref;
    const uint64_t j0 = l->j;
    /* the 32-bit copy (used if the points are near enough) and an upper bound of every |v|
     * (|v| <= v ^ (v >> 63): the OR of them is below 2^24 when every |v| is), in one loop;
     * the same bound of the block sums themselves rules out a wrapped y - ref */
    int32_t *a = s32;
    uint64_t bits = 0, ybits = 0;
    for (size_t k = 0; k < cnt; k++) {
        int64_t yk = y[i + k], v = (int64_t)((uint64_t)yk - (uint64_t)ref);
        a[4 + k] = (int32_t)v;
        bits |= (uint64_t)(v ^ (v >> 63));
        ybits |= (uint64_t)(yk ^ (yk >> 63));
    }
    ybits |= (uint64_t)(ref ^ (ref >> 63));
    s128_t vmax = ybits >> 62 ? (s128_t)1 << 64 : (s128_t)bits; /* (|y|, |ref| < 2^62: exact) */
    for (size_t k = 0; k < 4; k++) {
        if (abs128(l->vh[k]) > vmax) {
            vmax = abs128(l->vh[k]);
        }
    }
    if (vmax < ((s128_t)1 << 23)) {
        /* runs of B >= 256 points: every sum below B 256 vmax^2 <= 2^62 (|D^4 v| <= 16 vmax;
         * t: B^2 vmax < 2^55) */
        for (size_t k = 0; k < 4; k++) {
            a[k] = (int32_t)l->vh[3 - k];
        }
        uint64_t vm = (uint64_t)vmax + 1u, B = ((uint64_t)1 << 54) / (vm * vm);
        for (size_t o = 0; o < cnt;) {
            size_t nb = cnt - o < B ? cnt - o : (size_t)B;
            sum64_t r;
            kern32(a + o, nb, &r, orders);
            sum128_t w = {r.s, r.t, r.q0, {r.xx[0], r.xx[1], r.xx[2], r.xx[3]}};
            run_add(l, j0 + o, &w);
            o += nb;
        }
        for (size_t k = 0; k < 4; k++) {
            l->vh[k] = a[cnt + 3 - k];
        }
    } else if (vmax < ((s128_t)1 << 39)) {
        /* 16-bit limbs in 32-bit lanes (kern2_body): |h| < hb <= 2^23, so the products are
         * below 256 hb^2 <= 2^54, 16 hb 2^20 and 2^40: runs of 2^62 over the largest (>= 2^8) */
        int32_t *ah = s32, *al = s32b;
        for (size_t k = 0; k < 4; k++) {
            int64_t v = (int64_t)l->vh[3 - k];
            ah[k] = (int32_t)(v >> 16);
            al[k] = (int32_t)(v & 0xFFFF);
        }
        for (size_t k = 0; k < cnt; k++) {
            int64_t v = y[i + k] - ref;
            ah[4 + k] = (int32_t)(v >> 16);
            al[4 + k] = (int32_t)(v & 0xFFFF);
        }
        const uint64_t hb = (uint64_t)(vmax >> 16) + 1u;
        uint64_t big = 256u * hb * hb;
        big = big > (hb << 24) ? big : hb << 24;
        big = big > ((uint64_t)1 << 40) ? big : (uint64_t)1 << 40;
        const uint64_t B = ((uint64_t)1 << 62) / big;
        sum128_t w;
        if (orders == 4) {
            kern2_4(ah, al, cnt, (size_t)B, &w);
        } else {
            kern2_3(ah, al, cnt, (size_t)B, &w);
        }
        run_add(l, j0, &w);
        for (size_t k = 0; k < 4; k++) {
            l->vh[k] = (s128_t)ah[cnt + 3 - k] * 65536 + al[cnt + 3 - k];
        }
    } else if (vmax < ((s128_t)1 << 51)) {
        int64_t *b = s64;
        for (int k = 0; k < 4; k++) {
            b[k] = (int64_t)l->vh[3 - k];
        }
        for (size_t k = 0; k < cnt; k++) {
            b[4 + k] = y[i + k] - ref;
        }
        sum128_t w;
        kern64(b, cnt, &w, orders);
        run_add(l, j0, &w);
        for (size_t k = 0; k < 4; k++) {
            l->vh[k] = b[cnt + 3 - k];
        }
    } else {
        for (; i < n; i++) {
            pt_gen(l, (s128_t)y[i] - ref);
        }
        return;
    }
    l->j = j0 + cnt;
}

/* r = sum over pairs x_j x_{j-1} of the d-th differences (d >= 1) from the sums of squares:
 * (x_j - x_{j-1}) is the next difference, so 2 r = 2 XX_d - first^2 - last^2 - XX_{d+1}. */
static void lag_sum(big_t *r, const level_t *l, int d, s128_t first, s128_t last)
{
    big_t t;
    big_add(r, &l->mXX[d - 1], &l->mXX[d - 1], 0);
    big_add(r, r, &l->mXX[d], 1);
    big_s128(&t, first);
    big_mul(&t, &t, &t);
    big_add(r, r, &t, 1);
    big_s128(&t, last);
    big_mul(&t, &t, &t);
    big_add(r, r, &t, 1);
    big_half(r);
}

/* pooled += a / b (the division in long double) */
static void pool(long double *sum, const big_t *a, const big_t *b)
{
    *sum += big_ld(a) / big_ld(b);
}

/* Sums of values x shifted by b = 2U/Stt, pooled (seg_end_rate): with sq NULL, sum (x - b) over
 * k values from lin = 2 sum x: (lin Stt - 4 k U) / (2 Stt); else sum (x - b)(x' - b) over k
 * pairs from sq = sum x x' and lin = sum (x + x'): (sq Stt^2 - 2 U lin Stt + 4 k U^2) / Stt^2. */
static void shift_sum(long double *sum, const big_t *lin, const big_t *sq, uint64_t k,
                      const big_t *U, const big_t *Stt)
{
    big_t t, u, K;
    big_s128(&K, (s128_t)k * 4);
    if (sq == NULL) {
        big_mul(&t, lin, Stt);
        big_mul(&u, &K, U);
        big_add(&t, &t, &u, 1);
        big_add(&u, Stt, Stt, 0);
        pool(sum, &t, &u);
        return;
    }
    big_mul(&t, Stt, Stt);
    big_mul(&t, &t, sq);
    big_mul3(&u, U, lin, Stt);
    big_add(&t, &t, &u, 1);
    big_add(&t, &t, &u, 1);
    big_mul3(&u, &K, U, U);
    big_add(&t, &t, &u, 0);
    big_mul(&u, Stt, Stt);
    pool(sum, &t, &u);
}

/* The end of a segment of a rate record: level l's series there into the pooled sums. Bounds
 * (n < 2^48 points, |v| < 2^65): Stt < 2^144, G < 2^192, U < 2^161, Q0 < 2^178, so the
 * largest value, below, stays under 2^600 (NID_BIG limbs). */
static void seg_end_rate(level_t *l, int orders)
{
    const uint64_t n = l->j;
    if (n == 0) {
        return;
    }
    const s128_t *f = l->vf, *h = l->vh; /* v_0 .. v_3; v_{n-1} .. v_{n-4} */
    big_t N, N1, t1, t2, t3;
    big_s128(&N, (s128_t)n);
    big_s128(&N1, (s128_t)n - 1);
    if (l->b1) {
        /* B1: the block sums z = v + z_0, pooled over segments */
        big_t R;
        big_s128(&R, l->ref);
        big_add(&l->zs, &l->zs, &l->mS, 0);
        big_mul(&t1, &N, &R);
        big_add(&l->zs, &l->zs, &t1, 0);
        big_add(&l->zss, &l->zss, &l->mQ0, 0);
        big_mul3(&t2, &R, &R, &N);
        big_add(&l->zss, &l->zss, &t2, 0);
        big_mul(&t2, &R, &l->mS);
        big_add(&l->zss, &l->zss, &t2, 0);
        big_add(&l->zss, &l->zss, &t2, 0);
        big_add(&l->dd, &l->dd, &l->mXX[0], 0);
        l->ny += n;
        l->npair += n - 1;
    }
    rate_acc_t *a = l->racc;
    a[0].n += n;
    a[0].np += n - 1;
    if (n < 2) {
        return; /* one point: its residual is 0 */
    }
    /* Stt = (n - 1) n (n + 1) / 3, the factor divisible by 3 divided first */
    uint64_t fac[3] = {n - 1, n, n + 1};
    for (int k = 0; k < 3; k++) {
        if (fac[k] % 3 == 0) {
            fac[k] /= 3;
            break;
        }
    }
    big_t Stt, G, U, E0, En, DEN, A, B;
    big_s128(&t1, (s128_t)fac[0]);
    big_s128(&t2, (s128_t)fac[1]);
    big_s128(&t3, (s128_t)fac[2]);
    big_mul3(&Stt, &t1, &t2, &t3);
    big_mul(&G, &N, &Stt);
    /* U = 2T - (n - 1) S */
    big_add(&U, &l->mT, &l->mT, 0);
    big_mul(&t1, &N1, &l->mS);
    big_add(&U, &U, &t1, 1);
    /* DEN = G sum e^2 = Stt (n Q0 - S^2) - n U^2 */
    big_mul(&A, &N, &l->mQ0);
    big_mul(&t1, &l->mS, &l->mS);
    big_add(&A, &A, &t1, 1);
    big_mul(&DEN, &Stt, &A);
    big_mul3(&t1, &N, &U, &U);
    big_add(&DEN, &DEN, &t1, 1);
    /* G e_0 = v_0 G - S Stt + U n (n - 1), G e_{n-1} = v_{n-1} G - S Stt - U n (n - 1) */
    big_t SS, UN;
    big_mul(&SS, &l->mS, &Stt);
    big_mul3(&UN, &U, &N, &N1);
    big_s128(&t1, f[0]);
    big_mul(&E0, &t1, &G);
    big_add(&E0, &E0, &SS, 1);
    big_add(&E0, &E0, &UN, 0);
    big_s128(&t1, h[0]);
    big_mul(&En, &t1, &G);
    big_add(&En, &En, &SS, 1);
    big_add(&En, &En, &UN, 1);
    /* 2 G^2 sum e_{j-1} e_j = 2 DEN G - E0^2 - En^2 - (XX_1 G^2 - 4 U n G D1 + 4 (n-1) U^2 n^2)
     * with D1 = v_{n-1} - v_0 (= sum Dv) */
    const s128_t D1 = h[0] - f[0];
    big_t G2, SP;
    big_mul(&G2, &G, &G);
    big_mul(&SP, &DEN, &G);
    big_add(&SP, &SP, &SP, 0);
    big_mul(&t1, &E0, &E0);
    big_add(&SP, &SP, &t1, 1);
    big_mul(&t1, &En, &En);
    big_add(&SP, &SP, &t1, 1);
    big_mul(&t1, &l->mXX[0], &G2);
    big_add(&SP, &SP, &t1, 1);
    big_s128(&t2, 4 * D1);
    big_mul3(&t1, &U, &N, &G);
    big_mul(&t1, &t1, &t2);
    big_add(&SP, &SP, &t1, 0);
    big_s128(&t2, 4);
    big_mul3(&t1, &U, &U, &N);
    big_mul3(&t1, &t1, &N, &N1);
    big_mul(&t1, &t1, &t2);
    big_add(&SP, &SP, &t1, 1);
    big_add(&A, &E0, &En, 0);
    A.neg = A.len > 0 && !A.neg; /* -(E0 + En) */
    pool(&a[0].ss, &DEN, &G);
    big_add(&B, &G2, &G2, 0);
    pool(&a[0].sp, &SP, &B);
    pool(&a[0].spp, &A, &G);
    /* first difference: x = Dv at j = 1 .. n-1, w = x - b, b = 2U/Stt: with X = sum x and
     * XS = sum over pairs (x_{j-1} + x_j),
     *     sum w = X - n1 b,  sum w^2 = XX - b 2X + n1 b^2,
     *     sum w_{j-1} w_j = XP - b XS + np1 b^2,  sum over pairs (w_{j-1} + w_j) = XS - 2 np1 b */
    const uint64_t n1 = n - 1, np1 = n - 2;
    a[1].n += n1;
    a[1].np += np1;
    const s128_t xs = 2 * D1 - (f[1] - f[0]) - (h[0] - h[1]);
    big_t X2, XS, XS2, XP;
    big_s128(&X2, 2 * D1);
    big_s128(&XS, xs);
    big_s128(&XS2, 2 * xs);
    lag_sum(&XP, l, 1, f[1] - f[0], h[0] - h[1]);
    shift_sum(&a[1].s, &X2, NULL, n1, &U, &Stt);
    shift_sum(&a[1].ss, &X2, &l->mXX[0], n1, &U, &Stt);
    shift_sum(&a[1].sp, &XS, &XP, np1, &U, &Stt);
    shift_sum(&a[1].spp, &XS2, NULL, 2 * np1, &U, &Stt);
    /* second and third differences: the line is gone, the sums are the integers' */
    for (int d = 2; d < orders && n > (uint64_t)d; d++) {
        const uint64_t nd = n - (uint64_t)d;
        s128_t first, last, xsum;
        if (d == 2) {
            first = f[2] - 2 * f[1] + f[0];
            last = h[0] - 2 * h[1] + h[2];
            xsum = (h[0] - h[1]) - (f[1] - f[0]);
        } else {
            first = f[3] - 3 * f[2] + 3 * f[1] - f[0];
            last = h[0] - 3 * h[1] + 3 * h[2] - h[3];
            xsum = (h[0] - 2 * h[1] + h[2]) - (f[2] - 2 * f[1] + f[0]);
        }
        a[d].n += nd;
        a[d].np += nd - 1;
        a[d].s += ld_of(xsum);
        a[d].ss += big_ld(&l->mXX[d - 1]);
        big_t XPd;
        lag_sum(&XPd, l, d, first, last);
        a[d].sp += big_ld(&XPd);
        a[d].spp += ld_of(2 * xsum - first - last);
    }
}

/* The buffers of a rate record's cascade (a chunk's points at each level). */
typedef struct {
    int32_t cnt[NID_CHUNK + 4];           /* the counts read, after 4 slots for a history */
    int32_t p32[2][NID_CHUNK / 2u + 8u];  /* direct levels' points, after 4 history slots */
    int64_t y[2][NID_CHUNK];              /* the other levels' points */
    int64_t s64[NID_CHUNK + 4];           /* level_rate's copies */
    int32_t s32[NID_CHUNK + 4];
    int32_t s32b[NID_CHUNK + 4];
} rate_buf_t;

/* The points a[0 .. n) of a level whose block sums are all below 2^23 in magnitude (bound =
 * m max|count|, c->k32): summed with z_0 = 0 (any offset will do, see above) straight from
 * the array; a[-4 .. 0) is free for the level's history. */
NID_VEC_CLONES static void level_direct(level_t *l, int32_t *a, size_t n, uint64_t bound,
                                        int orders)
{
    int32_t *h = a - 4;
    for (size_t k = 0; k < 4; k++) {
        h[3 - k] = (int32_t)l->vh[k];
    }
    size_t i = 0;
    for (; i < n && l->j < 4; i++) {
        pt_gen(l, a[i]);
    }
    if (i < n) {
        /* runs as in level_rate */
        const uint64_t j0 = l->j, vm = bound + 1u, B = ((uint64_t)1 << 54) / (vm * vm);
        for (size_t o = i; o < n;) {
            size_t nb = n - o < B ? n - o : (size_t)B;
            sum64_t r;
            kern32(h + o, nb, &r, orders);
            sum128_t w = {r.s, r.t, r.q0, {r.xx[0], r.xx[1], r.xx[2], r.xx[3]}};
            run_add(l, j0 + (o - i), &w);
            o += nb;
        }
        l->j = j0 + (n - i);
    }
    for (size_t k = 0; k < 4; k++) {
        l->vh[k] = h[n + 3 - k];
    }
}

/* The next level's points: the pairwise sums of cur[0 .. nc), the first of a pair possibly
 * the half block pending from the previous chunk (l->half), the last possibly pending. */
#define NID_PAIRS(name, tin, tout)                                                             \
    static size_t name(level_t *l, const tin *restrict cur, size_t nc, tout *restrict nxt)     \
    {                                                                                          \
        size_t nn = 0, i = 0;                                                                  \
        if (l->have_half && nc > 0) {                                                          \
            nxt[nn++] = (tout)((tout)cur[0] + (tout)l->half);                                  \
            l->have_half = 0;                                                                  \
            i = 1;                                                                             \
        }                                                                                      \
        const size_t np = (nc - i) / 2;                                                        \
        const tin *src = cur + i;                                                              \
        for (size_t p = 0; p < np; p++) {                                                      \
            nxt[nn + p] = (tout)((tout)src[2 * p] + (tout)src[2 * p + 1]);                     \
        }                                                                                      \
        nn += np;                                                                              \
        i += 2 * np;                                                                           \
        if (i < nc) {                                                                          \
            l->half = cur[i];                                                                  \
            l->have_half = 1;                                                                  \
        }                                                                                      \
        return nn;                                                                             \
    }
NID_VEC_CLONES NID_PAIRS(pairs_32, int32_t, int32_t)
NID_VEC_CLONES NID_PAIRS(pairs_32_64, int32_t, int64_t)
NID_VEC_CLONES NID_PAIRS(pairs_64, int64_t, int64_t)

/* The level-0 points of base b: the sums of b counts, whole blocks in one inner loop each (the
 * compiler vectorises it for large b), the partial block carried in *cnt, *sum. */
#define NID_BLOCKS(name, tout)                                                                 \
    static size_t name(const int32_t *restrict v, size_t n, uint64_t b, uint64_t *cnt,         \
                       s128_t *sum, tout *restrict out)                                         \
    {                                                                                          \
        size_t nc = 0, i = 0;                                                                  \
        int64_t s = (int64_t)*sum;                                                             \
        uint64_t c = *cnt;                                                                     \
        if (c > 0) {                                                                           \
            for (; i < n && c < b; i++, c++) {                                                 \
                s += v[i];                                                                     \
            }                                                                                  \
            if (c == b) {                                                                      \
                out[nc++] = (tout)s;                                                           \
                c = 0;                                                                         \
                s = 0;                                                                         \
            }                                                                                  \
        }                                                                                      \
        for (; c == 0 && n - i >= b; i += b) {                                                 \
            int64_t t = 0;                                                                     \
            for (size_t k = 0; k < b; k++) {                                                   \
                t += v[i + k];                                                                 \
            }                                                                                  \
            out[nc++] = (tout)t;                                                               \
        }                                                                                      \
        for (; i < n; i++, c++) {                                                              \
            s += v[i];                                                                         \
        }                                                                                      \
        *sum = s;                                                                              \
        *cnt = c;                                                                              \
        return nc;                                                                             \
    }
NID_VEC_CLONES NID_BLOCKS(blocks_32, int32_t)
NID_VEC_CLONES NID_BLOCKS(blocks_64, int64_t)

/* feed() for rate records: the counts v[0 .. n), v[-4 .. 0) free. Levels up to c->k32 in
 * 32-bit arrays (level_direct), the others in 64-bit ones (level_rate). */
static void feed_rate(cascade_t *c, int32_t *v, size_t n, rate_buf_t *rb)
{
    const uint64_t b = c->base;
    int64_t *cur = rb->y[0], *nxt = rb->y[1];
    size_t nc = 0;
    int k = 0;
    if (c->k32 >= 0) {
        int32_t *bufs[2] = {rb->p32[0] + 4, rb->p32[1] + 4}, *c32 = v;
        int which = 0;
        if (b == 1) {
            nc = n;
        } else {
            /* blocks of b counts (|sum| < 2^23) */
            c32 = bufs[0];
            which = 1;
            nc = blocks_32(v, n, b, &c->cnt, &c->sum, c32);
        }
        for (;;) {
            if (nc == 0) {
                return;
            }
            level_t *l = &c->lv[k];
            if (l->wanted) {
                level_direct(l, c32, nc, l->m * c->maxabs, c->orders);
            }
            if (k == c->top) {
                return;
            }
            k++;
            if (k > c->k32) {
                nc = pairs_32_64(l, c32, nc, cur);
                break;
            }
            int32_t *n32 = bufs[which];
            which ^= 1;
            nc = pairs_32(l, c32, nc, n32);
            c32 = n32;
        }
    } else if (b == 1) {
        for (size_t i = 0; i < n; i++) {
            cur[i] = v[i];
        }
        nc = n;
    } else {
        nc = blocks_64(v, n, b, &c->cnt, &c->sum, cur);
    }
    for (; k <= c->top && nc > 0; k++) {
        level_t *l = &c->lv[k];
        if (l->wanted) {
            level_rate(l, cur, nc, rb->s32, rb->s32b, rb->s64, c->orders);
        }
        if (k == c->top) {
            break;
        }
        nc = pairs_64(l, cur, nc, nxt);
        int64_t *t = cur;
        cur = nxt;
        nxt = t;
    }
}

static void feed(cascade_t *c, const int32_t *v, size_t n)
{
    const uint64_t b = c->base;
    const int phase = c->phase;
    for (size_t i = 0; i < n; i++) {
        c->sum += v[i];
        if (phase) {
            c->x += v[i];
        }
        if (++c->cnt == b) {
            s128_t y = c->sum;
            c->cnt = 0;
            c->sum = 0;
            block(c, 0, y);
        }
    }
}

/* r1 of a rate record's pooled sums (as r1_of, in long double) */
static double r1_rate(const rate_acc_t *a)
{
    if (a->n < 3 || a->np < 1) {
        return NAN;
    }
    long double n = (long double)a->n, mu = a->s / n;
    long double den = a->ss - n * mu * mu;
    long double num = a->sp - mu * a->spp + (long double)a->np * mu * mu;
    if (!(den > 0.0L)) {
        return NAN;
    }
    return (double)(num / den);
}

static double r1_of(const lag_acc_t *a)
{
    if (a->n < 3 || a->np < 1) {
        return NAN;
    }
    double n = (double)a->n, mu = a->s / n;
    double den = a->ss - n * mu * mu;
    double num = a->sp - mu * a->spp + (double)a->np * mu * mu;
    if (!(den > 0.0)) {
        return NAN;
    }
    return num / den;
}

static int run_base(eng_t *e, cascade_t *c, int32_t *buf, rate_buf_t *rb, uint64_t *done,
                    uint64_t total, int report, char *msg, size_t msglen)
{
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    uint64_t m_min = UINT64_MAX;
    for (int k = 0; k <= c->top; k++) {
        if (c->lv[k].wanted && c->lv[k].m < m_min) {
            m_min = c->lv[k].m;
        }
    }
    for (size_t s = 0; s < n_seg; s++) {
        const uint64_t L = seg[s].len, a = seg[s].start;
        if (L < m_min) {
            continue; /* not one block at any wanted m */
        }
        /* rate records (rb): one pass; else pass A, the fit, pass B */
        for (int pass = 0; pass < (rb != NULL ? 1 : 2); pass++) {
            c->pass = pass;
            seg_begin(c, L);
            for (uint64_t off = 0; off < L;) {
                size_t n = L - off > NID_CHUNK ? NID_CHUNK : (size_t)(L - off);
                int32_t *to = rb != NULL ? rb->cnt + 4 : buf;
                if (eng_read(e, a + off, to, n, msg, msglen) != 0) {
                    return -1;
                }
                if (rb != NULL) {
                    feed_rate(c, to, n, rb);
                } else {
                    feed(c, buf, n);
                }
                off += n;
                *done += n;
                if (report) {
                    progress_report(&e->progress, "noise identification", *done, total);
                }
            }
            if (rb != NULL) {
                for (int k = 0; k <= c->top; k++) {
                    if (c->lv[k].wanted) {
                        seg_end_rate(&c->lv[k], c->orders);
                    }
                }
            } else if (pass == 0) {
                seg_fit(c);
            }
        }
    }
    return 0;
}

/* The upper levels of a cascade on a second thread (nid_run): its own buffers, no progress. */
typedef struct {
    eng_t *e;
    cascade_t *c;
    int rate;
    int rc;
    char msg[512];
} upper_t;

static void *upper_run(void *arg)
{
    upper_t *u = arg;
    int32_t *buf = malloc(NID_CHUNK * sizeof *buf);
    rate_buf_t *rb = u->rate ? malloc(sizeof *rb) : NULL;
    uint64_t done = 0;
    u->rc = -1;
    if (buf == NULL || (u->rate && rb == NULL)) {
        snprintf(u->msg, sizeof u->msg, "out of memory (noise identification)");
    } else {
        u->rc = run_base(u->e, u->c, buf, rb, &done, 0, 0, u->msg, sizeof u->msg);
    }
    free(buf);
    free(rb);
    return NULL;
}

int nid_run(eng_t *e, int phase, int dmax, const uint64_t *ms, size_t n_m, nid_series_t *out,
            char *msg, size_t msglen)
{
    uint64_t *base = malloc(2 * (n_m ? n_m : 1) * sizeof *base);
    int32_t *buf = malloc(NID_CHUNK * sizeof *buf);
    cascade_t *c = malloc(sizeof *c);
    rate_buf_t *rb = phase ? NULL : malloc(sizeof *rb);
    int rc = -1;
    if (base == NULL || buf == NULL || c == NULL || (!phase && rb == NULL)) {
        snprintf(msg, msglen, "out of memory (noise identification)");
        goto out;
    }
    size_t n_base = 0;
    for (size_t i = 0; i < n_m; i++) {
        uint64_t b = ms[i];
        if (b == 0) {
            snprintf(msg, msglen, "internal: m = 0");
            goto out;
        }
        while ((b & 1u) == 0) {
            b >>= 1;
        }
        size_t j = 0;
        while (j < n_base && base[j] != b) {
            j++;
        }
        if (j == n_base) {
            base[n_base++] = b;
            base[n_m + j] = 0;
        }
        if (ms[i] > base[n_m + j]) {
            base[n_m + j] = ms[i]; /* the base's largest m */
        }
    }
    const double scale = e->scale;
    /* the reads of the record: one per base for rate records whose block sums fit int64 (the
     * "fast" path below), else two */
    uint64_t done = 0, total = 0;
    for (size_t bi = 0; bi < n_base; bi++) {
        total += (phase || base[n_m + bi] >= ((uint64_t)1 << 32) ? 2u : 1u) * eng_n_samples(e);
    }
    for (size_t bi = 0; bi < n_base; bi++) {
        memset(c, 0, sizeof *c);
        c->phase = phase;
        c->orders = dmax >= 3 ? 4 : 3;
        c->base = base[bi];
        c->top = -1;
        for (int k = 0; k < NID_LEVELS; k++) {
            c->lv[k].m = base[bi] << k;
            if (k > 0 && c->lv[k].m >> k != base[bi]) {
                break; /* beyond 2^64 */
            }
        }
        size_t n_seg;
        const eng_seg_t *seg = eng_segments(e, &n_seg);
        for (size_t i = 0; i < n_m; i++) {
            for (int k = 0; k < NID_LEVELS; k++) {
                if (c->lv[k].m == ms[i]) {
                    uint64_t pts = 0;
                    for (size_t g = 0; g < n_seg && pts < NID_MIN_POINTS; g++) {
                        pts += seg[g].len / ms[i] + (phase && seg[g].len >= ms[i] ? 1u : 0u);
                    }
                    c->lv[k].b1 = pts < NID_MIN_POINTS;
                    c->lv[k].wanted = 1;
                    if (k > c->top) {
                        c->top = k;
                    }
                    break;
                }
            }
        }
        /* block sums below 2^31 m fit int64 while m < 2^32: the level-by-level path */
        const int fast = !phase && c->top >= 0 && c->lv[c->top].m < ((uint64_t)1 << 32);
        c->maxabs = e->maxabs;
        c->k32 = -1;
        while (c->k32 < c->top &&
               (u128_t)c->lv[c->k32 + 1].m * e->maxabs < ((u128_t)1 << 23)) {
            c->k32++;
        }
        /* two threads: the lowest wanted level here (about half the points), the others on a
         * second cascade of their own; each level's sums are its own, so the values do not
         * depend on the split */
        int k_lo = 0;
        while (k_lo <= c->top && !c->lv[k_lo].wanted) {
            k_lo++;
        }
        upper_t up;
        pthread_t tid;
        int split = eng_threads(e) >= 2 && k_lo < c->top, started = 0;
        if (split) {
            up.c = malloc(sizeof *up.c);
            if (up.c == NULL) {
                split = 0;
            }
        }
        if (split) {
            *up.c = *c;
            up.c->lv[k_lo].wanted = 0;
            for (int k = k_lo + 1; k <= c->top; k++) {
                c->lv[k].wanted = 0;
            }
            c->top = k_lo;
            up.e = e;
            up.rate = fast;
            up.rc = -1;
            started = pthread_create(&tid, NULL, upper_run, &up) == 0;
        }
        int rc_lo = run_base(e, c, buf, fast ? rb : NULL, &done, total, 1, msg, msglen);
        if (split) {
            if (started) {
                pthread_join(tid, NULL);
            } else {
                upper_run(&up);
            }
            for (int k = 0; k <= up.c->top; k++) {
                if (up.c->lv[k].wanted) {
                    c->lv[k] = up.c->lv[k];
                }
            }
            c->top = up.c->top;
            if (rc_lo == 0 && up.rc != 0) {
                snprintf(msg, msglen, "%s", up.msg);
                rc_lo = -1;
            }
            free(up.c);
        }
        if (rc_lo != 0) {
            goto out;
        }
        for (size_t i = 0; i < n_m; i++) {
            for (int k = 0; k <= c->top; k++) {
                const level_t *l = &c->lv[k];
                if (l->m != ms[i]) {
                    continue;
                }
                nid_series_t *o = &out[i];
                o->m = l->m;
                o->n_points = fast ? l->racc[0].n : l->acc[0].n;
                for (int d = 0; d < 4; d++) {
                    o->r1[d] = d >= c->orders ? (double)NAN
                               : fast         ? r1_rate(&l->racc[d])
                                              : r1_of(&l->acc[d]);
                }
                o->b1 = o->avar = NAN;
                if (l->ny >= 2 && l->npair >= 1) {
                    double ny = (double)l->ny;
                    double s2, av;
                    if (fast) {
                        /* (ny sum z^2 - (sum z)^2) / (ny (ny - 1)), exact before the division */
                        big_t t, u;
                        big_s128(&t, (s128_t)l->ny);
                        big_mul(&t, &t, &l->zss);
                        big_mul(&u, &l->zs, &l->zs);
                        big_add(&t, &t, &u, 1);
                        s2 = (double)(big_ld(&t) / ((long double)ny * (long double)(ny - 1.0)));
                        av = (double)(big_ld(&l->dd) / (2.0L * (long double)l->npair));
                    } else {
                        s2 = (l->syy - l->sy * l->sy / ny) / (ny - 1.0);
                        av = l->sdd / (2.0 * (double)l->npair);
                    }
                    if (av > 0.0) {
                        o->b1 = s2 / av;
                    }
                    double per = scale / (double)l->m;
                    o->avar = av * per * per;
                }
            }
        }
    }
    rc = 0;
out:
    free(base);
    free(buf);
    free(rb);
    free(c);
    return rc;
}

/* ---- the rules ---------------------------------------------------------------------------- */

int nid_lag1_alpha(const double r1[4], int dmax, int phase, double *p_out)
{
    for (int d = 0; d <= dmax; d++) {
        double r = r1[d];
        if (isnan(r)) {
            return 99;
        }
        double delta = r > -1.0 ? r / (1.0 + r) : -(double)INFINITY;
        if (delta < 0.25 || d == dmax) {
            double p = -2.0 * (delta + d);
            if (p_out != NULL) {
                *p_out = p;
            }
            if (p > 10.0) {
                return 10 + (phase ? 2 : 0);
            }
            return (int)floor(p + 0.5) + (phase ? 2 : 0);
        }
    }
    return 99;
}

double nid_b1_theory(double N, int mu)
{
    switch (mu) {
    case 2:
        return N * (N + 1.0) / 6.0;
    case 1:
        return N / 2.0;
    case 0:
        return N * log(N) / (2.0 * (N - 1.0) * log(2.0));
    case -1:
        return 1.0;
    default: /* -2: (N^2 - 1) / (1.5 N (N - 1)) */
        return (N + 1.0) / (1.5 * N);
    }
}

int nid_b1_mu(double b1, double N)
{
    for (int mu = 2; mu > -2; mu--) {
        double hi = nid_b1_theory(N, mu), lo = nid_b1_theory(N, mu - 1);
        double bound = mu == 2 ? 0.5 * (hi + lo) : sqrt(hi * lo);
        if (b1 > bound) {
            return mu;
        }
    }
    return -2;
}

static int clamp_alpha(int a, eng_stat_t s)
{
    int lo = (s == ENG_HDEV || s == ENG_OHDEV) ? -4 : -2;
    return a < lo ? lo : (a > 2 ? 2 : a);
}

int nid_rn_alpha(double rn, double m)
{
    const double wpm = 1.0 / m, fpm = 3.37 / (1.04 + 3.0 * log(M_PI * m)), wfm = 0.5;
    if (!(wpm < fpm && fpm < wfm)) {
        return 1; /* m too small for R(n) to separate anything (m < 4) */
    }
    if (rn <= sqrt(wpm * fpm)) {
        return 2;
    }
    return rn <= sqrt(fpm * wfm) ? 1 : 0;
}

int nid_uses_b1(const nid_series_t *ser)
{
    return ser->n_points < NID_MIN_POINTS;
}

int nid_needs_mvar(const nid_series_t *ser, eng_stat_t s, uint64_t n_terms, uint64_t n_samples)
{
    const int over = s != ENG_ADEV && s != ENG_HDEV;
    double N = (double)(over ? n_samples : n_terms);
    return nid_uses_b1(ser) && isfinite(ser->b1) && N >= 2.0 && nid_b1_mu(ser->b1, N) == -2;
}

int nid_alpha(const nid_series_t *ser, eng_stat_t s, uint64_t n_terms, uint64_t n_samples,
              int phase, nid_method_t *method)
{
    const int hadamard = s == ENG_HDEV || s == ENG_OHDEV;
    const int dmax = hadamard ? 3 : 2;
    *method = NID_NONE;
    if (!nid_uses_b1(ser)) {
        int a = nid_lag1_alpha(ser->r1, dmax, phase, NULL);
        if (a != 99) {
            *method = NID_LAG1;
            return clamp_alpha(a, s);
        }
    }
    const int over = s != ENG_ADEV && s != ENG_HDEV;
    double N = (double)(over ? n_samples : n_terms);
    if (isfinite(ser->b1) && N >= 2.0) {
        int mu = nid_b1_mu(ser->b1, N);
        *method = NID_B1;
        if (mu > -2) {
            return clamp_alpha(-1 - mu, s); /* mu 2, 1, 0, -1 -> alpha -3, -2, -1, 0 */
        }
        if (isfinite(ser->mvar) && ser->avar > 0.0) {
            *method = NID_B1_RN;
            return nid_rn_alpha(ser->mvar / ser->avar, (double)ser->m);
        }
        return 1;
    }
    return 0;
}
