/* libFuzzer target: every parser of the serial link (firmware/link.h). Any input must be
 * refused or decoded, never crash, hang or read out of bounds. */
#include <stddef.h>
#include <stdint.h>

#include "link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t type, pay[LINK_MAX_PAYLOAD], raw[LINK_MAX_RAW];
    uint16_t seq;
    size_t len;
    (void)link_cobs_decode(data, size, raw, sizeof raw);
    (void)link_unpack(data, size, &type, &seq, pay, &len);
    link_rx_t rx;
    link_rx_init(&rx);
    for (size_t i = 0; i < size; i++) {
        if (!link_rx_byte(&rx, data[i], &type, &seq, pay, &len))
            continue;
        link_joints_t j;
        link_voltages_t v;
        rrr_telemetry_frame_t f;
        rrr_cmd_t c;
        link_ack_t a;
        switch (type) {
        case LINK_JOINTS: (void)link_get_joints(pay, len, &j); break;
        case LINK_VOLTAGES: (void)link_get_voltages(pay, len, &v); break;
        case LINK_TELEMETRY: (void)link_get_telemetry(pay, len, &f); break;
        case LINK_COMMAND: (void)link_get_command(pay, len, &c); break;
        case LINK_ACK: (void)link_get_ack(pay, len, &a); break;
        default: break;
        }
    }
    /* the payload decoders on the raw input too */
    link_joints_t j;
    link_voltages_t v;
    rrr_telemetry_frame_t f;
    rrr_cmd_t c;
    link_ack_t a;
    (void)link_get_joints(data, size, &j);
    (void)link_get_voltages(data, size, &v);
    (void)link_get_telemetry(data, size, &f);
    (void)link_get_command(data, size, &c);
    (void)link_get_ack(data, size, &a);
    return 0;
}
