/* The PSD and autocorrelation tables of `tg8a analyze` and its plots (--plot, --plot-psd,
 * --plot-acf) from what analyze/an_extras.h computed. */
#ifndef HOST_REPORT_REPORT_EXTRAS_H
#define HOST_REPORT_REPORT_EXTRAS_H

#include <stddef.h>
#include <stdio.h>

#include "analyze/an_extras.h"
#include "report/report_spectra.h"

/** \brief Checks the plot options (file names); 0, or -1 with a message. */
int report_extras_check(const an_extras_t *x, char *msg, size_t msglen);

/** \brief The table sections of what was computed, in the rate unit (NULL: "rate units"). */
void report_extras_table(FILE *f, const an_extras_t *x, const char *unit);

/** \brief Writes the plots asked for (title above each; NULL: plot_default_title of o and d; the
 *         unit and the noise fit from d); 0, or -1 with a message. */
int report_extras_plots(const an_extras_t *x, const char *title, const an_opts_t *o,
                        const an_data_t *d, const an_result_t *r, char *msg, size_t msglen);

/** \brief The PSD and ACF sections for report_json_with (NULL members: not computed), their
 *         units from the rate unit (NULL: "rate units"). */
report_spectra_t report_extras_spectra(const an_extras_t *x, const char *unit);

#endif
