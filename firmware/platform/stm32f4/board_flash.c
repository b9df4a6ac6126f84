/* board_flash.c - the configuration's two flash sectors (board_hal.h, firmware/io/config_store.h)
 * through the F4 flash controller [RM0090 3.6, RM0390 3.6]: the chip's last two, 128 KiB each
 * (the board's config_sector and the next: 10 and 11 of an F405's 1 MiB, 6 and 7 of an F446's
 * 512 KiB), so that the image has the flash below them in one piece and reflashing it never
 * erases the configuration. Programmed a word at a time (PSIZE x32, for 2.7 to 3.6 V). Every
 * wait is bounded; a controller error or a timeout fails the operation (the save then reports
 * it and the other sector is untouched). Set-up and command code: built for size. */
#include "platform/stm32f4/board_hal.h"

#include "platform/stm32f4/regs.h"

/* where sector n >= 5 starts: the F4's sectors 0..3 are 16 KiB, 4 is 64 KiB, then 128 KiB each */
static uint32_t base(const board_desc_t *d, int s)
{
    return 0x08020000u + (d->config_sector + (uint32_t)s - 5u) * 0x20000u;
}
#define SR_ERRORS ((1u << 1) | (1u << 4) | (1u << 5) | (1u << 6) | (1u << 7))

static int idle(void)
{
    for (uint32_t n = 0; n < 100000000u; n++) /* a 128 KiB erase: up to 2 s (DS8626 table 42) */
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
    const board_desc_t *d = ctx;
    unlock();
    if (idle())
        return -1;
    FLASH_CR = (2u << 8) | ((d->config_sector + (uint32_t)s) << 3) | (1u << 1); /* PSIZE x32, SNB, SER */
    FLASH_CR |= 1u << 16;                                                       /* STRT */
    const int r = idle();
    FLASH_CR = 1u << 31; /* LOCK */
    return r;
}

static int f_program(void *ctx, int s, uint32_t off, const uint8_t *p, uint32_t n)
{
    const uint32_t at = base(ctx, s) + off;
    if ((off | n) & 3u)
        return -1;
    unlock();
    int r = idle();
    for (uint32_t w = 0; w < n && r == 0; w += 4) {
        FLASH_CR = (2u << 8) | 1u; /* PSIZE x32, PG */
        REG32(at + w) =
            (uint32_t)p[w] | ((uint32_t)p[w + 1] << 8) | ((uint32_t)p[w + 2] << 16) | ((uint32_t)p[w + 3] << 24);
        r = idle();
    }
    FLASH_CR = 1u << 31; /* LOCK */
    return r;
}

static const uint8_t *f_read(void *ctx, int s) { return FLASH_BYTES(base(ctx, s)); }

rrr_flash_t board_flash(const board_desc_t *d)
{
    rrr_flash_t f = {(void *)(uintptr_t)d, f_erase, f_program, f_read};
    return f;
}
