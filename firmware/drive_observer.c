#include "drive_observer.h"

#include "linalg.h"

/* ticks before d is judged after a start: the observer starts on the reading and the sensed
 * velocity with d = 0, which is right for a robot that is where it is read and moves as sensed;
 * two ticks let the first prediction be corrected once */
#define SETTLE_TICKS 2u

RRR_COLD rrr_err_t rrr_dobs_init(rrr_dobs_t *o, const rrr_dobs_config_t *cfg, real_t h)
{
    if (!rr_isfinite(cfg->wo) || !rr_isfinite(cfg->d_max) || !rr_isfinite(cfg->slow_time) ||
        !rr_isfinite(cfg->slow_max) || !rr_isfinite(cfg->rel) || !rr_isfinite(cfg->long_time) ||
        !rr_isfinite(cfg->long_max))
        return RRR_E_NONFINITE;
    if (!(cfg->wo > RR(0.0)) || !(rr_mul(cfg->wo, h) <= RR(0.2)) || cfg->d_max < RR(0.0) ||
        !(cfg->slow_time >= h) || cfg->slow_max < RR(0.0) || cfg->rel < RR(0.0) || !(cfg->rel < RR(1.0)) ||
        !(cfg->long_time >= cfg->slow_time) || cfg->long_max < RR(0.0))
        return RRR_E_CONFIG;
    o->cfg = *cfg;
    o->h = h;
    const real_t wh = rr_mul(cfg->wo, h);
    o->k1 = rr_mul(RR(3.0), wh);
    o->k2 = rr_mul(o->k1, cfg->wo);
    o->k3 = rr_mul(rr_mul(wh, cfg->wo), cfg->wo);
    o->ks = rr_div(h, cfg->slow_time);
    o->kl = rr_div(h, cfg->long_time);
    rrr_dobs_reset(o); /* the first update starts the observer and its settling */
    return RRR_OK;
}

void rrr_dobs_reset(rrr_dobs_t *o)
{
    o->started = 0;
    o->settle = SETTLE_TICKS;
    for (int i = 0; i < RRR_NLEG; i++)
        o->th[i] = o->w[i] = o->d[i] = o->a[i] = o->d_slow[i] = o->a_slow[i] = o->d_long[i] = o->a_long[i] = RR(0.0);
}

/* a = M_theta^-1 (B_s u - n), n = (C_theta + D_theta) thetadot + g_theta (eq. 4), at the
 * observer's own velocity w: the drive's damping D_s thetadot is the model's largest velocity
 * term, and w has no sensing lag. d holds n at the sensed thetadot; the damping is moved to w,
 * n + D (w - thetadot) (the Coriolis terms, quadratic in small speeds, stay at thetadot). Held
 * over the tick, the damping acts on the velocity at the tick's middle, w + a h / 2, not its
 * start: a -= M_theta^-1 D_s a h / 2 (else a bias of D_s a h / (2 M) during every acceleration). */
static rrr_err_t model_accel(const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t thetadot[RRR_NLEG],
                             const real_t w[RRR_NLEG], const real_t u[RRR_NLEG], real_t h, real_t a[RRR_NLEG])
{
    real_t Minv[9], det;
    rrr_err_t err = la_inv3(d->M, Minv, &det);
    if (err != RRR_OK)
        return err;
    real_t f[RRR_NLEG], corr[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++)
        f[i] = rr_sub(rr_sub(rr_mul(rrr_model_bs(m, i), u[i]), d->n[i]),
                      rr_mul(rrr_model_ds(m, i), rr_sub(w[i], thetadot[i])));
    la_mat3_vec(Minv, f, a);
    const real_t h2 = rr_mul(RR(0.5), h);
    for (int i = 0; i < RRR_NLEG; i++)
        f[i] = rr_mul(rr_mul(rrr_model_ds(m, i), h2), a[i]);
    la_mat3_vec(Minv, f, corr);
    for (int i = 0; i < RRR_NLEG; i++) {
        a[i] = rr_sub(a[i], corr[i]);
        if (!rr_isfinite(a[i]))
            return RRR_E_NONFINITE;
    }
    return RRR_OK;
}

/* Predict the next tick: the model's acceleration (with the damping at w) held over it. */
static rrr_err_t predict(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d,
                         const real_t thetadot[RRR_NLEG], const real_t u[RRR_NLEG])
{
    const real_t h = o->h;
    rrr_err_t err = model_accel(m, d, thetadot, o->w, u, h, o->a);
    if (err != RRR_OK)
        return err;
    const real_t h2 = rr_mul(RR(0.5), h);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t acc = rr_add(o->a[i], o->d[i]);
        /* h (w + h/2 acc): h^2 / 2 alone is below Q12.19's step at 1 kHz */
        o->th[i] = rr_add(o->th[i], rr_mul(h, rr_add(o->w[i], rr_mul(h2, acc))));
        o->w[i] = rr_add(o->w[i], rr_mul(h, acc));
    }
    return RRR_OK;
}

rrr_err_t rrr_dobs_update(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d,
                          const real_t theta[RRR_NLEG], const real_t thetadot[RRR_NLEG],
                          const real_t u[RRR_NLEG], int *joint)
{
    const real_t k1 = o->k1, k2 = o->k2, k3 = o->k3, ks = o->ks, kl = o->kl;
    rrr_err_t res = RRR_OK;
    if (!o->started) {
        for (int i = 0; i < RRR_NLEG; i++) {
            o->th[i] = theta[i];
            o->w[i] = thetadot[i];
            o->d[i] = RR(0.0);
        }
        o->started = 1;
        o->settle = SETTLE_TICKS;
    } else {
        for (int i = 0; i < RRR_NLEG; i++) { /* correct the prediction made a tick ago */
            const real_t e = rr_wrap_angle(rr_sub(theta[i], o->th[i]));
            o->th[i] = rr_add(o->th[i], rr_mul(k1, e));
            o->w[i] = rr_add(o->w[i], rr_mul(k2, e));
            o->d[i] = rr_add(o->d[i], rr_mul(k3, e));
            o->d_slow[i] = rr_add(o->d_slow[i], rr_mul(ks, rr_sub(o->d[i], o->d_slow[i])));
            o->a_slow[i] = rr_add(o->a_slow[i], rr_mul(ks, rr_sub(rr_fabs(o->a[i]), o->a_slow[i])));
            o->d_long[i] = rr_add(o->d_long[i], rr_mul(kl, rr_sub(o->d[i], o->d_long[i])));
            o->a_long[i] = rr_add(o->a_long[i], rr_mul(kl, rr_sub(rr_fabs(o->a[i]), o->a_long[i])));
            if (!rr_isfinite(o->d[i]) || !rr_isfinite(o->d_slow[i]))
                return RRR_E_NONFINITE;
            /* o->a is still the acceleration the prediction being corrected assumed */
            if (o->settle == 0 && res == RRR_OK &&
                ((o->cfg.d_max > RR(0.0) && rr_fabs(o->d[i]) > o->cfg.d_max) ||
                 (o->cfg.slow_max > RR(0.0) &&
                  rr_fabs(o->d_slow[i]) > rr_add(o->cfg.slow_max, rr_mul(o->cfg.rel, o->a_slow[i]))) ||
                 (o->cfg.long_max > RR(0.0) &&
                  rr_fabs(o->d_long[i]) > rr_add(o->cfg.long_max, rr_mul(o->cfg.rel, o->a_long[i]))))) {
                *joint = i;
                res = RRR_E_DRIVE_RESIDUAL;
            }
        }
        if (o->settle > 0)
            o->settle--;
    }
    rrr_err_t err = predict(o, m, d, thetadot, u);
    return err != RRR_OK ? err : res;
}

RRR_COLD rrr_err_t rrr_dobs_skip(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d,
                        const real_t thetadot[RRR_NLEG], const real_t u[RRR_NLEG], uint32_t missed)
{
    if (!o->started || missed == 0u)
        return RRR_OK;
    if (missed > RRR_DOBS_GAP_MAX) {
        rrr_dobs_reset(o);
        return RRR_OK;
    }
    for (uint32_t k = 0; k < missed; k++) {
        rrr_err_t err = predict(o, m, d, thetadot, u);
        if (err != RRR_OK)
            return err;
    }
    return RRR_OK;
}
