/* Output of `tg8a selftest`: the table and the JSON object; see report_selftest.h. */
#include "report/report_selftest.h"

#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "base/json.h"
#include "selftest/st_names.h"

static void measured_text(const tg8a_selftest_result_t *r, int c, const char *u, char *b, size_t n)
{
    switch (c) {
    case TG8A_ST_CHECK_DURATION:
        snprintf(b, n, "%.6g s (%" PRIu64 " samples)", r->duration_s, r->n_samples);
        break;
    case TG8A_ST_CHECK_BIAS:
        snprintf(b, n, "%.6g %s (std %.4g)", r->bias, u, r->bias_std);
        break;
    case TG8A_ST_CHECK_ARW:
        if (r->arw_hi > 0.0) {
            snprintf(b, n, "%.5g [%.5g, %.5g] at %.4g s", r->arw, r->arw_lo, r->arw_hi,
                     r->arw_tau);
        } else {
            snprintf(b, n, "-");
        }
        break;
    case TG8A_ST_CHECK_BIAS_INSTABILITY:
        if (r->bi_kind == TG8A_ST_BI_OBSERVED) {
            snprintf(b, n, "%.5g +- %.3g", r->bias_instability, r->bias_instability_unc);
        } else if (r->bi_kind == TG8A_ST_BI_BOUND) {
            snprintf(b, n, "<= %.5g (bound, not observed)", r->bias_instability);
        } else {
            snprintf(b, n, "-");
        }
        break;
    case TG8A_ST_CHECK_TEMPERATURE:
        if (r->n_temp > 0) {
            snprintf(b, n, "%.5g .. %.5g degC", r->temp_min, r->temp_max);
        } else {
            snprintf(b, n, "no temperature");
        }
        break;
    case TG8A_ST_CHECK_INVALID:
        snprintf(b, n, "%" PRIu64 " of %" PRIu64 " (%.3g)", r->n_invalid, r->n_samples,
                 r->invalid_fraction);
        break;
    case TG8A_ST_CHECK_SATURATION:
        snprintf(b, n, "%" PRIu64, r->n_saturated);
        break;
    default:
        snprintf(b, n, "%" PRIu64 " (%" PRIu32 " CRC, %" PRIu32 " lost)",
                 (uint64_t)r->frame_errors + r->counter_errors, r->frame_errors,
                 r->counter_errors);
    }
}

static void limit_text(const tg8a_selftest_result_t *r, int c, char *b, size_t n)
{
    if (!(r->checked & (1u << c))) {
        snprintf(b, n, "-");
        return;
    }
    switch (c) {
    case TG8A_ST_CHECK_DURATION: snprintf(b, n, ">= %.6g s", r->limit_lo[c]); break;
    case TG8A_ST_CHECK_BIAS: snprintf(b, n, "|bias| <= %.6g", r->limit_hi[c]); break;
    case TG8A_ST_CHECK_ARW: snprintf(b, n, "upper <= %.6g", r->limit_hi[c]); break;
    case TG8A_ST_CHECK_TEMPERATURE:
        snprintf(b, n, "[%.6g, %.6g] degC", r->limit_lo[c], r->limit_hi[c]);
        break;
    case TG8A_ST_CHECK_INVALID:
        if (r->limit_hi[c] < 1e-200) {
            snprintf(b, n, "none");
        } else {
            snprintf(b, n, "<= %.6g", r->limit_hi[c]);
        }
        break;
    default: snprintf(b, n, "<= %.6g", r->limit_hi[c]); break;
    }
}

void report_selftest_table(FILE *f, const report_selftest_input_t *in, const char *limits,
                           const tg8a_selftest_result_t *r)
{
    fprintf(f, "input       %s (%s, %.10g Hz, %s)\n", in->name, in->format, in->rate_hz, in->unit);
    fprintf(f, "limits      %s\n", limits);
    fprintf(f, "run         %s: %" PRIu64 " samples measured (%" PRIu64 " valid) after %" PRIu64
               " warm-up samples\n",
            st_state_name(r->state), r->n_samples, r->n_valid, r->n_warmup);
    fprintf(f, "\n%-17s %-40s %-24s %s\n", "check", "measured", "limit", "result");
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        char m[96], l[64], res[48];
        measured_text(r, c, in->unit, m, sizeof m);
        limit_text(r, c, l, sizeof l);
        if (!(r->checked & (1u << c))) {
            snprintf(res, sizeof res, "off");
        } else if (r->failed & (1u << c)) {
            snprintf(res, sizeof res, "FAIL (%s)", st_reason_name(r->reason[c]));
        } else {
            snprintf(res, sizeof res, "PASS");
        }
        fprintf(f, "%-17s %-40s %-24s %s\n", st_check_name[c], m, l, res);
    }
    fprintf(f, "\nverdict     %s", r->passed ? "PASS" : "FAIL");
    if (!r->passed) {
        int first = 1;
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            if (r->failed & (1u << c)) {
                fprintf(f, "%s%s", first ? ": " : ", ", st_check_name[c]);
                first = 0;
            }
        }
        if (first && r->state != TG8A_ST_DONE) {
            fputs(": the run did not finish", f);
        }
    }
    fputc('\n', f);
}

/* Members of the record's doubles, in the order of the record. */
static void json_doubles(json_t *j, const char *const *names, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        json_key_number(j, names[i], v[i]);
    }
}

static void json_limits(json_t *j, const char *key, const double *v)
{
    json_key(j, key);
    json_array(j, JSON_INLINE);
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        json_number(j, v[c]);
    }
    json_end(j);
}

void report_selftest_json(FILE *f, const report_selftest_input_t *in, const char *limits,
                          const tg8a_selftest_result_t *r0)
{
    uint8_t rec[TG8A_ST_RECORD_BYTES];
    size_t len = 0;
    tg8a_selftest_result_t r;
    /* the record's fields as a station reads them: serialised, then parsed back */
    if (tg8a_selftest_serialize(r0, rec, sizeof rec, &len) != TG8A_OK ||
        tg8a_selftest_deserialize(rec, len, &r) != TG8A_OK) {
        r = *r0;
        len = 0;
    }
    json_t jw, *j = &jw;
    json_init(j, f);
    json_object(j, JSON_BLOCK);
    json_key_string(j, "input", in->name);
    json_key_string(j, "format", in->format);
    json_key_number(j, "rate_hz", in->rate_hz);
    json_key_string(j, "unit", in->unit);
    json_key_string(j, "limits", limits);
    json_key_string(j, "verdict", r.passed ? "pass" : "fail");
    json_key_bool(j, "passed", r.passed);
    json_key(j, "checks");
    json_array(j, JSON_BLOCK);
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        int on = (r.checked >> c) & 1u, bad = (r.failed >> c) & 1u;
        json_object(j, JSON_INLINE);
        json_key_string(j, "name", st_check_name[c]);
        json_key_bool(j, "enabled", on);
        json_key_string(j, "result", !on ? "off" : bad ? "fail" : "pass");
        json_key_string(j, "reason", st_reason_name(r.reason[c]));
        json_key_number(j, "value", st_check_value(&r, c));
        json_key_number(j, "limit_lo", r.limit_lo[c]);
        json_key_number(j, "limit_hi", r.limit_hi[c]);
        json_end(j);
    }
    json_end(j);
    json_key(j, "record");
    json_object(j, JSON_INLINE);
    json_key_string(j, "state", st_state_name(r.state));
    json_key_bool(j, "passed", r.passed);
    json_key_uint(j, "checked", r.checked);
    json_key_uint(j, "failed", r.failed);
    json_key(j, "reason");
    json_array(j, JSON_INLINE);
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        json_uint(j, r.reason[c]);
    }
    json_end(j);
    json_key_uint(j, "n_samples", r.n_samples);
    json_key_uint(j, "n_valid", r.n_valid);
    json_key_uint(j, "n_invalid", r.n_invalid);
    json_key_uint(j, "n_saturated", r.n_saturated);
    json_key_uint(j, "n_warmup", r.n_warmup);
    json_key_uint(j, "n_temp", r.n_temp);
    json_key_uint(j, "frame_errors", r.frame_errors);
    json_key_uint(j, "counter_errors", r.counter_errors);
    static const char *const dn[] = {"duration_s", "invalid_fraction", "bias", "bias_std",
                                     "arw", "arw_lo", "arw_hi", "arw_tau"};
    const double dv[] = {r.duration_s, r.invalid_fraction, r.bias, r.bias_std,
                         r.arw, r.arw_lo, r.arw_hi, r.arw_tau};
    json_doubles(j, dn, dv, sizeof dn / sizeof dn[0]);
    json_key_string(j, "bi_kind",
                    r.bi_kind == TG8A_ST_BI_OBSERVED ? "observed"
                    : r.bi_kind == TG8A_ST_BI_BOUND  ? "bound"
                                                     : "none");
    static const char *const dn2[] = {"bias_instability", "bias_instability_unc", "temp_min",
                                      "temp_max", "temp_mean"};
    const double dv2[] = {r.bias_instability, r.bias_instability_unc, r.temp_min, r.temp_max,
                          r.temp_mean};
    json_doubles(j, dn2, dv2, sizeof dn2 / sizeof dn2[0]);
    json_limits(j, "limit_lo", r.limit_lo);
    json_limits(j, "limit_hi", r.limit_hi);
    /* record version 2: the unit's identity (empty unless the station gave it) */
    char serial[TG8A_ST_SERIAL_BYTES + 1], lh[2 * TG8A_ST_LIMITS_HASH_BYTES + 1];
    memcpy(serial, r.serial, TG8A_ST_SERIAL_BYTES);
    serial[TG8A_ST_SERIAL_BYTES] = '\0';
    for (size_t i = 0; i < TG8A_ST_LIMITS_HASH_BYTES; i++) {
        snprintf(lh + 2 * i, 3, "%02x", r.limits_hash[i]);
    }
    json_key_string(j, "serial", serial);
    json_key_string(j, "limits_sha256", lh);
    json_key_uint(j, "version", r.version != 0u ? r.version : TG8A_ST_RECORD_VERSION);
    json_end(j);
    char hex[2 * TG8A_ST_RECORD_BYTES + 1];
    for (size_t i = 0; i < len; i++) {
        snprintf(hex + 2 * i, 3, "%02x", rec[i]);
    }
    hex[2 * len] = '\0';
    json_key_string(j, "record_hex", hex);
    json_key_uint(j, "record_bytes", len);
    if (len >= 4) {
        char crc[16];
        uint32_t v = (uint32_t)rec[len - 4] | (uint32_t)rec[len - 3] << 8 |
                     (uint32_t)rec[len - 2] << 16 | (uint32_t)rec[len - 1] << 24;
        snprintf(crc, sizeof crc, "0x%08" PRIx32, v);
        json_key_string(j, "record_crc32", crc);
    }
    json_end(j);
    fputc('\n', f);
}
