/*
 * homing_path.h - where the robot was when homing began, and whether homing's own motion could
 * have taken it into another assembly (homing.h, step 4; docs/homing.md, "The path check").
 *
 * Homing drives the joints from an unknown start to the home corner. If that path crosses a
 * singularity, the real robot may come out on another solution of the same joint angles than
 * the one the corner's forward kinematics takes: the estimate is then wrong by centimetres and
 * no reading tells (the encoders see only the joints). Once the references are known the start
 * is too: the joint angles where step 2 began are those readings plus the offsets. So homing
 * keeps the readings along its path (a trace: a sample each time a joint moved
 * RRR_HOMING_TRACE_STEP; when its RRR_HOMING_TRACE are full, the sample nearest the chord of its
 * neighbours goes, a straight run's before a corner's, so that the path's corners stay where
 * they were met, within a sample) and, over the ticks after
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

#define RRR_HOMING_TRACE 64             /* readings kept along homing's path */
#define RRR_HOMING_TRACE_STEP RR(2e-3)  /* [rad] a reading each time a joint moved this far */
#define RRR_HOMING_SWEEP 720            /* orientations the start's forward kinematics samples */
#define RRR_HOMING_SWEEP_TICK 24        /* of which one tick samples at most */
#define RRR_HOMING_FOLLOW_STEPS 16      /* and in at most this many steps */
#define RRR_HOMING_FOLLOW_TICK RR(0.02) /* [rad] the path a tick follows at most (one step of rrr_kin_follow) */
#define RRR_HOMING_STARTS 4             /* solutions at the start in the working mode: more are refused */
/* The singularity measure homing's path keeps (kinematics.h; motions keep the model's 0.05): the
 * motions' margin and what the trace's sampling may miss of the real path (a corner cut by up to
 * a sample's 2 mrad, where the measure falls by about 25 a radian). With a trace of 0.05 rad and
 * corners found by the velocities, chords that cut corners by up to 6.5 mrad kept 0.066 and
 * 0.078 along paths the plant crossed a singularity on; with this one, every crossing of 201
 * starts anywhere met the motions' 0.05, and the paths the plant took without crossing kept
 * 0.10 (the reader's region, an outside test) and 0.118 (anywhere) at least. The robot file's
 * reader checks homing's path from its region with this margin too (robots/README.md). */
#define RRR_HOMING_SING_MIN RR(0.08)

typedef struct {
    real_t theta[RRR_HOMING_TRACE][RRR_NLEG]; /* the readings, not referenced */
    int n;                                    /* samples kept */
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
    real_t measure;            /* the least singularity measure met along the paths */
} rrr_homing_path_t;

/* Start a trace at readings theta; add a tick's (force: whatever the spacing). */
void rrr_homing_trace_start(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG]);
void rrr_homing_trace_add(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG], int force);

/* Begin the check (the trace ends at the readings of the park, the last sample). */
void rrr_homing_path_start(rrr_homing_path_t *pc);

/* One tick's share of the check: offset the references, y_end where step 4 put the platform.
 * RRR_E__COUNT while it goes on, RRR_OK once every start solution ends at y_end, else
 * RRR_E_HOME_PATH. */
rrr_err_t rrr_homing_path_update(rrr_homing_path_t *pc, const rrr_homing_trace_t *tr, const rrr_model_t *m,
                                 const real_t offset[RRR_NLEG], const real_t y_end[RRR_NY]);

#endif
