/*
 * regs.h - the STM32F4 and Cortex-M4 registers the boards use (the same blocks and bits on the
 * F405 and the F446 for all of them: RM0090, RM0390), named as in
 * ST's reference manual RM0090 (section in brackets) and ARM's ARMv7-M ARM.
 * Written for this project; only what the board HAL touches.
 */
#ifndef RRR_STM32F4_REGS_H
#define RRR_STM32F4_REGS_H

#include <stdint.h>

#if defined(RRR_BOARD_SIM)
/* the register-level simulation on the host (sim_hal/regsim): every access goes
 * through the model, and the idle point is where its time passes */
volatile uint32_t *regsim_reg(uint32_t addr);
void regsim_idle(void);
void regsim_after_tick(void);
#define REG32(addr) (*regsim_reg((uint32_t)(addr)))
#define BOARD_IDLE() regsim_idle()
#define BOARD_HALT() regsim_idle()
#define BOARD_AFTER_TICK() regsim_after_tick()
#else
#define REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))
/* wait for an interrupt: the tick's SysTick wakes the core [ARMv7-M A7.7.261] */
#define BOARD_IDLE() __asm volatile("wfi")
/* the body of a loop that never ends (the watchdog, if started, ends it) */
#define BOARD_HALT() ((void)0)
/* after each tick, before the commands: nothing on a board (the simulation records the tick) */
#define BOARD_AFTER_TICK() ((void)0)
#endif

/* RCC [RM0090 7.3] */
#define RCC_BASE 0x40023800u
#define RCC_CR REG32(RCC_BASE + 0x00u)      /* HSEON bit 16, HSERDY bit 17, PLLON bit 24, PLLRDY bit 25 */
#define RCC_PLLCFGR REG32(RCC_BASE + 0x04u) /* PLLM [5:0], PLLN [14:6], PLLP [17:16], PLLSRC bit 22, PLLQ [27:24] */
#define RCC_CFGR REG32(RCC_BASE + 0x08u)    /* SW [1:0], SWS [3:2], HPRE [7:4], PPRE1 [12:10], PPRE2 [15:13] */
#define RCC_AHB1ENR REG32(RCC_BASE + 0x30u) /* GPIOAEN bit 0, GPIOBEN bit 1, GPIOCEN bit 2 */
#define RCC_APB1ENR REG32(RCC_BASE + 0x40u) /* TIM2EN bit 0, TIM3EN bit 1, TIM4EN bit 2, USART2EN bit 17 */
#define RCC_APB2ENR REG32(RCC_BASE + 0x44u) /* TIM1EN bit 0 */
#define RCC_CSR                                                                                                        \
    REG32(RCC_BASE + 0x74u) /* LSION bit 0 (the IWDG's clock); RMVF bit 24 clears the
                               reset flags BORRSTF 25, PINRSTF 26, PORRSTF 27, SFTRSTF 28,
                               IWDGRSTF 29, WWDGRSTF 30, LPWRRSTF 31 */

/* FLASH interface [RM0090 3.9] */
#define FLASH_ACR REG32(0x40023C00u)  /* LATENCY [3:0], PRFTEN bit 8, ICEN bit 9, DCEN bit 10 */
#define FLASH_KEYR REG32(0x40023C04u) /* 0x45670123 then 0xCDEF89AB unlock FLASH_CR */
#define FLASH_SR REG32(0x40023C0Cu)   /* EOP 0, OPERR 1, WRPERR 4, PGAERR 5, PGPERR 6, PGSERR 7, BSY 16 */
#define FLASH_CR REG32(0x40023C10u)   /* PG 0, SER 1, SNB [6:3], PSIZE [9:8] (10: x32), STRT 16, LOCK 31 */
/* the flash itself, for reading (a pointer) and programming (a word at a time through FLASH_CR) */
#if defined(RRR_BOARD_SIM)
const uint8_t *regsim_flash_ptr(uint32_t addr);
#define FLASH_BYTES(addr) regsim_flash_ptr((uint32_t)(addr))
#else
#define FLASH_BYTES(addr) ((const uint8_t *)(uintptr_t)(addr))
#endif

/* GPIO [RM0090 8.4] */
#define GPIOA_BASE 0x40020000u
#define GPIOB_BASE 0x40020400u
#define GPIOC_BASE 0x40020800u
#define GPIO_MODER(b) REG32((b) + 0x00u) /* 2 bits per pin: 00 in, 01 out, 10 alternate */
#define GPIO_OSPEEDR(b) REG32((b) + 0x08u)
#define GPIO_PUPDR(b) REG32((b) + 0x0Cu)
#define GPIO_BSRR(b) REG32((b) + 0x18u) /* BS [15:0] set, BR [31:16] reset */
#define GPIO_AFRL(b) REG32((b) + 0x20u) /* 4 bits per pin 0..7 */
#define GPIO_AFRH(b) REG32((b) + 0x24u) /* 4 bits per pin 8..15 */

/* Timers [RM0090 17.4 (TIM1), 18.4 (TIM2..5)] */
#define TIM1_BASE 0x40010000u
#define TIM2_BASE 0x40000000u
#define TIM3_BASE 0x40000400u
#define TIM4_BASE 0x40000800u
#define TIM_CR1(b) REG32((b) + 0x00u)  /* CEN bit 0, CMS [6:5], ARPE bit 7 */
#define TIM_SMCR(b) REG32((b) + 0x08u) /* SMS [2:0]: 011 = encoder mode 3 (both edges of TI1 and TI2) */
#define TIM_SR(b) REG32((b) + 0x10u)   /* CC3IF bit 3 (reading CCR3 clears it), CC3OF bit 11; rc_w0 */
#define TIM_SR_CC3IF (1u << 3)
#define TIM_SR_CC3OF (1u << 11)
#define TIM_EGR(b) REG32((b) + 0x14u)   /* UG bit 0 */
#define TIM_CCMR1(b) REG32((b) + 0x18u) /* CC1S [1:0], OC1PE bit 3, OC1M [6:4], CC2S [9:8], IC1F [7:4], IC2F [15:12] */
#define TIM_CCMR2(b) REG32((b) + 0x1Cu) /* CC3S [1:0] (01: input IC3 on TI3), OC3PE bit 3, OC3M [6:4], IC3F [7:4] */
#define TIM_CCER(b) REG32((b) + 0x20u)  /* CCxE bit 4 (x - 1), CCxP +1, CCxNP +3: CC3E 8, CC3P 9, CC3NP 11 */
#define TIM_CNT(b) REG32((b) + 0x24u)
#define TIM_PSC(b) REG32((b) + 0x28u)
#define TIM_ARR(b) REG32((b) + 0x2Cu)
#define TIM_CCR1(b) REG32((b) + 0x34u)
#define TIM_CCR2(b) REG32((b) + 0x38u)
#define TIM_CCR3(b) REG32((b) + 0x3Cu) /* in input capture: the count latched at the edge */
#define TIM_BDTR(b) REG32((b) + 0x44u) /* MOE bit 15 (TIM1 only): main output enable */

/* USART2 [RM0090 30.6] */
#define USART2_BASE 0x40004400u
#define USART_SR(b) REG32((b) + 0x00u) /* RXNE bit 5, TXE bit 7, ORE bit 3 */
#define USART_DR(b) REG32((b) + 0x04u)
#define USART_BRR(b) REG32((b) + 0x08u) /* mantissa [15:4], fraction [3:0] of fck / (16 baud) */
#define USART_CR1(b) REG32((b) + 0x0Cu) /* UE bit 13, TXEIE bit 7, RXNEIE bit 5, TE bit 3, RE bit 2 */

/* IWDG [RM0090 19.4] */
#define IWDG_KR REG32(0x40003000u)  /* 0x5555 unlock PR/RLR, 0xAAAA reload, 0xCCCC start */
#define IWDG_PR REG32(0x40003004u)  /* prescaler: 0 = /4 ... 6 = /256 of the 32 kHz LSI */
#define IWDG_RLR REG32(0x40003008u) /* reload [11:0] */
#define IWDG_SR REG32(0x4000300Cu)  /* PVU bit 0, RVU bit 1: an update of PR, RLR still on its way */

/* Cortex-M4 system [ARMv7-M ARM B3] */
#define SYST_CSR REG32(0xE000E010u) /* ENABLE bit 0, TICKINT bit 1, CLKSOURCE bit 2 (processor clock) */
#define SYST_RVR REG32(0xE000E014u)
#define SYST_CVR REG32(0xE000E018u)
#define NVIC_ISER(n) REG32(0xE000E100u + 4u * (n))
#define SCB_CPACR REG32(0xE000ED88u) /* CP10 [21:20], CP11 [23:22]: 11 = full access to the FPU */
#define SCB_SHPR3 REG32(0xE000ED20u) /* SysTick priority [31:24] */
#define DEMCR REG32(0xE000EDFCu)     /* TRCENA bit 24 */
#define DWT_CTRL REG32(0xE0001000u)  /* CYCCNTENA bit 0 */
#define DWT_CYCCNT REG32(0xE0001004u)

/* DBGMCU [RM0090 38.16]: what stops while a debugger halts the core */
#define DBGMCU_CR REG32(0xE0042004u)      /* DBG_SLEEP bit 0: the debug port stays up in WFI */
#define DBGMCU_APB1_FZ REG32(0xE0042008u) /* DBG_TIM2/3/4_STOP bits 0..2, DBG_IWDG_STOP bit 12 */
#define DBGMCU_APB2_FZ REG32(0xE004200Cu) /* DBG_TIM1_STOP bit 0 */

#define IRQ_USART2 38u

#endif
