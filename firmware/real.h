/*
 * real.h - the one numeric type of the control path.
 *
 * real_t is float or double, chosen at build time (REAL=double|float in the
 * Makefile sets RRR_REAL_FLOAT). Every piece of control arithmetic goes
 * through real_t and the rr_* functions below, so that a fixed-point build
 * can later replace them in one place. Units are SI throughout.
 */
#ifndef RRR_REAL_H
#define RRR_REAL_H

#include <math.h>

#if defined(RRR_REAL_FLOAT)
typedef float real_t;
#define RR(x) ((real_t)(x##f))
#define RR_EPS 1.1920929e-7f
static inline real_t rr_sin(real_t a) { return sinf(a); }
static inline real_t rr_cos(real_t a) { return cosf(a); }
static inline real_t rr_sqrt(real_t a) { return sqrtf(a); }
static inline real_t rr_atan2(real_t y, real_t x) { return atan2f(y, x); }
static inline real_t rr_acos(real_t a) { return acosf(a); }
static inline real_t rr_fabs(real_t a) { return fabsf(a); }
static inline real_t rr_floor(real_t a) { return floorf(a); }
#else
typedef double real_t;
#define RR(x) ((real_t)(x))
#define RR_EPS 2.220446049250313e-16
static inline real_t rr_sin(real_t a) { return sin(a); }
static inline real_t rr_cos(real_t a) { return cos(a); }
static inline real_t rr_sqrt(real_t a) { return sqrt(a); }
static inline real_t rr_atan2(real_t y, real_t x) { return atan2(y, x); }
static inline real_t rr_acos(real_t a) { return acos(a); }
static inline real_t rr_fabs(real_t a) { return fabs(a); }
static inline real_t rr_floor(real_t a) { return floor(a); }
#endif

#define RR_PI RR(3.14159265358979323846)

/* Sine and cosine of one angle together (one call site to make cheap later). */
static inline void rr_sincos(real_t a, real_t *s, real_t *c)
{
    *s = rr_sin(a);
    *c = rr_cos(a);
}

/* True when a is neither NaN nor infinite (no libc classification call). */
static inline int rr_isfinite(real_t a)
{
    return (a == a) && (a - a == RR(0.0));
}

/* An angle wrapped into [-pi, pi): joint errors are differences of angles. */
static inline real_t rr_wrap_angle(real_t a)
{
    const real_t two_pi = RR(6.28318530717958647692);
    return a - two_pi * rr_floor((a + RR_PI) / two_pi);
}

static inline real_t rr_max(real_t a, real_t b) { return a > b ? a : b; }
static inline real_t rr_min(real_t a, real_t b) { return a < b ? a : b; }

#endif /* RRR_REAL_H */
