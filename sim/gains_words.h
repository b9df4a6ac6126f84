/*
 * gains_words.h - the words of a gain refusal: which check, which joint, what would pass.
 *
 * The firmware refuses gains with a code (RRR_E_GAINS, RRR_E_GAINS_RATE); a board's ACK frame
 * carries only that. The host knows the gains it sent, the robot's model and the configuration
 * they are judged under, so every program that reports a refusal (rrr-sim at start-up and on
 * LCM, rrr-board-sim, the bench) names the same condition in the same words, with the range of
 * Kd that passes every check at the Kp given (each edge rounded inward to three digits and
 * checked as the runtime checks it: a figure stated is one that passes).
 */
#ifndef RRR_SIM_GAINS_WORDS_H
#define RRR_SIM_GAINS_WORDS_H

#include <stddef.h>

#include "runtime/runtime.h"

/* The PD's model refusals (gains_sampled.h): the first joint damped below RRR_PD_ZETA_MIN, or
 * whose ringing the estimate cannot follow at the estimator's least K (rrr_pd_check_bandwidth),
 * with the least Kd that passes every PD check at its Kp under cfg (K, tick, sensing). 1, or 0
 * when every joint passes (or Kp, Kd > 0 fails first). */
int gains_words_pd(const rrr_pd_gains_t *g, const rrr_model_t *m, const rrr_config_t *cfg, char *why, size_t len);

/* The velocity-loop refusals (rrr_pd_check_velocity_loop, rrr_pid_check_velocity_loop) under
 * cfg's tick and sensing: the first joint, and the Kd that pass at its Kp. 1, or 0 when it
 * passes (or an earlier check refuses first). */
int gains_words_pd_velocity(const rrr_pd_gains_t *g, const rrr_model_t *m, const rrr_config_t *cfg, char *why,
                            size_t len);
int gains_words_pid(const rrr_pid_gains_t *g, const rrr_config_t *cfg, char *why, size_t len);

/* A configuration refusal that names its cause: a wiring sign neither 1 nor -1 (the joint and
 * which sign), the estimator's K against the tick (K h < 2,
 * rrr_est_check_rate), the PD's model bounds, either law's velocity loop. 1 with the words in
 * why, or 0 (the error's own text says it). */
int gains_words_config(const rrr_config_t *cfg, const rrr_model_t *m, rrr_err_t e, char *why, size_t len);

/* A GAINS command's refusal as rrr-sim answers it on LCM (RRR_COMMAND_ACK): for RRR_E_GAINS or
 * RRR_E_GAINS_RATE on a GAINS command of law PD or PID, the condition into reason, 1; else 0
 * (reason untouched: the error's own text says it). m the robot's model (NULL: the PD's model
 * bounds unnamed), cfg the configuration the gains are judged under (NULL: the defaults', a
 * board's K, tick and sensing). */
int gains_words_command(const rrr_cmd_t *c, const rrr_model_t *m, const rrr_config_t *cfg, rrr_err_t e, char *reason,
                        size_t len);

#endif
