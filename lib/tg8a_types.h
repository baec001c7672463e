/**
 * \file tg8a_types.h
 * \brief Status codes and the exact wide accumulator shared by every tg8a module.
 */
#ifndef TG8A_TYPES_H
#define TG8A_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Library version, as MAJOR * 10000 + MINOR * 100 + PATCH. */
#define TG8A_VERSION 10000

/**
 * Result of every library call. Errors are negative; TG8A_OK is 0; positive values are
 * informational and never mean that data was lost.
 */
typedef enum {
    TG8A_OK = 0,          /**< done */
    TG8A_REJECTED = 1,    /**< the sample was invalid: counted, and it started a new segment */
    TG8A_E_NULL = -1,     /**< a required pointer was NULL */
    TG8A_E_ARG = -2,      /**< an argument or configuration value is out of range */
    TG8A_E_NODATA = -3,   /**< not enough samples yet for this read-out */
    TG8A_E_OVERFLOW = -4, /**< an accumulator would have overflowed; that value is frozen */
    TG8A_E_SIZE = -5,     /**< the caller's buffer is too small */
    TG8A_E_CRC = -6,      /**< a checksum did not match */
    TG8A_E_FORMAT = -7,   /**< malformed serialised data (bad magic, version or length) */
    TG8A_E_STATE = -8,    /**< the call is not allowed in the object's current state */
    TG8A_E_VERSION = -9,  /**< serialised data of a version this library does not read */
    TG8A_E_RANGE = -10    /**< a read-out's value in physical units is not a normal double: it
                               overflowed (would be infinite) or underflowed (the exact value is
                               nonzero but the double would be 0 or subnormal, i.e. have lost
                               its digits). The exact integer sums are intact; a smaller or
                               larger scale gives a value. */
} tg8a_status_t;

/** \brief Library-internal, not part of the API: returns the status from the enclosing function
 *         when the expression's is not TG8A_OK (the modules' entry checks). */
#define TG8A__RETURN_IF_ERR(expr)                                                                 \
    do {                                                                                          \
        tg8a_status_t tg8a_err_ = (expr);                                                         \
        if (tg8a_err_ != TG8A_OK) {                                                               \
            return tg8a_err_;                                                                     \
        }                                                                                         \
    } while (0)

/**
 * Unsigned 96-bit integer, least significant word first. Sums of squares are kept in it so that
 * they are exact: a 64-bit sum of squared 33-bit differences can overflow after 4 samples, a
 * 96-bit one needs about 2^30 full-scale ones. Three 32-bit words keep it 4-byte aligned and cheap
 * on 32-bit cores (three add-with-carry instructions per update).
 */
typedef struct {
    uint32_t w[3];
} tg8a_u96_t;

/** \brief Largest unsigned 96-bit value as a double (2^96), for range checks at read-out. */
#define TG8A_U96_LIMIT 79228162514264337593543950336.0

/** \brief Converts a 96-bit unsigned integer to the nearest double (at most 2 ulp off); NaN for
 *         a NULL pointer. */
double tg8a_u96_to_double(const tg8a_u96_t *v);

/** \brief Converts a 96-bit two's-complement integer to a double (at most 2 ulp off); NaN for a
 *         NULL pointer. */
double tg8a_s96_to_double(const tg8a_u96_t *v);

/** \brief Magnitude of a signed 64-bit value as unsigned (defined for INT64_MIN too). */
static inline uint64_t tg8a_abs64(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/**
 * \brief Adds the square of a 64-bit magnitude to a 96-bit accumulator, exactly.
 * \return true if the sum fits in 96 bits (the accumulator is updated), false on overflow
 *         (the accumulator is left unchanged).
 *
 * Inline because it is the innermost operation of every level update; the common case (a
 * magnitude below 2^32) is one 32x32->64 multiply and three adds with carry. Built for size
 * (-Os), where GCC keeps it out of line anyway, the modules share one copy in lib/tg8a_wide.c
 * (which defines TG8A_WIDE_C) instead of each having its own.
 */
#if defined(__OPTIMIZE_SIZE__) || defined(TG8A_WIDE_C)
bool tg8a_u96_add_square(tg8a_u96_t *acc, uint64_t magnitude);
#endif
#if !defined(__OPTIMIZE_SIZE__) || defined(TG8A_WIDE_C)
#ifdef TG8A_WIDE_C
#define TG8A_WIDE_LINK
#else
#define TG8A_WIDE_LINK static inline
#endif
TG8A_WIDE_LINK bool tg8a_u96_add_square(tg8a_u96_t *acc, uint64_t magnitude)
{
    uint32_t lo = (uint32_t)magnitude;
    uint32_t hi = (uint32_t)(magnitude >> 32);
#if defined(__OPTIMIZE_SIZE__)
    /* built for size (the one shared copy): no separate path for a magnitude below 2^32, the
     * low 64 bits added at once, and the carry out of the top word the overflow test (hi < 2^16
     * keeps every partial sum below 2^64) */
    if ((hi >> 16) != 0u) {
        return false;
    }
    uint64_t p0 = (uint64_t)lo * lo;
    uint64_t p1 = (uint64_t)hi * lo;
    uint64_t t = (p0 >> 32) + (p1 << 1);
    uint64_t low = (t << 32) | (uint32_t)p0;
    uint64_t a = ((uint64_t)acc->w[1] << 32) | acc->w[0];
    a += low;
    t = (t >> 32) + (uint64_t)hi * hi + acc->w[2] + (a < low ? 1u : 0u);
    if ((t >> 32) != 0u) {
        return false;
    }
    acc->w[0] = (uint32_t)a;
    acc->w[1] = (uint32_t)(a >> 32);
    acc->w[2] = (uint32_t)t;
    return true;
#else
    uint32_t s0, s1, s2;
    if (hi == 0u) {
        uint64_t sq = (uint64_t)lo * lo;
        s0 = (uint32_t)sq;
        s1 = (uint32_t)(sq >> 32);
        s2 = 0u;
    } else {
        /* magnitude^2 = hi^2 2^64 + 2 hi lo 2^32 + lo^2; hi >= 2^16 already exceeds 2^96 */
        if (hi >= 0x10000u) {
            return false;
        }
        uint64_t p0 = (uint64_t)lo * lo;
        uint64_t p1 = (uint64_t)hi * lo;
        uint64_t t = (p0 >> 32) + ((p1 << 1) & 0xFFFFFFFFu);
        s0 = (uint32_t)p0;
        s1 = (uint32_t)t;
        t = (t >> 32) + (p1 >> 31) + (uint64_t)hi * hi;
        if ((t >> 32) != 0u) {
            return false;
        }
        s2 = (uint32_t)t;
    }
    uint64_t c = (uint64_t)acc->w[0] + s0;
    uint32_t r0 = (uint32_t)c;
    c = (c >> 32) + acc->w[1] + s1;
    uint32_t r1 = (uint32_t)c;
    c = (c >> 32) + acc->w[2] + s2;
    if ((c >> 32) != 0u) {
        return false;
    }
    acc->w[0] = r0;
    acc->w[1] = r1;
    acc->w[2] = (uint32_t)c;
    return true;
#endif
}
#undef TG8A_WIDE_LINK
#endif

/**
 * \brief Adds a signed 64-bit value to a 96-bit two's-complement accumulator, exactly.
 * \return false (accumulator unchanged) if the result leaves the signed 96-bit range.
 */
static inline bool tg8a_s96_add(tg8a_u96_t *acc, int64_t value)
{
    uint64_t u = (uint64_t)value;
    uint32_t v2 = value < 0 ? 0xFFFFFFFFu : 0u;
    uint64_t c = (uint64_t)acc->w[0] + (uint32_t)u;
    uint32_t r0 = (uint32_t)c;
    c = (c >> 32) + acc->w[1] + (uint32_t)(u >> 32);
    uint32_t r1 = (uint32_t)c;
    uint32_t r2 = (uint32_t)((c >> 32) + acc->w[2] + v2);
    /* signed overflow: both operands have the same sign and the result has the other one */
    uint32_t a_sign = acc->w[2] >> 31;
    if (a_sign == (v2 >> 31) && (r2 >> 31) != a_sign) {
        return false;
    }
    acc->w[0] = r0;
    acc->w[1] = r1;
    acc->w[2] = r2;
    return true;
}

#ifdef __cplusplus
}
#endif

#endif /* TG8A_TYPES_H */
