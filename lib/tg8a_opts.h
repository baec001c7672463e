/**
 * \file tg8a_opts.h
 * \brief Compile-time options of the tg8a library: every size that fixes RAM and cycles.
 *
 * Each option can be overridden on the compiler command line (-DTG8A_OCT_PHASES=16) or in a
 * file tg8a_opts_user.h found on the include path when TG8A_OPTS_USER is defined
 * (tg8a_opts_template.h is one to copy: every option below, commented out, with its cost). The
 * whole firmware (and its host tools, when they must reproduce its numbers) must see the same
 * values, because they change the layout of the state structs.
 *
 * RAM figures below are for the default build on a 32-bit core; README.md has the full table and
 * TG8A_OCT_STATE_BYTES (tg8a_octave.h) gives the exact size for any option set.
 */
#ifndef TG8A_OPTS_H
#define TG8A_OPTS_H

#ifdef TG8A_OPTS_USER
#include "tg8a_opts_user.h"
#endif

/**
 * Number of octaves of the variance cascade: levels k = 0 .. TG8A_OCT_LEVELS-1, averaging factor
 * m = 2^k, so the longest averaging time is 2^(TG8A_OCT_LEVELS-1) * tau0.
 * RAM: one level costs 16 bytes per estimator accumulator plus its histories (see
 * TG8A_OCT_PHASES). Cycles: a sample updates about log2(P) + 2 levels on average; a sample that
 * completes blocks at many levels updates at most log2(P) + 6 of them (the levels from
 * log2(P) + 5 up are deferred to the following samples, one each; tg8a_octave.c). Range 1..30: with
 * m <= 2^29 every block sum of int32 samples and every difference of them fits in int64, which is
 * what makes the differences exact.
 */
#ifndef TG8A_OCT_LEVELS
#define TG8A_OCT_LEVELS 24
#endif

/**
 * Overlap phases P (a power of two, 1..256). Level k takes its points every max(1, 2^k/P)
 * samples, so its overlapped estimator averages P interleaved non-overlapped series (fully
 * overlapped while 2^k <= P). P = 1 is the plain non-overlapped estimator.
 * RAM: per level, P block sums (8 bytes each; 2^k below log2(P)), as many Allan terms with
 * Hadamard, and two more accumulators when P > 1 (the non-overlapped estimators are then kept
 * separately). Cycles: about log2(P) + 2 level updates per sample.
 */
#ifndef TG8A_OCT_PHASES
#define TG8A_OCT_PHASES 4
#endif

/**
 * 1: also compute the Hadamard variance (non-overlapped and P-phase). 0: Allan only.
 * RAM: two accumulators per level (16 bytes each) and the history of Allan terms (P words of 8
 * bytes per level; the third difference needs them). Cycles: one more difference and square per
 * level update.
 */
#ifndef TG8A_OCT_HADAMARD
#define TG8A_OCT_HADAMARD 1
#endif

/**
 * 1: also accumulate the Haar (disjoint pairs) variance at every level, the estimator whose
 * octave sums obey the exact energy identity of DESIGN.md section 7. Used by the tests to check
 * the cascade; rarely needed in firmware. RAM: 16 bytes per level. Cycles: one square every other
 * block.
 */
#ifndef TG8A_OCT_HAAR
#define TG8A_OCT_HAAR 0
#endif

/**
 * Temperature bins of the running statistics' bias-vs-temperature table (tg8a_runstats), 1..64.
 * RAM: 36 bytes per bin in tg8a_rs_t (a 64-bit count, two 96-bit sums, one 32-bit edge), so the
 * default 8 bins cost 288 bytes. Cycles: none per sample while the temperature stays in the bin of
 * the open partial sum (tg8a_runstats.c); a binary search over the edges, log2(bins) + 1 integer
 * compares, when it leaves it.
 */
#ifndef TG8A_RS_TEMP_BINS
#define TG8A_RS_TEMP_BINS 8
#endif

/**
 * Largest number of points of an Allan curve that the noise-term analysis (tg8a_noise) accepts.
 * The read-outs keep no per-point arrays (they stream over the caller's points), so this costs no
 * RAM and only bounds the loops: cycles grow linearly with the point count (the fit passes over
 * the points once per least-squares step: rounds x reweighting passes x active-set steps, a few
 * hundred passes at most). The default covers an octave curve (TG8A_OCT_LEVELS points) and host
 * curves with several points per octave.
 */
#ifndef TG8A_NOISE_MAX_POINTS
#define TG8A_NOISE_MAX_POINTS 64
#endif

/**
 * The size-first builds. 1 and 2: the octave cascade keeps one exact per-sample path, its checked
 * one, its deferred chain steps through the same level walk as a sample's levels, its entry
 * points share one state check, and the block entry loops over the single-sample path: the fast
 * interval of the low levels (fast_arm) and the block runs over it are left out. At 1 every level
 * update goes through one function that still adds a small term unchecked where the level has no
 * big sums (with its arguments in registers); 2 is the smallest code, speed second: every term
 * goes through the one checked add, one loop walks all of a sample's levels and the chain's step,
 * and add_sample steps the chain itself. The running statistics add every sample of a careful
 * step through one table-driven checked add, find the bin by a linear scan and share one entry
 * check. 1 keeps their 64-bit partial sums (a new partial for every sample outside the open one);
 * 2 keeps none, every sample goes into the wide sums checked: 1.7 KB less flash than 1 for a bit
 * over twice the instructions per sample. 1 and 2 also quantize floats on an FPU core by the
 * product's exponent field and trunc(2 f) (tg8a_quant.c) (-Os alone, __OPTIMIZE_SIZE__, gives
 * tg8a_u96_add_square its compact copy): the same counts and bits in less flash. 0: every fast
 * path. The sums are exact in every build, so every read-out is bit for bit the same, the state
 * structs have the same layout, and the worst sample is bounded as before (the deferred queue is
 * kept).
 * Default: 2 when the compiler optimises for size (-Os, __OPTIMIZE_SIZE__), else 0.
 * Cost, octave + runstats at the defaults, -Os (target/report.txt and the same probe with the
 * option set; P = 1 / 4): flash 7556 / 7768 B on the Cortex-M4F with 2, 9292 / 9564 with 1,
 * 11144 / 11740 with 0; on the Cortex-M0+ 8608 / 8844, 10584 / 10900, 12856 / 13468.
 * Instructions per sample at P = 4 (tg8a_oct_add and tg8a_rs_add, QEMU -icount): M4F 1684 with
 * 2, 749 with 1 (231 at -O2); M0+ 4337 with 2, 1322 with 1 (678 at -O2). Sample-path stack: 168 B
 * on the M4F and 208 B on the M0+ with 2, 236 and 288 B with 1 (P = 4). RAM: none.
 */
#if defined(__OPTIMIZE_SIZE__)
#define TG8A__OPTIMIZE_SIZE 1 /* (library-internal: the compiler optimises for size) */
#else
#define TG8A__OPTIMIZE_SIZE 0
#endif
#ifndef TG8A_OPT_SMALL
#define TG8A_OPT_SMALL (2 * TG8A__OPTIMIZE_SIZE)
#endif

#endif /* TG8A_OPTS_H */
