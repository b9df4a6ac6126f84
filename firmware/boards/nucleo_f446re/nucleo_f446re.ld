/* Nucleo-F446RE: of the 512 KiB of flash at 0x08000000 the image takes everything below
 * the last two 128 KiB sectors, 6 and 7, which hold the configuration record (board_flash.c); 128 KiB of SRAM
 * (SRAM1 + SRAM2) at 0x20000000. */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 256K /* up to sector 6, which holds the configuration */
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
_min_stack = 0x2000;

INCLUDE firmware/platform/cortex_m/sections.ld
