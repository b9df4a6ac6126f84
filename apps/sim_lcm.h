/* sim_lcm.h - rrr-sim's LCM side: telemetry and status out, commands in. */
#ifndef RRR_SIM_LCM_H
#define RRR_SIM_LCM_H

#include "lcm_io.h"
#include "scenario.h"

/* How many received commands were refused for how they arrived (the status counts them). */
typedef struct {
    uint32_t bad_tag, replayed, ahead, unsigned_motion;
} sim_auth_counts_t;

typedef struct {
    rrr_lcm_t *lcm;
    int every;                 /* publish every Nth tick */
    uint32_t rows;
    double next_status;        /* [s] */
    int32_t status_seq;
    uint32_t cmd_accepted, cmd_rejected, cmd_unanswered;
    int auth_required;         /* --auth-key: commands that can move the robot must be signed */
    sim_auth_counts_t auth;
} sim_lcm_t;

/* Whether a received command may be carried out, given how it arrived: a stop (STOP, DISARM,
 * ESTOP) always; any other only when signed and verified, or unsigned when no key is required
 * (auth_required 0). RRR_OK, or RRR_E_ARG with the reason; refusals and doubtful stops are
 * counted in n. Used by rrr-sim and by the bench plant before it forwards to a board. */
rrr_err_t sim_lcm_admit(const rrr_command_t *m, rrr_auth_t auth, int auth_required, sim_auth_counts_t *n,
                        char *reason, size_t len);

int sim_lcm_open(sim_lcm_t *s, const char *url, unsigned queue, int every, char *err, size_t errlen);
/* Require signed commands (HMAC-SHA256 with the key in key_path, mode 0600): 0, or -1 with err. */
int sim_lcm_require_auth(sim_lcm_t *s, const char *key_path, char *err, size_t errlen);
/* The run information, once: the arguments, the tick, the estimator's start, and where the
 * controller's model and the simulated robot came from (their files and hashes). */
void sim_lcm_run_info(sim_lcm_t *s, const char *args, double tick_hz, const real_t yhat0[6], const rrr_model_t *model,
                      const char *plant_robot, uint32_t plant_hash);
void sim_lcm_row(sim_lcm_t *s, const scenario_row_t *row);
/* At a tick boundary: apply every command received since the last one, and ack each. */
void sim_lcm_between(sim_lcm_t *s, rrr_runtime_t *rt, double t);
/* Translate and check one LCM command; apply it. Returns the error (RRR_OK: accepted) and a reason. */
rrr_err_t sim_lcm_apply(rrr_runtime_t *rt, const rrr_command_t *m, char *reason, size_t len);
/* An LCM command as the runtime's command (no scenario selection): RRR_OK, or why not. */
rrr_err_t sim_lcm_to_cmd(const rrr_command_t *m, rrr_cmd_t *c, char *reason, size_t len);
/* The words for a refusal (rt may be NULL). */
void sim_lcm_reason(const rrr_runtime_t *rt, const rrr_command_t *m, rrr_err_t e, char *reason, size_t len);
/* Drain, close, print the figures to stdout; the number of messages published. */
unsigned long long sim_lcm_close(sim_lcm_t *s);
/* Close without a word (a run refused before it started). */
void sim_lcm_discard(sim_lcm_t *s);

#endif
