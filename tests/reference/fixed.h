/*
 * fixed.h - general Q-format routines, kept as a measured reference beside the tests (the tick
 * uses real_t in Q12.19, firmware/num/real_fixed.h; this library's explicit per-call formats and
 * Q4.60 CORDIC are what tests/test_fixed.c measures Q12.19's routines against).
 *
 * Storage: int32_t with an explicit number of fractional bits per quantity ("Qm.n":
 * m integer bits incl. sign, n fractional, m + n = 32). Intermediates: int64_t.
 * Every routine states its formats, its rounding and what happens on overflow: the
 * result saturates to INT32_MAX / INT32_MIN and the FX_OVERFLOW bit is set in the
 * caller's status word (never a silent wrap). Formats proposed for the tick:
 *   angles        Q4.28  (|a| < 8 rad, step 3.7e-9 rad)
 *   lengths       Q4.28  (|l| < 8 m,  step 3.7e-9 m)
 *   sin, cos      Q2.30  (step 9.3e-10)
 *   velocities    Q8.24  (|v| < 128 rad/s or m/s)
 *   voltages      Q8.24  (|u| < 128 V)
 */
#ifndef RRR_FIXED_H
#define RRR_FIXED_H

#include <stdint.h>

typedef int32_t fx_t;

#define FX_OVERFLOW 0x1u /* a result saturated */
#define FX_DIVZERO 0x2u  /* a division by zero (result saturated by the dividend's sign) */
#define FX_DOMAIN 0x4u   /* an argument outside the routine's domain */

#define FX_ANGLE 28 /* fractional bits of angles and lengths */
#define FX_TRIG 30  /* fractional bits of sines and cosines */

/* x (a double) to Qm.n with n fractional bits, rounded to nearest; saturates (FX_OVERFLOW). */
fx_t fx_from_double(double x, int n, uint32_t *st);
/* Qm.n to double (exact). */
double fx_to_double(fx_t a, int n);

/* a + b in the same format; saturates on overflow (FX_OVERFLOW). */
fx_t fx_add(fx_t a, fx_t b, uint32_t *st);
/* a - b in the same format; saturates on overflow (FX_OVERFLOW). */
fx_t fx_sub(fx_t a, fx_t b, uint32_t *st);
/* a (na fractional bits) * b (nb) -> nr fractional bits: the 64-bit product shifted by
 * na + nb - nr with rounding half away from zero; saturates (FX_OVERFLOW). */
fx_t fx_mul(fx_t a, int na, fx_t b, int nb, int nr, uint32_t *st);
/* a (na) / b (nb) -> nr fractional bits, rounded to nearest; b == 0 gives the saturated
 * value of a's sign and FX_DIVZERO; saturates otherwise (FX_OVERFLOW). */
fx_t fx_div(fx_t a, int na, fx_t b, int nb, int nr, uint32_t *st);
/* sqrt(a) with a and the result in n fractional bits, rounded to nearest (within half a
 * unit); a < 0 gives 0 and FX_DOMAIN. */
fx_t fx_sqrt(fx_t a, int n, uint32_t *st);
/* The integer square root of v rounded to nearest, bit by bit (fx_sqrt's and the fixed-point
 * real_t's). Cannot fail. */
uint64_t fx_isqrt_u64(uint64_t v);

/* sin and cos of an angle in Q4.28 (any value: reduced modulo 2 pi in Q4.60), results in
 * Q2.30, by CORDIC in Q4.60 (34 rotations). Error below 2e-9 (measured 5.8e-10 over the
 * whole Q4.28 range by tests/test_fixed.c). Cannot overflow. */
void fx_sincos(fx_t angle, fx_t *s, fx_t *c);
/* atan2(y, x) for y, x in the same format (any n), result in Q4.28 in (-pi, pi], by CORDIC
 * vectoring in Q4.60 (34 iterations) after scaling the vector up; atan2(0, 0) = 0 with
 * FX_DOMAIN. Error below 4e-9 rad (measured 2.0e-9). */
fx_t fx_atan2(fx_t y, fx_t x, uint32_t *st);

#endif
