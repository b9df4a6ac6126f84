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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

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

int main(int argc, char **argv)
{
    const char *tty = NULL, *csv_path = NULL, *lcm_url = NULL, *truth_path = NULL, *key_path = NULL;
    int use_pty = 0, tcp_port = 0, corrupt_every = 0, duplicate_every = 0;
    double answer_ms = 200, stop_after = -1;
    struct {
        double t;
        rrr_cmd_t c;
        int sent;
    } planned[8];
    int nplanned = 0;
    char *rest[256];
    int nrest = 0;
    rest[nrest++] = "rrr-hil-plant";
    for (int i = 1; i < argc && nrest < 255; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(o, "--pty") == 0)
            use_pty = 1;
        else if (strcmp(o, "--tty") == 0 && v)
            tty = v, i++;
        else if (strcmp(o, "--connect-port") == 0 && v)
            tcp_port = atoi(v), i++;
        else if (strcmp(o, "--csv") == 0 && v)
            csv_path = v, i++;
        else if (strcmp(o, "--command-at") == 0 && v && nplanned < 8) {
            char kind[16];
            double t, x = 0, y = 0, phi = 0, mt = 0;
            memset(&planned[nplanned], 0, sizeof planned[nplanned]);
            int got = sscanf(v, "%lf:%15[a-z],%lf,%lf,%lf,%lf", &t, kind, &x, &y, &phi, &mt);
            rrr_cmd_t *c = &planned[nplanned].c;
            c->type = strcmp(kind, "setpoint") == 0 ? RRR_CMD_SETPOINT : strcmp(kind, "arm") == 0 ? RRR_CMD_ARM
                      : strcmp(kind, "disarm") == 0 ? RRR_CMD_DISARM : strcmp(kind, "stop") == 0 ? RRR_CMD_STOP
                      : strcmp(kind, "clear") == 0 ? RRR_CMD_CLEAR : 0;
            if (got < 2 || c->type == 0 || (c->type == RRR_CMD_SETPOINT && got < 6))
                return sim_fail("--command-at '%s': expected T:setpoint,X,Y,PHI,MOVE or T:arm|disarm|stop|clear%s", v, "");
            c->pose[0] = rr_from_double(x), c->pose[1] = rr_from_double(y), c->pose[2] = rr_from_double(phi), c->move_time = rr_from_double(mt);
            planned[nplanned++].t = t;
            i++;
        } else if (strcmp(o, "--truth-csv") == 0 && v)
            truth_path = v, i++;
        else if (strcmp(o, "--lcm") == 0 && v)
            lcm_url = v, i++;
        else if (strcmp(o, "--auth-key") == 0 && v)
            key_path = v, i++;
        else if (strcmp(o, "--answer-timeout-ms") == 0 && v)
            answer_ms = atof(v), i++;
        else if (strcmp(o, "--stop-after") == 0 && v)
            stop_after = atof(v), i++;
        else if (strcmp(o, "--corrupt-every") == 0 && v)
            corrupt_every = atoi(v), i++;
        else if (strcmp(o, "--duplicate-every") == 0 && v)
            duplicate_every = atoi(v), i++;
        else
            rest[nrest++] = argv[i];
    }
    rest[nrest] = NULL;
    if (use_pty + (tty != NULL) + (tcp_port > 0) != 1 || !(answer_ms > 0) || corrupt_every < 0 || duplicate_every < 0)
        return sim_fail("usage: rrr-hil-plant --pty | --tty PATH | --connect-port N [--csv OUT] [--lcm URL] "
                        "[--auth-key FILE] [--answer-timeout-ms MS] [--stop-after S] [--corrupt-every N] [--duplicate-every N] "
                        "[scenario options]%s%s", "", "");
    sim_args_t a;
    int pr = sim_args_parse(&a, nrest, rest);
    if (pr != 0) {
        sim_args_free(&a);
        return pr == 1 ? 0 : 2;
    }
    sim_args_free(&a);
    scenario_config_t *c = &a.c;

    static sim_hal_t sim;
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (plant_ik(&c->plant, c->x0, q))
        return sim_fail("the start pose is unreachable%s%s", "", "");
    sim_hal_config_t hc = c->hal;
    hc.tick_period = 1.0 / rr_to_double(c->rt.tick_hz);
    hc.ideal_sensors = 0; /* the link carries counts, as a real encoder would */
    if (sim_hal_init(&sim, &hc, &c->plant, q, qd))
        return sim_fail("bad plant configuration%s%s", "", "");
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
        fd = tty ? serial_open_tty(tty) : serial_connect_local(tcp_port, 20000);
    }
    if (fd < 0)
        return sim_fail("cannot open the link%s%s", "", "");
    link_port_t port = serial_port(&fd);

    static record_t rec;
    rec.h = hc.tick_period;
    rec.csv = (csv_t){NULL, a.csv_every, 0, 1};
    if (csv_path) {
        rec.csv.f = fopen(csv_path, "w");
        if (!rec.csv.f)
            return sim_fail("--csv %s: cannot write%s", csv_path, "");
        csv_header(&rec.csv);
    }
    FILE *truth = NULL;
    if (truth_path) {
        if (!(truth = fopen(truth_path, "w")))
            return sim_fail("--truth-csv %s: cannot write%s", truth_path, "");
        fprintf(truth, "t,x,y,phi\n");
    }
    char err[200];
    if (lcm_url && !(rec.lcm = rrr_lcm_open(lcm_url, 8192, err, sizeof err)))
        return sim_fail("--lcm: %s%s", err, "");
    /* --auth-key: the bench verifies signatures with the board's key before it forwards a
     * motion command (the serial link itself is point to point and unsigned) */
    sim_auth_counts_t auth_n = {0, 0, 0, 0};
    if (key_path) {
        uint8_t key[256];
        int kn;
        if (!rec.lcm)
            return sim_fail("--auth-key needs --lcm%s%s", "", "");
        if ((kn = rrr_lcm_load_key(key_path, key, sizeof key, err, sizeof err)) < 0)
            return sim_fail("--auth-key: %s%s", err, "");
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
    int silent = 0;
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
        port.write(port.ctx, wire, n);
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
                break;
            }
        }
        if ((long)k == nticks)
            break;
        if (hal.wait_tick(hal.ctx) < 0)
            return sim_fail("the plant became singular%s%s", "", "");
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
    if (rec.csv.f)
        fclose(rec.csv.f);
    if (truth)
        fclose(truth);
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
    return 0;
}
