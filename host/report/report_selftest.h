/* Output of `tg8a selftest`: the table of checks with the verdict, and the JSON object that
 * carries every field of the serialised self-test record (docs/DESIGN.md section 10), read back
 * from its bytes, with the bytes in hex. Only the library's self-test result goes in: the
 * self-test pipeline shares nothing with analyze's (docs/DESIGN.md section 2.3).
 */
#ifndef HOST_REPORT_REPORT_SELFTEST_H
#define HOST_REPORT_REPORT_SELFTEST_H

#include <stdio.h>

#include "tg8a_selftest.h"

/** What the input was, for the report. */
typedef struct {
    const char *name;   /* file name, "stdin" or the port */
    const char *format; /* the input format's name */
    double rate_hz;
    char unit[32];      /* the rate unit */
} report_selftest_input_t;

/** \brief The table: input, limits, run, one line per check, the verdict line. */
void report_selftest_table(FILE *f, const report_selftest_input_t *in, const char *limits,
                           const tg8a_selftest_result_t *r);

/** \brief The JSON object: verdict, checks, and the record's fields read back from its bytes. */
void report_selftest_json(FILE *f, const report_selftest_input_t *in, const char *limits,
                          const tg8a_selftest_result_t *r);

#endif
