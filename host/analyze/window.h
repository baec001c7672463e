/* The time axis of `tg8a analyze` (DESIGN.md section 13): a text record's time column (the
 * rate from the median interval, gaps, jitter, non-monotonic time), the window of the record
 * analysed (--skip, --start, --end), the least-squares line removed by --detrend, and taus given
 * in seconds (--tau). The analysis pipeline (analysis.c) calls these from its passes; nothing
 * here holds more than a fixed amount of memory and the list of the first WIN_GAPS_KEPT gaps:
 * the time stamps go to a spool file and are read back for the median and the gaps.
 */
#ifndef HOST_ANALYZE_WINDOW_H
#define HOST_ANALYZE_WINDOW_H

#include <stddef.h>
#include <stdint.h>

#include "record/source.h"
#include "record/spool.h"

typedef enum {
    WIN_TU_S = 0,
    WIN_TU_MS = 1,
    WIN_TU_US = 2,
    WIN_TU_NS = 3,
    WIN_TU_SAMPLES = 4 /* the column counts samples (tg8a dump's index): seconds = value / rate */
} win_unit_t;

/* The options (zeroed: no window, no detrend, time in seconds). */
typedef struct {
    win_unit_t time_unit;
    int have_skip, have_start, have_end;
    double skip, start, end; /* s from the record's first sample */
    int detrend;
} win_opts_t;

/* One gap of the time column: an interval over 1.5 tau0. */
typedef struct {
    double start_s;   /* time of the sample before it, s from the record's first sample */
    double length_s;  /* the interval */
    uint64_t missing; /* round(interval / tau0) - 1 */
} win_gap_t;

/** Gaps kept for the report (the count goes on beyond). */
#define WIN_GAPS_KEPT 1000u

/* An interval over this many tau0 ends a segment. */
#define WIN_GAP_FACTOR 1.5

typedef struct {
    win_opts_t o;
    /* pass 1 */
    int time_col;     /* the input has a time column */
    double factor;    /* seconds per time-column unit */
    double tau0;      /* the sample interval for index-based time (0 while unknown) */
    int have_t0, have_prev;
    int64_t t0_i;     /* the first time stamp (integer tokens: exactly) */
    double t0;
    int t0_int;
    double t_prev;    /* s from the first stamp */
    uint64_t line_prev;
    uint64_t idx;     /* samples so far, for index-based time */
    double t_last;    /* time of the last sample read, s */
    spool_t times;    /* time column: one double (s) per kept sample */
    int have_spool;
    uint64_t n_times;
    uint64_t n_before; /* samples dropped before the window */
    int stopped;      /* the end of the window was reached: the rest was not read */
    /* detrend: running means and co-moments of (t, v) over the kept valid samples (Welford) */
    uint64_t dn;
    double mt, mv, ctt, ctv;
    /* results: time column */
    int have_time;    /* the time column gave intervals */
    int rate_from_time; /* tau0 is their median (no --rate) */
    double median_s;  /* median interval */
    uint64_t n_intervals;
    uint64_t jn;      /* intervals within 1.5 tau0 (jitter) */
    double jmean, jm2, jmax; /* their mean and co-moment (s), largest |dt - tau0| */
    double jitter_std_rel, jitter_max_rel;
    uint64_t n_gaps, missing;
    win_gap_t *gaps;  /* the first WIN_GAPS_KEPT */
    size_t n_gaps_kept;
    /* results: detrend (input units and seconds; times the scale for rate units) */
    int detrended;
    double slope, intercept, tmean;
    /* what was read, for the report */
    char col_value[64], col_temp[64], col_time[64], col_flags[64];
    int header;
    tcol_delim_t delim;
} win_t;

/** \brief Parses a --time-unit (s, ms, us, ns, samples); 0 or -1. */
int win_unit_parse(const char *s, win_unit_t *out);

/** \brief The unit's name. */
const char *win_unit_name(win_unit_t u);

/**
 * \brief Starts pass 1. tau0: the sample interval when known (--rate or the input's), else 0
 *        (a time column must give it; WIN_TU_SAMPLES needs it). Returns 0 or -1 (msg).
 */
int win_begin(win_t *w, const win_opts_t *o, const src_t *src, double tau0, const char *tmpdir,
              char *msg, size_t msglen);

/** Results of win_event. */
#define WIN_KEEP 0
#define WIN_DROP 1 /* before the window */
#define WIN_STOP 2 /* after it: the rest of the input is not needed */

/**
 * \brief One event of pass 1 (sample, invalid sample or gap). Sets *t to the sample's time in s
 *        from the record's first sample. Returns WIN_KEEP, WIN_DROP, WIN_STOP, or -1 with a
 *        message (a time stamp not after the previous one, naming both lines).
 */
int win_event(win_t *w, src_event_t ev, const src_sample_t *smp, const char *name, uint64_t line,
              double *t, char *msg, size_t msglen);

/**
 * \brief n valid samples in a row of a record without a time column and without --detrend: the
 *        same as n calls of win_event(SRC_SAMPLE), in two bisections. *drop is how many at the
 *        front lie before the window, *keep how many after them lie in it. Returns WIN_STOP
 *        when the sample after those reached the window's end (it was read, the rest of the
 *        run and of the input are not needed), else WIN_KEEP.
 */
int win_run(win_t *w, uint64_t n, uint64_t *drop, uint64_t *keep);

/**
 * \brief After pass 1: checks the window kept samples (an error naming the record's length
 *        when not), and for a time column computes the median interval and, if tau0_in is 0,
 *        *tau0_out = the median; a given tau0 that disagrees by more than 1 % gets a warning.
 *        Returns 0 or -1 (msg).
 */
int win_finish(win_t *w, double tau0_in, double *tau0_out, char *warn, size_t wlen, char *msg,
               size_t msglen);

/** \brief Opens a reader of the spooled times (time column); 0 or -1. */
int win_times_open(win_t *w, spool_reader_t *rd, char *msg, size_t msglen);

/**
 * \brief The interval from prev to t (s) with tau0: returns 1 and records a gap when it is over
 *        1.5 tau0, else 0 (and it counts in the jitter).
 */
int win_interval(win_t *w, double prev, double t, double tau0);

/** \brief After the intervals: the jitter relative to tau0. */
void win_jitter_finish(win_t *w, double tau0);

/** \brief The detrend line from the sums of pass 1 (slope 0 when fewer than 2 times). */
void win_detrend_finish(win_t *w);

/** \brief A value with the line's slope removed around the mean time (the mean is kept). */
double win_detrended(const win_t *w, double v, double t);

/**
 * \brief --tau: each tau (s) to the nearest m = tau / tau0 into a sorted unique list (malloc'ed;
 *        *n its length); a tau that is not a whole m of tau0 within 1e-9 gets a line in warn.
 *        Returns 0, or -1 for a tau below tau0 (msg).
 */
int win_taus_to_m(const double *taus, size_t n_taus, double tau0, uint64_t **m, size_t *n,
                  char *warn, size_t wlen, char *msg, size_t msglen);

/** \brief Frees the spool and the gap list. */
void win_free(win_t *w);

#endif
