/* Shared by the libFuzzer targets tests/fuzz/fuzz_*.c: the invariant check and a reader that
 * turns the fuzzer's bytes into typed values (past the end it yields zeros, so every input,
 * however short, is a complete test case and the fuzzer never has to learn a length field). */
#ifndef TG8A_FUZZ_H
#define TG8A_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "tg8a_le.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A broken invariant is a crash for libFuzzer: abort() makes it save the input as an artifact
 * and print the stack; the message says which invariant. */
#define FUZZ_CHECK(cond, ...)                                                                  \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            fprintf(stderr, "%s:%d: invariant failed: %s: ", __FILE__, __LINE__, #cond);      \
            fprintf(stderr, __VA_ARGS__);                                                      \
            fputc('\n', stderr);                                                               \
            abort();                                                                           \
        }                                                                                      \
    } while (0)

typedef struct {
    const uint8_t *p;
    size_t n;
} fuzz_rd_t;

static inline int fuzz_more(const fuzz_rd_t *r)
{
    return r->n > 0u;
}

/* Copies k bytes (zero-padded past the end) so that the tg8a_le.h getters can read them. */
static inline void fuzz_take(fuzz_rd_t *r, uint8_t *out, size_t k)
{
    for (size_t i = 0; i < k; i++) {
        out[i] = 0u;
        if (r->n > 0u) {
            out[i] = *r->p++;
            r->n--;
        }
    }
}

static inline uint8_t fuzz_u8(fuzz_rd_t *r)
{
    uint8_t b[1];
    fuzz_take(r, b, 1u);
    return b[0];
}

static inline uint16_t fuzz_u16(fuzz_rd_t *r)
{
    uint8_t b[2];
    fuzz_take(r, b, 2u);
    return tg8a_le_get_u16(b);
}

static inline int32_t fuzz_i32(fuzz_rd_t *r)
{
    uint8_t b[4];
    fuzz_take(r, b, 4u);
    return tg8a_le_get_i32(b);
}

static inline float fuzz_f32(fuzz_rd_t *r)
{
    uint8_t b[4];
    fuzz_take(r, b, 4u);
    return tg8a_le_get_f32(b);
}

static inline double fuzz_f64(fuzz_rd_t *r)
{
    uint8_t b[8];
    fuzz_take(r, b, 8u);
    return tg8a_le_get_f64(b);
}

#endif /* TG8A_FUZZ_H */
