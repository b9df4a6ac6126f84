/*
 * command.h - a command to the runtime as data (from LCM on the host, from the
 * serial link on a board); rrr_runtime_command() checks and applies it.
 */
#ifndef RRR_COMMAND_H
#define RRR_COMMAND_H

#include <stdint.h>

#include "control/control_pid.h"
#include "control/control_pd.h"

/* Commands, applied at a tick boundary (between two ticks). */
typedef enum {
    RRR_CMD_ARM = 1,        /* IDLE -> ARMED, holding the present estimated pose */
    RRR_CMD_DISARM = 2,     /* -> IDLE, outputs off */
    RRR_CMD_STOP = 3,       /* outputs off now, -> IDLE */
    RRR_CMD_CLEAR = 4,      /* FAULT -> IDLE if the sensing and the estimate are healthy; ESTOP -> IDLE */
    RRR_CMD_SETPOINT = 5,   /* ARMED/RUNNING -> RUNNING: minimum-jerk move from the present target to pose in
                               move_time (0: a step) */
    RRR_CMD_GAINS = 6,      /* law and gains (checked, (17) for the PID) */
    RRR_CMD_CIRCLE = 7,     /* RUNNING: circle centre circle[0..1], radius circle[2], speed circle[3], phi pose[2] */
    RRR_CMD_ESTOP = 9,      /* any mode -> ESTOP: outputs off, latched until CLEAR */
    RRR_CMD_HEARTBEAT = 10, /* changes nothing; refreshes the command heartbeat */
    RRR_CMD_SAVE = 11,      /* a board, in IDLE: keep the configuration in flash (config_store.h) */
    RRR_CMD_DEFAULTS = 12,  /* a board, in IDLE: the defaults, kept in flash (gains now, the rest at boot) */
    RRR_CMD_HOME = 13,      /* BOOT or IDLE -> HOMING: reference the joints (homing.h), then IDLE, homed */
    RRR_CMD_JIG = 14        /* BOOT or IDLE -> IDLE, a robot without referencing: it stands at pose (its jig) now */
} rrr_cmd_type_t;

typedef struct {
    uint8_t type; /* rrr_cmd_type_t */
    uint8_t law;  /* rrr_law_t (0 PD, 1 PID), for GAINS */
    real_t pose[RRR_NLEG];
    real_t move_time;    /* [s] */
    rrr_pd_gains_t pd;   /* GAINS with law PD */
    rrr_pid_gains_t pid; /* GAINS with law PID (computed-torque PID) */
    real_t circle[4];
} rrr_cmd_t;

#endif
