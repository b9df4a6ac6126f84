/* supervision.c - the tick's fault checks, their counters, and the one "outputs off". */
#include "runtime/runtime_internal.h"

/* The one "outputs off": the bridges off now, the voltages zero, the law's state reset. */
void rrr_rt_outputs_off(rrr_runtime_t *rt)
{
    rt->hal.disable_outputs(rt->hal.ctx);
    for (int i = 0; i < RRR_NLEG; i++)
        rt->u[i] = RR(0.0);
    rrr_law_ops(rt->cfg.law)->reset(&rt->laws);
}

/* Trip a fault detected in tick number `tick`: outputs off in the same tick. */
void rrr_rt_fault_at(rrr_runtime_t *rt, rrr_err_t err, uint32_t tick)
{
    rrr_rt_outputs_off(rt);
    rrr_safety_trip(&rt->safety, err, rt->fault_value, tick);
}

void rrr_rt_fault(rrr_runtime_t *rt, rrr_err_t err) { rrr_rt_fault_at(rt, err, rt->tick); }

void rrr_runtime_trip(rrr_runtime_t *rt, rrr_err_t why, real_t value)
{
    rt->fault_value = value;
    rrr_rt_fault(rt, why);
}

/* A joint faster than the limit: checked before the law uses the speed (in fixed point a
 * wild speed would otherwise overflow the law first and be reported as NaN). */
rrr_err_t rrr_rt_speeds(rrr_runtime_t *rt)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (rr_fabs(rt->thetadot[i]) > rt->cfg.speed_fault) {
            rt->fault_value = rt->thetadot[i];
            return RRR_E_SPEED;
        }
    return RRR_OK;
}

void rrr_rt_stale_step(int32_t *net, int dir, uint32_t n)
{
    const int64_t v = (int64_t)*net + (dir > 0 ? (int64_t)n : -(int64_t)n);
    *net = (int32_t)(v > RRR_STALE_NET_MAX ? RRR_STALE_NET_MAX : v < -RRR_STALE_NET_MAX ? -RRR_STALE_NET_MAX : v);
}

/* Task-space consistency: with the joints near their targets, the estimated pose must be where
 * the target's pose plus the Jacobian's share of the joint error puts it,
 *     r = (xhat - x_d) - J (theta - theta_d),  J = -Phi_y^-1 Phi_theta (the tick's factorisation),
 * which is second order in the joint error on the target's branch (below 2 mm for joint errors
 * under 0.05 rad in this workspace) and the distance between two solutions of the same joint
 * angles on another (tens of millimetres): the platform went to another working mode. The
 * estimate trails a moving platform (the constraint feedback K corrects it at its rate, the
 * sensed velocity lags an acceleration): each bound grows by the estimate's rate over the least
 * K, so that a fast pass near the target (a stiff, lightly damped step: PD 8743/138 passed its
 * joints' targets at 2.9 m/s and 15 rad/s, the estimate 0.07 rad behind) is not taken for
 * another solution; at rest the bounds are the ones above. */
#define BRANCH_GATE RR(0.05)    /* [rad] judged only when every joint error is below this */
#define BRANCH_POS_MAX RR(0.01) /* [m] */
#define BRANCH_PHI_MAX RR(0.05) /* [rad] */
static rrr_err_t branch(rrr_runtime_t *rt, const real_t e[RRR_NLEG], const real_t x_d[RRR_NLEG])
{
    real_t pt[RRR_NY], dy[RRR_NY];
    /* the lag of an estimate that follows at rate K: the integral of e^-K(t-s) |yhat_dot(s)| ds,
     * |yhat_dot| / K through a first-order low-pass at K (a step of at most one: a gap's ticks) */
    const real_t kmin = rt->est_kmin;
    const real_t v_pos = rr_div(rr_add(rr_fabs(rt->est.yhat_dot[3]), rr_fabs(rt->est.yhat_dot[4])), kmin);
    const real_t v_phi = rr_div(rr_fabs(rt->est.yhat_dot[5]), kmin);
    const real_t kh = rr_mul(kmin, rt->h);
    const uint32_t n = rt->gap < 1000u ? rt->gap + 1u : 1000u; /* a gap beyond: one step anyway */
    const real_t alpha = kh < RR(1.0) ? rr_min(RR(1.0), rr_mul(kh, rr_from_int((long)n))) : RR(1.0);
    rt->branch_lag[0] = rr_add(rt->branch_lag[0], rr_mul(alpha, rr_sub(v_pos, rt->branch_lag[0])));
    rt->branch_lag[1] = rr_add(rt->branch_lag[1], rr_mul(alpha, rr_sub(v_phi, rt->branch_lag[1])));
    for (int i = 0; i < RRR_NLEG; i++)
        if (rr_fabs(e[i]) > BRANCH_GATE)
            return RRR_OK;
    rrr_kin_phi_theta_mul(rt->m, &rt->est.ev, e, pt);
    rrr_kin_solve_y(rt->m, &rt->est.ev, pt, dy); /* J e = -dy */
    const real_t rx = rr_add(rr_sub(rt->est.yhat[3], x_d[0]), dy[3]);
    const real_t ry = rr_add(rr_sub(rt->est.yhat[4], x_d[1]), dy[4]);
    const real_t rphi = rr_add(rr_wrap_angle(rr_sub(rt->est.yhat[5], x_d[2])), dy[5]);
    const real_t pos_max = rr_add(BRANCH_POS_MAX, rr_max(v_pos, rt->branch_lag[0]));
    const real_t phi_max = rr_add(BRANCH_PHI_MAX, rr_max(v_phi, rt->branch_lag[1]));
    if (rr_fabs(rx) > pos_max || rr_fabs(ry) > pos_max || rr_fabs(rphi) > phi_max) {
        rt->fault_value = rr_max(rr_max(rr_fabs(rx), rr_fabs(ry)), rr_fabs(rphi));
        return RRR_E_BRANCH;
    }
    return RRR_OK;
}

rrr_err_t rrr_rt_heartbeat(rrr_runtime_t *rt)
{
    rt->since_command += rt->gap + 1u; /* the ticks since the last one, a gap's included */
    if (rt->heartbeat_ticks > 0 && rt->since_command > rt->heartbeat_ticks) {
        rt->fault_value = rr_from_int((long)rt->since_command);
        return RRR_E_HEARTBEAT;
    }
    return RRR_OK;
}

rrr_err_t rrr_rt_plausibility(rrr_runtime_t *rt, const rrr_ik_t *target, const real_t x_d[RRR_NLEG],
                              const real_t u_prev[RRR_NLEG])
{
    const uint32_t n = rt->gap + 1u; /* the ticks since the last one, a gap's included */
    if (rrr_rt_heartbeat(rt) != RRR_OK)
        return RRR_E_HEARTBEAT;
    rt->sat_run = (rt->frame.limits & RRR_LIMIT_VOLTAGE) ? rt->sat_run + n : 0u;
    if (rt->sat_max_ticks > 0 && rt->sat_run > rt->sat_max_ticks) {
        rt->fault_value = rr_from_int((long)rt->sat_run);
        return RRR_E_SATURATION;
    }
    if (rt->est.residual > rt->cfg.residual_max) {
        rt->fault_value = rt->est.residual;
        return RRR_E_RESIDUAL;
    }
    real_t es[RRR_NLEG]; /* the joint errors, theta - theta_d */
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t e = es[i] = rr_wrap_angle(rr_sub(rt->theta[i], target->theta[i]));
        if (rr_fabs(e) > rt->cfg.track_err_max) {
            rt->fault_value = e;
            return RRR_E_TRACKING;
        }
        /* a joint that does not follow: its error large for the hold time without halving (a
         * slow, overdamped law converges and halves it; a disconnected motor or a stuck joint
         * does not) */
        const real_t ae = rr_fabs(e);
        if (!(ae > rt->cfg.track_hold_err)) {
            rt->track_run[i] = 0u;
        } else if (rt->track_run[i] == 0u || !(ae > rr_mul(RR(0.5), rt->track_ref[i]))) {
            rt->track_run[i] = n; /* a run starts, or the error halved: it starts again */
            rt->track_ref[i] = ae;
        } else {
            rt->track_run[i] += n;
        }
        if (rt->track_hold_ticks > 0 && rt->track_run[i] > rt->track_hold_ticks) {
            rt->fault_value = e; /* the joint does not follow: a disconnected motor, a stuck joint */
            return RRR_E_TRACKING;
        }
        /* a counter that stays still while its motor is driven hard: the time *driven* (the
         * voltage of the ticks that ended at stale_volts or more) since the reading last changed,
         * not the time since the change, so that a rest of any length before a step counts
         * nothing (the drive observer, drive_observer.h, judges the motion at any voltage); and
         * driven one way on net: ticks driven the other way take it back, so that a loop that
         * chatters about a pose within a count (a coarse encoder: the PID at 1,000 counts a
         * turn and 500 Hz swings +-10 V tick to tick) is not a stale counter */
        if (rt->sense.unchanged[i] == 0u)
            rt->stale_net[i] = 0;
        else if (rr_fabs(u_prev[i]) >= rt->cfg.stale_volts)
            rrr_rt_stale_step(&rt->stale_net[i], u_prev[i] > RR(0.0) ? 1 : -1, n);
        const int64_t net = rt->stale_net[i];
        if (rt->stale_ticks > 0 && (net < 0 ? -net : net) >= (int64_t)rt->stale_ticks) {
            rt->fault_value = rr_from_int(i + 1);
            return RRR_E_ENCODER;
        }
    }
    /* the branch check is on the trajectory's pose x_d: its joint errors are from the
     * trajectory's target, the hold probe's offset taken back out (probe.h) */
    for (int i = 0; i < RRR_NLEG; i++)
        es[i] = rr_add(es[i], rt->probe.offset[i]);
    return branch(rt, es, x_d);
}

/* The hold probe (probe.h) on the target's joint angles. */
rrr_err_t rrr_rt_probe(rrr_runtime_t *rt, rrr_ik_t *target)
{
    int j = 0;
    rrr_err_t err = rrr_probe_update(&rt->probe, rt->theta, rt->gap + 1u, rt->frame.rad_per_count, target->theta,
                                     target->thetadot, &j);
    if (err != RRR_OK)
        rt->fault_value = rr_from_int(j + 1);
    return err;
}

/* The drive residual (drive_observer.h), every tick the sensing and the estimate are healthy,
 * with the voltages this tick wrote (zero when off); judged only while driving. */
/* The index while homed. The index positions are index_angle + k 2 pi / r; an edge latches the
 * counter there, so the latched count, referenced, must be such a position within INDEX_TOL
 * counts (the count's width either side, and the quarter-count pulse met from the other side),
 * and each crossing of a position (counted INDEX_HYST counts past it, so that its edge came
 * first) must have had its own edge there: the last edge seen, at that position, and not one an
 * earlier crossing already spent (a joint going back and forth over one position). A counter that lost or gained counts (a glitch, noise, a
 * slipping encoder) puts the next edge elsewhere; a dead index misses it. Either is
 * RRR_E_LOST_COUNTS with the joint's number, and the robot is no longer homed (the estimate
 * dropped: a CLEAR leads to BOOT). Edges again at the same position (a joint at rest on an
 * index) are judged each, and need no crossing. */
#define INDEX_TOL RR(2.5)  /* [counts] */
#define INDEX_HYST RR(4.0) /* [counts] */

/* theta - index_angle in motor turns, (theta - index_angle) r / (2 pi): a product, no division */
static real_t motor_turns(const rrr_runtime_t *rt, int i, real_t theta)
{
    return rr_mul(rr_sub(theta, rt->cfg.homing.index_angle[i]), rr_mul(rt->m->r[i], RR(0.15915494309189533577)));
}

/* floor(turns), within +-2047 (a joint's range holds a few motor turns; the offset keeps it a
 * count in every numeric type) */
static int32_t index_period(real_t turns)
{
    real_t k = rr_floor(turns);
    k = k > RR(2047.0) ? RR(2047.0) : (k < RR(-2047.0) ? RR(-2047.0) : k);
    return (int32_t)rr_mul_to_count(rr_add(k, RR(2048.0)), RR(1.0)) - 2048;
}

void rrr_rt_index_start(rrr_runtime_t *rt)
{
    const real_t hyst = rr_mul(INDEX_HYST, rt->joints.rad_per_count);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t turns = motor_turns(rt, i, rt->theta[i]);
        rt->idx_last[i] = rt->joints.index_edges[i];
        /* homing ended at its index, travelling away from the home stop: that position's edge was
         * seen, and is kept for the crossing it belongs to while the reading has not yet counted
         * that crossing (up from a min stop, down from a max stop: INDEX_HYST counts past the
         * position, as rrr_rt_index counts it); once counted it is spent. The period is the one
         * that count gives from the stop's side: a joint parked within INDEX_HYST of the position
         * (a coarse encoder parks within a count of it, maybe inside the pulse, which gives no
         * new edge whichever way it leaves) has not crossed it either way yet */
        rt->idx_period[i] = index_period(
            motor_turns(rt, i, rt->cfg.homing.home[i] ? rr_add(rt->theta[i], hyst) : rr_sub(rt->theta[i], hyst)));
        const int32_t at = index_period(rr_add(turns, RR(0.5)));
        const int pending = rt->cfg.homing.home[i] ? rt->idx_period[i] >= at : rt->idx_period[i] < at;
        rt->idx_edge_at[i] = pending ? at : INT32_MIN;
    }
}

rrr_err_t rrr_rt_index(rrr_runtime_t *rt)
{
    const hal_joints_t *j = &rt->joints;
    if (!rt->referenced || !j->has_index || !rt->cfg.homing.enabled) /* (a jig's reference has no index) */
        return RRR_OK;
    const real_t rpc = j->rad_per_count;
    for (int i = 0; i < RRR_NLEG; i++) {
        if (j->index_edges[i] != rt->idx_last[i]) { /* an edge: where the reference puts one? */
            rt->idx_last[i] = j->index_edges[i];
            const int32_t since = (int32_t)((uint32_t)j->counts[i] - (uint32_t)j->index_count[i]);
            const real_t at = rr_sub(rt->theta[i], rr_mul(rr_from_int(since), rpc));
            /* its offset from the nearest position, in motor angle (a turn is 2 pi there) */
            const real_t off = rr_wrap_angle(rr_mul(rr_sub(at, rt->cfg.homing.index_angle[i]), rt->m->r[i]));
            if (rr_fabs(off) > rr_mul(INDEX_TOL, rr_mul(rpc, rt->m->r[i]))) {
                rt->fault_value = rr_from_int(i + 1);
                return RRR_E_LOST_COUNTS;
            }
            rt->idx_edge_at[i] = index_period(rr_add(motor_turns(rt, i, at), RR(0.5)));
        }
        /* a position crossed INDEX_HYST counts past it: its edge must be the last one seen */
        const real_t hyst = rr_mul(INDEX_HYST, rpc);
        const int32_t up = index_period(motor_turns(rt, i, rr_sub(rt->theta[i], hyst)));
        const int32_t down = index_period(motor_turns(rt, i, rr_add(rt->theta[i], hyst)));
        int32_t crossed = INT32_MIN;
        if (up > rt->idx_period[i])
            crossed = rt->idx_period[i] = up; /* from below: the position up */
        else if (down < rt->idx_period[i]) {  /* from above: the position of the period left */
            crossed = rt->idx_period[i];
            rt->idx_period[i] = down;
        }
        if (crossed != INT32_MIN) {
            if (crossed != rt->idx_edge_at[i]) {
                rt->fault_value = rr_from_int(i + 1);
                return RRR_E_LOST_COUNTS;
            }
            rt->idx_edge_at[i] = INT32_MIN; /* spent: the next crossing needs an edge of its own */
        }
    }
    return RRR_OK;
}

void rrr_rt_supervise(rrr_runtime_t *rt)
{
    if (rt->safety.mode != RRR_MODE_HOMING && rrr_rt_index(rt) != RRR_OK) {
        rrr_rt_fault(rt, RRR_E_LOST_COUNTS); /* in any mode: the counts are wrong */
        rt->referenced = 0;                  /* and the robot no longer homed */
        rt->est_valid = rt->good_valid = 0;
        rrr_dobs_reset(&rt->dobs);
        return;
    }
    if (!rt->est_valid || rt->health != RRR_OK) {
        rrr_dobs_reset(&rt->dobs);
        return;
    }
    int j = 0;
    rt->dobs.rpc = rt->frame.rad_per_count;
    rt->dobs.wb = rt->frame.has_velocity ? RR(0.0) : rt->sense.cfg.bandwidth;
    rt->dobs.vq = rt->frame.has_velocity || !(rt->frame.rad_per_count > RR(0.0))
                      ? RR(0.0)
                      : rr_mul(rt->sense.qv, rr_mul(RR(0.5), rt->frame.rad_per_count));
    rrr_dyn_terms_t t = {{RR(0.0)}, {RR(0.0)}}; /* the tick's M_theta, and n at the observer's own velocity
                                                  (written whole; zeroed for the proof, which cannot see
                                                  rrr_dyn_mass_theta's symmetric writes fill it) */
    rrr_err_t err = rrr_dobs_update(&rt->dobs, rt->m, rrr_rt_dobs_terms(rt, &t), rt->theta, rt->thetadot, rt->u, &j);
    if (err != RRR_OK && rrr_safety_driving(&rt->safety)) {
        rt->fault_value = err == RRR_E_DRIVE_RESIDUAL ? rt->dobs.d[j] : RR(0.0);
        rrr_rt_fault(rt, err);
    }
}
