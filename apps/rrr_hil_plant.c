/*
 * rrr-hil-plant - the bench PC's side of the hardware-in-the-loop bench: the plant
 * and its encoders (the simulated HAL) behind a serial byte stream, answering a
 * board's frames (firmware/link.h). It sends JOINTS at each tick boundary, applies
 * the VOLTAGES the board answers, and records or republishes the board's
 * TELEMETRY with the plant's truth (CSV like rrr-sim's, or LCM like rrr-sim --lcm).
 * Commands reach the board as COMMAND frames: from --command-at (TYPE setpoint with
 * X,Y,PHI,MOVE_TIME, arm, disarm, stop, clear), or from LCM's RRR_COMMAND with --lcm,
 * whose answers (the board's ACK frames) go back out on RRR_COMMAND_ACK.
 *
 *   rrr-hil-plant --pty | --tty PATH | --connect-port N  [--csv OUT] [--lcm URL]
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

#include "cli.h"
#include "lcm_io.h"
#include "link.h"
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

typedef struct {
    double q[HIST][PLANT_NQ], qd[HIST][PLANT_NQ], u[HIST][3];
    csv_t csv;
    rrr_lcm_t *lcm;
    double h;
    uint32_t telemetry;
} record_t;

static void on_telemetry(record_t *r, const uint8_t *pay, size_t len, uint32_t now_tick)
{
    rrr_telemetry_frame_t f;
    if (link_get_telemetry(pay, len, &f) != RRR_OK || now_tick - f.tick >= HIST)
        return;
    r->telemetry++;
    const unsigned k = f.tick % HIST;
    scenario_row_t row = {(double)f.tick * r->h, r->q[k], r->qd[k], r->u[k], &f, NULL};
    if (r->csv.f)
        csv_row(&r->csv, &row);
    if (r->lcm)
        rrr_lcm_push_telemetry(r->lcm, &f, (int64_t)llround(row.t * 1e6), r->q[k], r->q[k] + 3);
}

/* "T:setpoint,X,Y,PHI,MOVE" or "T:arm|disarm|stop|clear": 0, or 2 after a message. */
static int parse_planned(const char *v, double *t, rrr_cmd_t *c)
{
    static const char *const expect = "expected T:setpoint,X,Y,PHI,MOVE or T:arm|disarm|stop|clear (T in [0, 1e6] s)";
    memset(c, 0, sizeof *c);
    const char *colon = strchr(v, ':');
    if (!colon || cli_parse_double(v, (size_t)(colon - v), t) || !(*t >= 0 && *t <= 1e6))
        return cli_fail("--command-at '%s': %s", v, expect);
    const char *kind = colon + 1, *comma = strchr(kind, ',');
    const size_t klen = comma ? (size_t)(comma - kind) : strlen(kind);
    static const struct {
        const char *name;
        int type;
    } kinds[] = {{"setpoint", RRR_CMD_SETPOINT}, {"arm", RRR_CMD_ARM}, {"disarm", RRR_CMD_DISARM},
                 {"stop", RRR_CMD_STOP}, {"clear", RRR_CMD_CLEAR}};
    for (unsigned k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
        if (strlen(kinds[k].name) == klen && strncmp(kind, kinds[k].name, klen) == 0)
            c->type = (uint8_t)kinds[k].type;
    if (c->type == 0)
        return cli_fail("--command-at '%s': %s", v, expect);
    if (c->type != RRR_CMD_SETPOINT) {
        if (comma)
            return cli_fail("--command-at '%s': this command takes no values", v);
        return 0;
    }
    double x[4];
    char opt[40];
    snprintf(opt, sizeof opt, "--command-at %.10s:setpoint", v);
    if (!comma || cli_list(opt, comma + 1, 4, 0, -1e3, 1e3, "X,Y,PHI,MOVE", x))
        return comma ? 2 : cli_fail("--command-at '%s': %s", v, expect);
    if (!(x[3] >= 0 && x[3] <= 600))
        return cli_fail("--command-at '%s': MOVE must be in [0, 600] s", v);
    c->pose[0] = rr_from_double(x[0]), c->pose[1] = rr_from_double(x[1]), c->pose[2] = rr_from_double(x[2]);
    c->move_time = rr_from_double(x[3]);
    return 0;
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-hil-plant");
    signal(SIGPIPE, SIG_IGN); /* a closed peer is a lost link (a write error), not a silent death */
    const char *tty = NULL, *csv_path = NULL, *lcm_url = NULL, *truth_path = NULL, *key_path = NULL;
    int use_pty = 0;
    unsigned long long tcp_port = 0, corrupt_every = 0, duplicate_every = 0;
    double answer_ms = 200, stop_after = -1;
    struct {
        double t;
        rrr_cmd_t c;
        int sent;
    } planned[8];
    int nplanned = 0;
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest)
        return cli_fail("out of memory");
    int nrest = 0;
    rest[nrest++] = "rrr-hil-plant";
    static const char *const mine[] = {"--tty", "--connect-port", "--csv", "--command-at", "--truth-csv", "--lcm",
                                       "--auth-key", "--answer-timeout-ms", "--stop-after", "--corrupt-every",
                                       "--duplicate-every"};
    int bad = 0;
    for (int i = 1; i < argc && !bad; i++) {
        const char *o = argv[i];
        if (strcmp(o, "--pty") == 0) {
            use_pty = 1;
            continue;
        }
        int is_mine = 0;
        for (unsigned k = 0; k < sizeof mine / sizeof mine[0]; k++)
            is_mine |= strcmp(o, mine[k]) == 0;
        if (!is_mine) {
            rest[nrest++] = argv[i];
            continue;
        }
        if (i + 1 >= argc) {
            bad = cli_fail("option %s needs a value", o);
            break;
        }
        const char *v = argv[++i];
        if (strcmp(o, "--tty") == 0)
            tty = v;
        else if (strcmp(o, "--connect-port") == 0)
            bad = cli_whole(o, v, 1, 65535, &tcp_port);
        else if (strcmp(o, "--csv") == 0)
            csv_path = v;
        else if (strcmp(o, "--truth-csv") == 0)
            truth_path = v;
        else if (strcmp(o, "--lcm") == 0)
            lcm_url = v;
        else if (strcmp(o, "--auth-key") == 0)
            key_path = v;
        else if (strcmp(o, "--answer-timeout-ms") == 0)
            bad = cli_number(o, v, 1, 60000, "an answer timeout [ms]", &answer_ms);
        else if (strcmp(o, "--stop-after") == 0)
            bad = cli_number(o, v, 0, 1e6, "a time [s]", &stop_after);
        else if (strcmp(o, "--corrupt-every") == 0)
            bad = cli_whole(o, v, 0, 1000000, &corrupt_every);
        else if (strcmp(o, "--duplicate-every") == 0)
            bad = cli_whole(o, v, 0, 1000000, &duplicate_every);
        else if (nplanned == 8)
            bad = cli_fail("--command-at: at most 8");
        else if ((bad = parse_planned(v, &planned[nplanned].t, &planned[nplanned].c)) == 0)
            planned[nplanned++].sent = 0;
    }
    rest[nrest] = NULL;
    if (bad) {
        free(rest);
        return 2;
    }
    if (use_pty + (tty != NULL) + (tcp_port > 0) != 1) {
        free(rest);
        return cli_fail("usage: rrr-hil-plant --pty | --tty PATH | --connect-port N [--csv OUT] [--lcm URL] "
                        "[--auth-key FILE] [--answer-timeout-ms MS] [--stop-after S] [--corrupt-every N] "
                        "[--duplicate-every N] [--command-at T:CMD] [--truth-csv OUT] [scenario options]");
    }
    sim_args_t a;
    int pr = sim_args_parse(&a, nrest, rest);
    free(rest);
    if (pr != 0) {
        sim_args_free(&a);
        return pr == 1 ? 0 : 2;
    }
    sim_args_free(&a);
    scenario_config_t *c = &a.c;

    static sim_hal_t sim;
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (plant_ik(&c->plant, c->x0, q))
        return cli_fail("the start pose is unreachable");
    sim_hal_config_t hc = c->hal;
    hc.tick_period = 1.0 / rr_to_double(c->rt.tick_hz);
    hc.ideal_sensors = 0; /* the link carries counts, as a real encoder would */
    if (sim_hal_init(&sim, &hc, &c->plant, q, qd))
        return cli_fail("bad plant configuration");
    rrr_hal_t hal = sim_hal_bind(&sim);

    int fd;
    char path[256] = "";
    if (use_pty) {
        fd = serial_open_pty(path, sizeof path);
        if (fd >= 0) {
            printf("pty: %s\n", path);
            fflush(stdout);
        }
    } else {
        fd = tty ? serial_open_tty(tty) : serial_connect_local((int)tcp_port, 20000);
    }
    if (fd < 0)
        return cli_fail("cannot open the link (%s)", use_pty ? "a new pty" : tty ? tty : "127.0.0.1");
    link_port_t port = serial_port(&fd);

    static record_t rec;
    rec.h = hc.tick_period;
    rec.csv = (csv_t){NULL, a.csv_every, 0, 1};
    static cli_out_t out_csv, out_truth;
    if (csv_path) {
        if (cli_out_open(&out_csv, "--csv", csv_path))
            return 2;
        rec.csv.f = out_csv.f;
        csv_header(&rec.csv);
    }
    FILE *truth = NULL;
    if (truth_path) {
        if (cli_out_open(&out_truth, "--truth-csv", truth_path)) {
            cli_out_abort(&out_csv);
            return 2;
        }
        truth = out_truth.f;
        fprintf(truth, "t,x,y,phi\n");
    }
    char err[200];
    if (lcm_url && !(rec.lcm = rrr_lcm_open(lcm_url, 8192, err, sizeof err))) {
        cli_out_abort(&out_csv);
        cli_out_abort(&out_truth);
        return cli_fail("--lcm: %s", err);
    }
    /* --auth-key: the bench verifies signatures with the board's key before it forwards a
     * motion command (the serial link itself is point to point and unsigned) */
    sim_auth_counts_t auth_n = {0, 0, 0, 0};
    if (key_path) {
        uint8_t key[256];
        int kn;
        if (!rec.lcm || (kn = rrr_lcm_load_key(key_path, key, sizeof key, err, sizeof err)) < 0) {
            cli_out_abort(&out_csv);
            cli_out_abort(&out_truth);
            if (rec.lcm)
                rrr_lcm_close(rec.lcm, NULL);
            return rec.lcm ? cli_fail("--auth-key: %s", err) : cli_fail("--auth-key needs --lcm");
        }
        rrr_lcm_set_key(rec.lcm, key, (size_t)kn, rrr_lcm_wall_us() - 5000000);
        memset(key, 0, sizeof key);
    }

    link_rx_t rx;
    link_rx_init(&rx);
    uint16_t seq = 0;
    uint8_t pay[LINK_MAX_PAYLOAD], wire[LINK_MAX_WIRE], buf[256], type;
    uint16_t rseq;
    size_t len;
    const long nticks = lround(c->duration * rr_to_double(c->rt.tick_hz));
    double rtt_sum = 0, rtt_max = 0;
    long answered = 0, unanswered = 0;
    /* forwarded LCM commands, to answer each from the board's ACK frame (a ring: the board
     * answers within a tick, far sooner than FWD commands later) */
    enum { FWD = 256 };
    uint16_t fwd_link[FWD];
    int32_t fwd_lcm[FWD];
    int8_t fwd_type[FWD];
    int nfwd = 0, acks = 0, acks_ok = 0;
    int silent = 0, link_lost = 0;
    uint32_t k = 0;
    for (; (long)k <= nticks; k++) {
        if (stop_after >= 0 && (double)k * rec.h >= stop_after)
            break; /* the bench goes silent: the board must reach its safe state by itself */
        hal_joints_t j;
        hal.read_joints(hal.ctx, &j);
        if (truth && k % 10 == 0) /* the plant's own path, every 10 ticks */
            fprintf(truth, "%.6f,%.10g,%.10g,%.10g\n", (double)k * rec.h, plant_q(&sim.plant)[6],
                    plant_q(&sim.plant)[7], plant_q(&sim.plant)[8]);
        memcpy(rec.q[k % HIST], plant_q(&sim.plant), sizeof rec.q[0]);
        memcpy(rec.qd[k % HIST], plant_qdot(&sim.plant), sizeof rec.qd[0]);
        link_joints_t jf = {k, {j.counts[0], j.counts[1], j.counts[2]}};
        size_t n = link_pack(LINK_JOINTS, seq++, pay, link_put_joints(&jf, pay), wire, sizeof wire);
        if (corrupt_every && k > 0 && k % (uint32_t)corrupt_every == 0)
            wire[n / 2] ^= 0x10; /* a corrupted frame: the board must count it and miss the tick */
        const uint64_t t0 = now_ns();
        uint64_t resend = t0;
        if (port.write(port.ctx, wire, n) < 0) {
            printf("hil-plant: the link was lost at tick %u (a write failed: the board closed it?)\n", k);
            link_lost = 1;
            break;
        }
        if (duplicate_every && k % (uint32_t)duplicate_every == 0)
            port.write(port.ctx, wire, n); /* the same frame twice */
        for (int p = 0; p < nplanned; p++) /* commands, after the tick's JOINTS frame */
            if (!planned[p].sent && (double)k * rec.h >= planned[p].t - 1e-12) {
                size_t m = link_pack(LINK_COMMAND, seq++, pay, link_put_command(&planned[p].c, pay), wire, sizeof wire);
                port.write(port.ctx, wire, m);
                planned[p].sent = 1;
            }
        if (rec.lcm) {
            rrr_command_t lm;
            char scen[64], reason[200];
            rrr_auth_t au;
            while (rrr_lcm_pop_command(rec.lcm, &lm, scen, sizeof scen, &au)) {
                rrr_cmd_t cmd;
                rrr_err_t e = sim_lcm_admit(&lm, au, key_path != NULL, &auth_n, reason, sizeof reason);
                if (e == RRR_OK)
                    e = sim_lcm_to_cmd(&lm, &cmd, reason, sizeof reason);
                if (e == RRR_OK) {
                    size_t m = link_pack(LINK_COMMAND, seq, pay, link_put_command(&cmd, pay), wire, sizeof wire);
                    fwd_link[nfwd % FWD] = seq;
                    fwd_lcm[nfwd % FWD] = lm.seq;
                    fwd_type[nfwd % FWD] = lm.type;
                    nfwd++;
                    seq++;
                    port.write(port.ctx, wire, m);
                } else {
                    rrr_command_ack_t ak = {(int64_t)((double)k * rec.h * 1e6), lm.seq, lm.type, 0, (int8_t)e, NULL};
                    rrr_lcm_push_ack(rec.lcm, &ak, reason);
                }
            }
        }
        int got = 0;
        link_voltages_t v;
        while (!got && now_ns() - t0 < (uint64_t)((k == 0 ? 10000.0 : answer_ms) * 1e6)) {
            int r = port.read(port.ctx, buf, sizeof buf);
            if (r < 0 && !use_pty) { /* the board closed the link (a pty's reads say nothing) */
                printf("hil-plant: the link was closed by the board at tick %u\n", k);
                link_lost = 1;
                break;
            }
            for (int b = 0; b < r; b++) {
                if (!link_rx_byte(&rx, buf[b], &type, &rseq, pay, &len))
                    continue;
                if (type == LINK_TELEMETRY)
                    on_telemetry(&rec, pay, len, k);
                else if (type == LINK_ACK) {
                    link_ack_t ak;
                    if (link_get_ack(pay, len, &ak) == RRR_OK) {
                        acks++;
                        if (ak.result == RRR_OK)
                            acks_ok++;
                        printf("hil-plant: ack of command frame %u: %s\n", ak.cmd_seq, rrr_strerror((rrr_err_t)ak.result));
                        for (int f = nfwd - 1; f >= 0 && f >= nfwd - FWD; f--) /* the newest match */
                            if (fwd_link[f % FWD] == ak.cmd_seq && rec.lcm) {
                                char reason[200];
                                rrr_command_t lm;
                                memset(&lm, 0, sizeof lm);
                                lm.type = fwd_type[f % FWD];
                                sim_lcm_reason(NULL, &lm, (rrr_err_t)ak.result, reason, sizeof reason);
                                rrr_command_ack_t a2 = {(int64_t)((double)k * rec.h * 1e6), fwd_lcm[f % FWD],
                                                        fwd_type[f % FWD],
                                                        ak.result == RRR_OK, (int8_t)ak.result, NULL};
                                rrr_lcm_push_ack(rec.lcm, &a2, ak.result == RRR_OK ? "accepted" : reason);
                                break;
                            }
                    }
                } else if (type == LINK_VOLTAGES && link_get_voltages(pay, len, &v) == RRR_OK && v.tick == k) {
                    got = 1;
                    real_t u[3] = {rr_from_double(v.u[0]), rr_from_double(v.u[1]), rr_from_double(v.u[2])};
                    if (v.enabled) /* applied at once, held over the tick */
                        hal.write_voltages(hal.ctx, u);
                    else
                        hal.disable_outputs(hal.ctx);
                    hal.watchdog_kick(hal.ctx);
                    memcpy(rec.u[k % HIST], sim.u_applied, sizeof rec.u[0]);
                }
            }
            if (!got && k == 0 && now_ns() - resend > 100000000ull) { /* start-up: repeat until the board is there */
                port.write(port.ctx, wire, n);
                resend = now_ns();
            }
        }
        if (got) {
            const double rtt = 1e-9 * (double)(now_ns() - t0);
            if (k > 0) { /* tick 0 waited for the board to start */
                rtt_sum += rtt;
                rtt_max = fmax(rtt_max, rtt);
            }
            answered++;
            silent = 0;
        } else {
            unanswered++; /* the plant's own watchdog zeroes the voltages after its timeout */
            memcpy(rec.u[k % HIST], sim.u_applied, sizeof rec.u[0]);
            if (++silent >= 3) {
                printf("hil-plant: the board stopped answering at tick %u\n", k);
                link_lost = 1;
                break;
            }
        }
        if ((long)k == nticks)
            break;
        if (hal.wait_tick(hal.ctx) < 0) {
            printf("hil-plant: the plant became singular at tick %u\n", k);
            link_lost = 1;
            break;
        }
    }
    /* trailing telemetry */
    for (uint64_t t0 = now_ns(); now_ns() - t0 < 100000000ull;) {
        int r = port.read(port.ctx, buf, sizeof buf);
        for (int b = 0; b < r; b++)
            if (link_rx_byte(&rx, buf[b], &type, &rseq, pay, &len) && type == LINK_TELEMETRY)
                on_telemetry(&rec, pay, len, k);
        if (r <= 0) {
            struct timespec ts = {0, 1000000};
            nanosleep(&ts, NULL);
        }
    }
    if (stop_after >= 0) /* silent: keep the link open while the board finds out */
        for (uint64_t t0 = now_ns(); now_ns() - t0 < 1500000000ull;) {
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
        }
    int status = 0;
    if (cli_out_commit(&out_csv, "--csv") || cli_out_commit(&out_truth, "--truth-csv"))
        status = 1;
    if (rec.lcm)
        rrr_lcm_close(rec.lcm, NULL);
    const double *qe = plant_q(&sim.plant);
    printf("hil-plant: %u ticks, answered %ld, unanswered %ld; link frames %u, bad %u, lost %u, out of order %u; "
           "telemetry %u\n", k, answered, unanswered, rx.frames, rx.bad, rx.lost, rx.out_of_order, rec.telemetry);
    printf("hil-plant: commands acknowledged %d (%d accepted); LCM commands forwarded %d\n", acks, acks_ok, nfwd);
    if (key_path)
        printf("hil-plant: authentication %u bad tag, %u replayed, %u ahead of the clock, %u unsigned refused\n",
               auth_n.bad_tag, auth_n.replayed, auth_n.ahead, auth_n.unsigned_motion);
    printf("hil-plant: round trip per tick %.1f us mean, %.1f us max; final pose %.9f %.9f %.9f\n",
           answered > 1 ? 1e6 * rtt_sum / (double)(answered - 1) : 0.0, 1e6 * rtt_max, qe[6], qe[7], qe[8]);
    close(fd);
    if (answered == 0) {
        cli_fail("no board ever answered (%ld ticks unanswered)", unanswered);
        return 1;
    }
    return link_lost ? 1 : status;
}
