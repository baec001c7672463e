/* The names a self-test result goes by outside the library (table, JSON, database columns, the
 * quality report) and the measured value of each check: one place, so that the report of one
 * run and the database's history of a line can never name or value a check differently.
 */
#ifndef HOST_SELFTEST_ST_NAMES_H
#define HOST_SELFTEST_ST_NAMES_H

#include <stdint.h>

#include "tg8a_selftest.h"

/** Name of each check, in TG8A_ST_CHECK_* order ("duration", "bias", ...). */
extern const char *const st_check_name[TG8A_ST_N_CHECKS];

/** \brief The name of a TG8A_ST_REASON_* value ("above_max", ...; "unknown" for others). */
const char *st_reason_name(int64_t reason);

/** \brief The name of a self-test state ("warmup", "measuring", "done"). */
const char *st_state_name(tg8a_selftest_state_t s);

/**
 * \brief The measured value of check c: the number compared with its limit (for ARW the upper
 *        end of its interval, for bias instability value + uncertainty), NaN if none.
 */
double st_check_value(const tg8a_selftest_result_t *r, int c);

#endif
