/* gains_sampled: the Jury conditions against the sampled loop itself. For seeded random gains
 * and tick rates, the check's verdict must equal "every eigenvalue of the loop's transition
 * matrix, with the gains doubled (the margin), inside the unit circle", the spectral radius
 * measured directly (Gelfand's formula on the matrix power); and the paper's gains pass at
 * every rate from 500 Hz to 20 kHz. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "support.h"
#include "control/gains_sampled.h"

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* spectral radius of the n x n matrix A (row-major) by ||A^k||^(1/k), k = 2^30 (the constant in
 * ||A^k|| ~ C rho^k then moves the estimate by log(C) / k, far below the 1e-3 kept from 1) */
static double spectral_radius(const double *A, int n) /* n <= 5 */
{
    double P[25], Q[25], log_scale = 0;
    memcpy(P, A, sizeof(double) * (size_t)(n * n));
    for (int s = 0; s < 30; s++) { /* P <- P^2, renormalised */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v = 0;
                for (int k = 0; k < n; k++)
                    v += P[i * n + k] * P[k * n + j];
                Q[i * n + j] = v;
            }
        double norm = 0;
        for (int k = 0; k < n * n; k++)
            norm = fmax(norm, fabs(Q[k]));
        if (norm == 0)
            return 0;
        for (int k = 0; k < n * n; k++)
            P[k] = Q[k] / norm;
        log_scale = 2 * log_scale + log(norm);
    }
    return exp(log_scale / 1073741824.0);
}

/* the sampled loop's transition matrix in (e, h e', z / h), gains doubled */
static double radius_pid(double Kp, double Kd, double Ki, double h)
{
    const double a = 2 * Kp * h * h, b = 2 * Kd * h, c = 2 * Ki * h * h * h;
    const double A[9] = {1 - a / 2, 1 - b / 2, -c / 2, -a, 1 - b, -c, 1, 0, 1};
    return spectral_radius(A, 3);
}

static double radius_pd(double Kp, double Kd, double M, double h)
{
    const double a = 2 * Kp * h * h / M, b = 2 * Kd * h / M;
    const double A[4] = {1 - a / 2, 1 - b / 2, -a, 1 - b};
    return spectral_radius(A, 2);
}

static void test_jury_matches_the_loop(void **st)
{
    (void)st;
    const rrr_model_t *m = &rrr_model_paper;
    const double M =
        rr_to_double(m->r[0]) * rr_to_double(m->r[0]) * rr_to_double(m->Jm[0]); /* the paper's legs are alike */
    int n_pd = 0, n_pid = 0, agree = 0, stable = 0;
    for (int k = 0; k < 4000; k++) {
        const double hz = 500 * pow(40.0, uni()), h = 1 / hz; /* 500 Hz .. 20 kHz */
        const double Kd = pow(10, 1 + 4 * uni()), Kp = pow(10, 1 + 7 * uni()), Ki = pow(10, 6 * uni());
        rrr_pd_gains_t pd;
        rrr_pid_gains_t pid;
        for (int i = 0; i < 3; i++) {
            pd.Kp[i] = pid.Kp[i] = (real_t)Kp;
            pd.Kd[i] = pid.Kd[i] = (real_t)Kd;
            pid.Ki[i] = (real_t)Ki;
        }
        double rho = radius_pd(Kp, Kd, M, h);
        if (fabs(rho - 1) > 1e-3) { /* away from the boundary, where a float verdict is meaningful */
            const int ok = rrr_pd_check_sampled(&pd, m, (real_t)h) == RRR_OK;
            if (ok != (rho < 1))
                fail_msg("PD Kp %g Kd %g at %g Hz: check says %d, spectral radius %.6f", Kp, Kd, hz, ok, rho);
            n_pd++, agree++, stable += ok;
        }
        rho = radius_pid(Kp, Kd, Ki, h);
        if (fabs(rho - 1) > 1e-3) {
            const int ok = rrr_pid_check_sampled(&pid, (real_t)h) == RRR_OK;
            if (ok != (rho < 1))
                fail_msg("PID Kp %g Kd %g Ki %g at %g Hz: check says %d, spectral radius %.6f", Kp, Kd, Ki, hz, ok,
                         rho);
            n_pid++, agree++, stable += ok;
        }
    }
    print_message("gain sets: %d PD and %d PID off the boundary, check = spectral radius in %d, %d stable\n", n_pd,
                  n_pid, agree, stable);
    assert_true(n_pd > 2500 && n_pid > 1500);
    assert_true(stable > 1000 && stable < n_pd + n_pid - 1000); /* both verdicts were exercised */
}

static void test_paper_gains_at_every_rate(void **st)
{
    (void)st;
    const rrr_pd_gains_t pd = {{RR(950.0), RR(950.0), RR(950.0)}, {RR(120.0), RR(120.0), RR(120.0)}};
    const rrr_pid_gains_t pid = {
        {RR(2850.0), RR(2850.0), RR(2850.0)}, {RR(250.0), RR(250.0), RR(250.0)}, {RR(100.0), RR(100.0), RR(100.0)}};
    for (double hz = 500; hz <= 20000; hz *= 1.25) {
        assert_int_equal(rrr_pd_check_sampled(&pd, &rrr_model_paper, (real_t)(1 / hz)), RRR_OK);
        assert_int_equal(rrr_pid_check_sampled(&pid, (real_t)(1 / hz)), RRR_OK);
    }
    /* the PID's limit at 500 Hz: Kd h < 1 with the margin */
    rrr_pid_gains_t stiff = pid;
    stiff.Kd[1] = RR(510.0);
    assert_int_equal(rrr_pid_check_sampled(&stiff, RR(0.002)), RRR_E_GAINS_RATE);
    rrr_pd_gains_t huge = pd;
    huge.Kp[2] = RR(1e12);
    assert_int_equal(rrr_pd_check_sampled(&huge, &rrr_model_paper, RR(0.001)), RRR_E_GAINS_RATE);
}

/* The PD's damping bound (gains_sampled.h): the paper's gains are damped 2.1; a pair just below
 * the bound on one joint is refused with RRR_E_GAINS and just above it accepted. */
static void test_pd_damping_bound(void **st)
{
    (void)st;
    const rrr_model_t *m = &rrr_model_paper;
    const rrr_pd_gains_t pd = {{RR(950.0), RR(950.0), RR(950.0)}, {RR(120.0), RR(120.0), RR(120.0)}};
    assert_true(rr_to_double(rrr_pd_damping(&pd, m, 0)) > 2.0);
    assert_int_equal(rrr_pd_check_damping(&pd, m), RRR_OK);
    for (int j = 0; j < 3; j++) {
        const double M = rr_to_double(m->r[j]) * rr_to_double(m->r[j]) * rr_to_double(m->Jm[j]);
        const double kd_min = 2 * rr_to_double(RRR_PD_ZETA_MIN) * sqrt(4256.0 * M) - rr_to_double(rrr_model_ds(m, j));
        rrr_pd_gains_t g = pd;
        g.Kp[j] = RR(4256.0);
        g.Kd[j] = (real_t)(kd_min * 0.98);
        assert_int_equal(rrr_pd_check_damping(&g, m), RRR_E_GAINS);
        g.Kd[j] = (real_t)(kd_min * 1.02);
        assert_int_equal(rrr_pd_check_damping(&g, m), RRR_OK);
    }
}

/* The PD's lag bound (gains_sampled.h): rrr_pd_lag is the overshoot times w / sqrt(K^2 + w^2)
 * within 2 % at dampings from 0.25 to 1; at Kp 3000 (w = 54.8 rad/s against K = 100) the Kd
 * whose overshoot brings it to RRR_PD_LAG_MAX splits the refused from the accepted, 2 % either
 * way; that Kd is below the damping bound, which now implies the lag bound at every Kp; the
 * paper's gains are far inside. */
static void test_pd_lag_bound(void **st)
{
    (void)st;
    const rrr_model_t *m = &rrr_model_paper;
    const real_t K = RR(100.0);
    const rrr_pd_gains_t pd = {{RR(950.0), RR(950.0), RR(950.0)}, {RR(120.0), RR(120.0), RR(120.0)}};
    assert_int_equal(rrr_pd_check_bandwidth(&pd, m, K), RRR_OK);
    assert_true(rr_to_double(rrr_pd_lag(&pd, m, K, 0)) == 0.0); /* overdamped: no overshoot */
    const double M = rr_to_double(m->r[0]) * rr_to_double(m->r[0]) * rr_to_double(m->Jm[0]);
    const double ds = rr_to_double(rrr_model_ds(m, 0)), kp = 3000.0, w = sqrt(kp / M), trail = w / sqrt(1e4 + w * w);
    for (double z = 0.25; z < 1.0; z += 0.05) {
        rrr_pd_gains_t g = pd;
        g.Kp[0] = RR(3000.0);
        g.Kd[0] = rr_from_double(2 * z * sqrt(kp * M) - ds);
        const double want = exp(-M_PI * z / sqrt(1 - z * z)) * trail, got = rr_to_double(rrr_pd_lag(&g, m, K, 0));
        if (fabs(got - want) > 0.02 * want + 1e-4)
            fail_msg("zeta %.2f: lag %.5f, want %.5f", z, got, want);
    }
    const double lo = log(rr_to_double(RRR_PD_LAG_MAX) / trail), zeta = -lo / sqrt(M_PI * M_PI + lo * lo);
    const double kd = 2 * zeta * sqrt(kp * M) - ds;
    for (int j = 0; j < 3; j++) {
        rrr_pd_gains_t g = pd;
        g.Kp[j] = RR(3000.0);
        g.Kd[j] = rr_from_double(kd * 0.98);
        assert_int_equal(rrr_pd_check_bandwidth(&g, m, K), RRR_E_GAINS);
        g.Kd[j] = rr_from_double(kd * 1.02);
        assert_int_equal(rrr_pd_check_bandwidth(&g, m, K), RRR_OK);
    }
    /* the damping bound implies this one now: at RRR_PD_ZETA_MIN the overshoot alone is below
     * RRR_PD_LAG_MAX, whatever w; the check stays for a lower damping bound */
    const double zmin = rr_to_double(RRR_PD_ZETA_MIN), over = exp(-M_PI * zmin / sqrt(1 - zmin * zmin));
    assert_true(zeta < zmin && over < rr_to_double(RRR_PD_LAG_MAX));
    for (double kpw = 100; kpw < 2e5; kpw *= 1.7) {
        rrr_pd_gains_t g = pd;
        g.Kp[0] = rr_from_double(kpw);
        g.Kd[0] = rr_from_double(2 * zmin * 1.001 * sqrt(kpw * M) - ds);
        assert_int_equal(rrr_pd_check_damping(&g, m), RRR_OK);
        assert_int_equal(rrr_pd_check_bandwidth(&g, m, K), RRR_OK);
    }
    print_message("lag bound at Kp 3000: Kd from %.2f (zeta %.3f, below the damping bound's %.2f, whose overshoot "
                  "%.3f is below the lag bound %.2f)\n",
                  kd, zeta, zmin, over, rr_to_double(RRR_PD_LAG_MAX));
}

/* spectral radius of a 4 x 4 matrix by ||A^k||^(1/k), k = 2^30, as spectral_radius does */
/* The PID's joint loop with the tracked velocity (the sampled unit double integrator, the
 * sensing's tracking loop at wb, v = -Kp e - Kd w^ - Ki z), in (e, h e', th^, h w^, z / h): its
 * transition; Ki = 0 leaves z out (the PD's loop, and the integral's pole at 1). */
static double radius_pid_velocity(double Kp, double Kd, double Ki, double h, double wb)
{
    const int n = Ki > 0 ? 5 : 4;
    double A[25];
    for (int j = 0; j < n; j++) {
        double x[5] = {0, 0, 0, 0, 0};
        x[j] = 1;
        const double e = x[0], v = x[1] / h, th = x[2], w = x[3] / h, z = x[4] * h;
        const double thp = th + h * w, err = e - thp, th2 = thp + h * 2 * wb * err, w2 = w + h * wb * wb * err;
        const double u = -(Kd * w2 + Kp * e + Ki * z);
        A[0 * n + j] = e + h * v + h * h / 2 * u;
        A[1 * n + j] = h * (v + h * u);
        A[2 * n + j] = th2;
        A[3 * n + j] = h * w2;
        if (n == 5)
            A[4 * n + j] = (z + h * e) / h;
    }
    return spectral_radius(A, n);
}

/* rrr_pid_check_velocity_loop's verdict is the loop's: stable (spectral radius below 1) or not,
 * for seeded random Kp, Kd and tick rates from 500 Hz to 20 kHz, at the sensing's default 200
 * rad/s; the paper's gains pass at every rate. */
static void test_pid_velocity_loop_matches_the_loop(void **st)
{
    (void)st;
    static const double rates[] = {500, 1000, 2000, 4000, 10000, 20000};
    int n = 0, agree = 0, stable = 0, near = 0;
    for (int k = 0; k < 3000; k++) {
        const double hz = rates[k % 6], h = 1 / hz, Kp = 10 * pow(10, 2.6 * uni()), Kd = pow(10, 3.3 * uni());
        const double Ki = Kp * Kd * pow(10, -2 * uni()); /* 1 % of (17)'s Kd Kp to all of it */
        const rrr_pid_gains_t g = {{rr_from_double(Kp), rr_from_double(Kp), rr_from_double(Kp)},
                                   {rr_from_double(Ki), rr_from_double(Ki), rr_from_double(Ki)},
                                   {rr_from_double(Kd), rr_from_double(Kd), rr_from_double(Kd)}};
        const double rho = radius_pid_velocity(Kp, Kd, Ki, h, 200.0);
        if (fabs(rho - 1) < 0.1 * h) { /* on the boundary (a decay or growth below 0.1 / s): rounding decides */
            near++;
            continue;
        }
        const int ok = rrr_pid_check_velocity_loop(&g, rr_from_double(h), RR(200.0)) == RRR_OK;
        n++, agree += ok == (rho < 1), stable += rho < 1;
        if (ok != (rho < 1))
            print_message("disagree: Kp %g Ki %g Kd %g at %g Hz: radius %.6f, check %s\n", Kp, Ki, Kd, hz, rho,
                          ok ? "ok" : "refused");
    }
    print_message("PID velocity loop: %d of %d random sets agree with the loop's spectral radius (%d stable; %d on "
                  "the boundary skipped)\n",
                  agree, n, stable, near);
    assert_int_equal(agree, n);
    assert_true(stable > n / 4 && stable < n);
    const rrr_pid_gains_t paper = {
        {RR(2850.0), RR(2850.0), RR(2850.0)}, {RR(100.0), RR(100.0), RR(100.0)}, {RR(250.0), RR(250.0), RR(250.0)}};
    for (int k = 0; k < 6; k++)
        assert_int_equal(rrr_pid_check_velocity_loop(&paper, rr_from_double(1 / rates[k]), RR(200.0)), RRR_OK);
}

/* The PD's loop with the tracked velocity is the same loop on the joint's least inertia M, checked
 * with a gain margin of 2: rrr_pd_check_velocity_loop's verdict is the spectral radius's of the
 * sampled loop M e'' = -2 Kp e - 2 Kd w^ for seeded random Kp, Kd and rates; the paper's 950/120
 * passes at every rate, and so does every gain pair of the tests' and campaigns' grids (Kd up to
 * 250) at their rates (500 Hz to 2 kHz; Kd 250 is refused from 5 kHz). */
static void test_pd_velocity_loop_matches_the_loop(void **st)
{
    (void)st;
    static const double rates[] = {500, 1000, 2000, 4000, 10000, 20000};
    const rrr_model_t *m = &rrr_model_built;
    const double M = rr_to_double(rrr_model_joint_inertia_min(m, 0));
    /* r^2 Jm and link 1 about its joint: 1 + 0.13 + 2.072 (0.581 / 2)^2 for the paper's robot */
    assert_true(fabs(M - (1.0 + 0.13 + 2.072 * 0.2905 * 0.2905)) < 1e-5);
    int n = 0, agree = 0, stable = 0, near = 0;
    for (int k = 0; k < 3000; k++) {
        const double hz = rates[k % 6], h = 1 / hz, Kp = 10 * pow(10, 3.0 * uni()), Kd = pow(10, 3.3 * uni());
        const rrr_pd_gains_t g = {{rr_from_double(Kp), rr_from_double(Kp), rr_from_double(Kp)},
                                  {rr_from_double(Kd), rr_from_double(Kd), rr_from_double(Kd)}};
        const double rho = radius_pid_velocity(2 * Kp / M, 2 * Kd / M, 0.0, h, 200.0);
        if (fabs(rho - 1) < 0.1 * h) {
            near++;
            continue;
        }
        const int ok = rrr_pd_check_velocity_loop(&g, m, rr_from_double(h), RR(200.0)) == RRR_OK;
        n++, agree += ok == (rho < 1), stable += rho < 1;
        if (ok != (rho < 1))
            print_message("disagree: Kp %g Kd %g at %g Hz: radius %.6f, check %s\n", Kp, Kd, hz, rho,
                          ok ? "ok" : "refused");
    }
    print_message("PD velocity loop: %d of %d random pairs agree with the loop's spectral radius (%d stable; %d on the "
                  "boundary skipped)\n",
                  agree, n, stable, near);
    assert_int_equal(agree, n);
    assert_true(stable > n / 4 && stable < n);
    const rrr_pd_gains_t grid[] = {{{RR(950.0), RR(950.0), RR(950.0)}, {RR(120.0), RR(120.0), RR(120.0)}},
                                   {{RR(3000.0), RR(3000.0), RR(3000.0)}, {RR(250.0), RR(250.0), RR(250.0)}},
                                   {{RR(300.0), RR(300.0), RR(300.0)}, {RR(250.0), RR(250.0), RR(250.0)}}};
    for (int k = 0; k < 6; k++)
        for (unsigned q = 0; q < sizeof grid / sizeof grid[0]; q++)
            if (q == 0 || rates[k] <= 2000)
                assert_int_equal(rrr_pd_check_velocity_loop(&grid[q], m, rr_from_double(1 / rates[k]), RR(200.0)),
                                 RRR_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_jury_matches_the_loop),
        cmocka_unit_test(test_paper_gains_at_every_rate),
        cmocka_unit_test(test_pd_damping_bound),
        cmocka_unit_test(test_pd_lag_bound),
        cmocka_unit_test(test_pid_velocity_loop_matches_the_loop),
        cmocka_unit_test(test_pd_velocity_loop_matches_the_loop),
    };
    return cmocka_run_group_tests_name("gains_sampled", tests, NULL, NULL);
}
