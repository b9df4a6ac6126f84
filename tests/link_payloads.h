/* link_payloads.h - the payload of a received frame through its type's decoder (firmware/io/link.h),
 * the result discarded: what the link's fuzz target and make prove's decoder harness both drive
 * (tests/fuzz/fuzz_link.c, tests/prove/link_decode.c). An unknown type decodes nothing. */
#ifndef RRR_TESTS_LINK_PAYLOADS_H
#define RRR_TESTS_LINK_PAYLOADS_H

#include "io/link.h"

static inline void link_payload_decode(uint8_t type, const uint8_t *p, size_t len)
{
    link_joints_t j;
    link_voltages_t v;
    rrr_telemetry_frame_t f;
    rrr_cmd_t c;
    link_ack_t a;
    switch (type) {
    case LINK_JOINTS: (void)link_get_joints(p, len, &j); break;
    case LINK_VOLTAGES: (void)link_get_voltages(p, len, &v); break;
    case LINK_TELEMETRY: (void)link_get_telemetry(p, len, &f); break;
    case LINK_COMMAND: (void)link_get_command(p, len, &c); break;
    case LINK_ACK: (void)link_get_ack(p, len, &a); break;
    default: break;
    }
}

#endif
