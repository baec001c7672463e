/**
 * \file tg8a_runstats.h
 * \brief Running bias and temperature statistics in fixed memory with exact integer sums: bias
 *        mean/std/min/max, temperature mean/std/min/max, the least-squares bias-temperature
 *        sensitivity and a fixed-bin bias-vs-temperature table for calibration.
 *
 * Samples are int32 counts: a rate (scale units per count, plus a constant offset) and, when the
 * sensor delivers one, a temperature (temp_scale deg C per count plus temp_offset). Per sample only
 * integer work is done: the first valid rate r0 and the first temperature t0 are kept as
 * references and every later sample enters the sums as the differences r - r0 and t - t0. The sums
 * of the differences, their squares and the rate*temperature products are exact (96-bit
 * accumulators); floating point appears only in the read-outs.
 *
 * Why the references: a variance computed as (sum of squares - sum^2 / n) cancels catastrophically
 * when the mean is large against the spread (a 0.4 deg/s bias with milli-deg/s noise loses 8 of
 * the 16 digits of a double). With the first sample subtracted the sums describe the spread, not
 * the bias, and the accumulators stay small. The read-outs go further and form the numerators
 * n * S2 - S1^2 and n * Sxy - Sx * Sy in exact wide integers before converting to double, so no
 * read-out has any cancellation at all (the bins, whose means can be far from r0, included).
 *
 * Overflow: with full-scale int32 inputs a difference reaches 2^32 - 1 and its square 2^64, so a
 * 96-bit sum of squares can overflow after about 2^32 samples; realistic data (differences of a few
 * thousand counts) needs more than 2^70 samples. An add that would overflow any accumulator of the
 * main statistics is not applied: those statistics freeze at their last exact values, the
 * read-outs report TG8A_E_OVERFLOW (with the values over the samples before that moment), and
 * nothing ever wraps. Each temperature bin freezes on its own the same way.
 *
 * Bins: TG8A_RS_TEMP_BINS bins of equal width in deg C from a configured lower edge. The edges
 * are converted to temperature counts at init, so binning a sample costs a few integer compares.
 * Samples below the first or at/above the last edge are counted as under/overflow.
 *
 * Cycles per sample (tg8a_rs_add): the common sample (no new extreme, the same temperature bin)
 * costs two window compares (each an unsigned offset from the window's lower edge against its
 * span), two subtractions, two 32-bit adds and three 32x32->64 multiply-accumulates into partial
 * sums; every 2^16 samples at most (fewer when the differences are large), at a new extreme or a
 * bin change, the partial is added to the wide sums (the bounded slow path). tg8a_rs_add_block
 * keeps the partial sums in registers over each run of common samples. No floating point, no
 * division; under 200 bytes of stack. Built for size (TG8A_OPT_SMALL, tg8a_opts.h) there are no
 * partial sums: every sample goes into the wide sums through one checked add (about 2.8 times the
 * instructions, 1.3 KB less code).
 * The read-outs form 416-bit intermediate products and need about 1.1 KB of stack (Cortex-M4F):
 * call them from the main loop, not from the sample ISR.
 */
#ifndef TG8A_RUNSTATS_H
#define TG8A_RUNSTATS_H

#include "tg8a_opts.h"
#include "tg8a_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#if TG8A_RS_TEMP_BINS < 1 || TG8A_RS_TEMP_BINS > 64
#error "TG8A_RS_TEMP_BINS must be 1..64"
#endif

/** Default lower edge of the first temperature bin (deg C), used when bin_width is 0. */
#define TG8A_RS_DEFAULT_BIN_LO (-40.0)
/** Default span of all bins together (deg C): -40 .. +85 C, the industrial range. */
#define TG8A_RS_DEFAULT_BIN_SPAN 125.0

/**
 * Configuration. A zeroed struct (or NULL at init) means: scale 1 unit per count, offset 0,
 * temp_scale 1 deg C per count, temp_offset 0, bins spread over -40 .. +85 deg C.
 */
typedef struct {
    double scale;       /**< rate units per count (> 0; 0 = 1) */
    double offset;      /**< units added to the rate mean, min, max and the bins (any finite) */
    double temp_scale;  /**< deg C per temperature count (> 0; 0 = 1) */
    double temp_offset; /**< deg C added to temp_scale * counts (any finite) */
    double bin_lo;      /**< lower edge of the first bin, deg C (used when bin_width > 0) */
    double bin_width;   /**< width of each bin, deg C (> 0; 0 = defaults for both bin fields) */
} tg8a_rs_cfg_t;

/** Exact sums of one group of samples (private layout; read through tg8a_rs_raw()). */
typedef struct {
    uint64_t n;       /**< samples */
    tg8a_u96_t sr;    /**< sum of (r - r0), signed */
    tg8a_u96_t srr;   /**< sum of (r - r0)^2 */
} tg8a_rs_rsum_t;

/** One temperature bin (private). */
typedef struct {
    tg8a_rs_rsum_t s;
} tg8a_rs_bin_t;

/**
 * State. Caller-owned; all fields private (use the functions). 544 bytes with the default 8
 * bins on a 32-bit core and on x86-64 (about 36 per bin and 256 more).
 *
 * Per sample the fast path adds only to the partial sums p_*: 32-bit sums of the differences and
 * 64-bit sums of their squares and products, over at most 2^min(16, 31 - B) samples where every
 * difference from the references is below 2^B in magnitude (B <= 30, see tg8a_runstats.c). Those
 * cannot overflow, and the wide sums are checked to have room for a whole partial before one is
 * started, so flushing a partial gives exactly the sums a sample-by-sample update would have.
 * The windows are kept as a lower edge and a span, so that one unsigned compare tests each (an
 * offset below the edge wraps high); the fields the fast path reads are adjacent. Reset zeroes
 * the runs pr .. edge, ro .. flags and everything after magic: a field that must survive a reset
 * (configuration, edges) belongs outside them.
 */
typedef struct {
    tg8a_rs_cfg_t cfg;
    tg8a_rs_rsum_t pr;    /* rate sums of the samples that came with a temperature */
    /* (st, stt, srt follow pr: the size-first checked add reaches all five at one stride) */
    tg8a_u96_t st;        /* sum of (t - t0) over the paired samples, signed */
    tg8a_u96_t stt;       /* sum of (t - t0)^2 */
    tg8a_u96_t srt;       /* sum of (r - r0) (t - t0), signed */
    int32_t edge[TG8A_RS_TEMP_BINS + 1]; /* bin edges in temperature counts, ascending, clamped
                                            to int32; those from edge_big on are above INT32_MAX */
    tg8a_rs_rsum_t ro;    /* rate sums of the samples without temperature */
    uint64_t n_invalid;   /* samples counted by tg8a_rs_add_invalid() */
    uint64_t n_under;     /* temperatures below the first bin edge */
    uint64_t n_over;      /* temperatures at or above the last bin edge */
    uint64_t p_srr;       /* partial: sum of (r - r0)^2 */
    uint64_t p_stt;       /* partial: sum of (t - t0)^2 */
    int64_t p_srt;        /* partial: sum of (r - r0) (t - t0) */
#if TG8A_RS_TEMP_BINS > 32
    uint64_t bin_frozen;  /* bit b: bin b overflowed and stopped */
#endif
    int32_t r0, t0;       /* references: first valid rate and first temperature */
    int32_t rmin;         /* rate extremes (counts) over every sample in the sums: rmin .. */
    uint32_t rspan;       /* .. rmin + rspan; the fast path's rate window */
    int32_t tlo;          /* the fast path's temperature window tlo .. tlo + tcnt - 1: the */
    uint32_t tcnt;        /* current bin within tmin..tmax (tcnt = 0 while none is open) */
    int32_t p_sr, p_st;   /* partial: sums of (r - r0) and (t - t0) */
    uint32_t p_left;      /* samples the partial can still take */
    int32_t tmin, tmax;   /* temperature extremes (counts) */
    uint32_t flags;       /* have r0 / have t0 / main sums frozen; the partial's bin, length and
                             edge_big in the upper bytes (tg8a_runstats.c) */
    uint32_t magic;       /* set by init; catches use of an uninitialised struct */
#if TG8A_RS_TEMP_BINS <= 32
    uint32_t bin_frozen;  /* bit b: bin b overflowed and stopped */
#endif
    tg8a_rs_bin_t bin[TG8A_RS_TEMP_BINS];
} tg8a_rs_t;

/** Statistics of one quantity. */
typedef struct {
    uint64_t n;    /**< samples */
    double mean;   /**< mean (units or deg C); 0 when n == 0 */
    double std;    /**< sample standard deviation (n - 1 in the denominator); NaN when n < 2 */
    double min;    /**< smallest sample; 0 when n == 0 */
    double max;    /**< largest sample; 0 when n == 0 */
    tg8a_status_t status; /**< TG8A_OK, TG8A_E_NODATA (n == 0), TG8A_E_OVERFLOW (frozen) or
                               TG8A_E_RANGE (mean, std, min or max in units not a normal double:
                               they are then 0, std NaN) */
} tg8a_rs_stat_t;

/** Everything tg8a_rs_get() reads out. */
typedef struct {
    tg8a_rs_stat_t rate; /**< the bias: every valid rate sample, units (offset included) */
    tg8a_rs_stat_t temp; /**< temperature, deg C */
    uint64_t n_invalid;  /**< invalid samples (never in a sum) */
    /** Least squares rate = intercept + slope * temperature over the samples with both. */
    uint64_t n_pairs;    /**< samples with a temperature */
    double slope;        /**< units per deg C */
    double intercept;    /**< units: the fitted rate at 0 deg C */
    double r2;           /**< coefficient of determination, 0..1 (1 when the rate is constant) */
    double slope_se;     /**< standard error of the slope, units per deg C */
    tg8a_status_t fit_status; /**< TG8A_OK; TG8A_E_NODATA with fewer than 3 pairs or no
                                   temperature spread (slope fields 0); TG8A_E_OVERFLOW (frozen);
                                   TG8A_E_RANGE (slope, intercept or slope_se not a normal
                                   double; all four fields 0) */
} tg8a_rs_result_t;

/** One row of the bias-vs-temperature table. */
typedef struct {
    double lo;     /**< lower edge, deg C (inclusive) */
    double hi;     /**< upper edge, deg C (exclusive) */
    uint64_t n;    /**< samples in the bin */
    double mean;   /**< mean rate, units (offset included); 0 when n == 0 */
    double std;    /**< standard deviation of the rate (n - 1); NaN when n < 2 */
    tg8a_status_t status; /**< TG8A_OK, TG8A_E_NODATA (empty), TG8A_E_OVERFLOW (frozen) or
                               TG8A_E_RANGE (mean or std not a normal double) */
} tg8a_rs_bin_result_t;

/** The whole bias-vs-temperature table. */
typedef struct {
    tg8a_rs_bin_result_t bin[TG8A_RS_TEMP_BINS]; /**< bins in ascending temperature */
    uint64_t n_under; /**< temperatures below bin[0].lo */
    uint64_t n_over;  /**< temperatures at or above bin[TG8A_RS_TEMP_BINS - 1].hi */
} tg8a_rs_bins_t;

/**
 * The exact integer state behind the read-outs, for callers that check or combine states without
 * rounding. Sums are of differences from the references r0 and t0 (valid when have_r0 / have_t0).
 */
typedef struct {
    int32_t r0, t0;
    bool have_r0, have_t0;
    tg8a_rs_rsum_t paired;   /**< rate sums of samples with a temperature */
    tg8a_u96_t st, stt, srt; /**< temperature sums of the same samples (st, srt signed) */
    tg8a_rs_rsum_t rate_only; /**< rate sums of samples without a temperature */
    int32_t rmin, rmax, tmin, tmax;
    uint64_t n_invalid, n_under, n_over;
    bool frozen;             /**< the main sums overflowed and stopped */
} tg8a_rs_raw_t;

/**
 * \brief Initialises the state with a configuration (NULL or zeroed fields: defaults) and resets it.
 * \return TG8A_OK, TG8A_E_NULL, or TG8A_E_ARG for a non-positive / non-finite scale, temp_scale or
 *         bin_width, or a non-finite offset, temp_offset or bin_lo.
 */
tg8a_status_t tg8a_rs_init(tg8a_rs_t *s, const tg8a_rs_cfg_t *cfg);

/** \brief Clears all sums, counters and references; keeps the configuration. */
tg8a_status_t tg8a_rs_reset(tg8a_rs_t *s);

/**
 * \brief Adds one sample with its temperature (both in counts).
 * \return TG8A_OK, or TG8A_E_OVERFLOW if the main sums (or the sample's bin) could not take it:
 *         the sample is then not in those sums, and they stay frozen.
 */
tg8a_status_t tg8a_rs_add(tg8a_rs_t *s, int32_t rate, int32_t temp);

/** \brief Adds one rate sample without a temperature (rate statistics only). */
tg8a_status_t tg8a_rs_add_rate(tg8a_rs_t *s, int32_t rate);

/**
 * \brief Adds n samples from buffers (a DMA block); temp may be NULL (rate only).
 * \return TG8A_OK, or TG8A_E_OVERFLOW if any sample hit a frozen accumulator (all others are in).
 */
tg8a_status_t tg8a_rs_add_block(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp, size_t n);

/** \brief Counts one invalid sample (saturated, flagged, NaN); it enters no sum. */
tg8a_status_t tg8a_rs_add_invalid(tg8a_rs_t *s);

/**
 * \brief Reads the bias, temperature and bias-temperature fit.
 * \return TG8A_OK; TG8A_E_NODATA when no valid sample has been added (the struct is still filled
 *         with zero counts); TG8A_E_RANGE when a value in units overflows the double range or
 *         a nonzero one underflows it (see the statuses inside); else TG8A_E_OVERFLOW when the
 *         main sums froze; TG8A_E_NULL/TG8A_E_STATE.
 */
tg8a_status_t tg8a_rs_get(const tg8a_rs_t *s, tg8a_rs_result_t *out);

/**
 * \brief Reads the bias-vs-temperature table.
 * \return TG8A_OK; TG8A_E_RANGE if any bin's value is out of the double range, else
 *         TG8A_E_OVERFLOW if any bin froze (see each bin's status).
 */
tg8a_status_t tg8a_rs_get_bins(const tg8a_rs_t *s, tg8a_rs_bins_t *out);

/** \brief Copies the exact integer sums (see tg8a_rs_raw_t). */
tg8a_status_t tg8a_rs_raw(const tg8a_rs_t *s, tg8a_rs_raw_t *out);

/**
 * \brief Copies the exact integer sums of temperature bin b (differences from r0, as
 *        tg8a_rs_raw_t's), for callers that check or combine bins without rounding.
 * \return TG8A_OK; TG8A_E_OVERFLOW if the bin froze (the sums are those before); TG8A_E_ARG for
 *         b >= TG8A_RS_TEMP_BINS; TG8A_E_NULL / TG8A_E_STATE.
 */
tg8a_status_t tg8a_rs_raw_bin(const tg8a_rs_t *s, uint32_t b, tg8a_rs_rsum_t *out);

/**
 * \brief Library-internal, not part of the API: the sample path's slow half (a sample outside the
 *        open partial's windows; see tg8a_runstats.c). The caller guarantees an initialised state.
 */
tg8a_status_t tg8a_rs__slow(tg8a_rs_t *s, int32_t rate, int32_t temp);

/** \brief Library-internal, not part of the API: the marker of an initialised state. */
#define TG8A_RS__MAGIC 0x72537441u

/** \brief Library-internal, not part of the API: TG8A_OK for an initialised state, else
 *         TG8A_E_NULL / TG8A_E_STATE (inline, as tg8a_oct__check). */
static inline tg8a_status_t tg8a_rs__check(const tg8a_rs_t *s)
{
    if (s == NULL) {
        return TG8A_E_NULL;
    }
    return s->magic == TG8A_RS__MAGIC ? TG8A_OK : TG8A_E_STATE;
}

/**
 * \brief Library-internal, not part of the API: tg8a_rs_add_block() without the pointer and state
 *        checks (the caller has made them).
 * \return TG8A_E_OVERFLOW if any sample hit a frozen accumulator, else TG8A_OK.
 */
tg8a_status_t tg8a_rs__add_block(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp, size_t n);

/** \brief Library-internal, not part of the API: 1 in the smallest build (TG8A_OPT_SMALL = 2),
 *         which keeps no partial sums. */
#define TG8A_RS__NOPART (TG8A_OPT_SMALL >= 2)

#if TG8A_RS__NOPART
/**
 * \brief Library-internal, not part of the API: the sample path. In the smallest build
 *        (TG8A_OPT_SMALL = 2) there are no partial sums and every sample takes the checked path
 *        (tg8a_rs__slow).
 */
static inline tg8a_status_t tg8a_rs__add(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    return tg8a_rs__slow(s, rate, temp);
}
#else
/** \brief Library-internal, not part of the API: a full partial into the wide sums, the next one
 *         opened in the same windows. */
void tg8a_rs__next(tg8a_rs_t *s);

/**
 * \brief Library-internal, not part of the API: adds a sample that is inside the open partial's
 *        windows (rate within rmin .. rmin + rspan, temperature within tlo .. tlo + tcnt - 1: no
 *        new extreme, the same bin) to the partial sums. There every difference is below 2^30 and
 *        the partial's length keeps its 32- and 64-bit sums from overflowing (the proof is in
 *        tg8a_runstats.c).
 */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
__attribute__((always_inline)) /* built for size, the compiler decides */
#endif
static inline void tg8a_rs__take(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    /* |differences| < 2^30 inside the windows: plain int32 arithmetic is exact */
    int32_t dr = rate - s->r0;
    int32_t dt = temp - s->t0;
    s->p_sr += dr;
    s->p_st += dt;
    s->p_srr += (uint64_t)((int64_t)dr * dr);
    s->p_stt += (uint64_t)((int64_t)dt * dt);
    s->p_srt += (int64_t)dr * dt;
    if (--s->p_left == 0u) {
        tg8a_rs__next(s);
    }
}

/**
 * \brief Library-internal, not part of the API: whether a sample is inside the open partial's
 *        windows (false with none open: tcnt = 0). Two unsigned compares test both windows: an
 *        offset below a window's lower edge wraps high.
 */
static inline bool tg8a_rs__inside(const tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    return (uint32_t)rate - (uint32_t)s->rmin <= s->rspan &&
           (uint32_t)temp - (uint32_t)s->tlo < s->tcnt;
}

/**
 * \brief Library-internal, not part of the API: tg8a_rs_add() without the pointer and state
 *        checks, inline so that tg8a_rs_add runs the common sample without a further call;
 *        anything outside the windows goes the slow way.
 */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
__attribute__((always_inline))
#endif
static inline tg8a_status_t tg8a_rs__add(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    if (!tg8a_rs__inside(s, rate, temp)) {
        return tg8a_rs__slow(s, rate, temp);
    }
    tg8a_rs__take(s, rate, temp);
    return TG8A_OK;
}
#endif

#ifdef __cplusplus
}
#endif

#endif /* TG8A_RUNSTATS_H */
