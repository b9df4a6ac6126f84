/* test_sense.c - sensing (firmware/estimation/sense.c) on scripted readings: the configuration's
 * checks, a measured velocity used as is, the tracking loop's velocity from a quantised angle,
 * the jump and second-difference checks, a non-finite reading, a gap bridged or too long, and the
 * bound of the loop's velocity error from the readings' quantisation. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "estimation/sense.h"

#define H RR(1e-3)               /* the tick [s] */
#define RPC 6.283185307179586e-5 /* one count of a 100,000-count encoder [rad] */

static rrr_sense_config_t config(void)
{
    rrr_sense_config_t c = {RR(100.0), RR(20.0), RR(0.0)};
    return c;
}

/* A reading of angle th (rounded to the count when quantised), without a measured velocity. */
static hal_joints_t reading(double th, int quantised)
{
    hal_joints_t j;
    memset(&j, 0, sizeof j);
    const double counts = quantised ? floor(th / RPC + 0.5) : th / RPC;
    for (int i = 0; i < RRR_NLEG; i++) {
        j.theta[i] = rr_from_double(quantised ? counts * RPC : th);
        j.counts[i] = (int32_t)counts;
    }
    j.rad_per_count = quantised ? rr_from_double(RPC) : RR(0.0);
    return j;
}

static void test_sense_config_refused(void **st)
{
    (void)st;
    rrr_sense_t s;
    rrr_sense_config_t c = config();
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    c = config(), c.bandwidth = RR(0.0);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_E_CONFIG);
    c = config(), c.bandwidth = RR(600.0); /* wb h = 0.6 > 0.5 */
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_E_CONFIG);
    c = config(), c.speed_max = RR(0.0);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_E_CONFIG);
    c = config(), c.accel_max = RR(-1.0);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_E_CONFIG);
    c = config(), c.speed_max = rr_from_double(NAN);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_E_NONFINITE);
    c = config(), c.bandwidth = RR(500.0); /* wb h = 0.5, the edge */
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
}

static void test_sense_measured_velocity_as_is(void **st)
{
    (void)st;
    rrr_sense_t s;
    const rrr_sense_config_t c = config();
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    real_t theta[3], thetadot[3];
    for (int k = 0; k < 3; k++) {
        hal_joints_t j = reading(0.3 + 0.001 * k, 0);
        j.has_velocity = 1;
        for (int i = 0; i < 3; i++)
            j.thetadot[i] = rr_from_double(1.0 + 0.5 * i);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
        for (int i = 0; i < 3; i++) {
            assert_true(theta[i] == j.theta[i]);
            assert_true(thetadot[i] == j.thetadot[i]);
        }
    }
}

/* A joint turning at 2 rad/s read by a 100,000-count encoder: the loop's velocity settles in
 * a few of its time constants (2 / wb = 20 ms) to within a few counts' worth of noise. */
static void test_sense_velocity_from_angle(void **st)
{
    (void)st;
    rrr_sense_t s;
    const rrr_sense_config_t c = config();
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    real_t theta[3], thetadot[3];
    double worst = 0;
    for (int k = 0; k <= 300; k++) {
        const hal_joints_t j = reading(0.1 + 2.0 * 1e-3 * k, 1);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
        if (k >= 150)
            for (int i = 0; i < 3; i++)
                worst = fmax(worst, fabs(rr_to_double(thetadot[i]) - 2.0));
    }
    print_message("velocity from the angle at 2 rad/s: within %.3g rad/s after 0.15 s\n", worst);
    assert_true(worst < 0.05);
    assert_int_equal(s.unchanged[0], 0); /* the counter moves every tick */
}

/* A change beyond speed_max h plus two counts is a jump; so is a change of the change beyond
 * accel_max h^2 plus four counts (a slip of a few tens of counts at rest). */
static void test_sense_jump_and_slip(void **st)
{
    (void)st;
    rrr_sense_t s;
    rrr_sense_config_t c = config();
    real_t theta[3], thetadot[3];
    hal_joints_t j;
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k < 3; k++) {
        j = reading(0.2, 1);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    }
    j = reading(0.7, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_E_ENCODER);
    assert_near(s.jump, 0.5, TOL3(1e-4, 1e-4, 1e-4));
    /* the slip: 50 counts (3.1e-3 rad) passes the jump bound (0.02 rad) but not the second
     * difference's (1000 rad/s^2 h^2 + 4 counts = 1.25e-3 rad) */
    c.accel_max = RR(1000.0);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k < 3; k++) {
        j = reading(0.2, 1);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    }
    assert_int_equal(s.unchanged[1], 2); /* two ticks with the counter standing */
    j = reading(0.2 + 50 * RPC, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_E_ENCODER);
    assert_near(s.jump, 50 * RPC, TOL3(1e-9, 1e-6, STEPS(4)));
    /* without the acceleration check the same slip passes */
    c.accel_max = RR(0.0);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k < 3; k++) {
        j = reading(0.2, 1);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    }
    j = reading(0.2 + 50 * RPC, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
}

static void test_sense_nonfinite(void **st)
{
    (void)st;
    rrr_sense_t s;
    const rrr_sense_config_t c = config();
    real_t theta[3], thetadot[3];
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    hal_joints_t j = reading(0.2, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    j.theta[2] = rr_from_double(NAN);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_E_NONFINITE);
    j = reading(0.2, 1);
    j.has_velocity = 1;
    j.thetadot[0] = rr_from_double(INFINITY);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_E_NONFINITE);
}

/* A gap: the reading after four missed boundaries covers five ticks, and a joint at 15 rad/s
 * moves 0.075 rad in them, beyond one tick's bound (0.02 rad) yet no jump; a gap longer than
 * RRR_SENSE_GAP_MAX starts the loop again (the next reading is a first one, never a jump). */
static void test_sense_gap(void **st)
{
    (void)st;
    rrr_sense_t s;
    const rrr_sense_config_t c = config();
    real_t theta[3], thetadot[3];
    hal_joints_t j;
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    int k = 0;
    for (; k < 100; k++) {
        j = reading(15.0 * 1e-3 * k, 1);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    }
    k += 4;
    rrr_sense_skip(&s, 4u);
    j = reading(15.0 * 1e-3 * k, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    assert_int_equal(s.n_last, 5);
    assert_near(thetadot[0], 15.0, TOL3(0.5, 0.5, 0.5));
    k += 5; /* the same gap again, unbridged: a jump */
    j = reading(15.0 * 1e-3 * k, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_E_ENCODER);
    rrr_sense_skip(&s, RRR_SENSE_GAP_MAX + 1u); /* too long: the loop starts again */
    assert_int_equal(s.started, 0);
    j = reading(2.0, 1);
    assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    assert_true(thetadot[0] == RR(0.0));
}

/* The loop's velocity carries the readings' quantisation (sense.h's qv): 0 at its first reading,
 * then a bound of its response's L1 norm (0.77 wb at wb h = 0.2, qv 0.79 wb), and a joint at rest
 * read off by up to half a count (of 4,000 a turn), at random or in the worst order, moves w^ by
 * at most qv rpc / 2, the worst order by nearly that. */
static void test_sense_quantisation_bound(void **st)
{
    (void)st;
    const double q = 2 * M_PI / 4000, th0 = 0.3, half = 0.5 * q;
    rrr_sense_config_t c = config();
    c.bandwidth = RR(200.0);
    rrr_sense_t s;
    real_t theta[3], thetadot[3];
    /* the response to a reading off once, per radian (by 0.01 rad: fixed point's limit cycle of a
     * few steps in w^ is then a small part of it) */
    double g[200];
    const double once = 0.01;
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k <= 200; k++) {
        const hal_joints_t j = reading(th0 + (k == 1 ? once : 0.0), 0);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
        if (k == 0)
            assert_true(s.qv == RR(0.0));
        else
            g[k - 1] = rr_to_double(thetadot[0]) / once;
    }
    const double qv = rr_to_double(s.qv);
    double l1 = 0;
    for (int k = 0; k < 200; k++)
        l1 += fabs(g[k]);
    print_message("quantisation: qv %.2f (0.79 wb: %.2f), the response's L1 norm %.2f\n", qv, 0.79 * 200, l1);
    assert_true(fabs(qv - 0.79 * 200) < TOL3(0.01, 0.01, 0.05));
    /* fixed point: a limit cycle of a few steps in w^ adds to the sum */
    assert_true(l1 <= TOL3(1.0, 1.0, 1.05) * qv && l1 >= 0.95 * qv);
    /* the worst order for the velocity at tick T: each reading off by half a count with the sign
     * of the response at its lag */
    const int T = 100;
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k <= T; k++) {
        const double n = k == 0 ? 0.0 : (g[T - k] >= 0 ? half : -half);
        const hal_joints_t j = reading(th0 + n, 0);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
    }
    const double worst = fabs(rr_to_double(thetadot[0])), bound = rr_to_double(s.qv) * half;
    print_message("quantisation: the worst order moves w^ by %.4f rad/s, the bound %.4f\n", worst, bound);
    assert_true(worst <= bound + 1e-4 && worst >= 0.95 * bound);
    /* at random, every tick within the bound */
    test_rng_t r;
    test_rng_seed(&r, 7);
    assert_int_equal(rrr_sense_init(&s, &c, H), RRR_OK);
    for (int k = 0; k < 2000; k++) {
        const hal_joints_t j = reading(th0 + test_rng_uniform(&r, -half, half), 0);
        assert_int_equal(rrr_sense_update(&s, &j, H, theta, thetadot), RRR_OK);
        assert_true(fabs(rr_to_double(thetadot[0])) <= rr_to_double(s.qv) * half + 1e-4);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sense_config_refused),      cmocka_unit_test(test_sense_measured_velocity_as_is),
        cmocka_unit_test(test_sense_velocity_from_angle), cmocka_unit_test(test_sense_jump_and_slip),
        cmocka_unit_test(test_sense_nonfinite),           cmocka_unit_test(test_sense_gap),
        cmocka_unit_test(test_sense_quantisation_bound),
    };
    return cmocka_run_group_tests_name("sense", tests, NULL, NULL);
}
