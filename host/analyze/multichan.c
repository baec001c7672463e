/* Every channel of a record in one pass: selection, split into scratch logs, per-channel load;
 * see multichan.h. */
#include "analyze/multichan.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/units.h"
#include "base/util.h"
#include "record/channels.h"
#include "record/logfile.h"
#include "record/sniff.h"
#include "record/spool.h"
#include "record/textcols.h"

int mc_sel_parse(const char *arg, mc_sel_t *sel, char *msg, size_t msglen)
{
    memset(sel, 0, sizeof *sel);
    if (strcmp(arg, "all") == 0) {
        sel->all = 1;
        return 0;
    }
    const char *p = arg;
    for (;;) {
        const char *e = strchr(p, ',');
        size_t len = e != NULL ? (size_t)(e - p) : strlen(p);
        if (len == 0 || len >= sizeof sel->tok[0]) {
            util_errf(msg, msglen,
                      "--channels: %s in '%s' (all, a list of gx gy gz ax ay az t0..t3, or text "
                      "column names or numbers)",
                      len == 0 ? "an empty name" : "a name too long", arg);
            return -1;
        }
        if (sel->n == MC_MAX) {
            util_errf(msg, msglen, "--channels: at most %d channels", MC_MAX);
            return -1;
        }
        memcpy(sel->tok[sel->n], p, len);
        sel->tok[sel->n][len] = '\0';
        for (size_t i = 0; i < sel->n; i++) {
            if (strcmp(sel->tok[i], sel->tok[sel->n]) == 0) {
                util_errf(msg, msglen, "--channels: '%s' is listed twice", sel->tok[i]);
                return -1;
            }
        }
        sel->n++;
        if (e == NULL) {
            return 0;
        }
        p = e + 1;
    }
}

static const char *input_name(const an_opts_t *o)
{
    return (o->path == NULL || strcmp(o->path, "-") == 0) ? "stdin" : o->path;
}

/* The channel numbers of a selection for a log or an LMP capture. */
static int resolve_names(const an_opts_t *o, const mc_sel_t *sel, int *chan, size_t *n,
                         char *msg, size_t msglen)
{
    *n = 0;
    if (sel->all) {
        for (int c = CHAN_GX; c <= CHAN_AZ; c++) {
            chan[(*n)++] = c;
        }
        return 0;
    }
    for (size_t i = 0; i < sel->n; i++) {
        if (chan_parse(sel->tok[i], &chan[i]) != 0) {
            util_errf(msg, msglen,
                      "--channels: '%s' is not a channel of %s (gx gy gz ax ay az t0 t1 t2 t3)",
                      sel->tok[i], input_name(o));
            return -1;
        }
    }
    *n = sel->n;
    return 0;
}

/* The format of a file by the one sniffer: SRC_TEXT, SRC_LOG or SRC_LMP; -1 with a message. */
static int sniff_path(const char *path, src_format_t *out, char *msg, size_t msglen)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) {
        util_errf(msg, msglen, "%s: %s", path, strerror(errno));
        return -1;
    }
    uint8_t b[SNIFF_LEN];
    size_t n = 0;
    ssize_t k = 0;
    while (n < sizeof b && (k = read(fd, b + n, sizeof b - n)) > 0) {
        n += (size_t)k;
    }
    close(fd);
    if (k < 0) {
        util_errf(msg, msglen, "%s: %s", path, strerror(errno));
        return -1;
    }
    sniff_kind_t s = sniff_format(b, n, 1);
    *out = s == SNIFF_LOG || s == SNIFF_LOG_TRUNCATED ? SRC_LOG : s == SNIFF_LMP ? SRC_LMP : SRC_TEXT;
    return 0;
}

static int make_dir(const an_opts_t *o, mc_split_t *sp, char *msg, size_t msglen)
{
    util_errf(sp->dir, sizeof sp->dir, "%s/tg8a-channels.XXXXXX", spool_tmpdir(o->tmpdir));
    if (mkdtemp(sp->dir) == NULL) {
        util_errf(msg, msglen, "cannot create a temporary directory in %s: %s",
                  spool_tmpdir(o->tmpdir), strerror(errno));
        sp->dir[0] = '\0';
        return -1;
    }
    return 0;
}

/* Opens the scratch log of channel i. */
static int open_scratch(mc_split_t *sp, size_t i, logfile_w_t *w, const logfile_info_t *info,
                        char *msg, size_t msglen)
{
    /* named by position: a text header's names may hold any character */
    util_errf(sp->path[i], sizeof sp->path[i], "%s/%zu.log", sp->dir, i);
    if (logfile_w_open_flags(w, sp->path[i], info, LOGFILE_W_SCRATCH, 0) != 0) {
        util_errf(msg, msglen, "%s", w->err);
        logfile_w_close(w, NULL, 0);
        sp->path[i][0] = '\0';
        return -1;
    }
    return 0;
}

/* The damage of a stream input, once for all its channels. */
static void split_warning(mc_split_t *sp, const char *name)
{
    const stream_stats_t *st = &sp->stream_stats;
    uint64_t damaged = st->bad_frames + st->log.corrupt_regions;
    if (st->gaps == 0 && damaged == 0 && st->log.torn_bytes == 0) {
        return;
    }
    util_errf(sp->warn, sizeof sp->warn,
              "%s: %llu gaps (%llu samples missing), %llu damaged frames or log regions, %llu "
              "bytes of torn tail: every channel's segments end at the gaps",
              name, (unsigned long long)st->gaps, (unsigned long long)st->lost,
              (unsigned long long)damaged, (unsigned long long)st->log.torn_bytes);
}

static int split_stream(const an_opts_t *o, const mc_sel_t *sel, mc_split_t *sp,
                        logfile_w_t *w, char *msg, size_t msglen)
{
    const char *name = input_name(o);
    int chan[MC_MAX];
    size_t n;
    if (resolve_names(o, sel, chan, &n, msg, msglen) != 0) {
        return -1;
    }
    stream_opts_t so;
    memset(&so, 0, sizeof so);
    so.format = o->src.format == SRC_LOG       ? STREAM_FMT_LOG
                : o->src.format == SRC_LMP     ? STREAM_FMT_LMP
                : o->src.format == SRC_LMP_CAL ? STREAM_FMT_LMP_CAL
                                               : STREAM_FMT_AUTO;
    so.rate_axis = o->src.axis;
    so.temp_index = o->src.temp_index;
    char err[768];
    stream_t *st = stream_open(o->path != NULL ? o->path : "-", &so, err, sizeof err);
    if (st == NULL) {
        util_errf(msg, msglen, "%s", err);
        return -1;
    }
    const stream_info_t *in = stream_info(st);
    const logfile_info_t *lg = in->log;
    if (in->format == STREAM_FMT_TEXT || (lg != NULL && lg->chan_mask == 0u)) {
        util_errf(msg, msglen,
                  "%s %s: --channels with names needs a log of format 2 or an LMP capture "
                  "(text takes column names or numbers)",
                  name, lg != NULL ? "holds one rate (a log of format version 1, or of text)"
                                   : "is text");
        stream_close(st);
        return -1;
    }
    const tg8a_lmp_layout_t *lay = tg8a_lmp_layout((uint8_t)(in->lmp_type >= 0 ? in->lmp_type : 0));
    sp->format = lg != NULL ? SRC_LOG : in->format == STREAM_FMT_LMP_CAL ? SRC_LMP_CAL : SRC_LMP;
    double rate_hz = in->rate_hz > 0.0 ? in->rate_hz : o->rate_hz;
    if (!(rate_hz > 0.0)) {
        util_errf(msg, msglen,
                  "--rate HZ is required (the sampling rate; tau0 = 1/rate): %s does not record "
                  "its rate (tg8a logs do)",
                  name);
        stream_close(st);
        return -1;
    }
    int rc = -1;
    for (size_t i = 0; i < n; i++) {
        const int c = chan[i];
        if (lg != NULL && !CHAN_HAS(lg->chan_mask, c)) {
            util_errf(msg, msglen, "%s does not hold channel %s", name, chan_name(c));
            goto out;
        }
        util_errf(sp->name[i], sizeof sp->name[i], "%s", chan_name(c));
        sp->kind[i] = chan_kind(c) == CHAN_RATE ? MC_RATE : chan_kind(c) == CHAN_ACCEL ? MC_ACCEL
                                                                                  : MC_OTHER;
        logfile_info_t info;
        logfile_info_defaults(&info);
        strcpy(info.source, lg != NULL ? lg->source : "lmp");
        strcpy(info.layout, lg != NULL ? lg->layout : (lay != NULL ? lay->name : "raw"));
        info.lmp_type = in->lmp_type;
        info.value_kind = in->value_kind;
        /* the scratch log's rate is this channel: its axis when it is a rate */
        info.rate_axis = chan_kind(c) == CHAN_RATE ? (char)('x' + (c - CHAN_GX)) : 0;
        info.rate_hz = rate_hz;
        const int ints = in->value_kind == SAMPLE_VK_I32;
        double scale = 1.0;
        if (ints) {
            scale = lg != NULL ? (chan_kind(c) == CHAN_RATE    ? lg->rate_scale
                                  : chan_kind(c) == CHAN_ACCEL ? lg->accel_scale
                                                               : lg->temp_scale)
                               : (lay != NULL ? chan_scale(lay, c) : 1.0);
        }
        info.rate_scale = scale;
        info.temp_scale = ints ? in->temp_scale : 1.0;
        const char *unit = chan_kind(c) == CHAN_RATE
                               ? (in->rate_unit != NULL ? in->rate_unit : "deg/s")
                           : chan_kind(c) == CHAN_ACCEL
                               ? (lg != NULL && lg->accel_unit[0] != '\0' ? lg->accel_unit : "g")
                               : "degC";
        util_errf(info.rate_unit, sizeof info.rate_unit, "%s", unit);
        if (open_scratch(sp, i, &w[i], &info, msg, msglen) != 0) {
            goto out;
        }
        sp->n = i + 1;
    }
    stream_event_t ev;
    int k;
    while ((k = stream_next(st, &ev)) > 0) {
        for (size_t i = 0; i < n; i++) {
            int r = 0;
            if (ev.type == STREAM_EV_SAMPLE) {
                sample_t one;
                chan_pick(&ev.sample, chan[i], CHAN_T0 + o->src.temp_index, &one);
                r = logfile_w_sample(&w[i], &one, 0);
            } else if (ev.type == STREAM_EV_GAP) {
                r = logfile_w_gap(&w[i], ev.gap_first, ev.gap_count, ev.gap_reason, ev.gap_flags,
                                  NULL, 0);
            }
            if (r != 0) {
                util_errf(msg, msglen, "%s", w[i].err);
                goto out;
            }
        }
    }
    if (k < 0) {
        util_errf(msg, msglen, "%s", stream_error(st));
        goto out;
    }
    stream_stats(st, &sp->stream_stats);
    sp->have_stream_stats = 1;
    split_warning(sp, name);
    rc = 0;
out:
    stream_close(st);
    return rc;
}

static void replace_all(char *s, size_t cap, const char *from, const char *to);

/* Text: one source per column, in lockstep (every source sees the same lines). */
static int split_text(const an_opts_t *o, const mc_sel_t *sel, mc_split_t *sp, logfile_w_t *w,
                      char *msg, size_t msglen)
{
    const char *name = input_name(o);
    if (sel->all) {
        util_errf(msg, msglen,
                  "%s is text: --channels takes the header's column names or 0-based column "
                  "numbers (e.g. gx,gy,gz or 0,1,2); 'all' applies to logs and LMP captures",
                  name);
        return -1;
    }
    if (o->path == NULL || strcmp(o->path, "-") == 0) {
        util_errf(msg, msglen, "--channels with text columns reads the file once per column "
                               "side by side: give a file, not stdin");
        return -1;
    }
    if (o->src.want_time) {
        /* the columns go to scratch logs, which hold sample indices, not times: the time
         * column's rate, gaps and jitter (section 13.2) would be lost without a word */
        util_errf(msg, msglen,
                  "--channels with text columns does not read a time column (--time-column): "
                  "analyse one column at a time with --column, or give --rate without "
                  "--time-column");
        return -1;
    }
    if (!(o->rate_hz > 0.0)) {
        util_errf(msg, msglen,
                  "--rate HZ is required (the sampling rate; tau0 = 1/rate): %s does not record "
                  "its rate (tg8a logs do)",
                  name);
        return -1;
    }
    src_t *src[MC_MAX] = {0};
    src_event_t ev[MC_MAX] = {SRC_END};
    int rc = -1;
    sp->format = SRC_TEXT;
    double dpu;
    const int angular = units_parse(o->unit != NULL ? o->unit : "deg/s", &dpu) == 0;
    for (size_t i = 0; i < sel->n; i++) {
        /* a name or a number, resolved by the text source as --column's are (one copy) */
        src_opts_t so = o->src;
        so.format = SRC_TEXT;
        if (tcol_parse_column(sel->tok[i], &so.column, &so.column_name) != 0) {
            util_errf(msg, msglen, "--channels: column '%s' is out of range", sel->tok[i]);
            goto out;
        }
        if (so.column_name != NULL) {
            so.column = 0;
        }
        src[i] = src_open(o->path, &so, msg, msglen);
        if (src[i] == NULL) {
            replace_all(msg, msglen, "--column", "--channels");
            goto out;
        }
        const src_info_t *si = src_info(src[i]);
        for (size_t j = 0; j < i; j++) {
            if (src_info(src[j])->column == si->column) {
                util_errf(msg, msglen, "--channels: '%s' and '%s' are the same column %ld",
                          sel->tok[j], sel->tok[i], si->column);
                goto out;
            }
        }
        const char *hn = tcol_name(si->names, si->column);
        if (hn != NULL && hn[0] != '\0') {
            util_errf(sp->name[i], sizeof sp->name[i], "%s", hn); /* the header's name */
        } else {
            util_errf(sp->name[i], sizeof sp->name[i], "col%ld", si->column);
        }
        sp->kind[i] = angular ? MC_RATE : MC_OTHER;
        logfile_info_t info;
        logfile_info_defaults(&info);
        strcpy(info.source, "text");
        strcpy(info.layout, "text");
        info.value_kind = SAMPLE_VK_F64;
        info.rate_hz = o->rate_hz;
        util_errf(info.rate_unit, sizeof info.rate_unit, "%s", o->unit != NULL ? o->unit : "deg/s");
        if (open_scratch(sp, i, &w[i], &info, msg, msglen) != 0) {
            goto out;
        }
        sp->n = i + 1;
    }
    /* sample indices run on over a gap: the gap record alone ends the segment (a jump of the
     * index would count it twice) */
    for (uint64_t line = 0;; line += ev[0] != SRC_GAP ? 1u : 0u) {
        src_sample_t smp[MC_MAX];
        for (size_t i = 0; i < sel->n; i++) {
            ev[i] = src_next(src[i], &smp[i]);
            if (ev[i] == SRC_ERROR) {
                util_errf(msg, msglen, "%s", src_error(src[i]));
                goto out;
            }
        }
        for (size_t i = 1; i < sel->n; i++) {
            if ((ev[i] == SRC_END) != (ev[0] == SRC_END) || (ev[i] == SRC_GAP) != (ev[0] == SRC_GAP) ||
                src_position(src[i]) != src_position(src[0])) {
                util_errf(msg, msglen, "%s:%llu: the columns %s and %s do not come line by line",
                          name, (unsigned long long)src_position(src[0]), sp->name[0],
                          sp->name[i]);
                goto out;
            }
        }
        if (ev[0] == SRC_END) {
            break;
        }
        for (size_t i = 0; i < sel->n; i++) {
            int r;
            if (ev[i] == SRC_GAP) {
                r = logfile_w_gap(&w[i], line, smp[i].missing, LOGFILE_GAP_COUNTER, 0, NULL, 0);
            } else {
                sample_t one;
                memset(&one, 0, sizeof one);
                one.index = line;
                one.rate = ev[i] == SRC_SAMPLE ? smp[i].value : 0.0;
                one.flags = (uint8_t)(ev[i] == SRC_SAMPLE ? 0u : SAMPLE_F_RATE_INVALID);
                if ((smp[i].flags & SRC_F_TEMP) != 0u) {
                    one.temp = smp[i].temp;
                } else {
                    one.flags |= SAMPLE_F_NO_TEMP;
                }
                r = logfile_w_sample(&w[i], &one, 0);
            }
            if (r != 0) {
                util_errf(msg, msglen, "%s", w[i].err);
                goto out;
            }
        }
    }
    rc = 0;
out:
    for (size_t i = 0; i < sel->n; i++) {
        src_close(src[i]);
    }
    return rc;
}

int mc_split(const an_opts_t *o, const mc_sel_t *sel, mc_split_t *sp, char *msg, size_t msglen)
{
    memset(sp, 0, sizeof *sp);
    const src_format_t f = o->src.format;
    if (f >= SRC_I16LE && f <= SRC_F64LE) {
        util_errf(msg, msglen,
                  "--channels %s: raw binary input is read one channel at a time (--interleave N "
                  "--channel I)",
                  sel->all ? "all" : sel->tok[0]);
        return -1;
    }
    src_format_t kind = f;
    if (f == SRC_AUTO && o->path != NULL && strcmp(o->path, "-") != 0) {
        if (sniff_path(o->path, &kind, msg, msglen) != 0) {
            return -1;
        }
    }
    if (make_dir(o, sp, msg, msglen) != 0) {
        return -1;
    }
    logfile_w_t *w = calloc(MC_MAX, sizeof *w);
    if (w == NULL) {
        util_errf(msg, msglen, "out of memory");
        mc_split_free(sp);
        return -1;
    }
    int rc = kind == SRC_TEXT ? split_text(o, sel, sp, w, msg, msglen)
                              : split_stream(o, sel, sp, w, msg, msglen);
    for (size_t i = 0; i < sp->n; i++) {
        if (logfile_w_close(&w[i], NULL, 0) != 0 && rc == 0) {
            util_errf(msg, msglen, "%s", w[i].err);
            rc = -1;
        }
    }
    free(w);
    if (rc != 0) {
        mc_split_free(sp);
    }
    return rc;
}

/* Replaces every occurrence of from in s (capacity cap) by to. */
static void replace_all(char *s, size_t cap, const char *from, const char *to)
{
    size_t fl = strlen(from), tl = strlen(to);
    if (fl == 0) {
        return;
    }
    char *p = s;
    while ((p = strstr(p, from)) != NULL) {
        size_t rest = strlen(p + fl);
        if ((size_t)(p - s) + tl + rest + 1u > cap) {
            return;
        }
        memmove(p + tl, p + fl, rest + 1u);
        memcpy(p, to, tl);
        p += tl;
    }
}

/* Drops the warning lines about the scratch log itself (its gaps are the input's, which
 * mc_split's warning names once). */
static void drop_scratch_warnings(char *warn, const char *dir)
{
    char out[sizeof ((an_data_t *)0)->warn] = "";
    size_t n = 0;
    char *save = NULL;
    for (char *l = strtok_r(warn, "\n", &save); l != NULL; l = strtok_r(NULL, "\n", &save)) {
        if (strstr(l, dir) == NULL) {
            n += (size_t)snprintf(out + n, n < sizeof out ? sizeof out - n : 0, "%s\n", l);
        }
    }
    util_errf(warn, sizeof out, "%s", out);
}

int mc_load(const an_opts_t *o, mc_split_t *sp, size_t i, an_data_t *d, char *msg,
            size_t msglen)
{
    an_opts_t oc = *o;
    oc.path = sp->path[i];
    memset(&oc.src, 0, sizeof oc.src);
    oc.src.format = SRC_LOG;
    oc.src.temp_column = -1;
    oc.src.channels = 1;
    oc.src.temp_channel = -1;
    if (sp->kind[i] != MC_RATE) {
        oc.unit = NULL; /* --unit is the rates' unit; an acceleration keeps the input's */
    }
    int rc = an_load(&oc, d, msg, msglen);
    char label[700];
    util_errf(label, sizeof label, "%s (channel %s)", input_name(o), sp->name[i]);
    replace_all(msg, msglen, sp->path[i], label);
    unlink(sp->path[i]);
    sp->path[i][0] = '\0';
    if (rc != 0) {
        return -1;
    }
    drop_scratch_warnings(d->warn, sp->dir);
    d->have_stream_stats = sp->have_stream_stats;
    d->stream_stats = sp->stream_stats;
    d->format = sp->format;
    return 0;
}

void mc_split_free(mc_split_t *sp)
{
    for (size_t i = 0; i < sp->n; i++) {
        if (sp->path[i][0] != '\0') {
            unlink(sp->path[i]);
            sp->path[i][0] = '\0';
        }
    }
    if (sp->dir[0] != '\0') {
        rmdir(sp->dir);
        sp->dir[0] = '\0';
    }
}
