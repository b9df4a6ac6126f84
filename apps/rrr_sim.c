/*
 * rrr-sim - run a scenario in simulation: the plant behind the simulated HAL,
 * and (except open loop) the firmware runtime closing the loop.
 * See `rrr-sim --help`. Bad arguments or input: a message naming the problem,
 * exit 2, nothing written.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"

static const char *USAGE =
    "usage: rrr-sim --scenario openloop|pd|pid [options]\n"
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
    "  --realtime              pace the run to the wall clock\n";

static int fail(const char *fmt, const char *a, const char *b)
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
    return rc;
}

/* ---- CSV output ---- */
typedef struct {
    FILE *f;
    double every, next;
    int closed_loop;
} csv_t;

static void csv_header(csv_t *c)
{
    fprintf(c->f, "t,theta1,theta2,theta3,beta1,beta2,beta3,x,y,phi,u1,u2,u3");
    if (c->closed_loop)
        fprintf(c->f, ",beta1_hat,beta2_hat,beta3_hat,x_hat,y_hat,phi_hat,theta1_d,theta2_d,theta3_d,"
                      "x_d,y_d,phi_d,mode,fault,compute_ns");
    fprintf(c->f, "\n");
}

static void csv_row(void *user, const scenario_row_t *r)
{
    csv_t *c = user;
    if (r->t + 1e-9 < c->next)
        return;
    c->next += c->every;
    fprintf(c->f, "%.6f", r->t);
    for (int k = 0; k < 9; k++)
        fprintf(c->f, ",%.10g", r->q[k]);
    for (int k = 0; k < 3; k++)
        fprintf(c->f, ",%.6g", r->u[k]);
    if (c->closed_loop) {
        const rrr_telemetry_frame_t *f = r->frame;
        for (int k = 0; k < 6; k++)
            fprintf(c->f, ",%.10g", (double)f->yhat[k]);
        for (int k = 0; k < 3; k++)
            fprintf(c->f, ",%.10g", (double)f->theta_d[k]);
        for (int k = 0; k < 3; k++)
            fprintf(c->f, ",%.10g", (double)f->x_d[k]);
        fprintf(c->f, ",%u,%u,%u", f->mode, f->fault, f->compute_ns);
    }
    fprintf(c->f, "\n");
}

static void print_summary(const scenario_config_t *c, const scenario_result_t *r)
{
    const char *name = c->kind == SCEN_PD ? "pd" : c->kind == SCEN_PID ? "pid" : "openloop";
    printf("scenario            %s (%g s at %g Hz, %s sensors)\n", name, c->duration, (double)c->rt.tick_hz,
           c->hal.ideal_sensors ? "ideal" : "encoder");
    if (c->kind != SCEN_OPENLOOP) {
        if (r->settle_time >= 0)
            printf("settling time       %.3f s (|x - x_d| <= 1 mm and |phi - phi_d| <= 1e-3 rad from then on)\n",
                   r->settle_time);
        else
            printf("settling time       never (within 1 mm and 1e-3 rad)\n");
        printf("final error         %.4g mm, %.4g rad\n", 1e3 * r->final_pos_err, r->final_phi_err);
        printf("RMS position error  %.4g mm over [%g, %g] s (max %.4g mm)\n", 1e3 * r->rms_pos_err, r->rms_from,
               c->duration, 1e3 * r->max_pos_err_after);
        if (r->est_conv_time >= 0)
            printf("estimator converged %.3f s (every |yhat - y| <= 1e-4 from then on); final %.3g\n", r->est_conv_time,
                   r->est_err_final);
        else
            printf("estimator converged never (to 1e-4); final %.3g\n", r->est_err_final);
        printf("constraint residual %.3g m at the end, max %.3g m over [%g, %g] s\n", r->residual_final,
               r->residual_max_after, r->rms_from, c->duration);
        printf("worst tick compute  %.1f us\n", 1e-3 * r->worst_tick_ns);
        printf("ticks with a limit  %u of %u\n", r->limit_ticks, r->ticks);
        if (r->fault != RRR_OK)
            printf("fault               %s at t = %.3f s (value %.6g)\n", rrr_strerror(r->fault), r->fault_time,
                   r->fault_value);
        else
            printf("fault               none\n");
    }
    printf("peak voltage        %.3f V\n", r->peak_u);
    printf("speed               %.1f simulated s per wall s\n", r->wall_seconds > 0 ? r->sim_seconds / r->wall_seconds : 0);
}

int main(int argc, char **argv)
{
    scenario_config_t c;
    const char *scen = NULL, *csv_path = NULL, *volt_path = NULL;
    double csv_every = 0.01;
    /* first pass: the scenario sets the defaults the other options change */
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(USAGE, stdout);
            return 0;
        }
        if (strcmp(argv[i], "--scenario") == 0 && i + 1 < argc)
            scen = argv[i + 1];
    }
    if (!scen) {
        fputs(USAGE, stderr);
        return fail("%s%s", "--scenario is required", "");
    }
    if (strcmp(scen, "openloop") == 0)
        scenario_default(&c, SCEN_OPENLOOP);
    else if (strcmp(scen, "pd") == 0)
        scenario_default(&c, SCEN_PD);
    else if (strcmp(scen, "pid") == 0)
        scenario_default(&c, SCEN_PID);
    else
        return fail("unknown scenario '%s'%s (openloop, pd, pid)", scen, "");

    double move_T = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *a = i + 1 < argc ? argv[i + 1] : NULL;
        double v[6];
        int takes = 1;
        if (strcmp(o, "--realtime") == 0) {
            c.hal.realtime = 1;
            continue;
        }
        if (!a)
            return fail("option %s needs a value%s", o, "");
        if (strcmp(o, "--scenario") == 0) {
        } else if (strcmp(o, "--duration") == 0) {
            if (parse_num(a, &c.duration) || !(c.duration > 0))
                return fail("--duration '%s': expected a positive number of seconds%s", a, "");
        } else if (strcmp(o, "--csv") == 0) {
            csv_path = a;
        } else if (strcmp(o, "--csv-every") == 0) {
            if (parse_num(a, &csv_every) || !(csv_every > 0))
                return fail("--csv-every '%s': expected a positive number of seconds%s", a, "");
        } else if (strcmp(o, "--x0") == 0) {
            if (parse_list(a, c.x0, 3, 0))
                return fail("--x0 '%s': expected X,Y,PHI%s", a, "");
        } else if (strcmp(o, "--voltages") == 0) {
            volt_path = a;
        } else if (strcmp(o, "--xd") == 0) {
            if (parse_list(a, v, 3, 0))
                return fail("--xd '%s': expected X,Y,PHI%s", a, "");
            for (int k = 0; k < 3; k++)
                c.traj.x1[k] = (real_t)v[k];
        } else if (strcmp(o, "--move") == 0) {
            if (parse_num(a, &move_T) || !(move_T > 0))
                return fail("--move '%s': expected a positive duration [s]%s", a, "");
        } else if (strcmp(o, "--circle") == 0) {
            if (parse_list(a, v, 4, 0))
                return fail("--circle '%s': expected CX,CY,R,W%s", a, "");
            c.traj.centre[0] = (real_t)v[0];
            c.traj.centre[1] = (real_t)v[1];
            c.traj.radius = (real_t)v[2];
            c.traj.omega = (real_t)v[3];
        } else if (strcmp(o, "--kp") == 0 || strcmp(o, "--kd") == 0 || strcmp(o, "--ki") == 0) {
            if (parse_list(a, v, 3, 1))
                return fail("%s '%s': expected V or V,V,V", o, a);
            for (int k = 0; k < 3; k++) {
                if (o[3] == 'p') {
                    c.rt.pd.Kp[k] = (real_t)v[k];
                    c.rt.ctc.Kp[k] = (real_t)v[k];
                } else if (o[3] == 'd') {
                    c.rt.pd.Kd[k] = (real_t)v[k];
                    c.rt.ctc.Kd[k] = (real_t)v[k];
                } else {
                    c.rt.ctc.Ki[k] = (real_t)v[k];
                }
            }
        } else if (strcmp(o, "--tick-hz") == 0) {
            if (parse_num(a, &v[0]))
                return fail("--tick-hz '%s': expected a number%s", a, "");
            c.rt.tick_hz = (real_t)v[0];
        } else if (strcmp(o, "--K") == 0) {
            if (parse_list(a, v, 6, 1))
                return fail("--K '%s': expected V or six values%s", a, "");
            for (int k = 0; k < 6; k++)
                c.rt.est.K[k] = (real_t)v[k];
        } else if (strcmp(o, "--estimator") == 0) {
            if (strcmp(a, "euler") == 0)
                c.rt.est.method = RRR_EST_EULER;
            else if (strcmp(a, "newton") == 0)
                c.rt.est.method = RRR_EST_NEWTON;
            else if (strcmp(a, "off") == 0)
                c.rt.est.method = RRR_EST_FROZEN;
            else
                return fail("--estimator '%s': expected euler, newton or off%s", a, "");
        } else if (strcmp(o, "--est-init-error") == 0) {
            if (parse_list(a, c.est_init_error, 6, 0))
                return fail("--est-init-error '%s': expected six numbers%s", a, "");
        } else if (strcmp(o, "--sensors") == 0) {
            if (strcmp(a, "ideal") == 0)
                c.hal.ideal_sensors = 1;
            else if (strcmp(a, "encoder") == 0)
                c.hal.ideal_sensors = 0;
            else
                return fail("--sensors '%s': expected ideal or encoder%s", a, "");
        } else if (strcmp(o, "--counts") == 0) {
            if (parse_num(a, &v[0]) || !(v[0] >= 4 && v[0] <= 1e9) || v[0] != floor(v[0]))
                return fail("--counts '%s': expected a whole number from 4 to 1e9%s", a, "");
            c.hal.counts_per_rev = (int32_t)v[0];
        } else if (strcmp(o, "--supply") == 0) {
            if (parse_num(a, &c.hal.supply) || !(c.hal.supply > 0))
                return fail("--supply '%s': expected a positive voltage%s", a, "");
        } else if (strcmp(o, "--plant-step") == 0) {
            if (parse_num(a, &c.hal.plant_step) || !(c.hal.plant_step > 0))
                return fail("--plant-step '%s': expected a positive step [s]%s", a, "");
        } else if (strcmp(o, "--seed") == 0) {
            char *end;
            errno = 0;
            unsigned long long s = strtoull(a, &end, 10);
            if (end == a || *end || errno)
                return fail("--seed '%s': expected a whole number%s", a, "");
            c.hal.seed = s;
        } else if (strcmp(o, "--inject") == 0) {
            char msg[256];
            if (sim_hal_parse_fault(&c.hal, a, msg, sizeof msg))
                return fail("--inject: %s%s", msg, "");
        } else {
            (void)takes;
            return fail("unknown option '%s'%s (see --help)", o, "");
        }
        i++;
    }
    if (move_T > 0) {
        if (c.kind != SCEN_PD)
            return fail("--move applies to --scenario pd%s%s", "", "");
        c.traj.kind = RRR_TRAJ_MINJERK;
        for (int k = 0; k < 3; k++)
            c.traj.x0[k] = (real_t)c.x0[k];
        c.traj.T = (real_t)move_T;
    }
    volts_t volts = {0};
    if (c.kind == SCEN_OPENLOOP) {
        if (!volt_path)
            return fail("--scenario openloop needs --voltages FILE%s%s", "", "");
        char msg[600];
        if (load_voltages(volt_path, &volts, msg, sizeof msg))
            return fail("%s%s", msg, "");
        c.volts.n = volts.n;
        c.volts.t = volts.t;
        c.volts.u = (const double(*)[3])volts.u;
    } else if (volt_path) {
        return fail("--voltages applies to --scenario openloop%s%s", "", "");
    }
    /* refuse a bad configuration before any file is written */
    rrr_err_t e = rrr_config_check(&c.rt);
    if (c.kind != SCEN_OPENLOOP && e != RRR_OK)
        return fail("configuration refused: %s%s", rrr_strerror(e), "");
    if (c.kind == SCEN_OPENLOOP && !(c.rt.tick_hz >= 500 && c.rt.tick_hz <= 20000))
        return fail("--tick-hz: expected 500..20000%s%s", "", "");
    double q0[9];
    if (plant_ik(&c.plant, c.x0, q0))
        return fail("--x0: the start pose is unreachable%s%s", "", "");
    if (c.kind != SCEN_OPENLOOP) {
        rrr_traj_t tr;
        e = rrr_traj_set(&tr, &rrr_model_paper, &c.traj);
        if (e != RRR_OK)
            return fail("the desired motion is refused: %s%s", rrr_strerror(e), "");
    }

    csv_t csv = {NULL, csv_every, 0, c.kind != SCEN_OPENLOOP};
    char tmp[4096];
    if (csv_path) {
        snprintf(tmp, sizeof tmp, "%s.part", csv_path);
        csv.f = fopen(tmp, "w");
        if (!csv.f)
            return fail("--csv %s: %s", csv_path, strerror(errno));
        csv_header(&csv);
    }
    scenario_result_t res;
    char msg[256];
    int rc = scenario_run(&c, &res, csv.f ? csv_row : NULL, &csv, msg, sizeof msg);
    free(volts.t);
    free(volts.u);
    if (csv.f) {
        if (fclose(csv.f) != 0 || rc != 0 || rename(tmp, csv_path) != 0) {
            remove(tmp);
            if (rc == 0)
                return fail("--csv %s: could not write%s", csv_path, "");
        }
    }
    if (rc)
        return fail("%s%s", msg, "");
    print_summary(&c, &res);
    return 0;
}
