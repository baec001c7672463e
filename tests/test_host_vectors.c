/* The engine against the reference vectors (tests/vectors/NAME.vec, written by ref/gen_vectors.py
 * from NumPy): every host statistic (adev oadev hdev ohdev mdev tdev totdev) at every m a vector
 * lists. The vectors are integer counts, so the engine's sums are exact: the deviations agree to
 * 1e-12 relative (the reference's double arithmetic) and the term counts exactly.
 *
 * The directory is $TG8A_VECTOR_DIR if set, else tests/vectors. No vector at all is a failure:
 * a suite that passes because it found nothing to check would hide a broken checkout. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/engine.h"
#include "vectors.h"

static const char *vector_dir(void)
{
    const char *d = getenv("TG8A_VECTOR_DIR");
    return (d != NULL && d[0] != '\0') ? d : tg8a_test_path("vectors");
}

static unsigned check_one(const char *path)
{
    vec_t v;
    assert_int_equal(vec_load(path, &v), 0);
    eng_t e;
    char msg[512];
    double scale = v.scale > 0 ? v.scale : 1.0, tau0 = v.tau0 > 0 ? v.tau0 : 1.0;
    assert_int_equal(eng_open(&e, spool_tmpdir(NULL), scale, tau0, msg, sizeof msg), 0);
    for (size_t i = 0; i < v.n_items; i++) {
        switch (v.items[i].kind) {
        case VEC_SAMPLE:
            assert_int_equal(eng_add(&e, v.items[i].value, msg, sizeof msg), 0);
            break;
        case VEC_GAP:
            eng_gap(&e);
            break;
        case VEC_INVALID:
            eng_invalid(&e);
            break;
        }
    }
    assert_int_equal(eng_finish(&e, msg, sizeof msg), 0);
    if (eng_n_samples(&e) != v.n_valid || eng_n_invalid(&e) != v.n_invalid ||
        eng_n_segments(&e) != v.n_segments) {
        print_error("%s: counts %llu %llu %llu, vector says %llu %llu %u\n", path,
                    (unsigned long long)eng_n_samples(&e), (unsigned long long)eng_n_invalid(&e),
                    (unsigned long long)eng_n_segments(&e), (unsigned long long)v.n_valid,
                    (unsigned long long)v.n_invalid, v.n_segments);
        fail();
    }
    unsigned checked = 0;
    /* every m any expectation mentions: the host keys must have a value there or no terms */
    for (size_t i = 0; i < v.n_expect; i++) {
        uint64_t m = v.expect[i].m;
        int seen = 0;
        for (size_t j = 0; j < i; j++) {
            seen |= v.expect[j].m == m;
        }
        if (seen) {
            continue;
        }
        eng_point_t p[ENG_NSTATS];
        assert_int_equal(eng_compute(&e, m, ENG_ALL, p, msg, sizeof msg), 0);
        for (unsigned s = 0; s < ENG_NSTATS; s++) {
            const vec_expect_t *x = vec_find(&v, eng_stat_name((eng_stat_t)s), (uint32_t)m);
            if (x == NULL) {
                if (p[s].n_terms != 0) {
                    print_error("%s: %s m=%llu has %llu terms, the vector none\n", path,
                                eng_stat_name(s), (unsigned long long)m,
                                (unsigned long long)p[s].n_terms);
                    fail();
                }
                assert_int_equal(p[s].status, ENG_NODATA);
                continue;
            }
            if (p[s].n_terms != x->n_terms || p[s].status != ENG_OK) {
                print_error("%s: %s m=%llu: %llu terms (status %d), the vector %u\n", path,
                            eng_stat_name(s), (unsigned long long)m,
                            (unsigned long long)p[s].n_terms, (int)p[s].status, x->n_terms);
                fail();
            }
            /* exact integer sums here; the reference rounds in double: 1e-12 relative */
            tg8a_assert_close_at(p[s].dev, x->value, 0.0, 1e-12, path, __FILE__, __LINE__);
            checked++;
        }
    }
    eng_close(&e);
    vec_free(&v);
    return checked;
}

static void engine_matches_every_vector(void **state)
{
    (void)state;
    char **paths;
    int n = tg8a_test_list(vector_dir(), ".vec", &paths);
    if (n <= 0) {
        print_error("no .vec files in %s: run `make ref` (ref/gen_vectors.py) to write them\n",
                    vector_dir());
        fail();
    }
    unsigned checked = 0;
    for (int i = 0; i < n; i++) {
        checked += check_one(paths[i]);
    }
    tg8a_test_list_free(paths, n);
    print_message("# %u host values checked in %d vector files\n", checked, n);
    /* vectors without a single host value would check nothing */
    assert_true(checked > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(engine_matches_every_vector)};
    return cmocka_run_group_tests_name("host_vectors_" TG8A_VARIANT, tests, NULL, NULL);
}
