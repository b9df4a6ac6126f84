#include "sense.h"

RRR_COLD rrr_err_t rrr_sense_init(rrr_sense_t *s, const rrr_sense_config_t *cfg, real_t h)
{
    if (!rr_isfinite(cfg->bandwidth) || !rr_isfinite(cfg->speed_max) || !rr_isfinite(cfg->accel_max))
        return RRR_E_NONFINITE;
    if (!(cfg->bandwidth > RR(0.0)) || !(rr_mul(cfg->bandwidth, h) <= RR(0.5)) || !(cfg->speed_max > RR(0.0)) ||
        cfg->accel_max < RR(0.0))
        return RRR_E_CONFIG;
    s->steps = 0;
    s->cfg = *cfg;
    s->started = 0;
    s->jump = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        s->th_hat[i] = s->w_hat[i] = s->last_theta[i] = s->last_step[i] = RR(0.0);
        s->last_counts[i] = 0;
        s->unchanged[i] = 0;
    }
    return RRR_OK;
}

rrr_err_t rrr_sense_update(rrr_sense_t *s, const hal_joints_t *j, real_t h, real_t theta[RRR_NLEG],
                           real_t thetadot[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        if (!rr_isfinite(j->theta[i]) || (j->has_velocity && !rr_isfinite(j->thetadot[i])))
            return RRR_E_NONFINITE;
    /* PLL gains kp = 2 w_b, ki = w_b^2, used as h kp and h ki (w_b^2 alone can exceed the
     * fixed-point range: 4e4 at 200 rad/s) */
    const real_t hb = rr_mul(h, s->cfg.bandwidth);
    const real_t hkp = rr_mul(RR(2.0), hb), hki = rr_mul(hb, s->cfg.bandwidth);
    const real_t max_step = rr_dot2(s->cfg.speed_max, h, RR(2.0), j->rad_per_count);
    const real_t max_change = rr_dot2(rr_mul(s->cfg.accel_max, h), h, RR(4.0), j->rad_per_count);
    const int judge_accel = s->steps >= 2 && s->cfg.accel_max > RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        if (!s->started) {
            s->th_hat[i] = j->theta[i];
            s->w_hat[i] = j->has_velocity ? j->thetadot[i] : RR(0.0);
        } else {
            const real_t step = rr_sub(j->theta[i], s->last_theta[i]);
            if (!rr_isfinite(step) || !(rr_fabs(step) <= max_step)) {
                s->jump = step;
                return RRR_E_ENCODER;
            }
            const real_t change = rr_sub(step, s->last_step[i]); /* thetaddot h^2 */
            if (judge_accel && !(rr_fabs(change) <= max_change)) {
                s->jump = change;
                return RRR_E_ENCODER;
            }
            s->last_step[i] = step;
            s->unchanged[i] = (j->counts[i] == s->last_counts[i]) ? s->unchanged[i] + 1u : 0u;
            s->th_hat[i] = rr_add(s->th_hat[i], rr_mul(h, s->w_hat[i]));
            const real_t e = rr_sub(j->theta[i], s->th_hat[i]);
            s->th_hat[i] = rr_add(s->th_hat[i], rr_mul(hkp, e));
            s->w_hat[i] = rr_add(s->w_hat[i], rr_mul(hki, e));
        }
        s->last_theta[i] = j->theta[i];
        s->last_counts[i] = j->counts[i];
        theta[i] = j->theta[i];
        thetadot[i] = j->has_velocity ? j->thetadot[i] : s->w_hat[i];
    }
    s->started = 1;
    if (s->steps < 2)
        s->steps++;
    return RRR_OK;
}
