/* tg8a_sample_add_block: the combined block entry must leave both states exactly as the
 * single-sample calls in the same order do (every exact sum compared, no tolerance), with and
 * without temperatures, with saturated samples and chunk sizes from 1 to a whole DMA buffer;
 * and it must refuse bad pointers and uninitialised states without adding anything. */
#include "tg8a_sample.h"
#include "tg8a_test.h"

#include <stdlib.h>
#include <string.h>

enum { N = 40000 };
static int32_t xr[N], xt[N];

static void make_data(uint32_t seed)
{
    uint32_t r = seed;
    int32_t t = 6400, base = 0;
    for (int i = 0; i < N; i++) {
        r = r * 1664525u + 1013904223u;
        if ((r & 0xFFu) == 0u) {
            t += (r & 0x100u) ? 1 : -1;
        }
        if ((r >> 20) == 0u) {
            base = (int32_t)(r & 0xFFFFu) * 1000; /* a rare jump: new extremes */
        }
        xr[i] = base + (int32_t)((r >> 8) % 4001u) - 2000;
        xt[i] = t;
    }
    xr[1234] = 30000000; /* saturated with the limits below */
    xr[20000] = -30000000;
}

static void same_states(const tg8a_oct_t *a, const tg8a_oct_t *b, const tg8a_rs_t *ra,
                        const tg8a_rs_t *rb)
{
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
        for (int e = 0; e <= (int)TG8A_EST_HAAR; e++) {
            tg8a_u96_t s1, s2;
            uint32_t n1 = 0, n2 = 0;
            tg8a_status_t st1 = tg8a_oct_raw(a, k, (tg8a_oct_estimator_t)e, &s1, &n1);
            tg8a_status_t st2 = tg8a_oct_raw(b, k, (tg8a_oct_estimator_t)e, &s2, &n2);
            assert_int_equal(st1, st2);
            if (st1 == TG8A_OK) {
                assert_int_equal(n1, n2);
                assert_memory_equal(s1.w, s2.w, sizeof s1.w);
            }
        }
    }
    tg8a_oct_counts_t c1, c2;
    assert_int_equal(tg8a_oct_counts(a, &c1), TG8A_OK);
    assert_int_equal(tg8a_oct_counts(b, &c2), TG8A_OK);
    assert_int_equal(c1.n_valid, c2.n_valid);
    assert_int_equal(c1.n_invalid, c2.n_invalid);
    assert_int_equal(c1.n_segments, c2.n_segments);
    tg8a_rs_raw_t r1, r2;
    memset(&r1, 0, sizeof r1);
    memset(&r2, 0, sizeof r2);
    assert_int_equal(tg8a_rs_raw(ra, &r1), TG8A_OK);
    assert_int_equal(tg8a_rs_raw(rb, &r2), TG8A_OK);
    assert_memory_equal(&r1, &r2, sizeof r1);
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        tg8a_rs_rsum_t g1, g2;
        memset(&g1, 0, sizeof g1);
        memset(&g2, 0, sizeof g2);
        assert_int_equal(tg8a_rs_raw_bin(ra, j, &g1), tg8a_rs_raw_bin(rb, j, &g2));
        assert_memory_equal(&g1, &g2, sizeof g1);
    }
}

static void run(int with_temp)
{
    static tg8a_oct_t a, b;
    static tg8a_rs_t ra, rb;
    tg8a_oct_cfg_t oc = {0x1p-14, 0.001, -20000000, 20000000};
    tg8a_rs_cfg_t rc = {0x1p-14, 0.0, 0x1p-8, 0.0, 0.0, 0.0};
    assert_int_equal(tg8a_oct_init(&a, &oc), TG8A_OK);
    assert_int_equal(tg8a_oct_init(&b, &oc), TG8A_OK);
    assert_int_equal(tg8a_rs_init(&ra, &rc), TG8A_OK);
    assert_int_equal(tg8a_rs_init(&rb, &rc), TG8A_OK);
    static const size_t chunks[] = {1, 7, 32, 32, 100, 5, 1000, 32, 3};
    size_t i = 0, c = 0;
    while (i < N) {
        size_t len = chunks[c++ % (sizeof chunks / sizeof chunks[0])];
        len = len < N - i ? len : N - i;
        tg8a_status_t want = TG8A_OK;
        for (size_t j = i; j < i + len; j++) {
            if (tg8a_oct_add(&a, xr[j]) == TG8A_REJECTED) {
                want = TG8A_REJECTED;
            }
            assert_int_equal(with_temp ? tg8a_rs_add(&ra, xr[j], xt[j]) : tg8a_rs_add_rate(&ra, xr[j]),
                             TG8A_OK);
        }
        assert_int_equal(tg8a_sample_add_block(&b, &rb, xr + i, with_temp ? xt + i : NULL, len),
                         want);
        i += len;
        if (c % 97u == 0u) {
            same_states(&a, &b, &ra, &rb); /* also in the middle of open partials and chains */
        }
    }
    same_states(&a, &b, &ra, &rb);
}

static void same_as_single_calls(void **state)
{
    (void)state;
    make_data(5u);
    run(1);
    run(0);
}

static void bad_arguments(void **state)
{
    (void)state;
    static tg8a_oct_t o;
    static tg8a_rs_t r;
    int32_t x[2] = {1, 2};
    assert_int_equal(tg8a_oct_init(&o, NULL), TG8A_OK);
    assert_int_equal(tg8a_rs_init(&r, NULL), TG8A_OK);
    assert_int_equal(tg8a_sample_add_block(NULL, &r, x, x, 2), TG8A_E_NULL);
    assert_int_equal(tg8a_sample_add_block(&o, NULL, x, x, 2), TG8A_E_NULL);
    assert_int_equal(tg8a_sample_add_block(&o, &r, NULL, x, 2), TG8A_E_NULL);
    assert_int_equal(tg8a_sample_add_block(&o, &r, NULL, NULL, 0), TG8A_OK);
    static tg8a_rs_t bad;
    memset(&bad, 0x5A, sizeof bad);
    assert_int_equal(tg8a_sample_add_block(&o, &bad, x, x, 2), TG8A_E_STATE);
    static tg8a_oct_t bado;
    memset(&bado, 0x5A, sizeof bado);
    assert_int_equal(tg8a_sample_add_block(&bado, &r, x, x, 2), TG8A_E_STATE);
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(&o, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 0); /* nothing was added by the refused calls */
    tg8a_rs_raw_t raw;
    assert_int_equal(tg8a_rs_raw(&r, &raw), TG8A_OK);
    assert_int_equal(raw.paired.n, 0);
}

/* The running statistics' overflow wins over the cascade's TG8A_REJECTED in the combined
 * status, and each module still takes every sample of the buffer as its own call would. */
static void overflow_wins_over_rejected(void **state)
{
    (void)state;
    static tg8a_oct_t o;
    static tg8a_rs_t r;
    tg8a_oct_cfg_t oc = {1.0, 1.0, -1000, 1000};
    assert_int_equal(tg8a_oct_init(&o, &oc), TG8A_OK);
    assert_int_equal(tg8a_rs_init(&r, NULL), TG8A_OK);
    int32_t x[3] = {5, 2000, 7}; /* 2000 is beyond the cascade's saturation limit */
    assert_int_equal(tg8a_sample_add_block(&o, &r, x, NULL, 3), TG8A_REJECTED);
    /* the rate-only square sum at 2^96 - 1: the next nonzero difference from r0 = 5 overflows */
    r.ro.srr.w[0] = UINT32_MAX;
    r.ro.srr.w[1] = UINT32_MAX;
    r.ro.srr.w[2] = UINT32_MAX;
    assert_int_equal(tg8a_sample_add_block(&o, &r, x, NULL, 3), TG8A_E_OVERFLOW);
    int32_t y[2] = {6, 8}; /* nothing saturated: the overflow alone */
    assert_int_equal(tg8a_sample_add_block(&o, &r, y, NULL, 2), TG8A_E_OVERFLOW);
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(&o, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 6);
    assert_int_equal(c.n_invalid, 2);
    assert_int_equal(r.ro.n, 4); /* 5, 2000, 7, then the 5 of the second buffer (d = 0 fits) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_as_single_calls),
        cmocka_unit_test(bad_arguments),
        cmocka_unit_test(overflow_wins_over_rejected),
    };
    return cmocka_run_group_tests_name("sample_" TG8A_VARIANT, tests, NULL, NULL);
}
