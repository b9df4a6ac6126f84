/* Test helpers shared by the CMocka suites. */
#ifndef RRR_TEST_SUPPORT_H
#define RRR_TEST_SUPPORT_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "real.h"

/* Deterministic uniform numbers in [lo, hi) (xorshift64*), seeded per test. */
typedef struct { uint64_t s; } test_rng_t;
void test_rng_seed(test_rng_t *r, uint64_t seed);
double test_rng_uniform(test_rng_t *r, double lo, double hi);

/* Tolerances that depend on the numeric type: double first, float second. */
#ifdef RRR_REAL_FLOAT
#define TOL(d, f) (f)
#else
#define TOL(d, f) (d)
#endif

/* Assert |a - b| <= tol with a readable message. */
#define assert_near(a, b, tol)                                                         \
    do {                                                                               \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                 \
        if (!(fabs(a_ - b_) <= t_))                                                    \
            fail_msg("%s = %.15g, %s = %.15g, |diff| = %.3g > %.3g", #a, a_, #b, b_,   \
                     fabs(a_ - b_), t_);                                               \
    } while (0)

#endif
