/* tg8a selftest: identity, database and limits-fit (selftest_db.h). */
#include "cli/selftest_db.h"

#include <stdlib.h>
#include <string.h>

#include "base/json.h"
#include "base/sha256.h"
#include "base/util.h"
#include "db/db_out.h"
#include "db/db_spool.h"
#include "selftest/st_fit.h"

static int db_timeout_ms(void)
{
    /* TG8A_DB_TIMEOUT (s): how long a locked database or a connection is waited for */
    const char *e = getenv("TG8A_DB_TIMEOUT");
    double s;
    if (e != NULL && util_parse_double(e, &s) == 0 && s >= 0.0 && s <= 3600.0) {
        return (int)(s * 1000.0);
    }
    return 10000;
}

int stdb_prepare(stdb_t *s, char *msg, size_t msglen)
{
    if (db_id_check("--serial", s->serial, s->db != NULL, msg, msglen) != 0 ||
        db_id_check("--station", s->station, 0, msg, msglen) != 0 ||
        db_id_check("--operator", s->operator_id, 0, msg, msglen) != 0 ||
        db_id_check("--lot", s->lot, 0, msg, msglen) != 0) {
        if (s->db != NULL && (s->serial == NULL || s->serial[0] == '\0')) {
            util_errf(msg, msglen, "--db needs --serial SN: a record must say which unit it is");
        }
        return -1;
    }
    if (s->serial != NULL && strlen(s->serial) > TG8A_ST_SERIAL_BYTES) {
        util_errf(msg, msglen, "--serial '%s' is longer than the %u bytes the sensor's record holds",
                  s->serial, TG8A_ST_SERIAL_BYTES);
        return -1;
    }
    return sha256_file_hex(s->limits, s->limits_sha256, msg, msglen);
}

void stdb_identify(const stdb_t *s, tg8a_selftest_result_t *r)
{
    if (s->serial == NULL || s->serial[0] == '\0') {
        return;
    }
    uint8_t h[TG8A_ST_LIMITS_HASH_BYTES];
    for (unsigned i = 0; i < TG8A_ST_LIMITS_HASH_BYTES; i++) {
        unsigned v = 0;
        sscanf(s->limits_sha256 + 2 * i, "%2x", &v);
        h[i] = (uint8_t)v;
    }
    /* checked by stdb_prepare: printable, short enough */
    (void)tg8a_selftest_identify(r, s->serial, strlen(s->serial), h);
}

int stdb_store(stdb_t *s, const tg8a_selftest_result_t *r, const char *input, const char *unit,
               double rate_hz, int quiet)
{
    char msg[1200];
    if (db_rec_from_result(&s->rec, r, s->serial != NULL ? s->serial : "", s->station,
                           s->operator_id, s->lot, s->limits, s->limits_sha256, input, unit,
                           rate_hz, msg, sizeof msg) != 0) {
        if (s->db != NULL) {
            fprintf(stderr, "tg8a selftest: %s\n", msg);
            return -1;
        }
        /* no database: the identity is informational */
        memset(&s->rec, 0, sizeof s->rec);
        return 0;
    }
    s->have_rec = 1;
    if (s->db == NULL) {
        return 0;
    }
    char spool[1024];
    if (s->spool != NULL) {
        snprintf(spool, sizeof spool, "%s", s->spool);
    } else {
        dbs_default_path(s->db, spool, sizeof spool);
    }
    /* the spool first: from here on a crash, a lost connection or a locked file loses nothing */
    char smsg[1200];
    int spooled = dbs_append(spool, &s->rec, smsg, sizeof smsg) == 0;
    db_t *db = db_open(s->db, 1, db_timeout_ms(), msg, sizeof msg);
    if (db != NULL) {
        if (spooled) {
            dbs_flush_t fr;
            if (dbs_flush(spool, db, &fr, msg, sizeof msg) == 0) {
                db_close(db);
                snprintf(s->stored, sizeof s->stored, "%s (%s)", s->db,
                         fr.n_records > 1 ? "with earlier spooled records" : "committed");
                if (!quiet && fr.n_records > 1) {
                    fprintf(stderr, "tg8a selftest: %zu spooled records moved into %s\n",
                            fr.n_records - 1, s->db);
                }
                return 0;
            }
        } else if (db_insert(db, &s->rec, msg, sizeof msg) >= 0) {
            db_close(db);
            fprintf(stderr, "tg8a selftest: warning: %s; the record went to the database "
                            "directly\n", smsg);
            snprintf(s->stored, sizeof s->stored, "%s (committed, not spooled)", s->db);
            return 0;
        }
        db_close(db);
    }
    if (!spooled) {
        fprintf(stderr, "tg8a selftest: the record could not be stored: %s; and %s\n", smsg, msg);
        char line[8192];
        if (dbs_encode(&s->rec, line, sizeof line) == 0) {
            fprintf(stderr, "tg8a selftest: the record, as a spool line (append it to a spool "
                            "and run tg8a db flush):\n%s", line);
        }
        return -1;
    }
    fprintf(stderr, "tg8a selftest: warning: %s: the record is kept in the spool %s (tg8a db "
                    "flush --db %s moves it)\n", msg, spool, s->db);
    snprintf(s->stored, sizeof s->stored, "spool %s (database not reachable)", spool);
    return 0;
}

void stdb_json(FILE *f, const stdb_t *s)
{
    const char *k[] = {"serial", "station", "operator", "lot"};
    const char *v[] = {s->serial, s->station, s->operator_id, s->lot};
    for (int i = 0; i < 4; i++) {
        fprintf(f, ",\n  \"%s\": ", k[i]);
        if (v[i] != NULL) {
            json_write_string(f, v[i]);
        } else {
            fputs("null", f);
        }
    }
    fputs(",\n  \"limits_sha256\": ", f);
    json_write_string(f, s->limits_sha256);
    if (s->have_rec) {
        fputs(",\n  \"utc\": ", f);
        json_write_string(f, s->rec.utc);
        fputs(",\n  \"tool\": ", f);
        json_write_string(f, s->rec.tool);
        fputs(",\n  \"record_uuid\": ", f);
        json_write_string(f, s->rec.uuid);
    }
    if (s->stored[0] != '\0') {
        fputs(",\n  \"stored\": ", f);
        json_write_string(f, s->stored);
    }
}

void stdb_table(FILE *f, const stdb_t *s)
{
    if (s->serial != NULL) {
        fprintf(f, "unit        %s (lot %s, station %s, operator %s)\n", s->serial,
                s->lot ? s->lot : "-", s->station ? s->station : "-",
                s->operator_id ? s->operator_id : "-");
    }
    if (s->have_rec) {
        fprintf(f, "tested      %s with %s, limits sha256 %s\n", s->rec.utc, s->rec.tool,
                s->limits_sha256);
    }
    if (s->stored[0] != '\0') {
        fprintf(f, "record      %s in %s\n", s->rec.uuid, s->stored);
    }
}

int stdb_check_limits(const char *limits, double rate_hz, int json)
{
    char msg[1200];
    lim_t lim;
    if (lim_load(limits, &lim, msg, sizeof msg) != 0) {
        fprintf(stderr, "tg8a selftest: %s\n", msg);
        return 2;
    }
    stfit_t fit;
    int bad = stfit_check(&lim, rate_hz, 0.0, &fit);
    if (json) {
        printf("{\n  \"limits\": ");
        json_write_string(stdout, limits);
        printf(",\n  \"rate_hz\": %.17g,\n  \"duration_min_s\": %.17g,\n  \"margin\": %.17g,\n"
               "  \"keys\": [", rate_hz, fit.duration, fit.margin);
        int first = 1;
        for (int i = 0; i < 3; i++) {
            const stfit_key_t *k = &fit.k[i];
            if (!k->given) {
                continue;
            }
            printf("%s\n    {\"key\": \"%s\", \"limit\": %.17g, \"shortest_s\": ", first ? "" : ",",
                   lim_key_name[k->key], k->limit);
            dbo_json_num(stdout, k->t_min);
            printf(", \"fits\": %s}", k->fits ? "true" : "false");
            first = 0;
        }
        printf("\n  ],\n  \"fits\": %s\n}\n", bad ? "false" : "true");
        return bad ? 1 : 0;
    }
    printf("limits      %s at %.10g Hz, duration_min_s = %.6g s\n", limits, rate_hz,
           fit.duration);
    printf("model unit  the term of each check at %.0f %% of its limit, the other terms at the "
           "simulator's\n            defaults (rates in deg/s)\n\n",
           fit.margin * 100.0);
    printf("%-22s %-12s %-22s %s\n", "key", "limit", "decides from", "verdict");
    for (int i = 0; i < 3; i++) {
        const stfit_key_t *k = &fit.k[i];
        if (!k->given) {
            continue;
        }
        char t[48];
        stfit_time_text(k->t_min, t, sizeof t);
        printf("%-22s %-12.6g %-22s %s\n", lim_key_name[k->key], k->limit, t,
               k->fits ? "ok" : "duration_min_s too short");
    }
    puts("(temperature, invalid and frame-error limits count events: any duration decides them)");
    printf("\nverdict     %s\n", bad ? "the limits do not fit the test time" : "the limits fit");
    return bad ? 1 : 0;
}

void stdb_warn_limits(const lim_t *lim, double rate_hz)
{
    stfit_t fit;
    if (!(rate_hz > 0.0) || stfit_check(lim, rate_hz, 0.0, &fit) == 0) {
        return;
    }
    for (int i = 0; i < 3; i++) {
        const stfit_key_t *k = &fit.k[i];
        if (k->given && !k->fits) {
            char t[48];
            stfit_time_text(k->t_min, t, sizeof t);
            fprintf(stderr,
                    "tg8a selftest: warning: %s = %g cannot be decided in duration_min_s = %g s: "
                    "a unit at %.0f %% of the limits needs %s (tg8a selftest --check-limits)\n",
                    lim_key_name[k->key], k->limit, fit.duration, fit.margin * 100.0, t);
        }
    }
}
