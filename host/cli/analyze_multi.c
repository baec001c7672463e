/* tg8a analyze over several channels and files; see analyze_multi.h. */
#include "cli/analyze_multi.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analyze/anstats.h"
#include "base/json.h"
#include "base/util.h"
#include "report/report_input.h"
#include "cli/commands.h"
#include "cli/term_progress.h"
#include "report/kalibr.h"
#include "report/plot.h"
#include "report/plot_overlay.h"
#include "report/report.h"
#include "report/report_spectra.h"
#include "report/report_summary.h"
#include "stats/ci.h"

/* One analysed channel of one unit. */
typedef struct {
    an_opts_t o;     /* the options of its analysis (path: the unit's input) */
    an_data_t d;
    an_result_t r;
    int have_d, have_r;
    char unit[512];
    char channel[24];
    mc_kind_t kind;
} entry_t;

typedef struct {
    entry_t **e; /* each its own allocation: an analysis is not moved once loaded */
    size_t n, cap;
    char seen[8192]; /* the warnings printed so far */
} entries_t;

static const char *name_of(const char *path)
{
    return (path == NULL || strcmp(path, "-") == 0) ? "stdin" : path;
}

/* Prints each line of a warning buffer with the command's prefix, once: the channels of a unit
 * share their input's warnings (a --rate that overrides a log's, say). seen holds what was
 * printed. */
static void print_warnings(char *warn, char *seen, size_t seen_len)
{
    char *save = NULL;
    for (char *w = strtok_r(warn, "\n", &save); w != NULL; w = strtok_r(NULL, "\n", &save)) {
        if (strstr(seen, w) != NULL) {
            continue;
        }
        fprintf(stderr, "tg8a analyze: warning: %s\n", w);
        size_t n = strlen(seen);
        snprintf(seen + n, seen_len - n, "%s\n", w);
    }
}

/* Noise terms, deviations and intervals of a loaded channel: 0, or -1 with a message. */
static int analyse(const amulti_t *m, const an_grid_t *g, entries_t *es, entry_t *e, char *msg,
                   size_t msglen)
{
    e->o.rate_hz = e->d.rate_hz;
    e->o.tau0 = e->d.tau0;
    an_noise(&e->d);
    print_warnings(e->d.warn, es->seen, sizeof es->seen);
    if (an_compute(&e->d, m->stats, m->n_stats, g, &e->r, msg, msglen) != 0) {
        return -1;
    }
    e->have_r = 1;
    if (ci_fill(&e->d.eng, e->o.quantity == AN_ANGLE, &e->r, m->conf, msg, msglen) != 0 ||
        analyze_check_finite(&e->o, &e->d, &e->r, msg, msglen) != 0) {
        return -1;
    }
    char w[512];
    if (an_quant_warning(&e->d, w, sizeof w)) {
        fprintf(stderr, "tg8a analyze: %s (%s %s)\n", w, e->unit, e->channel);
    }
    return 0;
}

static entry_t *new_entry(entries_t *es, const amulti_t *m, const char *path)
{
    if (es->n == es->cap) {
        size_t cap = es->cap ? 2 * es->cap : 8;
        entry_t **p = realloc(es->e, cap * sizeof *p);
        if (p == NULL) {
            return NULL;
        }
        es->e = p;
        es->cap = cap;
    }
    entry_t *e = calloc(1, sizeof *e);
    if (e == NULL) {
        return NULL;
    }
    es->e[es->n++] = e;
    e->o = *m->o;
    e->o.path = path;
    e->o.progress = term_progress();
    snprintf(e->unit, sizeof e->unit, "%s", name_of(path));
    return e;
}

/* Every channel of one input. */
static int load_unit(const amulti_t *m, const an_grid_t *g, const char *path, entries_t *es,
                     char *msg, size_t msglen)
{
    an_opts_t o = *m->o;
    o.path = path;
    if (m->sel == NULL) {
        entry_t *e = new_entry(es, m, path);
        if (e == NULL) {
            snprintf(msg, msglen, "out of memory");
            return -1;
        }
        if (an_load(&e->o, &e->d, msg, msglen) != 0) {
            return -1;
        }
        e->have_d = 1;
        snprintf(e->channel, sizeof e->channel, "rate");
        e->kind = rsum_kind_of_unit(e->d.unit);
        return analyse(m, g, es, e, msg, msglen);
    }
    mc_split_t *sp = malloc(sizeof *sp);
    if (sp == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    int rc = -1;
    if (mc_split(&o, m->sel, sp, msg, msglen) != 0) {
        free(sp);
        return -1;
    }
    if (sp->warn[0] != '\0') {
        fprintf(stderr, "tg8a analyze: warning: %s\n", sp->warn);
    }
    for (size_t i = 0; i < sp->n; i++) {
        entry_t *e = new_entry(es, m, path);
        if (e == NULL) {
            snprintf(msg, msglen, "out of memory");
            goto out;
        }
        if (mc_load(&o, sp, i, &e->d, msg, msglen) != 0) {
            goto out;
        }
        e->have_d = 1;
        snprintf(e->channel, sizeof e->channel, "%s", sp->name[i]);
        e->kind = sp->kind[i];
        if (analyse(m, g, es, e, msg, msglen) != 0) {
            goto out;
        }
    }
    rc = 0;
out:
    mc_split_free(sp);
    free(sp);
    return rc;
}

/* Completes a channel's single-channel JSON object: psd and autocorrelation (null: --psd and
 * --acf take one record), the input's columns, time, window and detrend, and the channel's
 * name. */
static void channel_key(json_t *j, const void *ctx)
{
    const entry_t *e = ctx;
    const report_spectra_t none = {NULL, NULL, NULL};
    report_spectra_json(j, &none);
    report_input_json(j, &e->d);
    json_key_string(j, "channel", e->channel);
}

static void print_json(const amulti_t *m, entry_t *const *e, size_t n, const rsum_chan_t *sum)
{
    const int records = m->n_paths > 1;
    fputs(records ? "{\n\"records\": [\n" : "{\n", stdout);
    size_t i = 0;
    for (size_t u = 0; u < m->n_paths; u++) {
        if (u > 0) {
            fputs(",\n", stdout);
        }
        fputs(records ? "{\"input\": " : "\"input\": ", stdout);
        json_write_string(stdout, name_of(m->paths[u]));
        fputs(",\n\"channels\": [\n", stdout);
        for (int first = 1; i < n && e[i]->o.path == m->paths[u]; i++, first = 0) {
            if (!first) {
                fputs(",\n", stdout);
            }
            report_json_with(stdout, &e[i]->o, &e[i]->d, &e[i]->r, channel_key, e[i]);
        }
        fputs(records ? "]}" : "]", stdout);
    }
    fputs(records ? "\n],\n\"summary\": " : ",\n\"summary\": ", stdout);
    json_t j;
    json_init(&j, stdout);
    report_summary_json(&j, sum, n);
    fputs("\n}\n", stdout);
}

/* The overlay's default title: the statistic, the unit (or the count of units), the channels
 * by name (for several units without --channels, the rate axis their inputs record when they
 * agree), the length of one input and the rate. */
static void overlay_title(const amulti_t *m, const entries_t *es, char *buf, size_t len)
{
    const an_data_t *d0 = &es->e[0]->d;
    char what[400] = "";
    size_t k = 0;
    if (m->sel != NULL) {
        for (size_t i = 0; i < es->n && es->e[i]->o.path == es->e[0]->o.path; i++) {
            int w = snprintf(what + k, sizeof what - k, "%s%s", i ? ", " : "", es->e[i]->channel);
            if (w < 0 || (size_t)w >= sizeof what - k) {
                break;
            }
            k += (size_t)w;
        }
    } else {
        char axis = d0->axis;
        for (size_t i = 1; i < es->n; i++) {
            axis = es->e[i]->d.axis == axis ? axis : 0;
        }
        if (axis != 0) {
            util_errf(what, sizeof what, "%c rate", axis);
        } else {
            util_errf(what, sizeof what, "rate");
        }
    }
    if (m->n_paths > 1) {
        util_errf(buf, len, "%s of %zu units: %s, at %.10g Hz", eng_stat_name(m->stats[0]),
                 m->n_paths, what, d0->rate_hz);
    } else {
        const char *slash = strrchr(es->e[0]->unit, '/'); /* the file's name, as the legend */
        util_errf(buf, len, "%s of %s: %s, %.6g s at %.10g Hz", eng_stat_name(m->stats[0]),
                 slash != NULL ? slash + 1 : es->e[0]->unit, what, (double)d0->n_rate * d0->tau0, d0->rate_hz);
    }
}

int analyze_multi_run(const amulti_t *m)
{
    char msg[1024] = "";
    an_grid_t grid;
    if (an_grid_parse(m->grid_arg, &grid, msg, sizeof msg) != 0) {
        fprintf(stderr, "tg8a analyze: %s\n", msg);
        return CLI_EXIT_ERROR;
    }
    entries_t es;
    memset(&es, 0, sizeof es);
    rsum_chan_t *sum = NULL;
    int rc = CLI_EXIT_ERROR;
    for (size_t u = 0; u < m->n_paths; u++) {
        if (load_unit(m, &grid, m->paths[u], &es, msg, sizeof msg) != 0) {
            fprintf(stderr, "tg8a analyze: %s\n", msg);
            goto out;
        }
    }
    sum = calloc(es.n ? es.n : 1, sizeof *sum);
    if (sum == NULL) {
        fprintf(stderr, "tg8a analyze: out of memory\n");
        goto out;
    }
    for (size_t i = 0; i < es.n; i++) {
        sum[i].unit = es.e[i]->unit;
        sum[i].channel = es.e[i]->channel;
        sum[i].kind = es.e[i]->kind;
        sum[i].d = &es.e[i]->d;
        sum[i].r = &es.e[i]->r;
    }
    if (m->json) {
        print_json(m, es.e, es.n, sum);
    } else {
        for (size_t i = 0; i < es.n; i++) {
            printf("%s== %s, channel %s ==\n", i ? "\n" : "", es.e[i]->unit, es.e[i]->channel);
            report_table(stdout, &es.e[i]->o, &es.e[i]->d, &es.e[i]->r);
        }
        report_summary_table(stdout, sum, es.n);
    }
    rc = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "tg8a analyze: cannot write the output: %s\n", strerror(errno));
        rc = CLI_EXIT_ERROR;
    }
    if (m->kalibr != NULL &&
        kalibr_write_imu(m->kalibr, sum, es.n, m->rostopic, m->kalibr_bounds,
                         name_of(m->paths[0]), msg, sizeof msg) != 0) {
        fprintf(stderr, "tg8a analyze: --kalibr: %s\n", msg);
        rc = CLI_EXIT_ERROR;
    }
    if (m->plot != NULL) {
        char title[600];
        overlay_title(m, &es, title, sizeof title);
        if (plot_overlay(m->plot, m->title != NULL ? m->title : title, sum, es.n, msg,
                         sizeof msg) != 0) {
            fprintf(stderr, "tg8a analyze: --plot: %s\n", msg);
            rc = CLI_EXIT_ERROR;
        }
    }
out:
    for (size_t i = 0; i < es.n; i++) {
        if (es.e[i]->have_r) {
            an_result_free(&es.e[i]->r);
        }
        if (es.e[i]->have_d) {
            an_free(&es.e[i]->d);
        }
        free(es.e[i]);
    }
    free(es.e);
    free(sum);
    an_grid_free(&grid);
    return rc;
}
