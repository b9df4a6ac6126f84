/* sim_summary.c - rrr-sim's summary of a run as JSON, --summary-json (sim_summary.h). */
#include "sim_summary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void sim_path_row(void *user, const scenario_row_t *r)
{
    sim_path_t *p = user;
    if (p->n < 0)
        return;
    const long k = lround(r->t * p->hz); /* a run that skipped ticks has rows further apart */
    if (k < p->n || k > 2147483647L)
        return;
    if (k >= p->cap) {
        long cap = p->cap ? 2 * p->cap : 4096;
        while (cap <= k)
            cap *= 2;
        float *xy = realloc(p->xy, (size_t)cap * 2 * sizeof *xy);
        if (!xy) {
            p->n = -1;
            return;
        }
        p->xy = xy, p->cap = cap;
    }
    for (long i = p->n; i < k; i++) /* the ticks skipped: no position there */
        p->xy[2 * i] = p->xy[2 * i + 1] = NAN;
    p->xy[2 * k] = (float)r->q[6];
    p->xy[2 * k + 1] = (float)r->q[7];
    if (p->fault_off < 0 && r->frame && r->frame->fault != RRR_OK)
        p->fault_off = k;
    p->n = k + 1;
}

void sim_path_free(sim_path_t *p)
{
    free(p->xy);
    p->xy = NULL;
    p->n = p->cap = 0;
}

int sim_summary_nominal(const scenario_config_t *c, sim_path_t *p, char *err, size_t errlen)
{
    scenario_config_t twin = *c;
    twin.hal.nfaults = 0;
    twin.hal.realtime = 0;
    scenario_hooks_t hooks = {sim_path_row, NULL, p};
    scenario_result_t r;
    p->fault_off = -1;
    p->hz = rr_to_double(c->rt.tick_hz);
    if (scenario_run(&twin, &r, &hooks, err, errlen))
        return -1;
    if (p->n < 0) {
        snprintf(err, errlen, "out of memory for the fault-free run's path");
        return -1;
    }
    return 0;
}

static void num(FILE *f, const char *key, double v, int last)
{
    if (isfinite(v))
        fprintf(f, "  \"%s\": %.10g%s\n", key, v, last ? "" : ",");
    else
        fprintf(f, "  \"%s\": null%s\n", key, last ? "" : ",");
}

/* -1 (never) as null */
static void when(FILE *f, const char *key, double v) { num(f, key, v >= 0 ? v : NAN, 0); }

void sim_summary_write(FILE *f, const scenario_config_t *c, const scenario_result_t *r, const char *scenario,
                       const sim_path_t *nominal, const sim_path_t *faulted, const char *stopped_by)
{
    const double hz = rr_to_double(c->rt.tick_hz);
    fprintf(f, "{\n  \"scenario\": \"%s\",\n", scenario);
    num(f, "duration_s", c->duration, 0); /* 0: until stopped */
    if (stopped_by)
        fprintf(f, "  \"stopped_by\": \"%s\",\n", stopped_by);
    else
        fprintf(f, "  \"stopped_by\": null,\n");
    num(f, "end_s", r->sim_seconds, 0);
    num(f, "tick_hz", hz, 0);
    when(f, "settle_time_s", r->settle_time);
    /* as the text summary: no final error of a run that faulted (the outputs went off) */
    num(f, "final_pos_err_m", r->fault == RRR_OK ? r->final_pos_err : NAN, 0);
    num(f, "final_phi_err_rad", r->fault == RRR_OK ? r->final_phi_err : NAN, 0);
    num(f, "rms_pos_err_m", r->rms_pos_err, 0);
    num(f, "max_pos_err_after_m", r->max_pos_err_after, 0);
    num(f, "metrics_from_s", r->rms_from, 0);
    when(f, "est_conv_time_s", r->est_conv_time);
    num(f, "est_err_final", r->est_err_final, 0);
    num(f, "peak_u_v", r->peak_u, 0);
    num(f, "residual_final_m", r->residual_final, 0);
    num(f, "worst_tick_compute_s", 1e-9 * r->worst_tick_ns, 0);
    num(f, "ticks", r->ticks, 0);
    num(f, "ticks_with_a_limit", r->limit_ticks, 0);
    num(f, "ticks_skipped", r->ticks_skipped, 0);
    /* --home (or a HOME command): how homing went (null when none ran) */
    if (r->homing_ran) {
        const char *result = r->homing_result == RRR_OK ? "ok"
                             : r->homing_stopped        ? "stopped while homing"
                                                        : rrr_strerror(r->homing_result);
        fprintf(f, "  \"homing\": {\"result\": \"%s\", ", result);
        if (r->homing_joint >= 1)
            fprintf(f, "\"joint\": %d, ", r->homing_joint);
        else
            fprintf(f, "\"joint\": null, ");
        if (r->homing_result == RRR_OK)
            fprintf(f,
                    "\"time_s\": %.10g, \"reference_error_counts\": [%.4g, %.4g, %.4g], \"pose_error_m\": %.4g, "
                    "\"phi_error_rad\": %.4g, ",
                    r->homing_time, r->reference_error_counts[0], r->reference_error_counts[1],
                    r->reference_error_counts[2], r->homing_pose_error, r->homing_phi_error);
        else
            fprintf(f, "\"time_s\": null, \"reference_error_counts\": null, \"pose_error_m\": null, "
                       "\"phi_error_rad\": null, ");
        /* how near the path check found homing's path to a singularity (1: it followed none) */
        fprintf(f, "\"path_measure\": %.4g, ", r->homing_path_measure);
        fprintf(f, "\"start\": \"%s\"},\n", r->start_result == RRR_OK ? "ok" : rrr_strerror(r->start_result));
    } else {
        fprintf(f, "  \"homing\": null,\n");
    }
    fprintf(f, "  \"start_pose\": [%.10g, %.10g, %.10g],\n", r->start_x[0], r->start_x[1], r->start_x[2]);
    /* the first fault latched in the run (a CLEAR does not remove it), how many, the last, and
     * what was latched at the end */
    fault_log_json(f, &r->faults, r->fault);
    double onset = NAN, extra = NAN;
    if (c->hal.nfaults > 0 && nominal && faulted && nominal->n > 0 && faulted->n > 0) {
        onset = c->hal.faults[0].t;
        for (int k = 1; k < c->hal.nfaults; k++)
            onset = fmin(onset, c->hal.faults[k].t);
        extra = scenario_extra_deviation(faulted->xy, faulted->n, faulted->fault_off, nominal->xy, nominal->n, onset,
                                         hz, r);
    }
    fprintf(f, "  \"faults_injected\": %d,\n", c->hal.nfaults);
    num(f, "fault_onset_s", onset, 0);
    num(f, "extra_deviation_m", extra, 0);
    fprintf(f, "  \"paced\": %s,\n", c->hal.realtime ? "true" : "false");
    num(f, "wake_mean_us", c->hal.realtime ? r->wake_mean_us : NAN, 0);
    num(f, "wake_p99_us", c->hal.realtime ? r->wake_p99_us : NAN, 0);
    num(f, "wake_max_us", c->hal.realtime ? r->wake_max_us : NAN, 0);
    /* the lateness histogram: late_hist[b] wake-ups in [edges[b-1], edges[b]) us (from 0, to inf) */
    fprintf(f, "  \"late_hist_edges_us\": [");
    for (int b = 0; b < SIM_LATE_BINS - 1; b++)
        fprintf(f, "%s%g", b ? ", " : "", sim_hal_late_edges_us[b]);
    fprintf(f, "],\n  \"late_hist\": [");
    for (int b = 0; b < SIM_LATE_BINS; b++)
        fprintf(f, "%s%u", b ? ", " : "", (unsigned)r->late_hist[b]);
    fprintf(f, "],\n");
    num(f, "host_stalls", (double)r->host_stalls, 0);
    num(f, "host_stall_max_s", r->host_stall_max_s, 0);
    num(f, "host_stall_total_s", r->host_stall_total_s, 0);
    num(f, "sim_seconds", r->sim_seconds, 0);
    num(f, "wall_seconds", r->wall_seconds, 1);
    fprintf(f, "}\n");
}
