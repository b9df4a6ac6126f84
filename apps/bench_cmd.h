/*
 * bench_cmd.h - the bench's commands to a board (rrr-hil-plant): a --command-at line
 * "T:CMD[,V...]" in rrr-cmd's words, and the paper's scenarios as the commands that start them.
 *
 *   T:arm | disarm | stop | estop | clear | heartbeat | save | defaults | home
 *   T:jig,X,Y,PHI                    a robot without referencing stands at this pose now
 *   T:setpoint,X,Y,PHI[,MOVE]        a step (MOVE 0, the default) or a minimum-jerk move of MOVE s
 *   T:move,X,Y,PHI,MOVE              the same with MOVE > 0
 *   T:circle,CX,CY,R,W[,PHI]
 *   T:gains,pd,KP,KD | T:gains,pid,KP,KI,KD   (rrr-cmd's order; a gain is one number, or three
 *                                              joined by '/': 950/950/900)
 *   T:scenario,pd|pid                the paper's PD step or PID circle with its gains, armed
 *                                     first when the board is idle (as rrr-sim's scenario command)
 *
 * T is the bench's time [s] in [0, 1e6]; numbers are whole decimal numbers (cli.h's rules).
 */
#ifndef RRR_BENCH_CMD_H
#define RRR_BENCH_CMD_H

#include <stddef.h>

#include "runtime/command.h"

#define BENCH_CMD_MAX 3 /* commands one line becomes (a scenario: gains, arm, the motion) */

typedef struct {
    double t; /* [s] */
    int n;    /* commands in c */
    rrr_cmd_t c[BENCH_CMD_MAX];
    int arm_at; /* the index of an ARM to send only when the board is IDLE, or -1 */
} bench_cmd_t;

/* Parse one --command-at value. 0, or -1 with the reason (naming the value and what was
 * expected) in err. */
int bench_cmd_parse(const char *spec, bench_cmd_t *out, char *err, size_t errlen);

/* A command type's word as --command-at writes it ("?" for a type without one). */
const char *bench_cmd_name(unsigned type);

/* The paper's scenario `name` (pd, pid) as commands: its gains, an ARM (arm_at) and its motion.
 * 0, or -1 with the reason in err. */
int bench_cmd_scenario(const char *name, bench_cmd_t *out, char *err, size_t errlen);

#endif
