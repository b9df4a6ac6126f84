/* plant: mass matrix from the bodies' kinetic energy, energy balance, constraint
 * drift, integration order. The plant is always double precision. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "plant.h"

static void start(plant_t *pl, const plant_params_t *p, const double x0[3], const double thd[3])
{
    double q[PLANT_NQ], qd[PLANT_NQ];
    assert_int_equal(plant_ik(p, x0, q), 0);
    assert_int_equal(plant_consistent_velocity(p, q, thd, qd), 0);
    assert_int_equal(plant_init(pl, p, q, qd), 0);
}

static double det_phiy_sign(const plant_params_t *p, const double q[PLANT_NQ])
{
    /* sign of the reduced platform determinant (see firmware/robot/kinematics.h) computed here
     * from first principles: rows n_i^T P_i */
    double A[9];
    for (int i = 0; i < 3; i++) {
        double ps = q[i] + q[3 + i], pa = q[8] + p->alpha[i];
        A[3 * i] = -cos(ps);
        A[3 * i + 1] = -sin(ps);
        A[3 * i + 2] = p->b * sin(pa - ps);
    }
    double d =
        A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    return d > 0 ? 1 : -1;
}

static void test_mass_matrix_is_kinetic_energy(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    test_rng_t r;
    test_rng_seed(&r, 1);
    for (int k = 0; k < 200; k++) {
        double q[PLANT_NQ], qd[PLANT_NQ];
        for (int i = 0; i < PLANT_NQ; i++) {
            q[i] = test_rng_uniform(&r, -3, 3);
            qd[i] = test_rng_uniform(&r, -2, 2);
        }
        double a = plant_energy(&p, q, qd), b = plant_energy_bodies(&p, q, qd);
        assert_near(a, b, 1e-13 * fmax(1, fabs(b)));
        p.backlash[k % 3] = k % 2 ? 2e-3 : 0; /* a rotor apart: in neither */
    }
}

/* No damping, no input: total energy constant to 1e-8 relative over 5 s. */
static void test_energy_conserved(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    p.motor_damping = 0;
    plant_t pl;
    const double x0[3] = {0.30, 0.40, 0.05}, thd[3] = {0.02, -0.015, 0.015};
    start(&pl, &p, x0, thd);
    double E0 = plant_energy(&p, plant_q(&pl), plant_qdot(&pl)), worst = 0;
    double s0 = det_phiy_sign(&p, plant_q(&pl));
    for (int k = 0; k < 50000; k++) {
        assert_int_equal(plant_step(&pl, 1e-4), 0);
        assert_true(det_phiy_sign(&p, plant_q(&pl)) == s0); /* clear of singularities */
        if (k % 100 == 0)
            worst = fmax(worst, fabs(plant_energy(&p, plant_q(&pl), plant_qdot(&pl)) - E0) / E0);
    }
    print_message("energy E0 = %.6g J, relative drift over 5 s: %.3g\n", E0, worst);
    assert_true(worst < 1e-8);
}

/* Damping and input: E(t) - E(0) = W_in - W_diss to 1e-6 relative. Friction, Coulomb friction,
 * backlash and inductance on as well, so every power path is checked. */
static void check_balance(plant_params_t *p, const char *what)
{
    plant_t pl;
    const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0, 0, 0};
    start(&pl, p, x0, thd);
    double E0 = plant_energy_total(&pl), worst = 0, scale = 0;
    for (int k = 0; k < 20000; k++) {
        double t = pl.t;
        pl.u[0] = 3.0 * sin(2 * t);
        pl.u[1] = -2.0 * sin(3 * t + 0.5);
        pl.u[2] = 2.5 * cos(2.5 * t);
        assert_int_equal(plant_step(&pl, 1e-4), 0);
        double E = plant_energy_total(&pl);
        double bal = (E - E0) - (plant_work_in(&pl) - plant_work_diss(&pl));
        scale = fmax(scale, fmax(fabs(plant_work_in(&pl)), fabs(plant_work_diss(&pl))));
        worst = fmax(worst, fabs(bal));
    }
    print_message("%s: |balance| %.3g J over work %.3g J (relative %.3g)\n", what, worst, scale, worst / scale);
    assert_true(scale > 0.1);
    assert_true(worst / scale < 1e-6);
}

static void test_energy_balance(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    check_balance(&p, "motors");
    p.friction = 0.05;
    p.La = 2e-3;
    check_balance(&p, "motors + inductance + friction");
    const double coulomb[3] = {0.5, 0.3, 0.8}, backlash[3] = {2e-3, 1e-3, 5e-3};
    memcpy(p.coulomb, coulomb, sizeof p.coulomb);
    check_balance(&p, "motors + inductance + friction + Coulomb friction");
    memcpy(p.backlash, backlash, sizeof p.backlash);
    check_balance(&p, "motors + inductance + friction + Coulomb friction + backlash");
}

/* Backlash: driven back and forth, each rotor crosses its play both ways and presses past it no
 * further than the drive's torque over the gear's stiffness (three times: the chain passes the
 * other legs' torques too) and its speed over the contact's frequency allow; the energy balance
 * holds with the rotors and the gears' springs, at 0.1 ms and at the default 1 ms. */
static void test_backlash_play(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    const double backlash[3] = {2e-3, 1e-3, 5e-3};
    memcpy(p.backlash, backlash, sizeof p.backlash);
    for (int pass = 0; pass < 2; pass++) {
        const double h = pass ? 1e-3 : 1e-4;
        plant_t pl;
        const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0, 0, 0};
        start(&pl, &p, x0, thd);
        double E0 = plant_energy_total(&pl), worst = 0, scale = 0, dmin[3] = {0, 0, 0}, dmax[3] = {0, 0, 0}, past = 0,
               vrel = 0;
        const int n = (int)(4.0 / h);
        for (int k = 0; k < n; k++) {
            const double t = pl.t;
            pl.u[0] = 3.0 * sin(2 * M_PI * 0.5 * t);
            pl.u[1] = -2.0 * sin(2 * M_PI * 0.7 * t);
            pl.u[2] = 2.5 * cos(2 * M_PI * 0.6 * t);
            assert_int_equal(plant_step(&pl, h), 0);
            worst = fmax(worst, fabs((plant_energy_total(&pl) - E0) - (plant_work_in(&pl) - plant_work_diss(&pl))));
            scale = fmax(scale, fmax(fabs(plant_work_in(&pl)), fabs(plant_work_diss(&pl))));
            for (int i = 0; i < 3; i++) {
                const double d = plant_motor_angle(&pl, i) - plant_q(&pl)[i];
                dmin[i] = fmin(dmin[i], d), dmax[i] = fmax(dmax[i], d);
                past = fmax(past, fabs(d) - p.backlash[i] / 2);
                vrel = fmax(vrel, fabs(plant_motor_rate(&pl, i) - plant_qdot(&pl)[i]));
            }
        }
        double k, c, stall = 0;
        plant_gear_gains(&p, 0, &k, &c);
        for (int i = 0; i < 3; i++)
            stall = fmax(stall, p.r[i] * p.Km[i] / p.Ra[i] * 3.0);
        const double bound = vrel / PLANT_STOP_W + 3 * stall / k;
        print_message("backlash at h = %g s: d from %.3g to %.3g mrad on joint 1 (play %.3g), pressed %.3g mrad past "
                      "(bound %.3g), |balance| %.3g J of %.3g J\n",
                      h, dmin[0] * 1e3, dmax[0] * 1e3, p.backlash[0] * 1e3, past * 1e3, bound * 1e3, worst, scale);
        for (int i = 0; i < 3; i++) /* across the play both ways */
            assert_true(dmin[i] < -p.backlash[i] / 2 && dmax[i] > p.backlash[i] / 2);
        assert_true(past < bound);
        assert_true(worst / scale < (pass ? 1e-2 : 1e-4));
    }
}

/* Coulomb friction: a drive's torque well below it moves a joint no faster than the smoothing's
 * width (it sticks, creeping at v_s atanh(tau / F_c)); above it the joints move. At the default
 * step of 1 ms, with a friction 20 times the drive: no chatter. */
static void test_coulomb_sticks(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    for (int i = 0; i < 3; i++)
        p.coulomb[i] = 20.0;
    for (int pass = 0; pass < 2; pass++) {
        plant_t pl;
        const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0, 0, 0};
        start(&pl, &p, x0, thd);
        const double u = pass ? 4.0 : 0.1; /* 40 N m, 1 N m at each joint */
        double vmax = 0;
        for (int k = 0; k < 2000; k++) {
            pl.u[0] = u, pl.u[1] = -u, pl.u[2] = u;
            assert_int_equal(plant_step(&pl, 1e-3), 0);
            for (int i = 0; i < 3; i++)
                vmax = fmax(vmax, fabs(plant_qdot(&pl)[i]));
        }
        const double vs = plant_coulomb_width(&p, 0);
        print_message("Coulomb friction 20 N m, drive %g N m: the joints' speed at most %.3g rad/s (v_s %.3g)\n",
                      10 * u, vmax, vs);
        assert_true(pass ? vmax > 10 * vs : vmax < vs);
    }
}

/* |phi| < 1e-9 and |Phi_q qdot| < 1e-7 over a 10 s driven run. */
static void test_constraint_drift(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    plant_t pl;
    const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0, 0, 0};
    start(&pl, &p, x0, thd);
    double wp = 0, wv = 0;
    for (int k = 0; k < 100000; k++) {
        double t = pl.t;
        pl.u[0] = 4.0 * sin(1.3 * t);
        pl.u[1] = -4.0 * sin(1.7 * t);
        pl.u[2] = 3.0 * sin(0.9 * t + 1);
        assert_int_equal(plant_step(&pl, 1e-4), 0);
        if (k % 50 == 0) {
            double phi[6], phid[6];
            plant_constraints(&p, plant_q(&pl), plant_qdot(&pl), phi, phid);
            for (int i = 0; i < 6; i++) {
                wp = fmax(wp, fabs(phi[i]));
                wv = fmax(wv, fabs(phid[i]));
            }
        }
    }
    print_message("10 s: max|phi| %.3g m, max|Phi_q qdot| %.3g m/s\n", wp, wv);
    assert_true(wp < 1e-9);
    assert_true(wv < 1e-7);
}

/* RK4: halving the step divides the error by about 16. */
static void run_to(double h, double T, double q_out[PLANT_NQ])
{
    plant_params_t p;
    plant_params_paper(&p);
    p.baumgarte_alpha = p.baumgarte_beta = 0; /* the pure ODE's order, without stabilisation */
    plant_t pl;
    const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0.5, -0.5, 0.5};
    start(&pl, &p, x0, thd);
    int n = (int)lround(T / h);
    for (int k = 0; k < n; k++) {
        pl.u[0] = 5;
        pl.u[1] = -3;
        pl.u[2] = 2;
        assert_int_equal(plant_step(&pl, h), 0);
    }
    memcpy(q_out, plant_q(&pl), sizeof(double) * PLANT_NQ);
}

static void test_convergence_order(void **st)
{
    (void)st;
    double qa[PLANT_NQ], qb[PLANT_NQ], qc[PLANT_NQ], ref[PLANT_NQ];
    run_to(4e-3, 0.4, qa);
    run_to(2e-3, 0.4, qb);
    run_to(1e-3, 0.4, qc);
    run_to(1.25e-4, 0.4, ref);
    double ea = 0, eb = 0, ec = 0;
    for (int i = 0; i < PLANT_NQ; i++) {
        ea = fmax(ea, fabs(qa[i] - ref[i]));
        eb = fmax(eb, fabs(qb[i] - ref[i]));
        ec = fmax(ec, fabs(qc[i] - ref[i]));
    }
    print_message("errors at h = 4, 2, 1 ms: %.3g %.3g %.3g; ratios %.2f %.2f\n", ea, eb, ec, ea / eb, eb / ec);
    assert_true(ea / eb > 12 && ea / eb < 20);
    assert_true(eb / ec > 12 && eb / ec < 20);
}

/* Vertical mounting: with gravity and no damping, kinetic plus potential energy is constant. */
static void test_energy_conserved_gravity(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    p.motor_damping = 0;
    p.g = 9.81;
    plant_t pl;
    const double x0[3] = {0.30, 0.40, 0.05}, thd[3] = {0, 0, 0};
    start(&pl, &p, x0, thd);
    double E0 = plant_energy(&p, plant_q(&pl), plant_qdot(&pl)), worst = 0;
    for (int k = 0; k < 3000; k++) {
        assert_int_equal(plant_step(&pl, 1e-4), 0);
        worst = fmax(worst, fabs(plant_energy(&p, plant_q(&pl), plant_qdot(&pl)) - E0));
    }
    double T = plant_energy_bodies(&p, plant_q(&pl), plant_qdot(&pl));
    print_message("gravity: kinetic energy gained %.3g J, |E - E0| %.3g J\n", T, worst);
    assert_true(T > 1e-3);         /* it did fall */
    assert_true(worst < 1e-8 * T); /* and the energy stayed */
}

/* End stops 0.04 rad either side of the start: driven into them again and again, the energy
 * balance holds with the contacts' springs and damping, and no joint goes further past a stop
 * than its impact speed over the contact's frequency and the stall torque over the stiffness
 * allow (three times the leg's own: the chain passes the other legs' torques too). */
static void test_stops_energy_and_depth(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    double q[PLANT_NQ];
    const double x0[3] = {0.36, 0.38, 0.2};
    assert_int_equal(plant_ik(&p, x0, q), 0);
    p.stops = 1;
    for (int i = 0; i < 3; i++)
        p.stop[i][0] = q[i] - 0.04, p.stop[i][1] = q[i] + 0.04;
    for (int pass = 0; pass < 2; pass++) { /* 0.1 ms, then the plant's default 1 ms */
        const double h = pass ? 1e-3 : 1e-4;
        plant_t pl;
        const double thd[3] = {0, 0, 0};
        start(&pl, &p, x0, thd);
        double E0 = plant_energy(&p, plant_q(&pl), plant_qdot(&pl)), worst = 0, scale = 0, depth = 0, vmax = 0;
        int touches = 0, was[3] = {0, 0, 0};
        const int n = (int)(4.0 / h);
        for (int k = 0; k < n; k++) {
            const double t = pl.t;
            pl.u[0] = 12.0 * sin(2 * t);
            pl.u[1] = -10.0 * sin(3 * t + 0.5);
            pl.u[2] = 11.0 * cos(2.5 * t);
            assert_int_equal(plant_step(&pl, h), 0);
            const double E = plant_energy(&p, plant_q(&pl), plant_qdot(&pl));
            worst = fmax(worst, fabs((E - E0) - (plant_work_in(&pl) - plant_work_diss(&pl))));
            scale = fmax(scale, fmax(fabs(plant_work_in(&pl)), fabs(plant_work_diss(&pl))));
            for (int i = 0; i < 3; i++) {
                const double th = plant_q(&pl)[i];
                vmax = fmax(vmax, fabs(plant_qdot(&pl)[i]));
                const double past = fmax(th - p.stop[i][1], p.stop[i][0] - th);
                depth = fmax(depth, past);
                touches += past > 0 && !was[i];
                was[i] = past > 0;
            }
        }
        double k, c, stall = 0;
        plant_stop_gains(&p, 0, &k, &c);
        for (int i = 0; i < 3; i++)
            stall = fmax(stall, p.r[i] * p.Km[i] / p.Ra[i] * 12.0);
        const double bound = vmax / PLANT_STOP_W + 3 * stall / k;
        print_message("stops at h = %g s: %d contacts, deepest %.3g mrad (bound %.3g: %.3g rad/s over w, stall / k "
                      "%.3g), |balance| %.3g J of %.3g J\n",
                      h, touches, depth * 1e3, bound * 1e3, vmax, stall / k * 1e3, worst, scale);
        assert_true(touches >= 6);
        assert_true(depth < bound);
        /* at 1 ms a contact lasts about eight steps (pi / w = 7.9 ms): RK4 loses about 0.15 % of each
         * impact's energy to the touch's kink, against 1e-5 at 0.1 ms */
        assert_true(worst / scale < (pass ? 1e-2 : 1e-4));
    }
}

/* A joint pressed into its stop by a steady voltage comes to rest there, pressed by about its
 * torque over the stiffness, and stays: no chatter, no creep. */
static void test_stop_holds(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    double q[PLANT_NQ];
    const double x0[3] = {0.36, 0.38, 0.2};
    assert_int_equal(plant_ik(&p, x0, q), 0);
    p.stops = 1;
    for (int i = 0; i < 3; i++)
        p.stop[i][0] = q[i] - 0.5, p.stop[i][1] = q[i] + 0.5;
    p.stop[0][1] = q[0] + 0.02; /* joint 1 meets its max stop soon */
    plant_t pl;
    const double thd[3] = {0, 0, 0};
    start(&pl, &p, x0, thd);
    pl.u[0] = 4.0; /* 40 N m at the joint */
    double th_1s = 0;
    for (int k = 0; k < 2000; k++) {
        assert_int_equal(plant_step(&pl, 1e-3), 0);
        if (k == 999)
            th_1s = plant_q(&pl)[0];
    }
    const double past = plant_q(&pl)[0] - p.stop[0][1];
    double kk, c;
    plant_stop_gains(&p, 0, &kk, &c);
    print_message("held: %.3g mrad past the stop (40 N m / k = %.3g), moved %.3g urad in the second second, "
                  "speed %.3g rad/s\n",
                  past * 1e3, 40.0 / kk * 1e3, fabs(plant_q(&pl)[0] - th_1s) * 1e6, plant_qdot(&pl)[0]);
    assert_true(past > 0 && past < 2 * 40.0 / kk);
    assert_true(fabs(plant_qdot(&pl)[0]) < 1e-4);
}

static void test_bad_parameters(void **st)
{
    (void)st;
    plant_params_t p;
    plant_params_paper(&p);
    double q[PLANT_NQ] = {0}, qd[PLANT_NQ] = {0};
    const double far[3] = {2, 2, 0};
    assert_int_equal(plant_ik(&p, far, q), -1);
    plant_t pl;
    p.Ra[1] = 0; /* one leg's */
    assert_int_equal(plant_init(&pl, &p, q, qd), -1);
    plant_params_paper(&p);
    p.coulomb[2] = -1;
    assert_int_equal(plant_init(&pl, &p, q, qd), -1);
    plant_params_paper(&p);
    p.backlash[0] = NAN;
    assert_int_equal(plant_init(&pl, &p, q, qd), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_matrix_is_kinetic_energy),
        cmocka_unit_test(test_energy_conserved),
        cmocka_unit_test(test_energy_conserved_gravity),
        cmocka_unit_test(test_energy_balance),
        cmocka_unit_test(test_constraint_drift),
        cmocka_unit_test(test_convergence_order),
        cmocka_unit_test(test_stops_energy_and_depth),
        cmocka_unit_test(test_stop_holds),
        cmocka_unit_test(test_backlash_play),
        cmocka_unit_test(test_coulomb_sticks),
        cmocka_unit_test(test_bad_parameters),
    };
    return cmocka_run_group_tests_name("plant", tests, NULL, NULL);
}
