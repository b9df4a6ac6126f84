/* mcu_counter.c - the instruction counter of the emulated MPS2 AN385 (Cortex-M3): CMSDK APB TIMER0 at
 * 0x40000000 [ARM DDI 0479, 3.4], a 32-bit down-counter at the 25 MHz peripheral clock.
 * Under -icount shift=0 a guest instruction is 1 ns of virtual time, so the timer counts
 * once per 40 instructions: this counter's resolution is 40 instructions. */
#include "mcu/mcu_plant_hal.h"

#define TIMER0_CTRL (*(volatile uint32_t *)0x40000000u)
#define TIMER0_VALUE (*(volatile uint32_t *)0x40000004u)
#define TIMER0_RELOAD (*(volatile uint32_t *)0x40000008u)
#define NS_PER_COUNT 40u /* 25 MHz */

void mcu_counter_start(void)
{
    TIMER0_CTRL = 0u;
    TIMER0_RELOAD = 0xFFFFFFFFu;
    TIMER0_VALUE = 0xFFFFFFFFu;
    TIMER0_CTRL = 1u; /* enable, internal clock */
}

uint32_t mcu_instructions(void) { return (0xFFFFFFFFu - TIMER0_VALUE) * NS_PER_COUNT; }
