/*
 * hal.h - the contract between the control core (firmware/) and the world.
 *
 * The firmware reaches sensors, actuators, time and telemetry only through one
 * rrr_hal_t: a table of operations plus a context pointer, handed to the
 * runtime at init. The same firmware object code runs against the simulated
 * HAL (sim_hal/), a board's HAL, a bench link, or a test's mock.
 *
 * Units are SI. Every operation is called from the tick (one thread / one
 * interrupt context); none may allocate in the tick path or block longer than
 * its contract says. Return codes: 0 is success; a negative value is a failure
 * the runtime turns into a fault (RRR_E_HAL, safe state); positive values carry
 * the non-fault information named per operation.
 *
 * Ranges: every field a HAL fills and every return code may be any value of its type. The
 * firmware judges what it reads (plausibility, the sensing's jump and rate bounds, the drive
 * observer) and never relies on a HAL to stay within a narrower range; make prove shows the
 * whole tick free of run-time errors for exactly these ranges (tests/prove/tick.c: any angle,
 * velocity, counter value and resolution, any return code, any time, any applied voltage), in
 * the fixed-point build and in float, where any value includes the infinities and NaN, from
 * any configuration rrr_config_check accepts (its ranges are stated there, once). A contract
 * that narrows a range must say so here and in that harness.
 */
#ifndef RRR_HAL_H
#define RRR_HAL_H

#include <stdint.h>

#include "hal_real.h"

#define HAL_NJOINT 3

/* The contract's version: 2 added the index capture (hal_joints_t: index_count, index_edges,
 * has_index). A HAL built for another version does not link against this header's users. */
#define HAL_CONTRACT_VERSION 2

#define HAL_E_WATCHDOG (-2) /* write_voltages: the watchdog cut the outputs */

typedef struct {
    real_t theta[HAL_NJOINT];    /* active joint angles [rad], already converted from counts
                                    by the HAL's configuration (counts per joint revolution,
                                    zero offset); continuous across encoder counter wrap. In
                                    the encoder's own sense, as every field here: the runtime
                                    turns a reversed encoder's round (runtime/wiring.h) */
    real_t thetadot[HAL_NJOINT]; /* measured joint velocities [rad/s], valid only when
                                    has_velocity is 1 */
    int32_t counts[HAL_NJOINT];  /* raw counter values, for diagnostics and telemetry */
    real_t rad_per_count;        /* resolution of theta [rad] (0 for an ideal sensor) */
    int has_velocity;            /* 1: thetadot is a measurement; 0: the firmware estimates it */
    /* The index capture (version 2): each encoder's index pulse, once per motor turn, latches
     * the counter; index_count is the value latched at the last edge, index_edges how many
     * edges came since power-up (it wraps). Valid only when has_index is 1; a HAL without an
     * index input sets has_index to 0. Any values: the firmware judges them (homing.h). */
    int32_t index_count[HAL_NJOINT];
    uint32_t index_edges[HAL_NJOINT];
    int has_index;
} hal_joints_t;

struct rrr_telemetry_frame; /* firmware/runtime/telemetry.h */

typedef struct {
    void *ctx; /* passed unchanged to every operation */

    /* Sample the three active joints now. Must return within a few microseconds.
     * < 0: the sensor failed (no reading); out is then undefined. */
    int (*read_joints)(void *ctx, hal_joints_t *out);

    /* Apply motor voltages u [V], held until the next call. The HAL saturates at
     * its supply: returns 1 when any voltage was saturated ("a limit is active",
     * not a fault), 0 when applied as given, HAL_E_WATCHDOG when the HAL's watchdog
     * cut the outputs (below) and they stay off, other values < 0 when the sink failed. */
    int (*write_voltages)(void *ctx, const real_t u[HAL_NJOINT]);

    /* Put the outputs in their safe state (zero voltage, bridges off) now.
     * Cannot fail; idempotent; callable at any time, also from a fault path. */
    void (*disable_outputs)(void *ctx);

    /* Monotonic time [ns] for measuring the tick's compute time. */
    uint64_t (*time_ns)(void *ctx);

    /* Block until the next tick boundary (the HAL owns the tick source).
     * Returns the number of tick boundaries missed since the last call (0 when on
     * time); < 0 when the tick source failed. */
    int (*wait_tick)(void *ctx);

    /* Hand one telemetry frame to the outside. Must not block: a HAL that cannot
     * take it drops it and counts the drop. May be NULL (no telemetry). */
    void (*telemetry)(void *ctx, const struct rrr_telemetry_frame *frame);

    /* Tell the HAL's watchdog that the loop is alive; a HAL whose watchdog is not
     * kicked for its timeout puts the outputs in the safe state by itself and keeps
     * them there: write_voltages refuses with HAL_E_WATCHDOG until disable_outputs
     * (the loop learns that its voltages were not held, and faults; a board whose
     * watchdog resets the chip reports it at boot instead). */
    void (*watchdog_kick)(void *ctx);

    /* The voltages the last successful write_voltages applied, as the sink's resolution left
     * them [V] (a PWM's duty steps, its supply limit): the drive observer then predicts the
     * motion from what the motors received, not from what was asked (a frozen counter and a
     * PWM that rounds a few mV to nothing look alike otherwise). May be NULL: applied as given,
     * within the saturation write_voltages reports. */
    void (*applied_voltages)(void *ctx, real_t u[HAL_NJOINT]);
} rrr_hal_t;

#endif /* RRR_HAL_H */
