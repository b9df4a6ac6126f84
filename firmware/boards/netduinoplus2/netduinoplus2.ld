/* The QEMU images on netduinoplus2 (an STM32F405): the whole 1 MiB of flash (they carry the
 * plant), 128 KiB of SRAM as on the real part. The board image's own script keeps to the first
 * two sectors (firmware/boards/stm32f405/stm32f405.ld). */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
_min_stack = 0x2000;

INCLUDE firmware/platform/cortex_m/sections.ld
