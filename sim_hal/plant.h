/*
 * plant.h - the simulated robot: the 9-coordinate constrained dynamics of
 * eqs. (1)-(2) with the DC motors, always in double precision.
 *
 * This is the truth the controller is tested against. It shares no code with
 * the firmware (its own parameters, constraints, Jacobians, solves and inverse
 * kinematics), so that a bug on one side cannot cancel out on the other.
 * The derivation of M_s and the velocity terms is in sim_hal/DYNAMICS.md.
 *
 * State: q (9), qdot (9) in the project's coordinate order
 * [theta1..3, beta1..3 (relative), xC, yC, phi], the armature currents (3, used
 * only when inductance La > 0), and two energy integrals (input work and
 * dissipated work) integrated with the motion by the same RK4.
 */
#ifndef RRR_PLANT_H
#define RRR_PLANT_H

#define PLANT_NQ 9
#define PLANT_NC 6
#define PLANT_NX (2 * PLANT_NQ + 3 + 2)

typedef struct {
    double O[3][2];        /* base joints [m] */
    double l1[3], l2[3];   /* link lengths, per leg [m] */
    double b;              /* platform circumradius [m] */
    double alpha[3];       /* platform joint directions [rad] */
    double m1[3], J1[3], m2[3], J2[3]; /* links, per leg: masses [kg], inertias about the centres [kg m^2] */
    double m3, J3;         /* the platform */
    double g;              /* gravity along -y of the robot plane [m/s^2] (0: horizontal) */
    double r[3], Jm[3], Km[3], Ke[3], Ra[3]; /* gearbox and DC motor, per leg */
    double La;             /* armature inductance [H]; 0 = off (the paper has none) */
    double friction;       /* viscous friction on the six revolute joints [N m s/rad]; 0 = off */
    int motor_damping;     /* 1: back-emf damping on (the paper); 0: off (for energy tests) */
    double baumgarte_alpha, baumgarte_beta; /* constraint stabilisation [1/s] */
} plant_params_t;

typedef struct {
    plant_params_t p;
    double x[PLANT_NX];    /* q, qdot, currents, W_in, W_diss */
    double t;              /* simulated time [s] */
    double u[3];           /* applied motor voltages, held between calls [V] */
    int motor_open[3];     /* 1: the motor's leads are disconnected (no torque, no damping) */
    double alpha_c[3], alpha_s[3]; /* cos, sin of p.alpha, cached by plant_init */
} plant_t;

/* The paper's robot (Section 4.1), damping on, no inductance, no friction. */
void plant_params_paper(plant_params_t *p);

/*
 * Inverse kinematics in assembly mode Delta_s(-1,-1,-1): pose -> q.
 * Returns 0, or -1 when a leg cannot reach the pose.
 */
int plant_ik(const plant_params_t *p, const double x[3], double q[PLANT_NQ]);

/*
 * A velocity consistent with the constraints: given q and thetadot, fills qdot
 * (thetadot and the dependent velocities). Returns 0, or -1 if Phi_y is singular.
 */
int plant_consistent_velocity(const plant_params_t *p, const double q[PLANT_NQ],
                              const double thetadot[3], double qdot[PLANT_NQ]);

/* Start at (q, qdot) at t = 0 with zero voltages. Returns 0, or -1 for bad parameters. */
int plant_init(plant_t *pl, const plant_params_t *p, const double q[PLANT_NQ],
               const double qdot[PLANT_NQ]);

/* Advance by one RK4 step of h seconds with the held voltages. Returns 0, or -1
 * when the constrained system became singular or the state non-finite. */
int plant_step(plant_t *pl, double h);

/* Accelerations (and multipliers, if lambda is not NULL) at a state. Returns 0 or -1. */
int plant_accel(const plant_params_t *p, const double q[PLANT_NQ], const double qdot[PLANT_NQ],
                const double u[3], const double cur[3], const int open[3],
                double qddot[PLANT_NQ], double lambda[PLANT_NC]);

/* Constraint residuals phi(q) and Phi_q qdot. */
void plant_constraints(const plant_params_t *p, const double q[PLANT_NQ],
                       const double qdot[PLANT_NQ], double phi[PLANT_NC], double phidot[PLANT_NC]);

/* Mass matrix M_s(q) (9x9, row-major) including the rotors' r^2 Jm. */
void plant_mass_matrix(const plant_params_t *p, const double q[PLANT_NQ], double M[PLANT_NQ * PLANT_NQ]);

/* Kinetic energy 1/2 qdot^T M_s qdot plus potential energy [J]. */
double plant_energy(const plant_params_t *p, const double q[PLANT_NQ], const double qdot[PLANT_NQ]);

/* Kinetic energy summed body by body from the bodies' centre velocities (an
 * independent check on M_s): sum 1/2 (m v^2 + J omega^2) + rotors. */
double plant_energy_bodies(const plant_params_t *p, const double q[PLANT_NQ], const double qdot[PLANT_NQ]);

/* Accessors. */
static inline const double *plant_q(const plant_t *pl) { return pl->x; }
static inline const double *plant_qdot(const plant_t *pl) { return pl->x + PLANT_NQ; }
static inline double plant_work_in(const plant_t *pl) { return pl->x[2 * PLANT_NQ + 3]; }
static inline double plant_work_diss(const plant_t *pl) { return pl->x[2 * PLANT_NQ + 4]; }

#endif
