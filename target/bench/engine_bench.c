/* The host engine alone (make bench): eng_compute_grid and nid_run on a record in the spool.
 *
 *     engine-bench [SAMPLES [REPEATS [THREADS [JOBS [SCALE]]]]]  (defaults 1e7, 3, 1, all, 1)
 *
 * The record: white noise (sd 300 counts) plus a random walk (steps sd 0.5), int16 counts, as
 * bench.py's analyze jobs (its own deterministic generator: no file); SCALE multiplies it (and
 * the counts are clipped to int32 instead: e.g. 65536 for counts as a fine automatic resolution
 * makes them, whose block sums take noiseid.c's 128-bit path). Timed, best of REPEATS, in
 * CPU time of the whole process (all threads: the machine is shared, CPU time is what other
 * processes disturb least), wall time beside it:
 *   load    eng_add_block of the record, 65536 counts a call (as analyze/feed.c gives them),
 *           once: the spool's writes and the phase checkpoints (the record is generated
 *           between the calls, outside the timing)
 *   oadev   eng_compute_grid, oadev at every octave m = 2^k with 2m <= SAMPLES
 *   all7    the same m, all seven statistics
 *   nid     nid_run at those m (rate input, difference orders up to 3: what ci_fill runs when
 *           a Hadamard statistic is asked for)
 *   nid2    the same, orders up to 2 (the Allan family alone)
 * Prints "B <key> <value>" lines; ns_term = CPU ns per walk position of the sweep (the sum over
 * the m of the oadev terms, L - 2m + 1), nid_ns_sample = CPU ns per sample of the record.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "record/spool.h"
#include "stats/engine.h"
#include "stats/noiseid.h"

static double clk(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t rng = 0x9e3779b97f4a7c15ull;

static double uni(void)
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ull) >> 11) * 0x1p-53;
}

/* a normal deviate from 12 uniforms (Irwin-Hall): enough for a benchmark record */
static double gauss(void)
{
    double s = 0.0;
    for (int i = 0; i < 12; i++) {
        s += uni();
    }
    return s - 6.0;
}

typedef struct {
    double cpu, wall;
} best_t;

/* 1 if name is one of the comma-separated jobs */
static int has_job(const char *jobs, const char *name)
{
    size_t len = strlen(name);
    for (const char *p = jobs; (p = strstr(p, name)) != NULL; p += len) {
        if ((p == jobs || p[-1] == ',') && (p[len] == ',' || p[len] == '\0')) {
            return 1;
        }
    }
    return 0;
}

static void keep(best_t *b, double c0, double w0)
{
    double c = clk(CLOCK_PROCESS_CPUTIME_ID) - c0, w = clk(CLOCK_MONOTONIC) - w0;
    if (c < b->cpu) {
        b->cpu = c;
    }
    if (w < b->wall) {
        b->wall = w;
    }
}

/* One timed nid_run (if run) with difference orders up to dmax into *b; -1 on an error. */
static int time_nid(eng_t *e, int run, int dmax, const uint64_t *ms, size_t nm,
                    nid_series_t *ser, best_t *b)
{
    char msg[512];
    double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), w0 = clk(CLOCK_MONOTONIC);
    if (run && nid_run(e, 0, dmax, ms, nm, ser, msg, sizeof msg) != 0) {
        fprintf(stderr, "engine-bench: %s\n", msg);
        return -1;
    }
    keep(b, c0, w0);
    return 0;
}

int main(int argc, char **argv)
{
    uint64_t n = argc > 1 ? (uint64_t)strtod(argv[1], NULL) : 10000000u;
    int reps = argc > 2 ? atoi(argv[2]) : 3;
    unsigned threads = argc > 3 ? (unsigned)atoi(argv[3]) : 1u;
    const char *jobs = argc > 4 ? argv[4] : "oadev,all7,nid,nid2"; /* which of them to time */
    double scale = argc > 5 ? strtod(argv[5], NULL) : 1.0;
    if (n < 4 || reps < 1 || threads < 1 || !(scale > 0.0 && scale <= 65536.0)) {
        fprintf(stderr, "usage: engine-bench [SAMPLES [REPEATS [THREADS [oadev,all7,nid,nid2 "
                        "[SCALE (0, 65536]]]]]]\n");
        return 2;
    }
    const double lim = scale == 1.0 ? 32767.0 : 2147483647.0;
    char msg[512];
    eng_t e;
    if (eng_open(&e, spool_tmpdir(NULL), 1.0, 0.01, msg, sizeof msg) != 0) {
        fprintf(stderr, "engine-bench: %s\n", msg);
        return 1;
    }
    double walk = 0.0;
    static int32_t blk[65536];
    double load_cpu = 0.0, load_wall = 0.0;
    for (uint64_t i = 0; i < n;) {
        size_t k = n - i < 65536u ? (size_t)(n - i) : 65536u;
        for (size_t j = 0; j < k; j++) {
            walk += 0.5 * gauss();
            double v = scale * (300.0 * gauss() + walk);
            v = v < -lim - 1.0 ? -lim - 1.0 : (v > lim ? lim : v);
            blk[j] = (int32_t)(v < 0 ? v - 0.5 : v + 0.5);
        }
        double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), w0 = clk(CLOCK_MONOTONIC);
        if (eng_add_block(&e, blk, k, msg, sizeof msg) != 0) {
            fprintf(stderr, "engine-bench: %s\n", msg);
            return 1;
        }
        load_cpu += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
        load_wall += clk(CLOCK_MONOTONIC) - w0;
        i += k;
    }
    if (eng_finish(&e, msg, sizeof msg) != 0) {
        fprintf(stderr, "engine-bench: %s\n", msg);
        return 1;
    }
    eng_set_threads(&e, threads);
    uint64_t ms[64];
    unsigned mo[64], m7[64];
    size_t nm = 0;
    uint64_t walkpos = 0;
    for (uint64_t m = 1; 2 * m <= n && nm < 64; m *= 2) {
        ms[nm] = m;
        mo[nm] = ENG_BIT(ENG_OADEV);
        m7[nm] = ENG_ALL;
        walkpos += n - 2 * m + 1;
        nm++;
    }
    eng_point_t *out = calloc(nm * ENG_NSTATS, sizeof *out);
    nid_series_t *ser = calloc(nm, sizeof *ser);
    if (out == NULL || ser == NULL) {
        fprintf(stderr, "engine-bench: out of memory\n");
        return 1;
    }
    best_t bo = {1e300, 1e300}, b7 = {1e300, 1e300}, bn = {1e300, 1e300}, b2 = {1e300, 1e300};
    long double check = 0.0L;
    for (int r = 0; r < reps; r++) {
        double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), w0 = clk(CLOCK_MONOTONIC);
        if (has_job(jobs, "oadev") &&
            eng_compute_grid(&e, nm, ms, mo, out, msg, sizeof msg) != 0) {
            fprintf(stderr, "engine-bench: %s\n", msg);
            return 1;
        }
        keep(&bo, c0, w0);
        check += out[ENG_OADEV].var;
        c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
        w0 = clk(CLOCK_MONOTONIC);
        if (has_job(jobs, "all7") &&
            eng_compute_grid(&e, nm, ms, m7, out, msg, sizeof msg) != 0) {
            fprintf(stderr, "engine-bench: %s\n", msg);
            return 1;
        }
        keep(&b7, c0, w0);
        check += out[ENG_MDEV].var;
        if (time_nid(&e, has_job(jobs, "nid"), 3, ms, nm, ser, &bn) != 0 ||
            time_nid(&e, has_job(jobs, "nid2"), 2, ms, nm, ser, &b2) != 0) {
            return 1;
        }
        check += (long double)ser[0].r1[0] + (long double)ser[0].r1[2];
    }
    printf("B samples %llu\nB octaves %zu\nB threads %u\nB walk_positions %llu\n",
           (unsigned long long)n, nm, threads, (unsigned long long)walkpos);
    printf("B load_cpu_s %.4f\nB load_wall_s %.4f\nB load_ns_sample %.3f\n", load_cpu, load_wall,
           1e9 * load_cpu / (double)n);
    printf("B oadev_cpu_s %.4f\nB oadev_wall_s %.4f\nB oadev_ns_term %.3f\n", bo.cpu, bo.wall,
           1e9 * bo.cpu / (double)walkpos);
    printf("B all7_cpu_s %.4f\nB all7_wall_s %.4f\nB all7_ns_term %.3f\n", b7.cpu, b7.wall,
           1e9 * b7.cpu / (double)walkpos);
    printf("B nid_cpu_s %.4f\nB nid_wall_s %.4f\nB nid_ns_sample %.3f\n", bn.cpu, bn.wall,
           1e9 * bn.cpu / (double)n);
    printf("B nid2_cpu_s %.4f\nB nid2_wall_s %.4f\nB nid2_ns_sample %.3f\n", b2.cpu, b2.wall,
           1e9 * b2.cpu / (double)n);
    /* the values, so that a timing of a wrong answer shows (compare runs) */
    printf("B oadev_m1 %.17g\nB mdev_mlast %.17g\nB check %.17Lg\n", out[ENG_OADEV].dev,
           out[(nm - 1) * ENG_NSTATS + ENG_MDEV].dev, check);
    free(out);
    free(ser);
    eng_close(&e);
    return 0;
}
