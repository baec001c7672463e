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
} level_t;

typedef struct {
    int phase;
    int orders; /* difference orders accumulated: dmax + 1 (3 or 4) */
    int pass; /* 0 = A, 1 = B */
    uint64_t base;
    int top; /* highest level used */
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

/* ---- rate records, level by level ------------------------------------------------------------
 *
 * The same sums as block() and point_freq(), point for point and operation for operation (so
 * the same doubles, bit for bit), but a chunk of counts at a time and one level after the other:
 * the level-0 block sums of the chunk in an array, each level's points in one loop with the
 * sums in locals, the next level's points the pairwise sums of this one's (with the pending
 * half carried between chunks, as block() carries it). Only the integer parts can be exact in
 * any order; the doubles of pass B are added in the order of the points, as before. Used while
 * every block sum fits int64 (m below 2^32: |sum| < 2^31 m); the first few points of a series
 * (before its difference chain is full) and the B1 sums go through point_freq(). */

/* Pass A, no B1 sums: ia0 = sum z', ia1 = sum z' (2j - n + 1), exact (see point_freq). */
static void pts_a(level_t *l, const int64_t *y, size_t n)
{
    size_t i = 0;
    if (n > 0 && l->j == 0) {
        point_freq(l, 0, 0, y[0]);
        i = 1;
    }
    const s128_t iz0 = l->iz0;
    s128_t ia0 = l->ia0, ia1 = l->ia1;
    int64_t t2 = (int64_t)(2 * l->j) - (int64_t)l->n_seg + 1;
    l->j += n - i;
    for (; i < n; i++, t2 += 2) {
        s128_t zp = (s128_t)y[i] - iz0;
        ia0 += zp;
        ia1 += zp * t2;
    }
    l->ia0 = ia0;
    l->ia1 = ia1;
}

/* Pass B with a full difference chain of 3 or 4 (four = 1) orders: the sums in scalar locals
 * (the chain written out: GCC -O2 keeps a local array indexed in a loop in memory). */
#define NID_STEP(d)                                                                            \
    do {                                                                                       \
        double prev = h##d;                                                                    \
        s##d += w;                                                                             \
        ss##d += w * w;                                                                        \
        sp##d += prev * w;                                                                     \
        spp##d += prev + w;                                                                    \
        h##d = w;                                                                              \
        w = w - prev;                                                                          \
    } while (0)
#define NID_LOAD(d)                                                                            \
    double s##d = l->acc[d].s, ss##d = l->acc[d].ss, sp##d = l->acc[d].sp,                     \
           spp##d = l->acc[d].spp, h##d = l->hist[d]
#define NID_STORE(d)                                                                           \
    do {                                                                                       \
        l->acc[d].n += n;                                                                      \
        l->acc[d].np += n;                                                                     \
        l->acc[d].s = s##d;                                                                    \
        l->acc[d].ss = ss##d;                                                                  \
        l->acc[d].sp = sp##d;                                                                  \
        l->acc[d].spp = spp##d;                                                                \
        l->hist[d] = h##d;                                                                     \
    } while (0)

/* (always inlined: its two calls then have the chain's length constant, 1.9x faster) */
static inline __attribute__((always_inline)) void pts_b_full(level_t *l, const int64_t *y,
                                                             size_t n, const int four)
{
    NID_LOAD(0);
    NID_LOAD(1);
    NID_LOAD(2);
    NID_LOAD(3);
    const s128_t iz0 = l->iz0;
    const double dc0 = l->dc0, dc1 = l->dc1;
    int64_t t2 = (int64_t)(2 * l->j) - (int64_t)l->n_seg + 1;
    for (size_t i = 0; i < n; i++, t2 += 2) {
        s128_t zp = (s128_t)y[i] - iz0;
        double zd = (zp >= INT64_MIN && zp <= INT64_MAX) ? (double)(int64_t)zp : (double)ld_of(zp);
        double w = zd - (dc0 + dc1 * 0.5 * (double)t2);
        NID_STEP(0);
        NID_STEP(1);
        NID_STEP(2);
        if (four) {
            NID_STEP(3);
        }
    }
    NID_STORE(0);
    NID_STORE(1);
    NID_STORE(2);
    if (four) {
        NID_STORE(3);
    }
    l->j += n;
}

/* The points y[0 .. n) of level l in the current pass. */
static void level_points(const cascade_t *c, level_t *l, const int64_t *y, size_t n)
{
    if (c->pass == 0) {
        if (l->b1) {
            for (size_t i = 0; i < n; i++) {
                point_freq(l, 0, c->orders, y[i]);
            }
        } else {
            pts_a(l, y, n);
        }
        return;
    }
    size_t i = 0;
    for (; i < n && l->n_hist < c->orders; i++) {
        point_freq(l, 1, c->orders, y[i]);
    }
    if (i < n) {
        if (c->orders == 4) {
            pts_b_full(l, y + i, n - i, 1);
        } else {
            pts_b_full(l, y + i, n - i, 0);
        }
        l->n_hist = 4;
    }
}

/* feed() for rate records: ybuf holds 2 NID_CHUNK values. */
static void feed_rate(cascade_t *c, const int32_t *v, size_t n, int64_t *ybuf)
{
    const uint64_t b = c->base;
    int64_t *cur = ybuf, *nxt = ybuf + NID_CHUNK;
    size_t nc = 0;
    /* level 0: blocks of b counts, the partial block carried in c->cnt, c->sum */
    if (b == 1) {
        for (size_t i = 0; i < n; i++) {
            cur[i] = v[i];
        }
        nc = n;
    } else {
        int64_t sum = (int64_t)c->sum;
        uint64_t cnt = c->cnt;
        for (size_t i = 0; i < n; i++) {
            sum += v[i];
            if (++cnt == b) {
                cur[nc++] = sum;
                cnt = 0;
                sum = 0;
            }
        }
        c->sum = sum;
        c->cnt = cnt;
    }
    for (int k = 0; k <= c->top && nc > 0; k++) {
        level_t *l = &c->lv[k];
        if (l->wanted) {
            level_points(c, l, cur, nc);
        }
        if (k == c->top) {
            break;
        }
        /* the next level: pairs, the first of a pair possibly from the previous chunk */
        size_t nn = 0, i = 0;
        if (l->have_half) {
            nxt[nn++] = cur[0] + (int64_t)l->half;
            l->have_half = 0;
            i = 1;
        }
        for (; i + 1 < nc; i += 2) {
            nxt[nn++] = cur[i + 1] + cur[i];
        }
        if (i < nc) {
            l->half = cur[i];
            l->have_half = 1;
        }
        int64_t *t = cur;
        cur = nxt;
        nxt = t;
        nc = nn;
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

static int run_base(eng_t *e, cascade_t *c, int32_t *buf, int64_t *ybuf, uint64_t *done,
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
        for (int pass = 0; pass < 2; pass++) {
            c->pass = pass;
            seg_begin(c, L);
            for (uint64_t off = 0; off < L;) {
                size_t n = L - off > NID_CHUNK ? NID_CHUNK : (size_t)(L - off);
                if (eng_read(e, a + off, buf, n, msg, msglen) != 0) {
                    return -1;
                }
                if (ybuf != NULL) {
                    feed_rate(c, buf, n, ybuf);
                } else {
                    feed(c, buf, n);
                }
                off += n;
                *done += n;
                if (report) {
                    progress_report(&e->progress, "noise identification", *done, total);
                }
            }
            if (pass == 0) {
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
    int64_t *ybuf = u->rate ? malloc(2 * NID_CHUNK * sizeof *ybuf) : NULL;
    uint64_t done = 0;
    u->rc = -1;
    if (buf == NULL || (u->rate && ybuf == NULL)) {
        snprintf(u->msg, sizeof u->msg, "out of memory (noise identification)");
    } else {
        u->rc = run_base(u->e, u->c, buf, ybuf, &done, 0, 0, u->msg, sizeof u->msg);
    }
    free(buf);
    free(ybuf);
    return NULL;
}

int nid_run(eng_t *e, int phase, int dmax, const uint64_t *ms, size_t n_m, nid_series_t *out,
            char *msg, size_t msglen)
{
    uint64_t *base = malloc((n_m ? n_m : 1) * sizeof *base);
    int32_t *buf = malloc(NID_CHUNK * sizeof *buf);
    cascade_t *c = malloc(sizeof *c);
    int64_t *ybuf = phase ? NULL : malloc(2 * NID_CHUNK * sizeof *ybuf);
    int rc = -1;
    if (base == NULL || buf == NULL || c == NULL || (!phase && ybuf == NULL)) {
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
        }
    }
    const double scale = e->scale;
    uint64_t done = 0, total = 2 * eng_n_samples(e) * (uint64_t)n_base;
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
        int rc_lo = run_base(e, c, buf, fast ? ybuf : NULL, &done, total, 1, msg, msglen);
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
                o->n_points = l->acc[0].n;
                for (int d = 0; d < 4; d++) {
                    o->r1[d] = d < c->orders ? r1_of(&l->acc[d]) : (double)NAN;
                }
                o->b1 = o->avar = NAN;
                if (l->ny >= 2 && l->npair >= 1) {
                    double ny = (double)l->ny;
                    double s2 = (l->syy - l->sy * l->sy / ny) / (ny - 1.0);
                    double av = l->sdd / (2.0 * (double)l->npair);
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
    free(ybuf);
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
