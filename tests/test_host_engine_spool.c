/* The engine's spool forms (host/stats/engine.c, "reading the counts"; host/record/spool.c): a
 * record whose counts all fit int16 is spooled in 2 bytes per count, and the first page with a
 * count outside int16 widens what was spooled so far to 4 bytes (spool_widen16). The readers must
 * see the same int32 counts either way. Checked here: spool_widen16 on its own (values read back
 * against the ones written), and records whose first count outside int16 sits at spool position
 * 0, at the write page (4096), the spool buffer (32768 2-byte counts), the widening chunk (16384)
 * and the 2-byte readers' chunk (24576) -1/0/+1, and at the last position, with values -32769,
 * 32768, INT32_MIN and INT32_MAX, beside records that stay at -32768 .. 32767. Every statistic at
 * every m against the same record spooled in 4 bytes from the start (eng_set_wide: the path the
 * sweep suite checks against the formulas), byte for byte, the oadev sums also against a direct
 * exact computation here, and eng_read against the counts written; in memory and read in
 * chunks, from eng_add and eng_add_block, on one and two threads. */
#include "tg8a_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "record/spool.h"
#include "sim/rng.h"
#include "stats/engine.h"

/* ---- spool_widen16 -------------------------------------------------------------------------- */

/* 40000 int16 values (the widening goes back to front in chunks of 16384, the last one part
 * buffered), widened, then 5 int32 values appended: all read back as written. */
static void widen16_keeps_every_value(void **state)
{
    (void)state;
    char msg[256];
    spool_t s;
    assert_int_equal(spool_create(&s, spool_tmpdir(NULL), msg, sizeof msg), 0);
    enum { N = 40000 };
    static int16_t v[N];
    for (int i = 0; i < N; i++) {
        v[i] = (int16_t)(i % 3 == 0 ? -32768 + i : (i % 3 == 1 ? 32767 - i : (i * 7) % 1000 - 500));
    }
    assert_int_equal(spool_write(&s, v, 30000 * sizeof *v, msg, sizeof msg), 0);
    assert_int_equal(spool_flush(&s, msg, sizeof msg), 0);
    assert_int_equal(spool_write(&s, v + 30000, (N - 30000) * sizeof *v, msg, sizeof msg), 0);
    assert_int_equal(spool_widen16(&s, msg, sizeof msg), 0);
    assert_true(s.size == (uint64_t)N * 4u);
    const int32_t tail[5] = {INT32_MIN, -32769, 32768, INT32_MAX, 0};
    assert_int_equal(spool_write(&s, tail, sizeof tail, msg, sizeof msg), 0);
    assert_int_equal(spool_flush(&s, msg, sizeof msg), 0);
    static int32_t back[N + 5];
    assert_int_equal(spool_pread(&s, back, sizeof back, 0, msg, sizeof msg), 0);
    for (int i = 0; i < N; i++) {
        if (back[i] != v[i]) {
            fail_msg("value %d: %d read back, %d written", i, (int)back[i], (int)v[i]);
        }
    }
    assert_memory_equal(back + N, tail, sizeof tail);
    spool_close(&s);
}

/* An empty spool widens to an empty one. */
static void widen16_empty(void **state)
{
    (void)state;
    char msg[256];
    spool_t s;
    assert_int_equal(spool_create(&s, spool_tmpdir(NULL), msg, sizeof msg), 0);
    assert_int_equal(spool_widen16(&s, msg, sizeof msg), 0);
    assert_true(s.size == 0);
    spool_close(&s);
}

/* ---- records ----------------------------------------------------------------------------- */

static rng_t rng;

static uint64_t rnd(void)
{
    return rng_next(&rng);
}

/* Segments: a gap after the first, an invalid sample after the second. Their edges (20000,
 * 20001) lie apart from the chunk edges the cases probe. */
#define N_SEG 3
static const uint64_t seg_len[N_SEG] = {20000, 1, 29300};
#define TOTAL (20000u + 1u + 29300u)

/* Counts in int16: a random walk with white noise, clipped to -32768 .. 32767 (the clipping
 * puts both limits in). */
static void make_counts(int32_t *c, uint64_t seed)
{
    rng_seed(&rng, seed);
    int64_t walk = 0;
    for (uint64_t i = 0; i < TOTAL; i++) {
        walk += (int64_t)(rnd() % 201) - 100;
        if (walk > 40000 || walk < -40000) {
            walk /= 2;
        }
        int64_t v = walk + (int64_t)(rnd() % 8001) - 4000;
        c[i] = (int32_t)(v > 32767 ? 32767 : (v < -32768 ? -32768 : v));
    }
}

/* An engine over c (4 bytes per count from the start if wide), by eng_add or eng_add_block in
 * blocks of awkward sizes, the counts in memory (map_max = UINT64_MAX) or read in chunks (0). */
static void load(eng_t *e, const int32_t *c, int wide, int blocks, uint64_t map_max)
{
    static const size_t sizes[] = {1, 4095, 4096, 4097, 3, 10000, 2, 8191};
    char msg[256];
    assert_int_equal(eng_open(e, spool_tmpdir(NULL), 0.25, 0.01, msg, sizeof msg), 0);
    eng_set_read_mode(e, map_max, 0);
    if (wide) {
        eng_set_wide(e);
    }
    uint64_t at = 0;
    size_t k = 0;
    for (size_t g = 0; g < N_SEG; g++) {
        if (g == 1) {
            eng_gap(e);
        } else if (g == 2) {
            eng_invalid(e);
        }
        uint64_t left = seg_len[g];
        while (left > 0) {
            size_t n = blocks ? sizes[k++ % (sizeof sizes / sizeof *sizes)] : 1;
            n = n < left ? n : (size_t)left;
            if (blocks) {
                assert_int_equal(eng_add_block(e, c + at, n, msg, sizeof msg), 0);
            } else {
                assert_int_equal(eng_add(e, c[at], msg, sizeof msg), 0);
            }
            at += n;
            left -= n;
        }
    }
    eng_set_wide(e); /* after the first count: no effect */
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

static const uint64_t ms[] = {1, 2, 5, 64, 4096, 4097, 9000};
#define N_M (sizeof ms / sizeof *ms)

static eng_point_t *grid(eng_t *e, unsigned threads)
{
    char msg[256];
    unsigned masks[N_M];
    for (size_t i = 0; i < N_M; i++) {
        masks[i] = ENG_ALL;
    }
    eng_point_t *out = calloc(N_M * ENG_NSTATS, sizeof *out);
    eng_set_threads(e, threads);
    assert_int_equal(eng_compute_grid(e, N_M, ms, masks, out, msg, sizeof msg), 0);
    return out;
}

/* The fields that reach the output, byte for byte. */
static void assert_same_rows(const eng_point_t *a, const eng_point_t *b, const char *what)
{
    for (size_t i = 0; i < N_M * ENG_NSTATS; i++) {
        if (a[i].status != b[i].status || a[i].n_terms != b[i].n_terms ||
            memcmp(&a[i].var, &b[i].var, sizeof a[i].var) != 0 ||
            memcmp(&a[i].dev, &b[i].dev, sizeof a[i].dev) != 0 || a[i].sum.lo != b[i].sum.lo ||
            a[i].sum.hi != b[i].sum.hi || a[i].m != b[i].m) {
            fail_msg("%s: %s m=%llu differs: %.17g %.17g, terms %llu %llu, status %d %d", what,
                     eng_stat_name(a[i].stat), (unsigned long long)a[i].m, a[i].dev, b[i].dev,
                     (unsigned long long)a[i].n_terms, (unsigned long long)b[i].n_terms,
                     (int)a[i].status, (int)b[i].status);
        }
    }
}

/* oadev's exact sum of squared D over the segments, directly from the phase in int128. */
static void assert_oadev_direct(const int32_t *c, const eng_point_t *out)
{
    for (size_t i = 0; i < N_M; i++) {
        uint64_t m = ms[i];
        eng_u192_t sum = {0, 0};
        unsigned ovf = 0;
        uint64_t at = 0, terms = 0;
        for (size_t g = 0; g < N_SEG; g++) {
            uint64_t L = seg_len[g];
            s128_t *x = malloc((L + 1) * sizeof *x);
            x[0] = 0;
            for (uint64_t j = 0; j < L; j++) {
                x[j + 1] = x[j] + c[at + j];
            }
            for (uint64_t j = 0; j + 2 * m <= L; j++) {
                /* |D| <= 2 m 2^31 < 2^63 for these m */
                eng_add_sq(&sum, (int64_t)(x[j + 2 * m] - 2 * x[j + m] + x[j]), &ovf, 1u);
                terms++;
            }
            free(x);
            at += L;
        }
        const eng_point_t *p = &out[i * ENG_NSTATS + ENG_OADEV];
        assert_int_equal(ovf, 0);
        assert_true(p->n_terms == terms);
        if (p->sum.lo != sum.lo || p->sum.hi != sum.hi) {
            fail_msg("oadev m=%llu: the exact sum differs from the direct one",
                     (unsigned long long)m);
        }
    }
}

/* eng_read gives back every count written, across the readers' chunk edges. */
static void assert_counts(eng_t *e, const int32_t *c)
{
    static int32_t buf[30000];
    char msg[256];
    for (uint64_t at = 0; at < TOTAL; at += 30000 - 7) {
        size_t n = TOTAL - at < 30000 ? (size_t)(TOTAL - at) : 30000;
        assert_int_equal(eng_read(e, at, buf, n, msg, sizeof msg), 0);
        assert_memory_equal(buf, c + at, n * sizeof *buf);
    }
}

/* One record: the 4-byte engine's rows, then the natural engine (2 bytes unless a count is
 * outside int16) by every load path and read mode gives them byte for byte. */
static void check_record(const int32_t *c, unsigned bytes, const char *what)
{
    eng_t w;
    load(&w, c, 1, 0, 0);
    assert_int_equal(eng_count_bytes(&w), 4);
    eng_point_t *ref = grid(&w, 1);
    assert_oadev_direct(c, ref);
    eng_close(&w);
    for (int blocks = 0; blocks < 2; blocks++) {
        for (int mem = 0; mem < 2; mem++) {
            eng_t e;
            load(&e, c, 0, blocks, mem ? UINT64_MAX : 0);
            if (eng_count_bytes(&e) != bytes) {
                fail_msg("%s: %u bytes per count, expected %u", what, eng_count_bytes(&e), bytes);
            }
            eng_point_t *o = grid(&e, (unsigned)(1 + blocks));
            assert_same_rows(ref, o, what);
            free(o);
            assert_counts(&e, c);
            eng_close(&e);
        }
    }
    free(ref);
}

/* The first count outside int16 at each position (others follow at random places after it). */
static void widening_at_every_edge(void **state)
{
    (void)state;
    static const uint64_t at[] = {0,     1,     4095,  4096,  4097,  16383, 16384,
                                  16385, 24575, 24576, 24577, 32767, 32768, 32769,
                                  40959, 40960, TOTAL - 1};
    static const int32_t big[] = {-32769, 32768, INT32_MIN, INT32_MAX};
    static int32_t c[TOTAL];
    for (size_t k = 0; k < sizeof at / sizeof *at; k++) {
        make_counts(c, 1000 + k);
        c[at[k]] = big[k % 4];
        for (uint64_t i = at[k] + 1; i < TOTAL; i++) {
            if (rnd() % 5000 == 0) {
                c[i] = big[rnd() % 4];
            }
        }
        char what[64];
        snprintf(what, sizeof what, "first wide count %d at %llu", (int)c[at[k]],
                 (unsigned long long)at[k]);
        check_record(c, 4, what);
    }
}

/* -32768 and 32767 fit: the record stays at 2 bytes per count, however many there are. */
static void int16_limits_stay_narrow(void **state)
{
    (void)state;
    static int32_t c[TOTAL];
    make_counts(c, 7);
    check_record(c, 2, "int16 record");
    for (uint64_t i = 0; i < TOTAL; i++) {
        c[i] = (rnd() & 1) ? -32768 : 32767;
    }
    check_record(c, 2, "int16 limits");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(widen16_keeps_every_value),
        cmocka_unit_test(widen16_empty),
        cmocka_unit_test(int16_limits_stay_narrow),
        cmocka_unit_test(widening_at_every_edge),
    };
    return cmocka_run_group_tests_name("host_engine_spool_" TG8A_VARIANT, tests, NULL, NULL);
}
