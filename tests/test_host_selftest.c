/* tg8a selftest's host side: the limits file parser (host/selftest/st_limits.c) and the run that drives the
 * library's self-test (host/selftest/st_run.c): counts, gaps that end the cascade's segment, errors
 * counted only while measuring, and the same verdict and numbers as the library driven
 * directly. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selftest/st_limits.h"
#include "selftest/st_run.h"

static int parse(const char *text, lim_t *l, char *msg, size_t len)
{
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    assert_non_null(f);
    int rc = lim_parse(f, "L", l, msg, len);
    fclose(f);
    return rc;
}

static void limits_every_key(void **state)
{
    (void)state;
    lim_t l;
    char msg[512];
    const char *text = "# limits\n"
                       "  duration_min_s=60  # s\n"
                       "warmup_s = 5\n"
                       "\n"
                       "bias_abs_max = 0.01\r\n"
                       "arw_max\t=\t4e-3\n"
                       "bias_instability_max = 0.002\n"
                       "temp_min = -10\n"
                       "temp_max = 55.5\n"
                       "invalid_fraction_max = 0.25\n"
                       "frame_errors_max = 7";
    assert_int_equal(parse(text, &l, msg, sizeof msg), 0);
    assert_true(l.cfg.duration_s == 60.0 && l.cfg.warmup_s == 5.0);
    assert_true(l.cfg.max_abs_bias == 0.01 && l.cfg.max_arw == 4e-3);
    assert_true(l.cfg.max_bias_instability == 0.002);
    assert_true(l.cfg.temp_min == -10.0 && l.cfg.temp_max == 55.5);
    assert_true(l.cfg.max_invalid_fraction == 0.25 && l.cfg.max_frame_errors == 7u);
    assert_int_equal(l.line[LIM_DURATION_MIN_S], 2);
    assert_int_equal(l.line[LIM_FRAME_ERRORS_MAX], 11);
    /* scale, tau0 and the temperature scale are the run's, not the file's */
    assert_true(l.cfg.scale == 0.0 && l.cfg.tau0 == 0.0 && l.cfg.temp_scale == 0.0);
}

static void limits_defaults_off_and_none(void **state)
{
    (void)state;
    lim_t l;
    char msg[512];
    assert_int_equal(parse("", &l, msg, sizeof msg), 0);
    /* absent: every check off in the library's terms, frame errors none allowed */
    assert_true(l.cfg.duration_s == 0.0 && l.cfg.max_arw == 0.0 && l.cfg.max_abs_bias == 0.0);
    assert_true(l.cfg.temp_min == 0.0 && l.cfg.temp_max == 0.0);
    assert_int_equal(l.cfg.max_frame_errors, 0u);
    assert_int_equal(parse("frame_errors_max = off\ninvalid_fraction_max = 0\n", &l, msg,
                           sizeof msg),
                     0);
    assert_int_equal(l.cfg.max_frame_errors, UINT32_MAX);
    /* "none allowed": positive (the library's 0 means off) and below any 1 / n */
    assert_true(l.cfg.max_invalid_fraction > 0.0 && l.cfg.max_invalid_fraction < 1e-200);
}

static void limits_errors_name_the_line(void **state)
{
    (void)state;
    static const struct {
        const char *text, *want;
    } cases[] = {
        {"warmup_s = 1\nfoo = 2\n", "L:2: unknown key 'foo'"},
        {"arw_max = 1\n\narw_max = 2\n", "L:3: arw_max repeated (first set at line 1)"},
        {"arw_max = 0\n", "L:1: bad value '0' for arw_max (a positive number)"},
        {"arw_max = 1e999\n", "L:1: bad value '1e999' for arw_max"},
        {"bias_abs_max =\n", "L:1: bad value '' for bias_abs_max"},
        {"warmup_s = -1\n", "L:1: bad value '-1' for warmup_s"},
        {"invalid_fraction_max = 1.5\n", "L:1: bad value '1.5' for invalid_fraction_max"},
        {"frame_errors_max = -3\n", "L:1: bad value '-3' for frame_errors_max"},
        {"frame_errors_max = 4294967295\n", "L:1: bad value '4294967295' for frame_errors_max"},
        {"duration_min_s = 10 s\n", "L:1: bad value '10 s' for duration_min_s"},
        {"just words\n", "L:1: expected key = value"},
        {"temp_max = 3\n", "L:1: temp_max without temp_min"},
        {"temp_min = 3\ntemp_max = 3\n", "L:2: temp_min 3 is not below temp_max 3 (line 1)"},
        /* values the library's self-test rejects (more samples than it counts at the fastest
         * rate) are the parser's error, naming the line and the key, not "status -2" later */
        {"duration_min_s = 1e60\n",
         "L:1: duration_min_s = 1e+60 is beyond what the library's self-test accepts"},
        {"arw_max = 1\nwarmup_s = 1e13\n",
         "L:2: warmup_s = 1e+13 is beyond what the library's self-test accepts"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        lim_t l;
        char msg[512] = "";
        assert_int_equal(parse(cases[i].text, &l, msg, sizeof msg), -1);
        if (strstr(msg, cases[i].want) == NULL) {
            print_error("case %zu: '%s' lacks '%s'\n", i, msg, cases[i].want);
            fail();
        }
    }
    lim_t l;
    char msg[512];
    assert_int_equal(lim_load("/nonexistent/tg8a.lim", &l, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "cannot open the limits file /nonexistent/tg8a.lim"));
}

/* Whatever the parser accepts, the library's self-test accepts at every rate `tg8a selftest`
 * takes: each key at values around the edges of its range, run at the fastest rate. */
static void limits_accepted_are_accepted_by_the_library(void **state)
{
    (void)state;
    static const char *const values[] = {"1e-300", "1e-9", "0.5", "1", "3600", "9e11",
                                         "9.2e11", "1e12", "1e18", "1e300"};
    static const char *const keys[] = {"duration_min_s", "warmup_s", "bias_abs_max", "arw_max",
                                       "bias_instability_max", "invalid_fraction_max"};
    int accepted = 0, rejected = 0;
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        for (size_t v = 0; v < sizeof values / sizeof values[0]; v++) {
            char text[128], msg[512] = "";
            snprintf(text, sizeof text, "%s = %s\n", keys[k], values[v]);
            lim_t l;
            if (parse(text, &l, msg, sizeof msg) != 0) {
                rejected++;
                continue;
            }
            accepted++;
            st_run_t *r = malloc(sizeof *r);
            assert_non_null(r);
            int rc = st_run_init(r, &l, 1.0 / LIM_RATE_MAX_HZ, 1, 1.0, 1, 1.0, 0.0, msg,
                                 sizeof msg);
            free(r);
            if (rc != 0) {
                print_error("'%s' passed the parser but not the library: %s\n", text, msg);
                fail();
            }
        }
    }
    /* both sides of the edge were tried */
    assert_true(accepted > 20 && rejected > 10);

    /* a rate faster than the parser's (a log may record one): the run names the key */
    lim_t l;
    char msg[512] = "";
    assert_int_equal(parse("\n\nduration_min_s = 1e11\n", &l, msg, sizeof msg), 0);
    st_run_t *r = malloc(sizeof *r);
    assert_non_null(r);
    assert_int_equal(st_run_init(r, &l, 1e-9, 1, 1.0, 1, 1.0, 0.0, msg, sizeof msg), -1);
    free(r);
    if (strstr(msg, "L:3: duration_min_s = 1e+11 is beyond what the library's self-test "
                    "accepts at 1000000000 Hz") == NULL) {
        print_error("message: %s\n", msg);
        fail();
    }
}

/* A deterministic rate record in counts: white-ish noise from an LCG around a bias. */
static int32_t sample(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return 1000 + (int32_t)(*s >> 24) - 128;
}

static void run_equals_the_library(void **state)
{
    (void)state;
    lim_t lim;
    char msg[512];
    assert_int_equal(parse("duration_min_s = 4\nwarmup_s = 0.5\narw_max = 10\nbias_abs_max = 1\n"
                           "temp_min = 20\ntemp_max = 30\n",
                           &lim, msg, sizeof msg),
                     0);
    const double scale = 0x1p-10, tscale = 0x1p-8, tau0 = 0.001;
    static st_run_t r;
    assert_int_equal(st_run_init(&r, &lim, tau0, 1, scale, 1, tscale, 0.0, msg, sizeof msg), 0);
    /* the same run through the library directly */
    static tg8a_oct_t oct;
    static tg8a_rs_t rs;
    tg8a_selftest_t st;
    tg8a_selftest_cfg_t c = lim.cfg;
    c.scale = scale;
    c.tau0 = tau0;
    c.temp_scale = tscale;
    assert_int_equal(tg8a_selftest_init(&st, &c, &oct, &rs), TG8A_OK);
    uint32_t seed = 1;
    int done = 0;
    for (int i = 0; i < 6000 && !done; i++) {
        int32_t v = sample(&seed), t = 25 * 256 + (i % 50);
        done = st_run_sample(&r, (double)v, 1, (double)t);
        (void)tg8a_selftest_add(&st, v, t);
    }
    assert_true(done);
    assert_int_equal(r.n_in, 4500); /* 500 warm-up + 4000 measured, then DONE */
    tg8a_selftest_result_t a, b;
    assert_int_equal(st_run_finish(&r, &a, msg, sizeof msg), 0);
    assert_int_equal(tg8a_selftest_evaluate(&st, &b), TG8A_OK);
    assert_true(a.passed && b.passed);
    assert_int_equal(a.n_samples, b.n_samples);
    assert_true(a.bias == b.bias && a.arw == b.arw && a.arw_hi == b.arw_hi);
    assert_true(a.temp_min == b.temp_min && a.temp_max == b.temp_max);
    assert_close(a.temp_min, 25.0, 0.0, 0.0);
}

static void gaps_end_segments_and_errors_count_while_measuring(void **state)
{
    (void)state;
    lim_t lim;
    char msg[512];
    assert_int_equal(parse("warmup_s = 0.1\nframe_errors_max = 2\n", &lim, msg, sizeof msg), 0);
    static st_run_t r;
    assert_int_equal(st_run_init(&r, &lim, 0.001, 1, 1.0, 1, 1.0, 0.0, msg, sizeof msg), 0);
    uint32_t seed = 7;
    st_run_gap(&r, 5);          /* in the warm-up: not the unit's */
    st_run_frame_errors(&r, 3); /* in the warm-up too */
    for (int i = 0; i < 300; i++) {
        (void)st_run_sample(&r, (double)sample(&seed), 0, 0.0);
    }
    st_run_gap(&r, 2); /* while measuring: two counter errors, and the segment ends */
    for (int i = 0; i < 300; i++) {
        (void)st_run_sample(&r, (double)sample(&seed), 0, 0.0);
    }
    st_run_frame_errors(&r, 1);
    tg8a_oct_counts_t oc;
    assert_int_equal(tg8a_oct_counts(&r.oct, &oc), TG8A_OK);
    assert_int_equal(oc.n_segments, 2);
    assert_int_equal(oc.n_valid, 500);
    tg8a_selftest_result_t res;
    assert_int_equal(st_run_finish(&r, &res, msg, sizeof msg), 0);
    assert_int_equal(res.counter_errors, 2);
    assert_int_equal(res.frame_errors, 1);
    assert_true((res.failed & (1u << TG8A_ST_CHECK_FRAME_ERRORS)) != 0); /* 3 > 2 */
    assert_true(r.lost == 7 && r.crc_errors == 4); /* every error seen, warm-up included */
}

static void float_input_is_rounded_and_range_checked(void **state)
{
    (void)state;
    lim_t lim;
    char msg[512];
    assert_int_equal(parse("invalid_fraction_max = 0\n", &lim, msg, sizeof msg), 0);
    static st_run_t r;
    assert_int_equal(st_run_init(&r, &lim, 0.01, 0, 1.0, 0, 1.0, 0.0, msg, sizeof msg), 0);
    assert_true(r.res == ST_RUN_RES);
    (void)st_run_sample(&r, 0.25, 1, 21.5);
    (void)st_run_sample(&r, 0.75, 1, 22.5);
    (void)st_run_sample(&r, 1e6, 1, 22.5); /* 2^40 counts: beyond int32, counted invalid */
    tg8a_selftest_result_t res;
    assert_int_equal(st_run_finish(&r, &res, msg, sizeof msg), 0);
    assert_int_equal(r.n_range, 1);
    assert_int_equal(res.n_invalid, 1);
    assert_true((res.failed & (1u << TG8A_ST_CHECK_INVALID)) != 0);
    /* 0.25 and 0.75 are exact multiples of 2^-20: the mean is exact */
    assert_close(res.bias, 0.5, 0.0, 0.0);
    assert_close(res.temp_min, 21.5, 0.0, 0.0);
    assert_close(res.temp_max, 22.5, 0.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(limits_every_key),
        cmocka_unit_test(limits_defaults_off_and_none),
        cmocka_unit_test(limits_errors_name_the_line),
        cmocka_unit_test(limits_accepted_are_accepted_by_the_library),
        cmocka_unit_test(run_equals_the_library),
        cmocka_unit_test(gaps_end_segments_and_errors_count_while_measuring),
        cmocka_unit_test(float_input_is_rounded_and_range_checked),
    };
    return cmocka_run_group_tests_name("host_selftest_" TG8A_VARIANT, tests, NULL, NULL);
}
