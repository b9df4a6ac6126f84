/* The board's own code (firmware/platform/stm32f4: board_hal.c, main.c) on the register-level
 * simulation (sim_hal/regsim) against the plant: what a user flashing a board runs
 * first, exercised here. The board is seen only through its pins, its registers and its
 * USART2 frames, as a bench would see it. */
#include <math.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include "support.h"
#include "platform/stm32f4/board_hal.h"
#include "io/link.h"
#include "regsim/regsim.h"
#include "runtime/runtime.h"
#include "runtime/safety.h"
#include "io/config_store.h"
#include "robot_file.h"
#include "runtime/homing.h"

/* main.c's handlers (its program, board_main, is board_hal.h's) */
void SysTick_Handler(void);
void USART2_IRQHandler(void);

static jmp_buf run_end;
static void on_exit_board(int why) { longjmp(run_end, why); }

static const double HOME[3] = {0.36, 0.38, 0.2};

static void config(regsim_config_t *c, double seconds)
{
    memset(c, 0, sizeof *c);
    c->supply = 48.0;
    c->counts_per_rev = 100000;
    c->tick_s = 1e-3;
    c->plant_step = 1e-3;
    c->end_at = seconds;
    c->stall_at = -1.0;
    c->fault_at = -1.0;
    c->flash_cut_at = -1;
    c->flash_sector = board_stm32f405.config_sector;
}

/* Power on at pose x (at rest; q: its coordinates) with the model's registers at reset. */
static void power_on(const regsim_config_t *c, const double x[3], double q[PLANT_NQ])
{
    plant_params_t p;
    plant_params_paper(&p);
    double qd[PLANT_NQ] = {0};
    assert_int_equal(plant_ik(&p, x, q), 0);
    assert_int_equal(regsim_init(c, &p, q, qd), 0);
}

/* The board's HAL alone, without its main: powered on at home, board_init run. */
static void board_alone(const regsim_config_t *c, board_t *b, double q[PLANT_NQ])
{
    power_on(c, HOME, q);
    const board_config_t bc = {RR(48.0), 100000, {0, 0, 0}, 1000u, 10u, 0};
    assert_int_equal(board_init(b, &board_stm32f405, &bc), 0);
}

/* A command frame for USART2 RX. */
static size_t command_frame(int type, uint16_t seq, uint8_t *wire, size_t cap);
static size_t cmd_frame(const rrr_cmd_t *cmd, uint16_t seq, uint8_t *wire, size_t cap)
{
    uint8_t pay[LINK_MAX_PAYLOAD];
    return link_pack(LINK_COMMAND, seq, pay, link_put_command(cmd, pay), wire, cap);
}

static size_t command_frame(int type, uint16_t seq, uint8_t *wire, size_t cap)
{
    rrr_cmd_t cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.type = (uint8_t)type;
    for (int i = 0; i < 3 && type == RRR_CMD_JIG; i++) /* the robot stands at its jig's pose */
        cmd.pose[i] = rr_from_double(HOME[i]);
    return cmd_frame(&cmd, seq, wire, cap);
}

/* Power the board on at pose x (at rest), after a reset whose RCC_CSR flags are csr (0: power
 * on), with commands (types, ending in -1) queued on USART2 RX; run its main until the run ends
 * or it resets. */
static int run_board_with(const regsim_config_t *c, const double x[3], uint32_t csr, const int *cmds)
{
    double q[PLANT_NQ];
    power_on(c, x, q);
    if (csr)
        *regsim_reg(0x40023874u) = csr;
    for (int k = 0; cmds && cmds[k] >= 0; k++) {
        uint8_t wire[LINK_MAX_WIRE];
        regsim_send(wire, command_frame(cmds[k], (uint16_t)(10 + k), wire, sizeof wire));
    }
    regsim_systick_handler = SysTick_Handler;
    regsim_usart2_handler = USART2_IRQHandler;
    regsim_exit = on_exit_board;
    regsim_fault_handler = board_fault_stop; /* startup.c's Default_Handler */
    const int why = setjmp(run_end);
    if (why == 0)
        board_main(); /* never returns: the idle point leaves through regsim_exit */
    return why;
}

static int run_board(const regsim_config_t *c, const double x[3]) { return run_board_with(c, x, 0, NULL); }

static uint32_t reg(uint32_t addr) { return *regsim_reg(addr); }

/* The frames the board sent on USART2 TX. */
typedef struct {
    int telemetry, acks, bad;
    uint32_t lost, out_of_order;
    rrr_telemetry_frame_t first, last;
    link_ack_t ack[8], last_ack;
} tx_frames_t;

static void decode_tx(tx_frames_t *f)
{
    memset(f, 0, sizeof *f);
    link_rx_t rx;
    link_rx_init(&rx);
    uint8_t type, pay[LINK_MAX_PAYLOAD];
    uint16_t seq;
    size_t len;
    for (size_t i = 0; i < regsim.ntx; i++) {
        if (!link_rx_byte(&rx, regsim.tx[i], &type, &seq, pay, &len))
            continue;
        if (type == LINK_TELEMETRY && link_get_telemetry(pay, len, &f->last) == RRR_OK) {
            if (f->telemetry++ == 0)
                f->first = f->last;
        } else if (type == LINK_ACK && link_get_ack(pay, len, &f->last_ack) == RRR_OK) {
            if (f->acks < 8)
                f->ack[f->acks] = f->last_ack;
            f->acks++;
        } else {
            f->bad++;
        }
    }
    f->lost = rx.lost;
    f->out_of_order = rx.out_of_order;
    f->bad += (int)rx.bad;
}

/* Power on: the board boots disarmed (BOOT: it does not know where the robot stands, even on
 * its jig, until a JIG or HOME says; the bridges never enabled), every peripheral
 * clocked before use, SysTick at the tick, telemetry on USART2 every tenth tick; its pins in
 * their safe states (the bridge enable an output driven low with a pull-down, pull-downs on
 * the PWM lines, a pull-up on RX) and the drive frozen under a debugger (DBGMCU). */
static void test_boots_disarmed(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.5);
    assert_int_equal(run_board(&c, HOME), REGSIM_END);
    print_message("0.5 s: %llu ticks, %zu bytes sent, errors: %s\n", (unsigned long long)regsim.ticks, regsim.ntx,
                  regsim.first_error[0] ? regsim.first_error : "none");
    assert_int_equal(regsim.clock_errors, 0);
    assert_int_equal(regsim.unmapped_errors, 0);
    assert_true(regsim.ticks >= 499 && regsim.ticks <= 500);
    tx_frames_t f;
    decode_tx(&f);
    assert_int_equal(f.bad, 0); /* every frame whole and in order */
    assert_int_equal(f.lost, 0);
    assert_int_equal(f.out_of_order, 0);
    assert_true(f.telemetry >= 45 && f.telemetry <= 50);
    assert_int_equal(f.first.mode, RRR_MODE_BOOT);
    assert_int_equal(f.last.mode, RRR_MODE_BOOT);
    assert_int_equal(f.last.fault, RRR_OK);
    assert_int_equal(regsim.bridges_on_ticks, 0); /* never armed by itself */
    assert_true(regsim.iwdg_running);
    const uint32_t moder_b = reg(0x40020400u), pupd_b = reg(0x4002040Cu), odr_b = reg(0x40020414u);
    const uint32_t pupd_a = reg(0x4002000Cu);
    assert_int_equal((moder_b >> 24) & 3u, 1u); /* PB12 output */
    assert_int_equal((odr_b >> 12) & 1u, 0u);   /* driven low */
    assert_int_equal((pupd_b >> 24) & 3u, 2u);  /* pull-down */
    for (int pin = 8; pin <= 10; pin++)
        assert_int_equal((pupd_a >> (2 * pin)) & 3u, 2u);                    /* PA8..10 pull-down */
    assert_int_equal((pupd_a >> 6) & 3u, 1u);                                /* PA3 (RX) pull-up */
    assert_int_equal(reg(0xE0042008u) & ((1u << 12) | 7u), (1u << 12) | 7u); /* IWDG, TIM2..4 stop */
    assert_int_equal(reg(0xE004200Cu) & 1u, 1u);                             /* TIM1 stops */
    assert_int_equal(reg(0x40023874u) >> 24, 0u);                            /* the reset flags read and cleared */
    /* and in that order: the enable an output driven low before the flash is read, at once */
    print_message("the bridge enable low at access %lu, the configuration read at %lu\n", regsim.enable_low_at,
                  regsim.flash_read_at);
    assert_true(regsim.enable_low_at > 0 && regsim.enable_low_at < regsim.flash_read_at);
    assert_true(regsim.enable_low_at <= 8);
}

/* ARM from the host, after a JIG at the pose the robot stands at (its jig): the board holds
 * there with the bridges on. ARM before the JIG is "not homed". */
static void test_arm_on_command(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.5);
    const int cmds[] = {RRR_CMD_ARM, RRR_CMD_JIG, RRR_CMD_ARM, -1};
    assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_END);
    tx_frames_t f;
    decode_tx(&f);
    assert_int_equal(f.acks, 3);
    assert_int_equal(f.ack[0].result, RRR_E_NOT_HOMED);
    assert_int_equal(f.ack[1].result, RRR_OK);
    assert_int_equal(f.ack[2].result, RRR_OK);
    assert_int_equal(f.last.mode, RRR_MODE_ARMED);
    assert_true(regsim_bridges_enabled());
    const double *q = plant_q(&regsim.plant);
    assert_true(fabs(q[6] - HOME[0]) < 1e-4 && fabs(q[7] - HOME[1]) < 1e-4 && fabs(q[8] - HOME[2]) < 1e-3);
}

/* After a restart other than at power-on (here the watchdog's) the board says why and refuses
 * to arm until the host clears it; a robot on a jig no longer assumes it stands on its jig: CLEAR
 * leaves it in BOOT, ARM is "not homed" until JIG says where it is. ARM refused, CLEAR, ARM
 * refused, JIG, ARM accepted. */
static void test_reset_cause_refuses_arm(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.3);
    const int cmds[] = {RRR_CMD_ARM, RRR_CMD_CLEAR, RRR_CMD_ARM, RRR_CMD_JIG, RRR_CMD_ARM, -1};
    assert_int_equal(run_board_with(&c, HOME, 1u << 29, cmds), REGSIM_END); /* IWDGRSTF */
    tx_frames_t f;
    decode_tx(&f);
    print_message("after a watchdog reset: first frame mode %u fault %u (value %.0f); acks %u %u %u\n", f.first.mode,
                  f.first.fault, rr_to_double(f.first.fault_value), f.ack[0].result, f.ack[1].result, f.ack[2].result);
    assert_int_equal(f.first.mode, RRR_MODE_FAULT);
    assert_int_equal(f.first.fault, RRR_E_RESET);
    assert_true(rr_to_double(f.first.fault_value) == 32.0); /* IWDGRSTF, bit 29 of RCC_CSR */
    assert_int_equal(f.bad + (int)f.lost + (int)f.out_of_order, 0);
    assert_int_equal(f.acks, 5);
    assert_int_equal(f.ack[0].result, RRR_E_STATE);
    assert_int_equal(f.ack[1].result, RRR_OK);
    assert_int_equal(f.ack[2].result, RRR_E_NOT_HOMED);
    assert_int_equal(f.ack[3].result, RRR_OK);
    assert_int_equal(f.ack[4].result, RRR_OK);
    assert_int_equal(f.last.mode, RRR_MODE_ARMED);
}

/* A watchdog reset while driving, then what a real board does: it boots again through its main
 * (its RAM zeroed as the startup code does, the registers at reset with IWDGRSTF, the plant and
 * time going on), says why, and refuses to arm until the host clears it: the commands after the
 * reset are answered (rrr-board-sim goes on the same way). */
static void test_watchdog_reset_boots_again(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.6);
    c.stall_at = 0.2;
    const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, -1};
    assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_RESET);
    const double reset_at = regsim.reset_at;
    assert_false(regsim_bridges_enabled());
    regsim.ntx = 0; /* the frames before the reset */
    static const int after[] = {RRR_CMD_ARM, RRR_CMD_CLEAR, RRR_CMD_ARM, RRR_CMD_JIG, RRR_CMD_ARM};
    for (int k = 0; k < 5; k++) {
        uint8_t wire[LINK_MAX_WIRE];
        regsim_send(wire, command_frame(after[k], (uint16_t)(20 + k), wire, sizeof wire));
    }
    memset((void *)board_runtime, 0, sizeof(rrr_runtime_t)); /* .bss, as crt_init zeroes it */
    regsim_reboot();
    const uint64_t ticks0 = regsim.ticks;
    const int why = setjmp(run_end);
    if (why == 0)
        board_main(); /* from its reset vector */
    assert_int_equal(why, REGSIM_END);
    tx_frames_t f;
    decode_tx(&f);
    print_message("watchdog reset at %.4f s, booted again: first frame mode %u fault %u (value %.0f); acks %u %u %u; "
                  "%llu ticks after the reset\n",
                  reset_at, f.first.mode, f.first.fault, rr_to_double(f.first.fault_value), f.ack[0].result,
                  f.ack[1].result, f.ack[2].result, (unsigned long long)(regsim.ticks - ticks0));
    assert_true(reset_at > 0.2 && reset_at < 0.2 + 10.2e-3);
    assert_int_equal(regsim.resets, 1);
    assert_false(regsim.reset);
    assert_true(regsim.ticks - ticks0 >= 385); /* it ran to the end: the stall ended with the reset */
    assert_int_equal(f.first.mode, RRR_MODE_FAULT);
    assert_int_equal(f.first.fault, RRR_E_RESET);
    assert_true(rr_to_double(f.first.fault_value) == 32.0); /* IWDGRSTF */
    assert_int_equal(f.bad + (int)f.lost + (int)f.out_of_order, 0);
    assert_int_equal(f.acks, 5);
    assert_int_equal(f.ack[0].result, RRR_E_STATE); /* ARM before CLEAR: refused */
    assert_int_equal(f.ack[1].result, RRR_OK);
    assert_int_equal(f.ack[2].result, RRR_E_NOT_HOMED); /* the robot is not on its jig: where is it? */
    assert_int_equal(f.ack[3].result, RRR_OK);          /* JIG: on its jig again */
    assert_int_equal(f.ack[4].result, RRR_OK);
    assert_int_equal(f.last.mode, RRR_MODE_ARMED);
    assert_int_equal(regsim.clock_errors + regsim.unmapped_errors, 0);
}

/* A fault exception while driving: the handler drops the bridge enable and TIM1's MOE in the
 * same tick, then the watchdog resets the board. */
static void test_fault_handler_outputs_off(void **st)
{
    (void)st;
    static const double at[] = {0.2, 0.2005, 1.3}; /* at 1.3 s the clock comes a little short of T */
    for (unsigned k = 0; k < sizeof at / sizeof at[0]; k++) {
        regsim_config_t c;
        config(&c, at[k] + 0.05);
        c.fault_at = at[k];
        const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, -1};
        assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_RESET);
        const double first = ceil(at[k] / c.tick_s - 1e-6) * c.tick_s; /* the first boundary at or after T */
        print_message("fault at %.4f s: bridges off %.4f s, MOE off %.4f s, reset %.4f s\n", at[k],
                      regsim.bridges_off_since, regsim.moe_off_since, regsim.reset_at);
        assert_true(fabs(regsim.bridges_off_since - first) < 1e-9);
        assert_true(fabs(regsim.moe_off_since - first) < 1e-9);
        assert_true(regsim.reset_at > at[k] && regsim.reset_at < at[k] + 0.02);
    }
}

/* A crystal that never starts: board_init gives up, the outputs stay off (the enable low), no
 * clock set-up hangs and nothing is driven. */
static void test_dead_crystal_stays_safe(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.05);
    c.hse_dead = 1;
    assert_int_equal(run_board(&c, HOME), REGSIM_END);
    assert_int_equal(regsim.bridges_on_ticks, 0);
    assert_int_equal((reg(0x40020400u) >> 24) & 3u, 1u); /* PB12 output */
    assert_int_equal((reg(0x40020414u) >> 12) & 1u, 0u); /* low */
    assert_int_equal(regsim.ntx, 0);
    assert_false(regsim.iwdg_running);
}

/* The encoders through their 16-bit counters (TIM3, TIM4) and the 32-bit one (TIM2), at the
 * drive's no-load speed (u_max / (Ke r) = 48 rad/s, 764 counts a tick) for 1 s: about 12 wraps,
 * one joint forwards and one backwards; the board's extended count equals the plant's. */
static void test_encoder_wrap_both_ways(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 10.0);
    double q[PLANT_NQ];
    static board_t b;
    board_alone(&c, &b, q);
    rrr_hal_t h = board_hal_bind(&b);
    const double w[3] = {10.0, 48.0, -48.0}, cpr = 100000.0 / (2 * M_PI);
    double th0[3];
    int64_t c0[3];
    for (int i = 0; i < 3; i++) {
        th0[i] = q[i];
        c0[i] = (int64_t)floor(q[i] * cpr);
    }
    int worst = 0;
    for (int k = 1; k <= 1000; k++) {
        for (int i = 0; i < 3; i++)
            regsim.plant.x[i] = th0[i] + w[i] * 1e-3 * k; /* the joints alone, as a test bench turns them */
        hal_joints_t j;
        assert_int_equal(h.read_joints(h.ctx, &j), 0);
        for (int i = 0; i < 3; i++) {
            const int64_t want = (int64_t)floor(regsim.plant.x[i] * cpr) - c0[i];
            const int d = (int)llabs((long long)(j.counts[i] - want));
            worst = d > worst ? d : worst;
        }
    }
    print_message("1 s at 10, 48, -48 rad/s: %.1f, %.1f, %.1f wraps of 2^16 counts; worst count error %d\n",
                  10.0 * cpr / 65536, 48.0 * cpr / 65536, 48.0 * cpr / 65536, worst);
    assert_int_equal(worst, 0);
    assert_int_equal(regsim.clock_errors, 0);
}

/* A reversal on the bridges: the duty goes to zero, then the direction pin, then the new duty,
 * with TIM1's compare preload off so that each takes effect as written (a preloaded duty drove
 * the old magnitude the new way until the update event). */
static void test_reversal_order(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 10.0);
    double q[PLANT_NQ];
    static board_t b;
    board_alone(&c, &b, q);
    assert_int_equal(reg(0x40010018u) & ((1u << 3) | (1u << 11)), 0u); /* TIM1 CCMR1: OC1PE, OC2PE off */
    assert_int_equal(reg(0x4001001Cu) & (1u << 3), 0u);                /* CCMR2: OC3PE off */
    rrr_hal_t h = board_hal_bind(&b);
    const real_t up[3] = {RR(5.0), RR(5.0), RR(5.0)}, rev[3] = {RR(-6.0), RR(5.0), RR(5.0)};
    assert_int_equal(h.write_voltages(h.ctx, up), 0);
    (void)reg(0x40010000u); /* an access: the model notices the last writes */
    const unsigned from = regsim.nlog;
    assert_int_equal(h.write_voltages(h.ctx, rev), 0);
    (void)reg(0x40010000u);
    int zero = -1, dir = -1, duty = -1;
    for (unsigned k = from; k < regsim.nlog; k++) {
        const int at = (int)(k - from);
        if (regsim.log[k % 64].reg == REGSIM_CCR1 && regsim.log[k % 64].value == 0u && zero < 0)
            zero = at;
        if (regsim.log[k % 64].reg == REGSIM_BSRR_B && (regsim.log[k % 64].value & 1u))
            dir = at;
        if (regsim.log[k % 64].reg == REGSIM_CCR1 && regsim.log[k % 64].value == 525u) /* 6 / 48 * 4200 */
            duty = at;
    }
    print_message("reversal of channel 1: duty 0 at write %d, direction at %d, new duty at %d\n", zero, dir, duty);
    assert_true(zero >= 0 && dir > zero && duty > dir);
    double u[3];
    regsim_bridge_voltages(u);
    assert_true(fabs(u[0] + 6.0) < 48.0 / 4200 && fabs(u[1] - 5.0) < 48.0 / 4200);
}

/* Each board starts its clock the way its oscillator needs: the F405 board's crystal without
 * bypass, the Nucleo's ST-LINK clock in bypass; a description on the other board's hardware
 * gets no HSE and stays safe (board_init fails, the bridge enable low). */
static void test_each_board_its_clock(void **st)
{
    (void)st;
    static const board_desc_t *const descs[2] = {&board_stm32f405, &board_nucleo_f446re};
    const board_config_t bc = {RR(48.0), 100000, {0, 0, 0}, 1000u, 10u, 0};
    for (int hw = 0; hw < 2; hw++)
        for (int d = 0; d < 2; d++) {
            regsim_config_t c;
            config(&c, 1.0);
            c.hse_external = hw; /* 0: a crystal (the F405 board), 1: the Nucleo's external clock */
            double q[PLANT_NQ];
            power_on(&c, HOME, q);
            static board_t b;
            const int r = board_init(&b, descs[d], &bc);
            print_message("%s's description on %s hardware: board_init %s\n", descs[d]->name,
                          hw ? "Nucleo" : "F405-board", r == 0 ? "ok" : "stopped, no clock");
            assert_int_equal(r, hw == d ? 0 : -1);
            assert_int_equal((reg(0x40020414u) >> 12) & 1u, 0u); /* the enable low either way */
            assert_int_equal(regsim.clock_errors, 0);
        }
}

/* A peripheral used before its clock is enabled is caught: the model refuses TIM3's enable bit. */
static void test_clock_left_off_is_caught(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.01);
    c.hold_off_apb1 = 1u << 1; /* TIM3EN */
    run_board(&c, HOME);
    print_message("caught: %s\n", regsim.first_error);
    assert_true(regsim.clock_errors > 0);
    assert_non_null(strstr(regsim.first_error, "TIM3"));
}

/* A loop that hangs at T while the board drives. The hang's first boundary is the first at or
 * after T: the loop never takes its flag. SysTick cuts the bridges once more flags wait than
 * missed_max + 1 (board_systick_isr, cut_after), so at the (missed_max + 1)-th boundary after
 * that one: missed_max + 1 ticks after a T on a boundary, up to missed_max + 2 after a T within a
 * tick, never later. The watchdog then resets the board within its period (10.1 ms at 8 kHz, 81
 * counts), and the bridges stay off while the plant coasts. T on boundaries and at phases within
 * a tick; at 1.3 and 2.1 s the simulated clock (a sum of 1 ms steps) comes a little short of T,
 * and the hang and the cut once came a tick late. */
static void test_stall_watchdog_resets(void **st)
{
    (void)st;
    static const double at[] = {0.2, 0.2003, 0.2005, 0.2009, 1.3, 1.3007, 2.1};
    const double period = 81.0 * 4.0 / 32000.0;
    for (unsigned k = 0; k < sizeof at / sizeof at[0]; k++) {
        regsim_config_t c;
        config(&c, at[k] + 0.05);
        c.stall_at = at[k];
        const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, -1};
        assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_RESET);
        const double h = c.tick_s, missed_max = (double)board_runtime->cfg.missed_max;
        const double first = ceil(at[k] / h - 1e-6) * h, cut = first + (missed_max + 1) * h;
        print_message("armed, stalled at %.4f s (missed_max %.0f): bridges off at %.4f s, %.1f ticks on (rule: "
                      "%.4f s); reset at %.4f s (period %.4f s)\n",
                      at[k], missed_max, regsim.bridges_off_since, (regsim.bridges_off_since - at[k]) / h, cut,
                      regsim.reset_at, period);
        assert_true(regsim.bridges_on_ticks > 150); /* it was driving */
        assert_true(fabs(regsim.bridges_off_since - cut) < 1e-9);
        assert_true(regsim.bridges_off_since - at[k] >= (missed_max + 1) * h - 1e-9);
        assert_true(regsim.bridges_off_since - at[k] <= (missed_max + 2) * h + 1e-9); /* the bound */
        assert_true(regsim.reset);
        assert_true(regsim.reset_at > at[k] && regsim.reset_at <= at[k] + period + 1e-3);
        assert_false(regsim_bridges_enabled());
        assert_true(regsim.u[0] == 0.0 && regsim.u[1] == 0.0 && regsim.u[2] == 0.0);
    }
}

/* A loop that runs late while the bridges drive (overrun=MS: the board's code kept from running,
 * SysTick going on): the output watchdog cuts the bridges at the second boundary the loop
 * misses, not when the loop comes back or the IWDG resets the chip. A 5 ms overrun: off within
 * 2 ms, the board still running, the fault latched when the loop comes back. A 13 ms one: off
 * within 2 ms, then the IWDG's reset (the loop did not kick it for longer than its period). */
static void test_overrun_cuts_the_bridges(void **st)
{
    (void)st;
    static const double ms[] = {5.0, 13.0};
    for (int k = 0; k < 2; k++) {
        regsim_config_t c;
        config(&c, 0.4);
        c.faults[0] = (sim_fault_t){SIM_FAULT_OVERRUN, 0, 0.2, ms[k], 0};
        c.nfaults = 1;
        const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, -1};
        const int why = run_board_with(&c, HOME, 0, cmds);
        tx_frames_t f;
        decode_tx(&f);
        print_message("armed, %.0f ms overrun at 0.200 s: bridges off at %.4f s, %s, last frame fault %u\n", ms[k],
                      regsim.bridges_off_since, why == REGSIM_RESET ? "watchdog reset" : "running", f.last.fault);
        assert_true(regsim.bridges_on_ticks > 150); /* it was driving */
        assert_true(regsim.bridges_off_since > 0.2 && regsim.bridges_off_since <= 0.2 + 2.5e-3);
        assert_false(regsim_bridges_enabled());
        if (k == 0) {
            assert_int_equal(why, REGSIM_END);
            assert_int_equal(f.last.mode, RRR_MODE_FAULT);
            assert_true(f.last.fault == RRR_E_OVERRUN || f.last.fault == RRR_E_WATCHDOG);
        } else {
            assert_int_equal(why, REGSIM_RESET);
        }
    }
}

/* Command frames on USART2 RX are applied at tick boundaries and answered with ACKs: JIG, ARM,
 * then STOP puts the board back in IDLE, its outputs off. */
static void test_command_over_usart(void **st)
{
    (void)st;
    regsim_config_t c;
    config(&c, 0.3);
    const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, RRR_CMD_STOP, -1};
    assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_END);
    tx_frames_t f;
    decode_tx(&f);
    print_message("JIG, ARM, STOP: %d acks (seq %u code %u, seq %u code %u, seq %u code %u), mode %u\n", f.acks,
                  f.ack[0].cmd_seq, f.ack[0].result, f.ack[1].cmd_seq, f.ack[1].result, f.ack[2].cmd_seq,
                  f.ack[2].result, f.last.mode);
    assert_int_equal(f.acks, 3);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(f.ack[k].cmd_seq, 10 + k);
        assert_int_equal(f.ack[k].result, RRR_OK);
    }
    assert_int_equal(f.last.mode, RRR_MODE_IDLE);
    assert_false(regsim_bridges_enabled());
}

/* ---- the configuration in flash ---- */

/* the model's two sectors as the store reads them (the test's view of the chip) */
static const uint8_t *view_read(void *ctx, int s)
{
    (void)ctx;
    return regsim_flash_sector(s);
}

static rrr_store_status_t stored(rrr_stored_t *out, uint32_t *seq)
{
    const rrr_flash_t v = {NULL, NULL, NULL, view_read};
    return rrr_store_load(&v, out, seq);
}

/* Boot with these commands queued: GAINS (PD, Kp[0] = kp0) then SAVE, unless save = 0. */
static int boot_gains_save(const regsim_config_t *c, double kp0, int save, tx_frames_t *f)
{
    double q[PLANT_NQ];
    power_on(c, HOME, q);
    rrr_config_t d;
    rrr_config_default(&d);
    rrr_cmd_t g;
    memset(&g, 0, sizeof g);
    g.type = RRR_CMD_GAINS;
    g.law = RRR_LAW_PD;
    g.pd = d.pd;
    g.pd.Kp[0] = rr_from_double(kp0);
    g.pid = d.pid;
    uint8_t wire[LINK_MAX_WIRE];
    if (save) {
        regsim_send(wire, cmd_frame(&g, 20, wire, sizeof wire));
        regsim_send(wire, command_frame(RRR_CMD_SAVE, 21, wire, sizeof wire));
    }
    regsim_systick_handler = SysTick_Handler;
    regsim_usart2_handler = USART2_IRQHandler;
    regsim_fault_handler = board_fault_stop;
    regsim_exit = on_exit_board;
    const int why = setjmp(run_end);
    if (why == 0)
        board_main();
    decode_tx(f);
    return why;
}

/* SAVE keeps the configuration: the record in flash holds the new gain, and the next boot
 * loads it (no fault: the record is good). */
static void test_config_save_and_boot(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    regsim_config_t c;
    config(&c, 0.1);
    tx_frames_t f;
    assert_int_equal(boot_gains_save(&c, 900.0, 1, &f), REGSIM_END);
    assert_int_equal(f.acks, 2);
    assert_int_equal(f.ack[0].result, RRR_OK);
    assert_int_equal(f.ack[1].result, RRR_OK);
    rrr_stored_t s;
    uint32_t seq = 0;
    assert_int_equal(stored(&s, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 1);
    assert_true(rr_to_double(s.pd.Kp[0]) == 900.0);
    assert_int_equal(regsim.flash_errors, 0);
    assert_int_equal(boot_gains_save(&c, 0, 0, &f), REGSIM_END); /* a power cycle */
    assert_int_equal(f.first.fault, RRR_OK);
    assert_int_equal(f.first.mode, RRR_MODE_BOOT);
}

/* A save's sector erase stalls the core up to 2 s (128 KiB, DS8626), longer than the loop's watchdog
 * period (about 10 ms): the board lengthens the period for the save and restores it after. At
 * the LSI's slowest, nominal and fastest clocks: the save completes, and a hang after it is
 * reset within the loop's period again. */
static void test_config_save_outlasts_erase(void **st)
{
    (void)st;
    static const double lsi[] = {17000.0, 32000.0, 47000.0};
    for (int k = 0; k < 3; k++) {
        regsim_flash_erase_all();
        regsim_config_t c;
        config(&c, 0.3);
        c.lsi_hz = lsi[k];
        c.flash_erase_s = 2.0;
        c.stall_at = 0.2;
        tx_frames_t f;
        assert_int_equal(boot_gains_save(&c, 900.0, 1, &f), REGSIM_RESET); /* the hang's reset */
        const double period = 81.0 * 4.0 / lsi[k];
        print_message("LSI %.0f kHz: save acked %u, stalled at 0.200 s: reset at %.4f s (period %.4f s)\n",
                      lsi[k] / 1e3, f.acks > 1 ? f.ack[1].result : 99u, regsim.reset_at, period);
        assert_int_equal(f.acks, 2);
        assert_int_equal(f.ack[1].result, RRR_OK);
        rrr_stored_t s;
        uint32_t seq = 0;
        assert_int_equal(stored(&s, &seq), RRR_STORE_OK);
        assert_true(rr_to_double(s.pd.Kp[0]) == 900.0);
        assert_true(regsim.reset_at > 0.2 && regsim.reset_at <= 0.2 + period + 1e-3);
    }
}

/* A power cut at every single step of a save (the erase, each of the 28 words), then a boot:
 * always a good configuration, the last one or the new, and no configuration fault. */
static void test_config_power_cut_every_step(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    regsim_config_t c;
    config(&c, 0.1);
    tx_frames_t f;
    assert_int_equal(boot_gains_save(&c, 900.0, 1, &f), REGSIM_END); /* the last configuration */
    static uint8_t before[2][REGSIM_FLASH_SECTOR];
    memcpy(before[0], regsim_flash_sector(0), REGSIM_FLASH_SECTOR);
    memcpy(before[1], regsim_flash_sector(1), REGSIM_FLASH_SECTOR);
    const long steps = 1 + RRR_STORE_BYTES / 4;
    int old = 0, new_ = 0;
    for (long cut = 0; cut <= steps; cut++) {
        memcpy(regsim_flash_sector(0), before[0], REGSIM_FLASH_SECTOR);
        memcpy(regsim_flash_sector(1), before[1], REGSIM_FLASH_SECTOR);
        regsim_config_t cc = c;
        cc.flash_cut_at = cut;
        const int why = boot_gains_save(&cc, 800.0, 1, &f);
        assert_int_equal(why, cut < steps ? REGSIM_POWER : REGSIM_END);
        assert_int_equal(boot_gains_save(&c, 0, 0, &f), REGSIM_END); /* power back */
        assert_int_equal(f.first.fault, RRR_OK);
        rrr_stored_t s;
        uint32_t seq;
        assert_int_equal(stored(&s, &seq), RRR_STORE_OK);
        if (rr_to_double(s.pd.Kp[0]) == 800.0)
            new_++;
        else if (rr_to_double(s.pd.Kp[0]) == 900.0)
            old++;
        else
            fail_msg("a cut at step %ld: neither configuration", cut);
    }
    print_message("a power cut at each of the %ld steps of a save, and none: %d boots with the last "
                  "configuration, %d with the new, no configuration fault\n",
                  steps, old, new_);
    assert_int_equal(old, (int)steps);
    assert_int_equal(new_, 1);
}

/* A version 1 record, as an older image saved it, with home counts 4,000 counts off each joint's
 * jig reading (what a record of another robot, wiring or jig would hold): the new image loads
 * its gains and no fault is latched, but takes none of its home counts. The robot on its jig,
 * told so (JIG), is estimated where it stands, ARMs and holds there; the next SAVE writes
 * version 2. */
static void put_le32(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}
static void test_config_version_1_home_counts_ignored(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    regsim_config_t c;
    config(&c, 0.1);
    tx_frames_t f;
    assert_int_equal(boot_gains_save(&c, 900.0, 1, &f), REGSIM_END);
    uint8_t *r = regsim_flash_sector(0); /* the first save's: version 2, made version 1 */
    assert_int_equal(r[4], 2);
    r[4] = 1, r[6] = 108;
    for (int i = 0; i < 3; i++)
        put_le32(r + 108 + 4 * i, (uint32_t)(i == 1 ? -4000 : 4000));
    put_le32(r + 120, rrr_crc32(r, 120));
    rrr_stored_t s;
    uint32_t seq = 0;
    assert_int_equal(stored(&s, &seq), RRR_STORE_OK);
    assert_true(rr_to_double(s.pd.Kp[0]) == 900.0);
    config(&c, 0.5);
    const int cmds[] = {RRR_CMD_JIG, RRR_CMD_ARM, -1};
    assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_END);
    decode_tx(&f);
    const double ex = rr_to_double(f.last.yhat[3]) - HOME[0], ey = rr_to_double(f.last.yhat[4]) - HOME[1];
    const double *q = plant_q(&regsim.plant);
    const double miss = hypot(q[6] - HOME[0], q[7] - HOME[1]);
    print_message("a version 1 record with home counts 4000 off: fault %u, ARM %u, the estimate %.2g m from the jig, "
                  "the platform %.2g m\n",
                  f.first.fault, f.ack[1].result, hypot(ex, ey), miss);
    assert_int_equal(f.first.fault, RRR_OK);
    assert_int_equal(f.ack[0].result, RRR_OK);
    assert_int_equal(f.ack[1].result, RRR_OK);
    assert_int_equal(f.last.mode, RRR_MODE_ARMED);
    assert_true(hypot(ex, ey) < 1e-4);
    assert_true(miss < 1e-4);
    assert_int_equal(boot_gains_save(&c, 950.0, 1, &f), REGSIM_END);
    assert_int_equal(stored(&s, &seq), RRR_STORE_OK);
    assert_true(rr_to_double(s.pd.Kp[0]) == 950.0);
    assert_int_equal(regsim_flash_sector(1)[4], 2);
    regsim_flash_erase_all();
}

/* A damaged record (and no good one): the defaults run, RRR_E_CONFIG is latched with the
 * reason (2: damaged), ARM is refused until a CLEAR (to BOOT), and then a JIG. */
static void test_config_damaged_latches(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    regsim_config_t c;
    config(&c, 0.1);
    tx_frames_t f;
    assert_int_equal(boot_gains_save(&c, 900.0, 1, &f), REGSIM_END);
    regsim_flash_sector(0)[30] ^= 0x04; /* the only record: sector 0 (the first save's) */
    config(&c, 0.3);
    const int cmds[] = {RRR_CMD_ARM, RRR_CMD_CLEAR, RRR_CMD_ARM, RRR_CMD_JIG, RRR_CMD_ARM, -1};
    assert_int_equal(run_board_with(&c, HOME, 0, cmds), REGSIM_END);
    decode_tx(&f);
    print_message("a damaged record: mode %u, fault %u (value %.0f); acks %u %u %u %u %u\n", f.first.mode,
                  f.first.fault, rr_to_double(f.first.fault_value), f.ack[0].result, f.ack[1].result, f.ack[2].result,
                  f.ack[3].result, f.ack[4].result);
    assert_int_equal(f.first.fault, RRR_E_CONFIG);
    assert_true(rr_to_double(f.first.fault_value) == (double)RRR_STORE_CORRUPT);
    assert_int_equal(f.ack[0].result, RRR_E_STATE);
    assert_int_equal(f.ack[1].result, RRR_OK);
    assert_int_equal(f.ack[2].result, RRR_E_NOT_HOMED);
    assert_int_equal(f.ack[3].result, RRR_OK);
    assert_int_equal(f.ack[4].result, RRR_OK);
    regsim_flash_erase_all();
}

/* ---- a referenced robot (robots/paper-referenced.yaml): it powers up anywhere and homes ---- */

static robot_desc_t REF;
static rrr_homing_config_t REF_HOMING;

/* The board image as built for the referenced robot (its model is the paper's, the built one):
 * its referencing for main.c, the plant's index for the model's timers. */
static void ref_config(regsim_config_t *c, double seconds)
{
    char err[400];
    if (robot_load("robots/paper-referenced.yaml", &REF, err, sizeof err))
        fail_msg("%s", err);
    robot_to_homing(&REF, &REF_HOMING);
    config(c, seconds);
    sim_hal_config_t e;
    memset(&e, 0, sizeof e);
    robot_to_sim_encoders(&REF, &e);
    c->has_index = e.has_index;
    for (int i = 0; i < 3; i++) {
        c->index_angle[i] = e.index_angle[i];
        c->index_period[i] = e.index_period[i];
        c->index_from_above[i] = e.index_from_above[i];
    }
}

/* A host's commands at their times, sent from the idle point. */
static struct {
    double t;
    rrr_cmd_t cmd;
    int sent;
} timed[8];
static int ntimed;
static uint16_t timed_seq;
static void timed_cmd(double t, int type, double x, double y, double phi, double move)
{
    memset(&timed[ntimed], 0, sizeof timed[ntimed]);
    timed[ntimed].t = t;
    timed[ntimed].cmd.type = (uint8_t)type;
    timed[ntimed].cmd.pose[0] = rr_from_double(x);
    timed[ntimed].cmd.pose[1] = rr_from_double(y);
    timed[ntimed].cmd.pose[2] = rr_from_double(phi);
    timed[ntimed].cmd.move_time = rr_from_double(move);
    ntimed++;
}
/* The board's frames as a host reads them, as they come (the model's TX buffer holds 65 KiB:
 * 3 s of telemetry): the first telemetry's mode and the acks. */
static struct {
    link_rx_t rx;
    int telemetry, acks;
    unsigned first_mode;
    link_ack_t ack[8];
} host_rx;
static void read_board_tx(void)
{
    uint8_t type, pay[LINK_MAX_PAYLOAD];
    uint16_t seq;
    size_t len;
    for (size_t i = 0; i < regsim.ntx; i++) {
        if (!link_rx_byte(&host_rx.rx, regsim.tx[i], &type, &seq, pay, &len))
            continue;
        rrr_telemetry_frame_t f;
        link_ack_t a;
        if (type == LINK_TELEMETRY && link_get_telemetry(pay, len, &f) == RRR_OK && host_rx.telemetry++ == 0)
            host_rx.first_mode = f.mode;
        else if (type == LINK_ACK && link_get_ack(pay, len, &a) == RRR_OK && host_rx.acks < 8)
            host_rx.ack[host_rx.acks++] = a;
    }
    regsim.ntx = 0;
}

static void send_timed(void)
{
    read_board_tx();
    for (int k = 0; k < ntimed; k++)
        if (!timed[k].sent && regsim.t >= timed[k].t - 1e-12) {
            uint8_t wire[LINK_MAX_WIRE];
            regsim_send(wire, cmd_frame(&timed[k].cmd, timed_seq++, wire, sizeof wire));
            timed[k].sent = 1;
        }
}

/* Power the referenced robot up with its joints at theta (at rest, its counters at 0 there) and
 * run the board's main until the end, the timed commands sent. */
static int run_referenced(const regsim_config_t *c, const double theta[3])
{
    plant_params_t p;
    robot_to_plant(&REF, &p);
    double x[3], q[PLANT_NQ], qd[PLANT_NQ] = {0};
    assert_int_equal(plant_fk(&p, theta, x, q), 0);
    assert_int_equal(regsim_init(c, &p, q, qd), 0);
    board_sim_homing = &REF_HOMING;
    regsim_systick_handler = SysTick_Handler;
    regsim_usart2_handler = USART2_IRQHandler;
    regsim_exit = on_exit_board;
    regsim_fault_handler = board_fault_stop;
    regsim_idle_hook = send_timed;
    timed_seq = 1;
    memset(&host_rx, 0, sizeof host_rx);
    link_rx_init(&host_rx.rx);
    const int why = setjmp(run_end);
    if (why == 0)
        board_main();
    read_board_tx();
    regsim_idle_hook = NULL;
    board_sim_homing = &rrr_built_homing;
    ntimed = 0;
    return why;
}

/* Homing on the board: the board image built for a referenced robot powers up at a start the
 * board does not know, in BOOT; ARM is refused "not homed"; HOME over USART2 homes it through
 * the timers' index capture (channel 3) within a count of the truth; then ARM and a move, no
 * fault. */
static void test_referenced_homes_over_usart(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    regsim_config_t c;
    ref_config(&c, 24.0);
    static const double starts[2][3] = {{2.25, -2.75, -0.95}, {2.0, -2.9, -0.9}};
    for (int s = 0; s < 2; s++) {
        timed_cmd(0.1, RRR_CMD_ARM, 0, 0, 0, 0);
        timed_cmd(0.2, RRR_CMD_HOME, 0, 0, 0, 0);
        timed_cmd(20.0, RRR_CMD_ARM, 0, 0, 0, 0);
        timed_cmd(20.1, RRR_CMD_SETPOINT, 0.36, 0.38, 0.2, 2.0);
        assert_int_equal(run_referenced(&c, starts[s]), REGSIM_END);
        const rrr_runtime_t *rt = board_runtime;
        const double rpc = 2 * M_PI / 100000.0;
        double worst = 0;
        for (int i = 0; i < 3; i++) /* the counters count from the start: the truth is its count */
            worst = fmax(worst, fabs(rr_to_double(rt->homing.offset[i]) / rpc - (double)regsim.enc_base[i]));
        const double *q = plant_q(&regsim.plant);
        const double miss = hypot(q[6] - 0.36, q[7] - 0.38);
        print_message("start (%g, %g, %g) rad: first mode %u; acks %u %u %u %u; homed in %.3f s, references within "
                      "%.2f counts of the truth; after the move %.3f mm from the target, mode %u, fault %u\n",
                      starts[s][0], starts[s][1], starts[s][2], host_rx.first_mode, host_rx.ack[0].result,
                      host_rx.ack[1].result, host_rx.ack[2].result, host_rx.ack[3].result,
                      rr_to_double(rt->homing.t_total), worst, 1e3 * miss, rt->safety.mode, rt->safety.fault);
        assert_int_equal(host_rx.first_mode, RRR_MODE_BOOT);
        assert_int_equal(host_rx.acks, 4);
        assert_int_equal(host_rx.ack[0].result, RRR_E_NOT_HOMED);
        assert_int_equal(host_rx.ack[1].result, RRR_OK);
        assert_int_equal(host_rx.ack[2].result, RRR_OK);
        assert_int_equal(host_rx.ack[3].result, RRR_OK);
        assert_int_equal(rt->homing.step, RRR_HOMING_DONE);
        assert_true(worst <= 1.0);
        assert_int_equal(rt->safety.fault, RRR_OK);
        assert_true(rt->safety.mode == RRR_MODE_RUNNING || rt->safety.mode == RRR_MODE_ARMED);
        assert_true(miss < 1e-3);
        assert_int_equal(regsim.clock_errors + regsim.unmapped_errors, 0);
        for (int i = 0; i < 3; i++) /* the edges the board counted are the pulses' */
            assert_int_equal(rt->joints.index_edges[i], regsim.index_edges[i]);
    }
}

/* The board's image applies its wiring (main.c: rrr_built_wiring, here board_sim_wiring): the
 * robot's motors 1 and 3 and encoders 2 and 3 wired reversed (the register simulation's plant)
 * and the image told so home and move as the normal robot does, every reference within a count
 * of the truth; an image told so of a robot wired the normal way refuses HOME, "moves against
 * its drive", on the first joint it believes reversed. */
static void test_referenced_wired_reversed(void **st)
{
    (void)st;
    static const double start[3] = {2.25, -2.75, -0.95};
    static const int motor[3] = {1, 0, 1}, encoder[3] = {0, 1, 1};
    static rrr_wiring_t told;
    double t_normal = 0;
    for (int k = 0; k < 3; k++) { /* the normal robot; reversed and told; told, not reversed */
        regsim_flash_erase_all();
        regsim_config_t c;
        ref_config(&c, 24.0);
        rrr_wiring_default(&told);
        for (int i = 0; i < 3 && k > 0; i++) {
            told.motor_sign[i] = (int8_t)(motor[i] ? -1 : 1);
            told.encoder_sign[i] = (int8_t)(encoder[i] ? -1 : 1);
            c.motor_reversed[i] = k == 1 && motor[i];
            c.encoder_reversed[i] = k == 1 && encoder[i];
        }
        board_sim_wiring = &told;
        timed_cmd(0.2, RRR_CMD_HOME, 0, 0, 0, 0);
        timed_cmd(20.0, RRR_CMD_ARM, 0, 0, 0, 0);
        timed_cmd(20.1, RRR_CMD_SETPOINT, 0.36, 0.38, 0.2, 2.0);
        const int why = run_referenced(&c, start);
        board_sim_wiring = &rrr_built_wiring;
        assert_int_equal(why, REGSIM_END);
        const rrr_runtime_t *rt = board_runtime;
        const double rpc = 2 * M_PI / 100000.0;
        double worst = 0;
        for (int i = 0; i < 3; i++) /* the truth: the start's count, counted down by a reversed encoder */
            worst = fmax(worst, fabs(rr_to_double(rt->homing.offset[i]) / rpc -
                                     (c.encoder_reversed[i] ? -1.0 : 1.0) * (double)regsim.enc_base[i]));
        const double *q = plant_q(&regsim.plant);
        const double miss = hypot(q[6] - 0.36, q[7] - 0.38);
        print_message("%s: homing step %d, fault %s (value %g) after %.3f s of homing; references within %.2f counts; "
                      "%.3f mm from the move's target\n",
                      k == 0   ? "wired the normal way"
                      : k == 1 ? "wired reversed, the image told"
                               : "told, not reversed",
                      (int)rt->homing.step, rrr_strerror(rt->safety.fault), rr_to_double(rt->safety.fault_value),
                      rr_to_double(rt->homing.t_total), worst, 1e3 * miss);
        if (k == 2) {
            assert_int_equal(rt->safety.fault, RRR_E_WIRING_REVERSED);
            assert_true(rr_to_double(rt->safety.fault_value) == 1.0);
            assert_false(regsim_bridges_enabled());
            continue;
        }
        assert_int_equal(rt->homing.step, RRR_HOMING_DONE);
        assert_true(worst <= 1.0);
        assert_int_equal(rt->safety.fault, RRR_OK);
        assert_true(miss < 1e-3);
        if (k == 0)
            t_normal = rr_to_double(rt->homing.t_total);
        else
            assert_true(fabs(rr_to_double(rt->homing.t_total) - t_normal) < 0.01);
    }
}

/* A dead index (index-dead on joint 2 from power-up) and an index not wired at all: HOME is
 * refused "no index edge", naming the joint, with the outputs off. */
static void test_referenced_no_index_refused(void **st)
{
    (void)st;
    regsim_flash_erase_all();
    static const double start[3] = {2.25, -2.75, -0.95};
    for (int k = 0; k < 2; k++) {
        regsim_config_t c;
        ref_config(&c, 30.0);
        if (k == 0) {
            c.faults[0].kind = SIM_FAULT_INDEX_DEAD;
            c.faults[0].joint = 1;
            c.faults[0].t = 0.0;
            c.nfaults = 1;
        } else {
            c.has_index = 0; /* no pulse reaches the capture: the index wire open */
        }
        timed_cmd(0.2, RRR_CMD_HOME, 0, 0, 0, 0);
        assert_int_equal(run_referenced(&c, start), REGSIM_END);
        const rrr_runtime_t *rt = board_runtime;
        print_message("%s: mode %u, fault %u (%s), joint %.0f, after %.3f s of homing; bridges %s\n",
                      k ? "no index wired" : "index-dead on joint 2", rt->safety.mode, rt->safety.fault,
                      rrr_strerror(rt->safety.fault), rr_to_double(rt->safety.fault_value),
                      rr_to_double(rt->homing.t_total), regsim_bridges_enabled() ? "on" : "off");
        assert_int_equal(rt->safety.mode, RRR_MODE_FAULT);
        assert_int_equal(rt->safety.fault, RRR_E_HOME_NO_INDEX);
        if (k == 0)
            assert_true(rr_to_double(rt->safety.fault_value) == 2.0);
        assert_false(regsim_bridges_enabled());
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boots_disarmed),
        cmocka_unit_test(test_arm_on_command),
        cmocka_unit_test(test_reset_cause_refuses_arm),
        cmocka_unit_test(test_watchdog_reset_boots_again),
        cmocka_unit_test(test_fault_handler_outputs_off),
        cmocka_unit_test(test_dead_crystal_stays_safe),
        cmocka_unit_test(test_encoder_wrap_both_ways),
        cmocka_unit_test(test_reversal_order),
        cmocka_unit_test(test_each_board_its_clock),
        cmocka_unit_test(test_clock_left_off_is_caught),
        cmocka_unit_test(test_stall_watchdog_resets),
        cmocka_unit_test(test_overrun_cuts_the_bridges),
        cmocka_unit_test(test_command_over_usart),
        cmocka_unit_test(test_config_save_and_boot),
        cmocka_unit_test(test_config_save_outlasts_erase),
        cmocka_unit_test(test_config_power_cut_every_step),
        cmocka_unit_test(test_config_damaged_latches),
        cmocka_unit_test(test_config_version_1_home_counts_ignored),
        cmocka_unit_test(test_referenced_homes_over_usart),
        cmocka_unit_test(test_referenced_no_index_refused),
        cmocka_unit_test(test_referenced_wired_reversed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
