/* The integer float front-end of cores without an FPU (lib/tg8a_quant.c built with
 * TG8A_QUANT_INT) against the float version the host builds: the same count or the same
 * rejection for every input, bit for bit (both compute one IEEE-754 product and round it the
 * same way, so there is no tolerance). The float version is the library's, linked as usual; the
 * integer one is this file's copy under other names. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "tg8a_quant.h"
#include "tg8a_sim.h"
#include "tg8a_test.h"

#define TG8A_QUANT_INT 1
#define tg8a_quantize_f32 quant_int_f32
#define tg8a_quantize_f64 quant_int_f64
#include "tg8a_quant.c"
#undef tg8a_quantize_f32
#undef tg8a_quantize_f64

static float f_of(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static void check(float v, float inv)
{
    int32_t a = 12345, b = 12345;
    tg8a_status_t sa = quant_int_f32(v, inv, &a), sb = tg8a_quantize_f32(v, inv, &b);
    if (sa != sb || (sa == TG8A_OK && a != b)) {
        print_error("quantize_f32(%.9g, %.9g): integer %d, %d; float %d, %d\n", (double)v,
                    (double)inv, (int)sa, (int)a, (int)sb, (int)b);
        fail();
    }
}

static void integer_matches_float(void **state)
{
    (void)state;
    rng_t g;
    rng_seed(&g, 77);
    for (int i = 0; i < 1000000; i++) {
        uint32_t u = (uint32_t)rng_next(&g), w = (uint32_t)rng_next(&g);
        switch (i % 4) {
        case 0: /* products of magnitude 2^-4 .. 2^34: the rounding and range edges */
            u = (u & 0x807FFFFFu) | ((uint32_t)(100u + rng_next(&g) % 40u) << 23);
            w = (w & 0x007FFFFFu) | ((uint32_t)(123u + rng_next(&g) % 10u) << 23);
            break;
        case 1: /* short mantissas: exact halves and ties */
            u &= ~((1u << (rng_next(&g) % 23u)) - 1u);
            w = (w & 0x007FFFFFu & ~((1u << (rng_next(&g) % 23u)) - 1u)) |
                ((uint32_t)(120u + rng_next(&g) % 16u) << 23);
            break;
        case 2: /* inv = 1: the value's own rounding */
            u = (u & 0x807FFFFFu) | ((uint32_t)(120u + rng_next(&g) % 40u) << 23);
            w = 0x3F800000u;
            break;
        default: /* any bit patterns: NaN, infinities, subnormals, overflow */
            break;
        }
        check(f_of(u), f_of(w));
    }
    const float fixed[] = {0.0f, -0.0f, 0.5f, -0.5f, 1.5f, -1.5f, 2.5f, 0.49999997f,
                           -0.49999997f, 2147483520.0f, -2147483648.0f, 2147483648.0f,
                           8388607.5f, -8388607.5f, FLT_MIN, FLT_MAX, INFINITY, -INFINITY, NAN,
                           1e-45f, 16777215.0f};
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
        for (size_t j = 0; j < sizeof fixed / sizeof fixed[0]; j++) {
            check(fixed[i], fixed[j]);
        }
        check(fixed[i], 1.0f);
        check(fixed[i], 3.0f);
    }
    int32_t c;
    assert_int_equal(quant_int_f32(1.0f, 1.0f, NULL), TG8A_E_NULL);
    assert_int_equal(quant_int_f32(-2147483648.0f, 1.0f, &c), TG8A_OK);
    assert_int_equal(c, INT32_MIN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(integer_matches_float),
    };
    return cmocka_run_group_tests_name("quant_int_" TG8A_VARIANT, tests, NULL, NULL);
}
