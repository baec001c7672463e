/* Spool files: unlinked temporary files that hold a record between the passes of `tg8a analyze`,
 * so its memory stays constant however long the record is. Written once front to back through a
 * buffer, then read back sequentially (spool_reader_t), at any offset (spool_pread), or mapped
 * read-only (spool_map) for readers that walk several places of it at once. The file is unlinked
 * right after mkstemp, so nothing is left behind even after a crash.
 *
 * A mapped spool counts in the process's resident set as far as its pages are touched, so only
 * readers of small spools map them (stats/engine.c says why the others read in chunks).
 */
#ifndef HOST_RECORD_SPOOL_H
#define HOST_RECORD_SPOOL_H

#include <stddef.h>
#include <stdint.h>

#define SPOOL_BUF 65536u

typedef struct {
    int fd;             /* -1 when closed */
    char dir[512];      /* where the file lives (for messages) */
    unsigned char *buf; /* write buffer, SPOOL_BUF bytes */
    size_t len;         /* bytes in buf */
    uint64_t size;      /* bytes written so far (flushed + buffered) */
    void *map;          /* spool_map's read-only mapping of size bytes, or NULL */
    uint64_t map_len;
} spool_t;

/**
 * \brief Picks the temporary directory: dir if given, else $TMPDIR if set and not empty, else /tmp.
 */
const char *spool_tmpdir(const char *dir);

/**
 * \brief Creates an unlinked temporary file in dir. Returns 0, or -1 with a message that names the
 *        directory and the reason ("cannot create a temporary file in DIR: Permission denied").
 */
int spool_create(spool_t *s, const char *dir, char *msg, size_t msglen);

/** \brief Wraps an open read-write descriptor (taken over) as a spool; for tests and pipes. */
int spool_attach(spool_t *s, int fd, const char *label, char *msg, size_t msglen);

/**
 * \brief Appends n bytes. Returns 0, or -1 with a message; a full disk says so ("no space left
 *        in the temporary directory DIR ...").
 */
int spool_write(spool_t *s, const void *p, size_t n, char *msg, size_t msglen);

/** \brief Writes out the buffer (call before reading). Returns 0 or -1 with a message. */
int spool_flush(spool_t *s, char *msg, size_t msglen);

/**
 * \brief Rewrites a spool of int16 values as the same values in int32 (native byte order), in
 *        place: the buffer is flushed, then the file is read back to front in chunks, each
 *        written widened at twice its offset, so no value is overwritten before it is read.
 *        Costs one read of the spool and one write of twice its bytes; the disk holds no more
 *        than the result. Later writes append after it. Not for a mapped spool. Returns 0, or
 *        -1 with a message.
 */
int spool_widen16(spool_t *s, char *msg, size_t msglen);

/** \brief Reads exactly n bytes at off (after spool_flush). Returns 0 or -1 with a message. */
int spool_pread(const spool_t *s, void *p, size_t n, uint64_t off, char *msg, size_t msglen);

/**
 * \brief Maps the flushed spool read-only (after spool_flush; no more writes). *out points at its
 *        size bytes (NULL for an empty spool); the mapping lives until spool_close. A second call
 *        returns the same mapping. Returns 0, or -1 with a message.
 */
int spool_map(spool_t *s, const void **out, char *msg, size_t msglen);

/** \brief Closes the file (its space is freed, it was unlinked), the mapping and the buffer. */
void spool_close(spool_t *s);

/** Sequential reader over a flushed spool. */
typedef struct {
    const spool_t *s;
    unsigned char *buf; /* SPOOL_BUF bytes */
    size_t pos, len;
    uint64_t off; /* file offset of buf[len] */
} spool_reader_t;

/** \brief Starts reading at offset 0. Returns 0 or -1 (out of memory). */
int spool_reader_open(spool_reader_t *r, const spool_t *s, char *msg, size_t msglen);

/**
 * \brief Reads exactly n bytes (n <= SPOOL_BUF). Returns 1, 0 at the end of the spool, -1 on an
 *        error (message set; a short tail is an error: the spool was written in whole records).
 */
int spool_reader_get(spool_reader_t *r, void *p, size_t n, char *msg, size_t msglen);

/**
 * \brief Reads up to max records of n bytes each (n <= SPOOL_BUF) in place: *p points at them in
 *        the reader's buffer, valid until the next call. A buffer of records whose size is a
 *        multiple of 8 bytes, read only this way or with spool_reader_get of that size, is
 *        aligned for doubles. Returns the records (at least 1 while one is left), 0 at the end,
 *        -1 on an error (message set; a short tail is an error).
 */
long spool_reader_view(spool_reader_t *r, size_t n, size_t max, const void **p, char *msg,
                       size_t msglen);

void spool_reader_close(spool_reader_t *r);

#endif
