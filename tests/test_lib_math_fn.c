/* The freestanding math helpers added for the statistics modules, against the host's libm. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "tg8a_math.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

/* Distance in units in the last place between two finite doubles of the same sign. */
static double ulps(double a, double b)
{
    if (a == b) {
        return 0.0;
    }
    return fabs(a - b) / (nextafter(fabs(b), INFINITY) - fabs(b));
}

static void log_special_values(void **state)
{
    (void)state;
    assert_true(isinf(tg8a_log(0.0)) && tg8a_log(0.0) < 0.0);
    assert_true(isinf(tg8a_log(-0.0)) && tg8a_log(-0.0) < 0.0);
    assert_true(isnan(tg8a_log(-1.0)));
    assert_true(isnan(tg8a_log(-INFINITY)));
    assert_true(isnan(tg8a_log(NAN)));
    assert_true(isinf(tg8a_log(INFINITY)) && tg8a_log(INFINITY) > 0.0);
    assert_true(tg8a_log(1.0) == 0.0);
    assert_true(isinf(tg8a_inf()) && tg8a_inf() > 0.0);
}

/* Against libm over the whole range: powers of two and their neighbours, values near 1 (where
 * the result is small and relative accuracy is hardest), subnormals, and random bit patterns.
 * The header promises 2 ulp; glibc's log is correctly rounded to within 1 ulp itself, so the
 * bound here is 3. */
static void log_vs_libm(void **state)
{
    (void)state;
    double worst = 0.0;
    int n = 0;
    for (int e = -1074; e <= 1023; e++) {
        double x = ldexp(1.0, e);
        const double probes[] = {x, nextafter(x, 0.0), nextafter(x, INFINITY), x * 1.5,
                                 x * 1.4142135623730951, x * 1.4142135623730949};
        for (size_t i = 0; i < sizeof probes / sizeof probes[0]; i++) {
            double p = probes[i];
            if (!(p > 0.0) || isinf(p)) {
                continue;
            }
            double u = ulps(tg8a_log(p), log(p));
            worst = u > worst ? u : worst;
            n++;
        }
    }
    for (int i = -2000; i <= 2000; i++) {
        double x = 1.0 + i * 1e-6;
        double u = ulps(tg8a_log(x), log(x));
        worst = u > worst ? u : worst;
        n++;
    }
    rng_t g;
    rng_seed(&g, 42);
    for (int i = 0; i < 200000; i++) {
        uint64_t bits = rng_next(&g) & 0x7FFFFFFFFFFFFFFFu;
        double x;
        memcpy(&x, &bits, sizeof x);
        if (!(x > 0.0) || isinf(x) || isnan(x)) {
            continue;
        }
        double u = ulps(tg8a_log(x), log(x));
        worst = u > worst ? u : worst;
        n++;
    }
    print_message("# tg8a_log: worst %.2f ulp over %d values\n", worst, n);
    assert_true(worst <= 3.0);
}

static void floor_ceil_vs_libm(void **state)
{
    (void)state;
    const double fixed[] = {0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0,
                            0.49999999999999994, -0.49999999999999994, 4503599627370495.5,
                            -4503599627370495.5, 4503599627370496.0, 9007199254740993.0,
                            1e300, -1e300, DBL_MIN, -DBL_MIN, 5e-324, -5e-324, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
        double x = fixed[i];
        assert_true(tg8a_floor(x) == floor(x));
        assert_true(tg8a_ceil(x) == ceil(x));
        /* the sign of a zero result too (floor(-0.0) = -0.0, ceil(-0.5) = -0.0) */
        assert_int_equal(signbit(tg8a_floor(x)) != 0, signbit(floor(x)) != 0);
        assert_int_equal(signbit(tg8a_ceil(x)) != 0, signbit(ceil(x)) != 0);
    }
    assert_true(isnan(tg8a_floor(NAN)));
    assert_true(isnan(tg8a_ceil(NAN)));
    rng_t g;
    rng_seed(&g, 43);
    for (int i = 0; i < 100000; i++) {
        double x = (rng_uniform(&g) - 0.5) * ldexp(1.0, (int)(rng_next(&g) % 70u));
        assert_true(tg8a_floor(x) == floor(x));
        assert_true(tg8a_ceil(x) == ceil(x));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(log_special_values),
        cmocka_unit_test(log_vs_libm),
        cmocka_unit_test(floor_ceil_vs_libm),
    };
    return cmocka_run_group_tests_name("math_fn_" TG8A_VARIANT, tests, NULL, NULL);
}
