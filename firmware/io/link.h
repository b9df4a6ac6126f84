/*
 * link.h - framing for point-to-point serial links (board <-> bench plant,
 * board -> host telemetry bridge). Portable: no allocation, no I/O.
 *
 * A frame before encoding: version (1 byte), type (1), seq (2, little endian),
 * payload (0..LINK_MAX_PAYLOAD), CRC-16/CCITT-FALSE over all of that (2, LE).
 * On the wire: COBS-encoded, terminated by one 0x00, so a receiver resynchronises
 * at the next zero after any corruption. Numbers in payloads are little endian;
 * telemetry reals travel as IEEE-754 binary32, voltages as binary64.
 */
#ifndef RRR_LINK_H
#define RRR_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "runtime/command.h"
#include "num/rrr_error.h"
#include "runtime/telemetry.h"

/* 2 (issue 32): COMMAND takes type 13, HOME, and TELEMETRY's mode may be 6, HOMING, with homing's
 * fault codes; 3: JOINTS carries the index capture (41 bytes) (LINK.md, "Versions"); a frame of
 * another version is dropped and counted. */
#define LINK_VERSION 3u
#define LINK_MAX_PAYLOAD 320u
#define LINK_MAX_RAW (4u + LINK_MAX_PAYLOAD + 2u)
#define LINK_MAX_WIRE (LINK_MAX_RAW + LINK_MAX_RAW / 254u + 2u)

typedef enum {
    LINK_JOINTS = 1,    /* bench plant -> board: tick, encoder counts, index capture */
    LINK_VOLTAGES = 2,  /* board -> bench plant: tick, voltages, outputs enabled */
    LINK_TELEMETRY = 3, /* board -> host: one telemetry frame */
    LINK_COMMAND = 4,   /* host -> board: one command (rrr_cmd_t), applied at a tick boundary */
    LINK_ACK = 5        /* board -> host: the command's seq and the result (rrr_err_t) */
} link_type_t;

/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF): check value 0x29B1 for "123456789". */
uint16_t link_crc16(const uint8_t *p, size_t n);

/* COBS: returns the encoded length including the trailing 0, or 0 if cap is too small. */
size_t link_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);
/* COBS decode of one frame without its trailing 0: decoded length, or -1 if malformed. */
int link_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

/* A whole wire frame from a payload: its length, or 0 when it does not fit. */
size_t link_pack(uint8_t type, uint16_t seq, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* One received wire frame (without its trailing 0) into type, seq and payload.
 * RRR_E_ARG: malformed (COBS, length, CRC or version), never a crash. */
rrr_err_t link_unpack(const uint8_t *wire, size_t n, uint8_t *type, uint16_t *seq, uint8_t *payload, size_t *len);

/* A byte-at-a-time receiver: feed bytes, get whole frames, count what was wrong. */
typedef struct {
    uint8_t buf[LINK_MAX_WIRE];
    size_t n;
    int overflow;
    uint32_t frames, bad, lost, out_of_order; /* counters */
    uint16_t last_seq;
    int have_seq;
} link_rx_t;

void link_rx_init(link_rx_t *rx);
/* Feed one byte; returns 1 when a valid frame completed (type, seq, payload, len set),
 * 0 otherwise. A sequence gap counts lost frames; a step back counts out_of_order. */
int link_rx_byte(link_rx_t *rx, uint8_t byte, uint8_t *type, uint16_t *seq, uint8_t *payload, size_t *len);

/* Payloads. */
typedef struct {
    uint32_t tick;
    int32_t counts[3];
    /* the index capture (hal.h, version 2; link version 3): the counter latched at each joint's
     * last index edge, the edges since power-up, and whether the encoders have an index (0 or 1;
     * the decoder refuses other values) */
    int32_t index_count[3];
    uint32_t index_edges[3];
    uint8_t has_index;
} link_joints_t;

#define LINK_JOINTS_LEN 41u /* tick, counts, index_count, index_edges (4 bytes each), has_index */

typedef struct {
    uint32_t tick;
    double u[3]; /* binary64 on the wire, so the bench applies exactly what the law computed */
    uint8_t enabled;
} link_voltages_t;

size_t link_put_joints(const link_joints_t *j, uint8_t *out);
rrr_err_t link_get_joints(const uint8_t *p, size_t len, link_joints_t *j);
size_t link_put_voltages(const link_voltages_t *v, uint8_t *out);
rrr_err_t link_get_voltages(const uint8_t *p, size_t len, link_voltages_t *v);
/* A command: type, law, pose[3], move_time, Kp[3], Ki[3], Kd[3], circle[4] (binary32). The
 * decoder checks the lengths, finite numbers and known types; the runtime checks the rest. */
size_t link_put_command(const rrr_cmd_t *cmd, uint8_t *out);
rrr_err_t link_get_command(const uint8_t *p, size_t len, rrr_cmd_t *cmd);

typedef struct {
    uint16_t cmd_seq; /* the link seq of the command frame */
    uint8_t result;   /* rrr_err_t */
} link_ack_t;
size_t link_put_ack(const link_ack_t *a, uint8_t *out);
rrr_err_t link_get_ack(const uint8_t *p, size_t len, link_ack_t *a);

size_t link_put_telemetry(const rrr_telemetry_frame_t *f, uint8_t *out);
rrr_err_t link_get_telemetry(const uint8_t *p, size_t len, rrr_telemetry_frame_t *f);

#endif
