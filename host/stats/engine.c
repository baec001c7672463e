/* Exact deviation engine over a spooled record; the algorithm is described in engine.h. */
#include "stats/engine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const stat_names[ENG_NSTATS] = {"adev", "oadev", "mdev", "tdev",
                                                   "hdev", "ohdev", "totdev"};

/* Largest m any function accepts: 3m and 4m stay far from the uint64 range. */
#define ENG_M_MAX ((uint64_t)1 << 62)

const char *eng_stat_name(eng_stat_t s)
{
    return (unsigned)s < ENG_NSTATS ? stat_names[s] : "?";
}

int eng_stat_parse(const char *name, eng_stat_t *out)
{
    for (unsigned i = 0; i < ENG_NSTATS; i++) {
        if (strcmp(name, stat_names[i]) == 0) {
            *out = (eng_stat_t)i;
            return 0;
        }
    }
    return -1;
}

int eng_open(eng_t *e, const char *tmpdir, double scale, double tau0, char *msg, size_t msglen)
{
    memset(e, 0, sizeof *e);
    e->spool.fd = -1;
    if (!(scale > 0.0) || !isfinite(scale) || !(tau0 > 0.0) || !isfinite(tau0)) {
        snprintf(msg, msglen, "the scale and tau0 must be positive and finite");
        return -1;
    }
    e->scale = scale;
    e->tau0 = tau0;
    for (unsigned i = 0; i < ENG_SLOTS; i++) {
        e->slot[i].page = UINT64_MAX;
    }
    e->wbuf = malloc(ENG_PAGE * sizeof *e->wbuf);
    if (e->wbuf == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    if (spool_create(&e->spool, tmpdir, msg, msglen) != 0) {
        free(e->wbuf);
        e->wbuf = NULL;
        return -1;
    }
    return 0;
}

static int grow(void **p, size_t *cap, size_t size)
{
    size_t n = *cap ? 2 * *cap : 64;
    void *q = realloc(*p, n * size);
    if (q == NULL) {
        return -1;
    }
    *p = q;
    *cap = n;
    return 0;
}

int eng_add(eng_t *e, int32_t c, char *msg, size_t msglen)
{
    if (e->finished) {
        snprintf(msg, msglen, "internal: sample added after the end");
        return -1;
    }
    if (!e->seg_open) {
        if (e->n_seg == e->cap_seg && grow((void **)&e->seg, &e->cap_seg, sizeof *e->seg) != 0) {
            snprintf(msg, msglen, "out of memory (segment list)");
            return -1;
        }
        e->seg[e->n_seg].start = e->total;
        e->seg[e->n_seg].len = 0;
        e->n_seg++;
        e->seg_open = 1;
    }
    if (e->total % ENG_PAGE == 0) {
        if (e->n_ckpt == e->cap_ckpt &&
            grow((void **)&e->ckpt, &e->cap_ckpt, sizeof *e->ckpt) != 0) {
            snprintf(msg, msglen, "out of memory (checkpoints)");
            return -1;
        }
        e->ckpt[e->n_ckpt++] = e->x;
    }
    e->wbuf[e->wlen++] = c;
    if (e->wlen == ENG_PAGE) {
        if (spool_write(&e->spool, e->wbuf, e->wlen * sizeof *e->wbuf, msg, msglen) != 0) {
            return -1;
        }
        e->wlen = 0;
    }
    e->x += (uint64_t)(int64_t)c;
    e->total++;
    e->seg[e->n_seg - 1].len++;
    uint64_t a = c < 0 ? (uint64_t)(-(int64_t)c) : (uint64_t)c;
    if (a > e->maxabs) {
        e->maxabs = a;
    }
    return 0;
}

void eng_gap(eng_t *e)
{
    e->seg_open = 0;
}

void eng_invalid(eng_t *e)
{
    e->n_invalid++;
    e->seg_open = 0;
}

int eng_finish(eng_t *e, char *msg, size_t msglen)
{
    if (e->finished) {
        return 0;
    }
    if (e->wlen > 0 &&
        spool_write(&e->spool, e->wbuf, e->wlen * sizeof *e->wbuf, msg, msglen) != 0) {
        return -1;
    }
    e->wlen = 0;
    if (spool_flush(&e->spool, msg, msglen) != 0) {
        return -1;
    }
    /* the page that starts at the end of the record holds only X[total] */
    if (e->total % ENG_PAGE == 0) {
        if (e->n_ckpt == e->cap_ckpt &&
            grow((void **)&e->ckpt, &e->cap_ckpt, sizeof *e->ckpt) != 0) {
            snprintf(msg, msglen, "out of memory (checkpoints)");
            return -1;
        }
        e->ckpt[e->n_ckpt++] = e->x;
    }
    free(e->wbuf);
    e->wbuf = NULL;
    e->rbuf = malloc(ENG_PAGE * sizeof *e->rbuf);
    if (e->rbuf == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    for (unsigned i = 0; i < ENG_SLOTS; i++) {
        e->slot[i].x = malloc((ENG_PAGE + 1) * sizeof *e->slot[i].x);
        if (e->slot[i].x == NULL) {
            snprintf(msg, msglen, "out of memory");
            return -1;
        }
    }
    e->seg_open = 0;
    e->finished = 1;
    return 0;
}

/* ---- page cache and cursors ---------------------------------------------------------------- */

static eng_slot_t *page_get(eng_t *e, uint64_t p)
{
    eng_slot_t *victim = NULL;
    for (unsigned i = 0; i < ENG_SLOTS; i++) {
        eng_slot_t *s = &e->slot[i];
        if (s->page == p) {
            s->tick = ++e->tick;
            return s;
        }
        if (s->pins == 0 && (victim == NULL || s->tick < victim->tick)) {
            victim = s;
        }
    }
    /* ENG_SLOTS > ENG_CURSORS, so an unpinned slot always exists */
    uint64_t base = p * ENG_PAGE;
    uint64_t cnt = e->total - base;
    if (cnt > ENG_PAGE) {
        cnt = ENG_PAGE;
    }
    if (cnt > 0 && spool_pread(&e->spool, e->rbuf, (size_t)cnt * sizeof *e->rbuf,
                               base * sizeof *e->rbuf, e->io_msg, sizeof e->io_msg) != 0) {
        e->io_error = 1;
        memset(e->rbuf, 0, ENG_PAGE * sizeof *e->rbuf);
    }
    uint64_t *x = victim->x;
    x[0] = e->ckpt[p];
    for (uint64_t i = 0; i < cnt; i++) {
        x[i + 1] = x[i] + (uint64_t)(int64_t)e->rbuf[i];
    }
    victim->page = p;
    victim->base = base;
    victim->lim = (uint32_t)(p == e->total / ENG_PAGE ? cnt + 1 : cnt);
    victim->tick = ++e->tick;
    e->page_loads++;
    return victim;
}

static void cur_load(eng_t *e, eng_cursor_t *c, uint64_t j)
{
    if (c->slot != NULL) {
        c->slot->pins--;
    }
    if (j > e->total) {
        /* a bug, never data: keep running on the last page and fail the computation */
        e->io_error = 1;
        snprintf(e->io_msg, sizeof e->io_msg, "internal: phase index %llu beyond the record",
                 (unsigned long long)j);
        j = e->total;
    }
    eng_slot_t *s = page_get(e, j / ENG_PAGE);
    s->pins++;
    c->slot = s;
    c->base = s->base;
    c->lim = s->lim;
    c->x = s->x;
}

/* Pointer to X[j] and how many consecutive X values follow it in the page (including X[j]). */
static inline const uint64_t *cur_at(eng_t *e, eng_cursor_t *c, uint64_t j, uint64_t *avail)
{
    uint64_t d = j - c->base; /* wraps to a huge value when j < base: reload */
    if (c->slot == NULL || d >= c->lim) {
        cur_load(e, c, j);
        d = j - c->base;
        if (d >= c->lim) { /* only after the internal error above */
            d = c->lim - 1u;
        }
    }
    *avail = c->lim - d;
    return c->x + d;
}

static inline uint64_t cur_x(eng_t *e, eng_cursor_t *c, uint64_t j)
{
    uint64_t avail;
    return *cur_at(e, c, j, &avail);
}

static void cursors_release(eng_t *e)
{
    for (unsigned i = 0; i < ENG_CURSORS; i++) {
        if (e->cur[i].slot != NULL) {
            e->cur[i].slot->pins--;
            e->cur[i].slot = NULL;
        }
    }
}

static inline uint64_t min64(uint64_t a, uint64_t b)
{
    return a < b ? a : b;
}

/* ---- accumulation ---------------------------------------------------------------------------- */

typedef struct {
    eng_u192_t s[ENG_NSTATS]; /* exact sums of squares (adev oadev hdev ohdev totdev) */
    eng_s2_t md;          /* mdev */
    unsigned ovf;         /* stats whose sum overflowed */
} acc_t;


static inline void add_s2(acc_t *A, s128_t S)
{
    eng_add_s2(&A->md, S);
}

typedef struct {
    unsigned mask;
    int d2, adev, hdev, ohdev, md;
    uint64_t m;
    uint64_t cd; /* countdown to the next non-overlapped term */
    s128_t S;    /* mdev running inner sum */
    eng_u192_t seg_d2; /* this segment's sum of D^2 (oadev, and totdev's middle) */
    unsigned seg_ovf;
} pass_t;

/* n in [n0, n1): X[n], X[n+m], X[n+2m], X[n+3m] all inside the segment. */
static void loop4(eng_t *e, uint64_t a, uint64_t n0, uint64_t n1, pass_t *P, acc_t *A)
{
    const uint64_t m = P->m;
    uint64_t n = n0;
    while (n < n1) {
        uint64_t v0, v1, v2, v3;
        const uint64_t *p0 = cur_at(e, &e->cur[0], a + n, &v0);
        const uint64_t *p1 = cur_at(e, &e->cur[1], a + n + m, &v1);
        const uint64_t *p2 = cur_at(e, &e->cur[2], a + n + 2 * m, &v2);
        const uint64_t *p3 = cur_at(e, &e->cur[3], a + n + 3 * m, &v3);
        uint64_t run = min64(min64(n1 - n, v0), min64(min64(v1, v2), v3));
        for (uint64_t i = 0; i < run; i++) {
            uint64_t x0 = p0[i], x1 = p1[i], x2 = p2[i], x3 = p3[i];
            int64_t d = (int64_t)(x2 - 2u * x1 + x0);
            int64_t h = (int64_t)(x3 - 3u * x2 + 3u * x1 - x0);
            if (P->d2) {
                eng_add_sq(&P->seg_d2, d, &P->seg_ovf, ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV));
            }
            if (P->ohdev) {
                eng_add_sq(&A->s[ENG_OHDEV], h, &A->ovf, ENG_BIT(ENG_OHDEV));
            }
            if (P->cd == 0) {
                if (P->adev) {
                    eng_add_sq(&A->s[ENG_ADEV], d, &A->ovf, ENG_BIT(ENG_ADEV));
                }
                if (P->hdev) {
                    eng_add_sq(&A->s[ENG_HDEV], h, &A->ovf, ENG_BIT(ENG_HDEV));
                }
                P->cd = m;
            }
            P->cd--;
            if (P->md) {
                add_s2(A, P->S);
                P->S += h; /* S_{n+1} = S_n + D_{n+m} - D_n */
            }
        }
        n += run;
    }
}

/* n in [n0, n1): X[n], X[n+m], X[n+2m] inside the segment (Allan terms only). */
static void loop3(eng_t *e, uint64_t a, uint64_t n0, uint64_t n1, pass_t *P, acc_t *A)
{
    const uint64_t m = P->m;
    uint64_t n = n0;
    while (n < n1) {
        uint64_t v0, v1, v2;
        const uint64_t *p0 = cur_at(e, &e->cur[0], a + n, &v0);
        const uint64_t *p1 = cur_at(e, &e->cur[1], a + n + m, &v1);
        const uint64_t *p2 = cur_at(e, &e->cur[2], a + n + 2 * m, &v2);
        uint64_t run = min64(min64(n1 - n, v0), min64(v1, v2));
        for (uint64_t i = 0; i < run; i++) {
            int64_t d = (int64_t)(p2[i] - 2u * p1[i] + p0[i]);
            if (P->d2) {
                eng_add_sq(&P->seg_d2, d, &P->seg_ovf, ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV));
            }
            if (P->cd == 0) {
                if (P->adev) {
                    eng_add_sq(&A->s[ENG_ADEV], d, &A->ovf, ENG_BIT(ENG_ADEV));
                }
                P->cd = m;
            }
            P->cd--;
        }
        n += run;
    }
}

/* Sum of D_i for i in [0, m): the first inner sum of mdev. */
static s128_t first_inner_sum(eng_t *e, uint64_t a, uint64_t m)
{
    s128_t S = 0;
    uint64_t n = 0;
    while (n < m) {
        uint64_t v0, v1, v2;
        const uint64_t *p0 = cur_at(e, &e->cur[0], a + n, &v0);
        const uint64_t *p1 = cur_at(e, &e->cur[1], a + n + m, &v1);
        const uint64_t *p2 = cur_at(e, &e->cur[2], a + n + 2 * m, &v2);
        uint64_t run = min64(min64(m - n, v0), min64(v1, v2));
        for (uint64_t i = 0; i < run; i++) {
            S += (int64_t)(p2[i] - 2u * p1[i] + p0[i]);
        }
        n += run;
    }
    return S;
}

/* Only non-overlapped terms: jump m at a time. */
static void strided(eng_t *e, uint64_t a, uint64_t L, pass_t *P, acc_t *A)
{
    const uint64_t m = P->m;
    for (uint64_t n = 0; n + 2 * m <= L; n += m) {
        uint64_t x0 = cur_x(e, &e->cur[0], a + n);
        uint64_t x1 = cur_x(e, &e->cur[1], a + n + m);
        uint64_t x2 = cur_x(e, &e->cur[2], a + n + 2 * m);
        int64_t d = (int64_t)(x2 - 2u * x1 + x0);
        if (P->adev) {
            eng_add_sq(&A->s[ENG_ADEV], d, &A->ovf, ENG_BIT(ENG_ADEV));
        }
        if (P->hdev && n + 3 * m <= L) {
            uint64_t x3 = cur_x(e, &e->cur[3], a + n + 3 * m);
            int64_t h = (int64_t)(x3 - 3u * x2 + 3u * x1 - x0);
            eng_add_sq(&A->s[ENG_HDEV], h, &A->ovf, ENG_BIT(ENG_HDEV));
        }
    }
}

/* totdev's reflected terms at both ends of a segment (i = 1..m-1 and i = L-m+1..L-1; the middle
 * ones are D_n). Phase reflection: x*[-j] = 2 x[0] - x[j], x*[L+j] = 2 x[L] - x[L-j]. */
static eng_u192_t totdev_edges(eng_t *e, uint64_t a, uint64_t L, uint64_t m, unsigned *ovf)
{
    eng_u192_t s = {0, 0};
    if (m < 2) {
        return s;
    }
    uint64_t x0 = cur_x(e, &e->cur[0], a);
    for (uint64_t i = 1; i < m; i++) {
        uint64_t xr = cur_x(e, &e->cur[4], a + m - i); /* walks backward */
        uint64_t xi = cur_x(e, &e->cur[0], a + i);
        uint64_t xim = cur_x(e, &e->cur[1], a + i + m);
        eng_add_sq(&s, (int64_t)(2u * x0 - xr - 2u * xi + xim), ovf, ENG_BIT(ENG_TOTDEV));
    }
    uint64_t xL = cur_x(e, &e->cur[2], a + L);
    for (uint64_t i = L - m + 1; i < L; i++) {
        uint64_t xi_m = cur_x(e, &e->cur[0], a + i - m);
        uint64_t xi = cur_x(e, &e->cur[1], a + i);
        uint64_t xr = cur_x(e, &e->cur[4], a + 2 * L - i - m); /* walks backward */
        eng_add_sq(&s, (int64_t)(xi_m - 2u * xi + 2u * xL - xr), ovf, ENG_BIT(ENG_TOTDEV));
    }
    return s;
}

static void do_segment(eng_t *e, const eng_seg_t *g, pass_t *P, acc_t *A)
{
    const uint64_t L = g->len, a = g->start, m = P->m;
    if (L < 2 * m) {
        return; /* every statistic needs at least 2m samples (mdev 3m - 1 >= 2m) */
    }
    const unsigned over = ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_MDEV) | ENG_BIT(ENG_TDEV) |
                          ENG_BIT(ENG_OHDEV) | ENG_BIT(ENG_TOTDEV);
    P->cd = 0;
    if ((P->mask & over) == 0) {
        strided(e, a, L, P, A);
        return;
    }
    const unsigned need3 = ENG_BIT(ENG_HDEV) | ENG_BIT(ENG_OHDEV) | ENG_BIT(ENG_MDEV) |
                           ENG_BIT(ENG_TDEV);
    uint64_t nA = ((P->mask & need3) != 0 && L >= 3 * m) ? L - 3 * m + 1 : 0;
    int md = P->md && L + 1 >= 3 * m;
    int md_saved = P->md;
    P->md = md;
    P->S = md ? first_inner_sum(e, a, m) : 0;
    P->seg_d2.lo = 0;
    P->seg_d2.hi = 0;
    P->seg_ovf = 0;
    loop4(e, a, 0, nA, P, A);
    loop3(e, a, nA, L - 2 * m + 1, P, A);
    if (md) {
        add_s2(A, P->S); /* the last term, j = L - 3m + 1 */
    }
    P->md = md_saved;
    A->ovf |= P->seg_ovf;
    if (P->mask & ENG_BIT(ENG_OADEV)) {
        eng_add_u192(&A->s[ENG_OADEV], &P->seg_d2, &A->ovf, ENG_BIT(ENG_OADEV));
    }
    if ((P->mask & ENG_BIT(ENG_TOTDEV)) && L >= 2) {
        unsigned o = 0;
        eng_u192_t t = totdev_edges(e, a, L, m, &o);
        eng_add_u192(&t, &P->seg_d2, &o, ENG_BIT(ENG_TOTDEV));
        eng_add_u192(&A->s[ENG_TOTDEV], &t, &A->ovf, ENG_BIT(ENG_TOTDEV));
        A->ovf |= o;
    }
}

uint64_t eng_seg_terms(eng_stat_t s, uint64_t m, uint64_t L)
{
    switch (s) {
    case ENG_ADEV:
        return L / m >= 2 ? L / m - 1 : 0;
    case ENG_OADEV:
        return L >= 2 * m ? L - 2 * m + 1 : 0;
    case ENG_HDEV:
        return L / m >= 3 ? L / m - 2 : 0;
    case ENG_OHDEV:
        return L >= 3 * m ? L - 3 * m + 1 : 0;
    case ENG_MDEV:
    case ENG_TDEV:
        return L + 1 >= 3 * m ? L + 2 - 3 * m : 0;
    case ENG_TOTDEV:
        return (L >= 2 && L >= 2 * m) ? L - 1 : 0;
    default:
        return 0;
    }
}

uint64_t eng_terms(const eng_t *e, eng_stat_t s, uint64_t m)
{
    if (m == 0 || m > ENG_M_MAX) {
        return 0;
    }
    uint64_t n = 0;
    for (size_t i = 0; i < e->n_seg; i++) {
        n += eng_seg_terms(s, m, e->seg[i].len);
    }
    return n;
}

int eng_compute(eng_t *e, uint64_t m, unsigned mask, eng_point_t out[ENG_NSTATS], char *msg,
                size_t msglen)
{
    mask &= ENG_ALL;
    if (!e->finished) {
        snprintf(msg, msglen, "internal: engine used before eng_finish");
        return -1;
    }
    acc_t A;
    memset(&A, 0, sizeof A);
    int ok_m = m >= 1 && m <= ENG_M_MAX;
    /* every difference is bounded by 4 m max|count| (the third difference of block sums); it
     * must fit in int64 for the wrapping phase arithmetic to be exact */
    int too_big = ok_m && (u128_t)e->maxabs * 4u * m > (u128_t)INT64_MAX;
    if (ok_m && !too_big && mask != 0) {
        pass_t P;
        memset(&P, 0, sizeof P);
        P.mask = mask;
        P.m = m;
        P.d2 = (mask & (ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV))) != 0;
        P.adev = (mask & ENG_BIT(ENG_ADEV)) != 0;
        P.hdev = (mask & ENG_BIT(ENG_HDEV)) != 0;
        P.ohdev = (mask & ENG_BIT(ENG_OHDEV)) != 0;
        P.md = (mask & (ENG_BIT(ENG_MDEV) | ENG_BIT(ENG_TDEV))) != 0;
        for (size_t i = 0; i < e->n_seg; i++) {
            do_segment(e, &e->seg[i], &P, &A);
        }
        cursors_release(e);
    }
    if (e->io_error) {
        snprintf(msg, msglen, "%s", e->io_msg);
        return -1;
    }
    const long double md = (long double)m;
    const long double sc2 = (long double)e->scale * (long double)e->scale;
    const long double tau = md * (long double)e->tau0;
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        if (!(mask & ENG_BIT(s))) {
            continue;
        }
        eng_point_t *p = &out[s];
        p->stat = (eng_stat_t)s;
        p->m = m;
        p->tau = (double)tau;
        p->var = 0.0;
        p->dev = 0.0;
        p->from_library = 0;
        p->edf = NAN;
        p->ci_lo = NAN;
        p->ci_hi = NAN;
        p->alpha = 0;
        p->alpha_method = 0;
        p->n_terms = ok_m ? eng_terms(e, (eng_stat_t)s, m) : 0;
        if (s == ENG_MDEV || s == ENG_TDEV) {
            p->sum.lo = 0;
            p->sum.hi = 0;
        } else {
            p->sum = A.s[s];
        }
        if (p->n_terms == 0) {
            p->status = ENG_NODATA;
            continue;
        }
        if (too_big || (A.ovf & ENG_BIT(s))) {
            p->status = ENG_OVERFLOW;
            continue;
        }
        long double n = (long double)p->n_terms;
        long double var;
        switch (s) {
        case ENG_HDEV:
        case ENG_OHDEV:
            var = eng_u192_value(&A.s[s]) / (6.0L * md * md * n) * sc2;
            break;
        case ENG_MDEV:
        case ENG_TDEV:
            var = eng_s2_value(&A.md) / (2.0L * md * md * md * md * n) * sc2;
            if (s == ENG_TDEV) {
                var = var * tau * tau / 3.0L;
            }
            break;
        default: /* adev, oadev, totdev */
            var = eng_u192_value(&A.s[s]) / (2.0L * md * md * n) * sc2;
            break;
        }
        p->var = (double)var;
        p->dev = (double)sqrtl(var);
        p->status = ENG_OK;
    }
    return 0;
}

int eng_read(eng_t *e, uint64_t start, int32_t *buf, size_t n, char *msg, size_t msglen)
{
    if (!e->finished || start > e->total || n > e->total - start) {
        snprintf(msg, msglen, "internal: counts %llu + %zu read beyond the record",
                 (unsigned long long)start, n);
        return -1;
    }
    if (n == 0) {
        return 0;
    }
    return spool_pread(&e->spool, buf, n * sizeof *buf, start * sizeof *buf, msg, msglen);
}

uint64_t eng_n_samples(const eng_t *e)
{
    return e->total;
}

uint64_t eng_n_invalid(const eng_t *e)
{
    return e->n_invalid;
}

uint64_t eng_n_segments(const eng_t *e)
{
    return e->n_seg;
}

const eng_seg_t *eng_segments(const eng_t *e, size_t *n)
{
    *n = e->n_seg;
    return e->seg;
}

void eng_close(eng_t *e)
{
    spool_close(&e->spool);
    free(e->wbuf);
    free(e->rbuf);
    free(e->ckpt);
    free(e->seg);
    for (unsigned i = 0; i < ENG_SLOTS; i++) {
        free(e->slot[i].x);
        e->slot[i].x = NULL;
    }
    e->wbuf = NULL;
    e->rbuf = NULL;
    e->ckpt = NULL;
    e->seg = NULL;
    e->n_seg = 0;
}
