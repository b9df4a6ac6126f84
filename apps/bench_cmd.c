/* bench_cmd.c - the bench's commands to a board, and the paper's scenarios as commands (bench_cmd.h). */
#include "bench_cmd.h"

#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "scenario.h"

#define KINDS                                                                                                          \
    "arm, disarm, stop, estop, clear, heartbeat, save, defaults, home, jig, setpoint, move, circle, gains, scenario"

/* The comma-separated fields after the command's name: at most max, each up to 63 bytes. */
static int split(const char *s, char f[][64], int max)
{
    int n = 0;
    while (s && *s) {
        const char *comma = strchr(s, ',');
        const size_t len = comma ? (size_t)(comma - s) : strlen(s);
        if (n == max || len >= 64)
            return -1;
        memcpy(f[n], s, len);
        f[n++][len] = '\0';
        s = comma ? comma + 1 : NULL;
        if (comma && !*s)
            return -1; /* a trailing comma: an empty field */
    }
    return n;
}

static int number(const char *s, double lo, double hi, double *v)
{
    return cli_parse_double(s, strlen(s), v) == 0 && *v >= lo && *v <= hi ? 0 : -1;
}

/* A gain: one number for the three joints, or three joined by '/'. */
static int gain(const char *s, real_t g[3])
{
    double v[3];
    int n = 0;
    const char *p = s;
    for (;;) {
        const char *slash = strchr(p, '/');
        const size_t len = slash ? (size_t)(slash - p) : strlen(p);
        if (n == 3 || cli_parse_double(p, len, &v[n]) || !(v[n] >= 0 && v[n] <= 1e9))
            return -1;
        n++;
        if (!slash)
            break;
        p = slash + 1;
    }
    if (n == 2)
        return -1;
    for (int i = 0; i < 3; i++)
        g[i] = rr_from_double(v[n == 1 ? 0 : i]);
    return 0;
}

int bench_cmd_scenario(const char *name, bench_cmd_t *out, char *err, size_t errlen)
{
    scenario_config_t d;
    if (scenario_named(&d, name)) {
        snprintf(err, errlen, "scenario '%s': expected pd or pid", name);
        return -1;
    }
    memset(out->c, 0, sizeof out->c);
    rrr_cmd_t *g = &out->c[0], *m = &out->c[2];
    g->type = RRR_CMD_GAINS;
    g->law = (uint8_t)d.rt.law;
    g->pd = d.rt.pd;
    g->pid = d.rt.pid;
    out->c[1].type = RRR_CMD_ARM;
    out->arm_at = 1;
    if (d.traj.kind == RRR_TRAJ_CIRCLE) {
        m->type = RRR_CMD_CIRCLE;
        m->circle[0] = d.traj.centre[0];
        m->circle[1] = d.traj.centre[1];
        m->circle[2] = d.traj.radius;
        m->circle[3] = d.traj.omega;
        m->pose[2] = d.traj.phi;
    } else {
        m->type = RRR_CMD_SETPOINT;
        memcpy(m->pose, d.traj.x1, sizeof m->pose);
    }
    out->n = 3;
    return 0;
}

int bench_cmd_parse(const char *spec, bench_cmd_t *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    out->arm_at = -1;
    const char *colon = strchr(spec, ':');
    if (!colon || cli_parse_double(spec, (size_t)(colon - spec), &out->t) || !(out->t >= 0 && out->t <= 1e6)) {
        snprintf(err, errlen, "'%s': expected T:CMD[,V...] with T in [0, 1e6] s and CMD one of %s", spec, KINDS);
        return -1;
    }
    char f[8][64];
    const int nf = split(colon + 1, f, 8);
    if (nf < 1) {
        snprintf(err, errlen, "'%s': expected T:CMD[,V...] (no empty field) with CMD one of %s", spec, KINDS);
        return -1;
    }
    static const struct {
        const char *name;
        int type;
    } bare[] = {{"arm", RRR_CMD_ARM},     {"disarm", RRR_CMD_DISARM},     {"stop", RRR_CMD_STOP},
                {"estop", RRR_CMD_ESTOP}, {"clear", RRR_CMD_CLEAR},       {"heartbeat", RRR_CMD_HEARTBEAT},
                {"save", RRR_CMD_SAVE},   {"defaults", RRR_CMD_DEFAULTS}, {"home", RRR_CMD_HOME}};
    const char *kind = f[0];
    const int nv = nf - 1;
    rrr_cmd_t *c = &out->c[0];
    out->n = 1;
    for (unsigned k = 0; k < sizeof bare / sizeof bare[0]; k++)
        if (strcmp(kind, bare[k].name) == 0) {
            if (nv) {
                snprintf(err, errlen, "'%s': %s takes no values", spec, kind);
                return -1;
            }
            c->type = (uint8_t)bare[k].type;
            return 0;
        }
    double v[6];
    if (strcmp(kind, "jig") == 0) { /* the robot stands at X,Y,PHI now (its jig) */
        if (nv != 3) {
            snprintf(err, errlen, "'%s': jig takes X,Y,PHI", spec);
            return -1;
        }
        for (int i = 0; i < 3; i++)
            if (number(f[1 + i], -1e3, 1e3, &v[i])) {
                snprintf(err, errlen, "'%s': jig's value '%s': expected a number in [-1e3, 1e3] (m, rad)", spec,
                         f[1 + i]);
                return -1;
            }
        c->type = RRR_CMD_JIG;
        for (int i = 0; i < 3; i++)
            c->pose[i] = rr_from_double(v[i]);
        return 0;
    }
    if (strcmp(kind, "setpoint") == 0 || strcmp(kind, "move") == 0) {
        const int move = kind[0] == 'm';
        if (!(nv == 4 || (!move && nv == 3))) {
            snprintf(err, errlen, "'%s': %s takes X,Y,PHI%s", spec, kind, move ? ",MOVE" : "[,MOVE]");
            return -1;
        }
        for (int i = 0; i < nv; i++)
            if (number(f[1 + i], i < 3 ? -1e3 : 0, i < 3 ? 1e3 : 600, &v[i])) {
                static const char *const name[] = {"X", "Y", "PHI", "MOVE"};
                snprintf(err, errlen, "'%s': %s's %s '%s': expected %s", spec, kind, name[i], f[1 + i],
                         i < 3 ? "a number in [-1e3, 1e3] (m, rad)" : "a move time in [0, 600] s");
                return -1;
            }
        if (move && !(v[3] > 0)) {
            snprintf(err, errlen, "'%s': move's MOVE must be > 0 s (a step is setpoint,X,Y,PHI)", spec);
            return -1;
        }
        c->type = RRR_CMD_SETPOINT;
        for (int i = 0; i < 3; i++)
            c->pose[i] = rr_from_double(v[i]);
        c->move_time = rr_from_double(nv == 4 ? v[3] : 0.0);
        return 0;
    }
    if (strcmp(kind, "circle") == 0) {
        if (nv != 4 && nv != 5) {
            snprintf(err, errlen, "'%s': circle takes CX,CY,R,W[,PHI]", spec);
            return -1;
        }
        for (int i = 0; i < nv; i++)
            if (number(f[1 + i], -1e6, 1e6, &v[i])) {
                snprintf(err, errlen, "'%s': circle's value '%s': expected a number in [-1e6, 1e6]", spec, f[1 + i]);
                return -1;
            }
        c->type = RRR_CMD_CIRCLE;
        for (int i = 0; i < 4; i++)
            c->circle[i] = rr_from_double(v[i]);
        c->pose[2] = rr_from_double(nv == 5 ? v[4] : 0.0);
        return 0;
    }
    if (strcmp(kind, "gains") == 0) {
        const int pid = nv >= 1 && strcmp(f[1], "pid") == 0, pd = nv >= 1 && strcmp(f[1], "pd") == 0;
        if (!(pd && nv == 3) && !(pid && nv == 4)) {
            snprintf(err, errlen, "'%s': gains takes pd,KP,KD or pid,KP,KI,KD (each one number or three joined by '/')",
                     spec);
            return -1;
        }
        c->type = RRR_CMD_GAINS;
        c->law = (uint8_t)(pid ? RRR_LAW_PID : RRR_LAW_PD);
        for (int i = 2; i <= nv; i++) {
            real_t g[3];
            if (gain(f[i], g)) {
                snprintf(err, errlen, "'%s': gain '%s': expected a number in [0, 1e9], or three joined by '/'", spec,
                         f[i]);
                return -1;
            }
            const char which = i == 2 ? 'P' : (pid && i == 3) ? 'I' : 'D'; /* KP KD, or KP KI KD */
            for (int j = 0; j < 3; j++) {
                if (which == 'P')
                    c->pd.Kp[j] = c->pid.Kp[j] = g[j];
                else if (which == 'I')
                    c->pid.Ki[j] = g[j];
                else
                    c->pd.Kd[j] = c->pid.Kd[j] = g[j];
            }
        }
        return 0;
    }
    if (strcmp(kind, "scenario") == 0) {
        if (nv != 1) {
            snprintf(err, errlen, "'%s': scenario takes pd or pid", spec);
            return -1;
        }
        const double t = out->t;
        char why[128];
        if (bench_cmd_scenario(f[1], out, why, sizeof why)) {
            snprintf(err, errlen, "'%s': %s", spec, why);
            return -1;
        }
        out->t = t;
        return 0;
    }
    snprintf(err, errlen, "'%s': unknown command '%s' (expected one of %s)", spec, kind, KINDS);
    return -1;
}

const char *bench_cmd_name(unsigned type)
{
    static const char *const names[] = {"?", "arm",   "disarm",    "stop", "clear",    "setpoint", "gains", "circle",
                                        "?", "estop", "heartbeat", "save", "defaults", "home",     "jig"};
    return type < sizeof names / sizeof names[0] ? names[type] : "?";
}
