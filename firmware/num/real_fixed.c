/* real_fixed.c - the fixed-point real_t's square root and trigonometry (REAL=fixed). */
#include "num/real.h"


#if defined(RRR_REAL_FIXED)

/* Angles in Q3.29 (up to pi fits an int32) for the reduction modulo 2 pi. */
#define PI_Q29 1686629713
#define TWO_PI_Q29 3373259426LL
#define HALF_PI_Q29 843314857 /* pi/2 in Q29 (pi/4 in Q30) */
#define TWO_PI_STEPS 3294199  /* 2 pi in Q12.19 */

/* floor-or-nearest integer square root of a 64-bit value, bit by bit (no division; CLZ on a
 * Cortex-M3/M4): exact to the nearest integer for every v; 0 for 0 */
static uint64_t isqrt_u64(uint64_t v)
{
    if (v == 0)
        return 0;
    uint64_t r = 0, bit = (uint64_t)1 << ((63 - __builtin_clzll(v)) & ~1);
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    if (v > r) /* round to nearest */
        r++;
    return r;
}

/* Q3.29 to Q12.19, rounded half up */
static real_t q29_to_real(int32_t v) { return (real_t)rr_fx_round(v, 10); }

/* a (Q12.19) reduced to [-pi, pi) in Q3.29: a 2^10 + pi - k 2 pi with k = floor((a + pi) / 2 pi) */
static int32_t reduce_q29(real_t a)
{
    const int64_t v = (int64_t)a * 1024 + PI_Q29; /* |a| < 2^31: fits in 42 bits */
    int64_t m = v % TWO_PI_Q29;                   /* in (-2 pi, 2 pi): the remainder's own bound */
    if (m < 0)
        m += TWO_PI_Q29; /* floor for negative v */
    return (int32_t)(m - PI_Q29);
}

/* Q30 (int32, 30 fractional bits) for the polynomials: a b / 2^30, floored; |a|, |b| < 2 */
static inline int32_t q30_mul(int32_t a, int32_t b) { return (int32_t)(((int64_t)a * b) >> 30); }

#define TWO_OVER_PI_Q30 683565276
#define R_MAX_Q29 (421657428 + 512) /* pi/4 and 1e-6 rad, in Q29 */
/* Taylor coefficients in Q30: sin r = r + r u (S0 + u (S1 + u (S2 + u S3))), u = r^2, the
 * first term left out, r^11/11! < 1.2e-9 on |r| <= pi/4; cos r = 1 + u (C0 + ... + u C4),
 * r^12/12! < 1e-10 */
static const int32_t SIN_Q30[4] = {-178956971, 8947849, -213044, 2959};          /* -1/3!, 1/5!, -1/7!, 1/9! */
static const int32_t COS_Q30[5] = {-536870912, 44739243, -1491308, 26631, -296}; /* -1/2! ... -1/10! */

void rr_sincos(real_t a, real_t *s, real_t *c)
{
    if (a == RR_NAN) {
        *s = *c = RR_NAN;
        return;
    }
    /* in [-pi, pi) in Q3.29 (the common case, no division: |a| 2^10 < 2^31), then the nearest
     * quarter turn q: r = z - q pi/2 in [-pi/4, pi/4] */
    const int32_t z = (a >= -RR_PI && a < RR_PI) ? a * 1024 : reduce_q29(a);
    const int32_t q = (int32_t)(((int64_t)z * TWO_OVER_PI_Q30 + (1LL << 58)) >> 59); /* -2..2 */
    /* z - q pi/2, |.| <= pi/4 and q's rounding (a few steps): in 32 bits without overflow, but
     * Eva keeps no relation between z and q, so the difference is formed modulo 2^32 (the same
     * value) and its bound stated (never active); then Q30 */
    int32_t d = (int32_t)((uint32_t)z - (uint32_t)q * (uint32_t)HALF_PI_Q29);
    d = d > R_MAX_Q29 ? R_MAX_Q29 : (d < -R_MAX_Q29 ? -R_MAX_Q29 : d);
    const int32_t r = d * 2;
    const int32_t u = q30_mul(r, r);
    int32_t ps = SIN_Q30[3], pc = COS_Q30[4];
    for (int k = 2; k >= 0; k--)
        ps = SIN_Q30[k] + q30_mul(ps, u);
    for (int k = 3; k >= 0; k--)
        pc = COS_Q30[k] + q30_mul(pc, u);
    const int32_t sr = r + q30_mul(r, q30_mul(ps, u)), cr = (1 << 30) + q30_mul(pc, u);
    const real_t S = (real_t)rr_fx_round(sr, 11), C = (real_t)rr_fx_round(cr, 11);
    switch (q & 3) {
    case 0: *s = S, *c = C; break;
    case 1: *s = C, *c = -S; break;
    case 2: *s = -S, *c = -C; break;
    default: *s = -C, *c = S; break;
    }
}

/* (-1)^k / (2k + 1), k = 1..7, in Q30: atan t = t + t u (A0 + u (A1 + ...)), u = t^2; the first
 * term left out, t^17/17 < 2e-8 on |t| <= tan(pi/8) */
static const int32_t ATAN_Q30[7] = {-357913941, 214748365, -153391689, 119304647, -97612893, 82595525, -71582788};
#define TAN_PI_8_Q30 444758426
#define PI_4_Q30 843314857LL
#define PI_2_Q30 1686629713LL
#define PI_Q30 3373259426LL

real_t rr_atan2(real_t y, real_t x)
{
    if (y == RR_NAN || x == RR_NAN)
        return RR_NAN;
    /* the first octant: z = min / max in [0, 1] (|INT32_MIN| is RR_NAN, so the negations fit);
     * beyond tan(pi/8), atan z = pi/4 + atan t with t = (z - 1) / (z + 1): one division either way */
    const int64_t ax = x < 0 ? -(int64_t)x : x, ay = y < 0 ? -(int64_t)y : y;
    const int64_t mn = ax < ay ? ax : ay, mx = ax < ay ? ay : ax;
    if (mx == 0)
        return 0; /* x = y = 0 */
    int64_t base = 0, t;
    if (mn * (1LL << 30) > mx * TAN_PI_8_Q30) {
        t = (mn - mx) * (1LL << 30) / (mn + mx);
        base = PI_4_Q30;
    } else {
        t = mn * (1LL << 30) / mx;
    }
    /* |t| <= tan(pi/8) by the branch (mn <= mx); stated for make prove's Eva, which keeps no
     * relation between mn and mx: never active */
    t = t > TAN_PI_8_Q30 ? TAN_PI_8_Q30 : (t < -TAN_PI_8_Q30 ? -TAN_PI_8_Q30 : t);
    const int32_t t30 = (int32_t)t, u = q30_mul(t30, t30);
    int32_t p = ATAN_Q30[6];
    for (int k = 5; k >= 0; k--)
        p = ATAN_Q30[k] + q30_mul(p, u);
    int64_t ang = base + t30 + q30_mul(t30, q30_mul(p, u)); /* [0, pi/4] */
    if (ay > ax)
        ang = PI_2_Q30 - ang;
    if (x < 0)
        ang = PI_Q30 - ang;
    if (y < 0)
        ang = -ang;
    real_t r = (real_t)rr_fx_round(ang, 11);
    if (r <= -RR_PI)
        r = RR_PI; /* (-pi, pi] like libm */
    return r;
}

real_t rr_wrap_angle(real_t a)
{
    if (a == RR_NAN)
        return RR_NAN;
    if (a >= -RR_PI && a < RR_PI)
        return a;
    real_t r = q29_to_real(reduce_q29(a));
    return r >= RR_PI ? r - TWO_PI_STEPS : r; /* rounding may reach pi */
}

real_t rr_sqrt(real_t a)
{
    if (a == RR_NAN || a < 0)
        return RR_NAN;
    /* sqrt(a / 2^19) 2^19 = sqrt(a 2^19), below 2^25 */
    return (real_t)isqrt_u64((uint64_t)a << RR_FRAC);
}

#endif
