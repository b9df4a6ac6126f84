/*
 * main.c - the control loop on an STM32F4 board (BOARD_DESC: the board's description, from its
 * board.mk). A robot built with referencing (rrr_built_homing.enabled: make cross ROBOT=FILE with
 * a file that has a referencing section) powers up where it is: the counters at 0, no estimate,
 * BOOT; ARM answers "not homed" until a HOME command has homed it (docs/homing.md). A robot
 * built without it boots in BOOT too, until a JIG X Y PHI command says where it stands (its jig:
 * the board takes no pose for granted at power-on). Either way the runtime applies the built wiring
 * (rrr_built_wiring: each motor's and encoder's sense, the file's `wiring`). The loop waits for a host: commands arrive as COMMAND frames
 * on USART2 RX and are answered with ACK frames (firmware/io/link.h).
 * board_main is the whole program: the target's reset handler reaches it through main
 * (crt_init.h), and the register simulation (RRR_BOARD_SIM: rrr-board-sim, test_board_sim)
 * calls it as it is and ends it from the idle point (regsim_exit).
 */
#if defined(RRR_REAL_FIXED)
#error "the STM32F4 boards build with REAL=float or double (the fixed-point target is sim_hal/mcu/mps2_an385)"
#endif
#include "platform/stm32f4/board_hal.h"
#include "runtime/runtime.h"
#include "platform/stm32f4/regs.h"

static board_t board;
static rrr_runtime_t rt;
const struct rrr_runtime *const board_runtime = &rt;
#if defined(RRR_BOARD_SIM)
const board_desc_t *board_sim_desc = &BOARD_DESC; /* the simulated hardware's (rrr-board-sim --board) */
#define THE_BOARD (*board_sim_desc)
#else
#define THE_BOARD BOARD_DESC /* the image's board */
#endif
#if defined(RRR_BOARD_SIM)
/* the simulated image's referencing and wiring (rrr-board-sim --robot, test_board_sim: a file's,
 * as make cross ROBOT=FILE would build them; the image's model stays the built one) */
const rrr_homing_config_t *board_sim_homing = &rrr_built_homing;
const rrr_wiring_t *board_sim_wiring = &rrr_built_wiring;
#define THE_HOMING (*board_sim_homing)
#define THE_WIRING (*board_sim_wiring)
#else
#define THE_HOMING rrr_built_homing /* the image's robot */
#define THE_WIRING rrr_built_wiring
#endif

void SysTick_Handler(void) { board_systick_isr(&board); }
/* The board's own commands (the configuration in flash, in BOOT or IDLE: the outputs off), then
 * the runtime's. */
static rrr_err_t apply(void *r, const rrr_cmd_t *cmd)
{
    if (cmd->type != RRR_CMD_SAVE && cmd->type != RRR_CMD_DEFAULTS)
        return rrr_runtime_command(r, cmd);
    if (rt.safety.mode != RRR_MODE_IDLE && rt.safety.mode != RRR_MODE_BOOT)
        return RRR_E_STATE;
    rrr_config_t c = rt.cfg;
    if (cmd->type == RRR_CMD_DEFAULTS) { /* the gains now; K and the limits at the next boot */
        rrr_config_default(&c);
        const rrr_err_t e = rrr_runtime_set_gains(&rt, rt.cfg.law, &c.pd, &c.pid);
        if (e != RRR_OK)
            return e;
    }
    rrr_stored_t st;
    rrr_store_from_config(&c, &st);
    const rrr_flash_t fl = board_flash(&THE_BOARD);
    board_watchdog_period(1); /* the erase stalls the core longer than the loop's period */
    const rrr_err_t e = rrr_store_save(&fl, &st);
    board_watchdog_period(0);
    return e;
}
void USART2_IRQHandler(void) { board_usart2_isr(&board); }

void board_main(void)
{
    board_pins_safe();                       /* before anything else: the bridges held off */
    const rrr_model_t *m = &rrr_model_built; /* the robot the image is built for (make cross ROBOT=FILE) */
    const int referenced = THE_HOMING.enabled;
    /* the counters count from where the robot powered up (home_counts 0), which the board does
     * not know: homing (a referenced robot, its encoders' index captured, board_hal.h) or a JIG
     * says where that is */
    board_config_t bc = {rrr_built_supply, rrr_built_counts_per_rev, {0, 0, 0}, 1000u, 10u, referenced};
    /* the configuration kept in flash, if there is a good one (the flash reads without a clock) */
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    cfg.homing = THE_HOMING;
    cfg.wiring = THE_WIRING; /* each motor's and encoder's sense, as the image's robot file says */
    rrr_stored_t st;
    const rrr_flash_t fl = board_flash(&THE_BOARD);
    rrr_store_status_t stored = rrr_store_load(&fl, &st, 0);
    /* The record keeps no home counts (store version 2; a version 1 record's are not read): the
     * counters read 0 at every power-up, and the jig's pose or homing says where that is. */
    if (stored == RRR_STORE_OK)
        rrr_store_to_config(&st, &cfg);
    if (board_init(&board, &THE_BOARD, &bc) != 0)
        board_fault_stop(); /* no clock: the outputs stay off */
    rrr_hal_t hal = board_hal_bind(&board);
    if (stored == RRR_STORE_OK && rrr_runtime_init(&rt, m, &cfg, &hal) != RRR_OK) {
        rrr_config_default(&cfg); /* a record the checks refuse: the defaults, and it is said */
        cfg.homing = THE_HOMING;
        cfg.wiring = THE_WIRING;
        stored = RRR_STORE_CORRUPT;
    }
    /* every robot boots in BOOT, without an estimate: a referenced one until HOME, one without
     * referencing until a JIG says where it stands (docs/homing.md, "A robot on a jig"); a board
     * never takes a pose for granted, since a robot powered up off its jig (moved by hand, a
     * supply that dropped mid-motion) would be driven from a wrong estimate */
    if (stored != RRR_STORE_OK && rrr_runtime_init(&rt, m, &cfg, &hal) != RRR_OK)
        board_fault_stop();
    board.cut_after = rt.cfg.missed_max + 1u; /* the boundaries the runtime may miss, and one */
    /* Boot disarmed: BOOT, the outputs off, until a host sends HOME or JIG, then ARM. After a
     * restart other than
     * at power-on (the watchdog, a brown-out, the reset pin) the fault is latched with the reset
     * flags, and a stored configuration that is damaged or of another version (the defaults
     * run instead) latches RRR_E_CONFIG with its reason (rrr_store_status_t): the host sees why
     * and must CLEAR before it can arm. */
    if (!(board.reset_flags & BOARD_RESET_POWER_ON))
        rrr_runtime_trip(&rt, RRR_E_RESET, rr_from_int((long)(board.reset_flags >> 24)));
    else if (stored == RRR_STORE_CORRUPT || stored == RRR_STORE_UNKNOWN)
        rrr_runtime_trip(&rt, RRR_E_CONFIG, rr_from_int((long)stored));
    for (;;) {
        (void)rrr_runtime_step(&rt);
        BOARD_AFTER_TICK();                 /* the simulation's look at the tick, before a command can change it */
        board_commands(&board, &rt, apply); /* at the tick boundary */
    }
}

#if !defined(RRR_BOARD_SIM)
int main(void) { board_main(); } /* the reset handler's (crt_init.h) */
#endif
