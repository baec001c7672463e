/* libFuzzer target: the self-test record reader (tg8a_selftest_deserialize, lib/tg8a_selftest.h).
 *
 * Input: one mode byte, then the bytes handed to the reader.
 *   mode bit 0: before reading, write the correct CRC-32 into the last 4 bytes of a buffer of
 *   record size. Without it nearly every mutation of a good record would only ever test the CRC
 *   comparison; with it the fuzzer reaches the field checks behind the CRC.
 *
 * Invariants:
 *   - the reader returns OK or one of its documented errors (SIZE, FORMAT, VERSION, CRC) and
 *     reads nothing beyond len (ASan: the bytes are in a heap block of exactly that size);
 *   - a record that reads back OK re-serialises to exactly the same bytes (so the reader accepts
 *     only what the writer can produce, and loses nothing), and what it read is a consistent
 *     verdict: passed iff DONE without a failed check, failed a subset of checked, a reason for
 *     exactly the failed checks;
 *   - every proper prefix of a record that reads OK is refused.
 */
#include <string.h>

#include "fuzz.h"
#include "tg8a_crc32.h"
#include "tg8a_selftest.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1u) {
        return 0;
    }
    uint8_t mode = data[0];
    size_t len = size - 1u;
    uint8_t *buf = malloc(len > 0u ? len : 1u);
    FUZZ_CHECK(buf != NULL, "out of memory");
    memcpy(buf, data + 1, len);
    if ((mode & 1u) && (len == TG8A_ST_RECORD_BYTES || len == TG8A_ST_RECORD_V1_BYTES)) {
        tg8a_le_put_u32(buf + len - 4u, tg8a_crc32(buf, len - 4u));
    }

    tg8a_selftest_result_t r;
    memset(&r, 0xA5, sizeof r);
    tg8a_status_t st = tg8a_selftest_deserialize(buf, len, &r);
    FUZZ_CHECK(st == TG8A_OK || st == TG8A_E_SIZE || st == TG8A_E_FORMAT ||
                   st == TG8A_E_VERSION || st == TG8A_E_CRC,
               "deserialize status %d", (int)st);
    if (st == TG8A_OK) {
        FUZZ_CHECK(len == (r.version == 1u ? TG8A_ST_RECORD_V1_BYTES : TG8A_ST_RECORD_BYTES),
                   "a record of %zu bytes read OK as version %u", len, (unsigned)r.version);
        uint32_t all = (1u << TG8A_ST_N_CHECKS) - 1u;
        FUZZ_CHECK(r.state <= TG8A_ST_DONE, "state %d", (int)r.state);
        FUZZ_CHECK((r.checked & ~all) == 0u && (r.failed & ~r.checked) == 0u,
                   "checked 0x%x failed 0x%x", r.checked, r.failed);
        FUZZ_CHECK(r.passed == (r.state == TG8A_ST_DONE && r.failed == 0u), "passed %d",
                   (int)r.passed);
        for (uint32_t i = 0; i < TG8A_ST_N_CHECKS; i++) {
            FUZZ_CHECK((r.reason[i] != 0u) == (((r.failed >> i) & 1u) != 0u) &&
                           r.reason[i] <= TG8A_ST_REASON_NOT_FINISHED,
                       "reason[%u] = %u with failed 0x%x", i, r.reason[i], r.failed);
        }
        FUZZ_CHECK(r.bi_kind <= TG8A_ST_BI_BOUND, "bi_kind %d", (int)r.bi_kind);

        uint8_t out[TG8A_ST_RECORD_BYTES + 8u];
        size_t out_len = 0u;
        FUZZ_CHECK(tg8a_selftest_serialize(&r, out, sizeof out, &out_len) == TG8A_OK,
                   "serialize of a record that read OK");
        FUZZ_CHECK(out_len == len && memcmp(out, buf, len) == 0,
                   "record read OK but re-serialises to other bytes");
        for (size_t k = 0; k < len; k++) {
            uint8_t *pre = malloc(k > 0u ? k : 1u);
            FUZZ_CHECK(pre != NULL, "out of memory");
            memcpy(pre, buf, k);
            tg8a_selftest_result_t q;
            FUZZ_CHECK(tg8a_selftest_deserialize(pre, k, &q) != TG8A_OK,
                       "a %zu-byte prefix of a good record reads OK", k);
            free(pre);
        }
    }
    free(buf);
    return 0;
}
