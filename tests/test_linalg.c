/* linalg: LU with partial pivoting, solves, determinant, conditioning. */
#include <math.h>
#include "support.h"
#include "num/linalg.h"

static void test_known_system(void **st)
{
    (void)st;
    /* needs a row swap at the first step */
    const real_t A[9] = {RR(0.0), RR(2.0), RR(1.0), RR(1.0), RR(1.0), RR(1.0), RR(2.0), RR(1.0), RR(3.0)};
    real_t b[3];
    b[0] = RR(0.0) * 1 + RR(2.0) * 2 + RR(1.0) * 3;
    b[1] = RR(1.0) * 1 + RR(1.0) * 2 + RR(1.0) * 3;
    b[2] = RR(2.0) * 1 + RR(1.0) * 2 + RR(3.0) * 3;
    rrr_la_lu_t lu;
    assert_int_equal(rrr_la_lu_factor(&lu, A, 3, RR(0.0)), RRR_OK);
    rrr_la_lu_solve(&lu, b, 1);
    assert_near(b[0], 1.0, TOL(1e-14, 1e-5));
    assert_near(b[1], 2.0, TOL(1e-14, 1e-5));
    assert_near(b[2], 3.0, TOL(1e-14, 1e-5));
    /* det = 0*(3-1) - 2*(3-2) + 1*(1-2) = -3 */
    assert_near(rrr_la_lu_det(&lu), -3.0, TOL(1e-14, 1e-5));
}

static void test_transpose_and_multi_rhs(void **st)
{
    (void)st;
    test_rng_t r;
    test_rng_seed(&r, 7);
    for (int n = 1; n <= LA_MAX; n++) {
        real_t A[LA_MAX * LA_MAX], X[LA_MAX * 3], B[LA_MAX * 3], BT[LA_MAX * 3];
        for (int i = 0; i < n * n; i++)
            A[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        for (int i = 0; i < n; i++)
            A[i * n + i] += rr_from_double(n); /* diagonally dominant: well conditioned */
        for (int i = 0; i < n * 3; i++)
            X[i] = rr_from_double(test_rng_uniform(&r, -2, 2));
        for (int i = 0; i < n; i++)
            for (int c = 0; c < 3; c++) {
                real_t s = 0, sT = 0;
                for (int j = 0; j < n; j++) {
                    s += A[i * n + j] * X[j * 3 + c];
                    sT += A[j * n + i] * X[j * 3 + c];
                }
                B[i * 3 + c] = s;
                BT[i * 3 + c] = sT;
            }
        rrr_la_lu_t lu;
        assert_int_equal(rrr_la_lu_factor(&lu, A, n, RR(1e-6)), RRR_OK);
        rrr_la_lu_solve(&lu, B, 3);
        rrr_la_lu_solve_t(&lu, BT, 3);
        for (int i = 0; i < n * 3; i++) {
            assert_near(B[i], X[i], TOL(1e-12, 1e-4));
            assert_near(BT[i], X[i], TOL(1e-12, 1e-4));
        }
    }
}

/* Random well-conditioned systems: residual |Ax - b|_inf below 1e-12 (double), 1e-4 (float). */
static void test_random_residual(void **st)
{
    (void)st;
    test_rng_t r;
    test_rng_seed(&r, 42);
    double worst = 0;
    for (int trial = 0; trial < 2000; trial++) {
        int n = 1 + trial % LA_MAX;
        real_t A[LA_MAX * LA_MAX], b[LA_MAX], x[LA_MAX];
        /* random orthogonal-ish rows: random entries, then accept only a moderate pivot ratio */
        for (int i = 0; i < n * n; i++)
            A[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        for (int i = 0; i < n; i++)
            b[i] = x[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        rrr_la_lu_t lu;
        if (rrr_la_lu_factor(&lu, A, n, RR(1e-3)) != RRR_OK)
            continue; /* a badly conditioned draw: not part of this test */
        rrr_la_lu_solve(&lu, x, 1);
        real_t Ax[LA_MAX];
        rrr_la_matvec(A, n, n, x, Ax);
        for (int i = 0; i < n; i++) {
            double res = fabs((double)Ax[i] - (double)b[i]);
            if (res > worst)
                worst = res;
        }
    }
    print_message("worst residual over random systems: %.3g\n", worst);
    assert_true(worst < TOL(1e-12, 1e-4));
}

static void test_singular(void **st)
{
    (void)st;
    rrr_la_lu_t lu;
    const real_t Z[4] = {0, 0, 0, 0};
    assert_int_equal(rrr_la_lu_factor(&lu, Z, 2, 0), RRR_E_SINGULAR);
    /* rank 2 in 3x3: row 3 = row 1 + row 2 */
    const real_t S[9] = {1, 2, 3, 4, 5, 6, 5, 7, 9};
    assert_int_equal(rrr_la_lu_factor(&lu, S, 3, 0), RRR_E_SINGULAR);
    /* near-singular: a perturbation of 1e-9 relative; fine at threshold 0, refused at 1e-6 */
    real_t N[9] = {1, 2, 3, 4, 5, 6, 5, 7, RR(9.0) + RR(1e-9) * 9};
#ifndef RRR_REAL_FLOAT
    assert_int_equal(rrr_la_lu_factor(&lu, N, 3, 0), RRR_OK);
    assert_true(lu.rcond < 1e-8);
#endif
    assert_int_not_equal(rrr_la_lu_factor(&lu, N, 3, RR(1e-6)), RRR_OK);
    N[8] = RR(9.0) + RR(1e-3);
    assert_int_equal(rrr_la_lu_factor(&lu, N, 3, RR(1e-6)), RRR_OK);
    assert_int_equal(rrr_la_lu_factor(&lu, N, 3, RR(1e-2)), RRR_E_ILL_COND);
}

/* rrr_la_inv3: A Ainv = I on random matrices, det as the LU's; singular and NaN refused. */
static void test_inv3(void **st)
{
    (void)st;
    test_rng_t r;
    test_rng_seed(&r, 11);
    for (int t = 0; t < 200; t++) {
        real_t A[9], Ai[9], det;
        for (int i = 0; i < 9; i++)
            A[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        rrr_la_lu_t lu;
        if (rrr_la_lu_factor(&lu, A, 3, RR(1e-3)) != RRR_OK)
            continue; /* badly conditioned draws say nothing about the inverse */
        assert_int_equal(rrr_la_inv3(A, Ai, &det), RRR_OK);
        assert_near(det, rrr_la_lu_det(&lu), TOL(1e-14, 1e-5));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                real_t s = 0;
                for (int k = 0; k < 3; k++)
                    s += A[3 * i + k] * Ai[3 * k + j];
                assert_near(s, i == j ? 1.0 : 0.0, TOL(1e-10, 1e-3));
            }
    }
    real_t S[9] = {1, 2, 3, 2, 4, 6, 0, 1, 1}, Si[9], det;
    assert_int_equal(rrr_la_inv3(S, Si, &det), RRR_E_SINGULAR);
    assert_true(det == RR(0.0));
    S[1] = rr_from_double(NAN);
    assert_int_equal(rrr_la_inv3(S, Si, &det), RRR_E_SINGULAR);
}

static void test_bad_input(void **st)
{
    (void)st;
    rrr_la_lu_t lu;
    real_t A[4] = {1, 0, 0, 1};
    assert_int_equal(rrr_la_lu_factor(&lu, A, 0, 0), RRR_E_ARG);
    assert_int_equal(rrr_la_lu_factor(&lu, A, LA_MAX + 1, 0), RRR_E_ARG);
    A[3] = rr_from_double(NAN);
    assert_int_equal(rrr_la_lu_factor(&lu, A, 2, 0), RRR_E_NONFINITE);
    A[3] = rr_from_double(INFINITY);
    assert_int_equal(rrr_la_lu_factor(&lu, A, 2, 0), RRR_E_NONFINITE);
    real_t v[3] = {1, rr_from_double(NAN), 2};
    assert_false(rrr_la_norm_inf(v, 3) <= 2); /* NaN is not hidden by the norm */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_system),
        cmocka_unit_test(test_transpose_and_multi_rhs),
        cmocka_unit_test(test_random_residual),
        cmocka_unit_test(test_singular),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_inv3),
    };
    return cmocka_run_group_tests_name("linalg", tests, NULL, NULL);
}
