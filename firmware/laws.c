/* laws.c - see laws.h. */
#include "laws.h"

#include <stddef.h>

#include "gains_sampled.h"
#include "runtime_internal.h"

static rrr_err_t pd_check(const rrr_config_t *c) { return rrr_pd_check(&c->pd); }
static rrr_err_t pd_check_sampled(const rrr_config_t *c, const rrr_model_t *m, real_t h)
{
    return rrr_pd_check_sampled(&c->pd, m, h);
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

static const rrr_law_ops_t LAWS[] = {
    [RRR_LAW_PD] = {"pd", pd_check, pd_check_sampled, pd_update, pd_reset, pd_integrate},
    [RRR_LAW_PID] = {"pid", pid_check, pid_check_sampled, pid_update, pid_reset, pid_integrate},
};

_Static_assert(sizeof LAWS / sizeof LAWS[0] == RRR_NLAW, "one entry per law");

const rrr_law_ops_t *rrr_law_ops(int law)
{
    return law >= 0 && (unsigned)law < sizeof LAWS / sizeof LAWS[0] ? &LAWS[law] : NULL;
}
