#define _POSIX_C_SOURCE 200809L /* mkstemp, mkdtemp, mkfifo, fdopen */
/* The robot description file (sim/robot_file.h): robots/paper.yaml is the paper's robot, field
 * by field, in the model and in the plant; per-leg lists reach each leg; a file carries its hash. */
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "plant.h"
#include "robot_file.h"
#include "support.h"

static void load(const char *path, robot_desc_t *d)
{
    char err[400];
    if (robot_load(path, d, err, sizeof err))
        fail_msg("%s", err);
}

static void test_paper_file_is_the_paper(void **st)
{
    (void)st;
    robot_desc_t f, p;
    load("robots/paper.yaml", &f);
    robot_paper(&p);
    assert_string_equal(f.name, p.name);
    assert_true(f.hash != 0);
    /* the numbers, to the last bit of a double (the file prints them with 17 digits) */
    const double *a = &f.base[0][0], *b = &p.base[0][0];
    const size_t n = (size_t)(&f.friction - &f.base[0][0]) + 3; /* base .. Ra, friction, gravity, */
    for (size_t k = 0; k < n - 1; k++)                          /* not counts_per_rev */
        assert_true(fabs(a[k] - b[k]) <= 4e-16 * fmax(1.0, fabs(b[k])));
    assert_int_equal(f.counts_per_rev, p.counts_per_rev);
    assert_true(f.supply == p.supply);

    /* the model: the hand-written constant's fields and derived values */
    rrr_model_t m;
    robot_to_model(&f, &m);
    const rrr_model_t *r = &rrr_model_paper;
    const real_t *x = &m.O[0][0], *y = &r->O[0][0];
    const size_t nr = (size_t)(&m.sing_min_phiy - &m.O[0][0]);
    for (size_t k = 0; k < nr; k++)
        assert_near(x[k], y[k], TOL3(1e-15, 1e-7, 3e-6) * fmax(1.0, fabs(rr_to_double(y[k]))));
    for (size_t k = 0; k < sizeof m.d / sizeof(real_t); k++)
        assert_near((&m.d.inv_l2[0])[k], (&r->d.inv_l2[0])[k],
                    TOL3(1e-15, 1e-6, 4e-5) * fmax(1.0, fabs(rr_to_double((&r->d.inv_l2[0])[k]))));
    assert_int_equal(m.det_sign, r->det_sign);
    assert_string_equal(m.source, "robots/paper.yaml");
    assert_int_equal(m.source_hash, f.hash);

    /* the plant */
    plant_params_t pf, pp;
    robot_to_plant(&f, &pf);
    plant_params_paper(&pp);
    const double *u = &pf.O[0][0], *v = &pp.O[0][0];
    for (size_t k = 0; k < (size_t)(&pf.La - &pf.O[0][0]); k++)
        assert_true(fabs(u[k] - v[k]) <= 4e-16 * fmax(1.0, fabs(v[k])));
    assert_true(pf.friction == pp.friction && pf.motor_damping == pp.motor_damping);
}

/* A list of three per leg reaches each leg, in the model and in the plant. */
static void test_per_leg_values(void **st)
{
    (void)st;
    char path[] = "/tmp/rrr-robot-XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs(
        "name: legs\n"
        "base: [[0.0, 0.0], [1.2, 0.0], [0.6, 1.0392304845413263]]\n"
        "platform: {radius: 0.11547005383792516, joint_angles: [3.6651914291880923, -0.5235987755982988, "
        "1.5707963267948966], mass: 0.978, inertia: 0.007}\n"
        "link1: [{length: 0.580, mass: 2.0, inertia: 0.12}, {length: 0.581, mass: 2.1, inertia: 0.13},"
        " {length: 0.582, mass: 2.2, inertia: 0.14}]\n"
        "link2: {length: 0.620, mass: 0.750, inertia: 0.03}\n"
        "drive: [{gear_ratio: 10, rotor_inertia: 0.01, torque_constant: 3.0, back_emf_constant: 0.1, resistance: 3.0},"
        " {gear_ratio: 10, rotor_inertia: 0.01, torque_constant: 3.1, back_emf_constant: 0.1, resistance: 3.0},"
        " {gear_ratio: 12, rotor_inertia: 0.01, torque_constant: 3.0, back_emf_constant: 0.1, resistance: 2.5}]\n"
        "friction: {viscous: 0.01}\ngravity: 0.0\nencoder: {counts_per_rev: 4096}\nsupply: 24\n",
        fp);
    fclose(fp);
    robot_desc_t d;
    load(path, &d);
    remove(path);
    rrr_model_t m;
    plant_params_t p;
    robot_to_model(&d, &m);
    robot_to_plant(&d, &p);
    const double l1[3] = {0.580, 0.581, 0.582}, Km[3] = {3.0, 3.1, 3.0}, r[3] = {10, 10, 12}, Ra[3] = {3, 3, 2.5};
    for (int i = 0; i < 3; i++) {
        assert_true(p.l1[i] == l1[i] && p.Km[i] == Km[i] && p.r[i] == r[i] && p.Ra[i] == Ra[i] && p.l2[i] == 0.620);
        assert_near(m.l1[i], l1[i], TOL3(1e-15, 1e-7, 2e-6));
        /* B_s = r Km / Ra per joint */
        assert_near(rrr_model_bs(&m, i), r[i] * Km[i] / Ra[i], TOL3(1e-14, 1e-5, 4e-5));
    }
    assert_int_equal(d.counts_per_rev, 4096);
    assert_true(p.friction == 0.01 && d.supply == 24);
}

/* The corpus both parsers read (tests/robot_corpus/expected.txt; tools/tests/test_robot_corpus.py
 * runs the same list through rrr_tools/robot.py): each file accepted with the values listed, or
 * refused with the message listed after its path. */
static int corpus_value(const robot_desc_t *d, const char *kv)
{
    const char *eq = strchr(kv, '=');
    if (!eq)
        return 0;
    const size_t k = (size_t)(eq - kv);
    const char *v = eq + 1;
    if (k == 4 && strncmp(kv, "name", 4) == 0)
        return strcmp(d->name, v) == 0;
    double want = strtod(v, NULL), got;
    int leg = -1;
    char tail;
    if (k == 16 && strncmp(kv, "friction.coulomb", k) == 0) /* every joint's */
        return d->coulomb[0] == want && d->coulomb[1] == want && d->coulomb[2] == want;
    if (k == 14 && strncmp(kv, "drive.backlash", k) == 0)
        return d->backlash[0] == want && d->backlash[1] == want && d->backlash[2] == want;
    if (sscanf(kv, "friction.coulomb[%d%c", &leg, &tail) == 2 && tail == ']' && leg >= 0 && leg < 3)
        return k == 19 && d->coulomb[leg] == want;
    if (sscanf(kv, "drive[%d%c", &leg, &tail) == 2 && tail == ']' && leg >= 0 && leg < 3)
        return k == 17 && strncmp(kv + 8, ".backlash", 9) == 0 && d->backlash[leg] == want;
    if (k == 13 && strncmp(kv, "platform.mass", k) == 0)
        got = d->m3;
    else if (k == 7 && strncmp(kv, "gravity", k) == 0)
        got = d->gravity;
    else if (k == 6 && strncmp(kv, "supply", k) == 0)
        got = d->supply;
    else if (k == 22 && strncmp(kv, "encoder.counts_per_rev", k) == 0)
        got = d->counts_per_rev;
    else
        return 0;
    return got == want;
}

static void test_corpus(void **st)
{
    (void)st;
    FILE *f = fopen("tests/robot_corpus/expected.txt", "r");
    assert_non_null(f);
    char line[1024];
    int n = 0, bad = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        line[strcspn(line, "\n")] = '\0';
        char *fields[8] = {0};
        int nf = 0;
        for (char *tok = strtok(line, "\t"); tok && nf < 8; tok = strtok(NULL, "\t"))
            fields[nf++] = tok;
        assert_true(nf >= 2);
        char path[512], err[600];
        snprintf(path, sizeof path, "tests/robot_corpus/%s", fields[0]);
        robot_desc_t d;
        const int rc = robot_load(path, &d, err, sizeof err);
        n++;
        if (strcmp(fields[1], "accept") == 0) {
            if (rc != 0) {
                print_message("%s: refused: %s\n", fields[0], err);
                bad++;
                continue;
            }
            for (int i = 2; i < nf; i++)
                if (!corpus_value(&d, fields[i])) {
                    print_message("%s: %s does not hold\n", fields[0], fields[i]);
                    bad++;
                }
            continue;
        }
        assert_true(nf == 3);
        const size_t pl = strlen(path);
        const char *tail = err + pl;
        if (rc == 0 || strncmp(err, path, pl) != 0) {
            print_message("%s: %s (expected a refusal: %s)\n", fields[0], rc == 0 ? "accepted" : err, fields[2]);
            bad++;
            continue;
        }
        tail += strncmp(tail, ": ", 2) == 0 ? 2 : 1;
        if (strncmp(tail, fields[2], strlen(fields[2])) != 0) {
            print_message("%s: '%s', expected '%s...'\n", fields[0], tail, fields[2]);
            bad++;
        }
    }
    fclose(f);
    assert_true(n >= 60);
    assert_int_equal(bad, 0);
}

/* Only regular files of at most ROBOT_FILE_MAX bytes are read: a device, a FIFO or a directory
 * is refused at once (/dev/zero and a FIFO used to spin for ever), a larger file by its size. */
static void test_special_files(void **st)
{
    (void)st;
    robot_desc_t d;
    char err[400];
    assert_int_equal(robot_load("/dev/zero", &d, err, sizeof err), -1);
    assert_non_null(strstr(err, "/dev/zero: not a regular file"));
    assert_int_equal(robot_load("tests", &d, err, sizeof err), -1);
    assert_non_null(strstr(err, "tests: is a directory"));
    char dir[] = "/tmp/rrr-robot-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char fifo[64], big[64];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    snprintf(big, sizeof big, "%s/big.yaml", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(robot_load(fifo, &d, err, sizeof err), -1); /* no writer: would block, or spin */
    assert_non_null(strstr(err, "not a regular file"));
    FILE *fp = fopen(big, "w");
    assert_non_null(fp);
    fputs("# ", fp);
    for (int i = 0; i < ROBOT_FILE_MAX; i++)
        fputc('x', fp);
    fclose(fp);
    assert_int_equal(robot_load(big, &d, err, sizeof err), -1);
    assert_non_null(strstr(err, "larger than the 1048576 a robot file may be"));
    remove(fifo);
    remove(big);
    rmdir(dir);
}

/* robots/paper-referenced.yaml: the plant meets the file's stops. Driven open loop towards the
 * home stops (min, min, max) from the PD scenario's start, the three legs come to rest at the
 * home corner, pressed by their torque over the contact's stiffness, and the platform at the
 * corner's pose the reader computed. */
static void test_referenced_plant_homes_to_corner(void **st)
{
    (void)st;
    robot_desc_t d;
    char err[600];
    assert_int_equal(robot_load("robots/paper-referenced.yaml", &d, err, sizeof err), 0);
    assert_true(d.referenced && d.home[0] == 0 && d.home[1] == 0 && d.home[2] == 1);
    assert_int_equal(d.counts_per_motor_rev, 10000);
    plant_params_t p;
    robot_to_plant(&d, &p);
    assert_true(p.stops);
    double q[PLANT_NQ], qd[PLANT_NQ];
    const double x0[3] = {0.36, 0.38, 0.2}, thd[3] = {0, 0, 0};
    assert_int_equal(plant_ik(&p, x0, q), 0);
    assert_int_equal(plant_consistent_velocity(&p, q, thd, qd), 0);
    plant_t pl;
    assert_int_equal(plant_init(&pl, &p, q, qd), 0);
    for (int i = 0; i < 3; i++)
        pl.u[i] = d.home[i] ? 3.0 : -3.0;
    for (int k = 0; k < 3000; k++)
        assert_int_equal(plant_step(&pl, 1e-3), 0);
    for (int i = 0; i < 3; i++) {
        const double past = d.home[i] ? plant_q(&pl)[i] - d.stop[i][1] : d.stop[i][0] - plant_q(&pl)[i];
        print_message("joint %d: %.3g mrad past its home stop, %.2g rad/s\n", i + 1, past * 1e3, plant_qdot(&pl)[i]);
        assert_true(past > 0 && past < 1e-3);
        assert_true(fabs(plant_qdot(&pl)[i]) < 1e-6);
    }
    const double *y = plant_q(&pl) + 6;
    print_message("platform at (%.4f, %.4f, %.4f), the home corner's pose (%.4f, %.4f, %.4f)\n", y[0], y[1], y[2],
                  d.home_pose[0], d.home_pose[1], d.home_pose[2]);
    assert_true(hypot(y[0] - d.home_pose[0], y[1] - d.home_pose[1]) < 1e-3 && fabs(y[2] - d.home_pose[2]) < 2e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_file_is_the_paper),
        cmocka_unit_test(test_per_leg_values),
        cmocka_unit_test(test_corpus),
        cmocka_unit_test(test_special_files),
        cmocka_unit_test(test_referenced_plant_homes_to_corner),
    };
    return cmocka_run_group_tests_name("robot_file", tests, NULL, NULL);
}
