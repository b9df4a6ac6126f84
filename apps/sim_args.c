/* sim_args.c - rrr-sim's command line into a scenario configuration (sim_args.h). */
#include "sim_args.h"
#include "robot_file.h"

#include "cli.h"
#include "fault_spec.h"
#include "gains_words.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *USAGE =
    "usage: rrr-sim --scenario openloop|pd|pid|idle|excite [options]\n"
    "       rrr-sim --replay LOG   (feed a recorded run's joint readings back through the firmware)\n"
    "  --duration S            run time [s] (openloop 1, pd 3, pid 5, idle 10, excite 20; excite: a\n"
    "                          persistently exciting motion under PD, for rrr-identify). 0: until stopped\n"
    "                          by SIGINT or SIGTERM (a paced closed loop: with --realtime); a signal ends\n"
    "                          any run at its next tick with its summary and its files complete\n"
    "  --csv OUT               write the run as CSV (one row every --csv-every s)\n"
    "  --csv-every S           CSV row interval [s] (default 0.01)\n"
    "  --x0 X,Y,PHI            start pose, at rest (pd 0.36,0.38,0.2; pid 0.40,0.38,0.02)\n"
    "  --home                  the robot powers up where it is (the counters read 0 there) and homes\n"
    "                          first (wiring check, to the stops, to the index; docs/bring-up.md), then\n"
    "                          runs the scenario from where homing parked it (a --move, a circle near\n"
    "                          it, idle); needs a --robot file with referencing\n"
    "  --boot                  idle: the robot powers up where it is with no estimate (its counters at 0),\n"
    "                          as a board after a reset: BOOT until a JIG X Y PHI command says where it\n"
    "                          stands (or HOME, on a robot with referencing); docs/homing.md\n"
    "  --start-joints T1,T2,T3 with --home or --boot: the plant's true joint angles at the start [rad], in the\n"
    "                          working mode (instead of --x0); the controller is not told them\n"
    "  --voltages FILE         openloop: CSV 't,u1,u2,u3', each row held until the next\n"
    "  --xd X,Y,PHI            pd: target pose (default 0.45,0.51,0)\n"
    "  --move T                pd: a minimum-jerk move of T s to the target instead of a step\n"
    "  --circle CX,CY,R,W[,PHI] pid: circle centre, radius [m], angular speed [rad/s] (0.30,0.40,0.12,pi/2),\n"
    "                          and the platform's orientation along it [rad] (default 0; rrr-cmd circle's)\n"
    "  --excite A,PHI,W        excite: position and orientation amplitudes [m, rad], fundamental [rad/s]\n"
    "                          (0.05,0.1,2.5133: a 2.5 s period, harmonics 1 to 9)\n"
    "  --kp V[,V,V] --ki V[,V,V] --kd V[,V,V]   gains, Kp Ki Kd as rrr-cmd gains takes them\n"
    "                          (pd: Kp 950, Kd 120; pid: Kp 2850, Ki 100, Kd 250)\n"
    "  --tick-hz HZ            control rate, 500..20000 (4000 in the fixed-point build; default 1000)\n"
    "  --K V[,V x6]            estimator gain K (default 100)\n"
    "  --estimator euler|newton|off   discretisation of (23) (default euler; off = y frozen)\n"
    "  --est-init-error B1,B2,B3,X,Y,PHI   yhat(0) - y(0) (default 0.02,-0.02,0.02,0.005,-0.005,0.02)\n"
    "  --sensors ideal|encoder exact theta and thetadot, or quantised counts (default encoder)\n"
    "  --counts N              encoder counts per joint revolution (default 100000)\n"
    "  --supply V              supply voltage of the sink (default 48)\n"
    "  --pwm-steps N           quantise the voltages like a PWM bridge of N steps over the supply\n"
    "                          (the F405 board: 4200; default 0: continuous)\n"
    "  --plant-step S          plant RK4 step [s], a divisor of the tick (default: the tick in\n"
    "                          equal steps of at most 1 ms)\n"
    "  --robot FILE            the robot description (robots/README.md) of the controller's model and\n"
    "                          the plant (default: the paper's robot, robots/paper.yaml)\n"
    "  --plant-robot FILE      the simulated robot alone: the model and the plant then differ\n"
    "  --coulomb N_M[,N_M,N_M] the plant's Coulomb friction on each active joint [N m], smoothed near\n"
    "                          rest (sim_hal/DYNAMICS.md; default the plant robot file's, else 0: off),\n"
    "                          and the controller model's bound of it unless --plant-robot is given\n"
    "  --backlash RAD[,RAD,RAD] the plant's gear backlash: a play between each motor and its joint\n"
    "                          [rad at the joint]; the encoder is on the motor (default the file's, else 0)\n"
    "  --seed N                seed of the noise and fault generator (default 1)\n"
    "  --inject KIND:JOINT@T   fault injection from T s on (before the run's end), repeatable:\n"
    "                          encoder-stuck (the counter frozen), encoder-glitch=N (the counter jumps\n"
    "                          N counts, once), encoder-noise=SIGMA (gaussian noise on every reading,\n"
    "                          its standard deviation SIGMA encoder counts, each count 2 pi / --counts\n"
    "                          rad: 62.8 urad at 100000), motor-open, sink-fail, overrun=MS (one tick\n"
    "                          MS milliseconds late), index-dead (no index edge from T on; needs a\n"
    "                          plant robot file with referencing)\n"
    "  --summary-json FILE     the run's figures as JSON (with --inject, also the extra deviation from\n"
    "                          the fault-free run of the same configuration until the outputs went off)\n"
    "  --realtime              pace the run to the wall clock (a host that runs the loop late stops\n"
    "                          simulated time: measured and reported, never the robot's)\n"
    "  --rt-priority N         paced: run the loop at SCHED_FIFO priority N (1..99), its memory locked\n"
    "                          and prefaulted, the LCM I/O thread one step below (default: not real-time)\n"
    "  --cpu N                 paced: run the loop on CPU N (default: any)\n"
    "  --missed-max N          boundaries missed in one go (the robot's late tick: --inject overrun;\n"
    "                          a board's: frames the bench did not send) that are only counted, not a\n"
    "                          fault (default 0: any missed boundary while driving is a fault)\n"
    "  --lcm URL               publish telemetry, status and acks on URL ('default': LCM's default,\n"
    "                          honouring LCM_DEFAULT_URL), and take commands on it\n"
    "  --lcm-every N           publish every Nth tick's telemetry (default 1: every tick)\n"
    "  --lcm-queue N           telemetry ring length, a power of two (default 8192)\n"
    "  --auth-key FILE         commands that can move the robot must come signed on RRR_COMMAND_SIGNED\n"
    "                          (HMAC-SHA256 with the key in FILE, mode 0600); stop, disarm, estop need not\n"
    "  --heartbeat S           fault when no command arrived for S seconds while driving (default 0: off)\n"
    "  --dry-run               check the options and the run's set-up (start pose, configuration,\n"
    "                          trajectory), as the run would refuse them, and exit without running\n"
    "  --list-options          print the option table (name, value or flag, once or repeatable)\n";

/* ---- the voltage file ---- */
typedef struct {
    int n, cap;
    double *t;
    double (*u)[3];
} volts_t;

#define VOLT_LINE_MAX 256 /* bytes in a line of the voltage profile */
#define VOLT_ROWS_MAX 10000000

/* "t,u1,u2,u3": four fields, each a whole decimal number (no empty field). */
static int parse_row(const char *line, double vals[4])
{
    const char *p = line;
    for (int k = 0; k < 4; k++) {
        const char *comma = strchr(p, ',');
        if ((k < 3) != (comma != NULL))
            return -1;
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if (cli_parse_double(p, len, &vals[k]))
            return -1;
        p = comma ? comma + 1 : p + len;
    }
    return 0;
}

static int load_voltages(const char *path, volts_t *v)
{
    memset(v, 0, sizeof *v);
    FILE *f = cli_in_open("--voltages", path, 1); /* a FIFO may carry a profile: it is read once */
    if (!f)
        return 2;
    char line[VOLT_LINE_MAX];
    size_t len;
    int lineno = 0, rc = 0, got;
    while (rc == 0 && (got = cli_read_line(f, line, sizeof line, &len)) != 0) {
        lineno++;
        if (got == -1) {
            rc = cli_fail("--voltages %s:%d: a line longer than %d bytes", path, lineno, VOLT_LINE_MAX - 1);
            break;
        }
        if (got == -2) {
            rc = cli_fail("--voltages %s:%d: a NUL byte (not a text file)", path, lineno);
            break;
        }
        if (got == -3) {
            rc = cli_fail("--voltages %s:%d: read error: %s", path, lineno, strerror(errno));
            break;
        }
        if (lineno == 1) {
            if (strcmp(line, "t,u1,u2,u3") != 0)
                rc = cli_fail("--voltages %s:1: expected the header 't,u1,u2,u3'", path);
            continue;
        }
        if (len == 0)
            continue;
        double vals[4];
        if (parse_row(line, vals)) {
            rc = cli_fail("--voltages %s:%d: expected four finite numbers 't,u1,u2,u3'", path, lineno);
            break;
        }
        if (!(vals[0] >= 0 && vals[0] <= 1e6) || fabs(vals[1]) > 1e3 || fabs(vals[2]) > 1e3 || fabs(vals[3]) > 1e3) {
            rc = cli_fail("--voltages %s:%d: expected t in [0, 1e6] s and voltages within +-1000 V", path, lineno);
            break;
        }
        if (v->n > 0 && !(vals[0] > v->t[v->n - 1])) {
            rc = cli_fail("--voltages %s:%d: t = %g does not increase", path, lineno, vals[0]);
            break;
        }
        if (v->n == VOLT_ROWS_MAX) {
            rc = cli_fail("--voltages %s:%d: more than %d rows", path, lineno, VOLT_ROWS_MAX);
            break;
        }
        if (v->n == v->cap) {
            v->cap = v->cap ? 2 * v->cap : 64;
            double *t = realloc(v->t, sizeof(double) * (size_t)v->cap);
            if (t)
                v->t = t;
            double(*u)[3] = realloc(v->u, sizeof(double[3]) * (size_t)v->cap);
            if (u)
                v->u = u;
            if (!t || !u) {
                rc = cli_fail("--voltages %s: out of memory", path);
                break;
            }
        }
        v->t[v->n] = vals[0];
        for (int i = 0; i < 3; i++)
            v->u[v->n][i] = vals[1 + i];
        v->n++;
    }
    if (rc == 0 && lineno == 0)
        rc = cli_fail("--voltages %s: empty file (expected the header 't,u1,u2,u3')", path);
    if (rc == 0 && v->n == 0)
        rc = cli_fail("--voltages %s: no voltage rows after the header", path);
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

enum {
    O_SCENARIO = 256,
    O_REPLAY,
    O_DURATION,
    O_CSV,
    O_CSV_EVERY,
    O_X0,
    O_VOLTAGES,
    O_XD,
    O_MOVE,
    O_CIRCLE,
    O_EXCITE,
    O_KP,
    O_KD,
    O_KI,
    O_TICK_HZ,
    O_K,
    O_ESTIMATOR,
    O_EST_INIT,
    O_SENSORS,
    O_COUNTS,
    O_SUPPLY,
    O_PWM_STEPS,
    O_PLANT_STEP,
    O_SEED,
    O_INJECT,
    O_SUMMARY_JSON,
    O_REALTIME,
    O_RT_PRIORITY,
    O_CPU,
    O_MISSED_MAX,
    O_LCM,
    O_LCM_EVERY,
    O_LCM_QUEUE,
    O_AUTH_KEY,
    O_HEARTBEAT,
    O_ROBOT,
    O_PLANT_ROBOT,
    O_HELP,
    O_DRY_RUN,
    O_LIST_OPTIONS,
    O_HOME,
    O_BOOT,
    O_START_JOINTS,
    O_COULOMB,
    O_BACKLASH
};
static const struct option OPTIONS[] = {
    {"scenario", required_argument, NULL, O_SCENARIO},
    {"replay", required_argument, NULL, O_REPLAY},
    {"duration", required_argument, NULL, O_DURATION},
    {"csv", required_argument, NULL, O_CSV},
    {"csv-every", required_argument, NULL, O_CSV_EVERY},
    {"x0", required_argument, NULL, O_X0},
    {"voltages", required_argument, NULL, O_VOLTAGES},
    {"xd", required_argument, NULL, O_XD},
    {"move", required_argument, NULL, O_MOVE},
    {"circle", required_argument, NULL, O_CIRCLE},
    {"excite", required_argument, NULL, O_EXCITE},
    {"kp", required_argument, NULL, O_KP},
    {"kd", required_argument, NULL, O_KD},
    {"ki", required_argument, NULL, O_KI},
    {"tick-hz", required_argument, NULL, O_TICK_HZ},
    {"K", required_argument, NULL, O_K},
    {"estimator", required_argument, NULL, O_ESTIMATOR},
    {"est-init-error", required_argument, NULL, O_EST_INIT},
    {"sensors", required_argument, NULL, O_SENSORS},
    {"counts", required_argument, NULL, O_COUNTS},
    {"supply", required_argument, NULL, O_SUPPLY},
    {"pwm-steps", required_argument, NULL, O_PWM_STEPS},
    {"plant-step", required_argument, NULL, O_PLANT_STEP},
    {"seed", required_argument, NULL, O_SEED},
    {"inject", required_argument, NULL, O_INJECT},
    {"realtime", no_argument, NULL, O_REALTIME},
    {"rt-priority", required_argument, NULL, O_RT_PRIORITY},
    {"cpu", required_argument, NULL, O_CPU},
    {"summary-json", required_argument, NULL, O_SUMMARY_JSON},
    {"missed-max", required_argument, NULL, O_MISSED_MAX},
    {"lcm", required_argument, NULL, O_LCM},
    {"lcm-every", required_argument, NULL, O_LCM_EVERY},
    {"lcm-queue", required_argument, NULL, O_LCM_QUEUE},
    {"auth-key", required_argument, NULL, O_AUTH_KEY},
    {"heartbeat", required_argument, NULL, O_HEARTBEAT},
    {"robot", required_argument, NULL, O_ROBOT},
    {"plant-robot", required_argument, NULL, O_PLANT_ROBOT},
    {"dry-run", no_argument, NULL, O_DRY_RUN},
    {"list-options", no_argument, NULL, O_LIST_OPTIONS},
    {"home", no_argument, NULL, O_HOME},
    {"boot", no_argument, NULL, O_BOOT},
    {"start-joints", required_argument, NULL, O_START_JOINTS},
    {"coulomb", required_argument, NULL, O_COULOMB},
    {"backlash", required_argument, NULL, O_BACKLASH},
    {"help", no_argument, NULL, O_HELP},
    {NULL, 0, NULL, 0},
};

/* --list-options: the table above for programs that build rrr-sim command lines (rrr-campaign),
 * a line per option: its name, whether it takes a value, whether it may be given more than once. */
static void list_options(void)
{
    for (const struct option *o = OPTIONS; o->name; o++)
        printf("--%s\t%s\t%s\n", o->name, o->has_arg == no_argument ? "flag" : "value",
               o->val == O_INJECT ? "repeatable" : "once");
}

/* The arguments as one string a POSIX shell would split back into them (for the log). */
static char *join_quoted(int argc, char **argv)
{
    size_t need = 1;
    for (int i = 1; i < argc; i++)
        need += 3 + 4 * strlen(argv[i]);
    char *out = malloc(need), *p = out;
    if (!out)
        return NULL;
    for (int i = 1; i < argc; i++) {
        if (i > 1)
            *p++ = ' ';
        const char *s = argv[i];
        int plain = s[0] != '\0';
        for (const char *c = s; *c && plain; c++)
            plain = strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.,:@=/+%", *c) != NULL;
        if (plain) {
            p += sprintf(p, "%s", s);
            continue;
        }
        *p++ = '\'';
        for (const char *c = s; *c; c++) {
            if (*c == '\'')
                p += sprintf(p, "'\\''");
            else
                *p++ = *c;
        }
        *p++ = '\'';
    }
    *p = '\0';
    return out;
}

int sim_args_split(char *s, char **argv, int max)
{
    int argc = 0;
    char *w = s, *r = s;
    while (*r) {
        while (*r == ' ')
            r++;
        if (!*r)
            break;
        if (argc == max)
            return -1;
        argv[argc++] = w;
        while (*r && *r != ' ') {
            if (*r == '\'') {
                r++;
                while (*r && *r != '\'')
                    *w++ = *r++;
                if (*r != '\'')
                    return -1; /* an unterminated quote */
                r++;
            } else if (*r == '\\' && r[1]) {
                *w++ = r[1];
                r += 2;
            } else {
                *w++ = *r++;
            }
        }
        if (*r)
            r++;
        *w++ = '\0';
        if (w > r)
            return -1;
    }
    return argc;
}

static int set_gains(scenario_config_t *c, int id, const char *opt, const char *val)
{
    double v[3];
    if (cli_list(opt, val, 3, 1, 0, 1e9, "gains", v))
        return 2;
    for (int k = 0; k < 3; k++) {
        if (id == O_KP)
            c->rt.pd.Kp[k] = c->rt.pid.Kp[k] = rr_from_double(v[k]);
        else if (id == O_KD)
            c->rt.pd.Kd[k] = c->rt.pid.Kd[k] = rr_from_double(v[k]);
        else
            c->rt.pid.Ki[k] = rr_from_double(v[k]);
    }
    return 0;
}

/* The options that name a choice, a fault, or the run's LCM side. 0 or 2. */
static int apply_more(sim_args_t *a, scenario_config_t *c, int id, const char *opt, const char *val)
{
    unsigned long long n;
    switch (id) {
    case O_ESTIMATOR:
        if (strcmp(val, "euler") == 0)
            c->rt.est.method = RRR_EST_EULER;
        else if (strcmp(val, "newton") == 0)
            c->rt.est.method = RRR_EST_NEWTON;
        else if (strcmp(val, "off") == 0)
            c->rt.est.method = RRR_EST_FROZEN;
        else
            return cli_fail("%s '%s': expected euler, newton or off", opt, val);
        return 0;
    case O_SENSORS:
        if (strcmp(val, "ideal") == 0)
            c->hal.ideal_sensors = 1;
        else if (strcmp(val, "encoder") == 0)
            c->hal.ideal_sensors = 0;
        else
            return cli_fail("%s '%s': expected ideal or encoder", opt, val);
        return 0;
    case O_LCM_EVERY:
        if (cli_whole(opt, val, 1, 1000000, &n))
            return 2;
        a->lcm_every = (int)n;
        return 0;
    case O_LCM_QUEUE:
        if (cli_whole(opt, val, 2, 1048576, &n) || (n & (n - 1)))
            return cli_fail("%s '%s': expected a power of two from 2 to 1048576", opt, val);
        a->lcm_queue = (unsigned)n;
        return 0;
    case O_REPLAY: return cli_fail("--replay takes only the log: rrr-sim --replay LOG");
    case O_INJECT: {
        char msg[256];
        if (fault_spec_parse(&c->hal, val, msg, sizeof msg))
            return cli_fail("--inject: %s", msg);
        return 0;
    }
    case O_REALTIME: c->hal.realtime = 1; return 0;
    case O_DRY_RUN: a->dry_run = 1; return 0;
    case O_HOME: c->home = 1; return 0;
    case O_BOOT: c->boot = 1; return 0;
    case O_RT_PRIORITY:
        if (cli_whole(opt, val, 1, 99, &n))
            return 2;
        a->rt.priority = (int)n;
        a->rt.lock = 1;
        return 0;
    case O_CPU:
        if (cli_whole(opt, val, 0, 1023, &n))
            return 2;
        a->rt.cpu = (int)n;
        return 0;
    default: return cli_fail("option %s: not handled", opt);
    }
}

/* One option onto the configuration (the scenario's defaults already in place). 0 or 2. */
static int apply(sim_args_t *a, scenario_config_t *c, int id, const char *opt, const char *val)
{
    double v[6];
    unsigned long long n;
    switch (id) {
    case O_SCENARIO: return 0;
    case O_DURATION:
        if (cli_number(opt, val, 0, 1e6, "a duration [s] (0: until stopped)", &c->duration))
            return 2;
        if (c->duration > 0 && c->duration < 1e-6)
            return cli_fail("%s '%s': expected a duration [s] in [1e-06, 1e+06], or 0 (until stopped)", opt, val);
        return 0;
    case O_MISSED_MAX:
        if (cli_whole(opt, val, 0, 1000, &n))
            return 2;
        c->rt.missed_max = (uint32_t)n;
        return 0;
    case O_CSV: a->csv_path = val; return 0;
    case O_SUMMARY_JSON: a->summary_json = val; return 0;
    case O_CSV_EVERY: return cli_number(opt, val, 1e-6, 1e6, "a row interval [s]", &a->csv_every);
    case O_X0: a->x0_set = 1; return cli_list(opt, val, 3, 0, -10, 10, "a pose X,Y,PHI [m, m, rad]", c->x0);
    case O_COULOMB: a->coulomb_set = 1; return cli_list(opt, val, 3, 1, 0, 1e4, "torques [N m]", a->coulomb);
    case O_BACKLASH: a->backlash_set = 1; return cli_list(opt, val, 3, 1, 0, 0.1, "plays [rad]", a->backlash);
    case O_START_JOINTS:
        c->start_joints = 1;
        return cli_list(opt, val, 3, 0, -6.3, 6.3, "joint angles T1,T2,T3 [rad]", c->start_theta);
    case O_VOLTAGES: a->volt_path = val; return 0;
    case O_XD:
        if (cli_list(opt, val, 3, 0, -10, 10, "a pose X,Y,PHI [m, m, rad]", v))
            return 2;
        for (int k = 0; k < 3; k++)
            c->traj.x1[k] = rr_from_double(v[k]);
        return 0;
    case O_MOVE: return cli_number(opt, val, 1e-3, 4096, "a move's duration [s]", &a->move_T);
    case O_CIRCLE: {
        int commas = 0; /* CX,CY,R,W and, as rrr-cmd circle takes it, the platform's PHI */
        for (const char *p = val; *p; p++)
            commas += *p == ',';
        const int nv = commas == 4 ? 5 : 4; /* other counts: the list's own error */
        if (cli_list(opt, val, nv, 0, -1e6, 1e6, "CX,CY,R,W[,PHI] [m, m, m, rad/s, rad]", v))
            return 2;
        c->traj.centre[0] = rr_from_double(v[0]);
        c->traj.centre[1] = rr_from_double(v[1]);
        c->traj.radius = rr_from_double(v[2]);
        c->traj.omega = rr_from_double(v[3]);
        if (nv == 5)
            c->traj.phi = rr_from_double(v[4]);
        return 0;
    }
    case O_EXCITE:
        if (cli_list(opt, val, 3, 0, 0, 100, "A,PHI,W [m, rad, rad/s]", v))
            return 2;
        if (!(v[2] > 0))
            return cli_fail("%s '%s': the fundamental W must be positive", opt, val);
        c->traj.radius = rr_from_double(v[0]);
        c->traj.phi = rr_from_double(v[1]);
        c->traj.omega = rr_from_double(v[2]);
        a->excite_set = 1;
        return 0;
    case O_KP:
    case O_KD:
    case O_KI: return set_gains(c, id, opt, val);
    case O_TICK_HZ: /* the build's highest rate: 20 kHz, 4 kHz in fixed point (runtime.h) */
        if (cli_number(opt, val, 500, rr_to_double(RRR_TICK_HZ_MAX),
                       RRR_TICK_HZ_MAX < RR(20000.0) ? "a control rate [Hz] (this fixed-point build's highest: 4000)"
                                                     : "a control rate [Hz]",
                       &v[0]))
            return 2;
        c->rt.tick_hz = rr_from_double(v[0]);
        return 0;
    case O_K:
        if (cli_list(opt, val, 6, 1, 0, 1e9, "estimator gains", v))
            return 2;
        for (int k = 0; k < 6; k++)
            c->rt.est.K[k] = rr_from_double(v[k]);
        return 0;
    case O_EST_INIT: return cli_list(opt, val, 6, 0, -1, 1, "six errors B1,B2,B3,X,Y,PHI", c->est_init_error);
    case O_COUNTS:
        if (cli_whole(opt, val, 4, 1000000000ull, &n))
            return 2;
        c->hal.counts_per_rev = (int32_t)n;
        a->counts_set = 1;
        return 0;
    case O_SUPPLY: a->supply_set = 1; return cli_number(opt, val, 0.1, 1000, "a supply voltage [V]", &c->hal.supply);
    case O_PLANT_STEP: return cli_number(opt, val, 1e-7, 1e-2, "a plant step [s]", &c->hal.plant_step);
    case O_PWM_STEPS:
        if (cli_whole(opt, val, 0, 1000000, &n))
            return 2;
        c->hal.pwm_steps = (int)n;
        return 0;
    case O_SEED:
        if (cli_whole(opt, val, 0, UINT64_MAX, &n))
            return 2;
        c->hal.seed = n;
        return 0;
    case O_LCM: a->lcm_url = val; return 0;
    case O_AUTH_KEY: a->auth_key = val; return 0;
    case O_ROBOT: a->robot_path = val; return 0;
    case O_PLANT_ROBOT: a->plant_robot_path = val; return 0;
    case O_HEARTBEAT:
        if (cli_number(opt, val, 0, 3600, "a heartbeat time [s] (0: off)", &v[0]))
            return 2;
        c->rt.heartbeat_time = rr_from_double(v[0]);
        return 0;
    default: return apply_more(a, c, id, opt, val);
    }
}

/* --robot sets the controller's model, referencing and wiring, and the plant, --plant-robot the
 * plant alone (its wiring the truth, the controller's the --robot file's); the plant's encoder and
 * supply come with it unless --counts or --supply were given. */
static int apply_robots(sim_args_t *a, scenario_config_t *c)
{
    static robot_desc_t model_robot, plant_robot; /* the model's source points at its path */
    char err[400];
    const robot_desc_t *plant = NULL;
    if (a->robot_path) {
        if (robot_load(a->robot_path, &model_robot, err, sizeof err))
            return cli_fail("--robot %s", err);
        robot_to_model(&model_robot, &c->model);
        robot_to_homing(&model_robot, &c->rt.homing); /* what the controller believes */
        robot_to_wiring(&model_robot, &c->rt.wiring);
        plant = &model_robot;
    }
    if (a->plant_robot_path) {
        if (robot_load_truth(a->plant_robot_path, &plant_robot, err, sizeof err))
            return cli_fail("--plant-robot %s", err);
        plant = &plant_robot;
    }
    if (plant) {
        robot_to_plant(plant, &c->plant);
        robot_to_sim_encoders(plant, &c->hal); /* the truth: the index, the wiring */
        c->plant_source = plant->path;
        c->plant_hash = plant->hash;
        if (!a->counts_set)
            c->hal.counts_per_rev = plant->counts_per_rev;
        if (!a->supply_set)
            c->hal.supply = plant->supply;
        /* an index once per motor turn: the encoder is on the motor, so a joint turn's counts are
         * a whole number a motor turn times the gear (the robot file's counts_per_motor_rev) */
        for (int i = 0; a->counts_set && plant->referenced && i < 3; i++) {
            const double n = (double)c->hal.counts_per_rev, per = n / plant->r[i];
            if (per < 4 || fabs(round(per) * plant->r[i] - n) > 1e-9 * n)
                return cli_fail("--counts %ld: the plant's encoder is on the motor (an index once per motor turn): "
                                "counts per joint turn must be a whole number of counts per motor turn, 4 or more, "
                                "times drive[%d].gear_ratio %g; got %g a motor turn",
                                (long)c->hal.counts_per_rev, i, plant->r[i], per);
        }
    }
    for (int i = 0; i < 3; i++) { /* the command line over the file */
        if (a->coulomb_set)
            c->plant.coulomb[i] = a->coulomb[i];
        if (a->coulomb_set && !a->plant_robot_path) /* the robot's: the model's bound too */
            c->model.coulomb[i] = rr_from_double(a->coulomb[i]);
        if (a->backlash_set)
            c->plant.backlash[i] = a->backlash[i];
    }
    return 0;
}

/* The checks that need every option: refuse a bad configuration before any file is written. */
static int sim_args_finish(sim_args_t *a, scenario_config_t *c, const char *scen)
{
    if (apply_robots(a, c))
        return 2;
    if (a->excite_set && c->kind != SCEN_EXCITE)
        return cli_fail("--excite applies to --scenario excite");
    if (c->kind == SCEN_EXCITE) /* the motion starts at rest where the robot is */
        for (int k = 0; k < 3; k++)
            c->traj.x1[k] = rr_from_double(c->x0[k]);
    if ((a->rt.priority > 0 || a->rt.cpu >= 0) && !c->hal.realtime)
        return cli_fail("--rt-priority and --cpu apply to a paced run (--realtime)");
    if (a->summary_json && cli_out_check("--summary-json", a->summary_json))
        return 2; /* a path that cannot be written is refused before the run */
    if (a->move_T > 0) {
        if (c->kind != SCEN_PD)
            return cli_fail("--move applies to --scenario pd");
        c->traj.kind = RRR_TRAJ_MINJERK;
        for (int k = 0; k < 3; k++)
            c->traj.x0[k] = rr_from_double(c->x0[k]);
        c->traj.T = rr_from_double(a->move_T);
    }
    const double hz = rr_to_double(c->rt.tick_hz);
    if (c->duration * hz > 2147483647.0) /* the tick counter and the logs count in 31 bits */
        return cli_fail("--duration %g: more ticks than a run can count at %g Hz (at most %.0f s)", c->duration, hz,
                        2147483647.0 / hz);
    char end_err[200]; /* a fault the run never reaches would count as caught at 0 mm */
    /* with --home the duration counts from homing's end, which comes by SCENARIO_HOMING_MAX */
    if (fault_spec_check_end(&c->hal, c->duration > 0 && c->home ? c->duration + SCENARIO_HOMING_MAX : c->duration,
                             end_err, sizeof end_err))
        return cli_fail("%s", end_err);
    if (c->duration == 0 && c->kind == SCEN_OPENLOOP)
        return cli_fail("--duration 0 (until stopped) applies to a closed loop (pd, pid, idle, excite), not openloop");
    volts_t volts = {0, 0, NULL, NULL};
    if (c->kind == SCEN_OPENLOOP) {
        if (!a->volt_path)
            return cli_fail("--scenario openloop needs --voltages FILE");
        int rc = load_voltages(a->volt_path, &volts);
        if (rc)
            return rc;
        c->volts.n = volts.n;
        c->volts.t = volts.t;
        c->volts.u = (const double(*)[3])volts.u;
        a->vt = volts.t;
        a->vu = volts.u;
    } else if (a->volt_path) {
        return cli_fail("--voltages applies to --scenario openloop");
    }
    rrr_err_t e = rrr_config_check(&c->rt);
    if (c->kind != SCEN_OPENLOOP && e != RRR_OK) {
        char why[300];
        return cli_fail("configuration refused: %s",
                        gains_words_config(&c->rt, &c->model, e, why, sizeof why) ? why : rrr_strerror(e));
    }
    double q0[9];
    if (c->start_joints && !c->home && !c->boot)
        return cli_fail("--start-joints needs --home or --boot: the controller does not know where the joints are");
    if (c->boot && c->home)
        return cli_fail("--boot and --home: give one (--home powers up with no estimate and homes; --boot waits)");
    if (c->boot && c->kind != SCEN_IDLE)
        return cli_fail("--boot applies to --scenario idle: the robot waits in BOOT for JIG or HOME");
    if (c->boot && c->hal.ideal_sensors)
        return cli_fail("--boot needs --sensors encoder: the counters read 0 where the robot powers up");
    if (c->start_joints && a->x0_set)
        return cli_fail("--x0 and --start-joints both set the plant's start: give one");
    if (c->home && c->kind == SCEN_OPENLOOP)
        return cli_fail("--home applies to a closed loop (pd, pid, idle, excite), not openloop");
    if (c->home && !c->rt.homing.enabled)
        return cli_fail("--home needs a robot file with referencing (--robot robots/paper-referenced.yaml)");
    if (c->home && (!c->hal.has_index || c->hal.ideal_sensors))
        return cli_fail("--home needs encoders with an index: a plant robot file with referencing and "
                        "--sensors encoder");
    for (int k = 0; k < c->hal.nfaults; k++) /* a dead index on a plant without one would change nothing */
        if (c->hal.faults[k].kind == SIM_FAULT_INDEX_DEAD && !c->hal.has_index)
            return cli_fail("--inject index-dead: the plant has no index (a plant robot file with referencing)");
    if (c->start_joints && c->plant.stops) /* the joint angles as the stops count them, inside them */
        for (int i = 0; i < 3; i++) {
            const double mid = 0.5 * (c->plant.stop[i][0] + c->plant.stop[i][1]);
            c->start_theta[i] = mid + remainder(c->start_theta[i] - mid, 2 * M_PI);
            if (c->start_theta[i] < c->plant.stop[i][0] || c->start_theta[i] > c->plant.stop[i][1])
                return cli_fail("--start-joints: joint %d at %g rad is outside its stops [%g, %g] rad", i + 1,
                                c->start_theta[i], c->plant.stop[i][0], c->plant.stop[i][1]);
        }
    if (c->start_joints) {
        double x[3];
        if (plant_fk(&c->plant, c->start_theta, x, q0))
            return cli_fail("--start-joints %g,%g,%g: the joints do not assemble in the working mode",
                            c->start_theta[0], c->start_theta[1], c->start_theta[2]);
    } else if (plant_ik(&c->plant, c->x0, q0))
        return cli_fail("--x0: the start pose is unreachable");
    if (c->kind != SCEN_OPENLOOP) {
        rrr_traj_t tr;
        e = rrr_traj_set(&tr, &c->model, &c->traj);
        if (e != RRR_OK)
            return cli_fail("the desired motion is refused: %s", rrr_strerror(e));
    }
    if (a->auth_key && !a->lcm_url)
        return cli_fail("--auth-key needs --lcm");
    a->c = *c;
    a->scen = scen;
    return 0;
}

int sim_args_parse(sim_args_t *a, int argc, char **argv)
{
    scenario_config_t c;
    const char *scen = NULL, *replay_path = NULL;
    memset(a, 0, sizeof *a);
    a->csv_every = 0.01;
    a->lcm_every = 1;
    a->lcm_queue = 8192;
    a->rt.cpu = -1;
    if (!cli_program()[0] || strcmp(cli_program(), "rrr") == 0)
        cli_set_program("rrr-sim");
    a->args = join_quoted(argc, argv);
    if (!a->args)
        return cli_fail("out of memory");
    /* one pass with getopt_long into (option, value) pairs: the scenario sets the defaults the
     * other options change, whatever their order */
    int(*ids) = calloc((size_t)argc + 1, sizeof *ids);
    const char **vals = calloc((size_t)argc + 1, sizeof *vals);
    if (!ids || !vals) {
        free(ids);
        free(vals);
        return cli_fail("out of memory");
    }
    int n = 0, rc = 0, opt;
    optind = 0; /* glibc: start afresh (the replay parses a second command line) */
    opterr = 0;
    while (rc == 0 && (opt = getopt_long(argc, argv, "+:h", OPTIONS, NULL)) != -1) {
        if (opt == 'h' || opt == O_HELP) {
            fputs(USAGE, stdout);
            rc = 1;
        } else if (opt == O_LIST_OPTIONS) {
            list_options();
            rc = 1;
        } else if (opt == ':') {
            rc = cli_fail("option %s needs a value (see --help)", argv[optind - 1]);
        } else if (opt == '?') {
            rc = cli_fail("unknown option '%s' (see --help)", argv[optind - 1]);
        } else {
            ids[n] = opt;
            vals[n++] = optarg;
            if (opt == O_SCENARIO)
                scen = optarg;
            if (opt == O_REPLAY)
                replay_path = optarg;
        }
    }
    if (rc == 0 && optind < argc)
        rc = cli_fail("unexpected argument '%s' (options take the form --name VALUE; see --help)", argv[optind]);
    if (rc == 0 && replay_path && n == 1) {
        a->replay_path = replay_path;
        free(ids);
        free(vals);
        return 0;
    }
    if (rc == 0 && !scen)
        rc = cli_fail("--scenario is required (openloop, pd, pid, idle or excite; see --help)");
    if (rc == 0) {
        if (strcmp(scen, "openloop") == 0)
            scenario_default(&c, SCEN_OPENLOOP);
        else if (strcmp(scen, "pd") == 0)
            scenario_default(&c, SCEN_PD);
        else if (strcmp(scen, "pid") == 0)
            scenario_default(&c, SCEN_PID);
        else if (strcmp(scen, "idle") == 0)
            scenario_default(&c, SCEN_IDLE);
        else if (strcmp(scen, "excite") == 0)
            scenario_default(&c, SCEN_EXCITE);
        else
            rc = cli_fail("--scenario '%s': expected openloop, pd, pid, idle or excite", scen);
    }
    for (int k = 0; rc == 0 && k < n; k++) {
        char name[40];
        const struct option *o = OPTIONS;
        while (o->name && o->val != ids[k])
            o++;
        snprintf(name, sizeof name, "--%s", o->name ? o->name : "?");
        rc = apply(a, &c, ids[k], name, vals[k]);
    }
    free(ids);
    free(vals);
    if (rc)
        return rc;
    return sim_args_finish(a, &c, scen);
}

void sim_args_free(sim_args_t *a)
{
    free(a->vt);
    free(a->vu);
    free(a->args);
    a->vt = NULL;
    a->vu = NULL;
    a->args = NULL;
}
