/*
 * kinematics.h - constraints, Jacobians, inverse and forward kinematics.
 *
 * Constraints phi(q) = 0, six rows in the paper's order (Section 4.1), for
 * each leg i: [x; y] of O_i + l1 e(theta_i) + l2 e(theta_i + beta_i)
 * minus [xC; yC] + b e(phi + alpha_i), with e(a) = (cos a, sin a).
 *
 * Structure used everywhere in the tick: leg i's beta_i appears only in rows
 * 2i and 2i+1. With psi_i = theta_i + beta_i, t_i = (-sin psi_i, cos psi_i) and
 * n_i = (cos psi_i, sin psi_i), projecting leg i's two rows on n_i removes
 * beta_i and leaves one row of a 3x3 platform matrix
 *     A_i = n_i^T P_i = [-cos psi_i, -sin psi_i, b sin(phi + alpha_i - psi_i)],
 * where P_i is leg i's block of Phi_y in the x columns. Every solve with
 * Phi_y or Phi_y^T in a tick is one solve with A or A^T (factored once)
 * plus a scalar per leg. det Phi_y = 0 exactly when det A = 0.
 */
#ifndef RRR_KINEMATICS_H
#define RRR_KINEMATICS_H

#include "num/linalg.h"
#include "robot/model.h"
#include "num/rrr_error.h"

/* Everything a tick needs about one configuration (theta, y), computed once. */
typedef struct {
    real_t st[RRR_NLEG], ct[RRR_NLEG]; /* sin, cos theta_i */
    real_t sp[RRR_NLEG], cp[RRR_NLEG]; /* sin, cos psi_i = theta_i + beta_i */
    real_t sb[RRR_NLEG], cb[RRR_NLEG]; /* sin, cos beta_i */
    real_t sa[RRR_NLEG], ca[RRR_NLEG]; /* sin, cos (phi + alpha_i) */
    real_t A[9];                       /* the 3x3 platform matrix, row-major */
    real_t Ainv[9];                    /* its inverse (adjugate / det): every solve of the tick */
    real_t det;                        /* det A; |det Phi_y| = l2^3 |det A| */
    real_t sing_phiy;                  /* Phi_y measure in [0, 1], see rrr_kin_eval */
    real_t sing_ik;                    /* min_i |sin beta_i| */
} rrr_kin_eval_t;

/*
 * Evaluate trigonometry and invert A at (theta, y). The Phi_y singularity
 * measure is |det A'| / prod_i |A'_i| with A' = A whose third column is divided
 * by b (1 when the legs' lines are orthogonal in the reduced sense, 0 at a
 * singularity). Returns RRR_E_SINGULAR when det A is zero or not finite and
 * RRR_E_NEAR_SINGULAR when the measure is below m->sing_min_phiy (ev is
 * still filled and usable in that case).
 */
rrr_err_t rrr_kin_eval(const rrr_model_t *m, const real_t theta[RRR_NLEG], const real_t y[RRR_NY], rrr_kin_eval_t *ev);

/* phi(q) (6 rows) from an evaluation; x = (xC, yC, phi) is y + 3. */
void rrr_kin_phi_ev(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t x[RRR_NLEG], real_t phi[RRR_NY]);

/* phi(q) directly from q = [theta, beta, x]. */
void rrr_kin_phi(const rrr_model_t *m, const real_t q[RRR_NQ], real_t phi[RRR_NY]);

/* Dense analytic Jacobians: Phi_theta 6x3 and Phi_y 6x6, row-major. */
void rrr_kin_jacobians(const rrr_model_t *m, const real_t q[RRR_NQ], real_t Phi_theta[RRR_NY * RRR_NLEG],
                       real_t Phi_y[RRR_NY * RRR_NY]);

/* out = Phi_theta v (6) and out = Phi_theta^T z (3), structured. */
void rrr_kin_phi_theta_mul(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t v[RRR_NLEG],
                           real_t out[RRR_NY]);
void rrr_kin_phi_theta_t_mul(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t z[RRR_NY],
                             real_t out[RRR_NLEG]);

/* Solve Phi_y z = r and Phi_y^T z = w, structured (one 3x3 solve each). */
void rrr_kin_solve_y(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t r[RRR_NY], real_t z[RRR_NY]);
void rrr_kin_solve_y_t(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t w[RRR_NY], real_t z[RRR_NY]);

/* gamma = (d/dt Phi_q) qdot (6), from thetadot and ydot, so that
 * Phi_theta thetaddot + Phi_y yddot + gamma = 0 along any motion. */
void rrr_kin_gamma(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                   const real_t ydot[RRR_NY], real_t gamma[RRR_NY]);

/* Joint-space targets from a platform pose and its derivatives. */
typedef struct {
    real_t theta[RRR_NLEG], thetadot[RRR_NLEG], thetaddot[RRR_NLEG];
    real_t beta[RRR_NLEG], betadot[RRR_NLEG];
} rrr_ik_t;

/* The robot's own branch at ev: RRR_E_ASSEMBLY when some sin(beta_i) >= 0 (another assembly
 * mode than Delta_s(-1,-1,-1)), RRR_E_BRANCH when det A does not have the model's det_sign
 * (the other working mode, beyond a type-II singularity), else RRR_OK. */
rrr_err_t rrr_kin_mode(const rrr_model_t *m, const rrr_kin_eval_t *ev);

/*
 * Inverse kinematics in assembly mode Delta_s(-1,-1,-1), closed form:
 * x -> (theta, beta), and with xdot, xddot (either may be NULL for zero) the
 * velocity and acceleration levels. RRR_E_UNREACHABLE when a leg cannot reach,
 * RRR_E_NEAR_SINGULAR when |sin beta_i| < m->sing_min_ik or the Phi_y measure
 * is below m->sing_min_phiy, RRR_E_BRANCH when the pose is in the other working mode
 * (rrr_kin_mode), RRR_E_NONFINITE for NaN/inf input.
 */
rrr_err_t rrr_kin_ik(const rrr_model_t *m, const real_t x[RRR_NLEG], const real_t xdot[RRR_NLEG],
                     const real_t xddot[RRR_NLEG], rrr_ik_t *out);

/* The same for the tick's trajectory stage: the active joints' targets and betadot, without
 * beta's three arctangents (out->beta is left as it was: nothing in the tick reads it). */
rrr_err_t rrr_kin_ik_joints(const rrr_model_t *m, const real_t x[RRR_NLEG], const real_t xdot[RRR_NLEG],
                            const real_t xddot[RRR_NLEG], rrr_ik_t *out);

/*
 * Forward kinematics: theta -> y = (beta, x) by Newton from the guess y (in
 * place). Converged when |phi|_inf <= tol within max_iter iterations; then
 * the assembly and working modes are checked (rrr_kin_mode: RRR_E_ASSEMBLY, RRR_E_BRANCH).
 */
rrr_err_t rrr_kin_fk(const rrr_model_t *m, const real_t theta[RRR_NLEG], real_t y[RRR_NY], real_t tol, int max_iter);

/*
 * Where the mechanism goes when the joints move along the straight (wrapped) path from
 * theta0 to theta1: forward kinematics continued from y (in place, the start) in steps of at
 * most 0.05 rad of joint motion (at most n steps), each a tangent predictor and Newton's corrector, halved
 * where the two disagree or the platform would move more than 0.1 m or rad (a fold of the branch:
 * kinematics_fk.c). On return y is the platform's pose at theta1 on
 * the branch the motion stays on (which need not be the one a target's IK chose).
 * RRR_E_NONFINITE for a NaN or infinite joint angle, RRR_E_ARG for n < 1 or an angle too large
 * to wrap, else what the forward kinematics returns; y is unchanged on the first two.
 */
rrr_err_t rrr_kin_follow(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t theta1[RRR_NLEG],
                         real_t y[RRR_NY], int n);
/* The same with the singularity measure held at sing_min or above (rather than the model's
 * sing_min_phiy) at every step: homing's path check asks a wider margin (homing_path.h). */
rrr_err_t rrr_kin_follow_clear(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t theta1[RRR_NLEG],
                               real_t y[RRR_NY], int n, real_t sing_min);

/* The elbows A_i = O_i + l1 e(theta_i) [m], for rrr_kin_fk_residual. */
void rrr_kin_elbows(const rrr_model_t *m, const real_t theta[RRR_NLEG], real_t elbow[RRR_NLEG][2]);

/*
 * Every solution of the forward kinematics, one orientation at a time: with the elbows A_i fixed
 * by theta (rrr_kin_elbows), a platform at orientation phi has its centre on legs 1's and 2's
 * circles of radius l2 about A_i - b e(phi + alpha_i). Each of their intersections (branch -1 or
 * +1) leaves leg 3 the residual f = |B_3 - A_3|^2 - l2^2 [m^2], and the zeros of f over phi in
 * [-pi, pi) on the two branches (which join where the circles touch) are the mechanism's
 * assemblies. Returns 0 where the circles do not meet, else 1 with f and, unless y is NULL,
 * y = (beta, x) there (a guess for rrr_kin_fk).
 */
int rrr_kin_fk_residual(const rrr_model_t *m, const real_t theta[RRR_NLEG], const real_t elbow[RRR_NLEG][2], real_t phi,
                        int branch, real_t *f, real_t y[RRR_NY]);

#endif /* RRR_KINEMATICS_H */
