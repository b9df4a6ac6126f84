/* sim_args.h - rrr-sim's command line into a scenario configuration (shared by
 * the runner and the replay, which re-reads a log's recorded arguments). */
#ifndef RRR_SIM_ARGS_H
#define RRR_SIM_ARGS_H

#include "rt.h"
#include "scenario.h"

typedef struct {
    scenario_config_t c;
    const char *scen;
    const char *csv_path, *volt_path, *lcm_url, *replay_path, *auth_key, *summary_json;
    double csv_every;
    int lcm_every;
    unsigned lcm_queue;
    double move_T;
    double *vt;          /* the voltage profile (owned) */
    double (*vu)[3];
    char *args;          /* the arguments as a POSIX shell would quote them (for the log; owned) */
    rt_opts_t rt;        /* --rt-priority, --cpu (rt_apply before the run) */
    const char *robot_path, *plant_robot_path; /* --robot, --plant-robot */
    int dry_run;         /* --dry-run: check the set-up, run nothing */
    int counts_set, supply_set, excite_set;                /* given on the command line: a file does not override */
    int x0_set;                                            /* --x0 given */
    int coulomb_set, backlash_set;                         /* --coulomb, --backlash: over the plant file's */
    double coulomb[3], backlash[3];                        /* [N m], [rad] */
} sim_args_t;

/* 0: parsed; 1: --help printed; 2: an error was printed (exit 2). */
int sim_args_parse(sim_args_t *a, int argc, char **argv);
void sim_args_free(sim_args_t *a);

/* Split a recorded argument string (as sim_args_parse joins them) in place into argv[0..max-1].
 * The count, or -1 when malformed or more than max. */
int sim_args_split(char *s, char **argv, int max);

#endif
