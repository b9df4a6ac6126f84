/* test_runtime_config.c - the runtime's configuration (firmware/runtime/runtime_config.c):
 * every bad field is refused at init with its code, and the edges of the ranges pass; the
 * wiring's signs too (firmware/runtime/wiring.h). */
#include <math.h>
#include <string.h>
#include "runtime_mock.h"

static void test_config_refused(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    /* each bad field is refused with its code */
    mock_config(&c); c.tick_hz = RR(499.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.tick_hz = RRR_TICK_HZ_MAX + RR(1.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.tick_hz = rr_from_double(NAN);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_NONFINITE);
    mock_config(&c); c.pd.Kp[1] = RR(-1.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.pd.Kd[2] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.law = RRR_LAW_PID; c.pid.Kp[0] = RR(10.0); c.pid.Ki[0] = RR(2501.0); /* violates (17) */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.law = RRR_LAW_PID; c.pid.Ki[0] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.K[3] = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.K[0] = RR(2500.0); /* K h = 2.5: Euler unstable */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_GAINS);
    mock_config(&c); c.est.method = (rrr_est_method_t)7;
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.sense.bandwidth = RR(600.0); /* wb h > 0.5 */
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c); c.u_max = RR(0.0);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
    mock_config(&c);
    rrr_hal_t broken = h;
    broken.read_joints = NULL;
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &broken), RRR_E_ARG);
    assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    for (int r = 0; r < 2; r++) {
        rrr_config_t ok;
        mock_config(&ok);
        ok.tick_hz = r ? RRR_TICK_HZ_MAX : RR(500.0);
        ok.sense.bandwidth = RR(200.0);
        assert_int_equal(rrr_config_check(&ok), RRR_OK);
    }
}

/* The wiring's signs (wiring.h): +1 or -1 on each joint, anything else refused, the motor's and
 * the encoder's alike, at the check and at init; every mix of +1 and -1 passes. */
static void test_wiring_signs(void **st)
{
    (void)st;
    mock_t m;
    real_t y[6];
    rrr_hal_t h = at_start(&m, y);
    rrr_config_t c;
    mock_config(&c);
    for (int i = 0; i < 3; i++) /* the default: the normal way */
        assert_true(c.wiring.motor_sign[i] == 1 && c.wiring.encoder_sign[i] == 1);
    static const int8_t bad[] = {0, 2, -2, 127, -128};
    for (int i = 0; i < 3; i++)
        for (int enc = 0; enc < 2; enc++)
            for (unsigned b = 0; b < sizeof bad; b++) {
                mock_config(&c);
                int8_t *sign = enc ? &c.wiring.encoder_sign[i] : &c.wiring.motor_sign[i];
                *sign = bad[b];
                assert_int_equal(rrr_wiring_check(&c.wiring), RRR_E_CONFIG);
                assert_int_equal(rrr_config_check(&c), RRR_E_CONFIG);
                assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_E_CONFIG);
            }
    for (int mix = 0; mix < 64; mix++) {
        mock_config(&c);
        for (int i = 0; i < 3; i++) {
            c.wiring.motor_sign[i] = (int8_t)(mix >> i & 1 ? -1 : 1);
            c.wiring.encoder_sign[i] = (int8_t)(mix >> (3 + i) & 1 ? -1 : 1);
        }
        assert_int_equal(rrr_config_check(&c), RRR_OK);
        assert_int_equal(rrr_runtime_init(&RT, M, &c, &h), RRR_OK);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_refused),
        cmocka_unit_test(test_wiring_signs),
    };
    return cmocka_run_group_tests_name("runtime_config", tests, NULL, NULL);
}
