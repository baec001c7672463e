/* Text, JSON and CSV views of the production database (`tg8a db list|show|export|yield`). */
#ifndef HOST_DB_DB_OUT_H
#define HOST_DB_DB_OUT_H

#include <stdio.h>

#include "db/db.h"
#include "db/db_yield.h"

/** \brief One line per test (table) or a JSON array of the records' summary fields. */
void dbo_list(FILE *f, const db_rows_t *rows, int json);

/** \brief Every test of one unit with each check's value, limit and result (or JSON). */
void dbo_show(FILE *f, const db_rows_t *rows, int json);

/** \brief Every record as CSV: the stored columns, then per check result, reason and value. */
void dbo_csv(FILE *f, const db_rows_t *rows);

/** \brief The yield report (or JSON). Nothing in it depends on the backend. */
void dbo_yield(FILE *f, const dby_t *y, int json);


/** \brief A number for JSON: %.17g, or null when not finite. */
void dbo_json_num(FILE *f, double v);

/** \brief The names of the failed checks ("arw, bias"), or "-" for none. */
void dbo_failed_names(const db_rec_t *r, char *buf, size_t cap);

#endif
