/* The PSD and autocorrelation sections of `tg8a analyze`'s table and JSON output. */
#ifndef HOST_REPORT_REPORT_SPECTRA_H
#define HOST_REPORT_REPORT_SPECTRA_H

#include <stdio.h>

#include "base/json.h"
#include "stats/acf.h"
#include "stats/psd.h"

/** What the JSON writer appends: either may be NULL (written as null). */
typedef struct {
    const psd_result_t *psd;
    const acf_result_t *acf;
    const char *unit; /* the rate unit ("deg/s"); NULL: "rate units" */
} report_spectra_t;

/** \brief Table sections (after the deviation table): the PSD's log bins and IEEE 952 terms,
 *         in the rate unit (NULL: "rate units"). */
void report_psd_table(FILE *f, const psd_result_t *p, const char *unit);

/** \brief Table section: the Gauss-Markov fits and a short list of R(k), in the rate unit
 *         (NULL: "rate units"). */
void report_acf_table(FILE *f, const acf_result_t *a, const char *unit);

/** \brief The JSON members "psd" and "autocorrelation" (ctx: report_spectra_t), written through
 *         j into the object it has open (report_json_with's extra). */
void report_spectra_json(json_t *j, const void *ctx);

#endif
