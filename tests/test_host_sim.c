/* The simulator's random numbers (host/sim/rng.c), its libm-free exp, and its noise model against
 * the closed forms it promises (host/sim/sim.c). */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim/sim.h"

/* Published answers: SplitMix64 from state 0, and xoshiro256** from the state {1, 2, 3, 4}
 * (the reference implementation's outputs, as listed by rand_xoshiro and others). */
static void known_answers(void **state)
{
    (void)state;
    uint64_t sm = 0;
    const uint64_t want_sm[4] = {0xE220A8397B1DCDAFu, 0x6E789E6AA1B965F4u, 0x06C45D188009454Fu,
                                 0xF88BB8A8724C81ECu};
    for (int i = 0; i < 4; i++) {
        assert_int_equal(rng_splitmix64(&sm), want_sm[i]);
    }
    rng_t r;
    memset(&r, 0, sizeof r);
    r.s[0] = 1;
    r.s[1] = 2;
    r.s[2] = 3;
    r.s[3] = 4;
    const uint64_t want[10] = {11520u,
                               0u,
                               1509978240u,
                               1215971899390074240u,
                               1216172134540287360u,
                               607988272756665600u,
                               16172922978634559625u,
                               8476171486693032832u,
                               10595114339597558777u,
                               2904607092377533576u};
    for (int i = 0; i < 10; i++) {
        assert_int_equal(rng_next(&r), want[i]);
    }
    /* seeding is SplitMix64 of the seed, four times */
    rng_seed(&r, 0);
    for (int i = 0; i < 4; i++) {
        assert_int_equal(r.s[i], want_sm[i]);
    }
}

/* The model's exp against libm: the series is accurate to about 1 ulp, so 4 ulp (rtol 9e-16) is
 * the bound; the reduction's k ln2 split keeps large arguments as accurate. (The logarithm is
 * lib's tg8a_log, tested in test_lib_math_fn.) */
static void exp_against_libm(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 7);
    for (int i = 0; i < 20000; i++) {
        double y = (rng_uniform(&r) - 0.5) * 1400.0;
        assert_close(sim_det_exp(y), exp(y), 0.0, 9e-16);
        double z = (rng_uniform(&r) - 0.5) * 2.0;
        assert_close(sim_det_exp(z), exp(z), 0.0, 9e-16);
    }
    assert_true(sim_det_exp(800.0) > 1e308);
    assert_true(sim_det_exp(-800.0) == 0.0);
    assert_close(sim_det_exp(-740.0), exp(-740.0), 1e-323, 1e-6); /* subnormal result */
    assert_true(isnan(sim_det_exp(NAN)));
}

/* The Gaussian stream is pinned bit for bit: an FNV-1a hash of the first 2^17 normals from seed 1.
 * It is what `tg8a sim --seed` and the C suites' simulated records stand on, on every machine:
 * the hash changes if the polar method, the uniforms or the logarithm change (with glibc's log
 * instead of tg8a_log, which differs from it in the last bit for about 18 % of the arguments, it
 * is 0xAA06684D4D49DD17). A deliberate change of the stream updates the constant here. */
static void gaussian_stream_pinned(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 1);
    uint64_t h = 0xCBF29CE484222325u;
    for (int i = 0; i < (1 << 17); i++) {
        double g = rng_gauss(&r);
        uint64_t u;
        memcpy(&u, &g, sizeof u);
        for (int b = 0; b < 8; b++) {
            h ^= (u >> (8 * b)) & 0xFFu;
            h *= 0x100000001B3u;
        }
    }
    assert_int_equal(h, 0x89A17801AA8BA91Fu);
    /* the first one spelled out, for a reader comparing with another implementation */
    rng_seed(&r, 1);
    double g0 = rng_gauss(&r);
    uint64_t u0;
    memcpy(&u0, &g0, sizeof u0);
    assert_int_equal(u0, 0x3FFE267C87AC62EBu); /* 1.8843961047879769 */
}

/* Moments of the Gaussians. With n = 2^18: the mean's standard error is 1/512, the variance's
 * sqrt(2/n) = 0.0028, the fourth moment's sqrt(96/n) = 0.019; bounds at 5 standard errors. */
static void gaussian_moments(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 12345);
    const int n = 1 << 18;
    double s1 = 0, s2 = 0, s4 = 0;
    int beyond3 = 0;
    for (int i = 0; i < n; i++) {
        double g = rng_gauss(&r);
        s1 += g;
        s2 += g * g;
        s4 += g * g * g * g;
        beyond3 += fabs(g) > 3.0;
    }
    assert_close(s1 / n, 0.0, 5.0 / 512.0, 0.0);
    assert_close(s2 / n, 1.0, 5.0 * 0.0028, 0.0);
    assert_close(s4 / n, 3.0, 5.0 * 0.019, 0.0);
    /* P(|g| > 3) = 0.0027: 708 expected, Poisson sd 27 */
    assert_close((double)beyond3, 708.0, 5.0 * 27.0, 0.0);

    /* the same seed gives the same stream; another seed another one */
    rng_t a, b, c;
    rng_seed(&a, 99);
    rng_seed(&b, 99);
    rng_seed(&c, 100);
    int differ = 0;
    for (int i = 0; i < 1000; i++) {
        double x = rng_gauss(&a), y = rng_gauss(&b), z = rng_gauss(&c);
        assert_memory_equal(&x, &y, sizeof x);
        differ += x != z;
    }
    assert_true(differ > 990);
}

/* Overlapped Allan deviation at averaging factor m of a double series. */
static double oadev(const double *y, size_t n, size_t m)
{
    double *x = malloc((n + 1) * sizeof *x);
    assert_non_null(x);
    x[0] = 0.0;
    for (size_t i = 0; i < n; i++) {
        x[i + 1] = x[i] + y[i];
    }
    double s = 0.0;
    size_t k = 0;
    for (size_t i = 0; i + 2 * m <= n; i++) {
        double d = (x[i + 2 * m] - 2.0 * x[i + m] + x[i]) / (double)m;
        s += d * d;
        k++;
    }
    free(x);
    return sqrt(s / (2.0 * (double)k));
}

static sim_params_t quiet_params(double rate)
{
    sim_params_t p;
    sim_params_default(&p);
    p.rate_hz = rate;
    p.bias = 0.0;
    p.arw = 0.0;
    p.bias_instability = 0.0;
    p.rrw = 0.0;
    p.ramp = 0.0;
    p.temp_noise = 0.0;
    p.temp_coef = 0.0;
    p.temp_start = p.temp_end = 25.0;
    return p;
}

/* Each term of the model where its Allan deviation has a closed form. */
static void model_terms(void **state)
{
    (void)state;
    char err[256];
    const size_t n = 1u << 16;
    double *y = malloc(n * sizeof *y);
    assert_non_null(y);
    sim_t *s = malloc(sizeof *s);
    assert_non_null(s);
    sim_out_t o;

    /* ARW: white rate noise, ADEV(tau) = N / sqrt(tau), N = arw / 60 deg/sqrt(s). At m = 1 the
     * overlapped estimate of 65536 samples has a relative standard error of about 0.3 %, at
     * m = 16 about 1.3 %: 5 % covers both with margin. */
    sim_params_t p = quiet_params(1000.0);
    p.arw = 0.2;
    assert_int_equal(sim_init(s, &p, 1, err, sizeof err), 0);
    for (size_t i = 0; i < n; i++) {
        sim_step(s, &o);
        y[i] = o.rate[2];
    }
    double N = 0.2 / 60.0;
    assert_close(oadev(y, n, 1), N / sqrt(0.001), 0.0, 0.05);
    assert_close(oadev(y, n, 16), N / sqrt(0.016), 0.0, 0.05);

    /* bias instability: flat at 0.6643 B between the correlation times (the Gauss-Markov sum is
     * within 2.5 % there, sim.h). 65536 samples at 10 Hz: at tau = 10 s and 30 s the overlapped
     * estimate of flicker noise has a relative standard error of a few percent, so 15 %. */
    p = quiet_params(10.0);
    p.bias_instability = 2.0;
    assert_int_equal(sim_init(s, &p, 3, err, sizeof err), 0);
    for (size_t i = 0; i < n; i++) {
        sim_step(s, &o);
        y[i] = o.rate[2];
    }
    double flat = 0.6643 * 2.0 / 3600.0;
    assert_close(oadev(y, n, 100), flat, 0.0, 0.15);
    assert_close(oadev(y, n, 300), flat, 0.0, 0.15);

    /* rate ramp: a straight line, ADEV(tau) = R tau / sqrt(2) exactly (no noise on) */
    p = quiet_params(100.0);
    p.ramp = 3600.0; /* deg/h/h: R = 1/3600 deg/s^2 */
    assert_int_equal(sim_init(s, &p, 1, err, sizeof err), 0);
    for (size_t i = 0; i < 4096; i++) {
        sim_step(s, &o);
        y[i] = o.rate[2];
    }
    assert_close(oadev(y, 4096, 100), (1.0 / 3600.0) * 1.0 / sqrt(2.0), 0.0, 1e-9);

    /* bias and the warm-up: the rate follows the temperature through the coefficient */
    p = quiet_params(10.0);
    p.bias = 36.0;      /* 0.01 deg/s */
    p.temp_coef = 72.0; /* 0.02 deg/s per degC */
    p.temp_start = 20.0;
    p.temp_end = 30.0;
    p.temp_ref = 25.0;
    p.temp_tau = 10.0;
    assert_int_equal(sim_init(s, &p, 1, err, sizeof err), 0);
    for (int i = 0; i < 101; i++) {
        sim_step(s, &o);
        double t = (double)i * 0.1;
        double temp = 30.0 - 10.0 * exp(-t / 10.0);
        /* the per-sample decay accumulates rounding: 1e-12 covers 100 products */
        assert_close(o.temp[0], temp, 1e-12, 0.0);
        assert_close(o.temp[3], temp + 1.25, 1e-12, 0.0);
        assert_close(o.rate[2], 0.01 + 0.02 * (temp - 25.0), 1e-12, 0.0);
    }
    free(s);
    free(y);
}

static void params_parse_and_check(void **state)
{
    (void)state;
    sim_params_t p;
    sim_params_default(&p);
    char err[256];
    assert_int_equal(sim_param_set(&p, "arw", "0.5", err, sizeof err), 0);
    assert_true(p.arw == 0.5);
    assert_int_equal(sim_param_set(&p, "arw", "fast", err, sizeof err), -1);
    assert_non_null(strstr(err, "not a number"));
    assert_int_equal(sim_param_set(&p, "colour", "1", err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown parameter"));
    char path[] = "/tmp/tg8a-simcfg-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *cfg = "# a config\n  rrw = 3.5   # deg/h/sqrt(h)\n\nbi_terms=3\n";
    assert_int_equal(write(fd, cfg, strlen(cfg)), (ssize_t)strlen(cfg));
    close(fd);
    assert_int_equal(sim_params_load(&p, path, err, sizeof err), 0);
    assert_true(p.rrw == 3.5 && p.bi_terms == 3.0);
    FILE *f = fopen(path, "w");
    fputs("rrw 3\n", f);
    fclose(f);
    assert_int_equal(sim_params_load(&p, path, err, sizeof err), -1);
    assert_non_null(strstr(err, ":1:"));
    unlink(path);
    p.bi_terms = 2.5;
    assert_int_equal(sim_params_check(&p, err, sizeof err), -1);
    p.bi_terms = 3;
    p.rate_hz = 0;
    assert_int_equal(sim_params_check(&p, err, sizeof err), -1);
    p.rate_hz = 100;
    p.arw = -1;
    assert_int_equal(sim_params_check(&p, err, sizeof err), -1);
    p.arw = 0.1;
    assert_int_equal(sim_params_check(&p, err, sizeof err), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(known_answers),
        cmocka_unit_test(exp_against_libm),
        cmocka_unit_test(gaussian_stream_pinned),
        cmocka_unit_test(gaussian_moments),
        cmocka_unit_test(model_terms),
        cmocka_unit_test(params_parse_and_check),
    };
    return cmocka_run_group_tests_name("sim_" TG8A_VARIANT, tests, NULL, NULL);
}
