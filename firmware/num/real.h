/*
 * real.h - the one numeric type of the control path.
 *
 * real_t is float, double or fixed point, chosen at build time (REAL=double|float|fixed
 * in the Makefile sets RRR_REAL_FLOAT or RRR_REAL_FIXED). Every piece of control
 * arithmetic goes through real_t and the rr_* operations below (C has no operator
 * overloading: a product is rr_mul(a, b), never a * b), so that the fixed-point build
 * replaces them in one place. Units are SI throughout. Comparisons (<, >, ==) are the
 * language's: they are exact in every representation.
 *
 * The fixed-point representation (RRR_REAL_FIXED) and its reasoning are described in
 * firmware/num/FIXED_POINT.md: int32 Q12.19 (range +-4096, step 1.9e-6), int64 intermediates,
 * and a sticky invalid value RR_NAN (INT32_MIN) that every overflow, division by zero or
 * domain error produces and every operation propagates, so that rr_isfinite() (the check
 * the control path already makes on its outputs for NaN) reports an overflow as a fault.
 */
#ifndef RRR_REAL_H
#define RRR_REAL_H

#include "hal_real.h" /* real_t itself: the HAL contract speaks in it */

#if defined(RRR_REAL_FIXED)
#include "num/real_fixed.h"
#else
#include <math.h>

#if defined(RRR_REAL_FLOAT)
#define RR(x) ((real_t)(x##f))
#define RR_EPS 1.1920929e-7f
static inline real_t rr_sin(real_t a) { return sinf(a); }
static inline real_t rr_cos(real_t a) { return cosf(a); }
static inline real_t rr_sqrt(real_t a) { return sqrtf(a); }
static inline real_t rr_fabs(real_t a) { return fabsf(a); }
static inline real_t rr_floor(real_t a) { return floorf(a); }
#else
#define RR(x) ((real_t)(x))
#define RR_EPS 2.220446049250313e-16
static inline real_t rr_sin(real_t a) { return sin(a); }
static inline real_t rr_cos(real_t a) { return cos(a); }
static inline real_t rr_sqrt(real_t a) { return sqrt(a); }
static inline real_t rr_fabs(real_t a) { return fabs(a); }
static inline real_t rr_floor(real_t a) { return floor(a); }
#endif

/* The arithmetic of the control path: plain operators in floating point. */
static inline real_t rr_add(real_t a, real_t b) { return a + b; }
static inline real_t rr_sub(real_t a, real_t b) { return a - b; }
static inline real_t rr_neg(real_t a) { return -a; }
static inline real_t rr_mul(real_t a, real_t b) { return a * b; }
static inline real_t rr_div(real_t a, real_t b) { return a / b; }
/* a b + c d and a b + c d + e f (one rounding each in fixed point) */
static inline real_t rr_dot2(real_t a, real_t b, real_t c, real_t d) { return a * b + c * d; }
static inline real_t rr_dot3(real_t a, real_t b, real_t c, real_t d, real_t e, real_t f)
{
    return a * b + c * d + e * f;
}
/* Conversions at the boundaries (set-up, HAL, telemetry), never needed in the tick. */
static inline real_t rr_from_int(long i) { return (real_t)i; }
static inline real_t rr_from_double(double x) { return (real_t)x; }
static inline double rr_to_double(real_t a) { return (double)a; }
/* n / d for an integer count n (ticks): the time of tick n at rate d, say. A 32-bit count, so
 * that a board converts it with one instruction (an int64 conversion is a library call). */
static inline real_t rr_ratio(int32_t n, real_t d) { return (real_t)n / d; }
/* n / d for two integers (a time in ns as seconds, say). */
static inline real_t rr_from_ratio(long long n, long long d) { return (real_t)n / (real_t)d; }
/* a b rounded to an unsigned count, for set-up (a duration times a rate); a, b >= 0 and the
 * count within unsigned long, which each caller checks first. A NaN product, never reached so, is
 * not converted (C leaves that undefined) but counts 0: written for make prove's Eva, which keeps
 * a NaN through the callers' comparisons. */
static inline unsigned long rr_mul_to_count(real_t a, real_t b)
{
    const real_t p = a * b;
    return (unsigned long)((p == p ? p : RR(0.0)) + RR(0.5));
}
/* n / d truncated to an unsigned count, for set-up (1e9 / rate: a period in ns); d > 0. */
static inline unsigned long rr_count_over(unsigned long n, real_t d) { return (unsigned long)((real_t)n / d); }
#define RR_PI RR(3.14159265358979323846)

#if defined(RRR_REAL_FLOAT)
/*
 * Sine and cosine together, in float, without libm: reduce by the nearest multiple
 * k of pi/2 (Cody-Waite: pi/2 split in three floats, the first with few enough
 * bits that k times it is exact), then minimax polynomials on
 * |r| <= pi/4 (the classic single-precision coefficients), then the quadrant.
 * Error: below 2.5e-7 for |a| <= 1e3 (tests/test_real.c measures it); joint and
 * platform angles stay within a few turns. About 30 instructions on a Cortex-M4F.
 * One copy in each file that calls it, not one per call: GCC gives the NaN select below a copy
 * of the whole reduction for its constant, 1.2 KB of the board's 32 KiB over the inlined calls,
 * where a call costs about 6 instructions (7 calls a tick).
 */
/* clang-format off */ /* its #if would split the declaration's first line */
#if defined(__GNUC__)
__attribute__((noinline, unused))
#endif
static void rr_sincos(real_t a, real_t *s, real_t *c)
/* clang-format on */
{
    if (!(a > -1.0e9f && a < 1.0e9f)) { /* beyond the quadrant count's int (and NaN, inf): no
                                         * value, a NaN the tick's checks report (make prove's
                                         * float run found the conversion that was undefined) */
        *s = *c = NAN;
        return;
    }
    const float q0 = a * 0.63661977236758134f; /* 2/pi */
    const float q = q0 == q0 ? q0 : 0.0f;      /* never NaN here (above); said so for make prove's Eva,
                                                * which keeps a NaN through the comparisons */
    const int k = (int)(q + (q >= 0.0f ? 0.5f : -0.5f));
    const float kf = (float)k;
    const float r = ((a - kf * 1.5703125f) - kf * 4.837512969970703125e-4f) - kf * 7.54978995489188216e-8f;
    const float r2 = r * r;
    const float sr = r + r * r2 * (-1.6666654611e-1f + r2 * (8.3321608736e-3f + r2 * -1.9515295891e-4f));
    const float cr = 1.0f - 0.5f * r2 +
                     r2 * r2 * (4.166664568298827e-2f + r2 * (-1.388731625493765e-3f + r2 * 2.443315711809948e-5f));
    switch (k & 3) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = -sr;
        break;
    case 2:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

/*
 * atan2 in float without libm: the octant brings the ratio z into [0, 1], the
 * identity atan z = pi/6 + atan((sqrt(3) z - 1) / (z + sqrt(3))) into |t| <= tan(pi/12),
 * where the series to t^9 leaves less than 5e-8. Error below 4e-7 rad (about one
 * float ulp near pi), measured by tests/test_real.c.
 */
static inline real_t rr_atan2(real_t y, real_t x)
{
    const float ax = fabsf(x), ay = fabsf(y);
    if (ax == 0.0f && ay == 0.0f)
        return 0.0f;
    const int swap = ay > ax;
    float z = swap ? ax / ay : ay / ax; /* in [0, 1] */
    float base = 0.0f;
    if (z > 0.26794919243112270f) { /* tan(pi/12) */
        z = (1.7320508075688772f * z - 1.0f) / (z + 1.7320508075688772f);
        base = 0.52359877559829887f; /* pi/6 */
    }
    const float z2 = z * z;
    float t = base + z * (1.0f + z2 * (-0.33333333f + z2 * (0.2f + z2 * (-0.14285714f + z2 * 0.11111111f))));
    if (swap)
        t = 1.5707963267948966f - t;
    if (x < 0.0f)
        t = 3.1415926535897932f - t;
    return y < 0.0f ? -t : t;
}
#else
/* Sine and cosine of one angle together (libm in double). */
static inline void rr_sincos(real_t a, real_t *s, real_t *c)
{
    *s = rr_sin(a);
    *c = rr_cos(a);
}

static inline real_t rr_atan2(real_t y, real_t x) { return atan2(y, x); }
#endif

/* True when a is neither NaN nor infinite (no libc classification call). */
static inline int rr_isfinite(real_t a) { return (a == a) && (a - a == RR(0.0)); }

/* An angle wrapped into [-pi, pi): joint errors are differences of angles. */
static inline real_t rr_wrap_angle(real_t a)
{
    const real_t two_pi = RR(6.28318530717958647692);
    if (a >= -RR_PI && a < RR_PI)
        return a; /* the common case: no division, no floor */
    return a - two_pi * rr_floor((a + RR_PI) / two_pi);
}

static inline real_t rr_max(real_t a, real_t b) { return a > b ? a : b; }
static inline real_t rr_min(real_t a, real_t b) { return a < b ? a : b; }
#endif /* RRR_REAL_FIXED */

/* Set-up code in a file that is otherwise the tick's: built for size where the compiler can
 * (GCC and Clang's cold attribute), so that the board image keeps within its flash. */
/* RRR_NOINLINE: a function the tick and the set-up both call, kept as one copy (an inlined
 * copy in the tick would double it in the image for a call's few cycles). */
#if defined(__GNUC__)
#define RRR_COLD __attribute__((cold))
#define RRR_NOINLINE __attribute__((noinline))
#else
#define RRR_COLD
#define RRR_NOINLINE
#endif

/* 1 when none of v[0..n-1] is NaN, infinite (or, in fixed point, RR_NAN). */
static inline int rr_all_finite(const real_t *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!rr_isfinite(v[i]))
            return 0;
    return 1;
}

#endif /* RRR_REAL_H */
