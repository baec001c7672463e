/* Limits that fit the test time (st_fit.h). */
#include "selftest/st_fit.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tg8a_noise.h"
#include "tg8a_octave.h"

/* the simulator's defaults (docs/DESIGN.md 4.9) in deg/s units */
#define SIM_N (0.2 / 60.0)          /* 0.2 deg/sqrt(h) in deg/sqrt(s) */
#define SIM_B (2.0 / 3600.0)        /* 2 deg/h in deg/s */
#define SIM_K (1.0 / 216000.0)      /* 1 deg/h/sqrt(h) in deg/s/sqrt(s) */
#define T_MAX 1e6

typedef struct {
    double n, b, k; /* model coefficients */
} model_t;

static double model_var(const model_t *m, double tau)
{
    return m->n * m->n / tau + TG8A_NOISE_B_FACTOR * TG8A_NOISE_B_FACTOR * m->b * m->b + m->k * m->k * tau / 3.0;
}

/* The P-phase octave point the library would report after L samples at level k: its term count
 * and phases (docs/DESIGN.md 3.5: a point every max(1, m/P) samples from c = 2m on). */
static int oct_point(double L, uint32_t k, double tau0, const model_t *md, tg8a_oct_point_t *p)
{
    double m = ldexp(1.0, (int)k);
    if (L < 2.0 * m) {
        return 0;
    }
    double P = (double)TG8A_OCT_PHASES;
    double step = m > P ? m / P : 1.0;
    double terms = floor((L - 2.0 * m) / step) + 1.0;
    memset(p, 0, sizeof *p);
    p->level = k;
    p->m = (uint32_t)m;
    p->tau = m * tau0;
    p->var = model_var(md, p->tau);
    p->dev = sqrt(p->var);
    p->n_terms = terms > 4e9 ? 4000000000u : (uint32_t)terms;
    p->phases = (uint32_t)(m < P ? m : P);
    p->estimator = TG8A_EST_AVAR_P;
    p->status = TG8A_OK;
    double kk = (double)p->n_terms / (double)p->phases;
    p->ci_lo = p->dev * (1.0 - 1.0 / sqrt(2.0 * kk));
    p->ci_hi = p->dev * (1.0 + 1.0 / sqrt(2.0 * kk));
    return 1;
}

/* ARW check of the model unit after T s: the upper end at the octave nearest 1 s (as the
 * library's level_for: nearest on a log scale) */
static int arw_passes(const model_t *md, double T, double tau0, double limit)
{
    double L = floor(T / tau0), r = 1.0 / tau0;
    uint32_t best = 0;
    for (uint32_t k = 1; k < TG8A_OCT_LEVELS; k++) {
        double m = ldexp(1.0, (int)k);
        if (r * r > m * m * 0.5) {
            best = k;
        }
    }
    tg8a_oct_point_t p;
    if (!oct_point(L, best, tau0, md, &p)) {
        return 0;
    }
    return p.ci_hi * sqrt(p.tau) <= limit;
}

static int bi_passes(const model_t *md, double T, double tau0, double limit)
{
    double L = floor(T / tau0);
    tg8a_noise_point_t pts[TG8A_OCT_LEVELS];
    size_t n = 0;
    for (uint32_t k = 0; k < TG8A_OCT_LEVELS; k++) {
        tg8a_oct_point_t p;
        if (!oct_point(L, k, tau0, md, &p)) {
            break;
        }
        pts[n].tau = p.tau;
        pts[n].dev = p.dev;
        pts[n].edf = tg8a_noise_oct_edf(&p);
        n++;
    }
    tg8a_noise_result_t nr;
    if (n == 0 || tg8a_noise_readoff(pts, n, NULL, &nr) != TG8A_OK) {
        return 0;
    }
    const tg8a_noise_est_t *b = &nr.term[TG8A_NOISE_B];
    double v = b->observed ? b->value + b->unc : b->bound;
    return v <= limit;
}

static int bias_passes(const model_t *md, double T, double margin, double limit)
{
    /* the mean of a T-second run wanders by about the Allan deviation at tau = T */
    return 2.0 * sqrt(model_var(md, T)) <= (1.0 - margin) * limit;
}

/* the first T of a geometric grid (8 steps per octave from 1 s) at which the check passes */
static double shortest(int which, const model_t *md, double tau0, double margin, double limit)
{
    for (double T = 1.0; T <= T_MAX; T *= 1.0905077326652577) { /* 2^(1/8) */
        int ok = which == 0   ? bias_passes(md, T, margin, limit)
                 : which == 1 ? arw_passes(md, T, tau0, limit)
                              : bi_passes(md, T, tau0, limit);
        if (ok) {
            /* round up to 2 significant digits, so the number reads as a setting */
            double e = pow(10.0, floor(log10(T)) - 1.0);
            return ceil(T / e) * e;
        }
    }
    return (double)INFINITY;
}

int stfit_check(const lim_t *lim, double rate_hz, double margin, stfit_t *out)
{
    memset(out, 0, sizeof *out);
    if (!(margin > 0.0 && margin < 1.0)) {
        margin = 0.8;
    }
    out->margin = margin;
    out->duration = lim->cfg.duration_s;
    const tg8a_selftest_cfg_t *c = &lim->cfg;
    /* the terms at the simulator's defaults, but none above the margin of its own limit */
    model_t nominal = {SIM_N, SIM_B, SIM_K};
    if (c->max_arw > 0.0 && margin * c->max_arw < nominal.n) {
        nominal.n = margin * c->max_arw;
    }
    if (c->max_bias_instability > 0.0 && margin * c->max_bias_instability < nominal.b) {
        nominal.b = margin * c->max_bias_instability;
    }
    const int keys[3] = {LIM_BIAS_ABS_MAX, LIM_ARW_MAX, LIM_BIAS_INSTABILITY_MAX};
    const double limits[3] = {c->max_abs_bias, c->max_arw, c->max_bias_instability};
    int bad = 0;
    for (int i = 0; i < 3; i++) {
        stfit_key_t *k = &out->k[i];
        k->key = keys[i];
        k->limit = limits[i];
        k->given = limits[i] > 0.0;
        if (!k->given) {
            k->fits = 1;
            continue;
        }
        /* the term under test at the margin of its limit */
        model_t md = nominal;
        if (i == 1) {
            md.n = margin * limits[i];
        } else if (i == 2) {
            md.b = margin * limits[i];
        }
        k->t_min = shortest(i, &md, 1.0 / rate_hz, margin, limits[i]);
        k->fits = out->duration > 0.0 && out->duration >= k->t_min;
        bad += !k->fits;
    }
    return bad;
}

void stfit_time_text(double t, char *buf, size_t len)
{
    if (isfinite(t)) {
        snprintf(buf, len, "%.6g s", t);
    } else {
        snprintf(buf, len, "more than %.0e s", T_MAX);
    }
}
