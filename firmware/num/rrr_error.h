/*
 * rrr_error.h - the error codes of the whole runtime, one enum, one string each.
 * Functions that can fail return rrr_err_t; callers never ignore it.
 */
#ifndef RRR_ERROR_H
#define RRR_ERROR_H

typedef enum {
    RRR_OK = 0,
    RRR_E_ARG,              /* an argument is out of its documented range */
    RRR_E_NONFINITE,        /* NaN or infinity in an input or a result */
    RRR_E_SINGULAR,         /* a matrix is singular (a zero pivot) */
    RRR_E_ILL_COND,         /* a matrix is too badly conditioned to trust */
    RRR_E_UNREACHABLE,      /* a pose the legs cannot reach */
    RRR_E_NEAR_SINGULAR,    /* a pose too close to a singularity of the mechanism */
    RRR_E_NO_CONVERGENCE,   /* an iteration did not converge */
    RRR_E_ASSEMBLY,         /* a solution in another assembly mode than Delta_s(-1,-1,-1) */
    RRR_E_GAINS,            /* gains violate their conditions (Kp, Kd > 0; (17)) */
    RRR_E_CONFIG,           /* a configuration value is out of range */
    RRR_E_HAL,              /* a HAL operation reported failure */
    RRR_E_OVERRUN,          /* a tick missed its deadline */
    RRR_E_ENCODER,          /* an encoder reading is implausible (jump, stale) */
    RRR_E_RESIDUAL,         /* the estimator lost the robot: constraint residual too big */
    RRR_E_STATE,            /* the call is not allowed in the current mode */
    RRR_E_SPEED,            /* a joint moves faster than its limit */
    RRR_E_TRACKING,         /* the joint tracking error exceeds its limit */
    RRR_E_WATCHDOG,         /* the HAL's watchdog cut the outputs */
    RRR_E_SATURATION,       /* the voltage stayed at its limit longer than allowed */
    RRR_E_HEARTBEAT,        /* no command within the heartbeat period */
    RRR_E_BRANCH,           /* the platform is on another solution of its joint angles than the target's */
    RRR_E_GAINS_RATE,       /* gains too high for the tick rate: the sampled loop would be unstable */
    RRR_E_DRIVE,            /* a motion needs more speed or voltage than the drive gives */
    RRR_E_DRIVE_RESIDUAL,   /* a joint does not move as its drive makes it (frozen counter, open motor) */
    RRR_E_RESET,            /* the board restarted other than at power-on (watchdog, brown-out, reset pin) */
    RRR_E_NOT_HOMED,        /* the robot's pose is unknown: HOME it (or start it on a jig) */
    RRR_E_WIRING_NO_MOTION, /* homing: a joint does not move when driven (motor or encoder not connected) */
    RRR_E_WIRING_REVERSED,  /* homing: a joint moves against its drive (motor or encoder polarity reversed) */
    RRR_E_HOME_NO_STOP,     /* homing: no end stop within the joint's travel */
    RRR_E_HOME_SHORT,       /* homing: stalled short of its end stop (bound by the chain, an obstacle) */
    RRR_E_HOME_NO_INDEX,    /* homing: no index edge within a motor turn (index not connected) */
    RRR_E_JOINT_LIMIT,      /* a motion leaves the joints' range (a referenced robot's end stops) */
    RRR_E_LOST_COUNTS,      /* homed: an index edge elsewhere than the reference puts it, or none */
    RRR_E_HOME_PATH,        /* homing: the start or homing's path may have left the assembly (homing_path.h) */
    RRR_E__COUNT
} rrr_err_t;

/* A short English text for an error code (never NULL). */
const char *rrr_strerror(rrr_err_t err);

#endif /* RRR_ERROR_H */
