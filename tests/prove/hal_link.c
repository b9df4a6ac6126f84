/* hal_link.c - make prove: the HAL over a serial link (firmware/io/hal_link.c, what a board behind a
 * bench PC runs; apps/rrr_hil_board.c) in the fixed-point build, against a port whose every
 * answer is any value its contract (hal_link.h, link_port_t) allows: a read of any count of any
 * bytes up to what was asked, or a failure; a write that succeeds or fails; any time. From any
 * configuration (counts per revolution, home counts, timeout, telemetry rate) hal_link_init
 * accepts, each of the HAL's operations in any order, any number of times: wait for the tick
 * (frames, commands and garbage), read the joints, write any voltages, disable, send any
 * telemetry frame, apply the commands received (with any result).
 * Eva must find no run-time error: no out-of-bounds access, overflow, invalid shift, division
 * by zero or uninitialised read, whatever the bytes and the time. */
#include "__fc_builtin.h"
#include "io/hal_link.h"
#include "runtime/telemetry.h"

static int port_write(void *ctx, const uint8_t *p, size_t n)
{
    (void)ctx, (void)p, (void)n;
    return Frama_C_interval(-1, 0);
}

static int port_read(void *ctx, uint8_t *p, size_t cap)
{
    (void)ctx;
    if (Frama_C_interval(0, 1))
        return Frama_C_interval(INT32_MIN, -1); /* the port failed */
    const size_t n = Frama_C_size_t_interval(0, cap);
    Frama_C_make_unknown((char *)p, n);
    return (int)n;
}

static uint64_t port_time(void *ctx)
{
    (void)ctx;
    return Frama_C_unsigned_long_long_interval(0, UINT64_MAX);
}

static rrr_err_t apply(void *rt, const rrr_cmd_t *cmd)
{
    (void)rt, (void)cmd;
    return (rrr_err_t)Frama_C_interval(0, 64);
}

int main(void)
{
    static hal_link_t h;
    hal_link_config_t cfg;
    Frama_C_make_unknown((char *)&cfg, sizeof cfg);
    const link_port_t port = {NULL, port_write, port_read, port_time};
    if (hal_link_init(&h, &cfg, &port) != RRR_OK)
        return 1;
    const rrr_hal_t hal = hal_link_bind(&h);
    while (Frama_C_interval(0, 1)) {
        switch (Frama_C_interval(0, 5)) {
        case 0: (void)hal.wait_tick(hal.ctx); break;
        case 1: {
            hal_joints_t j;
            (void)hal.read_joints(hal.ctx, &j);
            break;
        }
        case 2: {
            real_t u[HAL_NJOINT];
            Frama_C_make_unknown((char *)u, sizeof u);
            (void)hal.write_voltages(hal.ctx, u);
            break;
        }
        case 3: hal.disable_outputs(hal.ctx); break;
        case 4: {
            rrr_telemetry_frame_t f;
            Frama_C_make_unknown((char *)&f, sizeof f);
            hal.telemetry(hal.ctx, &f);
            break;
        }
        default: hal_link_commands(&h, NULL, apply); break;
        }
        Frama_C_show_each_reached(h.frames_sent); /* prove.sh: the operations were analysed */
    }
    return 0;
}
