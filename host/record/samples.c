/* Sample CSV output and text-line parsing; see samples.h. */
#include "record/samples.h"

#include <ctype.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void sample_csv_header(FILE *f)
{
    fputs("index,rate,temperature,flags\n", f);
}

void sample_csv_line(FILE *f, const sample_t *s)
{
    if ((s->flags & SAMPLE_F_NO_TEMP) != 0u) {
        fprintf(f, "%" PRIu64 ",%.17g,,%u\n", s->index, s->rate, (unsigned)s->flags);
    } else {
        fprintf(f, "%" PRIu64 ",%.17g,%.17g,%u\n", s->index, s->rate, s->temp, (unsigned)s->flags);
    }
}

static const char *skip_space(const char *p)
{
    /* the white space of the text format: \v and \f too, as the sniffer and source.c have it */
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == '\v' || *p == '\f') {
        p++;
    }
    return p;
}

int sample_parse_text_line(const char *line, int first_line, double *rate, double *temp,
                         int *has_temp)
{
    const char *p = skip_space(line);
    if (*p == '\0' || *p == '#') {
        return 0;
    }
    char *end = NULL;
    double r = strtod(p, &end);
    if (end == p) {
        /* a first line of words is a column header ("rate,temperature") */
        return first_line && isalpha((unsigned char)*p) ? 0 : -1;
    }
    p = end;
    while (*p == ' ' || *p == '\t' || *p == '\v' || *p == '\f') {
        p++;
    }
    *has_temp = 0;
    *temp = (double)NAN; /* NAN is a float: the cast keeps clang's -Wdouble-promotion quiet */
    if (*p == ',' || *p == ';') {
        p++;
    }
    p = skip_space(p);
    if (*p != '\0') {
        double t = strtod(p, &end);
        if (end == p) {
            return -1;
        }
        p = skip_space(end);
        /* further columns are ignored, so files with more channels still read */
        if (*p != '\0' && *p != ',' && *p != ';' && !isdigit((unsigned char)*p) && *p != '-' &&
            *p != '+' && *p != '.' && *p != '#') {
            return -1;
        }
        *temp = t;
        *has_temp = 1;
    }
    *rate = r;
    return 1;
}
