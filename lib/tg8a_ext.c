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

/* r = (hi 2^64 + lo) 2^(r->e) with the sign r->neg, where lo is r->m: the caller stores the low
 * word, the exponent and the sign in r (after its last read of an operand that r may be), so that
 * r and hi are the only arguments, in registers at each of the many calls. Rounded to odd at 64
 * bits; normalised a word at a time (moves only on a 32-bit core), then a place at a time: the
 * compact form, which costs a read-out at most 31 short steps per operation. */
static void norm(tg8a_ext_t *r, uint64_t hi)
{
    uint64_t lo = r->m;
    int32_t e = r->e;
    if ((hi | lo) == 0u) {
        e = -64; /* +0: m = 0, e = 0 */
        r->neg = 0u;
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
}

/* r = (-1)^neg v 2^e: the entry of the conversions */
static void norm64(tg8a_ext_t *r, uint64_t v, int32_t e, uint32_t neg)
{
    r->m = v;
    r->e = e;
    r->neg = neg;
    norm(r, 0u);
}

void tg8a_ext_u64(tg8a_ext_t *r, uint64_t v)
{
    norm64(r, v, 0, 0u);
}

void tg8a_ext_i64(tg8a_ext_t *r, int64_t v)
{
    uint64_t u = (uint64_t)v;
    uint32_t neg = (uint32_t)(u >> 63);
    norm64(r, neg != 0u ? 0u - u : u, 0, neg); /* the magnitude, modulo 2^64 */
}

void tg8a_ext_words(tg8a_ext_t *r, const uint32_t *w, uint32_t n, uint32_t neg)
{
    /* the top four words from the highest nonzero one in 128 bits (leading zero words shift in
     * as zeros); what lies below them is or-ed into the lowest word, which the top word's
     * nonzero bits keep below the 64 bits norm() keeps: it can only set the sticky bit */
    uint64_t hi = 0u, lo = 0u;
    int32_t e = 0;
    for (uint32_t i = n; i-- > 0u;) {
        if ((hi >> 32) != 0u) {
            lo |= w[i];
            e += 32;
        } else {
            hi = (hi << 32) | (lo >> 32);
            lo = (lo << 32) | w[i];
        }
    }
    r->m = lo;
    r->e = e;
    r->neg = neg;
    norm(r, hi);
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
    norm64(r, f, (int32_t)ef - 1074, (uint32_t)(b.u >> 63));
}

void tg8a_ext_mul(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    /* schoolbook in 32-bit halves; no partial sum overflows 64 bits ((2^32 - 1)^2 plus two
     * values below 2^32 is below 2^64) */
    uint32_t a0 = (uint32_t)a->m, a1 = (uint32_t)(a->m >> 32);
    uint32_t b0 = (uint32_t)b->m, b1 = (uint32_t)(b->m >> 32);
    uint64_t p0 = (uint64_t)a0 * b0;
    uint64_t t = (uint64_t)a0 * b1 + (p0 >> 32);
    uint64_t u = (uint64_t)a1 * b0 + (uint32_t)t;
    uint64_t hi = (uint64_t)a1 * b1 + (t >> 32) + (u >> 32);
    int32_t e = a->e + b->e;
    uint32_t neg = a->neg ^ b->neg;
    r->m = (u << 32) | (uint32_t)p0;
    r->e = e;
    r->neg = neg;
    norm(r, hi);
}

/* The restoring digit loop of division and square root (one loop, one copy of it): r->m from 65
 * digits, with the sticky bit of the remainder, of
 * - sq = 0: the quotient rem 2^64 / x for a divisor x with rem < 2 x (64 or 65 bits);
 * - sq = 1: the integer square root of 4 R for the radicand R whose first bit pair is rem and
 *   whose next 64 bits are x (65 bits; the 65th digit changes no rounding to odd at 64 bits:
 *   with a zero remainder R is a square and the digit 0, with another the sticky bit is set).
 * x is passed in r->m, r->e and r->neg are the caller's (see norm()): arguments in registers. A
 * step subtracts the trial (the divisor, or 4 root + 1) where it fits and then moves the next one
 * (divide) or two (root) bits into the remainder. The remainder stays below 2^68 (a root's is at
 * most 2 root before its shift), in a 64-bit word and the bits rh; the trial's top bits th (below
 * 2^3) too, so a borrow out of the difference shows as bit 31; the 65th digit's carry out of q
 * is qh. */
static void digits(tg8a_ext_t *r, uint32_t sq, uint64_t rem)
{
    uint64_t x = r->m, q = 0u;
    uint32_t qh = 0u, rh = 0u;
    for (uint32_t i = 0; i < 65u; i++) {
        uint64_t tl = x;
        uint32_t th = 0u;
        if (sq != 0u) {
            th = (uint32_t)(q >> 62);
            tl = (q << 2) | 1u;
        }
        qh = (qh << 1) | (uint32_t)(q >> 63);
        q <<= 1;
        uint32_t dh = rh - th - (rem < tl ? 1u : 0u);
        if ((dh >> 31) == 0u) {
            rh = dh;
            rem -= tl;
            q |= 1u;
        }
        uint32_t k = sq;
        do {
            rh = (rh << 1) | (uint32_t)(rem >> 63);
            rem <<= 1;
            if (sq != 0u) {
                rem |= x >> 63;
                x <<= 1;
            }
        } while (k-- != 0u);
    }
    r->m = q | ((rem | rh) != 0u ? 1u : 0u);
    norm(r, qh);
}

void tg8a_ext_div(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b)
{
    /* with both mantissas normalized a.m < 2 d; d = 0 (not a divisor) is the root of a zero
     * radicand instead: 0 */
    uint64_t d = b->m, rem = d != 0u ? a->m : 0u;
    int32_t e = a->e - b->e - 64;
    uint32_t neg = a->neg ^ b->neg;
    r->m = d;
    r->e = e;
    r->neg = neg;
    digits(r, d == 0u ? 1u : 0u, rem);
}

/* r = a + (-1)^flip b */
static void add_signed(tg8a_ext_t *r, const tg8a_ext_t *a, const tg8a_ext_t *b, uint32_t flip)
{
    const tg8a_ext_t *x = a, *y = b; /* x: the larger magnitude (a zero is never larger) */
    uint32_t xneg = a->neg, sub = a->neg ^ b->neg ^ flip;
    if (a->m == 0u || (b->m != 0u && (b->e > a->e || (b->e == a->e && b->m > a->m)))) {
        x = b;
        y = a;
        xneg = b->neg ^ flip;
    }
    /* Both mantissas in 128 bits one place below the top (room for the carry of a sum; the loop
     * makes y's place too), y's shifted right by d more, the bits shifted out kept as a sticky
     * bit 0 (a value strictly between two even integers stays between them, so the result
     * rounds to odd at 64 bits as the exact one would: a sum keeps bits from 63 up, a difference
     * with d >= 2 from 62 up, and one with d <= 1 loses nothing). Beyond 129 places only the
     * sticky bit is left either way; a zero y (any exponent) stays zero. One place per step: a
     * read-out's few additions. */
    uint32_t d = (uint32_t)(x->e - y->e) + 1u;
    uint64_t xh = x->m >> 1, xl = x->m << 63, yh = y->m, yl = 0u;
    for (d = d > 130u ? 130u : d; d > 0u; d--) {
        yl = (yl >> 1) | (yh << 63) | (yl & 1u);
        yh >>= 1;
    }
    if (sub != 0u) { /* a difference: the sum with y's two's complement (x >= y) */
        yh = ~yh + (yl == 0u ? 1u : 0u);
        yl = 0u - yl;
    }
    uint64_t lo = xl + yl, hi = xh + yh + (lo < xl ? 1u : 0u);
    r->e = x->e - 63;
    r->m = lo;
    r->neg = xneg;
    norm(r, hi);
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
     * root has 64 bits (digits() finds one more). R's bits are m's (after a zero for the odd
     * exponent) and zeros after them: the first pair is m's top two bits (or a zero and m's top
     * bit), the rest of m follows. */
    int32_t e = a->e;
    uint64_t m = a->m;
    int32_t odd = e & 1;
    r->e = (e - 64 + odd) / 2 - 1;
    r->neg = 0u;
    if (odd != 0) {
        r->m = m << 1;
        digits(r, 1u, m >> 63);
    } else {
        r->m = m << 2;
        digits(r, 1u, m >> 62);
    }
}

/* The bits of |a| rounded to nearest even in a binary format of p-bit significands with this
 * exponent bias (all-ones exponent field 2 bias + 1), without the sign. */
static uint64_t pack(const tg8a_ext_t *a, uint32_t p, int32_t bias)
{
    int32_t emax = 2 * bias + 1;
    int32_t be = a->e + 63 + bias; /* biased exponent of m 2^e, m in [2^63, 2^64) */
    uint64_t m = a->m;
    uint32_t s = 63u - p, sticky = 0u; /* bits dropped but the rounding bit: more for a subnormal */
    if (m == 0u) {
        return 0u;
    }
    if (be >= emax) { /* an infinity: all-ones exponent, no significand bits (m's leading bit */
        be = emax;    /* alone makes the field emax below) */
        m = (uint64_t)1u << 63;
    } else if (be <= 0) {
        uint32_t extra = (uint32_t)(1 - be);
        if (extra > p) {
            return 0u; /* below half the smallest subnormal: 0 */
        }
        s += extra;
        be = 1; /* a subnormal's exponent field is 0 */
    }
    /* The exponent field goes in above the significand before the rounding: x = (be - 1) 2^63
     * + m in 96 bits (hi, lo); the significand's leading bit adds the 1 (a carry of the
     * rounding to 2^p adds one more, up to infinity, as it should). x >> s is the result with
     * its rounding bit, below 2^64; it is formed one place at a time (no shifts by a variable
     * count, which a 32-bit core spells out at length). A dropped bit below sets bit 0 of the
     * sum, so that it carries into the kept bits when the rounding bit is set and the rest is
     * nonzero or the kept bits are odd (ties to even). */
    uint32_t eb = (uint32_t)(be - 1);
    uint64_t lo = m + ((uint64_t)eb << 63);
    uint32_t hi = (eb >> 1) + (lo < m ? 1u : 0u);
    for (; s > 0u; s--) {
        sticky |= (uint32_t)lo & 1u;
        lo = (lo >> 1) | ((uint64_t)hi << 63);
        hi >>= 1;
    }
    return (lo + ((sticky | (uint32_t)(lo >> 1)) & 1u)) >> 1;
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
