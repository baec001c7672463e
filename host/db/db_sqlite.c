/* The SQLite backend: a file on the station, WAL mode (readers never block the writer, and a
 * second station's writer waits for the lock instead of failing), synchronous=FULL so that a
 * committed record survives a power loss, and a busy timeout for a locked file. */
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/util.h"
#include "db/db_impl.h"

static int sq_fail(db_t *db, const char *what, char *msg, size_t msglen)
{
    util_errf(msg, msglen, "%s: %s: %s", db->target, what, sqlite3_errmsg((sqlite3 *)db->h));
    return -1;
}

static int sq_exec(db_t *db, const char *sql, char *msg, size_t msglen)
{
    char *err = NULL;
    if (sqlite3_exec((sqlite3 *)db->h, sql, NULL, NULL, &err) != SQLITE_OK) {
        util_errf(msg, msglen, "%s: %s", db->target, err != NULL ? err : "error");
        sqlite3_free(err);
        return -1;
    }
    return 0;
}

static int sq_prepare(db_t *db, const char *sql, const db_val_t *p, int np, sqlite3_stmt **st,
                      char *msg, size_t msglen)
{
    if (sqlite3_prepare_v2((sqlite3 *)db->h, sql, -1, st, NULL) != SQLITE_OK) {
        return sq_fail(db, "prepare", msg, msglen);
    }
    for (int i = 0; i < np; i++) {
        int rc;
        if (p[i].null || (p[i].type == DB_T_TEXT && p[i].s == NULL)) {
            rc = sqlite3_bind_null(*st, i + 1);
        } else if (p[i].type == DB_T_TEXT) {
            rc = sqlite3_bind_text(*st, i + 1, p[i].s, -1, SQLITE_TRANSIENT);
        } else if (p[i].type == DB_T_INT) {
            rc = sqlite3_bind_int64(*st, i + 1, p[i].i);
        } else {
            rc = sqlite3_bind_double(*st, i + 1, p[i].d);
        }
        if (rc != SQLITE_OK) {
            sqlite3_finalize(*st);
            return sq_fail(db, "bind", msg, msglen);
        }
    }
    return 0;
}

static int sq_run(db_t *db, const char *sql, const db_val_t *p, int np, long *changes, char *msg,
                  size_t msglen)
{
    sqlite3_stmt *st;
    if (sq_prepare(db, sql, p, np, &st, msg, msglen) != 0) {
        return -1;
    }
    int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) {
        return sq_fail(db, "write", msg, msglen);
    }
    if (changes != NULL) {
        *changes = (long)sqlite3_changes((sqlite3 *)db->h);
    }
    return 0;
}

static int sq_query(db_t *db, const char *sql, const db_val_t *p, int np, const db_type_t *types,
                    int ncol, db_row_fn row, void *ctx, char *msg, size_t msglen)
{
    sqlite3_stmt *st;
    if (sq_prepare(db, sql, p, np, &st, msg, msglen) != 0) {
        return -1;
    }
    db_val_t v[64];
    if (ncol > 64) {
        sqlite3_finalize(st);
        util_errf(msg, msglen, "%s: too many columns", db->target);
        return -1;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        for (int c = 0; c < ncol; c++) {
            v[c].type = types[c];
            v[c].null = sqlite3_column_type(st, c) == SQLITE_NULL;
            v[c].s = (const char *)sqlite3_column_text(st, c);
            v[c].i = sqlite3_column_int64(st, c);
            v[c].d = sqlite3_column_double(st, c);
            if (types[c] == DB_T_TEXT && v[c].s == NULL) {
                v[c].s = "";
            }
        }
        if (row(ctx, v, ncol) != 0) {
            sqlite3_finalize(st);
            util_errf(msg, msglen, "%s: out of memory", db->target);
            return -1;
        }
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
        return sq_fail(db, "read", msg, msglen);
    }
    return 0;
}

static void sq_close(db_t *db)
{
    sqlite3_close((sqlite3 *)db->h);
}

static const db_ops_t sq_ops = {"sqlite", "BEGIN IMMEDIATE", sq_exec, sq_run, sq_query, sq_close};

db_t *db_sqlite_open(const char *path, int create, int timeout_ms, char *msg, size_t msglen)
{
    if (!create && access(path, F_OK) != 0) {
        util_errf(msg, msglen, "%s: no such database (tg8a selftest --db creates it)", path);
        return NULL;
    }
    db_t *db = calloc(1, sizeof *db);
    if (db == NULL) {
        util_errf(msg, msglen, "out of memory");
        return NULL;
    }
    db->ops = &sq_ops;
    snprintf(db->target, sizeof db->target, "%s", path);
    sqlite3 *h = NULL;
    int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
    if (sqlite3_open_v2(path, &h, flags, NULL) != SQLITE_OK) {
        util_errf(msg, msglen, "%s: %s", path, h != NULL ? sqlite3_errmsg(h) : "cannot open");
        sqlite3_close(h);
        free(db);
        return NULL;
    }
    db->h = h;
    sqlite3_busy_timeout(h, timeout_ms);
    /* WAL must be set outside a transaction; it persists in the file. A reader that cannot take
     * the lock now still reads (the mode is already set by the first writer). */
    if (sq_exec(db, "PRAGMA journal_mode=WAL", msg, msglen) != 0 && create) {
        sq_close(db);
        free(db);
        return NULL;
    }
    if (sq_exec(db, "PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON", msg, msglen) != 0) {
        sq_close(db);
        free(db);
        return NULL;
    }
    return db;
}
