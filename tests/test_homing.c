/* homing (firmware/runtime/homing.h) in the closed loop: the plant powers up where it is with its
 * counters at 0, and the runtime homes it. A seeded campaign of start poses, stops and index
 * angles: every homing succeeds, every reference is the plant's truth within one count, the
 * plant's working mode never changes. A wiring campaign: every fault refused with its cause and
 * joint, the platform moving only millimetres. The robot file's wiring applied by the controller
 * (firmware/runtime/wiring.h): a robot wired reversed whose controller is told so homes and moves
 * as the normal one, a controller told a reversal the robot does not have is refused, a sign
 * neither 1 nor -1 is refused with its words. And the commands around it; and coarse encoders,
 * whose joints park within a count of the index: no false "encoder lost counts". RRR_HOMING_SEED
 * and RRR_HOMING_RUNS change the draw. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fault_spec.h"
#include "runtime/homing_path.h"
#include "robot_file.h"
#include "scenario.h"
#include "support.h"

#if defined(__SANITIZE_ADDRESS__)
#define RUNS 12
#else
#define RUNS 100
#endif
/* what the wiring campaign allows the platform to move before the outputs go off [m] */
#define WIRING_MOVE_MAX 5e-3

static uint64_t rng;
static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static robot_desc_t ROBOT; /* robots/paper-referenced.yaml */

static int setup(void **st)
{
    (void)st;
    char err[600];
    if (robot_load("robots/paper-referenced.yaml", &ROBOT, err, sizeof err)) {
        print_error("%s\n", err);
        return -1;
    }
    const char *s = getenv("RRR_HOMING_SEED");
    rng = s ? strtoull(s, NULL, 0) ^ 0x5eed4f0beULL : 0x5eed4f0beULL;
    return 0;
}

/* A homing run of the idle scenario on robot d (controller and plant alike unless plant is
 * given), from the joints th. */
static void config_kind(scenario_config_t *c, const robot_desc_t *d, const robot_desc_t *plant, const double th[3],
                        scenario_kind_t kind)
{
    scenario_default(c, kind);
    c->duration = 0.2;
    robot_to_model(d, &c->model);
    robot_to_homing(d, &c->rt.homing);
    robot_to_wiring(d, &c->rt.wiring); /* what the controller believes of the wiring */
    robot_to_plant(plant ? plant : d, &c->plant);
    robot_to_sim_encoders(plant ? plant : d, &c->hal);
    c->hal.counts_per_rev = d->counts_per_rev;
    c->home = 1;
    c->start_joints = 1;
    memcpy(c->start_theta, th, sizeof c->start_theta);
}

static void config(scenario_config_t *c, const robot_desc_t *d, const robot_desc_t *plant, const double th[3])
{
    config_kind(c, d, plant, th, SCEN_IDLE);
}

/* The plant's working mode along the run: every elbow and the platform's determinant keep the
 * sign they started with; and how far the platform went from its start until the outputs went
 * off for good. */
typedef struct {
    int n, mode_changed;
    double sign[4], x0[2], moved, last_drive_t;
    int off;
    double meas_min; /* the plant's singularity measure's least while homing drives */
} watch_t;

static void watch_row(void *user, const scenario_row_t *r)
{
    watch_t *w = user;
    const double *q = r->q;
    double s[4], A[9];
    for (int i = 0; i < 3; i++) {
        s[i] = sin(q[3 + i]) > 0 ? 1 : -1;
        const double ps = q[i] + q[3 + i], pa = q[8] + ROBOT.alpha[i];
        A[3 * i] = -cos(ps), A[3 * i + 1] = -sin(ps), A[3 * i + 2] = ROBOT.radius * sin(pa - ps);
    }
    const double det =
        A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    s[3] = det > 0 ? 1 : -1;
    {
        double prod = 1;
        for (int i = 0; i < 3; i++)
            prod *= 1 + A[3 * i + 2] * A[3 * i + 2] / (ROBOT.radius * ROBOT.radius);
        const double meas = fabs(det) / (ROBOT.radius * sqrt(prod));
        if (w->n == 0 || (r->frame && r->frame->mode == RRR_MODE_HOMING && meas < w->meas_min))
            w->meas_min = meas;
    }
    if (w->n++ == 0) {
        memcpy(w->sign, s, sizeof s);
        w->x0[0] = q[6], w->x0[1] = q[7];
    }
    for (int k = 0; k < 4; k++) {
        if (s[k] != w->sign[k] && !w->mode_changed && getenv("RRR_HOMING_DEBUG"))
            print_message("  sign %d changed at %.3f s: q %.4f %.4f %.4f beta %.4f %.4f %.4f x %.4f %.4f %.4f\n", k,
                          r->t, q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8]);
        w->mode_changed |= s[k] != w->sign[k];
    }
    const int driving = r->frame && r->frame->mode == RRR_MODE_HOMING;
    if (driving || !w->off) {
        w->moved = fmax(w->moved, hypot(q[6] - w->x0[0], q[7] - w->x0[1]));
        if (!driving && w->n > 1)
            w->off = 1;
    }
}

/* A homing run watched (watch_row): its result in r, the largest reference error [counts]. */
static double watched_run(const scenario_config_t *c, watch_t *w, scenario_result_t *r)
{
    memset(w, 0, sizeof *w);
    scenario_hooks_t hooks = {watch_row, NULL, w};
    char err[300];
    assert_int_equal(scenario_run(c, r, &hooks, err, sizeof err), 0);
    double e = 0;
    for (int i = 0; i < 3; i++)
        e = fmax(e, fabs(r->reference_error_counts[i]));
    return e;
}

/* Joint angles within the stops (a margin of 0.08 rad) that assemble, from poses across the
 * paper's workspace. */
static void draw_start(const robot_desc_t *d, double th[3])
{
    plant_params_t p;
    robot_to_plant(d, &p);
    for (;;) {
        const double x[3] = {0.2 + 0.4 * uni(), 0.3 + 0.3 * uni(), -0.3 + 0.6 * uni()};
        double q[PLANT_NQ];
        if (plant_ik(&p, x, q))
            continue;
        int ok = 1;
        for (int i = 0; i < 3; i++)
            ok &= q[i] > d->stop[i][0] + 0.08 && q[i] < d->stop[i][1] - 0.08;
        if (ok) {
            memcpy(th, q, 3 * sizeof *th);
            return;
        }
    }
}

/* A robot resting on its stops at power-up (after a STOP in homing, say): the pulse that pushes
 * into a stop moves nothing, the other way does; it homes. */
static void test_homing_from_the_stops(void **st)
{
    (void)st;
    static const double starts[][3] = {{1.5, -2.9, 0.0}, {1.6, -3.0, 0.0}, {1.5, -3.15, -0.5}};
    for (unsigned k = 0; k < sizeof starts / sizeof starts[0]; k++) {
        scenario_config_t c;
        config(&c, &ROBOT, NULL, starts[k]);
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
        print_message("from (%.2f, %.2f, %.2f), on its stops: %s at %.2f s, the estimate %.2g mm from the platform\n",
                      starts[k][0], starts[k][1], starts[k][2],
                      r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result), r.homing_time,
                      1e3 * r.homing_pose_error);
        assert_int_equal(r.homing_result, RRR_OK);
        assert_true(r.homing_pose_error < 1e-3);
    }
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_homing_campaign(void **st)
{
    (void)st;
    double tmax = 0, tsum = 0, emax = 0, meas = 1;
    const char *env = getenv("RRR_HOMING_RUNS");
    const int runs = env ? atoi(env) : RUNS;
    int fails = 0, refused = 0, nfr = 0, nbl = 0, nt = 0;
    double *times = test_malloc(sizeof(double) * (size_t)(runs > 0 ? runs : 1));
    for (int k = 0; k < runs; k++) {
        robot_desc_t d;
        int tries = 0;
        do { /* the home stops within 0.03 rad either way, the others up to 0.1 rad inward, the index
              * anywhere in 0.15 to 0.85 of a turn: a robot file the reader accepts */
            d = ROBOT;
            for (int i = 0; i < 3; i++) {
                const int hs = d.home[i];
                d.stop[i][hs] += 0.06 * (uni() - 0.5);
                d.stop[i][!hs] += (hs ? 0.1 : -0.1) * uni();
                const double turn = 2 * M_PI / d.r[i], past = (0.15 + 0.7 * uni()) * turn;
                d.index_angle[i] = d.home[i] ? d.stop[i][1] - past : d.stop[i][0] + past;
            }
            tries++;
        } while (robot_referencing_check(&d) && tries < 100);
        assert_true(tries < 100);
        refused += tries - 1;
        double th[3];
        draw_start(&d, th);
        scenario_config_t c;
        config(&c, &d, NULL, th);
        c.hal.seed = (uint64_t)k + 1;
        /* a third of the plants with Coulomb friction (to 0.5 N m a joint), a fifth with backlash
         * (to 2 mrad), each drawn per joint; the controller is not told */
        const int fr = uni() < 1.0 / 3.0, bl = uni() < 0.2;
        for (int i = 0; i < 3; i++) {
            c.plant.coulomb[i] = fr ? 0.5 * uni() : 0.0;
            c.plant.backlash[i] = bl ? 2e-3 * uni() : 0.0;
        }
        nfr += fr, nbl += bl;
        watch_t w;
        scenario_result_t r;
        const double e = watched_run(&c, &w, &r);
        if (r.homing_result != RRR_OK || e > 1.0 || w.mode_changed || r.homing_pose_error > 1e-3) {
            print_message("run %d from (%.3f, %.3f, %.3f): %s (joint %d), references %.2f %.2f %.2f counts%s\n", k,
                          th[0], th[1], th[2], rrr_strerror(r.homing_result), r.homing_joint,
                          r.reference_error_counts[0], r.reference_error_counts[1], r.reference_error_counts[2],
                          w.mode_changed ? ", the working mode changed" : "");
            fails++;
            continue;
        }
        meas = fmin(meas, w.meas_min);
        emax = fmax(emax, e);
        tmax = fmax(tmax, r.homing_time);
        tsum += r.homing_time;
        times[nt++] = r.homing_time;
    }
    qsort(times, (size_t)nt, sizeof times[0], cmp_double);
    print_message("homing: %d runs from start poses across the workspace (%d drawn robots the reader refused; %d "
                  "with friction, %d with backlash), %d failed; references within %.2f counts of the truth; time "
                  "to home median %.2f s, mean %.2f s, worst %.2f s; the singularity measure along the plant's path "
                  "at least %.3f (the path check's margin %.2f)\n",
                  runs, refused, nfr, nbl, fails, emax, nt ? times[nt / 2] : 0, nt ? tsum / nt : 0, tmax, meas,
                  rr_to_double(RRR_HOMING_SING_MIN));
    test_free(times);
    assert_int_equal(fails, 0);
}

/* Starts anywhere the robot assembles in its working mode, with the joints within the stops: any
 * orientation, not only the region the robot file's reader checks homing's path from
 * (docs/homing.md). From outside it the path may cross a singularity, and the platform then comes
 * out on another solution of the same joint angles (the tester's start (1.5, -2.59, -1.35) came
 * out 62 mm and 4.3 rad from the estimate). Every run either homes with the estimate on the
 * platform, or is refused: never homed elsewhere. */
static void test_homing_from_anywhere(void **st)
{
    (void)st;
    const char *env = getenv("RRR_HOMING_RUNS");
    const int runs = env ? atoi(env) / 2 : RUNS / 2;
    plant_params_t p;
    robot_to_plant(&ROBOT, &p);
    int homed = 0, path = 0, other = 0, wrong = 0;
    double worst = 0;
    for (int k = 0; k <= runs; k++) {
        double th[3] = {1.5, -2.59, -1.35}; /* the tester's, then drawn */
        while (k > 0) {
            const double x[3] = {0.1 + 0.9 * uni(), 0.05 + 0.85 * uni(), M_PI * (2 * uni() - 1)};
            double q[PLANT_NQ];
            if (plant_ik(&p, x, q))
                continue;
            int ok = 1;
            for (int i = 0; i < 3; i++)
                ok &= q[i] > ROBOT.stop[i][0] + 0.02 && q[i] < ROBOT.stop[i][1] - 0.02;
            if (ok) {
                memcpy(th, q, sizeof th);
                break;
            }
        }
        scenario_config_t c;
        config(&c, &ROBOT, NULL, th);
        c.hal.seed = (uint64_t)k + 7;
        watch_t w;
        scenario_result_t r;
        watched_run(&c, &w, &r);
        const int ok = r.homing_result == RRR_OK;
        if (ok && (r.homing_pose_error > 1e-3 || w.mode_changed)) {
            print_message("run %d from (%.3f, %.3f, %.3f): homed, but the estimate %.1f mm from the platform%s\n", k,
                          th[0], th[1], th[2], 1e3 * r.homing_pose_error,
                          w.mode_changed ? " (the working mode changed)" : "");
            wrong++;
        }
        if (ok)
            homed++, worst = fmax(worst, r.homing_pose_error);
        else if (r.homing_result == RRR_E_HOME_PATH)
            path++;
        else
            other++;
        if (k == 0)
            assert_int_equal(r.homing_result, RRR_E_HOME_PATH);
    }
    print_message("homing from anywhere in the working mode: %d runs; %d homed (the estimate within %.2f mm), %d "
                  "refused by the path check, %d by another; %d homed elsewhere\n",
                  runs + 1, homed, 1e3 * worst, path, other, wrong);
    assert_int_equal(wrong, 0);
    assert_true(homed > 0 && path > 0);
}

typedef struct {
    const char *what;
    int joint;      /* 0..2 */
    rrr_err_t want; /* the refusal */
} wiring_case_t;

static void test_wiring_campaign(void **st)
{
    (void)st;
    static const wiring_case_t cases[] = {
        {"motor reversed", 0, RRR_E_WIRING_REVERSED},
        {"encoder reversed", 0, RRR_E_WIRING_REVERSED},
        {"motor open", 0, RRR_E_WIRING_NO_MOTION},
        {"encoder dead", 0, RRR_E_WIRING_NO_MOTION},
        {"no stops", 0, RRR_E__COUNT}, /* any of the step 2 to 4 refusals */
        {"both reversed", 0, RRR_E__COUNT},
    };
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183}; /* the PD scenario's start */
    int bad = 0;
    double worst = 0;
    for (unsigned k = 0; k < sizeof cases / sizeof cases[0]; k++)
        for (int j = 0; j < 3; j++) {
            robot_desc_t plant = ROBOT;
            const char *what = cases[k].what;
            scenario_config_t c;
            if (strcmp(what, "motor reversed") == 0 || strcmp(what, "both reversed") == 0)
                plant.motor_sign[j] = -1;
            if (strcmp(what, "encoder reversed") == 0 || strcmp(what, "both reversed") == 0)
                plant.encoder_sign[j] = -1;
            config(&c, &ROBOT, &plant, th);
            if (strcmp(what, "no stops") == 0)
                c.plant.stop[j][ROBOT.home[j]] += ROBOT.home[j] ? 3.0 : -3.0; /* nothing there */
            char spec[64], msg[200];
            if (strcmp(what, "motor open") == 0 || strcmp(what, "encoder dead") == 0) {
                snprintf(spec, sizeof spec, "%s:%d@0", strcmp(what, "motor open") == 0 ? "motor-open" : "encoder-stuck",
                         j + 1);
                assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
            }
            watch_t w;
            memset(&w, 0, sizeof w);
            scenario_hooks_t hooks = {watch_row, NULL, &w};
            scenario_result_t r;
            char err[300];
            assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
            const int refused = r.homing_result != RRR_OK && r.homing_result != RRR_E_STATE;
            const int cause_ok = cases[k].want == RRR_E__COUNT ? refused : r.homing_result == cases[k].want;
            const int joint_ok = cases[k].want == RRR_E__COUNT || r.homing_joint == j + 1;
            print_message("%-16s joint %d: %s (joint %d) at %.2f s, the platform moved %.2f mm before the outputs "
                          "went off\n",
                          what, j + 1, r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result),
                          r.homing_joint, r.sim_seconds, 1e3 * w.moved);
            if (!cause_ok || !joint_ok) {
                bad++;
                continue;
            }
            if (cases[k].want != RRR_E__COUNT) /* step 1's refusals, before the legs travel */
                worst = fmax(worst, w.moved);
        }
    print_message("wiring: step 1's refusals moved the platform at most %.2f mm (bound %.0f mm)\n", 1e3 * worst,
                  1e3 * WIRING_MOVE_MAX);
    assert_int_equal(bad, 0);
    assert_true(worst < WIRING_MOVE_MAX);
}

/* A robot wired reversed (a motor, an encoder, both; on each joint) and a controller told so (the
 * robot file's wiring, controller and plant alike): it homes as the robot wired the normal way
 * does, every reference within a count of the truth, and a PD move from the park pose reaches its
 * target as the normal robot's does; the paper's circle after homing crosses index positions on
 * every joint without a fault, and a counter that jumped is caught at the next index edge as on
 * the normal robot (the index latch turned round with the counts). */
typedef struct {
    const char *what;
    int motor, encoder; /* reversed */
} reversal_t;

static const reversal_t REVERSALS[] = {{"motor reversed", 1, 0}, {"encoder reversed", 0, 1}, {"both reversed", 1, 1}};

static robot_desc_t reversed(const reversal_t *k, int j)
{
    robot_desc_t d = ROBOT;
    d.motor_sign[j] = k->motor ? -1 : 1;
    d.encoder_sign[j] = k->encoder ? -1 : 1;
    return d;
}

/* Homing, then a 2 s PD move from the park pose to the PD scenario's target. */
static void move_after_homing(const robot_desc_t *d, scenario_result_t *r)
{
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183}; /* the PD scenario's start */
    scenario_config_t c;
    config_kind(&c, d, NULL, th, SCEN_PD);
    c.traj.kind = RRR_TRAJ_MINJERK;
    c.traj.T = RR(2.0);
    c.duration = 3.0;
    char err[300];
    assert_int_equal(scenario_run(&c, r, NULL, err, sizeof err), 0);
}

static void test_wiring_told(void **st)
{
    (void)st;
    scenario_result_t n;
    move_after_homing(&ROBOT, &n);
    print_message("wired the normal way: homed at %.3f s, references %.2f %.2f %.2f counts; the move's final error "
                  "%.4f mm\n",
                  n.homing_time, n.reference_error_counts[0], n.reference_error_counts[1], n.reference_error_counts[2],
                  1e3 * n.final_pos_err);
    assert_int_equal(n.homing_result, RRR_OK);
    assert_int_equal(n.start_result, RRR_OK);
    assert_int_equal(n.fault, RRR_OK);
    assert_true(n.final_pos_err < 1e-4);
    for (unsigned k = 0; k < sizeof REVERSALS / sizeof REVERSALS[0]; k++)
        for (int j = 0; j < 3; j++) {
            const robot_desc_t d = reversed(&REVERSALS[k], j);
            scenario_result_t r;
            move_after_homing(&d, &r);
            print_message("%-16s joint %d, the controller told: %s at %.3f s, references %.2f %.2f %.2f counts; the "
                          "move's final error %.4f mm, %.2g rad, settled at %.3f s (%s)\n",
                          REVERSALS[k].what, j + 1, r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result),
                          r.homing_time, r.reference_error_counts[0], r.reference_error_counts[1],
                          r.reference_error_counts[2], 1e3 * r.final_pos_err, r.final_phi_err, r.settle_time,
                          r.fault == RRR_OK ? "no fault" : rrr_strerror(r.fault));
            assert_int_equal(r.homing_result, RRR_OK);
            for (int i = 0; i < 3; i++)
                assert_true(fabs(r.reference_error_counts[i]) <= 1.0);
            assert_true(fabs(r.homing_time - n.homing_time) < 0.01);
            assert_int_equal(r.start_result, RRR_OK);
            assert_int_equal(r.fault, RRR_OK);
            /* the move as the normal robot's: its final error, its settling (a reading turned
             * round rounds once more: in double the same run within 1e-12; in float and fixed
             * point a reading may change a tick apart, and the hold probe, which starts 50 ms
             * after a joint's own last change (probe.h), then be under way at the end in one run
             * and not in the other: its 4 counts are about 0.05 mm at the platform) */
            assert_true(r.final_pos_err < 1e-4);
            assert_true(fabs(r.final_pos_err - n.final_pos_err) <= TOL3(1e-9, 6e-5, 6e-5));
            assert_true(fabs(r.final_phi_err - n.final_phi_err) <= TOL3(1e-9, 5e-4, 5e-4)); /* its 3e-4 rad */
            assert_true(r.settle_time >= 0 && fabs(r.settle_time - n.settle_time) <= TOL3(1e-9, 0.05, 0.05));
        }
    /* the index while homed, the encoder reversed on each joint: the circle crosses index positions
     * without a fault; a 5-count jump of the counter is caught at the next edge, naming the joint */
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    double at = 14.0; /* the glitch: 0.87 s into the circle, from the fault-free run's homing */
    int by_index = 0;
    for (int j = 0; j < 3; j++)
        for (int glitch = 0; glitch < 2; glitch++) {
            const robot_desc_t d = reversed(&REVERSALS[1], j);
            scenario_config_t c;
            config_kind(&c, &d, NULL, th, SCEN_PID);
            c.duration = 6.0;
            if (glitch) {
                char spec[64], msg[200];
                snprintf(spec, sizeof spec, "encoder-glitch=5:%d@%.4f", j + 1, at);
                assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
            }
            scenario_result_t r;
            char err[300];
            assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
            print_message("encoder reversed joint %d, the controller told: the circle after homing%s: %s at %.3f s\n",
                          j + 1, glitch ? " with a glitch" : "", r.fault == RRR_OK ? "no fault" : rrr_strerror(r.fault),
                          r.fault_time);
            assert_int_equal(r.homing_result, RRR_OK);
            if (!glitch) {
                assert_int_equal(r.fault, RRR_OK);
                at = r.homing_time + 0.87;
                continue;
            }
            /* at the next index edge, naming the joint; or at once by the drive observer, where the
             * circle's phase makes the jump motion the drive did not make (the fixed-point build) */
            assert_true(r.fault == RRR_E_LOST_COUNTS || (r.fault == RRR_E_DRIVE_RESIDUAL && r.fault_time < at + 0.05));
            if (r.fault == RRR_E_LOST_COUNTS) {
                assert_int_equal((int)lround(r.fault_value), j + 1);
                assert_true(r.fault_time > at);
                by_index++;
            }
        }
    assert_true(by_index >= 2);
}

/* A controller told of a reversal the robot does not have (a motor, an encoder, both; on each
 * joint): refused as a plant wired reversed whose controller was not told is (test_wiring_campaign),
 * a single reversal by the wiring check naming the joint before the legs travel, a double one by
 * a later step. */
static void test_wiring_believed_wrongly(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183}; /* the PD scenario's start */
    int bad = 0;
    double worst = 0;
    for (unsigned k = 0; k < sizeof REVERSALS / sizeof REVERSALS[0]; k++)
        for (int j = 0; j < 3; j++) {
            const robot_desc_t d = reversed(&REVERSALS[k], j);
            scenario_config_t c;
            config(&c, &d, &ROBOT, th); /* the controller believes d; the plant is wired the normal way */
            watch_t w;
            scenario_result_t r;
            (void)watched_run(&c, &w, &r);
            const int single = REVERSALS[k].motor != REVERSALS[k].encoder;
            const int refused = r.homing_result != RRR_OK && r.homing_result != RRR_E_STATE;
            const int ok = single ? r.homing_result == RRR_E_WIRING_REVERSED && r.homing_joint == j + 1 : refused;
            print_message("%-16s joint %d, the robot not: %s (joint %d) at %.2f s, the platform moved %.2f mm\n",
                          REVERSALS[k].what, j + 1, r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result),
                          r.homing_joint, r.sim_seconds, 1e3 * w.moved);
            bad += !ok;
            if (single)
                worst = fmax(worst, w.moved);
        }
    assert_int_equal(bad, 0);
    assert_true(worst < WIRING_MOVE_MAX);
}

/* A wiring sign neither 1 nor -1 in the controller's configuration (a robot file's reader allows
 * none, robots/README.md; code may set one): the run is refused before it starts, its words
 * naming the joint and the sign. */
static void test_wiring_signs_refused(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    static const struct {
        int joint, encoder, value;
        const char *words;
    } bad[] = {{1, 0, 0, "wiring: joint 2's motor_sign is 0: each motor's and encoder's sign must be 1 or -1"},
               {2, 1, 2, "wiring: joint 3's encoder_sign is 2: each motor's and encoder's sign must be 1 or -1"},
               {0, 1, -3, "wiring: joint 1's encoder_sign is -3"}};
    for (unsigned k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        scenario_config_t c;
        config(&c, &ROBOT, NULL, th);
        int8_t *sign = bad[k].encoder ? c.rt.wiring.encoder_sign : c.rt.wiring.motor_sign;
        sign[bad[k].joint] = (int8_t)bad[k].value;
        assert_int_equal(rrr_config_check(&c.rt), RRR_E_CONFIG);
        char err[300];
        assert_int_equal(scenario_check(&c, err, sizeof err), -1);
        print_message("refused: %s\n", err);
        assert_non_null(strstr(err, bad[k].words));
        scenario_result_t r;
        assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), -1);
    }
}

/* A robot on its jig (no homing: the readings are the joint angles), an encoder wired reversed and
 * the controller told: the reading turned round is the joint's angle within half a count, as the
 * normal encoder's (its count's middle, not a count below it: wiring.h), and the PD step as the
 * normal robot's. */
typedef struct {
    double worst; /* |the reading - the motor's angle| [counts] */
} jig_watch_t;

static void jig_row(void *user, const scenario_row_t *r)
{
    jig_watch_t *w = user;
    if (!r->rt)
        return;
    for (int i = 0; i < 3; i++)
        w->worst = fmax(w->worst, fabs(rr_to_double(r->rt->theta[i]) - r->q[i]) * 100000 / (2 * M_PI));
}

static void test_wiring_told_on_the_jig(void **st)
{
    (void)st;
    scenario_result_t n;
    for (int k = 0; k < 4; k++) { /* the normal wiring, then each joint's encoder and motor reversed */
        robot_desc_t d;
        robot_paper(&d);
        if (k > 0)
            d.encoder_sign[k - 1] = d.motor_sign[(k + 1) % 3] = -1;
        scenario_config_t c;
        scenario_default(&c, SCEN_PD);
        robot_to_model(&d, &c.model);
        robot_to_wiring(&d, &c.rt.wiring);
        robot_to_plant(&d, &c.plant);
        robot_to_sim_encoders(&d, &c.hal);
        c.hal.counts_per_rev = d.counts_per_rev;
        jig_watch_t w = {0};
        scenario_hooks_t hooks = {jig_row, NULL, &w};
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
        print_message("on the jig, %s: the reading within %.3f counts of the joint; the step's final error %.4f mm, "
                      "settled at %.3f s\n",
                      k ? "an encoder and a motor reversed, told" : "wired the normal way", w.worst,
                      1e3 * r.final_pos_err, r.settle_time);
        assert_int_equal(r.fault, RRR_OK);
        assert_true(w.worst <= 0.5 + TOL3(1e-6, 0.01, 0.03)); /* the angle's own rounding (Q12.19: 0.03 count) */
        if (k == 0) {
            n = r;
            continue;
        }
        /* as test_wiring_told: the hold probe may be under way at the end in one run only */
        assert_true(fabs(r.final_pos_err - n.final_pos_err) <= TOL3(1e-9, 6e-5, 6e-5));
        assert_true(r.settle_time >= 0 && fabs(r.settle_time - n.settle_time) <= TOL3(1e-9, 0.05, 0.05));
    }
}

/* The commands around homing: ARM before it is "not homed"; HOME without referencing is refused;
 * STOP during homing goes back to BOOT; a homing fault clears to BOOT; HOME again re-homes. */
typedef struct {
    int step;
    rrr_err_t got[8];
} script_t;

static void script(void *user, rrr_runtime_t *rt, double t)
{
    script_t *s = user;
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    if (s->step == 0 && t > 0.5) { /* homing: STOP ends it */
        cmd.type = RRR_CMD_STOP;
        s->got[0] = rrr_runtime_command(rt, &cmd);
        s->got[1] = (rrr_err_t)rt->safety.mode;
        cmd.type = RRR_CMD_ARM;
        s->got[2] = rrr_runtime_command(rt, &cmd);
        cmd.type = RRR_CMD_HOME;
        s->got[3] = rrr_runtime_command(rt, &cmd);
        s->step = 1;
    } else if (s->step == 1 && rt->safety.mode == RRR_MODE_IDLE) { /* homed again: arm, then home again */
        cmd.type = RRR_CMD_ARM;
        s->got[4] = rrr_runtime_command(rt, &cmd);
        cmd.type = RRR_CMD_HOME;
        s->got[5] = rrr_runtime_command(rt, &cmd); /* not while armed */
        cmd.type = RRR_CMD_DISARM;
        (void)rrr_runtime_command(rt, &cmd);
        cmd.type = RRR_CMD_HOME;
        s->got[6] = rrr_runtime_command(rt, &cmd); /* from IDLE: the pose is forgotten */
        s->got[7] = (rrr_err_t)rt->est_valid;
        s->step = 2;
    }
}

static void test_homing_commands(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    scenario_config_t c;
    config(&c, &ROBOT, NULL, th);
    c.duration = 20.0; /* the run HOMEs at its start; the script stops it, homes again, arms, ... */
    script_t s;
    memset(&s, 0, sizeof s);
    scenario_hooks_t hooks = {NULL, script, &s};
    scenario_result_t r;
    char err[300];
    assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
    assert_int_equal(s.step, 2);
    assert_int_equal(s.got[0], RRR_OK);
    assert_int_equal(s.got[1], RRR_MODE_BOOT);
    assert_int_equal(s.got[2], RRR_E_NOT_HOMED);
    assert_int_equal(s.got[3], RRR_OK);
    assert_int_equal(s.got[4], RRR_OK);
    assert_int_equal(s.got[5], RRR_E_STATE);
    assert_int_equal(s.got[6], RRR_OK);
    assert_int_equal(s.got[7], 0);
    /* HOME on a robot without referencing */
    rrr_runtime_t *rt = test_malloc(sizeof *rt);
    scenario_config_t p;
    scenario_default(&p, SCEN_IDLE);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_HOME;
    sim_hal_t *hal = test_malloc(sizeof *hal);
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    assert_int_equal(plant_ik(&p.plant, p.x0, q), 0);
    assert_int_equal(sim_hal_init(hal, &p.hal, &p.plant, q, qd), 0);
    rrr_hal_t h = sim_hal_bind(hal);
    assert_int_equal(rrr_runtime_init(rt, &p.model, &p.rt, &h), RRR_OK);
    assert_int_equal(rrr_runtime_command(rt, &cmd), RRR_E_CONFIG);
    test_free(hal);
    test_free(rt);
}

/* The index while homed: the paper's circle after homing crosses index positions on every joint
 * without a fault; a counter that gained or lost a few counts (too few for the drive observer
 * to see) is caught at the next index edge, naming its joint, and the robot is no longer homed. */
static void test_index_while_running(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    int by_index = 0;
    double at = 14.0; /* the glitch: 0.87 s into the circle, from the fault-free run's homing */
    for (int k = 0; k <= 6; k++) {
        scenario_config_t c;
        config_kind(&c, &ROBOT, NULL, th, SCEN_PID);
        c.duration = 6.0;
        const int joint = (k - 1) % 3 + 1, counts = k <= 3 ? 5 : -4;
        if (k > 0) {
            char spec[64], msg[200];
            snprintf(spec, sizeof spec, "encoder-glitch=%d:%d@%.4f", counts, joint, at);
            assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
        }
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
        assert_int_equal(r.homing_result, RRR_OK);
        print_message("circle after homing%s: %s at %.3f s (value %g)\n", k ? " with a glitch" : "",
                      r.fault == RRR_OK ? "no fault" : rrr_strerror(r.fault), r.fault_time, r.fault_value);
        if (k == 0) {
            assert_int_equal(r.fault, RRR_OK);
            at = r.homing_time + 0.87;
            continue;
        }
        /* caught at the next index edge, naming the joint; or at once by the drive observer, where
         * the circle's phase makes the jump motion the drive did not make */
        assert_true(r.fault == RRR_E_LOST_COUNTS || (r.fault == RRR_E_DRIVE_RESIDUAL && r.fault_time < at + 0.01));
        if (r.fault == RRR_E_LOST_COUNTS) {
            assert_int_equal((int)lround(r.fault_value), joint);
            assert_true(r.fault_time > at);
            by_index++;
        }
    }
    assert_true(by_index >= 4); /* the index check's own share */
}

/* A plant with Coulomb friction (0.5 N m on each active joint), with backlash (2 mrad), and with
 * both, from starts across the workspace and on the stops: every homing succeeds, every reference
 * within one count of the truth (the counter's, on the motor), the working mode never changing. */
static void test_homing_friction_backlash(void **st)
{
    (void)st;
    static const struct {
        const char *what;
        double coulomb, backlash;
    } plants[] = {{"Coulomb friction 0.5 N m", 0.5, 0}, {"backlash 2 mrad", 0, 2e-3}, {"both", 0.5, 2e-3}};
    double starts[5][3] = {{2.15256558857, -2.7107049764, -0.921202447183}, {1.5, -2.9, 0.0}};
    const uint64_t saved = rng;
    rng = 0x5eedf41c7ULL; /* the campaign's draws stay as they were */
    for (int k = 2; k < 5; k++)
        draw_start(&ROBOT, starts[k]);
    rng = saved;
    int fails = 0;
    double emax = 0, pose = 0, tmax = 0;
    for (unsigned m = 0; m < sizeof plants / sizeof plants[0]; m++)
        for (int k = 0; k < 5; k++) {
            scenario_config_t c;
            config(&c, &ROBOT, NULL, starts[k]);
            for (int i = 0; i < 3; i++)
                c.plant.coulomb[i] = plants[m].coulomb, c.plant.backlash[i] = plants[m].backlash;
            c.hal.seed = (uint64_t)k + 1;
            watch_t w;
            scenario_result_t r;
            const double e = watched_run(&c, &w, &r);
            const int ok = r.homing_result == RRR_OK && e <= 1.0 && !w.mode_changed;
            print_message("%-24s from (%.3f, %.3f, %.3f): %s (joint %d) at %.2f s, references %.2f %.2f %.2f counts, "
                          "the estimate %.2f mm from the platform%s\n",
                          plants[m].what, starts[k][0], starts[k][1], starts[k][2],
                          r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result), r.homing_joint,
                          r.homing_time, r.reference_error_counts[0], r.reference_error_counts[1],
                          r.reference_error_counts[2], 1e3 * r.homing_pose_error,
                          w.mode_changed ? ", the working mode changed" : "");
            if (!ok) {
                fails++;
                continue;
            }
            emax = fmax(emax, e);
            pose = fmax(pose, r.homing_pose_error);
            tmax = fmax(tmax, r.homing_time);
        }
    print_message("friction and backlash: %d of 15 homings failed; references within %.2f counts, the estimate within "
                  "%.2f mm of the platform, homed by %.2f s\n",
                  fails, emax, 1e3 * pose, tmax);
    assert_int_equal(fails, 0);
}

/* A dead index, the true crossings of joint j's index positions (the plant's joint angle past
 * index_angle + k period) from the onset on: the first two. */
typedef struct {
    int j;
    double onset, low, period;
    long k;
    int n, started;
    double at[2], speed[2]; /* the crossings' times [s] and the joint's speed there [rad/s] */
    int step_at_onset;      /* homing's step at the onset */
} crossing_t;

static void crossing_row(void *user, const scenario_row_t *r)
{
    crossing_t *w = user;
    const long k = (long)floor((r->q[w->j] - w->low) / w->period);
    if (w->started && k != w->k && r->t >= w->onset && w->n < 2) {
        w->speed[w->n] = r->qdot[w->j];
        w->at[w->n++] = r->t;
    }
    w->k = k;
    w->started = 1;
    if (r->rt && r->t <= w->onset)
        w->step_at_onset = (int)r->rt->homing.step;
}

static void crossing_init(crossing_t *w, const scenario_config_t *c, int j, double onset)
{
    memset(w, 0, sizeof *w);
    w->j = j;
    w->onset = onset;
    w->period = c->hal.index_period[j];
    /* the pulse's lower end (sim_hal.c, index_low): the sim's own index periods */
    w->low = c->hal.index_angle[j] - (c->hal.index_from_above[j] ? 0.5 * M_PI / (double)c->hal.counts_per_rev : 0.0);
    w->at[0] = w->at[1] = -1;
}

/* A dead index (index-dead): after homing, the circle's next crossing of an index position on the
 * joint finds no edge there: "encoder lost counts" naming the joint, within one crossing; during
 * homing (before step 3 meets the index) step 3 finds none: "no index edge" naming the joint. */
static void test_index_dead(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    for (int j = 0; j < 3; j++) {
        scenario_config_t c;
        config_kind(&c, &ROBOT, NULL, th, SCEN_PID);
        c.duration = 6.0;
        char spec[64], msg[200];
        snprintf(spec, sizeof spec, "index-dead:%d@14", j + 1); /* homed by 13.5 s */
        assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
        crossing_t w;
        crossing_init(&w, &c, j, 14.0);
        scenario_hooks_t hooks = {crossing_row, NULL, &w};
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
        assert_int_equal(r.homing_result, RRR_OK);
        print_message("index dead on joint %d at 14 s (homed at %.3f s): %s (value %g) at %.3f s; the joint crossed "
                      "an index position at %.3f s at %.3f rad/s: %.1f ms after the crossing\n",
                      j + 1, r.homing_time, r.fault == RRR_OK ? "no fault" : rrr_strerror(r.fault), r.fault_value,
                      r.fault_time, w.at[0], w.speed[0], 1e3 * (r.fault_time - w.at[0]));
        assert_true(r.homing_time < 14.0);
        assert_int_equal(r.fault, RRR_E_LOST_COUNTS);
        assert_int_equal((int)lround(r.fault_value), j + 1);
        assert_true(w.at[0] > 14.0 && r.fault_time >= w.at[0]);
        assert_true(w.at[1] < 0 || r.fault_time <= w.at[1]); /* within one crossing */
    }
    for (int j = 0; j < 3; j++) {
        scenario_config_t c;
        config(&c, &ROBOT, NULL, th);
        char spec[64], msg[200];
        snprintf(spec, sizeof spec, "index-dead:%d@5", j + 1);
        assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
        crossing_t w;
        crossing_init(&w, &c, j, 5.0);
        scenario_hooks_t hooks = {crossing_row, NULL, &w};
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
        print_message("index dead on joint %d at 5 s (homing in step %d then): %s (joint %d) at %.3f s\n", j + 1,
                      w.step_at_onset, r.homing_result == RRR_OK ? "homed" : rrr_strerror(r.homing_result),
                      r.homing_joint, r.sim_seconds);
        assert_true(w.step_at_onset < RRR_HOMING_TO_INDEX);
        assert_int_equal(r.homing_result, RRR_E_HOME_NO_INDEX);
        assert_int_equal(r.homing_joint, j + 1);
    }
}

/* Coarse encoders (2,000 to 5,000 counts a joint turn, 200 to 500 a motor turn): homing parks a
 * joint within a count of its index, maybe inside the quarter-count pulse, which gives no new
 * edge whichever way the joint leaves it. A step or a move from the park (drawn toward the paper's
 * workspace, at 500 to 2000 Hz) may then take the joint back over the position, toward its stop:
 * that is the crossing whose edge homing saw (rrr_rt_index_start), not one that needs an edge of
 * its own. Before, 11 of 600 such runs at 2,000 to 10,000 counts faulted "encoder lost counts"
 * 16 ms to 0.8 s after homing (none at 20,000 and more). */
static void test_index_coarse_encoders(void **st)
{
    (void)st;
    static const int32_t counts[] = {2000, 4000, 4100, 5000};
    static const double rates[] = {500, 1000, 2000};
    test_rng_t g;
    test_rng_seed(&g, 0x1D8C0A25ULL);
    const int runs = 80;
    int judged = 0, trips = 0;
    for (int k = 0; k < runs; k++) {
        double th[3];
        for (int ok = 0; !ok;) { /* as draw_start, from the local generator */
            plant_params_t p;
            robot_to_plant(&ROBOT, &p);
            const double x[3] = {test_rng_uniform(&g, 0.2, 0.6), test_rng_uniform(&g, 0.3, 0.6),
                                 test_rng_uniform(&g, -0.3, 0.3)};
            double q[PLANT_NQ];
            ok = plant_ik(&p, x, q) == 0;
            for (int i = 0; ok && i < 3; i++)
                ok = q[i] > ROBOT.stop[i][0] + 0.08 && q[i] < ROBOT.stop[i][1] - 0.08;
            memcpy(th, q, sizeof th);
        }
        scenario_config_t c;
        config_kind(&c, &ROBOT, NULL, th, SCEN_PD);
        c.duration = 0.5;
        c.hal.counts_per_rev = counts[(int)test_rng_uniform(&g, 0, 4)];
        c.rt.tick_hz = rr_from_double(rates[(int)test_rng_uniform(&g, 0, 3)]);
        c.hal.seed = 1 + (uint64_t)test_rng_uniform(&g, 0, 1e6);
        const double x1[3] = {test_rng_uniform(&g, 0.40, 0.60), test_rng_uniform(&g, 0.34, 0.54),
                              test_rng_uniform(&g, -0.05, 0.25)};
        for (int i = 0; i < 3; i++)
            c.traj.x1[i] = rr_from_double(x1[i]);
        const int move = test_rng_uniform(&g, 0, 1) < 0.5;
        const double T = test_rng_uniform(&g, 0.3, 1.0);
        if (move) {
            c.traj.kind = RRR_TRAJ_MINJERK;
            c.traj.T = rr_from_double(T);
        }
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
        char desc[300], mv[32] = "";
        if (move)
            snprintf(mv, sizeof mv, " --move %.4f", T);
        snprintf(desc, sizeof desc,
                 "--scenario pd --robot robots/paper-referenced.yaml --home --start-joints %.9f,%.9f,%.9f --xd "
                 "%.4f,%.4f,%.4f%s --duration 0.5 --counts %ld --tick-hz %.0f --seed %llu",
                 th[0], th[1], th[2], x1[0], x1[1], x1[2], mv, (long)c.hal.counts_per_rev, rr_to_double(c.rt.tick_hz),
                 (unsigned long long)c.hal.seed);
        if (r.homing_result != RRR_OK)
            fail_msg("run %d (rrr-sim %s): homing: %s", k, desc, rrr_strerror(r.homing_result));
        if (r.start_result != RRR_OK)
            continue; /* a target the motion's checks refuse from the park */
        judged++;
        if (r.fault != RRR_OK) {
            trips++;
            print_message("coarse encoders after homing: false trip in run %d (rrr-sim %s): %s (value %g) %.3f s "
                          "after homing\n",
                          k, desc, rrr_strerror(r.fault), r.fault_value, r.fault_time - r.homing_time);
        }
    }
    print_message("coarse encoders after homing: %d steps and moves judged of %d, %d false trips\n", judged, runs,
                  trips);
    assert_true(judged >= runs * 3 / 4);
    assert_int_equal(trips, 0);
}

/* A referenced robot started on its jig (no --home: the readings are the joint angles), homed by
 * a HOME command: the run's record of the reference against the truth holds there too. */
static void home_at_start(void *user, rrr_runtime_t *rt, double t)
{
    int *sent = user;
    if (*sent || t < 0.1)
        return;
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_HOME;
    assert_int_equal(rrr_runtime_command(rt, &cmd), RRR_OK);
    *sent = 1;
}

static void test_homing_from_the_jig(void **st)
{
    (void)st;
    scenario_config_t c;
    scenario_default(&c, SCEN_IDLE);
    robot_to_model(&ROBOT, &c.model);
    robot_to_homing(&ROBOT, &c.rt.homing);
    robot_to_plant(&ROBOT, &c.plant);
    robot_to_sim_encoders(&ROBOT, &c.hal);
    c.hal.counts_per_rev = ROBOT.counts_per_rev;
    c.duration = 25.0;
    int sent = 0;
    scenario_hooks_t hooks = {NULL, home_at_start, &sent};
    scenario_result_t r;
    char err[300];
    assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
    print_message("homed from the jig by a command: %s at %.3f s, references %.2f %.2f %.2f counts\n",
                  rrr_strerror(r.homing_result), r.homing_time, r.reference_error_counts[0],
                  r.reference_error_counts[1], r.reference_error_counts[2]);
    assert_int_equal(r.homing_result, RRR_OK);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(r.reference_error_counts[i]) <= 1.0);
}

/* The checks of time hold while homing drives: a late tick (an overrun past --missed-max) and a
 * heartbeat that stopped are faults during homing as they are while armed; the robot is then not
 * homed, CLEAR goes to BOOT and HOME homes it again. */
static void test_homing_time_faults(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    for (int k = 0; k < 2; k++) {
        scenario_config_t c;
        config(&c, &ROBOT, NULL, th);
        char spec[64], msg[200];
        if (k == 0) {
            snprintf(spec, sizeof spec, "overrun=1.9:1@5");
            assert_int_equal(fault_spec_parse(&c.hal, spec, msg, sizeof msg), 0);
        } else {
            c.rt.heartbeat_time = RR(0.5);
        }
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, NULL, err, sizeof err), 0);
        print_message("homing with %s: %s at %.3f s\n",
                      k ? "a heartbeat of 0.5 s and no command" : "a 1.9 ms late tick", rrr_strerror(r.homing_result),
                      r.fault_time);
        assert_int_equal(r.homing_result, k ? RRR_E_HEARTBEAT : RRR_E_OVERRUN);
        assert_true(r.fault_time >= (k ? 0.5 : 5.0) && r.fault_time < (k ? 0.6 : 5.01));
    }
}

/* Step 2's time bound: a joint that neither stalls nor travels its span (here one the velocity
 * loop brings only to 0.35 of its speed toward its stop, the others at their stops) is refused
 * "no end stop" once the time its span (and a tenth) takes at half the speed, and a second, is
 * past, before it would have travelled the span; one that comes to 0.6 of its speed travels
 * the span first. Fed the readings directly, from step 2's start. */
static void test_to_stops_time_bound(void **st)
{
    (void)st;
    rrr_homing_config_t cfg;
    robot_to_homing(&ROBOT, &cfg);
    rrr_model_t m;
    robot_to_model(&ROBOT, &m);
    const real_t h = RR(0.001);
    for (int k = 0; k < 2; k++) {
        const double frac = k ? 0.6 : 0.35;
        rrr_homing_t hm;
        rrr_homing_start(&hm, &cfg);
        hal_joints_t j;
        memset(&j, 0, sizeof j);
        j.has_index = 1;
        j.rad_per_count = rr_from_double(2.0 * M_PI / 100000.0);
        real_t theta[RRR_NLEG], thetadot[RRR_NLEG], u[RRR_NLEG];
        for (int i = 0; i < RRR_NLEG; i++) /* half way between the stops */
            theta[i] = rr_mul(RR(0.5), rr_add(cfg.stop[i][0], cfg.stop[i][1])), thetadot[i] = RR(0.0);
        hm.step = RRR_HOMING_TO_STOPS;
        hm.phase = 0;
        hm.t = RR(0.0);
        for (int i = 0; i < RRR_NLEG; i++)
            hm.slow[i] = hm.ui[i] = RR(0.0), hm.at[i] = 0, hm.theta0[i] = theta[i];
        rrr_homing_trace_start(&hm.trace, theta);
        const double dir = cfg.home[0] ? 1.0 : -1.0, v = frac * rr_to_double(cfg.speed[0]);
        const double span = 1.1 * rr_to_double(rr_sub(cfg.stop[0][1], cfg.stop[0][0]));
        const double bound = 1.0 + 2.0 * span / rr_to_double(cfg.speed[0]);
        rrr_err_t e = RRR_OK;
        double t = 0.0;
        while (e == RRR_OK && t < 4.0 * bound) {
            thetadot[0] = rr_from_double(dir * v);
            theta[0] = rr_add(theta[0], rr_mul(h, thetadot[0]));
            e = rrr_homing_update(&hm, &m, &j, theta, thetadot, h, u);
            t += 0.001;
        }
        const double travel = fabs(rr_to_double(rr_sub(theta[0], hm.theta0[0])));
        print_message("step 2, joint 1 at %.2f of its speed: %s (joint %d) at %.2f s, %.2f rad of a %.2f rad span; "
                      "the bound %.2f s\n",
                      frac, rrr_strerror(e), hm.fail_joint + 1, t, travel, span, bound);
        assert_int_equal(e, RRR_E_HOME_NO_STOP);
        assert_int_equal(hm.fail_joint, 0);
        if (k == 0) {
            assert_true(fabs(t - bound) < 0.01);
            assert_true(travel < span);
        } else {
            assert_true(t < bound && travel >= span - 1e-3);
        }
    }
}

/* ESTOP during homing, in each of its steps (the wiring pulse, on the way to the stops, on the
 * way to the index): the outputs off from the next tick on and held off, the mode ESTOP, ARM and
 * HOME refused until CLEAR, which goes to BOOT (homing forgot the pose; none was known), and a
 * HOME then homes from where the robot stopped. */
typedef struct {
    double estop_at;
    int step_at;        /* the homing step the ESTOP came in */
    int done, on_after; /* the CLEAR and HOME sent; ticks with an output on after the ESTOP */
    rrr_err_t got[4];   /* ARM, HOME in ESTOP; CLEAR; HOME after */
    int mode_clear;     /* the mode after the CLEAR */
    double estop_t;
    double homed_t; /* when the second HOME ended homed (IDLE, referenced) */
    int started;    /* the first HOME sent */
} estop_script_t;

static void estop_between(void *user, rrr_runtime_t *rt, double t)
{
    estop_script_t *s = user;
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    if (!s->started) { /* the HOME, as a command: the run goes on after homing's end */
        cmd.type = RRR_CMD_HOME;
        assert_int_equal(rrr_runtime_command(rt, &cmd), RRR_OK);
        s->started = 1;
    } else if (s->estop_t == 0.0 && t >= s->estop_at) {
        s->step_at = (int)rt->homing.step;
        cmd.type = RRR_CMD_ESTOP;
        assert_int_equal(rrr_runtime_command(rt, &cmd), RRR_OK);
        s->estop_t = t;
        cmd.type = RRR_CMD_ARM;
        s->got[0] = rrr_runtime_command(rt, &cmd);
        cmd.type = RRR_CMD_HOME;
        s->got[1] = rrr_runtime_command(rt, &cmd);
    } else if (s->done && s->homed_t == 0.0 && rt->referenced && rt->est_valid) {
        s->homed_t = t;
    } else if (s->estop_t > 0.0 && !s->done && t >= s->estop_t + 0.5) {
        cmd.type = RRR_CMD_CLEAR;
        s->got[2] = rrr_runtime_command(rt, &cmd);
        s->mode_clear = (int)rt->safety.mode;
        cmd.type = RRR_CMD_HOME;
        s->got[3] = rrr_runtime_command(rt, &cmd);
        s->done = 1;
    }
}

static void estop_row(void *user, const scenario_row_t *row)
{
    estop_script_t *s = user;
    if (s->estop_t > 0.0 && !s->done && row->t > s->estop_t + 1e-9)
        for (int i = 0; i < 3; i++)
            s->on_after += row->u[i] != 0.0;
}

static void test_estop_during_homing(void **st)
{
    (void)st;
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    static const double at[] = {0.3, 4.0, 11.0};
    int steps_seen = 0;
    for (int k = 0; k < 3; k++) {
        scenario_config_t c;
        config(&c, &ROBOT, NULL, th);
        c.home = 0, c.boot = 1; /* powered up there, in BOOT; the hook sends HOME */
        c.duration = 35.0;
        estop_script_t s;
        memset(&s, 0, sizeof s);
        s.estop_at = at[k];
        scenario_hooks_t hooks = {estop_row, estop_between, &s};
        scenario_result_t r;
        char err[300];
        assert_int_equal(scenario_run(&c, &r, &hooks, err, sizeof err), 0);
        print_message("ESTOP at %.1f s in homing step %d: ticks driven after it %d; ARM %s, HOME %s in ESTOP; CLEAR "
                      "%s to mode %d; HOME %s, homed again at %.2f s\n",
                      at[k], s.step_at, s.on_after, rrr_strerror(s.got[0]), rrr_strerror(s.got[1]),
                      rrr_strerror(s.got[2]), s.mode_clear, rrr_strerror(s.got[3]), s.homed_t);
        steps_seen |= 1 << s.step_at;
        assert_int_equal(s.on_after, 0);
        assert_true(s.got[0] != RRR_OK && s.got[1] != RRR_OK);
        assert_int_equal(s.got[2], RRR_OK);
        assert_int_equal(s.mode_clear, RRR_MODE_BOOT);
        assert_int_equal(s.got[3], RRR_OK);
        assert_true(s.homed_t > s.estop_t + 0.5);
        assert_int_equal(r.fault, RRR_OK);
    }
    /* the three ESTOPs came in the wiring check, on the way to the stops and to the index */
    assert_int_equal(steps_seen, (1 << RRR_HOMING_WIRING) | (1 << RRR_HOMING_TO_STOPS) | (1 << RRR_HOMING_TO_INDEX));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_homing_campaign),
        cmocka_unit_test(test_homing_from_anywhere),
        cmocka_unit_test(test_homing_from_the_stops),
        cmocka_unit_test(test_index_while_running),
        cmocka_unit_test(test_wiring_campaign),
        cmocka_unit_test(test_homing_commands),
        cmocka_unit_test(test_homing_time_faults),
        cmocka_unit_test(test_to_stops_time_bound),
        cmocka_unit_test(test_estop_during_homing),
        cmocka_unit_test(test_homing_from_the_jig),
        cmocka_unit_test(test_index_dead),
        cmocka_unit_test(test_homing_friction_backlash),
        cmocka_unit_test(test_wiring_told),
        cmocka_unit_test(test_wiring_believed_wrongly),
        cmocka_unit_test(test_wiring_told_on_the_jig),
        cmocka_unit_test(test_wiring_signs_refused),
        cmocka_unit_test(test_index_coarse_encoders),
    };
    return cmocka_run_group_tests_name("homing", tests, setup, NULL);
}
