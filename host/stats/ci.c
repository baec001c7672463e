/* Confidence intervals of the result rows; see ci.h. */
#include "stats/ci.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "stats/chi2.h"
#include "stats/edf.h"
#include "stats/noiseid.h"
#include "base/progress.h"

const char *ci_method_name(int method)
{
    switch (method) {
    case NID_LAG1:
        return "lag1";
    case NID_B1:
        return "b1";
    case NID_B1_RN:
        return "b1_rn";
    default:
        return "none";
    }
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int has_value(const eng_point_t *p)
{
    return p->status == ENG_OK && p->n_terms > 0;
}

/* The distinct m of the rows with a value, sorted; returns the count or (size_t)-1. */
static size_t distinct_m(const eng_rows_t *r, uint64_t **out)
{
    size_t n = 0;
    for (size_t i = 0; i < r->n_stats; i++) {
        n += r->n_rows[r->stats[i]];
    }
    uint64_t *v = malloc((n ? n : 1) * sizeof *v);
    if (v == NULL) {
        return (size_t)-1;
    }
    size_t k = 0;
    for (size_t i = 0; i < r->n_stats; i++) {
        eng_stat_t s = r->stats[i];
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            if (has_value(&r->rows[s][j])) {
                v[k++] = r->rows[s][j].m;
            }
        }
    }
    qsort(v, k, sizeof *v, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < k; i++) {
        if (u == 0 || v[u - 1] != v[i]) {
            v[u++] = v[i];
        }
    }
    *out = v;
    return u;
}

/* MVAR at m from the mdev or tdev row of the results (for R(n)), or NaN. */
static double mvar_at(const eng_rows_t *r, uint64_t m)
{
    for (unsigned s = ENG_MDEV; s <= ENG_TDEV; s++) {
        for (size_t j = 0; j < r->n_rows[s]; j++) {
            const eng_point_t *p = &r->rows[s][j];
            if (p->m == m && has_value(p)) {
                return s == ENG_MDEV ? p->var : 3.0 * p->var / (p->tau * p->tau);
            }
        }
    }
    return NAN;
}


/* R(n) needs MVAR at m where the B1 rule says PM: from the results, else one engine pass
 * (such m are few: the series has fewer than 30 points). */
static int need_mvar(eng_t *e, const eng_rows_t *r, nid_series_t *ser,
                     const eng_point_t *p, char *msg, size_t msglen)
{
    if (!isnan(ser->mvar) ||
        !nid_needs_mvar(ser, p->stat, p->n_terms, eng_n_samples(e))) {
        return 0;
    }
    ser->mvar = mvar_at(r, ser->m);
    if (!isnan(ser->mvar)) {
        return 0;
    }
    eng_point_t pts[ENG_NSTATS];
    if (eng_compute(e, ser->m, ENG_BIT(ENG_MDEV), pts, msg, msglen) != 0) {
        return -1;
    }
    if (pts[ENG_MDEV].status == ENG_OK) {
        ser->mvar = pts[ENG_MDEV].var;
    }
    return 0;
}

static void fill_row(const eng_t *e, const nid_series_t *ser, int phase, double conf,
                     eng_point_t *p)
{
    nid_method_t method;
    p->alpha = nid_alpha(ser, p->stat, p->n_terms, eng_n_samples(e), phase, &method);
    p->alpha_method = (int)method;
    size_t n_seg;
    const eng_seg_t *seg = eng_segments(e, &n_seg);
    p->edf = edf_segments(p->stat, p->alpha, p->m, seg, n_seg);
    if (chi2_interval(p->dev, p->edf, conf, &p->ci_lo, &p->ci_hi) != 0) {
        p->ci_lo = p->ci_hi = NAN;
    }
}

int ci_fill(eng_t *e, int phase, eng_rows_t *r, double conf, char *msg, size_t msglen)
{
    uint64_t *ms = NULL;
    size_t n = distinct_m(r, &ms);
    if (n == (size_t)-1) {
        snprintf(msg, msglen, "out of memory (confidence intervals)");
        return -1;
    }
    nid_series_t *ser = calloc(n ? n : 1, sizeof *ser);
    if (ser == NULL) {
        free(ms);
        snprintf(msg, msglen, "out of memory (confidence intervals)");
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        ser[i].mvar = NAN;
    }
    int dmax = 2;
    for (size_t i = 0; i < r->n_stats; i++) {
        if (r->stats[i] == ENG_HDEV || r->stats[i] == ENG_OHDEV) {
            dmax = 3;
        }
    }
    int rc = nid_run(e, phase, dmax, ms, n, ser, msg, msglen);
    progress_end(&e->progress);
    if (rc == 0) {
        r->conf = conf;
        for (size_t i = 0; i < r->n_stats && rc == 0; i++) {
            eng_stat_t s = r->stats[i];
            for (size_t j = 0; j < r->n_rows[s]; j++) {
                eng_point_t *p = &r->rows[s][j];
                if (!has_value(p)) {
                    continue;
                }
                const uint64_t *at = bsearch(&p->m, ms, n, sizeof *ms, cmp_u64);
                nid_series_t *sr = &ser[at - ms];
                if (need_mvar(e, r, sr, p, msg, msglen) != 0) {
                    rc = -1;
                    break;
                }
                fill_row(e, sr, phase, conf, p);
            }
        }
    }
    free(ser);
    free(ms);
    return rc;
}
