/* host/lcm_io: the well-formedness check in front of lcm-gen's decoder, the key file
 * rules, and the non-blocking ring on memq:// (push, publish, drop counting). */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wellformed),
        cmocka_unit_test(test_key_files),
        cmocka_unit_test(test_ring_counts_drops),
    };
    return cmocka_run_group_tests_name("lcm_io", tests, NULL, NULL);
}
