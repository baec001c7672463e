/* The integer extended-precision arithmetic of the read-outs (lib/tg8a_ext.c) against the host's
 * IEEE-754 hardware: one operation on doubles, rounded once to double, must give the hardware's
 * bits exactly (tg8a_ext.h's promise; round-to-odd at 64 bits makes it exact, so there is no
 * tolerance here), and the float conversion the C conversion's bits. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "tg8a_ext.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

static void same_bits(double got, double want, const char *op, double a, double b)
{
    if (tg8a_test_bits(got) != tg8a_test_bits(want) && !(got == 0.0 && want == 0.0)) {
        print_error("%s(%.17g, %.17g): %.17g (0x%016llx), hardware %.17g (0x%016llx)\n", op, a, b,
                    got, (unsigned long long)tg8a_test_bits(got), want,
                    (unsigned long long)tg8a_test_bits(want));
        fail();
    }
}

/* Random finite doubles: any bit pattern, or a mantissa of few significant bits (ties and
 * exact results), or exponents near the ends of the range (subnormal and overflowing results). */
static double pick(rng_t *g)
{
    for (;;) {
        uint64_t u = rng_next(g);
        switch (rng_next(g) % 4u) {
        case 0:
            break;
        case 1: /* short mantissa */
            u &= ~(((uint64_t)1u << (rng_next(g) % 52u)) - 1u);
            break;
        case 2: /* exponent near 1, the read-outs' usual range */
            u = (u & 0x800FFFFFFFFFFFFFu) | ((uint64_t)(1023u - 40u + rng_next(g) % 80u) << 52);
            break;
        default: /* near the subnormal end */
            u = (u & 0x800FFFFFFFFFFFFFu) | ((uint64_t)(rng_next(g) % 60u) << 52);
            break;
        }
        double x = tg8a_test_from_bits(u);
        if (isfinite(x)) {
            return x;
        }
    }
}

static double ext_op(int op, double a, double b)
{
    tg8a_ext_t x, y, r;
    tg8a_ext_double(&x, a);
    tg8a_ext_double(&y, b);
    switch (op) {
    case 0:
        tg8a_ext_add(&r, &x, &y);
        break;
    case 1:
        tg8a_ext_sub(&r, &x, &y);
        break;
    case 2:
        tg8a_ext_mul(&r, &x, &y);
        break;
    case 3:
        tg8a_ext_div(&r, &x, &y);
        break;
    default:
        tg8a_ext_sqrt(&r, &x);
        break;
    }
    return tg8a_ext_to_double(&r);
}

static double hw_op(int op, double a, double b)
{
    switch (op) {
    case 0:
        return a + b;
    case 1:
        return a - b;
    case 2:
        return a * b;
    case 3:
        return a / b;
    default:
        return sqrt(a);
    }
}

static void ops_match_hardware(void **state)
{
    (void)state;
    static const char *const names[] = {"add", "sub", "mul", "div", "sqrt"};
    rng_t g;
    rng_seed(&g, 12);
    for (int i = 0; i < 400000; i++) {
        int op = i % 5;
        double a = pick(&g), b = pick(&g);
        if (op == 1 && (rng_next(&g) & 1u)) {
            b = a * (1.0 + ldexp((double)(rng_next(&g) % 9u) - 4.0, -52)); /* cancellation */
        }
        if (op == 3 && b == 0.0) {
            continue;
        }
        if (op == 4) {
            a = fabs(a);
        }
        same_bits(ext_op(op, a, b), hw_op(op, a, b), names[op], a, b);
    }
    /* fixed cases: zeros, exact cancellation, the ends of the range */
    const double f[] = {0.0, 1.0, -1.0, 3.0, 0.1, DBL_MAX, -DBL_MAX, DBL_MIN, 5e-324, -5e-324,
                        1e-310, 4503599627370497.0, 0.5, 2.0};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        for (size_t j = 0; j < sizeof f / sizeof f[0]; j++) {
            for (int op = 0; op < 5; op++) {
                if ((op == 3 && f[j] == 0.0) || (op == 4 && f[i] < 0.0)) {
                    continue;
                }
                same_bits(ext_op(op, f[i], f[j]), hw_op(op, f[i], f[j]), names[op], f[i], f[j]);
            }
        }
    }
}

/* Integers of up to 128 bits from words and the 64-bit constructors: the nearest double of the
 * exact value, which long double (64-bit mantissa on x86) cannot give, so the reference rounds
 * the words itself: the top 54 bits and whether anything below them is nonzero. */
static void integers_round_once(void **state)
{
    (void)state;
    rng_t g;
    rng_seed(&g, 5);
    for (int i = 0; i < 100000; i++) {
        uint32_t w[4];
        for (int k = 0; k < 4; k++) {
            w[k] = (uint32_t)rng_next(&g);
        }
        uint32_t n = 1u + (uint32_t)(rng_next(&g) % 4u);
        if (rng_next(&g) & 1u) { /* a tie or near tie: a run of zeros below 54 bits */
            w[0] = 0u;
            if (n > 2u) {
                w[1] &= 0xFF000000u;
            }
        }
        tg8a_ext_t x;
        tg8a_ext_words(&x, w, n, 0u);
        /* reference: the value's top 64 bits with a sticky bit 0 for anything below them, then
         * the hardware's conversion of that 64-bit integer (the sticky bit lies 11 bits below a
         * double's last place, so this rounds the whole value once) */
        uint64_t hi = 0u, lo = 0u;
        for (uint32_t k = n; k-- > 0u;) {
            hi = hi << 32 | lo >> 32;
            lo = lo << 32 | w[k];
        }
        int shift = 0; /* value = (hi:lo), shifted left until hi's bit 63 is set */
        while (hi != 0u || lo != 0u) {
            if ((hi >> 63) != 0u) {
                break;
            }
            hi = hi << 1 | lo >> 63;
            lo <<= 1;
            shift++;
        }
        uint64_t ro = hi | (lo != 0u ? 1u : 0u);
        double want = ldexp((double)ro, 64 - shift);
        double got = tg8a_ext_to_double(&x);
        same_bits(got, want, "words", (double)n, (double)w[n - 1u]);
    }
    tg8a_ext_t x;
    tg8a_ext_i64(&x, INT64_MIN);
    assert_true(tg8a_ext_to_double(&x) == -9223372036854775808.0);
    tg8a_ext_i64(&x, -3);
    assert_true(tg8a_ext_to_double(&x) == -3.0);
    tg8a_ext_u64(&x, UINT64_MAX);
    assert_true(tg8a_ext_to_double(&x) == 18446744073709551616.0);
    tg8a_ext_u64(&x, 0u);
    assert_true(tg8a_ext_to_double(&x) == 0.0 && !signbit(tg8a_ext_to_double(&x)));
}

__extension__ typedef unsigned __int128 ext_u128_t; /* the exact references below */

/* Quotients and roots of full 64-bit mantissas (not only doubles): the 64-bit result must be the
 * exact value rounded to odd, computed here in 128-bit integers. Divisors of few significant
 * bits leave a remainder of exactly 2^63 in the last digit step often (e.g. 0xe3eb76a9dc4ca1a9 /
 * 0x9000000000000000); a division that lost its sticky bit there gave an even mantissa. */
static void div_sqrt_round_to_odd(void **state)
{
    (void)state;
    rng_t g;
    rng_seed(&g, 13);
    for (int i = 0; i < 200000; i++) {
        tg8a_ext_t a, b, r;
        a.m = rng_next(&g) | (uint64_t)1u << 63;
        b.m = rng_next(&g) | (uint64_t)1u << 63;
        if (rng_next(&g) & 1u) {
            b.m &= ~(uint64_t)0 << (52u + rng_next(&g) % 12u); /* few significant bits */
        }
        a.e = (int32_t)(rng_next(&g) % 200u) - 100;
        b.e = (int32_t)(rng_next(&g) % 200u) - 100;
        a.neg = 0u;
        b.neg = 0u;
        tg8a_ext_div(&r, &a, &b);
        /* a.m 2^64 / b.m has 64 or 65 bits: the top 64, the rest and the remainder sticky */
        ext_u128_t q = ((ext_u128_t)a.m << 64) / b.m, rem = ((ext_u128_t)a.m << 64) % b.m;
        uint32_t wide = (q >> 64) != 0u ? 1u : 0u;
        uint64_t want = (uint64_t)(q >> wide) | (uint64_t)(((q & (ext_u128_t)wide) | rem) != 0u);
        int32_t we = a.e - b.e - 64 + (int32_t)wide; /* the value is q 2^(a.e - b.e - 64) */
        if (r.m != want || r.e != we) {
            print_error("div 0x%016llx / 0x%016llx: 0x%016llx 2^%d, exact to odd 0x%016llx 2^%d\n",
                        (unsigned long long)a.m, (unsigned long long)b.m,
                        (unsigned long long)r.m, (int)r.e, (unsigned long long)want, (int)we);
            fail();
        }
        /* sqrt(m 2^e): the radicand m 2^64 (even e) or m 2^63 (odd e) has a 64-bit root */
        int odd = a.e & 1;
        ext_u128_t rad = (ext_u128_t)a.m << (odd != 0 ? 63u : 64u), root = 0u;
        for (int k = 63; k >= 0; k--) { /* the integer root, bit by bit */
            ext_u128_t t = root | (ext_u128_t)1u << k;
            if (t * t <= rad) {
                root = t;
            }
        }
        tg8a_ext_sqrt(&r, &a);
        want = (uint64_t)root | (uint64_t)(root * root != rad);
        if (r.m != want || r.e != (a.e - 64 + odd) / 2) {
            print_error("sqrt 0x%016llx 2^%d: 0x%016llx 2^%d, exact to odd 0x%016llx\n",
                        (unsigned long long)a.m, (int)a.e, (unsigned long long)r.m, (int)r.e,
                        (unsigned long long)want);
            fail();
        }
    }
    tg8a_ext_t a = {0xe3eb76a9dc4ca1a9u, 0, 0u}, b = {0x9000000000000000u, 0, 0u}, r;
    tg8a_ext_div(&r, &a, &b);
    assert_true(r.m == 0xca98697a8aeec897u); /* Python: (a << 65) // b >> 2, remainder 2^63 */
}

/* Rounding to float: the C conversion of the double is the reference (a double holds every
 * value here exactly, so the conversion is a single rounding too). */
static void to_float_matches_conversion(void **state)
{
    (void)state;
    rng_t g;
    rng_seed(&g, 9);
    for (int i = 0; i < 200000; i++) {
        uint64_t u = rng_next(&g);
        /* exponents around the float range, its subnormals and beyond */
        u = (u & 0x800FFFFFFFFFFFFFu) | ((uint64_t)(1023u - 160u + rng_next(&g) % 300u) << 52);
        if (rng_next(&g) & 1u) {
            u &= ~(((uint64_t)1u << (20u + rng_next(&g) % 32u)) - 1u); /* ties */
        }
        double d = tg8a_test_from_bits(u);
        tg8a_ext_t x;
        tg8a_ext_double(&x, d);
        float got = tg8a_ext_to_float(&x), want = (float)d;
        uint32_t gb, wb;
        memcpy(&gb, &got, sizeof gb);
        memcpy(&wb, &want, sizeof wb);
        if (gb != wb) {
            print_error("to_float(%.17g): 0x%08x, conversion 0x%08x\n", d, gb, wb);
            fail();
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ops_match_hardware),
        cmocka_unit_test(integers_round_once),
        cmocka_unit_test(to_float_matches_conversion),
        cmocka_unit_test(div_sqrt_round_to_odd),
    };
    return cmocka_run_group_tests_name("ext_" TG8A_VARIANT, tests, NULL, NULL);
}
