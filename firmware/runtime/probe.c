/* probe.c - the hold probe (probe.h). */
#include "runtime/probe.h"

#if defined(RRR_REAL_FIXED)
#define HZ_MAX RR(4000.0) /* the runtime's highest rate (runtime.h, RRR_TICK_HZ_MAX) */
#else
#define HZ_MAX RR(20000.0) /* not fixed point */
#endif
/* seconds in [0, 3600] at a rate in [0, HZ_MAX], as the configuration's checks accept them, in
 * ticks; outside those (never so called) the nearest end, so that the count stays a count */
static uint32_t ticks(real_t seconds, real_t hz)
{
    const real_t s = seconds >= RR(0.0) ? (seconds <= RR(3600.0) ? seconds : RR(3600.0)) : RR(0.0);
    const real_t f = hz >= RR(0.0) ? (hz <= HZ_MAX ? hz : HZ_MAX) : RR(0.0);
    return (uint32_t)rr_mul_to_count(s, f);
}

RRR_COLD void rrr_probe_init(rrr_probe_t *p, real_t after, real_t tau, real_t hz, const real_t breakaway[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++) /* at most 0.5 rad, and 0 for a NaN (never so called) */
        p->breakaway[i] = breakaway[i] >= RR(0.0) ? (breakaway[i] <= RR(0.5) ? breakaway[i] : RR(0.5)) : RR(0.0);
    p->after = ticks(after, hz);
    /* a still period that follows a motion of the joint's own: after / 4 (probe.h) */
    p->first = ticks(rr_mul(RR(0.25), after), hz);
    p->first = p->after > 0u && p->first == 0u ? 1u : p->first;
    p->ramp = ticks(PROBE_RAMP, hz);
    p->ramp = p->ramp > 0u ? p->ramp : 1u;
    /* half the ramp plus tau: by then a healthy joint has followed half the probe (probe.h) */
    p->deadline = ticks(rr_add(rr_add(rr_mul(RR(0.5), PROBE_RAMP), PROBE_MARGIN), tau), hz);
    for (int i = 0; i < RRR_NLEG; i++)
        p->sign[i] = 1;
    rrr_probe_reset(p);
}

void rrr_probe_reset(rrr_probe_t *p)
{
    p->started = 0;
    for (int i = 0; i < RRR_NLEG; i++) {
        p->wait[i] = p->t[i] = p->k[i] = 0u;
        p->back[i] = 0u;
        p->own[i] = 0u;
        p->offset[i] = p->last[i] = p->extra[i] = RR(0.0);
    }
}

rrr_err_t rrr_probe_update(rrr_probe_t *p, const real_t theta[RRR_NLEG], uint32_t n, real_t rpc,
                           real_t theta_d[RRR_NLEG], const real_t thetadot_d[RRR_NLEG], int *joint)
{
    const real_t count = rpc > RR(0.0) ? rpc : PROBE_IDEAL_RPC, amp = rr_mul(PROBE_COUNTS, count);
    rrr_err_t res = RRR_OK;
    const int started = p->started;
    p->started = 1;
    for (int i = 0; i < RRR_NLEG; i++) {
        const int changed = !started || theta[i] != p->last[i];
        /* a motion of its own: not under a probe, and by half a count or more (an ideal
         * reading's last digits are no motion) */
        const real_t half = rr_mul(RR(0.5), count); /* (no difference of two readings: no overflow) */
        const int own = started && p->t[i] == 0u &&
                        (!(theta[i] < rr_add(p->last[i], half)) || !(theta[i] > rr_sub(p->last[i], half)));
        p->last[i] = theta[i];
        if (changed) {
            p->wait[i] = 0u;
            p->own[i] = (uint8_t)own;
            if (p->t[i] > 0u)
                p->back[i] = 1u;
        } else {
            p->wait[i] += n;
        }
        const int held = thetadot_d[i] == RR(0.0); /* the target's own: a hold (probe.h) */
        const uint32_t wait = p->own[i] ? p->first : p->after;
        if (p->t[i] == 0u && held && p->wait[i] >= wait && p->after > 0u) { /* a probe starts */
            p->t[i] = 1u;
            p->back[i] = 0u;
            /* along the law's pull when the joint rests a count or more off its target (a joint
             * still settling then moves the probe's way), else opposite to the last probe */
            const real_t e0 = rr_sub(theta[i], theta_d[i]);
            if (rr_fabs(e0) > count ? e0 > RR(0.0) : p->sign[i] > 0)
                p->sign[i] = -1;
            else
                p->sign[i] = 1;
            p->extra[i] = RR(0.0);
            if (p->breakaway[i] > RR(0.0)) { /* from the stuck error to F_c beyond (probe.h) */
                const real_t x = rr_add(p->breakaway[i], p->sign[i] > 0 ? e0 : rr_neg(e0));
                const real_t top = rr_mul(RR(2.0), p->breakaway[i]);
                p->extra[i] = x > RR(0.0) ? (x < top ? x : top) : RR(0.0);
            }
        } else if (p->t[i] > 0u) {
            p->t[i] += n;
        }
        if (p->t[i] == 0u)
            continue;
        if (!held)
            p->back[i] = 1u; /* the target moves: the probe returns, not judged */
        /* out over the ramp, held, and back at the same rate once the reading has moved; the
         * offset from the ramp's position in ticks (a step of amp / ramp a tick is below Q12.19's
         * resolution at 4 kHz, and would add up to nothing) */
        if (p->back[i])
            p->k[i] = p->k[i] > n ? p->k[i] - n : 0u;
        else
            p->k[i] = p->ramp - p->k[i] > n ? p->k[i] + n : p->ramp;
        if (p->back[i] && p->k[i] == 0u) { /* back at zero: the probe is over */
            p->t[i] = 0u;
            p->back[i] = 0u;
        }
        const real_t mag = rr_mul(rr_add(amp, p->extra[i]), rr_ratio((int32_t)p->k[i], rr_from_int((long)p->ramp)));
        p->offset[i] = p->sign[i] > 0 ? mag : rr_neg(mag);
        if (!p->back[i] && p->t[i] > p->deadline && res == RRR_OK) {
            *joint = i;
            res = RRR_E_ENCODER; /* driven to move, the reading never did */
        }
        theta_d[i] = rr_add(theta_d[i], p->offset[i]);
    }
    return res;
}
