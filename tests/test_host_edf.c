/* host/stats/edf.c: Greenhall & Riley's edf against ref/ci_ref.py's direct sums (tests/vectors/ci/
 * edf.vec), the large-J quadrature against the direct sum, SP 1065's totdev forms, segments. */
#include "tg8a_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "stats/edf.h"

static void reference_vectors(void **state)
{
    (void)state;
    FILE *f = fopen(tg8a_test_path("vectors/ci/edf.vec"), "r");
    assert_non_null(f);
    char line[256];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "tg8a-edf 1\n");
    unsigned n_declared = 0, n = 0, n_quad = 0;
    int ended = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        char name[16];
        int alpha;
        unsigned long long m, L;
        double want;
        if (line[0] == '#' || sscanf(line, "n %u", &n_declared) == 1) {
            continue;
        }
        if (strcmp(line, "end\n") == 0) {
            ended = 1;
            break;
        }
        assert_int_equal(sscanf(line, "%15s %d %llu %llu %la", name, &alpha, &m, &L, &want), 5);
        eng_stat_t s;
        assert_int_equal(eng_stat_parse(name, &s), 0);
        double got = edf_stat(s, alpha, m, L);
        /* The reference sums every term (math.fsum), we sum in double in another order: 1e-11
         * apart (measured 2e-12). Above EDF_JCAP terms our quadrature replaces the sum: 1e-9
         * (measured 6e-11). */
        int quad = s != ENG_ADEV && s != ENG_HDEV && 4u * m > EDF_JCAP;
        double tol = quad ? 1e-9 : 1e-11;
        n_quad += quad ? 1u : 0u;
        if (!(fabs(got - want) <= tol * want)) {
            print_error("%s alpha %d m %llu L %llu: %.17g, reference %.17g\n", name, alpha, m, L,
                        got, want);
            fail();
        }
        n++;
    }
    fclose(f);
    assert_true(ended);
    assert_int_equal(n, n_declared);
    assert_true(n > 400 && n_quad > 30);
}

/* The quadrature against the direct sum of the same parameters (J = 4m terms: 20000 here),
 * with the direct-sum limit lowered so that the quadrature runs. */
static void quadrature_matches_direct_sum(void **state)
{
    (void)state;
    const uint64_t m = 5000, N = 60001;
    unsigned cases = 0;
    for (int d = 2; d <= 3; d++) {
        for (int mod = 0; mod <= (d == 2); mod++) {
            for (int a = 2; a >= 2 - 2 * d; a--) {
                double q = edf_gr(a, d, m, mod, 1, N, 1000);
                double e = edf_gr(a, d, m, mod, 1, N, UINT64_MAX);
                /* graded Gauss-Legendre panels plus Euler-Maclaurin ends: measured 2e-10 */
                if (!(fabs(q - e) <= 1e-9 * e)) {
                    print_error("d %d mod %d alpha %d: quadrature %.17g, direct %.17g\n", d, mod,
                                a, q, e);
                    fail();
                }
                cases++;
            }
        }
    }
    assert_int_equal(cases, 17u);
    /* fewer terms than (d+1) S: J = M, the sum ends between two kinks */
    double q = edf_gr(0, 2, 20000, 0, 1, 60001, 1000);
    double e = edf_gr(0, 2, 20000, 0, 1, 60001, UINT64_MAX);
    assert_close(q, e, 0.0, 1e-9);
}

static void totdev_and_special_cases(void **state)
{
    (void)state;
    /* SP 1065: b L/m - c */
    assert_close(edf_stat(ENG_TOTDEV, 0, 8, 1000), 1.5 * 1000.0 / 8.0, 0.0, 1e-15);
    assert_close(edf_stat(ENG_TOTDEV, -1, 8, 1000), 1.17 * 1000.0 / 8.0 - 0.22, 0.0, 1e-15);
    assert_close(edf_stat(ENG_TOTDEV, -2, 8, 1000), 0.93 * 1000.0 / 8.0 - 0.36, 0.0, 1e-15);
    /* PM: SP 1065's simple overlapping-Allan forms, N = L + 1 */
    const double Np = 1001.0, mm = 8.0;
    assert_close(edf_stat(ENG_TOTDEV, 2, 8, 1000), (Np + 1) * (Np - 2 * mm) / (2 * (Np - mm)),
                 0.0, 1e-15);
    assert_close(edf_stat(ENG_TOTDEV, 1, 8, 1000),
                 exp(sqrt(log((Np - 1) / (2 * mm)) * log((2 * mm + 1) * (Np - 1) / 4))), 0.0,
                 1e-15);
    assert_true(isnan(edf_stat(ENG_TOTDEV, 0, 600, 1000))); /* m > L/2 */
    /* one term: edf 1 (M = 1 leaves only sz(0)^2 in the sum) */
    assert_close(edf_stat(ENG_ADEV, 0, 500, 1000), 1.0, 0.0, 1e-15);
    /* white FM, non-overlapped Allan at m = 1 is the textbook (N - 2)-ish: >= terms / 2 */
    double e = edf_stat(ENG_ADEV, 0, 1, 1000);
    assert_true(e > 400.0 && e < 1000.0);
    /* overlapping never has fewer edf than non-overlapping */
    for (int a = 2; a >= -2; a--) {
        assert_true(edf_stat(ENG_OADEV, a, 16, 1000) >= edf_stat(ENG_ADEV, a, 16, 1000));
    }
    /* outside the domain */
    assert_true(isnan(edf_gr(3, 2, 4, 0, 1, 1000, EDF_JCAP)));
    assert_true(isnan(edf_gr(-3, 2, 4, 0, 1, 1000, EDF_JCAP)));
    assert_true(edf_gr(-4, 3, 4, 0, 1, 1000, EDF_JCAP) > 0.0);
    assert_true(isnan(edf_gr(0, 4, 4, 0, 1, 1000, EDF_JCAP)));
    assert_true(isnan(edf_gr(0, 2, 0, 0, 1, 1000, EDF_JCAP)));
    assert_true(isnan(edf_gr(0, 2, 500, 0, 1, 1000, EDF_JCAP))); /* N < L = 1 + 2m */
    assert_true(isnan(edf_stat(ENG_NSTATS, 0, 1, 1000)));
    assert_int_equal(edf_alpha_min(ENG_OADEV), -2);
    assert_int_equal(edf_alpha_min(ENG_OHDEV), -4);
}

static void segments_pool(void **state)
{
    (void)state;
    const eng_seg_t one[1] = {{0, 1000}};
    const eng_seg_t two[2] = {{0, 1000}, {1000, 1000}};
    const eng_seg_t mixed[3] = {{0, 1000}, {1000, 5}, {1005, 400}};
    double e1 = edf_stat(ENG_OADEV, 0, 4, 1000);
    assert_close(edf_segments(ENG_OADEV, 0, 4, one, 1), e1, 0.0, 0.0);
    /* equal independent segments: edf adds up */
    assert_close(edf_segments(ENG_OADEV, 0, 4, two, 2), 2.0 * e1, 0.0, 1e-14);
    /* (sum n)^2 / sum(n^2 / edf), the 5-sample segment has no term at m = 4 */
    double n1 = 1000 - 8 + 1, n3 = 400 - 8 + 1;
    double e3 = edf_stat(ENG_OADEV, 0, 4, 400);
    assert_close(edf_segments(ENG_OADEV, 0, 4, mixed, 3),
                 (n1 + n3) * (n1 + n3) / (n1 * n1 / e1 + n3 * n3 / e3), 0.0, 1e-14);
    /* no segment with a term */
    assert_true(isnan(edf_segments(ENG_OADEV, 0, 600, one, 1)));
    assert_true(isnan(edf_segments(ENG_OADEV, 0, 4, one, 0)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reference_vectors),
        cmocka_unit_test(quadrature_matches_direct_sum),
        cmocka_unit_test(totdev_and_special_cases),
        cmocka_unit_test(segments_pool),
    };
    return cmocka_run_group_tests_name("host_edf_" TG8A_VARIANT, tests, NULL, NULL);
}
