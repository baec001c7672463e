/* Yield and distributions of a set of self-test records (`tg8a db yield`, the HTML report):
 * yield per lot, station and day, first-pass and final yield per unit, each check's distribution
 * against its limit (mean, standard deviation, Cpk) and the most frequent failure reasons.
 * Computed in C from the rows, so SQLite and PostgreSQL give the same numbers. */
#ifndef HOST_DB_DB_YIELD_H
#define HOST_DB_DB_YIELD_H

#include <stddef.h>

#include "db/db.h"

/** One group (a lot, a station or a day). */
typedef struct {
    char key[DB_ID_MAX + 1];
    size_t tests, passed;
} dby_group_t;

/** The distribution of one check's values over the records where it was enabled. */
typedef struct {
    size_t n;            /* records with the check enabled and a finite value */
    size_t n_failed;
    double mean, std, min, max; /* NaN without values (std: below 2) */
    double lsl, usl;     /* the limits of the latest record (NaN: none); bias: -usl .. usl */
    double cpk;          /* min over the limits given of |limit - mean| / 3 std, NaN if none */
} dby_dist_t;

/** A failure reason and how often it occurred. */
typedef struct {
    int check;
    int reason;
    size_t count;
} dby_reason_t;

typedef struct {
    size_t tests, passed;          /* every test */
    size_t units, units_first_pass, units_final_pass;
    dby_group_t *lots, *stations, *days;
    size_t n_lots, n_stations, n_days;
    dby_dist_t dist[TG8A_ST_N_CHECKS];
    dby_reason_t reasons[TG8A_ST_N_CHECKS * 8];
    size_t n_reasons;              /* sorted by count, most frequent first */
    int limits_differ;             /* not every record was tested with the same limits file */
} dby_t;

/** \brief Computes everything from the rows (time order). Returns 0 or -1 (out of memory). */
int dby_compute(const db_rows_t *rows, dby_t *y);

/** \brief Frees the groups. */
void dby_free(dby_t *y);

#endif
