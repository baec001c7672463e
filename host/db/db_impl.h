/* Inside host/db/: the backend interface behind db_t. Each backend (db_sqlite.c, db_pg.c) runs
 * SQL with typed parameters and hands rows back typed, so db.c writes every statement once. SQL
 * uses $1, $2, ... in increasing order: PostgreSQL's placeholders, which SQLite also reads as
 * numbered parameters when they first appear in that order. */
#ifndef HOST_DB_DB_IMPL_H
#define HOST_DB_DB_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "db/db.h"

/** A parameter or a column value. */
typedef struct {
    db_type_t type;
    int null;       /* SQL NULL (a non-finite double is stored as NULL) */
    const char *s;  /* TEXT */
    int64_t i;      /* INT */
    double d;       /* REAL */
} db_val_t;

typedef int (*db_row_fn)(void *ctx, const db_val_t *cols, int ncol);

typedef struct {
    const char *name;
    const char *begin_sql; /* starts a write transaction */
    int (*exec)(db_t *db, const char *sql, char *msg, size_t msglen);
    int (*run)(db_t *db, const char *sql, const db_val_t *p, int np, long *changes, char *msg,
               size_t msglen);
    int (*query)(db_t *db, const char *sql, const db_val_t *p, int np, const db_type_t *types,
                 int ncol, db_row_fn row, void *ctx, char *msg, size_t msglen);
    void (*close)(db_t *db);
} db_ops_t;

struct db {
    const db_ops_t *ops;
    void *h; /* sqlite3 * or PGconn * */
    char target[512];
};

/** \brief The SQLite backend; NULL with a message. */
db_t *db_sqlite_open(const char *path, int create, int timeout_ms, char *msg, size_t msglen);
/** \brief The PostgreSQL backend; NULL with a message. */
db_t *db_pg_open(const char *url, int timeout_ms, char *msg, size_t msglen);

#endif
