/* control_pid.c - computed-torque PID, eqs. (8)-(9) (control_pid.h). */
#include "control/control_pid.h"

RRR_COLD rrr_err_t rrr_pid_check(const rrr_pid_gains_t *g)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        if (!rr_isfinite(g->Kp[i]) || !rr_isfinite(g->Ki[i]) || !rr_isfinite(g->Kd[i]))
            return RRR_E_NONFINITE;
        /* (17) */
        if (!(g->Kd[i] > RR(0.0)) || !(g->Kp[i] > RR(0.0)) || !(g->Ki[i] > RR(0.0)) ||
            !(g->Kp[i] > rr_div(g->Ki[i], g->Kd[i]))) /* Kd Kp > Ki without the product's range */
            return RRR_E_GAINS;
    }
    return RRR_OK;
}

RRR_COLD rrr_err_t rrr_pid_set_gains(rrr_pid_t *c, const rrr_pid_gains_t *g)
{
    rrr_err_t err = rrr_pid_check(g);
    if (err == RRR_OK)
        c->g = *g;
    return err;
}

void rrr_pid_reset(rrr_pid_t *c)
{
    for (int i = 0; i < RRR_NLEG; i++)
        c->integral[i] = c->e[i] = RR(0.0);
}

void rrr_pid_update(rrr_pid_t *c, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                    const real_t thetadot[RRR_NLEG], const real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG],
                    const real_t thetaddot_d[RRR_NLEG], real_t tau[RRR_NLEG])
{
    real_t v[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t e = rr_wrap_angle(rr_sub(theta[i], theta_d[i])), edot = rr_sub(thetadot[i], thetadot_d[i]);
        c->e[i] = e;
        v[i] = rr_sub(thetaddot_d[i], rr_dot3(c->g.Kd[i], edot, c->g.Kp[i], e, c->g.Ki[i], c->integral[i])); /* (9) */
    }
    rrr_dyn_torque(d, v, tau); /* (8) */
}

int rrr_pid_integrate(rrr_pid_t *c, real_t h, const int limited[RRR_NLEG])
{
    int held = 0;
    for (int i = 0; i < RRR_NLEG; i++) {
        if (limited[i])
            held = 1;
        else
            c->integral[i] = rr_add(c->integral[i], rr_mul(h, c->e[i]));
    }
    return held;
}
