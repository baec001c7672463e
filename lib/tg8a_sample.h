/**
 * \file tg8a_sample.h
 * \brief The sensor's sample path in one call: a DMA buffer of rate samples (and their
 *        temperatures) into the octave cascade and the running statistics, in one pass.
 *
 * The product configuration feeds every sample to both modules (variance plus running
 * statistics). This entry checks both states before either takes a sample and then runs each
 * module's block path over the buffer, the running statistics' (which keeps its partial sums in
 * registers over the block) and then the cascade's. Interleaving the two per sample would
 * read the buffer once but cost more: neither module's state would stay in registers, and the
 * second load of a sample from RAM is one instruction. The modules share no state, so every sum
 * is the same as with the single-sample calls in the same order, and so is every read-out.
 */
#ifndef TG8A_SAMPLE_H
#define TG8A_SAMPLE_H

#include "tg8a_octave.h"
#include "tg8a_runstats.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * \brief Adds n samples to both states: the same as tg8a_oct_add(oct, rate[i]) followed by
 *        tg8a_rs_add(rs, rate[i], temp[i]) (tg8a_rs_add_rate when temp is NULL) for each i.
 * \param temp temperatures in counts, or NULL when the sensor has none
 * \return TG8A_OK; TG8A_REJECTED if the cascade rejected a sample (saturated: counted invalid
 *         there, segment ended; the running statistics still take it, as tg8a_rs_add would);
 *         TG8A_E_OVERFLOW if the running statistics froze (it wins over TG8A_REJECTED);
 *         TG8A_E_NULL / TG8A_E_STATE (nothing added).
 */
tg8a_status_t tg8a_sample_add_block(tg8a_oct_t *oct, tg8a_rs_t *rs, const int32_t *rate,
                                    const int32_t *temp, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* TG8A_SAMPLE_H */
