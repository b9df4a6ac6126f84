/* mcu_plant_hal.c - a HAL whose world is the simulated plant running on the MCU (mcu_plant_hal.h). */
#include "mcu/mcu_plant_hal.h"

#include "robot/model.h"
#include "num/real.h"

#include <math.h>
#include <string.h>


static void sample(mcu_plant_t *s);

int mcu_plant_init(mcu_plant_t *s, const double x0[3], double tick_period, double plant_step)
{
    memset(s, 0, sizeof *s);
    plant_params_t p;
    plant_params_built(&p); /* the robot the image is built for (make cross ROBOT=FILE) */
    double q[PLANT_NQ], qd[PLANT_NQ] = {0};
    if (plant_ik(&p, x0, q) || plant_init(&s->plant, &p, q, qd))
        return -1;
    s->tick_period = tick_period;
    s->plant_step = plant_step;
    s->substeps = (int)lround(tick_period / plant_step);
    s->counts_per_rev = rrr_built_counts_per_rev;
    s->supply = rr_to_double(rrr_built_supply);
    mcu_counter_start();
    sample(s);
    return 0;
}

static void sample(mcu_plant_t *s)
{
    hal_joints_t *j = &s->reading;
    const double rpc = 2 * M_PI / (double)s->counts_per_rev;
    for (int i = 0; i < 3; i++) {
        const int32_t c = (int32_t)floor(plant_q(&s->plant)[i] / rpc);
        j->counts[i] = c;
        j->theta[i] = rr_from_double(((double)c + 0.5) * rpc);
        j->thetadot[i] = RR(0.0);
    }
    j->has_velocity = 0;
    j->rad_per_count = rr_from_double(rpc);
}

static int op_read(void *ctx, hal_joints_t *j)
{
    mcu_plant_t *s = ctx;
    *j = s->reading;
    return 0;
}

static int op_write(void *ctx, const real_t u[3])
{
    /* in real_t, like a board's PWM code: the plant's doubles are set outside the tick */
    mcu_plant_t *s = ctx;
    const real_t supply = rr_from_double(s->supply);
    int sat = 0;
    for (int i = 0; i < 3; i++) {
        real_t v = u[i];
        if (!rr_isfinite(v))
            return -1;
        if (v > supply || v < -supply) {
            v = v > RR(0.0) ? supply : -supply;
            sat = 1;
        }
        s->u_cmd[i] = v;
    }
    return sat;
}

static void op_disable(void *ctx)
{
    mcu_plant_t *s = ctx;
    s->u_cmd[0] = s->u_cmd[1] = s->u_cmd[2] = RR(0.0);
}

static uint64_t op_time(void *ctx)
{
    (void)ctx;
    return mcu_instructions(); /* "ns" are instructions here: compute time in instructions */
}

static int op_wait(void *ctx)
{
    mcu_plant_t *s = ctx;
    for (int i = 0; i < 3; i++)
        s->plant.u[i] = rr_to_double(s->u_cmd[i]);
    for (int k = 0; k < s->substeps; k++)
        if (plant_step(&s->plant, s->plant_step))
            return -1;
    s->tick++;
    sample(s);
    return 0;
}

static void op_kick(void *ctx) { (void)ctx; }

rrr_hal_t mcu_plant_bind(mcu_plant_t *s)
{
    rrr_hal_t h = {s, op_read, op_write, op_disable, op_time, op_wait, NULL, op_kick, NULL};
    return h;
}
