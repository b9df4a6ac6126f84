/*
 * main.c - the cross-built control loop on the emulated STM32F405, with its
 * encoders and bridges on the bench link (firmware/io/hal_link.h) over USART2: the
 * bench plant (rrr-hil-plant) answers through a QEMU chardev. Runs the PD scenario
 * for 3 s, prints the link's counters through semihosting and exits QEMU.
 */
#include <stdint.h>
#include <string.h>

#include "runtime/paper.h"
#include "platform/cortex_m/semihost.h"
#include "platform/stm32f4/regs.h"
#include "io/hal_link.h"
#include "runtime/runtime.h"

static uint32_t t_hi, t_last;

/* TIM2 counts virtual nanoseconds (QEMU's timer clock; one per instruction at -icount shift=0). */
static uint64_t port_time(void *ctx)
{
    (void)ctx;
    const uint32_t c = TIM_CNT(TIM2_BASE);
    if (c < t_last)
        t_hi++;
    t_last = c;
    return ((uint64_t)t_hi << 32) | c;
}

static int port_write(void *ctx, const uint8_t *p, size_t n)
{
    (void)ctx;
    for (size_t i = 0; i < n; i++) {
        while (!(USART_SR(USART2_BASE) & (1u << 7))) { /* TXE */
        }
        USART_DR(USART2_BASE) = p[i];
    }
    return 0;
}

static int port_read(void *ctx, uint8_t *p, size_t cap)
{
    (void)ctx;
    size_t n = 0;
    while (n < cap && (USART_SR(USART2_BASE) & (1u << 5))) /* RXNE */
        p[n++] = (uint8_t)USART_DR(USART2_BASE);
    return (int)n;
}

static char *put_u(char *p, uint32_t v)
{
    char t[12];
    int n = 0;
    do {
        t[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    while (n)
        *p++ = t[--n];
    return p;
}

static char *put_s(char *p, const char *s)
{
    while (*s)
        *p++ = *s++;
    return p;
}

static hal_link_t link;
static rrr_runtime_t rt;

int main(void)
{
    RCC_APB1ENR |= (1u << 0) | (1u << 17); /* TIM2, USART2 */
    TIM_PSC(TIM2_BASE) = 0u;
    TIM_ARR(TIM2_BASE) = 0xFFFFFFFFu;
    TIM_EGR(TIM2_BASE) = 1u;
    TIM_CR1(TIM2_BASE) = 1u;
    USART_CR1(USART2_BASE) = (1u << 13) | (1u << 3) | (1u << 2); /* UE, TE, RE */

    link_port_t port = {0, port_write, port_read, port_time};
    hal_link_config_t lc = {100000, {0, 0, 0}, 10000000000ull, 0u};
    if (hal_link_init(&link, &lc, &port) != RRR_OK)
        return 1; /* a constant configuration: never */
    rrr_hal_t hal = hal_link_bind(&link);

    rrr_paper_scenario_t paper; /* firmware/runtime/paper.h: the PD scenario */
    rrr_paper_scenario(0, &paper);
    real_t x0[3];
    for (int i = 0; i < 3; i++)
        x0[i] = rr_from_double(paper.x0[i]);
    rrr_ik_t ik;
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    cfg.check_compute_time = 0;
    const rrr_traj_spec_t pd = paper.traj;
    real_t yhat0[6];
    if (rrr_kin_ik(&rrr_model_built, x0, 0, 0, &ik) != RRR_OK)
        semihost_exit(2);
    for (int i = 0; i < 3; i++) {
        yhat0[i] = ik.beta[i] + rr_from_double(paper.est_init_error[i]);
        yhat0[3 + i] = x0[i] + rr_from_double(paper.est_init_error[3 + i]);
    }
    if (rrr_runtime_init(&rt, &rrr_model_built, &cfg, &hal) != RRR_OK || rrr_runtime_start(&rt, &pd, yhat0) != RRR_OK)
        semihost_exit(2);
    if (hal.wait_tick(hal.ctx) < 0) /* the first frame: up to 10 s */
        semihost_exit(3);
    link.cfg.timeout_ns = 200000000ull;                  /* then 200 ms of silence is a failed tick source */
    const int nt = (int)(paper.duration * 1000.0 + 0.5); /* at 1 kHz */
    for (int n = 0; n <= nt; n++) {
        rrr_runtime_tick(&rt);
        if (n == nt)
            break;
        if (rrr_runtime_boundary(&rt, hal.wait_tick(hal.ctx)) != RRR_OK)
            break;
    }
    char line[200], *p = put_s(line, "hil-board(m4): ticks ");
    p = put_u(p, rt.tick);
    p = put_s(p, ", frames ");
    p = put_u(p, link.rx.frames);
    p = put_s(p, ", bad ");
    p = put_u(p, link.rx.bad);
    p = put_s(p, ", lost ");
    p = put_u(p, link.rx.lost);
    p = put_s(p, ", fault ");
    p = put_u(p, (uint32_t)rt.safety.fault);
    p = put_s(p, "\n");
    *p = '\0';
    semihost_puts(line);
    semihost_exit(rt.safety.fault == RRR_OK ? 0 : 1);
    return 0;
}
