/* fixed.h: conversions, saturating arithmetic with its flags, sqrt, and the CORDIC
 * sine/cosine and atan2, measured for error against double. */
#include <math.h>
#include <stdint.h>
#include "support.h"
#include "fixed.h"

static void test_conversions_and_saturation(void **st)
{
    (void)st;
    uint32_t f = 0;
    assert_int_equal(fx_from_double(1.5, 28, &f), 3 << 27);
    assert_int_equal(fx_from_double(-0.25, 30, &f), -(1 << 28));
    assert_int_equal(f, 0);
    assert_near(fx_to_double(fx_from_double(M_PI, 28, &f), 28), M_PI, 2e-9);
    assert_int_equal(fx_from_double(9.0, 28, &f), INT32_MAX); /* beyond Q4.28 */
    assert_true(f & FX_OVERFLOW);
    f = 0;
    assert_int_equal(fx_from_double(NAN, 28, &f), INT32_MAX);
    assert_true(f & FX_OVERFLOW);
    f = 0;
    assert_int_equal(fx_add(INT32_MAX - 5, 10, &f), INT32_MAX);
    assert_true(f & FX_OVERFLOW);
    f = 0;
    assert_int_equal(fx_sub(INT32_MIN + 5, 10, &f), INT32_MIN);
    assert_true(f & FX_OVERFLOW);
    f = 0;
    assert_int_equal(fx_add(100, -30, &f), 70);
    assert_int_equal(f, 0);
}

static void test_mul_div_sqrt(void **st)
{
    (void)st;
    uint32_t f = 0;
    const fx_t a = fx_from_double(1.25, 28, &f), b = fx_from_double(-3.5, 24, &f);
    assert_near(fx_to_double(fx_mul(a, 28, b, 24, 24, &f), 24), -4.375, 1e-7);
    assert_near(fx_to_double(fx_div(b, 24, a, 28, 24, &f), 24), -2.8, 1e-7);
    assert_int_equal(f, 0);
    /* rounding half away from zero: 3 * 0.5 in Q0 from Q1 */
    assert_int_equal(fx_mul(3, 1, 1, 0, 0, &f), 2);
    assert_int_equal(fx_mul(-3, 1, 1, 0, 0, &f), -2);
    f = 0;
    const fx_t big = fx_from_double(7.5, 28, &f);
    assert_int_equal(fx_mul(big, 28, big, 28, 28, &f), INT32_MAX); /* 56.25 does not fit Q4.28 */
    assert_true(f & FX_OVERFLOW);
    f = 0;
    assert_int_equal(fx_div(a, 28, 0, 28, 28, &f), INT32_MAX);
    assert_true(f & FX_DIVZERO);
    f = 0;
    assert_near(fx_to_double(fx_sqrt(fx_from_double(2.0, 28, &f), 28, &f), 28), sqrt(2.0), 4e-9);
    const fx_t tiny = fx_from_double(1e-6, 28, &f); /* 268 units: the input's own quantisation */
    assert_near(fx_to_double(fx_sqrt(tiny, 28, &f), 28), sqrt(fx_to_double(tiny, 28)), 2e-9);
    assert_int_equal(f, 0);
    assert_int_equal(fx_sqrt(-1, 28, &f), 0);
    assert_true(f & FX_DOMAIN);
}

static void test_sincos(void **st)
{
    (void)st;
    double worst = 0;
    uint32_t f = 0;
    for (int k = -400000; k <= 400000; k++) {
        const fx_t a = (fx_t)((int64_t)k * 5367); /* spans about [-8, 8) rad in Q4.28 */
        fx_t s, c;
        fx_sincos(a, &s, &c);
        const double ad = fx_to_double(a, 28);
        worst = fmax(worst, fmax(fabs(fx_to_double(s, 30) - sin(ad)), fabs(fx_to_double(c, 30) - cos(ad))));
    }
    fx_t s, c;
    fx_sincos(INT32_MAX, &s, &c); /* the ends of the format */
    worst = fmax(worst, fabs(fx_to_double(s, 30) - sin(fx_to_double(INT32_MAX, 28))));
    fx_sincos(INT32_MIN, &s, &c);
    worst = fmax(worst, fabs(fx_to_double(c, 30) - cos(fx_to_double(INT32_MIN, 28))));
    print_message("fx_sincos: max error %.3g over [-8, 8) rad\n", worst);
    assert_true(worst < 2e-9);
    (void)f;
}

static void test_atan2(void **st)
{
    (void)st;
    double worst = 0;
    uint32_t f = 0;
    for (int i = -200; i <= 200; i++)
        for (int j = -200; j <= 200; j++) {
            if (i == 0 && j == 0)
                continue;
            const fx_t y = fx_from_double(i * 0.0373, 28, &f), x = fx_from_double(j * 0.0291, 28, &f);
            const double e = fabs(fx_to_double(fx_atan2(y, x, &f), 28) - atan2(fx_to_double(y, 28), fx_to_double(x, 28)));
            worst = fmax(worst, e);
        }
    /* tiny and huge vectors keep their direction */
    worst = fmax(worst, fabs(fx_to_double(fx_atan2(3, 4, &f), 28) - atan2(3, 4)));
    worst = fmax(worst, fabs(fx_to_double(fx_atan2(INT32_MAX, INT32_MIN, &f), 28) - atan2(2147483647.0, -2147483648.0)));
    print_message("fx_atan2: max error %.3g rad\n", worst);
    assert_int_equal(f, 0);
    assert_true(worst < 4e-9);
    assert_int_equal(fx_atan2(0, 0, &f), 0);
    assert_true(f & FX_DOMAIN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conversions_and_saturation),
        cmocka_unit_test(test_mul_div_sqrt),
        cmocka_unit_test(test_sincos),
        cmocka_unit_test(test_atan2),
    };
    return cmocka_run_group_tests_name("fixed", tests, NULL, NULL);
}
