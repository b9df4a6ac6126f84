/* est_update.c - make prove: one fixed-point estimator update, eq. (23) (rrr_est_update, Euler,
 * K = 100 1/s, 1 kHz), for every joint angle within 0.05 rad of the paper's PD start pose and
 * every joint speed up to 20 rad/s (the box the proof issue names), from the start's estimate.
 * Eva must find no run-time error: no overflow, division by zero, invalid shift or
 * uninitialised read, for any value in those intervals. */
#include "__fc_builtin.h"
#include "estimation/estimator.h"
#include "robot/model.h"

/* any value of real_t in [lo, hi]: every Q12.19 step, or every float */
static real_t any_real(double lo, double hi)
{
#if defined(RRR_REAL_FIXED)
    return Frama_C_int_interval(rr_from_double(lo), rr_from_double(hi));
#else
    return Frama_C_float_interval((float)lo, (float)hi);
#endif
}

int main(void)
{
    /* the PD's start pose (0.36, 0.38, 0.2): its joint angles and passive angles (rrr-kin ik) */
    static const double theta0[3] = {2.15256558857251, -2.71070497640101, -0.92120244718271};
    static const double y0[6] = {-2.45028595444, -1.66874568528, -2.08547369937, 0.36, 0.38, 0.2};
    real_t theta[3], thetadot[3], y[6];
    for (int i = 0; i < 3; i++) {
        theta[i] = any_real(theta0[i] - 0.05, theta0[i] + 0.05);
        thetadot[i] = any_real(-20.0, 20.0);
    }
    for (int k = 0; k < 6; k++)
        y[k] = rr_from_double(y0[k]);
    rrr_est_config_t cfg;
    for (int k = 0; k < 6; k++)
        cfg.K[k] = RR(100.0);
    cfg.method = RRR_EST_EULER;
    rrr_est_t est;
    if (rrr_est_init(&est, &cfg, y) != RRR_OK)
        return 1;
    const rrr_err_t err = rrr_est_update(&est, &rrr_model_built, theta, thetadot, RR(0.001));
    if (err == RRR_OK)
        Frama_C_show_each_reached(est.yhat_dot[0]); /* prove.sh: the update was analysed */
    return (int)err;
}
