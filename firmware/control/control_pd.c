/* control_pd.c - PD plus gravity compensation, eq. (5) (control_pd.h). */
#include "control/control_pd.h"

rrr_err_t rrr_pd_check(const rrr_pd_gains_t *g)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        if (!rr_isfinite(g->Kp[i]) || !rr_isfinite(g->Kd[i]))
            return RRR_E_NONFINITE;
        if (!(g->Kp[i] > RR(0.0)) || !(g->Kd[i] > RR(0.0)))
            return RRR_E_GAINS;
    }
    return RRR_OK;
}

rrr_err_t rrr_pd_set_gains(rrr_pd_t *pd, const rrr_pd_gains_t *g)
{
    rrr_err_t err = rrr_pd_check(g);
    if (err == RRR_OK)
        pd->g = *g;
    return err;
}

void rrr_pd_update(const rrr_pd_t *pd, const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t theta[RRR_NLEG],
                   const real_t thetadot[RRR_NLEG], const real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG],
                   real_t tau[RRR_NLEG])
{
    real_t g_theta[RRR_NLEG];
    rrr_dyn_gravity(m, ev, g_theta);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t e = rr_wrap_angle(rr_sub(theta[i], theta_d[i])), edot = rr_sub(thetadot[i], thetadot_d[i]);
        tau[i] = rr_sub(g_theta[i], rr_dot2(pd->g.Kp[i], e, pd->g.Kd[i], edot)); /* (5) */
    }
}
