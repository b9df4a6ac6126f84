/* drive_observer.c - does each joint move as its drive makes it? A residual from the dynamics. */
#include "estimation/drive_observer.h"

#include "num/linalg.h"

/* ticks before d is judged after a start: the observer starts on the reading and the sensed
 * velocity with d = 0, which is right for a robot that is where it is read and moves as sensed;
 * two ticks let the first prediction be corrected once */
#define SETTLE_TICKS 2u

/* The readings' quantisation through the observer. Readings within rpc / 2 of the angle (a count,
 * read at its middle) move d by at most the L1 norm of d's response to a reading times rpc / 2:
 * 0.62 wo^2 rpc / 2 (0.65 at wo h = 0.2); a mean of d over T by 0.58 wo / T of it (wo T >= 1;
 * less below); the integral of d by 0.54 wo rpc / 2, which bounds what the readings of a still
 * period add to it (what d carried into the period is the still mean's 3 |d| / wo). From the
 * discrete observer's impulse response at wo h from 0.0025 to 0.2; per wo^2 rpc, per wo rpc / T
 * and per wo rpc. */
#define Q_FAST RR(0.33)
#define Q_MEAN RR(0.3)
#define Q_STILL RR(0.27)

/* One step of an angle (|theta| <= pi < 4) in the build's numeric type: the observer corrects
 * th by k1 e, so a reading's error below a step / k1 moves it by nothing and the observer's
 * velocity w wanders by about a step per tick (0.004 rad/s in Q12.19 at 4 kHz; nothing in
 * double). */
#if defined(RRR_REAL_FIXED)
#define ANGLE_STEP RR_EPS
#else
#define ANGLE_STEP rr_mul(RR(4.0), RR_EPS)
#endif

RRR_COLD rrr_err_t rrr_dobs_config_check(const rrr_dobs_config_t *cfg, real_t h)
{
    if (!rr_isfinite(cfg->wo) || !rr_isfinite(cfg->d_max) || !rr_isfinite(cfg->slow_time) ||
        !rr_isfinite(cfg->slow_max) || !rr_isfinite(cfg->rel) || !rr_isfinite(cfg->long_time) ||
        !rr_isfinite(cfg->long_max))
        return RRR_E_NONFINITE;
    if (!(cfg->wo > RR(0.0)) || !(rr_mul(cfg->wo, h) <= RR(0.2)) || cfg->d_max < RR(0.0) || !(cfg->slow_time >= h) ||
        cfg->slow_max < RR(0.0) || cfg->rel < RR(0.0) || !(cfg->rel < RR(1.0)) || !(cfg->long_time >= cfg->slow_time) ||
        cfg->long_max < RR(0.0))
        return RRR_E_CONFIG;
    return RRR_OK;
}

RRR_COLD rrr_err_t rrr_dobs_init(rrr_dobs_t *o, const rrr_dobs_config_t *cfg, real_t h)
{
    const rrr_err_t err = rrr_dobs_config_check(cfg, h);
    if (err != RRR_OK)
        return err;
    o->cfg = *cfg;
    o->h = h;
    const real_t wh = rr_mul(cfg->wo, h);
    o->k1 = rr_mul(RR(3.0), wh);
    o->k2 = rr_mul(o->k1, cfg->wo);
    o->k3 = rr_mul(rr_mul(wh, cfg->wo), cfg->wo);
    o->ks = rr_div(h, cfg->slow_time);
    o->kl = rr_div(h, cfg->long_time);
    o->kf = rr_div(wh, RR(3.0)); /* the fast envelope decays over 3 / wo, the observer's own lag */
    /* the readings' quantisation per wo rpc (below): on d, and on its means over slow_time, long_time */
    o->qk_fast = rr_mul(Q_FAST, cfg->wo);
    o->qk_slow = rr_div(Q_MEAN, cfg->slow_time);
    o->qk_long = rr_div(Q_MEAN, cfg->long_time);
    o->wres = rr_div(ANGLE_STEP, h);
    o->rpc = RR(0.0); /* an ideal reading until the caller says otherwise */
    o->wb = RR(0.0);  /* and a measured velocity */
    o->vq = RR(0.0);
    o->terms_at_w = 0; /* the terms at thetadot until the caller says otherwise */
    rrr_dobs_reset(o); /* the first update starts the observer and its settling */
    return RRR_OK;
}

static void smean_start(rrr_dobs_smean_t *sm, real_t dvm)
{
    sm->di = sm->fi = sm->t = RR(0.0);
    sm->dvm = dvm;
    for (int j = 0; j < RRR_NLEG; j++)
        sm->ib[j] = sm->in[j] = RR(0.0);
}

RRR_COLD void rrr_dobs_reset(rrr_dobs_t *o)
{
    o->started = 0;
    o->relatch = 0;
    o->anchor_fresh = 1;
    for (int k = 0; k < RRR_DOBS_ANCHORS; k++)
        o->ta[k].on = 0;
    o->vf.valid = o->vf.fresh = o->vf.have = 0;
    o->settle = SETTLE_TICKS;
    for (int i = 0; i < RRR_NLEG; i++)
        o->th[i] = o->w[i] = o->d[i] = o->a[i] = o->s[i] = o->s_fast[i] = o->d_slow[i] = o->s_slow[i] = o->s_env[i] =
            o->d_long[i] = o->s_long[i] = o->lag_x[i] = o->lag_v[i] = o->f[i] = o->f_fast[i] = o->f_env[i] =
                o->f_long[i] = RR(0.0);
    o->sx = o->sv = o->sd = o->sd_slow = o->sd_long = RR(0.0);
    for (int k = 0; k < RRR_NLEG * RRR_NLEG; k++)
        o->minv[k] = RR(0.0);
    for (int j = 0; j < RRR_NLEG; j++)
        o->fb[j] = o->fn[j] = o->fc[j] = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        o->e2[i] = o->r1[i] = o->r2[i] = RR(0.0);
        for (int k = 0; k < 2; k++)
            smean_start(&o->smean[i][k], RR(0.0));
        rrr_dobs_openloop_t *s = &o->still[i], *f = &o->drift[i];
        s->theta = s->x = s->v = s->dv = s->uv = s->ux = s->t = RR(0.0);
        f->theta = f->x = f->v = f->dv = f->uv = f->ux = f->t = RR(0.0);
        o->anchor[i] = *f;
    }
}

/* a = M_theta^-1 (B_s u - n), n = (C_theta + D_theta) thetadot + g_theta (eq. 4), at the
 * observer's own velocity w, which has no sensing lag. d holds n at vn: the observer's velocity
 * as the tick's prediction left it when the caller takes the terms there (terms_at_w, the
 * runtime's), else the sensed thetadot; the damping, linear, is moved to w, n + D (w - vn). At
 * thetadot the Coriolis terms lag with the sensing: in a saturated step (Kp 4430, Kd 87 at 1 kHz)
 * the tracking loop trailed the joints by up to 2 rad/s and the Coriolis torque at it was off by
 * 43 N m, where rel of the terms allowed 19, which tripped the torque anchor at 88 ms. Held
 * over the tick, the damping acts on the velocity at the tick's middle, w + a h / 2, not its
 * start: a -= M_theta^-1 D_s a h / 2 (else a bias of D_s a h / (2 M) during every acceleration).
 * s_i = sum_j |M_theta^-1|_ij (|B_s,j u_j| + |n_j|): the size of the model's terms as they reach
 * joint i through the coupling, which a relative error of any leg's inertias, drive constants or
 * velocity terms scales (the net a can be small while the terms are not: a drive that balances
 * its damping; and one leg's error moves the others). */
static rrr_err_t model_accel(const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t thetadot[RRR_NLEG],
                             const real_t w[RRR_NLEG], const real_t u[RRR_NLEG], real_t h, real_t a[RRR_NLEG],
                             real_t s[RRR_NLEG], real_t minv[RRR_NLEG * RRR_NLEG], real_t fbo[RRR_NLEG],
                             real_t fno[RRR_NLEG], real_t f[RRR_NLEG])
{
    /* M_theta^-1 and the terms B_s u and n written where the still mean keeps them */
    real_t *Minv = minv, *fb = fbo, *fn = fno, det;
    rrr_err_t err = rrr_la_inv3(d->M, Minv, &det);
    if (err != RRR_OK) { /* no inverse to keep: the still mean integrates nothing from it */
        for (int k = 0; k < RRR_NLEG * RRR_NLEG; k++)
            Minv[k] = RR(0.0);
        return err;
    }
    real_t ab[RRR_NLEG], an[RRR_NLEG], corr[RRR_NLEG], dh[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        fb[i] = rr_mul(rrr_model_bs(m, i), u[i]);
        fn[i] = rr_add(d->n[i], rr_mul(rrr_model_ds(m, i), rr_sub(w[i], thetadot[i])));
    }
    rrr_la_mat3_vec(Minv, fb, ab);
    rrr_la_mat3_vec(Minv, fn, an);
    const real_t h2 = rr_mul(RR(0.5), h);
    real_t F[RRR_NLEG]; /* the size of each joint's terms, |B_s u| + |n| */
    for (int j = 0; j < RRR_NLEG; j++)
        F[j] = rr_add(rr_fabs(fb[j]), rr_fabs(fn[j]));
    for (int i = 0; i < RRR_NLEG; i++) {
        a[i] = rr_sub(ab[i], an[i]);
        /* through the coupling: an error in leg j's terms moves joint i by Minv_ij of it */
        s[i] = rr_dot3(rr_fabs(Minv[3 * i]), F[0], rr_fabs(Minv[3 * i + 1]), F[1], rr_fabs(Minv[3 * i + 2]), F[2]);
        /* the Coulomb friction's bound as it reaches joint i: any torque within +-F_c,j on each leg */
        f[i] = rr_dot3(rr_fabs(Minv[3 * i]), m->coulomb[0], rr_fabs(Minv[3 * i + 1]), m->coulomb[1],
                       rr_fabs(Minv[3 * i + 2]), m->coulomb[2]);
        dh[i] = rr_mul(rr_mul(rrr_model_ds(m, i), h2), a[i]);
    }
    rrr_la_mat3_vec(Minv, dh, corr);
    for (int i = 0; i < RRR_NLEG; i++) {
        a[i] = rr_sub(a[i], corr[i]);
        if (!rr_isfinite(a[i]) || !rr_isfinite(s[i]) || !rr_isfinite(f[i]))
            return RRR_E_NONFINITE;
    }
    return RRR_OK;
}

/* Predict the next tick: the model's acceleration (with the damping at w) held over it. */
static rrr_err_t predict(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t thetadot[RRR_NLEG],
                         const real_t u[RRR_NLEG])
{
    const real_t h = o->h;
    rrr_err_t err = model_accel(m, d, thetadot, o->w, u, h, o->a, o->s, o->minv, o->fb, o->fn, o->f);
    if (err != RRR_OK)
        return err;
    for (int j = 0; j < RRR_NLEG; j++)
        o->fc[j] = m->coulomb[j]; /* the torque anchors' and the velocity fix's, per leg */
    const real_t h2 = rr_mul(RR(0.5), h);
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t acc = rr_add(o->a[i], o->d[i]);
        /* h (w + h/2 acc): h^2 / 2 alone is below Q12.19's step at 1 kHz */
        o->th[i] = rr_add(o->th[i], rr_mul(h, rr_add(o->w[i], rr_mul(h2, acc))));
        o->w[i] = rr_add(o->w[i], rr_mul(h, acc));
        /* the sensing's tracking loop's error under the same acceleration (its prediction holds
         * its velocity over the tick; a gap is the same ticks without a correction, sense.h) */
        o->lag_x[i] = rr_add(o->lag_x[i], rr_mul(h, rr_add(o->lag_v[i], rr_mul(h2, acc))));
        o->lag_v[i] = rr_add(o->lag_v[i], rr_mul(h, acc));
    }
    o->sx = rr_add(o->sx, rr_mul(h, rr_add(o->sv, rr_mul(h2, o->sd)))); /* the start's error, unforced */
    o->sv = rr_add(o->sv, rr_mul(h, o->sd));
    return RRR_OK;
}

/* The observer's velocity error to an acceleration it does not know: 0.84 u / wo at most after
 * a step of u (its error dynamics (s + wo)^3), where d does not yet hold it. u here is the change
 * of what the model may miss over the last 3 / wo; the factor is measured, not derived: 0.5
 * gives no false trip in test_campaign's mismatch runs over 15 seeds, 1.0 lets a frozen counter
 * in the first 0.1 s of a PID start cost 6 mm. */
#define DV_LAG RR(0.5)
#define NOISE_UNIT RR(1024.0) /* the noise estimate's unit: 2^-10 rad */
/* the least the tests allow a reading to differ: 1e-5 rad (6 um at the platform), some steps of
 * Q12.19 (1.9e-6) and of a float angle (2.4e-7 at 3 rad), for an ideal sensor (no counts) */
#define READING_FLOOR RR(1e-5)
/* The absolute integral of the tracking loop's velocity error to an acceleration, s / (s + wb)^2,
 * whose impulse response (1 - wb t) e^(-wb t) has 1 / (e wb) on either side of zero: 2 / (e wb). */
#define LAG_L1 RR(0.7358)
/* The velocity's uncertainty now: the two estimates' disagreement and the observer's lag to a
 * change of what the model may miss (its d follows a steady error; a change of the terms over
 * the last 3 / wo, the envelope against the 0.1 s mean, is what it may still lag), with floor
 * the unexplained acceleration the tests allow beyond the model's (d_max, or slow_max over a
 * still period: the slow test has not tripped). When the velocity is the sensing's tracking loop
 * (wb > 0), the disagreement is taken less that loop's own lag under the observer's acceleration
 * (lag_v: w - thetadot = (w - v) + (v - thetadot)), and the lag's error to what that acceleration
 * misses, within the same recent change, is added: 2 / (e wb) of it. The Coulomb friction may
 * have changed by up to twice its bound in that time (a reversal from +f to -f, or a joint that
 * breaks away from sticking): 2 f_fast. */
static real_t velocity_uncertainty(const rrr_dobs_t *o, int i, real_t thetadot, real_t floor)
{
    const real_t u_recent = rr_add(rr_add(rr_mul(o->cfg.rel, rr_fabs(rr_sub(o->s_fast[i], o->s_slow[i]))), floor),
                                   rr_mul(RR(2.0), o->f_fast[i]));
    real_t gap = rr_sub(o->w[i], thetadot), k = rr_div(DV_LAG, o->cfg.wo);
    if (o->wb > RR(0.0)) {
        gap = rr_sub(gap, o->lag_v[i]);
        k = rr_add(k, rr_div(LAG_L1, o->wb));
    }
    return rr_add(rr_fabs(gap), rr_mul(k, u_recent));
}

/* Joint i's unexplained acceleration over the tick ahead, at most: rel of the model's terms, d_max,
 * and the Coulomb friction's bound through M_theta^-1 (f). */
static real_t joint_uncertainty(const rrr_dobs_t *o, int i)
{
    return rr_add(rr_add(rr_mul(o->cfg.rel, o->s[i]), o->cfg.d_max), o->f[i]);
}

/* The last velocity fix carried on by the model to this reading, for joint i: its velocity v and
 * that velocity's uncertainty dv (the fix's, and the model's uncertainty since, in the running
 * window's uv, and over the tick ahead). 0 without a fix (or with a window index out of its ring:
 * a state from outside, which velocity_fix starts again). */
static int fix_carried(const rrr_dobs_t *o, int i, real_t *v, real_t *dv)
{
    if (!o->vf.have || !(o->vf.head < RRR_DOBS_VWINS))
        return 0;
    const rrr_dobs_vwin_t *since = &o->vf.win[o->vf.head];
    const real_t h = o->h;
    *v = rr_add(rr_add(o->vf.v[i], since->va[i]), rr_mul(h, o->a[i]));
    *dv = rr_add(rr_add(o->vf.dv[i], since->uv[i]), rr_mul(h, joint_uncertainty(o, i)));
    return 1;
}

RRR_NOINLINE static void openloop_start(const rrr_dobs_t *o, rrr_dobs_openloop_t *s, int i, real_t theta,
                                        real_t thetadot)
{
    s->theta = theta;
    s->x = s->t = RR(0.0);
    s->v = o->w[i];
    s->uv = s->ux = RR(0.0);
    s->dv = velocity_uncertainty(o, i, thetadot, o->cfg.d_max);
    real_t v, dvf;
    if (fix_carried(o, i, &v, &dvf) && dvf < s->dv) { /* the fix knows it better */
        s->v = v;
        s->dv = dvf;
    }
}

/* How far the observer's velocity w may be off at a still period's start (the still mean's
 * allowance for it): its own uncertainty, with slow_max for d_max, or, when the last velocity fix
 * carried on by the model knows the velocity better, w's distance from it and the fix's
 * uncertainty. */
static real_t start_velocity_error(const rrr_dobs_t *o, int i, real_t thetadot)
{
    const real_t dv = velocity_uncertainty(o, i, thetadot, o->cfg.slow_max);
    real_t v, dvf;
    if (!fix_carried(o, i, &v, &dvf))
        return dv;
    return rr_min(dv, rr_add(rr_fabs(rr_sub(o->w[i], v)), dvf));
}

/* What a reading may differ from the model by: 6 sigma of its noise, sigma^2 = e2 / 6 (the
 * second difference of three readings has 6 of their variance), and two counts. */
static real_t reading_allowance(const rrr_dobs_t *o, int i)
{
    return rr_add(rr_max(rr_mul(RR(2.0), o->rpc), READING_FLOOR),
                  rr_div(rr_sqrt(rr_mul(RR(6.0), o->e2[i])), NOISE_UNIT));
}

/* One tick of h with the acceleration a held: x += h (v + h/2 a), v += h a (the motion's open
 * loops and their uncertainties, integrated once and twice alike). */
static inline void held_step(real_t *x, real_t *v, real_t h, real_t a)
{
    *x = rr_add(*x, rr_mul(h, rr_add(*v, rr_mul(rr_mul(RR(0.5), h), a))));
    *v = rr_add(*v, rr_mul(h, a));
}

/* One tick on; 1 when the reading is further from the open loop than the model allows: u the
 * tick's uncertainty, acc the model's acceleration over the tick that ended (what it misses is
 * within u), reading the reading's allowance. */
RRR_NOINLINE static int openloop_step(rrr_dobs_openloop_t *s, real_t h, real_t theta, real_t acc, real_t u,
                                      real_t reading)
{
    held_step(&s->x, &s->v, h, acc);
    s->t = rr_add(s->t, h);
    /* the uncertainty integrated twice: u held over the tick, like the acceleration */
    held_step(&s->ux, &s->uv, h, u);
    const real_t dev = rr_fabs(rr_sub(rr_wrap_angle(rr_sub(theta, s->theta)), s->x));
    const real_t allowed = rr_add(rr_add(s->ux, rr_mul(s->dv, s->t)), reading);
    return dev > allowed;
}

#define ANCHOR_TIME RR(0.1) /* [s] the anchored test's longest window: a fast start's first 0.1 s */
/* [s] the drift test's window: short, so that the velocity's uncertainty dv t stays small against
 * the half a t^2 of a missing drive */
#define DRIFT_TIME RR(0.025)

/* The still mean's allowance for the velocity at a start, for joint i: the observer's velocity
 * error then (start_velocity_error), what d carries into the period (the unexplained
 * acceleration of the motion that just ended, which the observer removes over its settling: the
 * mean of its (s + wo)^3 response, 3 / wo, over which it integrates to about |d| 3 / wo; a move's
 * end on a plant whose B_s is 18 % off the model tripped on it at the mean's first judgement),
 * and the start's velocity error not yet removed. */
static real_t smean_allowance(const rrr_dobs_t *o, int i, real_t thetadot)
{
    return rr_add(rr_add(start_velocity_error(o, i, thetadot), rr_div(rr_mul(RR(3.0), rr_fabs(o->d[i])), o->cfg.wo)),
                  rr_fabs(o->sv));
}

/* One still mean a tick on; its slack: what the model's error (rel of its terms' signed
 * integrals), the long test's floor, the friction's bound, the velocity's allowance at its start
 * and the readings' quantisation (q) allow, less the velocity the model cannot explain since. */
static real_t smean_step(const rrr_dobs_t *o, rrr_dobs_smean_t *sm, int i, real_t q)
{
    const real_t h = o->h;
    sm->di = rr_add(sm->di, rr_mul(h, o->d[i]));
    sm->fi = rr_add(sm->fi, rr_mul(h, o->f[i]));
    sm->t = rr_add(sm->t, h);
    real_t terms = RR(0.0);
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t hm = rr_mul(h, o->minv[3 * i + j]); /* each term as it reaches joint i */
        sm->ib[j] = rr_add(sm->ib[j], rr_mul(hm, o->fb[j]));
        sm->in[j] = rr_add(sm->in[j], rr_mul(hm, o->fn[j]));
        terms = rr_add(terms, rr_add(rr_fabs(sm->ib[j]), rr_fabs(sm->in[j])));
    }
    const real_t allowed =
        rr_add(rr_add(rr_add(sm->dvm, rr_mul(o->cfg.long_max, sm->t)), rr_mul(o->cfg.rel, terms)), rr_add(sm->fi, q));
    return rr_sub(allowed, rr_fabs(sm->di));
}

/* The still means (drive_observer.h) of joint i, a tick further into its still period: 1 when
 * the velocity the model cannot explain since the reading's change, or since the tick of the
 * period whose start was the tightest, is beyond what the model allows. The second starts
 * again at any tick whose start would leave less slack than it has now: where the velocity is
 * known better than at the change (a velocity fix over the still readings; the observer
 * settled on them), which at a move's end is a few tens of milliseconds into the period. */
static int still_mean(rrr_dobs_t *o, int i, real_t thetadot, real_t q)
{
    const real_t slack0 = smean_step(o, &o->smean[i][0], i, q);
    const real_t slack1 = smean_step(o, &o->smean[i][1], i, q);
    /* mid-period the observer and the tracking loop have both settled on the still reading: what
       the readings' quantisation leaves the tracking loop's velocity off by (vq), and what the
       numeric type's rounding leaves w off by, then and at the end (wres each), are added */
    const real_t dvm = rr_add(smean_allowance(o, i, thetadot), rr_add(o->vq, rr_mul(RR(2.0), o->wres)));
    if (rr_add(dvm, q) < slack1)
        smean_start(&o->smean[i][1], dvm);
    if (!(o->cfg.long_max > RR(0.0)) || o->still[i].t < o->cfg.slow_time)
        return 0;
    return slack0 < RR(0.0) || slack1 < RR(0.0);
}

/* The still and drift tests (drive_observer.h) for joint i after the correction; q_still the
 * readings' quantisation in the still mean. */
static int off_model(rrr_dobs_t *o, int i, real_t theta, real_t thetadot, real_t q_still)
{
    const real_t u = joint_uncertainty(o, i); /* this tick's uncertainty */
    const real_t h = o->h, acc = o->a[i];
    int bad = 0;
    const int restart_still = theta != o->still[i].theta || o->settle > 0 || o->relatch;
    const int restart_drift = o->settle > 0 || o->relatch || !(o->drift[i].t < DRIFT_TIME);
    const real_t reading = restart_still && restart_drift ? RR(0.0) : reading_allowance(o, i);
    if (restart_still) { /* the reading moved: start again */
        openloop_start(o, &o->still[i], i, theta, thetadot);
        const real_t dvm = smean_allowance(o, i, thetadot);
        smean_start(&o->smean[i][0], dvm);
        smean_start(&o->smean[i][1], dvm);
    } else {
        bad |= openloop_step(&o->still[i], h, theta, acc, u, reading);
        bad |= still_mean(o, i, thetadot, q_still);
    }
    if (restart_drift)
        openloop_start(o, &o->drift[i], i, theta, thetadot);
    else
        bad |= openloop_step(&o->drift[i], h, theta, acc, u, reading);
    /* the anchored test: the open loop goes on from the last tick whose velocity was known at
     * least as well as it knows it now (dv then, plus the uncertainty integrated since), so that
     * a drive that switches on from rest, whose velocity the observer then lags (dv grows with
     * the terms' change), is judged from the rest's well-known velocity: a motor that opens or a
     * counter that freezes in the first milliseconds of a fast start is caught by its position
     * within the model's rel, not after the drift window's dv t. It restarts at the quietest
 * ticks, whose reading's noise it keeps: the allowance is both readings' */
    rrr_dobs_openloop_t *an = &o->anchor[i];
    const real_t dv_now = velocity_uncertainty(o, i, thetadot, o->cfg.d_max);
    if (o->anchor_fresh || o->relatch || !(dv_now > rr_add(an->dv, an->uv)) || !(an->t < ANCHOR_TIME))
        openloop_start(o, an, i, theta, thetadot);
    else
        bad |= openloop_step(
            an, h, theta, acc, u,
            rr_mul(RR(2.0), reading_allowance(o, i))); /* two readings' noise: the start's is not averaged */
    return bad;
}

#define TANCHOR_TIME RR(0.03) /* [s] each torque anchor's window */
/* [s] the velocity fix's short window: a fix at each one's end, over it or joined with the ones
 * before it (up to RRR_DOBS_VWINS of them, 32 ms) */
#define VFIX_TIME RR(0.004)

/* Leg j's torque uncertainty over the tick that ended [N m]: rel of its own terms, d_max
 * through M_theta's row (Mj), whose absolute sum goes to *mrow, and the leg's own Coulomb
 * friction bound F_c,j (a torque on that leg alone). */
static real_t leg_uncertainty(const rrr_dobs_t *o, const real_t *Mj, int j, real_t *mrow)
{
    *mrow = rr_add(rr_add(rr_fabs(Mj[0]), rr_fabs(Mj[1])), rr_fabs(Mj[2]));
    return rr_add(rr_add(rr_mul(o->cfg.rel, rr_add(rr_fabs(o->fb[j]), rr_fabs(o->fn[j]))), rr_mul(*mrow, o->cfg.d_max)),
                  o->fc[j]);
}

/* The fix's error from what the model misses, e(tau) within u(tau) over the window: the fix is
 * the window's mean velocity carried on by the model to its end, v = moved / T + va, so e enters
 * it once integrated (va) less twice integrated over T (moved), int_0^T e dtau - int_0^T
 * (T - tau) e dtau / T = int_0^T tau e dtau / T: at most int tau u / T = uv - ux / T, exactly
 * so for the held steps (each tick's weight (k + 1/2) / N). Half of u T for a steady u, a third
 * of the uv + ux / T that adds the two integrals' bounds as if e could take both signs at once. */
static real_t fix_weight(real_t uv, real_t ux, real_t t) { return rr_max(rr_sub(uv, rr_div(ux, t)), RR(0.0)); }

static void vwin_start(rrr_dobs_vwin_t *w, const real_t theta[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        w->theta0[i] = theta[i];
        w->xa[i] = w->va[i] = w->ux[i] = w->uv[i] = w->pux[i] = w->puv[i] = RR(0.0);
    }
    w->t = RR(0.0);
}

/* The window a, then c: one window from a's start to c's end (held steps join exactly: a's
 * motion and its once-integrated uncertainties carried over c's length). */
static void vwin_join(const rrr_dobs_vwin_t *a, rrr_dobs_vwin_t *c)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        c->theta0[i] = a->theta0[i];
        c->xa[i] = rr_add(rr_add(a->xa[i], rr_mul(a->va[i], c->t)), c->xa[i]);
        c->va[i] = rr_add(a->va[i], c->va[i]);
        c->ux[i] = rr_add(rr_add(a->ux[i], rr_mul(a->uv[i], c->t)), c->ux[i]);
        c->uv[i] = rr_add(a->uv[i], c->uv[i]);
        c->pux[i] = rr_add(rr_add(a->pux[i], rr_mul(a->puv[i], c->t)), c->pux[i]);
        c->puv[i] = rr_add(a->puv[i], c->puv[i]);
    }
    c->t = rr_add(a->t, c->t);
}

/* A window's fix error summed over the joints: both readings' noise over T and fix_weight. */
static real_t vwin_error(const rrr_dobs_vwin_t *w, const real_t ra[RRR_NLEG])
{
    real_t e = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        e = rr_add(e, rr_add(rr_div(ra[i], w->t), fix_weight(w->uv[i], w->ux[i], w->t)));
    return e;
}

/* The velocity fix (drive_observer.h) a tick further: the running window's model motion and
 * uncertainty integrated (the acceleration and its uncertainty of the tick that ended), and at
 * its end (VFIX_TIME) the velocity that the best window ending here implies, with its
 * uncertainty (vf.fresh): the running one alone or joined with the last ones that ended, up to
 * RRR_DOBS_VWINS of them. Then the next window starts. ra is both readings' noise per joint (a
 * window's start and its end). */
static void velocity_fix(rrr_dobs_t *o, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                         const real_t ra[RRR_NLEG])
{
    const real_t h = o->h;
    o->vf.fresh = 0;
    if (!o->vf.valid || o->relatch || !(o->vf.head < RRR_DOBS_VWINS) || !(o->vf.kept < RRR_DOBS_VWINS)) {
        o->vf.head = o->vf.kept = 0; /* the first window starts at this reading */
        vwin_start(&o->vf.win[0], theta);
        o->vf.valid = 1;
        o->vf.have = 0; /* no fix to carry on from */
        return;
    }
    rrr_dobs_vwin_t *run = &o->vf.win[o->vf.head];
    run->t = rr_add(run->t, h);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t mrow;
        held_step(&run->pux[i], &run->puv[i], h, leg_uncertainty(o, &d->M[3 * i], i, &mrow));
        held_step(&run->xa[i], &run->va[i], h, o->a[i]);
        held_step(&run->ux[i], &run->uv[i], h, joint_uncertainty(o, i));
    }
    if (run->t < VFIX_TIME)
        return;
    /* the best window ending here: the readings' share falls as 1 / T, what the model misses
     * grows with T (4 to 5 ms in a fast motion, about 14 ms as a move settles) */
    rrr_dobs_vwin_t join = *run, best = *run;
    real_t e_best = vwin_error(run, ra);
    for (uint32_t k = 1; k <= o->vf.kept; k++) {
        vwin_join(&o->vf.win[(o->vf.head + RRR_DOBS_VWINS - k) % RRR_DOBS_VWINS], &join);
        const real_t e = vwin_error(&join, ra);
        if (e < e_best) {
            e_best = e;
            best = join;
        }
    }
    /* per leg through M_theta (M hardly changes over the window): M (v - v_true) is the readings'
     * error over T and the torque error e(tau) weighted by tau / T (fix_weight) */
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t *Mj = &d->M[3 * j];
        const real_t rd = rr_dot3(rr_fabs(Mj[0]), ra[0], rr_fabs(Mj[1]), ra[1], rr_fabs(Mj[2]), ra[2]);
        o->vf.dp[j] = rr_add(rr_div(rd, best.t), fix_weight(best.puv[j], best.pux[j], best.t));
    }
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t moved = rr_sub(rr_wrap_angle(rr_sub(theta[i], best.theta0[i])), best.xa[i]);
        o->vf.v[i] = rr_add(rr_div(moved, best.t), best.va[i]);
        o->vf.dv[i] = rr_add(rr_div(ra[i], best.t), fix_weight(best.uv[i], best.ux[i], best.t));
    }
    o->vf.head = (o->vf.head + 1u) % RRR_DOBS_VWINS; /* the oldest gives way to the next */
    if (o->vf.kept < RRR_DOBS_VWINS - 1u)
        o->vf.kept++;
    vwin_start(&o->vf.win[o->vf.head], theta); /* its va, uv: the model's motion since the fix */
    o->vf.fresh = o->vf.have = 1;
}

/* A torque anchor starts at this tick: the three readings, and the better known of the observer's
 * velocity (uncertainty dv_obs per joint, |M_theta| dv_obs per leg) and a fix made at this tick
 * (its per-leg uncertainty dp), judged by the sum over the legs. */
static void torque_anchor_start(const rrr_dobs_t *o, rrr_dobs_tanchor_t *ta, const rrr_dyn_terms_t *d,
                                const real_t theta[RRR_NLEG], const real_t dv_obs[RRR_NLEG])
{
    real_t dp_obs[RRR_NLEG], sum_obs = RR(0.0), sum_fix = RR(0.0);
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t *Mj = &d->M[3 * j];
        dp_obs[j] = rr_dot3(rr_fabs(Mj[0]), dv_obs[0], rr_fabs(Mj[1]), dv_obs[1], rr_fabs(Mj[2]), dv_obs[2]);
        sum_obs = rr_add(sum_obs, dp_obs[j]);
        sum_fix = rr_add(sum_fix, o->vf.dp[j]);
    }
    const int fix = o->vf.fresh && sum_fix < sum_obs;
    for (int i = 0; i < RRR_NLEG; i++) {
        ta->theta[i] = theta[i];
        ta->x[i] = ta->uv[i] = ta->ux[i] = RR(0.0);
        ta->v[i] = fix ? o->vf.v[i] : o->w[i];
        ta->dv[i] = fix ? o->vf.dv[i] : dv_obs[i];
        ta->dp[i] = fix ? o->vf.dp[i] : dp_obs[i];
    }
    ta->t = RR(0.0);
    ta->on = 1;
}

/* One torque anchor a tick further: the three joints' open loop from its start, its deviation
 * from the readings mapped into torque by M_theta, and each leg's torque judged against rel of
 * that leg's own terms (with d_max through M, the start's velocity uncertainty and the readings'
 * noise as the other tests take them). 1 with *joint on a fault. */
static int torque_anchor_step(const rrr_dobs_t *o, rrr_dobs_tanchor_t *ta, const rrr_dyn_terms_t *d,
                              const real_t theta[RRR_NLEG], const real_t reading[RRR_NLEG], int *joint)
{
    const real_t h = o->h;
    ta->t = rr_add(ta->t, h);
    real_t dev[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) { /* the model's acceleration over the tick that ended */
        held_step(&ta->x[i], &ta->v[i], h, o->a[i]);
        dev[i] = rr_sub(rr_wrap_angle(rr_sub(theta[i], ta->theta[i])), ta->x[i]);
    }
    int bad = 0;
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t *Mj = &d->M[3 * j];
        const real_t T = rr_dot3(Mj[0], dev[0], Mj[1], dev[1], Mj[2], dev[2]);
        real_t mrow;
        const real_t u = leg_uncertainty(o, Mj, j, &mrow);
        held_step(&ta->ux[j], &ta->uv[j], h, u);
        /* the start velocity's uncertainty over the time since, and both readings' noise */
        const real_t slack = rr_add(rr_mul(ta->dp[j], ta->t), rr_dot3(rr_fabs(Mj[0]), reading[0], rr_fabs(Mj[1]),
                                                                      reading[1], rr_fabs(Mj[2]), reading[2]));
        if (!bad && rr_fabs(T) > rr_add(ta->ux[j], slack)) {
            *joint = j;
            bad = 1;
        }
    }
    return bad;
}

/* The torque anchors a tick further (drive_observer.h). While every joint's velocity is known
 * at least as well as at an anchor's start (at rest: every tick), the first starts again there
 * and the others stop; while the robot moves, a stopped one starts at the first velocity fix a
 * stagger after the youngest, and each runs for TANCHOR_TIME. 1 with *joint on a fault. */
static int torque_anchors(rrr_dobs_t *o, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                          const real_t thetadot[RRR_NLEG], int *joint)
{
    real_t dv_obs[RRR_NLEG], reading[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        dv_obs[i] = velocity_uncertainty(o, i, thetadot[i], o->cfg.d_max);
        reading[i] = rr_mul(RR(2.0), reading_allowance(o, i)); /* both readings' noise */
    }
    velocity_fix(o, d, theta, reading);
    const real_t stagger = rr_div(TANCHOR_TIME, rr_from_int(RRR_DOBS_ANCHORS));
    int bad = 0;
    for (int k = 0; k < RRR_DOBS_ANCHORS; k++) {
        rrr_dobs_tanchor_t *ta = &o->ta[k];
        int quiet = ta->on;
        for (int i = 0; i < RRR_NLEG; i++)
            quiet &= !(dv_obs[i] > ta->dv[i]);
        if (o->relatch || quiet) {
            if (k == 0)
                torque_anchor_start(o, ta, d, theta, dv_obs);
            else
                ta->on = 0;
        } else if (!ta->on) {
            real_t young = TANCHOR_TIME;
            for (int q = 0; q < RRR_DOBS_ANCHORS; q++)
                if (o->ta[q].on && o->ta[q].t < young)
                    young = o->ta[q].t;
            if (o->vf.fresh && !(young < stagger))
                torque_anchor_start(o, ta, d, theta, dv_obs);
        } else if (!(ta->t < TANCHOR_TIME)) {
            ta->on = 0; /* its turn comes again */
        } else {
            int j = 0;
            if (torque_anchor_step(o, ta, d, theta, reading, &j) && !bad) {
                *joint = j;
                bad = 1;
            }
        }
    }
    return bad;
}

rrr_err_t rrr_dobs_update(rrr_dobs_t *o, const rrr_model_t *m, const rrr_dyn_terms_t *d, const real_t theta[RRR_NLEG],
                          const real_t thetadot[RRR_NLEG], const real_t u[RRR_NLEG], int *joint)
{
    const real_t k1 = o->k1, k2 = o->k2, k3 = o->k3, ks = o->ks, kl = o->kl;
    rrr_err_t res = RRR_OK;
    real_t vn[RRR_NLEG]; /* the velocity the caller took the terms' n at (terms_at_w) */
    for (int i = 0; i < RRR_NLEG; i++)
        vn[i] = o->terms_at_w && o->started ? o->w[i] : thetadot[i];
    if (!o->started) {
        for (int i = 0; i < RRR_NLEG; i++) {
            o->th[i] = theta[i];
            o->w[i] = thetadot[i];
            o->d[i] = RR(0.0);
            o->r1[i] = o->r2[i] = theta[i];
            /* the anchored test from the start's velocity, the one the observer starts on */
            openloop_start(o, &o->anchor[i], i, theta[i], thetadot[i]);
        }
        real_t dv[RRR_NLEG]; /* the first torque anchor from the start too, before the terms change */
        for (int i = 0; i < RRR_NLEG; i++)
            dv[i] = velocity_uncertainty(o, i, thetadot[i], o->cfg.d_max);
        torque_anchor_start(o, &o->ta[0], d, theta, dv);
        /* the velocity it starts on is off by up to vq (the caller's: the readings' quantisation) */
        o->sx = o->sd = o->sd_slow = o->sd_long = RR(0.0);
        o->sv = o->vq > RR(0.0) ? o->vq : RR(0.0);
        o->anchor_fresh = 0;
        o->started = 1;
        o->settle = SETTLE_TICKS;
    } else {
        { /* the start's velocity error, corrected as the observer corrects (the reading exact) */
            const real_t se = rr_neg(o->sx);
            o->sx = rr_add(o->sx, rr_mul(k1, se));
            o->sv = rr_add(o->sv, rr_mul(k2, se));
            o->sd = rr_add(o->sd, rr_mul(k3, se));
            o->sd_slow = rr_add(o->sd_slow, rr_mul(ks, rr_sub(rr_fabs(o->sd), o->sd_slow)));
            o->sd_long = rr_add(o->sd_long, rr_mul(kl, rr_sub(rr_fabs(o->sd), o->sd_long)));
        }
        /* what the reading's quantisation and the start's velocity error put into d and its means */
        const real_t wq = rr_mul(o->cfg.wo, o->rpc > RR(0.0) ? o->rpc : RR(0.0)); /* wo rpc [rad/s] */
        const real_t q_fast = rr_add(rr_mul(o->qk_fast, wq), rr_fabs(o->sd));
        const real_t q_slow = rr_add(rr_mul(o->qk_slow, wq), o->sd_slow);
        const real_t q_long = rr_add(rr_mul(o->qk_long, wq), o->sd_long);
        const real_t q_still = rr_mul(Q_STILL, wq);
        for (int i = 0; i < RRR_NLEG; i++) { /* correct the prediction made a tick ago */
            const real_t e = rr_wrap_angle(rr_sub(theta[i], o->th[i]));
            o->th[i] = rr_add(o->th[i], rr_mul(k1, e));
            o->w[i] = rr_add(o->w[i], rr_mul(k2, e));
            o->d[i] = rr_add(o->d[i], rr_mul(k3, e));
            if (o->wb > RR(0.0)) { /* the tracking loop's correction (sense.c): kp = 2 wb, ki = wb^2 */
                const real_t hb = rr_mul(o->h, o->wb), el = o->lag_x[i];
                o->lag_x[i] = rr_sub(el, rr_mul(rr_mul(RR(2.0), hb), el));
                o->lag_v[i] = rr_sub(o->lag_v[i], rr_mul(rr_mul(hb, o->wb), el));
            } else {
                o->lag_x[i] = o->lag_v[i] = RR(0.0);
            }
            o->d_slow[i] = rr_add(o->d_slow[i], rr_mul(ks, rr_sub(o->d[i], o->d_slow[i])));
            { /* the reading's noise: what its second difference has beyond the model's h^2 a, in
               * units of 2^-10 rad (a few counts squared is below Q12.19's step in radians;
               * clamped at 60 units, 0.06 rad, so that the square stays in range) */
                real_t dd = rr_sub(rr_add(rr_sub(theta[i], rr_mul(RR(2.0), o->r1[i])), o->r2[i]),
                                   rr_mul(rr_mul(o->h, o->h), o->a[i]));
                dd = rr_mul(dd, NOISE_UNIT);
                dd = dd > RR(60.0) ? RR(60.0) : (dd < RR(-60.0) ? RR(-60.0) : dd);
                if (o->settle == 0)
                    o->e2[i] = rr_add(o->e2[i], rr_mul(ks, rr_sub(rr_mul(dd, dd), o->e2[i])));
                o->r2[i] = o->r1[i], o->r1[i] = theta[i];
            }
            /* o->s is still the scale of the prediction being corrected */
            o->s_fast[i] =
                o->s[i] > o->s_fast[i] ? o->s[i] : rr_add(o->s_fast[i], rr_mul(o->kf, rr_sub(o->s[i], o->s_fast[i])));
            o->s_slow[i] = rr_add(o->s_slow[i], rr_mul(ks, rr_sub(o->s[i], o->s_slow[i])));
            /* the slow test's scale, the mean of the envelope, not of s: d follows the terms' error
             * over the observer's settling, so at a move's end d_slow still holds what s had while s
             * falls (a plant 20 to 25 % off in B_s and D_s tripped 1 to 3 % of its moves there) */
            o->s_env[i] = rr_add(o->s_env[i], rr_mul(ks, rr_sub(o->s_fast[i], o->s_env[i])));
            o->d_long[i] = rr_add(o->d_long[i], rr_mul(kl, rr_sub(o->d[i], o->d_long[i])));
            o->s_long[i] = rr_add(o->s_long[i], rr_mul(kl, rr_sub(o->s[i], o->s_long[i])));
            /* the friction's bound through the same filters: d holds the friction of the last
             * 3 / wo (its envelope f_fast), its means the envelope's means */
            o->f_fast[i] =
                o->f[i] > o->f_fast[i] ? o->f[i] : rr_add(o->f_fast[i], rr_mul(o->kf, rr_sub(o->f[i], o->f_fast[i])));
            o->f_env[i] = rr_add(o->f_env[i], rr_mul(ks, rr_sub(o->f_fast[i], o->f_env[i])));
            o->f_long[i] = rr_add(o->f_long[i], rr_mul(kl, rr_sub(o->f_fast[i], o->f_long[i])));
            if (!rr_isfinite(o->d[i]) || !rr_isfinite(o->d_slow[i]))
                return RRR_E_NONFINITE;
            if (o->cfg.d_max > RR(0.0) && off_model(o, i, theta[i], thetadot[i], q_still) && res == RRR_OK) {
                *joint = i;
                res = RRR_E_DRIVE_RESIDUAL;
            }
            if (o->settle == 0 && res == RRR_OK &&
                ((o->cfg.d_max > RR(0.0) &&
                  rr_fabs(o->d[i]) >
                      rr_add(rr_add(rr_add(o->cfg.d_max, rr_mul(o->cfg.rel, o->s_fast[i])), o->f_fast[i]), q_fast)) ||
                 (o->cfg.slow_max > RR(0.0) &&
                  rr_fabs(o->d_slow[i]) >
                      rr_add(rr_add(rr_add(o->cfg.slow_max, rr_mul(o->cfg.rel, o->s_env[i])), o->f_env[i]), q_slow)) ||
                 (o->cfg.long_max > RR(0.0) &&
                  rr_fabs(o->d_long[i]) >
                      rr_add(rr_add(rr_add(o->cfg.long_max, rr_mul(o->cfg.rel, o->s_long[i])), o->f_long[i]),
                             q_long)))) {
                *joint = i;
                res = RRR_E_DRIVE_RESIDUAL;
            }
        }
        int tj = 0; /* the torque anchors, on all three joints at once */
        if (o->cfg.d_max > RR(0.0) && torque_anchors(o, d, theta, thetadot, &tj) && res == RRR_OK) {
            *joint = tj;
            res = RRR_E_DRIVE_RESIDUAL;
        }
        if (o->settle > 0)
            o->settle--;
        o->relatch = 0;
        o->anchor_fresh = 0;
    }
    rrr_err_t err = predict(o, m, d, vn, u);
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
    real_t vn[RRR_NLEG]; /* the velocity the caller took the terms' n at, held over the gap */
    for (int i = 0; i < RRR_NLEG; i++)
        vn[i] = o->terms_at_w ? o->w[i] : thetadot[i];
    o->relatch = 1; /* the open loops start again after the gap */
    /* and no velocity fix is carried across it: the fix's windows follow the model's motion
     * only at the ticks that ran (a fix made before a 6-tick gap at a PID start, carried on
     * without the gap's 0.4 rad/s, started the drift test 0.38 rad/s off and tripped it) */
    o->vf.valid = o->vf.have = 0;
    for (uint32_t k = 0; k < missed; k++) {
        rrr_err_t err = predict(o, m, d, vn, u);
        if (err != RRR_OK)
            return err;
    }
    return RRR_OK;
}
