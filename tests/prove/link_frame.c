/* link_frame.c - make prove: the link's frame level in the fixed-point build, what a board and
 * the bench do with the bytes a port delivers: link_unpack (the COBS decoder, the length, the
 * version and the CRC) on any wire frame of any length up to LINK_MAX_WIRE, and the byte
 * receiver link_rx_byte on any number of any bytes, each frame it completes given to its
 * type's payload decoder (tests/link_payloads.h, the fuzzer's dispatcher).
 * Eva must find no run-time error: no out-of-bounds access, overflow, invalid shift or
 * uninitialised read, and no non-finite float, whatever the bytes.
 * What Eva cannot hold is the relation between a decoded length and the bytes written before
 * it: link.c zeroes its decode buffer and the receiver's, and the payload buffer here is
 * zeroed, so that reading a byte the decoder did not write is an error this harness does not
 * show; that each decoder reads no byte past its length is link_decode.c's, and tests/test_link.c
 * and make fuzz test the rest. */
#include "__fc_builtin.h"
#include "../link_payloads.h"

static uint8_t any_byte(void) { return Frama_C_unsigned_char_interval(0, 255); }

static uint8_t payload[LINK_MAX_PAYLOAD]; /* zeroed (above) */

/* one byte into the receiver; a frame it completes through its decoder (the outputs fresh at
 * each byte, so that only the receiver's return can say they were written) */
static void receive(link_rx_t *rx)
{
    uint8_t type;
    uint16_t seq;
    size_t len;
    if (link_rx_byte(rx, any_byte(), &type, &seq, payload, &len)) {
        link_payload_decode(type, payload, len);
        Frama_C_show_each_reached(len); /* prove.sh: a frame was received */
    }
}

int main(void)
{
    /* one wire frame: any length up to the receiver's buffer, any bytes */
    uint8_t wire[LINK_MAX_WIRE];
    Frama_C_make_unknown((char *)wire, sizeof wire);
    uint8_t type;
    uint16_t seq;
    size_t len;
    if (link_unpack(wire, Frama_C_size_t_interval(0, LINK_MAX_WIRE), &type, &seq, payload, &len) == RRR_OK)
        link_payload_decode(type, payload, len);
    /* the receiver: any number of any bytes, a frame ending at each zero */
    static link_rx_t rx;
    link_rx_init(&rx);
    /* what the receiver keeps (link_rx_byte), which Eva proves at each step and widens to */
    /*@ loop invariant rx.n <= LINK_MAX_WIRE; */
    while (Frama_C_interval(0, 1))
        receive(&rx);
    return 0;
}
