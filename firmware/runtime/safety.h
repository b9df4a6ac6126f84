/*
 * safety.h - the supervisor: the mode machine and the latched fault.
 *
 *   BOOT --estimate set--> IDLE --arm--> ARMED --motion--> RUNNING
 *   BOOT, IDLE --home--> HOMING --referenced--> IDLE;  HOMING --stop--> BOOT
 *   ARMED, RUNNING --disarm / stop--> IDLE
 *   any driving mode --fault--> FAULT --clear (cause gone)--> IDLE
 *   any mode --emergency stop--> ESTOP --clear--> IDLE
 * ARMED holds the pose the robot had when armed; RUNNING follows a commanded motion.
 * Only ARMED and RUNNING drive the motors; every other mode keeps the outputs off.
 * A fault is latched with its code, the value that caused it and the tick; the
 * first one wins until cleared. "A limit is active" (voltage clipped, integrator
 * held) is not a fault: it is reported in the telemetry's limit flags.
 */
#ifndef RRR_SAFETY_H
#define RRR_SAFETY_H

#include <stdint.h>

#include "num/real.h"
#include "num/rrr_error.h"

typedef enum {
    RRR_MODE_BOOT = 0,    /* no estimate yet: the robot's pose is unknown */
    RRR_MODE_IDLE = 1,    /* outputs off, estimator running */
    RRR_MODE_RUNNING = 2, /* following a commanded motion */
    RRR_MODE_FAULT = 3,   /* latched fault, outputs off */
    RRR_MODE_ARMED = 4,   /* holding the pose it was armed at */
    RRR_MODE_ESTOP = 5,   /* emergency stop, latched, outputs off */
    RRR_MODE_HOMING = 6   /* referencing the joints from power-up (homing.h), driving */
} rrr_mode_t;

typedef struct {
    rrr_mode_t mode;
    rrr_err_t fault; /* RRR_OK when none */
    real_t fault_value;
    uint32_t fault_tick;
    uint32_t faults; /* faults raised since init */
} rrr_safety_t;

void rrr_safety_init(rrr_safety_t *s);
/* BOOT -> IDLE once the estimator has a starting estimate. */
void rrr_safety_booted(rrr_safety_t *s);
/* IDLE -> ARMED; RRR_E_STATE from any other mode. */
rrr_err_t rrr_safety_arm(rrr_safety_t *s);
/* ARMED or RUNNING -> RUNNING (a motion starts); RRR_E_STATE otherwise. */
rrr_err_t rrr_safety_start(rrr_safety_t *s);
/* ARMED, RUNNING -> IDLE; HOMING -> BOOT; FAULT and ESTOP stay latched; BOOT stays. */
void rrr_safety_stop(rrr_safety_t *s);
/* Latch a fault (the first one wins) and go to FAULT (an ESTOP stays ESTOP). */
void rrr_safety_trip(rrr_safety_t *s, rrr_err_t err, real_t value, uint32_t tick);
/* BOOT or IDLE -> HOMING; RRR_E_STATE from any other mode. */
rrr_err_t rrr_safety_home(rrr_safety_t *s);
/* HOMING -> IDLE: the joints are referenced and the estimate started. */
void rrr_safety_homed(rrr_safety_t *s);
/* IDLE -> BOOT: the pose is no longer known (a CLEAR without an estimate, a new HOME). */
void rrr_safety_unreferenced(rrr_safety_t *s);
/* Any mode -> ESTOP. */
void rrr_safety_estop(rrr_safety_t *s);
/* FAULT -> IDLE when cause_gone; ESTOP -> IDLE. RRR_E_STATE otherwise (nothing changes). */
rrr_err_t rrr_safety_clear(rrr_safety_t *s, int cause_gone);

/* Whether the motors are driven in this mode (ARMED or RUNNING). */
static inline int rrr_safety_driving(const rrr_safety_t *s)
{
    return s->mode == RRR_MODE_RUNNING || s->mode == RRR_MODE_ARMED;
}

/* Whether the outputs are on: driving, or homing (which drives without an estimate). The
 * checks of time (a late tick, a missed boundary) hold in both. */
static inline int rrr_safety_outputs_on(const rrr_safety_t *s)
{
    return rrr_safety_driving(s) || s->mode == RRR_MODE_HOMING;
}

#endif
