/* drive_observer: the drive residual against the plant (the independent 9-coordinate model).
 * Nominal motion under changing voltages stays quiet; a steady torque that moves nothing trips
 * exactly past its threshold (slow_max + rel |a|, and d_max for the fast test), not before; a
 * frozen reading under motion and an open motor trip within a stated latency; with Coulomb
 * friction in the plant and its bound in the model, the closed loop runs without a false trip
 * and its faults are still caught within 5 mm; coarse encoders (2,000 to 20,000 counts a turn),
 * homed or not, run without a false trip; the config is checked. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "control/laws.h"
#include "estimation/drive_observer.h"
#include "fault_spec.h"
#include "plant.h"
#include "robot_file.h"
#include "scenario.h"

static const rrr_model_t *M = &rrr_model_paper;
#define H 1e-3
#define SUB 10 /* plant RK4 steps of H / SUB per tick */

static rrr_dobs_config_t defaults(void)
{
    rrr_dobs_config_t c = {RR(50.0), RR(0.8), RR(0.1), RR(0.04), RR(1.0), RR(0.0), RR(0.25)};
    return c;
}

typedef struct {
    plant_t pl;
    rrr_dobs_t o;
    double freeze[3]; /* a reading held from the tick it froze (NAN: live) */
    double u_told[3]; /* the voltages the observer is told were applied (the plant's, plus a lie) */
    double rpc;       /* the readings' resolution [rad] (0: exact), read at a count's middle */
} rig_t;

static void rig_init(rig_t *g, const rrr_dobs_config_t *c, const double x[3])
{
    plant_params_t p;
    plant_params_paper(&p);
    double q[PLANT_NQ], qd[PLANT_NQ];
    const double thd[3] = {0, 0, 0};
    assert_int_equal(plant_ik(&p, x, q), 0);
    assert_int_equal(plant_consistent_velocity(&p, q, thd, qd), 0);
    assert_int_equal(plant_init(&g->pl, &p, q, qd), 0);
    assert_int_equal(rrr_dobs_init(&g->o, c, rr_from_double(H)), RRR_OK);
    for (int i = 0; i < 3; i++)
        g->freeze[i] = NAN, g->u_told[i] = 0;
    g->rpc = 0;
}

/* One tick: the observer reads the plant (true y and ydot: the estimator's job is not under
 * test), is told the voltages u_told for the tick ahead; then the plant moves under pl.u. */
static rrr_err_t rig_tick(rig_t *g, int *joint)
{
    const double *q = plant_q(&g->pl), *qd = plant_qdot(&g->pl);
    real_t th[3], thd[3], y[6], yd[6], u[3];
    for (int i = 0; i < 3; i++) {
        const int frozen = !isnan(g->freeze[i]);
        const double a = frozen ? g->freeze[i] : q[i];
        th[i] = rr_from_double(g->rpc > 0 ? (floor(a / g->rpc) + 0.5) * g->rpc : a);
        thd[i] = rr_from_double(frozen ? 0.0 : qd[i]);
        u[i] = rr_from_double(g->u_told[i]);
    }
    for (int k = 0; k < 6; k++)
        y[k] = rr_from_double(q[3 + k]), yd[k] = rr_from_double(qd[3 + k]);
    rrr_kin_eval_t ev;
    if (rrr_kin_eval(M, th, y, &ev) != RRR_OK)
        fail_msg("kin eval at t = %.3f s: theta %.3f %.3f %.3f", g->pl.t, q[0], q[1], q[2]);
    rrr_dyn_terms_t d;
    rrr_dyn_terms(M, &ev, thd, yd, &d);
    g->o.rpc = rr_from_double(g->rpc);
    const rrr_err_t e = rrr_dobs_update(&g->o, M, &d, th, thd, u, joint);
    for (int s = 0; s < SUB; s++)
        assert_int_equal(plant_step(&g->pl, H / SUB), 0);
    return e;
}

static const double X0[3] = {0.36, 0.40, 0.05};

/* The model's acceleration at rest from u: M_theta^-1 B_s u (no gravity, no motion). */
static void accel_at_rest(const double u[3], double a[3], double s[3])
{
    rrr_dobs_config_t c = defaults();
    c.d_max = c.slow_max = c.long_max = RR(0.0);
    rig_t g;
    rig_init(&g, &c, X0);
    for (int i = 0; i < 3; i++)
        g.u_told[i] = u[i];
    int j;
    rig_tick(&g, &j); /* the first update predicts with u at rest: o.a is the answer */
    for (int i = 0; i < 3; i++) {
        a[i] = rr_to_double(g.o.a[i]);
        s[i] = rr_to_double(g.o.s[i]);
    }
}

/* Piecewise-constant voltages changing every tick (a smooth sweep plus a random step), the plant
 * moving up to a few rad/s: d and its slow mean stay far below their thresholds. */
static void test_nominal_motion_is_quiet(void **st)
{
    (void)st;
    const rrr_dobs_config_t c = defaults();
    rig_t g;
    rig_init(&g, &c, X0);
    test_rng_t r;
    test_rng_seed(&r, 5);
    double peak = 0, peak_slow = 0, peak_a = 0;
    for (int k = 0; k < 1500; k++) {
        const double t = k * H;
        for (int i = 0; i < 3; i++) {
            g.pl.u[i] = 3.0 * cos(2 * M_PI * (5.0 + i) * t) + test_rng_uniform(&r, -0.5, 0.5);
            g.u_told[i] = g.pl.u[i];
        }
        int j = -1;
        assert_int_equal(rig_tick(&g, &j), RRR_OK);
        for (int i = 0; i < 3; i++) {
            peak = fmax(peak, fabs(rr_to_double(g.o.d[i])));
            peak_slow = fmax(peak_slow, fabs(rr_to_double(g.o.d_slow[i])));
            peak_a = fmax(peak_a, fabs(rr_to_double(g.o.a[i])));
        }
    }
    print_message("nominal: peak |a| %.1f rad/s^2, |d| %.3g, |d_slow| %.3g\n", peak_a, peak, peak_slow);
    assert_true(peak_a > 20);            /* it was a real motion */
    assert_true(peak < 0.25 * 0.8);      /* a quarter of d_max */
    assert_true(peak_slow < 0.5 * 0.04); /* half of slow_max */
}

/* The same motion, and a joint at rest, read by coarse encoders (1,000 to 8,192 counts a turn):
 * the readings' quantisation moves d and its means (drive_observer.c's Q_FAST, Q_MEAN), and none
 * of the tests trips on it; the peaks stay within the allowance the resolution gives. */
static void test_quantised_readings_are_quiet(void **st)
{
    (void)st;
    static const double counts[] = {1000, 2048, 4096, 8192};
    const rrr_dobs_config_t c = defaults();
    for (int n = 0; n < 4; n++)
        for (int moving = 0; moving < 2; moving++) {
            rig_t g;
            rig_init(&g, &c, X0);
            g.rpc = 2 * M_PI / counts[n];
            test_rng_t r;
            test_rng_seed(&r, 5);
            double peak = 0, peak_slow = 0, peak_long = 0;
            for (int k = 0; k < 3000; k++) {
                const double t = k * H;
                for (int i = 0; i < 3; i++) {
                    g.pl.u[i] = moving ? 3.0 * cos(2 * M_PI * (5.0 + i) * t) + test_rng_uniform(&r, -0.5, 0.5)
                                       : 0.02 * cos(2 * M_PI * (0.5 + i) * t);
                    g.u_told[i] = g.pl.u[i];
                }
                int j = -1;
                const rrr_err_t e = rig_tick(&g, &j);
                if (e != RRR_OK)
                    fail_msg("%.0f counts, %s: %s on joint %d at %.3f s (d %.3g)", counts[n],
                             moving ? "moving" : "nearly at rest", rrr_strerror(e), j + 1, t,
                             j >= 0 ? rr_to_double(g.o.d[j]) : 0.0);
                for (int i = 0; i < 3; i++) {
                    peak = fmax(peak, fabs(rr_to_double(g.o.d[i])));
                    peak_slow = fmax(peak_slow, fabs(rr_to_double(g.o.d_slow[i])));
                    peak_long = fmax(peak_long, fabs(rr_to_double(g.o.d_long[i])));
                }
            }
            const double wq = 50.0 * g.rpc; /* wo rpc */
            print_message("%.0f counts, %s: peak |d| %.3g (allowed %.3g), |d_slow| %.3g (%.3g), |d_long| %.3g (%.3g)\n",
                          counts[n], moving ? "moving" : "nearly at rest", peak, 0.33 * 50 * wq, peak_slow,
                          0.3 * wq / 0.1, peak_long, 0.3 * wq / 1.0);
            /* the model is the plant's: d is the quantisation alone, within its bounds */
            assert_true(peak <= 0.33 * 50 * wq && peak_slow <= 0.3 * wq / 0.1 && peak_long <= 0.3 * wq / 1.0);
        }
}

/* Told a voltage that the robot at rest does not show (a torque that moves nothing: what a
 * frozen counter or an open motor look like to the model), d tends to -a and trips when
 * max(|a| - rel s) > slow_max (or long_max; s the size of the model's terms, drive_observer.h):
 * not at 0.9 of that, soon at 1.1 of it. */
static void run_lie(const rrr_dobs_config_t *c, double scale_to, int expect_trip, double *latency)
{
    const double u1[3] = {1.0, -0.4, 0.3};
    double a[3], sz[3];
    accel_at_rest(u1, a, sz);
    const double rel = rr_to_double(c->rel);
    double excess = 0; /* max |a| - rel s at u1; both scale with u at rest */
    for (int i = 0; i < 3; i++)
        excess = fmax(excess, fabs(a[i]) - rel * sz[i]);
    const double thr = rr_to_double(c->slow_max) > 0   ? rr_to_double(c->slow_max)
                       : rr_to_double(c->long_max) > 0 ? rr_to_double(c->long_max)
                                                       : rr_to_double(c->d_max);
    const double s = scale_to * thr / excess;
    rig_t g;
    rig_init(&g, c, X0);
    for (int i = 0; i < 3; i++)
        g.u_told[i] = s * u1[i]; /* the plant gets none */
    int j = -1;
    rrr_err_t e = RRR_OK;
    int k = 0;
    for (; k < 4000 && e == RRR_OK; k++)
        e = rig_tick(&g, &j);
    if (expect_trip) {
        assert_int_equal(e, RRR_E_DRIVE_RESIDUAL);
        assert_true(j >= 0 && j < 3);
        *latency = k * H;
    } else {
        assert_int_equal(e, RRR_OK);
    }
}

static void test_steady_torque_threshold(void **st)
{
    (void)st;
    rrr_dobs_config_t c = defaults();
    double lat = 0;
    run_lie(&c, 0.9, 0, &lat);
    run_lie(&c, 1.1, 1, &lat);
    print_message("slow mean: a torque 1.1 times past its threshold trips after %.0f ms\n", 1e3 * lat);
    assert_true(lat < 1.0);
    c.rel = RR(0.0); /* without the model's uncertainty the threshold is slow_max alone */
    run_lie(&c, 0.9, 0, &lat);
    run_lie(&c, 1.1, 1, &lat);
    c = defaults(); /* the long mean alone (1 s) */
    c.slow_max = RR(0.0);
    c.long_max = RR(0.01);
    run_lie(&c, 0.9, 0, &lat);
    run_lie(&c, 1.1, 1, &lat);
    print_message("long mean: a torque 1.1 times past its threshold trips after %.0f ms\n", 1e3 * lat);
#if defined(RRR_REAL_FIXED)
    /* the 1 s means of this 3 mV torque move by some 16 steps of Q12.19 a tick: their rounding
     * takes a few per cent off the 10 % margin, and the crossing comes later (3.7 s, 2.5 s in float) */
    assert_true(lat < 4.5);
#else
    assert_true(lat < 3.5);
#endif
    c = defaults(); /* the fast test alone: |d| > d_max, no relative term */
    c.slow_max = RR(0.0);
    c.rel = RR(0.0);
    run_lie(&c, 0.95, 0, &lat);
    run_lie(&c, 1.05, 1, &lat);
    print_message("fast: a torque 1.05 times past d_max trips after %.0f ms\n", 1e3 * lat);
}

/* Under motion (2 to 3 V at 4 Hz on every joint), a reading that freezes or a motor that opens trips
 * within 50 ms, on the faulty joint. */
static void run_fault(int joint, int open, double *latency)
{
    const rrr_dobs_config_t c = defaults();
    rig_t g;
    rig_init(&g, &c, X0);
    const double u[3] = {2.0, -3.0, 2.5};
    int j = -1;
    for (int k = 0; k < 400; k++) {
        for (int i = 0; i < 3; i++)
            g.pl.u[i] = g.u_told[i] = u[i] * cos(2 * M_PI * 4.0 * k * H);
        if (k == 200) {
            if (open)
                g.pl.motor_open[joint] = 1;
            else
                g.freeze[joint] = plant_q(&g.pl)[joint];
        }
        const rrr_err_t e = rig_tick(&g, &j);
        if (k < 200) {
            assert_int_equal(e, RRR_OK);
        } else if (e != RRR_OK) {
            assert_int_equal(e, RRR_E_DRIVE_RESIDUAL);
            *latency = (k - 200) * H;
            return;
        }
    }
    fail_msg("%s on joint %d not detected in 200 ms", open ? "open motor" : "frozen reading", joint + 1);
}

static void test_frozen_and_open_under_motion(void **st)
{
    (void)st;
    for (int open = 0; open < 2; open++)
        for (int joint = 0; joint < 3; joint++) {
            double lat = 0;
            run_fault(joint, open, &lat);
            print_message("%s on joint %d: detected after %.0f ms\n", open ? "open motor" : "frozen reading", joint + 1,
                          1e3 * lat);
            assert_true(lat <= 0.05);
        }
}

/* Coulomb friction F_c on every active joint of the plant, and the same bound in the controller's
 * model (the robot file's friction.coulomb): the closed loop (scenario.h, encoder sensing) at
 * 0.1, 0.5 and 1 N m, and at 0 for comparison. The PD step, a 1 s PD move, the PID circle and
 * idle never trip; a motor that opens and a counter that freezes, on each joint at onsets in the
 * PD step and the PID circle, are caught with an extra deviation (scenario_extra_deviation: the
 * platform against the same run without the fault, until the outputs go off) under 5 mm. */
#define FR_MAXT 20001 /* ticks a run may record: 5 s at 4 kHz */
typedef struct {
    float xy[FR_MAXT][2];
    long n, off;
    double hz;
} fr_path_t;
static fr_path_t fr_ref, fr_got;

static void fr_record(void *user, const scenario_row_t *r)
{
    fr_path_t *p = user;
    const long k = lround(r->t * p->hz);
    if (k < p->n || k >= FR_MAXT)
        return;
    for (long i = p->n; i < k; i++)
        p->xy[i][0] = p->xy[i][1] = NAN;
    p->xy[k][0] = (float)r->q[6];
    p->xy[k][1] = (float)r->q[7];
    if (p->off < 0 && r->frame && r->frame->fault != RRR_OK)
        p->off = k;
    p->n = k + 1;
}

static void fr_run(const scenario_config_t *c, scenario_result_t *r, fr_path_t *p)
{
    char err[256];
    p->n = 0;
    p->off = -1;
    p->hz = rr_to_double(c->rt.tick_hz);
    scenario_hooks_t hooks = {fr_record, NULL, p};
    if (scenario_run(c, r, &hooks, err, sizeof err))
        fail_msg("set-up refused: %s", err);
}

/* c with the fault kind:joint@t injected, run against the fault-free path in fr_ref: the extra
 * deviation (spec gets the fault's words, rf the run's result). */
static double fr_faulted(const scenario_config_t *c, const char *kind, int joint, double t, scenario_result_t *rf,
                         char *spec, size_t n)
{
    scenario_config_t cf = *c;
    char err[200];
    snprintf(spec, n, "%s:%d@%.3f", kind, joint, t);
    if (fault_spec_parse(&cf.hal, spec, err, sizeof err))
        fail_msg("%s: %s", spec, err);
    fr_run(&cf, rf, &fr_got);
    return scenario_extra_deviation(&fr_got.xy[0][0], fr_got.n, rf->fault != RRR_OK ? fr_got.off : -1, &fr_ref.xy[0][0],
                                    fr_ref.n, t, fr_got.hz, rf);
}

/* The scenario with Coulomb friction fc in the plant and the model's bound (model_fc). */
static void fr_config(scenario_config_t *c, scenario_kind_t kind, int move, double fc, double model_fc, double duration)
{
    scenario_default(c, kind);
    c->duration = duration;
    if (move) { /* a 1 s minimum-jerk move to the step's target (rrr-sim --move 1) */
        c->traj.kind = RRR_TRAJ_MINJERK;
        for (int k = 0; k < 3; k++)
            c->traj.x0[k] = rr_from_double(c->x0[k]);
        c->traj.T = RR(1.0);
    }
    for (int i = 0; i < 3; i++) {
        c->plant.coulomb[i] = fc;
        c->model.coulomb[i] = rr_from_double(model_fc);
    }
}

static void test_coulomb_friction(void **st)
{
    (void)st;
    static const double fcs[] = {0.0, 0.1, 0.5, 1.0};
    static const struct {
        const char *name;
        scenario_kind_t kind;
        int move;
        double duration;
    } nominal[] = {{"PD step", SCEN_PD, 0, 3.0},
                   {"PD move", SCEN_PD, 1, 3.0},
                   {"PID circle", SCEN_PID, 0, 5.0},
                   {"idle", SCEN_IDLE, 0, 3.0}};
    for (size_t f = 0; f < sizeof fcs / sizeof fcs[0]; f++)
        for (size_t k = 0; k < sizeof nominal / sizeof nominal[0]; k++) {
            scenario_config_t c;
            scenario_result_t r;
            fr_config(&c, nominal[k].kind, nominal[k].move, fcs[f], fcs[f], nominal[k].duration);
            fr_run(&c, &r, &fr_ref);
            if (r.fault != RRR_OK)
                fail_msg("Coulomb friction %.1f N m, %s: %s at %.3f s", fcs[f], nominal[k].name, rrr_strerror(r.fault),
                         r.fault_time);
        }
    /* the faults: onsets in the PD step's saturated start, its motion, its approach and at rest
     * after it, and along the circle */
    static const struct {
        scenario_kind_t kind;
        double onset[4];
    } faulted[] = {{SCEN_PD, {0.01, 0.1, 0.4, 1.5}}, {SCEN_PID, {0.05, 0.5, 1.2, 1.9}}};
    static const char *const kinds[] = {"motor-open", "encoder-stuck"};
    for (size_t f = 0; f < sizeof fcs / sizeof fcs[0]; f++)
        for (size_t s = 0; s < 2; s++)
            for (int kd = 0; kd < 2; kd++) {
                double worst = 0, worst_lat = 0, sum_lat = 0;
                int runs = 0, caught = 0;
                char worst_spec[96] = "";
                for (int o = 0; o < 4; o++) {
                    scenario_config_t c;
                    scenario_result_t rr, rf;
                    fr_config(&c, faulted[s].kind, 0, fcs[f], fcs[f], 2.5);
                    fr_run(&c, &rr, &fr_ref);
                    assert_int_equal(rr.fault, RRR_OK);
                    for (int j = 1; j <= 3; j++) {
                        char spec[96];
                        const double t = faulted[s].onset[o];
                        const double dev = fr_faulted(&c, kinds[kd], j, t, &rf, spec, sizeof spec);
                        runs++;
                        if (rf.fault != RRR_OK) {
                            caught++;
                            const double lat = fmax(0, rf.fault_time - t);
                            sum_lat += lat;
                            worst_lat = fmax(worst_lat, lat);
                        }
                        if (rf.fault == RRR_OK || dev > 5e-3)
                            fail_msg("Coulomb friction %.1f N m, %s --inject %s: %s, %.2f mm", fcs[f],
                                     faulted[s].kind == SCEN_PD ? "pd" : "pid", spec,
                                     rf.fault == RRR_OK ? "not caught" : rrr_strerror(rf.fault), 1e3 * dev);
                        if (dev > worst) {
                            worst = dev;
                            snprintf(worst_spec, sizeof worst_spec, "%s", spec);
                        }
                    }
                }
                print_message("Coulomb friction %.1f N m, %s, %s: %d of %d caught, latency mean %.0f ms worst %.0f ms, "
                              "worst extra deviation %.2f mm (%s)\n",
                              fcs[f], faulted[s].kind == SCEN_PD ? "PD step" : "PID circle", kinds[kd], caught, runs,
                              caught ? 1e3 * sum_lat / caught : -1.0, 1e3 * worst_lat, 1e3 * worst, worst_spec);
            }
}

/* The fastest move the drive allows (a 0.1 s minimum-jerk PD move to the step's target): a counter
 * that freezes or a motor that opens on any joint from the move's last 20 ms to 80 ms after its
 * end, where the joints settle and reverse under the move's last large voltages, costs under
 * 5 mm. The torque anchors and the still test start there on the velocity fix; when its error
 * bound added what the model misses twice (uv + ux / T) and its window was 4 ms whatever the
 * readings' share, a counter frozen at 0.11 s cost 21 mm and at 0.12 s on joint 1 6.9 mm. With
 * the still mean from the reading's change alone, joint 2's counter frozen at 0.14 s cost 10.3 mm
 * and at 0.15 s 7.2 mm (the second still mean, drive_observer.h). */
static void test_faults_at_a_fast_moves_end(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t rr, rf;
    fr_config(&c, SCEN_PD, 1, 0.0, 0.0, 1.0);
    c.traj.T = RR(0.1);
    fr_run(&c, &rr, &fr_ref);
    assert_int_equal(rr.fault, RRR_OK);
    static const char *const kinds[] = {"encoder-stuck", "motor-open"};
    double worst = 0;
    char worst_spec[64] = "";
    int runs = 0;
    for (int kd = 0; kd < 2; kd++)
        for (int j = 1; j <= 3; j++)
            for (int k = 0; k <= 20; k++) { /* 0.08 to 0.18 s */
                char spec[64];
                const double t = 0.08 + 0.005 * k;
                const double dev = fr_faulted(&c, kinds[kd], j, t, &rf, spec, sizeof spec);
                runs++;
                if (rf.fault == RRR_OK || dev > 5e-3)
                    fail_msg("pd --move 0.1 --inject %s: %s, %.2f mm", spec,
                             rf.fault == RRR_OK ? "not caught" : rrr_strerror(rf.fault), 1e3 * dev);
                if (dev > worst) {
                    worst = dev;
                    snprintf(worst_spec, sizeof worst_spec, "%s", spec);
                }
            }
    print_message("a 0.1 s move's end: %d faults caught, worst extra deviation %.2f mm (%s)\n", runs, 1e3 * worst,
                  worst_spec);
}

/* A gap early in the PID circle's start, where the joints accelerate at up to 90 rad/s^2: the
 * loop misses 6 tick boundaries (allowed) and must not trip. The velocity fix made before the gap
 * is not carried across it: its windows follow the model's motion only at the ticks that ran, and
 * carried on without the gap's 0.4 rad/s it started the drift test that far off, which tripped at
 * 34 ms (test_campaign's gaps, RRR_CAMPAIGN_SEED=11). */
static void test_gap_at_a_circles_start(void **st)
{
    (void)st;
    char err[256];
    static const struct {
        double hz;
        int missed;
        uint64_t seed;
        const char *spec;
    } g[] = {{1000, 6, 689, "overrun=6.4365:1@0.0246"}, {500, 8, 193, "overrun=14.9462:1@0.0530"}};
    for (size_t k = 0; k < sizeof g / sizeof g[0]; k++) {
        scenario_config_t c;
        scenario_result_t r;
        scenario_default(&c, SCEN_PID);
        c.duration = 0.5;
        c.rt.tick_hz = rr_from_double(g[k].hz);
        c.rt.missed_max = (uint32_t)g[k].missed;
        c.hal.seed = g[k].seed;
        c.hal.ideal_sensors = g[k].hz < 1000;
        if (fault_spec_parse(&c.hal, g[k].spec, err, sizeof err))
            fail_msg("%s", err);
        if (scenario_run(&c, &r, NULL, err, sizeof err))
            fail_msg("%s", err);
        if (r.fault != RRR_OK)
            fail_msg("pid at %.0f Hz --missed-max %d --inject %s: %s at %.4f s", g[k].hz, g[k].missed, g[k].spec,
                     rrr_strerror(r.fault), r.fault_time);
        assert_true(r.ticks_skipped > 0);
    }
}

/* A step that saturates every drive, with accepted stiff gains (Kp 4430, Kd 87 at 1 kHz, to
 * (0.306, 0.584, -0.029)): the sensing's tracking loop trails the joints by up to 2 rad/s, and the
 * model's Coriolis terms at its velocity were 43 N m off where rel allowed 19 (the torque anchor
 * tripped at 88 ms). The observer takes them at its own velocity (rrr_dyn_n_at): no trip, and a
 * frozen counter in the step is still caught within the bar. */
static void test_saturated_stiff_step(void **st)
{
    (void)st;
#if defined(RRR_REAL_FIXED)
    skip(); /* Kp 4430 is beyond Q12.19's 4096 */
#endif
    scenario_config_t c;
    scenario_result_t rr, rf;
    fr_config(&c, SCEN_PD, 0, 0.0, 0.0, 1.0);
    for (int k = 0; k < 3; k++) {
        c.rt.pd.Kp[k] = RR(4429.69);
        c.rt.pd.Kd[k] = RR(87.4484);
    }
    static const double xd[3] = {0.306, 0.584, -0.029};
    for (int k = 0; k < 3; k++)
        c.traj.x1[k] = rr_from_double(xd[k]);
    fr_run(&c, &rr, &fr_ref);
    if (rr.fault != RRR_OK)
        fail_msg("pd --kp 4429.69 --kd 87.4484 --xd 0.306,0.584,-0.029: %s at %.4f s", rrr_strerror(rr.fault),
                 rr.fault_time);
    double worst = 0;
    for (int j = 1; j <= 3; j++)
        for (int k = 0; k < 4; k++) {
            char spec[64];
            const double dev = fr_faulted(&c, "encoder-stuck", j, 0.02 + 0.03 * k, &rf, spec, sizeof spec);
            if (rf.fault == RRR_OK || dev > 5e-3)
                fail_msg("the stiff step --inject %s: %s, %.2f mm", spec,
                         rf.fault == RRR_OK ? "not caught" : rrr_strerror(rf.fault), 1e3 * dev);
            worst = fmax(worst, dev);
        }
    print_message("a saturated stiff step: no trip; 12 frozen counters in it caught, worst %.2f mm\n", 1e3 * worst);
}

/* The hold probe (probe.h) on cases seeded sweeps drew: four holds that must not trip (below),
 * and two frozen counters it is what catches:
 * - a soft loop (PD 143.7/87.19: tau 0.71 s, 0.418 N m) whose joint 2 counter freezes just after
 *   a 1.037 s move: the joint drifts at 0.034 rad/s on 0.076 V, which the friction could hold:
 *   caught within probe_after + half the ramp + the margin + tau of the reading's last change
 *   (with 2 tau and the whole ramp, 1.76 s and 27.5 mm; now 0.84 s and 11 mm: over the 5 mm
 *   bar, a soft loop's limit that safety.md states);
 * - a counter frozen 81 ms after a fast move's end, with friction (below). */
static void test_probe_holds_and_soft_loops(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_result_t rr, rf;
    /* holds that must not trip, each as rrr-sim --scenario pd --move T runs it:
     * - a move that barely turns a joint, held by friction, with a coarse count (its target swung
     *   3.6 counts against a probe that ran under the move; only holds are probed now);
     * - a hold at a pose where the platform turns fast with a joint, with a coarse count: the
     *   probe's 4 counts (12 mrad) on joint 1 are 0.04 rad of the platform's orientation, which
     *   the branch check, comparing the estimate with the trajectory's pose, took for another
     *   solution at 2.65 s until it took the probe back out;
     * - a joint still settling when its reading stops changing, probed 50 ms later (probe.h): a
     *   probe against the law's pull met the joint's own motion, which a soft loop (Kp 199 and
     *   207) did not turn round before the deadline, "implausible encoder reading" at 1.32 and
     *   1.26 s in a seeded sweep (3 of 1,465 runs); the probe goes along the pull now */
    static const struct {
        double hz, fc, kp, kd, x[3], move, duration;
        int counts;
        uint64_t seed;
    } quiet[] = {{500, 0.8590, 477.7, 37.65, {0.3624, 0.5308, 0.1524}, 1.353, 3.0, 4096, 170369},
                 {500, 0.0927, 95.12, 29.64, {0.3630, 0.5351, -0.2374}, 1.781, 4.0, 2048, 89744},
                 {5000, 0, 198.71, 10.73, {0.4188, 0.4867, -0.2899}, 0.943, 2.38, 4096, 172591},
                 {500, 0.5591, 206.54, 21.76, {0.3366, 0.5578, 0.0259}, 0.824, 2.5, 16384, 776631}};
    for (unsigned k = 0; k < sizeof quiet / sizeof quiet[0]; k++) {
        if (quiet[k].hz > rr_to_double(RRR_TICK_HZ_MAX)) /* (5 kHz: not in fixed point) */
            continue;
        fr_config(&c, SCEN_PD, 1, quiet[k].fc, quiet[k].fc, quiet[k].duration);
        c.rt.tick_hz = rr_from_double(quiet[k].hz);
        c.hal.counts_per_rev = quiet[k].counts;
        c.hal.seed = quiet[k].seed;
        c.traj.T = rr_from_double(quiet[k].move);
        for (int j = 0; j < 3; j++) {
            c.rt.pd.Kp[j] = rr_from_double(quiet[k].kp);
            c.rt.pd.Kd[j] = rr_from_double(quiet[k].kd);
            c.traj.x1[j] = rr_from_double(quiet[k].x[j]);
        }
        fr_run(&c, &rr, &fr_ref);
        if (rr.fault != RRR_OK)
            fail_msg("pd --tick-hz %g --seed %llu --duration %g --kp %g --kd %g --xd %g,%g,%g --move %g --coulomb %g "
                     "--counts %d: %s at %.4f s",
                     quiet[k].hz, (unsigned long long)quiet[k].seed, quiet[k].duration, quiet[k].kp, quiet[k].kd,
                     quiet[k].x[0], quiet[k].x[1], quiet[k].x[2], quiet[k].move, quiet[k].fc, quiet[k].counts,
                     rrr_strerror(rr.fault), rr.fault_time);
    }
    fr_config(&c, SCEN_PD, 1, 0.4178, 0.4178, 4.9);
    static const double xb[3] = {0.3671, 0.4193, 0.2516};
    c.hal.seed = 663067;
    c.traj.T = RR(1.037);
    for (int k = 0; k < 3; k++) {
        c.rt.pd.Kp[k] = RR(143.7);
        c.rt.pd.Kd[k] = RR(87.19);
        c.traj.x1[k] = rr_from_double(xb[k]);
    }
    const double tau = rr_to_double(rrr_law_ops(RRR_LAW_PD)->tau(&c.rt.pd, &c.rt.pid, &c.model));
    fr_run(&c, &rr, &fr_ref);
    if (rr.fault != RRR_OK)
        fail_msg("the soft loop's move: %s at %.4f s", rrr_strerror(rr.fault), rr.fault_time);
    char spec[64];
    const double onset = 1.069, dev = fr_faulted(&c, "encoder-stuck", 2, onset, &rf, spec, sizeof spec);
    const double bound = rr_to_double(c.rt.probe_after) + 0.5 * rr_to_double(PROBE_RAMP) + rr_to_double(PROBE_MARGIN) +
                         tau + 2.0 / rr_to_double(c.rt.tick_hz);
    print_message("the hold probe: a move that barely turns a joint, no trip; a soft loop (tau %.2f s) --inject %s: "
                  "%s %.3f s after the onset (bound %.3f s), %.1f mm\n",
                  tau, spec, rrr_strerror(rf.fault), rf.fault_time - onset, bound, 1e3 * dev);
    assert_int_equal(rf.fault, RRR_E_ENCODER);
    assert_true(rf.fault_time - onset <= bound);
    /* a counter that freezes 81 ms after a fast move's end, with friction (0.5 N m): the joint
     * drifts at 0.03 rad/s on a drive the friction could hold, and the probe is what catches it;
     * its still period follows a motion of the joint's own, so it is probed after probe_after / 4
     * (with probe_after, 0.443 s after the onset and 7.2 mm) */
    fr_config(&c, SCEN_PD, 1, 0.5, 0.5, 1.7);
    static const double xe[3] = {0.36, 0.45, 0.15};
    c.hal.seed = 2336;
    c.traj.T = RR(0.1);
    for (int k = 0; k < 3; k++)
        c.traj.x1[k] = rr_from_double(xe[k]);
    const double tau_e = rr_to_double(rrr_law_ops(RRR_LAW_PD)->tau(&c.rt.pd, &c.rt.pid, &c.model));
    fr_run(&c, &rr, &fr_ref);
    if (rr.fault != RRR_OK)
        fail_msg("the fast move: %s at %.4f s", rrr_strerror(rr.fault), rr.fault_time);
    const double onset_e = 0.181, dev_e = fr_faulted(&c, "encoder-stuck", 2, onset_e, &rf, spec, sizeof spec);
    const double bound_e = 0.25 * rr_to_double(c.rt.probe_after) + 0.5 * rr_to_double(PROBE_RAMP) +
                           rr_to_double(PROBE_MARGIN) + tau_e + 2.0 / rr_to_double(c.rt.tick_hz);
    print_message(
        "the hold probe after a fast move (tau %.2f s) --inject %s: %s %.3f s after the onset (bound %.3f s), "
        "%.1f mm\n",
        tau_e, spec, rrr_strerror(rf.fault), rf.fault_time - onset_e, bound_e, 1e3 * dev_e);
    assert_int_equal(rf.fault, RRR_E_ENCODER);
    assert_true(rf.fault_time - onset_e <= bound_e);
    assert_true(dev_e < 0.005);
}

/* Coarse encoders: nominal runs drawn (seeded) at 2,000 to 20,000 counts a joint turn, PD steps,
 * PD moves of 0.3 to 2 s and PID circles, at 500 to 2000 Hz, a third with Coulomb friction up to
 * 0.5 N m (in the plant and the model's bound): the referenced robot (robots/paper-referenced.yaml,
 * whose counts are a whole number a motor turn) homed from a drawn start, and the paper's robot
 * from a drawn pose. None may trip. Before the observer allowed for the readings' quantisation
 * (Q_FAST, Q_MEAN, Q_STILL in drive_observer.c) and for the velocity it starts on (sense.h's qv),
 * moves tripped the long mean 20 to 80 ms after homing and the still mean at 0.1 s from rest:
 * 67 of 1,500 such runs, most at 2,000 to 4,100 counts (the outside test's 2 of 14 at 8192). */
static double cu(test_rng_t *r) { return test_rng_uniform(r, 0.0, 1.0); }

static void test_coarse_encoders(void **st)
{
    (void)st;
    static const int32_t ref_counts[] = {2000, 4000, 4100, 5000, 8200, 20000};
    static const int32_t counts[] = {2048, 4096, 8192, 16384};
    static const double rates[] = {500, 1000, 2000};
    robot_desc_t ref;
    char err[600];
    if (robot_load("robots/paper-referenced.yaml", &ref, err, sizeof err))
        fail_msg("%s", err);
    test_rng_t r;
    test_rng_seed(&r, 0xC0A25E);
    const int runs = 60;
    int trips = 0, judged = 0;
    for (int k = 0; k < runs; k++) {
        const double kd = cu(&r); /* half of them moves, the class that tripped */
        const int homed = k % 3 != 2, kind = kd < 0.25 ? 0 : kd < 0.75 ? 1 : 2; /* PD step, PD move, PID circle */
        scenario_config_t c;
        scenario_default(&c, kind == 2 ? SCEN_PID : SCEN_PD);
        c.duration = 3.0;
        c.rt.tick_hz = rr_from_double(rates[(int)(3 * cu(&r))]);
        c.hal.seed = 1 + (uint64_t)(1e6 * cu(&r));
        double th[3] = {0, 0, 0};
        if (homed) {
            robot_to_model(&ref, &c.model);
            robot_to_homing(&ref, &c.rt.homing);
            robot_to_wiring(&ref, &c.rt.wiring);
            robot_to_plant(&ref, &c.plant);
            robot_to_sim_encoders(&ref, &c.hal);
            c.hal.counts_per_rev = ref_counts[(int)(6 * cu(&r))];
            for (int ok = 0; !ok;) { /* a start as test_live's, 0.08 rad inside the stops */
                const double x[3] = {0.30 + 0.12 * cu(&r), 0.34 + 0.10 * cu(&r), 0.3 * cu(&r)};
                double q[PLANT_NQ];
                ok = plant_ik(&c.plant, x, q) == 0;
                for (int i = 0; ok && i < 3; i++)
                    ok = q[i] > ref.stop[i][0] + 0.08 && q[i] < ref.stop[i][1] - 0.08;
                memcpy(th, q, sizeof th);
            }
            c.home = c.start_joints = 1;
            memcpy(c.start_theta, th, sizeof th);
        } else {
            c.hal.counts_per_rev = counts[(int)(4 * cu(&r))];
            if (kind != 2)
                c.x0[0] = 0.32 + 0.16 * cu(&r), c.x0[1] = 0.36 + 0.14 * cu(&r), c.x0[2] = -0.1 + 0.3 * cu(&r);
        }
        double T = 0;
        if (kind != 2) { /* the target: from where homing parked the robot, or from x0 */
            const double x1[3] = {homed ? 0.40 + 0.20 * cu(&r) : 0.32 + 0.16 * cu(&r),
                                  homed ? 0.34 + 0.20 * cu(&r) : 0.36 + 0.14 * cu(&r), -0.05 + 0.3 * cu(&r)};
            for (int i = 0; i < 3; i++)
                c.traj.x1[i] = rr_from_double(x1[i]);
        }
        if (kind == 1) {
            T = 0.3 + 1.7 * cu(&r);
            c.traj.kind = RRR_TRAJ_MINJERK;
            for (int i = 0; i < 3; i++)
                c.traj.x0[i] = rr_from_double(c.x0[i]);
            c.traj.T = rr_from_double(T);
        }
        const double fc = cu(&r) < 1.0 / 3 ? 0.5 * cu(&r) : 0.0;
        for (int i = 0; i < 3; i++)
            c.plant.coulomb[i] = fc, c.model.coulomb[i] = rr_from_double(fc);
        char desc[400];
        int at = snprintf(desc, sizeof desc, "--scenario %s", kind == 2 ? "pid" : "pd");
        if (homed)
            at += snprintf(desc + at, sizeof desc - (size_t)at,
                           " --robot robots/paper-referenced.yaml --home --start-joints %.9f,%.9f,%.9f", th[0], th[1],
                           th[2]);
        else if (kind != 2)
            at += snprintf(desc + at, sizeof desc - (size_t)at, " --x0 %.4f,%.4f,%.4f", c.x0[0], c.x0[1], c.x0[2]);
        if (kind != 2)
            at += snprintf(desc + at, sizeof desc - (size_t)at, " --xd %.4f,%.4f,%.4f", rr_to_double(c.traj.x1[0]),
                           rr_to_double(c.traj.x1[1]), rr_to_double(c.traj.x1[2]));
        if (kind == 1)
            at += snprintf(desc + at, sizeof desc - (size_t)at, " --move %.4f", T);
        snprintf(desc + at, sizeof desc - (size_t)at,
                 " --duration 3 --counts %ld --tick-hz %.0f --coulomb %.4f --seed %llu", (long)c.hal.counts_per_rev,
                 rr_to_double(c.rt.tick_hz), fc, (unsigned long long)c.hal.seed);
        scenario_result_t res;
        if (scenario_run(&c, &res, NULL, err, sizeof err))
            continue; /* a drawn pose the set-up refuses: no run */
        if (homed && res.homing_result != RRR_OK)
            fail_msg("run %d (rrr-sim %s): homing: %s", k, desc, rrr_strerror(res.homing_result));
        if (homed && res.start_result != RRR_OK)
            continue; /* a target the motion's checks refuse from the park */
        judged++;
        if (res.fault != RRR_OK) {
            trips++;
            print_message("coarse encoders: false trip in run %d (rrr-sim %s): %s %.3f s after the start\n", k, desc,
                          rrr_strerror(res.fault), res.fault_time - (homed ? res.homing_time : 0.0));
        }
    }
    print_message("coarse encoders: %d runs judged of %d, %d false trips\n", judged, runs, trips);
    assert_true(judged >= runs * 3 / 4);
    assert_int_equal(trips, 0);
}

/* The observer starts on the reading and does not judge its first ticks; a reset starts again. */
static void test_settle_and_reset(void **st)
{
    (void)st;
    rrr_dobs_config_t c = defaults();
    c.d_max = RR(1e-4);
    c.slow_max = c.long_max = RR(0.0);
    c.rel = RR(0.0);
    rig_t g;
    rig_init(&g, &c, X0);
    g.u_told[0] = 1.0; /* a lie the first ticks must not judge */
    int j = -1;
    assert_int_equal(rig_tick(&g, &j), RRR_OK);
    assert_int_equal(rig_tick(&g, &j), RRR_OK);
    rrr_err_t e = RRR_OK;
    for (int k = 0; k < 10 && e == RRR_OK; k++)
        e = rig_tick(&g, &j);
    assert_int_equal(e, RRR_E_DRIVE_RESIDUAL);
    rrr_dobs_reset(&g.o);
    assert_int_equal(g.o.started, 0);
    assert_int_equal(rig_tick(&g, &j), RRR_OK);
}

static void test_config_checked(void **st)
{
    (void)st;
    rrr_dobs_t o;
    rrr_dobs_config_t c = defaults();
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_OK);
    c.rel = RR(1.0);
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_CONFIG);
    c = defaults(), c.rel = RR(-0.1);
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_CONFIG);
    c = defaults(), c.wo = RR(300.0); /* wo h > 0.2 */
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_CONFIG);
    c = defaults(), c.slow_time = RR(1e-4); /* shorter than a tick */
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_CONFIG);
    c = defaults(), c.d_max = RR(-1.0);
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_CONFIG);
#if !defined(RRR_REAL_FIXED)
    c = defaults(), c.slow_max = (real_t)NAN;
    assert_int_equal(rrr_dobs_init(&o, &c, rr_from_double(H)), RRR_E_NONFINITE);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nominal_motion_is_quiet),    cmocka_unit_test(test_quantised_readings_are_quiet),
        cmocka_unit_test(test_steady_torque_threshold),    cmocka_unit_test(test_frozen_and_open_under_motion),
        cmocka_unit_test(test_coulomb_friction),           cmocka_unit_test(test_faults_at_a_fast_moves_end),
        cmocka_unit_test(test_gap_at_a_circles_start),     cmocka_unit_test(test_saturated_stiff_step),
        cmocka_unit_test(test_probe_holds_and_soft_loops), cmocka_unit_test(test_coarse_encoders),
        cmocka_unit_test(test_settle_and_reset),           cmocka_unit_test(test_config_checked),
    };
    return cmocka_run_group_tests_name("drive_observer", tests, NULL, NULL);
}
