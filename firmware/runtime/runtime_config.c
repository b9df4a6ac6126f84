/* runtime_config.c - the runtime's configuration: defaults, checks, derived values. */
#include "runtime/runtime_internal.h"

#include "control/gains_sampled.h"

void rrr_config_default(rrr_config_t *c)
{
    c->tick_hz = RR(1000.0);
    c->law = RRR_LAW_PD;
    for (int i = 0; i < RRR_NLEG; i++) {
        c->pd.Kp[i] = RR(950.0); /* Section 4.2 */
        c->pd.Kd[i] = RR(120.0);
        c->pid.Kp[i] = RR(2850.0); /* Section 4.3 */
        c->pid.Ki[i] = RR(100.0);
        c->pid.Kd[i] = RR(250.0);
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
    rrr_homing_config_default(&c->homing);
    rrr_wiring_default(&c->wiring);
    c->u_max = RR(48.0);
    c->residual_max = RR(0.05);
    c->speed_fault = RR(20.0);
    c->track_err_max = RR(1.0);
    c->stale_time = RR(0.1);
    c->stale_volts = RR(1.0); /* a horizontal robot at rest needs almost no voltage */
    c->track_hold_err = RR(0.05);
    c->track_hold_time = RR(1.0);
    c->probe_after = RR(0.2);
    c->sat_max_time = RR(0.5);
    c->heartbeat_time = RR(0.0);
    c->missed_max = 0;
    c->check_compute_time = 1;
}

/* Each check reads the field through its address: the test then narrows the field itself, which
 * make prove's Eva carries to every later use (a copy's test narrows only the copy). */
static rrr_err_t check_positive(const real_t *v)
{
    if (!rr_isfinite(*v))
        return RRR_E_NONFINITE;
    return *v > RR(0.0) ? RRR_OK : RRR_E_CONFIG;
}

static rrr_err_t check_duration(const real_t *v) /* [0, 3600] (0 = off), a time or a voltage */
{
    if (!rr_isfinite(*v))
        return RRR_E_NONFINITE;
    return *v < RR(0.0) || *v > RR(3600.0) ? RRR_E_CONFIG : RRR_OK;
}

rrr_err_t rrr_config_check(const rrr_config_t *c)
{
    if (!rr_isfinite(c->tick_hz))
        return RRR_E_NONFINITE;
    if (!(c->tick_hz >= RR(500.0) && c->tick_hz <= RRR_TICK_HZ_MAX))
        return RRR_E_CONFIG;
    /* the law's number itself: what every later rrr_law_ops(cfg.law) relies on (make prove's Eva
     * narrows c->law by this test, not by the lookup's NULL) */
    if (!((unsigned)c->law < RRR_NLAW))
        return RRR_E_CONFIG;
    const rrr_law_ops_t *law = rrr_law_ops(c->law);
    rrr_err_t err = law->check(&c->pd, &c->pid);
    if (err != RRR_OK)
        return err;
    const real_t *const positive[] = {&c->u_max, &c->residual_max, &c->speed_fault, &c->track_err_max,
                                      &c->track_hold_err};
    for (unsigned k = 0; k < sizeof positive / sizeof positive[0]; k++)
        if ((err = check_positive(positive[k])) != RRR_OK)
            return err;
    const real_t *const nonneg[] = {&c->stale_volts,     &c->stale_time,     &c->sat_max_time,
                                    &c->track_hold_time, &c->heartbeat_time, &c->probe_after};
    for (unsigned k = 0; k < sizeof nonneg / sizeof nonneg[0]; k++)
        if ((err = check_duration(nonneg[k])) != RRR_OK)
            return err;
    if (c->missed_max > 1000)
        return RRR_E_CONFIG;
    const real_t h = rr_div(RR(1.0), c->tick_hz);
    rrr_est_t est;
    const real_t y0[RRR_NY] = {RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0)};
    if ((err = rrr_est_init(&est, &c->est, y0)) != RRR_OK)
        return err;
    if ((err = rrr_est_check_rate(&c->est, h)) != RRR_OK)
        return err;
    if ((err = rrr_dobs_config_check(&c->dobs, h)) != RRR_OK)
        return err;
    if (c->homing.enabled && (err = rrr_homing_config_check(&c->homing)) != RRR_OK)
        return err;
    if ((err = rrr_wiring_check(&c->wiring)) != RRR_OK)
        return err;
    rrr_sense_t s;
    return rrr_sense_init(&s, &c->sense, h);
}

/* A duration [s] in ticks at the configured rate, rounded (an hour at 20 kHz fits: the
 * product is not a real_t). */
uint32_t rrr_rt_to_ticks(const rrr_config_t *cfg, real_t seconds)
{
    return (uint32_t)rr_mul_to_count(seconds, cfg->tick_hz);
}

/* The most the drive can accelerate a joint [rad/s^2], for the sensing's plausibility check:
 * thetaddot = M_theta^-1 (B_s u - D_s thetadot - C_theta thetadot - g) with M_theta >= r^2 Jm
 * (the rotor's reflected inertia; the links only add to it), each motor at the voltage limit,
 * each joint at the speed fault w (beyond it the loop faults anyway), and the velocity-product
 * terms bounded by w^2: a_max = (2 (B_s u_max + D_s w) + w^2) / (r^2 Jm), the 2 for the coupling
 * of three joints (the norm of a 3-vector of such torques is at most sqrt(3) times the largest);
 * the Coulomb friction's bound F_c adds to the torque (it may act with a braking drive).
 * The paper's robot: (2 (480 + 200) + 400) / 1 = 1760 rad/s^2. Per leg, the largest torque over
 * the smallest rotor inertia. */
real_t rrr_rt_drive_accel_max(const rrr_model_t *m, const rrr_config_t *c)
{
    const real_t w = c->speed_fault;
    real_t torque = RR(0.0), inertia = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        torque = rr_max(torque, rr_add(rr_dot2(rrr_model_bs(m, i), c->u_max, rrr_model_ds(m, i), w), m->coulomb[i]));
        const real_t Ji = rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]);
        inertia = i == 0 ? Ji : rr_min(inertia, Ji);
    }
    return rr_div(rr_add(rr_mul(RR(2.0), torque), rr_mul(w, w)), inertia);
}

void rrr_rt_derive_law(rrr_runtime_t *rt)
{
    /* at most 1000 s (a law that slow settles nothing the windows could wait for), and a count
     * every rate holds: the windows below are that in ticks */
    const real_t tau = rrr_law_ops(rt->cfg.law)->tau(&rt->cfg.pd, &rt->cfg.pid, rt->m);
    rt->law_tau = RR(1000.0); /* also for a NaN, which no accepted gains give */
    if (tau >= RR(0.0) && tau <= RR(1000.0))
        rt->law_tau = tau;
    rt->track_hold_ticks = rrr_rt_to_ticks(&rt->cfg, rt->cfg.track_hold_time);
    const uint32_t slow = rrr_rt_to_ticks(&rt->cfg, rr_mul(RR(2.0), rt->law_tau));
    if (rt->track_hold_ticks > 0u && rt->track_hold_ticks < slow)
        rt->track_hold_ticks = slow; /* a slow, overdamped law halves its error in tau ln 2 */
    /* the probe's break-away from the Coulomb friction: F_c over the law's stiffness (probe.h) */
    real_t breakaway[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++)
        breakaway[i] =
            rr_div(rt->m->coulomb[i], rrr_law_ops(rt->cfg.law)->stiffness(&rt->cfg.pd, &rt->cfg.pid, rt->m, i));
    rrr_probe_init(&rt->probe, rt->cfg.probe_after, rt->law_tau, rt->cfg.tick_hz, breakaway);
}

/* The selected law's gains against the sampled loop at the configured tick (gains_sampled.h);
 * both laws' loops with the sensing's velocity tracking, the PD's ringing against the estimator's
 * least K, which follows it (the lag bound). */
rrr_err_t rrr_rt_check_sampled(const rrr_model_t *m, const rrr_config_t *c)
{
    const real_t h = rr_div(RR(1.0), c->tick_hz);
    const rrr_err_t err = rrr_law_ops(c->law)->check_sampled(&c->pd, &c->pid, m, h);
    if (err != RRR_OK)
        return err;
    if (c->law == RRR_LAW_PID) /* the derivative acts on the sensing's tracked velocity */
        return rrr_pid_check_velocity_loop(&c->pid, h, c->sense.bandwidth);
    const rrr_err_t vel = rrr_pd_check_velocity_loop(&c->pd, m, h, c->sense.bandwidth);
    return vel != RRR_OK ? vel : rrr_pd_check_bandwidth(&c->pd, m, rrr_est_kmin(c->est.K));
}
