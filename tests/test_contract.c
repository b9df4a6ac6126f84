/* The contract shared by the firmware and the LCM messages (so the Python tools, which use the
 * generated constants), checked value by value: the error codes, the modes, the limit bits, the
 * command types and the laws. A code added on one side only fails here, by name. */
#include <string.h>
#include "support.h"

#include "runtime/command.h"
#include "control/laws.h"
#include "rrr_command_ack_t.h"
#include "rrr_command_t.h"
#include "num/rrr_error.h"
#include "rrr_telemetry_t.h"
#include "runtime/runtime.h"
#include "runtime/safety.h"
#include "runtime/telemetry.h"

typedef struct {
    const char *name;
    int firmware, lcm;
} pair_t;

static void check(const char *what, const pair_t *p, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (p[k].firmware != p[k].lcm)
            fail_msg("%s %s: firmware %d, lcmtypes %d", what, p[k].name, p[k].firmware, p[k].lcm);
}

static void test_error_codes(void **st)
{
    (void)st;
    static const pair_t p[] = {
    {"OK", RRR_OK, RRR_COMMAND_ACK_T_E_OK},
    {"E_ARG", RRR_E_ARG, RRR_COMMAND_ACK_T_E_ARG},
    {"E_NONFINITE", RRR_E_NONFINITE, RRR_COMMAND_ACK_T_E_NONFINITE},
    {"E_SINGULAR", RRR_E_SINGULAR, RRR_COMMAND_ACK_T_E_SINGULAR},
    {"E_ILL_COND", RRR_E_ILL_COND, RRR_COMMAND_ACK_T_E_ILL_COND},
    {"E_UNREACHABLE", RRR_E_UNREACHABLE, RRR_COMMAND_ACK_T_E_UNREACHABLE},
    {"E_NEAR_SINGULAR", RRR_E_NEAR_SINGULAR, RRR_COMMAND_ACK_T_E_NEAR_SINGULAR},
    {"E_NO_CONVERGENCE", RRR_E_NO_CONVERGENCE, RRR_COMMAND_ACK_T_E_NO_CONVERGENCE},
    {"E_ASSEMBLY", RRR_E_ASSEMBLY, RRR_COMMAND_ACK_T_E_ASSEMBLY},
    {"E_GAINS", RRR_E_GAINS, RRR_COMMAND_ACK_T_E_GAINS},
    {"E_CONFIG", RRR_E_CONFIG, RRR_COMMAND_ACK_T_E_CONFIG},
    {"E_HAL", RRR_E_HAL, RRR_COMMAND_ACK_T_E_HAL},
    {"E_OVERRUN", RRR_E_OVERRUN, RRR_COMMAND_ACK_T_E_OVERRUN},
    {"E_ENCODER", RRR_E_ENCODER, RRR_COMMAND_ACK_T_E_ENCODER},
    {"E_RESIDUAL", RRR_E_RESIDUAL, RRR_COMMAND_ACK_T_E_RESIDUAL},
    {"E_STATE", RRR_E_STATE, RRR_COMMAND_ACK_T_E_STATE},
    {"E_SPEED", RRR_E_SPEED, RRR_COMMAND_ACK_T_E_SPEED},
    {"E_TRACKING", RRR_E_TRACKING, RRR_COMMAND_ACK_T_E_TRACKING},
    {"E_WATCHDOG", RRR_E_WATCHDOG, RRR_COMMAND_ACK_T_E_WATCHDOG},
    {"E_SATURATION", RRR_E_SATURATION, RRR_COMMAND_ACK_T_E_SATURATION},
    {"E_HEARTBEAT", RRR_E_HEARTBEAT, RRR_COMMAND_ACK_T_E_HEARTBEAT},
    {"E_BRANCH", RRR_E_BRANCH, RRR_COMMAND_ACK_T_E_BRANCH},
    {"E_GAINS_RATE", RRR_E_GAINS_RATE, RRR_COMMAND_ACK_T_E_GAINS_RATE},
    {"E_DRIVE", RRR_E_DRIVE, RRR_COMMAND_ACK_T_E_DRIVE},
    {"E_DRIVE_RESIDUAL", RRR_E_DRIVE_RESIDUAL, RRR_COMMAND_ACK_T_E_DRIVE_RESIDUAL},
    {"E_RESET", RRR_E_RESET, RRR_COMMAND_ACK_T_E_RESET},
    {"E_NOT_HOMED", RRR_E_NOT_HOMED, RRR_COMMAND_ACK_T_E_NOT_HOMED},
    {"E_WIRING_NO_MOTION", RRR_E_WIRING_NO_MOTION, RRR_COMMAND_ACK_T_E_WIRING_NO_MOTION},
    {"E_WIRING_REVERSED", RRR_E_WIRING_REVERSED, RRR_COMMAND_ACK_T_E_WIRING_REVERSED},
    {"E_HOME_NO_STOP", RRR_E_HOME_NO_STOP, RRR_COMMAND_ACK_T_E_HOME_NO_STOP},
    {"E_HOME_SHORT", RRR_E_HOME_SHORT, RRR_COMMAND_ACK_T_E_HOME_SHORT},
    {"E_HOME_NO_INDEX", RRR_E_HOME_NO_INDEX, RRR_COMMAND_ACK_T_E_HOME_NO_INDEX},
    {"E_JOINT_LIMIT", RRR_E_JOINT_LIMIT, RRR_COMMAND_ACK_T_E_JOINT_LIMIT},
    {"E_LOST_COUNTS", RRR_E_LOST_COUNTS, RRR_COMMAND_ACK_T_E_LOST_COUNTS},
    {"E_HOME_PATH", RRR_E_HOME_PATH, RRR_COMMAND_ACK_T_E_HOME_PATH},
    };
    check("error", p, sizeof p / sizeof p[0]);
    assert_int_equal(sizeof p / sizeof p[0], RRR_E__COUNT); /* every code has its constant */
    for (int e = 0; e < RRR_E__COUNT; e++)              /* and its words */
        assert_true(strlen(rrr_strerror((rrr_err_t)e)) > 0 && strcmp(rrr_strerror((rrr_err_t)e), "unknown error") != 0);
}

static void test_modes_and_limits(void **st)
{
    (void)st;
    static const pair_t p[] = {
    {"BOOT", RRR_MODE_BOOT, RRR_TELEMETRY_T_MODE_BOOT},
    {"IDLE", RRR_MODE_IDLE, RRR_TELEMETRY_T_MODE_IDLE},
    {"RUNNING", RRR_MODE_RUNNING, RRR_TELEMETRY_T_MODE_RUNNING},
    {"FAULT", RRR_MODE_FAULT, RRR_TELEMETRY_T_MODE_FAULT},
    {"ARMED", RRR_MODE_ARMED, RRR_TELEMETRY_T_MODE_ARMED},
    {"ESTOP", RRR_MODE_ESTOP, RRR_TELEMETRY_T_MODE_ESTOP},
    {"HOMING", RRR_MODE_HOMING, RRR_TELEMETRY_T_MODE_HOMING},
        {"LIMIT_VOLTAGE", RRR_LIMIT_VOLTAGE, RRR_TELEMETRY_T_LIMIT_VOLTAGE},
        {"LIMIT_SINK", RRR_LIMIT_SINK, RRR_TELEMETRY_T_LIMIT_SINK},
        {"LIMIT_ANTIWINDUP", RRR_LIMIT_ANTIWINDUP, RRR_TELEMETRY_T_LIMIT_ANTIWINDUP},
    };
    check("mode or limit", p, sizeof p / sizeof p[0]);
}

static void test_commands_and_laws(void **st)
{
    (void)st;
    static const pair_t p[] = {
    {"ARM", RRR_CMD_ARM, RRR_COMMAND_T_ARM},
    {"DISARM", RRR_CMD_DISARM, RRR_COMMAND_T_DISARM},
    {"STOP", RRR_CMD_STOP, RRR_COMMAND_T_STOP},
    {"CLEAR", RRR_CMD_CLEAR, RRR_COMMAND_T_CLEAR},
    {"SETPOINT", RRR_CMD_SETPOINT, RRR_COMMAND_T_SETPOINT},
    {"GAINS", RRR_CMD_GAINS, RRR_COMMAND_T_GAINS},
    {"CIRCLE", RRR_CMD_CIRCLE, RRR_COMMAND_T_CIRCLE},
    {"ESTOP", RRR_CMD_ESTOP, RRR_COMMAND_T_ESTOP},
    {"HEARTBEAT", RRR_CMD_HEARTBEAT, RRR_COMMAND_T_HEARTBEAT},
    {"SAVE", RRR_CMD_SAVE, RRR_COMMAND_T_SAVE},
    {"DEFAULTS", RRR_CMD_DEFAULTS, RRR_COMMAND_T_DEFAULTS},
    {"HOME", RRR_CMD_HOME, RRR_COMMAND_T_HOME},
    {"JIG", RRR_CMD_JIG, RRR_COMMAND_T_JIG},
        {"LAW_PD", RRR_LAW_PD, RRR_COMMAND_T_LAW_PD},
        {"LAW_PID (pid)", RRR_LAW_PID, RRR_COMMAND_T_LAW_PID},
    };
    check("command", p, sizeof p / sizeof p[0]);
    assert_string_equal(rrr_law_ops(RRR_LAW_PD)->name, "pd");
    assert_string_equal(rrr_law_ops(RRR_LAW_PID)->name, "pid");
    assert_null(rrr_law_ops(2));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_codes),
        cmocka_unit_test(test_modes_and_limits),
        cmocka_unit_test(test_commands_and_laws),
    };
    return cmocka_run_group_tests_name("contract", tests, NULL, NULL);
}
