/* board_hal.c - the HAL of an STM32F4 board (board_hal.h). Register names and bits: RM0090 (regs.h). */
#if defined(RRR_REAL_FIXED)
#error "the STM32F4 boards build with REAL=float or double (the fixed-point target is sim_hal/mcu/mps2_an385)"
#endif
#include "platform/stm32f4/board_hal.h"

#include "io/link.h"
#include "platform/stm32f4/regs.h"

static void bridges_off(void)
{
    TIM_CCR1(TIM1_BASE) = TIM_CCR2(TIM1_BASE) = TIM_CCR3(TIM1_BASE) = 0u;
    GPIO_BSRR(GPIOB_BASE) = 1u << (16 + 12); /* bridge enable low */
}

/* The tick's flag, and the output watchdog: a loop that has missed more boundaries than it may
 * while the bridges drive has stopped controlling them, and they go off now (as the simulated
 * sink's watchdog does), not when the loop comes back or the IWDG resets the chip (7 to 19 ms,
 * with the LSI's spread). */
void board_systick_isr(board_t *b)
{
    b->tick_flags++;
    if (b->driving && b->tick_flags > b->cut_after) {
        bridges_off();
        b->cut = 1;
        b->driving = 0;
    }
}

void board_usart2_isr(board_t *b)
{
    const uint32_t sr = USART_SR(USART2_BASE);
    if (sr & (1u << 3))
        b->uart_overruns++;             /* ORE: a byte arrived before the last was read */
    if (sr & ((1u << 5) | (1u << 3))) { /* RXNE or ORE: reading DR clears both */
        const uint8_t byte = (uint8_t)USART_DR(USART2_BASE);
        if (b->rx_head - b->rx_tail < sizeof b->rx) {
            b->rx[b->rx_head % sizeof b->rx] = byte;
            __atomic_signal_fence(__ATOMIC_RELEASE);
            b->rx_head++;
        } else {
            b->rx_overrun++;
        }
    }
    if ((sr & (1u << 7)) == 0u || (USART_CR1(USART2_BASE) & (1u << 7)) == 0u)
        return;
    if (b->tx_tail != b->tx_head) {
        __atomic_signal_fence(__ATOMIC_ACQUIRE); /* the head read before the bytes it publishes */
        USART_DR(USART2_BASE) = b->tx[b->tx_tail % sizeof b->tx];
        b->tx_tail++;
    } else {
        USART_CR1(USART2_BASE) &= ~(1u << 7); /* TXEIE off: nothing more to send */
    }
}

static void send_frame(board_t *b, uint8_t type, const uint8_t *pay, size_t len);

/* Joint i's index capture since the last tick (board_hal.h): CC3IF says an edge latched CNT in
 * CCR3, and reading CCR3 clears it. The capture is put on pos's scale as the counter is: TIM2's
 * 32-bit count is pos itself; TIM3's and TIM4's 16 bits extend by their wrap-safe difference to
 * this tick's CNT (cnt, pos[i]'s reading), for an edge within half their range of it (32768
 * counts, 3.3 motor turns of the paper's encoder: far more than a tick's motion). SR is read again after CCR3: CC3OF, an edge while CC3IF was still set
 * (one since the last tick, or one between the two reads, whose count CCR3 then holds), says
 * that more than one edge came; they count as 2, the fewest it can mean (the firmware judges the
 * last one's count, homing.h; an index once per motor turn gives two edges in a 1 ms tick only
 * above 60000 motor rpm, or from noise). CC3OF is cleared by writing it 0 (rc_w0: the 1s written leave
 * the other flags). */
static void index_read(board_t *b, int i, uint32_t tim, uint16_t cnt)
{
    if ((TIM_SR(tim) & TIM_SR_CC3IF) == 0u)
        return;
    const uint32_t ccr = TIM_CCR3(tim);
    const uint32_t over = TIM_SR(tim) & TIM_SR_CC3OF;
    b->index_count[i] = i == 0 ? (int32_t)ccr : b->pos[i] + (int16_t)(uint16_t)((uint16_t)ccr - cnt);
    b->index_edges[i] += over ? 2u : 1u;
    if (over)
        TIM_SR(tim) = ~TIM_SR_CC3OF;
}

static int op_read(void *ctx, hal_joints_t *j)
{
    board_t *b = ctx;
    b->pos[0] = (int32_t)TIM_CNT(TIM2_BASE);
    const uint16_t c3 = (uint16_t)TIM_CNT(TIM3_BASE), c4 = (uint16_t)TIM_CNT(TIM4_BASE);
    b->pos[1] += (int16_t)(uint16_t)(c3 - b->last16[0]); /* wrap-safe 16-bit difference */
    b->pos[2] += (int16_t)(uint16_t)(c4 - b->last16[1]);
    b->last16[0] = c3;
    b->last16[1] = c4;
    if (b->cfg.has_index) { /* after the counters: an edge latched since is a count or so ahead */
        index_read(b, 0, TIM2_BASE, 0u);
        index_read(b, 1, TIM3_BASE, c3);
        index_read(b, 2, TIM4_BASE, c4);
    }
    const real_t rpc = RR(6.28318530717958647692) / (real_t)b->cfg.counts_per_rev;
    for (int i = 0; i < 3; i++) {
        j->counts[i] = b->pos[i];
        /* the middle of the count's interval: an unbiased reading */
        j->theta[i] = ((real_t)(b->pos[i] - b->cfg.home_counts[i]) + RR(0.5)) * rpc;
        j->thetadot[i] = RR(0.0);
    }
    /* the index in counts as the counters give them (hal.h): the firmware takes the counts since
     * the edge, counts[i] - index_count[i], so home_counts, theta's offset, does not enter */
    for (int i = 0; i < 3; i++) {
        j->index_count[i] = b->index_count[i];
        j->index_edges[i] = b->index_edges[i];
    }
    j->has_index = b->cfg.has_index;
    j->has_velocity = 0;
    j->rad_per_count = rpc;
    return 0;
}

static void op_disable(void *ctx)
{
    board_t *b = ctx;
    b->driving = 0;
    bridges_off();
    b->cut = 0; /* the safe state the loop asked for: the output watchdog rearms */
}

static void pwm_set(int i, uint32_t duty)
{
    if (i == 0)
        TIM_CCR1(TIM1_BASE) = duty;
    else if (i == 1)
        TIM_CCR2(TIM1_BASE) = duty;
    else
        TIM_CCR3(TIM1_BASE) = duty;
}

static int op_write(void *ctx, const real_t u[3])
{
    board_t *b = ctx;
    if (b->cut)
        return HAL_E_WATCHDOG; /* off until the loop puts them in the safe state itself */
    int sat = 0;
    uint32_t duty[3];
    for (int i = 0; i < 3; i++) {
        if (!rr_isfinite(u[i])) {
            op_disable(ctx);
            return -1;
        }
        real_t d = rr_fabs(u[i]) / b->cfg.supply;
        if (d > RR(1.0)) {
            d = RR(1.0);
            sat = 1;
        }
        duty[i] = (uint32_t)(d * (real_t)PWM_ARR);
    }
    b->driving = 1; /* before the pins: SysTick may cut them from here on */
    for (int i = 0; i < 3; i++) {
        /* direction: PB0..PB2 high for negative voltage; on a reversal the duty goes to zero
         * first, so that no moment drives the old magnitude the new way */
        const uint8_t neg = u[i] < RR(0.0);
        if (neg != b->dir[i]) {
            pwm_set(i, 0u);
            GPIO_BSRR(GPIOB_BASE) = neg ? (1u << i) : (1u << (16 + i));
            b->dir[i] = neg;
        }
        pwm_set(i, duty[i]);
        const real_t a = (real_t)duty[i] * b->cfg.supply / (real_t)PWM_ARR; /* sim_hal.c: the same */
        b->u_out[i] = neg ? -a : a;
    }
    GPIO_BSRR(GPIOB_BASE) = 1u << 12; /* bridges enabled */
    if (b->cut) {                     /* SysTick cut them while they were being written */
        bridges_off();
        return HAL_E_WATCHDOG;
    }
    return sat;
}

static void op_applied(void *ctx, real_t u[3])
{
    const board_t *b = ctx;
    for (int i = 0; i < 3; i++)
        u[i] = b->u_out[i];
}

static uint64_t op_time(void *ctx)
{
    board_t *b = ctx;
    const uint32_t c = DWT_CYCCNT;
    if (c < b->cyc_last)
        b->cyc_hi++;
    b->cyc_last = c;
    const uint64_t cyc = ((uint64_t)b->cyc_hi << 32) | c;
    return cyc * 125u / 21u; /* 1e9 / 168e6 = 125 / 21 ns per cycle */
}

static int op_wait(void *ctx)
{
    board_t *b = ctx;
    while (b->tick_flags == 0u) /* until SysTick: the tick period stays exact */
        BOARD_IDLE();
    /* taken and cleared in one step (LDREX/STREX): a SysTick in between is not lost */
    const uint32_t flags = __atomic_exchange_n(&b->tick_flags, 0u, __ATOMIC_SEQ_CST);
    return (int)(flags - 1u); /* more than one flag: boundaries were missed */
}

static void op_telemetry(void *ctx, const struct rrr_telemetry_frame *f)
{
    board_t *b = ctx;
    if (b->frames++ % b->cfg.telemetry_every != 0u)
        return;
    uint8_t pay[LINK_MAX_PAYLOAD];
    send_frame(b, LINK_TELEMETRY, pay, link_put_telemetry(f, pay)); /* never blocks: a full ring drops, counted */
}

static void send_frame(board_t *b, uint8_t type, const uint8_t *pay, size_t len)
{
    uint8_t wire[LINK_MAX_WIRE];
    const size_t n = link_pack(type, b->tx_seq++, pay, len, wire, sizeof wire);
    if (sizeof b->tx - (b->tx_head - b->tx_tail) < n) {
        b->tx_dropped++;
        return;
    }
    for (size_t i = 0; i < n; i++)
        b->tx[(b->tx_head + i) % sizeof b->tx] = wire[i];
    __atomic_signal_fence(__ATOMIC_RELEASE); /* the bytes before the head that publishes them */
    b->tx_head += (uint32_t)n;
    USART_CR1(USART2_BASE) |= 1u << 7; /* TXEIE */
}

void board_commands(board_t *b, void *rt, rrr_err_t (*apply)(void *rt, const rrr_cmd_t *cmd))
{
    uint8_t type, pay[LINK_MAX_PAYLOAD];
    uint16_t seq;
    size_t len;
    while (b->rx_tail != b->rx_head) {
        __atomic_signal_fence(__ATOMIC_ACQUIRE);
        const uint8_t byte = b->rx[b->rx_tail % sizeof b->rx];
        b->rx_tail++;
        if (!link_rx_byte(&b->link_rx, byte, &type, &seq, pay, &len) || type != LINK_COMMAND)
            continue;
        rrr_cmd_t c;
        rrr_err_t e = link_get_command(pay, len, &c);
        if (e == RRR_OK)
            e = apply(rt, &c);
        link_ack_t a = {seq, (uint8_t)e};
        uint8_t ap[8];
        send_frame(b, LINK_ACK, ap, link_put_ack(&a, ap));
    }
}

static void op_kick(void *ctx)
{
    (void)ctx;
    IWDG_KR = 0xAAAAu;
}

rrr_hal_t board_hal_bind(board_t *b)
{
    rrr_hal_t h = {b, op_read, op_write, op_disable, op_time, op_wait, op_telemetry, op_kick, op_applied};
    return h;
}
