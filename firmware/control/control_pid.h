/*
 * control_pid.h - computed-torque PID, eqs. (8)-(9):
 *   u = (R^T B_s)^-1 [M_theta v + C_theta thetadot + b_theta],   b_theta = D_theta thetadot + g_theta
 *   v = thetaddot_d - K_D edot - K_P e - K_I int e dt.
 * The closed loop is e''' + K_D e'' + K_P e' + K_I e = 0 per joint (the paper's
 * (14)-(15) drop a derivative), so the Hurwitz conditions (17) apply:
 *   K_D > 0, K_P > 0, K_I > 0, K_D K_P > K_I.
 * Anti-windup: the integral of a joint is held while its voltage is limited.
 */
#ifndef RRR_CONTROL_PID_H
#define RRR_CONTROL_PID_H

#include "robot/dynamics.h"

typedef struct {
    real_t Kp[RRR_NLEG]; /* [1/s^2] */
    real_t Ki[RRR_NLEG]; /* [1/s^3] */
    real_t Kd[RRR_NLEG]; /* [1/s]   */
} rrr_pid_gains_t;

typedef struct {
    rrr_pid_gains_t g;
    real_t integral[RRR_NLEG]; /* int e dt [rad s] */
    real_t e[RRR_NLEG];        /* this tick's error, integrated by rrr_pid_integrate */
} rrr_pid_t;

/* (17), finite numbers: RRR_E_GAINS / RRR_E_NONFINITE. */
rrr_err_t rrr_pid_check(const rrr_pid_gains_t *g);

/* Set the gains (the integral is kept); on error the previous gains stay. */
rrr_err_t rrr_pid_set_gains(rrr_pid_t *c, const rrr_pid_gains_t *g);

void rrr_pid_reset(rrr_pid_t *c);

/* tau from (8)-(9) at the estimate: d the reduced model's terms at (theta, yhat) moving with
 * (thetadot, the estimator's ydot), rrr_dyn_terms. */
void rrr_pid_update(rrr_pid_t *c, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                    const real_t thetadot[RRR_NLEG], const real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG],
                    const real_t thetaddot_d[RRR_NLEG], real_t tau[RRR_NLEG]);

/* After the voltage limits: integrate e over h, except on joints whose voltage
 * was limited (limited[i] != 0). Returns 1 when any joint was held. */
int rrr_pid_integrate(rrr_pid_t *c, real_t h, const int limited[RRR_NLEG]);

#endif
