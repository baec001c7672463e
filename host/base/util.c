/* Small helpers; see util.h. */
#include "base/util.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

void util_errf(char *dst, size_t n, const char *fmt, ...)
{
    if (dst == NULL || n == 0) {
        return;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dst, n, fmt, ap);
    va_end(ap);
}

double util_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int64_t util_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

int util_parse_double(const char *s, double *out)
{
    if (s == NULL || *s == '\0') {
        return -1;
    }
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    /* ERANGE with a non-zero finite result is gradual underflow: the value is the nearest
     * denormal, still a number (a denormal --resolution is how a denormal record is quantized);
     * an overflow or an underflow to zero is not the number written */
    if (end == s || *end != '\0' || !isfinite(v) || (errno == ERANGE && v == 0.0)) {
        return -1;
    }
    *out = v;
    return 0;
}

int util_parse_u64(const char *s, uint64_t max, uint64_t *out)
{
    if (s == NULL || *s == '\0' || *s == '-' || *s == '+') {
        return -1;
    }
    char *end = NULL;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 0);
    if (end == s || *end != '\0' || errno == ERANGE || v > max) {
        return -1;
    }
    *out = (uint64_t)v;
    return 0;
}
