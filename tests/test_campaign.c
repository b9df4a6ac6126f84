/* A seeded fault campaign in the closed loop (encoder sensing, both laws): every single fault of
 * the kinds the simulated HAL injects, on a random joint at a random time with a random size,
 * against the fault-free run of the same scenario and seed. The figure that matters is the
 * extra deviation: how far the platform gets from where the fault-free run is at the same moment,
 * from the fault's onset until the outputs go off (or the end, when it is never detected). It
 * prints, per kind, the worst extra deviation and the detection latency (median and worst), and
 * the false trips of nominal runs (rates, poses, targets, circles, seeds); and it asserts the
 * 5 mm bar for every kind (BAR; the README's safety section says where it holds).
 * RRR_CAMPAIGN_SEED and RRR_CAMPAIGN_RUNS change the draw; RRR_CAMPAIGN_DURATION (s, at most 20)
 * the faulted runs' length, with the onsets drawn in [0.05, duration - 0.55] s. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "control/gains_sampled.h"
#include "fault_spec.h"
#include "support.h"
#include "scenario.h"

#define MAXT 20001 /* ticks a run may record: 20 s at 1 kHz */
#define BAR 5e-3   /* [m] */
#if defined(__SANITIZE_ADDRESS__)
#define RUNS 36 /* under the sanitizers (make test SAN=1), a tenth of the draw */
#define NOMINAL 12
#define GAIN_ONSETS 2
#else
#define RUNS 360
#define NOMINAL 60
#define GAIN_ONSETS 6
#endif

static uint64_t rng;
static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* A campaign's own stream: its salt, XOR RRR_CAMPAIGN_SEED when that is set. */
static void seed_rng(uint64_t salt)
{
    const char *s = getenv("RRR_CAMPAIGN_SEED");
    rng = s ? strtoull(s, NULL, 0) ^ salt : salt;
}

typedef struct {
    float xy[MAXT][2]; /* the platform at tick k (t = k / hz); NaN at the ticks a run skipped */
    int n;
    int off; /* the first tick whose frame has the outputs off (-1: never) */
    double hz;
} path_t;

/* Rows go to the tick of their time, so that a run that skipped ticks aligns with its twin. */
static void record(void *user, const scenario_row_t *r)
{
    path_t *p = user;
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

static double duration = 2.0;
static void base(scenario_config_t *c, scenario_kind_t k, uint64_t seed)
{
    scenario_default(c, k);
    c->duration = duration;
    c->hal.seed = seed;
}

static int run_path(const scenario_config_t *c, scenario_result_t *r, path_t *p)
{
    char err[256];
    p->n = 0;
    p->off = -1;
    p->hz = rr_to_double(c->rt.tick_hz);
    scenario_hooks_t hooks = {record, NULL, p};
    if (scenario_run(c, r, &hooks, err, sizeof err)) {
        print_message("campaign: set-up refused: %s\n", err);
        return -1;
    }
    return 0;
}

enum { K_STUCK, K_GLITCH, K_NOISE, K_OPEN, K_SINK, K_OVERRUN, K_N };
static const char *const kind_name[K_N] = {"encoder-stuck", "encoder-glitch", "encoder-noise",
                                           "motor-open",    "sink-fail",      "overrun"};

typedef struct {
    int n, detected;
    double worst_dev, worst_lat;
    double lat[1024];
    char worst_spec[136];
} kind_stats_t;

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static path_t ref, got;

/* How far the faulted run got from the fault-free one at the same ticks, from the onset t until
 * the outputs went off (or the end when never detected) [m]. fmax skips a tick the run skipped. */
static double extra_deviation(double t, double hz, const scenario_result_t *rf)
{
    return scenario_extra_deviation(&got.xy[0][0], got.n, rf->fault != RRR_OK ? got.off : -1, &ref.xy[0][0], ref.n, t,
                                    hz, rf);
}

/* A frozen counter, an open motor or a glitch (1 to 10^4 counts) on a random joint at a random
 * time of the run: the spec, and the time [s]. */
static double draw_drive_fault(char *spec, size_t n)
{
    const int joint = 1 + (int)(3 * uni());
    const double t = 0.05 + (duration - 0.6) * uni();
    const int kind = (int)(3 * uni());
    if (kind == 0)
        snprintf(spec, n, "encoder-stuck:%d@%.4f", joint, t);
    else if (kind == 1)
        snprintf(spec, n, "motor-open:%d@%.4f", joint, t);
    else
        snprintf(spec, n, "encoder-glitch=%.0f:%d@%.4f", (uni() < 0.5 ? -1 : 1) * (1 + floor(pow(10, 4 * uni()))),
                 joint, t);
    return t;
}


static void test_fault_campaign(void **st)
{
    (void)st;
    const char *s_seed = getenv("RRR_CAMPAIGN_SEED"), *s_runs = getenv("RRR_CAMPAIGN_RUNS");
    rng = s_seed ? strtoull(s_seed, NULL, 0) : 0x5EEDCA4Bull;
    const char *s_dur = getenv("RRR_CAMPAIGN_DURATION");
    const int runs = s_runs ? atoi(s_runs) : RUNS;
    duration = s_dur ? atof(s_dur) : 2.0;
    if (!(duration >= 1.0 && duration <= 20.0))
        fail_msg("RRR_CAMPAIGN_DURATION: %s is not in [1, 20] s", s_dur);
    static kind_stats_t ks[K_N];
    memset(ks, 0, sizeof ks);
    for (int run = 0; run < runs; run++) {
        const scenario_kind_t law = run % 2 ? SCEN_PID : SCEN_PD;
        const int kind = (run / 2) % K_N, joint = 1 + (int)(3 * uni());
        const uint64_t seed = 1 + (uint64_t)(1000 * uni());
        const double t = 0.05 + (duration - 0.6) * uni();
        char spec[96];
        switch (kind) {
        case K_STUCK: snprintf(spec, sizeof spec, "encoder-stuck:%d@%.4f", joint, t); break;
        case K_GLITCH: {
            const double n = (uni() < 0.5 ? -1 : 1) * floor(pow(10, 4 * uni()));
            snprintf(spec, sizeof spec, "encoder-glitch=%.0f:%d@%.4f", n == 0 ? 1 : n, joint, t);
            break;
        }
        case K_NOISE: snprintf(spec, sizeof spec, "encoder-noise=%.1f:%d@%.4f", pow(10, 3.5 * uni()), joint, t); break;
        case K_OPEN: snprintf(spec, sizeof spec, "motor-open:%d@%.4f", joint, t); break;
        case K_SINK: snprintf(spec, sizeof spec, "sink-fail:%d@%.4f", joint, t); break;
        default: snprintf(spec, sizeof spec, "overrun=%.2f:1@%.4f", 1.1 + 20 * uni(), t); break;
        }
        scenario_config_t c;
        scenario_result_t rr, rf;
        base(&c, law, seed);
        if (run_path(&c, &rr, &ref))
            fail_msg("fault-free run refused");
        assert_int_equal(rr.fault, RRR_OK);
        char err[200];
        if (fault_spec_parse(&c.hal, spec, err, sizeof err))
            fail_msg("%s: %s", spec, err);
        if (run_path(&c, &rf, &got))
            fail_msg("%s: refused", spec);
        const double dev = extra_deviation(t, rr_to_double(c.rt.tick_hz), &rf);
        kind_stats_t *s = &ks[kind];
        if (rf.fault != RRR_OK) {
            const double lat = fmax(0, rf.fault_time - t) * 1e3;
            if (s->detected < 1024)
                s->lat[s->detected] = lat;
            s->detected++;
            s->worst_lat = fmax(s->worst_lat, lat);
        }
        s->n++;
        if (dev > s->worst_dev) {
            s->worst_dev = dev;
            snprintf(s->worst_spec, sizeof s->worst_spec, "%s %s --seed %llu", law == SCEN_PD ? "pd" : "pid", spec,
                     (unsigned long long)seed);
        }
    }
    for (int k = 0; k < K_N; k++) {
        kind_stats_t *s = &ks[k];
        const int m = s->detected < 1024 ? s->detected : 1024;
        qsort(s->lat, (size_t)m, sizeof s->lat[0], cmp_double);
        print_message("campaign %-15s %3d runs, %3d detected, latency median %6.1f ms worst %6.1f ms, "
                      "worst extra deviation %7.2f mm (%s)\n",
                      kind_name[k], s->n, s->detected, m ? s->lat[m / 2] : -1.0, s->worst_lat, 1e3 * s->worst_dev,
                      s->worst_spec);
    }
    /* the bar, for every kind. A counter that freezes while its drive asks for almost nothing is
     * never seen and drifts at up to about 1.2 mm/s (drive_observer.h, README): in the default
     * 2 s runs that stays under the bar, in longer ones (RRR_CAMPAIGN_DURATION) it may not. */
    for (int k = 0; k < K_N; k++)
        if (ks[k].worst_dev > BAR)
            fail_msg("%s cost %.2f mm (> 5 mm): %s", kind_name[k], 1e3 * ks[k].worst_dev, ks[k].worst_spec);
}

static double peak_d, d_max, peak_slow, slow_max, peak_long,
    long_max; /* the drive residual's nominal peaks, thresholds */
static void watch_d(void *user, rrr_runtime_t *rt, double t)
{
    (void)user, (void)t;
    d_max = rr_to_double(rt->cfg.dobs.d_max);
    slow_max = rr_to_double(rt->cfg.dobs.slow_max);
    long_max = rr_to_double(rt->cfg.dobs.long_max);
    if (rrr_safety_driving(&rt->safety) && rt->dobs.started && rt->dobs.settle == 0)
        for (int i = 0; i < 3; i++) {
            const double rel = rr_to_double(rt->cfg.dobs.rel);
            peak_d = fmax(peak_d, fabs(rr_to_double(rt->dobs.d[i])) - rel * rr_to_double(rt->dobs.s_fast[i]));
            peak_slow =
                fmax(peak_slow, fabs(rr_to_double(rt->dobs.d_slow[i])) - rel * rr_to_double(rt->dobs.s_slow[i]));
            peak_long =
                fmax(peak_long, fabs(rr_to_double(rt->dobs.d_long[i])) - rel * rr_to_double(rt->dobs.s_long[i]));
        }
}

/* Nominal runs never trip: both laws, ideal and encoder sensing, 500 Hz to 20 kHz (4 kHz in
 * fixed point), other start poses, targets, moves and circles inside the workspace, seeds. */
static void test_no_false_trips(void **st)
{
    (void)st;
    seed_rng(0xF00DF00Dull);
#if defined(RRR_REAL_FIXED)
    const double rates[] = {500, 1000, 2000, 4000};
#else
    const double rates[] = {500, 1000, 2000, 5000, 20000};
#endif
    const int nrates = (int)(sizeof rates / sizeof rates[0]);
    int n = 0, trips = 0, refused = 0;
    for (int k = 0; k < NOMINAL; k++) {
        scenario_config_t c;
        scenario_result_t r;
        const scenario_kind_t law = k % 2 ? SCEN_PID : SCEN_PD;
        base(&c, law, 1 + (uint64_t)(1000 * uni()));
        const double hz = rates[k / 2 % nrates];
        c.rt.tick_hz = rr_from_double(hz);
        c.hal.plant_step = hz > 10000 || hz == 4000 ? 5e-5 : 1e-4;
        c.duration = hz > 10000 ? 1.0 : 2.0;
        c.hal.ideal_sensors = k % 3 == 0;
        /* start and target poses, a move or a step, a circle: around the paper's workspace */
        c.x0[0] = 0.33 + 0.08 * uni(), c.x0[1] = 0.35 + 0.08 * uni(), c.x0[2] = -0.2 + 0.5 * uni();
        if (law == SCEN_PD) {
            c.traj.x1[0] = rr_from_double(0.36 + 0.12 * uni());
            c.traj.x1[1] = rr_from_double(0.38 + 0.14 * uni());
            c.traj.x1[2] = rr_from_double(-0.3 + 0.6 * uni());
            if (k % 4 == 0) { /* a timed move instead of a step */
                c.traj.kind = RRR_TRAJ_MINJERK;
                for (int i = 0; i < 3; i++)
                    c.traj.x0[i] = rr_from_double(c.x0[i]);
                c.traj.T = rr_from_double(0.5 + uni());
            }
        } else {
            c.traj.centre[0] = rr_from_double(0.38 + 0.04 * uni());
            c.traj.centre[1] = rr_from_double(0.40 + 0.04 * uni());
            c.traj.radius = rr_from_double(0.03 + 0.07 * uni());
            c.traj.omega = rr_from_double((uni() < 0.5 ? -1 : 1) * (0.5 + 2 * uni()));
        }
        char err[256];
        scenario_hooks_t hooks = {NULL, watch_d, NULL};
        if (scenario_run(&c, &r, &hooks, err, sizeof err)) {
            refused++; /* refused before it starts is not a trip (say how many) */
            continue;
        }
        n++;
        if (r.fault != RRR_OK) {
            trips++;
            print_message("false trip: %s at %.3f s, law %s at %g Hz, %s sensors, seed %llu, x0 %.4f,%.4f,%.4f, "
                          "target %.4f,%.4f,%.4f, %s\n",
                          rrr_strerror(r.fault), r.fault_time, law == SCEN_PD ? "pd" : "pid", hz,
                          c.hal.ideal_sensors ? "ideal" : "encoder", (unsigned long long)c.hal.seed, c.x0[0], c.x0[1],
                          c.x0[2], rr_to_double(c.traj.x1[0]), rr_to_double(c.traj.x1[1]), rr_to_double(c.traj.x1[2]),
                          c.traj.kind == RRR_TRAJ_MINJERK ? "move" : "step or circle");
        }
    }
    print_message("nominal runs: %d run, %d refused before starting, %d false trips; drive residual peak |d| "
                  "%.3g rad/s^2 (threshold %.3g), of its slow mean %.3g (threshold %.3g), of its long mean %.3g "
                  "(threshold %.3g)\n",
                  n, refused, trips, peak_d, d_max, peak_slow, slow_max, peak_long, long_max);
    assert_int_equal(trips, 0);
    assert_true(n >= NOMINAL * 2 / 3);
}

/* The fault spec (fault_spec.h, as on rrr-sim's command line) added to c's faults. */
static void add_fault(scenario_config_t *c, const char *spec)
{
    char err[200];
    if (fault_spec_parse(&c->hal, spec, err, sizeof err))
        fail_msg("%s: %s", spec, err);
}

/* Run k of the gaps and mismatch campaigns: the law's paper scenario with a drawn seed, at one of
 * four rates (in turn, two runs each), ideal sensing every third run. The rate [Hz]. */
static double draw_run(scenario_config_t *c, scenario_kind_t law, int k)
{
    static const double rates[] = {500, 1000, 2000, 4000};
    base(c, law, 1 + (uint64_t)(1000 * uni()));
    const double hz = rates[k / 2 % 4];
    c->rt.tick_hz = rr_from_double(hz);
    c->hal.plant_step = hz == 4000 ? 5e-5 : 1e-4;
    c->hal.ideal_sensors = k % 3 == 0;
    return hz;
}

/* The faulted runs of one campaign: how many, how many caught, the worst extra deviation and how
 * to reproduce it. */
typedef struct {
    int runs, caught;
    double worst;
    char worst_spec[200];
} tally_t;

/* c with the fault spec (onset t) added, run against the fault-free path in ref: counted in tl,
 * and the worst kept with its description (what: the campaign's name, for a refusal). */
static void run_faulted(tally_t *tl, const scenario_config_t *c, const char *spec, double t, const char *what,
                        const char *describe)
{
    scenario_config_t cf = *c;
    scenario_result_t rf;
    add_fault(&cf, spec);
    if (run_path(&cf, &rf, &got))
        fail_msg("%s: %s refused", what, spec);
    tl->runs++;
    tl->caught += rf.fault != RRR_OK;
    const double dev = extra_deviation(t, rr_to_double(c->rt.tick_hz), &rf);
    if (dev > tl->worst) {
        tl->worst = dev;
        snprintf(tl->worst_spec, sizeof tl->worst_spec, "%s --inject %s", describe, spec);
    }
}

/* Skipped boundaries a run is allowed (missed_max) are time that passed: nominal runs with gaps
 * never trip, and a fault among the gaps is still caught within the bar. Per run: a law, ideal or
 * encoder sensing, a rate, missed_max M in 1..8, one to six late ticks each missing up to M
 * boundaries at random times; half the runs also carry a frozen counter, an open motor or a
 * glitch, measured against the run with the same gaps and no fault. */
static void test_gaps(void **st)
{
    (void)st;
    seed_rng(0x6A95ull);
    int trips = 0, skipped = 0;
    tally_t tl = {0, 0, 0.0, ""};
    for (int k = 0; k < NOMINAL; k++) {
        scenario_config_t c;
        scenario_result_t rr;
        const scenario_kind_t law = k % 2 ? SCEN_PID : SCEN_PD;
        const double hz = draw_run(&c, law, k);
        const int M = 1 + (int)(8 * uni()), ngaps = 1 + (int)(6 * uni());
        c.rt.missed_max = (uint32_t)M;
        char gaps[400] = "";
        double at[6];
        for (int g = 0; g < ngaps; g++) {
            char spec[64];
            /* a read late by (m + u) periods misses m boundaries, m in 1..M; the gaps 20 ms apart
             * (two in one tick would add up to more than M: a real overrun) */
            const int m = 1 + (int)(M * uni());
            int clash;
            do {
                at[g] = 0.02 + (duration - 0.1) * uni();
                clash = 0;
                for (int e = 0; e < g; e++)
                    clash |= fabs(at[e] - at[g]) < 0.02;
            } while (clash);
            snprintf(spec, sizeof spec, "overrun=%.4f:1@%.4f", (m + 0.5 * uni()) * 1e3 / hz, at[g]);
            add_fault(&c, spec);
            strncat(gaps, " --inject ", sizeof gaps - strlen(gaps) - 1);
            strncat(gaps, spec, sizeof gaps - strlen(gaps) - 1);
        }
        if (run_path(&c, &rr, &ref))
            fail_msg("gaps: refused");
        skipped += (int)rr.ticks_skipped;
        if (rr.fault != RRR_OK) {
            trips++;
            print_message("gaps: false trip: %s at %.4f s, %s at %g Hz, %s sensors, seed %llu, --missed-max %d%s\n",
                          rrr_strerror(rr.fault), rr.fault_time, law == SCEN_PD ? "pd" : "pid", hz,
                          c.hal.ideal_sensors ? "ideal" : "encoder", (unsigned long long)c.hal.seed, M, gaps);
            continue;
        }
        if (k % 4 >= 2) /* the fault-free run alone */
            continue;
        char spec[96], describe[120];
        const double t = draw_drive_fault(spec, sizeof spec);
        snprintf(describe, sizeof describe, "%s at %g Hz, --missed-max %d, seed %llu", law == SCEN_PD ? "pd" : "pid",
                 hz, M, (unsigned long long)c.hal.seed);
        run_faulted(&tl, &c, spec, t, "gaps", describe);
    }
    print_message("gaps: %d runs with allowed gaps (%d boundaries skipped in all), %d false trips; %d with a fault, "
                  "%d caught, worst extra deviation %.2f mm (%s)\n",
                  NOMINAL, skipped, trips, tl.runs, tl.caught, 1e3 * tl.worst, tl.worst_spec);
    assert_int_equal(trips, 0);
    assert_true(skipped > NOMINAL);
    if (tl.worst > BAR)
        fail_msg("a fault among gaps cost %.2f mm (> 5 mm): %s", 1e3 * tl.worst, tl.worst_spec);
}

/* The model as a real robot's is known: every inertial value of the plant, per leg, off the
 * controller's model by up to MISMATCH either way, and each drive constant (Km, Ke, Ra) by up to
 * DRIVE_MISMATCH, drawn uniformly, so that every term of the model (M_theta, B_s = r Km / Ra,
 * D_s = r^2 Km Ke / Ra) is within the drive observer's rel = 25 % (D_s: 1.07^3 = 1.23). Nominal
 * runs never trip, and a fault is still caught within the bar. */
#define MISMATCH 0.1
#define DRIVE_MISMATCH 0.07
static void mismatch_plant(plant_params_t *p)
{
    double *per_leg[] = {p->m1, p->J1, p->m2, p->J2, p->Jm, p->Km, p->Ke, p->Ra};
    for (unsigned k = 0; k < sizeof per_leg / sizeof per_leg[0]; k++)
        for (int i = 0; i < 3; i++)
            per_leg[k][i] *= 1 + (k < 5 ? MISMATCH : DRIVE_MISMATCH) * (2 * uni() - 1);
    p->m3 *= 1 + MISMATCH * (2 * uni() - 1);
    p->J3 *= 1 + MISMATCH * (2 * uni() - 1);
}

static void test_mismatch(void **st)
{
    (void)st;
    seed_rng(0xA15Dull);
    int trips = 0;
    double worst_rms[2] = {0, 0};
    tally_t tl = {0, 0, 0.0, ""};
    for (int k = 0; k < NOMINAL; k++) {
        scenario_config_t c;
        scenario_result_t rr;
        const scenario_kind_t law = k % 2 ? SCEN_PID : SCEN_PD;
        const double hz = draw_run(&c, law, k);
        mismatch_plant(&c.plant);
        if (law == SCEN_PD && k % 4 == 0) { /* a minimum-jerk move to a drawn target, not the step */
            c.traj.kind = RRR_TRAJ_MINJERK;
            for (int i = 0; i < 3; i++)
                c.traj.x0[i] = rr_from_double(c.x0[i]);
            c.traj.x1[0] = rr_from_double(0.36 + 0.12 * uni());
            c.traj.x1[1] = rr_from_double(0.38 + 0.14 * uni());
            c.traj.x1[2] = rr_from_double(-0.3 + 0.6 * uni());
            c.traj.T = rr_from_double(0.5 + uni());
        }
        if (run_path(&c, &rr, &ref))
            fail_msg("mismatch: refused");
        worst_rms[law == SCEN_PID] = fmax(worst_rms[law == SCEN_PID], rr.rms_pos_err);
        if (rr.fault != RRR_OK) {
            trips++;
            print_message("mismatch: false trip: %s at %.4f s, %s at %g Hz, %s sensors, seed %llu\n",
                          rrr_strerror(rr.fault), rr.fault_time, law == SCEN_PD ? "pd" : "pid", hz,
                          c.hal.ideal_sensors ? "ideal" : "encoder", (unsigned long long)c.hal.seed);
            continue;
        }
        char spec[96], describe[120];
        const double t = draw_drive_fault(spec, sizeof spec);
        snprintf(describe, sizeof describe, "%s at %g Hz, seed %llu, draw %d", law == SCEN_PD ? "pd" : "pid", hz,
                 (unsigned long long)c.hal.seed, k);
        run_faulted(&tl, &c, spec, t, "mismatch", describe);
    }
    print_message("mismatch: %d runs on plants off the model by up to %.0f %% in every inertial value and %.0f %% in "
                  "every drive constant, "
                  "%d false trips (worst RMS: pd %.2f mm, pid %.3f mm); %d with a fault, %d caught, worst extra "
                  "deviation %.2f mm (%s)\n",
                  NOMINAL, 100 * MISMATCH, 100 * DRIVE_MISMATCH, trips, 1e3 * worst_rms[0], 1e3 * worst_rms[1], tl.runs,
                  tl.caught, 1e3 * tl.worst, tl.worst_spec);
    assert_int_equal(trips, 0);
    if (tl.worst > BAR)
        fail_msg("a fault on a mismatched plant cost %.2f mm (> 5 mm): %s", 1e3 * tl.worst, tl.worst_spec);
}

/* The drive known to the drive observer's rel: each leg's B_s and D_s off the model by up to 25 %
 * either way (through Km, which scales both, and Ke, which scales D_s), on the paper's step,
 * minimum-jerk moves (which end where the observer's d lags its terms) and the PID circle.
 * Nominal runs never trip (before the slow test was judged against its terms' envelope, 1 to 3 %
 * of such moves tripped at their end), and a fault is still caught within the bar. */
#define DRIVE_REL 0.25
static void test_drive_mismatch(void **st)
{
    (void)st;
    seed_rng(0xD51Aull);
    int trips = 0;
    tally_t tl = {0, 0, 0.0, ""};
    for (int k = 0; k < NOMINAL; k++) {
        scenario_config_t c;
        scenario_result_t rr;
        const scenario_kind_t law = k % 3 == 2 ? SCEN_PID : SCEN_PD;
        const double hz = draw_run(&c, law, k);
        for (int i = 0; i < 3; i++) {
            const double b = 1 + DRIVE_REL * (2 * uni() - 1), d = 1 + DRIVE_REL * (2 * uni() - 1);
            c.plant.Km[i] *= b;     /* B_s = r Km / Ra: x b */
            c.plant.Ke[i] *= d / b; /* D_s = r^2 Km Ke / Ra: x d */
        }
        if (law == SCEN_PD && k % 3 == 1) { /* a minimum-jerk move to a drawn target */
            c.traj.kind = RRR_TRAJ_MINJERK;
            for (int i = 0; i < 3; i++)
                c.traj.x0[i] = rr_from_double(c.x0[i]);
            c.traj.x1[0] = rr_from_double(0.36 + 0.12 * uni());
            c.traj.x1[1] = rr_from_double(0.38 + 0.14 * uni());
            c.traj.x1[2] = rr_from_double(-0.3 + 0.6 * uni());
            c.traj.T = rr_from_double(0.5 + uni());
        }
        if (run_path(&c, &rr, &ref))
            fail_msg("drive mismatch: refused");
        if (rr.fault != RRR_OK) {
            trips++;
            print_message("drive mismatch: false trip: %s at %.4f s, %s at %g Hz, %s sensors, seed %llu, draw %d\n",
                          rrr_strerror(rr.fault), rr.fault_time, law == SCEN_PD ? "pd" : "pid", hz,
                          c.hal.ideal_sensors ? "ideal" : "encoder", (unsigned long long)c.hal.seed, k);
            continue;
        }
        char spec[96], describe[120];
        const double t = draw_drive_fault(spec, sizeof spec);
        snprintf(describe, sizeof describe, "%s at %g Hz, seed %llu, draw %d", law == SCEN_PD ? "pd" : "pid", hz,
                 (unsigned long long)c.hal.seed, k);
        run_faulted(&tl, &c, spec, t, "drive mismatch", describe);
    }
    print_message("drive mismatch: %d runs on plants whose B_s and D_s are off by up to %.0f %%, %d false trips; %d "
                  "with a fault, %d caught, worst extra deviation %.2f mm (%s)\n",
                  NOMINAL, 100 * DRIVE_REL, trips, tl.runs, tl.caught, 1e3 * tl.worst, tl.worst_spec);
    assert_int_equal(trips, 0);
    if (tl.worst > BAR)
        fail_msg("a fault on a mismatched drive cost %.2f mm (> 5 mm): %s", 1e3 * tl.worst, tl.worst_spec);
}

/* At the voltage limit in the run's last half second: a loop that ends in a limit cycle (unstable
 * with the tracked velocity, held by the saturation) rather than settling. */
typedef struct {
    double from;
    long limited;
} tail_t;

static void count_tail_limits(void *user, const scenario_row_t *r)
{
    tail_t *t = user;
    if (r->t >= t->from && r->frame->limits)
        t->limited++;
}

/* The gain checks and the loop agree: PD gain pairs drawn log-uniformly (Kp 10 to 2 10^5, Kd 1
 * to 10^4) at ticks of 1 to 20 kHz, and every third where users tune (Kp 300 to 5,000, Kd 1 to
 * 300, 1 kHz), each run on the paper's step or (every other) a step to a target drawn over the
 * workspace when the checks accept it (before the damping bound of 0.7, 2 of 147 accepted then
 * tripped, damped 0.37 and 0.38, on steps to other targets). None
 * of the accepted trips, and none ends at the voltage limit (before the bandwidth bound, 15 of
 * 2,171 tripped, every one with sqrt(Kp / (r^2 Jm)) above the estimator's K; before the velocity-
 * loop bound, an outside test's Kp above 2 10^4 tripped near a singularity at 85 ms, Kd in the
 * thousands at 10 to 20 kHz saturated for too long, and Kp 5000 with Kd 1000 at 2 kHz ended in a
 * limit cycle at the voltage limit); what they refuse they refuse before the run. */
static void test_accepted_pd_gains(void **st)
{
    (void)st;
    seed_rng(0x6A1Bull);
    static const double rates[] = {1000, 2000, 5000, 10000, 20000};
    int accepted = 0, trips = 0, cycles = 0, considered = 0;
    const int draws = NOMINAL * 5;
    for (int k = 0; k < draws; k++) {
        scenario_config_t c;
        scenario_default(&c, SCEN_PD);
        c.hal.seed = 1 + (uint64_t)k;
        /* every third pair from where users tune (Kp 300 to 5,000, Kd 1 to 300, at 1 kHz), whose
           light damping the steps to other targets than the paper's find */
        const int tuned = k % 3 == 2;
        const double kp = tuned ? 300 * pow(5000.0 / 300, uni()) : 10 * pow(2e4, uni());
        const double kd = tuned ? pow(300, uni()) : pow(1e4, uni()), hz = tuned ? 1000 : rates[k % 5];
        for (int i = 0; i < 3; i++) {
            c.rt.pd.Kp[i] = rr_from_double(kp);
            c.rt.pd.Kd[i] = rr_from_double(kd);
        }
        /* every other run a step to a target drawn over the workspace, rotations of up to 0.5 rad */
        double xd[3] = {rr_to_double(c.traj.x1[0]), rr_to_double(c.traj.x1[1]), rr_to_double(c.traj.x1[2])};
        if (k % 2) {
            xd[0] = 0.30 + 0.30 * uni(), xd[1] = 0.35 + 0.25 * uni(), xd[2] = -0.3 + 0.7 * uni();
            for (int i = 0; i < 3; i++)
                c.traj.x1[i] = rr_from_double(xd[i]);
        }
#if defined(RRR_REAL_FIXED)
        if (hz > 4000)
            continue; /* RRR_TICK_HZ_MAX */
#endif
        considered++;
        c.rt.tick_hz = rr_from_double(hz);
        c.hal.plant_step = hz > 2000 ? 5e-5 : 1e-4;
        c.duration = 1.5;
        char err[256];
        scenario_result_t r;
        if (scenario_check(&c, err, sizeof err))
            continue;
        accepted++;
        tail_t tail = {c.duration - 0.5, 0};
        scenario_hooks_t hooks = {count_tail_limits, NULL, &tail};
        if (scenario_run(&c, &r, &hooks, err, sizeof err))
            fail_msg("accepted gains %g/%g refused at the run: %s", kp, kd, err);
        if (r.fault != RRR_OK) {
            trips++;
            print_message(
                "accepted PD gains: %g/%g (damped %.2f) at %g Hz, --xd %.3f,%.3f,%.3f, faulted %s at %.4f s\n", kp, kd,
                rr_to_double(rrr_pd_damping(&c.rt.pd, &c.model, 0)), hz, xd[0], xd[1], xd[2], rrr_strerror(r.fault),
                r.fault_time);
        } else if (tail.limited > 0) {
            cycles++;
            print_message("accepted PD gains: %g/%g at %g Hz at the voltage limit in %ld ticks of the last 0.5 s\n", kp,
                          kd, hz, tail.limited);
        }
    }
    print_message("accepted PD gains: %d of %d drawn pairs accepted, %d faulted on the paper's step, %d ended at the "
                  "voltage limit\n",
                  accepted, considered, trips, cycles);
    /* 27 % in double and float, 24 % in Q12.19 (1 and 2 kHz) since the velocity loop's gain
       margin (31 and 29 % before) */
    assert_true(accepted > considered / 5);
    assert_int_equal(trips, 0);
    assert_int_equal(cycles, 0);
}

/* The same for the PID on the paper's circle: sets drawn log-uniformly (Kp 10 to 10^5, Kd 1 to
 * 2 10^3, Ki 1 to 10^6). None of the accepted trips (before the velocity-loop check, 200 of 871
 * did: the voltage saturated for too long, every one unstable with the tracked velocity). */
static void test_accepted_pid_gains(void **st)
{
    (void)st;
    seed_rng(0x91D5ull);
    int accepted = 0, trips = 0;
    const int draws = NOMINAL * 4;
    for (int k = 0; k < draws; k++) {
        scenario_config_t c;
        scenario_default(&c, SCEN_PID);
        c.hal.seed = 1 + (uint64_t)k;
        const double kp = 10 * pow(1e4, uni()), kd = pow(2000, uni()), ki = pow(1e6, uni());
        for (int i = 0; i < 3; i++) {
            c.rt.pid.Kp[i] = rr_from_double(kp);
            c.rt.pid.Kd[i] = rr_from_double(kd);
            c.rt.pid.Ki[i] = rr_from_double(ki);
        }
        char err[256];
        scenario_result_t r;
        if (scenario_check(&c, err, sizeof err))
            continue;
        accepted++;
        if (scenario_run(&c, &r, NULL, err, sizeof err))
            fail_msg("accepted gains %g/%g/%g refused at the run: %s", kp, kd, ki, err);
        if (r.fault != RRR_OK) {
            trips++;
            print_message("accepted PID gains: Kp %g Kd %g Ki %g faulted %s at %.4f s\n", kp, kd, ki,
                          rrr_strerror(r.fault), r.fault_time);
        }
    }
    print_message("accepted PID gains: %d of %d drawn sets accepted, %d faulted on the paper's circle\n", accepted,
                  draws, trips);
    assert_true(accepted > draws / 4);
    assert_int_equal(trips, 0);
}

/* Frozen counters and open motors under other PD gains than the paper's, in 3 s runs, on every
 * joint at onsets around the end of the move: a slower or less damped loop leaves a small steady
 * voltage there, which a frozen counter then holds while its joint drifts at u / (Ke r) unseen.
 * The still mean catches it (before it, such a freeze cost up to 12.9 mm in rrr-campaign's gains
 * campaign, and 7.4 mm here). The bar holds for every gain pair. */
static void test_gains(void **st)
{
    (void)st;
    seed_rng(0x9A1Full);
    const double kps[] = {500, 950, 1500, 2500}, kds[] = {65, 90, 120, 200}; /* Kd 60.0 at least at 2500 */
    const double saved = duration;
    duration = 3.0;
    tally_t tl = {0, 0, 0.0, ""};
    for (int g = 0; g < 16; g++) {
        scenario_config_t c;
        scenario_result_t rr;
        base(&c, SCEN_PD, 1 + (uint64_t)(1000 * uni()));
        for (int i = 0; i < 3; i++) {
            c.rt.pd.Kp[i] = rr_from_double(kps[g / 4]);
            c.rt.pd.Kd[i] = rr_from_double(kds[g % 4]);
        }
        if (run_path(&c, &rr, &ref))
            fail_msg("gains: kp %g kd %g refused", kps[g / 4], kds[g % 4]);
        assert_int_equal(rr.fault, RRR_OK);
        for (int k = 0; k < 3 * GAIN_ONSETS; k++) {
            char spec[96];
            const double t = 0.35 + 0.9 * ((double)(k / 3) + uni()) / GAIN_ONSETS;
            snprintf(spec, sizeof spec, "%s:%d@%.4f", k / 3 % 2 ? "motor-open" : "encoder-stuck", 1 + k % 3, t);
            char describe[120];
            snprintf(describe, sizeof describe, "pd --kp %g --kd %g --seed %llu", kps[g / 4], kds[g % 4],
                     (unsigned long long)c.hal.seed);
            run_faulted(&tl, &c, spec, t, "gains", describe);
        }
    }
    duration = saved;
    print_message("gains: %d faulted runs over 16 PD gain pairs, %d caught, worst extra deviation %.2f mm (%s)\n",
                  tl.runs, tl.caught, 1e3 * tl.worst, tl.worst_spec);
    if (tl.worst > BAR)
        fail_msg("gains: %.2f mm (> 5 mm): %s", 1e3 * tl.worst, tl.worst_spec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fault_campaign),
        cmocka_unit_test(test_no_false_trips),
        cmocka_unit_test(test_gaps),
        cmocka_unit_test(test_mismatch),
        cmocka_unit_test(test_drive_mismatch),
        cmocka_unit_test(test_gains),
        cmocka_unit_test(test_accepted_pd_gains),
        cmocka_unit_test(test_accepted_pid_gains),
    };
    return cmocka_run_group_tests_name("campaign", tests, NULL, NULL);
}
