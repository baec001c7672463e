/* A pull reader of gyro samples from any recorded input: the tool's log files, LMP frame
 * captures (raw or calibrated) and text lines "rate[,temperature]". `tg8a dump` prints what it
 * yields; other commands consume it the same way:
 *
 *     stream_t *s = stream_open(path, &opts, err, sizeof err);   // "-" is stdin
 *     stream_event_t ev;
 *     while ((k = stream_next(s, &ev)) > 0) {
 *         if (ev.type == STREAM_EV_SAMPLE) ... ev.sample (index, rate, temp, flags, codes) ...
 *         else if (ev.type == STREAM_EV_GAP) ... a gap: ev.gap_first, ev.gap_count samples are
 *             missing (end a segment) ...
 *         else ... STREAM_EV_FRAME, only when opts.frames is set: a report or chunk frame ...
 *     }
 *     // k == 0: end of input; k < 0: read error (stream_error)
 *     stream_stats(s, &st); stream_close(s);
 *
 * Sample indices are the unwrapped sensor counter (LMP, logs) or the sample number (text). A gap
 * event precedes every jump of the index: the frames the counter says were lost, the gap markers
 * of a log, and damaged log regions.
 */
#ifndef HOST_RECORD_STREAM_H
#define HOST_RECORD_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "record/logfile.h"
#include "record/pushdec.h"
#include "record/samples.h"
#include "tg8a_lmp.h"

typedef enum {
    STREAM_FMT_AUTO = 0, /* log by its magic, LMP if it starts with 0xFF or is binary, else text */
    STREAM_FMT_LOG = 1,
    STREAM_FMT_LMP = 2,     /* raw frames (type 0x0A) */
    STREAM_FMT_LMP_CAL = 3, /* calibrated frames (type 0x0B) */
    STREAM_FMT_TEXT = 4
} stream_format_t;

/** \brief "auto", "log", "lmp", "lmp-cal", "text" -> format; returns 0 or -1. */
int stream_format_parse(const char *name, stream_format_t *out);
/** \brief The name of a format, as stream_format_parse spells it ("?" for none). */
const char *stream_format_name(stream_format_t f);

typedef struct {
    stream_format_t format;
    uint8_t rate_axis;  /* tg8a_lmp_axis_t for LMP input (0: z) */
    uint8_t temp_index; /* temperature 0..3 for LMP input */
    double rate_hz;     /* nominal sample rate of LMP/text input (logs carry theirs); 0: unknown */
    int frames;         /* LMP input: also deliver the frames of non-sample layouts (firmware
                           reports, message chunks) as STREAM_EV_FRAME events; 0: count them in
                           other_frames and skip them */
} stream_opts_t;

enum { STREAM_EV_SAMPLE = 1, STREAM_EV_GAP = 2, STREAM_EV_FRAME = 3 };
#define LOGFILE_GAP_DAMAGED 3 /* gap reason: a damaged log region or an index discontinuity */

typedef struct {
    int type;             /* STREAM_EV_SAMPLE or STREAM_EV_GAP */
    sample_t sample; /* a sample */
    uint64_t gap_first;   /* a gap: first missing index */
    uint64_t gap_count;   /* number missing (0: unknown or a discontinuity backwards) */
    int gap_reason;       /* LOGFILE_GAP_COUNTER, LOGFILE_GAP_RECONNECT, LOGFILE_GAP_DAMAGED */
    int gap_flags;        /* LOGFILE_GAP_F_ESTIMATED */
    /* a frame (opts.frames): a decoded frame of a non-sample layout; frame.data points into
     * the stream and is valid until the next stream_next call */
    tg8a_lmp_frame_t frame;
} stream_event_t;

typedef struct {
    stream_format_t format;   /* the format actually read */
    int value_kind;         /* sample_kind_t */
    double rate_hz;         /* 0 if unknown */
    double rate_scale;      /* deg/s per code (SAMPLE_VK_I32), else 1 */
    double temp_scale;      /* degC per code (SAMPLE_VK_I32), else 1 */
    const char *rate_unit;
    const char *temp_unit;
    int lmp_type;           /* frame type read, -1 if not LMP */
    const logfile_info_t *log; /* the log's header, NULL for other inputs */
} stream_info_t;

typedef struct {
    uint64_t samples;       /* sample events */
    uint64_t invalid;       /* of which flagged SAMPLE_F_RATE_INVALID */
    uint64_t gaps;          /* gap events */
    uint64_t lost;          /* samples missing according to the gaps */
    tg8a_lmp_counters_t lmp; /* LMP input: the library decoder's counters (its crc_errors count
                                every resync candidate, several per damaged frame) */
    uint64_t bad_frames;    /* LMP input: damaged frames, one per damaged region (pushdec.h) */
    uint64_t other_frames;  /* LMP input: good frames of another type (skipped) */
    uint64_t bad_lines;     /* text input: malformed lines (skipped), NUL lines included */
    uint64_t first_bad_line; /* text input: line number of the first one */
    uint64_t nul_lines;     /* text input: lines skipped for a NUL byte */
    uint64_t first_nul_line;
    logfile_r_stats_t log;  /* log input: damage found */
} stream_stats_t;

typedef struct stream stream_t;

/** \brief Opens a file ("-": stdin). Returns NULL with a message in err. */
stream_t *stream_open(const char *path, const stream_opts_t *opts, char *err,
                                size_t err_len);

/** \brief Same on an open descriptor (own: close it at stream_close); name is for messages. */
stream_t *stream_open_fd(int fd, int own, const char *name,
                                   const stream_opts_t *opts, char *err, size_t err_len);

/** \brief Same, for a caller that already read the first n_pre bytes of fd (at most 65536), e.g. to
 * tell the format of a pipe: they are read first, as if still in the descriptor. */
stream_t *stream_open_fd_pre(int fd, int own, const char *name,
                                       const stream_opts_t *opts, const uint8_t *pre,
                                       size_t n_pre, char *err, size_t err_len);

/** \brief Next event: 1 (in *ev), 0 at the end of the input, -1 on a read error. */
int stream_next(stream_t *s, stream_event_t *ev);

/** \brief What the input says about itself (format, value kind, rate, scales, a log's header). */
const stream_info_t *stream_info(const stream_t *s);
/** \brief The counters so far (events, damage found; the decoder's or log reader's own). */
void stream_stats(const stream_t *s, stream_stats_t *out);
/** \brief The message of the last -1 from stream_next. */
const char *stream_error(const stream_t *s);
/** \brief Closes the stream (and the descriptor if it owns it) and frees it; NULL is allowed. */
void stream_close(stream_t *s);

#endif
