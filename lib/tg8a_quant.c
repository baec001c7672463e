/* Float to count quantization; see tg8a_quant.h. */
#include "tg8a_quant.h"

#include "tg8a_opts.h"

/* Rounding is done as truncation plus a test of the exact fractional part: the shortcut
 * trunc(t + 0.5) is wrong for the largest value below 0.5 (the sum rounds up to 1). */

typedef union {
    float f;
    uint32_t u;
} quant_fbits_t; /* union punning: C99's way to read a float's bits */

#if defined(TG8A_QUANT_INT) || (defined(__arm__) && !defined(__ARM_FP))
/* Without a floating-point unit (Cortex-M0+, M3) the float product and its rounding are done in
 * integer code, bit for bit what the float code below computes (its product is one IEEE-754
 * rounding to 24 bits, its compares and its fraction are exact): libgcc's soft float, about
 * 1.9 KB on the M0+, stays out of the image. TG8A_QUANT_INT builds this version anywhere (the
 * test compares the two). */
tg8a_status_t tg8a_quantize_f32(float value, float inv_resolution, int32_t *counts)
{
    if (counts == NULL) {
        return TG8A_E_NULL;
    }
    quant_fbits_t a, b;
    a.f = value;
    b.f = inv_resolution;
    uint32_t ea = (a.u >> 23) & 0xFFu, eb = (b.u >> 23) & 0xFFu;
    if (ea == 0xFFu || eb == 0xFFu) {
        return TG8A_REJECTED; /* NaN or an infinity: the product is NaN or infinite */
    }
    /* |product| = ma mb 2^e exactly (a subnormal has exponent field 0 and scale 2^-149) */
    uint64_t p = (uint64_t)((a.u & 0x7FFFFFu) | (ea != 0u ? 0x800000u : 0u)) *
                 ((b.u & 0x7FFFFFu) | (eb != 0u ? 0x800000u : 0u));
    int32_t e = (int32_t)(ea + (ea == 0u) + eb + (eb == 0u)) - 300;
    uint32_t c = 0u;
    if (p != 0u) {
        while ((p >> 47) == 0u) {
            p <<= 1;
            e--;
        }
        /* below 2^-2 the float product (subnormal or not) is below 1/2: count 0 */
        if (e + 48 > -2) {
            uint64_t q = p >> 24, rem = p & 0xFFFFFFu; /* to nearest float, ties to even */
            if (rem > 0x800000u || (rem == 0x800000u && (q & 1u) != 0u)) {
                q++;
            }
            int32_t k = e + 24; /* the float product is q 2^k, q <= 2^24 */
            uint64_t lim = (uint64_t)1u << 31;
            if (k >= 0) {
                if (k > 8 || (q << k) > lim || ((q << k) == lim && (a.u ^ b.u) >> 31 == 0u)) {
                    return TG8A_REJECTED; /* outside [-2^31, 2^31) */
                }
                c = (uint32_t)(q << k);
            } else { /* half away from zero: add the bit of weight 1/2 */
                uint32_t sh = (uint32_t)-k;
                c = (uint32_t)((q >> sh) + ((q >> (sh - 1u)) & 1u));
            }
        }
    }
    /* c <= 2^31, and 2^31 only with a negative sign: -(c - 1) - 1 is INT32_MIN then */
    *counts = c == 0u ? 0 : (a.u ^ b.u) >> 31 != 0u ? -(int32_t)(c - 1u) - 1 : (int32_t)c;
    return TG8A_OK;
}
#elif TG8A_OPT_SMALL != 0
/* Built for size: the same counts in fewer instructions. The range test reads the product's
 * exponent field (below 158: |t| < 2^31; NaN and infinities have 255) with -2^31 the one value
 * beyond it that is in range; the rounding adds trunc(2 f), which is 1 for f >= 1/2, -1 for
 * f <= -1/2 and 0 between (2 f is exact). No float compares and no float constants. */
tg8a_status_t tg8a_quantize_f32(float value, float inv_resolution, int32_t *counts)
{
    if (counts == NULL) {
        return TG8A_E_NULL;
    }
    quant_fbits_t t;
    t.f = value * inv_resolution;
    if (((t.u >> 23) & 0xFFu) >= 158u && t.u != 0xCF000000u) {
        return TG8A_REJECTED;
    }
    int32_t i = (int32_t)t.f;
    float f = t.f - (float)i; /* exact: i and t differ by less than 1 */
    *counts = i + (int32_t)(f + f);
    return TG8A_OK;
}
#else
tg8a_status_t tg8a_quantize_f32(float value, float inv_resolution, int32_t *counts)
{
    if (counts == NULL) {
        return TG8A_E_NULL;
    }
    float t = value * inv_resolution;
    /* NaN fails both comparisons; +-Inf and everything beyond int32 fail one of them. The bounds
     * are exact in float (-2^31 and 2^31). */
    if (!(t >= -2147483648.0f && t < 2147483648.0f)) {
        return TG8A_REJECTED;
    }
    /* int32 truncation is in range, and the +-1 below cannot overflow: floats of magnitude near
     * 2^31 are whole numbers, so their fraction is 0. */
    int32_t i = (int32_t)t;
    float f = t - (float)i; /* exact: i and t differ by less than 1 */
    if (f >= 0.5f) {
        i++;
    } else if (f <= -0.5f) {
        i--;
    }
    *counts = i;
    return TG8A_OK;
}
#endif

tg8a_status_t tg8a_quantize_f64(double value, double inv_resolution, int32_t *counts)
{
    if (counts == NULL) {
        return TG8A_E_NULL;
    }
    double t = value * inv_resolution;
    if (!(t > -2147483649.0 && t < 2147483648.0)) {
        return TG8A_REJECTED;
    }
    int64_t i = (int64_t)t;
    double f = t - (double)i; /* exact: i and t differ by less than 1 */
    if (f >= 0.5) {
        i++;
    } else if (f <= -0.5) {
        i--;
    }
    if (i > INT32_MAX || i < INT32_MIN) {
        return TG8A_REJECTED;
    }
    *counts = (int32_t)i;
    return TG8A_OK;
}
