/* Test helpers shared by the CMocka suites. */
#ifndef RRR_TEST_SUPPORT_H
#define RRR_TEST_SUPPORT_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "num/real.h"

/* Deterministic uniform numbers in [lo, hi) (xorshift64*), seeded per test. */
typedef struct { uint64_t s; } test_rng_t;
void test_rng_seed(test_rng_t *r, uint64_t seed);
double test_rng_uniform(test_rng_t *r, double lo, double hi);

/* Tolerances that depend on the numeric type: double first, float second, and with
 * TOL3 fixed point third. In the fixed-point build a bare TOL() does not compile: every
 * tolerance there is stated, in steps of the format (STEPS(n) = n 2^-19) or from it. */
#define STEPS(n) ((n) * 1.9073486328125e-06)
#if defined(RRR_REAL_FIXED)
#define TOL(d, f) TOL_needs_a_fixed_point_tolerance_use_TOL3
#define TOL3(d, f, x) (x)
#elif defined(RRR_REAL_FLOAT)
#define TOL(d, f) (f)
#define TOL3(d, f, x) (f)
#else
#define TOL(d, f) (d)
#define TOL3(d, f, x) (d)
#endif

/* A value of any arithmetic type as a double; a real_t through rr_to_double (which in fixed
 * point is not a cast: real_t is int32_t there, so no int may be passed to assert_near). */
static inline double test_as_double(double v) { return v; }
#if defined(RRR_REAL_FIXED)
#define TEST_D(x) _Generic((x), real_t: rr_to_double, default: test_as_double)(x)
#else
#define TEST_D(x) ((double)(x))
#endif

/* Assert |a - b| <= tol with a readable message. */
#define assert_near(a, b, tol)                                                         \
    do {                                                                               \
        double a_ = TEST_D(a), b_ = TEST_D(b), t_ = (double)(tol);                     \
        if (!(fabs(a_ - b_) <= t_))                                                    \
            fail_msg("%s = %.15g, %s = %.15g, |diff| = %.3g > %.3g", #a, a_, #b, b_,   \
                     fabs(a_ - b_), t_);                                               \
    } while (0)

#endif
