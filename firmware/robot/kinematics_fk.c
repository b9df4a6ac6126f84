/* kinematics_fk.c - forward kinematics and its continuation along a joint path (kinematics.h):
 * set-up and command code (a start, a CLEAR's re-establishment), never the tick, so the board
 * builds it for size. */
#include "robot/kinematics.h"

rrr_err_t rrr_kin_fk(const rrr_model_t *m, const real_t theta[RRR_NLEG], real_t y[RRR_NY], real_t tol, int max_iter)
{
    if (!rr_all_finite(theta, 3) || !rr_all_finite(y, 6))
        return RRR_E_NONFINITE;
    if (!(tol > RR(0.0)) || max_iter < 1)
        return RRR_E_ARG;
    rrr_kin_eval_t ev;
    real_t phi[RRR_NY], dy[RRR_NY];
    for (int it = 0; it <= max_iter; it++) {
        rrr_err_t err = rrr_kin_eval(m, theta, y, &ev);
        if (err != RRR_OK && err != RRR_E_NEAR_SINGULAR)
            return err;
        rrr_kin_phi_ev(m, &ev, y + 3, phi);
        real_t res = rrr_la_norm_inf(phi, RRR_NY);
        if (!rr_isfinite(res))
            return RRR_E_NONFINITE;
        if (res <= tol) {
            if (err == RRR_E_NEAR_SINGULAR)
                return err;
            return rrr_kin_mode(m, &ev);
        }
        if (it == max_iter)
            break;
        rrr_kin_solve_y(m, &ev, phi, dy);
        for (int k = 0; k < RRR_NY; k++)
            y[k] = rr_sub(y[k], dy[k]);
    }
    return RRR_E_NO_CONVERGENCE;
}

rrr_err_t rrr_kin_follow(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t theta1[RRR_NLEG],
                         real_t y[RRR_NY], int n)
{
    real_t d[RRR_NLEG], th[RRR_NLEG], dmax = RR(0.0);
    if (n < 1)
        return RRR_E_ARG;
    for (int i = 0; i < RRR_NLEG; i++) {
        d[i] = rr_wrap_angle(rr_sub(theta1[i], theta0[i]));
        /* a wrapped difference is within pi (4 leaves room for the rounding); a larger one comes
         * of an angle too large to wrap, NaN of a non-finite one: no path, and no count formed
         * from it (the float build converted it to an integer, undefined beyond the type: make
         * prove found it) */
        const real_t ad = rr_fabs(d[i]);
        if (!rr_isfinite(ad))
            return RRR_E_NONFINITE;
        if (!(ad <= RR(4.0)))
            return RRR_E_ARG;
        dmax = rr_max(dmax, ad);
    }
    /* steps of at most 0.05 rad of joint motion (and at most n of them) */
    const unsigned long need = rr_mul_to_count(dmax, RR(20.0)) + 1u;
    if (need < (unsigned long)n)
        n = (int)need;
    for (int k = 1; k <= n; k++) {
        const real_t s = rr_from_ratio(k, n);
        for (int i = 0; i < RRR_NLEG; i++)
            th[i] = rr_add(theta0[i], rr_mul(s, d[i]));
        rrr_err_t err = rrr_kin_fk(m, th, y, RR(1e-5), 20);
        if (err != RRR_OK)
            return err;
    }
    return RRR_OK;
}
