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

#define FOLLOW_DY RR(0.1) /* [m, rad] a step's largest predicted change of y */

rrr_err_t rrr_kin_follow(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t theta1[RRR_NLEG],
                         real_t y[RRR_NY], int n)
{
    return rrr_kin_follow_clear(m, theta0, theta1, y, n, m->sing_min_phiy);
}

rrr_err_t rrr_kin_follow_clear(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t theta1[RRR_NLEG],
                               real_t y[RRR_NY], int n, real_t sing_min)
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
    /* steps of at most 0.05 rad of joint motion (and at most n of them), each a predictor (the
     * tangent: Phi_y dy = -Phi_theta dtheta) and Newton's corrector. A step whose correction is
     * more than a quarter of its prediction has met a fold or come near another solution within
     * it, where Newton alone would land on another branch (a path past a type-II singularity
     * "followed" onto the other side of it: the homing check of an outside start found it), and is
     * halved, and so is one whose prediction moves the platform or an elbow more than FOLLOW_DY
     * (near a fold the tangent grows without bound, and a step that crosses it finds a solution
     * on the other side as near to its prediction); one that is still not followed at a 64th is
     * near a singularity. */
    const unsigned long need = rr_mul_to_count(dmax, RR(20.0)) + 1u;
    if (need < (unsigned long)n)
        n = (int)need;
    /* y is a guess at theta0 (an estimate, a target's inverse kinematics): settled there first,
     * so that the steps' corrections measure the path and not the guess */
    rrr_err_t err0 = rrr_kin_fk(m, theta0, y, RR(1e-5), 20);
    if (err0 != RRR_OK && err0 != RRR_E_NEAR_SINGULAR)
        return err0;
    const real_t ds0 = rr_from_ratio(1, n), ds_min = rr_from_ratio(1, 64L * n);
    real_t s = RR(0.0), ds = ds0, dth[RRR_NLEG], r[RRR_NY], z[RRR_NY], yn[RRR_NY];
    for (int tries = 0; s < RR(1.0); tries++) {
        if (tries > 64 * n + 64 || !(ds >= ds_min))
            return RRR_E_NEAR_SINGULAR;
        const real_t s1 = rr_min(rr_add(s, ds), RR(1.0));
        for (int i = 0; i < RRR_NLEG; i++) {
            th[i] = rr_add(theta0[i], rr_mul(s, d[i]));
            dth[i] = rr_mul(rr_sub(s1, s), d[i]);
        }
        rrr_kin_eval_t ev;
        for (int k = 0; k < 9; k++) /* (an evaluation that fails leaves the inverse unwritten) */
            ev.Ainv[k] = RR(0.0);
        rrr_err_t err = rrr_kin_eval(m, th, y, &ev);
        if (err != RRR_OK && err != RRR_E_NEAR_SINGULAR)
            return err;
        if (!(ev.sing_phiy >= sing_min))
            return RRR_E_NEAR_SINGULAR; /* where the last step arrived (or the start) */
        rrr_kin_phi_theta_mul(m, &ev, dth, r);
        rrr_kin_solve_y(m, &ev, r, z);
        real_t pred = RR(0.0), corr = RR(0.0);
        for (int k = 0; k < RRR_NY; k++) {
            yn[k] = rr_sub(y[k], z[k]);
            pred = rr_max(pred, rr_fabs(z[k]));
        }
        for (int i = 0; i < RRR_NLEG; i++)
            th[i] = rr_add(th[i], dth[i]);
        err = rrr_kin_fk(m, th, yn, RR(1e-5), 20);
        for (int k = 0; k < RRR_NY; k++)
            corr = rr_max(corr, rr_fabs(rr_sub(rr_sub(yn[k], y[k]), rr_neg(z[k]))));
        const int close = corr <= rr_max(rr_mul(RR(0.25), pred), RR(1e-4)) && pred <= FOLLOW_DY;
        if (!close || err == RRR_E_NO_CONVERGENCE || err == RRR_E_SINGULAR) {
            ds = rr_mul(RR(0.5), ds);
            continue;
        }
        if (err != RRR_OK)
            return err;
        for (int k = 0; k < RRR_NY; k++)
            y[k] = yn[k];
        s = s1;
        ds = rr_min(rr_mul(RR(2.0), ds), ds0);
    }
    rrr_kin_eval_t ev; /* where the path ends */
    const rrr_err_t err = rrr_kin_eval(m, theta1, y, &ev);
    if (err != RRR_OK && err != RRR_E_NEAR_SINGULAR)
        return err;
    if (!(ev.sing_phiy >= sing_min))
        return RRR_E_NEAR_SINGULAR;
    return RRR_OK;
}

void rrr_kin_elbows(const rrr_model_t *m, const real_t theta[RRR_NLEG], real_t elbow[RRR_NLEG][2])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        real_t st, ct;
        rr_sincos(theta[i], &st, &ct);
        elbow[i][0] = rr_add(m->O[i][0], rr_mul(m->l1[i], ct));
        elbow[i][1] = rr_add(m->O[i][1], rr_mul(m->l1[i], st));
    }
}

int rrr_kin_fk_residual(const rrr_model_t *m, const real_t theta[RRR_NLEG], const real_t elbow[RRR_NLEG][2], real_t phi,
                        int branch, real_t *f, real_t y[RRR_NY])
{
    real_t sphi, cphi, cx[RRR_NLEG], cy[RRR_NLEG];
    rr_sincos(phi, &sphi, &cphi);
    for (int i = 0; i < RRR_NLEG; i++) { /* b e(phi + alpha_i): the platform joint B_i from the centre */
        cx[i] = rr_mul(m->b, rr_dot2(cphi, m->cos_alpha[i], rr_neg(sphi), m->sin_alpha[i]));
        cy[i] = rr_mul(m->b, rr_dot2(sphi, m->cos_alpha[i], cphi, m->sin_alpha[i]));
    }
    /* the centre on legs 1's and 2's circles of radius l2 about A_i - b e(phi + alpha_i) */
    const real_t p0x = rr_sub(elbow[0][0], cx[0]), p0y = rr_sub(elbow[0][1], cy[0]);
    const real_t dx = rr_sub(rr_sub(elbow[1][0], cx[1]), p0x), dy = rr_sub(rr_sub(elbow[1][1], cy[1]), p0y);
    const real_t d2 = rr_dot2(dx, dx, dy, dy);
    if (!(d2 > RR(1e-4)))
        return 0; /* concentric within a centimetre: no intersection to speak of */
    const real_t r0 = rr_mul(m->l2[0], m->l2[0]), r1 = rr_mul(m->l2[1], m->l2[1]);
    const real_t a = rr_div(rr_add(rr_sub(r0, r1), d2), rr_mul(RR(2.0), d2)); /* along d, in units of |d| */
    const real_t h2 = rr_sub(rr_div(r0, d2), rr_mul(a, a));                   /* across, squared */
    if (!(h2 >= RR(0.0)))
        return 0;
    const real_t hr = branch < 0 ? rr_neg(rr_sqrt(h2)) : rr_sqrt(h2);
    const real_t px = rr_sub(rr_add(p0x, rr_mul(a, dx)), rr_mul(hr, dy));
    const real_t py = rr_add(rr_add(p0y, rr_mul(a, dy)), rr_mul(hr, dx));
    const real_t ex = rr_sub(rr_add(px, cx[2]), elbow[2][0]), ey = rr_sub(rr_add(py, cy[2]), elbow[2][1]);
    *f = rr_sub(rr_dot2(ex, ex, ey, ey), rr_mul(m->l2[2], m->l2[2]));
    if (y) {
        for (int i = 0; i < RRR_NLEG; i++) {
            const real_t bx = rr_sub(rr_add(px, cx[i]), elbow[i][0]), by = rr_sub(rr_add(py, cy[i]), elbow[i][1]);
            y[i] = rr_wrap_angle(rr_sub(rr_atan2(by, bx), theta[i]));
        }
        y[3] = px;
        y[4] = py;
        y[5] = phi;
    }
    return 1;
}
