#include "fixed.h"

static fx_t sat64(int64_t v, uint32_t *st)
{
    if (v > INT32_MAX) {
        *st |= FX_OVERFLOW;
        return INT32_MAX;
    }
    if (v < INT32_MIN) {
        *st |= FX_OVERFLOW;
        return INT32_MIN;
    }
    return (fx_t)v;
}

fx_t fx_from_double(double x, int n, uint32_t *st)
{
    const double scaled = x * (double)((int64_t)1 << n);
    if (!(scaled < 2147483647.0)) { /* also NaN */
        *st |= FX_OVERFLOW;
        return scaled < 0 ? INT32_MIN : INT32_MAX;
    }
    if (scaled < -2147483648.0) {
        *st |= FX_OVERFLOW;
        return INT32_MIN;
    }
    return (fx_t)(scaled < 0 ? scaled - 0.5 : scaled + 0.5);
}

double fx_to_double(fx_t a, int n) { return (double)a / (double)((int64_t)1 << n); }

fx_t fx_add(fx_t a, fx_t b, uint32_t *st) { return sat64((int64_t)a + b, st); }

fx_t fx_sub(fx_t a, fx_t b, uint32_t *st) { return sat64((int64_t)a - b, st); }

/* v / 2^k rounded half away from zero (k >= 0), or v * 2^-k exactly (k < 0, checked). */
static int64_t shift_round(int64_t v, int k, uint32_t *st)
{
    if (k <= 0) {
        const int64_t lim = INT64_MAX >> (-k);
        if (v > lim || v < -lim) {
            *st |= FX_OVERFLOW;
            return v > 0 ? INT64_MAX : INT64_MIN;
        }
        return v * ((int64_t)1 << (-k));
    }
    const int64_t half = (int64_t)1 << (k - 1);
    return v >= 0 ? (v + half) >> k : -((-v + half) >> k);
}

fx_t fx_mul(fx_t a, int na, fx_t b, int nb, int nr, uint32_t *st)
{
    return sat64(shift_round((int64_t)a * b, na + nb - nr, st), st);
}

fx_t fx_div(fx_t a, int na, fx_t b, int nb, int nr, uint32_t *st)
{
    if (b == 0) {
        *st |= FX_DIVZERO;
        return a >= 0 ? INT32_MAX : INT32_MIN;
    }
    /* (a / 2^na) / (b / 2^nb) * 2^nr = a * 2^(nr + nb - na) / b */
    const int k = nr + nb - na;
    if (k < 0 || k > 30) {
        *st |= FX_DOMAIN;
        return 0;
    }
    const int64_t num = (int64_t)a * ((int64_t)1 << k);
    const int64_t q = num / b, r = num % b;
    int64_t rq = q;
    if (2 * (r < 0 ? -r : r) >= (b < 0 ? -(int64_t)b : b))
        rq += ((num < 0) != (b < 0)) ? -1 : 1;
    return sat64(rq, st);
}

fx_t fx_sqrt(fx_t a, int n, uint32_t *st)
{
    if (a < 0) {
        *st |= FX_DOMAIN;
        return 0;
    }
    /* sqrt(a / 2^n) * 2^n = sqrt(a * 2^n): an integer square root of a 64-bit value */
    return sat64((int64_t)fx_isqrt_u64((uint64_t)a << n), st);
}

uint64_t fx_isqrt_u64(uint64_t v)
{
    if (v == 0)
        return 0;
    /* start at the highest even bit not above v's leading one (CLZ on a Cortex-M3/M4) */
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

/* The CORDIC runs in Q4.60 in 64 bits, 34 iterations: atan(2^-i) and the inverse gain
 * 1 / prod sqrt(1 + 2^-2i) in Q4.60 (from double: within a few units of 2^-60). */
#define CORDIC_N 34
static const int64_t atan_q60[CORDIC_N] = {
    905502432259640320LL, 534549298976576448LL, 282441168888798112LL,
    143371547418228448LL, 71963988336308048LL, 36017075762092180LL,
    18012932708689206LL, 9007016009513623LL, 4503576721087964LL,
    2251796950380271LL, 1125899548928888LL, 562949908682076LL,
    281474971118251LL, 140737487656277LL, 70368744090283LL,
    35184372077909LL, 17592186043051LL, 8796093022037LL,
    4398046511083LL, 2199023255549LL, 1099511627776LL,
    549755813888LL, 274877906944LL, 137438953472LL,
    68719476736LL, 34359738368LL, 17179869184LL,
    8589934592LL, 4294967296LL, 2147483648LL,
    1073741824LL, 536870912LL, 268435456LL,
    134217728LL};
#define CORDIC_K_Q60 700114967507363328LL
#define PI_Q60 3622009729038561280LL
#define FX_PI 843314857 /* pi in Q4.28 */

/* floor(v / 2^k): an arithmetic right shift written without shifting a negative value */
static int64_t asr(int64_t v, int k) { return v >= 0 ? v >> k : ~((~v) >> k); }

/* v / 2^k rounded to nearest (halves up), for k > 0 */
static int64_t rshift_round(int64_t v, int k) { return asr(v + ((int64_t)1 << (k - 1)), k); }

void fx_sincos(fx_t angle, fx_t *s, fx_t *c)
{
    /* reduce into [-pi, pi] exactly: the angle in Q4.60 (shift by 32) modulo 2 pi */
    int64_t z = (int64_t)angle * ((int64_t)1 << 32); /* |angle| < 8: fits */
    const int64_t two_pi = 2 * PI_Q60;               /* 7.2e18 < 2^63 */
    z %= two_pi;
    if (z > PI_Q60)
        z -= two_pi;
    else if (z < -PI_Q60)
        z += two_pi;
    /* into [-pi/2, pi/2], remembering a half-turn */
    int flip = 0;
    if (z > PI_Q60 / 2) {
        z -= PI_Q60;
        flip = 1;
    } else if (z < -PI_Q60 / 2) {
        z += PI_Q60;
        flip = 1;
    }
    int64_t x = CORDIC_K_Q60, y = 0; /* |x|, |y| < 1.65 * 2^60 < 2^63 throughout */
    for (int i = 0; i < CORDIC_N; i++) {
        const int64_t dx = asr(y, i), dy = asr(x, i);
        if (z >= 0) {
            x -= dx;
            y += dy;
            z -= atan_q60[i];
        } else {
            x += dx;
            y -= dy;
            z += atan_q60[i];
        }
    }
    if (flip) {
        x = -x;
        y = -y;
    }
    *c = (fx_t)rshift_round(x, 30); /* Q4.60 -> Q2.30 */
    *s = (fx_t)rshift_round(y, 30);
}

fx_t fx_atan2(fx_t y0, fx_t x0, uint32_t *st)
{
    if (x0 == 0 && y0 == 0) {
        *st |= FX_DOMAIN;
        return 0;
    }
    /* the direction only matters: scale to |max| near 2^58 for resolution, then vector */
    int64_t x = x0, y = y0, z = 0;
    if (x < 0) { /* into the right half-plane, remembering a half-turn */
        x = -x;
        y = -y;
        z = y0 >= 0 ? PI_Q60 : -PI_Q60;
    }
    while (x < ((int64_t)1 << 57) && y < ((int64_t)1 << 57) && y > -((int64_t)1 << 57)) {
        x *= 2;
        y *= 2;
    }
    for (int i = 0; i < CORDIC_N; i++) {
        const int64_t dx = asr(y, i), dy = asr(x, i);
        if (y > 0) {
            x += dx;
            y -= dy;
            z += atan_q60[i];
        } else {
            x -= dx;
            y += dy;
            z -= atan_q60[i];
        }
    }
    int64_t r = rshift_round(z, 32); /* Q4.60 -> Q4.28 */
    if (r > FX_PI)
        r -= 2 * (int64_t)FX_PI;
    if (r <= -FX_PI)
        r += 2 * (int64_t)FX_PI;
    return (fx_t)r;
}
