/*
 * startup.c - reset and the vector table for the MPS2 AN385 (Cortex-M3, no FPU), the
 * board QEMU emulates as mps2-an385: code in SSRAM1 at 0, data in SSRAM2/3 at
 * 0x20000000 (mps2_an385.ld). The fixed-point firmware runs here: nothing uses a
 * floating-point register (there are none); the simulated plant uses soft-float double.
 */
#include <stdint.h>

#include "platform/cortex_m/crt_init.h"

void Reset_Handler(void);
void Default_Handler(void);

/* Newlib's init hooks, unused with -nostartfiles: their names are newlib's. */
void _init(void);   // NOLINT(bugprone-reserved-identifier)
void _fini(void);   // NOLINT(bugprone-reserved-identifier)
void _init(void) {} // NOLINT(bugprone-reserved-identifier)
void _fini(void) {} // NOLINT(bugprone-reserved-identifier)

void Reset_Handler(void) { crt_init_and_run(); }

void Default_Handler(void)
{
    for (;;) {
    }
}

/* the 16 system entries of ARMv7-M [B1.5.3]; no interrupt is used */
__attribute__((section(".isr_vector"), used)) void (*const vector_table[16])(void) = {
    (void (*)(void))(uintptr_t)&_estack,
    Reset_Handler,
    Default_Handler, /* NMI */
    Default_Handler, /* HardFault */
    Default_Handler, /* MemManage */
    Default_Handler, /* BusFault */
    Default_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMon */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick */
};
