/*
 * drive_observer.h - does each joint move as its drive makes it? A residual from the dynamics.
 *
 * The encoders alone cannot tell a joint that stands still from a counter that froze, nor a
 * motor that does its work from one whose circuit opened. The model can: per joint, a
 * third-order observer of the measured angle predicts the motion from the voltages the drive
 * applied, through the reduced dynamics (4),
 *     a = M_theta^-1 (B_s u - (C_theta + D_theta) thetadot - g_theta),
 * and estimates what the model does not explain as an acceleration d:
 *     predict  th += h w + h^2/2 (a + d),  w += h (a + d)
 *     correct  e = theta - th;  th += 3 wo h e;  w += 3 wo^2 h e;  d += wo^3 h e
 * (a triple pole at -wo). The model and the plant agree to 1e-11, so nominally d is the
 * encoders' quantisation seen through the observer; a frozen counter under a driving voltage,
 * an open motor under a voltage, a blocked or struck joint make it the acceleration the drive
 * should have produced. |d| beyond d_max on any joint is RRR_E_DRIVE_RESIDUAL, and so is its slow
 * mean beyond slow_max: a steady torque that moves nothing (a horizontal robot at rest needs
 * none) is a counter that froze while its joint drifts, or a joint held by something.
 *
 * d_max is set from the measured noise (tests/test_campaign.c prints the nominal peak |d| over
 * its nominal runs): see drive_observer.c. What the observer cannot see: a fault while the drive
 * does nothing (no voltage, no motion) costs nothing until it does; a motor that opens while
 * its voltage is below d_max M / B_s (here 0.5 V at 1 kg m^2) is seen only once the law asks
 * for more.
 */
#ifndef RRR_DRIVE_OBSERVER_H
#define RRR_DRIVE_OBSERVER_H

#include <stdint.h>

#include "dynamics.h"

typedef struct {
    real_t wo;         /* observer bandwidth [rad/s] */
    real_t d_max;      /* the fault threshold on |d| [rad/s^2] (0: not judged) */
    real_t slow_time;  /* time constant of d's slow mean [s] */
    real_t slow_max;   /* the fault threshold on |slow mean of d| [rad/s^2] (0: not judged) */
} rrr_dobs_config_t;

typedef struct {
    rrr_dobs_config_t cfg;
    real_t th[RRR_NLEG], w[RRR_NLEG], d[RRR_NLEG];
    real_t d_slow[RRR_NLEG]; /* d through a first-order low-pass of slow_time: the quantisation's
                                jitter averages out, a steady torque the motion does not show stays */
    real_t a[RRR_NLEG];  /* the model's acceleration for the tick ahead */
    int started;
    uint32_t settle;     /* ticks left before d is judged (after a start or a reset) */
} rrr_dobs_t;

/* wo > 0 with wo h <= 0.2; slow_time >= h; d_max, slow_max >= 0. */
rrr_err_t rrr_dobs_init(rrr_dobs_t *o, const rrr_dobs_config_t *cfg, real_t h);

/* Start again from the next reading (the observer converges within its settling time). */
void rrr_dobs_reset(rrr_dobs_t *o);

/* One tick: correct with the reading theta (the voltages u_prev applied over the tick that
 * ended, zero when the outputs were off), then predict the next tick from this tick's state
 * (ev at (theta, yhat), thetadot, yhat_dot) and the voltages u being written now.
 * RRR_E_DRIVE_RESIDUAL with *joint (0..2) when |d| > d_max. */
rrr_err_t rrr_dobs_update(rrr_dobs_t *o, const rrr_model_t *m, const rrr_kin_eval_t *ev,
                          const real_t theta[RRR_NLEG], const real_t thetadot[RRR_NLEG],
                          const real_t yhat_dot[RRR_NY], const real_t u[RRR_NLEG], real_t h, int *joint);

#endif
