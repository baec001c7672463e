/* Small helpers shared by the tg8a host commands. */
#ifndef HOST_BASE_UTIL_H
#define HOST_BASE_UTIL_H

#include <stddef.h>
#include <stdint.h>

/** \brief snprintf into a message buffer; truncation of a long path in a message is fine (and,
 *         unlike snprintf, does not trip -Wformat-truncation). */
void util_errf(char *dst, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/** \brief Monotonic clock in milliseconds and seconds (for pacing, time-outs and status only;
 *         samples are never timed by it). */
int64_t util_now_ms(void);
double util_now_s(void);

/** \brief Parses a whole decimal/float number; returns 0, or -1 if s is not entirely a finite
 *         number (a denormal is a number; one that underflows to 0 or overflows is not). */
int util_parse_double(const char *s, double *out);

/** \brief Parses a whole unsigned integer (decimal or 0x hex) in [0, max]; returns 0 or -1. */
int util_parse_u64(const char *s, uint64_t max, uint64_t *out);

#endif
