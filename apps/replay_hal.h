/* replay_hal.h - a HAL that plays back recorded joint readings, one per tick (no plant):
 * the outputs go nowhere, the clock counts calls, the last telemetry frame is kept.
 * Used by the replay of a log (rrr-sim --replay) and by the benchmark (rrr-bench). */
#ifndef RRR_REPLAY_HAL_H
#define RRR_REPLAY_HAL_H

#include "hal.h"
#include "runtime/telemetry.h"

typedef struct {
    const hal_joints_t *readings; /* one per tick */
    long n;                       /* how many */
    long k;                       /* the tick being played (wait_tick advances it) */
    uint64_t now;
    rrr_telemetry_frame_t out;    /* the last frame the runtime emitted */
    int have_out;
    int pwm_steps;                /* > 0: the recorded run's sink was a PWM of these steps ... */
    double supply;                /* ... over this supply [V]: the voltages applied are replayed */
    real_t u_out[3];
} replay_hal_t;

rrr_hal_t replay_hal_bind(replay_hal_t *r);

#endif
