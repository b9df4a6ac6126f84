/* laws.c - the control laws behind one table, so that the tick never branches on the law (laws.h). */
#include "control/laws.h"

#include <stddef.h>

#include "control/gains_sampled.h"

static rrr_err_t pd_check(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid)
{
    (void)pid;
    return rrr_pd_check(pd);
}
static rrr_err_t pd_check_sampled(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, real_t h)
{
    (void)pid;
    rrr_err_t err = rrr_pd_check_sampled(pd, m, h);
    return err != RRR_OK ? err : rrr_pd_check_damping(pd, m); /* damped enough to follow */
}
static void pd_update(rrr_law_state_t *s, const rrr_law_in_t *in, const rrr_ik_t *target, real_t tau[RRR_NLEG])
{
    rrr_pd_update(&s->pd, in->m, &in->est->ev, in->theta, in->thetadot, target->theta, target->thetadot, tau);
}
static void pd_reset(rrr_law_state_t *s) { (void)s; }
static int pd_integrate(rrr_law_state_t *s, real_t h, const int limited[RRR_NLEG])
{
    (void)s, (void)h, (void)limited;
    return 0;
}

/* M e'' + c e' + Kp e = 0 with c = Kd + D_s (the drive's damping adds to the law's): the slow
 * pole's time constant is at most c / Kp when overdamped, and the envelope's is 2 M / c when
 * not; their sum bounds both. M: the rotor's reflected inertia r^2 Jm doubled for the links
 * (the paper's robot: 1 kg m^2 of rotor, the links' share well below it). */
RRR_COLD static real_t pd_tau(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m)
{
    (void)pid;
    real_t tau = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t damping = rr_add(pd->Kd[i], rrr_model_ds(m, i));
        const real_t M = rr_mul(RR(2.0), rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]));
        tau = rr_max(tau, rr_add(rr_div(damping, pd->Kp[i]), rr_div(rr_mul(RR(2.0), M), damping)));
    }
    return tau;
}

/* tau = -Kp e - Kd edot (5): Kp per radian of the joint's error */
RRR_COLD static real_t pd_stiffness(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, int i)
{
    (void)pid, (void)m;
    return pd->Kp[i];
}

static rrr_err_t pid_check(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid)
{
    (void)pd;
    return rrr_pid_check(pid);
}
static rrr_err_t pid_check_sampled(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, real_t h)
{
    (void)pd, (void)m;
    return rrr_pid_check_sampled(pid, h);
}
static void pid_update(rrr_law_state_t *s, const rrr_law_in_t *in, const rrr_ik_t *target, real_t tau[RRR_NLEG])
{
    const rrr_dyn_terms_t *d = rrr_dyn_cached(in->dyn, &in->est->ev, in->thetadot, in->est->ydot_kin);
    rrr_pid_update(&s->pid, d, in->theta, in->thetadot, target->theta, target->thetadot, target->thetaddot, tau);
}
static void pid_reset(rrr_law_state_t *s) { rrr_pid_reset(&s->pid); }
static int pid_integrate(rrr_law_state_t *s, real_t h, const int limited[RRR_NLEG])
{
    return rrr_pid_integrate(&s->pid, h, limited);
}

/* The computed torque leaves e''' + Kd e'' + Kp e' + Ki e = 0 (8)-(9): the same bound with
 * M = 1 and c = Kd for its proportional-derivative part (the integral's slow mode is small in
 * amplitude: the integral of an error that the other two remove). */
RRR_COLD static real_t pid_tau(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m)
{
    (void)pd, (void)m;
    real_t tau = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        tau = rr_max(tau, rr_add(rr_div(pid->Kd[i], pid->Kp[i]), rr_div(RR(2.0), pid->Kd[i])));
    return tau;
}

/* The computed torque M_theta (Kp e + ...): its diagonal is at least the joint's least inertia
 * (model.h), the proportional part's torque on joint i's own error at least that times Kp (the
 * integral only adds, given time). */
RRR_COLD static real_t pid_stiffness(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, int i)
{
    (void)pd;
    return rr_mul(pid->Kp[i], rrr_model_joint_inertia_min(m, i));
}

static const rrr_law_ops_t LAWS[] = {
    [RRR_LAW_PD] = {"pd", pd_check, pd_check_sampled, pd_update, pd_reset, pd_integrate, pd_tau, pd_stiffness},
    [RRR_LAW_PID] = {"pid", pid_check, pid_check_sampled, pid_update, pid_reset, pid_integrate, pid_tau, pid_stiffness},
};

_Static_assert(sizeof LAWS / sizeof LAWS[0] == RRR_NLAW, "one entry per law");

const rrr_law_ops_t *rrr_law_ops(int law)
{
    return law >= 0 && (unsigned)law < sizeof LAWS / sizeof LAWS[0] ? &LAWS[law] : NULL;
}
