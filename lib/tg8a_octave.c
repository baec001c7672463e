/* Octave Allan/Hadamard cascade; the contract and the algorithm are described in tg8a_octave.h. */
#include "tg8a_octave.h"

#include "tg8a_ext.h"
#include "tg8a_math.h"
#include "tg8a_quant.h"

#define OCT_MAGIC 0x7438A0C7u

/* The per-sample path is a handful of small functions. Built for speed (-O2), they are forced
 * inline and the every-sample levels are unrolled; built for size (-Os), the compiler decides and
 * the code stays compact (target/report.txt has both). The path itself exists once (add_sample),
 * shared by the single-sample, block and float entry points. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define HOT_INLINE inline __attribute__((always_inline))
#define OCT_UNROLL 1
#else
#define HOT_INLINE inline
#define OCT_UNROLL 0
#endif
#if defined(__GNUC__)
#define NO_INLINE __attribute__((noinline))
#define ALWAYS_INLINE __attribute__((always_inline))
#else
#define NO_INLINE
#define ALWAYS_INLINE
#endif
/* The sample path (add_sample): inlined into each entry point for speed, one copy for size. */
#if OCT_UNROLL
#define SAMPLE_INLINE HOT_INLINE
#else
#define SAMPLE_INLINE NO_INLINE
#endif
/* The checked path: out of line when built for speed (it keeps add_sample's fast path small),
 * inlined into its one caller when built for size (one frame less on the sample path's stack). */
#if OCT_UNROLL
#define CHECKED_INLINE NO_INLINE
#else
#define CHECKED_INLINE inline ALWAYS_INLINE
#endif
/* The fast paths (the fast interval of the low levels, fast_arm, and the block runs over it):
 * left out of the size-first build (TG8A_OPT_SMALL), where every sample takes the checked path
 * (level_step, whose unchecked terms for a level without big sums stay at level 1: a 32-bit
 * square instead of a 96-bit checked add, at little code; level 2 checks every term, see
 * OCT_TINY). They do the same additions in the same order, so every sum is the same either way. */
#define OCT_FAST (!TG8A_OPT_SMALL)
/* Level 2 of TG8A_OPT_SMALL, smallest code with speed second: every term of every level goes
 * through one checked add (no unchecked small-term path, no careful bits), and one loop walks the
 * levels of a sample and of the deferred chain (levels, below). Same sums, same state layout. */
#define OCT_TINY (TG8A_OPT_SMALL >= 2)
#define LOG2P TG8A_OCT_LOG2P
#define NP TG8A_OCT_PHASES
#define NLEV TG8A_OCT_LEVELS

/* The size macro is what users reserve memory with: it must match the struct (C99 has no
 * static_assert, so a negative array size stops the build instead). */
typedef char tg8a_oct_size_check[(sizeof(tg8a_oct_t) == TG8A_OCT_STATE_BYTES) ? 1 : -1];
/* A firmware may also size a pool in an #if, so the macro must stay a preprocessor constant
 * (no casts, no sizeof). */
#if TG8A_OCT_STATE_BYTES == 0
#error "TG8A_OCT_STATE_BYTES is zero"
#endif

/* frozen[] has one word per stored accumulator, in the order of tg8a_oct_level_t. */
static uint32_t fslot(tg8a_oct_estimator_t est)
{
    switch (est) {
#if TG8A_OCT_PHASES > 1
    case TG8A_EST_AVAR:
        return 1u;
#endif
#if TG8A_OCT_HADAMARD
    case TG8A_EST_HVAR_P:
        return 1u + (TG8A_OCT_PHASES > 1);
#if TG8A_OCT_PHASES > 1
    case TG8A_EST_HVAR:
        return 3u;
#endif
#endif
#if TG8A_OCT_HAAR
    case TG8A_EST_HAAR:
        return TG8A_OCT_NACC - 1u;
#endif
    default:
        return 0u; /* TG8A_EST_AVAR_P */
    }
}

/* The accumulators of a level as bits of their frozen[] slots (fslot: the fields of
 * tg8a_oct_level_t in that order, bit 0 avar_p). */
#define SLOT_AVAR (TG8A_OCT_PHASES > 1 ? 1u << 1 : 0u)
#define SLOT_HVAR_P (TG8A_OCT_HADAMARD ? 1u << (1u + (TG8A_OCT_PHASES > 1)) : 0u)
#define SLOT_HVAR (TG8A_OCT_HADAMARD && TG8A_OCT_PHASES > 1 ? 1u << 3 : 0u)
#define SLOT_HAAR (TG8A_OCT_HAAR ? 1u << (TG8A_OCT_NACC - 1u) : 0u)

static inline void acc_clear(tg8a_oct_acc_t *a)
{
    a->sum.w[0] = 0u;
    a->sum.w[1] = 0u;
    a->sum.w[2] = 0u;
    a->n = 0u;
}

/* The checked path: adds d^2 unless the estimator is frozen; on overflow of the sum or the count
 * the accumulator keeps its last exact value and the level is marked frozen for that estimator. */
/* Always inlined, also built for size: its frame on top of level_step's was what took the
 * sample path's stack past 256 B at -Os, P = 4 (128 B more flash). Size-first (TG8A_OPT_SMALL)
 * it is inlined into one place, one copy for every term: acc_term at level 1, levels at 2. */
static inline ALWAYS_INLINE void acc_add(tg8a_oct_t *s, tg8a_oct_acc_t *a, uint32_t slot,
                                         uint32_t level, int64_t d)
{
    uint32_t bit = (uint32_t)1u << level;
    uint32_t *fz = &s->frozen[slot]; /* fslot() of the estimator */
    if ((*fz & bit) != 0u) {
        return;
    }
    if (a->n == UINT32_MAX || !tg8a_u96_add_square(&a->sum, tg8a_abs64(d))) {
        *fz |= bit;
        return;
    }
    a->n++;
}

/* The fast path, for a level whose careful bit is clear and a difference that fits in int32.
 * Nothing can overflow there, so nothing is checked: while a level has only had terms below 2^31
 * in magnitude, its sums are below n * 2^62 < 2^94 (n < 2^32 is guaranteed by the careful bits
 * being set for every level before n_valid reaches 2^32 - 1), and this term adds less than 2^62.
 * One 32x32 multiply and a 96-bit add of its 64-bit result. */
static HOT_INLINE void acc_fast(tg8a_oct_acc_t *a, int32_t d)
{
    /* all four words in, all four out: lets the compiler use paired loads and stores */
    uint32_t w0 = a->sum.w[0], w1 = a->sum.w[1], w2 = a->sum.w[2], n = a->n;
    uint64_t sq;
#if defined(__ARM_ARCH_6M__)
    /* ARMv6-M has no 32x32->64 multiply (a libgcc call); |d| <= 46340 squares within 32 bits */
    if ((uint32_t)d + 46340u <= 92680u) {
        sq = (uint32_t)(d * d);
    } else {
        sq = (uint64_t)((int64_t)d * d);
    }
#else
    sq = (uint64_t)((int64_t)d * d);
#endif
    uint64_t sum = (((uint64_t)w1 << 32) | w0) + sq;
    uint32_t new_w1 = (uint32_t)(sum >> 32);
    /* The square is below 2^62, so the low 64 bits carried out exactly when their high word
     * wrapped below its old value: a 32-bit test. */
    w2 += (uint32_t)(new_w1 < w1);
    a->sum.w[0] = (uint32_t)sum;
    a->sum.w[1] = new_w1;
    a->sum.w[2] = w2;
    a->n = n + 1u;
}

#if !OCT_TINY
/* One term of a level. Size-first (TG8A_OPT_SMALL): one out-of-line function for every term,
 * with its arguments in registers (none on the stack in level_step's frame, which is on the
 * sample path). The estimator's frozen slot and the level follow from the accumulator's place
 * in lv[] (the fields of tg8a_oct_level_t are in the order of frozen[]), and the unchecked add is
 * the one when the level's careful bit is clear: level_terms sets it first unless the terms are
 * small, and nothing else sets it between (one call per level and sample; the count trigger
 * comes before). The fast build writes its unchecked terms out in level_step and comes here
 * for the checked ones only (inlined). */
#if TG8A_OPT_SMALL
static NO_INLINE void acc_term(tg8a_oct_t *s, tg8a_oct_acc_t *a, int64_t d)
{
    uint32_t i = (uint32_t)((const char *)a - (const char *)s->lv) / (uint32_t)sizeof(*a);
    uint32_t level = i / TG8A_OCT_NACC;
    if (((s->careful >> level) & 1u) == 0u) {
        acc_fast(a, (int32_t)d);
        return;
    }
    acc_add(s, a, i % TG8A_OCT_NACC, level, d);
}
#endif

static inline ALWAYS_INLINE void level_term(tg8a_oct_t *s, tg8a_oct_acc_t *a,
                                            tg8a_oct_estimator_t est, uint32_t level, int64_t d)
{
#if TG8A_OPT_SMALL
    (void)est;
    (void)level;
    acc_term(s, a, d);
#else
    acc_add(s, a, fslot(est), level, d);
#endif
}
#endif /* !OCT_TINY */

/* int64 -> int32 test on the two halves: true iff the high word is the low word's sign extension
 * (cheaper than the two 64-bit comparisons GCC makes of the obvious form on 32-bit cores). */
static HOT_INLINE int fits_int32(int64_t v)
{
    uint64_t u = (uint64_t)v;
    return (uint32_t)((uint32_t)(u >> 32) + ((uint32_t)u >> 31)) == 0u;
}

/* Two's complement reinterpretations written so that C99 defines them (GCC compiles them to
 * nothing): the level-0 slot packs a sample and a counter into one 64-bit word (see below). */
static HOT_INLINE int32_t s32_of_u32(uint32_t u)
{
    return u <= (uint32_t)INT32_MAX ? (int32_t)u : -(int32_t)(~u) - 1;
}

static HOT_INLINE int64_t s64_of_u64(uint64_t u)
{
    return u <= (uint64_t)INT64_MAX ? (int64_t)u : -(int64_t)(~u) - 1;
}

/* Level 0's history slot blk[0] holds the last sample (a level-0 block sum is one int32 sample)
 * in its low word and the fast path's word (see FAST_TOP) in its high word: one 64-bit load
 * gives the fast path both, and the state keeps its size. The word is the fast interval's
 * down-counter while it runs (1 .. 2^31 - 1), 0 when one has just run out, and CLEAN_FLAG plus
 * the number of samples since the last one outside the fast range (capped) otherwise. */
#define CLEAN_FLAG 0x80000000u
/* The fast levels 0 .. FAST_TOP, the fast range [-2^FAST_R, 2^FAST_R) and the clean run that
 * proves their history slots bounded (see FAST_TOP below). */
#define OCT_MIN(a, b) ((a) < (b) ? (a) : (b))
#define FAST_TOP OCT_MIN(LOG2P > 5 ? LOG2P : OCT_MIN(LOG2P + 4, 5), NLEV - 1)
/* R + FAST_TOP <= 26: the Hadamard terms of the top fast level are then <= 2^28, their squares
 * <= 2^56, so a fast interval is only refused while a sum's low 64 bits are within 2^56 of a
 * carry (1/256 of the time between carries) */
#define FAST_R (FAST_TOP <= 3 ? 23u : 26u - (uint32_t)FAST_TOP)
#define FAST_LIM ((uint32_t)1u << FAST_R)
/* at most this many samples per interval (any bound works; a longer one arms less often) */
#define FAST_MAX 65536u
/* every history slot of a fast level depends on the last 3 2^FAST_TOP samples at most */
#define CLEAN_OK (3u << FAST_TOP)
static HOT_INLINE int32_t lvl0_last(const tg8a_oct_t *s)
{
    return s32_of_u32((uint32_t)(uint64_t)s->blk[0]);
}

static HOT_INLINE uint32_t lvl0_word(const tg8a_oct_t *s)
{
    return (uint32_t)((uint64_t)s->blk[0] >> 32);
}

static HOT_INLINE void lvl0_set(tg8a_oct_t *s, int32_t last, uint32_t left)
{
    s->blk[0] = s64_of_u64(((uint64_t)left << 32) | (uint32_t)last);
}

/* First history entry of level k: levels below log2(P) hold 2^k entries, the others P. */
static HOT_INLINE uint32_t hist_off(uint32_t k)
{
    return k <= LOG2P ? ((uint32_t)1u << k) - 1u : (uint32_t)NP - 1u + (k - LOG2P) * (uint32_t)NP;
}

/* The terms of level k at segment position c, a point of the level: a is the Allan term (valid,
 * fill >= 2m), h the Hadamard term (valid when fill >= 3m). aligned: c is a multiple of m (a
 * point of the non-overlapped estimators; at level 0 those are the P-phase ones, see storage_of());
 * pair: c is a multiple of 2m (the Haar estimator's points). */
#if !OCT_TINY
/* The checked path of one level's terms: a big term (it could bring a sum near 2^96), a frozen
 * estimator, or a count near 2^32. Out of line: it is rare, and keeping it out of the loop
 * leaves the registers to the common case. Size-first (TG8A_OPT_SMALL) every level update comes
 * here, with fast set when the terms are small and the level is not careful (see acc_term): the
 * fast build's unchecked adds, one copy for all the terms. */
static void level_terms(tg8a_oct_t *s, uint32_t k, int64_t a, int64_t h, int hada, int aligned,
                        int pair, int fast)
{
    tg8a_oct_level_t *lv = &s->lv[k];
    if (!fast) {
        s->careful |= (uint32_t)1u << k; /* from now on this level takes this path */
    }
    level_term(s, &lv->avar_p, TG8A_EST_AVAR_P, k, a);
#if TG8A_OCT_PHASES > 1
    if (aligned) {
        level_term(s, &lv->avar, TG8A_EST_AVAR, k, a);
    }
#else
    (void)aligned;
#endif
#if TG8A_OCT_HAAR
    if (pair) {
        level_term(s, &lv->haar, TG8A_EST_HAAR, k, a);
    }
#else
    (void)pair;
#endif
#if TG8A_OCT_HADAMARD
    if (hada) {
        level_term(s, &lv->hvar_p, TG8A_EST_HVAR_P, k, h);
#if TG8A_OCT_PHASES > 1
        if (aligned) {
            level_term(s, &lv->hvar, TG8A_EST_HVAR, k, h);
        }
#endif
    }
#else
    (void)h;
    (void)hada;
#endif
}

#if !TG8A_OPT_SMALL
/* (the fast build's checked path: its unchecked terms are written out in level_step) */
static void level_terms_checked(tg8a_oct_t *s, uint32_t k, int64_t a, int64_t h, int hada,
                                int aligned, int pair)
{
    level_terms(s, k, a, h, hada, aligned, pair, 0);
}
#endif
#endif /* !OCT_TINY */

/* The state check of every entry point: returns TG8A_E_NULL or TG8A_E_STATE from the caller.
 * Size-first (TG8A_OPT_SMALL), one out-of-line copy (tg8a_oct__check, a leaf: no stack on the
 * sample path) instead of one per entry point; else the two tests in place. */
#if TG8A_OPT_SMALL
static NO_INLINE tg8a_status_t state_check(const tg8a_oct_t *s)
{
    return tg8a_oct__check(s);
}
#define RETURN_IF_BAD_STATE(s) TG8A__RETURN_IF_ERR(state_check(s))
#else
/* (the two tests in place: the shared inline check lays out tg8a_oct_add's entry less well, 1.5
 * instructions more per sample at P = 4 on the M4F) */
#define RETURN_IF_BAD_STATE(s)                                                                 \
    do {                                                                                       \
        if ((s) == NULL) {                                                                     \
            return TG8A_E_NULL;                                                                \
        }                                                                                      \
        if ((s)->magic != OCT_MAGIC) {                                                         \
            return TG8A_E_STATE;                                                               \
        }                                                                                      \
    } while (0)
#endif

tg8a_status_t tg8a_oct_reset(tg8a_oct_t *s)
{
    RETURN_IF_BAD_STATE(s);
    s->seg_pos = 0u;
    s->n_valid = 0u;
#if OCT_TINY
    s->n_invalid = 0u;
    s->n_segments = 0u;
    /* Level 2 of TG8A_OPT_SMALL: everything from careful to the end of the struct (the sums,
     * histories and the chain; integers only, whose zero is all bits zero) byte by byte, the
     * smallest loop (character writes may alias any object; no libc memset) */
    for (unsigned char *p = (unsigned char *)&s->careful; p != (unsigned char *)(s + 1); p++) {
        *p = 0u;
    }
#else
    s->careful = 0u;
    s->pend = 0u;
    s->pend_b = 0;
    s->n_invalid = 0u;
    s->n_segments = 0u;
    for (uint32_t e = 0; e < (TG8A_OCT_NACC + 1u) / 2u * 2u; e++) {
        s->frozen[e] = 0u;
    }
    /* Explicit loops (not memset or struct assignment): a freestanding build must not call libc.
     * The accumulators one after the other: lv[] is NLEV * NACC of them, without padding (the
     * size check above), reached from the array's bytes as acc_term does. */
    for (uint32_t i = 0; i < NLEV * TG8A_OCT_NACC; i++) {
        acc_clear((tg8a_oct_acc_t *)(void *)((char *)s->lv + i * sizeof(tg8a_oct_acc_t)));
    }
    for (uint32_t i = 0; i < TG8A_OCT_HIST; i++) {
        s->blk[i] = 0;
#if TG8A_OCT_HADAMARD
        s->dif[i] = 0;
#endif
    }
    lvl0_set(s, 0, CLEAN_FLAG); /* no clean run yet */
#endif
    return TG8A_OK;
}

tg8a_status_t tg8a_oct_init(tg8a_oct_t *s, const tg8a_oct_cfg_t *cfg)
{
    if (s == NULL) {
        return TG8A_E_NULL;
    }
    tg8a_oct_cfg_t c;
    c.scale = 1.0;
    c.tau0 = 1.0;
    c.sat_low = 0;
    c.sat_high = 0;
    if (cfg != NULL) {
        /* bit tests (tg8a_math.h): a zero is the default, anything else must be finite and
         * positive (NaN is not) */
        if (!tg8a_cfg_positive(&c.scale, cfg->scale) || !tg8a_cfg_positive(&c.tau0, cfg->tau0)) {
            return TG8A_E_ARG;
        }
        c.sat_low = cfg->sat_low;
        c.sat_high = cfg->sat_high;
    }
    s->cfg.scale = c.scale;
    s->cfg.tau0 = c.tau0;
    s->cfg.sat_low = c.sat_low;
    s->cfg.sat_high = c.sat_high;
    /* The float front-end multiplies by 1/scale in float: a scale whose inverse is no normal
     * float (below 2^-126 or above FLT_MAX, e.g. 1e-200 or 1e300 units per count) would turn
     * every value into Inf or 0 counts, so that front-end is disabled (0 marks it) rather than
     * silently wrong; the integer front-ends work at any scale. The double 1/scale (the IEEE
     * quotient, tg8a_ext.h) is compared by its bits: positive doubles order as their bits, and
     * FLT_MIN = 2^-126, FLT_MAX = (2 - 2^-23) 2^127 are these patterns. */
    tg8a_ext_t one, sc;
    tg8a_ext_u64(&one, 1u);
    tg8a_ext_double(&sc, c.scale);
    tg8a_ext_div(&one, &one, &sc);
    union {
        double d;
        uint64_t u;
    } ib; /* union punning: C99's way to read a double's bits (see tg8a_math.c) */
    ib.d = tg8a_ext_to_double(&one);
    tg8a_ext_double(&one, ib.d); /* what a float cast of that double rounds */
    s->inv_scale_f = (ib.u >= 0x3810000000000000u && ib.u <= 0x47EFFFFFE0000000u)
                         ? tg8a_ext_to_float(&one)
                         : 0.0f;
    s->magic = OCT_MAGIC;
    return tg8a_oct_reset(s);
}

/* A deferred chain stays pending across the end of a segment: it is complete in itself (its
 * position, level and block sum) and touches only levels the new segment reaches after 2^5 P
 * samples, long after it is done. */
static inline void close_segment(tg8a_oct_t *s)
{
    s->seg_pos = 0u;
#if !OCT_TINY
    lvl0_set(s, lvl0_last(s), CLEAN_FLAG); /* the fast path needs a running segment */
#endif
}

/* (level 2 of TG8A_OPT_SMALL: one copy for its three callers) */
#if OCT_TINY
static NO_INLINE tg8a_status_t reject(tg8a_oct_t *s)
#else
static inline tg8a_status_t reject(tg8a_oct_t *s)
#endif
{
    s->n_invalid++;
    close_segment(s);
    return TG8A_REJECTED;
}

#if !OCT_TINY
/* Level k at segment position c, one of its points: idx is the history slot of that point
 * (holding the level's values one block back, c - m), blocks the whole blocks of the level in the
 * segment (saturated), careful bit 0 the level's careful bit. *b is the level's block sum ending
 * at c on entry and the next level's on return: B_{k+1}(c) = B_k(c) + B_k(c - m). Every value is
 * a sum of at most 2^29 int32 samples, so it fits in int64 and every difference is exact. */
static HOT_INLINE void level_step(tg8a_oct_t *s, uint32_t k, uint32_t idx, uint32_t blocks,
                                  uint32_t c, uint32_t careful, int64_t *b)
{
    int64_t bk = *b;
    int64_t b_back;
    if (k == 0u) {
        /* a sample that comes here stops the fast path until fast_arm starts it again; it
         * counts the clean run (a word below CLEAN_FLAG: a fast interval, all in range) */
        b_back = lvl0_last(s);
        uint32_t clean = 0u;
#if OCT_FAST
        uint32_t w = lvl0_word(s);
        if ((uint32_t)bk + FAST_LIM < 2u * FAST_LIM) {
            clean = w >= CLEAN_FLAG ? w - CLEAN_FLAG : CLEAN_OK;
            clean += clean < CLEAN_OK;
        }
#endif
        lvl0_set(s, (int32_t)bk, CLEAN_FLAG | clean);
    } else {
        b_back = s->blk[idx];
        s->blk[idx] = bk;
    }
    *b = bk + b_back;
    if (blocks < 2u) {
        return;
    }
    int64_t a = bk - b_back;
#if TG8A_OCT_HADAMARD
    int hada = blocks >= 3u;
    int64_t h = a - s->dif[idx];
    s->dif[idx] = a;
#else
    int hada = 0;
    int64_t h = 0;
#endif
    uint32_t m = (uint32_t)1u << k;
#if TG8A_OCT_PHASES > 1
    /* a block boundary counted from the segment start: a point of the non-overlapped estimators
     * (at level 0 those are the P-phase ones, see storage_of()) */
    int aligned = k > 0u && (c & (m - 1u)) == 0u;
#else
    int aligned = 0;
#endif
#if TG8A_OCT_HAAR
    int pair = (c & (2u * m - 1u)) == 0u; /* the end of a pair of blocks */
#else
    int pair = 0;
#endif
    (void)m;
    (void)c;
#if TG8A_OPT_SMALL
    int fast = (careful & 1u) == 0u && fits_int32(a) && (!TG8A_OCT_HADAMARD || fits_int32(h));
    /* size-first: the unchecked and the checked terms through one function (acc_term) */
    level_terms(s, k, a, h, hada, aligned, pair, fast);
#else
    if ((careful & 1u) == 0u && fits_int32(a) && (!TG8A_OCT_HADAMARD || fits_int32(h))) {
        tg8a_oct_level_t *lv = &s->lv[k];
        acc_fast(&lv->avar_p, (int32_t)a);
#if TG8A_OCT_PHASES > 1
        if (aligned) {
            acc_fast(&lv->avar, (int32_t)a);
        }
#endif
#if TG8A_OCT_HAAR
        if (pair) {
            acc_fast(&lv->haar, (int32_t)a);
        }
#endif
#if TG8A_OCT_HADAMARD
        if (hada) {
            acc_fast(&lv->hvar_p, (int32_t)h);
#if TG8A_OCT_PHASES > 1
            if (aligned) {
                acc_fast(&lv->hvar, (int32_t)h);
            }
#endif
        }
#endif
    } else {
        level_terms_checked(s, k, a, h, hada, aligned, pair);
    }
#endif
}

/* Built for size, level_step is one function, called from three places with four arguments (a
 * fifth would go on the stack, in each caller's frame on the sample path): the level and its slot
 * in one word (the level in the low 5 bits, as in pend), the blocks and the careful bit worked
 * out here from k and c as the callers do. Not on ARMv6-M (eight low registers): there the
 * function's larger frame and the unpacking cost more instructions than the stack arguments
 * (Cortex-M0+ -Os, the dearest of 2^20 samples: 70 more at P = 1, 12 at P = 4), and the sample
 * path's stack budget is the M4F's. */
#if !OCT_UNROLL && !defined(__ARM_ARCH_6M__)
#define LEVEL_STEP4 1
#else
#define LEVEL_STEP4 0
#endif
#if LEVEL_STEP4
#define K_IDX_SHIFT 5u
static NO_INLINE void level_step4(tg8a_oct_t *s, uint32_t k_idx, uint32_t c, int64_t *b)
{
    uint32_t k = k_idx & ((1u << K_IDX_SHIFT) - 1u);
    level_step(s, k, k_idx >> K_IDX_SHIFT, c >> k, c, s->careful >> k, b);
}
#endif

/* Level k's step for the sample at c (see level_step; careful: s->careful >> k). */
static inline ALWAYS_INLINE void level_at(tg8a_oct_t *s, uint32_t k, uint32_t idx, uint32_t c,
                                          uint32_t careful, int64_t *b)
{
#if LEVEL_STEP4
    (void)careful;
    level_step4(s, k | idx << K_IDX_SHIFT, c, b);
#else
    level_step(s, k, idx, c >> k, c, careful, b);
#endif
}
#endif /* !OCT_TINY */

/* Levels 0..log2(P) (at most the last level) have a point at every sample. */
#define SHARED_TOP ((LOG2P < NLEV) ? (uint32_t)LOG2P : NLEV - 1u)
/* The deferred levels: from DEFER = log2(P) + 5 up, a chain of level updates is left to the
 * following samples, one level per sample (pend_step). Why one pending chain is enough: a chain
 * reaches DEFER only at segment positions that are multiples of 2^(DEFER - log2 P) = 32, so two
 * chains that reach it are at least 32 valid samples apart (within a segment by the schedule,
 * across segments because a new segment reaches DEFER only after 2^DEFER samples), while a chain
 * has at most NLEV - DEFER <= 25 deferred levels and every valid sample does one of them. And why
 * deferring is exact: the deferred updates touch only levels >= DEFER, which no sample's own
 * chain touches (it stops below DEFER), and a level's next point comes 32 or more samples later,
 * after the chain is done; so every level sees its points in order with the same values. The
 * position c of a pending chain is a point of level DEFER, a multiple of 32: its low 5 bits hold
 * the level. The worst sample then does levels 0 .. log2(P) + 4 and one deferred level. */
#define DEFER ((uint32_t)TG8A_OCT_DEFER_LEVEL)
#define PEND_LEVEL_MASK 31u

#if NLEV > TG8A_OCT_DEFER_LEVEL && TG8A_OPT_SMALL
#if OCT_TINY
static NO_INLINE void levels(tg8a_oct_t *s, uint32_t c, int64_t b, uint32_t k0);
#define upper_levels levels /* (level 2: the one walk of every level) */
#else
static NO_INLINE void upper_levels(tg8a_oct_t *s, uint32_t c, int64_t b, uint32_t k0);
#endif

/* One level of the pending chain: its update, and the chain moves on or ends. Size-first
 * (TG8A_OPT_SMALL), upper_levels does both: it updates its first level k0 without deferring it,
 * defers the next one if the position is a point of it, and stops otherwise (one copy of the
 * level walk instead of two; inline, the call is the one frame). */
static inline tg8a_status_t pend_step(tg8a_oct_t *s, uint32_t careful)
{
    uint32_t k = s->pend & PEND_LEVEL_MASK;
    uint32_t c = s->pend & ~PEND_LEVEL_MASK;
    (void)careful; /* (upper_levels reads s->careful, the value every caller passes) */
    s->pend = 0u;
    upper_levels(s, c, s->pend_b, k);
    return TG8A_OK;
}
#elif NLEV > TG8A_OCT_DEFER_LEVEL
/* One level of the pending chain: its update, and the chain moves on or ends. */
static NO_INLINE tg8a_status_t pend_step(tg8a_oct_t *s, uint32_t careful)
{
    uint32_t k = s->pend & PEND_LEVEL_MASK;
    uint32_t c = s->pend & ~PEND_LEVEL_MASK;
    int64_t b = s->pend_b;
    uint32_t shift = k - LOG2P;
    level_at(s, k, hist_off(k) + ((c >> shift) & (NP - 1u)), c, careful >> k, &b);
    k++;
    if (k < NLEV && (c & (((uint32_t)1u << (k - LOG2P)) - 1u)) == 0u && (c >> k) != 0u) {
        s->pend = c | k;
        s->pend_b = b;
    } else {
        s->pend = 0u;
    }
    return TG8A_OK;
}
#endif

/* The fast path of the low levels 0 .. FAST_TOP (those with a point at every sample, and up to
 * level 5 the next few). In the steady state (the segment long enough that every one of these
 * levels has all its terms, no big term seen, the samples small) nothing there can overflow, so
 * none of it is checked per sample: a down-counter (lvl0_word) says for how many more samples
 * that is proven, and each of those samples only checks its own range. The proof, made by
 * fast_arm at the end of a checked sample c:
 *   - the last CLEAN_OK = 3 2^FAST_TOP samples of the segment were in [-2^R, 2^R) (R = FAST_R;
 *     the clean run counted in lvl0_word), and every history slot of a fast level depends on
 *     those only (a slot of level k holds a block sum or an Allan term ending at most
 *     2^(k - log2 P) - 1 samples back and spanning at most 2^(k+1) samples), so its block sums
 *     are <= 2^(R+k) and its Allan terms <= 2^(R+k+1); with a new sample in that range, block
 *     sums stay <= 2^(R+k), Allan terms <= 2^(R+k+1) and Hadamard terms <= 2^(R+k+2) <= 2^28 at
 *     every fast level (R + FAST_TOP <= 26), which fit int32, and the slots they leave keep
 *     the bounds (induction);
 *   - the low 64 bits of each fast accumulator have room for the squares the next `left`
 *     samples can bring (level k has a point every 2^s samples, s = max(0, k - log2 P), so at
 *     most (left >> s) + 1 of them; room = (2^64 - 1 - low) >> bits of the term), so there is no
 *     carry into the third word;
 *   - the careful bits of the fast levels are clear (no frozen or big-sum accumulator), and
 *     n_valid stays below 2^32 - 1 for `left` more samples, so the careful trigger and every
 *     term count (each <= n_valid) cannot fire or overflow inside the interval;
 *   - c >= CLEAN_OK (the clean run lies in the segment), so every point of a fast level has its
 *     Allan and Hadamard terms.
 * A sample out of range, a segment end (close_segment) or the end of the interval sends the
 * sample through the checked path, whose level-0 step zeroes the counter; fast_arm runs again at
 * the next odd position (one doing no level above log2 P, so arming adds nothing to the worst
 * sample). The fast path does exactly the additions of the checked path in the same order, so
 * every sum is the same. FAST_TOP stays below DEFER (those levels are the deferred chain's). */

/* d^2 for |d| <= 2^30 */
static HOT_INLINE uint64_t sq32(int32_t d)
{
#if defined(__ARM_ARCH_6M__)
    if ((uint32_t)d + 46340u <= 92680u) { /* ARMv6-M: a 32-bit square, no libgcc call */
        return (uint32_t)(d * d);
    }
#endif
    return (uint64_t)((int64_t)d * d);
}

static HOT_INLINE uint64_t acc_low(const tg8a_oct_acc_t *a)
{
    return ((uint64_t)a->sum.w[1] << 32) | a->sum.w[0];
}

static HOT_INLINE void acc_set_low(tg8a_oct_acc_t *a, uint64_t lo)
{
    a->sum.w[0] = (uint32_t)lo;
    a->sum.w[1] = (uint32_t)(lo >> 32);
}

/* the square of d, |d| <= 2^30, into the low 64 bits of a, which have room (see fast_arm); the
 * term count too if count (the block loop counts a run's terms at its end, fast_counts) */
static HOT_INLINE void acc_nc(tg8a_oct_acc_t *a, int32_t d, int count)
{
    acc_set_low(a, acc_low(a) + sq32(d));
    if (count) {
        a->n++;
    }
}

/* The largest counter that leaves room in a for the squares, at most 2^bits each, of a level with
 * a point every 2^step samples; at most left. */
static HOT_INLINE uint32_t room(const tg8a_oct_acc_t *a, uint32_t bits, uint32_t step,
                               uint32_t left)
{
    /* squares that fit in 2^64 - 1 - low, counted from the high word alone (a lower bound;
     * bits >= 2 (FAST_R + 1) >= 38, so one 32-bit shift) */
    uint32_t r = ~a->sum.w[1] >> (bits - 32u);
    if (r == 0u) {
        return 0u;
    }
    uint64_t t = (uint64_t)(r - 1u) << step; /* (left >> step) + 1 <= r squares */
    return t < left ? (uint32_t)t : left;
}

/* The proof of the fast path's interval after sample c (see FAST_TOP): starts one if the state
 * allows. Bounded work: a few tests per accumulator of the fast levels. */
#if OCT_FAST
static NO_INLINE void fast_arm(tg8a_oct_t *s)
{
    uint32_t left = FAST_MAX;
    uint32_t nv = (uint32_t)s->n_valid;
    /* careful clear at the fast levels implies n_valid < 2^32 - 1 (the trigger sets them all);
     * the clean run is at most the segment position, so it also says c >= CLEAN_OK */
    if ((s->careful & ((2u << FAST_TOP) - 1u)) != 0u || lvl0_word(s) != (CLEAN_FLAG | CLEAN_OK)) {
        return;
    }
    if (UINT32_MAX - 1u - nv < left) {
        left = UINT32_MAX - 1u - nv;
    }
#if OCT_UNROLL && defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 9
#endif
    for (uint32_t k = 0; k <= (uint32_t)FAST_TOP; k++) {
        uint32_t bits_a = 2u * (FAST_R + k + 1u);
        uint32_t step = k > LOG2P ? k - LOG2P : 0u;
        const tg8a_oct_level_t *lv = &s->lv[k];
        left = room(&lv->avar_p, bits_a, step, left);
#if TG8A_OCT_PHASES > 1
        left = room(&lv->avar, bits_a, step, left);
#endif
#if TG8A_OCT_HAAR
        left = room(&lv->haar, bits_a, step, left);
#endif
#if TG8A_OCT_HADAMARD
        left = room(&lv->hvar_p, bits_a + 2u, step, left);
#if TG8A_OCT_PHASES > 1
        left = room(&lv->hvar, bits_a + 2u, step, left);
#endif
#endif
    }
    /* an odd count from an odd position: the interval ends at an even one, so the checked sample
     * after it is odd, does no level above log2 P and opens the next interval at once */
    left -= (left & 1u) ^ 1u;
    if (left - 1u < CLEAN_FLAG - 1u) {
        lvl0_set(s, lvl0_last(s), left);
    }
}
#endif

/* A valid sample's segment position, counted on (a new segment counted at its first sample).
 * Past 2^31 samples the low 31 bits count on (the schedule needs the low TG8A_OCT_LEVELS + 1 bits
 * only) and the top bit stays set, so c >> k, the blocks of level k so far, stays >= 2^(31 - k):
 * the same decisions (< 2, >= 3) as the exact count. */
static HOT_INLINE uint32_t seg_advance(tg8a_oct_t *s)
{
    uint32_t c = s->seg_pos;
    if (c == 0u && s->n_segments != UINT32_MAX) {
        s->n_segments++;
    }
    c = (c + 1u) | (c & 0x80000000u);
    s->seg_pos = c;
    return c;
}

#if !OCT_TINY
/* The checked levels from k0 up for sample c, whose block sum at level k0 is b (all k0 > log2
 * P). Level k > log2(P) has a point every 2^(k - log2 P) samples: the loop stops at the first
 * level for which c is not a point or the segment is shorter than a block, which bounds the
 * average work (levels above have neither); from DEFER on the chain is deferred. */
static NO_INLINE void upper_levels(tg8a_oct_t *s, uint32_t c, int64_t b, uint32_t k0)
{
    uint32_t careful = s->careful;
    for (uint32_t k = k0; k < NLEV; k++) {
        uint32_t shift = k - LOG2P;
        if ((c & (((uint32_t)1u << shift) - 1u)) != 0u || (c >> k) == 0u) {
            break;
        }
#if NLEV > TG8A_OCT_DEFER_LEVEL
        if (k >= DEFER && (!TG8A_OPT_SMALL || k != k0)) { /* (size-first: pend_step's k0) */
            /* no chain is pending here: the one before had 32 or more samples for its at most
             * 25 levels (see DEFER) */
            s->pend = c | k;
            s->pend_b = b;
            break;
        }
#endif
        level_at(s, k, hist_off(k) + ((c >> shift) & (NP - 1u)), c, careful >> k, &b);
    }
}

/* The checked path of a sample: every level up to log2 P with every check. Returns 1 when the
 * levels above have work (the caller runs upper_levels with *b: a sibling frame, not a nested
 * one, which keeps the sample path's stack), else 0. */
static CHECKED_INLINE int add_checked(tg8a_oct_t *s, int32_t v, int64_t *bp)
{
    uint32_t c = seg_advance(s);
    /* Before any term count can reach 2^32 - 1 every level goes to the checked path. */
    if ((uint32_t)(++s->n_valid) == UINT32_MAX) {
        s->careful = UINT32_MAX;
    }
    uint32_t careful = s->careful;

    /* b carries the block sum ending at c up the cascade (see level_step). Levels 0..log2(P)
     * have a point at every sample: a loop with a constant trip count, unrolled so that their
     * slot masks and offsets are constants. */
    int64_t b = v;
#if OCT_UNROLL && defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 9
#endif
    for (uint32_t k = 0; k <= SHARED_TOP; k++) {
        if ((c >> k) == 0u) {
            return 0;
        }
        level_at(s, k, hist_off(k) + (c & ((1u << k) - 1u)), c, careful >> k, &b);
    }
    if ((c & 1u) != 0u) {
#if OCT_FAST
        fast_arm(s); /* an odd position has no level above log2 P */
#endif
        return 0;
    }
    *bp = b;
    return NLEV > SHARED_TOP + 1u;
}
#endif /* !OCT_TINY */

/* The fast path's levels 1 .. FAST_TOP for sample c (inside a proven interval), whose block sum
 * at level 1 is b. Returns 1 when c is a point of the checked level FAST_TOP + 1 (the caller then
 * runs upper_levels with *up, a sibling frame), else 0. parity: FAST_EVEN when c is known to be
 * even (a point of level log2 P + 1, whose test is then left out), FAST_ODD when known to be odd
 * (a point of none above log2 P), else 0. */
#define FAST_EVEN 1
#define FAST_ODD 2
static HOT_INLINE int fast_up(tg8a_oct_t *s, uint32_t c, int32_t b, int64_t *up, int count,
                              int parity)
{
#if OCT_UNROLL && defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 8
#endif
    for (uint32_t k = 1u; k <= (uint32_t)FAST_TOP; k++) {
        uint32_t idx;
        if (k > LOG2P) {
            uint32_t shift = k - LOG2P;
            int known = parity == FAST_EVEN && shift == 1u;
            if (parity == FAST_ODD || (!known && (c & (((uint32_t)1u << shift) - 1u)) != 0u)) {
                return 0; /* not a point of this level, nor of any above */
            }
            idx = hist_off(k) + ((c >> shift) & (NP - 1u));
        } else {
            idx = hist_off(k) + (c & ((1u << k) - 1u));
        }
        int32_t back = (int32_t)s->blk[idx];
        s->blk[idx] = b;
        int32_t ak = b - back;
        tg8a_oct_level_t *lv = &s->lv[k];
        acc_nc(&lv->avar_p, ak, count);
#if TG8A_OCT_PHASES > 1
        int aligned = (c & ((1u << k) - 1u)) == 0u;
        if (aligned) {
            acc_nc(&lv->avar, ak, count);
        }
#endif
#if TG8A_OCT_HAAR
        if ((c & ((2u << k) - 1u)) == 0u) {
            acc_nc(&lv->haar, ak, count);
        }
#endif
#if TG8A_OCT_HADAMARD
        int32_t hk = ak - (int32_t)s->dif[idx];
        s->dif[idx] = ak;
        acc_nc(&lv->hvar_p, hk, count);
#if TG8A_OCT_PHASES > 1
        if (aligned) {
            acc_nc(&lv->hvar, hk, count);
        }
#endif
#endif
        b += back;
    }
#if FAST_TOP + 1 < NLEV
    /* FAST_TOP >= log2 P here: level FAST_TOP + 1 has a point every 2^(FAST_TOP + 1 - log2 P) */
    *up = b;
    return (c & ((2u << (FAST_TOP - LOG2P)) - 1u)) == 0u;
#else
    (void)up;
    return 0;
#endif
}

/* One level of the pending chain, after the sample's own levels: every entry point calls it after
 * add_sample, not from inside, so that the sample path's stack is the larger of the two frames,
 * not their sum. The order does not matter: it touches only levels >= DEFER, and a chain this
 * sample started is the pending one only if the one before was done (see DEFER). Not in the
 * sample that started the chain (it did its own levels 0 .. DEFER - 1 already, the most any
 * sample does); the chain then has 31 samples for its at most 25 levels. Its position is a
 * multiple of 32 >= 2^DEFER, so it equals the segment position c only in that sample. */
static HOT_INLINE void pend_after(tg8a_oct_t *s, uint32_t c)
{
#if NLEV > TG8A_OCT_DEFER_LEVEL
    if (s->pend != 0u && (s->pend & ~31u) != c) {
        (void)pend_step(s, s->careful);
    }
#else
    (void)s;
    (void)c;
#endif
}

/* The entry points' step of the chain after add_sample; level 2 of TG8A_OPT_SMALL makes it at
 * the end of add_sample instead (one copy; the same sibling call under add_sample's frame). */
#if OCT_TINY
#define PEND_AFTER_SAMPLE(s) ((void)0)
#else
#define PEND_AFTER_SAMPLE(s) pend_after((s), (s)->seg_pos)
#endif

#if OCT_TINY
/* Level 2 of TG8A_OPT_SMALL: the levels of sample c from k0 up (0 for a sample, the chain's level
 * for a step of it; b is the block sum ending at c at level k0), every one as level_step and the
 * loops of add_checked and upper_levels do it, in one loop: level k has a point every 2^(k -
 * log2 P) samples (every sample up to log2 P); the walk stops at the first level for which c is
 * not a point or the segment is shorter than a block, and from DEFER on (but k0) defers the
 * chain. Level 0's slot holds the last sample as a plain int64 here (no fast path word). Every
 * term goes through the checked add acc_add, in one place: the accumulators that take it are a
 * mask of frozen[] slots (the fields of tg8a_oct_level_t, in that order), the Hadamard ones the
 * second difference. Unchecked, the terms would be the same sums (acc_fast's proof), so every
 * value is the fast build's. */
static NO_INLINE void levels(tg8a_oct_t *s, uint32_t c, int64_t b, uint32_t k0)
{
    for (uint32_t k = k0; k < NLEV; k++) {
        uint32_t shift = k > LOG2P ? k - LOG2P : 0u;
        uint32_t blocks = c >> k;
        if ((c & (((uint32_t)1u << shift) - 1u)) != 0u || blocks == 0u) {
            break;
        }
#if NLEV > TG8A_OCT_DEFER_LEVEL
        if (k >= DEFER && k != k0) { /* (see DEFER: no chain is pending here) */
            s->pend = c | k;
            s->pend_b = b;
            break;
        }
#endif
        uint32_t m1 = ((uint32_t)1u << k) - 1u;
        /* the slot: 2^k of them below log2 P, P from there up */
        uint32_t idx = hist_off(k) + ((c >> shift) & (NP - 1u) & m1);
        int64_t bk = b;
        int64_t back = s->blk[idx];
        s->blk[idx] = bk;
        b = bk + back;
        if (blocks < 2u) {
            continue; /* (the next level has no block yet: the walk ends there) */
        }
        int64_t a = bk - back, h = 0;
        /* aligned (a point of the non-overlapped estimators, at level 0 the P-phase ones) */
        uint32_t take = 1u | ((k > 0u && (c & m1) == 0u) ? SLOT_AVAR | SLOT_HVAR : 0u);
        take |= (c & (2u * m1 + 1u)) == 0u ? SLOT_HAAR : 0u; /* a pair's end */
#if TG8A_OCT_HADAMARD
        h = a - s->dif[idx];
        s->dif[idx] = a;
        take |= SLOT_HVAR_P;
        if (blocks < 3u) {
            take &= ~(SLOT_HVAR_P | SLOT_HVAR);
        }
#endif
        for (uint32_t slot = 0; take != 0u; slot++, take >>= 1) {
            if ((take & 1u) != 0u) {
                acc_add(s,
                        (tg8a_oct_acc_t *)(void *)((char *)&s->lv[k] +
                                                   slot * sizeof(tg8a_oct_acc_t)),
                        slot, k, ((SLOT_HVAR_P | SLOT_HVAR) >> slot & 1u) != 0u ? h : a);
            }
        }
    }
}

static NO_INLINE tg8a_status_t add_sample(tg8a_oct_t *s, int32_t v)
{
    tg8a_status_t st = TG8A_OK;
    if (s->cfg.sat_low < s->cfg.sat_high && (v <= s->cfg.sat_low || v >= s->cfg.sat_high)) {
        st = reject(s);
    } else {
        uint32_t c = seg_advance(s);
        s->n_valid++;
        levels(s, c, v, 0u);
    }
    pend_after(s, s->seg_pos);
    return st;
}
#else
/* One valid-or-saturated sample: the fast path when its interval allows (see FAST_TOP), else the
 * checked path. Inlined into each entry point at -O2 (it is short); the checked path and the
 * levels above the fast ones exist once. */
static SAMPLE_INLINE tg8a_status_t add_sample(tg8a_oct_t *s, int32_t v)
{
    if (s->cfg.sat_low < s->cfg.sat_high && (v <= s->cfg.sat_low || v >= s->cfg.sat_high)) {
        return reject(s);
    }
    uint32_t left = lvl0_word(s);
    if (!OCT_FAST || left - 1u >= CLEAN_FLAG - 1u || (uint32_t)v + FAST_LIM >= 2u * FAST_LIM) {
        int64_t b;
        if (add_checked(s, v, &b)) {
            upper_levels(s, s->seg_pos, b, SHARED_TOP + 1u);
        }
        return TG8A_OK;
    }
    uint32_t c = s->seg_pos; /* >= 1: close_segment zeroes the counter */
    c = (c + 1u) | (c & 0x80000000u);
    s->seg_pos = c;
    s->n_valid++; /* below 2^32 - 1 inside the interval: no careful trigger */
    int32_t last = lvl0_last(s);
    int32_t a = v - last;
    lvl0_set(s, v, left - 1u);
    acc_nc(&s->lv[0].avar_p, a, 1);
#if TG8A_OCT_HAAR
    if ((c & 1u) == 0u) {
        acc_nc(&s->lv[0].haar, a, 1);
    }
#endif
#if TG8A_OCT_HADAMARD
    int32_t h = a - (int32_t)s->dif[0];
    s->dif[0] = a;
    acc_nc(&s->lv[0].hvar_p, h, 1);
#endif
    int64_t bu;
    if (fast_up(s, c, v + last, &bu, 1, 0)) {
        upper_levels(s, c, bu, FAST_TOP + 1u);
    }
    return TG8A_OK;
}
#endif

/* tg8a_oct__check (tg8a_octave.h) tests the same marker. */
typedef char tg8a_oct_magic_check[(OCT_MAGIC == TG8A_OCT__MAGIC) ? 1 : -1];

tg8a_status_t tg8a_oct_add(tg8a_oct_t *s, int32_t counts)
{
    RETURN_IF_BAD_STATE(s);
    tg8a_status_t st = add_sample(s, counts);
    PEND_AFTER_SAMPLE(s);
    return st;
}

/* One sample of a buffer outside a fast run: out of line, so that the block entry's frame stays
 * small (the sample path's stack is the block entry's plus the deepest of its callees). */
#if OCT_UNROLL
#define ADD_ONE_INLINE NO_INLINE
#else
#define ADD_ONE_INLINE inline /* built for size, add_sample is out of line: no frame of its own */
#endif
static ADD_ONE_INLINE tg8a_status_t add_one(tg8a_oct_t *s, int32_t v)
{
    tg8a_status_t st = add_sample(s, v);
    PEND_AFTER_SAMPLE(s);
    return st;
}

#if OCT_UNROLL && OCT_FAST
/* The term counts of a fast run over the positions (c0, c1]: every one of them was a point of
 * levels 0 and up to log2 P with all terms, and of level k > log2 P when a multiple of 2^(k -
 * log2 P); the aligned estimators take the multiples of 2^k (k >= 1), Haar those of 2^(k+1). */
static HOT_INLINE void fast_counts(tg8a_oct_t *s, uint32_t c0, uint32_t c1)
{
    uint32_t j = c1 - c0;
    s->lv[0].avar_p.n += j;
#if TG8A_OCT_HADAMARD
    s->lv[0].hvar_p.n += j;
#endif
#if OCT_UNROLL && defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 9
#endif
    for (uint32_t k = 0; k <= (uint32_t)FAST_TOP; k++) {
        tg8a_oct_level_t *lv = &s->lv[k];
        (void)lv;
#if TG8A_OCT_HAAR
        lv->haar.n += (c1 >> (k + 1u)) - (c0 >> (k + 1u));
#endif
        if (k == 0u) {
            continue;
        }
        uint32_t step = k > LOG2P ? k - LOG2P : 0u;
        uint32_t np = (c1 >> step) - (c0 >> step);
        lv->avar_p.n += np;
#if TG8A_OCT_HADAMARD
        lv->hvar_p.n += np;
#endif
#if TG8A_OCT_PHASES > 1
        uint32_t na = (c1 >> k) - (c0 >> k);
        lv->avar.n += na;
#if TG8A_OCT_HADAMARD
        lv->hvar.n += na;
#endif
#endif
    }
}

/* Level 0 of a fast run, in locals (see fast_run): the last sample, the last Allan term and the
 * low 64 bits of level 0's sums. */
typedef struct {
    int32_t last;
    int32_t ap;
    uint64_t sa, sh, sp;
} fast_l0_t;

/* Level 0's terms of the sample at position c whose Allan term is a. */
static HOT_INLINE void fast_l0(fast_l0_t *l, int32_t a, uint32_t c)
{
    l->sa += sq32(a);
#if TG8A_OCT_HAAR
    if ((c & 1u) == 0u) {
        l->sp += sq32(a);
    }
#else
    (void)c;
#endif
#if TG8A_OCT_HADAMARD
    l->sh += sq32(a - l->ap);
    l->ap = a;
#endif
}

/* Samples go through fast_run's loop in pairs where runs are long: a run ends at the next point
 * of level FAST_TOP + 1, every 2^(FAST_TOP + 1 - log2 P) samples, 32 at P = 1 and 2. At P = 4 (16)
 * the pairs save about 1 instruction per sample for 1.1 KB more code at -O2, at P >= 16 (4) the
 * samples alone that start and end each run would be most of it. */
#define FAST_PAIRS (FAST_TOP + 1 - LOG2P >= 5)

/* One sample of a fast run alone (see fast_run), at *p: 1 when the run ends with it (levels above
 * FAST_TOP have work) or before it (none left, or out of the range), else 0. parity: of its
 * position, as fast_up's. */
static HOT_INLINE int fast_one(tg8a_oct_t *s, const int32_t **p, const int32_t *end, int32_t lo,
                               uint32_t width, uint32_t *c, fast_l0_t *l, int64_t *b_up,
                               int parity)
{
    if (*p == end || (uint32_t)**p - (uint32_t)lo > width) {
        return 1;
    }
    int32_t v = *(*p)++;
    uint32_t cn = ++*c; /* the caller keeps c + n <= 2^32 - 1, where this is add_checked's rule */
    fast_l0(l, v - l->last, cn);
    int32_t b = v + l->last;
    l->last = v;
    /* levels >= 1 touch neither level 0 nor seg_pos (they are given c) */
    return (LOG2P > 0 || (parity != FAST_ODD && (cn & 1u) == 0u)) &&
           fast_up(s, cn, b, b_up, 0, parity);
}

/* A run of fast samples, counts[0 .. n-1] with n <= the interval left, level 0 in registers:
 * the low 64 bits of level 0's sums stay in locals (no carry can leave them inside the interval,
 * see FAST_TOP) and go back to the state once. Stops before the first sample outside
 * [lo, lo + width] (the fast range, saturation limits included) and after one whose levels above
 * FAST_TOP have work (*up = 1, *b their block sum: the caller runs them, so that this stays a
 * leaf function); returns the samples taken. Nothing here starts or steps the deferred chain
 * (fast_part does). pow2: width + 1 is a power of two (the range test of two samples is then
 * one test of their offsets or-ed). */
static HOT_INLINE size_t fast_run(tg8a_oct_t *s, const int32_t *counts, size_t n, int32_t lo,
                                  uint32_t width, int pow2, int64_t *b_up)
{
    uint32_t c = s->seg_pos;
    tg8a_oct_level_t *lv0 = &s->lv[0];
    fast_l0_t l;
    l.last = lvl0_last(s);
    l.sa = acc_low(&lv0->avar_p);
    l.ap = 0;
    l.sh = 0u;
    l.sp = 0u;
#if TG8A_OCT_HADAMARD
    l.ap = (int32_t)s->dif[0];
    l.sh = acc_low(&lv0->hvar_p);
#endif
#if TG8A_OCT_HAAR
    l.sp = acc_low(&lv0->haar);
#endif
    const int32_t *p = counts, *end = counts + n;
#if FAST_PAIRS
    /* Samples go in pairs from an odd position: the first of a pair (odd) has no level above
     * log2 P (those have points at even positions only), so only the second can end the run,
     * and at P = 1 only the second has levels >= 1. A pair takes the last sample and the last
     * Allan term from the two samples before it in the buffer (loads are cheaper than the
     * registers they would hold), so samples go alone until two are in and the next position is
     * odd; and one goes alone at the end when one is left or a pair's second is out of range.
     * (The ranges of the saturation limits, fast_run_any, take every sample alone: less code.) */
    int up = 0;
    if (!pow2) {
        while (!fast_one(s, &p, end, lo, width, &c, &l, b_up, 0)) {
        }
        goto done;
    }
    while ((c & 1u) != 0u || p - counts < 2) {
        if (fast_one(s, &p, end, lo, width, &c, &l, b_up, 0)) {
            goto done;
        }
    }
    while (end - p >= 2) {
        int32_t v0 = p[0], v1 = p[1];
        if ((((uint32_t)v0 - (uint32_t)lo) | ((uint32_t)v1 - (uint32_t)lo)) > width) {
            break; /* width + 1 is a power of two: the test of both at once */
        }
        l.last = p[-1];
        l.ap = p[-1] - p[-2];
        p += 2;
        fast_l0(&l, v0 - l.last, c + 1u);
        fast_l0(&l, v1 - v0, c + 2u);
#if LOG2P > 0
        /* an odd position: never a point of a level above log2 P (see above) */
        (void)fast_up(s, c + 1u, v0 + l.last, b_up, 0, FAST_ODD);
#endif
        c += 2u;
        if (fast_up(s, c, v1 + v0, b_up, 0, FAST_EVEN)) {
            up = 1;
            break;
        }
    }
    /* the last two samples taken are in the buffer (level 0's locals are not kept over the
     * pairs: fewer live values in their loop) */
    l.last = p[-1];
    l.ap = p[-1] - p[-2];
    if (!up) {
        (void)fast_one(s, &p, end, lo, width, &c, &l, b_up, FAST_ODD); /* nothing above */
    }
done:;
#else
    (void)pow2;
    while (!fast_one(s, &p, end, lo, width, &c, &l, b_up, 0)) {
    }
#endif
    uint32_t j = (uint32_t)(p - counts);
    s->seg_pos = c;
    s->n_valid += j;
    lvl0_set(s, l.last, lvl0_word(s) - j);
    acc_set_low(&lv0->avar_p, l.sa);
#if TG8A_OCT_HADAMARD
    s->dif[0] = l.ap;
    acc_set_low(&lv0->hvar_p, l.sh);
#endif
#if TG8A_OCT_HAAR
    acc_set_low(&lv0->haar, l.sp);
#endif
    fast_counts(s, c - j, c);
    return j;
}

/* fast_run as two leaf functions: the fast range as constants (no saturation check configured,
 * which leaves the loop a register), and any range. */
static NO_INLINE size_t fast_run_std(tg8a_oct_t *s, const int32_t *counts, size_t n,
                                     int64_t *b_up)
{
    return fast_run(s, counts, n, -(int32_t)FAST_LIM, 2u * FAST_LIM - 1u, 1, b_up);
}

static NO_INLINE size_t fast_run_any(tg8a_oct_t *s, const int32_t *counts, size_t n, int32_t lo,
                                     uint32_t width, int64_t *b_up)
{
    return fast_run(s, counts, n, lo, width, 0, b_up);
}

/* One fast run (fast_run), the chain steps of its samples, and the levels above the fast ones of
 * its last sample; returns the samples taken. The steps come after the run's fast levels: they
 * touch only levels >= DEFER, which no sample of the run touches before its last one's upper
 * levels, and a chain pending here was started before the run (only upper levels start one), so
 * each of the j samples steps it once, as one call per sample would, and the order of the work
 * on every level is the same. Out of line for the block entry's frame, as add_one. */
static NO_INLINE size_t fast_part(tg8a_oct_t *s, const int32_t *counts, size_t n)
{
    int64_t b_up = INT64_MIN; /* stays so unless the run ends with upper work */
    if (n > UINT32_MAX - s->seg_pos) {
        n = UINT32_MAX - s->seg_pos; /* 0 at the position's wrap: add_one takes that sample */
    }
    size_t j;
    if (s->cfg.sat_low < s->cfg.sat_high) {
        /* the fast range [lo, lo + width] inside (sat_low, sat_high); an empty one takes none */
        int32_t lo = -(int32_t)FAST_LIM, hi = (int32_t)(FAST_LIM - 1u);
        lo = s->cfg.sat_low >= lo ? s->cfg.sat_low + 1 : lo; /* sat_low < sat_high <= INT32_MAX */
        hi = s->cfg.sat_high <= hi ? s->cfg.sat_high - 1 : hi;
        j = lo <= hi ? fast_run_any(s, counts, n, lo, (uint32_t)hi - (uint32_t)lo, &b_up) : 0u;
    } else {
        j = fast_run_std(s, counts, n, &b_up);
    }
#if NLEV > TG8A_OCT_DEFER_LEVEL
    for (size_t t = 0; t < j && s->pend != 0u; t++) {
        (void)pend_step(s, s->careful);
    }
#endif
    if (b_up != INT64_MIN) {
        upper_levels(s, s->seg_pos, b_up, FAST_TOP + 1u);
    }
    return j;
}
#endif

tg8a_status_t tg8a_oct__add_block(tg8a_oct_t *s, const int32_t *counts, size_t n, tg8a_status_t st)
{
    size_t i = 0;
    /* Built for speed, runs of fast samples go through fast_part; built for size, every sample
     * takes add_sample (the same sums). */
    while (i < n) {
#if OCT_UNROLL && OCT_FAST
        uint32_t left = lvl0_word(s);
        if (left - 1u < CLEAN_FLAG - 1u) {
            size_t j = fast_part(s, counts + i, n - i < left ? n - i : left);
            i += j;
            if (j != 0u) {
                continue;
            }
        }
#endif
        if (add_one(s, counts[i]) != TG8A_OK && st == TG8A_OK) {
            st = TG8A_REJECTED; /* a caller's status other than TG8A_OK wins */
        }
        i++;
    }
    return st;
}

tg8a_status_t tg8a_oct_add_block(tg8a_oct_t *s, const int32_t *counts, size_t n)
{
    /* the checks in place (tg8a_oct__check), not the shared call: it would give this frame the
     * arguments to keep, on the sample path's stack (level 2 of TG8A_OPT_SMALL takes the shared
     * call: 16 B less flash for 12 B more stack on the M4F, still below the running
     * statistics' sample path) */
    if (counts == NULL && n != 0u) {
        return TG8A_E_NULL;
    }
#if OCT_TINY
    RETURN_IF_BAD_STATE(s);
#else
    tg8a_status_t st = tg8a_oct__check(s);
    if (st != TG8A_OK) {
        return st;
    }
#endif
    return tg8a_oct__add_block(s, counts, n, TG8A_OK);
}

tg8a_status_t tg8a_oct_add_f32(tg8a_oct_t *s, float value)
{
    RETURN_IF_BAD_STATE(s);
    if (tg8a_f32_is_zero(s->inv_scale_f)) {
        return TG8A_E_ARG; /* disabled at init: 1/scale is not a normal float */
    }
    int32_t c;
    if (tg8a_quantize_f32(value, s->inv_scale_f, &c) != TG8A_OK) {
        return reject(s);
    }
    tg8a_status_t st = add_sample(s, c);
    PEND_AFTER_SAMPLE(s);
    return st;
}

tg8a_status_t tg8a_oct_add_invalid(tg8a_oct_t *s)
{
    RETURN_IF_BAD_STATE(s);
    (void)reject(s);
    return TG8A_OK;
}

tg8a_status_t tg8a_oct_gap(tg8a_oct_t *s)
{
    RETURN_IF_BAD_STATE(s);
    close_segment(s);
    return TG8A_OK;
}

/* The accumulator behind an estimator. With P == 1, and at level 0 for any P, the non-overlapped
 * estimators take the same points as the P-phase ones (every block boundary is a point), so one
 * accumulator serves both names there and the per-sample path fills only the P-phase one. */
static tg8a_oct_estimator_t storage_of(uint32_t level, tg8a_oct_estimator_t est)
{
    if (TG8A_OCT_PHASES == 1 || level == 0u) {
        if (est == TG8A_EST_AVAR) {
            return TG8A_EST_AVAR_P;
        }
        if (est == TG8A_EST_HVAR) {
            return TG8A_EST_HVAR_P;
        }
    }
    return est;
}

/* The estimators compiled in, one bit each (at any level: storage_of maps the non-overlapped
 * names onto the P-phase accumulators where they coincide). */
#define EST_COMPILED                                                                           \
    ((1u << TG8A_EST_AVAR) | (1u << TG8A_EST_AVAR_P) |                                         \
     (TG8A_OCT_HADAMARD ? (1u << TG8A_EST_HVAR) | (1u << TG8A_EST_HVAR_P) : 0u) |               \
     (TG8A_OCT_HAAR ? 1u << TG8A_EST_HAAR : 0u))

/* What the pending chain will do at a level, computed without changing the state (the read-outs
 * take a const state and must include it). */
typedef struct {
    int64_t bk;      /* the level's block sum ending at c */
    int64_t a, h;    /* its Allan and Hadamard terms (valid with blocks >= 2, >= 3) */
    uint32_t c;      /* the chain's segment position */
    uint32_t blocks; /* blocks of the level in the segment at c */
} pend_view_t;

/* 1 if the pending chain reaches level L (then *v is filled), else 0. Walks the chain's levels
 * below L as pend_step would: B_{j+1}(c) = B_j(c) + B_j(c - 2^j), the latter still in its slot. */
static int pend_at(const tg8a_oct_t *s, uint32_t L, pend_view_t *v)
{
    uint32_t k = s->pend & 31u;
    uint32_t c = s->pend & ~31u; /* 0 iff no chain is pending (else a multiple of 32 >= 32) */
    if (c == 0u || L < k) { /* (L < NLEV: the callers checked it) */
        return 0;
    }
    int64_t b = s->pend_b;
    uint32_t idx;
    for (;; k++) {
        idx = hist_off(k) + ((c >> (k - LOG2P)) & (NP - 1u)); /* the chain's slot at k */
        if (k == L) {
            break;
        }
        b += s->blk[idx];
        uint32_t next = k + 1u;
        if ((c & (((uint32_t)1u << (next - LOG2P)) - 1u)) != 0u || (c >> next) == 0u) {
            return 0;
        }
    }
    v->bk = b;
    v->a = b - s->blk[idx];
#if TG8A_OCT_HADAMARD
    v->h = v->a - s->dif[idx];
#else
    v->h = 0;
#endif
    v->c = c;
    v->blocks = c >> L;
    return 1;
}

/* The accumulator of an estimator at a level as it will be once the pending chain is done
 * (acc_add's rules: a frozen one stays, one that would overflow freezes), and its frozen bit. */
static uint32_t eff_acc(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                        tg8a_oct_acc_t *out)
{
    /* the accumulator from its frozen[] slot, the field of the level (point_args has checked
     * that the estimator is compiled in) */
    tg8a_oct_estimator_t st = storage_of(level, est);
    uint32_t slot = fslot(st);
    const tg8a_oct_acc_t *a =
        (const tg8a_oct_acc_t *)(const void *)((const char *)&s->lv[level] + slot * sizeof(*a));
    uint32_t frozen = (s->frozen[slot] >> level) & 1u;
    out->sum.w[0] = a->sum.w[0];
    out->sum.w[1] = a->sum.w[1];
    out->sum.w[2] = a->sum.w[2];
    out->n = a->n;
    pend_view_t v;
    if (frozen != 0u || !pend_at(s, level, &v) || v.blocks < 2u) {
        return frozen;
    }
    /* the chain's terms at this point as level_terms takes them: the Hadamard ones with three
     * blocks, the non-overlapped ones at block boundaries, Haar at pair ends */
    uint32_t sb = (uint32_t)1u << slot; /* (the fields' bits, see levels) */
    int hada = (sb & (SLOT_HVAR_P | SLOT_HVAR)) != 0u;
    uint32_t m = (uint32_t)1u << level;
    uint32_t mask = (sb & SLOT_HAAR) != 0u                 ? 2u * m - 1u
                    : (sb & (SLOT_AVAR | SLOT_HVAR)) != 0u ? m - 1u
                                                           : 0u;
    if ((v.c & mask) != 0u || (hada && v.blocks < 3u)) {
        return 0u;
    }
    /* a term that would freeze the accumulator leaves the value before it (the add changes
     * nothing then) */
    if (out->n == UINT32_MAX || !tg8a_u96_add_square(&out->sum, tg8a_abs64(hada ? v.h : v.a))) {
        return 1u;
    }
    out->n++;
    return 0u;
}

/* The checks every read-out of one point makes, in this order (out: its output, NULL if any
 * output is). */
static tg8a_status_t point_args(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                                const void *out)
{
    if (out == NULL) {
        return TG8A_E_NULL;
    }
    RETURN_IF_BAD_STATE(s);
    if (level >= NLEV || (unsigned)est > (unsigned)TG8A_EST_HAAR ||
        ((EST_COMPILED >> (unsigned)est) & 1u) == 0u) {
        return TG8A_E_ARG;
    }
    return TG8A_OK;
}

/* point_args, then the accumulator as eff_acc gives it: TG8A_OK or TG8A_E_OVERFLOW (frozen) with
 * *acc filled, else point_args' error. */
static tg8a_status_t read_acc(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                              const void *out, tg8a_oct_acc_t *acc)
{
    tg8a_status_t st = point_args(s, level, est, out);
    if (st == TG8A_OK && eff_acc(s, level, est, acc) != 0u) {
        st = TG8A_E_OVERFLOW;
    }
    return st;
}

tg8a_status_t tg8a_oct_raw(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                           tg8a_u96_t *sum, uint32_t *n_terms)
{
    tg8a_oct_acc_t acc;
    tg8a_status_t st =
        read_acc(s, level, est, n_terms != NULL ? (const void *)sum : NULL, &acc);
    if (st != TG8A_OK && st != TG8A_E_OVERFLOW) {
        return st;
    }
    sum->w[0] = acc.sum.w[0];
    sum->w[1] = acc.sum.w[1];
    sum->w[2] = acc.sum.w[2];
    *n_terms = acc.n;
    return st;
}

/* dev (1 + rel), or dev (1 - rel) with minus, rounded once. */
static double dev_times(const tg8a_ext_t *dev, const tg8a_ext_t *rel, int minus)
{
    tg8a_ext_t v;
    tg8a_ext_u64(&v, 1u);
    if (minus) {
        tg8a_ext_sub(&v, &v, rel);
    } else {
        tg8a_ext_add(&v, &v, rel);
    }
    tg8a_ext_mul(&v, &v, dev);
    return tg8a_ext_to_double(&v);
}

tg8a_status_t tg8a_oct_get(const tg8a_oct_t *s, uint32_t level, tg8a_oct_estimator_t est,
                           tg8a_oct_point_t *out)
{
    tg8a_oct_acc_t a;
    tg8a_status_t st = read_acc(s, level, est, out, &a);
    if (st != TG8A_OK && st != TG8A_E_OVERFLOW) {
        return st;
    }
    tg8a_status_t kept = st; /* TG8A_OK, or TG8A_E_OVERFLOW for a frozen accumulator */
    uint32_t m = (uint32_t)1u << level;
    uint32_t phases = 1u;
    if (est == TG8A_EST_AVAR_P || est == TG8A_EST_HVAR_P) {
        phases = m < NP ? m : NP;
    }
    out->level = level;
    out->m = m;
    tg8a_ext_t t, v, d;
    tg8a_ext_double(&t, s->cfg.tau0);
    t.e += (int32_t)level; /* m tau0 exactly, rounded once (only at the ends of the range) */
    out->tau = tg8a_ext_to_double(&t);
    out->estimator = est;
    out->phases = phases;
    out->n_terms = a.n;
    out->var = 0.0;
    out->dev = 0.0;
    out->ci_lo = 0.0;
    out->ci_hi = 0.0;
    if (st == TG8A_OK) {
        st = TG8A_E_NODATA; /* unless there are terms (below) */
    }
    if (a.n != 0u) {
        /* Allan: sum / (2 m^2 n); Hadamard: sum / (6 m^2 n); in count^2, then times scale^2,
         * in 64-bit extended precision (tg8a_ext.h) and rounded once: within 0.5 ulp + 2^-61
         * relative of the exact value. 2 or 6 times m^2 is below 2^61 with NLEV <= 30. */
        uint32_t hvar = (est == TG8A_EST_HVAR || est == TG8A_EST_HVAR_P);
        tg8a_ext_words(&v, a.sum.w, 3u, 0u);
        /* (2 or 6) n < 2^35 and m^2 a power of two: the divisor is exact as one integer with
         * the exponent raised by 2 level (what the product of the three would give) */
        tg8a_ext_u64(&d, (uint64_t)(hvar != 0u ? 6u : 2u) * a.n);
        d.e += 2 * (int32_t)level;
        tg8a_ext_div(&v, &v, &d);
        tg8a_ext_double(&t, s->cfg.scale);
        tg8a_ext_mul(&v, &v, &t);
        tg8a_ext_mul(&v, &v, &t);
        double var = tg8a_ext_to_double(&v);
        /* The exact value is nonzero iff the sum is, and tau is a power of two times tau0: a
         * value that cannot be a normal double is an error, not an infinity or a flushed 0. */
        st = TG8A_E_RANGE;
        if (tg8a_in_range(var, v.m != 0u) && tg8a_in_range(out->tau, 1)) {
            /* dev = sqrt(var) from the unrounded variance (in d); the interval dev (1 -+ rel)
             * with rel = 1 / sqrt(2 K) = sqrt(phases / (2 n)), K = n / phases (in t); v is
             * scratch */
            out->var = var;
            tg8a_ext_sqrt(&d, &v);
            out->dev = tg8a_ext_to_double(&d);
            tg8a_ext_u64(&t, phases);
            tg8a_ext_u64(&v, 2u * (uint64_t)a.n);
            tg8a_ext_div(&t, &t, &v);
            tg8a_ext_sqrt(&t, &t);
            out->ci_hi = dev_times(&d, &t, 0);
            if (2u * (uint64_t)a.n > phases) { /* rel < 1 */
                out->ci_lo = dev_times(&d, &t, 1);
            }
            st = kept;
        }
    }
    out->status = st;
    return st;
}

tg8a_status_t tg8a_oct_get_all(const tg8a_oct_t *s, tg8a_oct_estimator_t est,
                               tg8a_oct_point_t *out, size_t cap, size_t *n_out)
{
    if (s == NULL || out == NULL || n_out == NULL) {
        return TG8A_E_NULL;
    }
    *n_out = 0u;
    tg8a_status_t st = point_args(s, 0u, est, out);
    if (st != TG8A_OK) {
        return st;
    }
    for (uint32_t k = 0; k < NLEV; k++) {
        /* Each level is read into the next free point (in place: a struct copy could become a
         * memcpy call in a freestanding build), or into a scratch one once cap are written; a
         * level without data (TG8A_E_NODATA: no term, not frozen) is not counted, so its point
         * is overwritten by the next level's. */
        tg8a_oct_point_t spare;
        tg8a_status_t pst = tg8a_oct_get(s, k, est, *n_out < cap ? &out[*n_out] : &spare);
        if (pst == TG8A_E_NODATA) {
            continue;
        }
        if (*n_out == cap) {
            return TG8A_E_SIZE;
        }
        /* a value out of range is worse than a frozen one (which still has a value) */
        if (pst == TG8A_E_RANGE || (pst == TG8A_E_OVERFLOW && st == TG8A_OK)) {
            st = pst;
        }
        (*n_out)++;
    }
    return st;
}

tg8a_status_t tg8a_oct_counts(const tg8a_oct_t *s, tg8a_oct_counts_t *out)
{
    if (out == NULL) {
        return TG8A_E_NULL;
    }
    RETURN_IF_BAD_STATE(s);
    out->n_valid = s->n_valid;
    out->n_invalid = s->n_invalid;
    out->n_segments = s->n_segments;
    return TG8A_OK;
}

tg8a_status_t tg8a_oct_window_mean(const tg8a_oct_t *s, uint32_t level, double *mean,
                                   uint64_t *end_lag)
{
    tg8a_status_t st = point_args(s, level, TG8A_EST_AVAR_P, s); /* that one exists at all */
    if (st != TG8A_OK) {
        return st;
    }
    /* The level's latest point ends the window; the history slot of that point holds its block
     * sum (written there when the segment held at least 2^level samples). */
    uint32_t c = s->seg_pos;
    uint32_t shift = level > LOG2P ? level - LOG2P : 0u; /* points every 2^shift samples */
    uint32_t lag = c & (((uint32_t)1u << shift) - 1u);
    if (c - lag < ((uint32_t)1u << level)) { /* also c == 0 */
        return TG8A_E_NODATA;
    }
    /* the point's slot (2^level slots below log2 P, P from there up) */
    uint32_t idx = ((c - lag) >> shift) & (NP - 1u) & ((1u << level) - 1u);
    /* (level 0's slot holds the last sample in its low word, and as a plain int64 at level 2 of
     * TG8A_OPT_SMALL) */
#if OCT_TINY
    int64_t sum = s->blk[hist_off(level) + idx];
#else
    int64_t sum = level == 0u ? lvl0_last(s) : s->blk[hist_off(level) + idx];
#endif
    pend_view_t pv;
    if (pend_at(s, level, &pv) && pv.c == c - lag) {
        sum = pv.bk; /* that point's update is still pending: its block sum is the chain's */
    }
    /* sum / 2^level * scale, rounded once (the product may leave the double range) */
    tg8a_ext_t x, sc;
    tg8a_ext_i64(&x, sum);
    tg8a_ext_double(&sc, s->cfg.scale);
    tg8a_ext_mul(&x, &x, &sc);
    x.e -= (int32_t)level;
    double v = tg8a_ext_to_double(&x);
    if (!tg8a_in_range(v, sum != 0)) {
        return TG8A_E_RANGE;
    }
    if (mean != NULL) {
        *mean = v;
    }
    if (end_lag != NULL) {
        *end_lag = lag;
    }
    return TG8A_OK;
}
