/* libFuzzer target: the one push decoder from bytes to samples (host/record/pushdec.h) on
 * arbitrary bytes in arbitrary chunks, LMP and text.
 *
 * Input: 4 bytes of configuration, then the byte stream.
 *   [0] bits 0-1 mode (raw, cal, auto, text), bit 2 frames as events, bit 3 a lost link now and
 *       then (pdec_finish with eof = 0 in the middle), bits 4-7 unused
 *   [1] rate axis (bits 0-2) and temperature index (bits 3-5), invalid values included
 *   [2..3] seed of the chunk sizes (0..299 bytes per call, empty calls included)
 *
 * Invariants:
 *   - pdec_next consumes at most what it was given, all of it when it returns 0;
 *   - LMP samples come from frames of the one type read, per connection in index order with
 *     index = previous + 1 + lost; text samples are numbered 0, 1, 2, ...;
 *   - counters: samples == sample events, bad_frames <= frames_ok, bad_lines <= lines,
 *     nul_lines <= bad_lines, the first bad/NUL line is a line that was read;
 *   - without lost links the chunking does not matter: one call with the whole stream gives the
 *     same samples (indices, rates bit for bit, flags) and the same counters.
 */
#include <string.h>

#include "fuzz_record.h"
#include "record/pushdec.h"

#define MAX_SAMPLES 8192

typedef struct {
    uint64_t n;
    uint64_t index[MAX_SAMPLES];
    uint64_t rate_bits[MAX_SAMPLES];
    uint8_t flags[MAX_SAMPLES];
    int have_prev;
    uint64_t prev;
    uint64_t text_next;
    uint8_t type;
} seen_t;

static void take(const pdec_t *d, seen_t *s, const pdec_ev_t *ev)
{
    if (ev->type == PDEC_EV_FRAME) {
        FUZZ_CHECK(d->cfg.frames && ev->frame.layout != NULL &&
                       !TG8A_LMP_IS_SAMPLE_KIND(ev->frame.layout->kind),
                   "a frame event of type 0x%02x", ev->frame.type);
        return;
    }
    FUZZ_CHECK(ev->type == PDEC_EV_SAMPLE, "event type %d", ev->type);
    if (d->cfg.mode == PDEC_TEXT) {
        FUZZ_CHECK(!ev->from_frame && ev->sample.index == s->text_next, "text index %llu",
                   (unsigned long long)ev->sample.index);
        s->text_next++;
    } else {
        FUZZ_CHECK(ev->from_frame && ev->frame.type == pdec_type(d), "sample of type 0x%02x",
                   ev->frame.type);
        if (s->type != 0) {
            FUZZ_CHECK(ev->frame.type == s->type, "the type changed");
        }
        s->type = ev->frame.type;
        if (s->have_prev) {
            FUZZ_CHECK(ev->sample.index == s->prev + 1u + ev->lost, "index %llu after %llu, lost %llu",
                       (unsigned long long)ev->sample.index, (unsigned long long)s->prev,
                       (unsigned long long)ev->lost);
        }
        s->have_prev = 1;
        s->prev = ev->sample.index;
    }
    if (s->n < MAX_SAMPLES) {
        s->index[s->n] = ev->sample.index;
        memcpy(&s->rate_bits[s->n], &ev->sample.rate, sizeof ev->sample.rate);
        s->flags[s->n] = ev->sample.flags;
    }
    s->n++;
}

static void check_counters(const pdec_t *d, const seen_t *s, uint64_t fed)
{
    pdec_counters_t c;
    pdec_counters(d, &c);
    FUZZ_CHECK(c.samples == s->n, "samples %llu, events %llu", (unsigned long long)c.samples,
               (unsigned long long)s->n);
    FUZZ_CHECK(c.bytes_in == fed, "bytes_in %llu, fed %llu", (unsigned long long)c.bytes_in,
               (unsigned long long)fed);
    FUZZ_CHECK(c.bad_frames <= c.frames_ok, "bad_frames %llu > frames_ok %llu",
               (unsigned long long)c.bad_frames, (unsigned long long)c.frames_ok);
    FUZZ_CHECK(c.bad_lines <= c.lines && c.nul_lines <= c.bad_lines, "line counters");
    FUZZ_CHECK(c.first_bad_line <= c.lines && c.first_nul_line <= c.lines, "first lines");
    FUZZ_CHECK((c.bad_lines == 0) == (c.first_bad_line == 0), "first_bad_line");
}

/* seed 0: the whole stream in one call */
static void run(const pdec_cfg_t *cfg, const uint8_t *p, size_t n, uint16_t seed, int breaks,
                seen_t *s, pdec_counters_t *out)
{
    pdec_t d;
    FUZZ_CHECK(pdec_init(&d, cfg) == 0, "init");
    memset(s, 0, sizeof *s);
    uint32_t x = seed;
    size_t at = 0;
    uint64_t fed = 0;
    pdec_ev_t ev;
    while (at < n) {
        x = x * 1103515245u + 12345u;
        size_t len = seed == 0 ? n - at : (x >> 16) % 300u;
        if (len > n - at) {
            len = n - at;
        }
        size_t off = 0, used = 0;
        int k;
        while ((k = pdec_next(&d, p + at + off, len - off, &used, &ev)) > 0) {
            FUZZ_CHECK(used <= len - off, "used %zu of %zu", used, len - off);
            off += used;
            take(&d, s, &ev);
        }
        FUZZ_CHECK(used == len - off, "0 returned with %zu of %zu used", used, len - off);
        fed += len;
        at += len;
        if (breaks && ((x >> 8) & 15u) == 0u) {
            while (pdec_finish(&d, 0, &ev) > 0) {
                take(&d, s, &ev);
            }
            s->have_prev = 0; /* a new connection: the counter may jump anywhere */
        }
        check_counters(&d, s, fed);
    }
    while (pdec_finish(&d, 1, &ev) > 0) {
        take(&d, s, &ev);
    }
    check_counters(&d, s, fed);
    pdec_counters(&d, out);
}

static seen_t a, b;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_rd_t r = {data, size};
    uint8_t flags = fuzz_u8(&r);
    uint8_t sel = fuzz_u8(&r);
    uint16_t seed = (uint16_t)(fuzz_u16(&r) | 1u);
    pdec_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.mode = (pdec_mode_t)(flags & 3u);
    cfg.frames = (flags & 4u) != 0u;
    cfg.rate_axis = (uint8_t)(sel & 7u);
    cfg.temp_index = (uint8_t)((sel >> 3) & 7u);
    pdec_t probe;
    if (pdec_init(&probe, &cfg) != 0) {
        FUZZ_CHECK(cfg.rate_axis > TG8A_LMP_AXIS_Z || cfg.temp_index > 3, "init refused");
        return 0;
    }
    int breaks = (flags & 8u) != 0u;
    pdec_counters_t ca, cb;
    run(&cfg, r.p, r.n, seed, breaks, &a, &ca);
    if (breaks) {
        return 0;
    }
    /* the same stream in one call */
    run(&cfg, r.p, r.n, 0, 0, &b, &cb);
    FUZZ_CHECK(a.n == b.n, "%llu samples in chunks, %llu in one call", (unsigned long long)a.n,
               (unsigned long long)b.n);
    uint64_t m = a.n < MAX_SAMPLES ? a.n : MAX_SAMPLES;
    for (uint64_t i = 0; i < m; i++) {
        FUZZ_CHECK(a.index[i] == b.index[i] && a.rate_bits[i] == b.rate_bits[i] &&
                       a.flags[i] == b.flags[i],
                   "sample %llu differs", (unsigned long long)i);
    }
    FUZZ_CHECK(ca.frames_ok == cb.frames_ok && ca.bad_frames == cb.bad_frames &&
                   ca.other_frames == cb.other_frames && ca.lines == cb.lines &&
                   ca.bad_lines == cb.bad_lines && ca.nul_lines == cb.nul_lines &&
                   ca.lmp.bytes_skipped == cb.lmp.bytes_skipped,
               "counters depend on the chunking");
    return 0;
}
