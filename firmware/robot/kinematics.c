/* kinematics.c - constraints, Jacobians and inverse kinematics (kinematics.h). */
#include "robot/kinematics.h"

/* The platform matrix A from the legs' and the platform's trigonometry, its inverse (when
 * inverse != 0: the tick's solves need it, the inverse kinematics does not), and the Phi_y
 * measure: |det A'| / prod_i |A'_i| with A' = A whose third column is divided by b. Returns
 * RRR_E_SINGULAR for a zero or non-finite det. */
static rrr_err_t platform_matrix(const rrr_model_t *m, rrr_kin_eval_t *ev, int inverse)
{
    real_t prod = RR(1.0), s3[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        s3[i] = rr_dot2(ev->sa[i], ev->cp[i], rr_neg(ev->ca[i]), ev->sp[i]); /* sin(phi + alpha_i - psi_i) */
        ev->A[3 * i + 0] = rr_neg(ev->cp[i]);
        ev->A[3 * i + 1] = rr_neg(ev->sp[i]);
        ev->A[3 * i + 2] = rr_mul(m->b, s3[i]);
        prod = rr_mul(prod, rr_add(RR(1.0), rr_mul(s3[i], s3[i])));
    }
    rrr_err_t err = RRR_OK;
    if (inverse) {
        err = rrr_la_inv3(ev->A, ev->Ainv, &ev->det);
    } else {
        const real_t *a = ev->A;
        ev->det = rr_dot3(a[0], rr_dot2(a[4], a[8], rr_neg(a[5]), a[7]), a[1], rr_dot2(a[5], a[6], rr_neg(a[3]), a[8]),
                          a[2], rr_dot2(a[3], a[7], rr_neg(a[4]), a[6]));
        if (!rr_isfinite(ev->det) || ev->det == RR(0.0))
            err = RRR_E_SINGULAR;
    }
    ev->sing_phiy = err == RRR_OK ? rr_div(rr_fabs(ev->det), rr_mul(m->b, rr_sqrt(prod))) : RR(0.0);
    return err;
}

static void platform_trig(const rrr_model_t *m, real_t phi, rrr_kin_eval_t *ev)
{
    real_t sphi, cphi;
    rr_sincos(phi, &sphi, &cphi);
    for (int i = 0; i < RRR_NLEG; i++) {
        ev->sa[i] = rr_dot2(sphi, m->cos_alpha[i], cphi, m->sin_alpha[i]);
        ev->ca[i] = rr_dot2(cphi, m->cos_alpha[i], rr_neg(sphi), m->sin_alpha[i]);
    }
}

rrr_err_t rrr_kin_eval(const rrr_model_t *m, const real_t theta[RRR_NLEG], const real_t y[RRR_NY], rrr_kin_eval_t *ev)
{
    platform_trig(m, y[5], ev);
    ev->sing_ik = RR(1.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        rr_sincos(theta[i], &ev->st[i], &ev->ct[i]);
        rr_sincos(rr_add(theta[i], y[i]), &ev->sp[i], &ev->cp[i]);
        /* beta = psi - theta by angle subtraction: no extra trigonometry */
        ev->sb[i] = rr_dot2(ev->sp[i], ev->ct[i], rr_neg(ev->cp[i]), ev->st[i]);
        ev->cb[i] = rr_dot2(ev->cp[i], ev->ct[i], ev->sp[i], ev->st[i]);
        ev->sing_ik = rr_min(ev->sing_ik, rr_fabs(ev->sb[i]));
    }
    rrr_err_t err = platform_matrix(m, ev, 1);
    if (err != RRR_OK)
        return err;
    if (!(ev->sing_phiy >= m->sing_min_phiy))
        return RRR_E_NEAR_SINGULAR;
    return RRR_OK;
}

void rrr_kin_phi_ev(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t x[RRR_NLEG], real_t phi[RRR_NY])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        phi[2 * i] = rr_add(rr_sub(m->O[i][0], x[0]),
                            rr_dot3(m->l1[i], ev->ct[i], m->l2[i], ev->cp[i], rr_neg(m->b), ev->ca[i]));
        phi[2 * i + 1] = rr_add(rr_sub(m->O[i][1], x[1]),
                                rr_dot3(m->l1[i], ev->st[i], m->l2[i], ev->sp[i], rr_neg(m->b), ev->sa[i]));
    }
}

void rrr_kin_phi(const rrr_model_t *m, const real_t q[RRR_NQ], real_t phi[RRR_NY])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t st, ct, sp, cp, sa, ca;
        rr_sincos(q[i], &st, &ct);
        rr_sincos(rr_add(q[i], q[3 + i]), &sp, &cp);
        rr_sincos(rr_add(q[8], m->alpha[i]), &sa, &ca);
        phi[2 * i] = rr_add(rr_sub(m->O[i][0], q[6]), rr_dot3(m->l1[i], ct, m->l2[i], cp, rr_neg(m->b), ca));
        phi[2 * i + 1] = rr_add(rr_sub(m->O[i][1], q[7]), rr_dot3(m->l1[i], st, m->l2[i], sp, rr_neg(m->b), sa));
    }
}

void rrr_kin_jacobians(const rrr_model_t *m, const real_t q[RRR_NQ], real_t Phi_theta[RRR_NY * RRR_NLEG],
                       real_t Phi_y[RRR_NY * RRR_NY])
{
    for (int k = 0; k < RRR_NY * RRR_NLEG; k++)
        Phi_theta[k] = RR(0.0);
    for (int k = 0; k < RRR_NY * RRR_NY; k++)
        Phi_y[k] = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t st, ct, sp, cp, sa, ca;
        rr_sincos(q[i], &st, &ct);
        rr_sincos(rr_add(q[i], q[3 + i]), &sp, &cp);
        rr_sincos(rr_add(q[8], m->alpha[i]), &sa, &ca);
        int rx = 2 * i, ry = 2 * i + 1;
        Phi_theta[rx * 3 + i] = rr_neg(rr_dot2(m->l1[i], st, m->l2[i], sp));
        Phi_theta[ry * 3 + i] = rr_dot2(m->l1[i], ct, m->l2[i], cp);
        Phi_y[rx * 6 + i] = rr_neg(rr_mul(m->l2[i], sp));
        Phi_y[ry * 6 + i] = rr_mul(m->l2[i], cp);
        Phi_y[rx * 6 + 3] = RR(-1.0);
        Phi_y[ry * 6 + 4] = RR(-1.0);
        Phi_y[rx * 6 + 5] = rr_mul(m->b, sa);
        Phi_y[ry * 6 + 5] = rr_neg(rr_mul(m->b, ca));
    }
}

void rrr_kin_phi_theta_mul(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t v[RRR_NLEG], real_t out[RRR_NY])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        out[2 * i] = rr_mul(rr_neg(rr_dot2(m->l1[i], ev->st[i], m->l2[i], ev->sp[i])), v[i]);
        out[2 * i + 1] = rr_mul(rr_dot2(m->l1[i], ev->ct[i], m->l2[i], ev->cp[i]), v[i]);
    }
}

void rrr_kin_phi_theta_t_mul(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t z[RRR_NY],
                             real_t out[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        out[i] = rr_dot2(rr_neg(rr_dot2(m->l1[i], ev->st[i], m->l2[i], ev->sp[i])), z[2 * i],
                         rr_dot2(m->l1[i], ev->ct[i], m->l2[i], ev->cp[i]), z[2 * i + 1]);
}

void rrr_kin_solve_y(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t r[RRR_NY], real_t z[RRR_NY])
{
    real_t rho[3], zx[3];
    for (int i = 0; i < RRR_NLEG; i++) /* n_i^T r_i */
        rho[i] = rr_dot2(ev->cp[i], r[2 * i], ev->sp[i], r[2 * i + 1]);
    for (int i = 0; i < RRR_NLEG; i++) /* A zx = rho */
        zx[i] = rr_dot3(ev->Ainv[3 * i], rho[0], ev->Ainv[3 * i + 1], rho[1], ev->Ainv[3 * i + 2], rho[2]);
    for (int i = 0; i < RRR_NLEG; i++) {
        /* beta_i from the t_i component of leg i's rows: l2 zb = t_i^T (r_i - P_i zx) */
        real_t bz = rr_mul(m->b, zx[2]);
        real_t px = rr_sub(rr_mul(ev->sa[i], bz), zx[0]);
        real_t py = rr_neg(rr_add(zx[1], rr_mul(ev->ca[i], bz)));
        z[i] = rr_mul(rr_dot2(rr_neg(ev->sp[i]), rr_sub(r[2 * i], px), ev->cp[i], rr_sub(r[2 * i + 1], py)),
                      m->d.inv_l2[i]);
    }
    z[3] = zx[0];
    z[4] = zx[1];
    z[5] = zx[2];
}

void rrr_kin_solve_y_t(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t w[RRR_NY], real_t z[RRR_NY])
{
    /* z_i = mu_i t_i + nu_i n_i; the beta columns give mu_i = w_beta_i / l2,
     * the x columns give A^T nu = w_x - sum_i mu_i P_i^T t_i. */
    real_t mu[3], g[3], nu[3];
    g[0] = w[3];
    g[1] = w[4];
    g[2] = w[5];
    for (int i = 0; i < RRR_NLEG; i++) {
        mu[i] = rr_mul(w[i], m->d.inv_l2[i]);
        /* P_i^T t_i = (sin psi, -cos psi, -b cos(phi + alpha_i - psi)) */
        real_t c3 = rr_dot2(ev->ca[i], ev->cp[i], ev->sa[i], ev->sp[i]);
        g[0] = rr_sub(g[0], rr_mul(mu[i], ev->sp[i]));
        g[1] = rr_add(g[1], rr_mul(mu[i], ev->cp[i]));
        g[2] = rr_add(g[2], rr_mul(mu[i], rr_mul(m->b, c3)));
    }
    for (int i = 0; i < RRR_NLEG; i++) /* A^T nu = g */
        nu[i] = rr_dot3(ev->Ainv[i], g[0], ev->Ainv[3 + i], g[1], ev->Ainv[6 + i], g[2]);
    for (int i = 0; i < RRR_NLEG; i++) {
        z[2 * i] = rr_dot2(rr_neg(mu[i]), ev->sp[i], nu[i], ev->cp[i]);
        z[2 * i + 1] = rr_dot2(mu[i], ev->cp[i], nu[i], ev->sp[i]);
    }
}

void rrr_kin_gamma(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                   const real_t ydot[RRR_NY], real_t gamma[RRR_NY])
{
    real_t w2 = rr_mul(ydot[5], ydot[5]);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t t2 = rr_mul(thetadot[i], thetadot[i]);
        real_t psid = rr_add(thetadot[i], ydot[i]);
        real_t p2 = rr_mul(psid, psid);
        /* -l1 e(theta) thetadot^2 - l2 e(psi) psidot^2 + b e(phi + alpha) phidot^2 */
        real_t l1t2 = rr_mul(m->l1[i], t2), l2p2 = rr_mul(m->l2[i], p2), bw2 = rr_mul(m->b, w2);
        gamma[2 * i] = rr_dot3(rr_neg(l1t2), ev->ct[i], rr_neg(l2p2), ev->cp[i], bw2, ev->ca[i]);
        gamma[2 * i + 1] = rr_dot3(rr_neg(l1t2), ev->st[i], rr_neg(l2p2), ev->sp[i], bw2, ev->sa[i]);
    }
}

rrr_err_t rrr_kin_mode(const rrr_model_t *m, const rrr_kin_eval_t *ev)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (!(ev->sb[i] < RR(0.0)))
            return RRR_E_ASSEMBLY;
    if (!(m->det_sign < 0 ? ev->det < RR(0.0) : ev->det > RR(0.0)))
        return RRR_E_BRANCH;
    return RRR_OK;
}

/* rrr_kin_ik; with_beta = 0 leaves out->beta as it is (rrr_kin_ik_joints). One copy for both. */
RRR_NOINLINE static rrr_err_t ik(const rrr_model_t *m, const real_t x[RRR_NLEG], const real_t xdot[RRR_NLEG],
                                 const real_t xddot[RRR_NLEG], rrr_ik_t *out, int with_beta)
{
    static const real_t zero[RRR_NLEG] = {RR(0.0), RR(0.0), RR(0.0)};
    if (xdot == 0)
        xdot = zero;
    if (xddot == 0)
        xddot = zero;
    if (!rr_all_finite(x, 3) || !rr_all_finite(xdot, 3) || !rr_all_finite(xddot, 3))
        return RRR_E_NONFINITE;

    rrr_kin_eval_t ev;
    platform_trig(m, x[2], &ev);
    ev.sing_ik = RR(1.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        /* leg i reaches B_i = x + b e(phi + alpha_i) from O_i: d = B_i - O_i */
        const real_t dx = rr_add(rr_sub(x[0], m->O[i][0]), rr_mul(m->b, ev.ca[i]));
        const real_t dy = rr_add(rr_sub(x[1], m->O[i][1]), rr_mul(m->b, ev.sa[i]));
        const real_t d2 = rr_dot2(dx, dx, dy, dy);
        /* position level: the constants as expressions and divisions, rounded once (a
         * rounded constant or a reciprocal's product shows in Q12.19 at the micrometre) */
        const real_t cb = rr_div(rr_sub(d2, rr_dot2(m->l1[i], m->l1[i], m->l2[i], m->l2[i])),
                                 rr_mul(RR(2.0), rr_mul(m->l1[i], m->l2[i])));
        if (!rr_isfinite(cb) || !(cb >= RR(-1.0) && cb <= RR(1.0)))
            return RRR_E_UNREACHABLE;
        const real_t sb = rr_neg(rr_sqrt(rr_sub(RR(1.0), rr_mul(cb, cb)))); /* Delta_s(-1,-1,-1) */
        /* e(theta) is d turned back by the elbow's angle gamma, where
         * D (cos gamma, sin gamma) = (m->l1[i] + m->l2[i] cb, m->l2[i] sb) and D^2 = d2: no inverse trigonometry */
        const real_t k1 = rr_add(m->l1[i], rr_mul(m->l2[i], cb)), k2 = rr_mul(m->l2[i], sb);
        ev.ct[i] = rr_div(rr_dot2(dx, k1, dy, k2), d2);
        ev.st[i] = rr_div(rr_dot2(dy, k1, rr_neg(dx), k2), d2);
        ev.cb[i] = cb;
        ev.sb[i] = sb;
        ev.cp[i] = rr_dot2(ev.ct[i], cb, rr_neg(ev.st[i]), sb);
        ev.sp[i] = rr_dot2(ev.st[i], cb, ev.ct[i], sb);
        ev.sing_ik = rr_min(ev.sing_ik, rr_fabs(sb));
        if (with_beta)
            out->beta[i] = rr_atan2(sb, cb);
        out->theta[i] = rr_atan2(ev.st[i], ev.ct[i]);
    }
    rrr_err_t err = platform_matrix(m, &ev, 0);
    if (err != RRR_OK)
        return err;
    if (!(ev.sing_phiy >= m->sing_min_phiy) || !(ev.sing_ik >= m->sing_min_ik))
        return RRR_E_NEAR_SINGULAR;
    if ((err = rrr_kin_mode(m, &ev)) != RRR_OK)
        return err;

    /* Velocity: projecting leg i's velocity constraint on n_i removes betadot_i:
     * m->l1[i] sin(beta_i) thetadot_i + A_i xdot = 0; its t_i part gives betadot_i. */
    real_t ydot[RRR_NY], inv_l1sb[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t axd = rr_dot3(ev.A[3 * i], xdot[0], ev.A[3 * i + 1], xdot[1], ev.A[3 * i + 2], xdot[2]);
        inv_l1sb[i] = rr_div(RR(1.0), rr_mul(m->l1[i], ev.sb[i]));
        out->thetadot[i] = rr_neg(rr_mul(axd, inv_l1sb[i]));
        real_t c3 = rr_dot2(ev.ca[i], ev.cp[i], ev.sa[i], ev.sp[i]);
        real_t tpx = rr_dot3(ev.sp[i], xdot[0], rr_neg(ev.cp[i]), xdot[1], rr_neg(rr_mul(m->b, c3)), xdot[2]);
        out->betadot[i] = rr_neg(rr_mul(
            rr_add(rr_mul(rr_add(rr_mul(m->l1[i], ev.cb[i]), m->l2[i]), out->thetadot[i]), tpx), m->d.inv_l2[i]));
        ydot[i] = out->betadot[i];
        ydot[3 + i] = xdot[i];
    }
    /* Acceleration: Phi_theta thetaddot + Phi_y yddot + gamma = 0, projected on n_i. */
    real_t gamma[RRR_NY];
    rrr_kin_gamma(m, &ev, out->thetadot, ydot, gamma);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t axdd = rr_dot3(ev.A[3 * i], xddot[0], ev.A[3 * i + 1], xddot[1], ev.A[3 * i + 2], xddot[2]);
        real_t ng = rr_dot2(ev.cp[i], gamma[2 * i], ev.sp[i], gamma[2 * i + 1]);
        out->thetaddot[i] = rr_neg(rr_mul(rr_add(axdd, ng), inv_l1sb[i]));
        if (!rr_isfinite(out->thetadot[i]) || !rr_isfinite(out->betadot[i]) || !rr_isfinite(out->thetaddot[i]))
            return RRR_E_NONFINITE; /* in fixed point: an overflow near the workspace's edge */
    }
    return RRR_OK;
}

rrr_err_t rrr_kin_ik(const rrr_model_t *m, const real_t x[RRR_NLEG], const real_t xdot[RRR_NLEG],
                     const real_t xddot[RRR_NLEG], rrr_ik_t *out)
{
    return ik(m, x, xdot, xddot, out, 1);
}

rrr_err_t rrr_kin_ik_joints(const rrr_model_t *m, const real_t x[RRR_NLEG], const real_t xdot[RRR_NLEG],
                            const real_t xddot[RRR_NLEG], rrr_ik_t *out)
{
    return ik(m, x, xdot, xddot, out, 0);
}
