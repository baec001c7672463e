/* Self-test limits files for `tg8a selftest --limits FILE`: "key = value" lines, '#' starts a
 * comment, blank lines are skipped. Keys (rates in the input's rate unit u, times in s,
 * temperatures in degC):
 *
 *   duration_min_s        measuring time the run needs (> 0); the run ends after it
 *   warmup_s              samples discarded first (>= 0)
 *   bias_abs_max          |mean rate| <= this, u (> 0)
 *   arw_max               angle random walk N (upper end of its 68 % interval at tau = 1 s)
 *                         <= this, u*sqrt(s) (> 0)
 *   bias_instability_max  bias instability B (read-off, or its bound) <= this, u (> 0)
 *   temp_min, temp_max    every temperature within [temp_min, temp_max] (both or neither,
 *                         temp_min < temp_max)
 *   invalid_fraction_max  invalid samples / measured samples <= this (0..1; 0: none allowed)
 *   frame_errors_max      CRC errors + lost frames <= this (a whole number; "off": no check)
 *
 * A key that is absent disables its check, except frame_errors_max, whose absence means none
 * allowed (the library's strict default). An unknown key, a repeated key, a bad value, a value
 * the library's self-test rejects or a line without '=' is an error naming the file and the line.
 */
#ifndef HOST_SELFTEST_ST_LIMITS_H
#define HOST_SELFTEST_ST_LIMITS_H

#include <stddef.h>
#include <stdio.h>

#include "tg8a_selftest.h"

typedef enum {
    LIM_DURATION_MIN_S = 0,
    LIM_WARMUP_S,
    LIM_BIAS_ABS_MAX,
    LIM_ARW_MAX,
    LIM_BIAS_INSTABILITY_MAX,
    LIM_TEMP_MIN,
    LIM_TEMP_MAX,
    LIM_INVALID_FRACTION_MAX,
    LIM_FRAME_ERRORS_MAX,
    LIM_N_KEYS
} lim_key_t;

/** The key names, in lim_key_t order. */
extern const char *const lim_key_name[LIM_N_KEYS];

/** The fastest sample rate `tg8a selftest` takes (its --rate bound). The limits parser checks
 *  every key with the library's own configuration check at this rate, where the durations are
 *  the most samples, so limits that pass here pass at any slower rate. */
#define LIM_RATE_MAX_HZ 1e7

typedef struct {
    tg8a_selftest_cfg_t cfg; /* the limits; scale, tau0 and the temperature scale left 0 */
    unsigned line[LIM_N_KEYS]; /* line of each key given, 0 if absent */
    char name[256];          /* the file's name, for messages */
} lim_t;

/**
 * \brief Parses limits from an open stream; name is used in messages. A value the library's
 *        self-test would reject (tg8a_selftest_init at LIM_RATE_MAX_HZ) is an error naming the
 *        file, the line and the key, like a malformed one. Returns 0 or -1 (msg).
 */
int lim_parse(FILE *f, const char *name, lim_t *out, char *msg, size_t msglen);

/**
 * \brief Checks the limits with the library's own configuration check at the sampling interval
 *        tau0 (s): each key alone, so that a rejection names its file, line and key, then all
 *        together. Returns 0, or -1 with a message.
 */
int lim_check(const lim_t *l, double tau0, char *msg, size_t msglen);

/** \brief Opens and parses a limits file. Returns 0 or -1 (msg names the file). */
int lim_load(const char *path, lim_t *out, char *msg, size_t msglen);

#endif
