/* Conversions of the exact 96-bit accumulators to double, and the shared copy of the 96-bit
 * square accumulation that builds for size use; see tg8a_types.h. */
#define TG8A_WIDE_C 1
#include "tg8a_types.h"

#include "tg8a_math.h"

double tg8a_u96_to_double(const tg8a_u96_t *v)
{
    if (v == NULL) {
        return tg8a_nan();
    }
    /* The first product and sum are exact below 2^64 except for one rounding; the second
     * multiplication is by a power of two; so the result is within 2 ulp. */
    double hi = (double)v->w[2] * 4294967296.0 + (double)v->w[1];
    return hi * 4294967296.0 + (double)v->w[0];
}

double tg8a_s96_to_double(const tg8a_u96_t *v)
{
    if (v == NULL) {
        return tg8a_nan();
    }
    if ((v->w[2] >> 31) == 0u) {
        return tg8a_u96_to_double(v);
    }
    /* two's complement negation, then the unsigned conversion */
    tg8a_u96_t n;
    uint64_t c = (uint64_t)(uint32_t)~v->w[0] + 1u;
    n.w[0] = (uint32_t)c;
    c = (c >> 32) + (uint32_t)~v->w[1];
    n.w[1] = (uint32_t)c;
    n.w[2] = (uint32_t)((c >> 32) + (uint32_t)~v->w[2]);
    return -tg8a_u96_to_double(&n);
}
