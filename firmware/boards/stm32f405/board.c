/* board.c - the STM32F405 motor-controller board: an 8 MHz crystal (the F4 platform's code,
 * firmware/platform/stm32f4, does the rest; the pins are in the README's table). */
#include "platform/stm32f4/board_hal.h"

const board_desc_t board_stm32f405 = {"stm32f405", 8000000u, 0, 10u}; /* 1 MiB: sectors 10, 11 */
