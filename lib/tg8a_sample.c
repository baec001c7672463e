/* The combined sample path; the contract is in tg8a_sample.h. */
#include "tg8a_sample.h"

tg8a_status_t tg8a_sample_add_block(tg8a_oct_t *oct, tg8a_rs_t *rs, const int32_t *rate,
                                    const int32_t *temp, size_t n)
{
    if (oct == NULL || rs == NULL || (rate == NULL && n != 0u)) {
        return TG8A_E_NULL;
    }
    /* Each module checks its own state: once per buffer, not per sample, and without this file
     * knowing their private markers. */
    tg8a_status_t st = tg8a_oct__check(oct);
    if (st == TG8A_OK) {
        st = tg8a_rs__check(rs);
    }
    if (st != TG8A_OK) {
        return st;
    }
    if (temp == NULL) {
        for (size_t i = 0; i < n; i++) {
            if (tg8a_oct__add_valid(oct, rate[i]) != TG8A_OK && st == TG8A_OK) {
                st = TG8A_REJECTED;
            }
            tg8a_oct__pend(oct);
            if (tg8a_rs_add_rate(rs, rate[i]) != TG8A_OK) {
                st = TG8A_E_OVERFLOW;
            }
        }
        return st;
    }
    for (size_t i = 0; i < n; i++) {
        int32_t r = rate[i];
        if (tg8a_oct__add_valid(oct, r) != TG8A_OK && st == TG8A_OK) {
            st = TG8A_REJECTED;
        }
        tg8a_oct__pend(oct);
        if (tg8a_rs__add(rs, r, temp[i]) != TG8A_OK) {
            st = TG8A_E_OVERFLOW;
        }
    }
    return st;
}
