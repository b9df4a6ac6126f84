/* runtime.c - init and the tick (runtime.h); the other modules: runtime_internal.h. */
#include "runtime/runtime_internal.h"

/* one count of legs: the model's and the HAL contract's */
_Static_assert(RRR_NLEG == HAL_NJOINT, "the HAL reads one joint per leg");

RRR_COLD rrr_err_t rrr_runtime_init(rrr_runtime_t *rt, const rrr_model_t *m, const rrr_config_t *cfg,
                                    const rrr_hal_t *hal)
{
    if (!hal->read_joints || !hal->write_voltages || !hal->disable_outputs || !hal->time_ns || !hal->wait_tick ||
        !hal->watchdog_kick)
        return RRR_E_ARG;
    rrr_err_t err = rrr_config_check(cfg);
    if (err == RRR_OK)
        err = rrr_rt_check_sampled(m, cfg);
    for (int i = 0; i < RRR_NLEG && err == RRR_OK; i++) { /* the friction bound the drive observer allows */
        if (!rr_isfinite(m->coulomb[i]))
            err = RRR_E_NONFINITE;
        else if (m->coulomb[i] < RR(0.0))
            err = RRR_E_CONFIG;
    }
    if (err != RRR_OK)
        return err;
    rt->m = rt->dyn.m = m;
    rt->hal = *hal;
    rt->cfg = *cfg;
    rt->h = rr_div(RR(1.0), cfg->tick_hz);
    rt->period_ns = (uint32_t)rr_count_over(1000000000ul, cfg->tick_hz);
    rt->stale_ticks = rrr_rt_to_ticks(cfg, cfg->stale_time);
    rt->sat_max_ticks = rrr_rt_to_ticks(cfg, cfg->sat_max_time);
    rt->heartbeat_ticks = rrr_rt_to_ticks(cfg, cfg->heartbeat_time);
    rt->laws.pd.g = cfg->pd;
    rt->laws.pid.g = cfg->pid;
    rt->est_kmin = rrr_est_kmin(cfg->est.K);
    rrr_rt_derive_law(rt);
    rrr_pid_reset(&rt->laws.pid);
    rrr_safety_init(&rt->safety);
    rt->tick = rt->seq = rt->traj_tick0 = 0;
    rt->est_valid = rt->good_valid = rt->sensed_ok = rt->dyn.valid = 0;
    rt->health = RRR_OK;
    rt->worst_ns = rt->overruns = rt->limit_ticks = rt->ticks_skipped = 0;
    rt->sat_run = rt->since_command = rt->gap = 0;
    rt->branch_lag[0] = rt->branch_lag[1] = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        rt->track_run[i] = 0;
        rt->stale_net[i] = 0;
        rt->track_ref[i] = RR(0.0);
    }
    rt->fault_value = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        rt->u[i] = rt->theta[i] = rt->thetadot[i] = rt->theta_ref[i] = RR(0.0);
    rt->referenced = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        rt->idx_last[i] = 0u, rt->idx_period[i] = rt->idx_edge_at[i] = 0;
    rt->homing.step = RRR_HOMING_OFF;
    const hal_joints_t none = {{RR(0.0)}, {RR(0.0)}, {0}, RR(0.0), 0, {0}, {0u}, 0};
    rt->joints = none;
    rt->hal.disable_outputs(rt->hal.ctx);
    rt->cfg.sense.accel_max = rrr_rt_drive_accel_max(m, cfg);
    if ((err = rrr_dobs_init(&rt->dobs, &cfg->dobs, rt->h)) != RRR_OK)
        return err;
    rt->dobs.terms_at_w = 1; /* rrr_rt_dobs_terms */
    return rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h);
}

/* The time since the present trajectory began [s]: tick count over the rate (no
 * accumulated rounding of h). */
real_t rrr_rt_trajectory_time(const rrr_runtime_t *rt)
{
    return rr_ratio((int32_t)(rt->tick - rt->traj_tick0), rt->cfg.tick_hz); /* to 2^31 ticks: 24 days at 1 kHz */
}

/* ---- the stages of a tick ------------------------------------------------ */

static rrr_err_t read_and_sense(rrr_runtime_t *rt)
{
    /* zeroed: a HAL that fills only version 1's fields reports no index (has_index 0) */
    hal_joints_t j = {{RR(0.0)}, {RR(0.0)}, {0}, RR(0.0), 0, {0}, {0u}, 0};
    if (rt->hal.read_joints(rt->hal.ctx, &j) < 0)
        return RRR_E_HAL;
    rrr_wiring_reading(&rt->cfg.wiring, &j); /* the joints' sense, before anything reads it */
    rt->joints = j;
    if (rt->referenced) /* homed: the reading plus the reference is the joint angle */
        for (int i = 0; i < RRR_NLEG; i++)
            j.theta[i] = rr_add(j.theta[i], rt->theta_ref[i]);
    for (int i = 0; i < RRR_NLEG; i++) {
        rt->frame.theta[i] = j.theta[i];
        rt->frame.hal_thetadot[i] = j.thetadot[i];
        rt->frame.counts[i] = j.counts[i];
    }
    rt->frame.has_velocity = (uint8_t)(j.has_velocity != 0);
    rt->frame.rad_per_count = j.rad_per_count;
    rrr_err_t err = rrr_sense_update(&rt->sense, &j, rt->h, rt->theta, rt->thetadot);
    rt->fault_value = rt->sense.jump;
    if (err == RRR_E_ENCODER && rt->safety.mode == RRR_MODE_BOOT &&
        rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h) == RRR_OK)
        /* in BOOT there is no pose to keep: the velocity loop starts again from this reading, so
         * that the readings after it are judged against it, not against the last good one for
         * ever (a counter that jumped stays jumped, and JIG and HOME need a sensed reading). A
         * robot with a pose keeps the refusal: the tick latches it in IDLE, and a CLEAR of a
         * referenced robot goes to BOOT (its counts in doubt), where this restarts it. */
        err = rrr_sense_update(&rt->sense, &j, rt->h, rt->theta, rt->thetadot);
    return err;
}

/* u = tau / B_s (R^T B_s = B_s on the active joints), then the voltage limit. */
static rrr_err_t voltage_limits(rrr_runtime_t *rt, const real_t tau[RRR_NLEG], int limited[RRR_NLEG])
{
    const real_t umax = rt->cfg.u_max, umin = rr_neg(umax); /* u_max > 0 (rrr_config_check) */
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t u = rr_div(tau[i], rrr_model_bs(rt->m, i)); /* rounded once: a product with 1/B_s rounds twice */
        if (!rr_isfinite(u)) {
            rt->fault_value = rr_from_int(i);
            return RRR_E_NONFINITE;
        }
        limited[i] = u > umax || u < umin;
        rt->u[i] = u > umax ? umax : (u < umin ? umin : u);
        if (limited[i])
            rt->frame.limits |= RRR_LIMIT_VOLTAGE;
    }
    return RRR_OK;
}

/* The voltages rt->u (the joints' sense) to the motors, each turned round where its leads are
 * (wiring.h); what the HAL applied back into rt->u, in the joints' sense. */
static rrr_err_t write_outputs(rrr_runtime_t *rt, int limited[RRR_NLEG])
{
    real_t motor[RRR_NLEG];
    rrr_wiring_motor(&rt->cfg.wiring, rt->u, motor);
    int r = rt->hal.write_voltages(rt->hal.ctx, motor);
    if (r == HAL_E_WATCHDOG)
        return RRR_E_WATCHDOG; /* the voltages were not held: the outputs went off by themselves */
    if (r < 0)
        return RRR_E_HAL;
    if (rt->hal.applied_voltages) { /* what the motors received: the observer and the frame use it */
        rt->hal.applied_voltages(rt->hal.ctx, motor);
        rrr_wiring_motor(&rt->cfg.wiring, motor, rt->u);
    }
    if (r > 0) {
        rt->frame.limits |= RRR_LIMIT_SINK;
        for (int i = 0; i < RRR_NLEG; i++)
            limited[i] = 1;
    }
    return RRR_OK;
}

static void emit_telemetry(rrr_runtime_t *rt, real_t t, const real_t x_d[RRR_NLEG], const rrr_ik_t *target)
{
    rrr_telemetry_frame_t *f = &rt->frame;
    f->seq = rt->seq++;
    f->tick = rt->tick;
    f->t = t;
    f->mode = (uint8_t)rt->safety.mode;
    f->fault = (uint8_t)rt->safety.fault;
    f->fault_value = rt->safety.fault_value;
    for (int i = 0; i < RRR_NLEG; i++) {
        f->thetadot[i] = rt->thetadot[i];
        f->theta_d[i] = target->theta[i];
        f->thetadot_d[i] = target->thetadot[i];
        f->thetaddot_d[i] = target->thetaddot[i];
        f->x_d[i] = x_d[i];
        f->u[i] = rt->u[i];
    }
    for (int k = 0; k < RRR_NY; k++) {
        f->yhat[k] = rt->est.yhat[k];
        f->yhat_dot[k] = rt->est.yhat_dot[k];
        f->phi_res[k] = rt->est.phi[k];
    }
    if (rt->hal.telemetry)
        rt->hal.telemetry(rt->hal.ctx, f);
}

/* The end of a stage begun at `since` (HAL clock): its time into stage_ns[stage]; returns now,
 * where the next stage begins. */
static uint64_t stage_end(rrr_runtime_t *rt, unsigned stage, uint64_t since)
{
    const uint64_t now = rt->hal.time_ns(rt->hal.ctx);
    rt->stage_ns[stage] = (uint32_t)(now - since);
    return now;
}

/* The estimator (23), in every mode, once it has a starting estimate: the estimate must stay on
 * the robot's branch, and a healthy one is kept (y_good) for a CLEAR to re-establish from. */
static rrr_err_t estimate(rrr_runtime_t *rt, rrr_err_t err)
{
    if (err != RRR_OK || !rt->est_valid)
        return err;
    if ((err = rrr_est_update(&rt->est, rt->m, rt->theta, rt->thetadot, rt->h)) != RRR_OK)
        return err;
    if ((err = rrr_kin_mode(rt->m, &rt->est.ev)) != RRR_OK) {
        rt->fault_value = rt->est.ev.det; /* the estimate left the robot's branch */
        return err;
    }
    if (rt->est.residual <= rt->cfg.residual_max) {
        rt->good_valid = 1;
        for (int k = 0; k < RRR_NY; k++)
            rt->y_good[k] = rt->est.yhat[k];
        for (int i = 0; i < RRR_NLEG; i++)
            rt->theta_good[i] = rt->theta[i];
    }
    return RRR_OK;
}

/* Driving (ARMED or RUNNING), after a healthy sensing and estimate (err): the joint speeds, the
 * trajectory and its inverse kinematics (x_d, target), the hold probe, the law, the voltage
 * limits, the plausibility checks, the outputs. Any error is a fault: the outputs off in this
 * tick. */
static void drive(rrr_runtime_t *rt, rrr_err_t err, real_t t, const real_t u_prev[RRR_NLEG], real_t x_d[RRR_NLEG],
                  rrr_ik_t *target, uint64_t stamp)
{
    const rrr_law_ops_t *law = rrr_law_ops(rt->cfg.law);
    const rrr_law_in_t in = {rt->m, &rt->est, rt->theta, rt->thetadot, &rt->dyn};
    /* the law writes tau; zeroed, as x_d and target are: make prove's Eva merges the paths
     * where the law ran with those where it did not, and must still see it defined */
    real_t tau[RRR_NLEG] = {RR(0.0), RR(0.0), RR(0.0)};
    int limited[RRR_NLEG] = {0, 0, 0};
    if (err == RRR_OK)
        err = rrr_rt_speeds(rt);
    if (err == RRR_OK)
        err = rrr_traj_sample(&rt->traj, rt->m, t, x_d, target);
    if (err == RRR_OK)
        err = rrr_rt_probe(rt, target); /* a joint held still must follow a small move */
    stamp = stage_end(rt, 2, stamp);
    if (err == RRR_OK)
        law->update(&rt->laws, &in, target, tau); /* (5) or (8)-(9) */
    (void)stage_end(rt, 3, stamp);
    if (err == RRR_OK)
        err = voltage_limits(rt, tau, limited);
    if (err == RRR_OK)
        err = rrr_rt_plausibility(rt, target, x_d, u_prev);
    if (err == RRR_OK)
        err = write_outputs(rt, limited);
    if (err != RRR_OK) {
        rrr_rt_fault(rt, err);
        return;
    }
    if (law->integrate(&rt->laws, rt->h, limited))
        rt->frame.limits |= RRR_LIMIT_ANTIWINDUP;
    if (rt->frame.limits)
        rt->limit_ticks++;
}

/* HOMING: the sequence of homing.h on the sensed readings, within the speed fault, its voltages
 * limited and written; at its end the reference taken, the sensing started again on the
 * referenced readings and the estimator at the referenced pose: IDLE, homed. Any error is a
 * fault with the joint's number (1..3) as its value. */
RRR_COLD static void home(rrr_runtime_t *rt, rrr_err_t err)
{
    real_t u[RRR_NLEG];
    if (err == RRR_OK) /* the heartbeat holds while homing drives, too */
        err = rrr_rt_heartbeat(rt);
    if (err == RRR_OK)
        err = rrr_rt_speeds(rt);
    if (err == RRR_OK) {
        err = rrr_homing_update(&rt->homing, rt->m, &rt->joints, rt->theta, rt->thetadot, rt->h, u);
        /* the joint homing names (1..3); the path check names none (0) */
        rt->fault_value = err == RRR_E_HOME_PATH ? RR(0.0) : rr_from_int((rt->homing.fail_joint & 3) + 1);
    }
    for (int i = 0; i < RRR_NLEG && err == RRR_OK; i++) {
        const real_t umax = rt->cfg.u_max;
        rt->u[i] = u[i] > umax ? umax : (u[i] < rr_neg(umax) ? rr_neg(umax) : u[i]);
    }
    if (err == RRR_OK) {
        int limited[RRR_NLEG] = {0, 0, 0};
        err = write_outputs(rt, limited);
    }
    if (err != RRR_OK) {
        rrr_rt_fault(rt, err);
        return;
    }
    if (rt->homing.step != RRR_HOMING_DONE)
        return;
    rrr_rt_outputs_off(rt); /* parked where the index edges stopped it */
    for (int i = 0; i < RRR_NLEG; i++)
        rt->theta_ref[i] = rt->homing.offset[i];
    rt->referenced = 1;
    rrr_sense_shift(&rt->sense, rt->theta_ref); /* the readings' frame moves by the reference */
    for (int i = 0; i < RRR_NLEG; i++)          /* this tick's reading, referenced */
        rt->theta[i] = rr_add(rt->theta[i], rt->theta_ref[i]);
    rrr_rt_index_start(rt);
    if (rrr_runtime_set_estimate(rt, rt->homing.y) != RRR_OK) {
        rt->referenced = 0; /* not homed: no reference, and no index check on it */
        rt->fault_value = RR(0.0);
        rrr_rt_fault(rt, RRR_E_ASSEMBLY);
        return;
    }
    rrr_safety_homed(&rt->safety);
    rt->health = estimate(rt, RRR_OK); /* on this tick's referenced reading */
}

/* The tick's compute time through the HAL clock, since t0: the deadline covers read to write. */
static void compute_time(rrr_runtime_t *rt, uint64_t t0)
{
    const uint64_t dt = rt->hal.time_ns(rt->hal.ctx) - t0;
    rt->frame.compute_ns = dt > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)dt;
    if (rt->frame.compute_ns > rt->worst_ns)
        rt->worst_ns = rt->frame.compute_ns;
    /* a tick longer than the period has missed the boundary after it: as many as missed_max
     * allows (a host's scheduling, --missed-max) is the gap the boundary then bridges */
    if (rt->cfg.check_compute_time && dt > (uint64_t)rt->period_ns * (rt->cfg.missed_max + 1u) &&
        rrr_safety_outputs_on(&rt->safety)) {
        rt->overruns++;
        rt->fault_value = rr_from_ratio((long long)(rt->frame.compute_ns / 1000u), 1000000); /* [s], to the us */
        rrr_rt_fault(rt, RRR_E_OVERRUN);
    }
}

/* ---- the tick -------------------------------------------------------------- */

void rrr_runtime_tick(rrr_runtime_t *rt)
{
    /* 1. the start: the HAL clock, the watchdog; stage_ns: read+sense, estimate, trajectory
     * (with the checks before the law), law; the last two stay 0 while not driving */
    const uint64_t t0 = rt->hal.time_ns(rt->hal.ctx);
    rt->hal.watchdog_kick(rt->hal.ctx);
    rt->frame.limits = 0;
    rt->dyn.valid = 0;
    rt->stage_ns[2] = rt->stage_ns[3] = 0;
    real_t x_d[RRR_NLEG] = {RR(0.0), RR(0.0), RR(0.0)}, u_prev[RRR_NLEG];
    rrr_ik_t target = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
    for (int i = 0; i < RRR_NLEG; i++)
        u_prev[i] = rt->u[i];

    /* 2. the HAL's reading, in the joints' sense (the wiring), sensed */
    rrr_err_t err = read_and_sense(rt);
    rt->sensed_ok = err == RRR_OK;
    if (err == RRR_E_ENCODER && rt->safety.mode == RRR_MODE_IDLE)
        rrr_rt_fault(rt, RRR_E_ENCODER); /* held with a pose: a counter that jumped puts it in doubt */
    uint64_t stamp = stage_end(rt, 0, t0);
    /* 3. the estimate (23), in every mode */
    err = estimate(rt, err);
    stamp = stage_end(rt, 1, stamp);
    const real_t t = rrr_rt_trajectory_time(rt); /* the trajectory stage's, and the frame's */
    rt->health = err;
    /* 4. driving: the law on the trajectory, the outputs written; else the outputs off (6: any
     * error is a fault, the outputs off in this tick) */
    if (rrr_safety_driving(&rt->safety))
        drive(rt, err, t, u_prev, x_d, &target, stamp);
    else if (rt->safety.mode == RRR_MODE_HOMING)
        home(rt, err);
    else
        rrr_rt_outputs_off(rt);
    /* 5. does each joint move as its drive makes it? */
    rrr_rt_supervise(rt);
    /* 7. the compute time, the frame (the estimate this tick used, before its update), the
     * estimator integrated to the next tick */
    compute_time(rt, t0);
    emit_telemetry(rt, t, x_d, &target);
    if (rt->est_valid && rt->health == RRR_OK)
        rrr_est_advance(&rt->est, rt->h);
    rt->gap = 0;
    rt->tick++;
}

const rrr_dyn_terms_t *rrr_rt_dyn(rrr_runtime_t *rt)
{
    return rrr_dyn_cached(&rt->dyn, &rt->est.ev, rt->thetadot, rt->est.ydot_kin);
}

const rrr_dyn_terms_t *rrr_rt_dobs_terms(rrr_runtime_t *rt, rrr_dyn_terms_t *buf)
{
    if (!rt->dobs.started) /* it starts on thetadot */
        return rrr_rt_dyn(rt);
    if (rt->dyn.valid) /* the law's (the PID's): its M_theta */
        for (int k = 0; k < RRR_NLEG * RRR_NLEG; k++)
            buf->M[k] = rt->dyn.terms.M[k];
    else /* no law needs n at thetadot this tick (the PD's): M_theta alone */
        rrr_dyn_mass_theta(rt->m, &rt->est.ev, buf->M);
    rrr_dyn_n_at(rt->m, &rt->est.ev, rt->dobs.w, buf->n);
    return buf;
}

/* Skipped boundaries are time that passed with the voltages held: the sensing, the estimate
 * and the drive observer move across it, so that the next tick judges the motion of the time
 * that really passed (not of one tick), and the runtime's counters of time count it. */
RRR_COLD static void bridge_gap(rrr_runtime_t *rt, uint32_t missed)
{
    rt->gap = missed;
    rrr_sense_skip(&rt->sense, missed);
    if (missed > RRR_SENSE_GAP_MAX) /* too long to predict across: the sensing starts again */
        return;
    if (rt->est_valid && rt->health == RRR_OK) /* (23) integrated on to the tick that comes */
        rrr_est_advance(&rt->est, rr_mul(rt->h, rr_from_int((long)missed)));
    if (rt->dobs.started) {
        rrr_dyn_terms_t t = {{RR(0.0)}, {RR(0.0)}}; /* zeroed for the proof, as in supervision.c */
        rrr_err_t err = rrr_dobs_skip(&rt->dobs, rt->m, rrr_rt_dobs_terms(rt, &t), rt->thetadot, rt->u, missed);
        if (err != RRR_OK && rrr_safety_driving(&rt->safety)) {
            rt->fault_value = RR(0.0);
            rrr_rt_fault_at(rt, err, rt->tick - 1u);
        }
    }
}

rrr_err_t rrr_runtime_boundary(rrr_runtime_t *rt, int missed)
{
    if (missed > 0) { /* counted in every mode; a fault only while the outputs are on */
        rt->overruns++;
        bridge_gap(rt, (uint32_t)missed); /* with the voltages that were held over the gap */
    }
    if (rrr_safety_outputs_on(&rt->safety) && (missed < 0 || (uint32_t)missed > rt->cfg.missed_max)) {
        rt->fault_value = rr_from_int(missed);
        rrr_rt_fault_at(rt, missed > 0 ? RRR_E_OVERRUN : RRR_E_HAL, rt->tick - 1u); /* the tick that ran late */
    }
    if (missed > 0) { /* skipped, never caught up: the clock follows the tick source */
        rt->tick += (uint32_t)missed;
        rt->ticks_skipped += (uint32_t)missed;
    }
    return rt->safety.fault;
}

rrr_err_t rrr_runtime_step(rrr_runtime_t *rt)
{
    rrr_runtime_tick(rt);
    return rrr_runtime_boundary(rt, rt->hal.wait_tick(rt->hal.ctx));
}
