/* The database interface (db.h): the record's columns, the schema, writing one record in one
 * transaction and reading records back, on either backend. */
#include "db/db.h"

#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "base/util.h"
#include "db/db_impl.h"
#include "selftest/st_names.h"

#define TXT(f) {#f, DB_T_TEXT, offsetof(db_rec_t, f), sizeof(((db_rec_t *)0)->f)}
#define INT(f) {#f, DB_T_INT, offsetof(db_rec_t, f), sizeof(int64_t)}
#define REAL(f) {#f, DB_T_REAL, offsetof(db_rec_t, f), sizeof(double)}
/* uuid first: it is the primary key. Adding a column is a new schema version. */
const db_field_t db_fields[] = {
    TXT(uuid), TXT(serial), TXT(station), TXT(operator_id), TXT(lot), TXT(utc), TXT(tool),
    TXT(limits_path), TXT(limits_sha256), TXT(input), TXT(unit), REAL(rate_hz), INT(passed),
    INT(state), INT(checked), INT(failed), INT(bi_kind), INT(n_samples), INT(n_valid),
    INT(n_invalid), INT(n_warmup), INT(frame_errors), INT(counter_errors), REAL(duration_s),
    REAL(bias), REAL(bias_std), REAL(arw), REAL(arw_lo), REAL(arw_hi), REAL(arw_tau),
    REAL(bias_instability), REAL(bias_instability_unc), REAL(temp_min), REAL(temp_max),
    REAL(temp_mean), TXT(record_hex)};
const size_t db_n_fields = sizeof db_fields / sizeof db_fields[0];

int db_id_check(const char *what, const char *s, int required, char *msg, size_t msglen)
{
    if (s == NULL || s[0] == '\0') {
        if (required) {
            util_errf(msg, msglen, "%s is required", what);
            return -1;
        }
        return 0;
    }
    size_t n = strlen(s);
    if (n > DB_ID_MAX) {
        util_errf(msg, msglen, "%s '%.20s...' is longer than %d bytes", what, s, DB_ID_MAX);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c == 0x7f) {
            util_errf(msg, msglen, "%s contains a control character", what);
            return -1;
        }
    }
    return 0;
}

static void copy_text(char *dst, size_t cap, const char *s)
{
    snprintf(dst, cap, "%s", s != NULL ? s : "");
}

/* A random (version 4) uuid from the kernel's generator; a clock-and-pid one if that fails. */
static void make_uuid(char out[40])
{
    uint8_t b[16];
    int fd = open("/dev/urandom", O_RDONLY);
    ssize_t got = fd >= 0 ? read(fd, b, sizeof b) : -1;
    if (fd >= 0) {
        close(fd);
    }
    if (got != (ssize_t)sizeof b) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        uint64_t x = (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
        uint64_t y = (uint64_t)getpid() * 0x9E3779B97F4A7C15u ^ x;
        for (int i = 0; i < 8; i++) {
            b[i] = (uint8_t)(x >> (8 * i));
            b[8 + i] = (uint8_t)(y >> (8 * i));
        }
    }
    b[6] = (uint8_t)((b[6] & 0x0Fu) | 0x40u);
    b[8] = (uint8_t)((b[8] & 0x3Fu) | 0x80u);
    snprintf(out, 40,
             "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0], b[1],
             b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14],
             b[15]);
}

/* Now in UTC, or TG8A_UTC (YYYY-MM-DDTHH:MM:SS[.fff]Z) when set: tests and imports of runs
 * made elsewhere give the time the unit was tested. */
static int utc_now(char out[32], char *msg, size_t msglen)
{
    const char *e = getenv("TG8A_UTC");
    if (e != NULL && e[0] != '\0') {
        int y, mo, d, h, mi, s;
        if (strlen(e) >= 32 || sscanf(e, "%4d-%2d-%2dT%2d:%2d:%2d", &y, &mo, &d, &h, &mi, &s) != 6 ||
            e[strlen(e) - 1] != 'Z') {
            util_errf(msg, msglen, "TG8A_UTC '%s' is not YYYY-MM-DDTHH:MM:SSZ", e);
            return -1;
        }
        snprintf(out, 32, "%s", e);
        return 0;
    }
    struct timespec ts;
    struct tm tm;
    clock_gettime(CLOCK_REALTIME, &ts);
    gmtime_r(&ts.tv_sec, &tm);
    char b[24];
    strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(out, 32, "%s.%03dZ", b, (int)(ts.tv_nsec / 1000000));
    return 0;
}

int db_rec_from_result(db_rec_t *rec, const tg8a_selftest_result_t *r, const char *serial,
                       const char *station, const char *operator_id, const char *lot,
                       const char *limits_path, const char *limits_sha256, const char *input,
                       const char *unit, double rate_hz, char *msg, size_t msglen)
{
    if (db_id_check("--serial", serial, 1, msg, msglen) != 0 ||
        db_id_check("--station", station, 0, msg, msglen) != 0 ||
        db_id_check("--operator", operator_id, 0, msg, msglen) != 0 ||
        db_id_check("--lot", lot, 0, msg, msglen) != 0) {
        return -1;
    }
    memset(rec, 0, sizeof *rec);
    make_uuid(rec->uuid);
    if (utc_now(rec->utc, msg, msglen) != 0) {
        return -1;
    }
    copy_text(rec->serial, sizeof rec->serial, serial);
    copy_text(rec->station, sizeof rec->station, station);
    copy_text(rec->operator_id, sizeof rec->operator_id, operator_id);
    copy_text(rec->lot, sizeof rec->lot, lot);
    snprintf(rec->tool, sizeof rec->tool, "tg8a %d.%d.%d", TG8A_VERSION / 10000,
             TG8A_VERSION / 100 % 100, TG8A_VERSION % 100);
    copy_text(rec->limits_path, sizeof rec->limits_path, limits_path);
    copy_text(rec->limits_sha256, sizeof rec->limits_sha256, limits_sha256);
    copy_text(rec->input, sizeof rec->input, input);
    copy_text(rec->unit, sizeof rec->unit, unit);
    rec->rate_hz = rate_hz;
    rec->passed = r->passed ? 1 : 0;
    rec->state = (int64_t)r->state;
    rec->checked = r->checked;
    rec->failed = r->failed;
    rec->bi_kind = (int64_t)r->bi_kind;
    rec->n_samples = (int64_t)r->n_samples;
    rec->n_valid = (int64_t)r->n_valid;
    rec->n_invalid = (int64_t)r->n_invalid;
    rec->n_warmup = (int64_t)r->n_warmup;
    rec->frame_errors = r->frame_errors;
    rec->counter_errors = r->counter_errors;
    rec->duration_s = r->duration_s;
    rec->bias = r->bias;
    rec->bias_std = r->bias_std;
    rec->arw = r->arw;
    rec->arw_lo = r->arw_lo;
    rec->arw_hi = r->arw_hi;
    rec->arw_tau = r->arw_tau;
    rec->bias_instability = r->bias_instability;
    rec->bias_instability_unc = r->bias_instability_unc;
    rec->temp_min = r->temp_min;
    rec->temp_max = r->temp_max;
    rec->temp_mean = r->temp_mean;
    uint8_t bytes[400];
    size_t len = 0;
    if (tg8a_selftest_serialize(r, bytes, sizeof bytes, &len) == TG8A_OK) {
        for (size_t i = 0; i < len; i++) {
            snprintf(rec->record_hex + 2 * i, 3, "%02x", bytes[i]);
        }
    }
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        db_check_t *k = &rec->check[c];
        k->enabled = (r->checked >> c) & 1u;
        k->failed = (r->failed >> c) & 1u;
        k->reason = r->reason[c];
        k->value = st_check_value(r, c);
        k->limit_lo = (double)NAN;
        k->limit_hi = (double)NAN;
        if (k->enabled) {
            /* only the limits that apply: duration and temperature have a lower one */
            if (c == TG8A_ST_CHECK_DURATION || c == TG8A_ST_CHECK_TEMPERATURE) {
                k->limit_lo = r->limit_lo[c];
            }
            if (c != TG8A_ST_CHECK_DURATION) {
                k->limit_hi = r->limit_hi[c];
            }
        }
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Schema
 */

static const char *sql_type(db_type_t t)
{
    return t == DB_T_TEXT ? "TEXT NOT NULL" : t == DB_T_INT ? "BIGINT" : "DOUBLE PRECISION";
}

static const char check_table[] =
    "CREATE TABLE IF NOT EXISTS st_check (test_uuid TEXT NOT NULL REFERENCES st_test(uuid), "
    "idx BIGINT NOT NULL, name TEXT NOT NULL, enabled BIGINT, failed BIGINT, reason BIGINT, "
    "value DOUBLE PRECISION, limit_lo DOUBLE PRECISION, limit_hi DOUBLE PRECISION, "
    "PRIMARY KEY (test_uuid, idx))";

static int one_int(void *ctx, const db_val_t *v, int n)
{
    (void)n;
    *(int64_t *)ctx = v[0].null ? -1 : v[0].i;
    return 0;
}

static int rollback(db_t *db)
{
    char m[64];
    return db->ops->exec(db, "ROLLBACK", m, sizeof m);
}

static int schema(db_t *db, int create, char *msg, size_t msglen)
{
    const db_type_t ti = DB_T_INT;
    int64_t v = -1;
    if (!create) {
        if (db->ops->query(db, "SELECT max(version) FROM tg8a_schema", NULL, 0, &ti, 1, one_int,
                           &v, msg, msglen) != 0) {
            util_errf(msg, msglen, "%s: not a tg8a database (no schema table)", db->target);
            return -1;
        }
    } else {
        char sql[4096];
        size_t at = (size_t)snprintf(sql, sizeof sql, "CREATE TABLE IF NOT EXISTS st_test (");
        for (size_t i = 0; i < db_n_fields && at < sizeof sql; i++) {
            at += (size_t)snprintf(sql + at, sizeof sql - at, "%s%s %s%s", i ? ", " : "",
                                   db_fields[i].name, sql_type(db_fields[i].type),
                                   i == 0 ? " PRIMARY KEY" : "");
        }
        snprintf(sql + at, sizeof sql - at, ")");
        if (db->ops->exec(db, db->ops->begin_sql, msg, msglen) != 0) {
            return -1;
        }
        /* PostgreSQL: two stations creating the schema at once would collide in the catalog;
         * a transaction-scoped advisory lock puts them in turn */
        int pg = strcmp(db->ops->name, "postgresql") == 0;
        if ((pg && db->ops->exec(db, "SELECT pg_advisory_xact_lock(80810010)", msg, msglen) != 0) ||
            db->ops->exec(db, "CREATE TABLE IF NOT EXISTS tg8a_schema (version BIGINT NOT NULL)",
                          msg, msglen) != 0 ||
            db->ops->exec(db, sql, msg, msglen) != 0 ||
            db->ops->exec(db, check_table, msg, msglen) != 0 ||
            db->ops->exec(db, "CREATE INDEX IF NOT EXISTS st_test_serial ON st_test (serial)",
                          msg, msglen) != 0 ||
            db->ops->exec(db, "CREATE INDEX IF NOT EXISTS st_test_utc ON st_test (utc)", msg,
                          msglen) != 0 ||
            db->ops->query(db, "SELECT max(version) FROM tg8a_schema", NULL, 0, &ti, 1, one_int,
                           &v, msg, msglen) != 0) {
            rollback(db);
            return -1;
        }
        if (v < 0) {
            db_val_t p = {DB_T_INT, 0, NULL, DB_SCHEMA_VERSION, 0.0};
            if (db->ops->run(db, "INSERT INTO tg8a_schema (version) VALUES ($1)", &p, 1, NULL,
                             msg, msglen) != 0) {
                rollback(db);
                return -1;
            }
            v = DB_SCHEMA_VERSION;
        }
        if (db->ops->exec(db, "COMMIT", msg, msglen) != 0) {
            rollback(db);
            return -1;
        }
    }
    if (v != DB_SCHEMA_VERSION) {
        util_errf(msg, msglen, "%s: schema version %" PRId64 ", this tool knows version %d%s",
                  db->target, v, DB_SCHEMA_VERSION,
                  v > DB_SCHEMA_VERSION ? " (a newer tg8a wrote it)" : "");
        return -1;
    }
    return 0;
}

int db_is_pg(const char *target)
{
    return strncmp(target, "postgresql://", 13) == 0 || strncmp(target, "postgres://", 11) == 0;
}

db_t *db_open(const char *target, int create, int timeout_ms, char *msg, size_t msglen)
{
    db_t *db = db_is_pg(target) ? db_pg_open(target, timeout_ms, msg, msglen)
                                : db_sqlite_open(target, create, timeout_ms, msg, msglen);
    if (db == NULL) {
        return NULL;
    }
    if (schema(db, create, msg, msglen) != 0) {
        db_close(db);
        return NULL;
    }
    return db;
}

void db_close(db_t *db)
{
    if (db != NULL) {
        db->ops->close(db);
        free(db);
    }
}

const char *db_backend(const db_t *db)
{
    return db->ops->name;
}

/* ---------------------------------------------------------------------------------------------
 * Records
 */

static db_val_t field_val(const db_rec_t *r, const db_field_t *f)
{
    const char *base = (const char *)r + f->offset;
    db_val_t v = {f->type, 0, NULL, 0, 0.0};
    if (f->type == DB_T_TEXT) {
        v.s = base;
    } else if (f->type == DB_T_INT) {
        memcpy(&v.i, base, sizeof v.i);
    } else {
        memcpy(&v.d, base, sizeof v.d);
        v.null = !isfinite(v.d);
    }
    return v;
}

static db_val_t real_val(double d)
{
    db_val_t v = {DB_T_REAL, !isfinite(d), NULL, 0, d};
    return v;
}

static db_val_t int_val(int64_t i)
{
    db_val_t v = {DB_T_INT, 0, NULL, i, 0.0};
    return v;
}

int db_insert(db_t *db, const db_rec_t *rec, char *msg, size_t msglen)
{
    char sql[4096];
    size_t at = (size_t)snprintf(sql, sizeof sql, "INSERT INTO st_test (");
    for (size_t i = 0; i < db_n_fields; i++) {
        at += (size_t)snprintf(sql + at, sizeof sql - at, "%s%s", i ? ", " : "", db_fields[i].name);
    }
    at += (size_t)snprintf(sql + at, sizeof sql - at, ") VALUES (");
    for (size_t i = 0; i < db_n_fields; i++) {
        at += (size_t)snprintf(sql + at, sizeof sql - at, "%s$%zu", i ? ", " : "", i + 1);
    }
    snprintf(sql + at, sizeof sql - at, ") ON CONFLICT (uuid) DO NOTHING");
    db_val_t p[64];
    for (size_t i = 0; i < db_n_fields; i++) {
        p[i] = field_val(rec, &db_fields[i]);
    }
    if (db->ops->exec(db, db->ops->begin_sql, msg, msglen) != 0) {
        return -1;
    }
    long changes = 0;
    if (db->ops->run(db, sql, p, (int)db_n_fields, &changes, msg, msglen) != 0) {
        rollback(db);
        return -1;
    }
    if (changes == 1) {
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            const db_check_t *k = &rec->check[c];
            db_val_t q[9] = {{DB_T_TEXT, 0, rec->uuid, 0, 0.0}, int_val(c),
                             {DB_T_TEXT, 0, st_check_name[c], 0, 0.0}, int_val(k->enabled),
                             int_val(k->failed), int_val(k->reason), real_val(k->value),
                             real_val(k->limit_lo), real_val(k->limit_hi)};
            if (db->ops->run(db,
                             "INSERT INTO st_check (test_uuid, idx, name, enabled, failed, reason, "
                             "value, limit_lo, limit_hi) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
                             q, 9, NULL, msg, msglen) != 0) {
                rollback(db);
                return -1;
            }
        }
    }
    if (db->ops->exec(db, "COMMIT", msg, msglen) != 0) {
        rollback(db);
        return -1;
    }
    return changes == 1 ? 1 : 0;
}

static int rows_push(db_rows_t *rows)
{
    if (rows->n == rows->cap) {
        size_t cap = rows->cap ? 2 * rows->cap : 64;
        db_rec_t *p = realloc(rows->rec, cap * sizeof *p);
        if (p == NULL) {
            return -1;
        }
        rows->rec = p;
        rows->cap = cap;
    }
    memset(&rows->rec[rows->n], 0, sizeof rows->rec[0]);
    rows->n++;
    return 0;
}

static int test_row(void *ctx, const db_val_t *v, int n)
{
    db_rows_t *rows = ctx;
    if (rows_push(rows) != 0) {
        return -1;
    }
    db_rec_t *r = &rows->rec[rows->n - 1];
    for (int i = 0; i < n; i++) {
        const db_field_t *f = &db_fields[i];
        char *dst = (char *)r + f->offset;
        if (f->type == DB_T_TEXT) {
            snprintf(dst, f->size, "%s", v[i].s);
        } else if (f->type == DB_T_INT) {
            memcpy(dst, &v[i].i, sizeof v[i].i);
        } else {
            double d = v[i].null ? (double)NAN : v[i].d;
            memcpy(dst, &d, sizeof d);
        }
    }
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        r->check[c].value = r->check[c].limit_lo = r->check[c].limit_hi = (double)NAN;
    }
    return 0;
}

static int cmp_uuid(const void *a, const void *b)
{
    return strcmp(((const db_rec_t *const *)a)[0]->uuid, ((const db_rec_t *const *)b)[0]->uuid);
}

typedef struct {
    db_rec_t **index; /* rows sorted by uuid */
    size_t n;
} check_ctx_t;

static int check_row(void *ctx, const db_val_t *v, int n)
{
    (void)n;
    check_ctx_t *cc = ctx;
    db_rec_t key, *kp = &key;
    snprintf(key.uuid, sizeof key.uuid, "%s", v[0].s);
    db_rec_t **hit = bsearch(&kp, cc->index, cc->n, sizeof *cc->index, cmp_uuid);
    if (hit == NULL || v[1].i < 0 || v[1].i >= TG8A_ST_N_CHECKS) {
        return 0; /* a check of a record not asked for */
    }
    db_check_t *k = &(*hit)->check[v[1].i];
    k->enabled = v[2].i;
    k->failed = v[3].i;
    k->reason = v[4].i;
    k->value = v[5].null ? (double)NAN : v[5].d;
    k->limit_lo = v[6].null ? (double)NAN : v[6].d;
    k->limit_hi = v[7].null ? (double)NAN : v[7].d;
    return 0;
}

int db_load(db_t *db, const char *serial, db_rows_t *rows, char *msg, size_t msglen)
{
    memset(rows, 0, sizeof *rows);
    char sql[4096];
    size_t at = (size_t)snprintf(sql, sizeof sql, "SELECT ");
    db_type_t types[64];
    for (size_t i = 0; i < db_n_fields; i++) {
        at += (size_t)snprintf(sql + at, sizeof sql - at, "%s%s", i ? ", " : "", db_fields[i].name);
        types[i] = db_fields[i].type;
    }
    snprintf(sql + at, sizeof sql - at, " FROM st_test%s ORDER BY utc, uuid",
             serial != NULL ? " WHERE serial = $1" : "");
    db_val_t p = {DB_T_TEXT, 0, serial, 0, 0.0};
    if (db->ops->query(db, sql, &p, serial != NULL ? 1 : 0, types, (int)db_n_fields, test_row,
                       rows, msg, msglen) != 0) {
        db_rows_free(rows);
        return -1;
    }
    check_ctx_t cc = {NULL, rows->n};
    if (rows->n == 0) {
        return 0;
    }
    cc.index = malloc(rows->n * sizeof *cc.index);
    if (cc.index == NULL) {
        db_rows_free(rows);
        util_errf(msg, msglen, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < rows->n; i++) {
        cc.index[i] = &rows->rec[i];
    }
    qsort(cc.index, cc.n, sizeof *cc.index, cmp_uuid);
    static const db_type_t ct[] = {DB_T_TEXT, DB_T_INT, DB_T_INT, DB_T_INT,
                                   DB_T_INT,  DB_T_REAL, DB_T_REAL, DB_T_REAL};
    int rc = db->ops->query(
        db,
        serial != NULL
            ? "SELECT c.test_uuid, c.idx, c.enabled, c.failed, c.reason, c.value, c.limit_lo, "
              "c.limit_hi FROM st_check c JOIN st_test t ON t.uuid = c.test_uuid WHERE t.serial = $1"
            : "SELECT test_uuid, idx, enabled, failed, reason, value, limit_lo, limit_hi FROM "
              "st_check",
        &p, serial != NULL ? 1 : 0, ct, 8, check_row, &cc, msg, msglen);
    free(cc.index);
    if (rc != 0) {
        db_rows_free(rows);
        return -1;
    }
    return 0;
}

void db_rows_free(db_rows_t *rows)
{
    free(rows->rec);
    memset(rows, 0, sizeof *rows);
}
