/* Test record simulator; see tg8a_sim.h. */
#include "tg8a_sim.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

void tsim_rng_seed(tsim_rng_t *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&seed);
    }
    r->have_spare = 0;
    r->spare = 0.0;
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t tsim_rng_u64(tsim_rng_t *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5u, 7) * 9u;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double tsim_rng_uniform(tsim_rng_t *r)
{
    return (double)(tsim_rng_u64(r) >> 11) * 0x1.0p-53;
}

double tsim_rng_gauss(tsim_rng_t *r)
{
    if (r->have_spare) {
        r->have_spare = 0;
        return r->spare;
    }
    double u, v, s;
    do {
        u = 2.0 * tsim_rng_uniform(r) - 1.0;
        v = 2.0 * tsim_rng_uniform(r) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    double f = sqrt(-2.0 * log(s) / s);
    r->spare = v * f;
    r->have_spare = 1;
    return u * f;
}

void tsim_init(tsim_t *g, const tsim_model_t *m, uint64_t seed)
{
    g->m = *m;
    if (g->m.rho <= 1.0) {
        g->m.rho = 4.0;
    }
    tsim_rng_seed(&g->rng, seed);
    g->angle = 0.0;
    g->prev_floor = 0.0;
    g->rrw = 0.0;
    g->n = 0;
    g->n_gm = 0;
    if (m->B > 0.0) {
        double var = m->B * m->B * log(g->m.rho) / 3.141592653589793;
        for (double T = m->gm_lo; T <= m->gm_hi * 1.0001 && g->n_gm < SIM_MAX_GM; T *= g->m.rho) {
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
            g->gm_x[j] = sqrt(var) * tsim_rng_gauss(&g->rng); /* stationary start */
        }
    }
    /* the first sample's reference: floor of the initial angle (plus its white error) */
    double e0 = m->q_white > 0.0 ? m->q_white * tsim_rng_gauss(&g->rng) : 0.0;
    g->prev_floor = floor(e0 / m->delta);
}

int32_t tsim_next(tsim_t *g)
{
    const tsim_model_t *m = &g->m;
    double rate = m->bias + m->R * m->tau0 * (double)g->n;
    if (m->N > 0.0) {
        rate += m->N / sqrt(m->tau0) * tsim_rng_gauss(&g->rng);
    }
    if (m->K > 0.0) {
        g->rrw += m->K * sqrt(m->tau0) * tsim_rng_gauss(&g->rng);
        rate += g->rrw;
    }
    for (int j = 0; j < g->n_gm; j++) {
        if ((g->n & (g->gm_hold[j] - 1)) == 0 && g->n > 0) {
            g->gm_x[j] = g->gm_a[j] * g->gm_x[j] + g->gm_w[j] * tsim_rng_gauss(&g->rng);
        }
        rate += g->gm_x[j];
    }
    g->angle += rate * m->tau0;
    double e = m->q_white > 0.0 ? m->q_white * tsim_rng_gauss(&g->rng) : 0.0;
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
