/* laws.c - see laws.h. */
#include "runtime/laws.h"

#include <stddef.h>

#include "control/gains_sampled.h"
#include "runtime/runtime_internal.h"

static rrr_err_t pd_check(const rrr_config_t *c) { return rrr_pd_check(&c->pd); }
static rrr_err_t pd_check_sampled(const rrr_config_t *c, const rrr_model_t *m, real_t h)
{
    rrr_err_t err = rrr_pd_check_sampled(&c->pd, m, h);
    return err != RRR_OK ? err : rrr_pd_check_damping(&c->pd, m); /* damped enough to follow */
}
static void pd_update(rrr_runtime_t *rt, const rrr_ik_t *target, real_t tau[RRR_NLEG])
{
    rrr_pd_update(&rt->pd, rt->m, &rt->est.ev, rt->theta, rt->thetadot, target->theta, target->thetadot, tau);
}
static void pd_reset(rrr_runtime_t *rt) { (void)rt; }
static int pd_integrate(rrr_runtime_t *rt, const int limited[RRR_NLEG])
{
    (void)rt, (void)limited;
    return 0;
}

/* M e'' + c e' + Kp e = 0 with c = Kd + D_s (the drive's damping adds to the law's): the slow
 * pole's time constant is at most c / Kp when overdamped, and the envelope's is 2 M / c when
 * not; their sum bounds both. M: the rotor's reflected inertia r^2 Jm doubled for the links
 * (the paper's robot: 1 kg m^2 of rotor, the links' share well below it). */
RRR_COLD static real_t pd_tau(const rrr_config_t *c, const rrr_model_t *m)
{
    real_t tau = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t damping = rr_add(c->pd.Kd[i], rrr_model_ds(m, i));
        const real_t M = rr_mul(RR(2.0), rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]));
        tau = rr_max(tau, rr_add(rr_div(damping, c->pd.Kp[i]), rr_div(rr_mul(RR(2.0), M), damping)));
    }
    return tau;
}

static rrr_err_t pid_check(const rrr_config_t *c) { return rrr_pid_check(&c->pid); }
static rrr_err_t pid_check_sampled(const rrr_config_t *c, const rrr_model_t *m, real_t h)
{
    (void)m;
    return rrr_pid_check_sampled(&c->pid, h);
}
static void pid_update(rrr_runtime_t *rt, const rrr_ik_t *target, real_t tau[RRR_NLEG])
{
    rrr_pid_update(&rt->pid, rrr_rt_dyn(rt), rt->theta, rt->thetadot, target->theta, target->thetadot,
                   target->thetaddot, tau);
}
static void pid_reset(rrr_runtime_t *rt) { rrr_pid_reset(&rt->pid); }
static int pid_integrate(rrr_runtime_t *rt, const int limited[RRR_NLEG])
{
    return rrr_pid_integrate(&rt->pid, rt->h, limited);
}

/* The computed torque leaves e''' + Kd e'' + Kp e' + Ki e = 0 (8)-(9): the same bound with
 * M = 1 and c = Kd for its proportional-derivative part (the integral's slow mode is small in
 * amplitude: the integral of an error that the other two remove). */
RRR_COLD static real_t pid_tau(const rrr_config_t *c, const rrr_model_t *m)
{
    (void)m;
    real_t tau = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        tau = rr_max(tau, rr_add(rr_div(c->pid.Kd[i], c->pid.Kp[i]), rr_div(RR(2.0), c->pid.Kd[i])));
    return tau;
}

static const rrr_law_ops_t LAWS[] = {
    [RRR_LAW_PD] = {"pd", pd_check, pd_check_sampled, pd_update, pd_reset, pd_integrate, pd_tau},
    [RRR_LAW_PID] = {"pid", pid_check, pid_check_sampled, pid_update, pid_reset, pid_integrate, pid_tau},
};

_Static_assert(sizeof LAWS / sizeof LAWS[0] == RRR_NLAW, "one entry per law");

const rrr_law_ops_t *rrr_law_ops(int law)
{
    return law >= 0 && (unsigned)law < sizeof LAWS / sizeof LAWS[0] ? &LAWS[law] : NULL;
}
