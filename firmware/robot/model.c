/* model.c - the paper's robot parameters as data, Section 4.1 (model.h). */
#include "robot/model.h"

/* Section 4.1. b = a / sqrt(3) with a = 0.2 m; O3 = (L/2, L sqrt(3)/2), L = 1.2 m. */
#define LEGS(v)                                                                                                        \
    {                                                                                                                  \
        RR(v), RR(v), RR(v)                                                                                            \
    } /* the paper's three legs are the same */
const rrr_model_t rrr_model_paper = {
    .O = {{RR(0.0), RR(0.0)}, {RR(1.2), RR(0.0)}, {RR(0.6), RR(1.0392304845413263)}},
    .l1 = LEGS(0.581),
    .l2 = LEGS(0.620),
    .b = RR(0.11547005383792516),
    /* alpha = [7 pi/6, -pi/6, pi/2] */
    .alpha = {RR(3.6651914291880923), RR(-0.5235987755982988), RR(1.5707963267948966)},
    .cos_alpha = {RR(-0.8660254037844387), RR(0.8660254037844387), RR(0.0)},
    .sin_alpha = {RR(-0.5), RR(-0.5), RR(1.0)},
    .m1 = LEGS(2.072),
    .J1 = LEGS(0.13),
    .m2 = LEGS(0.750),
    .J2 = LEGS(0.03),
    .m3 = RR(0.978),
    .J3 = RR(0.007),
    .g = RR(0.0),
    .r = LEGS(10.0),
    .Jm = LEGS(0.01),
    .Km = LEGS(3.0),
    .Ke = LEGS(0.1),
    .Ra = LEGS(3.0),
    .sing_min_phiy = RR(0.05),
    .sing_min_ik = RR(0.05),
    .det_sign = -1, /* det A < 0 over the paper's workspace (phi within +-0.6 rad, and beyond) */
    /* rrr_model_derive's values for the above (tests/test_model.c checks them) */
    .d = {.inv_l2 = LEGS(1.6129032258064517),
          .bs = LEGS(10.0),
          .ds = LEGS(10.0),
          .m_tt0 = LEGS(1.660102348),
          .k2 = LEGS(0.102075),
          .h0 = LEGS(0.270165)},
    .source = "the paper, Section 4.1 (firmware/robot/model.c)",
    .source_hash = 0u,
};

void rrr_model_derive(rrr_model_t *m)
{
    for (int i = 0; i < RRR_NLEG; i++) {
        m->d.inv_l2[i] = rr_div(RR(1.0), m->l2[i]);
        m->d.bs[i] = rr_div(rr_mul(m->r[i], m->Km[i]), m->Ra[i]);
        m->d.ds[i] = rr_div(rr_mul(rr_mul(m->r[i], m->r[i]), rr_mul(m->Km[i], m->Ke[i])), m->Ra[i]);
        /* link 2 about the elbow; the legs' links and the rotor r^2 Jm about the base joint */
        m->d.k2[i] = rr_add(rr_mul(rr_mul(m->m2[i], RR(0.25)), rr_mul(m->l2[i], m->l2[i])), m->J2[i]);
        m->d.h0[i] = rr_mul(m->m2[i], rr_mul(m->l1[i], m->l2[i]));
        const real_t l11 = rr_mul(m->l1[i], m->l1[i]);
        const real_t legs = rr_dot3(rr_mul(m->m1[i], RR(0.25)), l11, rr_mul(m->r[i], m->r[i]), m->Jm[i], m->m2[i], l11);
        m->d.m_tt0[i] = rr_add(rr_add(m->J1[i], legs), m->d.k2[i]);
    }
}

real_t rrr_model_joint_inertia_min(const rrr_model_t *m, int i)
{
    /* the rotor's r^2 Jm and link 1 about its joint, J1 + m1 (l1 / 2)^2, which turns with theta_i
     * whatever the pose (the passive link and the platform only add) */
    const real_t lc = rr_mul(RR(0.5), m->l1[i]);
    return rr_add(rr_mul(rr_mul(m->r[i], m->r[i]), m->Jm[i]), rr_add(m->J1[i], rr_mul(m->m1[i], rr_mul(lc, lc))));
}
