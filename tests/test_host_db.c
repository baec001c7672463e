/* The production database (host/db/) and SHA-256 (host/base/sha256): the FIPS 180 examples; the
 * spool's line format (round trip, damage detected); and the same database tests on each backend:
 * SQLite always, PostgreSQL when TG8A_TEST_PG names a server (tests/test_cli_db.sh starts a
 * throwaway one and runs this suite again with it): schema creation and versioning, a record
 * written and read back exactly, a record written twice kept once, the spool flushed (and
 * flushed again after a crash), two writers at once, yield arithmetic, and kill -9 during a
 * stream of writes losing no committed record and leaving no partial one. */
#include "tg8a_test.h"

#include <math.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "base/sha256.h"
#include "db/db.h"
#include "db/db_spool.h"
#include "db/db_yield.h"

/* ---- SHA-256: FIPS 180-2 appendix B examples and the empty message */
static void sha256_vectors(void **state)
{
    (void)state;
    char h[65];
    sha256_hex("abc", 3, h);
    assert_string_equal(h, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    sha256_hex("", 0, h);
    assert_string_equal(h, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    const char *m2 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    sha256_hex(m2, strlen(m2), h);
    assert_string_equal(h, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    /* one million 'a', fed in odd pieces so the block buffering is exercised */
    sha256_t s;
    sha256_init(&s);
    char a[997];
    memset(a, 'a', sizeof a);
    size_t left = 1000000;
    while (left > 0) {
        size_t n = left < sizeof a ? left : (left % 7) + 50;
        sha256_update(&s, a, n);
        left -= n;
    }
    uint8_t d[32];
    sha256_final(&s, d);
    for (int i = 0; i < 32; i++) {
        snprintf(h + 2 * i, 3, "%02x", d[i]);
    }
    assert_string_equal(h, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

/* ---- a record with every field set */
static void fill(db_rec_t *r, int i, int passed, const char *lot, const char *station,
                 const char *day)
{
    memset(r, 0, sizeof *r);
    snprintf(r->uuid, sizeof r->uuid, "uuid-%06d", i);
    snprintf(r->serial, sizeof r->serial, "SN%04d", i % 37);
    snprintf(r->station, sizeof r->station, "%s", station);
    snprintf(r->operator_id, sizeof r->operator_id, "op\t%%1"); /* escapes in the spool */
    snprintf(r->lot, sizeof r->lot, "%s", lot);
    snprintf(r->utc, sizeof r->utc, "%sT10:%02d:%02d.000Z", day, (i / 60) % 60, i % 60);
    snprintf(r->tool, sizeof r->tool, "tg8a 1.0.0");
    snprintf(r->limits_path, sizeof r->limits_path, "lim, \"x\".txt");
    snprintf(r->limits_sha256, sizeof r->limits_sha256, "%064d", 7);
    snprintf(r->input, sizeof r->input, "unit-%d.lmp", i);
    snprintf(r->unit, sizeof r->unit, "deg/s");
    r->rate_hz = 1000.0;
    r->passed = passed;
    r->state = 2;
    r->checked = 0xBF;
    r->failed = passed ? 0 : 4;
    r->bi_kind = 2;
    r->n_samples = 20000 + i;
    r->n_valid = 20000;
    r->duration_s = 20.0;
    r->bias = 1.0 / 3.0 * (i % 5 - 2) * 1e-3;
    r->bias_std = (double)NAN;
    r->arw = 0.1 + 1e-17 * i;
    r->arw_hi = 0.003 + 1e-5 * (i % 10);
    r->bias_instability = 0.01 / 7.0;
    r->temp_mean = 25.125;
    snprintf(r->record_hex, sizeof r->record_hex, "54385354%04x", i);
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        db_check_t *k = &r->check[c];
        k->enabled = c != 6;
        k->failed = !passed && c == 2;
        k->reason = k->failed ? 1 : 0;
        k->value = c == 2 ? r->arw_hi : c + i * 0.5;
        k->limit_lo = c == 0 ? 20.0 : (double)NAN;
        k->limit_hi = c == 0 ? (double)NAN : 0.0035;
    }
}

static int same_double(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

static void assert_same(const db_rec_t *a, const db_rec_t *b)
{
    for (size_t i = 0; i < db_n_fields; i++) {
        const db_field_t *f = &db_fields[i];
        const char *pa = (const char *)a + f->offset, *pb = (const char *)b + f->offset;
        if (f->type == DB_T_TEXT) {
            assert_string_equal(pa, pb);
        } else if (f->type == DB_T_INT) {
            assert_memory_equal(pa, pb, sizeof(int64_t));
        } else {
            double x, y;
            memcpy(&x, pa, sizeof x);
            memcpy(&y, pb, sizeof y);
            if (!same_double(x, y)) {
                fail_msg("field %s: %.17g != %.17g", f->name, x, y);
            }
        }
    }
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        const db_check_t *x = &a->check[c], *y = &b->check[c];
        assert_true(x->enabled == y->enabled && x->failed == y->failed && x->reason == y->reason);
        assert_true(same_double(x->value, y->value) && same_double(x->limit_lo, y->limit_lo) &&
                    same_double(x->limit_hi, y->limit_hi));
    }
}

static void spool_roundtrip(void **state)
{
    (void)state;
    db_rec_t r, back;
    char line[8192], msg[256];
    fill(&r, 12, 0, "L1", "st 1", "2026-12-01");
    assert_int_equal(dbs_encode(&r, line, sizeof line), 0);
    assert_non_null(strchr(line, '\n'));
    assert_true(strchr(line, '\n') == line + strlen(line) - 1); /* one line */
    line[strlen(line) - 1] = '\0';
    assert_int_equal(dbs_decode(line, &back, msg, sizeof msg), 0);
    assert_same(&r, &back);
    /* any flipped byte and any cut is detected */
    for (size_t i = 0; i < strlen(line); i += 7) {
        char save = line[i];
        line[i] = (char)(save ^ 0x01);
        assert_int_equal(dbs_decode(line, &back, msg, sizeof msg), -1);
        line[i] = save;
    }
    line[strlen(line) / 2] = '\0';
    assert_int_equal(dbs_decode(line, &back, msg, sizeof msg), -1);
}

/* ---- the backend tests; state: the target (an SQLite path or the PostgreSQL URL) */
typedef struct {
    char target[512];
    char dir[256];
    int pg;
} be_t;

static int setup_sqlite(void **state)
{
    be_t *b = calloc(1, sizeof *b);
    snprintf(b->dir, sizeof b->dir, "%s/tg8a-db.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    if (mkdtemp(b->dir) == NULL) {
        return -1;
    }
    snprintf(b->target, sizeof b->target, "%s/line.db", b->dir);
    *state = b;
    return 0;
}

static int setup_pg(void **state)
{
    be_t *b = calloc(1, sizeof *b);
    snprintf(b->dir, sizeof b->dir, "%s/tg8a-db.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    if (mkdtemp(b->dir) == NULL) {
        return -1;
    }
    snprintf(b->target, sizeof b->target, "%s", getenv("TG8A_TEST_PG"));
    b->pg = 1;
    *state = b;
    return 0;
}

static int teardown(void **state)
{
    be_t *b = *state;
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", b->dir);
    if (system(cmd) != 0) {
        return -1;
    }
    free(b);
    return 0;
}

/* every test starts on an empty database */
static void wipe(be_t *b)
{
    char msg[600];
    if (!b->pg) {
        char p[600];
        const char *ext[] = {"", "-wal", "-shm", ".spool", ".spool.bad"};
        for (int i = 0; i < 5; i++) {
            snprintf(p, sizeof p, "%s%s", b->target, ext[i]);
            unlink(p);
        }
        return;
    }
    (void)msg;
    char cmd[800];
    snprintf(cmd, sizeof cmd,
             "psql -q -X '%s' -c 'DROP TABLE IF EXISTS st_check, st_test, tg8a_schema' "
             ">/dev/null 2>&1",
             b->target);
    assert_int_equal(system(cmd), 0);
}

static db_t *open_w(be_t *b)
{
    char msg[600];
    db_t *db = db_open(b->target, 1, 5000, msg, sizeof msg);
    if (db == NULL) {
        fail_msg("%s", msg);
    }
    return db;
}

static void write_read_exact(void **state)
{
    be_t *b = *state;
    wipe(b);
    char msg[600];
    /* a reader does not create a database */
    if (!b->pg) {
        assert_null(db_open(b->target, 0, 100, msg, sizeof msg));
        assert_non_null(strstr(msg, "no such database"));
    }
    db_t *db = open_w(b);
    db_rec_t r[3];
    fill(&r[0], 1, 1, "L1", "S1", "2026-12-01");
    fill(&r[1], 2, 0, "L1", "S2", "2026-12-02");
    fill(&r[2], 3, 1, "L2", "S1", "2026-12-01");
    for (int i = 0; i < 3; i++) {
        assert_int_equal(db_insert(db, &r[i], msg, sizeof msg), 1);
    }
    /* the same record again (a spool flushed twice): stored once */
    assert_int_equal(db_insert(db, &r[1], msg, sizeof msg), 0);
    db_rows_t rows;
    assert_int_equal(db_load(db, NULL, &rows, msg, sizeof msg), 0);
    assert_int_equal(rows.n, 3);
    /* time order: r0 and r2 on day 1 (r0 first by minute), then r1 */
    assert_same(&rows.rec[0], &r[0]);
    assert_same(&rows.rec[1], &r[2]);
    assert_same(&rows.rec[2], &r[1]);
    db_rows_free(&rows);
    assert_int_equal(db_load(db, "SN0002", &rows, msg, sizeof msg), 0);
    assert_int_equal(rows.n, 1);
    assert_same(&rows.rec[0], &r[1]);
    db_rows_free(&rows);
    db_close(db);
}

static void schema_version_refused(void **state)
{
    be_t *b = *state;
    wipe(b);
    db_t *db = open_w(b);
    db_close(db);
    char cmd[900];
    if (b->pg) {
        snprintf(cmd, sizeof cmd, "psql -q -X '%s' -c 'UPDATE tg8a_schema SET version = 99' >/dev/null", b->target);
    } else {
        snprintf(cmd, sizeof cmd, "sqlite3 '%s' 'UPDATE tg8a_schema SET version = 99'", b->target);
    }
    assert_int_equal(system(cmd), 0);
    char msg[600];
    assert_null(db_open(b->target, 1, 1000, msg, sizeof msg));
    assert_non_null(strstr(msg, "schema version 99"));
    assert_null(db_open(b->target, 0, 1000, msg, sizeof msg));
}

static void spool_flush(void **state)
{
    be_t *b = *state;
    wipe(b);
    char spool[600], msg[600];
    snprintf(spool, sizeof spool, "%s/station.spool", b->dir);
    unlink(spool);
    db_rec_t r;
    for (int i = 0; i < 4; i++) {
        fill(&r, 100 + i, i != 2, "L9", "S9", "2026-12-03");
        assert_int_equal(dbs_append(spool, &r, msg, sizeof msg), 0);
    }
    /* a write torn by a crash, then one more record appended after it */
    FILE *f = fopen(spool, "a");
    fputs("T8SP1\tuuid=torn\tserial=SN", f);
    fclose(f);
    fill(&r, 104, 1, "L9", "S9", "2026-12-03");
    assert_int_equal(dbs_append(spool, &r, msg, sizeof msg), 0);
    db_t *db = open_w(b);
    /* one record already in the database: the crash came after its commit */
    fill(&r, 101, 1, "L9", "S9", "2026-12-03");
    assert_int_equal(db_insert(db, &r, msg, sizeof msg), 1);
    dbs_flush_t fr;
    assert_int_equal(dbs_flush(spool, db, &fr, msg, sizeof msg), 0);
    assert_int_equal(fr.n_records, 5);
    assert_int_equal(fr.n_written, 4);
    assert_int_equal(fr.n_present, 1);
    assert_int_equal(fr.n_damaged, 1);
    db_rows_t rows;
    assert_int_equal(db_load(db, NULL, &rows, msg, sizeof msg), 0);
    assert_int_equal(rows.n, 5);
    db_rows_free(&rows);
    /* the spool is empty now, the damaged line kept aside */
    FILE *s = fopen(spool, "r");
    assert_non_null(s);
    assert_int_equal(fgetc(s), EOF);
    fclose(s);
    char bad[700];
    snprintf(bad, sizeof bad, "%s.bad", spool);
    assert_int_equal(access(bad, R_OK), 0);
    /* a missing spool is nothing to do */
    unlink(spool);
    assert_int_equal(dbs_flush(spool, db, &fr, msg, sizeof msg), 0);
    assert_int_equal(fr.n_records, 0);
    db_close(db);
}

static void yield_numbers(void **state)
{
    be_t *b = *state;
    wipe(b);
    db_t *db = open_w(b);
    char msg[600];
    db_rec_t r;
    /* 10 tests: 8 pass; SN0001 fails then passes; lots L1 (6) and L2 (4) */
    int pass[10] = {0, 1, 1, 1, 1, 0, 1, 1, 1, 1};
    int serial[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 1};
    for (int i = 0; i < 10; i++) {
        fill(&r, i, pass[i], i < 6 ? "L1" : "L2", i % 2 ? "S2" : "S1",
             i < 5 ? "2026-12-01" : "2026-12-02");
        snprintf(r.serial, sizeof r.serial, "SN%04d", serial[i]);
        r.check[1].value = (double)i; /* bias values 0..9 */
        r.check[1].limit_hi = 30.0;
        assert_int_equal(db_insert(db, &r, msg, sizeof msg), 1);
    }
    db_rows_t rows;
    assert_int_equal(db_load(db, NULL, &rows, msg, sizeof msg), 0);
    db_close(db);
    dby_t y;
    assert_int_equal(dby_compute(&rows, &y), 0);
    assert_int_equal(y.tests, 10);
    assert_int_equal(y.passed, 8);
    assert_int_equal(y.units, 9);
    assert_int_equal(y.units_first_pass, 7); /* SN0001 and SN0006 failed first */
    assert_int_equal(y.units_final_pass, 8); /* SN0001 passed at last */
    assert_int_equal(y.n_lots, 2);
    assert_string_equal(y.lots[0].key, "L1");
    assert_int_equal(y.lots[0].tests, 6);
    assert_int_equal(y.lots[0].passed, 4);
    assert_int_equal(y.n_days, 2);
    assert_int_equal(y.days[1].tests, 5);
    const dby_dist_t *d = &y.dist[1];
    assert_int_equal(d->n, 10);
    assert_close(d->mean, 4.5, 0, 1e-15);
    assert_close(d->std, sqrt(82.5 / 9.0), 0, 1e-15);
    /* Cpk: two-sided |bias| <= 30: min(30 - 4.5, 4.5 + 30) / 3 std */
    assert_close(d->cpk, 25.5 / (3.0 * sqrt(82.5 / 9.0)), 0, 1e-15);
    assert_int_equal(y.n_reasons, 1);
    assert_int_equal(y.reasons[0].check, 2);
    assert_int_equal(y.reasons[0].count, 2);
    dby_free(&y);
    db_rows_free(&rows);
}

/* two writers at once on one database: both get every record in */
static void two_writers(void **state)
{
    be_t *b = *state;
    wipe(b);
    db_close(open_w(b));
    pid_t kid[2];
    for (int w = 0; w < 2; w++) {
        kid[w] = fork();
        assert_true(kid[w] >= 0);
        if (kid[w] == 0) {
            char msg[600];
            db_t *db = db_open(b->target, 1, 20000, msg, sizeof msg);
            if (db == NULL) {
                _exit(3);
            }
            for (int i = 0; i < 40; i++) {
                db_rec_t r;
                fill(&r, 1000 * (w + 1) + i, 1, "L", w ? "S2" : "S1", "2026-12-05");
                if (db_insert(db, &r, msg, sizeof msg) != 1) {
                    fprintf(stderr, "writer %d: %s\n", w, msg);
                    _exit(4);
                }
            }
            db_close(db);
            _exit(0);
        }
    }
    for (int w = 0; w < 2; w++) {
        int st;
        assert_int_equal(waitpid(kid[w], &st, 0), kid[w]);
        assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    }
    char msg[600];
    db_t *db = open_w(b);
    db_rows_t rows;
    assert_int_equal(db_load(db, NULL, &rows, msg, sizeof msg), 0);
    assert_int_equal(rows.n, 80);
    db_rows_free(&rows);
    db_close(db);
}

/* kill -9 in the middle of a stream of writes: every record the writer reported committed is
 * there, whole (its 8 checks), and nothing partial is; the database opens and checks clean. */
static void kill9_loses_nothing(void **state)
{
    be_t *b = *state;
    wipe(b);
    db_close(open_w(b));
    int committed[4096];
    size_t n_committed = 0;
    srand((unsigned)time(NULL));
    for (int round = 0; round < 6; round++) {
        int fd[2];
        assert_int_equal(pipe(fd), 0);
        pid_t kid = fork();
        assert_true(kid >= 0);
        if (kid == 0) {
            close(fd[0]);
            char msg[600];
            db_t *db = db_open(b->target, 1, 20000, msg, sizeof msg);
            if (db == NULL) {
                _exit(3);
            }
            for (int i = 0;; i++) {
                db_rec_t r;
                int id = 10000 * (round + 1) + i;
                fill(&r, id, i % 3 != 0, "K", "S", "2026-12-06");
                if (db_insert(db, &r, msg, sizeof msg) != 1) {
                    _exit(4);
                }
                if (write(fd[1], &id, sizeof id) != (ssize_t)sizeof id) {
                    _exit(5);
                }
            }
        }
        close(fd[1]);
        /* let it commit a few, then kill it at a random moment of a later write */
        int id;
        for (int k = 0; k < 5; k++) {
            assert_int_equal(read(fd[0], &id, sizeof id), (ssize_t)sizeof id);
            committed[n_committed++] = id;
        }
        usleep((useconds_t)(rand() % 20000));
        kill(kid, SIGKILL);
        int st;
        waitpid(kid, &st, 0);
        assert_true(WIFSIGNALED(st));
        while (read(fd[0], &id, sizeof id) == (ssize_t)sizeof id && n_committed < 4096) {
            committed[n_committed++] = id;
        }
        close(fd[0]);
    }
    char msg[600];
    db_t *db = open_w(b);
    db_rows_t rows;
    assert_int_equal(db_load(db, NULL, &rows, msg, sizeof msg), 0);
    db_close(db);
    assert_true(rows.n >= n_committed);
    for (size_t i = 0; i < n_committed; i++) {
        char want[40];
        snprintf(want, sizeof want, "uuid-%06d", committed[i]);
        size_t j = 0;
        while (j < rows.n && strcmp(rows.rec[j].uuid, want) != 0) {
            j++;
        }
        if (j == rows.n) {
            fail_msg("committed record %s is missing", want);
        }
    }
    for (size_t j = 0; j < rows.n; j++) {
        int id = atoi(rows.rec[j].uuid + 5);
        db_rec_t r;
        fill(&r, id, id % 10000 % 3 != 0, "K", "S", "2026-12-06");
        assert_same(&rows.rec[j], &r); /* whole: every field and all 8 checks */
    }
    print_message("# %zu committed records across 6 kills, %zu stored\n", n_committed, rows.n);
    db_rows_free(&rows);
    if (!b->pg) {
        sqlite3 *h;
        assert_int_equal(sqlite3_open(b->target, &h), SQLITE_OK);
        sqlite3_stmt *st;
        assert_int_equal(sqlite3_prepare_v2(h, "PRAGMA integrity_check", -1, &st, NULL), SQLITE_OK);
        assert_int_equal(sqlite3_step(st), SQLITE_ROW);
        assert_string_equal((const char *)sqlite3_column_text(st, 0), "ok");
        sqlite3_finalize(st);
        sqlite3_close(h);
    }
}

/* a locked SQLite file: the writer waits its timeout, then fails cleanly (the caller spools) */
static void locked_sqlite(void **state)
{
    be_t *b = *state;
    wipe(b);
    db_close(open_w(b));
    sqlite3 *h;
    assert_int_equal(sqlite3_open(b->target, &h), SQLITE_OK);
    assert_int_equal(sqlite3_exec(h, "BEGIN EXCLUSIVE", NULL, NULL, NULL), SQLITE_OK);
    char msg[600];
    db_t *db = db_open(b->target, 1, 200, msg, sizeof msg);
    if (db != NULL) {
        db_rec_t r;
        fill(&r, 5, 1, "L", "S", "2026-12-07");
        assert_int_equal(db_insert(db, &r, msg, sizeof msg), -1);
        db_close(db);
    }
    assert_non_null(strstr(msg, "locked"));
    sqlite3_exec(h, "ROLLBACK", NULL, NULL, NULL);
    sqlite3_close(h);
}

static void postgresql_half_is_run_by_test_cli_db_sh(void **state)
{
    (void)state;
    skip();
}

int main(void)
{
    const struct CMUnitTest common[] = {
        cmocka_unit_test(sha256_vectors),
        cmocka_unit_test(spool_roundtrip),
    };
#define BACKEND_TESTS(setup)                                                                    \
    cmocka_unit_test_setup_teardown(write_read_exact, setup, teardown),                        \
        cmocka_unit_test_setup_teardown(schema_version_refused, setup, teardown),              \
        cmocka_unit_test_setup_teardown(spool_flush, setup, teardown),                         \
        cmocka_unit_test_setup_teardown(yield_numbers, setup, teardown),                       \
        cmocka_unit_test_setup_teardown(two_writers, setup, teardown),                         \
        cmocka_unit_test_setup_teardown(kill9_loses_nothing, setup, teardown)
    const struct CMUnitTest sqlite_tests[] = {
        BACKEND_TESTS(setup_sqlite),
        cmocka_unit_test_setup_teardown(locked_sqlite, setup_sqlite, teardown),
    };
    const struct CMUnitTest pg_tests[] = {BACKEND_TESTS(setup_pg)};
    const struct CMUnitTest pg_skip[] = {cmocka_unit_test(postgresql_half_is_run_by_test_cli_db_sh)};
    int rc = 0;
    const char *only = getenv("TG8A_TEST_PG_ONLY");
    if (only == NULL || only[0] == '\0') {
        rc |= cmocka_run_group_tests_name("host_db", common, NULL, NULL);
        rc |= cmocka_run_group_tests_name("host_db_sqlite", sqlite_tests, NULL, NULL);
    }
    if (getenv("TG8A_TEST_PG") != NULL && getenv("TG8A_TEST_PG")[0] != '\0') {
        rc |= cmocka_run_group_tests_name("host_db_postgresql", pg_tests, NULL, NULL);
    } else {
        /* the PostgreSQL half runs from tests/test_cli_db.sh, which starts a server for it */
        rc |= cmocka_run_group_tests_name("host_db_postgresql (run by test_cli_db.sh)", pg_skip,
                                          NULL, NULL);
    }
    return rc;
}
