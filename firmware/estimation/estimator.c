/* estimator.c - the kinematic estimator of the passive joints and the pose, eq. (23) (estimator.h). */
#include "estimation/estimator.h"

RRR_COLD rrr_err_t rrr_est_init(rrr_est_t *est, const rrr_est_config_t *cfg, const real_t yhat0[RRR_NY])
{
    if (cfg->method != RRR_EST_EULER && cfg->method != RRR_EST_NEWTON && cfg->method != RRR_EST_FROZEN)
        return RRR_E_CONFIG;
    for (int k = 0; k < RRR_NY; k++) {
        if (!rr_isfinite(cfg->K[k]) || !rr_isfinite(yhat0[k]))
            return RRR_E_NONFINITE;
        if (!(cfg->K[k] > RR(0.0)))
            return RRR_E_GAINS;
    }
    est->cfg = *cfg;
    est->ev = (rrr_kin_eval_t){0}; /* until the first update evaluates it: no indeterminate value */
    for (int k = 0; k < RRR_NY; k++) {
        est->yhat[k] = yhat0[k];
        est->yhat_dot[k] = est->ydot_kin[k] = RR(0.0);
        est->phi[k] = RR(0.0);
    }
    est->residual = RR(0.0);
    return RRR_OK;
}

RRR_COLD real_t rrr_est_kmin(const real_t K[RRR_NY])
{
    real_t kmin = K[0];
    for (int k = 1; k < RRR_NY; k++)
        kmin = rr_min(kmin, K[k]);
    return kmin;
}

RRR_COLD rrr_err_t rrr_est_check_rate(const rrr_est_config_t *cfg, real_t h)
{
    for (int k = 0; k < RRR_NY; k++) {
        const real_t Kh = rr_mul(cfg->K[k], h);
        if (!(rr_isfinite(Kh) && Kh < RR(2.0)))
            return RRR_E_GAINS;
    }
    return RRR_OK;
}

/* yhat_dot = -Phi_y^-1 (Phi_theta thetadot + K phi)   (23), in its two parts: the motion the
 * measured thetadot implies on the constraint, ydot_kin = -Phi_y^-1 Phi_theta thetadot, and the
 * feedback's correction -Phi_y^-1 K phi, which moves the estimate, not the robot */
static void rate(rrr_est_t *est, const rrr_model_t *m, const real_t thetadot[RRR_NLEG], int feedback)
{
    real_t rhs[RRR_NY], corr[RRR_NY];
    rrr_kin_phi_theta_mul(m, &est->ev, thetadot, rhs);
    rrr_kin_solve_y(m, &est->ev, rhs, est->ydot_kin);
    for (int k = 0; k < RRR_NY; k++)
        rhs[k] = feedback ? rr_mul(est->cfg.K[k], est->phi[k]) : RR(0.0);
    rrr_kin_solve_y(m, &est->ev, rhs, corr);
    for (int k = 0; k < RRR_NY; k++) {
        est->ydot_kin[k] = rr_neg(est->ydot_kin[k]);
        est->yhat_dot[k] = rr_sub(est->ydot_kin[k], corr[k]);
    }
}

static rrr_err_t evaluate(rrr_est_t *est, const rrr_model_t *m, const real_t theta[RRR_NLEG])
{
    rrr_err_t err = rrr_kin_eval(m, theta, est->yhat, &est->ev);
    if (err != RRR_OK)
        return err;
    rrr_kin_phi_ev(m, &est->ev, est->yhat + 3, est->phi);
    est->residual = rrr_la_norm_inf(est->phi, RRR_NY);
    return rr_isfinite(est->residual) ? RRR_OK : RRR_E_NONFINITE;
}

rrr_err_t rrr_est_update(rrr_est_t *est, const rrr_model_t *m, const real_t theta[RRR_NLEG],
                         const real_t thetadot[RRR_NLEG], real_t h)
{
    rrr_err_t err = evaluate(est, m, theta);
    if (err != RRR_OK)
        return err;
    if (est->cfg.method == RRR_EST_NEWTON) {
        /* damped Newton step on phi(theta_k, .) = 0 with gain min(K h, 1) */
        real_t rhs[RRR_NY], dy[RRR_NY];
        for (int k = 0; k < RRR_NY; k++)
            rhs[k] = rr_mul(rr_min(rr_mul(est->cfg.K[k], h), RR(1.0)), est->phi[k]);
        rrr_kin_solve_y(m, &est->ev, rhs, dy);
        for (int k = 0; k < RRR_NY; k++)
            est->yhat[k] = rr_sub(est->yhat[k], dy[k]);
        err = evaluate(est, m, theta);
        if (err != RRR_OK)
            return err;
    }
    rate(est, m, thetadot, est->cfg.method != RRR_EST_FROZEN);
    for (int k = 0; k < RRR_NY; k++)
        if (!rr_isfinite(est->yhat_dot[k]) || !rr_isfinite(est->ydot_kin[k]))
            return RRR_E_NONFINITE;
    return RRR_OK;
}

void rrr_est_advance(rrr_est_t *est, real_t h)
{
    if (est->cfg.method == RRR_EST_FROZEN)
        return;
    for (int k = 0; k < RRR_NY; k++)
        est->yhat[k] = rr_add(est->yhat[k], rr_mul(h, est->yhat_dot[k]));
}
