/* Test record simulator; see tg8a_sim.h. The generator is host/sim/rng.c. */
#include "tg8a_sim.h"

#include <math.h>

void tsim_init(tsim_t *g, const tsim_model_t *m, uint64_t seed)
{
    g->m = *m;
    if (g->m.rho <= 1.0) {
        g->m.rho = 4.0;
    }
    rng_seed(&g->rng, seed);
    g->angle = 0.0;
    g->prev_floor = 0.0;
    g->rrw = 0.0;
    g->n = 0;
    g->n_gm = 0;
    if (m->B > 0.0) {
        double var = m->B * m->B * log(g->m.rho) / 3.141592653589793;
        for (double T = m->gm_lo; T <= m->gm_hi * 1.0001 && g->n_gm < TSIM_MAX_GM; T *= g->m.rho) {
            int j = g->n_gm++;
            /* update period: the largest power of two not above T / (16 tau0) */
            uint64_t hold = 1;
            while ((double)(hold * 2) * m->tau0 * 16.0 <= T) {
                hold *= 2;
            }
            double a = exp(-(double)hold * m->tau0 / T);
            g->gm_hold[j] = hold;
            g->gm_a[j] = a;
            g->gm_w[j] = sqrt(var * (1.0 - a * a));
            g->gm_x[j] = sqrt(var) * rng_gauss(&g->rng); /* stationary start */
        }
    }
    /* the first sample's reference: floor of the initial angle (plus its white error) */
    double e0 = m->q_white > 0.0 ? m->q_white * rng_gauss(&g->rng) : 0.0;
    g->prev_floor = floor(e0 / m->delta);
}

int32_t tsim_next(tsim_t *g)
{
    const tsim_model_t *m = &g->m;
    double rate = m->bias + m->R * m->tau0 * (double)g->n;
    if (m->N > 0.0) {
        rate += m->N / sqrt(m->tau0) * rng_gauss(&g->rng);
    }
    if (m->K > 0.0) {
        g->rrw += m->K * sqrt(m->tau0) * rng_gauss(&g->rng);
        rate += g->rrw;
    }
    for (int j = 0; j < g->n_gm; j++) {
        if ((g->n & (g->gm_hold[j] - 1)) == 0 && g->n > 0) {
            g->gm_x[j] = g->gm_a[j] * g->gm_x[j] + g->gm_w[j] * rng_gauss(&g->rng);
        }
        rate += g->gm_x[j];
    }
    g->angle += rate * m->tau0;
    double e = m->q_white > 0.0 ? m->q_white * rng_gauss(&g->rng) : 0.0;
    double fl = floor((g->angle + e) / m->delta);
    double c = fl - g->prev_floor;
    g->prev_floor = fl;
    g->n++;
    return (int32_t)c;
}

double tsim_scale(const tsim_t *g)
{
    return g->m.delta / g->m.tau0;
}

void tsim_truth(const tsim_model_t *m, double truth[5])
{
    truth[0] = sqrt(m->q_white * m->q_white + m->delta * m->delta / 12.0);
    truth[1] = m->N;
    truth[2] = m->B;
    truth[3] = m->K;
    truth[4] = m->R;
}
