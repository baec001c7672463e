/* The numeric building blocks: float -> count quantization (tg8a_quant), the freestanding math
 * helpers (tg8a_math) against libm, the exact 96-bit accumulators (tg8a_types.h, tg8a_wide.c)
 * against the host compiler's 128-bit integers, and the CRC-32 (tg8a_crc32). */
#include "tg8a_crc32.h"
#include "tg8a_math.h"
#include "tg8a_quant.h"
#include "tg8a_test.h"
#include "tg8a_types.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* The smallest subnormal (C11's DBL_TRUE_MIN; this is C99). */
#define DBL_SUB_MIN 0x1p-1074

__extension__ typedef unsigned __int128 u128_t;
__extension__ typedef __int128 s128_t;

/* xorshift64*: a fixed, reproducible sequence (the tests must be deterministic). */
static uint64_t rng_state = 0x2545F4914F6CDD1Du;

static uint64_t rnd64(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717u;
}

/* A random value with a random number of significant bits (0..bits), so that every magnitude is
 * exercised, not just the top of the range. */
static uint64_t rnd_bits(unsigned bits)
{
    unsigned b = (unsigned)(rnd64() % (bits + 1u));
    return b == 0 ? 0u : rnd64() >> (64u - b);
}

/* Distance in ulp between two finite doubles of the same sign. */
static uint64_t ulp_diff(double a, double b)
{
    uint64_t ua = tg8a_test_bits(a), ub = tg8a_test_bits(b);
    return ua > ub ? ua - ub : ub - ua;
}

/* ------------------------------------------------------------------ quantization */

typedef struct {
    double value;
    double inv;
    tg8a_status_t st;
    int32_t counts;
} q64_case_t;

static void quant_f64_edges(void **state)
{
    (void)state;
    const q64_case_t cases[] = {
        {0.49999999999999994, 1.0, TG8A_OK, 0}, /* the largest double below 0.5: not up */
        {-0.49999999999999994, 1.0, TG8A_OK, 0},
        {0.5, 1.0, TG8A_OK, 1}, /* ties away from zero */
        {-0.5, 1.0, TG8A_OK, -1},
        {1.5, 1.0, TG8A_OK, 2},
        {2.5, 1.0, TG8A_OK, 3},
        {-2.5, 1.0, TG8A_OK, -3},
        {0.0, 1.0, TG8A_OK, 0},
        {-0.0, 1.0, TG8A_OK, 0},
        {1.9999999999999998, 1.0, TG8A_OK, 2}, /* 2 - 2^-52 */
        {2147483647.0, 1.0, TG8A_OK, INT32_MAX},
        {2147483647.4999998, 1.0, TG8A_OK, INT32_MAX},
        {2147483647.5, 1.0, TG8A_REJECTED, 0}, /* rounds to 2^31 */
        {2147483648.0, 1.0, TG8A_REJECTED, 0},
        {-2147483648.0, 1.0, TG8A_OK, INT32_MIN},
        {-2147483648.4999995, 1.0, TG8A_OK, INT32_MIN}, /* ulp here is 2^-21 */
        {-2147483648.5, 1.0, TG8A_REJECTED, 0},         /* rounds to -2^31 - 1 */
        {-2147483649.0, 1.0, TG8A_REJECTED, 0},
        {4503599627370497.0, 1.0, TG8A_REJECTED, 0},
        {1e300, 1.0, TG8A_REJECTED, 0},
        {NAN, 1.0, TG8A_REJECTED, 0},
        {INFINITY, 1.0, TG8A_REJECTED, 0},
        {-INFINITY, 1.0, TG8A_REJECTED, 0},
        {1.0, NAN, TG8A_REJECTED, 0},
        {0.0, INFINITY, TG8A_REJECTED, 0}, /* 0 * Inf is NaN */
        {0.25, 2.0, TG8A_OK, 1},           /* the resolution applies before rounding */
        {-1.25, 2.0, TG8A_OK, -3},
        {1e-300, 1e300, TG8A_OK, 1},
        {1073741823.75, 2.0, TG8A_REJECTED, 0}, /* 2147483647.5 exactly: ties away, to 2^31 */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const q64_case_t *c = &cases[i];
        int32_t counts = 0x5A5A5A5A;
        tg8a_status_t st = tg8a_quantize_f64(c->value, c->inv, &counts);
        tg8a_status_t want = c->st;
        int32_t want_counts = c->counts;
        if (st != want || (st == TG8A_OK && counts != want_counts)) {
            print_error("case %zu: quantize_f64(%.17g, %.17g) = %d, %d\n", i, c->value, c->inv,
                        (int)st, counts);
        }
        assert_int_equal(st, want);
        if (st == TG8A_OK) {
            assert_int_equal(counts, want_counts);
        } else {
            assert_int_equal(counts, 0x5A5A5A5A); /* untouched when rejected */
        }
    }
    assert_int_equal(tg8a_quantize_f64(1.0, 1.0, NULL), TG8A_E_NULL);
}

typedef struct {
    float value;
    float inv;
    tg8a_status_t st;
    int32_t counts;
} q32_case_t;

static void quant_f32_edges(void **state)
{
    (void)state;
    const q32_case_t cases[] = {
        {0.49999997f, 1.0f, TG8A_OK, 0}, /* the largest float below 0.5 */
        {-0.49999997f, 1.0f, TG8A_OK, 0},
        {0.5f, 1.0f, TG8A_OK, 1},
        {-0.5f, 1.0f, TG8A_OK, -1},
        {2.5f, 1.0f, TG8A_OK, 3},
        {-2.5f, 1.0f, TG8A_OK, -3},
        {3.5f, 1.0f, TG8A_OK, 4},
        {8388607.5f, 1.0f, TG8A_OK, 8388608}, /* the last float with a .5 fraction */
        {-8388607.5f, 1.0f, TG8A_OK, -8388608},
        {16777217.0f, 1.0f, TG8A_OK, 16777216},     /* not a float: it is 2^24 */
        {2147483520.0f, 1.0f, TG8A_OK, 2147483520}, /* the largest float below 2^31 */
        {2147483648.0f, 1.0f, TG8A_REJECTED, 0},
        {-2147483648.0f, 1.0f, TG8A_OK, INT32_MIN},
        {-2147483904.0f, 1.0f, TG8A_REJECTED, 0}, /* the next float below -2^31 */
        {FLT_MAX, 1.0f, TG8A_REJECTED, 0},
        {-FLT_MAX, 1.0f, TG8A_REJECTED, 0},
        {1e-45f, 1.0f, TG8A_OK, 0}, /* subnormal */
        {NAN, 1.0f, TG8A_REJECTED, 0},
        {-NAN, 1.0f, TG8A_REJECTED, 0},
        {INFINITY, 1.0f, TG8A_REJECTED, 0},
        {-INFINITY, 1.0f, TG8A_REJECTED, 0},
        {1.0f, NAN, TG8A_REJECTED, 0},
        {3.0f, 0.5f, TG8A_OK, 2}, /* 1.5 -> 2 */
        {-3.0f, 0.5f, TG8A_OK, -2},
        {2e38f, 1e3f, TG8A_REJECTED, 0}, /* the product overflows to Inf */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const q32_case_t *c = &cases[i];
        int32_t counts = 0x5A5A5A5A;
        tg8a_status_t st = tg8a_quantize_f32(c->value, c->inv, &counts);
        if (st != c->st || (st == TG8A_OK && counts != c->counts)) {
            print_error("case %zu: quantize_f32(%.9g, %.9g) = %d, %d\n", i, (double)c->value,
                        (double)c->inv, (int)st, counts);
        }
        assert_int_equal(st, c->st);
        if (st == TG8A_OK) {
            assert_int_equal(counts, c->counts);
        } else {
            assert_int_equal(counts, 0x5A5A5A5A);
        }
    }
    assert_int_equal(tg8a_quantize_f32(1.0f, 1.0f, NULL), TG8A_E_NULL);
}

/* Against libm's round() (half away from zero) on many values, with halves and their neighbours
 * over the whole int32 range. */
static void quant_against_libm(void **state)
{
    (void)state;
    for (int i = 0; i < 200000; i++) {
        double v;
        switch (i % 4) {
        case 0: /* anywhere in (and a little beyond) the int32 range */
            v = ((double)(int64_t)rnd64() / 9223372036854775808.0) * 2.2e9;
            break;
        case 1: /* an exact half */
            v = (double)((int64_t)rnd_bits(31) * ((rnd64() & 1u) ? 1 : -1)) + 0.5;
            break;
        case 2: /* one ulp from a half */
            v = nextafter((double)(int64_t)rnd_bits(31) + 0.5, (rnd64() & 1u) ? HUGE_VAL : 0.0);
            break;
        default: /* small values */
            v = ((double)(int64_t)rnd64() / 9223372036854775808.0) * 8.0;
            break;
        }
        double inv = (i % 7 == 0) ? 0.5 : 1.0;
        double t = v * inv;
        double r = round(t);
        int ok = r >= -2147483648.0 && r <= 2147483647.0;
        int32_t c = 0;
        tg8a_status_t st = tg8a_quantize_f64(v, inv, &c);
        if (st != (ok ? TG8A_OK : TG8A_REJECTED) || (ok && c != (int32_t)r)) {
            print_error("quantize_f64(%.17g, %g) = %d, %d; round() says %.17g\n", v, inv, (int)st,
                        c, r);
            fail();
        }
        float vf = (float)v;
        float invf = (float)inv;
        float tf = vf * invf;
        float rf = roundf(tf);
        ok = rf >= -2147483648.0f && rf < 2147483648.0f;
        st = tg8a_quantize_f32(vf, invf, &c);
        if (st != (ok ? TG8A_OK : TG8A_REJECTED) || (ok && c != (int32_t)rf)) {
            print_error("quantize_f32(%.9g, %g) = %d, %d; roundf() says %.9g\n", (double)vf,
                        (double)invf, (int)st, c, (double)rf);
            fail();
        }
    }
}

/* ------------------------------------------------------------------ math */

static void sqrt_special_values(void **state)
{
    (void)state;
    double z = tg8a_sqrt(0.0);
    assert_true(z == 0.0 && !signbit(z));
    z = tg8a_sqrt(-0.0);
    assert_true(z == 0.0 && signbit(z)); /* IEEE 754: sqrt(-0) = -0 */
    assert_true(isinf(tg8a_sqrt(INFINITY)) && tg8a_sqrt(INFINITY) > 0.0);
    assert_true(isnan(tg8a_sqrt(-INFINITY)));
    assert_true(isnan(tg8a_sqrt(NAN)));
    assert_true(isnan(tg8a_sqrt(-NAN)));
    assert_true(isnan(tg8a_sqrt(-1.0)));
    assert_true(isnan(tg8a_sqrt(-DBL_SUB_MIN)));
    assert_true(isnan(tg8a_sqrt(-DBL_MAX)));
    const double exact[] = {1.0, 4.0, 0.25, 9.0, 1e-300 * 1e-300 /* 1e-600 underflows to 0 */};
    assert_true(tg8a_sqrt(exact[0]) == 1.0);
    assert_true(tg8a_sqrt(exact[1]) == 2.0);
    assert_true(tg8a_sqrt(exact[2]) == 0.5);
    assert_true(tg8a_sqrt(exact[3]) == 3.0);
    assert_true(tg8a_sqrt(exact[4]) == 0.0);
    const double edge[] = {DBL_SUB_MIN,
                           2 * DBL_SUB_MIN,
                           DBL_MIN,
                           nextafter(DBL_MIN, 0.0),
                           DBL_MAX,
                           DBL_EPSILON,
                           2.0,
                           0.5,
                           3.0,
                           nextafter(1.0, 2.0),
                           nextafter(1.0, 0.0),
                           nextafter(4.0, 0.0),
                           1e308,
                           1e-308,
                           4.9e-324,
                           2.2250738585072009e-308};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
        double got = tg8a_sqrt(edge[i]), want = sqrt(edge[i]);
        if (ulp_diff(got, want) > 1u) {
            print_error("tg8a_sqrt(%a) = %a, libm %a\n", edge[i], got, want);
        }
        assert_true(ulp_diff(got, want) <= 1u);
    }
}

/* The documented accuracy, 1 ulp, over random bit patterns: every exponent (subnormals
 * included) and every mantissa. */
static void sqrt_against_libm(void **state)
{
    (void)state;
    unsigned long exact = 0, total = 0;
    for (int i = 0; i < 300000; i++) {
        uint64_t u = rnd64() & 0x7FFFFFFFFFFFFFFFu;
        if (i % 5 == 0) {
            u &= 0x000FFFFFFFFFFFFFu; /* subnormal */
        } else if (i % 5 == 1) {
            u = (u & 0x000FFFFFFFFFFFFFu) | ((uint64_t)(1023 - 40 + (int)(rnd64() % 80)) << 52);
        }
        double x = tg8a_test_from_bits(u);
        if (!isfinite(x) || x == 0.0) {
            continue;
        }
        double got = tg8a_sqrt(x), want = sqrt(x);
        total++;
        exact += got == want;
        if (ulp_diff(got, want) > 1u) {
            print_error("tg8a_sqrt(%a) = %a, libm %a\n", x, got, want);
            fail();
        }
    }
    /* integers and their squares: the deviations of integer data */
    for (uint32_t k = 1; k < 100000; k += 7) {
        double x = (double)k * (double)k;
        assert_true(ulp_diff(tg8a_sqrt(x), (double)k) <= 1u);
        assert_true(ulp_diff(tg8a_sqrt((double)k), sqrt((double)k)) <= 1u);
    }
    print_message("# tg8a_sqrt: %lu of %lu random values correctly rounded\n", exact, total);
    assert_true(total > 290000u);
}

static void isfinite_and_nan(void **state)
{
    (void)state;
    const double finite[] = {0.0, -0.0, 1.0, -1.0, DBL_MAX, -DBL_MAX, DBL_MIN, DBL_SUB_MIN};
    for (size_t i = 0; i < sizeof finite / sizeof finite[0]; i++) {
        assert_true(tg8a_isfinite(finite[i]));
    }
    assert_false(tg8a_isfinite(INFINITY));
    assert_false(tg8a_isfinite(-INFINITY));
    assert_false(tg8a_isfinite(NAN));
    assert_false(tg8a_isfinite(-NAN));
    /* a signalling NaN pattern */
    assert_false(tg8a_isfinite(tg8a_test_from_bits(0x7FF0000000000001u)));
    double n = tg8a_nan();
    assert_true(isnan(n));
    assert_true(n != n);
    assert_true(tg8a_test_bits(n) == 0x7FF8000000000000u); /* the quiet NaN, positive */
}

/* ------------------------------------------------------------------ 96-bit integers */

static const u128_t U96 = (u128_t)1 << 96;

static u128_t u96_get(const tg8a_u96_t *v)
{
    return ((u128_t)v->w[2] << 64) | ((u128_t)v->w[1] << 32) | v->w[0];
}

static tg8a_u96_t u96_make(u128_t x)
{
    tg8a_u96_t v;
    v.w[0] = (uint32_t)x;
    v.w[1] = (uint32_t)(x >> 32);
    v.w[2] = (uint32_t)(x >> 64);
    return v;
}

/* two's complement reading of a 96-bit pattern */
static s128_t s96_get(const tg8a_u96_t *v)
{
    u128_t u = u96_get(v);
    return (u >> 95) ? (s128_t)u - (s128_t)U96 : (s128_t)u;
}

static void check_add_square(u128_t acc0, uint64_t mag)
{
    tg8a_u96_t acc = u96_make(acc0);
    u128_t sq = (u128_t)mag * mag;
    int fits = sq < U96 && acc0 + sq < U96; /* acc0 < 2^96 and sq < 2^128: no u128 wrap */
    bool ok = tg8a_u96_add_square(&acc, mag);
    if ((int)ok != fits) {
        print_error("add_square(%#llx:%016llx, %#llx) returned %d\n",
                    (unsigned long long)(acc0 >> 64), (unsigned long long)acc0,
                    (unsigned long long)mag, (int)ok);
    }
    assert_int_equal((int)ok, fits);
    assert_true(u96_get(&acc) == (fits ? acc0 + sq : acc0)); /* unchanged on overflow */
}

static void u96_add_square(void **state)
{
    (void)state;
    const uint64_t mags[] = {0u,
                             1u,
                             0xFFFFFFFFu,
                             0x100000000u,
                             0x100000001u,
                             0xFFFFFFFFFFFFu,
                             0x1000000000000u /* 2^48: square 2^96 */,
                             0xFFFFFFFFFFFFFFFFu,
                             0x8000000000000000u,
                             0x0000FFFFFFFF0000u,
                             0x0000FFFF00000000u};
    for (size_t i = 0; i < sizeof mags / sizeof mags[0]; i++) {
        u128_t sq = (u128_t)mags[i] * mags[i];
        check_add_square(0, mags[i]);
        check_add_square(U96 - 1, mags[i]);
        if (sq != 0 && sq < U96) {
            check_add_square(U96 - sq, mags[i]);     /* lands exactly on 2^96: overflow */
            check_add_square(U96 - sq - 1, mags[i]); /* lands on 2^96 - 1: fits */
        }
    }
    for (int i = 0; i < 200000; i++) {
        uint64_t mag = rnd_bits(i % 3 == 0 ? 64u : 49u);
        u128_t acc0 = (((u128_t)rnd64() << 64) | rnd64()) >> (32 + rnd64() % 96u);
        check_add_square(acc0 & (U96 - 1), mag);
        u128_t sq = (u128_t)mag * mag;
        if (sq != 0 && sq < U96) {
            /* just below and at the limit */
            u128_t room = U96 - sq;
            check_add_square(room - 1u - (u128_t)(rnd64() & 3u) % room, mag);
            check_add_square(room, mag);
        }
    }
    /* a running sum: exact up to the limit, then refused and kept */
    tg8a_u96_t acc = u96_make(0);
    u128_t ref = 0;
    for (int i = 0; i < 40000; i++) {
        uint64_t mag = 0xFFFFFFFFFFFFu - (uint64_t)(rnd64() & 0xFFFFu);
        u128_t sq = (u128_t)mag * mag;
        bool ok = tg8a_u96_add_square(&acc, mag);
        if (ref + sq < U96) {
            assert_true(ok);
            ref += sq;
        } else {
            assert_false(ok);
        }
        assert_true(u96_get(&acc) == ref);
    }
}

static void check_s96_add(s128_t acc0, int64_t v)
{
    tg8a_u96_t acc = u96_make((u128_t)acc0 & (U96 - 1));
    s128_t r = acc0 + v;
    const s128_t lim = (s128_t)1 << 95;
    int fits = r >= -lim && r < lim;
    bool ok = tg8a_s96_add(&acc, v);
    assert_int_equal((int)ok, fits);
    assert_true(s96_get(&acc) == (fits ? r : acc0));
}

static void s96_add(void **state)
{
    (void)state;
    const s128_t lim = (s128_t)1 << 95;
    const int64_t vals[] = {
        0, 1, -1, INT64_MAX, INT64_MIN, 0x100000000, -0x100000000, 0xFFFFFFFF, -0xFFFFFFFF};
    const s128_t accs[] = {0,
                           1,
                           -1,
                           lim - 1,
                           -lim,
                           lim - INT64_MAX,
                           -lim - INT64_MIN,
                           (s128_t)0xFFFFFFFF,
                           -(s128_t)0x100000000,
                           lim / 2,
                           -lim / 2};
    for (size_t i = 0; i < sizeof accs / sizeof accs[0]; i++) {
        for (size_t j = 0; j < sizeof vals / sizeof vals[0]; j++) {
            check_s96_add(accs[i], vals[j]);
        }
    }
    for (int i = 0; i < 200000; i++) {
        u128_t u = (((u128_t)rnd64() << 64) | rnd64()) >> (32 + rnd64() % 96u);
        s128_t acc0 = (rnd64() & 1u) ? (s128_t)u : -(s128_t)u;
        if (acc0 >= lim || acc0 < -lim) {
            acc0 /= 2;
        }
        int64_t v = (int64_t)rnd_bits(64);
        check_s96_add(acc0, v);
        check_s96_add(lim - 1 - (s128_t)(rnd64() & 0xFF), v);
        check_s96_add(-lim + (s128_t)(rnd64() & 0xFF), v);
    }
}

/* The documented bound is 2 ulp; measured, the conversions are within 1. */
static void u96_to_double(void **state)
{
    (void)state;
    uint64_t worst = 0;
    for (int i = 0; i < 200000; i++) {
        u128_t x = (((u128_t)rnd64() << 64) | rnd64()) >> (32 + rnd64() % 96u);
        tg8a_u96_t v = u96_make(x);
        double want = (double)x; /* GCC's conversion rounds correctly */
        double got = tg8a_u96_to_double(&v);
        uint64_t d = ulp_diff(got, want);
        worst = d > worst ? d : worst;
        if (d > 2u) {
            print_error("u96_to_double(%a) = %a\n", want, got);
            fail();
        }
        if (x < ((u128_t)1 << 53)) {
            assert_true(got == want); /* exact below 2^53 */
        }
        /* the signed reading of the same bits */
        s128_t sx = s96_get(&v);
        double swant = (double)sx;
        double sgot = tg8a_s96_to_double(&v);
        assert_true(signbit(sgot) == signbit(swant));
        d = ulp_diff(sgot, swant);
        worst = d > worst ? d : worst;
        assert_true(d <= 2u);
    }
    tg8a_u96_t v = u96_make(U96 - 1);
    assert_true(tg8a_u96_to_double(&v) <= TG8A_U96_LIMIT);
    assert_true(tg8a_s96_to_double(&v) == -1.0);
    v = u96_make((u128_t)1 << 95); /* the most negative signed value */
    assert_true(tg8a_s96_to_double(&v) == -39614081257132168796771975168.0);
    v = u96_make(0);
    assert_true(tg8a_u96_to_double(&v) == 0.0 && tg8a_s96_to_double(&v) == 0.0);
    /* a NULL pointer reads as "not a number", not as a crash */
    assert_true(isnan(tg8a_u96_to_double(NULL)));
    assert_true(isnan(tg8a_s96_to_double(NULL)));
    print_message("# 96-bit conversions: worst %llu ulp\n", (unsigned long long)worst);
}

static void abs64(void **state)
{
    (void)state;
    assert_true(tg8a_abs64(INT64_MIN) == 0x8000000000000000u);
    assert_true(tg8a_abs64(INT64_MAX) == 0x7FFFFFFFFFFFFFFFu);
    assert_true(tg8a_abs64(-1) == 1u);
    assert_true(tg8a_abs64(0) == 0u);
    assert_true(tg8a_abs64(12345) == 12345u);
}

/* ------------------------------------------------------------------ CRC-32 */

/* Bit by bit from the definition: reflected polynomial 0xEDB88320, init and final xor ~0. */
static uint32_t crc32_bitwise(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int b = 0; b < 8; b++) {
            c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
        }
    }
    return c ^ 0xFFFFFFFFu;
}

static void crc32_check_values(void **state)
{
    (void)state;
    assert_int_equal(tg8a_crc32("123456789", 9), 0xCBF43926u);
    assert_int_equal(tg8a_crc32("", 0), 0x00000000u);
    const char *fox = "The quick brown fox jumps over the lazy dog";
    assert_int_equal(tg8a_crc32(fox, strlen(fox)), 0x414FA339u);
    const uint8_t zeros[32] = {0};
    assert_int_equal(tg8a_crc32(zeros, 32), 0x190A55ADu);
    /* NULL data reads nothing */
    assert_int_equal(tg8a_crc32_update(0x12345678u, NULL, 10), 0x12345678u);
    assert_int_equal(tg8a_crc32(NULL, 0), 0x00000000u);
    assert_int_equal(tg8a_crc32_final(TG8A_CRC32_INIT), 0u);
}

static void crc32_incremental(void **state)
{
    (void)state;
    uint8_t buf[1500];
    for (size_t i = 0; i < sizeof buf; i++) {
        buf[i] = (uint8_t)rnd64();
    }
    for (size_t n = 0; n <= sizeof buf; n += (n < 64 ? 1 : 37)) {
        uint32_t one = tg8a_crc32(buf, n);
        assert_int_equal(one, crc32_bitwise(buf, n));
        /* split at every point of short buffers, at random points of long ones */
        size_t cut = n < 64 ? n / 2 : (size_t)(rnd64() % (n + 1));
        uint32_t c = tg8a_crc32_update(TG8A_CRC32_INIT, buf, cut);
        c = tg8a_crc32_update(c, buf + cut, n - cut);
        assert_int_equal(tg8a_crc32_final(c), one);
        /* byte by byte */
        c = TG8A_CRC32_INIT;
        for (size_t i = 0; i < n; i++) {
            c = tg8a_crc32_update(c, buf + i, 1);
        }
        assert_int_equal(tg8a_crc32_final(c), one);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(quant_f64_edges),    cmocka_unit_test(quant_f32_edges),
        cmocka_unit_test(quant_against_libm), cmocka_unit_test(sqrt_special_values),
        cmocka_unit_test(sqrt_against_libm),  cmocka_unit_test(isfinite_and_nan),
        cmocka_unit_test(u96_add_square),     cmocka_unit_test(s96_add),
        cmocka_unit_test(u96_to_double),      cmocka_unit_test(abs64),
        cmocka_unit_test(crc32_check_values), cmocka_unit_test(crc32_incremental),
    };
    return cmocka_run_group_tests_name("numeric_" TG8A_VARIANT, tests, NULL, NULL);
}
