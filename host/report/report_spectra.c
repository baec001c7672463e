/* PSD and autocorrelation output; see report_spectra.h. */
#include "report/report_spectra.h"

#include <math.h>
#include <string.h>

#include "base/units.h"
#include "stats/lowpass.h"

static const char *const term_key[PSD_NTERMS] = {"quantization", "arw", "bias_instability",
                                                 "rrw", "rate_ramp"};
/* The PSD's terms are the Allan model's Q, N, B, K, R, in the same order. */
static const tg8a_noise_term_t term_kind[PSD_NTERMS] = {TG8A_NOISE_Q, TG8A_NOISE_N, TG8A_NOISE_B,
                                                        TG8A_NOISE_K, TG8A_NOISE_R};
static const char *const term_name[PSD_NTERMS] = {"quantization Q", "angle random walk N",
                                                  "bias instability B", "rate random walk K",
                                                  "rate ramp R"};

/* "(deg/s)^2" + suffix: the square of the rate unit, for the PSD and the autocorrelation. */
static void unit_squared(char *buf, size_t len, const char *unit, const char *suffix)
{
    if (unit == NULL || unit[0] == '\0') {
        snprintf(buf, len, "rate units^2%s", suffix);
    } else if (strpbrk(unit, "/*^") != NULL) {
        snprintf(buf, len, "(%s)^2%s", unit, suffix);
    } else {
        snprintf(buf, len, "%s^2%s", unit, suffix);
    }
}

/* The unit of a PSD term: the Allan model term's (base/units: units_term). */
static void term_unit(char *buf, size_t len, const char *unit, int j)
{
    units_term(unit != NULL && unit[0] != '\0' ? unit : "rate units", term_kind[j], buf, len);
}

void report_psd_table(FILE *f, const psd_result_t *p, const char *unit)
{
    char u2[64];
    unit_squared(u2, sizeof u2, unit, "/Hz");
    fprintf(f, "\nPSD (Welch: Hann window, nfft %zu, 50 %% overlap, %llu windows; one-sided, "
               "%s)\n",
            p->nfft, (unsigned long long)p->n_windows, u2);
    fprintf(f, "%14s %14s\n", "f_hz", "psd");
    for (size_t i = 0; i < p->n_bins; i++) {
        fprintf(f, "%14.6g %14.6g\n", p->bin_f[i], p->bin_v[i]);
    }
    fprintf(f, "\nPSD noise terms (IEEE 952 Annex C forms fitted from %.4g to %.4g Hz)\n",
            p->terms.f_lo, p->terms.f_hi);
    for (int j = 0; j < PSD_NTERMS; j++) {
        if (p->terms.observed[j]) {
            char u[64];
            term_unit(u, sizeof u, unit, j);
            fprintf(f, "%-22s %14.6g %s\n", term_name[j], p->terms.value[j], u);
        } else {
            fprintf(f, "%-22s %14s\n", term_name[j], "not observed");
        }
    }
}

static void report_acf_fits(FILE *f, const acf_result_t *a);

void report_acf_table(FILE *f, const acf_result_t *a, const char *unit)
{
    char u2[64];
    unit_squared(u2, sizeof u2, unit, "");
    fprintf(f, "\nautocorrelation (%zu lags of %.6g s, mean %.6g removed; %s)\n", a->n_lags,
            a->tau0, a->mean, u2);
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
    report_acf_fits(f, a);
}

/* "v (lo .. hi)" with the interval v -+ 2 u (lo at least 0), or v alone without u. */
static void val_iv(FILE *f, const char *name, double v, double u, const char *unit)
{
    fprintf(f, "  %s %.6g", name, v);
    if (isfinite(u)) {
        fprintf(f, " (%.4g .. %.4g)", fmax(v - 2.0 * u, 0.0), v + 2.0 * u);
    }
    fputs(unit, f);
}

static void gof_line(FILE *f, const acf_gof_t *g)
{
    fprintf(f, "\n%28srms %.4g  R^2 %.6f  AIC %.2f (%d parameters)\n", "", g->rms, g->r2, g->aic,
            g->n_par);
}

static const char *const model_name[ACF_NMODELS] = {"eq. 15 first order", "eq. 16 second order",
                                                    "eq. 17 three processes"};

static void report_acf_fits(FILE *f, const acf_result_t *a)
{
    const size_t from = a->fit_from, n = a->n_fit - a->fit_from;
    if (n == 0) {
        return;
    }
    fprintf(f, "\nGauss-Markov fits (survey eqs. 15-17) on %zu lags from %.6g to %.6g s", n,
            (double)a->fit_k[from] * a->tau0, (double)a->fit_k[a->n_fit - 1] * a->tau0);
    if (a->lowpass_hz > 0.0) {
        fprintf(f, ", after the zero-phase low-pass at %.6g Hz (fits from %.3g/HZ)", a->lowpass_hz,
                ACF_LP_FIT_FROM);
    }
    if (a->n_parts > 0) {
        fprintf(f, ";\nintervals -+ 2 u (about 95 %%), u from a jackknife over %zu parts of the "
                   "record\n",
                a->n_parts);
    } else {
        fputs(";\nno intervals: too few FFT blocks for the jackknife (a longer record)\n", f);
    }
    fprintf(f, "  %-24s", model_name[ACF_M_GM]);
    val_iv(f, "sigma", a->gm.sigma, a->gm_u.sigma, "");
    val_iv(f, "T_c", a->gm.tc, a->gm_u.tc, " s");
    gof_line(f, &a->gof[ACF_M_GM]);
    fprintf(f, "  %-24s", model_name[ACF_M_GM2]);
    val_iv(f, "sigma", a->gm2.sigma, a->gm2_u.sigma, "");
    val_iv(f, "beta", a->gm2.beta, a->gm2_u.beta, " 1/s");
    fprintf(f, "\n%26s", "");
    val_iv(f, "omega", a->gm2.omega, a->gm2_u.omega, " rad/s");
    if (a->gm2.omega < ACF_GM2_CRITICAL * a->gm2.beta) {
        fputs(" (critically damped)", f);
    }
    gof_line(f, &a->gof[ACF_M_GM2]);
    fprintf(f, "  %-24s", model_name[ACF_M_GM3]);
    int any = 0;
    for (int i = 0; i < 3; i++) {
        if (a->gm3[i].sigma > 0.0) {
            if (any) {
                fprintf(f, "\n%26s", "");
            }
            val_iv(f, "sigma", a->gm3[i].sigma, a->gm3_u[i].sigma, "");
            val_iv(f, "T", a->gm3[i].tc, a->gm3_u[i].tc, " s");
            any = 1;
        }
    }
    gof_line(f, &a->gof[ACF_M_GM3]);
    double next = INFINITY;
    for (int m = 0; m < ACF_NMODELS; m++) {
        if (m != (int)a->preferred && a->gof[m].aic < next) {
            next = a->gof[m].aic;
        }
    }
    fprintf(f, "  preferred by AIC: %s (lower by %.2f than the next)\n", model_name[a->preferred],
            next - a->gof[a->preferred].aic);
}

static void psd_json(json_t *j, const psd_result_t *p, const char *unit)
{
    char u2[64];
    unit_squared(u2, sizeof u2, unit, "/Hz");
    json_object(j, JSON_INLINE);
    json_key_string(j, "method", "welch");
    json_key_string(j, "window", "hann");
    json_key_number(j, "overlap", 0.5);
    json_key_uint(j, "nfft", p->nfft);
    json_key_uint(j, "n_windows", p->n_windows);
    json_key_number(j, "df_hz", p->fs / (double)p->nfft);
    json_key_string(j, "unit", u2);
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
            char u[64];
            term_unit(u, sizeof u, unit, k);
            json_key_number(j, "value", p->terms.value[k]);
            json_key_string(j, "unit", u);
            json_end(j);
        } else {
            json_null(j);
        }
    }
    json_end(j);
    json_end(j);
}

/* name_lo, name_hi: value -+ 2 u (lo at least 0); null without u */
static void iv_json(json_t *j, const char *lo, const char *hi, double v, double u)
{
    json_key_number(j, lo, isfinite(u) ? fmax(v - 2.0 * u, 0.0) : (double)NAN);
    json_key_number(j, hi, isfinite(u) ? v + 2.0 * u : (double)NAN);
}

static void gm_json(json_t *j, const acf_gm_t *g, const acf_gm_t *u)
{
    json_object(j, JSON_INLINE);
    json_key_number(j, "sigma", g->sigma);
    json_key_number(j, "tc_s", g->tc);
    iv_json(j, "sigma_lo", "sigma_hi", g->sigma, u->sigma);
    iv_json(j, "tc_lo", "tc_hi", g->tc, u->tc);
    json_end(j);
}

static void gm2_json(json_t *j, const acf_gm2_t *g, const acf_gm2_t *u)
{
    json_object(j, JSON_INLINE);
    json_key_number(j, "sigma", g->sigma);
    json_key_number(j, "beta_per_s", g->beta);
    json_key_number(j, "omega_rad_s", g->omega);
    json_key_bool(j, "critically_damped", g->omega < ACF_GM2_CRITICAL * g->beta);
    json_break(j);
    iv_json(j, "sigma_lo", "sigma_hi", g->sigma, u->sigma);
    iv_json(j, "beta_lo", "beta_hi", g->beta, u->beta);
    iv_json(j, "omega_lo", "omega_hi", g->omega, u->omega);
    json_end(j);
}

/* The added keys of docs/DESIGN.md section 17. */
static void acf_fits_json(json_t *j, const acf_result_t *a)
{
    json_break(j);
    json_key(j, "gauss_markov_2");
    gm2_json(j, &a->gm2, &a->gm2_u);
    json_break(j);
    json_key(j, "fits");
    json_object(j, JSON_INLINE);
    for (int m = 0; m < ACF_NMODELS; m++) {
        const acf_gof_t *g = &a->gof[m];
        json_key(j, acf_model_key((acf_model_t)m));
        json_object(j, JSON_INLINE);
        json_key_uint(j, "n_lags", g->n);
        json_key_uint(j, "n_params", (uint64_t)g->n_par);
        json_key_number(j, "rms", g->rms);
        json_key_number(j, "r2", g->r2);
        json_key_number(j, "aic", g->aic);
        json_end(j);
    }
    json_end(j);
    json_break(j);
    json_key_string(j, "preferred_model", acf_model_key(a->preferred));
    json_key(j, "fit_lags_s");
    json_array(j, JSON_INLINE);
    if (a->n_fit > a->fit_from) {
        json_number(j, (double)a->fit_k[a->fit_from] * a->tau0);
        json_number(j, (double)a->fit_k[a->n_fit - 1] * a->tau0);
    }
    json_end(j);
    json_break(j);
    json_key(j, "intervals");
    json_object(j, JSON_INLINE);
    json_key_string(j, "method", "jackknife");
    json_key_uint(j, "parts", a->n_parts);
    json_key_string(j, "coverage", "value -+ 2 u");
    json_end(j);
    json_break(j);
    json_key(j, "lowpass");
    if (a->lowpass_hz > 0.0) {
        json_object(j, JSON_INLINE);
        json_key_number(j, "hz", a->lowpass_hz);
        json_key_string(j, "filter", "butterworth");
        json_key_uint(j, "order", LP_ORDER);
        json_key_string(j, "passes", "forward-backward");
        json_key_number(j, "fit_from_s", ACF_LP_FIT_FROM / a->lowpass_hz);
        json_end(j);
    } else {
        json_null(j);
    }
}

static void acf_json(json_t *j, const acf_result_t *a, const char *unit)
{
    char u2[64];
    unit_squared(u2, sizeof u2, unit, "");
    json_object(j, JSON_INLINE);
    json_key_uint(j, "n_lags", a->n_lags);
    json_key_uint(j, "nfft", a->nfft);
    json_key_string(j, "estimator", "biased");
    json_key_number(j, "mean", a->mean);
    json_key_string(j, "unit", u2);
    json_break(j);
    json_key(j, "lags_s"); /* lag 0, then the log-thinned lags (the fits use fit_lags_s of them) */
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
    gm_json(j, &a->gm, &a->gm_u);
    json_break(j);
    json_key_bool(j, "gauss_markov_at_limit", a->gm_at_limit);
    json_break(j);
    json_key(j, "gauss_markov_3");
    json_array(j, JSON_INLINE);
    for (int i = 0; i < 3; i++) {
        if (a->gm3[i].sigma > 0.0) {
            gm_json(j, &a->gm3[i], &a->gm3_u[i]);
        }
    }
    json_end(j);
    acf_fits_json(j, a);
    json_end(j);
}

void report_spectra_json(json_t *j, const void *ctx)
{
    const report_spectra_t *s = ctx;
    json_key(j, "psd");
    if (s != NULL && s->psd != NULL) {
        psd_json(j, s->psd, s->unit);
    } else {
        json_null(j);
    }
    json_key(j, "autocorrelation");
    if (s != NULL && s->acf != NULL) {
        acf_json(j, s->acf, s->unit);
    } else {
        json_null(j);
    }
}
