/*
 * mcu_plant_hal.h - a HAL whose world is the simulated plant (sim_hal/plant.c,
 * double precision) running on the MCU itself, for QEMU, which emulates neither
 * the clock controller's ready flags nor the encoder timers. Encoders quantise like
 * the host's simulated HAL (counts per joint revolution, the middle of the count's
 * interval); the sink saturates at the supply; time is the board's instruction counter
 * (mcu_counter_*.c: TIM2 on the STM32F405, one per guest instruction under QEMU's
 * -icount shift=0; a CMSDK timer on the MPS2 AN385, one per 40 instructions).
 */
#ifndef RRR_MCU_PLANT_HAL_H
#define RRR_MCU_PLANT_HAL_H

#include "hal.h"
#include "plant.h"

typedef struct {
    plant_t plant;
    double tick_period, plant_step;
    int substeps;
    int32_t counts_per_rev;
    double supply;
    real_t u_cmd[3]; /* the voltages written this tick, applied by wait_tick */
    uint32_t tick;
    hal_joints_t reading; /* the encoders, sampled at the tick boundary (outside the tick, like a
                             board's timers, so the tick's count is the firmware's own work) */
} mcu_plant_t;

int mcu_plant_init(mcu_plant_t *s, const double x0[3], double tick_period, double plant_step);
rrr_hal_t mcu_plant_bind(mcu_plant_t *s);
/* The board's instruction counter (per board: firmware/boards/<board>/mcu_counter.c):
 * start it, and read guest instructions since the start (under -icount shift=0). */
void mcu_counter_start(void);
uint32_t mcu_instructions(void);

#endif
