/* test_supervision.c - the tick's fault checks (firmware/runtime/supervision.c) against a mock
 * HAL: each fault latches with the outputs off in the same tick, telemetry keeps coming, a
 * clear succeeds only once the cause is gone; the time-based checks trip after their stated
 * time; emergency stop, heartbeat and saturation. */
#include <math.h>
#include <string.h>
#include "runtime_mock.h"
#include "runtime/runtime_internal.h"

/* Start running, then break one thing: the fault latches, outputs go off in the same
 * tick, telemetry keeps coming, and a clear succeeds only once the cause is gone. */
static double last_fault_value; /* the value the last run_fault's fault latched */

static void run_fault_with(void (*configure)(rrr_config_t *), void (*breakit)(mock_t *), rrr_err_t want)
{
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    c.law = RRR_LAW_PID;
    if (configure)
        configure(&c);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_traj_spec_t s = hold(RR(0.36), RR(0.38), RR(0.2));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    for (int k = 0; k < 3; k++)
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
    int writes = m.writes, disables = m.disables;
    breakit(&m);
    rrr_err_t got = rrr_runtime_step(&RT);
    if (got != want)
        fail_msg("wanted %s, got %s (compute %u ns)", rrr_strerror(want), rrr_strerror(got), RT.frame.compute_ns);
    assert_int_equal(RT.safety.mode, RRR_MODE_FAULT);
    last_fault_value = rr_to_double(RT.safety.fault_value);
    assert_true(m.disables > disables);
    assert_true(m.last_u[0] == 0 && m.last_u[1] == 0 && m.last_u[2] == 0);
    assert_true(m.writes <= writes + 1);
    int frames = m.frames, w = m.writes;
    for (int k = 0; k < 5; k++)
        rrr_runtime_step(&RT);
    assert_int_equal(m.frames, frames + 5); /* still reporting */
    assert_int_equal(m.writes, w);          /* never driving */
    assert_int_equal(RT.frame.fault, want); /* and telemetry says why */
    assert_int_equal(RT.frame.mode, RRR_MODE_FAULT);
    assert_int_equal(RT.safety.fault, want);
    assert_int_equal(rrr_safety_clear(&RT.safety, 0), RRR_E_STATE);
    assert_int_equal(rrr_safety_clear(&RT.safety, 1), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
}

static void run_fault(void (*breakit)(mock_t *), rrr_err_t want) { run_fault_with(NULL, breakit, want); }

static void b_nan(mock_t *m) { m->theta[1] = rr_from_double(NAN); }
static void b_read(mock_t *m) { m->read_rc = -1; }
static void b_sink(mock_t *m) { m->write_rc = -1; }
static void b_jump(mock_t *m) { m->theta[2] += RR(0.5); }
static void b_overrun(mock_t *m) { m->tick_cost_ns = 1500000; }
static void b_missed(mock_t *m) { m->wait_rc = 2; }
static void b_speed(mock_t *m) { m->thetadot[0] = RR(25.0); }
static void b_tick_source(mock_t *m) { m->wait_rc = -1; }

static void test_faults(void **st)
{
    (void)st;
    run_fault(b_nan, RRR_E_NONFINITE);
    run_fault(b_read, RRR_E_HAL);
    run_fault(b_sink, RRR_E_HAL);
    run_fault(b_jump, RRR_E_ENCODER);
    run_fault(b_overrun, RRR_E_OVERRUN);
    /* its value: the tick's compute time [s], to the us (in fixed point too, where the divisor
     * once was RR(1e6), beyond Q12.19: 1.5 ms read as 0.37 s) */
    assert_true(fabs(last_fault_value - 1.5e-3) < 1e-5);
    run_fault(b_missed, RRR_E_OVERRUN);
    run_fault(b_speed, RRR_E_SPEED);
    run_fault(b_tick_source, RRR_E_HAL);
}

#if defined(RRR_REAL_FIXED)
/* Fixed point: an overflow inside the tick (a product beyond Q12.19's range) is a fault in
 * that tick, with the outputs off - never a wrapped or clamped voltage. Kd = 380 1/s (at 4 kHz,
 * so that the sampled loop is stable with the tracked velocity too: up to 390 there) and a
 * joint at 15 rad/s (below the speed fault, 20 rad/s) make Kd edot = 5700, beyond 4096. */
static void c_stiff_kd(rrr_config_t *c)
{
    c->tick_hz = RR(4000.0);
    for (int i = 0; i < 3; i++)
        c->pid.Kd[i] = RR(380.0);
}
static void b_moving(mock_t *m) { m->thetadot[0] = RR(15.0); }

static void test_fixed_overflow_is_a_fault(void **st)
{
    (void)st;
    run_fault_with(c_stiff_kd, b_moving, RRR_E_NONFINITE);
}
#endif

/* Emergency stop, heartbeat and saturation through the runtime. */
static void test_estop_heartbeat_saturation(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    const real_t *x0 = X0;
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    c.heartbeat_time = RR(0.05); /* 50 ticks */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_traj_spec_t s = hold(RR(0.36), RR(0.38), RR(0.2));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    rrr_cmd_t beat;
    memset(&beat, 0, sizeof beat);
    beat.type = RRR_CMD_HEARTBEAT;
    for (int k = 0; k < 200; k++) { /* a heartbeat every 40 ticks keeps it alive */
        if (k % 40 == 0)
            assert_int_equal(rrr_runtime_command(&RT, &beat), RRR_OK);
        assert_int_equal(rrr_runtime_step(&RT), RRR_OK);
    }
    int k = 0;
    while (rrr_runtime_step(&RT) == RRR_OK && k < 100)
        k++;
    assert_int_equal(RT.safety.fault, RRR_E_HEARTBEAT);
    assert_true(k >= 9 && k <= 12); /* 50 ticks after the last beat at tick 160 */
    /* an emergency stop, then clear */
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    rrr_runtime_step(&RT);
    int writes = m.writes;
    cmd.type = RRR_CMD_ESTOP;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_ESTOP);
    assert_true(m.last_u[0] == 0 && m.last_u[1] == 0 && m.last_u[2] == 0);
    for (int j = 0; j < 5; j++)
        rrr_runtime_step(&RT);
    assert_int_equal(m.writes, writes);
    assert_int_equal(RT.frame.mode, RRR_MODE_ESTOP);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE);
    /* the voltage held at its limit for longer than sat_max_ticks */
    at_pose(&m, x0, y);
    mock_config(&c);
    c.u_max = RR(2.0);
    c.sat_max_time = RR(0.03); /* 30 ticks */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    s = hold(RR(0.45), RR(0.51), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    k = 0;
    while (rrr_runtime_step(&RT) == RRR_OK && k < 100)
        k++;
    assert_int_equal(RT.safety.fault, RRR_E_SATURATION);
    assert_int_equal(k, 30); /* the 31st limited tick trips */
}

/* The supervision's time-based checks against the scripted mock (its joints stand still
 * whatever the voltages): each trips after its stated time, names its joint or value, and a
 * check switched off (time 0) never trips. */
typedef struct {
    rrr_err_t fault;
    int ticks; /* ticks until the fault (or the ones run) */
    double value;
} trip_t;

static trip_t run_held(void (*configure)(rrr_config_t *), const real_t x1[3], const real_t dy[6], int max_ticks)
{
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    if (configure)
        configure(&c);
    for (int k = 0; k < 6; k++)
        y[k] = rr_add(y[k], dy ? dy[k] : RR(0.0));
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_traj_spec_t s = hold(x1[0], x1[1], x1[2]);
    trip_t t = {RRR_OK, 0, 0.0};
    if ((t.fault = rrr_runtime_start(&RT, &s, y)) != RRR_OK)
        return t; /* refused before it moves: 0 ticks */
    for (; t.ticks < max_ticks && t.fault == RRR_OK; t.ticks++)
        t.fault = rrr_runtime_step(&RT);
    t.value = rr_to_double(RT.safety.fault_value);
    return t;
}

static void c_no_stale(rrr_config_t *c) { c->stale_time = c->probe_after = RR(0.0); }
static void c_no_stale_no_hold(rrr_config_t *c) { c->stale_time = c->track_hold_time = c->probe_after = RR(0.0); }
static void c_tight_tracking(rrr_config_t *c) { c->track_err_max = RR(0.001); }
static void c_tight_residual(rrr_config_t *c) { c->residual_max = RR(1e-4); }
static void c_low_limit(rrr_config_t *c) { c->u_max = RR(0.5), c->stale_time = c->probe_after = RR(0.0); }
static void c_low_limit_no_sat(rrr_config_t *c)
{
    c->u_max = RR(0.5), c->stale_time = c->sat_max_time = c->probe_after = RR(0.0);
}
static void c_probe_only(rrr_config_t *c) { c->stale_time = c->track_hold_time = RR(0.0); }

/* The stale rule's net drive: ticks driven one way add, the other way take back and may turn
 * the run; a drive that alternates tick by tick (a loop chattering within a count) never builds
 * a run, one that mostly drives one way builds its net. */
static void test_stale_net_drive(void **st)
{
    (void)st;
    int32_t net = 0;
    rrr_rt_stale_step(&net, 1, 5);
    assert_true(net == 5);
    rrr_rt_stale_step(&net, -1, 3);
    assert_true(net == 2);
    rrr_rt_stale_step(&net, -1, 4);
    assert_true(net == -2);
    net = 0;
    for (int k = 0; k < 10000; k++) {
        rrr_rt_stale_step(&net, k % 2 ? -1 : 1, 1);
        assert_true(net >= -1 && net <= 1);
    }
    net = 0;
    for (int k = 0; k < 400; k++) /* three ticks one way, one the other: half the ticks on net */
        rrr_rt_stale_step(&net, k % 4 == 3 ? -1 : 1, 1);
    assert_true(net == 200);
    net = RRR_STALE_NET_MAX - 1; /* held within its bound, either way */
    rrr_rt_stale_step(&net, 1, 1000u);
    assert_true(net == RRR_STALE_NET_MAX);
    net = -RRR_STALE_NET_MAX + 1;
    rrr_rt_stale_step(&net, -1, 1000u);
    assert_true(net == -RRR_STALE_NET_MAX);
}

static void test_supervision_checks(void **st)
{
    (void)st;
    const real_t near[3] = {RR(0.37), RR(0.38), RR(0.2)}; /* 10 mm off: a couple of volts, joints still */
    const real_t off[3] = {RR(0.41), RR(0.38), RR(0.2)};  /* 50 mm off: joint errors above 0.05 rad */
    /* a counter unchanged for 0.1 s while its motor gets 1 V or more */
    trip_t t = run_held(NULL, near, NULL, 400);
    print_message("stale counter: %s after %d ticks (joint %.0f)\n", rrr_strerror(t.fault), t.ticks, t.value);
    assert_int_equal(t.fault, RRR_E_ENCODER);
    assert_true(t.ticks >= 100 && t.ticks <= 103);
    assert_true(t.value >= 1 && t.value <= 3);
    t = run_held(c_no_stale, near, NULL, 400);
    assert_int_equal(t.fault, RRR_OK); /* switched off */
    /* the hold probe (probe.h): a reading unchanged for probe_after while driven gets a probe;
     * the scripted reading does not follow it, and the deadline after the probe's start is
     * half the ramp, the margin and the law's time constant */
    t = run_held(c_probe_only, near, NULL, 1200);
    const int probe_at =
        200 + (int)lround(1e3 * (0.5 * rr_to_double(PROBE_RAMP) + rr_to_double(PROBE_MARGIN) + rr_to_double(RT.law_tau)));
    print_message("hold probe: %s after %d ticks (joint %.0f; law tau %.3f s, deadline at tick %d)\n",
                  rrr_strerror(t.fault), t.ticks, t.value, rr_to_double(RT.law_tau), probe_at);
    assert_int_equal(t.fault, RRR_E_ENCODER);
    assert_true(t.ticks >= probe_at && t.ticks <= probe_at + 3);
    assert_true(t.value >= 1 && t.value <= 3);
    /* a joint error above 0.05 rad for 1 s: a motor that does not respond */
    t = run_held(c_no_stale, off, NULL, 1200);
    print_message("tracking hold: %s after %d ticks (error %.3f rad)\n", rrr_strerror(t.fault), t.ticks, t.value);
    assert_int_equal(t.fault, RRR_E_TRACKING);
    assert_true(t.ticks >= 1000 && t.ticks <= 1003);
    assert_true(fabs(t.value) > 0.05);
    t = run_held(c_no_stale_no_hold, off, NULL, 1200);
    assert_int_equal(t.fault, RRR_OK);
    /* a step whose joint errors are beyond track_err_max: refused before it starts (the first
     * tick would trip it), and the robot is still idle */
    t = run_held(c_tight_tracking, near, NULL, 10);
    assert_int_equal(t.fault, RRR_E_TRACKING);
    assert_int_equal(t.ticks, 0);
    assert_false(rrr_safety_driving(&RT.safety));
    /* the estimator's constraint residual beyond residual_max: at once */
    const real_t dy[6] = {RR(0.0), RR(0.0), RR(0.0), RR(0.002), RR(0.0), RR(0.0)};
    t = run_held(c_tight_residual, near, dy, 10);
    assert_int_equal(t.fault, RRR_E_RESIDUAL);
    assert_int_equal(t.ticks, 1);
    assert_true(t.value > 1e-4);
    /* the voltage at its limit for 0.5 s without a break */
    t = run_held(c_low_limit, near, NULL, 800);
    print_message("saturation: %s after %d ticks\n", rrr_strerror(t.fault), t.ticks);
    assert_int_equal(t.fault, RRR_E_SATURATION);
    assert_true(t.ticks >= 500 && t.ticks <= 503);
    t = run_held(c_low_limit_no_sat, near, NULL, 800);
    assert_int_equal(t.fault, RRR_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_faults),
        cmocka_unit_test(test_supervision_checks),
        cmocka_unit_test(test_stale_net_drive),
#if defined(RRR_REAL_FIXED)
        cmocka_unit_test(test_fixed_overflow_is_a_fault),
#endif
        cmocka_unit_test(test_estop_heartbeat_saturation),
    };
    return cmocka_run_group_tests_name("supervision", tests, NULL, NULL);
}
