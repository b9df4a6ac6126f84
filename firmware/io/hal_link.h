/*
 * hal_link.h - a HAL whose encoders and motor outputs are frames on a serial
 * byte stream (firmware/io/link.h): how a bench PC stands in for the robot behind a
 * board's UART. Portable: the byte port is two functions the board (or host) gives.
 *
 * Lockstep: the bench sends JOINTS(tick k) at each tick boundary; wait_tick
 * returns when it arrives (the bench is the tick source), read_joints converts its
 * counts and passes its index capture on (hal.h's index_count, index_edges, has_index: the
 * frame's, link version 3), write_voltages answers VOLTAGES(k). Silence longer than timeout_ns in
 * wait_tick is a failure of the tick source (the runtime faults, outputs off); a
 * JOINTS frame whose tick skips ahead reports the missed boundaries (an overrun).
 * Lost, corrupted and out-of-order frames are counted by the receiver.
 */
#ifndef RRR_HAL_LINK_H
#define RRR_HAL_LINK_H

#include "hal.h"
#include "io/link.h"

typedef struct {
    void *ctx;
    /* write n bytes (all of them) or return < 0 */
    int (*write)(void *ctx, const uint8_t *p, size_t n);
    /* read what is available now, up to cap bytes: the count (0: none), or < 0 */
    int (*read)(void *ctx, uint8_t *p, size_t cap);
    uint64_t (*time_ns)(void *ctx);
} link_port_t;

typedef struct {
    int32_t counts_per_rev;
    int32_t home_counts[3];   /* counter value at theta = 0 */
    uint64_t timeout_ns;      /* silence that fails the tick source */
    uint32_t telemetry_every; /* TELEMETRY every Nth frame (0: none) */
} hal_link_config_t;

typedef struct {
    hal_link_config_t cfg;
    link_port_t port;
    link_rx_t rx;
    uint16_t tx_seq;
    link_joints_t joints;
    int have_joints;
    uint32_t expect_tick;
    uint32_t timeouts, frames_sent, telemetry_n, send_errors;
    int enabled;
    rrr_cmd_t cmd[4]; /* commands received, applied at the next tick boundary */
    uint16_t cmd_seq[4];
    int ncmd;
    uint32_t cmd_dropped;
    uint8_t pend[64];              /* bytes read but not yet fed to the receiver */
    uint8_t pay[LINK_MAX_PAYLOAD]; /* the payload of the frame the receiver completed */
    int npend, ipend;
} hal_link_t;

/* RRR_E_CONFIG (h untouched) unless counts_per_rev > 0; any home counts, timeout and rate. */
rrr_err_t hal_link_init(hal_link_t *h, const hal_link_config_t *cfg, const link_port_t *port);
rrr_hal_t hal_link_bind(hal_link_t *h);

/* Apply the commands received since the last call to rt's runtime through apply
 * (normally rrr_runtime_command), answering each with an ACK frame. Call it at a tick
 * boundary. A command frame that does not decode is answered with RRR_E_ARG. */
void hal_link_commands(hal_link_t *h, void *rt, rrr_err_t (*apply)(void *rt, const rrr_cmd_t *cmd));

#endif
