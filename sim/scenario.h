/*
 * scenario.h - one simulated run: the plant, the simulated HAL and (unless open
 * loop) the firmware runtime, with the figures a control engineer asks for.
 * Used by build/rrr-sim and by the closed-loop tests, so both see the same run.
 */
#ifndef RRR_SCENARIO_H
#define RRR_SCENARIO_H

#include <stddef.h>

#include "fault_log.h"
#include "plant.h"
#include "runtime/runtime.h"
#include "sim_hal.h"

typedef enum { SCEN_OPENLOOP = 0, SCEN_PD = 1, SCEN_PID = 2, SCEN_IDLE = 3, SCEN_EXCITE = 4 } scenario_kind_t;
/* SCEN_EXCITE: the PD law (it needs no inertial model) on the persistently exciting motion
 * (trajectory.h, EXCITE) for identification: 20 s, eight periods, within 10 cm and 0.2 rad. */
/* SCEN_IDLE: the robot at rest at x0, the runtime idle with its estimator running,
 * waiting for commands (from the between hook). */

typedef struct {
    int n;
    const double *t;      /* increasing [s] */
    const double (*u)[3]; /* held from t[k] until t[k+1] [V] */
} voltage_profile_t;

typedef struct {
    scenario_kind_t kind;
    double duration;          /* [s]; 0: until stopped (scenario_set_stop), at most the ticks a run counts */
    double x0[3];             /* start pose, at rest */
    rrr_traj_spec_t traj;     /* the desired motion (PD: HOLD, PID: CIRCLE by default) */
    rrr_config_t rt;          /* tick rate, law, gains, estimator, limits */
    double est_init_error[6]; /* yhat(0) - y(0) */
    sim_hal_config_t hal;     /* sensors, encoder, supply, faults, seed, pacing */
    plant_params_t plant;     /* the simulated robot */
    rrr_model_t model;        /* the controller's model of it (the paper's by default) */
    const char *plant_source; /* the simulated robot's description file, and its hash (robot_file.h) */
    uint32_t plant_hash;
    voltage_profile_t volts; /* open loop only */
    double metrics_from;     /* RMS and max errors over [metrics_from, end] (pd 0, pid 1) */
    int home;                /* 1: the robot powers up where it is (the readings count from 0 there) and
                                HOMEs before the scenario, which then starts where homing parked it
                                (its duration and metrics_from counted from there); the controller is
                                given no estimate */
    int boot;                /* 1 (idle): the robot powers up where it is, the readings counting from 0
                                there, with no estimate, as a board after a reset: BOOT until a
                                command JIGs it (or HOMEs a referenced robot) */
    int start_joints;        /* 1: the plant starts at start_theta (the working mode's pose), not at x0 */
    double start_theta[3];   /* [rad] */
} scenario_config_t;

/* One row per tick, after the tick: the truth and what the firmware said. */
typedef struct {
    double t;
    const double *q;                    /* true q (9) at the tick's reading */
    const double *qdot;                 /* true qdot (9) */
    const double *u;                    /* voltages the plant receives over the next tick */
    const rrr_telemetry_frame_t *frame; /* NULL in open loop */
    const rrr_runtime_t *rt;            /* NULL in open loop */
} scenario_row_t;

typedef struct {
    void (*on_row)(void *user, const scenario_row_t *row);    /* every tick (may be NULL) */
    void (*between)(void *user, rrr_runtime_t *rt, double t); /* at every tick boundary, before
                                                                the tick (closed loop; may be NULL) */
    void *user;
} scenario_hooks_t;

/* A run's end on request (a signal): stop is polled at every tick boundary, and non-zero ends the
 * run there, with the tick of that boundary's reading as its last (scenario_result_t.stopped).
 * For the process's runs from then on; NULL (the default): never. */
void scenario_set_stop(int (*stop)(void));

typedef struct {
    double settle_time;   /* from then on |x - x_d| <= 1 mm and |phi - phi_d| <= 1e-3 rad (-1: never) */
    double final_pos_err; /* |(x, y) - (x_d, y_d)| at the end [m]; x_d: the desired pose while driving,
                             the last desired pose once the outputs went off */
    double final_phi_err; /* [rad] */
    double rms_pos_err;   /* over [rms_from, end] [m] */
    double rms_from;
    double max_pos_err_after;  /* max |(x,y) - x_d| over [rms_from, end] */
    double est_conv_time;      /* from then on every |yhat_k - y_k| <= 1e-4 (-1: never) */
    double est_err_final;      /* max_k |yhat_k - y_k| at the end */
    double peak_u;             /* [V] */
    double residual_final;     /* |phi(theta, yhat)|_inf at the end [m] */
    double residual_max_after; /* max over [metrics_from, end] [m] */
    uint32_t worst_tick_ns;
    uint32_t ticks, limit_ticks;
    uint32_t ticks_skipped; /* boundaries missed (late tick, stall) and skipped */
    rrr_err_t fault;        /* latched fault at the end (RRR_OK: none) */
    double fault_time;      /* [s], -1 if none */
    double fault_value;
    double outputs_cut_time;  /* [s] the simulated sink's watchdog first cut the outputs (a tick that ran
                                 late: the robot's overrun), -1 if never: they went off then, before
                                 the runtime's frames say so */
    double outputs_cut_xy[2]; /* the platform's x, y then [m] */
    fault_log_t faults;       /* every fault latched in the run (a CLEAR does not remove it): the
                                 first, the last, how many; the summaries report these */
    real_t yhat0[6];          /* the estimator's start */
    double sim_seconds, wall_seconds;
    int stopped;                                   /* the stop request ended the run before its duration */
    double wake_mean_us, wake_p99_us, wake_max_us; /* paced: wake-up latency after the deadlines */
    uint32_t late_hist[SIM_LATE_BINS];             /* paced: the wake-ups by lateness (sim_hal_late_edges_us) */
    uint64_t host_stalls; /* paced: wake-ups a period or more late: simulated time stood still */
    double host_stall_max_s, host_stall_total_s;
    /* with home: how homing went (homing_result RRR_OK: homed at homing_time; else the fault it
       ended in, on joint homing_joint 1..3, or RRR_E_STATE when it did not end within
       SCENARIO_HOMING_MAX), each joint's reference against the plant's truth in counts, and the
       scenario's start from the park pose (start_result: RRR_OK, or why it was refused) */
    int homing_ran;
    rrr_err_t homing_result, start_result;
    int homing_stopped; /* the run ended (its end, a signal, SCENARIO_HOMING_MAX) while homing */
    double homing_time;
    int homing_joint;                           /* 1..3 for homing's own refusals, else 0 */
    double reference_error_counts[3];           /* (the reading + the reference - the joint angle) / rpc */
    double homing_pose_error, homing_phi_error; /* the estimate's start against the platform [m, rad]:
                                                   nonzero beyond the sensing's when the robot was in
                                                   another assembly than homing's check assumes */
    double start_x[3];                          /* the plant's start pose (x0, or where start_theta assembles) */
    double homing_path_measure;                 /* the least singularity measure homing's path check met (1 when it
                                   followed none): how near its path came to one */
} scenario_result_t;

#define SCENARIO_HOMING_MAX 120.0 /* [s] a run's homing ends by then */

/* The paper's scenarios with this project's defaults (see rrr-sim --help). */
void scenario_default(scenario_config_t *c, scenario_kind_t kind);

/* The paper's scenario a command names, "pd" or "pid", with its defaults: 0, or -1 for another
 * name (c untouched). */
int scenario_named(scenario_config_t *c, const char *name);

/* The extra deviation [m]: the largest distance between the faulted run's platform (fxy, fn
 * ticks; x, y at 2k, 2k + 1, NaN where it skipped a tick) and the fault-free run's (nxy, nn) at
 * the same tick, from the onset [s] until the outputs went off: the first tick whose frame says
 * so (foff; -1: never, then the end), or earlier where the simulated sink's watchdog cut them
 * (r->outputs_cut_time: a tick that ran late, whose frames come only after it), its position then
 * included. */
double scenario_extra_deviation(const float *fxy, long fn, long foff, const float *nxy, long nn, double onset,
                                double hz, const scenario_result_t *r);

/* Run with hooks (may be NULL). Returns 0, or -1 with a message in err (the set-up was
 * refused: unreachable start, bad configuration, ...). */
#define SCENARIO_TICKS_MAX 2147483647L /* the tick counter and the logs count in 31 bits */
int scenario_run(const scenario_config_t *c, scenario_result_t *res, const scenario_hooks_t *hooks, char *err,
                 unsigned errlen);

/* What a run does before its first tick (the start pose, the simulated HAL, the runtime's
 * configuration, the trajectory's check), without running: 0, or -1 with the reason in err,
 * exactly as scenario_run would refuse the same configuration. */
int scenario_check(const scenario_config_t *c, char *err, unsigned errlen);

/* The estimator's starting value of a run: y(0) plus the configured error. */
void scenario_yhat0(const scenario_config_t *c, const double q0[PLANT_NQ], real_t yhat0[6]);

#endif
