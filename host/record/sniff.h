/* The one format sniffer of recorded input (DESIGN.md section 4.2): tells a tg8a log, an LMP frame
 * capture and text apart by the first SNIFF_LEN bytes, so that `tg8a dump` (stream.c) and the
 * input sources of `analyze` and `selftest` (source.c) read the same file the same way.
 *
 *   empty input                          SNIFF_EMPTY (each caller says what that means to it)
 *   the 8-byte log magic                 SNIFF_LOG
 *   a proper prefix of it, then the end  SNIFF_LOG_TRUNCATED (a log cut inside its magic)
 *   first byte 0xFF (the LMP preamble)   SNIFF_LMP
 *   a byte that is not text              SNIFF_LMP (a capture that starts inside a frame)
 *   otherwise                            SNIFF_TEXT
 *
 * Text bytes are printable ASCII, \t \n \v \f \r (what the text readers treat as white space or
 * line ends) and well-formed UTF-8 sequences (a comment may say "°C"); a UTF-8 byte order mark at
 * the start is text too. Other control bytes are binary; NUL bytes are too, unless the rest is
 * text with a line end: then it is a damaged text file, which the text readers report by line
 * (an LMP frame always holds other control bytes or bytes that are not UTF-8).
 */
#ifndef HOST_RECORD_SNIFF_H
#define HOST_RECORD_SNIFF_H

#include <stddef.h>
#include <stdint.h>

#define SNIFF_LEN 64u /* bytes a caller reads (or all there are) before calling sniff_format */

typedef enum {
    SNIFF_EMPTY = 0,
    SNIFF_LOG = 1,
    SNIFF_LOG_TRUNCATED = 2,
    SNIFF_LMP = 3,
    SNIFF_TEXT = 4
} sniff_kind_t;

/** \brief The format of input that starts with p[0..n). at_end: the input has no more bytes
 *         (a short input that is a prefix of the log magic is then a truncated log). */
sniff_kind_t sniff_format(const uint8_t *p, size_t n, int at_end);

/** \brief Length of a UTF-8 byte order mark at p (3), or 0: text readers skip it. */
size_t sniff_bom(const uint8_t *p, size_t n);

/** \brief A message for the kinds that are an error to every reader (SNIFF_EMPTY,
 *         SNIFF_LOG_TRUNCATED), naming the input; "" for the others. */
void sniff_message(sniff_kind_t k, const char *name, size_t n, char *msg, size_t msglen);

#endif
