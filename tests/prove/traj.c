/* traj.c - make prove: the tick's trajectory stage (rrr_traj_sample: the pose at time t, then the
 * joint targets by rrr_kin_ik_joints) at any time t (every Q12.19 value, RR_NAN among them), on
 * the paths the tick follows: the paper's circle (the PID scenario) and a minimum-jerk move from
 * the PD scenario's start to its target (what a SETPOINT command starts), each validated by
 * rrr_traj_set as the runtime does. tests/prove/tick.c covers the rest of the tick with the
 * targets held. Eva must find no run-time error, whatever t. */
#include "__fc_builtin.h"
#include "robot/model.h"
#include "runtime/paper.h"
#include "control/trajectory.h"

static void any_time(const rrr_traj_spec_t *spec)
{
    rrr_traj_t traj;
    if (rrr_traj_set(&traj, &rrr_model_built, spec) != RRR_OK)
        return;
    real_t x_d[RRR_NLEG];
    rrr_ik_t target;
    if (rrr_traj_sample(&traj, &rrr_model_built, Frama_C_int_interval(INT32_MIN, INT32_MAX), x_d, &target) == RRR_OK)
        Frama_C_show_each_reached(target.thetaddot[0]); /* prove.sh: the sample was analysed */
}

int main(void)
{
    rrr_paper_scenario_t pd, pid;
    rrr_paper_scenario(0, &pd);
    rrr_paper_scenario(1, &pid);
    any_time(&pid.traj); /* the circle */
    rrr_traj_spec_t move = pd.traj;
    move.kind = RRR_TRAJ_MINJERK;
    move.T = RR(1.0);
    for (int i = 0; i < RRR_NLEG; i++)
        move.x0[i] = rr_from_double(pd.x0[i]);
    any_time(&move);
    return 0;
}
