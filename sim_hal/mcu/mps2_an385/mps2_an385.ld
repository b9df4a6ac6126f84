/* MPS2 AN385 as QEMU emulates it (mps2-an385): 4 MiB SSRAM1 at 0 for code, 4 MiB
 * SSRAM2/3 at 0x20000000 for data; linked for 256 KiB of data. */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4096K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
_min_stack = 0x2000;

INCLUDE firmware/platform/cortex_m/sections.ld
