/* sim_hal.c - the simulated HAL (see sim_hal.h). */
#include "sim_hal.h"

#include "num/real.h" /* the conversions between the plant's doubles and real_t */

#include <errno.h>
#include <sched.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void sim_hal_default_config(sim_hal_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->tick_period = 1e-3;
    cfg->plant_step = 0.0; /* the tick in equal steps of at most 1 ms */
    cfg->ideal_sensors = 0;
    cfg->counts_per_rev = 100000;
    cfg->supply = 48.0;
    cfg->watchdog_ticks = 2;
    cfg->seed = 1;
    for (int j = 0; j < 3; j++)
        cfg->motor_sign[j] = cfg->encoder_sign[j] = 1;
}

static uint64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

static double rng_uniform(sim_hal_t *s)
{
    s->rng ^= s->rng >> 12;
    s->rng ^= s->rng << 25;
    s->rng ^= s->rng >> 27;
    return (double)((s->rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

static double rng_gauss(sim_hal_t *s)
{
    double u1 = rng_uniform(s), u2 = rng_uniform(s);
    if (u1 < 1e-300)
        u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* The encoder's true count for joint j at angle theta (before faults): counting down with the
 * angle when the encoder is wired the other way round. The encoder and the index are on the
 * motor: theta is the motor's angle at the joint's scale (the joint's, but with backlash). */
static int64_t count_at(const sim_hal_t *s, int j, double theta)
{
    const int64_t c = (int64_t)floor(theta * (double)s->cfg.counts_per_rev / (2 * M_PI));
    return s->base_count[j] + (s->cfg.encoder_sign[j] < 0 ? -c : c);
}

static int64_t true_count(const sim_hal_t *s, int j) { return count_at(s, j, plant_motor_angle(&s->plant, j)); }

/* The pulse's lower end: index_angle, or a quarter count below it when that is its upper end. */
static double index_low(const sim_hal_t *s, int j)
{
    const double w = 0.25 * 2 * M_PI / (double)s->cfg.counts_per_rev;
    return s->cfg.index_angle[j] - (s->cfg.index_from_above[j] ? w : 0.0);
}

static int64_t index_period_of(const sim_hal_t *s, int j, double theta)
{
    return (int64_t)floor((theta - index_low(s, j)) / s->cfg.index_period[j]);
}

static int fault_active(const sim_hal_t *s, sim_fault_kind_t kind, int joint, double *value)
{
    for (int k = 0; k < s->cfg.nfaults; k++) {
        const sim_fault_t *f = &s->cfg.faults[k];
        if (f->kind == kind && f->joint == joint && s->plant.t >= f->t - 1e-12) {
            if (value)
                *value = f->value;
            return 1;
        }
    }
    return 0;
}

static int32_t wrap32(int64_t v)
{
    return (int32_t)(uint32_t)(uint64_t)v; /* two's-complement wrap, like a hardware counter */
}

/* Advance the counters to the plant's present state, applying encoder faults. */
static void update_counters(sim_hal_t *s)
{
    for (int j = 0; j < 3; j++) {
        if (fault_active(s, SIM_FAULT_ENCODER_STUCK, j, NULL))
            continue; /* frozen at the last value */
        for (int k = 0; k < s->cfg.nfaults; k++) {
            sim_fault_t *f = &s->cfg.faults[k];
            if (f->kind == SIM_FAULT_ENCODER_GLITCH && f->joint == j && !f->fired && s->plant.t >= f->t - 1e-12) {
                s->glitch[j] += (int)f->value;
                f->fired = 1;
            }
        }
        int64_t c = true_count(s, j) + s->glitch[j];
        double sigma;
        if (fault_active(s, SIM_FAULT_ENCODER_NOISE, j, &sigma))
            c += (int64_t)llround(sigma * rng_gauss(s));
        s->counter[j] = wrap32(c);
    }
}

/* The index edges since the last reading: the rising edge of the last pulse crossed latches the
 * counter as it was there (a frozen counter latches its frozen value); a dead index (index-dead)
 * gives none. */
static void update_index(sim_hal_t *s)
{
    if (!s->cfg.has_index)
        return;
    for (int j = 0; j < 3; j++) {
        const double th = plant_motor_angle(&s->plant, j);
        const int64_t k = index_period_of(s, j, th);
        if (k == s->index_k[j])
            continue;
        if (fault_active(s, SIM_FAULT_INDEX_DEAD, j, NULL)) { /* the pulse no longer comes: no edge, */
            s->index_k[j] = k;                                /* the latch holds its last count */
            continue;
        }
        const int64_t n = k > s->index_k[j] ? k - s->index_k[j] : s->index_k[j] - k;
        const double w = 0.25 * 2 * M_PI / (double)s->cfg.counts_per_rev; /* the pulse's width */
        /* met from below: the lower end of the last pulse crossed; from above: the upper end */
        const double edge = k > s->index_k[j] ? index_low(s, j) + (double)k * s->cfg.index_period[j]
                                              : index_low(s, j) + (double)s->index_k[j] * s->cfg.index_period[j] + w;
        s->index_k[j] = k;
        s->index_edges[j] += (uint32_t)n;
        s->index_count[j] = fault_active(s, SIM_FAULT_ENCODER_STUCK, j, NULL)
                                ? s->counter[j]
                                : wrap32(count_at(s, j, edge) + s->glitch[j]);
    }
}

/* An encoder count as an angle [rad]: (count + 1/2) 2 pi / counts_per_rev. Where real_t is float
 * it is computed as a float board computes it (board_hal.c: the count converted, the half count
 * added, one product with the float 2 pi / N), so that the board's path and this one are the
 * same; in double, and in fixed point (whose range cannot hold a count), in double, rounded once. */
static real_t count_reading(int64_t count, int32_t counts_per_rev)
{
#if defined(RRR_REAL_FLOAT)
    return ((real_t)count + RR(0.5)) * (RR(6.28318530717958647692) / (real_t)counts_per_rev);
#else
    return rr_from_double(((double)count + 0.5) * (2 * M_PI / (double)counts_per_rev));
#endif
}

static int op_read_joints(void *ctx, hal_joints_t *out)
{
    sim_hal_t *s = ctx;
    for (int k = 0; k < s->cfg.nfaults; k++) { /* each overrun once, by its own time and length */
        sim_fault_t *f = &s->cfg.faults[k];
        if (f->kind == SIM_FAULT_OVERRUN && !f->fired && s->plant.t >= f->t - 1e-12) {
            s->late_ns += f->value * 1e6; /* this tick's read comes late */
            f->fired = 1;
        }
    }
    update_counters(s);
    update_index(s);
    const double *q = plant_q(&s->plant);
    for (int j = 0; j < 3; j++)
        s->read_q[j] = q[j];
    const double rpc = 2 * M_PI / (double)s->cfg.counts_per_rev;
    for (int j = 0; j < 3; j++) {
        /* wrap-safe accumulation: the difference of two int32 readings modulo 2^32 */
        int32_t delta = (int32_t)((uint32_t)s->counter[j] - (uint32_t)s->last_counter[j]);
        s->last_counter[j] = s->counter[j];
        s->position[j] += delta;
        out->counts[j] = s->counter[j];
        if (s->cfg.ideal_sensors) { /* the motor's, exactly (the joint's but with backlash) */
            out->theta[j] = rr_from_double(plant_motor_angle(&s->plant, j));
            out->thetadot[j] = rr_from_double(plant_motor_rate(&s->plant, j));
        } else {
            /* the middle of the count's interval: an unbiased reading of a truncating counter */
            out->theta[j] =
                count_reading(s->position[j] - (s->cfg.power_up_zero ? s->start_position[j] : s->base_count[j]),
                              s->cfg.counts_per_rev);
            out->thetadot[j] = 0;
        }
        out->index_count[j] = s->index_count[j];
        out->index_edges[j] = s->index_edges[j];
    }
    out->has_index = s->cfg.has_index;
    out->has_velocity = s->cfg.ideal_sensors;
    out->rad_per_count = s->cfg.ideal_sensors ? 0 : rr_from_double(rpc);
    return 0;
}

real_t sim_hal_pwm(real_t u, int steps, double supply, unsigned *duty, int *sat)
{
    real_t d = rr_div(rr_fabs(u), rr_from_double(supply)); /* the board's arithmetic (board_hal.c op_write) */
    if (d > RR(1.0)) {
        d = RR(1.0);
        *sat = 1;
    }
#if defined(RRR_REAL_FIXED)
    /* Q12.19 holds neither a count of 4200 steps nor duty x supply: the duty from d's raw value
     * (truncated, as the float board's conversion), the applied voltage rounded once */
    *duty = (unsigned)(((int64_t)d * steps) >> RR_FRAC);
    const real_t a = rr_fx_div_round((int64_t)*duty * rr_from_double(supply), steps);
#else
    *duty = (unsigned)rr_to_double(rr_mul(d, rr_from_int(steps)));
    /* what the board's HAL reports as applied (board_hal.c op_applied) */
    const real_t a = rr_div(rr_mul(rr_from_int((long)*duty), rr_from_double(supply)), rr_from_int(steps));
#endif
    return u < RR(0.0) ? rr_neg(a) : a;
}

static int op_write_voltages(void *ctx, const real_t u[3])
{
    sim_hal_t *s = ctx;
    s->writes++;
    int sat = 0, bad = 0;
    for (int j = 0; j < 3; j++) {
        double v = rr_to_double(u[j]);
        s->u_cmd[j] = v;
        if (!isfinite(v)) {
            bad = 1;
            v = 0;
        } else if (s->cfg.pwm_steps > 0) {
            unsigned duty;
            s->u_out[j] = sim_hal_pwm(u[j], s->cfg.pwm_steps, s->cfg.supply, &duty, &sat);
            v = (u[j] < RR(0.0) ? -1.0 : 1.0) * (double)duty / s->cfg.pwm_steps * s->cfg.supply;
        } else if (v > s->cfg.supply) {
            v = s->cfg.supply;
            sat = 1;
        } else if (v < -s->cfg.supply) {
            v = -s->cfg.supply;
            sat = 1;
        }
        s->u_applied[j] = v;
    }
    s->saturated = sat;
    if (sat)
        s->saturations++;
    if (s->watchdog_cut) { /* off until the loop puts them in the safe state itself */
        for (int j = 0; j < 3; j++)
            s->u_applied[j] = 0;
        return HAL_E_WATCHDOG;
    }
    s->sink_failed = fault_active(s, SIM_FAULT_SINK_FAIL, 0, NULL) || fault_active(s, SIM_FAULT_SINK_FAIL, 1, NULL) ||
                     fault_active(s, SIM_FAULT_SINK_FAIL, 2, NULL);
    if (s->sink_failed || bad) {
        for (int j = 0; j < 3; j++)
            s->u_applied[j] = 0;
        return -1;
    }
    s->outputs_enabled = 1;
    return sat;
}

static void op_applied_voltages(void *ctx, real_t u[3])
{
    const sim_hal_t *s = ctx;
    for (int j = 0; j < 3; j++)
        u[j] = s->u_out[j];
}

static void op_disable_outputs(void *ctx)
{
    sim_hal_t *s = ctx;
    for (int j = 0; j < 3; j++)
        s->u_applied[j] = 0;
    s->outputs_enabled = 0;
    s->watchdog_cut = 0;
}

static uint64_t op_time_ns(void *ctx)
{
    sim_hal_t *s = ctx;
    return mono_ns() + (uint64_t)s->late_ns;
}

/* One tick of the plant with the voltages held: 0, or -1 when the plant became singular. */
static int plant_tick(sim_hal_t *s)
{
    /* the watchdog: outputs off if the loop stopped kicking */
    if (s->cfg.watchdog_ticks > 0 && ++s->since_kick > s->cfg.watchdog_ticks) {
        op_disable_outputs(s);
        if (!s->watchdog_tripped) {
            s->watchdog_cut_at = s->plant.t;
            s->watchdog_cut_xy[0] = plant_q(&s->plant)[6];
            s->watchdog_cut_xy[1] = plant_q(&s->plant)[7];
        }
        s->watchdog_tripped = s->watchdog_cut = 1; /* latched: write_voltages refuses */
    }
    for (int j = 0; j < 3; j++)
        s->plant.motor_open[j] = fault_active(s, SIM_FAULT_MOTOR_OPEN, j, NULL);
    for (int j = 0; j < 3; j++) /* the motor's leads the other way round: the torque reverses */
        s->plant.u[j] = s->cfg.motor_sign[j] < 0 ? -s->u_applied[j] : s->u_applied[j];
    for (int k = 0; k < s->substeps; k++)
        if (plant_step(&s->plant, s->cfg.plant_step))
            return -1;
    s->tick++;
    /* keep the clock exact: t = tick * period, not a sum of rounded steps */
    s->plant.t = (double)s->tick * s->cfg.tick_period;
    return 0;
}

/* The tick boundary. Boundaries missed by a tick that ran late (injected: the robot's own
 * overrun) are skipped, never caught up in a burst: the plant moves on through them with the
 * voltages held, as a robot would, and the count goes back to the runtime, which faults if it
 * was driving and skips its clock ahead by as much. Paced to the wall clock, the host's own
 * lateness is not the robot's: a wake-up a period or more after its deadline (the process
 * stopped, preempted, a busy machine) moves the schedule on by as much, so the plant waits for
 * the loop and simulated time stands still through the stall; it is measured and reported. */
const double sim_hal_late_edges_us[SIM_LATE_BINS - 1] = {10,  20,  50,  100, 200, 500, 1e3, 2e3,
                                                         5e3, 1e4, 2e4, 5e4, 1e5, 2e5, 5e5, 1e6};

/* A paced tick's wake-up latency: how late after its deadline the loop runs again. */
static void wake_record(sim_hal_t *s, uint64_t late)
{
    s->wake_n++;
    s->wake_sum_ns += late;
    if (late > s->wake_max_ns)
        s->wake_max_ns = late;
    const uint64_t bin = late / SIM_WAKE_BIN_NS;
    s->wake_hist[bin < SIM_WAKE_BINS ? bin : SIM_WAKE_BINS - 1]++;
    int b = 0;
    while (b < SIM_LATE_BINS - 1 && (double)late >= 1e3 * sim_hal_late_edges_us[b])
        b++;
    s->late_hist[b]++;
}

const uint32_t *sim_hal_late_hist(const sim_hal_t *s) { return s->late_hist; }

static void edge_text(double us, char *buf, size_t len)
{
    if (us < 1e3)
        snprintf(buf, len, "%g us", us);
    else if (us < 1e6)
        snprintf(buf, len, "%g ms", us / 1e3);
    else
        snprintf(buf, len, "%g s", us / 1e6);
}

void sim_hal_format_late_hist(const uint32_t hist[SIM_LATE_BINS], char *buf, unsigned len)
{
    size_t at = 0;
    buf[0] = '\0';
    for (int b = 0; b < SIM_LATE_BINS; b++) {
        if (!hist[b])
            continue;
        char lo[16] = "", hi[16] = "", bin[40];
        if (b > 0)
            edge_text(sim_hal_late_edges_us[b - 1], lo, sizeof lo);
        if (b < SIM_LATE_BINS - 1)
            edge_text(sim_hal_late_edges_us[b], hi, sizeof hi);
        if (b == 0)
            snprintf(bin, sizeof bin, "< %s", hi);
        else if (b == SIM_LATE_BINS - 1)
            snprintf(bin, sizeof bin, ">= %s", lo);
        else { /* "10-20 us", "500 us-1 ms" */
            const char *sp = strchr(lo, ' ');
            if (sp && strcmp(sp, strchr(hi, ' ')) == 0)
                snprintf(bin, sizeof bin, "%.*s-%s", (int)(sp - lo), lo, hi);
            else
                snprintf(bin, sizeof bin, "%s-%s", lo, hi);
        }
        const int n = snprintf(buf + at, len - at, "%s%s %u", at ? ", " : "", bin, (unsigned)hist[b]);
        if (n < 0 || (size_t)n >= len - at)
            break;
        at += (size_t)n;
    }
    if (!at)
        snprintf(buf, len, "none");
}

void sim_hal_wake_stats(const sim_hal_t *s, double *mean_us, double *p99_us, double *max_us)
{
    *mean_us = s->wake_n ? (double)s->wake_sum_ns / (double)s->wake_n / 1e3 : 0.0;
    *max_us = (double)s->wake_max_ns / 1e3;
    uint64_t acc = 0, want = s->wake_n - s->wake_n / 100; /* the 99th percentile's rank */
    *p99_us = 0.0;
    for (int b = 0; b < SIM_WAKE_BINS && s->wake_n; b++)
        if ((acc += s->wake_hist[b]) >= want) {
            *p99_us = (double)(b + 1) * SIM_WAKE_BIN_NS / 1e3; /* the bin's upper edge */
            break;
        }
}

static int op_wait_tick(void *ctx)
{
    sim_hal_t *s = ctx;
    if (plant_tick(s)) {
        s->plant_error = 1;
        return -1;
    }
    const double period_ns = s->cfg.tick_period * 1e9;
    const int missed = (int)floor(s->late_ns / period_ns); /* the robot's late tick (injected) */
    s->late_ns = 0;
    for (int m = 0; m < missed; m++)
        if (plant_tick(s)) {
            s->plant_error = 1;
            return -1;
        }
    if (s->cfg.realtime) {
        const uint64_t deadline = s->wall_start_ns + (uint64_t)((double)s->tick * period_ns);
        struct timespec ts = {(time_t)(deadline / 1000000000ull), (long)(deadline % 1000000000ull)};
        int e;
        while ((e = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL)) != 0)
            if (e != EINTR)
                return -1; /* the tick source failed: an error, not a spin */
        const uint64_t now = mono_ns(), late = now > deadline ? now - deadline : 0;
        wake_record(s, late);
        if ((double)late >= period_ns) { /* a boundary passed with the loop not running: the host's */
            s->wall_start_ns += late;    /* time, not the robot's; the next deadline a period on */
            s->stalls++;
            s->stall_total_ns += late;
            if (late > s->stall_max_ns)
                s->stall_max_ns = late;
        }
    }
    return missed;
}

static void op_telemetry(void *ctx, const struct rrr_telemetry_frame *f)
{
    sim_hal_t *s = ctx;
    s->telemetry_frames++;
    if (s->cfg.on_telemetry)
        s->cfg.on_telemetry(s->cfg.user, f);
}

static void op_watchdog_kick(void *ctx)
{
    sim_hal_t *s = ctx;
    s->since_kick = 0;
}

int sim_hal_init(sim_hal_t *s, const sim_hal_config_t *cfg, const plant_params_t *p, const double q[PLANT_NQ],
                 const double qdot[PLANT_NQ])
{
    memset(s, 0, sizeof *s);
    if (!(cfg->tick_period > 0 && cfg->plant_step >= 0 && cfg->counts_per_rev > 0 && cfg->supply > 0))
        return -1;
    /* the voltages are held over the tick: the plant's steps divide it */
    const double step = cfg->plant_step > 0 ? cfg->plant_step : cfg->tick_period / ceil(cfg->tick_period / 1e-3 - 1e-9);
    double ratio = cfg->tick_period / step;
    int n = (int)lround(ratio);
    if (n < 1 || fabs(ratio - n) > 1e-9 * ratio || cfg->nfaults < 0 || cfg->nfaults > SIM_MAX_FAULTS)
        return -1;
    s->cfg = *cfg;
    s->cfg.plant_step = step;
    s->substeps = n;
    s->rng = cfg->seed ? cfg->seed : 0x9E3779B97F4A7C15ull;
    if (plant_init(&s->plant, p, q, qdot))
        return -1;
    for (int j = 0; j < 3; j++) {
        if (cfg->has_index && !(cfg->index_period[j] > 0))
            return -1;
        if (cfg->encoder_sign[j] != 1 && cfg->encoder_sign[j] != -1)
            return -1;
        if (cfg->motor_sign[j] != 1 && cfg->motor_sign[j] != -1)
            return -1;
        if (cfg->ideal_sensors && cfg->power_up_zero)
            return -1; /* an ideal sensor reads the joint angle itself */
        s->base_count[j] = cfg->count_offset[j];
        int64_t c = true_count(s, j);
        s->counter[j] = s->last_counter[j] = wrap32(c);
        s->position[j] = s->start_position[j] = c;
        if (cfg->has_index) {
            s->index_k[j] = index_period_of(s, j, plant_motor_angle(&s->plant, j));
            s->index_count[j] = s->counter[j]; /* no edge yet: what a reset capture register holds */
        }
    }
    s->outputs_enabled = 0;
    s->wall_start_ns = mono_ns();
    return 0;
}

rrr_hal_t sim_hal_bind(sim_hal_t *s)
{
    rrr_hal_t h = {
        .ctx = s,
        .read_joints = op_read_joints,
        .write_voltages = op_write_voltages,
        .disable_outputs = op_disable_outputs,
        .time_ns = op_time_ns,
        .wait_tick = op_wait_tick,
        .telemetry = op_telemetry,
        .watchdog_kick = op_watchdog_kick,
        /* a PWM's steps: the firmware learns what it applied; otherwise it is what was asked */
        .applied_voltages = s->cfg.pwm_steps > 0 ? op_applied_voltages : NULL,
    };
    return h;
}
