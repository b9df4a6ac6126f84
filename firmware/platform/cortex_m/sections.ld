/* The sections every board's image has (INCLUDEd by the boards' linker scripts after their
 * MEMORY): the vector table first, code and constants in FLASH, .data loaded from FLASH into
 * RAM, .bss, and a check that _min_stack bytes of stack remain. Symbols for crt_init.h. */
SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    .text : {
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : {
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM
    ._stack_check (NOLOAD) : {
        . = . + _min_stack;
    } > RAM
}
