/* The station's local spool of self-test records: every record is appended here (and synced)
 * before the database is tried, so a lost connection, a locked database or a crash never loses
 * one. `tg8a db flush` (and every later `tg8a selftest --db`) moves what the spool holds into the
 * database; records are keyed by uuid, so one flushed twice is stored once.
 *
 * Format: one line per record, "T8SP1" then tab-separated key=value fields (the db_fields
 * columns, then c0..c7 for the checks as enabled,failed,reason,value,limit_lo,limit_hi), then
 * "crc=XXXXXXXX", the CRC-32 of everything before that field. Tab, newline, CR and '%' in a
 * value are written as %09, %0a, %0d and %25. A line whose CRC does not check (a write torn by
 * a crash) is never read as a record: flush moves it to SPOOL.bad and says so.
 */
#ifndef HOST_DB_DB_SPOOL_H
#define HOST_DB_DB_SPOOL_H

#include <stddef.h>

#include "db/db.h"

/** \brief Encodes a record as one spool line with its newline (buf: at least 8192). */
int dbs_encode(const db_rec_t *rec, char *buf, size_t cap);

/**
 * \brief Decodes one line (without its newline). Returns 0, or -1 with a message for a damaged
 *        line (bad CRC, a missing or malformed field).
 */
int dbs_decode(const char *line, db_rec_t *rec, char *msg, size_t msglen);

/**
 * \brief Appends a record to the spool file (created if missing) with one write, then fsync.
 *        Returns 0, or -1 with a message.
 */
int dbs_append(const char *path, const db_rec_t *rec, char *msg, size_t msglen);

/** Result of a flush. */
typedef struct {
    size_t n_records;  /* good records the spool held */
    size_t n_written;  /* of them new in the database */
    size_t n_present;  /* already there (flushed before) */
    size_t n_damaged;  /* damaged lines moved to SPOOL.bad */
} dbs_flush_t;

/**
 * \brief Writes every record of the spool into db and empties the spool if all got in (a
 *        missing or empty spool is nothing to do). On an error the spool is kept whole.
 *        Holds an exclusive lock on the spool meanwhile. Returns 0, or -1 with a message.
 */
int dbs_flush(const char *path, db_t *db, dbs_flush_t *res, char *msg, size_t msglen);

/** \brief The default spool of a database target: FILE.spool for SQLite, tg8a.spool for a URL. */
void dbs_default_path(const char *target, char *buf, size_t cap);

#endif
