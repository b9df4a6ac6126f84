/* semihost.h - ARM semihosting for the emulated runs (bkpt 0xAB, op in r0, argument in r1). */
#ifndef RRR_SEMIHOST_H
#define RRR_SEMIHOST_H

#include <stdint.h>

static inline int semihost(int op, const void *arg)
{
    register int r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* SYS_WRITE0: a NUL-terminated string to the host's stdout. */
static inline void semihost_puts(const char *s) { (void)semihost(0x04, s); }

/* SYS_EXIT_EXTENDED (ADP_Stopped_ApplicationExit, code): QEMU exits with code. */
static inline void semihost_exit(int code)
{
    const uint32_t block[2] = {0x20026u, (uint32_t)code};
    (void)semihost(0x20, block);
    for (;;) {
    }
}

#endif
