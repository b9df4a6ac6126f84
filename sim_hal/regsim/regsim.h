/*
 * regsim.h - the STM32F405 board's own code (firmware/platform/stm32f4: board_hal.c, main.c)
 * run on the host against simulated peripheral registers and the C plant.
 *
 * Built with -DRRR_BOARD_SIM, regs.h turns every register access REG32(addr) into
 * *regsim_reg(addr) and the board's idle point BOARD_IDLE() into regsim_idle(). Each access
 * first settles the effects of the writes before it (a register file does not see writes as
 * they happen: a write is noticed at the next access, by comparing the register with what the
 * model last put there), then checks that the peripheral's clock is enabled in RCC. The idle
 * point is where simulated time passes: the plant runs one tick with the voltages the PWM,
 * direction and enable pins give, the encoder timers follow the joints (16-bit wrap on TIM3
 * and TIM4), SysTick and USART2 raise their handlers, the watchdog counts.
 *
 * Models (RM0090): RCC (HSE, PLL and SWS ready at once; the enable bits gate every block),
 * GPIOA/B/C (MODER, PUPDR, BSRR into ODR), TIM1 (CCR1..3 over ARR, MOE, CEN) with the
 * direction pins PB0..2 and the bridge enable PB12, TIM2/3/4 in encoder mode (a write to CNT
 * re-bases the count) with the index on channel 3 (has_index: an edge where the motor's angle
 * crosses an index position, as sim_hal's, latches the count in CCR3 and sets CC3IF in SR, or
 * CC3OF as well when CC3IF was still set or more than one edge came in a tick; only with CH3 in
 * input capture on TI3, CC3S = 01 and CC3E, rising edge, and its pin PB10, PC8 or PB8 in AF1, AF2,
 * AF2; reading CCR3 clears CC3IF, writing SR's flags 0 clears them), SysTick at RVR + 1 core cycles, DWT_CYCCNT from simulated time, IWDG
 * (LSI 32 kHz / 4 / (RLR + 1); expiry resets the board: the bridges go off, the run ends
 * through regsim_exit), USART2 at 2 Mbaud (200 bytes a millisecond each way).
 */
#ifndef RRR_REGSIM_H
#define RRR_REGSIM_H

#include <stddef.h>
#include <stdint.h>

#include "plant.h"
#include "sim_hal.h" /* sim_fault_t: the faults a run can inject */

#define REGSIM_TX_MAX 65536
#define REGSIM_RX_MAX 4096

typedef struct {
    double supply;          /* the bridges' supply [V] */
    int32_t counts_per_rev; /* encoder counts per joint revolution */
    double tick_s;          /* the plant's hold time between two SysTick interrupts [s] (1 / tick rate) */
    double plant_step;      /* RK4 step [s], a divisor of tick_s */
    double end_at;          /* the run ends at this simulated time [s] (regsim_exit(REGSIM_END)) */
    /* faults */
    double stall_at;        /* from this time on the board's code never runs again (a hung loop) (< 0: never) */
    double fault_at;        /* at this time a fault exception: regsim_fault_handler runs (< 0: never) */
    int hse_dead;           /* 1: the crystal never starts (HSERDY stays 0) */
    int hse_external;       /* 1: no crystal, an external clock on OSC_IN (a Nucleo's ST-LINK MCO): the HSE
                               starts only in bypass (HSEBYP); 0: a crystal, which does not start in bypass */
    uint32_t hold_off_apb1; /* RCC_APB1ENR bits the model refuses to set (a clock left off) */
    /* from fault_spec_parse: encoder-stuck, encoder-glitch=N, motor-open, index-dead and
     * overrun=MS are modelled (the counter of that joint's timer frozen or jumped, the motor's
     * leads open, the index pulse gone, the board's code kept from running for MS while SysTick
     * goes on) */
    sim_fault_t faults[SIM_MAX_FAULTS];
    int nfaults;
    long flash_cut_at;     /* the power goes at this flash step (an erase or a word) since power-on,
                              the step half done (< 0: never) */
    uint32_t flash_sector; /* the board's first configuration sector (board_desc_t), of the F4's map
                              (0..3: 16 KiB from 0x08000000, 4: 64 KiB, 5..11: 128 KiB); the
                              second follows it and is as large */
    double flash_erase_s;  /* how long a sector erase stalls the core, the watchdog running on [s]
                              (0: the F405's worst case at x32 for the sector's size, DS8626 table
                              42: 0.5 s for 16 KiB, 1.1 s for 64 KiB, 2 s for 128 KiB; judged
                              against the watchdog, simulated time does not pass by it) */
    double lsi_hz;         /* the watchdog's clock [Hz] (0: 32 kHz; an F4's LSI is 17 to 47 kHz) */
    /* The index pulses (sim_hal_config_t's, robot_to_sim_encoders): one per index_period[j]
     * [rad] of joint j's motor angle, at index_angle[j] + k index_period[j], a quarter count
     * wide, met from below at its lower end, from above at its upper end (index_from_above[j]: 1
     * when index_angle is its upper end). 0: no index wired (the capture never fires). */
    int has_index;
    double index_angle[3], index_period[3];
    int index_from_above[3];
    /* The wiring's truth (sim_hal_config_t's signs, robot_to_sim_encoders): 1 where joint j's
     * motor's leads are the other way round (the plant's torque reverses) or its encoder's A and B
     * (its timer counts down as the motor's angle rises); 0, the normal way */
    int motor_reversed[3], encoder_reversed[3];
} regsim_config_t;

typedef struct {
    regsim_config_t cfg;
    plant_t plant;
    double t;       /* simulated time [s] */
    uint64_t ticks; /* SysTick interrupts raised */
    /* the errors the model caught (the first of each kind is kept in text) */
    unsigned clock_errors, unmapped_errors;
    char first_error[160];
    /* the watchdog */
    int iwdg_running;
    double iwdg_deadline; /* when it resets without a reload [s] */
    int reset;            /* 1 once the watchdog reset the board (until regsim_reboot) */
    double reset_at;      /* the last reset's time [s] */
    unsigned resets;      /* watchdog resets so far */
    /* the encoders: count = plant count - base (per timer) */
    int64_t enc_base[3];
    uint32_t enc_shadow[3];
    /* the index: the period each motor angle is in, the timers' SR as the model last left it,
       and the edges the pulses gave (captured or not: the truth, for a test) */
    int64_t index_k[3];
    uint32_t tim_sr[3];
    uint32_t index_edges[3];
    /* USART2 */
    uint8_t tx[REGSIM_TX_MAX];
    size_t ntx;
    uint8_t rx[REGSIM_RX_MAX];
    size_t nrx, rx_pos;
    /* what the model put in registers, to notice the board's writes */
    uint32_t dr_shadow;
    /* the voltages the bridges applied over the last tick [V], and when they were last on */
    double u[3];
    int bridges_on;
    uint64_t bridges_on_ticks; /* ticks with the bridge enable high */
    double bridges_off_since;
    int moe_on; /* TIM1's outputs enabled (MOE) at the last tick */
    double moe_off_since;
    int fault_raised;
    /* the writes to TIM1's CCR1..3 and GPIOB's BSRR, in their order (the last REGSIM_LOG) */
    struct {
        uint32_t reg; /* REGSIM_CCR1..3 or REGSIM_BSRR_B */
        uint32_t value;
    } log[64];
    unsigned nlog;
    uint32_t ccr_shadow[3];
    /* the flash controller: unlock state, the steps done since power-on, errors seen */
    int flash_keys; /* 0, 1 (first key seen), 2 (unlocked) */
    long flash_steps;
    uint32_t flash_sr, flash_cr_shadow, flash_pending_addr;
    unsigned flash_errors;
    /* the order of the start: register accesses so far, and at which the bridge enable was first
     * an output driven low, and the configuration's flash first read (0: not yet) */
    unsigned long accesses, enable_low_at, flash_read_at;
} regsim_t;

enum { REGSIM_CCR1 = 1, REGSIM_CCR2, REGSIM_CCR3, REGSIM_BSRR_B };

/* The one simulated board (the board's code has no context argument for its registers). */
extern regsim_t regsim;

/* Power on: registers at their reset values, the plant at (q, qd). 0, or -1 (bad config). */
int regsim_init(const regsim_config_t *cfg, const plant_params_t *p, const double q[PLANT_NQ],
                const double qd[PLANT_NQ]);

/* regs.h's hooks in a simulated build */
volatile uint32_t *regsim_reg(uint32_t addr);
void regsim_idle(void);

/* Bytes for USART2 RX (a host's commands), delivered at 2 Mbaud from the next tick on. */
void regsim_send(const uint8_t *p, size_t n);

/* The board's interrupt handlers, and the way out of the board's endless loop, given by the
 * program that links the board's code (the handlers are main.c's). regsim_exit is called from
 * the idle point when the run ends or the watchdog reset the board, and must not return (a
 * longjmp back to where the run started, typically). */
enum { REGSIM_END = 1, REGSIM_RESET = 2, REGSIM_POWER = 3 };
extern void (*regsim_systick_handler)(void);
extern void (*regsim_usart2_handler)(void);
extern void (*regsim_fault_handler)(void);
extern void (*regsim_exit)(int why);
/* Called at each idle point before its simulated time passes (the board's tick just done, its
 * voltages written), and before each tick that passes while the board's code is held (an
 * overrun, a stall: the host's side of the wire does not wait for the board): a program records
 * the tick and queues its bytes for RX there. May leave through regsim_exit's way (a longjmp);
 * NULL: nothing. */
extern void (*regsim_idle_hook)(void);
/* Called by the board's loop after each tick, before it applies the commands received (a fault
 * the tick latched is seen before a CLEAR removes it); NULL: nothing. */
extern void (*regsim_after_tick_hook)(void);
void regsim_after_tick(void);

/* After regsim_exit(REGSIM_RESET), the board's code may run again from its reset vector: the
 * program calls board_main anew (with the board's RAM zeroed, as its startup code does). The
 * registers are at their reset values with the flags the watchdog left in RCC_CSR (IWDGRSTF),
 * which the board reads at boot; the plant and simulated time go on, and bytes on their way to
 * USART2 RX still arrive. A stall (stall_at) was the program's hang: it ends with the reset. */
void regsim_reboot(void);

/* The configuration's two flash sectors (cfg.flash_sector and the next): they keep their
 * contents across regsim_init (a power cycle), as flash does. REGSIM_FLASH_SECTOR is the room
 * the model keeps for each, the F4's largest sector; the board's may be smaller. */
#define REGSIM_FLASH_SECTOR 131072u
void regsim_flash_erase_all(void);
uint8_t *regsim_flash_sector(int s);            /* s = 0, 1: cfg.flash_sector, the next */
const uint8_t *regsim_flash_ptr(uint32_t addr); /* regs.h's FLASH_BYTES */

/* The state of the outputs as pins show it: 1 when the bridge enable (PB12) is driven high. */
int regsim_bridges_enabled(void);
/* The voltages the bridges apply from now on, as the registers and pins set them [V]. */
void regsim_bridge_voltages(double u[3]);

#endif
