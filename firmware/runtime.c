#include "runtime.h"

#include "gains_sampled.h"
#include <stddef.h>

void rrr_config_default(rrr_config_t *c)
{
    c->tick_hz = RR(1000.0);
    c->law = RRR_LAW_PD;
    for (int i = 0; i < RRR_NLEG; i++) {
        c->pd.Kp[i] = RR(950.0); /* Section 4.2 */
        c->pd.Kd[i] = RR(120.0);
        c->ctc.Kp[i] = RR(2850.0); /* Section 4.3 */
        c->ctc.Ki[i] = RR(100.0);
        c->ctc.Kd[i] = RR(250.0);
    }
    for (int k = 0; k < RRR_NY; k++)
        c->est.K[k] = RR(100.0); /* Section 4.1 */
    c->est.method = RRR_EST_EULER;
    c->sense.bandwidth = RR(200.0);
    c->sense.speed_max = RR(60.0); /* above the motors' no-load speed at 48 V (48 rad/s) */
    c->sense.accel_max = RR(0.0);  /* set from the model by rrr_runtime_init */
    c->dobs.wo = RR(50.0);
    c->dobs.d_max = RR(0.8);
    c->dobs.slow_time = RR(0.1);
    c->dobs.slow_max = RR(0.04);
    c->dobs.long_time = RR(1.0);
    c->dobs.long_max = RR(0.01);
    c->dobs.rel = RR(0.25);
    c->u_max = RR(48.0);
    c->residual_max = RR(0.05);
    c->speed_fault = RR(20.0);
    c->track_err_max = RR(1.0);
    c->stale_time = RR(0.1);
    c->stale_volts = RR(1.0); /* a horizontal robot at rest needs almost no voltage */
    c->track_hold_err = RR(0.05);
    c->track_hold_time = RR(1.0);
    c->sat_max_time = RR(0.5);
    c->heartbeat_time = RR(0.0);
    c->missed_max = 0;
    c->check_compute_time = 1;
}

static rrr_err_t check_positive(real_t v)
{
    if (!rr_isfinite(v))
        return RRR_E_NONFINITE;
    return v > RR(0.0) ? RRR_OK : RRR_E_CONFIG;
}

rrr_err_t rrr_config_check(const rrr_config_t *c)
{
    if (!rr_isfinite(c->tick_hz))
        return RRR_E_NONFINITE;
    if (!(c->tick_hz >= RR(500.0) && c->tick_hz <= RRR_TICK_HZ_MAX))
        return RRR_E_CONFIG;
    if (c->law != RRR_LAW_PD && c->law != RRR_LAW_CTC)
        return RRR_E_CONFIG;
    rrr_err_t err = c->law == RRR_LAW_PD ? rrr_pd_check(&c->pd) : rrr_ctc_check(&c->ctc);
    if (err != RRR_OK)
        return err;
    const real_t vals[] = {c->u_max, c->residual_max, c->speed_fault, c->track_err_max, c->track_hold_err};
    for (unsigned k = 0; k < sizeof vals / sizeof vals[0]; k++)
        if ((err = check_positive(vals[k])) != RRR_OK)
            return err;
    const real_t nonneg[] = {c->stale_volts, c->stale_time, c->sat_max_time, c->track_hold_time,
                             c->heartbeat_time};
    for (unsigned k = 0; k < sizeof nonneg / sizeof nonneg[0]; k++) {
        if (!rr_isfinite(nonneg[k]))
            return RRR_E_NONFINITE;
        if (nonneg[k] < RR(0.0) || nonneg[k] > RR(3600.0))
            return RRR_E_CONFIG;
    }
    if (c->missed_max > 1000)
        return RRR_E_CONFIG;
    const real_t h = rr_div(RR(1.0), c->tick_hz);
    rrr_est_t est;
    const real_t y0[RRR_NY] = {RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0)};
    if ((err = rrr_est_init(&est, &c->est, y0)) != RRR_OK)
        return err;
    if ((err = rrr_est_check_rate(&c->est, h)) != RRR_OK)
        return err;
    rrr_dobs_t o;
    if ((err = rrr_dobs_init(&o, &c->dobs, h)) != RRR_OK)
        return err;
    rrr_sense_t s;
    return rrr_sense_init(&s, &c->sense, h);
}

/* A duration [s] in ticks at the configured rate, rounded (an hour at 20 kHz fits: the
 * product is not a real_t). */
static uint32_t to_ticks(const rrr_config_t *cfg, real_t seconds)
{
    return (uint32_t)rr_mul_to_count(seconds, cfg->tick_hz);
}

/* The most the drive can accelerate a joint [rad/s^2], for the sensing's plausibility check:
 * thetaddot = M_theta^-1 (B_s u - D_s thetadot - C_theta thetadot - g) with M_theta >= r^2 Jm
 * (the rotor's reflected inertia; the links only add to it), each motor at the voltage limit,
 * each joint at the speed fault w (beyond it the loop faults anyway), and the velocity-product
 * terms bounded by w^2: a_max = (2 (B_s u_max + D_s w) + w^2) / (r^2 Jm), the 2 for the coupling
 * of three joints (the norm of a 3-vector of such torques is at most sqrt(3) times the largest).
 * The paper's robot: (2 (480 + 200) + 400) / 1 = 1760 rad/s^2. */
static real_t drive_accel_max(const rrr_model_t *m, const rrr_config_t *c)
{
    const real_t w = c->speed_fault;
    const real_t torque = rr_dot2(rrr_model_bs(m), c->u_max, rrr_model_ds(m), w);
    return rr_div(rr_add(rr_mul(RR(2.0), torque), rr_mul(w, w)), rr_mul(rr_mul(m->r, m->r), m->Jm));
}

/* The selected law's gains against the sampled loop at the configured tick (gains_sampled.h). */
static rrr_err_t check_sampled(const rrr_model_t *m, const rrr_config_t *c)
{
    const real_t h = rr_div(RR(1.0), c->tick_hz);
    return c->law == RRR_LAW_PD ? rrr_pd_check_sampled(&c->pd, m, h) : rrr_ctc_check_sampled(&c->ctc, h);
}

rrr_err_t rrr_runtime_init(rrr_runtime_t *rt, const rrr_model_t *m, const rrr_config_t *cfg, const rrr_hal_t *hal)
{
    if (!hal->read_joints || !hal->write_voltages || !hal->disable_outputs || !hal->time_ns || !hal->wait_tick ||
        !hal->watchdog_kick)
        return RRR_E_ARG;
    rrr_err_t err = rrr_config_check(cfg);
    if (err == RRR_OK)
        err = check_sampled(m, cfg);
    if (err != RRR_OK)
        return err;
    rt->m = m;
    rt->hal = *hal;
    rt->cfg = *cfg;
    rt->h = rr_div(RR(1.0), cfg->tick_hz);
    rt->period_ns = (uint32_t)rr_count_over(1000000000ul, cfg->tick_hz);
    rt->stale_ticks = to_ticks(cfg, cfg->stale_time);
    rt->sat_max_ticks = to_ticks(cfg, cfg->sat_max_time);
    rt->track_hold_ticks = to_ticks(cfg, cfg->track_hold_time);
    rt->heartbeat_ticks = to_ticks(cfg, cfg->heartbeat_time);
    rt->pd.g = cfg->pd;
    rt->ctc.g = cfg->ctc;
    rrr_ctc_reset(&rt->ctc);
    rrr_safety_init(&rt->safety);
    rt->tick = rt->seq = rt->traj_tick0 = 0;
    rt->est_valid = rt->good_valid = rt->sensed_ok = 0;
    rt->health = RRR_OK;
    rt->worst_ns = rt->overruns = rt->limit_ticks = rt->ticks_skipped = 0;
    rt->sat_run = rt->since_command = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        rt->track_run[i] = 0;
    rt->fault_value = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        rt->u[i] = rt->theta[i] = rt->thetadot[i] = RR(0.0);
    rt->hal.disable_outputs(rt->hal.ctx);
    rt->cfg.sense.accel_max = drive_accel_max(m, cfg);
    if ((err = rrr_dobs_init(&rt->dobs, &cfg->dobs, rt->h)) != RRR_OK)
        return err;
    return rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h);
}

rrr_err_t rrr_runtime_set_gains(rrr_runtime_t *rt, rrr_law_t law, const rrr_pd_gains_t *pd, const rrr_ctc_gains_t *ctc)
{
    rrr_config_t c = rt->cfg;
    c.law = law;
    if (pd)
        c.pd = *pd;
    if (ctc)
        c.ctc = *ctc;
    rrr_err_t err = rrr_config_check(&c);
    if (err == RRR_OK)
        err = check_sampled(rt->m, &c);
    if (err != RRR_OK)
        return err;
    if (law != rt->cfg.law)
        rrr_ctc_reset(&rt->ctc); /* a new law starts with an empty integral */
    rt->cfg = c;
    rt->pd.g = c.pd;
    rt->ctc.g = c.ctc;
    return RRR_OK;
}

rrr_err_t rrr_runtime_set_estimate(rrr_runtime_t *rt, const real_t yhat0[RRR_NY])
{
    rrr_est_t est;
    rrr_err_t err = rrr_est_init(&est, &rt->cfg.est, yhat0);
    if (err != RRR_OK)
        return err;
    rt->est = est;
    rt->est_valid = 1;
    rt->good_valid = 0;
    rrr_dobs_reset(&rt->dobs);
    rrr_safety_booted(&rt->safety);
    return RRR_OK;
}

/* A motion may ask at most 80 % of what the drive gives: of the joint speed (the smaller of the
 * speed fault and the no-load speed u_max / (Ke r)) and of the voltage limit; the feedback
 * needs the rest. */
#define DRIVE_SHARE RR(0.8)
static rrr_err_t check_drive(rrr_runtime_t *rt, const rrr_traj_t *traj)
{
    const real_t no_load = rr_div(rt->cfg.u_max, rr_mul(rt->m->Ke, rt->m->r));
    const rrr_drive_limits_t lim = {rr_mul(DRIVE_SHARE, rr_min(rt->cfg.speed_fault, no_load)),
                                    rr_mul(DRIVE_SHARE, rt->cfg.u_max)};
    return rrr_traj_check_drive(traj, rt->m, &lim, &rt->refused_at);
}

/* The path's first point is reached by a step from where the robot is (a setpoint, a circle that
 * starts away from the platform, a scenario's move): checked along the joints' path, so that
 * the platform arrives there and not on another solution of the same joint angles. */
static rrr_err_t check_start(const rrr_runtime_t *rt, const rrr_traj_t *traj, const real_t theta[RRR_NLEG],
                             const real_t y[RRR_NY])
{
    real_t p0[RRR_NLEG], v0[RRR_NLEG], a0[RRR_NLEG];
    rrr_traj_pose(&traj->spec, RR(0.0), p0, v0, a0);
    return rrr_traj_check_step(rt->m, theta, y, p0);
}

/* Begin trajectory spec now (already validated by rrr_traj_set into traj). */
static void begin(rrr_runtime_t *rt, const rrr_traj_t *traj)
{
    rt->traj = *traj;
    rt->traj_tick0 = rt->tick;
    for (int i = 0; i < RRR_NLEG; i++)
        rt->track_run[i] = 0;
}

rrr_err_t rrr_runtime_start(rrr_runtime_t *rt, const rrr_traj_spec_t *spec, const real_t yhat0[RRR_NY])
{
    if (rt->safety.mode != RRR_MODE_IDLE && !(yhat0 && rt->safety.mode == RRR_MODE_BOOT))
        return RRR_E_STATE;
    rrr_traj_t traj;
    rrr_err_t err = rrr_traj_set(&traj, rt->m, spec);
    if (err == RRR_OK)
        err = check_drive(rt, &traj);
    if (err != RRR_OK)
        return err;
    { /* from the start pose to the path's first point is a step: where will the joints take it? */
        const real_t *y0 = yhat0 ? yhat0 : rt->est.yhat;
        rrr_ik_t ik0;
        if ((err = rrr_kin_ik(rt->m, y0 + 3, NULL, NULL, &ik0)) != RRR_OK ||
            (err = check_start(rt, &traj, ik0.theta, y0)) != RRR_OK)
            return err;
    }
    if (yhat0) {
        rrr_est_t est;
        if ((err = rrr_est_init(&est, &rt->cfg.est, yhat0)) != RRR_OK)
            return err;
        if ((err = rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h)) != RRR_OK)
            return err;
        rt->est = est;
        rt->est_valid = 1;
        rt->good_valid = 0;
        rrr_dobs_reset(&rt->dobs);
        rrr_safety_booted(&rt->safety);
    } else if (!rt->est_valid) {
        return RRR_E_STATE; /* no estimate to control with */
    }
    rrr_ctc_reset(&rt->ctc);
    begin(rt, &traj);
    rt->since_command = 0;
    rt->sat_run = 0;
    (void)rrr_safety_arm(&rt->safety);
    return rrr_safety_start(&rt->safety);
}

/* The time since the present trajectory began [s]: tick count over the rate (no
 * accumulated rounding of h). */
static real_t trajectory_time(const rrr_runtime_t *rt)
{
    return rr_ratio((long long)(rt->tick - rt->traj_tick0), rt->cfg.tick_hz);
}

/* The pose the present trajectory asks for now. */
static void present_target(const rrr_runtime_t *rt, real_t x[RRR_NLEG])
{
    real_t xd[RRR_NLEG], xdd[RRR_NLEG];
    rrr_traj_pose(&rt->traj.spec, trajectory_time(rt), x, xd, xdd);
}

/* Re-establish the estimate after a fault: the forward kinematics of the measured joints,
 * continued from the last healthy estimate along the joints' path since (rrr_kin_follow, so on
 * the branch the robot moved on, not whichever solution is nearest), and accepted only on the
 * robot's assembly and working mode (rrr_kin_mode). On success the estimator restarts there and
 * the health is good again; on failure nothing changes. Up to 64 FK solves: a command's cost,
 * not a tick's (the outputs are off in FAULT). */
static rrr_err_t reestablish(rrr_runtime_t *rt)
{
    if (!rt->good_valid)
        return RRR_E_STATE;
    real_t y[RRR_NY];
    for (int k = 0; k < RRR_NY; k++)
        y[k] = rt->y_good[k];
    rrr_err_t err = rrr_kin_follow(rt->m, rt->theta_good, rt->theta, y, 64);
    rrr_kin_eval_t ev;
    if (err == RRR_OK)
        err = rrr_kin_eval(rt->m, rt->theta, y, &ev);
    if (err == RRR_OK)
        err = rrr_kin_mode(rt->m, &ev);
    rrr_est_t est;
    if (err == RRR_OK)
        err = rrr_est_init(&est, &rt->cfg.est, y);
    if (err != RRR_OK)
        return err;
    rt->est = est;
    rt->health = RRR_OK;
    rrr_dobs_reset(&rt->dobs);
    return RRR_OK;
}

rrr_err_t rrr_runtime_command(rrr_runtime_t *rt, const rrr_cmd_t *cmd)
{
    rrr_traj_spec_t spec = {RRR_TRAJ_HOLD, {RR(0.0)}, {RR(0.0)}, RR(0.0), {RR(0.0)}, RR(0.0), RR(0.0), RR(0.0), RR(0.0)};
    rrr_traj_t traj;
    rrr_err_t err;
    switch (cmd->type) {
    case RRR_CMD_ARM:
        if (rt->safety.mode != RRR_MODE_IDLE || !rt->est_valid)
            return RRR_E_STATE;
        if (rt->health != RRR_OK)
            return rt->health; /* the refusal says why */
        for (int i = 0; i < RRR_NLEG; i++)
            spec.x1[i] = rt->est.yhat[3 + i]; /* hold where the robot is */
        if ((err = rrr_traj_set(&traj, rt->m, &spec)) != RRR_OK)
            return err;
        rrr_ctc_reset(&rt->ctc);
        begin(rt, &traj);
        rt->since_command = 0;
        rt->sat_run = 0;
        return rrr_safety_arm(&rt->safety);
    case RRR_CMD_DISARM:
    case RRR_CMD_STOP:
        rrr_runtime_stop(rt);
        return RRR_OK;
    case RRR_CMD_ESTOP:
        rt->hal.disable_outputs(rt->hal.ctx);
        for (int i = 0; i < RRR_NLEG; i++)
            rt->u[i] = RR(0.0);
        rrr_ctc_reset(&rt->ctc);
        rrr_safety_estop(&rt->safety);
        return RRR_OK;
    case RRR_CMD_HEARTBEAT:
        rt->since_command = 0;
        return RRR_OK;
    case RRR_CMD_CLEAR:
        if (rt->safety.mode == RRR_MODE_FAULT && rt->est_valid && rt->health != RRR_OK && rt->sensed_ok)
            (void)reestablish(rt);
        if (rt->safety.mode == RRR_MODE_FAULT && rt->est_valid && rt->health != RRR_OK)
            return rt->health; /* refused, and why: the estimate is not back on the robot's branch */
        return rrr_safety_clear(&rt->safety, rt->est_valid);
    case RRR_CMD_SETPOINT:
        if (!rrr_safety_running(&rt->safety))
            return RRR_E_STATE;
        if (!rr_isfinite(cmd->move_time))
            return RRR_E_NONFINITE;
        if (cmd->move_time < RR(0.0) || cmd->move_time > RR(600.0))
            return RRR_E_ARG;
        spec.kind = cmd->move_time > RR(0.0) ? RRR_TRAJ_MINJERK : RRR_TRAJ_HOLD;
        present_target(rt, spec.x0);
        for (int i = 0; i < RRR_NLEG; i++)
            spec.x1[i] = cmd->pose[i];
        spec.T = cmd->move_time;
        break;
    case RRR_CMD_CIRCLE:
        if (!rrr_safety_running(&rt->safety))
            return RRR_E_STATE;
        spec.kind = RRR_TRAJ_CIRCLE;
        spec.centre[0] = cmd->circle[0];
        spec.centre[1] = cmd->circle[1];
        spec.radius = cmd->circle[2];
        spec.omega = cmd->circle[3];
        spec.phi = cmd->pose[2];
        break;
    case RRR_CMD_GAINS:
        if (cmd->law != RRR_LAW_PD && cmd->law != RRR_LAW_CTC)
            return RRR_E_ARG;
        err = rrr_runtime_set_gains(rt, (rrr_law_t)cmd->law, &cmd->pd, &cmd->ctc);
        if (err == RRR_OK)
            rt->since_command = 0;
        return err;
    default:
        return RRR_E_ARG;
    }
    if ((err = rrr_traj_set(&traj, rt->m, &spec)) != RRR_OK || (err = check_drive(rt, &traj)) != RRR_OK)
        return err;
    if ((err = check_start(rt, &traj, rt->theta, rt->est.yhat)) != RRR_OK)
        return err; /* a step whose joints would carry the platform to another solution */
    begin(rt, &traj);
    rt->since_command = 0;
    return rrr_safety_start(&rt->safety); /* ARMED or RUNNING -> RUNNING */
}

void rrr_runtime_stop(rrr_runtime_t *rt)
{
    rt->hal.disable_outputs(rt->hal.ctx);
    rrr_safety_stop(&rt->safety);
}

/* ---- the stages of a tick ------------------------------------------------ */

static rrr_err_t read_and_sense(rrr_runtime_t *rt)
{
    hal_joints_t j;
    if (rt->hal.read_joints(rt->hal.ctx, &j) < 0)
        return RRR_E_HAL;
    for (int i = 0; i < RRR_NLEG; i++) {
        rt->frame.theta[i] = j.theta[i];
        rt->frame.hal_thetadot[i] = j.thetadot[i];
        rt->frame.counts[i] = j.counts[i];
    }
    rt->frame.has_velocity = (uint8_t)(j.has_velocity != 0);
    rt->frame.rad_per_count = j.rad_per_count;
    rrr_err_t err = rrr_sense_update(&rt->sense, &j, rt->h, rt->theta, rt->thetadot);
    rt->fault_value = rt->sense.jump;
    return err;
}

static void control_law(rrr_runtime_t *rt, const rrr_ik_t *target, real_t tau[RRR_NLEG])
{
    if (rt->cfg.law == RRR_LAW_PD)
        rrr_pd_update(&rt->pd, rt->m, &rt->est.ev, rt->theta, rt->thetadot, target->theta, target->thetadot, tau);
    else
        rrr_ctc_update(&rt->ctc, rt->m, &rt->est.ev, rt->theta, rt->thetadot, rt->est.yhat_dot, target->theta,
                       target->thetadot, target->thetaddot, tau);
}

/* u = tau / B_s (R^T B_s = B_s on the active joints), then the voltage limit. */
static rrr_err_t voltage_limits(rrr_runtime_t *rt, const real_t tau[RRR_NLEG], int limited[RRR_NLEG])
{
    const real_t bs = rrr_model_bs(rt->m), umax = rt->cfg.u_max;
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t u = rr_div(tau[i], bs);
        if (!rr_isfinite(u)) {
            rt->fault_value = rr_from_int(i);
            return RRR_E_NONFINITE;
        }
        limited[i] = u > umax || u < -umax;
        rt->u[i] = u > umax ? umax : (u < -umax ? -umax : u);
        if (limited[i])
            rt->frame.limits |= RRR_LIMIT_VOLTAGE;
    }
    return RRR_OK;
}

/* A joint faster than the limit: checked before the law uses the speed (in fixed point a
 * wild speed would otherwise overflow the law first and be reported as NaN). */
static rrr_err_t speeds(rrr_runtime_t *rt)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (rr_fabs(rt->thetadot[i]) > rt->cfg.speed_fault) {
            rt->fault_value = rt->thetadot[i];
            return RRR_E_SPEED;
        }
    return RRR_OK;
}

/* Task-space consistency: with the joints near their targets, the estimated pose must be where
 * the target's pose plus the Jacobian's share of the joint error puts it,
 *     r = (xhat - x_d) - J (theta - theta_d),  J = -Phi_y^-1 Phi_theta (the tick's factorisation),
 * which is second order in the joint error on the target's branch (below 2 mm for joint errors
 * under 0.05 rad in this workspace) and the distance between two solutions of the same joint
 * angles on another (tens of millimetres): the platform went to another working mode. */
#define BRANCH_GATE RR(0.05)   /* [rad] judged only when every joint error is below this */
#define BRANCH_POS_MAX RR(0.01) /* [m] */
#define BRANCH_PHI_MAX RR(0.05) /* [rad] */
static rrr_err_t branch(rrr_runtime_t *rt, const rrr_ik_t *target, const real_t x_d[RRR_NLEG])
{
    real_t e[RRR_NLEG], pt[RRR_NY], dy[RRR_NY];
    for (int i = 0; i < RRR_NLEG; i++) {
        e[i] = rr_wrap_angle(rr_sub(rt->theta[i], target->theta[i]));
        if (rr_fabs(e[i]) > BRANCH_GATE)
            return RRR_OK;
    }
    rrr_kin_phi_theta_mul(rt->m, &rt->est.ev, e, pt);
    rrr_kin_solve_y(rt->m, &rt->est.ev, pt, dy); /* J e = -dy */
    const real_t rx = rr_add(rr_sub(rt->est.yhat[3], x_d[0]), dy[3]);
    const real_t ry = rr_add(rr_sub(rt->est.yhat[4], x_d[1]), dy[4]);
    const real_t rphi = rr_add(rr_wrap_angle(rr_sub(rt->est.yhat[5], x_d[2])), dy[5]);
    if (rr_fabs(rx) > BRANCH_POS_MAX || rr_fabs(ry) > BRANCH_POS_MAX || rr_fabs(rphi) > BRANCH_PHI_MAX) {
        rt->fault_value = rr_max(rr_max(rr_fabs(rx), rr_fabs(ry)), rr_fabs(rphi));
        return RRR_E_BRANCH;
    }
    return RRR_OK;
}

static rrr_err_t plausibility(rrr_runtime_t *rt, const rrr_ik_t *target, const real_t x_d[RRR_NLEG],
                              const real_t u_prev[RRR_NLEG])
{
    if (rt->heartbeat_ticks > 0 && ++rt->since_command > rt->heartbeat_ticks) {
        rt->fault_value = rr_from_int((long)rt->since_command);
        return RRR_E_HEARTBEAT;
    }
    rt->sat_run = (rt->frame.limits & RRR_LIMIT_VOLTAGE) ? rt->sat_run + 1u : 0u;
    if (rt->sat_max_ticks > 0 && rt->sat_run > rt->sat_max_ticks) {
        rt->fault_value = rr_from_int((long)rt->sat_run);
        return RRR_E_SATURATION;
    }
    if (rt->est.residual > rt->cfg.residual_max) {
        rt->fault_value = rt->est.residual;
        return RRR_E_RESIDUAL;
    }
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t e = rr_wrap_angle(rr_sub(rt->theta[i], target->theta[i]));
        if (rr_fabs(e) > rt->cfg.track_err_max) {
            rt->fault_value = e;
            return RRR_E_TRACKING;
        }
        rt->track_run[i] = rr_fabs(e) > rt->cfg.track_hold_err ? rt->track_run[i] + 1u : 0u;
        if (rt->track_hold_ticks > 0 && rt->track_run[i] > rt->track_hold_ticks) {
            rt->fault_value = e; /* the joint does not follow: a disconnected motor, a stuck joint */
            return RRR_E_TRACKING;
        }
        /* a counter that stays still while its motor is driven hard (the drive residual,
         * drive_observer.h, judges the motion the whole chain should show, at any voltage) */
        if (rt->stale_ticks > 0 && rt->sense.unchanged[i] >= rt->stale_ticks &&
            rr_fabs(u_prev[i]) >= rt->cfg.stale_volts) {
            rt->fault_value = rr_from_int(i + 1);
            return RRR_E_ENCODER;
        }
    }
    return branch(rt, target, x_d);
}

static rrr_err_t write_outputs(rrr_runtime_t *rt, int limited[RRR_NLEG])
{
    int r = rt->hal.write_voltages(rt->hal.ctx, rt->u);
    if (r < 0)
        return RRR_E_HAL;
    if (r > 0) {
        rt->frame.limits |= RRR_LIMIT_SINK;
        for (int i = 0; i < RRR_NLEG; i++)
            limited[i] = 1;
    }
    return RRR_OK;
}

/* Trip a fault detected in tick number `tick`: outputs off in the same tick. */
static void fault_at(rrr_runtime_t *rt, rrr_err_t err, uint32_t tick)
{
    rt->hal.disable_outputs(rt->hal.ctx); /* outputs off in the same tick */
    for (int i = 0; i < RRR_NLEG; i++)
        rt->u[i] = RR(0.0);
    rrr_ctc_reset(&rt->ctc);
    rrr_safety_trip(&rt->safety, err, rt->fault_value, tick);
}

static void fault(rrr_runtime_t *rt, rrr_err_t err) { fault_at(rt, err, rt->tick); }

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

/* The drive residual (drive_observer.h), every tick the sensing and the estimate are healthy,
 * with the voltages this tick wrote (zero when off); judged only while driving. */
static void supervise(rrr_runtime_t *rt)
{
    if (!rt->est_valid || rt->health != RRR_OK) {
        rrr_dobs_reset(&rt->dobs);
        return;
    }
    int j = 0;
    rrr_err_t err = rrr_dobs_update(&rt->dobs, rt->m, &rt->est.ev, rt->theta, rt->thetadot, rt->est.yhat_dot, rt->u,
                                    rt->h, &j);
    if (err != RRR_OK && rrr_safety_running(&rt->safety)) {
        rt->fault_value = err == RRR_E_DRIVE_RESIDUAL ? rt->dobs.d[j] : RR(0.0);
        fault(rt, err);
    }
}

/* ---- the tick -------------------------------------------------------------- */

void rrr_runtime_tick(rrr_runtime_t *rt)
{
    const uint64_t t0 = rt->hal.time_ns(rt->hal.ctx);
    rt->hal.watchdog_kick(rt->hal.ctx);
    rt->frame.limits = 0;
    real_t x_d[RRR_NLEG] = {RR(0.0), RR(0.0), RR(0.0)}, u_prev[RRR_NLEG];
    rrr_ik_t target = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
    for (int i = 0; i < RRR_NLEG; i++)
        u_prev[i] = rt->u[i];

    rrr_err_t err = read_and_sense(rt);
    rt->sensed_ok = err == RRR_OK;
    const uint64_t t1 = rt->hal.time_ns(rt->hal.ctx);
    if (err == RRR_OK && rt->est_valid)
        err = rrr_est_update(&rt->est, rt->m, rt->theta, rt->thetadot, rt->h); /* (23), in every mode */
    if (err == RRR_OK && rt->est_valid && (err = rrr_kin_mode(rt->m, &rt->est.ev)) != RRR_OK)
        rt->fault_value = rt->est.ev.det; /* the estimate left the robot's branch */
    if (err == RRR_OK && rt->est_valid && rt->est.residual <= rt->cfg.residual_max) {
        rt->good_valid = 1; /* where a CLEAR re-establishes the estimate from */
        for (int k = 0; k < RRR_NY; k++)
            rt->y_good[k] = rt->est.yhat[k];
        for (int i = 0; i < RRR_NLEG; i++)
            rt->theta_good[i] = rt->theta[i];
    }
    const uint64_t t2 = rt->hal.time_ns(rt->hal.ctx);
    uint64_t t3 = t2, t4 = t2;
    const real_t t = trajectory_time(rt); /* the trajectory stage's, and the frame's */
    rt->health = err;
    if (rrr_safety_running(&rt->safety)) {
        real_t tau[RRR_NLEG];
        int limited[RRR_NLEG] = {0, 0, 0};
        if (err == RRR_OK)
            err = speeds(rt);
        if (err == RRR_OK)
            err = rrr_traj_sample(&rt->traj, rt->m, t, x_d, &target);
        t3 = rt->hal.time_ns(rt->hal.ctx);
        if (err == RRR_OK)
            control_law(rt, &target, tau); /* (5) or (8)-(9) */
        t4 = rt->hal.time_ns(rt->hal.ctx);
        if (err == RRR_OK)
            err = voltage_limits(rt, tau, limited);
        if (err == RRR_OK)
            err = plausibility(rt, &target, x_d, u_prev);
        if (err == RRR_OK)
            err = write_outputs(rt, limited);
        if (err == RRR_OK) {
            if (rt->cfg.law == RRR_LAW_CTC && rrr_ctc_integrate(&rt->ctc, rt->h, limited))
                rt->frame.limits |= RRR_LIMIT_ANTIWINDUP;
            if (rt->frame.limits)
                rt->limit_ticks++;
        } else {
            fault(rt, err);
        }
    } else {
        rt->hal.disable_outputs(rt->hal.ctx);
        for (int i = 0; i < RRR_NLEG; i++)
            rt->u[i] = RR(0.0);
    }
    supervise(rt); /* does each joint move as its drive makes it? */
    /* compute time through the HAL clock: the deadline covers read to write */
    const uint64_t dt = rt->hal.time_ns(rt->hal.ctx) - t0;
    rt->stage_ns[0] = (uint32_t)(t1 - t0); /* read and sense */
    rt->stage_ns[1] = (uint32_t)(t2 - t1); /* estimator (23) */
    rt->stage_ns[2] = (uint32_t)(t3 - t2); /* trajectory and inverse kinematics */
    rt->stage_ns[3] = (uint32_t)(t4 - t3); /* control law */
    rt->frame.compute_ns = dt > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)dt;
    if (rt->frame.compute_ns > rt->worst_ns)
        rt->worst_ns = rt->frame.compute_ns;
    if (rt->cfg.check_compute_time && dt > rt->period_ns && rrr_safety_running(&rt->safety)) {
        rt->overruns++;
        rt->fault_value = rr_from_ratio((long long)dt, 1000000000LL); /* [s] */
        fault(rt, RRR_E_OVERRUN);
    }
    emit_telemetry(rt, t, x_d, &target); /* the estimate this tick used, before its update */
    if (rt->est_valid && rt->health == RRR_OK)
        rrr_est_advance(&rt->est, rt->h); /* integrate (23) to the next tick */
    rt->tick++;
}

rrr_err_t rrr_runtime_boundary(rrr_runtime_t *rt, int missed)
{
    if (missed > 0) /* counted in every mode; a fault only while driving */
        rt->overruns++;
    if (rrr_safety_running(&rt->safety) && (missed < 0 || (uint32_t)missed > rt->cfg.missed_max)) {
        rt->fault_value = rr_from_int(missed);
        fault_at(rt, missed > 0 ? RRR_E_OVERRUN : RRR_E_HAL, rt->tick - 1u); /* the tick that ran late */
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
