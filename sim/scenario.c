/* scenario.c - one simulated run: the plant, the simulated HAL and the runtime (scenario.h). */
#include "scenario.h"

#include "gains_words.h"
#include "runtime/paper.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

int scenario_named(scenario_config_t *c, const char *name)
{
    if (strcmp(name, "pd") != 0 && strcmp(name, "pid") != 0)
        return -1;
    scenario_default(c, strcmp(name, "pd") == 0 ? SCEN_PD : SCEN_PID);
    return 0;
}

void scenario_default(scenario_config_t *c, scenario_kind_t kind)
{
    memset(c, 0, sizeof *c);
    c->kind = kind;
    /* the robot the build is for (make ROBOT=FILE): the controller's model and the plant */
    plant_params_built(&c->plant);
    c->model = rrr_model_built;
    c->plant_source = plant_built_source;
    c->plant_hash = plant_built_hash;
    sim_hal_default_config(&c->hal);
    c->hal.counts_per_rev = rrr_built_counts_per_rev;
    c->hal.supply = rr_to_double(rrr_built_supply);
    rrr_config_default(&c->rt);
    rrr_paper_scenario_t
        p; /* the paper's scenarios (firmware/runtime/paper.h); open loop and idle start at the PD's pose */
    rrr_paper_scenario(kind == SCEN_PID, &p);
    memcpy(c->est_init_error, p.est_init_error, sizeof c->est_init_error);
    memcpy(c->x0, p.x0, sizeof c->x0);
    c->rt.law = (rrr_law_t)p.law;
    c->traj = p.traj;
    c->metrics_from = p.metrics_from;
    c->duration = kind == SCEN_OPENLOOP ? 1.0 : kind == SCEN_IDLE ? 10.0 : p.duration;
    if (kind == SCEN_EXCITE) {
        c->x0[0] = 0.33, c->x0[1] = 0.37, c->x0[2] = -0.12;
        c->traj.kind = RRR_TRAJ_EXCITE;
        for (int i = 0; i < 3; i++)
            c->traj.x1[i] = rr_from_double(c->x0[i]);
        c->traj.radius = RR(0.05);
        c->traj.phi = RR(0.1);
        c->traj.omega = RR(2.5132741228718345); /* a 2.5 s period: harmonics up to 3.6 Hz */
        c->duration = 20.0;
    }
}

static int (*stop_fn)(void);

void scenario_set_stop(int (*stop)(void)) { stop_fn = stop; }

typedef struct {
    const scenario_config_t *c;
    scenario_result_t *res;
    sim_hal_t *hal;
    rrr_runtime_t *rt;
    scenario_hooks_t hooks;
    double sum_sq;
    long n_sq;
    double x_d[3]; /* the desired pose: the frame's while driving, the last one since */
    int have_x_d;
} run_ctx_t;

/* Called from the tick through the HAL: the truth is the plant's state now. */
static void on_frame(void *user, const struct rrr_telemetry_frame *f)
{
    run_ctx_t *r = user;
    const double *q = plant_q(&r->hal->plant), *qd = plant_qdot(&r->hal->plant);
    const double t = sim_hal_time(r->hal);
    scenario_result_t *res = r->res;
    /* the frame's x_d is the trajectory's only while driving (zero with the outputs off): the
     * errors are against the last desired pose from then on, and before the robot first drives
     * against where it rests (its start, or where homing parked it: scenario_run, homing_ended) */
    if (f->mode == RRR_MODE_RUNNING || f->mode == RRR_MODE_ARMED) {
        for (int i = 0; i < 3; i++)
            r->x_d[i] = rr_to_double(f->x_d[i]);
        r->have_x_d = 1;
    }
    double ex = q[6] - r->x_d[0], ey = q[7] - r->x_d[1], ephi = q[8] - r->x_d[2];
    double epos = sqrt(ex * ex + ey * ey), eest = 0;
    for (int k = 0; k < 6; k++)
        eest = fmax(eest, fabs(rr_to_double(f->yhat[k]) - q[3 + k]));
    if (epos > 1e-3 || fabs(ephi) > 1e-3)
        res->settle_time = -1; /* not settled yet: reset below */
    if (res->settle_time < 0 && epos <= 1e-3 && fabs(ephi) <= 1e-3)
        res->settle_time = t;
    if (eest > 1e-4)
        res->est_conv_time = -1;
    if (res->est_conv_time < 0 && eest <= 1e-4)
        res->est_conv_time = t;
    if (t >= res->rms_from - 1e-12) {
        r->sum_sq += epos * epos;
        r->n_sq++;
        res->max_pos_err_after = fmax(res->max_pos_err_after, epos);
        res->residual_max_after = fmax(res->residual_max_after, rr_to_double(r->rt->est.residual));
    }
    res->final_pos_err = epos;
    res->final_phi_err = fabs(ephi);
    res->est_err_final = eest;
    res->residual_final = rr_to_double(r->rt->est.residual);
    for (int i = 0; i < 3; i++)
        res->peak_u = fmax(res->peak_u, fabs(rr_to_double(f->u[i])));
    if (r->hooks.on_row) {
        scenario_row_t row = {t, q, qd, r->hal->u_applied, f, r->rt};
        r->hooks.on_row(r->hooks.user, &row);
    }
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int run_openloop(run_ctx_t *r, rrr_hal_t *hal, long nticks)
{
    const voltage_profile_t *v = &r->c->volts;
    int k = 0;
    for (long n = 0; n <= nticks; n++) {
        double t = sim_hal_time(r->hal);
        while (k + 1 < v->n && v->t[k + 1] <= t + 1e-12)
            k++;
        real_t u[3] = {0, 0, 0};
        if (v->n > 0 && t >= v->t[0] - 1e-12)
            for (int i = 0; i < 3; i++)
                u[i] = rr_from_double(v->u[k][i]);
        hal->watchdog_kick(hal->ctx); /* the runner is the loop here: without it the sink's watchdog cuts */
        int rc = hal->write_voltages(hal->ctx, u);
        for (int i = 0; i < 3; i++)
            r->res->peak_u = fmax(r->res->peak_u, fabs(r->hal->u_applied[i]));
        if (r->hooks.on_row) {
            scenario_row_t row = {t,   plant_q(&r->hal->plant), plant_qdot(&r->hal->plant), r->hal->u_applied, NULL,
                                  NULL};
            r->hooks.on_row(r->hooks.user, &row);
        }
        (void)rc;
        r->res->ticks++;
        if (n == nticks)
            break;
        if (stop_fn && stop_fn()) {
            r->res->stopped = 1;
            break;
        }
        if (hal->wait_tick(hal->ctx) < 0)
            return -1;
    }
    return 0;
}

void scenario_yhat0(const scenario_config_t *c, const double q0[PLANT_NQ], real_t yhat0[6])
{
    for (int k = 0; k < 6; k++)
        yhat0[k] = rr_from_double(q0[3 + k] + c->est_init_error[k]);
}

/* One run at a time per process (host code, not firmware): the simulated HAL is large. */
static sim_hal_t g_sim;
static rrr_runtime_t g_rt;

/* Everything before the first tick: the start pose, the simulated HAL, the runtime's
 * configuration and the start (the trajectory's check). 0, or -1 with the reason in err. */
static int prepare(run_ctx_t *r, double q[PLANT_NQ], double qd[PLANT_NQ], rrr_hal_t *hal, char *err, unsigned errlen)
{
    const scenario_config_t *c = r->c;
    if (c->start_joints) {
        if (plant_fk(&c->plant, c->start_theta, r->res->start_x, q)) {
            snprintf(err, errlen, "start joints (%g, %g, %g) rad do not assemble in the working mode",
                     c->start_theta[0], c->start_theta[1], c->start_theta[2]);
            return -1;
        }
    } else if (plant_ik(&c->plant, c->x0, q)) {
        snprintf(err, errlen, "start pose (%g, %g, %g) is unreachable", c->x0[0], c->x0[1], c->x0[2]);
        return -1;
    } else {
        memcpy(r->res->start_x, c->x0, sizeof r->res->start_x);
    }
    if (c->home && c->kind == SCEN_OPENLOOP) {
        snprintf(err, errlen, "homing needs a closed loop (pd, pid, idle, excite), not openloop");
        return -1;
    }
    if (c->boot && c->kind != SCEN_IDLE) {
        snprintf(err, errlen,
                 "a robot that powers up with no estimate (boot) waits for JIG or HOME: the idle scenario");
        return -1;
    }
    if (c->boot && c->hal.ideal_sensors) {
        snprintf(err, errlen,
                 "a robot that powers up with no estimate (boot) counts from where it is: --sensors encoder");
        return -1;
    }
    if (c->home && !c->rt.homing.enabled) {
        snprintf(err, errlen, "homing needs a robot file with referencing (robots/paper-referenced.yaml)");
        return -1;
    }
    if (c->home && (!c->hal.has_index || c->hal.ideal_sensors)) {
        snprintf(err, errlen,
                 "homing needs encoders with an index (a plant robot file with referencing, "
                 "--sensors encoder)");
        return -1;
    }
    if (!(c->duration >= 0) || !isfinite(c->duration) || (c->duration == 0 && c->kind == SCEN_OPENLOOP)) {
        snprintf(err, errlen, "duration must be a positive number of seconds (0, until stopped: a closed loop)");
        return -1;
    }
    sim_hal_config_t hc = c->hal;
    hc.tick_period = 1.0 / rr_to_double(c->rt.tick_hz);
    /* the sink's watchdog outlasts the gaps the run is allowed (--missed-max): a loop that may
     * miss N boundaries goes N + 1 ticks without a kick, and a cut inside an allowed gap would
     * be a fault (RRR_E_WATCHDOG) the run was configured to ride through */
    if (hc.watchdog_ticks > 0 && (uint32_t)hc.watchdog_ticks < c->rt.missed_max + 1u)
        hc.watchdog_ticks = (int)c->rt.missed_max + 1;
    hc.on_telemetry = on_frame;
    hc.user = r;
    hc.power_up_zero = c->home || c->boot; /* homing, a JIG: the counters read 0 where the robot is */
    if (sim_hal_init(r->hal, &hc, &c->plant, q, qd)) {
        snprintf(err, errlen,
                 "simulated HAL: bad configuration (tick period %g s must be a multiple of the plant step %g s)",
                 hc.tick_period, hc.plant_step);
        return -1;
    }
    *hal = sim_hal_bind(r->hal);
    if (c->kind == SCEN_OPENLOOP)
        return 0;
    rrr_config_t rc_cfg = c->rt;
    /* host time is not the robot's, paced or not: a tick the host ran late (or stopped) took no
     * simulated time; the robot's own late ticks (--inject overrun) come from wait_tick */
    rc_cfg.check_compute_time = 0;
    rrr_err_t e = rrr_runtime_init(r->rt, &c->model, &rc_cfg, hal);
    if (e != RRR_OK) {
        char why[300];
        if (gains_words_config(&c->rt, &c->model, e, why, sizeof why))
            snprintf(err, errlen, "runtime configuration refused: %s", why);
        else
            snprintf(err, errlen, "runtime configuration refused: %s", rrr_strerror(e));
        return -1;
    }
    scenario_yhat0(c, q, r->res->yhat0);
    if (c->home || c->boot)
        return 0; /* no estimate: the run HOMEs first (run_closed_loop), or waits for a JIG */
    e = c->kind == SCEN_IDLE ? rrr_runtime_set_estimate(r->rt, r->res->yhat0)
                             : rrr_runtime_start(r->rt, &c->traj, r->res->yhat0);
    if (e == RRR_E_DRIVE) {
        snprintf(err, errlen, "trajectory refused: %s, first at t = %.4g s of the path", rrr_strerror(e),
                 rr_to_double(r->rt->refused_at));
        return -1;
    }
    if (e == RRR_E_TRACKING) {
        snprintf(err, errlen,
                 "trajectory refused: the step to its first point asks a joint error beyond the "
                 "tracking limit (%g rad), which the first tick would trip: go there by a move or by nearer steps",
                 rr_to_double(c->rt.track_err_max));
        return -1;
    }
    if (e != RRR_OK) {
        snprintf(err, errlen, "trajectory refused: %s", rrr_strerror(e));
        return -1;
    }
    return 0;
}

/* The closed loop until the HAL's clock reaches the duration (missed boundaries are skipped). */
/* The latched fault now into the run's record (before a command can clear it, and after each tick). */
static void see_fault(run_ctx_t *r)
{
    const rrr_safety_t *s = &r->rt->safety;
    fault_log_see(&r->res->faults, s->fault, s->fault_tick, (double)s->fault_tick / rr_to_double(r->c->rt.tick_hz),
                  rr_to_double(s->fault_value));
}

/* Homing ended (the runtime left HOMING): its result, each joint's reference against the truth,
 * and the scenario started where homing parked the robot. 0 to go on, 1 to end the run. */
/* Whether a fault is one of homing's own, whose value is the joint's number. */
static int homing_fault(rrr_err_t e)
{
    return e == RRR_E_WIRING_NO_MOTION || e == RRR_E_WIRING_REVERSED || e == RRR_E_HOME_NO_STOP ||
           e == RRR_E_HOME_SHORT || e == RRR_E_HOME_NO_INDEX;
}

static int homing_ended(run_ctx_t *r, int scripted)
{
    scenario_result_t *res = r->res;
    const scenario_config_t *c = r->c;
    rrr_runtime_t *rt = r->rt;
    res->homing_time = sim_hal_time(r->hal);
    /* each reference against the truth, in counts: the readings count from the start's count
     * (sim_hal.h, power_up_zero) and read the middle of a count, so the right reference is that
     * count's angle, less what a glitch added to the counter since (the reading's own half count
     * apart), counted the other way by an encoder wired reversed (whose reading the controller
     * turns round, wiring.h); and the estimate's start against the platform's pose */
    const double rpc = 2 * M_PI / (double)c->hal.counts_per_rev;
    const double *q = plant_q(&r->hal->plant);
    for (int i = 0; i < 3; i++)
        res->reference_error_counts[i] =
            c->home ? rr_to_double(rt->homing.offset[i]) / rpc -
                          (double)(c->hal.encoder_sign[i] < 0 ? -1 : 1) *
                              (double)(r->hal->start_position[i] - r->hal->base_count[i] - (int64_t)r->hal->glitch[i])
                    /* a robot started on its jig, homed by a command: the readings count the joint
                       angle already, so the truth is the joint's angle less this reading (within the
                       reading's half count) */
                    : (rr_to_double(rt->homing.offset[i]) - (q[i] - rr_to_double(rt->joints.theta[i]))) / rpc;
    res->homing_pose_error = hypot(rr_to_double(rt->est.yhat[3]) - q[6], rr_to_double(rt->est.yhat[4]) - q[7]);
    res->homing_phi_error = fabs(rr_to_double(rt->est.yhat[5]) - q[8]);
    res->homing_path_measure = rr_to_double(rt->homing.path.measure);
    if (rt->safety.mode != RRR_MODE_IDLE) {
        res->homing_result = rt->safety.fault != RRR_OK ? rt->safety.fault : RRR_E_STATE;
        res->homing_stopped = rt->safety.fault == RRR_OK; /* a STOP, DISARM or ESTOP ended it */
        res->homing_joint = homing_fault(rt->safety.fault) ? (int)lround(rr_to_double(rt->safety.fault_value)) : 0;
        /* a batch run ends with its homing; a live one (until a signal) goes on in BOOT, FAULT
           or ESTOP, where CLEAR and HOME reach it */
        return scripted && c->duration > 0;
    }
    res->homing_result = RRR_OK;
    if (!rrr_safety_driving(&rt->safety))
        for (int i = 0; i < 3; i++) /* parked: the desired pose until the robot drives again */
            r->x_d[i] = q[6 + i];
    if (!scripted)
        return 0;                                       /* a HOME a command sent: the run goes on as it was */
    res->rms_from = res->homing_time + c->metrics_from; /* the metrics are the scenario's */
    r->sum_sq = 0;
    r->n_sq = 0;
    res->max_pos_err_after = res->residual_max_after = 0;
    if (c->kind == SCEN_IDLE)
        return 0;
    rrr_traj_spec_t spec = c->traj; /* from where homing parked the robot */
    if (spec.kind == RRR_TRAJ_MINJERK)
        for (int k = 0; k < 3; k++)
            spec.x0[k] = rt->est.yhat[3 + k];
    if (c->kind == SCEN_EXCITE)
        for (int k = 0; k < 3; k++)
            spec.x1[k] = rt->est.yhat[3 + k];
    res->start_result = rrr_runtime_start(rt, &spec, NULL);
    return res->start_result != RRR_OK;
}

static int run_closed_loop(run_ctx_t *r, long nticks)
{
    scenario_result_t *res = r->res;
    const scenario_config_t *c = r->c;
    int rc = 0;
    int homing = 0, scripted = 0; /* homing now; the run's own HOME (--home), before its scenario */
    if (c->home) {
        const rrr_cmd_t home = {.type = RRR_CMD_HOME};
        res->homing_ran = 1;
        res->homing_result = rrr_runtime_command(r->rt, &home);
        if (res->homing_result != RRR_OK)
            return 0;
        homing = scripted = 1;
    }
    for (;;) {
        if (!homing && r->rt->safety.mode == RRR_MODE_HOMING) { /* a HOME from a command */
            homing = res->homing_ran = 1;
            res->homing_stopped = 0;
        }
        if (homing && r->rt->safety.mode != RRR_MODE_HOMING) {
            homing = 0;
            const int end = homing_ended(r, scripted);
            if (end)
                break;
            if (scripted && nticks < SCENARIO_TICKS_MAX - (long)r->hal->tick)
                nticks += (long)r->hal->tick; /* the scenario's duration from here */
            scripted = 0;
        }
        if (scripted && sim_hal_time(r->hal) > SCENARIO_HOMING_MAX) {
            res->homing_result = RRR_E_STATE;
            res->homing_stopped = 1;
            break;
        }
        see_fault(r);
        if (r->hooks.between)
            r->hooks.between(r->hooks.user, r->rt, sim_hal_time(r->hal));
        see_fault(r); /* a command's own trip */
        const int stop = stop_fn && stop_fn();
        if (((long)r->hal->tick >= nticks && !scripted) || stop) {
            rrr_runtime_tick(r->rt); /* the last reading, at t = duration (or where it was stopped) */
            res->stopped = stop && (long)r->hal->tick < nticks;
            if (homing) { /* the run ended in homing: not homed */
                res->homing_result = RRR_E_STATE;
                res->homing_stopped = 1;
            }
            break;
        }
        rrr_runtime_step(r->rt);
        if (r->hal->plant_error) {
            rc = -1;
            break;
        }
    }
    see_fault(r);
    res->ticks = r->rt->tick;
    res->ticks_skipped = r->rt->ticks_skipped;
    sim_hal_wake_stats(r->hal, &res->wake_mean_us, &res->wake_p99_us, &res->wake_max_us);
    memcpy(res->late_hist, sim_hal_late_hist(r->hal), sizeof res->late_hist);
    res->host_stalls = r->hal->stalls;
    res->host_stall_max_s = 1e-9 * (double)r->hal->stall_max_ns;
    res->host_stall_total_s = 1e-9 * (double)r->hal->stall_total_ns;
    res->limit_ticks = r->rt->limit_ticks;
    res->worst_tick_ns = r->rt->worst_ns;
    res->fault = r->rt->safety.fault;
    res->outputs_cut_time = r->hal->watchdog_tripped ? r->hal->watchdog_cut_at : -1.0;
    res->outputs_cut_xy[0] = r->hal->watchdog_cut_xy[0];
    res->outputs_cut_xy[1] = r->hal->watchdog_cut_xy[1];
    if (res->fault != RRR_OK) {
        res->fault_time = (double)r->rt->safety.fault_tick / rr_to_double(c->rt.tick_hz);
        res->fault_value = rr_to_double(r->rt->safety.fault_value);
    }
    return rc;
}

double scenario_extra_deviation(const float *fxy, long fn, long foff, const float *nxy, long nn, double onset,
                                double hz, const scenario_result_t *r)
{
    const long from = (long)ceil(onset * hz - 1e-9);
    long to = foff >= 0 ? foff : fn - 1;
    double extra = 0;
    if (r->outputs_cut_time >= 0) {
        const long kc = lround(r->outputs_cut_time * hz);
        if (kc < to)
            to = kc;
        if (kc >= from && kc < nn)
            extra = hypot(r->outputs_cut_xy[0] - nxy[2 * kc], r->outputs_cut_xy[1] - nxy[2 * kc + 1]);
    }
    for (long k = from; k <= to && k < fn && k < nn; k++) /* fmax skips a NaN: a tick skipped */
        extra = fmax(extra, hypot((double)fxy[2 * k] - nxy[2 * k], (double)fxy[2 * k + 1] - nxy[2 * k + 1]));
    return extra;
}

int scenario_check(const scenario_config_t *c, char *err, unsigned errlen)
{
    scenario_result_t res;
    memset(&res, 0, sizeof res);
    run_ctx_t r = {.c = c, .res = &res, .hal = &g_sim, .rt = &g_rt};
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    rrr_hal_t hal;
    return prepare(&r, q, qd, &hal, err, errlen);
}

int scenario_run(const scenario_config_t *c, scenario_result_t *res, const scenario_hooks_t *hooks, char *err,
                 unsigned errlen)
{
    memset(res, 0, sizeof *res);
    fault_log_init(&res->faults);
    res->settle_time = res->est_conv_time = res->fault_time = -1;
    res->rms_from = c->metrics_from;
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    run_ctx_t r = {.c = c, .res = res, .hal = &g_sim, .rt = &g_rt};
    if (hooks)
        r.hooks = *hooks;
    rrr_hal_t hal;
    if (prepare(&r, q, qd, &hal, err, errlen))
        return -1;
    for (int i = 0; i < 3; i++) /* the desired pose until the robot drives: where it rests */
        r.x_d[i] = q[6 + i];
    const long nticks = c->duration > 0 ? lround(c->duration * rr_to_double(c->rt.tick_hz)) : SCENARIO_TICKS_MAX;
    const double w0 = wall_now();
    const int rc = c->kind == SCEN_OPENLOOP ? run_openloop(&r, &hal, nticks) : run_closed_loop(&r, nticks);
    res->wall_seconds = wall_now() - w0;
    res->sim_seconds = sim_hal_time(&g_sim);
    res->rms_pos_err = r.n_sq ? sqrt(r.sum_sq / (double)r.n_sq) : 0;
    if (rc) {
        snprintf(err, errlen, "the plant's constrained system became singular at t = %.4f s", sim_hal_time(&g_sim));
        return -1;
    }
    return 0;
}
