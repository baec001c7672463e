/* Pull reader of samples from logs, LMP captures and text; see stream.h. */
#include "record/stream.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/util.h"

#define IN_CAP 65536
#define LINE_MAX_LEN 4096
#define PEEK 64

struct stream {
    int fd;
    int own;
    char name[512];
    stream_opts_t opts;
    stream_info_t info;
    stream_stats_t st;
    char err[700];
    /* bytes of LMP and text input */
    uint8_t *in;
    size_t in_len, in_pos;
    int in_eof;
    /* LMP */
    tg8a_lmp_dec_t dec;
    uint8_t frame_data[TG8A_LMP_MAX_DATA]; /* payload of the last frame event */
    int want_type; /* 0: lock on the first known type */
    tg8a_lmp_select_t sel;
    /* log */
    logfile_r_t log;
    int log_open;
    logfile_rec_t rec;
    uint32_t rec_i;
    int have_rec;
    uint64_t expect;
    int have_expect;
    /* text */
    char line[LINE_MAX_LEN + 1];
    size_t line_len;
    int line_long;
    int seen_content;
    uint64_t line_no;
    uint64_t text_index;
    /* an event held back behind a gap */
    int have_pending;
    stream_event_t pending;
};

static const char *const fmt_names[] = {"auto", "log", "lmp", "lmp-cal", "text"};

int stream_format_parse(const char *name, stream_format_t *out)
{
    for (int i = 0; i < 5; i++) {
        if (strcmp(name, fmt_names[i]) == 0) {
            *out = (stream_format_t)i;
            return 0;
        }
    }
    return -1;
}

const char *stream_format_name(stream_format_t f)
{
    return (int)f >= 0 && (int)f < 5 ? fmt_names[f] : "?";
}

void stream_sample_from_lmp(const tg8a_lmp_frame_t *f, const tg8a_lmp_sample_t *ls,
                          sample_t *out)
{
    memset(out, 0, sizeof *out);
    out->index = ls->index;
    out->status = ls->status;
    if ((ls->flags & TG8A_LMP_F_RATE_INVALID) != 0u) {
        out->flags |= SAMPLE_F_RATE_INVALID;
    }
    if ((ls->flags & TG8A_LMP_F_TEMP_INVALID) != 0u) {
        out->flags |= SAMPLE_F_TEMP_INVALID;
    }
    if (ls->kind == TG8A_LMP_KIND_I24) {
        out->rate_counts = ls->rate_counts;
        out->temp_counts = ls->temp_counts;
        /* exact: a 24-bit code times a power-of-two scale */
        out->rate = (double)ls->rate_counts * f->layout->rate_scale;
        out->temp = (double)ls->temp_counts * f->layout->temp_scale;
    } else {
        out->rate_f = ls->rate_f;
        out->temp_f = ls->temp_f;
        out->rate = (double)ls->rate_f;
        out->temp = (double)ls->temp_f;
    }
}

/* Reads more input bytes: the count, 0 at the end, -1 on error. */
static long in_more(stream_t *s)
{
    if (s->in_eof) {
        return 0;
    }
    if (s->in_pos == s->in_len) {
        s->in_pos = 0;
        s->in_len = 0;
    }
    for (;;) {
        ssize_t k = read(s->fd, s->in + s->in_len, IN_CAP - s->in_len);
        if (k < 0 && errno == EINTR) {
            continue;
        }
        if (k < 0) {
            util_errf(s->err, sizeof s->err, "read %s: %s", s->name, strerror(errno));
            return -1;
        }
        if (k == 0) {
            s->in_eof = 1;
        }
        s->in_len += (size_t)k;
        return (long)k;
    }
}

static void set_lmp_info(stream_t *s, uint8_t type)
{
    const tg8a_lmp_layout_t *lay = tg8a_lmp_layout(type);
    s->want_type = type;
    s->info.lmp_type = type;
    s->info.format = type == TG8A_LMP_TYPE_CAL ? STREAM_FMT_LMP_CAL : STREAM_FMT_LMP;
    if (lay != NULL && lay->kind == TG8A_LMP_KIND_I24) {
        s->info.value_kind = SAMPLE_VK_I32;
        s->info.rate_scale = lay->rate_scale;
        s->info.temp_scale = lay->temp_scale;
    } else {
        s->info.value_kind = SAMPLE_VK_F32;
        s->info.rate_scale = 1.0;
        s->info.temp_scale = 1.0;
    }
}

/* A sample event, preceded by a gap event when samples are missing before it. */
static void emit_sample(stream_t *s, const sample_t *smp, uint64_t lost_before,
                        int reason, stream_event_t *ev)
{
    stream_event_t e;
    memset(&e, 0, sizeof e);
    e.type = STREAM_EV_SAMPLE;
    e.sample = *smp;
    s->st.samples++;
    if ((smp->flags & SAMPLE_F_RATE_INVALID) != 0u) {
        s->st.invalid++;
    }
    if (lost_before > 0) {
        memset(ev, 0, sizeof *ev);
        ev->type = STREAM_EV_GAP;
        ev->gap_first = smp->index - lost_before;
        ev->gap_count = lost_before;
        ev->gap_reason = reason;
        s->st.gaps++;
        s->st.lost += lost_before;
        s->pending = e;
        s->have_pending = 1;
    } else {
        *ev = e;
    }
}

static int next_lmp(stream_t *s, stream_event_t *ev)
{
    for (;;) {
        size_t used = 0;
        tg8a_lmp_frame_t f;
        tg8a_status_t r;
        if (s->in_pos < s->in_len) {
            r = tg8a_lmp_decode(&s->dec, s->in + s->in_pos, s->in_len - s->in_pos, &used, &f);
            s->in_pos += used;
        } else if (!s->in_eof) {
            if (in_more(s) < 0) {
                return -1;
            }
            continue;
        } else {
            /* the end: frames may still wait behind a false header that announced more bytes
             * than came; abandon candidates until the buffer is empty */
            r = tg8a_lmp_decode(&s->dec, NULL, 0, &used, &f);
            if (r != TG8A_OK) {
                if (tg8a_lmp_dec_abandon(&s->dec) == TG8A_OK) {
                    continue;
                }
                return 0;
            }
        }
        if (r != TG8A_OK || f.layout == NULL) {
            continue; /* more bytes needed, or a frame of unknown layout (counted) */
        }
        if (!TG8A_LMP_IS_SAMPLE_KIND(f.layout->kind)) {
            /* a report or a chunk: no sample, never what the stream locks on */
            if (!s->opts.frames) {
                s->st.other_frames++;
                continue;
            }
            memcpy(s->frame_data, f.data, f.length);
            memset(ev, 0, sizeof *ev);
            ev->type = STREAM_EV_FRAME;
            ev->frame = f;
            ev->frame.data = s->frame_data;
            return 1;
        }
        if (s->want_type == 0) {
            set_lmp_info(s, f.type);
        }
        if (f.type != s->want_type) {
            s->st.other_frames++;
            continue;
        }
        tg8a_lmp_sample_t ls;
        if (tg8a_lmp_sample(&f, &s->sel, &ls) != TG8A_OK) {
            continue;
        }
        sample_t smp;
        stream_sample_from_lmp(&f, &ls, &smp);
        emit_sample(s, &smp, f.lost, LOGFILE_GAP_COUNTER, ev);
        return 1;
    }
}

/* Parses the assembled line; 1 if it produced an event. */
static int text_line(stream_t *s, stream_event_t *ev)
{
    s->line_no++;
    if (s->line_long) {
        s->line_long = 0;
        s->st.bad_lines++;
        if (s->st.first_bad_line == 0) {
            s->st.first_bad_line = s->line_no;
        }
        return 0;
    }
    s->line[s->line_len] = '\0';
    double rate = 0.0, temp = 0.0;
    int has_temp = 0;
    int k = sample_parse_text_line(s->line, !s->seen_content, &rate, &temp, &has_temp);
    const char *p = s->line;
    while (*p == ' ' || *p == '\t' || *p == '\r') {
        p++;
    }
    if (*p != '\0' && *p != '#') {
        s->seen_content = 1;
    }
    if (k < 0) {
        s->st.bad_lines++;
        if (s->st.first_bad_line == 0) {
            s->st.first_bad_line = s->line_no;
        }
        return 0;
    }
    if (k == 0) {
        return 0;
    }
    sample_t smp;
    memset(&smp, 0, sizeof smp);
    smp.index = s->text_index++;
    smp.rate = rate;
    smp.temp = temp;
    if (!isfinite(rate)) {
        smp.flags |= SAMPLE_F_RATE_INVALID;
    }
    if (!has_temp) {
        smp.flags |= SAMPLE_F_NO_TEMP;
    } else if (!isfinite(temp)) {
        smp.flags |= SAMPLE_F_TEMP_INVALID;
    }
    emit_sample(s, &smp, 0, 0, ev);
    return 1;
}

static int next_text(stream_t *s, stream_event_t *ev)
{
    for (;;) {
        while (s->in_pos < s->in_len) {
            char c = (char)s->in[s->in_pos++];
            if (c == '\n') {
                int k = text_line(s, ev);
                s->line_len = 0;
                if (k) {
                    return 1;
                }
                continue;
            }
            if (s->line_len < LINE_MAX_LEN) {
                s->line[s->line_len++] = c;
            } else {
                s->line_long = 1;
            }
        }
        long k = in_more(s);
        if (k < 0) {
            return -1;
        }
        if (k == 0 && s->in_eof) {
            if (s->line_len > 0 || s->line_long) {
                /* a last line without its newline */
                int r = text_line(s, ev);
                s->line_len = 0;
                s->line_long = 0;
                if (r) {
                    return 1;
                }
            }
            return 0;
        }
    }
}

static int next_log(stream_t *s, stream_event_t *ev)
{
    for (;;) {
        if (s->have_rec && s->rec_i < s->rec.count) {
            sample_t smp;
            logfile_r_sample(&s->log, &s->rec, s->rec_i++, &smp);
            uint64_t lost = 0;
            if (s->have_expect && smp.index != s->expect) {
                if (smp.index > s->expect) {
                    lost = smp.index - s->expect;
                } else {
                    /* the index went backwards: a discontinuity of unknown length */
                    memset(ev, 0, sizeof *ev);
                    ev->type = STREAM_EV_GAP;
                    ev->gap_first = smp.index;
                    ev->gap_reason = LOGFILE_GAP_DAMAGED;
                    s->st.gaps++;
                    s->expect = smp.index + 1u;
                    s->pending.type = STREAM_EV_SAMPLE;
                    s->pending.sample = smp;
                    s->have_pending = 1;
                    s->st.samples++;
                    if ((smp.flags & SAMPLE_F_RATE_INVALID) != 0u) {
                        s->st.invalid++;
                    }
                    return 1;
                }
            }
            s->have_expect = 1;
            s->expect = smp.index + 1u;
            emit_sample(s, &smp, lost, LOGFILE_GAP_DAMAGED, ev);
            return 1;
        }
        s->have_rec = 0;
        int k = logfile_r_next(&s->log, &s->rec);
        s->st.log = s->log.st;
        if (k < 0) {
            util_errf(s->err, sizeof s->err, "%s: %s", s->name, s->log.err);
            return -1;
        }
        if (k == 0) {
            return 0;
        }
        if (s->rec.type == LOGFILE_REC_SAMPLES) {
            s->have_rec = 1;
            s->rec_i = 0;
            continue;
        }
        if (s->rec.type == LOGFILE_REC_GAP) {
            uint64_t count = 0;
            int reason = 0, flags = 0;
            const char *text = NULL;
            size_t tl = 0;
            if (logfile_r_gap(&s->rec, &count, &reason, &flags, &text, &tl) != 0) {
                continue;
            }
            memset(ev, 0, sizeof *ev);
            ev->type = STREAM_EV_GAP;
            ev->gap_first = s->rec.first_index;
            ev->gap_count = count;
            ev->gap_reason = reason;
            ev->gap_flags = flags;
            s->st.gaps++;
            s->st.lost += count;
            s->have_expect = 1;
            s->expect = s->rec.first_index + count;
            return 1;
        }
    }
}

int stream_next(stream_t *s, stream_event_t *ev)
{
    if (s->have_pending) {
        *ev = s->pending;
        s->have_pending = 0;
        return 1;
    }
    switch (s->info.format) {
    case STREAM_FMT_LOG: return next_log(s, ev);
    case STREAM_FMT_TEXT: return next_text(s, ev);
    default: return next_lmp(s, ev);
    }
}

/* Fills up to PEEK bytes for format detection. */
static int peek(stream_t *s)
{
    while (s->in_len < PEEK && !s->in_eof) {
        ssize_t k = read(s->fd, s->in + s->in_len, PEEK - s->in_len);
        if (k < 0 && errno == EINTR) {
            continue;
        }
        if (k < 0) {
            util_errf(s->err, sizeof s->err, "read %s: %s", s->name, strerror(errno));
            return -1;
        }
        if (k == 0) {
            s->in_eof = 1;
        }
        s->in_len += (size_t)k;
    }
    return 0;
}

static stream_format_t sniff(const uint8_t *p, size_t n)
{
    if (logfile_sniff(p, n)) {
        return STREAM_FMT_LOG;
    }
    if (n == 0 || p[0] == TG8A_LMP_PREAMBLE) {
        return STREAM_FMT_LMP;
    }
    for (size_t i = 0; i < n; i++) {
        uint8_t c = p[i];
        if (!(c == '\n' || c == '\r' || c == '\t' || (c >= 0x20 && c < 0x7F))) {
            return STREAM_FMT_LMP; /* binary: a capture that starts inside a frame */
        }
    }
    return STREAM_FMT_TEXT;
}

stream_t *stream_open_fd(int fd, int own, const char *name,
                                   const stream_opts_t *opts, char *err, size_t err_len)
{
    return stream_open_fd_pre(fd, own, name, opts, NULL, 0, err, err_len);
}

stream_t *stream_open_fd_pre(int fd, int own, const char *name,
                                       const stream_opts_t *opts, const uint8_t *pre,
                                       size_t n_pre, char *err, size_t err_len)
{
    if (n_pre > IN_CAP || (pre == NULL && n_pre > 0)) {
        if (own) {
            close(fd);
        }
        util_errf(err, err_len, "%s: too many bytes read ahead", name);
        return NULL;
    }
    stream_t *s = calloc(1, sizeof *s);
    uint8_t *in = malloc(IN_CAP);
    if (s == NULL || in == NULL) {
        free(s);
        free(in);
        if (own) {
            close(fd);
        }
        util_errf(err, err_len, "out of memory");
        return NULL;
    }
    s->in = in;
    if (n_pre > 0) {
        memcpy(in, pre, n_pre);
        s->in_len = n_pre;
    }
    s->fd = fd;
    s->own = own;
    util_errf(s->name, sizeof s->name, "%s", name);
    if (opts != NULL) {
        s->opts = *opts;
    }
    if (s->opts.rate_axis > TG8A_LMP_AXIS_Z || s->opts.temp_index > 3) {
        util_errf(err, err_len, "bad rate axis or temperature index");
        stream_close(s);
        return NULL;
    }
    s->sel.rate_axis = s->opts.rate_axis;
    s->sel.temp_index = (uint8_t)(s->opts.temp_index + 1u);
    s->info.rate_hz = s->opts.rate_hz > 0.0 ? s->opts.rate_hz : 0.0;
    s->info.rate_scale = 1.0;
    s->info.temp_scale = 1.0;
    s->info.rate_unit = "deg/s";
    s->info.temp_unit = "degC";
    s->info.lmp_type = -1;
    stream_format_t fmt = s->opts.format;
    if (fmt == STREAM_FMT_AUTO || fmt == STREAM_FMT_LOG) {
        if (peek(s) != 0) {
            util_errf(err, err_len, "%s", s->err);
            stream_close(s);
            return NULL;
        }
        if (fmt == STREAM_FMT_AUTO) {
            fmt = sniff(s->in, s->in_len);
        }
    }
    s->info.format = fmt;
    switch (fmt) {
    case STREAM_FMT_LOG:
        /* the reader owns nothing: the stream closes the descriptor */
        if (logfile_r_open(&s->log, fd, 0, s->in, s->in_len) != 0) {
            util_errf(err, err_len, "%s: %s", name, s->log.err);
            logfile_r_close(&s->log);
            stream_close(s);
            return NULL;
        }
        s->log_open = 1;
        s->in_len = s->in_pos = 0;
        s->info.value_kind = s->log.info.value_kind;
        s->info.rate_hz = s->log.info.rate_hz;
        s->info.rate_scale = s->log.info.rate_scale;
        s->info.temp_scale = s->log.info.temp_scale;
        s->info.rate_unit = s->log.info.rate_unit;
        s->info.temp_unit = s->log.info.temp_unit;
        s->info.lmp_type = s->log.info.lmp_type;
        s->info.log = &s->log.info;
        break;
    case STREAM_FMT_TEXT:
        s->info.value_kind = SAMPLE_VK_F64;
        break;
    default:
        tg8a_lmp_dec_init(&s->dec, NULL);
        if (fmt == STREAM_FMT_LMP_CAL) {
            set_lmp_info(s, TG8A_LMP_TYPE_CAL);
        } else if (s->opts.format == STREAM_FMT_LMP) {
            set_lmp_info(s, TG8A_LMP_TYPE_RAW);
        } else {
            /* auto: lock on the first frame of a known type, read ahead now so that the info
             * describes the data before the first call of next */
            set_lmp_info(s, TG8A_LMP_TYPE_RAW);
            s->want_type = 0;
            stream_event_t ev;
            int k = next_lmp(s, &ev);
            if (k < 0) {
                util_errf(err, err_len, "%s", s->err);
                stream_close(s);
                return NULL;
            }
            if (k > 0) {
                /* the first sample cannot be behind a gap: it is the first of its type */
                s->pending = ev;
                s->have_pending = 1;
            }
            /* no sample frame at all: read as raw; a report or chunk first leaves the lock to
             * the first sample frame */
            if (s->want_type == 0 && (k <= 0 || ev.type != STREAM_EV_FRAME)) {
                s->want_type = TG8A_LMP_TYPE_RAW;
            }
        }
        break;
    }
    return s;
}

stream_t *stream_open(const char *path, const stream_opts_t *opts, char *err,
                                size_t err_len)
{
    if (strcmp(path, "-") == 0) {
        return stream_open_fd(STDIN_FILENO, 0, "stdin", opts, err, err_len);
    }
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        util_errf(err, err_len, "cannot open %s: %s", path, strerror(errno));
        return NULL;
    }
    return stream_open_fd(fd, 1, path, opts, err, err_len);
}

const stream_info_t *stream_info(const stream_t *s)
{
    return &s->info;
}

void stream_stats(const stream_t *s, stream_stats_t *out)
{
    *out = s->st;
    if (s->info.format == STREAM_FMT_LMP || s->info.format == STREAM_FMT_LMP_CAL) {
        tg8a_lmp_dec_counters(&s->dec, &out->lmp);
    }
    if (s->log_open) {
        out->log = s->log.st;
    }
}

const char *stream_error(const stream_t *s)
{
    return s->err;
}

void stream_close(stream_t *s)
{
    if (s == NULL) {
        return;
    }
    if (s->log_open) {
        logfile_r_close(&s->log);
    }
    if (s->own && s->fd >= 0) {
        close(s->fd);
    }
    free(s->in);
    free(s);
}
