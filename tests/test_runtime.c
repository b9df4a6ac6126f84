/* test_runtime.c - the runtime's tick (firmware/runtime/runtime.c) against a mock HAL
 * (runtime_mock.h): it reaches the world only through the HAL, drives only when running, and
 * holds the PID's integral while the voltage is limited. The other runtime files have their own
 * suites: test_runtime_config.c, test_runtime_command.c, test_supervision.c, test_safety.c. */
#include <math.h>
#include <string.h>
#include "runtime_mock.h"

static void test_tick_through_the_hal_only(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    const real_t x0[3] = {RR(0.36), RR(0.38), RR(0.2)};
    at_pose(&m, x0, y);
    rrr_config_t c;
    mock_config(&c);
    rrr_hal_t h = mock_hal(&m);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    assert_int_equal(m.disables, 1); /* outputs off from init */
    /* idle: ticks read and report, but never drive */
    for (int k = 0; k < 5; k++)
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
    assert_int_equal(m.writes, 0);
    assert_int_equal(m.frames, 5);
    rrr_traj_spec_t s = hold(RR(0.45), RR(0.51), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    for (int k = 0; k < 20; k++)
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
    assert_int_equal(m.writes, 20);
    assert_int_equal(m.kicks, 25);
    assert_int_equal(m.waits, 25);
    assert_int_equal(m.frames, 25);
    assert_int_equal(m.seq_gaps, 0);
    /* PD at rest with the target elsewhere: u = -Kp e / B_s */
    rrr_ik_t t;
    assert_int_equal(rrr_kin_ik(M, s.x1, NULL, NULL, &t), RRR_OK);
    for (int i = 0; i < 3; i++)
        assert_near(m.last_u[i], -950.0 * rr_to_double(rr_wrap_angle(m.theta[i] - t.theta[i])) / 10.0,
                    TOL3(1e-9, 1e-3, STEPS(4))); /* fixed: Kp e and / B_s each rounded */
    assert_int_equal(RT.frame.compute_ns, 2000); /* measured through the HAL clock */
    assert_int_equal(RT.frame.mode, RRR_MODE_RUNNING);
    rrr_runtime_stop(&RT);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    assert_true(m.last_u[0] == 0);
}

/* Anti-windup: while a joint's voltage is limited its integral is held, and the
 * limit is reported as a limit (not a fault). */
static void test_antiwindup(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    const real_t *x0 = X0;
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    c.law = RRR_LAW_PID;
    c.u_max = RR(2.0); /* far below what the step asks for */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_traj_spec_t s = hold(RR(0.45), RR(0.51), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    for (int k = 0; k < 10; k++)
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
    assert_true(RT.frame.limits & RRR_LIMIT_VOLTAGE);
    assert_true(RT.frame.limits & RRR_LIMIT_ANTIWINDUP);
    assert_int_equal(RT.safety.fault, RRR_OK);
    for (int i = 0; i < 3; i++) {
        assert_true(rr_fabs(m.last_u[i]) <= RR(2.0));
        assert_true(RT.laws.pid.integral[i] == RR(0.0)); /* held: every joint is at its limit */
    }
    /* with room to spare the integral grows */
    c.u_max = RR(48.0);
    at_pose(&m, x0, y);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    s = hold(RR(0.365), RR(0.385), RR(0.2));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    for (int k = 0; k < 10; k++)
        rrr_runtime_step(&RT);
    assert_false(RT.frame.limits & RRR_LIMIT_ANTIWINDUP);
    assert_true(RT.laws.pid.integral[0] != RR(0.0));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tick_through_the_hal_only),
        cmocka_unit_test(test_antiwindup),
    };
    return cmocka_run_group_tests_name("runtime", tests, NULL, NULL);
}
