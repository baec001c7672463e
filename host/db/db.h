/* The production database of self-test records (`tg8a selftest --db`, `tg8a db ...`).
 *
 * Two backends behind one interface, with the same schema: SQLite (a file, the embedded default)
 * and PostgreSQL (a URL postgresql://... or postgres://..., for a line where several stations
 * write one database). The schema is created on first use and versioned (table tg8a_schema); a
 * database of a newer schema version is refused, never written.
 *
 * A record is one row of st_test plus one row per check in st_check, written in one
 * transaction, so a crash leaves all of it or none. Records are keyed by a uuid made when the
 * test ran: writing a record twice (a spool flushed again after a crash between the commit and
 * the spool's truncation) keeps one copy.
 *
 * Reports are computed here from the rows, not by SQL, so the two backends give the same
 * numbers by construction: every row is read back exactly (SQLite's doubles natively, PostgreSQL's
 * text form with the shortest round-trip digits) and the same C code aggregates them.
 */
#ifndef HOST_DB_DB_H
#define HOST_DB_DB_H

#include <stddef.h>
#include <stdint.h>

#include "selftest/st_names.h"
#include "tg8a_selftest.h"

/** Schema version this tool writes and reads. */
#define DB_SCHEMA_VERSION 1
/** Longest identity field (serial, station, operator, lot), bytes. */
#define DB_ID_MAX 63

/** One check of a record. */
typedef struct {
    int64_t enabled;  /* 0/1 */
    int64_t failed;   /* 0/1 */
    int64_t reason;   /* tg8a_selftest_reason_t */
    double value;     /* the measured value compared with the limit (NaN: none) */
    double limit_lo;  /* lower limit applied (NaN: none) */
    double limit_hi;  /* upper limit applied (NaN: none) */
} db_check_t;

/** One self-test record as stored. Text fields are NUL-terminated. */
typedef struct {
    char uuid[40];
    char serial[DB_ID_MAX + 1];
    char station[DB_ID_MAX + 1];
    char operator_id[DB_ID_MAX + 1];
    char lot[DB_ID_MAX + 1];
    char utc[32];            /* 2026-12-16T19:02:00.123Z: sorts as time */
    char tool[32];           /* "tg8a 1.0.0" */
    char limits_path[256];
    char limits_sha256[65];
    char input[256];
    char unit[32];
    double rate_hz;
    int64_t passed, state, checked, failed, bi_kind;
    int64_t n_samples, n_valid, n_invalid, n_warmup, frame_errors, counter_errors;
    double duration_s, bias, bias_std, arw, arw_lo, arw_hi, arw_tau;
    double bias_instability, bias_instability_unc, temp_min, temp_max, temp_mean;
    char record_hex[2 * 400 + 1]; /* the MCU's serialised record (lib/tg8a_selftest) in hex */
    db_check_t check[TG8A_ST_N_CHECKS];
} db_rec_t;

/* The checks' and reasons' names are selftest/st_names.h's (st_check_name, st_reason_name). */

/* ---- the columns of st_test, in one table that drives SQL, the spool and CSV ---- */
typedef enum { DB_T_TEXT, DB_T_INT, DB_T_REAL } db_type_t;
typedef struct {
    const char *name;
    db_type_t type;
    size_t offset; /* in db_rec_t */
    size_t size;   /* TEXT: buffer size */
} db_field_t;
/** The record's scalar columns (checks excluded), in storage order. */
extern const db_field_t db_fields[];
/** Number of entries of db_fields. */
extern const size_t db_n_fields;

/**
 * \brief Fills a record from a self-test result and its identity; makes the uuid and the UTC
 *        time. ids: serial (required), station, operator, lot (NULL: empty). Returns 0, or -1 with
 *        a message (an empty or too long serial, a control character in an id).
 */
int db_rec_from_result(db_rec_t *rec, const tg8a_selftest_result_t *r, const char *serial,
                       const char *station, const char *operator_id, const char *lot,
                       const char *limits_path, const char *limits_sha256, const char *input,
                       const char *unit, double rate_hz, char *msg, size_t msglen);

/** \brief 0 when s is a valid identity (1..DB_ID_MAX printable bytes, no control chars). */
int db_id_check(const char *what, const char *s, int required, char *msg, size_t msglen);

/* ---- connections ---- */
typedef struct db db_t;

/** \brief 1 when target names a PostgreSQL database (postgresql:// or postgres://). */
int db_is_pg(const char *target);

/**
 * \brief Opens a database. create: make the file (SQLite) and the schema when missing (writers);
 *        readers open an existing database only. timeout_ms: how long a locked SQLite database
 *        is waited for (also PostgreSQL's connect timeout, rounded up to whole seconds).
 *        Returns NULL with a message.
 */
db_t *db_open(const char *target, int create, int timeout_ms, char *msg, size_t msglen);

/** \brief Closes (NULL is fine). */
void db_close(db_t *db);

/**
 * \brief Writes one record in one transaction. Returns 1 written, 0 already there (same uuid),
 *        -1 error with a message (nothing written).
 */
int db_insert(db_t *db, const db_rec_t *rec, char *msg, size_t msglen);

/** A set of records read back, in time order. */
typedef struct {
    db_rec_t *rec;
    size_t n, cap;
} db_rows_t;

/** \brief Reads every record (serial: only that unit's; NULL: all). Returns 0 or -1 (msg). */
int db_load(db_t *db, const char *serial, db_rows_t *rows, char *msg, size_t msglen);

/** \brief Frees the rows. */
void db_rows_free(db_rows_t *rows);

/** \brief Backend name ("sqlite", "postgresql"). */
const char *db_backend(const db_t *db);

#endif
