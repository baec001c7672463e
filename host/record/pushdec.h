/* The one push decoder from bytes to samples (DESIGN.md section 2.3): `tg8a log` and a live
 * `tg8a selftest` feed it what the port delivers, the stream reader (stream.c, behind `dump`,
 * `analyze` and `selftest` on files) what it reads; all get the same samples, frames and counters.
 *
 *     pdec_t d; pdec_init(&d, &cfg);
 *     while (bytes arrive) {
 *         size_t off = 0, used;
 *         while (pdec_next(&d, buf + off, n - off, &used, &ev) > 0) { off += used; ...ev... }
 *     }
 *     while (pdec_finish(&d, at_eof, &ev) > 0) { ...ev... }   // end of input or a lost link
 *
 * Input is LMP frames (raw or calibrated, or the first sample type seen) or text lines
 * "rate[,temperature]". Events: a sample (with the samples the sensor counter says were lost just
 * before it, and the frame it came from), or a frame of a non-sample layout (reports, chunks)
 * when cfg.frames is set.
 *
 * Damage is counted per frame, not per resync attempt: one corrupted frame makes the library's
 * decoder try several false candidates (every 0xFF in it) and count each as a CRC error, but it
 * is one damaged region of skipped bytes. bad_frames counts those regions: one for each run of
 * skipped bytes between two good frames. Runs before the first good frame and after the last are
 * not counted (they are in the library's bytes_skipped): joining a stream in the middle of a
 * frame, or stopping in the middle of one, is normal, and its tail holds false preambles (every
 * 0xFF byte of a negative code) that fail their CRC like damage would.
 *
 * Text: a UTF-8 byte order mark at the start is skipped; LF, CRLF and CR end a line; a line with
 * a NUL byte, an over-long line (more than PDEC_LINE_MAX bytes) or a line that is not a number
 * pair is skipped and counted (bad_lines, first_bad_line; NUL lines also in nul_lines), never cut
 * short silently.
 */
#ifndef HOST_RECORD_PUSHDEC_H
#define HOST_RECORD_PUSHDEC_H

#include <stddef.h>
#include <stdint.h>

#include "record/samples.h"
#include "tg8a_lmp.h"

#define PDEC_LINE_MAX 4096

typedef enum {
    PDEC_LMP = 0,      /* raw frames (type 0x0A) */
    PDEC_LMP_CAL = 1,  /* calibrated frames (type 0x0B) */
    PDEC_LMP_AUTO = 2, /* the type of the first sample frame */
    PDEC_TEXT = 3
} pdec_mode_t;

typedef struct {
    pdec_mode_t mode;
    uint8_t rate_axis;  /* tg8a_lmp_axis_t (0: z) */
    uint8_t temp_index; /* temperature 0..3 */
    int frames;         /* deliver frames of non-sample layouts as PDEC_EV_FRAME (else counted in
                           other_frames) */
} pdec_cfg_t;

enum { PDEC_EV_SAMPLE = 1, PDEC_EV_FRAME = 2 };

typedef struct {
    int type;
    sample_t sample;        /* PDEC_EV_SAMPLE */
    uint64_t lost;          /* samples missing just before it by the sensor counter (LMP) */
    int from_frame;         /* the sample came from frame (LMP), not from a text line */
    tg8a_lmp_frame_t frame; /* LMP: the frame; data valid until the next call */
} pdec_ev_t;

typedef struct {
    uint64_t bytes_in;
    uint64_t samples;         /* sample events */
    uint64_t frames_ok;       /* good frames of any type */
    uint64_t bad_frames;      /* damaged regions (see above) */
    uint64_t other_frames;    /* good frames of a known layout not delivered (another type) */
    uint64_t lines;           /* text lines ended */
    uint64_t bad_lines;       /* text lines skipped as malformed (NUL, over-long included) */
    uint64_t first_bad_line;  /* 1-based line number of the first, 0: none */
    uint64_t nul_lines;       /* of them with a NUL byte */
    uint64_t first_nul_line;
    uint64_t since_good;      /* bytes since the last good frame or text line (garbage check) */
    tg8a_lmp_counters_t lmp;  /* the library decoder's own counters (every resync candidate) */
} pdec_counters_t;

typedef struct {
    pdec_cfg_t cfg;
    tg8a_lmp_dec_t dec;
    tg8a_lmp_select_t sel;
    uint8_t want_type; /* 0: not locked yet (PDEC_LMP_AUTO) */
    pdec_counters_t c;
    /* damage accounting: the library's bytes_skipped at the last good frame */
    int have_good;
    uint64_t skip_mark;
    /* text */
    char line[PDEC_LINE_MAX + 1];
    size_t line_len;
    int line_long, line_nul;
    int skip_lf;     /* the previous line ended with CR: an LF right after belongs to it */
    int at_start;    /* nothing seen yet: a byte order mark may come */
    size_t bom_pos;  /* bytes of the byte order mark matched so far */
    int seen_content;
    uint64_t text_index;
    int finishing;   /* inside pdec_finish: the library decoder is being drained */
} pdec_t;

/** \brief Initialises the decoder (cfg NULL: raw frames, axis z, temperature 0). Returns 0, or -1
 *         for an axis or temperature index out of range. */
int pdec_init(pdec_t *d, const pdec_cfg_t *cfg);

/**
 * \brief Feeds bytes p[0..n): returns 1 with an event in *ev and the bytes consumed in *used
 *        (call again with the rest), or 0 when all n bytes are consumed (*used = n).
 */
int pdec_next(pdec_t *d, const uint8_t *p, size_t n, size_t *used, pdec_ev_t *ev);

/**
 * \brief The input ended (eof = 1) or the link was lost (eof = 0): frames still waiting behind a
 *        false header, and at the end of input a last text line without its newline (a partial
 *        line at a lost link is dropped and counted bad). Returns 1 with an event (call again),
 *        0 when done; the decoder then takes a new connection's bytes.
 */
int pdec_finish(pdec_t *d, int eof, pdec_ev_t *ev);

/** \brief The counters (the library decoder's included). */
void pdec_counters(const pdec_t *d, pdec_counters_t *out);

/** \brief The frame type the decoder reads (0 while PDEC_LMP_AUTO has not locked yet; 0 for text). */
uint8_t pdec_type(const pdec_t *d);

/** \brief Converts a decoded LMP frame sample to a tool sample (physical units, flags). */
void pdec_sample_from_lmp(const tg8a_lmp_frame_t *f, const tg8a_lmp_sample_t *ls, sample_t *out);

#endif
