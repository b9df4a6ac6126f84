/*
 * board_hal.h - the HAL of an STM32F4 motor-controller board (the F4 platform's code; a board
 * is a folder beside this one with its description, board.c, its linker script and board.mk):
 *   encoders  TIM2 (PA0/PA1, 32-bit), TIM3 (PA6/PA7), TIM4 (PB6/PB7) in encoder mode 3
 *   index     a referenced robot's (has_index): each encoder's index pulse on its timer's
 *             channel 3 in input capture, CNT latched on the rising edge: TIM2_CH3 on PB10
 *             (AF1), TIM3_CH3 on PC8 (AF2), TIM4_CH3 on PB8 (AF2), the same on the F405 and
 *             the F446 (DS8626 table 9, DS10693 table 11: no clash with the pins below)
 *   bridges   TIM1 CH1..3 (PA8, PA9, PA10) center-aligned PWM at 20 kHz, direction
 *             PB0..PB2 (sign-magnitude), bridge enable PB12
 *   tick      SysTick at the configured rate; wait_tick busy-waits on its flag
 *   telemetry USART2 TX (PA2) at 2 Mbaud, COBS frames (firmware/io/link.h), interrupt-driven
 *   watchdog  IWDG, about 10 ms; and the outputs' own: SysTick cuts the bridges when the loop
 *             has missed more boundaries than it may while they drive
 * Boot: the bridge enable driven low (with its pull-down) before anything else, the reset
 * cause kept (reset_flags), the drive frozen while a debugger halts the core.
 */
#ifndef RRR_BOARD_HAL_H
#define RRR_BOARD_HAL_H

#include <stdint.h>

#include "runtime/command.h"
#include "io/config_store.h"
#include "hal.h"
#include "io/link.h"

/* What differs between the boards of the family (firmware/boards/<board>/board.c). */
typedef struct {
    const char *name;       /* the folder's name, BOARD= in make */
    uint32_t hse_hz;        /* the HSE clock: a crystal, or an external clock in bypass */
    int hse_bypass;         /* 1: an external clock on OSC_IN (a Nucleo's ST-LINK MCO), no crystal */
    uint32_t config_sector; /* the first of the configuration's two flash sectors (board_flash.c):
                               the chip's last two, 128 KiB each, after the image */
} board_desc_t;

extern const board_desc_t board_stm32f405, board_nucleo_f446re;

typedef struct {
    real_t supply;          /* bridge supply [V] */
    int32_t counts_per_rev; /* per joint revolution */
    int32_t home_counts[3]; /* counter value at theta = 0 (main.c: 0, JIG or homing references) */
    uint32_t tick_hz;
    uint32_t telemetry_every; /* send every Nth frame */
    int has_index;            /* 1: the robot homes (its file's referencing): the index inputs captured */
} board_config_t;

typedef struct {
    board_config_t cfg;
    volatile uint32_t tick_flags; /* incremented by SysTick */
    /* the output watchdog (board_systick_isr): SysTick cuts the bridges once more than cut_after
       flags wait while they drive (the runtime's missed_max + 1), and write_voltages refuses with
       HAL_E_WATCHDOG until disable_outputs */
    uint32_t cut_after;
    volatile uint8_t driving, cut;
    uint16_t last16[2]; /* TIM3, TIM4 16-bit counters, extended in software */
    int32_t pos[3];
    /* the index capture (has_index): the count latched at the last edge, on pos's scale, and the
       edges since power-up (hal.h, version 2) */
    int32_t index_count[3];
    uint32_t index_edges[3];
    uint32_t cyc_hi, cyc_last; /* DWT cycle counter extended to 64 bits */
    uint8_t tx[4096];
    volatile uint32_t tx_head, tx_tail;
    uint32_t tx_dropped, frames;
    uint16_t tx_seq;
    uint8_t rx[512]; /* USART2 RX ring, filled by the interrupt */
    volatile uint32_t rx_head;
    uint32_t rx_tail, rx_overrun;
    link_rx_t link_rx;
    uint32_t reset_flags;   /* RCC_CSR's reset flags at boot (bits 24..31), then cleared */
    uint8_t dir[3];         /* the direction pins as last written (1: negative) */
    real_t u_out[3];        /* the voltages the duties apply (applied_voltages) [V] */
    uint32_t uart_overruns; /* USART2 ORE: bytes the receiver lost */
} board_t;

#define BOARD_CORE_HZ 168000000u        /* every board of the family runs its core at 168 MHz */
#define PWM_ARR 4200u                   /* TIM1's period: 168 MHz / (2 * 4200) = 20 kHz, center-aligned */
#define BOARD_RESET_POWER_ON (1u << 27) /* PORRSTF */

/* The bridge enable driven low with its pull-down, pull-downs on the PWM lines: the first thing
 * a board does after reset (board_init does it too). */
void board_pins_safe(void);
/* The bridge enable low, the reset cause, then clocks (d's HSE -> PLL 168 MHz), pins, timers,
 * USART, SysTick, IWDG. 0, or -1 when the crystal or the PLL does not start (the outputs stay
 * off: the caller stops, board_fault_stop). */
int board_init(board_t *b, const board_desc_t *d, const board_config_t *cfg);
/* The configuration's two flash sectors (board_flash.c: the board's config_sector and the next). */
rrr_flash_t board_flash(const board_desc_t *d);
/* The watchdog's period: 1 for a save (a sector erase stalls the core up to 2 s; the outputs
 * are off), 0 for the loop's (about 10 ms). */
void board_watchdog_period(int erase);
/* The bridges off at once from any state (fault.c): the enable low, TIM1's MOE off, no duty. */
void board_outputs_safe(void);
/* board_outputs_safe, then wait for the watchdog (or forever, before it runs). */
void board_fault_stop(void) __attribute__((noreturn));
rrr_hal_t board_hal_bind(board_t *b);
void board_systick_isr(board_t *b);
void board_usart2_isr(board_t *b);
/* At a tick boundary: decode the command frames received on USART2 RX (PA3), apply each
 * through apply and answer it with an ACK frame on the telemetry stream. */
void board_commands(board_t *b, void *rt, rrr_err_t (*apply)(void *rt, const rrr_cmd_t *cmd));

/* The board's program (main.c): the pins safe, the jig's pose (a robot without referencing), the
 * configuration kept in flash, board_init, the runtime booted disarmed (BOOT until HOME for a
 * referenced robot), then the loop (a tick, the commands at its boundary),
 * never returning. The target's reset handler runs it through main; the register simulation
 * calls it directly and leaves it through regsim_exit. */
void board_main(void) __attribute__((noreturn));
/* main.c's runtime, read only: what a debugger shows (and the simulation's CSV rows). */
struct rrr_runtime;
extern const struct rrr_runtime *const board_runtime;
#if defined(RRR_BOARD_SIM)
/* The register simulation's board: the description board_main runs (default BOARD_DESC's). */
extern const board_desc_t *board_sim_desc;
/* The referencing board_main runs (default the built one, rrr_built_homing), and the wiring
 * (default rrr_built_wiring). */
extern const rrr_homing_config_t *board_sim_homing;
extern const rrr_wiring_t *board_sim_wiring;
#endif

#endif
