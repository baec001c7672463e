/* One self-test run on the host; see st_run.h. */
#include "selftest/st_run.h"

#include <math.h>
#include <string.h>

#include "tg8a_quant.h"
#include "base/util.h"

int st_run_init(st_run_t *r, const lim_t *lim, double tau0, int integer, double scale,
                int temp_integer, double temp_scale, double resolution, char *msg, size_t msglen)
{
    memset(r, 0, sizeof *r);
    r->integer = integer;
    r->temp_integer = temp_integer;
    r->scale = scale;
    r->temp_scale = temp_scale;
    r->res = integer ? scale : (resolution > 0.0 ? resolution : ST_RUN_RES);
    r->temp_res = temp_integer ? temp_scale : ST_RUN_TEMP_RES;
    tg8a_selftest_cfg_t c = lim->cfg;
    c.scale = r->res;
    c.offset = 0.0;
    c.tau0 = tau0;
    c.temp_scale = r->temp_res;
    c.temp_offset = 0.0;
    tg8a_status_t s = tg8a_selftest_init(&r->st, &c, &r->oct, &r->rs);
    if (s != TG8A_OK) {
        /* name the key when one is to blame at this rate (a log may record a rate faster than
         * the one lim_parse checked at); otherwise it is the input's scale or rate */
        if (lim_check(lim, tau0, msg, msglen) == 0) {
            util_errf(msg, msglen,
                      "the self-test rejected the input's scale %g, temperature scale %g or "
                      "rate %g Hz (status %d)",
                      r->res, r->temp_res, 1.0 / tau0, (int)s);
        }
        return -1;
    }
    return 0;
}

static int state_is(const st_run_t *r, tg8a_selftest_state_t want)
{
    tg8a_selftest_state_t s;
    return tg8a_selftest_state(&r->st, &s) == TG8A_OK && s == want;
}

int st_run_done(const st_run_t *r)
{
    return state_is(r, TG8A_ST_DONE);
}

int st_run_invalid(st_run_t *r)
{
    r->n_in++;
    (void)tg8a_selftest_add_invalid(&r->st);
    return st_run_done(r);
}

int st_run_sample(st_run_t *r, double value, int has_temp, double temp)
{
    int32_t c, tc = 0;
    if (r->integer) {
        c = (int32_t)value; /* an integer code of the input (checked by its reader) */
    } else if (tg8a_quantize_f64(value * r->scale, 1.0 / r->res, &c) != TG8A_OK) {
        r->n_range++;
        return st_run_invalid(r);
    }
    if (has_temp) {
        if (r->temp_integer) {
            tc = (int32_t)temp;
        } else if (tg8a_quantize_f64(temp * r->temp_scale, 1.0 / r->temp_res, &tc) != TG8A_OK) {
            has_temp = 0; /* beyond +-32768 degC: not a temperature */
        }
    }
    r->n_in++;
    (void)(has_temp ? tg8a_selftest_add(&r->st, c, tc) : tg8a_selftest_add_rate(&r->st, c));
    return st_run_done(r);
}

void st_run_gap(st_run_t *r, uint64_t missing)
{
    uint64_t n = missing > 0 ? missing : 1; /* a discontinuity of unknown length is one error */
    r->lost += n;
    (void)tg8a_selftest_gap(&r->st); /* no difference may span the gap */
    (void)tg8a_selftest_report_errors(&r->st, 0u, n > UINT32_MAX ? UINT32_MAX : (uint32_t)n);
}

void st_run_frame_errors(st_run_t *r, uint64_t n)
{
    if (n == 0) {
        return;
    }
    r->crc_errors += n;
    (void)tg8a_selftest_report_errors(&r->st, n > UINT32_MAX ? UINT32_MAX : (uint32_t)n, 0u);
}

int st_run_finish(st_run_t *r, tg8a_selftest_result_t *res, char *msg, size_t msglen)
{
    tg8a_status_t s = TG8A_OK;
    if (!st_run_done(r) && (s = tg8a_selftest_finish(&r->st)) != TG8A_OK) {
        util_errf(msg, msglen, "the self-test could not be finished (status %d)", (int)s);
        return -1;
    }
    if ((s = tg8a_selftest_evaluate(&r->st, res)) != TG8A_OK) {
        util_errf(msg, msglen, "the self-test could not be evaluated (status %d)", (int)s);
        return -1;
    }
    return 0;
}

int st_run_quant_warning(const st_run_t *r, char *buf, size_t len)
{
    if (r->integer) {
        return 0;
    }
    tg8a_oct_point_t p;
    if (tg8a_oct_get(&r->oct, 0, TG8A_EST_AVAR, &p) != TG8A_OK || !(p.dev > 0.0)) {
        return 0;
    }
    double q = r->res / sqrt(12.0);
    if (q <= 1e-3 * p.dev) {
        return 0;
    }
    util_errf(buf, len,
              "warning: the rounding step %.6g (noise %.3g) exceeds 1e-3 of the tau0 deviation "
              "%.6g; give a finer --resolution",
              r->res, q, p.dev);
    return 1;
}
