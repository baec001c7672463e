/* Extended-precision floating point in integer code; see tg8a_ext.h. Every operation forms its
 * exact result (or the exact quotient/root digits and whether a remainder is left) in 128 bits and
 * hands it to norm(), which rounds to odd at 64 bits. */
#include "tg8a_ext.h"

typedef union {
    double d;
    uint64_t u;
} ext_dbits_t; /* union punning: C99's way to read a double's bits (see tg8a_math.c) */

typedef union {
    float f;
    uint32_t u;
} ext_fbits_t;

/* r = (hi 2^64 + lo) 2^e, rounded to odd at 64 bits. Normalised a word at a time (moves only on
 * a 32-bit core), then a place at a time: the compact form, which costs a read-out at most 31
 * short steps per operation. */
static void norm(tg8a_ext_t *r, uint64_t hi, uint64_t lo, int32_t e, uint32_t neg)
{
    if ((hi | lo) == 0u) {
        e = -64; /* +0: m = 0, e = 0 */
        neg = 0u;
    } else {
        while ((hi >> 32) == 0u) {
            hi = (hi << 32) | (lo >> 32);
            lo <<= 32;
            e -= 32;
        }
        while ((hi >> 63) == 0u) {
            hi = (hi << 1) | (lo >> 63);
            lo <<= 1;
            e--;
        }
    }
    r->m = hi | (lo != 0u ? 1u : 0u);
    r->e = e + 64;
    r->neg = neg;
}

void tg8a_ext_u64(tg8a_ext_t *r, uint64_t v)
{
    norm(r, 0u, v, 0, 0u);
}

void tg8a_ext_i64(tg8a_ext_t *r, int64_t v)
{
    uint64_t u = (uint64_t)v;
    uint32_t neg = (uint32_t)(u >> 63);
    norm(r, 0u, neg != 0u ? 0u - u : u, 0, neg); /* the magnitude, modulo 2^64 */
}

void tg8a_ext_words(tg8a_ext_t *r, const uint32_t *w, uint32_t n, uint32_t neg)
{
    /* the top four words from the highest nonzero one in 128 bits (leading zero words shift in
     * as zeros); what lies below them can only set the sticky bit 0, which the top word's
     * nonzero bits keep below the 64 bits norm() keeps */
    uint64_t hi = 0u, lo = 0u;
    uint32_t sticky = 0u;
    int32_t e = 0;
    for (uint32_t i = n; i-- > 0u;) {
        if ((hi >> 32) != 0u) {
            sticky |= w[i];
            e += 32;
        } else {
            hi = (hi << 32) | (lo >> 32);
            lo = (lo << 32) | w[i];
        }
    }
    norm(r, hi, lo | (sticky != 0u ? 1u : 0u), e, neg);
}

void tg8a_ext_double(tg8a_ext_t *r, double x)
{
    ext_dbits_t b;
    b.d = x;
    uint32_t ef = (uint32_t)(b.u >> 52) & 0x7FFu;
    uint64_t f = b.u & 0xFFFFFFFFFFFFFu;
    if (ef != 0u) { /* normal: the leading bit, and the exponent of field ef - 1 */
        f |= (uint64_t)1u << 52;
        ef--;
    }
    norm(r, 0u, f, (int32_t)ef - 1074, (uint32_t)(b.u >> 63));
}

void tg8a_ext_mul(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    uint64_t a0 = a->m & 0xFFFFFFFFu, a1 = a->m >> 32, b0 = b->m & 0xFFFFFFFFu, b1 = b->m >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0;
    uint64_t mid = (p00 >> 32) + (p01 & 0xFFFFFFFFu) + (p10 & 0xFFFFFFFFu);
    uint64_t hi = a1 * b1 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    norm(r, hi, (mid << 32) | (p00 & 0xFFFFFFFFu), a->e + b->e, a->neg ^ b->neg);
}

void tg8a_ext_div(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    uint64_t d = b->m, rem = a->m, q = 0u;
    uint32_t qh = 0u;
    if (d == 0u) {
        rem = 0u; /* a zero quotient (d = 0 is not a divisor: q stays 0) */
    }
    /* 66 quotient digits of a.m 2^65 / d: with both mantissas normalized the quotient has 65 or
     * 66 bits (the top two in qh), so the remainder's sticky bit 0 lies below the 64 that are
     * kept. rem < d after each step; its doubling may carry out of 64 bits (top), and then it
     * exceeds d. */
    uint32_t top = 0u;
    for (uint32_t i = 0; i < 66u; i++) {
        qh = (qh << 1) | (uint32_t)(q >> 63);
        q <<= 1;
        if (top != 0u || (rem >= d && d != 0u)) {
            rem -= d;
            q |= 1u;
        }
        top = (uint32_t)(rem >> 63);
        rem <<= 1;
    }
    norm(r, qh, q | (rem != 0u ? 1u : 0u), a->e - b->e - 65, a->neg ^ b->neg);
}

/* r = a + (-1)^flip b */
static void add_signed(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b, uint32_t flip)
{
    const tg8a_ext_t *x = a, *y = b; /* x: the larger magnitude (a zero is never larger) */
    uint32_t xneg = a->neg, yneg = b->neg ^ flip;
    if (a->m == 0u || (b->m != 0u && (b->e > a->e || (b->e == a->e && b->m > a->m)))) {
        x = b;
        y = a;
        xneg = yneg;
        yneg = a->neg;
    }
    /* Both mantissas in 128 bits one place below the top (room for the carry of a sum), y's
     * shifted right by d more, the bits shifted out kept as a sticky bit 0 (a value strictly
     * between two even integers stays between them, so the result rounds to odd at 64 bits as
     * the exact one would: a sum keeps bits from 63 up, a difference with d >= 2 from 62 up, and
     * one with d <= 1 loses nothing). Beyond 129 places only the sticky bit is left either way;
     * a zero y (any exponent) stays zero. One place per step: a read-out's few additions. */
    uint32_t d = (uint32_t)(x->e - y->e);
    uint64_t xh = x->m >> 1, xl = x->m << 63, yh = y->m >> 1, yl = y->m << 63;
    for (d = d > 129u ? 129u : d; d > 0u; d--) {
        yl = (yl >> 1) | (yh << 63) | (yl & 1u);
        yh >>= 1;
    }
    if (xneg != yneg) { /* a difference: the sum with y's two's complement (x >= y) */
        yh = ~yh + (yl == 0u ? 1u : 0u);
        yl = 0u - yl;
    }
    uint64_t lo = xl + yl, hi = xh + yh + (lo < xl ? 1u : 0u);
    norm(r, hi, lo, x->e - 63, xneg);
}

void tg8a_ext_add(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    add_signed(r, a, b, 0u);
}

void tg8a_ext_sub(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    add_signed(r, a, b, 1u);
}

void tg8a_ext_sqrt(tg8a_ext_t *r, const tg8a_ext_t *a)
{
    /* radicand R = m 2^64 or m 2^63 (the exponent left even), in [2^126, 2^128): its integer
     * root has 64 bits, found two radicand bits at a time. R's bits are m's (m / 2's for the odd
     * exponent, whose last bit pair is then m's bit 0 and a zero) and zeros after them, so one
     * 64-bit word feeds the pairs; the remainder is below 2^67 (rem <= 2 root before a step), in
     * a 64-bit word and a few top bits. */
    int32_t e = a->e;
    uint64_t in = a->m;
    uint32_t last = 0u; /* the 33rd bit pair */
    if ((e & 1) != 0) {
        last = (uint32_t)(in & 1u) << 1;
        in >>= 1;
        e -= 63;
    } else {
        e -= 64;
    }
    uint64_t rl = 0u, root = 0u;
    uint32_t rh = 0u;
    for (uint32_t i = 0; i < 64u; i++) {
        rh = (rh << 2) | (uint32_t)(rl >> 62);
        rl = (rl << 2) | (in >> 62);
        in = i == 31u ? (uint64_t)last << 62 : in << 2;
        uint32_t th = (uint32_t)(root >> 62);
        uint64_t tl = (root << 2) | 1u; /* trial 4 root + 1 */
        root <<= 1;
        /* the remainder minus the trial; both high parts are below 2^3, so a borrow out of
         * the 67 bits shows as bit 31 */
        uint32_t dh = rh - th - (rl < tl ? 1u : 0u);
        if ((dh >> 31) == 0u) {
            rh = dh;
            rl -= tl;
            root |= 1u;
        }
    }
    norm(r, 0u, root | ((rl | rh) != 0u ? 1u : 0u), e / 2, 0u);
}

/* The bits of |a| rounded to nearest even in a binary format of p-bit significands with this
 * exponent bias (all-ones exponent field 2 bias + 1), without the sign. */
static uint64_t pack(const tg8a_ext_t *a, uint32_t p, int32_t bias)
{
    int32_t emax = 2 * bias + 1;
    int32_t be = a->e + 63 + bias; /* biased exponent of m 2^e, m in [2^63, 2^64) */
    uint64_t q = 0u;
    if (a->m == 0u) {
        return 0u;
    }
    if (be >= emax) {
        be = emax; /* an infinity: all-ones exponent, no significand bits */
    } else {
        uint32_t s = 63u - p; /* bits dropped but the rounding bit: more for a subnormal */
        if (be <= 0) {
            uint32_t extra = (uint32_t)(1 - be);
            if (extra > p) {
                return 0u; /* below half the smallest subnormal: 0 */
            }
            s += extra;
            be = 1; /* a subnormal's exponent field is 0 (be - 1 below) */
        }
        /* t: the kept bits and the rounding bit; a dropped bit below sets bit 0 of the sum, so
         * that t + 1 carries into the kept bits when the rounding bit is set and the rest is
         * nonzero or the kept bits are odd (ties to even) */
        uint64_t t = a->m >> s;
        uint32_t sticky = (a->m << (64u - s)) != 0u ? 1u : 0u;
        q = (t + ((sticky | (uint32_t)(t >> 1)) & 1u)) >> 1;
        be--;
    }
    /* the significand's leading bit adds 1 to the exponent field (a carry to 2^p adds one more,
     * up to infinity, as it should) */
    return q + ((uint64_t)(uint32_t)be << (p - 1u));
}

double tg8a_ext_to_double(const tg8a_ext_t *a)
{
    ext_dbits_t b;
    b.u = pack(a, 53u, 1023) | (uint64_t)a->neg << 63;
    return b.d;
}

float tg8a_ext_to_float(const tg8a_ext_t *a)
{
    ext_fbits_t b;
    b.u = (uint32_t)pack(a, 24u, 127) | a->neg << 31;
    return b.f;
}

void tg8a_ext_round(tg8a_ext_t *r, const tg8a_ext_t *a)
{
    tg8a_ext_double(r, tg8a_ext_to_double(a));
}
