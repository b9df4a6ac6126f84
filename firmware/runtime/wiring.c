/* wiring.c - each motor's and encoder's sense, applied at the HAL boundary (wiring.h). */
#include "runtime/wiring.h"

RRR_COLD void rrr_wiring_default(rrr_wiring_t *w)
{
    for (int i = 0; i < RRR_NLEG; i++)
        w->motor_sign[i] = w->encoder_sign[i] = 1;
}

RRR_COLD rrr_err_t rrr_wiring_check(const rrr_wiring_t *w)
{
    for (int i = 0; i < RRR_NLEG; i++)
        if ((w->motor_sign[i] != 1 && w->motor_sign[i] != -1) || (w->encoder_sign[i] != 1 && w->encoder_sign[i] != -1))
            return RRR_E_CONFIG;
    return RRR_OK;
}

/* -c modulo 2^32: a counter's value turned round (INT32_MIN stays itself, as the counter wraps) */
static int32_t neg_count(int32_t c) { return (int32_t)(0u - (uint32_t)c); }

void rrr_wiring_reading(const rrr_wiring_t *w, hal_joints_t *j)
{
    /* the count's width: a reversed counter's reading turned round lies that far below the
     * middle of its count (wiring.h); a reading without counts (0) has none */
    const real_t width = j->rad_per_count > RR(0.0) ? j->rad_per_count : RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++) {
        if (w->encoder_sign[i] >= 0)
            continue;
        j->theta[i] = rr_sub(width, j->theta[i]);
        j->thetadot[i] = rr_neg(j->thetadot[i]);
        j->counts[i] = neg_count(j->counts[i]);
        j->index_count[i] = neg_count(j->index_count[i]);
    }
}

void rrr_wiring_motor(const rrr_wiring_t *w, const real_t in[RRR_NLEG], real_t out[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        out[i] = w->motor_sign[i] < 0 ? rr_neg(in[i]) : in[i];
}
