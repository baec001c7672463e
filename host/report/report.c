/* Table, CSV and JSON writers; see report.h. */
#include "report/report.h"

#include <math.h>

#include "report/report_stats.h"
#include <string.h>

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
    if (d->have_stream_stats && (d->stream_stats.lmp.crc_errors > 0 ||
                                 d->stream_stats.log.corrupt_regions > 0)) {
        fprintf(f, "damage      %llu CRC errors, %llu damaged log regions\n",
                (unsigned long long)d->stream_stats.lmp.crc_errors,
                (unsigned long long)d->stream_stats.log.corrupt_regions);
    }
}

static void report_json_input(FILE *f, const an_data_t *d)
{
    fprintf(f, ",\n  \"format\": \"%s\"", src_format_name(d->format));
    fputs(",\n  \"unit\": ", f);
    report_json_string(f, d->unit);
    fprintf(f, ",\n  \"rate_from_input\": %s", d->rate_from_input ? "true" : "false");
    fprintf(f, ",\n  \"n_gaps\": %llu, \"n_missing\": %llu", (unsigned long long)d->n_gaps,
            (unsigned long long)d->n_missing);
    if (d->have_stream_stats) {
        const stream_stats_t *st = &d->stream_stats;
        fprintf(f,
                ",\n  \"input_errors\": {\"crc_errors\": %llu, \"bytes_skipped\": %llu, "
                "\"lost_samples\": %llu, \"damaged_regions\": %llu, \"torn_bytes\": %llu}",
                (unsigned long long)st->lmp.crc_errors, (unsigned long long)st->lmp.bytes_skipped,
                (unsigned long long)st->lost, (unsigned long long)st->log.corrupt_regions,
                (unsigned long long)st->log.torn_bytes);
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

void report_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"':
            fputs("\\\"", f);
            break;
        case '\\':
            fputs("\\\\", f);
            break;
        case '\n':
            fputs("\\n", f);
            break;
        case '\r':
            fputs("\\r", f);
            break;
        case '\t':
            fputs("\\t", f);
            break;
        default:
            if (*p < 0x20 || *p == 0x7f) {
                fprintf(f, "\\u%04x", *p);
            } else {
                fputc(*p, f); /* UTF-8 passes through; other bytes are the file name's own */
            }
        }
    }
    fputc('"', f);
}

static void json_num(FILE *f, double v, int ok)
{
    if (ok && isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

void report_json(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r)
{
    report_json_with(f, o, d, r, NULL, NULL);
}

void report_json_with(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r,
                      void (*extra)(FILE *f, const void *ctx), const void *ctx)
{
    fputs("{\n  \"input\": ", f);
    report_json_string(f, input_name(o));
    fprintf(f, ",\n  \"quantity\": \"%s\"", quantity_name(o->quantity));
    fprintf(f, ",\n  \"n_samples\": %llu", (unsigned long long)d->n_values);
    fprintf(f, ",\n  \"n_rate_samples\": %llu", (unsigned long long)d->n_rate);
    fprintf(f, ",\n  \"n_invalid\": %llu", (unsigned long long)d->n_invalid);
    fprintf(f, ",\n  \"n_segments\": %llu", (unsigned long long)d->n_segments);
    fputs(",\n  \"rate_hz\": ", f);
    json_num(f, o->rate_hz, 1);
    fputs(",\n  \"tau0_s\": ", f);
    json_num(f, o->tau0, 1);
    fputs(",\n  \"resolution\": ", f);
    json_num(f, d->resolution, 1);
    fprintf(f, ",\n  \"resolution_mode\": \"%s\"", res_mode_key(d->res_mode));
    fputs(",\n  \"confidence\": ", f);
    json_num(f, r->conf, r->conf > 0.0);
    fputs(",\n  \"statistics\": {", f);
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        fprintf(f, "%s\n    \"%s\": [", i ? "," : "", eng_stat_name(s));
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            const eng_point_t *p = &r->rows[s][j];
            int ok = p->status == ENG_OK;
            fprintf(f, "%s\n      {\"statistic\": \"%s\", \"m\": %llu, \"tau_s\": ", j ? "," : "",
                    eng_stat_name(s), (unsigned long long)p->m);
            json_num(f, p->tau, 1);
            fputs(", \"value\": ", f);
            json_num(f, p->dev, ok);
            fprintf(f, ", \"n_terms\": %llu, \"ci_lo\": ", (unsigned long long)p->n_terms);
            json_num(f, p->ci_lo, ok);
            fputs(", \"ci_hi\": ", f);
            json_num(f, p->ci_hi, ok);
            if (ok && isfinite(p->edf)) {
                fprintf(f, ", \"alpha\": %d, \"edf\": ", p->alpha);
                json_num(f, p->edf, 1);
            } else {
                fputs(", \"alpha\": null, \"edf\": null", f);
            }
            if (p->status == ENG_OVERFLOW) {
                fputs(", \"error\": \"overflow\"", f);
            }
            fputc('}', f);
        }
        fputs(r->n_rows[s] ? "\n    ]" : "]", f);
    }
    fputs(r->n_stats ? "\n  }" : "}", f);
    report_json_input(f, d);
    report_stats_json(f, d);
    if (extra != NULL) {
        extra(f, ctx);
    }
    fputs("\n}\n", f);
}
