/* runtime_mock.h - the runtime's suites' mock HAL: scripted joint readings, recorded outputs, a
 * fake clock (the firmware reaches the world only through it), and the runtime on it at the
 * paper's start pose. Shared by test_runtime.c (the tick), test_runtime_config.c,
 * test_runtime_command.c and test_supervision.c, as the runtime's files are split. */
#ifndef RRR_TEST_RUNTIME_MOCK_H
#define RRR_TEST_RUNTIME_MOCK_H
#include "support.h"
#include "runtime/runtime.h"

/* ---- a mock HAL: scripted joint readings, recorded outputs, a fake clock ---- */
typedef struct {
    real_t theta[3], thetadot[3];
    int has_velocity, read_rc, write_rc, wait_rc;
    uint64_t now_ns, tick_cost_ns;
    real_t last_u[3];
    int writes, disables, kicks, frames, reads, waits;
    uint32_t last_seq;
    int seq_gaps;
} mock_t;

/* The scripted mock does not obey the dynamics (its joints ignore the voltages), so the drive
 * residual is off here (threshold 0); the closed-loop and campaign suites test it. */
void mock_config(rrr_config_t *c);
rrr_hal_t mock_hal(mock_t *m);
extern const rrr_model_t *const M; /* the paper's robot */
extern rrr_runtime_t RT;           /* the runtime under test */
/* The robot at rest at pose x; the mock reads its joint angles. */
void at_pose(mock_t *m, const real_t x[3], real_t y[6]);
/* The paper's start pose, and a mock HAL with the robot at rest there. */
extern const real_t X0[3];
rrr_hal_t at_start(mock_t *m, real_t y[6]);
/* The runtime on the mock at the start pose, in the mock's configuration. */
void init_on_mock(mock_t *m, real_t y[6], rrr_config_t *c);
/* A HOLD at (x, y, phi). */
rrr_traj_spec_t hold(real_t x, real_t y, real_t phi);
#endif
