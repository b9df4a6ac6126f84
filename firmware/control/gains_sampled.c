/* gains_sampled.c - are the gains stable for the loop as it is sampled? (gains_sampled.h). */
#include "control/gains_sampled.h"

#define MARGIN RR(2.0) /* the gain margin asked for */

/* Written so that nothing small is compared against 1 (float, and Q12.19 where h^3 is below the
 * step): the conditions are divided through by powers of h where that keeps them exact. */
real_t rrr_pd_damping(const rrr_pd_gains_t *g, const rrr_model_t *m, int i)
{
    const real_t M = rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]);
    return rr_div(rr_add(g->Kd[i], rrr_model_ds(m, i)), rr_mul(RR(2.0), rr_sqrt(rr_mul(g->Kp[i], M))));
}

rrr_err_t rrr_pd_check_damping(const rrr_pd_gains_t *g, const rrr_model_t *m)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (!(rrr_pd_damping(g, m, i) >= RRR_PD_ZETA_MIN))
            return RRR_E_GAINS;
    return RRR_OK;
}

/* e^-x for x >= 0: (e^-(x/16))^16, the inner one by its Taylor series to the fourth power (within
 * 1.3 % up to x = 10), and 0 from x = 10 (below 5e-5) */
static real_t exp_neg(real_t x)
{
    if (!(x < RR(10.0)))
        return RR(0.0);
    const real_t y = rr_mul(x, RR(0.0625));
    real_t e = rr_sub(
        RR(1.0),
        rr_mul(y, rr_sub(RR(1.0),
                         rr_mul(y, rr_sub(RR(0.5), rr_mul(y, rr_sub(RR(0.166666667), rr_mul(y, RR(0.0416666667)))))))));
    for (int k = 0; k < 4; k++)
        e = rr_mul(e, e);
    return e;
}

real_t rrr_pd_lag(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t kmin, int i)
{
    const real_t z = rrr_pd_damping(g, m, i);
    if (!(z < RR(1.0)) || !(g->Kp[i] > RR(0.0)))
        return RR(0.0); /* no overshoot */
    const real_t M = rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]);
    const real_t w = rr_sqrt(rr_div(g->Kp[i], M));
    const real_t q = rr_div(kmin, w); /* w / sqrt(kmin^2 + w^2) = 1 / sqrt(1 + q^2) */
    if (!(q < RR(60.0)))
        return RR(0.0); /* below 1/60 of the overshoot, which is below 1 */
    const real_t trail = rr_div(RR(1.0), rr_sqrt(rr_add(RR(1.0), rr_mul(q, q))));
    const real_t overshoot = exp_neg(rr_div(rr_mul(RR(3.14159265358979), z), rr_sqrt(rr_sub(RR(1.0), rr_mul(z, z)))));
    return rr_mul(overshoot, trail);
}

rrr_err_t rrr_pd_check_bandwidth(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t kmin)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (!(rrr_pd_lag(g, m, kmin, i) <= RRR_PD_LAG_MAX))
            return RRR_E_GAINS;
    return RRR_OK;
}

static rrr_err_t pd_sampled_joint(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, int i)
{
    const real_t M = rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]); /* joint i's smallest inertia */
    /* with the margin (2a, 2b): a > 0, a < 2b <=> Kp h < 2 Kd, b < 2 <=> 2 Kd h < 2 M */
    const real_t kph = rr_mul(g->Kp[i], h), kdh = rr_mul(g->Kd[i], h);
    if (!rr_isfinite(kph) || !rr_isfinite(kdh))
        return RRR_E_NONFINITE;
    if (!(g->Kp[i] > RR(0.0)) || !(kph < rr_mul(RR(2.0), g->Kd[i])) || !(rr_mul(MARGIN, kdh) < rr_mul(RR(2.0), M)))
        return RRR_E_GAINS_RATE;
    return RRR_OK;
}

rrr_err_t rrr_pd_check_sampled(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        const rrr_err_t err = pd_sampled_joint(g, m, h, i);
        if (err != RRR_OK)
            return err;
    }
    return RRR_OK;
}

/* One joint's loop on the unit double integrator, v = -kp e - kd w^ - ki z with w^ the tracking
 * loop's velocity and z the error's integral (gains_sampled.h): 1 when stable at the tick, 0 when
 * not, -1 for a NaN or an overflow. ki = 0 (the PD) drops the integral's pole at z = 1. */
static int velocity_loop_stable(real_t kp, real_t kd, real_t ki, real_t h, real_t wb)
{
    const real_t s = rr_mul(RR(0.5), rr_mul(wb, h));
    const real_t s2 = rr_mul(s, s), s3 = rr_mul(s2, s), s4 = rr_mul(s3, s);
    const real_t al = rr_div(rr_div(kp, wb), wb), be = rr_div(kd, wb), ga = rr_div(rr_div(rr_div(ki, wb), wb), wb);
    if (!rr_isfinite(al) || !rr_isfinite(be) || !rr_isfinite(ga))
        return -1;
    const real_t as = rr_mul(al, s);
    /* the coefficients of W^1 .. W^5 (gains_sampled.h), each with ga's share */
    const real_t r1 = rr_sub(rr_add(rr_mul(RR(2.0), al), be), as);
    const real_t r2 = rr_sub(rr_sub(rr_add(RR(1.0), al), rr_mul(RR(4.0), as)), rr_mul(al, s2));
    const real_t r3 =
        rr_sub(rr_add(rr_add(rr_sub(RR(2.0), as), rr_mul(RR(2.0), rr_mul(al, s2))), rr_mul(al, s3)), rr_mul(be, s2));
    const real_t r4 = rr_sub(rr_sub(RR(1.0), rr_mul(RR(2.0), s)), s2);
    if (!(ga > RR(0.0))) { /* the PD: r1 .. r4 are a quartic's, r0 = al (W divided out) */
        const real_t r0 = al;
        if (!(r0 > RR(0.0)) || !(r1 > RR(0.0)) || !(r2 > RR(0.0)) || !(r3 > RR(0.0)) || !(r4 > RR(0.0)))
            return 0;
        const real_t d2 = rr_sub(rr_mul(r3, r2), rr_mul(r4, r1));
        return d2 > RR(0.0) && rr_mul(r1, d2) > rr_mul(rr_mul(r3, r3), r0);
    }
    /* with the integral: q0 + q1 W + ... + q5 W^5 */
    const real_t q0 = ga;
    const real_t q1 = rr_add(al, rr_mul(rr_mul(RR(2.0), ga), rr_sub(RR(1.0), s)));
    const real_t q2 = rr_add(r1, rr_mul(ga, rr_sub(RR(1.0), rr_mul(RR(6.0), s))));
    const real_t q3 =
        rr_add(r2, rr_mul(ga, rr_add(rr_sub(rr_mul(RR(2.0), s3), rr_mul(RR(2.0), s)), rr_mul(RR(6.0), s2))));
    const real_t q4 = rr_sub(r3, rr_mul(ga, rr_sub(rr_add(s4, rr_mul(RR(2.0), s3)), s2)));
    const real_t q5 = r4;
    if (!(q0 > RR(0.0)) || !(q1 > RR(0.0)) || !(q2 > RR(0.0)) || !(q3 > RR(0.0)) || !(q4 > RR(0.0)) || !(q5 > RR(0.0)))
        return 0;
    /* Routh's first column, each entry multiplied by the positive ones before it: B1 = q4 q3 - q5 q2,
     * B2 = q4 q1 - q5 q0, C1 = B1 q2 - q4 B2, and C1 B2 > B1^2 q0 */
    const real_t B1 = rr_sub(rr_mul(q4, q3), rr_mul(q5, q2));
    const real_t B2 = rr_sub(rr_mul(q4, q1), rr_mul(q5, q0));
    if (!(B1 > RR(0.0)))
        return 0;
    const real_t C1 = rr_sub(rr_mul(B1, q2), rr_mul(q4, B2));
    if (!rr_isfinite(C1))
        return -1;
    return C1 > RR(0.0) && rr_mul(C1, B2) > rr_mul(rr_mul(B1, B1), q0);
}

rrr_err_t rrr_pid_check_velocity_loop(const rrr_pid_gains_t *g, real_t h, real_t wb)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        const int ok = velocity_loop_stable(g->Kp[i], g->Kd[i], g->Ki[i], h, wb);
        if (ok < 0)
            return RRR_E_NONFINITE;
        if (!ok)
            return RRR_E_GAINS_RATE;
    }
    return RRR_OK;
}

static rrr_err_t pd_velocity_joint(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, real_t wb, int i)
{
    /* with a gain margin of 2, as the sampled check: the loop stable at twice Kp and Kd */
    const real_t M = rr_mul(RR(0.5), rrr_model_joint_inertia_min(m, i));
    const int ok = velocity_loop_stable(rr_div(g->Kp[i], M), rr_div(g->Kd[i], M), RR(0.0), h, wb);
    return ok < 0 ? RRR_E_NONFINITE : (ok ? RRR_OK : RRR_E_GAINS_RATE);
}

rrr_err_t rrr_pd_check_velocity_loop(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, real_t wb)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        const rrr_err_t err = pd_velocity_joint(g, m, h, wb, i);
        if (err != RRR_OK)
            return err;
    }
    return RRR_OK;
}

rrr_err_t rrr_pd_check_joint(const rrr_pd_gains_t *g, const rrr_model_t *m, real_t h, real_t wb, real_t kmin, int i)
{
    if (!rr_isfinite(g->Kp[i]) || !rr_isfinite(g->Kd[i]))
        return RRR_E_NONFINITE;
    if (!(g->Kp[i] > RR(0.0)) || !(g->Kd[i] > RR(0.0)))
        return RRR_E_GAINS;
    rrr_err_t err = pd_sampled_joint(g, m, h, i);
    if (err == RRR_OK)
        err = pd_velocity_joint(g, m, h, wb, i);
    if (err != RRR_OK)
        return err;
    return rrr_pd_damping(g, m, i) >= RRR_PD_ZETA_MIN && rrr_pd_lag(g, m, kmin, i) <= RRR_PD_LAG_MAX ? RRR_OK
                                                                                                     : RRR_E_GAINS;
}

rrr_err_t rrr_pid_check_sampled(const rrr_pid_gains_t *g, real_t h)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        /* a = 2 Kp h^2, b = 2 Kd h, c = 2 Ki h^3 (the margin in the 2s); u = b - a/2 + c/2 is
         * p0 + 1, w = 2 - b - a/2. Jury: c > 0; b < 2; 0 < u < 2; and |p0^2 - 1| > |p0 p2 - p1|,
         * which is u (2 - u) > |c - u (b + a/2 - 2)|, and for w > 0 exactly u (a - c/2) > c, or
         * divided by 2 h^2 u: Kp - Ki h / 2 > Ki h / u (every term within Q12.19's range). */
        const real_t kih = rr_mul(g->Ki[i], h);
        const real_t a = rr_mul(MARGIN, rr_mul(rr_mul(g->Kp[i], h), h));
        const real_t b = rr_mul(MARGIN, rr_mul(g->Kd[i], h));
        const real_t c = rr_mul(MARGIN, rr_mul(rr_mul(kih, h), h));
        const real_t ha = rr_mul(RR(0.5), a);
        const real_t u = rr_add(rr_sub(b, ha), rr_mul(RR(0.5), c));
        const real_t w = rr_sub(rr_sub(RR(2.0), b), ha);
        if (!rr_isfinite(kih) || !rr_isfinite(u) || !rr_isfinite(w))
            return RRR_E_NONFINITE;
        if (!(g->Ki[i] > RR(0.0)) || !(b < RR(2.0)) || !(u > RR(0.0)) || !(u < RR(2.0)))
            return RRR_E_GAINS_RATE;
        int jury;
        if (w > RR(0.0))
            jury = rr_sub(g->Kp[i], rr_mul(RR(0.5), kih)) > rr_div(kih, u);
        else
            jury = rr_mul(u, rr_sub(RR(2.0), u)) > rr_fabs(rr_add(c, rr_mul(u, w)));
        if (!jury)
            return RRR_E_GAINS_RATE;
    }
    return RRR_OK;
}
