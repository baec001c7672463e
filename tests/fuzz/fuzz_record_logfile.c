/* libFuzzer target: the log file reader (host/record/logfile.h) on arbitrary files.
 *
 * Input: the file's bytes (seeds: logs written by the writer, damaged and crafted ones).
 *
 * Invariants:
 *   - open fails with a message, or reads a header; next returns 1, 0 or -1 (never on a file);
 *   - every record lies inside the file, after the previous one, its payload at most 1 MiB; a
 *     samples record's length is count x the sample size; every sample and gap field reads;
 *   - the work is linear: at most 2 bytes examined per byte of the file (the resync bound);
 *   - the bytes are accounted for: records + skipped regions + torn tail <= the file's size.
 */
#include <string.h>

#include "fuzz_record.h"
#include "record/logfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int fd = fuzz_record_fd(data, size);
    logfile_r_t r;
    if (logfile_r_open(&r, fd, 1, NULL, 0) != 0) {
        FUZZ_CHECK(r.err[0] != '\0', "open failed without a message");
        logfile_r_close(&r);
        return 0;
    }
    logfile_rec_t rec;
    uint64_t end_prev = LOGFILE_MAGIC_LEN, rec_bytes = 0;
    int k;
    while ((k = logfile_r_next(&r, &rec)) > 0) {
        FUZZ_CHECK(rec.offset >= end_prev, "record at %llu before the end of the previous %llu",
                   (unsigned long long)rec.offset, (unsigned long long)end_prev);
        FUZZ_CHECK(rec.length <= LOGFILE_PAYLOAD_MAX, "payload %u", rec.length);
        uint64_t end = rec.offset + LOGFILE_REC_HEAD + rec.length + 4u;
        FUZZ_CHECK(end <= size, "record ends at %llu beyond the file", (unsigned long long)end);
        end_prev = end;
        rec_bytes += LOGFILE_REC_HEAD + rec.length + 4u;
        if (rec.type == LOGFILE_REC_SAMPLES) {
            FUZZ_CHECK((size_t)rec.count * r.sample_size == rec.length, "samples length");
            for (uint32_t i = 0; i < rec.count; i++) {
                sample_t s;
                logfile_r_sample(&r, &rec, i, &s);
                FUZZ_CHECK(s.index == rec.first_index + i, "sample index");
            }
        } else if (rec.type == LOGFILE_REC_GAP) {
            uint64_t count = 0;
            int reason = 0, flags = 0;
            const char *text = NULL;
            size_t tl = 0;
            if (logfile_r_gap(&rec, &count, &reason, &flags, &text, &tl) == 0) {
                FUZZ_CHECK(tl + 12u == rec.length, "gap text length");
            }
        }
    }
    FUZZ_CHECK(k == 0, "next returned %d on a file", k);
    FUZZ_CHECK(r.st.bytes_examined <= 2u * (uint64_t)size, "%llu bytes examined for %zu",
               (unsigned long long)r.st.bytes_examined, size);
    FUZZ_CHECK(rec_bytes + r.st.bytes_skipped + r.st.torn_bytes <= size, "bytes accounted");
    logfile_r_close(&r);
    return 0;
}
