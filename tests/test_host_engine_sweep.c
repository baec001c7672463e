/* The engine's sweep (host/stats/engine.c): eng_compute_grid, which advances every m of a batch
 * along one walk over each segment, split over threads, reading the spool mapped or in chunks,
 * against a direct evaluation written here from the formulas, and against itself under every
 * thread count, read mode and accumulation path (results must not depend on any of them, byte
 * for byte). The records have gaps, segments of every edge length, values at the int32 limits,
 * and m around the sweep's block (4096) and window (2 x 4096) and near the segment lengths. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/engine.h"

/* ---- a direct evaluation: one segment's phase in memory ---------------------------------- */

typedef struct {
    eng_u192_t s;   /* exact sum of squares (not mdev/tdev) */
    long double md; /* mdev: sum of S^2 in long double (compared to 1e-12) */
    uint64_t n;
    unsigned ovf;
} ref_t;

static void ref_add(ref_t *r, s128_t v)
{
    /* |v| < 2^63 for the statistics summed exactly here */
    eng_add_sq(&r->s, (int64_t)v, &r->ovf, 1u);
    r->n++;
}

/* One segment of L counts c: adds the terms of statistic st at m to r. */
static void ref_segment(const int32_t *c, uint64_t L, eng_stat_t st, uint64_t m, ref_t *r)
{
    int64_t *x = malloc((L + 1) * sizeof *x);
    x[0] = 0;
    for (uint64_t i = 0; i < L; i++) {
        x[i + 1] = x[i] + c[i];
    }
    switch (st) {
    case ENG_ADEV:
    case ENG_OADEV:
        for (uint64_t i = 0; i + 2 * m <= L; i += st == ENG_ADEV ? m : 1) {
            ref_add(r, (s128_t)x[i + 2 * m] - 2 * (s128_t)x[i + m] + x[i]);
        }
        break;
    case ENG_HDEV:
    case ENG_OHDEV:
        for (uint64_t i = 0; i + 3 * m <= L; i += st == ENG_HDEV ? m : 1) {
            ref_add(r, (s128_t)x[i + 3 * m] - 3 * (s128_t)x[i + 2 * m] + 3 * (s128_t)x[i + m] -
                           x[i]);
        }
        break;
    case ENG_MDEV:
    case ENG_TDEV:
        /* S_j = sum_{i=j}^{j+m-1} D_i from the second integral of the phase (P), not from
         * the running form the engine uses */
        {
            s128_t *P = malloc((L + 2) * sizeof *P);
            P[0] = 0;
            for (uint64_t i = 0; i <= L; i++) {
                P[i + 1] = P[i] + x[i];
            }
            for (uint64_t j = 0; j + 3 * m <= L + 1; j++) {
                s128_t S = (P[j + 3 * m] - P[j + 2 * m]) - 2 * (P[j + 2 * m] - P[j + m]) +
                           (P[j + m] - P[j]);
                /* every S here is below 2^63 (the records' values keep it there); converted from
                 * int64, since valgrind's emulation gets negative __int128 -> long double wrong */
                assert_true(S < ((s128_t)1 << 62) && S > -((s128_t)1 << 62));
                long double f = (long double)(int64_t)S;
                r->md += f * f;
                r->n++;
            }
            free(P);
        }
        break;
    case ENG_TOTDEV:
        if (L >= 2 && 2 * m <= L) {
            /* x*(j) for j in [-(L-1), 2L-1]: reflections about both ends (SP 1065) */
            for (uint64_t i = 1; i < L; i++) {
                int64_t k = (int64_t)i, mm = (int64_t)m, LL = (int64_t)L;
                int64_t idx[3] = {k - mm, k, k + mm};
                s128_t v[3];
                for (int t = 0; t < 3; t++) {
                    int64_t j = idx[t];
                    if (j < 0) {
                        v[t] = 2 * (s128_t)x[0] - x[-j];
                    } else if (j > LL) {
                        v[t] = 2 * (s128_t)x[L] - x[2 * LL - j];
                    } else {
                        v[t] = x[j];
                    }
                }
                ref_add(r, v[0] - 2 * v[1] + v[2]);
            }
        }
        break;
    default:
        break;
    }
    free(x);
}

/* ---- records -------------------------------------------------------------------------------- */

static uint64_t rng_state;

static uint64_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

typedef struct {
    int32_t *c;
    uint64_t *len;
    size_t n_seg;
    uint64_t total;
} rec_t;

/* Segments of the given lengths; kind 0: a random walk plus white noise in int16 range, 1:
 * values at and near the int32 limits (INT32_MIN included), 2: a constant. */
static rec_t make_record(const uint64_t *len, size_t n_seg, int kind, uint64_t seed)
{
    rec_t r;
    rng_state = seed;
    r.n_seg = n_seg;
    r.len = malloc(n_seg * sizeof *r.len);
    r.total = 0;
    for (size_t g = 0; g < n_seg; g++) {
        r.len[g] = len[g];
        r.total += len[g];
    }
    r.c = malloc((r.total ? r.total : 1) * sizeof *r.c);
    int64_t walk = 0;
    for (uint64_t i = 0; i < r.total; i++) {
        if (kind == 0) {
            walk += (int64_t)(rnd() % 7) - 3;
            if (walk > 20000 || walk < -20000) {
                walk /= 2;
            }
            r.c[i] = (int32_t)(walk + (int64_t)(rnd() % 2001) - 1000);
        } else if (kind == 1) {
            uint64_t u = rnd();
            r.c[i] = (u & 1) ? INT32_MIN + (int32_t)(u >> 60) : INT32_MAX - (int32_t)(u >> 61);
        } else {
            r.c[i] = 12345;
        }
    }
    return r;
}

static void free_record(rec_t *r)
{
    free(r->c);
    free(r->len);
}

/* An engine over the record: a gap between segments, an invalid sample after every other. */
static void load(eng_t *e, const rec_t *r, uint64_t map_max, int checked)
{
    char msg[256];
    assert_int_equal(eng_open(e, spool_tmpdir(NULL), 0.5, 0.01, msg, sizeof msg), 0);
    eng_set_read_mode(e, map_max, checked);
    uint64_t at = 0;
    for (size_t g = 0; g < r->n_seg; g++) {
        if (g > 0) {
            if (g % 2) {
                eng_gap(e);
            } else {
                eng_invalid(e);
            }
        }
        for (uint64_t i = 0; i < r->len[g]; i++) {
            assert_int_equal(eng_add(e, r->c[at++], msg, sizeof msg), 0);
        }
    }
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

/* The same engine fed through eng_add_block in blocks of every awkward size (1, around the page
 * of 4096 counts, longer than it), the block boundaries independent of the segments'. */
static void load_blocks(eng_t *e, const rec_t *r, uint64_t map_max)
{
    static const size_t sizes[] = {1, 4095, 4096, 4097, 3, 10000, 2, 8191};
    char msg[256];
    assert_int_equal(eng_open(e, spool_tmpdir(NULL), 0.5, 0.01, msg, sizeof msg), 0);
    eng_set_read_mode(e, map_max, 0);
    uint64_t at = 0;
    size_t k = 0;
    for (size_t g = 0; g < r->n_seg; g++) {
        if (g > 0) {
            if (g % 2) {
                eng_gap(e);
            } else {
                eng_invalid(e);
            }
        }
        assert_int_equal(eng_add_block(e, r->c + at, 0, msg, sizeof msg), 0); /* no-op */
        uint64_t left = r->len[g];
        while (left > 0) {
            size_t n = sizes[k++ % (sizeof sizes / sizeof *sizes)];
            n = n < left ? n : (size_t)left;
            assert_int_equal(eng_add_block(e, r->c + at, n, msg, sizeof msg), 0);
            at += n;
            left -= n;
        }
    }
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

/* The rows of every statistic at every m in ms, in one call. */
static eng_point_t *grid(eng_t *e, const uint64_t *ms, size_t n_m, unsigned threads)
{
    char msg[256];
    unsigned *masks = malloc(n_m * sizeof *masks);
    for (size_t i = 0; i < n_m; i++) {
        masks[i] = ENG_ALL;
    }
    eng_point_t *out = calloc(n_m * ENG_NSTATS, sizeof *out);
    eng_set_threads(e, threads);
    assert_int_equal(eng_compute_grid(e, n_m, ms, masks, out, msg, sizeof msg), 0);
    free(masks);
    return out;
}

/* The fields that reach the output, compared byte for byte. */
static void assert_same_rows(const eng_point_t *a, const eng_point_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (a[i].status != b[i].status || a[i].n_terms != b[i].n_terms ||
            memcmp(&a[i].var, &b[i].var, sizeof a[i].var) != 0 ||
            memcmp(&a[i].dev, &b[i].dev, sizeof a[i].dev) != 0 || a[i].sum.lo != b[i].sum.lo ||
            a[i].sum.hi != b[i].sum.hi || a[i].m != b[i].m) {
            fail_msg("row %zu (%s m=%llu) differs: %.17g %.17g, terms %llu %llu, status %d %d", i,
                     eng_stat_name(a[i].stat), (unsigned long long)a[i].m, a[i].dev, b[i].dev,
                     (unsigned long long)a[i].n_terms, (unsigned long long)b[i].n_terms,
                     (int)a[i].status, (int)b[i].status);
        }
    }
}

/* The grid on the given threads gives exactly the rows of base. */
static void assert_same_grid(eng_t *e, const eng_point_t *base, const uint64_t *ms, size_t n_m,
                             unsigned threads)
{
    eng_point_t *o = grid(e, ms, n_m, threads);
    assert_same_rows(base, o, n_m * ENG_NSTATS);
    free(o);
}

/* Every row against the direct evaluation: exact sums and term counts, values to 1e-12. */
static void assert_reference(const rec_t *r, const eng_point_t *out, const uint64_t *ms, size_t n_m)
{
    for (size_t i = 0; i < n_m; i++) {
        for (unsigned s = 0; s < ENG_NSTATS; s++) {
            const eng_point_t *p = &out[i * ENG_NSTATS + s];
            ref_t rf;
            memset(&rf, 0, sizeof rf);
            uint64_t at = 0;
            for (size_t g = 0; g < r->n_seg; g++) {
                ref_segment(r->c + at, r->len[g], (eng_stat_t)s, ms[i], &rf);
                at += r->len[g];
            }
            assert_true(p->m == ms[i]);
            if (p->n_terms != rf.n) {
                fail_msg("%s m=%llu: %llu terms, expected %llu", eng_stat_name((eng_stat_t)s),
                         (unsigned long long)ms[i], (unsigned long long)p->n_terms,
                         (unsigned long long)rf.n);
            }
            if (rf.n == 0) {
                assert_int_equal(p->status, ENG_NODATA);
                continue;
            }
            assert_int_equal(p->status, ENG_OK);
            long double md = (long double)ms[i], n = (long double)rf.n, var;
            if (s == ENG_MDEV || s == ENG_TDEV) {
                var = rf.md / (2.0L * md * md * md * md * n) * 0.25L;
                if (s == ENG_TDEV) {
                    long double tau = md * 0.01L;
                    var = var * tau * tau / 3.0L;
                }
            } else {
                if (p->sum.lo != rf.s.lo || p->sum.hi != rf.s.hi) {
                    fail_msg("%s m=%llu: the exact sum differs", eng_stat_name((eng_stat_t)s),
                             (unsigned long long)ms[i]);
                }
                long double k = (s == ENG_HDEV || s == ENG_OHDEV) ? 6.0L : 2.0L;
                var = eng_u192_value(&rf.s) / (k * md * md * n) * 0.25L;
            }
            if (!(fabs(p->var - (double)var) <= 1e-12 * fabs((double)var))) {
                fail_msg("%s m=%llu: variance %.17g, expected %.17g",
                         eng_stat_name((eng_stat_t)s), (unsigned long long)ms[i], p->var,
                         (double)var);
            }
        }
    }
}

/* ---- tests ------------------------------------------------------------------------------- */

/* m around the block (4096) and window (8192) edges, small m, and m near the segment lengths. */
static const uint64_t long_ms[] = {1,    2,    3,    5,    7,    64,   4095, 4096, 4097,
                                   5000, 8191, 8192, 8193, 8194, 9000, 11000, 13332, 13333,
                                   13334, 20000};

static void sweep_matches_the_formulas(void **state)
{
    (void)state;
    /* 40000 (m up to 20000 = L/2), 40001 = 3 x 13333 + 2, short segments of 1, 2, 3 and 7 */
    const uint64_t len[] = {40000, 1, 40001, 2, 3, 7, 26666};
    rec_t r = make_record(len, sizeof len / sizeof *len, 0, 0x9e3779b97f4a7c15ull);
    eng_t e;
    load(&e, &r, 0, 0); /* read in chunks (16384 counts: segments cross chunk edges) */
    size_t n_m = sizeof long_ms / sizeof *long_ms;
    eng_point_t *out = grid(&e, long_ms, n_m, 1);
    assert_reference(&r, out, long_ms, n_m);
    free(out);
    eng_close(&e);
    free_record(&r);
}

static void threads_read_modes_and_paths_agree(void **state)
{
    (void)state;
    const uint64_t len[] = {30001, 5, 17000, 8193, 1, 16386};
    rec_t r = make_record(len, sizeof len / sizeof *len, 0, 12345);
    size_t n_m = sizeof long_ms / sizeof *long_ms;
    eng_t e;
    load(&e, &r, UINT64_MAX, 0); /* mapped */
    eng_point_t *base = grid(&e, long_ms, n_m, 1);
    for (unsigned t = 2; t <= 4; t++) {
        assert_same_grid(&e, base, long_ms, n_m, t);
    }
    /* one m at a time gives the same rows as the batch */
    for (size_t i = 0; i < n_m; i++) {
        eng_point_t p[ENG_NSTATS];
        char msg[256];
        assert_int_equal(eng_compute(&e, long_ms[i], ENG_ALL, p, msg, sizeof msg), 0);
        assert_same_rows(base + i * ENG_NSTATS, p, ENG_NSTATS);
    }
    eng_close(&e);
    load(&e, &r, 0, 1); /* in chunks, every square checked */
    assert_same_grid(&e, base, long_ms, n_m, 2);
    eng_close(&e);
    free(base);
    free_record(&r);
}

static void many_batches_and_mixed_masks(void **state)
{
    (void)state;
    const uint64_t len[] = {3000, 4, 2500};
    rec_t r = make_record(len, sizeof len / sizeof *len, 0, 777);
    eng_t e;
    load(&e, &r, 0, 0);
    /* every m from 1 to 3 * ENG_BATCH + 5 (four batches), and some beyond every segment */
    size_t n_m = 3 * ENG_BATCH + 5 + 3;
    uint64_t *ms = malloc(n_m * sizeof *ms);
    for (size_t i = 0; i < n_m - 3; i++) {
        ms[i] = i + 1;
    }
    ms[n_m - 3] = 1250;
    ms[n_m - 2] = 1501;
    ms[n_m - 1] = 100000;
    eng_point_t *out = grid(&e, ms, n_m, 3);
    assert_reference(&r, out, ms, n_m);
    /* each statistic alone (the strided path for adev and hdev alone), on two threads */
    unsigned *masks = malloc(n_m * sizeof *masks);
    eng_point_t *one = calloc(n_m * ENG_NSTATS, sizeof *one);
    char msg[256];
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        for (size_t i = 0; i < n_m; i++) {
            masks[i] = ENG_BIT(s) | (i % 3 == 0 ? ENG_BIT(ENG_ADEV) : 0u);
        }
        eng_set_threads(&e, 2);
        assert_int_equal(eng_compute_grid(&e, n_m, ms, masks, one, msg, sizeof msg), 0);
        for (size_t i = 0; i < n_m; i++) {
            assert_same_rows(&out[i * ENG_NSTATS + s], &one[i * ENG_NSTATS + s], 1);
        }
    }
    free(masks);
    free(one);
    free(out);
    free(ms);
    eng_close(&e);
    free_record(&r);
}

static void int32_limits_stay_exact(void **state)
{
    (void)state;
    const uint64_t len[] = {20000, 3, 9000};
    rec_t r = make_record(len, sizeof len / sizeof *len, 1, 4242);
    const uint64_t ms[] = {1, 2, 3, 1000, 3000, 4096, 4097, 8192, 8193, 10000};
    size_t n_m = sizeof ms / sizeof *ms;
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, n_m, 2);
    assert_reference(&r, out, ms, n_m);
    eng_close(&e);
    load(&e, &r, UINT64_MAX, 1);
    assert_same_grid(&e, out, ms, n_m, 1);
    free(out);
    eng_close(&e);
    free_record(&r);
}

static void constant_and_tiny_records(void **state)
{
    (void)state;
    const uint64_t len[] = {1, 2, 3, 4, 5, 6};
    rec_t r = make_record(len, sizeof len / sizeof *len, 2, 1);
    const uint64_t ms[] = {1, 2, 3, 4};
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, 4, 2);
    assert_reference(&r, out, ms, 4);
    for (size_t i = 0; i < 4 * ENG_NSTATS; i++) {
        assert_true(out[i].status == ENG_NODATA || out[i].var == 0.0);
    }
    free(out);
    eng_close(&e);
    free_record(&r);
}

/* Segment g of r becomes a square wave +-amp[g] of half-period half[g], or random signs where
 * half[g] is 0. */
static void square_waves(rec_t *r, const uint64_t *half, const int32_t *amp)
{
    uint64_t at = 0;
    for (size_t g = 0; g < r->n_seg; g++) {
        for (uint64_t i = 0; i < r->len[g]; i++) {
            if (half[g] > 0) {
                r->c[at + i] = ((i / half[g]) % 2) ? -amp[g] : amp[g];
            } else {
                r->c[at + i] = (rnd() & 1) ? -amp[g] : amp[g];
            }
        }
        at += r->len[g];
    }
}

/* The vectorised squares (engine.c, "exact squares, vectorised") take a term when its bound,
 * 2 m max|count| for D and 4 m max|count| for H, is below 2^31. Square waves of amplitude
 * A = 2^20 - 1 and half-period m reach those bounds: |D| = 2 m A at m = 1024 and |H| = 4 m A at
 * m = 512 are 2^31 - 2^11, the largest terms the 32-bit path ever sees; m = 2048 (D) and 1024
 * (H) are the first beyond it (the 128-bit path, unless a block's terms are all within 2^31:
 * checked per block). Square waves of half-period 4096 and amplitude 2^18 (2^18 + 1) have
 * |D| = 2^31 (2^31 + 2^13) at m = 4096, where only that check lets a block take the 32-bit path:
 * -2^31 and 2^31 are the edge. A random +-A segment fills the lanes with mixed signs. Exact sums
 * against the direct evaluation, and the same rows from every square checked, from 1, 2 and
 * 7 threads, and from the generic kernels where the AVX2 ones ran. */
static void lane_bounds_at_the_tier_edge(void **state)
{
    (void)state;
    const int32_t A = (1 << 20) - 1;
    const uint64_t len[] = {3 * 4096 + 7, 2 * 4096 + 3, 9000, 5 * 4096 + 5, 4 * 4096 + 1};
    const uint64_t half[] = {1024, 512, 0, 4096, 4096};
    const int32_t amp[] = {A, A, A, 1 << 18, (1 << 18) + 1};
    rec_t r = make_record(len, 5, 0, 99);
    square_waves(&r, half, amp);
    const uint64_t ms[] = {1, 2, 511, 512, 513, 1023, 1024, 1025, 2048, 3000, 4096};
    size_t n_m = sizeof ms / sizeof *ms;
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, n_m, 1);
    assert_reference(&r, out, ms, n_m);
    /* the terms did reach the bound: oadev at m = 1024 and ohdev at m = 512 have terms of
     * magnitude 2^31 - 2^11 (the first segment's D at every multiple of 2048, the second's H
     * at every multiple of 1024), so each sum is at least one such square */
    const long double top = 0x1p31L - 0x1p11L;
    const eng_point_t *p = &out[6 * ENG_NSTATS + ENG_OADEV];
    assert_true(p->m == 1024 && p->status == ENG_OK);
    assert_true(eng_u192_value(&p->sum) >= top * top);
    p = &out[3 * ENG_NSTATS + ENG_OHDEV];
    assert_true(p->m == 512 && p->status == ENG_OK);
    assert_true(eng_u192_value(&p->sum) >= top * top);
    for (unsigned t = 2; t <= 7; t += 5) {
        assert_same_grid(&e, out, ms, n_m, t);
    }
    eng_set_scan(&e, ENG_SCAN_SSE2); /* the generic squares at the same edges */
    assert_same_grid(&e, out, ms, n_m, 1);
    eng_close(&e);
    load(&e, &r, UINT64_MAX, 1);
    assert_same_grid(&e, out, ms, n_m, 2);
    eng_close(&e);
    free(out);
    free_record(&r);
}

/* An octave grid (the grid analyze uses most) on 1, 2 and 7 threads: the split over threads
 * follows the estimated cost of each m, and the rows must not depend on it, byte for byte. */
static void octave_grid_any_thread_count(void **state)
{
    (void)state;
    const uint64_t len[] = {70000, 3, 20001};
    rec_t r = make_record(len, 3, 0, 2024);
    uint64_t ms[17];
    size_t n_m = 0;
    for (uint64_t m = 1; m <= 65536; m *= 2) {
        ms[n_m++] = m;
    }
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *base = grid(&e, ms, n_m, 1);
    assert_reference(&r, base, ms, n_m);
    for (unsigned t = 2; t <= 7; t += 5) {
        assert_same_grid(&e, base, ms, n_m, t);
    }
    eng_close(&e);
    free(base);
    free_record(&r);
}

/* The phase streams' vectorised running sum (engine.c, ENG_SCAN_MAX) takes records whose
 * largest |count| is below 2^17: a fill's run of up to 2^12 counts then has partial sums below
 * 2^29, which the 32-bit sums give exactly. Runs of 20000 counts of one sign at 2^17 - 1 (and
 * -2^17 + 1) take every block's partial sums to that; the same record at 2^18 - 1 takes the
 * scalar sums (and the 64-bit D path). m in the window and beyond it (own
 * streams; all seven statistics, so the 64-bit values are built too). A segment of 130000 counts
 * slides the window past two of its moves (engine.c, ENG_WSLIDE). Exact sums against the direct
 * evaluation (with the fastest running sum the CPU has: AVX2 here), the same rows from the SSE2
 * and the scalar sums, and with the counts given by eng_add_block, mapped or read in chunks. */
static void scan_bound_and_window_moves(void **state)
{
    (void)state;
    const int32_t B = (1 << 17) - 1;
    const uint64_t len[] = {130000, 5, 45000};
    const uint64_t ms[] = {1, 3, 4096, 4097, 8191, 8192, 8193, 12000, 20000};
    size_t n_m = sizeof ms / sizeof *ms;
    for (int edge = 0; edge < 2; edge++) {
        rec_t r = make_record(len, 3, 0, 31337);
        for (uint64_t i = 0; i < r.total; i++) {
            int32_t v = (edge ? 2 * B + 1 : B) - (int32_t)(rnd() % 3);
            r.c[i] = ((i / 20000) % 2) ? -v : v;
        }
        eng_t e;
        load(&e, &r, 0, 0);
        eng_point_t *out = grid(&e, ms, n_m, 1);
        assert_reference(&r, out, ms, n_m);
        eng_close(&e);
        for (int mapped = 0; mapped < 2; mapped++) {
            load_blocks(&e, &r, mapped ? UINT64_MAX : 0);
            assert_int_equal(eng_n_samples(&e), r.total);
            assert_int_equal(eng_n_segments(&e), 3);
            assert_same_grid(&e, out, ms, n_m, 2);
            eng_close(&e);
        }
        /* the streams' running sums 4 at a time and one by one: the same rows */
        for (unsigned mode = ENG_SCAN_SSE2; mode <= ENG_SCAN_SCALAR; mode++) {
            load(&e, &r, 0, 0);
            eng_set_scan(&e, mode);
            assert_same_grid(&e, out, ms, n_m, 1);
            eng_close(&e);
        }
        free(out);
        free_record(&r);
    }
}

/* The rows of every statistic at m on an engine over r: the fastest kernels (AUTO: the AVX-512
 * IFMA ones where the CPU has them), the generic ones (SSE2), on 2 threads, and every square
 * checked (the general path: mdev's S term by term in 128 bits) all give base, byte for byte. */
static void assert_every_path(const rec_t *r, const eng_point_t *base, const uint64_t *ms,
                              size_t n_m)
{
    eng_t e;
    load(&e, r, 0, 0);
    eng_set_scan(&e, ENG_SCAN_SSE2);
    assert_same_grid(&e, base, ms, n_m, 1);
    eng_set_scan(&e, ENG_SCAN_AUTO);
    assert_same_grid(&e, base, ms, n_m, 2);
    eng_close(&e);
    load(&e, r, UINT64_MAX, 1);
    assert_same_grid(&e, base, ms, n_m, 1);
    eng_close(&e);
}

/* D beyond its a-priori 2^31 while max|count| < 2^17 (engine.c, block_d32x): each block's D
 * from the 32-bit copies and one exact D per block, the 32-bit squares when every |D| of the
 * block is within 2^31, else 128 bits. Square waves of half-period 2^14: amplitude 2^16 gives
 * |D| = 2 m A = 2^31 at m = 2^14 (the edge, still the 32-bit squares: +-2^31 square alike),
 * 2^16 + 1 gives 2^31 + 2^15 (must take 128 bits), and a random +-(2^16 + 1) segment mixes
 * blocks. Exact sums against the direct evaluation, and the rows of every square checked. */
static void d_beyond_2p31_from_32_bit_values(void **state)
{
    (void)state;
    const int32_t A = 1 << 16;
    /* and segments of 2 m and 2 m + 1 at m = 2^14: one and two D terms, the walk's last block */
    const uint64_t len[] = {5 * 16384 + 5, 5 * 16384 + 3, 50001, 32768, 32769};
    const int32_t amp[] = {A, A + 1, A + 1, A + 1, A};
    const uint64_t half[] = {16384, 16384, 0, 16384, 8192};
    rec_t r = make_record(len, 5, 0, 5150);
    square_waves(&r, half, amp);
    const uint64_t ms[] = {1, 8192, 16383, 16384, 16385, 20000};
    size_t n_m = sizeof ms / sizeof *ms;
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, n_m, 1);
    assert_reference(&r, out, ms, n_m);
    /* the terms did pass 2^31: the second segment's |D| = 2^31 + 2^15 at m = 2^14 */
    const long double big = 0x1p31L + 0x1p15L;
    const eng_point_t *p = &out[3 * ENG_NSTATS + ENG_OADEV];
    assert_true(p->m == 16384 && p->status == ENG_OK);
    assert_true(eng_u192_value(&p->sum) >= big * big);
    /* oadev, totdev or ohdev alone: no 64-bit stream values and no stream at -m for D */
    const eng_stat_t alone[] = {ENG_OADEV, ENG_TOTDEV, ENG_OHDEV};
    for (size_t k = 0; k < 3; k++) {
        unsigned masks[sizeof ms / sizeof *ms];
        eng_point_t one[sizeof ms / sizeof *ms * ENG_NSTATS];
        char msg[256];
        for (size_t i = 0; i < n_m; i++) {
            masks[i] = ENG_BIT(alone[k]);
        }
        assert_int_equal(eng_compute_grid(&e, n_m, ms, masks, one, msg, sizeof msg), 0);
        for (size_t i = 0; i < n_m; i++) {
            assert_same_rows(&out[i * ENG_NSTATS + alone[k]], &one[i * ENG_NSTATS + alone[k]], 1);
        }
    }
    eng_close(&e);
    assert_every_path(&r, out, ms, n_m); /* generic squares, 2 threads, every square checked */
    free(out);
    free_record(&r);
}

/* ohdev's H beyond its a-priori 2^31 with max|count| below 2^16 (engine.c, small_h32): a block
 * takes the 32-bit squares when H_0 (exact) plus the range of the 32-bit changes keeps every
 * |H| within 2^31, else the 64-bit terms. Square waves of half-period 2^14: amplitude 2^15 gives
 * |H| = 4 m A = 2^31 at m = 2^14 (both signs: the edge, still the 32-bit squares), 2^15 + 1 gives
 * 2^31 + 2^16 (must not take them); half-period 8193 and amplitude 2^16 - 1 (max|count| at the
 * kernel's limit) give 4 m A = 2^31 + 98332 at m = 8193, the first m whose a-priori bound passes
 * 2^31 (m = 8192 is below it); a random +-(2^16 - 1) segment mixes blocks. Exact sums against the
 * direct evaluation, the terms beyond 2^31 shown to be there, and the rows of every path. */
static void h_beyond_2p31_from_32_bit_changes(void **state)
{
    (void)state;
    const uint64_t len[] = {6 * 16384 + 3, 6 * 16384 + 1, 70001, 6 * 8193 + 5};
    const int32_t amp[] = {1 << 15, (1 << 15) + 1, 65535, 65535};
    const uint64_t half[] = {16384, 16384, 0, 8193};
    rec_t r = make_record(len, 4, 0, 2718);
    square_waves(&r, half, amp);
    const uint64_t ms[] = {1, 8192, 8193, 16383, 16384, 16385, 20000};
    size_t n_m = sizeof ms / sizeof *ms;
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, n_m, 1);
    eng_close(&e);
    assert_reference(&r, out, ms, n_m);
    /* the second segment's |H| = 2^31 + 2^16 at m = 2^14 (4 of its terms at least) */
    const long double big = 0x1p31L + 0x1p16L;
    const eng_point_t *p = &out[4 * ENG_NSTATS + ENG_OHDEV];
    assert_true(p->m == 16384 && p->status == ENG_OK);
    assert_true(eng_u192_value(&p->sum) >= 4.0L * big * big);
    assert_every_path(&r, out, ms, n_m);
    free(out);
    free_record(&r);
}

/* mdev's inner sums where their a-priori bound passes 2^31 (engine.c, "mdev's inner sums"): a
 * block of 64-bit S is summed when every S of it is in [-2^62, 2^62), else term by term (and
 * from 2^64 on in long double). Counts on a ramp, c_i = k (i - h), have D = k m^2 and every
 * S = k m^3 (the third difference of the cubic phase): at m = 2^17, k = 2047, 2048, -2048,
 * -2049 and 8192 give S = 2^62 - 2^51 (in), 2^62 (the first value out), -2^62 (in), -2^62 - 2^51
 * (out) and 2^64 (long double), all with max|count| below 2^31. Each segment has 4096 terms, so
 * mdev's variance is S^2 / (2 m^4) x 0.5^2 = k^2 m^2 / 8, exact in a double: asserted equal.
 * Then a quadratic plus a ramp, whose S rise linearly from 0.33 2^62 through 2^62 in the middle
 * of a block (checked here) to 1.33 2^62: the exact sum of S^2 (every |S| < 2^63 there) from
 * the direct evaluation, and every kernel and path giving the same rows. */
static void mdev_inner_sums_at_the_2p62_check(void **state)
{
    (void)state;
    const uint64_t m = (uint64_t)1 << 17;
    const int64_t ks[] = {2047, 2048, -2048, -2049, 8192};
    for (size_t t = 0; t < sizeof ks / sizeof *ks; t++) {
        const uint64_t len[] = {3 * m - 2 + 4096};
        rec_t r = make_record(len, 1, 2, 1);
        const int64_t h = (int64_t)len[0] / 2;
        for (uint64_t i = 0; i < r.total; i++) {
            r.c[i] = (int32_t)(ks[t] * ((int64_t)i - h));
        }
        eng_t e;
        load(&e, &r, 0, 0);
        eng_point_t *out = grid(&e, &m, 1, 1);
        eng_close(&e);
        const eng_point_t *p = &out[ENG_MDEV];
        assert_true(p->status == ENG_OK && p->n_terms == 4096);
        const double want = (double)(ks[t] * ks[t]) * 0x1p31; /* k^2 2^34 / 8 */
        if (p->var != want) {
            fail_msg("k = %lld: mdev variance %.17g, expected %.17g", (long long)ks[t], p->var,
                     want);
        }
        assert_every_path(&r, out, &m, 1);
        free(out);
        free_record(&r);
    }
    const uint64_t len[] = {3 * m - 2 + 4 * 4096};
    rec_t r = make_record(len, 1, 2, 1);
    const int64_t h = (int64_t)len[0] / 2;
    for (uint64_t i = 0; i < r.total; i++) {
        const int64_t u = (int64_t)i - h;
        r.c[i] = (int32_t)(2 * u * u / 32 - 2 * h * h / 64 + 1700 * u);
    }
    /* the direct evaluation: S_j from the second integral of the phase, summed exactly */
    const uint64_t L = r.total;
    s128_t *P = malloc((L + 2) * sizeof *P);
    s128_t x = 0;
    P[0] = 0;
    for (uint64_t i = 0; i <= L; i++) {
        P[i + 1] = P[i] + x;
        x += i < L ? r.c[i] : 0;
    }
    eng_u192_t want = {0, 0};
    unsigned ovf = 0;
    const s128_t edge = (s128_t)1 << 62;
    uint64_t first = 0, n = 0;
    for (uint64_t j = 0; j + 3 * m <= L + 1; j++, n++) {
        s128_t S = (P[j + 3 * m] - P[j + 2 * m]) - 2 * (P[j + 2 * m] - P[j + m]) +
                   (P[j + m] - P[j]);
        assert_true(S > 0 && S < ((s128_t)1 << 63));
        if (S >= edge && first == 0) {
            first = j;
        }
        eng_add_sq(&want, (int64_t)S, &ovf, 1u);
    }
    free(P);
    assert_int_equal(ovf, 0);
    /* S_j is formed at walk position j + m - 1; the first at 2^62 and beyond, mid-block, with
     * blocks of 64-bit S before and a block starting beyond 2^62 after it */
    assert_true(first > 0 && (first + m - 1) % 4096 > 8 && (first + m - 1) % 4096 < 4088);
    assert_true(first + 4096 < n);
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, &m, 1, 1);
    eng_close(&e);
    const eng_point_t *p = &out[ENG_MDEV];
    assert_true(p->status == ENG_OK && p->n_terms == n);
    /* the engine's own formula (engine.c, job_out) from the exact sum: the same double */
    const long double md = (long double)m;
    const long double den = 2.0L * md * md * md * md * (long double)n;
    const double var = (double)(eng_u192_value(&want) / den * (0.5L * 0.5L));
    if (p->var != var) {
        fail_msg("mdev variance %.17g, expected %.17g", p->var, var);
    }
    assert_every_path(&r, out, &m, 1);
    free(out);
    free_record(&r);
    /* A square wave of amplitude 2^31 - 1 and half-period m = 2^20: S_0 = -2 A m, near 0, and
     * the block after it takes S past 2^63 (where 64 bits would wrap) to about 8 x 2^62, with
     * terms of 2^64 and more: only the check stands between the block sum and a wrapped value
     * (then the term-by-term sums, in long double beyond 2^64). */
    const uint64_t mw = (uint64_t)1 << 20;
    const uint64_t lw[] = {3 * mw - 2 + 2 * 4096};
    const int32_t half_amp[] = {INT32_MAX};
    r = make_record(lw, 1, 2, 1);
    square_waves(&r, &mw, half_amp);
    {
        /* the premise: S_0 within 2^62, and S of the next block beyond 2^64 */
        s128_t *Q = malloc((r.total + 2) * sizeof *Q);
        s128_t xq = 0;
        Q[0] = 0;
        for (uint64_t i = 0; i <= r.total; i++) {
            Q[i + 1] = Q[i] + xq;
            xq += i < r.total ? r.c[i] : 0;
        }
        const uint64_t j = 4096;
        const s128_t S0 = (Q[3 * mw] - Q[2 * mw]) - 2 * (Q[2 * mw] - Q[mw]) + Q[mw];
        const s128_t Sj = (Q[j + 3 * mw] - Q[j + 2 * mw]) - 2 * (Q[j + 2 * mw] - Q[j + mw]) +
                          (Q[j + mw] - Q[j]);
        free(Q);
        assert_true(S0 == -2 * (s128_t)INT32_MAX * (s128_t)mw);
        assert_true(Sj > ((s128_t)1 << 64));
    }
    load(&e, &r, 0, 0);
    out = grid(&e, &mw, 1, 1);
    eng_close(&e);
    assert_true(out[ENG_MDEV].status == ENG_OK && out[ENG_MDEV].n_terms == 2 * 4096);
    assert_every_path(&r, out, &mw, 1);
    free(out);
    free_record(&r);
}

/* mdev's variance at m over every segment of r from its exact sum of S^2 (S from the second
 * integral of the phase, every |S| below 2^63 here), by the engine's own formula (engine.c,
 * job_out): the double the engine must give when that sum is exact. */
static double mdev_exact_var(const rec_t *r, uint64_t m, uint64_t *terms, s128_t *max_s)
{
    eng_u192_t sum = {0, 0};
    *max_s = 0;
    unsigned ovf = 0;
    uint64_t n = 0, at = 0;
    for (size_t g = 0; g < r->n_seg; g++) {
        const uint64_t L = r->len[g];
        s128_t *P = malloc((L + 2) * sizeof *P);
        s128_t x = 0;
        P[0] = 0;
        for (uint64_t i = 0; i <= L; i++) {
            P[i + 1] = P[i] + x;
            x += i < L ? r->c[at + i] : 0;
        }
        for (uint64_t j = 0; j + 3 * m <= L + 1; j++, n++) {
            const s128_t S = (P[j + 3 * m] - P[j + 2 * m]) - 2 * (P[j + 2 * m] - P[j + m]) +
                             (P[j + m] - P[j]);
            assert_true(S < ((s128_t)1 << 62) && S > -((s128_t)1 << 62));
            eng_add_sq(&sum, (int64_t)S, &ovf, 1u);
            const s128_t mag = S < 0 ? -S : S;
            *max_s = mag > *max_s ? mag : *max_s;
        }
        free(P);
        at += L;
    }
    assert_int_equal(ovf, 0);
    *terms = n;
    const long double md = (long double)m;
    return (double)(eng_u192_value(&sum) / (2.0L * md * md * md * md * (long double)n) *
                    (0.5L * 0.5L));
}

/* mdev and ohdev from one pass over the 32-bit copies (engine.c, "mdev and ohdev together":
 * s2hd_ifma where the CPU has AVX-512 IFMA, with oadev's D^2, else sq32_h, sq32_d and s2_gen;
 * h2_ifma for ohdev alone),
 * at the bounds of the H they share, with max|count| = 2^16 - 1, the largest the 32-bit changes
 * allow. Square waves of half-period m and amplitude A take every H of a block as far from the
 * block's first as the changes can go (8 A per position, 8 x 4095 x A = 2^31 - 2^18 - 8 A
 * over a block) and to |H| = 4 m A: at m = 8192, 2^31 - 2^15 (the last m whose a-priori bound
 * is below 2^31: H itself from the 32-bit copies); at m = 8193 and 12289 beyond 2^31 (H = the
 * block's first H, exact from the streams' anchors, plus the 32-bit change), and at m = 16385
 * |D| = 2 m A passes 2^31 too (D from the block's first D so). m = 8193 and 12289
 * also start their first H one and 4095 positions into a block whose stream at -m starts before
 * the segment (its anchor is X at the segment's start). A random +-A segment mixes the lanes'
 * signs; the lengths leave tails of every size mod 8. ohdev's and hdev's exact sums against the
 * direct evaluation, mdev's variance equal to the one from its exact sum of S^2, for the
 * statistics together, ohdev, mdev or hdev alone, and the rows of the generic kernels, of 2
 * threads and of every square checked (term by term in 128 bits) byte for byte. */
static void mdev_and_ohdev_in_one_pass(void **state)
{
    (void)state;
    const int32_t A = 65535;
    const uint64_t len[] = {3 * 8192 + 4099, 4 * 8193 + 5, 3 * 12289 + 4101, 40003,
                            3 * 16385 + 4103};
    const int32_t amp[] = {A, A, A, A, A};
    const uint64_t half[] = {8192, 8193, 12289, 0, 16385};
    rec_t r = make_record(len, 5, 0, 8086);
    square_waves(&r, half, amp);
    const uint64_t ms[] = {1, 600, 8192, 8193, 12289, 16385};
    const size_t n_m = sizeof ms / sizeof *ms;
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, ms, n_m, 1);
    assert_reference(&r, out, ms, n_m);
    for (size_t i = 0; i < n_m; i++) {
        uint64_t terms;
        s128_t max_s;
        const double want = mdev_exact_var(&r, ms[i], &terms, &max_s);
        const eng_point_t *p = &out[i * ENG_NSTATS + ENG_MDEV];
        assert_true(p->status == ENG_OK && p->n_terms == terms);
        if (p->var != want) {
            fail_msg("m = %llu: mdev variance %.17g, expected %.17g", (unsigned long long)ms[i],
                     p->var, want);
        }
    }
    /* the terms did reach the bounds: |H| = 4 m A in the square wave of half-period m, at the
     * positions aligned with its half-periods (one in the first and third segments, two in the
     * second) */
    const long double h8192 = 4.0L * 8192 * A, h8193 = 4.0L * 8193 * A, h12289 = 4.0L * 12289 * A;
    assert_true(h8192 < 0x1p31L && h8193 > 0x1p31L);
    assert_true(eng_u192_value(&out[2 * ENG_NSTATS + ENG_OHDEV].sum) >= h8192 * h8192);
    assert_true(eng_u192_value(&out[3 * ENG_NSTATS + ENG_OHDEV].sum) >= 2.0L * h8193 * h8193);
    assert_true(eng_u192_value(&out[4 * ENG_NSTATS + ENG_OHDEV].sum) >= h12289 * h12289);
    const long double d16385 = 2.0L * 16385 * A; /* D at the last segment's aligned positions */
    assert_true(d16385 > 0x1p31L);
    assert_true(eng_u192_value(&out[5 * ENG_NSTATS + ENG_OADEV].sum) >= 2.0L * d16385 * d16385);
    /* alone and in pairs: the same rows (h2_ifma; s2_ifma; the strided H from the anchors) */
    const unsigned masks_k[] = {ENG_BIT(ENG_OHDEV), ENG_BIT(ENG_MDEV),
                                ENG_BIT(ENG_MDEV) | ENG_BIT(ENG_OHDEV), ENG_BIT(ENG_HDEV),
                                ENG_BIT(ENG_HDEV) | ENG_BIT(ENG_ADEV) | ENG_BIT(ENG_TDEV)};
    for (size_t k = 0; k < sizeof masks_k / sizeof *masks_k; k++) {
        unsigned masks[sizeof ms / sizeof *ms];
        eng_point_t one[sizeof ms / sizeof *ms * ENG_NSTATS];
        char msg[256];
        for (size_t i = 0; i < n_m; i++) {
            masks[i] = masks_k[k];
        }
        assert_int_equal(eng_compute_grid(&e, n_m, ms, masks, one, msg, sizeof msg), 0);
        for (size_t i = 0; i < n_m; i++) {
            for (unsigned s = 0; s < ENG_NSTATS; s++) {
                if (masks_k[k] & ENG_BIT(s)) {
                    assert_same_rows(&out[i * ENG_NSTATS + s], &one[i * ENG_NSTATS + s], 1);
                }
            }
        }
    }
    eng_close(&e);
    assert_every_path(&r, out, ms, n_m);
    free(out);
    free_record(&r);
}

/* The same pass where mdev's S passes 2^52 (engine.c, sh_ifma: a block whose S are below 2^52
 * a priori, |S| before it plus 4096 x 4 m max|count|, squares them in two 52-bit parts; the
 * others take five and the check after the fact). A square wave of half-period m and amplitude
 * A = 2^16 - 1 has D a triangle wave between -+2 m A, and S_j, the sum of m of them, peaks at
 * m^2 A at j = m / 2: at m = 270000 about 2^52 x 1.06, with 4 m A below 2^37, so the blocks
 * around the peak take the five parts and the others the two (H beyond 2^31 from the 32-bit
 * changes, D too: every term of this m is formed from one exact term per block). mdev's
 * variance equal to the one from its exact sum of S^2, the other sums exact against the direct
 * evaluation, and every path giving the same rows. */
static void mdev_s_beyond_2p52_in_one_pass(void **state)
{
    (void)state;
    const uint64_t m = 270000;
    const uint64_t len[] = {3 * m + m / 2 + 2 * 4096 + 5};
    const int32_t amp[] = {65535};
    rec_t r = make_record(len, 1, 0, 1);
    square_waves(&r, &m, amp);
    uint64_t terms;
    s128_t max_s;
    const double want = mdev_exact_var(&r, m, &terms, &max_s);
    /* the premise: S beyond 2^52, and blocks far enough below it for the two parts */
    assert_true(max_s > ((s128_t)1 << 52));
    assert_true(4.0L * (long double)m * 65535.0L < 0x1p37L);
    eng_t e;
    load(&e, &r, 0, 0);
    eng_point_t *out = grid(&e, &m, 1, 1);
    eng_close(&e);
    assert_reference(&r, out, &m, 1);
    const eng_point_t *p = &out[ENG_MDEV];
    assert_true(p->status == ENG_OK && p->n_terms == terms);
    if (p->var != want) {
        fail_msg("mdev variance %.17g, expected %.17g", p->var, want);
    }
    assert_every_path(&r, out, &m, 1);
    free(out);
    free_record(&r);
}

/* eng_add_block at the int32 limits (INT32_MIN's magnitude is 2^31: the largest |count| and
 * so the overflow verdicts must be eng_add's) and on the sweep test's record: every row the
 * same as from eng_add, and the spool the same counts. */
static void add_block_is_add(void **state)
{
    (void)state;
    const uint64_t len[] = {20000, 3, 9000};
    const uint64_t ms[] = {1, 2, 3, 1000, 4096, 4097, 8193};
    size_t n_m = sizeof ms / sizeof *ms;
    for (int kind = 0; kind < 2; kind++) {
        rec_t r = make_record(len, 3, kind, 4242);
        eng_t a, b;
        load(&a, &r, 0, 0);
        load_blocks(&b, &r, 0);
        eng_point_t *oa = grid(&a, ms, n_m, 1);
        eng_point_t *ob = grid(&b, ms, n_m, 1);
        assert_same_rows(oa, ob, n_m * ENG_NSTATS);
        int32_t ca[1000], cb[1000];
        char msg[256];
        for (uint64_t at = 0; at < r.total; at += 1000) {
            size_t n = r.total - at < 1000 ? (size_t)(r.total - at) : 1000;
            assert_int_equal(eng_read(&a, at, ca, n, msg, sizeof msg), 0);
            assert_int_equal(eng_read(&b, at, cb, n, msg, sizeof msg), 0);
            assert_memory_equal(ca, cb, n * sizeof *ca);
            assert_memory_equal(ca, r.c + at, n * sizeof *ca);
        }
        size_t na, nb;
        const eng_seg_t *sa = eng_segments(&a, &na), *sb = eng_segments(&b, &nb);
        assert_int_equal(na, nb);
        assert_memory_equal(sa, sb, na * sizeof *sa);
        free(oa);
        free(ob);
        eng_close(&a);
        eng_close(&b);
        free_record(&r);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sweep_matches_the_formulas),
        cmocka_unit_test(threads_read_modes_and_paths_agree),
        cmocka_unit_test(many_batches_and_mixed_masks),
        cmocka_unit_test(int32_limits_stay_exact),
        cmocka_unit_test(constant_and_tiny_records),
        cmocka_unit_test(lane_bounds_at_the_tier_edge),
        cmocka_unit_test(octave_grid_any_thread_count),
        cmocka_unit_test(scan_bound_and_window_moves),
        cmocka_unit_test(add_block_is_add),
        cmocka_unit_test(d_beyond_2p31_from_32_bit_values),
        cmocka_unit_test(h_beyond_2p31_from_32_bit_changes),
        cmocka_unit_test(mdev_inner_sums_at_the_2p62_check),
        cmocka_unit_test(mdev_and_ohdev_in_one_pass),
        cmocka_unit_test(mdev_s_beyond_2p52_in_one_pass),
    };
    return cmocka_run_group_tests_name("host_engine_sweep_" TG8A_VARIANT, tests, NULL, NULL);
}
