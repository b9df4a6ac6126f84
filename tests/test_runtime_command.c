/* test_runtime_command.c - the runtime's commands and scripted starts
 * (firmware/runtime/runtime_command.c) against a mock HAL: each checked at a tick boundary,
 * every motion checked before it begins, a refused one changes nothing. */
#include <math.h>
#include <string.h>
#include "runtime_mock.h"

static void test_set_gains_keeps_previous(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_config_t c;
    init_on_mock(&m, y, &c);
    rrr_pd_gains_t bad = c.pd;
    bad.Kp[0] = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_set_gains(&RT, RRR_LAW_PD, &bad, NULL), RRR_E_NONFINITE);
    assert_near(RT.laws.pd.g.Kp[0], 950.0, 0);
    rrr_pid_gains_t cg = c.pid;
    cg.Kp[1] = RR(1.0), cg.Kd[1] = RR(2.0), cg.Ki[1] = RR(4.0); /* Ki > Kd Kp breaks (17) */
    assert_int_equal(rrr_runtime_set_gains(&RT, RRR_LAW_PID, NULL, &cg), RRR_E_GAINS);
    assert_int_equal(RT.cfg.law, RRR_LAW_PD);
    cg = c.pid;
    assert_int_equal(rrr_runtime_set_gains(&RT, RRR_LAW_PID, NULL, &cg), RRR_OK);
    assert_int_equal(RT.cfg.law, RRR_LAW_PID);
}

static void test_targets_refused_before_moving(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_config_t c;
    init_on_mock(&m, y, &c);
    rrr_traj_spec_t s = hold(RR(2.0), RR(2.0), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_UNREACHABLE);
    rrr_err_t e;
    /* rotated into a Phi_y singularity: find one by scanning the orientation */
    int found = 0;
    for (int k = 0; k <= 600 && !found; k++) {
        rrr_ik_t ik;
        const real_t xs[3] = {RR(0.3), RR(0.4), RR(-3.0) + rr_mul(RR(0.01), rr_from_int(k))};
        if (rrr_kin_ik(M, xs, NULL, NULL, &ik) == RRR_E_NEAR_SINGULAR) {
            found = 1;
            s = hold(xs[0], xs[1], xs[2]);
            assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_NEAR_SINGULAR);
        }
    }
    assert_true(found);
    s = hold(rr_from_double(NAN), RR(0.4), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_NONFINITE);
    /* a circle that leaves the workspace somewhere along its way */
    memset(&s, 0, sizeof s);
    s.kind = RRR_TRAJ_CIRCLE;
    s.centre[0] = RR(0.3);
    s.centre[1] = RR(0.4);
    s.radius = RR(0.6);
    s.omega = RR(1.0);
    e = rrr_runtime_start(&RT, &s, y);
    assert_true(e == RRR_E_UNREACHABLE || e == RRR_E_NEAR_SINGULAR);
    s.radius = RR(-0.1);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_ARG);
    /* a minimum-jerk move through an unreachable region */
    memset(&s, 0, sizeof s);
    s.kind = RRR_TRAJ_MINJERK;
    s.x0[0] = RR(0.36), s.x0[1] = RR(0.38), s.x0[2] = RR(0.2);
    s.x1[0] = RR(1.5), s.x1[1] = RR(0.38);
    s.T = RR(1.0);
    e = rrr_runtime_start(&RT, &s, y);
    assert_true(e == RRR_E_UNREACHABLE || e == RRR_E_NEAR_SINGULAR);
    s.x1[0] = RR(0.45), s.x1[1] = RR(0.51), s.x1[2] = RR(0.0);
    s.T = RR(0.0);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_ARG);
    assert_int_equal(m.writes, 0); /* nothing moved */
    assert_int_equal(RT.safety.mode, RRR_MODE_BOOT); /* and no estimate was taken */
    s.T = RR(1.0);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_STATE); /* already running */
}

/* Commands at tick boundaries: each checked, a refused one changes nothing. */
static void test_commands(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    const real_t *x0 = X0;
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_NOT_HOMED); /* no estimate yet: BOOT */
    assert_int_equal(rrr_runtime_set_estimate(&RT, y), RRR_OK);
    for (int k = 0; k < 3; k++) /* the estimator runs while idle */
        rrr_runtime_step(&RT);
    assert_int_equal(m.writes, 0);
    print_message("residual at rest after 3 ticks: %.3g m\n", rr_to_double(RT.est.residual));
    assert_true(rr_to_double(RT.est.residual) < TOL3(1e-12, 1e-5, STEPS(8)));
    cmd.type = RRR_CMD_SETPOINT;
    cmd.pose[0] = RR(0.40), cmd.pose[1] = RR(0.45), cmd.pose[2] = RR(0.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* not armed */
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_ARMED);
    assert_int_equal(RT.traj.spec.kind, RRR_TRAJ_HOLD);
    for (int i = 0; i < 3; i++)
        assert_near(RT.traj.spec.x1[i], x0[i], TOL3(1e-12, 1e-5, STEPS(16))); /* holds where it is */
    rrr_runtime_step(&RT);
    for (int i = 0; i < 3; i++)
        assert_near(m.last_u[i], 0.0, TOL3(1e-6, 1e-2, 1e-2)); /* at the target: no effort */
    rrr_traj_spec_t before = RT.traj.spec;
    /* refused: each leaves the motion as it was */
    cmd.type = RRR_CMD_SETPOINT;
    cmd.pose[0] = RR(2.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_UNREACHABLE);
    cmd.pose[0] = RR(0.40);
    cmd.move_time = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_NONFINITE);
    cmd.move_time = RR(-1.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    cmd.type = RRR_CMD_CIRCLE;
    cmd.circle[0] = RR(0.3), cmd.circle[1] = RR(0.4), cmd.circle[2] = RR(0.0), cmd.circle[3] = RR(1.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG); /* radius 0 */
    cmd.type = 99;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    cmd.type = RRR_CMD_GAINS;
    cmd.law = RRR_LAW_PID;
    cmd.pid = c.pid;
    cmd.pid.Kp[2] = RR(1.0), cmd.pid.Kd[2] = RR(2.0), cmd.pid.Ki[2] = RR(4.0); /* breaks (17) */
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_GAINS);
    cmd.law = 5;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    assert_memory_equal(&before, &RT.traj.spec, sizeof before);
    assert_int_equal(RT.cfg.law, RRR_LAW_PD);
    /* accepted: a minimum-jerk move from the present target */
    cmd.type = RRR_CMD_SETPOINT;
    cmd.move_time = RR(1.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.traj.spec.kind, RRR_TRAJ_MINJERK);
    assert_int_equal(RT.safety.mode, RRR_MODE_RUNNING); /* a motion: ARMED -> RUNNING */
    for (int i = 0; i < 3; i++)
        assert_near(RT.traj.spec.x0[i], x0[i], TOL3(1e-12, 1e-5, STEPS(16)));
    rrr_runtime_step(&RT);
    assert_near(RT.frame.x_d[0], x0[0], TOL3(1e-9, 1e-5, STEPS(16))); /* the move starts where the target was */
    cmd.type = RRR_CMD_CIRCLE;
    cmd.circle[2] = RR(0.1);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    cmd.type = RRR_CMD_GAINS;
    cmd.law = RRR_LAW_PID;
    cmd.pid = c.pid;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.cfg.law, RRR_LAW_PID);
    cmd.type = RRR_CMD_DISARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    /* a fault, cleared only once the cause is gone */
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    real_t keep = m.theta[0];
    m.theta[0] += RR(0.5); /* a jump: fault, and the sensing stays unhealthy */
    assert_int_equal(rrr_runtime_step(&RT), RRR_E_ENCODER);
    rrr_runtime_step(&RT);
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ENCODER); /* refused, and why */
    m.theta[0] = keep;
    rrr_runtime_step(&RT);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
}

/* Scripted starts and the commands' remaining doors: each refusal names its reason and leaves
 * the mode as it was. */
static void test_start_and_command_refusals(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_config_t c;
    init_on_mock(&m, y, &c);
    rrr_traj_spec_t s = hold(RR(0.37), RR(0.39), RR(0.2));
    assert_int_equal(rrr_runtime_start(&RT, &s, NULL), RRR_E_STATE); /* BOOT, and no estimate given */
    rrr_traj_spec_t far = hold(RR(2.0), RR(2.0), RR(0.0));
    assert_int_equal(rrr_runtime_start(&RT, &far, y), RRR_E_UNREACHABLE);
    rrr_traj_spec_t fast = s;
    fast.kind = RRR_TRAJ_CIRCLE, fast.centre[0] = RR(0.30), fast.centre[1] = RR(0.40), fast.radius = RR(0.12);
    fast.omega = RR(100.0);
    const rrr_err_t e_fast = rrr_runtime_start(&RT, &fast, y); /* beyond what the drive gives */
#if defined(RRR_REAL_FIXED)
    assert_true(e_fast == RRR_E_DRIVE || e_fast == RRR_E_NONFINITE); /* or beyond Q12.19's range on the way */
#else
    assert_int_equal(e_fast, RRR_E_DRIVE);
#endif
    real_t yfar[6];
    memcpy(yfar, y, sizeof yfar);
    yfar[3] = RR(2.0); /* an estimate the legs cannot reach */
    assert_int_equal(rrr_runtime_start(&RT, &s, yfar), RRR_E_UNREACHABLE);
    assert_int_equal(RT.safety.mode, RRR_MODE_BOOT); /* nothing changed */
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_RUNNING);
    assert_int_equal(rrr_runtime_start(&RT, &s, y), RRR_E_STATE); /* already running */
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_HEARTBEAT;
    RT.since_command = 7;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.since_command, 0);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* not idle */
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* nothing to clear */
    cmd.type = RRR_CMD_STOP;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    assert_int_equal(m.last_u[0], 0); /* outputs off at once */
    cmd.type = RRR_CMD_CIRCLE;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* not driving */
    /* a new law starts afresh: the PID's integral is emptied when the law changes to it */
    RT.laws.pid.integral[0] = RR(0.5);
    assert_int_equal(rrr_runtime_set_gains(&RT, RRR_LAW_PID, NULL, NULL), RRR_OK);
    assert_int_equal(RT.laws.pid.integral[0], RR(0.0));
    RT.laws.pid.integral[0] = RR(0.5);
    assert_int_equal(rrr_runtime_set_gains(&RT, RRR_LAW_PID, NULL, NULL), RRR_OK); /* the same law: kept */
    assert_int_equal(RT.laws.pid.integral[0], RR(0.5));
    /* ESTOP from idle, then CLEAR: estop is cleared whatever the health */
    cmd.type = RRR_CMD_ESTOP;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_ESTOP);
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    /* a reading that jumps while IDLE: the estimate's counts are in doubt, the fault latched
     * with its reason, and ARM refused until CLEAR */
    rrr_runtime_step(&RT); /* the sensing's first reading since the start */
    rrr_runtime_step(&RT);
    real_t keep = m.theta[1];
    m.theta[1] += RR(0.5);
    rrr_runtime_step(&RT);
    assert_int_equal(RT.safety.mode, RRR_MODE_FAULT);
    assert_int_equal(RT.safety.fault, RRR_E_ENCODER);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE);
    m.theta[1] = keep;
}

/* More of the command doors: a scripted start from IDLE on the running estimate, a move too
 * long, a circle the drive cannot follow, and a CLEAR while the sensing is still failing. */
static void test_more_command_doors(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_config_t c;
    init_on_mock(&m, y, &c);
    assert_int_equal(rrr_runtime_set_estimate(&RT, y), RRR_OK);
    rrr_runtime_step(&RT);
    rrr_traj_spec_t s = hold(RR(0.37), RR(0.39), RR(0.2));
    assert_int_equal(rrr_runtime_start(&RT, &s, NULL), RRR_OK); /* IDLE: on the estimate it has */
    assert_int_equal(RT.safety.mode, RRR_MODE_RUNNING);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_SETPOINT;
    cmd.pose[0] = RR(0.37), cmd.pose[1] = RR(0.39), cmd.pose[2] = RR(0.2);
    cmd.move_time = RR(601.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG); /* a move of more than 600 s */
    cmd.type = RRR_CMD_CIRCLE;
    cmd.circle[0] = RR(0.30), cmd.circle[1] = RR(0.40), cmd.circle[2] = RR(0.12), cmd.circle[3] = RR(100.0);
    const rrr_err_t e = rrr_runtime_command(&RT, &cmd);
#if defined(RRR_REAL_FIXED)
    assert_true(e == RRR_E_DRIVE || e == RRR_E_NONFINITE);
#else
    assert_int_equal(e, RRR_E_DRIVE); /* the drive cannot follow it: refused, the hold goes on */
#endif
    assert_int_equal(RT.traj.spec.kind, RRR_TRAJ_HOLD);
    cmd.type = RRR_CMD_GAINS;
    cmd.law = RRR_LAW_PID;
    cmd.pid = c.pid;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    /* a read failure: FAULT, and a CLEAR while the sensing still fails is refused with why */
    rrr_runtime_step(&RT);
    m.read_rc = -1;
    assert_int_equal(rrr_runtime_step(&RT), RRR_E_HAL);
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_HAL);
    m.read_rc = 0;
    rrr_runtime_step(&RT);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK); /* the cause gone: cleared */
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
}

/* The command doors' error paths: each refusal leaves the state as it was. */
/* JIG: a robot without referencing told where it stands. From BOOT (no estimate) the readings
 * are referenced to the pose's joint angles (here the mock reads 0.3 rad off each: a robot that
 * did not power up at its jig, a board after a watchdog reset) and the estimator starts there:
 * IDLE, then ARM holds that pose. Refused: before a reading sensed, an unreachable pose, while
 * armed, and on a robot that homes. */
static void test_jig(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    const real_t truth[3] = {m.theta[0], m.theta[1], m.theta[2]};
    for (int i = 0; i < 3; i++)
        m.theta[i] = rr_sub(m.theta[i], RR(0.3)); /* the counters' zero elsewhere */
    rrr_config_t c;
    mock_config(&c);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_JIG;
    for (int i = 0; i < 3; i++)
        cmd.pose[i] = X0[i];
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ENCODER); /* no reading yet */
    rrr_runtime_step(&RT);
    assert_int_equal(RT.safety.mode, RRR_MODE_BOOT);
    cmd.pose[0] = RR(2.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_UNREACHABLE);
    assert_int_equal(RT.safety.mode, RRR_MODE_BOOT);
    cmd.pose[0] = X0[0];
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    for (int k = 0; k < 3; k++)
        rrr_runtime_step(&RT);
    for (int i = 0; i < 3; i++) {
        assert_near(RT.theta[i], truth[i], TOL3(1e-9, 1e-5, STEPS(8))); /* the readings referenced */
        assert_near(RT.est.yhat[3 + i], X0[i], TOL3(1e-9, 1e-4, STEPS(64)));
    }
    assert_int_equal(RT.health, RRR_OK);
    rrr_cmd_t arm = {.type = RRR_CMD_ARM};
    assert_int_equal(rrr_runtime_command(&RT, &arm), RRR_OK);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* armed */
    rrr_runtime_stop(&RT);
    /* a robot that homes is told nothing by a jig */
    mock_config(&c);
    c.homing.enabled = 1;
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    rrr_runtime_step(&RT);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_CONFIG);
}

static void test_command_error_paths(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_config_t c;
    init_on_mock(&m, y, &c);
    real_t ynan[6];
    memcpy(ynan, y, sizeof ynan);
    ynan[1] = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_set_estimate(&RT, ynan), RRR_E_NONFINITE);
    assert_int_equal(RT.safety.mode, RRR_MODE_BOOT); /* no estimate adopted */
    assert_false(RT.est_valid);
    assert_int_equal(rrr_runtime_set_estimate(&RT, y), RRR_OK);
    rrr_runtime_step(&RT);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    /* GAINS: an unknown law, gains that break their conditions; the heartbeat count untouched */
    RT.since_command = 5;
    cmd.type = RRR_CMD_GAINS;
    cmd.law = 7;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    cmd.law = RRR_LAW_PD;
    cmd.pd = c.pd;
    cmd.pd.Kp[2] = RR(-1.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_GAINS);
    assert_int_equal(RT.since_command, 5);
    assert_true(RT.cfg.pd.Kp[2] > RR(0.0)); /* the previous gains stay */
    /* SETPOINT: a move time that is not a number, or negative */
    cmd.type = RRR_CMD_SETPOINT;
    cmd.pose[0] = RR(0.37), cmd.pose[1] = RR(0.39), cmd.pose[2] = RR(0.2);
    cmd.move_time = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_NONFINITE);
    cmd.move_time = RR(-1.0);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    cmd.move_time = RR(1.0);
    cmd.pose[0] = RR(2.0), cmd.pose[1] = RR(2.0); /* out of reach */
    const rrr_err_t e_far = rrr_runtime_command(&RT, &cmd);
#if defined(RRR_REAL_FIXED)
    assert_true(e_far == RRR_E_UNREACHABLE || e_far == RRR_E_NONFINITE); /* Q12.19 overflows at the edge first */
#else
    assert_int_equal(e_far, RRR_E_UNREACHABLE);
#endif
    assert_int_equal(RT.safety.mode, RRR_MODE_ARMED);
    assert_int_equal(RT.traj.spec.kind, RRR_TRAJ_HOLD);
    cmd.type = 99; /* not a command */
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ARG);
    /* A fault, then CLEAR with no healthy estimate to continue from: refused with the health */
    rrr_runtime_step(&RT);
    m.read_rc = -1;
    assert_int_equal(rrr_runtime_step(&RT), RRR_E_HAL);
    m.read_rc = 0;
    rrr_runtime_step(&RT);
    RT.health = RRR_E_ENCODER;
    RT.good_valid = 0;
    cmd.type = RRR_CMD_CLEAR;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ENCODER);
    assert_int_equal(RT.safety.mode, RRR_MODE_FAULT);
    /* ... or one the joints cannot be followed from: refused too */
    RT.good_valid = 1;
    RT.y_good[4] = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ENCODER);
    assert_int_equal(RT.safety.mode, RRR_MODE_FAULT);
    /* ... and from the last healthy estimate itself, it clears */
    for (int k = 0; k < 6; k++)
        RT.y_good[k] = y[k];
    for (int i = 0; i < 3; i++)
        RT.theta_good[i] = m.theta[i];
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_OK);
    assert_int_equal(RT.safety.mode, RRR_MODE_IDLE);
    assert_int_equal(RT.health, RRR_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_set_gains_keeps_previous),
        cmocka_unit_test(test_targets_refused_before_moving),
        cmocka_unit_test(test_commands),
        cmocka_unit_test(test_start_and_command_refusals),
        cmocka_unit_test(test_more_command_doors),
        cmocka_unit_test(test_command_error_paths),
        cmocka_unit_test(test_jig),
    };
    return cmocka_run_group_tests_name("runtime_command", tests, NULL, NULL);
}
