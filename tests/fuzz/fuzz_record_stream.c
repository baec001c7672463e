/* libFuzzer target: the stream reader behind tg8a dump (host/record/stream.h) on arbitrary
 * input in every format (log, LMP raw/cal, text, auto).
 *
 * Input: 1 byte of configuration, then the file's bytes.
 *   [0] bits 0-2 format (0 auto, 1 log, 2 lmp, 3 lmp-cal, 4 text; 5-7 read as auto), bit 3
 *       frames as events, bits 4-5 rate axis (0 z, 1 x, 2 y, 3 z), bits 6-7 temperature index
 *
 * Invariants:
 *   - open fails with a message, or next returns events until 0 (-1 never happens on a file);
 *   - a sample's index is the expected one (previous + 1) unless a gap event came just before,
 *     and then the gap says where the jump goes (first + count, or a backwards discontinuity);
 *   - counters: samples and gaps equal the events, invalid <= samples;
 *   - a log is read in linear work (at most 2 bytes examined per byte).
 */
#include <string.h>

#include "fuzz_record.h"
#include "record/stream.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_rd_t r = {data, size};
    uint8_t c = fuzz_u8(&r);
    stream_opts_t o;
    memset(&o, 0, sizeof o);
    o.format = (stream_format_t)((c & 7u) <= 4u ? (c & 7u) : 0u);
    o.frames = (c & 8u) != 0u;
    o.rate_axis = (uint8_t)((c >> 4) & 3u);
    o.temp_index = (uint8_t)(c >> 6);
    int fd = fuzz_record_fd(r.p, r.n);
    char err[700];
    stream_t *s = stream_open_fd(fd, 1, "fuzz", &o, err, sizeof err);
    if (s == NULL) {
        FUZZ_CHECK(err[0] != '\0', "open failed without a message");
        return 0;
    }
    stream_event_t ev;
    int k;
    uint64_t samples = 0, gaps = 0, invalid = 0, expect = 0;
    int have_expect = 0, after_gap = 0;
    while ((k = stream_next(s, &ev)) > 0) {
        if (ev.type == STREAM_EV_GAP) {
            gaps++;
            after_gap = 1;
            expect = ev.gap_first + ev.gap_count;
            have_expect = ev.gap_count > 0;
            continue;
        }
        if (ev.type == STREAM_EV_FRAME) {
            FUZZ_CHECK(o.frames && ev.frame.layout != NULL, "a frame event");
            continue;
        }
        FUZZ_CHECK(ev.type == STREAM_EV_SAMPLE, "event %d", ev.type);
        if (have_expect) {
            FUZZ_CHECK(ev.sample.index == expect, "index %llu, expected %llu%s",
                       (unsigned long long)ev.sample.index, (unsigned long long)expect,
                       after_gap ? " after a gap" : "");
        }
        samples++;
        invalid += (ev.sample.flags & SAMPLE_F_RATE_INVALID) != 0u;
        expect = ev.sample.index + 1u;
        have_expect = 1;
        after_gap = 0;
    }
    FUZZ_CHECK(k == 0, "next returned %d on a file: %s", k, stream_error(s));
    stream_stats_t st;
    stream_stats(s, &st);
    FUZZ_CHECK(st.samples == samples && st.gaps == gaps && st.invalid == invalid,
               "stats %llu/%llu/%llu, events %llu/%llu/%llu", (unsigned long long)st.samples,
               (unsigned long long)st.gaps, (unsigned long long)st.invalid,
               (unsigned long long)samples, (unsigned long long)gaps,
               (unsigned long long)invalid);
    FUZZ_CHECK(st.log.bytes_examined <= 2u * (uint64_t)r.n, "%llu bytes examined for %zu",
               (unsigned long long)st.log.bytes_examined, r.n);
    stream_close(s);
    return 0;
}
