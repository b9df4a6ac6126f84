/* sim_lcm.c - rrr-sim's LCM side: telemetry and status out, commands in (sim_lcm.h). */
#include "sim_lcm.h"

#include "control/gains_sampled.h"
#include "gains_words.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

int sim_lcm_open(sim_lcm_t *s, const char *url, unsigned queue, int every, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->every = every;
    s->lcm = rrr_lcm_open(url, queue, err, errlen);
    return s->lcm ? 0 : -1;
}

int sim_lcm_require_auth(sim_lcm_t *s, const char *key_path, char *err, size_t errlen)
{
    uint8_t key[256];
    int n = rrr_lcm_load_key(key_path, key, sizeof key, err, errlen);
    if (n < 0)
        return -1;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    /* nothing signed before this run (less 5 s of clock skew) is accepted */
    const int64_t now_us = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
    rrr_lcm_set_key(s->lcm, key, (size_t)n, now_us - 5000000);
    memset(key, 0, sizeof key);
    s->auth_required = 1;
    return 0;
}

void sim_lcm_run_info(sim_lcm_t *s, const char *args, double tick_hz, const real_t yhat0[6], const rrr_model_t *model,
                      const char *plant_robot, uint32_t plant_hash)
{
    rrr_run_info_t r;
    memset(&r, 0, sizeof r);
    r.tick_hz = tick_hz;
    r.robot = (char *)(model->source ? model->source : "");
    r.robot_hash = (int64_t)model->source_hash;
    r.plant_robot = (char *)plant_robot;
    r.plant_robot_hash = (int64_t)plant_hash;
    for (int k = 0; k < 6; k++)
        r.yhat0[k] = rr_to_double(yhat0[k]);
    const char *rt = RR_TYPE_NAME;
    rrr_lcm_push_run_info(s->lcm, &r, args, rt);
}

static void push_status(sim_lcm_t *s, const rrr_runtime_t *rt, int64_t utime)
{
    rrr_lcm_stats_t st;
    rrr_lcm_stats(s->lcm, &st);
    rrr_status_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.seq = s->status_seq++;
    m.mode = (int8_t)rt->safety.mode;
    m.fault = (int8_t)rt->safety.fault;
    m.fault_value = rr_to_double(rt->safety.fault_value);
    m.ticks = (int32_t)rt->tick;
    m.overruns = (int32_t)rt->overruns;
    m.worst_tick_ns = (int32_t)rt->worst_ns;
    m.limit_ticks = (int32_t)rt->limit_ticks;
    m.telemetry_sent = (int32_t)st.published;
    m.telemetry_dropped = (int32_t)st.dropped;
    m.commands_accepted = (int32_t)s->cmd_accepted;
    m.commands_rejected = (int32_t)s->cmd_rejected;
    m.auth_bad_tag = (int32_t)s->auth.bad_tag;
    m.auth_replayed = (int32_t)s->auth.replayed;
    m.auth_unsigned = (int32_t)s->auth.unsigned_motion;
    m.auth_ahead = (int32_t)s->auth.ahead;
    m.commands_dropped = (int32_t)st.commands_dropped;
    m.stops_coalesced = (int32_t)st.stops_coalesced;
    m.commands_unanswered = (int32_t)s->cmd_unanswered;
    rrr_lcm_push_status(s->lcm, &m, rt->safety.fault ? rrr_strerror(rt->safety.fault) : "");
}

void sim_lcm_row(sim_lcm_t *s, const scenario_row_t *r)
{
    if (!r->frame)
        return;
    const int64_t utime = (int64_t)llround(r->t * 1e6);
    if (s->rows++ % (uint32_t)s->every == 0)
        rrr_lcm_push_telemetry(s->lcm, r->frame, utime, r->q, r->q + 3);
    if (r->t + 1e-9 >= s->next_status) {
        push_status(s, r->rt, utime);
        s->next_status += 0.2; /* 5 Hz */
    }
}

static int finite_all(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Every numeric field of a command is finite (whatever its type uses). */
static int fields_finite(const rrr_command_t *m)
{
    return finite_all(m->pose, 3) && finite_all(m->kp, 3) && finite_all(m->kd, 3) && finite_all(m->ki, 3) &&
           finite_all(m->circle, 4) && isfinite(m->move_time);
}

/* The paper's scenarios as commands: PD to x_d = (0.45, 0.51, 0); the PID circle. */
static rrr_err_t apply_scenario(rrr_runtime_t *rt, const char *name, char *reason, size_t len)
{
    rrr_cmd_t c;
    memset(&c, 0, sizeof c);
    scenario_config_t d;
    if (scenario_named(&d, name)) {
        snprintf(reason, len, "unknown scenario '%s' (pd, pid)", name);
        return RRR_E_ARG;
    }
    if (rt->safety.mode != RRR_MODE_IDLE && !rrr_safety_driving(&rt->safety)) {
        snprintf(reason, len, "%s", rrr_strerror(RRR_E_STATE));
        return RRR_E_STATE;
    }
    /* check the motion first, so that a refusal changes nothing */
    rrr_traj_t tr;
    rrr_err_t e = rrr_traj_set(&tr, rt->m, &d.traj);
    if (e == RRR_OK)
        e = rrr_config_check(&d.rt);
    if (e != RRR_OK) {
        snprintf(reason, len, "%s", rrr_strerror(e));
        return e;
    }
    c.type = RRR_CMD_GAINS;
    c.law = (uint8_t)d.rt.law;
    c.pd = d.rt.pd;
    c.pid = d.rt.pid;
    e = rrr_runtime_command(rt, &c);
    if (e == RRR_OK && rt->safety.mode == RRR_MODE_IDLE) {
        c.type = RRR_CMD_ARM;
        e = rrr_runtime_command(rt, &c);
    }
    if (e == RRR_OK) {
        if (d.traj.kind == RRR_TRAJ_CIRCLE) {
            c.type = RRR_CMD_CIRCLE;
            c.circle[0] = d.traj.centre[0];
            c.circle[1] = d.traj.centre[1];
            c.circle[2] = d.traj.radius;
            c.circle[3] = d.traj.omega;
            c.pose[2] = d.traj.phi;
        } else {
            c.type = RRR_CMD_SETPOINT;
            memcpy(c.pose, d.traj.x1, sizeof c.pose);
            c.move_time = 0;
        }
        e = rrr_runtime_command(rt, &c);
    }
    snprintf(reason, len, "%s", rrr_strerror(e));
    return e;
}

rrr_err_t sim_lcm_to_cmd(const rrr_command_t *m, rrr_cmd_t *c, char *reason, size_t len)
{
    memset(c, 0, sizeof *c);
    if (m->type == RRR_LCM_MALFORMED) {
        snprintf(reason, len, "malformed command message (does not decode as rrr.command_t)");
        return RRR_E_ARG;
    }
    if (!fields_finite(m)) {
        snprintf(reason, len, "%s in a numeric field", rrr_strerror(RRR_E_NONFINITE));
        return RRR_E_NONFINITE;
    }
    /* SAVE and DEFAULTS decode too: the bench (rrr-hil-plant) forwards them to its board, whose
     * main keeps the configuration in flash; a simulation refuses them (sim_lcm_apply) */
    if (!((m->type >= RRR_COMMAND_T_ARM && m->type <= RRR_COMMAND_T_CIRCLE) || m->type == RRR_COMMAND_T_ESTOP ||
          m->type == RRR_COMMAND_T_HEARTBEAT || m->type == RRR_COMMAND_T_SAVE || m->type == RRR_COMMAND_T_DEFAULTS ||
          m->type == RRR_COMMAND_T_HOME || m->type == RRR_COMMAND_T_JIG)) {
        snprintf(reason, len, "unknown command type %d", m->type);
        return RRR_E_ARG;
    }
    c->type = (uint8_t)m->type;
    c->law = (uint8_t)m->law;
    c->move_time = rr_from_double(m->move_time);
    for (int i = 0; i < 3; i++) {
        c->pose[i] = rr_from_double(m->pose[i]);
        c->pd.Kp[i] = c->pid.Kp[i] = rr_from_double(m->kp[i]);
        c->pd.Kd[i] = c->pid.Kd[i] = rr_from_double(m->kd[i]);
        c->pid.Ki[i] = rr_from_double(m->ki[i]);
    }
    for (int i = 0; i < 4; i++)
        c->circle[i] = rr_from_double(m->circle[i]);
    return RRR_OK;
}

void sim_lcm_reason(const rrr_runtime_t *rt, const rrr_command_t *m, rrr_err_t e, char *reason, size_t len)
{
    static const char *const names[] = {"boot", "idle", "running", "fault", "armed", "estop", "homing"};
    rrr_cmd_t c;
    char ignored[80];
    if (e == RRR_E_STATE && rt)
        snprintf(reason, len, "not allowed in mode %s", (unsigned)rt->safety.mode < 7 ? names[rt->safety.mode] : "?");
    else if (e == RRR_E_CONFIG && m->type == RRR_COMMAND_T_HOME)
        snprintf(reason, len,
                 "HOME needs a robot file with referencing (stops, index): this robot was started at a "
                 "known pose (on a jig) and needs no homing");
    else if (e == RRR_E_CONFIG && m->type == RRR_COMMAND_T_JIG)
        snprintf(reason, len, "JIG is for a robot without referencing: this one homes (HOME)");
    else if (e == RRR_E_DRIVE && rt)
        snprintf(reason, len, "%s, first at t = %.4g s of the path", rrr_strerror(e), rr_to_double(rt->refused_at));
    else if (!((e == RRR_E_GAINS || e == RRR_E_GAINS_RATE) && m->type == RRR_COMMAND_T_GAINS &&
               sim_lcm_to_cmd(m, &c, ignored, sizeof ignored) == RRR_OK &&
               gains_words_command(&c, rt ? rt->m : NULL, rt ? &rt->cfg : NULL, e, reason,
                                   len))) /* else the condition is named */
        snprintf(reason, len, "%s", rrr_strerror(e));
}

rrr_err_t sim_lcm_apply(rrr_runtime_t *rt, const rrr_command_t *m, char *reason, size_t len)
{
    if (m->type == RRR_COMMAND_T_SAVE || m->type == RRR_COMMAND_T_DEFAULTS) {
        snprintf(reason, len,
                 "%s is for a board: it keeps the configuration in the board's flash, and a simulation has none "
                 "(the board, or rrr-board-sim, takes it)",
                 m->type == RRR_COMMAND_T_SAVE ? "SAVE" : "DEFAULTS");
        return RRR_E_ARG;
    }
    if (m->type == RRR_COMMAND_T_SCENARIO && fields_finite(m)) /* otherwise refused below */
        return apply_scenario(rt, m->scenario ? m->scenario : "", reason, len);
    rrr_cmd_t c;
    rrr_err_t e = sim_lcm_to_cmd(m, &c, reason, len);
    if (e != RRR_OK)
        return e;
    e = rrr_runtime_command(rt, &c);
    sim_lcm_reason(rt, m, e, reason, len);
    return e;
}

rrr_err_t sim_lcm_admit(const rrr_command_t *m, rrr_auth_t auth, int auth_required, sim_auth_counts_t *n, char *reason,
                        size_t len)
{
    /* anyone may stop the robot, however the stop arrives (counted, but obeyed); only the
     * key's holder may move it */
    const int stop = rrr_lcm_is_stop(m->type);
    const char *why = NULL;
    if (auth == RRR_AUTH_BAD_TAG)
        n->bad_tag++, why = "signature does not verify";
    else if (auth == RRR_AUTH_REPLAYED)
        n->replayed++, why = "replayed or old counter";
    else if (auth == RRR_AUTH_AHEAD)
        n->ahead++, why = "counter ahead of the clock (more than 10 s)";
    else if (auth_required && auth != RRR_AUTH_OK && !stop)
        n->unsigned_motion++, why = "unsigned command that could move the robot";
    if (!why || stop)
        return RRR_OK;
    snprintf(reason, len, "%s", why);
    return RRR_E_ARG;
}

#define ACKS_REFUSED_PER_TICK 16

void sim_lcm_between(sim_lcm_t *s, rrr_runtime_t *rt, double t)
{
    rrr_command_t m;
    char scen[64], reason[256];
    rrr_auth_t auth;
    unsigned refusals = 0;
    while (rrr_lcm_pop_command(s->lcm, &m, scen, sizeof scen, &auth)) {
        const int stop = rrr_lcm_is_stop(m.type);
        rrr_err_t e = sim_lcm_admit(&m, auth, s->auth_required, &s->auth, reason, sizeof reason);
        if (e == RRR_OK)
            e = sim_lcm_apply(rt, &m, reason, sizeof reason);
        /* a flood must not turn into a flood of answers that starves the intake: stops and
         * accepted commands are always answered, refusals up to ACKS_REFUSED_PER_TICK a tick;
         * the rest are counted (status: commands_unanswered) */
        if (e != RRR_OK && !stop && refusals++ >= ACKS_REFUSED_PER_TICK) {
            s->cmd_rejected++;
            s->cmd_unanswered++;
            continue;
        }
        rrr_command_ack_t a;
        memset(&a, 0, sizeof a);
        a.utime = (int64_t)llround(t * 1e6);
        a.seq = m.seq;
        a.type = m.type;
        a.accepted = e == RRR_OK;
        a.error = (int8_t)e;
        if (e == RRR_OK)
            s->cmd_accepted++;
        else
            s->cmd_rejected++;
        rrr_lcm_push_ack(s->lcm, &a, e == RRR_OK ? "accepted" : reason);
    }
}

void sim_lcm_discard(sim_lcm_t *s)
{
    if (!s->lcm)
        return;
    rrr_lcm_stats_t st;
    rrr_lcm_close(s->lcm, &st);
    s->lcm = NULL;
}

unsigned long long sim_lcm_close(sim_lcm_t *s)
{
    if (!s->lcm)
        return 0;
    rrr_lcm_stats_t st;
    rrr_lcm_close(s->lcm, &st); /* drains the ring first */
    s->lcm = NULL;
    printf("telemetry (LCM)     %llu queued, %llu published, %llu dropped, %llu publish errors\n",
           (unsigned long long)st.pushed, (unsigned long long)st.published, (unsigned long long)st.dropped,
           (unsigned long long)st.publish_errors);
    if (s->auth_required)
        printf("authentication      %u bad tag, %u replayed, %u ahead of the clock, %u unsigned refused\n",
               s->auth.bad_tag, s->auth.replayed, s->auth.ahead, s->auth.unsigned_motion);
    printf("publish cost        %.2f us per message (max %.1f us); commands %llu received, %u accepted, %u refused\n",
           st.published ? 1e-3 * (double)st.publish_ns_total / (double)st.published : 0.0,
           1e-3 * (double)st.publish_ns_max, (unsigned long long)st.commands_received, s->cmd_accepted,
           s->cmd_rejected);
    if (st.commands_dropped || st.stops_coalesced || s->cmd_unanswered)
        printf("command intake      %llu dropped (queue full), %llu stops coalesced (obeyed), %u refusals unanswered\n",
               (unsigned long long)st.commands_dropped, (unsigned long long)st.stops_coalesced, s->cmd_unanswered);
    return (unsigned long long)st.published;
}
