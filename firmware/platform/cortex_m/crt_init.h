/*
 * crt_init.h - what every board's reset does before main, shared by the boards' startup.c:
 * .data copied from its load address, .bss zeroed (the bounds are the linker script's
 * symbols), then main, then stay.
 */
#ifndef RRR_CRT_INIT_H
#define RRR_CRT_INIT_H

#include <stdint.h>

/* names the boards' linker scripts define */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack; // NOLINT(bugprone-reserved-identifier)
extern int main(void);

static inline __attribute__((noreturn)) void crt_init_and_run(void)
{
    /* the linker script's section bounds: comparing them is what they are for */
    uint32_t *src = &_sidata;
    // cppcheck-suppress comparePointers
    for (uint32_t *dst = &_sdata; dst < &_edata;)
        *dst++ = *src++;
    // cppcheck-suppress comparePointers
    for (uint32_t *dst = &_sbss; dst < &_ebss;)
        *dst++ = 0;
    (void)main();
    for (;;) {
    }
}

#endif
