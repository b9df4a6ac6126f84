/* The live robot: commands that reach a running loop after rests and holds of several lengths, in
 * the closed loop (the idle scenario with the between hook, as rrr-sim over LCM and the boards
 * apply commands: at tick boundaries). Every check whose state accumulates over time (the stale
 * reading, the tracking hold, the drive observer's still, drift and mean tests, the saturation
 * run) is exercised from every mode transition: IDLE, ARMED, a step, a move, a circle, a hold,
 * and ARM after CLEAR following every fault kind. Nominal sequences never trip and reach their
 * target; faults drawn at any onset after any rest, single and several at once, cost at most the
 * 5 mm bar against the same sequence without the fault.
 * RRR_LIVE_SEED and RRR_LIVE_RUNS change the draw. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fault_spec.h"
#include "robot_file.h"
#include "support.h"
#include "scenario.h"

#define BAR 5e-3    /* [m] */
#define MAXT 160001 /* ticks a run may record: 40 s at 4 kHz (homing's 13 to 20 s, then the sequence) */
#define MAXCMD 16
#if defined(__SANITIZE_ADDRESS__)
#define RUNS 12
#else
#define RUNS 120
#endif

static uint64_t rng;
static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
static void seed_rng(uint64_t salt)
{
    const char *s = getenv("RRR_LIVE_SEED");
    rng = s ? strtoull(s, NULL, 0) ^ salt : salt;
}

/* A command sequence, applied at the first tick boundary at or after each time. */
typedef struct {
    int n;
    double t[MAXCMD];
    rrr_cmd_t cmd[MAXCMD];
    rrr_err_t got[MAXCMD]; /* what rrr_runtime_command answered */
} script_t;

typedef struct {
    float xy[MAXT][2]; /* the platform at tick k; NaN at the ticks a run skipped */
    int n, off;        /* ticks recorded; the first tick whose frame has a fault (-1: never) */
    int last_mode;     /* the last frame's mode */
    double hz;
    script_t *s;
    int next;
    int homed; /* 1: the script's times count from homing's end (t0), which the run finds */
    double t0; /* where the script's times count from [s]: 0, or homing's end or the JIG (-1 until then) */
    /* a robot that powered up with no estimate (scenario boot): JIG at jig_t [s], its answer */
    const rrr_cmd_t *jig;
    double jig_t;
    rrr_err_t jig_got;
    int jig_sent;
    /* optional: called at every tick boundary with the runtime (after the script's commands) */
    void (*peek)(void *user, const rrr_runtime_t *rt, double t);
    void *peek_user;
} live_t;

static void record(void *user, const scenario_row_t *r)
{
    live_t *p = user;
    const long k = lround(r->t * p->hz);
    if (k < p->n || k >= MAXT)
        return;
    for (long i = p->n; i < k; i++)
        p->xy[i][0] = p->xy[i][1] = NAN;
    p->xy[k][0] = (float)r->q[6];
    p->xy[k][1] = (float)r->q[7];
    if (p->off < 0 && r->frame && r->frame->fault != RRR_OK)
        p->off = (int)k;
    if (r->frame)
        p->last_mode = r->frame->mode;
    p->n = (int)k + 1;
}

static void between(void *user, rrr_runtime_t *rt, double t)
{
    live_t *p = user;
    if (p->jig && !p->jig_sent && p->jig_t <= t + 1e-9) {
        p->jig_got = rrr_runtime_command(rt, p->jig);
        p->jig_sent = 1;
    }
    if (p->t0 < 0 && rt->referenced && rt->safety.mode == RRR_MODE_IDLE)
        p->t0 = t; /* homed or on its jig: the script starts */
    while (p->t0 >= 0 && p->next < p->s->n && p->t0 + p->s->t[p->next] <= t + 1e-9) {
        p->s->got[p->next] = rrr_runtime_command(rt, &p->s->cmd[p->next]);
        p->next++;
    }
    if (p->peek)
        p->peek(p->peek_user, rt, t);
}

static void add(script_t *s, double t, rrr_cmd_type_t type)
{
    if (s->n >= MAXCMD)
        fail_msg("script: more than %d commands", MAXCMD);
    memset(&s->cmd[s->n], 0, sizeof s->cmd[s->n]);
    s->t[s->n] = t;
    s->cmd[s->n].type = (uint8_t)type;
    s->got[s->n] = RRR_OK;
    s->n++;
}

static void add_setpoint(script_t *s, double t, const double pose[3], double move_time)
{
    add(s, t, RRR_CMD_SETPOINT);
    for (int i = 0; i < 3; i++)
        s->cmd[s->n - 1].pose[i] = rr_from_double(pose[i]);
    s->cmd[s->n - 1].move_time = rr_from_double(move_time);
}

static void add_circle(script_t *s, double t, double cx, double cy, double r, double w, double phi)
{
    add(s, t, RRR_CMD_CIRCLE);
    rrr_cmd_t *c = &s->cmd[s->n - 1];
    c->circle[0] = rr_from_double(cx), c->circle[1] = rr_from_double(cy);
    c->circle[2] = rr_from_double(r), c->circle[3] = rr_from_double(w);
    c->pose[2] = rr_from_double(phi);
}

static live_t ref, got;

/* The idle scenario at the PD's start pose (the paper's), with the law, duration and seed. */
static void live_config(scenario_config_t *c, rrr_law_t law, double duration, uint64_t seed)
{
    scenario_default(c, SCEN_IDLE);
    c->rt.law = law;
    c->duration = duration;
    c->hal.seed = seed;
}

static int run_live(const scenario_config_t *c, script_t *s, scenario_result_t *r, live_t *p)
{
    char err[256];
    p->n = 0;
    p->off = -1;
    p->next = 0;
    p->s = s;
    p->hz = rr_to_double(c->rt.tick_hz);
    p->homed = c->home;
    p->t0 = c->home || c->boot ? -1.0 : 0.0;
    p->jig_sent = 0;
    p->jig_got = RRR_OK;
    scenario_hooks_t hooks = {record, between, p};
    const int rc = scenario_run(c, r, &hooks, err, sizeof err);
    p->peek = NULL; /* the caller's, for this run only */
    p->jig = NULL;
    if (rc) {
        print_message("live: set-up refused: %s\n", err);
        return -1;
    }
    return 0;
}

/* Every command of a nominal sequence was accepted. */
static void assert_accepted(const script_t *s, const char *what)
{
    for (int k = 0; k < s->n; k++)
        if (s->got[k] != RRR_OK)
            fail_msg("%s: command %d (type %d at %.3f s) refused: %s", what, k, s->cmd[k].type, s->t[k],
                     rrr_strerror(s->got[k]));
}

static const double PD_TARGET[3] = {0.45, 0.51, 0.0};

/* The outside test's case: armed, at rest for a while, then the paper's step (and a move, and a
 * circle): every rest length from none to 3 s, both laws, ideal and encoder sensing. */
static void test_step_after_rest(void **st)
{
    (void)st;
    static const double rests[] = {0.0, 0.001, 0.01, 0.05, 0.099, 0.1, 0.101, 0.2, 0.5, 1.0, 3.0};
    int runs = 0;
    for (unsigned k = 0; k < sizeof rests / sizeof rests[0]; k++)
        for (int motion = 0; motion < 3; motion++) {
            scenario_config_t c;
            scenario_result_t r;
            script_t s = {0};
            const double t_arm = 0.3, t_go = t_arm + rests[k];
            live_config(&c, motion == 2 ? RRR_LAW_PID : RRR_LAW_PD, t_go + 2.5, 1 + k);
            c.hal.ideal_sensors = (k + (unsigned)motion) % 4 == 0;
            add(&s, t_arm, RRR_CMD_ARM);
            if (motion == 0)
                add_setpoint(&s, t_go, PD_TARGET, 0.0);
            else if (motion == 1)
                add_setpoint(&s, t_go, PD_TARGET, 1.0);
            else
                add_circle(&s, t_go, 0.30, 0.38, 0.06, 1.5707963267948966, 0.2); /* starts where the robot rests */
            if (run_live(&c, &s, &r, &got))
                fail_msg("refused");
            assert_accepted(&s, "step after rest");
            if (r.fault != RRR_OK)
                fail_msg("rest %g s, %s: fault %s at %.4f s (value %g)", rests[k],
                         motion == 0   ? "step"
                         : motion == 1 ? "move"
                                       : "circle",
                         rrr_strerror(r.fault), r.fault_time, r.fault_value);
            if (motion < 2)
                assert_true(r.final_pos_err < 1e-3);
            runs++;
        }
    print_message("step after rest: %d sequences, no fault, every target reached\n", runs);
}

/* How far the faulted run got from the fault-free one at the same ticks, from the onset t until
 * the outputs went off (the end when never) [m]. */
static double extra_deviation(double t, double hz, const scenario_result_t *rf)
{
    return scenario_extra_deviation(&got.xy[0][0], got.n, got.off, &ref.xy[0][0], ref.n, t, hz, rf);
}

/* How far the faulted run's platform went from where it stood at tick k, from then on until a
 * fault or the end [m]. */
static double still_from(long k)
{
    double far = 0;
    const long to = got.off >= 0 ? got.off : got.n - 1;
    if (k >= got.n)
        return 0;
    for (long i = k; i <= to && i < got.n; i++)
        far = fmax(far, hypot((double)got.xy[i][0] - got.xy[k][0], (double)got.xy[i][1] - got.xy[k][1]));
    return far;
}

static double log_uniform(double lo, double hi) { return lo * pow(hi / lo, uni()); }

/* Where a live sequence's motions go: the pose the robot rests at (a circle starts there), and
 * the boxes its first and second targets are drawn in (lowest corner, then span). */
typedef struct {
    double rest[3];
    double first[3][2], second[3][2];
} workspace_t;

/* the paper's PD start (the idle scenario's pose), its step's target inside the box */
static const workspace_t PAPER_WS = {
    {0.36, 0.38, 0.2}, {{0.34, 0.12}, {0.36, 0.14}, {-0.2, 0.4}}, {{0.36, 0.08}, {0.38, 0.08}, {-0.1, 0.3}}};

/* A live sequence drawn at random: IDLE for a rest, ARM, a hold, a motion (a step, a move, a
 * circle; every fourth, a second hold and a second setpoint after it), then a hold to the end.
 * The times of its events go to ev[] (arm, motion, motion's end, second setpoint): faults are
 * drawn around them. Returns the run's duration. */
enum { EV_ARM, EV_GO, EV_END, EV_SECOND, EV_START, EV_N };
static double draw_sequence(script_t *s, double ev[EV_N], double tail, const workspace_t *ws)
{
    memset(s, 0, sizeof *s);
    const double r0 = uni() < 0.2 ? 0.0 : log_uniform(0.001, 3.0);
    const double r1 = uni() < 0.2 ? 0.0 : log_uniform(0.001, 5.0);
    ev[EV_ARM] = 0.02 + r0;
    ev[EV_GO] = ev[EV_ARM] + r1;
    add(s, ev[EV_ARM], RRR_CMD_ARM);
    const int motion = (int)(3 * uni());
    double T = 0.0;
    if (motion == 2) { /* a circle that starts where the robot rests */
        const double r = 0.02 + 0.06 * uni(), w = (uni() < 0.5 ? -1 : 1) * (0.5 + 1.5 * uni());
        add_circle(s, ev[EV_GO], ws->rest[0] - r, ws->rest[1], r, w, ws->rest[2]); /* a circle starts at its angle 0 */
        T = 2 * M_PI / fabs(w);
    } else {
        double x[3];
        for (int i = 0; i < 3; i++)
            x[i] = ws->first[i][0] + ws->first[i][1] * uni();
        T = motion == 1 ? 0.3 + 1.2 * uni() : 0.0;
        add_setpoint(s, ev[EV_GO], x, T);
        T = T > 0 ? T : 0.5; /* a step settles in about 0.5 s */
    }
    ev[EV_END] = ev[EV_GO] + T;
    ev[EV_SECOND] = -1;
    double end = ev[EV_END];
    if (motion != 2 && uni() < 0.25) {
        double x[3];
        for (int i = 0; i < 3; i++)
            x[i] = ws->second[i][0] + ws->second[i][1] * uni();
        ev[EV_SECOND] = ev[EV_END] + log_uniform(0.01, 3.0);
        add_setpoint(s, ev[EV_SECOND], x, uni() < 0.5 ? 0.0 : 0.5 + uni());
        end = ev[EV_SECOND] + 1.5;
    }
    ev[EV_START] = -1; /* the robot's own start (homing's end), where there is one */
    return end + tail;
}

/* A fault drawn around one of the sequence's events (their times from t0, the script's start):
 * its spec in spec (several motors at once when the kind is "motors"), the onset returned (from
 * the run's start). */
static double draw_fault(scenario_config_t *c, const double ev[EV_N], double t0, double duration, char *what, size_t n)
{
    int e;
    const int n_ev = ev[EV_START] >= 0 ? EV_N : EV_START;
    do
        e = (int)(n_ev * uni());
    while (ev[e] < 0);
    /* onsets from the event's first tick on: a few ms, tens of ms, seconds */
    double t = ev[e] + (uni() < 0.5 ? log_uniform(0.0005, 0.1) : log_uniform(0.1, 5.0));
    if (t > duration - 0.3)
        t = ev[e] + log_uniform(0.0005, 0.05);
    t += t0;
    /* the referenced robot also: an index that stops latching (index-dead) */
    const int joint = 1 + (int)(3 * uni()), kind = (int)((c->hal.has_index ? 8 : 7) * uni());
    char spec[96];
    what[0] = 0;
    switch (kind) {
    case 0: snprintf(spec, sizeof spec, "encoder-stuck:%d@%.4f", joint, t); break;
    case 1: snprintf(spec, sizeof spec, "motor-open:%d@%.4f", joint, t); break;
    case 2:
        snprintf(spec, sizeof spec, "encoder-glitch=%.0f:%d@%.4f",
                 (uni() < 0.5 ? -1 : 1) * (1 + floor(pow(10, 4 * uni()))), joint, t);
        break;
    case 3: snprintf(spec, sizeof spec, "encoder-noise=%.1f:%d@%.4f", pow(10, 3.5 * uni()), joint, t); break;
    case 4: snprintf(spec, sizeof spec, "sink-fail:%d@%.4f", joint, t); break;
    case 5: snprintf(spec, sizeof spec, "overrun=%.2f:1@%.4f", 1.1 + 20 * uni(), t); break;
    case 7: snprintf(spec, sizeof spec, "index-dead:%d@%.4f", joint, t); break;
    default: {                             /* two or three motors at once: a lost bridge supply */
        const int skip = (int)(4 * uni()); /* 0..2: that joint keeps its motor; 3: all three */
        for (int j = 1; j <= 3; j++) {
            if (j - 1 == skip)
                continue;
            snprintf(spec, sizeof spec, "motor-open:%d@%.4f", j, t);
            char err[200];
            if (fault_spec_parse(&c->hal, spec, err, sizeof err))
                fail_msg("%s: %s", spec, err);
            strncat(what, " --inject ", n - strlen(what) - 1);
            strncat(what, spec, n - strlen(what) - 1);
        }
        return t;
    }
    }
    char err[200];
    if (fault_spec_parse(&c->hal, spec, err, sizeof err))
        fail_msg("%s: %s", spec, err);
    snprintf(what, n, " --inject %s", spec);
    return t;
}

/* robots/paper-referenced.yaml: a robot that powers up where it is and homes (setup) */
static robot_desc_t REF;

static int setup(void **st)
{
    (void)st;
    char err[600];
    if (robot_load("robots/paper-referenced.yaml", &REF, err, sizeof err)) {
        print_error("%s\n", err);
        return -1;
    }
    return 0;
}

/* Where homing parks the referenced robot (its index angles' pose), and targets toward the
 * paper's workspace from there, inside the soft joint limits (the stops). */
static const workspace_t HOMED_WS = {
    {0.596, 0.536, 0.138}, {{0.50, 0.10}, {0.44, 0.10}, {-0.05, 0.25}}, {{0.50, 0.08}, {0.45, 0.08}, {0.0, 0.2}}};

/* Joint angles the referenced robot powers up at: a pose drawn near the paper's PD start whose
 * joints lie 0.08 rad inside the stops. */
static void draw_start(double th[3])
{
    plant_params_t p;
    robot_to_plant(&REF, &p);
    for (;;) {
        const double x[3] = {0.30 + 0.12 * uni(), 0.34 + 0.10 * uni(), 0.3 * uni()};
        double q[PLANT_NQ];
        int ok = plant_ik(&p, x, q) == 0;
        for (int i = 0; ok && i < 3; i++)
            ok = q[i] > REF.stop[i][0] + 0.08 && q[i] < REF.stop[i][1] - 0.08;
        if (ok) {
            memcpy(th, q, 3 * sizeof *th);
            return;
        }
    }
}

/* The idle scenario on the referenced robot, powered up at th with its counters at 0: the run
 * HOMEs first, and the duration (and a script's times) count from homing's end. */
static void homed_config(scenario_config_t *c, rrr_law_t law, double duration, uint64_t seed, const double th[3])
{
    live_config(c, law, duration, seed);
    robot_to_model(&REF, &c->model);
    robot_to_homing(&REF, &c->rt.homing);
    robot_to_wiring(&REF, &c->rt.wiring);
    robot_to_plant(&REF, &c->plant);
    robot_to_sim_encoders(&REF, &c->hal);
    c->hal.counts_per_rev = REF.counts_per_rev;
    c->home = 1;
    c->start_joints = 1;
    memcpy(c->start_theta, th, sizeof c->start_theta);
}

/* A wiring drawn at random, the same in the robot (the simulated HAL's signs) and in what the
 * controller is told (its configuration): each motor and each encoder reversed one time in four.
 * Its words for a run's description (empty when all are as the robot file's). */
static void draw_wiring(scenario_config_t *c, char *words, size_t n)
{
    words[0] = 0;
    for (int i = 0; i < 3; i++) {
        const int ms = uni() < 0.25 ? -1 : 1, es = uni() < 0.25 ? -1 : 1;
        c->hal.motor_sign[i] = ms, c->hal.encoder_sign[i] = es;
        c->rt.wiring.motor_sign[i] = (int8_t)ms, c->rt.wiring.encoder_sign[i] = (int8_t)es;
    }
    if (c->hal.motor_sign[0] + c->hal.motor_sign[1] + c->hal.motor_sign[2] + c->hal.encoder_sign[0] +
            c->hal.encoder_sign[1] + c->hal.encoder_sign[2] <
        6)
        snprintf(words, n, ", wiring motor_sign [%d, %d, %d] encoder_sign [%d, %d, %d]", c->hal.motor_sign[0],
                 c->hal.motor_sign[1], c->hal.motor_sign[2], c->hal.encoder_sign[0], c->hal.encoder_sign[1],
                 c->hal.encoder_sign[2]);
}

/* The robots a live campaign runs on: the paper's on its jig with the estimate given (PLAIN);
 * the referenced robot after homing from a drawn start (HOMED); the paper's robot powered up with
 * no estimate, as a board after a reset, referenced by a JIG after a drawn rest (JIG). */
typedef enum { LIVE_PLAIN, LIVE_HOMED, LIVE_JIG } live_kind_t;

/* Random live sequences (rests, holds, motions), each run without and then with a fault drawn
 * around its events (from the first ms on; single, or several motors at once): no false trip,
 * every fault within the bar. HOMED and JIG also draw the faults around homing's end or the JIG,
 * and every other run a reversed wiring (the robot's and the controller's the same). */
static void live_campaign(live_kind_t kind, uint64_t salt, int runs)
{
    seed_rng(salt);
    static const char *const names[] = {"live campaign", "live campaign after homing", "live campaign after a JIG"};
    const char *name = names[kind];
    const int homed = kind == LIVE_HOMED;
    int trips = 0, caught = 0, judged = 0, refusals = 0;
    double worst = 0;
    char worst_what[1200] = "";
    for (int k = 0; k < runs; k++) {
        scenario_config_t c;
        scenario_result_t rr, rf;
        static script_t s, sf;
        double ev[EV_N], th[3];
        const rrr_law_t law = k % 2 ? RRR_LAW_PID : RRR_LAW_PD;
        const double duration = draw_sequence(&s, ev, 0.5 + 2 * uni(), kind == LIVE_HOMED ? &HOMED_WS : &PAPER_WS);
        const uint64_t seed = 1 + (uint64_t)(1000 * uni());
        double fc = 0; /* the referenced robot: every other run with Coulomb friction, its bound known */
        char wiring[120] = "", jig_words[160] = "";
        rrr_cmd_t jig;
        double jig_t = 0;
        if (homed) {
            draw_start(th);
            homed_config(&c, law, duration, seed, th);
            ev[EV_START] = 0.0;
            fc = (k / 2) % 2 ? uni() : 0.0;
            for (int i = 0; i < 3; i++)
                c.plant.coulomb[i] = fc, c.model.coulomb[i] = rr_from_double(fc);
        } else {
            live_config(&c, law, duration, seed);
            c.hal.ideal_sensors = kind == LIVE_PLAIN && k % 5 == 0;
        }
        if (kind == LIVE_JIG) { /* the jig's pose as the user gives it: within 0.3 mm and 1 mrad, or exact */
            c.boot = 1;
            jig_t = uni() < 0.2 ? 0.001 : log_uniform(0.001, 3.0); /* from the first reading on (tick 1) */
            c.duration += jig_t;
            memset(&jig, 0, sizeof jig);
            jig.type = RRR_CMD_JIG;
            const double off = uni() < 0.5 ? 0.0 : 1.0, a = 2 * M_PI * uni();
            const double x[3] = {c.x0[0] + off * 3e-4 * uni() * cos(a), c.x0[1] + off * 3e-4 * uni() * sin(a),
                                 c.x0[2] + off * 1e-3 * (2 * uni() - 1)};
            for (int i = 0; i < 3; i++)
                jig.pose[i] = rr_from_double(x[i]);
            ev[EV_START] = 0.0;
            snprintf(jig_words, sizeof jig_words, ", --boot, JIG %.5f,%.5f,%.5f at %.4f s (times from there)", x[0],
                     x[1], x[2], jig_t);
        }
        if (kind != LIVE_PLAIN && k % 2 == 0)
            draw_wiring(&c, wiring, sizeof wiring);
        ref.jig = kind == LIVE_JIG ? &jig : NULL, ref.jig_t = jig_t;
        if (run_live(&c, &s, &rr, &ref))
            fail_msg("refused");
        char desc[600];
        int at =
            snprintf(desc, sizeof desc, "run %d: %s, seed %llu, %s sensors%s%s", k, law == RRR_LAW_PD ? "pd" : "pid",
                     (unsigned long long)c.hal.seed, c.hal.ideal_sensors ? "ideal" : "encoder", wiring, jig_words);
        if (kind == LIVE_JIG && (ref.jig_got != RRR_OK || ref.t0 < 0))
            fail_msg("%s: the JIG was refused: %s", desc, rrr_strerror(ref.jig_got));
        if (homed) {
            at += snprintf(desc + at, sizeof desc - (size_t)at, ", --coulomb %.3f", fc);
            if (rr.homing_result != RRR_OK || ref.t0 < 0)
                fail_msg("%s: homing from %.4f, %.4f, %.4f: %s", desc, th[0], th[1], th[2],
                         rrr_strerror(rr.homing_result));
            at += snprintf(desc + at, sizeof desc - (size_t)at,
                           ", from %.4f,%.4f,%.4f homed at %.4f s (times from there)", th[0], th[1], th[2], ref.t0);
        }
        snprintf(desc + at, sizeof desc - (size_t)at, ", arm %.4f go %.4f end %.4f second %.4f, %.2f s", ev[EV_ARM],
                 ev[EV_GO], ev[EV_END], ev[EV_SECOND], duration);
        int refused = 0;
        for (int i = 0; i < s.n; i++)
            refused |= s.got[i] != RRR_OK;
        if (refused) /* a drawn target the checks refuse before moving: no run to judge */
            continue;
        if (rr.fault != RRR_OK) {
            trips++;
            print_message("live: false trip: %s at %.4f s (value %g), %s\n", rrr_strerror(rr.fault), rr.fault_time,
                          rr.fault_value, desc);
            continue;
        }
        char what[300];
        sf = s;
        const double t = draw_fault(&c, ev, ref.t0, duration, what, sizeof what);
        got.jig = kind == LIVE_JIG ? &jig : NULL, got.jig_t = jig_t;
        if (run_live(&c, &sf, &rf, &got))
            fail_msg("refused");
        if (kind == LIVE_JIG && got.jig_got != RRR_OK)
            fail_msg("%s%s: the JIG was refused: %s", desc, what, rrr_strerror(got.jig_got));
        judged++;
        caught += rf.fault != RRR_OK;
        /* a command the fault made the runtime refuse (ARM on an implausible reading, say): the
         * robot stays where it was from then on, its path no longer the fault-free run's */
        const double hz = rr_to_double(c.rt.tick_hz);
        int first_refused = -1;
        for (int i = 0; i < sf.n && first_refused < 0; i++)
            if (sf.got[i] != RRR_OK)
                first_refused = i;
        if (first_refused >= 0) {
            refusals++;
            const long kr = lround((got.t0 + sf.t[first_refused]) * hz);
            if (got.off < 0 || got.off > kr) {
                const double held = still_from(kr);
                if (held > BAR)
                    fail_msg("%s%s: %s refused (%s) at %.4f s, yet the robot went %.2f mm on", desc, what,
                             sf.cmd[first_refused].type == RRR_CMD_ARM ? "ARM" : "a command",
                             rrr_strerror(sf.got[first_refused]), got.t0 + sf.t[first_refused], 1e3 * held);
                got.off = (int)kr; /* judged until the refusal */
            }
        }
        const double dev = extra_deviation(t, hz, &rf);
        if (dev > worst) {
            worst = dev;
            snprintf(worst_what, sizeof worst_what, "%s%s (caught: %s at %.4f s)", desc, what, rrr_strerror(rf.fault),
                     rf.fault_time);
        }
        if (dev > BAR) {
            print_message("live: %.2f mm: %s%s, %s at %.4f s\n", 1e3 * dev, desc, what, rrr_strerror(rf.fault),
                          rf.fault_time);
            for (int i = 0; i < sf.n; i++)
                print_message("   cmd %d type %d at %.4f: %s\n", i, sf.cmd[i].type, sf.t[i], rrr_strerror(sf.got[i]));
        }
    }
    print_message("%s: %d sequences, %d judged with a fault, %d false trips, %d faults caught, %d refused a command "
                  "(the robot held), worst extra deviation %.2f mm (%s)\n",
                  name, runs, judged, trips, caught, refusals, 1e3 * worst, worst_what);
    assert_int_equal(trips, 0);
    assert_true(judged >= runs / 2); /* the drawn targets are mostly accepted: the campaign judges */
    if (worst > BAR)
        fail_msg("a fault in a live sequence cost %.2f mm (> 5 mm): %s", 1e3 * worst, worst_what);
}

static int live_runs(int dflt)
{
    const char *s = getenv("RRR_LIVE_RUNS");
    return s ? atoi(s) : dflt;
}

static void test_live_campaign(void **st)
{
    (void)st;
    live_campaign(LIVE_PLAIN, 0x11FEull, live_runs(RUNS));
}

/* The same after homing: rests after homing's end, the index check live all along */
static void test_live_campaign_homed(void **st)
{
    (void)st;
    live_campaign(LIVE_HOMED, 0x40FEDull, live_runs(RUNS / 2));
}

/* The same on a robot that powered up with no estimate (a board after a reset): rests before
 * and after the JIG, faults from the JIG's first ms on, the jig's pose exact or a little off */
static void test_live_campaign_jig(void **st)
{
    (void)st;
    live_campaign(LIVE_JIG, 0x71C5ull, live_runs(RUNS / 2));
}

/* ARM after CLEAR, following every fault kind: a fault latches during a held step; then CLEAR,
 * ARM and a step back. An overrun is over: the robot steps without a fault and reaches its
 * target. A counter that jumped has lost its reference (its offset stays): the CLEAR is refused
 * while the reading stays where it jumped to (the sensing judges it against the last healthy
 * one), or, where the jump was caught by another check first, the robot steps without a new
 * fault. A fault that persists (a frozen counter, an open motor, a failed sink, noise) is
 * refused at CLEAR or ARM with its reason, or caught again within 0.5 s of the ARM (the
 * supervision's state accumulates afresh from it). Both laws, every joint. */
static void test_arm_after_clear(void **st)
{
    (void)st;
    static const char *const kinds[] = {"overrun=5.5:1", "encoder-glitch=40:%d", "encoder-stuck:%d",
                                        "motor-open:%d", "sink-fail:%d",         "encoder-noise=300:%d"};
    const double back[3] = {0.36, 0.38, 0.2};
    int n = 0, recovered = 0, recaught = 0, refused = 0;
    for (int law = 0; law < 2; law++)
        for (unsigned k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
            for (int joint = 1; joint <= 3; joint++) {
                scenario_config_t c;
                scenario_result_t r;
                script_t s = {0};
                live_config(&c, law ? RRR_LAW_PID : RRR_LAW_PD, 3.0, 7 + (uint64_t)joint);
                char kind[64], spec[96], err[200];
                snprintf(kind, sizeof kind, kinds[k], joint);
                snprintf(spec, sizeof spec, "%s@0.6", kind);
                if (fault_spec_parse(&c.hal, spec, err, sizeof err))
                    fail_msg("%s: %s", spec, err);
                add(&s, 0.05, RRR_CMD_ARM);
                add_setpoint(&s, 0.1, PD_TARGET, 0.0);
                add(&s, 1.2, RRR_CMD_CLEAR);
                add(&s, 1.3, RRR_CMD_ARM);
                add_setpoint(&s, 1.5, back, uni() < 0.5 ? 0.0 : 0.8);
                seed_rng(0xC1EA4ull + 97 * k + (uint64_t)joint);
                if (run_live(&c, &s, &r, &got))
                    fail_msg("refused");
                n++;
                const int first_caught = got.off >= 0 && got.off <= lround(1.2 * got.hz);
                if (!first_caught)
                    fail_msg("%s %s: the first fault was not caught before the CLEAR", law ? "pid" : "pd", spec);
                const int transient = k < 2;
                /* the run's record keeps the first fault through the CLEAR (issue 30: it vanished
                 * from the summaries), and counts each latch */
                if (!(r.faults.latched >= 1 && r.faults.first.t >= 0.6 - 1e-9 && r.faults.first.t <= 1.2))
                    fail_msg("%s %s: the run's record lost the first fault (%u latched, first %s at %.4f s)",
                             law ? "pid" : "pd", spec, r.faults.latched, rrr_strerror(r.faults.first.kind),
                             r.faults.first.t);
                if (s.got[2] != RRR_OK || s.got[3] != RRR_OK) { /* refused: with a reason, outputs off */
                    if (k == 0)
                        fail_msg("%s %s: CLEAR %s, ARM %s after a fault that is over", law ? "pid" : "pd", spec,
                                 rrr_strerror(s.got[2]), rrr_strerror(s.got[3]));
                    if (got.last_mode == RRR_MODE_ARMED || got.last_mode == RRR_MODE_RUNNING)
                        fail_msg("%s %s: CLEAR %s, ARM %s, yet the robot drives at the end", law ? "pid" : "pd", spec,
                                 rrr_strerror(s.got[2]), rrr_strerror(s.got[3]));
                    refused++;
                    continue;
                }
                if (transient) {
                    if (r.fault != RRR_OK)
                        fail_msg("%s %s: after CLEAR and ARM, %s at %.4f s", law ? "pid" : "pd", spec,
                                 rrr_strerror(r.fault), r.fault_time);
                    assert_true(r.final_pos_err < (k == 1 ? 5e-3 : 1e-3)); /* a glitch's offset stays */
                    assert_int_equal(r.faults.latched, 1);                 /* cleared, and still in the record */
                    char words[400];
                    fault_log_text(&r.faults, r.fault, words, sizeof words);
                    assert_non_null(strstr(words, "; none latched at the end (cleared)"));
                    recovered++;
                } else {
                    if (r.fault == RRR_OK || !(r.fault_time >= 1.3 - 1e-9 && r.fault_time <= 1.8))
                        fail_msg("%s %s: after CLEAR and ARM the fault was not caught again by 1.8 s (%s at %.4f s)",
                                 law ? "pid" : "pd", spec, rrr_strerror(r.fault), r.fault_time);
                    if (!(r.faults.latched >= 2 && r.faults.last.t >= 1.3 - 1e-9 && r.faults.last.kind == r.fault))
                        fail_msg("%s %s: caught again, yet the record has %u latched, the last %s at %.4f s",
                                 law ? "pid" : "pd", spec, r.faults.latched, rrr_strerror(r.faults.last.kind),
                                 r.faults.last.t);
                    recaught++;
                }
            }
    print_message("ARM after CLEAR: %d runs: %d recovered from a fault that was over, %d caught again, %d refused at "
                  "CLEAR or ARM\n",
                  n, recovered, recaught, refused);
}

/* The referenced robot after homing, through every fault and its CLEAR: ARM, a step, a fault at
 * 0.6 s, CLEAR at 1.2 s (or once a few counts lost were caught at an index) and ARM. A fault that is over (an overrun): armed again, the robot steps
 * back without a new fault. Where the pose cannot be re-established from the readings (a counter
 * that jumped, one that lost counts at an index), the CLEAR forgets it: BOOT, ARM "not homed",
 * and HOME references the robot again, after which it arms and steps back to its target, every
 * reference within a count of the truth. A fault that persists is refused at CLEAR or ARM with
 * its reason, caught again after the ARM, or refused by homing naming a reason: never a robot
 * that drives at the end. Both laws, every joint. */
typedef struct {
    int state; /* 0 before the CLEAR, 1 after it, 2 homing again, 3 homed again, 4 armed again */
    rrr_err_t clear, arm, home, arm2, back;
    int mode_after_clear;
    double t_rehomed;
    rrr_err_t homing_fault;
    uint32_t edges_at_fault[3], edges_met[3]; /* the index edges at the fault, and met until the CLEAR */
} clear_flow_t;
static clear_flow_t flow;
static const double HOMED_TARGET[3] = {0.55, 0.49, 0.10}, HOMED_BACK[3] = {0.57, 0.51, 0.12};

/* The step back to HOMED_BACK, armed again (after the CLEAR, or after homing again). */
static void send_back(rrr_runtime_t *rt)
{
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = RRR_CMD_SETPOINT;
    for (int i = 0; i < 3; i++)
        cmd.pose[i] = rr_from_double(HOMED_BACK[i]);
    cmd.move_time = rr_from_double(0.8);
    flow.back = rrr_runtime_command(rt, &cmd);
    flow.state = 5;
}

static void clear_between(void *user, rrr_runtime_t *rt, double t)
{
    live_t *p = user;
    between(user, rt, t); /* the script: ARM, the step */
    if (p->t0 < 0)
        return;
    const double ts = t - p->t0;
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    for (int i = 0; i < 3; i++)
        if (flow.state == 0 && ts < 0.6)
            flow.edges_at_fault[i] = rt->joints.index_edges[i];
        else if (flow.state == 0)
            flow.edges_met[i] = rt->joints.index_edges[i] - flow.edges_at_fault[i];
    if (flow.state == 0 && ts >= 1.2 - 1e-9 && (rt->safety.mode == RRR_MODE_FAULT || ts >= 12.0)) {
        cmd.type = RRR_CMD_CLEAR;
        flow.clear = rrr_runtime_command(rt, &cmd);
        flow.mode_after_clear = rt->safety.mode;
        cmd.type = RRR_CMD_ARM;
        flow.arm = rrr_runtime_command(rt, &cmd);
        flow.state = 1;
        if (flow.arm == RRR_E_NOT_HOMED) {
            cmd.type = RRR_CMD_HOME;
            flow.home = rrr_runtime_command(rt, &cmd);
            flow.state = flow.home == RRR_OK ? 2 : 1;
        } else if (flow.arm == RRR_OK) {
            flow.state = 4;
        }
    } else if (flow.state == 1 && ts >= 1.5 - 1e-9 && flow.arm == RRR_OK) {
        flow.state = 4;
    } else if (flow.state == 2 && rt->safety.mode != RRR_MODE_HOMING) {
        flow.homing_fault = rt->safety.fault;
        flow.state = 1; /* refused by homing */
        if (rt->safety.mode == RRR_MODE_IDLE && rt->referenced) {
            flow.t_rehomed = ts;
            cmd.type = RRR_CMD_ARM;
            flow.arm2 = rrr_runtime_command(rt, &cmd);
            flow.state = 3;
        }
    } else if (flow.state == 3 && ts >= flow.t_rehomed + 0.3) {
        send_back(rt);
    }
    if (flow.state == 4 && ts >= 1.5 - 1e-9) {
        send_back(rt);
    }
}

static void test_clear_after_homing(void **st)
{
    (void)st;
    static const char *const kinds[] = {"overrun=5.5:1",       "encoder-glitch=40:%d", "encoder-glitch=5:%d",
                                        "encoder-stuck:%d",    "motor-open:%d",        "sink-fail:%d",
                                        "encoder-noise=300:%d"};
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    int n = 0, recovered = 0, rehomed = 0, recaught = 0, refused = 0, unseen = 0;
    for (int law = 0; law < 2; law++)
        for (unsigned k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
            for (int joint = 1; joint <= 3; joint++) {
                scenario_config_t c;
                scenario_result_t r;
                script_t s = {0};
                homed_config(&c, law ? RRR_LAW_PID : RRR_LAW_PD, 25.0, 7 + (uint64_t)joint, th);
                add(&s, 0.05, RRR_CMD_ARM);
                if (k == 2) /* a few counts lost: a circle across the index positions finds them */
                    add_circle(&s, 0.1, HOMED_WS.rest[0] - 0.03, HOMED_WS.rest[1], 0.03, 3.0, HOMED_WS.rest[2]);
                else
                    add_setpoint(&s, 0.1, HOMED_TARGET, 0.0);
                /* the fault 0.6 s after homing's end, which a run without it finds */
                char kind[64], spec[96], err[200], what[160];
                script_t none = {0};
                c.duration = 0.01;
                if (run_live(&c, &none, &r, &ref) || ref.t0 < 0)
                    fail_msg("homing from th: %s", rrr_strerror(r.homing_result));
                c.duration = 30.0;
                memset(&flow, 0, sizeof flow);
                flow.clear = flow.arm = flow.home = flow.arm2 = flow.back = flow.homing_fault =
                    RRR_E__COUNT; /* not sent */
                snprintf(kind, sizeof kind, kinds[k], joint);
                snprintf(spec, sizeof spec, "%s@%.4f", kind, ref.t0 + 0.6);
                if (fault_spec_parse(&c.hal, spec, err, sizeof err))
                    fail_msg("%s: %s", spec, err);
                snprintf(what, sizeof what, "%s %s", law ? "pid" : "pd", spec);
                got.n = 0, got.off = -1, got.next = 0, got.s = &s, got.hz = rr_to_double(c.rt.tick_hz);
                got.homed = 1, got.t0 = -1, got.peek = NULL;
                scenario_hooks_t hooks = {record, clear_between, &got};
                if (scenario_run(&c, &r, &hooks, err, sizeof err))
                    fail_msg("%s: %s", what, err);
                n++;
                if (fabs(got.t0 - ref.t0) > 1e-9)
                    fail_msg("%s: homed at %.4f s, not %.4f s: the fault's onset is off", what, got.t0, ref.t0);
#define NAME(e) ((e) == RRR_E__COUNT ? "(not sent)" : rrr_strerror(e))
                char words[600];
                snprintf(words, sizeof words,
                         "%s: first %s at %.4f s; CLEAR %s (mode %d), ARM %s, HOME %s (homing's fault: %s), ARM %s, "
                         "back %s; at the end %s, mode %d",
                         what, rrr_strerror(r.faults.first.kind), r.faults.first.t, NAME(flow.clear),
                         flow.mode_after_clear, NAME(flow.arm), NAME(flow.home), NAME(flow.homing_fault),
                         NAME(flow.arm2), NAME(flow.back), rrr_strerror(r.fault), got.last_mode);
#undef NAME
                if (getenv("RRR_LIVE_DEBUG"))
                    print_message("%s\n", words);
                if (!(r.faults.latched >= 1 && r.faults.first.t >= ref.t0 + 0.6 - 1e-9 &&
                      (r.faults.first.t <= ref.t0 + 1.2 || k == 2))) {
                    /* a few counts lost show only at an index: a joint that met none keeps them */
                    if (k == 2 && flow.edges_met[joint - 1] == 0 && r.fault == RRR_OK) {
                        unseen++;
                        continue;
                    }
                    fail_msg("the fault was not caught before the CLEAR: %s", words);
                }
                const float *end = got.xy[got.n - 1];
                const double off_back = hypot(end[0] - HOMED_BACK[0], end[1] - HOMED_BACK[1]);
                if (got.last_mode == RRR_MODE_ARMED || got.last_mode == RRR_MODE_RUNNING) {
                    /* driving at the end: only after a fault that is over, or homed again */
                    if (r.fault != RRR_OK || flow.back != RRR_OK || off_back > 1e-3)
                        fail_msg("driving at the end, %.2f mm from the target: %s", 1e3 * off_back, words);
                    if (k == 0)
                        recovered++;
                    else if (flow.state == 5 && flow.arm2 == RRR_OK) {
                        for (int i = 0; i < 3; i++)
                            if (fabs(r.reference_error_counts[i]) > 1.0)
                                fail_msg("homed again, joint %d's reference %.2f counts off: %s", i + 1,
                                         r.reference_error_counts[i], words);
                        rehomed++;
                    } else
                        fail_msg("driving at the end without homing again: %s", words);
                    continue;
                }
                if (k == 0 || k == 1 || k == 2) /* over: the counts jumped once, nothing persists */
                    fail_msg("not back on its target after a fault that is over: %s", words);
                /* a fault that persists: refused (by CLEAR, ARM or homing) or caught again, with its reason */
                if (r.fault == RRR_OK && flow.homing_fault == RRR_E__COUNT && flow.clear == RRR_OK &&
                    flow.arm == RRR_OK)
                    fail_msg("a fault that persists, neither refused nor caught again: %s", words);
                if (k != 5 && (flow.clear != RRR_OK || flow.mode_after_clear != RRR_MODE_BOOT))
                    fail_msg("a fault that puts the counts in doubt did not clear to BOOT: %s", words);
                if (flow.homing_fault != RRR_E__COUNT && flow.homing_fault != RRR_OK)
                    refused++;
                else
                    recaught++;
            }
    print_message("CLEAR after homing: %d runs: %d back after a fault that was over, %d homed again and back, %d "
                  "caught again, %d refused by homing, %d with a few counts lost and no index met (not seen)\n",
                  n, recovered, rehomed, recaught, refused, unseen);
    assert_int_equal(recovered, 6);         /* every overrun */
    assert_int_equal(rehomed + unseen, 12); /* every jump, large or a few counts */
    assert_true(unseen <= 3);
}

/* An open motor in a motion after homing, then CLEAR and HOME half a second after the fault
 * latched (the robot still coasting, the open motor's leg free): homing again refuses, naming
 * that motor's joint, and its cause, "does not move when driven" (the wiring check's), in all but
 * a few runs. The free leg coasts on, across its stop and back, while the others brake: the
 * wiring check judges each pulse against the joint's drift, fitted to its readings, and a joint
 * that moves on otherwise than a drift does after a second of braking is its motor's (before:
 * 18 of 240 such runs named another cause, "reversed" or "stalled short"; now 8, where the
 * free leg bounced off its stop just before its pulse and the fit misses the bounce). */
typedef struct {
    int state;
    double t_fault;
    rrr_err_t home, fault;
    double value, t_end;
} rehome_t;

static const rehome_t *rehome_now; /* the run's, which ends once homing again has ended */
static int rehome_done(void) { return rehome_now && rehome_now->state == 3; }

static void rehome_between(void *user, rrr_runtime_t *rt, double t)
{
    live_t *p = user;
    rehome_t *w = p->peek_user;
    between(user, rt, t);
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    if (w->state == 0 && p->t0 >= 0 && rt->safety.mode == RRR_MODE_FAULT) {
        w->state = 1;
        w->t_fault = t;
    } else if (w->state == 1 && t >= w->t_fault + 0.5) {
        cmd.type = RRR_CMD_CLEAR;
        (void)rrr_runtime_command(rt, &cmd);
        cmd.type = RRR_CMD_HOME;
        w->home = rrr_runtime_command(rt, &cmd);
        w->state = w->home == RRR_OK ? 2 : 3;
    } else if (w->state == 2 && rt->safety.mode != RRR_MODE_HOMING) {
        w->fault = rt->safety.fault;
        w->t_end = t;
        w->value = rr_to_double(rt->safety.fault_value);
        w->state = 3;
    }
}

static void test_home_after_open_motor(void **st)
{
    (void)st;
    seed_rng(0x0BE4);
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    const int runs = live_runs(RUNS / 5);
    int named = 0, judged = 0;
    for (int k = 0; k < runs; k++) {
        scenario_config_t c;
        scenario_result_t r;
        script_t s = {0};
        const int pid = k % 2, joint = 1 + (k / 2) % 3;
        homed_config(&c, pid ? RRR_LAW_PID : RRR_LAW_PD, 40.0, 11 + (uint64_t)k, th);
        add(&s, 0.05, RRR_CMD_ARM);
        if (pid)
            add_circle(&s, 0.1, HOMED_WS.rest[0] - 0.04, HOMED_WS.rest[1], 0.04, 1.5708, HOMED_WS.rest[2]);
        else
            add_setpoint(&s, 0.1, HOMED_TARGET, 1.0);
        script_t none = {0};
        c.duration = 0.01;
        if (run_live(&c, &none, &r, &ref) || ref.t0 < 0)
            fail_msg("homing: %s", rrr_strerror(r.homing_result));
        c.duration = 40.0;
        char spec[96], err[200];
        const double onset = ref.t0 + 0.1 + (pid ? 4.0 : 1.2) * uni();
        snprintf(spec, sizeof spec, "motor-open:%d@%.4f", joint, onset);
        if (fault_spec_parse(&c.hal, spec, err, sizeof err))
            fail_msg("%s: %s", spec, err);
        rehome_t w = {0, 0, RRR_E__COUNT, RRR_E__COUNT, 0, 0};
        got.peek_user = &w;
        got.n = 0, got.off = -1, got.next = 0, got.s = &s, got.hz = rr_to_double(c.rt.tick_hz);
        got.homed = 1, got.t0 = -1, got.peek = NULL, got.jig = NULL;
        scenario_hooks_t hooks = {record, rehome_between, &got};
        rehome_now = &w;
        scenario_set_stop(rehome_done);
        const int rc = scenario_run(&c, &r, &hooks, err, sizeof err);
        scenario_set_stop(NULL);
        rehome_now = NULL;
        if (rc)
            fail_msg("%s: %s", spec, err);
        if (w.state < 2) /* not caught, or caught too late to home again in the run */
            fail_msg("%s %s: the open motor caught %s", pid ? "pid" : "pd", spec, w.state ? "too late" : "never");
        if (w.home != RRR_OK || w.fault == RRR_E__COUNT || w.fault == RRR_OK)
            fail_msg("%s %s: HOME %s, homing's end %s: homed with an open motor?", pid ? "pid" : "pd", spec,
                     rrr_strerror(w.home), w.fault == RRR_E__COUNT ? "(not reached)" : rrr_strerror(w.fault));
        judged++;
        if ((int)lround(w.value) != joint)
            fail_msg("%s %s: homing refused with %s naming joint %.0f, not the open motor's", pid ? "pid" : "pd", spec,
                     rrr_strerror(w.fault), w.value);
        if (getenv("RRR_LIVE_DEBUG"))
            print_message("%s: fault at %.3f, homing again ended %s at %.3f\n", spec, w.t_fault, rrr_strerror(w.fault),
                          w.t_end);
        if (w.fault == RRR_E_WIRING_NO_MOTION)
            named++;
        else
            print_message("%s %s: homing refused, joint %d, with \"%s\"\n", pid ? "pid" : "pd", spec, joint,
                          rrr_strerror(w.fault));
    }
    print_message("HOME after an open motor: %d runs, every refusal names its joint, %d of them \"%s\"\n", judged,
                  named, rrr_strerror(RRR_E_WIRING_NO_MOTION));
    assert_int_equal(judged, runs);
    assert_true(named * 10 >= judged * 9); /* 232 of 240: a bounce off a stop in progress is the rest */
}

/* The referenced robot after rests and holds of several lengths from homing's end: IDLE for a
 * rest, ARM, a hold, then a step, a move or a circle; no fault, every target reached. */
static void test_homed_after_rests(void **st)
{
    (void)st;
    static const double rests[] = {0.0, 0.001, 0.1, 0.5, 3.0}, holds[] = {0.0, 0.1, 1.0, 3.0};
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    int runs = 0;
    for (unsigned k = 0; k < sizeof rests / sizeof rests[0]; k++)
        for (int motion = 0; motion < 3; motion++) {
            scenario_config_t c;
            scenario_result_t r;
            script_t s = {0};
            const double hold = holds[(k + (unsigned)motion) % 4], t_go = rests[k] + hold;
            homed_config(&c, motion == 2 ? RRR_LAW_PID : RRR_LAW_PD, t_go + 3.0, 1 + k, th);
            add(&s, rests[k], RRR_CMD_ARM);
            if (motion == 2)
                add_circle(&s, t_go, HOMED_WS.rest[0] - 0.03, HOMED_WS.rest[1], 0.03, 3.0, HOMED_WS.rest[2]);
            else
                add_setpoint(&s, t_go, HOMED_TARGET, motion == 0 ? 0.0 : 1.0);
            if (run_live(&c, &s, &r, &got))
                fail_msg("refused");
            if (r.homing_result != RRR_OK)
                fail_msg("homing: %s", rrr_strerror(r.homing_result));
            assert_accepted(&s, "after homing, a rest and a hold");
            if (r.fault != RRR_OK)
                fail_msg("rest %g s, hold %g s after homing, %s: fault %s at %.4f s (value %g)", rests[k], hold,
                         motion == 0   ? "step"
                         : motion == 1 ? "move"
                                       : "circle",
                         rrr_strerror(r.fault), r.fault_time, r.fault_value);
            const float *end = got.xy[got.n - 1];
            if (motion < 2 && hypot(end[0] - HOMED_TARGET[0], end[1] - HOMED_TARGET[1]) > 1e-3)
                fail_msg("rest %g s, hold %g s after homing: %.2f mm from the target", rests[k], hold,
                         1e3 * hypot(end[0] - HOMED_TARGET[0], end[1] - HOMED_TARGET[1]));
            runs++;
        }
    print_message("after homing, rests and holds: %d sequences, no fault, every target reached\n", runs);
}

/* A homed robot held with its joints on their index edges, and moved back and forth across them
 * by a few counts: every repeated edge is judged, none is a fault, the robot stays homed. */
typedef struct {
    uint32_t edges0[3], edges[3];
    int started, referenced;
} edge_watch_t;

static void watch_edges(void *user, const rrr_runtime_t *rt, double t)
{
    (void)t;
    edge_watch_t *w = user;
    if (!w->started && got.t0 >= 0) {
        w->started = 1;
        memcpy(w->edges0, rt->joints.index_edges, sizeof w->edges0);
    }
    for (int i = 0; w->started && i < 3; i++)
        w->edges[i] = rt->joints.index_edges[i] - w->edges0[i];
    w->referenced = rt->referenced;
}

static void test_rest_on_index(void **st)
{
    (void)st;
    static const double holds[] = {0.3, 2.0, 8.0};
    const double th[3] = {2.15256558857, -2.7107049764, -0.921202447183};
    plant_params_t p;
    robot_to_plant(&REF, &p);
    const double rpc = 2 * M_PI / (double)REF.counts_per_rev;
    double on[3], q[PLANT_NQ], by[2][3];
    assert_int_equal(plant_fk(&p, REF.index_angle, on, q), 0); /* every joint on its index edge */
    for (int sgn = 0; sgn < 2; sgn++) {                        /* and two counts either side */
        double t2[3];
        for (int i = 0; i < 3; i++)
            t2[i] = REF.index_angle[i] + (sgn ? 2 : -2) * rpc;
        assert_int_equal(plant_fk(&p, t2, by[sgn], q), 0);
    }
    uint32_t least = UINT32_MAX;
    for (unsigned k = 0; k < sizeof holds / sizeof holds[0]; k++)
        for (int law = 0; law < 2; law++) {
            scenario_config_t c;
            scenario_result_t r;
            script_t s = {0};
            add(&s, 0.05, RRR_CMD_ARM);
            add_setpoint(&s, 0.1, on, 0.5);
            double t = 0.6 + holds[k];
            for (int d = 0; d < 8; d++, t += 0.4) /* across the edges and back, a move each */
                add_setpoint(&s, t, by[d % 2], 0.3);
            add_setpoint(&s, t, on, 0.3);
            homed_config(&c, law ? RRR_LAW_PID : RRR_LAW_PD, t + holds[k], 3 + k, th);
            edge_watch_t w;
            memset(&w, 0, sizeof w);
            got.peek = watch_edges, got.peek_user = &w;
            if (run_live(&c, &s, &r, &got))
                fail_msg("refused");
            assert_accepted(&s, "on the index");
            if (r.fault != RRR_OK || !w.referenced)
                fail_msg("%s, held %g s on the index edges: %s at %.4f s (value %g), %s", law ? "pid" : "pd", holds[k],
                         rrr_strerror(r.fault), r.fault_time, r.fault_value, w.referenced ? "homed" : "not homed");
            for (int i = 0; i < 3; i++)
                least = w.edges[i] < least ? w.edges[i] : least;
        }
    print_message("on the index: 6 runs, every joint held on its index edge and moved across it, at least %u edges "
                  "each after homing, no fault, still homed\n",
                  least);
    assert_true(least >= 4); /* the edges were crossed, again and again (8 moves across) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_after_rest),       cmocka_unit_test(test_live_campaign),
        cmocka_unit_test(test_live_campaign_homed),   cmocka_unit_test(test_live_campaign_jig),
        cmocka_unit_test(test_arm_after_clear),       cmocka_unit_test(test_clear_after_homing),
        cmocka_unit_test(test_homed_after_rests),     cmocka_unit_test(test_rest_on_index),
        cmocka_unit_test(test_home_after_open_motor),
    };
    return cmocka_run_group_tests_name("live", tests, setup, NULL);
}
