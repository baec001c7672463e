/* host/stats/chi2.c against SciPy (tests/vectors/chi2/chi2.vec, written by ref/chi2_ref.py, every
 * value checked there by a 50-digit evaluation), its domain, and the interval formula. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "stats/chi2.h"

/* Tolerance: the reference values are correctly rounded doubles of the exact quantiles and
 * probabilities (SciPy where it agrees with the 50-digit value to 1e-13, else that value); our
 * series and fraction sum up to ~2e4 terms and the quantile iteration stops within 4 ulp, so
 * 1e-12 relative is what double precision leaves room for (measured worst: 4e-14 for the
 * quantiles, 9e-14 for the probabilities). */
#define REL 1e-12

static void scipy_vectors(void **state)
{
    (void)state;
    FILE *f = fopen(tg8a_test_path("vectors/chi2/chi2.vec"), "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "tg8a-chi2 1\n");
    unsigned n_declared = 0, n_ppf = 0, n_cdf = 0;
    int ended = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        double nu, p, x, P, Q;
        char src[16];
        if (line[0] == '#') {
            continue;
        }
        if (sscanf(line, "n %u", &n_declared) == 1) {
            continue;
        }
        if (strcmp(line, "end\n") == 0) {
            ended = 1;
            break;
        }
        if (sscanf(line, "ppf %la %la %la %15s", &nu, &p, &x, src) == 4) {
            double got = chi2_ppf(p, nu);
            if (!(fabs(got - x) <= REL * x)) {
                print_error("chi2_ppf(%.17g, %.17g) = %.17g, reference %.17g (%s)\n", p, nu, got,
                            x, src);
                fail();
            }
            /* the distribution function inverts it: the tail probability back to 1e-9 relative
             * (a 1e-14 error of x moves it by x f(x) / P times that: up to ~1e5 in the tails of
             * nu = 1e7) */
            if (p < 0.5) {
                assert_close(chi2_cdf(got, nu), p, 0.0, 1e-9);
            } else {
                assert_close(chi2_gamma_q(0.5 * nu, 0.5 * got), 1.0 - p, 0.0, 1e-9);
            }
            n_ppf++;
            continue;
        }
        if (sscanf(line, "cdf %la %la %la %la %15s", &nu, &x, &P, &Q, src) == 5) {
            double gp = chi2_cdf(x, nu), gq = chi2_gamma_q(0.5 * nu, 0.5 * x);
            if (!(fabs(gp - P) <= REL * P) || !(fabs(gq - Q) <= REL * Q)) {
                print_error("nu %.17g x %.17g: P %.17g / %.17g, Q %.17g / %.17g (%s)\n", nu, x,
                            gp, P, gq, Q, src);
                fail();
            }
            n_cdf++;
            continue;
        }
        print_error("unparsed line: %s", line);
        fail();
    }
    fclose(f);
    assert_true(ended);
    assert_int_equal(n_ppf + n_cdf, n_declared);
    assert_true(n_ppf >= 400 && n_cdf >= 150);
}

static void domain_and_limits(void **state)
{
    (void)state;
    assert_true(isnan(chi2_ppf(0.5, 0.0)));
    assert_true(isnan(chi2_ppf(0.5, -1.0)));
    assert_true(isnan(chi2_ppf(-0.1, 3.0)));
    assert_true(isnan(chi2_ppf(1.1, 3.0)));
    assert_true(isnan(chi2_ppf(NAN, 3.0)));
    assert_true(isnan(chi2_ppf(0.5, INFINITY)));
    assert_true(chi2_ppf(0.0, 3.0) == 0.0);
    assert_true(isinf(chi2_ppf(1.0, 3.0)));
    assert_true(isnan(chi2_gamma_p(0.0, 1.0)) && isnan(chi2_gamma_p(1.0, -1.0)));
    assert_true(chi2_gamma_p(2.0, 0.0) == 0.0 && chi2_gamma_q(2.0, 0.0) == 1.0);
    assert_true(chi2_gamma_p(2.0, INFINITY) == 1.0 && chi2_gamma_q(2.0, INFINITY) == 0.0);
    assert_true(chi2_cdf(-1.0, 2.0) == 0.0);
    /* closed forms: nu = 2 is the exponential distribution, P = 1 - exp(-x/2), quantile
     * -2 ln(1 - p); nu = 1 is the square of a normal: the 68.27 % quantile is 1 (1 sigma) */
    for (double p = 0.001; p < 1.0; p += 0.0737) {
        assert_close(chi2_ppf(p, 2.0), -2.0 * log1p(-p), 0.0, 1e-13);
    }
    assert_close(chi2_ppf(erf(1.0 / sqrt(2.0)), 1.0), 1.0, 0.0, 1e-13);
    /* monotone in p over the whole range */
    double prev = 0.0;
    for (int i = 1; i < 200; i++) {
        double x = chi2_ppf(i / 200.0, 7.5);
        assert_true(x > prev);
        prev = x;
    }
}

static void interval(void **state)
{
    (void)state;
    double lo, hi;
    /* dev sqrt(nu / chi2_ppf(1 - a, nu)) .. dev sqrt(nu / chi2_ppf(a, nu)) */
    assert_int_equal(chi2_interval(2.0, 10.0, 0.9, &lo, &hi), 0);
    assert_close(lo, 2.0 * sqrt(10.0 / chi2_ppf(0.95, 10.0)), 0.0, 1e-15);
    assert_close(hi, 2.0 * sqrt(10.0 / chi2_ppf(0.05, 10.0)), 0.0, 1e-15);
    assert_true(lo < 2.0 && hi > 2.0);
    /* a wider confidence gives a wider interval; more edf a narrower one */
    double lo2, hi2;
    assert_int_equal(chi2_interval(2.0, 10.0, 0.99, &lo2, &hi2), 0);
    assert_true(lo2 < lo && hi2 > hi);
    assert_int_equal(chi2_interval(2.0, 1000.0, 0.9, &lo2, &hi2), 0);
    assert_true(lo2 > lo && hi2 < hi);
    /* huge edf: the interval shrinks to +-z sigma / sqrt(2 nu) */
    assert_int_equal(chi2_interval(1.0, 1e7, 0.6826894921370859, &lo2, &hi2), 0);
    assert_close(1.0 - lo2, 1.0 / sqrt(2e7), 0.0, 1e-3);
    assert_close(hi2 - 1.0, 1.0 / sqrt(2e7), 0.0, 1e-3);
    /* bad arguments give NaN limits */
    assert_int_equal(chi2_interval(1.0, 0.0, 0.68, &lo, &hi), -1);
    assert_true(isnan(lo) && isnan(hi));
    assert_int_equal(chi2_interval(1.0, NAN, 0.68, &lo, &hi), -1);
    assert_int_equal(chi2_interval(1.0, 5.0, 1.0, &lo, &hi), -1);
    assert_int_equal(chi2_interval(1.0, 5.0, 0.0, &lo, &hi), -1);
    assert_int_equal(chi2_interval(NAN, 5.0, 0.5, &lo, &hi), -1);
    /* a zero deviation has a zero interval */
    assert_int_equal(chi2_interval(0.0, 5.0, 0.5, &lo, &hi), 0);
    assert_true(lo == 0.0 && hi == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(scipy_vectors),
        cmocka_unit_test(domain_and_limits),
        cmocka_unit_test(interval),
    };
    return cmocka_run_group_tests_name("host_chi2_" TG8A_VARIANT, tests, NULL, NULL);
}
