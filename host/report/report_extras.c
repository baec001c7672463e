/* Tables and plots of the optional analyze sections; see report_extras.h. */
#include "report/report_extras.h"

#include "report/plot.h"

int report_extras_check(const an_extras_t *x, char *msg, size_t msglen)
{
    if (x->plot != NULL && plot_check_name("--plot", x->plot, msg, msglen) != 0) {
        return -1;
    }
    if (x->plot_psd != NULL && plot_check_name("--plot-psd", x->plot_psd, msg, msglen) != 0) {
        return -1;
    }
    if (x->plot_acf != NULL && plot_check_name("--plot-acf", x->plot_acf, msg, msglen) != 0) {
        return -1;
    }
    return 0;
}

void report_extras_table(FILE *f, const an_extras_t *x, const char *unit)
{
    if (x->have_psd) {
        report_psd_table(f, &x->psd_res, unit);
    }
    if (x->have_acf) {
        report_acf_table(f, &x->acf_res, unit);
    }
}

int report_extras_plots(const an_extras_t *x, const char *title, const an_opts_t *o,
                        const an_data_t *d, const an_result_t *r, char *msg, size_t msglen)
{
    char deflt[192];
    if (title == NULL) {
        plot_default_title(deflt, sizeof deflt, o, d);
        title = deflt;
    }
    const plot_info_t info = {title, d->unit, d->n_rate};
    if (x->plot != NULL) {
        /* the noise terms the table and JSON report: the fit to the library's octave curve */
        const tg8a_noise_result_t *fit =
            d->noise.computed && d->noise.status == TG8A_OK ? &d->noise.fit : NULL;
        const tg8a_noise7_result_t *fit7 = fit != NULL ? &d->noise.fit7 : NULL;
        if (plot_deviation(x->plot, &info, r, fit, fit7, msg, msglen) != 0) {
            return -1;
        }
    }
    if (x->plot_psd != NULL && plot_psd(x->plot_psd, &info, &x->psd_res, msg, msglen) != 0) {
        return -1;
    }
    if (x->plot_acf != NULL && plot_acf(x->plot_acf, &info, &x->acf_res, msg, msglen) != 0) {
        return -1;
    }
    return 0;
}

report_spectra_t report_extras_spectra(const an_extras_t *x, const char *unit)
{
    report_spectra_t s = {x->have_psd ? &x->psd_res : NULL, x->have_acf ? &x->acf_res : NULL,
                          unit};
    return s;
}
