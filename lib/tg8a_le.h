/**
 * \file tg8a_le.h
 * \brief Little-endian get/put of fixed-width integers and IEEE-754 floats on byte buffers: the
 *        one copy the frame codec (tg8a_lmp), the self-test record (tg8a_selftest) and the host
 *        share.
 *
 * Every wire and file format of the project is little-endian with floats as their IEEE-754 bit
 * patterns. The functions assemble values byte by byte with shifts, so they work on any alignment
 * and any host byte order (a Cortex-M0+ faults on an unaligned word load), and GCC folds them
 * into single loads and stores where the core allows it.
 *
 * Floats travel through a union: type punning through a union is defined behaviour in C99 (TC3,
 * 6.5.2.3 footnote 82) and, unlike memcpy, needs no libc call in the library's freestanding build
 * (-fno-builtin turns every memcpy into a real call, which target/check_lib.sh rejects). Both
 * directions copy bits: a NaN keeps its payload, -0.0 stays -0.0, no float arithmetic is done (no
 * soft-float helper on the cores without an FPU).
 *
 * Header only (static inline), C99, nothing but <stdint.h>.
 */
#ifndef TG8A_LE_H
#define TG8A_LE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** \brief Reads an unsigned 16-bit value stored little-endian at p (any alignment). */
static inline uint16_t tg8a_le_get_u16(const uint8_t *p)
{
    return (uint16_t)((unsigned)p[0] | ((unsigned)p[1] << 8));
}

/** \brief Reads an unsigned 32-bit value stored little-endian at p (any alignment). */
static inline uint32_t tg8a_le_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/** \brief Reads an unsigned 64-bit value stored little-endian at p (any alignment). */
static inline uint64_t tg8a_le_get_u64(const uint8_t *p)
{
    return (uint64_t)tg8a_le_get_u32(p) | ((uint64_t)tg8a_le_get_u32(p + 4) << 32);
}

/**
 * \brief Reads a two's-complement signed 32-bit value stored little-endian at p.
 *
 * Converting a uint32_t above INT32_MAX to int32_t is implementation-defined in C99, so the
 * negative half is mapped explicitly (~u <= INT32_MAX); compilers reduce it to a plain load.
 */
static inline int32_t tg8a_le_get_i32(const uint8_t *p)
{
    uint32_t u = tg8a_le_get_u32(p);
    return (u & 0x80000000u) != 0u ? -(int32_t)(~u) - 1 : (int32_t)u;
}

/** Bit-exact float <-> uint32_t (union punning, see the file comment). */
typedef union {
    float f;
    uint32_t u;
} tg8a_le_f32_bits_t;

/** Bit-exact double <-> uint64_t. */
typedef union {
    double d;
    uint64_t u;
} tg8a_le_f64_bits_t;

/** \brief Reads an IEEE-754 binary32 stored little-endian at p, bit for bit (NaN payloads kept). */
static inline float tg8a_le_get_f32(const uint8_t *p)
{
    tg8a_le_f32_bits_t b;
    b.u = tg8a_le_get_u32(p);
    return b.f;
}

/** \brief Reads an IEEE-754 binary64 stored little-endian at p, bit for bit (NaN payloads kept). */
static inline double tg8a_le_get_f64(const uint8_t *p)
{
    tg8a_le_f64_bits_t b;
    b.u = tg8a_le_get_u64(p);
    return b.d;
}

/** \brief Writes v little-endian to p[0..1]. */
static inline void tg8a_le_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

/** \brief Writes v little-endian to p[0..3]. */
static inline void tg8a_le_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

/** \brief Writes v little-endian to p[0..7]. */
static inline void tg8a_le_put_u64(uint8_t *p, uint64_t v)
{
    tg8a_le_put_u32(p, (uint32_t)(v & 0xFFFFFFFFu));
    tg8a_le_put_u32(p + 4, (uint32_t)(v >> 32));
}

/** \brief Writes v as 32-bit two's complement, little-endian, to p[0..3]. */
static inline void tg8a_le_put_i32(uint8_t *p, int32_t v)
{
    /* int32_t -> uint32_t is defined (reduction modulo 2^32): exactly the two's-complement bits */
    tg8a_le_put_u32(p, (uint32_t)v);
}

/** \brief Writes the bit pattern of the binary32 v little-endian to p[0..3]. */
static inline void tg8a_le_put_f32(uint8_t *p, float v)
{
    tg8a_le_f32_bits_t b;
    b.f = v;
    tg8a_le_put_u32(p, b.u);
}

/** \brief Writes the bit pattern of the binary64 v little-endian to p[0..7]. */
static inline void tg8a_le_put_f64(uint8_t *p, double v)
{
    tg8a_le_f64_bits_t b;
    b.d = v;
    tg8a_le_put_u64(p, b.u);
}

#ifdef __cplusplus
}
#endif

#endif /* TG8A_LE_H */
