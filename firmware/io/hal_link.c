/* hal_link.c - a HAL whose encoders and motor outputs are frames on a serial link (hal_link.h). */
#include "io/hal_link.h"

rrr_err_t hal_link_init(hal_link_t *h, const hal_link_config_t *cfg, const link_port_t *port)
{
    if (!(cfg->counts_per_rev > 0)) /* the resolution divides by it */
        return RRR_E_CONFIG;
    h->cfg = *cfg;
    h->port = *port;
    link_rx_init(&h->rx);
    h->tx_seq = 0;
    h->have_joints = 0;
    h->expect_tick = 0;
    h->timeouts = h->frames_sent = h->telemetry_n = h->send_errors = 0;
    h->enabled = 0;
    h->npend = h->ipend = 0;
    h->ncmd = 0;
    h->cmd_dropped = 0;
    /* zeroed once: the last joints (read only after one arrived) and the payload buffer (read
     * only where a frame wrote it), which make prove's Eva does not relate to what was written */
    const link_joints_t none = {0, {0, 0, 0}, {0, 0, 0}, {0u, 0u, 0u}, 0u};
    h->joints = none;
    for (size_t i = 0; i < sizeof h->pay; i++)
        h->pay[i] = 0;
    return RRR_OK;
}

static int send(hal_link_t *h, uint8_t type, const uint8_t *pay, size_t len);

static void ack(hal_link_t *h, uint16_t seq, rrr_err_t result)
{
    link_ack_t a = {seq, (uint8_t)result};
    uint8_t pay[8];
    (void)send(h, LINK_ACK, pay, link_put_ack(&a, pay));
}

void hal_link_commands(hal_link_t *h, void *rt, rrr_err_t (*apply)(void *rt, const rrr_cmd_t *cmd))
{
    for (int i = 0; i < h->ncmd; i++)
        ack(h, h->cmd_seq[i], apply(rt, &h->cmd[i]));
    h->ncmd = 0;
}

static int send(hal_link_t *h, uint8_t type, const uint8_t *pay, size_t len)
{
    uint8_t wire[LINK_MAX_WIRE];
    const size_t n = link_pack(type, h->tx_seq++, pay, len, wire, sizeof wire);
    if (n == 0 || h->port.write(h->port.ctx, wire, n) < 0) {
        h->send_errors++;
        return -1;
    }
    h->frames_sent++;
    return 0;
}

static int send_voltages(hal_link_t *h, const real_t u[3], uint8_t enabled)
{
    link_voltages_t v;
    v.tick = h->joints.tick;
    for (int i = 0; i < RRR_NLEG; i++)
        v.u[i] = enabled ? rr_to_double(u[i]) : 0.0;
    v.enabled = enabled;
    uint8_t pay[32];
    return send(h, LINK_VOLTAGES, pay, link_put_voltages(&v, pay));
}

static int op_read(void *ctx, hal_joints_t *j)
{
    hal_link_t *h = ctx;
    if (!h->have_joints)
        return -1;
    /* counts to radians in double: a count can exceed what a fixed-point real_t holds */
    const double rpc = 6.28318530717958647692 / (double)h->cfg.counts_per_rev;
    for (int i = 0; i < RRR_NLEG; i++) {
        j->counts[i] = h->joints.counts[i];
        /* the difference in double: exact, where an int32 one overflows for counts the wire may
         * carry (make prove found it) */
        j->theta[i] = rr_from_double(((double)h->joints.counts[i] - (double)h->cfg.home_counts[i] + 0.5) * rpc);
        j->thetadot[i] = RR(0.0);
        /* the index capture as the bench's encoders latched it (the counter's own frame: homing
         * takes the counts since the edge, hal.h) */
        j->index_count[i] = h->joints.index_count[i];
        j->index_edges[i] = h->joints.index_edges[i];
    }
    j->has_index = h->joints.has_index;
    j->has_velocity = 0;
    j->rad_per_count = rr_from_double(rpc);
    return 0;
}

static int op_write(void *ctx, const real_t u[3])
{
    hal_link_t *h = ctx;
    for (int i = 0; i < RRR_NLEG; i++)
        if (!rr_isfinite(u[i]))
            return -1;
    h->enabled = 1;
    return send_voltages(h, u, 1) < 0 ? -1 : 0;
}

static void op_disable(void *ctx)
{
    hal_link_t *h = ctx;
    const real_t zero[3] = {RR(0.0), RR(0.0), RR(0.0)};
    h->enabled = 0;
    if (h->have_joints) /* a frame answers a tick: before the first one the bench's outputs are off anyway */
        (void)send_voltages(h, zero, 0);
}

static uint64_t op_time(void *ctx)
{
    hal_link_t *h = ctx;
    return h->port.time_ns(h->port.ctx);
}

/* One received byte: a frame it completes is handled; 1 when it is the JOINTS frame that ends the
 * wait, with the boundaries it says were missed. The frame's outputs are fresh for each byte, so
 * that only the receiver's return says they were written. */
static int on_byte(hal_link_t *h, uint8_t byte, int *missed)
{
    uint8_t type;
    uint16_t seq;
    size_t len;
    if (!link_rx_byte(&h->rx, byte, &type, &seq, h->pay, &len))
        return 0;
    if (type == LINK_COMMAND) {
        rrr_cmd_t c;
        if (link_get_command(h->pay, len, &c) != RRR_OK)
            ack(h, seq, RRR_E_ARG);
        else if (h->ncmd < 4) {
            h->cmd[h->ncmd] = c;
            h->cmd_seq[h->ncmd++] = seq;
        } else {
            h->cmd_dropped++;
        }
        return 0;
    }
    if (type != LINK_JOINTS)
        return 0;
    link_joints_t j;
    if (link_get_joints(h->pay, len, &j) != RRR_OK) {
        h->rx.bad++;
        return 0;
    }
    if (h->have_joints && (int32_t)(j.tick - h->expect_tick) < 0) {
        h->rx.out_of_order++; /* a stale tick (a repeat of the start-up frame, or late) */
        return 0;
    }
    const uint32_t m = h->have_joints ? j.tick - h->expect_tick : 0u;
    h->joints = j;
    h->have_joints = 1;
    h->expect_tick = j.tick + 1u;
    *missed = (int)m;
    return 1;
}

static int op_wait(void *ctx)
{
    hal_link_t *h = ctx;
    const uint64_t t0 = h->port.time_ns(h->port.ctx);
    for (;;) {
        if (h->ipend >= h->npend) {
            int n = h->port.read(h->port.ctx, h->pend, sizeof h->pend);
            if (n < 0 || n > (int)sizeof h->pend) /* failed, or more than it was given room for */
                return -1;
            h->npend = n;
            h->ipend = 0;
        }
        while (h->ipend < h->npend) {
            int missed = 0;
            if (on_byte(h, h->pend[h->ipend++], &missed))
                return missed; /* bytes after this frame wait in pend for the next tick */
        }
        if (h->port.time_ns(h->port.ctx) - t0 > h->cfg.timeout_ns) {
            h->timeouts++;
            return -1;
        }
    }
}

static void op_telemetry(void *ctx, const struct rrr_telemetry_frame *f)
{
    hal_link_t *h = ctx;
    if (h->cfg.telemetry_every == 0 || h->telemetry_n++ % h->cfg.telemetry_every != 0)
        return;
    uint8_t pay[LINK_MAX_PAYLOAD] = {0}; /* the encoder writes every byte it counts; zeroed for
                                          * make prove's Eva, which does not follow its loops */
    (void)send(h, LINK_TELEMETRY, pay, link_put_telemetry(f, pay));
}

static void op_kick(void *ctx) { (void)ctx; }

rrr_hal_t hal_link_bind(hal_link_t *h)
{
    rrr_hal_t r = {h, op_read, op_write, op_disable, op_time, op_wait, op_telemetry, op_kick, NULL};
    return r;
}
