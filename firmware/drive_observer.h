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
 * should have produced: d tends to -a. Three tests, each RRR_E_DRIVE_RESIDUAL on any joint:
 *     |d|      > d_max                         (fast: a large torque that moves nothing)
 *     |d_slow| > slow_max + rel a_slow          (0.1 s means of d and of |a|)
 *     |d_long| > long_max + rel a_long          (1 s means: a small steady torque)
 * rel is the model's relative uncertainty (a real robot's inertias, torque constant and
 * resistance are known to a few per cent; 0.25 allows a quarter): a model that is wrong by
 * less than rel never trips, while a torque that moves nothing (d = -a) trips once
 * (1 - rel) |a| passes the absolute threshold. No gravity, friction or load can hold a joint
 * of this horizontal robot still against its drive: a steady torque that moves nothing is a
 * counter that froze while its joint drifts, a motor that opened, or a joint held by something.
 *
 * The absolute thresholds are about three times the nominal peaks that tests/test_campaign.c
 * measures and prints (both laws, ideal and encoder sensing, 500 Hz to 20 kHz, other poses,
 * moves, circles, seeds): |d| 0.24 to 0.41, the 0.1 s mean's excess over rel a_slow 0.011 to
 * 0.022, the 1 s mean's 0.0012 to 0.0034 rad/s^2. What the observer cannot see: a fault while
 * the drive does nothing costs nothing until it does; a counter that freezes while its drive
 * asks for less than long_max / (1 - rel) = 0.013 rad/s^2 (about 3 mV at the PD target) is
 * never seen, and its joint drifts at up to 0.013 M / D_s rad/s (the stall acceleration times
 * the drive's time constant): about 1.2 mm/s of the platform (README, safety).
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
    real_t long_time;  /* time constant of d's long mean [s] (>= slow_time) */
    real_t long_max;   /* the fault threshold on |long mean of d| [rad/s^2] (0: not judged) */
    real_t rel;        /* the model's relative uncertainty: the slow and long thresholds grow by
                          rel times the mean of |a| over their window, 0 <= rel < 1 */
} rrr_dobs_config_t;

typedef struct {
    rrr_dobs_config_t cfg;
    real_t h;                /* the tick [s] */
    real_t k1, k2, k3;       /* the observer's gains per tick: 3 wo h, 3 wo^2 h, wo^3 h */
    real_t ks, kl;           /* the low-passes' steps: h / slow_time, h / long_time */
    real_t th[RRR_NLEG], w[RRR_NLEG], d[RRR_NLEG];
    real_t d_slow[RRR_NLEG]; /* d through a first-order low-pass of slow_time: the quantisation's
                                jitter averages out, a steady torque the motion does not show stays */
    real_t a[RRR_NLEG];  /* the model's acceleration for the tick ahead */
    real_t a_slow[RRR_NLEG]; /* |a| through the same low-pass as d_slow */
    real_t d_long[RRR_NLEG], a_long[RRR_NLEG]; /* d and |a| through the long low-pass */
    int started;
    uint32_t settle;     /* ticks left before d is judged (after a start or a reset) */
} rrr_dobs_t;

/* wo > 0 with wo h <= 0.2; slow_time >= h; d_max, slow_max >= 0; 0 <= rel < 1. */
rrr_err_t rrr_dobs_init(rrr_dobs_t *o, const rrr_dobs_config_t *cfg, real_t h);

/* Start again from the next reading (the observer converges within its settling time). */
void rrr_dobs_reset(rrr_dobs_t *o);

/* One tick: correct with the reading theta (the voltages u_prev applied over the tick that
 * ended, zero when the outputs were off), then predict the next tick from this tick's state
 * (d, the reduced model's terms at (theta, yhat) moving with (thetadot, yhat_dot):
 * rrr_dyn_terms) and the voltages u being written now.
 * RRR_E_DRIVE_RESIDUAL with *joint (0..2) on any of the three tests above. */
rrr_err_t rrr_dobs_update(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d,
                          const real_t theta[RRR_NLEG], const real_t thetadot[RRR_NLEG],
                          const real_t u[RRR_NLEG], int *joint);

/* The loop missed `missed` tick boundaries after this tick's update; the HAL held the voltages u
 * over them. The prediction goes on across them tick by tick, from the same model terms d (the
 * pose moves little in a few ticks) with the damping at the observer's own velocity, so the next
 * update corrects a prediction for the time that really passed. missed <= RRR_DOBS_GAP_MAX, else
 * the observer starts again (a gap too long to predict across). */
#define RRR_DOBS_GAP_MAX 1000u
rrr_err_t rrr_dobs_skip(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d,
                        const real_t thetadot[RRR_NLEG], const real_t u[RRR_NLEG], uint32_t missed);

#endif
