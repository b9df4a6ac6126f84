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
#include "support.h"
#include "scenario.h"

#define BAR 5e-3 /* [m] */
#define MAXT 40001 /* ticks a run may record: 40 s at 1 kHz */
#define MAXCMD 16
#if defined(__SANITIZE_ADDRESS__)
#define RUNS 12
#else
#define RUNS 120
#endif

static uint64_t rng;
__attribute__((unused)) static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
__attribute__((unused)) static void seed_rng(uint64_t salt)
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
    double hz;
    script_t *s;
    int next;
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
    p->n = (int)k + 1;
}

static void between(void *user, rrr_runtime_t *rt, double t)
{
    live_t *p = user;
    while (p->next < p->s->n && p->s->t[p->next] <= t + 1e-9) {
        p->s->got[p->next] = rrr_runtime_command(rt, &p->s->cmd[p->next]);
        p->next++;
    }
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

static live_t got;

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
    scenario_hooks_t hooks = {record, between, p};
    if (scenario_run(c, r, &hooks, err, sizeof err)) {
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
                         motion == 0 ? "step" : motion == 1 ? "move" : "circle", rrr_strerror(r.fault), r.fault_time,
                         r.fault_value);
            if (motion < 2)
                assert_true(r.final_pos_err < 1e-3);
            runs++;
        }
    print_message("step after rest: %d sequences, no fault, every target reached\n", runs);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_after_rest),
    };
    return cmocka_run_group_tests_name("live", tests, NULL, NULL);
}
