/* The one format sniffer; see sniff.h. */
#include "record/sniff.h"

#include <string.h>

#include "base/util.h"
#include "record/logfile.h"
#include "tg8a_lmp.h"

size_t sniff_bom(const uint8_t *p, size_t n)
{
    return n >= 3 && p[0] == 0xEFu && p[1] == 0xBBu && p[2] == 0xBFu ? 3u : 0u;
}

/* Length of the well-formed UTF-8 multi-byte sequence at p (2..4), or 0. A sequence cut by the
 * end of the sniffed bytes counts as well formed: the next bytes were not looked at. */
static size_t utf8_seq(const uint8_t *p, size_t n)
{
    uint8_t c = p[0];
    size_t len = c >= 0xC2u && c <= 0xDFu ? 2u : c >= 0xE0u && c <= 0xEFu ? 3u
                 : c >= 0xF0u && c <= 0xF4u ? 4u : 0u;
    if (len == 0) {
        return 0; /* a continuation byte, an overlong lead (0xC0, 0xC1) or 0xF5..0xFF */
    }
    for (size_t i = 1; i < len; i++) {
        if (i >= n) {
            return n;
        }
        if ((p[i] & 0xC0u) != 0x80u) {
            return 0;
        }
    }
    return len;
}

static int is_text_byte(uint8_t c)
{
    return (c >= 0x20u && c < 0x7Fu) || c == '\t' || c == '\n' || c == '\v' || c == '\f' ||
           c == '\r';
}

sniff_kind_t sniff_format(const uint8_t *p, size_t n, int at_end)
{
    if (n == 0) {
        return SNIFF_EMPTY;
    }
    if (logfile_sniff(p, n)) {
        return SNIFF_LOG;
    }
    if (n < LOGFILE_MAGIC_LEN && at_end && memcmp(p, LOGFILE_MAGIC, n) == 0) {
        return SNIFF_LOG_TRUNCATED;
    }
    if (p[0] == TG8A_LMP_PREAMBLE) {
        return SNIFF_LMP;
    }
    size_t i = sniff_bom(p, n);
    int nul = 0, line_end = 0;
    while (i < n) {
        if (is_text_byte(p[i])) {
            line_end |= p[i] == '\n' || p[i] == '\r';
            i++;
            continue;
        }
        if (p[i] == 0) {
            nul = 1; /* text with a NUL byte, or binary: the other bytes decide */
            i++;
            continue;
        }
        size_t k = p[i] >= 0x80u ? utf8_seq(p + i, n - i) : 0u;
        if (k == 0) {
            return SNIFF_LMP; /* binary: a capture that starts inside a frame */
        }
        i += k;
    }
    /* NUL bytes among text lines: a damaged text file, which the text reader reports by line */
    return nul && !line_end ? SNIFF_LMP : SNIFF_TEXT;
}

void sniff_message(sniff_kind_t k, const char *name, size_t n, char *msg, size_t msglen)
{
    if (k == SNIFF_EMPTY) {
        util_errf(msg, msglen, "%s is empty (no samples, no log header)", name);
    } else if (k == SNIFF_LOG_TRUNCATED) {
        util_errf(msg, msglen,
                  "%s is a truncated tg8a log: %zu byte%s, cut inside its %d-byte magic (no "
                  "header, no samples)",
                  name, n, n == 1 ? "" : "s", LOGFILE_MAGIC_LEN);
    } else if (msglen > 0) {
        msg[0] = '\0';
    }
}
