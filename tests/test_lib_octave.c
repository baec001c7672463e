/* tg8a_octave: bad arguments, the uninitialised state, configuration checks, rejected and
 * saturated samples, segment breaks, read-out edge cases, overflow detection, (where the build
 * has it) the exact Haar energy identity, and the exact sums of the deferred chain and of the fast
 * path against a brute-force reference. The values themselves are checked against the reference
 * in test_lib_vectors.c. */
#include "tg8a_octave.h"
#include "tg8a_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

__extension__ typedef unsigned __int128 u128_t;
__extension__ typedef __int128 s128_t;

static u128_t u96_value(const tg8a_u96_t *v)
{
    return ((u128_t)v->w[2] << 64) | ((u128_t)v->w[1] << 32) | v->w[0];
}

static const u128_t U96_LIMIT = (u128_t)1 << 96;

/* Every estimator the build computes, and those it does not. */
static const tg8a_oct_estimator_t compiled[] = {
    TG8A_EST_AVAR, TG8A_EST_AVAR_P,
#if TG8A_OCT_HADAMARD
    TG8A_EST_HVAR, TG8A_EST_HVAR_P,
#endif
#if TG8A_OCT_HAAR
    TG8A_EST_HAAR,
#endif
};
#define N_COMPILED (sizeof compiled / sizeof compiled[0])

static const tg8a_oct_estimator_t not_compiled[] = {
#if !TG8A_OCT_HADAMARD
    TG8A_EST_HVAR,           TG8A_EST_HVAR_P,
#endif
#if !TG8A_OCT_HAAR
    TG8A_EST_HAAR,
#endif
    (tg8a_oct_estimator_t)5, (tg8a_oct_estimator_t)-1, (tg8a_oct_estimator_t)1000,
};
#define N_NOT_COMPILED (sizeof not_compiled / sizeof not_compiled[0])

/* A heap state per test (a tg8a_oct_t at P = 16 is several KiB), freed even when a test fails. */
static int state_setup(void **state)
{
    tg8a_oct_t *s = malloc(sizeof *s);
    if (s == NULL) {
        return -1;
    }
    memset(s, 0xA5, sizeof *s);
    *state = s;
    return 0;
}

static int state_teardown(void **state)
{
    free(*state);
    return 0;
}

static void feed_ramp(tg8a_oct_t *s, int n, int32_t start)
{
    for (int i = 0; i < n; i++) {
        /* a zig-zag so that every level has non-zero differences */
        int32_t v = start + (int32_t)((i * 7919) % 1000) - 500;
        assert_int_equal(tg8a_oct_add(s, v), TG8A_OK);
    }
}

/* ------------------------------------------------------------------ pointers and state */

static void null_pointers(void **state)
{
    tg8a_oct_t *s = *state;
    tg8a_oct_point_t p, pts[TG8A_OCT_LEVELS];
    tg8a_oct_counts_t c;
    tg8a_u96_t sum;
    uint32_t n;
    size_t n_out;
    const int32_t x[2] = {1, 2};
    assert_int_equal(tg8a_oct_init(NULL, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_reset(NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_add(NULL, 1), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_add_block(NULL, x, 2), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_add_f32(NULL, 1.0f), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_add_invalid(NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_gap(NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_get(NULL, 0, TG8A_EST_AVAR, &p), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_get_all(NULL, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, &n_out),
                     TG8A_E_NULL);
    assert_int_equal(tg8a_oct_counts(NULL, &c), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_raw(NULL, 0, TG8A_EST_AVAR, &sum, &n), TG8A_E_NULL);

    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    assert_int_equal(tg8a_oct_add_block(s, x, 2), TG8A_OK);
    assert_int_equal(tg8a_oct_add_block(s, NULL, 1), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_add_block(s, NULL, 0), TG8A_OK); /* nothing to read */
    assert_int_equal(tg8a_oct_add_block(s, x, 0), TG8A_OK);
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, NULL, TG8A_OCT_LEVELS, &n_out),
                     TG8A_E_NULL);
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_counts(s, NULL), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_raw(s, 0, TG8A_EST_AVAR, NULL, &n), TG8A_E_NULL);
    assert_int_equal(tg8a_oct_raw(s, 0, TG8A_EST_AVAR, &sum, NULL), TG8A_E_NULL);
    /* none of the refused calls touched the data */
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 2);
    assert_int_equal(c.n_invalid, 0);
    assert_int_equal(c.n_segments, 1);
}

/* Every function but init refuses a struct that init never saw. */
static void check_refuses_uninitialised(tg8a_oct_t *s)
{
    tg8a_oct_point_t p, pts[TG8A_OCT_LEVELS];
    tg8a_oct_counts_t c;
    tg8a_u96_t sum;
    uint32_t n;
    size_t n_out = 77;
    const int32_t x[2] = {1, 2};
    assert_int_equal(tg8a_oct_reset(s), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_add(s, 1), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_add_block(s, x, 2), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_add_f32(s, 1.0f), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_add_invalid(s), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_gap(s), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR, &p), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, &n_out),
                     TG8A_E_STATE);
    assert_int_equal(n_out, 0);
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_E_STATE);
    assert_int_equal(tg8a_oct_raw(s, 0, TG8A_EST_AVAR, &sum, &n), TG8A_E_STATE);
}

static void uninitialised_state(void **state)
{
    tg8a_oct_t *s = *state; /* filled with 0xA5 by the setup */
    check_refuses_uninitialised(s);
    memset(s, 0, sizeof *s);
    check_refuses_uninitialised(s);
    /* init works on any garbage */
    memset(s, 0xA5, sizeof *s);
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 0);
    assert_int_equal(c.n_invalid, 0);
    assert_int_equal(c.n_segments, 0);
    for (size_t j = 0; j < N_COMPILED; j++) {
        for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
            tg8a_u96_t sum;
            uint32_t n;
            assert_int_equal(tg8a_oct_raw(s, k, compiled[j], &sum, &n), TG8A_OK);
            assert_int_equal(n, 0);
            assert_true(u96_value(&sum) == 0);
        }
    }
}

/* ------------------------------------------------------------------ configuration */

static void bad_config(void **state)
{
    tg8a_oct_t *s = *state;
    const double bad[] = {-1.0, -1e-300, NAN, -NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tg8a_oct_cfg_t c1 = {bad[i], 1.0, 0, 0};
        tg8a_oct_cfg_t c2 = {1.0, bad[i], 0, 0};
        memset(s, 0xA5, sizeof *s);
        assert_int_equal(tg8a_oct_init(s, &c1), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_init(s, &c2), TG8A_E_ARG);
        /* a refused init leaves the struct unusable rather than half configured */
        assert_int_equal(tg8a_oct_add(s, 1), TG8A_E_STATE);
    }
    /* a refused init of a working state loses nothing: data and configuration stay */
    tg8a_oct_cfg_t good = {0.25, 0.002, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &good), TG8A_OK);
    feed_ramp(s, 100, 0);
    tg8a_oct_point_t before, after;
    assert_int_equal(tg8a_oct_get(s, 2, TG8A_EST_AVAR, &before), TG8A_OK);
    tg8a_oct_cfg_t nan_cfg = {NAN, 1.0, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &nan_cfg), TG8A_E_ARG);
    assert_int_equal(tg8a_oct_get(s, 2, TG8A_EST_AVAR, &after), TG8A_OK);
    assert_true(before.var == after.var && before.n_terms == after.n_terms);
    assert_close(after.tau, 4 * 0.002, 0.0, 1e-15);
}

/* A zeroed config and NULL both mean scale 1, tau0 1 s, no saturation check; a zero field in an
 * otherwise filled config takes its default alone. */
static void default_config(void **state)
{
    tg8a_oct_t *s = *state;
    const int32_t x[4] = {1, 3, 2, 6}; /* m = 1: differences 2, -1, 4 -> 21 / 6 = 3.5 */
    tg8a_oct_cfg_t zero;
    memset(&zero, 0, sizeof zero);
    tg8a_oct_cfg_t half_scale = {0.5, 0.0, 0, 0};
    tg8a_oct_cfg_t tau_only = {0.0, 0.01, 0, 0};
    const tg8a_oct_cfg_t *cfgs[] = {NULL, &zero, &half_scale, &tau_only};
    const double var_want[] = {3.5, 3.5, 3.5 * 0.25, 3.5};
    const double tau_want[] = {1.0, 1.0, 1.0, 0.01};
    for (size_t i = 0; i < 4; i++) {
        assert_int_equal(tg8a_oct_init(s, cfgs[i]), TG8A_OK);
        assert_int_equal(tg8a_oct_add_block(s, x, 4), TG8A_OK);
        assert_int_equal(tg8a_oct_add(s, INT32_MIN), TG8A_OK); /* no saturation check */
        assert_int_equal(tg8a_oct_add(s, INT32_MAX), TG8A_OK);
        tg8a_oct_point_t p;
        assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR_P, &p), TG8A_OK);
        assert_int_equal(p.n_terms, 5);
        assert_int_equal(tg8a_oct_reset(s), TG8A_OK);
        assert_int_equal(tg8a_oct_add_block(s, x, 4), TG8A_OK);
        assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR, &p), TG8A_OK);
        assert_int_equal(p.n_terms, 3);
        assert_close(p.var, var_want[i], 0.0, 1e-15);
        assert_close(p.tau, tau_want[i], 0.0, 0.0);
    }
}

/* ------------------------------------------------------------------ read-out arguments */

static void bad_level_and_estimator(void **state)
{
    tg8a_oct_t *s = *state;
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    feed_ramp(s, 300, 0);
    tg8a_oct_point_t p, pts[TG8A_OCT_LEVELS];
    tg8a_u96_t sum;
    uint32_t n;
    size_t n_out;
    for (size_t j = 0; j < N_COMPILED; j++) {
        assert_int_equal(tg8a_oct_get(s, TG8A_OCT_LEVELS, compiled[j], &p), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_get(s, UINT32_MAX, compiled[j], &p), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_raw(s, TG8A_OCT_LEVELS, compiled[j], &sum, &n), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_get(s, TG8A_OCT_LEVELS - 1, compiled[j], &p), TG8A_E_NODATA);
    }
    for (size_t j = 0; j < N_NOT_COMPILED; j++) {
        assert_int_equal(tg8a_oct_get(s, 0, not_compiled[j], &p), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_raw(s, 0, not_compiled[j], &sum, &n), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_get_all(s, not_compiled[j], pts, TG8A_OCT_LEVELS, &n_out),
                         TG8A_E_ARG);
        assert_int_equal(n_out, 0);
    }
}

static void get_all_cap(void **state)
{
    tg8a_oct_t *s = *state;
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    tg8a_oct_point_t pts[TG8A_OCT_LEVELS];
    size_t n_out = 99;
    /* nothing yet: no points, and that is not an error */
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, &n_out), TG8A_OK);
    assert_int_equal(n_out, 0);
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, 0, &n_out), TG8A_OK);
    assert_int_equal(n_out, 0);
    feed_ramp(s, 64, 0); /* avar has terms at m = 1..32: levels 0..5 */
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, &n_out), TG8A_OK);
    assert_int_equal(n_out, 6);
    for (size_t cap = 0; cap < 6; cap++) {
        tg8a_oct_point_t few[6];
        for (size_t i = 0; i < 6; i++) {
            few[i].level = 12345u;
        }
        assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, few, cap, &n_out), TG8A_E_SIZE);
        assert_int_equal(n_out, cap);
        for (size_t i = 0; i < cap; i++) {
            assert_int_equal(few[i].level, pts[i].level);
            assert_true(few[i].var == pts[i].var);
        }
        for (size_t i = cap; i < 6; i++) {
            assert_int_equal(few[i].level, 12345u); /* nothing written past cap */
        }
    }
    tg8a_oct_point_t exact[6];
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, exact, 6, &n_out), TG8A_OK);
    assert_int_equal(n_out, 6);
}

/* The interval is dev * (1 -+ 1/sqrt(2 K)) with K = n_terms / phases, clipped at 0 below. */
static void confidence_interval(void **state)
{
    tg8a_oct_t *s = *state;
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    feed_ramp(s, 1000, 0);
    for (size_t j = 0; j < N_COMPILED; j++) {
        for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
            tg8a_oct_point_t p;
            if (tg8a_oct_get(s, k, compiled[j], &p) != TG8A_OK) {
                assert_int_equal(p.n_terms, 0);
                continue;
            }
            double rel = 1.0 / sqrt(2.0 * p.n_terms / p.phases);
            /* a few roundings of dev * (1 -+ rel), relative to dev (1 - rel may cancel) */
            assert_close(p.ci_hi, p.dev * (1.0 + rel), 1e-14 * p.dev, 0.0);
            assert_close(p.ci_lo, rel < 1.0 ? p.dev * (1.0 - rel) : 0.0, 1e-14 * p.dev, 0.0);
        }
    }
    /* 1024 samples, m = 512: one term, K = 1 for the non-overlapped estimator (interval
     * dev * (1 -+ 0.707)), K = 1/P for the P-phase one: below 1/2 from P = 4, lower limit 0 */
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    feed_ramp(s, 1024, 0);
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 9, TG8A_EST_AVAR, &p), TG8A_OK);
    assert_int_equal(p.n_terms, 1);
    assert_int_equal(p.phases, 1);
    assert_close(p.ci_lo, p.dev * (1.0 - sqrt(0.5)), 1e-14 * p.dev, 0.0);
    assert_close(p.ci_hi, p.dev * (1.0 + sqrt(0.5)), 1e-14 * p.dev, 0.0);
    assert_int_equal(tg8a_oct_get(s, 9, TG8A_EST_AVAR_P, &p), TG8A_OK);
    assert_int_equal(p.n_terms, 1);
    assert_int_equal(p.phases, TG8A_OCT_PHASES);
#if TG8A_OCT_PHASES >= 4
    assert_true(p.ci_lo == 0.0);
    assert_true(p.dev > 0.0);
#endif
}

/* A variance in units^2 that is not a normal double is an error (issue 8), not inf or 0:
 * scale^2 times the count variance overflows at scale 1e300 and underflows at 1e-200. The same
 * state at a moderate scale still reads out the value of the unchanged formula. */
static void range_errors(void **state)
{
    tg8a_oct_t *s = *state;
    const double scales[] = {1e300, 1e-200};
    for (size_t i = 0; i < 2; i++) {
        tg8a_oct_cfg_t cfg = {scales[i], 0.001, 0, 0};
        assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
        feed_ramp(s, 1000, 0);
        for (size_t j = 0; j < N_COMPILED; j++) {
            tg8a_oct_point_t p;
            assert_int_equal(tg8a_oct_get(s, 0, compiled[j], &p), TG8A_E_RANGE);
            assert_int_equal(p.status, TG8A_E_RANGE);
            assert_true(p.var == 0.0 && p.dev == 0.0 && p.ci_hi == 0.0);
            assert_true(p.n_terms > 0u); /* the count is still there */
            tg8a_oct_point_t pts[TG8A_OCT_LEVELS];
            size_t n = 0;
            assert_int_equal(tg8a_oct_get_all(s, compiled[j], pts, TG8A_OCT_LEVELS, &n),
                             TG8A_E_RANGE);
            assert_true(n > 0u);
        }
    }
    /* an exact zero variance (constant input) underflows nothing */
    tg8a_oct_cfg_t tiny = {1e-200, 0.001, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &tiny), TG8A_OK);
    for (int i = 0; i < 64; i++) {
        assert_int_equal(tg8a_oct_add(s, 12345), TG8A_OK);
    }
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 1, TG8A_EST_AVAR_P, &p), TG8A_OK);
    assert_true(p.var == 0.0);
    /* in range: the value of the formula as before the check */
    tg8a_oct_cfg_t big = {1e150, 0.001, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &big), TG8A_OK);
    feed_ramp(s, 1000, 0);
    tg8a_u96_t sum;
    uint32_t n_terms;
    assert_int_equal(tg8a_oct_raw(s, 2, TG8A_EST_AVAR_P, &sum, &n_terms), TG8A_OK);
    assert_int_equal(tg8a_oct_get(s, 2, TG8A_EST_AVAR_P, &p), TG8A_OK);
    double var = (double)u96_value(&sum) / (double)n_terms / (2.0 * 4.0 * 4.0) * 1e150 * 1e150;
    /* u96_value is exact and its conversion rounds once, the library's conversion twice: 2 ulp */
    assert_close(p.var, var, 0.0, 5e-16);
    assert_true(p.var > 1e299);
}

/* The reference: per level and estimator the exact sum of squared terms and their count, kept
 * from the prefix sums of the current segment, as the definitions in tg8a_octave.h say. */
#define REF_MAX 300000
typedef struct {
    int64_t pre[REF_MAX + 1]; /* prefix sums of the current segment */
    int pos;                  /* samples in the current segment */
    u128_t sum[TG8A_OCT_LEVELS][5];
    uint32_t n[TG8A_OCT_LEVELS][5];
} ref_t;

static void ref_gap(ref_t *r)
{
    r->pos = 0;
}

static void ref_add(ref_t *r, int32_t x)
{
    r->pos++;
    r->pre[r->pos] = r->pre[r->pos - 1] + x;
    const int64_t *pre = r->pre;
    int c = r->pos;
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
        int m = 1 << k;
        int stride = m > TG8A_OCT_PHASES ? m / TG8A_OCT_PHASES : 1;
        if (c % stride != 0 || c < 2 * m) {
            continue;
        }
        s128_t a = (s128_t)(pre[c] - pre[c - m]) - (pre[c - m] - pre[c - 2 * m]);
        u128_t a2 = (u128_t)(a * a);
        int aligned = c % m == 0;
        r->sum[k][TG8A_EST_AVAR_P] += a2;
        r->n[k][TG8A_EST_AVAR_P]++;
        if (aligned) {
            r->sum[k][TG8A_EST_AVAR] += a2;
            r->n[k][TG8A_EST_AVAR]++;
        }
        if (c % (2 * m) == 0) {
            r->sum[k][TG8A_EST_HAAR] += a2;
            r->n[k][TG8A_EST_HAAR]++;
        }
        if (c >= 3 * m) {
            s128_t h = a - ((s128_t)(pre[c - m] - pre[c - 2 * m]) -
                            (pre[c - 2 * m] - pre[c - 3 * m]));
            u128_t h2 = (u128_t)(h * h);
            r->sum[k][TG8A_EST_HVAR_P] += h2;
            r->n[k][TG8A_EST_HVAR_P]++;
            if (aligned) {
                r->sum[k][TG8A_EST_HVAR] += h2;
                r->n[k][TG8A_EST_HVAR]++;
            }
        }
    }
}

/* Every estimator at every level, and the window means, against the reference. */
static void ref_check(const tg8a_oct_t *s, const ref_t *r, long at)
{
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
        for (size_t j = 0; j < N_COMPILED; j++) {
            tg8a_oct_estimator_t e = compiled[j];
            tg8a_oct_estimator_t se = e; /* level 0 and P = 1 share the P-phase accumulators */
            if ((k == 0 || TG8A_OCT_PHASES == 1) && e == TG8A_EST_AVAR) {
                se = TG8A_EST_AVAR_P;
            }
            if ((k == 0 || TG8A_OCT_PHASES == 1) && e == TG8A_EST_HVAR) {
                se = TG8A_EST_HVAR_P;
            }
            tg8a_u96_t sum;
            uint32_t n;
            assert_int_equal(tg8a_oct_raw(s, k, e, &sum, &n), TG8A_OK);
            if (n != r->n[k][se] || u96_value(&sum) != r->sum[k][se]) {
                print_error("after %ld samples, level %u estimator %d: n %u, want %u; sums %s\n",
                            at, k, (int)e, n, r->n[k][se],
                            u96_value(&sum) == r->sum[k][se] ? "equal" : "differ");
                fail();
            }
        }
        int m = 1 << k;
        int stride = m > TG8A_OCT_PHASES ? m / TG8A_OCT_PHASES : 1;
        int end = r->pos - r->pos % stride;
        double mean;
        uint64_t lag;
        tg8a_status_t st = tg8a_oct_window_mean(s, k, &mean, &lag);
        if (end < m) {
            assert_int_equal(st, TG8A_E_NODATA);
        } else {
            assert_int_equal(st, TG8A_OK);
            assert_true(mean == (double)(r->pre[end] - r->pre[end - m]) / (double)m);
            assert_int_equal(lag, (uint64_t)(r->pos - end));
        }
    }
}

static ref_t brute;

/* The deferred levels (tg8a_octave.c: from TG8A_OCT_DEFER_LEVEL up a chain of level updates is
 * left to the following samples): after every sample, every estimator at every level read out
 * through tg8a_oct_raw must equal sums kept here by brute force from prefix sums (ref_t above),
 * exactly, and tg8a_oct_window_mean must give the window's exact mean; also right after a segment
 * ends while a chain is pending. Nothing is tolerated: these are integers. */
static void deferred_exact(void **state)
{
    tg8a_oct_t *s = *state;
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    memset(&brute, 0, sizeof brute);
    uint32_t rng = 99u;
    int checks = 0;
    for (int i = 1; i <= 20000; i++) {
        if (i == 16389 || i == 16400) { /* just after a chain at 2^14 started: end the segment */
            assert_int_equal(tg8a_oct_gap(s), TG8A_OK);
            ref_gap(&brute);
        }
        rng = rng * 1664525u + 1013904223u;
        int32_t x = (int32_t)(rng >> 8) - (1 << 23); /* 24-bit codes */
        assert_int_equal(tg8a_oct_add(s, x), TG8A_OK);
        ref_add(&brute, x);
        /* every sample around the chains of 2^13 and 2^14 and the gaps, every 97th elsewhere */
        int near = (i >= 8192 && i < 8230) || (i >= 16384 && i < 16440);
        if (!near && i % 97 != 0) {
            continue;
        }
        ref_check(s, &brute, i);
        checks++;
    }
    assert_true(checks > 200);
}

/* ------------------------------------------------------------------ rejected samples */

/* Term count of the overlapped Allan estimator at m = 1 for segments of these lengths. */
static uint32_t oavar1_terms(const uint32_t *len, size_t n)
{
    uint32_t t = 0;
    for (size_t i = 0; i < n; i++) {
        t += len[i] >= 2u ? len[i] - 1u : 0u;
    }
    return t;
}

/* A scale whose inverse is no normal float disables the float front-end (TG8A_E_ARG, nothing
 * counted) instead of quantizing every value to 0 counts (1e300: 1/scale is 0 in float) or
 * rejecting it as Inf (1e-200); the integer front-end still works, and a scale just inside the
 * float range (1e-30: 1/scale = 1e30) quantizes as usual. */
static void add_f32_extreme_scale(void **state)
{
    tg8a_oct_t *s = *state;
    const double off[] = {1e300, 1e-200, 1e39, 1e-39};
    for (size_t i = 0; i < sizeof off / sizeof off[0]; i++) {
        tg8a_oct_cfg_t cfg = {off[i], 1.0, 0, 0};
        assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
        assert_int_equal(tg8a_oct_add_f32(s, 1.0f), TG8A_E_ARG);
        assert_int_equal(tg8a_oct_add(s, 3), TG8A_OK);
        tg8a_oct_counts_t c;
        assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
        assert_int_equal(c.n_valid, 1);
        assert_int_equal(c.n_invalid, 0);
    }
    tg8a_oct_cfg_t cfg = {1e-30, 1.0, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    for (int j = 0; j < 4; j++) {
        /* 2e-30 units = 2 counts, and 2 * j + 2 counts along a line: AVAR at m = 1 of a ramp of
         * slope 2 counts per sample is 2^2 / 2 = 2 counts^2, 2e-60 units^2 */
        assert_int_equal(tg8a_oct_add_f32(s, (float)(2 * j + 2) * 1e-30f), TG8A_OK);
    }
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR_P, &p), TG8A_OK);
    /* exact counts, so only the final scale^2 product rounds: a few ulp */
    assert_true(fabs(p.var - 2e-60) <= 1e-14 * 2e-60);
}

static void add_f32_rejects(void **state)
{
    tg8a_oct_t *s = *state;
    tg8a_oct_cfg_t cfg = {0.5, 0.001, 0, 0}; /* 2 counts per unit */
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    const float bad[] = {NAN,
                         -NAN,
                         INFINITY,
                         -INFINITY,
                         1073741824.0f /* 2^31 counts */,
                         -1073741952.0f /* -(2^30 + 128), the next float: below -2^31 counts */,
                         3e38f,
                         -3e38f};
    const size_t n_bad = sizeof bad / sizeof bad[0];
    uint32_t len[16];
    size_t n_seg = 0;
    for (size_t i = 0; i < n_bad; i++) {
        for (int j = 0; j < 5; j++) {
            assert_int_equal(tg8a_oct_add_f32(s, (float)j * 0.75f), TG8A_OK);
        }
        len[n_seg++] = 5;
        assert_int_equal(tg8a_oct_add_f32(s, bad[i]), TG8A_REJECTED);
    }
    /* the extremes that still fit: -2^31 counts, and the largest float below 2^31 counts */
    assert_int_equal(tg8a_oct_add_f32(s, -1073741824.0f), TG8A_OK);
    assert_int_equal(tg8a_oct_add_f32(s, 1073741760.0f), TG8A_OK);
    len[n_seg++] = 2;
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_invalid, n_bad);
    assert_int_equal(c.n_valid, 5 * n_bad + 2);
    assert_int_equal(c.n_segments, n_seg);
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR_P, &p), TG8A_OK);
    assert_int_equal(p.n_terms, oavar1_terms(len, n_seg)); /* no term spans a rejected sample */
    /* the float front-end's counts: 0, 0.75, 1.5, 2.25, 3 units -> 0, 2 (1.5 ties away), 3, 5
     * (4.5), 6 counts; the same series through tg8a_oct_add must give the same sums */
    static tg8a_oct_t ref_state;
    tg8a_oct_t *ref = &ref_state;
    assert_int_equal(tg8a_oct_init(ref, &cfg), TG8A_OK);
    for (size_t i = 0; i < n_bad; i++) {
        const int32_t q[5] = {0, 2, 3, 5, 6};
        assert_int_equal(tg8a_oct_add_block(ref, q, 5), TG8A_OK);
        assert_int_equal(tg8a_oct_add_invalid(ref), TG8A_OK);
    }
    assert_int_equal(tg8a_oct_add(ref, INT32_MIN), TG8A_OK);
    assert_int_equal(tg8a_oct_add(ref, 2147483520), TG8A_OK);
    for (size_t j = 0; j < N_COMPILED; j++) {
        for (uint32_t k = 0; k < 4; k++) {
            tg8a_u96_t a, b;
            uint32_t na, nb;
            assert_int_equal(tg8a_oct_raw(s, k, compiled[j], &a, &na), TG8A_OK);
            assert_int_equal(tg8a_oct_raw(ref, k, compiled[j], &b, &nb), TG8A_OK);
            assert_int_equal(na, nb);
            assert_true(u96_value(&a) == u96_value(&b));
        }
    }
}

static void saturation(void **state)
{
    tg8a_oct_t *s = *state;
    tg8a_oct_cfg_t cfg = {1.0, 1.0, -1000, 1000};
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, 999), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, -999), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, 1000), TG8A_REJECTED); /* sat_high itself is saturated */
    assert_int_equal(tg8a_oct_add(s, 0), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, -1000), TG8A_REJECTED);
    assert_int_equal(tg8a_oct_add(s, INT32_MAX), TG8A_REJECTED);
    assert_int_equal(tg8a_oct_add(s, INT32_MIN), TG8A_REJECTED);
    assert_int_equal(tg8a_oct_add(s, 5), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, 6), TG8A_OK);
    /* a block with saturated samples inside: REJECTED, and every valid one is kept */
    const int32_t blk[7] = {1, 2, 3, 5000, 4, -4000, 7};
    assert_int_equal(tg8a_oct_add_block(s, blk, 7), TG8A_REJECTED);
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 2 + 1 + 2 + 5);
    assert_int_equal(c.n_invalid, 4 + 2);
    /* segments: [999 -999] [0] [5 6 1 2 3] [4] [7] */
    assert_int_equal(c.n_segments, 5);
    const uint32_t len[5] = {2, 1, 5, 1, 1};
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR, &p), TG8A_OK);
    assert_int_equal(p.n_terms, oavar1_terms(len, 5));
    /* (-999-999)^2 + (6-5)^2 + (1-6)^2 + (2-1)^2 + (3-2)^2 = 3992004 + 28, over 2 * 5 terms */
    assert_close(p.var, (1998.0 * 1998.0 + 28.0) / 10.0, 0.0, 1e-15);

    /* the float front-end checks the quantized count too: 500 units = 1000 counts at scale 0.5 */
    tg8a_oct_cfg_t fcfg = {0.5, 1.0, -1000, 1000};
    assert_int_equal(tg8a_oct_init(s, &fcfg), TG8A_OK);
    assert_int_equal(tg8a_oct_add_f32(s, 499.5f), TG8A_OK);
    assert_int_equal(tg8a_oct_add_f32(s, 500.0f), TG8A_REJECTED);
    assert_int_equal(tg8a_oct_add_f32(s, -500.0f), TG8A_REJECTED);
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_valid, 1);
    assert_int_equal(c.n_invalid, 2);

    /* sat_low >= sat_high: no check at all */
    tg8a_oct_cfg_t off = {1.0, 1.0, 10, 10};
    assert_int_equal(tg8a_oct_init(s, &off), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, 10), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, INT32_MAX), TG8A_OK);
    assert_int_equal(tg8a_oct_add(s, INT32_MIN), TG8A_OK);
}

/* Gaps and invalid samples: empty segments are not counted, and every segment restarts every
 * level (the first term of a level needs 2m samples of the same segment). */
static void segments(void **state)
{
    tg8a_oct_t *s = *state;
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    assert_int_equal(tg8a_oct_gap(s), TG8A_OK);
    assert_int_equal(tg8a_oct_add_invalid(s), TG8A_OK);
    assert_int_equal(tg8a_oct_gap(s), TG8A_OK);
    tg8a_oct_counts_t c;
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_segments, 0);
    assert_int_equal(c.n_invalid, 1);
    /* 3 segments of 2^k - 1 samples each: not one of them reaches 2m = 2^k at level k - 1 */
    const uint32_t k = 6;
    for (int seg = 0; seg < 3; seg++) {
        feed_ramp(s, (1 << k) - 1, seg * 100000);
        assert_int_equal(tg8a_oct_gap(s), TG8A_OK);
    }
    assert_int_equal(tg8a_oct_counts(s, &c), TG8A_OK);
    assert_int_equal(c.n_segments, 3);
    assert_int_equal(c.n_valid, 3 * ((1 << k) - 1));
    for (size_t j = 0; j < N_COMPILED; j++) {
        tg8a_oct_point_t p;
        assert_int_equal(tg8a_oct_get(s, k - 1, compiled[j], &p), TG8A_E_NODATA);
        /* m = 2^(k-2): 3m = 48 <= 63, so every estimator has terms one level down */
        assert_int_equal(tg8a_oct_get(s, k - 2, compiled[j], &p), TG8A_OK);
    }
    /* one more sample in a segment of 2^k - 1 would complete the level: here it is its own
     * segment, so it still does not */
    assert_int_equal(tg8a_oct_add(s, 1), TG8A_OK);
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, k - 1, TG8A_EST_AVAR, &p), TG8A_E_NODATA);
}

/* ------------------------------------------------------------------ overflow */

/* The exact value every accumulator must hold: the library's terms in the library's order (n
 * rising), each squared and added in 128 bits, stopping before the first term that would take the
 * sum to 2^96 or beyond (the frozen value). */
typedef struct {
    u128_t sum;
    uint32_t n;
    int frozen;
} ref_acc_t;

static ref_acc_t reference_acc(const int64_t *X, size_t L, uint32_t k, tg8a_oct_estimator_t est)
{
    ref_acc_t r = {0, 0, 0};
    size_t m = (size_t)1u << k;
    int hadamard = est == TG8A_EST_HVAR || est == TG8A_EST_HVAR_P;
    size_t span = (hadamard ? 3u : 2u) * m;
    size_t stride = est == TG8A_EST_AVAR || est == TG8A_EST_HVAR ? m
                    : est == TG8A_EST_HAAR                       ? 2u * m
                    : m > TG8A_OCT_PHASES                        ? m / TG8A_OCT_PHASES
                                                                 : 1u;
#if TG8A_OCT_PHASES == 1
    stride = est == TG8A_EST_HAAR ? 2u * m : m;
#endif
    for (size_t n = 0; n + span <= L; n += stride) {
        s128_t t =
            hadamard ? (s128_t)X[n + 3 * m] - 3 * (s128_t)X[n + 2 * m] + 3 * (s128_t)X[n + m] - X[n]
                     : (s128_t)X[n + 2 * m] - 2 * (s128_t)X[n + m] + X[n];
        u128_t mag = (u128_t)(t < 0 ? -t : t);
        /* mag < 2^50 here, so the square fits in 128 bits */
        u128_t sq = mag * mag;
        if (sq >= U96_LIMIT || r.sum + sq >= U96_LIMIT) {
            r.frozen = 1;
            break;
        }
        r.sum += sq;
        r.n++;
    }
    return r;
}

static void check_against_reference(const tg8a_oct_t *s, const int64_t *X, size_t L, int *n_frozen)
{
    for (size_t j = 0; j < N_COMPILED; j++) {
        for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
            ref_acc_t r = reference_acc(X, L, k, compiled[j]);
            tg8a_u96_t sum;
            uint32_t n;
            tg8a_status_t st = tg8a_oct_raw(s, k, compiled[j], &sum, &n);
            if (st != (r.frozen ? TG8A_E_OVERFLOW : TG8A_OK) || n != r.n ||
                u96_value(&sum) != r.sum) {
                print_error(
                    "estimator %d level %u: status %d, %u terms; expected frozen=%d, %u terms\n",
                    (int)compiled[j], k, (int)st, n, r.frozen, r.n);
            }
            assert_int_equal(st, r.frozen ? TG8A_E_OVERFLOW : TG8A_OK);
            assert_int_equal(n, r.n);
            assert_true(u96_value(&sum) == r.sum);
            tg8a_oct_point_t p;
            tg8a_status_t gs = tg8a_oct_get(s, k, compiled[j], &p);
            assert_int_equal(gs, r.frozen ? TG8A_E_OVERFLOW : (r.n ? TG8A_OK : TG8A_E_NODATA));
            assert_int_equal(p.status, gs);
            *n_frozen += r.frozen;
        }
    }
}

/* Buffers of the overflow tests (static: a failing assertion must not leak them). */
#define OVF_HALF ((size_t)1u << 17)
#define OVF_L (2u * OVF_HALF)
#define OVF_EXTRA 1000u
static int32_t ovf_x[OVF_L + OVF_EXTRA];
static int64_t ovf_X[OVF_L + OVF_EXTRA + 1];

/* 2^17 samples of +(2^31-1), then 2^17 of -2^31. The level-17 Allan difference is
 * -2^17 (2^32 - 1), about 2^49: its square, about 2^98, does not fit in 96 bits, so that
 * accumulator must say TG8A_E_OVERFLOW with no term (never a wrapped value). One level down the
 * non-overlapped estimator's only non-zero term is -2^16 (2^32 - 1) = -(2^48 - 2^16), whose square
 * 2^96 - 2^65 + 2^32 just fits: it must be exact. All other accumulators must hold exactly what a
 * 128-bit reference computes, frozen ones included (the P-phase ones near the step overflow). */
static void overflow_detected(void **state)
{
    tg8a_oct_t *s = *state;
    int32_t *x = ovf_x;
    int64_t *X = ovf_X;
    for (size_t i = 0; i < OVF_L; i++) {
        x[i] = i < OVF_HALF ? INT32_MAX : INT32_MIN;
    }
    for (size_t i = OVF_L; i < OVF_L + OVF_EXTRA; i++) {
        x[i] = (int32_t)(((uint32_t)i * 2654435761u) >> 8) - 8388608; /* +-2^23, busy low levels */
    }
    X[0] = 0;
    for (size_t i = 0; i < OVF_L + OVF_EXTRA; i++) {
        X[i + 1] = X[i] + x[i];
    }
    tg8a_oct_cfg_t cfg = {1.0 / 2147483648.0, 0.001, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    assert_int_equal(tg8a_oct_add_block(s, x, OVF_L), TG8A_OK);

    tg8a_oct_point_t p;
    assert_true(17 < TG8A_OCT_LEVELS);
    assert_int_equal(tg8a_oct_get(s, 17, TG8A_EST_AVAR, &p), TG8A_E_OVERFLOW);
    assert_int_equal(p.status, TG8A_E_OVERFLOW);
    assert_int_equal(p.n_terms, 0);
    assert_true(p.var == 0.0);
    assert_int_equal(p.m, 1u << 17);
    assert_int_equal(tg8a_oct_get(s, 17, TG8A_EST_AVAR_P, &p), TG8A_E_OVERFLOW);
    /* level 16, non-overlapped: terms 0, (2^48 - 2^16)^2, 0 */
    tg8a_u96_t sum;
    uint32_t n;
    assert_int_equal(tg8a_oct_raw(s, 16, TG8A_EST_AVAR, &sum, &n), TG8A_OK);
    assert_int_equal(n, 3);
    u128_t big = ((u128_t)1 << 48) - ((u128_t)1 << 16);
    assert_true(u96_value(&sum) == big * big);
    assert_int_equal(tg8a_oct_get(s, 16, TG8A_EST_AVAR, &p), TG8A_OK);
    assert_close(
        p.var, (double)(big * big) / 3.0 / (2.0 * 65536.0 * 65536.0) / 2147483648.0 / 2147483648.0,
        0.0, 1e-15);
    for (uint32_t k = 0; k <= 15; k++) {
        assert_int_equal(tg8a_oct_get(s, k, TG8A_EST_AVAR, &p), TG8A_OK);
    }
    int n_frozen = 0;
    check_against_reference(s, X, OVF_L, &n_frozen);
    assert_true(n_frozen >= 2);

    /* get_all reports the frozen level and says so */
    tg8a_oct_point_t pts[TG8A_OCT_LEVELS];
    size_t n_out;
    assert_int_equal(tg8a_oct_get_all(s, TG8A_EST_AVAR, pts, TG8A_OCT_LEVELS, &n_out),
                     TG8A_E_OVERFLOW);
    assert_int_equal(n_out, 18);
    assert_int_equal(pts[17].level, 17);
    assert_int_equal(pts[17].status, TG8A_E_OVERFLOW);
    assert_int_equal(pts[16].status, TG8A_OK);

    /* more data: the frozen accumulators stay frozen, the others follow */
    assert_int_equal(tg8a_oct_add_block(s, x + OVF_L, OVF_EXTRA), TG8A_OK);
    n_frozen = 0;
    check_against_reference(s, X, OVF_L + OVF_EXTRA, &n_frozen);
    assert_int_equal(tg8a_oct_get(s, 17, TG8A_EST_AVAR, &p), TG8A_E_OVERFLOW);
    /* reset clears the overflow */
    assert_int_equal(tg8a_oct_reset(s), TG8A_OK);
    assert_int_equal(tg8a_oct_get(s, 17, TG8A_EST_AVAR, &p), TG8A_E_NODATA);
}

/* Full-scale alternation: the level-0 sum grows by ~2^64 per sample (it would reach 2^96 after
 * ~2^32 of them); at 2^14 samples every sum is still exact. */
static void full_scale_exact(void **state)
{
    tg8a_oct_t *s = *state;
    const size_t L = 1u << 14;
    int32_t *x = ovf_x;
    int64_t *X = ovf_X;
    X[0] = 0;
    for (size_t i = 0; i < L; i++) {
        x[i] = (i & 1u) ? INT32_MIN : INT32_MAX;
        X[i + 1] = X[i] + x[i];
    }
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    assert_int_equal(tg8a_oct_add_block(s, x, L), TG8A_OK);
    int n_frozen = 0;
    check_against_reference(s, X, L, &n_frozen);
    assert_int_equal(n_frozen, 0);
    tg8a_oct_point_t p;
    assert_int_equal(tg8a_oct_get(s, 0, TG8A_EST_AVAR, &p), TG8A_OK);
    /* every difference is +-(2^32 - 1): var = (2^32 - 1)^2 / 2 */
    assert_close(p.var, 4294967295.0 * 4294967295.0 / 2.0, 0.0, 1e-15);
}

/* ------------------------------------------------------------------ Haar energy identity */

#if TG8A_OCT_HAAR
/* With N = 2^J samples x in one segment and S_k the Haar sum at level k (m = 2^k: the squared
 * differences of the block sums of the pairs (2j, 2j+1), 2^(J-k-1) of them), the orthonormal Haar
 * transform's coefficients are (B_{2j+1} - B_{2j}) / sqrt(2m) and the mean's is sum(x) / sqrt(N),
 * so Parseval gives sum x^2 = (sum x)^2 / N + sum_k S_k / 2^(k+1). Times N:
 *     sum_k 2^(J-k-1) S_k = N sum(x^2) - (sum x)^2           (exact integers)
 * and with var_k = S_k / (2 m^2 n_k), n_k = N / (2m), i.e. S_k = m N var_k:
 *     sum_k var_k = 2 (sum(x^2) / N - (sum x / N)^2) = twice the population variance. */
static void haar_identity_one(tg8a_oct_t *s, const int32_t *x, uint32_t J, double scale)
{
    const size_t N = (size_t)1u << J;
    assert_true(J < TG8A_OCT_LEVELS);
    tg8a_oct_cfg_t cfg = {scale, 0.001, 0, 0};
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    assert_int_equal(tg8a_oct_add_block(s, x, N), TG8A_OK);
    s128_t sx = 0;
    u128_t sxx = 0;
    for (size_t i = 0; i < N; i++) {
        sx += x[i];
        sxx += (u128_t)((s128_t)x[i] * x[i]);
    }
    u128_t sx_mag = (u128_t)(sx < 0 ? -sx : sx);
    u128_t rhs = (u128_t)N * sxx - sx_mag * sx_mag;
    u128_t lhs = 0;
    double var_sum = 0.0;
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
        tg8a_u96_t sum;
        uint32_t n;
        assert_int_equal(tg8a_oct_raw(s, k, TG8A_EST_HAAR, &sum, &n), TG8A_OK);
        tg8a_oct_point_t p;
        if (k >= J) {
            assert_int_equal(n, 0);
            assert_int_equal(tg8a_oct_get(s, k, TG8A_EST_HAAR, &p), TG8A_E_NODATA);
            continue;
        }
        assert_int_equal(n, (uint32_t)1u << (J - k - 1));
        lhs += ((u128_t)1 << (J - k - 1)) * u96_value(&sum);
        assert_int_equal(tg8a_oct_get(s, k, TG8A_EST_HAAR, &p), TG8A_OK);
        var_sum += p.var;
    }
    assert_true(lhs == rhs);
    /* population variance from the exact integers: one rounding of rhs, one of N^2 (exact, a
     * power of two) and of the quotient, times scale^2 */
    double pop = (double)rhs / ((double)N * (double)N) * scale * scale;
    /* each var_k carries a few ulp (u96 -> double, 2 divisions, 2 products) and the sum of J <= 16
     * positive terms adds J roundings: well under 1e-14 relative */
    assert_close(var_sum, 2.0 * pop, 0.0, 1e-14);
}

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static uint32_t rnd(void)
{
    /* xorshift64*: a fixed, reproducible sequence */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (uint32_t)((rng_state * 2685821657736338717u) >> 32);
}

static void haar_identity(void **state)
{
    tg8a_oct_t *s = *state;
    const uint32_t Jmax = 14;
    int32_t *x = ovf_x; /* 2^18 + 1000 entries */
    /* full-scale uniform int32: the level-(J-1) sums approach 2^(2J + 62) */
    for (size_t i = 0; i < (1u << 12); i++) {
        x[i] = (int32_t)rnd();
    }
    haar_identity_one(s, x, 12, 1.0);
    haar_identity_one(s, x, 1, 2.0 / 1024.0);
    /* the extremes: +(2^31-1) and -2^31 in random order */
    for (size_t i = 0; i < (1u << 10); i++) {
        x[i] = (rnd() & 1u) ? INT32_MAX : INT32_MIN;
    }
    haar_identity_one(s, x, 10, 1.0);
    /* small values and a drift over many levels */
    for (size_t i = 0; i < (1u << Jmax); i++) {
        x[i] = (int32_t)(rnd() % 201u) - 100 + (int32_t)(i / 64u);
    }
    haar_identity_one(s, x, Jmax, 1.0 / 128.0);
    /* constant data: every S_k is 0 and so is the population variance */
    for (size_t i = 0; i < 256; i++) {
        x[i] = -123456789;
    }
    haar_identity_one(s, x, 8, 0.01);
}
#endif

/* ------------------------------------------------------------------ the fast path */

/* tg8a_octave.c's fast path (FAST_TOP: the unchecked per-sample interval and the in-register
 * block loop) must give exactly the sums of the definition, compared with the brute-force
 * reference above for streams that enter and leave the fast range (samples around +-2^21 ..
 * +-2^24: the range of every variant's fast path lies in there), end segments (gaps, invalid and
 * saturated samples), arrive through single calls, the block entry in odd buffer sizes and the
 * float front-end, and one that carries the low 64 bits of a sum (the fast interval must stop
 * short of that carry and the checked path take it). */
static int32_t buf[REF_MAX];
static uint32_t lcg_state;

static uint32_t lcg24(void)
{
    lcg_state = lcg_state * 1664525u + 1013904223u;
    return lcg_state >> 8; /* 24 bits */
}

/* A stream that keeps entering and leaving the fast range: mostly 12-bit noise, now and then a
 * stretch of 24-bit codes, single outliers at and around the powers of two 2^21 .. 2^24 (both
 * signs, both sides of each), and segment ends. Returns the samples written; *ends marks where a
 * segment ends before the sample (1 gap, 2 an invalid sample). */
static size_t make_stream(int32_t *x, uint8_t *ends, size_t len)
{
    static const int32_t edge[] = {(1 << 21) - 1, 1 << 21, (1 << 22) - 1, 1 << 22,
                                   (1 << 23) - 1, 1 << 23, (1 << 24) - 1, 1 << 24};
    int wide = 0;
    for (size_t i = 0; i < len; i++) {
        uint32_t u = lcg24();
        ends[i] = 0;
        if (u % 5003u == 0u) {
            ends[i] = (uint8_t)(1u + (u >> 20) % 2u);
        }
        if (u % 1999u == 0u) {
            wide = wide ? 0 : 300 + (int)(u % 700u); /* a stretch of 24-bit codes */
        }
        if (wide > 0) {
            wide--;
            x[i] = (int32_t)lcg24() - (1 << 23);
        } else if (u % 613u == 0u) {
            int32_t e = edge[(u >> 10) % 8u];
            x[i] = (u >> 13) % 2u ? e : -e;
        } else {
            x[i] = (int32_t)(lcg24() % 4096u) - 2048;
        }
    }
    return len;
}

static uint8_t ends_buf[REF_MAX];

/* The mixed stream through one entry point; checked every 97 samples and at every segment end. */
static void mixed_stream(void **state, int how)
{
    tg8a_oct_t *s = *state;
    lcg_state = 12345u + (uint32_t)how;
    memset(&brute, 0, sizeof brute);
    size_t n = make_stream(buf, ends_buf, 120000u);
    assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
    size_t i = 0;
    long checks = 0;
    while (i < n) {
        if (ends_buf[i] != 0u) {
            ref_check(s, &brute, (long)i);
            if (ends_buf[i] == 1u) {
                assert_int_equal(tg8a_oct_gap(s), TG8A_OK);
            } else {
                assert_int_equal(tg8a_oct_add_invalid(s), TG8A_OK);
            }
            ref_gap(&brute);
        }
        /* the samples up to the next segment end, in one piece or in buffers of 1 .. 300 */
        size_t stop = i + 1;
        while (stop < n && ends_buf[stop] == 0u) {
            stop++;
        }
        while (i < stop) {
            size_t k = how == 0 ? 1u : 1u + lcg24() % 300u;
            k = k < stop - i ? k : stop - i;
            if (how == 0) {
                assert_int_equal(tg8a_oct_add(s, buf[i]), TG8A_OK);
            } else if (how == 1) {
                assert_int_equal(tg8a_oct_add_block(s, buf + i, k), TG8A_OK);
            } else {
                for (size_t j = 0; j < k; j++) { /* scale 1: a count is its own value */
                    assert_int_equal(tg8a_oct_add_f32(s, (float)buf[i + j]), TG8A_OK);
                }
            }
            for (size_t j = 0; j < k; j++) {
                ref_add(&brute, buf[i + j]);
            }
            i += k;
            if (i / 97u != (i - k) / 97u) {
                ref_check(s, &brute, (long)i);
                checks++;
            }
        }
    }
    ref_check(s, &brute, (long)n);
    assert_true(checks > 300); /* one per 97 samples crossed: 1237 single, about 700 in blocks */
}

static void mixed_single(void **state)
{
    mixed_stream(state, 0);
}

static void mixed_block(void **state)
{
    mixed_stream(state, 1);
}

static void mixed_f32(void **state)
{
    mixed_stream(state, 2);
}

/* Saturation limits inside the fast range: the block entry's fast loop must reject exactly the
 * samples at or beyond them (each ends its segment) and keep all others. */
static void saturation_in_block(void **state)
{
    tg8a_oct_t *s = *state;
    tg8a_oct_cfg_t cfg = {1.0, 1.0, -1500, 1700};
    assert_int_equal(tg8a_oct_init(s, &cfg), TG8A_OK);
    memset(&brute, 0, sizeof brute);
    lcg_state = 777u;
    size_t n = 100000u, rejected = 0;
    for (size_t i = 0; i < n; i++) {
        buf[i] = (int32_t)(lcg24() % 4096u) - 2048; /* 1 in about 8 beyond a limit */
        if (lcg24() % 16u != 0u) {
            buf[i] = (int32_t)(lcg24() % 2048u) - 1024; /* longer clean runs too */
        }
    }
    size_t i = 0;
    while (i < n) {
        size_t k = 1u + lcg24() % 257u;
        k = k < n - i ? k : n - i;
        int any = 0;
        for (size_t j = 0; j < k; j++) {
            if (buf[i + j] <= cfg.sat_low || buf[i + j] >= cfg.sat_high) {
                ref_gap(&brute);
                rejected++;
                any = 1;
            } else {
                ref_add(&brute, buf[i + j]);
            }
        }
        assert_int_equal(tg8a_oct_add_block(s, buf + i, k), any ? TG8A_REJECTED : TG8A_OK);
        i += k;
        if (i % 7u == 0u) {
            ref_check(s, &brute, (long)i);
        }
    }
    ref_check(s, &brute, (long)n);
    tg8a_oct_counts_t cnt;
    assert_int_equal(tg8a_oct_counts(s, &cnt), TG8A_OK);
    assert_int_equal(cnt.n_invalid, rejected);
    assert_int_equal(cnt.n_valid, n - rejected);
}

/* Level 0's Hadamard terms of +-(2^21 - 1) alternating are 4 (2^21 - 1), squares just below 2^46:
 * after 2^18 of them the low 64 bits of that sum carry into the third word. Every sample is in
 * the fast range of every variant: the fast intervals must stop short of the carry and the
 * checked path take it. Checked around the carry, every 4099 samples and at the end, through
 * both entry points. */
static void low_word_carry(void **state)
{
    tg8a_oct_t *s = *state;
    const int32_t L = (1 << 21) - 1;
    for (int how = 0; how < 2; how++) {
        assert_int_equal(tg8a_oct_init(s, NULL), TG8A_OK);
        memset(&brute, 0, sizeof brute);
        size_t n = 270000u; /* the carry comes at about 262146 */
        for (size_t i = 0; i < n; i++) {
            buf[i] = i % 2u ? -L : L;
        }
        /* the step where level 0's Hadamard sum reaches 2^64: (c - 2) * 16 L^2 >= 2^64 */
        size_t carry = (size_t)((((u128_t)1 << 64) / ((u128_t)16 * (u128_t)L * (u128_t)L)) + 2u);
        size_t i = 0;
        while (i < n) {
            size_t k = how == 0 ? 1u : 1u + (i * 7u) % 301u;
            k = k < n - i ? k : n - i;
            if (how == 0) {
                assert_int_equal(tg8a_oct_add(s, buf[i]), TG8A_OK);
            } else {
                assert_int_equal(tg8a_oct_add_block(s, buf + i, k), TG8A_OK);
            }
            for (size_t j = 0; j < k; j++) {
                ref_add(&brute, buf[i + j]);
            }
            i += k;
            if ((i + 300u > carry && i < carry + 300u) || i % 4099u < k) {
                ref_check(s, &brute, (long)i);
            }
        }
        ref_check(s, &brute, (long)n);
        tg8a_u96_t sum;
        uint32_t nt;
        assert_int_equal(tg8a_oct_raw(s, 0, TG8A_EST_AVAR_P, &sum, &nt), TG8A_OK);
#if TG8A_OCT_HADAMARD
        assert_int_equal(tg8a_oct_raw(s, 0, TG8A_EST_HVAR_P, &sum, &nt), TG8A_OK);
        assert_true(sum.w[2] >= 1u); /* the carry happened */
#endif
    }
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, state_setup, state_teardown)
    const struct CMUnitTest tests[] = {
        T(null_pointers),
        T(uninitialised_state),
        T(bad_config),
        T(default_config),
        T(bad_level_and_estimator),
        T(get_all_cap),
        T(confidence_interval),
        T(range_errors),
        T(deferred_exact),
        T(add_f32_rejects),
        T(add_f32_extreme_scale),
        T(saturation),
        T(segments),
        T(overflow_detected),
        T(full_scale_exact),
#if TG8A_OCT_HAAR
        T(haar_identity),
#endif
        T(mixed_single),
        T(mixed_block),
        T(mixed_f32),
        T(saturation_in_block),
        T(low_word_carry),
    };
    return cmocka_run_group_tests_name("octave_" TG8A_VARIANT, tests, NULL, NULL);
}
