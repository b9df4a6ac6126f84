/* sim_summary.h - rrr-sim's summary as JSON (--summary-json FILE): the run's figures for a
 * program to read (a campaign's table), and, when faults were injected, the extra deviation:
 * how far the platform got from where the fault-free run of the same configuration is at the
 * same moment, from the first fault's onset until the outputs went off (or the end). */
#ifndef RRR_SIM_SUMMARY_H
#define RRR_SIM_SUMMARY_H

#include <stdio.h>

#include "scenario.h"

/* The platform's position, tick by tick (float: 8 bytes a tick, 29 MB for an hour at 1 kHz). */
typedef struct {
    float *xy;      /* x, y at each tick k (t = k / hz); NaN at ticks a run skipped */
    long n, cap;
    long fault_off; /* the tick the outputs went off (-1: never) */
    double hz;      /* the tick rate: rows go to the tick of their time, so paths with gaps align */
} sim_path_t;

/* A row's position into the path (a scenario hook's shape: user is the sim_path_t). -1 when out
 * of memory (the path then stops growing and says so: n < 0). */
void sim_path_row(void *user, const scenario_row_t *r);
void sim_path_free(sim_path_t *p);

/* The fault-free twin of c (its faults removed) run for its path. 0, or -1 with err. */
int sim_summary_nominal(const scenario_config_t *c, sim_path_t *p, char *err, size_t errlen);

/* The summary object; nominal and faulted may be NULL (no faults injected); stopped_by names the
 * signal that ended the run early ("SIGINT", "SIGTERM"), or NULL. */
void sim_summary_write(FILE *f, const scenario_config_t *c, const scenario_result_t *r, const char *scenario,
                       const sim_path_t *nominal, const sim_path_t *faulted, const char *stopped_by);

#endif
