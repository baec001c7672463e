/* The two-pass analysis pipeline and the grids of m; see analysis.h. */
#include "analyze/analysis.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analyze/feed.h"
#include "base/progress.h"
#include "record/spool.h"
#include "tg8a_quant.h"

/* Pass 1's view of a segment: how many valid values, and what ended the previous one. */
typedef struct {
    uint64_t n_values;
    uint64_t invalid_before;
    uint64_t gaps_before;
} p1seg_t;

typedef struct {
    p1seg_t *seg;
    size_t n, cap;
    uint64_t invalid_after, gaps_after; /* after the last segment */
} p1segs_t;

static int p1_push(p1segs_t *s, uint64_t inv, uint64_t gaps)
{
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 64;
        p1seg_t *p = realloc(s->seg, cap * sizeof *p);
        if (p == NULL) {
            return -1;
        }
        s->seg = p;
        s->cap = cap;
    }
    s->seg[s->n].n_values = 0;
    s->seg[s->n].invalid_before = inv;
    s->seg[s->n].gaps_before = gaps;
    s->n++;
    return 0;
}

/* log2 of the smallest power of two r with maxv / r <= 2^30. */
static int pow2_exponent(double maxv)
{
    int e;
    double f = frexp(maxv, &e); /* maxv = f 2^e, f in [0.5, 1) */
    return f == 0.5 ? e - 31 : e - 30;
}

/* 2^e when it is a normal double, else 0 (the caller takes ldexp then). */
static double pow2_factor(int e)
{
    return e >= DBL_MIN_EXP - 1 && e <= DBL_MAX_EXP - 1 ? ldexp(1.0, e) : 0.0;
}

static void add_warning(an_data_t *d, const char *w)
{
    size_t len = strlen(d->warn);
    if (w[0] != '\0' && len + 1 < sizeof d->warn) {
        snprintf(d->warn + len, sizeof d->warn - len, "%s\n", w);
    }
}

/* Round half away from zero into int64; -1 when |t| >= 2^62 (or NaN). */
static int round_i64(double t, int64_t *out)
{
    if (!(fabs(t) < 4611686018427387904.0)) {
        return -1;
    }
    *out = (int64_t)round(t);
    return 0;
}

/* A "nice" temperature bin width (1, 2 or 5 times a power of ten) of at least w. */
static double nice_width(double w)
{
    if (!(w > 0.0) || !isfinite(w)) {
        return 1.0;
    }
    double p = pow(10.0, floor(log10(w)));
    static const double steps[4] = {1.0, 2.0, 5.0, 10.0};
    for (int i = 0; i < 4; i++) {
        if (steps[i] * p >= w) {
            return steps[i] * p;
        }
    }
    return 10.0 * p;
}

/* "too few samples": no segment has two rate samples in a row. */
static void too_few(const an_opts_t *o, const an_data_t *d, uint64_t n_rate, char *msg,
                    size_t msglen)
{
    const int angle = o->quantity == AN_ANGLE;
    const char *why = n_rate >= 2 ? " (invalid samples split them into segments of one)" : "";
    if (n_rate == 0 && o->src.format == SRC_AUTO &&
        (d->format == SRC_LMP || d->format == SRC_LMP_CAL)) {
        /* binary bytes made it an LMP capture: raw samples need their format named */
        why = " (the input was read as an LMP frame capture because its first bytes are "
              "binary; raw binary samples need --format i16le, i32le, f32le or f64le)";
    }
    if (angle) {
        snprintf(msg, msglen,
                 "too few samples: %llu valid angle value%s give%s %llu rate sample%s; at "
                 "least 2 in a row are needed%s",
                 (unsigned long long)d->n_values, d->n_values == 1 ? "" : "s",
                 d->n_values == 1 ? "s" : "", (unsigned long long)n_rate,
                 n_rate == 1 ? "" : "s", why);
    } else {
        snprintf(msg, msglen,
                 "too few samples: %llu valid rate sample%s; at least 2 in a row are "
                 "needed%s",
                 (unsigned long long)n_rate, n_rate == 1 ? "" : "s", why);
    }
}

/* What the temperatures of a record need for their count model and bins. */
typedef struct {
    int have;     /* a temperature was seen */
    int integral; /* all were integers within int32 */
    double ref, maxdev, min, max; /* the first, the largest |t - first|, the range */
} tsum_t;

static void tsum_add(tsum_t *ts, double t)
{
    if (!ts->have) {
        ts->ref = ts->min = ts->max = t;
        ts->have = 1;
    }
    ts->maxdev = fmax(ts->maxdev, fabs(t - ts->ref));
    ts->min = fmin(ts->min, t);
    ts->max = fmax(ts->max, t);
    if (t != floor(t) || t < -2147483648.0 || t > 2147483647.0) {
        ts->integral = 0;
    }
}

/* The temperature count model and the running statistics' configuration (after the rate's
 * count model): integer temperatures as they are, otherwise a power of two that keeps every
 * |t - t_first| within 2^24 counts (rounding below 3e-8 of the span; the products with the
 * rate differences stay far from the 96-bit limit). Returns 0, or -1 with a message. */
static int rs_setup(an_data_t *d, int temps, const tsum_t *ts, int *texact, int *tk, char *msg,
                    size_t msglen)
{
    *texact = ts->integral;
    *tk = 0;
    if (temps && ts->have && !*texact) {
        *tk = ts->maxdev > 0.0 ? pow2_exponent(ts->maxdev) + 6 : 0; /* 2^30 -> 2^24 */
    }
    d->temp_res_mode = *texact ? AN_RES_EXACT : AN_RES_AUTO;
    d->temp_resolution = ldexp(1.0, *tk) * d->temp_scale;
    tg8a_rs_cfg_t rcfg;
    memset(&rcfg, 0, sizeof rcfg);
    rcfg.scale = d->rate_scale;
    rcfg.offset = d->offset;
    rcfg.temp_scale = d->temp_resolution;
    rcfg.temp_offset = *texact ? 0.0 : ts->ref * d->temp_scale;
    if (temps && ts->have) {
        /* bins over the temperatures seen: a nice width of at least span / (bins - 1), so the
         * whole range fits after the lower edge is rounded down to a multiple of it */
        double lo = fmin(ts->min, ts->max) * d->temp_scale;
        double hi = fmax(ts->min, ts->max) * d->temp_scale;
        double w = nice_width((hi - lo) / (TG8A_RS_TEMP_BINS > 1 ? TG8A_RS_TEMP_BINS - 1 : 1));
        if (!(hi - lo > 0.0)) {
            w = 1.0;
        }
        rcfg.bin_width = w;
        rcfg.bin_lo = floor(lo / w) * w;
    }
    if (tg8a_rs_init(&d->rs, &rcfg) != TG8A_OK) {
        snprintf(msg, msglen, "the library rejected the running-statistics scales (%g, %g)",
                 d->rate_scale, d->temp_resolution);
        return -1;
    }
    return 0;
}

/* The engine and the library's cascade at the count model's scale. Returns 0 or -1 (msg). */
static int open_counts(const an_opts_t *o, an_data_t *d, double tau0, const char *tmpdir,
                       char *msg, size_t msglen)
{
    if (eng_open(&d->eng, tmpdir, d->rate_scale, tau0, msg, msglen) != 0) {
        return -1;
    }
    d->eng.progress = o->progress;
    d->have_eng = 1;
    tg8a_oct_cfg_t cfg = {d->rate_scale, tau0, 0, 0};
    if (tg8a_oct_init(&d->oct, &cfg) != TG8A_OK) {
        snprintf(msg, msglen, "the library rejected scale %g / tau0 %g", d->rate_scale, tau0);
        return -1;
    }
    return 0;
}

/* The rate, scale and unit from the options and what the input records (see analysis.h). */
static int take_input_info(const an_opts_t *o, const src_info_t *si, an_data_t *d, char *msg,
                           size_t msglen)
{
    const char *name = (o->path == NULL || strcmp(o->path, "-") == 0) ? "stdin" : o->path;
    d->format = si->format;
    d->axis = si->axis;
    d->rate_hz = o->rate_hz;
    d->tau0 = o->tau0;
    if (si->rate_hz > 0.0) {
        if (o->rate_hz > 0.0) {
            /* the logger writes the rate it was told (frames do not carry one), so a different
             * --rate corrects a log made with the wrong one: it wins, with a warning */
            if (fabs(o->rate_hz - si->rate_hz) > 1e-12 * si->rate_hz) {
                char w[256];
                snprintf(w, sizeof w,
                         "--rate %.10g Hz overrides the rate %.10g Hz recorded in the log", o->rate_hz,
                         si->rate_hz);
                add_warning(d, w);
            }
        } else {
            d->rate_hz = si->rate_hz;
            d->tau0 = 1.0 / si->rate_hz;
            d->rate_from_input = 1;
        }
    }
    /* a text record's time column gives the rate after pass 1 (window.h) */
    const int rate_from_time = (o->src.format == SRC_TEXT || o->src.format == SRC_AUTO) &&
                               o->src.want_time && o->win.time_unit != WIN_TU_SAMPLES;
    if ((!(d->rate_hz > 0.0) || !(d->tau0 > 0.0)) && !rate_from_time) {
        snprintf(msg, msglen,
                 "--rate HZ is required (the sampling rate; tau0 = 1/rate): %s does not record "
                 "its rate (tg8a logs do)",
                 name);
        return -1;
    }
    d->scale = o->scale > 0.0 ? o->scale : (si->scale > 0.0 ? si->scale : 1.0);
    d->scale_from_input = !(o->scale > 0.0) && si->scale > 0.0;
    d->temp_scale = o->temp_scale > 0.0 ? o->temp_scale : (si->temp_scale > 0.0 ? si->temp_scale : 1.0);
    const char *unit = o->unit != NULL ? o->unit : (si->unit != NULL ? si->unit : "deg/s");
    snprintf(d->unit, sizeof d->unit, "%s", unit);
    d->have_temp = si->temps || (o->src.format == SRC_TEXT || o->src.format == SRC_AUTO
                                     ? o->src.temp_column >= 0
                                     : o->src.temp_channel >= 0);
    return 0;
}

/* ---- the time axis and --detrend (window.h) ------------------------------------------------ */

/* After pass 1: the window's checks, the rate from a time column's median interval, and the
 * segments split where an interval exceeds 1.5 tau0 (each such gap reported). The spooled time
 * stamps follow the events of pass 1 one for one: per segment its invalid samples, then its
 * values. Returns 0 or -1 (msg). */
static int an_time_pass(an_data_t *d, p1segs_t *segs, double *tau0, char *msg, size_t msglen)
{
    win_t *w = &d->win;
    char warn[512];
    double t0 = *tau0;
    if (win_finish(w, *tau0, &t0, warn, sizeof warn, msg, msglen) != 0) {
        return -1;
    }
    add_warning(d, warn);
    if (!(*tau0 > 0.0)) {
        *tau0 = d->tau0 = t0;
        d->rate_hz = 1.0 / t0;
    }
    if (!w->have_time) {
        return 0;
    }
    p1segs_t out;
    memset(&out, 0, sizeof out);
    spool_reader_t rd;
    if (win_times_open(w, &rd, msg, msglen) != 0) {
        return -1;
    }
    int rc = -1, have_prev = 0;
    double prev = 0.0;
    uint64_t pend_gap = 0, pend_inv = 0;
    for (size_t i = 0; i <= segs->n; i++) {
        const int last = i == segs->n;
        uint64_t inv = last ? segs->invalid_after : segs->seg[i].invalid_before;
        uint64_t nv = last ? 0 : segs->seg[i].n_values;
        pend_gap += last ? segs->gaps_after : segs->seg[i].gaps_before;
        for (uint64_t j = 0; j < inv + nv; j++) {
            double t;
            if (spool_reader_get(&rd, &t, sizeof t, msg, msglen) != 1) {
                if (msg[0] == '\0') {
                    snprintf(msg, msglen, "the time spool ended early");
                }
                goto done;
            }
            int gap = have_prev && win_interval(w, prev, t, *tau0);
            prev = t;
            have_prev = 1;
            pend_gap += (uint64_t)gap;
            if (j < inv) {
                pend_inv++;
                continue;
            }
            if (j == inv || gap) {
                if (p1_push(&out, pend_inv, pend_gap) != 0) {
                    snprintf(msg, msglen, "out of memory (segment list)");
                    goto done;
                }
                pend_inv = pend_gap = 0;
            }
            out.seg[out.n - 1].n_values++;
        }
    }
    out.invalid_after = pend_inv;
    out.gaps_after = pend_gap;
    if (!w->rate_from_time && 2 * w->n_gaps > w->n_intervals) {
        /* a --rate far above the stamps' would cut the record into single samples */
        snprintf(msg, msglen,
                 "--rate %.10g Hz makes %llu of the %llu intervals of the time stamps gaps (over "
                 "1.5 tau0); their median interval is %.10g s (%.10g Hz)",
                 1.0 / *tau0, (unsigned long long)w->n_gaps, (unsigned long long)w->n_intervals,
                 w->median_s, 1.0 / w->median_s);
        goto done;
    }
    win_jitter_finish(w, *tau0);
    d->n_gaps += w->n_gaps;
    d->n_missing += w->missing;
    free(segs->seg);
    *segs = out;
    out.seg = NULL;
    rc = 0;
done:
    spool_reader_close(&rd);
    free(out.seg);
    return rc;
}

/* --detrend: the line from pass 1's sums, then one read of the value spool for the range of
 * the detrended values, which the count model needs instead of the raw values'. */
static int an_detrend_scan(an_data_t *d, const spool_t *vals, size_t rec_size, size_t rec_n,
                           double *ref, double *maxdev, int *all_int, char *msg, size_t msglen)
{
    win_detrend_finish(&d->win);
    spool_reader_t rd;
    if (spool_reader_open(&rd, vals, msg, msglen) != 0) {
        return -1;
    }
    double rec[3];
    int have = 0, r;
    *maxdev = 0.0;
    *all_int = 1;
    while ((r = spool_reader_get(&rd, rec, rec_size, msg, msglen)) == 1) {
        double v = win_detrended(&d->win, rec[0], rec[rec_n - 1]);
        if (!have) {
            *ref = v;
            have = 1;
        }
        *maxdev = fmax(*maxdev, fabs(v - *ref));
        if (v != floor(v) || v < -2147483648.0 || v > 2147483647.0) {
            *all_int = 0;
        }
    }
    spool_reader_close(&rd);
    return r < 0 ? -1 : 0;
}

/* The next event of the source through the window: 1 when the window keeps it (ev, smp and
 * t_rel set), 2 for one before the window, 0 at the end of the input or of the window, -1 on
 * an error. */
static int next_kept(an_data_t *d, src_t *src, const char *in_name, src_event_t *ev,
                     src_sample_t *smp, double *t_rel, char *msg, size_t msglen)
{
    *ev = src_next(src, smp);
    if (*ev == SRC_END) {
        return 0;
    }
    if (*ev == SRC_ERROR) {
        snprintf(msg, msglen, "%s", src_error(src));
        return -1;
    }
    *t_rel = 0.0;
    int wk = win_event(&d->win, *ev, smp, in_name, src_position(src), t_rel, msg, msglen);
    return wk < 0 ? -1 : wk == WIN_STOP ? 0 : wk == WIN_DROP ? 2 : 1;
}

/* ---- pass 1 of two ---------------------------------------------------------------------------- */

/* Records written to the value spool at once. */
#define P1_RECS 2048u

/* Pass 1's state: the segment being read and what the count model learns from the values. */
typedef struct {
    size_t rec_n;     /* doubles per record: the value, its temperature, its time */
    int temps, detrend;
    int seg_open;
    uint64_t pend_inv, pend_gap; /* breaks since the last valid value */
    int all_int;      /* rate: integers within int32 */
    int angle_int;    /* angle: integers below 2^53 whose steps fit int32 */
    int have_ref;
    double ref, maxdev, maxstep, prev;
    tsum_t ts;
    double rb[3 * P1_RECS]; /* records not yet spooled */
    size_t rn;
    double vb[FEED_BLOCK], tb[FEED_BLOCK]; /* p1_frames' block of values and temperatures */
} p1_t;

static int p1_flush(p1_t *p, spool_t *vals, char *msg, size_t msglen)
{
    size_t n = p->rn;
    p->rn = 0;
    return n == 0 ? 0 : spool_write(vals, p->rb, n * p->rec_n * sizeof(double), msg, msglen);
}

/* One valid value kept by the window (temperature t when has_t, time t_rel). 0 or -1 (msg). */
static int p1_value(const an_opts_t *o, an_data_t *d, p1_t *p, p1segs_t *segs, spool_t *vals,
                    double v, int has_t, double t, double t_rel, char *msg, size_t msglen)
{
    int first_in_seg = !p->seg_open;
    if (!p->seg_open) {
        if (p1_push(segs, p->pend_inv, p->pend_gap) != 0) {
            snprintf(msg, msglen, "out of memory (segment list)");
            return -1;
        }
        p->pend_inv = p->pend_gap = 0;
        p->seg_open = 1;
    }
    if (p->rn == P1_RECS && p1_flush(p, vals, msg, msglen) != 0) {
        return -1;
    }
    double *rec = p->rb + p->rn * p->rec_n;
    p->rn++;
    rec[0] = v;
    if (p->temps) {
        rec[1] = (double)NAN;
        if (has_t) {
            rec[1] = t;
            d->n_temp++;
            tsum_add(&p->ts, t);
        }
    }
    if (p->detrend) {
        rec[p->rec_n - 1] = t_rel;
    }
    segs->seg[segs->n - 1].n_values++;
    d->n_values++;
    if ((d->n_values & 0xffffu) == 0) {
        progress_report(&o->progress, "pass 1, reading samples", d->n_values, 0);
    }
    if (!p->have_ref) {
        p->ref = v;
        p->have_ref = 1;
    }
    double dv = fabs(v - p->ref);
    if (dv > p->maxdev) {
        p->maxdev = dv;
    }
    int integral = v == floor(v);
    if (!integral || v < -2147483648.0 || v > 2147483647.0) {
        p->all_int = 0;
    }
    if (!integral || fabs(v) >= 9007199254740992.0) {
        p->angle_int = 0;
    }
    if (!first_in_seg) {
        double st = fabs(v - p->prev);
        if (st > p->maxstep) {
            p->maxstep = st;
        }
        if (st > 2147483647.0) {
            p->angle_int = 0;
        }
    }
    p->prev = v;
    return 0;
}

/* n valid values in a row without temperatures or times (records of one double): what n
 * calls of p1_value do, as one loop the compiler can keep in registers. 0 or -1 (msg). */
static int p1_run(const an_opts_t *o, an_data_t *d, p1_t *p, p1segs_t *segs, spool_t *vals,
                  const double *v, size_t n, char *msg, size_t msglen)
{
    /* the first value through p1_value: it opens the segment and sets the reference */
    if (p1_value(o, d, p, segs, vals, v[0], 0, 0.0, 0.0, msg, msglen) != 0) {
        return -1;
    }
    if (n == 1) {
        return 0;
    }
    v++;
    n--;
    if (p1_flush(p, vals, msg, msglen) != 0 ||
        spool_write(vals, v, n * sizeof *v, msg, msglen) != 0) {
        return -1;
    }
    const double ref = p->ref;
    double maxdev = p->maxdev, maxstep = p->maxstep, prev = p->prev;
    int all_int = 1, angle_int = 1;
    for (size_t i = 0; i < n; i++) {
        const double x = v[i];
        const double dv = fabs(x - ref), st = fabs(x - prev);
        maxdev = dv > maxdev ? dv : maxdev;
        maxstep = st > maxstep ? st : maxstep;
        const int integral = x == floor(x);
        all_int &= integral & (x >= -2147483648.0) & (x <= 2147483647.0);
        angle_int &= integral & (fabs(x) < 9007199254740992.0) & (st <= 2147483647.0);
        prev = x;
    }
    p->maxdev = maxdev;
    p->maxstep = maxstep;
    p->prev = prev;
    p->all_int &= all_int;
    p->angle_int &= angle_int;
    segs->seg[segs->n - 1].n_values += n;
    const uint64_t before = d->n_values;
    d->n_values += n;
    if ((before >> 16) != (d->n_values >> 16)) {
        progress_report(&o->progress, "pass 1, reading samples", d->n_values, 0);
    }
    return 0;
}

/* An invalid sample or a gap kept by the window: the segment ends. */
static void p1_break(an_data_t *d, p1_t *p, src_event_t ev, uint64_t missing)
{
    if (ev == SRC_INVALID) {
        d->n_invalid++;
        p->pend_inv++;
    } else {
        d->n_gaps++;
        d->n_missing += missing;
        p->pend_gap++;
    }
    p->seg_open = 0;
}

/* One event of the source: 1 to go on, 0 at the end (or the window's), -1 on an error. */
static int p1_event(const an_opts_t *o, an_data_t *d, src_t *src, const char *in_name, p1_t *p,
                    p1segs_t *segs, spool_t *vals, char *msg, size_t msglen)
{
    src_sample_t smp;
    src_event_t ev;
    double t_rel; /* s from the record's first sample (window.h) */
    int k = next_kept(d, src, in_name, &ev, &smp, &t_rel, msg, msglen);
    if (k != 1) {
        return k == 2 ? 1 : k;
    }
    if (ev != SRC_SAMPLE) {
        p1_break(d, p, ev, smp.missing);
        return 1;
    }
    const int has_t = p->temps && (smp.flags & SRC_F_TEMP) != 0u;
    return p1_value(o, d, p, segs, vals, smp.value, has_t, smp.temp, t_rel, msg, msglen) != 0
               ? -1
               : 1;
}

/* Raw binary frames a block at a time (no time column, no --detrend): runs of valid values
 * through win_run, the invalid frames between them through win_event. 1 to go on, 0 at the
 * end, -1 on an error. */
static int p1_frames(const an_opts_t *o, an_data_t *d, src_t *src, p1_t *p, p1segs_t *segs,
                     spool_t *vals, char *msg, size_t msglen)
{
    double *vb = p->vb, *tb = p->tb;
    long n = src_read_values(src, vb, p->temps ? tb : NULL, FEED_BLOCK);
    if (n < 0) {
        snprintf(msg, msglen, "%s", src_error(src));
        return -1;
    }
    size_t i = 0;
    while (i < (size_t)n) {
        if (!isfinite(vb[i])) {
            src_sample_t smp;
            memset(&smp, 0, sizeof smp);
            double t_rel;
            int wk = win_event(&d->win, SRC_INVALID, &smp, "", 0, &t_rel, msg, msglen);
            if (wk == WIN_STOP) {
                return 0;
            }
            if (wk == WIN_KEEP) {
                p1_break(d, p, SRC_INVALID, 0);
            }
            i++;
            continue;
        }
        size_t j = i;
        while (j < (size_t)n && isfinite(vb[j])) {
            j++;
        }
        uint64_t drop, keep;
        int wk = win_run(&d->win, j - i, &drop, &keep);
        if (!p->temps && keep > 0) {
            if (p1_run(o, d, p, segs, vals, vb + i + drop, (size_t)keep, msg, msglen) != 0) {
                return -1;
            }
        } else {
            for (size_t k = i + (size_t)drop; k < i + (size_t)(drop + keep); k++) {
                const int has_t = p->temps && isfinite(tb[k]);
                if (p1_value(o, d, p, segs, vals, vb[k], has_t, has_t ? tb[k] : 0.0, 0.0, msg,
                             msglen) != 0) {
                    return -1;
                }
            }
        }
        if (wk == WIN_STOP) {
            return 0;
        }
        i = j;
    }
    return n > 0;
}

/* ---- one pass for integer records ---------------------------------------------------------- */

/* Integer codes (i16le, i32le, LMP raw frames, logs of them) are their own counts: with the
 * rate quantity, no --resolution, no --detrend and no time column nothing waits for the end
 * of the record, so one pass reads the input straight into the engine and the library. */
static int direct_applies(const an_opts_t *o, const an_data_t *d, const src_t *src)
{
    return src_info(src)->integer && o->quantity == AN_RATE && !(o->resolution > 0.0) &&
           !o->win.detrend && !d->win.time_col && d->tau0 > 0.0;
}

/* A value of an integer source as its count; -1 for one that is not an int32 (the sources
 * never give one: a bug, not bad input). */
static int as_count(double v, int32_t *c)
{
    if (!(v >= -2147483648.0 && v <= 2147483647.0) || v != floor(v)) {
        return -1;
    }
    *c = (int32_t)v;
    return 0;
}

/* The record's state along the one pass. */
typedef struct {
    int seg_open;
    uint64_t pend_inv, pend_gap; /* breaks since the last valid sample */
    uint64_t seg_len, longest;   /* the current segment's samples, the longest one's */
} dstate_t;

/* Valid samples about to be given: the breaks before them end the segment first. */
static int direct_open_seg(dstate_t *st, feed_t *fd, char *msg, size_t msglen)
{
    if (st->seg_open) {
        return 0;
    }
    st->seg_open = 1;
    st->seg_len = 0;
    int rc = feed_breaks(fd, st->pend_inv, st->pend_gap, msg, msglen);
    st->pend_inv = st->pend_gap = 0;
    return rc;
}

static void direct_count(an_data_t *d, dstate_t *st, uint64_t n, const progress_t *pg)
{
    uint64_t before = d->n_values;
    d->n_values += n;
    st->seg_len += n;
    if (st->seg_len > st->longest) {
        st->longest = st->seg_len;
    }
    if ((before >> 16) != (d->n_values >> 16)) {
        progress_report(pg, "reading samples", d->n_values, 0);
    }
}

/* One event of a source read sample by sample (logs, LMP captures): 1 to go on, 0 at the end
 * (or the window's), -1 on an error. */
static int direct_event(const an_opts_t *o, an_data_t *d, src_t *src, const char *in_name,
                        dstate_t *st, feed_t *fd, tsum_t *ts, char *msg, size_t msglen)
{
    src_sample_t smp;
    src_event_t ev;
    double t_rel; /* s from the record's first sample (window.h) */
    int k = next_kept(d, src, in_name, &ev, &smp, &t_rel, msg, msglen);
    if (k != 1) {
        return k == 2 ? 1 : k;
    }
    if (ev == SRC_INVALID) {
        d->n_invalid++;
        st->pend_inv++;
        st->seg_open = 0;
        return 1;
    }
    if (ev == SRC_GAP) {
        d->n_gaps++;
        d->n_missing += smp.missing;
        st->pend_gap++;
        st->seg_open = 0;
        return 1;
    }
    int32_t c, tc = 0;
    const int has_t = d->have_temp && (smp.flags & SRC_F_TEMP) != 0u;
    if (as_count(smp.value, &c) != 0 || (has_t && as_count(smp.temp, &tc) != 0)) {
        snprintf(msg, msglen, "internal: %s gave a code that is not an int32", in_name);
        return -1;
    }
    if (has_t) {
        d->n_temp++;
        tsum_add(ts, smp.temp);
    }
    if (direct_open_seg(st, fd, msg, msglen) != 0 ||
        feed_sample(fd, c, has_t, tc, msg, msglen) != 0) {
        return -1;
    }
    direct_count(d, st, 1, &o->progress);
    return 1;
}

/* Frames of i16le/i32le decoded a block at a time: 1 to go on, 0 at the end, -1 on an error. */
static int direct_frames(const an_opts_t *o, an_data_t *d, src_t *src, dstate_t *st, feed_t *fd,
                         tsum_t *ts, int32_t *cb, int32_t *tb, char *msg, size_t msglen)
{
    long n = src_read_ints(src, cb, d->have_temp ? tb : NULL, FEED_BLOCK);
    if (n < 0) {
        snprintf(msg, msglen, "%s", src_error(src));
        return -1;
    }
    if (n == 0) {
        return 0;
    }
    uint64_t drop, keep;
    int wk = win_run(&d->win, (uint64_t)n, &drop, &keep);
    if (keep > 0) {
        const int32_t *t = d->have_temp ? tb + drop : NULL;
        if (t != NULL) {
            /* integers are never invalid: every frame has its temperature */
            int32_t lo = t[0], hi = t[0];
            for (uint64_t i = 1; i < keep; i++) {
                lo = t[i] < lo ? t[i] : lo;
                hi = t[i] > hi ? t[i] : hi;
            }
            if (!ts->have) {
                tsum_add(ts, (double)t[0]);
            }
            tsum_add(ts, (double)lo);
            tsum_add(ts, (double)hi);
            d->n_temp += keep;
        }
        if (direct_open_seg(st, fd, msg, msglen) != 0 ||
            feed_block(fd, cb + drop, t, (size_t)keep, msg, msglen) != 0) {
            return -1;
        }
        direct_count(d, st, keep, &o->progress);
    }
    return wk == WIN_STOP ? 0 : 1;
}

/* The one pass (direct_applies): the counts go to the engine and the cascade as they are read,
 * to the running statistics too unless temperatures make them wait for their bins (feed.h).
 * Takes src over; on an error the data is freed. */
static int load_direct(const an_opts_t *o, an_data_t *d, src_t *src, const char *tmpdir,
                       const char *in_name, char *msg, size_t msglen)
{
    const int temps = d->have_temp;
    const double tau0 = d->tau0;
    feed_t *fd = malloc(sizeof *fd);
    int32_t *cb = malloc(2 * FEED_BLOCK * sizeof *cb);
    int rc = -1;
    tsum_t ts;
    memset(&ts, 0, sizeof ts);
    ts.integral = 1; /* int32 codes */
    if (fd == NULL || cb == NULL) {
        snprintf(msg, msglen, "out of memory");
        free(fd);
        fd = NULL;
        goto out;
    }
    fd->have_spools = 0;
    d->res_mode = AN_RES_EXACT;
    d->resolution = d->scale;
    d->rate_scale = d->resolution;
    d->offset = 0.0;
    if (!(d->rate_scale > 0.0) || !isfinite(d->rate_scale)) {
        snprintf(msg, msglen, "the resolution %g is out of range", d->resolution);
        goto out;
    }
    int texact = 1, tk = 0;
    if (!temps && rs_setup(d, 0, &ts, &texact, &tk, msg, msglen) != 0) {
        goto out;
    }
    if (open_counts(o, d, tau0, tmpdir, msg, msglen) != 0) {
        goto out;
    }
    if (feed_open(fd, &d->eng, &d->oct, &d->rs, !temps, tmpdir, msg, msglen) != 0) {
        goto out;
    }
    fd->lib_off = o->rows_only;
    dstate_t st;
    memset(&st, 0, sizeof st);
    const src_format_t f = src_info(src)->format;
    const int frames = f == SRC_I16LE || f == SRC_I32LE;
    int r;
    do {
        r = frames ? direct_frames(o, d, src, &st, fd, &ts, cb, cb + FEED_BLOCK, msg, msglen)
                   : direct_event(o, d, src, in_name, &st, fd, &ts, msg, msglen);
    } while (r > 0);
    if (r < 0) {
        goto out;
    }
    progress_end(&o->progress);
    add_warning(d, src_warning(src));
    d->have_stream_stats = src_stream_stats(src, &d->stream_stats) == 0;
    src_close(src);
    src = NULL;
    char warn[512];
    double t0 = tau0;
    if (win_finish(&d->win, tau0, &t0, warn, sizeof warn, msg, msglen) != 0) {
        goto out;
    }
    add_warning(d, warn);
    if (st.longest < 2) {
        too_few(o, d, d->n_values, msg, msglen);
        goto out;
    }
    if (feed_breaks(fd, st.pend_inv, st.pend_gap, msg, msglen) != 0 ||
        feed_finish(fd, msg, msglen) != 0) {
        goto out;
    }
    if (temps && (rs_setup(d, 1, &ts, &texact, &tk, msg, msglen) != 0 ||
                  feed_replay_rs(fd, msg, msglen) != 0)) {
        goto out;
    }
    d->n_rate = eng_n_samples(&d->eng);
    d->n_segments = eng_n_segments(&d->eng);
    rc = 0;
out:
    if (fd != NULL) {
        feed_close(fd);
    }
    free(fd);
    free(cb);
    src_close(src);
    if (rc != 0) {
        an_free(d);
    }
    return rc;
}

int an_load(const an_opts_t *o, an_data_t *d, char *msg, size_t msglen)
{
    memset(d, 0, sizeof *d);
    const char *tmpdir = spool_tmpdir(o->tmpdir);
    const char *in_name = (o->path == NULL || strcmp(o->path, "-") == 0) ? "stdin" : o->path;
    src_t *src = src_open(o->path, &o->src, msg, msglen);
    if (src == NULL) {
        return -1;
    }
    if (take_input_info(o, src_info(src), d, msg, msglen) != 0) {
        src_close(src);
        return -1;
    }
    const double scale = d->scale;
    double tau0 = d->tau0;
    const int temps = d->have_temp;
    /* a record: the value, its temperature (if any), its time for --detrend (if asked) */
    const int detrend = o->win.detrend;
    const size_t rec_n = 1u + (temps ? 1u : 0u) + (detrend ? 1u : 0u);
    const size_t rec_size = rec_n * sizeof(double);
    if (win_begin(&d->win, &o->win, src, tau0, tmpdir, msg, msglen) != 0) {
        src_close(src);
        win_free(&d->win);
        return -1;
    }
    if (direct_applies(o, d, src)) {
        return load_direct(o, d, src, tmpdir, in_name, msg, msglen);
    }
    spool_t vals;
    if (spool_create(&vals, tmpdir, msg, msglen) != 0) {
        src_close(src);
        win_free(&d->win);
        return -1;
    }
    p1segs_t segs;
    memset(&segs, 0, sizeof segs);
    int rc = -1;
    spool_reader_t rd;
    rd.buf = NULL;
    feed_t fd; /* its spools are not used: the running statistics take the counts at once */
    fd.have_spools = 0;
    p1_t *p1 = NULL;

    /* ---- pass 1: read, spool, learn the range ---- */
    const int angle = o->quantity == AN_ANGLE;
    p1 = calloc(1, sizeof *p1);
    if (p1 == NULL) {
        snprintf(msg, msglen, "out of memory");
        goto out;
    }
    p1->all_int = p1->angle_int = p1->ts.integral = 1;
    p1->rec_n = rec_n;
    p1->temps = temps;
    p1->detrend = detrend;
    /* raw binary frames a block at a time; --detrend needs every sample's time: one by one */
    const int frames = src_format_width(d->format) > 0 && !detrend;
    int r;
    do {
        r = frames ? p1_frames(o, d, src, p1, &segs, &vals, msg, msglen)
                   : p1_event(o, d, src, in_name, p1, &segs, &vals, msg, msglen);
    } while (r > 0);
    if (r < 0 || p1_flush(p1, &vals, msg, msglen) != 0) {
        goto out;
    }
    const uint64_t pend_inv = p1->pend_inv, pend_gap = p1->pend_gap;
    int all_int = p1->all_int, angle_int = p1->angle_int;
    double ref = p1->ref, maxdev = p1->maxdev, maxstep = p1->maxstep;
    const tsum_t ts = p1->ts;
    progress_end(&o->progress);
    segs.invalid_after = pend_inv;
    segs.gaps_after = pend_gap;
    add_warning(d, src_warning(src));
    d->have_stream_stats = src_stream_stats(src, &d->stream_stats) == 0;
    src_close(src);
    src = NULL;
    if (spool_flush(&vals, msg, msglen) != 0) {
        goto out;
    }
    if (an_time_pass(d, &segs, &tau0, msg, msglen) != 0) {
        goto out;
    }
    if (detrend && an_detrend_scan(d, &vals, rec_size, rec_n, &ref, &maxdev, &all_int, msg,
                                   msglen) != 0) {
        goto out;
    }

    /* every statistic needs two rate samples in a row: at least one segment must have them */
    uint64_t n_rate = 0, longest = 0;
    for (size_t i = 0; i < segs.n; i++) {
        uint64_t L = angle ? segs.seg[i].n_values - 1 : segs.seg[i].n_values;
        n_rate += L;
        if (L > longest) {
            longest = L;
        }
    }
    if (longest < 2) {
        too_few(o, d, n_rate, msg, msglen);
        goto out;
    }

    /* ---- the count model ---- */
    int exact = 0, k = 0;
    double inv = 1.0; /* counts per input unit (before --scale), for --resolution */
    double div = 0.0; /* input units per count instead, when inv is beyond double (a denormal
                       * --resolution): counts = (v - ref) / div */
    if (o->resolution > 0.0) {
        d->res_mode = AN_RES_GIVEN;
        d->resolution = o->resolution;
        inv = scale / o->resolution;
        if (isinf(inv)) {
            div = o->resolution / scale;
        }
        if (!(inv > 0.0) || (isinf(inv) && !(div > 0.0))) {
            snprintf(msg, msglen, "--resolution %g is out of range for --scale %g",
                     o->resolution, scale);
            goto out;
        }
    } else if (angle ? angle_int : all_int) {
        d->res_mode = AN_RES_EXACT;
        d->resolution = scale;
        exact = 1;
    } else {
        d->res_mode = AN_RES_AUTO;
        double span = angle ? maxstep : maxdev;
        if (!(span > 0.0)) {
            span = fabs(ref); /* a constant record: any step gives counts of 0 */
        }
        k = pow2_exponent(span);
        /* denormal values: every double is a whole multiple of the smallest denormal 2^-1074,
         * so no finer step is ever needed and that one quantizes the record exactly */
        if (k < DBL_MIN_EXP - DBL_MANT_DIG) {
            k = DBL_MIN_EXP - DBL_MANT_DIG;
        }
        d->resolution = ldexp(1.0, k) * scale;
    }
    d->rate_scale = angle ? d->resolution / tau0 : d->resolution;
    d->offset = (!angle && !exact) ? ref * scale : 0.0;
    if (!(d->rate_scale > 0.0) || !isfinite(d->rate_scale)) {
        if (d->res_mode == AN_RES_AUTO && !(d->rate_scale > 0.0)) {
            snprintf(msg, msglen,
                     "the values are too small for a resolution: the step 2^%d times the scale "
                     "%g is below the smallest double; give a larger --scale",
                     k, scale);
        } else {
            snprintf(msg, msglen, "the resolution %g is out of range", d->resolution);
        }
        goto out;
    }

    /* ---- pass 2: quantize, feed the library and the engine ---- */
    int texact = 0, tk = 0;
    if (rs_setup(d, temps, &ts, &texact, &tk, msg, msglen) != 0) {
        goto out;
    }

    if (open_counts(o, d, tau0, tmpdir, msg, msglen) != 0) {
        goto out;
    }
    if (feed_open(&fd, &d->eng, &d->oct, &d->rs, 1, tmpdir, msg, msglen) != 0) {
        goto out;
    }
    if (spool_reader_open(&rd, &vals, msg, msglen) != 0) {
        goto out;
    }
    uint64_t idx = 0; /* valid value number, for messages */
    const double *next = NULL; /* the spooled records in the reader's buffer */
    long avail = 0;
    /* the power-of-two steps as factors: x 2^-k is ldexp(x, -k) to the bit (both round the
     * same exact product once) whenever 2^-k is a normal double */
    const double pk = pow2_factor(-k), ptk = pow2_factor(-tk);
    /* records of the value alone whose counts need no message (the automatic step keeps every
     * count within 2^30) */
    const int plain = !angle && !temps && !detrend &&
                      (exact || (d->res_mode == AN_RES_AUTO && pk > 0.0));
    int32_t cb[FEED_BLOCK];
    for (size_t i = 0; i < segs.n; i++) {
        const p1seg_t *g = &segs.seg[i];
        if (feed_breaks(&fd, g->invalid_before, g->gaps_before, msg, msglen) != 0) {
            goto out;
        }
        int64_t q_prev = 0;
        for (uint64_t j = 0; j < g->n_values; j++) {
            if (avail == 0) {
                const void *vp;
                avail = spool_reader_view(&rd, rec_size, FEED_BLOCK, &vp, msg, msglen);
                if (avail <= 0) {
                    if (avail == 0) {
                        snprintf(msg, msglen, "the value spool ended early");
                    }
                    goto out;
                }
                next = vp;
            }
            if (plain) {
                /* rate values alone, exact or at the automatic step: a block at a time */
                size_t take = (size_t)avail;
                if ((uint64_t)take > g->n_values - j) {
                    take = (size_t)(g->n_values - j);
                }
                for (size_t q = 0; q < take; q++) {
                    if (exact) {
                        cb[q] = (int32_t)next[q];
                    } else if (tg8a_quantize_f64((next[q] - ref) * pk, 1.0, &cb[q]) != TG8A_OK) {
                        snprintf(msg, msglen, "internal: value %llu (%.17g) beyond 2^31 counts",
                                 (unsigned long long)(idx + q + 1), next[q]);
                        goto out;
                    }
                }
                if (feed_block(&fd, cb, NULL, take, msg, msglen) != 0) {
                    goto out;
                }
                next += take;
                avail -= (long)take;
                if (((idx + take) >> 16) != (idx >> 16)) {
                    progress_report(&o->progress, "pass 2, counts", idx + take, d->n_values);
                }
                idx += take;
                j += take - 1;
                continue;
            }
            const double *rec = next;
            next += rec_n;
            avail--;
            const double v = detrend ? win_detrended(&d->win, rec[0], rec[rec_n - 1]) : rec[0];
            idx++;
            if ((idx & 0xffffu) == 0) {
                progress_report(&o->progress, "pass 2, counts", idx, d->n_values);
            }
            /* the temperature in counts (values of the temperature were checked in pass 1) */
            int have_tc = 0;
            int32_t tc = 0;
            if (temps && !isnan(rec[1])) {
                if (texact) {
                    tc = (int32_t)rec[1];
                    have_tc = 1;
                } else {
                    const double u = rec[1] - ts.ref;
                    have_tc = tg8a_quantize_f64(ptk > 0.0 ? u * ptk : ldexp(u, -tk), 1.0, &tc) ==
                              TG8A_OK;
                }
            }
            int32_t c;
            if (!angle) {
                if (exact) {
                    c = (int32_t)v;
                } else {
                    double t = d->res_mode == AN_RES_AUTO
                                   ? (pk > 0.0 ? (v - ref) * pk : ldexp(v - ref, -k))
                               : div > 0.0 ? (v - ref) / div
                                           : (v - ref) * inv;
                    if (tg8a_quantize_f64(t, 1.0, &c) != TG8A_OK) {
                        snprintf(msg, msglen,
                                 "valid sample %llu (%.17g) is more than 2^31 counts of "
                                 "--resolution %g away from the first one (%.17g); use a coarser "
                                 "--resolution",
                                 (unsigned long long)idx, v, d->resolution, ref);
                        goto out;
                    }
                }
            } else {
                int64_t q;
                if (exact) {
                    q = (int64_t)v;
                } else {
                    double t = d->res_mode == AN_RES_AUTO
                                   ? (pk > 0.0 ? (v - ref) * pk : ldexp(v - ref, -k))
                               : div > 0.0 ? (v - ref) / div
                                           : (v - ref) * inv;
                    if (round_i64(t, &q) != 0) {
                        snprintf(msg, msglen,
                                 "angle value %llu (%.17g) is beyond 2^62 counts of resolution "
                                 "%g from the first one; use a coarser --resolution",
                                 (unsigned long long)idx, v, d->resolution);
                        goto out;
                    }
                }
                if (j == 0) {
                    q_prev = q;
                    continue;
                }
                int64_t dq = q - q_prev;
                q_prev = q;
                if (dq < INT32_MIN || dq > INT32_MAX) {
                    snprintf(msg, msglen,
                             "the angle step before value %llu is more than 2^31 counts of "
                             "--resolution %g; use a coarser --resolution",
                             (unsigned long long)idx, d->resolution);
                    goto out;
                }
                c = (int32_t)dq;
            }
            if (feed_sample(&fd, c, have_tc, tc, msg, msglen) != 0) {
                goto out;
            }
        }
    }
    progress_end(&o->progress);
    if (feed_breaks(&fd, segs.invalid_after, segs.gaps_after, msg, msglen) != 0 ||
        feed_finish(&fd, msg, msglen) != 0) {
        goto out;
    }
    d->n_rate = eng_n_samples(&d->eng);
    d->n_segments = eng_n_segments(&d->eng);
    rc = 0;
out:
    if (rd.buf != NULL) {
        spool_reader_close(&rd);
    }
    feed_close(&fd);
    free(p1);
    src_close(src);
    spool_close(&vals);
    free(segs.seg);
    if (rc != 0) {
        an_free(d);
    }
    return rc;
}

void an_free(an_data_t *d)
{
    win_free(&d->win);
    if (d->have_eng) {
        eng_close(&d->eng);
        d->have_eng = 0;
    }
}

/* ---- grids ---------------------------------------------------------------------------------- */

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

int an_grid_parse(const char *s, an_grid_t *g, char *msg, size_t msglen)
{
    memset(g, 0, sizeof *g);
    if (strcmp(s, "octave") == 0) {
        g->kind = AN_GRID_OCTAVE;
        return 0;
    }
    if (strcmp(s, "decade") == 0) {
        g->kind = AN_GRID_DECADE;
        return 0;
    }
    if (strcmp(s, "all") == 0) {
        g->kind = AN_GRID_ALL;
        return 0;
    }
    g->kind = AN_GRID_LIST;
    size_t cap = 1;
    for (const char *p = s; *p; p++) {
        cap += *p == ',';
    }
    g->list = malloc(cap * sizeof *g->list);
    if (g->list == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    const char *p = s;
    for (;;) {
        const char *q = p;
        while (*q >= '0' && *q <= '9') {
            q++;
        }
        if (q == p || (*q != ',' && *q != '\0') || q - p > 15) {
            const char *e = q;
            while (*e && *e != ',') {
                e++;
            }
            snprintf(msg, msglen,
                     "bad --m value '%.*s' (octave, decade, all, or a comma-separated list of "
                     "positive integers)",
                     (int)(e - p), p);
            an_grid_free(g);
            return -1;
        }
        uint64_t m = strtoull(p, NULL, 10);
        if (m == 0) {
            snprintf(msg, msglen, "--m: m must be 1 or more (got 0)");
            an_grid_free(g);
            return -1;
        }
        if (m > AN_M_MAX) {
            snprintf(msg, msglen, "--m: %llu is too large (at most 2^40)", (unsigned long long)m);
            an_grid_free(g);
            return -1;
        }
        g->list[g->n++] = m;
        if (*q == '\0') {
            break;
        }
        p = q + 1;
    }
    qsort(g->list, g->n, sizeof *g->list, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < g->n; i++) {
        if (u == 0 || g->list[u - 1] != g->list[i]) {
            g->list[u++] = g->list[i];
        }
    }
    g->n = u;
    return 0;
}

void an_grid_free(an_grid_t *g)
{
    free(g->list);
    g->list = NULL;
    g->n = 0;
}

/* Largest m with at least two terms (terms never grow with m); 0 if even m = 1 has fewer. */
static uint64_t max_m(const eng_t *e, eng_stat_t s)
{
    if (eng_terms(e, s, 1) < 2) {
        return 0;
    }
    uint64_t lo = 1, hi = eng_n_samples(e) + 1; /* terms(lo) >= 2, terms(hi) < 2 */
    while (hi - lo > 1) {
        uint64_t mid = lo + (hi - lo) / 2;
        if (eng_terms(e, s, mid) >= 2) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

size_t an_grid_values(const an_grid_t *g, const eng_t *e, eng_stat_t s, uint64_t **out)
{
    *out = NULL;
    if (g->kind == AN_GRID_LIST) {
        if (g->n == 0) {
            return 0;
        }
        *out = malloc(g->n * sizeof **out);
        if (*out == NULL) {
            return (size_t)-1;
        }
        memcpy(*out, g->list, g->n * sizeof **out);
        return g->n;
    }
    uint64_t top = max_m(e, s);
    if (top == 0) {
        return 0;
    }
    size_t n = 0, cap = 64;
    if (g->kind == AN_GRID_ALL) {
        cap = (size_t)top;
    }
    uint64_t *v = malloc(cap * sizeof *v);
    if (v == NULL) {
        return (size_t)-1;
    }
    if (g->kind == AN_GRID_ALL) {
        for (uint64_t m = 1; m <= top; m++) {
            v[n++] = m;
        }
    } else if (g->kind == AN_GRID_OCTAVE) {
        for (uint64_t m = 1; m <= top; m *= 2) {
            v[n++] = m;
        }
    } else {
        static const unsigned steps[3] = {1, 2, 5};
        for (uint64_t dec = 1; dec <= top; dec *= 10) {
            for (unsigned i = 0; i < 3 && steps[i] * dec <= top; i++) {
                v[n++] = steps[i] * dec;
            }
        }
    }
    *out = v;
    return n;
}

/* The most m values --m all gives per statistic: its rows stay within a few MiB
 * (16384 x 7 rows of eng_point_t), whatever the record's length. `analyze --help` and the
 * README state this figure (tests/test_cli_csv.sh checks the help's against the refusal). */
#define AN_ALL_MAX 16384u

/* ---- computing ------------------------------------------------------------------------------ */

typedef struct {
    uint64_t m;
    unsigned stat;
} job_t;

static int cmp_job(const void *a, const void *b)
{
    const job_t *x = a, *y = b;
    if (x->m != y->m) {
        return x->m < y->m ? -1 : 1;
    }
    return (x->stat > y->stat) - (x->stat < y->stat);
}

/* adev/hdev at m = 2^k from the library; returns 1 if it gave the row. */
static int from_library(const an_data_t *d, eng_stat_t s, uint64_t m, eng_point_t *p)
{
    if ((m & (m - 1)) != 0) {
        return 0;
    }
    uint32_t k = 0;
    while (((uint64_t)1 << k) < m) {
        k++;
    }
    if (k >= TG8A_OCT_LEVELS) {
        return 0;
    }
    tg8a_oct_estimator_t est = s == ENG_ADEV ? TG8A_EST_AVAR : TG8A_EST_HVAR;
    tg8a_oct_point_t pt;
    tg8a_status_t st = tg8a_oct_get(&d->oct, k, est, &pt);
    uint64_t terms = eng_terms(&d->eng, s, m);
    if (st == TG8A_E_NODATA && terms == 0) {
        memset(p, 0, sizeof *p);
        p->stat = s;
        p->m = m;
        p->tau = pt.tau;
        p->status = ENG_NODATA;
        p->from_library = 1;
        p->edf = p->ci_lo = p->ci_hi = NAN;
        return 1;
    }
    if (st != TG8A_OK || (uint64_t)pt.n_terms != terms) {
        return 0; /* overflowed (or not compiled in): the engine computes it exactly */
    }
    tg8a_u96_t raw;
    uint32_t n;
    memset(p, 0, sizeof *p);
    if (tg8a_oct_raw(&d->oct, k, est, &raw, &n) == TG8A_OK) {
        p->sum.lo = (u128_t)raw.w[0] | (u128_t)raw.w[1] << 32 | (u128_t)raw.w[2] << 64;
        p->sum.hi = 0;
    }
    p->stat = s;
    p->m = m;
    p->tau = pt.tau;
    p->var = pt.var;
    p->dev = pt.dev;
    p->n_terms = pt.n_terms;
    p->status = ENG_OK;
    p->from_library = 1;
    p->edf = p->ci_lo = p->ci_hi = NAN;
    return 1;
}

int an_compute(an_data_t *d, const eng_stat_t *stats, size_t n_stats, const an_grid_t *g,
               an_result_t *r, char *msg, size_t msglen)
{
    memset(r, 0, sizeof *r);
    unsigned wanted = 0;
    size_t n_jobs = 0;
    uint64_t *ms[ENG_NSTATS] = {0};
    size_t nm[ENG_NSTATS] = {0};
    int rc = -1;
    job_t *jobs = NULL;
    uint64_t *gm = NULL;
    unsigned *gmask = NULL;
    eng_point_t *gpts = NULL;
    for (size_t i = 0; i < n_stats; i++) {
        eng_stat_t s = stats[i];
        if (wanted & ENG_BIT(s)) {
            continue;
        }
        wanted |= ENG_BIT(s);
        r->stats[r->n_stats++] = s;
        if (g->kind == AN_GRID_ALL && max_m(&d->eng, s) > AN_ALL_MAX) {
            snprintf(msg, msglen,
                     "--m all: this record has %s values up to m = %llu, more than the %u that "
                     "--m all computes (each m is a row held in memory and a term per sample, so "
                     "both would grow with the record); use --m octave, --m decade or a list of m",
                     eng_stat_name(s), (unsigned long long)max_m(&d->eng, s), AN_ALL_MAX);
            goto out;
        }
        nm[s] = an_grid_values(g, &d->eng, s, &ms[s]);
        if (nm[s] == (size_t)-1) {
            nm[s] = 0;
            snprintf(msg, msglen, "out of memory (grid)");
            goto out;
        }
        n_jobs += nm[s];
        r->rows[s] = calloc(nm[s] ? nm[s] : 1, sizeof *r->rows[s]);
        if (r->rows[s] == NULL) {
            snprintf(msg, msglen, "out of memory (results)");
            goto out;
        }
    }
    jobs = malloc((n_jobs ? n_jobs : 1) * sizeof *jobs);
    if (jobs == NULL) {
        snprintf(msg, msglen, "out of memory (grid)");
        goto out;
    }
    size_t nj = 0;
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        for (size_t i = 0; i < nm[s]; i++) {
            jobs[nj].m = ms[s][i];
            jobs[nj].stat = s;
            nj++;
        }
    }
    qsort(jobs, nj, sizeof *jobs, cmp_job);
    /* the rows the library gives (adev/hdev at octaves), then every other row of every m from
     * the engine in one call: it sweeps the record once per batch of m, not once per m */
    size_t n_ms = 0;
    for (size_t i = 0; i < nj; i++) {
        n_ms += i == 0 || jobs[i].m != jobs[i - 1].m;
    }
    gm = malloc((n_ms ? n_ms : 1) * sizeof *gm);
    gmask = malloc((n_ms ? n_ms : 1) * sizeof *gmask);
    gpts = malloc((n_ms ? n_ms : 1) * ENG_NSTATS * sizeof *gpts);
    if (gm == NULL || gmask == NULL || gpts == NULL) {
        snprintf(msg, msglen, "out of memory (results)");
        goto out;
    }
    size_t g_n = 0;
    for (size_t i = 0; i < nj;) {
        uint64_t m = jobs[i].m;
        unsigned mask = 0;
        size_t j = i;
        for (; j < nj && jobs[j].m == m; j++) {
            mask |= ENG_BIT(jobs[j].stat);
        }
        eng_point_t *pts = gpts + g_n * ENG_NSTATS;
        unsigned eng_mask = mask;
        static const eng_stat_t lib_stats[2] = {ENG_ADEV, ENG_HDEV};
        for (unsigned t = 0; t < 2; t++) {
            eng_stat_t s = lib_stats[t];
            if ((mask & ENG_BIT(s)) && from_library(d, s, m, &pts[s])) {
                eng_mask &= ~ENG_BIT(s);
            }
        }
        gm[g_n] = m;
        gmask[g_n] = eng_mask;
        g_n++;
        i = j;
    }
    progress_report(&d->eng.progress, "statistics, one pass per m", 0, 1);
    /* fills only the statistics of gmask[i]: the library's rows stay */
    if (eng_compute_grid(&d->eng, g_n, gm, gmask, gpts, msg, msglen) != 0) {
        goto out;
    }
    for (size_t i = 0, k = 0; i < nj; k++) {
        uint64_t m = jobs[i].m;
        for (; i < nj && jobs[i].m == m; i++) {
            unsigned s = jobs[i].stat;
            r->rows[s][r->n_rows[s]++] = gpts[k * ENG_NSTATS + s];
        }
    }
    rc = 0;
out:
    progress_end(&d->eng.progress);
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        free(ms[s]);
    }
    free(jobs);
    free(gm);
    free(gmask);
    free(gpts);
    if (rc != 0) {
        an_result_free(r);
    }
    return rc;
}

void an_result_free(an_result_t *r)
{
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        free(r->rows[s]);
        r->rows[s] = NULL;
        r->n_rows[s] = 0;
    }
    r->n_stats = 0;
}

int an_quant_warning(const an_data_t *d, char *buf, size_t len)
{
    if (d->res_mode == AN_RES_EXACT) {
        return 0; /* the input was counts already: the tool did not round anything */
    }
    tg8a_oct_point_t p;
    if (tg8a_oct_get(&d->oct, 0, TG8A_EST_AVAR, &p) != TG8A_OK || !(p.dev > 0.0)) {
        return 0;
    }
    double q = d->rate_scale / sqrt(12.0);
    if (q <= 1e-4 * p.dev) {
        return 0;
    }
    snprintf(buf, len,
             "warning: the quantization step %.6g (rounding noise %.3g in rate units) exceeds "
             "1e-4 of the tau0 deviation %.6g, so rounding to counts biases the result; use a "
             "finer --resolution",
             d->resolution, q, p.dev);
    return 1;
}
