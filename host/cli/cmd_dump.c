/* tg8a dump: decoded samples of a log, an LMP capture or text, as CSV index,rate,temperature,flags
 * (samples.h), with the damage found reported on stderr. */
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "record/channels.h"
#include "record/samples.h"
#include "record/stream.h"
#include "tg8a_selftest.h"
#include "base/util.h"

static void usage(FILE *f)
{
    fputs("usage: tg8a dump [FILE|-] [options]\n"
          "Prints the samples of a tg8a log, an LMP frame capture or a text file as CSV:\n"
          "  index,rate,temperature,flags\n"
          "index is the unwrapped sensor sample counter (the sample number for text), rate in\n"
          "deg/s and temperature in degC exactly as recorded (%.17g), flags 1 = invalid rate\n"
          "(saturated or flagged), 2 = invalid temperature, 4 = no temperature. Missing samples\n"
          "do not appear (the index jumps); damage found is reported on stderr. An empty input\n"
          "or a log cut inside its magic is an error (exit 2).\n"
          "\n"
          "  -f, --format F   auto (default: a log by its magic, LMP if binary, else text), log,\n"
          "                   lmp (raw frames), lmp-cal (calibrated frames), text\n"
          "      --axis x|y|z rate axis of LMP frames (default z)\n"
          "      --temp N     temperature channel 0..3 of LMP frames (default 0)\n"
          "      --all        every channel of the frame after the four columns: gx,gy,gz (deg/s),\n"
          "                   ax,ay,az (g), t0..t3 (degC), chan_invalid (bit c: channel c in that\n"
          "                   order is not a measurement); empty for input without them (text,\n"
          "                   logs of format version 1)\n"
          "      --gaps       also print each gap as a line \"# gap FIRST COUNT REASON\"\n"
          "      --no-reports do not print firmware reports and self-test records (below)\n"
          "      --no-header  no CSV header line\n"
          "  -q, --quiet      no report on stderr\n"
          "\n"
          "LMP input may also carry frames of the library's report layouts (lib/tg8a_lmp.h), which\n"
          "the example firmware sends: each report (type 0x50) is printed as a comment line\n"
          "  # report index=I counter=C st_state=... n_samples=... bias=... (every field of the\n"
          "    layout table, doubles with %.17g)\n"
          "and a self-test record sent in chunks (type 0x51) is reassembled, checked (CRC) and\n"
          "printed as\n"
          "  # selftest crc=ok verdict=pass|fail state=... checked=0x.. failed=0x.. reasons=...\n"
          "    n_samples=... bias=... arw=... (the measured values)\n"
          "  # selftest-identity version=1|2 serial=\"...\" limits_hash=<hex>|none\n"
          "    (the unit's serial number, a space, quote or backslash in it as \\xHH; the\n"
          "    SHA-256 of the limits it was tested against, none when the record has none)\n"
          "  # selftest-hex <the record's bytes in hex>\n"
          "A damaged or incomplete record is printed as \"# selftest damaged: <why>\" and counted\n"
          "on stderr.\n",
          f);
}

/* A report (or any described non-sample frame except chunks): every field of its table row. */
static void print_described(const tg8a_lmp_frame_t *f)
{
    const tg8a_lmp_layout_t *lay = f->layout;
    printf("# %s index=%" PRIu64, lay->name, f->index);
    for (uint32_t i = 0; i < lay->n_fields; i++) {
        const tg8a_lmp_field_t *fd = &lay->fields[i];
        uint64_t u = 0;
        double d = 0.0;
        if (tg8a_lmp_field_get(f, i, &u, &d) != TG8A_OK) {
            continue; /* a raw byte field */
        }
        if (fd->type == TG8A_LMP_FT_F64) {
            printf(" %s=%.17g", fd->name, d);
        } else if (u < fd->n_names) {
            printf(" %s=%s", fd->name, fd->names[u]);
        } else if (strstr(fd->name, "failed") != NULL || strstr(fd->name, "checked") != NULL) {
            printf(" %s=0x%08" PRIx64, fd->name, u); /* bit sets */
        } else {
            printf(" %s=%" PRIu64, fd->name, u);
        }
    }
    putchar('\n');
}

static const char *const check_names[TG8A_ST_N_CHECKS] = {
    "duration", "bias", "arw", "bias_instability", "temperature", "invalid", "saturation",
    "frame_errors"};
static const char *const state_names[3] = {"warmup", "measuring", "done"};

/* The record's identity (version 2): the serial number quoted, with a space, a quote or a
 * backslash as \xHH so that the line stays whitespace-separated key=value pairs; the limits'
 * hash in hex, "none" when all zero (a version-1 record, or a firmware that did not set it). */
static void print_identity(const tg8a_selftest_result_t *r)
{
    printf("# selftest-identity version=%u serial=\"", (unsigned)r->version);
    for (size_t i = 0; i < TG8A_ST_SERIAL_BYTES && r->serial[i] != 0u; i++) {
        uint8_t c = r->serial[i];
        if (c == ' ' || c == '"' || c == '\\') {
            printf("\\x%02x", (unsigned)c);
        } else {
            putchar(c);
        }
    }
    int any = 0;
    for (size_t i = 0; i < TG8A_ST_LIMITS_HASH_BYTES; i++) {
        any |= r->limits_hash[i] != 0u;
    }
    printf("\" limits_hash=");
    if (!any) {
        printf("none");
    }
    for (size_t i = 0; any && i < TG8A_ST_LIMITS_HASH_BYTES; i++) {
        printf("%02x", (unsigned)r->limits_hash[i]);
    }
    putchar('\n');
}

/* Prints a reassembled record; 0 if it was good, -1 if damaged. */
static int print_record(const uint8_t *rec, size_t n)
{
    tg8a_selftest_result_t r;
    tg8a_status_t st = tg8a_selftest_deserialize(rec, n, &r);
    if (st != TG8A_OK) {
        printf("# selftest damaged: %s (%zu bytes)\n",
               st == TG8A_E_CRC ? "CRC mismatch"
               : st == TG8A_E_VERSION ? "unknown record version"
               : st == TG8A_E_SIZE ? "wrong length"
               : "not a self-test record",
               n);
        return -1;
    }
    printf("# selftest crc=ok verdict=%s state=%s checked=0x%08x failed=0x%08x failed_checks=",
           r.passed ? "pass" : "fail", (unsigned)r.state < 3 ? state_names[r.state] : "?",
           (unsigned)r.checked, (unsigned)r.failed);
    int any = 0;
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        if ((r.failed >> c) & 1u) {
            printf("%s%s", any ? "," : "", check_names[c]);
            any = 1;
        }
    }
    printf("%s reasons=", any ? "" : "none");
    for (int c = 0; c < TG8A_ST_N_CHECKS; c++) {
        printf("%s%u", c ? "," : "", (unsigned)r.reason[c]);
    }
    printf(" n_samples=%" PRIu64 " n_valid=%" PRIu64 " n_invalid=%" PRIu64 " n_saturated=%" PRIu64
           " n_warmup=%" PRIu64 " n_temp=%" PRIu64 " duration_s=%.17g bias=%.17g bias_std=%.17g"
           " arw=%.17g arw_lo=%.17g arw_hi=%.17g arw_tau=%.17g bias_instability=%.17g"
           " bias_instability_unc=%.17g temp_min=%.17g temp_max=%.17g temp_mean=%.17g\n",
           r.n_samples, r.n_valid, r.n_invalid, r.n_saturated, r.n_warmup, r.n_temp, r.duration_s,
           r.bias, r.bias_std, r.arw, r.arw_lo, r.arw_hi, r.arw_tau, r.bias_instability,
           r.bias_instability_unc, r.temp_min, r.temp_max, r.temp_mean);
    print_identity(&r);
    printf("# selftest-hex ");
    for (size_t i = 0; i < n; i++) {
        printf("%02x", rec[i]);
    }
    putchar('\n');
    return 0;
}

/* Reassembly of chunked messages: chunks of one message arrive in order, offset 0 first; a lost
 * chunk, a jump of the offset or a different message header drops what was collected. */
typedef struct {
    uint8_t buf[65535];
    size_t have;
    uint16_t total;
    uint8_t msg_type;
    int active;
    uint64_t records, damaged, incomplete;
} reasm_t;

static void take_chunk(reasm_t *a, const tg8a_lmp_frame_t *f)
{
    tg8a_lmp_chunk_t c;
    if (tg8a_lmp_chunk_unpack(f, &c) != TG8A_OK) {
        printf("# selftest damaged: inconsistent chunk header\n");
        a->damaged++;
        return;
    }
    if (a->active && (f->lost > 0 || c.offset != a->have || c.total != a->total ||
                      c.msg_type != a->msg_type)) {
        printf("# selftest damaged: chunks missing (%zu of %u bytes collected)\n", a->have,
               (unsigned)a->total);
        a->damaged++;
        a->active = 0;
    }
    if (!a->active) {
        if (c.offset != 0) {
            printf("# selftest damaged: a message without its first chunk\n");
            a->damaged++;
            return;
        }
        a->active = 1;
        a->have = 0;
        a->total = c.total;
        a->msg_type = c.msg_type;
    }
    memcpy(a->buf + a->have, c.data, c.n);
    a->have += c.n;
    if (a->have == a->total) {
        a->active = 0;
        if (a->msg_type == TG8A_LMP_MSG_SELFTEST_RECORD) {
            if (print_record(a->buf, a->have) == 0) {
                a->records++;
            } else {
                a->damaged++;
            }
        }
    }
}

static const char *reason_name(int r)
{
    switch (r) {
    case LOGFILE_GAP_COUNTER: return "counter";
    case LOGFILE_GAP_RECONNECT: return "reconnect";
    case LOGFILE_GAP_DAMAGED: return "damaged";
    default: return "unknown";
    }
}

/* --all: the four columns of sample_csv_line, then every channel (%.17g, exact) and the
 * channels' invalid bits. */
static void print_all(const sample_t *s)
{
    char base[160];
    if ((s->flags & SAMPLE_F_NO_TEMP) != 0u) {
        snprintf(base, sizeof base, "%" PRIu64 ",%.17g,,%u", s->index, s->rate, (unsigned)s->flags);
    } else {
        snprintf(base, sizeof base, "%" PRIu64 ",%.17g,%.17g,%u", s->index, s->rate, s->temp,
                 (unsigned)s->flags);
    }
    fputs(base, stdout);
    for (int c = 0; c < CHAN_N; c++) {
        if (CHAN_HAS(s->chan_mask, c) != 0u) {
            printf(",%.17g", s->chan[c]);
        } else {
            fputs(",", stdout);
        }
    }
    if (s->chan_mask != 0u) {
        printf(",%u\n", (unsigned)s->chan_invalid);
    } else {
        fputs(",\n", stdout);
    }
}

int cmd_dump(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"format", required_argument, NULL, 'f'}, {"axis", required_argument, NULL, 'A'},
        {"temp", required_argument, NULL, 'T'},   {"gaps", no_argument, NULL, 'g'},
        {"no-header", no_argument, NULL, 'H'},    {"quiet", no_argument, NULL, 'q'},
        {"no-reports", no_argument, NULL, 'R'},   {"help", no_argument, NULL, 'h'},
        {"all", no_argument, NULL, 'a'},          {NULL, 0, NULL, 0}};
    stream_opts_t opts;
    memset(&opts, 0, sizeof opts);
    int gaps = 0, header = 1, quiet = 0, reports = 1, all = 0;
    optind = 1;
    int o;
    while ((o = getopt_long(argc, argv, "f:qh", longopts, NULL)) != -1) {
        uint64_t u = 0;
        switch (o) {
        case 'f':
            if (stream_format_parse(optarg, &opts.format) != 0) {
                fprintf(stderr, "tg8a dump: --format: '%s' is not auto, log, lmp, lmp-cal or text\n",
                        optarg);
                return CLI_EXIT_ERROR;
            }
            break;
        case 'A':
            if (strlen(optarg) != 1 || strchr("xyz", optarg[0]) == NULL) {
                fprintf(stderr, "tg8a dump: --axis: '%s' is not x, y or z\n", optarg);
                return CLI_EXIT_ERROR;
            }
            opts.rate_axis = (uint8_t)(optarg[0] - 'x' + 1);
            break;
        case 'T':
            if (util_parse_u64(optarg, 3, &u) != 0) {
                fprintf(stderr, "tg8a dump: --temp: '%s' is not 0..3\n", optarg);
                return CLI_EXIT_ERROR;
            }
            opts.temp_index = (uint8_t)u;
            break;
        case 'g': gaps = 1; break;
        case 'a': all = 1; break;
        case 'H': header = 0; break;
        case 'R': reports = 0; break;
        case 'q': quiet = 1; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return CLI_EXIT_ERROR;
        }
    }
    if (argc - optind > 1) {
        fprintf(stderr, "tg8a dump: one input only (got '%s' and '%s')\n", argv[optind],
                argv[optind + 1]);
        return CLI_EXIT_ERROR;
    }
    const char *path = optind < argc ? argv[optind] : "-";
    opts.frames = reports;
    char err[1024];
    stream_t *s = stream_open(path, &opts, err, sizeof err);
    if (s == NULL) {
        fprintf(stderr, "tg8a dump: %s\n", err);
        return CLI_EXIT_ERROR;
    }
    static char obuf[1 << 16];
    setvbuf(stdout, obuf, _IOFBF, sizeof obuf);
    if (header && !all) {
        sample_csv_header(stdout);
    } else if (header) {
        fputs("index,rate,temperature,flags", stdout);
        for (int c = 0; c < CHAN_N; c++) {
            printf(",%s", chan_name(c));
        }
        fputs(",chan_invalid\n", stdout);
    }
    static reasm_t reasm;
    memset(&reasm, 0, sizeof reasm);
    uint64_t n_reports = 0;
    stream_event_t ev;
    int k;
    while ((k = stream_next(s, &ev)) > 0) {
        if (ev.type == STREAM_EV_SAMPLE && all) {
            print_all(&ev.sample);
        } else if (ev.type == STREAM_EV_SAMPLE) {
            sample_csv_line(stdout, &ev.sample);
        } else if (ev.type == STREAM_EV_FRAME) {
            if (ev.frame.layout->kind == TG8A_LMP_KIND_CHUNK) {
                take_chunk(&reasm, &ev.frame);
            } else {
                print_described(&ev.frame);
                n_reports++;
            }
        } else if (gaps) {
            printf("# gap %" PRIu64 " %" PRIu64 " %s%s\n", ev.gap_first, ev.gap_count,
                   reason_name(ev.gap_reason),
                   (ev.gap_flags & LOGFILE_GAP_F_ESTIMATED) != 0 ? " estimated" : "");
        }
    }
    if (reasm.active) {
        printf("# selftest damaged: the input ended inside a record (%zu of %u bytes)\n",
               reasm.have, (unsigned)reasm.total);
        reasm.incomplete++;
    }
    int rc = 0;
    if (k < 0) {
        fprintf(stderr, "tg8a dump: %s\n", stream_error(s));
        rc = CLI_EXIT_ERROR;
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "tg8a dump: cannot write the output\n");
        rc = CLI_EXIT_ERROR;
    }
    stream_stats_t st;
    stream_stats(s, &st);
    const stream_info_t *in = stream_info(s);
    if (!quiet) {
        char msg[1024];
        size_t n = 0;
#define ADD(...) n += (size_t)snprintf(msg + n, n < sizeof msg ? sizeof msg - n : 0, __VA_ARGS__)
        msg[0] = '\0';
        if (st.gaps > 0) {
            ADD("; %" PRIu64 " gaps, %" PRIu64 " samples missing", st.gaps, st.lost);
        }
        if (st.bad_frames > 0 || st.lmp.bytes_skipped > 0) {
            /* damaged frames (one per damaged region), not the decoder's resync candidates */
            ADD("; %" PRIu64 " CRC errors, %" PRIu64 " bytes skipped", st.bad_frames,
                st.lmp.bytes_skipped);
        }
        if (st.other_frames > 0 || st.lmp.unknown_type > 0 || st.lmp.bad_length > 0) {
            ADD("; %" PRIu64 " frames of other types skipped",
                st.other_frames + st.lmp.unknown_type + st.lmp.bad_length);
        }
        if (n_reports > 0 || reasm.records > 0) {
            ADD("; %" PRIu64 " reports, %" PRIu64 " self-test records", n_reports, reasm.records);
        }
        if (reasm.damaged > 0 || reasm.incomplete > 0) {
            ADD("; %" PRIu64 " damaged or incomplete self-test records",
                reasm.damaged + reasm.incomplete);
        }
        if (st.bad_lines > 0) {
            ADD("; %" PRIu64 " malformed lines skipped (first: line %" PRIu64 ")", st.bad_lines,
                st.first_bad_line);
        }
        if (st.nul_lines > 0) {
            ADD("; %" PRIu64 " of them with a NUL byte (first: line %" PRIu64 ")", st.nul_lines,
                st.first_nul_line);
        }
        if (st.log.corrupt_regions > 0) {
            ADD("; %" PRIu64 " damaged regions (%" PRIu64 " bytes, %" PRIu64
                " records) skipped",
                st.log.corrupt_regions, st.log.bytes_skipped, st.log.records_missing);
        }
        if (st.log.torn_bytes > 0) {
            ADD("; torn tail: %" PRIu64 " bytes dropped", st.log.torn_bytes);
        }
        if (in->format == STREAM_FMT_LOG && !st.log.clean_end) {
            ADD("; no end record (the logger did not close it)");
        }
#undef ADD
        if (msg[0] != '\0') {
            fprintf(stderr, "tg8a dump: %s: %" PRIu64 " samples (%s)%s\n", path, st.samples,
                    stream_format_name(in->format), msg);
        }
    }
    stream_close(s);
    return rc;
}
