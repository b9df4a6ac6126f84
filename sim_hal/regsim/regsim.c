/* regsim.c - the STM32F405 board's code run on the host against simulated registers (regsim.h). */
#include "regsim/regsim.h"

#include <math.h>
#include <string.h>

regsim_t regsim;
void (*regsim_systick_handler)(void);
void (*regsim_usart2_handler)(void);
void (*regsim_fault_handler)(void);
void (*regsim_exit)(int why);
void (*regsim_idle_hook)(void);
void (*regsim_after_tick_hook)(void);

void regsim_after_tick(void)
{
    if (regsim_after_tick_hook)
        regsim_after_tick_hook();
}

#define CORE_HZ 168e6
#define UART_BYTES_PER_S 200000.0 /* 2 Mbaud, 10 bits a byte */
#define DR_IDLE 0x100u            /* in DR when nothing was written: the board writes bytes only */

static void bridge_voltages(double u[3]);

/* ---- the register file: one 1 KiB block per peripheral, gated by an RCC enable bit ---- */
enum {
    B_RCC,
    B_FLASH,
    B_GPIOA,
    B_GPIOB,
    B_GPIOC,
    B_TIM1,
    B_TIM2,
    B_TIM3,
    B_TIM4,
    B_USART2,
    B_IWDG,
    B_SCS,
    B_DWT,
    B_DBGMCU,
    B_N
};
static const struct {
    uint32_t base, size;
    const char *name;
    int enr; /* -1: always clocked; else the RCC register offset of its enable bit */
    uint32_t bit;
} BLK[B_N] = {
    {0x40023800u, 0x400u, "RCC", -1, 0},           {0x40023C00u, 0x400u, "FLASH", -1, 0},
    {0x40020000u, 0x400u, "GPIOA", 0x30, 1u << 0}, {0x40020400u, 0x400u, "GPIOB", 0x30, 1u << 1},
    {0x40020800u, 0x400u, "GPIOC", 0x30, 1u << 2}, {0x40010000u, 0x400u, "TIM1", 0x44, 1u << 0},
    {0x40000000u, 0x400u, "TIM2", 0x40, 1u << 0},  {0x40000400u, 0x400u, "TIM3", 0x40, 1u << 1},
    {0x40000800u, 0x400u, "TIM4", 0x40, 1u << 2},  {0x40004400u, 0x400u, "USART2", 0x40, 1u << 17},
    {0x40003000u, 0x400u, "IWDG", -1, 0},          {0xE000E000u, 0x1000u, "SCS", -1, 0},
    {0xE0001000u, 0x100u, "DWT", -1, 0},           {0xE0042000u, 0x100u, "DBGMCU", -1, 0},
};
static uint32_t mem[B_N][0x400];
static uint32_t dummy;
/* the configuration's flash sectors (kept across power cycles) and the word being programmed */
static uint8_t flash_mem[2][REGSIM_FLASH_SECTOR];
static int flash_ready;
/* The F4's sector map [RM0090 3.3, RM0390 3.3]: sectors 0..3 of 16 KiB from 0x08000000, 4 of
 * 64 KiB, then 128 KiB each. */
static uint32_t sector_base(uint32_t n)
{
    return n < 4u ? 0x08000000u + n * 0x4000u : n == 4u ? 0x08010000u : 0x08020000u + (n - 5u) * 0x20000u;
}
static uint32_t sector_size(uint32_t n) { return n < 4u ? 0x4000u : n == 4u ? 0x10000u : 0x20000u; }
#define FLASH_BASE sector_base(regsim.cfg.flash_sector)
#define FLASH_SECTOR sector_size(regsim.cfg.flash_sector) /* the configuration's sectors' size */
#define FLASH_IDLE 0xFFFFFFFFu /* in the latch when nothing is being programmed: a no-op anyway */
static uint32_t flash_latch = FLASH_IDLE;

#define R(b, off) mem[b][(off) / 4u]
static const int ENC_TIM[3] = {B_TIM2, B_TIM3, B_TIM4};

/* The first error's text: fmt with "%s" for a, "%08x" or "%u" for v (the tree under firmware/
 * stays without stdio, emulation targets included). */
static void error(unsigned *count, const char *fmt, const char *a, uint32_t v)
{
    if ((*count)++ != 0 || regsim.first_error[0] != '\0')
        return;
    char *o = regsim.first_error, *const end = o + sizeof regsim.first_error - 1;
    while (*fmt && o < end) {
        if (fmt[0] == '%' && fmt[1] == 's') {
            for (const char *q = a; *q && o < end; q++)
                *o++ = *q;
            fmt += 2;
        } else if (fmt[0] == '%' && fmt[1] == 'u') {
            char d[10];
            int n = 0;
            uint32_t x = v;
            do
                d[n++] = (char)('0' + x % 10u);
            while ((x /= 10u) && n < 10);
            while (n > 0 && o < end)
                *o++ = d[--n];
            fmt += 2;
        } else if (strncmp(fmt, "%08x", 4) == 0) {
            for (int k = 7; k >= 0 && o < end; k--)
                *o++ = "0123456789abcdef"[(v >> (4 * k)) & 15u];
            fmt += 4;
        } else {
            *o++ = *fmt++;
        }
    }
    *o = '\0';
}

static void reset_registers(void)
{
    memset(mem, 0, sizeof mem);
    R(B_RCC, 0x00) = 0x83u;         /* HSION, HSIRDY */
    R(B_RCC, 0x74) = 0x0E000000u;   /* CSR: PORRSTF, PINRSTF, BORRSTF after power on */
    R(B_GPIOA, 0x00) = 0xA8000000u; /* PA13..15: the debug port */
    R(B_GPIOA, 0x0C) = 0x64000000u;
    R(B_GPIOB, 0x00) = 0x00000280u;
    R(B_GPIOB, 0x0C) = 0x00000100u;
    for (int t = B_TIM1; t <= B_TIM4; t++)
        R(t, 0x2C) = t == B_TIM2 ? 0xFFFFFFFFu : 0xFFFFu;
    R(B_USART2, 0x00) = 0xC0u; /* TXE, TC */
    R(B_USART2, 0x04) = DR_IDLE;
    R(B_IWDG, 0x08) = 0xFFFu;
    R(B_FLASH, 0x10) = regsim.flash_cr_shadow = 1u << 31; /* FLASH_CR: LOCK */
    regsim.flash_keys = 0;
    regsim.flash_sr = 0;
    flash_latch = FLASH_IDLE;
    regsim.dr_shadow = DR_IDLE;
}

/* the plant's count of joint i at the motor's angle a (floor of the angle in counts, as an
 * incremental encoder on the motor: the motor's angle at the joint's scale, the joint's but with
 * backlash), counting down with the angle when the encoder is wired the other way round */
static int64_t count_at(int i, double a)
{
    const int64_t c = (int64_t)floor(a * regsim.cfg.counts_per_rev / (2 * M_PI));
    return regsim.cfg.encoder_reversed[i] ? -c : c;
}
static int64_t plant_count(int i) { return count_at(i, plant_motor_angle(&regsim.plant, i)); }

static uint32_t counter_value(int i)
{
    const int64_t c = plant_count(i) - regsim.enc_base[i];
    return ENC_TIM[i] == B_TIM2 ? (uint32_t)c : (uint32_t)c & 0xFFFFu;
}

/* ---- the index (regsim_config_t's pulses; sim_hal.c's model of them) ---- */
static double index_width(void) { return 0.25 * 2 * M_PI / (double)regsim.cfg.counts_per_rev; }
/* the pulse's lower end: index_angle, or a quarter count below it when that is its upper end */
static double index_low(int j)
{
    return regsim.cfg.index_angle[j] - (regsim.cfg.index_from_above[j] ? index_width() : 0.0);
}
static int64_t index_period_of(int j)
{
    return (int64_t)floor((plant_motor_angle(&regsim.plant, j) - index_low(j)) / regsim.cfg.index_period[j]);
}

/* The index input of joint i reaches its timer's capture: the pin (PB10 AF1, PC8 AF2, PB8 AF2)
 * in its alternate function, CH3 an input on TI3 (CC3S = 01) with the capture enabled (CC3E) on
 * the rising edge (CC3P = CC3NP = 0), the timer counting (CEN). */
static int index_captured(int i)
{
    static const struct {
        int gpio;
        uint32_t pin, af;
    } PIN[3] = {{B_GPIOB, 10, 1}, {B_GPIOC, 8, 2}, {B_GPIOB, 8, 2}};
    const int g = PIN[i].gpio, t = ENC_TIM[i];
    const uint32_t pin = PIN[i].pin;
    const uint32_t afr = pin < 8 ? R(g, 0x20) >> (4 * pin) : R(g, 0x24) >> (4 * (pin - 8));
    return ((R(g, 0x00) >> (2 * pin)) & 3u) == 2u && (afr & 15u) == PIN[i].af && (R(t, 0x1C) & 3u) == 1u &&
           (R(t, 0x20) & ((1u << 8) | (1u << 9) | (1u << 11))) == (1u << 8) && (R(t, 0x00) & 1u);
}

static int fault_on(sim_fault_kind_t kind, int joint);

/* The edges since the last tick: each index position the motor's angle crossed is an edge (a dead
 * index gives none); the last one's count is latched in CCR3 with CC3IF, CC3OF as well when
 * CC3IF was still set or more than one came. A frozen counter latches its frozen value. */
static void index_update(void)
{
    regsim_t *s = &regsim;
    if (!s->cfg.has_index)
        return;
    for (int i = 0; i < 3; i++) {
        const int64_t k = index_period_of(i);
        if (k == s->index_k[i])
            continue;
        const int64_t n = k > s->index_k[i] ? k - s->index_k[i] : s->index_k[i] - k;
        /* met from below: the lower end of the last pulse crossed; from above: its upper end */
        const double edge = k > s->index_k[i]
                                ? index_low(i) + (double)k * s->cfg.index_period[i]
                                : index_low(i) + (double)s->index_k[i] * s->cfg.index_period[i] + index_width();
        s->index_k[i] = k;
        if (fault_on(SIM_FAULT_INDEX_DEAD, i))
            continue;
        s->index_edges[i] += (uint32_t)n;
        if (!index_captured(i))
            continue;
        const int t = ENC_TIM[i];
        const int64_t c = count_at(i, edge) - s->enc_base[i];
        const uint32_t v = fault_on(SIM_FAULT_ENCODER_STUCK, i) ? s->enc_shadow[i]
                           : t == B_TIM2                        ? (uint32_t)c
                                                                : (uint32_t)c & 0xFFFFu;
        R(t, 0x3C) = v;
        uint32_t sr = s->tim_sr[i];
        if ((sr & (1u << 3)) || n > 1)
            sr |= 1u << 11; /* CC3OF */
        R(t, 0x10) = s->tim_sr[i] = sr | (1u << 3);
    }
}

static void log_write(uint32_t reg, uint32_t value)
{
    regsim.log[regsim.nlog % 64u].reg = reg;
    regsim.log[regsim.nlog % 64u].value = value;
    regsim.nlog++;
}

/* a fault of this kind on this joint (any joint for -1) has begun */
static int fault_on(sim_fault_kind_t kind, int joint)
{
    for (int k = 0; k < regsim.cfg.nfaults; k++) {
        const sim_fault_t *f = &regsim.cfg.faults[k];
        if (f->kind == kind && (joint < 0 || f->joint == joint) && regsim.t >= f->t - 1e-12)
            return 1;
    }
    return 0;
}

static uint8_t flash_noise(void)
{
    static uint32_t x = 2463534242u;
    x ^= x << 13, x ^= x >> 17, x ^= x << 5;
    return (uint8_t)x;
}

static void flash_error(const char *what)
{
    regsim.flash_sr |= 1u << 7; /* PGSERR */
    error(&regsim.flash_errors, "%s 0x%08x", what, regsim.flash_pending_addr);
}

/* One step of the flash's work; at the configured step the power goes, the step half done. */
static int flash_step(void)
{
    if (regsim.cfg.flash_cut_at >= 0 && regsim.flash_steps == regsim.cfg.flash_cut_at) {
        if (regsim_exit)
            regsim_exit(REGSIM_POWER);
        return -1;
    }
    regsim.flash_steps++;
    return 0;
}

static void watchdog_reset(void);
static double lsi_hz(void) { return regsim.cfg.lsi_hz > 0 ? regsim.cfg.lsi_hz : 32000.0; }
/* A sector erase stalls the core (its code is fetched from the flash being erased) for
 * flash_erase_s, while the watchdog counts on: 1 when it runs out meanwhile. */
static int erase_outlives_watchdog(void)
{
    const double worst = FLASH_SECTOR == 0x4000u ? 0.5 : FLASH_SECTOR == 0x10000u ? 1.1 : 2.0;
    const double erase_s = regsim.cfg.flash_erase_s > 0 ? regsim.cfg.flash_erase_s : worst;
    return regsim.iwdg_running && regsim.t + erase_s >= regsim.iwdg_deadline;
}

static int cut_now(void) { return regsim.cfg.flash_cut_at >= 0 && regsim.flash_steps == regsim.cfg.flash_cut_at; }

/* The flash controller [RM0090 3.5-3.6]: the key sequence, the lock, erase and program. */
static void settle_flash(void)
{
    regsim_t *s = &regsim;
    uint32_t *keyr = &R(B_FLASH, 0x04), *sr = &R(B_FLASH, 0x0C), *cr = &R(B_FLASH, 0x10);
    if (*keyr) {
        if (s->flash_keys == 0 && *keyr == 0x45670123u)
            s->flash_keys = 1;
        else if (s->flash_keys == 1 && *keyr == 0xCDEF89ABu)
            s->flash_keys = 2, *cr &= ~(1u << 31), s->flash_cr_shadow = *cr;
        else
            s->flash_keys = -1,
            error(&s->flash_errors, "%s: a wrong key (0x%08x): locked until reset", "FLASH_KEYR", *keyr);
        *keyr = 0;
    }
    if (*sr != s->flash_sr) /* the error flags clear by writing 1 */
        s->flash_sr &= ~*sr;
    if (*cr != s->flash_cr_shadow && (s->flash_cr_shadow & (1u << 31)) && !(*cr & (1u << 31))) {
        error(&s->flash_errors, "%s written while locked (0x%08x)", "FLASH_CR", *cr);
        *cr = s->flash_cr_shadow;
    }
    if ((*cr & (1u << 31)) && !(s->flash_cr_shadow & (1u << 31)) && s->flash_keys > 0)
        s->flash_keys = 0;                         /* LOCK written: the keys again next time */
    if ((*cr & (1u << 16)) && (*cr & (1u << 1))) { /* STRT with SER: a sector erase */
        const uint32_t snb = (*cr >> 3) & 15u;
        if (snb != regsim.cfg.flash_sector && snb != regsim.cfg.flash_sector + 1u) {
            s->flash_pending_addr = snb;
            flash_error("erase of a sector that is not the configuration's:");
        } else if (cut_now() || erase_outlives_watchdog()) {
            uint8_t *p =
                flash_mem[snb - regsim.cfg.flash_sector]; /* cut half way: half erased, half what it was, damaged */
            memset(p, 0xFF, FLASH_SECTOR / 2);
            for (uint32_t i = FLASH_SECTOR / 2; i < FLASH_SECTOR; i++)
                p[i] &= flash_noise();
            if (!cut_now()) { /* the watchdog's reset, half way through the erase */
                watchdog_reset();
                if (regsim_exit)
                    regsim_exit(REGSIM_RESET);
            }
            flash_step();
        } else if (flash_step() == 0) {
            memset(flash_mem[snb - regsim.cfg.flash_sector], 0xFF, FLASH_SECTOR);
        }
        *cr &= ~(1u << 16);
    }
    if (flash_latch != FLASH_IDLE) { /* a word written to the flash */
        const uint32_t a = s->flash_pending_addr, v = flash_latch;
        flash_latch = FLASH_IDLE;
        if ((*cr & 0x301u) != 0x201u || (*cr & (1u << 31)) || (a & 3u)) {
            flash_error("flash written without PG, PSIZE x32 and the unlock, or unaligned, at");
        } else {
            uint8_t *p = &flash_mem[(a - FLASH_BASE) / FLASH_SECTOR][(a - FLASH_BASE) % FLASH_SECTOR];
            const int cut = cut_now();
            for (int k = 0; k < 4; k++)
                p[k] &= (uint8_t)(v >> (8 * k)) | (cut ? flash_noise() : 0u); /* programming clears bits only */
            flash_step();
        }
    }
    *sr = s->flash_sr;
    s->flash_cr_shadow = *cr;
}

/* The effects of the writes since the last access, then the model's own values. */
static void settle(void)
{
    regsim_t *s = &regsim;
    uint32_t *cr = &R(B_RCC, 0x00), *cfgr = &R(B_RCC, 0x08);
    const int bypass = (*cr >> 18) & 1u;
    if ((*cr & (1u << 16)) && !s->cfg.hse_dead && bypass == s->cfg.hse_external)
        *cr |= 1u << 17; /* HSERDY: the oscillator the board has, driven the way it needs */
    uint32_t *csr = &R(B_RCC, 0x74);
    if (*csr & (1u << 24)) /* RMVF: the reset flags cleared */
        *csr &= 0x00FFFFFFu;
    if ((*cr & (1u << 24)) && (*cr & (1u << 17)))
        *cr |= 1u << 25;                                /* PLLRDY, from a running HSE */
    *cfgr = (*cfgr & ~(3u << 2)) | ((*cfgr & 3u) << 2); /* SWS follows SW */
    R(B_RCC, 0x40) &= ~s->cfg.hold_off_apb1;
    if (!s->enable_low_at && ((R(B_GPIOB, 0x00) >> 24) & 3u) == 1u && !(R(B_GPIOB, 0x14) & (1u << 12)))
        s->enable_low_at = s->accesses + 1u;
    for (int k = 0; k < 3; k++) { /* TIM1's compare registers: each write logged */
        const uint32_t v = R(B_TIM1, 0x34 + 4u * (uint32_t)k);
        if (v != s->ccr_shadow[k]) {
            log_write(REGSIM_CCR1 + (uint32_t)k, v);
            s->ccr_shadow[k] = v;
        }
    }
    for (int g = B_GPIOA; g <= B_GPIOC; g++) { /* BSRR into ODR: set wins over reset */
        const uint32_t bsrr = R(g, 0x18);
        if (bsrr) {
            if (g == B_GPIOB)
                log_write(REGSIM_BSRR_B, bsrr);
            R(g, 0x14) = ((R(g, 0x14) & ~(bsrr >> 16)) | bsrr) & 0xFFFFu;
            R(g, 0x18) = 0;
        }
    }
    for (int i = 0; i < 3; i++) { /* encoders: a write to CNT re-bases; counting in encoder mode with CEN */
        const int t = ENC_TIM[i];
        uint32_t *cnt = &R(t, 0x24);
        const int counting = (R(t, 0x00) & 1u) && (R(t, 0x08) & 7u) == 3u && !fault_on(SIM_FAULT_ENCODER_STUCK, i);
        if (*cnt != s->enc_shadow[i] || !counting) {
            const int64_t v = t == B_TIM2 ? (int64_t)*cnt : (int64_t)(*cnt & 0xFFFFu);
            s->enc_base[i] = plant_count(i) - v;
        }
        *cnt = s->enc_shadow[i] = counter_value(i);
        uint32_t *sr = &R(t, 0x10); /* SR's flags: rc_w0, a 0 written clears, a 1 leaves it */
        if (*sr != s->tim_sr[i])
            *sr &= s->tim_sr[i];
        s->tim_sr[i] = *sr;
    }
    settle_flash();
    const uint32_t kr = R(B_IWDG, 0x00);
    if (kr == 0xCCCCu)
        s->iwdg_running = 1;
    if (kr == 0xCCCCu || kr == 0xAAAAu)
        s->iwdg_deadline =
            s->t + (double)((R(B_IWDG, 0x08) & 0xFFFu) + 1u) * 4.0 * (double)(1u << (R(B_IWDG, 0x04) & 7u)) / lsi_hz();
    R(B_IWDG, 0x00) = 0;
    uint32_t *dr = &R(B_USART2, 0x04);
    if (*dr != s->dr_shadow) { /* the board wrote a byte */
        if ((R(B_USART2, 0x0C) & ((1u << 13) | (1u << 3))) == ((1u << 13) | (1u << 3)) && s->ntx < REGSIM_TX_MAX)
            s->tx[s->ntx++] = (uint8_t)*dr;
        *dr = s->dr_shadow = DR_IDLE;
    }
    R(B_DWT, 0x004) = (uint32_t)(uint64_t)(s->t * CORE_HZ);
}

volatile uint32_t *regsim_reg(uint32_t addr)
{
    settle();
    regsim.accesses++;
    for (int b = 0; b < B_N; b++)
        if (addr >= BLK[b].base && addr < BLK[b].base + BLK[b].size) {
            if (BLK[b].enr >= 0 && !(R(B_RCC, (uint32_t)BLK[b].enr) & BLK[b].bit))
                error(&regsim.clock_errors, "%s register 0x%08x used before its clock is enabled in RCC", BLK[b].name,
                      addr);
            for (int i = 0; i < 3; i++) /* an encoder timer's CCR3 in input capture: read only, */
                if (b == ENC_TIM[i] && addr - BLK[b].base == 0x3Cu && (R(b, 0x1C) & 3u) != 0u)
                    R(b, 0x10) = regsim.tim_sr[i] &= ~(1u << 3); /* and its read clears CC3IF */
            return &mem[b][(addr - BLK[b].base) / 4u];
        }
    if (addr >= FLASH_BASE && addr < FLASH_BASE + 2u * FLASH_SECTOR) { /* programming a word */
        regsim.flash_pending_addr = addr;
        return &flash_latch;
    }
    error(&regsim.unmapped_errors, "%s 0x%08x: no such register in the model", "access to", addr);
    return &dummy;
}

int regsim_bridges_enabled(void)
{
    const uint32_t moder = R(B_GPIOB, 0x00);
    return ((moder >> 24) & 3u) == 1u && (R(B_GPIOB, 0x14) & (1u << 12));
}

/* The voltages at the bridges: the duty of TIM1's channels over ARR, signed by PB0..2, when
 * the enable pin is high, the timer counts and its outputs are on (MOE) on pins in AF1. */
void regsim_bridge_voltages(double u[3])
{
    settle();
    bridge_voltages(u);
}

static void bridge_voltages(double u[3])
{
    const uint32_t arr = R(B_TIM1, 0x2C), ccr[3] = {R(B_TIM1, 0x34), R(B_TIM1, 0x38), R(B_TIM1, 0x3C)};
    const int on = regsim_bridges_enabled() && (R(B_TIM1, 0x00) & 1u) && (R(B_TIM1, 0x44) & (1u << 15)) && arr > 0;
    for (int i = 0; i < 3; i++) {
        const uint32_t pin = 8u + (uint32_t)i;
        const int af1 =
            ((R(B_GPIOA, 0x00) >> (2 * pin)) & 3u) == 2u && ((R(B_GPIOA, 0x24) >> (4 * (pin - 8))) & 15u) == 1u;
        const double duty = fmin((double)ccr[i] / (double)arr, 1.0);
        const int neg = (R(B_GPIOB, 0x14) >> i) & 1u;
        u[i] = on && af1 ? (neg ? -1.0 : 1.0) * duty * regsim.cfg.supply : 0.0;
    }
}

static void watchdog_reset(void)
{
    regsim_t *s = &regsim;
    s->reset = 1;
    s->resets++;
    s->reset_at = s->iwdg_deadline;
    s->iwdg_running = 0;
    reset_registers();         /* the pins float: the bridges are off (the board's pull-downs) */
    R(B_RCC, 0x74) = 1u << 29; /* CSR: IWDGRSTF */
    for (int i = 0; i < 3; i++)
        s->u[i] = 0.0;
    if (s->bridges_on)
        s->bridges_off_since = s->reset_at;
    s->bridges_on = 0;
}

/* One tick of simulated time: the plant under the bridges' voltages, the watchdog, USART2,
 * then SysTick. */
static void advance(void)
{
    regsim_t *s = &regsim;
    for (int j = 0; j < 3; j++)
        s->plant.motor_open[j] = fault_on(SIM_FAULT_MOTOR_OPEN, j);
    settle();
    bridge_voltages(s->u);
    const int on = regsim_bridges_enabled(), moe = (R(B_TIM1, 0x44) >> 15) & 1u;
    if (s->bridges_on && !on)
        s->bridges_off_since = s->t;
    s->bridges_on = on;
    s->bridges_on_ticks += (uint64_t)on;
    if (s->moe_on && !moe)
        s->moe_off_since = s->t;
    s->moe_on = (int)moe;
    for (int j = 0; j < 3; j++) /* the motor's leads the other way round: the torque reverses */
        s->plant.u[j] = s->cfg.motor_reversed[j] ? -s->u[j] : s->u[j];
    const int n = (int)lround(s->cfg.tick_s / s->cfg.plant_step);
    for (int k = 0; k < n; k++)
        if (plant_step(&s->plant, s->cfg.tick_s / n)) {
            error(&s->unmapped_errors, "%s at tick %u: the plant became singular", "stopped", (uint32_t)s->ticks);
            break;
        }
    s->t += s->cfg.tick_s;
    for (int k = 0; k < s->cfg.nfaults; k++) { /* a glitch: the counter jumps by N counts, once, */
        sim_fault_t *f = &s->cfg.faults[k];    /* before the first reading at or after its time */
        if (f->kind == SIM_FAULT_ENCODER_GLITCH && !f->fired && s->t >= f->t - 1e-12) {
            s->enc_base[f->joint] -= (int64_t)f->value;
            f->fired = 1;
        }
    }
    settle(); /* the board's last writes, before the edges set their flags */
    index_update();
    /* the stall's and the exception's times as the faults': simulated time is a sum of ticks, a
     * little short of a boundary now and then, and a time on one means that boundary */
    if (s->cfg.fault_at >= 0 && s->t >= s->cfg.fault_at - 1e-12 && !s->fault_raised && regsim_fault_handler) {
        s->fault_raised = 1;
        regsim_fault_handler(); /* a fault handler never returns: it idles until the watchdog */
    }
    if (s->iwdg_running && s->t >= s->iwdg_deadline) {
        watchdog_reset();
        return; /* regsim_idle ends the run */
    }
    settle();
    const int usart_on = (R(B_USART2, 0x0C) & (1u << 13)) && (R(B_SCS, 0x100 + 4u) & (1u << (38 - 32)));
    int budget = (int)(UART_BYTES_PER_S * s->cfg.tick_s);
    /* RX: one byte in DR with RXNE, the handler reads it; TXEIE is masked meanwhile, so that a
     * byte written to DR is always told from one received (a write equal to the byte received
     * would otherwise go unseen) */
    const uint32_t txeie = R(B_USART2, 0x0C) & (1u << 7);
    R(B_USART2, 0x0C) &= ~(1u << 7);
    for (int k = 0; k < budget && s->rx_pos < s->nrx && usart_on && (R(B_USART2, 0x0C) & (1u << 5)); k++) {
        R(B_USART2, 0x04) = s->dr_shadow = s->rx[s->rx_pos++];
        R(B_USART2, 0x00) |= 1u << 5; /* RXNE */
        if (regsim_usart2_handler)
            regsim_usart2_handler();
        R(B_USART2, 0x00) &= ~(1u << 5); /* the handler read DR */
        R(B_USART2, 0x04) = s->dr_shadow = DR_IDLE;
    }
    R(B_USART2, 0x0C) |= txeie;
    if (s->rx_pos == s->nrx)
        s->rx_pos = s->nrx = 0;
    /* while TXEIE: each TXE interrupt sends a byte, or turns TXEIE off when the ring is empty */
    for (int k = 0; k < budget && usart_on && (R(B_USART2, 0x0C) & (1u << 7)) && regsim_usart2_handler; k++) {
        regsim_usart2_handler();
        settle();
    }
    const uint32_t csr = R(B_SCS, 0x010);
    if ((csr & 3u) == 3u) {
        s->ticks++;
        if (fabs((double)(R(B_SCS, 0x014) + 1u) / CORE_HZ - s->cfg.tick_s) > 1e-9)
            error(&s->unmapped_errors, "%s: SysTick reload 0x%08x does not give the tick", "SYST_RVR", R(B_SCS, 0x014));
        if (regsim_systick_handler)
            regsim_systick_handler();
    }
    settle();
}

void regsim_idle(void)
{
    if (regsim_idle_hook)
        regsim_idle_hook();
    for (;;) {
        advance();
        if (regsim.reset || regsim.t >= regsim.cfg.end_at - 1e-12) {
            if (regsim_exit)
                regsim_exit(regsim.reset ? REGSIM_RESET : REGSIM_END);
            return;
        }
        int late = 0; /* overrun=MS: the board's code kept from running that long, SysTick going on */
        for (int k = 0; k < regsim.cfg.nfaults; k++) {
            sim_fault_t *f = &regsim.cfg.faults[k];
            /* the tick at f->t runs late: its boundary (after it) comes MS late */
            if (f->kind == SIM_FAULT_OVERRUN && !f->fired && regsim.t >= f->t + regsim.cfg.tick_s - 1e-12) {
                f->fired = 1;
                late = (int)ceil(f->value * 1e-3 / regsim.cfg.tick_s - 1e-9);
            }
        }
        for (int k = 0; k < late && !regsim.reset && regsim.t < regsim.cfg.end_at - 1e-12; k++) {
            if (regsim_idle_hook) /* the host's side of the wire goes on while the board's code is held */
                regsim_idle_hook();
            advance();
        }
        if (regsim.reset || regsim.t >= regsim.cfg.end_at - 1e-12) {
            if (regsim_exit)
                regsim_exit(regsim.reset ? REGSIM_RESET : REGSIM_END);
            return;
        }
        if (!(regsim.cfg.stall_at >= 0 && regsim.t >= regsim.cfg.stall_at - 1e-12))
            return;           /* else the board's code never runs again: only the watchdog or the end stop this */
        if (regsim_idle_hook) /* the host goes on meanwhile */
            regsim_idle_hook();
    }
}

void regsim_reboot(void)
{
    regsim.reset = 0;
    if (regsim.cfg.stall_at >= 0 && regsim.t >= regsim.cfg.stall_at - 1e-12)
        regsim.cfg.stall_at = -1.0; /* the hung loop runs again from reset */
}

void regsim_flash_erase_all(void)
{
    memset(flash_mem, 0xFF, sizeof flash_mem);
    flash_ready = 1;
}

uint8_t *regsim_flash_sector(int s) { return flash_mem[s]; }

const uint8_t *regsim_flash_ptr(uint32_t addr)
{
    settle();
    if (!regsim.flash_read_at)
        regsim.flash_read_at = regsim.accesses + 1u;
    if (addr >= FLASH_BASE && addr < FLASH_BASE + 2u * FLASH_SECTOR)
        return &flash_mem[(addr - FLASH_BASE) / FLASH_SECTOR][(addr - FLASH_BASE) % FLASH_SECTOR];
    error(&regsim.unmapped_errors, "%s 0x%08x: not the configuration's flash", "read of", addr);
    return flash_mem[0];
}

void regsim_send(const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n && regsim.nrx < REGSIM_RX_MAX; i++)
        regsim.rx[regsim.nrx++] = p[i];
}

int regsim_init(const regsim_config_t *cfg, const plant_params_t *p, const double q[PLANT_NQ],
                const double qd[PLANT_NQ])
{
    if (!(cfg->supply > 0 && cfg->counts_per_rev > 0 && cfg->tick_s > 0 && cfg->plant_step > 0))
        return -1;
    /* two configuration sectors of one size, after the vector table's sector 0, within the chip */
    if (cfg->flash_sector < 1u || cfg->flash_sector > 10u ||
        sector_size(cfg->flash_sector) != sector_size(cfg->flash_sector + 1u))
        return -1;
    memset(&regsim, 0, sizeof regsim);
    regsim.cfg = *cfg;
    if (!flash_ready) /* a new chip: erased (later power cycles keep what was written) */
        regsim_flash_erase_all();
    if (plant_init(&regsim.plant, p, q, qd))
        return -1;
    reset_registers();
    for (int i = 0; i < 3; i++) {
        regsim.enc_base[i] = plant_count(i); /* the counters read 0 at power on */
        if (cfg->has_index && !(cfg->index_period[i] > 0))
            return -1;
        if (cfg->has_index)
            regsim.index_k[i] = index_period_of(i);
    }
    regsim.bridges_off_since = 0.0;
    settle();
    return 0;
}
