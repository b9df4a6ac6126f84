/* sim_hal: encoder quantisation and wrap, the voltage sink, the clock and
 * watchdog, and every fault injection. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "support.h"
#include "fault_spec.h"
#include "sim_hal.h"

static sim_hal_t S;

static rrr_hal_t setup(sim_hal_config_t *cfg, const double thd[3])
{
    plant_params_t p;
    plant_params_paper(&p);
    double q[9], qd[9] = {0};
    const double x0[3] = {0.36, 0.38, 0.2};
    assert_int_equal(plant_ik(&p, x0, q), 0);
    if (thd)
        assert_int_equal(plant_consistent_velocity(&p, q, thd, qd), 0);
    assert_int_equal(sim_hal_init(&S, cfg, &p, q, qd), 0);
    return sim_hal_bind(&S);
}

static void tick(rrr_hal_t *h, const real_t u[3])
{
    h->watchdog_kick(h->ctx);
    if (u)
        h->write_voltages(h->ctx, u);
    assert_true(h->wait_tick(h->ctx) >= 0);
}

static void test_quantisation(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    const double thd[3] = {0.3, -0.2, 0.25};
    rrr_hal_t h = setup(&c, thd);
    const double rpc = 2 * M_PI / 100000;
    for (int k = 0; k < 200; k++) {
        hal_joints_t j;
        assert_int_equal(h.read_joints(h.ctx, &j), 0);
        assert_int_equal(j.has_velocity, 0);
        assert_near(j.rad_per_count, rpc, 1e-12);
        for (int i = 0; i < 3; i++) {
            double err = plant_q(&S.plant)[i] - (double)j.theta[i];
            assert_true(fabs(err) <= rpc / 2 + TOL(1e-9, 1e-5)); /* within half a count */
            double n = (double)j.theta[i] / rpc - 0.5;
            assert_near(n, round(n), TOL(1e-6, 2e-1)); /* the middle of a whole count */
        }
        tick(&h, NULL);
    }
}

static void test_ideal_sensors(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    c.ideal_sensors = 1;
    const double thd[3] = {0.3, -0.2, 0.25};
    rrr_hal_t h = setup(&c, thd);
    tick(&h, NULL);
    hal_joints_t j;
    h.read_joints(h.ctx, &j);
    assert_int_equal(j.has_velocity, 1);
    for (int i = 0; i < 3; i++) {
        assert_near(j.theta[i], plant_q(&S.plant)[i], TOL(1e-15, 1e-6));
        assert_near(j.thetadot[i], plant_qdot(&S.plant)[i], TOL(1e-15, 1e-6));
    }
}

static void test_counter_wrap(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    const double thd[3] = {0.5, 0.5, 0.5};  /* about 8 counts per tick upwards on joint 1 */
    c.count_offset[0] = INT32_MAX - 400000; /* theta1 ~ 2.15 rad is ~34,000 counts: wraps soon */
    c.count_offset[0] += 400000 - 34300;
    rrr_hal_t h = setup(&c, thd);
    int wrapped = 0;
    int32_t prev = 0;
    for (int k = 0; k < 400; k++) {
        hal_joints_t j;
        h.read_joints(h.ctx, &j);
        if (k > 0 && j.counts[0] < prev)
            wrapped = 1;
        prev = j.counts[0];
        assert_true(fabs(plant_q(&S.plant)[0] - (double)j.theta[0]) <= M_PI / 100000 + TOL(1e-9, 1e-5));
        tick(&h, NULL);
    }
    assert_true(wrapped); /* the raw counter did wrap, and theta stayed continuous */
}

static void test_sink_saturation_and_nan(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    rrr_hal_t h = setup(&c, NULL);
    const real_t ok[3] = {RR(10.0), RR(-5.0), RR(0.0)}, big[3] = {RR(60.0), RR(-70.0), RR(1.0)};
    assert_int_equal(h.write_voltages(h.ctx, ok), 0);
    assert_near(S.u_applied[0], 10.0, 1e-12);
    assert_int_equal(h.write_voltages(h.ctx, big), 1);
    assert_near(S.u_applied[0], 48.0, 1e-12);
    assert_near(S.u_applied[1], -48.0, 1e-12);
    assert_near(S.u_applied[2], 1.0, 1e-12);
    const real_t bad[3] = {rr_from_double(NAN), RR(1.0), RR(1.0)};
    assert_int_equal(h.write_voltages(h.ctx, bad), -1);
    for (int i = 0; i < 3; i++)
        assert_true(S.u_applied[i] == 0.0);
    h.write_voltages(h.ctx, ok);
    h.disable_outputs(h.ctx);
    for (int i = 0; i < 3; i++)
        assert_true(S.u_applied[i] == 0.0);
}

static void test_clock_and_watchdog(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    c.watchdog_ticks = 3;
    rrr_hal_t h = setup(&c, NULL);
    const real_t u[3] = {RR(5.0), RR(5.0), RR(5.0)};
    for (int k = 0; k < 10; k++)
        tick(&h, u);
    assert_near(sim_hal_time(&S), 0.010, 1e-15);
    assert_int_equal(S.watchdog_tripped, 0);
    /* the loop stops kicking: after 3 ticks the outputs go off by themselves */
    h.write_voltages(h.ctx, u);
    h.watchdog_kick(h.ctx); /* the last kick */
    for (int k = 0; k < 3; k++) {
        h.wait_tick(h.ctx);
        assert_true(S.u_applied[0] == 5.0);
    }
    h.wait_tick(h.ctx);
    assert_int_equal(S.watchdog_tripped, 1);
    assert_true(S.u_applied[0] == 0.0);
    /* latched: the loop is told, and the outputs stay off until it puts them in the safe state */
    assert_int_equal(h.write_voltages(h.ctx, u), HAL_E_WATCHDOG);
    assert_true(S.u_applied[0] == 0.0);
    h.disable_outputs(h.ctx);
    assert_int_equal(h.write_voltages(h.ctx, u), 0);
    assert_true(S.u_applied[0] == 5.0);
}

static void add(sim_hal_config_t *c, const char *spec)
{
    char err[200];
    if (fault_spec_parse(c, spec, err, sizeof err))
        fail_msg("%s", err);
}

static void test_fault_encoder_stuck(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    add(&c, "encoder-stuck:1@0.01");
    const double thd[3] = {0.5, 0.5, 0.5};
    rrr_hal_t h = setup(&c, thd);
    int32_t at_stick = 0;
    for (int k = 0; k <= 30; k++) {
        hal_joints_t j;
        h.read_joints(h.ctx, &j);
        if (k == 9)
            at_stick = j.counts[0];
        if (k >= 10) {
            assert_int_equal(j.counts[0], at_stick); /* frozen */
            assert_int_not_equal(j.counts[1], 0);
        }
        tick(&h, NULL);
    }
    hal_joints_t j;
    h.read_joints(h.ctx, &j);
    assert_true(fabs(plant_q(&S.plant)[0] - (double)j.theta[0]) > 1e-3); /* the joint kept moving */
}

static void test_fault_encoder_glitch(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    add(&c, "encoder-glitch=500:2@0.005");
    rrr_hal_t h = setup(&c, NULL);
    hal_joints_t j;
    int32_t before = 0;
    for (int k = 0; k < 10; k++) {
        h.read_joints(h.ctx, &j);
        if (k == 4)
            before = j.counts[1];
        if (k == 5)
            assert_int_equal(j.counts[1] - before, 500);
        if (k > 5)
            assert_int_equal(j.counts[1] - before, 500); /* once, and it stays */
        tick(&h, NULL);
    }
}

static void test_fault_encoder_noise(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    add(&c, "encoder-noise=3:3@0");
    rrr_hal_t h = setup(&c, NULL);
    hal_joints_t j;
    h.read_joints(h.ctx, &j);
    const int32_t c0 = (int32_t)floor(plant_q(&S.plant)[2] * 100000 / (2 * M_PI));
    double s = 0, s2 = 0;
    const int n = 4000;
    for (int k = 0; k < n; k++) {
        h.read_joints(h.ctx, &j);
        double d = (double)(j.counts[2] - c0);
        s += d;
        s2 += d * d;
        assert_int_equal(j.counts[0], (int32_t)floor(plant_q(&S.plant)[0] * 100000 / (2 * M_PI))); /* others clean */
    }
    double mean = s / n, sd = sqrt(s2 / n - mean * mean);
    print_message("noise: mean %.3f counts, sd %.3f counts (configured 3)\n", mean, sd);
    assert_true(fabs(mean) < 0.3);
    assert_true(sd > 2.7 && sd < 3.3);
    /* reproducible: the same seed gives the same readings */
    int32_t first[5], again[5];
    for (int pass = 0; pass < 2; pass++) {
        sim_hal_config_t c2;
        sim_hal_default_config(&c2);
        add(&c2, "encoder-noise=3:3@0");
        rrr_hal_t h2 = setup(&c2, NULL);
        for (int k = 0; k < 5; k++) {
            h2.read_joints(h2.ctx, &j);
            (pass ? again : first)[k] = j.counts[2];
        }
    }
    assert_memory_equal(first, again, sizeof first);
}

static void test_fault_motor_open(void **st)
{
    (void)st;
    const real_t u[3] = {RR(10.0), RR(0.0), RR(0.0)};
    double moved[2];
    for (int pass = 0; pass < 2; pass++) {
        sim_hal_config_t c;
        sim_hal_default_config(&c);
        if (pass)
            add(&c, "motor-open:1@0");
        rrr_hal_t h = setup(&c, NULL);
        double q0 = plant_q(&S.plant)[0];
        for (int k = 0; k < 20; k++)
            tick(&h, u);
        moved[pass] = fabs(plant_q(&S.plant)[0] - q0);
    }
    assert_true(moved[0] > 1e-3);
    assert_true(moved[1] < 1e-12);
}

static void test_fault_sink_fail(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    add(&c, "sink-fail:2@0.003");
    rrr_hal_t h = setup(&c, NULL);
    const real_t u[3] = {RR(1.0), RR(1.0), RR(1.0)};
    for (int k = 0; k < 6; k++) {
        int rc = h.write_voltages(h.ctx, u);
        assert_int_equal(rc, k < 3 ? 0 : -1);
        if (k >= 3)
            assert_true(S.u_applied[1] == 0.0);
        h.watchdog_kick(h.ctx);
        h.wait_tick(h.ctx);
    }
}

static void test_fault_overrun(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    add(&c, "overrun=5:1@0.002");
    rrr_hal_t h = setup(&c, NULL);
    for (int k = 0; k < 5; k++) {
        hal_joints_t j;
        uint64_t t0 = h.time_ns(h.ctx);
        h.read_joints(h.ctx, &j);
        uint64_t dt = h.time_ns(h.ctx) - t0;
        int missed = h.wait_tick(h.ctx);
        h.watchdog_kick(h.ctx);
        if (k == 2) {
            assert_true(dt >= 5000000u);
            assert_int_equal(missed, 5);
        } else {
            assert_true(dt < 5000000u);
            assert_int_equal(missed, 0);
        }
    }
}

/* Paced: a stall of the loop (30 ms here, as if the process had been stopped) is the host's time,
 * not the robot's: no boundary reported missed, the plant one tick on, the stall measured, and
 * the schedule moved on by it (the next ticks are not a burst of catch-up). */
static void test_paced_stall_stops_simulated_time(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    c.realtime = 1;
    rrr_hal_t h = setup(&c, NULL);
    struct timespec after_stall = {0, 0}, end = {0, 0};
    for (int k = 0; k < 20; k++) {
        if (k == 10) {
            const struct timespec ts = {0, 30000000};
            nanosleep(&ts, NULL);
        }
        h.watchdog_kick(h.ctx);
        assert_int_equal(h.wait_tick(h.ctx), 0);
        assert_near(sim_hal_time(&S), (k + 1) * 1e-3, 1e-12);
        if (k == 10)
            clock_gettime(CLOCK_MONOTONIC, &after_stall);
    }
    clock_gettime(CLOCK_MONOTONIC, &end);
    assert_true(S.stalls >= 1);
    assert_true(S.stall_max_ns >= 29000000u && S.stall_total_ns >= S.stall_max_ns);
    assert_false(S.watchdog_tripped);
    uint32_t n = 0, late = 0;
    for (int b = 0; b < SIM_LATE_BINS; b++) {
        n += S.late_hist[b];
        if (b > 0 && sim_hal_late_edges_us[b - 1] >= 2e4) /* the bins from 20 ms on */
            late += S.late_hist[b];
    }
    assert_int_equal(n, 20);
    assert_true(late >= 1);
    /* the nine ticks after the stall took their own time: the schedule moved on, no burst of
     * catch-up (a lower bound only: a busy host makes them longer) */
    const double dt = (double)(end.tv_sec - after_stall.tv_sec) + 1e-9 * (double)(end.tv_nsec - after_stall.tv_nsec);
    assert_true(dt >= 8.5e-3);
    char text[512];
    sim_hal_format_late_hist(S.late_hist, text, sizeof text);
    assert_non_null(strstr(text, " ms "));
}

static void test_fault_parse(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    char err[200];
    assert_int_equal(fault_spec_parse(&c, "encoder-stuck:1@0.5", err, sizeof err), 0);
    assert_int_equal(fault_spec_parse(&c, "encoder-glitch=-40:3@1", err, sizeof err), 0);
    assert_int_equal(fault_spec_parse(&c, "overrun=2.5:1@0", err, sizeof err), 0);
    assert_int_equal(c.nfaults, 3);
    assert_int_equal(c.faults[1].kind, SIM_FAULT_ENCODER_GLITCH);
    assert_int_equal(c.faults[1].joint, 2);
    assert_near(c.faults[1].value, -40, 0);
    const char *bad[] = {"frobnicate:1@0",     "encoder-stuck:0@1",   "encoder-stuck:4@1",    "encoder-stuck:1",
                         "encoder-glitch:1@1", "encoder-stuck=3:1@1", "encoder-noise=-1:1@0", "overrun=x:1@0",
                         "motor-open:1@-1",    "motor-open:1@abc",    "sink-fail:x@1",        "encoder-glitch=1.5:1@0"};
    for (unsigned k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        err[0] = 0;
        assert_int_equal(fault_spec_parse(&c, bad[k], err, sizeof err), -1);
        assert_true(strlen(err) > 10);
    }
    assert_non_null(strstr((fault_spec_parse(&c, "frobnicate:1@0", err, sizeof err), err), "unknown kind"));
}

/* A robot that powers up where it is: the readings count from 0 at the start; the index
 * pulses once per motor turn (2 pi / 10 of the joint) and latches the counter at its edge, at the
 * count of the index angle whichever way the joint meets it (within the quarter-count pulse); a
 * reversed encoder counts down and a reversed motor turns the joint against its voltage. */
static void test_power_up_index_wiring(void **st)
{
    (void)st;
    const double rpc = 2 * M_PI / 100000, period = 2 * M_PI / 10;
    for (int rev = 0; rev < 2; rev++) {
        sim_hal_config_t c;
        sim_hal_default_config(&c);
        c.power_up_zero = 1;
        c.has_index = 1;
        plant_params_t p;
        plant_params_paper(&p);
        double q[9];
        const double x0[3] = {0.36, 0.38, 0.2};
        assert_int_equal(plant_ik(&p, x0, q), 0);
        for (int i = 0; i < 3; i++) {
            c.index_period[i] = period;
            c.index_angle[i] = q[i] + 0.0123 + 1e-3 * i; /* just ahead of the start */
        }
        c.encoder_sign[1] = rev ? -1 : 1;
        c.motor_sign[2] = rev ? -1 : 1;
        rrr_hal_t h = setup(&c, NULL);
        hal_joints_t j;
        assert_int_equal(h.read_joints(h.ctx, &j), 0);
        assert_int_equal(j.has_index, 1);
        for (int i = 0; i < 3; i++) {
            assert_true(fabs((double)j.theta[i]) <= rpc); /* 0 at the start, whatever the joint angle */
            assert_int_equal(j.index_edges[i], 0);
        }
        /* 1 V on every joint for 0.3 s: each joint passes its index once, upwards */
        const real_t up[3] = {RR(1.0), RR(1.0), RR(1.0)}, down[3] = {RR(-1.0), RR(-1.0), RR(-1.0)};
        for (int k = 0; k < 300; k++)
            tick(&h, up);
        assert_int_equal(h.read_joints(h.ctx, &j), 0);
        const double moved2 = plant_q(&S.plant)[2] - q[2];
        print_message("%s: joints moved %.4f %.4f %.4f rad, edges %u %u %u, joint 2 reads %.4f\n",
                      rev ? "reversed" : "straight", plant_q(&S.plant)[0] - q[0], plant_q(&S.plant)[1] - q[1], moved2,
                      j.index_edges[0], j.index_edges[1], j.index_edges[2], (double)j.theta[1]);
        assert_true(rev ? moved2 < -0.01 : moved2 > 0.01); /* the reversed motor turns the joint back */
        for (int i = 0; i < 2; i++) {
            assert_true(plant_q(&S.plant)[i] - q[i] > 0.02 && plant_q(&S.plant)[i] - q[i] < period);
            assert_int_equal(j.index_edges[i], 1);
            /* the reading at the latched count is the index angle, to the count */
            const int32_t dc = (int32_t)((uint32_t)j.counts[i] - (uint32_t)j.index_count[i]);
            const double at = (double)j.theta[i] - (double)dc * rpc;
            const double sign = i == 1 && rev ? -1 : 1, truth = sign * (c.index_angle[i] - q[i]);
            assert_true(fabs(at - truth) <= 1.5 * rpc);
        }
        assert_true(rev ? (double)j.theta[1] < -0.02 : (double)j.theta[1] > 0.02); /* the reversed encoder */
        /* and back down through it: a second edge, at the same count within one */
        const int32_t first = j.index_count[0];
        for (int k = 0; k < 600; k++)
            tick(&h, down);
        assert_int_equal(h.read_joints(h.ctx, &j), 0);
        assert_true(plant_q(&S.plant)[0] < c.index_angle[0]);
        assert_int_equal(j.index_edges[0], 2);
        assert_true(abs((int)(j.index_count[0] - first)) <= 1);
    }
}

/* A dead index (index-dead): the joint passes its index position and no edge comes, the latch
 * keeping its count; the other joints' edges come as before. */
static void test_fault_index_dead(void **st)
{
    (void)st;
    sim_hal_config_t c;
    sim_hal_default_config(&c);
    c.power_up_zero = 1;
    c.has_index = 1;
    plant_params_t p;
    plant_params_paper(&p);
    double q[9];
    const double x0[3] = {0.36, 0.38, 0.2};
    assert_int_equal(plant_ik(&p, x0, q), 0);
    for (int i = 0; i < 3; i++) {
        c.index_period[i] = 2 * M_PI / 10;
        c.index_angle[i] = q[i] + 0.0123 + 1e-3 * i; /* just ahead of the start */
    }
    char err[200];
    assert_int_equal(fault_spec_parse(&c, "index-dead:1@0", err, sizeof err), 0);
    assert_int_equal(c.faults[0].kind, SIM_FAULT_INDEX_DEAD);
    assert_int_equal(fault_spec_parse(&c, "index-dead=2:1@0", err, sizeof err), -1);
    assert_non_null(strstr(err, "takes no"));
    rrr_hal_t h = setup(&c, NULL);
    hal_joints_t j;
    assert_int_equal(h.read_joints(h.ctx, &j), 0);
    const int32_t start = j.counts[0];
    const real_t up[3] = {RR(1.0), RR(1.0), RR(1.0)};
    for (int k = 0; k < 300; k++)
        tick(&h, up);
    assert_int_equal(h.read_joints(h.ctx, &j), 0);
    assert_true(plant_q(&S.plant)[0] > c.index_angle[0]); /* past its index position */
    assert_int_equal(j.index_edges[0], 0);
    assert_int_equal(j.index_count[0], start); /* the reset capture's value: the counter at the start */
    assert_int_equal(j.index_edges[1], 1);
    assert_int_equal(j.index_edges[2], 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quantisation),         cmocka_unit_test(test_power_up_index_wiring),
        cmocka_unit_test(test_fault_index_dead),     cmocka_unit_test(test_ideal_sensors),
        cmocka_unit_test(test_counter_wrap),         cmocka_unit_test(test_sink_saturation_and_nan),
        cmocka_unit_test(test_clock_and_watchdog),   cmocka_unit_test(test_fault_encoder_stuck),
        cmocka_unit_test(test_fault_encoder_glitch), cmocka_unit_test(test_fault_encoder_noise),
        cmocka_unit_test(test_fault_motor_open),     cmocka_unit_test(test_fault_sink_fail),
        cmocka_unit_test(test_fault_overrun),        cmocka_unit_test(test_paced_stall_stops_simulated_time),
        cmocka_unit_test(test_fault_parse),
    };
    return cmocka_run_group_tests_name("sim_hal", tests, NULL, NULL);
}
