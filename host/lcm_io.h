/*
 * lcm_io.h - the host side of telemetry and commands over LCM.
 *
 * The tick never waits for LCM: it pushes copies into a bounded single-producer
 * single-consumer ring, and one I/O thread drains the ring into lcm_publish and
 * (on providers that can receive) handles incoming commands. A push into a full
 * ring is counted as dropped, never blocks and is never silent: the counts are in
 * the status message. The firmware knows nothing of this: it only calls the
 * HAL's telemetry operation.
 *
 * Channels: RRR_TELEMETRY (rrr.telemetry_t, every tick or every Nth), RRR_STATUS
 * (rrr.status_t, a few Hz), RRR_COMMAND (rrr.command_t, in), RRR_COMMAND_ACK
 * (rrr.command_ack_t), RRR_RUN_INFO (rrr.run_info_t, once).
 */
#ifndef RRR_LCM_IO_H
#define RRR_LCM_IO_H

#include <stddef.h>
#include <stdint.h>

#include "rrr_command_ack_t.h"
#include "rrr_command_t.h"
#include "rrr_run_info_t.h"
#include "rrr_signed_command_t.h"
#include "rrr_status_t.h"
#include "rrr_telemetry_t.h"
#include "runtime/telemetry.h"

#define RRR_CH_TELEMETRY "RRR_TELEMETRY"
#define RRR_CH_STATUS "RRR_STATUS"
#define RRR_CH_COMMAND "RRR_COMMAND"
#define RRR_CH_COMMAND_SIGNED "RRR_COMMAND_SIGNED"
#define RRR_CH_ACK "RRR_COMMAND_ACK"
#define RRR_CH_RUN_INFO "RRR_RUN_INFO"

typedef struct rrr_lcm rrr_lcm_t;

/* What the receiver knows of a command's authenticity. */
typedef enum {
    RRR_AUTH_NONE = 0,     /* arrived unsigned on RRR_COMMAND */
    RRR_AUTH_OK = 1,       /* signed, tag verified, counter fresh */
    RRR_AUTH_BAD_TAG = 2,  /* signed, but the tag does not verify */
    RRR_AUTH_REPLAYED = 3, /* signed and verified, but the counter is not newer */
    RRR_AUTH_AHEAD = 4     /* signed and verified, but the counter is ahead of the clock */
} rrr_auth_t;

/* The counter rule: a signed command is accepted only when its counter (microseconds of the
 * sender's wall clock) is newer than the last accepted one, not older than the run's start
 * less 5 s, and not more than RRR_LCM_COUNTER_AHEAD_US ahead of the receiver's wall clock. One
 * message from the future is refused without moving the window, so it cannot lock correctly
 * clocked senders out. */
#define RRR_LCM_COUNTER_AHEAD_US 10000000LL
int64_t rrr_lcm_wall_us(void);

/* STOP, DISARM and ESTOP: obeyed from anyone, however they arrive (signed or not, bad tag,
 * old counter), and never dropped: they have their own ring, popped first. */
int rrr_lcm_is_stop(int type);

/* Load an HMAC key from a file readable by its owner only (mode 0600 or 0400), at least
 * 32 bytes. Returns the key length, or -1 with a message in err. */
int rrr_lcm_load_key(const char *path, uint8_t *key, size_t cap, char *err, size_t errlen);

/* Require signatures: from now on commands on RRR_COMMAND_SIGNED are verified with key, and
 * counters older than not_before_us are refused. */
void rrr_lcm_set_key(rrr_lcm_t *l, const uint8_t *key, size_t len, int64_t not_before_us);

typedef struct {
    uint64_t pushed, dropped, published, publish_errors;
    uint64_t publish_ns_total, publish_ns_max; /* time spent in lcm_publish */
    uint64_t commands_received;
    uint64_t commands_dropped; /* ordinary commands that found the ring full (CMD_RING between ticks) */
    uint64_t stops_coalesced;  /* stops beyond their ring's 16 between ticks, obeyed as the strongest */
} rrr_lcm_stats_t;

/* Open url ("default" or NULL: LCM's default, honouring LCM_DEFAULT_URL) with a ring
 * of queue_len messages (a power of two) and start the I/O thread. NULL with a
 * message in err on failure. */
rrr_lcm_t *rrr_lcm_open(const char *url, unsigned queue_len, char *err, size_t errlen);

/* Queue one tick's telemetry (theta_true, y_true may be NULL outside simulation).
 * Returns 0, or -1 when the ring is full (counted as dropped). Never blocks. */
int rrr_lcm_push_telemetry(rrr_lcm_t *l, const rrr_telemetry_frame_t *f, int64_t utime, const double *theta_true,
                           const double *y_true);
int rrr_lcm_push_status(rrr_lcm_t *l, const rrr_status_t *s, const char *fault_text);
int rrr_lcm_push_ack(rrr_lcm_t *l, const rrr_command_ack_t *a, const char *reason);
/* r's strings (args, robot, plant_robot) are copied; the other fields as they are. */
int rrr_lcm_push_run_info(rrr_lcm_t *l, const rrr_run_info_t *r, const char *args, const char *real_type);

/* Whether n bytes are a well-formed rrr.command_t: the fixed fields, then one string whose
 * declared length (at least 1) matches the rest exactly and ends in its NUL. lcm-gen 1.3.1's
 * decoder trusts that length (it allocates it, leaks it on a short buffer, and copies with a
 * negative one), so every received command is checked with this first. */
int rrr_lcm_command_wellformed(const uint8_t *d, size_t n);

/* The type given to a received command that did not decode (truncated, wrong type). */
#define RRR_LCM_MALFORMED (-1)

/* What the LCM callbacks do with a message on RRR_COMMAND or RRR_COMMAND_SIGNED (also called
 * directly by tests): check, verify, queue. */
void rrr_lcm_receive(rrr_lcm_t *l, const char *channel, const uint8_t *data, size_t n);

/* Pop one received command (its scenario string copied into scen, size scen_len): waiting
 * stops first, then the others in arrival order. Returns 1 when one was popped, 0 when none
 * is waiting. */
int rrr_lcm_pop_command(rrr_lcm_t *l, rrr_command_t *cmd, char *scen, size_t scen_len, rrr_auth_t *auth);

void rrr_lcm_stats(const rrr_lcm_t *l, rrr_lcm_stats_t *out);

/* Drain what is queued, stop the thread, close; the final counts into final (may be NULL). */
void rrr_lcm_close(rrr_lcm_t *l, rrr_lcm_stats_t *final);

/* The frame as an LCM message (used by the I/O thread and by replay). */
void rrr_lcm_frame_to_msg(const rrr_telemetry_frame_t *f, int64_t utime, const double *theta_true, const double *y_true,
                          rrr_telemetry_t *m);

#endif
