/* dynamics: the firmware's structured inverse dynamics against the plant's
 * independent 9-coordinate model. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "robot/dynamics.h"
#include "plant.h"

static const rrr_model_t *M = &rrr_model_paper;

static void consistent_state(test_rng_t *r, const plant_params_t *p, double q[9], double qd[9])
{
    const double x[3] = {test_rng_uniform(r, 0.2, 0.44), test_rng_uniform(r, 0.3, 0.5), test_rng_uniform(r, -0.05, 0.2)};
    assert_int_equal(plant_ik(p, x, q), 0);
    const double thd[3] = {test_rng_uniform(r, -1, 1), test_rng_uniform(r, -1, 1), test_rng_uniform(r, -1, 1)};
    assert_int_equal(plant_consistent_velocity(p, q, thd, qd), 0);
}

/* The firmware's M_s equals the plant's. */
static void test_mass_matrix_matches_plant(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    test_rng_t r;
    test_rng_seed(&r, 9);
    for (int k = 0; k < 50; k++) {
        double q[9], qd[9], Mp[81];
        real_t qr[9], Mf[81];
        consistent_state(&r, &p, q, qd);
        for (int i = 0; i < 9; i++)
            qr[i] = rr_from_double(q[i]);
        plant_mass_matrix(&p, q, Mp);
        rrr_dyn_mass_matrix(M, qr, Mf);
        for (int i = 0; i < 81; i++)
            assert_near(Mf[i], Mp[i], TOL(1e-14, 1e-6));
    }
}

/* Computed torque is exact: fed the plant's true q and qdot, the plant answers
 * the law's voltages with thetaddot = v (this checks M_theta, C_theta, D_theta). */
static void check_ctc_exact(const rrr_model_t *m, const plant_params_t *p, double tol)
{
    test_rng_t r;
    test_rng_seed(&r, 21);
    double worst = 0;
    for (int k = 0; k < 200; k++) {
        double q[9], qd[9], qdd[9];
        consistent_state(&r, p, q, qd);
        real_t th[3], y[6], thd[3], yd[6], v[3], tau[3];
        for (int i = 0; i < 3; i++) {
            th[i] = rr_from_double(q[i]);
            thd[i] = rr_from_double(qd[i]);
            v[i] = rr_from_double(test_rng_uniform(&r, -20, 20));
        }
        for (int i = 0; i < 6; i++) {
            y[i] = rr_from_double(q[3 + i]);
            yd[i] = rr_from_double(qd[3 + i]);
        }
        rrr_kin_eval_t ev;
        assert_int_equal(rrr_kin_eval(m, th, y, &ev), RRR_OK);
        rrr_dyn_inverse(m, &ev, thd, yd, v, tau);
        double u[3];
        for (int i = 0; i < 3; i++)
            u[i] = (double)(tau[i] / rrr_model_bs(m, i));
        assert_int_equal(plant_accel(p, q, qd, u, NULL, NULL, qdd, NULL), 0);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(qdd[i] - (double)v[i]));
    }
    print_message("computed torque: max |thetaddot - v| = %.3g rad/s^2 (g = %g)\n", worst, (double)m->g);
    assert_true(worst < tol);
}

static void test_ctc_exact(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    check_ctc_exact(M, &p, TOL(1e-9, 2e-2));
}

static void test_ctc_exact_with_gravity(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    p.g = 9.81;
    rrr_model_t m = *M;
    m.g = RR(9.81);
    check_ctc_exact(&m, &p, TOL(1e-9, 2e-2));
}

/* M_theta = R^T M_s R from the structured paths (the torques' columns, rrr_dyn_mass_theta)
 * equals the dense product. */
static void test_mass_theta_dense_oracle(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    test_rng_t r;
    test_rng_seed(&r, 4);
    for (int k = 0; k < 50; k++) {
        double q[9], qd[9];
        consistent_state(&r, &p, q, qd);
        real_t qr[9];
        for (int i = 0; i < 9; i++)
            qr[i] = rr_from_double(q[i]);
        /* dense: R = [E; -Phi_y^-1 Phi_theta] with a 6x6 LU */
        real_t Pt[18], Py[36], R[27], Ms[81];
        rrr_kin_jacobians(M, qr, Pt, Py);
        rrr_la_lu_t lu;
        assert_int_equal(rrr_la_lu_factor(&lu, Py, 6, 0), RRR_OK);
        real_t X[18];
        memcpy(X, Pt, sizeof X);
        rrr_la_lu_solve(&lu, X, 3);
        for (int i = 0; i < 9; i++)
            for (int j = 0; j < 3; j++)
                R[i * 3 + j] = i < 3 ? rr_from_double(i == j) : -X[(i - 3) * 3 + j];
        rrr_dyn_mass_matrix(M, qr, Ms);
        real_t dense[9] = {0};
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                for (int i = 0; i < 9; i++)
                    for (int j = 0; j < 9; j++)
                        dense[a * 3 + b] += R[i * 3 + a] * Ms[i * 9 + j] * R[j * 3 + b];
        /* structured: column j of M_theta is tau(v = e_j) at rest (D thetadot = 0, g = 0) */
        rrr_kin_eval_t ev;
        assert_int_equal(rrr_kin_eval(M, qr, qr + 3, &ev), RRR_OK);
        const real_t z3[3] = {0, 0, 0}, z6[6] = {0, 0, 0, 0, 0, 0};
        for (int j = 0; j < 3; j++) {
            real_t v[3] = {0, 0, 0}, tau[3];
            v[j] = 1;
            rrr_dyn_inverse(M, &ev, z3, z6, v, tau);
            for (int a = 0; a < 3; a++)
                assert_near(tau[a], dense[a * 3 + j], TOL(1e-11, 1e-3) * fmax(1, fabs((double)dense[a * 3 + j])));
        }
        /* and rrr_dyn_mass_theta, from R's columns without the torques */
        real_t Mt[9];
        rrr_dyn_mass_theta(M, &ev, Mt);
        for (int a = 0; a < 9; a++)
            assert_near(Mt[a], dense[a], TOL(1e-11, 1e-3) * fmax(1, fabs((double)dense[a])));
        /* symmetric, positive definite */
        assert_near(dense[1], dense[3], TOL(1e-11, 1e-3));
        assert_near(dense[2], dense[6], TOL(1e-11, 1e-3));
        assert_near(dense[5], dense[7], TOL(1e-11, 1e-3));
        assert_true(dense[0] > 0 && dense[0] * dense[4] - dense[1] * dense[3] > 0);
    }
}

/* The reduced model (4), integrated on its own in theta (y by forward kinematics),
 * agrees with the 9-coordinate plant to 1e-6 rad over 1 s. */
typedef struct {
    real_t y[6];
} reduced_t;

#ifndef RRR_REAL_FLOAT
static void reduced_accel(reduced_t *rs, const double th[3], const double thd[3], const double u[3], double thdd[3])
{
    real_t t[3], td[3], yd[6], rhs[6];
    for (int i = 0; i < 3; i++) {
        t[i] = rr_from_double(th[i]);
        td[i] = rr_from_double(thd[i]);
    }
    assert_int_equal(rrr_kin_fk(M, t, rs->y, RR(1e-14), 20), RRR_OK);
    rrr_kin_eval_t ev;
    assert_int_equal(rrr_kin_eval(M, t, rs->y, &ev), RRR_OK);
    rrr_kin_phi_theta_mul(M, &ev, td, rhs);
    rrr_kin_solve_y(M, &ev, rhs, yd);
    for (int k = 0; k < 6; k++)
        yd[k] = -yd[k]; /* (20) */
    /* tau(v) = M_theta v + b is affine in v: three columns and the offset */
    real_t b[3], Mt[9], v0[3] = {0, 0, 0};
    rrr_dyn_inverse(M, &ev, td, yd, v0, b);
    for (int j = 0; j < 3; j++) {
        real_t v[3] = {0, 0, 0}, tau[3];
        v[j] = 1;
        rrr_dyn_inverse(M, &ev, td, yd, v, tau);
        for (int a = 0; a < 3; a++)
            Mt[a * 3 + j] = tau[a] - b[a];
    }
    real_t f[3];
    for (int i = 0; i < 3; i++)
        f[i] = rrr_model_bs(M, i) * rr_from_double(u[i]) - b[i]; /* (4): R^T B_s u = B_s u */
    rrr_la_lu_t lu;
    assert_int_equal(rrr_la_lu_factor(&lu, Mt, 3, 0), RRR_OK);
    rrr_la_lu_solve(&lu, f, 1);
    for (int i = 0; i < 3; i++)
        thdd[i] = (double)f[i];
}

#endif

static void test_reduced_model_matches_plant(void **st)
{
    (void)st;
#ifdef RRR_REAL_FLOAT
    skip(); /* FK to 1e-14 and a 1e-6 rad agreement need double */
#else
    plant_params_t p;
    plant_params_paper(&p);
    const double x0[3] = {0.36, 0.38, 0.2}, thd0[3] = {0.05, -0.03, 0.04};
    double q[9], qd[9];
    assert_int_equal(plant_ik(&p, x0, q), 0);
    assert_int_equal(plant_consistent_velocity(&p, q, thd0, qd), 0);
    plant_t pl;
    assert_int_equal(plant_init(&pl, &p, q, qd), 0);
    reduced_t rs;
    for (int k = 0; k < 6; k++)
        rs.y[k] = q[3 + k];
    double s[6] = {q[0], q[1], q[2], qd[0], qd[1], qd[2]};
    const double h = 1e-4;
    double worst = 0;
    for (int n = 0; n < 10000; n++) {
        const double t = n * h;
        double u[3] = {0.3 * sin(3 * t), -0.2 * cos(2 * t), 0.1 + 0.1 * sin(5 * t)};
        /* the reduced ODE with its own RK4, voltages held over the step like the plant */
        double k1[6], k2[6], k3[6], k4[6], tmp[6];
        double *ks[4] = {k1, k2, k3, k4};
        const double cs[4] = {0, 0.5, 0.5, 1};
        for (int st4 = 0; st4 < 4; st4++) {
            for (int i = 0; i < 6; i++)
                tmp[i] = s[i] + (st4 ? cs[st4] * h * ks[st4 - 1][i] : 0);
            reduced_accel(&rs, tmp, tmp + 3, u, ks[st4] + 3);
            for (int i = 0; i < 3; i++)
                ks[st4][i] = tmp[3 + i];
        }
        for (int i = 0; i < 6; i++)
            s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        memcpy(pl.u, u, sizeof u);
        assert_int_equal(plant_step(&pl, h), 0);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(s[i] - plant_q(&pl)[i]));
    }
    double moved = 0;
    for (int i = 0; i < 3; i++)
        moved = fmax(moved, fabs(plant_q(&pl)[i] - q[i]));
    print_message("reduced model (4) vs 9-coordinate plant over 1 s: max |theta diff| = %.3g rad (joints moved %.3g rad)\n",
                  worst, moved);
    assert_true(moved > 0.03);
    assert_true(worst < 1e-6);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_matrix_matches_plant),
        cmocka_unit_test(test_ctc_exact),
        cmocka_unit_test(test_ctc_exact_with_gravity),
        cmocka_unit_test(test_mass_theta_dense_oracle),
        cmocka_unit_test(test_reduced_model_matches_plant),
    };
    return cmocka_run_group_tests_name("dynamics", tests, NULL, NULL);
}
