/* link: CRC, COBS, frames, the byte receiver and its loss counting, payloads. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "support.h"
#include "io/link.h"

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
            in[i] = zeros == 0   ? 0
                    : zeros == 1 ? (uint8_t)(1 + (int)test_rng_uniform(&r, 0, 255))
                                 : (uint8_t)test_rng_uniform(&r, 0, 3);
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
    assert_int_equal(delivered, 5); /* 10 11 13 14 15 */
    assert_int_equal(rx.bad, 1);
    assert_int_equal(rx.lost, 1);         /* 12 was missing when 13 came */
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
    link_joints_t j, j2;
    memset(&j, 0, sizeof j); /* the padding too: compared whole below */
    memset(&j2, 0, sizeof j2);
    j.tick = 77;
    j.counts[0] = -5, j.counts[1] = 123456789, j.counts[2] = -2147483647 - 1;
    j.index_count[0] = 2147483647, j.index_count[1] = -1, j.index_count[2] = 40000;
    j.index_edges[0] = 0u, j.index_edges[1] = 3u, j.index_edges[2] = 0xFFFFFFFFu;
    j.has_index = 1;
    const size_t nj = link_put_joints(&j, buf);
    assert_int_equal(nj, 41);
    assert_int_equal(link_get_joints(buf, nj, &j2), RRR_OK);
    assert_memory_equal(&j, &j2, sizeof j);
    assert_int_equal(link_get_joints(buf, 15, &j2), RRR_E_ARG);
    assert_int_equal(link_get_joints(buf, 16, &j2), RRR_E_ARG); /* version 2's length */
    assert_int_equal(link_get_joints(buf, nj - 1, &j2), RRR_E_ARG);
    buf[40] = 2; /* has_index is 0 or 1 */
    assert_int_equal(link_get_joints(buf, nj, &j2), RRR_E_ARG);
    buf[40] = 0;
    assert_int_equal(link_get_joints(buf, nj, &j2), RRR_OK);
    assert_int_equal(j2.has_index, 0);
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


/* The reals' bits on the wire: NaN and both infinities, in binary32 (commands, telemetry) and
 * binary64 (voltages), are refused or kept as what they are; -0, negatives and the largest
 * finite values read back as the encoder's (the decoders sort the bits before forming a float:
 * link.c getf, getd, for make prove). */
static void put_bits32(uint8_t *p, uint32_t u)
{
    for (int b = 0; b < 4; b++)
        p[b] = (uint8_t)(u >> (8 * b));
}

static void test_special_floats(void **st)
{
    (void)st;
    uint8_t buf[LINK_MAX_PAYLOAD];
    rrr_cmd_t c, c2;
    memset(&c, 0, sizeof c);
    c.type = RRR_CMD_SETPOINT;
    c.pose[0] = RR(-0.25);
    c.pose[1] = RR(0.5);
    c.move_time = RR(2.0);
    const size_t n = link_put_command(&c, buf);
    assert_int_equal(link_get_command(buf, n, &c2), RRR_OK);
    assert_true(c2.pose[0] == RR(-0.25) && c2.pose[1] == RR(0.5) && c2.move_time == RR(2.0));
    static const uint32_t special[] = {0x7F800000u, 0xFF800000u, 0x7FC00000u, 0xFFC00001u, 0x7F800001u};
    for (unsigned k = 0; k < sizeof special / sizeof special[0]; k++)
        for (int r = 0; r < 17; r++) { /* each real of the command */
            uint8_t b[LINK_MAX_PAYLOAD];
            memcpy(b, buf, n);
            put_bits32(b + 2 + 4 * r, special[k]);
            assert_int_equal(link_get_command(b, n, &c2), RRR_E_NONFINITE);
        }
    put_bits32(buf + 2, 0x80000000u); /* -0 */
    assert_int_equal(link_get_command(buf, n, &c2), RRR_OK);
    assert_true(c2.pose[0] == RR(0.0));
    /* binary64: each special value in each voltage is refused, -0 and the largest finite pass */
    link_voltages_t v = {3, {0.0, 0.0, 0.0}, 1}, v2;
    const size_t nv = link_put_voltages(&v, buf);
    static const uint64_t special64[] = {0x7FF0000000000000u, 0xFFF0000000000000u, 0x7FF8000000000000u,
                                         0xFFF0000000000001u};
    for (unsigned k = 0; k < sizeof special64 / sizeof special64[0]; k++)
        for (int i = 0; i < 3; i++) {
            uint8_t b[LINK_MAX_PAYLOAD];
            memcpy(b, buf, nv);
            put_bits32(b + 4 + 8 * i, (uint32_t)special64[k]);
            put_bits32(b + 8 + 8 * i, (uint32_t)(special64[k] >> 32));
            assert_int_equal(link_get_voltages(b, nv, &v2), RRR_E_NONFINITE);
        }
    v.u[0] = -0.0;
    v.u[1] = -1.7976931348623157e308;
    v.u[2] = -47.125;
    assert_int_equal(link_get_voltages(buf, link_put_voltages(&v, buf), &v2), RRR_OK);
    assert_true(v2.u[0] == 0.0 && signbit(v2.u[0]) && v2.u[1] == -1.7976931348623157e308 && v2.u[2] == -47.125);
    /* telemetry: a special real is what it is (NaN in fixed point, itself in floating point) */
    rrr_telemetry_frame_t f, g;
    memset(&f, 0, sizeof f);
    f.u[1] = RR(-3.5);
    const size_t nt = link_put_telemetry(&f, buf);
    assert_int_equal(link_get_telemetry(buf, nt, &g), RRR_OK);
    assert_true(g.u[1] == RR(-3.5));
    put_bits32(buf + 32, 0xFF800000u); /* t = -inf */
    assert_int_equal(link_get_telemetry(buf, nt, &g), RRR_OK);
    assert_false(rr_isfinite(g.t));
#if !defined(RRR_REAL_FIXED)
    assert_true(g.t < RR(0.0));
#endif
}

/* ---- firmware/io/LINK.md against the encoder: every documented field, at its offset ---- */
typedef struct {
    char name[32];
    double value;
} named_t;

static named_t vals[96];
static int nvals;

static void put_val(const char *name, int i, double v)
{
    if (i < 0)
        snprintf(vals[nvals].name, sizeof vals[nvals].name, "%s", name);
    else
        snprintf(vals[nvals].name, sizeof vals[nvals].name, "%s[%d]", name, i);
    vals[nvals++].value = v;
}

static int find_val(const char *name, double *v)
{
    for (int k = 0; k < nvals; k++)
        if (strcmp(vals[k].name, name) == 0) {
            *v = vals[k].value;
            return 1;
        }
    return 0;
}

static double read_field(const uint8_t *p, const char *type)
{
    uint64_t u = 0;
    const int size = strcmp(type, "u8") == 0 ? 1 : strcmp(type, "u16") == 0 ? 2 : strcmp(type, "f64") == 0 ? 8 : 4;
    for (int b = size - 1; b >= 0; b--)
        u = (u << 8) | p[b];
    if (strcmp(type, "f32") == 0) {
        float f;
        uint32_t w = (uint32_t)u;
        memcpy(&f, &w, 4);
        return f;
    }
    if (strcmp(type, "f64") == 0) {
        double d;
        memcpy(&d, &u, 8);
        return d;
    }
    if (strcmp(type, "i32") == 0)
        return (double)(int32_t)(uint32_t)u;
    return (double)u;
}

/* The table after "### <section>" in LINK.md against payload p of length n: every row's field
 * read at its offset equals the value the encoder was given; the rows cover the payload. */
static void check_doc(const char *doc, const char *section, const uint8_t *p, size_t n)
{
    const char *s = strstr(doc, section);
    if (!s)
        fail_msg("firmware/io/LINK.md has no section '%s'", section);
    const char *end = strstr(s + 1, "\n### ");
    size_t covered = 0;
    int rows = 0;
    for (const char *l = strchr(s, '\n'); l && (!end || l < end); l = strchr(l + 1, '\n')) {
        unsigned off, size;
        char type[8], name[32];
        if (sscanf(l + 1, "| %u | %u | %7s | %31s |", &off, &size, type, name) != 4)
            continue;
        double want = 0, got;
        if (!find_val(name, &want))
            fail_msg("%s: LINK.md names '%s', which the test does not set", section, name);
        if (off + size > n)
            fail_msg("%s: %s at %u + %u is past the payload's %zu bytes", section, name, off, size, n);
        got = read_field(p + off, type);
        if (!(fabs(got - want) <= 1e-6 * fmax(1.0, fabs(want))))
            fail_msg("%s: %s at offset %u (%s) reads %.9g, the encoder was given %.9g", section, name, off, type, got,
                     want);
        covered += size;
        rows++;
    }
    if (rows != nvals || covered != n)
        fail_msg("%s: LINK.md has %d rows covering %zu bytes; the payload has %d fields in %zu bytes", section, rows,
                 covered, nvals, n);
}

static char *read_doc(void)
{
    static char doc[65536];
    FILE *f = fopen("firmware/io/LINK.md", "r");
    if (!f)
        fail_msg("firmware/io/LINK.md: cannot open (run from the repository's root)");
    const size_t n = fread(doc, 1, sizeof doc - 1, f);
    fclose(f);
    doc[n] = '\0';
    return doc;
}

static void test_link_doc_matches_the_encoder(void **st)
{
    (void)st;
    const char *doc = read_doc();
    uint8_t buf[LINK_MAX_PAYLOAD];
    /* JOINTS */
    nvals = 0;
    link_joints_t j = {0x01020304u, {-5, 123456789, -77}, {-70000, 2147483647, 12}, {1u, 4000000000u, 77u}, 1u};
    put_val("tick", -1, j.tick);
    for (int i = 0; i < 3; i++)
        put_val("counts", i, j.counts[i]);
    for (int i = 0; i < 3; i++)
        put_val("index_count", i, j.index_count[i]);
    for (int i = 0; i < 3; i++)
        put_val("index_edges", i, j.index_edges[i]);
    put_val("has_index", -1, j.has_index);
    check_doc(doc, "### JOINTS", buf, link_put_joints(&j, buf));
    /* VOLTAGES */
    nvals = 0;
    link_voltages_t v = {77, {1.5, -47.25, 0.125}, 1};
    put_val("tick", -1, v.tick);
    for (int i = 0; i < 3; i++)
        put_val("u", i, v.u[i]);
    put_val("enabled", -1, v.enabled);
    check_doc(doc, "### VOLTAGES", buf, link_put_voltages(&v, buf));
    /* COMMAND: the PID's, so that every gain travels */
    nvals = 0;
    rrr_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RRR_CMD_SETPOINT;
    c.law = 1;
    put_val("type", -1, c.type);
    put_val("law", -1, c.law);
    double x = 0.5;
    for (int i = 0; i < 3; i++, x += 0.25)
        c.pose[i] = rr_from_double(x), put_val("pose", i, x);
    c.move_time = rr_from_double(x), put_val("move_time", -1, x), x += 0.25;
    for (int i = 0; i < 3; i++, x += 0.25)
        c.pid.Kp[i] = rr_from_double(x), put_val("kp", i, x);
    for (int i = 0; i < 3; i++, x += 0.25)
        c.pid.Ki[i] = rr_from_double(x), put_val("ki", i, x);
    for (int i = 0; i < 3; i++, x += 0.25)
        c.pid.Kd[i] = rr_from_double(x), put_val("kd", i, x);
    for (int i = 0; i < 4; i++, x += 0.25)
        c.circle[i] = rr_from_double(x), put_val("circle", i, x);
    check_doc(doc, "### COMMAND", buf, link_put_command(&c, buf));
    /* ACK */
    nvals = 0;
    link_ack_t a = {0xBEEF, 21};
    put_val("cmd_seq", -1, a.cmd_seq);
    put_val("result", -1, a.result);
    check_doc(doc, "### ACK", buf, link_put_ack(&a, buf));
    /* TELEMETRY: every field its own value */
    nvals = 0;
    rrr_telemetry_frame_t f;
    memset(&f, 0, sizeof f);
    f.seq = 0x0A0B0C0Du, f.tick = 4242u, f.mode = 4, f.fault = 13, f.limits = 5, f.has_velocity = 1;
    f.compute_ns = 98765u;
    put_val("seq", -1, f.seq), put_val("tick", -1, f.tick), put_val("mode", -1, f.mode);
    put_val("fault", -1, f.fault), put_val("limits", -1, f.limits), put_val("has_velocity", -1, f.has_velocity);
    put_val("compute_ns", -1, f.compute_ns);
    for (int i = 0; i < 3; i++)
        f.counts[i] = -1000 * (i + 1), put_val("counts", i, f.counts[i]);
    f.rad_per_count = rr_from_double(0.0625), put_val("rad_per_count", -1, 0.0625);
    x = 1.5;
    f.t = rr_from_double(x), put_val("t", -1, x), x += 0.25;
    f.fault_value = rr_from_double(x), put_val("fault_value", -1, x), x += 0.25;
    struct {
        const char *name;
        real_t *p;
        int n;
    } groups[] = {{"theta", f.theta, 3},
                  {"hal_thetadot", f.hal_thetadot, 3},
                  {"thetadot", f.thetadot, 3},
                  {"theta_d", f.theta_d, 3},
                  {"thetadot_d", f.thetadot_d, 3},
                  {"thetaddot_d", f.thetaddot_d, 3},
                  {"x_d", f.x_d, 3},
                  {"yhat", f.yhat, 6},
                  {"yhat_dot", f.yhat_dot, 6},
                  {"phi_res", f.phi_res, 6},
                  {"u", f.u, 3}};
    for (unsigned g = 0; g < sizeof groups / sizeof groups[0]; g++)
        for (int i = 0; i < groups[g].n; i++, x += 0.25)
            groups[g].p[i] = rr_from_double(x), put_val(groups[g].name, i, x);
    check_doc(doc, "### TELEMETRY", buf, link_put_telemetry(&f, buf));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_value),
        cmocka_unit_test(test_cobs_round_trip),
        cmocka_unit_test(test_frames_and_corruption),
        cmocka_unit_test(test_receiver_counts),
        cmocka_unit_test(test_payloads),
        cmocka_unit_test(test_special_floats),
        cmocka_unit_test(test_link_doc_matches_the_encoder),
    };
    return cmocka_run_group_tests_name("link", tests, NULL, NULL);
}
