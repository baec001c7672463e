/* Output of `tg8a analyze`: the aligned table (default), CSV and JSON (DESIGN.md section 4). */
#ifndef HOST_REPORT_REPORT_H
#define HOST_REPORT_REPORT_H

#include <stdio.h>

#include "analyze/analysis.h"
#include "base/json.h"

/** The CSV header, exactly as the contract fixes it. */
#define REPORT_CSV_HEADER "statistic,m,tau_s,value,n_terms,ci_lo,ci_hi"

/** \brief The aligned table: header lines, then one row per statistic and m. */
void report_table(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r);

/** \brief CSV: REPORT_CSV_HEADER, then one row per statistic and m (numbers with %.17g). */
void report_csv(FILE *f, const an_result_t *r);

/** \brief JSON: the contract's object (numbers with %.17g, strings escaped). */
void report_json(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r);

/** \brief report_json, with extra(j, ctx) writing more members of the top-level object (keys
 *         and values through j) before it closes. */
void report_json_with(FILE *f, const an_opts_t *o, const an_data_t *d, const an_result_t *r,
                      void (*extra)(json_t *j, const void *ctx), const void *ctx);

#endif
