/* Shared by the record/ fuzz targets (fuzz_record_*.c): the fuzzer's bytes as a file descriptor,
 * since the stream reader, the log reader and the input sources read descriptors. One unlinked
 * temporary file is rewritten for every input (no file per run). */
#ifndef TG8A_FUZZ_RECORD_H
#define TG8A_FUZZ_RECORD_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "fuzz.h"

/* A descriptor reading exactly data[0..size) from its start; the caller closes it. */
static inline int fuzz_record_fd(const uint8_t *data, size_t size)
{
    static int fd = -1;
    if (fd < 0) {
        FILE *f = tmpfile();
        FUZZ_CHECK(f != NULL, "tmpfile");
        fd = dup(fileno(f));
        fclose(f);
        FUZZ_CHECK(fd >= 0, "dup");
    }
    FUZZ_CHECK(ftruncate(fd, 0) == 0, "ftruncate");
    size_t done = 0;
    while (done < size) {
        ssize_t k = pwrite(fd, data + done, size - done, (off_t)done);
        FUZZ_CHECK(k > 0, "pwrite");
        done += (size_t)k;
    }
    int r = dup(fd);
    FUZZ_CHECK(r >= 0, "dup");
    FUZZ_CHECK(lseek(r, 0, SEEK_SET) == 0, "lseek"); /* dup shares the offset: rewind it */
    return r;
}

#endif
