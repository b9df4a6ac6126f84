/* board.c - ST's Nucleo-64 with an STM32F446RE: no crystal fitted (X3), the ST-LINK's 8 MHz MCO
 * on OSC_IN in bypass. The same pins as the F405 board, on the Arduino and morpho headers
 * (the README's table); USART2 is the ST-LINK's virtual COM port, so the telemetry and the
 * commands travel over the programming cable. */
#include "platform/stm32f4/board_hal.h"

const board_desc_t board_nucleo_f446re = {"nucleo_f446re", 8000000u, 1, 6u}; /* 512 KiB: sectors 6, 7 */
