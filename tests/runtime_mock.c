/* runtime_mock.c - the mock HAL the runtime's suites share (runtime_mock.h). */
#include "runtime_mock.h"

#include <string.h>

/* The scripted mock does not obey the dynamics (its joints ignore the voltages), so the drive
 * residual is off here (threshold 0); the closed-loop and campaign suites test it. */
void mock_config(rrr_config_t *c)
{
    rrr_config_default(c);
    c->dobs.d_max = c->dobs.slow_max = c->dobs.long_max = RR(0.0);
}

const rrr_model_t *const M = &rrr_model_paper;

static int m_read(void *c, hal_joints_t *j)
{
    mock_t *m = c;
    m->reads++;
    m->now_ns += m->tick_cost_ns; /* the reading "takes" this long */
    for (int i = 0; i < 3; i++) {
        j->theta[i] = m->theta[i];
        j->thetadot[i] = m->thetadot[i];
        j->counts[i] = (int32_t)(m->theta[i] * 1e5f);
    }
    j->has_velocity = m->has_velocity;
    j->rad_per_count = 0;
    return m->read_rc;
}
static int m_write(void *c, const real_t u[3])
{
    mock_t *m = c;
    m->writes++;
    memcpy(m->last_u, u, sizeof m->last_u);
    return m->write_rc;
}
static void m_disable(void *c)
{
    mock_t *m = c;
    m->disables++;
    m->last_u[0] = m->last_u[1] = m->last_u[2] = 0;
}
static uint64_t m_time(void *c) { return ((mock_t *)c)->now_ns; }
static int m_wait(void *c)
{
    mock_t *m = c;
    m->waits++;
    m->now_ns += 1000000;
    return m->wait_rc;
}
static void m_telemetry(void *c, const struct rrr_telemetry_frame *f)
{
    mock_t *m = c;
    if (m->frames > 0 && f->seq != m->last_seq + 1)
        m->seq_gaps++;
    m->last_seq = f->seq;
    m->frames++;
}
static void m_kick(void *c) { ((mock_t *)c)->kicks++; }

rrr_hal_t mock_hal(mock_t *m)
{
    rrr_hal_t h = {m, m_read, m_write, m_disable, m_time, m_wait, m_telemetry, m_kick, NULL};
    return h;
}

rrr_runtime_t RT;

/* The robot at rest at pose x; the mock reads its joint angles. */
void at_pose(mock_t *m, const real_t x[3], real_t y[6])
{
    rrr_ik_t ik;
    assert_int_equal(rrr_kin_ik(M, x, NULL, NULL, &ik), RRR_OK);
    memset(m, 0, sizeof *m);
    for (int i = 0; i < 3; i++) {
        m->theta[i] = ik.theta[i];
        y[i] = ik.beta[i];
        y[3 + i] = x[i];
    }
    m->has_velocity = 1;
    m->tick_cost_ns = 2000;
}

/* The paper's start pose, and a mock HAL with the robot at rest there. */
const real_t X0[3] = {RR(0.36), RR(0.38), RR(0.2)};

rrr_hal_t at_start(mock_t *m, real_t y[6])
{
    at_pose(m, X0, y);
    return mock_hal(m);
}

/* The runtime on the mock at the start pose, in the mock's configuration. */
void init_on_mock(mock_t *m, real_t y[6], rrr_config_t *c)
{
    rrr_hal_t h = at_start(m, y);
    mock_config(c);
    assert_int_equal(rrr_runtime_init(&RT, M, c, &h), RRR_OK);
}

rrr_traj_spec_t hold(real_t x, real_t y, real_t phi)
{
    rrr_traj_spec_t s;
    memset(&s, 0, sizeof s);
    s.kind = RRR_TRAJ_HOLD;
    s.x1[0] = x;
    s.x1[1] = y;
    s.x1[2] = phi;
    return s;
}
