/* The analysis pipeline (host/analyze/analysis.c): grids of m, the count model (exact, automatic and
 * given resolutions, rate and angle), the segment logic, and that adev/hdev at octave m come from
 * the library with the engine's numbers. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analyze/analysis.h"
#include "record/spool.h"

static char tmp_path[512];

static const char *write_tmp(const char *text)
{
    snprintf(tmp_path, sizeof tmp_path, "%s/tg8a-an-test-XXXXXX", spool_tmpdir(NULL));
    int fd = mkstemp(tmp_path);
    assert_true(fd >= 0);
    size_t n = strlen(text);
    assert_true(write(fd, text, n) == (ssize_t)n);
    close(fd);
    return tmp_path;
}

static an_opts_t opts(const char *path, an_quantity_t q)
{
    an_opts_t o;
    memset(&o, 0, sizeof o);
    o.path = path;
    o.src.format = SRC_TEXT;
    o.src.temp_column = -1;
    o.src.channels = 1;
    o.src.temp_channel = -1;
    o.rate_hz = 10.0;
    o.tau0 = 0.1;
    o.scale = 1.0;
    o.quantity = q;
    return o;
}

/* ---- grids ---- */

static void grid_parsing(void **state)
{
    (void)state;
    an_grid_t g;
    char msg[256];
    assert_int_equal(an_grid_parse("octave", &g, msg, sizeof msg), 0);
    assert_int_equal(g.kind, AN_GRID_OCTAVE);
    assert_int_equal(an_grid_parse("decade", &g, msg, sizeof msg), 0);
    assert_int_equal(g.kind, AN_GRID_DECADE);
    assert_int_equal(an_grid_parse("all", &g, msg, sizeof msg), 0);
    assert_int_equal(g.kind, AN_GRID_ALL);
    assert_int_equal(an_grid_parse("100,1,10,10", &g, msg, sizeof msg), 0);
    assert_int_equal(g.kind, AN_GRID_LIST);
    assert_int_equal(g.n, 3);
    assert_true(g.list[0] == 1 && g.list[1] == 10 && g.list[2] == 100);
    an_grid_free(&g);
    const char *bad[] = {"", "0", "1,0", "1,,2", "1,2,", ",1", "abc", "1,-2", "+3", "2.5",
                         "octaves", "1 ,2", "1099511627777", "1234567890123456789"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        msg[0] = '\0';
        if (an_grid_parse(bad[i], &g, msg, sizeof msg) != -1) {
            print_error("'%s' was accepted\n", bad[i]);
            fail();
        }
        assert_true(strstr(msg, "--m") != NULL);
    }
}

/* An engine with segments of the given lengths (counts 0..). */
static void engine_with(eng_t *e, const uint64_t *len, size_t n)
{
    char msg[256];
    assert_int_equal(eng_open(e, spool_tmpdir(NULL), 1.0, 1.0, msg, sizeof msg), 0);
    for (size_t g = 0; g < n; g++) {
        if (g) {
            eng_invalid(e);
        }
        for (uint64_t i = 0; i < len[g]; i++) {
            assert_int_equal(eng_add(e, (int32_t)(i % 7), msg, sizeof msg), 0);
        }
    }
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

static void expect_grid(const an_grid_t *g, const eng_t *e, eng_stat_t s, const uint64_t *want,
                        size_t n_want)
{
    uint64_t *v;
    size_t n = an_grid_values(g, e, s, &v);
    if (n != n_want) {
        print_error("%s: %zu values, expected %zu (last %llu)\n", eng_stat_name(s), n, n_want,
                    n ? (unsigned long long)v[n - 1] : 0ull);
    }
    assert_int_equal(n, n_want);
    for (size_t i = 0; i < n; i++) {
        assert_true(v[i] == want[i]);
    }
    free(v);
}

static void grids_stop_at_two_terms_per_statistic(void **state)
{
    (void)state;
    eng_t e;
    const uint64_t one[1] = {1000};
    engine_with(&e, one, 1);
    an_grid_t oct = {AN_GRID_OCTAVE, NULL, 0}, dec = {AN_GRID_DECADE, NULL, 0};
    const uint64_t to256[] = {1, 2, 4, 8, 16, 32, 64, 128, 256};
    /* oadev: L - 2m + 1 >= 2 up to m = 499; adev: floor(L/m) - 1 >= 2 up to 333; mdev and
     * ohdev up to 333; totdev while 2m <= L: 500; hdev: floor(L/m) - 2 >= 2 up to 250 */
    expect_grid(&oct, &e, ENG_OADEV, to256, 9);
    expect_grid(&oct, &e, ENG_ADEV, to256, 9);
    expect_grid(&oct, &e, ENG_MDEV, to256, 9);
    expect_grid(&oct, &e, ENG_TOTDEV, to256, 9);
    expect_grid(&oct, &e, ENG_HDEV, to256, 8);
    const uint64_t decade[] = {1, 2, 5, 10, 20, 50, 100, 200};
    expect_grid(&dec, &e, ENG_OADEV, decade, 8);
    expect_grid(&dec, &e, ENG_TOTDEV, (const uint64_t[]){1, 2, 5, 10, 20, 50, 100, 200, 500},
                9);
    an_grid_t all = {AN_GRID_ALL, NULL, 0};
    uint64_t *v;
    assert_int_equal(an_grid_values(&all, &e, ENG_OADEV, &v), 499);
    for (uint64_t i = 0; i < 499; i++) {
        assert_true(v[i] == i + 1);
    }
    free(v);
    assert_int_equal(an_grid_values(&all, &e, ENG_HDEV, &v), 250);
    free(v);
    /* a list is taken as given, terms or not */
    an_grid_t list = {AN_GRID_LIST, (uint64_t[]){3, 5000}, 2};
    expect_grid(&list, &e, ENG_OADEV, (const uint64_t[]){3, 5000}, 2);
    eng_close(&e);

    /* segments: terms are summed over them. L = 10 and 30: oadev has (10-2m+1)+ + (30-2m+1)+
     * terms, so m = 14 has 3 and m = 15 has 1: the octave grid ends at 8, all at 14 */
    const uint64_t two[2] = {10, 30};
    engine_with(&e, two, 2);
    expect_grid(&oct, &e, ENG_OADEV, (const uint64_t[]){1, 2, 4, 8}, 4);
    assert_int_equal(an_grid_values(&all, &e, ENG_OADEV, &v), 14);
    free(v);
    assert_true(eng_terms(&e, ENG_OADEV, 14) == 3 && eng_terms(&e, ENG_OADEV, 15) == 1);
    /* totdev: 9 + 29 terms while 2m <= 10, then 29 while 2m <= 30 */
    assert_true(eng_terms(&e, ENG_TOTDEV, 5) == 38 && eng_terms(&e, ENG_TOTDEV, 6) == 29);
    assert_true(eng_terms(&e, ENG_TOTDEV, 16) == 0);
    eng_close(&e);

    /* fewer than two terms even at m = 1: an empty grid */
    const uint64_t tiny[2] = {2, 2};
    engine_with(&e, tiny, 2);
    assert_int_equal(an_grid_values(&oct, &e, ENG_HDEV, &v), 0);
    assert_int_equal(an_grid_values(&oct, &e, ENG_OADEV, &v), 1); /* 1 + 1 terms at m = 1 */
    free(v);
    eng_close(&e);
}

/* ---- the count model ---- */

static void integer_input_is_exact(void **state)
{
    (void)state;
    an_opts_t o = opts(write_tmp("5\n-3\n2147483647\n-2147483648\n7.0\n"), AN_RATE);
    o.scale = 0.001;
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_EXACT);
    assert_close(d.resolution, 0.001, 0.0, 0.0);
    assert_close(d.rate_scale, 0.001, 0.0, 0.0);
    assert_close(d.offset, 0.0, 0.0, 0.0);
    assert_true(d.n_values == 5 && d.n_rate == 5 && d.n_segments == 1 && d.n_invalid == 0);
    /* the counts are the values: the exact oadev(1) of them */
    eng_point_t p[ENG_NSTATS];
    assert_int_equal(eng_compute(&d.eng, 1, ENG_BIT(ENG_OADEV), p, msg, sizeof msg), 0);
    double diffs[4] = {-8, 2147483650.0, -4294967295.0, 2147483655.0};
    double s = 0;
    for (int i = 0; i < 4; i++) {
        s += diffs[i] * diffs[i];
    }
    assert_close(p[ENG_OADEV].dev, sqrt(s / 8.0) * 0.001, 0.0, 1e-15);
    an_free(&d);
    unlink(o.path);
    /* one integer beyond int32 makes the record non-integer: automatic resolution */
    o = opts(write_tmp("1\n2147483648\n3\n"), AN_RATE);
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_AUTO);
    an_free(&d);
    unlink(o.path);
}

static void automatic_resolution_is_the_smallest_power_of_two(void **state)
{
    (void)state;
    /* max |v - v_ref| = 3.75 - 0.5 = 3.25 (with --scale 2: 6.5 units): r = 2^-28 input units,
     * since 3.25 / 2^-28 = 0.8 * 2^30 <= 2^30 and 3.25 / 2^-29 > 2^30 */
    an_opts_t o = opts(write_tmp("0.5\n3.75\n-1.25\n0.5\n"), AN_RATE);
    o.scale = 2.0;
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_AUTO);
    assert_close(d.resolution, ldexp(1.0, -28) * 2.0, 0.0, 0.0);
    assert_close(d.offset, 1.0, 0.0, 0.0); /* v_ref times the scale, for the bias later */
    /* the counts are exact multiples here: oadev(1) equals the exact value */
    eng_point_t p[ENG_NSTATS];
    assert_int_equal(eng_compute(&d.eng, 1, ENG_BIT(ENG_OADEV), p, msg, sizeof msg), 0);
    double y[4] = {1.0, 7.5, -2.5, 1.0};
    double s = 0;
    for (int i = 0; i < 3; i++) {
        s += (y[i + 1] - y[i]) * (y[i + 1] - y[i]);
    }
    assert_close(p[ENG_OADEV].dev, sqrt(s / 6.0), 0.0, 1e-15);
    assert_int_equal(an_quant_warning(&d, msg, sizeof msg), 0);
    an_free(&d);
    unlink(o.path);
    /* a span that is exactly a power of two: 1.0 / 2^-30 = 2^30 is allowed */
    o = opts(write_tmp("0.25\n1.25\n"), AN_RATE);
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_close(d.resolution, ldexp(1.0, -30), 0.0, 0.0);
    an_free(&d);
    unlink(o.path);
}

static void angle_input_differences_the_phase(void **state)
{
    (void)state;
    /* integer phase: exact, rate counts are the steps, worth scale / tau0 each */
    an_opts_t o = opts(write_tmp("10\n13\n11\n20\n"), AN_ANGLE);
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_EXACT);
    assert_true(d.n_values == 4 && d.n_rate == 3);
    assert_close(d.rate_scale, 1.0 / 0.1, 0.0, 1e-15);
    eng_point_t p[ENG_NSTATS];
    assert_int_equal(eng_compute(&d.eng, 1, ENG_BIT(ENG_OADEV), p, msg, sizeof msg), 0);
    /* rates 30, -20, 90 per s: differences -50, 110 */
    assert_close(p[ENG_OADEV].dev, sqrt((2500.0 + 12100.0) / 4.0), 0.0, 1e-15);
    an_free(&d);
    unlink(o.path);
    /* float phase: r from the largest step (0.75): 0.75 / 2^-30 <= 2^30 */
    o = opts(write_tmp("0.1\n0.35\n-0.4\n0.1\n"), AN_ANGLE);
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_AUTO);
    assert_close(d.resolution, ldexp(1.0, -30), 0.0, 0.0);
    an_free(&d);
    unlink(o.path);
}

static void invalid_samples_split_segments(void **state)
{
    (void)state;
    an_opts_t o = opts(write_tmp("1\n4\nnan\n2\n8\n3\n,\ninf\n9\n"), AN_RATE);
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_true(d.n_values == 6 && d.n_invalid == 3 && d.n_segments == 3 && d.n_rate == 6);
    eng_point_t p[ENG_NSTATS];
    assert_int_equal(eng_compute(&d.eng, 1, ENG_BIT(ENG_OADEV), p, msg, sizeof msg), 0);
    /* pairs only inside segments: (4-1), (8-2), (3-8); nothing spans a nan */
    assert_true(p[ENG_OADEV].n_terms == 3);
    assert_close(p[ENG_OADEV].dev, sqrt((9.0 + 36.0 + 25.0) / 6.0), 0.0, 1e-15);
    an_free(&d);
    unlink(o.path);
    /* angle: a missing phase point removes the two rate samples around it */
    o = opts(write_tmp("0\n1\n3\nnan\n10\n11\n14\n"), AN_ANGLE);
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_true(d.n_values == 6 && d.n_rate == 4 && d.n_segments == 2);
    an_free(&d);
    unlink(o.path);
}

static void too_few_samples_and_bad_resolution(void **state)
{
    (void)state;
    const char *inputs[] = {"", "# nothing\n\n", "5\n", "5\nnan\n6\n"};
    for (size_t i = 0; i < 4; i++) {
        an_opts_t o = opts(write_tmp(inputs[i]), AN_RATE);
        an_data_t d;
        char msg[512] = "";
        assert_int_equal(an_load(&o, &d, msg, sizeof msg), -1);
        assert_non_null(strstr(msg, "too few samples"));
        unlink(o.path);
    }
    an_opts_t o = opts(write_tmp("1\n2\n"), AN_ANGLE);
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), -1); /* 2 phase points: 1 rate sample */
    assert_non_null(strstr(msg, "give 1 rate sample"));
    unlink(o.path);
    /* a given resolution too fine for the range is an error that says what to do */
    o = opts(write_tmp("0\n1000\n"), AN_RATE);
    o.resolution = 1e-7;
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "coarser --resolution"));
    unlink(o.path);
}

static void given_resolution_and_the_quantization_warning(void **state)
{
    (void)state;
    an_opts_t o = opts(write_tmp("0.01\n-0.02\n0.03\n-0.01\n0.02\n0.00\n"), AN_RATE);
    o.resolution = 0.01; /* steps of 0.01: r/sqrt(12) is far above 1e-4 of the deviation */
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(d.res_mode, AN_RES_GIVEN);
    assert_close(d.resolution, 0.01, 0.0, 0.0);
    assert_int_equal(an_quant_warning(&d, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "--resolution"));
    an_free(&d);
    o.resolution = 1e-9;
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    assert_int_equal(an_quant_warning(&d, msg, sizeof msg), 0);
    an_free(&d);
    unlink(o.path);
}

/* an_compute takes adev/hdev at 2^k from the library: the same numbers as the engine's. */
static void octave_adev_hdev_come_from_the_library(void **state)
{
    (void)state;
    char *text = malloc(6000 * 24);
    size_t n = 0;
    uint64_t x = 12345;
    for (int i = 0; i < 6000; i++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        if (i == 2500) {
            n += (size_t)sprintf(text + n, "nan\n");
        }
        n += (size_t)sprintf(text + n, "%.6f\n", (double)(x >> 40) / 1e6 - 8.0);
    }
    an_opts_t o = opts(write_tmp(text), AN_RATE);
    free(text);
    an_data_t d;
    char msg[512];
    assert_int_equal(an_load(&o, &d, msg, sizeof msg), 0);
    const eng_stat_t stats[3] = {ENG_HDEV, ENG_ADEV, ENG_OADEV};
    an_grid_t g;
    assert_int_equal(an_grid_parse("1,2,3,4,8,64,512", &g, msg, sizeof msg), 0);
    an_result_t r;
    assert_int_equal(an_compute(&d, stats, 3, &g, &r, msg, sizeof msg), 0);
    assert_int_equal(r.n_stats, 3);
    assert_int_equal(r.stats[0], ENG_HDEV); /* the order asked for */
    for (size_t s = 0; s < 2; s++) {
        eng_stat_t st = r.stats[s];
        assert_int_equal(r.n_rows[st], 7);
        for (size_t i = 0; i < r.n_rows[st]; i++) {
            const eng_point_t *p = &r.rows[st][i];
            int pow2 = (p->m & (p->m - 1)) == 0;
            assert_int_equal(p->from_library, pow2);
            eng_point_t q[ENG_NSTATS];
            assert_int_equal(eng_compute(&d.eng, p->m, ENG_BIT(st), q, msg, sizeof msg), 0);
            assert_int_equal(q[st].from_library, 0);
            assert_true(q[st].n_terms == p->n_terms);
            assert_true(q[st].sum.lo == p->sum.lo && q[st].sum.hi == p->sum.hi);
            /* identical integer sums; double vs long double division */
            assert_close(p->dev, q[st].dev, 0.0, 4e-16);
        }
    }
    assert_int_equal(r.rows[ENG_OADEV][0].from_library, 0);
    an_result_free(&r);
    an_grid_free(&g);
    an_free(&d);
    unlink(o.path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grid_parsing),
        cmocka_unit_test(grids_stop_at_two_terms_per_statistic),
        cmocka_unit_test(integer_input_is_exact),
        cmocka_unit_test(automatic_resolution_is_the_smallest_power_of_two),
        cmocka_unit_test(angle_input_differences_the_phase),
        cmocka_unit_test(invalid_samples_split_segments),
        cmocka_unit_test(too_few_samples_and_bad_resolution),
        cmocka_unit_test(given_resolution_and_the_quantization_warning),
        cmocka_unit_test(octave_adev_hdev_come_from_the_library),
    };
    return cmocka_run_group_tests_name("host_analysis_" TG8A_VARIANT, tests, NULL, NULL);
}
