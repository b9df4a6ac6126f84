/* trajectory.c - desired platform motion x_d(t) and its joint-space image (trajectory.h). */
#include "control/trajectory.h"
#include <stddef.h>

/* EXCITE (trajectory.h): the time taken modulo the period first, so that n w t stays within
 * 18 pi (Q12.19's range holds 4096) however long the run */
RRR_COLD RRR_NOINLINE static void excite(const rrr_traj_spec_t *s, real_t t, real_t x[RRR_NLEG], real_t xd[RRR_NLEG],
                                         real_t xdd[RRR_NLEG])
{
    const real_t period = rr_div(rr_mul(RR(2.0), RR_PI), s->omega);
    const real_t turns = rr_floor(rr_div(t, period));
    const real_t wt = rr_mul(s->omega, rr_sub(t, rr_mul(turns, period)));
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t a = rr_div(j < 2 ? s->radius : s->phi, RR(3.0));
        x[j] = s->x1[j], xd[j] = xdd[j] = RR(0.0);
        for (int k = 0; k < 3; k++) {
            const real_t n = rr_from_int(1 + j + 3 * k), nw = rr_mul(n, s->omega);
            real_t sn, cs;
            rr_sincos(rr_mul(n, wt), &sn, &cs);
            x[j] = rr_add(x[j], rr_mul(a, rr_sub(RR(1.0), cs)));
            xd[j] = rr_add(xd[j], rr_mul(rr_mul(a, nw), sn));
            xdd[j] = rr_add(xdd[j], rr_mul(rr_mul(rr_mul(a, nw), nw), cs));
        }
    }
}

RRR_NOINLINE void rrr_traj_pose(const rrr_traj_spec_t *s, real_t t, real_t x[RRR_NLEG], real_t xd[RRR_NLEG],
                                real_t xdd[RRR_NLEG])
{
    switch (s->kind) {
    case RRR_TRAJ_EXCITE: excite(s, t, x, xd, xdd); return;
    case RRR_TRAJ_MINJERK: {
        real_t tau = rr_div(t, s->T);
        if (!rr_isfinite(tau) || tau > RR(1.0))
            tau = RR(1.0); /* fixed point: a time past the range is past the end */
        if (tau < RR(0.0))
            tau = RR(0.0);
        const real_t t2 = rr_mul(tau, tau), t3 = rr_mul(t2, tau);
        const real_t p = rr_mul(t3, rr_add(RR(10.0), rr_dot2(RR(-15.0), tau, RR(6.0), t2)));       /* s(tau) */
        const real_t dp = rr_mul(t2, rr_add(RR(30.0), rr_dot2(RR(-60.0), tau, RR(30.0), t2)));     /* s'(tau) */
        const real_t ddp = rr_mul(tau, rr_add(RR(60.0), rr_dot2(RR(-180.0), tau, RR(120.0), t2))); /* s''(tau) */
        for (int i = 0; i < RRR_NLEG; i++) {
            const real_t d = rr_sub(s->x1[i], s->x0[i]);
            x[i] = rr_add(s->x0[i], rr_mul(d, p));
            xd[i] = rr_div(rr_mul(d, dp), s->T);
            xdd[i] = rr_div(rr_div(rr_mul(d, ddp), s->T), s->T);
        }
        return;
    }
    case RRR_TRAJ_CIRCLE: {
        real_t sn, cs;
        rr_sincos(rr_add(rr_mul(s->omega, t), s->phase), &sn, &cs);
        const real_t rw = rr_mul(s->radius, s->omega), rw2 = rr_mul(rw, s->omega);
        x[0] = rr_add(s->centre[0], rr_mul(s->radius, cs));
        x[1] = rr_add(s->centre[1], rr_mul(s->radius, sn));
        x[2] = s->phi;
        xd[0] = rr_neg(rr_mul(rw, sn));
        xd[1] = rr_mul(rw, cs);
        xd[2] = RR(0.0);
        xdd[0] = rr_neg(rr_mul(rw2, cs));
        xdd[1] = rr_neg(rr_mul(rw2, sn));
        xdd[2] = RR(0.0);
        return;
    }
    case RRR_TRAJ_HOLD:
    default:
        for (int i = 0; i < RRR_NLEG; i++) {
            x[i] = s->x1[i];
            xd[i] = xdd[i] = RR(0.0);
        }
        return;
    }
}

rrr_err_t rrr_traj_sample(const rrr_traj_t *traj, const rrr_model_t *m, real_t t, real_t x_d[RRR_NLEG],
                          rrr_ik_t *target)
{
    real_t xd[3], xdd[3];
    rrr_traj_pose(&traj->spec, t, x_d, xd, xdd);
    if (traj->spec.kind == RRR_TRAJ_HOLD) {
        *target = traj->hold;
        return RRR_OK;
    }
    return rrr_kin_ik_joints(m, x_d, xd, xdd, target); /* target->beta: not the tick's */
}
