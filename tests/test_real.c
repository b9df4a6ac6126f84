/* real.h: the control path's own trigonometry (float builds) and angle wrapping. */
#include <math.h>
#include "support.h"
#include "num/real.h"

static void test_sincos_accuracy(void **st)
{
    (void)st;
    double worst = 0;
    for (int k = -200000; k <= 200000; k++) {
        const double a = 1e-3 * k * 0.99991; /* [-200, 200] rad, off the grid of pi/2 */
        real_t s, c;
        rr_sincos(rr_from_double(a), &s, &c);
        const double ar = rr_to_double(rr_from_double(a)); /* the angle as real_t holds it */
        worst = fmax(worst, fmax(fabs(rr_to_double(s) - sin(ar)), fabs(rr_to_double(c) - cos(ar))));
    }
    print_message("sincos: max error %.3g over [-200, 200] rad\n", worst);
    /* fixed: the polynomials leave 1.2e-9, the Q30 datapath a few 2^-30, the final rounding
     * half a step: within 1 step */
    assert_true(worst < TOL3(1e-15, 2.5e-7, STEPS(1)));
#if defined(RRR_REAL_FLOAT)
    /* an angle beyond the quadrant count's int, an infinity, a NaN: no value (the count's
     * conversion was undefined there); the largest angle within still has one */
    static const float beyond[] = {1e10f, -3e9f, 1e38f, INFINITY, -INFINITY, NAN};
    for (unsigned k = 0; k < sizeof beyond / sizeof beyond[0]; k++) {
        real_t s, c;
        rr_sincos(beyond[k], &s, &c);
        assert_true(isnan(s) && isnan(c));
    }
    real_t s, c;
    rr_sincos(9.9e8f, &s, &c); /* a value, however inaccurate the reduction is there */
    assert_true(isfinite(s) && isfinite(c));
#endif
}

static void test_atan2_accuracy(void **st)
{
    (void)st;
    double worst = 0;
    for (int i = -300; i <= 300; i++)
        for (int j = -300; j <= 300; j++) {
            const real_t y = rr_from_double(i * 0.0131), x = rr_from_double(j * 0.0117);
            if (i == 0 && j == 0)
                continue;
            worst = fmax(worst, fabs(rr_to_double(rr_atan2(y, x)) - atan2(rr_to_double(y), rr_to_double(x))));
        }
    print_message("atan2: max error %.3g rad\n", worst);
    assert_true(worst < TOL3(1e-15, 4e-7, STEPS(1)));
    /* the range's edges: one step against the largest values, every octant */
    const double e[] = {rr_to_double(1), rr_to_double(7), 0.37, 1.0, 4095.0, -4095.0, -0.37, -rr_to_double(1)};
    for (unsigned i = 0; i < sizeof e / sizeof e[0]; i++)
        for (unsigned j = 0; j < sizeof e / sizeof e[0]; j++) {
            const real_t y = rr_from_double(e[i]), x = rr_from_double(e[j]);
            /* on the circle: -pi + 2e-10 rounds to -pi, which (-pi, pi] writes as pi */
            const double d = remainder(rr_to_double(rr_atan2(y, x)) - atan2(rr_to_double(y), rr_to_double(x)), 2 * M_PI);
            assert_near(d, 0.0, TOL3(1e-15, 4e-7, STEPS(1)));
        }
    assert_true(rr_atan2(RR(0.0), RR(-1.0)) > RR(3.14159));   /* the branch cut: +pi */
    assert_true(rr_atan2(RR(0.0), RR(0.0)) == RR(0.0));
}

static void test_wrap(void **st)
{
    (void)st;
    assert_near(rr_wrap_angle(RR(3.5)), 3.5 - 2 * M_PI, TOL3(1e-15, 1e-6, STEPS(1)));
    assert_near(rr_wrap_angle(RR(-3.5)), -3.5 + 2 * M_PI, TOL3(1e-15, 1e-6, STEPS(1)));
    assert_near(rr_wrap_angle(RR(0.25)), 0.25, 0);
    assert_near(rr_wrap_angle(RR(100.0)), remainder(100.0, 2 * M_PI), TOL3(1e-12, 1e-4, STEPS(1)));
    assert_true(rr_wrap_angle(rr_from_double(M_PI)) < RR(-3.14)); /* [-pi, pi) */
    assert_false(rr_isfinite(rr_from_double(NAN)));
    assert_false(rr_isfinite(rr_from_double(INFINITY)));
#if defined(RRR_REAL_FIXED)
    assert_true(rr_isfinite(RR(4095.0)));
#else
    assert_true(rr_isfinite(RR(1e30)));
#endif
}

#if defined(RRR_REAL_FIXED)
/* The fixed-point arithmetic: exact where it can be, rounded to the step, and every
 * overflow, division by zero and domain error gives the sticky invalid value. */
static void test_fixed_ops(void **st)
{
    (void)st;
    assert_int_equal(rr_mul(RR(1.5), RR(-2.25)), RR(-3.375));
    assert_int_equal(rr_div(RR(1.0), RR(3.0)), RR(0.3333333333333333));
    assert_int_equal(rr_div(RR(-1.0), RR(3.0)), RR(-0.3333333333333333));
    /* rounded half away from zero whatever the signs (a negative divisor once truncated) */
    for (int32_t a = -40; a <= 40; a++)
        for (int32_t b = -7; b <= 7; b++) {
            if (b == 0)
                continue;
            const double q = (double)a * 524288.0 / (double)b; /* exact in units of 2^-19 */
            const int64_t want = (int64_t)(q < 0 ? -floor(-q + 0.5) : floor(q + 0.5));
            assert_int_equal(rr_div((real_t)a, (real_t)b), want);
        }
    assert_int_equal(rr_div(RR(1.0), RR(-3.0)), RR(-0.3333333333333333));
    assert_int_equal(rr_from_ratio(2, -3), RR(-0.6666666666666666));
    assert_int_equal(rr_dot2(RR(0.5), RR(0.25), RR(2.0), RR(-1.0)), RR(-1.875));
    assert_int_equal(rr_dot3(RR(1.0), RR(2.0), RR(3.0), RR(4.0), RR(-5.0), RR(1.0)), RR(9.0));
    assert_near(rr_sqrt(RR(2.0)), sqrt(2.0), STEPS(0.5));
    assert_near(rr_ratio(1234567, RR(1000.0)), 1234.567, STEPS(0.5));
    /* overflow: never a wrap, always the invalid value, and it stays invalid */
    assert_false(rr_isfinite(rr_add(RR(4000.0), RR(100.0))));
    assert_false(rr_isfinite(rr_sub(RR(-4000.0), RR(100.0))));
    assert_false(rr_isfinite(rr_mul(RR(100.0), RR(50.0))));
    assert_false(rr_isfinite(rr_dot2(RR(100.0), RR(30.0), RR(100.0), RR(30.0))));
    assert_false(rr_isfinite(rr_div(RR(1.0), RR(0.0))));
    assert_false(rr_isfinite(rr_div(RR(100.0), RR(0.001))));
    assert_false(rr_isfinite(rr_sqrt(RR(-1.0))));
    assert_false(rr_isfinite(rr_from_int(5000)));
    assert_false(rr_isfinite(rr_from_double(1e4)));
    const real_t bad = rr_mul(RR(100.0), RR(50.0));
    assert_false(rr_isfinite(rr_add(bad, RR(-4000.0)))); /* sticky: not back in range */
    assert_false(rr_isfinite(rr_neg(bad)));
    assert_false(rr_isfinite(rr_fabs(bad)));
    assert_false(rr_isfinite(rr_max(bad, RR(1.0))));
    assert_false(rr_isfinite(rr_wrap_angle(bad)));
    real_t s, c;
    rr_sincos(bad, &s, &c);
    assert_false(rr_isfinite(s) || rr_isfinite(c));
    assert_false(rr_isfinite(rr_atan2(bad, RR(1.0))));
    assert_true(isnan(rr_to_double(bad)));
    /* the edge of the range is in range */
    assert_true(rr_isfinite(rr_add(RR(4000.0), RR(95.99))));
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sincos_accuracy),
        cmocka_unit_test(test_atan2_accuracy),
        cmocka_unit_test(test_wrap),
#if defined(RRR_REAL_FIXED)
        cmocka_unit_test(test_fixed_ops),
#endif
    };
    return cmocka_run_group_tests_name("real", tests, NULL, NULL);
}
