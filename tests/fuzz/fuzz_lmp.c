/* libFuzzer target: the LMP push decoder (lib/tg8a_lmp.h) on arbitrary bytes in arbitrary chunks.
 *
 * Input: 5 bytes of configuration, then the byte stream.
 *   [0] flags: bit 0 strict decoder, bit 1 flush now and then (a lost link), bit 2 add counter
 *       wraps now and then, bit 3 feed one byte per call
 *   [1] max_length of the decoder (0: default, all lengths)
 *   [2] rate axis (bits 0-2) and temperature index (bits 3-5) for tg8a_lmp_sample, invalid values
 *       included
 *   [3..4] seed of the chunk sizes (0..299 bytes per call, empty calls included)
 *
 * Invariants, after every call and at the end of the stream (the decoder drained with
 * tg8a_lmp_dec_abandon as its header prescribes):
 *   - decode returns OK or NODATA, consumes at most what it was given, all of it on NODATA;
 *   - every frame is a real frame of the input: its header and CRC are right, its bytes occur in
 *     the input after the previous frame's, it lies inside the decoder's buffer, its length is at
 *     most max_length; its layout is the table's for (type, length), always present when strict;
 *   - per type the unwrapped index is the previous one + 1 + lost (the first one its counter);
 *   - counters never exceed what was consumed: bytes_in is the bytes given, frames_ok the frames
 *     delivered, frame bytes + skipped <= bytes_in with at most one frame's worth buffered, and at
 *     the end frame bytes + skipped == bytes_in exactly; crc_errors + oversize <= resyncs <=
 *     bytes_skipped; frames_lost is the sum of the frames' lost;
 *   - a frame of known layout reads back: samples unpack -> pack -> unpack to the same values,
 *     reports and chunks re-pack to their own bytes, every described field reads.
 */
#include <string.h>

#include "fuzz.h"
#include "tg8a_crc32.h"
#include "tg8a_lmp.h"

typedef struct {
    const uint8_t *in;   /* the whole stream */
    size_t in_len;
    size_t search_from;  /* frames occur in the stream in order, each after the previous */
    uint64_t fed;        /* bytes consumed by the decoder */
    uint64_t frames;
    uint64_t frame_bytes;
    uint64_t lost;
    uint64_t no_layout;  /* frames delivered without a layout */
    uint8_t have_index[TG8A_LMP_N_LAYOUTS];
    uint64_t last_index[TG8A_LMP_N_LAYOUTS];
    uint32_t max_length;
    uint8_t strict;
    tg8a_lmp_select_t sel;
} ctx_t;

/* First occurrence of needle in hay[from..], or (size_t)-1. */
static size_t find(const uint8_t *hay, size_t n, size_t from, const uint8_t *needle, size_t k)
{
    for (size_t i = from; i + k <= n; i++) {
        if (memcmp(hay + i, needle, k) == 0) {
            return i;
        }
    }
    return (size_t)-1;
}

static int layout_row(const tg8a_lmp_layout_t *lay)
{
    for (uint32_t i = 0; i < TG8A_LMP_N_LAYOUTS; i++) {
        if (tg8a_lmp_layout_at(i) == lay) {
            return (int)i;
        }
    }
    return -1;
}

static void check_values_equal(const tg8a_lmp_values_t *a, const tg8a_lmp_values_t *b)
{
    FUZZ_CHECK(a->counter == b->counter && a->status == b->status, "counter/status");
    FUZZ_CHECK(memcmp(a->accel, b->accel, sizeof a->accel) == 0 &&
                   memcmp(a->rate, b->rate, sizeof a->rate) == 0 &&
                   memcmp(a->temp, b->temp, sizeof a->temp) == 0,
               "I24 codes differ after pack/unpack");
    /* floats by their bits: NaN payloads must survive */
    FUZZ_CHECK(memcmp(a->accel_f, b->accel_f, sizeof a->accel_f) == 0 &&
                   memcmp(a->rate_f, b->rate_f, sizeof a->rate_f) == 0 &&
                   memcmp(a->temp_f, b->temp_f, sizeof a->temp_f) == 0,
               "F32 bits differ after pack/unpack");
}

static void check_sample_frame(const ctx_t *c, const tg8a_lmp_frame_t *f)
{
    tg8a_lmp_values_t v, w;
    FUZZ_CHECK(tg8a_lmp_unpack(f, &v) == TG8A_OK, "unpack of a sample frame");
    uint8_t buf[TG8A_LMP_MAX_DATA];
    size_t len = 0u;
    FUZZ_CHECK(tg8a_lmp_pack(f->type, &v, buf, sizeof buf, &len) == TG8A_OK, "re-pack");
    FUZZ_CHECK(len == f->length, "re-packed length %zu != %u", len, f->length);
    tg8a_lmp_frame_t g = *f;
    g.data = buf;
    FUZZ_CHECK(tg8a_lmp_unpack(&g, &w) == TG8A_OK, "unpack of the re-packed frame");
    check_values_equal(&v, &w);
    tg8a_lmp_sample_t s;
    tg8a_status_t st = tg8a_lmp_sample(f, &c->sel, &s);
    int sel_ok = c->sel.rate_axis <= TG8A_LMP_AXIS_Z && c->sel.temp_index <= 4u;
    FUZZ_CHECK(st == (sel_ok ? TG8A_OK : TG8A_E_ARG), "sample() status %d", (int)st);
    if (st == TG8A_OK) {
        FUZZ_CHECK(s.index == f->index && s.counter == v.counter && s.status == v.status,
                   "sample fields");
        FUZZ_CHECK((s.flags & ~(TG8A_LMP_F_RATE_INVALID | TG8A_LMP_F_TEMP_INVALID)) == 0u,
                   "unknown flags 0x%x", s.flags);
        if (f->layout->kind == TG8A_LMP_KIND_I24) {
            FUZZ_CHECK(s.rate_counts >= -0x800000 && s.rate_counts <= 0x7FFFFF &&
                           s.temp_counts >= -0x800000 && s.temp_counts <= 0x7FFFFF,
                       "I24 code out of range");
        }
    }
}

static void check_report_frame(const tg8a_lmp_frame_t *f)
{
    tg8a_lmp_report_t r;
    FUZZ_CHECK(tg8a_lmp_report_unpack(f, &r) == TG8A_OK, "report unpack");
    uint8_t buf[TG8A_LMP_MAX_DATA];
    size_t len = 0u;
    FUZZ_CHECK(tg8a_lmp_report_pack(&r, buf, sizeof buf, &len) == TG8A_OK, "report pack");
    FUZZ_CHECK(len == f->length, "report length");
    /* bytes 72..75 are reserved: written as 0, not read */
    FUZZ_CHECK(memcmp(buf, f->data, 72u) == 0, "report does not re-pack to its bytes");
}

static void check_chunk_frame(const tg8a_lmp_frame_t *f)
{
    tg8a_lmp_chunk_t ch;
    tg8a_status_t st = tg8a_lmp_chunk_unpack(f, &ch);
    FUZZ_CHECK(st == TG8A_OK || st == TG8A_E_FORMAT, "chunk unpack status %d", (int)st);
    if (st != TG8A_OK) {
        return;
    }
    FUZZ_CHECK(ch.n >= 1u && ch.n <= TG8A_LMP_CHUNK_DATA && ch.offset <= ch.total &&
                   ch.n <= ch.total - ch.offset,
               "chunk n %u offset %u total %u", ch.n, ch.offset, ch.total);
    static uint8_t msg[65536];
    memcpy(msg + ch.offset, ch.data, ch.n);
    uint8_t buf[TG8A_LMP_MAX_DATA];
    size_t len = 0u;
    FUZZ_CHECK(tg8a_lmp_chunk_pack(ch.counter, ch.msg_type, msg, ch.total, ch.offset, ch.n, buf,
                                   sizeof buf, &len) == TG8A_OK,
               "chunk re-pack");
    /* the data bytes after n are padding: written as 0, not read */
    FUZZ_CHECK(len == f->length && memcmp(buf, f->data, 8u + ch.n) == 0,
               "chunk does not re-pack to its bytes");
}

static void check_frame(ctx_t *c, const tg8a_lmp_dec_t *d, const tg8a_lmp_frame_t *f)
{
    size_t flen = TG8A_LMP_HEADER + (size_t)f->length + TG8A_LMP_TRAILER;
    FUZZ_CHECK(f->length <= c->max_length, "length %u above max_length %u", f->length,
               c->max_length);
    FUZZ_CHECK(f->data >= d->buf + TG8A_LMP_HEADER &&
                   f->data + f->length + TG8A_LMP_TRAILER <= d->buf + sizeof d->buf,
               "frame data outside the decoder's buffer");
    const uint8_t *fr = f->data - TG8A_LMP_HEADER;
    FUZZ_CHECK(fr[0] == TG8A_LMP_PREAMBLE && fr[1] == f->address && fr[2] == f->type &&
                   fr[3] == f->length,
               "header bytes do not match the frame");
    FUZZ_CHECK(tg8a_crc32(fr, TG8A_LMP_HEADER + (size_t)f->length) ==
                   tg8a_le_get_u32(f->data + f->length),
               "delivered a frame with a bad CRC");
    size_t at = find(c->in, c->in_len, c->search_from, fr, flen);
    FUZZ_CHECK(at != (size_t)-1, "frame of %zu bytes not in the input after offset %zu", flen,
               c->search_from);
    c->search_from = at + flen;

    const tg8a_lmp_layout_t *want = tg8a_lmp_layout(f->type);
    if (want != NULL && want->length != f->length) {
        want = NULL;
    }
    FUZZ_CHECK(f->layout == want, "layout of type 0x%02x length %u", f->type, f->length);
    FUZZ_CHECK(!c->strict || f->layout != NULL, "strict decoder delivered an unknown frame");
    c->frames++;
    c->frame_bytes += flen;
    if (f->layout == NULL) {
        c->no_layout++;
        return;
    }
    int row = layout_row(f->layout);
    FUZZ_CHECK(row >= 0, "layout not in the table");
    uint16_t counter = tg8a_le_get_u16(f->data + f->layout->counter_off);
    if (c->have_index[row]) {
        FUZZ_CHECK(f->index == c->last_index[row] + 1u + f->lost, "index %llu after %llu lost %llu",
                   (unsigned long long)f->index, (unsigned long long)c->last_index[row],
                   (unsigned long long)f->lost);
    } else {
        FUZZ_CHECK(f->index == counter && f->lost == 0u, "first index of a type is its counter");
    }
    FUZZ_CHECK((uint16_t)(f->index & 0xFFFFu) == counter, "index modulo 2^16 is the counter");
    c->have_index[row] = 1u;
    c->last_index[row] = f->index;
    c->lost += f->lost;

    if (TG8A_LMP_IS_SAMPLE_KIND(f->layout->kind)) {
        check_sample_frame(c, f);
    } else if (f->layout->kind == TG8A_LMP_KIND_REPORT) {
        check_report_frame(f);
    } else if (f->layout->kind == TG8A_LMP_KIND_CHUNK) {
        check_chunk_frame(f);
    }
    for (uint32_t i = 0; i < f->layout->n_fields; i++) {
        uint64_t u = 0u;
        double v = 0.0;
        tg8a_status_t st = tg8a_lmp_field_get(f, i, &u, &v);
        FUZZ_CHECK(st == (f->layout->fields[i].type == TG8A_LMP_FT_BYTES ? TG8A_E_ARG : TG8A_OK),
                   "field %u status %d", i, (int)st);
    }
}

/* What the counters may say while bytes are still buffered (final: nothing is). */
static void check_counters(const ctx_t *c, const tg8a_lmp_dec_t *d, int final)
{
    tg8a_lmp_counters_t k;
    FUZZ_CHECK(tg8a_lmp_dec_counters(d, &k) == TG8A_OK, "counters");
    FUZZ_CHECK(k.bytes_in == c->fed, "bytes_in %llu, consumed %llu",
               (unsigned long long)k.bytes_in, (unsigned long long)c->fed);
    FUZZ_CHECK(k.frames_ok == c->frames, "frames_ok %llu, delivered %llu",
               (unsigned long long)k.frames_ok, (unsigned long long)c->frames);
    FUZZ_CHECK(k.frames_lost == c->lost, "frames_lost %llu, sum of lost %llu",
               (unsigned long long)k.frames_lost, (unsigned long long)c->lost);
    FUZZ_CHECK(c->frame_bytes + k.bytes_skipped <= k.bytes_in,
               "frames %llu + skipped %llu bytes exceed bytes_in %llu",
               (unsigned long long)c->frame_bytes, (unsigned long long)k.bytes_skipped,
               (unsigned long long)k.bytes_in);
    uint64_t pending = k.bytes_in - c->frame_bytes - k.bytes_skipped;
    FUZZ_CHECK(pending <= (final ? 0u : TG8A_LMP_MAX_FRAME), "%llu bytes unaccounted for",
               (unsigned long long)pending);
    FUZZ_CHECK(k.crc_errors + k.oversize <= k.resyncs && k.resyncs <= k.bytes_skipped,
               "crc %llu + oversize %llu, resyncs %llu, skipped %llu",
               (unsigned long long)k.crc_errors, (unsigned long long)k.oversize,
               (unsigned long long)k.resyncs, (unsigned long long)k.bytes_skipped);
    if (!c->strict) {
        FUZZ_CHECK(k.unknown_type + k.bad_length == c->no_layout,
                   "unknown %llu + bad_length %llu, frames without layout %llu",
                   (unsigned long long)k.unknown_type, (unsigned long long)k.bad_length,
                   (unsigned long long)c->no_layout);
    }
}

/* Calls decode until it has consumed n bytes and reported NODATA. */
static void feed(ctx_t *c, tg8a_lmp_dec_t *d, const uint8_t *p, size_t n)
{
    for (;;) {
        size_t used = (size_t)-1;
        tg8a_lmp_frame_t f;
        tg8a_status_t st = tg8a_lmp_decode(d, p, n, &used, &f);
        FUZZ_CHECK(st == TG8A_OK || st == TG8A_E_NODATA, "decode status %d", (int)st);
        FUZZ_CHECK(used <= n, "used %zu of %zu", used, n);
        c->fed += used;
        if (used > 0u) { /* p is NULL for the end-of-input calls */
            p += used;
            n -= used;
        }
        if (st == TG8A_E_NODATA) {
            FUZZ_CHECK(n == 0u, "NODATA with %zu bytes left", n);
            check_counters(c, d, 0);
            return;
        }
        check_frame(c, d, &f);
        check_counters(c, d, 0);
    }
}

static uint32_t next_rand(uint32_t *x)
{
    /* xorshift32: the chunking must follow from the input alone (reproducible crashes) */
    *x ^= *x << 13;
    *x ^= *x >> 17;
    *x ^= *x << 5;
    return *x;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_rd_t r = {data, size};
    uint8_t flags = fuzz_u8(&r);
    uint8_t maxlen = fuzz_u8(&r);
    uint8_t sel = fuzz_u8(&r);
    uint32_t rng = (uint32_t)fuzz_u16(&r) * 2654435761u + 1u;

    static tg8a_lmp_dec_t d;
    tg8a_lmp_dec_cfg_t cfg = {maxlen, (uint8_t)(flags & 1u)};
    FUZZ_CHECK(tg8a_lmp_dec_init(&d, &cfg) == TG8A_OK, "init");
    ctx_t c;
    memset(&c, 0, sizeof c);
    c.in = r.p;
    c.in_len = r.n;
    c.max_length = maxlen != 0u ? maxlen : TG8A_LMP_MAX_DATA;
    c.strict = (uint8_t)(flags & 1u);
    c.sel.rate_axis = (uint8_t)(sel & 7u);
    c.sel.temp_index = (uint8_t)((sel >> 3) & 7u);

    const uint8_t *p = r.p;
    size_t left = r.n;
    while (left > 0u) {
        uint32_t x = next_rand(&rng);
        size_t k = (flags & 8u) ? 1u : ((x & 7u) == 0u ? 0u : (x >> 3) % 300u);
        if (k > left) {
            k = left;
        }
        feed(&c, &d, p, k);
        p += k;
        left -= k;
        if ((flags & 2u) && (x >> 16) % 61u == 0u) {
            FUZZ_CHECK(tg8a_lmp_dec_flush(&d) == TG8A_OK, "flush");
            check_counters(&c, &d, 1);
        }
        if ((flags & 4u) && (x >> 16) % 37u == 1u) {
            FUZZ_CHECK(tg8a_lmp_dec_add_wraps(&d, (x >> 24) % 3u) == TG8A_OK, "add_wraps");
        }
    }
    /* end of input, as tg8a_lmp_dec_abandon's comment prescribes */
    for (;;) {
        feed(&c, &d, NULL, 0u);
        tg8a_status_t st = tg8a_lmp_dec_abandon(&d);
        FUZZ_CHECK(st == TG8A_OK || st == TG8A_E_NODATA, "abandon status %d", (int)st);
        if (st != TG8A_OK) {
            break;
        }
    }
    check_counters(&c, &d, 1);
    return 0;
}
