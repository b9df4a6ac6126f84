#include "dynamics.h"

void rrr_dyn_leg_mass(const rrr_model_t *m, real_t cos_beta, real_t *m_tt, real_t *m_tb, real_t *m_bb)
{
    const real_t k2 = m->m2 * m->l2 * m->l2 * RR(0.25) + m->J2; /* link 2 about the elbow */
    const real_t h = m->m2 * m->l1 * m->l2 * cos_beta;
    *m_tt = m->J1 + m->m1 * m->l1 * m->l1 * RR(0.25) + m->r * m->r * m->Jm + m->m2 * m->l1 * m->l1 + k2 + h;
    *m_tb = k2 + RR(0.5) * h;
    *m_bb = k2;
}

void rrr_dyn_mass_matrix(const rrr_model_t *m, const real_t q[RRR_NQ], real_t M[RRR_NQ * RRR_NQ])
{
    for (int k = 0; k < RRR_NQ * RRR_NQ; k++)
        M[k] = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t a, b, c;
        rrr_dyn_leg_mass(m, rr_cos(q[3 + i]), &a, &b, &c);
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
        gs[i] = m->g * (m->m1 * m->l1 * RR(0.5) * ev->ct[i] + m->m2 * (m->l1 * ev->ct[i] + m->l2 * RR(0.5) * ev->cp[i]));
        gs[3 + i] = m->g * m->m2 * m->l2 * RR(0.5) * ev->cp[i];
    }
    gs[6] = RR(0.0);
    gs[7] = m->g * m->m3;
    gs[8] = RR(0.0);
}

/* R^T w for a 9-vector w: w_theta - Phi_theta^T Phi_y^-T w_y. */
static void project(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t w[RRR_NQ], real_t out[RRR_NLEG])
{
    real_t z[RRR_NY], pz[RRR_NLEG];
    rrr_kin_solve_y_t(m, ev, w + RRR_NLEG, z);
    rrr_kin_phi_theta_t_mul(m, ev, z, pz);
    for (int i = 0; i < RRR_NLEG; i++)
        out[i] = w[i] - pz[i];
}

void rrr_dyn_inverse(const rrr_model_t *m, const rrr_kin_eval_t *ev, const real_t thetadot[RRR_NLEG],
                     const real_t ydot[RRR_NY], const real_t v[RRR_NLEG], real_t tau[RRR_NLEG])
{
    /* dependent accelerations for thetaddot = v: Phi_theta v + Phi_y yddot + gamma = 0 */
    real_t gamma[RRR_NY], rhs[RRR_NY], yddot[RRR_NY];
    rrr_kin_gamma(m, ev, thetadot, ydot, gamma);
    rrr_kin_phi_theta_mul(m, ev, v, rhs);
    for (int k = 0; k < RRR_NY; k++)
        rhs[k] = -(rhs[k] + gamma[k]);
    rrr_kin_solve_y(m, ev, rhs, yddot);

    /* w = M_s qddot* + c_s(q, qdot) (+ g_s), leg by leg (eq. 1) */
    real_t w[RRR_NQ];
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t mtt, mtb, mbb;
        rrr_dyn_leg_mass(m, ev->cb[i], &mtt, &mtb, &mbb);
        const real_t h = m->m2 * m->l1 * m->l2 * ev->sb[i];
        const real_t td = thetadot[i], bd = ydot[i];
        w[i] = mtt * v[i] + mtb * yddot[i] - h * (td * bd + RR(0.5) * bd * bd);
        w[3 + i] = mtb * v[i] + mbb * yddot[i] + RR(0.5) * h * td * td;
    }
    w[6] = m->m3 * yddot[3];
    w[7] = m->m3 * yddot[4];
    w[8] = m->J3 * yddot[5];
    if (m->g != RR(0.0)) {
        real_t gs[RRR_NQ];
        gravity_s(m, ev, gs);
        for (int k = 0; k < RRR_NQ; k++)
            w[k] += gs[k];
    }
    project(m, ev, w, tau);
    const real_t D = rrr_model_ds(m); /* D_theta = R^T D_s R = D on the active joints */
    for (int i = 0; i < RRR_NLEG; i++)
        tau[i] += D * thetadot[i];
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
