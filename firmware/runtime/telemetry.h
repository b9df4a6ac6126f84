/*
 * telemetry.h - the one telemetry frame the tick produces (declared in one
 * place; the LCM message and the CSV columns follow it).
 */
#ifndef RRR_TELEMETRY_H
#define RRR_TELEMETRY_H

#include <stdint.h>

#include "robot/model.h"
#include "num/real.h"

typedef struct rrr_telemetry_frame {
    uint32_t seq;                  /* increments by one every tick: a gap is a loss */
    uint32_t tick;                 /* ticks since start */
    real_t t;                      /* trajectory time [s] (tick * period) */
    uint8_t mode;                  /* rrr_mode_t */
    uint8_t fault;                 /* rrr_err_t of the latched fault, 0 = none */
    uint8_t limits;                /* RRR_LIMIT_* flags: a limit was active this tick */
    real_t fault_value;            /* the value that tripped the fault */
    real_t theta[RRR_NLEG];        /* the HAL's joint reading [rad] (these three in the joints' sense, */
    real_t hal_thetadot[RRR_NLEG]; /* the wiring applied: wiring.h); its velocity reading [rad/s], valid
                                      when has_velocity */
    int32_t counts[RRR_NLEG];      /* the counters */
    real_t rad_per_count;
    uint8_t has_velocity;
    real_t thetadot[RRR_NLEG]; /* measured or estimated joint velocities [rad/s] */
    real_t theta_d[RRR_NLEG];  /* desired joints and derivatives */
    real_t thetadot_d[RRR_NLEG];
    real_t thetaddot_d[RRR_NLEG];
    real_t x_d[RRR_NLEG];    /* desired platform pose */
    real_t yhat[RRR_NY];     /* estimate used by this tick, before its update: beta, x */
    real_t yhat_dot[RRR_NY]; /* its rate from eq. (23) */
    real_t phi_res[RRR_NY];  /* constraint residual phi(theta, yhat) [m] */
    real_t u[RRR_NLEG];      /* commanded voltages after limits [V] */
    uint32_t compute_ns;     /* this tick's compute time through the HAL clock */
} rrr_telemetry_frame_t;

#define RRR_LIMIT_VOLTAGE 0x01u    /* the firmware's voltage limit clipped u */
#define RRR_LIMIT_SINK 0x02u       /* the HAL's sink saturated */
#define RRR_LIMIT_ANTIWINDUP 0x04u /* the PID integrator was held */

#endif
