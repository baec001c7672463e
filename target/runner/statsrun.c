/* The statistics modules against their reference vectors and recorded streams, on the target
 * (QEMU) and on the host: the second runner next to runner.c (which covers the octave cascade).
 *
 *  - runstats: every tests/vectors/stats/runstats_*.stats vector (packed by statspack.py), fed
 *    sample by sample and again in blocks of up to 64 as tests/test_lib_runstats.c does; the
 *    exact sums compared as integers, the read-outs with the host suite's tolerances;
 *  - noise: every noise_*.stats vector, read-off and fit, with the host suite's tolerances;
 *  - a recorded white + rate-random-walk stream (target/firmware/gyro_model.c, integer, the same
 *    on every core) through tg8a_oct and tg8a_noise: its read-outs must be bit-identical to the
 *    host build's, and the white-noise term must be found;
 *  - the self-test on generated units with a temperature channel (a good one, and a biased, a
 *    noisy and a hot one): each verdict as designed, the serialised record printed in hex;
 *  - the LMP encoder/decoder: round trip of every layout, a corrupted stream, the counter wrap.
 *
 * Output: TAP plus "R" lines (every read-out, doubles as raw bits, the records in hex) that
 * target/bitcmp.py compares with the host build of this runner, bit for bit. main returns the
 * number of failed tests. Freestanding: no libc, no libm, no heap; output through io.h.
 */
#include "gyro_model.h"
#include "io.h"
#include "pack_rd.h"
#include "tg8a_crc32.h"
#include "tg8a_lmp.h"
#include "tg8a_noise.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_selftest.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Tolerances of the host suites. tests/test_lib_runstats.c: read-outs are exact integers converted
 * with a few roundings (~1e-15 relative); 1e-12 leaves a margin without letting a wrong formula
 * through; an exactly-zero slope comes out as a rounding residue, so 1e-300 absolute there. */
#define RS_RTOL 1e-12
#define RS_ATOL_ZERO 1e-300
/* tests/test_lib_noise.c: the reference uses libm's log and sqrt, the library its own (within 2
 * ulp), through solves with condition numbers up to ~1e6: 1e-8 relative. */
#define NOISE_VTOL 1e-8
#define NOISE_ATOL 1e-300

#define MAX_DIAG 8
#define MAX_EXPECT 512

extern const uint8_t tg8a_pack[];
extern const uint8_t tg8a_pack_end[];

static uint32_t test_no, failed;

static void tap_named(bool ok, const char *group, const char *vec, uint32_t vec_n,
                      const char *name);

static void tap(bool ok, const char *group, const char *name)
{
    tap_named(ok, group, NULL, 0u, name);
}

/* "ok N - group: [vector: ]name" */
static void tap_named(bool ok, const char *group, const char *vec, uint32_t vec_n,
                      const char *name)
{
    test_no++;
    if (!ok) {
        failed++;
        io_str("not ok ");
    } else {
        io_str("ok ");
    }
    io_u64(test_no);
    io_str(" - ");
    io_str(group);
    io_str(": ");
    if (vec != NULL) {
        io_write(vec, vec_n);
        io_str(": ");
    }
    io_str(name);
    io_str("\n");
}

static bool is_nan(double d)
{
    return d != d;
}

static bool is_inf(double d)
{
    return !is_nan(d) && is_nan(d - d);
}

static double dabs(double x)
{
    return x < 0.0 ? -x : x;
}

/* ------------------------------------------------------------------ one vector */

typedef struct {
    uint32_t kind; /* 1 runstats, 2 noise */
    pstr_t name;
    const uint8_t *params;
    uint32_t n_params;
    const uint8_t *items;
    uint32_t n_items;
    const uint8_t *expect;
    uint32_t n_expect;
} vec_t;

static uint8_t used[MAX_EXPECT];

static void skip_items(rd_t *r, const vec_t *v)
{
    for (uint32_t i = 0; i < v->n_items && !r->bad; i++) {
        if (v->kind == 1u) {
            uint32_t tag = rd_u8(r);
            if (tag == 0u) {
                (void)rd_varint(r);
                (void)rd_varint(r);
            } else if (tag == 1u) {
                (void)rd_varint(r);
            }
        } else {
            r->p += 24;
        }
    }
}

static bool read_vector(rd_t *r, vec_t *v)
{
    v->kind = rd_u8(r);
    v->name = rd_str(r);
    v->n_params = rd_u32(r);
    v->params = r->p;
    for (uint32_t i = 0; i < v->n_params && !r->bad; i++) {
        (void)rd_str(r);
        (void)rd_u64(r);
    }
    v->n_items = rd_u32(r);
    v->items = r->p;
    skip_items(r, v);
    v->n_expect = rd_u32(r);
    v->expect = r->p;
    for (uint32_t i = 0; i < v->n_expect && !r->bad; i++) {
        (void)rd_str(r);
        uint32_t t = rd_u8(r);
        r->p += t == 0u ? 16 : 8;
    }
    if (r->p > r->end) {
        r->bad = true;
    }
    for (uint32_t i = 0; i < MAX_EXPECT; i++) {
        used[i] = 0u;
    }
    return !r->bad && (v->kind == 1u || v->kind == 2u) && v->n_expect <= MAX_EXPECT;
}

static double param(const vec_t *v, const char *key)
{
    rd_t r = {v->params, tg8a_pack_end, false};
    for (uint32_t i = 0; i < v->n_params; i++) {
        pstr_t k = rd_str(&r);
        uint64_t bits = rd_u64(&r);
        if (str_eq(k, key)) {
            return from_bits(bits);
        }
    }
    return 0.0;
}

/* The expectation of a key: its type (0 integer, 1 double) and bytes; marks it used. */
static bool find(const vec_t *v, const char *key, uint32_t *type, const uint8_t **val)
{
    rd_t r = {v->expect, tg8a_pack_end, false};
    for (uint32_t i = 0; i < v->n_expect; i++) {
        pstr_t k = rd_str(&r);
        uint32_t t = rd_u8(&r);
        if (str_eq(k, key)) {
            used[i] = 1u;
            *type = t;
            *val = r.p;
            return true;
        }
        r.p += t == 0u ? 16 : 8;
    }
    return false;
}

typedef struct {
    const char *group;
    const vec_t *v;
    uint32_t failures;
} ctx_t;

static void diag(ctx_t *c, const char *key, const char *what)
{
    c->failures++;
    if (c->failures <= MAX_DIAG) {
        io_str("# ");
        io_str(c->group);
        io_str(".");
        io_write(c->v->name.s, c->v->name.n);
        io_str(" ");
        io_str(key);
        io_str(": ");
        io_str(what);
        io_str("\n");
    }
}

/* A 128-bit two's-complement integer as four 32-bit words, least significant first. */
typedef struct {
    uint32_t w[4];
} i128w_t;

static i128w_t from_i64(int64_t v)
{
    i128w_t x;
    uint64_t u = (uint64_t)v;
    uint32_t ext = v < 0 ? 0xFFFFFFFFu : 0u;
    x.w[0] = (uint32_t)u;
    x.w[1] = (uint32_t)(u >> 32);
    x.w[2] = ext;
    x.w[3] = ext;
    return x;
}

static i128w_t from_u64(uint64_t u)
{
    i128w_t x;
    x.w[0] = (uint32_t)u;
    x.w[1] = (uint32_t)(u >> 32);
    x.w[2] = 0u;
    x.w[3] = 0u;
    return x;
}

static i128w_t from_u96(const tg8a_u96_t *a, bool is_signed)
{
    i128w_t x;
    x.w[0] = a->w[0];
    x.w[1] = a->w[1];
    x.w[2] = a->w[2];
    x.w[3] = is_signed && (a->w[2] >> 31) != 0u ? 0xFFFFFFFFu : 0u;
    return x;
}

static void print_i128(const i128w_t *x)
{
    io_hex32(x->w[3]);
    io_hex32(x->w[2]);
    io_hex32(x->w[1]);
    io_hex32(x->w[0]);
}

static void expect_int(ctx_t *c, const char *key, i128w_t got)
{
    uint32_t t = 0;
    const uint8_t *p = NULL;
    if (!find(c->v, key, &t, &p) || t != 0u) {
        diag(c, key, "no integer expectation");
        return;
    }
    for (unsigned i = 0; i < 4u; i++) {
        uint32_t e = (uint32_t)p[4 * i] | (uint32_t)p[4 * i + 1] << 8 |
                     (uint32_t)p[4 * i + 2] << 16 | (uint32_t)p[4 * i + 3] << 24;
        if (e != got.w[i]) {
            c->failures++;
            if (c->failures <= MAX_DIAG) {
                io_str("# ");
                io_write(c->v->name.s, c->v->name.n);
                io_str(" ");
                io_str(key);
                io_str(": got 0x");
                print_i128(&got);
                io_str(", expected another value\n");
            }
            return;
        }
    }
}

/* |got - e| <= atol + rtol |e| (the host's assert_close); NaN and +-Inf must match exactly. */
static void expect_dbl(ctx_t *c, const char *key, double got, double atol, double rtol)
{
    uint32_t t = 0;
    const uint8_t *p = NULL;
    if (!find(c->v, key, &t, &p) || t != 1u) {
        diag(c, key, "no double expectation");
        return;
    }
    uint64_t eb = 0u;
    for (unsigned i = 0; i < 8u; i++) {
        eb |= (uint64_t)p[i] << (8u * i);
    }
    double e = from_bits(eb);
    bool ok;
    if (is_nan(e)) {
        ok = is_nan(got);
    } else if (is_inf(e)) {
        ok = is_inf(got) && (got > 0.0) == (e > 0.0);
    } else {
        ok = dabs(got - e) <= atol + rtol * dabs(e);
    }
    if (!ok) {
        c->failures++;
        if (c->failures <= MAX_DIAG) {
            io_str("# ");
            io_write(c->v->name.s, c->v->name.n);
            io_str(" ");
            io_str(key);
            io_str(": bits ");
            io_hex64(to_bits(got));
            io_str(", expected ");
            io_hex64(eb);
            io_str("\n");
        }
    }
}

static void expect_unused(ctx_t *c)
{
    for (uint32_t i = 0; i < c->v->n_expect; i++) {
        if (used[i] == 0u) {
            diag(c, "expectations", "not all were checked");
            return;
        }
    }
}

/* Builds "prefix<j>suffix" into buf (j < 100). */
static const char *key_j(char *buf, const char *prefix, uint32_t j, const char *suffix)
{
    size_t n = 0;
    while (prefix[n] != '\0') {
        buf[n] = prefix[n];
        n++;
    }
    if (j >= 10u) {
        buf[n++] = (char)('0' + (int)(j / 10u));
    }
    buf[n++] = (char)('0' + (int)(j % 10u));
    for (size_t i = 0; suffix[i] != '\0'; i++) {
        buf[n++] = suffix[i];
    }
    buf[n] = '\0';
    return buf;
}

static void r_head(const char *group, pstr_t name, const char *what)
{
    io_str("R ");
    io_str(group);
    io_str(".");
    io_write(name.s, name.n);
    io_str(" ");
    io_str(what);
}

static void r_dbl(double d)
{
    io_str(" ");
    io_hex64(to_bits(d));
}

static void r_int(int64_t v)
{
    io_str(" ");
    io_i64(v);
}

/* ------------------------------------------------------------------ runstats vectors */

static tg8a_rs_t rs;

static tg8a_status_t rs_feed(const vec_t *v, bool blocks)
{
    static int32_t rate[64], temp[64];
    tg8a_status_t worst = TG8A_OK;
    rd_t r = {v->items, tg8a_pack_end, false};
    uint32_t i = 0;
    /* one item looked ahead: tag and values */
    uint32_t tag = 0;
    int32_t a = 0, b = 0;
    bool have = false;
    while (i < v->n_items || have) {
        if (!have) {
            tag = rd_u8(&r);
            a = tag <= 1u ? rd_zigzag(&r) : 0;
            b = tag == 0u ? rd_zigzag(&r) : 0;
            i++;
            have = true;
        }
        tg8a_status_t st;
        if (blocks && tag != 2u) {
            /* a run of the same kind, up to 64 samples, as one DMA block */
            uint32_t run_tag = tag;
            size_t n = 0;
            while (have && tag == run_tag && n < 64u) {
                rate[n] = a;
                temp[n] = b;
                n++;
                have = false;
                if (i < v->n_items) {
                    tag = rd_u8(&r);
                    a = tag <= 1u ? rd_zigzag(&r) : 0;
                    b = tag == 0u ? rd_zigzag(&r) : 0;
                    i++;
                    have = true;
                }
            }
            st = tg8a_rs_add_block(&rs, rate, run_tag == 0u ? temp : NULL, n);
        } else {
            st = tag == 0u   ? tg8a_rs_add(&rs, a, b)
                 : tag == 1u ? tg8a_rs_add_rate(&rs, a)
                             : tg8a_rs_add_invalid(&rs);
            have = false;
        }
        if (st != TG8A_OK) {
            worst = st;
        }
        if (r.bad) {
            return TG8A_E_FORMAT;
        }
    }
    return worst;
}

static void run_runstats(const vec_t *v, bool blocks)
{
    ctx_t c = {"runstats", v, 0u};
    for (uint32_t i = 0; i < MAX_EXPECT; i++) {
        used[i] = 0u; /* each feed must check every expectation itself */
    }
    tg8a_rs_cfg_t cfg = {param(v, "scale"),       param(v, "offset"), param(v, "temp_scale"),
                         param(v, "temp_offset"), param(v, "bin_lo"), param(v, "bin_width")};
    if (tg8a_rs_init(&rs, &cfg) != TG8A_OK) {
        diag(&c, "init", "failed");
    }
    if (rs_feed(v, blocks) != TG8A_OK) {
        diag(&c, "add", "a sample was refused");
    }
    const char *feed = blocks ? "blocks" : "samples";
    tg8a_rs_raw_t raw;
    (void)tg8a_rs_raw(&rs, &raw);
    struct {
        const char *key;
        i128w_t v;
    } ints[] = {
        {"r0", from_i64(raw.r0)},
        {"t0", from_i64(raw.t0)},
        {"have_r0", from_i64(raw.have_r0)},
        {"have_t0", from_i64(raw.have_t0)},
        {"pn", from_u64(raw.paired.n)},
        {"psr", from_u96(&raw.paired.sr, true)},
        {"psrr", from_u96(&raw.paired.srr, false)},
        {"st", from_u96(&raw.st, true)},
        {"stt", from_u96(&raw.stt, false)},
        {"srt", from_u96(&raw.srt, true)},
        {"ron", from_u64(raw.rate_only.n)},
        {"rosr", from_u96(&raw.rate_only.sr, true)},
        {"rosrr", from_u96(&raw.rate_only.srr, false)},
        {"rmin", from_i64(raw.rmin)},
        {"rmax", from_i64(raw.rmax)},
        {"tmin", from_i64(raw.tmin)},
        {"tmax", from_i64(raw.tmax)},
        {"n_invalid", from_u64(raw.n_invalid)},
        {"n_under", from_u64(raw.n_under)},
        {"n_over", from_u64(raw.n_over)},
    };
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++) {
        expect_int(&c, ints[i].key, ints[i].v);
    }
    /* R lines after the checks, so that a diagnostic never lands inside one */
    r_head("rs", v->name, feed);
    io_str(" raw");
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++) {
        io_str(" ");
        print_i128(&ints[i].v);
    }
    io_str("\n");
    if (raw.frozen) {
        diag(&c, "frozen", "the sums froze");
    }
    char k[32];
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        tg8a_rs_rsum_t g; /* the bin's exact sums, the open partial included */
        (void)tg8a_rs_raw_bin(&rs, j, &g);
        expect_int(&c, key_j(k, "bin", j, "_n"), from_u64(g.n));
        expect_int(&c, key_j(k, "bin", j, "_sr"), from_u96(&g.sr, true));
        expect_int(&c, key_j(k, "bin", j, "_srr"), from_u96(&g.srr, false));
    }
    r_head("rs", v->name, feed);
    io_str(" binsums");
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        tg8a_rs_rsum_t g;
        (void)tg8a_rs_raw_bin(&rs, j, &g);
        i128w_t n = from_u64(g.n), sr = from_u96(&g.sr, true), srr = from_u96(&g.srr, false);
        io_str(" ");
        print_i128(&n);
        io_str(" ");
        print_i128(&sr);
        io_str(" ");
        print_i128(&srr);
    }
    io_str("\n");

    tg8a_rs_result_t g;
    tg8a_status_t st = tg8a_rs_get(&rs, &g);
    if (st != (g.rate.n > 0u ? TG8A_OK : TG8A_E_NODATA)) {
        diag(&c, "tg8a_rs_get", "unexpected status");
    }
    expect_int(&c, "rate_n", from_u64(g.rate.n));
    expect_dbl(&c, "rate_mean", g.rate.mean, 0.0, RS_RTOL);
    expect_dbl(&c, "rate_std", g.rate.std, 0.0, RS_RTOL);
    expect_dbl(&c, "rate_min", g.rate.min, 0.0, RS_RTOL);
    expect_dbl(&c, "rate_max", g.rate.max, 0.0, RS_RTOL);
    expect_int(&c, "temp_n", from_u64(g.temp.n));
    expect_dbl(&c, "temp_mean", g.temp.mean, 0.0, RS_RTOL);
    expect_dbl(&c, "temp_std", g.temp.std, 0.0, RS_RTOL);
    expect_dbl(&c, "temp_min", g.temp.min, 0.0, RS_RTOL);
    expect_dbl(&c, "temp_max", g.temp.max, 0.0, RS_RTOL);
    expect_int(&c, "n_pairs", from_u64(g.n_pairs));
    expect_dbl(&c, "slope", g.slope, RS_ATOL_ZERO, RS_RTOL);
    expect_dbl(&c, "intercept", g.intercept, RS_ATOL_ZERO, RS_RTOL);
    expect_dbl(&c, "r2", g.r2, RS_ATOL_ZERO, RS_RTOL);
    expect_dbl(&c, "slope_se", g.slope_se, RS_ATOL_ZERO, RS_RTOL);
    expect_int(&c, "fit_status", from_i64(g.fit_status));
    r_head("rs", v->name, feed);
    io_str(" get");
    r_int(st);
    r_int(g.rate.status);
    r_int(g.temp.status);
    r_int(g.fit_status);
    double d[] = {g.rate.mean, g.rate.std, g.rate.min, g.rate.max, g.temp.mean, g.temp.std,
                  g.temp.min, g.temp.max, g.slope,     g.intercept, g.r2,     g.slope_se};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++) {
        r_dbl(d[i]);
    }
    io_str("\n");

    static tg8a_rs_bins_t b;
    if (tg8a_rs_get_bins(&rs, &b) != TG8A_OK) {
        diag(&c, "tg8a_rs_get_bins", "failed");
    }
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        expect_dbl(&c, key_j(k, "bin", j, "_mean"), b.bin[j].mean, 0.0, RS_RTOL);
        expect_dbl(&c, key_j(k, "bin", j, "_std"), b.bin[j].std, 0.0, RS_RTOL);
        expect_dbl(&c, key_j(k, "bin", j, "_lo"), b.bin[j].lo, 0.0, RS_RTOL);
        expect_dbl(&c, key_j(k, "bin", j, "_hi"), b.bin[j].hi, 0.0, RS_RTOL);
        tg8a_rs_rsum_t bs;
        (void)tg8a_rs_raw_bin(&rs, j, &bs);
        if (b.bin[j].status != (b.bin[j].n > 0u ? TG8A_OK : TG8A_E_NODATA) || b.bin[j].n != bs.n) {
            diag(&c, "bin status", "does not match its count");
        }
    }
    r_head("rs", v->name, feed);
    io_str(" bins");
    for (uint32_t j = 0; j < TG8A_RS_TEMP_BINS; j++) {
        r_dbl(b.bin[j].mean);
        r_dbl(b.bin[j].std);
        r_dbl(b.bin[j].lo);
        r_dbl(b.bin[j].hi);
    }
    io_str("\n");
    if (b.n_under != raw.n_under || b.n_over != raw.n_over) {
        diag(&c, "bins", "under/over counts differ from the raw state");
    }
    expect_unused(&c);
    tap_named(c.failures == 0u, "runstats", v->name.s, v->name.n,
              blocks ? "blocks of up to 64" : "per sample");
}

/* ------------------------------------------------------------------ noise vectors */

static tg8a_noise_point_t pts[TG8A_NOISE_MAX_POINTS];
static tg8a_noise_result_t nres;
static const char term_name[TG8A_NOISE_TERMS] = {'Q', 'N', 'B', 'K', 'R'};

/* "<prefix>_<T>_<field>" */
static const char *key_t(char *buf, const char *prefix, uint32_t t, const char *field)
{
    size_t n = 0;
    for (size_t i = 0; prefix[i] != '\0'; i++) {
        buf[n++] = prefix[i];
    }
    buf[n++] = '_';
    buf[n++] = term_name[t];
    buf[n++] = '_';
    for (size_t i = 0; field[i] != '\0'; i++) {
        buf[n++] = field[i];
    }
    buf[n] = '\0';
    return buf;
}

static void print_noise(const char *group, pstr_t name, const char *what,
                        const tg8a_noise_result_t *r, tg8a_status_t st)
{
    r_head(group, name, what);
    r_int(st);
    r_int(r->n_points);
    for (uint32_t t = 0; t < TG8A_NOISE_TERMS; t++) {
        const tg8a_noise_est_t *e = &r->term[t];
        r_int(e->observed);
        r_dbl(e->value);
        r_dbl(e->unc);
        r_dbl(e->bound);
        r_dbl(e->tau);
        r_dbl(e->tau_lo);
        r_dbl(e->tau_hi);
        r_dbl(e->contam);
        r_int(e->n_points);
    }
    for (uint32_t t = 0; t < TG8A_NOISE_TERMS; t++) {
        r_dbl(r->coef[t]);
        r_dbl(r->coef_sd[t]);
    }
    r_dbl(r->chi2_dof);
    r_int(r->dof);
    r_int(r->rounds);
    io_str("\n");
}

static void check_terms(ctx_t *c, const char *prefix, const tg8a_noise_result_t *r, bool readoff)
{
    char k[48];
    for (uint32_t t = 0; t < TG8A_NOISE_TERMS; t++) {
        const tg8a_noise_est_t *e = &r->term[t];
        expect_int(c, key_t(k, prefix, t, "observed"), from_i64(e->observed));
        expect_dbl(c, key_t(k, prefix, t, "value"), e->value, NOISE_ATOL, NOISE_VTOL);
        expect_dbl(c, key_t(k, prefix, t, "unc"), e->unc, NOISE_ATOL, NOISE_VTOL);
        expect_dbl(c, key_t(k, prefix, t, "bound"), e->bound, NOISE_ATOL, NOISE_VTOL);
        expect_dbl(c, key_t(k, prefix, t, "tau_lo"), e->tau_lo, NOISE_ATOL, NOISE_VTOL);
        expect_dbl(c, key_t(k, prefix, t, "tau_hi"), e->tau_hi, NOISE_ATOL, NOISE_VTOL);
        expect_int(c, key_t(k, prefix, t, "n_points"), from_u64(e->n_points));
        if (readoff) {
            expect_dbl(c, key_t(k, prefix, t, "tau"), e->tau, NOISE_ATOL, NOISE_VTOL);
            expect_dbl(c, key_t(k, prefix, t, "contam"), e->contam, NOISE_ATOL, NOISE_VTOL);
        }
    }
}

static void run_noise(const vec_t *v)
{
    ctx_t c = {"noise", v, 0u};
    rd_t r = {v->items, tg8a_pack_end, false};
    uint32_t n = v->n_items <= TG8A_NOISE_MAX_POINTS ? v->n_items : TG8A_NOISE_MAX_POINTS;
    for (uint32_t i = 0; i < n; i++) {
        pts[i].tau = from_bits(rd_u64(&r));
        pts[i].dev = from_bits(rd_u64(&r));
        pts[i].edf = from_bits(rd_u64(&r));
    }
    if (n != v->n_items) {
        diag(&c, "points", "more than TG8A_NOISE_MAX_POINTS");
    }
    tg8a_noise_cfg_t cfg = {param(v, "slope_tol"),  param(v, "slope_unc_max"),
                            (uint32_t)param(v, "min_points"), param(v, "contam_max"),
                            param(v, "bound_z"),    param(v, "fit_floor"),
                            param(v, "fit_corr"),   param(v, "fit_z"),
                            (uint32_t)param(v, "fit_iter")};
    tg8a_status_t st = tg8a_noise_readoff(pts, n, &cfg, &nres);
    if (st != TG8A_OK || nres.n_points != n) {
        diag(&c, "tg8a_noise_readoff", "failed");
    }
    check_terms(&c, "ro", &nres, true);
    print_noise("noise", v->name, "readoff", &nres, st);
    st = tg8a_noise_fit(pts, n, &cfg, &nres);
    expect_int(&c, "fit_status", from_i64(st));
    if (st == TG8A_OK) {
        char k[32];
        check_terms(&c, "fit", &nres, false);
        for (uint32_t j = 0; j < TG8A_NOISE_TERMS; j++) {
            expect_dbl(&c, key_j(k, "fit_coef", j, ""), nres.coef[j], NOISE_ATOL, NOISE_VTOL);
            expect_dbl(&c, key_j(k, "fit_sd", j, ""), nres.coef_sd[j], NOISE_ATOL, NOISE_VTOL);
        }
        expect_dbl(&c, "fit_chi2_dof", nres.chi2_dof, NOISE_ATOL, NOISE_VTOL);
        expect_int(&c, "fit_dof", from_u64(nres.dof));
        expect_int(&c, "fit_rounds", from_u64(nres.rounds));
    }
    print_noise("noise", v->name, "fit", &nres, st);
    expect_unused(&c);
    tap_named(c.failures == 0u, "noise", v->name.s, v->name.n, "read-off and fit");
}

/* ------------------------------------------------------------------ recorded streams */

static tg8a_oct_t oct;
static tg8a_oct_point_t opts_all[TG8A_OCT_LEVELS];
static gyro_model_t gyro;

static pstr_t name_of(const char *s)
{
    pstr_t p;
    p.s = s;
    p.n = 0u;
    while (s[p.n] != '\0') {
        p.n++;
    }
    return p;
}

/* A CRC-32 over the samples' little-endian bytes: both builds print it, so the bit comparison
 * also proves they fed the same stream. */
static uint32_t crc_sample(uint32_t crc, int32_t rate, int32_t temp)
{
    uint8_t b[8];
    uint32_t u = (uint32_t)rate, t = (uint32_t)temp;
    for (unsigned i = 0; i < 4u; i++) {
        b[i] = (uint8_t)(u >> (8u * i));
        b[4u + i] = (uint8_t)(t >> (8u * i));
    }
    return tg8a_crc32_update(crc, b, 8u);
}

/* White rate noise plus rate random walk, 2^16 samples at 100 Hz (655 s): octave + noise. */
#define REC_TAU0 0.01
#define REC_SCALE 0x1p-14
#define REC_N 0.005
#define REC_K 2e-4
#define REC_SAMPLES 65536u
/* With 2^16 samples the N read-off/fit rests on octaves with thousands of terms: a few percent of
 * relative uncertainty; 4 of the estimate's own standard uncertainties (plus 2 % for the Irwin-Hall
 * generator's shape and the quantization) bound a correct result. */
#define REC_N_Z 4.0
#define REC_N_REL 0.02

static void run_record(void)
{
    /* static: a local aggregate initializer becomes a memcpy call, and the image has no libc */
    static const gyro_model_cfg_t m = {REC_TAU0, REC_SCALE, 1.0 / 256.0, 0.1, REC_N, REC_K, 25.0,
                                       0.0,      0.0,       12345u,      {0u, 0u, 0u, 0u}};
    gyro_model_init(&gyro, &m);
    static const tg8a_oct_cfg_t oc = {REC_SCALE, REC_TAU0, 0, 0};
    bool ok = tg8a_oct_init(&oct, &oc) == TG8A_OK;
    uint32_t crc = TG8A_CRC32_INIT;
    for (uint32_t i = 0; i < REC_SAMPLES; i++) {
        int32_t rate = 0, temp = 0;
        (void)gyro_model_next(&gyro, &rate, &temp);
        crc = crc_sample(crc, rate, temp);
        ok = ok && tg8a_oct_add(&oct, rate) == TG8A_OK;
    }
    pstr_t name = name_of("white_rrw");
    r_head("rec", name, "stream");
    io_str(" ");
    io_hex32(tg8a_crc32_final(crc));
    io_str("\n");
    size_t n_oct = 0, n_pts = 0;
    ok = ok && tg8a_oct_get_all(&oct, TG8A_EST_AVAR_P, opts_all, TG8A_OCT_LEVELS, &n_oct) ==
                   TG8A_OK;
    r_head("rec", name, "oadev");
    for (size_t i = 0; i < n_oct; i++) {
        r_dbl(opts_all[i].dev);
        r_int(opts_all[i].n_terms);
    }
    io_str("\n");
    ok = ok && tg8a_noise_points_from_oct(opts_all, n_oct, pts, TG8A_NOISE_MAX_POINTS, &n_pts) ==
                   TG8A_OK;
    bool n_found = true;
    for (int method = 0; method < 2; method++) {
        tg8a_status_t st = method == 0 ? tg8a_noise_readoff(pts, n_pts, NULL, &nres)
                                       : tg8a_noise_fit(pts, n_pts, NULL, &nres);
        ok = ok && st == TG8A_OK;
        print_noise("rec", name, method == 0 ? "readoff" : "fit", &nres, st);
        const tg8a_noise_est_t *e = &nres.term[TG8A_NOISE_N];
        n_found = n_found && e->observed &&
                  dabs(e->value - REC_N) <= REC_N_Z * e->unc + REC_N_REL * REC_N;
    }
    tap(ok, "noise", "recorded white + RRW stream through octave and noise (bits: R rec lines)");
    tap(n_found, "noise", "the stream's white noise N = 0.005 found by read-off and fit");
}

/* The self-test units: 100 Hz, 2 s warm-up, 60 s measured, temperature channel 1/256 degC. */
typedef struct {
    const char *name;
    double bias, arw, temp0, ramp;
    uint32_t want_failed; /* failed-check bits by design */
} unit_t;

#define BIT(c) (1u << (c))
static const unit_t units[] = {
    {"pass", 0.1, 0.005, 24.0, 0.02, 0u},
    {"biased", 0.8, 0.005, 24.0, 0.02, BIT(TG8A_ST_CHECK_BIAS)},
    {"noisy", 0.1, 0.015, 24.0, 0.02, BIT(TG8A_ST_CHECK_ARW)},
    {"hot", 0.1, 0.005, 45.0, 0.02, BIT(TG8A_ST_CHECK_TEMPERATURE)},
};

static tg8a_rs_t st_rs;
static tg8a_selftest_t selftest;

static void run_selftest_unit(const unit_t *u)
{
    /* the unit (fields assigned: a local aggregate initializer becomes a memcpy call) */
    static gyro_model_cfg_t m;
    m.tau0 = 0.01;
    m.scale = 0.001;
    m.temp_scale = 1.0 / 256.0;
    m.bias = u->bias;
    m.arw = u->arw;
    m.temp0 = u->temp0;
    m.temp_ramp = u->ramp;
    m.seed = 777u;
    /* the limits: ARW N = 0.005 read at 1.28 s over 60 s has a guard-banded upper end of about
     * 1.15 N, well below 0.008, and N = 0.015 far above it */
    static const tg8a_selftest_cfg_t cfg = {0.001, 0.0,  0.01, 1.0 / 256.0, 0.0, 2.0,
                                            60.0,  0.5,  0.008, 0.0,        0.05, 10.0,
                                            40.0,  0.01, 0u,    0,          0,    0u};
    gyro_model_init(&gyro, &m);
    bool ok = tg8a_selftest_init(&selftest, &cfg, &oct, &st_rs) == TG8A_OK;
    uint32_t crc = TG8A_CRC32_INIT;
    for (uint32_t i = 0; i < 6200u; i++) {
        int32_t rate = 0, temp = 0;
        (void)gyro_model_next(&gyro, &rate, &temp);
        crc = crc_sample(crc, rate, temp);
        tg8a_status_t s = tg8a_selftest_add(&selftest, rate, temp);
        ok = ok && (s == TG8A_OK);
    }
    tg8a_selftest_result_t res;
    uint8_t rec[TG8A_ST_RECORD_BYTES];
    size_t len = 0;
    ok = ok && tg8a_selftest_evaluate(&selftest, &res) == TG8A_OK &&
         tg8a_selftest_serialize(&res, rec, sizeof rec, &len) == TG8A_OK;
    pstr_t name = name_of(u->name);
    r_head("st", name, "stream");
    io_str(" ");
    io_hex32(tg8a_crc32_final(crc));
    io_str("\n");
    r_head("st", name, "verdict");
    r_int(res.passed);
    io_str(" ");
    io_hex32(res.checked);
    io_str(" ");
    io_hex32(res.failed);
    io_str("\n");
    r_head("st", name, "record ");
    for (size_t i = 0; i < len; i++) {
        static const char hx[] = "0123456789abcdef";
        char h[2] = {hx[rec[i] >> 4], hx[rec[i] & 15u]};
        io_write(h, 2u);
    }
    io_str("\n");
    /* the verdict as designed: DONE, the failed bits exactly the unit's fault */
    bool verdict = ok && res.state == TG8A_ST_DONE && res.failed == u->want_failed &&
                   res.passed == (u->want_failed == 0u) && len == TG8A_ST_RECORD_BYTES;
    io_str("# selftest ");
    io_str(u->name);
    io_str(": passed ");
    io_u64(res.passed);
    io_str(", failed 0x");
    io_hex32(res.failed);
    io_str("\n");
    tap(verdict, "selftest", u->name);
}

/* ------------------------------------------------------------------ LMP */

static tg8a_lmp_dec_t dec;
/* Frames of every layout (1532 bytes, see make_stream), with room for the corruption test's two
 * inserted bytes; one buffer, edited in place, because the microbit has 16 KiB of RAM. */
static uint8_t stream_buf[2048];

/* Frames of every layout into stream_buf: n_raw raw samples with counters from c0, a cal sample,
 * a report and the chunks of a record. Returns the byte count. */
static size_t make_stream(uint16_t c0, uint32_t n_raw, uint32_t *n_frames)
{
    size_t at = 0, len = 0, n = 0;
    uint8_t data[TG8A_LMP_MAX_DATA];
    *n_frames = 0u;
    for (uint32_t i = 0; i < n_raw; i++) {
        tg8a_lmp_values_t v;
        uint8_t *p = (uint8_t *)&v;
        for (size_t j = 0; j < sizeof v; j++) {
            p[j] = 0u;
        }
        v.counter = (uint16_t)(c0 + i);
        v.rate[2] = (int32_t)(i * 1000u) - 8000;
        v.temp[0] = 6400 + (int32_t)i;
        if (tg8a_lmp_pack(TG8A_LMP_TYPE_RAW, &v, data, sizeof data, &n) == TG8A_OK &&
            tg8a_lmp_encode(1u, TG8A_LMP_TYPE_RAW, data, n, stream_buf + at,
                            sizeof stream_buf - at, &len) == TG8A_OK) {
            at += len;
            (*n_frames)++;
        }
    }
    tg8a_lmp_values_t cv;
    uint8_t *cp = (uint8_t *)&cv;
    for (size_t j = 0; j < sizeof cv; j++) {
        cp[j] = 0u;
    }
    cv.rate_f[2] = 0.125f;
    cv.temp_f[0] = 25.5f;
    if (tg8a_lmp_pack(TG8A_LMP_TYPE_CAL, &cv, data, sizeof data, &n) == TG8A_OK &&
        tg8a_lmp_encode(1u, TG8A_LMP_TYPE_CAL, data, n, stream_buf + at, sizeof stream_buf - at,
                        &len) == TG8A_OK) {
        at += len;
        (*n_frames)++;
    }
    static const tg8a_lmp_report_t r = {7u,   2u,    1u,    0u,    10000u, 2u,
                                        0.05, 0.08, 25.25, 0.008, 0.028,  0.0025};
    if (tg8a_lmp_report_pack(&r, data, sizeof data, &n) == TG8A_OK &&
        tg8a_lmp_encode(1u, TG8A_LMP_TYPE_REPORT, data, n, stream_buf + at,
                        sizeof stream_buf - at, &len) == TG8A_OK) {
        at += len;
        (*n_frames)++;
    }
    uint8_t msg[TG8A_ST_RECORD_BYTES];
    for (size_t i = 0; i < sizeof msg; i++) {
        msg[i] = (uint8_t)(i * 7u + 3u);
    }
    for (size_t off = 0; off < sizeof msg; off += TG8A_LMP_CHUNK_DATA) {
        size_t k = sizeof msg - off < TG8A_LMP_CHUNK_DATA ? sizeof msg - off : TG8A_LMP_CHUNK_DATA;
        if (tg8a_lmp_chunk_pack((uint16_t)(off / TG8A_LMP_CHUNK_DATA), 1u, msg, sizeof msg, off, k,
                                data, sizeof data, &n) == TG8A_OK &&
            tg8a_lmp_encode(1u, TG8A_LMP_TYPE_CHUNK, data, n, stream_buf + at,
                            sizeof stream_buf - at, &len) == TG8A_OK) {
            at += len;
            (*n_frames)++;
        }
    }
    return at;
}

typedef struct {
    uint32_t frames, raw, cal, report, chunk, bad_values;
    uint64_t last_index, lost;
} lmp_seen_t;

/* Decodes a buffer byte by byte, then as one block, with the end-of-input abandon loop. Both must
 * find the same frames. */
static void decode_all(const uint8_t *p, size_t n, bool bytewise, lmp_seen_t *s, uint16_t c0)
{
    for (size_t j = 0; j < sizeof *s; j++) {
        ((uint8_t *)s)[j] = 0u;
    }
    (void)tg8a_lmp_dec_init(&dec, NULL);
    size_t pos = 0;
    for (;;) {
        size_t used_n = 0;
        tg8a_lmp_frame_t f;
        size_t give = pos < n ? (bytewise ? 1u : n - pos) : 0u;
        tg8a_status_t st = tg8a_lmp_decode(&dec, give != 0u ? p + pos : NULL, give, &used_n, &f);
        pos += used_n;
        if (st != TG8A_OK) {
            if (pos < n) {
                continue;
            }
            if (tg8a_lmp_dec_abandon(&dec) == TG8A_OK) {
                continue;
            }
            break;
        }
        s->frames++;
        if (f.layout == NULL) {
            continue;
        }
        if (f.type == TG8A_LMP_TYPE_RAW) {
            tg8a_lmp_sample_t smp;
            uint32_t i = (uint32_t)(uint16_t)(f.index - c0);
            if (tg8a_lmp_sample(&f, NULL, &smp) != TG8A_OK ||
                smp.rate_counts != (int32_t)(i * 1000u) - 8000 ||
                smp.temp_counts != 6400 + (int32_t)i) {
                s->bad_values++;
            }
            s->raw++;
            s->last_index = f.index;
            s->lost += f.lost;
        } else if (f.type == TG8A_LMP_TYPE_CAL) {
            tg8a_lmp_sample_t smp;
            if (tg8a_lmp_sample(&f, NULL, &smp) != TG8A_OK || smp.rate_f != 0.125f ||
                smp.temp_f != 25.5f) {
                s->bad_values++;
            }
            s->cal++;
        } else if (f.type == TG8A_LMP_TYPE_REPORT) {
            tg8a_lmp_report_t r;
            if (tg8a_lmp_report_unpack(&f, &r) != TG8A_OK || r.n_samples != 10000u ||
                r.arw != 0.0025 || r.counter != 7u) {
                s->bad_values++;
            }
            s->report++;
        } else if (f.type == TG8A_LMP_TYPE_CHUNK) {
            tg8a_lmp_chunk_t c;
            bool good = tg8a_lmp_chunk_unpack(&f, &c) == TG8A_OK && c.total == TG8A_ST_RECORD_BYTES;
            for (uint32_t i = 0; good && i < c.n; i++) {
                good = c.data[i] == (uint8_t)((c.offset + i) * 7u + 3u);
            }
            s->bad_values += good ? 0u : 1u;
            s->chunk++;
        }
    }
}

static void print_seen(const char *what, const lmp_seen_t *s)
{
    tg8a_lmp_counters_t k;
    (void)tg8a_lmp_dec_counters(&dec, &k);
    io_str("R lmp ");
    io_str(what);
    r_int(s->frames);
    r_int(s->raw);
    r_int(s->cal);
    r_int(s->report);
    r_int(s->chunk);
    r_int((int64_t)s->last_index);
    r_int((int64_t)s->lost);
    r_int((int64_t)k.crc_errors);
    r_int((int64_t)k.bytes_skipped);
    r_int((int64_t)k.resyncs);
    r_int((int64_t)k.frames_lost);
    io_str("\n");
}

static void run_lmp(void)
{
    uint32_t n_frames = 0;
    /* round trip: 20 raw samples, a cal sample, a report, the chunks of a self-test record (three
     * for the 380-byte version 2) */
    const uint32_t n_chunks =
        (TG8A_ST_RECORD_BYTES + TG8A_LMP_CHUNK_DATA - 1u) / TG8A_LMP_CHUNK_DATA;
    size_t n = make_stream(100u, 20u, &n_frames);
    io_str("R lmp stream ");
    io_hex32(tg8a_crc32(stream_buf, n));
    r_int((int64_t)n);
    io_str("\n");
    lmp_seen_t a, b;
    decode_all(stream_buf, n, true, &a, 100u);
    print_seen("bytewise", &a);
    decode_all(stream_buf, n, false, &b, 100u);
    print_seen("block", &b);
    tap(n_frames == 22u + n_chunks && a.frames == n_frames && a.raw == 20u && a.cal == 1u &&
            a.report == 1u && a.chunk == n_chunks && a.bad_values == 0u && a.lost == 0u && b.frames == a.frames &&
            b.bad_values == 0u,
        "lmp", "round trip of every layout, byte by byte and in one block");

    /* corruption: a flipped bit in frame 3's data, two garbage bytes (one a false preamble)
     * before frame 10, and frame 15 cut short: those three frames are lost, every other one is
     * found, and the decoder's counters say what happened */
    size_t frame_len = TG8A_LMP_HEADER + 44u + TG8A_LMP_TRAILER;
    size_t cut = 15u * frame_len, ins = 10u * frame_len;
    for (size_t i = cut; i + 20u < n; i++) {
        stream_buf[i] = stream_buf[i + 20u]; /* 20 bytes of frame 15 dropped */
    }
    n -= 20u;
    for (size_t i = n; i > ins; i--) {
        stream_buf[i + 1u] = stream_buf[i - 1u]; /* room for two bytes before frame 10 */
    }
    stream_buf[ins] = 0x00u;
    stream_buf[ins + 1u] = 0xFFu;
    size_t o = n + 2u;
    uint8_t *bad = stream_buf;
    bad[3u * frame_len + 10u] ^= 0x10u;
    decode_all(bad, o, true, &a, 100u);
    print_seen("corrupt", &a);
    tg8a_lmp_counters_t k;
    (void)tg8a_lmp_dec_counters(&dec, &k);
    /* of the frames, frame 3 (bad CRC) and frame 15 (cut) are lost: raw samples 18 of 20, and
     * the counters show the two missing ones */
    tap(a.frames == 20u + n_chunks && a.raw == 18u && a.cal == 1u && a.report == 1u &&
            a.chunk == n_chunks &&
            a.bad_values == 0u && a.lost == 2u && k.crc_errors >= 1u && k.bytes_skipped > 0u,
        "lmp", "a corrupted stream: bad CRC, garbage, a cut frame; every other frame kept");

    /* counter wrap: raw counters 65530 .. 65535, 0 .. 13, unwrapped into one index sequence */
    n = make_stream(65530u, 20u, &n_frames);
    decode_all(stream_buf, n, true, &a, 65530u);
    print_seen("wrap", &a);
    tap(a.raw == 20u && a.lost == 0u && a.last_index == 65530u + 19u && a.bad_values == 0u, "lmp",
        "the sample counter wraps 65535 -> 0 into a continuous index");
}

/* ------------------------------------------------------------------ main */

int main(void)
{
    rd_t r = {tg8a_pack, tg8a_pack_end, false};
    bool magic = rd_u8(&r) == 'T' && rd_u8(&r) == 'G' && rd_u8(&r) == '8' && rd_u8(&r) == 'S';
    uint32_t version = rd_u32(&r);
    uint32_t n_vectors = rd_u32(&r);
    if (!magic || version != 1u || r.bad) {
        io_str("1..1\nnot ok 1 - stats pack: bad header\n");
        return 1;
    }
    /* runstats vectors two tests each (two feeds), noise one; then pack end, the record (2),
     * the self-test units, LMP (3) */
    rd_t scan = r;
    uint32_t n_rs = 0, n_noise = 0;
    for (uint32_t i = 0; i < n_vectors; i++) {
        vec_t v;
        if (!read_vector(&scan, &v)) {
            break;
        }
        n_rs += v.kind == 1u;
        n_noise += v.kind == 2u;
    }
    io_str("1..");
    io_u64(2u * n_rs + n_noise + 1u + 2u + sizeof units / sizeof units[0] + 3u);
    io_str("\n# tg8a statistics runner, TG8A_OCT_PHASES=");
    io_u64(TG8A_OCT_PHASES);
    io_str(", sizeof(tg8a_rs_t)=");
    io_u64(sizeof(tg8a_rs_t));
    io_str(", sizeof(tg8a_selftest_t)=");
    io_u64(sizeof(tg8a_selftest_t));
    io_str("\n");
    bool pack_ok = true;
    for (uint32_t i = 0; i < n_vectors; i++) {
        vec_t v;
        if (!read_vector(&r, &v)) {
            pack_ok = false;
            break;
        }
        if (v.kind == 1u) {
            run_runstats(&v, false);
            run_runstats(&v, true);
        } else {
            run_noise(&v);
        }
    }
    pack_ok = pack_ok && !r.bad && r.end - r.p == 4 && r.p[0] == 'E' && r.p[1] == 'N' &&
              r.p[2] == 'D' && r.p[3] == '!' && n_rs >= 10u && n_noise >= 10u;
    tap(pack_ok, "pack", "read to its end marker, at least 10 runstats and 10 noise vectors");
    run_record();
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        run_selftest_unit(&units[i]);
    }
    run_lmp();
    io_flush();
    return failed > 98u ? 98 : (int)failed;
}
