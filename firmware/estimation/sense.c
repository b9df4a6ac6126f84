/* sense.c - from a HAL joint reading to (theta, thetadot), with plausibility (sense.h). */
#include "estimation/sense.h"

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
    s->n_last = 1u;
    s->gap = 0u;
    for (int i = 0; i < RRR_NLEG; i++) {
        s->th_hat[i] = s->w_hat[i] = s->last_theta[i] = s->last_step[i] = RR(0.0);
        s->last_counts[i] = 0;
        s->unchanged[i] = 0;
    }
    /* the L1 norm of the loop's velocity response to a reading, per wb: 0.74 + 0.25 wb h bounds it
     * up to wb h = 0.4 (0.736 as h -> 0, 0.770 at 0.2, 0.833 at 0.39), 2 wb h from 0.42 to 0.5 */
    const real_t hb = rr_mul(h, cfg->bandwidth);
    s->qv_max = rr_mul(cfg->bandwidth, rr_max(rr_add(RR(0.74), rr_mul(RR(0.25), hb)), rr_mul(RR(2.0), hb)));
    s->qv = RR(0.0);
    return RRR_OK;
}

RRR_COLD void rrr_sense_shift(rrr_sense_t *s, const real_t offset[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++) {
        s->th_hat[i] = rr_add(s->th_hat[i], offset[i]);
        s->last_theta[i] = rr_add(s->last_theta[i], offset[i]);
    }
}

RRR_COLD void rrr_sense_skip(rrr_sense_t *s, uint32_t missed)
{
    if (missed > RRR_SENSE_GAP_MAX - s->gap) { /* too long to bridge: start the loop again */
        s->started = 0;
        s->steps = 0;
        s->gap = 0u;
        return;
    }
    s->gap += missed;
}

/* The bounds of one step covering n ticks after one of n_last (sense.h): the jump bound, the
 * second difference's bound, and r = n / n_last. The usual step (n = n_last = 1) is the
 * caller's, computed without a division. */
RRR_COLD static void gap_bounds(const rrr_sense_t *s, real_t h, real_t rpc, uint32_t n, real_t *max_step,
                                real_t *max_change, real_t *r)
{
    const real_t H = rr_mul(h, rr_from_int((long)n)), H1 = rr_mul(h, rr_from_int((long)s->n_last));
    *r = rr_div(rr_from_int((long)n), rr_from_int((long)s->n_last));
    *max_step = rr_dot2(s->cfg.speed_max, H, RR(2.0), rpc);
    *max_change =
        rr_dot2(rr_mul(s->cfg.accel_max, H), rr_mul(RR(0.5), rr_add(H, H1)), rr_mul(RR(2.0), rr_add(RR(1.0), *r)), rpc);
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
    const uint32_t n = s->gap + 1u; /* ticks this reading covers */
    real_t max_step, max_change, r = RR(1.0), H = h;
    if (n == 1u && s->n_last == 1u) {
        max_step = rr_dot2(s->cfg.speed_max, h, RR(2.0), j->rad_per_count);
        max_change = rr_dot2(rr_mul(s->cfg.accel_max, h), h, RR(4.0), j->rad_per_count);
    } else {
        gap_bounds(s, h, j->rad_per_count, n, &max_step, &max_change, &r);
        H = rr_mul(h, rr_from_int((long)n));
    }
    const int judge_accel = s->steps >= 2 && s->cfg.accel_max > RR(0.0);
    s->qv = s->started ? s->qv_max : RR(0.0); /* the first reading's w^ has no reading's error in it */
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
            const real_t change = rr_sub(step, rr_mul(r, s->last_step[i])); /* thetaddot H (H + H_last) / 2 */
            if (judge_accel && !(rr_fabs(change) <= max_change)) {
                s->jump = change;
                return RRR_E_ENCODER;
            }
            s->last_step[i] = step;
            s->unchanged[i] = (j->counts[i] == s->last_counts[i]) ? s->unchanged[i] + n : 0u;
            s->th_hat[i] = rr_add(s->th_hat[i], rr_mul(H, s->w_hat[i]));
            const real_t e = rr_sub(j->theta[i], s->th_hat[i]);
            s->th_hat[i] = rr_add(s->th_hat[i], rr_mul(hkp, e));
            s->w_hat[i] = rr_add(s->w_hat[i], rr_mul(hki, e));
        }
        s->last_theta[i] = j->theta[i];
        s->last_counts[i] = j->counts[i];
        theta[i] = j->theta[i];
        thetadot[i] = j->has_velocity ? j->thetadot[i] : s->w_hat[i];
    }
    s->n_last = s->started ? n : 1u; /* a reading that starts the loop has no step behind it */
    s->gap = 0u;
    s->started = 1;
    if (s->steps < 2)
        s->steps++;
    return RRR_OK;
}
