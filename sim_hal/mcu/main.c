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
 * integration is outside the tick), then "OK" or "FAIL".
 */
#include <stdint.h>
#include <string.h>

#include "mcu/mcu_plant_hal.h"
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

int main(void)
{
    rrr_paper_scenario_t pd, pid; /* firmware/runtime/paper.h */
    rrr_paper_scenario(0, &pd);
    rrr_paper_scenario(1, &pid);
    int bad = run("pd", &pd, pd.duration) != 0;
    bad |= run("pid", &pid, 1.5) != 0; /* a shorter circle: the emulator is slow */
    semihost_puts(bad ? "FAIL\n" : "OK\n");
    semihost_exit(bad);
    return 0;
}
