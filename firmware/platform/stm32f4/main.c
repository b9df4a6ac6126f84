/*
 * main.c - the control loop on an STM32F4 board (BOARD_DESC: the board's description, from its
 * board.mk). A robot built with referencing (rrr_built_homing.enabled: make cross ROBOT=FILE with
 * a file that has a referencing section) powers up where it is: the counters at 0, no estimate,
 * BOOT; ARM answers "not homed" until a HOME command has homed it (docs/homing.md). A robot
 * built without it stands on a jig at the paper's start pose (board_home_pose) at power-on and
 * boots IDLE with that estimate. Either way the runtime applies the built wiring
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
const real_t board_home_pose[3] = {RR(0.36), RR(0.38), RR(0.2)};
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
/* The board's own commands (the configuration in flash, IDLE only), then the runtime's. */
static rrr_err_t apply(void *r, const rrr_cmd_t *cmd)
{
    if (cmd->type != RRR_CMD_SAVE && cmd->type != RRR_CMD_DEFAULTS)
        return rrr_runtime_command(r, cmd);
    if (rt.safety.mode != RRR_MODE_IDLE)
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

/* A robot on a jig (no referencing): the counts at theta = 0 (bc->home_counts) from the jig's
 * pose, where the counters start at 0, and the estimate there (yhat0). An encoder wired reversed
 * counts down from there: the reading the runtime turns round (wiring.h) is the jig's angle when
 * the counter's zero lies the other way, at +n. */
static void jig_pose(const rrr_model_t *m, const rrr_wiring_t *w, board_config_t *bc, real_t yhat0[6])
{
    const real_t *const home = board_home_pose;
    rrr_ik_t ik;
    if (rrr_kin_ik(m, home, 0, 0, &ik) != RRR_OK)
        board_fault_stop();
    for (int i = 0; i < 3; i++) { /* the counters start at theta = home: count 0 is the count */
        const real_t c = ik.theta[i] * (real_t)rrr_built_counts_per_rev / RR(6.28318530717958647692);
        int32_t n = (int32_t)c; /* interval theta = home lies in, floor(c): a reading then errs by */
        if ((real_t)n > c)      /* half a count at most (truncated, a joint homed at a negative */
            n--;                /* angle read up to 1.5 counts off) */
        bc->home_counts[i] = w->encoder_sign[i] < 0 ? n : -n;
    }
    for (int i = 0; i < 3; i++) {
        yhat0[i] = ik.beta[i];
        yhat0[3 + i] = home[i];
    }
}

void board_main(void)
{
    board_pins_safe();                       /* before anything else: the bridges held off */
    const rrr_model_t *m = &rrr_model_built; /* the robot the image is built for (make cross ROBOT=FILE) */
    const int referenced = THE_HOMING.enabled;
    /* a referenced robot: the counters count from where it powered up (home_counts 0), its
     * encoders' index captured (board_hal.h) */
    board_config_t bc = {rrr_built_supply, rrr_built_counts_per_rev, {0, 0, 0}, 1000u, 10u, referenced};
    real_t yhat0[6] = {RR(0.0)};
    if (!referenced)
        jig_pose(m, &THE_WIRING, &bc, yhat0);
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
    /* a referenced robot stays in BOOT, without an estimate, until HOME. One on a jig is IDLE at
     * the jig's pose at power-on (it powers up standing on its jig), but not after a restart other
     * than at power-on (the watchdog, a brown-out, the reset pin): the robot then stands wherever
     * it was, and stays in BOOT until a JIG command says it is on its jig again */
    const int on_jig = !referenced && (board.reset_flags & BOARD_RESET_POWER_ON);
    if ((stored != RRR_STORE_OK && rrr_runtime_init(&rt, m, &cfg, &hal) != RRR_OK) ||
        (on_jig && rrr_runtime_set_estimate(&rt, yhat0) != RRR_OK))
        board_fault_stop();
    board.cut_after = rt.cfg.missed_max + 1u; /* the boundaries the runtime may miss, and one */
    /* Boot disarmed: IDLE (BOOT for a referenced robot), the outputs off, until a host sends ARM
     * (HOME first). After a restart other than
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
