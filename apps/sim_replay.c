/* sim_replay.c - a recorded run's joint readings fed back through the firmware (sim_replay.h). */
#include "sim_replay.h"

#include <lcm/eventlog.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcm_io.h"
#include "replay_hal.h"
#include "sim_args.h"
#include "cli.h"
#include "lcm_log.h"

typedef struct {
    rrr_telemetry_t *msgs;
    size_t n, cap;
} replay_t;

typedef struct {
    replay_t *r;
    rrr_run_info_t *info;
    char *args;
    int have_info, acks, bad;
    const char *path;
} load_t;

static int on_event(void *user, const lcm_eventlog_event_t *ev)
{
    load_t *L = user;
    if (strcmp(ev->channel, RRR_CH_RUN_INFO) == 0 && !L->have_info) {
        if (rrr_run_info_t_decode(ev->data, 0, ev->datalen, L->info) < 0)
            return cli_fail("--replay %s: event %lld: a %s message that does not decode", L->path,
                            (long long)ev->eventnum, RRR_CH_RUN_INFO);
        L->args = strdup(L->info->args);
        char rt[16];
        snprintf(rt, sizeof rt, "%s", L->info->real_type);
        rrr_run_info_t_decode_cleanup(L->info);
        L->info->real_type = NULL;
        L->info->args = NULL;
        L->have_info = 1;
        if (!L->args)
            return cli_fail("out of memory");
        if (strcmp(rt, RR_TYPE_NAME) != 0)
            return cli_fail("--replay %s: recorded with REAL=%s, this build is REAL=%s", L->path, rt, RR_TYPE_NAME);
    } else if (strcmp(ev->channel, RRR_CH_TELEMETRY) == 0) {
        replay_t *r = L->r;
        if (r->n == r->cap) {
            r->cap = r->cap ? 2 * r->cap : 4096;
            rrr_telemetry_t *m = realloc(r->msgs, r->cap * sizeof *r->msgs);
            if (!m)
                return cli_fail("out of memory");
            r->msgs = m;
        }
        if (rrr_telemetry_t_decode(ev->data, 0, ev->datalen, &r->msgs[r->n]) < 0)
            return cli_fail("--replay %s: event %lld: a %s message that does not decode", L->path,
                            (long long)ev->eventnum, RRR_CH_TELEMETRY);
        r->n++;
    } else if (strcmp(ev->channel, RRR_CH_ACK) == 0) {
        L->acks++;
    }
    return 0;
}

static int load(const char *path, replay_t *r, rrr_run_info_t *info, char **args, int *acks)
{
    load_t L = {r, info, NULL, 0, 0, 0, path};
    long events;
    int rc = lcm_log_read("--replay", path, on_event, &L, &events);
    *args = L.args;
    *acks = L.acks;
    if (rc)
        return rc;
    if (!L.have_info)
        return cli_fail("--replay %s: no %s message in %ld events (not a log of rrr-sim)", path, RRR_CH_RUN_INFO, events);
    if (r->n == 0)
        return cli_fail("--replay %s: no telemetry", path);
    for (size_t k = 0; k < r->n; k++)
        if (r->msgs[k].seq != (int32_t)k)
            return cli_fail("--replay %s: telemetry seq %d where %zu was expected (a decimated or lossy log "
                            "cannot be replayed)", path, r->msgs[k].seq, k);
    return 0;
}

/* The run's configuration from its recorded arguments (args is split in place). 0 or 2. */
static int recorded_config(const char *log_path, char *args, sim_args_t *a)
{
    char *argv[1024];
    argv[0] = "rrr-sim";
    const int n = sim_args_split(args, argv + 1, 1022);
    if (n < 0)
        return cli_fail("--replay %s: the recorded arguments are malformed", log_path);
    argv[n + 1] = NULL;
    const int rc = sim_args_parse(a, n + 1, argv);
    sim_args_free(a);
    if (rc != 0)
        return cli_fail("--replay %s: the recorded arguments do not parse", log_path);
    if (a->c.kind == SCEN_OPENLOOP)
        return cli_fail("--replay %s: an open-loop run has no firmware to replay", log_path);
    return 0;
}

typedef struct {
    size_t differ, first;
    double max_du, max_dy;
} diff_t;

/* Feed the recorded readings through the firmware tick by tick, comparing its outputs with the
 * recorded ones (voltages, estimate, mode, fault). */
static void compare(rrr_runtime_t *rt, replay_hal_t *rp, const replay_t *r, diff_t *d)
{
    for (size_t k = 0; k < r->n; k++) {
        rp->k = (long)k;
        rp->have_out = 0;
        rrr_runtime_tick(rt);
        const rrr_telemetry_t *m = &r->msgs[k];
        int same = rp->have_out && m->mode == (int8_t)rp->out.mode && m->fault == (int8_t)rp->out.fault;
        for (int i = 0; i < 3; i++) {
            double du = fabs(rr_to_double(rp->out.u[i]) - m->u[i]);
            d->max_du = fmax(d->max_du, du);
            same = same && du == 0;
        }
        for (int i = 0; i < 6; i++) {
            double dy = fabs(rr_to_double(rp->out.yhat[i]) - m->yhat[i]);
            d->max_dy = fmax(d->max_dy, dy);
            same = same && dy == 0;
        }
        if (!same && d->differ++ == 0)
            d->first = k;
        rt->hal.wait_tick(rt->hal.ctx);
        if (rrr_safety_driving(&rt->safety) == 0 && m->mode == RRR_MODE_RUNNING && !same)
            break;
    }
}

int sim_replay(const char *log_path)
{
    static replay_t r;
    rrr_run_info_t info;
    char *args = NULL;
    int acks;
    memset(&r, 0, sizeof r);
    sim_args_t a;
    int rc = load(log_path, &r, &info, &args, &acks);
    if (rc == 0)
        rc = recorded_config(log_path, args, &a);
    free(args);
    const long expect = rc == 0 ? lround(a.c.duration * rr_to_double(a.c.rt.tick_hz)) + 1 : 0;
    if (rc == 0 && a.lcm_every == 1 && (long)r.n < expect)
        rc = cli_fail("--replay %s: the log holds %zu of the run's %ld ticks (cut short: a full disk, a killed run?)",
                      log_path, r.n, expect);
    hal_joints_t *readings = rc == 0 ? calloc(r.n, sizeof *readings) : NULL;
    if (rc == 0 && !readings)
        rc = cli_fail("out of memory");
    if (rc) {
        free(r.msgs);
        return 2;
    }
    if (acks)
        fprintf(stderr, "rrr-sim: --replay: note: the log holds %d command acknowledgements; commands are not "
                        "replayed, so outputs may differ after the first\n", acks);
    for (size_t k = 0; k < r.n; k++) { /* the recorded HAL readings, tick by tick */
        const rrr_telemetry_t *m = &r.msgs[k];
        for (int i = 0; i < 3; i++) {
            readings[k].theta[i] = rr_from_double(m->theta[i]);
            readings[k].thetadot[i] = rr_from_double(m->hal_thetadot[i]);
            readings[k].counts[i] = m->counts[i];
        }
        readings[k].has_velocity = m->has_velocity;
        readings[k].rad_per_count = rr_from_double(m->rad_per_count);
    }
    static replay_hal_t rp;
    rp.readings = readings;
    rp.n = (long)r.n;
    rp.k = 0;
    rp.pwm_steps = a.c.hal.pwm_steps;
    rp.supply = a.c.hal.supply;
    rrr_config_t cfg = a.c.rt;
    cfg.check_compute_time = 0;
    /* the frames hold the readings in the joints' sense, the run's wiring applied already, and
     * its voltages in the joints' sense: replayed as wired the normal way */
    rrr_wiring_default(&cfg.wiring);
    rrr_hal_t hal = replay_hal_bind(&rp);
    static rrr_runtime_t rt;
    rrr_err_t e = rrr_runtime_init(&rt, &a.c.model, &cfg, &hal); /* the run's model: its --robot */
    real_t yhat0[6];
    for (int k = 0; k < 6; k++)
        yhat0[k] = rr_from_double(info.yhat0[k]);
    if (e == RRR_OK)
        e = a.c.kind == SCEN_IDLE ? rrr_runtime_set_estimate(&rt, yhat0) : rrr_runtime_start(&rt, &a.c.traj, yhat0);
    diff_t d = {0, 0, 0, 0};
    if (e == RRR_OK)
        compare(&rt, &rp, &r, &d);
    free(r.msgs);
    free(readings);
    if (e != RRR_OK)
        return cli_fail("--replay %s: the recorded configuration is refused: %s", log_path, rrr_strerror(e));
    if (d.differ == 0) {
        printf("replay: %zu ticks, outputs identical (voltages, estimate, mode, fault)\n", r.n);
        return 0;
    }
    printf("replay: %zu of %zu ticks differ, first at tick %zu; max |du| %.3g V, max |dyhat| %.3g\n", d.differ, r.n,
           d.first, d.max_du, d.max_dy);
    return 1;
}
