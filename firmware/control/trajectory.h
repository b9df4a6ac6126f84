/*
 * trajectory.h - desired platform motion x_d(t) and its joint-space image.
 *
 * Kinds: HOLD a pose (the paper's PD case: a step to x_d), a MINJERK move
 * between two poses over T seconds (then holding the end pose), a CIRCLE
 *   x_d(t) = (cx + R cos(w t + phase), cy + R sin(w t + phase), phi),
 * and EXCITE, a persistently exciting motion for identification: from rest at x1, each
 * coordinate a sum of three harmonics of w, none shared between coordinates,
 *   x_d,j(t) = x1_j + (a_j / 3) sum_k (1 - cos(n_jk w t)),  n = {1 4 7}, {2 5 8}, {3 6 9},
 * a = (R, R, phi): the platform stays within [x1, x1 + 2a] and the motion repeats every 2 pi / w.
 * Each yields x_d, xdot_d, xddot_d; inverse kinematics gives theta_d,
 * thetadot_d, thetaddot_d. rrr_traj_set samples the whole path and refuses
 * it (the robot never starts) when any sample is unreachable or near a
 * singularity.
 */
#ifndef RRR_TRAJECTORY_H
#define RRR_TRAJECTORY_H

#include "robot/dynamics.h"

typedef enum { RRR_TRAJ_HOLD = 0, RRR_TRAJ_MINJERK = 1, RRR_TRAJ_CIRCLE = 2, RRR_TRAJ_EXCITE = 3 } rrr_traj_kind_t;

typedef struct {
    rrr_traj_kind_t kind;
    real_t x0[RRR_NLEG]; /* MINJERK start pose */
    real_t x1[RRR_NLEG]; /* HOLD pose, MINJERK end pose, EXCITE start pose */
    real_t T;            /* MINJERK duration [s] */
    real_t centre[2];    /* CIRCLE centre [m] */
    real_t radius;       /* [m]; EXCITE: the position amplitude a */
    real_t omega;        /* [rad/s], sign sets the direction (> 0 counter-clockwise); EXCITE: w > 0 */
    real_t phase;        /* [rad] */
    real_t phi;          /* the platform's constant orientation on the circle [rad]; EXCITE: its amplitude */
} rrr_traj_spec_t;

typedef struct {
    rrr_traj_spec_t spec;
    rrr_ik_t hold; /* HOLD: the joint targets, computed once */
} rrr_traj_t;

/* Validate and sample spec; on error traj is unchanged. */
rrr_err_t rrr_traj_set(rrr_traj_t *traj, const rrr_model_t *m, const rrr_traj_spec_t *spec);

/* What the drive can do along a path (rrr_traj_check_drive). */
typedef struct {
    real_t speed_max; /* the fastest a joint may be asked to turn [rad/s] */
    real_t u_max;     /* the most voltage the motion may ask of a motor [V] */
    int has_range;    /* 1: every joint angle of the path within [lo, hi] (the soft joint limits: a
                         referenced robot's end stops, less a margin) */
    real_t lo[RRR_NLEG], hi[RRR_NLEG];
} rrr_drive_limits_t;

/* A MINJERK, CIRCLE or EXCITE path against the drive: at 64 points along it (a period)
 * the joint speeds of its inverse kinematics within speed_max and the voltages its inverse
 * dynamics needs, (M_theta thetaddot_d + C_theta thetadot_d + D_theta thetadot_d + g) / B_s, within
 * u_max, and with has_range every joint angle within [lo, hi] (a HOLD: its pose's). RRR_OK,
 * RRR_E_DRIVE or RRR_E_JOINT_LIMIT with *t_fail the path time [s] of the first point that fails
 * (the kinematic error of a point is returned as is). */
rrr_err_t rrr_traj_check_drive(const rrr_traj_t *traj, const rrr_model_t *m, const rrr_drive_limits_t *lim,
                               real_t *t_fail);

/* A step to hold x1 from the robot at (theta0, y0): the joints will go to the target's IK
 * roughly along the straight joint path; the platform must arrive at x1 on that path, not on
 * another solution of the same joint angles. RRR_OK, RRR_E_BRANCH (it would end elsewhere:
 * make it a timed move), or the kinematic error met on the way. theta1: the target's joint
 * angles (its IK), which the step's joint errors are judged by (runtime_command.c). */
rrr_err_t rrr_traj_check_step(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t y0[RRR_NY],
                              const real_t x1[RRR_NLEG], real_t theta1[RRR_NLEG]);

/* The pose and its derivatives at time t (no kinematics). */
void rrr_traj_pose(const rrr_traj_spec_t *spec, real_t t, real_t x[RRR_NLEG], real_t xd[RRR_NLEG],
                   real_t xdd[RRR_NLEG]);

/* x_d(t) and the joint targets at time t. */
rrr_err_t rrr_traj_sample(const rrr_traj_t *traj, const rrr_model_t *m, real_t t, real_t x_d[RRR_NLEG],
                          rrr_ik_t *target);

#endif
