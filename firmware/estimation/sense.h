/*
 * sense.h - from a HAL joint reading to (theta, thetadot), with plausibility.
 *
 * When the HAL measures velocity it is used as is. Otherwise a second-order
 * tracking loop (a "PLL" on the angle) estimates it from the quantised angle:
 *   predict  th^ += h w^;  e = theta - th^;  th^ += h kp e;  w^ += h ki e,
 * kp = 2 wb, ki = wb^2, a critically damped loop with bandwidth wb [rad/s]:
 * the velocity estimate follows the true velocity with a time constant of about
 * 2/wb and attenuates count noise above wb. wb h <= 0.5 keeps the discrete
 * loop well inside its stability region (checked at init).
 *
 * Plausibility: a change between two ticks beyond what the joint can move in
 * one tick (speed_max h plus two counts) is an encoder jump (RRR_E_ENCODER); and so is a
 * change of that change beyond what the drive can accelerate the joint in a tick: the second
 * difference theta_k - 2 theta_k-1 + theta_k-2 is thetaddot h^2 and must stay within
 * accel_max h^2 plus four counts (the quantisation of three readings, and one of margin). It
 * catches a slip of a few tens of counts in the tick it happens (at 1 kHz: 28 counts, 0.0018 rad).
 *
 * A gap: when the loop missed n - 1 tick boundaries (rrr_sense_skip), the next reading covers
 * n ticks, H = n h. The loop predicts over H and corrects once with its usual gains; the jump
 * bound is speed_max H plus two counts; the second difference compares this step with the last
 * one scaled to the same length, r = n / n_last:
 *     |step - r last_step| <= accel_max H (H + n_last h) / 2 + 2 (1 + r) counts,
 * (the two steps' mean velocities differ by at most accel_max times the time between their
 * middles; each step carries one count of quantisation), which is the bound above when
 * n = n_last = 1. `unchanged` counts ticks, so a gap counts as the n ticks it lasted.
 *
 * The loop's velocity carries the readings' quantisation: a reading off the angle by n moves w^
 * by g(k) n k ticks later (g the loop's impulse response), so with every reading within rpc / 2
 * w^ is off by at most qv rpc / 2, qv the L1 norm of g: 0.74 wb as h -> 0, 0.77 wb at wb h = 0.2,
 * wb at 0.5; qv is a bound of it (0.79 wb at 0.2), and 0 at the loop's first reading. A drive
 * observer that starts on w^ (drive_observer.h) knows how far its velocity may be off.
 */
#ifndef RRR_SENSE_H
#define RRR_SENSE_H

#include "hal.h"
#include "robot/model.h"
#include "num/rrr_error.h"

typedef struct {
    real_t bandwidth; /* wb [rad/s] of the velocity tracking loop */
    real_t speed_max; /* physical joint speed bound for the jump check [rad/s] */
    real_t accel_max; /* what the drive can do to a joint's acceleration [rad/s^2] (0: unchecked);
                         the runtime sets it from the model (runtime.c, drive_accel_max) */
} rrr_sense_config_t;

typedef struct {
    rrr_sense_config_t cfg;
    real_t th_hat[RRR_NLEG], w_hat[RRR_NLEG];
    real_t last_theta[RRR_NLEG];
    real_t last_step[RRR_NLEG]; /* theta_k-1 - theta_k-2 */
    int steps;                  /* readings since start, up to 2 */
    uint32_t n_last;            /* ticks the last step covered (1 but after a gap) */
    uint32_t gap;               /* boundaries skipped since the last reading (rrr_sense_skip) */
    int32_t last_counts[RRR_NLEG];
    uint32_t unchanged[RRR_NLEG]; /* ticks since the counter last changed */
    real_t qv;                    /* w^'s error per radian of the readings' error, at most [1/s] (above) */
    real_t qv_max;                /* qv once the loop has corrected (from the configuration) */
    int started;
    real_t jump; /* the offending change on RRR_E_ENCODER [rad] */
} rrr_sense_t;

rrr_err_t rrr_sense_init(rrr_sense_t *s, const rrr_sense_config_t *cfg, real_t h);

/* The loop missed `missed` tick boundaries since the last reading, and bridges them: the next
 * reading covers missed + 1 ticks (see above). missed <= RRR_SENSE_GAP_MAX, else the velocity
 * loop starts again from the next reading (a gap too long to predict across). */
#define RRR_SENSE_GAP_MAX 1000u
void rrr_sense_skip(rrr_sense_t *s, uint32_t missed);

/* The readings' frame moved by offset (homing's reference, homing.h): the velocity loop goes on
 * across it, its angles moved with it, so that neither a jump nor a restart is seen. */
void rrr_sense_shift(rrr_sense_t *s, const real_t offset[RRR_NLEG]);

/* One reading -> theta, thetadot. Errors: RRR_E_NONFINITE, RRR_E_ENCODER. */
rrr_err_t rrr_sense_update(rrr_sense_t *s, const hal_joints_t *j, real_t h, real_t theta[RRR_NLEG],
                           real_t thetadot[RRR_NLEG]);

#endif
