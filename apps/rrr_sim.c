/*
 * rrr-sim - run a scenario in simulation: the plant behind the simulated HAL,
 * and (except open loop) the firmware runtime closing the loop; optionally
 * telemetry and commands over LCM, or a replay of a recorded log.
 * See `rrr-sim --help`. Bad arguments or input: a message naming the problem,
 * exit 2, nothing written.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scenario.h"
#include "cli.h"
#include "lcm_log.h"
#include "sim_args.h"
#include "sim_csv.h"
#include "sim_lcm.h"
#include "sim_replay.h"
#include "sim_summary.h"

typedef struct {
    csv_t *csv;
    sim_lcm_t *lcm;
    sim_path_t *path; /* the platform's path, for --summary-json's extra deviation (NULL: none) */
} outputs_t;

static void on_row(void *user, const scenario_row_t *r)
{
    outputs_t *o = user;
    if (o->csv->f)
        csv_row(o->csv, r);
    if (o->lcm->lcm)
        sim_lcm_row(o->lcm, r);
    if (o->path)
        sim_path_row(o->path, r);
}

static int stop_requested(void) { return cli_stop_requested() != 0; }

static void between(void *user, rrr_runtime_t *rt, double t)
{
    outputs_t *o = user;
    if (o->lcm->lcm)
        sim_lcm_between(o->lcm, rt, t);
}

static void print_summary(const scenario_config_t *c, const scenario_result_t *r)
{
    const char *name = c->kind == SCEN_PD       ? "pd"
                       : c->kind == SCEN_PID    ? "pid"
                       : c->kind == SCEN_IDLE   ? "idle"
                       : c->kind == SCEN_EXCITE ? "excite"
                                                : "openloop";
    char length[40];
    if (c->duration > 0)
        snprintf(length, sizeof length, "%g s", c->duration);
    else
        snprintf(length, sizeof length, "until stopped");
    printf("scenario            %s (%s at %g Hz, %s sensors)\n", name, length, rr_to_double(c->rt.tick_hz),
           c->hal.ideal_sensors ? "ideal" : "encoder");
    if (r->stopped)
        printf("stopped             by %s at t = %.3f s: the run ends there, its files complete\n",
               cli_signal_name(cli_stop_requested()), r->sim_seconds);
    const double end = r->sim_seconds; /* the duration, or where the run was stopped */
    if (r->homing_ran && r->homing_result == RRR_OK) {
        printf("homing              homed at t = %.3f s; references %.2f, %.2f, %.2f counts from the truth%s%s\n",
               r->homing_time, r->reference_error_counts[0], r->reference_error_counts[1], r->reference_error_counts[2],
               r->start_result == RRR_OK ? "" : "; the scenario refused from there: ",
               r->start_result == RRR_OK ? "" : rrr_strerror(r->start_result));
        const int play = c->plant.backlash[0] > 0 || c->plant.backlash[1] > 0 || c->plant.backlash[2] > 0;
        if (r->homing_pose_error > 1e-3 || r->homing_phi_error > 1e-2) /* beyond the references' counts */
            printf("homing              but the estimate starts %.1f mm, %.3f rad from the platform: %s "
                   "(docs/homing.md)\n",
                   1e3 * r->homing_pose_error, r->homing_phi_error,
                   play ? "the encoders count the motors, and the joints lie within the gears' play of them "
                          "(backlash), or the robot was in another assembly than the one homing's check assumes"
                        : "it was in another assembly than the one homing's check assumes");
    } else if (r->homing_ran && r->homing_stopped)
        printf("homing              stopped while homing: not homed\n");
    else if (r->homing_ran && r->homing_joint >= 1)
        printf("homing              failed: joint %d: %s\n", r->homing_joint, rrr_strerror(r->homing_result));
    else if (r->homing_ran)
        printf("homing              failed: %s\n", rrr_strerror(r->homing_result));
    if (c->kind != SCEN_OPENLOOP) {
        if (r->settle_time >= 0)
            printf("settling time       %.3f s (|x - x_d| <= 1 mm and |phi - phi_d| <= 1e-3 rad from then on)\n",
                   r->settle_time);
        else
            printf("settling time       never (within 1 mm and 1e-3 rad)\n");
        if (r->fault != RRR_OK) /* the target no longer applies once the outputs went off */
            printf("final error         not measured (the run faulted; the outputs went off)\n");
        else
            printf("final error         %.4g mm, %.4g rad\n", 1e3 * r->final_pos_err, r->final_phi_err);
        printf("RMS position error  %.4g mm over [%g, %g] s (max %.4g mm)\n", 1e3 * r->rms_pos_err, r->rms_from, end,
               1e3 * r->max_pos_err_after);
        if (r->est_conv_time >= 0)
            printf("estimator converged %.3f s (every |yhat - y| <= 1e-4 from then on); final %.3g\n", r->est_conv_time,
                   r->est_err_final);
        else
            printf("estimator converged never (to 1e-4); final %.3g\n", r->est_err_final);
        printf("constraint residual %.3g m at the end, max %.3g m over [%g, %g] s\n", r->residual_final,
               r->residual_max_after, r->rms_from, end);
        printf("worst tick compute  %.1f us\n", 1e-3 * r->worst_tick_ns);
        printf("ticks with a limit  %u of %u\n", r->limit_ticks, r->ticks);
        if (r->ticks_skipped)
            printf("ticks skipped       %u (tick boundaries missed: never caught up)\n", r->ticks_skipped);
        char faults[400]; /* the first latched (kept after a CLEAR), how many, the last */
        fault_log_text(&r->faults, r->fault, faults, sizeof faults);
        printf("fault               %s\n", faults);
    }
    printf("peak voltage        %.3f V\n", r->peak_u);
    printf("speed               %.1f simulated s per wall s\n",
           r->wall_seconds > 0 ? r->sim_seconds / r->wall_seconds : 0);
    if (c->hal.realtime) {
        char hist[512];
        printf("wake-up latency     mean %.1f us, p99 %.0f us, max %.1f us (after each tick's deadline)\n",
               r->wake_mean_us, r->wake_p99_us, r->wake_max_us);
        sim_hal_format_late_hist(r->late_hist, hist, sizeof hist);
        printf("lateness            %s (wake-ups by how late after their deadline)\n", hist);
        printf("host stalls         %llu (a wake-up a period or more late), longest %.1f ms, %.3f s in all: "
               "simulated time stood still, the robot's run unchanged\n",
               (unsigned long long)r->host_stalls, 1e3 * r->host_stall_max_s, r->host_stall_total_s);
    }
}

/* A file:// log must hold every message the run published (a full disk can cut it while LCM's
 * writer reports nothing); then it is renamed into place. 0, or 1 after a message (the
 * temporary log removed). */
static int finish_log(const char *url, const char *tmp, unsigned long long published)
{
    char path[4096];
    if (lcm_log_url_path(url, path, sizeof path))
        return 0;
    long events = 0;
    int bad = lcm_log_read("--lcm", tmp, NULL, NULL, &events) != 0;
    if (!bad && (unsigned long long)events != published)
        bad = cli_fail("--lcm %s: the log holds %ld of the %llu messages published (the disk full?)", path, events,
                       published);
    if (!bad && rename(tmp, path) != 0)
        bad = cli_fail("--lcm %s: %s", path, strerror(errno));
    if (bad) {
        unlink(tmp);
        cli_fail("--lcm %s: nothing written", path);
        return 1;
    }
    return 0;
}

/* --summary-json: the figures, and with faults injected the fault-free twin for the extra
 * deviation. 0, 1 (not written), 2 (the twin failed). */
static int write_summary(const sim_args_t *a, const scenario_config_t *c, const scenario_result_t *r,
                         sim_path_t *faulted)
{
    sim_path_t nominal = {NULL, 0, 0, -1, 0};
    char msg[256];
    scenario_config_t twin = *c; /* the fault-free run as long as this one (stopped, or until stopped) */
    if (r->stopped || c->duration == 0)
        twin.duration = r->sim_seconds;
    if (c->hal.nfaults > 0 && sim_summary_nominal(&twin, &nominal, msg, sizeof msg)) {
        sim_path_free(&nominal);
        return cli_fail("--summary-json: the fault-free run: %s", msg);
    }
    if (faulted && faulted->n < 0) {
        sim_path_free(&nominal);
        cli_fail("--summary-json: out of memory for the path");
        return 1;
    }
    cli_out_t o = {{0}, {0}, NULL};
    int rc = cli_out_open(&o, "--summary-json", a->summary_json) ? 1 : 0;
    if (rc == 0) {
        sim_summary_write(o.f, c, r, a->scen, c->hal.nfaults > 0 ? &nominal : NULL, faulted,
                          r->stopped ? cli_signal_name(cli_stop_requested()) : NULL);
        rc = cli_out_commit(&o, "--summary-json") ? 1 : 0;
    }
    sim_path_free(&nominal);
    return rc;
}

/* A run that failed leaves no output behind: the log's temporary file, the CSV's. */
static void discard_outputs(sim_lcm_t *lcm, const char *tmp_log, cli_out_t *out_csv, sim_args_t *a)
{
    sim_lcm_discard(lcm);
    if (tmp_log[0])
        unlink(tmp_log);
    cli_out_abort(out_csv);
    sim_args_free(a);
}

int main(int argc, char **argv)
{
    cli_set_program("rrr-sim");
    sim_args_t a;
    int pr = sim_args_parse(&a, argc, argv);
    if (pr != 0) {
        sim_args_free(&a); /* what a later check refused may have been loaded */
        return pr == 1 ? 0 : 2;
    }
    if (a.replay_path) {
        sim_args_free(&a);
        return sim_replay(a.replay_path);
    }
    scenario_config_t *c = &a.c;
    if (c->duration == 0 && !c->hal.realtime) {
        sim_args_free(&a);
        return cli_fail("--duration 0 (until stopped) needs a paced run (--realtime): an unpaced one would not end");
    }
    if (a.dry_run) { /* the set-up's refusals without the run: exit 2 as the run would */
        char why[256];
        const int bad = scenario_check(c, why, sizeof why) ? cli_fail("%s", why) : 0;
        sim_args_free(&a);
        return bad ? 2 : 0;
    }
    char logpath[4096], tmp_log[4096] = "", tmp_url[4200], msg[256];
    if (rt_apply(&a.rt, msg, sizeof msg)) { /* before the LCM thread starts: it goes below the loop */
        sim_args_free(&a);
        cli_fail("%s", msg);
        return 1;
    }
    const char *url = a.lcm_url;
    if (a.lcm_url && lcm_log_url_path(a.lcm_url, logpath, sizeof logpath) == 0) {
        /* a file:// log (mode=w) is written beside its name and renamed into place once verified */
        int t = cli_out_check("--lcm", logpath);
        if (t == 0)
            t = lcm_log_tmp_url(a.lcm_url, tmp_url, sizeof tmp_url, tmp_log, sizeof tmp_log);
        if (t == 2) {
            sim_args_free(&a);
            return 2;
        }
        if (t == 0)
            url = tmp_url;
    }
    csv_t csv = {NULL, a.csv_every, 0, c->kind != SCEN_OPENLOOP};
    cli_out_t out_csv = {{0}, {0}, NULL};
    sim_lcm_t lcm;
    memset(&lcm, 0, sizeof lcm);
    if (a.csv_path) {
        if (cli_out_open(&out_csv, "--csv", a.csv_path)) {
            sim_args_free(&a);
            return 2;
        }
        csv.f = out_csv.f;
        csv_header(&csv);
    }
    if (a.lcm_url) {
        int bad = 0;
        if (sim_lcm_open(&lcm, url, a.lcm_queue, a.lcm_every, msg, sizeof msg))
            bad = cli_fail("--lcm: %s", msg);
        else if (a.auth_key && sim_lcm_require_auth(&lcm, a.auth_key, msg, sizeof msg))
            bad = cli_fail("--auth-key: %s", msg);
        if (bad) {
            discard_outputs(&lcm, tmp_log, &out_csv, &a);
            return 2;
        }
        /* the estimator's start, for a replay: the same as the run computes */
        double q0[9];
        real_t yhat0[6];
        plant_ik(&c->plant, c->x0, q0);
        scenario_yhat0(c, q0, yhat0);
        sim_lcm_run_info(&lcm, a.args, rr_to_double(c->rt.tick_hz), yhat0, &c->model, c->plant_source, c->plant_hash);
    }
    sim_path_t path = {NULL, 0, 0, -1, rr_to_double(c->rt.tick_hz)};
    outputs_t out = {&csv, &lcm, a.summary_json && c->hal.nfaults > 0 ? &path : NULL};
    scenario_hooks_t hooks = {on_row, between, &out};
    scenario_result_t res;
    cli_stop_on_signals(); /* SIGINT, SIGTERM: the run ends at its next tick, summary and files complete */
    scenario_set_stop(stop_requested);
    int rc = scenario_run(c, &res, &hooks, msg, sizeof msg);
    scenario_set_stop(NULL); /* the fault-free twin of --summary-json runs as long as this run did */
    if (rc) {
        discard_outputs(&lcm, tmp_log, &out_csv, &a);
        return cli_fail("%s", msg);
    }
    int status = cli_out_commit(&out_csv, "--csv") ? 1 : 0;
    print_summary(c, &res);
    if (res.homing_ran && res.homing_result == RRR_OK && res.start_result != RRR_OK) {
        /* the motion could only be checked from where homing parked the robot: refused there,
           as a set-up the checks refuse before a run is (its files are written all the same) */
        fprintf(stderr, "rrr-sim: the scenario refused from where homing parked the robot: %s\n",
                rrr_strerror(res.start_result));
        status = 2;
    }
    if (a.summary_json && write_summary(&a, c, &res, out.path))
        status = 1;
    sim_path_free(&path);
    if (a.lcm_url) {
        const unsigned long long published = sim_lcm_close(&lcm);
        if (tmp_log[0] && finish_log(a.lcm_url, tmp_log, published))
            status = 1;
    }
    sim_args_free(&a);
    return status;
}
