/* Shared test helpers; see tg8a_test.h. */
#include "tg8a_test.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void tg8a_assert_close_at(double actual, double expected, double atol, double rtol,
                          const char *what, const char *file, int line)
{
    double diff = fabs(actual - expected);
    if (!(diff <= atol + rtol * fabs(expected))) {
        print_error("%s:%d: %s = %.17g, expected %.17g (|diff| %.3g > %.3g + %.3g * |expected|)\n",
                    file, line, what, actual, expected, diff, atol, rtol);
        _fail(file, line);
    }
}

const char *tg8a_test_path(const char *relative)
{
    static char buf[4][4096];
    static int slot;
    const char *root = getenv("TESTS");
    char *out = buf[slot++ & 3];
    snprintf(out, sizeof buf[0], "%s/%s", root != NULL && root[0] != '\0' ? root : "tests", relative);
    return out;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int tg8a_test_list(const char *dir, const char *ext, char ***paths)
{
    *paths = NULL;
    DIR *d = opendir(dir);
    if (d == NULL) {
        perror(dir);
        return -1;
    }
    int n = 0, cap = 0;
    size_t el = strlen(ext);
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len <= el || strcmp(e->d_name + len - el, ext) != 0) {
            continue;
        }
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **p = realloc(*paths, (size_t)cap * sizeof *p);
            if (p == NULL) {
                closedir(d);
                tg8a_test_list_free(*paths, n);
                *paths = NULL;
                return -1;
            }
            *paths = p;
        }
        size_t sz = strlen(dir) + len + 2;
        (*paths)[n] = malloc(sz);
        if ((*paths)[n] == NULL) {
            closedir(d);
            tg8a_test_list_free(*paths, n);
            *paths = NULL;
            return -1;
        }
        snprintf((*paths)[n], sz, "%s/%s", dir, e->d_name);
        n++;
    }
    closedir(d);
    if (n > 0) {
        qsort(*paths, (size_t)n, sizeof **paths, cmp_str);
    }
    return n;
}

void tg8a_test_list_free(char **paths, int n)
{
    for (int i = 0; i < n; i++) {
        free(paths[i]);
    }
    free(paths);
}

const char *tg8a_test_write_tmp(const void *data, size_t n)
{
    static char path[512];
    const char *dir = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/tg8a-test-XXXXXX",
             dir != NULL && dir[0] != '\0' ? dir : "/tmp");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *p = data;
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        assert_true(w > 0);
        p += w;
        n -= (size_t)w;
    }
    close(fd);
    return path;
}

uint64_t tg8a_test_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

double tg8a_test_from_bits(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}
