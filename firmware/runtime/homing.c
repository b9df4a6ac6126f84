/* homing.c - referencing a robot that powers up where it is (homing.h). */
#include "runtime/homing.h"

#include <stddef.h>

#include "robot/kinematics.h"

#define REST_TIME RR(0.05)    /* [s] after a wiring pulse, before the motion is judged */
#define SETTLE_SPEED RR(0.01) /* [rad/s] at rest before a wiring pulse ... */
#define SETTLE_TIME RR(0.2)   /* [s] ... for this long ... */
#define SETTLE_MAX RR(1.0)    /* [s] ... or this long at most (then the drift is judged) ... */
#define SETTLE_WIN RR(0.2)    /* [s] ... over its last this long: the drift from the readings */
#define SPEED_SETTLE RR(0.05) /* [s] a joint gets to speed before it can count as stalled */
#define KV_SHARE RR(4.0)      /* the velocity loop's gain in units of Ke r: its pole at 5 D / J */
#define KI_RATE RR(40.0)      /* [1/s] its integral's, KV_SHARE / 0.1 s: friction and load overcome in a few 0.1 s */
#define IDEAL_RPC RR(1e-5)    /* [rad] a reading without counts: the least motion that counts */
#define PARK_SPEED RR(0.005)  /* [rad/s] parked: every joint slower than this (or two counts) ... */
#define PARK_WINDOW RR(0.2)   /* [s] ... over this window */
#define PARK_TIME RR(2.0)     /* [s] a joint still moving this long after the last index edge: not held */

RRR_COLD void rrr_homing_config_default(rrr_homing_config_t *c)
{
    c->enabled = 0;
    for (int i = 0; i < RRR_NLEG; i++) {
        c->stop[i][0] = RR(-3.0);
        c->stop[i][1] = RR(3.0);
        c->home[i] = 0;
        c->index_angle[i] = RR(0.0);
        c->home_pose[i] = RR(0.0);
    }
    for (int i = 0; i < RRR_NLEG; i++)
        c->speed[i] = RR(0.1);
    c->u_cap = RR(6.0);
    c->u_hold = RR(2.0);
    c->pulse_u = RR(1.5);
}

RRR_COLD rrr_err_t rrr_homing_config_check(const rrr_homing_config_t *c)
{
    const real_t v[] = {c->speed[0], c->speed[1], c->speed[2], c->u_cap, c->u_hold, c->pulse_u};
    for (unsigned k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!rr_isfinite(v[k]) || !(v[k] > RR(0.0)))
            return RRR_E_CONFIG;
    if (!(c->u_hold <= c->u_cap) || !(c->pulse_u <= c->u_cap))
        return RRR_E_CONFIG;
    for (int i = 0; i < RRR_NLEG; i++) {
        if (!rr_isfinite(c->stop[i][0]) || !rr_isfinite(c->stop[i][1]) || !(c->stop[i][0] < c->stop[i][1]) ||
            !rr_isfinite(c->index_angle[i]) || !rr_isfinite(c->home_pose[i]) || c->home[i] > 1)
            return RRR_E_CONFIG;
    }
    return RRR_OK;
}

real_t rrr_homing_pulse_time(const rrr_homing_config_t *c, const rrr_model_t *m, int i, real_t rpc)
{
    const real_t J = rr_mul(RRR_HOMING_WIRING_INERTIA, rrr_model_joint_inertia_min(m, i));
    const real_t x = rr_mul(rr_from_int(RRR_HOMING_WIRING_COUNTS), rpc);
    return rr_sqrt(rr_div(rr_mul(RR(2.0), rr_mul(J, x)), rr_mul(rrr_model_bs(m, i), c->pulse_u)));
}

RRR_COLD void rrr_homing_start(rrr_homing_t *hm, const rrr_homing_config_t *cfg)
{
    hm->cfg = *cfg;
    hm->step = RRR_HOMING_WIRING;
    hm->joint = hm->phase = 0;
    hm->t = hm->t_total = hm->still = hm->pulse_moved = hm->drift = hm->t_wire = RR(0.0);
    hm->drift_acc = hm->drift_uv = hm->drift_ua = hm->t_samp = hm->pulse_slack = RR(0.0);
    hm->ring_k = hm->ring_n = 0;
    for (int k = 0; k < RRR_HOMING_DRIFT_SAMPLES; k++)
        hm->ring[k] = RR(0.0);
    for (int k = 0; k < RRR_NLEG; k++)
        hm->travel[k] = RR(0.0);
    hm->fail_joint = 0;
    for (int i = 0; i < RRR_NLEG; i++) {
        hm->slow[i] = hm->offset[i] = hm->theta_stop[i] = hm->ui[i] = RR(0.0);
        hm->at[i] = 0;
        hm->edges0[i] = 0u;
        hm->theta0[i] = RR(0.0);
    }
    for (int k = 0; k < RRR_NY; k++)
        hm->y[k] = RR(0.0);
    rrr_homing_trace_start(&hm->trace, hm->theta0);
    rrr_homing_path_start(&hm->path);
    hm->phase = -1; /* the first update takes the readings */
}

static rrr_err_t fail(rrr_homing_t *hm, rrr_err_t err, int joint, real_t u[RRR_NLEG])
{
    hm->step = RRR_HOMING_FAILED;
    hm->fail_joint = joint;
    for (int i = 0; i < RRR_NLEG; i++)
        u[i] = RR(0.0);
    return err;
}

static real_t cap(real_t u, real_t c) { return u > c ? c : (u < rr_neg(c) ? rr_neg(c) : u); }

/* The voltage that holds joint i's velocity at v: the back-emf's feed-forward and a PI loop on
 * the sensed velocity (the integral, ui, supplies what friction or a load takes: without it a
 * Coulomb friction F_c slowed a leg by F_c / (B_s KV_SHARE Ke r), and the index search crept
 * past its bound from 2.25 N m), capped; the integral stops where the cap holds the voltage
 * (no wind-up) and never exceeds the cap itself. */
static real_t velocity_drive(rrr_homing_t *hm, const rrr_model_t *m, int i, real_t v, real_t thetadot, real_t h)
{
    const real_t ker = rr_mul(m->Ke[i], m->r[i]), e = rr_sub(v, thetadot);
    const real_t p = rr_add(rr_mul(ker, v), rr_mul(rr_mul(KV_SHARE, ker), e));
    const real_t ui = cap(rr_add(hm->ui[i], rr_mul(rr_mul(h, KI_RATE), rr_mul(ker, e))), hm->cfg.u_cap);
    const real_t u = rr_add(p, ui);
    if (!((u > hm->cfg.u_cap && e > RR(0.0)) || (u < rr_neg(hm->cfg.u_cap) && e < RR(0.0))))
        hm->ui[i] = ui;
    return cap(rr_add(p, hm->ui[i]), hm->cfg.u_cap);
}

/* Joint i's time below frac of its speed (once SPEED_SETTLE into the step, and where the caller's
 * condition holds), kept in slow[i]: 0 again as soon as it is faster. */
static real_t slow_time(rrr_homing_t *hm, int i, real_t thetadot, real_t frac, int also, real_t h)
{
    const int slow = also && hm->t > SPEED_SETTLE && rr_fabs(thetadot) < rr_mul(frac, hm->cfg.speed[i]);
    hm->slow[i] = slow ? rr_add(hm->slow[i], h) : RR(0.0);
    return hm->slow[i];
}

static real_t home_dir(const rrr_homing_t *hm, int i) { return hm->cfg.home[i] ? RR(1.0) : RR(-1.0); }

/* The joint's drift as its readings while settling show it (the ring: one every SETTLE_WIN / 4,
 * over the last SETTLE_WIN and up to a quarter more, the newest t_samp ago): none when its
 * counter did not change (at rest); else its velocity now and its acceleration, from the oldest,
 * the middle and this reading (a free joint the chain carries after a fault slows down: a
 * straight line over-predicts its motion by counts). Each reading errs by half a count, which
 * puts the prediction t on within uv t + ua t^2: 8 half counts over the window for the velocity
 * (3, 4 and 1 of them, the middle half way) and 16 over its square for half the acceleration. */
static int settle_drift(rrr_homing_t *hm, real_t theta, real_t rpc)
{
    const real_t q = rr_mul(RR(0.25), SETTLE_WIN);
    hm->drift = hm->drift_acc = hm->drift_uv = hm->drift_ua = RR(0.0);
    const int n = hm->ring_n;
    if (n < 3)
        return 1; /* (a settle lasts SETTLE_TIME at least: 4 readings) */
    const int old = (hm->ring_k - n + 2 * RRR_HOMING_DRIFT_SAMPLES) % RRR_HOMING_DRIFT_SAMPLES;
    const int mid = (old + n / 2) % RRR_HOMING_DRIFT_SAMPLES;
    const real_t s0 = hm->ring[old], m = hm->ring[mid];
    const real_t T = rr_add(hm->t_samp, rr_mul(rr_from_int(n - 1), q));
    const real_t t1 = rr_mul(rr_from_int(n / 2), q); /* the middle reading's time from the oldest */
    if (theta == s0 && m == s0)
        return 1;
    const real_t v1 = rr_div(rr_sub(m, s0), t1), v2 = rr_div(rr_sub(theta, m), rr_sub(T, t1));
    hm->drift_acc = rr_div(rr_mul(RR(2.0), rr_sub(v2, v1)), T);
    hm->drift = rr_add(v2, rr_mul(rr_mul(RR(0.5), rr_sub(T, t1)), hm->drift_acc));
    hm->drift_uv = rr_div(rr_mul(RR(4.0), rpc), T);
    hm->drift_ua = rr_div(hm->drift_uv, T);
    /* the other readings on the same parabola, within their half counts and the fit's (3 counts),
       and the velocity not reversed (a load's drift under braking approaches its speed, it does
       not turn round): else the joint's motion is not one a drift describes (a bounce off a stop) */
    const real_t v0 = rr_sub(v1, rr_mul(rr_mul(RR(0.5), t1), hm->drift_acc)); /* at the oldest */
    int fits = !((v0 > hm->drift_uv && hm->drift < rr_neg(hm->drift_uv)) ||
                 (v0 < rr_neg(hm->drift_uv) && hm->drift > hm->drift_uv));
    for (int k = 1; k < n; k++) {
        const real_t tk = rr_mul(rr_from_int(k), q);
        const real_t at = rr_add(s0, rr_mul(tk, rr_add(v0, rr_mul(rr_mul(RR(0.5), tk), hm->drift_acc))));
        const real_t r = hm->ring[(old + k) % RRR_HOMING_DRIFT_SAMPLES];
        fits &= !(rr_fabs(rr_sub(r, at)) > rr_mul(RR(3.0), rpc));
    }
    return fits;
}

/* Step 1, one joint at a time: settle, a doublet (the pulse, then as long the other way, so that
 * the joint ends near rest whichever way it is wired), rest, judge; the other way when it did
 * not move. Phases 0 to 3 the pulse's positive way, 4 to 7 its negative. */
static rrr_err_t wiring(rrr_homing_t *hm, const rrr_model_t *m, const real_t theta[RRR_NLEG],
                        const real_t thetadot[RRR_NLEG], real_t rpc, real_t h, real_t u[RRR_NLEG])
{
    if (hm->joint < 0 || hm->joint >= RRR_NLEG || hm->phase < 0 || hm->phase > 7 || hm->ring_k < 0 ||
        hm->ring_k >= RRR_HOMING_DRIFT_SAMPLES || hm->ring_n < 0 || hm->ring_n > RRR_HOMING_DRIFT_SAMPLES)
        return RRR_E_STATE; /* not a state homing_start or this step leaves (make prove draws any) */
    const int i = hm->joint, ph = hm->phase & 3;
    const real_t sign = hm->phase < 4 ? RR(1.0) : RR(-1.0);
    hm->t = rr_add(hm->t, h);
    if (ph != 0)
        hm->t_wire = rr_add(hm->t_wire, h);
    /* the motion since the pulse began, less the drift the joint had then: a robot still
     * coasting (a CLEAR and a HOME right after a fault in a motion) moves by that whatever the
     * pulse does, and an open motor's joint carried by it looked driven, either way */
    const real_t tw = hm->t_wire;
    const real_t moved = rr_sub(rr_sub(theta[i], hm->theta0[i]),
                                rr_mul(tw, rr_add(hm->drift, rr_mul(rr_mul(RR(0.5), tw), hm->drift_acc))));
    const real_t slack = rr_mul(tw, rr_add(hm->drift_uv, rr_mul(tw, hm->drift_ua)));
    if (ph == 0) { /* settle: every joint at rest, or a second at most */
        int rest = 1;
        for (int k = 0; k < RRR_NLEG; k++)
            rest &= rr_fabs(thetadot[k]) < SETTLE_SPEED;
        hm->still = rest ? rr_add(hm->still, h) : RR(0.0);
        /* the joint's readings every quarter of the drift's window, the last five kept; and how
           far each joint travels meanwhile */
        for (int k = 0; k < RRR_NLEG; k++)
            hm->travel[k] = rr_add(hm->travel[k], rr_mul(h, rr_fabs(thetadot[k])));
        hm->t_samp = rr_add(hm->t_samp, h);
        if (!(hm->t <= h) && hm->t_samp < rr_sub(rr_mul(RR(0.25), SETTLE_WIN), rr_mul(RR(0.5), h))) {
            /* not yet the next */
        } else {
            if (hm->t <= h) { /* the settle's first tick */
                hm->ring_n = 0;
                for (int k = 0; k < RRR_NLEG; k++)
                    hm->travel[k] = RR(0.0);
            }
            hm->ring[hm->ring_k] = theta[i];
            hm->ring_k = (hm->ring_k + 1) % RRR_HOMING_DRIFT_SAMPLES;
            hm->ring_n = hm->ring_n < RRR_HOMING_DRIFT_SAMPLES ? hm->ring_n + 1 : RRR_HOMING_DRIFT_SAMPLES;
            hm->t_samp = RR(0.0);
        }
        if (!(hm->still < SETTLE_TIME) || !(hm->t < SETTLE_MAX)) {
            /* a joint that moves on after a second with every motor braking (0 V), and not as a
               steady drift (a load's) does: nor can its pulse be told from that motion. The
               joint that travelled furthest over the second is the one whose motor brakes
               nothing, not connected (a braked leg the chain carries moves less): homing
               refuses, naming it */
            if (!settle_drift(hm, theta[i], rpc) && hm->still < SETTLE_TIME) {
                int fast = i;
                for (int k = 0; k < RRR_NLEG; k++)
                    fast = hm->travel[k] > hm->travel[fast] ? k : fast;
                hm->joint = fast;
                return RRR_E_WIRING_NO_MOTION;
            }
            hm->phase++;
            hm->t = hm->still = hm->t_wire = RR(0.0);
            for (int k = 0; k < RRR_NLEG; k++)
                hm->theta0[k] = theta[k];
        }
        return RRR_OK;
    }
    const real_t least = rr_mul(rr_from_int(RRR_HOMING_WIRING_MIN), rpc);
    if (ph == 1) { /* the pulse, until the joint moved enough or the drive equation's time */
        if (rr_fabs(moved) >= rr_mul(rr_from_int(RRR_HOMING_WIRING_COUNTS), rpc) ||
            !(hm->t < rrr_homing_pulse_time(&hm->cfg, m, i, rpc))) {
            /* judged on the pulse's motion, not the doublet's: a joint on a stop the pulse pushes
             * into does not move, and the counter-pulse then moves it off the stop */
            hm->pulse_moved = moved;
            hm->pulse_slack = slack;
            hm->phase++;
            hm->still = hm->t; /* the pulse's length, for the counter-pulse (also when nothing moved:
                                  a dead encoder's joint moved all the same) */
            hm->t = RR(0.0);
        }
        u[i] = rr_mul(sign, hm->cfg.pulse_u);
        return RRR_OK;
    }
    if (ph == 2) { /* the counter-pulse, as long */
        if (!(hm->t < hm->still)) {
            hm->phase++;
            hm->t = hm->still = RR(0.0);
        } else {
            u[i] = rr_mul(rr_neg(sign), hm->cfg.pulse_u);
        }
        return RRR_OK;
    }
    if (hm->t < REST_TIME)
        return RRR_OK;
    /* the motion in the pulse's direction over the pulse (p) and over the doublet (f): the pulse's
     * own decides, and the doublet's, which is about twice as long a motion, where the pulse's is
     * a count or two of a coarse encoder in the same direction (a whole count at least: less is
     * no reading's change, only what the drift's correction leaves, and the doublet's motion a
     * change of the drift, as a free joint's carried by the chain after a fault shows); a joint
     * the pulse pushes into a stop moves not at all (or into it) over the pulse, whatever the
     * counter-pulse then does */
    const real_t p = rr_mul(sign, hm->pulse_moved), f = rr_mul(sign, moved);
    const real_t lp = rr_add(least, hm->pulse_slack), lf = rr_add(least, slack), cp = rr_add(rpc, hm->pulse_slack);
    if (p <= rr_neg(lp) || (f <= rr_neg(lf) && p <= rr_neg(cp)))
        return RRR_E_WIRING_REVERSED;
    hm->t = RR(0.0);
    if (!(p >= lp || (f >= lf && p >= cp))) {
        if (hm->phase == 7)
            return RRR_E_WIRING_NO_MOTION;
        hm->phase = 4; /* it may rest on a stop that way: the other way */
        return RRR_OK;
    }
    hm->joint++;
    hm->phase = 0;
    if (hm->joint == RRR_NLEG) {
        hm->step = RRR_HOMING_TO_STOPS;
        for (int k = 0; k < RRR_NLEG; k++)
            hm->slow[k] = hm->ui[k] = RR(0.0), hm->at[k] = 0, hm->theta0[k] = theta[k];
        rrr_homing_trace_start(&hm->trace, theta); /* where homing's path begins */
    }
    return RRR_OK;
}

/* Step 2: the three toward their home stops; each stalled one held there. */
static rrr_err_t to_stops(rrr_homing_t *hm, const rrr_model_t *m, const real_t theta[RRR_NLEG],
                          const real_t thetadot[RRR_NLEG], real_t h, real_t u[RRR_NLEG], int *joint)
{
    hm->t = rr_add(hm->t, h);
    rrr_homing_trace_add(&hm->trace, theta, 0);
    int all = 1;
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t dir = home_dir(hm, i);
        if (hm->at[i]) {
            /* held into its stop, it stays there: one the chain carries off it stalled on the
             * chain (or on an obstacle), not on its stop, and homing's path is not the one checked */
            if (rr_fabs(rr_sub(theta[i], hm->theta_stop[i])) > RRR_HOMING_DRAG_MAX) {
                *joint = i;
                return RRR_E_HOME_SHORT;
            }
            u[i] = rr_mul(dir, hm->cfg.u_hold);
            continue;
        }
        all = 0;
        /* no stop: the whole span (and a tenth) travelled without a stall, or not in the time
         * that takes at half the joint's speed and a second (homing.h) */
        const real_t span = rr_mul(RR(1.1), rr_sub(hm->cfg.stop[i][1], hm->cfg.stop[i][0]));
        if (rr_fabs(rr_sub(theta[i], hm->theta0[i])) > span ||
            rr_mul(rr_sub(hm->t, RRR_HOMING_STOPS_MARGIN), hm->cfg.speed[i]) > rr_mul(RR(2.0), span)) {
            *joint = i;
            return RRR_E_HOME_NO_STOP;
        }
        /* carried back against its drive: another leg (a motor and its encoder both reversed
         * drives its joint the other way while it reads right) or the joint's own wiring */
        if (rr_mul(dir, rr_sub(theta[i], hm->theta0[i])) < rr_neg(RRR_HOMING_DRAG_MAX)) {
            *joint = i;
            return RRR_E_WIRING_REVERSED;
        }
        u[i] = velocity_drive(hm, m, i, rr_mul(dir, hm->cfg.speed[i]), thetadot[i], h);
        if (!(slow_time(hm, i, thetadot[i], RR(0.25), 1, h) < RRR_HOMING_STALL_TIME)) {
            hm->at[i] = 1;
            hm->theta_stop[i] = theta[i];
            rrr_homing_trace_add(&hm->trace, theta, 1); /* a corner of the path */
        }
    }
    if (all) {
        hm->step = RRR_HOMING_TO_INDEX;
        hm->t = RR(0.0);
        for (int i = 0; i < RRR_NLEG; i++)
            hm->at[i] = 0, hm->theta0[i] = theta[i], hm->slow[i] = hm->ui[i] = RR(0.0);
    }
    return RRR_OK;
}

/* Step 3: the three away from the stops until each one's index edge; the reference from it. */
static rrr_err_t to_index(rrr_homing_t *hm, const rrr_model_t *m, const hal_joints_t *j, const real_t theta[RRR_NLEG],
                          const real_t thetadot[RRR_NLEG], real_t rpc, real_t h, real_t u[RRR_NLEG], int *joint)
{
    if (hm->t == RR(0.0))
        for (int i = 0; i < RRR_NLEG; i++)
            hm->edges0[i] = j->index_edges[i];
    hm->t = rr_add(hm->t, h);
    rrr_homing_trace_add(&hm->trace, theta, 0);
    int all = 1;
    for (int i = 0; i < RRR_NLEG; i++) {
        if (hm->at[i]) { /* past its index: braked to rest */
            u[i] = velocity_drive(hm, m, i, RR(0.0), thetadot[i], h);
            continue;
        }
        if (j->index_edges[i] != hm->edges0[i]) {
            /* the reading at the latched count: this reading less the counts since (wrap-safe) */
            const int32_t since = (int32_t)((uint32_t)j->counts[i] - (uint32_t)j->index_count[i]);
            const real_t at = rr_sub(theta[i], rr_mul(rr_from_int(since), rpc));
            hm->offset[i] = rr_sub(hm->cfg.index_angle[i], at);
            hm->at[i] = 1;
            hm->slow[i] = hm->ui[i] = RR(0.0); /* the park's timers (below) start at 0 */
            u[i] = RR(0.0);
            rrr_homing_trace_add(&hm->trace, theta, 1);
            continue;
        }
        all = 0;
        const real_t turn = rr_div(RR(6.28318530717958647692), m->r[i]);
        if (rr_fabs(rr_sub(theta[i], hm->theta0[i])) > rr_mul(RRR_HOMING_INDEX_TURNS, turn) ||
            !(hm->t < rr_add(rr_div(rr_mul(RR(4.0), turn), hm->cfg.speed[i]), RR(1.0)))) {
            *joint = i;
            return RRR_E_HOME_NO_INDEX;
        }
        u[i] = velocity_drive(hm, m, i, rr_mul(rr_neg(home_dir(hm, i)), rr_mul(RR(0.5), hm->cfg.speed[i])), thetadot[i],
                              h);
        /* stalled away from its stop with the whole voltage the cap allows: no stop holds it
         * there, so no motor drives it (an open one), or something blocks it */
        const int at_cap = !(rr_fabs(u[i]) < hm->cfg.u_cap);
        if (!(slow_time(hm, i, thetadot[i], RR(0.125), at_cap, h) < rr_mul(RR(3.0), RRR_HOMING_STALL_TIME))) {
            *joint = i; /* blocked where it left the stop, or further on, past where its index is */
            return rr_fabs(rr_sub(theta[i], hm->theta0[i])) < rr_mul(RR(0.1), turn) ? RRR_E_WIRING_NO_MOTION
                                                                                    : RRR_E_HOME_NO_INDEX;
        }
    }
    if (!all)
        return RRR_OK;
    /* every joint has its reference: parked once no reading moved more than two counts (or
     * PARK_SPEED over the window) over a PARK_WINDOW; one still moving after PARK_TIME is not
     * held by its motor (an open motor, the chain carrying it) */
    if (hm->slow[1] == RR(0.0))
        for (int i = 0; i < RRR_NLEG; i++)
            hm->theta0[i] = theta[i];
    hm->slow[0] = rr_add(hm->slow[0], h);
    hm->slow[1] = rr_add(hm->slow[1], h);
    if (!(hm->slow[1] < PARK_WINDOW)) {
        const real_t still = rr_max(rr_mul(RR(2.0), rpc), rr_mul(PARK_SPEED, PARK_WINDOW));
        int rest = 1;
        real_t most = RR(0.0);
        for (int i = 0; i < RRR_NLEG; i++) {
            const real_t d = rr_fabs(rr_sub(theta[i], hm->theta0[i]));
            if (d > still) {
                rest = 0;
                if (d > most) {
                    most = d;
                    hm->fail_joint = i;
                }
            }
        }
        if (rest)
            return RRR_E__COUNT; /* parked */
        hm->slow[1] = RR(0.0);
    }
    if (!(hm->slow[0] < PARK_TIME)) {
        *joint = hm->fail_joint;
        return RRR_E_WIRING_NO_MOTION;
    }
    return RRR_OK;
}

/* Step 4: the stalls where the stops are, and the referenced joints assembled in the working
 * mode, continued from the home corner. */
static rrr_err_t check(rrr_homing_t *hm, const rrr_model_t *m, const real_t theta[RRR_NLEG], int *joint)
{
    real_t corner[RRR_NLEG], now[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        corner[i] = hm->cfg.stop[i][hm->cfg.home[i] ? 1 : 0];
        now[i] = rr_add(theta[i], hm->offset[i]);
        if (!(rr_fabs(rr_sub(rr_add(hm->theta_stop[i], hm->offset[i]), corner[i])) <= RRR_HOMING_STOP_TOL)) {
            *joint = i;
            return RRR_E_HOME_SHORT;
        }
    }
    rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
    rrr_err_t err = rrr_kin_ik(m, hm->cfg.home_pose, NULL, NULL, &ik);
    if (err != RRR_OK)
        return err;
    for (int i = 0; i < RRR_NLEG; i++) {
        hm->y[i] = ik.beta[i];
        hm->y[RRR_NLEG + i] = hm->cfg.home_pose[i];
    }
    return rrr_kin_follow(m, corner, now, hm->y, 40);
}

rrr_err_t rrr_homing_update(rrr_homing_t *hm, const rrr_model_t *m, const hal_joints_t *j, const real_t theta[RRR_NLEG],
                            const real_t thetadot[RRR_NLEG], real_t h, real_t u[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        u[i] = RR(0.0);
    if (hm->step == RRR_HOMING_DONE || hm->step == RRR_HOMING_FAILED || hm->step == RRR_HOMING_OFF)
        return RRR_OK;
    if (!j->has_index)
        return fail(hm, RRR_E_HOME_NO_INDEX, 0, u);
    if (hm->phase < 0) { /* the first tick: where the joints are */
        for (int i = 0; i < RRR_NLEG; i++)
            hm->theta0[i] = theta[i];
        hm->phase = 0;
    }
    hm->t_total = rr_add(hm->t_total, h);
    /* the counts' resolution: the index's count converts with it; the wiring's thresholds use it,
     * or IDEAL_RPC for a reading without counts */
    const real_t rpc = j->rad_per_count > RR(0.0) ? j->rad_per_count : IDEAL_RPC;
    int joint = 0;
    rrr_err_t err = RRR_OK;
    switch (hm->step) {
    case RRR_HOMING_WIRING:
        err = wiring(hm, m, theta, thetadot, rpc, h, u);
        joint = hm->joint < RRR_NLEG ? hm->joint : RRR_NLEG - 1; /* (the joint judged, or named) */
        break;
    case RRR_HOMING_TO_STOPS: err = to_stops(hm, m, theta, thetadot, h, u, &joint); break;
    case RRR_HOMING_TO_INDEX:
        err = to_index(hm, m, j, theta, thetadot, rpc, h, u, &joint);
        if (err == RRR_E__COUNT) {
            err = check(hm, m, theta, &joint);
            if (err == RRR_OK) {
                rrr_homing_trace_add(&hm->trace, theta, 1); /* the path ends at the park */
                rrr_homing_path_start(&hm->path);
                hm->step = RRR_HOMING_CHECK;
            }
        }
        break;
    case RRR_HOMING_CHECK:
        for (int i = 0; i < RRR_NLEG; i++) /* held where it parked */
            u[i] = velocity_drive(hm, m, i, RR(0.0), thetadot[i], h);
        err = rrr_homing_path_update(&hm->path, &hm->trace, m, hm->offset, hm->y);
        if (err == RRR_OK)
            hm->step = RRR_HOMING_DONE;
        else if (err == RRR_E__COUNT)
            err = RRR_OK;
        break;
    default: break;
    }
    return err == RRR_OK ? RRR_OK : fail(hm, err, joint, u);
}
