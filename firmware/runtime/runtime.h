/*
 * runtime.h - the control runtime: one fixed tick against a HAL.
 *
 * rrr_runtime_tick() reads the joints (turned into the joints' sense by the
 * configured wiring, wiring.h), senses (theta, thetadot), runs the
 * kinematic estimator (23), samples the trajectory, applies the control law
 * (5) or (8)-(9), limits the voltages, checks plausibility, writes the
 * voltages (each motor's turned round where the wiring says) and emits one telemetry frame; any error trips a latched fault with
 * the outputs off in the same tick. rrr_runtime_step() is one tick plus the
 * wait for the next tick boundary (a missed boundary is an overrun fault).
 *
 * All state lives in rrr_runtime_t, owned by the caller. No allocation.
 */
#ifndef RRR_RUNTIME_H
#define RRR_RUNTIME_H

#include "runtime/command.h"
#include "control/control_pid.h"
#include "control/control_pd.h"
#include "control/laws.h"
#include "estimation/drive_observer.h"
#include "estimation/estimator.h"
#include "hal.h"
#include "runtime/homing.h"
#include "runtime/probe.h"
#include "runtime/safety.h"
#include "estimation/sense.h"
#include "runtime/telemetry.h"
#include "runtime/wiring.h"
#include "control/trajectory.h"

/* The highest tick rate: 20 kHz, or 4 kHz in fixed point (Q12.19 holds rates below 4096). */
#if defined(RRR_REAL_FIXED)
#define RRR_TICK_HZ_MAX RR(4000.0)
#else
#define RRR_TICK_HZ_MAX RR(20000.0) /* not fixed point */
#endif

typedef struct rrr_config {
    real_t tick_hz; /* 500 .. RRR_TICK_HZ_MAX [Hz] */
    rrr_law_t law;
    rrr_pd_gains_t pd;
    rrr_pid_gains_t pid;
    rrr_est_config_t est;
    rrr_sense_config_t sense;
    rrr_dobs_config_t dobs;     /* the drive residual (drive_observer.h) */
    rrr_homing_config_t homing; /* referencing from power-up (homing.h; disabled: start on a jig) */
    rrr_wiring_t wiring;        /* each motor's and encoder's sense, applied at the HAL (wiring.h) */
    real_t u_max;               /* the firmware's voltage limit [V] (a limit, not a fault) */
    real_t residual_max;        /* fault: |phi(theta, yhat)|_inf beyond this [m] */
    real_t speed_fault;         /* fault: |thetadot_i| beyond this [rad/s] */
    real_t track_err_max;       /* fault: |theta_i - theta_d,i| beyond this [rad] */
    real_t stale_time;          /* fault: a counter unchanged while driven this long in all [s] ... */
    real_t stale_volts;         /* ... driven: |u_i| at least this [V]; 0 s = off */
    real_t sat_max_time;        /* fault: the voltage limited this long without a break [s] (0 = off) */
    real_t track_hold_err;      /* fault: |theta_i - theta_d,i| above this [rad] ... */
    real_t track_hold_time;     /* ... this long without a break: a motor that does not respond [s] (0 = off) */
    real_t heartbeat_time;      /* fault: no command this long while driving [s] (0 = off) */
    real_t probe_after;         /* the hold probe (probe.h): a joint driven this long with an unchanged
                               reading must follow a small move of its target [s] (0 = off) */
    uint32_t missed_max;        /* boundaries a run may miss in one go and only count (overruns, skipped
                               ticks) before it is an overrun fault while driving: 0 (default), a
                               missed boundary is a fault; a few, for a host with scheduling
                               jitter (tests on a shared machine); at most 1000 */
    int check_compute_time;     /* 1: a tick whose compute time (HAL clock) exceeds the period (times
                               missed_max + 1: the boundaries it may miss) is an
                               overrun fault; 0: only missed tick boundaries reported by the
                               HAL's wait_tick are (a simulation not paced to the wall clock,
                               where host time is not the robot's time) */
} rrr_config_t;


typedef struct rrr_runtime {
    const rrr_model_t *m;
    rrr_hal_t hal;
    rrr_config_t cfg;
    real_t h; /* tick period [s] */
    uint32_t period_ns;
    uint32_t stale_ticks, sat_max_ticks, track_hold_ticks, heartbeat_ticks; /* the times above in ticks
                                  (the tracking hold at least 2 law_tau: a slow law's error halves slowly) */
    real_t law_tau;       /* the law's slowest error time constant [s] (laws.h), for the gains in force */
    real_t est_kmin;      /* the least of the estimator's K [1/s] (the branch check's lag) */
    real_t branch_lag[2]; /* the estimate's lag bound [m, rad]: |yhat_dot| / K through a low-pass
                             at K (the branch check, supervision.c) */
    rrr_probe_t probe;    /* the hold probe (probe.h) */
    rrr_sense_t sense;
    rrr_dyn_cache_t dyn; /* the reduced model at this tick's estimate (rrr_rt_dyn) */
    rrr_dobs_t dobs;
    rrr_est_t est;
    rrr_traj_t traj;
    rrr_law_state_t laws; /* the laws' own state (laws.h) */
    rrr_safety_t safety;
    rrr_telemetry_frame_t frame;
    uint32_t tick;       /* ticks since init */
    uint32_t traj_tick0; /* the tick the present trajectory started at */
    int est_valid;       /* the estimator has a starting estimate and runs every tick */
    rrr_err_t health;    /* sensing + estimator result of the latest tick (the estimate on
                            the robot's branch included: rrr_kin_mode) */
    int sensed_ok;       /* the latest tick's sensing passed its checks */
    int good_valid;      /* y_good holds the last healthy estimate, at theta_good */
    real_t y_good[RRR_NY], theta_good[RRR_NLEG];
    uint32_t seq; /* telemetry sequence number */
    real_t theta[RRR_NLEG], thetadot[RRR_NLEG];
    real_t u[RRR_NLEG]; /* voltages written this tick */
    real_t fault_value; /* the value behind the error of the current stage */
    uint32_t worst_ns, overruns, limit_ticks;
    uint32_t ticks_skipped;       /* tick boundaries missed and skipped (never caught up) */
    uint32_t sat_run;             /* consecutive ticks at the voltage limit */
    int32_t stale_net[RRR_NLEG];  /* ticks driven at stale_volts or more since the reading last changed,
                                     on net: positive voltage less negative (supervision.c) */
    uint32_t track_run[RRR_NLEG]; /* consecutive ticks with a large tracking error, not halving */
    real_t track_ref[RRR_NLEG];   /* |the error| where that run started or last halved [rad] */
    uint32_t since_command;       /* ticks since the last accepted command */
    uint32_t gap;                 /* boundaries skipped just before this tick: it comes gap + 1 ticks
                                     after the last one (rrr_runtime_boundary), 0 but after a skip */
    real_t refused_at;            /* a motion refused with RRR_E_DRIVE: the path time [s] of its first
                                     failing point */
    uint32_t stage_ns[4];         /* this tick: read+sense, estimator, trajectory+IK, law (HAL clock) */
    rrr_homing_t homing;          /* HOME's sequence (homing.h) */
    hal_joints_t joints;          /* the latest reading as the HAL gave it, in the joints' sense (wiring.h;
                                     homing reads its index) */
    real_t theta_ref[RRR_NLEG];   /* homed: the joint angle is the HAL's reading plus this */
    int referenced;               /* 1: theta_ref holds homing's reference */
    /* the index while homed (supervision.c, rrr_rt_index): the edges counted and the index
       positions crossed since homing, and the angle's last index period */
    uint32_t idx_last[RRR_NLEG];                         /* the HAL's edge count at the last edge judged */
    int32_t idx_period[RRR_NLEG], idx_edge_at[RRR_NLEG]; /* the angle's index period; the position of the
                                                           last edge (INT32_MIN: none, or spent by a
                                                           crossing) */
} rrr_runtime_t;

/* The paper's PD scenario configuration (1 kHz, Kp = 950, Kd = 120, K = 100, Euler). */
void rrr_config_default(rrr_config_t *cfg);

/* Every field in range (tick rate, gains for the selected law and (17), estimator
 * K and K h < 2, sensing, limits, the wiring's signs +1 or -1). */
rrr_err_t rrr_config_check(const rrr_config_t *cfg);

/* Validate cfg and the HAL table (every operation but telemetry required). */
rrr_err_t rrr_runtime_init(rrr_runtime_t *rt, const rrr_model_t *m, const rrr_config_t *cfg, const rrr_hal_t *hal);

/* Change the law and its gains at a tick boundary; on error nothing changes. */
rrr_err_t rrr_runtime_set_gains(rrr_runtime_t *rt, rrr_law_t law, const rrr_pd_gains_t *pd, const rrr_pid_gains_t *pid);

/* Start the estimator from yhat0 (for example forward kinematics of a known pose);
 * from then on it runs every tick, in every mode. */
rrr_err_t rrr_runtime_set_estimate(rrr_runtime_t *rt, const real_t yhat0[RRR_NY]);

/* IDLE (or BOOT, given yhat0) -> ARMED -> RUNNING along spec, the estimator restarting at
 * yhat0 unless NULL: the direct start of a scripted run. A path
 * that is unreachable or near a singularity anywhere is refused before the robot moves. */
rrr_err_t rrr_runtime_start(rrr_runtime_t *rt, const rrr_traj_spec_t *spec, const real_t yhat0[RRR_NY]);

/* Apply one command at a tick boundary. RRR_OK when accepted; otherwise nothing changed
 * and the code says why (RRR_E_STATE: not in this mode; RRR_E_GAINS; RRR_E_UNREACHABLE;
 * RRR_E_NEAR_SINGULAR; RRR_E_NONFINITE; RRR_E_ARG for an unknown type or bad field). */
rrr_err_t rrr_runtime_command(rrr_runtime_t *rt, const rrr_cmd_t *cmd);

/* Outputs off, back to IDLE (a latched fault stays). */
void rrr_runtime_stop(rrr_runtime_t *rt);

/* A fault found outside the tick (the board's reset cause at boot, say): the outputs off and
 * the fault latched with its value, in any mode but ESTOP, until a CLEAR. */
void rrr_runtime_trip(rrr_runtime_t *rt, rrr_err_t why, real_t value);

/* One control tick. */
void rrr_runtime_tick(rrr_runtime_t *rt);

/* After the HAL's wait_tick returned missed: a missed boundary (> 0) is an overrun
 * fault, a failed tick source (< 0) a HAL fault. Returns RRR_OK or the latched fault. */
rrr_err_t rrr_runtime_boundary(rrr_runtime_t *rt, int missed);

/* One tick, then wait for the next boundary. Returns RRR_OK or the latched fault. */
rrr_err_t rrr_runtime_step(rrr_runtime_t *rt);

#endif
