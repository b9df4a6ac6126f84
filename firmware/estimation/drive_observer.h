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
 *     |d|      > d_max + rel s_fast + f_fast + q_fast       (fast: a large torque that moves nothing)
 *     |d_slow| > slow_max + rel s_env + f_env + q_slow      (0.1 s means of d and of s's envelope)
 *     |d_long| > long_max + rel s_long + f_long + q_long    (1 s means: a small steady torque)
 * (f the Coulomb friction's bound as it reaches the joint, below; 0 for a robot without it; q the
 * readings' quantisation, below).
 * And a fourth, the still test: while a reading does not change, the model's open loop from the
 * last change (the observer's velocity and disturbance then, the model's acceleration since)
 * says how far the joint must have moved at least,
 *     L = |x| - U - dv t,   U = the double integral of rel s + d_max + f since,
 *     dv = |w - thetadot - lag|
 *          + (0.5 / wo + 0.74 / wb) (rel |s_fast - s_slow| + d_max + 2 f_fast),
 * (the acceleration's uncertainty over the time t, and the velocity's then: the two estimates'
 * disagreement and the observer's lag to a recent change; when thetadot is the sensing's
 * tracking loop at wb (sense.h; lag and wb are 0 when the HAL measures velocity), less that
 * loop's lag under jerk, predicted from the observer's acceleration through its s / (s + wb)^2,
 * plus that prediction's error to what the acceleration misses, 2 / (e wb) of it: at a fast
 * move's end the lag alone was 0.6 rad/s), or the last velocity fix (below) carried on by the
 * model when it is known better; L beyond two counts and six times
 * the reading's noise (from the readings' second difference over 0.1 s, where a smooth motion
 * leaves h^2 a and a frozen counter nothing: a noisy encoder widens the tests, it does not trip
 * them) with the reading unchanged is a
 * counter that froze (or a joint held): it is caught in a few ticks at any speed, however large
 * the model's terms (where the tests on d must wait for rel s). The drift test is the same bound
 * on |reading - (reading then + x)| over windows of 25 ms: a joint whose motion leaves what the
 * model allows (an open motor: the drive's whole acceleration missing) is caught by its position,
 * without the observer's lag. The still mean: while a reading does not change, the velocity the
 * model cannot explain since the change, the integral of d, may not exceed the velocity's
 * uncertainty then (dv, with slow_max for d_max: what d may still lag is bounded by the slow test
 * that has not tripped, not the fast one), long_max and f integrated over that time, and rel
 * times the model's terms integrated over it with their signs,
 * sum_j |int M_theta^-1_ij B_s,j u_j| + |int M_theta^-1_ij n_j| (from one slow_time on). A
 * model error is a constant factor on each term (a robot's masses and drive constants do not
 * change, and its pose hardly does while a reading is still), so its integral
 * is within rel of the terms' signed integrals: chatter of the voltages that averages out widens
 * nothing, unlike s. It is the long test over the still period alone: a counter
 * that freezes at the end of a move, under the small steady voltage that then moves the joint
 * at u / (Ke r) unseen, is not hidden by the move's large terms in the 1 s mean (which trips
 * it only seconds later: 6 to 13 mm of drift in the gains campaign of tools/README.md).
 * It is judged twice: from the change, and from the tick of the period whose start leaves the
 * least slack (restarted whenever a start there, its allowance for the velocity with the
 * tracking loop's quantisation vq added, would leave less than the running one has left). At a
 * fast move's end the change's allowance is about 0.08 rad/s, the observer's lag to the move; a
 * few tens of milliseconds later the velocity fix over the still readings, and the observer
 * settled on them, know it to 0.03. A counter frozen 40 ms after a 0.1 s move (`--scenario pd
 * --move 0.1 --inject encoder-stuck:2@0.14`), whose joint the other legs then drag at up to
 * 0.1 rad/s, was caught at 0.519 s with 10.3 mm from the change alone; at 0.318 s with 1.9 mm.
 * The torque anchor: the three joints' open loop from one tick (at rest, the motion's last quiet
 * tick; the velocities then known to dv), its deviation from the readings mapped into torque,
 * T = M_theta (reading - reading then - x), and judged per leg j against rel of leg j's own terms
 * integrated twice, rel (|B_s,j u_j| + |n_j|) + F_c,j (the leg's own friction bound), with d_max,
 * dv t and the readings' noise through M_theta's row. The joint-space tests allow rel of every term
 * reaching a joint through the coupling (s_i); in a saturated start the other legs' terms are the
 * larger part of s_i, and an open motor, which removes its own leg's whole drive term, hides in
 * them. In torque space the missing term is its leg's own. The anchors start from the motion's last
 * quiet tick and then every TANCHOR_TIME / RRR_DOBS_ANCHORS (6 ms) while it moves, each for
 * TANCHOR_TIME (30 ms), so that a fault mid-motion meets an anchor that began just before it, not
 * one whose allowance has grown since the start. A mid-motion anchor needs the velocity at its
 * start: the observer's is known to dv, about 0.5 rad/s in a fast motion (the sensing's lag under
 * acceleration, the observer's to the terms' change); the velocity fix knows it better, from the
 * readings over a window of T against the model's motion over it,
 *     v = (reading - reading then - x_model) / T + v_model,
 * whose error, through M_theta per leg, is both readings' noise through M divided by T and the
 * leg's own torque uncertainty (with F_c,j) weighted by tau / T over the window (it enters once
 * integrated less twice integrated over T: half of it times T when steady), dp_j, in the torque
 * space where the anchor judges it (in joint space the coupling of the other legs' terms would
 * widen it again, about 0.2 to 0.3 rad/s against 0.1 through the leg's own). The anchor takes the
 * fix or the observer, whichever is known better summed over the legs. A fix is made every
 * VFIX_TIME (4 ms) from the best window ending there: the last 4 ms alone or joined with the ones
 * before it, up to RRR_DOBS_VWINS (32 ms), whichever's error summed over the joints is least (the
 * readings' share falls as 1 / T, the model's grows with T): about 4 ms in a fast motion, 14 ms as
 * a move settles (0.06 rad/s against 0.11 at 4 ms), 32 ms near rest. The still mean starts on the
 * fix too when it knows the velocity better (the observer's w, then, off by |w - v| and the fix's
 * error). A counter frozen 10 ms after a 0.1 s move (`--scenario pd --move 0.1 --inject
 * encoder-stuck:2@0.11`) was caught at 0.231 s with 21 mm when the fix added both integrals'
 * bounds and read 4 ms; at 0.122 s with 0.08 mm now.
 * `--scenario pd --inject motor-open:2@0.0115` is caught at 35 ms with 4.4 mm (67 ms and
 * 10.4 mm with the joint-space tests alone); two motors opening 47 ms into the step, 2.9 mm
 * (10.4).
 * rel is the model's relative uncertainty (a real robot's inertias, torque constant and
 * resistance are known to a few per cent; 0.25 allows a quarter), and s the size of the
 * model's terms reaching each joint, sum_j |M_theta^-1|_ij (|B_s,j u_j| + |n_j|), which such an error scales (an
 * inertia error by the net a, a drive constant's by the drive's share, a damping error by n's):
 * s_fast is its envelope (it follows s up at once and decays over 3 / wo, the lag of d), s_slow
 * and s_long its means, and the slow test's scale the envelope's mean (d_slow lags as d does). A model that is wrong by less than rel in every term never trips (the
 * robustness table, rrr-robustness, checks +-10 %), while a torque that moves nothing (d = -a,
 * a frozen counter; d = -M_theta^-1 B_s u, an open motor) trips once it passes the absolute
 * threshold by rel s and the friction's bound. No gravity or load can hold a joint of this
 * horizontal robot still against its drive, and friction only up to its bound: a steady torque
 * beyond it that moves nothing is a counter that froze while its joint drifts, a motor that
 * opened, or a joint held by something.
 *
 * Coulomb friction (the model's coulomb[j], F_c,j [N m], the robot file's friction.coulomb): a
 * torque of at most F_c,j against leg j's motion, and anything within +-F_c,j while it sticks,
 * which a does not contain. It is allowed for, not predicted: an unmodelled torque on leg j of
 * at most F_c,j reaches joint i as at most
 *     f_i = sum_j |M_theta^-1_ij| F_c,j,
 * and every absolute allowance gains it where d_max stands: f's envelope (f_fast, as s_fast: d
 * holds the friction of the last 3 / wo, reached through the (s + wo)^3 response, which has no
 * overshoot) and that envelope's 0.1 s and 1 s means (f_env, f_long) in the tests on d; f in the
 * acceleration's uncertainty of the still, drift and anchored tests and of the velocity fix;
 * 2 f_fast in dv (the friction may have reversed within the observer's lag: from +f to -f);
 * f's integral in the still mean; F_c,j itself per leg in torque space (the torque anchors, the
 * fix's per-leg uncertainty), where it is the leg's own torque. Predicting it instead,
 * a -= M_theta^-1 F_c sign(thetadot) smoothed, would narrow the allowance only while every
 * joint's sign is known, at speeds beyond the velocity's uncertainty (dv, 0.5 rad/s in a fast
 * motion): at rest, at a start and at a reversal the friction is anything within the bound and
 * the allowance is the whole f again, and those are the still test's periods, the anchors'
 * starts and a move's end, where the tests catch what they catch. F_c is also a bound, not an
 * identified value (friction changes with temperature, load and wear): a prediction at a
 * value it does not have is a bias that an allowance of the same size would have to cover.
 * The price, physical: a torque within the bound that moves nothing is a joint the friction
 * holds, to the model as to anyone, so a fault whose missing torque is within f (a counter that
 * freezes or a motor that opens at rest, under the few mV that hold a pose) is left to the hold
 * probe (probe.h) and the stale check. At the paper's poses f is 0.56 to 0.72 rad/s^2 per N m
 * (d_max 0.8). A robot whose friction exceeds its stated bound trips these tests: the plant of
 * paper.yaml with 0.1 N m against a model without it trips the PD step at 1.4 s, with 1 N m
 * against a bound of 0.5 at 0.65 s (0.7 holds); a robot file must state its friction's bound
 * (robots/README.md).
 *
 * The readings' quantisation (q): a reading is its count's middle, within rpc / 2 of the angle,
 * and d answers the readings through the observer, so the quantisation alone moves d by up to the
 * L1 norm of that answer times rpc / 2: q_fast = 0.33 wo^2 rpc, the means over T by 0.3 wo rpc /
 * T (q_slow, q_long), the integral of d over a still period by 0.27 wo rpc (the still mean); and
 * the velocity the observer starts on, the tracking loop's, is off by up to vq = qv rpc / 2
 * (sense.h: 0.79 wb rpc / 2 at wb h = 0.2, 0 at the loop's first reading). The start's
 * error goes through the observer's own error dynamics (sx, sv, sd: what d spends removing it,
 * whose integral is that error) into q_fast (|sd|), the means (|sd| through their low-passes) and
 * the still mean (|sv| at the period's start). At the default 100,000 counts a turn these are
 * 0.05, 0.009 and 0.0009 rad/s^2 (6 %, 24 % and 9 % of d_max, slow_max, long_max); at 4,096 counts
 * 1.3, 0.23 and 0.023. Before them a coarse encoder tripped the means: after homing, where the
 * observer started on a velocity 0.09 rad/s off (4,000 counts), the 1 s mean 20 to 80 ms into a
 * move, and from rest the still mean at its first judgement, on a joint that moved less than a
 * count while the model said it moved (67 of 1,500 random runs at 2,000 to 20,000 counts).
 *
 * The absolute thresholds were set at about three times the nominal peaks that
 * tests/test_campaign.c measures and prints (both laws, ideal and encoder sensing, 500 Hz to
 * 20 kHz, other poses, moves, circles, seeds): with the relative terms those peaks are now far
 * below them (|d| beyond rel s_fast 0.005 to 0.07, the means' 0.01 to 0.017 and 0.001 to
 * 0.0017 rad/s^2). What the observer cannot see: a fault while the drive does nothing costs
 * nothing until it does; a counter that freezes while its drive asks for almost nothing, and
 * whose joint moves less than the still test's uncertainty, drifts slowly until the means or
 * the stale check see it (README, safety).
 */
#ifndef RRR_DRIVE_OBSERVER_H
#define RRR_DRIVE_OBSERVER_H

#include <stdint.h>

#include "robot/dynamics.h"

typedef struct {
    real_t wo;        /* observer bandwidth [rad/s] */
    real_t d_max;     /* the fault threshold on |d| [rad/s^2] (0: not judged, nor the still and
                         drift tests) */
    real_t slow_time; /* time constant of d's slow mean [s] */
    real_t slow_max;  /* the fault threshold on |slow mean of d| [rad/s^2] (0: not judged) */
    real_t long_time; /* time constant of d's long mean [s] (>= slow_time) */
    real_t long_max;  /* the fault threshold on |long mean of d| [rad/s^2] (0: not judged) */
    real_t rel;       /* the model's relative uncertainty: each threshold grows by rel times the
                         size of the model's terms over its window, 0 <= rel < 1 */
} rrr_dobs_config_t;

/* One joint's model open loop since a reference (the still and drift tests): the reading then,
 * the motion x and velocity v from (w, d) then under the model's accelerations, the velocity's
 * uncertainty then, the largest unexplained acceleration since integrated once and twice, and
 * the time since. */
typedef struct {
    real_t theta, x, v, dv, uv, ux, t;
} rrr_dobs_openloop_t;

/* One still mean (the still test's integral of d): since its start, the integral of d, that of
 * the friction's bound f, and the signed integrals of each term reaching the joint, M_theta^-1_ij
 * B_s,j u_j and M_theta^-1_ij n_j; the allowance for the velocity then, and the time since. */
typedef struct {
    real_t di, fi, dvm, t;
    real_t ib[RRR_NLEG], in[RRR_NLEG];
} rrr_dobs_smean_t;

/* One torque anchor: the three joints' open loop from one tick (readings, motion, velocities and
 * their uncertainty then), and per leg its torque uncertainty integrated once and twice. */
typedef struct {
    real_t theta[RRR_NLEG], x[RRR_NLEG], v[RRR_NLEG], dv[RRR_NLEG], uv[RRR_NLEG], ux[RRR_NLEG], t;
    real_t dp[RRR_NLEG]; /* the start velocity's uncertainty per leg, through M_theta [N m s] */
    int on;
} rrr_dobs_tanchor_t;

/* One velocity fix window: the readings at its start, the model's motion (x, v) and the joints'
 * and legs' uncertainties integrated twice and once since, and its length. */
typedef struct {
    real_t theta0[RRR_NLEG], xa[RRR_NLEG], va[RRR_NLEG], ux[RRR_NLEG], uv[RRR_NLEG], t;
    real_t pux[RRR_NLEG], puv[RRR_NLEG]; /* per leg: its torque uncertainty integrated twice, once */
} rrr_dobs_vwin_t;

/* The velocity fix's windows kept: the one running and the last ones that ended, which joined
 * with it make windows of 1 to RRR_DOBS_VWINS short windows. */
#define RRR_DOBS_VWINS 8

/* Torque anchors at once, started a window / RRR_DOBS_ANCHORS apart while the robot moves. */
#define RRR_DOBS_ANCHORS 5

typedef struct {
    rrr_dobs_config_t cfg;
    real_t h;                         /* the tick [s] */
    real_t k1, k2, k3;                /* the observer's gains per tick: 3 wo h, 3 wo^2 h, wo^3 h */
    real_t ks, kl, kf;                /* the low-passes' steps: h / slow_time, h / long_time, wo h / 3 */
    real_t qk_fast, qk_slow, qk_long; /* the readings' quantisation on d and its means, per wo rpc */
    real_t th[RRR_NLEG], w[RRR_NLEG], d[RRR_NLEG];
    real_t d_slow[RRR_NLEG]; /* d through a first-order low-pass of slow_time: the quantisation's
                                jitter averages out, a steady torque the motion does not show stays */
    real_t a[RRR_NLEG];      /* the model's acceleration for the tick ahead */
    real_t s[RRR_NLEG];      /* the size of its terms, |M^-1 B_s u| + |M^-1 n| */
    real_t f[RRR_NLEG];      /* the Coulomb friction's bound reaching joint i, sum_j |M^-1_ij| F_c,j */
    real_t fc[RRR_NLEG];     /* and per leg, F_c,j (the model's, at the last prediction) [N m] */
    /* the motion since the reading last changed, the model's open loop (the still test) */
    rrr_dobs_openloop_t still[RRR_NLEG];
    /* the still means: [0] since the same change, [1] since the tick in that still period whose
       start was the tightest (rrr_dobs_smean_t) */
    rrr_dobs_smean_t smean[RRR_NLEG][2];
    /* the prediction's M_theta^-1 and per-joint terms B_s,j u_j and n_j: the still mean's terms
       are formed from them for the joints whose reading is still */
    real_t minv[RRR_NLEG * RRR_NLEG], fb[RRR_NLEG], fn[RRR_NLEG];
    /* the same from the start of a window of DRIFT_TIME, against the reading (the drift test) */
    rrr_dobs_openloop_t drift[RRR_NLEG];
    /* the same from the last tick whose velocity was known at least as well as the open loop
       knows it now (the anchored test) */
    rrr_dobs_openloop_t anchor[RRR_NLEG];
    /* the torque anchors, staggered (RRR_DOBS_ANCHORS) */
    rrr_dobs_tanchor_t ta[RRR_DOBS_ANCHORS];
    /* the velocity fix: the readings over short windows (VFIX_TIME) against the model's motion,
       the running one (win[head]) and the last ones that ended (a ring), and the last fix made
       over the best of them joined */
    struct {
        rrr_dobs_vwin_t win[RRR_DOBS_VWINS];
        uint32_t head, kept;              /* the running window, and how many before it have ended (< RRR_DOBS_VWINS) */
        real_t v[RRR_NLEG], dv[RRR_NLEG]; /* the velocity at the last fix and its uncertainty */
        real_t dp[RRR_NLEG];              /* and that uncertainty per leg through M_theta [N m s] */
        int valid;                        /* the windows run (after a start or a gap: from the next tick) */
        int fresh;                        /* a fix was made at this tick */
        int have;                         /* a fix was made since the windows last started */
    } vf;
    real_t rpc;     /* the reading's resolution [rad] (the caller's, from the HAL) */
    real_t wb;      /* the bandwidth of the tracking loop thetadot comes from [rad/s] (the
                                          caller's, sense.h), 0 when the HAL measures the velocity */
    int terms_at_w; /* 1: the caller takes the terms' n at the observer's velocity w as the last
                       prediction left it (rrr_dyn_n_at), not at thetadot; 0 by default */
    real_t wres;    /* the observer's velocity resolution in the numeric type: an angle's step per tick [rad/s] */
    real_t vq;      /* how far thetadot may be off from the readings' quantisation [rad/s]
                                                (the caller's, sense.h's qv rpc / 2): where the observer starts */
    real_t lag_x[RRR_NLEG], lag_v[RRR_NLEG]; /* that loop's error under the observer's acceleration: its
                                                velocity's lag (v - thetadot) predicted */
    real_t e2[RRR_NLEG];               /* the readings' second difference, less the model's h^2 a, squared, through
                                          the slow low-pass: 6 sigma^2 of the reading's noise [(2^-10 rad)^2] */
    real_t r1[RRR_NLEG], r2[RRR_NLEG]; /* the last two readings */
    real_t s_fast[RRR_NLEG];           /* s's envelope: up at once, down over 3 / wo */
    real_t s_slow[RRR_NLEG];           /* s through the same low-pass as d_slow */
    real_t s_env[RRR_NLEG];            /* s_fast through it, the slow test's scale: d lags s by the observer's
                                          settling, the envelope by as much */
    real_t d_long[RRR_NLEG], s_long[RRR_NLEG]; /* d and s through the long low-pass */
    /* f's envelope (as s_fast), and the envelope through the slow and the long low-pass */
    real_t f_fast[RRR_NLEG], f_env[RRR_NLEG], f_long[RRR_NLEG];
    /* the start's velocity error through the observer's own error dynamics (the same for every
       joint): position, velocity and d of that error, |d| through the slow and the long low-pass */
    real_t sx, sv, sd, sd_slow, sd_long;
    int started;
    int relatch;      /* a gap was bridged: the still and drift tests start again */
    int anchor_fresh; /* the anchored test starts at the next judged tick (after a start) */
    uint32_t settle;  /* ticks left before d is judged (after a start or a reset) */
} rrr_dobs_t;

/* wo > 0 with wo h <= 0.2; slow_time >= h; d_max, slow_max >= 0; 0 <= rel < 1. */
rrr_err_t rrr_dobs_init(rrr_dobs_t *o, const rrr_dobs_config_t *cfg, real_t h);

/* The same checks alone (RRR_E_NONFINITE, RRR_E_CONFIG), without an observer to set up. */
rrr_err_t rrr_dobs_config_check(const rrr_dobs_config_t *cfg, real_t h);

/* Start again from the next reading (the observer converges within its settling time). */
void rrr_dobs_reset(rrr_dobs_t *o);

/* One tick: correct with the reading theta (the voltages u_prev applied over the tick that
 * ended, zero when the outputs were off), then predict the next tick from this tick's state
 * (d, the reduced model's terms at (theta, yhat) moving with (thetadot, yhat_dot):
 * rrr_dyn_terms) and the voltages u being written now.
 * RRR_E_DRIVE_RESIDUAL with *joint (0..2) on any of the three tests above. */
rrr_err_t rrr_dobs_update(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                          const real_t thetadot[RRR_NLEG], const real_t u[RRR_NLEG], int *joint);

/* The loop missed `missed` tick boundaries after this tick's update; the HAL held the voltages u
 * over them. The prediction goes on across them tick by tick, from the same model terms d (the
 * pose moves little in a few ticks) with the damping at the observer's own velocity, so the next
 * update corrects a prediction for the time that really passed. missed <= RRR_DOBS_GAP_MAX, else
 * the observer starts again (a gap too long to predict across). */
#define RRR_DOBS_GAP_MAX 1000u
rrr_err_t rrr_dobs_skip(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t thetadot[RRR_NLEG],
                        const real_t u[RRR_NLEG], uint32_t missed);

#endif
