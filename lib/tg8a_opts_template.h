/**
 * \file tg8a_opts_template.h
 * \brief Copy-me template of the firmware's option file: copy it as tg8a_opts_user.h into a
 *        directory on the include path, define TG8A_OPTS_USER for every file that includes a
 *        tg8a header (-DTG8A_OPTS_USER), and uncomment the options to change.
 *
 * Every option of tg8a_opts.h is listed, commented out, with its default: as shipped, this file
 * changes nothing (tests/test_opts_template.sh checks that the list is complete, that the defaults
 * match, and that a copy compiles). tg8a_opts.h has the full description of each option; the
 * comments here say what it costs. RAM figures are for a 32-bit core and the defaults of the other
 * options; TG8A_OCT_STATE_BYTES (tg8a_octave.h) gives the exact size of any set, and
 * `make target-report` measures flash, stack and cycles.
 *
 * The whole firmware, and a host tool that must reproduce its numbers, must be built with the same
 * file: the options change the layout of the state structs.
 */
#ifndef TG8A_OPTS_USER_H
#define TG8A_OPTS_USER_H

/* Octaves (1..30; longest tau 2^(L-1) tau0). RAM: 128 B per level at P 4 with Hadamard; worst sample updates all L. */
/* #define TG8A_OCT_LEVELS 24 */

/* Overlap phases P (power of two, 1..256). RAM: 1240 / 3080 / 6984 B of tg8a_oct_t at P 1 / 4 / 16; ~log2(P)+2 level updates per sample. */
/* #define TG8A_OCT_PHASES 4 */

/* Hadamard variances (1) or Allan only (0). RAM: 0 saves 1496 B at the defaults (3080 -> 1584); one difference less per level update. */
/* #define TG8A_OCT_HADAMARD 1 */

/* Haar (disjoint pairs) variance, for the tests' energy check. RAM: 1 costs 16 B per level (384 B at 24 levels); a square every other block. */
/* #define TG8A_OCT_HAAR 0 */

/* Bias-vs-temperature bins of tg8a_rs_t (1..64). RAM: 40 B per bin (320 B at 8); log2(bins)+1 integer compares per sample. */
/* #define TG8A_RS_TEMP_BINS 8 */

/* Most points of an Allan curve tg8a_noise accepts. RAM: none (no per-point arrays); read-off cycles grow linearly with the points. */
/* #define TG8A_NOISE_MAX_POINTS 64 */

/* Size-first builds (2 with -Os; 1 keeps the running statistics' partial sums). 2: 3-4 KB less flash than 0, 3-6x its cycles per sample; same bits and RAM. */
/* #define TG8A_OPT_SMALL (2 * TG8A__OPTIMIZE_SIZE) */

#endif /* TG8A_OPTS_USER_H */
