/*
 * rrr-bench - what one control tick costs on this host.
 *
 *   rrr-bench [--ticks N] [--law pd|pid|both] [--json]
 *
 * First records the HAL readings of the paper's scenario in simulation (encoder
 * sensing), then replays them through rrr_runtime_tick alone (no plant, a no-op
 * telemetry sink), N ticks in all, restarting the run when it ends, and times every
 * tick with the monotonic clock: median, 99th percentile and maximum nanoseconds.
 * Under valgrind --tool=callgrind --toggle-collect=rrr_runtime_tick the same
 * program gives instructions per tick.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "replay_hal.h"
#include "runtime/runtime.h"
#include "scenario.h"

typedef struct {
    hal_joints_t *r;
    long n;
} readings_t;

static void record_row(void *user, const scenario_row_t *row)
{
    readings_t *rd = user;
    const rrr_telemetry_frame_t *f = row->frame;
    hal_joints_t *j = &rd->r[rd->n++];
    for (int i = 0; i < 3; i++) {
        j->theta[i] = f->theta[i];
        j->thetadot[i] = f->hal_thetadot[i];
        j->counts[i] = f->counts[i];
    }
    j->has_velocity = f->has_velocity;
    j->rad_per_count = f->rad_per_count;
}

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Times n ticks of one scenario; fills median, p99, max [ns]. */
static int bench(scenario_kind_t kind, long n, double out[3], long *recorded)
{
    scenario_config_t c;
    scenario_default(&c, kind);
    static readings_t rd;
    rd.r = calloc(10000, sizeof *rd.r);
    rd.n = 0;
    scenario_hooks_t hooks = {record_row, NULL, &rd};
    scenario_result_t res;
    char err[200];
    if (!rd.r || scenario_run(&c, &res, &hooks, err, sizeof err)) {
        fprintf(stderr, "rrr-bench: %s\n", err);
        return -1;
    }
    static replay_hal_t rp;
    rp.readings = rd.r;
    rp.n = rd.n;
    rrr_hal_t hal = replay_hal_bind(&rp);
    rrr_config_t cfg = c.rt;
    cfg.check_compute_time = 0;
    static rrr_runtime_t rt;
    uint64_t *t = malloc(sizeof(uint64_t) * (size_t)n);
    if (!t)
        return -1;
    long done = 0;
    while (done < n) {
        rp.k = 0;
        if (rrr_runtime_init(&rt, &rrr_model_built, &cfg, &hal) != RRR_OK ||
            rrr_runtime_start(&rt, &c.traj, res.yhat0) != RRR_OK)
            return -1;
        for (; rp.k < rp.n && done < n; done++) {
            const uint64_t t0 = now_ns();
            rrr_runtime_tick(&rt);
            t[done] = now_ns() - t0;
            hal.wait_tick(hal.ctx);
        }
        if (rt.safety.fault != RRR_OK) {
            fprintf(stderr, "rrr-bench: the replayed run faulted: %s\n", rrr_strerror(rt.safety.fault));
            return -1;
        }
    }
    *recorded = rd.n; /* ticks the recording run made (they run rrr_runtime_tick too) */
    qsort(t, (size_t)n, sizeof *t, cmp_u64);
    out[0] = (double)t[n / 2];
    out[1] = (double)t[(long)(0.99 * (double)(n - 1))];
    out[2] = (double)t[n - 1];
    free(t);
    free(rd.r);
    return 0;
}

int main(int argc, char **argv)
{
    long n = 200000;
    int json = 0, which = 3;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--ticks") == 0 && i + 1 < argc)
            n = atol(argv[++i]);
        else if (strcmp(argv[i], "--json") == 0)
            json = 1;
        else if (strcmp(argv[i], "--law") == 0 && i + 1 < argc) {
            const char *l = argv[++i];
            which = strcmp(l, "pd") == 0 ? 1 : strcmp(l, "pid") == 0 ? 2 : 3;
        } else {
            fprintf(stderr, "usage: rrr-bench [--ticks N] [--law pd|pid|both] [--json]\n");
            return 2;
        }
    }
    if (n < 1)
        return 2;
    const char *real = RR_TYPE_NAME;
    double pd[3] = {0}, pid[3] = {0};
    long rpd = 0, rpid = 0;
    if ((which & 1) && bench(SCEN_PD, n, pd, &rpd))
        return 1;
    if ((which & 2) && bench(SCEN_PID, n, pid, &rpid))
        return 1;
    if (json)
        printf("{\"real\": \"%s\", \"ticks\": %ld, \"pd_ns\": [%.0f, %.0f, %.0f], \"pid_ns\": [%.0f, %.0f, %.0f], "
               "\"pd_recorded\": %ld, \"pid_recorded\": %ld}\n",
               real, n, pd[0], pd[1], pd[2], pid[0], pid[1], pid[2], rpd, rpid);
    else
        printf("host %s, %ld ticks: PD median %.0f ns, p99 %.0f, max %.0f; PID median %.0f ns, p99 %.0f, max %.0f\n",
               real, n, pd[0], pd[1], pd[2], pid[0], pid[1], pid[2]);
    return 0;
}
