# ST's Nucleo-F446RE: its description, its linker script (the image in flash sectors 0 and 1,
# the configuration in 2 and 3, as on the F405).
BOARD_DESC := board_nucleo_f446re
BOARD_LD := firmware/boards/nucleo_f446re/nucleo_f446re.ld
