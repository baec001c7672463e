/* Bias, temperature and noise sections of `tg8a analyze`'s table and JSON; see report_stats.h. */
#include "report/report_stats.h"

#include <math.h>
#include <string.h>

#include "base/units.h"
#include "report/report.h"

static const char *const term_title[TG8A_NOISE_TERMS] = {
    "quantization Q", "angle random walk N", "bias instability B", "rate random walk K",
    "rate ramp R"};


/* ---- JSON ----------------------------------------------------------------------------------- */

static void jnum(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

static void json_terms(FILE *f, const an_data_t *d, const tg8a_noise_result_t *r, int ok)
{
    fputc('{', f);
    for (int t = 0; t < TG8A_NOISE_TERMS; t++) {
        fprintf(f, "%s\"%s\": ", t ? ", " : "", an_noise_key[t]);
        const tg8a_noise_est_t *e = &r->term[t];
        if (!ok || !e->observed) {
            fputs("null", f);
            continue;
        }
        double lo, hi;
        char u[64];
        an_term_interval(e, &lo, &hi);
        units_term(d->unit, (tg8a_noise_term_t)t, u, sizeof u);
        fputs("{\"value\": ", f);
        jnum(f, e->value);
        fputs(", \"lo\": ", f);
        jnum(f, lo);
        fputs(", \"hi\": ", f);
        jnum(f, hi);
        fputs(", \"unit\": ", f);
        report_json_string(f, u);
        fputc('}', f);
    }
    fputc('}', f);
}

static void json_stat(FILE *f, const tg8a_rs_stat_t *s, int with_n)
{
    fputs("\"mean\": ", f);
    jnum(f, s->mean);
    fputs(", \"std\": ", f);
    jnum(f, s->std);
    fputs(", \"min\": ", f);
    jnum(f, s->min);
    fputs(", \"max\": ", f);
    jnum(f, s->max);
    if (with_n) {
        fprintf(f, ", \"n\": %llu", (unsigned long long)s->n);
    }
}

void report_stats_json(FILE *f, const an_data_t *d)
{
    tg8a_rs_result_t rs;
    tg8a_status_t st = tg8a_rs_get(&d->rs, &rs);
    fputs(",\n  \"bias\": ", f);
    if (st == TG8A_E_NODATA || st == TG8A_E_NULL || st == TG8A_E_STATE) {
        fputs("null", f);
    } else {
        fputc('{', f);
        json_stat(f, &rs.rate, 1);
        fputs(", \"unit\": ", f);
        report_json_string(f, d->unit);
        if (rs.rate.status == TG8A_E_OVERFLOW) {
            fputs(", \"error\": \"overflow\"", f);
        }
        fputc('}', f);
    }
    fputs(",\n  \"temperature\": ", f);
    if (!d->have_temp || st == TG8A_E_NODATA || rs.temp.n == 0) {
        fputs("null", f);
    } else {
        int fit = rs.fit_status == TG8A_OK || rs.fit_status == TG8A_E_OVERFLOW;
        fputc('{', f);
        json_stat(f, &rs.temp, 0);
        fputs(", \"slope\": ", f);
        jnum(f, fit ? rs.slope : (double)NAN);
        fputs(", \"intercept\": ", f);
        jnum(f, fit ? rs.intercept : (double)NAN);
        fputs(", \"r2\": ", f);
        jnum(f, fit ? rs.r2 : (double)NAN);
        fputs(", \"slope_stderr\": ", f);
        jnum(f, fit ? rs.slope_se : (double)NAN);
        fprintf(f, ", \"n\": %llu, \"n_pairs\": %llu", (unsigned long long)rs.temp.n,
                (unsigned long long)rs.n_pairs);
        char u[48];
        snprintf(u, sizeof u, "%s/degC", d->unit);
        fputs(", \"slope_unit\": ", f);
        report_json_string(f, u);
        fputs(", \"resolution\": ", f);
        jnum(f, d->temp_resolution);
        if (rs.temp.status == TG8A_E_OVERFLOW || rs.fit_status == TG8A_E_OVERFLOW) {
            fputs(", \"error\": \"overflow\"", f);
        }
        tg8a_rs_bins_t b;
        (void)tg8a_rs_get_bins(&d->rs, &b);
        fputs(", \"bins\": [", f);
        for (int i = 0; i < TG8A_RS_TEMP_BINS; i++) {
            const tg8a_rs_bin_result_t *x = &b.bin[i];
            fprintf(f, "%s{\"lo\": ", i ? ", " : "");
            jnum(f, x->lo);
            fputs(", \"hi\": ", f);
            jnum(f, x->hi);
            fprintf(f, ", \"n\": %llu, \"mean\": ", (unsigned long long)x->n);
            jnum(f, x->n > 0 ? x->mean : (double)NAN);
            fputs(", \"std\": ", f);
            jnum(f, x->std);
            fputc('}', f);
        }
        fprintf(f, "], \"n_below_bins\": %llu, \"n_above_bins\": %llu}",
                (unsigned long long)b.n_under, (unsigned long long)b.n_over);
    }
    const an_noise_t *z = &d->noise;
    int ok = z->computed && z->status == TG8A_OK;
    fputs(",\n  \"noise\": ", f);
    json_terms(f, d, &z->fit, ok);
    fputs(",\n  \"noise_readoff\": ", f);
    json_terms(f, d, &z->readoff, ok);
    fputs(",\n  \"noise_bounds\": {", f);
    for (int t = 0; t < TG8A_NOISE_TERMS; t++) {
        fprintf(f, "%s\"%s\": ", t ? ", " : "", an_noise_key[t]);
        double b = ok ? z->fit.term[t].bound : (double)INFINITY;
        if (!isfinite(b)) {
            fputs("null", f);
            continue;
        }
        char u[64];
        units_term(d->unit, (tg8a_noise_term_t)t, u, sizeof u);
        fputs("{\"value\": ", f);
        jnum(f, b);
        fputs(", \"unit\": ", f);
        report_json_string(f, u);
        fputc('}', f);
    }
    fputs("}", f);
    fputs(",\n  \"noise_fit\": ", f);
    if (!ok) {
        fputs("null", f);
    } else {
        fputs("{\"curve\": \"oadev octave points of the library cascade (P-phase)\", ", f);
        fprintf(f, "\"points\": %zu, \"tau_min\": ", z->n_points);
        jnum(f, z->pts[0].tau);
        fputs(", \"tau_max\": ", f);
        jnum(f, z->pts[z->n_points - 1].tau);
        fputs(", \"chi2_dof\": ", f);
        jnum(f, z->fit.chi2_dof);
        fprintf(f, ", \"dof\": %u, \"interval_k\": ", (unsigned)z->fit.dof);
        jnum(f, AN_NOISE_K);
        fputc('}', f);
    }
}

/* ---- table ---------------------------------------------------------------------------------- */

static void num(char *buf, size_t len, double v)
{
    if (isfinite(v)) {
        snprintf(buf, len, "%.6g", v);
    } else {
        snprintf(buf, len, "-");
    }
}

void report_stats_table(FILE *f, const an_data_t *d)
{
    tg8a_rs_result_t rs;
    tg8a_status_t st = tg8a_rs_get(&d->rs, &rs);
    if (st != TG8A_OK && st != TG8A_E_OVERFLOW) {
        return;
    }
    char a[32], b[32], c[32], e[32];
    num(a, sizeof a, rs.rate.mean);
    num(b, sizeof b, rs.rate.std);
    num(c, sizeof c, rs.rate.min);
    num(e, sizeof e, rs.rate.max);
    fprintf(f, "\nbias        mean %s, std %s, min %s, max %s %s (n = %llu)%s\n", a, b, c, e,
            d->unit, (unsigned long long)rs.rate.n,
            rs.rate.status == TG8A_E_OVERFLOW ? " OVERFLOW: frozen" : "");
    if (!d->have_temp || rs.temp.n == 0) {
        fprintf(f, "temperature -\n");
        return;
    }
    num(a, sizeof a, rs.temp.mean);
    num(b, sizeof b, rs.temp.std);
    num(c, sizeof c, rs.temp.min);
    num(e, sizeof e, rs.temp.max);
    fprintf(f, "temperature mean %s, std %s, min %s, max %s degC (n = %llu)\n", a, b, c, e,
            (unsigned long long)rs.temp.n);
    if (rs.fit_status == TG8A_OK || rs.fit_status == TG8A_E_OVERFLOW) {
        num(a, sizeof a, rs.slope);
        num(b, sizeof b, rs.slope_se);
        num(c, sizeof c, rs.intercept);
        num(e, sizeof e, rs.r2);
        fprintf(f, "bias(T)     slope %s +- %s %s/degC, intercept %s %s, r2 %s\n", a, b, d->unit, c,
                d->unit, e);
    } else {
        fprintf(f, "bias(T)     - (needs 3 samples with a temperature spread)\n");
    }
    tg8a_rs_bins_t bins;
    (void)tg8a_rs_get_bins(&d->rs, &bins);
    fprintf(f, "%-11s %10s %10s %12s %14s %12s\n", "bins", "T_lo", "T_hi", "n", "bias", "std");
    for (int i = 0; i < TG8A_RS_TEMP_BINS; i++) {
        const tg8a_rs_bin_result_t *x = &bins.bin[i];
        if (x->n == 0) {
            continue;
        }
        num(a, sizeof a, x->mean);
        num(b, sizeof b, x->std);
        fprintf(f, "%-11s %10.4g %10.4g %12llu %14s %12s\n", "", x->lo, x->hi,
                (unsigned long long)x->n, a, b);
    }
}

/* Conventional units of an angular-rate term: factor from u-based value, unit name. */
static void conventional(tg8a_noise_term_t t, double deg_per_unit, double *factor, const char **name)
{
    switch (t) {
    case TG8A_NOISE_Q:
        *factor = deg_per_unit * 3600.0;
        *name = "arcsec";
        break;
    case TG8A_NOISE_N:
        *factor = tg8a_noise_arw_per_sqrt_h(deg_per_unit);
        *name = "deg/sqrt(h)";
        break;
    case TG8A_NOISE_B:
        *factor = tg8a_noise_bi_per_h(deg_per_unit);
        *name = "deg/h";
        break;
    case TG8A_NOISE_K:
        *factor = tg8a_noise_rrw_per_h_sqrt_h(deg_per_unit);
        *name = "deg/h/sqrt(h)";
        break;
    default:
        *factor = tg8a_noise_ramp_per_h2(deg_per_unit);
        *name = "deg/h^2";
        break;
    }
}

static void table_method(FILE *f, const an_data_t *d, const tg8a_noise_result_t *r,
                         const char *title)
{
    double dpu = 0.0;
    int angular = units_parse(d->unit, &dpu) == 0;
    fprintf(f, "\n%s\n", title);
    fprintf(f, "%-20s %13s %13s %13s  %-17s %s\n", "term", "value", "lo", "hi", "unit",
            angular ? "conventional (value [lo, hi])" : "");
    for (int t = 0; t < TG8A_NOISE_TERMS; t++) {
        const tg8a_noise_est_t *e = &r->term[t];
        char u[64];
        units_term(d->unit, (tg8a_noise_term_t)t, u, sizeof u);
        double fac = 1.0;
        const char *cu = "";
        if (angular) {
            conventional((tg8a_noise_term_t)t, dpu, &fac, &cu);
        }
        if (!e->observed) {
            char bnd[32];
            num(bnd, sizeof bnd, e->bound);
            fprintf(f, "%-20s %13s %13s %13s  %-17s not observed, bound %s", term_title[t], "-",
                    "-", "-", u, bnd);
            if (angular && isfinite(e->bound)) {
                fprintf(f, " (%.4g %s)", e->bound * fac, cu);
            }
            fputc('\n', f);
            continue;
        }
        double lo, hi;
        an_term_interval(e, &lo, &hi);
        fprintf(f, "%-20s %13.6g %13.6g %13.6g  %-17s", term_title[t], e->value, lo, hi, u);
        if (angular) {
            fprintf(f, " %.4g [%.4g, %.4g] %s", e->value * fac, lo * fac, hi * fac, cu);
        }
        fputc('\n', f);
    }
}

void report_stats_table_noise(FILE *f, const an_data_t *d)
{
    const an_noise_t *z = &d->noise;
    if (!z->computed || z->status != TG8A_OK) {
        fprintf(f, "\nnoise terms: none (no point of the octave curve)\n");
        return;
    }
    char title[256];
    snprintf(title, sizeof title,
             "noise terms: weighted NNLS fit of %zu octave points (oadev, library cascade, tau "
             "%.4g .. %.4g s), interval value -+ %g u",
             z->n_points, z->pts[0].tau, z->pts[z->n_points - 1].tau, AN_NOISE_K);
    table_method(f, d, &z->fit, title);
    table_method(f, d, &z->readoff, "noise terms: IEEE 952 read-off of the same curve");
}
