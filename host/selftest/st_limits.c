/* Self-test limits files; see st_limits.h. */
#include "selftest/st_limits.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/util.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"

const char *const lim_key_name[LIM_N_KEYS] = {
    "duration_min_s", "warmup_s", "bias_abs_max", "arw_max", "bias_instability_max",
    "temp_min",       "temp_max", "invalid_fraction_max", "frame_errors_max"};

/* What a key accepts, for the message of a bad value. */
static const char *const lim_key_want[LIM_N_KEYS] = {
    "a positive number of seconds", "a number of seconds >= 0", "a positive number",
    "a positive number", "a positive number", "a number (degC)", "a number (degC)",
    "a fraction in 0..1", "a whole number >= 0 or off"};

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) {
        s++;
    }
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) {
        *--e = '\0';
    }
    return s;
}

/* Sets one key from its text; 0, or -1 when the value is not what the key accepts. */
static int set_key(lim_t *l, lim_key_t k, const char *v)
{
    tg8a_selftest_cfg_t *c = &l->cfg;
    if (k == LIM_FRAME_ERRORS_MAX) {
        uint64_t u;
        if (strcmp(v, "off") == 0) {
            c->max_frame_errors = UINT32_MAX;
            return 0;
        }
        if (v[0] < '0' || v[0] > '9' || util_parse_u64(v, UINT32_MAX - 1u, &u) != 0) {
            return -1;
        }
        c->max_frame_errors = (uint32_t)u;
        return 0;
    }
    double x;
    if (util_parse_double(v, &x) != 0) {
        return -1;
    }
    switch (k) {
    case LIM_DURATION_MIN_S:
        if (!(x > 0.0)) {
            return -1;
        }
        c->duration_s = x;
        break;
    case LIM_WARMUP_S:
        if (!(x >= 0.0)) {
            return -1;
        }
        c->warmup_s = x;
        break;
    case LIM_BIAS_ABS_MAX:
    case LIM_ARW_MAX:
    case LIM_BIAS_INSTABILITY_MAX:
        if (!(x > 0.0)) {
            return -1; /* 0 would disable the check in the library's terms: leave the key out */
        }
        if (k == LIM_BIAS_ABS_MAX) {
            c->max_abs_bias = x;
        } else if (k == LIM_ARW_MAX) {
            c->max_arw = x;
        } else {
            c->max_bias_instability = x;
        }
        break;
    case LIM_TEMP_MIN:
        c->temp_min = x;
        break;
    case LIM_TEMP_MAX:
        c->temp_max = x;
        break;
    case LIM_INVALID_FRACTION_MAX:
        if (!(x >= 0.0 && x <= 1.0)) {
            return -1;
        }
        /* the library reads 0 as "disabled": none allowed is the smallest positive fraction,
         * which one invalid sample in any run exceeds */
        c->max_invalid_fraction = x > 0.0 ? x : 1e-300;
        break;
    default:
        return -1;
    }
    return 0;
}

/* Copies key k of src into dst (the temperature keys travel as a pair: the library checks
 * them together). */
static void copy_key(tg8a_selftest_cfg_t *dst, const tg8a_selftest_cfg_t *src, lim_key_t k)
{
    switch (k) {
    case LIM_DURATION_MIN_S: dst->duration_s = src->duration_s; break;
    case LIM_WARMUP_S: dst->warmup_s = src->warmup_s; break;
    case LIM_BIAS_ABS_MAX: dst->max_abs_bias = src->max_abs_bias; break;
    case LIM_ARW_MAX: dst->max_arw = src->max_arw; break;
    case LIM_BIAS_INSTABILITY_MAX: dst->max_bias_instability = src->max_bias_instability; break;
    case LIM_TEMP_MIN:
    case LIM_TEMP_MAX:
        dst->temp_min = src->temp_min;
        dst->temp_max = src->temp_max;
        break;
    case LIM_INVALID_FRACTION_MAX: dst->max_invalid_fraction = src->max_invalid_fraction; break;
    default: dst->max_frame_errors = src->max_frame_errors; break;
    }
}

/* The value of key k, for a message. */
static double key_value(const tg8a_selftest_cfg_t *c, lim_key_t k)
{
    switch (k) {
    case LIM_DURATION_MIN_S: return c->duration_s;
    case LIM_WARMUP_S: return c->warmup_s;
    case LIM_BIAS_ABS_MAX: return c->max_abs_bias;
    case LIM_ARW_MAX: return c->max_arw;
    case LIM_BIAS_INSTABILITY_MAX: return c->max_bias_instability;
    case LIM_TEMP_MIN: return c->temp_min;
    case LIM_TEMP_MAX: return c->temp_max;
    case LIM_INVALID_FRACTION_MAX: return c->max_invalid_fraction;
    default: return (double)c->max_frame_errors;
    }
}

/* The library's verdict on a configuration: its own check, so the parser never accepts what the
 * self-test then refuses. The states are scratch (init only fills them). */
static tg8a_status_t library_accepts(const tg8a_selftest_cfg_t *c)
{
    tg8a_selftest_t st;
    tg8a_oct_t oct;
    tg8a_rs_t rs;
    return tg8a_selftest_init(&st, c, &oct, &rs);
}

int lim_check(const lim_t *l, double tau0, char *msg, size_t msglen)
{
    tg8a_selftest_cfg_t all = l->cfg;
    all.tau0 = tau0;
    for (int k = 0; k < LIM_N_KEYS; k++) {
        if (l->line[k] == 0) {
            continue;
        }
        tg8a_selftest_cfg_t one;
        memset(&one, 0, sizeof one);
        one.tau0 = tau0;
        one.max_frame_errors = UINT32_MAX;
        copy_key(&one, &l->cfg, (lim_key_t)k);
        tg8a_status_t s = library_accepts(&one);
        if (s != TG8A_OK) {
            util_errf(msg, msglen,
                      "%s:%u: %s = %g is beyond what the library's self-test accepts at %.10g Hz "
                      "(status %d)%s",
                      l->name, l->line[k], lim_key_name[k], key_value(&l->cfg, (lim_key_t)k),
                      1.0 / tau0, (int)s,
                      k == LIM_DURATION_MIN_S || k == LIM_WARMUP_S
                          ? ": too many samples to count; give a shorter time"
                          : "");
            return -1;
        }
    }
    tg8a_status_t s = library_accepts(&all);
    if (s != TG8A_OK) {
        util_errf(msg, msglen,
                  "%s: the library's self-test rejects these limits together at %.10g Hz (status "
                  "%d)",
                  l->name, 1.0 / tau0, (int)s);
        return -1;
    }
    return 0;
}

int lim_parse(FILE *f, const char *name, lim_t *out, char *msg, size_t msglen)
{
    memset(out, 0, sizeof *out);
    util_errf(out->name, sizeof out->name, "%s", name);
    char *line = NULL;
    size_t cap = 0;
    unsigned ln = 0;
    int rc = -1;
    for (;;) {
        errno = 0;
        ssize_t n = getline(&line, &cap, f);
        if (n < 0) {
            if (ferror(f)) {
                util_errf(msg, msglen, "%s: read error: %s", name, strerror(errno));
                goto out;
            }
            break;
        }
        ln++;
        if (memchr(line, '\0', (size_t)n) != NULL) {
            util_errf(msg, msglen, "%s:%u: a NUL byte (not a text file)", name, ln);
            goto out;
        }
        char *hash = strchr(line, '#');
        if (hash != NULL) {
            *hash = '\0';
        }
        char *s = trim(line);
        if (*s == '\0') {
            continue;
        }
        char *eq = strchr(s, '=');
        if (eq == NULL) {
            util_errf(msg, msglen, "%s:%u: expected key = value, not '%.60s'", name, ln, s);
            goto out;
        }
        *eq = '\0';
        char *key = trim(s), *val = trim(eq + 1);
        int k = -1;
        for (int i = 0; i < LIM_N_KEYS; i++) {
            if (strcmp(key, lim_key_name[i]) == 0) {
                k = i;
            }
        }
        if (k < 0) {
            util_errf(msg, msglen,
                      "%s:%u: unknown key '%.60s' (known: duration_min_s, warmup_s, bias_abs_max, "
                      "arw_max, bias_instability_max, temp_min, temp_max, invalid_fraction_max, "
                      "frame_errors_max)",
                      name, ln, key);
            goto out;
        }
        if (out->line[k] != 0) {
            util_errf(msg, msglen, "%s:%u: %s repeated (first set at line %u)", name, ln,
                      lim_key_name[k], out->line[k]);
            goto out;
        }
        if (*val == '\0' || set_key(out, (lim_key_t)k, val) != 0) {
            util_errf(msg, msglen, "%s:%u: bad value '%.60s' for %s (%s)", name, ln, val,
                      lim_key_name[k], lim_key_want[k]);
            goto out;
        }
        out->line[k] = ln;
    }
    unsigned a = out->line[LIM_TEMP_MIN], b = out->line[LIM_TEMP_MAX];
    if ((a == 0) != (b == 0)) {
        util_errf(msg, msglen, "%s:%u: %s without %s (give both or neither)", name, a ? a : b,
                  a ? "temp_min" : "temp_max", a ? "temp_max" : "temp_min");
        goto out;
    }
    if (a != 0 && !(out->cfg.temp_min < out->cfg.temp_max)) {
        util_errf(msg, msglen, "%s:%u: temp_min %g is not below temp_max %g (line %u)", name,
                  a > b ? a : b, out->cfg.temp_min, out->cfg.temp_max, a > b ? b : a);
        goto out;
    }
    if (lim_check(out, 1.0 / LIM_RATE_MAX_HZ, msg, msglen) != 0) {
        goto out;
    }
    rc = 0;
out:
    free(line);
    return rc;
}

int lim_load(const char *path, lim_t *out, char *msg, size_t msglen)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        util_errf(msg, msglen, "cannot open the limits file %s: %s", path, strerror(errno));
        return -1;
    }
    int rc = lim_parse(f, path, out, msg, msglen);
    fclose(f);
    return rc;
}
