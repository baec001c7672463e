/* Running bias/temperature statistics; the contract and the numerics are described in
 * tg8a_runstats.h. */
#include "tg8a_runstats.h"

#include "tg8a_ext.h"
#include "tg8a_math.h"

#define RS_MAGIC 0x72537441u
/* No partial sums: the smallest build (TG8A_OPT_SMALL = 2, tg8a_opts.h). */
#define RS_NOPART TG8A_RS__NOPART

/* Keeps a read-out step's wide-integer scratch out of its caller's frame, and one copy of a
 * read-out helper that GCC -Os would otherwise inline at each of its calls (GCC and Clang). */
#if defined(__GNUC__)
#define RS_NOINLINE __attribute__((noinline))
#else
#define RS_NOINLINE
#endif
#define F_R0 1u     /* r0 is set */
#define F_T0 2u     /* t0 is set */
#define F_FROZEN 4u /* the main sums overflowed */
#define NBIN TG8A_RS_TEMP_BINS
/* Upper bytes of flags: the partial's bin plus one (0 below the first edge, NBIN + 1 at or above
 * the last), the first edge above INT32_MAX (edge_big; NBIN + 1 if none), log2 of the partial's
 * length. */
#define F_CUR_SHIFT 8u
#define F_BIG_SHIFT 16u
#define F_LEN_SHIFT 24u
#define F_LOW_MASK 0xFFu

#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define RS_INLINE inline __attribute__((always_inline))
#else
#define RS_INLINE inline
#endif

/* ---- per-sample integer helpers ---------------------------------------------------------- */

/* Copies n bytes from src to dst, or zeroes them with src NULL (a character loop: no memcpy or
 * memset in a freestanding build, and character lvalues may access any object). */
static RS_NOINLINE void copy_bytes(void *dst, const void *src, size_t n)
{
    unsigned char *d = (unsigned char *)dst;
    const unsigned char *f = (const unsigned char *)src;
    for (size_t i = 0; i < n; i++) {
        d[i] = f != NULL ? f[i] : 0u;
    }
}


/* the type of tg8a_rs_t.bin_frozen */
#if NBIN > 32
typedef uint64_t bf_t;
#else
typedef uint32_t bf_t;
#endif

static bool bin_is_frozen(const tg8a_rs_t *s, uint32_t b)
{
    return ((s->bin_frozen >> b) & 1u) != 0u;
}

static void bin_freeze(tg8a_rs_t *s, uint32_t b)
{
    s->bin_frozen |= (bf_t)((bf_t)1u << b);
}

#if !TG8A_OPT_SMALL
/* acc += (neg ? -mag : mag) in 96-bit two's complement, for mag < 2^64 (a product of two
 * magnitudes below 2^32, which int64 cannot hold). false (acc unchanged) on signed overflow. */
static bool s96_add_mag(tg8a_u96_t *acc, uint64_t mag, bool neg)
{
    uint64_t lo = mag;
    uint32_t hi = 0u;
    if (neg && mag != 0u) {
        lo = ~mag + 1u; /* 2^96 - mag = 0xFFFFFFFF * 2^64 + (2^64 - mag) */
        hi = 0xFFFFFFFFu;
    }
    uint64_t c = (uint64_t)acc->w[0] + (uint32_t)lo;
    uint32_t r0 = (uint32_t)c;
    c = (c >> 32) + acc->w[1] + (uint32_t)(lo >> 32);
    uint32_t r1 = (uint32_t)c;
    uint32_t r2 = (uint32_t)((c >> 32) + acc->w[2] + hi);
    uint32_t a_sign = acc->w[2] >> 31;
    if (a_sign == (hi >> 31) && (r2 >> 31) != a_sign) {
        return false;
    }
    acc->w[0] = r0;
    acc->w[1] = r1;
    acc->w[2] = r2;
    return true;
}
#endif

/* ---- the unchecked fast path ------------------------------------------------------------
 * Each per-sample add changes a 96-bit accumulator's top word by at most one (every addend is
 * below 2^64 in magnitude), so an accumulator whose top word is not at the edge of its range
 * cannot overflow on this sample. The common case then skips the all-or-nothing copies and the
 * overflow tests: a handful of compares decides, and the adds run straight into the state. The
 * test reads the words themselves (not a sample count), so any state, however it was reached,
 * takes the careful path when it is close to a limit. */

/* Room for one unsigned add below 2^64: the top word is not all ones. */
static inline bool u96_room(const tg8a_u96_t *a)
{
    return a->w[2] != 0xFFFFFFFFu;
}

/* Room for one signed add of magnitude below 2^64: the top word, read as int32, is neither
 * INT32_MAX nor INT32_MIN (adding 0x80000001 maps exactly those two to 0 and 1). */
static inline bool s96_room(const tg8a_u96_t *a)
{
    return (uint32_t)(a->w[2] + 0x80000001u) >= 2u;
}

/* A count that can take one more: not within 2^32 of UINT64_MAX (one compare of the top word). */
static inline bool n_room(uint64_t n)
{
    return (uint32_t)(n >> 32) != 0xFFFFFFFFu;
}

/* acc += v for v < 2^64, no check (the caller established room). All three words in, all three
 * out, so the compiler keeps them in registers and pairs the loads and stores. */
static inline void u96_add_fast(tg8a_u96_t *acc, uint64_t v)
{
    uint32_t w0 = acc->w[0], w1 = acc->w[1], w2 = acc->w[2];
    uint64_t lo = ((uint64_t)w1 << 32) | w0;
    uint64_t sum = lo + v;
    acc->w[0] = (uint32_t)sum;
    acc->w[1] = (uint32_t)(sum >> 32);
    acc->w[2] = w2 + (uint32_t)(sum < lo);
}

/* acc -= v for v < 2^64, two's complement, no check. */
static inline void u96_sub_fast(tg8a_u96_t *acc, uint64_t v)
{
    uint32_t w0 = acc->w[0], w1 = acc->w[1], w2 = acc->w[2];
    uint64_t lo = ((uint64_t)w1 << 32) | w0;
    uint64_t d = lo - v;
    acc->w[0] = (uint32_t)d;
    acc->w[1] = (uint32_t)(d >> 32);
    acc->w[2] = w2 - (uint32_t)(d > lo);
}

/* |a - b| of two int32 values in 32-bit arithmetic (it is below 2^32), and whether a < b: every
 * product of two differences is then one 32x32->64 multiply. */
static inline uint32_t diff32(int32_t a, int32_t b, bool *neg)
{
    *neg = a < b;
    return *neg ? (uint32_t)b - (uint32_t)a : (uint32_t)a - (uint32_t)b;
}

/* acc +=/-= a 32-bit magnitude, no check. */
static inline void u96_addsub32_fast(tg8a_u96_t *acc, uint32_t mag, bool neg)
{
    if (neg) {
        u96_sub_fast(acc, mag);
    } else {
        u96_add_fast(acc, mag);
    }
}

static inline bool rsum_room(const tg8a_rs_rsum_t *g)
{
    return n_room(g->n) && s96_room(&g->sr) && u96_room(&g->srr);
}

/* Adds a difference given as magnitude and sign, and its square (sq = mag * mag). */
static inline void rsum_add_fast(tg8a_rs_rsum_t *g, uint32_t mag, bool neg, uint64_t sq)
{
    u96_addsub32_fast(&g->sr, mag, neg);
    u96_add_fast(&g->srr, sq);
    g->n++;
}

#if TG8A_OPT_SMALL
/* ---- the size-first checked add ----------------------------------------------------------
 * Built for size (TG8A_OPT_SMALL) the careful step adds through one checked add, and in the
 * smallest build (2: no partial sums) every sample does. The five sums are products of two of the factors {1, |dr|, |dt|}
 * (sr = dr 1, srr = dr dr, st = dt 1, stt = dt dt, srt = dr dt): one loop over a table of factor
 * pairs does all of them, and the bins' two (sr, srr) are its first two entries. A term is signed
 * exactly when its two factors differ, and negative when one of their signs is. A first pass only
 * tests (from each top word, exactly at the edge of its range), a second writes: all or nothing
 * without copies (the sample path's stack). About 2.8 times the instructions per sample of the
 * partial sums (Cortex-M4F, -Os), for 1.3 KB less code. */
static const uint8_t term_f[5][2] = {{1u, 0u}, {1u, 1u}, {2u, 0u}, {2u, 2u}, {1u, 2u}};

/* acc + (neg ? -mag : mag), mag < 2^64, in 96-bit two's complement (sgn) or unsigned (neg
 * false): whether it fits; written with put (then the caller knows it fits). */
static bool add96(tg8a_u96_t *acc, uint64_t mag, bool neg, bool sgn, bool put)
{
    uint32_t hi = neg && mag != 0u ? 0xFFFFFFFFu : 0u;
    uint64_t lo = neg ? 0u - mag : mag; /* 2^96 - mag = 0xFFFFFFFF * 2^64 + (2^64 - mag) */
    uint64_t low = ((uint64_t)acc->w[1] << 32) | acc->w[0], sum = low + lo;
    uint32_t top = acc->w[2];
    uint64_t c = (uint64_t)top + hi + (sum < low ? 1u : 0u);
    uint32_t r = (uint32_t)c;
    if (put) {
        acc->w[0] = (uint32_t)sum;
        acc->w[1] = (uint32_t)(sum >> 32);
        acc->w[2] = r;
    }
    /* signed: the operands' signs agree and the result's differs; unsigned: a carry out */
    return sgn ? (((top ^ r) & ~(top ^ hi)) >> 31) == 0u : (c >> 32) == 0u;
}

/* The main sums follow the paired group's in the state, so that one stride reaches all five
 * accumulators from the group's sr (terms_add). */
typedef char rs_main_sums_follow_pr[(offsetof(tg8a_rs_t, st) == offsetof(tg8a_rs_t, pr) +
                                     offsetof(tg8a_rs_rsum_t, srr) + sizeof(tg8a_u96_t) &&
                                     offsetof(tg8a_rs_t, stt) == offsetof(tg8a_rs_t, st) +
                                     sizeof(tg8a_u96_t) &&
                                     offsetof(tg8a_rs_t, srt) == offsetof(tg8a_rs_t, stt) +
                                     sizeof(tg8a_u96_t) &&
                                     offsetof(tg8a_rs_rsum_t, srr) == offsetof(tg8a_rs_rsum_t, sr) +
                                     sizeof(tg8a_u96_t)) ? 1 : -1];

/* One sample's terms into a group's sr, srr and count, and with k = 5 (g the paired group, which
 * the main sums st, stt, srt follow) also into those: all or nothing; |r - r0| and |t - t0| are
 * below 2^32, so every term fits in uint64. */
static RS_NOINLINE bool terms_add(tg8a_rs_rsum_t *g, uint32_t k, int64_t dr, int64_t dt)
{
    /* the accumulators at a stride from sr (bytes of the state itself: they span members) */
    unsigned char *const acc = (unsigned char *)g + offsetof(tg8a_rs_rsum_t, sr);
    uint64_t *n = &g->n;
    const uint32_t f[3] = {1u, (uint32_t)tg8a_abs64(dr), (uint32_t)tg8a_abs64(dt)};
    const uint32_t neg = (dr < 0 ? 2u : 0u) | (dt < 0 ? 4u : 0u); /* bit i: factor i negative */
    if (*n == UINT64_MAX) {
        return false;
    }
    for (uint32_t put = 0; put < 2u; put++) {
        for (uint32_t i = 0; i < k; i++) {
            uint32_t a = term_f[i][0], b = term_f[i][1];
            tg8a_u96_t *x = (tg8a_u96_t *)(void *)(acc + i * sizeof(tg8a_u96_t));
            /* the test pass decides from the top word alone unless it is at the edge of its
             * range (an addend below 2^64 changes it by at most one) */
            if (put == 0u && (a != b ? s96_room(x) : u96_room(x))) {
                continue;
            }
            if (!add96(x, (uint64_t)f[a] * f[b], (((neg >> a) ^ (neg >> b)) & 1u) != 0u, a != b,
                       put != 0u) && put == 0u) {
                return false;
            }
        }
    }
    (*n)++;
    return true;
}

/* One rate difference (|dr| < 2^32) into a group, all or nothing. */
static bool rsum_add(tg8a_rs_rsum_t *g, int64_t dr)
{
    return terms_add(g, 2u, dr, 0);
}
#endif

#if !TG8A_OPT_SMALL
/* Adds one rate difference (|dr| < 2^32) to a group; all or nothing (a refused square undoes the
 * sum's add by its exact inverse). */
static bool rsum_add(tg8a_rs_rsum_t *g, int64_t dr)
{
    if (g->n == UINT64_MAX || !tg8a_s96_add(&g->sr, dr)) {
        return false;
    }
    if (!tg8a_u96_add_square(&g->srr, tg8a_abs64(dr))) {
        (void)tg8a_s96_add(&g->sr, -dr);
        return false;
    }
    g->n++;
    return true;
}
#endif

/* ---- the partial sums -------------------------------------------------------------------
 * The common sample goes only into the partial sums p_* (see tg8a_rs_t). Their bound: while a
 * partial is open, every sample in it has rmin <= rate <= rmax and wlo <= temp <= whi (the fast
 * path tests exactly that, and any other sample closes the partial first), and those windows were
 * fixed when it was opened, with every difference from r0 and t0 below 2^B, B <= 30. A partial
 * of L = 2^min(16, 31 - B) samples then keeps |p_sr|, |p_st| < L 2^B <= 2^31 (int32) and the
 * squares and products below L 2^2B <= 2^61 (int64): nothing in it can overflow, whatever the
 * samples. The wide sums were checked at opening to be able to take one more add below 2^64 in
 * magnitude (top words not at their limits, as the per-sample fast path below checks), which a
 * whole partial is; so flushing it gives the very sums that adding its samples one by one would
 * have, and the all-or-nothing freeze near the limits (the careful path) is unchanged: near a
 * limit no partial is opened. The temperature window lies inside one bin, so the partial's rate
 * sums are also that bin's. */

/* The largest rate seen (rmin .. rmin + rspan are the extremes). */
static int32_t rate_max(const tg8a_rs_t *s)
{
    return (int32_t)((uint32_t)s->rmin + s->rspan);
}

static uint32_t flag_field(const tg8a_rs_t *s, uint32_t shift)
{
    return (s->flags >> shift) & F_LOW_MASK;
}

#if !RS_NOPART
static void set_flag_field(tg8a_rs_t *s, uint32_t shift, uint32_t v)
{
    s->flags = (s->flags & ~(F_LOW_MASK << shift)) | (v << shift);
}
#endif

/* A 64-bit signed value into a 96-bit accumulator with room (no check). */
static RS_INLINE void s96_add64_fast(tg8a_u96_t *acc, int64_t v)
{
    if (v < 0) {
        u96_sub_fast(acc, (uint64_t)0 - (uint64_t)v);
    } else {
        u96_add_fast(acc, (uint64_t)v);
    }
}

/* g += the partial's rate sums, n samples (exact: the room was checked when it opened); the
 * drain and the read-outs' view of the open partial share it. */
static RS_INLINE void rsum_add_part(tg8a_rs_rsum_t *g, uint32_t n, const tg8a_rs_t *s)
{
    g->n += n;
    s96_add64_fast(&g->sr, s->p_sr);
    u96_add_fast(&g->srr, s->p_srr);
}

/* Samples in the open partial (0 if none). */
static uint32_t part_n(const tg8a_rs_t *s)
{
#if RS_NOPART
    (void)s;
    return 0u; /* size-first: no partial sums */
#else
    if (s->tcnt == 0u) {
        return 0u; /* none open */
    }
    return ((uint32_t)1u << flag_field(s, F_LEN_SHIFT)) - s->p_left;
#endif
}

#if !RS_NOPART
/* Adds the partial to the wide sums (room was checked when it was opened) and empties it; the
 * windows stay. */
static void part_drain(tg8a_rs_t *s)
{
    uint32_t n = part_n(s);
    if (n != 0u) {
        s->pr.n += n;
        s96_add64_fast(&s->pr.sr, s->p_sr);
        u96_add_fast(&s->pr.srr, s->p_srr);
        s96_add64_fast(&s->st, s->p_st);
        u96_add_fast(&s->stt, s->p_stt);
        s96_add64_fast(&s->srt, s->p_srt);
        uint32_t cur = flag_field(s, F_CUR_SHIFT);
        if (cur == 0u) {
            s->n_under += n;
        } else if (cur > NBIN) {
            s->n_over += n;
        } else {
            tg8a_rs_rsum_t *g = &s->bin[cur - 1u].s;
            g->n += n;
            s96_add64_fast(&g->sr, s->p_sr);
            u96_add_fast(&g->srr, s->p_srr);
        }
    }
    s->p_sr = 0;
    s->p_st = 0;
    s->p_srr = 0u;
    s->p_stt = 0u;
    s->p_srt = 0;
    s->p_left = (uint32_t)1u << flag_field(s, F_LEN_SHIFT);
}

/* Drains the partial and closes it (an empty window: no sample passes the fast test). */
static RS_NOINLINE void part_flush(tg8a_rs_t *s)
{
    part_drain(s);
    s->p_left = 0u;
    s->tcnt = 0u;
}
#endif

/* t >= edge j (edges from edge_big on are above every int32). */
static bool at_or_above(const tg8a_rs_t *s, int32_t t, uint32_t j)
{
    return j < flag_field(s, F_BIG_SHIFT) && t >= s->edge[j];
}

/* Index of the bin holding temperature count t, -1 below the first edge, NBIN at/above the last.
 * Binary search: at most log2(NBIN) + 1 compares. */
static int bin_of(const tg8a_rs_t *s, int32_t t)
{
#if TG8A_OPT_SMALL
    /* size-first: a linear scan (at most NBIN + 1 compares) */
    uint32_t j = 0u;
    while (j <= NBIN && at_or_above(s, t, j)) {
        j++;
    }
    return (int)j - 1;
#else
    if (!at_or_above(s, t, 0u)) {
        return -1;
    }
    if (at_or_above(s, t, NBIN)) {
        return NBIN;
    }
    uint32_t lo = 0u, hi = NBIN; /* edge[lo] <= t < edge[hi] */
    while (hi - lo > 1u) {
        uint32_t mid = (lo + hi) / 2u;
        if (at_or_above(s, t, mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return (int)lo;
#endif
}

#if !RS_NOPART
/* Bits of d (d < 2^bits): CLZ where the core has it. */
static uint32_t bit_length(uint32_t d)
{
#if defined(__GNUC__) && !defined(__ARM_ARCH_6M__)
    return d == 0u ? 0u : 32u - (uint32_t)__builtin_clz(d);
#else
    uint32_t bits = 0u;
    while (bits < 32u && (d >> bits) != 0u) {
        bits++;
    }
    return bits;
#endif
}

/* Room in the wide sums for one more partial (every add below 2^64 in magnitude): the main sums,
 * and the bin (or the under/over count) of the partial, cur = bin + 1. */
static bool part_room(const tg8a_rs_t *s, uint32_t cur)
{
    if ((s->flags & (F_R0 | F_T0 | F_FROZEN)) != (F_R0 | F_T0) || !rsum_room(&s->pr) ||
        !s96_room(&s->st) || !u96_room(&s->stt) || !s96_room(&s->srt)) {
        return false;
    }
    if (cur == 0u) {
        return n_room(s->n_under);
    }
    if (cur > NBIN) {
        return n_room(s->n_over);
    }
    return !bin_is_frozen(s, cur - 1u) && rsum_room(&s->bin[cur - 1u].s);
}

/* A full partial: drained, and the next one goes on in the same windows if the wide sums still
 * have room for it (no bin search, no new bound: the windows did not change). */
RS_NOINLINE void tg8a_rs__next(tg8a_rs_t *s)
{
    part_drain(s);
    if (!part_room(s, flag_field(s, F_CUR_SHIFT))) {
        part_flush(s);
    }
}

/* Opens a partial, or resizes the open one, for a sample (rate, temp) outside the windows, if the
 * state allows: references set, nothing frozen, room in the wide sums and in the sample's bin,
 * and every difference within the new windows below 2^30. The windows become the extremes with
 * this sample (committed only on success: the caller then adds the sample, which is certain to be
 * taken) and, for the temperature, the sample's bin. An open partial goes on when the sample is in
 * its bin and it holds fewer samples than the new bound allows: its sums are below n 2^B, and the
 * n' - n samples still to come below 2^B' >= 2^B each, so the proof of the bound holds for the
 * partial as a whole (the wide sums' room was checked when it opened). Otherwise it is flushed
 * first. false: no partial is open, the sample is not taken. */
static RS_NOINLINE bool part_open(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
#if TG8A_OPT_SMALL
    /* size-first (level 1): the partial is always flushed and a new one opened (no resizing, no
     * shortcut for the bin: the same sums, in less code) */
    part_flush(s);
    const uint32_t n = 0u;
    int b = bin_of(s, temp);
    uint32_t cur = (uint32_t)(b + 1);
#else
    uint32_t n = part_n(s);
    uint32_t cur = flag_field(s, F_CUR_SHIFT);
    /* mostly the sample is a new extreme in the bin of the partial before: no search then */
    int b = (int)cur - 1;
    if (!((b < 0 || at_or_above(s, temp, (uint32_t)b)) &&
          (b >= NBIN || !at_or_above(s, temp, (uint32_t)(b + 1))))) {
        b = bin_of(s, temp);
        cur = (uint32_t)(b + 1);
        if (n != 0u) {
            part_flush(s); /* the partial's rate sums are its bin's: another bin, another one */
            n = 0u;
        }
    }
#endif
    int32_t rmax0 = rate_max(s);
    int32_t rmin = rate < s->rmin ? rate : s->rmin, rmax = rate > rmax0 ? rate : rmax0;
    int32_t tmin = temp < s->tmin ? temp : s->tmin, tmax = temp > s->tmax ? temp : s->tmax;
    /* the temperature window: tmin..tmax within the bin [edge[b], edge[b + 1]) (edge[b + 1]
     * is above temp, so edge[b + 1] - 1 does not wrap) */
    int32_t lo = tmin, hi = tmax;
    if (b >= 0 && s->edge[b] > lo) {
        lo = s->edge[b];
    }
    if (b + 1 <= NBIN && (uint32_t)(b + 1) < flag_field(s, F_BIG_SHIFT) && s->edge[b + 1] - 1 < hi) {
        hi = s->edge[b + 1] - 1;
    }
    /* the largest difference any sample in the windows can have (each term >= 0, < 2^32) */
    uint32_t d = (uint32_t)rmax - (uint32_t)s->r0;
    uint32_t e = (uint32_t)s->r0 - (uint32_t)rmin;
    d = e > d ? e : d;
    e = (uint32_t)hi - (uint32_t)s->t0;
    d = e > d ? e : d;
    e = (uint32_t)s->t0 - (uint32_t)lo;
    d = e > d ? e : d;
    uint32_t bits = bit_length(d);
    uint32_t lg = 31u - bits < 16u ? 31u - bits : 16u;
#if !TG8A_OPT_SMALL
    if (bits > 30u || n >= ((uint32_t)1u << lg)) {
        part_flush(s);
        n = 0u;
    }
#endif
    if (bits > 30u || (n == 0u && !part_room(s, cur))) {
        part_flush(s); /* none may stay open: the careful path adds to the wide sums directly */
        return false;
    }
    s->rmin = rmin;
    s->rspan = (uint32_t)rmax - (uint32_t)rmin;
    s->tmin = tmin;
    s->tmax = tmax;
    set_flag_field(s, F_CUR_SHIFT, cur);
    set_flag_field(s, F_LEN_SHIFT, lg);
    s->p_left = ((uint32_t)1u << lg) - n;
    s->tlo = lo;
    s->tcnt = (uint32_t)hi - (uint32_t)lo + 1u;
    return true;
}
#endif

/* The public functions' entry checks: TG8A_E_NULL for a NULL state (or another argument that is
 * not ok), TG8A_E_STATE for one init did not set up. Size-first, one out-of-line copy. */
#if TG8A_OPT_SMALL
static RS_NOINLINE tg8a_status_t rs_entry(const tg8a_rs_t *s, int ok)
#else
static inline tg8a_status_t rs_entry(const tg8a_rs_t *s, int ok)
#endif
{
    return ok ? tg8a_rs__check(s) : TG8A_E_NULL;
}
#define RS_ENTRY(s, ok) TG8A__RETURN_IF_ERR(rs_entry((s), (ok)))

/* ---- state management -------------------------------------------------------------------- */

/* The bytes of *s from member a up to (not including) member b, as a character pointer and a
 * length (offsets from the struct itself: the run spans several members). */
#define RS_AT(s, a) ((unsigned char *)(s) + offsetof(tg8a_rs_t, a))
#define RS_SPAN(a, b) (offsetof(tg8a_rs_t, b) - offsetof(tg8a_rs_t, a))

tg8a_status_t tg8a_rs_reset(tg8a_rs_t *s)
{
    RS_ENTRY(s, 1);
    /* Everything but the configuration, the edges init derived from it, flags and magic is a sum,
     * a count, a reference, an extreme or a partial, and zero is its reset value (no partial is
     * open then: tcnt = 0, p_left = 0, the partial sums empty). Three runs of the layout: */
    copy_bytes(RS_AT(s, pr), NULL, RS_SPAN(pr, edge));
    copy_bytes(RS_AT(s, ro), NULL, RS_SPAN(ro, flags));
    copy_bytes(RS_AT(s, magic) + sizeof s->magic, NULL,
               sizeof *s - offsetof(tg8a_rs_t, magic) - sizeof s->magic);
    /* keep edge_big, which init derived from the configuration */
    s->flags &= F_LOW_MASK << F_BIG_SHIFT;
    return TG8A_OK;
}

/* ceil(x) as an integer where |x| < 2^31, else +-2^32 (beyond the int32 range either way, where
 * only the order of the edges matters), from the extended value's mantissa (top bit set) and
 * exponent in 32-bit shifts (no double-to-integer conversion from libgcc). */
static int64_t ceil_clamped(const tg8a_ext_t *x)
{
    if (x->m == 0u) {
        return 0;
    }
    if (x->e >= -32) {
        return x->neg != 0u ? -((int64_t)1 << 32) : (int64_t)1 << 32; /* |x| >= 2^31 */
    }
    uint32_t mag = 0u; /* |x| rounded toward zero (< 2^31), and whether a fraction was dropped */
    bool frac = true;
    uint32_t sh = (uint32_t)-x->e; /* > 32 */
    if (sh < 64u) {
        uint32_t hi = (uint32_t)(x->m >> 32), k = sh - 32u; /* 1 .. 31 */
        mag = hi >> k;
        frac = (uint32_t)x->m != 0u || (hi << (32u - k)) != 0u;
    }
    /* ceil: up by one for a positive non-integer; a negative one truncates toward zero */
    return x->neg != 0u ? -(int64_t)mag : (int64_t)mag + (frac ? 1 : 0);
}

/* x = x a + b in extended precision; with dbl, each step rounded to double as the double
 * expression x * a + b would be (the bin edges, the extremes: the host's double values), else
 * left for one rounding at the end. */
static void ext_affine(tg8a_ext_t *x, const double *a, const double *b, int dbl)
{
    tg8a_ext_t t; /* a, b by address: a double argument costs a core without an FPU more code */
    tg8a_ext_double(&t, *a);
    tg8a_ext_mul(x, x, &t);
    if (dbl) {
        tg8a_ext_round(x, x);
    }
    tg8a_ext_double(&t, *b);
    tg8a_ext_add(x, x, &t);
    if (dbl) {
        tg8a_ext_round(x, x);
    }
}

/* The lower edge of bin j in deg C, lo + j * width as the double expression computes it. */
static void edge_temp(tg8a_ext_t *r, const tg8a_rs_cfg_t *c, uint32_t j)
{
    tg8a_ext_u64(r, j);
    ext_affine(r, &c->bin_width, &c->bin_lo, 1);
}

/* The bin edge j in counts: the smallest count whose temperature is >= lo + j * width, i.e.
 * ceil((lo + j * width - temp_offset) / temp_scale) with every step rounded as in double (the
 * edges the host's double arithmetic gives). Clamped far outside the int32 range, where only the
 * order of the edges matters. */
static int64_t edge_counts(const tg8a_rs_cfg_t *c, uint32_t j)
{
    tg8a_ext_t x, t;
    edge_temp(&x, c, j);
    tg8a_ext_double(&t, c->temp_offset);
    tg8a_ext_sub(&x, &x, &t);
    tg8a_ext_round(&x, &x);
    tg8a_ext_double(&t, c->temp_scale);
    tg8a_ext_div(&x, &x, &t);
    tg8a_ext_round(&x, &x);
    return ceil_clamped(&x);
}

tg8a_status_t tg8a_rs_init(tg8a_rs_t *s, const tg8a_rs_cfg_t *cfg)
{
    if (s == NULL) {
        return TG8A_E_NULL;
    }
    tg8a_rs_cfg_t c;
    c.scale = 1.0;
    c.offset = 0.0;
    c.temp_scale = 1.0;
    c.temp_offset = 0.0;
    c.bin_lo = TG8A_RS_DEFAULT_BIN_LO;
    c.bin_width = TG8A_RS_DEFAULT_BIN_SPAN / (double)NBIN;
    if (cfg != NULL) {
        /* bit tests (tg8a_math.h): no double compare */
        if (!tg8a_cfg_positive(&c.scale, cfg->scale) ||
            !tg8a_cfg_positive(&c.temp_scale, cfg->temp_scale) || !tg8a_isfinite(cfg->offset) ||
            !tg8a_isfinite(cfg->temp_offset) || !tg8a_isfinite(cfg->bin_lo)) {
            return TG8A_E_ARG;
        }
        c.offset = cfg->offset;
        c.temp_offset = cfg->temp_offset;
        if (!tg8a_is_zero(cfg->bin_width)) {
            tg8a_ext_t top;
            c.bin_lo = cfg->bin_lo;
            if (!tg8a_cfg_positive(&c.bin_width, cfg->bin_width)) {
                return TG8A_E_ARG;
            }
            edge_temp(&top, &c, NBIN);
            if (!tg8a_isfinite(tg8a_ext_to_double(&top))) {
                return TG8A_E_ARG;
            }
        }
    }
    copy_bytes(&s->cfg, &c, sizeof c);
    /* Edges in int32: one below INT32_MIN acts as INT32_MIN (every count is at or above it);
     * those above INT32_MAX (a suffix, edges ascend) are marked by edge_big instead. */
    uint32_t big = NBIN + 1u;
    for (uint32_t j = NBIN + 1u; j-- > 0u;) {
        int64_t e = edge_counts(&c, j);
        if (e > INT32_MAX) {
            big = j;
            e = INT32_MAX;
        }
        s->edge[j] = e < INT32_MIN ? INT32_MIN : (int32_t)e;
    }
    s->flags = big << F_BIG_SHIFT;
    s->magic = RS_MAGIC;
    return tg8a_rs_reset(s);
}

/* ---- adding samples ---------------------------------------------------------------------- */

/* (size-first, one copy for the paired and the rate-only path) */
#if TG8A_OPT_SMALL
static RS_NOINLINE void set_refs(tg8a_rs_t *s, int32_t rate)
#else
static void set_refs(tg8a_rs_t *s, int32_t rate)
#endif
{
    if ((s->flags & F_R0) == 0u) {
        s->r0 = rate;
        s->rmin = rate;
        s->rspan = 0u;
        s->flags |= F_R0;
    }
}

/* The rate extremes rmin .. rmin + rspan with one more sample. */
static void track_rate(tg8a_rs_t *s, int32_t rate)
{
    uint32_t u = (uint32_t)rate - (uint32_t)s->rmin;
    if (rate < s->rmin) {
        s->rspan -= u; /* u wrapped: rmin - rate = 2^32 - u */
        s->rmin = rate;
    } else if (u > s->rspan) {
        s->rspan = u;
    }
}


/* The temperature extremes with one more sample. */
static void track_temp(tg8a_rs_t *s, int32_t temp)
{
    if (temp < s->tmin) {
        s->tmin = temp;
    }
    if (temp > s->tmax) {
        s->tmax = temp;
    }
}

/* The general add: first samples, frozen or nearly full accumulators, all-or-nothing updates.
 * Kept out of line so that the fast path below has few live values and no large frame. */
#if TG8A_OPT_SMALL
/* Adds one sample to the main sums, all five or none (size-first: the table of terms). */
static bool main_add(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    return terms_add(&s->pr, 5u, (int64_t)rate - s->r0, (int64_t)temp - s->t0);
}
#else
/* Undoes the first `step` adds of main_add by their exact inverses (each add that succeeded is
 * reverted to the value before it). */
static RS_NOINLINE void main_undo(tg8a_rs_t *s, int32_t rate, int32_t temp, int step)
{
    uint64_t ar = tg8a_abs64((int64_t)rate - s->r0), at = tg8a_abs64((int64_t)temp - s->t0);
    if (step >= 4) {
        u96_sub_fast(&s->stt, at * at);
    }
    if (step >= 3) {
        (void)tg8a_s96_add(&s->st, (int64_t)s->t0 - temp);
    }
    if (step >= 2) {
        u96_sub_fast(&s->pr.srr, ar * ar);
    }
    (void)tg8a_s96_add(&s->pr.sr, (int64_t)s->r0 - rate);
}

/* Adds one sample to the main sums, all five or none: each add is checked, and when one is refused
 * the ones before it are undone by their exact inverses (nothing is copied: the sample path's
 * stack). */
static RS_NOINLINE bool main_add(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    /* |r - r0| and |t - t0| are below 2^32: their squares and product fit in uint64. The
     * differences are formed again where needed rather than kept: fewer 64-bit values live
     * across the calls (the frame, on the Cortex-M0+ above all). */
    int64_t dr = (int64_t)rate - s->r0;
    if (s->pr.n == UINT64_MAX || !tg8a_s96_add(&s->pr.sr, dr)) {
        return false;
    }
    int step = 1;
    if (tg8a_u96_add_square(&s->pr.srr, tg8a_abs64(dr))) {
        step = 2;
        int64_t dt = (int64_t)temp - s->t0;
        if (tg8a_s96_add(&s->st, dt)) {
            step = 3;
            if (tg8a_u96_add_square(&s->stt, tg8a_abs64(dt))) {
                step = 4;
                dr = (int64_t)rate - s->r0;
                if (s96_add_mag(&s->srt, tg8a_abs64(dr) * tg8a_abs64(dt), (dr < 0) != (dt < 0))) {
                    s->pr.n++;
                    return true;
                }
            }
        }
    }
    main_undo(s, rate, temp, step);
    return false;
}
#endif

/* (size-first, inlined into its one caller, tg8a_rs__slow: one frame less on the sample path) */
#if TG8A_OPT_SMALL
#define CAREFUL_INLINE inline
#else
#define CAREFUL_INLINE RS_NOINLINE
#endif
static CAREFUL_INLINE tg8a_status_t add_one_careful(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    set_refs(s, rate);
    if ((s->flags & F_T0) == 0u) {
        s->t0 = temp;
        s->tmin = temp;
        s->tmax = temp;
        s->flags |= F_T0;
    }
    tg8a_status_t st = TG8A_OK;

    if ((s->flags & F_FROZEN) == 0u) {
        /* all five sums or none: the read-outs always describe one set of samples */
        if (main_add(s, rate, temp)) {
            track_rate(s, rate);
            track_temp(s, temp);
        } else {
            s->flags |= F_FROZEN;
            st = TG8A_E_OVERFLOW;
        }
    } else {
        st = TG8A_E_OVERFLOW;
    }

    int b = bin_of(s, temp);
    if (b < 0) {
        s->n_under++;
    } else if (b >= NBIN) {
        s->n_over++;
    } else {
        if (bin_is_frozen(s, (uint32_t)b) || !rsum_add(&s->bin[b].s, (int64_t)rate - s->r0)) {
            bin_freeze(s, (uint32_t)b);
            st = TG8A_E_OVERFLOW;
        }
    }
    return st;
}

/* A sample outside the open partial's windows (or with none open): the partial is resized around
 * it (a new extreme in the same bin) or flushed and another one opened (another bin, or too long
 * for the new bound), and the sample goes into it; where no partial can open (first sample, near
 * a limit, frozen, differences of 2^30 or more), it takes the careful all-or-nothing path. The
 * bounded slow path: at most one flush, one bin search, one sample. */
#if RS_NOPART
/* Size-first (TG8A_OPT_SMALL) there are no partial sums: every sample takes the careful path,
 * and this is the whole sample path (tg8a_rs__add in tg8a_runstats.h calls it directly). */
RS_NOINLINE tg8a_status_t tg8a_rs__slow(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    return add_one_careful(s, rate, temp);
}
#else
RS_NOINLINE tg8a_status_t tg8a_rs__slow(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    if (part_open(s, rate, temp)) {
        tg8a_rs__take(s, rate, temp); /* inside the windows just set around it */
        return TG8A_OK;
    }
    tg8a_status_t st = add_one_careful(s, rate, temp);
    (void)part_open(s, rate, temp); /* the sample is in the extremes now: they do not change */
    return st;
}

#endif

/* The sample path: the inline fast half is tg8a_rs__add (tg8a_runstats.h), the same code for every
 * entry point; size-first with partial sums, one out-of-line copy of it that tg8a_rs_add and the
 * block loop call (without them, tg8a_rs__add is the call of tg8a_rs__slow). */
#if TG8A_OPT_SMALL && !RS_NOPART
static RS_NOINLINE tg8a_status_t add_one(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    return tg8a_rs__add(s, rate, temp);
}
#else
#define add_one tg8a_rs__add
#endif

static RS_NOINLINE tg8a_status_t add_rate_one(tg8a_rs_t *s, int32_t rate)
{
    set_refs(s, rate);
    if ((s->flags & F_FROZEN) != 0u) {
        return TG8A_E_OVERFLOW;
    }
#if TG8A_OPT_SMALL
#if !RS_NOPART
    if ((uint32_t)rate - (uint32_t)s->rmin > s->rspan) {
        part_flush(s); /* a new extreme: as below */
    }
#endif
    if (!rsum_add(&s->ro, (int64_t)rate - s->r0)) { /* size-first: the checked add only */
        s->flags |= F_FROZEN;
#if !RS_NOPART
        part_flush(s);
#endif
        return TG8A_E_OVERFLOW;
    }
#else
    /* A new rate extreme widens the window the open partial's bound was derived from: close it
     * (the next paired sample opens another). */
    if ((uint32_t)rate - (uint32_t)s->rmin > s->rspan) {
        part_flush(s);
    }
    if (rsum_room(&s->ro)) {
        bool neg;
        uint32_t mag = diff32(rate, s->r0, &neg);
        rsum_add_fast(&s->ro, mag, neg, (uint64_t)mag * mag);
    } else if (!rsum_add(&s->ro, (int64_t)rate - s->r0)) {
        s->flags |= F_FROZEN;
        part_flush(s); /* frozen: the partial's samples were taken before, they stay in */
        return TG8A_E_OVERFLOW;
    }
#endif
    track_rate(s, rate);
    return TG8A_OK;
}

/* tg8a_rs__check (tg8a_runstats.h) tests the same marker. */
typedef char tg8a_rs_magic_check[(RS_MAGIC == TG8A_RS__MAGIC) ? 1 : -1];

tg8a_status_t tg8a_rs_add(tg8a_rs_t *s, int32_t rate, int32_t temp)
{
    RS_ENTRY(s, 1);
    return add_one(s, rate, temp);
}

tg8a_status_t tg8a_rs_add_rate(tg8a_rs_t *s, int32_t rate)
{
    RS_ENTRY(s, 1);
    return add_rate_one(s, rate);
}

#if !TG8A_OPT_SMALL
/* (Built for speed only: size-first (TG8A_OPT_SMALL), tg8a_rs__add_block takes one sample at a
 * time, which is the same arithmetic in less code.) */

/* Adds a run of n samples of the open partial, given as sums of their offsets from the windows'
 * lower edges (u = rate - rmin, v = temp - tlo), to the partial sums. With c = rmin - r0 and
 * d = tlo - t0 (|c|, |d| < 2^30 inside the windows, n <= 2^16):
 *   sum (r - r0) = Su + n c,   sum (r - r0)^2 = Suu + c (2 Su + n c),
 *   sum (r - r0)(t - t0) = Suv + d Su + c (Sv + n d),  and likewise for t.
 * Each is formed modulo 2^32 or 2^64; the true values (sums over part of the partial) are in the
 * range of the partial's fields by its bound, so the wrapped results are exact. */
static void run_add(tg8a_rs_t *s, uint32_t n, uint32_t su, uint32_t sv, uint64_t suu,
                    uint64_t svv, uint64_t suv)
{
    int32_t c = (int32_t)((uint32_t)s->rmin - (uint32_t)s->r0);
    int32_t d = (int32_t)((uint32_t)s->tlo - (uint32_t)s->t0);
    int64_t nc = (int64_t)c * (int32_t)n, nd = (int64_t)d * (int32_t)n;
    uint64_t cw = (uint64_t)(int64_t)c, dw = (uint64_t)(int64_t)d;
    uint64_t svd = sv + (uint64_t)nd; /* sum (t - t0) of the run */
    s->p_sr = (int32_t)((uint32_t)s->p_sr + su + (uint32_t)(uint64_t)nc);
    s->p_st = (int32_t)((uint32_t)s->p_st + (uint32_t)svd);
    s->p_srr += suu + cw * (2u * (uint64_t)su + (uint64_t)nc);
    s->p_stt += svv + dw * (2u * (uint64_t)sv + (uint64_t)nd);
    s->p_srt = (int64_t)((uint64_t)s->p_srt + suv + dw * su + cw * svd);
}

/* Up to m samples (m <= p_left) into the open partial, as many as are inside its windows from
 * the first on; returns how many. Over the run the sums are of the offsets from the windows'
 * lower edges, in locals (no reference to subtract, so fewer live values: per sample two loads,
 * two subtractions and compares, two adds and three multiply-accumulates); run_add moves them to
 * the references' terms once per run. Out of line: its registers are not in the frame under the
 * slow path (the sample path's stack). */
static RS_NOINLINE size_t fast_run(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp,
                                   size_t m)
{
    const uint32_t rmin = (uint32_t)s->rmin, rspan = s->rspan;
    const uint32_t tlo = (uint32_t)s->tlo, tcnt = s->tcnt;
    uint32_t su = 0u, sv = 0u;
    uint64_t suu = 0u, svv = 0u, suv = 0u;
    /* counted up from -m to 0 over the buffers' ends: the count is the index of both loads and
     * ends the loop by itself (one register less than an index and a bound, which the sums need) */
    const int32_t *re = rate + m, *te = temp + m;
    ptrdiff_t k = -(ptrdiff_t)m;
    for (; k != 0; k++) {
        uint32_t u = (uint32_t)re[k] - rmin, v = (uint32_t)te[k] - tlo;
        if (u > rspan || v >= tcnt) {
            break;
        }
        su += u;
        sv += v;
        suu += (uint64_t)u * u;
        svv += (uint64_t)v * v;
        suv += (uint64_t)u * v;
    }
    size_t i = (size_t)((ptrdiff_t)m + k);
    if (i != 0u) {
        run_add(s, (uint32_t)i, su, sv, suu, svv, suv);
        s->p_left -= (uint32_t)i;
    }
    return i;
}

#endif

#if !TG8A_OPT_SMALL
/* Rate-only samples a chunk at a time (a record without temperature: the host tool's load, a
 * rate-only DMA buffer). A chunk whose every rate lies within the extremes seen so far changes
 * neither the extremes nor the open partial, so it is only the rate-only group's n, sum and sum
 * of squares: with u = rate - rmin in [0, rspan], rspan < 2^24 and at most 2^16 samples, the sums
 * of u and u^2 are below 2^40 and 2^64, and those of d = rate - r0 = u - (r0 - rmin) follow from
 * them modulo 2^64 exactly (|sum d| < 2^40, sum d^2 < 2^64). With room for one add below 2^64 in
 * every wide word (the per-sample fast path's test) the one add is the same integer as the
 * chunk's adds one by one. Two passes over the chunk, the test and the sums, so that neither loop
 * has an exit and both vectorise. Returns the samples taken: the chunk, or 0 (the caller takes
 * them one by one). */
#define RATE_RUN_CHUNK 256u
static RS_NOINLINE size_t rate_run(tg8a_rs_t *s, const int32_t *rate, size_t m)
{
    if ((s->flags & (F_R0 | F_FROZEN)) != F_R0 || s->rspan >= ((uint32_t)1u << 24) ||
        !rsum_room(&s->ro)) {
        return 0u;
    }
    const uint32_t rmin = (uint32_t)s->rmin, rspan = s->rspan;
    uint32_t umax = 0u;
    for (size_t i = 0; i < m; i++) {
        uint32_t u = (uint32_t)rate[i] - rmin; /* wraps above rspan when rate < rmin */
        umax = u > umax ? u : umax;
    }
    if (umax > rspan) {
        return 0u;
    }
    uint64_t su = 0u, suu = 0u;
    for (size_t i = 0; i < m; i++) {
        uint32_t u = (uint32_t)rate[i] - rmin;
        su += u;
        suu += (uint64_t)u * u;
    }
    const uint64_t off = (uint32_t)s->r0 - rmin, mm = (uint64_t)m;
    s96_add64_fast(&s->ro.sr, (int64_t)(su - mm * off));
    u96_add_fast(&s->ro.srr, suu - 2u * off * su + mm * off * off);
    s->ro.n += mm;
    return m;
}
#endif

tg8a_status_t tg8a_rs__add_block(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp, size_t n)
{
    tg8a_status_t st = TG8A_OK;
#if TG8A_OPT_SMALL
    /* size-first: one sample at a time, one loop for both kinds */
    for (size_t i = 0; i < n; i++) {
        if ((temp == NULL ? add_rate_one(s, rate[i]) : add_one(s, rate[i], temp[i])) != TG8A_OK) {
            st = TG8A_E_OVERFLOW;
        }
    }
#else
    if (temp == NULL) {
        size_t i = 0;
        while (n - i >= RATE_RUN_CHUNK) {
            if (rate_run(s, rate + i, RATE_RUN_CHUNK) != 0u) {
                i += RATE_RUN_CHUNK;
                continue;
            }
            /* a new extreme or a state near a limit: this chunk one by one */
            for (size_t e = i + RATE_RUN_CHUNK; i < e; i++) {
                if (add_rate_one(s, rate[i]) != TG8A_OK) {
                    st = TG8A_E_OVERFLOW;
                }
            }
        }
        for (; i < n; i++) {
            if (add_rate_one(s, rate[i]) != TG8A_OK) {
                st = TG8A_E_OVERFLOW;
            }
        }
        return st;
    }
    size_t i = 0;
    while (i < n) {
        /* the common samples in a run that the open partial can take whole, then the one
         * that ends it: a full partial goes on (tg8a_rs__next), any other sample the slow way */
        size_t m = n - i < s->p_left ? n - i : s->p_left;
        size_t k = m != 0u ? fast_run(s, rate + i, temp + i, m) : 0u;
        i += k;
        if (k == m && m != 0u) {
            if (s->p_left == 0u) {
                tg8a_rs__next(s);
            }
            continue;
        }
        if (tg8a_rs__slow(s, rate[i], temp[i]) != TG8A_OK) {
            st = TG8A_E_OVERFLOW;
        }
        i++;
    }
#endif
    return st;
}

tg8a_status_t tg8a_rs_add_block(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp, size_t n)
{
    RS_ENTRY(s, rate != NULL || n == 0u);
    return tg8a_rs__add_block(s, rate, temp, n);
}

tg8a_status_t tg8a_rs_add_invalid(tg8a_rs_t *s)
{
    RS_ENTRY(s, 1);
    if (s->n_invalid != UINT64_MAX) {
        s->n_invalid++;
    }
    return TG8A_OK;
}

/* ---- read-out: exact wide integers, then double ------------------------------------------ */

/* Two's complement integers of MPW 32-bit words. The largest value formed is A * B of the fit's
 * residual (two numerators of at most 194 bits each), so 13 words (416 bits) are enough. Sums,
 * differences and products modulo 2^(32 MPW) are then the exact values whenever those fit, which
 * the bound guarantees: no signs to track, one carry loop each. */
#define MPW 13

typedef struct {
    uint32_t w[MPW];
} mp_t;

/* a = the n-word integer v, signed (two's complement, extended by its top bit) or unsigned. */
static RS_NOINLINE void mp_set(mp_t *a, const uint32_t *v, uint32_t n, int sgn)
{
    uint32_t ext = sgn != 0 && (v[n - 1u] >> 31) != 0u ? 0xFFFFFFFFu : 0u;
    for (uint32_t i = 0; i < MPW; i++) {
        a->w[i] = i < n ? v[i] : ext;
    }
}

static void mp_u64(mp_t *a, uint64_t v)
{
    const uint32_t t[2] = {(uint32_t)v, (uint32_t)(v >> 32)};
    mp_set(a, t, 2u, 0);
}

static void mp_u96(mp_t *a, const tg8a_u96_t *v)
{
    mp_set(a, v->w, 3u, 0);
}

static void mp_s96(mp_t *a, const tg8a_u96_t *v)
{
    mp_set(a, v->w, 3u, 1);
}

static int mp_is_zero(const mp_t *a)
{
    uint32_t any = 0u;
    for (uint32_t i = 0; i < MPW; i++) {
        any |= a->w[i];
    }
    return any == 0u;
}

/* r = a + (negate_b ? -b : b), with -b = ~b + 1; r may be a or b (each word is read before it is
 * written). */
static void mp_add(mp_t *r, const mp_t *a, const mp_t *b, int negate_b)
{
    uint32_t inv = negate_b != 0 ? 0xFFFFFFFFu : 0u;
    uint64_t c = inv & 1u;
    for (uint32_t i = 0; i < MPW; i++) {
        c += (uint64_t)a->w[i] + (b->w[i] ^ inv);
        r->w[i] = (uint32_t)c;
        c >>= 32;
    }
}

/* r = a * b modulo 2^(32 MPW) (the operands' sizes guarantee the product fits, so that is the
 * signed product); r may alias neither input. */
static void mp_mul(mp_t *r, const mp_t *a, const mp_t *b)
{
    const uint32_t zero = 0u;
    mp_set(r, &zero, 1u, 0);
    for (uint32_t i = 0; i < MPW; i++) {
        uint64_t c = 0u;
        for (uint32_t j = 0; i + j < MPW; j++) {
            c += (uint64_t)a->w[i] * b->w[j] + r->w[i + j];
            r->w[i + j] = (uint32_t)c;
            c >>= 32;
        }
    }
}

/* The value in 64-bit extended precision (rounded to odd: exact up to 64 significant bits), from
 * its magnitude and sign. */
static RS_NOINLINE void mp_ext(tg8a_ext_t *r, const mp_t *a)
{
    uint32_t m[MPW];
    uint32_t neg = a->w[MPW - 1u] >> 31;
    uint64_t c = neg; /* |a| = a, or ~a + 1 */
    for (uint32_t i = 0; i < MPW; i++) {
        c += a->w[i] ^ (0u - neg);
        m[i] = (uint32_t)c;
        c >>= 32;
    }
    tg8a_ext_words(r, m, MPW, neg);
}

/* r = num / den of exact integers, one rounding to odd (den nonzero). */
static void mp_ratio(tg8a_ext_t *r, const mp_t *num, const mp_t *den)
{
    tg8a_ext_t d;
    mp_ext(r, num);
    mp_ext(&d, den);
    tg8a_ext_div(r, r, &d);
}

/* Exact moments of one group of differences: n, S1 (signed), S2. */
typedef struct {
    mp_t n, s1, s2;
} moments_t;

/* m from a count, a signed sum and a sum of squares (a group's; the main sums' temperature). */
static RS_NOINLINE void moments_at(moments_t *m, uint64_t n, const tg8a_u96_t *s1,
                                   const tg8a_u96_t *s2)
{
    mp_u64(&m->n, n);
    mp_s96(&m->s1, s1);
    mp_u96(&m->s2, s2);
}

static void moments_of(moments_t *m, const tg8a_rs_rsum_t *g)
{
    moments_at(m, g->n, &g->sr, &g->srr);
}

/* The read-outs see the open partial as if it had been flushed (they take a const state): these
 * add it to copies of the wide sums, exactly (the room for it was checked when it opened). */
static RS_NOINLINE void rsum_copy(tg8a_rs_rsum_t *o, const tg8a_rs_rsum_t *g)
{
    copy_bytes(o, g, sizeof *o);
}

static void rsum_plus_part(tg8a_rs_rsum_t *o, const tg8a_rs_rsum_t *g, const tg8a_rs_t *s)
{
    rsum_copy(o, g);
#if RS_NOPART
    (void)s; /* no partial sums */
#else
    rsum_add_part(o, part_n(s), s);
#endif
}

/* The partial's bin as an index into bin[] (-1 below, NBIN above), when a partial is open. */
static int part_bin(const tg8a_rs_t *s)
{
    return part_n(s) != 0u ? (int)flag_field(s, F_CUR_SHIFT) - 1 : -2;
}

#if !RS_NOPART
/* (a struct assignment may become a memcpy call in a freestanding build) */
static void u96_copy(tg8a_u96_t *d, const tg8a_u96_t *s)
{
    copy_bytes(d, s, sizeof *d);
}

/* The temperature sums with the open partial, as if it had been flushed. */
static RS_NOINLINE void temp_sums(const tg8a_rs_t *s, tg8a_u96_t *st, tg8a_u96_t *stt, tg8a_u96_t *srt)
{
    u96_copy(st, &s->st);
    s96_add64_fast(st, s->p_st);
    u96_copy(stt, &s->stt);
    u96_add_fast(stt, s->p_stt);
    u96_copy(srt, &s->srt);
    s96_add64_fast(srt, s->p_srt);
}
#endif

/* The under- and overflow counts with the open partial. */
static void under_over(const tg8a_rs_t *s, uint64_t *under, uint64_t *over)
{
    int pb = part_bin(s);
    *under = s->n_under + (pb == -1 ? part_n(s) : 0u);
    *over = s->n_over + (pb == NBIN ? part_n(s) : 0u);
}

/* Moments of the paired rate sums and of the temperature sums with the partial, and the exact
 * product sum if srt is not NULL. Out of line, so that its copies are not in the frame of the
 * read-out's deepest path. */
static RS_NOINLINE void main_moments(const tg8a_rs_t *s, moments_t *p, moments_t *t, mp_t *srt)
{
#if RS_NOPART /* no partial sums: straight from the state */
    moments_of(p, &s->pr);
    moments_at(t, s->pr.n, &s->st, &s->stt);
    if (srt != NULL) {
        mp_s96(srt, &s->srt);
    }
#else
    tg8a_rs_rsum_t g;
    rsum_plus_part(&g, &s->pr, s);
    moments_of(p, &g);
    mp_u64(&t->n, g.n);
    tg8a_u96_t st, stt, rt;
    temp_sums(s, &st, &stt, &rt);
    mp_s96(&t->s1, &st);
    mp_u96(&t->s2, &stt);
    if (srt != NULL) {
        mp_s96(srt, &rt);
    }
#endif
}

/* num = n * S2 - S1^2 of m, exact (>= 0 by Cauchy-Schwarz). */
static void var_num(mp_t *num, const moments_t *m)
{
    mp_t a, b;
    mp_mul(&a, &m->n, &m->s2);
    mp_mul(&b, &m->s1, &m->s1);
    mp_add(num, &a, &b, 1);
}

/* The quantity of a statistic: the rate (its scale and offset cfg.scale, cfg.offset, reference
 * r0) or the temperature (cfg.temp_scale, cfg.temp_offset, t0); Q_BIN is the rate of one bin,
 * whose statistic has no extremes. Each takes two arguments where the read-outs had four. */
enum { Q_RATE = 0, Q_TEMP = 1, Q_BIN = 2 };

/* The scale (k = 0) or the offset (k = 1) of quantity q (Q_BIN: the rate's): the two pairs are
 * adjacent in the configuration, so the field is found by its place, from the struct's start. */
static const double *cfg_unit(const tg8a_rs_cfg_t *c, uint32_t q, uint32_t k)
{
    return (const double *)(const void *)((const unsigned char *)c +
                                          ((q & 1u) * 2u + k) * sizeof(double));
}
typedef char rs_cfg_unit_pairs[(offsetof(tg8a_rs_cfg_t, scale) == 0u &&
                                offsetof(tg8a_rs_cfg_t, offset) == sizeof(double) &&
                                offsetof(tg8a_rs_cfg_t, temp_scale) == 2u * sizeof(double) &&
                                offsetof(tg8a_rs_cfg_t, temp_offset) == 3u * sizeof(double))
                                   ? 1
                                   : -1];

/* A read-out value scale * x + offset (x in counts): out of range when it is not finite, or when
 * it is 0 or subnormal although it should not be. Without an offset that is when x is nonzero;
 * with one, a computed 0 may be an exact cancellation of the two terms, so only a subnormal result
 * counts as an underflow there. */
static int affine_ok(double v, int x_nonzero, const double *offset)
{
    return tg8a_in_range(v, tg8a_is_zero(*offset) ? x_nonzero : !tg8a_is_zero(v));
}

/* x = (ref + S1 / n) scale + offset of quantity q with moments m: the mean in counts as
 * (ref n + S1) / n from the exact integers and one division in extended precision (tg8a_ext.h),
 * then in units, left unrounded; returns whether the mean in counts is nonzero. */
static int mean_units(tg8a_ext_t *x, const tg8a_rs_t *s, uint32_t q, const moments_t *m)
{
    mp_t r, rn;
    const uint32_t rw = (uint32_t)((q & 1u) != 0u ? s->t0 : s->r0);
    mp_set(&r, &rw, 1u, 1);
    mp_mul(&rn, &r, &m->n);
    mp_add(&r, &rn, &m->s1, 0);
    mp_ratio(x, &r, &m->n);
    int nz = x->m != 0u;
    ext_affine(x, cfg_unit(&s->cfg, q, 0u), cfg_unit(&s->cfg, q, 1u), 0);
    return nz;
}

/* *o = v scale + offset (an extreme of quantity q), as the double expression computes it;
 * returns whether it is in range. */
static int extreme(double *o, int32_t v, const tg8a_rs_cfg_t *c, uint32_t q)
{
    tg8a_ext_t x;
    const double *offset = cfg_unit(c, q, 1u);
    tg8a_ext_i64(&x, v);
    ext_affine(&x, cfg_unit(c, q, 0u), offset, 1);
    *o = tg8a_ext_to_double(&x);
    return affine_ok(*o, v != 0, offset);
}

/* sqrt(num / d) k, rounded once; d is overwritten. */
static double sqrt_ratio(const mp_t *num, tg8a_ext_t *d, const tg8a_ext_t *k)
{
    tg8a_ext_t x;
    mp_ext(&x, num);
    tg8a_ext_div(&x, &x, d);
    tg8a_ext_sqrt(&x, &x);
    tg8a_ext_mul(&x, &x, k);
    return tg8a_ext_to_double(&x);
}

/* A statistic without a value. */
static RS_NOINLINE void stat_clear(tg8a_rs_stat_t *o)
{
    o->mean = 0.0;
    o->std = tg8a_nan();
    o->min = 0.0;
    o->max = 0.0;
}

/* The fit without a value. */
static RS_NOINLINE void fit_clear(tg8a_rs_result_t *out)
{
    out->slope = 0.0;
    out->intercept = 0.0;
    out->r2 = 0.0;
    out->slope_se = 0.0;
}

/* Fills a statistic of quantity q from exact moments of differences from its reference
 * (counts); its scale and offset map counts to physical units, its extremes are the state's (0
 * for Q_BIN). Mean and std are formed from the exact integers in extended precision and rounded
 * once (within 0.5 ulp + 2^-60 relative of the exact value). */
static void fill_stat(tg8a_rs_stat_t *o, const moments_t *m, const tg8a_rs_t *s, uint32_t q)
{
    const tg8a_rs_cfg_t *c = &s->cfg;
    int32_t vmin = 0, vmax = 0;
    if (q == Q_RATE) {
        vmin = s->rmin;
        vmax = rate_max(s);
    } else if (q == Q_TEMP) {
        vmin = s->tmin;
        vmax = s->tmax;
    }
    stat_clear(o);
    if (mp_is_zero(&m->n)) {
        o->status = TG8A_E_NODATA;
        return;
    }
    o->status = TG8A_OK;
    tg8a_ext_t x, d, k;
    int nz = mean_units(&x, s, q, m);
    o->mean = tg8a_ext_to_double(&x);
    /* each 0 or 1: all three evaluated, no branches */
    int ok = affine_ok(o->mean, nz, cfg_unit(c, q, 1u)) & extreme(&o->min, vmin, c, q) &
             extreme(&o->max, vmax, c, q);
    mp_ext(&d, &m->n);
    if (d.e > -63) { /* n >= 2: std = sqrt((n S2 - S1^2) / (n (n - 1))) scale */
        mp_t num;
        var_num(&num, m);
        tg8a_ext_u64(&k, 1u);
        tg8a_ext_sub(&k, &d, &k);
        tg8a_ext_mul(&d, &d, &k);
        tg8a_ext_double(&k, *cfg_unit(c, q, 0u));
        o->std = sqrt_ratio(&num, &d, &k);
        ok = ok && tg8a_in_range(o->std, !mp_is_zero(&num));
    }
    if (!ok) {
        o->status = TG8A_E_RANGE;
        stat_clear(o);
    }
}

/* The bias-temperature least squares, from exact numerators (see the file comment), each result
 * formed in extended precision from them and rounded once. */
static RS_NOINLINE void fill_fit(const tg8a_rs_t *s, tg8a_rs_result_t *out)
{
    const tg8a_rs_cfg_t *c = &s->cfg;
    moments_t p, t;
    mp_t srt;
    main_moments(s, &p, &t, &srt);
    uint64_t npr = s->pr.n + part_n(s);
    out->n_pairs = npr;
    fit_clear(out);
    out->fit_status = TG8A_E_NODATA;
    if (npr >= 3u) {
        /* A = n Stt - St^2, B = n Srr - Sr^2, C = n Srt - Sr St, all exact */
        mp_t a, b, cc, w1, w2; /* w1, w2: scratch (the read-out's frame is the stack's peak) */
        var_num(&a, &t); /* (t.n is p.n: the paired samples) */
        var_num(&b, &p);
        mp_mul(&w1, &p.n, &srt);
        mp_mul(&w2, &p.s1, &t.s1);
        mp_add(&cc, &w1, &w2, 1);
        if (!mp_is_zero(&a)) {
            tg8a_ext_t ae, x, k, slope, mr, mt;
            mp_ext(&ae, &a);
            tg8a_ext_double(&k, c->scale);
            tg8a_ext_double(&x, c->temp_scale);
            tg8a_ext_div(&k, &k, &x); /* counts/count -> units/deg C */
            mp_ratio(&slope, &cc, &a);
            tg8a_ext_mul(&slope, &slope, &k);
            out->slope = tg8a_ext_to_double(&slope);
            /* intercept = mean rate - slope mean temperature, in units */
            (void)mean_units(&mr, s, Q_RATE, &p);
            (void)mean_units(&mt, s, Q_TEMP, &t);
            tg8a_ext_mul(&mt, &mt, &slope);
            tg8a_ext_sub(&mr, &mr, &mt);
            out->intercept = tg8a_ext_to_double(&mr);
            /* r^2 = C^2 / (A B), the exact ratio rounded once (1 when B = 0: a constant rate
             * lies on the line); w1 = A B, w2 = C^2 */
            mp_mul(&w1, &a, &b);
            mp_mul(&w2, &cc, &cc);
            out->r2 = 1.0;
            if (!mp_is_zero(&b)) {
                mp_ratio(&x, &w2, &w1);
                out->r2 = tg8a_ext_to_double(&x);
            }
            /* w1 = residual numerator A B - C^2 >= 0, exact; slope_se = sqrt(w1 / A^2 /
             * (n - 2)) k */
            mp_add(&w1, &w1, &w2, 1);
            tg8a_ext_u64(&x, npr - 2u);
            tg8a_ext_mul(&x, &x, &ae);
            tg8a_ext_mul(&x, &x, &ae);
            out->slope_se = sqrt_ratio(&w1, &x, &k);
            out->fit_status = TG8A_OK;
            /* the slope and its error are exactly zero only with a zero numerator; the
             * intercept is a difference, so only a subnormal one is an underflow */
            if (!tg8a_in_range(out->slope, !mp_is_zero(&cc)) ||
                !tg8a_in_range(out->intercept, mr.m != 0u) ||
                !tg8a_in_range(out->slope_se, !mp_is_zero(&w1))) {
                fit_clear(out);
                out->fit_status = TG8A_E_RANGE;
            }
        }
    }
}

/* Rate (both groups summed exactly) and temperature statistics. */
static RS_NOINLINE void fill_rate_temp(const tg8a_rs_t *s, tg8a_rs_result_t *out)
{
    /* rate: both groups together, summed exactly */
    moments_t p, q, t;
    main_moments(s, &p, &t, NULL);
    uint64_t npr = s->pr.n + part_n(s);
    moments_of(&q, &s->ro);
    mp_add(&q.n, &p.n, &q.n, 0);
    mp_add(&q.s1, &p.s1, &q.s1, 0);
    mp_add(&q.s2, &p.s2, &q.s2, 0);
    out->rate.n = npr + s->ro.n; /* both below 2^64 - 1 by the overflow check; see below */
    if (npr > UINT64_MAX - s->ro.n) {
        out->rate.n = UINT64_MAX;
    }
    fill_stat(&out->rate, &q, s, Q_RATE);

    /* temperature: the paired samples */
    out->temp.n = npr;
    fill_stat(&out->temp, &t, s, Q_TEMP);
}

/* One value's status into the read-out's: a value out of range has no value at all and wins over
 * everything; a frozen state turns a value that has one (TG8A_OK) into TG8A_E_OVERFLOW. */
static RS_NOINLINE tg8a_status_t merge_status(tg8a_status_t *st, int frozen, tg8a_status_t ret)
{
    if (*st == TG8A_E_RANGE) {
        return TG8A_E_RANGE;
    }
    if (frozen && *st == TG8A_OK) {
        *st = TG8A_E_OVERFLOW;
    }
    return ret;
}

tg8a_status_t tg8a_rs_get(const tg8a_rs_t *s, tg8a_rs_result_t *out)
{
    RS_ENTRY(s, out != NULL);
    int frozen = (s->flags & F_FROZEN) != 0u;
    fill_rate_temp(s, out);
    out->n_invalid = s->n_invalid;
    fill_fit(s, out);
    /* (a statistic is TG8A_OK exactly when it has samples and is in range) */
    tg8a_status_t ret = frozen ? TG8A_E_OVERFLOW : out->rate.n == 0u ? TG8A_E_NODATA : TG8A_OK;
    ret = merge_status(&out->rate.status, frozen, ret);
    ret = merge_status(&out->temp.status, frozen, ret);
    return merge_status(&out->fit_status, frozen, ret);
}

tg8a_status_t tg8a_rs_get_bins(const tg8a_rs_t *s, tg8a_rs_bins_t *out)
{
    RS_ENTRY(s, out != NULL);
    tg8a_status_t st = TG8A_OK;
    int pb = part_bin(s);
    tg8a_ext_t e0;
    edge_temp(&e0, &s->cfg, 0u);
    double lo = tg8a_ext_to_double(&e0); /* each bin's upper edge is the next one's lower */
    for (uint32_t b = 0; b < NBIN; b++) {
        tg8a_rs_bin_result_t *o = &out->bin[b];
        tg8a_rs_rsum_t pg;
        const tg8a_rs_rsum_t *g = &s->bin[b].s;
        if ((int)b == pb) {
            rsum_plus_part(&pg, g, s);
            g = &pg;
        }
        tg8a_ext_t e;
        edge_temp(&e, &s->cfg, b + 1u);
        o->lo = lo;
        o->hi = tg8a_ext_to_double(&e);
        lo = o->hi;
        o->n = g->n;
        moments_t m;
        moments_of(&m, g);
        tg8a_rs_stat_t tmp;
        fill_stat(&tmp, &m, s, Q_BIN);
        o->mean = tmp.mean;
        o->std = tmp.std;
        o->status = tmp.status;
        /* a frozen bin still has a value (it froze when a sample did not fit) */
        int fz = bin_is_frozen(s, b) != 0;
        st = merge_status(&o->status, fz, fz && st == TG8A_OK ? TG8A_E_OVERFLOW : st);
    }
    under_over(s, &out->n_under, &out->n_over);
    return st;
}

/* The paired group and the main sums after it, one run of bytes in the state and in
 * tg8a_rs_raw_t (likewise n_invalid, n_under, n_over). */
#define RAW_MAIN_BYTES (offsetof(tg8a_rs_t, srt) + sizeof(tg8a_u96_t) - offsetof(tg8a_rs_t, pr))
typedef char rs_raw_runs_match[(offsetof(tg8a_rs_raw_t, srt) + sizeof(tg8a_u96_t) -
                                        offsetof(tg8a_rs_raw_t, paired) ==
                                    RAW_MAIN_BYTES &&
                                offsetof(tg8a_rs_raw_t, st) - offsetof(tg8a_rs_raw_t, paired) ==
                                    offsetof(tg8a_rs_t, st) - offsetof(tg8a_rs_t, pr) &&
                                offsetof(tg8a_rs_raw_t, stt) == offsetof(tg8a_rs_raw_t, st) +
                                    sizeof(tg8a_u96_t) &&
                                offsetof(tg8a_rs_raw_t, srt) == offsetof(tg8a_rs_raw_t, stt) +
                                    sizeof(tg8a_u96_t) &&
                                offsetof(tg8a_rs_raw_t, n_under) ==
                                    offsetof(tg8a_rs_raw_t, n_invalid) + sizeof(uint64_t) &&
                                offsetof(tg8a_rs_raw_t, n_over) ==
                                    offsetof(tg8a_rs_raw_t, n_under) + sizeof(uint64_t) &&
                                offsetof(tg8a_rs_t, n_under) ==
                                    offsetof(tg8a_rs_t, n_invalid) + sizeof(uint64_t) &&
                                offsetof(tg8a_rs_t, n_over) ==
                                    offsetof(tg8a_rs_t, n_under) + sizeof(uint64_t))
                                   ? 1
                                   : -1];

tg8a_status_t tg8a_rs_raw(const tg8a_rs_t *s, tg8a_rs_raw_t *out)
{
    RS_ENTRY(s, out != NULL);
    out->r0 = s->r0;
    out->t0 = s->t0;
    out->have_r0 = (s->flags & F_R0) != 0u;
    out->have_t0 = (s->flags & F_T0) != 0u;
#if RS_NOPART
    /* no partial sums: the paired group with the main sums, and the three counts, are one run
     * of bytes in both structs */
    copy_bytes(&out->paired, &s->pr, RAW_MAIN_BYTES);
    copy_bytes(&out->n_invalid, &s->n_invalid, 3u * sizeof s->n_invalid);
#else
    /* with the open partial, as if it had been flushed */
    rsum_plus_part(&out->paired, &s->pr, s);
    temp_sums(s, &out->st, &out->stt, &out->srt);
    out->n_invalid = s->n_invalid;
    under_over(s, &out->n_under, &out->n_over);
#endif
    rsum_copy(&out->rate_only, &s->ro);
    out->rmin = s->rmin;
    out->rmax = rate_max(s);
    out->tmin = s->tmin;
    out->tmax = s->tmax;
    out->frozen = (s->flags & F_FROZEN) != 0u;
    return TG8A_OK;
}

tg8a_status_t tg8a_rs_raw_bin(const tg8a_rs_t *s, uint32_t b, tg8a_rs_rsum_t *out)
{
    RS_ENTRY(s, out != NULL);
    if (b >= NBIN) {
        return TG8A_E_ARG;
    }
    const tg8a_rs_rsum_t *g = &s->bin[b].s;
    if (part_bin(s) == (int)b) {
        rsum_plus_part(out, g, s);
    } else {
        rsum_copy(out, g);
    }
    return bin_is_frozen(s, b) ? TG8A_E_OVERFLOW : TG8A_OK;
}
