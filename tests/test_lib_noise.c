/* tg8a_noise: the reference vectors, exact model curves, round trips of simulated gyros with known
 * coefficients through tg8a_oct + tg8a_noise, the upper bounds, and argument checking. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats_vectors.h"
#include "tg8a_noise.h"
#include "tg8a_octave.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

static const char term_name[5] = {'Q', 'N', 'B', 'K', 'R'};

/* ---- vectors ----------------------------------------------------------------------------- */

/* The reference (ref/stats_ref.py) runs the same algorithm with libm's log and sqrt; the library
 * uses its own (within 2 ulp). Those differences pass through least-squares solves whose
 * condition numbers reach ~1e6 on these curves: 1e-8 relative covers that with a margin, while a
 * changed rule (a weight, a factor, a region) moves results by percent. */
#define VTOL 1e-8

static void expect_val(sv_t *v, const char *key, double actual)
{
    double e;
    assert_int_equal(sv_expect_double(v, key, &e), 0);
    if (isinf(e) || isnan(e)) {
        if (!(isinf(actual) == isinf(e) && isnan(actual) == isnan(e) && (actual > 0) == (e > 0))) {
            print_error("%s: %s = %.17g, expected %.17g\n", v->name, key, actual, e);
            fail();
        }
        return;
    }
    tg8a_assert_close_at(actual, e, 1e-300, VTOL, key, __FILE__, __LINE__);
}

static void expect_exact(sv_t *v, const char *key, long long actual)
{
    sv_i128_t e;
    assert_int_equal(sv_expect_int(v, key, &e), 0);
    if ((sv_i128_t)actual != e) {
        print_error("%s: %s = %lld, expected %lld\n", v->name, key, actual, (long long)e);
        fail();
    }
}

static void check_terms(sv_t *v, const char *prefix, const tg8a_noise_result_t *r, int readoff)
{
    char k[48];
    for (int t = 0; t < 5; t++) {
        const tg8a_noise_est_t *e = &r->term[t];
#define KEY(field) (snprintf(k, sizeof k, "%s_%c_%s", prefix, term_name[t], field), k)
        expect_exact(v, KEY("observed"), e->observed);
        expect_val(v, KEY("value"), e->value);
        expect_val(v, KEY("unc"), e->unc);
        expect_val(v, KEY("bound"), e->bound);
        expect_val(v, KEY("tau_lo"), e->tau_lo);
        expect_val(v, KEY("tau_hi"), e->tau_hi);
        expect_exact(v, KEY("n_points"), e->n_points);
        if (readoff) {
            expect_val(v, KEY("tau"), e->tau);
            expect_val(v, KEY("contam"), e->contam);
        }
#undef KEY
    }
}

static void check_noise_vector(const char *path)
{
    sv_t v;
    assert_int_equal(sv_load(path, &v), 0);
    tg8a_noise_point_t pts[TG8A_NOISE_MAX_POINTS];
    assert_true(v.n_items <= TG8A_NOISE_MAX_POINTS);
    for (size_t i = 0; i < v.n_items; i++) {
        pts[i].tau = v.items[i].d[0];
        pts[i].dev = v.items[i].d[1];
        pts[i].edf = v.items[i].d[2];
    }
    tg8a_noise_cfg_t cfg = {sv_param(&v, "slope_tol", 0), sv_param(&v, "slope_unc_max", 0),
                            (uint32_t)sv_param(&v, "min_points", 0), sv_param(&v, "contam_max", 0),
                            sv_param(&v, "bound_z", 0), sv_param(&v, "fit_floor", 0),
                            sv_param(&v, "fit_corr", 0), sv_param(&v, "fit_z", 0),
                            (uint32_t)sv_param(&v, "fit_iter", 0)};
    tg8a_noise_result_t r;
    assert_int_equal(tg8a_noise_readoff(pts, v.n_items, &cfg, &r), TG8A_OK);
    assert_int_equal(r.n_points, v.n_items);
    check_terms(&v, "ro", &r, 1);
    sv_i128_t fst;
    assert_int_equal(sv_expect_int(&v, "fit_status", &fst), 0);
    tg8a_status_t st = tg8a_noise_fit(pts, v.n_items, &cfg, &r);
    assert_int_equal(st, (int)fst);
    if (st == TG8A_OK) {
        check_terms(&v, "fit", &r, 0);
        char k[32];
        for (int j = 0; j < 5; j++) {
            snprintf(k, sizeof k, "fit_coef%d", j);
            expect_val(&v, k, r.coef[j]);
            snprintf(k, sizeof k, "fit_sd%d", j);
            expect_val(&v, k, r.coef_sd[j]);
        }
        expect_val(&v, "fit_chi2_dof", r.chi2_dof);
        expect_exact(&v, "fit_dof", r.dof);
        expect_exact(&v, "fit_rounds", r.rounds);
    }
    assert_int_equal(sv_unused(&v), 0);
    sv_free(&v);
}

static void vectors(void **state)
{
    (void)state;
    char **paths;
    int n = tg8a_test_list(tg8a_test_path("vectors/stats"), ".stats", &paths);
    assert_true(n > 0);
    int done = 0;
    for (int i = 0; i < n; i++) {
        if (strstr(paths[i], "/noise_") != NULL) {
            check_noise_vector(paths[i]);
            done++;
        }
    }
    tg8a_test_list_free(paths, n);
    assert_true(done >= 10); /* the generator writes 10 noise cases */
}

/* ---- exact model curves ------------------------------------------------------------------ */

static double model_dev(double tau, const double c[5])
{
    return sqrt(3.0 * c[0] * c[0] / (tau * tau) + c[1] * c[1] / tau +
                0.4412712003053032 * c[2] * c[2] + c[3] * c[3] * tau / 3.0 +
                c[4] * c[4] * tau * tau / 2.0);
}

static size_t model_curve(tg8a_noise_point_t *p, const double c[5], double tau0, int levels,
                          double edf)
{
    for (int k = 0; k < levels; k++) {
        p[k].tau = tau0 * ldexp(1.0, k);
        p[k].dev = model_dev(p[k].tau, c);
        p[k].edf = edf;
    }
    return (size_t)levels;
}

/* One term alone: the read-off lines of IEEE 952 give it back exactly (the curve is that line),
 * with zero contamination, and the other four are not observed. */
static void readoff_single_terms(void **state)
{
    (void)state;
    for (int t = 0; t < 5; t++) {
        double c[5] = {0, 0, 0, 0, 0};
        c[t] = 0.01 * (t + 1);
        tg8a_noise_point_t p[20];
        size_t n = model_curve(p, c, 0.01, 20, 1e12);
        tg8a_noise_result_t r;
        assert_int_equal(tg8a_noise_readoff(p, n, NULL, &r), TG8A_OK);
        for (int u = 0; u < 5; u++) {
            const tg8a_noise_est_t *e = &r.term[u];
            if (u == t) {
                assert_true(e->observed);
                /* the line through any point, read at the IEEE tau: exact up to rounding */
                assert_close(e->value, c[t], 0.0, 1e-13);
                assert_close(e->contam, 0.0, 1e-12, 0.0);
                /* edf 1e12: statistical uncertainty 1/sqrt(2e12) relative */
                assert_close(e->unc, c[t] / sqrt(2e12), 0.0, 1e-6);
                assert_int_equal(e->n_points, 20);
                assert_close(e->tau_lo, 0.01, 0.0, 0.0);
                /* the bound: the point estimate times the z = 4 upper factor (~1 + 4.2e-6) */
                assert_true(e->bound >= c[t] && e->bound < c[t] * (1.0 + 1e-5));
            } else {
                assert_false(e->observed);
                assert_close(e->value, 0.0, 0.0, 0.0);
                assert_close(e->unc, 0.0, 0.0, 0.0);
                assert_true(e->bound > 0.0); /* a positive curve bounds, never proves zero */
            }
        }
    }
}

/* The fit of an exact five-term curve returns the five coefficients (no noise, no model error). */
static void fit_exact_model(void **state)
{
    (void)state;
    const double c[5] = {2.7e-3, 0.01, 0.01, 3e-3, 1e-4};
    tg8a_noise_point_t p[24];
    size_t n = model_curve(p, c, 0.01, 24, 1e6);
    tg8a_noise_result_t r;
    assert_int_equal(tg8a_noise_fit(p, n, NULL, &r), TG8A_OK);
    for (int t = 0; t < 5; t++) {
        assert_true(r.term[t].observed);
        /* the weighted residual is zero at the truth; rounding in a 5-column solve of condition
         * ~1e5 leaves ~1e-11 */
        assert_close(r.term[t].value, c[t], 0.0, 1e-9);
        assert_close(r.coef[t], c[t] * c[t], 0.0, 2e-9);
        assert_true(r.term[t].unc > 0.0 && r.term[t].unc < 0.05 * c[t]);
    }
    assert_close(r.chi2_dof, 0.0, 1e-15, 0.0);
    assert_int_equal(r.dof, 24 - 5);
    assert_int_equal(r.rounds, 1);
}

/* An absent term at the bound: pure white noise leaves Q, B, K, R out of the fit with their
 * curve bounds, and the bounds follow the rule in the header exactly. */
static void unobserved_bounds(void **state)
{
    (void)state;
    const double c[5] = {0, 0.02, 0, 0, 0};
    tg8a_noise_point_t p[16];
    size_t n = model_curve(p, c, 1.0, 16, 0);
    for (size_t i = 0; i < n; i++) {
        p[i].edf = 65536.0 / p[i].tau; /* like a record of 2^16 samples */
    }
    tg8a_noise_result_t ro, fit;
    assert_int_equal(tg8a_noise_readoff(p, n, NULL, &ro), TG8A_OK);
    assert_int_equal(tg8a_noise_fit(p, n, NULL, &fit), TG8A_OK);
    for (int t = 0; t < 5; t++) {
        /* both methods report the same bound */
        assert_close(ro.term[t].bound, fit.term[t].bound, 0.0, 0.0);
        /* the rule: min over points of dev / sqrt(q^3) * h(tau), q = 1 - a - 4 sqrt(a) */
        double best = INFINITY;
        for (size_t i = 0; i < n; i++) {
            double a = 2.0 / (9.0 * p[i].edf), q = 1.0 - a - 4.0 * sqrt(a);
            if (q <= 0.0) {
                continue;
            }
            const double h[5] = {p[i].tau / sqrt(3.0), sqrt(p[i].tau), 1.0 / 0.6642824702679601,
                                 sqrt(3.0 / p[i].tau), sqrt(2.0) / p[i].tau};
            double b = p[i].dev / sqrt(q * q * q) * h[t];
            best = b < best ? b : best;
        }
        assert_close(ro.term[t].bound, best, 0.0, 1e-14);
        if (t != 1) {
            assert_false(ro.term[t].observed);
            assert_false(fit.term[t].observed);
            assert_close(fit.coef[t], 0.0, 0.0, 0.0); /* at the bound of NNLS */
        }
    }
    assert_true(fit.term[1].observed);
    assert_close(fit.term[1].value, 0.02, 0.0, 1e-12);
    /* N's bound is at the first point (most terms): 0.02 * (1 + ~1.5 * 4 * 0.0018) */
    assert_true(ro.term[1].bound > 0.02 && ro.term[1].bound < 0.0205);
}

/* A zero deviation bounds every term by 0; an all-zero curve has nothing to fit. */
static void zero_deviation(void **state)
{
    (void)state;
    tg8a_noise_point_t p[6];
    for (int i = 0; i < 6; i++) {
        p[i].tau = ldexp(1.0, i);
        p[i].dev = 0.0;
        p[i].edf = 50.0;
    }
    tg8a_noise_result_t r;
    assert_int_equal(tg8a_noise_readoff(p, 6, NULL, &r), TG8A_OK);
    for (int t = 0; t < 5; t++) {
        assert_false(r.term[t].observed);
        assert_close(r.term[t].bound, 0.0, 0.0, 0.0);
    }
    assert_int_equal(tg8a_noise_fit(p, 6, NULL, &r), TG8A_E_NODATA);
}

/* Two terms whose valley looks flat over three octaves (N and K around their crossing): B must
 * not be invented. The curve is exact, so only the rules can be at fault. */
static void no_fake_flat_region(void **state)
{
    (void)state;
    const double c[5] = {0, 0.01, 0, 4.8e-3, 0};
    for (int shift = 0; shift < 8; shift++) { /* every alignment of the grid to the minimum */
        tg8a_noise_point_t p[20];
        size_t n = model_curve(p, c, 0.01 * pow(2.0, shift / 8.0), 20, 1e4);
        tg8a_noise_result_t ro, fit;
        assert_int_equal(tg8a_noise_readoff(p, n, NULL, &ro), TG8A_OK);
        assert_int_equal(tg8a_noise_fit(p, n, NULL, &fit), TG8A_OK);
        assert_false(ro.term[TG8A_NOISE_B].observed);
        assert_false(fit.term[TG8A_NOISE_B].observed);
        assert_true(fit.term[TG8A_NOISE_N].observed && fit.term[TG8A_NOISE_K].observed);
    }
}

/* ---- round trips ------------------------------------------------------------------------- */

/* Records of 2^18 samples at tau0 = 0.01 s with known coefficients (tests/support/tg8a_sim.h),
 * analysed by the cascade (P-phase Allan deviation of the variant under test) and both methods.
 *
 * What is checked, per record and term:
 *   - an absent term is never observed, by either method;
 *   - every term's upper bound is at least its true value;
 *   - an observed term lies within TOL_Z = 4 of its stated uncertainties of the truth.
 * Over all records of a scenario (in the full run):
 *   - the terms the scenario is built to show are observed: by the fit in >= 90 % of records,
 *     by the read-off (more conservative by design) in >= 50 %;
 *   - coverage, pooled per method over all scenarios and terms: >= 60 % within 1 u and >= 90 %
 *     within 2 u (a Gaussian error with honest u gives 68 % / 95 %); per (scenario, method, term)
 *     with at least 8 observations only a floor that 16 records can resolve: >= 25 % within 1 u
 *     and >= 75 % within 2 u (a term whose true coverage were 47 % would still pass with 97 %
 *     probability; one that is clearly too confident would not).
 * The read-off's u includes its contamination bound and is conservative (coverage 90-100 %); the
 * fit's calibration (fit_corr, the slope-dependent weight, the 2/3 edf of non-overlapped terms)
 * was set on records like these. Measured with 40 seeds per scenario (TG8A_NOISE_SEEDS=40),
 * pooled: read-off 95-97 % / 100 %, fit 78-85 % / 99 % over the four variants. The weakest single
 * terms are the fit's K (57-70 % / 93-100 %) and, in the non-overlapped p1 build, the fit's
 * flicker B (47-57 % / 95-97 %). The test prints its own numbers.
 *
 * Seeds: 16 per scenario in the sanitizer build; the valgrind build (no __SANITIZE_ADDRESS__)
 * runs 1 per scenario and checks only the per-record rules, to keep its run time modest.
 * TG8A_NOISE_SEEDS overrides both. */
#define TOL_Z 4.0

typedef struct {
    const char *name;
    tsim_model_t m;
    unsigned fit_req; /* bit t: the fit must observe term t */
    unsigned ro_req;  /* bit t: the read-off must observe term t */
} scenario_t;

#define BIT(t) (1u << (t))

static int n_seeds(void)
{
    const char *e = getenv("TG8A_NOISE_SEEDS");
    if (e != NULL && atoi(e) > 0) {
        return atoi(e);
    }
#ifdef __SANITIZE_ADDRESS__
    return 16;
#else
    return 1;
#endif
}

typedef struct {
    int obs, c1, c2;
} cover_t;

static void round_trips(void **state)
{
    (void)state;
    const double tau0 = 0.01, N = 0.01, d = 1e-3 * N * sqrt(tau0);
    /* {tau0, delta, q_white, N, B, gm_lo, gm_hi, rho, K, R, bias} */
    const scenario_t sc[] = {
        {"N+K", {tau0, d, 0, N, 0, 0, 0, 0, 4.8e-3, 0, 0.3}, BIT(1) | BIT(3), BIT(1) | BIT(3)},
        {"N+B", {tau0, d, 0, N, 0.0266, 0.01, 5e4, 4, 0, 0, -0.2}, BIT(1) | BIT(2),
         BIT(1) | BIT(2)},
        {"Q+N", {tau0, d, 2.7e-3, N, 0, 0, 0, 0, 0, 0, 0}, BIT(0) | BIT(1), BIT(0) | BIT(1)},
        {"N+R", {tau0, d, 0, N, 0, 0, 0, 0, 0, 3.4e-3, 0}, BIT(1) | BIT(4), BIT(1) | BIT(4)},
        /* K present but masked by B: not observed, and its bound must hold */
        {"N+B+k", {tau0, d, 0, N, 0.0266, 0.01, 5e4, 4, 3e-4, 0, 0}, BIT(1) | BIT(2),
         BIT(1) | BIT(2)},
        {"all", {tau0, d, 2.7e-3, N, 0.01, 0.01, 5e4, 4, 3e-4, 1e-5, 0}, BIT(0) | BIT(1) | BIT(2),
         BIT(0)},
    };
    const int seeds = n_seeds();
    const int full = seeds >= 8;
    cover_t pooled[2] = {{0, 0, 0}, {0, 0, 0}};
    for (size_t s = 0; s < sizeof sc / sizeof sc[0]; s++) {
        double truth[5];
        tsim_truth(&sc[s].m, truth);
        cover_t cov[2][5];
        memset(cov, 0, sizeof cov);
        for (int seed = 0; seed < seeds; seed++) {
            tsim_t g;
            tsim_init(&g, &sc[s].m, 1000u + (uint64_t)seed);
            tg8a_oct_cfg_t oc = {tsim_scale(&g), tau0, 0, 0};
            tg8a_oct_t o;
            assert_int_equal(tg8a_oct_init(&o, &oc), TG8A_OK);
            for (long i = 0; i < (1L << 18); i++) {
                assert_int_equal(tg8a_oct_add(&o, tsim_next(&g)), TG8A_OK);
            }
            tg8a_oct_point_t op[TG8A_OCT_LEVELS];
            size_t no, nn;
            assert_int_equal(tg8a_oct_get_all(&o, TG8A_EST_AVAR_P, op, TG8A_OCT_LEVELS, &no),
                             TG8A_OK);
            tg8a_noise_point_t np[TG8A_OCT_LEVELS];
            assert_int_equal(tg8a_noise_points_from_oct(op, no, np, TG8A_OCT_LEVELS, &nn), TG8A_OK);
            tg8a_noise_result_t r[2];
            assert_int_equal(tg8a_noise_readoff(np, nn, NULL, &r[0]), TG8A_OK);
            assert_int_equal(tg8a_noise_fit(np, nn, NULL, &r[1]), TG8A_OK);
            for (int m = 0; m < 2; m++) {
                for (int t = 0; t < 5; t++) {
                    const tg8a_noise_est_t *e = &r[m].term[t];
                    if (!(e->bound >= truth[t])) {
                        print_error("%s seed %d %s %c: bound %.6g below the truth %.6g\n",
                                    sc[s].name, seed, m ? "fit" : "read-off", term_name[t],
                                    e->bound, truth[t]);
                        fail();
                    }
                    if (!e->observed) {
                        continue;
                    }
                    /* absent: the simulator's Q is only its quantization, 1e-5 of N's scale */
                    if (truth[t] < 1e-5) {
                        print_error("%s seed %d %s: %c observed (%.6g) but absent\n", sc[s].name,
                                    seed, m ? "fit" : "read-off", term_name[t], e->value);
                        fail();
                    }
                    double z = fabs(e->value - truth[t]) / e->unc;
                    if (!(z <= TOL_Z)) {
                        print_error("%s seed %d %s %c: %.6g +- %.3g, truth %.6g (%.2f u)\n",
                                    sc[s].name, seed, m ? "fit" : "read-off", term_name[t],
                                    e->value, e->unc, truth[t], z);
                        fail();
                    }
                    cov[m][t].obs++;
                    cov[m][t].c1 += z <= 1.0;
                    cov[m][t].c2 += z <= 2.0;
                }
            }
        }
        for (int m = 0; m < 2; m++) {
            for (int t = 0; t < 5; t++) {
                const cover_t *c = &cov[m][t];
                unsigned req = m ? sc[s].fit_req : sc[s].ro_req;
                if (c->obs > 0 || ((req >> t) & 1u) || truth[t] >= 1e-5) {
                    print_message("# %-6s %-8s %c: observed %2d/%d, within 1u %2d, 2u %2d\n",
                                  sc[s].name, m ? "fit" : "read-off", term_name[t], c->obs, seeds,
                                  c->c1, c->c2);
                }
                pooled[m].obs += c->obs;
                pooled[m].c1 += c->c1;
                pooled[m].c2 += c->c2;
                if (!full) {
                    continue;
                }
                double need = m ? 0.9 : 0.5;
                if ((req >> t) & 1u) {
                    assert_true(c->obs >= need * seeds);
                }
                if (c->obs >= 8) {
                    assert_true(c->c1 >= 0.25 * c->obs);
                    assert_true(c->c2 >= 0.75 * c->obs);
                }
            }
        }
    }
    for (int m = 0; m < 2; m++) {
        print_message("# round trips (" TG8A_VARIANT ", %d seeds): %s coverage %.0f %% within 1u, "
                      "%.0f %% within 2u over %d estimates\n",
                      seeds, m ? "fit" : "read-off", 100.0 * pooled[m].c1 / pooled[m].obs,
                      100.0 * pooled[m].c2 / pooled[m].obs, pooled[m].obs);
        if (full) {
            assert_true(pooled[m].c1 >= 0.60 * pooled[m].obs);
            assert_true(pooled[m].c2 >= 0.90 * pooled[m].obs);
        }
    }
}

/* ---- conversions, octave points, arguments ----------------------------------------------- */

static void units(void **state)
{
    (void)state;
    /* 1 deg/sqrt(s) = 60 deg/sqrt(h); 1 deg/s = 3600 deg/h; 1 deg/s/sqrt(s) = 3600 * 60 */
    assert_close(tg8a_noise_arw_per_sqrt_h(0.5), 30.0, 0.0, 0.0);
    assert_close(tg8a_noise_bi_per_h(1e-3), 3.6, 0.0, 1e-15);
    assert_close(tg8a_noise_rrw_per_h_sqrt_h(1e-4), 21.6, 0.0, 1e-15);
    assert_close(tg8a_noise_ramp_per_h2(1e-6), 12.96, 0.0, 1e-15);
    assert_close(tg8a_noise_deg_to_rad(180.0), M_PI, 0.0, 1e-16);
    assert_close(tg8a_noise_rad_to_deg(M_PI), 180.0, 0.0, 1e-16);
}

static void points_from_oct(void **state)
{
    (void)state;
    tg8a_oct_point_t in[4];
    memset(in, 0, sizeof in);
    for (int i = 0; i < 4; i++) {
        in[i].tau = 0.5 * (i + 1);
        in[i].dev = 1.0 + i;
        in[i].n_terms = 100u * (uint32_t)(i + 1);
        in[i].phases = (uint32_t)(1 << i);
        in[i].status = TG8A_OK;
    }
    in[2].status = TG8A_E_OVERFLOW; /* a frozen level is not used */
    tg8a_noise_point_t out[4];
    size_t n;
    assert_int_equal(tg8a_noise_points_from_oct(in, 4, out, 4, &n), TG8A_OK);
    assert_int_equal(n, 3);
    /* non-overlapped terms count 2/3 (their correlation, see tg8a_noise_oct_edf) */
    assert_close(out[0].edf, 100.0 * 2.0 / 3.0, 0.0, 1e-15);
    assert_close(out[1].edf, 100.0, 0.0, 0.0); /* 200 terms over 2 phases */
    assert_close(out[2].edf, 50.0, 0.0, 0.0);  /* level 3: 400 / 8 */
    assert_close(out[2].tau, 2.0, 0.0, 0.0);
    assert_close(out[2].dev, 4.0, 0.0, 0.0);
    assert_close(tg8a_noise_oct_edf(&in[3]), 50.0, 0.0, 0.0);
    assert_close(tg8a_noise_oct_edf(NULL), 0.0, 0.0, 0.0);
    assert_int_equal(tg8a_noise_points_from_oct(in, 4, out, 2, &n), TG8A_E_SIZE);
    assert_int_equal(n, 2);
    assert_int_equal(tg8a_noise_points_from_oct(NULL, 0, out, 2, &n), TG8A_OK);
    assert_int_equal(n, 0);
    assert_int_equal(tg8a_noise_points_from_oct(NULL, 1, out, 2, &n), TG8A_E_NULL);
    assert_int_equal(tg8a_noise_points_from_oct(in, 4, NULL, 2, &n), TG8A_E_NULL);
    assert_int_equal(tg8a_noise_points_from_oct(in, 4, out, 2, NULL), TG8A_E_NULL);
}

typedef tg8a_status_t (*method_t)(const tg8a_noise_point_t *, size_t, const tg8a_noise_cfg_t *,
                                  tg8a_noise_result_t *);

static void bad_arguments(void **state)
{
    (void)state;
    const method_t methods[2] = {tg8a_noise_readoff, tg8a_noise_fit};
    const double c[5] = {0, 0.01, 0, 0, 0};
    static tg8a_noise_point_t p[TG8A_NOISE_MAX_POINTS + 1];
    model_curve(p, c, 0.001, 8, 100.0);
    tg8a_noise_result_t r;
    for (int m = 0; m < 2; m++) {
        method_t f = methods[m];
        assert_int_equal(f(NULL, 8, NULL, &r), TG8A_E_NULL);
        assert_int_equal(f(p, 8, NULL, NULL), TG8A_E_NULL);
        assert_int_equal(f(p, 0, NULL, &r), TG8A_E_NODATA);
        assert_int_equal(f(p, TG8A_NOISE_MAX_POINTS + 1, NULL, &r), TG8A_E_SIZE);
        assert_int_equal(f(p, 8, NULL, &r), TG8A_OK);
        /* each kind of bad point, restored afterwards */
        const struct {
            int i, field;
            double v;
        } bad[] = {{3, 0, 0.0},  {3, 0, -1.0}, {3, 0, p[2].tau}, {3, 0, NAN}, {3, 0, INFINITY},
                   {3, 1, -1e-9}, {3, 1, NAN},  {3, 1, INFINITY}, {3, 2, 0.0}, {3, 2, -5.0},
                   {3, 2, NAN},  {0, 2, INFINITY}};
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
            tg8a_noise_point_t keep = p[bad[b].i];
            double *fld = bad[b].field == 0 ? &p[bad[b].i].tau
                                            : (bad[b].field == 1 ? &p[bad[b].i].dev
                                                                 : &p[bad[b].i].edf);
            *fld = bad[b].v;
            assert_int_equal(f(p, 8, NULL, &r), TG8A_E_ARG);
            p[bad[b].i] = keep;
        }
        /* bad tuning */
        tg8a_noise_cfg_t cfg;
        double *dfields[] = {&cfg.slope_tol, &cfg.slope_unc_max, &cfg.contam_max, &cfg.bound_z,
                             &cfg.fit_corr, &cfg.fit_z};
        for (size_t k = 0; k < sizeof dfields / sizeof dfields[0]; k++) {
            const double vals[] = {-1.0, NAN, INFINITY};
            for (size_t v = 0; v < 3; v++) {
                memset(&cfg, 0, sizeof cfg);
                *dfields[k] = vals[v];
                assert_int_equal(f(p, 8, &cfg, &r), TG8A_E_ARG);
            }
        }
        memset(&cfg, 0, sizeof cfg);
        cfg.fit_corr = 0.5; /* an inflation below 1 would shrink the covariance */
        assert_int_equal(f(p, 8, &cfg, &r), TG8A_E_ARG);
        memset(&cfg, 0, sizeof cfg);
        cfg.fit_floor = NAN;
        assert_int_equal(f(p, 8, &cfg, &r), TG8A_E_ARG);
        memset(&cfg, 0, sizeof cfg);
        cfg.min_points = 1;
        assert_int_equal(f(p, 8, &cfg, &r), TG8A_E_ARG);
        memset(&cfg, 0, sizeof cfg);
        cfg.fit_iter = 17;
        assert_int_equal(f(p, 8, &cfg, &r), TG8A_E_ARG);
        memset(&cfg, 0, sizeof cfg);
        cfg.fit_floor = -1.0; /* negative: no floor, allowed */
        cfg.fit_iter = 16;
        cfg.min_points = 2;
        assert_int_equal(f(p, 8, &cfg, &r), TG8A_OK);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(vectors),
        cmocka_unit_test(readoff_single_terms),
        cmocka_unit_test(fit_exact_model),
        cmocka_unit_test(unobserved_bounds),
        cmocka_unit_test(zero_deviation),
        cmocka_unit_test(no_fake_flat_region),
        cmocka_unit_test(round_trips),
        cmocka_unit_test(units),
        cmocka_unit_test(points_from_oct),
        cmocka_unit_test(bad_arguments),
    };
    return cmocka_run_group_tests_name("noise_" TG8A_VARIANT, tests, NULL, NULL);
}
