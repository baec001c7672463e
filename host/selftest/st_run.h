/* One production self-test run on the host (`tg8a selftest`): samples from a log, a capture, a
 * text or binary record or a live port go into the library's own self-test (tg8a_selftest), which
 * drives its own octave cascade and running statistics, exactly as on the sensor's MCU.
 *
 * Counts: integer inputs (LMP raw codes, logs of them, i16le/i32le) enter as they are, at the
 * input's scale. Float inputs (calibrated frames, text, f32le/f64le) have no counts: they are
 * rounded to a fixed resolution (default ST_RUN_RES units, --resolution), around zero, in one
 * pass (a live port cannot be read twice); a value beyond the int32 range of counts is counted
 * invalid. Float temperatures are rounded to ST_RUN_TEMP_RES degC.
 *
 * Errors the library counts: a gap (lost frames by the sample counter, a log's gap marker, a
 * damaged region) reports its missing samples as counter errors and ends the segment of the
 * cascade (the self-test has no gap call of its own, so the runner ends the segment on the
 * cascade it lent); CRC errors of the frame decoder are reported as frame errors when they
 * happen. The library ignores both during the warm-up.
 */
#ifndef HOST_SELFTEST_ST_RUN_H
#define HOST_SELFTEST_ST_RUN_H

#include <stddef.h>
#include <stdint.h>

#include "selftest/st_limits.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_selftest.h"

/** Default resolution of float rate inputs: 2^-20 units (about 1e-6 deg/s) per count. */
#define ST_RUN_RES 0x1p-20
/** Resolution of float temperatures, degC per count. */
#define ST_RUN_TEMP_RES 0x1p-16

typedef struct {
    tg8a_selftest_t st;
    tg8a_oct_t oct; /* lent to the self-test */
    tg8a_rs_t rs;   /* lent to the self-test */
    int integer;       /* rate values are integer codes */
    int temp_integer;  /* temperature values are integer codes */
    double scale;      /* units per input value (before rounding) */
    double temp_scale; /* degC per input temperature value */
    double res;        /* units per count (integer input: = scale) */
    double temp_res;   /* degC per temperature count */
    uint64_t n_range;  /* float samples beyond the count range (counted invalid) */
    uint64_t crc_errors, lost; /* every error seen (the library counts those while measuring) */
    uint64_t n_in;     /* samples given to the run (all kinds) */
} st_run_t;

/**
 * \brief Configures a run: the limits, tau0, and how the input's values become counts.
 *        resolution 0: ST_RUN_RES for float inputs. Returns 0, or -1 with a message.
 */
int st_run_init(st_run_t *r, const lim_t *lim, double tau0, int integer, double scale,
                int temp_integer, double temp_scale, double resolution, char *msg,
                size_t msglen);

/** \brief One sample (has_temp: temp is valid). Returns 1 once the run is DONE, else 0. */
int st_run_sample(st_run_t *r, double value, int has_temp, double temp);

/** \brief One invalid sample. Returns 1 once the run is DONE. */
int st_run_invalid(st_run_t *r);

/** \brief missing samples lost before the next one (0: unknown, still an error). */
void st_run_gap(st_run_t *r, uint64_t missing);

/** \brief CRC (frame) errors seen since the last call. */
void st_run_frame_errors(st_run_t *r, uint64_t n);

/** \brief 1 once the run is DONE. */
int st_run_done(const st_run_t *r);

/** \brief Ends the run (if not DONE yet) and evaluates it. Returns 0, or -1 with a message. */
int st_run_finish(st_run_t *r, tg8a_selftest_result_t *res, char *msg, size_t msglen);

/**
 * \brief The quantization warning of a float input: 1 and a message when rounding to the
 *        resolution (noise res/sqrt(12)) exceeds 1e-3 of the tau0 deviation.
 */
int st_run_quant_warning(const st_run_t *r, char *buf, size_t len);

#endif
