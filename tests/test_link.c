/* link: CRC, COBS, frames, the byte receiver and its loss counting, payloads. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "link.h"

static void test_crc_check_value(void **st)
{
    (void)st;
    assert_int_equal(link_crc16((const uint8_t *)"123456789", 9), 0x29B1);
}

static void test_cobs_round_trip(void **st)
{
    (void)st;
    test_rng_t r;
    test_rng_seed(&r, 2);
    uint8_t in[700], enc[720], dec[720];
    for (int trial = 0; trial < 2000; trial++) {
        size_t n = (size_t)test_rng_uniform(&r, 0, 600);
        int zeros = trial % 3;
        for (size_t i = 0; i < n; i++)
            in[i] = zeros == 0 ? 0 : zeros == 1 ? (uint8_t)(1 + (int)test_rng_uniform(&r, 0, 255)) : (uint8_t)test_rng_uniform(&r, 0, 3);
        size_t m = link_cobs_encode(in, n, enc, sizeof enc);
        assert_true(m > 0 && m <= n + n / 254 + 2);
        assert_int_equal(enc[m - 1], 0);
        for (size_t i = 0; i + 1 < m; i++)
            assert_int_not_equal(enc[i], 0);
        int d = link_cobs_decode(enc, m - 1, dec, sizeof dec);
        assert_int_equal(d, (int)n);
        assert_memory_equal(in, dec, n);
    }
    assert_int_equal(link_cobs_encode(in, 300, enc, 100), 0); /* too small: refused */
}

static void test_frames_and_corruption(void **st)
{
    (void)st;
    uint8_t pay[LINK_MAX_PAYLOAD], wire[LINK_MAX_WIRE], got[LINK_MAX_PAYLOAD];
    for (size_t i = 0; i < 40; i++)
        pay[i] = (uint8_t)(i * 7);
    size_t n = link_pack(LINK_JOINTS, 513, pay, 40, wire, sizeof wire);
    assert_true(n > 46);
    uint8_t type;
    uint16_t seq;
    size_t len;
    assert_int_equal(link_unpack(wire, n - 1, &type, &seq, got, &len), RRR_OK);
    assert_int_equal(type, LINK_JOINTS);
    assert_int_equal(seq, 513);
    assert_int_equal(len, 40);
    assert_memory_equal(got, pay, 40);
    /* every single-bit flip is caught */
    for (size_t byte = 0; byte + 1 < n; byte++)
        for (int bit = 0; bit < 8; bit++) {
            uint8_t w2[LINK_MAX_WIRE];
            memcpy(w2, wire, n);
            w2[byte] ^= (uint8_t)(1u << bit);
            assert_int_not_equal(link_unpack(w2, n - 1, &type, &seq, got, &len), RRR_OK);
        }
    assert_int_not_equal(link_unpack(wire, 3, &type, &seq, got, &len), RRR_OK); /* truncated */
    assert_int_equal(link_pack(1, 0, pay, LINK_MAX_PAYLOAD + 1, wire, sizeof wire), 0);
}

static void test_receiver_counts(void **st)
{
    (void)st;
    link_rx_t rx;
    link_rx_init(&rx);
    uint8_t wire[LINK_MAX_WIRE], pay[16] = {1, 2, 3}, got[LINK_MAX_PAYLOAD];
    const uint16_t seqs[] = {10, 11, 13, 12, 14, 14, 15}; /* one lost, one late, one repeated */
    int delivered = 0;
    for (unsigned k = 0; k < sizeof seqs / sizeof seqs[0]; k++) {
        size_t n = link_pack(LINK_VOLTAGES, seqs[k], pay, 3, wire, sizeof wire);
        if (k == 4)
            wire[2] ^= 0x40; /* corrupt the first copy of 14 */
        for (size_t i = 0; i < n; i++) {
            uint8_t type;
            uint16_t seq;
            size_t len;
            delivered += link_rx_byte(&rx, wire[i], &type, &seq, got, &len);
        }
    }
    assert_int_equal(delivered, 5);      /* 10 11 13 14 15 */
    assert_int_equal(rx.bad, 1);
    assert_int_equal(rx.lost, 1);        /* 12 was missing when 13 came */
    assert_int_equal(rx.out_of_order, 1); /* 12 came late */
    /* garbage, then a good frame: resynchronised at the next zero */
    for (int i = 0; i < 2000; i++) {
        uint8_t type;
        uint16_t seq;
        size_t len;
        link_rx_byte(&rx, (uint8_t)(1 + i % 200), &type, &seq, got, &len);
    }
    size_t n = link_pack(LINK_VOLTAGES, 16, pay, 3, wire, sizeof wire);
    int ok = 0;
    uint8_t type;
    uint16_t seq;
    size_t len;
    link_rx_byte(&rx, 0, &type, &seq, got, &len);
    for (size_t i = 0; i < n; i++)
        ok += link_rx_byte(&rx, wire[i], &type, &seq, got, &len);
    assert_int_equal(ok, 1);
}

static void test_payloads(void **st)
{
    (void)st;
    uint8_t buf[LINK_MAX_PAYLOAD];
    link_joints_t j = {77, {-5, 123456789, -2147483647 - 1}}, j2;
    assert_int_equal(link_get_joints(buf, link_put_joints(&j, buf), &j2), RRR_OK);
    assert_memory_equal(&j, &j2, sizeof j);
    assert_int_equal(link_get_joints(buf, 15, &j2), RRR_E_ARG);
    link_voltages_t v = {9, {1.5, -47.25, 0.1}, 1}, v2;
    assert_int_equal(link_get_voltages(buf, link_put_voltages(&v, buf), &v2), RRR_OK);
    assert_true(v2.u[1] == -47.25 && v2.u[2] == 0.1 && v2.enabled == 1 && v2.tick == 9);
    v.u[0] = NAN;
    assert_int_equal(link_get_voltages(buf, link_put_voltages(&v, buf), &v2), RRR_E_NONFINITE);
    rrr_telemetry_frame_t f, g;
    memset(&f, 0, sizeof f);
    f.seq = 5;
    f.tick = 6;
    f.mode = 2;
    f.counts[2] = -9;
    f.yhat[5] = RR(0.25);
    f.u[2] = RR(-3.5);
    f.compute_ns = 1234;
    size_t n = link_put_telemetry(&f, buf);
    assert_true(n <= LINK_MAX_PAYLOAD);
    memset(&g, 0xAB, sizeof g);
    assert_int_equal(link_get_telemetry(buf, n, &g), RRR_OK);
    assert_true(g.seq == 5 && g.tick == 6 && g.mode == 2 && g.counts[2] == -9 && g.compute_ns == 1234);
    assert_true(g.yhat[5] == RR(0.25) && g.u[2] == RR(-3.5));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_value),  cmocka_unit_test(test_cobs_round_trip),
        cmocka_unit_test(test_frames_and_corruption), cmocka_unit_test(test_receiver_counts),
        cmocka_unit_test(test_payloads),
    };
    return cmocka_run_group_tests_name("link", tests, NULL, NULL);
}
