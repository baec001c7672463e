/* The HTML report (db_html.h). Charts are drawn as inline SVG by hand: the page must open on a
 * station without network access, and a chart library would be a CDN or a large copy. */
#include "db/db_html.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "db/db_out.h"

static void esc(FILE *f, const char *s)
{
    for (; *s != '\0'; s++) {
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default: fputc(*s, f);
        }
    }
}

static double pct(size_t a, size_t b)
{
    return b > 0 ? 100.0 * (double)a / (double)b : 0.0;
}

/* a round step (1, 2 or 5 times a power of ten) giving about n intervals over span */
static double nice_step(double span, int n)
{
    double raw = span / n, p = pow(10.0, floor(log10(raw))), r = raw / p;
    return (r <= 1.0 ? 1.0 : r <= 2.0 ? 2.0 : r <= 5.0 ? 5.0 : 10.0) * p;
}

static const char css[] =
    "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:24px 32px;color:#1d2733;"
    "background:#fff;font-size:14px}"
    "h1{font-size:22px;margin:0 0 4px}h2{font-size:17px;margin:28px 0 8px;border-bottom:"
    "2px solid #d5dde6;padding-bottom:4px}h3{font-size:14px;margin:16px 0 4px}"
    ".sub{color:#5a6b7d;margin-bottom:18px}"
    ".cards{display:flex;gap:14px;flex-wrap:wrap}.card{border:1px solid #d5dde6;border-radius:6px;"
    "padding:10px 16px;min-width:140px;background:#f7f9fb}.card .v{font-size:24px;font-weight:bold}"
    ".card .l{color:#5a6b7d;font-size:12px}.good{color:#1b7f3b}.bad{color:#b3261e}"
    "table{border-collapse:collapse;margin:6px 0 10px}th,td{border:1px solid #d5dde6;"
    "padding:3px 8px;text-align:left;font-size:13px}th{background:#eef2f6}"
    "td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".charts{display:flex;gap:18px;flex-wrap:wrap}.pass{color:#1b7f3b;font-weight:bold}"
    ".fail{color:#b3261e;font-weight:bold}code{font-size:11px;word-break:break-all}"
    "details{margin:2px 0}a{color:#1f5fa8}tr.first td{border-top:2px solid #9fb0c2}"
    "tr:target td{background:#fff6d6}";

/* ---- yield over time: tests per day as stacked bars, the yield as a line on the right axis */
static void chart_days(FILE *f, const dby_t *y)
{
    const double W = 760, H = 250, L = 50, R = 50, T = 20, B = 50;
    size_t maxn = 1;
    for (size_t i = 0; i < y->n_days; i++) {
        maxn = y->days[i].tests > maxn ? y->days[i].tests : maxn;
    }
    maxn = (maxn + 3) / 4 * 4; /* four whole-number grid steps */
    double pw = W - L - R, ph = H - T - B;
    double bw = y->n_days > 0 ? pw / (double)y->n_days : pw;
    fprintf(f, "<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' "
               "role='img' aria-label='yield over time'>\n", W, H);
    fprintf(f, "<rect x='%.0f' y='%.0f' width='%.0f' height='%.0f' fill='#fbfcfd' "
               "stroke='#c7d0da'/>\n", L, T, pw, ph);
    for (int k = 0; k <= 4; k++) {
        double yy = T + ph - ph * k / 4.0;
        fprintf(f, "<line x1='%.0f' x2='%.0f' y1='%.1f' y2='%.1f' stroke='#e3e8ee'/>"
                   "<text x='%.0f' y='%.1f' font-size='11' text-anchor='end' fill='#5a6b7d'>%.0f"
                   "</text><text x='%.0f' y='%.1f' font-size='11' fill='#1f5fa8'>%d%%</text>\n",
                L, L + pw, yy, yy, L - 6, yy + 4, (double)maxn * k / 4.0, L + pw + 6, yy + 4,
                25 * k);
    }
    double px = 0, py = 0;
    for (size_t i = 0; i < y->n_days; i++) {
        const dby_group_t *g = &y->days[i];
        double x = L + bw * (double)i + bw * 0.15, w = bw * 0.7;
        double hp = ph * (double)g->passed / (double)maxn;
        double hf = ph * (double)(g->tests - g->passed) / (double)maxn;
        fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='#7cb98b'>"
                   "<title>%s: %zu passed</title></rect>\n",
                x, T + ph - hp, w, hp, g->key, g->passed);
        fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='#e08a84'>"
                   "<title>%s: %zu failed</title></rect>\n",
                x, T + ph - hp - hf, w, hf, g->key, g->tests - g->passed);
        if (y->n_days <= 16 || i % ((y->n_days + 15) / 16) == 0) {
            fprintf(f, "<text x='%.1f' y='%.0f' font-size='11' text-anchor='middle' "
                       "fill='#1d2733'>%s</text>\n", x + w / 2, T + ph + 16, g->key + 5);
        }
        double cx = x + w / 2, cy = T + ph - ph * pct(g->passed, g->tests) / 100.0;
        if (i > 0) {
            fprintf(f, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='#1f5fa8' "
                       "stroke-width='2'/>\n", px, py, cx, cy);
        }
        fprintf(f, "<circle cx='%.1f' cy='%.1f' r='4' fill='#1f5fa8'><title>%s: yield %.1f%%"
                   "</title></circle>\n", cx, cy, g->key, pct(g->passed, g->tests));
        px = cx;
        py = cy;
    }
    fprintf(f, "<text x='%.0f' y='%.0f' font-size='12' text-anchor='middle'>day (UTC, "
               "month-day)</text>\n", L + pw / 2, H - 10);
    fprintf(f, "<text x='14' y='%.0f' font-size='12' transform='rotate(-90 14 %.0f)' "
               "text-anchor='middle'>tests</text>\n", T + ph / 2, T + ph / 2);
    fprintf(f, "<rect x='%.0f' y='4' width='10' height='10' fill='#7cb98b'/><text x='%.0f' y='13' "
               "font-size='11'>passed</text><rect x='%.0f' y='4' width='10' height='10' "
               "fill='#e08a84'/><text x='%.0f' y='13' font-size='11'>failed</text>"
               "<line x1='%.0f' x2='%.0f' y1='9' y2='9' stroke='#1f5fa8' stroke-width='2'/>"
               "<text x='%.0f' y='13' font-size='11'>yield</text>\n",
               L, L + 14, L + 70, L + 84, L + 140, L + 160, L + 164);
    fputs("</svg>\n", f);
}

/* ---- a histogram of one check's values with its limit lines; bars split into pass and fail */
static void chart_hist(FILE *f, const db_rows_t *rows, const dby_t *y, int c, double factor,
                       const char *title, const char *unit)
{
    const dby_dist_t *d = &y->dist[c];
    const double W = 370, H = 230, L = 44, R = 14, T = 28, B = 44;
    double pw = W - L - R, ph = H - T - B;
    fprintf(f, "<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' role='img' "
               "aria-label='%s'>\n<text x='%.0f' y='16' font-size='13' font-weight='bold'>%s"
               "</text>\n", W, H, title, L, title);
    if (d->n == 0) {
        fprintf(f, "<text x='%.0f' y='%.0f' font-size='12' fill='#5a6b7d'>no values (check off)"
                   "</text></svg>\n", L, T + ph / 2);
        return;
    }
    double lo = d->min, hi = d->max;
    if (isfinite(d->lsl) && d->lsl < lo) {
        lo = d->lsl;
    }
    if (isfinite(d->usl) && d->usl > hi) {
        hi = d->usl;
    }
    int from_zero = c != TG8A_ST_CHECK_BIAS && lo >= 0.0 && lo < 0.5 * hi;
    if (from_zero) {
        lo = 0.0; /* positive quantities start at zero, so the limit's distance reads right */
    }
    double span = hi - lo;
    if (!(span > 0.0)) {
        span = fabs(hi) > 0.0 ? fabs(hi) * 0.2 : 1.0;
        lo -= span / 2;
    }
    /* the axis on round numbers, a little beyond the data and the limits */
    double step = nice_step(span * 1.1, 4);
    double lo0 = from_zero ? 0.0 : floor((lo - span * 0.05) / step) * step;
    hi = ceil((lo + span * 1.05) / step) * step;
    lo = lo0;
    enum { NB = 24 };
    size_t np[NB] = {0}, nf[NB] = {0}, maxc = 1;
    for (size_t i = 0; i < rows->n; i++) {
        const db_check_t *k = &rows->rec[i].check[c];
        if (!k->enabled || !isfinite(k->value)) {
            continue;
        }
        long b = (long)floor((k->value - lo) / (hi - lo) * NB);
        b = b < 0 ? 0 : b >= NB ? NB - 1 : b;
        if (k->failed) {
            nf[b]++;
        } else {
            np[b]++;
        }
        maxc = np[b] + nf[b] > maxc ? np[b] + nf[b] : maxc;
    }
    fprintf(f, "<rect x='%.0f' y='%.0f' width='%.0f' height='%.0f' fill='#fbfcfd' "
               "stroke='#c7d0da'/>\n", L, T, pw, ph);
    for (int b = 0; b < NB; b++) {
        double x = L + pw * b / NB, w = pw / NB - 1;
        double hp = ph * (double)np[b] / (double)maxc, hf = ph * (double)nf[b] / (double)maxc;
        if (np[b] > 0) {
            fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='#6f9fd8'/>\n", x,
                    T + ph - hp, w, hp);
        }
        if (nf[b] > 0) {
            fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='#e08a84'/>\n", x,
                    T + ph - hp - hf, w, hf);
        }
    }
    for (double v = lo; v <= hi + step * 0.5; v += step) {
        double x = L + pw * (v - lo) / (hi - lo);
        fprintf(f, "<line x1='%.1f' x2='%.1f' y1='%.0f' y2='%.0f' stroke='#8a98a8'/><text "
                   "x='%.1f' y='%.0f' font-size='10' text-anchor='middle' fill='#5a6b7d'>%.3g"
                   "</text>\n", x, x, T + ph, T + ph + 4, x, T + ph + 15,
                fabs(v) < step * 1e-9 ? 0.0 : v * factor);
    }
    fprintf(f, "<text x='%.0f' y='%.0f' font-size='10' text-anchor='end' fill='#5a6b7d'>%zu"
               "</text><text x='%.0f' y='%.0f' font-size='10' text-anchor='end' fill='#5a6b7d'>0"
               "</text>\n", L - 4, T + 8, maxc, L - 4, T + ph);
    const double lim[2] = {d->lsl, d->usl};
    for (int k = 0; k < 2; k++) {
        if (!isfinite(lim[k])) {
            continue;
        }
        double x = L + pw * (lim[k] - lo) / (hi - lo);
        /* the label outside the band between the limits (the lower one to its left), unless
         * that runs off the plot */
        int right = k == 1 ? x + 60.0 < L + pw : x - 60.0 < L;
        fprintf(f, "<line x1='%.1f' x2='%.1f' y1='%.0f' y2='%.0f' stroke='#b3261e' "
                   "stroke-width='2' stroke-dasharray='6,3'/><text x='%.1f' y='%.0f' "
                   "font-size='10' fill='#b3261e' text-anchor='%s'>limit %.3g</text>\n",
                x, x, T, T + ph, x + (right ? 3 : -3), T + 12, right ? "start" : "end",
                lim[k] * factor);
    }
    fprintf(f, "<text x='%.0f' y='%.0f' font-size='11' text-anchor='middle'>%s</text>\n",
            L + pw / 2, H - 8, unit);
    fputs("</svg>\n", f);
}

static void unit_link(FILE *f, const char *serial, const char *const *serials, size_t ns)
{
    size_t i = 0;
    while (i < ns && strcmp(serials[i], serial) != 0) {
        i++;
    }
    fprintf(f, "<a href='#unit-%zu'>", i);
    esc(f, serial);
    fputs("</a>", f);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void groups_table(FILE *f, const char *title, const dby_group_t *g, size_t n)
{
    fprintf(f, "<table><tr><th>%s</th><th>tests</th><th>passed</th><th>yield</th></tr>\n", title);
    for (size_t i = 0; i < n; i++) {
        fputs("<tr><td>", f);
        esc(f, g[i].key);
        fprintf(f, "</td><td class='n'>%zu</td><td class='n'>%zu</td><td class='n'>%.1f %%"
                   "</td></tr>\n", g[i].tests, g[i].passed, pct(g[i].passed, g[i].tests));
    }
    fputs("</table>\n", f);
}

static void num_cell(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "<td class='n'>%.4g</td>", v);
    } else {
        fputs("<td class='n'>-</td>", f);
    }
}

void dbh_report(FILE *f, const db_rows_t *rows, const dby_t *y, const char *title)
{
    const char *unit = rows->n > 0 && rows->rec[rows->n - 1].unit[0] ? rows->rec[rows->n - 1].unit
                                                                    : "deg/s";
    fputs("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>\n<title>Self-test report: ",
          f);
    esc(f, title);
    fprintf(f, "</title>\n<style>%s</style></head><body>\n<h1>TG-8A production self-test report"
               "</h1>\n<div class='sub'>", css);
    esc(f, title);
    if (rows->n > 0) {
        fputs(" &middot; ", f);
        esc(f, rows->rec[0].utc);
        fputs(" to ", f);
        esc(f, rows->rec[rows->n - 1].utc);
    }
    fprintf(f, " &middot; rates in %s</div>\n", unit);

    fputs("<div class='cards'>", f);
    fprintf(f, "<div class='card'><div class='v'>%zu</div><div class='l'>tests</div></div>",
            y->tests);
    fprintf(f, "<div class='card'><div class='v'>%zu</div><div class='l'>units</div></div>",
            y->units);
    double fpy = pct(y->units_first_pass, y->units), fy = pct(y->units_final_pass, y->units);
    fprintf(f, "<div class='card'><div class='v %s'>%.1f %%</div><div class='l'>first-pass yield "
               "(%zu of %zu units)</div></div>", fpy >= 90.0 ? "good" : "bad", fpy,
            y->units_first_pass, y->units);
    fprintf(f, "<div class='card'><div class='v %s'>%.1f %%</div><div class='l'>final yield "
               "(latest test per unit)</div></div>", fy >= 90.0 ? "good" : "bad", fy);
    fprintf(f, "<div class='card'><div class='v'>%.1f %%</div><div class='l'>tests passed "
               "(%zu of %zu)</div></div>", pct(y->passed, y->tests), y->passed, y->tests);
    fputs("</div>\n", f);
    if (y->limits_differ) {
        fputs("<p class='bad'>Not every test used the same limits file: limits and Cpk below are "
              "the latest test's.</p>\n", f);
    }

    fputs("<h2>Yield over time</h2>\n", f);
    chart_days(f, y);

    fputs("<h2>Distributions against the limits</h2>\n<div class='charts'>\n", f);
    char u1[128], u2[128];
    snprintf(u1, sizeof u1, "ARW, upper end of its 68 %% interval (%s*sqrt(s))", unit);
    chart_hist(f, rows, y, TG8A_ST_CHECK_ARW, 1.0, "Angle random walk", u1);
    snprintf(u2, sizeof u2, "mean rate (%s)", unit);
    chart_hist(f, rows, y, TG8A_ST_CHECK_BIAS, 1.0, "Bias", u2);
    snprintf(u1, sizeof u1, "read-off + uncertainty, or bound (%s)", unit);
    chart_hist(f, rows, y, TG8A_ST_CHECK_BIAS_INSTABILITY, 1.0, "Bias instability", u1);
    fputs("</div>\n<p style='font-size:12px;color:#5a6b7d'>Blue: the check passed; red: it "
          "failed. Dashed: the limit of the latest test.</p>\n", f);

    fputs("<h2>Capability per check</h2>\n<table><tr><th>check</th><th>n</th><th>failed</th>"
          "<th>mean</th><th>std</th><th>min</th><th>max</th><th>lower limit</th>"
          "<th>upper limit</th><th>Cpk</th></tr>\n", f);
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        const dby_dist_t *d = &y->dist[c];
        if (d->n == 0 && d->n_failed == 0) {
            continue;
        }
        fprintf(f, "<tr><td>%s</td><td class='n'>%zu</td><td class='n'>%zu</td>",
                st_check_name[c], d->n, d->n_failed);
        num_cell(f, d->mean);
        num_cell(f, d->std);
        num_cell(f, d->min);
        num_cell(f, d->max);
        num_cell(f, d->lsl);
        num_cell(f, d->usl);
        if (isfinite(d->cpk)) {
            fprintf(f, "<td class='n %s'>%.2f</td>", d->cpk >= 1.33 ? "good" : "bad", d->cpk);
        } else {
            fputs("<td class='n'>-</td>", f);
        }
        fputs("</tr>\n", f);
    }
    fputs("</table>\n", f);

    fputs("<h2>Yield per lot and station</h2>\n<div class='charts'>", f);
    groups_table(f, "lot", y->lots, y->n_lots);
    groups_table(f, "station", y->stations, y->n_stations);
    fputs("</div>\n", f);

    fputs("<h2>Failure reasons</h2>\n<table><tr><th>check</th><th>reason</th><th>tests</th>"
          "</tr>\n", f);
    for (size_t i = 0; i < y->n_reasons; i++) {
        fprintf(f, "<tr><td>%s</td><td>%s</td><td class='n'>%zu</td></tr>\n",
                st_check_name[y->reasons[i].check], st_reason_name(y->reasons[i].reason),
                y->reasons[i].count);
    }
    if (y->n_reasons == 0) {
        fputs("<tr><td colspan='3'>no failures</td></tr>\n", f);
    }
    fputs("</table>\n", f);

    /* the units, sorted, so every mention links to the unit's section */
    const char **serials = rows->n > 0 ? malloc(rows->n * sizeof *serials) : NULL;
    size_t ns = 0;
    for (size_t i = 0; serials != NULL && i < rows->n; i++) {
        serials[ns++] = rows->rec[i].serial;
    }
    if (ns > 0) {
        qsort(serials, ns, sizeof *serials, cmp_str);
        size_t u = 1;
        for (size_t i = 1; i < ns; i++) {
            if (strcmp(serials[i], serials[u - 1]) != 0) {
                serials[u++] = serials[i];
            }
        }
        ns = u;
    }

    fputs("<h2>Failed tests</h2>\n<table><tr><th>time (UTC)</th><th>unit</th><th>lot</th>"
          "<th>station</th><th>operator</th><th>failed checks</th></tr>\n", f);
    size_t nfail = 0;
    for (size_t i = 0; i < rows->n; i++) {
        const db_rec_t *r = &rows->rec[i];
        if (r->passed) {
            continue;
        }
        nfail++;
        char fl[200];
        dbo_failed_names(r, fl, sizeof fl);
        fputs("<tr><td>", f);
        esc(f, r->utc);
        fputs("</td><td>", f);
        unit_link(f, r->serial, serials, ns);
        const char *cells[] = {r->lot, r->station, r->operator_id, fl};
        for (int k = 0; k < 4; k++) {
            fputs(k == 3 ? "</td><td class='fail'>" : "</td><td>", f);
            esc(f, cells[k]);
        }
        fputs("</td></tr>\n", f);
    }
    if (nfail == 0) {
        fputs("<tr><td colspan='6'>none</td></tr>\n", f);
    }
    fputs("</table>\n", f);

    fputs("<h2>Units</h2>\n<p>", f);
    for (size_t i = 0; i < ns; i++) {
        fputs(i ? " &middot; " : "", f);
        unit_link(f, serials[i], serials, ns);
    }
    fputs("</p>\n", f);
    fputs("<table><tr><th>unit</th><th>time (UTC)</th><th>verdict</th><th>lot</th>"
          "<th>station</th><th>operator</th><th>bias</th><th>ARW (upper)</th>"
          "<th>bias instability</th><th>limits (SHA-256)</th><th>record</th></tr>\n", f);
    for (size_t u = 0; u < ns; u++) {
        int first = 1;
        for (size_t i = 0; i < rows->n; i++) {
            const db_rec_t *r = &rows->rec[i];
            if (strcmp(r->serial, serials[u]) != 0) {
                continue;
            }
            /* the unit's first row carries its anchor: every link to the unit lands here */
            if (first) {
                fprintf(f, "<tr id='unit-%zu' class='first'><td><b>", u);
                esc(f, serials[u]);
                fputs("</b></td><td>", f);
            } else {
                fputs("<tr><td></td><td>", f);
            }
            first = 0;
            esc(f, r->utc);
            fprintf(f, "</td><td class='%s'>%s</td><td>", r->passed ? "pass" : "fail",
                    r->passed ? "PASS" : "FAIL");
            esc(f, r->lot);
            fputs("</td><td>", f);
            esc(f, r->station);
            fputs("</td><td>", f);
            esc(f, r->operator_id);
            fputs("</td>", f);
            num_cell(f, r->bias);
            num_cell(f, r->arw_hi);
            if (r->bi_kind == TG8A_ST_BI_BOUND) {
                fprintf(f, "<td class='n'>&le; %.4g (bound)</td>", r->bias_instability);
            } else {
                num_cell(f, r->bias_instability);
            }
            fputs("<td><code title='", f);
            esc(f, r->limits_sha256);
            fputs("'>", f);
            fprintf(f, "%.12s</code> ", r->limits_sha256);
            esc(f, r->limits_path);
            fputs("</td><td><details><summary>", f);
            fprintf(f, "%.8s", r->uuid);
            fputs("</summary>uuid ", f);
            esc(f, r->uuid);
            fputs("<br>", f);
            for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
                const db_check_t *k = &r->check[c];
                if (k->enabled) {
                    fprintf(f, "%s: %s (%.4g)<br>", st_check_name[c],
                            k->failed ? st_reason_name(k->reason) : "pass", k->value);
                }
            }
            fputs("input ", f);
            esc(f, r->input);
            fputs("<br>MCU record: <code>", f);
            esc(f, r->record_hex);
            fputs("</code></details></td></tr>\n", f);
        }
    }
    fputs("</table>\n", f);
    free(serials);
    fputs("<p style='font-size:11px;color:#5a6b7d'>Generated by tg8a db report from the "
          "self-test records; every value is the one stored with its test.</p>\n</body></html>\n",
          f);
}
