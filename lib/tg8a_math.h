/**
 * \file tg8a_math.h
 * \brief The few floating-point helpers the read-outs need, written here so that the library
 *        references no libm function and gives bit-identical results on every core.
 */
#ifndef TG8A_MATH_H
#define TG8A_MATH_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/**
 * \brief Square root of a double using only IEEE-754 +, -, *, / (so that host and Cortex-M builds,
 *        hard or soft float, give the same bits).
 * \return sqrt(x) within 1 ulp; 0 for x = +-0 (sign kept), +Inf for +Inf, NaN for x < 0 or NaN.
 */
double tg8a_sqrt(double x);

/** \brief true if x is neither NaN nor infinite (freestanding replacement for isfinite). */
int tg8a_isfinite(double x);

/** \brief true if x is +0 or -0 (a test of its bits: no double compare on cores without a
 *         double FPU). */
int tg8a_is_zero(double x);

/**
 * \brief Takes a configured scale-like value: 0 keeps *dst (the default), a finite v > 0 is
 *        stored in *dst, anything else (negative, NaN, infinite) is refused.
 * \return 1 if accepted, 0 if refused (*dst unchanged).
 */
int tg8a_cfg_positive(double *dst, double v);

/** \brief true if the float x is +0 or -0, from its bits (no soft-float compare; inline: it
 *         is on the float front-end's sample path). */
static inline int tg8a_f32_is_zero(float x)
{
    union {
        float f;
        uint32_t u;
    } b; /* union punning (see tg8a_math.c) */
    b.f = x;
    return (b.u << 1) == 0u;
}

/** \brief true if x is finite and > 0 (NaN is not), from its bits like tg8a_is_zero. */
int tg8a_finite_positive(double x);

/**
 * \brief true if x can be returned as a read-out value: finite, and (when the exact value it
 *        rounds is known to be nonzero) not 0 or subnormal.
 *
 * Read-outs use it to report TG8A_E_RANGE instead of an infinity or a value whose digits were
 * lost below 2^-1022. Integer tests of the exponent field only, so it costs no double arithmetic
 * on cores without a double FPU.
 * \param nonzero 1 if the exact value is known to be nonzero (a 0 or subnormal x is then an
 *        underflow), 0 if a zero x may be exact.
 */
int tg8a_in_range(double x, int nonzero);

/** \brief A quiet NaN, built from its bit pattern (no libm, no division by zero; inline: a
 *         call costs more flash than the constant). */
static inline double tg8a_nan(void)
{
    union {
        double d;
        uint64_t u;
    } b; /* union punning (see tg8a_math.c) */
    b.u = 0x7FF8000000000000u;
    return b.d;
}

/** \brief Positive infinity, built from its bit pattern (no division by zero). */
double tg8a_inf(void);

/**
 * \brief Natural logarithm using only IEEE-754 +, -, *, / (for the log-log slopes of the noise
 *        read-off; no libm on the MCU).
 * \return ln(x) within 2 ulp; -Inf for +-0, +Inf for +Inf, NaN for x < 0 or NaN. Subnormal
 *         inputs are handled.
 *
 * x = 2^e * f with f in [sqrt(1/2), sqrt(2)); ln f = 2 atanh(s), s = (f - 1) / (f + 1), |s| < 0.172,
 * summed as an odd series to s^25 (the next term is below 2^-60 of the result).
 */
double tg8a_log(double x);

/**
 * \brief Largest integral value not greater than x (freestanding floor()).
 * \return floor(x); x itself for NaN, +-Inf and |x| >= 2^52 (already integral).
 */
double tg8a_floor(double x);

/** \brief Smallest integral value not less than x (freestanding ceil()); same special cases. */
double tg8a_ceil(double x);

#ifdef __cplusplus
}
#endif

#endif /* TG8A_MATH_H */
