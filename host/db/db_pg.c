/* The PostgreSQL backend (libpq): parameters are sent as text (doubles with 17 significant
 * digits, so they arrive exact), results come back as text and are parsed by the column's type
 * (the server prints doubles with the shortest digits that round-trip, so they read back exact).
 * A failed command with a broken connection is reported like any error: the caller keeps the
 * record in its spool. */
#include <errno.h>
#include <inttypes.h>
#include <libpq-fe.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/util.h"
#include "db/db_impl.h"

/* the first line of libpq's message is the useful one */
static void pg_msg(db_t *db, const char *what, const char *err, char *msg, size_t msglen)
{
    char line[400];
    snprintf(line, sizeof line, "%s", err != NULL && err[0] != '\0' ? err : "error");
    line[strcspn(line, "\n")] = '\0';
    util_errf(msg, msglen, "%s: %s: %s", db->target, what, line);
}

static int pg_check(db_t *db, PGresult *res, const char *what, char *msg, size_t msglen)
{
    ExecStatusType st = PQresultStatus(res);
    if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) {
        return 0;
    }
    pg_msg(db, what, PQresultErrorMessage(res), msg, msglen);
    PQclear(res);
    return -1;
}

static int pg_exec(db_t *db, const char *sql, char *msg, size_t msglen)
{
    PGresult *res = PQexec((PGconn *)db->h, sql);
    if (pg_check(db, res, "command", msg, msglen) != 0) {
        return -1;
    }
    PQclear(res);
    return 0;
}

static PGresult *pg_params(db_t *db, const char *sql, const db_val_t *p, int np)
{
    char buf[64][32];
    const char *vals[64];
    if (np > 64) {
        return NULL;
    }
    for (int i = 0; i < np; i++) {
        if (p[i].null || (p[i].type == DB_T_REAL && !isfinite(p[i].d))) {
            vals[i] = NULL;
        } else if (p[i].type == DB_T_TEXT) {
            vals[i] = p[i].s;
        } else if (p[i].type == DB_T_INT) {
            snprintf(buf[i], sizeof buf[i], "%" PRId64, p[i].i);
            vals[i] = buf[i];
        } else {
            snprintf(buf[i], sizeof buf[i], "%.17g", p[i].d);
            vals[i] = buf[i];
        }
    }
    return PQexecParams((PGconn *)db->h, sql, np, NULL, vals, NULL, NULL, 0);
}

static int pg_run(db_t *db, const char *sql, const db_val_t *p, int np, long *changes, char *msg,
                  size_t msglen)
{
    PGresult *res = pg_params(db, sql, p, np);
    if (res == NULL) {
        util_errf(msg, msglen, "%s: too many parameters", db->target);
        return -1;
    }
    if (pg_check(db, res, "write", msg, msglen) != 0) {
        return -1;
    }
    if (changes != NULL) {
        *changes = strtol(PQcmdTuples(res), NULL, 10);
    }
    PQclear(res);
    return 0;
}

static int pg_query(db_t *db, const char *sql, const db_val_t *p, int np, const db_type_t *types,
                    int ncol, db_row_fn row, void *ctx, char *msg, size_t msglen)
{
    PGresult *res = pg_params(db, sql, p, np);
    if (res == NULL || ncol > 64) {
        PQclear(res);
        util_errf(msg, msglen, "%s: too many parameters or columns", db->target);
        return -1;
    }
    if (pg_check(db, res, "read", msg, msglen) != 0) {
        return -1;
    }
    if (PQnfields(res) < ncol) {
        PQclear(res);
        util_errf(msg, msglen, "%s: the query returned too few columns", db->target);
        return -1;
    }
    db_val_t v[64];
    int n = PQntuples(res);
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < ncol; c++) {
            const char *s = PQgetvalue(res, r, c);
            v[c].type = types[c];
            v[c].null = PQgetisnull(res, r, c);
            v[c].s = s;
            v[c].i = v[c].null ? 0 : strtoll(s, NULL, 10);
            v[c].d = v[c].null ? (double)NAN : strtod(s, NULL);
        }
        if (row(ctx, v, ncol) != 0) {
            PQclear(res);
            util_errf(msg, msglen, "%s: out of memory", db->target);
            return -1;
        }
    }
    PQclear(res);
    return 0;
}

static void pg_close(db_t *db)
{
    PQfinish((PGconn *)db->h);
}

static void pg_quiet(void *arg, const char *message)
{
    /* "relation already exists, skipping" from every CREATE ... IF NOT EXISTS: not news */
    (void)arg;
    (void)message;
}

static const db_ops_t pg_ops = {"postgresql", "BEGIN", pg_exec, pg_run, pg_query, pg_close};

db_t *db_pg_open(const char *url, int timeout_ms, char *msg, size_t msglen)
{
    db_t *db = calloc(1, sizeof *db);
    if (db == NULL) {
        util_errf(msg, msglen, "out of memory");
        return NULL;
    }
    db->ops = &pg_ops;
    /* the URL may carry a password: messages name only the part before '?' and after '@' */
    const char *at = strrchr(url, '@');
    snprintf(db->target, sizeof db->target, "postgresql://%s",
             at != NULL ? at + 1 : url + strcspn(url, ":") + 3);
    db->target[strcspn(db->target, "?")] = '\0';
    char tmo[16];
    snprintf(tmo, sizeof tmo, "%d", timeout_ms <= 0 ? 1 : (timeout_ms + 999) / 1000);
    const char *const keys[] = {"dbname", "connect_timeout", "application_name", NULL};
    const char *const vals[] = {url, tmo, "tg8a", NULL};
    PGconn *c = PQconnectdbParams(keys, vals, 1);
    if (c == NULL || PQstatus(c) != CONNECTION_OK) {
        pg_msg(db, "cannot connect", c != NULL ? PQerrorMessage(c) : "out of memory", msg,
               msglen);
        PQfinish(c);
        free(db);
        return NULL;
    }
    PQsetNoticeProcessor(c, pg_quiet, NULL);
    db->h = c;
    return db;
}
