/* Table, CSV and JSON writers; see report.h. */
#include "report/report.h"

#include <math.h>
#include <string.h>

#include "report/report_stats.h"
#include "stats/ci.h"

static const char *input_name(const an_opts_t *o)
{
    return (o->path == NULL || strcmp(o->path, "-") == 0) ? "stdin" : o->path;
}

static const char *res_mode_text(an_res_mode_t m)
{
    switch (m) {
    case AN_RES_EXACT:
        return "exact: integer input, counts as read";
    case AN_RES_AUTO:
        return "automatic: a power of two";
    default:
        return "given with --resolution";
    }
}

static const char *res_mode_key(an_res_mode_t m)
{
    switch (m) {
    case AN_RES_EXACT:
        return "exact";
    case AN_RES_AUTO:
        return "automatic";
    default:
        return "given";
    }
}

static const char *quantity_name(an_quantity_t q)
{
    return q == AN_ANGLE ? "angle" : "rate";
}

/* Where the rate, scale and unit came from, and the damage a log or capture showed. */
static void report_table_input(FILE *f, const an_data_t *d)
{
    fprintf(f, "format      %s%s\n", src_format_name(d->format),
            d->rate_from_input ? " (rate from the log header)" : "");
    fprintf(f, "unit        %s\n", d->unit);
    if (d->scale_from_input) {
        fprintf(f, "scale       %.6g %s per code (from the input)\n", d->scale, d->unit);
    }
    if (d->n_gaps > 0) {
        fprintf(f, "gaps        %llu (%llu samples missing)\n", (unsigned long long)d->n_gaps,
                (unsigned long long)d->n_missing);
    }
    if (d->have_stream_stats && (d->stream_stats.bad_frames > 0 ||
                                 d->stream_stats.log.corrupt_regions > 0)) {
        fprintf(f, "damage      %llu damaged frames (CRC), %llu damaged log regions\n",
                (unsigned long long)d->stream_stats.bad_frames,
                (unsigned long long)d->stream_stats.log.corrupt_regions);
    }
}

static void report_json_input(json_t *j, const an_data_t *d)
{
    json_key_string(j, "format", src_format_name(d->format));
    json_key_string(j, "unit", d->unit);
    json_key_bool(j, "rate_from_input", d->rate_from_input);
    json_key_uint(j, "n_gaps", d->n_gaps);
    json_same_line(j);
    json_key_uint(j, "n_missing", d->n_missing);
    if (d->have_stream_stats) {
        const stream_stats_t *st = &d->stream_stats;
        json_key(j, "input_errors");
        json_object(j, JSON_INLINE);
        json_key_uint(j, "crc_errors", st->bad_frames); /* damaged frames, not resync candidates */
        json_key_uint(j, "bytes_skipped", st->lmp.bytes_skipped);
        json_key_uint(j, "lost_samples", st->lost);
        json_key_uint(j, "damaged_regions", st->log.corrupt_regions);
        json_key_uint(j, "torn_bytes", st->log.torn_bytes);
        json_end(j);
    }
}

void report_table(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r)
{
    fprintf(f, "input       %s\n", input_name(o));
    fprintf(f, "quantity    %s\n", quantity_name(o->quantity));
    if (o->quantity == AN_ANGLE) {
        fprintf(f, "samples     %llu angle values, %llu rate samples\n",
                (unsigned long long)d->n_values, (unsigned long long)d->n_rate);
    } else {
        fprintf(f, "samples     %llu\n", (unsigned long long)d->n_values);
    }
    fprintf(f, "invalid     %llu\n", (unsigned long long)d->n_invalid);
    fprintf(f, "segments    %llu\n", (unsigned long long)d->n_segments);
    fprintf(f, "rate        %.10g Hz\n", o->rate_hz);
    fprintf(f, "tau0        %.10g s\n", o->tau0);
    fprintf(f, "resolution  %.6g per count (%s)\n", d->resolution, res_mode_text(d->res_mode));
    report_table_input(f, d);
    if (r->conf > 0.0) {
        fprintf(f, "confidence  %.4g %% (chi-squared; edf Greenhall & Riley, totdev SP 1065)\n",
                100.0 * r->conf);
    }
    fprintf(f, "\n%-9s %12s %14s %14s %12s %12s %12s %5s %10s\n", "statistic", "m", "tau_s",
            "value", "n_terms", "ci_lo", "ci_hi", "alpha", "edf");
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            const eng_point_t *p = &r->rows[s][j];
            char value[32], lo[32], hi[32];
            if (p->status == ENG_OK) {
                snprintf(value, sizeof value, "%.6g", p->dev);
            } else {
                snprintf(value, sizeof value, "%s", p->status == ENG_NODATA ? "-" : "overflow");
            }
            snprintf(lo, sizeof lo, isfinite(p->ci_lo) ? "%.6g" : "-", p->ci_lo);
            snprintf(hi, sizeof hi, isfinite(p->ci_hi) ? "%.6g" : "-", p->ci_hi);
            char alpha[16], edf[32];
            snprintf(alpha, sizeof alpha, isfinite(p->edf) ? "%d" : "-", p->alpha);
            snprintf(edf, sizeof edf, isfinite(p->edf) ? "%.5g" : "-", p->edf);
            fprintf(f, "%-9s %12llu %14.6g %14s %12llu %12s %12s %5s %10s\n", eng_stat_name(s),
                    (unsigned long long)p->m, p->tau, value, (unsigned long long)p->n_terms, lo,
                    hi, alpha, edf);
        }
    }
    report_stats_table(f, d);
    if (o->show_noise) {
        report_stats_table_noise(f, d);
    }
}

static void csv_num(FILE *f, double v, int ok)
{
    if (ok && isfinite(v)) {
        fprintf(f, "%.17g", v);
    }
}

void report_csv(FILE *f, const an_result_t *r)
{
    fputs(REPORT_CSV_HEADER "\n", f);
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            const eng_point_t *p = &r->rows[s][j];
            fprintf(f, "%s,%llu,%.17g,", eng_stat_name(s), (unsigned long long)p->m, p->tau);
            csv_num(f, p->dev, p->status == ENG_OK);
            fprintf(f, ",%llu,", (unsigned long long)p->n_terms);
            csv_num(f, p->ci_lo, p->status == ENG_OK);
            fputc(',', f);
            csv_num(f, p->ci_hi, p->status == ENG_OK);
            fputc('\n', f);
        }
    }
}

void report_json(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r)
{
    report_json_with(f, o, d, r, NULL, NULL);
}

/* A value, or null when there is none (ok == 0: no term, overflow). */
static void json_num_if(json_t *j, const char *key, double v, int ok)
{
    json_key(j, key);
    if (ok) {
        json_number(j, v);
    } else {
        json_null(j);
    }
}

void report_json_with(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r,
                      void (*extra)(json_t *j, const void *ctx), const void *ctx)
{
    json_t jw, *j = &jw;
    json_init(j, f);
    json_object(j, JSON_BLOCK);
    json_key_string(j, "input", input_name(o));
    json_key_string(j, "quantity", quantity_name(o->quantity));
    json_key_uint(j, "n_samples", d->n_values);
    json_key_uint(j, "n_rate_samples", d->n_rate);
    json_key_uint(j, "n_invalid", d->n_invalid);
    json_key_uint(j, "n_segments", d->n_segments);
    json_key_number(j, "rate_hz", o->rate_hz);
    json_key_number(j, "tau0_s", o->tau0);
    json_key_number(j, "resolution", d->resolution);
    json_key_string(j, "resolution_mode", res_mode_key(d->res_mode));
    json_num_if(j, "confidence", r->conf, r->conf > 0.0);
    json_key(j, "statistics");
    json_object(j, JSON_BLOCK);
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        json_key(j, eng_stat_name(s));
        json_array(j, JSON_BLOCK);
        for (size_t k = 0; k < r->n_rows[s]; k++) {
            const eng_point_t *p = &r->rows[s][k];
            int ok = p->status == ENG_OK;
            json_object(j, JSON_INLINE);
            json_key_string(j, "statistic", eng_stat_name(s));
            json_key_uint(j, "m", p->m);
            json_key_number(j, "tau_s", p->tau);
            json_num_if(j, "value", p->dev, ok);
            json_key_uint(j, "n_terms", p->n_terms);
            json_num_if(j, "ci_lo", p->ci_lo, ok);
            json_num_if(j, "ci_hi", p->ci_hi, ok);
            if (ok && isfinite(p->edf)) {
                json_key(j, "alpha");
                json_int(j, p->alpha);
                json_key_number(j, "edf", p->edf);
            } else {
                json_key(j, "alpha");
                json_null(j);
                json_key(j, "edf");
                json_null(j);
            }
            if (p->status == ENG_OVERFLOW) {
                json_key_string(j, "error", "overflow");
            }
            json_end(j);
        }
        json_end(j);
    }
    json_end(j);
    report_json_input(j, d);
    report_stats_json(j, d);
    if (extra != NULL) {
        extra(j, ctx);
    }
    json_end(j);
    fputc('\n', f);
}
