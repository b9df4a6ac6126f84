/* test_runtime_config.c - the runtime's configuration (firmware/runtime/runtime_config.c):
 * every bad field is refused at init with its code, and the edges of the ranges pass. */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_refused),
    };
    return cmocka_run_group_tests_name("runtime_config", tests, NULL, NULL);
}
