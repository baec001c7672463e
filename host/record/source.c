/* Input sources: text columns, interleaved little-endian binary samples, and logs and LMP
 * captures through stream.h; see source.h. */
#include "record/source.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "record/channels.h"
#include "record/logfile.h"
#include "record/sniff.h"
#include "record/textcols.h"
#include "base/util.h"

#define SRC_BUF 65536u
#define SRC_MAX_CHANNELS 1024

struct src {
    src_event_t (*next)(src_t *s, src_sample_t *out); /* the kind's reader */
    int fd;
    int own_fd;
    char name[512];
    src_opts_t o;
    unsigned char *buf; /* SRC_BUF bytes */
    size_t pos, len;
    int eof;
    uint64_t position; /* text: current line; binary: current frame */
    char err[768];
    char warn[768];
    /* text state: the tokens of the columns being read on the current line (value,
     * temperature, time), the tokenizer and the header's names */
    char tok[4][SRC_TOKEN_MAX + 1];
    size_t tok_len[4];
    int tok_long[4];
    tcol_t tc;
    tcol_names_t names;
    src_info_t info;
    stream_t *stream; /* logs and LMP captures */
    /* a log of every channel read at another axis or temperature than it was recorded with:
     * the channels taken as the rate and the temperature (chan_pick) */
    int pick;
    int pick_rate, pick_temp;
};

#define N_FORMATS 9
static const char *const format_names[N_FORMATS] = {"text", "i16le", "i32le", "f32le", "f64le",
                                                     "log",  "lmp",   "lmp-cal", "auto"};

int src_format_parse(const char *name, src_format_t *out)
{
    for (int i = 0; i < N_FORMATS; i++) {
        if (strcmp(name, format_names[i]) == 0) {
            *out = (src_format_t)i;
            return 0;
        }
    }
    return -1;
}

const char *src_format_name(src_format_t f)
{
    return (unsigned)f < (unsigned)N_FORMATS ? format_names[f] : "?";
}

size_t src_format_width(src_format_t f)
{
    switch (f) {
    case SRC_I16LE:
        return 2;
    case SRC_I32LE:
    case SRC_F32LE:
        return 4;
    case SRC_F64LE:
        return 8;
    default:
        return 0;
    }
}

/* Refills the buffer keeping the unread bytes; returns 1 if bytes were added, 0 at the end of the
 * input, -1 on a read error (message set). */
static int fill(src_t *s)
{
    if (s->eof) {
        return 0;
    }
    if (s->pos > 0) {
        memmove(s->buf, s->buf + s->pos, s->len - s->pos);
        s->len -= s->pos;
        s->pos = 0;
    }
    for (;;) {
        ssize_t r = read(s->fd, s->buf + s->len, SRC_BUF - s->len);
        if (r > 0) {
            s->len += (size_t)r;
            return 1;
        }
        if (r == 0) {
            s->eof = 1;
            return 0;
        }
        if (errno == EINTR) {
            continue;
        }
        snprintf(s->err, sizeof s->err, "%s: read failed: %s", s->name, strerror(errno));
        return -1;
    }
}

/* A token for a message: at most 40 characters, non-printable bytes shown as '?'. */
static void printable(char *dst, size_t cap, const char *tok, size_t len)
{
    size_t n = 0;
    for (size_t i = 0; i < len && n + 4 < cap && i < 40; i++) {
        unsigned char c = (unsigned char)tok[i];
        dst[n++] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
    }
    if (len > 40 && n + 4 < cap) {
        dst[n++] = '.';
        dst[n++] = '.';
        dst[n++] = '.';
    }
    dst[n] = '\0';
}

/* Parses a whole token as a number. Returns 0 (number, possibly NaN/Inf), -1 (not a number). */
static int parse_number(const char *tok, size_t len, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(tok, &end);
    if (end != tok + len || len == 0) {
        return -1;
    }
    *out = v; /* ERANGE: overflow gives +-Inf (invalid later), underflow a tiny value, both fine */
    return 0;
}

static int is_integer_token(const char *tok, size_t len)
{
    size_t i = (len > 0 && (tok[0] == '-' || tok[0] == '+')) ? 1 : 0;
    if (i == len) {
        return 0;
    }
    for (; i < len; i++) {
        if (tok[i] < '0' || tok[i] > '9') {
            return 0;
        }
    }
    return 1;
}

/* "column 2" or "column 2 (gz)" for messages. */
static const char *col_label(const src_t *s, long col, char *buf, size_t len)
{
    const char *nm = tcol_name(&s->names, col);
    if (nm != NULL && nm[0] != '\0') {
        snprintf(buf, len, "column %ld (%s)", col, nm);
    } else {
        snprintf(buf, len, "column %ld", col);
    }
    return buf;
}

/* "FILE:LINE: 'tok' is not a number (column ...)". */
static src_event_t not_a_number(src_t *s, int k, long col, const char *what)
{
    char p[64], lab[128];
    printable(p, sizeof p, s->tok[k], s->tok_len[k]);
    snprintf(s->err, sizeof s->err, "%s:%llu: '%s' is not a number (%s%s)", s->name,
             (unsigned long long)s->position, p, what, col_label(s, col, lab, sizeof lab));
    return SRC_ERROR;
}

/*
 * Text: one sample per data line, fields split by the tokenizer of textcols.h (the delimiter
 * given or detected from the first line; quotes, '#' comments, LF/CRLF/CR). Lines without fields
 * are skipped; a header line was consumed at open (text_open).
 */
static src_event_t text_next(src_t *s, src_sample_t *out)
{
    const long want[4] = {s->info.column, s->info.temp_column, s->info.time_column,
                          s->info.flags_column};
    for (;;) {
        /* one line */
        tcol_line_start(&s->tc, s->info.delim);
        for (int k = 0; k < 4; k++) {
            s->tok_len[k] = 0;
            s->tok_long[k] = 0;
        }
        int line_end = 0, at_eof = 0;
        while (!line_end) {
            if (s->pos == s->len) {
                int r = fill(s);
                if (r < 0) {
                    return SRC_ERROR;
                }
                if (r == 0) {
                    at_eof = 1;
                    break;
                }
            }
            unsigned char c = s->buf[s->pos++];
            if (c == '\0') {
                /* binary data in a text file: say so rather than read a value cut at the NUL */
                snprintf(s->err, sizeof s->err,
                         "%s:%llu: a NUL byte (binary data in a text file?)", s->name,
                         (unsigned long long)s->position + 1u);
                return SRC_ERROR;
            }
            long f = -1;
            tcol_ev_t ev = tcol_byte(&s->tc, c, &f);
            if (ev == TCOL_EOL) {
                line_end = 1;
            } else if (ev == TCOL_CHAR) {
                for (int k = 0; k < 4; k++) {
                    if (f == want[k]) {
                        if (s->tok_len[k] < SRC_TOKEN_MAX) {
                            s->tok[k][s->tok_len[k]++] = (char)c;
                        } else {
                            s->tok_long[k] = 1;
                        }
                    }
                }
            }
        }
        const long nfields = s->tc.nfields;
        if (line_end || nfields > 0) {
            s->position++;
        }
        if (nfields == 0) {
            if (at_eof) {
                return SRC_END;
            }
            continue; /* blank or comment-only line */
        }
        char lab[128];
        if (want[0] >= nfields) {
            snprintf(s->err, sizeof s->err, "%s:%llu: no %s (the line has %ld field%s)", s->name,
                     (unsigned long long)s->position, col_label(s, want[0], lab, sizeof lab),
                     nfields, nfields == 1 ? "" : "s");
            return SRC_ERROR;
        }
        out->flags = 0;
        out->temp = 0.0;
        for (int k = 0; k < 4; k++) {
            if (want[k] < 0) {
                continue;
            }
            if (s->tok_long[k]) {
                snprintf(s->err, sizeof s->err,
                         "%s:%llu: the token in %s is longer than %d characters", s->name,
                         (unsigned long long)s->position, col_label(s, want[k], lab, sizeof lab),
                         SRC_TOKEN_MAX);
                return SRC_ERROR;
            }
            s->tok_len[k] = tcol_trim_end(s->tok[k], s->tok_len[k]);
            s->tok[k][s->tok_len[k]] = '\0';
        }
        /* the time stamp is required on every line that has a sample, valid or not */
        if (want[2] >= 0) {
            double t;
            if (want[2] >= nfields || s->tok_len[2] == 0) {
                snprintf(s->err, sizeof s->err, "%s:%llu: no time stamp in %s", s->name,
                         (unsigned long long)s->position, col_label(s, want[2], lab, sizeof lab));
                return SRC_ERROR;
            }
            if (parse_number(s->tok[2], s->tok_len[2], &t) != 0) {
                return not_a_number(s, 2, want[2], "time stamp, ");
            }
            if (!isfinite(t)) {
                char p[64];
                printable(p, sizeof p, s->tok[2], s->tok_len[2]);
                snprintf(s->err, sizeof s->err, "%s:%llu: the time stamp '%s' is not finite",
                         s->name, (unsigned long long)s->position, p);
                return SRC_ERROR;
            }
            out->time = t;
            out->flags |= SRC_F_TIME;
            if (is_integer_token(s->tok[2], s->tok_len[2]) && fabs(t) < 9.2e18) {
                out->time_i = strtoll(s->tok[2], NULL, 10);
                out->flags |= SRC_F_TIME_INT;
            }
        }
        /* tg8a dump's flags (record/samples.h): an invalid rate, an invalid or no temperature */
        unsigned long fl = 0;
        if (want[3] >= 0) {
            if (want[3] >= nfields || !is_integer_token(s->tok[3], s->tok_len[3]) ||
                s->tok[3][0] == '-') {
                char p[64];
                printable(p, sizeof p, s->tok[3], s->tok_len[3]);
                util_errf(s->err, sizeof s->err,
                          "%s:%llu: '%s' in %s is not a flags value (a number >= 0, as tg8a "
                          "dump writes)",
                          s->name, (unsigned long long)s->position, p,
                          col_label(s, want[3], lab, sizeof lab));
                return SRC_ERROR;
            }
            fl = strtoul(s->tok[3], NULL, 10);
        }
        /* the temperature is optional per line: missing, empty or NaN means "no reading" */
        if (want[1] >= 0 && want[1] < nfields && s->tok_len[1] > 0 &&
            (fl & (SAMPLE_F_TEMP_INVALID | SAMPLE_F_NO_TEMP)) == 0u) {
            double t;
            if (parse_number(s->tok[1], s->tok_len[1], &t) != 0) {
                return not_a_number(s, 1, want[1], "");
            }
            if (isfinite(t)) {
                out->temp = t;
                out->flags |= SRC_F_TEMP;
            }
        }
        if (s->tok_len[0] == 0 || (fl & SAMPLE_F_RATE_INVALID) != 0u) {
            return SRC_INVALID; /* an empty field, or flagged */
        }
        double v;
        if (parse_number(s->tok[0], s->tok_len[0], &v) != 0) {
            return not_a_number(s, 0, want[0], "");
        }
        if (!isfinite(v)) {
            return SRC_INVALID; /* nan, inf, or a value beyond the double range */
        }
        out->value = v;
        if (is_integer_token(s->tok[0], s->tok_len[0])) {
            out->flags |= SRC_F_INTEGER;
        }
        return SRC_SAMPLE;
    }
}

/* Resolves a column given by name (or keeps the number); -1 with a message naming the
 * columns there are. */
static int resolve_column(src_t *s, const char *opt, const char *name, long num, long *out,
                          char *msg, size_t msglen)
{
    if (name == NULL) {
        *out = num;
        return 0;
    }
    if (!s->info.header) {
        snprintf(msg, msglen,
                 "%s: %s %s names a column, but the first line is data, not a header of "
                 "column names (give the column's number)",
                 s->name, opt, name);
        return -1;
    }
    long i = tcol_find(&s->names, name);
    if (i < 0) {
        char list[512];
        tcol_list(&s->names, list, sizeof list);
        snprintf(msg, msglen, "%s: %s %s: no such column (the header has: %s)", s->name, opt,
                 name, list);
        return -1;
    }
    *out = i;
    return 0;
}

/* The first line with fields, peeked at in the buffer: the delimiter (when not given) and
 * whether it is a header of names (a field that is not a number); a header is consumed. Then
 * the columns named are resolved. Returns 0 or -1 (msg). */
static int text_open(src_t *s, char *msg, size_t msglen)
{
    const src_opts_t *o = &s->o;
    size_t start = s->pos; /* the first byte after a byte order mark */
    size_t lines = 0;      /* blank and comment lines before the first line with fields */
    size_t ls = start, le = 0;
    int found = 0;
    for (;;) {
        /* find the first line with fields in buf[start..len) */
        size_t i = start;
        lines = 0;
        found = 0;
        while (i < s->len) {
            size_t k = i;
            while (k < s->len && (s->buf[k] == ' ' || s->buf[k] == '\t' || s->buf[k] == '\v' ||
                                  s->buf[k] == '\f')) {
                k++;
            }
            /* a line with fields ends at a line end outside quotes; a comment at the first */
            const int fields = k < s->len && s->buf[k] != '#' && s->buf[k] != '\n' &&
                               s->buf[k] != '\r';
            size_t j = k;
            int quoted = 0;
            while (j < s->len && (quoted || (s->buf[j] != '\n' && s->buf[j] != '\r'))) {
                quoted ^= fields && s->buf[j] == '"';
                j++;
            }
            if (j == s->len && !s->eof) {
                break; /* the line goes on beyond the buffer */
            }
            if (fields) {
                ls = i;
                le = j;
                found = 1;
                break;
            }
            lines++;
            i = j + (j < s->len && s->buf[j] == '\r' && j + 1 < s->len && s->buf[j + 1] == '\n'
                         ? 2
                         : 1);
        }
        if (found || s->eof) {
            break;
        }
        if (s->pos == 0 && s->len == SRC_BUF) {
            break; /* a first line longer than the buffer: no header (data, as always) */
        }
        size_t before = s->pos;
        int r = fill(s); /* moves buf[pos..len) to the front */
        if (r < 0) {
            snprintf(msg, msglen, "%s", s->err);
            return -1;
        }
        start -= before;
        if (r == 0 && !s->eof) {
            break;
        }
    }
    s->info.delim = o->delim != TCOL_AUTO ? o->delim
                    : found               ? tcol_detect(s->buf + ls, le - ls)
                                          : TCOL_COMMA;
    if (found) {
        /* the line's fields, through the one tokenizer */
        tcol_t t;
        memset(&t, 0, sizeof t);
        tcol_line_start(&t, s->info.delim);
        tcol_names_t *h = &s->names;
        memset(h->off, 0, sizeof h->off);
        h->text[0] = '\0'; /* offset 0: the empty name of a field without characters */
        size_t used = 1;
        long cur = -1;
        /* by name, every field counts; by number only the columns read, so that a first line
         * with text in a column nobody reads stays data, as it always was */
        const int by_name = o->column_name != NULL || o->temp_column_name != NULL ||
                            (o->want_time && o->time_column_name != NULL) ||
                            (o->want_flags && o->flags_column_name != NULL);
        const long rd[4] = {o->column, o->temp_column, o->want_time ? o->time_column : -1,
                            o->want_flags ? o->flags_column : -1};
        int numeric = 1;
        char tok[SRC_TOKEN_MAX + 1];
        size_t tl = 0;
        size_t nn = 0;
        for (size_t i = ls; i <= le; i++) {
            long f = -1;
            tcol_ev_t ev = i < le ? tcol_byte(&t, s->buf[i], &f) : TCOL_EOL;
            if ((ev == TCOL_FIELD || ev == TCOL_CHAR || ev == TCOL_EOL) && f != cur) {
                if (cur >= 0 && nn < TCOL_MAX_NAMES) {
                    /* close field cur: store its name, judge it a number or not */
                    tl = tcol_trim_end(tok, tl);
                    /* a name: not a number, nor a malformed one ("0x", "1.2.3" stay errors) */
                    int read = by_name;
                    for (int k = 0; k < 4; k++) {
                        read |= rd[k] == cur;
                    }
                    if (read && tl > 0 && !tcol_is_number(tok, tl) &&
                        strchr("+-.0123456789", tok[0]) == NULL) {
                        numeric = 0;
                    }
                    while (nn < (size_t)cur && nn < TCOL_MAX_NAMES) {
                        h->off[nn++] = 0; /* unnamed: "" */
                    }
                    if (nn < TCOL_MAX_NAMES && used + tl + 1 <= TCOL_NAMES_BYTES) {
                        h->off[nn++] = (uint32_t)used;
                        memcpy(h->text + used, tok, tl);
                        used += tl;
                        h->text[used++] = '\0';
                    }
                }
                cur = f;
                tl = 0;
            }
            if (ev == TCOL_CHAR && tl < SRC_TOKEN_MAX) {
                tok[tl++] = (char)s->buf[i];
            }
            if (ev == TCOL_EOL) {
                break;
            }
        }
        /* fields that never got a character (empty ones at the end) still have a name: "" */
        while (nn < (size_t)t.nfields && nn < TCOL_MAX_NAMES) {
            h->off[nn++] = 0;
        }
        h->n = nn;
        if (!numeric) {
            s->info.header = 1;
            /* consume the lines before it and the header itself */
            size_t end = le;
            if (end < s->len && s->buf[end] == '\r') {
                end++;
                if (end < s->len && s->buf[end] == '\n') {
                    end++;
                } else if (end == s->len) {
                    s->tc.skip_lf = 1;
                }
            } else if (end < s->len) {
                end++;
            }
            s->pos = end;
            s->position = lines + 1;
        } else {
            h->n = 0;
        }
    }
    s->info.names = &s->names;
    if (resolve_column(s, "--column", o->column_name, o->column, &s->info.column, msg, msglen) !=
            0 ||
        resolve_column(s, "--temp-column", o->temp_column_name, o->temp_column,
                       &s->info.temp_column, msg, msglen) != 0) {
        return -1;
    }
    s->info.time_column = -1;
    if (o->want_time && resolve_column(s, "--time-column", o->time_column_name, o->time_column,
                                       &s->info.time_column, msg, msglen) != 0) {
        return -1;
    }
    s->info.flags_column = -1;
    if (o->want_flags && resolve_column(s, "--flags-column", o->flags_column_name,
                                        o->flags_column, &s->info.flags_column, msg,
                                        msglen) != 0) {
        return -1;
    }
    return 0;
}

static double decode(const unsigned char *p, src_format_t f)
{
    switch (f) {
    case SRC_I16LE: {
        uint16_t u = (uint16_t)(p[0] | (unsigned)p[1] << 8);
        return (double)(int16_t)u;
    }
    case SRC_I32LE: {
        uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                     (uint32_t)p[3] << 24;
        return (double)(int32_t)u;
    }
    case SRC_F32LE: {
        uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                     (uint32_t)p[3] << 24;
        float x;
        memcpy(&x, &u, sizeof x);
        return (double)x;
    }
    case SRC_F64LE: {
        uint64_t u = 0;
        for (int i = 7; i >= 0; i--) {
            u = u << 8 | p[i];
        }
        double x;
        memcpy(&x, &u, sizeof x);
        return x;
    }
    default:
        return (double)NAN; /* NAN is a float: the cast keeps clang's -Wdouble-promotion quiet */
    }
}

/* Makes a whole frame of a binary format available in the buffer: 1, or 0 at the end (with
 * the warning for trailing bytes), or -1 on a read error. */
static int frame_ready(src_t *s, size_t frame)
{
    while (s->len - s->pos < frame) {
        int r = fill(s);
        if (r < 0) {
            return -1;
        }
        if (r == 0) {
            size_t rest = s->len - s->pos;
            if (rest > 0) {
                snprintf(s->warn, sizeof s->warn,
                         "%s: %zu trailing byte%s ignored (the size is not a multiple of the "
                         "%zu-byte frame of %ld channel%s)",
                         s->name, rest, rest == 1 ? "" : "s", frame, s->o.channels,
                         s->o.channels == 1 ? "" : "s");
                s->pos = s->len;
            }
            return 0;
        }
    }
    return 1;
}

static src_event_t binary_next(src_t *s, src_sample_t *out)
{
    size_t w = src_format_width(s->o.format);
    size_t frame = w * (size_t)s->o.channels;
    int r = frame_ready(s, frame);
    if (r <= 0) {
        return r < 0 ? SRC_ERROR : SRC_END;
    }
    const unsigned char *p = s->buf + s->pos;
    s->pos += frame;
    s->position++;
    out->flags = 0;
    out->temp = 0.0;
    if (s->o.temp_channel >= 0) {
        double t = decode(p + w * (size_t)s->o.temp_channel, s->o.format);
        if (isfinite(t)) {
            out->temp = t;
            out->flags |= SRC_F_TEMP;
        }
    }
    double v = decode(p + w * (size_t)s->o.channel, s->o.format);
    if (!isfinite(v)) {
        return SRC_INVALID;
    }
    out->value = v;
    if (s->o.format == SRC_I16LE || s->o.format == SRC_I32LE) {
        out->flags |= SRC_F_INTEGER;
    }
    return SRC_SAMPLE;
}

/* Whole frames in the buffer for a bulk read (of an integer format when ints): up to max, at
 * least 1 while one is left; 0 at the end (with src_next's warning for trailing bytes); -1 on
 * a read error or for a source of another kind. */
static long bulk_begin(src_t *s, int ints, size_t max)
{
    const src_format_t f = s->o.format;
    if (s->next != binary_next || (ints && f != SRC_I16LE && f != SRC_I32LE)) {
        snprintf(s->err, sizeof s->err, "%s: internal: a bulk read of %s input", s->name,
                 src_format_name(s->info.format));
        return -1;
    }
    const size_t frame = src_format_width(f) * (size_t)s->o.channels;
    int r = frame_ready(s, frame);
    if (r <= 0) {
        return r;
    }
    size_t n = (s->len - s->pos) / frame;
    if (n > max) {
        n = max;
    }
    if (n > (size_t)LONG_MAX) {
        n = (size_t)LONG_MAX;
    }
    return (long)n;
}

/* One channel of n frames of an integer format into out. The byte loads are written out (no
 * host byte order assumed); for one channel the stride is a constant, so the compiler turns the
 * loop into vector loads. */
static void decode_ints(const unsigned char *p, size_t frame, src_format_t f, size_t n,
                        int32_t *out)
{
    if (f == SRC_I16LE) {
        if (frame == 2) {
            for (size_t i = 0; i < n; i++) {
                out[i] = (int16_t)(uint16_t)(p[2 * i] | (unsigned)p[2 * i + 1] << 8);
            }
        } else {
            for (size_t i = 0; i < n; i++, p += frame) {
                out[i] = (int16_t)(uint16_t)(p[0] | (unsigned)p[1] << 8);
            }
        }
        return;
    }
    if (frame == 4) {
        for (size_t i = 0; i < n; i++) {
            const unsigned char *q = p + 4 * i;
            out[i] = (int32_t)((uint32_t)q[0] | (uint32_t)q[1] << 8 | (uint32_t)q[2] << 16 |
                               (uint32_t)q[3] << 24);
        }
    } else {
        for (size_t i = 0; i < n; i++, p += frame) {
            out[i] = (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                               (uint32_t)p[3] << 24);
        }
    }
}

long src_read_ints(src_t *s, int32_t *val, int32_t *temp, size_t max)
{
    long n = bulk_begin(s, 1, max);
    if (n <= 0) {
        return n;
    }
    const src_format_t f = s->o.format;
    const size_t w = src_format_width(f);
    const size_t frame = w * (size_t)s->o.channels;
    const unsigned char *p = s->buf + s->pos;
    decode_ints(p + w * (size_t)s->o.channel, frame, f, (size_t)n, val);
    if (temp != NULL && s->o.temp_channel >= 0) {
        decode_ints(p + w * (size_t)s->o.temp_channel, frame, f, (size_t)n, temp);
    }
    s->pos += (size_t)n * frame;
    s->position += (uint64_t)n;
    return n;
}

long src_read_values(src_t *s, double *val, double *temp, size_t max)
{
    long n = bulk_begin(s, 0, max);
    if (n <= 0) {
        return n;
    }
    const src_format_t f = s->o.format;
    const size_t w = src_format_width(f);
    const size_t frame = w * (size_t)s->o.channels;
    const unsigned char *p = s->buf + s->pos;
    const size_t vo = w * (size_t)s->o.channel;
    for (size_t i = 0; i < (size_t)n; i++) {
        val[i] = decode(p + i * frame + vo, f);
    }
    if (temp != NULL && s->o.temp_channel >= 0) {
        const size_t to = w * (size_t)s->o.temp_channel;
        for (size_t i = 0; i < (size_t)n; i++) {
            temp[i] = decode(p + i * frame + to, f);
        }
    }
    s->pos += (size_t)n * frame;
    s->position += (uint64_t)n;
    return n;
}

/* ---- logs and LMP captures, through the pull reader of stream.h ---- */

/* The damage a log or capture showed, for the warning after the end (the samples around it
 * are kept; gaps end segments). */
static void stream_warning(src_t *s)
{
    stream_stats_t st;
    stream_stats(s->stream, &st);
    char w[600] = "";
    size_t n = 0;
#define ADD(...) n += (size_t)snprintf(w + n, n < sizeof w ? sizeof w - n : 0, __VA_ARGS__)
    if (st.gaps > 0) {
        ADD("; %llu gap%s (%llu samples missing): segments end there",
            (unsigned long long)st.gaps, st.gaps == 1 ? "" : "s", (unsigned long long)st.lost);
    }
    if (st.bad_frames > 0 || st.lmp.bytes_skipped > 0) {
        /* damaged frames, one per damaged region: not the decoder's resync candidates */
        ADD("; %llu CRC errors, %llu bytes skipped", (unsigned long long)st.bad_frames,
            (unsigned long long)st.lmp.bytes_skipped);
    }
    if (st.other_frames + st.lmp.unknown_type + st.lmp.bad_length > 0) {
        ADD("; %llu frames of other types skipped",
            (unsigned long long)(st.other_frames + st.lmp.unknown_type + st.lmp.bad_length));
    }
    if (st.bad_lines > 0) {
        ADD("; %llu malformed lines skipped", (unsigned long long)st.bad_lines);
    }
    if (st.log.corrupt_regions > 0) {
        ADD("; %llu damaged regions (%llu bytes) skipped",
            (unsigned long long)st.log.corrupt_regions, (unsigned long long)st.log.bytes_skipped);
    }
    if (st.log.torn_bytes > 0) {
        ADD("; torn tail: %llu bytes dropped", (unsigned long long)st.log.torn_bytes);
    }
#undef ADD
    if (w[0] != '\0') {
        util_errf(s->warn, sizeof s->warn, "%s (%s): %s", s->name,
                  src_format_name(s->info.format), w + 2);
    }
}

static src_event_t src_next_stream(src_t *s, src_sample_t *out)
{
    stream_event_t ev;
    int k = stream_next(s->stream, &ev);
    if (k < 0) {
        snprintf(s->err, sizeof s->err, "%s", stream_error(s->stream));
        return SRC_ERROR;
    }
    if (k == 0) {
        stream_warning(s);
        return SRC_END;
    }
    if (ev.type == STREAM_EV_GAP) {
        out->missing = ev.gap_count;
        return SRC_GAP;
    }
    const sample_t *m = &ev.sample;
    sample_t picked;
    if (s->pick) {
        chan_pick(m, s->pick_rate, s->pick_temp, &picked);
        m = &picked;
    }
    s->position++;
    out->temp = 0.0;
    if ((m->flags & (SAMPLE_F_TEMP_INVALID | SAMPLE_F_NO_TEMP)) == 0u) {
        double t = s->info.integer ? (double)m->temp_counts : m->temp;
        if (isfinite(t)) {
            out->temp = t;
            out->flags |= SRC_F_TEMP;
        }
    }
    double v = s->info.integer ? (double)m->rate_counts : m->rate;
    if ((m->flags & SAMPLE_F_RATE_INVALID) != 0u || !isfinite(v)) {
        return SRC_INVALID; /* saturated, flagged by the sensor's status, or not a number */
    }
    out->value = v;
    if (s->info.integer) {
        out->flags |= SRC_F_INTEGER;
    }
    return SRC_SAMPLE;
}

/* Opens the stream kind on s->fd with the bytes already in s->buf. Returns 0 or -1 (msg). */
static int src_open_stream(src_t *s, stream_format_t fmt, char *msg, size_t msglen)
{
    stream_opts_t so;
    memset(&so, 0, sizeof so);
    so.format = fmt;
    so.rate_axis = s->o.axis;
    so.temp_index = s->o.temp_index;
    char err[768];
    /* the stream does not own the descriptor: src_close closes it */
    s->stream = stream_open_fd_pre(s->fd, 0, s->name, &so, s->buf + s->pos, s->len - s->pos,
                                        err, sizeof err);
    if (s->stream == NULL) {
        snprintf(msg, msglen, "%s", err);
        return -1;
    }
    s->pos = s->len = 0;
    const stream_info_t *in = stream_info(s->stream);
    s->info.is_stream = 1;
    s->info.temps = 1;
    s->info.format = in->format == STREAM_FMT_LOG       ? SRC_LOG
                     : in->format == STREAM_FMT_LMP_CAL ? SRC_LMP_CAL
                                                      : SRC_LMP;
    s->info.integer = in->value_kind == SAMPLE_VK_I32;
    s->info.scale = s->info.integer ? in->rate_scale : 0.0;
    s->info.temp_scale = s->info.integer ? in->temp_scale : 0.0;
    s->info.rate_hz = in->format == STREAM_FMT_LOG && in->rate_hz > 0.0 ? in->rate_hz : 0.0;
    s->info.unit = in->rate_unit;
    s->info.axis = in->log == NULL ? "zxyz"[s->o.axis] : in->log->rate_axis;
    if (in->log != NULL && in->log->chan_mask != 0u) {
        /* a log of every channel (format 2) holds all three rates and four temperatures:
         * --axis and --temp choose among them; without them, the ones it was recorded with */
        const char rec = in->log->rate_axis;
        const int axis = s->o.axis != 0 ? s->o.axis
                         : rec == 'x'   ? TG8A_LMP_AXIS_X
                         : rec == 'y'   ? TG8A_LMP_AXIS_Y
                                        : TG8A_LMP_AXIS_Z;
        const int ti = s->o.temp_index != 0 ? s->o.temp_index : in->log->temp_index;
        s->pick_rate = chan_of_axis(axis);
        s->pick_temp = CHAN_T0 + (ti >= 0 && ti <= 3 ? ti : 0);
        s->pick = s->o.axis != 0 || s->o.temp_index != 0;
        if (s->pick && !CHAN_HAS(in->log->chan_mask, s->pick_rate)) {
            snprintf(msg, msglen, "%s: the log does not hold channel %s (--axis)", s->name,
                     chan_name(s->pick_rate));
            return -1;
        }
        if (s->pick) {
            s->info.axis = "zxyz"[axis];
        }
    } else if (in->log != NULL) {
        /* a log of format 1 holds one axis and one temperature, chosen when it was recorded */
        char axis = in->log->rate_axis;
        if (s->o.axis != 0 && axis != 0 && axis != "zxyz"[s->o.axis]) {
            snprintf(msg, msglen, "%s: the log holds axis %c (--axis %c asked for another)",
                     s->name, axis, "zxyz"[s->o.axis]);
            return -1;
        }
        if (s->o.temp_index != 0 && s->o.temp_index != in->log->temp_index) {
            snprintf(msg, msglen, "%s: the log holds temperature %d (--temp %d asked for another)",
                     s->name, in->log->temp_index, s->o.temp_index);
            return -1;
        }
    }
    s->next = src_next_stream;
    return 0;
}

/* Reads up to SNIFF_LEN bytes into s->buf. Returns 0 or -1 (msg). */
static int sniff_fill(src_t *s, char *msg, size_t msglen)
{
    while (s->len < SNIFF_LEN && !s->eof) {
        ssize_t r = read(s->fd, s->buf + s->len, SNIFF_LEN - s->len);
        if (r > 0) {
            s->len += (size_t)r;
        } else if (r == 0) {
            s->eof = 1;
        } else if (errno != EINTR) {
            snprintf(msg, msglen, "%s: read failed: %s", s->name, strerror(errno));
            return -1;
        }
    }
    return 0;
}

src_t *src_open_fd(int fd, const char *name, const src_opts_t *opts, char *msg, size_t msglen)
{
    if ((unsigned)opts->format > (unsigned)SRC_AUTO) {
        snprintf(msg, msglen, "unknown input format");
        return NULL;
    }
    if (opts->axis > TG8A_LMP_AXIS_Z || opts->temp_index > 3) {
        snprintf(msg, msglen, "bad rate axis or temperature index");
        return NULL;
    }
    if (opts->format == SRC_TEXT || opts->format >= SRC_LOG) {
        if (opts->column < 0 || opts->temp_column < -1) {
            snprintf(msg, msglen, "a column must be 0 or more");
            return NULL;
        }
    } else if (opts->channels < 1 || opts->channels > SRC_MAX_CHANNELS || opts->channel < 0 ||
               opts->channel >= opts->channels || opts->temp_channel < -1 ||
               opts->temp_channel >= opts->channels) {
        snprintf(msg, msglen, "a channel must be in 0..channels-1, with 1..%d channels",
                 SRC_MAX_CHANNELS);
        return NULL;
    }
    src_t *s = calloc(1, sizeof *s);
    unsigned char *buf = malloc(SRC_BUF);
    if (s == NULL || buf == NULL) {
        free(s);
        free(buf);
        snprintf(msg, msglen, "out of memory");
        return NULL;
    }
    s->buf = buf;
    s->fd = fd;
    s->own_fd = fd != 0;
    snprintf(s->name, sizeof s->name, "%s", name);
    s->o = *opts;
    s->info.format = opts->format;
    s->info.integer = opts->format == SRC_I16LE || opts->format == SRC_I32LE;
    src_format_t f = opts->format;
    if (f == SRC_AUTO || f == SRC_LOG || f == SRC_TEXT) {
        if (sniff_fill(s, msg, msglen) != 0) {
            goto fail;
        }
        /* the one sniffer (sniff.h), as tg8a dump has it; an empty input reads as text with no
         * samples, which analyze and selftest report as too few samples */
        sniff_kind_t kind = sniff_format(s->buf, s->len, s->eof);
        if (kind == SNIFF_LOG_TRUNCATED && f != SRC_TEXT) {
            sniff_message(kind, name, s->len, msg, msglen);
            goto fail;
        }
        if (f == SRC_AUTO) {
            f = kind == SNIFF_LOG ? SRC_LOG : kind == SNIFF_LMP ? SRC_LMP : SRC_TEXT;
        } else if (f == SRC_LOG && kind != SNIFF_LOG) {
            snprintf(msg, msglen, "%s: not a tg8a log (no log magic at its start)", name);
            goto fail;
        }
        if (f == SRC_TEXT) {
            s->pos = sniff_bom(s->buf, s->len); /* a UTF-8 byte order mark is no data */
        }
        s->info.format = f;
    }
    if (f >= SRC_LOG) {
        stream_format_t tf = f == SRC_LOG       ? STREAM_FMT_LOG
                           : f == SRC_LMP_CAL ? STREAM_FMT_LMP_CAL
                           : opts->format == SRC_AUTO ? STREAM_FMT_AUTO
                                                      : STREAM_FMT_LMP;
        if (src_open_stream(s, tf, msg, msglen) != 0) {
            goto fail;
        }
        if (opts->column != 0 || opts->temp_column >= 0 || opts->column_name != NULL ||
            opts->temp_column_name != NULL || opts->want_time || opts->want_flags) {
            snprintf(msg, msglen,
                     "%s is %s: its samples carry their temperature (--column and "
                     "--temp-column apply to text)",
                     name, s->info.format == SRC_LOG ? "a tg8a log" : "an LMP frame capture");
            goto fail;
        }
        return s;
    }
    if (opts->axis != 0) {
        snprintf(msg, msglen, "%s: --axis applies to LMP captures (this is %s input)", name,
                 format_names[f]);
        goto fail;
    }
    if (f == SRC_TEXT) {
        if (text_open(s, msg, msglen) != 0) {
            goto fail;
        }
    } else if (opts->column_name != NULL || opts->temp_column_name != NULL || opts->want_time ||
               opts->want_flags) {
        snprintf(msg, msglen,
                 "%s: column names, --time-column and --flags-column apply to text input", name);
        goto fail;
    }
    s->next = f == SRC_TEXT ? text_next : binary_next;
    return s;
fail:
    if (s->stream != NULL) {
        stream_close(s->stream);
    }
    free(s->buf);
    free(s);
    return NULL;
}

src_t *src_open(const char *path, const src_opts_t *opts, char *msg, size_t msglen)
{
    if (path == NULL || strcmp(path, "-") == 0) {
        return src_open_fd(0, "stdin", opts, msg, msglen);
    }
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        snprintf(msg, msglen, "%s: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        snprintf(msg, msglen, "%s: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    if (S_ISDIR(st.st_mode)) {
        snprintf(msg, msglen, "%s: is a directory, not a record", path);
        close(fd);
        return NULL;
    }
    src_t *s = src_open_fd(fd, path, opts, msg, msglen);
    if (s == NULL) {
        close(fd);
    }
    return s;
}

src_event_t src_next(src_t *s, src_sample_t *out)
{
    out->flags = 0;
    out->missing = 0;
    return s->next(s, out);
}

const char *src_error(const src_t *s)
{
    return s->err;
}

const char *src_warning(const src_t *s)
{
    return s->warn;
}

uint64_t src_position(const src_t *s)
{
    return s->position;
}

const src_info_t *src_info(const src_t *s)
{
    return &s->info;
}

int src_stream_stats(const src_t *s, stream_stats_t *out)
{
    if (s->stream == NULL) {
        return -1;
    }
    stream_stats(s->stream, out);
    return 0;
}

void src_close(src_t *s)
{
    if (s == NULL) {
        return;
    }
    if (s->stream != NULL) {
        stream_close(s->stream);
    }
    if (s->own_fd) {
        close(s->fd);
    }
    free(s->buf);
    free(s);
}

void src_opts_default(src_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->format = SRC_AUTO;
    o->temp_column = -1;
    o->channels = 1;
    o->temp_channel = -1;
}
