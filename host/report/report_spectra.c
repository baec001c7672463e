/* PSD and autocorrelation output; see report_spectra.h. */
#include "report/report_spectra.h"

#include <math.h>

static const char *const term_key[PSD_NTERMS] = {"quantization", "arw", "bias_instability",
                                                 "rrw", "rate_ramp"};
static const char *const term_unit[PSD_NTERMS] = {"unit*s", "unit*sqrt(s)", "unit",
                                                  "unit/sqrt(s)", "unit/s"};
static const char *const term_name[PSD_NTERMS] = {"quantization Q", "angle random walk N",
                                                  "bias instability B", "rate random walk K",
                                                  "rate ramp R"};

static void num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

void report_psd_table(FILE *f, const psd_result_t *p)
{
    fprintf(f, "\nPSD (Welch: Hann window, nfft %zu, 50 %% overlap, %llu windows; one-sided, "
               "rate units^2/Hz)\n",
            p->nfft, (unsigned long long)p->n_windows);
    fprintf(f, "%14s %14s\n", "f_hz", "psd");
    for (size_t i = 0; i < p->n_bins; i++) {
        fprintf(f, "%14.6g %14.6g\n", p->bin_f[i], p->bin_v[i]);
    }
    fprintf(f, "\nPSD noise terms (IEEE 952 Annex C forms fitted from %.4g to %.4g Hz)\n",
            p->terms.f_lo, p->terms.f_hi);
    for (int j = 0; j < PSD_NTERMS; j++) {
        if (p->terms.observed[j]) {
            fprintf(f, "%-22s %14.6g %s\n", term_name[j], p->terms.value[j], term_unit[j]);
        } else {
            fprintf(f, "%-22s %14s\n", term_name[j], "not observed");
        }
    }
}

void report_acf_table(FILE *f, const acf_result_t *a)
{
    fprintf(f, "\nautocorrelation (%zu lags of %.6g s, mean %.6g removed; rate units^2)\n",
            a->n_lags, a->tau0, a->mean);
    fprintf(f, "%14s %14s %10s\n", "lag_s", "R", "R/R0");
    const size_t show[] = {0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000,
                           20000, 50000, 100000, 200000, 500000, 1000000};
    for (size_t i = 0; i < sizeof show / sizeof show[0] && show[i] < a->n_lags; i++) {
        size_t k = show[i];
        fprintf(f, "%14.6g %14.6g %10.4f\n", (double)k * a->tau0, a->r[k],
                a->r[0] > 0.0 ? a->r[k] / a->r[0] : 0.0);
    }
    fprintf(f, "\nfirst-order Gauss-Markov fit  sigma %.6g  T_c %.6g s%s\n", a->gm.sigma,
            a->gm.tc, a->gm_at_limit ? "  (at the search limit: correlated beyond the lags)" : "");
    fputs("sum of three Gauss-Markov processes:", f);
    for (int i = 0; i < 3; i++) {
        if (a->gm3[i].sigma > 0.0) {
            fprintf(f, "  sigma %.6g T %.6g s;", a->gm3[i].sigma, a->gm3[i].tc);
        }
    }
    fputc('\n', f);
}

static void psd_json(FILE *f, const psd_result_t *p)
{
    fprintf(f, "{\"method\": \"welch\", \"window\": \"hann\", \"overlap\": 0.5, \"nfft\": %zu, "
               "\"n_windows\": %llu, \"df_hz\": ",
            p->nfft, (unsigned long long)p->n_windows);
    num(f, p->fs / (double)p->nfft);
    fputs(", \"unit\": \"unit^2/Hz\", \"sided\": \"one\", \"bins_per_decade\": 10,\n    "
          "\"frequencies\": [",
          f);
    for (size_t i = 0; i < p->n_bins; i++) {
        fputs(i ? ", " : "", f);
        num(f, p->bin_f[i]);
    }
    fputs("],\n    \"values\": [", f);
    for (size_t i = 0; i < p->n_bins; i++) {
        fputs(i ? ", " : "", f);
        num(f, p->bin_v[i]);
    }
    fputs("],\n    \"fit_band_hz\": [", f);
    num(f, p->terms.f_lo);
    fputs(", ", f);
    num(f, p->terms.f_hi);
    fputs("],\n    \"terms\": {", f);
    for (int j = 0; j < PSD_NTERMS; j++) {
        fprintf(f, "%s\"%s\": ", j ? ", " : "", term_key[j]);
        if (p->terms.observed[j]) {
            fputs("{\"value\": ", f);
            num(f, p->terms.value[j]);
            fprintf(f, ", \"unit\": \"%s\"}", term_unit[j]);
        } else {
            fputs("null", f);
        }
    }
    fputs("}}", f);
}

static void gm_json(FILE *f, const acf_gm_t *g)
{
    fputs("{\"sigma\": ", f);
    num(f, g->sigma);
    fputs(", \"tc_s\": ", f);
    num(f, g->tc);
    fputc('}', f);
}

static void acf_json(FILE *f, const acf_result_t *a)
{
    fprintf(f, "{\"n_lags\": %zu, \"nfft\": %zu, \"estimator\": \"biased\", \"mean\": ",
            a->n_lags, a->nfft);
    num(f, a->mean);
    fputs(", \"unit\": \"unit^2\",\n    \"lags_s\": [0", f);
    for (size_t i = 0; i < a->n_fit; i++) {
        fputs(", ", f);
        num(f, (double)a->fit_k[i] * a->tau0);
    }
    fputs("],\n    \"values\": [", f);
    num(f, a->r[0]);
    for (size_t i = 0; i < a->n_fit; i++) {
        fputs(", ", f);
        num(f, a->r[a->fit_k[i]]);
    }
    fputs("],\n    \"gauss_markov\": ", f);
    gm_json(f, &a->gm);
    fprintf(f, ",\n    \"gauss_markov_at_limit\": %s,\n    \"gauss_markov_3\": [",
            a->gm_at_limit ? "true" : "false");
    int first = 1;
    for (int i = 0; i < 3; i++) {
        if (a->gm3[i].sigma > 0.0) {
            fputs(first ? "" : ", ", f);
            gm_json(f, &a->gm3[i]);
            first = 0;
        }
    }
    fputs("]}", f);
}

void report_spectra_json(FILE *f, const void *ctx)
{
    const report_spectra_t *s = ctx;
    fputs(",\n  \"psd\": ", f);
    if (s != NULL && s->psd != NULL) {
        psd_json(f, s->psd);
    } else {
        fputs("null", f);
    }
    fputs(",\n  \"autocorrelation\": ", f);
    if (s != NULL && s->acf != NULL) {
        acf_json(f, s->acf);
    } else {
        fputs("null", f);
    }
}
