/* board_flash.c - the configuration's two flash sectors (board_hal.h, firmware/io/config_store.h)
 * through the F4 flash controller [RM0090 3.6, RM0390 3.6]: sectors 2 and 3, 16 KiB each at 0x08008000
 * and 0x0800C000, programmed a word at a time (PSIZE x32, for 2.7 to 3.6 V). Every wait is
 * bounded; a controller error or a timeout fails the operation (the save then reports it and
 * the other sector is untouched). Set-up and command code: built for size. */
#include "platform/stm32f4/board_hal.h"

#include "platform/stm32f4/regs.h"

#define SECTOR0 2u /* the first of the two sectors */
static const uint32_t BASE[2] = {0x08008000u, 0x0800C000u};
#define SR_ERRORS ((1u << 1) | (1u << 4) | (1u << 5) | (1u << 6) | (1u << 7))

static int idle(void)
{
    for (uint32_t n = 0; n < 10000000u; n++) /* a sector erase takes up to 2 s at 168 MHz */
        if (!(FLASH_SR & (1u << 16)))
            return (FLASH_SR & SR_ERRORS) ? -1 : 0;
    return -1;
}

static void unlock(void)
{
    if (FLASH_CR & (1u << 31)) {
        FLASH_KEYR = 0x45670123u;
        FLASH_KEYR = 0xCDEF89ABu;
    }
    FLASH_SR = SR_ERRORS; /* the error flags clear by writing 1 */
}

static int f_erase(void *ctx, int s)
{
    (void)ctx;
    unlock();
    if (idle())
        return -1;
    FLASH_CR = (2u << 8) | ((SECTOR0 + (uint32_t)s) << 3) | (1u << 1); /* PSIZE x32, SNB, SER */
    FLASH_CR |= 1u << 16;                                               /* STRT */
    const int r = idle();
    FLASH_CR = 1u << 31; /* LOCK */
    return r;
}

static int f_program(void *ctx, int s, uint32_t off, const uint8_t *p, uint32_t n)
{
    (void)ctx;
    if ((off | n) & 3u)
        return -1;
    unlock();
    int r = idle();
    for (uint32_t w = 0; w < n && r == 0; w += 4) {
        FLASH_CR = (2u << 8) | 1u; /* PSIZE x32, PG */
        REG32(BASE[s] + off + w) = (uint32_t)p[w] | ((uint32_t)p[w + 1] << 8) | ((uint32_t)p[w + 2] << 16) |
                                   ((uint32_t)p[w + 3] << 24);
        r = idle();
    }
    FLASH_CR = 1u << 31; /* LOCK */
    return r;
}

static const uint8_t *f_read(void *ctx, int s)
{
    (void)ctx;
    return FLASH_BYTES(BASE[s]);
}

rrr_flash_t board_flash(void)
{
    rrr_flash_t f = {NULL, f_erase, f_program, f_read};
    return f;
}
