/*
 * fault_log.h - the faults a run latched, as the host program that watches it sees them (after
 * every tick, or in every telemetry frame): the first and the last (kind, time, value) and how
 * many. A fault that a CLEAR removed stays in the run's record, so a summary says what happened
 * in the run and not only how it ended. Host code (rrr-sim's scenarios, rrr-board-sim, the bench).
 */
#ifndef RRR_FAULT_LOG_H
#define RRR_FAULT_LOG_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "num/rrr_error.h"

typedef struct {
    rrr_err_t kind;
    double t;     /* when it latched, on the run's clock [s] */
    double value; /* the value that tripped it */
} fault_event_t;

typedef struct {
    unsigned latched;          /* faults latched in the run */
    fault_event_t first, last; /* valid when latched > 0 */
    /* the latched fault last seen (RRR_OK: none), to tell a new latch from the same one */
    rrr_err_t seen;
    uint32_t seen_tick;
    double seen_value;
} fault_log_t;

void fault_log_init(fault_log_t *l);

/* What is latched now: kind (RRR_OK: nothing), the tick it latched at and its value (with the
 * kind, its identity), t its time on the run's clock [s]. 1 when this is a new latch (counted). */
int fault_log_see(fault_log_t *l, rrr_err_t kind, uint32_t tick, double t, double value);

/* The next fault seen is a new one even if it matches the last (the runtime started again: a
 * board's reset). */
void fault_log_forget(fault_log_t *l);

/* The summary's words: "none", or "KIND at t = T s (value V)" for the first fault, then when
 * more latched or none is latched at the end (at_end: the fault latched when the run ended)
 * "; N latched in the run, the last: KIND at t = T s (value V)" and "; none latched at the end
 * (cleared)". */
void fault_log_text(const fault_log_t *l, rrr_err_t at_end, char *buf, size_t len);

/* The JSON members, each line "  "key": value," (a comma after each: not the object's last):
 * fault, fault_code, fault_time_s, fault_value (the first latched fault: "ok", 0, null, null
 * when none), faults_latched, last_fault, last_fault_code, last_fault_time_s, last_fault_value,
 * fault_at_end ("ok" or the fault latched when the run ended). */
void fault_log_json(FILE *f, const fault_log_t *l, rrr_err_t at_end);

#endif
