/* Closed loop in simulation: the paper's two scenarios through the simulated HAL,
 * with ideal and encoder sensing, the estimator's value, tick rates, and faults. */
#include <math.h>
#include <string.h>
#include "fault_spec.h"
#include "support.h"
#include "scenario.h"

typedef struct {
    double max_err_from_05, sum_sq_from_1;
    long n_from_1;
    double sum_abs_e_theta; /* integral of |theta - theta_d|_1 over the run [rad s] */
} track_t;

static void on_row(void *user, const scenario_row_t *r)
{
    track_t *t = user;
    const rrr_telemetry_frame_t *f = r->frame;
    double e = hypot(r->q[6] - rr_to_double(f->x_d[0]), r->q[7] - rr_to_double(f->x_d[1]));
    for (int i = 0; i < 3; i++)
        t->sum_abs_e_theta += 1e-3 * fabs(r->q[i] - rr_to_double(f->theta_d[i]));
    if (r->t >= 0.5 - 1e-9)
        t->max_err_from_05 = fmax(t->max_err_from_05, e);
    if (r->t >= 1.0 - 1e-9) {
        t->sum_sq_from_1 += e * e;
        t->n_from_1++;
    }
}

static void run(scenario_config_t *c, scenario_result_t *res, track_t *tr)
{
    char err[256];
    if (tr)
        memset(tr, 0, sizeof *tr);
    scenario_hooks_t hooks = {tr ? on_row : NULL, NULL, tr};
    if (scenario_run(c, res, &hooks, err, sizeof err))
        fail_msg("%s", err);
}

static void test_pd_ideal(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_default(&c, SCEN_PD);
    c.hal.ideal_sensors = 1;
    scenario_result_t r;
    run(&c, &r, NULL);
    print_message("pd ideal: settle %.3f s, final %.3g mm / %.3g rad, estimator %.3f s, peak %.2f V\n", r.settle_time,
                  1e3 * r.final_pos_err, r.final_phi_err, r.est_conv_time, r.peak_u);
    assert_int_equal(r.fault, RRR_OK);
    assert_true(r.settle_time >= 0 && r.settle_time <= 2.5); /* within 1 mm and 1e-3 rad and stays */
    assert_true(r.est_conv_time >= 0 && r.est_conv_time <= 0.5);
    assert_true(r.final_pos_err < 1e-6);
}

static void test_pid_ideal(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_default(&c, SCEN_PID);
    c.hal.ideal_sensors = 1;
    scenario_result_t r;
    track_t t;
    run(&c, &r, &t);
    double rms = sqrt(t.sum_sq_from_1 / (double)t.n_from_1);
    print_message("pid ideal: max error after 0.5 s %.3g mm, RMS [1, 5] s %.3g mm, estimator %.3f s\n",
                  1e3 * t.max_err_from_05, 1e3 * rms, r.est_conv_time);
    assert_int_equal(r.fault, RRR_OK);
    assert_true(t.max_err_from_05 < 1e-3);
    assert_true(rms < 0.5e-3);
    assert_true(r.est_conv_time >= 0 && r.est_conv_time <= 0.5);
}

/* Encoder sensing (100,000 counts per joint revolution, velocity from the tracking
 * loop). One count is 6.3e-5 rad; through the legs (about 0.6 m) that is ~0.04 mm
 * at the platform, so the PD must end within 0.05 mm; the circle's RMS within 0.5 mm. */
static void test_encoder_sensing(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r;
    track_t t;
    scenario_default(&c, SCEN_PD);
    run(&c, &r, NULL);
    print_message("pd encoder: settle %.3f s, final %.3g mm / %.3g rad, estimator error %.3g\n", r.settle_time,
                  1e3 * r.final_pos_err, r.final_phi_err, r.est_err_final);
    assert_int_equal(r.fault, RRR_OK);
    assert_true(r.settle_time >= 0 && r.settle_time <= 2.5);
    assert_true(r.final_pos_err < 0.05e-3);
    assert_true(r.final_phi_err < 1e-3);
    assert_true(r.est_err_final < 1e-3); /* the y that the quantised theta allows */
    scenario_default(&c, SCEN_PID);
    run(&c, &r, &t);
    double rms = sqrt(t.sum_sq_from_1 / (double)t.n_from_1);
    print_message("pid encoder: max error after 0.5 s %.3g mm, RMS [1, 5] s %.3g mm\n", 1e3 * t.max_err_from_05, 1e3 * rms);
    assert_int_equal(r.fault, RRR_OK);
    assert_true(rms < 0.5e-3);
    assert_true(t.max_err_from_05 < 2e-3);
}

/* The estimate beats no estimator: y frozen at its initial guess makes the circle worse. */
static void test_estimator_beats_frozen(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r;
    track_t t;
    double rms[2], maxe[2], iae[2];
    for (int frozen = 0; frozen < 2; frozen++) {
        scenario_default(&c, SCEN_PID);
        c.hal.ideal_sensors = 1;
        c.rt.residual_max = RR(1e3); /* let the frozen run go on instead of tripping */
        c.rt.track_err_max = RR(10.0);
        if (frozen)
            c.rt.est.method = RRR_EST_FROZEN;
        run(&c, &r, &t);
        rms[frozen] = sqrt(t.sum_sq_from_1 / (double)t.n_from_1);
        maxe[frozen] = t.max_err_from_05;
        iae[frozen] = t.sum_abs_e_theta;
    }
    print_message("circle, estimator vs y frozen: RMS [1, 5] s %.4g vs %.4g mm (x%.3f); max after 0.5 s %.4g vs %.4g mm "
                  "(x%.3f); integral |e_theta| %.4g vs %.4g mrad s (x%.3f)\n",
                  1e3 * rms[0], 1e3 * rms[1], rms[1] / rms[0], 1e3 * maxe[0], 1e3 * maxe[1], maxe[1] / maxe[0],
                  1e3 * iae[0], 1e3 * iae[1], iae[1] / iae[0]);
    assert_true(rms[1] > rms[0]);
    assert_true(maxe[1] > 1.1 * maxe[0]);
    /* the joint-space error is the same to 3 digits: the paper's high PID gains absorb the
     * model error, and what the estimate buys shows in the platform's peak error */
}

static void test_newton_estimator(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r[2];
    for (int k = 0; k < 2; k++) {
        scenario_default(&c, SCEN_PID);
        c.hal.ideal_sensors = 1;
        c.rt.est.method = k ? RRR_EST_NEWTON : RRR_EST_EULER;
        run(&c, &r[k], NULL);
        assert_int_equal(r[k].fault, RRR_OK);
    }
    print_message("residual on the circle: euler %.3g m, newton %.3g m; convergence %.3f s vs %.3f s\n",
                  r[0].residual_max_after, r[1].residual_max_after, r[0].est_conv_time, r[1].est_conv_time);
#if defined(RRR_REAL_FIXED)
    /* in Q12.19 both sit on the format's floor: phi is six terms rounded to the step, and
     * |phi|_inf settles within 8 steps (1.5e-5 m) whichever the discretisation */
    assert_true(r[0].residual_max_after <= STEPS(8) && r[1].residual_max_after <= STEPS(8));
    assert_true(r[1].est_conv_time < r[0].est_conv_time);
#else
    assert_true(r[1].residual_max_after < r[0].residual_max_after);
    assert_true(r[1].est_conv_time <= r[0].est_conv_time);
#endif
}

static void test_tick_rates(void **st)
{
    (void)st;
#if defined(RRR_REAL_FIXED)
    const double rates[] = {500, 2000, 4000}; /* RRR_TICK_HZ_MAX is 4 kHz in Q12.19 */
#else
    const double rates[] = {500, 5000, 20000};
#endif
    for (unsigned k = 0; k < 3; k++) {
        scenario_config_t c;
        scenario_result_t r;
        scenario_default(&c, SCEN_PD);
        c.hal.ideal_sensors = 1;
        c.rt.tick_hz = rr_from_double(rates[k]);
        c.hal.plant_step = rates[k] > 10000 || rates[k] == 4000 ? 5e-5 : 1e-4; /* a divisor of the period */
        if (rates[k] > 10000)
            c.duration = 1.5;
        run(&c, &r, NULL);
        print_message("pd at %g Hz: settle %.3f s, final %.3g mm\n", rates[k], r.settle_time, 1e3 * r.final_pos_err);
        assert_int_equal(r.fault, RRR_OK);
        assert_true(r.settle_time >= 0 && r.settle_time <= 1.5);
        assert_int_equal(r.ticks, (uint32_t)lround(c.duration * rates[k]) + 1);
    }
}

/* Every estimator gain the rate check accepts (K h < 2) starts without a false trip, both laws,
 * ideal and encoder sensing, from the scenario's initial estimation error: the estimate's
 * correction -Phi_y^-1 K phi moves the estimate, not the robot, and the dynamics (the PID's
 * and the drive observer's) take the velocity from thetadot alone (estimator.h, ydot_kin).
 * Before, K h >= 0.8 (PID, ideal) tripped "joint does not move as its drive makes it" in 2 ms:
 * K times a 5 mm error is metres per second of velocity the robot does not have. */
static void test_estimator_gain_range(void **st)
{
    (void)st;
#if defined(RRR_REAL_FIXED)
    const double rates[] = {500, 1000, 4000};
#else
    const double rates[] = {500, 1000, 5000, 20000};
#endif
    const double kh[] = {0.3, 0.8, 1.2, 1.9};
    int runs = 0;
    for (unsigned ri = 0; ri < sizeof rates / sizeof rates[0]; ri++)
        for (unsigned ki = 0; ki < 4; ki++)
            for (int law = 0; law < 2; law++)
                for (int ideal = 0; ideal < 2; ideal++) {
                    const double K = kh[ki] * rates[ri];
#if defined(RRR_REAL_FIXED)
                    if (K > 2000.0) /* Q12.19 holds K h phi, not K beyond a few thousand */
                        continue;
#endif
                    scenario_config_t c;
                    scenario_result_t r;
                    scenario_default(&c, law ? SCEN_PID : SCEN_PD);
                    c.hal.ideal_sensors = ideal;
                    c.rt.tick_hz = rr_from_double(rates[ri]);
                    c.hal.plant_step = rates[ri] > 10000 || rates[ri] == 4000 ? 5e-5 : 1e-4;
                    for (int k = 0; k < RRR_NY; k++)
                        c.rt.est.K[k] = rr_from_double(K);
                    c.duration = 0.3;
                    run(&c, &r, NULL);
                    if (r.fault != RRR_OK)
                        fail_msg("%s %s at %g Hz, K %g (K h %.2f): %s at %.4f s", law ? "pid" : "pd",
                                 ideal ? "ideal" : "encoder", rates[ri], K, kh[ki], rrr_strerror(r.fault),
                                 r.fault_time);
                    runs++;
                }
    print_message("estimator K h from 0.3 to 1.9: %d runs, no fault\n", runs);
}

/* The fault matrix: every fault the simulated HAL can inject, in both laws. Each is
 * detected within its stated bound, the outputs are off from then on, telemetry says
 * which fault, and the telemetry has no gap. */
typedef struct {
    uint32_t last_seq, gaps, frames;
    double first_fault_t;
    int fault_seen;
    double u_after_max; /* |u| applied by the plant after the fault's tick */
} watch_t;

static void watch_row(void *user, const scenario_row_t *r)
{
    watch_t *w = user;
    const rrr_telemetry_frame_t *f = r->frame;
    if (w->frames++ > 0 && f->seq != w->last_seq + 1)
        w->gaps++;
    w->last_seq = f->seq;
    if (f->fault && !w->fault_seen) {
        w->fault_seen = f->fault;
        w->first_fault_t = r->t;
    } else if (w->fault_seen) {
        for (int i = 0; i < 3; i++)
            w->u_after_max = fmax(w->u_after_max, fabs(r->u[i]));
    }
}

static void matrix_case2(scenario_kind_t kind, const char *spec, rrr_err_t want, rrr_err_t alt, double t_inj,
                         double bound)
{
    scenario_config_t c;
    scenario_result_t r;
    scenario_default(&c, kind);
    c.duration = 3.0;
    char err[200];
    assert_int_equal(fault_spec_parse(&c.hal, spec, err, sizeof err), 0);
    watch_t w;
    memset(&w, 0, sizeof w);
    scenario_hooks_t hooks = {watch_row, NULL, &w};
    if (scenario_run(&c, &r, &hooks, err, sizeof err))
        fail_msg("%s", err);
    print_message("%-3s %-26s -> %-42s latency %5.0f ticks (bound %4.0f), |u| after %.1f V, gaps %u\n",
                  kind == SCEN_PD ? "pd" : "pid", spec, rrr_strerror(r.fault), (r.fault_time - t_inj) * 1000,
                  bound * 1000, w.u_after_max, w.gaps);
    assert_true(r.fault == want || r.fault == alt);
    assert_true(r.fault_time >= t_inj - 1e-9 && r.fault_time <= t_inj + bound + 1e-9);
    assert_int_equal(w.fault_seen, r.fault); /* telemetry reports it */
    assert_true(w.u_after_max == 0.0);    /* the safe state from the next tick on */
    assert_int_equal(w.gaps, 0);          /* and the record has no gap */
    assert_int_equal(w.frames + r.ticks_skipped, r.ticks); /* one frame a tick run; skipped ones are counted */
}

static void matrix_case(scenario_kind_t kind, const char *spec, rrr_err_t want, double t_inj, double bound)
{
    matrix_case2(kind, spec, want, want, t_inj, bound);
}

static void test_fault_matrix(void **st)
{
    (void)st;
    const scenario_kind_t laws[2] = {SCEN_PD, SCEN_PID};
    for (int l = 0; l < 2; l++) {
        const scenario_kind_t k = laws[l];
        matrix_case(k, "encoder-glitch=5000:2@0.3", RRR_E_ENCODER, 0.3, 0.0);  /* a jump: the same tick */
        /* a slip far below what the joint could move in a tick (955 counts), beyond what the
         * drive can accelerate it (28 counts at 1 kHz): the same tick */
        matrix_case(k, "encoder-glitch=60:1@0.37", RRR_E_ENCODER, 0.37, 0.0);
        matrix_case(k, "encoder-glitch=-600:3@1.13", RRR_E_ENCODER, 1.13, 0.0);
        matrix_case(k, "encoder-noise=2000:3@0.3", RRR_E_ENCODER, 0.3, 0.005); /* implausible steps */
        /* a frozen counter while its joint moves: the drive residual, or stale after 0.1 s */
        matrix_case2(k, "encoder-stuck:1@0.2", RRR_E_DRIVE_RESIDUAL, RRR_E_ENCODER, 0.2, 0.101);
        matrix_case(k, "sink-fail:2@0.1", RRR_E_HAL, 0.1, 0.0);                 /* the write fails */
        matrix_case(k, "overrun=3:1@0.25", RRR_E_OVERRUN, 0.25, 0.0);           /* a late tick */
    }
    /* a disconnected motor: with no current sensing it shows by its symptoms: the drive residual
     * (the joint does not accelerate as its voltage should make it), within 0.15 s here */
    matrix_case(SCEN_PD, "motor-open:1@0.2", RRR_E_DRIVE_RESIDUAL, 0.2, 0.15);
    matrix_case(SCEN_PID, "motor-open:1@0.2", RRR_E_DRIVE_RESIDUAL, 0.2, 0.15);
    matrix_case(SCEN_PD, "motor-open:3@0.4", RRR_E_DRIVE_RESIDUAL, 0.4, 0.15);
}

/* The tracking hold judges a joint that does not follow, not a slow one: an overdamped PD
 * (Kp 300, Kd 200, a time constant of about 0.7 s) keeps its error above 0.05 rad for over 1 s
 * while it converges, and must not trip (it did until the hold restarted on each halving of the
 * error); with the drive residual off, a motor open from the start, whose joint's error does not
 * halve, still trips it after the hold time. */
static void test_tracking_hold(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r;
    scenario_default(&c, SCEN_PD);
    c.duration = 4.0;
    for (int i = 0; i < 3; i++) {
        c.rt.pd.Kp[i] = RR(300.0);
        c.rt.pd.Kd[i] = RR(200.0);
    }
    run(&c, &r, NULL);
    print_message("overdamped pd: %s, settle %.3f s\n", rrr_strerror(r.fault), r.settle_time);
    assert_int_equal(r.fault, RRR_OK);
    assert_true(r.settle_time > 1.5); /* slow indeed: the error was above 0.05 rad past 1 s */
    scenario_default(&c, SCEN_PD);
    c.duration = 3.0;
    c.rt.dobs.d_max = c.rt.dobs.slow_max = c.rt.dobs.long_max = RR(0.0); /* the residual off */
    char err[200];
    assert_int_equal(fault_spec_parse(&c.hal, "motor-open:1@0", err, sizeof err), 0);
    run(&c, &r, NULL);
    print_message("open motor, no residual: %s at %.3f s\n", rrr_strerror(r.fault), r.fault_time);
    assert_int_equal(r.fault, RRR_E_TRACKING);
    assert_true(r.fault_time > 0.99 && r.fault_time < 1.05);
}

/* Small encoder noise is not a fault: the loop tolerates it. */
static void test_small_noise_tolerated(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r;
    scenario_default(&c, SCEN_PD);
    char err[200];
    assert_int_equal(fault_spec_parse(&c.hal, "encoder-noise=3:2@0.3", err, sizeof err), 0);
    run(&c, &r, NULL);
    print_message("pd with 3-count noise on joint 2: final %.3g mm, fault %s\n", 1e3 * r.final_pos_err,
                  rrr_strerror(r.fault));
    assert_int_equal(r.fault, RRR_OK);
    assert_true(r.final_pos_err < 0.5e-3);
}

/* A step whose joints carry the platform to another solution of the target's joint angles
 * (the PD to (0.36, 0.38, 3.0) from the paper's start): refused before anything moves; and if
 * such a motion were running anyway (the trajectory swapped in behind the check's back), the
 * tick's branch check faults once the joints are near their targets. */
typedef struct {
    int tried, phase;
    rrr_err_t clear, arm, step;
    rrr_err_t corrupt_fault, reclear, corrupt_fault2, reclear_no_good; /* the estimate moved off */
    double restored_err;      /* |re-established pose - last healthy estimate| [m] */
    double first_fault_t;     /* [s] */
    rrr_err_t first_fault;
    real_t yg[RRR_NY];
} after_fault_t;

/* The other working mode's solution of the present joint angles (near (0.36, 0.38, 3.0)). */
static void other_mode(const rrr_runtime_t *rt, real_t y[RRR_NY])
{
    rrr_model_t other = *rt->m;
    other.det_sign = -other.det_sign;
    const real_t xb[3] = {RR(0.36), RR(0.38), RR(3.0)};
    rrr_ik_t ik;
    assert_int_equal(rrr_kin_ik(&other, xb, NULL, NULL, &ik), RRR_OK);
    for (int i = 0; i < 3; i++)
        y[i] = ik.beta[i], y[3 + i] = xb[i];
    assert_int_equal(rrr_kin_fk(&other, rt->theta, y, RR(1e-5), 30), RRR_OK);
}

static void swap_in_bad_step(void *user, rrr_runtime_t *rt, double t)
{
    after_fault_t *a = user;
    if (rt->safety.mode == RRR_MODE_FAULT && !a->tried) { /* CLEAR and ARM while on the other branch */
        rrr_cmd_t c;
        memset(&c, 0, sizeof c);
        a->first_fault = rt->safety.fault;
        a->first_fault_t = t;
        c.type = RRR_CMD_CLEAR;
        a->clear = rrr_runtime_command(rt, &c);
        c.type = RRR_CMD_ARM;
        a->arm = rrr_runtime_command(rt, &c);
        c.type = RRR_CMD_SETPOINT; /* the same step again, from where the platform now is */
        c.pose[0] = RR(0.36), c.pose[1] = RR(0.38), c.pose[2] = RR(3.0);
        a->step = rrr_runtime_command(rt, &c);
        a->tried = 1;
        a->phase = 1;
        return;
    }
    rrr_cmd_t c;
    memset(&c, 0, sizeof c);
    if (a->phase == 1 && t > 2.5) { /* holding: the estimate jumps to the other working mode */
        for (int k = 0; k < RRR_NY; k++)
            a->yg[k] = rt->est.yhat[k];
        other_mode(rt, rt->est.yhat);
        a->phase = 2;
    } else if (a->phase == 2) { /* faulted at once; a CLEAR re-establishes it from the FK */
        a->corrupt_fault = rt->safety.fault;
        c.type = RRR_CMD_CLEAR;
        a->reclear = rrr_runtime_command(rt, &c);
        a->restored_err = hypot(rr_to_double(rt->est.yhat[3]) - rr_to_double(a->yg[3]),
                                rr_to_double(rt->est.yhat[4]) - rr_to_double(a->yg[4]));
        c.type = RRR_CMD_ARM;
        assert_int_equal(rrr_runtime_command(rt, &c), RRR_OK);
        other_mode(rt, rt->est.yhat); /* again, with no healthy estimate to start the FK from */
        rt->good_valid = 0;
        a->phase = 3;
    } else if (a->phase == 3) {
        a->corrupt_fault2 = rt->safety.fault;
        c.type = RRR_CMD_CLEAR;
        a->reclear_no_good = rrr_runtime_command(rt, &c);
        a->phase = 4;
    }
    if (t == 0.0) { /* a step to the other working mode, set behind the checks' back */
        rrr_traj_spec_t s = rt->traj.spec;
        s.x1[0] = RR(0.36), s.x1[1] = RR(0.38), s.x1[2] = RR(3.0);
        rrr_model_t other = *rt->m;
        other.det_sign = -other.det_sign; /* rrr_kin_ik refuses it on the robot's own model */
        assert_int_equal(rrr_traj_set(&rt->traj, &other, &s), RRR_OK);
    }
}

static void test_other_branch(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t r;
    scenario_default(&c, SCEN_PD);
    c.traj.x1[0] = RR(0.36), c.traj.x1[1] = RR(0.38), c.traj.x1[2] = RR(3.0);
    char err[200];
    assert_int_not_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
    print_message("pd to (0.36, 0.38, 3.0): %s\n", err);
    assert_non_null(strstr(err, "another solution"));
    scenario_default(&c, SCEN_PD);
    after_fault_t a;
    memset(&a, 0, sizeof a);
    c.duration = 3.0;
    scenario_hooks_t hooks = {NULL, swap_in_bad_step, &a};
    assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
    print_message("the same step run anyway: %s at t = %.3f s (last fault value %.3g); then CLEAR: %s, ARM: %s, the step "
                  "again: %s\n", rrr_strerror(a.first_fault), a.first_fault_t, r.fault_value,
                  rrr_strerror(a.clear), rrr_strerror(a.arm), rrr_strerror(a.step));
    assert_true(a.tried);                     /* it faulted (the hook saw FAULT)... */
    assert_int_equal(a.first_fault, RRR_E_BRANCH);
    assert_int_equal(a.clear, RRR_OK);        /* the estimate is right (the platform is where it says) */
    assert_int_equal(a.arm, RRR_OK);          /* holding where it is is safe */
    assert_int_equal(a.step, RRR_E_BRANCH);   /* ...and the step is refused from there too */
    print_message("estimate moved to the other working mode: %s; CLEAR: %s (re-established %.3g mm from the "
                  "last healthy estimate); again without one: %s, CLEAR: %s\n", rrr_strerror(a.corrupt_fault),
                  rrr_strerror(a.reclear), 1e3 * a.restored_err, rrr_strerror(a.corrupt_fault2),
                  rrr_strerror(a.reclear_no_good));
    assert_int_equal(a.phase, 4);
    assert_int_equal(a.corrupt_fault, RRR_E_BRANCH);
    assert_int_equal(a.reclear, RRR_OK);
    assert_true(a.restored_err < TOL3(1e-4, 1e-4, 2e-4));
    assert_int_equal(a.corrupt_fault2, RRR_E_BRANCH);
    assert_int_equal(a.reclear_no_good, RRR_E_BRANCH); /* refused, and why */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pd_ideal),
        cmocka_unit_test(test_pid_ideal),
        cmocka_unit_test(test_encoder_sensing),
        cmocka_unit_test(test_estimator_beats_frozen),
        cmocka_unit_test(test_newton_estimator),
        cmocka_unit_test(test_tick_rates),
        cmocka_unit_test(test_estimator_gain_range),
        cmocka_unit_test(test_fault_matrix),
        cmocka_unit_test(test_small_noise_tolerated),
        cmocka_unit_test(test_tracking_hold),
        cmocka_unit_test(test_other_branch),
    };
    return cmocka_run_group_tests_name("closed_loop", tests, NULL, NULL);
}
