/* Instructions per sample of the octave cascade on the emulated core. QEMU's -icount makes
 * virtual time instructions x 2^shift ns, so SysTick (clocked from the CPU clock) counts a fixed
 * number of ticks per instruction: calibrated with 500 x 1000 nops, a measured call gives its exact
 * instruction count (method 1 of /work/shared/cortex-m-qemu.md). On hardware the same code
 * counts cycles.
 *
 * What is counted: every instruction executed inside the library function, from its first one to
 * its return. Each measured call goes through a wrapper (noipa, so its code is fixed) and the same
 * wrapper around a two-instruction stub is measured once; the difference plus the stub's two
 * instructions is the library's count, independent of how the harness around it compiles.
 *
 * Prints "C <key> <value>" lines for target/report.py:
 *   cal_ticks, cal_insns    calibration: ticks of that many instructions (a loop of nops)
 *   overhead                ticks of an empty call
 *   add_n, add_sum, add_max tg8a_oct_add() for each of COST_SAMPLES white-noise-like samples,
 *                           every call measured on its own: calls, instructions, the most
 *   get_all, get_all_levels one tg8a_oct_get_all(TG8A_EST_AVAR_P) on that state, levels returned
 *   block_n, block_sum      tg8a_oct_add_block() over the same samples in blocks of COST_BLOCK
 *   *_ck                    the same figures after the first COST_CHECKPOINT samples
 *   combo_n, combo_sum, combo_max  the product's per-sample work, "variance plus running
 *                           statistics": tg8a_oct_add + tg8a_rs_add (with a temperature) for the
 *                           same samples, measured together as one call of a wrapper
 *   combo_block_n, combo_block_sum  the same through tg8a_oct_add_block + tg8a_rs_add_block
 *                           (COST_COMBO_BLOCK samples per call)
 *   feed_n, feed_sum        the same through the combined block entry tg8a_sample_add_block, one
 *                           pass over buffers of COST_FEED_BLOCK samples (a small DMA buffer)
 *   st_n, st_sum, st_max    the self-test's one call per sample, tg8a_selftest_add while
 *                           measuring (it forwards into its octave and runstats states)
 *   worst, worst_at         with COST_WORST (only): the sample at position 3 * 2^(LEVELS-1) of a
 *                           segment, where every level completes an Allan and a Hadamard term of
 *                           both the overlapped and the non-overlapped estimator (the most work a
 *                           sample can cause); the samples before it go in through add_block,
 *                           unmeasured
 *   tcomp_n, tcomp_sum, tcomp_max  tg8a_tcomp_apply() with a cubic bias polynomial and a cubic
 *                           gain correction (the dearest polynomial model), COST_TC_SAMPLES samples
 *                           of the same noise and temperature, every call measured on its own
 *   tctab_n, tctab_sum, tctab_max  the same with a table of TG8A_TCOMP_MAX_POINTS points
 *                           (both also with the _ck tag: the run is the same in the check image)
 *   combo_worst, st_worst   the combined call and the self-test's call at that same sample
 *   window                  the longest call that can be measured (2^24 ticks / tpi)
 *   errors                  calls that did not return TG8A_OK, or measurements beyond the window
 */
#include "io.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"
#include "tg8a_sample.h"
#include "tg8a_selftest.h"
#include "tg8a_tcomp.h"

#include <stdint.h>

#ifndef COST_SAMPLES
#define COST_SAMPLES (1u << 20)
#endif
/* Samples per call of the block measurements (the cascade's alone and the combined one): one call
 * must stay inside the 2^24-tick window of the SysTick counter (about 0.96 M instructions), or
 * its count wraps. The slowest configuration, the M0+ at -Os with P = 16 (TG8A_OPT_SMALL=2), takes
 * about 4.5 k instructions per sample of octave plus running statistics: 128 samples are about
 * 0.6 M, 256 were beyond the window. */
#ifndef COST_BLOCK
#define COST_BLOCK 128u
#endif
#define COST_COMBO_BLOCK COST_BLOCK
/* Samples per call of the combined block entry: a DMA buffer of 32 samples, what a sensor at a
 * few kHz delivers per millisecond (the issue-12 figure is for this size). */
#define COST_FEED_BLOCK 32u
/* Samples of the compensation measurement: its work does not depend on the history, so a
 * shorter run than the cascade's gives its figures (and keeps make target-report's time). */
#define COST_TC_SAMPLES (1u << 16)
/* The figures make test re-measures (a shorter run of the same samples, see report.py). */
#ifndef COST_CHECKPOINT
#define COST_CHECKPOINT (1u << 18)
#endif
/* RAM of the board (target.mk passes it): the worst-case image keeps a second octave state to
 * measure the worst sample three times only where two fit (not at P = 16 on the microbit's
 * 16 KiB); elsewhere the combined and self-test worst cases are not measured. */
#ifndef COST_RAM_BYTES
#define COST_RAM_BYTES 16384u
#endif
#define COST_SAVE_STATE (2u * TG8A_OCT_STATE_BYTES + 5120u <= COST_RAM_BYTES)
/* The combined and self-test calls are measured by the run images, and by the worst-case image
 * where it can save the state. */
#if !defined(COST_WORST) || COST_SAVE_STATE
#define COST_COMBO 1
#else
#define COST_COMBO 0
#endif

#if COST_SAMPLES % COST_BLOCK != 0 || COST_CHECKPOINT % COST_BLOCK != 0 ||                   \
    COST_CHECKPOINT > COST_SAMPLES
#error "COST_SAMPLES and COST_CHECKPOINT must be multiples of COST_BLOCK, checkpoint first"
#endif

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

/* The barriers keep GCC from moving the SysTick reads across the measured call. */
static inline uint32_t ic_ticks(void)
{
    uint32_t v;
    __asm volatile("" ::: "memory");
    v = SYST_CVR;
    __asm volatile("" ::: "memory");
    return v;
}

__attribute__((noinline, noipa)) static void ic_empty(void)
{
    __asm volatile("");
}

__attribute__((noinline, noipa)) static void ic_nops1000(void)
{
    __asm volatile(".rept 1000\n\tnop\n\t.endr");
}

/* K calls of f from one loop; with f = ic_nops1000 and f = ic_empty the loop code is the same,
 * so the difference is exactly 1000 K instructions. */
#define IC_CAL_CALLS 500u
__attribute__((noinline, noipa)) static void ic_loop(void (*f)(void))
{
    for (uint32_t i = 0; i < IC_CAL_CALLS; i++) {
        f();
    }
}

static uint32_t ic_overhead;    /* ticks of: read, empty call, read */
static uint32_t ic_cal_ticks;   /* ticks of 1000 * IC_CAL_CALLS instructions */
static uint32_t errors;

static uint32_t ic_ticks_of(void (*f)(void))
{
    uint32_t a = ic_ticks();
    ic_loop(f);
    uint32_t b = ic_ticks();
    return (a - b) & 0xFFFFFFu;
}

/* Calibration over half a million instructions (12.8 M ticks at 25.6 ticks per instruction,
 * inside the 2^24 window): the +-2 ticks of jitter are 2e-7 of it, so a call of up to 600 k
 * instructions converts to its exact count. */
static void ic_init(void)
{
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* CPU clock, enabled, no interrupt */
    while (SYST_CVR == 0u) {
    }
    uint32_t a = ic_ticks();
    ic_empty();
    uint32_t b = ic_ticks();
    ic_overhead = (a - b) & 0xFFFFFFu;
    ic_cal_ticks = ic_ticks_of(ic_nops1000) - ic_ticks_of(ic_empty);
}

/* Ticks of a measurement to instructions, rounded. */
static uint32_t ic_insns(uint32_t a, uint32_t b)
{
    uint32_t ticks = ((a - b) & 0xFFFFFFu) - ic_overhead;
    if (ticks > 0xF00000u) {
        errors++; /* too close to the 24-bit window: the count could have wrapped */
    }
    uint64_t den = ic_cal_ticks;
    return (uint32_t)(((uint64_t)ticks * (1000u * IC_CAL_CALLS) + den / 2u) / den);
}

/* Instructions of a call to a void(void) function, less those of ic_empty's body. */
#define IC_MEASURE(n, fn)                                                                      \
    do {                                                                                       \
        uint32_t ic_a_ = ic_ticks();                                                           \
        fn();                                                                                  \
        uint32_t ic_b_ = ic_ticks();                                                           \
        (n) = ic_insns(ic_a_, ic_b_);                                                          \
    } while (0)

/* Stubs with the measured functions' prototypes: exactly two Thumb instructions each. */
#define STUB_INSNS 2u
__asm__(".text\n\t.thumb\n\t.balign 2\n"
        "\t.global cost_stub_add\n\t.type cost_stub_add, %function\n\t.thumb_func\n"
        "cost_stub_add:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_block\n\t.type cost_stub_block, %function\n\t.thumb_func\n"
        "cost_stub_block:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_get_all\n\t.type cost_stub_get_all, %function\n\t.thumb_func\n"
        "cost_stub_get_all:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_rs\n\t.type cost_stub_rs, %function\n\t.thumb_func\n"
        "cost_stub_rs:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_rs_block\n\t.type cost_stub_rs_block, %function\n\t.thumb_func\n"
        "cost_stub_rs_block:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_st\n\t.type cost_stub_st, %function\n\t.thumb_func\n"
        "cost_stub_st:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_feed\n\t.type cost_stub_feed, %function\n\t.thumb_func\n"
        "cost_stub_feed:\n\tmovs r0, #0\n\tbx lr\n"
        "\t.global cost_stub_tc\n\t.type cost_stub_tc, %function\n\t.thumb_func\n"
        "cost_stub_tc:\n\tmovs r0, #0\n\tbx lr\n");
tg8a_status_t cost_stub_add(tg8a_oct_t *s, int32_t counts);
tg8a_status_t cost_stub_block(tg8a_oct_t *s, const int32_t *counts, size_t n);
tg8a_status_t cost_stub_get_all(const tg8a_oct_t *s, tg8a_oct_estimator_t est,
                                tg8a_oct_point_t *out, size_t cap, size_t *n_out);
tg8a_status_t cost_stub_rs(tg8a_rs_t *s, int32_t rate, int32_t temp);
tg8a_status_t cost_stub_rs_block(tg8a_rs_t *s, const int32_t *rate, const int32_t *temp,
                                 size_t n);
tg8a_status_t cost_stub_st(tg8a_selftest_t *st, int32_t rate, int32_t temp);
tg8a_status_t cost_stub_feed(tg8a_oct_t *oct, tg8a_rs_t *rs, const int32_t *rate,
                             const int32_t *temp, size_t n);
tg8a_status_t cost_stub_tc(tg8a_tcomp_t *s, int32_t rate, int32_t temp, int32_t *out);

static tg8a_oct_t state;
#if COST_COMBO
static tg8a_rs_t rs;
static tg8a_selftest_t selftest;
static int32_t arg_t;
static tg8a_status_t ret_rs;
#endif
static int32_t block[COST_BLOCK];
#ifndef COST_WORST
static int32_t tblock[COST_BLOCK];
#endif
static int32_t arg_x;
#ifndef COST_WORST
static int32_t arg_t_tc;
#endif
static tg8a_status_t ret_st;
#ifndef COST_WORST
static tg8a_oct_point_t points[TG8A_OCT_LEVELS];
static size_t n_points;
#endif

/* The wrappers: pairs with identical bodies but for the callee. */
__attribute__((noinline, noipa)) static void w_add(void)
{
    ret_st = tg8a_oct_add(&state, arg_x);
}
__attribute__((noinline, noipa)) static void w_add_stub(void)
{
    ret_st = cost_stub_add(&state, arg_x);
}
#ifndef COST_WORST
__attribute__((noinline, noipa)) static void w_block(void)
{
    ret_st = tg8a_oct_add_block(&state, block, COST_BLOCK);
}
__attribute__((noinline, noipa)) static void w_block_stub(void)
{
    ret_st = cost_stub_block(&state, block, COST_BLOCK);
}
__attribute__((noinline, noipa)) static void w_get_all(void)
{
    ret_st = tg8a_oct_get_all(&state, TG8A_EST_AVAR_P, points, TG8A_OCT_LEVELS, &n_points);
}
__attribute__((noinline, noipa)) static void w_get_all_stub(void)
{
    ret_st = cost_stub_get_all(&state, TG8A_EST_AVAR_P, points, TG8A_OCT_LEVELS, &n_points);
}
#endif

#if COST_COMBO
/* The product's per-sample work and the self-test's one call, with their stub twins. */
__attribute__((noinline, noipa)) static void w_combo(void)
{
    ret_st = tg8a_oct_add(&state, arg_x);
    ret_rs = tg8a_rs_add(&rs, arg_x, arg_t);
}
__attribute__((noinline, noipa)) static void w_combo_stub(void)
{
    ret_st = cost_stub_add(&state, arg_x);
    ret_rs = cost_stub_rs(&rs, arg_x, arg_t);
}
__attribute__((noinline, noipa)) static void w_st(void)
{
    ret_st = tg8a_selftest_add(&selftest, arg_x, arg_t);
}
__attribute__((noinline, noipa)) static void w_st_stub(void)
{
    ret_st = cost_stub_st(&selftest, arg_x, arg_t);
}
#endif
#ifndef COST_WORST
__attribute__((noinline, noipa)) static void w_combo_block(void)
{
    ret_st = tg8a_oct_add_block(&state, block, COST_COMBO_BLOCK);
    ret_rs = tg8a_rs_add_block(&rs, block, tblock, COST_COMBO_BLOCK);
}
__attribute__((noinline, noipa)) static void w_combo_block_stub(void)
{
    ret_st = cost_stub_block(&state, block, COST_COMBO_BLOCK);
    ret_rs = cost_stub_rs_block(&rs, block, tblock, COST_COMBO_BLOCK);
}
__attribute__((noinline, noipa)) static void w_feed(void)
{
    ret_st = tg8a_sample_add_block(&state, &rs, block, tblock, COST_FEED_BLOCK);
}
__attribute__((noinline, noipa)) static void w_feed_stub(void)
{
    ret_st = cost_stub_feed(&state, &rs, block, tblock, COST_FEED_BLOCK);
}
#endif

#ifndef COST_WORST
static tg8a_tcomp_t tcomp;
static int32_t tc_out;
__attribute__((noinline, noipa)) static void w_tc(void)
{
    ret_st = tg8a_tcomp_apply(&tcomp, arg_x, arg_t_tc, &tc_out);
}
__attribute__((noinline, noipa)) static void w_tc_stub(void)
{
    ret_st = cost_stub_tc(&tcomp, arg_x, arg_t_tc, &tc_out);
}
#endif

/* What a wrapper costs around its calls: measured with the stubs, less the stubs' instructions. */
static uint32_t wrapper_cost_n(void (*stub_wrapper)(void), uint32_t stubs)
{
    uint32_t n;
    IC_MEASURE(n, stub_wrapper);
    return n - stubs * STUB_INSNS;
}

static uint32_t wrapper_cost(void (*stub_wrapper)(void))
{
    return wrapper_cost_n(stub_wrapper, 1u);
}

/* The configuration of the running statistics and the self-test: a gyro of 2^-14 deg/s per count
 * at 1 kHz with a temperature of 2^-8 degC per count (the LMP raw layout's scales). The self-test
 * has no warm-up and no automatic end: every measured call is a MEASURING one. */
#if COST_COMBO
static const tg8a_rs_cfg_t rs_cfg = {0x1p-14, 0.0, 0x1p-8, 0.0, 0.0, 0.0};
static const tg8a_selftest_cfg_t st_cfg = {0x1p-14, 0.0, 0.001, 0x1p-8, 0.0, 0.0, 0.0, 0.5,
                                           0.01,    0.0, 0.05,  10.0,   40.0, 0.01, 0u,  0,
                                           0,       0u};
#endif

/* White-noise-like counts: the sum of four uniform 10-bit numbers (a bell of +-2046 counts,
 * standard deviation about 590), from a 32-bit xorshift; the same on every core. */
#define RNG_SEED 2463534242u
static uint32_t rng = RNG_SEED;

static int32_t noise(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    uint32_t r = rng;
    return (int32_t)((r & 0x3FFu) + ((r >> 10) & 0x3FFu) + ((r >> 20) & 0x3FFu) +
                     ((r >> 22) & 0x3FFu)) - 2046;
}

/* A temperature channel: 25 degC rising one count per 4096 samples, +-1 count of noise, so the
 * running statistics see a moving temperature and a pair per sample. */
#ifndef COST_WORST
static uint32_t temp_i;

static int32_t temperature(void)
{
    temp_i++;
    return 6400 + (int32_t)(temp_i >> 12) + (int32_t)(rng % 3u) - 1;
}
#endif

static void put(const char *key, const char *tag, uint64_t v)
{
    io_str("C ");
    io_str(key);
    io_str(tag);
    io_str(" ");
    io_u64(v);
    io_str("\n");
}

static void check(tg8a_status_t st)
{
    if (st != TG8A_OK) {
        errors++;
    }
}

#ifndef COST_WORST
static void add_run(void)
{
    uint32_t over = wrapper_cost(w_add_stub);
    uint32_t over_get_all = wrapper_cost(w_get_all_stub);
    check(tg8a_oct_init(&state, NULL));
    uint64_t sum = 0u;
    uint32_t max = 0u, n;
    for (uint32_t i = 1; i <= COST_SAMPLES; i++) {
        arg_x = noise();
        IC_MEASURE(n, w_add);
        check(ret_st);
        n -= over;
        sum += n;
        max = n > max ? n : max;
        if (i == COST_CHECKPOINT || i == COST_SAMPLES) {
            const char *tag = i == COST_SAMPLES ? "" : "_ck";
            IC_MEASURE(n, w_get_all);
            check(ret_st);
            put("add_n", tag, i);
            put("add_sum", tag, sum);
            put("add_max", tag, max);
            put("get_all", tag, n - over_get_all);
            put("get_all_levels", tag, n_points);
        }
    }
}

/* The same samples through the block form. */
static void block_run(void)
{
    uint32_t over = wrapper_cost(w_block_stub);
    rng = RNG_SEED;
    check(tg8a_oct_reset(&state));
    uint64_t sum = 0u;
    uint32_t n;
    for (uint32_t i = 1; i <= COST_SAMPLES / COST_BLOCK; i++) {
        for (uint32_t j = 0; j < COST_BLOCK; j++) {
            block[j] = noise();
        }
        IC_MEASURE(n, w_block);
        check(ret_st);
        sum += n - over;
        if (i * COST_BLOCK == COST_CHECKPOINT || i * COST_BLOCK == COST_SAMPLES) {
            const char *tag = i * COST_BLOCK == COST_SAMPLES ? "" : "_ck";
            put("block_n", tag, (uint64_t)i * COST_BLOCK);
            put("block_sum", tag, sum);
        }
    }
}
/* The same samples, with a temperature, through the product's per-sample work. */
static void combo_run(void)
{
    uint32_t over = wrapper_cost_n(w_combo_stub, 2u);
    rng = RNG_SEED;
    temp_i = 0u;
    check(tg8a_oct_reset(&state));
    check(tg8a_rs_init(&rs, &rs_cfg));
    uint64_t sum = 0u;
    uint32_t max = 0u, n;
    for (uint32_t i = 1; i <= COST_SAMPLES; i++) {
        arg_x = noise();
        arg_t = temperature();
        IC_MEASURE(n, w_combo);
        check(ret_st);
        check(ret_rs);
        n -= over;
        sum += n;
        max = n > max ? n : max;
        if (i == COST_CHECKPOINT || i == COST_SAMPLES) {
            const char *tag = i == COST_SAMPLES ? "" : "_ck";
            put("combo_n", tag, i);
            put("combo_sum", tag, sum);
            put("combo_max", tag, max);
        }
    }
}

static void combo_block_run(void)
{
    uint32_t over = wrapper_cost_n(w_combo_block_stub, 2u);
    rng = RNG_SEED;
    temp_i = 0u;
    check(tg8a_oct_reset(&state));
    check(tg8a_rs_reset(&rs));
    uint64_t sum = 0u;
    uint32_t n;
    for (uint32_t i = 1; i <= COST_SAMPLES / COST_COMBO_BLOCK; i++) {
        for (uint32_t j = 0; j < COST_COMBO_BLOCK; j++) {
            block[j] = noise();
            tblock[j] = temperature();
        }
        IC_MEASURE(n, w_combo_block);
        check(ret_st);
        check(ret_rs);
        sum += n - over;
        if (i * COST_COMBO_BLOCK == COST_CHECKPOINT || i * COST_COMBO_BLOCK == COST_SAMPLES) {
            const char *tag = i * COST_COMBO_BLOCK == COST_SAMPLES ? "" : "_ck";
            put("combo_block_n", tag, (uint64_t)i * COST_COMBO_BLOCK);
            put("combo_block_sum", tag, sum);
        }
    }
}

/* The same samples through the combined block entry, 32 per call. */
static void feed_run(void)
{
    uint32_t over = wrapper_cost(w_feed_stub);
    rng = RNG_SEED;
    temp_i = 0u;
    check(tg8a_oct_reset(&state));
    check(tg8a_rs_reset(&rs));
    uint64_t sum = 0u;
    uint32_t n;
    for (uint32_t i = 1; i <= COST_SAMPLES / COST_FEED_BLOCK; i++) {
        for (uint32_t j = 0; j < COST_FEED_BLOCK; j++) {
            block[j] = noise();
            tblock[j] = temperature();
        }
        IC_MEASURE(n, w_feed);
        check(ret_st);
        sum += n - over;
        if (i * COST_FEED_BLOCK == COST_CHECKPOINT || i * COST_FEED_BLOCK == COST_SAMPLES) {
            const char *tag = i * COST_FEED_BLOCK == COST_SAMPLES ? "" : "_ck";
            put("feed_n", tag, (uint64_t)i * COST_FEED_BLOCK);
            put("feed_sum", tag, sum);
        }
    }
}

/* The self-test's call per sample (its octave and runstats states are the ones above, lent). */
static void st_run(void)
{
    uint32_t over = wrapper_cost(w_st_stub);
    rng = RNG_SEED;
    temp_i = 0u;
    check(tg8a_selftest_init(&selftest, &st_cfg, &state, &rs));
    uint64_t sum = 0u;
    uint32_t max = 0u, n;
    for (uint32_t i = 1; i <= COST_SAMPLES; i++) {
        arg_x = noise();
        arg_t = temperature();
        IC_MEASURE(n, w_st);
        check(ret_st);
        n -= over;
        sum += n;
        max = n > max ? n : max;
        if (i == COST_CHECKPOINT || i == COST_SAMPLES) {
            const char *tag = i == COST_SAMPLES ? "" : "_ck";
            put("st_n", tag, i);
            put("st_sum", tag, sum);
            put("st_max", tag, max);
        }
    }
}
/* The compensation models the measurement applies: a cubic bias over 25 -+ 10 degC with a cubic
 * gain correction (k of a few hundred ppm), and a full table 0.16 degC apart around 25 degC;
 * the cost's temperature channel stays inside both ranges. */
static void tc_init(int table)
{
    tg8a_tcomp_model_t m;
    uint8_t *z = (uint8_t *)&m;
    for (size_t i = 0; i < sizeof m; i++) {
        z[i] = 0u;
    }
    m.rate_lsb = 0x1p-14;
    m.temp_lsb = 0x1p-8;
    m.out_min = -(1 << 23);
    m.out_max = (1 << 23) - 1;
    m.gain_mid = 6400;
    m.gain_half = 2560;
    m.gain[0] = -480000;
    m.gain[1] = 21000;
    m.gain[2] = -3000;
    m.gain[3] = 500;
    m.frac = 12;
    if (table) {
        m.kind = TG8A_TCOMP_TABLE;
        m.n = TG8A_TCOMP_MAX_POINTS;
        m.t0 = 6400 - 40 * (TG8A_TCOMP_MAX_POINTS / 2);
        m.tstep = 40;
        for (int i = 0; i < TG8A_TCOMP_MAX_POINTS; i++) {
            m.value[i] = (i - 20) * 52000 + (i * i) * 900;
        }
        for (int i = 0; i < 4; i++) {
            m.gain[i] = 0;
        }
    } else {
        m.kind = TG8A_TCOMP_POLY;
        m.n = 4;
        m.t0 = 6400;
        m.tstep = 2560;
        m.value[0] = 3 << 20;
        m.value[1] = 27 << 20;
        m.value[2] = -(5 << 18);
        m.value[3] = 3 << 16;
    }
    uint8_t blob[TG8A_TCOMP_MAX_BLOB];
    size_t len = 0;
    check(tg8a_tcomp_serialize(&m, blob, sizeof blob, &len));
    check(tg8a_tcomp_init(&tcomp, blob, len));
}

static void tc_run(int table)
{
    uint32_t over = wrapper_cost(w_tc_stub);
    rng = RNG_SEED;
    temp_i = 0u;
    tc_init(table);
    uint64_t sum = 0u;
    uint32_t max = 0u, n;
    for (uint32_t i = 1; i <= COST_TC_SAMPLES; i++) {
        arg_x = noise();
        arg_t_tc = temperature();
        IC_MEASURE(n, w_tc);
        check(ret_st);
        n -= over;
        sum += n;
        max = n > max ? n : max;
    }
    static const char *const tags[2] = {"", "_ck"};
    static const char *const keys[2][3] = {{"tcomp_n", "tcomp_sum", "tcomp_max"},
                                           {"tctab_n", "tctab_sum", "tctab_max"}};
    const uint64_t v[3] = {COST_TC_SAMPLES, sum, max};
    for (int t = 0; t < 2; t++) {
        for (int k = 0; k < 3; k++) {
            put(keys[table][k], tags[t], v[k]);
        }
    }
}
#else
/* Fills a segment up to one sample before position 3 * 2^(LEVELS-1) through add_block,
 * unmeasured, then measures that sample. */
static void worst_case(void)
{
    const uint32_t target = 3u << (TG8A_OCT_LEVELS - 1);
    uint32_t over = wrapper_cost(w_add_stub);
    check(tg8a_oct_init(&state, NULL));
    for (uint32_t j = 0; j < COST_BLOCK; j++) {
        block[j] = noise();
    }
    uint32_t done = 0u;
    while (done < target - 1u) {
        uint32_t k = target - 1u - done < COST_BLOCK ? target - 1u - done : COST_BLOCK;
        check(tg8a_oct_add_block(&state, block, k));
        done += k;
    }
    uint32_t n;
    arg_x = noise();
#if COST_SAVE_STATE
    /* the octave state is copied so that the same worst sample can be measured three times:
     * alone, with the running statistics, and through the self-test */
    static tg8a_oct_t saved;
    const uint32_t *src = (const uint32_t *)&state;
    uint32_t *dst = (uint32_t *)&saved;
    for (uint32_t i = 0; i < sizeof state / 4u; i++) {
        dst[i] = src[i];
    }
#endif
    IC_MEASURE(n, w_add);
    check(ret_st);
    put("worst", "", n - over);
    put("worst_at", "", target);

#if COST_SAVE_STATE
    /* with the running statistics (a few samples in them: their cost does not depend on the
     * history) */
    for (uint32_t i = 0; i < sizeof state / 4u; i++) {
        ((uint32_t *)&state)[i] = dst[i];
    }
    check(tg8a_rs_init(&rs, &rs_cfg));
    for (uint32_t i = 0; i < 16u; i++) {
        check(tg8a_rs_add(&rs, noise(), 6400));
    }
    arg_t = 6401;
    uint32_t over2 = wrapper_cost_n(w_combo_stub, 2u);
    IC_MEASURE(n, w_combo);
    check(ret_st);
    check(ret_rs);
    put("combo_worst", "", n - over2);

    /* through the self-test: its init resets the lent states, so the octave state is put back
     * after it (the self-test keeps no copy of the octave's position; its own counters only
     * decide its state machine, which stays MEASURING without an automatic end) */
    check(tg8a_selftest_init(&selftest, &st_cfg, &state, &rs));
    for (uint32_t i = 0; i < sizeof state / 4u; i++) {
        ((uint32_t *)&state)[i] = dst[i];
    }
    for (uint32_t i = 0; i < 16u; i++) {
        check(tg8a_rs_add(&rs, noise(), 6400));
    }
    uint32_t over3 = wrapper_cost(w_st_stub);
    IC_MEASURE(n, w_st);
    check(ret_st);
    put("st_worst", "", n - over3);
#endif
}
#endif

int main(void)
{
    ic_init();
    put("cal_ticks", "", ic_cal_ticks);
    put("cal_insns", "", 1000u * IC_CAL_CALLS);
    put("overhead", "", ic_overhead);
    put("window", "", (uint64_t)0xF00000u * 1000u * IC_CAL_CALLS / ic_cal_ticks);
    put("state_bytes", "", sizeof state);
#ifdef COST_WORST
    worst_case();
#else
    add_run();
    block_run();
    combo_run();
    combo_block_run();
    feed_run();
    st_run();
    tc_run(0);
    tc_run(1);
#endif
    put("errors", "", errors);
    io_str("C end 1\n");
    return errors != 0u ? 1 : 0;
}
