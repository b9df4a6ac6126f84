/*
 * rrr-hil-board - the firmware's control loop (host build) behind a serial link,
 * the way it runs on a board: its encoders and bridges are frames on the stream
 * (firmware/io/hal_link.h), the bench plant (rrr-hil-plant) on the other end.
 *
 *   rrr-hil-board --tty PATH | --connect-port N  [--timeout-ms MS] [rrr-sim scenario options]
 *
 * The scenario options (--scenario pd|pid, gains, --est-init-error, ...) are rrr-sim's,
 * so the same run can be made in process and over the link. A referenced robot (--robot FILE
 * with referencing, as rrr-hil-plant's) powers up where it is, its counters at 0: the runtime
 * has its homing configuration (robot_to_homing) and no estimate, BOOT, until a HOME command
 * (rrr-hil-plant --command-at T:home) homes it through the index the JOINTS frames carry.
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "fault_log.h"
#include "io/hal_link.h"
#include "runtime/runtime.h"
#include "serial_port.h"
#include "sim_args.h"

static rrr_err_t apply(void *rt, const rrr_cmd_t *cmd) { return rrr_runtime_command(rt, cmd); }

/* The board's own options out of argv (the rest to rest, rest[0] the program). 0 or 2. */
typedef struct {
    const char *tty;
    unsigned long long tcp_port;
    double timeout_ms;
} board_opts_t;

static int take(void *user, const char *o, const char *v)
{
    board_opts_t *b = user;
    if (strcmp(o, "--tty") == 0) {
        b->tty = v;
        return 0;
    }
    if (strcmp(o, "--connect-port") == 0)
        return cli_whole(o, v, 1, 65535, &b->tcp_port);
    return cli_number(o, v, 1, 60000, "a link timeout [ms]", &b->timeout_ms);
}

/* The board's own options out of argv (the rest to rest, rest[0] the program). 0 or 2. */
static int parse_options(int argc, char **argv, board_opts_t *b, char **rest, int *nrest)
{
    static const char *const own[] = {"--tty", "--connect-port", "--timeout-ms", NULL};
    int rc = cli_take_own(argc, argv, "rrr-hil-board", own, NULL, take, b, rest, nrest);
    if (rc == 0 && (b->tty != NULL) == (b->tcp_port > 0))
        rc = cli_fail("usage: rrr-hil-board --tty PATH | --connect-port N [--timeout-ms MS] --scenario pd|pid|idle "
                      "[options]");
    return rc;
}

/* The runtime on the link's HAL, its estimator started at the home pose's inverse kinematics
 * plus the configured error; for a referenced robot (c->rt.homing, from --robot) with no
 * estimate (BOOT: HOME first). 0 or 2. */
static int start_runtime(rrr_runtime_t *rt, const scenario_config_t *c, const rrr_hal_t *hal)
{
    rrr_config_t cfg = c->rt;
    cfg.check_compute_time = 0; /* the host is not the board: the link is the tick source */
    if (cfg.homing.enabled) {
        const rrr_err_t e = rrr_runtime_init(rt, &c->model, &cfg, hal);
        return e == RRR_OK ? 0 : cli_fail("configuration refused: %s", rrr_strerror(e));
    }
    const real_t x0[3] = {rr_from_double(c->x0[0]), rr_from_double(c->x0[1]), rr_from_double(c->x0[2])};
    rrr_ik_t ik;
    if (rrr_kin_ik(&c->model, x0, NULL, NULL, &ik) != RRR_OK)
        return cli_fail("the start pose is unreachable");
    real_t yhat0[6];
    for (int i = 0; i < 3; i++) {
        yhat0[i] = rr_add(ik.beta[i], rr_from_double(c->est_init_error[i]));
        yhat0[3 + i] = rr_add(x0[i], rr_from_double(c->est_init_error[3 + i]));
    }
    rrr_err_t e = rrr_runtime_init(rt, &c->model, &cfg, hal);
    if (e == RRR_OK)
        e = c->kind == SCEN_IDLE ? rrr_runtime_set_estimate(rt, yhat0) : rrr_runtime_start(rt, &c->traj, yhat0);
    return e == RRR_OK ? 0 : cli_fail("configuration refused: %s", rrr_strerror(e));
}

typedef struct {
    uint32_t fault_tick;
    uint64_t silence;   /* how long the link was silent when the outputs went off [ns] */
    fault_log_t faults; /* every fault latched in the run (a CLEAR does not remove it) */
    /* the last homing: its step when last seen, how many ended, how the last ended (RRR_OK:
     * homed), its joint (1..3 on a refusal), its time since HOME [s] and its end's tick */
    int homing_step, homings, homing_joint;
    rrr_err_t homing_result;
    double homing_time;
    uint32_t homing_tick;
} outcome_t;

/* A homing that ended (DONE or FAILED) since the last look: its result and time. */
static void see_homing(const rrr_runtime_t *rt, outcome_t *out)
{
    const int step = (int)rt->homing.step;
    if (step == out->homing_step)
        return;
    out->homing_step = step;
    if (step != RRR_HOMING_DONE && step != RRR_HOMING_FAILED)
        return;
    out->homings++;
    out->homing_tick = rt->tick;
    out->homing_time = rr_to_double(rt->homing.t_total);
    out->homing_result = step == RRR_HOMING_DONE && rt->safety.mode == RRR_MODE_IDLE ? RRR_OK
                         : rt->safety.fault != RRR_OK                                ? rt->safety.fault
                                                                                     : RRR_E_STATE;
    /* the joint a refusal names (the path check names none) */
    out->homing_joint =
        step == RRR_HOMING_FAILED && out->homing_result != RRR_E_HOME_PATH ? rt->homing.fail_joint + 1 : 0;
}

static void see_fault(const rrr_runtime_t *rt, outcome_t *out)
{
    fault_log_see(&out->faults, rt->safety.fault, rt->safety.fault_tick,
                  (double)rt->safety.fault_tick / rr_to_double(rt->cfg.tick_hz), rr_to_double(rt->safety.fault_value));
}

/* The loop: a tick, the next boundary from the link, its commands. Ends at the run's last tick,
 * or once the bench was silent for three timeouts (at least 0.5 s): after the fault that
 * silence is while driving, or with the outputs off already when it was not driving. */
static void run(rrr_runtime_t *rt, hal_link_t *link, const link_port_t *port, long nticks, double timeout_ms,
                outcome_t *out)
{
    rrr_hal_t *hal = &rt->hal;
    uint64_t last_frame = port->time_ns(port->ctx), safe_at = 0;
    const uint64_t give_up_ns = (uint64_t)fmax(5e8, 3 * timeout_ms * 1e6);
    for (;;) {
        rrr_runtime_tick(rt);
        see_fault(rt, out);
        see_homing(rt, out);
        if ((long)link->joints.tick >= nticks) /* the run's last tick: the bench's frames are the clock */
            break;
        if (cli_stop_requested())
            break;
        uint32_t before = link->rx.frames;
        const int missed = hal->wait_tick(hal->ctx);
        if (link->rx.frames != before)
            last_frame = port->time_ns(port->ctx);
        if (missed < 0 && cli_stop_requested())
            break;                          /* the wait was cut short by the signal: not the link's silence */
        rrr_runtime_boundary(rt, missed);   /* a silent or skipping link faults: outputs off */
        see_fault(rt, out);                 /* before a CLEAR can remove it */
        hal_link_commands(link, rt, apply); /* commands from the link, at the tick boundary */
        see_fault(rt, out);
        if (rt->safety.mode == RRR_MODE_FAULT && safe_at == 0) {
            safe_at = port->time_ns(port->ctx);
            out->fault_tick = rt->safety.fault_tick;
            out->silence = safe_at - last_frame;
        }
        if (safe_at && port->time_ns(port->ctx) - (last_frame > safe_at ? last_frame : safe_at) > give_up_ns)
            break;
        if (!safe_at && port->time_ns(port->ctx) - last_frame > give_up_ns)
            break; /* idle (outputs off) and the bench gone */
    }
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-hil-board");
    signal(SIGPIPE, SIG_IGN); /* a closed peer is a lost link (a write error), not a silent death */
    board_opts_t bo = {NULL, 0, 200};
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest)
        return cli_fail("out of memory");
    int nrest;
    if (parse_options(argc, argv, &bo, rest, &nrest)) {
        free(rest);
        return 2;
    }
    sim_args_t a;
    const int pr = sim_args_parse(&a, nrest, rest);
    sim_args_free(&a);
    free(rest);
    if (pr != 0)
        return pr == 1 ? 0 : 2;
    static scenario_config_t c;
    c = a.c;
    if (c.kind == SCEN_OPENLOOP)
        return cli_fail("rrr-hil-board runs the closed loop: --scenario pd, pid or idle");
    if (c.home)
        return cli_fail("--home: on the bench a referenced robot (--robot with referencing) boots in BOOT and "
                        "homes by a HOME command (rrr-hil-plant --command-at T:home)");
    const int referenced = c.rt.homing.enabled;
    if (referenced && c.kind != SCEN_IDLE)
        return cli_fail("--robot %s: a referenced robot boots in BOOT, its pose unknown until HOME: --scenario idle "
                        "(the motion by commands after HOME)",
                        c.plant_source ? c.plant_source : "");
    int fd = bo.tty ? serial_open_tty(bo.tty) : serial_connect_local((int)bo.tcp_port, 10000);
    if (fd < 0)
        return cli_fail("cannot open the link (%s)", bo.tty ? bo.tty : "127.0.0.1");
    link_port_t port = serial_port(&fd);
    static hal_link_t link;
    hal_link_config_t lc = {c.hal.counts_per_rev,
                            {c.hal.count_offset[0], c.hal.count_offset[1], c.hal.count_offset[2]},
                            100000000ull,
                            1u}; /* the first boundary: up to 10 s for the bench, in 0.1 s waits */
    if (referenced)              /* the counters read 0 where the robot powered up: homing finds the rest */
        for (int i = 0; i < 3; i++)
            lc.home_counts[i] = 0;
    if (hal_link_init(&link, &lc, &port) != RRR_OK)
        return cli_fail("the link's configuration: counts per revolution must be > 0 (%ld)", (long)lc.counts_per_rev);
    rrr_hal_t hal = hal_link_bind(&link);
    static rrr_runtime_t rt;
    if (start_runtime(&rt, &c, &hal))
        return 2;
    cli_stop_on_signals(); /* SIGINT, SIGTERM: the run ends at its next tick with its summary */
    int first = -1;
    for (int w = 0; w < 100 && first < 0 && !cli_stop_requested(); w++)
        first = hal.wait_tick(hal.ctx);
    link.timeouts = 0; /* the waits for the bench to start are not the link's */
    if (first < 0 && cli_stop_requested()) {
        printf("hil-board: stopped by %s before the bench's first frame\n", cli_signal_name(cli_stop_requested()));
        close(fd);
        return 0;
    }
    if (first < 0)
        return cli_fail("no JOINTS frame from the bench within 10 s (or the link closed)");
    link.cfg.timeout_ns = (uint64_t)(bo.timeout_ms * 1e6);
    const long nticks = c.duration > 0 ? lround(c.duration * rr_to_double(c.rt.tick_hz)) : SCENARIO_TICKS_MAX;
    static outcome_t o;
    fault_log_init(&o.faults);
    o.homing_step = (int)rt.homing.step;
    run(&rt, &link, &port, nticks, bo.timeout_ms, &o);
    const int stopped = cli_stop_requested();
    /* ended early, and not by a signal: the bench went silent or closed the link */
    const int lost = !stopped && (long)link.joints.tick < nticks;
    printf("hil-board: %u ticks, link frames %u, bad %u, lost %u, out of order %u, timeouts %u, sent %u\n", rt.tick,
           link.rx.frames, link.rx.bad, link.rx.lost, link.rx.out_of_order, link.timeouts, link.frames_sent);
    /* the first fault latched (kept after a CLEAR), how many, the last, and the end's */
    const double hz = rr_to_double(rt.cfg.tick_hz);
    if (o.faults.latched) {
        printf("hil-board: fault %s at tick %ld; outputs off %.1f ms after the last frame",
               rrr_strerror(o.faults.first.kind), lround(o.faults.first.t * hz), 1e-6 * (double)o.silence);
        if (o.faults.latched > 1)
            printf("; %u latched in the run, the last: %s at tick %ld", o.faults.latched,
                   rrr_strerror(o.faults.last.kind), lround(o.faults.last.t * hz));
        if (rt.safety.fault == RRR_OK)
            printf("; none latched at the end (cleared)");
        printf("\n");
    } else {
        printf("hil-board: fault none\n");
    }
    if (o.homings && o.homing_result == RRR_OK)
        printf("hil-board: homed at tick %u, %.3f s after HOME\n", o.homing_tick, o.homing_time);
    else if (o.homings && o.homing_joint)
        printf("hil-board: homing refused at tick %u, %.3f s after HOME: %s, joint %d\n", o.homing_tick, o.homing_time,
               rrr_strerror(o.homing_result), o.homing_joint);
    else if (o.homings)
        printf("hil-board: homing refused at tick %u, %.3f s after HOME: %s\n", o.homing_tick, o.homing_time,
               rrr_strerror(o.homing_result));
    else if (rt.homing.step != RRR_HOMING_OFF)
        printf("hil-board: homing still running at the end (not homed)\n");
    else if (referenced)
        printf("hil-board: not homed (no HOME command): the pose stayed unknown\n");
    if (stopped)
        printf("hil-board: stopped by %s at tick %u: outputs off, the run ends there\n", cli_signal_name(stopped),
               rt.tick);
    if (lost)
        printf("hil-board: the link was lost at tick %u of %ld (%u send errors): outputs off, run incomplete\n",
               rt.tick, nticks, link.send_errors);
    close(fd);
    return lost ? 1 : 0;
}
