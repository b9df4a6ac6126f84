/*
 * sim_hal.h - the simulated HAL: the plant behind the HAL contract.
 *
 * Encoders: counts per joint revolution (default 100,000: a 2500-line
 * quadrature encoder on the motor shaft through the 1:10 gear), int32 counters
 * that wrap, converted to radians continuously across the wrap. Voltage sink
 * saturating at the supply (default 48 V) and reporting it. A virtual clock
 * that advances one tick per wait_tick (optionally paced to the wall clock),
 * a watchdog, and fault injection (all off by default), driven by a seeded
 * generator so every run is reproducible.
 *
 * time_ns is the host's monotonic clock (plus injected lateness). A late tick
 * is reported by wait_tick as missed tick boundaries: that is the injected
 * lateness only (--inject overrun=MS, the robot's own late tick), paced or not.
 * The host is not the robot: paced to the wall clock (realtime), a host that
 * runs the loop late (a stall of the process, a busy machine) stops simulated
 * time for as long. The plant does not move on while the controller is not
 * running; the schedule of deadlines moves on by the lateness instead, which is
 * measured (sim_hal_wake_stats, sim_hal_late_hist) and never simulated.
 */
#ifndef RRR_SIM_HAL_H
#define RRR_SIM_HAL_H

#include <stdint.h>

#include "hal.h"
#include "plant.h"

typedef enum {
    SIM_FAULT_ENCODER_STUCK,  /* the counter freezes */
    SIM_FAULT_ENCODER_GLITCH, /* the counter jumps by N counts, once */
    SIM_FAULT_ENCODER_NOISE,  /* gaussian noise of SIGMA counts on every reading */
    SIM_FAULT_MOTOR_OPEN,     /* the motor's leads disconnect: no torque */
    SIM_FAULT_SINK_FAIL,      /* the voltage sink fails: write returns an error, output zero */
    SIM_FAULT_OVERRUN,        /* one tick runs late by MS milliseconds */
    SIM_FAULT_INDEX_DEAD,     /* the index pulse no longer latches: no index edge from then on */
    SIM_FAULT__COUNT
} sim_fault_kind_t;

#define SIM_MAX_FAULTS 16

/* the wake-up latency histogram: 2 us bins up to 10 ms (the last bin holds the rest) */
#define SIM_WAKE_BIN_NS 2000u
#define SIM_WAKE_BINS 5000
/* the lateness histogram for a report: 1-2-5 bins from 10 us to 1 s (sim_hal_late_edges_us:
 * bin b holds [edge[b-1], edge[b]), bin 0 below edge[0], the last one from 1 s on) */
#define SIM_LATE_BINS 17
extern const double sim_hal_late_edges_us[SIM_LATE_BINS - 1];

typedef struct {
    sim_fault_kind_t kind;
    int joint;    /* 0..2 (ignored by overrun) */
    double t;     /* activation time [s] */
    double value; /* N counts, SIGMA counts, or MS */
    int fired;    /* internal: one-shot faults already applied */
} sim_fault_t;

typedef struct {
    double tick_period;      /* [s], default 1e-3 */
    double plant_step;       /* [s]; the tick period must be a multiple. 0 (the default): the tick in
                                equal steps of at most 1 ms (one step per tick at 1 kHz), where the
                                plant's RK4 is within 1.5e-11 m of a 1e-5 s run after 10 s */
    int ideal_sensors;       /* 1: exact theta and thetadot (the paper's assumption) */
    int32_t counts_per_rev;  /* per joint revolution, default 100000 */
    int32_t count_offset[3]; /* the counters' value at theta = 0 (to test wrap) */
    double supply;           /* [V], default 48 */
    int pwm_steps;           /* > 0: the voltage quantised like a PWM bridge of that many steps over the
                                supply, |u| / supply * steps truncated in real_t as the board does
                                (4200 on the F405 board); 0: continuous */
    int realtime;            /* 1: pace wait_tick to the wall clock (absolute deadlines) */
    int watchdog_ticks;      /* outputs off after this many ticks without a kick; 0 = off */
    /* A robot that powers up where it is: the counters read 0 at the plant's start and theta
     * counts from there (the controller must home to know where the joints are); 0: theta is
     * the joint angle (the robot as if homed, count_offset at theta = 0) */
    int power_up_zero;
    /* The index capture (hal.h, version 2): an index pulse once per index_period[j] [rad] of
     * joint j, at index_angle[j] + k index_period[j], a quarter count wide; its rising edge
     * latches the counter (met from below at its lower end, from above at its upper end). */
    int has_index;
    double index_angle[3], index_period[3];
    int index_from_above[3]; /* 1: index_angle is the pulse's upper end (the edge met travelling down:
                                a joint that homes against its max stop), 0: its lower end */
    /* The wiring's truth: a motor or an encoder connected the other way round (-1); default 1 */
    int motor_sign[3], encoder_sign[3];
    uint64_t seed;
    int nfaults;
    sim_fault_t faults[SIM_MAX_FAULTS];
    /* where telemetry frames go (NULL: dropped); called from the tick */
    void (*on_telemetry)(void *user, const struct rrr_telemetry_frame *f);
    void *user;
} sim_hal_config_t;

typedef struct {
    sim_hal_config_t cfg;
    plant_t plant;
    int substeps;  /* plant steps per tick */
    uint64_t tick; /* ticks completed */
    uint64_t rng;
    int32_t counter[3];        /* the raw counters */
    int32_t last_counter[3];   /* previous reading, for wrap-safe accumulation */
    int64_t position[3];       /* accumulated counts since start */
    int64_t base_count[3];     /* counts at theta = 0 */
    int glitch[3];             /* applied glitch offsets */
    int64_t start_position[3]; /* power_up_zero: the counts at the start */
    int64_t index_k[3];        /* the index period the joint is in: floor((theta - index_angle) / period) */
    int32_t index_count[3];    /* the counter latched at the last index edge */
    uint32_t index_edges[3];   /* index edges since the start */
    double read_q[3];          /* the true joint angles at the last reading */
    double u_cmd[3];           /* last commanded voltages */
    double u_applied[3];       /* what the plant sees */
    real_t u_out[3];           /* with pwm_steps: what the duties apply, for applied_voltages */
    int saturated;
    int sink_failed;
    int outputs_enabled;
    int since_kick;
    int watchdog_tripped;      /* the watchdog cut the outputs at least once */
    double watchdog_cut_at;    /* the plant's time at its first cut [s] (valid when watchdog_tripped) */
    double watchdog_cut_xy[2]; /* the platform's x, y then [m] */
    int watchdog_cut;          /* the outputs held off by the watchdog until disable_outputs */
    double late_ns;            /* injected lateness of the current tick */
    uint64_t wall_start_ns;    /* paced: the wall clock's time of the plant's t = 0, moved on by the
                                  host's stalls (simulated time stood still through them) */
    /* paced: the wake-up latency after each deadline (sim_hal_wake_stats) */
    uint64_t wake_n, wake_sum_ns, wake_max_ns;
    uint32_t wake_hist[SIM_WAKE_BINS];
    uint32_t late_hist[SIM_LATE_BINS];
    /* paced: wake-ups a whole period or more late (the host did not run the loop through a tick
     * boundary): how many, the longest, and the wall time they took in all [ns] */
    uint64_t stalls, stall_max_ns, stall_total_ns;
    int plant_error;
    /* counters */
    uint64_t writes, saturations, telemetry_frames;
} sim_hal_t;

void sim_hal_default_config(sim_hal_config_t *cfg);

/* Start the simulated world at plant state (q, qdot). Returns 0 or -1 (bad config). */
int sim_hal_init(sim_hal_t *s, const sim_hal_config_t *cfg, const plant_params_t *p, const double q[PLANT_NQ],
                 const double qdot[PLANT_NQ]);

/* The HAL table bound to s. */
/* A PWM bridge of `steps` duty steps over `supply` [V], as the F405 board computes it in real_t
 * (board_hal.c): the duty (truncated toward zero), *sat set when |u| exceeds the supply, and the
 * voltage the duty applies, which the HAL reports (applied_voltages). */
real_t sim_hal_pwm(real_t u, int steps, double supply, unsigned *duty, int *sat);

rrr_hal_t sim_hal_bind(sim_hal_t *s);

/* A paced run's wake-up latency after the tick deadlines so far [us]: mean, 99th percentile
 * (to the histogram's 2 us bins), max; zeros before any paced tick. */
void sim_hal_wake_stats(const sim_hal_t *s, double *mean_us, double *p99_us, double *max_us);

/* The lateness histogram (SIM_LATE_BINS counts, edges sim_hal_late_edges_us) and the host's
 * stalls: wake-ups a period or more late, through which simulated time stood still. */
const uint32_t *sim_hal_late_hist(const sim_hal_t *s);

/* The histogram's non-empty bins as text, "< 10 us 1890, 10-20 us 95, ..., 200-500 ms 1" (or
 * "none" when empty), into buf of len bytes. */
void sim_hal_format_late_hist(const uint32_t hist[SIM_LATE_BINS], char *buf, unsigned len);

/* The plant's time [s]. */
static inline double sim_hal_time(const sim_hal_t *s) { return s->plant.t; }

#endif
