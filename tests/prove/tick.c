/* tick.c - make prove: the whole tick (rrr_runtime_tick, then the tick boundary,
 * rrr_runtime_boundary) for any number of ticks, each boundary with or without a command
 * (rrr_runtime_command: any type byte, any law byte, any value in every field, checked and
 * applied by the runtime as a received one is), against a HAL whose every answer is any value
 * its contract (hal/hal.h) allows: any joint angle, velocity and counter value, any resolution
 * the contract's range holds, with or without a measured velocity, a sensor that may fail, a
 * sink that may saturate, fail or report its watchdog, any applied voltages, any time, and any
 * number of missed boundaries or a failed tick source. The runtime starts as a board's does,
 * from any configuration its checks accept (the law, the gains, the rate, every limit and
 * threshold), at the paper's PD or PID start pose.
 * Eva must find no run-time error: no overflow, division by zero, invalid shift, out-of-bounds
 * access or uninitialised read, whatever the HAL answers, in any state the ticks reach.
 * Two builds: fixed point (the board without an FPU), where any value is every Q12.19 step and
 * the invalid RR_NAN; and float (the M4F), where any value is any 32 bits, the infinities and
 * the NaNs among them, and prove.sh runs Eva with special floats as values, not alarms (the
 * design lets a non-finite reading travel to the checks that fault on it): what it must show
 * there is that no such value reaches an operation whose result C leaves undefined (a float to
 * int conversion out of range) and no other run-time error. */
#include "__fc_builtin.h"
#include "robot/model.h"
#include "runtime/paper.h"
#include "runtime/runtime.h"

#if defined(RRR_REAL_FIXED)
/* any value of real_t: every Q12.19 step and the invalid value RR_NAN */
static real_t any_real(void) { return Frama_C_int_interval(INT32_MIN, INT32_MAX); }
#else
/* any value of real_t: any 32 bits read as a float (finite, infinite or NaN) */
static real_t any_real(void)
{
    union {
        uint32_t u;
        float f;
    } v;
    v.u = Frama_C_unsigned_int_interval(0, UINT32_MAX);
    return v.f;
}
#endif

static int read_joints(void *ctx, hal_joints_t *out)
{
    (void)ctx;
    for (int i = 0; i < HAL_NJOINT; i++) {
        out->theta[i] = any_real();
        out->thetadot[i] = any_real();
        out->counts[i] = Frama_C_int_interval(INT32_MIN, INT32_MAX);
        out->index_count[i] = Frama_C_int_interval(INT32_MIN, INT32_MAX);
        out->index_edges[i] = (uint32_t)Frama_C_unsigned_int_interval(0u, UINT32_MAX);
    }
    out->rad_per_count = any_real();
    out->has_velocity = Frama_C_int_interval(0, 1);
    out->has_index = Frama_C_int_interval(INT32_MIN, INT32_MAX);
    return Frama_C_int_interval(INT32_MIN, INT32_MAX); /* < 0: the sensor failed */
}

static int write_voltages(void *ctx, const real_t u[HAL_NJOINT])
{
    (void)ctx;
    (void)u;
    return Frama_C_int_interval(INT32_MIN, INT32_MAX); /* HAL_E_WATCHDOG, < 0 failed, 0 applied, > 0 saturated */
}

static void applied_voltages(void *ctx, real_t u[HAL_NJOINT])
{
    (void)ctx;
    for (int i = 0; i < HAL_NJOINT; i++)
        u[i] = any_real();
}

static void nothing(void *ctx) { (void)ctx; }
static uint64_t time_ns(void *ctx)
{
    (void)ctx;
    return Frama_C_unsigned_long_long_interval(0, UINT64_MAX);
}
static int wait_tick(void *ctx)
{
    (void)ctx;
    return Frama_C_int_interval(INT32_MIN, INT32_MAX); /* missed boundaries, < 0: the tick source failed */
}
static void telemetry(void *ctx, const struct rrr_telemetry_frame *f)
{
    (void)ctx;
    (void)f;
}

int main(void)
{
    static rrr_runtime_t rt;
    const rrr_hal_t hal = {NULL, read_joints, write_voltages, nothing, time_ns, wait_tick, telemetry, nothing,
                           applied_voltages};
    rrr_config_t cfg;
    rrr_paper_scenario_t sc;
    rrr_paper_scenario(Frama_C_interval_split(0, 1), &sc); /* the two scenarios apart */
    /* any configuration: every byte of it any value, what a board's flash or a host's options may
     * hold; rrr_runtime_init's checks (rrr_config_check, the sampled gains, the rates) decide. The
     * default is one of them. */
    Frama_C_make_unknown((char *)&cfg, sizeof cfg);
    if (rrr_runtime_init(&rt, &rrr_model_built, &cfg, &hal) != RRR_OK)
        return 1;
    /* the start's estimate: the pose's IK, as a board's start computes it */
    rrr_ik_t ik;
    real_t x0[RRR_NLEG];
    for (int i = 0; i < RRR_NLEG; i++)
        x0[i] = rr_from_double(sc.x0[i]);
    if (rrr_kin_ik(&rrr_model_built, x0, NULL, NULL, &ik) != RRR_OK)
        return 1;
    real_t yhat0[RRR_NY];
    for (int i = 0; i < RRR_NLEG; i++)
        yhat0[i] = ik.beta[i], yhat0[3 + i] = x0[i];
    /* held at the start pose; the commands then begin any path they validate (setpoints, circles)
     * from whatever state the ticks left */
    rrr_traj_spec_t hold = sc.traj;
    hold.kind = RRR_TRAJ_HOLD;
    for (int i = 0; i < RRR_NLEG; i++)
        hold.x1[i] = x0[i];
    if (rrr_runtime_start(&rt, &hold, yhat0) != RRR_OK)
        return 1;
    while (Frama_C_interval(0, 1)) {
        rrr_runtime_tick(&rt);
        (void)rrr_runtime_boundary(&rt, rt.hal.wait_tick(rt.hal.ctx));
        if (Frama_C_interval(0, 1)) { /* a command at the boundary, as the loops apply them */
            rrr_cmd_t cmd; /* any command: every byte any value, as the configuration's */
            Frama_C_make_unknown((char *)&cmd, sizeof cmd);
            (void)rrr_runtime_command(&rt, &cmd);
        }
        Frama_C_show_each_reached(rt.u[0]); /* prove.sh: the ticks were analysed */
    }
    return 0;
}
