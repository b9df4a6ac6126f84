/*
 * runtime_internal.h - what the runtime's modules share, and nothing outside them uses.
 *
 * The runtime is four modules around one state (rrr_runtime_t, runtime.h):
 *   runtime_config.c   defaults, checks, and the values derived from a configuration;
 *   runtime_command.c  commands and scripted starts: every motion checked before it is begun;
 *   supervision.c      the fault checks, their counters, and the one "outputs off";
 *   runtime.c          init and the tick, a list of stages.
 * The control laws sit behind a table (control/laws.h) and read rrr_law_in_t, not this state.
 */
#ifndef RRR_RUNTIME_INTERNAL_H
#define RRR_RUNTIME_INTERNAL_H

#include "runtime/runtime.h"

/* runtime_config.c */
uint32_t rrr_rt_to_ticks(const rrr_config_t *cfg, real_t seconds);
real_t rrr_rt_drive_accel_max(const rrr_model_t *m, const rrr_config_t *c);
rrr_err_t rrr_rt_check_sampled(const rrr_model_t *m, const rrr_config_t *c);
/* What follows from the law and its gains: law_tau, the tracking hold's ticks, the probe's. */
void rrr_rt_derive_law(rrr_runtime_t *rt);

/* runtime.c */
real_t rrr_rt_trajectory_time(const rrr_runtime_t *rt);
/* The reduced model at this tick's estimate (rrr_dyn_terms), computed on its first use in the
 * tick (the PID law's; the drive observer's own terms below take its M_theta when the law
 * computed it) and shared; only with a healthy estimate. */
const rrr_dyn_terms_t *rrr_rt_dyn(rrr_runtime_t *rt);
/* The drive observer's terms: the tick's M_theta (rrr_rt_dyn) and n at the observer's own
 * velocity (rrr_dyn_n_at), written to buf; rrr_rt_dyn's before it starts. */
const rrr_dyn_terms_t *rrr_rt_dobs_terms(rrr_runtime_t *rt, rrr_dyn_terms_t *buf);

/* supervision.c */
void rrr_rt_outputs_off(rrr_runtime_t *rt);
void rrr_rt_fault_at(rrr_runtime_t *rt, rrr_err_t err, uint32_t tick);
void rrr_rt_fault(rrr_runtime_t *rt, rrr_err_t err);
rrr_err_t rrr_rt_speeds(rrr_runtime_t *rt);
/* The heartbeat: the ticks since the last command counted (a gap's included), RRR_E_HEARTBEAT
 * (fault_value those ticks) beyond heartbeat_ticks when that is set. */
rrr_err_t rrr_rt_heartbeat(rrr_runtime_t *rt);
rrr_err_t rrr_rt_plausibility(rrr_runtime_t *rt, const rrr_ik_t *target, const real_t x_d[RRR_NLEG],
                              const real_t u_prev[RRR_NLEG]);
void rrr_rt_supervise(rrr_runtime_t *rt);
/* The stale rule's net drive (supervision.c): n ticks driven in direction dir (+1 or -1) added,
 * held within +-RRR_STALE_NET_MAX. */
#define RRR_STALE_NET_MAX 0x40000000
void rrr_rt_stale_step(int32_t *net, int dir, uint32_t n);
rrr_err_t rrr_rt_probe(rrr_runtime_t *rt, rrr_ik_t *target);
/* Homed: every index edge where the reference puts an index, and no index crossed without one. */
void rrr_rt_index_start(rrr_runtime_t *rt);
rrr_err_t rrr_rt_index(rrr_runtime_t *rt);

#endif
