/* plant.c - the constrained multibody model (see plant.h and DYNAMICS.md). */
#define _GNU_SOURCE /* sincos */
#include "plant.h"

#include <math.h>
#include <string.h>

#define NQ PLANT_NQ
#define NC PLANT_NC

void plant_params_paper(plant_params_t *p)
{
    memset(p, 0, sizeof *p);
    const double L = 1.2, a = 0.2;
    p->O[0][0] = 0.0;
    p->O[0][1] = 0.0;
    p->O[1][0] = L;
    p->O[1][1] = 0.0;
    p->O[2][0] = L / 2;
    p->O[2][1] = L * sqrt(3.0) / 2;
    for (int i = 0; i < 3; i++) { /* the same three legs */
        p->l1[i] = 0.581;
        p->l2[i] = 0.620;
        p->m1[i] = 2.072;
        p->J1[i] = 0.13;
        p->m2[i] = 0.750;
        p->J2[i] = 0.03;
        p->r[i] = 10.0;
        p->Jm[i] = 0.01;
        p->Km[i] = 3.0;
        p->Ke[i] = 0.1;
        p->Ra[i] = 3.0;
    }
    p->b = a / sqrt(3.0);
    p->alpha[0] = 7 * M_PI / 6;
    p->alpha[1] = -M_PI / 6;
    p->alpha[2] = M_PI / 2;
    p->m3 = 0.978;
    p->J3 = 0.007;
    p->g = 0.0;
    p->La = 0.0;
    p->friction = 0.0;
    p->motor_damping = 1;
    p->baumgarte_alpha = 20.0;
    p->baumgarte_beta = 20.0;
}

int plant_ik(const plant_params_t *p, const double x[3], double q[NQ])
{
    for (int i = 0; i < 3; i++) {
        double bx = x[0] + p->b * cos(x[2] + p->alpha[i]) - p->O[i][0];
        double by = x[1] + p->b * sin(x[2] + p->alpha[i]) - p->O[i][1];
        double d2 = bx * bx + by * by;
        double c = (d2 - p->l1[i] * p->l1[i] - p->l2[i] * p->l2[i]) / (2 * p->l1[i] * p->l2[i]);
        if (!(fabs(c) <= 1.0))
            return -1;
        double beta = -acos(c); /* sin(beta) < 0: Delta_s(-1,-1,-1) */
        /* angle of link 1 = direction to B minus the elbow's offset angle */
        double k1 = p->l1[i] + p->l2[i] * cos(beta), k2 = p->l2[i] * sin(beta);
        q[i] = atan2(by * k1 - bx * k2, bx * k1 + by * k2);
        q[3 + i] = beta;
        q[6 + i] = x[i];
    }
    return 0;
}

/* The trigonometry of one configuration, computed once per evaluation. */
typedef struct {
    double ct[3], st[3]; /* theta_i */
    double cp[3], sp[3]; /* psi_i = theta_i + beta_i */
    double ca[3], sa[3]; /* phi + alpha_i */
    double cb[3], sb[3]; /* beta_i */
} trig_t;

/* With alpha's cosines and sines given (a plant caches them), the platform's three angles
 * come from one sincos by angle addition: seven sincos per evaluation. */
static void trig_eval_cached(const double q[NQ], const double ca0[3], const double sa0[3], trig_t *t)
{
    double sphi, cphi;
    sincos(q[8], &sphi, &cphi);
    for (int i = 0; i < 3; i++) {
        sincos(q[i], &t->st[i], &t->ct[i]);
        sincos(q[3 + i], &t->sb[i], &t->cb[i]);
        t->cp[i] = t->ct[i] * t->cb[i] - t->st[i] * t->sb[i];
        t->sp[i] = t->st[i] * t->cb[i] + t->ct[i] * t->sb[i];
        t->ca[i] = cphi * ca0[i] - sphi * sa0[i];
        t->sa[i] = sphi * ca0[i] + cphi * sa0[i];
    }
}

static void alpha_trig(const plant_params_t *p, double ca0[3], double sa0[3])
{
    for (int i = 0; i < 3; i++)
        sincos(p->alpha[i], &sa0[i], &ca0[i]);
}

static void trig_eval(const plant_params_t *p, const double q[NQ], trig_t *t)
{
    double ca0[3], sa0[3];
    alpha_trig(p, ca0, sa0);
    trig_eval_cached(q, ca0, sa0, t);
}

/* phi(q) from its trigonometry. */
static void constraint_residual(const plant_params_t *p, const double q[NQ], const trig_t *t, double phi[NC])
{
    for (int i = 0; i < 3; i++) {
        phi[2 * i] = p->O[i][0] + p->l1[i] * t->ct[i] + p->l2[i] * t->cp[i] - q[6] - p->b * t->ca[i];
        phi[2 * i + 1] = p->O[i][1] + p->l1[i] * t->st[i] + p->l2[i] * t->sp[i] - q[7] - p->b * t->sa[i];
    }
}

/* Phi_q (6 x 9, row-major) and gamma = (d/dt Phi_q) qdot. */
static void constraint_jacobian(const plant_params_t *p, const trig_t *t, const double qd[NQ], double J[NC * NQ],
                                double gamma[NC])
{
    memset(J, 0, sizeof(double) * NC * NQ);
    const double w = qd[8];
    for (int i = 0; i < 3; i++) {
        const double thd = qd[i], psd = qd[i] + qd[3 + i];
        double *rx = J + (2 * i) * NQ, *ry = J + (2 * i + 1) * NQ;
        rx[i] = -p->l1[i] * t->st[i] - p->l2[i] * t->sp[i];
        ry[i] = p->l1[i] * t->ct[i] + p->l2[i] * t->cp[i];
        rx[3 + i] = -p->l2[i] * t->sp[i];
        ry[3 + i] = p->l2[i] * t->cp[i];
        rx[6] = -1.0;
        ry[7] = -1.0;
        rx[8] = p->b * t->sa[i];
        ry[8] = -p->b * t->ca[i];
        if (gamma) {
            gamma[2 * i] = -p->l1[i] * t->ct[i] * thd * thd - p->l2[i] * t->cp[i] * psd * psd + p->b * t->ca[i] * w * w;
            gamma[2 * i + 1] =
                -p->l1[i] * t->st[i] * thd * thd - p->l2[i] * t->sp[i] * psd * psd + p->b * t->sa[i] * w * w;
        }
    }
}

void plant_constraints(const plant_params_t *p, const double q[NQ], const double qd[NQ], double phi[NC],
                       double phidot[NC])
{
    trig_t t;
    trig_eval(p, q, &t);
    constraint_residual(p, q, &t, phi);
    if (phidot) {
        double J[NC * NQ];
        constraint_jacobian(p, &t, qd, J, NULL);
        for (int r = 0; r < NC; r++) {
            double s = 0;
            for (int c = 0; c < NQ; c++)
                s += J[r * NQ + c] * qd[c];
            phidot[r] = s;
        }
    }
}

/* The rotor at joint i's scale, r^2 Jm [kg m^2]: on theta_i with a rigid gear, a body of its own
 * with backlash (none on theta_i then). */
static double rotor_inertia(const plant_params_t *p, int i) { return p->r[i] * p->r[i] * p->Jm[i]; }
static int has_gear(const plant_params_t *p, int i) { return p->backlash[i] > 0; }

/* Leg i's 2x2 mass block over (theta_i, beta_i); derivation in DYNAMICS.md. */
static void leg_mass(const plant_params_t *p, int i, double cos_beta, double *mtt, double *mtb, double *mbb)
{
    const double k2 = p->m2[i] * p->l2[i] * p->l2[i] / 4 + p->J2[i]; /* link 2 about its elbow A_i */
    const double h = p->m2[i] * p->l1[i] * p->l2[i] * cos_beta;
    const double rotor = has_gear(p, i) ? 0.0 : rotor_inertia(p, i);
    *mtt = p->J1[i] + p->m1[i] * p->l1[i] * p->l1[i] / 4 + rotor + p->m2[i] * p->l1[i] * p->l1[i] + k2 + h;
    *mtb = k2 + h / 2;
    *mbb = k2;
}

void plant_mass_matrix(const plant_params_t *p, const double q[NQ], double M[NQ * NQ])
{
    memset(M, 0, sizeof(double) * NQ * NQ);
    for (int i = 0; i < 3; i++) {
        double mtt, mtb, mbb;
        leg_mass(p, i, cos(q[3 + i]), &mtt, &mtb, &mbb);
        M[i * NQ + i] = mtt;
        M[i * NQ + 3 + i] = mtb;
        M[(3 + i) * NQ + i] = mtb;
        M[(3 + i) * NQ + 3 + i] = mbb;
    }
    M[6 * NQ + 6] = p->m3;
    M[7 * NQ + 7] = p->m3;
    M[8 * NQ + 8] = p->J3;
}

/* Cholesky solve of the SPD n x n system S x = b (in place). Returns 0 or -1. */
static int chol_solve(double *S, int n, double *b)
{
    for (int j = 0; j < n; j++) {
        double d = S[j * n + j];
        for (int k = 0; k < j; k++)
            d -= S[j * n + k] * S[j * n + k];
        if (!(d > 1e-300))
            return -1;
        d = sqrt(d);
        S[j * n + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = S[i * n + j];
            for (int k = 0; k < j; k++)
                s -= S[i * n + k] * S[j * n + k];
            S[i * n + j] = s / d;
        }
    }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++)
            b[i] -= S[i * n + k] * b[k];
        b[i] /= S[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++)
            b[i] -= S[k * n + i] * b[k];
        b[i] /= S[i * n + i];
    }
    return 0;
}

/* Velocity terms c(q, qdot) = Mdot qdot - 1/2 d(qdot^T M qdot)/dq (DYNAMICS.md). */
static void velocity_terms(const plant_params_t *p, const trig_t *t, const double qd[NQ], double c[NQ])
{
    memset(c, 0, sizeof(double) * NQ);
    for (int i = 0; i < 3; i++) {
        const double h = p->m2[i] * p->l1[i] * p->l2[i] * t->sb[i];
        const double td = qd[i], bd = qd[3 + i];
        c[i] = -h * (td * bd + bd * bd / 2);
        c[3 + i] = h * td * td / 2;
    }
}

void plant_stop_gains(const plant_params_t *p, int i, double *k, double *c)
{
    const double J = p->r[i] * p->r[i] * p->Jm[i] + p->J1[i] + p->m1[i] * p->l1[i] * p->l1[i] / 4;
    *k = J * PLANT_STOP_W * PLANT_STOP_W;
    *c = 2 * PLANT_STOP_ZETA * J * PLANT_STOP_W;
}

/* The link's least inertia on theta_i, alone: J1 + m1 (l1/2)^2 [kg m^2]. */
static double link_inertia(const plant_params_t *p, int i) { return p->J1[i] + p->m1[i] * p->l1[i] * p->l1[i] / 4; }

void plant_gear_gains(const plant_params_t *p, int i, double *k, double *c)
{
    const double Jr = rotor_inertia(p, i), Jl = link_inertia(p, i), mu = Jr * Jl / (Jr + Jl);
    *k = mu * PLANT_STOP_W * PLANT_STOP_W;
    *c = 2 * PLANT_STOP_ZETA * mu * PLANT_STOP_W;
}

double plant_coulomb_width(const plant_params_t *p, int i)
{
    if (!(p->coulomb[i] > 0))
        return 0;
    const double J = link_inertia(p, i) + (has_gear(p, i) ? 0.0 : rotor_inertia(p, i));
    return p->coulomb[i] / (J * PLANT_COULOMB_RATE);
}

/* Joint i's gear past its play: how far the rotor presses past half the play (pen >= 0, 0 inside
 * it) and the torque on the joint (the rotor takes its opposite), for d = theta_m - theta_i and
 * its rate dd. Pushing only, the damping grown in over PLANT_STOP_SKIN, as a stop's contact. */
static double gear_contact(const plant_params_t *p, int i, double d, double dd, double *pen, double *dpen)
{
    const double a = p->backlash[i] / 2;
    double sign;
    *pen = *dpen = 0;
    if (d > a)
        sign = 1, *pen = d - a, *dpen = dd;
    else if (d < -a)
        sign = -1, *pen = -a - d, *dpen = -dd;
    else
        return 0;
    double k, c;
    plant_gear_gains(p, i, &k, &c);
    const double push = k * *pen + c * fmin(1.0, *pen / PLANT_STOP_SKIN) * *dpen;
    return push > 0 ? sign * push : 0;
}

/* Joint i's end-stop contact: how far it presses past a stop (delta >= 0, 0 when clear) and the
 * torque on theta_i. The contact pushes only: k delta + c delta_dot, never below 0 (a joint that
 * leaves fast is not held back). */
static double stop_contact(const plant_params_t *p, int i, double th, double td, double *delta, double *ddelta)
{
    *delta = *ddelta = 0;
    if (!p->stops)
        return 0;
    double sign;
    if (th > p->stop[i][1])
        sign = -1, *delta = th - p->stop[i][1], *ddelta = td;
    else if (th < p->stop[i][0])
        sign = 1, *delta = p->stop[i][0] - th, *ddelta = -td;
    else
        return 0;
    double k, c;
    plant_stop_gains(p, i, &k, &c);
    /* the damping grows in over the first PLANT_STOP_SKIN of depth, so that the force is
     * continuous at the touch (a step there would cost RK4 its order) */
    const double push = k * *delta + c * fmin(1.0, *delta / PLANT_STOP_SKIN) * *ddelta;
    return push > 0 ? sign * push : 0;
}

/* Generalised forces other than the constraints': motors, friction, gravity, end stops, the
 * gears. Also the input and dissipated power, the current derivatives, and for a leg with
 * backlash its rotor's (xm: theta_m (3), omega_m (3); dxm their rates). */
static void applied_forces(const plant_params_t *p, const trig_t *t, const double q[NQ], const double qd[NQ],
                           const double u[3], const double cur[3], const int open[3], const double xm[6], double F[NQ],
                           double *p_in, double *p_diss, double dcur[3], double dxm[6])
{
    memset(F, 0, sizeof(double) * NQ);
    double pin = 0, pdiss = 0;
    for (int i = 0; i < 3; i++) {
        const double td = qd[i];
        const int gear = has_gear(p, i);
        const double w = gear ? xm[3 + i] : td; /* the rotor's speed at the joint's scale */
        double drive = 0, damp = 0;
        dcur[i] = 0;
        if (!open || !open[i]) {
            if (p->La > 0) {
                drive = p->r[i] * p->Km[i] * cur[i];
                dcur[i] = (u[i] - p->Ra[i] * cur[i] - (p->motor_damping ? p->Ke[i] * p->r[i] * w : 0)) / p->La;
            } else {
                drive = p->r[i] * p->Km[i] / p->Ra[i] * u[i];
                if (p->motor_damping)
                    damp = p->r[i] * p->r[i] * p->Km[i] * p->Ke[i] / p->Ra[i] * w;
            }
        }
        if (gear) { /* the motor drives its rotor; the rotor the joint, through the play */
            double pen, dpen, k, c;
            const double tau = gear_contact(p, i, xm[i] - q[i], w - td, &pen, &dpen);
            plant_gear_gains(p, i, &k, &c);
            dxm[i] = w;
            dxm[3 + i] = (drive - damp - tau) / rotor_inertia(p, i);
            F[i] += tau;
            pdiss += (fabs(tau) - k * pen) * dpen; /* the spring's power to its energy, the rest lost */
        } else {
            F[i] += drive - damp;
            if (xm)
                dxm[i] = dxm[3 + i] = 0;
        }
        pin += drive * w;
        pdiss += damp * w;
        double delta, ddelta;
        const double tau_stop = stop_contact(p, i, q[i], td, &delta, &ddelta);
        if (delta > 0) { /* the spring's power goes to its energy (plant_energy), the rest is lost */
            double k, c;
            plant_stop_gains(p, i, &k, &c);
            F[i] += tau_stop;
            pdiss += (fabs(tau_stop) - k * delta) * ddelta;
        }
        if (p->friction > 0) {
            /* viscous friction at O_i (theta_i), A_i (beta_i) and B_i (phi - psi_i) */
            const double wb = qd[8] - qd[i] - qd[3 + i];
            F[i] += -p->friction * td + p->friction * wb;
            F[3 + i] += -p->friction * qd[3 + i] + p->friction * wb;
            F[8] += -p->friction * wb;
            pdiss += p->friction * (td * td + qd[3 + i] * qd[3 + i] + wb * wb);
        }
        if (p->coulomb[i] > 0) { /* against theta_i's velocity, smoothed near rest */
            const double tau_f = p->coulomb[i] * tanh(td / plant_coulomb_width(p, i));
            F[i] -= tau_f;
            pdiss += tau_f * td;
        }
        if (p->g != 0) {
            F[i] -= p->g *
                    (p->m1[i] * p->l1[i] / 2 * t->ct[i] + p->m2[i] * (p->l1[i] * t->ct[i] + p->l2[i] / 2 * t->cp[i]));
            F[3 + i] -= p->g * p->m2[i] * p->l2[i] / 2 * t->cp[i];
        }
    }
    F[7] -= p->g * p->m3;
    *p_in = pin;
    *p_diss = pdiss;
}

static int accel_full(const plant_params_t *p, const double ca0[3], const double sa0[3], const double q[NQ],
                      const double qd[NQ], const double u[3], const double cur[3], const int open[3],
                      const double xm[6], double qdd[NQ], double lambda[NC], double *p_in, double *p_diss,
                      double dcur[3], double dxm[6])
{
    double J[NC * NQ], gamma[NC], F[NQ], c[NQ], phi[NC];
    trig_t t;
    trig_eval_cached(q, ca0, sa0, &t);
    constraint_jacobian(p, &t, qd, J, gamma);
    applied_forces(p, &t, q, qd, u, cur, open, xm, F, p_in, p_diss, dcur, dxm);
    velocity_terms(p, &t, qd, c);
    for (int k = 0; k < NQ; k++)
        F[k] -= c[k];
    constraint_residual(p, q, &t, phi);

    /* M qdd = F + J^T lambda, J qdd = rho (Baumgarte: phi'' + 2 a phi' + b^2 phi = 0).
     * M is block diagonal: each leg's 2x2 block over (theta_i, beta_i), then diag(m3, m3, J3);
     * row r of J (leg r/2) is zero but for its leg's two columns and the platform's three. */
    double inv[3][3]; /* each leg's inverse block: [i][0] = (tt), [i][1] = (tb), [i][2] = (bb) */
    for (int i = 0; i < 3; i++) {
        double mtt, mtb, mbb;
        leg_mass(p, i, t.cb[i], &mtt, &mtb, &mbb);
        const double det = mtt * mbb - mtb * mtb;
        inv[i][0] = mbb / det;
        inv[i][1] = -mtb / det;
        inv[i][2] = mtt / det;
    }
    const double ip[3] = {1 / p->m3, 1 / p->m3, 1 / p->J3};
    double a0[NQ], W[NC][5], S[NC * NC], rhs[NC];
    for (int i = 0; i < 3; i++) {
        a0[i] = inv[i][0] * F[i] + inv[i][1] * F[3 + i];
        a0[3 + i] = inv[i][1] * F[i] + inv[i][2] * F[3 + i];
        a0[6 + i] = ip[i] * F[6 + i];
    }
    /* W = M^-1 J^T, column r kept as its 5 non-zeros: leg rows (theta, beta), platform rows */
    for (int r = 0; r < NC; r++) {
        const int i = r / 2;
        const double *jr = J + r * NQ;
        W[r][0] = inv[i][0] * jr[i] + inv[i][1] * jr[3 + i];
        W[r][1] = inv[i][1] * jr[i] + inv[i][2] * jr[3 + i];
        for (int k = 0; k < 3; k++)
            W[r][2 + k] = ip[k] * jr[6 + k];
    }
    for (int r = 0; r < NC; r++) {
        const int i = r / 2;
        const double *jr = J + r * NQ;
        const double jqd = jr[i] * qd[i] + jr[3 + i] * qd[3 + i] + jr[6] * qd[6] + jr[7] * qd[7] + jr[8] * qd[8];
        const double ja0 = jr[i] * a0[i] + jr[3 + i] * a0[3 + i] + jr[6] * a0[6] + jr[7] * a0[7] + jr[8] * a0[8];
        rhs[r] = -gamma[r] - 2 * p->baumgarte_alpha * jqd - p->baumgarte_beta * p->baumgarte_beta * phi[r] - ja0;
        for (int c2 = 0; c2 <= r; c2++) { /* S = J W (symmetric): the platform part, the leg part on the same leg */
            double v = jr[6] * W[c2][2] + jr[7] * W[c2][3] + jr[8] * W[c2][4];
            if (c2 / 2 == i)
                v += jr[i] * W[c2][0] + jr[3 + i] * W[c2][1];
            S[r * NC + c2] = S[c2 * NC + r] = v;
        }
    }
    if (chol_solve(S, NC, rhs))
        return -1;
    for (int k = 0; k < NQ; k++)
        qdd[k] = a0[k];
    for (int r = 0; r < NC; r++) {
        const int i = r / 2;
        qdd[i] += W[r][0] * rhs[r];
        qdd[3 + i] += W[r][1] * rhs[r];
        for (int k = 0; k < 3; k++)
            qdd[6 + k] += W[r][2 + k] * rhs[r];
    }
    if (lambda)
        memcpy(lambda, rhs, sizeof(double) * NC);
    return 0;
}

int plant_accel(const plant_params_t *p, const double q[NQ], const double qd[NQ], const double u[3],
                const double cur[3], const int open[3], double qdd[NQ], double lambda[NC])
{
    double pin, pdiss, dcur[3], ca0[3], sa0[3], xm[6], dxm[6];
    const double zero[3] = {0, 0, 0};
    for (int i = 0; i < 3; i++) /* a rotor with backlash in the middle of its play */
        xm[i] = q[i], xm[3 + i] = qd[i];
    alpha_trig(p, ca0, sa0);
    return accel_full(p, ca0, sa0, q, qd, u, cur ? cur : zero, open, xm, qdd, lambda, &pin, &pdiss, dcur, dxm);
}

static int deriv(const plant_t *pl, const double x[PLANT_NX], double dx[PLANT_NX])
{
    double pin, pdiss;
    memcpy(dx, x + NQ, sizeof(double) * NQ);
    if (accel_full(&pl->p, pl->alpha_c, pl->alpha_s, x, x + NQ, pl->u, x + 2 * NQ, pl->motor_open, x + PLANT_XM,
                   dx + NQ, NULL, &pin, &pdiss, dx + 2 * NQ, dx + PLANT_XM))
        return -1;
    dx[2 * NQ + 3] = pin;
    dx[2 * NQ + 4] = pdiss;
    return 0;
}

int plant_step(plant_t *pl, double h)
{
    double k1[PLANT_NX], k2[PLANT_NX], k3[PLANT_NX], k4[PLANT_NX], xt[PLANT_NX];
    if (deriv(pl, pl->x, k1))
        return -1;
    for (int k = 0; k < PLANT_NX; k++)
        xt[k] = pl->x[k] + h / 2 * k1[k];
    if (deriv(pl, xt, k2))
        return -1;
    for (int k = 0; k < PLANT_NX; k++)
        xt[k] = pl->x[k] + h / 2 * k2[k];
    if (deriv(pl, xt, k3))
        return -1;
    for (int k = 0; k < PLANT_NX; k++)
        xt[k] = pl->x[k] + h * k3[k];
    if (deriv(pl, xt, k4))
        return -1;
    for (int k = 0; k < PLANT_NX; k++) {
        pl->x[k] += h / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
        if (!isfinite(pl->x[k]))
            return -1;
    }
    pl->t += h;
    return 0;
}

/* Dense Gaussian elimination with partial pivoting (n <= 6), for set-up only. */
static int gauss_solve(double *A, int n, double *b)
{
    for (int k = 0; k < n; k++) {
        int piv = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[piv * n + k]))
                piv = i;
        if (fabs(A[piv * n + k]) < 1e-14)
            return -1;
        if (piv != k) {
            for (int j = 0; j < n; j++) {
                double t = A[k * n + j];
                A[k * n + j] = A[piv * n + j];
                A[piv * n + j] = t;
            }
            double t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        for (int i = k + 1; i < n; i++) {
            double l = A[i * n + k] / A[k * n + k];
            for (int j = k; j < n; j++)
                A[i * n + j] -= l * A[k * n + j];
            b[i] -= l * b[k];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int j = i + 1; j < n; j++)
            b[i] -= A[i * n + j] * b[j];
        b[i] /= A[i * n + i];
    }
    return 0;
}

/* Newton on the pose from x (in place): theta(x) = target, 0 when it converged. */
static int fk_newton(const plant_params_t *p, const double theta[3], double x[3], double q[NQ])
{
    for (int it = 0; it < 40; it++) {
        if (plant_ik(p, x, q))
            return -1;
        double r[3], worst = 0;
        for (int i = 0; i < 3; i++) {
            r[i] = remainder(q[i] - theta[i], 2 * M_PI);
            worst = fmax(worst, fabs(r[i]));
        }
        if (worst < 1e-12)
            return 0;
        double J[9], qe[NQ];
        const double e = 1e-7;
        for (int k = 0; k < 3; k++) {
            double xe[3] = {x[0], x[1], x[2]};
            xe[k] += e;
            if (plant_ik(p, xe, qe))
                return -1;
            for (int i = 0; i < 3; i++)
                J[3 * i + k] = remainder(qe[i] - q[i], 2 * M_PI) / e;
        }
        double b[3] = {-r[0], -r[1], -r[2]};
        if (gauss_solve(J, 3, b))
            return -1;
        double step = fmax(fabs(b[0]), fmax(fabs(b[1]), fabs(b[2])));
        const double s = step > 0.05 ? 0.05 / step : 1; /* damped far from the solution */
        for (int k = 0; k < 3; k++)
            x[k] += s * b[k];
    }
    return -1;
}

int plant_fk(const plant_params_t *p, const double theta[3], double x[3], double q[NQ])
{
    const double cx = (p->O[0][0] + p->O[1][0] + p->O[2][0]) / 3, cy = (p->O[0][1] + p->O[1][1] + p->O[2][1]) / 3;
    double span = 0;
    for (int i = 0; i < 3; i++)
        span = fmax(span, hypot(p->O[i][0] - cx, p->O[i][1] - cy));
    /* the joints may close the chain at several poses: the one of least |phi| (the pose a robot
     * is usually in; rrr-sim reports the start it took) */
    int found = 0;
    double qbest[NQ];
    for (int ring = 0; ring <= 6; ring++)
        for (int k = 0; k < (ring ? 12 : 1); k++)
            for (int ph = -3; ph <= 3; ph++) {
                const double a = 2 * M_PI * k / 12, rad = span * ring / 12;
                double g[3] = {cx + rad * cos(a), cy + rad * sin(a), 0.15 * ph}, qg[NQ];
                if (fk_newton(p, theta, g, qg) == 0 && (!found || fabs(g[2]) < fabs(x[2]) - 1e-9)) {
                    memcpy(x, g, sizeof g);
                    memcpy(qbest, qg, sizeof qbest);
                    found = 1;
                }
            }
    if (!found)
        return -1;
    memcpy(q, qbest, sizeof qbest);
    for (int i = 0; i < 3; i++)
        q[i] = theta[i]; /* the joints as given (the wrap plant_ik chose aside) */
    return 0;
}

int plant_consistent_velocity(const plant_params_t *p, const double q[NQ], const double thetadot[3], double qd[NQ])
{
    double J[NC * NQ], Py[NC * NC], rhs[NC];
    double zero[NQ] = {0};
    trig_t t;
    trig_eval(p, q, &t);
    constraint_jacobian(p, &t, zero, J, NULL);
    for (int r = 0; r < NC; r++) {
        rhs[r] = 0;
        for (int c = 0; c < 3; c++)
            rhs[r] -= J[r * NQ + c] * thetadot[c];
        for (int c = 0; c < NC; c++)
            Py[r * NC + c] = J[r * NQ + 3 + c];
    }
    if (gauss_solve(Py, NC, rhs))
        return -1;
    for (int c = 0; c < 3; c++)
        qd[c] = thetadot[c];
    for (int c = 0; c < NC; c++)
        qd[3 + c] = rhs[c];
    return 0;
}

int plant_init(plant_t *pl, const plant_params_t *p, const double q[NQ], const double qd[NQ])
{
    if (!(p->b > 0 && p->m3 > 0 && p->J3 > 0 && p->La >= 0 && p->friction >= 0))
        return -1;
    for (int i = 0; i < 3; i++)
        if (!(p->l1[i] > 0 && p->l2[i] > 0 && p->Ra[i] > 0 && p->r[i] > 0) || !(p->coulomb[i] >= 0) ||
            !(p->coulomb[i] < INFINITY) || !(p->backlash[i] >= 0) || !(p->backlash[i] <= 1.0) ||
            (p->backlash[i] > 0 && !(p->Jm[i] > 0)))
            return -1;
    memset(pl, 0, sizeof *pl);
    pl->p = *p;
    alpha_trig(p, pl->alpha_c, pl->alpha_s);
    memcpy(pl->x, q, sizeof(double) * NQ);
    memcpy(pl->x + NQ, qd, sizeof(double) * NQ);
    for (int i = 0; i < 3; i++)
        if (has_gear(p, i)) { /* the rotor in the middle of its play, moving with the joint */
            pl->x[PLANT_XM + i] = q[i];
            pl->x[PLANT_XM + 3 + i] = qd[i];
        }
    return 0;
}

double plant_energy(const plant_params_t *p, const double q[NQ], const double qd[NQ])
{
    double M[NQ * NQ];
    plant_mass_matrix(p, q, M);
    double T = 0;
    for (int i = 0; i < NQ; i++)
        for (int j = 0; j < NQ; j++)
            T += 0.5 * qd[i] * M[i * NQ + j] * qd[j];
    double V = 0;
    if (p->g != 0) {
        for (int i = 0; i < 3; i++) {
            const double ps = q[i] + q[3 + i];
            V += p->m1[i] * (p->O[i][1] + p->l1[i] / 2 * sin(q[i])) +
                 p->m2[i] * (p->O[i][1] + p->l1[i] * sin(q[i]) + p->l2[i] / 2 * sin(ps));
        }
        V = p->g * (V + p->m3 * q[7]);
    }
    for (int i = 0; i < 3; i++) {
        double delta, ddelta, k, c;
        stop_contact(p, i, q[i], 0, &delta, &ddelta);
        plant_stop_gains(p, i, &k, &c);
        V += 0.5 * k * delta * delta;
    }
    return T + V;
}

double plant_energy_bodies(const plant_params_t *p, const double q[NQ], const double qd[NQ])
{
    double T = 0;
    for (int i = 0; i < 3; i++) {
        const double th = q[i], ps = q[i] + q[3 + i];
        const double w1 = qd[i], w2 = qd[i] + qd[3 + i];
        /* link 1: centre at O + (l1/2) e(theta) */
        const double v1x = -p->l1[i] / 2 * sin(th) * w1, v1y = p->l1[i] / 2 * cos(th) * w1;
        /* link 2: centre at O + l1 e(theta) + (l2/2) e(psi) */
        const double v2x = -p->l1[i] * sin(th) * w1 - p->l2[i] / 2 * sin(ps) * w2;
        const double v2y = p->l1[i] * cos(th) * w1 + p->l2[i] / 2 * cos(ps) * w2;
        T += 0.5 * (p->m1[i] * (v1x * v1x + v1y * v1y) + p->J1[i] * w1 * w1);
        T += 0.5 * (p->m2[i] * (v2x * v2x + v2y * v2y) + p->J2[i] * w2 * w2);
        if (!has_gear(p, i)) /* the rotor spins r times the joint (with backlash: plant_energy_total) */
            T += 0.5 * p->Jm[i] * (p->r[i] * w1) * (p->r[i] * w1);
    }
    T += 0.5 * (p->m3 * (qd[6] * qd[6] + qd[7] * qd[7]) + p->J3 * qd[8] * qd[8]);
    return T;
}

double plant_energy_total(const plant_t *pl)
{
    const plant_params_t *p = &pl->p;
    double E = plant_energy(p, plant_q(pl), plant_qdot(pl));
    for (int i = 0; i < 3; i++) {
        if (!has_gear(p, i))
            continue;
        const double w = pl->x[PLANT_XM + 3 + i];
        double pen, dpen, k, c;
        gear_contact(p, i, pl->x[PLANT_XM + i] - pl->x[i], 0, &pen, &dpen);
        plant_gear_gains(p, i, &k, &c);
        E += 0.5 * rotor_inertia(p, i) * w * w + 0.5 * k * pen * pen;
    }
    return E;
}
