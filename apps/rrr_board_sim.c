/*
 * rrr-board-sim - one of the paper's scenarios run by the F405 board's own HAL (board_hal.c:
 * its encoder timers with the 16-bit extension, its PWM, direction and enable pins, SysTick,
 * the watchdog) on the register-level simulation (firmware/emulation/regsim) against the plant.
 * The CSV has rrr-sim's columns; the path is rrr-sim's with --pwm-steps 4200 (the board's PWM)
 * to the builds' rounding. A stalled loop (--stall-at) or a fault exception (--fault-at) shows
 * what the board does then.
 */
#include <getopt.h>
#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "board_hal.h"
#include "cli.h"
#include "fault_spec.h"
#include "robot_file.h"
#include "paper.h"
#include "regsim.h"
#include "runtime.h"
#include "sim_csv.h"

static board_t board;
static rrr_runtime_t rt;
static jmp_buf run_end;

static void systick(void) { board_systick_isr(&board); }
static void usart2(void) { board_usart2_isr(&board); }
static void leave(int why) { longjmp(run_end, why); }

static const char USAGE[] =
    "usage: rrr-board-sim --scenario pd|pid [options]\n"
    "  --duration S      simulated time [s] (default: the scenario's)\n"
    "  --csv FILE        rrr-sim's columns, every --csv-every S (default 0.01)\n"
    "  --stall-at T      the board's loop hangs at time T: the watchdog's reset follows\n"
    "  --fault-at T      a fault exception at time T (the handler turns the bridges off)\n"
    "  --board NAME      stm32f405 (default: a crystal) or nucleo_f446re (the ST-LINK's clock in bypass)\n"
    "  --inject KIND:JOINT@T   repeatable: encoder-stuck, encoder-glitch=N, motor-open, overrun=MS\n"
    "  --robot FILE      the simulated robot's description (robots/README.md; default the paper's);\n"
    "                    the board's own model is the one it was built with (make cross ROBOT=FILE)\n"
    "  --help\n";

typedef struct {
    int pid;
    const board_desc_t *board;
    double duration, csv_every, stall_at, fault_at;
    const char *csv;
    sim_hal_config_t faults; /* the injected faults (fault_spec_parse fills its list) */
    const char *robot;       /* --robot: the plant's description file */
} opts_t;

static int parse(int argc, char **argv, opts_t *o)
{
    static const struct option long_opts[] = {
        {"scenario", required_argument, NULL, 's'}, {"duration", required_argument, NULL, 'd'},
        {"csv", required_argument, NULL, 'c'},      {"csv-every", required_argument, NULL, 'e'},
        {"stall-at", required_argument, NULL, 't'}, {"fault-at", required_argument, NULL, 'f'},
        {"inject", required_argument, NULL, 'i'},   {"board", required_argument, NULL, 'b'},
        {"robot", required_argument, NULL, 'r'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    int scen = -1, k, li = -1;
    opterr = 0;
    while ((k = getopt_long(argc, argv, "", long_opts, &li)) != -1) {
        char opt[32] = "--";
        if (li >= 0)
            strncat(opt, long_opts[li].name, sizeof opt - 3);
        li = -1;
        switch (k) {
        case 's':
            if (strcmp(optarg, "pd") != 0 && strcmp(optarg, "pid") != 0)
                return cli_fail("--scenario '%s': expected pd or pid", optarg);
            scen = strcmp(optarg, "pid") == 0;
            break;
        case 'd': if (cli_number(opt, optarg, 1e-3, 3600, "a duration [s]", &o->duration)) return 2; break;
        case 'c': o->csv = optarg; break;
        case 'r': o->robot = optarg; break;
        case 'e': if (cli_number(opt, optarg, 1e-3, 3600, "a row interval [s]", &o->csv_every)) return 2; break;
        case 't': if (cli_number(opt, optarg, 0, 3600, "a time [s]", &o->stall_at)) return 2; break;
        case 'f': if (cli_number(opt, optarg, 0, 3600, "a time [s]", &o->fault_at)) return 2; break;
        case 'i': {
            char msg[256];
            if (fault_spec_parse(&o->faults, optarg, msg, sizeof msg))
                return cli_fail("--inject: %s", msg);
            const sim_fault_kind_t kind = o->faults.faults[o->faults.nfaults - 1].kind;
            if (kind == SIM_FAULT_ENCODER_NOISE || kind == SIM_FAULT_SINK_FAIL)
                return cli_fail("--inject '%s': not modelled on the board's registers (encoder-stuck, "
                                "encoder-glitch=N, motor-open, overrun=MS are)", optarg);
            break;
        }
        case 'b': {
            static const board_desc_t *const boards[] = {&board_stm32f405, &board_nucleo_f446re};
            o->board = NULL;
            for (unsigned n = 0; n < sizeof boards / sizeof boards[0]; n++)
                if (strcmp(optarg, boards[n]->name) == 0)
                    o->board = boards[n];
            if (!o->board)
                return cli_fail("--board '%s': expected stm32f405 or nucleo_f446re", optarg);
            break;
        }
        case 'h': fputs(USAGE, stdout); return 1;
        default: return cli_fail("%s: unknown option or missing value (see --help)", argv[optind - 1]);
        }
    }
    if (optind < argc)
        return cli_fail("'%s': unexpected argument (see --help)", argv[optind]);
    if (scen < 0)
        return cli_fail("--scenario pd|pid is required");
    o->pid = scen;
    return 0;
}

/* Power on with the plant at the scenario's start, the board's counters homed there, the
 * runtime started as rrr-sim starts it. */
static int power_on(const opts_t *o, const rrr_paper_scenario_t *sc)
{
    plant_params_t p;
    robot_desc_t d;
    robot_paper(&d);
    plant_params_built(&p); /* the robot the build is for, unless --robot */
    double supply = rr_to_double(rrr_built_supply);
    int32_t counts = rrr_built_counts_per_rev;
    if (o->robot) {
        char err[400];
        if (robot_load(o->robot, &d, err, sizeof err))
            return cli_fail("--robot %s", err);
        if (d.counts_per_rev != rrr_built_counts_per_rev || d.supply != supply) /* the board's own */
            return cli_fail("--robot %s: the board's image reads %d counts per turn and drives %g V bridges "
                            "(built for %s); this file has %d and %g V", o->robot, (int)rrr_built_counts_per_rev,
                            supply, rrr_model_built.source, (int)d.counts_per_rev, d.supply);
        robot_to_plant(&d, &p);
    }
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (plant_ik(&p, sc->x0, q))
        return cli_fail("the start pose is unreachable");
    regsim_config_t rc = {supply, counts, 1e-3, 1e-3, 1e9, o->stall_at, o->fault_at, 0, o->board->hse_bypass, 0,
                          {{0}}, 0, -1};
    rc.nfaults = o->faults.nfaults;
    memcpy(rc.faults, o->faults.faults, sizeof rc.faults);
    if (regsim_init(&rc, &p, q, qd))
        return cli_fail("the register simulation refused its configuration");
    regsim_systick_handler = systick;
    regsim_usart2_handler = usart2;
    regsim_fault_handler = board_fault_stop;
    regsim_exit = leave;
    board_config_t bc = {RR(48.0), 100000, {0, 0, 0}, 1000u, 10u};
    for (int i = 0; i < 3; i++) /* the counters read 0 at power-on: homed at the start pose */
        bc.home_counts[i] = -(int32_t)floor(q[i] * 100000.0 / (2 * M_PI));
    if (board_init(&board, o->board, &bc))
        return cli_fail("board_init: the clocks did not start");
    const rrr_hal_t hal = board_hal_bind(&board);
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    cfg.law = (rrr_law_t)sc->law;
    cfg.check_compute_time = 0; /* the model's time passes only between ticks */
    real_t yhat0[RRR_NY];
    for (int k = 0; k < RRR_NY; k++)
        yhat0[k] = rr_from_double(q[3 + k] + sc->est_init_error[k]);
    rrr_err_t e = rrr_runtime_init(&rt, &rrr_model_built, &cfg, &hal);
    if (e == RRR_OK)
        e = rrr_runtime_start(&rt, &sc->traj, yhat0);
    if (e != RRR_OK)
        return cli_fail("the runtime refused the scenario: %s", rrr_strerror(e));
    return 0;
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-board-sim");
    static opts_t o; /* zero: no faults */
    o.duration = -1.0, o.csv_every = 0.01, o.stall_at = -1.0, o.fault_at = -1.0, o.board = &board_stm32f405;
    int pr = parse(argc, argv, &o);
    if (pr)
        return pr == 1 ? 0 : 2;
    rrr_paper_scenario_t sc;
    rrr_paper_scenario(o.pid, &sc);
    const double duration = o.duration > 0 ? o.duration : sc.duration;
    cli_out_t out = {{0}, {0}, NULL};
    csv_t csv = {NULL, o.csv_every, 0, 1};
    if (o.csv) {
        if (cli_out_open(&out, "--csv", o.csv))
            return 2;
        csv.f = out.f;
        csv_header(&csv);
    }
    if (power_on(&o, &sc)) {
        cli_out_abort(&out);
        return 2;
    }
    volatile double end_t = 0;
    cli_stop_on_signals(); /* SIGINT, SIGTERM: the run ends at its next tick, the CSV complete */
    const int why = setjmp(run_end);
    if (why == 0) {
        for (;;) { /* the tick, its row, then the board waits for SysTick (simulated time passes) */
            rrr_runtime_tick(&rt);
            double u[3];
            regsim_bridge_voltages(u);
            const scenario_row_t row = {regsim.t, plant_q(&regsim.plant), plant_qdot(&regsim.plant), u, &rt.frame, &rt};
            if (csv.f)
                csv_row(&csv, &row);
            end_t = regsim.t;
            if (regsim.t >= duration - 1e-9 || cli_stop_requested())
                break;
            (void)rrr_runtime_boundary(&rt, rt.hal.wait_tick(rt.hal.ctx));
        }
    }
    int status = cli_out_commit(&out, "--csv") ? 1 : 0;
    const double *q = plant_q(&regsim.plant);
    printf("scenario            %s on the %s board's HAL, register-level simulation (%g s)\n", o.pid ? "pid" : "pd",
           o.board->name, (double)end_t);
    printf("final pose          %.9f %.9f %.9f\n", q[6], q[7], q[8]);
    printf("mode, fault         %u, %s", rt.frame.mode, rrr_strerror(rt.safety.fault));
    if (rt.safety.fault != RRR_OK)
        printf(" at t = %.3f s", (double)rt.safety.fault_tick * 1e-3);
    printf("\n");
    printf("register model      %s\n", regsim.first_error[0] ? regsim.first_error : "no error");
    if (cli_stop_requested())
        printf("stopped             by %s at t = %.3f s: the run ends there, its CSV complete\n",
               cli_signal_name(cli_stop_requested()), (double)end_t);
    if (why == REGSIM_RESET)
        printf("watchdog reset      at %.4f s; bridges off since %.4f s\n", regsim.reset_at, regsim.bridges_off_since);
    return regsim.clock_errors || regsim.unmapped_errors ? 1 : status;
}
