/* The JSON writer; see json.h. */
#include "base/json.h"

#include <inttypes.h>
#include <math.h>

void json_init(json_t *j, FILE *f)
{
    j->f = f;
    j->depth = 0;
    j->want_value = 0;
    j->done = 0;
    j->err = 0;
    for (int i = 0; i < JSON_MAX_DEPTH; i++) {
        j->object[i] = j->layout[i] = j->count[i] = j->brk[i] = 0;
    }
}

int json_error(const json_t *j)
{
    return j->err;
}

static void indent(json_t *j, int level)
{
    fputc('\n', j->f);
    for (int i = 0; i < level; i++) {
        fputs("  ", j->f);
    }
}

/* What goes before a member of the innermost container: nothing for the first of an inline
 * one, a comma unless first, and a line break for block layout or after json_break. */
static void separator(json_t *j)
{
    int i = j->depth - 1;
    /* brk: 1 json_break (a new line), 2 json_same_line (no new line), 0 the layout's */
    int newline = j->brk[i] == 1 || (j->brk[i] == 0 && j->layout[i] == JSON_BLOCK);
    if (j->count[i] > 0) {
        fputc(',', j->f);
        if (!newline) {
            fputc(' ', j->f);
        }
    }
    if (newline) {
        indent(j, j->depth);
    }
    j->brk[i] = 0;
    if (j->count[i] < 2) {
        j->count[i]++;
    }
}

/* Before any value: checks that a value may come here and writes its separator. Returns 0 if
 * the value may be written. */
static int begin_value(json_t *j)
{
    if (j->err) {
        return -1;
    }
    if (j->want_value) {
        j->want_value = 0; /* the key wrote the separator */
        return 0;
    }
    if (j->depth == 0) {
        if (j->done) {
            j->err = 1; /* a second top-level value */
            return -1;
        }
        return 0;
    }
    if (j->object[j->depth - 1]) {
        j->err = 1; /* an object member needs its key first */
        return -1;
    }
    separator(j);
    return 0;
}

static void end_value(json_t *j)
{
    if (j->depth == 0) {
        j->done = 1;
    }
}

static void open_container(json_t *j, int object, json_layout_t layout)
{
    if (begin_value(j) != 0) {
        return;
    }
    if (j->depth >= JSON_MAX_DEPTH) {
        j->err = 1;
        return;
    }
    fputc(object ? '{' : '[', j->f);
    j->object[j->depth] = (unsigned char)object;
    j->layout[j->depth] = (unsigned char)layout;
    j->count[j->depth] = 0;
    j->brk[j->depth] = 0;
    j->depth++;
}

void json_object(json_t *j, json_layout_t layout)
{
    open_container(j, 1, layout);
}

void json_array(json_t *j, json_layout_t layout)
{
    open_container(j, 0, layout);
}

void json_end(json_t *j)
{
    if (j->err) {
        return;
    }
    if (j->depth == 0 || j->want_value) {
        j->err = 1; /* nothing open, or a key without its value */
        return;
    }
    int i = j->depth - 1;
    if (j->layout[i] == JSON_BLOCK && j->count[i] > 0) {
        indent(j, j->depth - 1);
    }
    fputc(j->object[i] ? '}' : ']', j->f);
    j->depth--;
    end_value(j);
}

void json_break(json_t *j)
{
    if (!j->err && j->depth > 0) {
        j->brk[j->depth - 1] = 1;
    }
}

void json_same_line(json_t *j)
{
    if (!j->err && j->depth > 0) {
        j->brk[j->depth - 1] = 2;
    }
}

void json_write_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"':
            fputs("\\\"", f);
            break;
        case '\\':
            fputs("\\\\", f);
            break;
        case '\n':
            fputs("\\n", f);
            break;
        case '\r':
            fputs("\\r", f);
            break;
        case '\t':
            fputs("\\t", f);
            break;
        default:
            if (*p < 0x20 || *p == 0x7f) {
                fprintf(f, "\\u%04x", (unsigned)*p);
            } else {
                fputc(*p, f); /* UTF-8 passes through; other bytes are the file name's own */
            }
        }
    }
    fputc('"', f);
}

void json_key(json_t *j, const char *key)
{
    if (j->err) {
        return;
    }
    if (j->depth == 0 || !j->object[j->depth - 1] || j->want_value) {
        j->err = 1; /* a key outside an object, or two keys in a row */
        return;
    }
    separator(j);
    json_write_string(j->f, key);
    fputs(": ", j->f);
    j->want_value = 1;
}

void json_string(json_t *j, const char *s)
{
    if (s == NULL) {
        json_null(j);
        return;
    }
    if (begin_value(j) == 0) {
        json_write_string(j->f, s);
        end_value(j);
    }
}

void json_number(json_t *j, double v)
{
    if (!isfinite(v)) {
        json_null(j);
        return;
    }
    if (begin_value(j) == 0) {
        fprintf(j->f, "%.17g", v);
        end_value(j);
    }
}

void json_uint(json_t *j, uint64_t v)
{
    if (begin_value(j) == 0) {
        fprintf(j->f, "%" PRIu64, v);
        end_value(j);
    }
}

void json_int(json_t *j, int64_t v)
{
    if (begin_value(j) == 0) {
        fprintf(j->f, "%" PRId64, v);
        end_value(j);
    }
}

void json_bool(json_t *j, int v)
{
    if (begin_value(j) == 0) {
        fputs(v ? "true" : "false", j->f);
        end_value(j);
    }
}

void json_null(json_t *j)
{
    if (begin_value(j) == 0) {
        fputs("null", j->f);
        end_value(j);
    }
}

void json_key_number(json_t *j, const char *key, double v)
{
    json_key(j, key);
    json_number(j, v);
}

void json_key_uint(json_t *j, const char *key, uint64_t v)
{
    json_key(j, key);
    json_uint(j, v);
}

void json_key_string(json_t *j, const char *key, const char *s)
{
    json_key(j, key);
    json_string(j, s);
}

void json_key_bool(json_t *j, const char *key, int v)
{
    json_key(j, key);
    json_bool(j, v);
}
