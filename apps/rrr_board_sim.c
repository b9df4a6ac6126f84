/*
 * rrr-board-sim - the F405 board's own program (main.c's board_main: the pins safe,
 * the configuration kept in flash, board_init, the runtime booted disarmed, the loop) and its
 * HAL (board_hal.c: the encoder timers with the 16-bit extension, the PWM, direction and enable
 * pins, SysTick, the watchdog, USART2) on the register-level simulation
 * (sim_hal/regsim) against the plant, powered on at rest at its jig's pose (JIG_POSE, a robot
 * without referencing), or, for a referenced robot (--robot FILE with referencing), anywhere:
 * --start-joints T1,T2,T3 sets the plant's joints. The counters read 0 there and the board
 * boots in BOOT either way: a referenced robot homes on a HOME command (--command-at T:home)
 * through its index capture (TIM2..4 CH3), one on its jig is told where it stands by a JIG
 * (--command-at T:jig,X,Y,PHI; a scenario's commands begin with one, as its host would send).
 * Commands reach it as a bench PC's would: COMMAND frames (firmware/io/link.h) on USART2 RX at
 * 2 Mbaud, through the board's interrupt handler, applied at its tick boundary; its ACK frames
 * come back on USART2 TX and are reported. --command-at takes rrr-hil-plant's lines
 * (bench_cmd.h); --scenario pd|pid is --command-at 0:scenario,pd|pid. The CSV has rrr-sim's
 * columns. A stalled loop (--stall-at) or a fault exception (--fault-at) shows what the board
 * does then. A watchdog reset (a stall, an --inject overrun=MS of 10 ms or more) is what a real
 * board does: the bridges off, then the board boots again through its main (its RAM zeroed, the
 * flash kept), latches "the board restarted" with the reset flags and refuses to drive until
 * CLEAR; the later commands reach it and are answered. The summary (and --summary-json) names
 * each reset, its time and the flags the board reported, the commands it cut off, and the
 * faults latched in the run (the first, the last, how many; a CLEAR does not remove them).
 */
#include <getopt.h>
#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_cmd.h"
#include "platform/stm32f4/board_hal.h"
#include "cli.h"
#include "fault_log.h"
#include "fault_spec.h"
#include "gains_words.h"
#include "robot_file.h"
#include "runtime/paper.h"
#include "io/link.h"
#include "regsim/regsim.h"
#include "runtime/runtime.h"
#include "runtime/safety.h"
#include "sim_csv.h"

/* main.c's interrupt handlers, the vector table's entries */
void SysTick_Handler(void);
void USART2_IRQHandler(void);

static jmp_buf run_end;
static volatile int left_why; /* why the board's program was left (REGSIM_END, REGSIM_RESET, ...) */
static void leave(int why)
{
    left_why = why;
    longjmp(run_end, why);
}

/* Where the simulated robot without referencing stands at power-on: its jig, the PD scenario's
 * start pose (the board does not know it: a JIG tells it) */
static const double JIG_POSE[3] = {0.36, 0.38, 0.2};

static const char USAGE[] =
    "usage: rrr-board-sim --scenario pd|pid|idle [options]\n"
    "  The board boots through its own main, disarmed and in BOOT, the robot at rest on its jig at\n"
    "  (0.36, 0.38, 0.2) (BOOT until JIG), or anywhere for a referenced robot (--robot with\n"
    "  referencing: BOOT until HOME); pd and pid are --command-at 0:scenario,pd|pid (a JIG at the\n"
    "  jig's pose while the robot stands on it, the paper's gains, ARM, its motion), idle sends\n"
    "  nothing by itself.\n"
    "  --command-at T:CMD[,V...]  repeatable: a command frame for the board's USART2 at T s, in\n"
    "                    rrr-hil-plant's words: arm, disarm, stop, estop, clear, heartbeat, save,\n"
    "                    defaults, home, jig,X,Y,PHI, setpoint,X,Y,PHI[,MOVE], move,X,Y,PHI,MOVE,\n"
    "                    circle,CX,CY,R,W[,PHI],\n"
    "                    gains,pd,KP,KD, gains,pid,KP,KI,KD, scenario,pd|pid; each ack is printed\n"
    "  --duration S      simulated time [s] (default: pd 3, pid 5, idle 10); each time T of\n"
    "                    --command-at, --stall-at, --fault-at and --inject comes before it\n"
    "  --csv FILE        rrr-sim's columns, every --csv-every S (default 0.01)\n"
    "  --summary-json FILE   the run's figures: the faults latched (the first, the last, how many),\n"
    "                    each watchdog reset (time, the reset flags the board reported), the commands\n"
    "                    (sent, answered, accepted, cut off by a reset)\n"
    "  --stall-at T      the board's loop hangs at time T: the watchdog's reset follows, and the\n"
    "                    board boots again (as after an --inject overrun=MS of 10 ms or more)\n"
    "  --fault-at T      a fault exception at time T (the handler turns the bridges off; the\n"
    "                    watchdog's reset follows)\n"
    "  --board NAME      stm32f405 (default: a crystal) or nucleo_f446re (the ST-LINK's clock in bypass)\n"
    "  --inject KIND:JOINT@T   repeatable: encoder-stuck, encoder-glitch=N (counts), motor-open,\n"
    "                    index-dead (a referenced robot's), overrun=MS (milliseconds), as rrr-sim's\n"
    "  --robot FILE      the simulated robot's description (robots/README.md; default the paper's);\n"
    "                    the board's own model is the one it was built with (make cross ROBOT=FILE),\n"
    "                    which a referenced file's must be: its referencing is then the board's, as\n"
    "                    an image built with ROBOT=FILE has it, and its index the plant's\n"
    "  --start-joints T1,T2,T3   a referenced robot powers up with its joints there [rad] (the\n"
    "                    working mode's pose; default the home pose's), its counters at 0\n"
    "  --help\n";

typedef struct {
    int scenario; /* 0 pd, 1 pid, 2 idle */
    const board_desc_t *board;
    double duration, csv_every, stall_at, fault_at;
    const char *csv, *summary_json;
    sim_hal_config_t faults; /* the injected faults (fault_spec_parse fills its list) */
    const char *robot;       /* --robot: the plant's description file */
    int start_joints;        /* --start-joints: the plant powers up at start_theta */
    double start_theta[3];
    bench_cmd_t *planned; /* --scenario's commands, then --command-at, in the order given */
    int nplanned, cap;
} opts_t;

#define PLANNED_MAX 100000

static int add_planned(opts_t *o, const char *spec)
{
    if (o->nplanned == PLANNED_MAX)
        return cli_fail("--command-at: at most %d", PLANNED_MAX);
    if (o->nplanned == o->cap) {
        const int cap = o->cap ? 2 * o->cap : 16;
        bench_cmd_t *p = realloc(o->planned, (size_t)cap * sizeof *p);
        if (!p)
            return cli_fail("out of memory");
        o->planned = p;
        o->cap = cap;
    }
    char err[300];
    if (bench_cmd_parse(spec, &o->planned[o->nplanned], err, sizeof err))
        return cli_fail("--command-at %s", err);
    o->nplanned++;
    return 0;
}

static int parse(int argc, char **argv, opts_t *o)
{
    static const struct option long_opts[] = {{"scenario", required_argument, NULL, 's'},
                                              {"duration", required_argument, NULL, 'd'},
                                              {"csv", required_argument, NULL, 'c'},
                                              {"csv-every", required_argument, NULL, 'e'},
                                              {"stall-at", required_argument, NULL, 't'},
                                              {"fault-at", required_argument, NULL, 'f'},
                                              {"inject", required_argument, NULL, 'i'},
                                              {"board", required_argument, NULL, 'b'},
                                              {"robot", required_argument, NULL, 'r'},
                                              {"command-at", required_argument, NULL, 'a'},
                                              {"summary-json", required_argument, NULL, 'j'},
                                              {"start-joints", required_argument, NULL, 'J'},
                                              {"help", no_argument, NULL, 'h'},
                                              {NULL, 0, NULL, 0}};
    int scen = -1, k, li = -1;
    const char **cmd_specs = NULL;
    int ncmd = 0;
    opterr = 0;
    while ((k = getopt_long(argc, argv, "", long_opts, &li)) != -1) {
        char opt[32] = "--";
        if (li >= 0)
            strncat(opt, long_opts[li].name, sizeof opt - 3);
        li = -1;
        switch (k) {
        case 's':
            if (strcmp(optarg, "pd") == 0)
                scen = 0;
            else if (strcmp(optarg, "pid") == 0)
                scen = 1;
            else if (strcmp(optarg, "idle") == 0)
                scen = 2;
            else {
                free(cmd_specs);
                return cli_fail("--scenario '%s': expected pd, pid or idle", optarg);
            }
            break;
        case 'a': {
            const char **p = realloc(cmd_specs, (size_t)(ncmd + 1) * sizeof *p);
            if (!p) {
                free(cmd_specs);
                return cli_fail("out of memory");
            }
            cmd_specs = p;
            cmd_specs[ncmd++] = optarg;
            break;
        }
        case 'd':
            if (cli_number(opt, optarg, 1e-3, 3600, "a duration [s]", &o->duration))
                goto bad;
            break;
        case 'c': o->csv = optarg; break;
        case 'j': o->summary_json = optarg; break;
        case 'r': o->robot = optarg; break;
        case 'J':
            o->start_joints = 1;
            if (cli_list(opt, optarg, 3, 0, -6.3, 6.3, "joint angles T1,T2,T3 [rad]", o->start_theta))
                goto bad;
            break;
        case 'e':
            if (cli_number(opt, optarg, 1e-3, 3600, "a row interval [s]", &o->csv_every))
                goto bad;
            break;
        case 't':
            if (cli_number(opt, optarg, 0, 3600, "a time [s]", &o->stall_at))
                goto bad;
            break;
        case 'f':
            if (cli_number(opt, optarg, 0, 3600, "a time [s]", &o->fault_at))
                goto bad;
            break;
        case 'i': {
            char msg[256];
            if (fault_spec_parse(&o->faults, optarg, msg, sizeof msg)) {
                cli_fail("--inject: %s", msg);
                goto bad;
            }
            const sim_fault_kind_t kind = o->faults.faults[o->faults.nfaults - 1].kind;
            if (kind == SIM_FAULT_ENCODER_NOISE || kind == SIM_FAULT_SINK_FAIL) {
                cli_fail("--inject '%s': not modelled on the board's registers (encoder-stuck, "
                         "encoder-glitch=N, motor-open, index-dead, overrun=MS are)",
                         optarg);
                goto bad;
            }
            break;
        }
        case 'b': {
            static const board_desc_t *const boards[] = {&board_stm32f405, &board_nucleo_f446re};
            o->board = NULL;
            for (unsigned n = 0; n < sizeof boards / sizeof boards[0]; n++)
                if (strcmp(optarg, boards[n]->name) == 0)
                    o->board = boards[n];
            if (!o->board) {
                cli_fail("--board '%s': expected stm32f405 or nucleo_f446re", optarg);
                goto bad;
            }
            break;
        }
        case 'h':
            fputs(USAGE, stdout);
            free(cmd_specs);
            return 1;
        default: cli_fail("%s: unknown option or missing value (see --help)", argv[optind - 1]); goto bad;
        }
    }
    if (optind < argc) {
        cli_fail("'%s': unexpected argument (see --help)", argv[optind]);
        goto bad;
    }
    if (scen < 0) {
        cli_fail("--scenario pd|pid|idle is required");
        goto bad;
    }
    o->scenario = scen;
    if (o->duration < 0)
        o->duration = scen == 0 ? 3.0 : scen == 1 ? 5.0 : 10.0;
    /* A time the run never reaches would be silently without effect: refused, as rrr-sim refuses
     * an --inject onset. The board's last tick is at the duration, and a hang, an exception, a
     * fault or a frame at that tick shows nothing before the run ends. */
    if (o->stall_at >= o->duration) {
        cli_fail("--stall-at %g: at or after the run's end (--duration %g s): the loop would never hang", o->stall_at,
                 o->duration);
        goto bad;
    }
    if (o->fault_at >= o->duration) {
        cli_fail("--fault-at %g: at or after the run's end (--duration %g s): the fault exception would never be "
                 "raised",
                 o->fault_at, o->duration);
        goto bad;
    }
    char end_err[200];
    if (fault_spec_check_end(&o->faults, o->duration, end_err, sizeof end_err)) {
        cli_fail("%s", end_err);
        goto bad;
    }
    if (scen < 2) { /* the scenario's commands first, at 0 s */
        if (add_planned(o, scen ? "0:scenario,pid" : "0:scenario,pd"))
            goto bad;
    }
    for (int n = 0; n < ncmd; n++) {
        if (add_planned(o, cmd_specs[n]))
            goto bad;
        if (o->planned[o->nplanned - 1].t >= o->duration) {
            cli_fail("--command-at '%s': at or after the run's end (--duration %g s): it would never be sent",
                     cmd_specs[n], o->duration);
            goto bad;
        }
    }
    free(cmd_specs);
    return 0;
bad:
    free(cmd_specs);
    return 2;
}

/* ---- the host's side of USART2: command frames out, telemetry and acks in ---- */

typedef struct {
    const opts_t *o;
    csv_t *csv;
    uint16_t seq;   /* the next command frame's */
    int next_line;  /* the next --command-at line to send */
    int board_mode; /* the mode of the board's last telemetry (-1: none yet) */
    int on_jig;     /* the robot (without referencing) stands on its jig, no JIG sent yet */
    link_rx_t rx;
    uint32_t telemetry, acks, acks_ok, frames_sent;
    /* the frames sent, for their acks' words */
    uint16_t *sent_seq;
    int *sent_line;
    uint8_t *sent_type;
    rrr_cmd_t *sent_cmd; /* the command each carried (a refusal's words: its gains) */
    int nsent, cap;
    uint8_t *sent_fate; /* 0 waiting, 1 answered, 2 cut off by a watchdog reset */
    uint32_t last_tick; /* the runtime's tick of the last CSV row */
    int rows;
    double end_t;
    /* the board's boots: the faults latched in the run, on its clock from this boot's start */
    double boot_t;
    fault_log_t faults;
    /* the watchdog resets (the first RESETS_KEPT in detail) */
    unsigned resets;
    int exception_reset; /* a reset followed the --fault-at exception */
    struct {
        double t, bridges_off;
        double off_home; /* how far the platform stood from the jig's pose at the reboot [m] */
        int flags;       /* RCC_CSR >> 24 as the board reported it at boot (-1: not yet) */
        unsigned cut;    /* command frames sent and not answered before it */
    } reset[8];
    /* the last homing: how it ended, on the run's clock, and its references against the truth */
    int homing_step_seen;          /* the board's homing step at the last idle point */
    int homings;                   /* homings that ended (homed or refused) */
    int homing_result;             /* RRR_OK, or the fault that ended it */
    int homing_joint;              /* the refusal's joint (1..3), 0: none */
    double homing_at, homing_time; /* when it ended [s], how long it took [s] */
    double reference_error_counts[3];
    double homing_pose_error, homing_phi_error; /* the estimate's start against the platform [m, rad] */
} host_t;
#define RESETS_KEPT 8

static host_t host;

/* The frames the board sent since the last idle point: telemetry gives its mode, each ACK is
 * reported with the line it answers. The model's TX buffer is emptied, as a host reads it. */
static void read_tx(host_t *h)
{
    uint8_t type, pay[LINK_MAX_PAYLOAD];
    uint16_t seq;
    size_t len;
    for (size_t i = 0; i < regsim.ntx; i++) {
        if (!link_rx_byte(&h->rx, regsim.tx[i], &type, &seq, pay, &len))
            continue;
        rrr_telemetry_frame_t f;
        link_ack_t ak;
        if (type == LINK_TELEMETRY && link_get_telemetry(pay, len, &f) == RRR_OK) {
            h->telemetry++;
            h->board_mode = f.mode;
            const unsigned r = h->resets - 1; /* the board's report of why it started again */
            if (h->resets && r < RESETS_KEPT && h->reset[r].flags < 0 && f.fault == RRR_E_RESET)
                h->reset[r].flags = (int)rr_to_double(f.fault_value);
        } else if (type == LINK_ACK && link_get_ack(pay, len, &ak) == RRR_OK) {
            h->acks++;
            h->acks_ok += ak.result == RRR_OK;
            int k = h->nsent - 1;
            while (k >= 0 && h->sent_seq[k] != ak.cmd_seq)
                k--;
            /* the ACK carries the code alone: a GAINS refusal's condition is recomputed from the
             * gains sent and the board's model, in rrr-sim's words (gains_words_command) */
            char words[300];
            snprintf(words, sizeof words, "%s", ak.result == RRR_OK ? "ok" : rrr_strerror((rrr_err_t)ak.result));
            if (k >= 0)
                gains_words_command(&h->sent_cmd[k], &rrr_model_built, NULL, (rrr_err_t)ak.result, words, sizeof words);
            if (k >= 0 && h->sent_cmd[k].type == RRR_CMD_HOME && ak.result == RRR_E_CONFIG) /* rrr-sim's words */
                snprintf(words, sizeof words,
                         "HOME needs a robot file with referencing (stops, index): this robot "
                         "was started at a known pose (on a jig) and needs no homing");
            if (k >= 0 && h->sent_fate[k] == 0)
                h->sent_fate[k] = 1;
            if (k >= 0)
                printf("board-sim: ack of command frame %u (%s of --command-at #%d at %g s) at t = %.3f s: %s\n",
                       ak.cmd_seq, bench_cmd_name(h->sent_type[k]), h->sent_line[k] + 1,
                       h->o->planned[h->sent_line[k]].t, regsim.t, words);
            else
                printf("board-sim: ack of command frame %u at t = %.3f s: %s\n", ak.cmd_seq, regsim.t, words);
        }
    }
    regsim.ntx = 0;
}

/* The lines now due, each line's frames together onto USART2 RX (the model sends them at
 * 2 Mbaud from this tick on); a line that does not fit in the model's RX buffer waits. A
 * scenario's ARM goes only to an idle board, as rrr-hil-plant sends it; to a board in BOOT whose
 * robot still stands on its jig (powered up there, not reset since), a JIG at the jig's pose
 * goes first, as the robot's host knows where it put it. */
static void send_due(host_t *h)
{
    const opts_t *o = h->o;
    while (h->next_line < o->nplanned && regsim.t >= o->planned[h->next_line].t - 1e-12) {
        const bench_cmd_t *bc = &o->planned[h->next_line];
        uint8_t wire[BENCH_CMD_MAX + 1][LINK_MAX_WIRE];
        size_t n[BENCH_CMD_MAX + 1], total = 0;
        int nf = 0;
        uint8_t types[BENCH_CMD_MAX + 1];
        int which[BENCH_CMD_MAX + 1];
        rrr_cmd_t jig;
        memset(&jig, 0, sizeof jig);
        jig.type = RRR_CMD_JIG;
        for (int k = 0; k < 3; k++)
            jig.pose[k] = rr_from_double(JIG_POSE[k]);
        const int jig_first = bc->arm_at >= 0 && h->on_jig && (h->board_mode < 0 || h->board_mode == RRR_MODE_BOOT);
        for (int i = jig_first ? -1 : 0; i < bc->n; i++) {
            if (i == bc->arm_at && !jig_first && !(h->board_mode < 0 || h->board_mode == RRR_MODE_IDLE))
                continue;
            const rrr_cmd_t *c = i < 0 ? &jig : &bc->c[i];
            uint8_t pay[LINK_MAX_PAYLOAD];
            n[nf] = link_pack(LINK_COMMAND, (uint16_t)(h->seq + nf), pay, link_put_command(c, pay), wire[nf],
                              sizeof wire[nf]);
            types[nf] = c->type;
            which[nf] = i;
            total += n[nf++];
        }
        if (REGSIM_RX_MAX - regsim.nrx < total)
            return; /* the next tick */
        if (h->nsent + nf > h->cap) {
            const int cap = h->cap ? 2 * h->cap : 64;
            uint16_t *a = realloc(h->sent_seq, (size_t)cap * sizeof *a);
            if (a)
                h->sent_seq = a;
            int *b = realloc(h->sent_line, (size_t)cap * sizeof *b);
            if (b)
                h->sent_line = b;
            uint8_t *c = realloc(h->sent_type, (size_t)cap * sizeof *c);
            if (c)
                h->sent_type = c;
            rrr_cmd_t *d = realloc(h->sent_cmd, (size_t)cap * sizeof *d);
            if (d)
                h->sent_cmd = d;
            uint8_t *e = realloc(h->sent_fate, (size_t)cap * sizeof *e);
            if (e)
                h->sent_fate = e;
            if (!a || !b || !c || !d || !e) {
                fprintf(stderr, "rrr-board-sim: out of memory\n");
                exit(1);
            }
            h->cap = cap;
        }
        for (int f = 0; f < nf; f++) {
            if (types[f] == RRR_CMD_JIG)
                h->on_jig = 0; /* told (by the scenario's JIG or the user's): from now on it moves */
            regsim_send(wire[f], n[f]);
            h->sent_seq[h->nsent] = h->seq++;
            h->sent_line[h->nsent] = h->next_line;
            h->sent_cmd[h->nsent] = which[f] < 0 ? jig : bc->c[which[f]];
            h->sent_fate[h->nsent] = 0;
            h->sent_type[h->nsent++] = types[f];
            h->frames_sent++;
        }
        h->next_line++;
    }
}

/* The idle point after each of the board's ticks: its row (the runtime's frame, the plant's
 * truth, the voltages the pins now apply), the board's frames, the commands due. */
/* The fault latched now into the run's record, on the run's clock: after each tick, before the
 * board applies the commands it received (a CLEAR in the same loop would remove it unseen),
 * and at each idle point. */
static void see_fault(void)
{
    host_t *h = &host;
    const rrr_runtime_t *rt = board_runtime;
    fault_log_see(&h->faults, rt->safety.fault, rt->safety.fault_tick, h->boot_t + (double)rt->safety.fault_tick * 1e-3,
                  rr_to_double(rt->safety.fault_value));
}

/* The board's homing ended (homed, DONE, or refused, FAILED): its time, and each reference
 * against the truth in counts. The board's counters count from where the robot powered up (a
 * timer's count is the plant's less enc_base), a reading is the middle of its count, and the
 * reference puts the joint at reading + offset: the truth is enc_base's count. */
static void see_homing(host_t *h, const rrr_runtime_t *rt)
{
    const int step = (int)rt->homing.step;
    if (step == h->homing_step_seen)
        return;
    h->homing_step_seen = step;
    if (step != RRR_HOMING_DONE && step != RRR_HOMING_FAILED)
        return;
    h->homings++;
    h->homing_at = regsim.t;
    h->homing_time = rr_to_double(rt->homing.t_total);
    h->homing_result = step == RRR_HOMING_DONE && rt->safety.mode == RRR_MODE_IDLE ? RRR_OK
                       : rt->safety.fault != RRR_OK                                ? rt->safety.fault
                                                                                   : RRR_E_STATE;
    /* the joint a refusal names (the path check names none) */
    h->homing_joint = step == RRR_HOMING_FAILED && h->homing_result != RRR_E_HOME_PATH ? rt->homing.fail_joint + 1 : 0;
    const double rpc = 2 * M_PI / (double)regsim.cfg.counts_per_rev;
    for (int i = 0; i < 3; i++)
        h->reference_error_counts[i] = /* a counter counting down: the reading turned round (wiring.h) */
            rr_to_double(rt->homing.offset[i]) / rpc -
            (regsim.cfg.encoder_reversed[i] ? -1.0 : 1.0) * (double)regsim.enc_base[i];
    const double *q = plant_q(&regsim.plant);
    h->homing_pose_error = hypot(rr_to_double(rt->homing.y[3]) - q[6], rr_to_double(rt->homing.y[4]) - q[7]);
    h->homing_phi_error = fabs(rr_to_double(rt->homing.y[5]) - q[8]);
}

static void on_idle(void)
{
    host_t *h = &host;
    const rrr_runtime_t *rt = board_runtime;
    read_tx(h);
    see_fault();
    see_homing(h, rt);
    if (rt->tick != h->last_tick) { /* a tick ran since the last idle point (not a halted board's wait) */
        h->last_tick = rt->tick;
        double u[3];
        regsim_bridge_voltages(u);
        const scenario_row_t row = {regsim.t, plant_q(&regsim.plant), plant_qdot(&regsim.plant), u, &rt->frame, rt};
        if (h->csv->f)
            csv_row(h->csv, &row);
        h->rows++;
    }
    h->end_t = regsim.t;
    if (cli_stop_requested())
        leave(REGSIM_END);
    send_due(h);
}

/* The image's model against a file's: the geometry, inertia, drive and working mode, every value
 * as the build has it (the firmware's arithmetic is compiled in; the file must be its robot). */
static int same_model(const rrr_model_t *a, const rrr_model_t *b)
{
    return memcmp(a, b, offsetof(rrr_model_t, det_sign) + sizeof a->det_sign) == 0;
}

/* The board's referencing and wiring, as an image built for `d` has them (make cross
 * ROBOT=FILE): the file's, which main.c's board_main runs (board_sim_homing, board_sim_wiring). */
static rrr_homing_config_t sim_homing;
static rrr_wiring_t sim_wiring;

/* Power on with the plant at rest at the board's home pose (the counters read 0 there, as the
 * jig leaves them), or for a referenced robot at --start-joints (the counters read 0 there, where
 * the board does not know it stands), the flash erased (a new chip: the defaults), the handlers
 * wired. */
static int power_on(const opts_t *o, double duration)
{
    plant_params_t p;
    robot_desc_t d;
    robot_paper(&d);
    plant_params_built(&p); /* the robot the build is for, unless --robot */
    double supply = rr_to_double(rrr_built_supply);
    int32_t counts = rrr_built_counts_per_rev;
    board_sim_homing = &rrr_built_homing;
    board_sim_wiring = &rrr_built_wiring;
    if (o->robot) {
        char err[400];
        if (robot_load(o->robot, &d, err, sizeof err))
            return cli_fail("--robot %s", err);
        if (d.counts_per_rev != rrr_built_counts_per_rev || d.supply != supply) /* the board's own */
            return cli_fail("--robot %s: the board's image reads %d counts per turn and drives %g V bridges "
                            "(built for %s); this file has %d and %g V",
                            o->robot, (int)rrr_built_counts_per_rev, supply, rrr_model_built.source,
                            (int)d.counts_per_rev, d.supply);
        robot_to_plant(&d, &p);
        rrr_model_t m;
        robot_to_model(&d, &m);
        if (d.referenced && !same_model(&m, &rrr_model_built))
            return cli_fail("--robot %s: its referencing needs the board's image built for it (make ROBOT=%s): "
                            "the image's model is %s's",
                            o->robot, o->robot, rrr_model_built.source);
        robot_to_homing(&d, &sim_homing);
        if (d.referenced || rrr_built_homing.enabled)
            board_sim_homing = &sim_homing; /* the file's referencing, or none */
        robot_to_wiring(&d, &sim_wiring);   /* the board believes the file's wiring, */
        board_sim_wiring = &sim_wiring;
    }
    const int referenced = board_sim_homing->enabled;
    if (o->start_joints && !referenced)
        return cli_fail("--start-joints needs a referenced robot (--robot robots/paper-referenced.yaml): the board "
                        "built for %s takes the home pose for where it stands",
                        rrr_model_built.source);
    for (int k = 0; k < o->faults.nfaults; k++)
        if (o->faults.faults[k].kind == SIM_FAULT_INDEX_DEAD && !d.referenced)
            return cli_fail("--inject index-dead: the robot has no index (--robot with referencing)");
    const double *const home = JIG_POSE;
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (o->start_joints) {
        double th[3], x[3];
        for (int i = 0; i < 3; i++) { /* the joint angles as the stops count them, inside them */
            const double mid = 0.5 * (d.stop[i][0] + d.stop[i][1]);
            th[i] = mid + remainder(o->start_theta[i] - mid, 2 * M_PI);
            if (th[i] < d.stop[i][0] || th[i] > d.stop[i][1])
                return cli_fail("--start-joints: joint %d at %g rad is outside its stops [%g, %g] rad", i + 1, th[i],
                                d.stop[i][0], d.stop[i][1]);
        }
        if (plant_fk(&p, th, x, q))
            return cli_fail("--start-joints %g,%g,%g: the joints do not assemble in the working mode",
                            o->start_theta[0], o->start_theta[1], o->start_theta[2]);
    } else if (plant_ik(&p, home, q))
        return cli_fail("the board's home pose (%g, %g, %g) is unreachable for this robot", home[0], home[1], home[2]);
    /* the run ends after the board's tick at `duration` (half a tick on: the model's end check
     * follows its time step) */
    regsim_config_t rc;
    memset(&rc, 0, sizeof rc);
    rc.supply = supply;
    rc.counts_per_rev = counts;
    rc.tick_s = rc.plant_step = 1e-3;
    rc.end_at = duration + 0.5e-3;
    rc.stall_at = o->stall_at;
    rc.fault_at = o->fault_at;
    rc.hse_external = o->board->hse_bypass;
    rc.flash_cut_at = -1;
    rc.flash_sector = o->board->config_sector;
    rc.nfaults = o->faults.nfaults;
    memcpy(rc.faults, o->faults.faults, sizeof rc.faults);
    sim_hal_config_t enc; /* the plant's index and wiring, as rrr-sim's (robot_to_sim_encoders) */
    memset(&enc, 0, sizeof enc);
    robot_to_sim_encoders(&d, &enc);
    rc.has_index = enc.has_index;
    for (int i = 0; i < 3; i++) {
        rc.index_angle[i] = enc.index_angle[i];
        rc.index_period[i] = enc.index_period[i];
        rc.index_from_above[i] = enc.index_from_above[i];
        rc.motor_reversed[i] = enc.motor_sign[i] < 0; /* ... and the plant is wired so: the truth */
        rc.encoder_reversed[i] = enc.encoder_sign[i] < 0;
    }
    if (regsim_init(&rc, &p, q, qd))
        return cli_fail("the register simulation refused its configuration");
    regsim_systick_handler = SysTick_Handler;
    regsim_usart2_handler = USART2_IRQHandler;
    regsim_fault_handler = board_fault_stop; /* startup.c's Default_Handler */
    regsim_exit = leave;
    regsim_idle_hook = on_idle;
    regsim_after_tick_hook = see_fault;
    board_sim_desc = o->board; /* the description main.c's board_init is given */
    return 0;
}

/* the mode in --summary-json's words (lower case) and in the text summary's, the names
 * runtime/safety.h gives them */
static const char *mode_name(unsigned m)
{
    static const char *const names[] = {
        [RRR_MODE_BOOT] = "boot",    [RRR_MODE_IDLE] = "idle",   [RRR_MODE_RUNNING] = "running",
        [RRR_MODE_FAULT] = "fault",  [RRR_MODE_ARMED] = "armed", [RRR_MODE_ESTOP] = "estop",
        [RRR_MODE_HOMING] = "homing"};
    return m < sizeof names / sizeof names[0] ? names[m] : "?";
}

static const char *mode_text(unsigned m)
{
    static const char *const names[] = {
        [RRR_MODE_BOOT] = "BOOT",    [RRR_MODE_IDLE] = "IDLE",   [RRR_MODE_RUNNING] = "RUNNING",
        [RRR_MODE_FAULT] = "FAULT",  [RRR_MODE_ARMED] = "ARMED", [RRR_MODE_ESTOP] = "ESTOP",
        [RRR_MODE_HOMING] = "HOMING"};
    return m < sizeof names / sizeof names[0] ? names[m] : "?";
}

/* RCC_CSR's reset flags (bits 24..31, as the board reports them shifted down) by name */
static void flag_names(int flags, char *buf, size_t len)
{
    static const char *const names[8] = {"RMVF",    "BORRSTF",  "PINRSTF",  "PORRSTF",
                                         "SFTRSTF", "IWDGRSTF", "WWDGRSTF", "LPWRRSTF"};
    size_t n = 0;
    buf[0] = '\0';
    if (flags < 0) {
        snprintf(buf, len, "none reported (the run ended first)");
        return;
    }
    for (int b = 0; b < 8; b++)
        if ((flags >> b) & 1)
            n += (size_t)snprintf(buf + n, n < len ? len - n : 0, "%s%s", n ? " " : "", names[b]);
    if (n == 0)
        snprintf(buf, len, "none");
}

/* The commands sent and not answered, each with its line: cut off by a reset, or by the end. */
static unsigned print_unanswered(const host_t *h)
{
    unsigned n = 0;
    for (int k = 0; k < h->nsent; k++) {
        if (h->sent_fate[k] == 1)
            continue;
        n++;
        printf("board-sim: command frame %u (%s of --command-at #%d at %g s) was not answered: %s\n", h->sent_seq[k],
               bench_cmd_name(h->sent_type[k]), h->sent_line[k] + 1, h->o->planned[h->sent_line[k]].t,
               h->sent_fate[k] == 2 ? "the watchdog reset the board before it answered" : "the run ended first");
    }
    return n;
}

static void json_summary(FILE *f, const opts_t *o, const host_t *h, const rrr_runtime_t *rt, double end_t,
                         unsigned unanswered)
{
    const double *q = plant_q(&regsim.plant);
    const int stop = cli_stop_requested();
    fprintf(f, "{\n  \"scenario\": \"%s\",\n  \"board\": \"%s\",\n",
            o->scenario == 0   ? "pd"
            : o->scenario == 1 ? "pid"
                               : "idle",
            o->board->name);
    fprintf(f, "  \"stopped_by\": %s%s%s,\n", stop ? "\"" : "", stop ? cli_signal_name(stop) : "null",
            stop ? "\"" : "");
    fprintf(f, "  \"end_s\": %.10g,\n  \"tick_hz\": 1000,\n  \"ticks\": %llu,\n", end_t,
            (unsigned long long)regsim.ticks);
    fprintf(f, "  \"final_pose\": [%.10g, %.10g, %.10g],\n", q[6], q[7], q[8]);
    fprintf(f, "  \"mode_at_end\": \"%s\",\n", mode_name(rt->frame.mode));
    fault_log_json(f, &h->faults, rt->safety.fault);
    fprintf(f, "  \"faults_injected\": %d,\n", o->faults.nfaults);
    fprintf(f, "  \"watchdog_resets\": %u,\n  \"resets\": [", h->resets);
    for (unsigned r = 0; r < h->resets && r < RESETS_KEPT; r++) {
        char names[120];
        flag_names(h->reset[r].flags, names, sizeof names);
        fprintf(f, "%s\n    {\"t_s\": %.10g, \"bridges_off_s\": %.10g, \"flags\": ", r ? "," : "", h->reset[r].t,
                h->reset[r].bridges_off);
        if (h->reset[r].flags >= 0)
            fprintf(f, "%d, \"flags_named\": \"%s\", ", h->reset[r].flags, names);
        else
            fprintf(f, "null, \"flags_named\": null, ");
        fprintf(f, "\"commands_cut_off\": %u, \"off_home_m\": %.6g}", h->reset[r].cut, h->reset[r].off_home);
    }
    fprintf(f, "%s],\n", h->resets ? "\n  " : "");
    fprintf(f, "  \"commands_sent\": %u,\n  \"commands_answered\": %u,\n  \"commands_accepted\": %u,\n", h->frames_sent,
            h->acks, h->acks_ok);
    fprintf(f, "  \"commands_unanswered\": %u,\n  \"telemetry_frames\": %u,\n", unanswered, h->telemetry);
    if (h->homings) {
        fprintf(f, "  \"homing\": {\"result\": \"%s\", \"joint\": ",
                h->homing_result == RRR_OK ? "ok" : rrr_strerror((rrr_err_t)h->homing_result));
        if (h->homing_joint)
            fprintf(f, "%d", h->homing_joint);
        else
            fprintf(f, "null");
        fprintf(
            f,
            ", \"homings\": %d, \"end_s\": %.10g, \"time_s\": %.10g, \"reference_error_counts\": [%.6g, %.6g, %.6g], "
            "\"pose_error_m\": %.6g, \"phi_error_rad\": %.6g},\n",
            h->homings, h->homing_at, h->homing_time, h->reference_error_counts[0], h->reference_error_counts[1],
            h->reference_error_counts[2], h->homing_pose_error, h->homing_phi_error);
    } else {
        fprintf(f, "  \"homing\": null,\n");
    }
    fprintf(f, "  \"register_model_errors\": %u\n}\n", regsim.clock_errors + regsim.unmapped_errors);
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-board-sim");
    static opts_t o; /* zero: no faults */
    o.duration = -1.0, o.csv_every = 0.01, o.stall_at = -1.0, o.fault_at = -1.0, o.board = &board_stm32f405;
    int pr = parse(argc, argv, &o);
    if (pr)
        return pr == 1 ? 0 : 2;
    const double duration = o.duration; /* the scenario's default when not given */
    cli_out_t out = {{0}, {0}, NULL}, out_json = {{0}, {0}, NULL};
    csv_t csv = {NULL, o.csv_every, 0, 1};
    if (o.csv) {
        if (cli_out_open(&out, "--csv", o.csv))
            return 2;
        csv.f = out.f;
        csv_header(&csv);
    }
    if (o.summary_json && cli_out_open(&out_json, "--summary-json", o.summary_json)) {
        cli_out_abort(&out);
        return 2;
    }
    host.o = &o;
    host.csv = &csv;
    host.seq = 1;
    host.board_mode = -1;
    fault_log_init(&host.faults);
    link_rx_init(&host.rx);
    if (power_on(&o, duration)) {
        cli_out_abort(&out);
        cli_out_abort(&out_json);
        return 2;
    }
    host.on_jig = !board_sim_homing->enabled;
    cli_stop_on_signals(); /* SIGINT, SIGTERM: the run ends at its next tick, the CSV complete */
    const rrr_runtime_t *rt = board_runtime;
    for (;;) {
        if (setjmp(run_end) == 0)
            board_main(); /* the board's program: it never returns, the idle point leaves it */
        read_tx(&host);   /* the last frames */
        if (left_why != REGSIM_RESET || cli_stop_requested())
            break;
        /* The watchdog reset the board: the bridges went off with its pins. It boots again as a
         * real board does, from its reset vector: its RAM zeroed (the startup code's .bss; the
         * runtime's state with it), the registers at reset with IWDGRSTF, the flash kept. */
        const unsigned r = host.resets++;
        host.exception_reset |= regsim.fault_raised;
        unsigned cut = 0;
        for (int k = 0; k < host.nsent; k++)
            if (host.sent_fate[k] == 0)
                host.sent_fate[k] = 2, cut++;
        if (r < RESETS_KEPT) {
            host.reset[r].t = regsim.reset_at;
            host.reset[r].bridges_off = regsim.bridges_off_since;
            host.reset[r].flags = -1; /* the board says at boot */
            host.reset[r].cut = cut;
            /* the counters restart at 0 with the timers where the robot stands, off its jig by
             * this much: the board boots in BOOT and must be told (JIG) or home */
            const double *qr = plant_q(&regsim.plant);
            host.reset[r].off_home = hypot(qr[6] - JIG_POSE[0], qr[7] - JIG_POSE[1]);
        }
        printf("board-sim: the watchdog reset the board at t = %.4f s (the loop did not kick it for its 10.1 ms); "
               "it boots again\n",
               regsim.reset_at);
        link_rx_init(&host.rx); /* a frame the reset cut is not a frame */
        host.boot_t = regsim.t;
        host.last_tick = 0;
        host.board_mode = -1;
        host.on_jig = 0; /* the robot stands where the reset left it */
        fault_log_forget(&host.faults);
        memset((void *)board_runtime, 0, sizeof(rrr_runtime_t));
        regsim_reboot();
    }
    const double end_t = host.end_t;
    int status = cli_out_commit(&out, "--csv") ? 1 : 0;
    const unsigned unanswered = print_unanswered(&host);
    const double *q = plant_q(&regsim.plant);
    printf("scenario            %s on the %s board's main and HAL, register-level simulation (%g s)\n",
           o.scenario == 0   ? "pd"
           : o.scenario == 1 ? "pid"
                             : "idle",
           o.board->name, end_t);
    printf("final pose          %.9f %.9f %.9f\n", q[6], q[7], q[8]);
    printf("mode, fault         %s, %s", mode_text(rt->frame.mode), rrr_strerror(rt->safety.fault));
    if (rt->safety.fault != RRR_OK)
        printf(" at t = %.3f s", host.boot_t + (double)rt->safety.fault_tick * 1e-3);
    printf("\n");
    char faults[400]; /* the first latched (kept after a CLEAR and through a reset), how many, the last */
    fault_log_text(&host.faults, rt->safety.fault, faults, sizeof faults);
    printf("faults latched      %u%s%s\n", host.faults.latched, host.faults.latched ? ": first " : "",
           host.faults.latched ? faults : "");
    printf("commands            %u frames sent, %u acknowledged (%u accepted); %u telemetry frames\n", host.frames_sent,
           host.acks, host.acks_ok, host.telemetry);
    if (unanswered)
        printf("unanswered          %u command frames (listed above)\n", unanswered);
    printf("register model      %s\n", regsim.first_error[0] ? regsim.first_error : "no error");
    if (host.homings && host.homing_result == RRR_OK)
        printf("homing              homed at t = %.3f s (%.3f s after HOME); references %.2f, %.2f, %.2f counts from "
               "the truth\n",
               host.homing_at, host.homing_time, host.reference_error_counts[0], host.reference_error_counts[1],
               host.reference_error_counts[2]);
    else if (host.homings)
        printf("homing              refused at t = %.3f s (%.3f s after HOME): %s%s%.0d\n", host.homing_at,
               host.homing_time, rrr_strerror((rrr_err_t)host.homing_result), host.homing_joint ? ", joint " : "",
               host.homing_joint);
    if (cli_stop_requested())
        printf("stopped             by %s at t = %.3f s: the run ends there, its CSV complete\n",
               cli_signal_name(cli_stop_requested()), end_t);
    for (unsigned r = 0; r < host.resets && r < RESETS_KEPT; r++) {
        char names[120];
        flag_names(host.reset[r].flags, names, sizeof names);
        printf("watchdog reset      at %.4f s; bridges off since %.4f s; the board reported %s at boot; %u command "
               "frames cut off\n",
               host.reset[r].t, host.reset[r].bridges_off, names, host.reset[r].cut);
        if (board_sim_homing->enabled)
            printf("                    the rebooted board is in BOOT (its counters restart at 0 where the robot "
                   "stands): CLEAR, then HOME\n");
        else if (host.reset[r].off_home > 1e-4)
            printf("                    the platform stood %.1f mm from its jig's pose: the rebooted board is in "
                   "BOOT (its counters restart at 0) until a JIG where the robot stands\n",
                   1e3 * host.reset[r].off_home);
    }
    if (host.resets > RESETS_KEPT)
        printf("watchdog reset      %u in all (the first %d above)\n", host.resets, RESETS_KEPT);
    if (left_why == REGSIM_RESET) /* a reset ended the run (a signal meanwhile): it did not boot again */
        printf("watchdog reset      at %.4f s; bridges off since %.4f s: the run ended there\n", regsim.reset_at,
               regsim.bridges_off_since);
    /* a hang or an exception in the run's last 10 ms: no reset to report, but it happened */
    if (left_why == REGSIM_END && regsim.cfg.stall_at >= 0 && end_t >= regsim.cfg.stall_at - 1e-12)
        printf("loop hung           at %g s (--stall-at): the run ended before the watchdog's reset\n",
               regsim.cfg.stall_at);
    if (regsim.fault_raised && !host.exception_reset && left_why == REGSIM_END)
        printf("fault exception     at %g s (--fault-at): the handler turned the bridges off; the run ended before "
               "the watchdog's reset\n",
               o.fault_at);
    if (o.summary_json) {
        json_summary(out_json.f, &o, &host, rt, end_t, unanswered);
        if (cli_out_commit(&out_json, "--summary-json"))
            status = 1;
    }
    free(o.planned);
    free(host.sent_seq);
    free(host.sent_line);
    free(host.sent_type);
    free(host.sent_cmd);
    free(host.sent_fate);
    return regsim.clock_errors || regsim.unmapped_errors ? 1 : status;
}
