/* real.h: the control path's own trigonometry (float builds) and angle wrapping. */
#include <math.h>
#include "support.h"
#include "real.h"

static void test_sincos_accuracy(void **st)
{
    (void)st;
    double worst = 0;
    for (int k = -200000; k <= 200000; k++) {
        const double a = 1e-3 * k * 0.99991; /* [-200, 200] rad, off the grid of pi/2 */
        real_t s, c;
        rr_sincos(rr_from_double(a), &s, &c);
        worst = fmax(worst, fmax(fabs((double)s - sin((double)rr_from_double(a))), fabs((double)c - cos((double)rr_from_double(a)))));
    }
    print_message("sincos: max error %.3g over [-200, 200] rad\n", worst);
    assert_true(worst < TOL(1e-15, 2.5e-7));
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
            worst = fmax(worst, fabs((double)rr_atan2(y, x) - atan2((double)y, (double)x)));
        }
    print_message("atan2: max error %.3g rad\n", worst);
    assert_true(worst < TOL(1e-15, 4e-7));
    assert_true(rr_atan2(RR(0.0), RR(-1.0)) > RR(3.14159));   /* the branch cut: +pi */
    assert_true(rr_atan2(RR(0.0), RR(0.0)) == RR(0.0));
}

static void test_wrap(void **st)
{
    (void)st;
    assert_near(rr_wrap_angle(RR(3.5)), 3.5 - 2 * M_PI, TOL(1e-15, 1e-6));
    assert_near(rr_wrap_angle(RR(-3.5)), -3.5 + 2 * M_PI, TOL(1e-15, 1e-6));
    assert_near(rr_wrap_angle(RR(0.25)), 0.25, 0);
    assert_near(rr_wrap_angle(RR(100.0)), remainder(100.0, 2 * M_PI), TOL(1e-12, 1e-4));
    assert_true(rr_wrap_angle(rr_from_double(M_PI)) < RR(-3.14)); /* [-pi, pi) */
    assert_false(rr_isfinite(rr_from_double(NAN)));
    assert_false(rr_isfinite(rr_from_double(INFINITY)));
    assert_true(rr_isfinite(RR(1e30)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sincos_accuracy),
        cmocka_unit_test(test_atan2_accuracy),
        cmocka_unit_test(test_wrap),
    };
    return cmocka_run_group_tests_name("real", tests, NULL, NULL);
}
