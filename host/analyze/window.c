/* Time column, window, detrend and taus in seconds; see window.h. */
#include "analyze/window.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const unit_names[5] = {"s", "ms", "us", "ns", "samples"};

int win_unit_parse(const char *s, win_unit_t *out)
{
    for (int i = 0; i < 5; i++) {
        if (strcmp(s, unit_names[i]) == 0) {
            *out = (win_unit_t)i;
            return 0;
        }
    }
    return -1;
}

const char *win_unit_name(win_unit_t u)
{
    return (unsigned)u < 5u ? unit_names[u] : "?";
}

static void copy_name(char *dst, size_t cap, const src_info_t *in, long col)
{
    const char *nm = col >= 0 ? tcol_name(in->names, col) : NULL;
    if (col < 0) {
        dst[0] = '\0';
    } else if (nm != NULL && nm[0] != '\0') {
        snprintf(dst, cap, "%s", nm);
    } else {
        snprintf(dst, cap, "%ld", col);
    }
}

int win_begin(win_t *w, const win_opts_t *o, const src_t *src, double tau0, const char *tmpdir,
              char *msg, size_t msglen)
{
    memset(w, 0, sizeof *w);
    w->o = *o;
    w->tau0 = tau0;
    w->times.fd = -1;
    const src_info_t *in = src_info(src);
    w->time_col = in->format == SRC_TEXT && in->time_column >= 0;
    if (in->format == SRC_TEXT) {
        w->header = in->header;
        w->delim = in->delim;
        copy_name(w->col_value, sizeof w->col_value, in, in->column);
        copy_name(w->col_temp, sizeof w->col_temp, in, in->temp_column);
        copy_name(w->col_time, sizeof w->col_time, in, in->time_column);
        copy_name(w->col_flags, sizeof w->col_flags, in, in->flags_column);
    }
    static const double f[4] = {1.0, 1e-3, 1e-6, 1e-9};
    if (w->time_col) {
        if (o->time_unit == WIN_TU_SAMPLES) {
            if (!(tau0 > 0.0)) {
                snprintf(msg, msglen,
                         "--time-unit samples counts samples: give --rate HZ to turn them into "
                         "seconds");
                return -1;
            }
            w->factor = tau0;
        } else {
            w->factor = f[o->time_unit];
        }
        if (spool_create(&w->times, tmpdir, msg, msglen) != 0) {
            return -1;
        }
        w->have_spool = 1;
    }
    return 0;
}

/* The window's start, s (skip and start both drop what comes before them). */
static double win_lo(const win_t *w)
{
    double lo = 0.0;
    if (w->o.have_skip) {
        lo = w->o.skip;
    }
    if (w->o.have_start && w->o.start > lo) {
        lo = w->o.start;
    }
    return lo;
}

int win_event(win_t *w, src_event_t ev, const src_sample_t *smp, const char *name, uint64_t line,
              double *t, char *msg, size_t msglen)
{
    double tr;
    if (ev == SRC_GAP) {
        /* a log's gap: the missing samples took their time */
        w->idx += smp->missing;
        tr = w->tau0 * (double)w->idx;
    } else if (w->time_col) {
        if (!w->have_t0) {
            w->have_t0 = 1;
            w->t0 = smp->time;
            w->t0_int = (smp->flags & SRC_F_TIME_INT) != 0u;
            w->t0_i = smp->time_i;
        }
        /* integer stamps (ns since an epoch pass 2^53) are differenced exactly first */
        if (w->t0_int && (smp->flags & SRC_F_TIME_INT) != 0u &&
            (smp->time_i >= 0) == (w->t0_i >= 0)) { /* same sign: the difference fits int64 */
            tr = (double)(smp->time_i - w->t0_i) * w->factor;
        } else {
            tr = (smp->time - w->t0) * w->factor;
        }
        if (w->have_prev && !(tr > w->t_prev)) {
            snprintf(msg, msglen,
                     "%s:%llu: the time stamp %.17g is not after the one of line %llu (the "
                     "difference is %.17g %s): time must increase",
                     name, (unsigned long long)line, smp->time, (unsigned long long)w->line_prev,
                     (tr - w->t_prev) / w->factor, unit_names[w->o.time_unit]);
            return -1;
        }
        w->have_prev = 1;
        w->t_prev = tr;
        w->line_prev = line;
    } else {
        tr = w->tau0 * (double)w->idx;
        w->idx++;
    }
    *t = tr;
    if (ev != SRC_GAP) {
        w->t_last = tr;
    }
    /* the window; index-based times are k tau0, compared with a margin of 1e-9 tau0 so that a
     * --start of exactly k tau0 keeps sample k despite the rounding of the product */
    const double eps = w->time_col ? 0.0 : 1e-9 * w->tau0;
    if (tr < win_lo(w) - eps) {
        w->n_before += ev != SRC_GAP;
        return WIN_DROP;
    }
    if (w->o.have_end && tr >= w->o.end - eps) {
        w->stopped = 1;
        return WIN_STOP;
    }
    if (ev == SRC_GAP) {
        return WIN_KEEP;
    }
    if (w->have_spool) {
        if (spool_write(&w->times, &tr, sizeof tr, msg, msglen) != 0) {
            return -1;
        }
        w->n_times++;
    }
    if (w->o.detrend && ev == SRC_SAMPLE) {
        /* Welford's update: the sums stay accurate whatever the offset of t and v */
        w->dn++;
        double dt = tr - w->mt;
        w->mt += dt / (double)w->dn;
        double dv = smp->value - w->mv;
        w->mv += dv / (double)w->dn;
        w->ctt += dt * (tr - w->mt);
        w->ctv += dt * (smp->value - w->mv);
    }
    return WIN_KEEP;
}

/* Sample i of a run from index-based time: before the window's start, or at/after its end;
 * the same products and margins as win_event. */
static int run_before(const win_t *w, uint64_t i, double lo, double eps)
{
    return w->tau0 * (double)(w->idx + i) < lo - eps;
}

static int run_at_end(const win_t *w, uint64_t i, double eps)
{
    return w->o.have_end && w->tau0 * (double)(w->idx + i) >= w->o.end - eps;
}

/* The first i in [a, n) where pred turns true (it is false before and true after), else n. */
static uint64_t run_first(const win_t *w, uint64_t a, uint64_t n, int want_before, double lo,
                          double eps)
{
    uint64_t hi = n;
    while (a < hi) {
        uint64_t mid = a + (hi - a) / 2;
        int t = want_before ? !run_before(w, mid, lo, eps) : run_at_end(w, mid, eps);
        if (t) {
            hi = mid;
        } else {
            a = mid + 1;
        }
    }
    return a;
}

int win_run(win_t *w, uint64_t n, uint64_t *drop, uint64_t *keep)
{
    const double eps = 1e-9 * w->tau0;
    const double lo = win_lo(w);
    /* times k tau0 grow with k, so "before the start" holds for a prefix of the run and "at
     * the end" for a suffix: two bisections give what n calls of win_event would */
    uint64_t d = (w->o.have_skip || w->o.have_start) ? run_first(w, 0, n, 1, lo, eps) : 0;
    uint64_t k = w->o.have_end ? run_first(w, d, n, 0, lo, eps) : n;
    *drop = d;
    *keep = k - d;
    w->n_before += d;
    const uint64_t seen = k < n ? k + 1 : n; /* the sample that reached the end was read */
    if (seen > 0) {
        w->t_last = w->tau0 * (double)(w->idx + seen - 1);
    }
    w->idx += seen;
    if (k < n) {
        w->stopped = 1;
        return WIN_STOP;
    }
    return WIN_KEEP;
}

int win_times_open(win_t *w, spool_reader_t *rd, char *msg, size_t msglen)
{
    return spool_reader_open(rd, &w->times, msg, msglen);
}

/* Bits of a positive double: ordered as the values are. */
static uint64_t key_of(double x)
{
    uint64_t k;
    memcpy(&k, &x, sizeof k);
    return k;
}

/* The k-th smallest interval (0-based) by a radix select over the spooled times: four passes,
 * 16 bits of the key each, with one histogram of 2^16 counts (an even count's upper middle then
 * takes one more pass, next_after). */
static int select_kth(win_t *w, uint64_t k, uint64_t *hist, double *out, char *msg, size_t msglen)
{
    uint64_t prefix = 0;
    for (int level = 0; level < 4; level++) {
        unsigned shift = (unsigned)(48 - 16 * level);
        memset(hist, 0, 65536 * sizeof *hist);
        spool_reader_t rd;
        if (win_times_open(w, &rd, msg, msglen) != 0) {
            return -1;
        }
        double prev = 0.0, t;
        uint64_t i = 0;
        int r;
        while ((r = spool_reader_get(&rd, &t, sizeof t, msg, msglen)) == 1) {
            if (i++ > 0) {
                uint64_t key = key_of(t - prev);
                if (level == 0 || key >> (shift + 16) == prefix) {
                    hist[(key >> shift) & 0xffffu]++;
                }
            }
            prev = t;
        }
        spool_reader_close(&rd);
        if (r < 0) {
            return -1;
        }
        uint64_t b = 0;
        while (b < 65535u && k >= hist[b]) {
            k -= hist[b];
            b++;
        }
        prefix = prefix << 16 | b;
    }
    memcpy(out, &prefix, sizeof *out);
    return 0;
}

/* The (k+1)-th smallest interval given the k-th, a (0-based): a itself when more than k + 1
 * intervals are at most a, else the smallest above it; one pass. */
static int next_after(win_t *w, double a, uint64_t k, double *out, char *msg, size_t msglen)
{
    spool_reader_t rd;
    if (win_times_open(w, &rd, msg, msglen) != 0) {
        return -1;
    }
    double prev = 0.0, t, above = INFINITY;
    uint64_t i = 0, at_most = 0;
    int r;
    while ((r = spool_reader_get(&rd, &t, sizeof t, msg, msglen)) == 1) {
        if (i++ > 0) {
            double dt = t - prev;
            if (dt <= a) {
                at_most++;
            } else if (dt < above) {
                above = dt;
            }
        }
        prev = t;
    }
    spool_reader_close(&rd);
    if (r < 0) {
        return -1;
    }
    *out = at_most > k + 1 ? a : above;
    return 0;
}

int win_finish(win_t *w, double tau0_in, double *tau0_out, char *warn, size_t wlen, char *msg,
               size_t msglen)
{
    warn[0] = '\0';
    *tau0_out = tau0_in;
    /* the event that reached the end was counted in idx but not kept */
    uint64_t kept = w->have_spool ? w->n_times
                                  : w->idx - w->n_before - (w->stopped && w->idx > 0 ? 1u : 0u);
    if ((w->o.have_skip || w->o.have_start || w->o.have_end) && kept == 0) {
        char endb[48];
        if (w->o.have_end) {
            snprintf(endb, sizeof endb, "%g s", w->o.end);
        } else {
            snprintf(endb, sizeof endb, "the end");
        }
        snprintf(msg, msglen,
                 "the window [%g s, %s) holds no sample: the record runs from 0 to %.10g s "
                 "(seconds from its first sample)",
                 win_lo(w), endb, w->t_last);
        return -1;
    }
    if (w->o.have_end && w->o.end <= win_lo(w)) {
        snprintf(msg, msglen, "--end %g s is not after the window's start %g s", w->o.end,
                 win_lo(w));
        return -1;
    }
    if (w->o.have_end && !w->stopped) {
        snprintf(warn, wlen, "--end %g s is beyond the record: its last sample is at %.10g s",
                 w->o.end, w->t_last);
    }
    if (!w->have_spool) {
        return 0;
    }
    if (spool_flush(&w->times, msg, msglen) != 0) {
        return -1;
    }
    if (w->n_times < 2) {
        if (!(tau0_in > 0.0)) {
            snprintf(msg, msglen,
                     "too few time stamps (%llu) for a sample interval: give --rate HZ",
                     (unsigned long long)w->n_times);
            return -1;
        }
        return 0;
    }
    w->n_intervals = w->n_times - 1;
    uint64_t *hist = malloc(65536 * sizeof *hist);
    if (hist == NULL) {
        snprintf(msg, msglen, "out of memory (interval histogram)");
        return -1;
    }
    double a, b;
    uint64_t n = w->n_intervals;
    int rc = select_kth(w, (n - 1) / 2, hist, &a, msg, msglen);
    free(hist);
    b = a;
    if (rc == 0 && n % 2 == 0) {
        rc = next_after(w, a, (n - 1) / 2, &b, msg, msglen);
    }
    if (rc != 0) {
        return -1;
    }
    w->median_s = 0.5 * (a + b);
    w->have_time = 1;
    if (!(w->median_s > 0.0) || !isfinite(w->median_s)) {
        snprintf(msg, msglen, "the median interval of the time stamps is %g s: not a rate",
                 w->median_s);
        return -1;
    }
    if (!(tau0_in > 0.0)) {
        *tau0_out = w->median_s;
        w->rate_from_time = 1;
    } else if (fabs(w->median_s - tau0_in) > 0.01 * tau0_in && w->o.time_unit != WIN_TU_SAMPLES) {
        size_t wl = strlen(warn);
        if (wl > 0 && wl + 1 < wlen) {
            warn[wl++] = '\n'; /* after the --end warning */
            warn[wl] = '\0';
        }
        snprintf(warn + wl, wlen - wl,
                 "--rate %.10g Hz disagrees with the time stamps by %.2f %% (their median "
                 "interval is %.10g s, %.10g Hz); --rate is used",
                 1.0 / tau0_in, 100.0 * fabs(w->median_s - tau0_in) / tau0_in, w->median_s,
                 1.0 / w->median_s);
    }
    return 0;
}

int win_interval(win_t *w, double prev, double t, double tau0)
{
    double dt = t - prev;
    if (dt > WIN_GAP_FACTOR * tau0) {
        double k = floor(dt / tau0 + 0.5) - 1.0;
        uint64_t missing = k > 0.0 ? (uint64_t)k : 0u;
        w->n_gaps++;
        w->missing += missing;
        if (w->n_gaps_kept < WIN_GAPS_KEPT) {
            if (w->gaps == NULL) {
                w->gaps = malloc(WIN_GAPS_KEPT * sizeof *w->gaps);
            }
            if (w->gaps != NULL) {
                win_gap_t *g = &w->gaps[w->n_gaps_kept++];
                g->start_s = prev;
                g->length_s = dt;
                g->missing = missing;
            }
        }
        return 1;
    }
    w->jn++;
    double d = dt - w->jmean;
    w->jmean += d / (double)w->jn;
    w->jm2 += d * (dt - w->jmean);
    if (fabs(dt - tau0) > w->jmax) {
        w->jmax = fabs(dt - tau0);
    }
    return 0;
}

void win_jitter_finish(win_t *w, double tau0)
{
    w->jitter_std_rel = w->jn > 1 ? sqrt(w->jm2 / (double)(w->jn - 1)) / tau0 : 0.0;
    w->jitter_max_rel = w->jmax / tau0;
}

void win_detrend_finish(win_t *w)
{
    w->detrended = 1;
    w->slope = w->dn >= 2 && w->ctt > 0.0 ? w->ctv / w->ctt : 0.0;
    w->tmean = w->mt;
    w->intercept = w->mv - w->slope * w->mt;
}

double win_detrended(const win_t *w, double v, double t)
{
    return v - w->slope * (t - w->tmean);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

int win_taus_to_m(const double *taus, size_t n_taus, double tau0, uint64_t **m, size_t *n,
                  char *warn, size_t wlen, char *msg, size_t msglen)
{
    *m = malloc((n_taus ? n_taus : 1) * sizeof **m);
    *n = 0;
    warn[0] = '\0';
    if (*m == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    size_t wl = 0;
    for (size_t i = 0; i < n_taus; i++) {
        double r = taus[i] / tau0;
        /* time stamps give a tau0 only near the nominal interval: a tau within 1 % below it
         * is m = 1 (with the rounding warning), further below is an error */
        if (r < 0.99) {
            snprintf(msg, msglen,
                     "--tau %g s is below tau0 = %.10g s (the sample interval): the shortest "
                     "tau is tau0",
                     taus[i], tau0);
            free(*m);
            *m = NULL;
            return -1;
        }
        if (r > 1099511627776.0) {
            snprintf(msg, msglen, "--tau %g s is beyond 2^40 tau0", taus[i]);
            free(*m);
            *m = NULL;
            return -1;
        }
        uint64_t k = (uint64_t)floor(r + 0.5);
        if (fabs((double)k - r) > 1e-9 * r && wl + 1 < wlen) {
            int wr = snprintf(warn + wl, wlen - wl,
                              "--tau %g s is not a whole multiple of tau0 = %.10g s: taken as "
                              "m = %llu, tau = %.10g s\n",
                              taus[i], tau0, (unsigned long long)k, (double)k * tau0);
            wl = wr > 0 && (size_t)wr < wlen - wl ? wl + (size_t)wr : wlen - 1;
        }
        (*m)[(*n)++] = k;
    }
    qsort(*m, *n, sizeof **m, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < *n; i++) {
        if (u == 0 || (*m)[u - 1] != (*m)[i]) {
            (*m)[u++] = (*m)[i];
        }
    }
    *n = u;
    return 0;
}

void win_free(win_t *w)
{
    if (w->have_spool) {
        spool_close(&w->times);
        w->have_spool = 0;
    }
    free(w->gaps);
    w->gaps = NULL;
}
