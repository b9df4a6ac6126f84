/* fault_spec.h - a fault injection written on a command line, "KIND[=VALUE]:JOINT@TIME", into
 * the simulated HAL's configuration (the HAL itself takes faults as data: sim_hal.h). */
#ifndef RRR_FAULT_SPEC_H
#define RRR_FAULT_SPEC_H

#include "sim_hal.h"

/* Parse "KIND:JOINT@TIME" (KIND: encoder-stuck, encoder-glitch=N, encoder-noise=SIGMA,
 * motor-open, sink-fail, overrun=MS, index-dead; JOINT 1..3; TIME [s]) into cfg, each value bounded by
 * what the simulated HAL represents: N and SIGMA in encoder counts (a jump; the standard
 * deviation of the gaussian noise on each reading), MS in milliseconds. Returns 0, or -1 with
 * a message in err (size errlen). */
int fault_spec_parse(sim_hal_config_t *cfg, const char *spec, char *err, unsigned errlen);

/* A fault whose onset is at or after the run's end (duration > 0; 0: until stopped) would never
 * be injected, and a campaign would count it as caught at 0 mm: -1 with a message naming the
 * first such fault (rrr-sim's, rrr-hil-plant's and rrr-board-sim's words), else 0. */
int fault_spec_check_end(const sim_hal_config_t *cfg, double duration, char *err, unsigned errlen);

#endif
