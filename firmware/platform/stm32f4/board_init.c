/* board_init.c - an F4 board's start-up (board_hal.h): the safe pin states first, the reset
 * cause, the clocks, the pins, timers, USART, SysTick and watchdog. Run once: built for size.
 * Register names and bits: RM0090 (regs.h). */
#if defined(RRR_REAL_FIXED)
#error "the STM32F4 boards build with REAL=float or double (the fixed-point target is sim_hal/mcu/mps2_an385)"
#endif
#include "platform/stm32f4/board_hal.h"

#include "io/link.h"
#include "platform/stm32f4/regs.h"

/* A ready flag within a bounded wait (on the 16 MHz HSI: about 100 ms; HSE start-up is 2 ms). */
static int wait_set(uint32_t addr, uint32_t mask, uint32_t want)
{
    for (uint32_t n = 0; n < 1000000u; n++)
        if ((REG32(addr) & mask) == want)
            return 0;
    return -1;
}

static int clocks_168mhz(const board_desc_t *d)
{
    if (d->hse_bypass)
        RCC_CR |= 1u << 18;                             /* HSEBYP: an external clock, before HSEON */
    RCC_CR |= 1u << 16;                                 /* HSEON */
    if (wait_set(RCC_BASE + 0x00u, 1u << 17, 1u << 17)) /* RCC_CR HSERDY: a dead crystal stops here */
        return -1;
    FLASH_ACR = 5u | (1u << 8) | (1u << 9) | (1u << 10); /* 5 wait states, prefetch, I- and D-cache */
    /* PLLM = HSE / 2 MHz, PLLN 168 (VCO 336 MHz), PLLP /2 (bits 17:16 = 00), PLLSRC HSE, PLLQ 7:
     * 168 MHz core, 48 MHz USB */
    const uint32_t fields = 0x3Fu | (0x1FFu << 6) | (3u << 16) | (1u << 22) | (15u << 24); /* the rest kept */
    RCC_PLLCFGR = (RCC_PLLCFGR & ~fields) | (d->hse_hz / 2000000u) | (168u << 6) | (1u << 22) | (7u << 24);
    RCC_CR |= 1u << 24;                                 /* PLLON */
    if (wait_set(RCC_BASE + 0x00u, 1u << 25, 1u << 25)) /* RCC_CR PLLRDY */
        return -1;
    /* AHB /1 (HPRE = 0000), APB1 /4 (42 MHz), APB2 /2 (84 MHz), system clock from the PLL (SW = 10) */
    RCC_CFGR = (5u << 10) | (4u << 13) | 2u;
    return wait_set(RCC_BASE + 0x08u, 3u << 2, 2u << 2); /* RCC_CFGR SWS = PLL */
}

static void pin_pull(uint32_t port, uint32_t pin, uint32_t pupd) /* 01 up, 10 down */
{
    GPIO_PUPDR(port) = (GPIO_PUPDR(port) & ~(3u << (2 * pin))) | (pupd << (2 * pin));
}

static void pin_af(uint32_t port, uint32_t pin, uint32_t af)
{
    GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2 * pin))) | (2u << (2 * pin));
    if (pin < 8)
        GPIO_AFRL(port) = (GPIO_AFRL(port) & ~(15u << (4 * pin))) | (af << (4 * pin));
    else
        GPIO_AFRH(port) = (GPIO_AFRH(port) & ~(15u << (4 * (pin - 8)))) | (af << (4 * (pin - 8)));
}

static void pin_out(uint32_t port, uint32_t pin)
{
    GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2 * pin))) | (1u << (2 * pin));
}

static void encoder_timer(uint32_t tim, uint32_t arr)
{
    TIM_SMCR(tim) = 3u;                                       /* SMS = 011: encoder mode 3 */
    TIM_CCMR1(tim) = 1u | (1u << 8) | (3u << 4) | (3u << 12); /* CC1S = CC2S = TI, input filter 3 */
    TIM_CCER(tim) = 0u;                                       /* rising polarity on both */
    TIM_ARR(tim) = arr;
    TIM_CNT(tim) = 0u;
    TIM_CR1(tim) = 1u; /* CEN */
}


void board_pins_safe(void)
{
    /* the bridge enable PB12 driven low, with its pull-down, and pull-downs on the PWM pins
     * PA8..10 until TIM1 drives them (on the HSI, before any clock set-up) */
    RCC_AHB1ENR |= (1u << 0) | (1u << 1); /* GPIOA, GPIOB */
    GPIO_BSRR(GPIOB_BASE) = 1u << (16 + 12);
    pin_pull(GPIOB_BASE, 12, 2u);
    GPIO_MODER(GPIOB_BASE) = (GPIO_MODER(GPIOB_BASE) & ~(3u << 24)) | (1u << 24);
    for (uint32_t pin = 8; pin <= 10; pin++)
        pin_pull(GPIOA_BASE, pin, 2u);
}

/* The index on channel 3 (board_hal.h): CC3S = 01 (IC3 on TI3), the encoder inputs' filter
 * (IC3F = 0011: 8 samples at fCK_INT), the rising edge (CC3P = CC3NP = 0), the capture enabled
 * (CC3E); the flags cleared (rc_w0). CH3 is the timer's own: encoder mode counts on TI1 and TI2
 * alone and leaves CH3 and CH4 free to capture CNT (RM0090, the encoder interface mode). */
static void index_capture(uint32_t tim)
{
    TIM_CCMR2(tim) = 1u | (3u << 4);
    TIM_CCER(tim) |= 1u << 8;
    TIM_SR(tim) = 0u;
}

/* Encoders: TIM2 AF1 on PA0/PA1, TIM3 AF2 on PA6/PA7, TIM4 AF2 on PB6/PB7; the counters start
 * at zero where the robot stands (a jig's pose, or anywhere for a robot that homes). With the
 * index (has_index): TIM2_CH3 AF1 on PB10, TIM3_CH3 AF2 on PC8, TIM4_CH3 AF2 on PB8. */
static void encoders_init(board_t *b)
{
    pin_af(GPIOA_BASE, 0, 1);
    pin_af(GPIOA_BASE, 1, 1);
    pin_af(GPIOA_BASE, 6, 2);
    pin_af(GPIOA_BASE, 7, 2);
    pin_af(GPIOB_BASE, 6, 2);
    pin_af(GPIOB_BASE, 7, 2);
    encoder_timer(TIM2_BASE, 0xFFFFFFFFu);
    encoder_timer(TIM3_BASE, 0xFFFFu);
    encoder_timer(TIM4_BASE, 0xFFFFu);
    for (int i = 0; i < 3; i++) {
        b->pos[i] = 0;
        b->index_count[i] = 0; /* no edge yet: a reset capture register's 0 */
        b->index_edges[i] = 0u;
    }
    if (b->cfg.has_index) {
        RCC_AHB1ENR |= 1u << 2; /* GPIOC */
        pin_af(GPIOB_BASE, 10, 1);
        pin_af(GPIOC_BASE, 8, 2);
        pin_af(GPIOB_BASE, 8, 2);
        index_capture(TIM2_BASE);
        index_capture(TIM3_BASE);
        index_capture(TIM4_BASE);
    }
    TIM_CNT(TIM2_BASE) = 0u;
    b->last16[0] = (uint16_t)TIM_CNT(TIM3_BASE);
    b->last16[1] = (uint16_t)TIM_CNT(TIM4_BASE);
}

/* Bridges: TIM1 CH1..3 AF1 on PA8..PA10, PWM mode 1, center-aligned mode 1; the directions on
 * PB0..PB2 and the enable on PB12, disabled. */
static void bridges_init(board_t *b)
{
    pin_af(GPIOA_BASE, 8, 1);
    pin_af(GPIOA_BASE, 9, 1);
    pin_af(GPIOA_BASE, 10, 1);
    GPIO_BSRR(GPIOB_BASE) = (1u << 16) | (1u << 17) | (1u << 18); /* directions: positive */
    pin_out(GPIOB_BASE, 0);
    pin_out(GPIOB_BASE, 1);
    pin_out(GPIOB_BASE, 2);
    for (int i = 0; i < 3; i++) {
        b->dir[i] = 0;
        b->u_out[i] = 0.0f;
    }
    pin_out(GPIOB_BASE, 12);
    GPIO_BSRR(GPIOB_BASE) = 1u << (16 + 12); /* bridges disabled */
    TIM_PSC(TIM1_BASE) = 0u;
    TIM_ARR(TIM1_BASE) = PWM_ARR;
    /* OC1M = OC2M = OC3M = 110 (PWM mode 1) without preload: a duty takes effect when written, with
     * its direction pin, not at the next update event (a preloaded duty drove the old magnitude
     * in the new direction for up to half a period) */
    TIM_CCMR1(TIM1_BASE) = (6u << 4) | (6u << 12);
    TIM_CCMR2(TIM1_BASE) = 6u << 4;
    TIM_CCER(TIM1_BASE) = (1u << 0) | (1u << 4) | (1u << 8); /* CC1E, CC2E, CC3E */
    TIM_CCR1(TIM1_BASE) = TIM_CCR2(TIM1_BASE) = TIM_CCR3(TIM1_BASE) = 0u;
    TIM_BDTR(TIM1_BASE) = 1u << 15;                  /* MOE */
    TIM_EGR(TIM1_BASE) = 1u;                         /* UG: load the preloads */
    TIM_CR1(TIM1_BASE) = (1u << 5) | (1u << 7) | 1u; /* CMS = 01, ARPE, CEN */
}

/* Telemetry out and commands in: USART2 TX/RX AF7 on PA2/PA3, 2 Mbaud from 42 MHz (USARTDIV
 * 1.3125 = 0x15), the receive interrupt on. */
static void serial_init(board_t *b)
{
    pin_af(GPIOA_BASE, 2, 7);
    pin_af(GPIOA_BASE, 3, 7);
    pin_pull(GPIOA_BASE, 3, 1u); /* RX pulled up: an unplugged line reads idle, not junk */
    USART_BRR(USART2_BASE) = 0x15u;
    USART_CR1(USART2_BASE) = (1u << 13) | (1u << 3) | (1u << 2) | (1u << 5); /* UE, TE, RE, RXNEIE */
    b->rx_head = b->rx_tail = b->rx_overrun = 0;
    link_rx_init(&b->link_rx);
    NVIC_ISER(IRQ_USART2 / 32u) = 1u << (IRQ_USART2 % 32u);
}

/* The DWT cycle counter (time_ns) [ARMv7-M C1.8], the SysTick tick at the highest configurable
 * priority, and the watchdog: LSI 32 kHz / 4 = 8 kHz, reload 80: about 10 ms without a kick resets. */
static void timing_init(const board_config_t *cfg)
{
    DEMCR |= 1u << 24;
    DWT_CYCCNT = 0u;
    DWT_CTRL |= 1u;
    SYST_RVR = BOARD_CORE_HZ / cfg->tick_hz - 1u;
    SYST_CVR = 0u;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu);
    SYST_CSR = 7u; /* ENABLE, TICKINT, CLKSOURCE */
    RCC_CSR |= 1u;
    IWDG_KR = 0xCCCCu;
    board_watchdog_period(0);
}

/* The watchdog's period: about 10 ms (LSI / 4, reload 80), or while a sector erase stalls the
 * core (its code is fetched from the flash being erased: up to 2 s for 128 KiB, DS8626 table
 * 42) about 8 s (LSI / 64, reload 4095; 5.6 s at the LSI's fastest, 47 kHz). The reload waits until the new
 * values reached the watchdog's clock domain (PVU, RVU: a few LSI cycles), so that it reloads
 * the new period, not the old. */
void board_watchdog_period(int erase)
{
    IWDG_KR = 0x5555u;
    IWDG_PR = erase ? 4u : 0u;
    IWDG_RLR = erase ? 4095u : 80u;
    for (uint32_t n = 0; n < 100000u && (IWDG_SR & 3u); n++) {
    }
    IWDG_KR = 0xAAAAu;
}

int board_init(board_t *b, const board_desc_t *d, const board_config_t *cfg)
{
    board_pins_safe(); /* first (again, if main did it already: it costs nothing) */
    /* why the board started (a watchdog, a brown-out, the reset pin, or power-on), then cleared */
    b->reset_flags = RCC_CSR & 0xFF000000u;
    RCC_CSR |= 1u << 24; /* RMVF */
    /* a debugger's halt stops the drive: TIM1, the encoder timers and the watchdog freeze */
    DBGMCU_CR |= 1u << 0;
    DBGMCU_APB1_FZ |= (1u << 0) | (1u << 1) | (1u << 2) | (1u << 12);
    DBGMCU_APB2_FZ |= 1u << 0;
    b->uart_overruns = 0;
    b->cfg = *cfg;
    b->tick_flags = 0;
    b->cut_after = 1u; /* missed_max 0 until main says otherwise */
    b->driving = b->cut = 0;
    b->tx_head = b->tx_tail = 0;
    b->tx_dropped = b->frames = 0;
    b->tx_seq = 0;
    b->cyc_hi = b->cyc_last = 0;
    if (clocks_168mhz(d))
        return -1;
    RCC_APB1ENR |= (1u << 0) | (1u << 1) | (1u << 2) | (1u << 17); /* TIM2, TIM3, TIM4, USART2 */
    RCC_APB2ENR |= 1u << 0;                                        /* TIM1 */
    encoders_init(b);
    bridges_init(b);
    serial_init(b);
    timing_init(cfg);
    return 0;
}
