/* Input sources of `tg8a analyze` and `tg8a selftest`: one interface over every kind of record:
 * text columns, raw binary samples, and (through the pull reader of stream.h) LMP frame captures
 * and the tool's own log files. SRC_AUTO tells a log by its magic and an LMP capture by binary
 * bytes in its first 64 (the rule of `tg8a dump`), and reads anything else as text.
 *
 * A source yields events one at a time from src_next(): a sample (value, optional temperature,
 * flags), a gap (a known discontinuity without a sample: lost frames, a reconnect), an invalid
 * sample (present but unusable: NaN, Inf, an empty field, a flagged sample), the end, or an error
 * (with a message naming the file and, for text, the line). Memory is constant: a source never
 * holds more than its read buffer and the token it is parsing, however long a line or a file is.
 */
#ifndef HOST_RECORD_SOURCE_H
#define HOST_RECORD_SOURCE_H

#include <stddef.h>
#include <stdint.h>

#include "record/stream.h"
#include "record/textcols.h"

typedef enum {
    SRC_SAMPLE = 0,  /* a valid sample in out->value (finite) */
    SRC_GAP = 1,     /* a discontinuity: the segment ends, no sample is counted */
    SRC_INVALID = 2, /* a sample that cannot be used: counted as invalid, the segment ends */
    SRC_END = 3,     /* no more data */
    SRC_ERROR = 4    /* the input is malformed or unreadable: src_error() says why */
} src_event_t;

/* Bits of src_sample_t.flags. */
#define SRC_F_TEMP 0x1u    /* temp holds a temperature reading */
#define SRC_F_INTEGER 0x2u /* value came from an integer field (exact, no rounding) */
#define SRC_F_TIME 0x4u    /* time holds the line's time stamp (text with a time column) */
#define SRC_F_TIME_INT 0x8u /* the time stamp was an integer token: time_i holds it exactly */

typedef struct {
    double value;   /* the sample in input units (before --scale; LMP raw and logs of raw
                       frames: the sensor's code, see src_info_t.scale) */
    double temp;    /* temperature, valid when flags & SRC_F_TEMP (in codes likewise) */
    uint32_t flags; /* SRC_F_* */
    uint64_t missing; /* SRC_GAP: samples missing according to the input (0: not known) */
    double time;    /* SRC_F_TIME: the time column's value, in its own unit (SAMPLE, INVALID) */
    int64_t time_i; /* SRC_F_TIME_INT: the same, exactly */
} src_sample_t;

typedef enum {
    SRC_TEXT = 0,
    SRC_I16LE = 1,
    SRC_I32LE = 2,
    SRC_F32LE = 3,
    SRC_F64LE = 4,
    SRC_LOG = 5,     /* a tg8a log file (logfile.h) */
    SRC_LMP = 6,     /* LMP raw frames (24-bit codes) */
    SRC_LMP_CAL = 7, /* LMP calibrated frames (floats) */
    SRC_AUTO = 8     /* a log by its magic, LMP if binary, else text */
} src_format_t;

/* Options of every kind. A column or channel of -1 means "not read"; zeroed LMP fields mean
 * axis z and temperature 0. */
typedef struct {
    src_format_t format;
    long column;      /* text: 0-based column of the value */
    long temp_column; /* text: 0-based column of the temperature, or -1 */
    long channels;    /* binary: interleaved channels per frame (>= 1) */
    long channel;     /* binary: 0-based channel of the value */
    long temp_channel; /* binary: 0-based channel of the temperature, or -1 */
    uint8_t axis;     /* LMP: tg8a_lmp_axis_t (0: z) */
    uint8_t temp_index; /* LMP: temperature 0..3 */
    /* text only: columns by the header's names (NULL: by the numbers above), a time column,
     * the delimiter (zeroed: detected from the first line) */
    const char *column_name, *temp_column_name;
    int want_time;          /* a time column is read: time_column, or time_column_name */
    long time_column;
    const char *time_column_name;
    tcol_delim_t delim;
    int want_flags;         /* a flags column (tg8a dump's): flags_column, or flags_column_name */
    long flags_column;
    const char *flags_column_name;
} src_opts_t;

/* What the input itself says about its values (filled at open). */
typedef struct {
    src_format_t format;  /* the format read (never SRC_AUTO) */
    int is_stream;        /* a log or an LMP capture (read through stream.h) */
    int integer;          /* the values are integer codes (i16le, i32le, LMP raw, logs of them) */
    int temps;            /* the input carries temperatures with the samples (logs, LMP) */
    double rate_hz;       /* the sample rate the input records (a log's header), 0 if none */
    double scale;         /* rate units per value the input records (LMP raw, logs), 0 if none */
    double temp_scale;    /* degC per temperature value the input records, 0 if none */
    const char *unit;     /* rate unit the input records ("deg/s"), NULL if none */
    char axis;            /* the rate axis read, 'x' 'y' 'z' (logs: the recorded one or --axis;
                           * LMP: --axis), 0 if unknown (text, binary, a log without one) */
    /* text */
    tcol_delim_t delim;   /* the delimiter used (detected or given) */
    int header;           /* the first line was a header of column names */
    long column, temp_column, time_column, flags_column; /* the columns read (-1: none) */
    const tcol_names_t *names; /* the header's names (n = 0 without a header) */
} src_info_t;

/* Longest token (number) the text reader accepts in a column it reads; longer ones are an error.
 * Columns it does not read may be of any length. */
#define SRC_TOKEN_MAX 256

typedef struct src src_t;

/** \brief Parses a --format name (text, i16le, i32le, f32le, f64le, log, lmp, lmp-cal, auto);
 *         returns 0 or -1. */
int src_format_parse(const char *name, src_format_t *out);

/** \brief Name of a format (as --format spells it). */
const char *src_format_name(src_format_t f);

/** \brief Bytes per channel of a binary format (0 for text). */
size_t src_format_width(src_format_t f);

/**
 * \brief Opens a source on a file (path "-" or NULL: standard input). On failure returns NULL
 *        with a message in msg ("FILE: No such file or directory", "FILE: is a directory").
 */
src_t *src_open(const char *path, const src_opts_t *opts, char *msg, size_t msglen);

/**
 * \brief Opens a source on an already open descriptor (taken over: src_close closes it unless it
 *        is 0). name is used in messages.
 */
src_t *src_open_fd(int fd, const char *name, const src_opts_t *opts, char *msg, size_t msglen);

/** \brief The next event; fills *out for SRC_SAMPLE (and out->flags for every event). */
src_event_t src_next(src_t *s, src_sample_t *out);

/**
 * \brief Bulk read of the integer binary formats (i16le, i32le): decodes the value channel of up
 *        to max frames into val, and the temperature channel into temp when one is read and temp
 *        is not NULL. The same as that many src_next calls, every one a SRC_SAMPLE (an integer
 *        is always valid) with SRC_F_INTEGER (and SRC_F_TEMP with a temperature channel): the
 *        position advances by the frames read, and the end sets the trailing-bytes warning as
 *        src_next does.
 * \return frames decoded (at least 1 while a whole frame is left), 0 at the end, -1 on a read
 *         error or for a source of another format (src_error says which).
 */
long src_read_ints(src_t *s, int32_t *val, int32_t *temp, size_t max);

/**
 * \brief Bulk read of any raw binary format: decodes the value channel of up to max frames into
 *        val and the temperature channel into temp when one is read and temp is not NULL. Frame
 *        i is what src_next would give: a SRC_INVALID when val[i] is not finite, else a
 *        SRC_SAMPLE, with its temperature when temp[i] is finite. Positions and the end as
 *        src_read_ints.
 * \return frames decoded (at least 1 while a whole frame is left), 0 at the end, -1 on a read
 *         error or for a source that is not raw binary (src_error says which).
 */
long src_read_values(src_t *s, double *val, double *temp, size_t max);

/** \brief The message of the last SRC_ERROR. */
const char *src_error(const src_t *s);

/** \brief A warning the source wants shown after the end (e.g. trailing bytes), or "". */
const char *src_warning(const src_t *s);

/** \brief Current line (text) or frame (binary) number, 1-based, for messages. */
uint64_t src_position(const src_t *s);

/** \brief What the input records about itself (valid until src_close). */
const src_info_t *src_info(const src_t *s);

/** \brief Decoder and log-reader counters of a log or LMP source (CRC errors, lost samples,
 *         damaged regions): 0 and *out filled, or -1 for the other kinds. */
int src_stream_stats(const src_t *s, stream_stats_t *out);

/** \brief Closes the source and frees it. */
void src_close(src_t *s);

/** \brief The options of a command line without input options: auto format, column 0, one
 *         binary channel (0), no temperature column or channel, LMP axis z and temperature 0. */
void src_opts_default(src_opts_t *o);

#endif
