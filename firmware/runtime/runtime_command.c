/* runtime_command.c - commands and scripted starts: every motion is checked before it begins. */
#include "runtime/runtime_internal.h"

#include <stddef.h>

rrr_err_t rrr_runtime_set_gains(rrr_runtime_t *rt, rrr_law_t law, const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid)
{
    rrr_config_t c = rt->cfg;
    c.law = law;
    if (pd)
        c.pd = *pd;
    if (pid)
        c.pid = *pid;
    rrr_err_t err = rrr_config_check(&c);
    if (err == RRR_OK)
        err = rrr_rt_check_sampled(rt->m, &c);
    if (err != RRR_OK)
        return err;
    const int changed = law != rt->cfg.law;
    rt->cfg = c;
    rt->laws.pd.g = c.pd;
    rt->laws.pid.g = c.pid;
    rrr_rt_derive_law(rt);
    if (changed)
        rrr_law_ops(law)->reset(&rt->laws); /* a new law starts afresh (the PID with an empty integral) */
    return RRR_OK;
}

/* The estimator restarted on est (already initialised), the drive residual and the last
 * healthy estimate with it. */
static void adopt_estimate(rrr_runtime_t *rt, const rrr_est_t *est)
{
    rt->est = *est;
    rt->est_valid = 1;
    rt->good_valid = 0;
    rrr_dobs_reset(&rt->dobs);
    rrr_safety_booted(&rt->safety);
}

rrr_err_t rrr_runtime_set_estimate(rrr_runtime_t *rt, const real_t yhat0[RRR_NY])
{
    rrr_est_t est;
    rrr_err_t err = rrr_est_init(&est, &rt->cfg.est, yhat0);
    if (err == RRR_OK)
        adopt_estimate(rt, &est);
    return err;
}

/* A motion may ask at most 80 % of what the drive gives: of the joint speed (the smaller of the
 * speed fault and the slowest joint's no-load speed u_max / (Ke r)) and of the voltage limit;
 * the feedback needs the rest. */
#define DRIVE_SHARE RR(0.8)
/* [rad] a motion keeps this far inside a referenced robot's end stops */
#define SOFT_LIMIT_MARGIN RR(0.02)
static rrr_err_t check_drive(rrr_runtime_t *rt, const rrr_traj_t *traj)
{
    real_t no_load = rt->cfg.speed_fault;
    for (int i = 0; i < RRR_NLEG; i++)
        no_load = rr_min(no_load, rr_div(rt->cfg.u_max, rr_mul(rt->m->Ke[i], rt->m->r[i])));
    rrr_drive_limits_t lim = {rr_mul(DRIVE_SHARE, rr_min(rt->cfg.speed_fault, no_load)),
                              rr_mul(DRIVE_SHARE, rt->cfg.u_max),
                              rt->cfg.homing.enabled,
                              {RR(0.0), RR(0.0), RR(0.0)},
                              {RR(0.0), RR(0.0), RR(0.0)}};
    for (int i = 0; i < RRR_NLEG; i++) { /* a referenced robot's stops are its soft joint limits */
        lim.lo[i] = rr_add(rt->cfg.homing.stop[i][0], SOFT_LIMIT_MARGIN);
        lim.hi[i] = rr_sub(rt->cfg.homing.stop[i][1], SOFT_LIMIT_MARGIN);
    }
    return rrr_traj_check_drive(traj, rt->m, &lim, &rt->refused_at);
}

/* The path's first point is reached by a step from where the robot is (a setpoint, a circle that
 * starts away from the platform, a scenario's move): checked along the joints' path, so that
 * the platform arrives there and not on another solution of the same joint angles; and the
 * step's joint errors must be within the tracking limit, which the first tick would otherwise
 * trip (RRR_E_TRACKING, refused before anything moves). */
static rrr_err_t check_start(const rrr_runtime_t *rt, const rrr_traj_t *traj, const real_t theta[RRR_NLEG],
                             const real_t y[RRR_NY])
{
    real_t p0[RRR_NLEG], v0[RRR_NLEG], a0[RRR_NLEG];
    rrr_traj_pose(&traj->spec, RR(0.0), p0, v0, a0);
    real_t theta1[RRR_NLEG];
    rrr_err_t err = rrr_traj_check_step(rt->m, theta, y, p0, theta1);
    for (int i = 0; i < RRR_NLEG && err == RRR_OK; i++)
        if (!(rr_fabs(rr_wrap_angle(rr_sub(theta[i], theta1[i]))) <= rt->cfg.track_err_max))
            err = RRR_E_TRACKING;
    return err;
}

/* Begin trajectory traj now (already validated by rrr_traj_set). */
static void begin(rrr_runtime_t *rt, const rrr_traj_t *traj)
{
    rt->traj = *traj;
    rt->traj_tick0 = rt->tick;
    rrr_probe_reset(&rt->probe);
    for (int i = 0; i < RRR_NLEG; i++) {
        rt->track_run[i] = 0;
        rt->track_ref[i] = RR(0.0);
    }
}

/* From IDLE to driving (ARM, or a scripted start): the law afresh, the trajectory begun, the
 * supervision's run counters cleared, and the drive observer started again: what it accumulated
 * with the outputs off (its means, a glitch's kick of d before a CLEAR) is not what the drive
 * does, and its anchored test starts from the robot at rest. */
static void engage(rrr_runtime_t *rt, const rrr_traj_t *traj)
{
    rrr_law_ops(rt->cfg.law)->reset(&rt->laws);
    rrr_dobs_reset(&rt->dobs);
    begin(rt, traj);
    rt->since_command = 0;
    rt->sat_run = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        rt->stale_net[i] = 0;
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
        rrr_est_t est; /* checked first: on error nothing changes */
        if ((err = rrr_est_init(&est, &rt->cfg.est, yhat0)) != RRR_OK ||
            (err = rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h)) != RRR_OK)
            return err;
        adopt_estimate(rt, &est);
    } else if (!rt->est_valid) {
        return RRR_E_STATE; /* no estimate to control with */
    }
    engage(rt, &traj);
    (void)rrr_safety_arm(&rt->safety);
    return rrr_safety_start(&rt->safety);
}

/* The pose the present trajectory asks for now. */
static void present_target(const rrr_runtime_t *rt, real_t x[RRR_NLEG])
{
    real_t xd[RRR_NLEG], xdd[RRR_NLEG];
    rrr_traj_pose(&rt->traj.spec, rrr_rt_trajectory_time(rt), x, xd, xdd);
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

/* Whether a homed robot's reference survives a fault of kind e: only faults that say nothing
 * of the counts (a late tick, the sink's or the HAL's failure, the watchdog, a heartbeat, a
 * reset). Every other one may come from counts that slipped (a jump, a frozen counter, a
 * tracking or drive error they cause), which the readings cannot tell apart from a pose that
 * changed: after it the robot is homed again, not trusted. */
static int counts_kept(rrr_err_t e)
{
    return e == RRR_E_OVERRUN || e == RRR_E_HAL || e == RRR_E_WATCHDOG || e == RRR_E_HEARTBEAT || e == RRR_E_RESET;
}

/* JIG: a robot without referencing stands at pose x now (its jig; docs/homing.md, "A robot on a
 * jig"): the readings are referenced to the pose's joint angles, as homing's are to the index, and
 * the estimator starts there; BOOT or IDLE -> IDLE, referenced. A referenced robot homes instead
 * (RRR_E_CONFIG); a pose the inverse kinematics refuses is refused with its reason; a reading
 * that did not sense (none yet, or an implausible one) is RRR_E_ENCODER. */
static rrr_err_t on_jig(rrr_runtime_t *rt, const real_t x[RRR_NLEG])
{
    if (rt->cfg.homing.enabled)
        return RRR_E_CONFIG;
    if (rt->safety.mode != RRR_MODE_BOOT && rt->safety.mode != RRR_MODE_IDLE)
        return RRR_E_STATE;
    if (!rt->sensed_ok)
        return RRR_E_ENCODER;
    rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}}; /* (written on RRR_OK; Eva merges) */
    rrr_err_t err = rrr_kin_ik(rt->m, x, NULL, NULL, &ik);
    if (err != RRR_OK)
        return err;
    const real_t y[RRR_NY] = {ik.beta[0], ik.beta[1], ik.beta[2], x[0], x[1], x[2]};
    rrr_est_t est;
    if ((err = rrr_est_init(&est, &rt->cfg.est, y)) != RRR_OK)
        return err;
    real_t shift[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) { /* the reference moves by this: the sensing's frame with it */
        shift[i] = rr_sub(ik.theta[i], rt->theta[i]);
        rt->theta_ref[i] = rr_add(rt->referenced ? rt->theta_ref[i] : RR(0.0), shift[i]);
        rt->theta[i] = ik.theta[i];
    }
    rrr_sense_shift(&rt->sense, shift);
    rt->referenced = 1;
    adopt_estimate(rt, &est); /* BOOT -> IDLE */
    return RRR_OK;
}

/* A motion while not driving: "not homed" in BOOT (the pose is unknown: JIG or HOME first, then
 * ARM), else the mode's refusal. */
static rrr_err_t not_driving(const rrr_runtime_t *rt)
{
    return rt->safety.mode == RRR_MODE_BOOT ? RRR_E_NOT_HOMED : RRR_E_STATE;
}

rrr_err_t rrr_runtime_command(rrr_runtime_t *rt, const rrr_cmd_t *cmd)
{
    rrr_traj_spec_t spec = {RRR_TRAJ_HOLD, {RR(0.0)}, {RR(0.0)}, RR(0.0), {RR(0.0)},
                            RR(0.0),       RR(0.0),   RR(0.0),   RR(0.0)};
    rrr_traj_t traj;
    rrr_err_t err;
    switch (cmd->type) {
    case RRR_CMD_ARM:
        if (rt->safety.mode == RRR_MODE_BOOT)
            return RRR_E_NOT_HOMED;
        if (rt->safety.mode != RRR_MODE_IDLE || !rt->est_valid)
            return RRR_E_STATE;
        if (rt->health != RRR_OK)
            return rt->health; /* the refusal says why */
        for (int i = 0; i < RRR_NLEG; i++)
            spec.x1[i] = rt->est.yhat[3 + i]; /* hold where the robot is */
        if ((err = rrr_traj_set(&traj, rt->m, &spec)) != RRR_OK)
            return err;
        engage(rt, &traj);
        return rrr_safety_arm(&rt->safety);
    case RRR_CMD_DISARM:
    case RRR_CMD_STOP: rrr_runtime_stop(rt); return RRR_OK;
    case RRR_CMD_ESTOP:
        rrr_rt_outputs_off(rt);
        rrr_safety_estop(&rt->safety);
        return RRR_OK;
    case RRR_CMD_HEARTBEAT: rt->since_command = 0; return RRR_OK;
    case RRR_CMD_HOME:
        if (!rt->cfg.homing.enabled)
            return RRR_E_CONFIG; /* no referencing in the robot's description: start it on a jig */
        if ((err = rrr_safety_home(&rt->safety)) != RRR_OK)
            return err;
        /* the pose is no longer known: the readings as the HAL gives them, no estimate */
        rt->est_valid = rt->good_valid = 0;
        rt->referenced = 0;
        for (int i = 0; i < RRR_NLEG; i++)
            rt->theta_ref[i] = RR(0.0);
        (void)rrr_sense_init(&rt->sense, &rt->cfg.sense, rt->h);
        rrr_homing_start(&rt->homing, &rt->cfg.homing);
        rt->since_command = 0;
        return RRR_OK;
    case RRR_CMD_JIG: return on_jig(rt, cmd->pose);
    case RRR_CMD_CLEAR:
        if (rt->safety.mode == RRR_MODE_FAULT && rt->referenced && !counts_kept(rt->safety.fault)) {
            /* a homed robot whose counts this fault puts in doubt: its pose is forgotten, and
               HOME references it again (the CLEAR goes to BOOT) */
            rt->referenced = 0;
            rt->est_valid = rt->good_valid = 0;
            rrr_dobs_reset(&rt->dobs);
        }
        if (rt->safety.mode == RRR_MODE_FAULT && rt->est_valid && rt->health != RRR_OK && rt->sensed_ok)
            (void)reestablish(rt);
        if (rt->safety.mode == RRR_MODE_FAULT && rt->est_valid && rt->health != RRR_OK)
            return rt->health; /* refused, and why: the estimate is not back on the robot's branch */
        if (!rt->est_valid) {  /* a robot that is not homed clears to BOOT */
            if ((err = rrr_safety_clear(&rt->safety, 1)) == RRR_OK)
                rrr_safety_unreferenced(&rt->safety);
            return err;
        }
        return rrr_safety_clear(&rt->safety, rt->est_valid);
    case RRR_CMD_SETPOINT:
        if (!rrr_safety_driving(&rt->safety))
            return not_driving(rt);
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
        if (!rrr_safety_driving(&rt->safety))
            return not_driving(rt);
        spec.kind = RRR_TRAJ_CIRCLE;
        spec.centre[0] = cmd->circle[0];
        spec.centre[1] = cmd->circle[1];
        spec.radius = cmd->circle[2];
        spec.omega = cmd->circle[3];
        spec.phi = cmd->pose[2];
        break;
    case RRR_CMD_GAINS:
        if (cmd->law != RRR_LAW_PD && cmd->law != RRR_LAW_PID)
            return RRR_E_ARG;
        err = rrr_runtime_set_gains(rt, (rrr_law_t)cmd->law, &cmd->pd, &cmd->pid);
        if (err == RRR_OK)
            rt->since_command = 0;
        return err;
    default: return RRR_E_ARG;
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
    rrr_rt_outputs_off(rt);
    rrr_safety_stop(&rt->safety);
}
