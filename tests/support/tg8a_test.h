/* Shared test helpers: CMocka's includes in the order it needs, and a close-to assertion that prints
 * both values in full (CMocka 1.1.5 has no assert_double_equal). */
#ifndef TG8A_TEST_H
#define TG8A_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#ifndef TG8A_VARIANT
#define TG8A_VARIANT "host"
#endif

/**
 * \brief Fails the test unless |actual - expected| <= atol + rtol * |expected| (the CMSIS-DSP
 *        form); NaN on either side fails. Both values are printed with %.17g.
 */
void tg8a_assert_close_at(double actual, double expected, double atol, double rtol,
                          const char *what, const char *file, int line);

#define assert_close(actual, expected, atol, rtol)                                             \
    tg8a_assert_close_at((actual), (expected), (atol), (rtol), #actual, __FILE__, __LINE__)

/** \brief The bits of a double (for bit-exact comparisons). */
uint64_t tg8a_test_bits(double x);

/** \brief The double of these bits. */
double tg8a_test_from_bits(uint64_t u);

/** \brief Path of a file under tests/ (the TESTS environment variable, else "tests"). */
const char *tg8a_test_path(const char *relative);

/** \brief Sorted paths of dir's files whose names end in ext (".vec", ".stats"); malloc'ed, free
 *         with tg8a_test_list_free. Returns the count, or -1 (with a message) if dir cannot be read. */
int tg8a_test_list(const char *dir, const char *ext, char ***paths);

/** \brief Frees a list from tg8a_test_list. */
void tg8a_test_list_free(char **paths, int n);

/** \brief Writes n bytes to a fresh file in $TMPDIR (else /tmp) and returns its path (a static
 *         buffer, overwritten by the next call); the caller unlinks it. Fails the test on error. */
const char *tg8a_test_write_tmp(const void *data, size_t n);

#endif
