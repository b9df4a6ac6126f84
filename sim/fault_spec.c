/* fault_spec.c - a fault injection written on a command line, into the simulated HAL's (fault_spec.h). */
#include "fault_spec.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A fault's value within what the simulated HAL represents: counts in 32 bits (noise at most
 * 1e8 counts, so six sigma stay inside), a late tick of at most 1000 s (the missed boundaries
 * fit an int). */
static int check_value(sim_fault_kind_t kind, double value, const char *spec, char *err, unsigned errlen)
{
    if (kind == SIM_FAULT_ENCODER_NOISE && !(value > 0 && value <= 1e8)) {
        snprintf(err, errlen, "fault '%s': SIGMA must be a number of counts in (0, 1e8]", spec);
        return -1;
    }
    if (kind == SIM_FAULT_OVERRUN && !(value > 0 && value <= 1e6)) {
        snprintf(err, errlen, "fault '%s': MS must be a number of milliseconds in (0, 1e6]", spec);
        return -1;
    }
    if (kind == SIM_FAULT_ENCODER_GLITCH && (value != floor(value) || value == 0 || fabs(value) > 1e9)) {
        snprintf(err, errlen, "fault '%s': N must be a non-zero whole number of counts", spec);
        return -1;
    }
    return 0;
}

int fault_spec_parse(sim_hal_config_t *cfg, const char *spec, char *err, unsigned errlen)
{
    static const struct {
        const char *name;
        sim_fault_kind_t kind;
        int has_value;
    } kinds[] = {
        {"encoder-stuck", SIM_FAULT_ENCODER_STUCK, 0}, {"encoder-glitch", SIM_FAULT_ENCODER_GLITCH, 1},
        {"encoder-noise", SIM_FAULT_ENCODER_NOISE, 1}, {"motor-open", SIM_FAULT_MOTOR_OPEN, 0},
        {"sink-fail", SIM_FAULT_SINK_FAIL, 0},         {"overrun", SIM_FAULT_OVERRUN, 1},
        {"index-dead", SIM_FAULT_INDEX_DEAD, 0},
    };
    if (cfg->nfaults >= SIM_MAX_FAULTS) {
        snprintf(err, errlen, "too many faults (at most %d)", SIM_MAX_FAULTS);
        return -1;
    }
    const char *colon = strchr(spec, ':'), *at = strchr(spec, '@');
    if (!colon || !at || at < colon) {
        snprintf(err, errlen, "fault '%s': expected KIND:JOINT@TIME", spec);
        return -1;
    }
    char kind[32];
    size_t klen = (size_t)(colon - spec);
    if (klen >= sizeof kind) {
        snprintf(err, errlen, "fault '%s': unknown kind", spec);
        return -1;
    }
    memcpy(kind, spec, klen);
    kind[klen] = '\0';
    char *eq = strchr(kind, '=');
    double value = 0;
    if (eq) {
        *eq = '\0';
        char *end;
        value = strtod(eq + 1, &end);
        if (end == eq + 1 || *end != '\0' || !isfinite(value) || isspace((unsigned char)eq[1])) {
            snprintf(err, errlen, "fault '%s': bad value '%s'", spec, eq + 1);
            return -1;
        }
    }
    int found = -1;
    for (unsigned k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
        if (strcmp(kind, kinds[k].name) == 0)
            found = (int)k;
    if (found < 0) {
        snprintf(err, errlen,
                 "fault '%s': unknown kind '%s' (encoder-stuck, encoder-glitch=N, encoder-noise=SIGMA, motor-open, "
                 "sink-fail, overrun=MS, index-dead)",
                 spec, kind);
        return -1;
    }
    if (kinds[found].has_value != (eq != NULL)) {
        snprintf(err, errlen, "fault '%s': %s %s a value", spec, kind, kinds[found].has_value ? "needs" : "takes no");
        return -1;
    }
    if (check_value(kinds[found].kind, value, spec, err, errlen) != 0)
        return -1;
    char *end;
    long joint = strtol(colon + 1, &end, 10);
    if (end != colon + 2 || end != at || joint < 1 || joint > 3) {
        snprintf(err, errlen, "fault '%s': joint must be 1, 2 or 3", spec);
        return -1;
    }
    double t = strtod(at + 1, &end);
    if (end == at + 1 || *end != '\0' || !isfinite(t) || t < 0 || t > 1e6 || isspace((unsigned char)at[1])) {
        snprintf(err, errlen, "fault '%s': TIME '%s' must be a number of seconds in [0, 1e6]", spec, at + 1);
        return -1;
    }
    sim_fault_t *f = &cfg->faults[cfg->nfaults++];
    f->kind = kinds[found].kind;
    f->joint = (int)joint - 1;
    f->t = t;
    f->value = value;
    f->fired = 0;
    return 0;
}

int fault_spec_check_end(const sim_hal_config_t *cfg, double duration, char *err, unsigned errlen)
{
    static const char *const nth[] = {"first", "second", "third or later"};
    for (int k = 0; k < cfg->nfaults; k++)
        if (duration > 0 && cfg->faults[k].t >= duration) {
            snprintf(err, errlen,
                     "--inject (the %s one): its onset %g s is at or after the run's end (--duration %g s): it would "
                     "never be injected",
                     nth[k < 2 ? k : 2], cfg->faults[k].t, duration);
            return -1;
        }
    return 0;
}
