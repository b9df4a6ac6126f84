/* sim_args.c - see sim_args.h. */
#include "sim_args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *USAGE =
    "usage: rrr-sim --scenario openloop|pd|pid|idle [options]\n"
    "       rrr-sim --replay LOG   (feed a recorded run's joint readings back through the firmware)\n"
    "  --duration S            run time [s] (openloop 1, pd 3, pid 5)\n"
    "  --csv OUT               write the run as CSV (one row every --csv-every s)\n"
    "  --csv-every S           CSV row interval [s] (default 0.01)\n"
    "  --x0 X,Y,PHI            start pose, at rest (pd 0.36,0.38,0.2; pid 0.40,0.38,0.02)\n"
    "  --voltages FILE         openloop: CSV 't,u1,u2,u3', each row held until the next\n"
    "  --xd X,Y,PHI            pd: target pose (default 0.45,0.51,0)\n"
    "  --move T                pd: a minimum-jerk move of T s to the target instead of a step\n"
    "  --circle CX,CY,R,W      pid: circle centre, radius [m], angular speed [rad/s] (0.30,0.40,0.12,pi/2)\n"
    "  --kp V[,V,V] --kd V[,V,V] --ki V[,V,V]   gains (pd 950/120; pid 2850/250/100)\n"
    "  --tick-hz HZ            control rate, 500..20000 (default 1000)\n"
    "  --K V[,V x6]            estimator gain K (default 100)\n"
    "  --estimator euler|newton|off   discretisation of (23) (default euler; off = y frozen)\n"
    "  --est-init-error B1,B2,B3,X,Y,PHI   yhat(0) - y(0) (default 0.02,-0.02,0.02,0.005,-0.005,0.02)\n"
    "  --sensors ideal|encoder exact theta and thetadot, or quantised counts (default encoder)\n"
    "  --counts N              encoder counts per joint revolution (default 100000)\n"
    "  --supply V              supply voltage of the sink (default 48)\n"
    "  --plant-step S          plant RK4 step [s] (default 1e-4)\n"
    "  --seed N                seed of the noise and fault generator (default 1)\n"
    "  --inject KIND:JOINT@T   fault injection, repeatable: encoder-stuck, encoder-glitch=N,\n"
    "                          encoder-noise=SIGMA, motor-open, sink-fail, overrun=MS\n"
    "  --realtime              pace the run to the wall clock\n"
    "  --missed-max N          paced: boundaries missed in one go that are only counted, not a\n"
    "                          fault (default 0: any missed boundary while driving is a fault)\n"
    "  --lcm URL               publish telemetry, status and acks on URL ('default': LCM's default,\n"
    "                          honouring LCM_DEFAULT_URL), and take commands on it\n"
    "  --lcm-every N           publish every Nth tick's telemetry (default 1: every tick)\n"
    "  --lcm-queue N           telemetry ring length, a power of two (default 8192)\n"
    "  --auth-key FILE         commands that can move the robot must come signed on RRR_COMMAND_SIGNED\n"
    "                          (HMAC-SHA256 with the key in FILE, mode 0600); stop, disarm, estop need not\n";

int sim_fail(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "rrr-sim: ");
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, "\n");
    return 2;
}

static int parse_num(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

/* "a,b,c" into exactly n numbers, or one number repeated n times when allow_one. */
static int parse_list(const char *s, double *out, int n, int allow_one)
{
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return -1;
    strcpy(buf, s);
    int k = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (k >= n || parse_num(tok, &out[k]))
            return -1;
        k++;
    }
    if (k == 1 && allow_one && n > 1) {
        for (int i = 1; i < n; i++)
            out[i] = out[0];
        return 0;
    }
    return k == n ? 0 : -1;
}

/* ---- the voltage file ---- */
typedef struct {
    int n, cap;
    double *t;
    double (*u)[3];
} volts_t;

static int load_voltages(const char *path, volts_t *v, char *msg, size_t msglen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(msg, msglen, "%s: %s", path, strerror(errno));
        return -1;
    }
    char line[512];
    int lineno = 0, rc = 0;
    memset(v, 0, sizeof *v);
    while (fgets(line, sizeof line, f)) {
        lineno++;
        size_t len = strlen(line);
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r' || line[len - 1] == ' '))
            line[--len] = '\0';
        if (lineno == 1) {
            if (strcmp(line, "t,u1,u2,u3") != 0) {
                snprintf(msg, msglen, "%s:1: expected the header 't,u1,u2,u3'", path);
                rc = -1;
                break;
            }
            continue;
        }
        if (len == 0)
            continue;
        double vals[4];
        if (parse_list(line, vals, 4, 0)) {
            snprintf(msg, msglen, "%s:%d: expected four finite numbers 't,u1,u2,u3'", path, lineno);
            rc = -1;
            break;
        }
        if (v->n > 0 && !(vals[0] > v->t[v->n - 1])) {
            snprintf(msg, msglen, "%s:%d: t = %g does not increase", path, lineno, vals[0]);
            rc = -1;
            break;
        }
        if (v->n == v->cap) {
            v->cap = v->cap ? 2 * v->cap : 64;
            v->t = realloc(v->t, sizeof(double) * (size_t)v->cap);
            v->u = realloc(v->u, sizeof(double[3]) * (size_t)v->cap);
            if (!v->t || !v->u) {
                snprintf(msg, msglen, "%s: out of memory", path);
                rc = -1;
                break;
            }
        }
        v->t[v->n] = vals[0];
        for (int i = 0; i < 3; i++)
            v->u[v->n][i] = vals[1 + i];
        v->n++;
    }
    if (rc == 0 && lineno == 0) {
        snprintf(msg, msglen, "%s: empty file (expected the header 't,u1,u2,u3')", path);
        rc = -1;
    }
    if (rc == 0 && v->n == 0) {
        snprintf(msg, msglen, "%s: no voltage rows after the header", path);
        rc = -1;
    }
    fclose(f);
    if (rc) { /* nothing half-read survives an error */
        free(v->t);
        free(v->u);
        v->t = NULL;
        v->u = NULL;
        v->n = v->cap = 0;
    }
    return rc;
}

int sim_args_parse(sim_args_t *a, int argc, char **argv)
{
    scenario_config_t c;
    const char *scen = NULL, *csv_path = NULL, *volt_path = NULL, *lcm_url = NULL, *replay_path = NULL;
    double csv_every = 0.01;
    int lcm_every = 1;
    unsigned lcm_queue = 8192;
    memset(a, 0, sizeof *a);
    size_t used = 0;
    for (int i = 1; i < argc; i++) {
        int n = snprintf(a->args + used, sizeof a->args - used, "%s%s", i > 1 ? " " : "", argv[i]);
        if (n < 0 || (size_t)n >= sizeof a->args - used)
            return sim_fail("arguments too long%s%s", "", "");
        used += (size_t)n;
    }
    /* first pass: the scenario sets the defaults the other options change */
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(USAGE, stdout);
            return 1;
        }
        if (strcmp(argv[i], "--scenario") == 0 && i + 1 < argc)
            scen = argv[i + 1];
        if (strcmp(argv[i], "--replay") == 0 && i + 1 < argc)
            replay_path = argv[i + 1];
    }
    if (replay_path && argc == 3) {
        a->replay_path = replay_path;
        return 0;
    }
    if (!scen) {
        fputs(USAGE, stderr);
        return sim_fail("%s%s", "--scenario is required", "");
    }
    if (strcmp(scen, "openloop") == 0)
        scenario_default(&c, SCEN_OPENLOOP);
    else if (strcmp(scen, "pd") == 0)
        scenario_default(&c, SCEN_PD);
    else if (strcmp(scen, "pid") == 0)
        scenario_default(&c, SCEN_PID);
    else if (strcmp(scen, "idle") == 0)
        scenario_default(&c, SCEN_IDLE);
    else
        return sim_fail("unknown scenario '%s'%s (openloop, pd, pid, idle)", scen, "");

    double move_T = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        double v[6];
        int takes = 1;
        if (strcmp(o, "--realtime") == 0) {
            c.hal.realtime = 1;
            continue;
        }
        if (!val)
            return sim_fail("option %s needs a value%s", o, "");
        if (strcmp(o, "--scenario") == 0) {
        } else if (strcmp(o, "--duration") == 0) {
            if (parse_num(val, &c.duration) || !(c.duration > 0))
                return sim_fail("--duration '%s': expected a positive number of seconds%s", val, "");
        } else if (strcmp(o, "--missed-max") == 0) {
            double n;
            if (parse_num(val, &n) || !(n >= 0 && n <= 1000) || n != floor(n))
                return sim_fail("--missed-max '%s': expected a whole number of ticks, 0 to 1000%s", val, "");
            c.rt.missed_max = (uint32_t)n;
        } else if (strcmp(o, "--csv") == 0) {
            csv_path = val;
        } else if (strcmp(o, "--csv-every") == 0) {
            if (parse_num(val, &csv_every) || !(csv_every > 0))
                return sim_fail("--csv-every '%s': expected a positive number of seconds%s", val, "");
        } else if (strcmp(o, "--x0") == 0) {
            if (parse_list(val, c.x0, 3, 0))
                return sim_fail("--x0 '%s': expected X,Y,PHI%s", val, "");
        } else if (strcmp(o, "--voltages") == 0) {
            volt_path = val;
        } else if (strcmp(o, "--xd") == 0) {
            if (parse_list(val, v, 3, 0))
                return sim_fail("--xd '%s': expected X,Y,PHI%s", val, "");
            for (int k = 0; k < 3; k++)
                c.traj.x1[k] = rr_from_double(v[k]);
        } else if (strcmp(o, "--move") == 0) {
            if (parse_num(val, &move_T) || !(move_T > 0))
                return sim_fail("--move '%s': expected a positive duration [s]%s", val, "");
        } else if (strcmp(o, "--circle") == 0) {
            if (parse_list(val, v, 4, 0))
                return sim_fail("--circle '%s': expected CX,CY,R,W%s", val, "");
            c.traj.centre[0] = rr_from_double(v[0]);
            c.traj.centre[1] = rr_from_double(v[1]);
            c.traj.radius = rr_from_double(v[2]);
            c.traj.omega = rr_from_double(v[3]);
        } else if (strcmp(o, "--kp") == 0 || strcmp(o, "--kd") == 0 || strcmp(o, "--ki") == 0) {
            if (parse_list(val, v, 3, 1))
                return sim_fail("%s '%s': expected V or V,V,V", o, val);
            for (int k = 0; k < 3; k++) {
                if (o[3] == 'p') {
                    c.rt.pd.Kp[k] = rr_from_double(v[k]);
                    c.rt.ctc.Kp[k] = rr_from_double(v[k]);
                } else if (o[3] == 'd') {
                    c.rt.pd.Kd[k] = rr_from_double(v[k]);
                    c.rt.ctc.Kd[k] = rr_from_double(v[k]);
                } else {
                    c.rt.ctc.Ki[k] = rr_from_double(v[k]);
                }
            }
        } else if (strcmp(o, "--tick-hz") == 0) {
            if (parse_num(val, &v[0]))
                return sim_fail("--tick-hz '%s': expected a number%s", val, "");
            c.rt.tick_hz = rr_from_double(v[0]);
        } else if (strcmp(o, "--K") == 0) {
            if (parse_list(val, v, 6, 1))
                return sim_fail("--K '%s': expected V or six values%s", val, "");
            for (int k = 0; k < 6; k++)
                c.rt.est.K[k] = rr_from_double(v[k]);
        } else if (strcmp(o, "--estimator") == 0) {
            if (strcmp(val, "euler") == 0)
                c.rt.est.method = RRR_EST_EULER;
            else if (strcmp(val, "newton") == 0)
                c.rt.est.method = RRR_EST_NEWTON;
            else if (strcmp(val, "off") == 0)
                c.rt.est.method = RRR_EST_FROZEN;
            else
                return sim_fail("--estimator '%s': expected euler, newton or off%s", val, "");
        } else if (strcmp(o, "--est-init-error") == 0) {
            if (parse_list(val, c.est_init_error, 6, 0))
                return sim_fail("--est-init-error '%s': expected six numbers%s", val, "");
        } else if (strcmp(o, "--sensors") == 0) {
            if (strcmp(val, "ideal") == 0)
                c.hal.ideal_sensors = 1;
            else if (strcmp(val, "encoder") == 0)
                c.hal.ideal_sensors = 0;
            else
                return sim_fail("--sensors '%s': expected ideal or encoder%s", val, "");
        } else if (strcmp(o, "--counts") == 0) {
            if (parse_num(val, &v[0]) || !(v[0] >= 4 && v[0] <= 1e9) || v[0] != floor(v[0]))
                return sim_fail("--counts '%s': expected a whole number from 4 to 1e9%s", val, "");
            c.hal.counts_per_rev = (int32_t)v[0];
        } else if (strcmp(o, "--supply") == 0) {
            if (parse_num(val, &c.hal.supply) || !(c.hal.supply > 0))
                return sim_fail("--supply '%s': expected a positive voltage%s", val, "");
        } else if (strcmp(o, "--plant-step") == 0) {
            if (parse_num(val, &c.hal.plant_step) || !(c.hal.plant_step > 0))
                return sim_fail("--plant-step '%s': expected a positive step [s]%s", val, "");
        } else if (strcmp(o, "--seed") == 0) {
            char *end;
            errno = 0;
            unsigned long long s = strtoull(val, &end, 10);
            if (end == val || *end || errno)
                return sim_fail("--seed '%s': expected a whole number%s", val, "");
            c.hal.seed = s;
        } else if (strcmp(o, "--lcm") == 0) {
            lcm_url = val;
        } else if (strcmp(o, "--auth-key") == 0) {
            a->auth_key = val;
        } else if (strcmp(o, "--lcm-every") == 0) {
            if (parse_num(val, &v[0]) || !(v[0] >= 1 && v[0] <= 1e6) || v[0] != floor(v[0]))
                return sim_fail("--lcm-every '%s': expected a whole number >= 1%s", val, "");
            lcm_every = (int)v[0];
        } else if (strcmp(o, "--lcm-queue") == 0) {
            if (parse_num(val, &v[0]) || !(v[0] >= 2 && v[0] <= 1048576) || v[0] != floor(v[0]) ||
                ((unsigned)v[0] & ((unsigned)v[0] - 1)))
                return sim_fail("--lcm-queue '%s': expected a power of two from 2 to 1048576%s", val, "");
            lcm_queue = (unsigned)v[0];
        } else if (strcmp(o, "--replay") == 0) {
            return sim_fail("--replay takes only the log: rrr-sim --replay LOG%s%s", "", "");
        } else if (strcmp(o, "--inject") == 0) {
            char msg[256];
            if (sim_hal_parse_fault(&c.hal, val, msg, sizeof msg))
                return sim_fail("--inject: %s%s", msg, "");
        } else {
            (void)takes;
            return sim_fail("unknown option '%s'%s (see --help)", o, "");
        }
        i++;
    }
    if (move_T > 0) {
        if (c.kind != SCEN_PD)
            return sim_fail("--move applies to --scenario pd%s%s", "", "");
        c.traj.kind = RRR_TRAJ_MINJERK;
        for (int k = 0; k < 3; k++)
            c.traj.x0[k] = rr_from_double(c.x0[k]);
        c.traj.T = rr_from_double(move_T);
    }
    volts_t volts = {0, 0, NULL, NULL};
    if (c.kind == SCEN_OPENLOOP) {
        if (!volt_path)
            return sim_fail("--scenario openloop needs --voltages FILE%s%s", "", "");
        char msg[600];
        if (load_voltages(volt_path, &volts, msg, sizeof msg))
            return sim_fail("%s%s", msg, "");
        c.volts.n = volts.n;
        c.volts.t = volts.t;
        c.volts.u = (const double(*)[3])volts.u;
        a->vt = volts.t;
        a->vu = volts.u;
    } else if (volt_path) {
        return sim_fail("--voltages applies to --scenario openloop%s%s", "", "");
    }
    /* refuse a bad configuration before any file is written */
    rrr_err_t e = rrr_config_check(&c.rt);
    if (c.kind != SCEN_OPENLOOP && e != RRR_OK)
        return sim_fail("configuration refused: %s%s", rrr_strerror(e), "");
    if (c.kind == SCEN_OPENLOOP && !(c.rt.tick_hz >= 500 && c.rt.tick_hz <= 20000))
        return sim_fail("--tick-hz: expected 500..20000%s%s", "", "");
    double q0[9];
    if (plant_ik(&c.plant, c.x0, q0))
        return sim_fail("--x0: the start pose is unreachable%s%s", "", "");
    if (c.kind != SCEN_OPENLOOP) {
        rrr_traj_t tr;
        e = rrr_traj_set(&tr, &rrr_model_paper, &c.traj);
        if (e != RRR_OK)
            return sim_fail("the desired motion is refused: %s%s", rrr_strerror(e), "");
    }
    a->c = c;
    a->scen = scen;
    a->csv_path = csv_path;
    a->volt_path = volt_path;
    a->lcm_url = lcm_url;
    if (a->auth_key && !lcm_url)
        return sim_fail("--auth-key needs --lcm%s%s", "", "");
    a->csv_every = csv_every;
    a->lcm_every = lcm_every;
    a->lcm_queue = lcm_queue;
    a->move_T = move_T;
    return 0;
}

void sim_args_free(sim_args_t *a)
{
    free(a->vt);
    free(a->vu);
    a->vt = NULL;
    a->vu = NULL;
}
