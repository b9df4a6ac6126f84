/*
 * gains_sampled.h - are the gains stable for the loop as it is sampled?
 *
 * The laws are designed in continuous time; the runtime computes them once a tick of h seconds
 * and holds the voltage until the next (zero-order hold). Per joint, with the joint's error
 * e = theta - theta_d, its rate and (PID) its integral z as the state, the sampled loop is
 *
 *   PD (5), joint inertia M:     M e'' = -Kp e - Kd e'          a = Kp h^2 / M, b = Kd h / M
 *   PID (8)-(9), linearised:     e''   = -Kp e - Kd e' - Ki z   a = Kp h^2,     b = Kd h,
 *                                                               c = Ki h^3
 *
 * held over the tick: e+ = e + h e' + h^2/2 v, e'+ = e' + h v, z+ = z + h e. In the scaled state
 * (e, h e', z / h) its characteristic polynomial is exactly
 *
 *   PD:  l^2 + (b + a/2 - 2) l + (1 - b + a/2)
 *   PID: l^3 + (b + a/2 - 3) l^2 + (3 - 2b + c/2) l + (b - a/2 - 1 + c/2)
 *
 * and the Jury criterion gives the exact conditions for every root inside the unit circle:
 * PD: 0 < a < 2b and b < 2; PID: c > 0, b < 2, |p0| < 1 and |p0^2 - 1| > |p0 p2 - p1|.
 * The check asks for that with a gain margin of 2 (the conditions hold for 2a, 2b, 2c), and takes
 * for M the smallest joint inertia there is, the rotor's reflected r^2 Jm (the links only add to
 * it): the fastest joint. The drive's own damping (back-emf) is left out, so the bound is on the
 * safe side. With the paper's gains this leaves room to spare: the PID's b = Kd h is 0.25 at 1 kHz
 * and 0.5 at 500 Hz against a limit of 1; the PD's Kp at 950 against about 1.2e5 at 500 Hz.
 */
#ifndef RRR_GAINS_SAMPLED_H
#define RRR_GAINS_SAMPLED_H

#include "control/control_pid.h"
#include "control/control_pd.h"

/* RRR_OK, or RRR_E_GAINS_RATE when a joint's sampled loop would be unstable with a gain margin of
 * 2 at the tick period h (RRR_E_NONFINITE for NaN or an overflow). */
rrr_err_t rrr_pd_check_sampled(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h);

/* The PD's joint loop M e'' + (Kd + D_s) e' + Kp e = 0 with M = r^2 Jm (the rotor's reflected
 * inertia, the fastest joint), the drive's back-emf damping D_s included: its damping ratio
 * zeta = (Kd + D_s) / (2 sqrt(Kp M)). Below RRR_PD_ZETA_MIN a step rings so hard that the
 * estimate cannot follow and the platform overshoots towards a singularity or the other
 * solution, or the saturated swing back trips the drive observer. On the paper's step alone,
 * over 1,948 random gain pairs the stability check accepts (Kp 10 to 10^4, Kd 1 to 10^3), it
 * faulted in 67 of the 252 below 0.25 and in 1 of the 1,696 above it, which set 0.25 first. On
 * steps to targets over the workspace (x 0.30 to 0.60, y 0.35 to 0.60, phi -0.3 to 0.4 from the
 * PD start; Kp 300 to 5,000, Kd 1 to 300, 1 kHz; 2,069 accepted runs), 107 of the 970 damped
 * 0.25 to 0.7 faulted (25 of 195 at 0.2 to 0.3, 8 of 147 at 0.5 to 0.6, 1 of 90 at 0.6 to 0.7),
 * none of the 1,099 from 0.7: a damping ratio of 0.7 is the textbook's well damped loop (5 %
 * overshoot), here of the fastest joint (the real joints, heavier, are damped less). The
 * paper's 950/120: 2.1. */
#define RRR_PD_ZETA_MIN RR(0.7)
real_t rrr_pd_damping(const rrr_pd_gains_t *g, const rrr_model_t *m, int i);
/* RRR_OK, or RRR_E_GAINS when a joint is damped below RRR_PD_ZETA_MIN (the PD law's model check,
 * laws.c, with the sampled one). */
rrr_err_t rrr_pd_check_damping(const rrr_pd_gains_t *g, const rrr_model_t *m);
/* The estimate's lag behind the same loop's ringing: the law acts on the estimate, which follows
 * the platform at the estimator's least rate kmin (its K, eq. 23), so at the loop's natural
 * frequency w = sqrt(Kp / M) it trails a motion by w / sqrt(kmin^2 + w^2) of it; the step rings
 * by its overshoot exp(-pi zeta / sqrt(1 - zeta^2)) (0 from zeta = 1). Their product, how much of
 * the step the estimate may trail by while the platform rings, is at most RRR_PD_LAG_MAX. Over
 * 12,000 random pairs (Kp 10 to 2 10^4, Kd 1 to 2 10^3) the paper's step faulted in 50 of the
 * 8,800 the other checks accept (near a singularity or on the other solution at 86 to 91 ms),
 * every one at a product from 0.227, and 100 ran at 0.2 or more: this refuses those 150 (a plain
 * bound w <= kmin refused 379 and let 6 of the faults through). RRR_OK, or RRR_E_GAINS. */
#define RRR_PD_LAG_MAX RR(0.2)
real_t rrr_pd_lag(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t kmin, int i);
rrr_err_t rrr_pd_check_bandwidth(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t kmin);
rrr_err_t rrr_pid_check_sampled(const rrr_pid_gains_t *g, real_t h);

/* The computed-torque PID's joint loop with the velocity it is given: the law's Kd acts on the
 * sensing's tracking-loop velocity (sense.h: bandwidth wb, kp = 2 wb, ki = wb^2), whose lag the
 * check above leaves out. Per joint, the sampled loop of the unit double integrator (held
 * acceleration), the tracking loop, the error's integral z and v = -Kp e - Kd w^ - Ki z must be
 * stable at the tick h. Its characteristic polynomial in the delta operator d = z - 1, mapped
 * onto the left half-plane by w = d / (2 + d) (the unit circle's inside) and scaled by
 * s = wb h / 2, w = s W, so that its coefficients stay of order one at any tick (the poles near
 * z = 1 of a fast tick are what a test in z loses to rounding), is, with alpha = Kp / wb^2,
 * beta = Kd / wb, gamma = Ki / wb^3 (derived with sympy from the loop's transition matrix, up to
 * a factor 32 s^5),
 *     q0 = gamma,  q1 = alpha + 2 gamma (1 - s),  q2 = r1 + gamma (1 - 6 s),
 *     q3 = r2 + gamma (2 s^3 + 6 s^2 - 2 s),  q4 = r3 - gamma (s^4 + 2 s^3 - s^2),  q5 = r4,
 * where without the integral (gamma = 0, one root W = 0 divided out: the PD's loop)
 *     r0 = alpha,  r1 = 2 alpha + beta - alpha s,  r2 = 1 + alpha - 4 alpha s - alpha s^2,
 *     r3 = 2 - alpha s + 2 alpha s^2 + alpha s^3 - beta s^2,  r4 = 1 - 2 s - s^2;
 * stable when every coefficient is positive and the Routh array's first column is: for the
 * quartic r3 r2 > r4 r1 and r1 (r3 r2 - r4 r1) > r3^2 r0; for the quintic B1 = q4 q3 - q5 q2 > 0,
 * C1 = B1 q2 - q4 (q4 q1 - q5 q0) > 0 and C1 (q4 q1 - q5 q0) > B1^2 q0. It agrees with the loop's
 * spectral radius in every random draw of tests/test_gains.c from 500 Hz to 20 kHz (Ki from 1 %
 * of (17)'s Kd Kp to all of it). Over 1,500 random PID sets (Kp 10 to 10^5, Kd 1 to 2 10^3, Ki 1
 * to 10^6) 200 of the 871 the other checks accepted faulted on the paper's circle (the voltage
 * saturated for too long), every one of them unstable here; the integral, left out at first, let
 * an outside seed's Kp 14576, Kd 24.4, Ki 281141 through (saturated at 3.3 s). No margin: with
 * the gains doubled the paper's 2850/250/100 would not pass. RRR_OK, or RRR_E_GAINS_RATE. */
rrr_err_t rrr_pid_check_velocity_loop(const rrr_pid_gains_t *g, real_t h, real_t wb);

/* The PD's joint loop with the velocity it is given, the same loop on the joint's least inertia
 * M (rrr_model_joint_inertia_min): M e'' = -Kp e - Kd w^, so the check above with Kp / M and
 * Kd / M (the drive's back-emf damping, which acts on the true velocity, left out: the safe
 * side). A loop whose natural frequency sqrt(Kp / M) nears the tracking loop's wb, or whose
 * Kd / M is beyond about 2 wb, is unstable with the tracked velocity, and the step ends in a
 * limit cycle at the voltage limit (Kp 5000, Kd 1000 at 2 kHz: 65 % of its ticks at the limit,
 * 1 mm off, never settling) or faults (Kp 5 10^4, Kd 200: the platform near a singularity at
 * 85 ms; Kd 5000 at 10 to 20 kHz: the voltage saturated for too long). With ideal sensing (a
 * measured velocity) the check is on the safe side. It asks for a gain margin of 2 (the loop
 * stable at twice Kp and Kd), as the sampled check does: stable pairs near the edge rang with the
 * tracked velocity, and its lag put the model's velocity terms so far off that the drive observer
 * tripped on large steps (Kp 15108 / Kd 233 at 1 kHz to 24084 / 220 at 5 kHz; docs/safety.md).
 * RRR_OK, or RRR_E_GAINS_RATE. */
rrr_err_t rrr_pd_check_velocity_loop(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, real_t wb);


/* Every PD check for joint i alone, as the runtime makes them (Kp, Kd > 0, the sampled loop, the
 * velocity loop, the damping and the lag bound at the estimator's least K kmin): RRR_OK, or the
 * first one's code. For the words of a refusal (sim/gains_words.h), which search the Kd that pass. */
rrr_err_t rrr_pd_check_joint(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, real_t wb, real_t kmin, int i);

#endif
