/*
 * mcu_plant_hal.h - a HAL whose world is the simulated plant (sim_hal/plant.c,
 * double precision) running on the MCU itself, for QEMU, which emulates neither
 * the clock controller's ready flags nor the encoder timers. Encoders quantise like
 * the host's simulated HAL (counts per joint revolution, the middle of the count's
 * interval); the sink saturates at the supply; time is TIM2's counter, which under
 * QEMU's -icount shift=0 with prescaler 0 advances one per guest instruction.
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
    real_t u_cmd[3];      /* the voltages written this tick, applied by wait_tick */
    uint32_t tick;
    hal_joints_t reading; /* the encoders, sampled at the tick boundary (outside the tick, like a
                             board's timers, so the tick's count is the firmware's own work) */
} mcu_plant_t;

int mcu_plant_init(mcu_plant_t *s, const double x0[3], double tick_period, double plant_step);
rrr_hal_t mcu_plant_bind(mcu_plant_t *s);
/* TIM2's count (guest instructions under -icount shift=0). */
uint32_t mcu_instructions(void);

#endif
