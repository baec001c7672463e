/* The analysis pipeline behind `tg8a analyze`: reads a record from a source, turns it into exact
 * int32 rate counts, and computes the deviations on the requested grids of m.
 *
 * An integer record (i16le, i32le, LMP raw frames, logs of them) analysed as a rate without
 * --resolution, --detrend or a time column is its own counts: ONE pass reads it (i16le/i32le a
 * block of frames at a time) straight into the library's octave cascade (tg8a_oct_t: adev and
 * hdev at m = 2^k, the code the MCU runs), its running statistics and the engine (engine.h:
 * every statistic at any m, exactly, from its own count spool), through feed.h's blocks.
 * Every other record takes two passes: pass 1 reads the input once and spools the valid values
 * (double) to an unlinked temporary file, with the segment structure (invalid samples and gaps
 * end a segment) in memory, while it tracks what the resolution needs; pass 2 quantizes the
 * spooled values to counts and feeds them the same way. Both give the same bytes for the same
 * counts (tests/test_cli_ingest.sh).
 *
 * The time axis (window.h, DESIGN.md section 13) acts between the two: pass 1 drops what lies
 * outside the window and spools a time column's stamps and the detrend sums; after it the median
 * interval gives tau0, intervals over 1.5 tau0 split the segments, and --detrend's residuals
 * replace the values (one more read of the spool for their range).
 *
 * The count model:
 *   - integer input (i16le, i32le, or text/float values that are all integers within int32; for
 *     the angle quantity: integers whose steps fit int32): the counts are the raw values
 *     (angle: their differences), resolution = --scale, exact;
 *   - otherwise, rate: counts c = round((v - v_ref) / r), v_ref the first valid value, r the
 *     smallest power of two (in input units, before --scale) with max|v - v_ref| / r <= 2^30;
 *   - otherwise, angle: phase q_i = round((v_i - v_0) / r) in int64, r the smallest power of two
 *     with max|v_{i+1} - v_i| / r <= 2^30 (within segments), rate counts c_i = q_{i+1} - q_i;
 *   - --resolution R (in input units after --scale) replaces the automatic r.
 * The reported resolution is in the input quantity's units (after --scale) per count; the rate
 * counts are worth resolution (rate) or resolution / tau0 (angle) rate units each.
 */
#ifndef HOST_ANALYZE_ANALYSIS_H
#define HOST_ANALYZE_ANALYSIS_H

#include <stddef.h>
#include <stdint.h>

#include "analyze/window.h"
#include "stats/engine.h"
#include "record/source.h"
#include "tg8a_noise.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"

typedef enum { AN_RATE = 0, AN_ANGLE = 1 } an_quantity_t;

typedef enum {
    AN_RES_EXACT = 0, /* integer input: counts are the raw values */
    AN_RES_AUTO = 1,  /* a power of two chosen from the data */
    AN_RES_GIVEN = 2  /* --resolution */
} an_res_mode_t;

typedef struct {
    const char *path;  /* NULL or "-": standard input */
    src_opts_t src;
    double rate_hz;    /* 0: the rate the input records (a log's header); required otherwise */
    double tau0;       /* 1 / rate_hz, s */
    double scale;      /* units per input count (--scale); 0: the input's own scale, else 1 */
    an_quantity_t quantity;
    double resolution; /* 0: automatic */
    const char *tmpdir; /* NULL: $TMPDIR or /tmp */
    double temp_scale; /* degC per temperature value (--temp-scale); 0: the input's, else 1 */
    const char *unit;  /* rate unit (--unit); NULL: the input's (logs), else deg/s */
    int show_noise;    /* the table shows the noise terms (--noise) */
    progress_t progress; /* where the passes report (zeroed: nowhere) */
    win_opts_t win;    /* time column unit, window, detrend (window.h) */
    int rows_only;     /* only the engine's rows are wanted (a CSV without adev or hdev, which
                          the library's cascade gives, no plot, no --comp-out): an integer
                          record then feeds the engine alone, not the cascade and the running
                          statistics, whose results nothing would print */
} an_opts_t;

/** Noise terms of the library's octave curve (anstats.h computes them). */
typedef struct {
    int computed;         /* an_noise() ran */
    tg8a_status_t status; /* TG8A_OK, or why there are no terms (TG8A_E_NODATA: no point) */
    size_t n_points;      /* points of the curve */
    tg8a_noise_point_t pts[TG8A_OCT_LEVELS];
    tg8a_noise_result_t fit;     /* weighted NNLS fit (the contract's `noise`) */
    tg8a_noise_result_t readoff; /* IEEE 952 slope read-off */
    tg8a_noise7_result_t fit7;   /* the seven-term models and the one selected (`noise_model`) */
} an_noise_t;

typedef struct {
    uint64_t n_values;   /* valid input values (rate samples, or phase points for angle) */
    uint64_t n_invalid;  /* invalid input samples */
    uint64_t n_gaps;     /* gaps reported by the source */
    uint64_t n_temp;     /* samples with a temperature reading (for the temperature statistics) */
    uint64_t n_rate;     /* rate samples analysed */
    uint64_t n_segments; /* segments with at least one rate sample */
    double resolution;   /* input-quantity units per count */
    an_res_mode_t res_mode;
    double rate_scale;   /* rate units per rate count */
    double offset;       /* rate units removed before quantization (rate quantity), for bias */
    eng_t eng;
    tg8a_oct_t oct;
    int have_eng;
    char warn[1024];     /* warnings for stderr, one per line */
    /* what the input said and what was taken from it */
    double rate_hz;      /* the rate used: --rate, else the input's */
    double tau0;         /* 1 / rate_hz (--rate A/B: exactly B/A) */
    int rate_from_input; /* the rate came from the input (a log's header) */
    double scale;        /* units per input value used: --scale, else the input's, else 1 */
    int scale_from_input;
    src_format_t format; /* the format read (auto resolved) */
    char unit[32];       /* the rate unit */
    char axis;           /* the rate axis the input says it read ('x' 'y' 'z'), 0 if none */
    uint64_t n_missing;  /* samples missing in the gaps, as far as the input tells */
    int have_stream_stats;
    stream_stats_t stream_stats; /* logs and LMP captures: decoder and reader counters */
    /* running statistics of the analysed rate counts and their temperatures (library) */
    tg8a_rs_t rs;
    int have_temp;       /* a temperature was asked for or the input carries one */
    double temp_scale;   /* degC per temperature value used */
    double temp_resolution; /* degC per temperature count */
    an_res_mode_t temp_res_mode;
    an_noise_t noise;    /* filled by an_noise() (anstats.h) */
    win_t win;           /* time column, window and detrend results (window.h) */
} an_data_t;

/** \brief Loads the record (one pass or two, see above). Returns 0, or -1 with a message (the
 *         data is freed then). */
int an_load(const an_opts_t *o, an_data_t *d, char *msg, size_t msglen);

/** \brief Frees what an_load built. */
void an_free(an_data_t *d);

typedef enum { AN_GRID_OCTAVE = 0, AN_GRID_DECADE = 1, AN_GRID_ALL = 2, AN_GRID_LIST = 3 } an_grid_kind_t;

typedef struct {
    an_grid_kind_t kind;
    uint64_t *list; /* AN_GRID_LIST: sorted, unique */
    size_t n;
} an_grid_t;

/** \brief Largest m a --m list accepts. */
#define AN_M_MAX ((uint64_t)1 << 40)

/** \brief Parses --m (octave, decade, all, or a comma list of positive integers). */
int an_grid_parse(const char *s, an_grid_t *g, char *msg, size_t msglen);

void an_grid_free(an_grid_t *g);

/**
 * \brief The m values of one statistic: octave 1, 2, 4, ...; decade 1, 2, 5, 10, 20, 50, ...;
 *        all 1, 2, 3, ...: each up to the largest m with at least two terms; a list as given.
 * \return the count (*out malloc'ed, may be NULL when 0), or (size_t)-1 when out of memory.
 */
size_t an_grid_values(const an_grid_t *g, const eng_t *e, eng_stat_t s, uint64_t **out);

/** Results: per requested statistic, its rows in increasing m (stats/engine.h). */
typedef eng_rows_t an_result_t;

/**
 * \brief Computes the statistics (in the order given) on the grid. adev and hdev at m = 2^k
 *        (k < TG8A_OCT_LEVELS) come from the library, everything else from the engine, one pass
 *        per m for all statistics that need it. Returns 0, or -1 with a message.
 */
int an_compute(an_data_t *d, const eng_stat_t *stats, size_t n_stats, const an_grid_t *g,
               an_result_t *r, char *msg, size_t msglen);

void an_result_free(an_result_t *r);

/**
 * \brief The quantization warning: when the tool rounded values to counts and the rounding noise
 *        r/sqrt(12) exceeds 1e-4 of the tau0 deviation. Returns 1 and fills buf, or 0.
 */
int an_quant_warning(const an_data_t *d, char *buf, size_t len);

#endif
