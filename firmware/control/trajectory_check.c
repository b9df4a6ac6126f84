/* trajectory_check.c - a motion checked before it begins (trajectory.h): rrr_traj_set samples
 * the whole path, the step to its first point and the drive's reserve. Command code, never the
 * tick's: the board builds it for size. */
#include "control/trajectory.h"

#include <stddef.h>

#include "robot/dynamics.h"

static int finite_spec(const rrr_traj_spec_t *s)
{
    const real_t v[] = {s->x0[0],     s->x0[1],     s->x0[2],  s->x1[0], s->x1[1], s->x1[2], s->T,
                        s->centre[0], s->centre[1], s->radius, s->omega, s->phase, s->phi};
    for (unsigned k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!rr_isfinite(v[k]))
            return 0;
    return 1;
}

rrr_err_t rrr_traj_set(rrr_traj_t *traj, const rrr_model_t *m, const rrr_traj_spec_t *spec)
{
    if (spec->kind != RRR_TRAJ_HOLD && spec->kind != RRR_TRAJ_MINJERK && spec->kind != RRR_TRAJ_CIRCLE &&
        spec->kind != RRR_TRAJ_EXCITE)
        return RRR_E_ARG;
    if (!finite_spec(spec))
        return RRR_E_NONFINITE;
    if (spec->kind == RRR_TRAJ_MINJERK && !(spec->T > RR(0.0)))
        return RRR_E_ARG;
    if (spec->kind == RRR_TRAJ_CIRCLE && (!(spec->radius > RR(0.0)) || spec->omega == RR(0.0)))
        return RRR_E_ARG;
    if (spec->kind == RRR_TRAJ_EXCITE && (!(spec->radius >= RR(0.0)) || !(spec->phi >= RR(0.0)) ||
                                          !(spec->omega > RR(0.0)) || !(spec->omega <= RR(100.0))))
        return RRR_E_ARG;
    /* sample the whole path: every sample must be reachable and clear of singularities */
    const int n = spec->kind == RRR_TRAJ_HOLD ? 1 : 256;
    const real_t span = spec->kind == RRR_TRAJ_MINJERK ? spec->T
                        : spec->kind != RRR_TRAJ_HOLD  ? rr_div(rr_mul(RR(2.0), RR_PI), rr_fabs(spec->omega))
                                                       : RR(0.0);
    rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}}; /* every sample overwrites it */
    for (int k = 0; k <= n; k++) {
        real_t x[3], xd[3], xdd[3];
        rrr_traj_pose(spec, rr_mul(span, rr_from_ratio(k, n)), x, xd, xdd);
        rrr_err_t err = rrr_kin_ik(m, x, xd, xdd, &ik);
        if (err != RRR_OK)
            return err;
    }
    traj->spec = *spec;
    /* a hold's targets: its one sample. The other kinds never read them; zeroed, so that a
     * validated trajectory is defined in every field (make prove's Eva does not relate the kind
     * to what is read) */
    const rrr_ik_t none = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
    traj->hold = spec->kind == RRR_TRAJ_HOLD ? ik : none;
    return RRR_OK;
}

rrr_err_t rrr_traj_check_step(const rrr_model_t *m, const real_t theta0[RRR_NLEG], const real_t y0[RRR_NY],
                              const real_t x1[RRR_NLEG], real_t theta1[RRR_NLEG])
{
    rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}}; /* zeroed: as in check_drive */
    rrr_err_t err = rrr_kin_ik(m, x1, NULL, NULL, &ik);
    for (int i = 0; i < RRR_NLEG; i++)
        theta1[i] = ik.theta[i];
    if (err != RRR_OK)
        return err;
    real_t y[RRR_NY];
    for (int k = 0; k < RRR_NY; k++)
        y[k] = y0[k];
    if ((err = rrr_kin_follow(m, theta0, ik.theta, y, 64)) != RRR_OK)
        return err;
    /* 1 mm and 0.01 rad: far below the distance between two solutions, far above Newton's */
    if (rr_fabs(rr_sub(y[3], x1[0])) > RR(1e-3) || rr_fabs(rr_sub(y[4], x1[1])) > RR(1e-3) ||
        rr_fabs(rr_wrap_angle(rr_sub(y[5], x1[2]))) > RR(0.01))
        return RRR_E_BRANCH;
    return RRR_OK;
}

rrr_err_t rrr_traj_check_drive(const rrr_traj_t *traj, const rrr_model_t *m, const rrr_drive_limits_t *lim,
                               real_t *t_fail)
{
    const rrr_traj_spec_t *s = &traj->spec;
    if (s->kind == RRR_TRAJ_HOLD) { /* the pose held: its joints within the range */
        rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
        *t_fail = RR(0.0);
        if (!lim->has_range)
            return RRR_OK;
        rrr_err_t err = rrr_kin_ik(m, s->x1, NULL, NULL, &ik);
        if (err != RRR_OK)
            return err;
        for (int i = 0; i < RRR_NLEG; i++)
            if (!(ik.theta[i] >= lim->lo[i] && ik.theta[i] <= lim->hi[i]))
                return RRR_E_JOINT_LIMIT;
        return RRR_OK;
    }
    const real_t span = s->kind == RRR_TRAJ_MINJERK ? s->T : rr_div(rr_mul(RR(2.0), RR_PI), rr_fabs(s->omega));
    for (int k = 0; k <= 64; k++) {
        const real_t t = rr_mul(span, rr_from_ratio(k, 64));
        *t_fail = t;
        real_t x[3], xd[3], xdd[3], y[RRR_NY], ydot[RRR_NY], tau[RRR_NLEG];
        rrr_traj_pose(s, t, x, xd, xdd);
        /* zeroed: what the reads below see once the solves succeed, which make prove's Eva does
         * not follow through rrr_kin_ik's and rrr_kin_eval's returns */
        rrr_ik_t ik = {{RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}, {RR(0.0)}};
        rrr_kin_eval_t ev = {0};
        rrr_err_t err = rrr_kin_ik(m, x, xd, xdd, &ik);
        if (err != RRR_OK)
            return err;
        for (int i = 0; i < RRR_NLEG; i++) {
            if (!(rr_fabs(ik.thetadot[i]) <= lim->speed_max))
                return RRR_E_DRIVE;
            if (lim->has_range && !(ik.theta[i] >= lim->lo[i] && ik.theta[i] <= lim->hi[i]))
                return RRR_E_JOINT_LIMIT;
            y[i] = ik.beta[i], y[3 + i] = x[i];
            ydot[i] = ik.betadot[i], ydot[3 + i] = xd[i];
        }
        if ((err = rrr_kin_eval(m, ik.theta, y, &ev)) != RRR_OK)
            return err;
        rrr_dyn_inverse(m, &ev, ik.thetadot, ydot, ik.thetaddot, tau);
        for (int i = 0; i < RRR_NLEG; i++)
            if (!(rr_fabs(rr_div(tau[i], rrr_model_bs(m, i))) <= lim->u_max)) /* also false for NaN */
                return RRR_E_DRIVE;
    }
    return RRR_OK;
}
