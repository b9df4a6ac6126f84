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

#include "num/rrr_error.h"
#include "control/trajectory.h"

struct rrr_runtime;
struct rrr_config;

typedef struct {
    const char *name;
    /* the gains' own conditions (positive, (17)) */
    rrr_err_t (*check)(const struct rrr_config *c);
    /* the gains against the sampled loop at tick period h (gains_sampled.h) */
    rrr_err_t (*check_sampled)(const struct rrr_config *c, const rrr_model_t *m, real_t h);
    /* joint torques for the target at this tick's state */
    void (*update)(struct rrr_runtime *rt, const rrr_ik_t *target, real_t tau[RRR_NLEG]);
    /* start afresh (an empty integral) */
    void (*reset)(struct rrr_runtime *rt);
    /* after the voltages are written: advance the law's state; 1 when anti-windup held it */
    int (*integrate)(struct rrr_runtime *rt, const int limited[RRR_NLEG]);
    /* the slowest time constant of a joint's error under the law [s], from the gains and the
       model: what the supervision's windows that wait for the loop (the hold probe, the
       tracking hold) scale with; the runtime takes at most 1000 s of it */
    real_t (*tau)(const struct rrr_config *c, const rrr_model_t *m);
} rrr_law_ops_t;

/* The law's operations, or NULL for a number that is not a law. */
const rrr_law_ops_t *rrr_law_ops(int law);

#endif
