/*
 * probe.h - the hold probe: a joint held with an unchanged reading must follow a small move.
 *
 * While the robot holds a pose, a counter that froze reads exactly what a joint at rest reads:
 * the law sees no error, drives almost nothing, and the joint drifts unseen under the others'
 * coupling (about 1 mm/s, without bound; the drive observer, drive_observer.h, cannot see a
 * motion its model does not ask for). The encoders alone close it: a joint driven for
 * probe_after (0.2 s) with an unchanged reading gets a probe, or for probe_after / 4 (50 ms)
 * when the reading last changed on its own (a motion, a settling: not under a probe, not the
 * period's first reading, and by half a count or more: an ideal reading's last digits are no
 * motion), since a counter that freezes just after a move leaves a joint
 * that was still moving (a joint that comes to rest by itself gets one probe, a 4-count nudge,
 * 50 ms after its last count; it then rests on changes the probe made and waits probe_after).
 * With 0.5 N m of friction a counter frozen 80 ms after a 0.1 s move drifts at 0.03 rad/s on a
 * drive the friction could hold: caught 0.44 s after the onset and 7.2 mm off with probe_after,
 * 0.29 s and 4.2 mm now (test_probe_holds_and_soft_loops). Its target moves by up to
 * PROBE_COUNTS counts, ramped over PROBE_RAMP: along the law's pull when the joint rests a
 * count or more off its target (a joint still settling then moves the probe's way: against the
 * pull, a soft loop's settling met the probe and missed the deadline, 3 of 1,465 nominal runs of
 * a seeded sweep), else in the direction opposite to its last probe. A
 * healthy joint follows, and its reading changes within the closed loop's settling (the law's
 * time constant tau, laws.h); then the probe returns to zero at the same rate. "Changed" is the
 * reading's value (a count, or an ideal sensor's angle, which a joint at rest still moves by its
 * last digits). A reading that does not change within PROBE_RAMP / 2 + tau + PROBE_MARGIN of
 * the probe's start is a frozen counter or a stuck joint: RRR_E_ENCODER with the joint's number.
 * Why that deadline: a first-order lag of time constant tau follows a ramp at least as well as
 * the ramp delayed by tau, so by half the ramp plus tau it has followed half the probe, 2
 * counts, where one changes the reading from anywhere within its count. The law's tau (laws.h)
 * bounds its error's response so that a linear joint M e'' + c e' + k e = k r does no worse:
 * over 3,000 random M, c and k (1e-4 to 10 kg m^2, 0.1 to 3,000 N m s, 1 to 3e5 N m), every one
 * had followed at least half the ramp by then (the least, 0.500, at a fast loop, where the
 * bound is the ramp's own half). The margin covers the velocity tracking's lag and a tick.
 * Until 2026-12 the deadline was PROBE_RAMP + 2 tau + PROBE_MARGIN (86 % of the probe), which
 * for a soft loop (the PD at Kp 144, Kd 87: tau 0.71 s) left a frozen counter unseen 0.84 s
 * longer.
 * The ramp is slow (4 counts in 0.1 s: 2.5 mrad/s, a lag of 2.5e-5 rad in an estimator of
 * K = 100): the estimate's error at rest in the PD scenario, the encoders' quantisation where
 * the joints rest (up to 1.6e-4 before the probe too), has an RMS over the last second of
 * 7.5e-5 in fixed point (4.6e-5 without the probe). In fixed point the offset comes from the
 * ramp's position in ticks: 4 counts / 400 ticks at 4 kHz is below Q12.19's step.
 *
 * Only holds are probed: a joint whose target moves (thetadot_d not 0: a move, a circle) gets
 * no probe, and one under way returns without a judgement, because the motion's own pull on
 * the joint may oppose the probe's (a joint that a move barely turns, held by friction, with a
 * coarse count: 4,096 counts, 0.86 N m, the target swinging 3.6 counts against the probe, missed
 * the deadline). The still and drift tests judge the joints under a motion; its ticks count
 * towards probe_after, so a joint whose reading has not changed for that long is probed in the
 * hold's first tick.
 *
 * What the hold gives for it: its target moves by at most PROBE_COUNTS counts (4 counts of the
 * paper's 100,000-count encoder: 0.25 mrad, about 0.05 mm at the platform), once per still
 * period of probe_after or more, at most every 0.4 s on a joint that rests exactly; a joint
 * whose reading changes on its own (a motion, a dither of one count) is never probed. With the
 * still and drift tests it sits this way: they judge the motion the drive asks for, the probe
 * makes the drive ask for some. The probe's motion is part of the target, so the tracking
 * checks see it as the law does; the branch check, which compares the estimate with the
 * trajectory's pose, takes it back out (supervision.c): with a coarse count near a pose where
 * the platform turns fast with a joint, a probe of 4 counts of 2,048 (12 mrad) is 0.04 rad of
 * platform orientation, and the check took it for another solution.
 *
 * Coulomb friction (the model's bound F_c, model.h) holds a joint still against any torque
 * within it, and leaves the law's error anywhere within +-F_c / k at rest (k the law's
 * stiffness on that joint, laws.h: Kp for the PD, Kp times the joint's least inertia for the
 * computed torque); 4 counts then move nothing (0.24 N m at the PD's Kp 950; and the drive
 * observer allows for the friction, drive_observer.h, so the probe is what catches a counter
 * that froze at rest). Each probe's amplitude gains F_c / k + s e0 (within 0 and 2 F_c / k), e0
 * the law's error (theta - theta_d) at its start and s its direction, so that the law's torque
 * at the probe's end is F_c + PROBE_COUNTS' worth in the probe's direction whatever the stuck
 * error: a healthy joint breaks away, and a frozen counter's joint is pushed no harder beyond
 * the friction than without it (twice F_c / k more, as a first try, cost a frozen counter at
 * rest 5.3 mm at 1 N m). Up to 34 counts more at 1 N m under the PD (2.1 mrad), 8.6 under the
 * PID; nothing without friction.
 */
#ifndef RRR_PROBE_H
#define RRR_PROBE_H

#include <stdint.h>

#include "robot/model.h"
#include "num/rrr_error.h"

#define PROBE_RAMP RR(0.1)                        /* [s] the probe's ramp, out and back */
#define PROBE_MARGIN RR(0.03)                     /* [s] beyond half the ramp and tau */
#define PROBE_COUNTS RR(4.0)                      /* the probe's amplitude in counts of the reading */
#define PROBE_IDEAL_RPC RR(6.283185307179586e-05) /* a reading without counts: 100,000 a turn */

typedef struct {
    uint32_t after, first, ramp, deadline; /* in ticks (rrr_probe_init); after 0: no probe */
    int started;                           /* last[] holds the previous reading */
    real_t last[RRR_NLEG];                 /* the previous reading [rad] */
    uint32_t wait[RRR_NLEG];               /* ticks driven since the reading last changed */
    uint8_t own[RRR_NLEG];                 /* the reading last changed on its own, not under a probe */
    uint32_t t[RRR_NLEG];                  /* ticks since the probe started (0: none) */
    uint8_t back[RRR_NLEG];                /* the reading changed: the probe returns */
    uint32_t k[RRR_NLEG];                  /* the ramp's position, 0 .. ramp ticks */
    int8_t sign[RRR_NLEG];                 /* the direction of the last probe */
    real_t offset[RRR_NLEG];               /* the target's offset now [rad] */
    real_t breakaway[RRR_NLEG];            /* F_c / k: the law's error the Coulomb friction holds [rad] */
    real_t extra[RRR_NLEG];                /* this probe's amplitude beyond PROBE_COUNTS' [rad] */
} rrr_probe_t;

/* after [s]: driven this long with an unchanged reading before a probe (0: never; the
 * configuration's probe_after, 0.2 s by default); tau [s]: the law's slowest time constant of
 * the joint error (laws.h); hz the tick rate; breakaway [rad] per joint, F_c / k: the most
 * joint error the Coulomb friction holds under the law (k its stiffness, laws.h; 0 without
 * friction). */
void rrr_probe_init(rrr_probe_t *p, real_t after, real_t tau, real_t hz, const real_t breakaway[RRR_NLEG]);

/* No probe; the still periods start again (ARM, a new motion, a fault). */
void rrr_probe_reset(rrr_probe_t *p);

/* One driving tick that covered n ticks: theta the readings, rpc their resolution [rad] (0 for
 * an ideal one), thetadot_d the target's own velocity (a joint is probed only while it is
 * exactly 0: a hold). Moves theta_d by the probes; RRR_E_ENCODER with *joint (0..2) when a
 * probed reading did not follow in time. */
rrr_err_t rrr_probe_update(rrr_probe_t *p, const real_t theta[RRR_NLEG], uint32_t n, real_t rpc,
                           real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG], int *joint);

#endif
