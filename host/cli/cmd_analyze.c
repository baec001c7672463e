/* tg8a analyze: deviation tables, bias/temperature statistics and noise terms of a record (text
 * columns, raw binary samples, LMP frame captures, tg8a logs). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analyze/an_extras.h"
#include "analyze/analysis.h"
#include "analyze/anstats.h"
#include "analyze/multichan.h"
#include "base/units.h"
#include "base/util.h"
#include "cli/analyze_multi.h"
#include "cli/cli_util.h"
#include "cli/commands.h"
#include "cli/term_progress.h"
#include "report/kalibr.h"
#include "report/report.h"
#include "report/report_extras.h"
#include "report/report_input.h"
#include "report/tcomp_out.h"
#include "stats/ci.h"

static const char usage_text[] =
    "usage: tg8a analyze [FILE|-] [--rate HZ] [--format auto|text|log|lmp|lmp-cal|i16le|i32le|\n"
    "                    f32le|f64le] [--column I] [--interleave N --channel I] [--scale S]\n"
    "                    [--axis x|y|z] [--temp N] [--temp-column I] [--temp-channel I]\n"
    "                    [--temp-scale S] [--unit U] [--quantity rate|angle]\n"
    "                    [--stat adev,oadev,mdev,tdev,hdev,ohdev,totdev]\n"
    "                    [--m octave|decade|all|1,10,100] [--resolution R] [--noise]\n"
    "                    [--kalibr FILE.yaml] [--csv|--json] [--tmpdir DIR] [--ci P]\n"
    "                    [--psd] [--psd-nfft N] [--acf] [--acf-lags K] [--acf-lowpass HZ]\n"
    "                    [--plot FILE] [--plot-psd FILE] [--plot-acf FILE] [--title TEXT]\n"
    "                    [--time-column NAME|I [--time-unit s|ms|us|ns|samples]]\n"
    "                    [--delimiter auto|comma|tab|semicolon|space] [--skip S]\n"
    "                    [--start S] [--end S] [--detrend] [--tau 0.01,0.1,1]\n"
    "                    [--taus octave|decade|all] [--flags-column NAME|I]\n"
    "                    [--channels all|gx,gy,gz,ax,ay,az|NAMES|0,1,2] [--kalibr-bounds]\n"
    "                    [--rostopic T]\n"
    "                    [--comp-out FILE [--comp-format h|bin] [--comp-model M]\n"
    "                    [--comp-rate-lsb X] [--comp-temp-lsb X] [--comp-temp-offset C]\n"
    "                    [--comp-k T0,k0[,k1[,k2[,k3]]]]]\n"
    "       tg8a analyze A.log B.log ... [--channels ...] [--json] [--plot CMP.png]\n"
    "\n"
    "Allan-family deviations of a record, computed exactly from the whole record with constant\n"
    "memory (the record is spooled to an unlinked temporary file), the bias and temperature\n"
    "statistics and the noise terms, by the library's own code. FILE '-' or none: stdin.\n"
    "\n"
    "  --rate HZ        sampling rate; tau0 = 1/HZ. A ratio A/B is accepted (--rate 1/42 gives\n"
    "                   tau0 = 42 s exactly). Required unless the input records it (a tg8a log\n"
    "                   does); a --rate that differs from the log's wins, with a warning (the\n"
    "                   logger writes the rate it was told: frames do not carry one).\n"
    "  --format F       auto (default): a tg8a log by its magic, an LMP frame capture if the\n"
    "                   first 64 bytes are binary, else text. log, lmp (raw frames, 24-bit\n"
    "                   codes), lmp-cal (calibrated float frames), text, or little-endian\n"
    "                   binary samples: i16le i32le f32le f64le.\n"
    "  --column I|NAME  text: 0-based column of the value (default 0), or its name in the\n"
    "                   header line (a first line with a field that is not a number).\n"
    "  --interleave N   binary: N interleaved channels per frame (default 1; --channels N\n"
    "                   with a binary --format says the same);\n"
    "  --channel I      binary: the 0-based channel to analyse (default 0).\n"
    "  --scale S        units per input count: values are multiplied by S (default 1; LMP raw\n"
    "                   frames and logs of them: their own scale, 2^-14 deg/s per code).\n"
    "  --axis A         LMP, logs: the rate axis x, y or z (default z; a log: the axis it\n"
    "                   was recorded with, the only one a log of format 1 holds).\n"
    "  --temp N         LMP, logs: the temperature channel 0..3 (default 0; a log: the one\n"
    "                   it was recorded with, the only one a log of format 1 holds).\n"
    "  --temp-column I|NAME  text: column of the temperature (none by default).\n"
    "  --temp-channel I binary: 0-based channel of the temperature (none by default).\n"
    "                   Logs and LMP captures carry their temperature with the samples.\n"
    "  --temp-scale S   degC per temperature value (default 1; LMP raw: 2^-8 per code).\n"
    "  --unit U         the rate unit of the values after --scale (default deg/s; logs\n"
    "                   carry theirs): " UNITS_LIST ". Noise terms are in U\n"
    "                   with seconds; the table adds deg/sqrt(h), deg/h, deg/h/sqrt(h).\n"
    ;

static const char usage_opts[] =
    "  --quantity Q     rate (default): the values are rates; angle: the values are\n"
    "                   integrated (angle, phase) samples, rate = difference / tau0.\n"
    "  --stat LIST      comma-separated statistics (default oadev): adev oadev mdev tdev hdev\n"
    "                   ohdev totdev. tdev is in rate units * s, the others in rate units.\n"
    "  --m GRID         octave (default) m = 1, 2, 4, ...; decade m = 1, 2, 5, 10, 20, 50, ...;\n"
    "                   all m = 1, 2, 3, ...: each up to the largest m with at least two terms\n"
    "                   for that statistic (terms summed over segments), for records where that\n"
    "                   m is at most 16384 (oadev: up to 32769 samples; a longer record is\n"
    "                   refused: take octave, decade or a list); it costs one sweep over the\n"
    "                   record per 32 m. Or a list of m (sorted, duplicates dropped): an m\n"
    "                   with no term is printed with n_terms 0 and an empty value (null in JSON).\n"
    "  --resolution R   quantization step in the input's units after --scale (see below).\n"
    "  --noise          the table adds the noise terms Q, N (ARW), B, K (RRW), R by both methods\n"
    "                   of the library: the weighted NNLS fit and the IEEE 952 read-off of the\n"
    "                   P-phase octave Allan curve of its cascade; interval value -+ 2 u (about\n"
    "                   95 %); a term not observed is shown with its upper bound. Then the\n"
    "                   seven-term model (IEEE 952 C, survey eq. 19): Gauss-Markov terms (q_c,\n"
    "                   sigma_c, T_c) and a sinusoid (Omega_0, f_0) with intervals, the model\n"
    "                   the data supports by BIC, every model's AIC/BIC (DESIGN.md 16).\n"
    "  --kalibr FILE    writes gyroscope_noise_density (N, rad/s/sqrt(Hz)) and\n"
    "                   gyroscope_random_walk (K, rad/s^2/sqrt(Hz)) from the fit, with\n"
    "                   update_rate, in Kalibr's imu.yaml layout. An error (exit 2, no file)\n"
    "                   when N or K is not observed: the message gives the bound.\n"
    "                   With --channels: the whole imu.yaml (accelerometer and gyroscope\n"
    "                   noise density and random walk, the worst axis, per axis in comments;\n"
    "                   rostopic; update_rate).\n"
    "  --kalibr-bounds  a term not observed is written as its upper bound, with a comment.\n"
    "  --rostopic T     the rostopic of the whole imu.yaml (default /imu0).\n"
    "  --csv            CSV: statistic,m,tau_s,value,n_terms,ci_lo,ci_hi (the deviations\n"
    "                   only: --psd and --acf go to the table and JSON).\n"
    "  --json           one JSON object (n_samples, rate_hz, tau0_s, resolution, n_invalid,\n"
    "                   n_segments, quantity, confidence, statistics (rows with alpha and\n"
    "                   edf); bias {mean, std, min, max, n}; temperature {mean, std, min, max,\n"
    "                   slope, intercept, r2, slope_stderr, bins, ...} or null; noise and\n"
    "                   noise_readoff: per term null (not observed) or {value, lo, hi, unit};\n"
    "                   noise_bounds; noise_fit; noise_model; psd; autocorrelation; the\n"
    "                   contract: docs/DESIGN.md section 4.8).\n"
    "  --tmpdir DIR     where the spool files go (default $TMPDIR, else /tmp); about 12 bytes\n"
    "                   per sample (20 with a temperature), 2 fewer when every count fits int16.\n";

/* the help goes on (one string would pass C99's 4095-character minimum) */
static const char usage_spectra[] =
    "  --ci P           confidence of the intervals ci_lo..ci_hi, 0 < P < 1 (default one\n"
    "                   sigma, 0.6826895: Stable32's 0.683).\n"
    "  --psd            the rate's PSD (Welch, Hann, 50 % overlap, one-sided, units^2/Hz),\n"
    "                   log-binned, and the IEEE 952 noise terms fitted to it (table, JSON).\n"
    "  --psd-nfft N     Welch segment length, a power of two 16 .. 2^20 (default 16384, or\n"
    "                   the largest power of two <= 1/8 of the longest run); implies --psd.\n"
    "  --acf            the rate's autocorrelation (biased, exact, lags 0 .. K-1) with a\n"
    "                   first-order Gauss-Markov fit and a fit by three such processes.\n"
    "  --acf-lags K     lags computed (default 4096, or 1/4 of the longest run); implies --acf.\n"
    "                   The fits: first order (survey eq. 15), second order (eq. 16) and three\n"
    "                   processes (eq. 17), with jackknife intervals, rms, R^2 and AIC.\n"
    "  --acf-lowpass HZ zero-phase low-pass before the autocorrelation (4th-order Butterworth,\n"
    "                   forward and backward: -6 dB at HZ), below half the rate; the fits start\n"
    "                   at 3.2/HZ s, past the filter's own correlation. 8 more bytes per sample\n"
    "                   in --tmpdir. Implies --acf.\n"
    "  --plot FILE      the deviations on log-log axes with their confidence bars and the\n"
    "                   fitted noise-term lines, FILE.png or FILE.svg, by gnuplot\n"
    "                   ($TG8A_GNUPLOT, default gnuplot); written to a temporary file and\n"
    "                   renamed, so FILE is complete or untouched.\n"
    "  --plot-psd FILE  the PSD plot (implies --psd); --plot-acf FILE the autocorrelation\n"
    "                   plot (implies --acf). Axes in the record's unit, the fitted values\n"
    "                   in the legend (docs/DESIGN.md section 15).\n"
    "  --title TEXT     the plots' title (default: sensor, axis or channel, the record's\n"
    "                   length and rate, e.g. 'TG-8A z rate, 30 min at 100 Hz').\n"
    "\n";

/* the options of text inputs, time stamps, windows and taus (DESIGN.md section 13) */
static const char usage_input[] =
    "  --time-column I|NAME  text: a time stamp per line, in --time-unit (s, ms, us, ns;\n"
    "                   samples: a sample number such as tg8a dump's index, with --rate).\n"
    "                   The rate is 1 / the median interval (then --rate is optional; a --rate\n"
    "                   more than 1 % away from it warns and wins); an interval over 1.5 tau0\n"
    "                   ends a segment and is reported as a gap; time must increase (exit 2\n"
    "                   naming the line); the jitter (std and largest deviation of the\n"
    "                   intervals, relative to tau0) goes to the table and JSON.\n"
    "  --flags-column I|NAME  text: tg8a dump's flags: 1 makes the sample invalid, 2 and 4\n"
    "                   drop its temperature (so a dump reads back as its log).\n"
    "  --delimiter D    text: auto (default: ';' if the first line has one, else a tab when it\n"
    "                   has tabs and no comma, else commas and/or white space), comma, tab,\n"
    "                   semicolon, space. Fields may be quoted (\"a, b\", \"\" is a quote).\n"
    "  --skip S         drop the first S seconds (warm-up).\n"
    "  --start S, --end S  analyse only the samples at S seconds after the record's first\n"
    "                   sample or later, and before --end (times: the time column's, else\n"
    "                   sample number / rate); a window with no sample is an error.\n"
    "  --detrend        remove the least-squares line (rate against time) before the\n"
    "                   deviations; its slope and intercept are reported (rate quantity).\n"
    "  --tau LIST       taus in seconds (e.g. 0.01,0.1,1), each the nearest m = tau / tau0 (a\n"
    "                   warning says when it is not exact; more than 1 % below tau0 is an\n"
    "                   error).\n"
    "  --taus GRID      octave, decade or all: the same as --m GRID.\n"
    "\n";

static const char usage_channels[] =
    "Every channel, several records (docs/DESIGN.md section 14):\n"
    "  --channels all   the six motion channels of a log (format 2) or an LMP capture: gx gy gz\n"
    "                   (deg/s), ax ay az (g); or a list of them (t0..t3 too), or for text a\n"
    "                   list of the header's column names or 0-based columns (gx,gy,gz or\n"
    "                   0,1,2; names matched as --column's), each table and JSON entry named\n"
    "                   by its header name. One pass over the record; one table\n"
    "                   per channel, then a summary (N, B, K with intervals: deg/sqrt(h), deg/h,\n"
    "                   deg/h/sqrt(h) for rates; m/s/sqrt(h), mg, m/s^2/sqrt(h) for\n"
    "                   accelerations). JSON: {input, channels: [one single-channel object\n"
    "                   each, with its channel], summary}.\n"
    "  A.log B.log ...  several units analysed alike: one table each and one summary; JSON\n"
    "                   {records: [{input, channels}], summary}; --plot draws one overlay (one\n"
    "                   line per unit and channel). --csv, --psd and --acf take one record.\n"
    "\n";

static const char usage_comp[] =
    "  --comp-out FILE  a temperature-compensation model for the firmware (lib/tg8a_tcomp,\n"
    "                   DESIGN.md section 19) from the bias-temperature statistics: a C\n"
    "                   header with the blob and a comment (source, model, fit residual), or\n"
    "                   the blob (--comp-format h|bin; default h for a name ending in .h).\n"
    "  --comp-model M   poly1 (default: the least-squares line of all samples), poly2, poly3\n"
    "                   (weighted least squares over the bin means), table (the bin means,\n"
    "                   linear in between).\n"
    "  --comp-rate-lsb X, --comp-temp-lsb X, --comp-temp-offset C  the firmware's codes (rate\n"
    "                   units and degC per code, degC at code 0); default the record's own\n"
    "                   codes (LMP raw frames, logs, integer input).\n"
    "  --comp-k T0,K..  a scale-factor error k(T) = k0 + k1 (T - T0) + ... in ppm (default 0),\n"
    "                   compensated as the gain 1 / (1 + k).\n"
    "\n";

static const char usage_more[] =
    "Text input: one sample per line; fields separated by white space or commas (two commas\n"
    "in a row leave an empty field, a missing value; or see --delimiter), quotes allowed; a\n"
    "first line of column names is a header; '#' starts a comment; blank lines are\n"
    "skipped. nan, inf or an empty field is an invalid sample; any other token that is not a\n"
    "number is an error. An invalid sample ends a segment: no difference spans it.\n"
    "Logs and LMP captures: samples the sensor flags (saturated, failed built-in test) are\n"
    "invalid; lost frames (the sample counter), log gap markers and damaged regions end a\n"
    "segment; CRC errors and damage are reported as a warning.\n"
    "\n"
    "Numbers: every sample becomes an int32 count. Integer input (i16le, i32le, or values that\n"
    "are all integers within int32) is used as is: exact, resolution = S. Otherwise the\n"
    "resolution is the smallest power of two (in input units, times S) that keeps the counts\n"
    "within 2^30 (rate: of the first value; angle: per step), reported as automatic; a\n"
    "warning says when rounding to it could bias the result. Sums are exact integers.\n"
    "\n"
    "Bias and temperature: exact integer sums of the library's running statistics over the\n"
    "quantized counts (mean, std, min, max; the bias-temperature least-squares slope,\n"
    "intercept, r2 and the slope's standard error; bins of the bias against temperature).\n"
    "\n"
    "Confidence intervals: chi-squared limits of each deviation for its equivalent degrees of\n"
    "freedom (Greenhall & Riley 2003; totdev: NIST SP 1065), for the noise type alpha\n"
    "identified at that m (lag-1 autocorrelation with 30 points or more, else the B1 and R(n)\n"
    "ratios, as Stable32 does); the table and JSON show alpha and edf.\n"
    "\n"
    "Terms per segment of L rate samples: adev floor(L/m)-1, oadev L-2m+1, hdev floor(L/m)-2,\n"
    "ohdev L-3m+1, mdev/tdev L-3m+2, totdev L-1 for m <= L/2 (NIST SP 1065, reflected phase).\n"
    "Exit status: 0 done, 2 error (bad option, unreadable or malformed input, too few samples,\n"
    "temporary directory unwritable or full, a value that overflowed).\n";

enum {
    OPT_RATE = 256,
    OPT_FORMAT,
    OPT_COLUMN,
    OPT_CHANNELS,
    OPT_CHANNEL,
    OPT_SCALE,
    OPT_QUANTITY,
    OPT_STAT,
    OPT_M,
    OPT_RESOLUTION,
    OPT_CSV,
    OPT_JSON,
    OPT_TMPDIR,
    OPT_AXIS,
    OPT_TEMP,
    OPT_TEMP_COLUMN,
    OPT_TEMP_CHANNEL,
    OPT_TEMP_SCALE,
    OPT_UNIT,
    OPT_NOISE,
    OPT_KALIBR,
    OPT_CI,
    OPT_PSD,
    OPT_PSD_NFFT,
    OPT_ACF,
    OPT_ACF_LAGS,
    OPT_ACF_LOWPASS,
    OPT_PLOT,
    OPT_PLOT_PSD,
    OPT_PLOT_ACF,
    OPT_COMP_OUT,
    OPT_COMP,
    OPT_TITLE,
    OPT_INTERLEAVE,
    OPT_KALIBR_BOUNDS,
    OPT_ROSTOPIC,
    OPT_HELP
};

/* text inputs, time stamps, windows, taus (parse_input_opt) */
enum {
    OPT_TIME_COLUMN = 400,
    OPT_TIME_UNIT,
    OPT_DELIMITER,
    OPT_SKIP,
    OPT_START,
    OPT_END,
    OPT_DETREND,
    OPT_TAU,
    OPT_TAUS,
    OPT_FLAGS_COLUMN
};

#define fail(...) cli_fail("analyze", __VA_ARGS__)

/* A rate: a positive number, or A/B (tau0 = B/A, exactly as the user wrote it). */
static int parse_rate(const char *s, double *rate, double *tau0)
{
    const char *slash = strchr(s, '/');
    if (slash == NULL) {
        if (util_parse_double(s, rate) != 0 || !(*rate > 0.0)) {
            return -1;
        }
        *tau0 = 1.0 / *rate;
        return isfinite(*tau0) && *tau0 > 0.0 ? 0 : -1;
    }
    char num[64];
    size_t n = (size_t)(slash - s);
    if (n == 0 || n >= sizeof num) {
        return -1;
    }
    memcpy(num, s, n);
    num[n] = '\0';
    double a, b;
    if (util_parse_double(num, &a) != 0 || util_parse_double(slash + 1, &b) != 0 || !(a > 0.0) ||
        !(b > 0.0)) {
        return -1;
    }
    *rate = a / b;
    *tau0 = b / a;
    return (*rate > 0.0 && isfinite(*rate) && *tau0 > 0.0 && isfinite(*tau0)) ? 0 : -1;
}

static int parse_index(const char *s, long *out)
{
    if (*s < '0' || *s > '9') {
        return -1;
    }
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (*end != '\0' || errno == ERANGE || v < 0 || v > 1000000) {
        return -1;
    }
    *out = v;
    return 0;
}

/* The number of interleaved channels of binary input (--interleave, or --channels N with a
 * binary format): 0, or the error printed and -1. */
static int parse_interleave(const char *opt, const char *arg, long *out)
{
    if (parse_index(arg, out) != 0 || *out < 1 || *out > 1024) {
        (void)fail("%s must be a number of interleaved channels in 1..1024, not '%s'", opt, arg);
        return -1;
    }
    return 0;
}

static int parse_stats(const char *s, eng_stat_t *out, size_t *n)
{
    *n = 0;
    char buf[256];
    if (strlen(s) >= sizeof buf) {
        return fail("--stat: list too long: '%s'", s);
    }
    strcpy(buf, s);
    unsigned seen = 0;
    char *save = NULL;
    if (buf[0] == '\0' || buf[0] == ',' || buf[strlen(buf) - 1] == ',' || strstr(buf, ",,")) {
        return fail("--stat: empty name in '%s'", s);
    }
    for (char *t = strtok_r(buf, ",", &save); t != NULL; t = strtok_r(NULL, ",", &save)) {
        eng_stat_t st;
        if (eng_stat_parse(t, &st) != 0) {
            return fail("--stat: unknown statistic '%s' (known: %s)", t,
                        "adev, oadev, mdev, tdev, hdev, ohdev, totdev");
        }
        if (!(seen & ENG_BIT(st))) {
            seen |= ENG_BIT(st);
            out[(*n)++] = st;
        }
    }
    return 0;
}

/* Most taus of one --tau list. */
#define ANALYZE_TAUS_MAX 256

/* The command line of analyze, parsed. */
typedef struct {
    an_opts_t o;             /* input and analysis options */
    eng_stat_t stats[ENG_NSTATS];
    size_t n_stats;
    const char *grid_arg;    /* --m */
    double conf;             /* --ci */
    an_extras_t ex;          /* --psd, --acf, plots: the options part */
    const char *kalibr;      /* NULL: none */
    const char *title;       /* --title; NULL: plot_default_title */
    int csv, json;
    tco_opts_t comp;         /* --comp-out and its options */
    double taus[ANALYZE_TAUS_MAX]; /* --tau, s */
    size_t n_taus;
    int have_m;              /* --m or --taus given */
    /* every channel, several records (cli/analyze_multi.h) */
    int have_sel;            /* --channels all or a list */
    mc_sel_t sel;
    char **paths;            /* the inputs (argv), n_paths of them; 0: stdin */
    size_t n_paths;
    int kalibr_bounds;
    const char *rostopic;
} analyze_args_t;

/* A column by number (digits) or by the header's name. -1 for a bad number (message printed). */
static int parse_column(const char *opt, const char *arg, long *idx, const char **name)
{
    if (arg[0] == '\0' || ((arg[0] == '-' || arg[0] == '+' || (arg[0] >= '0' && arg[0] <= '9')) &&
                           strspn(arg + 1, "0123456789") != strlen(arg + 1))) {
        return fail("%s must be a 0-based column number or a column name, not '%s'", opt, arg);
    }
    if (arg[0] == '-' || arg[0] == '+' || tcol_parse_column(arg, idx, name) != 0) {
        return fail("%s must be a 0-based column number (0..1000000) or a column name, not '%s'",
                    opt, arg);
    }
    if (*name == NULL) {
        return 0;
    }
    *idx = 0;
    return 0;
}

/* A number of seconds >= 0 for --skip/--start/--end. */
static int parse_seconds(const char *opt, const char *arg, double *out)
{
    if (util_parse_double(arg, out) != 0 || !(*out >= 0.0) || !isfinite(*out)) {
        return fail("%s must be a number of seconds >= 0, not '%s'", opt, arg);
    }
    return 0;
}

/* --tau 0.01,0.1,1: positive seconds. */
static int parse_taus(const char *arg, analyze_args_t *a)
{
    char buf[4096];
    if (strlen(arg) >= sizeof buf || arg[0] == '\0' || arg[0] == ',' ||
        arg[strlen(arg) - 1] == ',' || strstr(arg, ",,") != NULL) {
        return fail("--tau: a comma-separated list of taus in seconds, not '%s'", arg);
    }
    strcpy(buf, arg);
    a->n_taus = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t != NULL; t = strtok_r(NULL, ",", &save)) {
        double v;
        if (util_parse_double(t, &v) != 0 || !(v > 0.0) || !isfinite(v)) {
            return fail("--tau: '%s' is not a positive number of seconds", t);
        }
        if (a->n_taus == ANALYZE_TAUS_MAX) {
            return fail("--tau: at most %d taus", ANALYZE_TAUS_MAX);
        }
        a->taus[a->n_taus++] = v;
    }
    return 0;
}

/* The options of section 13 (text columns by name, time column, window, detrend, taus): 0 if
 * c was one of them and is fine, 1 if c is not one of them, CLI_EXIT_ERROR for a bad value. */
static int parse_input_opt(int c, const char *arg, analyze_args_t *a)
{
    an_opts_t *op = &a->o;
    switch (c) {
    case OPT_TIME_COLUMN:
        if (parse_column("--time-column", arg, &op->src.time_column, &op->src.time_column_name) !=
            0) {
            return CLI_EXIT_ERROR;
        }
        op->src.want_time = 1;
        return 0;
    case OPT_FLAGS_COLUMN:
        if (parse_column("--flags-column", arg, &op->src.flags_column,
                         &op->src.flags_column_name) != 0) {
            return CLI_EXIT_ERROR;
        }
        op->src.want_flags = 1;
        return 0;
    case OPT_TIME_UNIT:
        if (win_unit_parse(arg, &op->win.time_unit) != 0) {
            return fail("--time-unit must be s, ms, us, ns or samples, not '%s'", arg);
        }
        return 0;
    case OPT_DELIMITER:
        if (tcol_delim_parse(arg, &op->src.delim) != 0) {
            return fail("--delimiter must be auto, comma, tab, semicolon or space, not '%s'", arg);
        }
        return 0;
    case OPT_SKIP:
        op->win.have_skip = 1;
        return parse_seconds("--skip", arg, &op->win.skip) != 0 ? CLI_EXIT_ERROR : 0;
    case OPT_START:
        op->win.have_start = 1;
        return parse_seconds("--start", arg, &op->win.start) != 0 ? CLI_EXIT_ERROR : 0;
    case OPT_END:
        op->win.have_end = 1;
        if (parse_seconds("--end", arg, &op->win.end) != 0) {
            return CLI_EXIT_ERROR;
        }
        return 0;
    case OPT_DETREND:
        op->win.detrend = 1;
        return 0;
    case OPT_TAU:
        return parse_taus(arg, a) != 0 ? CLI_EXIT_ERROR : 0;
    case OPT_TAUS:
        if (strcmp(arg, "octave") != 0 && strcmp(arg, "decade") != 0 && strcmp(arg, "all") != 0) {
            return fail("--taus must be octave, decade or all (as allantools names them), not "
                        "'%s'; taus in seconds go to --tau",
                        arg);
        }
        a->grid_arg = arg;
        a->have_m = 1;
        return 0;
    default:
        return 1;
    }
}

/* The combinations of section 13's options: CLI_RUN, or CLI_EXIT_ERROR. */
static int check_input_opts(const analyze_args_t *a)
{
    const an_opts_t *op = &a->o;
    const src_format_t fmt = op->src.format;
    if (a->n_taus > 0 && a->have_m) {
        return fail("--tau (seconds) and --m/--taus (m) exclude each other");
    }
    if (op->win.detrend && op->quantity == AN_ANGLE) {
        return fail("--detrend removes a line from the rate: it applies to --quantity rate");
    }
    if (op->win.have_end && !(op->win.end > (op->win.have_skip ? op->win.skip : 0.0) &&
                              op->win.end > (op->win.have_start ? op->win.start : 0.0))) {
        return fail("--end %g s is not after the window's start", op->win.end);
    }
    const int text = fmt == SRC_TEXT || fmt == SRC_AUTO;
    if (!text && (op->src.want_time || op->src.want_flags || op->src.delim != TCOL_AUTO ||
                  op->src.column_name != NULL || op->src.temp_column_name != NULL)) {
        return fail("--time-column, --flags-column, --delimiter and column names apply to text "
                    "input, not %s",
                    src_format_name(fmt));
    }
    if (op->win.time_unit != WIN_TU_S && !op->src.want_time) {
        return fail("--time-unit goes with --time-column");
    }
    return CLI_RUN;
}

/* --tau: the grid of m from the taus and the tau0 used (known after loading). */
static int tau_grid(const analyze_args_t *a, const an_data_t *d, an_grid_t *g)
{
    char warn[2048], msg[512];
    memset(g, 0, sizeof *g);
    g->kind = AN_GRID_LIST;
    if (win_taus_to_m(a->taus, a->n_taus, d->tau0, &g->list, &g->n, warn, sizeof warn, msg,
                      sizeof msg) != 0) {
        return fail("%s", msg);
    }
    char *save = NULL;
    for (char *w = strtok_r(warn, "\n", &save); w; w = strtok_r(NULL, "\n", &save)) {
        fprintf(stderr, "tg8a analyze: warning: %s\n", w);
    }
    return 0;
}

/* The JSON's extra members: the spectra, then the time axis (report_input.h). */
typedef struct {
    const report_spectra_t *spectra;
    const an_data_t *d;
} json_extra_t;

static void json_extra(json_t *j, const void *ctx)
{
    const json_extra_t *x = ctx;
    report_spectra_json(j, x->spectra);
    report_input_json(j, x->d);
}

/* Fills *a from the command line: CLI_RUN, or the exit status when the command ends here (0
 * after --help, CLI_EXIT_ERROR for a bad option or a bad combination). */
static int analyze_parse(int argc, char **argv, analyze_args_t *a)
{
    static const struct option longopts[] = {
        CLI_INPUT_LONGOPTS(OPT_RATE, OPT_FORMAT, OPT_COLUMN, OPT_CHANNELS, OPT_CHANNEL, OPT_SCALE,
                           OPT_AXIS, OPT_TEMP, OPT_TEMP_COLUMN, OPT_TEMP_CHANNEL, OPT_TEMP_SCALE),
        {"quantity", required_argument, NULL, OPT_QUANTITY},
        {"stat", required_argument, NULL, OPT_STAT},
        {"m", required_argument, NULL, OPT_M},
        {"resolution", required_argument, NULL, OPT_RESOLUTION},
        {"csv", no_argument, NULL, OPT_CSV},
        {"json", no_argument, NULL, OPT_JSON},
        {"tmpdir", required_argument, NULL, OPT_TMPDIR},
        {"unit", required_argument, NULL, OPT_UNIT},
        {"noise", no_argument, NULL, OPT_NOISE},
        {"kalibr", required_argument, NULL, OPT_KALIBR},
        {"ci", required_argument, NULL, OPT_CI},
        {"psd", no_argument, NULL, OPT_PSD},
        {"psd-nfft", required_argument, NULL, OPT_PSD_NFFT},
        {"acf", no_argument, NULL, OPT_ACF},
        {"acf-lags", required_argument, NULL, OPT_ACF_LAGS},
        {"acf-lowpass", required_argument, NULL, OPT_ACF_LOWPASS},
        {"plot", required_argument, NULL, OPT_PLOT},
        {"plot-psd", required_argument, NULL, OPT_PLOT_PSD},
        {"plot-acf", required_argument, NULL, OPT_PLOT_ACF},
        {"comp-out", required_argument, NULL, OPT_COMP_OUT},
        {"comp-format", required_argument, NULL, OPT_COMP},
        {"comp-model", required_argument, NULL, OPT_COMP},
        {"comp-rate-lsb", required_argument, NULL, OPT_COMP},
        {"comp-temp-lsb", required_argument, NULL, OPT_COMP},
        {"comp-temp-offset", required_argument, NULL, OPT_COMP},
        {"comp-k", required_argument, NULL, OPT_COMP},
        {"title", required_argument, NULL, OPT_TITLE},
        {"interleave", required_argument, NULL, OPT_INTERLEAVE},
        {"kalibr-bounds", no_argument, NULL, OPT_KALIBR_BOUNDS},
        {"rostopic", required_argument, NULL, OPT_ROSTOPIC},
        {"help", no_argument, NULL, OPT_HELP},
        {"time-column", required_argument, NULL, OPT_TIME_COLUMN},
        {"time-unit", required_argument, NULL, OPT_TIME_UNIT},
        {"delimiter", required_argument, NULL, OPT_DELIMITER},
        {"skip", required_argument, NULL, OPT_SKIP},
        {"start", required_argument, NULL, OPT_START},
        {"end", required_argument, NULL, OPT_END},
        {"detrend", no_argument, NULL, OPT_DETREND},
        {"tau", required_argument, NULL, OPT_TAU},
        {"taus", required_argument, NULL, OPT_TAUS},
        {"flags-column", required_argument, NULL, OPT_FLAGS_COLUMN},
        {NULL, 0, NULL, 0}};
    memset(a, 0, sizeof *a);
    an_opts_t *op = &a->o;
    op->src.format = SRC_AUTO;
    op->src.column = 0;
    op->src.temp_column = -1;
    op->src.channels = 1;
    op->src.channel = 0;
    op->src.temp_channel = -1;
    op->scale = 0.0; /* the input's own scale, else 1 */
    op->quantity = AN_RATE;
    int have_column = 0, have_channels = 0, have_channel = 0;
    int have_axis = 0, have_temp = 0;
    const char *channels_arg = NULL; /* --channels: a number (interleave) or a selection */
    a->stats[0] = ENG_OADEV;
    a->n_stats = 1;
    a->grid_arg = "octave";
    a->conf = CI_ONE_SIGMA;
    an_extras_t *exo = &a->ex;
    long num;

    cli_getopt_reset();
    int c, li = 0;
    while ((c = getopt_long(argc, argv, ":h", longopts, &li)) != -1) {
        const char *arg = optarg;
        int ir = parse_input_opt(c, arg, a);
        if (ir != 1) {
            if (ir != 0) {
                return ir;
            }
            continue;
        }
        switch (c) {
        case OPT_COMP_OUT:
            a->comp.path = arg;
            break;
        case OPT_COMP: {
            char cm[256];
            if (tco_option(&a->comp, longopts[li].name, arg, cm, sizeof cm) != 0) {
                return fail("%s", cm);
            }
            break;
        }
        case OPT_RATE:
            if (parse_rate(arg, &op->rate_hz, &op->tau0) != 0) {
                return fail("--rate must be a positive number of Hz (or A/B), not '%s'", arg);
            }
            break;
        case OPT_FORMAT:
        case OPT_AXIS:
        case OPT_TEMP:
        case OPT_SCALE:
        case OPT_TEMP_SCALE:
            if (cli_input_opt("analyze", longopts[li].name, arg, &op->src, &op->scale,
                              &op->temp_scale) != 0) {
                return CLI_EXIT_ERROR;
            }
            have_axis |= c == OPT_AXIS;
            have_temp |= c == OPT_TEMP;
            break;
        case OPT_TEMP_COLUMN:
            if (parse_column("--temp-column", arg, &op->src.temp_column,
                             &op->src.temp_column_name) != 0) {
                return CLI_EXIT_ERROR;
            }
            if (op->src.temp_column_name != NULL) {
                op->src.temp_column = 0; /* resolved at open; >= 0 marks "a temperature column" */
            }
            break;
        case OPT_TEMP_CHANNEL:
            if (parse_index(arg, &op->src.temp_channel) != 0) {
                return fail("--temp-channel must be a 0-based channel number, not '%s'", arg);
            }
            break;
        case OPT_UNIT: {
            double dpu;
            if (units_parse(arg, &dpu) != 0) {
                return fail("--unit: unknown unit '%s' (%s)", arg, UNITS_LIST);
            }
            op->unit = arg;
            break;
        }
        case OPT_NOISE:
            op->show_noise = 1;
            break;
        case OPT_KALIBR:
            a->kalibr = arg;
            break;
        case OPT_COLUMN:
            if (parse_column("--column", arg, &op->src.column, &op->src.column_name) != 0) {
                return CLI_EXIT_ERROR;
            }
            have_column = 1;
            break;
        case OPT_CHANNELS:
            channels_arg = arg; /* its meaning depends on --format: decided below */
            break;
        case OPT_INTERLEAVE:
            if (parse_interleave("--interleave", arg, &op->src.channels) != 0) {
                return CLI_EXIT_ERROR;
            }
            have_channels = 1;
            break;
        case OPT_KALIBR_BOUNDS:
            a->kalibr_bounds = 1;
            break;
        case OPT_ROSTOPIC:
            a->rostopic = arg;
            break;
        case OPT_CHANNEL:
            if (parse_index(arg, &op->src.channel) != 0) {
                return fail("--channel must be a 0-based channel number, not '%s'", arg);
            }
            have_channel = 1;
            break;
        case OPT_QUANTITY:
            if (strcmp(arg, "rate") == 0) {
                op->quantity = AN_RATE;
            } else if (strcmp(arg, "angle") == 0) {
                op->quantity = AN_ANGLE;
            } else {
                return fail("--quantity must be rate or angle, not '%s'", arg);
            }
            break;
        case OPT_STAT:
            if (parse_stats(arg, a->stats, &a->n_stats) != 0) {
                return CLI_EXIT_ERROR;
            }
            break;
        case OPT_M:
            a->grid_arg = arg;
            a->have_m = 1;
            break;
        case OPT_RESOLUTION:
            if (util_parse_double(arg, &op->resolution) != 0 || !(op->resolution > 0.0)) {
                return fail("--resolution must be a positive number, not '%s'", arg);
            }
            break;
        case OPT_CSV:
            a->csv = 1;
            break;
        case OPT_JSON:
            a->json = 1;
            break;
        case OPT_TMPDIR:
            op->tmpdir = arg;
            break;
        case OPT_PSD:
            exo->psd = 1;
            break;
        case OPT_PSD_NFFT:
            if (parse_index(arg, &num) != 0 || num < 16 || (num & (num - 1)) != 0) {
                return fail("--psd-nfft must be a power of two from 16 to 1048576, not '%s'", arg);
            }
            exo->psd_nfft = (size_t)num;
            exo->psd = 1;
            break;
        case OPT_ACF:
            exo->acf = 1;
            break;
        case OPT_ACF_LAGS:
            if (parse_index(arg, &num) != 0 || num < 2) {
                return fail("--acf-lags must be a number of lags from 2 to 1000000, not '%s'", arg);
            }
            exo->acf_lags = (size_t)num;
            exo->acf = 1;
            break;
        case OPT_ACF_LOWPASS: /* the upper limit (half the rate) is checked once the rate is known */
            if (util_parse_double(arg, &exo->acf_lowpass) != 0 || !(exo->acf_lowpass > 0.0) ||
                !isfinite(exo->acf_lowpass)) {
                return fail("--acf-lowpass must be a cutoff frequency in Hz above 0, not '%s'", arg);
            }
            exo->acf = 1;
            break;
        case OPT_PLOT:
            exo->plot = arg;
            break;
        case OPT_PLOT_PSD:
            exo->plot_psd = arg;
            exo->psd = 1;
            break;
        case OPT_PLOT_ACF:
            exo->plot_acf = arg;
            exo->acf = 1;
            break;
        case OPT_TITLE:
            a->title = arg;
            break;
        case OPT_CI:
            if (util_parse_double(arg, &a->conf) != 0 || !(a->conf > 0.0 && a->conf < 1.0)) {
                return fail("--ci must be a confidence level between 0 and 1, not '%s'", arg);
            }
            break;
        case 'h':
        case OPT_HELP:
            fputs(usage_text, stdout);
            fputs(usage_opts, stdout);
            fputs(usage_spectra, stdout);
            fputs(usage_comp, stdout);
            fputs(usage_input, stdout);
            fputs(usage_channels, stdout);
            fputs(usage_more, stdout);
            return 0;
        case ':':
            return fail("option '%s' needs a value", argv[optind - 1]);
        default:
            if (optopt != 0) {
                char opt[3] = {'-', (char)optopt, '\0'};
                return fail("unknown option '%s' (tg8a analyze --help lists them)", opt);
            }
            return fail("unknown option '%s' (tg8a analyze --help lists them)", argv[optind - 1]);
        }
    }
    a->paths = argv + optind;
    a->n_paths = (size_t)(argc - optind);
    op->path = optind < argc ? argv[optind] : NULL;
    const src_format_t cfmt = op->src.format;
    if (channels_arg != NULL) {
        /* a bare number with a binary format is the interleave count, as it always was; any
         * other value selects channels (all, names, text columns) */
        char emsg[512];
        if (cfmt >= SRC_I16LE && cfmt <= SRC_F64LE) {
            if (parse_interleave("--channels with a binary --format", channels_arg,
                                 &op->src.channels) != 0) {
                return CLI_EXIT_ERROR;
            }
            have_channels = 1;
        } else if (mc_sel_parse(channels_arg, &a->sel, emsg, sizeof emsg) != 0) {
            return fail("%s", emsg);
        } else {
            a->have_sel = 1;
        }
    }
    if (a->have_sel || a->n_paths > 1) {
        if (a->csv) {
            return fail("--csv prints one record's rows; several channels or files take the "
                        "table or --json");
        }
        if (exo->psd || exo->acf) {
            return fail("--psd, --acf and their plots take one record and one channel");
        }
    }
    if ((a->kalibr_bounds || a->rostopic != NULL) && a->kalibr == NULL) {
        return fail("--kalibr-bounds and --rostopic go with --kalibr FILE");
    }
    if (a->kalibr != NULL && a->n_paths > 1) {
        return fail("--kalibr describes one unit: give one input");
    }
    if (a->csv && a->json) {
        return fail("--csv and --json exclude each other");
    }
    if (a->csv && (op->show_noise || a->kalibr != NULL)) {
        return fail("--csv has the deviation rows only; --noise and --kalibr go with the table "
                    "or --json");
    }
    const src_format_t fmt = op->src.format;
    const int binary = fmt >= SRC_I16LE && fmt <= SRC_F64LE;
    const int framed = fmt == SRC_LOG || fmt == SRC_LMP || fmt == SRC_LMP_CAL;
    if ((have_axis || have_temp) && !(framed || fmt == SRC_AUTO)) {
        return fail("--axis/--temp apply to LMP captures and logs, not %s input",
                    src_format_name(fmt));
    }
    if (op->src.temp_column >= 0 && (binary || framed)) {
        return fail("--temp-column applies to text input (%s input: %s)", src_format_name(fmt),
                    binary ? "--temp-channel" : "the temperature comes with the samples");
    }
    if (op->src.temp_channel >= 0 && !binary) {
        return fail("--temp-channel applies to binary input (i16le, i32le, f32le, f64le), not "
                    "%s",
                    src_format_name(fmt));
    }
    if (framed && have_column) {
        return fail("--column applies to text input; %s input carries one rate per sample",
                    src_format_name(fmt));
    }
    if (!binary) {
        if (have_channels || have_channel) {
            return fail("--interleave/--channel apply to binary formats; text input takes "
                        "--column");
        }
    } else {
        if (have_column) {
            return fail("--column applies to text input; binary input (%s) takes --channels "
                        "and --channel",
                        src_format_name(op->src.format));
        }
        if (op->src.channel >= op->src.channels) {
            char x[32], y[32];
            snprintf(x, sizeof x, "%ld", op->src.channel);
            snprintf(y, sizeof y, "%ld", op->src.channels);
            return fail("--channel %s is not below --channels %s (channels count from 0)", x, y);
        }
        if (op->src.temp_channel >= op->src.channels) {
            char x[32], y[32];
            snprintf(x, sizeof x, "%ld", op->src.temp_channel);
            snprintf(y, sizeof y, "%ld", op->src.channels);
            return fail("--temp-channel %s is not below --channels %s (channels count from 0)", x,
                        y);
        }
    }
    if (a->comp.given && a->comp.path == NULL) {
        return fail("the --comp-* options go with --comp-out FILE");
    }
    char msg[1024] = "";
    if (report_extras_check(exo, msg, sizeof msg) != 0) {
        return fail("%s", msg);
    }
    return check_input_opts(a);
}

/* The option a non-finite result is blamed on: the one that scales the values, if given. */
static const char *scale_option(const an_opts_t *o, char *buf, size_t len)
{
    if (o->scale > 0.0) {
        snprintf(buf, len, "--scale %g", o->scale);
    } else if (o->resolution > 0.0) {
        snprintf(buf, len, "--resolution %g", o->resolution);
    } else {
        snprintf(buf, len, "the input's values");
    }
    return buf;
}

/*
 * Every value the outputs report must be a finite double: a scale that makes a variance, a
 * deviation, its interval, the bias or a noise term overflow would otherwise be printed as inf
 * (or null) and exit 0. Whatever the library returns for such a read-out, this catches it.
 * Returns 0, or -1 with a message naming the value and the option.
 */
int analyze_check_finite(const an_opts_t *o, const an_data_t *d, const an_result_t *r, char *msg,
                         size_t msglen)
{
    char opt[64];
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        for (size_t k = 0; k < r->n_rows[s]; k++) {
            const eng_point_t *p = &r->rows[s][k];
            if (p->status != ENG_OK) {
                continue;
            }
            /* the variance too: its square root may be finite when it is not */
            if (!isfinite(p->var) || !isfinite(p->dev) || isinf(p->ci_lo) || isinf(p->ci_hi)) {
                util_errf(msg, msglen,
                          "%s at m = %llu is beyond the range of a double (deviation %g, "
                          "variance %g): %s makes the values too large",
                          eng_stat_name(s), (unsigned long long)p->m, p->dev, p->var,
                          scale_option(o, opt, sizeof opt));
                return -1;
            }
        }
    }
    tg8a_rs_result_t rs;
    tg8a_status_t st = tg8a_rs_get(&d->rs, &rs);
    if (st == TG8A_OK || st == TG8A_E_OVERFLOW) {
        const double v[] = {rs.rate.mean, rs.rate.std, rs.rate.min, rs.rate.max};
        for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
            /* std is NaN below two samples: only an infinity is an overflow */
            if (isinf(v[i]) || (i != 1 && isnan(v[i]))) {
                util_errf(msg, msglen,
                          "the bias statistics are beyond the range of a double: %s makes the "
                          "values too large",
                          scale_option(o, opt, sizeof opt));
                return -1;
            }
        }
    }
    const an_noise_t *z = &d->noise;
    if (z->computed && z->status == TG8A_OK) {
        const tg8a_noise_result_t *m[2] = {&z->fit, &z->readoff};
        for (int i = 0; i < 2; i++) {
            for (int t = 0; t < TG8A_NOISE_TERMS; t++) {
                const tg8a_noise_est_t *e = &m[i]->term[t];
                if (e->observed && (!isfinite(e->value) || !isfinite(e->unc))) {
                    util_errf(msg, msglen,
                              "the noise term %s is beyond the range of a double: %s makes the "
                              "values too large",
                              an_noise_key[t], scale_option(o, opt, sizeof opt));
                    return -1;
                }
            }
        }
    }
    return 0;
}

/* Runs the analysis the options describe and prints it: 0, or CLI_EXIT_ERROR. */
static int analyze_run(const analyze_args_t *a)
{
    an_opts_t o = a->o;
    an_extras_t ex = a->ex;
    char msg[1024] = "";
    an_grid_t grid;
    if (an_grid_parse(a->n_taus > 0 ? "octave" : a->grid_arg, &grid, msg, sizeof msg) != 0) {
        return fail("%s", msg);
    }

    an_data_t d;
    o.progress = term_progress();
    o.rows_only = a->csv && ex.plot == NULL && a->comp.path == NULL;
    for (size_t i = 0; i < a->n_stats; i++) {
        o.rows_only &= a->stats[i] != ENG_ADEV && a->stats[i] != ENG_HDEV;
    }
    if (an_load(&o, &d, msg, sizeof msg) != 0) {
        an_grid_free(&grid);
        return fail("%s", msg);
    }
    /* the rate and scale actually used (a log's header supplies them) */
    o.rate_hz = d.rate_hz;
    o.tau0 = d.tau0;
    if (a->n_taus > 0) {
        an_grid_free(&grid);
        if (tau_grid(a, &d, &grid) != 0) {
            an_free(&d);
            return CLI_EXIT_ERROR;
        }
    }
    /* the noise terms (a fixed 0.1 s or so of fits) only where they are printed or used: the
     * table, the JSON (and the Kalibr file, which goes with them) and the deviation plot; the
     * CSV holds the rows alone */
    if (!a->csv || ex.plot != NULL) {
        an_noise(&d);
    }
    if (d.warn[0] != '\0') {
        /* one warning per line, each with the command's prefix */
        char *save = NULL;
        for (char *w = strtok_r(d.warn, "\n", &save); w; w = strtok_r(NULL, "\n", &save)) {
            fprintf(stderr, "tg8a analyze: warning: %s\n", w);
        }
    }
    an_result_t res;
    if (an_compute(&d, a->stats, a->n_stats, &grid, &res, msg, sizeof msg) != 0) {
        an_free(&d);
        an_grid_free(&grid);
        return fail("%s", msg);
    }
    if (ci_fill(&d.eng, o.quantity == AN_ANGLE, &res, a->conf, msg, sizeof msg) != 0 ||
        analyze_check_finite(&o, &d, &res, msg, sizeof msg) != 0 ||
        an_extras_compute(&ex, &d, msg, sizeof msg) != 0) {
        an_extras_free(&ex);
        an_result_free(&res);
        an_free(&d);
        an_grid_free(&grid);
        return fail("%s", msg);
    }
    if (an_quant_warning(&d, msg, sizeof msg)) {
        fprintf(stderr, "tg8a analyze: %s\n", msg);
    }
    if (a->csv) {
        report_csv(stdout, &res);
    } else if (a->json) {
        report_spectra_t spectra = report_extras_spectra(&ex, d.unit);
        json_extra_t jx = {&spectra, &d};
        report_json_with(stdout, &o, &d, &res, json_extra, &jx);
    } else {
        report_table(stdout, &o, &d, &res);
        report_extras_table(stdout, &ex, d.unit);
        report_input_table(stdout, &d);
    }
    int rc = 0;
    if (a->kalibr != NULL) {
        if (fflush(stdout) != 0) {
            rc = CLI_EXIT_ERROR;
        }
        if (kalibr_write(a->kalibr, &d, o.path, a->kalibr_bounds, msg, sizeof msg) != 0) {
            fprintf(stderr, "tg8a analyze: --kalibr: %s\n", msg);
            rc = CLI_EXIT_ERROR;
        }
    }
    if (a->comp.path != NULL && tco_write(&a->comp, &d, o.path, msg, sizeof msg) != 0) {
        fprintf(stderr, "tg8a analyze: --comp-out: %s\n", msg);
        rc = CLI_EXIT_ERROR;
    }
    for (size_t i = 0; i < res.n_stats; i++) {
        eng_stat_t s = res.stats[i];
        for (size_t j = 0; j < res.n_rows[s]; j++) {
            if (res.rows[s][j].status == ENG_OVERFLOW) {
                fprintf(stderr,
                        "tg8a analyze: %s at m = %llu: a sum would overflow; no value (use a "
                        "coarser --resolution)\n",
                        eng_stat_name(s), (unsigned long long)res.rows[s][j].m);
                rc = CLI_EXIT_ERROR;
            }
        }
    }
    if (report_extras_plots(&ex, a->title, &o, &d, &res, msg, sizeof msg) != 0) {
        fprintf(stderr, "tg8a analyze: %s\n", msg);
        rc = CLI_EXIT_ERROR;
    }
    an_extras_free(&ex);
    an_result_free(&res);
    an_free(&d);
    an_grid_free(&grid);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "tg8a analyze: cannot write the output: %s\n", strerror(errno));
        return CLI_EXIT_ERROR;
    }
    return rc;
}

int cmd_analyze(int argc, char **argv)
{
    analyze_args_t a;
    int rc = analyze_parse(argc, argv, &a);
    if (rc == CLI_RUN && (a.have_sel || a.n_paths > 1)) {
        if (a.comp.path != NULL) {
            return fail("--comp-out takes one record of one channel, not --channels or several "
                        "records");
        }
        char *stdin_path[1] = {NULL};
        amulti_t m = {&a.o, a.stats, a.n_stats, a.grid_arg, a.conf, a.have_sel ? &a.sel : NULL,
                      a.n_paths ? a.paths : stdin_path, a.n_paths ? a.n_paths : 1, a.kalibr,
                      a.kalibr_bounds, a.rostopic, a.json, a.ex.plot, a.title};
        return analyze_multi_run(&m);
    }
    return rc == CLI_RUN ? analyze_run(&a) : rc;
}
