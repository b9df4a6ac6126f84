/* STM32F405: 1 MiB flash at 0x08000000; linked for 128 KiB of SRAM (SRAM1+SRAM2) at
 * 0x20000000, as on the real part (QEMU's netduinoplus2 has more). */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
_min_stack = 0x2000;

INCLUDE firmware/boards/sections.ld
