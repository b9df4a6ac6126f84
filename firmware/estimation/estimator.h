/*
 * estimator.h - the kinematic estimator, eq. (23):
 *   yhat_dot = -Phi_y^-1(theta, yhat) [Phi_theta(theta, yhat) thetadot + K phi(theta, yhat)]
 * with K diagonal and positive (one gain per constraint row), integrated at the tick.
 *
 * Discretisations (rrr_est_method_t):
 *  - EULER: the paper's forward Euler, yhat_{k+1} = yhat_k + h yhat_dot_k. The
 *    constraint error decays like (1 - K h)^k; it needs 0 < K h < 2.
 *  - NEWTON: at each tick a Newton correction on phi(theta_k, .) with gain
 *    min(K h, 1), then the same prediction; with K h = 1 the correction is a
 *    Newton projection onto the constraint manifold (quadratic convergence),
 *    and the law at tick k already uses theta_k's own estimate.
 *  - FROZEN: yhat held at its initial value (no estimator), for comparison.
 *
 * Per tick: rrr_est_update() evaluates at (theta_k, yhat) and leaves in est->ev
 * the factorisation every other solve of the tick shares; rrr_est_advance()
 * then integrates to the next tick.
 */
#ifndef RRR_ESTIMATOR_H
#define RRR_ESTIMATOR_H

#include "robot/kinematics.h"

typedef enum { RRR_EST_EULER = 0, RRR_EST_NEWTON = 1, RRR_EST_FROZEN = 2 } rrr_est_method_t;

typedef struct {
    real_t K[RRR_NY]; /* eq. (21) gains [1/s], > 0 */
    rrr_est_method_t method;
} rrr_est_config_t;

typedef struct {
    rrr_est_config_t cfg;
    real_t yhat[RRR_NY];     /* the estimate this tick uses (beta, x) */
    real_t yhat_dot[RRR_NY]; /* its rate, eq. (23) */
    real_t ydot_kin[RRR_NY]; /* the part of it the measured thetadot implies on the constraint,
                                -Phi_y^-1 Phi_theta thetadot: the robot's own velocity at yhat,
                                without the feedback's correction (what the dynamics use) */
    real_t phi[RRR_NY];      /* phi(theta, yhat) at yhat [m] */
    real_t residual;         /* |phi|_inf [m] */
    rrr_kin_eval_t ev;       /* kinematics at (theta, yhat) */
} rrr_est_t;

/* Validate cfg (K finite and > 0, known method; K h < 2 is checked by
 * rrr_est_check_rate) and start from yhat0. */
rrr_err_t rrr_est_init(rrr_est_t *est, const rrr_est_config_t *cfg, const real_t yhat0[RRR_NY]);

/* Whether the discretisation is stable at tick period h: 0 < K h < 2 (Euler). */
rrr_err_t rrr_est_check_rate(const rrr_est_config_t *cfg, real_t h);

/* The least of the gains K: the rate at which the slowest coordinate of the estimate follows. */
real_t rrr_est_kmin(const real_t K[RRR_NY]);

/* Evaluate at (theta, yhat) with measured thetadot. Errors: RRR_E_SINGULAR,
 * RRR_E_NEAR_SINGULAR (Phi_y), RRR_E_NONFINITE. */
rrr_err_t rrr_est_update(rrr_est_t *est, const rrr_model_t *m, const real_t theta[RRR_NLEG],
                         const real_t thetadot[RRR_NLEG], real_t h);

/* Integrate to the next tick: yhat += h yhat_dot (nothing for FROZEN). */
void rrr_est_advance(rrr_est_t *est, real_t h);

#endif
