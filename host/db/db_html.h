/* `tg8a db report --html`: one self-contained page for a quality engineer (no network: inline
 * CSS and SVG): the yield summary, yield over time, histograms of ARW, bias and bias instability
 * against their limits, capability per check, the failure reasons, the failures table and, per
 * unit, its test history with a link from every mention of the unit. */
#ifndef HOST_DB_DB_HTML_H
#define HOST_DB_DB_HTML_H

#include <stdio.h>

#include "db/db.h"
#include "db/db_yield.h"

/** \brief Writes the page. title: the heading (e.g. the database's name). */
void dbh_report(FILE *f, const db_rows_t *rows, const dby_t *y, const char *title);

#endif
