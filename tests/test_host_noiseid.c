/* host/stats/noiseid.c: the streaming sums against a direct computation on arrays (detrended by the
 * normal equations, differenced, lag-1 autocorrelation), for rate and angle records with
 * segments and several odd bases; the identification of synthetic power-law noises; the B1 and
 * R(n) rules at their boundaries. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim.h"
#include "stats/engine.h"
#include "stats/noiseid.h"
#include "record/spool.h"

/* ---- a deterministic noise source: xorshift64*, Irwin-Hall normal deviates ---- */

static uint64_t rng_state = 88172645463325252ull;

static double uniform(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) * 0x1p-53;
}

static double normal(void)
{
    double s = 0.0;
    for (int i = 0; i < 12; i++) {
        s += uniform();
    }
    return s - 6.0;
}

/* An engine holding the segments (counts) given; L[i] samples each. */
static void make_engine(eng_t *e, int32_t *const *seg, const size_t *L, size_t n)
{
    char msg[256];
    assert_int_equal(eng_open(e, spool_tmpdir(NULL), 0.5, 1.0, msg, sizeof msg), 0);
    for (size_t g = 0; g < n; g++) {
        if (g) {
            eng_gap(e);
        }
        for (size_t i = 0; i < L[g]; i++) {
            assert_int_equal(eng_add(e, seg[g][i], msg, sizeof msg), 0);
        }
    }
    assert_int_equal(eng_finish(e, msg, sizeof msg), 0);
}

/* ---- the direct computation ---- */

/* least squares polynomial of degree deg (1 or 2) in raw t = 0..n-1, by the normal equations
 * (Cramer's rule), subtracted in place */
static void detrend(long double *z, size_t n, int deg)
{
    long double S[5] = {0}, T[3] = {0};
    for (size_t j = 0; j < n; j++) {
        long double t = (long double)j, tp = 1.0L;
        for (int k = 0; k < 5; k++) {
            S[k] += tp;
            if (k < 3) {
                T[k] += tp * z[j];
            }
            tp *= t;
        }
    }
    long double c[3] = {0};
    if (deg == 1) {
        long double det = S[0] * S[2] - S[1] * S[1];
        c[1] = (S[0] * T[1] - S[1] * T[0]) / det;
        c[0] = (T[0] - c[1] * S[1]) / S[0];
    } else {
        long double A[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
#define DET3(M)                                                                                \
    ((M)[0][0] * ((M)[1][1] * (M)[2][2] - (M)[1][2] * (M)[2][1]) -                             \
     (M)[0][1] * ((M)[1][0] * (M)[2][2] - (M)[1][2] * (M)[2][0]) +                             \
     (M)[0][2] * ((M)[1][0] * (M)[2][1] - (M)[1][1] * (M)[2][0]))
        long double det = DET3(A);
        for (int k = 0; k < 3; k++) {
            long double B[3][3];
            memcpy(B, A, sizeof B);
            for (int r = 0; r < 3; r++) {
                B[r][k] = T[r];
            }
            c[k] = DET3(B) / det;
        }
    }
    for (size_t j = 0; j < n; j++) {
        long double t = (long double)j;
        z[j] -= c[0] + c[1] * t + c[2] * t * t;
    }
}

typedef struct {
    double r1[4];
    double b1, avar;
    uint64_t n_points;
} direct_t;

static void direct(int32_t *const *seg, const size_t *L, size_t n_seg, uint64_t m, int phase,
                   double scale, direct_t *out)
{
    /* all differenced, detrended series, concatenated per order with segment marks */
    size_t cap = 0;
    for (size_t g = 0; g < n_seg; g++) {
        cap += L[g] / m + 1;
    }
    long double *w[4];
    int *start[4];
    size_t nw[4] = {0};
    for (int d = 0; d < 4; d++) {
        w[d] = calloc(cap + 1, sizeof **w);
        start[d] = calloc(cap + 1, sizeof **start);
    }
    long double sy = 0, syy = 0, sdd = 0, yref = 0;
    uint64_t ny = 0, npair = 0, npts = 0;
    int have_ref = 0;
    for (size_t g = 0; g < n_seg; g++) {
        size_t nb = L[g] / m, np = phase ? nb + 1 : nb;
        if (nb == 0) {
            continue;
        }
        long double *z = calloc(np + 1, sizeof *z), *y = calloc(nb + 1, sizeof *y);
        long double x = 0;
        if (phase) {
            z[0] = 0;
        }
        for (size_t b = 0; b < nb; b++) {
            long double s = 0;
            for (size_t i = 0; i < m; i++) {
                s += seg[g][b * m + i];
            }
            y[b] = s;
            x += s;
            z[phase ? b + 1 : b] = phase ? x : s;
        }
        for (size_t b = 0; b < nb; b++) {
            if (!have_ref) {
                yref = y[b];
                have_ref = 1;
            }
            ny++;
            sy += y[b] - yref;
            syy += (y[b] - yref) * (y[b] - yref);
            if (b > 0) {
                npair++;
                sdd += (y[b] - y[b - 1]) * (y[b] - y[b - 1]);
            }
        }
        npts += np;
        if (np >= (phase ? 3u : 2u)) {
            detrend(z, np, phase ? 2 : 1);
        } else if (np == 1) {
            z[0] = 0;
        }
        size_t len = np;
        for (int d = 0; d < 4 && len > 0; d++) {
            for (size_t i = 0; i < len; i++) {
                start[d][nw[d]] = i == 0;
                w[d][nw[d]++] = z[i];
            }
            for (size_t i = 0; i + 1 < len; i++) {
                z[i] = z[i + 1] - z[i];
            }
            len--;
        }
        free(z);
        free(y);
    }
    out->n_points = npts;
    for (int d = 0; d < 4; d++) {
        long double mu = 0, num = 0, den = 0;
        for (size_t i = 0; i < nw[d]; i++) {
            mu += w[d][i];
        }
        mu /= (long double)nw[d];
        for (size_t i = 0; i < nw[d]; i++) {
            den += (w[d][i] - mu) * (w[d][i] - mu);
            if (!start[d][i]) {
                num += (w[d][i - 1] - mu) * (w[d][i] - mu);
            }
        }
        out->r1[d] = nw[d] >= 3 ? (double)(num / den) : (double)NAN;
        free(w[d]);
        free(start[d]);
    }
    long double s2 = (syy - sy * sy / (long double)ny) / (long double)(ny - 1);
    long double av = sdd / (2.0L * (long double)npair);
    out->b1 = (double)(s2 / av);
    out->avar = (double)(av * (long double)(scale * scale) / ((long double)m * (long double)m));
}

static void streaming_matches_direct(void **state)
{
    (void)state;
    /* three segments: a random walk plus a drift (counts), white noise, a short one */
    const size_t L[3] = {5000, 3001, 40};
    int32_t *seg[3];
    double rw = 0;
    for (size_t g = 0; g < 3; g++) {
        seg[g] = malloc(L[g] * sizeof **seg);
        for (size_t i = 0; i < L[g]; i++) {
            rw += normal();
            double v = g == 0 ? 1000.0 + 30.0 * rw + 0.01 * (double)i : 50.0 * normal() - 7.0;
            seg[g][i] = (int32_t)lround(v);
        }
    }
    eng_t e;
    make_engine(&e, seg, L, 3);
    /* 300 and 1000: fewer than 30 points (26, 8), where B1's sums are kept */
    const uint64_t ms[] = {1, 2, 3, 4, 6, 8, 12, 5, 64, 7, 100, 300, 1000};
    const size_t n_m = sizeof ms / sizeof ms[0];
    unsigned n_b1 = 0;
    for (int phase = 0; phase <= 1; phase++) {
        nid_series_t out[sizeof ms / sizeof ms[0]];
        char msg[256];
        assert_int_equal(nid_run(&e, phase, 3, ms, n_m, out, msg, sizeof msg), 0);
        for (size_t i = 0; i < n_m; i++) {
            direct_t ref;
            direct(seg, L, 3, ms[i], phase, 0.5, &ref);
            assert_true(out[i].m == ms[i]);
            assert_true(out[i].n_points == ref.n_points);
            for (int d = 0; d < 4; d++) {
                /* different detrending algebra (orthogonal basis vs normal equations), long
                 * double on both sides, valgrind's 64-bit emulation of it: 1e-9 absolute on a
                 * correlation coefficient */
                if (isnan(ref.r1[d]) && isnan(out[i].r1[d])) {
                    continue; /* fewer than 3 values of that order: both undefined */
                }
                if (!(fabs(out[i].r1[d] - ref.r1[d]) <= 1e-9)) {
                    print_error("phase %d m %llu d %d: r1 %.17g, direct %.17g\n", phase,
                                (unsigned long long)ms[i], d, out[i].r1[d], ref.r1[d]);
                    fail();
                }
            }
            if (ref.n_points < NID_MIN_POINTS) {
                /* double sums of differences from the first block on both sides */
                assert_close(out[i].b1, ref.b1, 0.0, 1e-10);
                assert_close(out[i].avar, ref.avar, 0.0, 1e-10);
                n_b1++;
            } else {
                assert_true(isnan(out[i].b1) && isnan(out[i].avar));
            }
        }
    }
    assert_int_equal(n_b1, 4u);
    eng_close(&e);
    for (size_t g = 0; g < 3; g++) {
        free(seg[g]);
    }
}

/* Rate records are summed level by level, a chunk of 65536 counts at a time (noiseid.c, "rate
 * records, level by level"): blocks of an odd base that straddle a chunk's end, and levels
 * whose pairs do (m = 2^16 and beyond: one point per chunk), against the direct computation,
 * in two segments longer than a chunk; and the same sums from one thread and from two. */
static void chunk_edges_match_direct(void **state)
{
    (void)state;
    const size_t L[2] = {70001, 140003};
    int32_t *seg[2];
    double rw = 0;
    for (size_t g = 0; g < 2; g++) {
        seg[g] = malloc(L[g] * sizeof **seg);
        for (size_t i = 0; i < L[g]; i++) {
            rw += normal();
            seg[g][i] = (int32_t)lround(200.0 * normal() + 3.0 * rw);
        }
    }
    eng_t e;
    make_engine(&e, seg, L, 2);
    /* 69999: an odd base longer than a chunk (its blocks span two or three) */
    const uint64_t ms[] = {1, 3, 6, 5, 5120, 12288, 32768, 65536, 69999};
    const size_t n_m = sizeof ms / sizeof ms[0];
    nid_series_t out[sizeof ms / sizeof ms[0]];
    char msg[256];
    assert_int_equal(nid_run(&e, 0, 3, ms, n_m, out, msg, sizeof msg), 0);
    for (size_t i = 0; i < n_m; i++) {
        direct_t ref;
        direct(seg, L, 2, ms[i], 0, 0.5, &ref);
        assert_true(out[i].n_points == ref.n_points);
        for (int d = 0; d < 4; d++) {
            if (isnan(ref.r1[d]) && isnan(out[i].r1[d])) {
                continue;
            }
            /* the tolerance of streaming_matches_direct (same algebra difference) */
            if (!(fabs(out[i].r1[d] - ref.r1[d]) <= 1e-9)) {
                print_error("m %llu d %d: r1 %.17g, direct %.17g\n", (unsigned long long)ms[i], d,
                            out[i].r1[d], ref.r1[d]);
                fail();
            }
        }
        if (ref.n_points < NID_MIN_POINTS) {
            assert_close(out[i].b1, ref.b1, 0.0, 1e-10);
        }
    }
    /* the levels are split over two threads when the engine has two: the sums, bit for bit,
     * do not depend on it (rate and angle) */
    for (int phase = 0; phase <= 1; phase++) {
        nid_series_t one[sizeof ms / sizeof ms[0]], two[sizeof ms / sizeof ms[0]];
        memset(one, 0, sizeof one);
        memset(two, 0, sizeof two);
        eng_set_threads(&e, 1);
        assert_int_equal(nid_run(&e, phase, 3, ms, n_m, one, msg, sizeof msg), 0);
        eng_set_threads(&e, 2);
        assert_int_equal(nid_run(&e, phase, 3, ms, n_m, two, msg, sizeof msg), 0);
        assert_memory_equal(one, two, sizeof one);
    }
    eng_close(&e);
    for (size_t g = 0; g < 2; g++) {
        free(seg[g]);
    }
}

/* White rate noise (alpha 0), its running sum (random walk rate, alpha -2) and its difference
 * (white phase noise in a rate record, alpha 2) are identified at every m with hundreds of
 * points, from rate and from angle records. */
static void synthetic_noises(void **state)
{
    (void)state;
    const size_t n = 16384;
    int32_t *white = malloc(n * sizeof *white), *walk = malloc(n * sizeof *walk);
    int32_t *diff = malloc(n * sizeof *diff);
    double acc = 0, prev = 0;
    for (size_t i = 0; i < n; i++) {
        double v = normal();
        acc += v;
        white[i] = (int32_t)lround(1000.0 * v);
        walk[i] = (int32_t)lround(100.0 * acc);
        diff[i] = (int32_t)lround(1000.0 * (v - prev));
        prev = v;
    }
    struct {
        int32_t *data;
        int alpha;
    } cases[3] = {{white, 0}, {walk, -2}, {diff, 2}};
    const uint64_t ms[] = {1, 2, 4, 8, 16, 32};
    for (int c = 0; c < 3; c++) {
        eng_t e;
        int32_t *segs[1] = {cases[c].data};
        make_engine(&e, segs, &n, 1);
        for (int phase = 0; phase <= 1; phase++) {
            nid_series_t out[6];
            char msg[256];
            assert_int_equal(nid_run(&e, phase, 2, ms, 6, out, msg, sizeof msg), 0);
            for (int i = 0; i < 6; i++) {
                nid_method_t how;
                int a = nid_alpha(&out[i], ENG_OADEV, 1000, n, phase, &how);
                /* white PM in a rate record is white only at m = 1: averaging turns it into
                 * a differenced (still PM, alpha 2) series; the identification has >= 512
                 * points at every m here, so a miss is a bug, not chance (p < 1e-6) */
                if (a != cases[c].alpha || how != NID_LAG1) {
                    print_error("case %d phase %d m %llu: alpha %d (method %d), expected %d\n",
                                c, phase, (unsigned long long)ms[i], a, how, cases[c].alpha);
                    fail();
                }
            }
        }
        eng_close(&e);
    }
    free(white);
    free(walk);
    free(diff);
}

/* ---- the noise types of the simulator, against the direct computation ---- */

/* A rate record of n counts (1e-5 deg/s per count, tau0 = 1 s) from host/sim with one noise
 * switched on: 0 white FM (ARW), 1 flicker FM (bias instability, 16 Gauss-Markov terms over
 * 0.1 .. 2000 s), 2 random walk FM (RRW); 3 and 4 are the first differences of 0 and 1 (white
 * and flicker PM: the rate of a white or flicker phase); 5 is 0 scaled to counts of 2^25 on an
 * offset of 2^29 (block sums beyond noiseid.c's 32-bit path at every m: its 16-bit limbs);
 * 6 is 0 on a ramp from -2^30 to 2^30 (block sums more than 2^39 from the first from m = 256:
 * its 128-bit sums). */
static void sim_record(int kind, size_t n, int32_t *out)
{
    sim_params_t p;
    sim_params_default(&p);
    p.rate_hz = 1.0;
    p.bias = p.arw = p.bias_instability = p.rrw = p.ramp = p.temp_coef = 0.0;
    const int base = kind >= 3 && kind <= 4 ? kind - 3 : kind >= 5 ? 0 : kind;
    if (base == 0) {
        p.arw = 1.0;
    } else if (base == 1) {
        p.bias_instability = 100.0;
        p.bi_tau_min = 0.1;
        p.bi_tau_max = 2000.0;
        p.bi_terms = 16.0;
    } else {
        p.rrw = 100.0;
    }
    sim_t sim;
    char err[256];
    assert_int_equal(sim_init(&sim, &p, 20261217u + (uint64_t)kind, err, sizeof err), 0);
    double prev = 0.0;
    for (size_t i = 0; i < n; i++) {
        sim_out_t o;
        sim_step(&sim, &o);
        double c = o.rate[2] / 1e-5;
        double ramp = 2147483648.0 * ((double)i / (double)n - 0.5);
        double v = kind == 3 || kind == 4 ? c - prev
                   : kind == 5            ? 536870912.0 + 16384.0 * c
                   : kind == 6            ? ramp + c
                                          : c;
        prev = c;
        out[i] = (int32_t)lround(v);
    }
}

/* MVAR at m of a one-segment rate record, directly from its definition (NIST SP 1065):
 * scale^2 sum_j (sum_{i=j}^{j+m-1} (X_{i+2m} - 2 X_{i+m} + X_i))^2 / (2 m^4 (N - 3m + 1)),
 * X the running sum of the counts (N + 1 phase points), in the units of direct()'s avar. */
static double direct_mvar(const int32_t *y, size_t n, size_t m, double scale)
{
    long double *x = calloc(n + 1, sizeof *x);
    for (size_t i = 0; i < n; i++) {
        x[i + 1] = x[i] + y[i];
    }
    const size_t terms = n + 1 - 3 * m + 1;
    long double ss = 0.0L, sj = 0.0L; /* the inner sum, slid along j (integers: exact) */
    for (size_t i = 0; i < m; i++) {
        sj += x[i + 2 * m] - 2.0L * x[i + m] + x[i];
    }
    for (size_t j = 0; j < terms; j++) {
        ss += sj * sj;
        if (j + 1 < terms) {
            size_t i = j + m;
            sj += (x[i + 2 * m] - 2.0L * x[i + m] + x[i]) - (x[j + 2 * m] - 2.0L * x[j + m] + x[j]);
        }
    }
    free(x);
    long double md = (long double)m;
    return (double)((long double)(scale * scale) * ss / (2.0L * md * md * md * md * terms));
}

/* Each noise type at octave and odd m, from hundreds of points down to the B1 boundary (20000
 * samples: 30 points at m = 666, 29 at 667): r1 of every order, n_points, B1 and its Allan
 * variance against direct(); the alpha of four statistics from nid_run's series and from the
 * direct one through the same rules (with MVAR, computed directly, where R(n) decides) equal;
 * and, where the type is unambiguous, the alpha the simulator put in. */
static void sim_noises_match_direct(void **state)
{
    (void)state;
    const size_t n = 20000;
    int32_t *y = malloc(n * sizeof *y);
    const uint64_t ms[] = {1, 2, 3, 4, 8, 16, 32, 64, 96, 256, 666, 667, 1024, 2500};
    const size_t n_m = sizeof ms / sizeof ms[0];
    const eng_stat_t stats[4] = {ENG_OADEV, ENG_ADEV, ENG_HDEV, ENG_OHDEV};
    /* the simulator's alpha of each kind, asserted for oadev at m <= 64 (>= 312 points): the
     * seeded stream is the same bits everywhere (sim.h), so these are not chance; flicker FM
     * (p -0.68 .. -1.42 there) only up to m = 16, as its Gauss-Markov sum over 0.1 .. 2000 s
     * turns toward random walk beyond (p -1.47 at m = 32); flicker PM, the difference of it,
     * reads p 1.3 .. 1.6 (between the PM types): agreement only (99), as for the ramp */
    const int truth[7] = {0, -1, -2, 2, 99, 0, 99};
    unsigned n_rn = 0, n_b1 = 0;
    for (int kind = 0; kind < 7; kind++) {
        sim_record(kind, n, y);
        eng_t e;
        int32_t *segs[1] = {y};
        make_engine(&e, segs, &n, 1);
        /* difference orders up to 2 (the Allan family alone) and up to 3 (Hadamard) */
        for (int dmax = 2; dmax <= 3; dmax++) {
            nid_series_t out[sizeof ms / sizeof ms[0]];
            char msg[256];
            assert_int_equal(nid_run(&e, 0, dmax, ms, n_m, out, msg, sizeof msg), 0);
            for (size_t i = 0; i < n_m; i++) {
                direct_t ref;
                direct(segs, &n, 1, ms[i], 0, 0.5, &ref);
                assert_true(out[i].n_points == ref.n_points);
                for (int d = 0; d < 4; d++) {
                    if (d > dmax) {
                        assert_true(isnan(out[i].r1[d]));
                        ref.r1[d] = NAN;
                        continue;
                    }
                    if (isnan(ref.r1[d]) && isnan(out[i].r1[d])) {
                        continue;
                    }
                    /* exact sums and one long double division against a long double two-pass
                     * computation (valgrind: 53-bit): 1e-9 absolute on a correlation coefficient,
                     * as in streaming_matches_direct */
                    if (!(fabs(out[i].r1[d] - ref.r1[d]) <= 1e-9)) {
                        print_error("kind %d m %llu d %d: r1 %.17g, direct %.17g\n", kind,
                                    (unsigned long long)ms[i], d, out[i].r1[d], ref.r1[d]);
                        fail();
                    }
                }
                nid_series_t dir = {ms[i], ref.n_points,
                                    {ref.r1[0], ref.r1[1], ref.r1[2], ref.r1[3]}, NAN, NAN, NAN};
                if (ref.n_points < NID_MIN_POINTS) {
                    /* exact sums on one side, long double on the other: 1e-10 relative */
                    assert_close(out[i].b1, ref.b1, 0.0, 1e-10);
                    assert_close(out[i].avar, ref.avar, 0.0, 1e-10);
                    dir.b1 = ref.b1;
                    dir.avar = ref.avar;
                    n_b1++;
                } else {
                    assert_true(isnan(out[i].b1) && isnan(out[i].avar));
                }
                for (int s = 0; s < (dmax == 3 ? 4 : 2); s++) {
                    uint64_t terms = eng_terms(&e, stats[s], ms[i]);
                    if (terms == 0) {
                        continue;
                    }
                    if (isnan(dir.mvar) && nid_needs_mvar(&dir, stats[s], terms, n)) {
                        dir.mvar = out[i].mvar = direct_mvar(y, n, (size_t)ms[i], 0.5);
                        n_rn++;
                    }
                    nid_method_t how_out, how_dir;
                    int a_out = nid_alpha(&out[i], stats[s], terms, n, 0, &how_out);
                    int a_dir = nid_alpha(&dir, stats[s], terms, n, 0, &how_dir);
                    if (a_out != a_dir || how_out != how_dir) {
                        print_error("kind %d m %llu stat %d: alpha %d (method %d), direct %d "
                                    "(%d)\n", kind, (unsigned long long)ms[i], (int)stats[s],
                                    a_out, (int)how_out, a_dir, (int)how_dir);
                        fail();
                    }
                    const uint64_t m_truth = kind == 1 ? 16u : 64u;
                    if (stats[s] == ENG_OADEV && truth[kind] != 99 && ms[i] <= m_truth &&
                        (a_out != truth[kind] || how_out != NID_LAG1)) {
                        print_error("kind %d m %llu: oadev alpha %d (method %d), simulated %d\n",
                                    kind, (unsigned long long)ms[i], a_out, (int)how_out,
                                    truth[kind]);
                        fail();
                    }
                }
            }
        }
        eng_close(&e);
    }
    /* the B1 rows: m = 667, 1024, 2500 of every kind and both dmax; R(n) where B1 said PM */
    assert_int_equal(n_b1, 42u);
    assert_true(n_rn > 0);
    free(y);
}

static void b1_and_rn_rules(void **state)
{
    (void)state;
    /* B1(N, mu) of Howe et al.: 1 for white FM, N/2 for random walk FM, N(N+1)/6 for mu = 2 */
    assert_close(nid_b1_theory(10, -1), 1.0, 0.0, 0.0);
    assert_close(nid_b1_theory(10, 1), 5.0, 0.0, 0.0);
    assert_close(nid_b1_theory(10, 2), 110.0 / 6.0, 0.0, 1e-15);
    assert_close(nid_b1_theory(10, 0), 10.0 * log(10.0) / (18.0 * log(2.0)), 0.0, 1e-15);
    assert_close(nid_b1_theory(10, -2), 99.0 / (1.5 * 10.0 * 9.0), 0.0, 1e-15);
    /* decisions at the geometric-mean boundaries (arithmetic between mu 2 and 1) */
    const double N = 18;
    double b10 = sqrt(nid_b1_theory(N, 1) * nid_b1_theory(N, 0));
    double b0m1 = sqrt(nid_b1_theory(N, 0));
    double bm1m2 = sqrt(nid_b1_theory(N, -2));
    double b21 = 0.5 * (nid_b1_theory(N, 2) + nid_b1_theory(N, 1));
    assert_int_equal(nid_b1_mu(b21 * 1.001, N), 2);
    assert_int_equal(nid_b1_mu(b21 * 0.999, N), 1);
    assert_int_equal(nid_b1_mu(b10 * 1.001, N), 1);
    assert_int_equal(nid_b1_mu(b10 * 0.999, N), 0);
    assert_int_equal(nid_b1_mu(b0m1 * 1.001, N), 0);
    assert_int_equal(nid_b1_mu(b0m1 * 0.999, N), -1);
    assert_int_equal(nid_b1_mu(bm1m2 * 1.001, N), -1);
    assert_int_equal(nid_b1_mu(bm1m2 * 0.999, N), -2);
    /* the OCXO's m = 1024 row (4.4848 over 18 adev terms): random walk FM, as Stable32 says */
    assert_int_equal(nid_b1_mu(4.4848, 18), 1);
    /* R(n) at m = 128: 1/128 (white PM), 3.37 / (1.04 + 3 ln(128 pi)) (flicker PM), 1/2 (white
     * FM); PHASE.DAT's R = 0.304 there is white FM, as Stable32 says */
    double fpm = 3.37 / (1.04 + 3.0 * log(M_PI * 128.0));
    assert_int_equal(nid_rn_alpha(0.304, 128), 0);
    assert_int_equal(nid_rn_alpha(sqrt(fpm * 0.5) * 0.999, 128), 1);
    assert_int_equal(nid_rn_alpha(sqrt(fpm / 128.0) * 1.001, 128), 1);
    assert_int_equal(nid_rn_alpha(sqrt(fpm / 128.0) * 0.999, 128), 2);
    /* the lag-1 rule: r1 = 0 is white (alpha 0), -1/2 white PM (2); d = 1 with r1 = 0 is random
     * walk FM (-2); phase data add 2 */
    double r_white[4] = {0.0, -0.5, -0.667, -0.75};
    assert_int_equal(nid_lag1_alpha(r_white, 2, 0, NULL), 0);
    assert_int_equal(nid_lag1_alpha(r_white, 2, 1, NULL), 2);
    double r_pm[4] = {-0.5, -0.667, -0.75, -0.8};
    assert_int_equal(nid_lag1_alpha(r_pm, 2, 0, NULL), 2);
    double r_rw[4] = {0.999, 0.0, -0.5, -0.667};
    assert_int_equal(nid_lag1_alpha(r_rw, 2, 0, NULL), -2);
    double r_nan[4] = {0.9, NAN, 0, 0};
    assert_int_equal(nid_lag1_alpha(r_nan, 2, 0, NULL), 99);
    /* nid_alpha: B1 below 30 points, clamped to the statistic's range */
    nid_series_t s = {4096, 5, {NAN, NAN, NAN, NAN}, 1e6, 1.0, NAN};
    nid_method_t how;
    assert_int_equal(nid_alpha(&s, ENG_ADEV, 4, 20000, 0, &how), -2); /* mu 2 -> -3 -> -2 */
    assert_int_equal(how, NID_B1);
    assert_int_equal(nid_alpha(&s, ENG_HDEV, 4, 20000, 0, &how), -3);
    s.b1 = 0.1; /* PM: without MVAR, flicker PM */
    assert_int_equal(nid_alpha(&s, ENG_OADEV, 4, 20000, 0, &how), 1);
    s.mvar = 0.5; /* R(n) = 0.5: white FM */
    assert_int_equal(nid_alpha(&s, ENG_OADEV, 4, 20000, 0, &how), 0);
    assert_int_equal(how, NID_B1_RN);
    s.b1 = NAN;
    assert_int_equal(nid_alpha(&s, ENG_OADEV, 4, 20000, 0, &how), 0);
    assert_int_equal(how, NID_NONE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(streaming_matches_direct),
        cmocka_unit_test(chunk_edges_match_direct),
        cmocka_unit_test(synthetic_noises),
        cmocka_unit_test(sim_noises_match_direct),
        cmocka_unit_test(b1_and_rn_rules),
    };
    return cmocka_run_group_tests_name("host_noiseid_" TG8A_VARIANT, tests, NULL, NULL);
}
