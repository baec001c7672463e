/* The combined sample path; the contract is in tg8a_sample.h. */
#include "tg8a_sample.h"

tg8a_status_t tg8a_sample_add_block(tg8a_oct_t *oct, tg8a_rs_t *rs, const int32_t *rate,
                                    const int32_t *temp, size_t n)
{
    if (oct == NULL || rs == NULL || (rate == NULL && n != 0u)) {
        return TG8A_E_NULL;
    }
    /* Both states are checked before either takes a sample (inline tests of their markers: no
     * call, so that no more values than the cascade's are kept in this frame, see below). */
    tg8a_status_t st = tg8a_oct__check(oct);
    if (st == TG8A_OK) {
        st = tg8a_rs__check(rs);
    }
    if (st != TG8A_OK) {
        return st;
    }
    /* One module after the other over the buffer: each keeps its own state in registers over
     * the whole block, which interleaving them per sample would not let either do. The running
     * statistics go first and the cascade, whose path is the deeper, is a tail call: this frame
     * holds the cascade's three arguments only. The running statistics' overflow wins over the
     * cascade's TG8A_REJECTED. */
    return tg8a_oct__add_block(oct, rate, n, tg8a_rs__add_block(rs, rate, temp, n));
}
