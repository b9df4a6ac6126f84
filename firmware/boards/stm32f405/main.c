/*
 * main.c - the control loop on an STM32F405 board. The robot is homed at the
 * paper's start pose; the loop boots disarmed (IDLE) and waits for a host: commands arrive
 * as COMMAND frames on USART2 RX and are answered with ACK frames (firmware/link.h).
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
        board_fault_stop();
    board_config_t bc = {RR(48.0), 100000, {0, 0, 0}, 1000u, 10u};
    for (int i = 0; i < 3; i++) /* homing put the counters at theta = home */
        bc.home_counts[i] = -(int32_t)(ik.theta[i] * RR(100000.0) / RR(6.28318530717958647692));
    if (board_init(&board, &bc) != 0)
        board_fault_stop(); /* no clock: the outputs stay off */
    rrr_hal_t hal = board_hal_bind(&board);
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    const real_t yhat0[6] = {ik.beta[0], ik.beta[1], ik.beta[2], home[0], home[1], home[2]};
    if (rrr_runtime_init(&rt, m, &cfg, &hal) != RRR_OK || rrr_runtime_set_estimate(&rt, yhat0) != RRR_OK)
        board_fault_stop();
    /* Boot disarmed: IDLE, the outputs off, until a host sends ARM. After a restart other than
     * at power-on (the watchdog, a brown-out, the reset pin) the fault is latched with the reset
     * flags: the host sees why and must CLEAR before it can arm. */
    if (!(board.reset_flags & BOARD_RESET_POWER_ON))
        rrr_runtime_trip(&rt, RRR_E_RESET, rr_from_int((long)(board.reset_flags >> 24)));
    for (;;) {
        (void)rrr_runtime_step(&rt);
        board_commands(&board, &rt, apply); /* at the tick boundary */
    }
}
