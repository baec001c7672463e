/**
 * \file tg8a_octave.h
 * \brief Streaming octave-spaced Allan and Hadamard variances in fixed memory, exact integers.
 *
 * Samples are signed integer counts (the sensor's LSB). At octave k (m = 2^k) the module keeps
 * the block sums B_k(c) (the sum of the m samples ending at segment position c) and their
 * differences; every term is an exact integer and its square is summed exactly in 96 bits:
 *
 *     Allan term    a_k(c) = B_k(c) - B_k(c - m)          (difference of two block sums)
 *     Hadamard term h_k(c) = a_k(c) - a_k(c - m)          (second difference of block sums)
 *
 * The block sums build each other up the cascade, B_{k+1}(c) = B_k(c) + B_k(c - m), so a level
 * update is a few additions of values that are already in registers. Non-overlapped estimators
 * take c = 2m, 3m, ... (contiguous blocks from the start of each segment, as Stable32 and
 * allantools' adev/hdev); P-phase estimators take c every max(1, m/P) samples (every sample while
 * m <= P, i.e. fully overlapped there), from a history of P block sums and P Allan terms per level
 * (2^k of each below that). Floating point appears only in the read-out functions.
 *
 * Segments: an invalid sample (TG8A_REJECTED), tg8a_oct_add_invalid() or tg8a_oct_gap() ends the
 * current segment; no difference ever spans two segments, and the term counts say exactly how
 * many differences went into each value.
 *
 * Confidence interval of the read-out: a 68 % interval dev * (1 -+ 1/sqrt(2 K)), the relative
 * standard error of a deviation estimated from K independent squared differences (IEEE 952
 * Annex C; Lesage and Audoin). K is the number of terms for the non-overlapped estimators and
 * n_terms / phases for the P-phase ones (which ignores what overlap gains, so the interval is
 * conservative there). The host tool computes edf-based chi-squared intervals instead.
 *
 * Work per sample: about log2(P) + 2 level updates on average. A sample that completes blocks at
 * many levels updates levels 0 .. log2(P) + 4 at once and leaves the levels above to the
 * following samples, one per sample (the deferred chain; at most one is ever pending, see
 * tg8a_octave.c), so no sample does more than log2(P) + 6 level updates. The read-outs include
 * the deferred updates (they compute them without changing the state), so every value is exact
 * at every moment. In the steady state the low levels (0 .. 4 at P = 1, 0 .. 5 at P = 4) skip
 * every overflow check inside a proven interval of samples below 2^22 / 2^21 in magnitude (the
 * fast path, see tg8a_octave.c), with the same sums; tg8a_oct_add_block keeps level 0 in
 * registers across a buffer. Instruction counts per core are in target/report.txt.
 */
#ifndef TG8A_OCTAVE_H
#define TG8A_OCTAVE_H

#include "tg8a_opts.h"
#include "tg8a_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#if TG8A_OCT_LEVELS < 1 || TG8A_OCT_LEVELS > 30
#error "TG8A_OCT_LEVELS must be 1..30"
#endif
#if TG8A_OCT_PHASES < 1 || TG8A_OCT_PHASES > 256 || (TG8A_OCT_PHASES & (TG8A_OCT_PHASES - 1)) != 0
#error "TG8A_OCT_PHASES must be a power of two in 1..256"
#endif

/** log2 of TG8A_OCT_PHASES, as a constant expression. */
#define TG8A_OCT_LOG2P                                                                         \
    ((TG8A_OCT_PHASES >= 2) + (TG8A_OCT_PHASES >= 4) + (TG8A_OCT_PHASES >= 8) +                 \
     (TG8A_OCT_PHASES >= 16) + (TG8A_OCT_PHASES >= 32) + (TG8A_OCT_PHASES >= 64) +             \
     (TG8A_OCT_PHASES >= 128) + (TG8A_OCT_PHASES >= 256))

/** Entries of one level's histories: 2^k below log2(P), P from there up. */
#define TG8A_OCT_HIST_LEN(k) ((k) < TG8A_OCT_LOG2P ? (1u << (k)) : (unsigned)TG8A_OCT_PHASES)

/** Entries of all levels' histories together (block sums; as many again for Allan terms). No casts,
 * so that TG8A_OCT_STATE_BYTES also works in an #if. */
#define TG8A_OCT_HIST                                                                          \
    (TG8A_OCT_LEVELS <= TG8A_OCT_LOG2P                                                         \
         ? (1u << TG8A_OCT_LEVELS) - 1u                                                       \
         : (TG8A_OCT_PHASES - 1u) + (TG8A_OCT_LEVELS - TG8A_OCT_LOG2P) * (TG8A_OCT_PHASES + 0u))

/** The estimators the module computes. */
typedef enum {
    TG8A_EST_AVAR = 0,   /**< non-overlapped Allan variance (contiguous blocks) */
    TG8A_EST_AVAR_P = 1, /**< P-phase overlapped Allan variance (fully overlapped for m <= P) */
    TG8A_EST_HVAR = 2,   /**< non-overlapped Hadamard variance (needs TG8A_OCT_HADAMARD) */
    TG8A_EST_HVAR_P = 3, /**< P-phase overlapped Hadamard variance (needs TG8A_OCT_HADAMARD) */
    TG8A_EST_HAAR = 4    /**< Haar / disjoint-pairs variance (needs TG8A_OCT_HAAR) */
} tg8a_oct_estimator_t;

/**
 * Configuration. A zeroed struct (or NULL at init) means: scale 1 unit per count, tau0 1 s,
 * no saturation check.
 */
typedef struct {
    double scale; /**< units per count (e.g. deg/s per LSB); also the float front-end's resolution */
    double tau0;  /**< sampling interval in seconds */
    int32_t sat_low;  /**< samples <= sat_low are saturated (invalid); used if sat_low < sat_high */
    int32_t sat_high; /**< samples >= sat_high are saturated (invalid); used if sat_low < sat_high */
} tg8a_oct_cfg_t;

/** One exact accumulator: the sum of squared differences and how many went in. */
typedef struct {
    tg8a_u96_t sum; /**< sum of squared integer differences (count^2) */
    uint32_t n;     /**< number of terms */
} tg8a_oct_acc_t;

/** Accumulators of one level (private). */
typedef struct {
    tg8a_oct_acc_t avar_p; /* also the non-overlapped one when P == 1 */
#if TG8A_OCT_PHASES > 1
    tg8a_oct_acc_t avar;
#endif
#if TG8A_OCT_HADAMARD
    tg8a_oct_acc_t hvar_p;
#if TG8A_OCT_PHASES > 1
    tg8a_oct_acc_t hvar;
#endif
#endif
#if TG8A_OCT_HAAR
    tg8a_oct_acc_t haar;
#endif
} tg8a_oct_level_t;

/** Accumulators per level at the current options (the fields of tg8a_oct_level_t). */
#define TG8A_OCT_NACC                                                                          \
    (1u + (TG8A_OCT_PHASES > 1) + (TG8A_OCT_HADAMARD ? 1u + (TG8A_OCT_PHASES > 1) : 0u) +       \
     (TG8A_OCT_HAAR ? 1u : 0u))

/** First level whose updates may be deferred to later samples (see tg8a_octave.c). */
#define TG8A_OCT_DEFER_LEVEL (TG8A_OCT_LOG2P + 5)

/**
 * State of the octave cascade. Caller-owned (static, stack or inside another struct); all fields
 * are private: use the functions below. sizeof(tg8a_oct_t) == TG8A_OCT_STATE_BYTES on every ABI
 * whose uint64_t alignment is at most 8.
 */
typedef struct {
    tg8a_oct_cfg_t cfg;
    uint32_t seg_pos;    /* samples in the current segment; past 2^31 the low 31 bits count on
                            and the top bit stays set (see add_valid) */
    uint32_t n_segments; /* segments that received at least one sample */
    uint64_t n_valid;    /* valid samples since reset */
    uint64_t n_invalid;  /* invalid samples since reset */
    uint32_t magic;      /* set by init; catches use of an uninitialised struct */
    float inv_scale_f;   /* 1/scale for the float front-end */
    uint32_t careful;    /* bit k: level k takes the checked path (see tg8a_octave.c) */
    uint32_t pend;       /* a deferred chain of level updates: its segment position | its next
                            level (the position is a multiple of 32 there), 0 if none */
    int64_t pend_b;      /* the deferred chain's block sum at that level */
    uint32_t frozen[(TG8A_OCT_NACC + 1u) / 2u * 2u]; /* per stored accumulator, bit k: level k
                                                       overflowed and stopped */
    tg8a_oct_level_t lv[TG8A_OCT_LEVELS];
    int64_t blk[TG8A_OCT_HIST]; /* per level: its last block sums, slot = point index mod length */
#if TG8A_OCT_HADAMARD
    int64_t dif[TG8A_OCT_HIST]; /* per level: its last Allan terms, same slots */
#endif
} tg8a_oct_t;

/** Bytes of one level's accumulators at the current options. */
#define TG8A_OCT_LEVEL_BYTES (16u * TG8A_OCT_NACC)

/**
 * Size of tg8a_oct_t in bytes, as a constant expression, so a linker script, a static pool or a
 * compile-time assert can reserve it:
 *     static uint8_t pool[TG8A_OCT_STATE_BYTES] __attribute__((aligned(8)));
 */
#define TG8A_OCT_STATE_BYTES                                                                   \
    (72u + 8u * ((TG8A_OCT_NACC + 1u) / 2u) + TG8A_OCT_LEVELS * TG8A_OCT_LEVEL_BYTES +         \
     8u * TG8A_OCT_HIST * (TG8A_OCT_HADAMARD ? 2u : 1u))

/** One read-out: everything about one estimator at one octave. */
typedef struct {
    uint32_t level;     /**< k */
    uint32_t m;         /**< averaging factor 2^k */
    double tau;         /**< m * tau0, seconds */
    double var;         /**< variance in units^2 (0 unless status is TG8A_OK) */
    double dev;         /**< deviation sqrt(var), in units */
    double ci_lo;       /**< lower end of the approximate 68 % interval of dev */
    double ci_hi;       /**< upper end of the approximate 68 % interval of dev */
    uint32_t n_terms;   /**< exact number of squared differences averaged */
    uint32_t phases;    /**< phases used at this level: 1 = non-overlapped, m = fully overlapped */
    tg8a_oct_estimator_t estimator; /**< which estimator this is */
    tg8a_status_t status; /**< TG8A_OK; TG8A_E_NODATA (no term yet); TG8A_E_OVERFLOW: a sum or
                               the term count would have overflowed, so the value is the one over
                               the samples before that moment and no longer follows new data;
                               TG8A_E_RANGE: the variance in units^2 (scale^2 times the count
                               variance) or tau is not a normal double (overflow, or a nonzero
                               value below 2^-1022), so var, dev and the interval are 0 */
} tg8a_oct_point_t;

/** Sample and segment counters. */
typedef struct {
    uint64_t n_valid;    /**< samples that entered the sums */
    uint64_t n_invalid;  /**< samples rejected (NaN, Inf, saturated, out of range, flagged) */
    uint32_t n_segments; /**< segments with at least one valid sample */
} tg8a_oct_counts_t;

/**
 * \brief Initialises the state with a configuration (NULL or zeroed fields: defaults) and resets it.
 * \return TG8A_OK, TG8A_E_NULL, or TG8A_E_ARG for a negative/NaN scale or tau0.
 */
tg8a_status_t tg8a_oct_init(tg8a_oct_t *s, const tg8a_oct_cfg_t *cfg);

/** \brief Clears all data and counters; keeps the configuration. */
tg8a_status_t tg8a_oct_reset(tg8a_oct_t *s);

/**
 * \brief Adds one sample in counts.
 * \return TG8A_OK, TG8A_REJECTED if it is saturated (counted as invalid, segment ends), or an error.
 */
tg8a_status_t tg8a_oct_add(tg8a_oct_t *s, int32_t counts);

/**
 * \brief Adds n samples from a buffer (a DMA block); same as n calls of tg8a_oct_add().
 * \return TG8A_OK, or TG8A_REJECTED if any sample was rejected (all valid ones are kept).
 */
tg8a_status_t tg8a_oct_add_block(tg8a_oct_t *s, const int32_t *counts, size_t n);

/**
 * \brief Float front-end: quantizes value / scale to the nearest count (ties away from zero).
 * \return TG8A_REJECTED for NaN, Inf, a value outside the int32 range or a saturated count;
 *         TG8A_E_ARG (nothing counted) when the configured scale's inverse is not a normal float
 *         (1/scale below 2^-126 or above FLT_MAX): the float product would give 0 or Inf counts.
 */
tg8a_status_t tg8a_oct_add_f32(tg8a_oct_t *s, float value);

/** \brief Counts one invalid sample (e.g. flagged by the sensor) and ends the current segment. */
tg8a_status_t tg8a_oct_add_invalid(tg8a_oct_t *s);

/** \brief Ends the current segment without counting a sample (lost frames, a resync, a pause). */
tg8a_status_t tg8a_oct_gap(tg8a_oct_t *s);

/**
 * \brief Reads one estimator at one level.
 * \return TG8A_OK; TG8A_E_NODATA / TG8A_E_OVERFLOW / TG8A_E_RANGE (also in out->status, with
 *         out->m, tau and n_terms filled); TG8A_E_ARG for a level or an estimator not compiled in;
 *         TG8A_E_NULL.
 */
tg8a_status_t tg8a_oct_get(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                           tg8a_oct_point_t *out);

/**
 * \brief Reads one estimator at every level that has at least one term (or overflowed), from
 *        level 0 up.
 * \param out array of at least TG8A_OCT_LEVELS points (or cap, if smaller: TG8A_E_SIZE when more
 *        levels have data than fit; the first cap are written). Points from *n_out up to cap
 *        are scratch: they may hold a level without data afterwards.
 * \param n_out number of points written.
 * \return TG8A_OK; TG8A_E_RANGE if any point's value is out of the double range, else
 *         TG8A_E_OVERFLOW if any point is frozen (each point's status says which); TG8A_E_SIZE,
 *         TG8A_E_ARG, TG8A_E_NULL, TG8A_E_STATE.
 */
tg8a_status_t tg8a_oct_get_all(const tg8a_oct_t *s, tg8a_oct_estimator_t est,
                               tg8a_oct_point_t *out, size_t cap, size_t *n_out);

/** \brief Sample and segment counters since the last reset. */
tg8a_status_t tg8a_oct_counts(const tg8a_oct_t *s, tg8a_oct_counts_t *out);

/**
 * \brief The exact integer accumulator behind one estimator (sum of squared count differences and
 *        term count), for callers that combine states or check identities without rounding.
 */
tg8a_status_t tg8a_oct_raw(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                           tg8a_u96_t *sum, uint32_t *n_terms);

/**
 * \brief Mean rate over the last 2^level samples, read from the block sums that the level keeps
 *        anyway (no extra memory): the "bias over the last 2^k samples" of the running statistics.
 *
 * The window ends at the level's most recent point, which is the current sample for levels with
 * 2^level <= P and at most 2^level / P - 1 samples back above (points are every 2^level / P
 * samples there); end_lag says how far back it is. The window always lies inside the
 * current segment.
 * \param mean    mean rate in units (scale * window sum / 2^level); may be NULL
 * \param end_lag samples between the end of the window and the latest sample; may be NULL
 * \return TG8A_OK; TG8A_E_NODATA until the current segment holds a point 2^level samples
 *         after its start (then *mean and *end_lag are left unchanged); TG8A_E_ARG for a level >=
 *         TG8A_OCT_LEVELS; TG8A_E_RANGE when the mean in units overflows or a nonzero mean
 *         underflows the normal double range (*mean, *end_lag unchanged); TG8A_E_NULL;
 *         TG8A_E_STATE for an uninitialised state.
 */
tg8a_status_t tg8a_oct_window_mean(const tg8a_oct_t *s, uint32_t level, double *mean,
                                   uint64_t *end_lag);

/** \brief Library-internal, not part of the API: the marker of an initialised state. */
#define TG8A_OCT__MAGIC 0x7438A0C7u

/** \brief Library-internal, not part of the API: TG8A_OK for an initialised state, else
 *         TG8A_E_NULL / TG8A_E_STATE (the block entries' one check per buffer; inline, so that
 *         the combined entry makes no call before its first module's, which keeps its frame). */
static inline tg8a_status_t tg8a_oct__check(const tg8a_oct_t *s)
{
    if (s == NULL) {
        return TG8A_E_NULL;
    }
    return s->magic == TG8A_OCT__MAGIC ? TG8A_OK : TG8A_E_STATE;
}

/**
 * \brief Library-internal, not part of the API: tg8a_oct_add_block() without the pointer and
 *        state checks (the caller has made them).
 * \return st if it is not TG8A_OK (a caller's own status, which wins, passed through so that it
 *         can end with this call: no frame of its own under it), else TG8A_OK or TG8A_REJECTED.
 */
tg8a_status_t tg8a_oct__add_block(tg8a_oct_t *s, const int32_t *counts, size_t n,
                                  tg8a_status_t st);

#ifdef __cplusplus
}
#endif

#endif /* TG8A_OCTAVE_H */
