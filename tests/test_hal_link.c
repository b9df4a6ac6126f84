/* hal_link: the HAL over a serial byte stream, against an in-memory port. Lockstep on JOINTS
 * frames, counts to radians, VOLTAGES answers (enabled or off), the tick source's silence, a
 * tick that skips ahead, stale and corrupted frames, commands queued to the next boundary and
 * answered, a write that fails, telemetry decimation. */
#include <math.h>
#include <string.h>
#include "support.h"
#include "io/hal_link.h"

typedef struct {
    uint8_t in[8192]; /* bytes the board will read */
    size_t n_in, at_in;
    uint8_t out[8192]; /* bytes the board wrote */
    size_t n_out;
    int fail_write, fail_read;
    uint64_t now; /* advances on every read (the port's clock) */
} mem_t;

static int m_write(void *c, const uint8_t *p, size_t n)
{
    mem_t *m = c;
    if (m->fail_write || m->n_out + n > sizeof m->out)
        return -1;
    memcpy(m->out + m->n_out, p, n);
    m->n_out += n;
    return 0;
}
static int m_read(void *c, uint8_t *p, size_t cap)
{
    mem_t *m = c;
    m->now += 1000000; /* 1 ms per read */
    if (m->fail_read)
        return -1;
    size_t k = m->n_in - m->at_in;
    if (k > cap)
        k = cap;
    memcpy(p, m->in + m->at_in, k);
    m->at_in += k;
    return (int)k;
}
static uint64_t m_time(void *c) { return ((mem_t *)c)->now; }

static uint16_t bench_seq;
static void feed(mem_t *m, uint8_t type, const uint8_t *pay, size_t len)
{
    uint8_t wire[LINK_MAX_WIRE];
    const size_t n = link_pack(type, bench_seq++, pay, len, wire, sizeof wire);
    assert_true(n > 0 && m->n_in + n <= sizeof m->in);
    memcpy(m->in + m->n_in, wire, n);
    m->n_in += n;
}
static void feed_joints(mem_t *m, uint32_t tick, int32_t c0, int32_t c1, int32_t c2)
{
    uint8_t pay[LINK_MAX_PAYLOAD];
    link_joints_t j = {tick, {c0, c1, c2}, {0, 0, 0}, {0u, 0u, 0u}, 0u}; /* no index */
    feed(m, LINK_JOINTS, pay, link_put_joints(&j, pay));
}

/* The frames the board wrote, decoded in order: their types and, for VOLTAGES and ACK, the last. */
typedef struct {
    int n, types[64];
    link_voltages_t v;
    link_ack_t ack;
} sent_t;
static void sent(const mem_t *m, sent_t *s)
{
    memset(s, 0, sizeof *s);
    link_rx_t rx;
    link_rx_init(&rx);
    uint8_t type, pay[LINK_MAX_PAYLOAD];
    uint16_t seq;
    size_t len;
    for (size_t i = 0; i < m->n_out; i++)
        if (link_rx_byte(&rx, m->out[i], &type, &seq, pay, &len)) {
            if (s->n < 64)
                s->types[s->n] = type;
            s->n++;
            if (type == LINK_VOLTAGES)
                assert_int_equal(link_get_voltages(pay, len, &s->v), RRR_OK);
            if (type == LINK_ACK)
                assert_int_equal(link_get_ack(pay, len, &s->ack), RRR_OK);
        }
}

static mem_t M;
static hal_link_t H;

static rrr_hal_t setup(uint32_t telemetry_every)
{
    memset(&M, 0, sizeof M);
    bench_seq = 0;
    link_port_t port = {&M, m_write, m_read, m_time};
    hal_link_config_t cfg = {100000, {10, -20, 0}, 50000000ull, telemetry_every}; /* 50 ms of silence */
    assert_int_equal(hal_link_init(&H, &cfg, &port), RRR_OK);
    return hal_link_bind(&H);
}

/* A resolution the HAL divides by is refused; counts at the ends of int32 read as angles (their
 * difference from home overflowed an int before: make prove found it). */
static void test_config_and_extreme_counts(void **st)
{
    (void)st;
    link_port_t port = {&M, m_write, m_read, m_time};
    for (int32_t bad = -1; bad <= 0; bad++) {
        hal_link_config_t cfg = {bad, {0, 0, 0}, 50000000ull, 0u};
        assert_int_equal(hal_link_init(&H, &cfg, &port), RRR_E_CONFIG);
    }
    memset(&M, 0, sizeof M);
    bench_seq = 0;
    hal_link_config_t cfg = {1 << 30, {INT32_MAX, INT32_MIN, 0}, 50000000ull, 0u};
    assert_int_equal(hal_link_init(&H, &cfg, &port), RRR_OK);
    rrr_hal_t hal = hal_link_bind(&H);
    feed_joints(&M, 0, INT32_MIN, INT32_MAX, INT32_MIN);
    assert_int_equal(hal.wait_tick(hal.ctx), 0);
    hal_joints_t j;
    assert_int_equal(hal.read_joints(hal.ctx, &j), 0);
    const double rpc = 2 * M_PI / (1 << 30);
    const double want[3] = {(-4294967295.0 + 0.5) * rpc, (4294967295.0 + 0.5) * rpc, (-2147483648.0 + 0.5) * rpc};
    for (int i = 0; i < 3; i++)
        assert_near(j.theta[i], want[i], TOL3(1e-9, 1e-5, STEPS(1)));
}

static void test_lockstep_and_counts(void **st)
{
    (void)st;
    rrr_hal_t hal = setup(0);
    hal_joints_t j;
    assert_true(hal.read_joints(hal.ctx, &j) < 0); /* no reading before the first frame */
    hal.disable_outputs(hal.ctx);                  /* and no VOLTAGES frame for no tick */
    assert_int_equal(M.n_out, 0);
    feed_joints(&M, 0, 10 + 25000, -20, 0 - 50000); /* a quarter turn, zero, minus half a turn */
    assert_int_equal(hal.wait_tick(hal.ctx), 0);
    assert_int_equal(hal.read_joints(hal.ctx, &j), 0);
    const double rpc = 2 * M_PI / 100000;
    assert_near(j.theta[0], (25000 + 0.5) * rpc, TOL3(1e-12, 1e-6, STEPS(1)));
    assert_near(j.theta[1], 0.5 * rpc, TOL3(1e-12, 1e-6, STEPS(1)));
    assert_near(j.theta[2], (-50000 + 0.5) * rpc, TOL3(1e-12, 1e-6, STEPS(1)));
    assert_int_equal(j.has_velocity, 0);
    assert_int_equal(j.counts[0], 25010);
    const real_t u[3] = {RR(1.5), RR(-2.25), RR(0.0)};
    assert_int_equal(hal.write_voltages(hal.ctx, u), 0);
    sent_t s;
    sent(&M, &s);
    assert_int_equal(s.n, 1);
    assert_int_equal(s.types[0], LINK_VOLTAGES);
    assert_true(s.v.tick == 0 && s.v.enabled == 1 && s.v.u[0] == 1.5 && s.v.u[1] == -2.25);
    hal.disable_outputs(hal.ctx); /* outputs off: a VOLTAGES frame with enabled 0 and zeros */
    sent(&M, &s);
    assert_int_equal(s.n, 2);
    assert_true(s.v.enabled == 0 && s.v.u[0] == 0.0 && s.v.u[1] == 0.0);
    const real_t bad[3] = {RR(1.0), RR(1.0), RR(1.0)};
    real_t nan3[3];
    memcpy(nan3, bad, sizeof nan3);
#if !defined(RRR_REAL_FIXED)
    nan3[1] = (real_t)NAN;
    assert_true(hal.write_voltages(hal.ctx, nan3) < 0); /* a NaN is never sent */
#endif
}

/* The index capture travels in the JOINTS frame (link version 3) into hal.h's fields as the
 * bench latched it; a frame without an index says so, and a bad has_index is not a tick. */
static void test_index_capture(void **st)
{
    (void)st;
    rrr_hal_t hal = setup(0);
    uint8_t pay[LINK_MAX_PAYLOAD];
    link_joints_t jf = {0, {100, -200, 300}, {40, -2147483647 - 1, 299}, {1u, 0xFFFFFFFFu, 7u}, 1u};
    feed(&M, LINK_JOINTS, pay, link_put_joints(&jf, pay));
    assert_int_equal(hal.wait_tick(hal.ctx), 0);
    hal_joints_t j;
    memset(&j, 0x5A, sizeof j);
    assert_int_equal(hal.read_joints(hal.ctx, &j), 0);
    assert_int_equal(j.has_index, 1);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(j.counts[i], jf.counts[i]);
        assert_int_equal(j.index_count[i], jf.index_count[i]);
        assert_int_equal(j.index_edges[i], jf.index_edges[i]);
    }
    jf.tick = 1;
    const size_t n = link_put_joints(&jf, pay);
    pay[n - 1] = 2; /* has_index 2: refused, counted, no tick */
    feed(&M, LINK_JOINTS, pay, n);
    const link_joints_t none = {2, {1, 2, 3}, {0, 0, 0}, {0u, 0u, 0u}, 0u};
    feed(&M, LINK_JOINTS, pay, link_put_joints(&none, pay));
    assert_int_equal(hal.wait_tick(hal.ctx), 1); /* tick 1 never arrived whole */
    assert_int_equal(H.rx.bad, 1);
    assert_int_equal(hal.read_joints(hal.ctx, &j), 0);
    assert_int_equal(j.has_index, 0);
    assert_int_equal(j.counts[2], 3);
}

static void test_silence_skips_and_stale_frames(void **st)
{
    (void)st;
    rrr_hal_t hal = setup(0);
    feed_joints(&M, 5, 0, 0, 0);
    assert_int_equal(hal.wait_tick(hal.ctx), 0); /* the first frame sets the tick */
    feed_joints(&M, 5, 0, 0, 0);                 /* a repeat: stale, skipped */
    feed_joints(&M, 9, 0, 0, 0);                 /* 6, 7, 8 missed */
    assert_int_equal(hal.wait_tick(hal.ctx), 3);
    assert_int_equal(H.rx.out_of_order, 1);
    assert_int_equal(hal.wait_tick(hal.ctx), -1); /* nothing more: 50 ms of silence fails */
    assert_int_equal(H.timeouts, 1);
    /* a corrupted frame is counted and skipped; the next whole one is the tick */
    const size_t before = M.n_in;
    feed_joints(&M, 10, 1, 2, 3);
    M.in[before + 5] ^= 0x40;
    feed_joints(&M, 11, 4, 5, 6);
    assert_int_equal(hal.wait_tick(hal.ctx), 1); /* 10 never arrived whole */
    assert_int_equal(H.rx.bad, 1);
    hal_joints_t j;
    assert_int_equal(hal.read_joints(hal.ctx, &j), 0);
    assert_int_equal(j.counts[2], 6);
    M.fail_read = 1; /* the port fails: the tick source fails */
    assert_int_equal(hal.wait_tick(hal.ctx), -1);
}

static rrr_err_t applied[8];
static int napplied;
static rrr_err_t apply(void *rt, const rrr_cmd_t *c)
{
    (void)rt;
    applied[napplied] = c->type == RRR_CMD_ARM ? RRR_OK : RRR_E_STATE;
    return applied[napplied++];
}

static void test_commands_and_acks(void **st)
{
    (void)st;
    rrr_hal_t hal = setup(0);
    uint8_t pay[LINK_MAX_PAYLOAD];
    rrr_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RRR_CMD_ARM;
    feed(&M, LINK_COMMAND, pay, link_put_command(&c, pay)); /* bench seq 0 */
    c.type = RRR_CMD_STOP;
    feed(&M, LINK_COMMAND, pay, link_put_command(&c, pay)); /* 1 */
    uint8_t junk[5] = {99, 0, 0, 0, 0};
    feed(&M, LINK_COMMAND, junk, sizeof junk); /* 2: does not decode: RRR_E_ARG at once */
    for (int k = 0; k < 5; k++) {              /* 3..7: more than the queue holds */
        c.type = RRR_CMD_HEARTBEAT;
        feed(&M, LINK_COMMAND, pay, link_put_command(&c, pay));
    }
    feed_joints(&M, 0, 0, 0, 0);
    assert_int_equal(hal.wait_tick(hal.ctx), 0);
    assert_int_equal(H.ncmd, 4);
    assert_int_equal(H.cmd_dropped, 3);
    sent_t s;
    sent(&M, &s);
    assert_int_equal(s.n, 1); /* the undecodable one, answered at once */
    assert_true(s.ack.cmd_seq == 2 && s.ack.result == RRR_E_ARG);
    napplied = 0;
    hal_link_commands(&H, NULL, apply);
    assert_int_equal(napplied, 4);
    assert_int_equal(H.ncmd, 0);
    sent(&M, &s);
    assert_int_equal(s.n, 5); /* one ACK per applied command, in order */
    assert_int_equal(s.types[1], LINK_ACK);
    assert_true(s.ack.cmd_seq == 4 && s.ack.result == RRR_E_STATE); /* the last: a heartbeat (seq 4) */
}

static void test_send_errors_and_telemetry(void **st)
{
    (void)st;
    rrr_hal_t hal = setup(3);
    feed_joints(&M, 0, 0, 0, 0);
    assert_int_equal(hal.wait_tick(hal.ctx), 0);
    rrr_telemetry_frame_t f;
    memset(&f, 0, sizeof f);
    for (int k = 0; k < 7; k++)
        hal.telemetry(hal.ctx, &f); /* every third: frames 0, 3, 6 */
    sent_t s;
    sent(&M, &s);
    assert_int_equal(s.n, 3);
    assert_int_equal(s.types[0], LINK_TELEMETRY);
    M.fail_write = 1; /* the port fails: the sink failed, and it is counted */
    const real_t u[3] = {RR(1.0), RR(1.0), RR(1.0)};
    assert_true(hal.write_voltages(hal.ctx, u) < 0);
    assert_int_equal(H.send_errors, 1);
    hal.disable_outputs(hal.ctx); /* cannot fail, even when the port does */
    assert_int_equal(H.send_errors, 2);
    assert_true(hal.time_ns(hal.ctx) == M.now);
    hal.watchdog_kick(hal.ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lockstep_and_counts), cmocka_unit_test(test_config_and_extreme_counts),
        cmocka_unit_test(test_index_capture),       cmocka_unit_test(test_silence_skips_and_stale_frames),
        cmocka_unit_test(test_commands_and_acks),   cmocka_unit_test(test_send_errors_and_telemetry),
    };
    return cmocka_run_group_tests_name("hal_link", tests, NULL, NULL);
}
