/* test_runtime.c - the runtime's tick (firmware/runtime/runtime.c) against a mock HAL
 * (runtime_mock.h): it reaches the world only through the HAL, drives only when running, and
 * holds the PID's integral while the voltage is limited; the wiring turns the readings and the
 * voltages round at the HAL, nowhere else (wiring.h). The other runtime files have their own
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

/* The wiring at the HAL boundary (wiring.h): a reversed encoder's reading turned round, every
 * field of it (the angle less a count's width, the rate, the counter, the latched index count,
 * modulo 2^32), the edges' number and the normal joints left; a reversed motor's voltage negated
 * both ways. */
static void test_wiring_functions(void **st)
{
    (void)st;
    rrr_wiring_t w;
    rrr_wiring_default(&w);
    assert_int_equal(rrr_wiring_check(&w), RRR_OK);
    w.encoder_sign[1] = w.encoder_sign[2] = -1;
    w.motor_sign[0] = w.motor_sign[2] = -1;
    for (int ideal = 0; ideal < 2; ideal++) {
        const real_t rpc = ideal ? RR(0.0) : RR(0.001);
        hal_joints_t j = {{RR(0.1), RR(-0.2), RR(0.3)}, {RR(1.0), RR(2.0), RR(-3.0)}, {100, INT32_MIN, -7},
                          rpc, ideal, {5, 6, INT32_MAX}, {1u, 2u, 3u}, 1};
        rrr_wiring_reading(&w, &j);
        assert_true(j.theta[0] == RR(0.1) && j.thetadot[0] == RR(1.0) && j.counts[0] == 100 && j.index_count[0] == 5);
        assert_near(rr_to_double(j.theta[1]), 0.2 + rr_to_double(rpc), TOL3(1e-15, 1e-7, STEPS(1)));
        assert_near(rr_to_double(j.theta[2]), -0.3 + rr_to_double(rpc), TOL3(1e-15, 1e-7, STEPS(1)));
        assert_true(j.thetadot[1] == RR(-2.0) && j.thetadot[2] == RR(3.0));
        assert_int_equal(j.counts[1], INT32_MIN); /* -INT32_MIN modulo 2^32, as the counter wraps */
        assert_int_equal(j.counts[2], 7);
        assert_int_equal(j.index_count[1], -6);
        assert_int_equal(j.index_count[2], -INT32_MAX);
        for (int i = 0; i < 3; i++)
            assert_int_equal(j.index_edges[i], (uint32_t)i + 1u); /* a number of edges, whatever the sense */
        assert_true(j.rad_per_count == rpc && j.has_index == 1 && j.has_velocity == ideal);
    }
    real_t u[3] = {RR(1.0), RR(-2.0), RR(3.0)}, out[3];
    rrr_wiring_motor(&w, u, out);
    assert_true(out[0] == RR(-1.0) && out[1] == RR(-2.0) && out[2] == RR(-3.0));
    rrr_wiring_motor(&w, out, out); /* in place, and back */
    for (int i = 0; i < 3; i++)
        assert_true(out[i] == u[i]);
}

/* A robot whose encoders 1 and 3 count down and whose motors 2 and 3 are wired the other way
 * round, its runtime told so, runs as the robot wired the normal way: the same readings, the
 * same voltages in the joints' sense (the HAL's applied voltages turned back too), the same frame;
 * the HAL receives each reversed motor's voltage negated, and zero once the outputs are off. */
typedef struct {
    mock_t m;
    int enc[3], mot[3]; /* reversed */
    real_t applied[3];  /* what the sink applied, in its motors' sense */
} wired_mock_t;

static int w_read(void *c, hal_joints_t *j)
{
    wired_mock_t *w = c;
    const rrr_hal_t h = mock_hal(&w->m);
    const int rc = h.read_joints(&w->m, j);
    j->has_index = 1;
    for (int i = 0; i < 3; i++) {
        /* an edge a few counts behind */
        j->index_count[i] = (int32_t)((uint32_t)j->counts[i] - 17u * (uint32_t)(i + 1));
        j->index_edges[i] = 4u;
        if (w->enc[i]) { /* counting down: the mock's joint turned round (an ideal reading) */
            j->theta[i] = rr_neg(j->theta[i]);
            j->thetadot[i] = rr_neg(j->thetadot[i]);
            j->counts[i] = (int32_t)(0u - (uint32_t)j->counts[i]); /* modulo 2^32, as a counter */
            j->index_count[i] = (int32_t)(0u - (uint32_t)j->index_count[i]);
        }
    }
    return rc;
}
static int w_write(void *c, const real_t u[3])
{
    wired_mock_t *w = c;
    const rrr_hal_t h = mock_hal(&w->m);
    memcpy(w->applied, u, sizeof w->applied);
    return h.write_voltages(&w->m, u);
}
static void w_applied(void *c, real_t u[3])
{
    const wired_mock_t *w = c;
    memcpy(u, w->applied, sizeof w->applied);
}
static void w_disable(void *c)
{
    wired_mock_t *w = c;
    mock_hal(&w->m).disable_outputs(&w->m);
}
static uint64_t w_time(void *c) { return mock_hal(&((wired_mock_t *)c)->m).time_ns(&((wired_mock_t *)c)->m); }
static int w_wait(void *c) { return mock_hal(&((wired_mock_t *)c)->m).wait_tick(&((wired_mock_t *)c)->m); }
static void w_kick(void *c) { mock_hal(&((wired_mock_t *)c)->m).watchdog_kick(&((wired_mock_t *)c)->m); }

static void test_wiring_at_the_hal(void **st)
{
    (void)st;
    static rrr_runtime_t normal;
    static wired_mock_t a, b; /* the normal wiring; the reversed one */
    real_t y[6];
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    at_pose(&a.m, X0, y);
    at_pose(&b.m, X0, y);
    b.enc[0] = b.enc[2] = b.mot[1] = b.mot[2] = 1;
    for (int i = 0; i < 3; i++) /* the joints at rest, not moving: a small rate the sensing reads */
        a.m.thetadot[i] = b.m.thetadot[i] = rr_mul(RR(0.001), rr_from_int(i + 1));
    const rrr_hal_t ha = {&a, w_read, w_write, w_disable, w_time, w_wait, NULL, w_kick, w_applied};
    const rrr_hal_t hb = {&b, w_read, w_write, w_disable, w_time, w_wait, NULL, w_kick, w_applied};
    rrr_config_t ca, cb;
    mock_config(&ca);
    mock_config(&cb);
    for (int i = 0; i < 3; i++) {
        cb.wiring.encoder_sign[i] = (int8_t)(b.enc[i] ? -1 : 1);
        cb.wiring.motor_sign[i] = (int8_t)(b.mot[i] ? -1 : 1);
    }
    assert_int_equal(rrr_runtime_init(&normal, M, &ca, &ha), RRR_OK);
    assert_int_equal(rrr_runtime_init(&RT, M, &cb, &hb), RRR_OK);
    rrr_traj_spec_t s = hold(RR(0.37), RR(0.39), RR(0.19));
    assert_int_equal(rrr_runtime_start(&normal, &s, y), RRR_OK);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    for (int k = 0; k < 20; k++) {
        assert_int_equal(rrr_runtime_step(&normal), RRR_OK);
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
        for (int i = 0; i < 3; i++) {
            assert_true(RT.theta[i] == normal.theta[i] && RT.thetadot[i] == normal.thetadot[i]);
            assert_true(RT.frame.theta[i] == normal.frame.theta[i]);
            assert_true(RT.frame.hal_thetadot[i] == normal.frame.hal_thetadot[i]);
            assert_int_equal(RT.frame.counts[i], normal.frame.counts[i]);
            assert_int_equal(RT.joints.index_count[i], normal.joints.index_count[i]);
            assert_true(RT.u[i] == normal.u[i] && RT.frame.u[i] == normal.frame.u[i]);
            assert_true(b.m.last_u[i] == (b.mot[i] ? rr_neg(a.m.last_u[i]) : a.m.last_u[i]));
        }
    }
    for (int i = 0; i < 3; i++)
        assert_true(a.m.last_u[i] != RR(0.0)); /* the hold drives every joint */
    rrr_runtime_stop(&RT);
    for (int i = 0; i < 3; i++)
        assert_true(b.m.last_u[i] == RR(0.0) && RT.u[i] == RR(0.0));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tick_through_the_hal_only),
        cmocka_unit_test(test_antiwindup),
        cmocka_unit_test(test_wiring_functions),
        cmocka_unit_test(test_wiring_at_the_hal),
    };
    return cmocka_run_group_tests_name("runtime", tests, NULL, NULL);
}
