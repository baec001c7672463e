/* TG-8A frames: decoder, encoder and the payload layout table; see tg8a_lmp.h. */
#include "tg8a_lmp.h"

#include "tg8a_crc32.h"
#include "tg8a_le.h"

#define DEC_MAGIC 0x4C4D5044u
#define COUNTER_MOD 65536u

/* Status bits that make a rate axis or a temperature untrustworthy (see the header). */
#define RATE_BAD(i) ((uint16_t)(TG8A_LMP_ST_RATE_OVR(i) | TG8A_LMP_ST_BIT_FAIL))
#define TEMP_BAD ((uint16_t)(TG8A_LMP_ST_TEMP_FAULT | TG8A_LMP_ST_BIT_FAIL))

/* Field descriptions of the non-sample layouts (rows 2 and 3 of the table below). */
static const char *const st_state_names[3] = {"warmup", "measuring", "done"};
static const char *const verdict_names[3] = {"pending", "pass", "fail"};
static const char *const msg_names[2] = {"none", "selftest-record"};

static const tg8a_lmp_field_t report_fields[TG8A_LMP_RF_COUNT] = {
    {"counter", "", TG8A_LMP_FT_U16, 0u, 2u, 0u, NULL},
    {"st_state", "", TG8A_LMP_FT_U8, 2u, 1u, 3u, st_state_names},
    {"st_verdict", "", TG8A_LMP_FT_U8, 3u, 1u, 3u, verdict_names},
    {"st_failed", "", TG8A_LMP_FT_U32, 4u, 4u, 0u, NULL},
    {"n_samples", "", TG8A_LMP_FT_U64, 8u, 8u, 0u, NULL},
    {"n_invalid", "", TG8A_LMP_FT_U64, 16u, 8u, 0u, NULL},
    {"bias", "deg/s", TG8A_LMP_FT_F64, 24u, 8u, 0u, NULL},
    {"bias_std", "deg/s", TG8A_LMP_FT_F64, 32u, 8u, 0u, NULL},
    {"temp", "degC", TG8A_LMP_FT_F64, 40u, 8u, 0u, NULL},
    {"tau_short", "s", TG8A_LMP_FT_F64, 48u, 8u, 0u, NULL},
    {"dev_short", "deg/s", TG8A_LMP_FT_F64, 56u, 8u, 0u, NULL},
    {"arw", "deg/sqrt(s)", TG8A_LMP_FT_F64, 64u, 8u, 0u, NULL},
};

static const tg8a_lmp_field_t chunk_fields[TG8A_LMP_CF_COUNT] = {
    {"counter", "", TG8A_LMP_FT_U16, 0u, 2u, 0u, NULL},
    {"msg_type", "", TG8A_LMP_FT_U8, 2u, 1u, 2u, msg_names},
    {"n", "", TG8A_LMP_FT_U8, 3u, 1u, 0u, NULL},
    {"total", "", TG8A_LMP_FT_U16, 4u, 2u, 0u, NULL},
    {"offset", "", TG8A_LMP_FT_U16, 6u, 2u, 0u, NULL},
    {"data", "", TG8A_LMP_FT_BYTES, 8u, (uint8_t)TG8A_LMP_CHUNK_DATA, 0u, NULL},
};

/*
 * THE payload table. Both sample layouts seen in the maker's protocol put a u16 counter at 0, a
 * u16 status at 2, then 3 accelerations, 3 rates and 4 temperatures of 4 bytes each: 44 bytes.
 * Raw scales are a hypothesis for a tactical-grade part: 2^-14 deg/s per rate code (a 24-bit
 * code spans +-512 deg/s), 2^-18 g per acceleration code (+-32 g), 2^-8 degC per temperature
 * code. Powers of two keep code * scale exact in binary floating point.
 * The report and chunk rows are this library's own (firmware -> station, see the header): they
 * carry no sample, and their payloads are described field by field.
 */
static const tg8a_lmp_layout_t layouts[TG8A_LMP_N_LAYOUTS] = {
    {TG8A_LMP_TYPE_RAW, 44u, TG8A_LMP_KIND_I24, 0u, 2u, {4u, 8u, 12u}, {16u, 20u, 24u},
     {28u, 32u, 36u, 40u}, {RATE_BAD(0u), RATE_BAD(1u), RATE_BAD(2u)},
     {TEMP_BAD, TEMP_BAD, TEMP_BAD, TEMP_BAD}, 0x1p-14, 0x1p-18, 0x1p-8, "raw", 0u, NULL},
    {TG8A_LMP_TYPE_CAL, 44u, TG8A_LMP_KIND_F32, 0u, 2u, {4u, 8u, 12u}, {16u, 20u, 24u},
     {28u, 32u, 36u, 40u}, {RATE_BAD(0u), RATE_BAD(1u), RATE_BAD(2u)},
     {TEMP_BAD, TEMP_BAD, TEMP_BAD, TEMP_BAD}, 1.0, 1.0, 1.0, "cal", 0u, NULL},
    {TG8A_LMP_TYPE_REPORT, (uint8_t)TG8A_LMP_REPORT_BYTES, TG8A_LMP_KIND_REPORT, 0u, 0u,
     {0u, 0u, 0u}, {0u, 0u, 0u}, {0u, 0u, 0u, 0u}, {0u, 0u, 0u}, {0u, 0u, 0u, 0u}, 1.0, 1.0, 1.0,
     "report", TG8A_LMP_RF_COUNT, report_fields},
    {TG8A_LMP_TYPE_CHUNK, (uint8_t)TG8A_LMP_CHUNK_BYTES, TG8A_LMP_KIND_CHUNK, 0u, 0u,
     {0u, 0u, 0u}, {0u, 0u, 0u}, {0u, 0u, 0u, 0u}, {0u, 0u, 0u}, {0u, 0u, 0u, 0u}, 1.0, 1.0, 1.0,
     "chunk", TG8A_LMP_CF_COUNT, chunk_fields},
};

static int layout_index(uint8_t type)
{
    for (uint32_t i = 0; i < TG8A_LMP_N_LAYOUTS; i++) {
        if (layouts[i].type == type) {
            return (int)i;
        }
    }
    return -1;
}

const tg8a_lmp_layout_t *tg8a_lmp_layout(uint8_t type)
{
    int i = layout_index(type);
    return i < 0 ? NULL : &layouts[i];
}

const tg8a_lmp_layout_t *tg8a_lmp_layout_at(uint32_t i)
{
    return i < TG8A_LMP_N_LAYOUTS ? &layouts[i] : NULL;
}

/* Low 24 bits as two's complement; the top byte is ignored. */
static int32_t sext24(uint32_t u)
{
    return (int32_t)((u & 0xFFFFFFu) ^ 0x800000u) - (int32_t)0x800000;
}

/* NaN and +-Inf have an all-ones exponent; testing the bits needs no float arithmetic (no
 * soft-float call on a Cortex-M0+). */
static int f32_finite(uint32_t u)
{
    return ((u >> 23) & 0xFFu) != 0xFFu;
}

/* ---------------------------------------------------------------------------------------------
 * Decoder
 */

static void dec_clear_buffer(tg8a_lmp_dec_t *d)
{
    d->head = 0u;
    d->fill = 0u;
    d->pos = 0u;
    d->need = 0u;
    d->deliver = 0u;
    d->crc = TG8A_CRC32_INIT;
}

tg8a_status_t tg8a_lmp_dec_reset(tg8a_lmp_dec_t *d)
{
    if (d == NULL) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    d->cnt.bytes_in = 0u;
    d->cnt.frames_ok = 0u;
    d->cnt.crc_errors = 0u;
    d->cnt.resyncs = 0u;
    d->cnt.bytes_skipped = 0u;
    d->cnt.frames_lost = 0u;
    d->cnt.unknown_type = 0u;
    d->cnt.bad_length = 0u;
    d->cnt.oversize = 0u;
    for (uint32_t i = 0; i < TG8A_LMP_N_LAYOUTS; i++) {
        d->next_index[i] = 0u;
        d->wraps[i] = 0u;
        d->last_counter[i] = 0u;
        d->have_counter[i] = 0u;
    }
    dec_clear_buffer(d);
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_dec_init(tg8a_lmp_dec_t *d, const tg8a_lmp_dec_cfg_t *cfg)
{
    if (d == NULL) {
        return TG8A_E_NULL;
    }
    d->cfg.max_length = TG8A_LMP_MAX_DATA;
    d->cfg.strict = 0u;
    if (cfg != NULL) {
        if (cfg->max_length > TG8A_LMP_MAX_DATA) {
            return TG8A_E_ARG;
        }
        if (cfg->max_length != 0u) {
            d->cfg.max_length = cfg->max_length;
        }
        d->cfg.strict = cfg->strict != 0u ? 1u : 0u;
    }
    d->magic = DEC_MAGIC;
    return tg8a_lmp_dec_reset(d);
}

tg8a_status_t tg8a_lmp_dec_flush(tg8a_lmp_dec_t *d)
{
    if (d == NULL) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    if (d->deliver != 0u) {
        d->head = (uint16_t)(d->head + d->deliver);
    }
    d->cnt.bytes_skipped += (uint64_t)(d->fill - d->head);
    dec_clear_buffer(d);
    return TG8A_OK;
}

/* The candidate at head was not a frame: drop its preamble byte and rescan what follows. */
static void false_start(tg8a_lmp_dec_t *d);

tg8a_status_t tg8a_lmp_dec_abandon(tg8a_lmp_dec_t *d)
{
    if (d == NULL) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    if (d->deliver != 0u) {
        d->head = (uint16_t)(d->head + d->deliver);
        d->deliver = 0u;
    }
    if (d->head >= d->fill) {
        dec_clear_buffer(d);
        return TG8A_E_NODATA;
    }
    /* buffered bytes always start with the candidate's preamble */
    false_start(d);
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_dec_add_wraps(tg8a_lmp_dec_t *d, uint32_t wraps)
{
    if (d == NULL) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    for (uint32_t i = 0; i < TG8A_LMP_N_LAYOUTS; i++) {
        if (d->have_counter[i] != 0u) {
            d->wraps[i] += wraps;
        }
    }
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_dec_counters(const tg8a_lmp_dec_t *d, tg8a_lmp_counters_t *out)
{
    if (d == NULL || out == NULL) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    out->bytes_in = d->cnt.bytes_in;
    out->frames_ok = d->cnt.frames_ok;
    out->crc_errors = d->cnt.crc_errors;
    out->resyncs = d->cnt.resyncs;
    out->bytes_skipped = d->cnt.bytes_skipped;
    out->frames_lost = d->cnt.frames_lost;
    out->unknown_type = d->cnt.unknown_type;
    out->bad_length = d->cnt.bad_length;
    out->oversize = d->cnt.oversize;
    return TG8A_OK;
}

static void false_start(tg8a_lmp_dec_t *d)
{
    d->cnt.resyncs++;
    d->cnt.bytes_skipped++;
    d->head++;
    d->pos = 0u;
    d->need = 0u;
    if (d->head == d->fill) {
        d->head = 0u;
        d->fill = 0u;
    }
}

/* Fills *out from the complete, CRC-checked candidate and tracks its sample counter. */
static void deliver_frame(tg8a_lmp_dec_t *d, tg8a_lmp_frame_t *out)
{
    const uint8_t *f = &d->buf[d->head];
    out->address = f[1];
    out->type = f[2];
    out->length = f[3];
    out->data = &f[TG8A_LMP_HEADER];
    out->layout = NULL;
    out->index = 0u;
    out->lost = 0u;
    d->cnt.frames_ok++;
    int li = layout_index(out->type);
    if (li < 0) {
        d->cnt.unknown_type++;
    } else if (layouts[li].length != out->length) {
        d->cnt.bad_length++;
    } else {
        uint32_t i = (uint32_t)li;
        const tg8a_lmp_layout_t *lay = &layouts[i];
        uint16_t c = tg8a_le_get_u16(out->data + lay->counter_off);
        uint64_t index;
        if (d->have_counter[i] != 0u) {
            uint64_t lost = (uint64_t)(uint16_t)(c - d->last_counter[i] - 1u) +
                            d->wraps[i] * (uint64_t)COUNTER_MOD;
            index = d->next_index[i] + lost;
            out->lost = lost;
            d->cnt.frames_lost += lost;
        } else {
            index = c;
        }
        d->wraps[i] = 0u;
        d->have_counter[i] = 1u;
        d->last_counter[i] = c;
        d->next_index[i] = index + 1u;
        out->layout = lay;
        out->index = index;
    }
    d->deliver = d->need;
}

tg8a_status_t tg8a_lmp_decode(tg8a_lmp_dec_t *d, const uint8_t *in, size_t n, size_t *used,
                              tg8a_lmp_frame_t *out)
{
    if (d == NULL || used == NULL || out == NULL || (in == NULL && n != 0u)) {
        return TG8A_E_NULL;
    }
    if (d->magic != DEC_MAGIC) {
        return TG8A_E_STATE;
    }
    size_t u = 0u;
    *used = 0u;
    if (d->deliver != 0u) {
        d->head = (uint16_t)(d->head + d->deliver);
        d->deliver = 0u;
        d->pos = 0u;
        d->need = 0u;
        if (d->head == d->fill) {
            d->head = 0u;
            d->fill = 0u;
        }
    }
    /* Each pass consumes one input byte or advances head/pos over buffered bytes, and buffered
     * bytes are bounded by TG8A_LMP_MAX_FRAME, so the loop ends. */
    for (;;) {
        uint8_t b;
        uint32_t at = (uint32_t)d->head + d->pos;
        if (at < d->fill) {
            b = d->buf[at];
        } else if (u < n) {
            if (d->fill == TG8A_LMP_MAX_FRAME) {
                /* only the candidate (pos < need <= MAX bytes) is buffered, so head > 0 here */
                uint16_t k = 0u;
                for (uint16_t j = d->head; j < d->fill; j++) {
                    d->buf[k++] = d->buf[j];
                }
                d->fill = k;
                d->head = 0u;
            }
            b = in[u++];
            d->cnt.bytes_in++;
            d->buf[d->fill++] = b;
        } else {
            *used = u;
            return TG8A_E_NODATA;
        }

        if (d->pos == 0u) {
            if (b != TG8A_LMP_PREAMBLE) {
                d->cnt.bytes_skipped++;
                d->head++;
                if (d->head == d->fill) {
                    d->head = 0u;
                    d->fill = 0u;
                }
                continue;
            }
            d->crc = tg8a_crc32_update(TG8A_CRC32_INIT, &b, 1u);
            d->pos = 1u;
            continue;
        }
        if (d->pos < TG8A_LMP_HEADER) {
            d->crc = tg8a_crc32_update(d->crc, &b, 1u);
            d->pos++;
            if (d->pos == TG8A_LMP_HEADER) {
                uint8_t type = d->buf[d->head + 2u];
                uint8_t len = b;
                int reject = 0;
                if (len > d->cfg.max_length) {
                    d->cnt.oversize++;
                    reject = 1;
                } else if (d->cfg.strict != 0u) {
                    const tg8a_lmp_layout_t *lay = tg8a_lmp_layout(type);
                    if (lay == NULL) {
                        d->cnt.unknown_type++;
                        reject = 1;
                    } else if (lay->length != len) {
                        d->cnt.bad_length++;
                        reject = 1;
                    }
                }
                if (reject) {
                    false_start(d);
                    continue;
                }
                d->need = (uint16_t)(TG8A_LMP_HEADER + len + TG8A_LMP_TRAILER);
            }
            continue;
        }
        if (d->pos < d->need - TG8A_LMP_TRAILER) {
            d->crc = tg8a_crc32_update(d->crc, &b, 1u);
            d->pos++;
            continue;
        }
        d->pos++;
        if (d->pos < d->need) {
            continue;
        }
        uint32_t got = tg8a_le_get_u32(&d->buf[d->head + d->need - TG8A_LMP_TRAILER]);
        if (got != tg8a_crc32_final(d->crc)) {
            d->cnt.crc_errors++;
            false_start(d);
            continue;
        }
        deliver_frame(d, out);
        *used = u;
        return TG8A_OK;
    }
}

/* ---------------------------------------------------------------------------------------------
 * Encoder and payloads
 */

tg8a_status_t tg8a_lmp_encode(uint8_t address, uint8_t type, const uint8_t *data, size_t len,
                              uint8_t *out, size_t cap, size_t *out_len)
{
    if (out == NULL || out_len == NULL || (data == NULL && len != 0u)) {
        return TG8A_E_NULL;
    }
    if (len > TG8A_LMP_MAX_DATA) {
        return TG8A_E_ARG;
    }
    size_t total = TG8A_LMP_HEADER + len + TG8A_LMP_TRAILER;
    if (cap < total) {
        return TG8A_E_SIZE;
    }
    out[0] = TG8A_LMP_PREAMBLE;
    out[1] = address;
    out[2] = type;
    out[3] = (uint8_t)len;
    for (size_t i = 0; i < len; i++) {
        out[TG8A_LMP_HEADER + i] = data[i];
    }
    tg8a_le_put_u32(&out[TG8A_LMP_HEADER + len], tg8a_crc32(out, TG8A_LMP_HEADER + len));
    *out_len = total;
    return TG8A_OK;
}

static int put_field(uint8_t *p, uint8_t kind, int32_t code, float value)
{
    if (kind == TG8A_LMP_KIND_I24) {
        if (code < -0x800000 || code > 0x7FFFFF) {
            return -1;
        }
        tg8a_le_put_i32(p, code);
    } else {
        tg8a_le_put_f32(p, value);
    }
    return 0;
}

tg8a_status_t tg8a_lmp_pack(uint8_t type, const tg8a_lmp_values_t *v, uint8_t *data, size_t cap,
                            size_t *out_len)
{
    if (v == NULL || data == NULL || out_len == NULL) {
        return TG8A_E_NULL;
    }
    const tg8a_lmp_layout_t *lay = tg8a_lmp_layout(type);
    if (lay == NULL || !TG8A_LMP_IS_SAMPLE_KIND(lay->kind)) {
        return TG8A_E_ARG;
    }
    if (cap < lay->length) {
        return TG8A_E_SIZE;
    }
    for (uint32_t i = 0; i < lay->length; i++) {
        data[i] = 0u;
    }
    tg8a_le_put_u16(data + lay->counter_off, v->counter);
    tg8a_le_put_u16(data + lay->status_off, v->status);
    int bad = 0;
    for (uint32_t i = 0; i < 3u; i++) {
        bad |= put_field(data + lay->accel_off[i], lay->kind, v->accel[i], v->accel_f[i]);
        bad |= put_field(data + lay->rate_off[i], lay->kind, v->rate[i], v->rate_f[i]);
    }
    for (uint32_t i = 0; i < 4u; i++) {
        bad |= put_field(data + lay->temp_off[i], lay->kind, v->temp[i], v->temp_f[i]);
    }
    if (bad != 0) {
        return TG8A_E_ARG;
    }
    *out_len = lay->length;
    return TG8A_OK;
}

static void get_field(const uint8_t *p, uint8_t kind, int32_t *code, float *value)
{
    if (kind == TG8A_LMP_KIND_I24) {
        *code = sext24(tg8a_le_get_u32(p));
        *value = 0.0f;
    } else {
        *code = 0;
        *value = tg8a_le_get_f32(p);
    }
}

tg8a_status_t tg8a_lmp_unpack(const tg8a_lmp_frame_t *f, tg8a_lmp_values_t *v)
{
    if (f == NULL || v == NULL) {
        return TG8A_E_NULL;
    }
    const tg8a_lmp_layout_t *lay = f->layout;
    if (lay == NULL || f->data == NULL || f->length != lay->length ||
        !TG8A_LMP_IS_SAMPLE_KIND(lay->kind)) {
        return TG8A_E_FORMAT;
    }
    v->counter = tg8a_le_get_u16(f->data + lay->counter_off);
    v->status = tg8a_le_get_u16(f->data + lay->status_off);
    for (uint32_t i = 0; i < 3u; i++) {
        get_field(f->data + lay->accel_off[i], lay->kind, &v->accel[i], &v->accel_f[i]);
        get_field(f->data + lay->rate_off[i], lay->kind, &v->rate[i], &v->rate_f[i]);
    }
    for (uint32_t i = 0; i < 4u; i++) {
        get_field(f->data + lay->temp_off[i], lay->kind, &v->temp[i], &v->temp_f[i]);
    }
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_sample(const tg8a_lmp_frame_t *f, const tg8a_lmp_select_t *sel,
                              tg8a_lmp_sample_t *out)
{
    if (f == NULL || out == NULL) {
        return TG8A_E_NULL;
    }
    uint32_t axis = 2u; /* z: the TG-8A is a single-axis (z) rate gyro */
    uint32_t ti = 0u;
    if (sel != NULL) {
        if (sel->rate_axis > TG8A_LMP_AXIS_Z || sel->temp_index > 4u) {
            return TG8A_E_ARG;
        }
        if (sel->rate_axis != TG8A_LMP_AXIS_DEFAULT) {
            axis = (uint32_t)sel->rate_axis - 1u;
        }
        if (sel->temp_index != 0u) {
            ti = (uint32_t)sel->temp_index - 1u;
        }
    }
    const tg8a_lmp_layout_t *lay = f->layout;
    if (lay == NULL || f->data == NULL || f->length != lay->length ||
        !TG8A_LMP_IS_SAMPLE_KIND(lay->kind)) {
        return TG8A_E_FORMAT;
    }
    out->index = f->index;
    out->counter = tg8a_le_get_u16(f->data + lay->counter_off);
    out->status = tg8a_le_get_u16(f->data + lay->status_off);
    out->kind = lay->kind;
    out->flags = 0u;
    if ((out->status & lay->rate_invalid[axis]) != 0u) {
        out->flags |= TG8A_LMP_F_RATE_INVALID;
    }
    if ((out->status & lay->temp_invalid[ti]) != 0u) {
        out->flags |= TG8A_LMP_F_TEMP_INVALID;
    }
    get_field(f->data + lay->rate_off[axis], lay->kind, &out->rate_counts, &out->rate_f);
    get_field(f->data + lay->temp_off[ti], lay->kind, &out->temp_counts, &out->temp_f);
    if (lay->kind == TG8A_LMP_KIND_F32) {
        if (!f32_finite(tg8a_le_get_u32(f->data + lay->rate_off[axis]))) {
            out->flags |= TG8A_LMP_F_RATE_INVALID;
        }
        if (!f32_finite(tg8a_le_get_u32(f->data + lay->temp_off[ti]))) {
            out->flags |= TG8A_LMP_F_TEMP_INVALID;
        }
    }
    return TG8A_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Reports and chunks: written and read through the field descriptions of their table rows
 */

/* An integer field (truncated to the field's width) at its offset. */
static void put_uint(uint8_t *data, const tg8a_lmp_field_t *f, uint64_t v)
{
    uint8_t *p = data + f->offset;
    switch (f->type) {
    case TG8A_LMP_FT_U8: p[0] = (uint8_t)(v & 0xFFu); break;
    case TG8A_LMP_FT_U16: tg8a_le_put_u16(p, (uint16_t)(v & 0xFFFFu)); break;
    case TG8A_LMP_FT_U32: tg8a_le_put_u32(p, (uint32_t)(v & 0xFFFFFFFFu)); break;
    case TG8A_LMP_FT_U64: tg8a_le_put_u64(p, v); break;
    default: break;
    }
}

static uint64_t get_uint(const uint8_t *data, const tg8a_lmp_field_t *f)
{
    const uint8_t *p = data + f->offset;
    switch (f->type) {
    case TG8A_LMP_FT_U8: return p[0];
    case TG8A_LMP_FT_U16: return tg8a_le_get_u16(p);
    case TG8A_LMP_FT_U32: return tg8a_le_get_u32(p);
    case TG8A_LMP_FT_U64: return tg8a_le_get_u64(p);
    default: return 0u;
    }
}

static void put_f64(uint8_t *data, const tg8a_lmp_field_t *f, double v)
{
    tg8a_le_put_f64(data + f->offset, v);
}

static double get_f64(const uint8_t *data, const tg8a_lmp_field_t *f)
{
    return tg8a_le_get_f64(data + f->offset);
}

/* The row of a non-sample kind, and a frame's data when the frame is of that row. */
static const tg8a_lmp_layout_t *layout_of_kind(uint8_t kind)
{
    for (uint32_t i = 0; i < TG8A_LMP_N_LAYOUTS; i++) {
        if (layouts[i].kind == kind) {
            return &layouts[i];
        }
    }
    return NULL;
}

static const uint8_t *frame_data_of(const tg8a_lmp_frame_t *f, uint8_t kind)
{
    const tg8a_lmp_layout_t *lay = f->layout;
    if (lay == NULL || lay->kind != kind || f->data == NULL || f->length != lay->length) {
        return NULL;
    }
    return f->data;
}

static void clear(uint8_t *data, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        data[i] = 0u;
    }
}

tg8a_status_t tg8a_lmp_report_pack(const tg8a_lmp_report_t *r, uint8_t *data, size_t cap,
                                   size_t *out_len)
{
    if (r == NULL || data == NULL || out_len == NULL) {
        return TG8A_E_NULL;
    }
    const tg8a_lmp_layout_t *lay = layout_of_kind(TG8A_LMP_KIND_REPORT);
    if (cap < lay->length) {
        return TG8A_E_SIZE;
    }
    const tg8a_lmp_field_t *f = lay->fields;
    clear(data, lay->length);
    put_uint(data, &f[TG8A_LMP_RF_COUNTER], r->counter);
    put_uint(data, &f[TG8A_LMP_RF_ST_STATE], r->st_state);
    put_uint(data, &f[TG8A_LMP_RF_ST_VERDICT], r->st_verdict);
    put_uint(data, &f[TG8A_LMP_RF_ST_FAILED], r->st_failed);
    put_uint(data, &f[TG8A_LMP_RF_N_SAMPLES], r->n_samples);
    put_uint(data, &f[TG8A_LMP_RF_N_INVALID], r->n_invalid);
    put_f64(data, &f[TG8A_LMP_RF_BIAS], r->bias);
    put_f64(data, &f[TG8A_LMP_RF_BIAS_STD], r->bias_std);
    put_f64(data, &f[TG8A_LMP_RF_TEMP], r->temp);
    put_f64(data, &f[TG8A_LMP_RF_TAU_SHORT], r->tau_short);
    put_f64(data, &f[TG8A_LMP_RF_DEV_SHORT], r->dev_short);
    put_f64(data, &f[TG8A_LMP_RF_ARW], r->arw);
    *out_len = lay->length;
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_report_unpack(const tg8a_lmp_frame_t *fr, tg8a_lmp_report_t *r)
{
    if (fr == NULL || r == NULL) {
        return TG8A_E_NULL;
    }
    const uint8_t *d = frame_data_of(fr, TG8A_LMP_KIND_REPORT);
    if (d == NULL) {
        return TG8A_E_FORMAT;
    }
    const tg8a_lmp_field_t *f = fr->layout->fields;
    r->counter = (uint16_t)get_uint(d, &f[TG8A_LMP_RF_COUNTER]);
    r->st_state = (uint8_t)get_uint(d, &f[TG8A_LMP_RF_ST_STATE]);
    r->st_verdict = (uint8_t)get_uint(d, &f[TG8A_LMP_RF_ST_VERDICT]);
    r->st_failed = (uint32_t)get_uint(d, &f[TG8A_LMP_RF_ST_FAILED]);
    r->n_samples = get_uint(d, &f[TG8A_LMP_RF_N_SAMPLES]);
    r->n_invalid = get_uint(d, &f[TG8A_LMP_RF_N_INVALID]);
    r->bias = get_f64(d, &f[TG8A_LMP_RF_BIAS]);
    r->bias_std = get_f64(d, &f[TG8A_LMP_RF_BIAS_STD]);
    r->temp = get_f64(d, &f[TG8A_LMP_RF_TEMP]);
    r->tau_short = get_f64(d, &f[TG8A_LMP_RF_TAU_SHORT]);
    r->dev_short = get_f64(d, &f[TG8A_LMP_RF_DEV_SHORT]);
    r->arw = get_f64(d, &f[TG8A_LMP_RF_ARW]);
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_chunk_pack(uint16_t counter, uint8_t msg_type, const uint8_t *msg,
                                  size_t total, size_t offset, size_t n, uint8_t *data,
                                  size_t cap, size_t *out_len)
{
    if (msg == NULL || data == NULL || out_len == NULL) {
        return TG8A_E_NULL;
    }
    if (n == 0u || n > TG8A_LMP_CHUNK_DATA || total > 0xFFFFu || offset > total ||
        n > total - offset) {
        return TG8A_E_ARG;
    }
    const tg8a_lmp_layout_t *lay = layout_of_kind(TG8A_LMP_KIND_CHUNK);
    if (cap < lay->length) {
        return TG8A_E_SIZE;
    }
    const tg8a_lmp_field_t *f = lay->fields;
    clear(data, lay->length);
    put_uint(data, &f[TG8A_LMP_CF_COUNTER], counter);
    put_uint(data, &f[TG8A_LMP_CF_MSG_TYPE], msg_type);
    put_uint(data, &f[TG8A_LMP_CF_N], n);
    put_uint(data, &f[TG8A_LMP_CF_TOTAL], total);
    put_uint(data, &f[TG8A_LMP_CF_OFFSET], offset);
    for (size_t i = 0; i < n; i++) {
        data[f[TG8A_LMP_CF_DATA].offset + i] = msg[offset + i];
    }
    *out_len = lay->length;
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_chunk_unpack(const tg8a_lmp_frame_t *fr, tg8a_lmp_chunk_t *c)
{
    if (fr == NULL || c == NULL) {
        return TG8A_E_NULL;
    }
    const uint8_t *d = frame_data_of(fr, TG8A_LMP_KIND_CHUNK);
    if (d == NULL) {
        return TG8A_E_FORMAT;
    }
    const tg8a_lmp_field_t *f = fr->layout->fields;
    uint32_t n = (uint32_t)get_uint(d, &f[TG8A_LMP_CF_N]);
    uint32_t total = (uint32_t)get_uint(d, &f[TG8A_LMP_CF_TOTAL]);
    uint32_t offset = (uint32_t)get_uint(d, &f[TG8A_LMP_CF_OFFSET]);
    if (n == 0u || n > TG8A_LMP_CHUNK_DATA || offset > total || n > total - offset) {
        return TG8A_E_FORMAT;
    }
    c->counter = (uint16_t)get_uint(d, &f[TG8A_LMP_CF_COUNTER]);
    c->msg_type = (uint8_t)get_uint(d, &f[TG8A_LMP_CF_MSG_TYPE]);
    c->n = (uint8_t)n;
    c->total = (uint16_t)total;
    c->offset = (uint16_t)offset;
    for (uint32_t i = 0; i < TG8A_LMP_CHUNK_DATA; i++) {
        c->data[i] = i < n ? d[f[TG8A_LMP_CF_DATA].offset + i] : 0u;
    }
    return TG8A_OK;
}

tg8a_status_t tg8a_lmp_field_get(const tg8a_lmp_frame_t *fr, uint32_t i, uint64_t *u, double *d)
{
    if (fr == NULL || u == NULL || d == NULL) {
        return TG8A_E_NULL;
    }
    const tg8a_lmp_layout_t *lay = fr->layout;
    if (lay == NULL || fr->data == NULL || fr->length != lay->length || i >= lay->n_fields) {
        return TG8A_E_FORMAT;
    }
    const tg8a_lmp_field_t *f = &lay->fields[i];
    *u = 0u;
    *d = 0.0;
    if (f->type == TG8A_LMP_FT_F64) {
        *d = get_f64(fr->data, f);
        return TG8A_OK;
    }
    if (f->type == TG8A_LMP_FT_BYTES) {
        return TG8A_E_ARG;
    }
    *u = get_uint(fr->data, f);
    return TG8A_OK;
}
