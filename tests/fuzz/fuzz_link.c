/* libFuzzer target: every parser of the serial link (firmware/io/link.h). Any input must be
 * refused or decoded, never crash, hang or read out of bounds. */
#include <stddef.h>
#include <stdint.h>

#include "../link_payloads.h"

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
        if (link_rx_byte(&rx, data[i], &type, &seq, pay, &len))
            link_payload_decode(type, pay, len);
    }
    /* the payload decoders on the raw input too */
    for (uint8_t t = LINK_JOINTS; t <= LINK_ACK; t++)
        link_payload_decode(t, data, size);
    return 0;
}
