/* Text, JSON and CSV views (db_out.h). Numbers in JSON and CSV are printed with 17 significant
 * digits so they read back exactly; the tables round for people. */
#include "db/db_out.h"

#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "base/json.h"

void dbo_json_num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

void dbo_failed_names(const db_rec_t *r, char *buf, size_t cap)
{
    size_t at = 0;
    buf[0] = '\0';
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        if (r->check[c].failed && at < cap) {
            at += (size_t)snprintf(buf + at, cap - at, "%s%s", at ? ", " : "", st_check_name[c]);
        }
    }
    if (at == 0) {
        snprintf(buf, cap, "%s", r->state == TG8A_ST_DONE || r->passed ? "-" : "not finished");
    }
}

static void json_rec_summary(FILE *f, const db_rec_t *r, int close)
{
    static const char *const keys[] = {"uuid", "serial", "station", "operator", "lot", "utc",
                                       "tool", "limits", "limits_sha256", "input"};
    const char *vals[] = {r->uuid, r->serial, r->station, r->operator_id, r->lot, r->utc,
                          r->tool, r->limits_path, r->limits_sha256, r->input};
    fputc('{', f);
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        fprintf(f, "%s\"%s\": ", i ? ", " : "", keys[i]);
        json_write_string(f, vals[i]);
    }
    fprintf(f, ", \"passed\": %s, \"failed_checks\": [", r->passed ? "true" : "false");
    int first = 1;
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        if (r->check[c].failed) {
            fprintf(f, "%s\"%s\"", first ? "" : ", ", st_check_name[c]);
            first = 0;
        }
    }
    fputs("], \"bias\": ", f);
    dbo_json_num(f, r->bias);
    fputs(", \"arw\": ", f);
    dbo_json_num(f, r->arw);
    fputs(", \"bias_instability\": ", f);
    dbo_json_num(f, r->bias_instability);
    fprintf(f, ", \"bi_kind\": \"%s\"%s",
            r->bi_kind == TG8A_ST_BI_OBSERVED ? "observed"
            : r->bi_kind == TG8A_ST_BI_BOUND  ? "bound"
                                              : "none",
            close ? "}" : "");
}

void dbo_list(FILE *f, const db_rows_t *rows, int json)
{
    if (json) {
        fputs("[", f);
        for (size_t i = 0; i < rows->n; i++) {
            fputs(i ? ",\n  " : "\n  ", f);
            json_rec_summary(f, &rows->rec[i], 1);
        }
        fputs(rows->n ? "\n]\n" : "]\n", f);
        return;
    }
    fprintf(f, "%-24s %-16s %-12s %-10s %-10s %-7s %s\n", "utc", "serial", "lot", "station",
            "operator", "verdict", "failed");
    for (size_t i = 0; i < rows->n; i++) {
        const db_rec_t *r = &rows->rec[i];
        char fl[200];
        dbo_failed_names(r, fl, sizeof fl);
        fprintf(f, "%-24s %-16s %-12s %-10s %-10s %-7s %s\n", r->utc, r->serial, r->lot,
                r->station, r->operator_id, r->passed ? "PASS" : "FAIL", fl);
    }
    fprintf(f, "%zu tests\n", rows->n);
}

void dbo_show(FILE *f, const db_rows_t *rows, int json)
{
    if (json) {
        fputs("[", f);
        for (size_t i = 0; i < rows->n; i++) {
            const db_rec_t *r = &rows->rec[i];
            fputs(i ? ",\n  " : "\n  ", f);
            json_rec_summary(f, r, 0);
            fputs(",\n   \"checks\": [", f);
            for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
                const db_check_t *k = &r->check[c];
                fprintf(f, "%s{\"name\": \"%s\", \"result\": \"%s\", \"reason\": \"%s\", \"value\": ",
                        c ? ", " : "", st_check_name[c],
                        !k->enabled ? "off" : k->failed ? "fail" : "pass",
                        st_reason_name(k->reason));
                dbo_json_num(f, k->value);
                fputs(", \"limit_lo\": ", f);
                dbo_json_num(f, k->limit_lo);
                fputs(", \"limit_hi\": ", f);
                dbo_json_num(f, k->limit_hi);
                fputc('}', f);
            }
            fputs("], \"record_hex\": ", f);
            json_write_string(f, r->record_hex);
            fputc('}', f);
        }
        fputs(rows->n ? "\n]\n" : "]\n", f);
        return;
    }
    for (size_t i = 0; i < rows->n; i++) {
        const db_rec_t *r = &rows->rec[i];
        char fl[200];
        dbo_failed_names(r, fl, sizeof fl);
        fprintf(f, "%s  %s  %s%s%s\n", r->utc, r->serial, r->passed ? "PASS" : "FAIL: ",
                r->passed ? "" : fl, "");
        fprintf(f, "  lot %s, station %s, operator %s, %s\n", r->lot[0] ? r->lot : "-",
                r->station[0] ? r->station : "-", r->operator_id[0] ? r->operator_id : "-",
                r->tool);
        fprintf(f, "  limits %s (sha256 %s)\n  input %s, %.10g Hz, %s\n", r->limits_path,
                r->limits_sha256, r->input, r->rate_hz, r->unit);
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            const db_check_t *k = &r->check[c];
            if (!k->enabled) {
                continue;
            }
            char lim[64];
            if (isfinite(k->limit_lo) && isfinite(k->limit_hi)) {
                snprintf(lim, sizeof lim, "[%.6g, %.6g]", k->limit_lo, k->limit_hi);
            } else if (isfinite(k->limit_lo)) {
                snprintf(lim, sizeof lim, ">= %.6g", k->limit_lo);
            } else {
                snprintf(lim, sizeof lim, "<= %.6g", k->limit_hi);
            }
            fprintf(f, "    %-17s %-14.6g %-24s %s%s%s\n", st_check_name[c], k->value, lim,
                    k->failed ? "FAIL (" : "PASS", k->failed ? st_reason_name(k->reason) : "",
                    k->failed ? ")" : "");
        }
        fprintf(f, "  record %s\n", r->uuid);
    }
    fprintf(f, "%zu tests\n", rows->n);
}

static void csv_text(FILE *f, const char *s)
{
    if (strpbrk(s, ",\"\n\r") == NULL) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s != '\0'; s++) {
        if (*s == '"') {
            fputc('"', f);
        }
        fputc(*s, f);
    }
    fputc('"', f);
}

static void csv_num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    }
}

void dbo_csv(FILE *f, const db_rows_t *rows)
{
    for (size_t i = 0; i < db_n_fields; i++) {
        fprintf(f, "%s%s", i ? "," : "", db_fields[i].name);
    }
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        fprintf(f, ",%s_result,%s_reason,%s_value,%s_limit_lo,%s_limit_hi", st_check_name[c],
                st_check_name[c], st_check_name[c], st_check_name[c], st_check_name[c]);
    }
    fputc('\n', f);
    for (size_t j = 0; j < rows->n; j++) {
        const db_rec_t *r = &rows->rec[j];
        for (size_t i = 0; i < db_n_fields; i++) {
            const db_field_t *fd = &db_fields[i];
            const char *p = (const char *)r + fd->offset;
            if (i) {
                fputc(',', f);
            }
            if (fd->type == DB_T_TEXT) {
                csv_text(f, p);
            } else if (fd->type == DB_T_INT) {
                int64_t v;
                memcpy(&v, p, sizeof v);
                fprintf(f, "%" PRId64, v);
            } else {
                double v;
                memcpy(&v, p, sizeof v);
                csv_num(f, v);
            }
        }
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            const db_check_t *k = &r->check[c];
            fprintf(f, ",%s,%s,", !k->enabled ? "off" : k->failed ? "fail" : "pass",
                    st_reason_name(k->reason));
            csv_num(f, k->value);
            fputc(',', f);
            csv_num(f, k->limit_lo);
            fputc(',', f);
            csv_num(f, k->limit_hi);
        }
        fputc('\n', f);
    }
}

static double pct(size_t a, size_t b)
{
    return b > 0 ? 100.0 * (double)a / (double)b : (double)NAN;
}

static void groups_text(FILE *f, const char *title, const dby_group_t *g, size_t n)
{
    fprintf(f, "\n%-24s %7s %7s %8s\n", title, "tests", "passed", "yield");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%-24s %7zu %7zu %7.1f%%\n", g[i].key, g[i].tests, g[i].passed,
                pct(g[i].passed, g[i].tests));
    }
}

static void groups_json(FILE *f, const char *name, const dby_group_t *g, size_t n)
{
    fprintf(f, ",\n  \"%s\": [", name);
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%s{\"key\": ", i ? ", " : "");
        json_write_string(f, g[i].key);
        fprintf(f, ", \"tests\": %zu, \"passed\": %zu, \"yield\": ", g[i].tests, g[i].passed);
        dbo_json_num(f, pct(g[i].passed, g[i].tests) / 100.0);
        fputc('}', f);
    }
    fputc(']', f);
}

void dbo_yield(FILE *f, const dby_t *y, int json)
{
    if (json) {
        fprintf(f, "{\n  \"tests\": %zu, \"passed\": %zu, \"yield\": ", y->tests, y->passed);
        dbo_json_num(f, pct(y->passed, y->tests) / 100.0);
        fprintf(f, ",\n  \"units\": %zu, \"units_first_pass\": %zu, \"units_final_pass\": %zu",
                y->units, y->units_first_pass, y->units_final_pass);
        fprintf(f, ", \"limits_differ\": %s", y->limits_differ ? "true" : "false");
        groups_json(f, "lots", y->lots, y->n_lots);
        groups_json(f, "stations", y->stations, y->n_stations);
        groups_json(f, "days", y->days, y->n_days);
        fputs(",\n  \"checks\": {", f);
        int first = 1;
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            const dby_dist_t *d = &y->dist[c];
            if (d->n == 0 && d->n_failed == 0) {
                continue;
            }
            fprintf(f, "%s\n    \"%s\": {\"n\": %zu, \"failed\": %zu", first ? "" : ",",
                    st_check_name[c], d->n, d->n_failed);
            first = 0;
            const char *k[] = {"mean", "std", "min", "max", "lsl", "usl", "cpk"};
            const double v[] = {d->mean, d->std, d->min, d->max, d->lsl, d->usl, d->cpk};
            for (size_t i = 0; i < 7; i++) {
                fprintf(f, ", \"%s\": ", k[i]);
                dbo_json_num(f, v[i]);
            }
            fputc('}', f);
        }
        fputs("\n  },\n  \"failure_reasons\": [", f);
        for (size_t i = 0; i < y->n_reasons; i++) {
            fprintf(f, "%s{\"check\": \"%s\", \"reason\": \"%s\", \"count\": %zu}", i ? ", " : "",
                    st_check_name[y->reasons[i].check], st_reason_name(y->reasons[i].reason),
                    y->reasons[i].count);
        }
        fputs("]\n}\n", f);
        return;
    }
    fprintf(f, "tests %zu, passed %zu: yield %.1f%%\n", y->tests, y->passed,
            pct(y->passed, y->tests));
    fprintf(f, "units %zu: first-pass yield %.1f%% (%zu), final yield %.1f%% (%zu)\n", y->units,
            pct(y->units_first_pass, y->units), y->units_first_pass,
            pct(y->units_final_pass, y->units), y->units_final_pass);
    if (y->limits_differ) {
        fputs("note: not every test used the same limits file (Cpk uses the latest limits)\n", f);
    }
    groups_text(f, "lot", y->lots, y->n_lots);
    groups_text(f, "station", y->stations, y->n_stations);
    groups_text(f, "day (UTC)", y->days, y->n_days);
    fprintf(f, "\n%-17s %5s %6s %12s %12s %12s %12s %7s\n", "check", "n", "failed", "mean", "std",
            "lsl", "usl", "Cpk");
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        const dby_dist_t *d = &y->dist[c];
        if (d->n == 0 && d->n_failed == 0) {
            continue;
        }
        fprintf(f, "%-17s %5zu %6zu %12.5g %12.5g %12.5g %12.5g %7.3g\n", st_check_name[c], d->n,
                d->n_failed, d->mean, d->std, d->lsl, d->usl, d->cpk);
    }
    fputs("\nfailure reasons (most frequent first)\n", f);
    if (y->n_reasons == 0) {
        fputs("  none\n", f);
    }
    for (size_t i = 0; i < y->n_reasons; i++) {
        fprintf(f, "  %-17s %-13s %zu\n", st_check_name[y->reasons[i].check],
                st_reason_name(y->reasons[i].reason), y->reasons[i].count);
    }
}
