/* test_safety.c - the supervisor's mode machine and latched fault (firmware/runtime/safety.c),
 * transition by transition. */
#include "support.h"
#include "runtime/safety.h"

/* The mode machine (firmware/runtime/safety.h), transition by transition. */
static void test_mode_machine(void **st)
{
    (void)st;
    rrr_safety_t s;
    rrr_safety_init(&s);
    assert_int_equal(s.mode, RRR_MODE_BOOT);
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);   /* no estimate yet */
    assert_int_equal(rrr_safety_start(&s), RRR_E_STATE);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_BOOT);
    rrr_safety_booted(&s);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_false(rrr_safety_driving(&s));
    assert_int_equal(rrr_safety_start(&s), RRR_E_STATE);  /* a motion needs arming first */
    assert_int_equal(rrr_safety_arm(&s), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_ARMED);
    assert_true(rrr_safety_driving(&s));
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    assert_int_equal(rrr_safety_start(&s), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_RUNNING);
    assert_int_equal(rrr_safety_start(&s), RRR_OK);       /* a new motion while running */
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    /* a fault latches; the first cause wins; clear needs the cause gone */
    rrr_safety_arm(&s);
    rrr_safety_trip(&s, RRR_E_ENCODER, RR(3.0), 17);
    rrr_safety_trip(&s, RRR_E_SPEED, RR(9.0), 18);
    assert_int_equal(s.mode, RRR_MODE_FAULT);
    assert_int_equal(s.fault, RRR_E_ENCODER);
    assert_int_equal(s.fault_tick, 17);
    assert_int_equal(s.faults, 2);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_FAULT);             /* stop does not clear */
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    assert_int_equal(rrr_safety_clear(&s, 0), RRR_E_STATE);
    assert_int_equal(rrr_safety_clear(&s, 1), RRR_OK);
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_int_equal(s.fault, RRR_OK);
    /* the emergency stop: from any mode, latched, a fault does not replace it */
    rrr_safety_arm(&s);
    rrr_safety_start(&s);
    rrr_safety_estop(&s);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_false(rrr_safety_driving(&s));
    rrr_safety_trip(&s, RRR_E_HAL, RR(0.0), 20);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_int_equal(rrr_safety_arm(&s), RRR_E_STATE);
    rrr_safety_stop(&s);
    assert_int_equal(s.mode, RRR_MODE_ESTOP);
    assert_int_equal(rrr_safety_clear(&s, 0), RRR_OK);    /* released by an explicit clear */
    assert_int_equal(s.mode, RRR_MODE_IDLE);
    assert_int_equal(rrr_safety_clear(&s, 1), RRR_E_STATE); /* nothing to clear */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mode_machine),
    };
    return cmocka_run_group_tests_name("safety", tests, NULL, NULL);
}
