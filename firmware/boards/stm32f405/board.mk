# The STM32F405 board: its description, its linker script (the image in flash sectors 0 and 1,
# the configuration in 2 and 3).
BOARD_DESC := board_stm32f405
BOARD_LD := firmware/boards/stm32f405/stm32f405.ld
