/* Unlinked temporary spool files; see spool.h. */
#include "record/spool.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

const char *spool_tmpdir(const char *dir)
{
    if (dir != NULL && dir[0] != '\0') {
        return dir;
    }
    const char *t = getenv("TMPDIR");
    return (t != NULL && t[0] != '\0') ? t : "/tmp";
}

static void write_error(const spool_t *s, int err, char *msg, size_t msglen)
{
#ifdef EDQUOT
    int full = err == ENOSPC || err == EDQUOT;
#else
    int full = err == ENOSPC;
#endif
    if (full) {
        snprintf(msg, msglen,
                 "no space left in the temporary directory %s while spooling the record (%s); "
                 "free some space or choose another one with --tmpdir",
                 s->dir, strerror(err));
    } else if (err == EFBIG) {
        snprintf(msg, msglen,
                 "the spool file in %s hit the file size limit (%s); raise the limit or use "
                 "--tmpdir",
                 s->dir, strerror(err));
    } else {
        snprintf(msg, msglen, "cannot write the spool file in %s: %s", s->dir, strerror(err));
    }
}

static int init_common(spool_t *s, int fd, const char *label, char *msg, size_t msglen)
{
    s->fd = fd;
    snprintf(s->dir, sizeof s->dir, "%s", label);
    s->len = 0;
    s->size = 0;
    s->map = NULL;
    s->map_len = 0;
    s->buf = malloc(SPOOL_BUF);
    if (s->buf == NULL) {
        snprintf(msg, msglen, "out of memory");
        close(fd);
        s->fd = -1;
        return -1;
    }
    return 0;
}

int spool_create(spool_t *s, const char *dir, char *msg, size_t msglen)
{
    s->fd = -1;
    s->buf = NULL;
    s->map = NULL;
    s->map_len = 0;
    char path[600];
    int n = snprintf(path, sizeof path, "%s/tg8a-spool-XXXXXX", dir);
    if (n < 0 || (size_t)n >= sizeof path) {
        snprintf(msg, msglen, "temporary directory name too long: %s", dir);
        return -1;
    }
    int fd = mkstemp(path);
    if (fd < 0) {
        snprintf(msg, msglen, "cannot create a temporary file in %s: %s", dir, strerror(errno));
        return -1;
    }
    /* unlinked at once: the space is freed when the descriptor closes, even after a crash */
    if (unlink(path) != 0) {
        snprintf(msg, msglen, "cannot unlink the temporary file %s: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    return init_common(s, fd, dir, msg, msglen);
}

int spool_attach(spool_t *s, int fd, const char *label, char *msg, size_t msglen)
{
    s->buf = NULL;
    return init_common(s, fd, label, msg, msglen);
}

/* Writes n bytes at the file offset (off = APPEND) or at off. */
#define APPEND UINT64_MAX
static int write_all(spool_t *s, const unsigned char *p, size_t n, uint64_t off, char *msg,
                     size_t msglen)
{
    while (n > 0) {
        ssize_t w = off == APPEND ? write(s->fd, p, n) : pwrite(s->fd, p, n, (off_t)off);
        if (w < 0) {
            if (errno == EINTR) {
                continue;
            }
            write_error(s, errno, msg, msglen);
            return -1;
        }
        if (w == 0) {
            write_error(s, ENOSPC, msg, msglen);
            return -1;
        }
        p += w;
        n -= (size_t)w;
        if (off != APPEND) {
            off += (uint64_t)w;
        }
    }
    return 0;
}

int spool_flush(spool_t *s, char *msg, size_t msglen)
{
    if (s->len == 0) {
        return 0;
    }
    int r = write_all(s, s->buf, s->len, APPEND, msg, msglen);
    s->len = 0;
    return r;
}

int spool_write(spool_t *s, const void *p, size_t n, char *msg, size_t msglen)
{
    const unsigned char *b = p;
    while (n > 0) {
        size_t room = SPOOL_BUF - s->len;
        size_t k = n < room ? n : room;
        memcpy(s->buf + s->len, b, k);
        s->len += k;
        s->size += k;
        b += k;
        n -= k;
        if (s->len == SPOOL_BUF && spool_flush(s, msg, msglen) != 0) {
            return -1;
        }
    }
    return 0;
}

int spool_pread(const spool_t *s, void *p, size_t n, uint64_t off, char *msg, size_t msglen)
{
    unsigned char *b = p;
    while (n > 0) {
        ssize_t r = pread(s->fd, b, n, (off_t)off);
        if (r < 0) {
            if (errno == EINTR) {
                continue;
            }
            snprintf(msg, msglen, "cannot read the spool file in %s: %s", s->dir, strerror(errno));
            return -1;
        }
        if (r == 0) {
            snprintf(msg, msglen, "the spool file in %s is shorter than written", s->dir);
            return -1;
        }
        b += r;
        n -= (size_t)r;
        off += (uint64_t)r;
    }
    return 0;
}

int spool_widen16(spool_t *s, char *msg, size_t msglen)
{
    if (s->map != NULL || s->size % sizeof(int16_t) != 0) {
        snprintf(msg, msglen, "internal: the spool file in %s cannot be widened", s->dir);
        return -1;
    }
    if (spool_flush(s, msg, msglen) != 0) {
        return -1;
    }
    /* the write buffer (empty now) takes a chunk's int32 values */
    enum { CHUNK = SPOOL_BUF / sizeof(int32_t) };
    int16_t in[CHUNK];
    int32_t *out = (int32_t *)(void *)s->buf;
    uint64_t n = s->size / sizeof(int16_t), end = n;
    while (end > 0) {
        size_t c = end < CHUNK ? (size_t)end : CHUNK;
        uint64_t j = end - c;
        /* values j .. end - 1 are written over bytes 4j .. 4 end, at or after the 2 j where the
         * values not yet read end */
        if (spool_pread(s, in, c * sizeof *in, j * sizeof *in, msg, msglen) != 0) {
            return -1;
        }
        for (size_t i = 0; i < c; i++) {
            out[i] = in[i];
        }
        if (write_all(s, s->buf, c * sizeof *out, j * sizeof *out, msg, msglen) != 0) {
            return -1;
        }
        end = j;
    }
    s->size = n * sizeof(int32_t);
    if (lseek(s->fd, (off_t)s->size, SEEK_SET) < 0) {
        snprintf(msg, msglen, "cannot seek in the spool file in %s: %s", s->dir, strerror(errno));
        return -1;
    }
    return 0;
}

int spool_map(spool_t *s, const void **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (s->map != NULL || s->size == 0) {
        *out = s->map;
        return 0;
    }
    if (s->len != 0) {
        snprintf(msg, msglen, "internal: the spool file in %s is mapped before it is flushed",
                 s->dir);
        return -1;
    }
    if (s->size > (uint64_t)SIZE_MAX) {
        snprintf(msg, msglen, "the spool file in %s is too large to map here", s->dir);
        return -1;
    }
    void *p = mmap(NULL, (size_t)s->size, PROT_READ, MAP_SHARED, s->fd, 0);
    if (p == MAP_FAILED) {
        snprintf(msg, msglen, "cannot map the spool file in %s: %s", s->dir, strerror(errno));
        return -1;
    }
    s->map = p;
    s->map_len = s->size;
    *out = p;
    return 0;
}

void spool_close(spool_t *s)
{
    if (s->map != NULL) {
        munmap(s->map, (size_t)s->map_len);
        s->map = NULL;
        s->map_len = 0;
    }
    if (s->fd >= 0) {
        close(s->fd);
    }
    s->fd = -1;
    free(s->buf);
    s->buf = NULL;
}

int spool_reader_open(spool_reader_t *r, const spool_t *s, char *msg, size_t msglen)
{
    r->s = s;
    r->pos = r->len = 0;
    r->off = 0;
    r->buf = malloc(SPOOL_BUF);
    if (r->buf == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    return 0;
}

/* At least n bytes in the buffer: 1, 0 at the end, -1 on an error (a record cut short). */
static int reader_need(spool_reader_t *r, size_t n, char *msg, size_t msglen)
{
    if (r->len - r->pos >= n) {
        return 1;
    }
    size_t keep = r->len - r->pos;
    memmove(r->buf, r->buf + r->pos, keep);
    r->pos = 0;
    r->len = keep;
    uint64_t left = r->s->size - r->off;
    size_t want = SPOOL_BUF - keep;
    if ((uint64_t)want > left) {
        want = (size_t)left;
    }
    if (want > 0) {
        if (spool_pread(r->s, r->buf + keep, want, r->off, msg, msglen) != 0) {
            return -1;
        }
        r->off += want;
        r->len += want;
    }
    if (r->len < n) {
        if (r->len == 0) {
            return 0;
        }
        snprintf(msg, msglen, "the spool file in %s ends inside a record", r->s->dir);
        return -1;
    }
    return 1;
}

int spool_reader_get(spool_reader_t *r, void *p, size_t n, char *msg, size_t msglen)
{
    int k = reader_need(r, n, msg, msglen);
    if (k <= 0) {
        return k;
    }
    memcpy(p, r->buf + r->pos, n);
    r->pos += n;
    return 1;
}

long spool_reader_view(spool_reader_t *r, size_t n, size_t max, const void **p, char *msg,
                       size_t msglen)
{
    int k = reader_need(r, n, msg, msglen);
    if (k <= 0) {
        return k;
    }
    size_t c = (r->len - r->pos) / n;
    if (c > max) {
        c = max;
    }
    *p = r->buf + r->pos;
    r->pos += c * n;
    return (long)c;
}

void spool_reader_close(spool_reader_t *r)
{
    free(r->buf);
    r->buf = NULL;
}
