/* Names and measured values of the self-test's checks; see st_names.h. */
#include "selftest/st_names.h"

#include <math.h>

const char *const st_check_name[TG8A_ST_N_CHECKS] = {
    "duration", "bias", "arw", "bias_instability", "temperature", "invalid", "saturation",
    "frame_errors"};

const char *st_reason_name(int64_t r)
{
    switch (r) {
    case TG8A_ST_REASON_NONE: return "none";
    case TG8A_ST_REASON_ABOVE_MAX: return "above_max";
    case TG8A_ST_REASON_BELOW_MIN: return "below_min";
    case TG8A_ST_REASON_OUTSIDE: return "outside";
    case TG8A_ST_REASON_NO_DATA: return "no_data";
    case TG8A_ST_REASON_OVERFLOW: return "overflow";
    case TG8A_ST_REASON_NOT_FINISHED: return "not_finished";
    default: return "unknown";
    }
}

const char *st_state_name(tg8a_selftest_state_t s)
{
    return s == TG8A_ST_WARMUP ? "warmup" : s == TG8A_ST_MEASURING ? "measuring" : "done";
}

double st_check_value(const tg8a_selftest_result_t *r, int c)
{
    switch (c) {
    case TG8A_ST_CHECK_DURATION: return r->duration_s;
    case TG8A_ST_CHECK_BIAS: return r->bias;
    case TG8A_ST_CHECK_ARW: return r->arw_hi;
    case TG8A_ST_CHECK_BIAS_INSTABILITY:
        return r->bi_kind == TG8A_ST_BI_NONE ? (double)NAN
                                             : r->bias_instability + r->bias_instability_unc;
    case TG8A_ST_CHECK_TEMPERATURE: return r->n_temp > 0 ? r->temp_mean : (double)NAN;
    case TG8A_ST_CHECK_INVALID: return r->invalid_fraction;
    case TG8A_ST_CHECK_SATURATION: return (double)r->n_saturated;
    default: return (double)r->frame_errors + (double)r->counter_errors;
    }
}
