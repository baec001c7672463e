/* Freestanding floating-point helpers; see tg8a_math.h. */
#include "tg8a_math.h"

/* Union punning is the C99-sanctioned way (and GCC-documented) to read a double's bits without
 * memcpy, which a freestanding build must not call. */
typedef union {
    double d;
    uint64_t u;
} tg8a_bits_t;

int tg8a_isfinite(double x)
{
    tg8a_bits_t b;
    b.d = x;
    return ((b.u >> 52) & 0x7FFu) != 0x7FFu;
}

int tg8a_is_zero(double x)
{
    tg8a_bits_t b;
    b.d = x;
    return (((uint32_t)(b.u >> 32) << 1) | (uint32_t)b.u) == 0u; /* 32-bit words, as below */
}

int tg8a_finite_positive(double x)
{
    tg8a_bits_t b;
    b.d = x;
    /* sign clear, not zero, exponent field below all ones */
    return b.u != 0u && b.u < 0x7FF0000000000000u;
}

int tg8a_cfg_positive(double *dst, double v)
{
    tg8a_bits_t b;
    b.d = v;
    uint32_t hi = (uint32_t)(b.u >> 32); /* the tests on 32-bit words: shorter on the MCU */
    if (((hi << 1) | (uint32_t)b.u) == 0u) {
        return 1; /* +-0: the default */
    }
    if (hi >= 0x7FF00000u) {
        return 0; /* the sign bit set, an infinity or NaN (tg8a_finite_positive's test) */
    }
    *dst = v;
    return 1;
}

int tg8a_in_range(double x, int nonzero)
{
    tg8a_bits_t b;
    b.d = x;
    /* the exponent field plus 1, modulo 2^11: 0 for an infinity or NaN, 1 for a zero or
     * subnormal (only an underflow when the exact value is nonzero), 2 and up for the rest */
    uint32_t e = ((uint32_t)(b.u >> 52) + 1u) & 0x7FFu;
    return e > (nonzero != 0 ? 1u : 0u);
}

double tg8a_sqrt(double x)
{
    tg8a_bits_t b;
    b.d = x;
    if (x == 0.0) {
        return x;
    }
    if (!(x > 0.0)) {
        return tg8a_nan();
    }
    if (!tg8a_isfinite(x)) {
        return x;
    }
    /* Split x = f * 2^(2h) with f in [1, 4): the exponent halves exactly. Newton's iteration
     * from (1 + f) / 2 (never below sqrt(f)) gains its first digits from 25 % relative error,
     * then doubles them: six steps reach full double precision. */
    int shift = 0;
    if (((b.u >> 52) & 0x7FFu) == 0u) { /* subnormal: scale by 2^54 first */
        b.d = x * 18014398509481984.0;
        shift = -27;
    }
    int e = (int)((b.u >> 52) & 0x7FFu) - 1023;
    int odd = e & 1;
    int h = (e - odd) / 2;
    b.u = (b.u & 0x000FFFFFFFFFFFFFu) | ((uint64_t)(1023 + odd) << 52);
    double f = b.d;
    double y = 0.5 * (1.0 + f);
    for (int i = 0; i < 6; i++) {
        y = 0.5 * (y + f / y);
    }
    /* Newton from above converges to within one ulp; pick the neighbour whose square is closest. */
    tg8a_bits_t r;
    r.d = y;
    double best = y;
    double err = y * y - f;
    for (int d = -1; d <= 1; d += 2) {
        tg8a_bits_t c;
        c.u = r.u + (uint64_t)(int64_t)d;
        double ce = c.d * c.d - f;
        if ((ce < 0 ? -ce : ce) < (err < 0 ? -err : err)) {
            best = c.d;
            err = ce;
        }
    }
    tg8a_bits_t s;
    s.d = best;
    s.u += (uint64_t)(int64_t)(h + shift) << 52;
    return s.d;
}

double tg8a_inf(void)
{
    tg8a_bits_t b;
    b.u = 0x7FF0000000000000u;
    return b.d;
}

double tg8a_log(double x)
{
    if (x != x) {
        return x;
    }
    if (x == 0.0) {
        return -tg8a_inf();
    }
    if (x < 0.0) {
        return tg8a_nan();
    }
    if (!tg8a_isfinite(x)) {
        return x;
    }
    tg8a_bits_t b;
    b.d = x;
    int e = 0;
    if (((b.u >> 52) & 0x7FFu) == 0u) { /* subnormal: scale by 2^54 first */
        b.d = x * 18014398509481984.0;
        e = -54;
    }
    e += (int)((b.u >> 52) & 0x7FFu) - 1023;
    b.u = (b.u & 0x000FFFFFFFFFFFFFu) | ((uint64_t)1023u << 52); /* f in [1, 2) */
    double f = b.d;
    if (f > 1.4142135623730951) { /* move f to [sqrt(1/2), sqrt(2)) so |s| stays small */
        f *= 0.5;
        e += 1;
    }
    double s = (f - 1.0) / (f + 1.0);
    double s2 = s * s;
    /* 2 atanh(s) = 2 (s + s^3/3 + s^5/5 + ...); Horner from the highest kept term. */
    double p = 1.0 / 25.0;
    p = p * s2 + 1.0 / 23.0;
    p = p * s2 + 1.0 / 21.0;
    p = p * s2 + 1.0 / 19.0;
    p = p * s2 + 1.0 / 17.0;
    p = p * s2 + 1.0 / 15.0;
    p = p * s2 + 1.0 / 13.0;
    p = p * s2 + 1.0 / 11.0;
    p = p * s2 + 1.0 / 9.0;
    p = p * s2 + 1.0 / 7.0;
    p = p * s2 + 1.0 / 5.0;
    p = p * s2 + 1.0 / 3.0;
    double lnf = 2.0 * s + 2.0 * s * s2 * p;
    /* ln 2 split so that e * LN2_HI is exact for |e| < 2^11 (LN2_HI has 11 trailing zero bits). */
    const double LN2_HI = 6.93147180369123816490e-01;
    const double LN2_LO = 1.90821492927058770002e-10;
    double de = (double)e;
    return de * LN2_HI + (lnf + de * LN2_LO);
}

double tg8a_floor(double x)
{
    /* 2^52: from here on every double is an integer (and NaN, Inf fail the test too). */
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0) || x == 0.0) {
        return x;
    }
    double t = (double)(int64_t)x; /* truncation toward zero, exact in this range */
    if (t > x) {
        t -= 1.0; /* negative non-integers: one below the truncation */
    }
    return t;
}

double tg8a_ceil(double x)
{
    return -tg8a_floor(-x);
}
