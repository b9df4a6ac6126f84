/* safety.c - the supervisor: the mode machine and the latched fault (safety.h). */
#include "runtime/safety.h"

void rrr_safety_init(rrr_safety_t *s)
{
    s->mode = RRR_MODE_BOOT;
    s->fault = RRR_OK;
    s->fault_value = RR(0.0);
    s->fault_tick = 0;
    s->faults = 0;
}

void rrr_safety_booted(rrr_safety_t *s)
{
    if (s->mode == RRR_MODE_BOOT)
        s->mode = RRR_MODE_IDLE;
}

rrr_err_t rrr_safety_arm(rrr_safety_t *s)
{
    if (s->mode != RRR_MODE_IDLE)
        return RRR_E_STATE;
    s->mode = RRR_MODE_ARMED;
    return RRR_OK;
}

rrr_err_t rrr_safety_start(rrr_safety_t *s)
{
    if (s->mode != RRR_MODE_ARMED && s->mode != RRR_MODE_RUNNING)
        return RRR_E_STATE;
    s->mode = RRR_MODE_RUNNING;
    return RRR_OK;
}

void rrr_safety_stop(rrr_safety_t *s)
{
    if (s->mode == RRR_MODE_ARMED || s->mode == RRR_MODE_RUNNING)
        s->mode = RRR_MODE_IDLE;
    else if (s->mode == RRR_MODE_HOMING)
        s->mode = RRR_MODE_BOOT;
}

rrr_err_t rrr_safety_home(rrr_safety_t *s)
{
    if (s->mode != RRR_MODE_BOOT && s->mode != RRR_MODE_IDLE)
        return RRR_E_STATE;
    s->mode = RRR_MODE_HOMING;
    return RRR_OK;
}

void rrr_safety_homed(rrr_safety_t *s)
{
    if (s->mode == RRR_MODE_HOMING)
        s->mode = RRR_MODE_IDLE;
}

void rrr_safety_unreferenced(rrr_safety_t *s)
{
    if (s->mode == RRR_MODE_IDLE)
        s->mode = RRR_MODE_BOOT;
}

void rrr_safety_trip(rrr_safety_t *s, rrr_err_t err, real_t value, uint32_t tick)
{
    s->faults++;
    if (s->mode == RRR_MODE_FAULT || s->mode == RRR_MODE_ESTOP)
        return; /* the first cause stays the reported one */
    s->mode = RRR_MODE_FAULT;
    s->fault = err;
    s->fault_value = value;
    s->fault_tick = tick;
}

void rrr_safety_estop(rrr_safety_t *s) { s->mode = RRR_MODE_ESTOP; }

rrr_err_t rrr_safety_clear(rrr_safety_t *s, int cause_gone)
{
    if (s->mode == RRR_MODE_ESTOP) {
        s->mode = RRR_MODE_IDLE;
        return RRR_OK;
    }
    if (s->mode != RRR_MODE_FAULT || !cause_gone)
        return RRR_E_STATE;
    s->mode = RRR_MODE_IDLE;
    s->fault = RRR_OK;
    s->fault_value = RR(0.0);
    return RRR_OK;
}
