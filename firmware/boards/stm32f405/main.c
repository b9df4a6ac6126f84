/*
 * main.c - the control loop on an STM32F405 board. The robot is homed at the
 * paper's start pose; the loop arms and holds it; commands arrive as COMMAND frames
 * on USART2 RX and are answered with ACK frames (firmware/link.h).
 */
#if defined(RRR_REAL_FIXED)
#error "the STM32F405 board builds with REAL=float (the fixed-point target is firmware/emulation/mps2_an385)"
#endif
#include "board_hal.h"
#include "runtime.h"

static board_t board;
static rrr_runtime_t rt;

void SysTick_Handler(void) { board_systick_isr(&board); }
static rrr_err_t apply(void *r, const rrr_cmd_t *cmd) { return rrr_runtime_command(r, cmd); }
void USART2_IRQHandler(void) { board_usart2_isr(&board); }

int main(void)
{
    const rrr_model_t *m = &rrr_model_paper;
    const real_t home[3] = {RR(0.36), RR(0.38), RR(0.2)};
    rrr_ik_t ik;
    if (rrr_kin_ik(m, home, 0, 0, &ik) != RRR_OK)
        for (;;) {
        }
    board_config_t bc = {RR(48.0), 100000, {0, 0, 0}, 1000u, 10u};
    for (int i = 0; i < 3; i++) /* homing put the counters at theta = home */
        bc.home_counts[i] = -(int32_t)(ik.theta[i] * RR(100000.0) / RR(6.28318530717958647692));
    board_init(&board, &bc);
    rrr_hal_t hal = board_hal_bind(&board);
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    const real_t yhat0[6] = {ik.beta[0], ik.beta[1], ik.beta[2], home[0], home[1], home[2]};
    rrr_traj_spec_t hold = {RRR_TRAJ_HOLD, {RR(0.0)}, {home[0], home[1], home[2]}, RR(0.0), {RR(0.0)}, RR(0.0),
                            RR(0.0), RR(0.0), RR(0.0)};
    if (rrr_runtime_init(&rt, m, &cfg, &hal) != RRR_OK || rrr_runtime_start(&rt, &hold, yhat0) != RRR_OK)
        for (;;) {
        }
    for (;;) {
        (void)rrr_runtime_step(&rt);
        board_commands(&board, &rt, apply); /* at the tick boundary */
    }
}
