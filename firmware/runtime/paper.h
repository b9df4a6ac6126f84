/*
 * paper.h - the paper's two scenarios, defined once (Sections 4.2 and 4.3): every program,
 * emulated image and test that runs "the paper's PD" or "the paper's PID circle" takes them
 * from here. Poses in [m, m, rad]; the law's gains are rrr_config_default's.
 *
 *   PD:  from rest at x0 = (0.36, 0.38, 0.2) a step to x_d = (0.45, 0.51, 0), 3 s.
 *   PID: from rest at x0 = (0.40, 0.38, 0.02) the circle of centre (0.30, 0.40), radius
 *        0.12 m, at pi/2 rad/s counter-clockwise, phi = 0, 5 s (errors measured after 1 s).
 * The estimator starts off by yhat(0) - y(0) = (0.02, -0.02, 0.02, 0.005, -0.005, 0.02).
 */
#ifndef RRR_PAPER_H
#define RRR_PAPER_H

#include "control/trajectory.h"

typedef struct {
    double x0[RRR_NLEG];           /* the start pose, at rest */
    rrr_traj_spec_t traj;          /* the commanded motion */
    int law;                       /* rrr_law_t: RRR_LAW_PD or RRR_LAW_PID */
    double duration;               /* [s] */
    double metrics_from;           /* errors are measured from this time on [s] */
    double est_init_error[RRR_NY]; /* yhat(0) - y(0) */
} rrr_paper_scenario_t;

/* The PD scenario (pid = 0) or the PID circle (pid = 1). */
void rrr_paper_scenario(int pid, rrr_paper_scenario_t *s);

#endif
