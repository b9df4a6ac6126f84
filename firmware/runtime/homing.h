/*
 * homing.h - referencing a robot that powers up where it is: wiring check, to the stops, to the
 * index, check (robots/README.md, "Referencing and wiring"; docs/homing.md).
 *
 * At power-up the encoders count from wherever the joints were: theta = reading + offset with the
 * offset unknown, so the runtime has no estimate (BOOT) and will not arm. HOME runs, all from
 * the readings and the voltages alone (there is no estimate to base the model's checks on):
 *   1. Wiring, joint by joint: once every joint is at rest (below SETTLE_SPEED for SETTLE_TIME,
 *      at most 1 s), a pulse of pulse_u until the reading moved WIRING_COUNTS counts, for at most
 *      the time in which the drive equation moves the joint that many counts at WIRING_INERTIA
 *      times its least inertia (homing_pulse_time), then as long the other way (a doublet: the
 *      joint ends near rest whichever way it is wired, so a reversed joint moves no more than a
 *      healthy one), then a rest; the joint must have moved at least WIRING_MIN counts in the
 *      pulse's direction. No motion: the pulse the other way (a
 *      joint may rest on a stop); none either way is RRR_E_WIRING_NO_MOTION, motion against the
 *      pulse RRR_E_WIRING_REVERSED. A pulse sees the product of the motor's and the encoder's
 *      signs: a double reversal passes it and is left to step 2's travel and step 4's check.
 *   2. To the stops, the three legs at once (moving one alone sweeps the platform along a path
 *      the others' unknown angles set): each joint's velocity held at its speed toward its home
 *      stop by u = Ke r v + kv (v - thetadot) + ki int (v - thetadot), capped at u_cap (the
 *      integral supplies friction and load). A joint whose speed stays below a
 *      quarter of it for STALL_TIME is at its stop, and is then held there at u_hold. When the
 *      three are, the robot is at the home corner. A joint that travelled its stops' span (plus
 *      a tenth) without stalling has no stop: RRR_E_HOME_NO_STOP; so has one still short of its
 *      stop after the time that travel takes at half its speed and RRR_HOMING_STOPS_MARGIN (a
 *      joint the velocity loop cannot bring to speed, or one that moves back and forth, which
 *      neither stalls nor travels). A joint carried back against
 *      its drive by DRAG_MAX is RRR_E_WIRING_REVERSED: it, or another leg whose motor and encoder
 *      are both reversed (which drives its joint the wrong way while reading right).
 *   3. To the index, the three at once: away from the stop at half its speed until the joint's index
 *      edge count changes; the count latched there is where the joint angle is index_angle
 *      (within the count's width and the quarter-count pulse), so offset = index_angle - the
 *      reading at that count. No edge within INDEX_TURNS motor turns (or four turns' time at
 *      the search speed and a second) is RRR_E_HOME_NO_INDEX; a joint below an eighth of its
 *      speed for 3 STALL_TIME at the voltage's cap is RRR_E_WIRING_NO_MOTION within a tenth
 *      of a turn of its stop (an open motor that the chain does not carry, or an obstacle), and
 *      RRR_E_HOME_NO_INDEX further on (blocked past where its index is).
 *   4. Check: each joint's reading where it stalled, referenced, must be its stop within
 *      STOP_TOL (else it stalled short: RRR_E_HOME_SHORT, bound by the chain or an obstacle, or a
 *      reference a motor turn off); and the forward kinematics of the referenced joints, from the
 *      home corner's pose, must assemble in the working mode (RRR_E_ASSEMBLY). The robot parks
 *      where the index edges stopped it, every joint at rest within PARK_TIME (one still moving
 *      is not held by its motor: RRR_E_WIRING_NO_MOTION). Then, held there over the next ticks
 *      (step CHECK), where step 2 began, referenced, must have one solution in the working mode,
 *      and it must come along the readings' path to this one without nearing a singularity
 *      (homing_path.h: else RRR_E_HOME_PATH); the estimate starts there (the runtime: IDLE, homed).
 * Every failure names the joint (fault value 1..3). "Homed" is never saved; STOP and ESTOP end
 * homing at once (the runtime).
 *
 * The torque at a stop is at most u_cap's stall torque, B_s u_cap (60 N m on the paper's robot
 * at the default 6 V), plus what the chain passes from the other legs, held at u_hold (2 V).
 */
#ifndef RRR_HOMING_H
#define RRR_HOMING_H

#include <stdint.h>

#include "hal.h"
#include "robot/model.h"
#include "runtime/homing_path.h"
#include "num/rrr_error.h"

typedef struct {
    int enabled;                  /* 1: the robot file has referencing (the values below) */
    real_t stop[RRR_NLEG][2];     /* each joint's [min, max] stop [rad] */
    uint8_t home[RRR_NLEG];       /* the stop each joint homes against: 0 min, 1 max */
    real_t index_angle[RRR_NLEG]; /* the first index edge's angle travelling away from the stop [rad] */
    real_t home_pose[RRR_NLEG];   /* the home corner's pose: the forward kinematics' guess */
    real_t speed[RRR_NLEG];       /* each joint's speed toward its stop [rad/s] (half that to the index):
                                     their ratio sets homing's path, which the robot file's reader
                                     checks clear of singularities from every start (robots/README.md) */
    real_t u_cap, u_hold;         /* the voltage's cap while homing, and at a stop [V] */
    real_t pulse_u;               /* the wiring pulse [V] */
} rrr_homing_config_t;

#define RRR_HOMING_WIRING_COUNTS 8        /* the pulse ends once the joint moved this many counts */
#define RRR_HOMING_WIRING_INERTIA RR(4.0) /* the pulse's length: for this many times the least inertia */
#define RRR_HOMING_WIRING_MIN 3           /* a joint that moved less did not move */
#define RRR_HOMING_STALL_TIME RR(0.1)     /* [s] below a quarter of the speed: at the stop */
#define RRR_HOMING_DRAG_MAX RR(0.05)      /* [rad] step 2: a joint carried back this far against its drive */
#define RRR_HOMING_STOP_TOL RR(0.02)      /* [rad] a stall this far from the stop is short of it */
#define RRR_HOMING_INDEX_TURNS RR(1.1)    /* motor turns without an edge: no index */
#define RRR_HOMING_STOPS_MARGIN RR(1.0)   /* [s] step 2's time beyond its travel at half the speed */

typedef enum {
    RRR_HOMING_OFF = 0,
    RRR_HOMING_WIRING = 1,
    RRR_HOMING_TO_STOPS = 2,
    RRR_HOMING_TO_INDEX = 3,
    RRR_HOMING_DONE = 4,
    RRR_HOMING_FAILED = 5,
    RRR_HOMING_CHECK = 6 /* step 4's path check, over the ticks after the park (homing_path.h) */
} rrr_homing_step_t;

#define RRR_HOMING_DRIFT_SAMPLES 5 /* the settle's readings kept: its last 0.2 s, every 0.05 s */

typedef struct {
    rrr_homing_config_t cfg;
    rrr_homing_step_t step;
    int joint, phase;                      /* the wiring check's joint and its phase: settle, pulse, counter-pulse, rest
                                    (0 to 3 positive, 4 to 7 negative) */
    real_t still;                          /* settling: time every joint has been at rest; the pulse's length [s] */
    real_t pulse_moved;                    /* the joint's motion over the pulse, which is judged [rad] */
    real_t drift, t_wire;                  /* the joint's velocity when its pulse began, from its readings while
                                    settling [rad/s], and the time since [s] (while settling: the
                                    drift's window) */
    real_t drift_acc;                      /* and its acceleration [rad/s^2]: the motion judged is less
                                    drift t_wire + drift_acc t_wire^2 / 2 */
    real_t drift_uv, drift_ua;             /* that prediction's quantisation error, unc(t) = uv t + ua t^2 [rad] */
    real_t ring[RRR_HOMING_DRIFT_SAMPLES]; /* settling: the joint's readings every quarter of the
                                             drift's window, the newest at ring_k - 1 [rad] */
    int ring_k, ring_n;                    /* the next slot, and how many are filled */
    real_t t_samp;                         /* since the newest [s] */
    real_t travel[RRR_NLEG];               /* settling: each joint's speed integrated [rad] */
    real_t pulse_slack;                    /* unc at the pulse's end, with pulse_moved [rad] */
    real_t t;                              /* time in the step or phase [s] */
    real_t t_total;                        /* since HOME [s] */
    real_t theta0[RRR_NLEG];               /* the readings at the phase's start */
    real_t slow[RRR_NLEG];                 /* time below a quarter of the speed [s] */
    int at[RRR_NLEG];                      /* at the stop (step 2), past the index (step 3) */
    real_t theta_stop[RRR_NLEG];           /* the reading where the joint stalled */
    uint32_t edges0[RRR_NLEG];             /* the index edges at step 3's start */
    real_t offset[RRR_NLEG];               /* the reference: joint angle = reading + offset */
    real_t ui[RRR_NLEG];                   /* steps 2 and 3: the velocity loops' integrals [V] */
    real_t y[RRR_NY];                      /* step 4: the referenced pose and passive angles */
    rrr_homing_trace_t trace;              /* the readings along steps 2 and 3 */
    rrr_homing_path_t path;                /* step 4's check of the start and the path */
    int fail_joint;                        /* 0..2 on a failure */
} rrr_homing_t;

/* The referencing of the robot an image was built for (apps/robot_gen.c, beside rrr_model_built;
 * make cross ROBOT=FILE): its file's referencing section (sim/robot_file.c robot_to_homing), or
 * the defaults with enabled 0 for a file without one (a robot started on a jig). */
extern const rrr_homing_config_t rrr_built_homing;

/* The defaults (disabled); enabled needs a robot file's referencing. */
void rrr_homing_config_default(rrr_homing_config_t *c);
/* The wiring pulse's longest time on joint i [s]: what the drive equation, from rest, needs to move
 * a joint of RRR_HOMING_WIRING_INERTIA times its least inertia (rrr_model_joint_inertia_min)
 * RRR_HOMING_WIRING_COUNTS counts of rpc at pulse_u, the back-emf neglected:
 * t = sqrt(2 J N rpc / (B_s u)). A joint that has not moved by then is not connected; one that is
 * free moves by at most a few times those counts (the platform, a few millimetres). */
real_t rrr_homing_pulse_time(const rrr_homing_config_t *c, const rrr_model_t *m, int i, real_t rpc);

/* RRR_E_CONFIG unless every value is finite and in range (stops ordered, speeds and voltages
 * positive, u_hold <= u_cap). */
rrr_err_t rrr_homing_config_check(const rrr_homing_config_t *c);

/* Begin at step 1 from the present readings. */
void rrr_homing_start(rrr_homing_t *hm, const rrr_homing_config_t *cfg);

/* One tick of h: the readings (j, as the HAL gave them; theta and thetadot sensed from them, not
 * referenced) in, the voltages out. RRR_OK while it runs and once it is DONE (offset and y then
 * hold the reference and the estimate's start); a failure's code with fail_joint (step FAILED,
 * u zero). */
rrr_err_t rrr_homing_update(rrr_homing_t *hm, const rrr_model_t *m, const hal_joints_t *j, const real_t theta[RRR_NLEG],
                            const real_t thetadot[RRR_NLEG], real_t h, real_t u[RRR_NLEG]);

#endif
