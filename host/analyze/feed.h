/* Where the rate counts of `tg8a analyze` go: the engine (engine.h), the library's octave
 * cascade and its running statistics, in blocks. Samples are gathered into a block of
 * FEED_BLOCK counts (or handed over as a whole block); each block goes to the engine count by
 * count and to the library through its block entries (tg8a_sample_add_block, or
 * tg8a_oct_add_block while the running statistics wait), which keep every sum exactly as the
 * single-sample calls in the same order.
 *
 * The running statistics need their temperature bins before their first sample, and the bins
 * need the temperature range of the whole record. A one-pass load of a record with
 * temperatures therefore defers them (feed_open with rs_now = 0): the temperature counts go to
 * a spool (int32, and the numbers of the samples without a reading to a second one), and
 * feed_replay_rs() reads the rate counts back from the engine's spool with them, in order.
 *
 * The segment structure is the caller's: feed_breaks() ends a segment the way the two-pass load
 * always did (the invalid samples, then one gap for any number of gaps).
 */
#ifndef HOST_ANALYZE_FEED_H
#define HOST_ANALYZE_FEED_H

#include <stddef.h>
#include <stdint.h>

#include "record/spool.h"
#include "stats/engine.h"
#include "tg8a_octave.h"
#include "tg8a_runstats.h"

/** Counts per block handed to the library. */
#define FEED_BLOCK 4096u

typedef struct {
    eng_t *eng;
    tg8a_oct_t *oct;
    tg8a_rs_t *rs;
    int rs_now;        /* the running statistics take the counts as they come */
    int32_t c[FEED_BLOCK];
    int32_t t[FEED_BLOCK];
    size_t n;          /* counts gathered in c (and t) */
    int with_temp;     /* the gathered counts have a temperature each (1) or none has (0) */
    /* deferred running statistics: temperature counts and the samples without one */
    spool_t temps, no_temp;
    int have_spools;
    uint64_t n_fed;    /* counts given to the engine and the cascade so far */
    uint64_t n_invalid; /* invalid samples, for the running statistics */
    int lib_off;       /* the engine alone: the cascade and the running statistics are not fed
                          (set after feed_open; an_opts_t.rows_only) */
} feed_t;

/**
 * \brief Starts feeding eng, oct and rs (all initialised by the caller; rs may still be waiting
 *        for its configuration when rs_now is 0, then its spools are made in tmpdir).
 * \return 0, or -1 with a message.
 */
int feed_open(feed_t *f, eng_t *eng, tg8a_oct_t *oct, tg8a_rs_t *rs, int rs_now,
              const char *tmpdir, char *msg, size_t msglen);

/** \brief One count, with its temperature count tc when has_temp. Returns 0 or -1 (msg). */
int feed_sample(feed_t *f, int32_t c, int has_temp, int32_t tc, char *msg, size_t msglen);

/**
 * \brief n counts at once, with a temperature each (tc not NULL) or none (tc NULL); the same as
 *        n calls of feed_sample. Returns 0 or -1 (msg).
 */
int feed_block(feed_t *f, const int32_t *c, const int32_t *tc, size_t n, char *msg,
               size_t msglen);

/** \brief Ends the segment: invalid samples counted, then a gap if gaps > 0. 0 or -1 (msg). */
int feed_breaks(feed_t *f, uint64_t invalid, uint64_t gaps, char *msg, size_t msglen);

/** \brief Hands over what is gathered and ends the engine's input (eng_finish). 0 or -1. */
int feed_finish(feed_t *f, char *msg, size_t msglen);

/**
 * \brief Deferred running statistics (rs_now 0), after feed_finish and tg8a_rs_init: every count
 *        in order from the engine with its temperature, then the invalid samples.
 * \return 0, or -1 with a message (a spool read error).
 */
int feed_replay_rs(feed_t *f, char *msg, size_t msglen);

/** \brief Frees the spools (the states fed stay the caller's). */
void feed_close(feed_t *f);

#endif
