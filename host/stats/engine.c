/* Exact deviation engine over a spooled record; the algorithm is described in engine.h. */
#include "stats/engine.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

static const char *const stat_names[ENG_NSTATS] = {"adev", "oadev", "mdev", "tdev",
                                                   "hdev", "ohdev", "totdev"};

/* Spools up to this many bytes are mapped and read in place; larger ones are read in chunks
 * (see "reading the counts"). */
#define ENG_MAP_MAX (8u << 20)
/* With the thread count taken from the CPUs (not set by eng_set_threads), work below these stays
 * on the calling thread: a thread's start and join (tens of microseconds, far more under the
 * sanitizers) outweigh a few milliseconds of sweep, and --m all on a short record runs hundreds
 * of such batches. The cost is job_cost's (about a term of the sweep per unit); a record below
 * 2^18 samples identifies its noise on one thread too. The values never depend on either. */
#define ENG_THREAD_MIN_COST ((uint64_t)1 << 24)
#define ENG_THREAD_MIN_SAMPLES ((uint64_t)1 << 18)

/* x86-64: one copy of each kernel for AVX2 (8 terms per instruction) beside the generic one
 * (SSE2, 4), chosen once at load time by the CPU it runs on (GCC's target_clones, an ifunc);
 * the binary still runs on any x86-64. Other machines: the generic build. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define ENG_VEC_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ENG_VEC_CLONES
#endif

/* Largest m any function accepts: 3m and 4m stay far from the uint64 range. */
#define ENG_M_MAX ((uint64_t)1 << 62)

const char *eng_stat_name(eng_stat_t s)
{
    return (unsigned)s < ENG_NSTATS ? stat_names[s] : "?";
}

int eng_stat_parse(const char *name, eng_stat_t *out)
{
    for (unsigned i = 0; i < ENG_NSTATS; i++) {
        if (strcmp(name, stat_names[i]) == 0) {
            *out = (eng_stat_t)i;
            return 0;
        }
    }
    return -1;
}

int eng_open(eng_t *e, const char *tmpdir, double scale, double tau0, char *msg, size_t msglen)
{
    memset(e, 0, sizeof *e);
    e->spool.fd = -1;
    if (!(scale > 0.0) || !isfinite(scale) || !(tau0 > 0.0) || !isfinite(tau0)) {
        snprintf(msg, msglen, "the scale and tau0 must be positive and finite");
        return -1;
    }
    e->scale = scale;
    e->tau0 = tau0;
    long nproc = sysconf(_SC_NPROCESSORS_ONLN);
    eng_set_threads(e, nproc > 0 ? (unsigned)nproc : 1u);
    e->threads_auto = 1;
    e->map_max = ENG_MAP_MAX;
    e->narrow = 1;
    e->wbuf = malloc(ENG_PAGE * sizeof *e->wbuf);
    if (e->wbuf == NULL) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    if (spool_create(&e->spool, tmpdir, msg, msglen) != 0) {
        free(e->wbuf);
        e->wbuf = NULL;
        return -1;
    }
    return 0;
}

static int grow(void **p, size_t *cap, size_t size)
{
    size_t n = *cap ? 2 * *cap : 64;
    void *q = realloc(*p, n * size);
    if (q == NULL) {
        return -1;
    }
    *p = q;
    *cap = n;
    return 0;
}

/* Before a sample: refuses one after the end, opens a segment if none is. 0 or -1. */
static int add_begin(eng_t *e, char *msg, size_t msglen)
{
    if (e->finished) {
        snprintf(msg, msglen, "internal: sample added after the end");
        return -1;
    }
    if (!e->seg_open) {
        if (e->n_seg == e->cap_seg && grow((void **)&e->seg, &e->cap_seg, sizeof *e->seg) != 0) {
            snprintf(msg, msglen, "out of memory (segment list)");
            return -1;
        }
        e->seg[e->n_seg].start = e->total;
        e->seg[e->n_seg].len = 0;
        e->n_seg++;
        e->seg_open = 1;
    }
    return 0;
}

/* The checkpoint of the phase at a page start (e->total % ENG_PAGE == 0). 0 or -1. */
static int add_ckpt(eng_t *e, char *msg, size_t msglen)
{
    if (e->n_ckpt == e->cap_ckpt && grow((void **)&e->ckpt, &e->cap_ckpt, sizeof *e->ckpt) != 0) {
        snprintf(msg, msglen, "out of memory (checkpoints)");
        return -1;
    }
    e->ckpt[e->n_ckpt++] = e->x;
    return 0;
}

/* Narrows n counts to int16 into d in one branch-free loop the compiler vectorises; returns
 * nonzero when one of them does not fit (d is then not used: GCC converts out-of-range values
 * modulo 2^16, and they are thrown away). */
ENG_VEC_CLONES static uint32_t narrow16(int16_t *restrict d, const int32_t *restrict c, size_t n)
{
    uint32_t out = 0;
    for (size_t i = 0; i < n; i++) {
        out |= (uint32_t)c[i] + 0x8000u; /* at most 0xffff exactly when c[i] fits int16 */
        d[i] = (int16_t)c[i];
    }
    return out >> 16;
}

/* Writes the page buffer (wlen counts) to the spool: 2 bytes per count while every count so far
 * fits int16, else 4. The first page with a count outside int16 widens what was spooled before
 * it to 4 bytes per count, once per record (spool_widen16: one read of the spool so far and one
 * write of twice its bytes), before any such count is written. */
static int write_page(eng_t *e, char *msg, size_t msglen)
{
    if (e->narrow) {
        int16_t n16[ENG_PAGE];
        if (narrow16(n16, e->wbuf, e->wlen) == 0) {
            return spool_write(&e->spool, n16, e->wlen * sizeof *n16, msg, msglen);
        }
        if (spool_widen16(&e->spool, msg, msglen) != 0) {
            return -1;
        }
        e->narrow = 0;
    }
    return spool_write(&e->spool, e->wbuf, e->wlen * sizeof *e->wbuf, msg, msglen);
}

int eng_add(eng_t *e, int32_t c, char *msg, size_t msglen)
{
    if (add_begin(e, msg, msglen) != 0) {
        return -1;
    }
    if (e->total % ENG_PAGE == 0 && add_ckpt(e, msg, msglen) != 0) {
        return -1;
    }
    e->wbuf[e->wlen++] = c;
    if (e->wlen == ENG_PAGE) {
        if (write_page(e, msg, msglen) != 0) {
            return -1;
        }
        e->wlen = 0;
    }
    e->x += (uint64_t)(int64_t)c;
    e->total++;
    e->seg[e->n_seg - 1].len++;
    uint64_t a = c < 0 ? (uint64_t)(-(int64_t)c) : (uint64_t)c;
    if (a > e->maxabs) {
        e->maxabs = a;
    }
    return 0;
}

/* The sum of n counts (exact: n <= ENG_PAGE, |c| <= 2^31) and their largest magnitude, in one
 * branch-free loop the compiler vectorises. */
ENG_VEC_CLONES static int64_t sum_maxabs(const int32_t *restrict c, size_t n, uint32_t *maxabs)
{
    int64_t sum = 0;
    uint32_t mx = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t u = c[i] < 0 ? 0u - (uint32_t)c[i] : (uint32_t)c[i]; /* INT32_MIN: 2^31 */
        mx = u > mx ? u : mx;
        sum += c[i];
    }
    *maxabs = mx;
    return sum;
}

int eng_add_block(eng_t *e, const int32_t *c, size_t n, char *msg, size_t msglen)
{
    if (n == 0) {
        return 0;
    }
    if (add_begin(e, msg, msglen) != 0) {
        return -1;
    }
    /* page by page: the same checkpoints, spool writes, phase and maximum as n eng_add calls
     * (e->wlen is always e->total % ENG_PAGE) */
    while (n > 0) {
        if (e->wlen == 0 && add_ckpt(e, msg, msglen) != 0) {
            return -1;
        }
        size_t k = ENG_PAGE - e->wlen < n ? ENG_PAGE - e->wlen : n;
        memcpy(e->wbuf + e->wlen, c, k * sizeof *c);
        uint32_t mx;
        e->x += (uint64_t)sum_maxabs(c, k, &mx);
        if (mx > e->maxabs) {
            e->maxabs = mx;
        }
        e->wlen += k;
        e->total += k;
        e->seg[e->n_seg - 1].len += k;
        if (e->wlen == ENG_PAGE) {
            if (write_page(e, msg, msglen) != 0) {
                return -1;
            }
            e->wlen = 0;
        }
        c += k;
        n -= k;
    }
    return 0;
}

void eng_gap(eng_t *e)
{
    e->seg_open = 0;
}

void eng_invalid(eng_t *e)
{
    e->n_invalid++;
    e->seg_open = 0;
}

static int counts_in_memory(eng_t *e, char *msg, size_t msglen);

int eng_finish(eng_t *e, char *msg, size_t msglen)
{
    if (e->finished) {
        return 0;
    }
    if (e->wlen > 0 && write_page(e, msg, msglen) != 0) {
        return -1;
    }
    e->wlen = 0;
    if (spool_flush(&e->spool, msg, msglen) != 0) {
        return -1;
    }
    /* the page that starts at the end of the record holds only X[total] */
    if (e->total % ENG_PAGE == 0 && add_ckpt(e, msg, msglen) != 0) {
        return -1;
    }
    free(e->wbuf);
    e->wbuf = NULL;
    if (counts_in_memory(e, msg, msglen) != 0) {
        return -1;
    }
    e->seg_open = 0;
    e->finished = 1;
    return 0;
}

static inline uint64_t min64(uint64_t a, uint64_t b)
{
    return a < b ? a : b;
}

/* ---- reading the counts -------------------------------------------------------------------
 *
 * Small records (counts of up to ENG_MAP_MAX bytes as int32) are held in memory at eng_finish
 * and read in place: a 4-byte spool mapped, a 2-byte one widened into an array once (the same
 * resident set as the mapping of its 4-byte form). Larger ones are read by each reader (a stream
 * of the sweep, a walk of the totdev ends, ...) with pread in chunks of ENG_RD counts: a mapping
 * would either hold the whole record in the resident set (its pages count there once touched) or
 * have to give its pages back behind the readers, and every madvise(MADV_DONTNEED) flushes the
 * TLB of each CPU the process ran on: measured on the 2-core VM this was written on, 8.4 s of
 * kernel time per 1e7 samples, ten times the whole computation.
 *
 * Every stream re-reads the spool (one reader per offset), so the bytes per count are what the
 * kernel copies: a record whose counts all fit int16 (the TG-8A's, the usual case) is spooled
 * in 2 bytes per count and widened to int32 per chunk as it is read (widen16), half the bytes
 * of the 4-byte form; the readers see int32 counts either way.
 */

/* Counts per read: 64 KiB of a 4-byte spool; 48 KiB of a 2-byte one, widened ENG_RD_WIDE at a
 * time (half a stream's block: 8 KiB, still in the first-level cache when the stream's running
 * sum reads it), so a reader of a 2-byte spool holds 56 KiB. */
#define ENG_RD 16384u
#define ENG_RD16 24576u
#define ENG_RD_WIDE 2048u

/* int16 counts to int32, in a loop the compiler vectorises. */
ENG_VEC_CLONES static void widen16(int32_t *restrict d, const int16_t *restrict s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        d[i] = s[i];
    }
}

/* The counts [start, start + n) of the spool as int32 into d, whichever form it holds, in one
 * pread: a 2-byte spool's bytes land in the upper half of d and are widened from the front a
 * piece at a time through a copy (the writes of the values up to p + k end at byte 4 (p + k), at
 * or before 2 n + 2 (p + k), where the bytes not yet copied begin). 0, or -1 with a message. */
static int spool_counts(const eng_t *e, int32_t *d, uint64_t start, size_t n, char *msg,
                        size_t msglen)
{
    if (!e->narrow) {
        return spool_pread(&e->spool, d, n * sizeof *d, start * sizeof *d, msg, msglen);
    }
    unsigned char *hi = (unsigned char *)d + n * sizeof(int16_t);
    if (spool_pread(&e->spool, hi, n * sizeof(int16_t), start * sizeof(int16_t), msg, msglen) !=
        0) {
        return -1;
    }
    int16_t piece[ENG_RD_WIDE];
    for (size_t p = 0; p < n; p += ENG_RD_WIDE) {
        size_t k = n - p < ENG_RD_WIDE ? n - p : ENG_RD_WIDE;
        memcpy(piece, hi + p * sizeof *piece, k * sizeof *piece);
        widen16(d + p, piece, k);
    }
    return 0;
}

/* At eng_finish: a small record's counts in memory (e->cnt), as described above. */
static int counts_in_memory(eng_t *e, char *msg, size_t msglen)
{
    if (e->total == 0 || e->total > e->map_max / sizeof *e->cnt) {
        return 0;
    }
    if (!e->narrow) {
        const void *map;
        if (spool_map(&e->spool, &map, msg, msglen) != 0) {
            return -1;
        }
        e->cnt = map;
        return 0;
    }
    e->mem = malloc((size_t)e->total * sizeof *e->mem);
    if (e->mem == NULL) {
        snprintf(msg, msglen, "out of memory (the record's counts)");
        return -1;
    }
    e->cnt = e->mem;
    return spool_counts(e, e->mem, 0, (size_t)e->total, msg, msglen);
}

typedef struct {
    const int32_t *cb; /* counts pos .. pos + len - 1 (in memory, or own) */
    int32_t *own;      /* counts read: ENG_RD of a 4-byte spool, ENG_RD_WIDE of a 2-byte one */
    int16_t *s16;      /* a 2-byte spool: ENG_RD16 counts as read, spos .. spos + slen - 1 */
    uint64_t pos, len;
    uint64_t spos, slen;
} rd_t;

typedef struct {
    const eng_t *e;
    int failed;    /* 1 out of memory, 2 read error (msg) */
    char msg[512];
} rdctx_t;

static int rd_init(const eng_t *e, rd_t *r)
{
    r->own = NULL;
    r->s16 = NULL;
    r->pos = r->len = r->spos = r->slen = 0;
    if (e->cnt != NULL) {
        r->cb = e->cnt;
        r->len = e->total;
        return 0;
    }
    if (e->narrow) {
        r->own = malloc(ENG_RD_WIDE * sizeof *r->own);
        r->s16 = malloc(ENG_RD16 * sizeof *r->s16);
    } else {
        r->own = malloc(ENG_RD * sizeof *r->own);
    }
    r->cb = r->own;
    return r->own == NULL || (e->narrow && r->s16 == NULL) ? -1 : 0;
}

static void rd_free(rd_t *r)
{
    free(r->own);
    free(r->s16);
    r->own = NULL;
    r->s16 = NULL;
    r->cb = NULL;
}

/* Reads a 2-byte spool's counts from index idx (idx < total) on into s16. */
static void rd_load16(rdctx_t *x, rd_t *r, uint64_t idx)
{
    const eng_t *e = x->e;
    r->spos = idx;
    r->slen = min64(ENG_RD16, e->total - idx);
    if (spool_pread(&e->spool, r->s16, (size_t)r->slen * sizeof *r->s16,
                    r->spos * sizeof *r->s16, x->msg, sizeof x->msg) != 0) {
        x->failed = 2;
        memset(r->s16, 0, (size_t)r->slen * sizeof *r->s16);
    }
}

/* Loads the counts from spool index idx (idx < total) on.
 * A 4-byte spool is read ENG_RD counts at a time into own; a 2-byte one ENG_RD16 at a time
 * into s16 and widened into own ENG_RD_WIDE at a time as the reader reaches them (own then stays
 * in the first-level cache for the stream that reads it next). */
static void rd_load(rdctx_t *x, rd_t *r, uint64_t idx)
{
    const eng_t *e = x->e;
    uint64_t n;
    if (!e->narrow) {
        n = min64(ENG_RD, e->total - idx);
        if (spool_counts(e, r->own, idx, (size_t)n, x->msg, sizeof x->msg) != 0) {
            x->failed = 2;
            memset(r->own, 0, (size_t)n * sizeof *r->own);
        }
    } else {
        if (idx - r->spos >= r->slen) { /* also idx < spos */
            rd_load16(x, r, idx);
        }
        n = min64(ENG_RD_WIDE, r->spos + r->slen - idx);
        widen16(r->own, r->s16 + (idx - r->spos), (size_t)n);
    }
    r->pos = idx;
    r->len = n;
}

/* The counts from spool index idx on (idx < total); *avail >= 1 of them are in the buffer. */
static inline const int32_t *rd_get(rdctx_t *x, rd_t *r, uint64_t idx, uint64_t *avail)
{
    if (idx - r->pos >= r->len) { /* also idx < pos: the difference wraps */
        rd_load(x, r, idx);
    }
    *avail = r->len - (idx - r->pos);
    return r->cb + (idx - r->pos);
}

/* A 2-byte spool read in chunks (r->s16 set): its int16 counts from idx on (idx < total), as
 * read, without the widening (the streams' running sum reads them so: scan16_avx2); *avail >= 1
 * of them. The widened buffer of rd_get stays valid: it is a copy. */
static inline const int16_t *rd_get16(rdctx_t *x, rd_t *r, uint64_t idx, uint64_t *avail)
{
    if (idx - r->spos >= r->slen) { /* also idx < spos */
        rd_load16(x, r, idx);
    }
    *avail = r->slen - (idx - r->spos);
    return r->s16 + (idx - r->spos);
}

/* Sum of the counts [i0, i1): at most m max|count| < 2^63 for the spans used (m checked). */
static int64_t rd_sum(rdctx_t *x, rd_t *r, uint64_t i0, uint64_t i1)
{
    int64_t sum = 0;
    while (i0 < i1) {
        uint64_t av;
        const int32_t *c = rd_get(x, r, i0, &av);
        uint64_t k = min64(av, i1 - i0);
        for (uint64_t i = 0; i < k; i++) {
            sum += c[i];
        }
        i0 += k;
    }
    return sum;
}

/* X[j] from the checkpoint of its page and at most ENG_PAGE - 1 counts. */
static uint64_t phase_at(rdctx_t *x, rd_t *r, uint64_t j)
{
    uint64_t p = j / ENG_PAGE;
    return x->e->ckpt[p] + (uint64_t)rd_sum(x, r, p * ENG_PAGE, j);
}

/* X[a + q] from X[a] (known) or from the checkpoint, whichever needs fewer counts. */
static uint64_t phase_from(rdctx_t *x, rd_t *r, uint64_t a, uint64_t xa, uint64_t q)
{
    if (q <= (a + q) % ENG_PAGE) {
        return xa + (uint64_t)rd_sum(x, r, a, a + q);
    }
    return phase_at(x, r, a + q);
}

/* ---- the sweep ------------------------------------------------------------------------------
 *
 * Every m of a batch is advanced together along ONE walk over each segment. The walk position n
 * runs over 0 .. L - 2m (the Allan terms of every m); at n every statistic of m takes its term
 * from the phase at n - m, n, n + m and n + 2m:
 *
 *     D_n       = X[n+2m] - 2 X[n+m] + X[n]                      oadev, totdev's middle, adev
 *     H_{n-m}   = X[n+2m] - 3 X[n+m] + 3 X[n] - X[n-m]  (n >= m)  ohdev, hdev
 *     S_0       = D_0 + ... + D_{m-1}                  (n = m-1)  mdev, tdev
 *     S_{n-m+1} = S_{n-m} + H_{n-m}                    (n >= m)
 *
 * so each sum gets exactly the terms, in exactly the order, of the textbook walk: H_j and S_j at
 * n = j + m are the same integers (the sums of squares are exact, and mdev's long double
 * continuation sees its terms in the same order), hence the same output bytes.
 *
 * The phase at an offset o of the walk is a "stream": a buffer of ENG_BLK values X[a+n0+o+i],
 * filled block by block by a running sum over the mapped counts (one sequential read per
 * stream). Offsets are shared between the m of a batch (an octave's 2m is the next octave's m),
 * and all offsets in [-ENG_BLK, 2 ENG_BLK] come from one window of 4 ENG_BLK values that slides
 * by ENG_BLK per block, so the octaves m <= ENG_BLK cost one stream together.
 */

#define ENG_BLK 4096u
#define ENG_WIN (4u * ENG_BLK)
/* The window's buffers hold ENG_WSLIDE blocks more than the window: it slides by advancing its
 * start (stream_t.base) and moves its 3 ENG_BLK kept values to the front once per ENG_WSLIDE
 * blocks instead of every block (a move per block was 3 values moved per value filled, a sixth
 * of the oadev sweep's instructions). */
#define ENG_WSLIDE 12u
#define ENG_WBUF (ENG_WIN + ENG_WSLIDE * ENG_BLK)

typedef struct {
    int64_t off;  /* offset from the walk position (the window: -ENG_BLK) */
    int window;   /* 1: the sliding window of ENG_WIN values */
    uint64_t *x;  /* ENG_BLK (window: ENG_WBUF) values */
    size_t base;  /* the window: element of the buffers at offset -ENG_BLK (others 0) */
    uint32_t *x32; /* the same values mod 2^32 (the vectorised kernels, "exact squares") */
    uint32_t *y32; /* the window only: Y[p] = X[a] + ... + X[a+p] mod 2^32 (mdev, ENG_T32) */
    uint32_t yq;   /* Y at the last position produced */
    uint64_t q;   /* next segment position to produce */
    uint64_t xq;  /* X[a + q] */
    rd_t rd;      /* its counts */
    int used;     /* read by an active m in the current segment */
    int need64;   /* ... and by one that reads the 64-bit values (else only x32 is filled) */
    uint64_t nuse; /* walk positions its m read in the current segment: 0 .. nuse - 1 */
    uint64_t a64[ENG_WBUF / ENG_BLK]; /* block k's anchor: its first 64-bit value (x64_at) */
} stream_t;

/* A buffer of phase values for one offset: stream st, from its element delta. */
typedef struct {
    unsigned st;
    uint32_t delta;
} sref_t;

typedef struct {
    eng_u192_t s[ENG_NSTATS]; /* exact sums of squares (adev oadev hdev ohdev totdev) */
    eng_s2_t md;              /* mdev */
    unsigned ovf;             /* stats whose sum overflowed */
} acc_t;

typedef struct {
    uint64_t m;
    unsigned mask;
    int d2, adev, hdev, ohdev, md, strided;
    int d32x;              /* D beyond the a-priori 2^31 from the 32-bit values and one exact D
                              per block (block_d32x; max|count| < 2^17) */
    int h32x;              /* H so too (max|count| < 2^16: "mdev and ohdev together") */
    int d52;               /* D's bound 2 m max|count| below 2^52 (sh_ifma's squares) */
    int ok_m, too_big;
    int chk_d, chk_h;      /* 1: per-term checked adds (bounds too large for block sums) */
    int fast;              /* none of them: job_block_fast */
    int t32d, t32h;        /* D (H) below 2^31: the vectorised squares (sq32_d, sq32_h) */
    int t32s;              /* mdev's S below 2^31 and m in the window: sq32_h over Y */
    sref_t r[4];           /* offsets -m, 0, m, 2m */
    acc_t A;
    /* the current segment */
    int active, md_seg;
    uint64_t nend;         /* walk positions 0 .. nend - 1 */
    uint64_t cd;           /* countdown to the next non-overlapped term */
    s128_t S;              /* mdev inner sum */
    eng_u192_t seg_d2;     /* this segment's sum of D^2 (oadev, and totdev's middle) */
    unsigned seg_ovf;
} job_t;

typedef struct {
    rdctx_t x;    /* the engine, and a read error */
    rd_t rp;      /* reader for the phase at a point */
    rd_t rw[3];   /* readers for the walks of totdev's ends and the strided terms */
    uint64_t *edge; /* totdev_end's runs: 3 ENG_BLK phase values and ENG_BLK counts */
    const eng_t *e;
    job_t *jobs;
    size_t n_jobs;
    stream_t *st;
    size_t n_st;
    int report; /* this worker reports progress */
    /* the kernels (worker_kernels): the streams' running sum, the 32-bit squares of D and H */
    uint32_t (*scan32)(uint32_t *e, const int32_t *c, size_t n, uint32_t x);
    /* the same over a 2-byte spool's int16 counts as read (NULL: widened, then scan32) */
    uint32_t (*scan16)(uint32_t *e, const int16_t *c, size_t n, uint32_t x);
    u128_t (*sq32_d)(const uint32_t *x0, const uint32_t *x1, const uint32_t *x2, size_t n);
    u128_t (*sq32_h)(const uint32_t *xm, const uint32_t *x0, const uint32_t *x1,
                     const uint32_t *x2, size_t n);
    int (*s2)(const void *xm, const void *x0, const void *x1, const void *x2, int wide, size_t n,
              int64_t hb, uint32_t h0, int64_t *S, eng_u192_t *out);
    int ifma; /* the AVX-512 IFMA squares of 64-bit terms (sq_d32x_ifma, sq_h64_ifma) */
    uint64_t done, total;
} worker_t;

/* Squared-difference bound tiers. A D term is at most 2 m max|count| in magnitude (the
 * difference of two sums of m counts), an H term at most 4 m max|count|. With b the bound, a
 * block of at most ENG_BLK terms sums below ENG_BLK b^2: for b < 2^58 that is below 2^128, so a
 * block is summed in an unsigned 128-bit local without checks and added to the 192-bit sum once
 * per block; larger bounds take the checked add per term. */
static int needs_check(u128_t bound)
{
    return bound >= ((u128_t)1 << 58);
}

static inline void u192_add128(eng_u192_t *acc, u128_t v, unsigned *ovf, unsigned bits)
{
    eng_u192_t t = {v, 0};
    eng_add_u192(acc, &t, ovf, bits);
}

/* The phase from the counts: the running sum, serial in C (one add after the other), takes
 * about 6 instructions a value; SSE2 forms it 4 values at a time (two shifted adds give the
 * prefix sums within a vector, one add its start), about 3, and AVX2 8 (scan32_avx2), about 2.
 * Mod 2^32, so the lanes' order of addition does not matter: the values are the scalar loop's. */
#define ENG_SCAN_MAX ((uint64_t)1 << 17)

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#include <immintrin.h>
#define ENG_SCAN_AVX2 1

/* scan32_gen 8 values at a time for CPUs with AVX2 (chosen at run time, worker_kernels): the
 * prefix sums within each 128-bit half by two shifted adds, the low half's total added to the
 * high half, the start added; about 2 instructions a value (SSE2: 3). */
__attribute__((target("avx2"))) static inline void scan8(uint32_t *restrict e, __m256i c8,
                                                         __m256i *carry)
{
    const __m256i low3 = _mm256_set_epi32(3, 3, 3, 3, 0, 0, 0, 0);
    const __m256i last = _mm256_set1_epi32(7);
    __m256i v = _mm256_add_epi32(c8, _mm256_slli_si256(c8, 4));
    v = _mm256_add_epi32(v, _mm256_slli_si256(v, 8));
    v = _mm256_add_epi32(v, _mm256_blend_epi32(_mm256_setzero_si256(),
                                               _mm256_permutevar8x32_epi32(v, low3), 0xF0));
    /* v: c0, c0+c1, .., c0+..+c7; the values are the start plus the sums before each */
    _mm256_storeu_si256((__m256i *)(void *)e, _mm256_add_epi32(*carry, _mm256_sub_epi32(v, c8)));
    *carry = _mm256_add_epi32(*carry, _mm256_permutevar8x32_epi32(v, last));
}

/* The running sum 8 counts at a time over int32 counts (c32) or, c32 NULL, int16 ones (c16:
 * VPMOVSXWD sign-extends 8 of them into the vector scan8 takes); inlined into both kernels. */
__attribute__((target("avx2"), always_inline)) static inline uint32_t
scan_avx2(uint32_t *restrict e, const int32_t *restrict c32, const int16_t *restrict c16,
          size_t n, uint32_t x)
{
    size_t t = 0;
    const uint32_t x8[8] = {x, x, x, x, x, x, x, x};
    __m256i carry = _mm256_loadu_si256((const __m256i *)(const void *)x8);
    for (; t + 8 <= n; t += 8) {
        const __m256i c8 =
            c32 != NULL ? _mm256_loadu_si256((const __m256i *)(const void *)(c32 + t))
                        : _mm256_cvtepi16_epi32(_mm_loadu_si128((const __m128i *)(c16 + t)));
        scan8(e + t, c8, &carry);
    }
    x = (uint32_t)_mm256_cvtsi256_si32(carry);
    for (; t < n; t++) {
        e[t] = x;
        const int32_t v = c32 != NULL ? c32[t] : c16[t];
        x += (uint32_t)v;
    }
    return x;
}

__attribute__((target("avx2"))) static uint32_t scan32_avx2(uint32_t *restrict e,
                                                            const int32_t *restrict c, size_t n,
                                                            uint32_t x)
{
    return scan_avx2(e, c, NULL, n, x);
}

/* scan32_avx2 over a 2-byte spool's int16 counts as read, so the reader's widening pass into
 * int32 (widen16) and its buffer are skipped; the values are scan32's over the widened counts. */
__attribute__((target("avx2"))) static uint32_t scan16_avx2(uint32_t *restrict e,
                                                            const int16_t *restrict c, size_t n,
                                                            uint32_t x)
{
    return scan_avx2(e, NULL, c, n, x);
}
#endif

/* e[t] = x + c[0] + ... + c[t-1] mod 2^32 for t < n; returns the same for t = n (SSE2, the
 * generic kernel; worker_t.scan32 picks it or scan32_avx2). */
static uint32_t scan32_gen(uint32_t *restrict e, const int32_t *restrict c, size_t n, uint32_t x)
{
    size_t t = 0;
#if defined(__SSE2__)
    const uint32_t x4[4] = {x, x, x, x};
    __m128i carry = _mm_loadu_si128((const __m128i *)(const void *)x4);
    for (; t + 4 <= n; t += 4) {
        __m128i v = _mm_loadu_si128((const __m128i *)(const void *)(c + t));
        v = _mm_add_epi32(v, _mm_slli_si128(v, 4));
        v = _mm_add_epi32(v, _mm_slli_si128(v, 8)); /* c0, c0+c1, .., c0+..+c3 */
        _mm_storeu_si128((__m128i *)(void *)(e + t), _mm_add_epi32(carry, _mm_slli_si128(v, 4)));
        carry = _mm_add_epi32(carry, _mm_shuffle_epi32(v, 0xFF));
    }
    x = (uint32_t)_mm_cvtsi128_si32(carry);
#endif
    for (; t < n; t++) {
        e[t] = x;
        x += (uint32_t)c[t];
    }
    return x;
}

/* x + v for a v of magnitude below 2^31 known mod 2^32 (u), mod 2^64. */
static inline uint64_t add_s32(uint64_t x, uint32_t u)
{
    return x + u - ((uint64_t)(u >> 31) << 32);
}

/* d[t] = x + (e[t] - x mod 2^32 as a signed value): the 64-bit phase values beside their 32-bit
 * copies, exact while every partial sum of the counts is below 2^31 in magnitude. */
ENG_VEC_CLONES static void widen_phase(uint64_t *restrict d, const uint32_t *restrict e, size_t n,
                                       uint64_t x)
{
    const uint32_t x0 = (uint32_t)x;
    for (size_t t = 0; t < n; t++) {
        d[t] = add_s32(x, e[t] - x0);
    }
}

/* f[t] += e[t] mod 2^32, vectorised. */
ENG_VEC_CLONES static void add_u32(uint32_t *restrict f, const uint32_t *restrict e, size_t n)
{
    for (size_t t = 0; t < n; t++) {
        f[t] += e[t];
    }
}

/* Fills n phase values of stream s for segment positions p0 .. p0 + n - 1 into its buffers
 * from element at on (positions outside 0 .. L are left as 0: no term reads them). Positions
 * are produced in increasing order only. */
static void stream_fill_run(worker_t *w, stream_t *s, uint64_t a, uint64_t L, int64_t p0,
                            size_t n, size_t at)
{
    uint64_t *dst = s->x + at;
    uint32_t *d32 = s->x32 + at;
    uint32_t *y32 = s->y32 != NULL ? s->y32 + at : NULL;
    size_t i = 0;
    if (p0 < 0) {
        size_t k = (uint64_t)(-p0) < n ? (size_t)(uint64_t)(-p0) : n;
        memset(dst, 0, k * sizeof *dst);
        memset(d32, 0, k * sizeof *d32);
        if (y32 != NULL) {
            memset(y32, 0, k * sizeof *y32); /* Y[-1] = 0: mdev's first inner sum */
        }
        i = k;
    }
    if (i < n) {
        uint64_t p = (uint64_t)p0 + i;
        if (p <= L) {
            /* values at p .. p + k - 1; the counts between them are the next k - 1 (or k, when
             * the last one is not X[a + L]) */
            uint64_t k = min64(n - i, L - p + 1);
            uint64_t adds = min64(k, L - p);
            uint64_t x = s->xq;
            uint64_t *d = dst + i;
            uint32_t *e = d32 + i;
            const int scan = w->e->maxabs < ENG_SCAN_MAX && w->e->scan != ENG_SCAN_SCALAR;
            for (uint64_t j = 0; j < adds;) {
                uint64_t av, run;
                if (scan) {
                    /* a run has at most ENG_BLK = 2^12 counts (stream_fill gives a block at a
                     * time): every partial sum of it is below 2^12 x 2^17 = 2^29, so the 32-bit
                     * values give the 64-bit ones (exact up to 2^19; the bound is the one
                     * block_d32x needs, one rule for both). A 2-byte spool's counts are read
                     * as they are (scan16) where the CPU has the kernel. The window's Y, the
                     * running sum of the phase including it, mod 2^32 like the scalar loop's:
                     * the same running sum over the 32-bit phase values plus each value. */
                    uint32_t xe;
                    if (w->scan16 != NULL && s->rd.s16 != NULL) {
                        const int16_t *c16 = rd_get16(&w->x, &s->rd, a + p + j, &av);
                        run = min64(av, adds - j);
                        xe = w->scan16(e + j, c16, (size_t)run, (uint32_t)x);
                    } else {
                        const int32_t *c = rd_get(&w->x, &s->rd, a + p + j, &av);
                        run = min64(av, adds - j);
                        xe = w->scan32(e + j, c, (size_t)run, (uint32_t)x);
                    }
                    if (s->need64) {
                        widen_phase(d + j, e + j, (size_t)run, x);
                    }
                    if (y32 != NULL) {
                        uint32_t *f = y32 + i + j;
                        s->yq = w->scan32(f, (const int32_t *)(const void *)(e + j), (size_t)run,
                                          s->yq);
                        add_u32(f, e + j, (size_t)run);
                    }
                    x = add_s32(x, xe - (uint32_t)x);
                    j += run;
                    continue;
                }
                const int32_t *c = rd_get(&w->x, &s->rd, a + p + j, &av);
                run = min64(av, adds - j);
                if (y32 != NULL) {
                    uint32_t y = s->yq, *f = y32 + i;
                    for (uint64_t t = 0; t < run; t++) {
                        d[j + t] = x;
                        e[j + t] = (uint32_t)x;
                        y += (uint32_t)x;
                        f[j + t] = y;
                        x += (uint64_t)(int64_t)c[t];
                    }
                    s->yq = y;
                } else if (s->need64) {
                    for (uint64_t t = 0; t < run; t++) {
                        d[j + t] = x;
                        e[j + t] = (uint32_t)x;
                        x += (uint64_t)(int64_t)c[t];
                    }
                } else {
                    for (uint64_t t = 0; t < run; t++) {
                        e[j + t] = (uint32_t)x;
                        x += (uint64_t)(int64_t)c[t];
                    }
                }
                j += run;
            }
            if (adds < k) {
                d[adds] = x;
                e[adds] = (uint32_t)x;
                if (y32 != NULL) {
                    s->yq += (uint32_t)x;
                    y32[i + adds] = s->yq;
                }
            }
            s->xq = x;
            s->q = p + adds;
            i += (size_t)k;
        }
        if (i < n) {
            memset(dst + i, 0, (n - i) * sizeof *dst);
            memset(d32 + i, 0, (n - i) * sizeof *d32);
            if (y32 != NULL) {
                memset(y32 + i, 0, (n - i) * sizeof *y32);
            }
        }
    }
}

/* stream_fill_run a block (ENG_BLK elements from a multiple of ENG_BLK) at a time, keeping for
 * every block an anchor: the 64-bit value of its first element at a position in 0 .. L (the
 * values are produced in order, so the stream's next one is it: X at the block's start, or X[a]
 * for a block that starts before position 0; 0 for one beyond L, which no term reads): with it
 * the 64-bit value of any element of the block follows from the 32-bit copies (x64_at). */
static void stream_fill(worker_t *w, stream_t *s, uint64_t a, uint64_t L, int64_t p0, size_t n,
                        size_t at)
{
    for (size_t b = 0; b < n; b += ENG_BLK) {
        const int64_t p = p0 + (int64_t)b;
        s->a64[(at + b) / ENG_BLK] = p < 0 || (uint64_t)p <= L ? s->xq : 0u;
        stream_fill_run(w, s, a, L, p, ENG_BLK, at + b);
    }
}

/* The 64-bit phase value at element el of stream s (at a position in 0 .. L), from its block's
 * anchor and the 32-bit copies: the two positions are fewer than ENG_BLK apart, so with
 * max|count| below ENG_SCAN_MAX they differ by less than 2^12 x 2^17 = 2^29, which the 32-bit
 * difference gives (the anchor's 32-bit value is its low half: the block's first value, or X[a]
 * in a block that starts before the segment, whose first values are the zeros before it). */
static inline uint64_t x64_at(const stream_t *s, size_t el)
{
    const uint64_t an = s->a64[el / ENG_BLK];
    return add_s32(an, s->x32[el] - (uint32_t)an);
}

static inline const uint64_t *sbuf(const worker_t *w, sref_t r)
{
    return w->st[r.st].x + w->st[r.st].base + r.delta;
}

static inline const uint32_t *sbuf32(const worker_t *w, sref_t r)
{
    return w->st[r.st].x32 + w->st[r.st].base + r.delta;
}

/* ---- exact squares, vectorised --------------------------------------------------------------
 *
 * When a term's a-priori bound is below 2^31 (ENG_T32: 2 m max|count| for D, 4 m max|count| for
 * H), the term is its phase combination computed mod 2^32 from the streams' 32-bit copies: the
 * wrapped value is the true one. Its magnitude u <= 2^31 is squared exactly in a 32 x 32 -> 64
 * bit product (PMULUDQ: 4 or 8 terms per instruction), u^2 <= 2^62, and split into its low and
 * high 32-bit halves,
 *
 *     u^2 = hi 2^32 + lo      (lo < 2^32, hi <= 2^30),
 *
 * which are summed in two 64-bit sums. A block has at most ENG_BLK = 2^12 terms, so the sum of
 * the lo stays below 2^12 x 2^32 = 2^44 and that of the hi at most 2^42: no carry out, whatever
 * lanes the compiler splits the sums into, and the block's sum of squares, below 2^74, is
 * assembled exactly in 128 bits. (The earlier form split u into 16-bit limbs, three products a
 * term; one widening product and two adds do the same with half the instructions.) The loops are
 * plain C over arrays of uint32_t, without branches, so the compiler vectorises them (engine.c
 * is built with -O3, host/host.mk); the sums are integers, so the result does not depend on how
 * it does. */

#define ENG_T32 ((u128_t)1 << 31)

/* Adds d^2 (d: a term mod 2^32, |d| <= 2^31) to the sums: *hi of the high halves, *lo of the
 * whole squares mod 2^64 (which with *hi gives the sum of the low halves: sq_total). */
static inline void sq_add(uint32_t d, uint64_t *lo, uint64_t *hi)
{
    uint32_t s = 0u - (d >> 31);
    uint32_t u = (d ^ s) - s; /* |d|, branch-free; -2^31 gives 2^31: its square is still right */
    uint64_t q = (uint64_t)u * u;
    *lo += q;
    *hi += q >> 32;
}

/* Every |D| of a block below 2^31? (the 64-bit terms; D <-> ~D for negative D, |D| <= OR + 1:
 * with the OR below 2^31 every |D| is at most 2^31, whose square the 32-bit path also gets
 * right, as +-2^31 wrap to the same 32-bit value.) Lets a block whose a-priori bound is too
 * large take the vectorised squares when its terms are small, as they mostly are. */
ENG_VEC_CLONES static int small_d(const uint64_t *restrict x0, const uint64_t *restrict x1,
                                  const uint64_t *restrict x2, size_t n)
{
    uint64_t acc = 0;
    for (size_t i = 0; i < n; i++) {
        uint64_t d = x2[i] - 2u * x1[i] + x0[i];
        uint64_t neg = (int64_t)d < 0 ? UINT64_MAX : 0u;
        acc |= d ^ neg;
    }
    return (acc >> 31) == 0;
}

/* The same for H. */
ENG_VEC_CLONES static int small_h(const uint64_t *restrict xm, const uint64_t *restrict x0,
                                  const uint64_t *restrict x1, const uint64_t *restrict x2,
                                  size_t n)
{
    uint64_t acc = 0;
    for (size_t i = 0; i < n; i++) {
        uint64_t d = x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i];
        uint64_t neg = (int64_t)d < 0 ? UINT64_MAX : 0u;
        acc |= d ^ neg;
    }
    return (acc >> 31) == 0;
}

/* The range of H_n - H_0 over a block (n < cnt <= ENG_BLK) from the 32-bit copies, biased by
 * 2^31 as span_d's (the changes are below 2^31 in magnitude where max|count| is below 2^16:
 * small_h32). */
ENG_VEC_CLONES static void span_h(const uint32_t *restrict xm, const uint32_t *restrict x0,
                                  const uint32_t *restrict x1, const uint32_t *restrict x2,
                                  size_t n, uint32_t *lo, uint32_t *hi)
{
    const uint32_t h0 = x2[0] - 3u * x1[0] + 3u * x0[0] - xm[0];
    uint32_t mn = UINT32_MAX, mx = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t b = (x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]) - h0 + 0x80000000u;
        mn = b < mn ? b : mn;
        mx = b > mx ? b : mx;
    }
    *lo = mn;
    *hi = mx;
}

/* small_h for a block of n >= 1 terms, from the 32-bit copies (y) where max|count| is below
 * 2^16 (h32x): H_i - H_0 is the change of X[.+2m] - 3 X[.+m] + 3 X[.] - X[.-m] over i < 2^12
 * positions, at most 8 x 2^12 x 2^16 = 2^31 - 8 x 2^16 in magnitude, so its 32-bit value gives
 * it, and with H_0 exact (from the streams' anchors) every |H_i| <= 2^31 follows from the range
 * (2^31 wraps to -2^31, whose square the 32-bit path gets alike). */
static int small_h32(int64_t H0, const uint32_t *ym, const uint32_t *y0, const uint32_t *y1,
                     const uint32_t *y2, size_t n)
{
    uint32_t lo, hi;
    span_h(ym, y0, y1, y2, n, &lo, &hi);
    const int64_t top = (int64_t)1 << 31;
    return H0 + ((int64_t)lo - top) >= -top && H0 + ((int64_t)hi - top) <= top;
}

/* The exact sum of squares from sq_add's sums: the low halves sum to lo - hi 2^32 mod 2^64,
 * exactly, as their true sum is below 2^44 (saves masking every square). */
static inline u128_t sq_total(uint64_t lo, uint64_t hi)
{
    return ((u128_t)hi << 32) + (uint64_t)(lo - (hi << 32));
}

/* sum of D^2 over n <= ENG_BLK positions, D = x2 - 2 x1 + x0 (|D| <= 2^31): the generic
 * kernel (SSE2, or what the compiler makes of it elsewhere) */
static u128_t sq32_d_gen(const uint32_t *restrict x0, const uint32_t *restrict x1,
                         const uint32_t *restrict x2, size_t n)
{
    uint64_t lo = 0, hi = 0;
    for (size_t i = 0; i < n; i++) {
        sq_add(x2[i] - 2u * x1[i] + x0[i], &lo, &hi);
    }
    return sq_total(lo, hi);
}

/* sum of H^2 over n <= ENG_BLK positions, H = x2 - 3 x1 + 3 x0 - xm (|H| <= 2^31) */
static u128_t sq32_h_gen(const uint32_t *restrict xm, const uint32_t *restrict x0,
                         const uint32_t *restrict x1, const uint32_t *restrict x2, size_t n)
{
    uint64_t lo = 0, hi = 0;
    for (size_t i = 0; i < n; i++) {
        sq_add(x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i], &lo, &hi);
    }
    return sq_total(lo, hi);
}

#if defined(ENG_SCAN_AVX2)
/* The same with AVX2 intrinsics (GCC's own vectorisation of the loops above spends three
 * shuffles a vector on widening the products and three instructions on |d|): |d| by VPABSD
 * (-2^31 gives 2^31, as unsigned), the squares of the even and the odd 32-bit lanes by two
 * VPMULUDQ, their sum s (two squares, below 2^63) into the lo and hi sums of sq_add, so a
 * vector of 8 terms costs about 10 instructions beside its loads. Each lane sums at most
 * ENG_BLK / 8 values of s: the hi sums below 2^9 x 2^31, and sq_total's argument holds for the
 * s as it does for single squares (their low halves sum below 2^43). */
__attribute__((target("avx2"))) static inline void sq8_add(__m256i d, __m256i *lo, __m256i *hi)
{
    const __m256i u = _mm256_abs_epi32(d);
    const __m256i s = _mm256_add_epi64(_mm256_mul_epu32(u, u),
                                       _mm256_mul_epu32(_mm256_srli_epi64(u, 32),
                                                        _mm256_srli_epi64(u, 32)));
    *lo = _mm256_add_epi64(*lo, s);
    *hi = _mm256_add_epi64(*hi, _mm256_srli_epi64(s, 32));
}

/* The lane sums and a scalar tail's into sq_total's form. */
__attribute__((target("avx2"))) static u128_t sq8_total(__m256i lo, __m256i hi, uint64_t lo_s,
                                                        uint64_t hi_s)
{
    uint64_t l[4], h[4];
    _mm256_storeu_si256((__m256i *)(void *)l, lo);
    _mm256_storeu_si256((__m256i *)(void *)h, hi);
    return sq_total(lo_s + l[0] + l[1] + l[2] + l[3], hi_s + h[0] + h[1] + h[2] + h[3]);
}

__attribute__((target("avx2"))) static u128_t sq32_d_avx2(const uint32_t *restrict x0,
                                                          const uint32_t *restrict x1,
                                                          const uint32_t *restrict x2, size_t n)
{
    __m256i lo = _mm256_setzero_si256(), hi = _mm256_setzero_si256();
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i a = _mm256_loadu_si256((const __m256i *)(const void *)(x2 + i));
        const __m256i b = _mm256_loadu_si256((const __m256i *)(const void *)(x1 + i));
        const __m256i c = _mm256_loadu_si256((const __m256i *)(const void *)(x0 + i));
        sq8_add(_mm256_add_epi32(_mm256_sub_epi32(a, _mm256_add_epi32(b, b)), c), &lo, &hi);
    }
    uint64_t lo_s = 0, hi_s = 0;
    for (; i < n; i++) {
        sq_add(x2[i] - 2u * x1[i] + x0[i], &lo_s, &hi_s);
    }
    return sq8_total(lo, hi, lo_s, hi_s);
}

__attribute__((target("avx2"))) static u128_t sq32_h_avx2(const uint32_t *restrict xm,
                                                          const uint32_t *restrict x0,
                                                          const uint32_t *restrict x1,
                                                          const uint32_t *restrict x2, size_t n)
{
    __m256i lo = _mm256_setzero_si256(), hi = _mm256_setzero_si256();
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i a = _mm256_loadu_si256((const __m256i *)(const void *)(x2 + i));
        const __m256i b = _mm256_loadu_si256((const __m256i *)(const void *)(x1 + i));
        const __m256i c = _mm256_loadu_si256((const __m256i *)(const void *)(x0 + i));
        const __m256i z = _mm256_loadu_si256((const __m256i *)(const void *)(xm + i));
        const __m256i t = _mm256_sub_epi32(c, b); /* H = x2 - xm + 3 (x0 - x1) */
        const __m256i h = _mm256_add_epi32(_mm256_sub_epi32(a, z),
                                           _mm256_add_epi32(_mm256_add_epi32(t, t), t));
        sq8_add(h, &lo, &hi);
    }
    uint64_t lo_s = 0, hi_s = 0;
    for (; i < n; i++) {
        sq_add(x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i], &lo_s, &hi_s);
    }
    return sq8_total(lo, hi, lo_s, hi_s);
}
#endif

/* ---- mdev's inner sums beyond the 32-bit squares ------------------------------------------
 *
 * Where S's a-priori bound 2 m^2 max|count| passes 2^31 (no ENG_T32 form), the fast path forms
 * S_{j+1} = S_j + H_j in 64 bits and sums S^2 exactly a block at a time, with a check made after
 * the fact instead of an a-priori bound: H is exact (|H| <= 4 m max|count| < 2^58 in a fast
 * job), so if the block starts with S in [-2^62, 2^62) and every S the block computes mod 2^64
 * is in it too, each true S_i = S_{i-1} + H_i lies in (-2^63, 2^63) and is the computed one
 * (induction). A block that fails the check is done term by term in 128 bits (eng_add_s2: its
 * terms of 2^64 and more continue in long double, in order, as in the general path); one that
 * passes adds only exact squares of at most 2^124, whose sum over fewer than 2^63 terms stays
 * below 2^187: the 192-bit block sum added to the exact part is the value the term-by-term adds
 * give. Kernels: s2_gen (one term after the other, any CPU) and, where the CPU has AVX-512 with
 * IFMA and eng_set_scan allows, s2_ifma. */

#define ENG_S2_MAX ((uint64_t)1 << 62)
/* Counts below this let H take the 32-bit changes from one exact H per block (h32x). */
#define ENG_H32X_MAX ((uint64_t)1 << 16)

/* Adds v 2^k (0 < k < 128) to a 192-bit sum that stays below 2^192. */
static inline void u192_add_shl(eng_u192_t *acc, u128_t v, unsigned k)
{
    eng_u192_t t = {v << k, (uint64_t)(v >> (128u - k))};
    unsigned o = 0;
    eng_add_u192(acc, &t, &o, 1u); /* the sums here stay below 2^192: o stays 0 */
}

/* The running state of a block: S mod 2^64, the OR of S + 2^62 (bit 63 set: some S outside
 * [-2^62, 2^62)), the sum of S^2 (lo + hi 2^128). */
typedef struct {
    uint64_t s, out_of, hi;
    u128_t lo;
} s2_acc_t;

static inline void s2_term(s2_acc_t *a, uint64_t h)
{
    a->s += h;
    a->out_of |= a->s + ENG_S2_MAX;
    const u128_t q = (u128_t)((s128_t)(int64_t)a->s * (int64_t)a->s), t = a->lo + q;
    a->hi += t < q;
    a->lo = t;
}

/* 0 and the block's sum and last S, or 1 (nothing written) if the check failed. */
static int s2_end(const s2_acc_t *a, int64_t *S, eng_u192_t *out)
{
    if (a->out_of >> 63) {
        return 1;
    }
    out->lo = a->lo;
    out->hi = a->hi;
    *S = (int64_t)a->s;
    return 0;
}

/* H from the 32-bit copies: hb + the 32-bit change of x2 - 3 x1 + 3 x0 - xm from h0 (sign-
 * extended). With hb = h0 = 0 it is the 32-bit H itself (t32h: below 2^31, the true one); with
 * hb the exact H of the block's first term and h0 its 32-bit value, the true H of a block whose
 * changes stay below 2^31 (h32x: max|count| < 2^16, see "mdev and ohdev together"). */
static inline int64_t h_from32(uint32_t xm, uint32_t x0, uint32_t x1, uint32_t x2, int64_t hb,
                               uint32_t h0)
{
    return hb + (int32_t)((x2 - 3u * x1 + 3u * x0 - xm) - h0);
}

/* sum of S_i^2, S_i = S_{i-1} + H_i (H_i = x2 - 3 x1 + 3 x0 - xm, i < n; S_{-1} = *S) into *out
 * and S_{n-1} into *S; returns 1 (nothing written) if some S_i is outside [-2^62, 2^62) (see
 * above). wide: the pointers are the 64-bit phase values; else their 32-bit copies and H is
 * h_from32(.., hb, h0) (t32h or h32x), so the 64-bit values need not be built for it. The test
 * of wide is hoisted out of the loop (-O3 unswitches it). */
static int s2_gen(const void *pm, const void *p0, const void *p1, const void *p2, int wide,
                  size_t n, int64_t hb, uint32_t h0, int64_t *S, eng_u192_t *out)
{
    const uint64_t *xm = pm, *x0 = p0, *x1 = p1, *x2 = p2;
    const uint32_t *ym = pm, *y0 = p0, *y1 = p1, *y2 = p2;
    s2_acc_t a = {(uint64_t)*S, 0, 0, 0};
    if (wide) {
        for (size_t i = 0; i < n; i++) {
            s2_term(&a, x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]);
        }
    } else if (hb == 0 && h0 == 0u) { /* (t32h; h_from32 gives the same: 2 operations a term
                                         fewer) */
        for (size_t i = 0; i < n; i++) {
            s2_term(&a, (uint64_t)(int64_t)(int32_t)(y2[i] - 3u * y1[i] + 3u * y0[i] - ym[i]));
        }
    } else {
        for (size_t i = 0; i < n; i++) {
            s2_term(&a, (uint64_t)h_from32(ym[i], y0[i], y1[i], y2[i], hb, h0));
        }
    }
    return s2_end(&a, S, out);
}

#if defined(ENG_SCAN_AVX2)
/* s2_gen 8 terms at a time (AVX-512F and IFMA, chosen at run time: worker_kernels). H in 64-bit
 * lanes, S by a prefix sum within the vector (three shifted adds) plus the running start, |S| by
 * VPABSQ, split into u = uh 2^52 + ul (ul < 2^52, uh <= 2^10 as |S| <= 2^62), and
 *     u^2 = ul^2 + 2 uh ul 2^52 + uh^2 2^104
 * from 52 x 52-bit products (VPMADD52LUQ/HUQ: the low and the high 52 bits of each product added
 * to a 64-bit lane): ul^2 = B 2^52 + A, uh ul = D 2^52 + C, uh^2 = E, each part below 2^52. A
 * lane sums at most ENG_BLK / 8 = 2^9 of each, below 2^61: no carry out, and the block's sum is
 * assembled exactly. About 2.5 times the scalar loop's speed on the x86-64 VM it was written on
 * (an AVX2 form with 32 x 32-bit products was no faster than the scalar loop there). */
typedef struct {
    __m512i run, big, A, B, C, D, E;
} s2v_t;

__attribute__((target("avx512f,avx512ifma"))) static inline void s2v_init(s2v_t *v, int64_t S)
{
    v->run = _mm512_set1_epi64((long long)S);
    v->big = v->A = v->B = v->C = v->D = v->E = _mm512_setzero_si512();
}

__attribute__((target("avx512f,avx512ifma"))) static inline void s2v_sq(s2v_t *v, __m512i s);

/* The next 8 S from 8 H: the running S plus the prefix sums of the H. */
__attribute__((target("avx512f,avx512ifma"))) static inline __m512i s2v_next(s2v_t *v, __m512i h)
{
    const __m512i z = _mm512_setzero_si512();
    __m512i p = _mm512_add_epi64(h, _mm512_alignr_epi64(h, z, 7));
    p = _mm512_add_epi64(p, _mm512_alignr_epi64(p, z, 6));
    p = _mm512_add_epi64(p, _mm512_alignr_epi64(p, z, 4)); /* h0, h0+h1, .., h0+..+h7 */
    const __m512i s = _mm512_add_epi64(v->run, p);
    v->run = _mm512_add_epi64(v->run, _mm512_permutexvar_epi64(_mm512_set1_epi64(7), p));
    return s;
}

__attribute__((target("avx512f,avx512ifma"))) static inline void s2v_add(s2v_t *v, __m512i h)
{
    s2v_sq(v, s2v_next(v, h));
}

/* The squares of 8 terms of magnitude at most 2^62 into the lane sums (and the check). */
__attribute__((target("avx512f,avx512ifma"))) static inline void s2v_sq(s2v_t *v, __m512i s)
{
    const __m512i m52 = _mm512_set1_epi64((long long)(((uint64_t)1 << 52) - 1u));
    const __m512i u = _mm512_abs_epi64(s);
    v->big = _mm512_or_si512(v->big, _mm512_add_epi64(s, _mm512_set1_epi64((long long)ENG_S2_MAX)));
    const __m512i uh = _mm512_srli_epi64(u, 52), ul = _mm512_and_si512(u, m52);
    v->A = _mm512_madd52lo_epu64(v->A, ul, ul);
    v->B = _mm512_madd52hi_epu64(v->B, ul, ul);
    v->C = _mm512_madd52lo_epu64(v->C, uh, ul);
    v->D = _mm512_madd52hi_epu64(v->D, uh, ul);
    v->E = _mm512_madd52lo_epu64(v->E, uh, uh);
}

/* The lanes into the scalar state (the tail goes on with s2_term) and their parts: summed in
 * uint64 (GCC's _mm512_reduce_add_epi64 adds them as signed values, which may overflow:
 * undefined behaviour, although the hardware wraps). */
__attribute__((target("avx512f,avx512ifma"))) static void s2v_lanes(const s2v_t *v, s2_acc_t *a,
                                                                    uint64_t tot[5])
{
    uint64_t l[7][8];
    _mm512_storeu_si512((void *)l[0], v->run);
    _mm512_storeu_si512((void *)l[1], v->big);
    _mm512_storeu_si512((void *)l[2], v->A);
    _mm512_storeu_si512((void *)l[3], v->B);
    _mm512_storeu_si512((void *)l[4], v->C);
    _mm512_storeu_si512((void *)l[5], v->D);
    _mm512_storeu_si512((void *)l[6], v->E);
    a->s = l[0][0];
    a->out_of = 0;
    a->hi = 0;
    a->lo = 0;
    for (unsigned q = 0; q < 5; q++) {
        tot[q] = 0;
    }
    for (unsigned k = 0; k < 8; k++) {
        a->out_of |= l[1][k];
        for (unsigned q = 0; q < 5; q++) {
            tot[q] += l[2 + q][k];
        }
    }
}

/* s2_end with the lanes' parts added: A + (B + 2 C) 2^52 + (2 D + E) 2^104. */
static int s2v_end(const s2_acc_t *a, const uint64_t tot[5], int64_t *S, eng_u192_t *out)
{
    eng_u192_t r;
    if (s2_end(a, S, &r) != 0) {
        return 1;
    }
    unsigned o = 0;
    u192_add128(&r, tot[0], &o, 1u);
    u192_add_shl(&r, (u128_t)tot[1] + 2u * (u128_t)tot[2], 52);
    u192_add_shl(&r, 2u * (u128_t)tot[3] + tot[4], 104);
    *out = r;
    return 0;
}

/* The bases of a block's terms from the 32-bit copies (h_from32; D alike: db + the 32-bit
 * change of x2 - 2 x1 + x0 from d0). */
typedef struct {
    int64_t hb, db;
    uint32_t h0, d0;
    int s52; /* every S of the block below 2^52 a priori (sh_ifma) */
} base32_t;

/* The square of 8 terms of magnitude below 2^52 into two lane sums: ql + qh 2^52 from one
 * 52 x 52-bit product's low and high halves (VPMADD52LUQ/HUQ), each below 2^52. */
__attribute__((target("avx512f,avx512ifma"))) static inline void sq52(__m512i x, __m512i *ql,
                                                                     __m512i *qh)
{
    const __m512i u = _mm512_abs_epi64(x);
    *ql = _mm512_madd52lo_epu64(*ql, u, u);
    *qh = _mm512_madd52hi_epu64(*qh, u, u);
}

/* The exact sum of sq52's lane sums. */
__attribute__((target("avx512f,avx512ifma"))) static u128_t sq52_total(__m512i ql, __m512i qh)
{
    uint64_t l[2][8], sl = 0, sh = 0;
    _mm512_storeu_si512((void *)l[0], ql);
    _mm512_storeu_si512((void *)l[1], qh);
    for (unsigned k = 0; k < 8; k++) {
        sl += l[0][k];
        sh += l[1][k];
    }
    return sl + ((u128_t)sh << 52);
}

/* One pass over a block's 32-bit copies for mdev's S (want_s: s2_gen's sums, check and last S),
 * ohdev's H^2 (want_h: their exact sum into *sh) and oadev's D^2 (want_d: into *sd), with
 * H = h_from32(.., hb, h0) and D alike in 64-bit lanes (the 32-bit term widened with its sign,
 * VPMOVSXDQ, plus the base): the terms are loaded and formed once for all ("mdev and ohdev
 * together"; D shares x0 - x1 with H). |H| and |D| are below 2^52 a priori (t32h, t32d, or the
 * bounds 4 m max|count| and 2 m max|count| below 2^52 of h32x and fuse_d), so each square is
 * sq52's two parts below 2^52: a lane sums at most ENG_BLK / 8 = 2^9 of each, and all of them
 * stay below 2^12 x 2^52 = 2^64, so the 64-bit sums of the lanes are exact, and the block's sum
 * (below 2^12 x 2^104) is assembled in 128 bits. s52: the caller has bounded every S of the
 * block below 2^52 a priori (|S| before it plus n times H's bound 4 m max|count|), so S takes
 * the same two parts (into s2v_t's A and B: C, D and E stay 0) and needs no check (its range
 * OR stays 0): 7 of the loop's 43 instructions fewer. Inlined with constant flags into each
 * kernel below. */
__attribute__((target("avx512f,avx512ifma"), always_inline)) static inline int
sh_ifma(const uint32_t *ym, const uint32_t *y0, const uint32_t *y1, const uint32_t *y2, size_t n,
        const base32_t *bs, int want_s, int want_h, int want_d, int s52, int64_t *S,
        eng_u192_t *out, u128_t *sh, u128_t *sd)
{
    s2v_t v;
    s2v_init(&v, want_s ? *S : 0);
    const __m256i vh0 = _mm256_set1_epi32((int)bs->h0), vd0 = _mm256_set1_epi32((int)bs->d0);
    const __m512i hb = _mm512_set1_epi64((long long)bs->hb),
                  db = _mm512_set1_epi64((long long)bs->db);
    __m512i ql = _mm512_setzero_si512(), qh = _mm512_setzero_si512();
    __m512i dl = _mm512_setzero_si512(), dh = _mm512_setzero_si512();
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i a = _mm256_loadu_si256((const __m256i *)(const void *)(y2 + i));
        const __m256i c = _mm256_loadu_si256((const __m256i *)(const void *)(y1 + i));
        const __m256i t =
            _mm256_sub_epi32(_mm256_loadu_si256((const __m256i *)(const void *)(y0 + i)), c);
        if (want_d) { /* D = (x2 - x1) + (x0 - x1) */
            const __m256i d32 = _mm256_add_epi32(_mm256_sub_epi32(a, c), t);
            sq52(_mm512_add_epi64(db, _mm512_cvtepi32_epi64(_mm256_sub_epi32(d32, vd0))), &dl,
                 &dh);
        }
        if (want_h || want_s) { /* H = x2 - xm + 3 (x0 - x1) */
            const __m256i h32 = _mm256_add_epi32(
                _mm256_sub_epi32(a, _mm256_loadu_si256((const __m256i *)(const void *)(ym + i))),
                _mm256_add_epi32(_mm256_add_epi32(t, t), t));
            const __m512i h =
                _mm512_add_epi64(hb, _mm512_cvtepi32_epi64(_mm256_sub_epi32(h32, vh0)));
            if (want_h) {
                sq52(h, &ql, &qh);
            }
            if (want_s && s52) {
                sq52(s2v_next(&v, h), &v.A, &v.B);
            } else if (want_s) {
                s2v_add(&v, h);
            }
        }
    }
    s2_acc_t acc;
    uint64_t tot[5];
    s2v_lanes(&v, &acc, tot);
    u128_t q = want_h ? sq52_total(ql, qh) : 0, qd = want_d ? sq52_total(dl, dh) : 0;
    for (; i < n; i++) {
        const int64_t h = h_from32(ym[i], y0[i], y1[i], y2[i], bs->hb, bs->h0);
        const int64_t d = bs->db + (int32_t)((y2[i] - 2u * y1[i] + y0[i]) - bs->d0);
        if (want_h) {
            q += (u128_t)((s128_t)h * h);
        }
        if (want_d) {
            qd += (u128_t)((s128_t)d * d);
        }
        if (want_s) {
            s2_term(&acc, (uint64_t)h);
        }
    }
    if (want_h) {
        *sh = q;
    }
    if (want_d) {
        *sd = qd;
    }
    return want_s ? s2v_end(&acc, tot, S, out) : 0;
}

/* s2_gen so (the 32-bit copies: sh_ifma). */
__attribute__((target("avx512f,avx512ifma"))) static int s2_ifma(const void *pm, const void *p0,
                                                                 const void *p1, const void *p2,
                                                                 int wide, size_t n, int64_t hb,
                                                                 uint32_t h0, int64_t *S,
                                                                 eng_u192_t *out)
{
    if (!wide) {
        const base32_t bs = {hb, 0, h0, 0u, 0};
        return sh_ifma(pm, p0, p1, p2, n, &bs, 1, 0, 0, 0, S, out, NULL, NULL);
    }
    const uint64_t *xm = pm, *x0 = p0, *x1 = p1, *x2 = p2;
    s2v_t v;
    s2v_init(&v, *S);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        /* H = x2 - xm + 3 (x0 - x1) */
        const __m512i t = _mm512_sub_epi64(_mm512_loadu_si512((const void *)(x0 + i)),
                                           _mm512_loadu_si512((const void *)(x1 + i)));
        s2v_add(&v, _mm512_add_epi64(_mm512_sub_epi64(_mm512_loadu_si512((const void *)(x2 + i)),
                                                      _mm512_loadu_si512((const void *)(xm + i))),
                                     _mm512_add_epi64(_mm512_add_epi64(t, t), t)));
    }
    s2_acc_t acc;
    uint64_t tot[5];
    s2v_lanes(&v, &acc, tot);
    for (; i < n; i++) {
        s2_term(&acc, x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]);
    }
    return s2v_end(&acc, tot, S, out);
}

/* mdev's S of a block with ohdev's H^2 (sh != NULL) and oadev's D^2 (sd != NULL), at least one
 * of them (sh_ifma: those sums are written whatever S's check gives). */
__attribute__((target("avx512f,avx512ifma"))) static int
s2hd_ifma(const uint32_t *ym, const uint32_t *y0, const uint32_t *y1, const uint32_t *y2,
          size_t n, const base32_t *bs, int64_t *S, eng_u192_t *out, u128_t *sh, u128_t *sd)
{
    if (bs->s52) {
        if (sh != NULL && sd != NULL) {
            return sh_ifma(ym, y0, y1, y2, n, bs, 1, 1, 1, 1, S, out, sh, sd);
        }
        if (sh != NULL) {
            return sh_ifma(ym, y0, y1, y2, n, bs, 1, 1, 0, 1, S, out, sh, NULL);
        }
        return sh_ifma(ym, y0, y1, y2, n, bs, 1, 0, 1, 1, S, out, NULL, sd);
    }
    if (sh != NULL && sd != NULL) {
        return sh_ifma(ym, y0, y1, y2, n, bs, 1, 1, 1, 0, S, out, sh, sd);
    }
    if (sh != NULL) {
        return sh_ifma(ym, y0, y1, y2, n, bs, 1, 1, 0, 0, S, out, sh, NULL);
    }
    return sh_ifma(ym, y0, y1, y2, n, bs, 1, 0, 1, 0, S, out, NULL, sd);
}

/* ohdev's H^2 alone (sh_ifma). */
__attribute__((target("avx512f,avx512ifma"))) static u128_t
h2_ifma(const uint32_t *ym, const uint32_t *y0, const uint32_t *y1, const uint32_t *y2, size_t n,
        int64_t hb, uint32_t h0)
{
    const base32_t bs = {hb, 0, h0, 0u, 0};
    u128_t q;
    (void)sh_ifma(ym, y0, y1, y2, n, &bs, 0, 1, 0, 0, NULL, NULL, &q, NULL);
    return q;
}

/* The lane sums of s2v_sq as one sum, below 2^128 for terms below 2^58 (a fast job's bounds). */
static u128_t sqv_total(const uint64_t tot[5])
{
    return tot[0] + (((u128_t)tot[1] + 2u * (u128_t)tot[2]) << 52) +
           ((2u * (u128_t)tot[3] + tot[4]) << 104);
}

/* The sum of D^2 over a block of block_d32x's terms beyond 2^31, D = D0 + the 32-bit change
 * (sign-extended) from the block's first D, 8 at a time (the 128-bit loop elsewhere). */
__attribute__((target("avx512f,avx512ifma"))) static u128_t sq_d32x_ifma(const uint32_t *x0,
                                                                         const uint32_t *x1,
                                                                         const uint32_t *x2,
                                                                         size_t n, int64_t D0)
{
    const uint32_t d0 = x2[0] - 2u * x1[0] + x0[0];
    const __m256i v0 = _mm256_set1_epi32((int)d0);
    const __m512i b = _mm512_set1_epi64((long long)D0);
    s2v_t v;
    s2v_init(&v, 0);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i a = _mm256_loadu_si256((const __m256i *)(const void *)(x2 + i));
        const __m256i c = _mm256_loadu_si256((const __m256i *)(const void *)(x1 + i));
        const __m256i e = _mm256_loadu_si256((const __m256i *)(const void *)(x0 + i));
        const __m256i u = _mm256_sub_epi32(_mm256_add_epi32(_mm256_sub_epi32(a, c),
                                                            _mm256_sub_epi32(e, c)), v0);
        s2v_sq(&v, _mm512_add_epi64(b, _mm512_cvtepi32_epi64(u)));
    }
    s2_acc_t acc;
    uint64_t tot[5];
    s2v_lanes(&v, &acc, tot);
    u128_t sd = sqv_total(tot);
    for (; i < n; i++) {
        const int64_t d = (int64_t)add_s32((uint64_t)D0, (x2[i] - 2u * x1[i] + x0[i]) - d0);
        sd += (u128_t)((s128_t)d * d);
    }
    return sd;
}

/* The sum of H^2 over a block of 64-bit phase values, 8 at a time (ohdev beyond 2^31). */
__attribute__((target("avx512f,avx512ifma"))) static u128_t sq_h64_ifma(const uint64_t *xm,
                                                                        const uint64_t *x0,
                                                                        const uint64_t *x1,
                                                                        const uint64_t *x2,
                                                                        size_t n)
{
    s2v_t v;
    s2v_init(&v, 0);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m512i t = _mm512_sub_epi64(_mm512_loadu_si512((const void *)(x0 + i)),
                                           _mm512_loadu_si512((const void *)(x1 + i)));
        s2v_sq(&v, _mm512_add_epi64(_mm512_sub_epi64(_mm512_loadu_si512((const void *)(x2 + i)),
                                                     _mm512_loadu_si512((const void *)(xm + i))),
                                    _mm512_add_epi64(_mm512_add_epi64(t, t), t)));
    }
    s2_acc_t acc;
    uint64_t tot[5];
    s2v_lanes(&v, &acc, tot);
    u128_t sh = sqv_total(tot);
    for (; i < n; i++) {
        const int64_t h = (int64_t)(x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]);
        sh += (u128_t)((s128_t)h * h);
    }
    return sh;
}
#endif

/* The worker's kernels: the AVX2 ones where the CPU has them and eng_set_scan allows. */
static void worker_kernels(worker_t *w, const eng_t *e)
{
    w->scan32 = scan32_gen;
    w->scan16 = NULL;
    w->sq32_d = sq32_d_gen;
    w->sq32_h = sq32_h_gen;
    w->s2 = s2_gen;
#if defined(ENG_SCAN_AVX2)
    if (e->scan == ENG_SCAN_AUTO && __builtin_cpu_supports("avx2")) {
        w->scan32 = scan32_avx2;
        w->scan16 = scan16_avx2;
        w->sq32_d = sq32_d_avx2;
        w->sq32_h = sq32_h_avx2;
    }
    if (e->scan == ENG_SCAN_AUTO && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512ifma")) {
        w->s2 = s2_ifma;
        w->ifma = 1;
    }
#else
    (void)e;
#endif
}

/* 1 if job J reads the phase at offset -m (the Hadamard and modified terms; the general path
 * forms H whatever is asked): else that stream is neither made nor filled for it. */
static int job_reads_m(const job_t *J)
{
    return !J->fast || J->hdev || J->ohdev || J->md;
}

/* 1 if job J reads the streams' 64-bit values: the general path, and the terms of a fast job
 * whose bounds pass 2^31 (D and H within it are formed from the 32-bit copies, D beyond it by
 * block_d32x, mdev's S below its 32-bit bound from the window's Y). */
static int job_reads64(const job_t *J)
{
    const int d64 = !J->t32d && !J->d32x, h64 = !J->t32h && !J->h32x;
    return !J->fast || ((J->adev || J->d2) && d64) || ((J->hdev || J->ohdev) && h64) ||
           (J->md && !J->t32s && (d64 || h64));
}

/* The range of D_n - D_0 over a block (n < cnt <= ENG_BLK) from the 32-bit copies, biased by
 * 2^31 (the differences are below 2^31 in magnitude: block_d32x), so unsigned min and max give
 * it, vectorised. */
ENG_VEC_CLONES static void span_d(const uint32_t *restrict x0, const uint32_t *restrict x1,
                                  const uint32_t *restrict x2, size_t n, uint32_t *lo,
                                  uint32_t *hi)
{
    const uint32_t d0 = x2[0] - 2u * x1[0] + x0[0];
    uint32_t mn = UINT32_MAX, mx = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t b = (x2[i] - 2u * x1[i] + x0[i]) - d0 + 0x80000000u;
        mn = b < mn ? b : mn;
        mx = b > mx ? b : mx;
    }
    *lo = mn;
    *hi = mx;
}

/* The sum of D^2 over a block when D's a-priori bound passes 2^31 (the 32-bit squares would not
 * be exact for every term) but max|count| is below ENG_SCAN_MAX: every D_n of the block is
 * D_0 plus the change over at most ENG_BLK - 1 positions, which is the difference of three
 * phase differences with coefficients 1, 2, 1 over as many counts, below 4 x 2^12 x 2^17 = 2^31:
 * its 32-bit value gives it. D_0 is exact from the streams' 64-bit block values (x64_at). If
 * every D_n is within 2^31 (from the range of the changes) the 32-bit squares take the block;
 * else each D_n = D_0 + change is squared in 128 bits (below 2^116: a fast job's bound). So the
 * 64-bit stream values are never needed for D (job_reads64). */
static u128_t sq_d_from32(const worker_t *w, const uint32_t *x0, const uint32_t *x1,
                          const uint32_t *x2, size_t cnt, int64_t D0);

/* The sum of the n <= ENG_BLK signed 32-bit changes (x2 - 2 x1 + x0) - d0 (each below 2^31 in
 * magnitude: their sum below 2^43), vectorised (mdev's S_0 from D's 32-bit form). */
ENG_VEC_CLONES static int64_t sum_d_change(const uint32_t *restrict x0, const uint32_t *restrict x1,
                                           const uint32_t *restrict x2, size_t n, uint32_t d0)
{
    int64_t acc = 0;
    for (size_t i = 0; i < n; i++) {
        acc += (int32_t)((x2[i] - 2u * x1[i] + x0[i]) - d0);
    }
    return acc;
}

/* The 64-bit phase at element i of the buffer r refers to (x64_at). */
static inline uint64_t ref64_at(const worker_t *w, sref_t r, uint64_t i)
{
    const stream_t *s = &w->st[r.st];
    return x64_at(s, s->base + r.delta + (size_t)i);
}

/* The exact D and H at element i of job J's buffers (block_d32x's D_0, and h32x's H at the
 * block's first H), from the streams' anchors. */
static int64_t job_d_at(const worker_t *w, const job_t *J, uint64_t i)
{
    return (int64_t)(ref64_at(w, J->r[3], i) - 2u * ref64_at(w, J->r[2], i) +
                     ref64_at(w, J->r[1], i));
}

static int64_t job_h_at(const worker_t *w, const job_t *J, uint64_t i)
{
    return (int64_t)(ref64_at(w, J->r[3], i) - 3u * ref64_at(w, J->r[2], i) +
                     3u * ref64_at(w, J->r[1], i) - ref64_at(w, J->r[0], i));
}

static u128_t block_d32x(const worker_t *w, const job_t *J, size_t cnt, int64_t D0)
{
    return sq_d_from32(w, sbuf32(w, J->r[1]), sbuf32(w, J->r[2]), sbuf32(w, J->r[3]), cnt, D0);
}

/* The sum of squares of the n <= ENG_BLK terms x2 - 2 x1 + x0 whose 32-bit copies are given,
 * the first one's exact value D0 known, every term's change from it below 2^31 in magnitude
 * and every term below 2^58 (block_d32x says why; totdev_end's reflected terms alike). */
static u128_t sq_d_from32(const worker_t *w, const uint32_t *x0, const uint32_t *x1,
                          const uint32_t *x2, size_t cnt, int64_t D0)
{
    uint32_t lo, hi;
    span_d(x0, x1, x2, cnt, &lo, &hi);
    const int64_t top = (int64_t)1 << 31;
    if (D0 + ((int64_t)lo - top) >= -top && D0 + ((int64_t)hi - top) <= top) {
        return w->sq32_d(x0, x1, x2, cnt);
    }
#if defined(ENG_SCAN_AVX2)
    if (w->ifma) {
        return sq_d32x_ifma(x0, x1, x2, cnt, D0);
    }
#endif
    const uint32_t d0 = x2[0] - 2u * x1[0] + x0[0];
    u128_t sd = 0;
    for (size_t i = 0; i < cnt; i++) {
        const uint32_t u = (x2[i] - 2u * x1[i] + x0[i]) - d0;
        const int64_t d = (int64_t)add_s32((uint64_t)D0, u);
        sd += (u128_t)((s128_t)d * d);
    }
    return sd;
}

/* The walk positions [n0, n1) of one m (element i of every buffer is position n0 + i): every
 * statistic term by term, each square with the add its bound needs (the general path). */
static void job_block_general(const worker_t *w, job_t *J, uint64_t n0, uint64_t n1)
{
    const uint64_t m = J->m, cnt = n1 - n0;
    const uint64_t *xm = sbuf(w, J->r[0]), *x0 = sbuf(w, J->r[1]), *x1 = sbuf(w, J->r[2]),
                   *x2 = sbuf(w, J->r[3]);
    const int d2 = J->d2, ohd = J->ohdev, md = J->md_seg;
    const unsigned bits_d2 = ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV);
    u128_t sd = 0, sh = 0;
    eng_s2_t mds = J->A.md; /* in locals: no store-to-load round trip per term */
    s128_t S = J->S;
    uint64_t cd = J->cd;
    for (uint64_t i = 0; i < cnt; i++) {
        const uint64_t n = n0 + i;
        int64_t d = (int64_t)(x2[i] - 2u * x1[i] + x0[i]);
        if (d2) {
            if (J->chk_d) {
                eng_add_sq(&J->seg_d2, d, &J->seg_ovf, bits_d2);
            } else {
                sd += (u128_t)((s128_t)d * d);
            }
        }
        int64_t h = 0;
        if (n >= m) {
            h = (int64_t)(x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]); /* H_{n-m} */
            if (ohd) {
                if (J->chk_h) {
                    eng_add_sq(&J->A.s[ENG_OHDEV], h, &J->A.ovf, ENG_BIT(ENG_OHDEV));
                } else {
                    sh += (u128_t)((s128_t)h * h);
                }
            }
        }
        if (cd == 0) {
            if (J->adev) {
                eng_add_sq(&J->A.s[ENG_ADEV], d, &J->A.ovf, ENG_BIT(ENG_ADEV));
            }
            if (J->hdev && n >= m) {
                eng_add_sq(&J->A.s[ENG_HDEV], h, &J->A.ovf, ENG_BIT(ENG_HDEV));
            }
            cd = m;
        }
        cd--;
        if (md) {
            if (n < m) {
                S += d;
                if (n == m - 1) {
                    eng_add_s2(&mds, S); /* S_0 */
                }
            } else {
                S += h;
                eng_add_s2(&mds, S); /* S_{n-m+1} */
            }
        }
    }
    J->A.md = mds;
    J->S = S;
    J->cd = cd;
    if (d2 && !J->chk_d) {
        u192_add128(&J->seg_d2, sd, &J->seg_ovf, bits_d2);
    }
    if (ohd && !J->chk_h) {
        u192_add128(&J->A.s[ENG_OHDEV], sh, &J->A.ovf, ENG_BIT(ENG_OHDEV));
    }
}

/* ---- mdev and ohdev together ----------------------------------------------------------------
 *
 * mdev's S_{j+1} = S_j + H_j and ohdev's H_j^2 take the same H at the same walk positions, so
 * where the CPU has the IFMA kernels one pass over a block's four 32-bit buffers forms each H
 * once and gives both sums, and oadev's D^2 with them (s2hd_ifma; before, sq32_h, sq32_d and
 * s2_ifma each loaded and formed their terms).
 * The 32-bit copies give H where its a-priori bound 4 m max|count| is below 2^31 (t32h) and,
 * beyond it while max|count| < 2^16 (h32x), as H_i = H_0 + (the 32-bit change from H_0), with H_0
 * the block's first H exact from the streams' anchors (x64_at): four phase changes over fewer
 * than 2^12 positions with coefficients 1, 3, 3, 1, below 8 x 2^12 x 2^16 = 2^31 (small_h32's
 * rule). D likewise from one exact D_0 per block below 2^17 (d32x). So with the TG-8A's int16
 * counts no statistic of a job with block sums reads the streams' 64-bit values, and those are
 * not built (job_reads64: widen_phase had been 6 % of all seven at 1e8). */

/* The walk positions [n0, n1) of one m when the bounds of D and H allow block sums (chk_d and
 * chk_h not set): the non-overlapped terms first (every m-th position), then one loop for each
 * overlapped sum, whose squares go to exact block sums. mdev's inner sums: from the window's Y
 * below the 32-bit bound (t32s), else a block at a time in 64 bits with the check after the fact
 * ("mdev's inner sums"), term by term in 128 bits for a block that fails it; with ohdev's
 * squares in the same pass where both are asked for ("mdev and ohdev together"). */
static void job_block_fast(const worker_t *w, job_t *J, uint64_t n0, uint64_t n1)
{
    const uint64_t m = J->m;
    const uint64_t *xm = sbuf(w, J->r[0]), *x0 = sbuf(w, J->r[1]), *x1 = sbuf(w, J->r[2]),
                   *x2 = sbuf(w, J->r[3]);
    const uint32_t *ym = sbuf32(w, J->r[0]), *y0 = sbuf32(w, J->r[1]), *y1 = sbuf32(w, J->r[2]),
                   *y2 = sbuf32(w, J->r[3]);
    const unsigned bits_d2 = ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV);
    const int d2 = J->d2, ohd = J->ohdev, md = J->md_seg;
    const uint64_t cnt = n1 - n0;
    /* positions [0, i0) have n < m: no H yet, mdev's first inner sum is being formed */
    const uint64_t i0 = n0 < m ? min64(m - n0, cnt) : 0;
    /* D and H from the 32-bit copies where their bounds are below 2^31 (base 0: the 32-bit
     * value is the term), or beyond it from the block's first term exact (d32x, h32x); the
     * 64-bit values are then not built for them (job_reads64) */
    const int d32 = J->t32d || J->d32x, h32 = J->t32h || J->h32x;
    const int dx = J->d32x && (J->adev || d2 || md);
    const int hx = J->h32x && (J->hdev || ohd || md) && i0 < cnt;
    const int64_t db = dx ? job_d_at(w, J, 0) : 0;
    const uint32_t d0 = dx ? y2[0] - 2u * y1[0] + y0[0] : 0u;
    const int64_t hb = hx ? job_h_at(w, J, i0) : 0;
    const uint32_t h0 = hx ? y2[i0] - 3u * y1[i0] + 3u * y0[i0] - ym[i0] : 0u;
#define ENG_D_AT(i)                                                                             \
    (d32 ? db + (int32_t)((y2[i] - 2u * y1[i] + y0[i]) - d0)                                     \
         : (int64_t)(x2[i] - 2u * x1[i] + x0[i]))
#define ENG_H_AT(i)                                                                             \
    (h32 ? h_from32(ym[i], y0[i], y1[i], y2[i], hb, h0)                                          \
         : (int64_t)(x2[i] - 3u * x1[i] + 3u * x0[i] - xm[i]))
    if (J->adev || J->hdev) {
        /* block sums, as for the overlapped terms (the same bounds: chk_d and chk_h not set) */
        u128_t sa = 0, sb = 0;
        uint64_t n = n0 + J->cd;
        if (J->t32h) { /* (then t32d too) */
            for (; n < n1; n += m) {
                const uint64_t i = n - n0;
                const int64_t d = (int32_t)(y2[i] - 2u * y1[i] + y0[i]);
                sa += (u128_t)((s128_t)d * d);
                if (J->hdev && n >= m) {
                    const int64_t h = (int32_t)(y2[i] - 3u * y1[i] + 3u * y0[i] - ym[i]);
                    sb += (u128_t)((s128_t)h * h);
                }
            }
        } else {
            for (; n < n1; n += m) {
                const uint64_t i = n - n0;
                const int64_t d = ENG_D_AT(i);
                sa += (u128_t)((s128_t)d * d);
                if (J->hdev && n >= m) { /* (i >= i0: hb is set) */
                    const int64_t h = ENG_H_AT(i);
                    sb += (u128_t)((s128_t)h * h);
                }
            }
        }
        J->cd = n - n1;
        if (J->adev) {
            u192_add128(&J->A.s[ENG_ADEV], sa, &J->A.ovf, ENG_BIT(ENG_ADEV));
        }
        if (J->hdev) {
            u192_add128(&J->A.s[ENG_HDEV], sb, &J->A.ovf, ENG_BIT(ENG_HDEV));
        }
    }
    /* mdev's S past S_0 by the 64-bit blocks: with ohdev's H^2 and, in a block whose terms all
     * have n >= m, oadev's D^2 in the same pass (fuse) */
    const int s_blk = md && !J->t32s && i0 < cnt;
    s128_t S = J->S;
    if (s_blk && d32) {
        /* D_i = db + the 32-bit change: the i0 of them sum to i0 db + the changes' sum */
        S += (s128_t)i0 * db + sum_d_change(y0, y1, y2, (size_t)i0, d0);
        if (i0 > 0 && n0 + i0 == m) { /* (the block holds position m - 1) */
            eng_add_s2(&J->A.md, S); /* S_0 */
        }
    } else if (s_blk) {
        for (uint64_t i = 0; i < i0; i++) {
            S += ENG_D_AT(i);
            if (n0 + i == m - 1) {
                eng_add_s2(&J->A.md, S); /* S_0 */
            }
        }
    }
    const int s_try = s_blk && S >= -(s128_t)ENG_S2_MAX && S < (s128_t)ENG_S2_MAX;
    const int fuse_d = d2 && i0 == 0 && d32 && J->d52;
    const int fuse = s_try && h32 && w->ifma && (ohd || fuse_d);
    int s_done = 0; /* the block's S summed by a kernel (else term by term below) */
    eng_u192_t b;
    int64_t s64 = (int64_t)S;
    const size_t k = (size_t)(cnt - i0);
#if defined(ENG_SCAN_AVX2)
    if (fuse) {
        /* every S of the block below 2^52 a priori: |S_i| <= |S| + k 4 m max|count| */
        const u128_t s_mag = S < 0 ? -(u128_t)S : (u128_t)S;
        const base32_t bs = {hb, db, h0, d0,
                             s_mag + (u128_t)k * 4u * m * w->e->maxabs < ((u128_t)1 << 52)};
        u128_t sh = 0, sd = 0;
        s_done = s2hd_ifma(ym + i0, y0 + i0, y1 + i0, y2 + i0, k, &bs, &s64, &b,
                           ohd ? &sh : NULL, fuse_d ? &sd : NULL) == 0;
        if (ohd) {
            u192_add128(&J->A.s[ENG_OHDEV], sh, &J->A.ovf, ENG_BIT(ENG_OHDEV));
        }
        if (fuse_d) {
            u192_add128(&J->seg_d2, sd, &J->seg_ovf, bits_d2);
        }
    }
#endif
    if (d2 && !(fuse && fuse_d)) {
        u128_t sd = 0;
        if (J->d32x) {
            sd = block_d32x(w, J, (size_t)cnt, db);
        } else if (J->t32d || small_d(x0, x1, x2, (size_t)cnt)) {
            sd = w->sq32_d(y0, y1, y2, (size_t)cnt);
        } else {
            for (uint64_t i = 0; i < cnt; i++) {
                int64_t d = (int64_t)(x2[i] - 2u * x1[i] + x0[i]);
                sd += (u128_t)((s128_t)d * d);
            }
        }
        u192_add128(&J->seg_d2, sd, &J->seg_ovf, bits_d2);
    }
    if (ohd && i0 < cnt && !fuse) {
        const uint32_t *zm = ym + i0, *z0 = y0 + i0, *z1 = y1 + i0, *z2 = y2 + i0;
        u128_t sh = 0;
#if defined(ENG_SCAN_AVX2)
        if (w->ifma && h32) {
            sh = h2_ifma(zm, z0, z1, z2, k, hb, h0);
        } else
#endif
        if (J->t32h || (J->h32x && small_h32(hb, zm, z0, z1, z2, k)) ||
            (!h32 && small_h(xm + i0, x0 + i0, x1 + i0, x2 + i0, k))) {
            sh = w->sq32_h(zm, z0, z1, z2, k);
        } else {
#if defined(ENG_SCAN_AVX2)
            if (w->ifma) { /* (!h32: the 64-bit values) */
                sh = sq_h64_ifma(xm + i0, x0 + i0, x1 + i0, x2 + i0, k);
            }
#endif
            for (uint64_t i = w->ifma ? cnt : i0; i < cnt; i++) {
                const int64_t h = ENG_H_AT(i);
                sh += (u128_t)((s128_t)h * h);
            }
        }
        u192_add128(&J->A.s[ENG_OHDEV], sh, &J->A.ovf, ENG_BIT(ENG_OHDEV));
    }
    if (!md) {
        return;
    }
    if (J->t32s) {
        /* S_{n-m+1} = Y[n+2m] - 3 Y[n+m] + 3 Y[n] - Y[n-m] for n >= m - 1 (Y the running sum of
         * the phase, Y[-1] = 0): the second integral form of the inner sum, from the window */
        u128_t ss = 0;
        const uint64_t is = n0 + 1 < m ? min64(m - 1 - n0, cnt) : 0;
        if (is < cnt) {
            const stream_t *win = &w->st[J->r[1].st];
            const uint32_t *y = win->y32 + win->base + is;
            ss = w->sq32_h(y + J->r[0].delta, y + J->r[1].delta, y + J->r[2].delta,
                           y + J->r[3].delta, (size_t)(cnt - is));
        }
        unsigned o = 0;
        u192_add128(&J->A.md.exact, ss, &o, 1u);
        return;
    }
    if (!s_blk) {
        /* the whole block before S_0 is complete */
        for (uint64_t i = 0; i < cnt; i++) {
            S += ENG_D_AT(i);
            if (n0 + i == m - 1) {
                eng_add_s2(&J->A.md, S); /* S_0 */
            }
        }
        J->S = S;
        return;
    }
    /* S_{n-m+1} = S_{n-m} + H_{n-m}: a block of 64-bit S where they stay below 2^62 (see
     * "mdev's inner sums"), else term by term as the general path */
    if (s_try && !fuse) {
        s_done = (h32 ? w->s2(ym + i0, y0 + i0, y1 + i0, y2 + i0, 0, k, hb, h0, &s64, &b)
                      : w->s2(xm + i0, x0 + i0, x1 + i0, x2 + i0, 1, k, 0, 0u, &s64, &b)) == 0;
    }
    if (s_done) {
        unsigned o = 0;
        eng_add_u192(&J->A.md.exact, &b, &o, 1u); /* below 2^192: o stays 0 */
        S = s64;
    } else {
        eng_s2_t mds = J->A.md;
        for (uint64_t i = i0; i < cnt; i++) {
            S += ENG_H_AT(i);    /* H_{n-m} */
            eng_add_s2(&mds, S); /* S_{n-m+1} */
        }
        J->A.md = mds;
    }
    J->S = S;
#undef ENG_D_AT
#undef ENG_H_AT
}

/* Only non-overlapped terms (adev, hdev): the phase at n, n+m, n+2m, n+3m, stepped by m. */
static void job_strided(worker_t *w, job_t *J, uint64_t a, uint64_t L)
{
    const uint64_t m = J->m;
    uint64_t x[4];
    x[0] = phase_at(&w->x, &w->rp, a);
    for (unsigned k = 1; k < 4; k++) {
        x[k] = k * m <= L ? phase_from(&w->x, &w->rp, a, x[0], k * m) : 0;
    }
    for (uint64_t n = 0; n + 2 * m <= L; n += m) {
        int64_t d = (int64_t)(x[2] - 2u * x[1] + x[0]);
        if (J->adev) {
            eng_add_sq(&J->A.s[ENG_ADEV], d, &J->A.ovf, ENG_BIT(ENG_ADEV));
        }
        int has3 = n + 3 * m <= L;
        if (J->hdev && has3) {
            int64_t h = (int64_t)(x[3] - 3u * x[2] + 3u * x[1] - x[0]);
            eng_add_sq(&J->A.s[ENG_HDEV], h, &J->A.ovf, ENG_BIT(ENG_HDEV));
        }
        if (!has3) {
            break;
        }
        /* next: X[n+4m] = X[n+3m] + the m counts after it (unused past the segment's end) */
        uint64_t nx = x[3];
        if (n + 4 * m <= L) {
            nx += (uint64_t)rd_sum(&w->x, &w->rw[0], a + n + 3 * m, a + n + 4 * m);
        }
        x[0] = x[1];
        x[1] = x[2];
        x[2] = x[3];
        x[3] = nx;
    }
}

/* The counts [idx, idx + n) (within the record): in the reader's buffer where it holds them
 * all, else copied into buf. */
static const int32_t *counts_at(worker_t *w, rd_t *r, uint64_t idx, size_t n, int32_t *buf)
{
    uint64_t av;
    const int32_t *c = rd_get(&w->x, r, idx, &av);
    if (av >= n) {
        return c;
    }
    for (size_t t = 0; t < n;) {
        c = rd_get(&w->x, r, idx + t, &av);
        const size_t k = (size_t)min64(av, n - t);
        memcpy(buf + t, c, k * sizeof *buf);
        t += k;
    }
    return buf;
}

/* totdev_end's runs where max|count| is below ENG_SCAN_MAX and the terms' bound allows block
 * sums: the three phase sequences of a run in 32-bit copies by the streams' running sum
 * (scan32), each term t_j = V - 2 U + W' with W' = c0 - X[bw - j], so the squares are those of
 * the D terms (sq_d_from32): within a run of k <= ENG_BLK terms each sequence changes by at
 * most (k - 1) max|count| < 2^12 x 2^17, so a term's change from the run's first one is below
 * 4 x 2^29 = 2^31, and the first one is exact from the 64-bit phases kept between runs. The
 * buffers: four of ENG_BLK + 1 uint32_t in w->edge. */
static void totdev_end32(worker_t *w, uint64_t a, uint64_t m, const uint64_t b[3], uint64_t xu,
                         uint64_t xv, uint64_t xw, uint64_t c0, eng_u192_t *s, unsigned *ovf)
{
    uint32_t *U = (uint32_t *)(void *)w->edge, *V = U + ENG_BLK + 1, *G = V + ENG_BLK + 1;
    uint32_t *Wp = G + ENG_BLK + 1;
    int32_t *cb = (int32_t *)(void *)(w->edge + 3 * ENG_BLK);
    for (uint64_t j1 = 1; j1 < m; j1 += ENG_BLK) {
        const size_t k = (size_t)min64(ENG_BLK, m - j1);
        /* U[t] = X[bu + j1 - 1 + t] for t <= k (xu: X[bu + j1 - 1]); the run's are U + 1 */
        const int32_t *c = counts_at(w, &w->rw[0], a + b[0] + j1 - 1, k, cb);
        U[k] = w->scan32(U, c, k, (uint32_t)xu);
        c = counts_at(w, &w->rw[1], a + b[1] + j1 - 1, k, cb);
        V[k] = w->scan32(V, c, k, (uint32_t)xv);
        /* W'[t] = c0 - X[bw - j1 - t] = c0 - xw + (the k counts before bw - j1 + 1, from the
         * (k - t)-th last on) = c0 - xw + total - G[k - 1 - t], G the counts' running sum from
         * 0 (xw: X[bw - j1 + 1]) */
        c = counts_at(w, &w->rw[2], a + b[2] - j1 - k + 1, k, cb);
        const uint32_t total = w->scan32(G, c, k, 0u);
        const uint32_t base = (uint32_t)(c0 - xw) + total;
        for (size_t t = 0; t < k; t++) {
            Wp[t] = base - G[k - 1 - t];
        }
        /* the first term exact: each phase from its 64-bit value before the run and the
         * change over at most ENG_BLK counts (below 2^29) */
        const uint64_t u0 = add_s32(xu, U[1] - (uint32_t)xu), v0 = add_s32(xv, V[1] - (uint32_t)xv),
                       w0 = add_s32(c0 - xw, Wp[0] - (uint32_t)(c0 - xw));
        const u128_t sd = sq_d_from32(w, Wp, U + 1, V + 1, k, (int64_t)(v0 - 2u * u0 + w0));
        u192_add128(s, sd, ovf, ENG_BIT(ENG_TOTDEV));
        xu = add_s32(xu, U[k] - (uint32_t)xu);
        xv = add_s32(xv, V[k] - (uint32_t)xv);
        xw = add_s32(xw, 0u - total);
    }
}

/* One end of totdev's reflected terms, j = 1 .. m - 1 (positions from the segment start a):
 *     t_j = X[bv + j] - 2 X[bu + j] + c0 - X[bw - j]
 * given xu = X[bu], xv = X[bv], xw = X[bw]. The three phases are formed a run of ENG_BLK at a
 * time from the counts (X[bw - j] backward), then the squares summed: in 128 bits per run when
 * the terms' bound (2 m max|count|, D's) allows block sums (chk 0), else each checked. */
static void totdev_end(worker_t *w, uint64_t a, uint64_t m, const uint64_t b[3], uint64_t xu,
                       uint64_t xv, uint64_t xw, uint64_t c0, int chk, eng_u192_t *s,
                       unsigned *ovf)
{
    uint64_t *U = w->edge, *V = U + ENG_BLK, *W = V + ENG_BLK;
    int32_t *cb = (int32_t *)(void *)(W + ENG_BLK);
    const unsigned bit = ENG_BIT(ENG_TOTDEV);
    if (!chk && w->e->maxabs < ENG_SCAN_MAX && w->e->scan != ENG_SCAN_SCALAR) {
        totdev_end32(w, a, m, b, xu, xv, xw, c0, s, ovf);
        return;
    }
    for (uint64_t j1 = 1; j1 < m; j1 += ENG_BLK) {
        const size_t k = (size_t)min64(ENG_BLK, m - j1);
        const int32_t *c = counts_at(w, &w->rw[0], a + b[0] + j1 - 1, k, cb);
        for (size_t t = 0; t < k; t++) { /* U[t] = X[bu + j1 + t] */
            xu += (uint64_t)(int64_t)c[t];
            U[t] = xu;
        }
        c = counts_at(w, &w->rw[1], a + b[1] + j1 - 1, k, cb);
        for (size_t t = 0; t < k; t++) { /* V[t] = X[bv + j1 + t] */
            xv += (uint64_t)(int64_t)c[t];
            V[t] = xv;
        }
        /* W[t] = X[bw - j1 - t] = X[bw - j1 - t + 1] - c[bw - j1 - t] */
        c = counts_at(w, &w->rw[2], a + b[2] - j1 - k + 1, k, cb);
        for (size_t t = 0; t < k; t++) {
            xw -= (uint64_t)(int64_t)c[k - 1 - t];
            W[t] = xw;
        }
        if (chk) {
            for (size_t t = 0; t < k; t++) {
                eng_add_sq(s, (int64_t)(V[t] - 2u * U[t] + c0 - W[t]), ovf, bit);
            }
        } else {
            u128_t sd = 0;
            for (size_t t = 0; t < k; t++) {
                const int64_t d = (int64_t)(V[t] - 2u * U[t] + c0 - W[t]);
                sd += (u128_t)((s128_t)d * d);
            }
            u192_add128(s, sd, ovf, bit);
        }
    }
}

/* totdev's reflected terms at both ends of a segment (i = 1..m-1 and i = L-m+1..L-1; the middle
 * ones are D_n). Phase reflection: x*[-j] = 2 x[0] - x[j], x*[L+j] = 2 x[L] - x[L-j]: the term at
 * i = j is X[m+j] - 2 X[j] + 2 X[0] - X[m-j], at i = L-m+j it is X[L-2m+j] - 2 X[L-m+j] + 2 X[L]
 * - X[L-j] (totdev_end). */
static eng_u192_t totdev_edges(worker_t *w, uint64_t a, uint64_t L, uint64_t m, int chk,
                               unsigned *ovf)
{
    eng_u192_t s = {0, 0};
    if (m < 2) {
        return s;
    }
    rdctx_t *x = &w->x;
    const uint64_t x0 = phase_at(x, &w->rp, a);
    const uint64_t xm = phase_from(x, &w->rp, a, x0, m);
    const uint64_t left[3] = {0, m, m};
    totdev_end(w, a, m, left, x0, xm, xm, 2u * x0, chk, &s, ovf);
    const uint64_t xL = phase_from(x, &w->rp, a, x0, L);
    const uint64_t right[3] = {L - m, L - 2 * m, L};
    totdev_end(w, a, m, right, phase_from(x, &w->rp, a, x0, L - m),
               phase_from(x, &w->rp, a, x0, L - 2 * m), xL, 2u * xL, chk, &s, ovf);
    return s;
}

static void job_seg_end(worker_t *w, job_t *J, uint64_t a, uint64_t L)
{
    /* (mdev: nothing left, its last S was added at n = L - 2m) */
    J->A.ovf |= J->seg_ovf;
    if (J->mask & ENG_BIT(ENG_OADEV)) {
        eng_add_u192(&J->A.s[ENG_OADEV], &J->seg_d2, &J->A.ovf, ENG_BIT(ENG_OADEV));
    }
    if ((J->mask & ENG_BIT(ENG_TOTDEV)) && L >= 2) {
        unsigned o = 0;
        eng_u192_t t = totdev_edges(w, a, L, J->m, J->chk_d, &o);
        eng_add_u192(&t, &J->seg_d2, &o, ENG_BIT(ENG_TOTDEV));
        eng_add_u192(&J->A.s[ENG_TOTDEV], &t, &J->A.ovf, ENG_BIT(ENG_TOTDEV));
        J->A.ovf |= o;
    }
}

/* One segment: every active m of the batch along one walk. */
static void sweep_segment(worker_t *w, const eng_seg_t *g)
{
    const eng_t *e = w->e;
    const uint64_t a = g->start, L = g->len;
    uint64_t nmax = 0;
    for (size_t s = 0; s < w->n_st; s++) {
        w->st[s].used = 0;
        w->st[s].need64 = 0;
        w->st[s].nuse = 0;
    }
    for (size_t j = 0; j < w->n_jobs; j++) {
        job_t *J = &w->jobs[j];
        const uint64_t m = J->m;
        J->active = J->ok_m && !J->too_big && J->mask != 0 && L >= 2 * m;
        if (!J->active) {
            continue;
        }
        if (J->strided) {
            job_strided(w, J, a, L);
            J->active = 0;
            continue;
        }
        J->md_seg = J->md && L + 1 >= 3 * m;
        J->nend = L - 2 * m + 1;
        J->cd = 0;
        J->S = 0;
        J->seg_d2.lo = 0;
        J->seg_d2.hi = 0;
        J->seg_ovf = 0;
        nmax = J->nend > nmax ? J->nend : nmax;
        for (unsigned k = job_reads_m(J) ? 0u : 1u; k < 4; k++) {
            stream_t *S = &w->st[J->r[k].st];
            S->used = 1;
            S->need64 |= job_reads64(J);
            S->nuse = J->nend > S->nuse ? J->nend : S->nuse;
        }
    }
    if (nmax > 0) {
        const uint64_t x0 = phase_at(&w->x, &w->rp, a);
        for (size_t s = 0; s < w->n_st; s++) {
            stream_t *S = &w->st[s];
            if (!S->used) {
                continue;
            }
            uint64_t q = S->off < 0 ? 0 : (uint64_t)S->off;
            S->q = q;
            S->xq = q <= L ? phase_from(&w->x, &w->rp, a, x0, q) : 0;
            S->yq = 0; /* the window starts at position 0 (Y[-1] = 0) */
        }
        for (uint64_t n0 = 0; n0 < nmax; n0 += ENG_BLK) {
            for (size_t s = 0; s < w->n_st; s++) {
                stream_t *S = &w->st[s];
                if (!S->used || n0 >= S->nuse) {
                    continue; /* no m reads it from here on: its values would go unread */
                }
                if (S->window && n0 > 0) {
                    S->base += ENG_BLK;
                    if (S->base + ENG_WIN > ENG_WBUF) {
                        const size_t keep = ENG_WIN - ENG_BLK;
                        if (S->need64) {
                            memmove(S->x, S->x + S->base, keep * sizeof *S->x);
                        }
                        memmove(S->x32, S->x32 + S->base, keep * sizeof *S->x32);
                        memmove(S->a64, S->a64 + S->base / ENG_BLK,
                                keep / ENG_BLK * sizeof *S->a64);
                        if (S->y32 != NULL) {
                            memmove(S->y32, S->y32 + S->base, keep * sizeof *S->y32);
                        }
                        S->base = 0;
                    }
                    stream_fill(w, S, a, L, (int64_t)(n0 + 2 * ENG_BLK), ENG_BLK,
                                S->base + ENG_WIN - ENG_BLK);
                } else if (S->window) {
                    S->base = 0;
                    stream_fill(w, S, a, L, -(int64_t)ENG_BLK, ENG_WIN, 0);
                } else {
                    stream_fill(w, S, a, L, (int64_t)n0 + S->off, ENG_BLK, 0);
                }
            }
            for (size_t j = 0; j < w->n_jobs; j++) {
                job_t *J = &w->jobs[j];
                if (J->active && n0 < J->nend) {
                    if (J->fast) {
                        job_block_fast(w, J, n0, min64(n0 + ENG_BLK, J->nend));
                    } else {
                        job_block_general(w, J, n0, min64(n0 + ENG_BLK, J->nend));
                    }
                }
            }
            if (w->report) {
                w->done += min64(ENG_BLK, nmax - n0);
                if ((n0 / ENG_BLK) % 64u == 0) {
                    progress_report(&e->progress, "statistics, one pass per m", w->done,
                                    w->total);
                }
            }
        }
    }
    for (size_t j = 0; j < w->n_jobs; j++) {
        job_t *J = &w->jobs[j];
        if (J->active) {
            job_seg_end(w, J, a, L);
        }
    }
}

/* Sets up the streams of a batch: the window for offsets in [-ENG_BLK, 2 ENG_BLK], one stream
 * per other distinct offset. Returns 0 or -1 (out of memory). */
static int worker_streams(worker_t *w)
{
    w->n_st = 0;
    /* at most 1 + 3 per job */
    w->st = calloc(1 + 3 * w->n_jobs, sizeof *w->st);
    if (w->st == NULL) {
        return -1;
    }
    int have_window = 0;
    for (size_t j = 0; j < w->n_jobs; j++) {
        job_t *J = &w->jobs[j];
        const int64_t m = (int64_t)J->m;
        const int64_t offs[4] = {-m, 0, m, 2 * m};
        for (unsigned k = 0; k < 4; k++) {
            int64_t o = offs[k];
            if (J->strided || !J->ok_m || J->too_big || (k == 0 && !job_reads_m(J))) {
                J->r[k].st = 0;
                J->r[k].delta = 0;
                continue;
            }
            if (o >= -(int64_t)ENG_BLK && o <= 2 * (int64_t)ENG_BLK) {
                if (!have_window) {
                    stream_t *S = &w->st[w->n_st];
                    S->off = -(int64_t)ENG_BLK;
                    S->window = 1;
                    have_window = 1;
                    w->n_st++;
                }
                size_t wi = 0;
                while (!w->st[wi].window) {
                    wi++;
                }
                J->r[k].st = (unsigned)wi;
                J->r[k].delta = (uint32_t)(o + (int64_t)ENG_BLK);
                continue;
            }
            size_t i = 0;
            while (i < w->n_st && (w->st[i].window || w->st[i].off != o)) {
                i++;
            }
            if (i == w->n_st) {
                w->st[i].off = o;
                w->st[i].window = 0;
                w->n_st++;
            }
            J->r[k].st = (unsigned)i;
            J->r[k].delta = 0;
        }
    }
    int want_y = 0;
    for (size_t j = 0; j < w->n_jobs; j++) {
        want_y |= w->jobs[j].t32s;
    }
    if (w->n_st == 0) {
        /* every job strided or without terms: a dummy stream keeps the references valid */
        w->st[0].off = 0;
        w->n_st = 1;
    }
    for (size_t s = 0; s < w->n_st; s++) {
        size_t len = w->st[s].window ? ENG_WBUF : ENG_BLK;
        w->st[s].base = 0;
        w->st[s].x = calloc(len, sizeof *w->st[s].x);
        w->st[s].x32 = calloc(len, sizeof *w->st[s].x32);
        w->st[s].y32 = NULL;
        if (w->st[s].window && want_y) {
            w->st[s].y32 = calloc(len, sizeof *w->st[s].y32);
            if (w->st[s].y32 == NULL) {
                return -1;
            }
        }
        if (w->st[s].x == NULL || w->st[s].x32 == NULL || rd_init(w->e, &w->st[s].rd) != 0) {
            return -1;
        }
    }
    return 0;
}

static void worker_free_streams(worker_t *w)
{
    if (w->st != NULL) {
        for (size_t s = 0; s < w->n_st; s++) {
            free(w->st[s].x);
            free(w->st[s].x32);
            free(w->st[s].y32);
            rd_free(&w->st[s].rd);
        }
        free(w->st);
    }
    w->st = NULL;
    w->n_st = 0;
}

/* The jobs of one thread, run in batches of ENG_BATCH m, one sweep per batch. */
typedef struct {
    const eng_t *e;
    job_t *jobs;
    size_t n_jobs;
    int report;
    int failed; /* 1 out of memory, 2 read error (msg) */
    char msg[512];
} task_t;

static void *task_run(void *arg)
{
    task_t *t = arg;
    worker_t w;
    memset(&w, 0, sizeof w);
    w.e = t->e;
    w.x.e = t->e;
    w.report = t->report;
    worker_kernels(&w, t->e);
    t->failed = 0;
    int ok = rd_init(t->e, &w.rp) == 0;
    for (unsigned i = 0; i < 3; i++) {
        ok = rd_init(t->e, &w.rw[i]) == 0 && ok;
    }
    w.edge = malloc(3 * ENG_BLK * sizeof *w.edge + ENG_BLK * sizeof(int32_t));
    ok = ok && w.edge != NULL;
    size_t nb = (t->n_jobs + ENG_BATCH - 1) / ENG_BATCH;
    for (size_t i = 0; i < t->e->n_seg; i++) {
        w.total += t->e->seg[i].len;
    }
    w.total *= nb;
    for (size_t b = 0; ok && b < t->n_jobs && !w.x.failed; b += ENG_BATCH) {
        w.jobs = t->jobs + b;
        w.n_jobs = min64(ENG_BATCH, t->n_jobs - b);
        if (worker_streams(&w) != 0) {
            ok = 0;
        }
        for (size_t i = 0; ok && i < t->e->n_seg && !w.x.failed; i++) {
            sweep_segment(&w, &t->e->seg[i]);
        }
        worker_free_streams(&w);
    }
    rd_free(&w.rp);
    for (unsigned i = 0; i < 3; i++) {
        rd_free(&w.rw[i]);
    }
    free(w.edge);
    if (!ok) {
        t->failed = 1;
        snprintf(t->msg, sizeof t->msg, "out of memory (engine streams)");
    } else if (w.x.failed) {
        t->failed = 2;
        snprintf(t->msg, sizeof t->msg, "%s", w.x.msg);
    }
    return NULL;
}

/* ---- results --------------------------------------------------------------------------------- */

uint64_t eng_seg_terms(eng_stat_t s, uint64_t m, uint64_t L)
{
    switch (s) {
    case ENG_ADEV:
        return L / m >= 2 ? L / m - 1 : 0;
    case ENG_OADEV:
        return L >= 2 * m ? L - 2 * m + 1 : 0;
    case ENG_HDEV:
        return L / m >= 3 ? L / m - 2 : 0;
    case ENG_OHDEV:
        return L >= 3 * m ? L - 3 * m + 1 : 0;
    case ENG_MDEV:
    case ENG_TDEV:
        return L + 1 >= 3 * m ? L + 2 - 3 * m : 0;
    case ENG_TOTDEV:
        return (L >= 2 && L >= 2 * m) ? L - 1 : 0;
    default:
        return 0;
    }
}

uint64_t eng_terms(const eng_t *e, eng_stat_t s, uint64_t m)
{
    if (m == 0 || m > ENG_M_MAX) {
        return 0;
    }
    uint64_t n = 0;
    for (size_t i = 0; i < e->n_seg; i++) {
        n += eng_seg_terms(s, m, e->seg[i].len);
    }
    return n;
}

static void job_init(const eng_t *e, job_t *J, uint64_t m, unsigned mask)
{
    memset(J, 0, sizeof *J);
    mask &= ENG_ALL;
    J->m = m;
    J->mask = mask;
    J->ok_m = m >= 1 && m <= ENG_M_MAX;
    /* every difference is bounded by 4 m max|count| (the third difference of block sums); it
     * must fit in int64 for the wrapping phase arithmetic to be exact */
    J->too_big = J->ok_m && (u128_t)e->maxabs * 4u * m > (u128_t)INT64_MAX;
    J->d2 = (mask & (ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_TOTDEV))) != 0;
    J->adev = (mask & ENG_BIT(ENG_ADEV)) != 0;
    J->hdev = (mask & ENG_BIT(ENG_HDEV)) != 0;
    J->ohdev = (mask & ENG_BIT(ENG_OHDEV)) != 0;
    J->md = (mask & (ENG_BIT(ENG_MDEV) | ENG_BIT(ENG_TDEV))) != 0;
    const unsigned over = ENG_BIT(ENG_OADEV) | ENG_BIT(ENG_MDEV) | ENG_BIT(ENG_TDEV) |
                          ENG_BIT(ENG_OHDEV) | ENG_BIT(ENG_TOTDEV);
    J->strided = (mask & over) == 0;
    if (J->ok_m && !J->too_big) {
        J->chk_d = e->all_checked || needs_check((u128_t)e->maxabs * 2u * m);
        J->chk_h = e->all_checked || needs_check((u128_t)e->maxabs * 4u * m);
    }
    /* mdev needs no a-priori bound of S here: job_block_fast checks each block's S */
    J->fast = J->ok_m && !J->too_big && !J->chk_d && !J->chk_h;
    J->t32d = J->fast && (u128_t)e->maxabs * 2u * m < ENG_T32;
    J->t32h = J->fast && (u128_t)e->maxabs * 4u * m < ENG_T32;
    J->d32x = J->fast && !J->t32d && e->maxabs < ENG_SCAN_MAX;
    /* (4 m max|count| < 2^52: the IFMA squares take |H| in one 52-bit half) */
    J->d52 = J->fast && (u128_t)e->maxabs * 2u * m < ((u128_t)1 << 52);
    J->h32x = J->fast && !J->t32h && e->maxabs < ENG_H32X_MAX &&
              (u128_t)e->maxabs * 4u * m < ((u128_t)1 << 52);
    /* |S| <= 2 m^2 max|count|; offsets -m .. 2m within the window */
    J->t32s = J->fast && J->md && m <= ENG_BLK && (u128_t)e->maxabs * 2u * m * m < ENG_T32;
}

static void job_out(const eng_t *e, const job_t *J, eng_point_t out[ENG_NSTATS])
{
    const uint64_t m = J->m;
    const long double md = (long double)m;
    const long double sc2 = (long double)e->scale * (long double)e->scale;
    const long double tau = md * (long double)e->tau0;
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        if (!(J->mask & ENG_BIT(s))) {
            continue;
        }
        eng_point_t *p = &out[s];
        p->stat = (eng_stat_t)s;
        p->m = m;
        p->tau = (double)tau;
        p->var = 0.0;
        p->dev = 0.0;
        p->from_library = 0;
        p->edf = NAN;
        p->ci_lo = NAN;
        p->ci_hi = NAN;
        p->alpha = 0;
        p->alpha_method = 0;
        p->n_terms = J->ok_m ? eng_terms(e, (eng_stat_t)s, m) : 0;
        if (s == ENG_MDEV || s == ENG_TDEV) {
            p->sum.lo = 0;
            p->sum.hi = 0;
        } else {
            p->sum = J->A.s[s];
        }
        if (p->n_terms == 0) {
            p->status = ENG_NODATA;
            continue;
        }
        if (J->too_big || (J->A.ovf & ENG_BIT(s))) {
            p->status = ENG_OVERFLOW;
            continue;
        }
        long double n = (long double)p->n_terms;
        long double var;
        switch (s) {
        case ENG_HDEV:
        case ENG_OHDEV:
            var = eng_u192_value(&J->A.s[s]) / (6.0L * md * md * n) * sc2;
            break;
        case ENG_MDEV:
        case ENG_TDEV:
            var = eng_s2_value(&J->A.md) / (2.0L * md * md * md * md * n) * sc2;
            if (s == ENG_TDEV) {
                var = var * tau * tau / 3.0L;
            }
            break;
        default: /* adev, oadev, totdev */
            var = eng_u192_value(&J->A.s[s]) / (2.0L * md * md * n) * sc2;
            break;
        }
        p->var = (double)var;
        p->dev = (double)sqrtl(var);
        p->status = ENG_OK;
    }
}

/* The cost of one m in a sweep, in tenths of a nanosecond per walk position times its walk
 * positions (measured on the 2-core x86-64 VM the engine was tuned on, one thread, and
 * rescaled by callgrind's instruction counts after the AVX2 kernels): a sum of squares takes 2
 * (vectorised, ENG_T32), 3 (D or H from the 32-bit values beyond it, block_d32x, h32x: H's
 * taken as D's, not measured) or 15 (128-bit),
 * mdev's 64-bit blocks 6 (s2_ifma; 3 from the window's Y, ENG_T32), a stream beyond the
 * window 3 (offset 2m) or 4 (-m, for the Hadamard and modified statistics, with its 64-bit
 * values). The split
 * over threads only balances with it; the values never depend on it. */
static uint64_t job_cost(const eng_t *e, const job_t *J)
{
    if (J->strided || !J->ok_m || J->too_big) {
        return 1;
    }
    uint64_t c = 1;
    if (!J->fast) {
        c += 40;
    } else {
        c += J->d2 ? (J->t32d ? 2u : (J->d32x ? 3u : 15u)) : 0u;
        c += J->ohdev ? (J->t32h ? 2u : (J->h32x ? 3u : 15u)) : 0u;
        c += J->md ? (J->t32s ? 3u : 6u) : 0u;
    }
    if (2 * J->m > 2 * (uint64_t)ENG_BLK) {
        c += 3;
    }
    if ((J->ohdev || J->hdev || J->md) && J->m > ENG_BLK) {
        c += 4;
    }
    return c * (eng_terms(e, ENG_OADEV, J->m) + 1);
}

void eng_set_scan(eng_t *e, unsigned mode)
{
    e->scan = mode;
}

void eng_set_wide(eng_t *e)
{
    if (e->total == 0) {
        e->narrow = 0;
    }
}

unsigned eng_count_bytes(const eng_t *e)
{
    return e->narrow ? 2u : 4u;
}

void eng_set_read_mode(eng_t *e, uint64_t map_max, int all_checked)
{
    e->map_max = map_max;
    e->all_checked = all_checked != 0;
}

unsigned eng_threads(const eng_t *e)
{
    if (e->threads_auto && e->total < ENG_THREAD_MIN_SAMPLES) {
        return 1; /* a short record: see ENG_THREAD_MIN_SAMPLES */
    }
    return e->threads;
}

void eng_set_threads(eng_t *e, unsigned n)
{
    e->threads_auto = 0;
    e->threads = n < 1 ? 1 : (n > ENG_MAX_THREADS ? ENG_MAX_THREADS : n);
}

int eng_compute_grid(eng_t *e, size_t n_m, const uint64_t *ms, const unsigned *masks,
                     eng_point_t *out, char *msg, size_t msglen)
{
    if (!e->finished) {
        snprintf(msg, msglen, "internal: engine used before eng_finish");
        return -1;
    }
    if (n_m == 0) {
        return 0;
    }
    job_t *jobs = malloc(n_m * sizeof *jobs);
    if (jobs == NULL) {
        snprintf(msg, msglen, "out of memory (engine)");
        return -1;
    }
    uint64_t cost = 0;
    for (size_t i = 0; i < n_m; i++) {
        job_init(e, &jobs[i], ms[i], masks[i]);
        cost += job_cost(e, &jobs[i]);
    }
    /* threads over contiguous runs of m of about equal cost: each thread walks the record for
     * its own m, so no sum is shared and every value is the single-threaded one */
    unsigned nt = e->threads < 1 ? 1 : e->threads;
    if (nt > n_m) {
        nt = (unsigned)n_m;
    }
    if (e->threads_auto && cost < ENG_THREAD_MIN_COST) {
        nt = 1; /* a few ms of work: starting a thread would cost more than it saves */
    }
    task_t task[ENG_MAX_THREADS];
    pthread_t tid[ENG_MAX_THREADS];
    int started[ENG_MAX_THREADS] = {0};
    size_t at = 0;
    uint64_t acc = 0;
    for (unsigned t = 0; t < nt; t++) {
        size_t from = at;
        uint64_t goal = cost * (t + 1) / nt;
        while (at < n_m && (acc < goal || at == from) && n_m - at > nt - t - 1) {
            acc += job_cost(e, &jobs[at]);
            at++;
        }
        if (t == nt - 1) {
            at = n_m;
        }
        task[t].e = e;
        task[t].jobs = jobs + from;
        task[t].n_jobs = at - from;
        task[t].report = t == 0;
        task[t].failed = 0;
    }
    for (unsigned t = 1; t < nt; t++) {
        if (task[t].n_jobs > 0 && pthread_create(&tid[t], NULL, task_run, &task[t]) == 0) {
            started[t] = 1;
        }
    }
    task_run(&task[0]);
    for (unsigned t = 1; t < nt; t++) {
        if (started[t]) {
            pthread_join(tid[t], NULL);
        } else if (task[t].n_jobs > 0) {
            task_run(&task[t]); /* no thread: run it here */
        }
    }
    for (unsigned t = 0; t < nt; t++) {
        if (task[t].failed) {
            snprintf(msg, msglen, "%s", task[t].msg);
            free(jobs);
            return -1;
        }
    }
    for (size_t i = 0; i < n_m; i++) {
        job_out(e, &jobs[i], out + i * ENG_NSTATS);
    }
    free(jobs);
    return 0;
}

int eng_compute(eng_t *e, uint64_t m, unsigned mask, eng_point_t out[ENG_NSTATS], char *msg,
                size_t msglen)
{
    eng_point_t tmp[ENG_NSTATS];
    if (eng_compute_grid(e, 1, &m, &mask, tmp, msg, msglen) != 0) {
        return -1;
    }
    for (unsigned s = 0; s < ENG_NSTATS; s++) {
        if (mask & ENG_BIT(s)) {
            out[s] = tmp[s];
        }
    }
    return 0;
}

int eng_read(eng_t *e, uint64_t start, int32_t *buf, size_t n, char *msg, size_t msglen)
{
    if (!e->finished || start > e->total || n > e->total - start) {
        snprintf(msg, msglen, "internal: counts %llu + %zu read beyond the record",
                 (unsigned long long)start, n);
        return -1;
    }
    if (n == 0) {
        return 0;
    }
    if (e->cnt != NULL) {
        memcpy(buf, e->cnt + start, n * sizeof *buf);
        return 0;
    }
    return spool_counts(e, buf, start, n, msg, msglen);
}

uint64_t eng_n_samples(const eng_t *e)
{
    return e->total;
}

uint64_t eng_n_invalid(const eng_t *e)
{
    return e->n_invalid;
}

uint64_t eng_n_segments(const eng_t *e)
{
    return e->n_seg;
}

const eng_seg_t *eng_segments(const eng_t *e, size_t *n)
{
    *n = e->n_seg;
    return e->seg;
}

void eng_close(eng_t *e)
{
    spool_close(&e->spool);
    e->cnt = NULL;
    free(e->mem);
    e->mem = NULL;
    free(e->wbuf);
    free(e->ckpt);
    free(e->seg);
    e->wbuf = NULL;
    e->ckpt = NULL;
    e->seg = NULL;
    e->n_seg = 0;
}
