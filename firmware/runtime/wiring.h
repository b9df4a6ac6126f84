/*
 * wiring.h - how the controller believes each joint's motor and encoder are wired (the robot
 * file's `wiring`, robots/README.md), applied at the HAL boundary, as a motor controller's
 * direction settings are (ODrive's encoder and motor direction, moteus's output sign):
 *   - the reading: an encoder of sign -1 counts down as its joint angle rises. Every field of
 *     the HAL's reading is turned round before anything reads it (the sensing, homing, the index
 *     check, the telemetry): the angle, the rate, the counter and the count latched at the last
 *     index edge; the edges' number is a number of edges and stays.
 *   - the voltages: a motor of sign -1 (its leads the other way round) drives its joint down
 *     under a positive voltage. Every voltage the runtime writes is turned round on its way to
 *     the HAL, homing's too, and what the HAL says it applied is turned back; "outputs off" is
 *     zero either way.
 * The runtime thinks in the joints' sense alone: its voltages, readings and telemetry are the
 * joints', whatever the wiring.
 *
 * The count's interval. A HAL reads the middle of a count's interval, (count + 1/2) times its
 * width, as a counter counting up with the angle has it: count c holds over [c, c + 1) counts of
 * the angle (sim_hal.c, the boards' board_hal.c). A counter counting down through the same
 * encoder edges holds c over (c - 1, c] of the HAL's angle: the reading turned round lies one
 * count below the middle of its interval. One count's width (rad_per_count) added puts it back,
 * so that a reversed encoder, told, reads exactly as the same encoder wired the normal way: the
 * counter turned round (-c) is that encoder's count, and the latched index count turned round is
 * the count that encoder would have latched at the same edge. Homing's reference and the index
 * check take the reading at the latched count from the counts since it (homing.c, supervision.c),
 * and so stay within a count of the truth as for the normal wiring.
 */
#ifndef RRR_WIRING_H
#define RRR_WIRING_H

#include <stdint.h>

#include "hal.h"
#include "robot/model.h"
#include "num/rrr_error.h"

typedef struct {
    int8_t motor_sign[RRR_NLEG];   /* +1: a positive voltage drives the joint angle up; -1: down */
    int8_t encoder_sign[RRR_NLEG]; /* +1: the count rises with the joint angle; -1: it falls */
} rrr_wiring_t;

/* The wiring of the robot an image was built for (apps/robot_gen.c, beside rrr_built_homing; make
 * cross ROBOT=FILE): its file's `wiring` (sim/robot_file.c robot_to_wiring), +1 where it has none. */
extern const rrr_wiring_t rrr_built_wiring;

/* Every sign +1: each motor and encoder wired the normal way. */
void rrr_wiring_default(rrr_wiring_t *w);

/* RRR_E_CONFIG unless every sign is +1 or -1. */
rrr_err_t rrr_wiring_check(const rrr_wiring_t *w);

/* The HAL's reading j into the joints' sense, in place (above): each joint of encoder sign -1 has
 * its angle turned round (less one count's width, rad_per_count where positive, 0 else), its
 * rate, its counter and its latched index count negated (the counts modulo 2^32, as the
 * counters wrap). The signs as rrr_wiring_check accepts them. */
void rrr_wiring_reading(const rrr_wiring_t *w, hal_joints_t *j);

/* Voltages between the joints' sense and the motors': each of motor sign -1 negated. The same
 * both ways (what the runtime writes, and what the HAL says it applied); in and out may be one. */
void rrr_wiring_motor(const rrr_wiring_t *w, const real_t in[RRR_NLEG], real_t out[RRR_NLEG]);

#endif
