/**
 * \file tg8a_ext.h
 * \brief Extended-precision binary floating point in integer code only, for the read-outs.
 *
 * A value is (-1)^neg * m * 2^e with a 64-bit mantissa m (bit 63 set, or m = 0 for zero) and a
 * 32-bit exponent, so no intermediate result overflows or underflows. Every operation rounds its
 * exact result to odd at 64 bits (truncation, with the lowest bit set when anything nonzero was
 * dropped). Rounding to odd with 11 more bits than a double keeps a single final rounding to
 * nearest exact: tg8a_ext_to_double(op(a, b)) is bit for bit the IEEE-754 double operation on
 * doubles a and b (round to nearest even, subnormals and overflow to infinity included; only a
 * zero result is always +0, where IEEE gives -0 to some, e.g. -1 * 0), and a
 * chain of operations rounded once at the end is within about 2^-62 relative of the exact value
 * before that rounding.
 *
 * Why: a Cortex-M0+/M3 has no FPU and the M4F only a single-precision one, so each double
 * operation of a read-out links libgcc's software double (about 2.4 KB of code on the M4F, 8 KB on
 * the M0+). These few integer functions replace all of it in the variance and running-statistics
 * read-outs, and give the same bits on the host and on every core.
 *
 * The result pointer r may be the same as an operand (values are small structs passed by
 * address: fewer instructions at each call than by value on a 32-bit core).
 */
#ifndef TG8A_EXT_H
#define TG8A_EXT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** An extended-precision value: (-1)^neg * m * 2^e; m = 0 is zero (of either sign flag). */
typedef struct {
    uint64_t m;   /**< mantissa, bit 63 set unless zero */
    int32_t e;    /**< binary exponent of the mantissa's lowest bit */
    uint32_t neg; /**< 1 if negative */
} tg8a_ext_t;

/** \brief The integer v (exact). */
void tg8a_ext_u64(tg8a_ext_t *r, uint64_t v);

/** \brief The signed integer v (exact). */
void tg8a_ext_i64(tg8a_ext_t *r, int64_t v);

/**
 * \brief The integer of n little-endian 32-bit words w (magnitude), negated if neg, rounded to
 *        odd at 64 bits (exact up to 64 significant bits).
 */
void tg8a_ext_words(tg8a_ext_t *r, const uint32_t *w, uint32_t n, uint32_t neg);

/** \brief A finite double, exactly (NaN and infinities are the caller's to exclude). */
void tg8a_ext_double(tg8a_ext_t *r, double x);

/** \brief a * b, rounded to odd at 64 bits. */
void tg8a_ext_mul(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b);

/** \brief a / b for b != 0, rounded to odd at 64 bits (b = 0 gives 0: callers never divide by
 *         zero). */
void tg8a_ext_div(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b);

/** \brief a + b, rounded to odd at 64 bits (an exact zero is +0). */
void tg8a_ext_add(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b);

/** \brief a - b, rounded to odd at 64 bits. */
void tg8a_ext_sub(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b);

/** \brief sqrt(a) for a >= 0, rounded to odd at 64 bits (a negative a is taken as |a|). */
void tg8a_ext_sqrt(tg8a_ext_t *r, const tg8a_ext_t *a);

/**
 * \brief a rounded to the nearest double (ties to even), with subnormals; beyond the double range
 *        an infinity of a's sign.
 */
double tg8a_ext_to_double(const tg8a_ext_t *a);

/** \brief a rounded to the nearest float (ties to even), the same way. */
float tg8a_ext_to_float(const tg8a_ext_t *a);

/**
 * \brief The double nearest to a, as an extended value again: what a double variable holding the
 *        result of that operation would hold (for the read-outs whose values are defined by a
 *        sequence of double operations).
 */
void tg8a_ext_round(tg8a_ext_t *r, const tg8a_ext_t *a);

#ifdef __cplusplus
}
#endif

#endif /* TG8A_EXT_H */
