/* libFuzzer target: the readers of user files. The first byte chooses: 'v' the rest is a
 * voltage profile read by rrr-sim's --voltages (sim_args_parse), 'r' a robot description file
 * (robot_load), anything else an LCM log read by the replay's reader (lcm_log_read). Either must end (a bounded read, never a spin), never
 * crash, and when it accepts, what it returns must hold: a profile's times increase, its values
 * are finite and in range; a log's events are all of the file. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "lcm_log.h"
#include "robot_file.h"
#include "sim_args.h"

static char path[64];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    snprintf(path, sizeof path, "/dev/shm/rrr-fuzz-files.%d", (int)getpid());
    cli_set_quiet(1);
    return 0;
}

static int count_events(void *user, const lcm_eventlog_event_t *ev)
{
    (void)ev;
    (*(long *)user)++;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    FILE *f = fopen(path, "wb");
    if (!f)
        abort();
    if (fwrite(data + 1, 1, size - 1, f) != size - 1)
        abort();
    fclose(f);
    if (data[0] == 'v') {
        char *argv[] = {"rrr-sim", "--scenario", "openloop", "--voltages", path, NULL};
        sim_args_t a;
        if (sim_args_parse(&a, 5, argv) == 0) {
            const scenario_config_t *c = &a.c;
            if (c->volts.n < 1)
                abort();
            for (int k = 0; k < c->volts.n; k++) {
                if (!(c->volts.t[k] >= 0 && c->volts.t[k] <= 1e6) || (k > 0 && !(c->volts.t[k] > c->volts.t[k - 1])))
                    abort();
                for (int i = 0; i < 3; i++)
                    if (!isfinite(c->volts.u[k][i]) || fabs(c->volts.u[k][i]) > 1e3)
                        abort();
            }
        }
        sim_args_free(&a);
    } else if (data[0] == 'r') { /* a robot description file (robots/README.md, "The file's rules") */
        robot_desc_t d;
        char err[600];
        if (robot_load(path, &d, err, sizeof err) == 0) {
            const double *v = &d.base[0][0];
            for (size_t k = 0; k < (size_t)(&d.gravity - &d.base[0][0]) + 1; k++)
                if (!isfinite(v[k]) || fabs(v[k]) > 1e5)
                    abort();
            if (!(d.m3 > 0) || !(d.supply >= 0.1 && d.supply <= 1000) || d.counts_per_rev < 4 || !d.name[0] ||
                strlen(d.name) > 63)
                abort();
        } else if (!err[0] || strncmp(err, path, strlen(path)) != 0) {
            abort(); /* a refusal names the file */
        }
    } else {
        long events = 0, seen = 0;
        const int rc = lcm_log_read("--replay", path, count_events, &seen, &events);
        if (seen != events || (rc == 0 && size == 1 && events != 0))
            abort();
    }
    return 0;
}
