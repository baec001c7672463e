/* The one JSON writer of the tool: a small streaming writer every JSON output goes through
 * (`tg8a analyze --json`, `tg8a selftest --json`), so escaping, number format and commas are
 * decided in one place.
 *
 *   - Strings are escaped: '"', '\\', \n, \r, \t by name, every other byte below 0x20 and 0x7f
 *     as \u00XX; bytes of 0x80 and above pass through (UTF-8 stays UTF-8; a file name's other
 *     bytes are its own).
 *   - Numbers are printed with %.17g, so a double round-trips; NaN and infinities are `null`
 *     (JSON has no spelling for them; docs/DESIGN.md section 4.8).
 *   - Commas and ": " are written by the writer. Layout is the caller's choice per container:
 *     JSON_BLOCK puts each member on its own line, indented two spaces per level; JSON_INLINE
 *     separates members by ", " on one line; json_break() starts the next member of an inline
 *     container on a new line, json_same_line() keeps the next member of a block container on
 *     the current line. The layout only adds white space.
 *
 * Misuse (a key outside an object, a value where a key is due, closing what was not opened,
 * nesting deeper than JSON_MAX_DEPTH) writes nothing further and is reported by json_error(), so
 * a test can catch it; the output's stream errors are the caller's (ferror).
 */
#ifndef HOST_BASE_JSON_H
#define HOST_BASE_JSON_H

#include <stdint.h>
#include <stdio.h>

/** Deepest nesting the writer tracks (the tool's outputs need 5). */
#define JSON_MAX_DEPTH 16

/** Layout of a container. */
typedef enum {
    JSON_INLINE = 0, /**< members separated by ", " */
    JSON_BLOCK = 1   /**< one member per line, indented by two spaces per level */
} json_layout_t;

typedef struct {
    FILE *f;
    int depth;                          /* open containers */
    unsigned char object[JSON_MAX_DEPTH]; /* 1: object, 0: array */
    unsigned char layout[JSON_MAX_DEPTH]; /* json_layout_t of each container */
    unsigned char count[JSON_MAX_DEPTH];  /* members so far (saturates at 2) */
    unsigned char brk[JSON_MAX_DEPTH];    /* next member: 1 new line, 2 same line, 0 layout */
    int want_value;                     /* a key was written: its value is next */
    int done;                           /* the top-level value is complete */
    int err;                            /* misuse seen */
} json_t;

/** \brief Starts a writer on f (nothing is written yet). */
void json_init(json_t *j, FILE *f);

/** \brief Opens an object, as a value (top level, array element, or after json_key). */
void json_object(json_t *j, json_layout_t layout);

/** \brief Opens an array, as a value. */
void json_array(json_t *j, json_layout_t layout);

/** \brief Closes the innermost object or array (a non-empty block container closes on its own
 *         line). */
void json_end(json_t *j);

/** \brief The next member of the innermost (inline) container starts on a new line. */
void json_break(json_t *j);

/** \brief Writes the key of the next object member (escaped like a string). */
void json_key(json_t *j, const char *key);

/** \brief The next member of the innermost (block) container goes on the current line, after
 *         ", " (members that belong together, such as a count and its total). */
void json_same_line(json_t *j);

/** \brief A string value (NULL is written as null). */
void json_string(json_t *j, const char *s);

/** \brief A number value: %.17g, or null when v is NaN or infinite. */
void json_number(json_t *j, double v);

/** \brief An unsigned integer value. */
void json_uint(json_t *j, uint64_t v);

/** \brief A signed integer value. */
void json_int(json_t *j, int64_t v);

/** \brief true or false. */
void json_bool(json_t *j, int v);

/** \brief null. */
void json_null(json_t *j);

/** \brief json_key then json_number; the shorthand of most members. */
void json_key_number(json_t *j, const char *key, double v);

/** \brief json_key then json_uint. */
void json_key_uint(json_t *j, const char *key, uint64_t v);

/** \brief json_key then json_string. */
void json_key_string(json_t *j, const char *key, const char *s);

/** \brief json_key then json_bool. */
void json_key_bool(json_t *j, const char *key, int v);

/** \brief Writes s as a JSON string literal, quotes included, to f (no writer state). */
void json_write_string(FILE *f, const char *s);

/** \brief 1 if the writer was misused (see above), else 0. */
int json_error(const json_t *j);

#endif
