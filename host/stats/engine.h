/* The host's exact deviation engine: adev, oadev, mdev, tdev, hdev, ohdev and totdev at any
 * averaging factor m, from the whole record, in constant memory.
 *
 * Rate samples enter as int32 counts (units per count = scale, sampling interval tau0) through
 * eng_add(); eng_gap()/eng_invalid() end a segment. The counts go to an unlinked spool file,
 * 2 bytes per count while every count so far fits int16 (the TG-8A's counts: the usual case);
 * the first page with a count outside int16 widens what was spooled before it to 4 bytes, once,
 * and the record goes on in 4 (engine.c, write_page). Every ENG_PAGE counts the phase X (the
 * running sum of counts, mod 2^64: differences of it are exact) is checkpointed in memory.
 * eng_finish() holds a small record's counts in memory (a 4-byte spool mapped, a 2-byte one
 * widened into an array); every reader sees int32 counts whichever form the spool has.
 *
 * eng_compute_grid() advances every statistic asked for, at every m of a batch (ENG_BATCH m),
 * along ONE sweep over each segment (engine.c, "the sweep"). At walk position n each m reads
 * the phase at n - m, n, n + m, n + 2m from "streams": block buffers of phase values built by a
 * running sum over the counts, one per distinct offset (an octave's 2m is the next one's
 * m) and one sliding window for all offsets up to 2 x 4096. The terms:
 *     D_n = X[n+2m] - 2 X[n+m] + X[n]                    (int64; Allan)
 *     H_n = D_{n+m} - D_n                                 (int64; Hadamard, formed at n + m)
 *     S_j = sum_{i=j}^{j+m-1} D_i, S_{j+1} = S_j + H_j   (int128; modified Allan)
 * Sums of D^2 and H^2 are unsigned 192-bit integers (exact for any record: see eng_u192_t; an
 * overflow would be reported for that value, never wrapped); a block of 4096 squares is summed
 * in 128 bits first when the a-priori bound 2m max|count| (D) or 4m max|count| (H) is below
 * 2^58, which keeps that block sum below 2^128. Sums of S^2 are exact while each S is below 2^64
 * and continue in long double beyond, term by term in the textbook order; in such a job a block
 * of S is formed in 64 bits and its squares summed exactly in one go when every S of it is in
 * [-2^62, 2^62), checked after the fact (engine.c, "mdev's inner sums": AVX-512 IFMA where the
 * CPU has it, in two 52-bit parts where the block's S are below 2^52 a priori), else term by
 * term. Terms whose bound is below 2^31 are formed mod 2^32 from 32-bit copies of the streams
 * and squared exactly in widening 32 x 32 -> 64-bit products in vectorised loops (engine.c,
 * "exact squares, vectorised"; mdev's S there from the window's running sum of the phase,
 * without the running form); beyond that bound, a D while max|count| < 2^17 and an H while
 * max|count| < 2^16 is still formed from the 32-bit copies plus one exact term per block from
 * the streams' 64-bit anchors (engine.c, block_d32x, "mdev and ohdev together"), so a record of
 * int16 counts never builds the streams' 64-bit values, and the streams are built 4 or 8 values
 * at a time (scan32). Where the CPU has AVX-512 IFMA, one pass over a block's four buffers
 * forms each H and D once for mdev's S, ohdev's H^2 and oadev's D^2 together (s2hd_ifma). totdev (NIST SP 1065) reflects each segment's phase at both
 * ends; its middle terms are the oadev terms, the m - 1 terms at each end are formed from the
 * counts a run of 4096 at a time (totdev_end; with max|count| below 2^17 in 32-bit copies by the
 * running sum and squared as D's beyond 2^31 are: totdev_end32). The batches are split over threads
 * (contiguous runs of m of about equal estimated cost, each with its own sums): results do not
 * depend on the thread count. Memory: 8 bytes of checkpoint per 4096 counts, 16 per segment, the
 * streams (at most 1 + 3 ENG_BATCH buffers of 48 KiB per thread, the window 16 times that,
 * each with a read chunk: 64 KiB, 16384 counts of a 4-byte spool, or 56 KiB, 24576 counts of a
 * 2-byte one as read and 2048 of them widened: the streams' running sum reads the 2-byte
 * counts as read, scan16) and 112 KiB per thread for totdev's runs; a record
 * whose counts take up to 8 MiB as int32 is held in memory and read in place, a larger one read
 * by the streams with pread, so the
 * resident set does not grow with the record (engine.c, "reading the counts", says why).
 *
 * Terms per segment of L rate samples (N = L + 1 phase points); a segment contributes only a
 * positive count, and the totals are sums over segments:
 *     adev floor(L/m) - 1     oadev L - 2m + 1     hdev floor(L/m) - 2    ohdev L - 3m + 1
 *     mdev, tdev L - 3m + 2   totdev L - 1 (N - 2), for m <= L/2 (T/2, the range SP 1065 gives)
 */
#ifndef HOST_STATS_ENGINE_H
#define HOST_STATS_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include "base/progress.h"
#include "record/spool.h"

__extension__ typedef unsigned __int128 u128_t;
__extension__ typedef __int128 s128_t;

typedef enum {
    ENG_ADEV = 0,
    ENG_OADEV = 1,
    ENG_MDEV = 2,
    ENG_TDEV = 3,
    ENG_HDEV = 4,
    ENG_OHDEV = 5,
    ENG_TOTDEV = 6,
    ENG_NSTATS = 7
} eng_stat_t;

#define ENG_BIT(s) (1u << (unsigned)(s))
#define ENG_ALL ((1u << ENG_NSTATS) - 1u)

/** \brief The statistic's name as --stat spells it. */
const char *eng_stat_name(eng_stat_t s);

/** \brief Parses a statistic name; returns 0 or -1. */
int eng_stat_parse(const char *name, eng_stat_t *out);

/** \brief Terms of statistic s at averaging factor m in one segment of L samples: the count the
 *         engine reports as n_terms, and the one the edf of a gapped record is built from. */
uint64_t eng_seg_terms(eng_stat_t s, uint64_t m, uint64_t L);

typedef enum {
    ENG_OK = 0,       /* value computed */
    ENG_NODATA = 1,   /* no term at this m */
    ENG_OVERFLOW = 2  /* a sum or a difference would not fit: no value (never a wrapped one) */
} eng_status_t;

/* ---- exact accumulators (inline: the innermost operations of every pass) ---- */

/**
 * Unsigned 192-bit sum: lo + hi 2^128. Every squared difference is below 2^126 (|d| < 2^63 is
 * checked before each m) and there are fewer than 2^63 terms, so a sum of them stays below
 * 2^189: exact in every case. 128 bits alone are not enough: a record of 1e8 samples with a
 * random walk, at the automatic resolution (counts up to 2^30), passes 2^128 at m = 2^24.
 */
typedef struct {
    u128_t lo;
    uint64_t hi;
} eng_u192_t;

/**
 * \brief Adds d^2 to a 192-bit sum. Should it ever overflow, the sum keeps its last exact value
 *        and bits are set in *ovf, so the caller reports "overflow" instead of a wrapped value.
 */
static inline void eng_add_sq(eng_u192_t *acc, int64_t d, unsigned *ovf, unsigned bits)
{
    u128_t sq = (u128_t)((s128_t)d * d); /* |d| < 2^63, so d^2 < 2^126 */
    u128_t t = acc->lo + sq;
    if (t < sq) {
        if (acc->hi == UINT64_MAX) {
            *ovf |= bits;
            return;
        }
        acc->hi++;
    }
    acc->lo = t;
}

/** \brief Adds one 192-bit sum to another, with the same overflow rule as eng_add_sq. */
static inline void eng_add_u192(eng_u192_t *acc, const eng_u192_t *v, unsigned *ovf,
                                unsigned bits)
{
    u128_t t = acc->lo + v->lo;
    uint64_t carry = t < v->lo;
    uint64_t h = acc->hi + v->hi;
    if (h < v->hi || h + carry < h) {
        *ovf |= bits;
        return;
    }
    acc->hi = h + carry;
    acc->lo = t;
}

/** \brief The value of a 192-bit sum (rounded to long double). */
static inline long double eng_u192_value(const eng_u192_t *a)
{
    return (long double)a->hi * 0x1p128L + (long double)a->lo;
}

/**
 * Sum of squares of 128-bit inner sums (mdev): exact in 192 bits while each inner sum is below
 * 2^64, continued in long double beyond (a square can reach 2^180 at the largest m and counts).
 */
typedef struct {
    eng_u192_t exact;
    long double spill;
} eng_s2_t;

static inline void eng_add_s2(eng_s2_t *a, s128_t S)
{
    u128_t mag = S < 0 ? -(u128_t)S : (u128_t)S;
    if ((mag >> 64) == 0) {
        u128_t sq = mag * mag;
        u128_t t = a->exact.lo + sq;
        if (t < sq) {
            if (a->exact.hi == UINT64_MAX) { /* beyond 2^192: continue in long double */
                a->spill += eng_u192_value(&a->exact);
                a->exact.hi = 0;
                a->exact.lo = sq;
                return;
            }
            a->exact.hi++;
        }
        a->exact.lo = t;
    } else {
        long double f = (long double)S;
        a->spill += f * f;
    }
}

/** \brief The value of an eng_s2_t sum. */
static inline long double eng_s2_value(const eng_s2_t *a)
{
    return a->spill + eng_u192_value(&a->exact);
}

/** One value of one statistic at one m. */
typedef struct {
    eng_stat_t stat;
    uint64_t m;
    double tau;        /* m * tau0, s */
    double var;        /* variance, units^2 (tdev: units^2 s^2); 0 unless status is ENG_OK */
    double dev;        /* deviation, units (tdev: units * s) */
    uint64_t n_terms;  /* exact number of terms averaged */
    eng_status_t status;
    eng_u192_t sum;    /* exact sum of squared count differences (not for mdev/tdev) */
    int from_library;  /* 1: the value is the library's (tg8a_oct), 0: the engine's */
    /* The confidence interval (ci.h): equivalent degrees of freedom, the chi-squared limits of
     * the deviation, and the noise exponent alpha (S_y ~ f^alpha) they assume with how it was
     * identified (nid_method_t, noiseid.h). edf and limits are NaN while not computed. */
    double edf;
    double ci_lo, ci_hi;
    int alpha;
    int alpha_method;
} eng_point_t;

/** Counts per checkpoint of the phase. */
#define ENG_PAGE 4096u
/** Averaging factors advanced together by one sweep (bounds the sweep's buffers: at most
 *  1 + 3 ENG_BATCH streams of 48 KiB per thread). */
#define ENG_BATCH 32u
/** Most threads eng_compute_grid uses. */
#define ENG_MAX_THREADS 8u

typedef struct {
    uint64_t start; /* index of the segment's first count in the spool */
    uint64_t len;   /* rate samples (counts) in it */
} eng_seg_t;

/** Result rows of several statistics: per requested statistic, its rows in increasing m. */
typedef struct {
    size_t n_stats;
    eng_stat_t stats[ENG_NSTATS];
    eng_point_t *rows[ENG_NSTATS];
    size_t n_rows[ENG_NSTATS];
    double conf; /* confidence of the rows' ci_lo/ci_hi (stats/ci.h), 0 while not computed */
} eng_rows_t;

/** Engine state (fields private; use the functions). */
typedef struct {
    double scale, tau0;
    spool_t spool;
    int32_t *wbuf;  /* counts not yet written */
    size_t wlen;
    uint64_t total; /* counts added */
    uint64_t x;     /* phase so far, mod 2^64 */
    uint64_t *ckpt; /* X at the start of every page: total / ENG_PAGE + 1 entries when finished */
    size_t n_ckpt, cap_ckpt;
    eng_seg_t *seg;
    size_t n_seg, cap_seg;
    int seg_open;
    uint64_t n_invalid;
    uint64_t maxabs; /* largest |count|: bounds every difference, checked before each m */
    int finished;
    int narrow;         /* 1: the spool holds 2 bytes per count (every count so far fits int16) */
    const int32_t *cnt; /* a small record's counts in memory (after eng_finish), else NULL */
    int32_t *mem;       /* ... when widened from a 2-byte spool (cnt points at it) */
    unsigned threads;   /* eng_compute_grid's threads (eng_set_threads) */
    int threads_auto;   /* threads from the CPU count (eng_open): small work stays on one */
    uint64_t map_max;   /* counts of up to this many bytes as int32 are held in memory */
    int all_checked;    /* every square takes the checked add (eng_set_read_mode) */
    unsigned scan;      /* how the streams' running sums are formed (eng_set_scan) */
    progress_t progress; /* where the passes over the record report (zeroed: nowhere) */
} eng_t;

/**
 * \brief Opens an engine whose count spool lives in tmpdir; scale = units per count, tau0 = s.
 * \return 0, or -1 with a message.
 */
int eng_open(eng_t *e, const char *tmpdir, double scale, double tau0, char *msg, size_t msglen);

/** \brief Adds one rate sample in counts. Returns 0 or -1 (spool write error, message set). */
int eng_add(eng_t *e, int32_t c, char *msg, size_t msglen);

/** \brief Adds n rate samples in counts: the same state, spool and values as n eng_add calls,
 *         a page of ENG_PAGE counts at a time (the tool's load path). Returns 0 or -1 (message
 *         set). */
int eng_add_block(eng_t *e, const int32_t *c, size_t n, char *msg, size_t msglen);

/** \brief Ends the current segment (a gap: nothing counted). */
void eng_gap(eng_t *e);

/** \brief Counts an invalid sample and ends the current segment. */
void eng_invalid(eng_t *e);

/** \brief Ends input; after it only eng_compute/eng_terms/counters. Returns 0 or -1. */
int eng_finish(eng_t *e, char *msg, size_t msglen);

/** \brief Exact number of terms of a statistic at m over all segments. */
uint64_t eng_terms(const eng_t *e, eng_stat_t s, uint64_t m);

/**
 * \brief Computes the statistics in mask (ENG_BIT(...) bits) at m in one pass per segment.
 *        out[stat] is filled for every stat in mask (others untouched).
 * \return 0, or -1 on a spool read error (message set).
 */
int eng_compute(eng_t *e, uint64_t m, unsigned mask, eng_point_t out[ENG_NSTATS], char *msg,
                size_t msglen);

/**
 * \brief Computes, for each i < n_m, the statistics masks[i] (ENG_BIT(...) bits) at ms[i]:
 *        out[i * ENG_NSTATS + stat] is filled as eng_compute(ms[i], masks[i]) fills it, byte for
 *        byte (stats not in masks[i] are left untouched). All m of a batch of ENG_BATCH
 *        advance together in one sweep over each segment; the batches are split over the
 *        engine's threads (contiguous runs of m, each thread with its own sums: no sum is
 *        shared or merged).
 * \return 0, or -1 with a message (out of memory, a spool read error).
 */
int eng_compute_grid(eng_t *e, size_t n_m, const uint64_t *ms, const unsigned *masks,
                     eng_point_t *out, char *msg, size_t msglen);

/** \brief Sets the threads eng_compute_grid uses (1 .. ENG_MAX_THREADS; eng_open sets the number
 *         of online CPUs). Results never depend on it. */
void eng_set_threads(eng_t *e, unsigned n);

/** \brief The threads eng_compute_grid uses (and the noise identification: noiseid.h). */
unsigned eng_threads(const eng_t *e);

/**
 * \brief How the engine reads, for tests of every path (results never depend on it): records
 *        whose counts take up to map_max bytes as int32 are held in memory at eng_finish
 *        (default 8 MiB; a 4-byte spool mapped, a 2-byte one widened), larger ones read in
 *        chunks; all_checked = 1 makes every square take the per-term checked add instead of
 *        the block sums. Call before eng_finish.
 */
void eng_set_read_mode(eng_t *e, uint64_t map_max, int all_checked);

/** \brief Spools 4 bytes per count from the start, as for a record with a count outside int16
 *         (for tests: the 2-byte form must give the same results). Call before the first count;
 *         later it does nothing. */
void eng_set_wide(eng_t *e);

/** \brief Bytes per count in the spool: 2 while every count added fits int16, else 4. */
unsigned eng_count_bytes(const eng_t *e);

/** Which kernels eng_set_scan has the sweep use (the values never depend on it). */
#define ENG_SCAN_AUTO 0u    /* the fastest the CPU has (AVX2 and AVX-512 IFMA, else the
                               generic ones) */
#define ENG_SCAN_SSE2 1u    /* the generic kernels even where the AVX2 ones would run */
#define ENG_SCAN_SCALAR 2u  /* ... and the streams' running sums one value after the other, as
                               for counts of 2^17 and more */

/** \brief Sets which kernels the sweep uses (ENG_SCAN_*: the streams' running sums, the
 *         32-bit squares and mdev's 64-bit blocks), for tests of every path; eng_open sets
 *         ENG_SCAN_AUTO. */
void eng_set_scan(eng_t *e, unsigned mode);

/**
 * \brief Reads the counts [start, start + n) of the record (after eng_finish) into buf.
 * \return 0, or -1 with a message (a read error, or a range beyond the record).
 */
int eng_read(eng_t *e, uint64_t start, int32_t *buf, size_t n, char *msg, size_t msglen);

/** \brief Rate samples added, invalid samples, segments with at least one sample. */
uint64_t eng_n_samples(const eng_t *e);
uint64_t eng_n_invalid(const eng_t *e);
uint64_t eng_n_segments(const eng_t *e);
const eng_seg_t *eng_segments(const eng_t *e, size_t *n);

/** \brief Frees everything (the spool file disappears). */
void eng_close(eng_t *e);

#endif
