/*
 * real_fixed.h - real_t in fixed point (REAL=fixed): int32 Q12.19, included by real.h.
 *
 * Format: value = v / 2^19, v an int32 in [-INT32_MAX, INT32_MAX]: range +-4096 (less one
 * step), step 2^-19 = 1.9e-6 (firmware/num/FIXED_POINT.md gives every quantity's range and
 * why one working format covers them). INT32_MIN is RR_NAN, the invalid value.
 *
 * Every operation:
 *  - computes in int64 and rounds to nearest, ties toward +inf ("round half up"), except
 *    where stated;
 *  - returns RR_NAN when the exact result is outside the range (overflow), when dividing
 *    by zero, for the square root of a negative number, or when an operand is RR_NAN.
 *    There is no wrap and no silent clamp: the invalid value is sticky like a float NaN,
 *    and rr_isfinite() is false for it, so the control path's existing checks (the
 *    estimator's rate, the voltages, the inverse kinematics) turn any overflow upstream
 *    into a fault (RRR_E_NONFINITE) in the tick where it happened.
 * Comparisons use the language's operators (exact). RR_NAN compares below every value, so
 * a check must test rr_isfinite() first where an operand may be invalid.
 * Right shifts of negative int64 values are arithmetic (GCC documents this
 * implementation-defined behaviour; so does every ARM compiler).
 */
#ifndef RRR_REAL_FIXED_H
#define RRR_REAL_FIXED_H

#include <math.h> /* NAN, for rr_to_double only */
#include <stdint.h>

#include "hal_real.h" /* real_t: int32_t, Q12.19 */

#define RR_FRAC 19
#define RR_NAN INT32_MIN
/* A constant (a double literal) in Q12.19, rounded to nearest; usable in initialisers. */
#define RR(x) ((real_t)((x)*524288.0 + ((x) < 0 ? -0.5 : 0.5)))
#define RR_EPS 1                /* one step, 2^-19 */
#define RR_PI ((real_t)1647099) /* pi to the step */

/* v (int64, in Q12.19 units) to real_t: RR_NAN outside the range. */
static inline real_t rr_fx_fit(int64_t v) { return (v > INT32_MAX || v < -INT32_MAX) ? RR_NAN : (real_t)v; }
/* v / 2^k rounded half up, k >= 1 */
static inline int64_t rr_fx_round(int64_t v, int k) { return (v + ((int64_t)1 << (k - 1))) >> k; }
/* num / den rounded half away from zero, on the magnitudes (an unsigned 64-bit division:
 * __aeabi_uldivmod on a Cortex-M3), then fitted to the range; RR_NAN for den == 0, which every
 * caller refuses before. |num| < 2^62 for every caller. (On signed values, it rounded toward
 * zero instead whenever den < 0: `make prove` found the division it could not show safe.) */
static inline real_t rr_fx_div_round(int64_t num, int64_t den)
{
    const uint64_t n = num < 0 ? (uint64_t)0 - (uint64_t)num : (uint64_t)num;
    const uint64_t d = den < 0 ? (uint64_t)0 - (uint64_t)den : (uint64_t)den;
    if (d == 0u)
        return RR_NAN;
    const uint64_t q = (n + d / 2u) / d;
    if (q > (uint64_t)INT32_MAX)
        return RR_NAN;
    return (num < 0) != (den < 0) ? -(real_t)q : (real_t)q;
}

static inline int rr_isfinite(real_t a) { return a != RR_NAN; }

static inline real_t rr_add(real_t a, real_t b)
{
    return (a == RR_NAN || b == RR_NAN) ? RR_NAN : rr_fx_fit((int64_t)a + b);
}
static inline real_t rr_sub(real_t a, real_t b)
{
    return (a == RR_NAN || b == RR_NAN) ? RR_NAN : rr_fx_fit((int64_t)a - b);
}
static inline real_t rr_neg(real_t a) { return a == RR_NAN ? RR_NAN : -a; } /* exact: the range is symmetric */
/* a b: the 62-bit product rounded to 19 fractional bits */
static inline real_t rr_mul(real_t a, real_t b)
{
    return (a == RR_NAN || b == RR_NAN) ? RR_NAN : rr_fx_fit(rr_fx_round((int64_t)a * b, RR_FRAC));
}
/* a b + c d with one rounding: the sum of two products fits in int64 (< 2^63 - 2^33) */
static inline real_t rr_dot2(real_t a, real_t b, real_t c, real_t d)
{
    if (a == RR_NAN || b == RR_NAN || c == RR_NAN || d == RR_NAN)
        return RR_NAN;
    return rr_fx_fit(rr_fx_round((int64_t)a * b + (int64_t)c * d, RR_FRAC));
}
/* a b + c d + e f: each product loses its 2 lowest bits (2^-40) so that three fit, then
 * one rounding */
static inline real_t rr_dot3(real_t a, real_t b, real_t c, real_t d, real_t e, real_t f)
{
    if (a == RR_NAN || b == RR_NAN || c == RR_NAN || d == RR_NAN || e == RR_NAN || f == RR_NAN)
        return RR_NAN;
    const int64_t s = (((int64_t)a * b) >> 2) + (((int64_t)c * d) >> 2) + (((int64_t)e * f) >> 2);
    return rr_fx_fit(rr_fx_round(s, RR_FRAC - 2));
}
/* a / b, rounded half away from zero */
static inline real_t rr_div(real_t a, real_t b)
{
    if (a == RR_NAN || b == RR_NAN || b == 0)
        return RR_NAN;
    return rr_fx_div_round((int64_t)a * ((int64_t)1 << RR_FRAC), b);
}
static inline real_t rr_fabs(real_t a) { return a < 0 ? rr_neg(a) : a; }
/* the largest whole number <= a: the fraction's bits cleared (two's complement rounds toward
 * -inf); exact, and RR_NAN stays RR_NAN (its fraction bits are zero) */
static inline real_t rr_floor(real_t a) { return (real_t)((uint32_t)a & ~(((uint32_t)1 << RR_FRAC) - 1u)); }
static inline real_t rr_max(real_t a, real_t b) { return (a == RR_NAN || b == RR_NAN) ? RR_NAN : (a > b ? a : b); }
static inline real_t rr_min(real_t a, real_t b) { return (a == RR_NAN || b == RR_NAN) ? RR_NAN : (a < b ? a : b); }

/* Conversions at the boundaries (set-up, HAL, telemetry); none is needed in the tick. */
static inline real_t rr_from_int(long i) { return (i > 4095L || i < -4095L) ? RR_NAN : (real_t)(i * (1L << RR_FRAC)); }
static inline real_t rr_from_double(double x)
{
    const double v = x * 524288.0;
    if (!(v < 2147483647.0 && v > -2147483647.0)) /* also NaN */
        return RR_NAN;
    return (real_t)(v < 0 ? v - 0.5 : v + 0.5);
}
static inline double rr_to_double(real_t a) { return a == RR_NAN ? (double)NAN : (double)a / 524288.0; }
/* n / d for an integer count n, rounded half away from zero: RR_NAN for |n| >= 2^24 */
static inline real_t rr_ratio(int32_t n, real_t d)
{
    if (d == RR_NAN || d == 0 || n >= (1LL << 24) || n <= -(1LL << 24))
        return RR_NAN;
    return rr_fx_div_round((int64_t)n * ((int64_t)1 << (2 * RR_FRAC)), d);
}

/* n / d for two integers, rounded half away from zero: RR_NAN when out of range */
static inline real_t rr_from_ratio(long long n, long long d)
{
    if (d == 0 || n >= (1LL << 43) || n <= -(1LL << 43))
        return RR_NAN;
    return rr_fx_div_round((int64_t)n * ((int64_t)1 << RR_FRAC), d);
}
/* a b rounded to an unsigned count, for set-up; a, b >= 0 (the product of two int32 fits) */
static inline unsigned long rr_mul_to_count(real_t a, real_t b)
{
    return (unsigned long)(((int64_t)a * b + ((int64_t)1 << (2 * RR_FRAC - 1))) >> (2 * RR_FRAC));
}
/* n / d truncated to an unsigned count, for set-up; d > 0 */
static inline unsigned long rr_count_over(unsigned long n, real_t d)
{
    return (unsigned long)(((int64_t)n * ((int64_t)1 << RR_FRAC)) / d);
}

/* Square root, rounded to nearest (fx_isqrt_u64 of firmware/fixed.c); RR_NAN for a < 0. */
real_t rr_sqrt(real_t a);
/* sin a and cos a for any a in range: in [-pi, pi) as it is (the common case), else reduced
 * modulo 2 pi exactly enough (2 pi in Q3.29 times at most 652 turns, one int64 division);
 * then the nearest quarter turn, and Taylor polynomials to r^9 and r^10 on |r| <= pi/4 in Q30
 * (nine products, no table, no loop of rotations). Error within 1 step (measured by
 * tests/test_real.c: 9.6e-7). RR_NAN in gives RR_NAN out; no overflow is possible inside
 * (every Q30 value stays below 2 in magnitude). */
void rr_sincos(real_t a, real_t *s, real_t *c);
/* atan2(y, x) in (-pi, pi]: the octant, t = min/max or (min - max)/(min + max) beyond tan(pi/8)
 * (one int64 division), the Taylor series to t^15 in Q30 on |t| <= tan(pi/8); within 1 step
 * (9.7e-7); atan2(0, 0) = 0 like libm's; no overflow inside (|t| < 0.42, the angle in int64). */
real_t rr_atan2(real_t y, real_t x);
/* a wrapped into [-pi, pi) */
real_t rr_wrap_angle(real_t a);

static inline real_t rr_sin(real_t a)
{
    real_t s, c;
    rr_sincos(a, &s, &c);
    return s;
}
static inline real_t rr_cos(real_t a)
{
    real_t s, c;
    rr_sincos(a, &s, &c);
    return c;
}

#endif /* RRR_REAL_FIXED_H */
