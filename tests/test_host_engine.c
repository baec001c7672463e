/* The host engine (host/stats/engine.c) against a direct evaluation of the textbook formulas on an
 * in-memory record, and against the library's octave cascade (the MCU code) for adev and hdev. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/engine.h"
#include "tg8a_octave.h"

/* ---- a direct reference: whole segments in memory, every sum exact in 128 bits ---- */

typedef struct {
    const int32_t *c;
    size_t L;
} seg_ref_t;

static int64_t *phase_of(const seg_ref_t *s)
{
    int64_t *x = malloc((s->L + 1) * sizeof *x);
    x[0] = 0;
    for (size_t i = 0; i < s->L; i++) {
        x[i + 1] = x[i] + s->c[i];
    }
    return x;
}

/* Sums of squared differences and term counts of one statistic over all segments. mdev: the
 * inner sums come from the second integral of the phase (a formula the engine does not use). */
static void reference(const seg_ref_t *segs, size_t n_seg, eng_stat_t st, uint64_t m,
                      long double *sum, uint64_t *terms)
{
    *sum = 0.0L;
    *terms = 0;
    for (size_t g = 0; g < n_seg; g++) {
        const size_t L = segs[g].L, N = L + 1;
        int64_t *x = phase_of(&segs[g]);
        s128_t acc = 0;
        uint64_t n = 0;
        switch (st) {
        case ENG_ADEV:
        case ENG_OADEV:
            for (size_t i = 0; i + 2 * m <= L; i += (st == ENG_ADEV ? m : 1)) {
                s128_t d = (s128_t)x[i + 2 * m] - 2 * (s128_t)x[i + m] + x[i];
                acc += d * d;
                n++;
            }
            break;
        case ENG_HDEV:
        case ENG_OHDEV:
            for (size_t i = 0; i + 3 * m <= L; i += (st == ENG_HDEV ? m : 1)) {
                s128_t d = (s128_t)x[i + 3 * m] - 3 * (s128_t)x[i + 2 * m] +
                           3 * (s128_t)x[i + m] - x[i];
                acc += d * d;
                n++;
            }
            break;
        case ENG_MDEV:
        case ENG_TDEV: {
            s128_t *P = malloc((N + 1) * sizeof *P);
            P[0] = 0;
            for (size_t i = 0; i < N; i++) {
                P[i + 1] = P[i] + x[i];
            }
            for (size_t j = 0; j + 3 * m <= N; j++) {
                s128_t S = (P[j + 3 * m] - P[j + 2 * m]) - 2 * (P[j + 2 * m] - P[j + m]) +
                           (P[j + m] - P[j]);
                acc += S * S;
                n++;
            }
            free(P);
            break;
        }
        case ENG_TOTDEV: {
            if (L < 2 || 2 * m > L) {
                break;
            }
            /* the extended sequence of SP 1065: N-2 reflected points on each side */
            size_t E = 3 * N - 4;
            int64_t *xs = malloc(E * sizeof *xs);
            for (size_t j = 1; j <= N - 2; j++) {
                xs[N - 2 - j] = 2 * x[0] - x[j];
                xs[2 * N - 2 + j - 1] = 2 * x[N - 1] - x[N - 1 - j];
            }
            for (size_t i = 0; i < N; i++) {
                xs[N - 2 + i] = x[i];
            }
            for (size_t i = 1; i + 1 < N; i++) {
                size_t k = N - 2 + i;
                s128_t d = (s128_t)xs[k - m] - 2 * (s128_t)xs[k] + xs[k + m];
                acc += d * d;
                n++;
            }
            free(xs);
            break;
        }
        default:
            break;
        }
        *sum += (long double)acc;
        *terms += n;
        free(x);
    }
}

static double ref_dev(const seg_ref_t *segs, size_t n_seg, eng_stat_t st, uint64_t m,
                      double scale, double tau0, uint64_t *terms)
{
    long double sum;
    reference(segs, n_seg, st, m, &sum, terms);
    if (*terms == 0) {
        return NAN;
    }
    long double md = (long double)m, n = (long double)*terms, var;
    switch (st) {
    case ENG_HDEV:
    case ENG_OHDEV:
        var = sum / (6 * md * md * n);
        break;
    case ENG_MDEV:
    case ENG_TDEV:
        var = sum / (2 * md * md * md * md * n);
        if (st == ENG_TDEV) {
            var *= md * md * (long double)tau0 * (long double)tau0 / 3;
        }
        break;
    default:
        var = sum / (2 * md * md * n);
    }
    return (double)sqrtl(var) * scale;
}

/* ---- fixtures ---- */

static uint64_t rng_state = 88172645463325252ull;

static uint64_t xorshift(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

/* Counts with a random walk in them (so long-m terms are not all alike) in [-span, span]. */
static void fill(int32_t *c, size_t n, int32_t span)
{
    int64_t walk = 0;
    for (size_t i = 0; i < n; i++) {
        walk += (int64_t)(xorshift() % 7) - 3;
        int64_t v = (int64_t)(xorshift() % (2 * (uint64_t)span + 1)) - span + walk;
        if (v > span) {
            v = span;
        }
        if (v < -span) {
            v = -span;
        }
        c[i] = (int32_t)v;
    }
}

static void feed(eng_t *e, const seg_ref_t *segs, size_t n_seg)
{
    char msg[256];
    for (size_t g = 0; g < n_seg; g++) {
        if (g > 0) {
            if (g % 2) {
                eng_invalid(e);
            } else {
                eng_gap(e);
            }
        }
        for (size_t i = 0; i < segs[g].L; i++) {
            assert_int_equal(eng_add(e, segs[g].c[i], msg, sizeof msg), 0);
        }
    }
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

static void compare_all(const seg_ref_t *segs, size_t n_seg, const uint64_t *ms, size_t n_m,
                        double scale, double tau0)
{
    eng_t e;
    char msg[256];
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), scale, tau0, msg, sizeof msg), 0);
    feed(&e, segs, n_seg);
    for (size_t k = 0; k < n_m; k++) {
        eng_point_t p[ENG_NSTATS];
        assert_int_equal(eng_compute(&e, ms[k], ENG_ALL, p, msg, sizeof msg), 0);
        for (unsigned s = 0; s < ENG_NSTATS; s++) {
            uint64_t terms;
            double want = ref_dev(segs, n_seg, (eng_stat_t)s, ms[k], scale, tau0, &terms);
            if (p[s].n_terms != terms) {
                print_error("%s m=%llu: %llu terms, reference %llu\n", eng_stat_name(s),
                            (unsigned long long)ms[k], (unsigned long long)p[s].n_terms,
                            (unsigned long long)terms);
            }
            assert_true(p[s].n_terms == terms);
            assert_true(p[s].n_terms == eng_terms(&e, (eng_stat_t)s, ms[k]));
            if (terms == 0) {
                assert_int_equal(p[s].status, ENG_NODATA);
                continue;
            }
            assert_int_equal(p[s].status, ENG_OK);
            /* both sides divide the same exact integer sum: only the final long double
             * operations and the conversion to double differ */
            assert_close(p[s].dev, want, 0.0, 1e-15);
            assert_close(p[s].tau, (double)ms[k] * tau0, 0.0, 1e-15);
        }
    }
    eng_close(&e);
}

/* Three segments that start off page boundaries and span several pages, m up to the largest
 * with terms, so cursors cross pages forward and totdev's cursor walks back across them. */
static void matches_reference_across_pages(void **state)
{
    (void)state;
    static int32_t a[9000], b[1], c[5000];
    fill(a, 9000, 1000);
    fill(b, 1, 1000);
    fill(c, 5000, 1000);
    const seg_ref_t segs[3] = {{a, 9000}, {b, 1}, {c, 5000}};
    const uint64_t ms[] = {1, 2, 3, 7, 64, 100, 1000, 1499, 1500, 1501, 1667, 2048,
                           2500, 2999, 3000, 3001, 4096, 4500, 4501, 9000};
    compare_all(segs, 3, ms, sizeof ms / sizeof ms[0], 0.25, 0.01);
}

/* Full-range counts: the phase wraps mod 2^64 many times, the differences must stay exact. */
static void full_range_counts_stay_exact(void **state)
{
    (void)state;
    static int32_t a[3000];
    for (size_t i = 0; i < 3000; i++) {
        a[i] = (xorshift() & 1) ? INT32_MAX - (int32_t)(xorshift() % 3)
                                : INT32_MIN + (int32_t)(xorshift() % 3);
    }
    const seg_ref_t segs[1] = {{a, 3000}};
    const uint64_t ms[] = {1, 2, 5, 333, 999, 1000, 1001, 1500};
    compare_all(segs, 1, ms, sizeof ms / sizeof ms[0], 1.0, 1.0);
}

/* Term counts at the edges: each statistic's first m without a term, for several lengths. */
static void term_counts_at_the_edges(void **state)
{
    (void)state;
    static int32_t a[64];
    fill(a, 64, 50);
    for (size_t L = 2; L <= 13; L++) {
        const seg_ref_t segs[2] = {{a, L}, {a + 20, L + 3}};
        const uint64_t ms[] = {1, 2, 3, 4, 5, 6, 7, 8};
        compare_all(segs, 2, ms, 8, 1.0, 1.0);
    }
}

/* The library cascade (MCU code) and the engine see the same counts: the exact integer sums of
 * non-overlapped adev and hdev at every octave must be identical, and so the deviations. */
static void library_and_engine_agree_at_octaves(void **state)
{
    (void)state;
    static int32_t a[20000];
    fill(a, 20000, 30000);
    tg8a_oct_t oct;
    tg8a_oct_cfg_t cfg = {0.5, 0.002, 0, 0};
    assert_int_equal(tg8a_oct_init(&oct, &cfg), TG8A_OK);
    eng_t e;
    char msg[256];
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), 0.5, 0.002, msg, sizeof msg), 0);
    /* segments of 7000, 12, 10000 and 988 samples, split by an invalid sample and gaps */
    const size_t cut[4] = {7000, 7012, 17012, 20000};
    size_t at = 0;
    for (size_t g = 0; g < 4; g++) {
        if (g == 1) {
            eng_invalid(&e);
            assert_int_equal(tg8a_oct_add_invalid(&oct), TG8A_OK);
        } else if (g > 1) {
            eng_gap(&e);
            assert_int_equal(tg8a_oct_gap(&oct), TG8A_OK);
        }
        for (; at < cut[g]; at++) {
            assert_int_equal(eng_add(&e, a[at], msg, sizeof msg), 0);
            assert_int_equal(tg8a_oct_add(&oct, a[at]), TG8A_OK);
        }
    }
    assert_int_equal(eng_finish(&e, msg, sizeof msg), 0);
    assert_int_equal(eng_n_segments(&e), 4);
    assert_int_equal(eng_n_invalid(&e), 1);
    unsigned checked = 0;
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS && ((uint64_t)1 << k) <= 10000; k++) {
        uint64_t m = (uint64_t)1 << k;
        eng_point_t p[ENG_NSTATS];
        assert_int_equal(eng_compute(&e, m, ENG_BIT(ENG_ADEV) | ENG_BIT(ENG_HDEV), p, msg,
                                     sizeof msg),
                         0);
        const tg8a_oct_estimator_t est[2] = {TG8A_EST_AVAR, TG8A_EST_HVAR};
        const eng_stat_t st[2] = {ENG_ADEV, ENG_HDEV};
        for (int i = 0; i < 2; i++) {
            tg8a_u96_t raw;
            uint32_t n;
            tg8a_status_t rs = tg8a_oct_raw(&oct, k, est[i], &raw, &n);
            assert_int_equal(rs, TG8A_OK);
            assert_true((uint64_t)n == p[st[i]].n_terms);
            u128_t lib = (u128_t)raw.w[0] | (u128_t)raw.w[1] << 32 | (u128_t)raw.w[2] << 64;
            assert_true(lib == p[st[i]].sum.lo && p[st[i]].sum.hi == 0);
            if (n == 0) {
                assert_int_equal(p[st[i]].status, ENG_NODATA);
                continue;
            }
            tg8a_oct_point_t pt;
            assert_int_equal(tg8a_oct_get(&oct, k, est[i], &pt), TG8A_OK);
            /* same integer sum; the library divides in double (and converts 96 bits with at
             * most 2 ulp), the engine in long double */
            assert_close(pt.dev, p[st[i]].dev, 0.0, 4e-16);
            checked++;
        }
    }
    assert_true(checked >= 20); /* adev at 2^0..2^12 and hdev at 2^0..2^11 at least */
    eng_close(&e);
}

static void accumulators_carry_and_detect_overflow(void **state)
{
    (void)state;
    const u128_t max = ~(u128_t)0;
    unsigned ovf = 0;
    eng_u192_t acc = {max - 10, 0};
    eng_add_sq(&acc, 3, &ovf, 4u); /* 9 still fits in the low 128 bits */
    assert_true(acc.lo == max - 1 && acc.hi == 0);
    eng_add_sq(&acc, -2, &ovf, 4u); /* 4 carries: 2^128 + 2 */
    assert_true(acc.lo == 2 && acc.hi == 1);
    assert_int_equal(ovf, 0);
    assert_close((double)eng_u192_value(&acc), ldexp(1.0, 128), 0.0, 1e-30);
    /* at the very top of 192 bits: flagged, and the sum keeps its exact value */
    acc.lo = max - 1;
    acc.hi = UINT64_MAX;
    eng_add_sq(&acc, 2, &ovf, 4u);
    assert_int_equal(ovf, 4);
    assert_true(acc.lo == max - 1 && acc.hi == UINT64_MAX);
    /* adding sums: a carry out of the low half, and an overflow of the high one */
    ovf = 0;
    eng_u192_t a = {max, 5}, b = {1, 7};
    eng_add_u192(&a, &b, &ovf, 1u);
    assert_true(a.lo == 0 && a.hi == 13 && ovf == 0);
    eng_u192_t c = {0, UINT64_MAX}, d = {0, 1};
    eng_add_u192(&c, &d, &ovf, 1u);
    assert_int_equal(ovf, 1);
    assert_true(c.hi == UINT64_MAX);
    ovf = 0;
    eng_u192_t e = {max, UINT64_MAX}, f = {1, 0}; /* only the carry overflows */
    eng_add_u192(&e, &f, &ovf, 2u);
    assert_int_equal(ovf, 2);
    /* the largest square, (2^63 - 1)^2, is exact */
    acc.lo = 0;
    acc.hi = 0;
    ovf = 0;
    eng_add_sq(&acc, INT64_MAX, &ovf, 1u);
    assert_int_equal(ovf, 0);
    assert_true(acc.lo == (u128_t)INT64_MAX * (u128_t)INT64_MAX);
}

static void mdev_sums_continue_in_long_double(void **state)
{
    (void)state;
    eng_s2_t a;
    memset(&a, 0, sizeof a);
    /* 2^63 squared is 2^126: five of them pass 2^128 and stay exact in 192 bits */
    for (int i = 0; i < 5; i++) {
        eng_add_s2(&a, (i % 2) ? -((s128_t)1 << 63) : ((s128_t)1 << 63));
    }
    assert_close((double)eng_s2_value(&a), 5.0 * ldexp(1.0, 126), 0.0, 1e-18);
    assert_true(a.exact.hi == 1 && a.exact.lo == (u128_t)1 << 126 && a.spill == 0.0L);
    /* a magnitude beyond 2^64 goes to long double directly */
    eng_add_s2(&a, (s128_t)1 << 80);
    assert_close((double)eng_s2_value(&a), 5.0 * ldexp(1.0, 126) + ldexp(1.0, 160), 0.0,
                 1e-15);
    /* small values stay exact */
    memset(&a, 0, sizeof a);
    eng_add_s2(&a, -3);
    eng_add_s2(&a, 4);
    assert_true(a.exact.lo == 25 && a.exact.hi == 0 && a.spill == 0.0L);
}

static void names_and_bad_arguments(void **state)
{
    (void)state;
    eng_stat_t s;
    for (unsigned i = 0; i < ENG_NSTATS; i++) {
        assert_int_equal(eng_stat_parse(eng_stat_name((eng_stat_t)i), &s), 0);
        assert_int_equal(s, i);
    }
    assert_int_equal(eng_stat_parse("avar", &s), -1);
    eng_t e;
    char msg[256];
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), 0.0, 1.0, msg, sizeof msg), -1);
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), 1.0, NAN, msg, sizeof msg), -1);
    assert_int_equal(eng_open(&e, "/nonexistent-tg8a-dir", 1.0, 1.0, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "/nonexistent-tg8a-dir"));
    /* m = 0 has no terms; a compute before finish is refused */
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), 1.0, 1.0, msg, sizeof msg), 0);
    eng_point_t p[ENG_NSTATS];
    assert_int_equal(eng_compute(&e, 1, ENG_ALL, p, msg, sizeof msg), -1);
    for (int i = 0; i < 10; i++) {
        assert_int_equal(eng_add(&e, i * i, msg, sizeof msg), 0);
    }
    assert_int_equal(eng_finish(&e, msg, sizeof msg), 0);
    assert_int_equal(eng_compute(&e, 0, ENG_ALL, p, msg, sizeof msg), 0);
    for (unsigned i = 0; i < ENG_NSTATS; i++) {
        assert_int_equal(p[i].status, ENG_NODATA);
        assert_true(p[i].n_terms == 0);
    }
    eng_close(&e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_reference_across_pages),
        cmocka_unit_test(full_range_counts_stay_exact),
        cmocka_unit_test(term_counts_at_the_edges),
        cmocka_unit_test(library_and_engine_agree_at_octaves),
        cmocka_unit_test(accumulators_carry_and_detect_overflow),
        cmocka_unit_test(mdev_sums_continue_in_long_double),
        cmocka_unit_test(names_and_bad_arguments),
    };
    return cmocka_run_group_tests_name("host_engine_" TG8A_VARIANT, tests, NULL, NULL);
}
