/* link_decode.c - make prove: each payload decoder of the link (link_get_joints, _voltages,
 * _telemetry, _command, _ack: what a board and the bench decode from the wire, the command
 * decoder among them) on any payload the link carries, REAL=fixed (the build of a board
 * without an FPU): every other length up to LINK_MAX_PAYLOAD refused without a byte read, and
 * its own length with every byte value at every position.
 * Eva must find no run-time error (no out-of-bounds access, overflow, invalid shift or
 * uninitialised read) and no non-finite float: bytes that spell a NaN or an infinity in
 * binary32 or binary64 are sorted out on their bits before any float is formed (link.c getf,
 * getd), so Eva's default special-float alarms stay on.
 * The frame level (link_unpack, the COBS decoder, the byte receiver) is link_frame.c's. */
#include "__fc_builtin.h"
#include "../link_payloads.h"

/* The length the decoder of `type` accepts: what its encoder writes (not restated here). */
static size_t accepted_length(uint8_t type)
{
    static uint8_t out[LINK_MAX_PAYLOAD];
    static const link_joints_t j;
    static const link_voltages_t v;
    static const rrr_telemetry_frame_t f;
    static const rrr_cmd_t c;
    static const link_ack_t a;
    switch (type) {
    case LINK_JOINTS: return link_put_joints(&j, out);
    case LINK_VOLTAGES: return link_put_voltages(&v, out);
    case LINK_TELEMETRY: return link_put_telemetry(&f, out);
    case LINK_COMMAND: return link_put_command(&c, out);
    default: return link_put_ack(&a, out);
    }
}

static void decoder(uint8_t type)
{
    const size_t n = accepted_length(type);
    /* any other length: refused before any byte is read (the buffer is uninitialised, so a
     * read is an alarm) */
    uint8_t none[LINK_MAX_PAYLOAD];
    link_payload_decode(type, none, Frama_C_size_t_interval(0, n - 1u));
    link_payload_decode(type, none, Frama_C_size_t_interval(n + 1u, LINK_MAX_PAYLOAD));
    /* its own length: any byte at every position, and nothing read past the length */
    uint8_t payload[LINK_MAX_PAYLOAD];
    Frama_C_make_unknown((char *)payload, n);
    link_payload_decode(type, payload, n);
    Frama_C_show_each_reached(n); /* prove.sh: the decoders were analysed */
}

int main(void)
{
    for (uint8_t t = LINK_JOINTS; t <= LINK_ACK; t++)
        decoder(t);
    return 0;
}
