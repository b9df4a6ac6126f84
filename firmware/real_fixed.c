/* real_fixed.c - the fixed-point real_t's square root and trigonometry (REAL=fixed). */
#include "real.h"


#if defined(RRR_REAL_FIXED)

/* CORDIC in Q3.29 (angles up to pi and unit vectors fit in an int32):
 * atan(2^-i) rounded, and the inverse gain prod_i 1/sqrt(1 + 2^-2i) for 26 rotations. */
#define N_ROT 26
static const int32_t atan_q29[N_ROT] = {
    421657428, 248918915, 131521918, 66762579, 33510843, 16771758, 8387925, 4194219, 2097141,
    1048575,   524288,    262144,    131072,   65536,    32768,    16384,   8192,    4096,
    2048,      1024,      512,       256,      128,      64,       32,       16};
#define K_Q29 326016437
#define PI_Q29 1686629713
#define TWO_PI_Q29 3373259426LL
#define HALF_PI_Q29 843314857
#define TWO_PI_STEPS 3294199 /* 2 pi in Q12.19 */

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
    int64_t k = v / TWO_PI_Q29;
    if (v - k * TWO_PI_Q29 < 0)
        k--; /* floor for negative v */
    return (int32_t)(v - k * TWO_PI_Q29 - PI_Q29);
}

void rr_sincos(real_t a, real_t *s, real_t *c)
{
    if (a == RR_NAN) {
        *s = *c = RR_NAN;
        return;
    }
    int32_t z = reduce_q29(a), flip = 0;
    if (z > HALF_PI_Q29) { /* sin(pi - z) = sin z, cos(pi - z) = -cos z */
        z = PI_Q29 - z;
        flip = 1;
    } else if (z < -HALF_PI_Q29) {
        z = -PI_Q29 - z;
        flip = 1;
    }
    int32_t x = K_Q29, y = 0;
    for (int i = 0; i < N_ROT; i++) {
        const int32_t dx = y >> i, dy = x >> i;
        if (z >= 0) {
            x -= dx;
            y += dy;
            z -= atan_q29[i];
        } else {
            x += dx;
            y -= dy;
            z += atan_q29[i];
        }
    }
    *s = q29_to_real(y);
    *c = flip ? -q29_to_real(x) : q29_to_real(x);
}

real_t rr_atan2(real_t y, real_t x)
{
    if (y == RR_NAN || x == RR_NAN)
        return RR_NAN;
    if (x == 0 && y == 0)
        return 0;
    /* rotate into the right half plane: atan2(y, x) = atan2(-y, -x) +- pi */
    int32_t base = 0;
    int64_t X = x, Y = y;
    if (X < 0) {
        base = Y >= 0 ? PI_Q29 : -PI_Q29;
        X = -X;
        Y = -Y;
    }
    /* scale up so that max(|X|, |Y|) is in [2^28, 2^29): the gain 1.65 times sqrt 2 then fits */
    const int64_t ay = Y < 0 ? -Y : Y, m = X > ay ? X : ay;
    int sh = 0;
    for (int64_t mm = m; mm < (1LL << 28); mm <<= 1)
        sh++;
    for (int64_t mm = m; mm >= (1LL << 29); mm >>= 1)
        sh--;
    /* a left shift of a negative value is undefined in C: scale by multiplying */
    int32_t xi = (int32_t)(sh >= 0 ? X * (1LL << sh) : X >> -sh), yi = (int32_t)(sh >= 0 ? Y * (1LL << sh) : Y >> -sh);
    int32_t z = 0;
    for (int i = 0; i < N_ROT; i++) {
        const int32_t dx = yi >> i, dy = xi >> i;
        if (yi > 0) {
            xi += dx;
            yi -= dy;
            z += atan_q29[i];
        } else {
            xi -= dx;
            yi += dy;
            z -= atan_q29[i];
        }
    }
    int64_t t = (int64_t)base + z;
    if (t > PI_Q29)
        t -= TWO_PI_Q29;
    real_t r = q29_to_real((int32_t)t);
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
