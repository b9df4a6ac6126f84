/*
 * laws.h - the control laws behind one table, so that the tick never branches on the law.
 *
 *   "pd"   PD plus gravity compensation in joint space, eq. (5)          (control_pd.h)
 *   "pid"  computed-torque PID on the estimator's model, eqs. (8)-(9)     (control_pid.h)
 *
 * The names are the ones the command line, the commands, LCM, Python and the README use.
 */
#ifndef RRR_LAWS_H
#define RRR_LAWS_H

#include "control/control_pd.h"
#include "control/control_pid.h"
#include "control/trajectory.h"
#include "estimation/estimator.h"
#include "num/rrr_error.h"

typedef enum { RRR_LAW_PD = 0, RRR_LAW_PID = 1 } rrr_law_t; /* "pd", "pid" */
#define RRR_NLAW 2u                                         /* the laws: 0 .. RRR_NLAW - 1, each in laws.c's table */

/* What a law's update reads at a tick: the model, the estimate, the sensed joints and the
 * tick's dynamics (not the runtime's state; the step, h, goes to integrate). */
typedef struct {
    const rrr_model_t *m;
    const rrr_est_t *est;           /* the estimate: its kinematics (ev) and rate (ydot_kin) */
    const real_t *theta, *thetadot; /* the sensed joints [RRR_NLEG] */
    rrr_dyn_cache_t *dyn;           /* the reduced model at the estimate, on its first use in the tick */
} rrr_law_in_t;

/* The laws' own state: each law keeps its own. */
typedef struct {
    rrr_pd_t pd;
    rrr_pid_t pid;
} rrr_law_state_t;

typedef struct {
    const char *name;
    /* the gains' own conditions (positive, (17)); each law reads its own */
    rrr_err_t (*check)(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid);
    /* the gains against the sampled loop at tick period h (gains_sampled.h) */
    rrr_err_t (*check_sampled)(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, real_t h);
    /* joint torques for the target at this tick's state */
    void (*update)(rrr_law_state_t *s, const rrr_law_in_t *in, const rrr_ik_t *target, real_t tau[RRR_NLEG]);
    /* start afresh (an empty integral) */
    void (*reset)(rrr_law_state_t *s);
    /* after the voltages are written: advance the law's state by the step h [s]; 1 when
       anti-windup held it */
    int (*integrate)(rrr_law_state_t *s, real_t h, const int limited[RRR_NLEG]);
    /* the slowest time constant of a joint's error under the law [s], from the gains and the
       model: what the supervision's windows that wait for the loop (the hold probe, the
       tracking hold) scale with; the runtime takes at most 1000 s of it */
    real_t (*tau)(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m);
    /* the least torque per radian of joint i's error under the law [N m/rad] (the hold probe's
       break-away from the Coulomb friction, probe.h) */
    real_t (*stiffness)(const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid, const rrr_model_t *m, int i);
} rrr_law_ops_t;

/* The law's operations, or NULL for a number that is not a law. */
const rrr_law_ops_t *rrr_law_ops(int law);

#endif
