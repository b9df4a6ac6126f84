/*
 * control_pd.h - PD plus gravity compensation, eq. (5):
 *   u = (R^T B_s)^-1 (-Kp e - Kd edot + g_theta),  e = theta - theta_d.
 * R^T B_s is B_s on the active joints (B_s = r Km / Ra), so the law returns the
 * joint torque tau and the runtime divides by B_s. g_theta = R^T g_s is zero in
 * the horizontal plane; the path is kept for a vertical mounting.
 */
#ifndef RRR_CONTROL_PD_H
#define RRR_CONTROL_PD_H

#include "robot/dynamics.h"

typedef struct {
    real_t Kp[RRR_NLEG]; /* [N m/rad], > 0 */
    real_t Kd[RRR_NLEG]; /* [N m s/rad], > 0 */
} rrr_pd_gains_t;

typedef struct {
    rrr_pd_gains_t g;
} rrr_pd_t;

/* Kp, Kd finite and > 0, else RRR_E_GAINS (RRR_E_NONFINITE for NaN/inf). */
rrr_err_t rrr_pd_check(const rrr_pd_gains_t *g);

/* Set the gains; on error the previous ones stay. */
rrr_err_t rrr_pd_set_gains(rrr_pd_t *pd, const rrr_pd_gains_t *g);

/* tau = -Kp e - Kd edot + g_theta (5) */
void rrr_pd_update(const rrr_pd_t *pd, const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t theta[RRR_NLEG],
                   const real_t thetadot[RRR_NLEG], const real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG],
                   real_t tau[RRR_NLEG]);

#endif
