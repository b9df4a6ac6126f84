#include "model.h"

/* Section 4.1. b = a / sqrt(3) with a = 0.2 m; O3 = (L/2, L sqrt(3)/2), L = 1.2 m. */
const rrr_model_t rrr_model_paper = {
    .O = {{RR(0.0), RR(0.0)}, {RR(1.2), RR(0.0)}, {RR(0.6), RR(1.0392304845413263)}},
    .l1 = RR(0.581),
    .l2 = RR(0.620),
    .b = RR(0.11547005383792516),
    /* alpha = [7 pi/6, -pi/6, pi/2] */
    .alpha = {RR(3.6651914291880923), RR(-0.5235987755982988), RR(1.5707963267948966)},
    .cos_alpha = {RR(-0.8660254037844387), RR(0.8660254037844387), RR(0.0)},
    .sin_alpha = {RR(-0.5), RR(-0.5), RR(1.0)},
    .m1 = RR(2.072), .J1 = RR(0.13),
    .m2 = RR(0.750), .J2 = RR(0.03),
    .m3 = RR(0.978), .J3 = RR(0.007),
    .g = RR(0.0),
    .r = RR(10.0),
    .Jm = RR(0.01),
    .Km = RR(3.0),
    .Ke = RR(0.1),
    .Ra = RR(3.0),
    .sing_min_phiy = RR(0.05),
    .sing_min_ik = RR(0.05),
    .det_sign = -1, /* det A < 0 over the paper's workspace (phi within +-0.6 rad, and beyond) */
    /* rrr_model_derive's values for the above (tests/test_runtime.c checks them) */
    .d = {.inv_l2 = RR(1.6129032258064517), .bs = RR(10.0), .ds = RR(10.0),
          .m_tt0 = RR(1.660102348), .k2 = RR(0.102075), .h0 = RR(0.270165)},
};

void rrr_model_derive(rrr_model_t *m)
{
    m->d.inv_l2 = rr_div(RR(1.0), m->l2);
    m->d.bs = rr_div(rr_mul(m->r, m->Km), m->Ra);
    m->d.ds = rr_div(rr_mul(rr_mul(m->r, m->r), rr_mul(m->Km, m->Ke)), m->Ra);
    /* link 2 about the elbow; the legs' links and the rotor r^2 Jm about the base joint */
    m->d.k2 = rr_add(rr_mul(rr_mul(m->m2, RR(0.25)), rr_mul(m->l2, m->l2)), m->J2);
    m->d.h0 = rr_mul(m->m2, rr_mul(m->l1, m->l2));
    const real_t l11 = rr_mul(m->l1, m->l1);
    const real_t legs = rr_dot3(rr_mul(m->m1, RR(0.25)), l11, rr_mul(m->r, m->r), m->Jm, m->m2, l11);
    m->d.m_tt0 = rr_add(rr_add(m->J1, legs), m->d.k2);
}
