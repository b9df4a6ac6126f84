/*
 * safety.h - the supervisor: the mode machine and the latched fault.
 *
 *   IDLE --start--> RUNNING --fault--> FAULT --clear (cause gone)--> IDLE
 *   any --stop--> IDLE
 * A fault is latched with its code, the value that caused it and the tick; the
 * first fault wins until cleared. In every mode but RUNNING the outputs are off.
 * "A limit is active" (voltage clipped, integrator held) is not a fault: it is
 * reported in the telemetry's limit flags.
 */
#ifndef RRR_SAFETY_H
#define RRR_SAFETY_H

#include <stdint.h>

#include "real.h"
#include "rrr_error.h"

typedef enum { RRR_MODE_IDLE = 1, RRR_MODE_RUNNING = 2, RRR_MODE_FAULT = 3 } rrr_mode_t;

typedef struct {
    rrr_mode_t mode;
    rrr_err_t fault;     /* RRR_OK when none */
    real_t fault_value;
    uint32_t fault_tick;
    uint32_t faults;     /* faults raised since init */
} rrr_safety_t;

void rrr_safety_init(rrr_safety_t *s);
/* IDLE -> RUNNING; RRR_E_STATE from any other mode. */
rrr_err_t rrr_safety_start(rrr_safety_t *s);
/* any -> IDLE, except FAULT which stays latched (use clear). */
void rrr_safety_stop(rrr_safety_t *s);
/* Latch a fault (the first one wins) and go to FAULT. */
void rrr_safety_trip(rrr_safety_t *s, rrr_err_t err, real_t value, uint32_t tick);
/* FAULT -> IDLE when cause_gone, else RRR_E_STATE (the fault stays). */
rrr_err_t rrr_safety_clear(rrr_safety_t *s, int cause_gone);

static inline int rrr_safety_running(const rrr_safety_t *s) { return s->mode == RRR_MODE_RUNNING; }

#endif
