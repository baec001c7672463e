/* Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/), with the library's
 * own encoders so that the seeds are what a real unit sends: `make fuzz-seeds` regenerates them
 * (they are checked in; the output is deterministic).
 *
 * Usage: mkseeds DIR   (writes DIR/fuzz_lmp/, DIR/fuzz_selftest/, DIR/fuzz_readout/)
 *
 * The input formats are the ones documented at the top of each fuzz_*.c. The fuzz_readout seeds
 * are all inputs on which every read-out must either fail or be finite: seeds 03 (scale 1e300)
 * and 04 (scale 1e-200) fail as long as a scaled read-out that overflows or underflows double
 * returns success with inf or 0.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tg8a_le.h"
#include "tg8a_lmp.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_selftest.h"

typedef struct {
    uint8_t b[8192];
    size_t n;
} out_t;

static const char *g_dir;

static void die(const char *what)
{
    perror(what);
    exit(1);
}

static void save(const char *target, const char *name, const out_t *o)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", g_dir, target);
    if (mkdir(path, 0777) != 0) {
        struct stat sb;
        if (stat(path, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
            die(path);
        }
    }
    snprintf(path, sizeof path, "%s/%s/%s", g_dir, target, name);
    FILE *f = fopen(path, "wb");
    if (f == NULL || fwrite(o->b, 1, o->n, f) != o->n || fclose(f) != 0) {
        die(path);
    }
}

static void u8(out_t *o, unsigned v)
{
    if (o->n >= sizeof o->b) {
        fprintf(stderr, "mkseeds: seed too long\n");
        exit(1);
    }
    o->b[o->n++] = (uint8_t)(v & 0xFFu);
}

static void bytes(out_t *o, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        u8(o, p[i]);
    }
}

static void u16(out_t *o, uint16_t v)
{
    uint8_t b[2];
    tg8a_le_put_u16(b, v);
    bytes(o, b, 2);
}

static void i32(out_t *o, int32_t v)
{
    uint8_t b[4];
    tg8a_le_put_i32(b, v);
    bytes(o, b, 4);
}

static void f32(out_t *o, float v)
{
    uint8_t b[4];
    tg8a_le_put_f32(b, v);
    bytes(o, b, 4);
}

static void f64(out_t *o, double v)
{
    uint8_t b[8];
    tg8a_le_put_f64(b, v);
    bytes(o, b, 8);
}

/* ---- LMP streams ------------------------------------------------------------------------- */

static void frame(out_t *o, uint8_t type, const uint8_t *data, size_t len)
{
    uint8_t f[TG8A_LMP_MAX_FRAME];
    size_t n = 0;
    if (tg8a_lmp_encode(0x01u, type, data, len, f, sizeof f, &n) != TG8A_OK) {
        fprintf(stderr, "mkseeds: encode\n");
        exit(1);
    }
    bytes(o, f, n);
}

static void sample_frame(out_t *o, uint8_t type, uint16_t counter, int32_t rate)
{
    tg8a_lmp_values_t v;
    memset(&v, 0, sizeof v);
    v.counter = counter;
    v.status = counter % 7u == 3u ? 0x0004u : 0u;
    for (int i = 0; i < 3; i++) {
        v.accel[i] = 1000 * (i + 1);
        v.rate[i] = rate + i;
        v.accel_f[i] = 0.25f * (float)i;
        v.rate_f[i] = (float)rate * 0x1p-14f;
    }
    for (int i = 0; i < 4; i++) {
        v.temp[i] = 25 * 256 + i;
        v.temp_f[i] = 25.5f;
    }
    uint8_t d[TG8A_LMP_MAX_DATA];
    size_t n = 0;
    if (tg8a_lmp_pack(type, &v, d, sizeof d, &n) != TG8A_OK) {
        fprintf(stderr, "mkseeds: pack\n");
        exit(1);
    }
    frame(o, type, d, n);
}

static void report_frame(out_t *o, uint16_t counter)
{
    tg8a_lmp_report_t r = {counter, 1u, 0u, 0u, 1000u, 3u, 0.01, 0.002, 25.0, 1.0, 1e-3, 2e-4};
    uint8_t d[TG8A_LMP_MAX_DATA];
    size_t n = 0;
    if (tg8a_lmp_report_pack(&r, d, sizeof d, &n) != TG8A_OK) {
        exit(1);
    }
    frame(o, TG8A_LMP_TYPE_REPORT, d, n);
}

static void chunk_frames(out_t *o, const uint8_t *msg, size_t total, uint16_t counter)
{
    for (size_t off = 0; off < total; off += TG8A_LMP_CHUNK_DATA) {
        size_t k = total - off < TG8A_LMP_CHUNK_DATA ? total - off : TG8A_LMP_CHUNK_DATA;
        uint8_t d[TG8A_LMP_MAX_DATA];
        size_t n = 0;
        if (tg8a_lmp_chunk_pack(counter++, TG8A_LMP_MSG_SELFTEST_RECORD, msg, total, off, k, d,
                                sizeof d, &n) != TG8A_OK) {
            exit(1);
        }
        frame(o, TG8A_LMP_TYPE_CHUNK, d, n);
    }
}

/* A mixed stream: noise, every frame kind, an unknown type, a bad length, a corrupted frame, a
 * counter gap and a wrap, and a false preamble announcing more bytes than follow. */
static void lmp_stream(out_t *o, const uint8_t *record, size_t record_len)
{
    static const uint8_t noise[] = {0x00, 0x55, 0xFF, 0x02};
    bytes(o, noise, sizeof noise);
    sample_frame(o, TG8A_LMP_TYPE_RAW, 0u, 100);
    sample_frame(o, TG8A_LMP_TYPE_RAW, 1u, -8388608);
    sample_frame(o, TG8A_LMP_TYPE_CAL, 7u, 5000);
    report_frame(o, 0u);
    size_t at = o->n;
    sample_frame(o, TG8A_LMP_TYPE_RAW, 2u, 42);
    o->b[at + 10] ^= 0x40u; /* a corrupted frame: CRC error, resync */
    sample_frame(o, TG8A_LMP_TYPE_RAW, 6u, 7);       /* 3 lost */
    sample_frame(o, TG8A_LMP_TYPE_RAW, 65535u, 8);   /* many lost */
    sample_frame(o, TG8A_LMP_TYPE_RAW, 1u, 9);       /* across the wrap */
    static const uint8_t unknown[5] = {1, 2, 3, 4, 5};
    frame(o, 0x33u, unknown, sizeof unknown);
    frame(o, TG8A_LMP_TYPE_RAW, unknown, sizeof unknown); /* known type, wrong length */
    chunk_frames(o, record, record_len, 0u);
    static const uint8_t false_start[] = {0xFF, 0x01, 0x0A, 0xFE, 0x00};
    bytes(o, false_start, sizeof false_start);
    sample_frame(o, TG8A_LMP_TYPE_CAL, 8u, 1); /* found only by the end-of-input rescan */
}

/* ---- self-test records ------------------------------------------------------------------- */

static uint32_t lcg(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x >> 8;
}

/* A short run at rest; bias counts of offset, noise of +-noise counts; finished or not. */
static size_t record(uint8_t *buf, int32_t offset, int32_t noise, int finish)
{
    static tg8a_oct_t oct;
    static tg8a_rs_t rs;
    tg8a_selftest_t st;
    tg8a_selftest_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.scale = 0x1p-14;
    cfg.tau0 = 0.01;
    cfg.temp_scale = 1.0 / 256.0;
    cfg.duration_s = 20.0;
    cfg.max_abs_bias = 0.5;
    cfg.max_arw = 0.05;
    cfg.max_bias_instability = 0.5;
    cfg.temp_min = 10.0;
    cfg.temp_max = 40.0;
    cfg.max_invalid_fraction = 0.01;
    cfg.sat_low = -8000000;
    cfg.sat_high = 8000000;
    cfg.max_saturated = 2u;
    if (tg8a_selftest_init(&st, &cfg, &oct, &rs) != TG8A_OK) {
        exit(1);
    }
    uint32_t x = 12345u;
    for (int i = 0; i < 2000; i++) {
        int32_t r = offset + (int32_t)(lcg(&x) % (uint32_t)(2 * noise + 1)) - noise;
        (void)tg8a_selftest_add(&st, r, 25 * 256 + (int32_t)(lcg(&x) % 16u));
        if (i == 500) {
            (void)tg8a_selftest_add_invalid(&st);
        }
    }
    if (finish) {
        (void)tg8a_selftest_finish(&st);
    }
    tg8a_selftest_result_t res;
    size_t n = 0;
    if (tg8a_selftest_evaluate(&st, &res) != TG8A_OK ||
        tg8a_selftest_serialize(&res, buf, TG8A_ST_RECORD_BYTES, &n) != TG8A_OK) {
        exit(1);
    }
    return n;
}

/* ---- read-out configurations ------------------------------------------------------------- */

static void readout_cfg(out_t *o, double scale, double tau0, double offset, uint8_t flags)
{
    f64(o, scale);
    f64(o, tau0);
    i32(o, 0);       /* sat_low */
    i32(o, 0);       /* sat_high: no saturation check */
    f64(o, offset);
    f64(o, 1.0 / 256.0); /* temp_scale */
    f64(o, 0.0);         /* temp_offset */
    f64(o, 0.0);         /* bin_lo, bin_width: defaults */
    f64(o, 0.0);
    u8(o, flags);
}

static void op_sample(out_t *o, int32_t rate, int32_t temp)
{
    u8(o, 0);
    i32(o, rate);
    i32(o, temp);
}

static void op_burst(out_t *o, int32_t a, int32_t b, unsigned log2_count, unsigned log2_half)
{
    u8(o, 5);
    i32(o, a);
    i32(o, b);
    u8(o, (log2_half << 3) | log2_count); /* count 2^(j % 18): log2_count < 8 here */
}

/* Every kind of operation, on data of a few thousand counts: a gyro at rest. */
static void readout_ops(out_t *o)
{
    for (int i = 0; i < 8; i++) {
        op_sample(o, 6400 + 37 * (i % 3) - 20 * (i % 2), 25 * 256 + i);
    }
    u8(o, 1); /* a block of 8 */
    u8(o, 7);
    for (int i = 0; i < 8; i++) {
        i32(o, 6400 + 11 * (i % 4));
    }
    u8(o, 2); /* invalid */
    u8(o, 3); /* gap */
    u8(o, 4); /* float sample */
    f32(o, 0.39f);
    op_burst(o, 6300, 6500, 7, 0);
    op_burst(o, 6300, 6500, 7, 3);
    op_burst(o, 6400, 6410, 7, 6);
    u8(o, 6); /* check now */
    op_sample(o, 6401, 6600);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: mkseeds DIR\n");
        return 2;
    }
    g_dir = argv[1];
    uint8_t pass_rec[TG8A_ST_RECORD_BYTES], fail_rec[TG8A_ST_RECORD_BYTES],
        live_rec[TG8A_ST_RECORD_BYTES];
    size_t rec_n = record(pass_rec, 100, 40, 1);
    (void)record(fail_rec, 200000, 4000, 1);
    (void)record(live_rec, 100, 40, 0);

    out_t o;
    /* fuzz_lmp: [flags][max_length][select][seed u16] stream */
    static const struct {
        uint8_t flags, maxlen, sel;
        uint16_t seed;
        const char *name;
    } lmp[] = {
        {0x00u, 0u, 0x00u, 1u, "seed-01-mixed"},
        {0x01u, 200u, 0x0Bu, 2u, "seed-02-strict"},
        {0x0Eu, 0u, 0x1Au, 3u, "seed-03-bytewise-flush-wraps"},
        {0x06u, 170u, 0x3Fu, 4u, "seed-04-flush-wraps-bad-select"},
    };
    for (size_t i = 0; i < sizeof lmp / sizeof lmp[0]; i++) {
        o.n = 0;
        u8(&o, lmp[i].flags);
        u8(&o, lmp[i].maxlen);
        u8(&o, lmp[i].sel);
        u16(&o, lmp[i].seed);
        lmp_stream(&o, pass_rec, rec_n);
        save("fuzz_lmp", lmp[i].name, &o);
    }

    /* fuzz_selftest: [mode] record bytes */
    o.n = 0;
    u8(&o, 0);
    bytes(&o, pass_rec, rec_n);
    save("fuzz_selftest", "seed-01-pass", &o);
    o.n = 0;
    u8(&o, 0);
    bytes(&o, fail_rec, rec_n);
    save("fuzz_selftest", "seed-02-fail", &o);
    o.n = 0;
    u8(&o, 0);
    bytes(&o, live_rec, rec_n);
    save("fuzz_selftest", "seed-03-not-finished", &o);
    o.n = 0;
    u8(&o, 1); /* CRC fixed up: a passed flag that contradicts a failed check */
    bytes(&o, fail_rec, rec_n);
    o.b[1 + 9] = 1u;
    save("fuzz_selftest", "seed-04-fixed-crc-inconsistent", &o);
    o.n = 0;
    u8(&o, 1); /* CRC fixed up: version 2 */
    bytes(&o, pass_rec, rec_n);
    o.b[1 + 4] = 2u;
    save("fuzz_selftest", "seed-05-fixed-crc-version", &o);
    o.n = 0;
    u8(&o, 0);
    bytes(&o, pass_rec, 100u);
    save("fuzz_selftest", "seed-06-truncated", &o);

    /* fuzz_readout: configuration, operations */
    static const struct {
        double scale, tau0, offset;
        uint8_t flags;
        const char *name;
    } ro[] = {
        {0.0, 0.0, 0.0, 0u, "seed-01-defaults"},
        {0x1p-14, 0.01, 0.0, 0u, "seed-02-gyro"},
        {1e300, 0.01, 0.0, 0u, "seed-03-scale-1e300"},
        {1e-200, 0.01, 0.0, 0u, "seed-04-scale-1e-200"},
        {1e100, 1e-6, -3.5, 1u, "seed-05-scale-1e100-rate-only"},
        {1e-100, 3600.0, 1e6, 0u, "seed-06-scale-1e-100"},
    };
    for (size_t i = 0; i < sizeof ro / sizeof ro[0]; i++) {
        o.n = 0;
        readout_cfg(&o, ro[i].scale, ro[i].tau0, ro[i].offset, ro[i].flags);
        readout_ops(&o);
        save("fuzz_readout", ro[i].name, &o);
    }
    return 0;
}
