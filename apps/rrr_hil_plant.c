/*
 * rrr-hil-plant - the bench PC's side of the hardware-in-the-loop bench: the plant
 * and its encoders (the simulated HAL) behind a serial byte stream, answering a
 * board's frames (firmware/io/link.h). It sends JOINTS at each tick boundary, applies
 * the VOLTAGES the board answers, and records or republishes the board's
 * TELEMETRY with the plant's truth (CSV like rrr-sim's, or LCM like rrr-sim --lcm).
 * Commands reach the board as COMMAND frames: from --command-at (every command type, in
 * rrr-cmd's words: bench_cmd.h), or from LCM's RRR_COMMAND with --lcm, whose answers (the
 * board's ACK frames) go back out on RRR_COMMAND_ACK. A board takes BOARD_CMDS_PER_TICK
 * command frames a tick (hal_link.h); more wait for the next tick.
 * A referenced robot (--robot FILE with referencing) powers up where it is, at --start-joints
 * T1,T2,T3 or at the scenario's start pose: its counters read 0 there (sim_hal.h, power_up_zero)
 * and the JOINTS frames carry the simulated encoders' index (link version 3), so that the board
 * (rrr-hil-board with the same --robot, in BOOT) homes on a HOME command (--command-at T:home);
 * the summary says how the homing went against the plant's truth.
 *
 *   rrr-hil-plant --pty | --tty PATH | --connect-port N  [--csv OUT] [--lcm URL] [--start-joints T1,T2,T3]
 *       [--truth-csv OUT] [--command-at T:TYPE[,V...]] [--answer-timeout-ms MS] [--stop-after S] [--corrupt-every N] [--duplicate-every N]
 *       [rrr-sim scenario options: --scenario, --x0, --duration, --seed, --inject, ...]
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_cmd.h"
#include "cli.h"
#include "gains_words.h"
#include "lcm_io.h"
#include "io/link.h"
#include "serial_port.h"
#include "sim_args.h"
#include "sim_csv.h"
#include "sim_hal.h"
#include "sim_lcm.h"

#define HIST 256

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

/* A referenced robot's homing as the board's telemetry shows it, against the plant's truth. */
typedef struct {
    const sim_hal_t *sim; /* the plant and its encoders: the truth (NULL: not referenced) */
    int homing;           /* the last frame was in HOMING */
    int homings, judged;  /* homings that ended; the last one's reference judged (a later frame) */
    uint32_t end_tick;    /* the tick of the first frame after it */
    double start_t, end_t;
    rrr_err_t result;                 /* RRR_OK: homed (IDLE after HOMING), else the fault it ended in */
    double reference_error_counts[3]; /* (the board's joint angle - the truth) in counts, as rrr-sim's */
    double pose_error, phi_error;     /* the estimate's start against the platform [m, rad] */
} homing_seen_t;

typedef struct {
    double q[HIST][PLANT_NQ], qd[HIST][PLANT_NQ], u[HIST][3];
    csv_t csv;
    rrr_lcm_t *lcm;
    double h;
    uint32_t telemetry;
    int board_mode;      /* the mode of the board's last telemetry (-1: none yet) */
    fault_log_t faults;  /* the faults the board's telemetry showed latched (a CLEAR does not remove them) */
    rrr_err_t fault_now; /* in its last frame */
    homing_seen_t hm;
} record_t;

/* The homing in the board's frames: its start (the first HOMING frame) and end (the first frame
 * after), and at the frame after that, IDLE at rest, each reference against the truth. The board
 * reads (counts + 1/2) rpc and a homed frame's theta adds the reference; the counts it received
 * count from the start's count (the plant's start_position, less base_count: the joint's angle
 * in counts), less what a glitch added since; all of it counted the other way by an encoder wired
 * reversed, whose readings and counts the board turns round (wiring.h), frame and all. */
static void see_homing(record_t *r, const rrr_telemetry_frame_t *f, const double *q)
{
    homing_seen_t *hm = &r->hm;
    const double t = (double)f->tick * r->h;
    if (!hm->sim)
        return;
    if (f->mode == RRR_MODE_HOMING) {
        if (!hm->homing)
            hm->start_t = t;
        hm->homing = 1;
        return;
    }
    if (hm->homing) {
        hm->homing = 0;
        hm->homings++;
        hm->judged = 0;
        hm->end_t = t;
        hm->end_tick = f->tick;
        hm->result = f->mode == RRR_MODE_IDLE ? RRR_OK : f->fault != RRR_OK ? (rrr_err_t)f->fault : RRR_E_STATE;
        return;
    }
    if (hm->homings == 0 || hm->judged || hm->result != RRR_OK || f->tick == hm->end_tick)
        return;
    hm->judged = 1;
    const sim_hal_t *s = hm->sim;
    const double rpc = 2 * M_PI / (double)s->cfg.counts_per_rev;
    for (int i = 0; i < 3; i++)
        hm->reference_error_counts[i] = rr_to_double(f->theta[i]) / rpc - ((double)f->counts[i] + 0.5) -
                                        (double)(s->cfg.encoder_sign[i] < 0 ? -1 : 1) *
                                            (double)(s->start_position[i] - s->base_count[i] - (int64_t)s->glitch[i]);
    hm->pose_error = hypot(rr_to_double(f->yhat[3]) - q[6], rr_to_double(f->yhat[4]) - q[7]);
    hm->phi_error = fabs(rr_to_double(f->yhat[5]) - q[8]);
}

static void on_telemetry(record_t *r, const uint8_t *pay, size_t len, uint32_t now_tick)
{
    rrr_telemetry_frame_t f;
    if (link_get_telemetry(pay, len, &f) != RRR_OK || now_tick - f.tick >= HIST)
        return;
    r->telemetry++;
    r->board_mode = f.mode;
    /* a frame carries the fault and its value, not its tick: a new latch is one after a frame
     * without it, or of another kind or value; its time is the first frame's that shows it */
    fault_log_see(&r->faults, (rrr_err_t)f.fault, 0, (double)f.tick * r->h, rr_to_double(f.fault_value));
    r->fault_now = (rrr_err_t)f.fault;
    const unsigned k = f.tick % HIST;
    see_homing(r, &f, r->q[k]);
    scenario_row_t row = {(double)f.tick * r->h, r->q[k], r->qd[k], r->u[k], &f, NULL};
    if (r->csv.f)
        csv_row(&r->csv, &row);
    if (r->lcm)
        rrr_lcm_push_telemetry(r->lcm, &f, (int64_t)llround(row.t * 1e6), r->q[k], r->q[k] + 3);
}

/* The bench's options (its own; the rest are rrr-sim's scenario options). */
typedef struct {
    const char *tty, *csv_path, *lcm_url, *truth_path, *key_path;
    int use_pty;
    unsigned long long tcp_port, corrupt_every, duplicate_every;
    double answer_ms, stop_after;
    int start_joints;      /* --start-joints: a referenced robot powers up with its joints there */
    double start_theta[3]; /* [rad] */
    bench_cmd_t *planned;  /* --command-at, in the order given */
    const char **text;     /* each as written (argv's) */
    int *sent;             /* commands of each already sent */
    int nplanned, cap;
} opts_t;

#define PLANNED_MAX 100000

/* One --command-at: 0, or 2 after a message. */
static int add_planned(opts_t *o, const char *v)
{
    if (o->nplanned == PLANNED_MAX)
        return cli_fail("--command-at: at most %d", PLANNED_MAX);
    if (o->nplanned == o->cap) {
        const int cap = o->cap ? 2 * o->cap : 16;
        bench_cmd_t *p = realloc(o->planned, (size_t)cap * sizeof *p);
        if (p)
            o->planned = p;
        int *q = realloc(o->sent, (size_t)cap * sizeof *q);
        if (q)
            o->sent = q;
        const char **t = realloc(o->text, (size_t)cap * sizeof *t);
        if (t)
            o->text = t;
        if (!p || !q || !t)
            return cli_fail("out of memory");
        o->cap = cap;
    }
    char err[300];
    if (bench_cmd_parse(v, &o->planned[o->nplanned], err, sizeof err))
        return cli_fail("--command-at %s", err);
    o->text[o->nplanned] = v;
    o->sent[o->nplanned++] = 0;
    return 0;
}

static int take(void *user, const char *opt, const char *v)
{
    opts_t *o = user;
    if (strcmp(opt, "--pty") == 0)
        o->use_pty = 1;
    else if (strcmp(opt, "--tty") == 0)
        o->tty = v;
    else if (strcmp(opt, "--connect-port") == 0)
        return cli_whole(opt, v, 1, 65535, &o->tcp_port);
    else if (strcmp(opt, "--csv") == 0)
        o->csv_path = v;
    else if (strcmp(opt, "--truth-csv") == 0)
        o->truth_path = v;
    else if (strcmp(opt, "--lcm") == 0)
        o->lcm_url = v;
    else if (strcmp(opt, "--auth-key") == 0)
        o->key_path = v;
    else if (strcmp(opt, "--answer-timeout-ms") == 0)
        return cli_number(opt, v, 1, 60000, "an answer timeout [ms]", &o->answer_ms);
    else if (strcmp(opt, "--stop-after") == 0)
        return cli_number(opt, v, 0, 1e6, "a time [s]", &o->stop_after);
    else if (strcmp(opt, "--corrupt-every") == 0)
        return cli_whole(opt, v, 0, 1000000, &o->corrupt_every);
    else if (strcmp(opt, "--duplicate-every") == 0)
        return cli_whole(opt, v, 0, 1000000, &o->duplicate_every);
    else if (strcmp(opt, "--start-joints") == 0) {
        o->start_joints = 1;
        return cli_list(opt, v, 3, 0, -6.3, 6.3, "joint angles T1,T2,T3 [rad]", o->start_theta);
    } else
        return add_planned(o, v);
    return 0;
}

/* Take the bench's own options out of argv; the others go to rest (rest[0] is the program).
 * 0, or 2 after a message. */
static int parse_options(int argc, char **argv, opts_t *o, char **rest, int *nrest)
{
    static const char *const own[] = {
        "--tty",      "--connect-port",      "--csv",        "--command-at",    "--truth-csv",       "--lcm",
        "--auth-key", "--answer-timeout-ms", "--stop-after", "--corrupt-every", "--duplicate-every", "--start-joints",
        NULL};
    static const char *const flags[] = {"--pty", NULL};
    memset(o, 0, sizeof *o);
    o->answer_ms = 200;
    o->stop_after = -1;
    int rc = cli_take_own(argc, argv, "rrr-hil-plant", own, flags, take, o, rest, nrest);
    if (rc == 0 && o->use_pty + (o->tty != NULL) + (o->tcp_port > 0) != 1)
        rc = cli_fail("usage: rrr-hil-plant --pty | --tty PATH | --connect-port N [--csv OUT] [--lcm URL] "
                      "[--auth-key FILE] [--answer-timeout-ms MS] [--stop-after S] [--corrupt-every N] "
                      "[--duplicate-every N] [--command-at T:CMD] [--truth-csv OUT] [--start-joints T1,T2,T3] "
                      "[scenario options]");
    return rc;
}

/* forwarded LCM commands, to answer each from the board's ACK frame (a ring: the board answers
 * within a tick, far sooner than FWD commands later) */
#define FWD 256

/* One bench run's state. */
typedef struct {
    opts_t o;
    sim_hal_t sim;
    rrr_hal_t hal;
    link_port_t port;
    int fd;
    record_t rec;
    cli_out_t out_csv, out_truth;
    FILE *truth;
    sim_auth_counts_t auth_n;
    link_rx_t rx;
    uint16_t seq;
    uint16_t fwd_link[FWD];
    int32_t fwd_lcm[FWD];
    int8_t fwd_type[FWD];
    int8_t fwd_last[FWD];   /* the frame whose ack answers the LCM command (a scenario is several) */
    int fwd_group[FWD];     /* the forwarded LCM command a frame belongs to */
    rrr_cmd_t fwd_cmd[FWD]; /* the command each frame carried (a refusal's words: its gains) */
    int refused_group;      /* the last group answered early: a frame of it was refused */
    int nfwd, ngroup, acks, acks_ok;
    uint16_t plan_seq[FWD]; /* the --command-at frames sent, for their acks' words */
    int plan_line[FWD];
    uint8_t plan_type[FWD];
    rrr_cmd_t plan_cmd[FWD];
    int nplan_sent;
    double rtt_sum, rtt_max;
    long answered, unanswered;
    int link_lost;
} bench_t;

/* Outputs and LCM (with the key), after the link is open. 0, or 2 after a message (nothing left). */
static int open_outputs(bench_t *b, double csv_every)
{
    b->rec.csv = (csv_t){NULL, csv_every, 0, 1};
    if (b->o.csv_path) {
        if (cli_out_open(&b->out_csv, "--csv", b->o.csv_path))
            return 2;
        b->rec.csv.f = b->out_csv.f;
        csv_header(&b->rec.csv);
    }
    if (b->o.truth_path) {
        if (cli_out_open(&b->out_truth, "--truth-csv", b->o.truth_path)) {
            cli_out_abort(&b->out_csv);
            return 2;
        }
        b->truth = b->out_truth.f;
        fprintf(b->truth, "t,x,y,phi\n");
    }
    char err[200];
    if (b->o.lcm_url && !(b->rec.lcm = rrr_lcm_open(b->o.lcm_url, 8192, err, sizeof err))) {
        cli_out_abort(&b->out_csv);
        cli_out_abort(&b->out_truth);
        return cli_fail("--lcm: %s", err);
    }
    /* --auth-key: the bench verifies signatures with the board's key before it forwards a
     * motion command (the serial link itself is point to point and unsigned) */
    if (b->o.key_path) {
        uint8_t key[256];
        int kn = -1;
        if (!b->rec.lcm || (kn = rrr_lcm_load_key(b->o.key_path, key, sizeof key, err, sizeof err)) < 0) {
            cli_out_abort(&b->out_csv);
            cli_out_abort(&b->out_truth);
            if (b->rec.lcm)
                rrr_lcm_close(b->rec.lcm, NULL);
            return b->rec.lcm ? cli_fail("--auth-key: %s", err) : cli_fail("--auth-key needs --lcm");
        }
        rrr_lcm_set_key(b->rec.lcm, key, (size_t)kn, rrr_lcm_wall_us() - 5000000);
        memset(key, 0, sizeof key);
    }
    return 0;
}

/* A board takes this many command frames a tick (hal_link.c queues 4 and drops the rest): the
 * bench sends no more, and the rest waits for the next tick. */
#define BOARD_CMDS_PER_TICK 4

static void send_frame(bench_t *b, const rrr_cmd_t *c)
{
    uint8_t pay[LINK_MAX_PAYLOAD], wire[LINK_MAX_WIRE];
    size_t m = link_pack(LINK_COMMAND, b->seq++, pay, link_put_command(c, pay), wire, sizeof wire);
    b->port.write(b->port.ctx, wire, m);
}

/* The commands of one line to send now: a scenario's ARM only when the board is idle (armed or
 * running, it goes straight to the motion, as rrr-sim's scenario command). */
static int wanted(const bench_t *b, const bench_cmd_t *bc, int i)
{
    return i != bc->arm_at || b->rec.board_mode < 0 || b->rec.board_mode == RRR_MODE_IDLE;
}

/* Commands for the board after the tick's JOINTS frame: the planned ones now due, and those
 * received on LCM that pass admission (refusals answered at once), at most
 * BOARD_CMDS_PER_TICK frames, a line's commands in one tick. */
static void send_commands(bench_t *b, uint32_t k)
{
    int budget = BOARD_CMDS_PER_TICK;
    for (int p = 0; p < b->o.nplanned && budget > 0; p++) {
        const bench_cmd_t *bc = &b->o.planned[p];
        if (b->o.sent[p] || (double)k * b->rec.h < bc->t - 1e-12)
            continue;
        if (bc->n > budget)
            break; /* the next tick, in order */
        for (int i = 0; i < bc->n; i++)
            if (wanted(b, bc, i)) {
                const int f = b->nplan_sent++ % FWD;
                b->plan_seq[f] = b->seq;
                b->plan_line[f] = p;
                b->plan_type[f] = bc->c[i].type;
                b->plan_cmd[f] = bc->c[i];
                send_frame(b, &bc->c[i]);
                budget--;
            }
        b->o.sent[p] = 1;
    }
    if (!b->rec.lcm)
        return;
    rrr_command_t lm;
    char scen[64], reason[200];
    rrr_auth_t au;
    while (budget >= BENCH_CMD_MAX && rrr_lcm_pop_command(b->rec.lcm, &lm, scen, sizeof scen, &au)) {
        bench_cmd_t bc;
        bc.n = 1;
        bc.arm_at = -1;
        rrr_err_t e = sim_lcm_admit(&lm, au, b->o.key_path != NULL, &b->auth_n, reason, sizeof reason);
        if (e == RRR_OK && lm.type == RRR_COMMAND_T_SCENARIO) { /* the commands that start it, checked by the board */
            if (bench_cmd_scenario(scen, &bc, reason, sizeof reason))
                e = RRR_E_ARG;
        } else if (e == RRR_OK && (lm.type == RRR_COMMAND_T_SAVE || lm.type == RRR_COMMAND_T_DEFAULTS)) {
            memset(&bc.c[0], 0, sizeof bc.c[0]); /* for the board's configuration store */
            bc.c[0].type = (uint8_t)lm.type;
        } else if (e == RRR_OK) {
            e = sim_lcm_to_cmd(&lm, &bc.c[0], reason, sizeof reason);
        }
        if (e != RRR_OK) {
            rrr_command_ack_t ak = {(int64_t)((double)k * b->rec.h * 1e6), lm.seq, lm.type, 0, (int8_t)e, NULL};
            rrr_lcm_push_ack(b->rec.lcm, &ak, reason);
            continue;
        }
        int last = -1;
        for (int i = 0; i < bc.n; i++)
            if (wanted(b, &bc, i))
                last = i;
        for (int i = 0; i < bc.n; i++) {
            if (!wanted(b, &bc, i))
                continue;
            const int f = b->nfwd++ % FWD;
            b->fwd_link[f] = b->seq;
            b->fwd_lcm[f] = lm.seq;
            b->fwd_type[f] = lm.type;
            b->fwd_cmd[f] = bc.c[i];
            b->fwd_last[f] = i == last;
            b->fwd_group[f] = b->ngroup;
            send_frame(b, &bc.c[i]);
            budget--;
        }
        b->ngroup++;
    }
}

/* The board's ACK frame: counted, and answered on LCM when it answers a forwarded command. */
static void on_ack(bench_t *b, const uint8_t *pay, size_t len, uint32_t k)
{
    link_ack_t ak;
    if (link_get_ack(pay, len, &ak) != RRR_OK)
        return;
    b->acks++;
    if (ak.result == RRR_OK)
        b->acks_ok++;
    int line = -1;
    uint8_t type = 0;
    const rrr_cmd_t *sent = NULL; /* the command the frame carried, when the bench knows it */
    for (int f = b->nplan_sent - 1; f >= 0 && f >= b->nplan_sent - FWD; f--)
        if (b->plan_seq[f % FWD] == ak.cmd_seq) {
            line = b->plan_line[f % FWD];
            type = b->plan_type[f % FWD];
            sent = &b->plan_cmd[f % FWD];
            break;
        }
    for (int f = b->nfwd - 1; !sent && f >= 0 && f >= b->nfwd - FWD; f--)
        if (b->fwd_link[f % FWD] == ak.cmd_seq)
            sent = &b->fwd_cmd[f % FWD];
    /* the board's ACK carries the code alone: a GAINS refusal's condition is recomputed from the
     * gains sent and the board's model, in rrr-sim's words (gains_words_command) */
    char words[300];
    snprintf(words, sizeof words, "%s", rrr_strerror((rrr_err_t)ak.result));
    if (sent)
        gains_words_command(sent, &rrr_model_built, NULL, (rrr_err_t)ak.result, words, sizeof words);
    if (line >= 0) /* which --command-at (its time, its place on the command line) and which command */
        printf("hil-plant: ack of command frame %u (%s of --command-at #%d at %g s): %s\n", ak.cmd_seq,
               bench_cmd_name(type), line + 1, b->o.planned[line].t, words);
    else
        printf("hil-plant: ack of command frame %u: %s\n", ak.cmd_seq, words);
    for (int f = b->nfwd - 1; f >= 0 && f >= b->nfwd - FWD; f--) /* the newest match */
        if (b->fwd_link[f % FWD] == ak.cmd_seq && b->rec.lcm) {
            /* a command of several frames (a scenario) is answered once: by its first refusal, or
             * by its last frame's answer */
            const int g = b->fwd_group[f % FWD];
            if (g == b->refused_group || (!b->fwd_last[f % FWD] && ak.result == RRR_OK))
                break;
            if (!b->fwd_last[f % FWD])
                b->refused_group = g;
            char reason[300];
            rrr_command_t lm;
            memset(&lm, 0, sizeof lm);
            lm.type = b->fwd_type[f % FWD];
            if (!gains_words_command(&b->fwd_cmd[f % FWD], &rrr_model_built, NULL, (rrr_err_t)ak.result, reason,
                                     sizeof reason))
                sim_lcm_reason(NULL, &lm, (rrr_err_t)ak.result, reason, sizeof reason);
            rrr_command_ack_t a2 = {(int64_t)((double)k * b->rec.h * 1e6),
                                    b->fwd_lcm[f % FWD],
                                    b->fwd_type[f % FWD],
                                    ak.result == RRR_OK,
                                    (int8_t)ak.result,
                                    NULL};
            rrr_lcm_push_ack(b->rec.lcm, &a2, ak.result == RRR_OK ? "accepted" : reason);
            break;
        }
}

/* Wait for the board's VOLTAGES of tick k (up to the answer timeout; at start-up the JOINTS
 * frame is repeated until the board is there), handling telemetry and acks meanwhile and the
 * rest of the read that brought the answer. 1 when answered (the voltages applied), else 0. */
static int await_voltages(bench_t *b, uint32_t k, const uint8_t *wire, size_t n, uint64_t t0)
{
    uint8_t pay[LINK_MAX_PAYLOAD], buf[256], type;
    uint16_t rseq;
    size_t len;
    uint64_t resend = t0;
    const uint64_t limit = (uint64_t)((k == 0 ? 10000.0 : b->o.answer_ms) * 1e6);
    int got = 0;
    while (!got && now_ns() - t0 < limit && !(k == 0 && cli_stop_requested())) {
        int r = b->port.read(b->port.ctx, buf, sizeof buf);
        if (r < 0 && !b->o.use_pty) { /* the board closed the link (a pty's reads say nothing) */
            printf("hil-plant: the link was closed by the board at tick %u\n", k);
            b->link_lost = 1;
            return 0;
        }
        for (int i = 0; i < r; i++) {
            if (!link_rx_byte(&b->rx, buf[i], &type, &rseq, pay, &len))
                continue;
            link_voltages_t v;
            if (type == LINK_TELEMETRY) {
                on_telemetry(&b->rec, pay, len, k);
            } else if (type == LINK_ACK) {
                on_ack(b, pay, len, k);
            } else if (type == LINK_VOLTAGES && link_get_voltages(pay, len, &v) == RRR_OK && v.tick == k) {
                got = 1; /* the rest of this read is still handled: telemetry and acks follow */
                real_t u[3] = {rr_from_double(v.u[0]), rr_from_double(v.u[1]), rr_from_double(v.u[2])};
                if (v.enabled) /* applied at once, held over the tick */
                    b->hal.write_voltages(b->hal.ctx, u);
                else
                    b->hal.disable_outputs(b->hal.ctx);
                b->hal.watchdog_kick(b->hal.ctx);
                memcpy(b->rec.u[k % HIST], b->sim.u_applied, sizeof b->rec.u[0]);
            }
        }
        if (!got && k == 0 && now_ns() - resend > 100000000ull) { /* start-up: repeat until the board is there */
            b->port.write(b->port.ctx, wire, n);
            resend = now_ns();
        }
    }
    return got;
}

/* One tick of the bench: read the plant, send JOINTS and commands, wait for the answer. 1 to
 * go on, 0 when the run ends here (the link lost or the board silent). */
static int bench_tick(bench_t *b, uint32_t k, int *silent)
{
    uint8_t pay[LINK_MAX_PAYLOAD], wire[LINK_MAX_WIRE];
    hal_joints_t j;
    b->hal.read_joints(b->hal.ctx, &j);
    if (b->truth && k % 10 == 0) /* the plant's own path, every 10 ticks */
        fprintf(b->truth, "%.6f,%.10g,%.10g,%.10g\n", (double)k * b->rec.h, plant_q(&b->sim.plant)[6],
                plant_q(&b->sim.plant)[7], plant_q(&b->sim.plant)[8]);
    memcpy(b->rec.q[k % HIST], plant_q(&b->sim.plant), sizeof b->rec.q[0]);
    memcpy(b->rec.qd[k % HIST], plant_qdot(&b->sim.plant), sizeof b->rec.qd[0]);
    /* the counters and the index latch as the board's encoder inputs count them: from 0 where a
     * referenced robot powered up (a timer reset at power-up), else as the plant's counters */
    link_joints_t jf;
    memset(&jf, 0, sizeof jf);
    jf.tick = k;
    jf.has_index = (uint8_t)(j.has_index != 0);
    for (int i = 0; i < 3; i++) {
        const uint32_t zero = b->rec.hm.sim ? (uint32_t)b->sim.start_position[i] : 0u;
        jf.counts[i] = (int32_t)((uint32_t)j.counts[i] - zero);
        jf.index_count[i] = j.has_index ? (int32_t)((uint32_t)j.index_count[i] - zero) : 0;
        jf.index_edges[i] = j.has_index ? j.index_edges[i] : 0u;
    }
    size_t n = link_pack(LINK_JOINTS, b->seq++, pay, link_put_joints(&jf, pay), wire, sizeof wire);
    if (b->o.corrupt_every && k > 0 && k % (uint32_t)b->o.corrupt_every == 0)
        wire[n / 2] ^= 0x10; /* a corrupted frame: the board must count it and miss the tick */
    const uint64_t t0 = now_ns();
    if (b->port.write(b->port.ctx, wire, n) < 0) {
        printf("hil-plant: the link was lost at tick %u (a write failed: the board closed it?)\n", k);
        b->link_lost = 1;
        return 0;
    }
    if (b->o.duplicate_every && k % (uint32_t)b->o.duplicate_every == 0)
        b->port.write(b->port.ctx, wire, n); /* the same frame twice */
    send_commands(b, k);
    if (await_voltages(b, k, wire, n, t0)) {
        const double rtt = 1e-9 * (double)(now_ns() - t0);
        if (k > 0) { /* tick 0 waited for the board to start */
            b->rtt_sum += rtt;
            b->rtt_max = fmax(b->rtt_max, rtt);
        }
        b->answered++;
        *silent = 0;
        return 1;
    }
    if (b->link_lost)
        return 0;
    b->unanswered++; /* the plant's own watchdog zeroes the voltages after its timeout */
    memcpy(b->rec.u[k % HIST], b->sim.u_applied, sizeof b->rec.u[0]);
    if (++*silent >= 3) {
        printf("hil-plant: the board stopped answering at tick %u\n", k);
        b->link_lost = 1;
        return 0;
    }
    return 1;
}

/* The board's last telemetry for 100 ms, and (--stop-after) the link held open silent while the
 * board finds out by itself. */
static void drain(bench_t *b, uint32_t k)
{
    uint8_t pay[LINK_MAX_PAYLOAD], buf[256], type;
    uint16_t rseq;
    size_t len;
    for (uint64_t t0 = now_ns(); now_ns() - t0 < 100000000ull;) {
        int r = b->port.read(b->port.ctx, buf, sizeof buf);
        for (int i = 0; i < r; i++)
            if (link_rx_byte(&b->rx, buf[i], &type, &rseq, pay, &len) && type == LINK_TELEMETRY)
                on_telemetry(&b->rec, pay, len, k);
        if (r <= 0) {
            struct timespec ts = {0, 1000000};
            nanosleep(&ts, NULL);
        }
    }
    if (b->o.stop_after >= 0)
        for (uint64_t t0 = now_ns(); now_ns() - t0 < 1500000000ull;) {
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
        }
}

static void print_summary(const bench_t *b, uint32_t k)
{
    const double *qe = plant_q(&b->sim.plant);
    printf("hil-plant: %u ticks, answered %ld, unanswered %ld; link frames %u, bad %u, lost %u, out of order %u; "
           "telemetry %u\n",
           k, b->answered, b->unanswered, b->rx.frames, b->rx.bad, b->rx.lost, b->rx.out_of_order, b->rec.telemetry);
    printf("hil-plant: commands acknowledged %d (%d accepted); LCM commands forwarded %d\n", b->acks, b->acks_ok,
           b->nfwd);
    char faults[400];
    fault_log_text(&b->rec.faults, b->rec.fault_now, faults, sizeof faults);
    printf("hil-plant: the board's faults (its telemetry) %s\n", faults);
    const homing_seen_t *hm = &b->rec.hm;
    if (hm->sim && hm->homings && hm->result == RRR_OK && hm->judged)
        printf("hil-plant: homed at t = %.3f s, %.3f s after HOME; references against the plant's truth %.3f %.3f "
               "%.3f counts; the estimate's start %.3g m, %.3g rad from the platform\n",
               hm->end_t, hm->end_t - hm->start_t, hm->reference_error_counts[0], hm->reference_error_counts[1],
               hm->reference_error_counts[2], hm->pose_error, hm->phi_error);
    else if (hm->sim && hm->homings && hm->result == RRR_OK)
        printf("hil-plant: homed at t = %.3f s, %.3f s after HOME (no later frame to judge it by)\n", hm->end_t,
               hm->end_t - hm->start_t);
    else if (hm->sim && hm->homings)
        printf("hil-plant: homing refused at t = %.3f s, %.3f s after HOME: %s\n", hm->end_t, hm->end_t - hm->start_t,
               rrr_strerror(hm->result));
    else if (hm->sim && hm->homing)
        printf("hil-plant: still homing at the end (since t = %.3f s): not homed\n", hm->start_t);
    else if (hm->sim)
        printf("hil-plant: not homed (no HOME reached the board)\n");
    if (b->o.key_path)
        printf("hil-plant: authentication %u bad tag, %u replayed, %u ahead of the clock, %u unsigned refused\n",
               b->auth_n.bad_tag, b->auth_n.replayed, b->auth_n.ahead, b->auth_n.unsigned_motion);
    printf("hil-plant: round trip per tick %.1f us mean, %.1f us max; final pose %.9f %.9f %.9f\n",
           b->answered > 1 ? 1e6 * b->rtt_sum / (double)(b->answered - 1) : 0.0, 1e6 * b->rtt_max, qe[6], qe[7], qe[8]);
    if (b->sim.cfg.realtime) {
        double mean, p99, max;
        char hist[512];
        sim_hal_wake_stats(&b->sim, &mean, &p99, &max);
        sim_hal_format_late_hist(sim_hal_late_hist(&b->sim), hist, sizeof hist);
        printf("hil-plant: wake-up latency mean %.1f us, p99 %.0f us, max %.1f us; lateness %s\n", mean, p99, max,
               hist);
        printf("hil-plant: host stalls %llu (a wake-up a period or more late), longest %.1f ms, %.3f s in all: the "
               "plant and the board's ticks waited\n",
               (unsigned long long)b->sim.stalls, 1e-6 * (double)b->sim.stall_max_ns,
               1e-9 * (double)b->sim.stall_total_ns);
    }
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-hil-plant");
    signal(SIGPIPE, SIG_IGN); /* a closed peer is a lost link (a write error), not a silent death */
    static bench_t b;
    b.rec.board_mode = -1; /* no telemetry yet */
    b.refused_group = -1;
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest)
        return cli_fail("out of memory");
    int nrest;
    if (parse_options(argc, argv, &b.o, rest, &nrest)) {
        free(rest);
        return 2;
    }
    sim_args_t a;
    int pr = sim_args_parse(&a, nrest, rest);
    free(rest);
    sim_args_free(&a);
    if (pr != 0)
        return pr == 1 ? 0 : 2;
    scenario_config_t *c = &a.c;
    if (c->duration == 0 && !c->hal.realtime)
        return cli_fail("--duration 0 (until stopped) needs a paced run (--realtime): an unpaced one would not end");
    /* A time the run never reaches would be silently without effect: refused, as an --inject
     * onset is (sim_args_parse). The run's last tick is at the duration. */
    if (c->duration > 0 && b.o.stop_after >= c->duration)
        return cli_fail("--stop-after %g: at or after the run's end (--duration %g s): the bench would never go silent",
                        b.o.stop_after, c->duration);
    for (int p = 0; c->duration > 0 && p < b.o.nplanned; p++)
        if (b.o.planned[p].t >= c->duration)
            return cli_fail("--command-at '%s': at or after the run's end (--duration %g s): it would never be sent",
                            b.o.text[p], c->duration);
    char rt_err[256];
    if (rt_apply(&a.rt, rt_err, sizeof rt_err)) { /* before the LCM thread starts: it goes below the loop */
        cli_fail("%s", rt_err);
        return 1;
    }

    /* a referenced robot (its encoders have an index: a file with referencing) powers up where it
     * is, its counters at 0 there, and the board homes it by a HOME command */
    const int referenced = c->hal.has_index;
    if (c->home)
        return cli_fail("--home: on the bench a referenced robot powers up where it is and homes by a HOME "
                        "command (--command-at T:home)");
    if (b.o.start_joints && !referenced)
        return cli_fail("--start-joints needs a referenced robot (--robot robots/paper-referenced.yaml): without "
                        "referencing the board takes the start pose for where it stands");
    if (b.o.start_joints && a.x0_set)
        return cli_fail("--x0 and --start-joints both set the plant's start: give one");
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (b.o.start_joints) {
        double th[3], x[3];
        for (int i = 0; i < 3; i++) { /* the joint angles as the stops count them, inside them */
            th[i] = b.o.start_theta[i];
            if (!c->plant.stops)
                continue;
            const double mid = 0.5 * (c->plant.stop[i][0] + c->plant.stop[i][1]);
            th[i] = mid + remainder(th[i] - mid, 2 * M_PI);
            if (th[i] < c->plant.stop[i][0] || th[i] > c->plant.stop[i][1])
                return cli_fail("--start-joints: joint %d at %g rad is outside its stops [%g, %g] rad", i + 1, th[i],
                                c->plant.stop[i][0], c->plant.stop[i][1]);
        }
        if (plant_fk(&c->plant, th, x, q))
            return cli_fail("--start-joints %g,%g,%g: the joints do not assemble in the working mode",
                            b.o.start_theta[0], b.o.start_theta[1], b.o.start_theta[2]);
    } else if (plant_ik(&c->plant, c->x0, q))
        return cli_fail("the start pose is unreachable");
    sim_hal_config_t hc = c->hal;
    hc.power_up_zero = referenced; /* the counters read 0 where the robot powers up */
    hc.tick_period = 1.0 / rr_to_double(c->rt.tick_hz);
    hc.ideal_sensors = 0; /* the link carries counts, as a real encoder would */
    /* the plant's watchdog outlasts the gaps the board is allowed (--missed-max, as rrr-sim's) */
    if (hc.watchdog_ticks > 0 && (uint32_t)hc.watchdog_ticks < c->rt.missed_max + 1u)
        hc.watchdog_ticks = (int)c->rt.missed_max + 1;
    if (sim_hal_init(&b.sim, &hc, &c->plant, q, qd))
        return cli_fail("bad plant configuration");
    b.hal = sim_hal_bind(&b.sim);
    b.rec.hm.sim = referenced ? &b.sim : NULL;
    char path[256] = "";
    if (b.o.use_pty) {
        b.fd = serial_open_pty(path, sizeof path);
        if (b.fd >= 0) {
            printf("pty: %s\n", path);
            fflush(stdout);
        }
    } else {
        b.fd = b.o.tty ? serial_open_tty(b.o.tty) : serial_connect_local((int)b.o.tcp_port, 20000);
    }
    if (b.fd < 0)
        return cli_fail("cannot open the link (%s)", b.o.use_pty ? "a new pty" : b.o.tty ? b.o.tty : "127.0.0.1");
    b.port = serial_port(&b.fd);
    b.rec.h = hc.tick_period;
    if (open_outputs(&b, a.csv_every))
        return 2;
    link_rx_init(&b.rx);

    const long nticks = c->duration > 0 ? lround(c->duration * rr_to_double(c->rt.tick_hz)) : SCENARIO_TICKS_MAX;
    int silent = 0;
    uint32_t k = 0;
    cli_stop_on_signals(); /* SIGINT, SIGTERM: the run ends at its next tick, summary and files complete */
    for (; (long)k <= nticks; k++) {
        if (b.o.stop_after >= 0 && (double)k * b.rec.h >= b.o.stop_after)
            break; /* the bench goes silent: the board must reach its safe state by itself */
        if (cli_stop_requested())
            break;
        if (!bench_tick(&b, k, &silent))
            break;
        if ((long)k == nticks)
            break;
        /* The plant advances with the board: one tick per answered frame. Paced, a host that
         * runs this loop late stops the plant's time with it (sim_hal.h): the board's tick is
         * the frame, so it waits as long, and neither side sees a gap. Only the robot's own late
         * tick (--inject overrun) is a gap: the plant moves on through it with the voltages
         * held, and the next frame's tick number jumps by as much, as a board's timer would. */
        const int missed = b.hal.wait_tick(b.hal.ctx);
        if (missed < 0) {
            printf("hil-plant: the plant became singular at tick %u\n", k);
            b.link_lost = 1;
            break;
        }
        k += (uint32_t)missed;
        if ((long)k >= nticks) { /* the gap ran past the end: the run's last reading */
            k = (uint32_t)nticks - 1u;
        }
    }
    drain(&b, k);
    int status = 0;
    if (cli_out_commit(&b.out_csv, "--csv") || cli_out_commit(&b.out_truth, "--truth-csv"))
        status = 1;
    if (b.rec.lcm)
        rrr_lcm_close(b.rec.lcm, NULL);
    print_summary(&b, k);
    if (cli_stop_requested())
        printf("hil-plant: stopped by %s at tick %u: the run ends there, its files complete\n",
               cli_signal_name(cli_stop_requested()), k);
    close(b.fd);
    if (b.answered == 0) {
        cli_fail("no board ever answered (%ld ticks unanswered)", b.unanswered);
        return 1;
    }
    return b.link_lost ? 1 : status;
}
