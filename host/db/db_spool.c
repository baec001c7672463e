/* The local spool (db_spool.h). */
#include "db/db_spool.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/util.h"
#include "tg8a_crc32.h"

#define SPOOL_MAGIC "T8SP1"

static size_t put(char *buf, size_t cap, size_t at, const char *s)
{
    for (; *s != '\0'; s++) {
        if (at + 4 >= cap) {
            return cap; /* overflow: the caller sees at == cap */
        }
        unsigned char c = (unsigned char)*s;
        if (c == '\t' || c == '\n' || c == '\r' || c == '%') {
            at += (size_t)snprintf(buf + at, cap - at, "%%%02x", c);
        } else {
            buf[at++] = (char)c;
        }
    }
    buf[at] = '\0';
    return at;
}

static size_t putf(char *buf, size_t cap, size_t at, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static size_t putf(char *buf, size_t cap, size_t at, const char *fmt, ...)
{
    if (at >= cap) {
        return cap;
    }
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + at, cap - at, fmt, ap);
    va_end(ap);
    return n < 0 || (size_t)n >= cap - at ? cap : at + (size_t)n;
}

int dbs_encode(const db_rec_t *rec, char *buf, size_t cap)
{
    size_t at = putf(buf, cap, 0, "%s", SPOOL_MAGIC);
    for (size_t i = 0; i < db_n_fields; i++) {
        const db_field_t *f = &db_fields[i];
        const char *p = (const char *)rec + f->offset;
        at = putf(buf, cap, at, "\t%s=", f->name);
        if (f->type == DB_T_TEXT) {
            at = put(buf, cap, at, p);
        } else if (f->type == DB_T_INT) {
            int64_t v;
            memcpy(&v, p, sizeof v);
            at = putf(buf, cap, at, "%" PRId64, v);
        } else {
            double v;
            memcpy(&v, p, sizeof v);
            at = putf(buf, cap, at, "%.17g", v);
        }
    }
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        const db_check_t *k = &rec->check[c];
        at = putf(buf, cap, at, "\tc%d=%" PRId64 ",%" PRId64 ",%" PRId64 ",%.17g,%.17g,%.17g", c,
                  k->enabled, k->failed, k->reason, k->value, k->limit_lo, k->limit_hi);
    }
    if (at >= cap) {
        return -1;
    }
    uint32_t crc = tg8a_crc32((const uint8_t *)buf, at);
    at = putf(buf, cap, at, "\tcrc=%08" PRIx32 "\n", crc);
    return at >= cap ? -1 : 0;
}

static int unescape(const char *s, size_t n, char *dst, size_t cap)
{
    size_t o = 0;
    for (size_t i = 0; i < n; i++) {
        if (o + 1 >= cap) {
            return -1;
        }
        if (s[i] == '%') {
            unsigned v;
            if (i + 2 >= n + 0 || sscanf(s + i + 1, "%2x", &v) != 1) {
                return -1;
            }
            dst[o++] = (char)v;
            i += 2;
        } else {
            dst[o++] = s[i];
        }
    }
    dst[o] = '\0';
    return 0;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end); /* "nan" and "inf" too: they are what the fields hold */
    return end == s ? -1 : 0;
}

int dbs_decode(const char *line, db_rec_t *rec, char *msg, size_t msglen)
{
    size_t len = strlen(line);
    const char *c = len >= 13 ? line + len - 13 : NULL;
    if (strncmp(line, SPOOL_MAGIC "\t", 6) != 0 || c == NULL || strncmp(c, "\tcrc=", 5) != 0) {
        util_errf(msg, msglen, "not a spool record (torn or foreign line)");
        return -1;
    }
    char *end;
    unsigned long want = strtoul(c + 5, &end, 16);
    if (*end != '\0' || tg8a_crc32((const uint8_t *)line, (size_t)(c - line)) != (uint32_t)want) {
        util_errf(msg, msglen, "CRC mismatch (a damaged line)");
        return -1;
    }
    memset(rec, 0, sizeof *rec);
    size_t seen = 0;
    int seen_check = 0;
    const char *p = line + 6;
    while (p < c) {
        const char *tab = memchr(p, '\t', (size_t)(c - p) + 1);
        const char *fend = tab != NULL && tab <= c ? tab : c;
        const char *eq = memchr(p, '=', (size_t)(fend - p));
        if (eq == NULL) {
            util_errf(msg, msglen, "a field without '='");
            return -1;
        }
        char key[32], val[1024];
        size_t kl = (size_t)(eq - p);
        if (kl >= sizeof key || unescape(eq + 1, (size_t)(fend - eq - 1), val, sizeof val) != 0) {
            util_errf(msg, msglen, "a malformed field");
            return -1;
        }
        memcpy(key, p, kl);
        key[kl] = '\0';
        int known = 0;
        for (size_t i = 0; i < db_n_fields && !known; i++) {
            const db_field_t *f = &db_fields[i];
            if (strcmp(f->name, key) != 0) {
                continue;
            }
            known = 1;
            char *dst = (char *)rec + f->offset;
            if (f->type == DB_T_TEXT) {
                if (strlen(val) >= f->size) {
                    util_errf(msg, msglen, "field %s too long", key);
                    return -1;
                }
                memcpy(dst, val, strlen(val) + 1);
            } else if (f->type == DB_T_INT) {
                int64_t v = strtoll(val, &end, 10);
                if (end == val || *end != '\0') {
                    util_errf(msg, msglen, "field %s is not an integer", key);
                    return -1;
                }
                memcpy(dst, &v, sizeof v);
            } else {
                double v;
                if (parse_double(val, &v) != 0) {
                    util_errf(msg, msglen, "field %s is not a number", key);
                    return -1;
                }
                memcpy(dst, &v, sizeof v);
            }
            seen++;
        }
        if (!known && key[0] == 'c' && key[1] >= '0' && key[1] < '0' + TG8A_ST_N_CHECKS &&
            key[2] == '\0') {
            db_check_t *k = &rec->check[key[1] - '0'];
            char vs[3][32];
            long long e, fl, r;
            if (sscanf(val, "%lld,%lld,%lld,%31[^,],%31[^,],%31s", &e, &fl, &r, vs[0], vs[1],
                       vs[2]) != 6 ||
                parse_double(vs[0], &k->value) != 0 || parse_double(vs[1], &k->limit_lo) != 0 ||
                parse_double(vs[2], &k->limit_hi) != 0) {
                util_errf(msg, msglen, "check %s is malformed", key);
                return -1;
            }
            k->enabled = e;
            k->failed = fl;
            k->reason = r;
            seen_check++;
            known = 1;
        }
        (void)known; /* unknown keys of a newer spool are ignored */
        p = fend + 1;
    }
    if (seen != db_n_fields || seen_check != TG8A_ST_N_CHECKS || rec->uuid[0] == '\0') {
        util_errf(msg, msglen, "a record with missing fields");
        return -1;
    }
    return 0;
}

static int write_all(int fd, const char *p, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) {
                continue;
            }
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

int dbs_append(const char *path, const db_rec_t *rec, char *msg, size_t msglen)
{
    char line[8192];
    if (dbs_encode(rec, line, sizeof line) != 0) {
        util_errf(msg, msglen, "%s: record too long for the spool", path);
        return -1;
    }
    int fd = open(path, O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) {
        util_errf(msg, msglen, "spool %s: %s", path, strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX) != 0) {
        util_errf(msg, msglen, "spool %s: lock: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    /* a line torn by a crash has no newline: start a new one, so this record stays whole */
    struct stat st;
    char last = '\n';
    if (fstat(fd, &st) == 0 && st.st_size > 0 && pread(fd, &last, 1, st.st_size - 1) != 1) {
        last = '\n';
    }
    int rc = 0;
    if ((last != '\n' && write_all(fd, "\n", 1) != 0) || write_all(fd, line, strlen(line)) != 0 ||
        fsync(fd) != 0) {
        util_errf(msg, msglen, "spool %s: %s", path, strerror(errno));
        rc = -1;
    }
    close(fd);
    return rc;
}

void dbs_default_path(const char *target, char *buf, size_t cap)
{
    if (db_is_pg(target)) {
        snprintf(buf, cap, "tg8a.spool");
    } else {
        snprintf(buf, cap, "%s.spool", target);
    }
}

int dbs_flush(const char *path, db_t *db, dbs_flush_t *res, char *msg, size_t msglen)
{
    memset(res, 0, sizeof *res);
    int fd = open(path, O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) {
            return 0;
        }
        util_errf(msg, msglen, "spool %s: %s", path, strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX) != 0) {
        util_errf(msg, msglen, "spool %s: lock: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    int dup_fd = dup(fd);
    FILE *f = dup_fd >= 0 ? fdopen(dup_fd, "r") : NULL;
    if (f == NULL) {
        util_errf(msg, msglen, "spool %s: %s", path, strerror(errno));
        if (dup_fd >= 0) {
            close(dup_fd);
        }
        close(fd);
        return -1;
    }
    char bad_path[1100];
    snprintf(bad_path, sizeof bad_path, "%s.bad", path);
    FILE *bad = NULL;
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    int rc = 0;
    db_rec_t *rec = malloc(sizeof *rec);
    if (rec == NULL) {
        rc = -1;
        util_errf(msg, msglen, "out of memory");
    }
    while (rc == 0 && (got = getline(&line, &cap, f)) >= 0) {
        while (got > 0 && (line[got - 1] == '\n' || line[got - 1] == '\r')) {
            line[--got] = '\0';
        }
        if (got == 0) {
            continue;
        }
        char why[200];
        if (dbs_decode(line, rec, why, sizeof why) != 0) {
            /* kept aside, never dropped: a person may still read what survived of it */
            if (bad == NULL) {
                bad = fopen(bad_path, "a");
            }
            if (bad == NULL || fprintf(bad, "%s\n", line) < 0) {
                util_errf(msg, msglen, "spool %s: a damaged line could not be moved to %s",
                          path, bad_path);
                rc = -1;
                break;
            }
            res->n_damaged++;
            fprintf(stderr, "tg8a: warning: spool %s: %s: moved to %s\n", path, why, bad_path);
            continue;
        }
        res->n_records++;
        int w = db_insert(db, rec, msg, msglen);
        if (w < 0) {
            rc = -1;
            break;
        }
        if (w == 1) {
            res->n_written++;
        } else {
            res->n_present++;
        }
    }
    free(rec);
    free(line);
    fclose(f);
    if (bad != NULL && (fflush(bad) != 0 || fsync(fileno(bad)) != 0)) {
        rc = -1;
        util_errf(msg, msglen, "%s: %s", bad_path, strerror(errno));
    }
    if (bad != NULL) {
        fclose(bad);
    }
    /* every record is in the database (committed): only now is the spool emptied. A crash before
     * this leaves them in both, and the next flush finds them present. */
    if (rc == 0 && (ftruncate(fd, 0) != 0 || fsync(fd) != 0)) {
        util_errf(msg, msglen, "spool %s: cannot empty it: %s", path, strerror(errno));
        rc = -1;
    }
    close(fd);
    return rc;
}
