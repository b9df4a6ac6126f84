/* mcu_counter_stm32f405.c - the instruction counter of the emulated STM32F405: TIM2 free-running with prescaler 0,
 * which QEMU clocks at 1 GHz of virtual time: one count per guest instruction under
 * -icount shift=0 [RM0090 18.4]. */
#include "platform/stm32f4/regs.h"
#include "mcu/mcu_plant_hal.h"

void mcu_counter_start(void)
{
    RCC_APB1ENR |= 1u << 0;
    TIM_PSC(TIM2_BASE) = 0u;
    TIM_ARR(TIM2_BASE) = 0xFFFFFFFFu;
    TIM_EGR(TIM2_BASE) = 1u;
    TIM_CR1(TIM2_BASE) = 1u;
}

uint32_t mcu_instructions(void) { return TIM_CNT(TIM2_BASE); }
