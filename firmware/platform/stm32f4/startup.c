/*
 * startup.c - reset and the vector table for the STM32F4 boards (Cortex-M4F).
 * The FPU is enabled through CPACR before any code that may use a float
 * register runs (the firmware is built with -mfloat-abi=hard).
 */
#include <stdint.h>

#include "platform/cortex_m/crt_init.h"
#include "platform/stm32f4/board_hal.h"
#include "platform/stm32f4/regs.h"

void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
void USART2_IRQHandler(void) __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler(void) __attribute__((weak, alias("Default_Handler")));

/* Newlib's init hooks, unused with -nostartfiles: their names are newlib's. */
void _init(void);   // NOLINT(bugprone-reserved-identifier)
void _fini(void);   // NOLINT(bugprone-reserved-identifier)
void _init(void) {} // NOLINT(bugprone-reserved-identifier)
void _fini(void) {} // NOLINT(bugprone-reserved-identifier)

__attribute__((naked, noreturn)) void Reset_Handler(void)
{
    /* CP10 and CP11 full access: the FPU, before anything else [ARMv7-M B3.2.20] */
    __asm volatile("ldr r0, =0xE000ED88\n"
                   "ldr r1, [r0]\n"
                   "orr r1, r1, #(0xF << 20)\n"
                   "str r1, [r0]\n"
                   "dsb\n"
                   "isb\n"
                   "b reset_c\n");
}

__attribute__((noreturn, used)) void reset_c(void);
__attribute__((noreturn, used)) void reset_c(void) { crt_init_and_run(); }

/* Every fault (HardFault, NMI, an unexpected interrupt): the bridges off first, then wait for
 * the watchdog's reset (fault.c). */
void Default_Handler(void) { board_fault_stop(); }

/* [RM0090 10.2, table 61; RM0390 10.2]: 16 system entries then the interrupts, 82 on the F405
 * and 97 on the F446: the longer table serves both (the entries past a chip's last are never
 * taken). */
__attribute__((section(".isr_vector"), used)) void (*const vector_table[16 + 97])(void) = {
    (void (*)(void))(uintptr_t)&_estack,
    Reset_Handler,
    Default_Handler,   /* NMI */
    HardFault_Handler, /* HardFault */
    Default_Handler,   /* MemManage */
    Default_Handler,   /* BusFault */
    Default_Handler,   /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMon */
    0,
    Default_Handler, /* PendSV */
    SysTick_Handler,
    [16 + IRQ_USART2] = USART2_IRQHandler,
};
