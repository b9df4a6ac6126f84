/* Closed loop in simulation: the paper's two scenarios through the simulated HAL,
 * with ideal and encoder sensing, the estimator's value, tick rates, and faults. */
#include <math.h>
#include <string.h>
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
    double e = hypot(r->q[6] - (double)f->x_d[0], r->q[7] - (double)f->x_d[1]);
    for (int i = 0; i < 3; i++)
        t->sum_abs_e_theta += 1e-3 * fabs(r->q[i] - (double)f->theta_d[i]);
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
    assert_true(r[1].residual_max_after < r[0].residual_max_after);
    assert_true(r[1].est_conv_time <= r[0].est_conv_time);
}

static void test_tick_rates(void **st)
{
    (void)st;
    const double rates[] = {500, 5000, 20000};
    for (unsigned k = 0; k < 3; k++) {
        scenario_config_t c;
        scenario_result_t r;
        scenario_default(&c, SCEN_PD);
        c.hal.ideal_sensors = 1;
        c.rt.tick_hz = (real_t)rates[k];
        c.hal.plant_step = rates[k] > 10000 ? 5e-5 : 1e-4;
        if (rates[k] > 10000)
            c.duration = 1.5;
        run(&c, &r, NULL);
        print_message("pd at %g Hz: settle %.3f s, final %.3g mm\n", rates[k], r.settle_time, 1e3 * r.final_pos_err);
        assert_int_equal(r.fault, RRR_OK);
        assert_true(r.settle_time >= 0 && r.settle_time <= 1.5);
        assert_int_equal(r.ticks, (uint32_t)lround(c.duration * rates[k]) + 1);
    }
}

/* A fault injected in the simulated HAL trips the runtime's fault with the outputs off. */
static void check_injected(const char *spec, scenario_kind_t kind, rrr_err_t want, double t_inj, double max_latency)
{
    scenario_config_t c;
    scenario_result_t r;
    scenario_default(&c, kind);
    c.duration = 1.0;
    char err[200];
    assert_int_equal(sim_hal_parse_fault(&c.hal, spec, err, sizeof err), 0);
    run(&c, &r, NULL);
    print_message("%-24s -> %s at %.3f s (latency %.0f ticks)\n", spec, rrr_strerror(r.fault), r.fault_time,
                  (r.fault_time - t_inj) * 1000);
    assert_int_equal(r.fault, want);
    assert_true(r.fault_time >= t_inj - 1e-9 && r.fault_time <= t_inj + max_latency + 1e-9);
}

static void test_injected_faults(void **st)
{
    (void)st;
    check_injected("encoder-glitch=5000:1@0.2", SCEN_PD, RRR_E_ENCODER, 0.2, 0.0);
    check_injected("encoder-glitch=-5000:3@0.3", SCEN_PID, RRR_E_ENCODER, 0.3, 0.0);
    check_injected("overrun=3:1@0.25", SCEN_PD, RRR_E_OVERRUN, 0.25, 0.0);
    check_injected("sink-fail:2@0.1", SCEN_PID, RRR_E_HAL, 0.1, 0.0);
    /* a counter frozen while its motor is driven (|u| >= 5 V): stale after 100 ticks */
    check_injected("encoder-stuck:1@0.0", SCEN_PD, RRR_E_ENCODER, 0.0, 0.101);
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
        cmocka_unit_test(test_injected_faults),
    };
    return cmocka_run_group_tests_name("closed_loop", tests, NULL, NULL);
}
