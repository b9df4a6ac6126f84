/*
 * robot_file.h - a robot description file (robots/README.md) into the firmware's model and the
 * plant's parameters. Host code: parsed with libyaml; the firmware never parses (a board's
 * model is generated from the file at build time, apps/robot_gen.c).
 *
 * The file's rules are robots/README.md's ("The file's rules"), the same as rrr_tools/robot.py's and
 * tested on one corpus (tests/robot_corpus/): a regular file of at most ROBOT_FILE_MAX bytes, one
 * YAML document of printable UTF-8, every required key and no unknown one, each number in decimal
 * notation within its key's range; a refusal names the key path ("link1[2].mass: must be
 * positive, got -1"). A geometry for which no pose near the base's
 * centre assembles in the working mode (Delta_s(-1,-1,-1), det A < 0) is refused too.
 */
#ifndef RRR_ROBOT_FILE_H
#define RRR_ROBOT_FILE_H

#include <stdint.h>

#include "robot/model.h"
#include "plant.h"
#include "runtime/homing.h"
#include "runtime/wiring.h"
#include "sim_hal.h"

/* A robot file is a regular file of at most this many bytes (rrr_tools/robot.py: MAX_BYTES). */
#define ROBOT_FILE_MAX (1 << 20)

typedef struct {
    char name[64];
    double base[3][2];                       /* O_i [m] */
    double radius;                           /* platform circumradius b [m] */
    double alpha[3];                         /* platform joint directions [rad] */
    double m3, J3;                           /* platform mass [kg], inertia about its centre [kg m^2] */
    double l1[3], m1[3], J1[3];              /* link 1 per leg */
    double l2[3], m2[3], J2[3];              /* link 2 per leg */
    double r[3], Jm[3], Km[3], Ke[3], Ra[3]; /* drive per leg */
    double friction;                         /* viscous, on the revolute joints [N m s/rad] */
    double coulomb[3];                       /* friction.coulomb: on each active joint [N m] (0: none): the plant's,
                                                and the model's bound (drive_observer.h) */
    double backlash[3];                      /* drive.backlash: the plant's gear play [rad at the joint] (0: none) */
    double gravity;                          /* along -y of the robot plane [m/s^2] */
    int32_t counts_per_rev;                  /* encoder counts per joint revolution */
    int32_t counts_per_motor_rev;            /* encoder.counts_per_motor_rev: counts per motor turn, the
                                                index's period (0: not given) */
    int referenced;                          /* 1: the file has a referencing section */
    double stop[3][2];                       /* referencing.stops: each joint's [min, max] [rad] */
    int home[3];                             /* referencing.home: the stop each joint homes against (0 min, 1 max) */
    double home_pose[3];                     /* the pose of the home corner (x, y, phi) [m, m, rad] */
    double home_speed[3];                    /* referencing.speed: each joint's homing speed [rad/s] */
    double index_angle[3];                   /* referencing.index_angle: the joint angle of the first index edge
                                                met travelling away from the home stop [rad] */
    int motor_sign[3], encoder_sign[3];      /* wiring: +1 or -1 each (default +1) */
    double supply;                           /* [V] */
    char path[256];                          /* the file it came from */
    uint32_t hash;                           /* FNV-1a of its bytes */
} robot_desc_t;

/* Read and check FILE. 0, or -1 with the reason ("FILE: key.path: why") in err. */
int robot_load(const char *path, robot_desc_t *d, char *err, unsigned errlen);

/* The same for a plant's file (rrr-sim --plant-robot): the truth of a simulated robot, which
 * may be one homing refuses (a stop missing, an index near its stop), so referencing's homing
 * checks (the index's margin, the home corner, homing's path) are left out. */
int robot_load_truth(const char *path, robot_desc_t *d, char *err, unsigned errlen);

/* The paper's robot, as robots/paper.yaml describes it (no file needed). */
void robot_paper(robot_desc_t *d);

/* The firmware's model of the robot (derived constants filled; source = the file's path; the
 * Coulomb friction's bound from friction.coulomb). */
void robot_to_model(const robot_desc_t *d, rrr_model_t *m);

/* The plant's parameters (damping on, no inductance, the file's friction, Coulomb friction,
 * backlash and gravity, its stops). */
void robot_to_plant(const robot_desc_t *d, plant_params_t *p);

/* A referenced description checked again after its stops, home or speeds changed, as the reader
 * checks a file: the home corner's pose (home_pose), and homing's path clear of singularities
 * from every start. 0, or -1 when the reader would refuse it. */
int robot_referencing_check(robot_desc_t *d);

/* What homing needs of a referenced file (the controller's: what it believes), with the
 * defaults of homing.h for the rest; enabled 0 for a file without referencing. */
void robot_to_homing(const robot_desc_t *d, rrr_homing_config_t *h);

/* The file's wiring as the controller takes it (what it believes of each motor's and encoder's
 * sense, the firmware's wiring.h): the signs, +1 where the file has no wiring. */
void robot_to_wiring(const robot_desc_t *d, rrr_wiring_t *w);

/* The simulated encoders of a referenced file (the plant's: the truth): the index once per motor
 * turn, placed so that the edge met travelling away from the home stop is at index_angle (the
 * quarter-count pulse's other end faces the stop), and the wiring's signs. */
void robot_to_sim_encoders(const robot_desc_t *d, sim_hal_config_t *c);

#endif
