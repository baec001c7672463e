/* Yield and distributions (db_yield.h). */
#include "db/db_yield.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int add_group(dby_group_t **g, size_t *n, const char *key, int passed)
{
    for (size_t i = 0; i < *n; i++) {
        if (strcmp((*g)[i].key, key) == 0) {
            (*g)[i].tests++;
            (*g)[i].passed += passed != 0;
            return 0;
        }
    }
    dby_group_t *p = realloc(*g, (*n + 1) * sizeof *p);
    if (p == NULL) {
        return -1;
    }
    *g = p;
    memset(&p[*n], 0, sizeof p[*n]);
    memcpy(p[*n].key, key, strnlen(key, DB_ID_MAX));
    p[*n].tests = 1;
    p[*n].passed = passed != 0;
    (*n)++;
    return 0;
}

static int cmp_group(const void *a, const void *b)
{
    return strcmp(((const dby_group_t *)a)->key, ((const dby_group_t *)b)->key);
}

static int cmp_reason(const void *a, const void *b)
{
    const dby_reason_t *x = a, *y = b;
    if (x->count != y->count) {
        return x->count > y->count ? -1 : 1;
    }
    return x->check != y->check ? x->check - y->check : x->reason - y->reason;
}

static int cmp_serial_time(const void *a, const void *b)
{
    const db_rec_t *x = *(const db_rec_t *const *)a, *y = *(const db_rec_t *const *)b;
    int c = strcmp(x->serial, y->serial);
    if (c == 0) {
        c = strcmp(x->utc, y->utc);
    }
    return c != 0 ? c : strcmp(x->uuid, y->uuid);
}

int dby_compute(const db_rows_t *rows, dby_t *y)
{
    memset(y, 0, sizeof *y);
    for (size_t i = 0; i < rows->n; i++) {
        const db_rec_t *r = &rows->rec[i];
        char day[11];
        memcpy(day, r->utc, 10);
        day[10] = '\0';
        y->tests++;
        y->passed += r->passed != 0;
        if (add_group(&y->lots, &y->n_lots, r->lot[0] ? r->lot : "(none)", (int)r->passed) != 0 ||
            add_group(&y->stations, &y->n_stations, r->station[0] ? r->station : "(none)",
                      (int)r->passed) != 0 ||
            add_group(&y->days, &y->n_days, day, (int)r->passed) != 0) {
            dby_free(y);
            return -1;
        }
        if (strcmp(r->limits_sha256, rows->rec[0].limits_sha256) != 0) {
            y->limits_differ = 1;
        }
        for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
            const db_check_t *k = &r->check[c];
            if (!k->failed) {
                continue;
            }
            size_t j = 0;
            while (j < y->n_reasons &&
                   !(y->reasons[j].check == c && y->reasons[j].reason == (int)k->reason)) {
                j++;
            }
            if (j == y->n_reasons) {
                if (j == sizeof y->reasons / sizeof y->reasons[0]) {
                    continue;
                }
                y->reasons[j].check = c;
                y->reasons[j].reason = (int)k->reason;
                y->n_reasons++;
            }
            y->reasons[j].count++;
        }
    }
    qsort(y->lots, y->n_lots, sizeof *y->lots, cmp_group);
    qsort(y->stations, y->n_stations, sizeof *y->stations, cmp_group);
    qsort(y->days, y->n_days, sizeof *y->days, cmp_group);
    qsort(y->reasons, y->n_reasons, sizeof *y->reasons, cmp_reason);

    /* units: first and last test of each serial */
    if (rows->n > 0) {
        const db_rec_t **by = malloc(rows->n * sizeof *by);
        if (by == NULL) {
            dby_free(y);
            return -1;
        }
        for (size_t i = 0; i < rows->n; i++) {
            by[i] = &rows->rec[i];
        }
        qsort(by, rows->n, sizeof *by, cmp_serial_time);
        for (size_t i = 0; i < rows->n;) {
            size_t j = i;
            while (j + 1 < rows->n && strcmp(by[j + 1]->serial, by[i]->serial) == 0) {
                j++;
            }
            y->units++;
            y->units_first_pass += by[i]->passed != 0;
            y->units_final_pass += by[j]->passed != 0;
            i = j + 1;
        }
        free(by);
    }

    /* distributions: two passes (mean, then squared deviations) for a std without cancellation */
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        dby_dist_t *d = &y->dist[c];
        double sum = 0.0;
        d->min = d->max = d->mean = d->std = d->cpk = d->lsl = d->usl = (double)NAN;
        for (size_t i = 0; i < rows->n; i++) {
            const db_check_t *k = &rows->rec[i].check[c];
            if (!k->enabled) {
                continue;
            }
            d->n_failed += k->failed != 0;
            d->lsl = k->limit_lo; /* the latest record's limits */
            d->usl = k->limit_hi;
            if (!isfinite(k->value)) {
                continue;
            }
            d->n++;
            sum += k->value;
            d->min = d->n == 1 || k->value < d->min ? k->value : d->min;
            d->max = d->n == 1 || k->value > d->max ? k->value : d->max;
        }
        if (c == TG8A_ST_CHECK_BIAS && isfinite(d->usl)) {
            d->lsl = -d->usl; /* the check is |bias| <= limit */
        }
        if (d->n == 0) {
            continue;
        }
        d->mean = sum / (double)d->n;
        if (d->n < 2) {
            continue;
        }
        double ss = 0.0;
        for (size_t i = 0; i < rows->n; i++) {
            const db_check_t *k = &rows->rec[i].check[c];
            if (k->enabled && isfinite(k->value)) {
                ss += (k->value - d->mean) * (k->value - d->mean);
            }
        }
        d->std = sqrt(ss / (double)(d->n - 1));
        if (d->std > 0.0) {
            double cu = isfinite(d->usl) ? (d->usl - d->mean) / (3.0 * d->std) : (double)NAN;
            double cl = isfinite(d->lsl) ? (d->mean - d->lsl) / (3.0 * d->std) : (double)NAN;
            d->cpk = isnan(cu) ? cl : isnan(cl) ? cu : cu < cl ? cu : cl;
        }
    }
    return 0;
}

void dby_free(dby_t *y)
{
    free(y->lots);
    free(y->stations);
    free(y->days);
    y->lots = y->stations = y->days = NULL;
    y->n_lots = y->n_stations = y->n_days = 0;
}
