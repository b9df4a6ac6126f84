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

#include <stdint.h>

#include "num/real.h"

#define RRR_NLEG 3 /* legs, active joints, platform coordinates */
#define RRR_NY 6   /* dependent coordinates y = [beta, x] */
#define RRR_NQ 9   /* all coordinates q */

typedef struct {
    /* geometry; the legs' values per leg (manufacturing makes them differ) */
    real_t O[RRR_NLEG][2];  /* base joints O_i [m] */
    real_t l1[RRR_NLEG];    /* link lengths O_iA_i [m] */
    real_t l2[RRR_NLEG];    /*   and A_iB_i [m] */
    real_t b;               /* platform circumradius a/sqrt(3) [m] */
    real_t alpha[RRR_NLEG]; /* platform joint directions alpha_i [rad] */
    real_t cos_alpha[RRR_NLEG], sin_alpha[RRR_NLEG];
    /* inertia (centres of mass at the links' midpoints) */
    real_t m1[RRR_NLEG], J1[RRR_NLEG]; /* link 1: mass [kg], inertia about its centre [kg m^2] */
    real_t m2[RRR_NLEG], J2[RRR_NLEG]; /* link 2 */
    real_t m3, J3;                     /* platform */
    real_t g;                          /* gravity along -y of the robot plane [m/s^2]; 0 when horizontal */
    /* drive: DC motor through a gearbox, per active joint */
    real_t r[RRR_NLEG];  /* gear ratio */
    real_t Jm[RRR_NLEG]; /* rotor inertia [kg m^2] */
    real_t Km[RRR_NLEG]; /* torque constant [N m/A] */
    real_t Ke[RRR_NLEG]; /* back-emf constant [V s/rad] */
    real_t Ra[RRR_NLEG]; /* armature resistance [ohm] */
    /* Coulomb friction at each active joint: the bound F_c [N m] of a torque that opposes the
     * joint's motion (anything in [-F_c, F_c] at rest); the robot file's friction.coulomb, 0 by
     * default (the paper's). The control laws do not compensate it; the drive observer allows for
     * it (drive_observer.h). */
    real_t coulomb[RRR_NLEG];
    /* singularity thresholds (see kinematics.h for the measures) */
    real_t sing_min_phiy; /* smallest acceptable Phi_y measure */
    real_t sing_min_ik;   /* smallest acceptable |sin beta_i| */
    int det_sign;         /* the working mode: the sign of det A (+1 or -1) */
    /* Derived from the values above, so that the tick multiplies instead of dividing (a
     * division is an int64 division in software on a Cortex-M3) and does not recompute
     * constants: rrr_model_derive fills them; a test checks the paper's against it. Per leg. */
    struct {
        real_t inv_l2[RRR_NLEG]; /* 1 / l2 (velocity level: the position level divides, rounded once) */
        real_t bs[RRR_NLEG];     /* B_s = r Km / Ra */
        real_t ds[RRR_NLEG];     /* D_s = r^2 Km Ke / Ra */
        real_t m_tt0[RRR_NLEG];  /* leg mass block (rrr_dyn_leg_mass): m_tt = m_tt0 + h0 cos beta, */
        real_t k2[RRR_NLEG];     /*   m_tb = k2 + h0 cos beta / 2, m_bb = k2 */
        real_t h0[RRR_NLEG];     /*   h0 = m2 l1 l2 */
    } d;
    /* where the values came from: the description file's name and a hash of its bytes
     * (FNV-1a, 32 bit), reported in the telemetry's run information */
    const char *source;
    uint32_t source_hash;
} rrr_model_t;

/* The paper's robot: L = 1.2 m, a = 0.2 m, Section 4.1 parameters. */
extern const rrr_model_t rrr_model_paper;

/* The robot an image was built for, generated from its description file at build time
 * (apps/robot_gen.c; make cross ROBOT=FILE, robots/paper.yaml by default): the model (its
 * source and hash say which file), the encoders' counts per joint turn and the supply [V]. */
extern const rrr_model_t rrr_model_built;
extern const int32_t rrr_built_counts_per_rev;
extern const real_t rrr_built_supply;

/* Fill m->d from the other fields (a robot built at run time; the paper's is a constant). */
void rrr_model_derive(rrr_model_t *m);

/* Joint i's drive coefficients:
 *   torque = B_s u - D_s thetadot with B_s = r Km / Ra, D_s = r^2 Km Ke / Ra. */
/* Joint i's least inertia [kg m^2]: the rotor's reflected r^2 Jm and link 1's about the joint,
 * J1 + m1 (l1 / 2)^2 (the passive link and the platform only add to it, at any pose). */
real_t rrr_model_joint_inertia_min(const rrr_model_t *m, int i);

static inline real_t rrr_model_bs(const rrr_model_t *m, int i) { return m->d.bs[i]; }
static inline real_t rrr_model_ds(const rrr_model_t *m, int i) { return m->d.ds[i]; }

#endif /* RRR_MODEL_H */
