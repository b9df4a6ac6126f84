/* libFuzzer target: the command decoders and the validator. The input is decoded as an
 * LCM rrr.command_t and as a link COMMAND payload; whatever decodes is applied to a
 * running runtime (mock HAL). A refused command must change nothing; an accepted one
 * must leave a finite, reachable motion. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lcm_io.h"
#include "io/link.h"
#include "rrr_command_t.h"
#include "runtime/runtime.h"
#include "sim_lcm.h"

static int m_read(void *c, hal_joints_t *j)
{
    (void)c;
    static const real_t th[3] = {RR(2.152565588), RR(-2.710704976), RR(-0.921202447)};
    for (int i = 0; i < 3; i++) {
        j->theta[i] = th[i];
        j->thetadot[i] = RR(0.0);
        j->counts[i] = 0;
    }
    j->has_velocity = 1;
    j->rad_per_count = RR(0.0);
    return 0;
}
static int m_write(void *c, const real_t u[3]) { (void)c; (void)u; return 0; }
static void m_disable(void *c) { (void)c; }
static uint64_t m_time(void *c) { (void)c; return 0; }
static int m_wait(void *c) { (void)c; return 0; }
static void m_kick(void *c) { (void)c; }

static rrr_runtime_t rt;

static void fresh(void)
{
    rrr_hal_t h = {NULL, m_read, m_write, m_disable, m_time, m_wait, NULL, m_kick, NULL};
    rrr_config_t cfg;
    rrr_config_default(&cfg);
    cfg.check_compute_time = 0;
    const real_t y0[6] = {RR(-2.450285954), RR(-1.668745685), RR(-2.085473699), RR(0.36), RR(0.38), RR(0.2)};
    rrr_traj_spec_t s;
    memset(&s, 0, sizeof s);
    s.x1[0] = RR(0.36), s.x1[1] = RR(0.38), s.x1[2] = RR(0.2);
    if (rrr_runtime_init(&rt, &rrr_model_paper, &cfg, &h) != RRR_OK || rrr_runtime_start(&rt, &s, y0) != RRR_OK)
        abort();
    rrr_runtime_tick(&rt);
}

static void check_apply(const rrr_cmd_t *c)
{
    rrr_traj_spec_t before = rt.traj.spec;
    rrr_config_t cfg_before = rt.cfg;
    rrr_err_t e = rrr_runtime_command(&rt, c);
    if (e != RRR_OK) {
        if (memcmp(&before, &rt.traj.spec, sizeof before) != 0 || memcmp(&cfg_before, &rt.cfg, sizeof cfg_before) != 0)
            abort(); /* a refused command changed something */
    } else {
        real_t x[3], xd[3], xdd[3];
        rrr_traj_pose(&rt.traj.spec, RR(0.5), x, xd, xdd);
        for (int i = 0; i < 3; i++)
            if (!rr_isfinite(x[i]) || !rr_isfinite(xd[i]) || !rr_isfinite(xdd[i]))
                abort();
    }
    rrr_runtime_tick(&rt); /* and the loop goes on */
    for (int i = 0; i < 3; i++)
        if (!rr_isfinite(rt.u[i]))
            abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fresh();
    rrr_command_t m;
    memset(&m, 0, sizeof m);
    if (rrr_lcm_command_wellformed(data, size) && rrr_command_t_decode(data, 0, (int)size, &m) >= 0) {
        rrr_cmd_t c;
        char reason[200];
        if (sim_lcm_to_cmd(&m, &c, reason, sizeof reason) == RRR_OK)
            check_apply(&c);
        rrr_command_t_decode_cleanup(&m);
    }
    rrr_cmd_t c;
    if (link_get_command(data, size, &c) == RRR_OK)
        check_apply(&c);
    return 0;
}
