/* The one JSON writer (host/base/json.c): string escaping (quotes, backslash, every control
 * byte, DEL; UTF-8 passes through unchanged), numbers (%.17g round-trip, null for NaN and the
 * infinities), commas and layout of nested objects and arrays, and misuse reported rather than
 * written. Each case compares the exact bytes: the tool's JSON outputs are compared byte for byte
 * by the shell suites, so the writer's bytes are its contract. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/json.h"

/* A writer on a memory stream, and the bytes it produced. */
typedef struct {
    FILE *f;
    char *buf;
    size_t len;
    json_t j;
} sink_t;

static void sink_open(sink_t *s)
{
    s->buf = NULL;
    s->len = 0;
    s->f = open_memstream(&s->buf, &s->len);
    assert_non_null(s->f);
    json_init(&s->j, s->f);
}

/* Closes the stream, checks the bytes against want and frees them. */
static void sink_expect(sink_t *s, const char *want)
{
    assert_int_equal(fclose(s->f), 0);
    assert_string_equal(s->buf, want);
    free(s->buf);
}

static void string_escapes(void **state)
{
    (void)state;
    sink_t s;
    sink_open(&s);
    json_string(&s.j, "a\"b\\c/d");
    sink_expect(&s, "\"a\\\"b\\\\c/d\"");

    /* every control byte: the named escapes by name, the rest as \u00XX; DEL too */
    char ctl[40];
    size_t n = 0;
    for (int c = 1; c < 0x20; c++) {
        ctl[n++] = (char)c;
    }
    ctl[n++] = 0x7f;
    ctl[n] = '\0';
    sink_open(&s);
    json_string(&s.j, ctl);
    sink_expect(&s, "\"\\u0001\\u0002\\u0003\\u0004\\u0005\\u0006\\u0007\\u0008\\t\\n\\u000b"
                    "\\u000c\\r\\u000e\\u000f\\u0010\\u0011\\u0012\\u0013\\u0014\\u0015\\u0016"
                    "\\u0017\\u0018\\u0019\\u001a\\u001b\\u001c\\u001d\\u001e\\u001f\\u007f\"");

    /* UTF-8 (2-, 3- and 4-byte sequences) passes through byte for byte */
    sink_open(&s);
    json_string(&s.j, "\xc2\xb0" "C \xe2\x88\x9a" "h \xf0\x9f\x9b\xb0");
    sink_expect(&s, "\"\xc2\xb0" "C \xe2\x88\x9a" "h \xf0\x9f\x9b\xb0\"");

    /* keys are escaped like strings; NULL string is null */
    sink_open(&s);
    json_object(&s.j, JSON_INLINE);
    json_key_string(&s.j, "k\"\n", NULL);
    json_end(&s.j);
    sink_expect(&s, "{\"k\\\"\\n\": null}");
}

static void numbers(void **state)
{
    (void)state;
    sink_t s;
    sink_open(&s);
    json_array(&s.j, JSON_INLINE);
    json_number(&s.j, 0.1);
    json_number(&s.j, -0.0);
    json_number(&s.j, 1e300 * 1e10); /* +inf */
    json_number(&s.j, -(1e300 * 1e10));
    json_number(&s.j, (double)NAN);
    json_number(&s.j, 4.9406564584124654e-324); /* the smallest denormal */
    json_number(&s.j, 0.5);
    json_uint(&s.j, UINT64_MAX);
    json_int(&s.j, INT64_MIN);
    json_bool(&s.j, 1);
    json_bool(&s.j, 0);
    json_null(&s.j);
    json_end(&s.j);
    sink_expect(&s, "[0.10000000000000001, -0, null, null, null, 4.9406564584124654e-324, 0.5, "
                    "18446744073709551615, -9223372036854775808, true, false, null]");

    /* %.17g round-trips every double: a few hard ones read back bit for bit */
    const double v[] = {0.1, 1.0 / 3.0, 2.2250738585072014e-308, 1.7976931348623157e308,
                        123456789.123456789};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        sink_open(&s);
        json_number(&s.j, v[i]);
        assert_int_equal(fclose(s.f), 0);
        assert_true(strtod(s.buf, NULL) == v[i]);
        free(s.buf);
    }
}

static void layout_and_commas(void **state)
{
    (void)state;
    sink_t s;
    sink_open(&s);
    json_object(&s.j, JSON_BLOCK);
    json_key_uint(&s.j, "a", 1);
    json_key_uint(&s.j, "n_gaps", 2);
    json_same_line(&s.j);
    json_key_uint(&s.j, "n_missing", 3);
    json_key(&s.j, "rows");
    json_array(&s.j, JSON_BLOCK);
    json_object(&s.j, JSON_INLINE);
    json_key_number(&s.j, "x", 1.5);
    json_key_bool(&s.j, "y", 0);
    json_end(&s.j);
    json_object(&s.j, JSON_INLINE);
    json_end(&s.j);
    json_end(&s.j);
    json_key(&s.j, "empty_block");
    json_array(&s.j, JSON_BLOCK);
    json_end(&s.j);
    json_key(&s.j, "psd");
    json_object(&s.j, JSON_INLINE);
    json_key_string(&s.j, "m", "w");
    json_break(&s.j);
    json_key(&s.j, "v");
    json_array(&s.j, JSON_INLINE);
    json_number(&s.j, 1.0);
    json_number(&s.j, 2.0);
    json_end(&s.j);
    json_end(&s.j);
    json_end(&s.j);
    assert_false(json_error(&s.j));
    sink_expect(&s, "{\n"
                    "  \"a\": 1,\n"
                    "  \"n_gaps\": 2, \"n_missing\": 3,\n"
                    "  \"rows\": [\n"
                    "    {\"x\": 1.5, \"y\": false},\n"
                    "    {}\n"
                    "  ],\n"
                    "  \"empty_block\": [],\n"
                    "  \"psd\": {\"m\": \"w\",\n"
                    "    \"v\": [1, 2]}\n"
                    "}");
}

static void misuse_is_reported(void **state)
{
    (void)state;
    sink_t s;
    /* a value in an object without its key */
    sink_open(&s);
    json_object(&s.j, JSON_INLINE);
    json_uint(&s.j, 1);
    assert_true(json_error(&s.j));
    json_end(&s.j); /* nothing more is written after misuse */
    sink_expect(&s, "{");

    /* a key in an array; closing too often; two top-level values; a key without a value */
    sink_open(&s);
    json_array(&s.j, JSON_INLINE);
    json_key(&s.j, "k");
    assert_true(json_error(&s.j));
    sink_expect(&s, "[");
    sink_open(&s);
    json_end(&s.j);
    assert_true(json_error(&s.j));
    sink_expect(&s, "");
    sink_open(&s);
    json_null(&s.j);
    assert_false(json_error(&s.j));
    json_null(&s.j);
    assert_true(json_error(&s.j));
    sink_expect(&s, "null");
    sink_open(&s);
    json_object(&s.j, JSON_INLINE);
    json_key(&s.j, "k");
    json_end(&s.j);
    assert_true(json_error(&s.j));
    sink_expect(&s, "{\"k\": ");

    /* nesting deeper than the writer tracks */
    sink_open(&s);
    for (int i = 0; i < JSON_MAX_DEPTH; i++) {
        json_array(&s.j, JSON_INLINE);
    }
    assert_false(json_error(&s.j));
    json_array(&s.j, JSON_INLINE);
    assert_true(json_error(&s.j));
    assert_int_equal(fclose(s.f), 0);
    assert_int_equal(s.len, (size_t)JSON_MAX_DEPTH);
    free(s.buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(string_escapes),
        cmocka_unit_test(numbers),
        cmocka_unit_test(layout_and_commas),
        cmocka_unit_test(misuse_is_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
