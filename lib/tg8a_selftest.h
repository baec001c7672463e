/**
 * \file tg8a_selftest.h
 * \brief Production self-test: a short run at rest evaluated against limits, with a pass/fail
 *        verdict per check, the measured values, and a CRC-protected record for the UART.
 *
 * Memory: the self-test does not contain the statistics; it drives an octave cascade
 * (tg8a_oct_t, 3080 bytes at the default options on a Cortex-M) and a running-statistics state
 * (tg8a_rs_t, 544 bytes) that the caller owns and lends to it; tg8a_selftest_t itself is 200. tg8a_selftest_init() configures and resets
 * both; while the self-test runs they belong to it (a firmware that streams statistics in normal
 * operation can lend its own states and re-initialise them afterwards, so the self-test costs
 * only sizeof(tg8a_selftest_t) more RAM).
 *
 * One call per sample: tg8a_selftest_add(&st, rate, temp) is the firmware's whole per-sample work
 * (variance cascade, running statistics and the self-test state machine); the statistics can be
 * read at any time with the octave and runstats read-outs as usual.
 *
 * State machine: WARMUP (samples counted, not used: the sensor settles) -> MEASURING (every sample
 * goes into the statistics; saturated ones are counted and enter none) -> DONE (after duration_s
 * of measuring samples, or at tg8a_selftest_finish()). Durations are sample counts times tau0
 * (invalid and saturated samples count: they took their time slot). After DONE further samples are
 * refused with TG8A_E_STATE and change nothing. tg8a_selftest_evaluate() may be called in any
 * state (live progress); only a DONE run can pass. Stack (Cortex-M4F, -Os, -fstack-usage): the
 * evaluation (running-statistics read-out, then a noise read-off) needs about 1.9 KB, so call it
 * from the main loop, not an ISR; the per-sample call needs about 250 bytes.
 *
 * The checks, each with a bit in `checked` (enabled) and `failed`, and a reason code:
 *  - DURATION: enabled when duration_s > 0. Fails NOT_FINISHED while the run is not DONE, and
 *    BELOW_MIN when tg8a_selftest_finish() ended it before duration_s of samples.
 *  - BIAS: enabled when max_abs_bias > 0: |mean rate| (offset included) <= max_abs_bias.
 *  - ARW: enabled when max_arw > 0. N = sigma(tau) sqrt(tau) from the P-phase Allan deviation at
 *    the octave whose tau is nearest to arw_tau (log scale; default 1 s, the IEEE read-off point,
 *    clipped to the levels that exist). The verdict is guard-banded: the unit passes only if the
 *    upper end of the octave module's 68 % interval, ci_hi sqrt(tau), is <= max_arw, so a unit
 *    whose ARW is at the limit fails with about 84 % probability and one that passes is below the
 *    limit with at least that one-sided confidence. Choose arw_tau inside the white-noise region
 *    and long enough runs: the interval's relative half-width is about 1 / sqrt(2 T / arw_tau)
 *    for a run of T seconds (e.g. 9 % for T = 60 s, arw_tau = 1 s).
 *  - BIAS_INSTABILITY: enabled when max_bias_instability > 0. The IEEE read-off of B over the
 *    octave curve (tg8a_noise_readoff): when the flat region is observed, value + uncertainty
 *    must be <= the limit; when it is not (typical for short runs), the curve's upper bound on B
 *    must be, which is a conservative test. Fails NO_DATA without any octave point.
 *  - TEMPERATURE: enabled when temp_min < temp_max (deg C): every temperature seen while measuring
 *    must lie in [temp_min, temp_max]; BELOW_MIN, ABOVE_MAX or OUTSIDE (both), NO_DATA without a
 *    temperature.
 *  - INVALID: enabled when max_invalid_fraction > 0: samples reported invalid
 *    (tg8a_selftest_add_invalid) / all measuring samples <= the fraction. To allow none, use a
 *    fraction below 1 / (samples of the run), e.g. 1e-12.
 *  - SATURATION: samples with rate <= sat_low or >= sat_high are saturated when sat_low < sat_high;
 *    the check is enabled then unless max_saturated == UINT32_MAX: at most max_saturated of them
 *    (0 = none allowed).
 *  - FRAME_ERRORS: frame plus counter errors reported with tg8a_selftest_report_errors() while
 *    measuring must be <= max_frame_errors (0 = none allowed, the strict default);
 *    UINT32_MAX disables the check.
 * A check whose statistic overflowed fails with OVERFLOW; one that has no data fails with NO_DATA.
 */
#ifndef TG8A_SELFTEST_H
#define TG8A_SELFTEST_H

#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** States of a run. */
typedef enum {
    TG8A_ST_WARMUP = 0,    /**< samples are counted and discarded */
    TG8A_ST_MEASURING = 1, /**< samples go into the statistics */
    TG8A_ST_DONE = 2       /**< the run is over; the verdict is final */
} tg8a_selftest_state_t;

/** The checks: bit (1u << check) in tg8a_selftest_result_t.checked / .failed. */
typedef enum {
    TG8A_ST_CHECK_DURATION = 0,
    TG8A_ST_CHECK_BIAS = 1,
    TG8A_ST_CHECK_ARW = 2,
    TG8A_ST_CHECK_BIAS_INSTABILITY = 3,
    TG8A_ST_CHECK_TEMPERATURE = 4,
    TG8A_ST_CHECK_INVALID = 5,
    TG8A_ST_CHECK_SATURATION = 6,
    TG8A_ST_CHECK_FRAME_ERRORS = 7
} tg8a_selftest_check_t;

/** Number of checks. */
#define TG8A_ST_N_CHECKS 8

/** Why a check failed (TG8A_ST_REASON_NONE: passed or disabled). */
typedef enum {
    TG8A_ST_REASON_NONE = 0,
    TG8A_ST_REASON_ABOVE_MAX = 1,    /**< the value exceeds the limit */
    TG8A_ST_REASON_BELOW_MIN = 2,    /**< below the lower limit (temperature, duration) */
    TG8A_ST_REASON_OUTSIDE = 3,      /**< both below and above (temperature range) */
    TG8A_ST_REASON_NO_DATA = 4,      /**< nothing to evaluate the check on */
    TG8A_ST_REASON_OVERFLOW = 5,     /**< the statistic behind the check overflowed */
    TG8A_ST_REASON_NOT_FINISHED = 6  /**< the run has not reached DONE */
} tg8a_selftest_reason_t;

/** How the bias instability value was obtained. */
typedef enum {
    TG8A_ST_BI_NONE = 0,     /**< not computed (no octave point) */
    TG8A_ST_BI_OBSERVED = 1, /**< the flat region was observed: value +- unc */
    TG8A_ST_BI_BOUND = 2     /**< not observed: value is the curve's upper bound, unc 0 */
} tg8a_selftest_bi_kind_t;

/**
 * Configuration and limits. A zeroed struct (or NULL) means: scale 1, offset 0, tau0 1 s,
 * temperature 1 deg C per count, no warm-up, no automatic end, every limit disabled except
 * FRAME_ERRORS (none allowed). Each field says what its zero means.
 */
typedef struct {
    double scale;       /**< rate units per count (0 = 1) */
    double offset;      /**< units added to the bias (0 = none) */
    double tau0;        /**< sampling interval, s (0 = 1) */
    double temp_scale;  /**< deg C per temperature count (0 = 1) */
    double temp_offset; /**< deg C (0 = none) */
    double warmup_s;    /**< discarded at the start, s (0 = no warm-up) */
    double duration_s;  /**< measuring time, s: the run ends by itself after it and DURATION
                             checks it was reached (0 = ends only at finish; check disabled) */
    double max_abs_bias;         /**< units (0 = BIAS disabled) */
    double max_arw;              /**< units * sqrt(s) (0 = ARW disabled) */
    double arw_tau;              /**< s, where N is read (0 = 1 s) */
    double max_bias_instability; /**< units (0 = BIAS_INSTABILITY disabled) */
    double temp_min;             /**< deg C; TEMPERATURE is enabled when temp_min < temp_max */
    double temp_max;             /**< deg C */
    double max_invalid_fraction; /**< 0..1 (0 = INVALID disabled) */
    uint32_t max_frame_errors;   /**< frame + counter errors allowed (0 = none; UINT32_MAX off) */
    int32_t sat_low;             /**< rate counts <= sat_low are saturated (if sat_low < sat_high) */
    int32_t sat_high;            /**< rate counts >= sat_high are saturated */
    uint32_t max_saturated;      /**< saturated samples allowed (0 = none; UINT32_MAX off) */
} tg8a_selftest_cfg_t;

/** State (caller-owned; fields private). */
typedef struct {
    tg8a_selftest_cfg_t cfg;
    tg8a_oct_t *oct;           /* lent by the caller */
    tg8a_rs_t *rs;             /* lent by the caller */
    uint64_t warmup_n;         /* warm-up length in samples */
    uint64_t duration_n;       /* measuring length in samples (0: until finish) */
    uint64_t n_warmup;         /* samples discarded so far */
    uint64_t n_meas;           /* samples while measuring (valid + invalid + saturated) */
    uint64_t n_invalid;        /* reported invalid while measuring */
    uint64_t n_saturated;      /* saturated while measuring */
    uint32_t frame_errors;     /* reported while measuring (saturating) */
    uint32_t counter_errors;
    uint32_t state;            /* tg8a_selftest_state_t */
    uint32_t magic;
} tg8a_selftest_t;

/** Bytes of the serial number in the record (ASCII 0x20..0x7E, NUL-padded). */
#define TG8A_ST_SERIAL_BYTES 24u
/** Bytes of the limits' hash in the record (a SHA-256). */
#define TG8A_ST_LIMITS_HASH_BYTES 32u

/** The verdict and everything measured. */
typedef struct {
    tg8a_selftest_state_t state; /**< state when evaluated */
    bool passed;        /**< DONE and no enabled check failed */
    uint32_t checked;   /**< bit per enabled check */
    uint32_t failed;    /**< bit per failed check */
    uint8_t reason[TG8A_ST_N_CHECKS]; /**< tg8a_selftest_reason_t per check */
    uint64_t n_samples;   /**< samples while measuring (all kinds) */
    uint64_t n_valid;     /**< of them in the statistics */
    uint64_t n_invalid;   /**< reported invalid */
    uint64_t n_saturated; /**< saturated */
    uint64_t n_warmup;    /**< discarded in the warm-up */
    uint64_t n_temp;      /**< samples with a temperature */
    uint32_t frame_errors;   /**< reported frame errors */
    uint32_t counter_errors; /**< reported counter (lost frame) errors */
    double duration_s;       /**< n_samples * tau0 */
    double invalid_fraction; /**< n_invalid / n_samples (0 without samples) */
    double bias;             /**< mean rate, units */
    double bias_std;         /**< standard deviation of the rate, units (NaN below 2 samples) */
    double arw;              /**< N, units * sqrt(s) (0 without data) */
    double arw_lo;           /**< lower end of its 68 % interval */
    double arw_hi;           /**< upper end (what the ARW check compares) */
    double arw_tau;          /**< tau where N was read, s */
    tg8a_selftest_bi_kind_t bi_kind; /**< how bias_instability was obtained */
    double bias_instability;     /**< units (see bi_kind) */
    double bias_instability_unc; /**< its uncertainty (0 for a bound) */
    double temp_min;   /**< deg C (0 without temperature) */
    double temp_max;   /**< deg C */
    double temp_mean;  /**< deg C */
    double limit_lo[TG8A_ST_N_CHECKS]; /**< lower limits applied (duration_s, temp_min), else 0 */
    double limit_hi[TG8A_ST_N_CHECKS]; /**< upper limits applied (0 for disabled checks) */
    /* Identity (record version 2): which unit, tested against which limits. The evaluation
     * clears them; tg8a_selftest_identify() sets them before the record is serialised. */
    uint8_t serial[TG8A_ST_SERIAL_BYTES];       /**< the unit's serial number, ASCII, NUL-padded */
    uint8_t limits_hash[TG8A_ST_LIMITS_HASH_BYTES]; /**< SHA-256 of the limits' text (0: none) */
    uint32_t version; /**< record version read back (1 or 2); 0 from the evaluation. Serialising
                           writes version 1 again for 1, so an old record round-trips byte for
                           byte, and the current version otherwise */
} tg8a_selftest_result_t;

/**
 * Serialised record, version 2: TG8A_ST_RECORD_BYTES bytes, little-endian, doubles as IEEE-754
 * binary64 bit patterns (no precision is lost; NaN travels as NaN). Version 1 (324 bytes, written
 * by earlier firmware) is bytes 0..319 of the same layout followed by its CRC; it is still read,
 * with an empty serial number and a zero hash.
 *
 *     offset  size  field
 *       0      4    magic "T8ST" (0x54 0x38 0x53 0x54)
 *       4      2    version (1)
 *       6      2    length of the whole record, CRC included (324)
 *       8      1    state          9  1  passed (0/1)     10  2  reserved (0)
 *      12      4    checked        16  4  failed
 *      20      8    reason[0..7], one byte each
 *      28      4    frame_errors   32  4  counter_errors  36  4  bi_kind
 *      40     48    n_samples, n_valid, n_invalid, n_saturated, n_warmup, n_temp (u64 each)
 *      88    104    duration_s, invalid_fraction, bias, bias_std, arw, arw_lo, arw_hi, arw_tau,
 *                   bias_instability, bias_instability_unc, temp_min, temp_max, temp_mean
 *     192     64    limit_lo[0..7]
 *     256     64    limit_hi[0..7]
 *     320     24    serial number (ASCII, NUL-padded)                       (version 2)
 *     344     32    limits hash (SHA-256 of the limits file's text)         (version 2)
 *     376      4    CRC-32 (tg8a_crc32) of bytes 0..375 (version 1: at 320, of bytes 0..319)
 */
#define TG8A_ST_RECORD_BYTES 380u
/** Bytes of a version-1 record. */
#define TG8A_ST_RECORD_V1_BYTES 324u
/** Version written by tg8a_selftest_serialize(); versions 1 and 2 are read back. */
#define TG8A_ST_RECORD_VERSION 2u

/**
 * \brief Configures the run, initialises and resets the lent octave and runstats states, and
 *        enters WARMUP (MEASURING if warmup_s is 0).
 * \return TG8A_OK; TG8A_E_NULL; TG8A_E_ARG for a negative or non-finite value, a limit or
 *         duration that cannot be represented in samples, arw_tau < 0, or
 *         max_invalid_fraction > 1.
 */
tg8a_status_t tg8a_selftest_init(tg8a_selftest_t *st, const tg8a_selftest_cfg_t *cfg,
                                 tg8a_oct_t *oct, tg8a_rs_t *rs);

/** \brief Starts over (WARMUP), resetting the lent states; keeps the configuration. */
tg8a_status_t tg8a_selftest_reset(tg8a_selftest_t *st);

/**
 * \brief The per-sample call: rate and temperature counts into the state machine and, while
 *        measuring, into the octave cascade and the running statistics.
 * \return TG8A_OK; TG8A_REJECTED for a saturated sample (counted, in no statistic);
 *         TG8A_E_OVERFLOW if a statistic could not take the sample (the evaluation reports it);
 *         TG8A_E_STATE after DONE (the sample is ignored); TG8A_E_NULL.
 */
tg8a_status_t tg8a_selftest_add(tg8a_selftest_t *st, int32_t rate, int32_t temp);

/** \brief As tg8a_selftest_add() for a sensor without a temperature reading. */
tg8a_status_t tg8a_selftest_add_rate(tg8a_selftest_t *st, int32_t rate);

/**
 * \brief n samples from buffers (a DMA block); temp may be NULL. Stops at DONE.
 * \return TG8A_OK; TG8A_REJECTED if any was saturated; TG8A_E_OVERFLOW; TG8A_E_STATE if samples
 *         arrived after DONE (the ones before were used).
 */
tg8a_status_t tg8a_selftest_add_block(tg8a_selftest_t *st, const int32_t *rate,
                                      const int32_t *temp, size_t n);

/** \brief One invalid sample (flagged by the sensor, NaN): counted, enters no statistic. */
tg8a_status_t tg8a_selftest_add_invalid(tg8a_selftest_t *st);

/**
 * \brief A discontinuity in the sample stream (lost frames, a reconnect): while measuring, ends
 *        the segment of the lent octave cascade so that no difference spans it. Counts nothing:
 *        report the lost frames with tg8a_selftest_report_errors().
 * \return TG8A_OK (also during the warm-up, where it has nothing to do), TG8A_E_NULL,
 *         TG8A_E_STATE for an uninitialised or finished self-test.
 */
tg8a_status_t tg8a_selftest_gap(tg8a_selftest_t *st);

/**
 * \brief Reports frame (CRC, framing) and counter (lost frames) errors seen by the caller. Counted
 *        while measuring (saturating at UINT32_MAX); ignored in the warm-up.
 * \return TG8A_OK, TG8A_E_STATE after DONE, TG8A_E_NULL.
 */
tg8a_status_t tg8a_selftest_report_errors(tg8a_selftest_t *st, uint32_t frame_errors,
                                          uint32_t counter_errors);

/** \brief Ends the run now (DONE), e.g. when the station stops or a log file ends. */
tg8a_status_t tg8a_selftest_finish(tg8a_selftest_t *st);

/** \brief Current state. */
tg8a_status_t tg8a_selftest_state(const tg8a_selftest_t *st, tg8a_selftest_state_t *state);

/**
 * \brief Evaluates every check on the data so far and fills the result.
 * \return TG8A_OK (also for a failing unit: see out->passed); TG8A_E_NULL; TG8A_E_STATE.
 */
tg8a_status_t tg8a_selftest_evaluate(const tg8a_selftest_t *st, tg8a_selftest_result_t *out);

/**
 * \brief Sets the identity of a result before it is serialised: the unit's serial number (n
 *        bytes, at most TG8A_ST_SERIAL_BYTES, printable ASCII) and the limits' SHA-256 (NULL:
 *        zeros). A firmware knows both (its serial from its OTP, the hash of the limits it was
 *        built with), so a record read back from the sensor says which unit and which limits.
 * \return TG8A_OK; TG8A_E_NULL (res, or serial with n > 0); TG8A_E_ARG for a serial that is too
 *         long or not printable ASCII (res unchanged).
 */
tg8a_status_t tg8a_selftest_identify(tg8a_selftest_result_t *res, const char *serial, size_t n,
                                     const uint8_t *limits_hash);

/**
 * \brief Writes the record (layout above) into buf: version 2, or version 1 again for a result
 *        read from a version-1 record (res->version == 1).
 * \return TG8A_OK with *len = TG8A_ST_RECORD_BYTES (TG8A_ST_RECORD_V1_BYTES for version 1);
 *         TG8A_E_SIZE if cap is smaller (nothing written); TG8A_E_NULL.
 */
tg8a_status_t tg8a_selftest_serialize(const tg8a_selftest_result_t *res, uint8_t *buf, size_t cap,
                                      size_t *len);

/**
 * \brief Reads a record back. Each kind of damage has its own error, checked in this order:
 * \return TG8A_OK; TG8A_E_NULL; TG8A_E_FORMAT: bad magic (not a self-test record), or a field
 *         out of range behind a valid CRC (also a serial number with a byte outside 0x20..0x7E
 *         before its NUL padding); TG8A_E_VERSION: a version this library does not read (1, 2);
 *         TG8A_E_SIZE: len shorter than the header, or the length field not matching the
 *         version's size or len (truncated or padded); TG8A_E_CRC: the checksum does not match.
 *         On error *out is not modified.
 */
tg8a_status_t tg8a_selftest_deserialize(const uint8_t *buf, size_t len,
                                        tg8a_selftest_result_t *out);

#ifdef __cplusplus
}
#endif

#endif /* TG8A_SELFTEST_H */
