/* The block paths of analyze's load (docs/DESIGN.md section 4.3) against the sample-by-sample
 * paths they replace: src_read_ints/src_read_values against src_next on random binary records
 * (every format, several channel layouts, trailing bytes, NaN and Inf among the float bit
 * patterns, random block sizes), and win_run against win_event calls on random windows. The
 * sample-by-sample functions are the references: they are what every record went through before
 * the block paths, and tests/test_host_source.c checks them against hand-made records. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analyze/window.h"
#include "record/source.h"
#include "sim/rng.h"

static src_opts_t bin_opts(src_format_t f, long channels, long channel, long temp_channel)
{
    src_opts_t o;
    src_opts_default(&o);
    o.format = f;
    o.channels = channels;
    o.channel = channel;
    o.temp_channel = temp_channel;
    return o;
}

/* The same bits, or both not finite (a NaN's payload is not a value). */
static void assert_same_double(double a, double b)
{
    if (!isfinite(a) || !isfinite(b)) {
        assert_int_equal(isfinite(a), isfinite(b));
        if (isinf(a) || isinf(b)) {
            assert_true(a == b);
        }
        return;
    }
    assert_memory_equal(&a, &b, sizeof a);
}

/* One record through src_next and through the bulk read (ints: src_read_ints), frame by frame. */
static void compare_record(const unsigned char *bytes, size_t len, const src_opts_t *o, int ints,
                           rng_t *r)
{
    const char *path = tg8a_test_write_tmp(bytes, len);
    char msg[512];
    src_t *a = src_open(path, o, msg, sizeof msg);
    src_t *b = src_open(path, o, msg, sizeof msg);
    assert_non_null(a);
    assert_non_null(b);
    enum { CAP = 6000 };
    double *v = malloc(CAP * sizeof *v), *t = malloc(CAP * sizeof *t);
    int32_t *iv = malloc(CAP * sizeof *iv), *it = malloc(CAP * sizeof *it);
    assert_true(v != NULL && t != NULL && iv != NULL && it != NULL);
    for (;;) {
        size_t max = 1 + (size_t)(rng_next(r) % (rng_next(r) % 2 ? 7u : (uint64_t)CAP));
        long n = ints ? src_read_ints(b, iv, o->temp_channel >= 0 ? it : NULL, max)
                      : src_read_values(b, v, o->temp_channel >= 0 ? t : NULL, max);
        assert_true(n >= 0 && (size_t)n <= max);
        for (long i = 0; i < n; i++) {
            src_sample_t smp;
            src_event_t ev = src_next(a, &smp);
            double val = ints ? (double)iv[i] : v[i];
            if (!isfinite(val)) {
                assert_int_equal(ev, SRC_INVALID);
                continue;
            }
            assert_int_equal(ev, SRC_SAMPLE);
            assert_same_double(val, smp.value);
            assert_int_equal((smp.flags & SRC_F_INTEGER) != 0u,
                             o->format == SRC_I16LE || o->format == SRC_I32LE);
            if (o->temp_channel >= 0) {
                double tv = ints ? (double)it[i] : t[i];
                assert_int_equal((smp.flags & SRC_F_TEMP) != 0u, isfinite(tv) != 0);
                if (isfinite(tv)) {
                    assert_same_double(tv, smp.temp);
                }
            }
        }
        assert_true(src_position(a) == src_position(b));
        if (n == 0) {
            src_sample_t smp;
            assert_int_equal(src_next(a, &smp), SRC_END);
            assert_string_equal(src_warning(a), src_warning(b));
            break;
        }
    }
    free(v);
    free(t);
    free(iv);
    free(it);
    src_close(a);
    src_close(b);
    unlink(path);
}

static void bulk_reads_are_src_next(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 20261217);
    static const src_format_t fmts[4] = {SRC_I16LE, SRC_I32LE, SRC_F32LE, SRC_F64LE};
    /* channels, value channel, temperature channel */
    static const long layouts[5][3] = {{1, 0, -1}, {2, 0, 1}, {2, 1, 0}, {3, 2, -1}, {5, 1, 3}};
    const size_t sizes[4] = {0, 1, 4097, 9000}; /* frames: none, one, across two blocks */
    /* the longest record: 9000 frames of 5 doubles and a cut frame of up to 39 bytes */
    unsigned char *bytes = malloc(9001 * 5 * 8);
    assert_non_null(bytes);
    for (int f = 0; f < 4; f++) {
        const size_t w = src_format_width(fmts[f]);
        for (int l = 0; l < 5; l++) {
            for (int s = 0; s < 4; s++) {
                const size_t frame = w * (size_t)layouts[l][0];
                const size_t trail = (size_t)(rng_next(&r) % frame); /* bytes of a cut frame */
                const size_t len = sizes[s] * frame + trail;
                for (size_t i = 0; i < len; i++) {
                    bytes[i] = (unsigned char)rng_next(&r);
                }
                /* floats: NaN and Inf patterns in some frames, not only the rare random ones */
                for (size_t i = 0; w >= 4 && i + 8 <= len && i < 64 * frame; i += 7 * frame) {
                    memset(bytes + i + (w - 2), 0xff, 2);
                }
                src_opts_t o = bin_opts(fmts[f], layouts[l][0], layouts[l][1], layouts[l][2]);
                if (f < 2) {
                    compare_record(bytes, len, &o, 1, &r);
                }
                compare_record(bytes, len, &o, 0, &r);
            }
        }
    }
    free(bytes);
}

/* A window over a record of n samples: win_run over random runs against win_event per sample. */
static void compare_window(const win_opts_t *wo, double tau0, size_t n, rng_t *r)
{
    const char *path = tg8a_test_write_tmp("\0\0", 2);
    char msg[512];
    src_opts_t so = bin_opts(SRC_I16LE, 1, 0, -1);
    src_t *src = src_open(path, &so, msg, sizeof msg);
    assert_non_null(src);
    win_t a, b;
    assert_int_equal(win_begin(&a, wo, src, tau0, "/tmp", msg, sizeof msg), 0);
    assert_int_equal(win_begin(&b, wo, src, tau0, "/tmp", msg, sizeof msg), 0);
    size_t i = 0;
    int stop_a = 0, stop_b = 0;
    while (i < n && !stop_b) {
        uint64_t run = 1 + rng_next(r) % 900u;
        if (run > n - i) {
            run = n - i;
        }
        uint64_t drop = 0, keep = 0;
        stop_b = win_run(&b, run, &drop, &keep) == WIN_STOP;
        /* the reference: one win_event per sample until the end of the window */
        uint64_t rdrop = 0, rkeep = 0;
        for (uint64_t k = 0; k < run && !stop_a; k++) {
            src_sample_t smp;
            memset(&smp, 0, sizeof smp);
            double t;
            int wk = win_event(&a, SRC_SAMPLE, &smp, "x", 0, &t, msg, sizeof msg);
            assert_true(wk >= 0);
            if (wk == WIN_DROP) {
                assert_int_equal(rkeep, 0);
                rdrop++;
            } else if (wk == WIN_KEEP) {
                rkeep++;
            } else {
                stop_a = 1;
            }
        }
        assert_int_equal(drop, rdrop);
        assert_int_equal(keep, rkeep);
        assert_int_equal(stop_a, stop_b);
        assert_true(a.idx == b.idx && a.n_before == b.n_before && a.stopped == b.stopped);
        assert_memory_equal(&a.t_last, &b.t_last, sizeof a.t_last);
        i += (size_t)run;
    }
    win_free(&a);
    win_free(&b);
    src_close(src);
    unlink(path);
}

static void win_run_is_win_event(void **state)
{
    (void)state;
    rng_t r;
    rng_seed(&r, 4711);
    const double taus[3] = {0.01, 1.0 / 3.0, 0.001};
    for (int k = 0; k < 60; k++) {
        win_opts_t wo;
        memset(&wo, 0, sizeof wo);
        const double tau0 = taus[k % 3];
        const double span = 3000.0 * tau0;
        wo.have_skip = rng_next(&r) % 2 == 0;
        wo.have_start = rng_next(&r) % 3 == 0;
        wo.have_end = rng_next(&r) % 2 == 0;
        /* whole multiples of tau0 half the time: the margin of 1e-9 tau0 decides those */
        const int whole = rng_next(&r) % 2 == 0;
        double x[3];
        for (int j = 0; j < 3; j++) {
            x[j] = rng_uniform(&r) * span;
            if (whole) {
                x[j] = floor(x[j] / tau0) * tau0;
            }
        }
        wo.skip = x[0];
        wo.start = x[1];
        wo.end = x[2];
        compare_window(&wo, tau0, 3000, &r);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bulk_reads_are_src_next),
        cmocka_unit_test(win_run_is_win_event),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
