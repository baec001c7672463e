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

static void psd_json(json_t *j, const psd_result_t *p)
{
    json_object(j, JSON_INLINE);
    json_key_string(j, "method", "welch");
    json_key_string(j, "window", "hann");
    json_key_number(j, "overlap", 0.5);
    json_key_uint(j, "nfft", p->nfft);
    json_key_uint(j, "n_windows", p->n_windows);
    json_key_number(j, "df_hz", p->fs / (double)p->nfft);
    json_key_string(j, "unit", "unit^2/Hz");
    json_key_string(j, "sided", "one");
    json_key_uint(j, "bins_per_decade", 10);
    json_break(j);
    json_key(j, "frequencies");
    json_array(j, JSON_INLINE);
    for (size_t i = 0; i < p->n_bins; i++) {
        json_number(j, p->bin_f[i]);
    }
    json_end(j);
    json_break(j);
    json_key(j, "values");
    json_array(j, JSON_INLINE);
    for (size_t i = 0; i < p->n_bins; i++) {
        json_number(j, p->bin_v[i]);
    }
    json_end(j);
    json_break(j);
    json_key(j, "fit_band_hz");
    json_array(j, JSON_INLINE);
    json_number(j, p->terms.f_lo);
    json_number(j, p->terms.f_hi);
    json_end(j);
    json_break(j);
    json_key(j, "terms");
    json_object(j, JSON_INLINE);
    for (int k = 0; k < PSD_NTERMS; k++) {
        json_key(j, term_key[k]);
        if (p->terms.observed[k]) {
            json_object(j, JSON_INLINE);
            json_key_number(j, "value", p->terms.value[k]);
            json_key_string(j, "unit", term_unit[k]);
            json_end(j);
        } else {
            json_null(j);
        }
    }
    json_end(j);
    json_end(j);
}

static void gm_json(json_t *j, const acf_gm_t *g)
{
    json_object(j, JSON_INLINE);
    json_key_number(j, "sigma", g->sigma);
    json_key_number(j, "tc_s", g->tc);
    json_end(j);
}

static void acf_json(json_t *j, const acf_result_t *a)
{
    json_object(j, JSON_INLINE);
    json_key_uint(j, "n_lags", a->n_lags);
    json_key_uint(j, "nfft", a->nfft);
    json_key_string(j, "estimator", "biased");
    json_key_number(j, "mean", a->mean);
    json_key_string(j, "unit", "unit^2");
    json_break(j);
    json_key(j, "lags_s"); /* lag 0, then the lags the fits used */
    json_array(j, JSON_INLINE);
    json_number(j, 0.0);
    for (size_t i = 0; i < a->n_fit; i++) {
        json_number(j, (double)a->fit_k[i] * a->tau0);
    }
    json_end(j);
    json_break(j);
    json_key(j, "values");
    json_array(j, JSON_INLINE);
    json_number(j, a->r[0]);
    for (size_t i = 0; i < a->n_fit; i++) {
        json_number(j, a->r[a->fit_k[i]]);
    }
    json_end(j);
    json_break(j);
    json_key(j, "gauss_markov");
    gm_json(j, &a->gm);
    json_break(j);
    json_key_bool(j, "gauss_markov_at_limit", a->gm_at_limit);
    json_break(j);
    json_key(j, "gauss_markov_3");
    json_array(j, JSON_INLINE);
    for (int i = 0; i < 3; i++) {
        if (a->gm3[i].sigma > 0.0) {
            gm_json(j, &a->gm3[i]);
        }
    }
    json_end(j);
    json_end(j);
}

void report_spectra_json(json_t *j, const void *ctx)
{
    const report_spectra_t *s = ctx;
    json_key(j, "psd");
    if (s != NULL && s->psd != NULL) {
        psd_json(j, s->psd);
    } else {
        json_null(j);
    }
    json_key(j, "autocorrelation");
    if (s != NULL && s->acf != NULL) {
        acf_json(j, s->acf);
    } else {
        json_null(j);
    }
}
