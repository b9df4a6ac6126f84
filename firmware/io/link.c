/* link.c - framing for point-to-point serial links: COBS, CRC, payloads (link.h). */
#include "io/link.h"

uint16_t link_crc16(const uint8_t *p, size_t n)
{
    uint16_t crc = 0xFFFFu;
    for (size_t i = 0; i < n; i++) {
        crc = (uint16_t)(crc ^ (uint16_t)((uint16_t)p[i] << 8));
        /* the polynomial where the top bit was set, by a mask, not a branch (one a bit made make
         * prove's Eva keep a state for each) */
        for (int b = 0; b < 8; b++)
            crc = (uint16_t)((uint16_t)(crc << 1) ^ ((0u - (unsigned)(crc >> 15)) & 0x1021u));
    }
    return crc;
}

size_t link_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
    size_t code_at = 0, o = 1;
    uint8_t code = 1;
    if (cap < 2)
        return 0;
    /* code_at < o < cap at each write of a code (a relation make prove's Eva does not hold: the
     * tests of code_at never fail, and run only where a block ends) */
    for (size_t i = 0; i < n; i++) {
        if (in[i] == 0) {
            if (code_at >= cap)
                return 0;
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            if (o >= cap)
                return 0;
            out[o++] = in[i];
            if (++code == 0xFF) {
                if (code_at >= cap)
                    return 0;
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
        if (o >= cap)
            return 0;
    }
    if (o >= cap || code_at >= cap)
        return 0;
    out[code_at] = code;
    out[o++] = 0;
    return o;
}

int link_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
    size_t i = 0, o = 0;
    while (i < n) {
        uint8_t code = in[i++];
        if (code == 0)
            return -1;
        for (uint8_t k = 1; k < code; k++) {
            if (i >= n || in[i] == 0 || o >= cap)
                return -1;
            out[o++] = in[i++];
        }
        if (code != 0xFF && i < n) {
            if (o >= cap)
                return -1;
            out[o++] = 0;
        }
    }
    return (int)o;
}

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | (uint16_t)(p[1] << 8)); }

static void put32(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void putf(uint8_t *p, real_t r)
{
    union {
        float f;
        uint32_t u;
    } v;
    v.f = (float)rr_to_double(r);
    put32(p, v.u);
}

/* binary32 to real_t. The magnitude's bits below the all-ones exponent are a finite float, read
 * as such and given its sign after: what make prove's Eva follows (a union read of any 32 bits is
 * possibly NaN to it). An infinity or a NaN is RR_NAN in fixed point, itself in floating point;
 * every decoder that needs finite reals refuses it. */
static real_t getf(const uint8_t *p)
{
    union {
        float f;
        uint32_t u;
    } v;
    const uint32_t u = get32(p), mag = u & 0x7FFFFFFFu;
    if (mag >= 0x7F800000u) {
#if defined(RRR_REAL_FIXED)
        return RR_NAN;
#else
        v.u = u;
        return (real_t)v.f;
#endif
    }
    v.u = mag;
    const float f = (u & 0x80000000u) ? -v.f : v.f; /* in float: the board has no double FPU */
    return rr_from_double((double)f);
}

size_t link_pack(uint8_t type, uint16_t seq, const uint8_t *payload, size_t len, uint8_t *out, size_t cap)
{
    /* zeroed: the payload's copy below writes len bytes, which make prove's Eva does not follow
     * byte by byte; zeroed, no read of raw is of an uninitialised byte (next to the frame's
     * bitwise CRC the cost is small) */
    uint8_t raw[LINK_MAX_RAW] = {0};
    if (len > LINK_MAX_PAYLOAD)
        return 0;
    raw[0] = (uint8_t)LINK_VERSION;
    raw[1] = type;
    put16(raw + 2, seq);
    for (size_t i = 0; i < len; i++)
        raw[4 + i] = payload[i];
    put16(raw + 4 + len, link_crc16(raw, 4 + len));
    return link_cobs_encode(raw, 6 + len, out, cap);
}

rrr_err_t link_unpack(const uint8_t *wire, size_t n, uint8_t *type, uint16_t *seq, uint8_t *payload, size_t *len)
{
    /* zeroed: every read below is of the m bytes the decoder wrote, which make prove's Eva cannot
     * relate to m; zeroed, no read of raw can be of an uninitialised byte (tests/prove/link_frame.c) */
    uint8_t raw[LINK_MAX_RAW] = {0};
    int m = link_cobs_decode(wire, n, raw, sizeof raw);
    if (m < 6)
        return RRR_E_ARG;
    size_t plen = (size_t)m - 6;
    if (plen > LINK_MAX_PAYLOAD || raw[0] != LINK_VERSION || get16(raw + 4 + plen) != link_crc16(raw, 4 + plen))
        return RRR_E_ARG;
    *type = raw[1];
    *seq = get16(raw + 2);
    for (size_t i = 0; i < plen; i++)
        payload[i] = raw[4 + i];
    *len = plen;
    return RRR_OK;
}

void link_rx_init(link_rx_t *rx)
{
    for (size_t i = 0; i < sizeof rx->buf; i++)
        rx->buf[i] = 0; /* once: a frame reads only the n bytes received, a relation make prove's
                         * Eva does not hold; zeroed, none of them is ever uninitialised */
    rx->n = 0;
    rx->overflow = 0;
    rx->frames = rx->bad = rx->lost = rx->out_of_order = 0;
    rx->last_seq = 0;
    rx->have_seq = 0;
}

int link_rx_byte(link_rx_t *rx, uint8_t byte, uint8_t *type, uint16_t *seq, uint8_t *payload, size_t *len)
{
    if (byte != 0) {
        if (rx->n < sizeof rx->buf)
            rx->buf[rx->n++] = byte;
        else
            rx->overflow = 1;
        return 0;
    }
    const size_t n = rx->n;
    const int overflow = rx->overflow;
    rx->n = 0;
    rx->overflow = 0;
    if (n == 0)
        return 0; /* an idle zero between frames */
    /* n within buf: never more (the writes above), said for make prove's Eva */
    if (overflow || n > sizeof rx->buf || link_unpack(rx->buf, n, type, seq, payload, len) != RRR_OK) {
        rx->bad++;
        return 0;
    }
    if (rx->have_seq) {
        uint16_t step = (uint16_t)(*seq - rx->last_seq);
        if (step == 0 || step > 0x8000u) {
            rx->out_of_order++;
            return 0; /* a repeat or a late frame: dropped */
        }
        rx->lost += (uint32_t)(step - 1u);
    }
    rx->last_seq = *seq;
    rx->have_seq = 1;
    rx->frames++;
    return 1;
}

size_t link_put_joints(const link_joints_t *j, uint8_t *out)
{
    put32(out, j->tick);
    for (int i = 0; i < RRR_NLEG; i++) {
        put32(out + 4 + 4 * i, (uint32_t)j->counts[i]);
        put32(out + 16 + 4 * i, (uint32_t)j->index_count[i]);
        put32(out + 28 + 4 * i, j->index_edges[i]);
    }
    out[40] = j->has_index;
    return LINK_JOINTS_LEN;
}

rrr_err_t link_get_joints(const uint8_t *p, size_t len, link_joints_t *j)
{
    if (len != LINK_JOINTS_LEN || p[40] > 1u)
        return RRR_E_ARG;
    j->tick = get32(p);
    for (int i = 0; i < RRR_NLEG; i++) {
        j->counts[i] = (int32_t)get32(p + 4 + 4 * i);
        j->index_count[i] = (int32_t)get32(p + 16 + 4 * i);
        j->index_edges[i] = get32(p + 28 + 4 * i);
    }
    j->has_index = p[40];
    return RRR_OK;
}

static void putd(uint8_t *p, double d)
{
    union {
        double d;
        uint64_t u;
    } v;
    v.d = d;
    put32(p, (uint32_t)(v.u & 0xFFFFFFFFu));
    put32(p + 4, (uint32_t)(v.u >> 32));
}

/* binary64 into *d when finite (0 for an infinity or a NaN, *d untouched), the sign apart as in
 * getf */
static int getd(const uint8_t *p, double *d)
{
    union {
        double d;
        uint64_t u;
    } v;
    const uint64_t u = (uint64_t)get32(p) | ((uint64_t)get32(p + 4) << 32), mag = u & 0x7FFFFFFFFFFFFFFFu;
    if (mag >= 0x7FF0000000000000u)
        return 0;
    v.u = mag;
    *d = (u >> 63) ? -v.d : v.d;
    return 1;
}

size_t link_put_voltages(const link_voltages_t *v, uint8_t *out)
{
    put32(out, v->tick);
    for (int i = 0; i < RRR_NLEG; i++)
        putd(out + 4 + 8 * i, v->u[i]);
    out[28] = v->enabled;
    return 29;
}

rrr_err_t link_get_voltages(const uint8_t *p, size_t len, link_voltages_t *v)
{
    if (len != 29)
        return RRR_E_ARG;
    v->tick = get32(p);
    for (int i = 0; i < RRR_NLEG; i++) {
        if (!getd(p + 4 + 8 * i, &v->u[i]))
            return RRR_E_NONFINITE;
    }
    v->enabled = p[28];
    return p[28] <= 1u ? RRR_OK : RRR_E_ARG;
}

/* The telemetry frame's reals, in one fixed order. */
#define TEL_REALS (1 + 1 + 3 + 3 + 3 + 3 + 3 + 3 + 3 + 6 + 6 + 6 + 3)
static void tel_reals(const rrr_telemetry_frame_t *f, real_t *r)
{
    int k = 0;
    r[k++] = f->t;
    r[k++] = f->fault_value;
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->theta[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->hal_thetadot[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->thetadot[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->theta_d[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->thetadot_d[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->thetaddot_d[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->x_d[i];
    for (int i = 0; i < RRR_NY; i++)
        r[k++] = f->yhat[i];
    for (int i = 0; i < RRR_NY; i++)
        r[k++] = f->yhat_dot[i];
    for (int i = 0; i < RRR_NY; i++)
        r[k++] = f->phi_res[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = f->u[i];
}

size_t link_put_telemetry(const rrr_telemetry_frame_t *f, uint8_t *out)
{
    real_t r[TEL_REALS];
    tel_reals(f, r);
    put32(out, f->seq);
    put32(out + 4, f->tick);
    out[8] = f->mode;
    out[9] = f->fault;
    out[10] = f->limits;
    out[11] = f->has_velocity;
    for (int i = 0; i < RRR_NLEG; i++)
        put32(out + 12 + 4 * i, (uint32_t)f->counts[i]);
    putf(out + 24, f->rad_per_count);
    put32(out + 28, f->compute_ns);
    for (int k = 0; k < TEL_REALS; k++)
        putf(out + 32 + 4 * k, r[k]);
    return 32u + 4u * TEL_REALS;
}

rrr_err_t link_get_telemetry(const uint8_t *p, size_t len, rrr_telemetry_frame_t *f)
{
    if (len != 32u + 4u * TEL_REALS)
        return RRR_E_ARG;
    f->seq = get32(p);
    f->tick = get32(p + 4);
    f->mode = p[8];
    f->fault = p[9];
    f->limits = p[10];
    f->has_velocity = p[11];
    for (int i = 0; i < RRR_NLEG; i++)
        f->counts[i] = (int32_t)get32(p + 12 + 4 * i);
    f->rad_per_count = getf(p + 24);
    f->compute_ns = get32(p + 28);
    int k = 32;
    f->t = getf(p + k), k += 4;
    f->fault_value = getf(p + k), k += 4;
    real_t *groups[] = {f->theta, f->hal_thetadot, f->thetadot, f->theta_d, f->thetadot_d, f->thetaddot_d, f->x_d};
    for (unsigned g = 0; g < sizeof groups / sizeof groups[0]; g++)
        for (int i = 0; i < RRR_NLEG; i++, k += 4)
            groups[g][i] = getf(p + k);
    real_t *six[] = {f->yhat, f->yhat_dot, f->phi_res};
    for (unsigned g = 0; g < 3; g++)
        for (int i = 0; i < RRR_NY; i++, k += 4)
            six[g][i] = getf(p + k);
    for (int i = 0; i < RRR_NLEG; i++, k += 4)
        f->u[i] = getf(p + k);
    return RRR_OK;
}

#define CMD_REALS (3 + 1 + 3 + 3 + 3 + 4)

size_t link_put_command(const rrr_cmd_t *c, uint8_t *out)
{
    out[0] = c->type;
    out[1] = c->law;
    real_t r[CMD_REALS];
    int k = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = c->pose[i];
    r[k++] = c->move_time;
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = c->law == 0 ? c->pd.Kp[i] : c->pid.Kp[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = c->pid.Ki[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[k++] = c->law == 0 ? c->pd.Kd[i] : c->pid.Kd[i];
    for (int i = 0; i < 4; i++)
        r[k++] = c->circle[i];
    for (k = 0; k < CMD_REALS; k++)
        putf(out + 2 + 4 * k, r[k]);
    return 2u + 4u * CMD_REALS;
}

rrr_err_t link_get_command(const uint8_t *p, size_t len, rrr_cmd_t *c)
{
    if (len != 2u + 4u * CMD_REALS)
        return RRR_E_ARG;
    real_t r[CMD_REALS] = {RR(0.0)}; /* every one written below; zeroed for make prove's Eva */
    for (int k = 0; k < CMD_REALS; k++) {
        r[k] = getf(p + 2 + 4 * k);
        if (!rr_isfinite(r[k]))
            return RRR_E_NONFINITE;
    }
    if (!((p[0] >= RRR_CMD_ARM && p[0] <= RRR_CMD_CIRCLE) || (p[0] >= RRR_CMD_ESTOP && p[0] <= RRR_CMD_JIG)) ||
        p[1] > 1u)
        return RRR_E_ARG;
    c->type = p[0];
    c->law = p[1];
    int k = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        c->pose[i] = r[k++];
    c->move_time = r[k++];
    for (int i = 0; i < RRR_NLEG; i++)
        c->pd.Kp[i] = c->pid.Kp[i] = r[k++];
    for (int i = 0; i < RRR_NLEG; i++)
        c->pid.Ki[i] = r[k++];
    for (int i = 0; i < RRR_NLEG; i++)
        c->pd.Kd[i] = c->pid.Kd[i] = r[k++];
    for (int i = 0; i < 4; i++)
        c->circle[i] = r[k++];
    return RRR_OK;
}

size_t link_put_ack(const link_ack_t *a, uint8_t *out)
{
    put16(out, a->cmd_seq);
    out[2] = a->result;
    return 3;
}

rrr_err_t link_get_ack(const uint8_t *p, size_t len, link_ack_t *a)
{
    if (len != 3)
        return RRR_E_ARG;
    a->cmd_seq = get16(p);
    a->result = p[2];
    return RRR_OK;
}
