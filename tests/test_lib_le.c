/* lib/tg8a_le.h, the little-endian get/put shared by the frame codec, the self-test record and the
 * host: byte order, the signed and float conversions (bit for bit), and unaligned buffers. */
#include <math.h>
#include <string.h>

#include "tg8a_le.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

static void byte_order(void **state)
{
    (void)state;
    uint8_t b[8];
    tg8a_le_put_u16(b, 0x1234u);
    assert_int_equal(b[0], 0x34);
    assert_int_equal(b[1], 0x12);
    tg8a_le_put_u32(b, 0x12345678u);
    assert_memory_equal(b, "\x78\x56\x34\x12", 4);
    tg8a_le_put_u64(b, 0x0123456789ABCDEFull);
    assert_memory_equal(b, "\xEF\xCD\xAB\x89\x67\x45\x23\x01", 8);
    assert_true(tg8a_le_get_u64(b) == 0x0123456789ABCDEFull);
    assert_true(tg8a_le_get_u32(b) == 0x89ABCDEFu);
    assert_true(tg8a_le_get_u16(b + 6) == 0x0123u);
}

static void signed_values(void **state)
{
    (void)state;
    static const int32_t v[] = {0, 1, -1, 0x7FFFFFFF, -0x7FFFFFFF - 1, -8388608, 8388607, -2};
    uint8_t b[4];
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        tg8a_le_put_i32(b, v[i]);
        assert_true(tg8a_le_get_u32(b) == (uint32_t)v[i]);
        assert_true(tg8a_le_get_i32(b) == v[i]);
    }
    tg8a_le_put_u32(b, 0x80000000u);
    assert_true(tg8a_le_get_i32(b) == -0x7FFFFFFF - 1);
    tg8a_le_put_u32(b, 0xFFFFFFFEu);
    assert_true(tg8a_le_get_i32(b) == -2);
}

/* Floats are carried as bit patterns: -0.0, subnormals, infinities and NaN payloads survive. */
static void float_bits(void **state)
{
    (void)state;
    uint8_t b[8];
    static const uint32_t f32[] = {0x00000000u, 0x80000000u, 0x00000001u, 0x7F800000u,
                                   0xFF800000u, 0x7FC00001u, 0x7FA00001u, 0x3F800000u};
    for (size_t i = 0; i < sizeof f32 / sizeof f32[0]; i++) {
        tg8a_le_put_u32(b, f32[i]);
        float f = tg8a_le_get_f32(b);
        uint8_t c[4];
        tg8a_le_put_f32(c, f);
        assert_memory_equal(b, c, 4);
    }
    tg8a_le_put_f32(b, 1.0f);
    assert_true(tg8a_le_get_u32(b) == 0x3F800000u);
    static const uint64_t f64[] = {0x0ull, 0x8000000000000000ull, 0x1ull, 0x7FF0000000000000ull,
                                   0x7FF8000000000001ull, 0x7FF4000000000001ull,
                                   0x3FF0000000000000ull, 0xFFEFFFFFFFFFFFFFull};
    for (size_t i = 0; i < sizeof f64 / sizeof f64[0]; i++) {
        tg8a_le_put_u64(b, f64[i]);
        double d = tg8a_le_get_f64(b);
        uint8_t c[8];
        tg8a_le_put_f64(c, d);
        assert_memory_equal(b, c, 8);
    }
    tg8a_le_put_f64(b, -2.5);
    assert_true(tg8a_le_get_f64(b) == -2.5);
    assert_true(tg8a_le_get_u64(b) == 0xC004000000000000ull);
}

/* Every offset of a buffer (the frame fields sit at odd offsets behind a 4-byte header), against
 * the byte-by-byte definition, and the bytes around a put are never touched. */
static void unaligned_random(void **state)
{
    (void)state;
    rng_t g;
    rng_seed(&g, 8);
    uint8_t buf[24];
    for (int it = 0; it < 20000; it++) {
        uint64_t v = rng_next(&g);
        size_t at = (size_t)(rng_next(&g) % 9u) + 4u;
        memset(buf, 0xA5, sizeof buf);
        tg8a_le_put_u64(buf + at, v);
        for (size_t i = 0; i < 8u; i++) {
            assert_int_equal(buf[at + i], (uint8_t)(v >> (8u * i)));
        }
        assert_int_equal(buf[at - 1u], 0xA5);
        assert_int_equal(buf[at + 8u], 0xA5);
        assert_true(tg8a_le_get_u64(buf + at) == v);
        assert_true(tg8a_le_get_u32(buf + at + 1u) == (uint32_t)(v >> 8));
        assert_true(tg8a_le_get_u16(buf + at + 3u) == (uint16_t)(v >> 24));
        memset(buf, 0xA5, sizeof buf);
        tg8a_le_put_u16(buf + at, (uint16_t)v);
        assert_int_equal(buf[at + 2u], 0xA5);
        tg8a_le_put_u32(buf + at, (uint32_t)v);
        assert_int_equal(buf[at + 4u], 0xA5);
        assert_true(tg8a_le_get_u32(buf + at) == (uint32_t)v);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(byte_order),
        cmocka_unit_test(signed_values),
        cmocka_unit_test(float_bits),
        cmocka_unit_test(unaligned_random),
    };
    return cmocka_run_group_tests_name("le_" TG8A_VARIANT, tests, NULL, NULL);
}
