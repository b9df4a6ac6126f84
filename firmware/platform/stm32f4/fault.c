/* fault.c - the board's outputs off at once, for the fault handlers (startup.c) and a start-up
 * that cannot go on: no clock, no configuration. Registers only: it must work from any state,
 * before board_init too (a write to a peripheral whose clock is off does nothing). */
#include "platform/stm32f4/board_hal.h"
#include "platform/stm32f4/regs.h"

void board_outputs_safe(void)
{
    GPIO_BSRR(GPIOB_BASE) = 1u << (16 + 12); /* the bridge enable low, first */
    TIM_BDTR(TIM1_BASE) &= ~(1u << 15);      /* TIM1's outputs off (MOE) */
    TIM_CCR1(TIM1_BASE) = TIM_CCR2(TIM1_BASE) = TIM_CCR3(TIM1_BASE) = 0u;
}

void board_fault_stop(void)
{
    board_outputs_safe();
    for (;;) /* the watchdog, once started, resets the board from here */
        BOARD_HALT();
}
