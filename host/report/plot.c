/* gnuplot plots; see plot.h. */
#include "report/plot.h"
#include "report/report_noise7.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analyze/anstats.h"
#include "base/units.h"
#include "report/report_stats.h"
#include "tg8a_noise.h"

/* The power-law terms: symbols, the Allan-deviation factor of sigma = k value tau^slope (IEEE 952
 * Annex C), and one colour each, the same in the deviation and the PSD plot. */
static const char term_sym[TG8A_NOISE_TERMS] = {'Q', 'N', 'B', 'K', 'R'};
static const char *const term_color[TG8A_NOISE_TERMS] = {"#9467bd", "#2ca02c", "#ff7f0e",
                                                         "#d62728", "#8c564b"};
static const double term_slope[TG8A_NOISE_TERMS] = {-1.0, -0.5, 0.0, 0.5, 1.0};

static double term_factor(int t)
{
    const double k[TG8A_NOISE_TERMS] = {sqrt(3.0), 1.0, TG8A_NOISE_B_FACTOR, 1.0 / sqrt(3.0),
                                        1.0 / sqrt(2.0)};
    return k[t];
}

static const char *unit_or_default(const plot_info_t *info)
{
    return info->unit != NULL && info->unit[0] != '\0' ? info->unit : "rate units";
}

/* A term's value in the unit the legend shows: conventional for an angular rate, else the
 * unit-based term unit. */
static double term_scale(const char *unit, int t, char *uname, size_t len)
{
    double fac = 1.0;
    const char *cu = NULL;
    if (unit == NULL || unit[0] == '\0') {
        unit = "unit";
    }
    if (report_stats_conventional(unit, (tg8a_noise_term_t)t, &fac, &cu) == 0) {
        snprintf(uname, len, "%s", cu);
        return fac;
    }
    units_term(unit, (tg8a_noise_term_t)t, uname, len);
    return 1.0;
}

/* Lengths as people say them: 45 s, 30 min, 2.8 h, 3.5 d (two figures below ten). */
static void fmt_duration(char *buf, size_t len, double s)
{
    static const struct {
        double sec;
        const char *name;
    } u[] = {{86400.0, "d"}, {3600.0, "h"}, {60.0, "min"}, {1.0, "s"}};
    size_t i = 0;
    while (i + 1 < sizeof u / sizeof u[0] && s < 2.0 * u[i].sec) {
        i++;
    }
    double v = s / u[i].sec;
    snprintf(buf, len, v < 10.0 ? "%.2g %s" : "%.0f %s", v, u[i].name);
}

void plot_default_title(char *buf, size_t len, const an_opts_t *o, const an_data_t *d)
{
    char what[96];
    char dur[32];
    switch (d->format) {
    case SRC_LMP:
    case SRC_LMP_CAL:
    case SRC_LOG:
        /* the axis read: --axis, else the one a log's header records (d->axis) */
        if (d->axis != 0) {
            snprintf(what, sizeof what, "TG-8A %c rate", d->axis);
        } else {
            snprintf(what, sizeof what, "TG-8A rate");
        }
        break;
    case SRC_TEXT:
        if (o->src.column > 0) {
            snprintf(what, sizeof what, "rate (--column %ld)", o->src.column);
        } else {
            snprintf(what, sizeof what, "rate");
        }
        break;
    default:
        if (o->src.channels > 1) {
            snprintf(what, sizeof what, "rate (--channel %ld of %ld)", o->src.channel,
                     o->src.channels);
        } else {
            snprintf(what, sizeof what, "rate");
        }
        break;
    }
    if (o->quantity == AN_ANGLE) {
        snprintf(what + strlen(what), sizeof what - strlen(what), " from the angle");
    }
    fmt_duration(dur, sizeof dur, (double)d->n_rate * d->tau0);
    int n = d->rate_hz >= 1.0 ? snprintf(buf, len, "%s, %s at %g Hz", what, dur, d->rate_hz)
                              : snprintf(buf, len, "%s, %s at tau0 = %g s", what, dur, d->tau0);
    if (n > 0 && (size_t)n < len && d->n_segments > 1) {
        snprintf(buf + n, len - (size_t)n, ", %llu segments",
                 (unsigned long long)d->n_segments);
    }
}

size_t plot_lines_from_noise(const tg8a_noise_result_t *fit, const char *unit, plot_line_t *out)
{
    size_t m = 0;
    for (int j = TG8A_NOISE_Q; j <= TG8A_NOISE_R; j++) {
        const tg8a_noise_est_t *e = &fit->term[j];
        if (!e->observed) {
            continue;
        }
        char un[64];
        double fac = term_scale(unit, j, un, sizeof un);
        double lo, hi;
        an_term_interval(e, &lo, &hi);
        snprintf(out[m].label, sizeof out[m].label, "%c = %.4g %s [%.4g, %.4g]", term_sym[j],
                 e->value * fac, un, lo * fac, hi * fac);
        out[m].term = j;
        out[m].coef = term_factor(j) * e->value;
        out[m].slope = term_slope[j];
        m++;
    }
    return m;
}

static const char *extension(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    return (dot != NULL && (slash == NULL || dot > slash)) ? dot : "";
}

int plot_check_name(const char *option, const char *path, char *msg, size_t msglen)
{
    const char *ext = extension(path);
    if (strcasecmp(ext, ".png") == 0 || strcasecmp(ext, ".svg") == 0) {
        return 0;
    }
    snprintf(msg, msglen, "%s: the file name must end in .png or .svg, not '%s'", option, path);
    return -1;
}

/* A gnuplot single-quoted string (a quote is written twice); with esc, the characters enhanced
 * text would take as markup (_ @ & ~ { }) are escaped, ^ is kept (a unit's power: m/s^2). */
static void gp_str(FILE *f, const char *s, int esc)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'') {
            fputc('\'', f);
        }
        if (esc && strchr("_@&~{}", *s) != NULL) {
            fputc('\\', f);
        }
        if (*s != '\n' && *s != '\r') {
            fputc(*s, f);
        }
    }
    fputc('\'', f);
}

/* s with enhanced-text markup escaped, for a piece of a label that has markup of its own. */
static void enh_escape(const char *s, char *buf, size_t len)
{
    size_t n = 0;
    for (; *s && n + 2 < len; s++) {
        if (strchr("_@&~{}", *s) != NULL) {
            buf[n++] = '\\';
        }
        buf[n++] = *s;
    }
    buf[n] = '\0';
}

static void gp_quote(FILE *f, const char *s)
{
    gp_str(f, s, 0);
}

/* A legend or label text that holds a unit: escaped for enhanced text. */
static void gp_text(FILE *f, const char *s)
{
    gp_str(f, s, 1);
}

/* Terminal, output and the common look. */
static void preamble(FILE *f, const char *path, const char *out, const char *title)
{
    if (strcasecmp(extension(path), ".svg") == 0) {
        fputs("set terminal svg size 1200,720 dynamic enhanced font 'Sans,12' background "
              "rgb 'white'\n",
              f);
    } else {
        fputs("if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
              "  set terminal pngcairo size 1200,720 enhanced font 'Sans,11' background rgb "
              "'white'\n"
              "} else {\n"
              "  set terminal png size 1200,720 enhanced\n"
              "}\n",
              f);
    }
    fputs("set encoding utf8\nset output ", f);
    gp_quote(f, out);
    fputs("\nset title ", f);
    gp_quote(f, title);
    fputs(" noenhanced\n"
          "set grid xtics ytics mxtics mytics lc rgb '#b4b4b4' lw 1, lc rgb '#e2e2e2' lw 1\n"
          /* outside the data: no point is ever hidden behind the legend */
          "set key outside right top vertical Left reverse noopaque nobox samplen 2.5 "
          "spacing 1.15\n"
          "set border lw 1.2\n",
          f);
    /* one per statistic: distinct, dark enough on white, none a noise term's colour */
    static const char *const colors[8] = {"#1f4e9c", "#17becf", "#e377c2", "#7f7f00",
                                          "#555555", "#000080", "#008080", "#b03060"};
    for (int i = 0; i < 8; i++) {
        fprintf(f, "set linetype %d lc rgb '%s' lw 1.5\n", i + 1, colors[i]);
    }
    fputs("set linetype cycle 8\n", f);
}

/* Runs gnuplot on the script; 0, or -1 with a message. */
static int run_gnuplot(const char *script, size_t len, char *msg, size_t msglen)
{
    const char *prog = getenv("TG8A_GNUPLOT");
    if (prog == NULL || prog[0] == '\0') {
        prog = "gnuplot";
    }
    FILE *err = tmpfile();
    int in[2];
    if (err == NULL || pipe(in) != 0) {
        snprintf(msg, msglen, "cannot start gnuplot: %s", strerror(errno));
        if (err) {
            fclose(err);
        }
        return -1;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(msg, msglen, "cannot start gnuplot: %s", strerror(errno));
        close(in[0]);
        close(in[1]);
        fclose(err);
        return -1;
    }
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(in[0], STDIN_FILENO);
        if (devnull >= 0) {
            dup2(devnull, STDOUT_FILENO);
        }
        dup2(fileno(err), STDERR_FILENO);
        close(in[0]);
        close(in[1]);
        execlp(prog, prog, (char *)NULL);
        _exit(127);
    }
    close(in[0]);
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ign, &old);
    size_t off = 0;
    while (off < len) {
        ssize_t w = write(in[1], script + off, len - off);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            break; /* gnuplot exited early: its status says why */
        }
        off += (size_t)w;
    }
    close(in[1]);
    sigaction(SIGPIPE, &old, NULL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    char first[256] = "";
    rewind(err);
    while (fgets(first, sizeof first, err) != NULL) {
        /* the last non-empty line of gnuplot's message is the reason */
        if (strspn(first, " \t\r\n") == strlen(first)) {
            continue;
        }
        if (strstr(first, "line") != NULL || strstr(first, "rror") != NULL ||
            strstr(first, "cannot") != NULL || strstr(first, "not found") != NULL) {
            break;
        }
    }
    fclose(err);
    first[strcspn(first, "\r\n")] = '\0';
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
        snprintf(msg, msglen,
                 "gnuplot is not installed or not runnable ('%s'; Debian: apt-get install "
                 "gnuplot-nox, or set TG8A_GNUPLOT)",
                 prog);
        return -1;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        snprintf(msg, msglen, "gnuplot failed (%s %d)%s%s",
                 WIFEXITED(status) ? "exit status" : "signal",
                 WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status),
                 first[0] ? ": " : "", first);
        return -1;
    }
    return 0;
}

/* Writes the plot made by body() to path through a temporary file next to it. */
typedef void (*body_t)(FILE *f, const void *ctx);

static int render(const char *path, const char *title, body_t body, const void *ctx, char *msg,
                  size_t msglen)
{
    size_t plen = strlen(path);
    char *tmp = malloc(plen + 16);
    if (tmp == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    snprintf(tmp, plen + 16, "%s.tmp-XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        snprintf(msg, msglen, "cannot write the plot %s: %s", path, strerror(errno));
        free(tmp);
        return -1;
    }
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) {
        /* keep mkstemp's 0600: the plot is still written */
    }
    close(fd);
    char *script = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&script, &len);
    int rc = -1;
    if (f == NULL) {
        snprintf(msg, msglen, "out of memory");
        goto out;
    }
    preamble(f, path, tmp, title);
    body(f, ctx);
    fputs("unset output\n", f);
    if (fclose(f) != 0) {
        snprintf(msg, msglen, "out of memory");
        goto out;
    }
    if (run_gnuplot(script, len, msg, msglen) != 0) {
        goto out;
    }
    struct stat st;
    if (stat(tmp, &st) != 0 || st.st_size == 0) {
        snprintf(msg, msglen, "gnuplot wrote nothing to %s", path);
        goto out;
    }
    if (rename(tmp, path) != 0) {
        snprintf(msg, msglen, "cannot write the plot %s: %s", path, strerror(errno));
        goto out;
    }
    rc = 0;
out:
    if (rc != 0) {
        unlink(tmp);
    }
    free(script);
    free(tmp);
    return rc;
}

/* ---- common ranges ------------------------------------------------------------------------- */

/* A log axis range around [lo, hi] (> 0): a margin of 6 % of the span (at least 0.08 decade)
 * each side, and at least one decade in all, so a tic label is always on it. */
static void log_range(double lo, double hi, double *out_lo, double *out_hi)
{
    double a = log10(lo), b = log10(hi);
    double pad = fmax(0.06 * (b - a), 0.08);
    a -= pad;
    b += pad;
    if (b - a < 1.0) {
        double c = 0.5 * (a + b);
        a = c - 0.5;
        b = c + 0.5;
    }
    *out_lo = pow(10.0, a);
    *out_hi = pow(10.0, b);
}

/* The tics of a log axis over [lo, hi]: every decade, and 2 and 5 times each decade as well
 * when the range spans less than 3 decades (else a short range shows one label or none). */
static void log_tics(FILE *f, const char *axis, double lo, double hi)
{
    fprintf(f, "set format %s '10^{%%L}'\n", axis);
    /* over 2 decades the 2x and 5x labels overlap in the narrower frames (legend beside) */
    if (log10(hi / lo) >= 2.0) {
        return;
    }
    static const int mant[3] = {1, 2, 5};
    fprintf(f, "set %stics (", axis);
    int first = 1;
    for (int k = (int)floor(log10(lo)) - 1; k <= (int)ceil(log10(hi)); k++) {
        for (int i = 0; i < 3; i++) {
            double v = mant[i] * pow(10.0, k);
            if (v < lo || v > hi) {
                continue;
            }
            if (mant[i] == 1) {
                fprintf(f, "%s'10^{%d}' %.10g", first ? "" : ", ", k, v);
            } else {
                fprintf(f, "%s'%d\xc3\x97" "10^{%d}' %.10g", first ? "" : ", ", mant[i], k, v);
            }
            first = 0;
        }
    }
    fputs(")\n", f);
}

/* The frame of a log-log plot from its data's span [xlo, xhi] x [ylo, yhi] (none: a default
 * decade): the ranges (x widened by the factor xpad, y by log_range), inside(x) true over the
 * data's x span (where the fitted lines are drawn), the tics. */
static void loglog_frame(FILE *f, double xlo, double xhi, double xpad, double ylo, double yhi)
{
    if (!(xhi > 0.0)) {
        xlo = ylo = 1.0;
        xhi = yhi = 10.0;
        /* a constant record: say so rather than leave an empty frame unexplained */
        fputs("set label 3 'no value above zero to plot (a constant record?)' at graph 0.5, "
              "graph 0.5 center\n",
              f);
    }
    double y0, y1;
    log_range(ylo, yhi, &y0, &y1);
    /* the data's own range, never a line's: lines are clipped to it */
    fprintf(f, "set logscale xy\nset xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\n", xlo / xpad,
            xhi * xpad, y0, y1);
    fprintf(f,
            "xmin_data = %.10g\nxmax_data = %.10g\n"
            "inside(x) = x >= xmin_data && x <= xmax_data\n",
            xlo, xhi);
    log_tics(f, "x", xlo / xpad, xhi * xpad);
    log_tics(f, "y", y0, y1);
}

/* ---- deviations ---------------------------------------------------------------------------- */

typedef struct {
    const plot_info_t *info;
    const an_result_t *r;
    const tg8a_noise_result_t *fit;
    const tg8a_noise7_result_t *fit7; /* NULL, or the seven-term selection (section 16) */
} dev_ctx_t;

/* The correlated and sinusoidal terms of the selected seven-term model as Allan-deviation curves
 * (IEEE 952 C.6 and C.5, as tg8a_noise_gm_avar / tg8a_noise_sin_avar), each drawn and added to
 * the model's sum. sum: the gnuplot expression of the sum of variances, extended here. */
static void dev_body_noise7(FILE *f, const tg8a_noise7_result_t *m, const char *unit, char *sum,
                            size_t sum_len)
{
    static const char *const gm_color[TG8A_NOISE_GM_MAX] = {"#8c564b", "#e377c2"};
    for (int g = 0; g < TG8A_NOISE_GM_MAX; g++) {
        const tg8a_noise_gm_t *e = &m->gm[g];
        if (!e->observed || !(e->tc > 0.0)) {
            continue;
        }
        char term[160], txt[192];
        snprintf(term, sizeof term, "gmv(x, %.12g, %.12g)", e->qc, e->tc);
        snprintf(sum + strlen(sum), sum_len - strlen(sum), " + %s", term);
        snprintf(txt, sizeof txt, "GM: \xcf\x83_c = %.4g %s, T_c = %.4g s [%.4g, %.4g]",
                 e->sigma, unit, e->tc, e->tc_lo, e->tc_hi);
        fprintf(f, ", (inside(x) ? sqrt(%s) : NaN) with lines dt 2 lw 1.8 lc rgb '%s' title ",
                term, gm_color[g]);
        gp_text(f, txt);
    }
    if (m->sin.observed && m->sin.f0 > 0.0) {
        char term[160], txt[192];
        snprintf(term, sizeof term, "sinv(x, %.12g, %.12g)", m->sin.amp, m->sin.f0);
        snprintf(sum + strlen(sum), sum_len - strlen(sum), " + %s", term);
        snprintf(txt, sizeof txt, "sine (envelope): \xce\xa9_0 = %.4g %s, f_0 = %.4g Hz [%.4g, %.4g]",
                 m->sin.amp, unit, m->sin.f0, m->sin.f0_lo, m->sin.f0_hi);
        fprintf(f, ", (inside(x) ? sqrt(%s) : NaN) with lines dt 2 lw 1.8 lc rgb '#17becf' title ",
                term);
        gp_text(f, txt);
    }
}

static const char *stat_long_name(eng_stat_t s)
{
    switch (s) {
    case ENG_ADEV:
        return "Allan deviation";
    case ENG_OADEV:
        return "overlapping Allan deviation";
    case ENG_MDEV:
        return "modified Allan deviation";
    case ENG_TDEV:
        return "time deviation";
    case ENG_HDEV:
        return "Hadamard deviation";
    case ENG_OHDEV:
        return "overlapping Hadamard deviation";
    default:
        return "total deviation";
    }
}

/* The unit of tdev: rate unit times s ("deg/s" gives "deg"). */
static void tdev_unit(const char *unit, char *buf, size_t len)
{
    size_t n = strlen(unit);
    if (n > 2 && strcmp(unit + n - 2, "/s") == 0) {
        snprintf(buf, len, "%.*s", (int)(n - 2), unit);
    } else {
        snprintf(buf, len, "%s*s", unit);
    }
}

static void dev_body(FILE *f, const void *vctx)
{
    const dev_ctx_t *c = vctx;
    const an_result_t *r = c->r;
    const char *unit = unit_or_default(c->info);
    double tmin = INFINITY, tmax = 0.0, ylo = INFINITY, yhi = 0.0;
    int has_tdev = 0, has_other = 0, has_allan = 0;
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        fprintf(f, "$%s << EOD\n", eng_stat_name(s));
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            const eng_point_t *p = &r->rows[s][j];
            if (p->status != ENG_OK || !(p->dev > 0.0) || !isfinite(p->dev)) {
                continue;
            }
            int ci = isfinite(p->ci_lo) && isfinite(p->ci_hi) && p->ci_lo > 0.0;
            double lo = ci ? p->ci_lo : p->dev, hi = ci ? p->ci_hi : p->dev;
            fprintf(f, "%.10g %.10g %.10g %.10g\n", p->tau, p->dev, lo, hi);
            tmin = fmin(tmin, p->tau);
            tmax = fmax(tmax, p->tau);
            ylo = fmin(ylo, lo);
            yhi = fmax(yhi, hi);
            if (s == ENG_TDEV) {
                has_tdev = 1;
            } else {
                has_other = 1;
            }
            has_allan |= s == ENG_ADEV || s == ENG_OADEV;
        }
        fputs("EOD\n", f);
    }
    /* the fitted terms are those of the Allan curve: drawn only beside an Allan statistic; when
     * the seven-term selection prefers a correlated or sinusoidal model, that model is drawn (its
     * power laws, its extra terms and their sum), since the five-term fit then reports terms
     * the data do not hold (section 16) */
    const tg8a_noise7_result_t *m7 =
        c->fit7 != NULL && c->fit7->selected != TG8A_NOISE7_FIVE ? c->fit7 : NULL;
    const tg8a_noise_result_t *fit = m7 != NULL ? &m7->sel : c->fit;
    plot_line_t lines[TG8A_NOISE_TERMS];
    size_t n = fit != NULL && has_allan ? plot_lines_from_noise(fit, c->info->unit, lines) : 0;
    for (size_t i = 0; i < n && ylo <= yhi; i++) {
        /* a flat term (bias instability) lies below the curve's minimum, the sum of it and the
         * others: the frame goes down to it, or its line and legend entry would show nothing */
        if (lines[i].slope == 0.0 && lines[i].coef > 0.0 && isfinite(lines[i].coef)) {
            ylo = fmin(ylo, lines[i].coef);
        }
    }
    loglog_frame(f, tmin, tmax, 1.4, ylo, yhi);
    fputs("set xlabel 'averaging time {/Symbol t} (s)'\n", f);
    char tu[64], yl[192];
    tdev_unit(unit, tu, sizeof tu);
    if (has_tdev && has_other) {
        snprintf(yl, sizeof yl, "deviation (%s; tdev: %s)", unit, tu);
    } else if (has_tdev) {
        snprintf(yl, sizeof yl, "time deviation (%s)", tu);
    } else if (r->n_stats == 1) {
        snprintf(yl, sizeof yl, "%s (%s)", stat_long_name(r->stats[0]), unit);
    } else {
        snprintf(yl, sizeof yl, "deviation (%s)", unit);
    }
    fputs("set ylabel ", f);
    gp_text(f, yl);
    fputc('\n', f);
    if (r->conf > 0.0) {
        fprintf(f, "set key title 'bars: %.4g %% confidence' left\n", 100.0 * r->conf);
    }
    /* the Allan variances of a Gauss-Markov term and of a sinusoid (IEEE 952 C.6, C.5) */
    /* the Allan variances of a Gauss-Markov term and of a sinusoid (IEEE 952 C.6, C.5); the
     * sinusoid's is exact up to its first peak (u = pi f tau = 1.1656, deviation 0.7246 Omega_0)
     * and its upper envelope Omega_0 / u after it: the exact curve's nulls at every tau = k / f
     * would fill the plot with spikes that no octave point samples */
    fputs("gmv(x, q, T) = (q*T)**2/x*(1 - T/(2*x)*(3 - 4*exp(-x/T) + exp(-2*x/T)))\n"
          "sinu(u, a) = u <= 1.1656 ? a**2*(sin(u)**2/u)**2 : "
          "(1/u < 0.7246 ? (a/u)**2 : (0.7246*a)**2)\n"
          "sinv(x, a, f) = sinu(pi*f*x, a)\n",
          f);
    fputs("set bars small\nset samples 400\nplot ", f);
    for (size_t i = 0; i < r->n_stats; i++) {
        const char *name = eng_stat_name(r->stats[i]);
        fprintf(f,
                "%s$%s using 1:2:3:4 with yerrorbars lt %zu pt 7 ps 0.9 lw 1.3 title '%s', "
                "$%s using 1:2 with lines lt %zu lw 1.5 notitle",
                i == 0 ? "" : ", ", name, i + 1, name, name, i + 1);
    }
    if (r->n_stats == 0) {
        fputs("NaN notitle", f);
    }
    if (fit != NULL && has_allan) {
        char sum[1024] = "0";
        for (size_t i = 0; i < n; i++) {
            snprintf(sum + strlen(sum), sizeof sum - strlen(sum), " + (%.12g * x**(%.6g))**2",
                     lines[i].coef, lines[i].slope);
        }
        if (m7 != NULL) {
            fprintf(f,
                    ", keyentry with lines lt nodraw title 'model selected by BIC (%s), value "
                    "[\xc2\xb1" "%gu]:'",
                    report_noise7_model_name(m7->selected), AN_NOISE_K);
        } else if (n > 0) {
            fprintf(f,
                    ", keyentry with lines lt nodraw title 'noise terms fitted to oadev, value "
                    "[\xc2\xb1" "%gu]:'",
                    AN_NOISE_K);
        } else {
            fputs(", keyentry with lines lt nodraw title 'noise terms fitted to oadev: none "
                  "observed'",
                  f);
        }
        if (m7 != NULL) {
            dev_body_noise7(f, m7, unit, sum, sizeof sum);
        }
        if (strcmp(sum, "0") != 0) {
            fprintf(f, ", (inside(x) ? sqrt(%s) : NaN) with lines lw 2.2 lc rgb '#202020' title "
                       "'sum of the fitted terms'",
                    sum);
        }
        for (size_t i = 0; i < n; i++) {
            fprintf(f, ", (inside(x) ? %.12g * x**(%.6g) : NaN) with lines dt 2 lw 1.8 lc rgb '%s' "
                    "title ",
                    lines[i].coef, lines[i].slope, term_color[lines[i].term]);
            gp_text(f, lines[i].label);
        }
        /* the others as text: their bounds are no measurement, so no line */
        int heading = 0;
        for (int j = TG8A_NOISE_Q; j <= TG8A_NOISE_R; j++) {
            const tg8a_noise_est_t *e = &fit->term[j];
            if (e->observed) {
                continue;
            }
            if (!heading) {
                fputs(", keyentry with lines lt nodraw title 'not observed, upper bounds:'", f);
                heading = 1;
            }
            char un[64], txt[160];
            double fac = term_scale(c->info->unit, j, un, sizeof un);
            if (isfinite(e->bound)) {
                snprintf(txt, sizeof txt, "%c < %.4g %s", term_sym[j], e->bound * fac, un);
            } else {
                snprintf(txt, sizeof txt, "%c: no bound", term_sym[j]);
            }
            fputs(", keyentry with lines lt nodraw title ", f);
            gp_text(f, txt);
        }
    }
    fputc('\n', f);
}

int plot_deviation(const char *path, const plot_info_t *info, const an_result_t *r,
                   const tg8a_noise_result_t *fit, const tg8a_noise7_result_t *fit7, char *msg,
                   size_t msglen)
{
    dev_ctx_t c = {info, r, fit, fit7};
    return render(path, info->title, dev_body, &c, msg, msglen);
}

/* ---- PSD ----------------------------------------------------------------------------------- */

typedef struct {
    const plot_info_t *info;
    const psd_result_t *p;
} psd_ctx_t;

static void psd_body(FILE *f, const void *vctx)
{
    const psd_ctx_t *cx = vctx;
    const psd_result_t *p = cx->p;
    const char *unit = unit_or_default(cx->info);
    double flo = INFINITY, fhi = 0.0, ylo = INFINITY, yhi = 0.0;
    fputs("$full << EOD\n", f);
    for (size_t k = 1; k <= p->nfft / 2; k++) {
        if (p->psd[k] > 0.0 && isfinite(p->psd[k])) {
            double fk = (double)k * p->fs / (double)p->nfft;
            fprintf(f, "%.10g %.10g\n", fk, p->psd[k]);
            flo = fmin(flo, fk);
            fhi = fmax(fhi, fk);
            ylo = fmin(ylo, p->psd[k]);
            yhi = fmax(yhi, p->psd[k]);
        }
    }
    fputs("EOD\n$bins << EOD\n", f);
    for (size_t i = 0; i < p->n_bins; i++) {
        if (p->bin_v[i] > 0.0) {
            fprintf(f, "%.10g %.10g\n", p->bin_f[i], p->bin_v[i]);
        }
    }
    fputs("EOD\n", f);
    loglog_frame(f, flo, fhi, 1.1, ylo, yhi);
    const double *c = p->terms.coef;
    fprintf(f, "model(x) = %.12g*x**2 + %.12g + %.12g/x + %.12g/x**2 + %.12g/x**3\n", c[0], c[1],
            c[2], c[3], c[4]);
    char yl[128];
    snprintf(yl, sizeof yl, "one-sided PSD of the rate ((%s)^2/Hz)", unit);
    fputs("set xlabel 'frequency (Hz)'\nset ylabel ", f);
    gp_text(f, yl);
    fputs("\nset samples 400\n", f);
    fprintf(f,
            "plot $full with lines lc rgb '#c4c4c4' lw 1 title 'Welch, Hann, nfft %zu, %llu "
            "windows', $bins with points pt 7 ps 0.9 lc rgb '#1f4e9c' title 'log bins (10 per "
            "decade)'",
            p->nfft, (unsigned long long)p->n_windows);
    int any = 0;
    for (int j = 0; j < PSD_NTERMS; j++) {
        any |= p->terms.observed[j];
    }
    if (any) {
        fprintf(f,
                ", (inside(x) ? model(x) : NaN) with lines lw 2.2 lc rgb '#202020' title 'IEEE "
                "952 fit (%.3g to %.3g Hz): sum'",
                p->terms.f_lo, p->terms.f_hi);
        static const char *const pw[PSD_NTERMS] = {"x**2", "1", "1/x", "1/x**2", "1/x**3"};
        char missing[96] = "";
        for (int j = 0; j < PSD_NTERMS; j++) {
            char un[64], txt[160];
            double fac = term_scale(cx->info->unit, j, un, sizeof un);
            if (!p->terms.observed[j]) {
                snprintf(missing + strlen(missing), sizeof missing - strlen(missing), "%s%c",
                         missing[0] ? ", " : "", term_sym[j]);
                continue;
            }
            snprintf(txt, sizeof txt, "%c = %.4g %s", term_sym[j], p->terms.value[j] * fac, un);
            fprintf(f, ", (inside(x) ? %.12g*%s : NaN) with lines dt 2 lw 1.8 lc rgb '%s' title ",
                    c[j], pw[j], term_color[j]);
            gp_text(f, txt);
        }
        if (missing[0]) {
            fprintf(f, ", keyentry with lines lt nodraw title 'not observed: %s'", missing);
        }
    } else {
        fputs(", keyentry with lines lt nodraw title 'IEEE 952 fit: no term observed'", f);
    }
    fputc('\n', f);
}

int plot_psd(const char *path, const plot_info_t *info, const psd_result_t *p, char *msg,
             size_t msglen)
{
    psd_ctx_t c = {info, p};
    return render(path, info->title, psd_body, &c, msg, msglen);
}

/* ---- autocorrelation ----------------------------------------------------------------------- */

/* One fitted model of the autocorrelation as the plot draws it. */
typedef struct {
    char label[192];  /* legend (enhanced text) */
    char expr[512];   /* R(x)/R(0) in gnuplot syntax, x the lag in s */
    double tc[4];     /* its time constants, s */
    size_t n_tc;
    int at_limit;     /* a time constant at the top of the fit's search range */
} acf_curve_t;

/* Fills *c from the result; 0 when the result holds no such fit. s0: R(0), the normalisation. */
typedef int (*acf_curve_fn)(const acf_result_t *a, double s0, const char *unit, acf_curve_t *c);

static int curve_gm1(const acf_result_t *a, double s0, const char *unit, acf_curve_t *c)
{
    if (!(a->gm.sigma > 0.0) || !(a->gm.tc > 0.0)) {
        return 0;
    }
    snprintf(c->expr, sizeof c->expr, "%.12g*exp(-x/%.12g)", a->gm.sigma * a->gm.sigma / s0,
             a->gm.tc);
    snprintf(c->label, sizeof c->label,
             "first-order GM (eq. 15): T_c = %.4g s, {/Symbol s} = %.4g %s", a->gm.tc,
             a->gm.sigma, unit);
    c->tc[0] = a->gm.tc;
    c->n_tc = 1;
    c->at_limit = a->gm_at_limit;
    return 1;
}

/* eq. 16 through sinc, as acf_gm2_shape: continuous at omega = 0 (critically damped) */
static int curve_gm2(const acf_result_t *a, double s0, const char *unit, acf_curve_t *c)
{
    if (!(a->gm2.sigma > 0.0) || !(a->gm2.beta > 0.0)) {
        return 0;
    }
    snprintf(c->expr, sizeof c->expr,
             "%.12g*exp(-%.12g*x)*(cos(%.12g*x) + %.12g*x*(abs(%.12g*x) < 1e-4 ? "
             "1 - (%.12g*x)**2/6 : sin(%.12g*x)/(%.12g*x)))",
             a->gm2.sigma * a->gm2.sigma / s0, a->gm2.beta, a->gm2.omega, a->gm2.beta,
             a->gm2.omega, a->gm2.omega, a->gm2.omega, a->gm2.omega);
    snprintf(c->label, sizeof c->label,
             "second-order GM (eq. 16): {/Symbol b} = %.4g 1/s, {/Symbol w} = %.4g rad/s, "
             "{/Symbol s} = %.4g %s",
             a->gm2.beta, a->gm2.omega, a->gm2.sigma, unit);
    c->tc[0] = 1.0 / a->gm2.beta; /* the envelope's time constant */
    c->n_tc = 1;
    return 1;
}

static int curve_gm3(const acf_result_t *a, double s0, const char *unit, acf_curve_t *c)
{
    (void)unit;
    size_t n = 0, off = 0, loff = 0;
    loff += (size_t)snprintf(c->label, sizeof c->label, "three GM processes (eq. 17): T =");
    for (int i = 0; i < 3; i++) {
        if (!(a->gm3[i].sigma > 0.0) || off >= sizeof c->expr) {
            continue;
        }
        off += (size_t)snprintf(c->expr + off, sizeof c->expr - off, "%s%.12g*exp(-x/%.12g)",
                                n ? " + " : "", a->gm3[i].sigma * a->gm3[i].sigma / s0,
                                a->gm3[i].tc);
        if (loff < sizeof c->label) {
            loff += (size_t)snprintf(c->label + loff, sizeof c->label - loff, "%s %.4g",
                                     n ? "," : "", a->gm3[i].tc);
        }
        c->tc[n++] = a->gm3[i].tc;
    }
    if (n == 0 || off >= sizeof c->expr) {
        return 0;
    }
    if (loff < sizeof c->label) {
        snprintf(c->label + loff, sizeof c->label - loff, " s");
    }
    c->n_tc = n;
    /* the largest time constant the search allows: 64 K tau0 (stats/acf.h) */
    c->at_limit = c->tc[n - 1] >= 0.999 * 64.0 * (double)a->n_lags * a->tau0;
    return 1;
}

/* The fitted models drawn, in order; a new fit of stats/acf.h is one more entry. */
static const struct {
    acf_curve_fn fill;
    const char *color;
    const char *style;
} acf_curves[] = {
    {curve_gm1, "#d62728", "lw 2"},
    {curve_gm2, "#ff7f0e", "lw 2 dt 4"},
    {curve_gm3, "#2ca02c", "lw 2 dt 2"},
};

#define ACF_NCURVES (sizeof acf_curves / sizeof acf_curves[0])

typedef struct {
    const plot_info_t *info;
    const acf_result_t *a;
} acf_ctx_t;

static void acf_body(FILE *f, const void *vctx)
{
    const acf_ctx_t *cx = vctx;
    const acf_result_t *a = cx->a;
    char unit[64];
    enh_escape(unit_or_default(cx->info), unit, sizeof unit);
    double r0 = a->r[0];
    double s0 = r0 > 0.0 ? r0 : 1.0;
    double lag_max = (double)a->fit_k[a->n_fit - 1] * a->tau0;

    acf_curve_t cv[ACF_NCURVES];
    int have[ACF_NCURVES];
    double tc_max = 0.0;
    int beyond = 0, tc_at_limit = 0;
    for (size_t i = 0; i < ACF_NCURVES; i++) {
        memset(&cv[i], 0, sizeof cv[i]);
        have[i] = acf_curves[i].fill(a, s0, unit, &cv[i]);
        for (size_t j = 0; have[i] && j < cv[i].n_tc; j++) {
            tc_max = fmax(tc_max, cv[i].tc[j]);
        }
        tc_at_limit |= have[i] && cv[i].at_limit;
    }
    beyond |= tc_at_limit;
    beyond |= tc_max > lag_max;
    /* lags up to three time constants (where a first-order process has decayed to 5 %), at
     * least 20 lags, at most those computed */
    double xmax = fmin(lag_max, fmax(3.0 * tc_max, 20.0 * a->tau0));
    double band = cx->info->n_samples > 0 ? 1.96 / sqrt((double)cx->info->n_samples) : 0.0;
    double ylo = -band, yhi = band;
    fputs("$acf << EOD\n", f);
    for (size_t i = 0; i < a->n_fit; i++) {
        double x = (double)a->fit_k[i] * a->tau0;
        double y = r0 > 0.0 ? a->r[a->fit_k[i]] / r0 : 0.0;
        fprintf(f, "%.10g %.10g\n", x, y);
        if (x <= xmax) {
            ylo = fmin(ylo, y);
            yhi = fmax(yhi, y);
        }
    }
    fputs("EOD\n", f);
    double pad = 0.08 * fmax(yhi - ylo, 1e-12);
    fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\n", a->tau0 * 0.8,
            xmax * 1.05, ylo - pad, yhi + pad);
    log_tics(f, "x", a->tau0 * 0.8, xmax * 1.05);
    fputs("set logscale x\n"
          "set xlabel 'lag {/Symbol t} (s)'\nset ylabel 'autocorrelation R({/Symbol t}) / R(0)'\n"
          "set samples 500\nset xzeroaxis lt -1 lw 0.8\n",
          f);
    char kt[160];
    snprintf(kt, sizeof kt, "R(0) = %.4g (%s)^2", r0, unit);
    fputs("set key title ", f);
    gp_quote(f, kt);
    fputs(" left\n", f);
    /* each time constant as a dotted line in its model's colour, where the lags reach it */
    int arrow = 1;
    for (size_t i = 0; i < ACF_NCURVES; i++) {
        for (size_t j = 0; have[i] && j < cv[i].n_tc; j++) {
            if (cv[i].tc[j] >= a->tau0 && cv[i].tc[j] <= xmax * 1.05) {
                fprintf(f,
                        "set arrow %d from %.10g, graph 0 to %.10g, graph 1 nohead dt 3 lw 1.2 "
                        "lc rgb '%s' back\n",
                        arrow++, cv[i].tc[j], cv[i].tc[j], acf_curves[i].color);
            }
        }
    }
    if (a->lowpass_hz > 0.0 && a->n_fit > a->fit_from) {
        /* after a low-pass the fits start past the filter's own correlation (stats/lowpass) */
        double fz = (double)a->fit_k[a->fit_from] * a->tau0;
        fprintf(f,
                "set arrow %d from %.10g, graph 0 to %.10g, graph 1 nohead dt 3 lc rgb "
                "'#555555' back\nset label 3 'low-pass %.4g Hz: fits from 3.2/f_c = %.3g s' at "
                "%.10g, graph 0.05 offset 0.5, 0\n",
                arrow++, fz, fz, a->lowpass_hz, fz, fz);
    }
    if (beyond) {
        fprintf(f,
                "set bmargin 7\nset label 1 'note: a fitted time constant (%.4g s%s) lies beyond "
                "the %.4g s of lags computed:' at screen 0.02, screen 0.055 left\n"
                "set label 2 'more lags (--acf-lags) or a longer record would show it.' at screen "
                "0.02, screen 0.025 left\n",
                tc_max, tc_at_limit ? ", at the top of the search range" : "", lag_max);
    }
    if (band > 0.0) {
        fprintf(f,
                "plot '+' using 1:(-%.10g):(%.10g) with filledcurves fc rgb '#dce6f2' fs solid "
                "1.0 noborder title '\xc2\xb1" "1.96/\xe2\x88\x9a"
                "n, n = %llu: white noise, 95 %%', ",
                band, band, (unsigned long long)cx->info->n_samples);
    } else {
        fputs("plot ", f);
    }
    fputs("$acf with points pt 7 ps 0.7 lc rgb '#1f4e9c' title 'R({/Symbol t})/R(0)'", f);
    for (size_t i = 0; i < ACF_NCURVES; i++) {
        if (!have[i]) {
            continue;
        }
        fprintf(f, ", %s with lines %s lc rgb '%s' title ", cv[i].expr, acf_curves[i].style,
                acf_curves[i].color);
        gp_quote(f, cv[i].label);
    }
    fputc('\n', f);
}

int plot_acf(const char *path, const plot_info_t *info, const acf_result_t *a, char *msg,
             size_t msglen)
{
    if (a->n_fit == 0) {
        snprintf(msg, msglen, "--plot-acf: no lags to plot");
        return -1;
    }
    acf_ctx_t c = {info, a};
    return render(path, info->title, acf_body, &c, msg, msglen);
}

int plot_render(const char *path, const char *title, plot_body_t body, const void *ctx,
                char *msg, size_t msglen)
{
    return render(path, title, body, ctx, msg, msglen);
}

void plot_quote(FILE *f, const char *s)
{
    gp_quote(f, s);
}
