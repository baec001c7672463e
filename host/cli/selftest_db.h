/* tg8a selftest's production-line side: the unit's identity and the limits file's SHA-256 in
 * the record, the record stored through the station's spool into the database (--db), and the
 * check that the limits fit the test time (--check-limits, and a warning on every run). Kept out
 * of cmd_selftest.c so the command's own file only gains its options. */
#ifndef HOST_CLI_SELFTEST_DB_H
#define HOST_CLI_SELFTEST_DB_H

#include <stdio.h>

#include "db/db.h"
#include "selftest/st_limits.h"
#include "tg8a_selftest.h"

typedef struct {
    const char *serial, *station, *operator_id, *lot; /* NULL: not given */
    const char *db;     /* --db target (NULL: no database) */
    const char *spool;  /* --spool (NULL: the default of the target) */
    const char *limits; /* the limits file */
    char limits_sha256[65];
    db_rec_t rec;       /* the record as stored (valid after stdb_store) */
    int have_rec;
    char stored[1200];  /* where it went, for the report */
} stdb_t;

/**
 * \brief Checks the identity options and hashes the limits file, before the run (a bad option
 *        must not cost a test). Returns 0, or -1 with a message.
 */
int stdb_prepare(stdb_t *s, char *msg, size_t msglen);

/**
 * \brief Builds the record and, with --db, appends it to the spool, then moves the spool into the
 *        database. A database that cannot be reached leaves the record in the spool with a
 *        warning (the verdict stands); 0. -1 (message printed) only when the record could be
 *        kept nowhere, or the identity is incomplete for --db.
 */
int stdb_store(stdb_t *s, const tg8a_selftest_result_t *r, const char *input, const char *unit,
               double rate_hz, int quiet);

/**
 * \brief With --serial: puts the serial number and the limits' SHA-256 into the MCU record (lib
 *        record version 2), so the record is traceable by itself. Without, the record stays what
 *        the library computed (the sensor's own record has no identity either).
 */
void stdb_identify(const stdb_t *s, tg8a_selftest_result_t *r);

/** \brief The identity keys for the JSON object (each line starts with ",\n  "). */
void stdb_json(FILE *f, const stdb_t *s);

/** \brief The identity lines of the table view. */
void stdb_table(FILE *f, const stdb_t *s);

/**
 * \brief `--check-limits`: prints per key the shortest measuring time that decides and whether
 *        duration_min_s is enough. Returns the exit status: 0 all fit, 1 one does not, 2 error.
 */
int stdb_check_limits(const char *limits, double rate_hz, int json);

/** \brief The run's warning: one line per key whose duration_min_s is too short. */
void stdb_warn_limits(const lim_t *lim, double rate_hz);

#endif
