/* host/lcm_io: the well-formedness check in front of lcm-gen's decoder, the key file
 * rules, the non-blocking ring on memq:// (push, publish, drop counting), and the command
 * intake: stops first and never lost, drops counted, the counter window. */
#include <sodium.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "support.h"
#include "lcm_io.h"

static int encode(const char *scenario, uint8_t *buf, int cap)
{
    rrr_command_t m;
    memset(&m, 0, sizeof m);
    m.type = RRR_COMMAND_T_SETPOINT;
    m.pose[0] = 0.4;
    m.scenario = (char *)scenario;
    return rrr_command_t_encode(buf, 0, cap, &m);
}

static void test_wellformed(void **st)
{
    (void)st;
    uint8_t buf[512];
    int n = encode("pid", buf, sizeof buf);
    assert_true(n > 0);
    assert_true(rrr_lcm_command_wellformed(buf, (size_t)n)); /* the layout matches lcm-gen's */
    rrr_command_t m;
    assert_true(rrr_command_t_decode(buf, 0, n, &m) >= 0);
    rrr_command_t_decode_cleanup(&m);
    n = encode("", buf, sizeof buf);
    assert_true(rrr_lcm_command_wellformed(buf, (size_t)n));
    assert_false(rrr_lcm_command_wellformed(buf, (size_t)n - 1)); /* truncated */
    uint8_t longer[600];
    memcpy(longer, buf, (size_t)n);
    longer[n] = 0;
    assert_false(rrr_lcm_command_wellformed(longer, (size_t)n + 1)); /* trailing bytes */
    const size_t at = (size_t)n - 5; /* the string's length field */
    buf[at] = 0x80;                  /* negative length */
    assert_false(rrr_lcm_command_wellformed(buf, (size_t)n));
    buf[at] = 0;
    buf[n - 1] = 'x'; /* no NUL at the end */
    assert_false(rrr_lcm_command_wellformed(buf, (size_t)n));
    assert_false(rrr_lcm_command_wellformed(buf, 3));
}

static void test_key_files(void **st)
{
    (void)st;
    char path[] = "/tmp/rrr-key-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    uint8_t k[40];
    for (int i = 0; i < 40; i++)
        k[i] = (uint8_t)i;
    assert_int_equal(write(fd, k, sizeof k), (ssize_t)sizeof k);
    close(fd);
    uint8_t key[256];
    char err[200];
    chmod(path, 0600);
    assert_int_equal(rrr_lcm_load_key(path, key, sizeof key, err, sizeof err), 40);
    assert_memory_equal(key, k, 40);
    chmod(path, 0640);
    assert_int_equal(rrr_lcm_load_key(path, key, sizeof key, err, sizeof err), -1);
    assert_non_null(strstr(err, "readable by others"));
    chmod(path, 0600);
    truncate(path, 16);
    assert_int_equal(rrr_lcm_load_key(path, key, sizeof key, err, sizeof err), -1);
    unlink(path);
    assert_int_equal(rrr_lcm_load_key(path, key, sizeof key, err, sizeof err), -1);
}

static void test_ring_counts_drops(void **st)
{
    (void)st;
    char err[200];
    rrr_lcm_t *l = rrr_lcm_open("memq://", 4, err, sizeof err);
    assert_non_null(l);
    rrr_telemetry_frame_t f;
    memset(&f, 0, sizeof f);
    int refused = 0;
    for (int k = 0; k < 1000; k++) { /* faster than the I/O thread can drain a ring of 4 */
        f.seq = (uint32_t)k;
        refused += rrr_lcm_push_telemetry(l, &f, k, NULL, NULL) != 0;
    }
    rrr_lcm_stats_t s;
    rrr_lcm_close(l, &s);
    print_message("ring of 4: pushed %llu, dropped %llu, published %llu\n", (unsigned long long)s.pushed,
                  (unsigned long long)s.dropped, (unsigned long long)s.published);
    assert_int_equal(s.pushed + s.dropped, 1000);
    assert_int_equal(s.dropped, (unsigned long long)refused);
    assert_int_equal(s.published, s.pushed); /* everything queued went out before close returned */
    assert_null(rrr_lcm_open("memq://", 3, err, sizeof err)); /* not a power of two */
}

static int encode_type(int type, int32_t seq, uint8_t *buf, int cap)
{
    rrr_command_t m;
    memset(&m, 0, sizeof m);
    m.type = (int8_t)type;
    m.seq = seq;
    m.scenario = (char *)"";
    return rrr_command_t_encode(buf, 0, cap, &m);
}

/* A signed envelope as rrr-cmd makes it: fingerprint, counter, len, payload, HMAC tag. */
static size_t sign(const uint8_t *key, size_t klen, int64_t counter, const uint8_t *payload, int n, uint8_t *out)
{
    memset(out, 0, 8); /* the fingerprint is not checked by the receiver */
    for (int k = 0; k < 8; k++)
        out[8 + k] = (uint8_t)((uint64_t)counter >> (56 - 8 * k));
    out[16] = (uint8_t)(n >> 24), out[17] = (uint8_t)(n >> 16), out[18] = (uint8_t)(n >> 8), out[19] = (uint8_t)n;
    memcpy(out + 20, payload, (size_t)n);
    crypto_auth_hmacsha256_state st;
    crypto_auth_hmacsha256_init(&st, key, klen);
    crypto_auth_hmacsha256_update(&st, (const uint8_t *)"rrr-cmd-v1", 10);
    crypto_auth_hmacsha256_update(&st, out + 8, 8);
    crypto_auth_hmacsha256_update(&st, payload, (size_t)n);
    crypto_auth_hmacsha256_final(&st, out + 20 + n);
    return (size_t)(20 + n + 32);
}

static int pop_type(rrr_lcm_t *l, int32_t *seq, rrr_auth_t *auth)
{
    rrr_command_t m;
    char scen[64];
    if (!rrr_lcm_pop_command(l, &m, scen, sizeof scen, auth))
        return 0;
    if (seq)
        *seq = m.seq;
    return m.type;
}

/* A flood of junk and of valid commands between two ticks: the stops are popped first, none is
 * lost (beyond their own ring they are coalesced into the strongest), and every ordinary
 * command that found the queue full is counted. */
static void test_stops_first_never_lost(void **st)
{
    (void)st;
    char err[200];
    rrr_lcm_t *l = rrr_lcm_open("memq://", 16, err, sizeof err);
    assert_non_null(l);
    uint8_t buf[512], junk[40];
    memset(junk, 0xa5, sizeof junk);
    for (int k = 0; k < 1000; k++)
        rrr_lcm_receive(l, RRR_CH_COMMAND, junk, sizeof junk);
    for (int k = 0; k < 200; k++) {
        int n = encode_type(RRR_COMMAND_T_ARM, k, buf, sizeof buf);
        rrr_lcm_receive(l, RRR_CH_COMMAND, buf, (size_t)n);
    }
    for (int k = 0; k < 40; k++) { /* 40 stops: 16 fit their ring; one ESTOP among the rest */
        int n = encode_type(k == 30 ? RRR_COMMAND_T_ESTOP : RRR_COMMAND_T_STOP, 1000 + k, buf, sizeof buf);
        rrr_lcm_receive(l, RRR_CH_COMMAND, buf, (size_t)n);
    }
    rrr_lcm_stats_t s;
    rrr_lcm_stats(l, &s);
    assert_int_equal(s.commands_received, 1240);
    assert_int_equal(s.commands_dropped, 1000 + 200 - 64);
    assert_int_equal(s.stops_coalesced, 40 - 16);
    int32_t seq;
    rrr_auth_t auth;
    for (int k = 0; k < 16; k++) {
        assert_int_equal(pop_type(l, &seq, &auth), RRR_COMMAND_T_STOP);
        assert_int_equal(seq, 1000 + k);
    }
    assert_int_equal(pop_type(l, &seq, &auth), RRR_COMMAND_T_ESTOP); /* the strongest of the 24 */
    assert_int_equal(seq, -1);
    for (int k = 0; k < 64; k++) /* then the queue, in arrival order: the junk that fitted */
        assert_int_equal(pop_type(l, NULL, NULL), RRR_LCM_MALFORMED);
    assert_int_equal(pop_type(l, NULL, NULL), 0);
    /* a stop after the flood is still the first thing the next tick sees */
    for (int k = 0; k < 100; k++)
        rrr_lcm_receive(l, RRR_CH_COMMAND, junk, sizeof junk);
    int n = encode_type(RRR_COMMAND_T_DISARM, 7, buf, sizeof buf);
    rrr_lcm_receive(l, RRR_CH_COMMAND, buf, (size_t)n);
    assert_int_equal(pop_type(l, &seq, NULL), RRR_COMMAND_T_DISARM);
    assert_int_equal(seq, 7);
    rrr_lcm_close(l, NULL);
}

/* The counter window: one message from the future is refused without moving the window, a stop
 * with a wrong key or an old counter is still delivered as a stop (the receiver obeys it). */
static void test_counter_window_and_signed_stops(void **st)
{
    (void)st;
    char err[200];
    rrr_lcm_t *l = rrr_lcm_open("memq://", 16, err, sizeof err);
    assert_non_null(l);
    uint8_t key[32], wrong[32], buf[512], env[600];
    memset(key, 1, sizeof key);
    memset(wrong, 2, sizeof wrong);
    const int64_t now = rrr_lcm_wall_us();
    rrr_lcm_set_key(l, key, sizeof key, now - 5000000);
    rrr_auth_t auth;
    int n = encode_type(RRR_COMMAND_T_ARM, 1, buf, sizeof buf);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(key, 32, now + 3600000000LL, buf, n, env)); /* an hour on */
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ARM);
    assert_int_equal(auth, RRR_AUTH_AHEAD);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(key, 32, now + 1000, buf, n, env)); /* correct clock */
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ARM);
    assert_int_equal(auth, RRR_AUTH_OK);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(key, 32, now + 1000, buf, n, env)); /* the same again */
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ARM);
    assert_int_equal(auth, RRR_AUTH_REPLAYED);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(key, 32, now + RRR_LCM_COUNTER_AHEAD_US - 1000000, buf, n, env));
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ARM);
    assert_int_equal(auth, RRR_AUTH_OK); /* inside the window's far edge */
    n = encode_type(RRR_COMMAND_T_ESTOP, 2, buf, sizeof buf);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(wrong, 32, now + 2000, buf, n, env));
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ESTOP);
    assert_int_equal(auth, RRR_AUTH_BAD_TAG);
    rrr_lcm_receive(l, RRR_CH_COMMAND_SIGNED, env, sign(key, 32, now - 60000000LL, buf, n, env)); /* a minute old */
    assert_int_equal(pop_type(l, NULL, &auth), RRR_COMMAND_T_ESTOP);
    assert_int_equal(auth, RRR_AUTH_REPLAYED);
    rrr_lcm_close(l, NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wellformed),
        cmocka_unit_test(test_key_files),
        cmocka_unit_test(test_ring_counts_drops),
        cmocka_unit_test(test_stops_first_never_lost),
        cmocka_unit_test(test_counter_window_and_signed_stops),
    };
    return cmocka_run_group_tests_name("lcm_io", tests, NULL, NULL);
}
