/* dynamics.c - the robot's dynamics in the structured form the laws need (dynamics.h). */
#include "robot/dynamics.h"

#include <stddef.h>

void rrr_dyn_leg_mass(const rrr_model_t *m, int i, real_t cos_beta, real_t *m_tt, real_t *m_tb, real_t *m_bb)
{
    const real_t h = rr_mul(m->d.h0[i], cos_beta);
    *m_tt = rr_add(m->d.m_tt0[i], h);
    *m_tb = rr_add(m->d.k2[i], rr_mul(RR(0.5), h));
    *m_bb = m->d.k2[i];
}

void rrr_dyn_mass_matrix(const rrr_model_t *m, const real_t q[RRR_NQ], real_t M[RRR_NQ * RRR_NQ])
{
    for (int k = 0; k < RRR_NQ * RRR_NQ; k++)
        M[k] = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t a, b, c;
        rrr_dyn_leg_mass(m, i, rr_cos(q[3 + i]), &a, &b, &c);
        M[i * RRR_NQ + i] = a;
        M[i * RRR_NQ + 3 + i] = b;
        M[(3 + i) * RRR_NQ + i] = b;
        M[(3 + i) * RRR_NQ + 3 + i] = c;
    }
    M[6 * RRR_NQ + 6] = m->m3;
    M[7 * RRR_NQ + 7] = m->m3;
    M[8 * RRR_NQ + 8] = m->J3;
}

/* g_s(q) = dPi/dq for gravity along -y (only when m->g != 0). */
static void gravity_s(const rrr_model_t *m, const rrr_kin_eval_t *ev, real_t gs[RRR_NQ])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        const real_t a1 =
            rr_add(rr_mul(rr_mul(RR(0.5), m->m1[i]), m->l1[i]), rr_mul(m->m2[i], m->l1[i])); /* theta_i's arm */
        const real_t a2 = rr_mul(m->m2[i], rr_mul(RR(0.5), m->l2[i]));                       /* link 2's arm */
        gs[i] = rr_mul(m->g, rr_dot2(a1, ev->ct[i], a2, ev->cp[i]));
        gs[3 + i] = rr_mul(m->g, rr_mul(a2, ev->cp[i]));
    }
    gs[6] = RR(0.0);
    gs[7] = rr_mul(m->g, m->m3);
    gs[8] = RR(0.0);
}

/* R^T w for a 9-vector w: w_theta - Phi_theta^T Phi_y^-T w_y. */
static void project(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t w[RRR_NQ], real_t out[RRR_NLEG])
{
    real_t z[RRR_NY], pz[RRR_NLEG];
    rrr_kin_solve_y_t(m, ev, w + RRR_NLEG, z);
    rrr_kin_phi_theta_t_mul(m, ev, z, pz);
    for (int i = 0; i < RRR_NLEG; i++)
        out[i] = rr_sub(w[i], pz[i]);
}

/* rrr_dyn_inverse, with v = NULL for v = 0 (the terms n: no Phi_theta product) */
static void inverse(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                    const real_t ydot[RRR_NY], const real_t *v, real_t tau[RRR_NLEG])
{
    static const real_t zero[RRR_NLEG] = {RR(0.0), RR(0.0), RR(0.0)};
    /* dependent accelerations for thetaddot = v: Phi_theta v + Phi_y yddot + gamma = 0 */
    real_t gamma[RRR_NY], rhs[RRR_NY], yddot[RRR_NY];
    rrr_kin_gamma(m, ev, thetadot, ydot, gamma);
    if (v) {
        rrr_kin_phi_theta_mul(m, ev, v, rhs);
        for (int k = 0; k < RRR_NY; k++)
            rhs[k] = rr_neg(rr_add(rhs[k], gamma[k]));
    } else {
        v = zero;
        for (int k = 0; k < RRR_NY; k++)
            rhs[k] = rr_neg(gamma[k]);
    }
    rrr_kin_solve_y(m, ev, rhs, yddot);

    /* w = M_s qddot* + c_s(q, qdot) (+ g_s), leg by leg (eq. 1) */
    real_t w[RRR_NQ];
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t mtt, mtb, mbb;
        rrr_dyn_leg_mass(m, i, ev->cb[i], &mtt, &mtb, &mbb);
        const real_t h = rr_mul(m->d.h0[i], ev->sb[i]);
        const real_t td = thetadot[i], bd = ydot[i];
        const real_t c_t = rr_mul(h, rr_dot2(td, bd, rr_mul(RR(0.5), bd), bd)); /* h (td bd + bd^2 / 2) */
        w[i] = rr_sub(rr_dot2(mtt, v[i], mtb, yddot[i]), c_t);
        w[3 + i] = rr_add(rr_dot2(mtb, v[i], mbb, yddot[i]), rr_mul(rr_mul(RR(0.5), h), rr_mul(td, td)));
    }
    w[6] = rr_mul(m->m3, yddot[3]);
    w[7] = rr_mul(m->m3, yddot[4]);
    w[8] = rr_mul(m->J3, yddot[5]);
    if (m->g != RR(0.0)) {
        real_t gs[RRR_NQ];
        gravity_s(m, ev, gs);
        for (int k = 0; k < RRR_NQ; k++)
            w[k] = rr_add(w[k], gs[k]);
    }
    project(m, ev, w, tau);
    for (int i = 0; i < RRR_NLEG; i++) /* D_theta = R^T D_s R = diag(D_s,i) on the active joints */
        tau[i] = rr_add(tau[i], rr_mul(rrr_model_ds(m, i), thetadot[i]));
}

void rrr_dyn_n_at(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t v[RRR_NLEG], real_t n[RRR_NLEG])
{
    real_t rhs[RRR_NY], ydot[RRR_NY];
    rrr_kin_phi_theta_mul(m, ev, v, rhs);
    rrr_kin_solve_y(m, ev, rhs, ydot);
    for (int k = 0; k < RRR_NY; k++)
        ydot[k] = rr_neg(ydot[k]);
    inverse(m, ev, v, ydot, NULL, n);
}

void rrr_dyn_inverse(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                     const real_t ydot[RRR_NY], const real_t v[RRR_NLEG], real_t tau[RRR_NLEG])
{
    inverse(m, ev, thetadot, ydot, v, tau);
}

void rrr_dyn_gravity(const rrr_model_t *m, const rrr_kin_eval_t *ev, real_t g_theta[RRR_NLEG])
{
    if (m->g == RR(0.0)) {
        for (int i = 0; i < RRR_NLEG; i++)
            g_theta[i] = RR(0.0);
        return;
    }
    real_t gs[RRR_NQ];
    gravity_s(m, ev, gs);
    project(m, ev, gs, g_theta);
}

void rrr_dyn_mass_theta(const rrr_model_t *m, const rrr_kin_eval_t *ev, real_t M[RRR_NLEG * RRR_NLEG])
{
    /* Y[j] = (betaddot, xddot) for thetaddot = e_j: Phi_y Y[j] = -Phi_theta e_j, whose only rows
     * are leg j's, -(l1 s_theta_j + l2 s_psi_j, -(l1 c_theta_j + l2 c_psi_j)). Projected on n_j
     * (rrr_kin_solve_y) that is -l1 sin beta_j, so x'' = Ainv[:, j] (-l1 sin beta_j); on t_j it is
     * -(l1 cos beta_j + l2). */
    real_t Y[RRR_NLEG][RRR_NY];
    for (int j = 0; j < RRR_NLEG; j++) {
        const real_t rho = rr_neg(rr_mul(m->l1[j], ev->sb[j]));
        real_t *x = Y[j] + RRR_NLEG;
        for (int k = 0; k < RRR_NLEG; k++)
            x[k] = rr_mul(ev->Ainv[3 * k + j], rho);
        const real_t bz = rr_mul(m->b, x[2]);
        for (int i = 0; i < RRR_NLEG; i++) {
            /* l2 betaddot_i = t_i^T (r_i - P_i x''), as in rrr_kin_solve_y */
            const real_t px = rr_sub(rr_mul(ev->sa[i], bz), x[0]);
            const real_t py = rr_neg(rr_add(x[1], rr_mul(ev->ca[i], bz)));
            const real_t tr = i == j ? rr_neg(rr_add(rr_mul(m->l1[j], ev->cb[j]), m->l2[j])) : RR(0.0);
            Y[j][i] = rr_mul(rr_sub(tr, rr_dot2(rr_neg(ev->sp[i]), px, ev->cp[i], py)), m->d.inv_l2[i]);
        }
    }
    real_t mtt[RRR_NLEG], mtb[RRR_NLEG], mbb[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++)
        rrr_dyn_leg_mass(m, i, ev->cb[i], &mtt[i], &mtb[i], &mbb[i]);
    /* R^T M_s R, R's column j = [e_j; Y[j]]: leg i gives d_ij d_ik mtt_i + (d_ij Y_ki + Y_ji d_ik)
     * mtb_i + Y_ji Y_ki mbb_i; the platform m3 (x''_j . x''_k) + J3 phi''_j phi''_k */
    for (int j = 0; j < RRR_NLEG; j++)
        for (int k = j; k < RRR_NLEG; k++) {
            real_t s = rr_dot2(m->m3, rr_dot2(Y[j][3], Y[k][3], Y[j][4], Y[k][4]), m->J3, rr_mul(Y[j][5], Y[k][5]));
            s = rr_add(s, rr_dot3(mbb[0], rr_mul(Y[j][0], Y[k][0]), mbb[1], rr_mul(Y[j][1], Y[k][1]), mbb[2],
                                  rr_mul(Y[j][2], Y[k][2])));
            s = rr_add(s, rr_dot2(mtb[j], Y[k][j], mtb[k], Y[j][k]));
            if (j == k)
                s = rr_add(s, mtt[j]);
            M[3 * j + k] = M[3 * k + j] = s;
        }
}

void rrr_dyn_terms(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                   const real_t ydot[RRR_NY], rrr_dyn_terms_t *d)
{
    inverse(m, ev, thetadot, ydot, NULL, d->n);
    rrr_dyn_mass_theta(m, ev, d->M);
}

const rrr_dyn_terms_t *rrr_dyn_cached(rrr_dyn_cache_t *c, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                                      const real_t ydot[RRR_NY])
{
    if (!c->valid) {
        rrr_dyn_terms(c->m, ev, thetadot, ydot, &c->terms);
        c->valid = 1;
    }
    return &c->terms;
}

void rrr_dyn_torque(const rrr_dyn_terms_t *d, const real_t v[RRR_NLEG], real_t tau[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        tau[i] = rr_add(rr_dot3(d->M[3 * i], v[0], d->M[3 * i + 1], v[1], d->M[3 * i + 2], v[2]), d->n[i]);
}
