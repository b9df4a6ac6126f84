/*
 * homing_path.h - where the robot was when homing began, and whether homing's own motion could
 * have taken it into another assembly (homing.h, step 4; docs/homing.md, "The path check").
 *
 * Homing drives the joints from an unknown start to the home corner. If that path crosses a
 * singularity, the real robot may come out on another solution of the same joint angles than
 * the one the corner's forward kinematics takes: the estimate is then wrong by centimetres and
 * no reading tells (the encoders see only the joints). Once the references are known the start
 * is too: the joint angles where step 2 began are those readings plus the offsets. So homing
 * keeps the readings along its path (a trace, at most RRR_HOMING_TRACE samples, a sample each
 * time a joint moved trace_step or the velocities changed by dv, the spacing doubled when it is
 * full) and, over the ticks after
 * the park, checks:
 *   1. every solution of the forward kinematics at the start (rrr_kin_fk_residual's sweep of
 *      RRR_HOMING_SWEEP orientations, each zero refined by Newton) in the robot's assembly and
 *      working mode; none, one near a singularity, or one Newton cannot settle: refused;
 *   2. each of them continued along the trace (rrr_kin_follow_clear, the working mode and the
 *      singularity measure at RRR_HOMING_SING_MIN held at every step) must end where step 4's
 *      check puts the platform.
 * A start with two solutions in the working mode, a path near a singularity, or a solution that
 * ends on another branch than the corner's: RRR_E_HOME_PATH, the robot stays unreferenced. The
 * premise, stated in the docs: the robot started in its assembly and working mode (no reading can
 * tell which of those solutions it was in; step 1 lists them all and asks that there be one).
 */
#ifndef RRR_HOMING_PATH_H
#define RRR_HOMING_PATH_H

#include "robot/model.h"
#include "num/rrr_error.h"

#define RRR_HOMING_TRACE 48             /* readings kept along homing's path */
#define RRR_HOMING_TRACE_STEP RR(0.05)  /* [rad] their first spacing (doubled whenever full) */
#define RRR_HOMING_SWEEP 720            /* orientations the start's forward kinematics samples */
#define RRR_HOMING_SWEEP_TICK 24        /* of which one tick samples at most */
#define RRR_HOMING_FOLLOW_TICK RR(0.02) /* [rad] the path a tick follows at most (one step of rrr_kin_follow) */
#define RRR_HOMING_STARTS 4             /* solutions at the start in the working mode: more are refused */
/* The singularity measure homing's path keeps (kinematics.h; motions keep the model's 0.05): a
 * plant driven at homing's speeds went through a type-II singularity from quasi-static paths that
 * came within 0.078 of one (its inertia carries the platform across where the chain barely holds
 * it), while every path from the region the robot file's reader checks stays above 0.39 on the
 * paper's robot (tests/test_homing.c, 400 runs). */
#define RRR_HOMING_SING_MIN RR(0.25)

typedef struct {
    real_t theta[RRR_HOMING_TRACE][RRR_NLEG]; /* the readings, not referenced */
    int n;                                    /* samples kept */
    real_t step;                              /* their spacing [rad] */
    real_t v0[RRR_NLEG];                      /* the velocities at the last sample [rad/s] */
    real_t dv;                                /* a change of them by this is a corner [rad/s] */
} rrr_homing_trace_t;

typedef struct {
    int phase;                               /* 0: the sweep, 1: following, 2: done */
    int k;                                   /* the sweep's next orientation */
    int have[2];                             /* the previous orientation met each branch ... */
    real_t fprev[2];                         /* ... with this residual */
    real_t start[RRR_HOMING_STARTS][RRR_NY]; /* the start's solutions in the working mode */
    int nstart;
    int cand, seg;             /* following solution cand along segment seg ... */
    real_t s;                  /* ... from this fraction of it */
    real_t y[RRR_NY];          /* where it is */
    real_t elbow[RRR_NLEG][2]; /* the start's elbows [m] */
} rrr_homing_path_t;

/* Start a trace at readings theta, its corners velocity changes of dv [rad/s]; add the readings
 * and velocities of a tick (force: a sample whatever they are). */
void rrr_homing_trace_start(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG], real_t dv);
void rrr_homing_trace_add(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG], const real_t thetadot[RRR_NLEG],
                          int force);

/* Begin the check (the trace ends at the readings of the park, the last sample). */
void rrr_homing_path_start(rrr_homing_path_t *pc);

/* One tick's share of the check: offset the references, y_end where step 4 put the platform.
 * RRR_E__COUNT while it goes on, RRR_OK once every start solution ends at y_end, else
 * RRR_E_HOME_PATH. */
rrr_err_t rrr_homing_path_update(rrr_homing_path_t *pc, const rrr_homing_trace_t *tr, const rrr_model_t *m,
                                 const real_t offset[RRR_NLEG], const real_t y_end[RRR_NY]);

#endif
