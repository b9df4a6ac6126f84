/* runtime: the tick against a mock HAL (the firmware reaches the world only
 * through it), configuration checks, refusals, and the fault paths. Also the
 * estimator's discretisations on a scripted motion. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "runtime/runtime.h"

/* The scripted mock does not obey the dynamics (its joints ignore the voltages), so the drive
 * residual is off here (threshold 0); the closed-loop and campaign suites test it. */
static void mock_config(rrr_config_t *c)
{
    rrr_config_default(c);
    c->dobs.d_max = c->dobs.slow_max = c->dobs.long_max = RR(0.0);
}

static const rrr_model_t *M = &rrr_model_paper;

/* ---- a mock HAL: scripted joint readings, recorded outputs, a fake clock ---- */
typedef struct {
    real_t theta[3], thetadot[3];
    int has_velocity, read_rc, write_rc, wait_rc;
    uint64_t now_ns, tick_cost_ns;
    real_t last_u[3];
    int writes, disables, kicks, frames, reads, waits;
    uint32_t last_seq;
    int seq_gaps;
} mock_t;

static int m_read(void *c, hal_joints_t *j)
{
    mock_t *m = c;
    m->reads++;
    m->now_ns += m->tick_cost_ns; /* the reading "takes" this long */
    for (int i = 0; i < 3; i++) {
        j->theta[i] = m->theta[i];
        j->thetadot[i] = m->thetadot[i];
        j->counts[i] = (int32_t)(m->theta[i] * 1e5f);
    }
    j->has_velocity = m->has_velocity;
    j->rad_per_count = 0;
    return m->read_rc;
}
static int m_write(void *c, const real_t u[3])
{
    mock_t *m = c;
    m->writes++;
    memcpy(m->last_u, u, sizeof m->last_u);
    return m->write_rc;
}
static void m_disable(void *c)
{
    mock_t *m = c;
    m->disables++;
    m->last_u[0] = m->last_u[1] = m->last_u[2] = 0;
}
static uint64_t m_time(void *c) { return ((mock_t *)c)->now_ns; }
static int m_wait(void *c)
{
    mock_t *m = c;
    m->waits++;
    m->now_ns += 1000000;
    return m->wait_rc;
}
static void m_telemetry(void *c, const struct rrr_telemetry_frame *f)
{
    mock_t *m = c;
    if (m->frames > 0 && f->seq != m->last_seq + 1)
        m->seq_gaps++;
    m->last_seq = f->seq;
    m->frames++;
}
static void m_kick(void *c) { ((mock_t *)c)->kicks++; }

static rrr_hal_t mock_hal(mock_t *m)
{
    rrr_hal_t h = {m, m_read, m_write, m_disable, m_time, m_wait, m_telemetry, m_kick, NULL};
    return h;
}

static rrr_runtime_t RT;

/* The robot at rest at pose x; the mock reads its joint angles. */
static void at_pose(mock_t *m, const real_t x[3], real_t y[6])
{
    rrr_ik_t ik;
    assert_int_equal(rrr_kin_ik(M, x, NULL, NULL, &ik), RRR_OK);
    memset(m, 0, sizeof *m);
    for (int i = 0; i < 3; i++) {
        m->theta[i] = ik.theta[i];
        y[i] = ik.beta[i];
        y[3 + i] = x[i];
    }
    m->has_velocity = 1;
    m->tick_cost_ns = 2000;
}

/* The paper's start pose, and a mock HAL with the robot at rest there. */
static const real_t X0[3] = {RR(0.36), RR(0.38), RR(0.2)};

static rrr_hal_t at_start(mock_t *m, real_t y[6])
{
    at_pose(m, X0, y);
    return mock_hal(m);
}

/* The runtime on the mock at the start pose, in the mock's configuration. */
static void init_on_mock(mock_t *m, real_t y[6], rrr_config_t *c)
{
    rrr_hal_t h = at_start(m, y);
    mock_config(c);
    assert_int_equal(rrr_runtime_init(&RT, M, c, &h), RRR_OK);
}

static rrr_traj_spec_t hold(real_t x, real_t y, real_t phi)
{
    rrr_traj_spec_t s;
    memset(&s, 0, sizeof s);
    s.kind = RRR_TRAJ_HOLD;
    s.x1[0] = x;
    s.x1[1] = y;
    s.x1[2] = phi;
    return s;
}

/* The paper model's derived constants are rrr_model_derive's (to the type's rounding). */
static void test_model_derived(void **st)
{
    (void)st;
    rrr_model_t m = rrr_model_paper;
    rrr_model_derive(&m);
    const real_t *a = &rrr_model_paper.d.inv_l2[0], *b = &m.d.inv_l2[0];
    const int n = (int)(sizeof m.d / sizeof m.d.inv_l2[0]);
    assert_int_equal(n, 6 * 3); /* six constants per leg */
    for (int k = 0; k < n; k++)
        assert_near(a[k], b[k], TOL3(1e-15, 1e-6, 4e-5) * fmax(1.0, fabs(rr_to_double(b[k]))));
}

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

static void test_config_refused(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    /* each bad field is refused with its code */
    mock_config(&c); c.tick_hz = RR(499.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.tick_hz = RRR_TICK_HZ_MAX + RR(1.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.tick_hz = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_NONFINITE);
    mock_config(&c); c.pd.Kp[1] = RR(-1.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.pd.Kd[2] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.law = RRR_LAW_PID; c.pid.Kp[0] = RR(10.0); c.pid.Ki[0] = RR(2501.0); /* violates (17) */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.law = RRR_LAW_PID; c.pid.Ki[0] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.K[3] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.K[0] = RR(2500.0); /* K h = 2.5: Euler unstable */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.method = (rrr_est_method_t)7;
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.sense.bandwidth = RR(600.0); /* wb h > 0.5 */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.u_max = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c);
    rrr_hal_t broken = h;
    broken.read_joints = NULL;
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &broken), RRR_E_ARG);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    for (int r = 0; r < 2; r++) {
        rrr_config_t ok;
        mock_config(&ok);
        ok.tick_hz = r ? RRR_TICK_HZ_MAX : RR(500.0);
        ok.sense.bandwidth = RR(200.0);
        assert_int_equal(rrr_config_check(&ok), RRR_OK);
    }
}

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
    assert_int_equal(RT.frame.fault, want);  /* and telemetry says why */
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
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_STATE); /* no estimate yet */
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

/* The mode machine (firmware/runtime/safety.h), transition by transition. */
static void test_mode_machine(void **st)
{
    (void)st;
    rrr_safety_t s;
    rrr_safety_init(&s);
    assert_int_equal(s.mode, RRR_MODE_BOOT);
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);   /* no estimate yet */
    assert_int_equal(rrr_safety_start(&s), RRR_E_STATE);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_BOOT);
    rrr_safety_booted(&s);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_false(rrr_safety_driving(&s));
    assert_int_equal(rrr_safety_start(&s), RRR_E_STATE);  /* a motion needs arming first */
    assert_int_equal(rrr_safety_arm(&s), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_ARMED);
    assert_true(rrr_safety_driving(&s));
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    assert_int_equal(rrr_safety_start(&s), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_RUNNING);
    assert_int_equal(rrr_safety_start(&s), RRR_OK);       /* a new motion while running */
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    /* a fault latches; the first cause wins; clear needs the cause gone */
    rrr_safety_arm(&s);
    rrr_safety_trip(&s, RRR_E_ENCODER, RR(3.0), 17);
    rrr_safety_trip(&s, RRR_E_SPEED, RR(9.0), 18);
    assert_int_equal(s.mode, RRR_MODE_FAULT);
    assert_int_equal(s.fault, RRR_E_ENCODER);
    assert_int_equal(s.fault_tick, 17);
    assert_int_equal(s.faults, 2);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_FAULT);             /* stop does not clear */
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    assert_int_equal(rrr_safety_clear(&s, 0), RRR_E_STATE);
    assert_int_equal(rrr_safety_clear(&s, 1), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_int_equal(s.fault, RRR_OK);
    /* the emergency stop: from any mode, latched, a fault does not replace it */
    rrr_safety_arm(&s);
    rrr_safety_start(&s);
    rrr_safety_estop(&s);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_false(rrr_safety_driving(&s));
    rrr_safety_trip(&s, RRR_E_HAL, RR(0.0), 20);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_int_equal(rrr_safety_clear(&s, 0), RRR_OK);    /* released by an explicit clear */
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_int_equal(rrr_safety_clear(&s, 1), RRR_E_STATE); /* nothing to clear */
}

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
    /* ARM while the sensing is unhealthy: refused with the reason */
    rrr_runtime_step(&RT); /* the sensing's first reading since the start */
    rrr_runtime_step(&RT);
    real_t keep = m.theta[1];
    m.theta[1] += RR(0.5);
    rrr_runtime_step(&RT);
    cmd.type = RRR_CMD_ARM;
    assert_int_equal(rrr_runtime_command(&RT, &cmd), RRR_E_ENCODER);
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


/* The supervision's time-based checks against the scripted mock (its joints stand still
 * whatever the voltages): each trips after its stated time, names its joint or value, and a
 * check switched off (time 0) never trips. */
typedef struct {
    rrr_err_t fault;
    int ticks;   /* ticks until the fault (or the ones run) */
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
     * the ramp, the margin and twice the law's time constant */
    t = run_held(c_probe_only, near, NULL, 1200);
    const int probe_at =
        200 + (int)lround(1e3 * (rr_to_double(PROBE_RAMP) + rr_to_double(PROBE_MARGIN) + 2 * rr_to_double(RT.law_tau)));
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
        cmocka_unit_test(test_model_derived),
        cmocka_unit_test(test_tick_through_the_hal_only),
        cmocka_unit_test(test_config_refused),
        cmocka_unit_test(test_set_gains_keeps_previous),
        cmocka_unit_test(test_targets_refused_before_moving),
        cmocka_unit_test(test_faults),
        cmocka_unit_test(test_supervision_checks),
#if defined(RRR_REAL_FIXED)
        cmocka_unit_test(test_fixed_overflow_is_a_fault),
#endif
        cmocka_unit_test(test_estimator_discretisations),
        cmocka_unit_test(test_commands),
        cmocka_unit_test(test_start_and_command_refusals),
        cmocka_unit_test(test_more_command_doors),
        cmocka_unit_test(test_command_error_paths),
        cmocka_unit_test(test_antiwindup),
        cmocka_unit_test(test_mode_machine),
        cmocka_unit_test(test_estop_heartbeat_saturation),
    };
    return cmocka_run_group_tests_name("runtime", tests, NULL, NULL);
}
