#define _POSIX_C_SOURCE 200809L /* mkstemp, fdopen */
/* The robot description file (apps/robot_file.h): robots/paper.yaml is the paper's robot, field
 * by field, in the model and in the plant; per-leg lists reach each leg; a file carries its hash. */
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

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
    for (size_t k = 0; k < n - 1; k++)                           /* not counts_per_rev */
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
    fputs("name: legs\n"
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_file_is_the_paper),
        cmocka_unit_test(test_per_leg_values),
    };
    return cmocka_run_group_tests_name("robot_file", tests, NULL, NULL);
}
