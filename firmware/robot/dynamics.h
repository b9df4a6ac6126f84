/*
 * dynamics.h - the robot's dynamics as the control laws need them, in the
 * structured form (derivation: sim_hal/DYNAMICS.md).
 *
 * M_s is block diagonal: one 2x2 block per leg over (theta_i, beta_i) and the
 * platform's diag(m3, m3, J3). The reduced model (4) is never formed densely:
 * with R = [E; -Phi_y^-1 Phi_theta] (eq. 3),
 *   M_theta v + C_theta thetadot = R^T (M_s qddot* + c_s),
 *   qddot* = [v; -Phi_y^-1 (Phi_theta v + gamma)],
 * which is one Phi_y solve and one Phi_y^T solve on the tick's shared
 * factorisation (R^T w = w_theta - Phi_theta^T Phi_y^-T w_y).
 */
#ifndef RRR_DYNAMICS_H
#define RRR_DYNAMICS_H

#include "robot/kinematics.h"

/* Leg i's mass block over (theta_i, beta_i) from cos(beta_i), rotor r^2 Jm included. */
void rrr_dyn_leg_mass(const rrr_model_t *m, int i, real_t cos_beta, real_t *m_tt, real_t *m_tb, real_t *m_bb);

/* Dense M_s(q) (9x9 row-major), for tests and as an oracle. */
void rrr_dyn_mass_matrix(const rrr_model_t *m, const real_t q[RRR_NQ], real_t M[RRR_NQ * RRR_NQ]);

/*
 * Joint torques that produce thetaddot = v at (theta, y) moving with (thetadot, ydot):
 *   tau = M_theta v + C_theta thetadot + D_theta thetadot + g_theta   (eqs. 4, 8)
 * ev must be evaluated at (theta, y). Motor voltages are u = tau / B_s.
 */
void rrr_dyn_inverse(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                     const real_t ydot[RRR_NY], const real_t v[RRR_NLEG], real_t tau[RRR_NLEG]);

/* M_theta = R^T M_s R (3x3 row-major, symmetric positive definite; eq. 4): the columns of R
 * are [e_j; -Phi_y^-1 Phi_theta e_j], three Phi_y solves on the tick's factorisation. */
void rrr_dyn_mass_theta(const rrr_model_t *m, const rrr_kin_eval_t *ev, real_t M[RRR_NLEG * RRR_NLEG]);

/* The reduced model's terms at one state (eq. 4): tau = M_theta v + n, with
 * n = C_theta thetadot + D_theta thetadot + g_theta. Computed once a tick, at the estimate and
 * the sensed rates, and shared by the computed-torque law and the drive residual. */
typedef struct {
    real_t M[RRR_NLEG * RRR_NLEG]; /* M_theta, row-major */
    real_t n[RRR_NLEG];
} rrr_dyn_terms_t;

void rrr_dyn_terms(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                   const real_t ydot[RRR_NY], rrr_dyn_terms_t *d);

/* The terms' n alone at the active joints' velocity v, the dependent velocities those the
 * constraint implies, ydot = -Phi_y^-1 Phi_theta v (the drive observer's terms at its own
 * velocity, which has no sensing lag). */
void rrr_dyn_n_at(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t v[RRR_NLEG], real_t n[RRR_NLEG]);

/* The reduced model of the robot m at one tick's estimate, computed on its first use in the
 * tick and shared by the computed-torque law and the drive residual: valid = 0 at the tick's
 * start. */
typedef struct {
    rrr_dyn_terms_t terms;
    const rrr_model_t *m;
    int valid; /* terms are this tick's */
} rrr_dyn_cache_t;

/* The cache's terms, computed first (rrr_dyn_terms with c->m) when they are not this tick's. */
const rrr_dyn_terms_t *rrr_dyn_cached(rrr_dyn_cache_t *c, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                                      const real_t ydot[RRR_NY]);

/* tau = M_theta v + n (eq. 8's torque for thetaddot = v). */
void rrr_dyn_torque(const rrr_dyn_terms_t *d, const real_t v[RRR_NLEG], real_t tau[RRR_NLEG]);

/* g_theta = R^T g_s (zero, without work, when m->g == 0). */
void rrr_dyn_gravity(const rrr_model_t *m, const rrr_kin_eval_t *ev, real_t g_theta[RRR_NLEG]);

#endif
