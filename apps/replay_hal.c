/* replay_hal.c - a HAL that plays back recorded joint readings, one per tick (replay_hal.h). */
#include "replay_hal.h"

#include "sim_hal.h"

static int r_read(void *ctx, hal_joints_t *j)
{
    const replay_hal_t *r = ctx;
    if (r->k < 0 || r->k >= r->n)
        return -1; /* past the recording */
    *j = r->readings[r->k];
    return 0;
}

static int r_write(void *ctx, const real_t u[3])
{
    replay_hal_t *r = ctx;
    int sat = 0;
    for (int i = 0; i < 3 && r->pwm_steps > 0; i++) { /* the recorded run's PWM, as its sim_hal applied it */
        unsigned duty;
        r->u_out[i] = sim_hal_pwm(u[i], r->pwm_steps, r->supply, &duty, &sat);
    }
    return sat;
}

static void r_applied(void *ctx, real_t u[3])
{
    const replay_hal_t *r = ctx;
    for (int i = 0; i < 3; i++)
        u[i] = r->u_out[i];
}

static void r_disable(void *ctx) { (void)ctx; }

static uint64_t r_time(void *ctx) { return ++((replay_hal_t *)ctx)->now; }

static int r_wait(void *ctx)
{
    ((replay_hal_t *)ctx)->k++;
    return 0;
}

static void r_telemetry(void *ctx, const struct rrr_telemetry_frame *f)
{
    replay_hal_t *r = ctx;
    r->out = *f;
    r->have_out = 1;
}

static void r_kick(void *ctx) { (void)ctx; }

rrr_hal_t replay_hal_bind(replay_hal_t *r)
{
    rrr_hal_t h = {r, r_read, r_write, r_disable, r_time, r_wait, r_telemetry, r_kick, r->pwm_steps > 0 ? r_applied : 0};
    return h;
}
