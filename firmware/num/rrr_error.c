/* rrr_error.c - the runtime's error codes as strings (rrr_error.h). */
#include "num/rrr_error.h"

const char *rrr_strerror(rrr_err_t err)
{
    switch (err) {
    case RRR_OK: return "ok";
    case RRR_E_ARG: return "argument out of range";
    case RRR_E_NONFINITE: return "NaN or infinity";
    case RRR_E_SINGULAR: return "singular matrix";
    case RRR_E_ILL_COND: return "matrix too badly conditioned";
    case RRR_E_UNREACHABLE: return "pose unreachable by the legs";
    case RRR_E_NEAR_SINGULAR: return "pose too close to a singularity";
    case RRR_E_NO_CONVERGENCE: return "iteration did not converge";
    case RRR_E_ASSEMBLY: return "solution in another assembly mode";
    case RRR_E_GAINS: return "gains violate their conditions";
    case RRR_E_CONFIG: return "configuration value out of range";
    case RRR_E_HAL: return "HAL operation failed";
    case RRR_E_OVERRUN: return "tick overrun (deadline missed)";
    case RRR_E_ENCODER: return "implausible encoder reading";
    case RRR_E_RESIDUAL: return "constraint residual too large (estimator lost)";
    case RRR_E_STATE: return "not allowed in the current mode";
    case RRR_E_SPEED: return "joint speed beyond its limit";
    case RRR_E_TRACKING: return "tracking error beyond its limit";
    case RRR_E_WATCHDOG: return "watchdog cut the outputs";
    case RRR_E_SATURATION: return "voltage saturated for too long";
    case RRR_E_HEARTBEAT: return "command heartbeat lost";
    case RRR_E_GAINS_RATE: return "gains too high for the tick rate (sampled loop unstable with a gain margin of 2)";
    case RRR_E_DRIVE: return "motion needs more than the drive gives (joint speed or voltage, with margin)";
    case RRR_E_DRIVE_RESIDUAL: return "joint does not move as its drive makes it (frozen counter, open motor)";
    case RRR_E_RESET: return "the board restarted other than at power-on (watchdog, brown-out, reset pin)";
    case RRR_E_NOT_HOMED: return "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)";
    case RRR_E_WIRING_NO_MOTION: return "joint does not move when driven: motor or encoder not connected";
    case RRR_E_WIRING_REVERSED: return "joint moves against its drive: motor or encoder polarity reversed";
    case RRR_E_HOME_NO_STOP: return "no end stop within the joint's travel, or the time it takes (homing)";
    case RRR_E_HOME_SHORT: return "stalled short of its end stop: bound by the chain or an obstacle (homing)";
    case RRR_E_HOME_NO_INDEX: return "no index edge within a motor turn: index not connected (homing)";
    case RRR_E_JOINT_LIMIT: return "motion leaves the joints' range (the end stops, less 0.02 rad)";
    case RRR_E_LOST_COUNTS:
        return "encoder lost counts: an index edge came elsewhere than the reference puts it, or not at all (not "
               "homed)";
    case RRR_E_HOME_PATH:
        return "homing's path from where the robot started may have left its assembly: move it by hand into the "
               "checked region and home again (homing)";
    case RRR_E_BRANCH: return "platform on another solution of the joint angles (working mode)";
    case RRR_E__COUNT: break;
    }
    return "unknown error";
}
