/* Pull reader of samples from logs, LMP captures and text; see stream.h. */
#include "record/stream.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/util.h"
#include "record/sniff.h"

#define IN_CAP 65536
#define PEEK SNIFF_LEN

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
    /* LMP and text: the one push decoder */
    pdec_t pd;
    int drain;          /* the decoder gave an event: call it again, it may hold more */
    int locked;         /* the info describes the frame type read */
    uint8_t frame_data[TG8A_LMP_MAX_DATA]; /* payload of the last frame event */
    /* log */
    logfile_r_t log;
    int log_open;
    logfile_rec_t rec;
    uint32_t rec_i;
    int have_rec;
    uint64_t expect;
    int have_expect;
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

/* LMP frames and text lines through the push decoder. */
static int next_bytes(stream_t *s, stream_event_t *ev)
{
    for (;;) {
        pdec_ev_t pe;
        int k;
        if (s->in_pos < s->in_len || s->drain) {
            size_t used = 0;
            k = pdec_next(&s->pd, s->in + s->in_pos, s->in_len - s->in_pos, &used, &pe);
            s->in_pos += used;
            s->drain = k > 0;
            if (k == 0) {
                continue;
            }
        } else if (!s->in_eof) {
            if (in_more(s) < 0) {
                return -1;
            }
            continue;
        } else {
            k = pdec_finish(&s->pd, 1, &pe);
            if (k == 0) {
                return 0;
            }
        }
        if (pe.type == PDEC_EV_FRAME) {
            memcpy(s->frame_data, pe.frame.data, pe.frame.length);
            memset(ev, 0, sizeof *ev);
            ev->type = STREAM_EV_FRAME;
            ev->frame = pe.frame;
            ev->frame.data = s->frame_data;
            return 1;
        }
        if (pe.from_frame && !s->locked) {
            set_lmp_info(s, pdec_type(&s->pd));
            s->locked = 1;
        }
        emit_sample(s, &pe.sample, pe.lost, LOGFILE_GAP_COUNTER, ev);
        return 1;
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
    default: return next_bytes(s, ev);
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
    s->info.rate_hz = s->opts.rate_hz > 0.0 ? s->opts.rate_hz : 0.0;
    s->info.rate_scale = 1.0;
    s->info.temp_scale = 1.0;
    s->info.rate_unit = "deg/s";
    s->info.temp_unit = "degC";
    s->info.lmp_type = -1;
    stream_format_t fmt = s->opts.format;
    /* every format: an empty input is an error, not an empty record; the log magic cut short
     * is a truncated log, not a capture of garbage (DESIGN.md section 11.2) */
    if (peek(s) != 0) {
        util_errf(err, err_len, "%s", s->err);
        stream_close(s);
        return NULL;
    }
    sniff_kind_t kind = sniff_format(s->in, s->in_len, s->in_eof);
    if (kind == SNIFF_EMPTY ||
        (kind == SNIFF_LOG_TRUNCATED && (fmt == STREAM_FMT_AUTO || fmt == STREAM_FMT_LOG))) {
        sniff_message(kind, name, s->in_len, err, err_len);
        stream_close(s);
        return NULL;
    }
    if (fmt == STREAM_FMT_AUTO) {
        fmt = kind == SNIFF_LOG ? STREAM_FMT_LOG : kind == SNIFF_TEXT ? STREAM_FMT_TEXT
                                                                      : STREAM_FMT_LMP;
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
    default: {
        pdec_cfg_t pc;
        memset(&pc, 0, sizeof pc);
        pc.rate_axis = s->opts.rate_axis;
        pc.temp_index = s->opts.temp_index;
        pc.frames = s->opts.frames;
        if (fmt == STREAM_FMT_TEXT) {
            pc.mode = PDEC_TEXT;
            s->info.value_kind = SAMPLE_VK_F64;
        } else if (fmt == STREAM_FMT_LMP_CAL) {
            pc.mode = PDEC_LMP_CAL;
            set_lmp_info(s, TG8A_LMP_TYPE_CAL);
            s->locked = 1;
        } else if (s->opts.format == STREAM_FMT_LMP) {
            pc.mode = PDEC_LMP;
            set_lmp_info(s, TG8A_LMP_TYPE_RAW);
            s->locked = 1;
        } else {
            pc.mode = PDEC_LMP_AUTO;
            set_lmp_info(s, TG8A_LMP_TYPE_RAW); /* until a sample frame says otherwise */
        }
        pdec_init(&s->pd, &pc);
        if (pc.mode == PDEC_LMP_AUTO) {
            /* read ahead to the first event now, so that the info describes the data before
             * the first call of next (a report or chunk first leaves the lock to the first
             * sample frame) */
            stream_event_t ev;
            int k = next_bytes(s, &ev);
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
        }
        break;
    }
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
    if (s->info.format != STREAM_FMT_LOG) {
        pdec_counters_t k;
        pdec_counters(&s->pd, &k);
        out->lmp = k.lmp;
        out->bad_frames = k.bad_frames;
        out->other_frames = k.other_frames;
        out->bad_lines = k.bad_lines;
        out->first_bad_line = k.first_bad_line;
        out->nul_lines = k.nul_lines;
        out->first_nul_line = k.first_nul_line;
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
