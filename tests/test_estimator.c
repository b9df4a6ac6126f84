/* test_estimator.c - the kinematic estimator (firmware/estimation/estimator.c) on a scripted
 * motion of the true robot along a circle (ideal theta, thetadot): its discretisations' rates,
 * and a non-finite start refused. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "control/trajectory.h"
#include "estimation/estimator.h"
#include "robot/kinematics.h"

static const rrr_model_t *M = &rrr_model_paper;

/* Estimator on a scripted motion of the true robot along a circle (ideal theta, thetadot). */
static double est_run(rrr_est_method_t method, real_t K, double *resid_final, int *ticks_to_1e4)
{
    rrr_est_config_t c;
    for (int k = 0; k < 6; k++)
        c.K[k] = K;
    c.method = method;
    const real_t h = RR(1e-3);
    rrr_traj_spec_t s;
    memset(&s, 0, sizeof s);
    s.kind = RRR_TRAJ_CIRCLE;
    s.centre[0] = RR(0.3);
    s.centre[1] = RR(0.4);
    s.radius = RR(0.12);
    s.omega = RR(1.5707963);
    rrr_ik_t ik;
    real_t x[3], xd[3], xdd[3];
    rrr_traj_pose(&s, 0, x, xd, xdd);
    assert_int_equal(rrr_kin_ik(M, x, xd, xdd, &ik), RRR_OK);
    real_t y0[6] = {ik.beta[0] + RR(0.02), ik.beta[1] - RR(0.02), ik.beta[2] + RR(0.02), x[0] + RR(0.005), x[1] - RR(0.005), x[2] + RR(0.02)};
    rrr_est_t est;
    assert_int_equal(rrr_est_init(&est, &c, y0), RRR_OK);
    double err = 0;
    *ticks_to_1e4 = -1;
    for (int k = 0; k <= 2000; k++) {
        rrr_traj_pose(&s, rr_mul(rr_from_int(k), h), x, xd, xdd);
        assert_int_equal(rrr_kin_ik(M, x, xd, xdd, &ik), RRR_OK);
        assert_int_equal(rrr_est_update(&est, M, ik.theta, ik.thetadot, h), RRR_OK);
        err = 0;
        for (int i = 0; i < 3; i++) {
            err = fmax(err, fabs(rr_to_double(est.yhat[i] - ik.beta[i])));
            err = fmax(err, fabs(rr_to_double(est.yhat[3 + i] - x[i])));
        }
        if (err > 1e-4)
            *ticks_to_1e4 = -1;
        else if (*ticks_to_1e4 < 0)
            *ticks_to_1e4 = k;
        rrr_est_advance(&est, h);
    }
    *resid_final = rr_to_double(est.residual);
    return err;
}

static void test_estimator_discretisations(void **st)
{
    (void)st;
    double re, rn, rf;
    int te, tn, tf;
    double ee = est_run(RRR_EST_EULER, RR(100.0), &re, &te);
    double en = est_run(RRR_EST_NEWTON, RR(100.0), &rn, &tn);
    double en1 = est_run(RRR_EST_NEWTON, RR(1000.0), &rf, &tf); /* K h = 1: a projection */
    print_message("euler K=100: err %.3g, residual %.3g, %d ticks to 1e-4\n", ee, re, te);
    print_message("newton K=100: err %.3g, residual %.3g, %d ticks to 1e-4\n", en, rn, tn);
    print_message("newton K h=1: err %.3g, residual %.3g, %d ticks to 1e-4\n", en1, rf, tf);
    /* Euler: the constraint error decays like (1 - K h)^k: 0.02 -> 1e-4 in about ln(200)/(K h) ticks */
    assert_true(te > 40 && te < 80);
    assert_true(tn > 0 && tn <= te);
    assert_true(tf >= 0 && tf <= 3);
    assert_true(ee < TOL3(1e-5, 2e-4, 1e-4)); /* fixed: the residual's floor (8 steps) through Phi_y^-1 */
    assert_true(en1 < TOL3(1e-6, 2e-4, 1e-4));
    rrr_est_config_t c;
    for (int k = 0; k < 6; k++)
        c.K[k] = RR(100.0);
    c.method = RRR_EST_EULER;
    real_t ynan[6] = {0, 0, 0, 0, rr_from_double(NAN), 0};
    rrr_est_t est;
    assert_int_equal(rrr_est_init(&est, &c, ynan), RRR_E_NONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_estimator_discretisations),
    };
    return cmocka_run_group_tests_name("estimator", tests, NULL, NULL);
}
