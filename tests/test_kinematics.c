/* kinematics: constraints, Jacobians, structured solves, IK, FK, singularities. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "robot/kinematics.h"
#include "runtime/homing_path.h"

static const rrr_model_t *M = &rrr_model_paper;

/* The workspace box the paper's scenarios use (x0, xd, and the circle inside it). */
#define WX0 0.16
#define WX1 0.48
#define WY0 0.26
#define WY1 0.54
#define WP0 -0.1
#define WP1 0.25

static void pose_q(const real_t x[3], real_t q[9])
{
    rrr_ik_t ik;
    assert_int_equal(rrr_kin_ik(M, x, NULL, NULL, &ik), RRR_OK);
    for (int i = 0; i < 3; i++) {
        q[i] = ik.theta[i];
        q[3 + i] = ik.beta[i];
        q[6 + i] = x[i];
    }
}

static void grid_point(int k, int n, real_t x[3])
{
    int i = k % n, j = (k / n) % n, l = k / (n * n);
    x[0] = rr_from_double(WX0 + (WX1 - WX0) * i / (n - 1));
    x[1] = rr_from_double(WY0 + (WY1 - WY0) * j / (n - 1));
    x[2] = rr_from_double(WP0 + (WP1 - WP0) * l / (n - 1));
}

static void test_ik_on_workspace_grid(void **st)
{
    (void)st;
    const int n = 9;
    double worst_phi = 0, worst_fk = 0, min_phiy = 1, min_ik = 1;
    for (int k = 0; k < n * n * n; k++) {
        real_t x[3], q[9], phi[6];
        grid_point(k, n, x);
        pose_q(x, q);
        rrr_kin_phi(M, q, phi);
        worst_phi = fmax(worst_phi, (double)rrr_la_norm_inf(phi, 6));
        for (int i = 0; i < 3; i++)
            assert_true(sin((double)q[3 + i]) < 0); /* assembly mode Delta_s(-1,-1,-1) */
        rrr_kin_eval_t ev;
        assert_int_equal(rrr_kin_eval(M, q, q + 3, &ev), RRR_OK);
        min_phiy = fmin(min_phiy, (double)ev.sing_phiy);
        min_ik = fmin(min_ik, (double)ev.sing_ik);
        /* FK from a perturbed guess returns the pose */
        real_t y[6];
        for (int i = 0; i < 6; i++)
            y[i] = q[3 + i] + RR(0.05) * rr_from_double((i % 2) ? 1 : -1);
        assert_int_equal(rrr_kin_fk(M, q, y, TOL(1e-14, 2e-6), 30), RRR_OK);
        for (int i = 0; i < 6; i++)
            worst_fk = fmax(worst_fk, fabs((double)(y[i] - q[3 + i])));
    }
    print_message("grid %d^3: max|phi(IK(x))| %.3g, max|FK(IK(x)) - x| %.3g, min Phi_y measure %.3f, min |sin beta| %.3f\n",
                  n, worst_phi, worst_fk, min_phiy, min_ik);
    assert_true(worst_phi < TOL(1e-12, 2e-6));
    assert_true(worst_fk < TOL(1e-10, 1e-4));
}

static void test_paper_points_inside(void **st)
{
    (void)st;
    const real_t pts[][3] = {{RR(0.36), RR(0.38), RR(0.2)}, {RR(0.45), RR(0.51), RR(0.0)}, {RR(0.40), RR(0.38), RR(0.02)}};
    for (unsigned k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        rrr_ik_t ik;
        assert_int_equal(rrr_kin_ik(M, pts[k], NULL, NULL, &ik), RRR_OK);
    }
    for (int k = 0; k < 360; k++) { /* the circle, centre (0.30, 0.40), radius 0.12, phi = 0 */
        real_t x[3] = {RR(0.30) + RR(0.12) * rr_cos(rr_from_double(k) * RR_PI / 180), RR(0.40) + RR(0.12) * rr_sin(rr_from_double(k) * RR_PI / 180), 0};
        rrr_ik_t ik;
        assert_int_equal(rrr_kin_ik(M, x, NULL, NULL, &ik), RRR_OK);
        assert_true(x[0] >= WX0 && x[0] <= WX1 && x[1] >= WY0 && x[1] <= WY1);
    }
}

/* Analytic Jacobians against central differences of phi (relative 1e-7). */
static void test_jacobians_fd(void **st)
{
    (void)st;
#ifdef RRR_REAL_FLOAT
    skip(); /* central differences need double precision */
#else
    test_rng_t r;
    test_rng_seed(&r, 3);
    for (int trial = 0; trial < 50; trial++) {
        real_t x[3] = {test_rng_uniform(&r, WX0, WX1), test_rng_uniform(&r, WY0, WY1), test_rng_uniform(&r, WP0, WP1)};
        real_t q[9];
        pose_q(x, q);
        for (int i = 0; i < 9; i++) /* off the constraint manifold too */
            q[i] += test_rng_uniform(&r, -0.1, 0.1);
        real_t Pt[18], Py[36];
        rrr_kin_jacobians(M, q, Pt, Py);
        const double h = 1e-6;
        for (int j = 0; j < 9; j++) {
            real_t qp[9], qm[9], fp[6], fm[6];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[j] += h;
            qm[j] -= h;
            rrr_kin_phi(M, qp, fp);
            rrr_kin_phi(M, qm, fm);
            for (int i = 0; i < 6; i++) {
                double fd = (fp[i] - fm[i]) / (2 * h);
                double an = j < 3 ? Pt[i * 3 + j] : Py[i * 6 + (j - 3)];
                assert_near(an, fd, 1e-7 * fmax(1.0, fabs(fd)));
            }
        }
    }
#endif
}

/* The structured solves and products agree with the dense Jacobians. */
static void test_structured_solves(void **st)
{
    (void)st;
    test_rng_t r;
    test_rng_seed(&r, 11);
    for (int trial = 0; trial < 100; trial++) {
        real_t x[3] = {rr_from_double(test_rng_uniform(&r, WX0, WX1)), rr_from_double(test_rng_uniform(&r, WY0, WY1)), rr_from_double(test_rng_uniform(&r, WP0, WP1))};
        real_t q[9];
        pose_q(x, q);
        real_t Pt[18], Py[36];
        rrr_kin_jacobians(M, q, Pt, Py);
        rrr_kin_eval_t ev;
        assert_int_equal(rrr_kin_eval(M, q, q + 3, &ev), RRR_OK);
        real_t v[3], z[6], rhs[6], out6[6], out3[3], ref6[6], ref3[3];
        for (int i = 0; i < 3; i++)
            v[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        for (int i = 0; i < 6; i++)
            rhs[i] = rr_from_double(test_rng_uniform(&r, -1, 1));
        rrr_kin_phi_theta_mul(M, &ev, v, out6);
        rrr_la_matvec(Pt, 6, 3, v, ref6);
        for (int i = 0; i < 6; i++)
            assert_near(out6[i], ref6[i], TOL(1e-14, 1e-5));
        rrr_kin_phi_theta_t_mul(M, &ev, rhs, out3);
        rrr_la_matvec_t(Pt, 6, 3, rhs, ref3);
        for (int i = 0; i < 3; i++)
            assert_near(out3[i], ref3[i], TOL(1e-14, 1e-5));
        /* Phi_y z = rhs */
        rrr_kin_solve_y(M, &ev, rhs, z);
        rrr_la_matvec(Py, 6, 6, z, out6);
        for (int i = 0; i < 6; i++)
            assert_near(out6[i], rhs[i], TOL(1e-12, 1e-4));
        /* Phi_y^T z = rhs */
        rrr_kin_solve_y_t(M, &ev, rhs, z);
        rrr_la_matvec_t(Py, 6, 6, z, out6);
        for (int i = 0; i < 6; i++)
            assert_near(out6[i], rhs[i], TOL(1e-12, 1e-4));
        /* det Phi_y vanishes with det A: |det Phi_y| = l2_1 l2_2 l2_3 |det A| */
        rrr_la_lu_t lu6;
        assert_int_equal(rrr_la_lu_factor(&lu6, Py, 6, 0), RRR_OK);
        double dA = fabs((double)ev.det);
        assert_near(fabs((double)rrr_la_lu_det(&lu6)), (double)M->l2[0] * (double)M->l2[1] * (double)M->l2[2] * dA, TOL(1e-12, 1e-5));
    }
}

/* Velocity and acceleration IK against finite differences along a path. */
static void test_ik_derivatives_fd(void **st)
{
    (void)st;
#ifdef RRR_REAL_FLOAT
    skip();
#else
    const double h = 1e-5, w = 2.0;
    double worst_v = 0, worst_a = 0;
    for (int k = 0; k < 200; k++) {
        double t = 0.05 * k;
        /* a Lissajous path through the workspace with varying orientation */
#define PATH(tt, o)                                                                                  \
    do {                                                                                            \
        (o)[0] = 0.32 + 0.12 * cos(w * (tt));                                                       \
        (o)[1] = 0.40 + 0.10 * sin(1.5 * w * (tt));                                                 \
        (o)[2] = 0.08 + 0.12 * sin(0.7 * w * (tt));                                                 \
    } while (0)
        real_t x[3], xp[3], xm[3], xd[3], xdd[3];
        PATH(t, x);
        PATH(t + h, xp);
        PATH(t - h, xm);
        for (int i = 0; i < 3; i++) {
            xd[i] = (xp[i] - xm[i]) / (2 * h);
            xdd[i] = (xp[i] - 2 * x[i] + xm[i]) / (h * h);
        }
        rrr_ik_t ik, ikp, ikm;
        assert_int_equal(rrr_kin_ik(M, x, xd, xdd, &ik), RRR_OK);
        assert_int_equal(rrr_kin_ik(M, xp, NULL, NULL, &ikp), RRR_OK);
        assert_int_equal(rrr_kin_ik(M, xm, NULL, NULL, &ikm), RRR_OK);
        for (int i = 0; i < 3; i++) {
            double td = (ikp.theta[i] - ikm.theta[i]) / (2 * h);
            double bd = (ikp.beta[i] - ikm.beta[i]) / (2 * h);
            double tdd = (ikp.theta[i] - 2 * ik.theta[i] + ikm.theta[i]) / (h * h);
            worst_v = fmax(worst_v, fmax(fabs(td - ik.thetadot[i]), fabs(bd - ik.betadot[i])));
            worst_a = fmax(worst_a, fabs(tdd - ik.thetaddot[i]) / fmax(1, fabs(tdd)));
        }
    }
    print_message("IK derivatives vs finite differences: velocity %.3g, acceleration %.3g\n", worst_v, worst_a);
    assert_true(worst_v < 1e-8);
    assert_true(worst_a < 1e-4); /* second differences at h = 1e-5 carry ~1e-6 rounding */
#endif
}

/* gamma = dPhi/dt qdot: along any motion, d/dt(Phi_q qdot) = Phi_q qddot + gamma. */
static void test_gamma_fd(void **st)
{
    (void)st;
#ifdef RRR_REAL_FLOAT
    skip();
#else
    test_rng_t r;
    test_rng_seed(&r, 5);
    for (int trial = 0; trial < 30; trial++) {
        real_t q0[9], qd[9], qdd[9];
        real_t x[3] = {test_rng_uniform(&r, WX0, WX1), test_rng_uniform(&r, WY0, WY1), 0.1};
        pose_q(x, q0);
        for (int i = 0; i < 9; i++) {
            qd[i] = test_rng_uniform(&r, -2, 2);
            qdd[i] = test_rng_uniform(&r, -2, 2);
        }
        /* phi along q(t) = q0 + qd t + qdd t^2/2: second derivative at 0 = Phi_q qdd + gamma */
        const double h = 1e-4;
        real_t qp[9], qm[9], f0[6], fp[6], fm[6];
        for (int i = 0; i < 9; i++) {
            qp[i] = q0[i] + qd[i] * h + qdd[i] * h * h / 2;
            qm[i] = q0[i] - qd[i] * h + qdd[i] * h * h / 2;
        }
        rrr_kin_phi(M, q0, f0);
        rrr_kin_phi(M, qp, fp);
        rrr_kin_phi(M, qm, fm);
        real_t Pt[18], Py[36], a1[6], a2[6], g[6];
        rrr_kin_jacobians(M, q0, Pt, Py);
        rrr_la_matvec(Pt, 6, 3, qdd, a1);
        rrr_la_matvec(Py, 6, 6, qdd + 3, a2);
        rrr_kin_eval_t ev;
        rrr_kin_eval(M, q0, q0 + 3, &ev);
        rrr_kin_gamma(M, &ev, qd, qd + 3, g);
        for (int i = 0; i < 6; i++) {
            double fdd = (fp[i] - 2 * f0[i] + fm[i]) / (h * h);
            assert_near(a1[i] + a2[i] + g[i], fdd, 1e-5 * fmax(1, fabs(fdd)));
        }
    }
#endif
}

static void test_unreachable_and_singular(void **st)
{
    (void)st;
    rrr_ik_t ik;
    const real_t far[3] = {RR(2.0), RR(2.0), RR(0.0)};
    assert_int_equal(rrr_kin_ik(M, far, NULL, NULL, &ik), RRR_E_UNREACHABLE);
    const real_t nanx[3] = {rr_from_double(NAN), RR(0.4), RR(0.0)};
    assert_int_equal(rrr_kin_ik(M, nanx, NULL, NULL, &ik), RRR_E_NONFINITE);
    /* leg 1 almost stretched: B_1 at 0.9999 (l1 + l2) from O_1, so |sin beta_1| -> 0 */
    real_t D = RR(0.9999) * (M->l1[0] + M->l2[0]), c45 = RR(0.70710678118654752);
    real_t xs[3] = {D * c45 - M->b * M->cos_alpha[0], D * c45 - M->b * M->sin_alpha[0], 0};
    assert_int_equal(rrr_kin_ik(M, xs, NULL, NULL, &ik), RRR_E_NEAR_SINGULAR);
    xs[0] += RR(0.01); /* and just beyond: unreachable */
    xs[1] += RR(0.01);
    assert_int_equal(rrr_kin_ik(M, xs, NULL, NULL, &ik), RRR_E_UNREACHABLE);
    int found_phiy = 0;
    /* rotating the platform far enough brings a Phi_y (parallel) singularity */
    for (int k = 0; k <= 400; k++) {
        real_t x[3] = {RR(0.30), RR(0.40), RR(-1.5) + RR(3.0) * rr_from_double(k) / 400};
        rrr_err_t e = rrr_kin_ik(M, x, NULL, NULL, &ik);
        if (e == RRR_E_NEAR_SINGULAR)
            found_phiy = 1;
    }
    assert_true(found_phiy);
}

static void test_fk_failures(void **st)
{
    (void)st;
    real_t y[6] = {RR(-2.0), RR(-1.7), RR(-2.1), RR(0.36), RR(0.38), RR(0.2)};
    const real_t bad_theta[3] = {RR(0.0), rr_from_double(NAN), RR(0.0)};
    assert_int_equal(rrr_kin_fk(M, bad_theta, y, RR(1e-6), 30), RRR_E_NONFINITE);
    /* joint angles no pose satisfies: Newton cannot converge */
    const real_t wild[3] = {RR(-1.5), RR(0.5), RR(2.5)};
    rrr_err_t e = rrr_kin_fk(M, wild, y, TOL(1e-12, 1e-5), 30);
    assert_true(e == RRR_E_NO_CONVERGENCE || e == RRR_E_SINGULAR || e == RRR_E_NONFINITE);
    const real_t th[3] = {RR(2.15), RR(3.57), RR(-0.92)};
    assert_int_equal(rrr_kin_fk(M, th, y, RR(0.0), 30), RRR_E_ARG);
}

/* rrr_kin_follow refuses a joint angle it cannot follow, in any joint and at either end, before it
 * forms a step count or moves y: NaN and the infinities (RRR_E_NONFINITE; the float build
 * converted the count of such a path to an integer, which C leaves undefined). A finite angle
 * however large is an angle: followed or refused, never a crash (make test-san). */
static void test_follow_bad_angles(void **st)
{
    (void)st;
    const real_t x[3] = {RR(0.3), RR(0.4), RR(0.1)};
    real_t q[9];
    pose_q(x, q);
    const double bad[] = {NAN, INFINITY, -INFINITY, 1e30, -1e30, 3e9};
    for (int end = 0; end < 2; end++)
        for (int i = 0; i < 3; i++)
            for (unsigned b = 0; b < sizeof bad / sizeof bad[0]; b++) {
                real_t th0[3] = {q[0], q[1], q[2]}, th1[3] = {q[0], q[1], q[2]};
                (end ? th1 : th0)[i] = rr_from_double(bad[b]);
                real_t y[6], y0[6];
                for (int k = 0; k < 6; k++)
                    y[k] = y0[k] = q[3 + k];
                const rrr_err_t e = rrr_kin_follow(M, th0, th1, y, 64);
                if (!rr_isfinite(rr_from_double(bad[b]))) {
                    assert_int_equal(e, RRR_E_NONFINITE);
                    assert_memory_equal(y, y0, sizeof y);
                } else if (e == RRR_OK) {
                    for (int k = 0; k < 6; k++)
                        assert_true(rr_isfinite(y[k]));
                }
            }
    /* and the path it follows: to the same joints is no motion */
    real_t y[6];
    for (int k = 0; k < 6; k++)
        y[k] = q[3 + k];
    assert_int_equal(rrr_kin_follow(M, q, q, y, 64), RRR_OK);
    assert_true(fabs(rr_to_double(y[3]) - 0.3) < TOL(1e-9, 1e-4));
}

/* Every solution of the forward kinematics, as homing's path check finds them (homing_path.h: the
 * sweep of leg 3's residual over phi, both branches and where they join), at a path of one point:
 * at the paper robot's home corner (1.5, -3.15, 0) the one in the robot's assembly and working
 * mode is (0.718, 0.592, 0.474) (the other solution, at phi -2.087, lies across a type-II
 * singularity); at a start an outside test homed from, (1.5, -2.59, -1.35), the one is at phi
 * 1.309, where the two branches of legs 1's and 2's circles join (a zero the branches' own signs
 * do not show). The check ends at the pose given, and refuses another. */
static rrr_err_t check_at(const real_t th[3], const real_t x_end[3], int *nstart)
{
    rrr_ik_t ik;
    assert_int_equal(rrr_kin_ik(M, x_end, NULL, NULL, &ik), RRR_OK);
    const real_t y_end[RRR_NY] = {ik.beta[0], ik.beta[1], ik.beta[2], x_end[0], x_end[1], x_end[2]};
    static rrr_homing_trace_t tr;
    static rrr_homing_path_t pc;
    const real_t offset[3] = {RR(0.0), RR(0.0), RR(0.0)};
    rrr_homing_trace_start(&tr, th);
    rrr_homing_path_start(&pc);
    rrr_err_t e = RRR_E__COUNT;
    for (int tick = 0; tick < 1000 && e == RRR_E__COUNT; tick++)
        e = rrr_homing_path_update(&pc, &tr, M, offset, y_end);
    *nstart = pc.nstart;
    return e;
}

static void test_fk_every_solution(void **st)
{
    (void)st;
    int n;
    const real_t corner[3] = {RR(1.5), RR(-3.15), RR(0.0)}, e[3] = {RR(0.71797), RR(0.59239), RR(0.47409)};
    assert_int_equal(check_at(corner, e, &n), RRR_OK);
    assert_int_equal(n, 1);
    const real_t start[3] = {RR(1.5), RR(-2.59), RR(-1.35)}, s0[3] = {RR(0.29708), RR(0.14093), RR(1.30942)};
    assert_int_equal(check_at(start, s0, &n), RRR_OK);
    assert_int_equal(n, 1);
    const real_t other[3] = {RR(0.30), RR(0.16), RR(1.2)}; /* a pose of other joints: not the start's */
    assert_int_equal(check_at(start, other, &n), RRR_E_HOME_PATH);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ik_on_workspace_grid),
        cmocka_unit_test(test_paper_points_inside),
        cmocka_unit_test(test_jacobians_fd),
        cmocka_unit_test(test_structured_solves),
        cmocka_unit_test(test_ik_derivatives_fd),
        cmocka_unit_test(test_gamma_fd),
        cmocka_unit_test(test_unreachable_and_singular),
        cmocka_unit_test(test_fk_failures),
        cmocka_unit_test(test_follow_bad_angles),
        cmocka_unit_test(test_fk_every_solution),
    };
    return cmocka_run_group_tests_name("kinematics", tests, NULL, NULL);
}
