/*
 * rrr-kin - inverse and forward kinematics of the 3RRR robot from the shell.
 *   rrr-kin [--robot FILE] ik X Y PHI               -> theta1 theta2 theta3 beta1 beta2 beta3
 *   rrr-kin [--robot FILE] fk TH1 TH2 TH3 [X Y PHI] -> beta1 beta2 beta3 x y phi
 * The robot: its description file (robots/README.md), the paper's by default.
 * Radians and metres, printed with %.12g. Bad input: a message on stderr, exit 2.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robot/kinematics.h"
#include "robot_file.h"

static int usage(void)
{
    fprintf(stderr, "usage: rrr-kin [--robot FILE] ik X Y PHI\n"
                    "       rrr-kin [--robot FILE] fk TH1 TH2 TH3 [X Y PHI]   (guess pose; default: base centroid, phi = 0)\n"
                    "  --robot FILE   the robot's description (robots/README.md; default: the paper's robot)\n");
    return 2;
}

static int parse(const char *s, real_t *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        fprintf(stderr, "rrr-kin: '%s' is not a finite number\n", s);
        return -1;
    }
    *out = rr_from_double(v);
    return 0;
}

int main(int argc, char **argv)
{
    static robot_desc_t desc;
    static rrr_model_t model;
    const rrr_model_t *m = &rrr_model_built; /* the robot the build is for (make ROBOT=FILE) */
    if (argc >= 2 && strncmp(argv[1], "--robot", 7) == 0) { /* --robot FILE or --robot=FILE, first */
        const char *path = argv[1][7] == '=' ? argv[1] + 8 : (argv[1][7] == '\0' && argc >= 3 ? argv[2] : NULL);
        if (!path)
            return usage();
        char err[400];
        if (robot_load(path, &desc, err, sizeof err)) {
            fprintf(stderr, "rrr-kin: --robot %s\n", err);
            return 2;
        }
        robot_to_model(&desc, &model);
        m = &model;
        const int used = argv[1][7] == '=' ? 1 : 2;
        argv += used;
        argc -= used;
    }
    if (argc < 2)
        return usage();
    if (strcmp(argv[1], "ik") == 0) {
        if (argc != 5)
            return usage();
        real_t x[3];
        for (int i = 0; i < 3; i++)
            if (parse(argv[2 + i], &x[i]))
                return 2;
        rrr_ik_t ik;
        rrr_err_t err = rrr_kin_ik(m, x, NULL, NULL, &ik);
        if (err != RRR_OK) {
            fprintf(stderr, "rrr-kin: ik (%g, %g, %g): %s\n", rr_to_double(x[0]), rr_to_double(x[1]), rr_to_double(x[2]),
                    rrr_strerror(err));
            return 2;
        }
        printf("%.12g %.12g %.12g %.12g %.12g %.12g\n", rr_to_double(ik.theta[0]), rr_to_double(ik.theta[1]),
               rr_to_double(ik.theta[2]), rr_to_double(ik.beta[0]), rr_to_double(ik.beta[1]), rr_to_double(ik.beta[2]));
        return 0;
    }
    if (strcmp(argv[1], "fk") == 0) {
        if (argc != 5 && argc != 8)
            return usage();
        real_t th[3];
        real_t guess[3] = {(m->O[0][0] + m->O[1][0] + m->O[2][0]) / 3, (m->O[0][1] + m->O[1][1] + m->O[2][1]) / 3, 0};
        for (int i = 0; i < 3; i++)
            if (parse(argv[2 + i], &th[i]))
                return 2;
        if (argc == 8)
            for (int i = 0; i < 3; i++)
                if (parse(argv[5 + i], &guess[i]))
                    return 2;
        /* the guess pose's own inverse kinematics gives the passive joints' guess */
        rrr_ik_t ik;
        rrr_err_t err = rrr_kin_ik(m, guess, NULL, NULL, &ik);
        if (err != RRR_OK) {
            fprintf(stderr, "rrr-kin: fk: guess pose (%g, %g, %g): %s\n", rr_to_double(guess[0]), rr_to_double(guess[1]),
                    rr_to_double(guess[2]), rrr_strerror(err));
            return 2;
        }
        real_t y[6] = {ik.beta[0], ik.beta[1], ik.beta[2], guess[0], guess[1], guess[2]};
        err = rrr_kin_fk(m, th, y, (real_t)(64 * RR_EPS), 50);
        if (err != RRR_OK) {
            fprintf(stderr, "rrr-kin: fk (%g, %g, %g): %s\n", rr_to_double(th[0]), rr_to_double(th[1]), rr_to_double(th[2]),
                    rrr_strerror(err));
            return 2;
        }
        printf("%.12g %.12g %.12g %.12g %.12g %.12g\n", rr_to_double(y[0]), rr_to_double(y[1]), rr_to_double(y[2]), rr_to_double(y[3]),
               rr_to_double(y[4]), rr_to_double(y[5]));
        return 0;
    }
    return usage();
}
