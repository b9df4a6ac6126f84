/*
 * model.h - the robot's parameters as data (paper, Section 4.1).
 *
 * Coordinates (everywhere in this project):
 *   q = [theta1 theta2 theta3 | beta1 beta2 beta3 | xC yC phi]
 *   theta_i: active joint angle at O_i (absolute, from the base x axis) [rad]
 *   beta_i : passive elbow angle at A_i, RELATIVE to link 1 of leg i     [rad]
 *   (xC, yC): platform centre [m], phi: platform orientation [rad]
 *   y = [beta, x] are the dependent coordinates.
 * Assembly mode Delta_s(-1,-1,-1): sin(beta_i) < 0 on every leg. Working mode: the sign of
 * det Phi_y (of det A, kinematics.h), which changes only through a type-II singularity; the
 * robot is built and run on one side of them (det_sign).
 */
#ifndef RRR_MODEL_H
#define RRR_MODEL_H

#include "real.h"

#define RRR_NLEG 3 /* legs, active joints, platform coordinates */
#define RRR_NY 6   /* dependent coordinates y = [beta, x] */
#define RRR_NQ 9   /* all coordinates q */

typedef struct {
    /* geometry */
    real_t O[RRR_NLEG][2];    /* base joints O_i [m] */
    real_t l1, l2;            /* link lengths O_iA_i, A_iB_i [m] */
    real_t b;                 /* platform circumradius a/sqrt(3) [m] */
    real_t alpha[RRR_NLEG];   /* platform joint directions alpha_i [rad] */
    real_t cos_alpha[RRR_NLEG], sin_alpha[RRR_NLEG];
    /* inertia (centres of mass at the links' midpoints) */
    real_t m1, J1;            /* link 1: mass [kg], inertia about its centre [kg m^2] */
    real_t m2, J2;            /* link 2 */
    real_t m3, J3;            /* platform */
    real_t g;                 /* gravity along -y of the robot plane [m/s^2]; 0 when horizontal */
    /* drive: DC motor through a gearbox, per active joint */
    real_t r;                 /* gear ratio */
    real_t Jm;                /* rotor inertia [kg m^2] */
    real_t Km;                /* torque constant [N m/A] */
    real_t Ke;                /* back-emf constant [V s/rad] */
    real_t Ra;                /* armature resistance [ohm] */
    /* singularity thresholds (see kinematics.h for the measures) */
    real_t sing_min_phiy;     /* smallest acceptable Phi_y measure */
    real_t sing_min_ik;       /* smallest acceptable |sin beta_i| */
    int det_sign;             /* the working mode: the sign of det A (+1 or -1) */
} rrr_model_t;

/* The paper's robot: L = 1.2 m, a = 0.2 m, Section 4.1 parameters. */
extern const rrr_model_t rrr_model_paper;

/* Joint-space drive coefficients (same for every joint):
 *   torque = B_s u - D_s thetadot with B_s = r Km / Ra, D_s = r^2 Km Ke / Ra. */
static inline real_t rrr_model_bs(const rrr_model_t *m) { return rr_div(rr_mul(m->r, m->Km), m->Ra); }
static inline real_t rrr_model_ds(const rrr_model_t *m)
{
    return rr_div(rr_mul(rr_mul(m->r, m->r), rr_mul(m->Km, m->Ke)), m->Ra);
}

#endif /* RRR_MODEL_H */
