/* sim_replay.c - see sim_replay.h. */
#include "sim_replay.h"

#include <lcm/eventlog.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcm_io.h"
#include "replay_hal.h"
#include "sim_args.h"

typedef struct {
    rrr_telemetry_t *msgs;
    size_t n, cap;
} replay_t;

static int load(const char *path, replay_t *r, rrr_run_info_t *info, char *args, size_t args_len, int *acks)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) {
        fprintf(stderr, "rrr-sim: --replay %s: cannot open the log\n", path);
        return -1;
    }
    int have_info = 0;
    *acks = 0;
    for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != NULL; lcm_eventlog_free_event(ev)) {
        if (strcmp(ev->channel, RRR_CH_RUN_INFO) == 0 && !have_info) {
            if (rrr_run_info_t_decode(ev->data, 0, ev->datalen, info) >= 0) {
                snprintf(args, args_len, "%s", info->args);
                have_info = 1;
                char rt[16];
                snprintf(rt, sizeof rt, "%s", info->real_type);
                rrr_run_info_t_decode_cleanup(info);
                info->real_type = NULL;
                info->args = NULL;
                const char *mine = RR_TYPE_NAME;
                if (strcmp(rt, mine) != 0) {
                    fprintf(stderr, "rrr-sim: --replay %s: recorded with REAL=%s, this build is REAL=%s\n", path, rt,
                            mine);
                    lcm_eventlog_free_event(ev);
                    lcm_eventlog_destroy(log);
                    return -1;
                }
            }
        } else if (strcmp(ev->channel, RRR_CH_TELEMETRY) == 0) {
            if (r->n == r->cap) {
                r->cap = r->cap ? 2 * r->cap : 4096;
                r->msgs = realloc(r->msgs, r->cap * sizeof *r->msgs);
                if (!r->msgs) {
                    fprintf(stderr, "rrr-sim: out of memory\n");
                    exit(2);
                }
            }
            if (rrr_telemetry_t_decode(ev->data, 0, ev->datalen, &r->msgs[r->n]) >= 0)
                r->n++;
        } else if (strcmp(ev->channel, RRR_CH_ACK) == 0) {
            (*acks)++;
        }
    }
    lcm_eventlog_destroy(log);
    if (!have_info) {
        fprintf(stderr, "rrr-sim: --replay %s: no %s message (not a log of rrr-sim)\n", path, RRR_CH_RUN_INFO);
        return -1;
    }
    if (r->n == 0) {
        fprintf(stderr, "rrr-sim: --replay %s: no telemetry\n", path);
        return -1;
    }
    for (size_t k = 0; k < r->n; k++)
        if (r->msgs[k].seq != (int32_t)k) {
            fprintf(stderr, "rrr-sim: --replay %s: telemetry seq %d where %zu was expected (a decimated or lossy log "
                            "cannot be replayed)\n", path, r->msgs[k].seq, k);
            return -1;
        }
    return 0;
}

int sim_replay(const char *log_path)
{
    static replay_t r;
    rrr_run_info_t info;
    char args[4096];
    int acks;
    memset(&r, 0, sizeof r);
    if (load(log_path, &r, &info, args, sizeof args, &acks))
        return 2;
    /* the recorded arguments, re-read */
    char *argv[256];
    int argc = 0;
    argv[argc++] = "rrr-sim";
    for (char *save = NULL, *tok = strtok_r(args, " ", &save); tok && argc < 255; tok = strtok_r(NULL, " ", &save))
        argv[argc++] = tok;
    argv[argc] = NULL;
    sim_args_t a;
    if (sim_args_parse(&a, argc, argv) != 0) {
        sim_args_free(&a);
        fprintf(stderr, "rrr-sim: --replay %s: the recorded arguments do not parse\n", log_path);
        return 2;
    }
    sim_args_free(&a);
    if (a.c.kind == SCEN_OPENLOOP) {
        fprintf(stderr, "rrr-sim: --replay %s: an open-loop run has no firmware to replay\n", log_path);
        return 2;
    }
    if (acks)
        fprintf(stderr, "rrr-sim: --replay: note: the log holds %d command acknowledgements; commands are not "
                        "replayed, so outputs may differ after the first\n", acks);
    /* the recorded HAL readings, tick by tick */
    hal_joints_t *readings = calloc(r.n, sizeof *readings);
    if (!readings) {
        fprintf(stderr, "rrr-sim: out of memory\n");
        return 2;
    }
    for (size_t k = 0; k < r.n; k++) {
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
    rrr_config_t cfg = a.c.rt;
    cfg.check_compute_time = 0;
    rrr_hal_t hal = replay_hal_bind(&rp);
    static rrr_runtime_t rt;
    rrr_err_t e = rrr_runtime_init(&rt, &rrr_model_paper, &cfg, &hal);
    real_t yhat0[6];
    for (int k = 0; k < 6; k++)
        yhat0[k] = rr_from_double(info.yhat0[k]);
    if (e == RRR_OK)
        e = a.c.kind == SCEN_IDLE ? rrr_runtime_set_estimate(&rt, yhat0) : rrr_runtime_start(&rt, &a.c.traj, yhat0);
    if (e != RRR_OK) {
        fprintf(stderr, "rrr-sim: --replay %s: the recorded configuration is refused: %s\n", log_path, rrr_strerror(e));
        return 2;
    }
    size_t differ = 0, first = 0;
    double max_du = 0, max_dy = 0;
    for (size_t k = 0; k < r.n; k++) {
        rp.k = (long)k;
        rp.have_out = 0;
        rrr_runtime_tick(&rt);
        const rrr_telemetry_t *m = &r.msgs[k];
        int same = rp.have_out && m->mode == (int8_t)rp.out.mode && m->fault == (int8_t)rp.out.fault;
        for (int i = 0; i < 3; i++) {
            double du = fabs(rr_to_double(rp.out.u[i]) - m->u[i]);
            max_du = fmax(max_du, du);
            same = same && du == 0;
        }
        for (int i = 0; i < 6; i++) {
            double dy = fabs(rr_to_double(rp.out.yhat[i]) - m->yhat[i]);
            max_dy = fmax(max_dy, dy);
            same = same && dy == 0;
        }
        if (!same && differ++ == 0)
            first = k;
        rt.hal.wait_tick(rt.hal.ctx);
        if (rrr_safety_running(&rt.safety) == 0 && m->mode == RRR_MODE_RUNNING && !same)
            break;
    }
    free(r.msgs);
    free(readings);
    if (differ == 0) {
        printf("replay: %zu ticks, outputs identical (voltages, estimate, mode, fault)\n", r.n);
        return 0;
    }
    printf("replay: %zu of %zu ticks differ, first at tick %zu; max |du| %.3g V, max |dyhat| %.3g\n", differ, r.n, first,
           max_du, max_dy);
    return 1;
}
