/*
 * main.c - the control loop on an emulated MCU (QEMU: the STM32F405 of netduinoplus2 in
 * float, or the Cortex-M3 of mps2-an385 in fixed point),
 * closed around the plant running on the MCU. Runs the PD scenario (3 s) and a
 * shorter circle (1.5 s), prints the platform's path every 10 ms and the
 * instructions each tick took (the board's counter under -icount shift=0), then exits QEMU with
 * the result through semihosting.
 *
 * Output lines: "P <scenario> <t_ms> <x_um> <y_um> <phi_urad>", then
 * "I <scenario> <min> <median> <max> stages <min> <median> <max>" (instructions per tick:
 * the whole rrr_runtime_tick, then its estimator + trajectory + law stages; the plant's
 * integration is outside the tick), then
 * "C check <min> <median> <max> ticks <n> sweep <max> follow <max>" (instructions per tick of
 * homing's path check, homing_path.h, over the n ticks it took on the referenced robot's homing
 * path from the PD start, and the worst tick of its sweep of the start's solutions and of their
 * following), then "OK" or "FAIL".
 */
#include <stdint.h>
#include <string.h>

#include "mcu/mcu_plant_hal.h"
#include "robot/kinematics.h"
#include "runtime/homing_path.h"
#include "runtime/paper.h"
#include "runtime/runtime.h"
#include "platform/cortex_m/semihost.h"

static mcu_plant_t sim;
static rrr_runtime_t rt;
static uint32_t counts[5001], stages[5001];

static char *put_int(char *p, long long v)
{
    char tmp[24];
    int n = 0;
    unsigned long long u = v < 0 ? (unsigned long long)(-v) : (unsigned long long)v;
    do {
        tmp[n++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u);
    if (v < 0)
        *p++ = '-';
    while (n)
        *p++ = tmp[--n];
    return p;
}

static char *put_str(char *p, const char *s)
{
    while (*s)
        *p++ = *s++;
    return p;
}

static long long rnd(double v) { return (long long)(v < 0 ? v - 0.5 : v + 0.5); }

static void sort_u32(uint32_t *a, int n)
{
    for (int i = 1; i < n; i++) { /* insertion sort: n is a few thousand, once */
        uint32_t v = a[i];
        int j = i - 1;
        while (j >= 0 && a[j] > v) {
            a[j + 1] = a[j];
            j--;
        }
        a[j + 1] = v;
    }
}

static int run(const char *name, const rrr_paper_scenario_t *sc, double seconds)
{
    const double *x0 = sc->x0, *est_err = sc->est_init_error;
    const rrr_traj_spec_t *spec = &sc->traj;
    if (mcu_plant_init(&sim, x0, 1e-3, 1e-3))
        return -1;
    rrr_hal_t hal = mcu_plant_bind(&sim);
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    cfg.law = (rrr_law_t)sc->law;
    cfg.check_compute_time = 0; /* the clock counts instructions here */
    real_t yhat0[6];
    for (int k = 0; k < 6; k++)
        yhat0[k] = rr_from_double(plant_q(&sim.plant)[3 + k] + est_err[k]);
    if (rrr_runtime_init(&rt, &rrr_model_built, &cfg, &hal) != RRR_OK || rrr_runtime_start(&rt, spec, yhat0) != RRR_OK)
        return -1;
    const int n = (int)(seconds * 1000.0 + 0.5);
    char line[128];
    for (int k = 0; k <= n; k++) {
        if (k % 10 == 0) {
            const double *q = plant_q(&sim.plant);
            char *p = put_str(line, "P ");
            p = put_str(p, name);
            *p++ = ' ';
            p = put_int(p, k);
            *p++ = ' ';
            p = put_int(p, rnd(q[6] * 1e6));
            *p++ = ' ';
            p = put_int(p, rnd(q[7] * 1e6));
            *p++ = ' ';
            p = put_int(p, rnd(q[8] * 1e6));
            *p++ = '\n';
            *p = '\0';
            semihost_puts(line);
        }
        if (k == n)
            break;
        const uint32_t i0 = mcu_instructions();
        rrr_runtime_tick(&rt);
        counts[k] = mcu_instructions() - i0;
        stages[k] = rt.stage_ns[1] + rt.stage_ns[2] + rt.stage_ns[3]; /* estimator + trajectory + law */
        if (k == n / 2) {                                             /* one tick's breakdown */
            char *q = put_str(line, "S ");
            q = put_str(q, name);
            for (int st = 0; st < 4; st++) {
                *q++ = ' ';
                q = put_int(q, rt.stage_ns[st]);
            }
            *q++ = '\n';
            *q = '\0';
            semihost_puts(line);
        }
        if (rt.hal.wait_tick(rt.hal.ctx) < 0 || rt.safety.fault != RRR_OK)
            return -1;
    }
    sort_u32(counts, n);
    sort_u32(stages, n);
    char *p = put_str(line, "I ");
    p = put_str(p, name);
    *p++ = ' ';
    p = put_int(p, counts[0]);
    *p++ = ' ';
    p = put_int(p, counts[n / 2]);
    *p++ = ' ';
    p = put_int(p, counts[n - 1]);
    p = put_str(p, " stages ");
    p = put_int(p, stages[0]);
    *p++ = ' ';
    p = put_int(p, stages[n / 2]);
    *p++ = ' ';
    p = put_int(p, stages[n - 1]);
    *p++ = '\n';
    *p = '\0';
    semihost_puts(line);
    return 0;
}

/* Homing's path check (homing_path.h) as the CHECK step runs it, a call a tick: the trace of
 * robots/paper-referenced.yaml's homing from the PD start (each joint at its homing speed, 0.2,
 * 0.1 and 0.12 rad/s, to its home stop, 1.5, -3.15 and 0.0 rad, then all to the index angles,
 * 1.7513, -2.9301, -0.2827, where homing parks), fed through rrr_homing_trace_add at a 1 ms tick
 * as homing feeds it. The readings are the joint angles (offsets 0), the end where following the
 * start's pose along the trace puts the platform. Prints the instructions per tick. */
static rrr_homing_trace_t trace;
static rrr_homing_path_t path;

static int check_path(void)
{
    const rrr_model_t *m = &rrr_model_built;
    const real_t x0[3] = {RR(0.36), RR(0.38), RR(0.2)};
    const real_t v[3] = {RR(-0.2), RR(-0.1), RR(0.12)}, stop[3] = {RR(1.5), RR(-3.15), RR(0.0)};
    const real_t park[3] = {RR(1.7513), RR(-2.9301), RR(-0.2827)}, h = RR(1e-3);
    rrr_ik_t ik;
    if (rrr_kin_ik(m, x0, 0, 0, &ik) != RRR_OK)
        return -1;
    real_t th[3] = {ik.theta[0], ik.theta[1], ik.theta[2]};
    real_t y[RRR_NY] = {ik.beta[0], ik.beta[1], ik.beta[2], x0[0], x0[1], x0[2]}, prev[3];
    rrr_homing_trace_start(&trace, th);
    for (int leg = 0; leg < 2; leg++) /* to the stops, then to the index */
        for (int moving = 1; moving;) {
            moving = 0;
            for (int i = 0; i < 3; i++) {
                const real_t to = leg == 0 ? stop[i] : park[i], dir = leg == 0 ? v[i] : rr_neg(v[i]);
                const real_t left = rr_sub(to, th[i]), stepped = rr_mul(dir, h);
                prev[i] = th[i];
                if ((stepped > RR(0.0)) == (left > RR(0.0)) && rr_fabs(left) > rr_fabs(stepped)) {
                    th[i] = rr_add(th[i], stepped);
                    moving = 1;
                } else {
                    th[i] = to;
                }
            }
            rrr_homing_trace_add(&trace, th, !moving && leg == 1);
            if (rrr_kin_follow_clear(m, prev, th, y, 4, RRR_HOMING_SING_MIN) != RRR_OK)
                return -1;
        }
    const real_t offset[3] = {RR(0.0), RR(0.0), RR(0.0)};
    rrr_homing_path_start(&path);
    int n = 0;
    rrr_err_t err = RRR_E__COUNT;
    uint32_t worst[2] = {0, 0}; /* the sweep's worst tick, the following's */
    while (err == RRR_E__COUNT && n < 5000) {
        const int following = path.phase != 0;
        const uint32_t i0 = mcu_instructions();
        err = rrr_homing_path_update(&path, &trace, m, offset, y);
        counts[n] = mcu_instructions() - i0;
        worst[following] = counts[n] > worst[following] ? counts[n] : worst[following];
        n++;
    }
    if (err != RRR_OK)
        return -1;
    sort_u32(counts, n);
    char line[128];
    char *p = put_str(line, "C check ");
    p = put_int(p, counts[0]);
    *p++ = ' ';
    p = put_int(p, counts[n / 2]);
    *p++ = ' ';
    p = put_int(p, counts[n - 1]);
    p = put_str(p, " ticks ");
    p = put_int(p, n);
    p = put_str(p, " sweep ");
    p = put_int(p, worst[0]);
    p = put_str(p, " follow ");
    p = put_int(p, worst[1]);
    *p++ = '\n';
    *p = '\0';
    semihost_puts(line);
    return 0;
}

int main(void)
{
    rrr_paper_scenario_t pd, pid; /* firmware/runtime/paper.h */
    rrr_paper_scenario(0, &pd);
    rrr_paper_scenario(1, &pid);
    int bad = run("pd", &pd, pd.duration) != 0;
    bad |= run("pid", &pid, 1.5) != 0; /* a shorter circle: the emulator is slow */
    bad |= check_path() != 0;
    semihost_puts(bad ? "FAIL\n" : "OK\n");
    semihost_exit(bad);
    return 0;
}
