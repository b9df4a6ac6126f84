/* test_model.c - the robot's model (firmware/robot/model.c): the paper's derived constants are
 * rrr_model_derive's. */
#include <math.h>
#include "support.h"
#include "robot/model.h"

/* The paper model's derived constants are rrr_model_derive's (to the type's rounding). */
static void test_model_derived(void **st)
{
    (void)st;
    rrr_model_t m = rrr_model_paper;
    rrr_model_derive(&m);
    const real_t *a = &rrr_model_paper.d.inv_l2[0], *b = &m.d.inv_l2[0];
    const int n = (int)(sizeof m.d / sizeof m.d.inv_l2[0]);
    assert_int_equal(n, 6 * 3); /* six constants per leg */
    for (int k = 0; k < n; k++)
        assert_near(a[k], b[k], TOL3(1e-15, 1e-6, 4e-5) * fmax(1.0, fabs(rr_to_double(b[k]))));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_derived),
    };
    return cmocka_run_group_tests_name("model", tests, NULL, NULL);
}
