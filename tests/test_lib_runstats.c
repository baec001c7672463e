/* tg8a_runstats against the exact reference vectors, overflow at full scale past 2^32 samples,
 * the bins, and the octave module's windowed bias (tg8a_oct_window_mean). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats_vectors.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

/* Read-outs are exact integers converted to double with at most 13 roundings and a few more
 * operations (mean, sqrt, divisions): ~1e-15 relative. 1e-12 leaves a margin without letting a
 * wrong formula through (any cancellation would cost far more digits). */
#define RTOL 1e-12

static sv_i128_t s96_value(const tg8a_u96_t *v)
{
    sv_u128_t u = ((sv_u128_t)v->w[2] << 64) | ((sv_u128_t)v->w[1] << 32) | v->w[0];
    if ((v->w[2] >> 31) != 0u) {
        u -= (sv_u128_t)1 << 96; /* two's complement in 96 bits */
    }
    return (sv_i128_t)u;
}

static sv_i128_t u96_value(const tg8a_u96_t *v)
{
    return (sv_i128_t)(((sv_u128_t)v->w[2] << 64) | ((sv_u128_t)v->w[1] << 32) | v->w[0]);
}

static void set_u96(tg8a_u96_t *d, sv_i128_t v)
{
    sv_u128_t u = (sv_u128_t)v; /* mod 2^128, then the low 96 bits */
    d->w[0] = (uint32_t)u;
    d->w[1] = (uint32_t)(u >> 32);
    d->w[2] = (uint32_t)(u >> 64);
}

static void expect_int(sv_t *v, const char *key, sv_i128_t actual)
{
    sv_i128_t e;
    assert_int_equal(sv_expect_int(v, key, &e), 0);
    if (actual != e) {
        print_error("%s: %s = %.0f, expected %.0f\n", v->name, key, (double)actual, (double)e);
        fail();
    }
}

/* Doubles: NaN must match NaN; values that are exactly 0 need an absolute tolerance. */
static void expect_num(sv_t *v, const char *key, double actual, double atol)
{
    double e;
    assert_int_equal(sv_expect_double(v, key, &e), 0);
    if (isnan(e)) {
        if (!isnan(actual)) {
            print_error("%s: %s = %.17g, expected NaN\n", v->name, key, actual);
            fail();
        }
        return;
    }
    tg8a_assert_close_at(actual, e, atol, RTOL, key, __FILE__, __LINE__);
}

static tg8a_status_t feed(tg8a_rs_t *s, const sv_t *v, int use_block)
{
    tg8a_status_t worst = TG8A_OK;
    size_t i = 0;
    while (i < v->n_items) {
        const sv_item_t *it = &v->items[i];
        tg8a_status_t st;
        if (use_block && strcmp(it->tag, "x") != 0) {
            /* a run of the same kind as one DMA block */
            int32_t rate[64], temp[64];
            size_t n = 0;
            int with_t = strcmp(it->tag, "rt") == 0;
            while (i < v->n_items && n < 64 && strcmp(v->items[i].tag, it->tag) == 0) {
                rate[n] = (int32_t)v->items[i].i[0];
                temp[n] = (int32_t)v->items[i].i[1];
                n++;
                i++;
            }
            st = tg8a_rs_add_block(s, rate, with_t ? temp : NULL, n);
        } else {
            if (strcmp(it->tag, "rt") == 0) {
                st = tg8a_rs_add(s, (int32_t)it->i[0], (int32_t)it->i[1]);
            } else if (strcmp(it->tag, "r") == 0) {
                st = tg8a_rs_add_rate(s, (int32_t)it->i[0]);
            } else {
                st = tg8a_rs_add_invalid(s);
            }
            i++;
        }
        if (st != TG8A_OK) {
            worst = st;
        }
    }
    return worst;
}

static void check_vector(const char *path, int use_block)
{
    sv_t v;
    assert_int_equal(sv_load(path, &v), 0);
    tg8a_rs_cfg_t cfg = {sv_param(&v, "scale", 0), sv_param(&v, "offset", 0),
                         sv_param(&v, "temp_scale", 0), sv_param(&v, "temp_offset", 0),
                         sv_param(&v, "bin_lo", 0), sv_param(&v, "bin_width", 0)};
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, &cfg), TG8A_OK);
    assert_int_equal(feed(&s, &v, use_block), TG8A_OK);

    tg8a_rs_raw_t raw;
    assert_int_equal(tg8a_rs_raw(&s, &raw), TG8A_OK);
    expect_int(&v, "r0", raw.r0);
    expect_int(&v, "t0", raw.t0);
    expect_int(&v, "have_r0", raw.have_r0);
    expect_int(&v, "have_t0", raw.have_t0);
    expect_int(&v, "pn", (sv_i128_t)raw.paired.n);
    expect_int(&v, "psr", s96_value(&raw.paired.sr));
    expect_int(&v, "psrr", u96_value(&raw.paired.srr));
    expect_int(&v, "st", s96_value(&raw.st));
    expect_int(&v, "stt", u96_value(&raw.stt));
    expect_int(&v, "srt", s96_value(&raw.srt));
    expect_int(&v, "ron", (sv_i128_t)raw.rate_only.n);
    expect_int(&v, "rosr", s96_value(&raw.rate_only.sr));
    expect_int(&v, "rosrr", u96_value(&raw.rate_only.srr));
    expect_int(&v, "rmin", raw.rmin);
    expect_int(&v, "rmax", raw.rmax);
    expect_int(&v, "tmin", raw.tmin);
    expect_int(&v, "tmax", raw.tmax);
    expect_int(&v, "n_invalid", (sv_i128_t)raw.n_invalid);
    expect_int(&v, "n_under", (sv_i128_t)raw.n_under);
    expect_int(&v, "n_over", (sv_i128_t)raw.n_over);
    assert_false(raw.frozen);
    for (int j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        char k[32];
        tg8a_rs_rsum_t g;
        assert_int_equal(tg8a_rs_raw_bin(&s, (uint32_t)j, &g), TG8A_OK);
        snprintf(k, sizeof k, "bin%d_n", j);
        expect_int(&v, k, (sv_i128_t)g.n);
        snprintf(k, sizeof k, "bin%d_sr", j);
        expect_int(&v, k, s96_value(&g.sr));
        snprintf(k, sizeof k, "bin%d_srr", j);
        expect_int(&v, k, u96_value(&g.srr));
    }

    tg8a_rs_result_t r;
    tg8a_status_t st = tg8a_rs_get(&s, &r);
    assert_int_equal(st, r.rate.n > 0 ? TG8A_OK : TG8A_E_NODATA);
    expect_int(&v, "rate_n", (sv_i128_t)r.rate.n);
    expect_num(&v, "rate_mean", r.rate.mean, 0.0);
    expect_num(&v, "rate_std", r.rate.std, 0.0);
    expect_num(&v, "rate_min", r.rate.min, 0.0);
    expect_num(&v, "rate_max", r.rate.max, 0.0);
    expect_int(&v, "temp_n", (sv_i128_t)r.temp.n);
    expect_num(&v, "temp_mean", r.temp.mean, 0.0);
    expect_num(&v, "temp_std", r.temp.std, 0.0);
    expect_num(&v, "temp_min", r.temp.min, 0.0);
    expect_num(&v, "temp_max", r.temp.max, 0.0);
    expect_int(&v, "n_pairs", (sv_i128_t)r.n_pairs);
    /* a slope of exactly 0 (constant rate) comes out as a rounding residue of the wide
     * integers' conversion: 1e-300 absolute is "zero" on any scale these vectors use */
    expect_num(&v, "slope", r.slope, 1e-300);
    expect_num(&v, "intercept", r.intercept, 1e-300);
    expect_num(&v, "r2", r.r2, 1e-300);
    expect_num(&v, "slope_se", r.slope_se, 1e-300);
    expect_int(&v, "fit_status", r.fit_status);

    tg8a_rs_bins_t b;
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_OK);
    for (int j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        char k[32];
        snprintf(k, sizeof k, "bin%d_mean", j);
        expect_num(&v, k, b.bin[j].mean, 0.0);
        snprintf(k, sizeof k, "bin%d_std", j);
        expect_num(&v, k, b.bin[j].std, 0.0);
        snprintf(k, sizeof k, "bin%d_lo", j);
        expect_num(&v, k, b.bin[j].lo, 0.0);
        snprintf(k, sizeof k, "bin%d_hi", j);
        expect_num(&v, k, b.bin[j].hi, 0.0);
        assert_int_equal(b.bin[j].status, b.bin[j].n > 0 ? TG8A_OK : TG8A_E_NODATA);
        tg8a_rs_rsum_t g;
        assert_int_equal(tg8a_rs_raw_bin(&s, (uint32_t)j, &g), TG8A_OK);
        assert_int_equal(b.bin[j].n, g.n);
    }
    assert_int_equal(b.n_under, raw.n_under);
    assert_int_equal(b.n_over, raw.n_over);
    assert_int_equal(sv_unused(&v), 0);
    sv_free(&v);
}

static void run_vectors(int use_block)
{
    char **paths;
    int n = tg8a_test_list(tg8a_test_path("vectors/stats"), ".stats", &paths);
    assert_true(n > 0);
    int done = 0;
    for (int i = 0; i < n; i++) {
        if (strstr(paths[i], "/runstats_") == NULL) {
            continue;
        }
        check_vector(paths[i], use_block);
        done++;
    }
    tg8a_test_list_free(paths, n);
    assert_true(done >= 10); /* the generator writes 11 runstats cases */
}

static void vectors_per_sample(void **state)
{
    (void)state;
    run_vectors(0);
}

static void vectors_block_form(void **state)
{
    (void)state;
    run_vectors(1);
}

/* The default configuration: unit scales, bins spread over -40 .. +85 deg C. */
static void defaults(void **state)
{
    (void)state;
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    tg8a_rs_bins_t b;
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_OK);
    assert_close(b.bin[0].lo, -40.0, 0.0, 0.0);
    /* 125 / bins is inexact for some bin counts; the edges are lo + j * width */
    assert_close(b.bin[TG8A_RS_TEMP_BINS - 1].hi, 85.0, 1e-12, 0.0);
    tg8a_rs_cfg_t zero;
    memset(&zero, 0, sizeof zero);
    tg8a_rs_t s2;
    assert_int_equal(tg8a_rs_init(&s2, &zero), TG8A_OK);
    /* -40 C and 84.9 C land in the first and last bin, -40.5 and 85 outside */
    assert_int_equal(tg8a_rs_add(&s, 0, -40), TG8A_OK);
    assert_int_equal(tg8a_rs_add(&s, 0, 84), TG8A_OK);
    assert_int_equal(tg8a_rs_add(&s, 0, -41), TG8A_OK);
    assert_int_equal(tg8a_rs_add(&s, 0, 85), TG8A_OK);
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_OK);
    assert_int_equal(b.bin[0].n, 1);
    assert_int_equal(b.bin[TG8A_RS_TEMP_BINS - 1].n, 1);
    assert_int_equal(b.n_under, 1);
    assert_int_equal(b.n_over, 1);
    tg8a_rs_result_t r;
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    assert_close(r.temp.min, -41.0, 0.0, 0.0);
    assert_close(r.temp.max, 85.0, 0.0, 0.0);
}

/* Edges on exact counts: temp = 0.5 * counts, bins of 1 deg C from 0: counts 0,1 -> bin 0,
 * 2,3 -> bin 1 ...; a sample on an edge belongs to the bin above it. */
static void bin_edges(void **state)
{
    (void)state;
    tg8a_rs_cfg_t c = {1.0, 0.0, 0.5, 0.0, 0.0, 1.0};
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, &c), TG8A_OK);
    for (int32_t t = -1; t <= 2 * TG8A_RS_TEMP_BINS; t++) {
        assert_int_equal(tg8a_rs_add(&s, 10 * t, t), TG8A_OK);
    }
    tg8a_rs_bins_t b;
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_OK);
    assert_int_equal(b.n_under, 1);
    assert_int_equal(b.n_over, 1);
    for (int j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        assert_int_equal(b.bin[j].n, 2);
        /* rates 10 * (2j) and 10 * (2j + 1): mean 20 j + 5, std sqrt(50) */
        assert_close(b.bin[j].mean, 20.0 * j + 5.0, 0.0, 1e-15);
        assert_close(b.bin[j].std, sqrt(50.0), 0.0, 1e-15);
        assert_close(b.bin[j].lo, (double)j, 0.0, 0.0);
        assert_close(b.bin[j].hi, (double)j + 1.0, 0.0, 0.0);
    }
}

/* Bin edges at init (the smallest count whose temperature reaches the edge, formed from the
 * double's bits, tg8a_runstats.c) against ceil() of libm, sample by sample on both sides of every
 * edge: negative and fractional edges, and edges far outside the int32 range (a tiny temp_scale:
 * all of int32 falls into one bin). */
static void bin_edges_against_ceil(void **state)
{
    (void)state;
    const tg8a_rs_cfg_t cfgs[] = {
        {1.0, 0.0, 0.37, -3.3, -7.1, 1.13},
        {1.0, 0.0, 1e-9, 0.0, -40.0, 15.625},
        {1.0, 0.0, 3.0, 0.25, -1e3, 250.5},
    };
    for (size_t c = 0; c < sizeof cfgs / sizeof cfgs[0]; c++) {
        const tg8a_rs_cfg_t *g = &cfgs[c];
        tg8a_rs_t s;
        assert_int_equal(tg8a_rs_init(&s, g), TG8A_OK);
        double e[TG8A_RS_TEMP_BINS + 1];
        for (int j = 0; j <= TG8A_RS_TEMP_BINS; j++) {
            e[j] = ceil((g->bin_lo + (double)j * g->bin_width - g->temp_offset) / g->temp_scale);
        }
        uint64_t want[TG8A_RS_TEMP_BINS + 2] = {0}; /* under, the bins, over */
        for (int j = 0; j <= TG8A_RS_TEMP_BINS; j++) {
            for (int d = -1; d <= 1; d++) {
                double tt = e[j] + d;
                int32_t t = tt < (double)INT32_MIN ? INT32_MIN
                            : tt > (double)INT32_MAX ? INT32_MAX
                                                     : (int32_t)tt;
                int k = 0; /* edges at or below t */
                while (k <= TG8A_RS_TEMP_BINS && (double)t >= e[k]) {
                    k++;
                }
                want[k]++;
                assert_int_equal(tg8a_rs_add(&s, 0, t), TG8A_OK);
            }
        }
        tg8a_rs_raw_t raw;
        assert_int_equal(tg8a_rs_raw(&s, &raw), TG8A_OK);
        assert_int_equal(raw.n_under, want[0]);
        assert_int_equal(raw.n_over, want[TG8A_RS_TEMP_BINS + 1]);
        for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
            tg8a_rs_rsum_t b;
            assert_int_equal(tg8a_rs_raw_bin(&s, j, &b), TG8A_OK);
            assert_int_equal(b.n, want[j + 1]);
        }
    }
}

/* One sample, then none with temperature: the read-outs say which values exist. */
static void nodata_and_small_n(void **state)
{
    (void)state;
    tg8a_rs_t s;
    tg8a_rs_result_t r;
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_NODATA);
    assert_int_equal(r.rate.status, TG8A_E_NODATA);
    assert_int_equal(r.rate.n, 0);
    assert_int_equal(r.fit_status, TG8A_E_NODATA);
    assert_int_equal(tg8a_rs_add_invalid(&s), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_NODATA);
    assert_int_equal(r.n_invalid, 1);
    assert_int_equal(tg8a_rs_add_rate(&s, 7), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    assert_int_equal(r.rate.status, TG8A_OK);
    assert_close(r.rate.mean, 7.0, 0.0, 0.0);
    assert_true(isnan(r.rate.std)); /* n - 1 = 0: undefined, not 0 */
    assert_int_equal(r.temp.status, TG8A_E_NODATA);
    assert_int_equal(r.fit_status, TG8A_E_NODATA);
    /* reset keeps the configuration and clears the references */
    assert_int_equal(tg8a_rs_reset(&s), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_NODATA);
    assert_int_equal(r.n_invalid, 0);
    assert_int_equal(tg8a_rs_add_rate(&s, -3), TG8A_OK);
    tg8a_rs_raw_t raw;
    assert_int_equal(tg8a_rs_raw(&s, &raw), TG8A_OK);
    assert_int_equal(raw.r0, -3);
}

/* Why the references and the wide read-out matter: a bias of 2^31 - 100 counts with +-1 count
 * noise. The sample std is exactly sqrt(n / (n - 1)) for alternating +-1; a naive double
 * sum-of-squares formula gives garbage here (the squares are 2^62, their spread 2^32). */
static void no_cancellation(void **state)
{
    (void)state;
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    const int32_t base = INT32_MAX - 100;
    const int n = 100000;
    double naive_s = 0.0, naive_ss = 0.0;
    for (int i = 0; i < n; i++) {
        int32_t v = base + ((i & 1) ? 1 : -1);
        assert_int_equal(tg8a_rs_add(&s, v, -v), TG8A_OK);
        naive_s += (double)v;
        naive_ss += (double)v * (double)v;
    }
    tg8a_rs_result_t r;
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    double expect = sqrt((double)n / (double)(n - 1));
    assert_close(r.rate.std, expect, 0.0, 1e-14);
    assert_close(r.rate.mean, (double)base, 0.0, 1e-15);
    assert_close(r.temp.std, expect, 0.0, 1e-14);
    /* rate = -temp exactly: slope -1, r^2 = 1, no residual */
    assert_close(r.slope, -1.0, 0.0, 1e-15);
    assert_close(r.r2, 1.0, 0.0, 1e-15);
    assert_close(r.slope_se, 0.0, 0.0, 0.0);
    double naive_var = (naive_ss - naive_s * naive_s / n) / (n - 1);
    /* the naive result is off by far more than the tolerance above (often negative) */
    assert_false(fabs(naive_var - expect * expect) < 1e-3);
}

/* Full scale past 2^32 samples. Feeding 2^32 full-scale samples takes minutes under valgrind,
 * so the test places the exact sums of such a run into the state (the struct is visible; this is
 * the test hook) and feeds the last samples for real: the accumulators must take every sample
 * that fits and refuse, without wrapping, the first one that does not. The boundary is computed
 * independently here with 128-bit integers.
 *
 * The run: first sample (INT32_MIN, INT32_MAX) sets r0 and t0; then 2^33 samples of which k are
 * (INT32_MAX, INT32_MIN) -- differences dr = +D, dt = -D with D = 2^32 - 1, product -D^2 -- and
 * the rest repeat the first sample (differences 0). The signed product sum reaches -2^95 first
 * (near k = 2^31), the square sums (k D^2 < 2^96 up to k = 2^32) later. */
static void overflow_past_2_32(void **state)
{
    (void)state;
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_add(&s, INT32_MIN, INT32_MAX), TG8A_OK);
    const sv_i128_t D = ((sv_i128_t)1 << 32) - 1;
    const sv_i128_t k = ((sv_i128_t)1 << 31) - 2;
    const uint64_t n = ((uint64_t)1 << 33) + 1u;
    sv_i128_t sr = k * D, srr = k * D * D, st = -k * D, stt = k * D * D, srt = -k * D * D;
    s.pr.n = n;
    set_u96(&s.pr.sr, sr);
    set_u96(&s.pr.srr, srr);
    set_u96(&s.st, st);
    set_u96(&s.stt, stt);
    set_u96(&s.srt, srt);
    s.rspan = UINT32_MAX; /* the extremes INT32_MIN .. INT32_MAX */
    s.tmin = INT32_MIN;
    tg8a_rs_result_t r;
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    assert_int_equal(r.rate.n, n);
    assert_close(r.rate.mean, (double)INT32_MIN + (double)k * (double)D / (double)n, 0.0, 1e-15);

    const sv_i128_t lim_u = (sv_i128_t)1 << 96, lim_s = (sv_i128_t)1 << 95;
    uint64_t accepted = 0;
    tg8a_status_t last = TG8A_OK;
    for (int i = 0; i < 8 && last == TG8A_OK; i++) {
        int fits = srr + D * D < lim_u && stt + D * D < lim_u && srt - D * D >= -lim_s;
        last = tg8a_rs_add(&s, INT32_MAX, INT32_MIN);
        assert_int_equal(last, fits ? TG8A_OK : TG8A_E_OVERFLOW);
        if (fits) {
            sr += D;
            srr += D * D;
            st -= D;
            stt += D * D;
            srt -= D * D;
            accepted++;
        }
    }
    /* (2^31 + 1) D^2 < 2^95 < (2^31 + 2) D^2: three more samples fit, the fourth does not */
    assert_int_equal(last, TG8A_E_OVERFLOW);
    assert_int_equal(accepted, 3);
    /* nothing wrapped: the sums are exactly those of the accepted samples */
    assert_true(s96_value(&s.pr.sr) == sr);
    assert_true(u96_value(&s.pr.srr) == srr);
    assert_true(s96_value(&s.st) == st);
    assert_true(u96_value(&s.stt) == stt);
    assert_true(s96_value(&s.srt) == srt);
    assert_int_equal(s.pr.n, n + accepted);
    /* frozen: further samples change nothing, and the read-outs say so */
    assert_int_equal(tg8a_rs_add(&s, 0, 0), TG8A_E_OVERFLOW);
    assert_int_equal(tg8a_rs_add_rate(&s, 0), TG8A_E_OVERFLOW);
    assert_int_equal(s.pr.n, n + accepted);
    assert_int_equal(s.ro.n, 0);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_OVERFLOW);
    assert_int_equal(r.rate.status, TG8A_E_OVERFLOW);
    assert_int_equal(r.temp.status, TG8A_E_OVERFLOW);
    assert_int_equal(r.fit_status, TG8A_E_OVERFLOW);
    assert_true(r.rate.n > ((uint64_t)1 << 32));
    tg8a_rs_raw_t raw;
    assert_int_equal(tg8a_rs_raw(&s, &raw), TG8A_OK);
    assert_true(raw.frozen);
    /* the values are still the exact ones of the accepted samples: the rate is INT32_MIN or
     * INT32_MAX, a fraction p at the top: mean INT32_MIN + p D, std D sqrt(p (1-p) n / (n-1));
     * rate = INT32_MIN + INT32_MAX - temp exactly, so slope -1 and r^2 = 1 */
    double nn = (double)(n + accepted), p = ((double)k + (double)accepted) / nn;
    assert_close(r.rate.mean, (double)INT32_MIN + p * (double)D, 0.0, 1e-15);
    /* std from exact numerators: ~1e-15; the closed form here rounds a little more */
    assert_close(r.rate.std, (double)D * sqrt(p * (1.0 - p) * nn / (nn - 1.0)), 0.0, 1e-12);
    assert_close(r.slope, -1.0, 0.0, 1e-15);
    assert_close(r.r2, 1.0, 0.0, 1e-15);
}

/* The rate-only sums and a bin overflow on their own: a frozen bin does not stop the others. */
static void overflow_rate_only_and_bin(void **state)
{
    (void)state;
    tg8a_rs_t s;
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_add_rate(&s, INT32_MIN), TG8A_OK);
    const sv_i128_t D = ((sv_i128_t)1 << 32) - 1;
    sv_i128_t lim = ((sv_i128_t)1 << 96);
    set_u96(&s.ro.srr, lim - D * D); /* one more full-scale square fits, exactly to 2^96 - ... */
    /* lim - D^2 + D^2 = 2^96 does not fit: the add must refuse */
    assert_int_equal(tg8a_rs_add_rate(&s, INT32_MAX), TG8A_E_OVERFLOW);
    assert_true(u96_value(&s.ro.srr) == lim - D * D);
    assert_int_equal(s.ro.n, 1);

    /* a bin: temperature 0 (bin of -40..85 at 0 C) with its square sum preloaded */
    tg8a_rs_t b;
    assert_int_equal(tg8a_rs_init(&b, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_add(&b, INT32_MIN, 0), TG8A_OK);
    int bin0 = -1;
    for (int j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        if (b.bin[j].s.n == 1u) {
            bin0 = j;
        }
    }
    assert_true(bin0 >= 0);
    set_u96(&b.bin[bin0].s.srr, lim - D * D + 1);
    assert_int_equal(tg8a_rs_add(&b, INT32_MAX, 0), TG8A_E_OVERFLOW);
    assert_int_equal(b.bin[bin0].s.n, 1);
    /* the main sums took the sample; another bin still works */
    assert_int_equal(b.pr.n, 2);
    assert_int_equal(tg8a_rs_add(&b, 5, 80), TG8A_OK);
    tg8a_rs_bins_t out;
    assert_int_equal(tg8a_rs_get_bins(&b, &out), TG8A_E_OVERFLOW);
    assert_int_equal(out.bin[bin0].status, TG8A_E_OVERFLOW);
    assert_int_equal(out.bin[TG8A_RS_TEMP_BINS - 1].status, TG8A_OK);
    tg8a_rs_result_t r;
    assert_int_equal(tg8a_rs_get(&b, &r), TG8A_OK);
}

/* Read-outs in units that are not normal doubles are errors (issue 8), not inf or 0. At scale
 * 1e300 a mean of 1e9 counts is 1e309; at 1e-200 per count over 1e200 degC per count the slope
 * (units per degC) is 1e-400 times the count slope. In range, the values are unchanged. */
static void range_errors(void **state)
{
    (void)state;
    tg8a_rs_t s;
    tg8a_rs_result_t r;
    tg8a_rs_bins_t b;
    /* overflow of the rate statistics, of a bin and of the fit's intercept */
    tg8a_rs_cfg_t big = {1e300, 0.0, 0.01, 0.0, -1000.0, 1e5};
    assert_int_equal(tg8a_rs_init(&s, &big), TG8A_OK);
    for (int32_t i = 0; i < 100; i++) {
        assert_int_equal(tg8a_rs_add(&s, 1000000000 + (i % 7) * 3, 2500 + i), TG8A_OK);
    }
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_RANGE);
    assert_int_equal(r.rate.status, TG8A_E_RANGE);
    assert_true(r.rate.mean == 0.0);
    assert_int_equal(r.temp.status, TG8A_OK); /* 25..26 degC: in range */
    assert_int_equal(r.fit_status, TG8A_E_RANGE);
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_E_RANGE);
    assert_int_equal(b.bin[0].status, TG8A_E_RANGE);
    assert_int_equal(b.bin[0].n, 100);

    /* underflow of the fit's slope and its standard error */
    tg8a_rs_cfg_t tiny = {1e-200, 0.0, 1e200, 0.0, -1e300, 1e299};
    assert_int_equal(tg8a_rs_init(&s, &tiny), TG8A_OK);
    for (int32_t i = 0; i < 100; i++) {
        assert_int_equal(tg8a_rs_add(&s, (i % 7) * 3 + i, i), TG8A_OK);
    }
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_RANGE);
    assert_int_equal(r.rate.status, TG8A_OK); /* 1e-200 units per count is a normal double */
    assert_true(r.rate.mean > 0.0);
    assert_int_equal(r.fit_status, TG8A_E_RANGE);
    assert_true(r.slope == 0.0 && r.slope_se == 0.0);

    /* a subnormal scale: a nonzero mean that flushes */
    tg8a_rs_cfg_t sub = {1e-310, 0.0, 0.0, 0.0, 0.0, 0.0};
    assert_int_equal(tg8a_rs_init(&s, &sub), TG8A_OK);
    assert_int_equal(tg8a_rs_add_rate(&s, 3), TG8A_OK);
    assert_int_equal(tg8a_rs_add_rate(&s, 5), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_RANGE);
    assert_int_equal(r.rate.status, TG8A_E_RANGE);

    /* exact zeros are not underflows: a constant rate at a tiny scale */
    assert_int_equal(tg8a_rs_init(&s, &tiny), TG8A_OK);
    for (int32_t i = 0; i < 10; i++) {
        assert_int_equal(tg8a_rs_add_rate(&s, 0), TG8A_OK);
    }
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    assert_true(r.rate.mean == 0.0 && r.rate.std == 0.0);

    /* in range the formula is the one it was: mean = (r0 + S1 / n) * scale + offset */
    tg8a_rs_cfg_t mid = {1e150, 2.0, 0.0, 0.0, 0.0, 0.0};
    assert_int_equal(tg8a_rs_init(&s, &mid), TG8A_OK);
    assert_int_equal(tg8a_rs_add_rate(&s, 1000), TG8A_OK);
    assert_int_equal(tg8a_rs_add_rate(&s, 1003), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
    assert_true(r.rate.mean == (1000.0 + 3.0 / 2.0) * 1e150 + 2.0);

    /* the windowed mean of the octave module: 1e9 counts at 1e300 overflow, 3 counts at a
     * subnormal 1e-310 flush; a zero mean at that scale is exact */
    tg8a_oct_t o;
    tg8a_oct_cfg_t ob = {1e300, 0.0, 0, 0};
    double mean = -1.0;
    uint64_t lag = 7u;
    assert_int_equal(tg8a_oct_init(&o, &ob), TG8A_OK);
    assert_int_equal(tg8a_oct_add(&o, 1000000000), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&o, 0, &mean, &lag), TG8A_E_RANGE);
    assert_true(mean == -1.0 && lag == 7u); /* left unchanged */
    tg8a_oct_cfg_t os = {1e-310, 0.0, 0, 0};
    assert_int_equal(tg8a_oct_init(&o, &os), TG8A_OK);
    assert_int_equal(tg8a_oct_add(&o, 3), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&o, 0, &mean, &lag), TG8A_E_RANGE);
    assert_int_equal(tg8a_oct_add(&o, -3), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&o, 1, &mean, &lag), TG8A_OK);
    assert_true(mean == 0.0);
    /* and at 1e-200 a small mean is still a normal double */
    tg8a_oct_cfg_t o2 = {1e-200, 0.0, 0, 0};
    assert_int_equal(tg8a_oct_init(&o, &o2), TG8A_OK);
    assert_int_equal(tg8a_oct_add(&o, 3), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&o, 0, &mean, &lag), TG8A_OK);
    assert_true(mean == 3.0 * 1e-200);
}

/* The exact paired sums (open partial included) against the ones a test kept itself. */
static void paired_sums_are(const tg8a_rs_t *s, tg8a_rs_raw_t *raw, uint64_t n, sv_i128_t sr,
                            sv_i128_t srr, sv_i128_t st, sv_i128_t stt, sv_i128_t srt)
{
    assert_int_equal(tg8a_rs_raw(s, raw), TG8A_OK);
    assert_int_equal(raw->paired.n, n);
    assert_true(s96_value(&raw->paired.sr) == sr && u96_value(&raw->paired.srr) == srr);
    assert_true(s96_value(&raw->st) == st && u96_value(&raw->stt) == stt);
    assert_true(s96_value(&raw->srt) == srt);
}

/* The partial sums of the sample path (tg8a_runstats.c) against sums kept here sample by sample
 * in 128-bit integers: 300000 samples whose temperature wanders across bin edges and out of the
 * bins, whose rate makes rare large jumps (new extremes, differences up to 2^29, so partials of
 * only a few samples), interleaved with rate-only samples and block adds, and read out in the
 * middle of open partials. Every sum must be exact at every check; nothing is tolerated. */
static void partial_sums_exact(void **state)
{
    (void)state;
    tg8a_rs_t s;
    tg8a_rs_cfg_t cfg = {0x1p-14, 0.0, 0.5, 0.0, 0.0, 0.0}; /* bins of 15.6 degC = 31 counts */
    assert_int_equal(tg8a_rs_init(&s, &cfg), TG8A_OK);
    rng_t g;
    rng_seed(&g, 12);
    int have = 0;
    int32_t r0 = 0, t0 = 0;
    sv_i128_t sr = 0, srr = 0, st = 0, stt = 0, srt = 0, ro_sr = 0, ro_srr = 0;
    uint64_t npr = 0, nro = 0;
    int32_t temp = 0, base = 100;
    enum { BLK = 37 };
    int32_t br[BLK], bt[BLK];
    int nb = 0, checks = 0;
    for (int i = 0; i < 300000; i++) {
        uint64_t u = rng_next(&g);
        /* the temperature: a slow random walk over -60..200 counts (bins from -80) */
        if ((u & 0xFFu) == 0u) {
            temp += ((u >> 8) & 1u) ? 1 : -1;
            temp = temp < -60 ? -60 : temp > 200 ? 200 : temp;
        }
        int32_t rate = base + (int32_t)((u >> 16) % 2001u) - 1000;
        if (((u >> 40) & 0x3FFFu) == 0u) {
            base = (int32_t)((u >> 32) & 0x1FFFFFFFu) - (1 << 28); /* a rare big jump */
        }
        int rate_only = ((u >> 56) & 0x3Fu) == 0u;
        if (!have) {
            r0 = rate;
            t0 = temp;
            have = 1;
        }
        if (rate_only) {
            if (nb > 0) { /* keep the order of the samples */
                assert_int_equal(tg8a_rs_add_block(&s, br, bt, (size_t)nb), TG8A_OK);
                nb = 0;
            }
            assert_int_equal(tg8a_rs_add_rate(&s, rate), TG8A_OK);
            nro++;
            ro_sr += (sv_i128_t)rate - r0;
            ro_srr += ((sv_i128_t)rate - r0) * ((sv_i128_t)rate - r0);
            continue;
        }
        sv_i128_t dr = (sv_i128_t)rate - r0, dt = (sv_i128_t)temp - t0;
        npr++;
        sr += dr;
        srr += dr * dr;
        st += dt;
        stt += dt * dt;
        srt += dr * dt;
        if (i < 150000) {
            assert_int_equal(tg8a_rs_add(&s, rate, temp), TG8A_OK);
        } else {
            br[nb] = rate;
            bt[nb] = temp;
            if (++nb == BLK) {
                assert_int_equal(tg8a_rs_add_block(&s, br, bt, BLK), TG8A_OK);
                nb = 0;
            }
        }
        if ((i % 9973) == 0) {
            if (nb > 0) {
                assert_int_equal(tg8a_rs_add_block(&s, br, bt, (size_t)nb), TG8A_OK);
                nb = 0;
            }
            tg8a_rs_raw_t raw;
            paired_sums_are(&s, &raw, npr, sr, srr, st, stt, srt);
            assert_int_equal(raw.rate_only.n, nro);
            assert_true(s96_value(&raw.rate_only.sr) == ro_sr);
            assert_true(u96_value(&raw.rate_only.srr) == ro_srr);
            /* the bins and the under/over counts add up to the paired samples */
            tg8a_rs_bins_t b;
            assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_OK);
            uint64_t tot = b.n_under + b.n_over;
            for (int j = 0; j < TG8A_RS_TEMP_BINS; j++) {
                tot += b.bin[j].n;
            }
            assert_int_equal(tot, npr);
            assert_int_equal(b.n_under, raw.n_under);
            checks++;
        }
    }
    assert_true(checks > 20);
}

/* Rate-only blocks (tg8a_rs_add_block with no temperature: chunks of 256 summed at once while
 * they stay within the extremes) against sums kept here sample by sample in 128-bit integers, and
 * against the same samples added one by one: white noise with rare jumps (new extremes inside a
 * chunk: that chunk goes one by one), a stretch whose extremes span more than 2^24 (every chunk
 * one by one), blocks of 1..1500 samples (chunk tails), paired samples between them (an open
 * partial that a new rate-only extreme must close). Every sum and extreme must be exact, and the
 * two feeds' raw states and read-outs identical. */
static void rate_only_blocks_exact(void **state)
{
    (void)state;
    tg8a_rs_cfg_t cfg = {0x1p-14, 0.0, 0.5, 0.0, 0.0, 0.0};
    tg8a_rs_t s, one;
    assert_int_equal(tg8a_rs_init(&s, &cfg), TG8A_OK);
    assert_int_equal(tg8a_rs_init(&one, &cfg), TG8A_OK);
    rng_t g;
    rng_seed(&g, 77);
    enum { MAXB = 1500 };
    static int32_t buf[MAXB];
    int have = 0;
    int32_t r0 = 0, rmin = 0, rmax = 0, base = 0;
    sv_i128_t ro_sr = 0, ro_srr = 0;
    uint64_t nro = 0, npr = 0;
    /* first: new extremes one count beyond the old ones in the middle of a chunk (the first
     * chunk sets the references and extremes 0..6) */
    have = 1;
    rmax = 6;
    for (int k = 0; k < 3; k++) {
        for (size_t i = 0; i < 512; i++) {
            buf[i] = rmin + (int32_t)(i % 7u);
        }
        buf[300] = k == 0 ? buf[300] : k == 1 ? rmax + 1 : rmin - 1;
        for (size_t i = 0; i < 512; i++) {
            ro_sr += (sv_i128_t)buf[i] - r0;
            ro_srr += ((sv_i128_t)buf[i] - r0) * ((sv_i128_t)buf[i] - r0);
            nro++;
            assert_int_equal(tg8a_rs_add_rate(&one, buf[i]), TG8A_OK);
        }
        rmax = k == 1 ? rmax + 1 : rmax;
        rmin = k == 2 ? rmin - 1 : rmin;
        assert_int_equal(tg8a_rs_add_block(&s, buf, NULL, 512), TG8A_OK);
        tg8a_rs_raw_t a;
        assert_int_equal(tg8a_rs_raw(&s, &a), TG8A_OK);
        assert_int_equal(a.rmin, rmin);
        assert_int_equal(a.rmax, rmax);
        assert_true(s96_value(&a.rate_only.sr) == ro_sr && u96_value(&a.rate_only.srr) == ro_srr);
    }
    for (int round = 0; round < 600; round++) {
        uint64_t u = rng_next(&g);
        size_t nb = 1u + (size_t)(u % MAXB);
        int wide = round >= 200 && round < 260; /* extremes 2^25 apart */
        for (size_t i = 0; i < nb; i++) {
            uint64_t v = rng_next(&g);
            if ((v & 0x1FFFu) == 0u) {
                base += (int32_t)((v >> 13) % 20001u) - 10000; /* a jump: new extremes */
            }
            int32_t r = base + (int32_t)((v >> 32) % 4001u) - 2000;
            if (wide && (v & 0xFFFu) == 1u) {
                r = (v >> 20) & 1u ? (1 << 25) : -(1 << 25);
            }
            buf[i] = r;
            if (!have) {
                r0 = rmin = rmax = r;
                have = 1;
            }
            rmin = r < rmin ? r : rmin;
            rmax = r > rmax ? r : rmax;
            ro_sr += (sv_i128_t)r - r0;
            ro_srr += ((sv_i128_t)r - r0) * ((sv_i128_t)r - r0);
            nro++;
            assert_int_equal(tg8a_rs_add_rate(&one, r), TG8A_OK);
        }
        assert_int_equal(tg8a_rs_add_block(&s, buf, NULL, nb), TG8A_OK);
        if ((u >> 40) % 3u == 0u) { /* a few paired samples inside the extremes: a partial opens */
            for (int k = 0; k < 5; k++) {
                int32_t r = rmin + (int32_t)(((uint32_t)rmax - (uint32_t)rmin) / 2u);
                assert_int_equal(tg8a_rs_add(&s, r, 40), TG8A_OK);
                assert_int_equal(tg8a_rs_add(&one, r, 40), TG8A_OK);
                npr++;
            }
        }
    }
    tg8a_rs_raw_t a, b;
    assert_int_equal(tg8a_rs_raw(&s, &a), TG8A_OK);
    assert_int_equal(tg8a_rs_raw(&one, &b), TG8A_OK);
    assert_int_equal(a.rate_only.n, nro);
    assert_true(s96_value(&a.rate_only.sr) == ro_sr);
    assert_true(u96_value(&a.rate_only.srr) == ro_srr);
    assert_int_equal(a.rmin, rmin);
    assert_int_equal(a.rmax, rmax);
    assert_int_equal(a.paired.n, npr);
    assert_true(memcmp(&a.paired, &b.paired, sizeof a.paired) == 0);
    assert_true(memcmp(&a.rate_only, &b.rate_only, sizeof a.rate_only) == 0);
    assert_int_equal(a.r0, b.r0);
    assert_int_equal(b.rmin, rmin);
    assert_int_equal(b.rmax, rmax);
    tg8a_rs_result_t ra, rb;
    memset(&ra, 0, sizeof ra); /* the padding too, for the memcmp below */
    memset(&rb, 0, sizeof rb);
    assert_int_equal(tg8a_rs_get(&s, &ra), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&one, &rb), TG8A_OK);
    assert_true(memcmp(&ra, &rb, sizeof ra) == 0);
}

/* The block path at the partial's bound: every difference from the references at +-(2^16 - 1),
 * the largest magnitude of its class (B = 16: partials of 2^15 samples), so the windows span
 * 2^17 - 2 counts and the block loop's offset sums come within 2^17 of 2^32 before they are
 * moved to the references' terms (tg8a_runstats.c, run_add). The rate and the temperature jump
 * between the window's two ends in a pattern whose square and product sums no shortcut gets
 * right; blocks of odd lengths end runs anywhere in a partial. Sums exact, against 128-bit ones
 * kept here. */
static void block_runs_at_the_bound(void **state)
{
    (void)state;
    tg8a_rs_t s;
    tg8a_rs_cfg_t cfg = {1.0, 0.0, 1e-9, 0.0, 0.0, 0.0}; /* +-2^16 counts: one bin */
    assert_int_equal(tg8a_rs_init(&s, &cfg), TG8A_OK);
    const int32_t D = 65535, R0 = -123456, T0 = 7777;
    int32_t br[61], bt[61];
    sv_i128_t sr = 0, srr = 0, st = 0, stt = 0, srt = 0;
    uint64_t n = 0;
    rng_t g;
    rng_seed(&g, 99);
    assert_int_equal(tg8a_rs_add(&s, R0, T0), TG8A_OK); /* the references */
    n++;
    for (int blk = 0; blk < 4000; blk++) {
        size_t nb = 1u + (size_t)(rng_next(&g) % 61u);
        for (size_t j = 0; j < nb; j++) {
            uint64_t u = rng_next(&g);
            int32_t dr = (u & 1u) ? D : -D, dt = (u & 2u) ? D : -D;
            if ((u & 0x1Cu) == 0u) {
                dr = (int32_t)((u >> 8) % (2u * (uint32_t)D + 1u)) - D; /* inside, anywhere */
            }
            br[j] = R0 + dr;
            bt[j] = T0 + dt;
            sr += dr;
            srr += (sv_i128_t)dr * dr;
            st += dt;
            stt += (sv_i128_t)dt * dt;
            srt += (sv_i128_t)dr * dt;
            n++;
        }
        assert_int_equal(tg8a_rs_add_block(&s, br, bt, nb), TG8A_OK);
    }
    tg8a_rs_raw_t raw;
    paired_sums_are(&s, &raw, n, sr, srr, st, stt, srt);
    tg8a_rs_rsum_t b;
    uint32_t bin = TG8A_RS_TEMP_BINS;
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        assert_int_equal(tg8a_rs_raw_bin(&s, j, &b), TG8A_OK);
        if (b.n != 0u) {
            bin = j;
        }
    }
    assert_true(bin < TG8A_RS_TEMP_BINS); /* all in one bin, with the same rate sums */
    assert_int_equal(tg8a_rs_raw_bin(&s, bin, &b), TG8A_OK);
    assert_int_equal(b.n, n);
    assert_true(s96_value(&b.sr) == sr && u96_value(&b.srr) == srr);
}

/* The careful path's all-or-nothing add when any one of the five main sums is the one that cannot
 * take the sample: each is preloaded so that exactly the next full-scale sample overflows it, and
 * the refused sample must leave all five sums (and the count) as they were, the ones added before
 * the refusal undone. */
static void refused_add_undone(void **state)
{
    (void)state;
    const sv_i128_t D = ((sv_i128_t)1 << 32) - 1; /* the sample's differences: +D and -D */
    const sv_i128_t lim = (sv_i128_t)1 << 96, slim = (sv_i128_t)1 << 95;
    for (int which = 0; which < 5; which++) {
        tg8a_rs_t s;
        assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
        assert_int_equal(tg8a_rs_add(&s, INT32_MIN, INT32_MAX), TG8A_OK); /* the references */
        /* the sample (INT32_MAX, INT32_MIN): dr = +D, dt = -D, product -D^2 */
        tg8a_u96_t *acc[5] = {&s.pr.sr, &s.pr.srr, &s.st, &s.stt, &s.srt};
        sv_i128_t edge[5] = {slim - D, lim - D * D, -slim + D - 1, lim - D * D, -slim + D * D - 1};
        set_u96(acc[which], edge[which]);
        tg8a_u96_t before[5];
        for (int j = 0; j < 5; j++) {
            before[j] = *acc[j];
        }
        uint64_t n = s.pr.n;
        assert_int_equal(tg8a_rs_add(&s, INT32_MAX, INT32_MIN), TG8A_E_OVERFLOW);
        for (int j = 0; j < 5; j++) {
            assert_memory_equal(acc[j]->w, before[j].w, sizeof before[j].w);
        }
        assert_int_equal(s.pr.n, n);
    }
}

static void bad_arguments(void **state)
{
    (void)state;
    tg8a_rs_t s;
    tg8a_rs_result_t r;
    tg8a_rs_bins_t b;
    tg8a_rs_raw_t raw;
    int32_t x[2] = {1, 2};
    assert_int_equal(tg8a_rs_init(NULL, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_reset(NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add(NULL, 0, 0), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add_rate(NULL, 0), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add_block(NULL, x, x, 2), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add_invalid(NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_get(NULL, &r), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_get_bins(NULL, &b), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_raw(NULL, &raw), TG8A_E_NULL);
    /* an uninitialised state is refused, whatever its bytes */
    memset(&s, 0xA5, sizeof s);
    assert_int_equal(tg8a_rs_reset(&s), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_add(&s, 0, 0), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_add_rate(&s, 0), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_add_block(&s, x, NULL, 2), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_add_invalid(&s), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_get_bins(&s, &b), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_raw(&s, &raw), TG8A_E_STATE);
    assert_int_equal(tg8a_rs_init(&s, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_get_bins(&s, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_raw(&s, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add_block(&s, NULL, NULL, 1), TG8A_E_NULL);
    assert_int_equal(tg8a_rs_add_block(&s, NULL, NULL, 0), TG8A_OK);
    /* bad configurations: nothing is initialised, the old state stays usable */
    const double bad[] = {-1.0, NAN, INFINITY};
    for (size_t i = 0; i < 3; i++) {
        tg8a_rs_cfg_t c;
        memset(&c, 0, sizeof c);
        c.scale = bad[i];
        assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
        memset(&c, 0, sizeof c);
        c.temp_scale = bad[i];
        assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
        memset(&c, 0, sizeof c);
        c.bin_width = bad[i];
        assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
        if (i > 0) { /* offsets may be negative, not non-finite */
            memset(&c, 0, sizeof c);
            c.offset = bad[i];
            assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
            memset(&c, 0, sizeof c);
            c.temp_offset = bad[i];
            assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
            memset(&c, 0, sizeof c);
            c.bin_lo = bad[i];
            c.bin_width = 1.0;
            assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
        }
    }
    tg8a_rs_cfg_t c = {1.0, 0.0, 1.0, 0.0, 0.0, 1e308}; /* the last edge is not finite */
    assert_int_equal(tg8a_rs_init(&s, &c), TG8A_E_ARG);
    assert_int_equal(tg8a_rs_add(&s, 1, 1), TG8A_OK);
    assert_int_equal(tg8a_rs_get(&s, &r), TG8A_OK);
}

/* ---- tg8a_oct_window_mean ---------------------------------------------------------------- */

/* The window ends at the level's latest phase point: the current sample while 2^k <= P, else
 * the last segment position that is a multiple of 2^k / P. */
static void window_mean_direct(void **state)
{
    (void)state;
    enum { N = 5000 };
    static int32_t x[N];
    static int seg_pos[N];
    rng_t g;
    rng_seed(&g, 7);
    tg8a_oct_cfg_t cfg = {0.125, 0.01, 0, 0};
    tg8a_oct_t s;
    assert_int_equal(tg8a_oct_init(&s, &cfg), TG8A_OK);
    double mean;
    uint64_t lag;
    assert_int_equal(tg8a_oct_window_mean(&s, 0, &mean, &lag), TG8A_E_NODATA);
    int pos = 0, checks = 0;
    for (int i = 0; i < N; i++) {
        /* a gap now and then: windows never reach into the previous segment */
        if (i == 1700 || i == 3333) {
            assert_int_equal(tg8a_oct_gap(&s), TG8A_OK);
            pos = 0;
            for (uint32_t k = 0; k < 4; k++) {
                assert_int_equal(tg8a_oct_window_mean(&s, k, &mean, &lag), TG8A_E_NODATA);
            }
        }
        /* large values: the window sums need 64 bits */
        x[i] = (int32_t)(rng_next(&g) >> 33) - (1 << 30) + (int32_t)(i * 1000);
        assert_int_equal(tg8a_oct_add(&s, x[i]), TG8A_OK);
        seg_pos[i] = ++pos;
        for (uint32_t k = 0; k < 12 && k < TG8A_OCT_LEVELS; k++) {
            uint64_t m = (uint64_t)1 << k;
            uint64_t stride = m > TG8A_OCT_PHASES ? m / TG8A_OCT_PHASES : 1;
            uint64_t exp_lag = (uint64_t)pos % stride;
            uint64_t last = (uint64_t)pos - exp_lag;
            tg8a_status_t st = tg8a_oct_window_mean(&s, k, &mean, &lag);
            if (last < m) {
                assert_int_equal(st, TG8A_E_NODATA);
                continue;
            }
            assert_int_equal(st, TG8A_OK);
            assert_int_equal(lag, exp_lag);
            int64_t sum = 0;
            int end = i - (int)exp_lag; /* index of the sample at the window's end */
            for (int j = end - (int)m + 1; j <= end; j++) {
                sum += x[j];
            }
            assert_true(seg_pos[end - (int)m + 1] >= 1); /* inside the segment */
            /* the same expression as the library: exact integer sum, one division by 2^k
             * (exact), one multiplication */
            double expect = (double)sum / (double)m * 0.125;
            assert_close(mean, expect, 0.0, 0.0);
            checks++;
        }
    }
    assert_true(checks > 40000);
    /* NULL outputs are allowed; bad level and pointers are not */
    assert_int_equal(tg8a_oct_window_mean(&s, 0, NULL, NULL), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&s, TG8A_OCT_LEVELS, &mean, &lag), TG8A_E_ARG);
    assert_int_equal(tg8a_oct_window_mean(NULL, 0, &mean, &lag), TG8A_E_NULL);
    tg8a_oct_t u;
    memset(&u, 0x5A, sizeof u);
    assert_int_equal(tg8a_oct_window_mean(&u, 0, &mean, &lag), TG8A_E_STATE);
}

/* An invalid sample ends the segment like a gap. */
static void window_mean_invalid(void **state)
{
    (void)state;
    tg8a_oct_t s;
    assert_int_equal(tg8a_oct_init(&s, NULL), TG8A_OK);
    for (int i = 0; i < 4; i++) {
        assert_int_equal(tg8a_oct_add(&s, 10), TG8A_OK);
    }
    double mean;
    assert_int_equal(tg8a_oct_window_mean(&s, 2, &mean, NULL), TG8A_OK);
    assert_close(mean, 10.0, 0.0, 0.0);
    assert_int_equal(tg8a_oct_add_invalid(&s), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&s, 0, &mean, NULL), TG8A_E_NODATA);
    assert_int_equal(tg8a_oct_add(&s, -6), TG8A_OK);
    assert_int_equal(tg8a_oct_window_mean(&s, 0, &mean, NULL), TG8A_OK);
    assert_close(mean, -6.0, 0.0, 0.0);
    assert_int_equal(tg8a_oct_window_mean(&s, 1, &mean, NULL), TG8A_E_NODATA);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(vectors_per_sample),
        cmocka_unit_test(vectors_block_form),
        cmocka_unit_test(defaults),
        cmocka_unit_test(bin_edges),
        cmocka_unit_test(bin_edges_against_ceil),
        cmocka_unit_test(nodata_and_small_n),
        cmocka_unit_test(no_cancellation),
        cmocka_unit_test(overflow_past_2_32),
        cmocka_unit_test(overflow_rate_only_and_bin),
        cmocka_unit_test(bad_arguments),
        cmocka_unit_test(range_errors),
        cmocka_unit_test(partial_sums_exact),
        cmocka_unit_test(rate_only_blocks_exact),
        cmocka_unit_test(window_mean_direct),
        cmocka_unit_test(window_mean_invalid),
        cmocka_unit_test(block_runs_at_the_bound),
        cmocka_unit_test(refused_add_undone),
    };
    return cmocka_run_group_tests_name("runstats_" TG8A_VARIANT, tests, NULL, NULL);
}
