/* gains_words.c - the words of a gain refusal: which check, which joint, what would pass. */
#include "gains_words.h"

#include "control/gains_sampled.h"

#include <math.h>
#include <stdio.h>

/* Joint j of one law, its Kd searched: every check of the law for that joint at a Kd. */
typedef struct {
    int pid; /* 0: the PD on the model, 1: the computed-torque PID */
    rrr_pd_gains_t pd;
    rrr_pid_gains_t pi;
    const rrr_model_t *m;
    real_t h, wb, kmin;
    int j;
} kd_probe_t;

static void probe_init(kd_probe_t *p, const rrr_config_t *cfg, const rrr_model_t *m, int j)
{
    p->pid = cfg->law == RRR_LAW_PID;
    p->pd = cfg->pd;
    p->pi = cfg->pid;
    p->m = m;
    p->h = rr_div(RR(1.0), cfg->tick_hz);
    p->wb = cfg->sense.bandwidth;
    p->kmin = rrr_est_kmin(cfg->est.K);
    p->j = j;
}

static int kd_passes(const kd_probe_t *p, double kd)
{
    if (p->pid) { /* the PID's checks are the model's own: the joint alone, in every row */
        rrr_pid_gains_t t = p->pi;
        for (int i = 0; i < 3; i++)
            t.Kp[i] = p->pi.Kp[p->j], t.Ki[i] = p->pi.Ki[p->j], t.Kd[i] = rr_from_double(kd);
        return rrr_pid_check(&t) == RRR_OK && rrr_pid_check_sampled(&t, p->h) == RRR_OK &&
               rrr_pid_check_velocity_loop(&t, p->h, p->wb) == RRR_OK;
    }
    rrr_pd_gains_t t = p->pd;
    t.Kd[p->j] = rr_from_double(kd);
    return rrr_pd_check_joint(&t, p->m, p->h, p->wb, p->kmin, p->j) == RRR_OK;
}

/* v rounded to three significant digits, up (dir > 0) or down, moved inward until the joint
 * passes there (an edge stated is one that passes); -1 when none near does */
static double kd_edge(const kd_probe_t *p, double v, int dir)
{
    const double step = pow(10.0, floor(log10(v)) - 2);
    double r = dir > 0 ? ceil(v / step) * step : floor(v / step) * step;
    for (int n = 0; n<20; n++, r += dir> 0 ? step : -step)
        if (kd_passes(p, r))
            return r;
    return -1;
}

/* The edge between a Kd that fails (bad) and one that passes (good), by bisection: the passing
 * side's end. */
static double kd_edge_between(const kd_probe_t *p, double bad, double good)
{
    for (int n = 0; n < 40; n++) {
        const double mid = 0.5 * (bad + good);
        if (kd_passes(p, mid))
            good = mid;
        else
            bad = mid;
    }
    return good;
}

/* The Kd that pass at the joint's Kp, scanned on a log grid from 0.01 to 10^5 with each edge
 * refined: lo, hi (hi -1 when the grid's end passes); 0 when none does. */
static int kd_range(const kd_probe_t *p, double *lo, double *hi)
{
    double prev = 0;
    int was = 0;
    *lo = *hi = -1;
    for (int k = 0; k <= 140; k++) {
        const double kd = 0.01 * pow(10.0, k / 20.0);
        const int ok = kd_passes(p, kd);
        if (ok && !was && *lo < 0)
            *lo = k > 0 ? kd_edge_between(p, prev, kd) : kd; /* the lower edge */
        if (!ok && was && *hi < 0)
            *hi = kd_edge_between(p, kd, prev); /* and the upper */
        was = ok, prev = kd;
    }
    if (*lo < 0)
        return 0;
    *lo = kd_edge(p, *lo, 1);
    if (*hi > 0)
        *hi = kd_edge(p, *hi, -1);
    return *lo > 0;
}

/* "here Kd >= ..." or "from ... to ...", or "no Kd passes": what passes at joint j's Kp */
static void kd_needed(const kd_probe_t *p, double kp, char *need, size_t len)
{
    double lo, hi;
    if (!kd_range(p, &lo, &hi))
        snprintf(need, len, "no Kd passes at Kp %g: lower Kp", kp);
    else if (hi < 0)
        snprintf(need, len, "here Kd >= %.3g at Kp %g", lo, kp);
    else
        snprintf(need, len, "here Kd from %.3g to %.4g at Kp %g", lo, hi, kp);
}

int gains_words_pd(const rrr_pd_gains_t *g, const rrr_model_t *m, const rrr_config_t *cfg, char *why, size_t len)
{
    if (rrr_pd_check(g) != RRR_OK)
        return 0; /* Kp, Kd > 0 come first: that refusal says it */
    const real_t kmin = rrr_est_kmin(cfg->est.K);
    for (int j = 0; j < 3; j++) {
        const double z = rr_to_double(rrr_pd_damping(g, m, j)), zmin = rr_to_double(RRR_PD_ZETA_MIN);
        const double lag = rr_to_double(rrr_pd_lag(g, m, kmin, j)), lmax = rr_to_double(RRR_PD_LAG_MAX);
        if (z >= zmin && lag <= lmax)
            continue;
        kd_probe_t p;
        rrr_config_t c = *cfg;
        c.law = RRR_LAW_PD;
        c.pd = *g;
        probe_init(&p, &c, m, j);
        char need[96];
        kd_needed(&p, rr_to_double(g->Kp[j]), need, sizeof need);
        const double M = rr_to_double(m->r[j]) * rr_to_double(m->r[j]) * rr_to_double(m->Jm[j]);
        if (z < zmin)
            snprintf(why, len,
                     "PD joint %d is damped %.3f, below %.2f: (Kd + D_s) / (2 sqrt(Kp r^2 Jm)) must be at least %.2f "
                     "(%s)",
                     j + 1, z, zmin, zmin, need);
        else
            snprintf(
                why, len,
                "PD joint %d rings faster than the estimate follows: overshoot x w / sqrt(K^2 + w^2) = %.3f, above "
                "%.2f (w = sqrt(Kp / (r^2 Jm)) = %.1f rad/s, the estimator's K %g 1/s; %s)",
                j + 1, lag, lmax, sqrt(rr_to_double(g->Kp[j]) / M), rr_to_double(kmin), need);
        return 1;
    }
    return 0;
}

/* The velocity loop's words for law pid (0 PD, 1 PID) under cfg: the first joint that fails. */
static int velocity_words(const rrr_config_t *cfg, const rrr_model_t *m, char *why, size_t len)
{
    const int pid = cfg->law == RRR_LAW_PID;
    const real_t h = rr_div(RR(1.0), cfg->tick_hz), wb = cfg->sense.bandwidth;
    if (pid ? (rrr_pid_check(&cfg->pid) != RRR_OK || rrr_pid_check_sampled(&cfg->pid, h) != RRR_OK)
            : (rrr_pd_check(&cfg->pd) != RRR_OK || rrr_pd_check_sampled(&cfg->pd, m, h) != RRR_OK))
        return 0; /* their own refusals come first */
    for (int j = 0; j < 3; j++) {
        rrr_pid_gains_t onep = cfg->pid;
        for (int i = 0; i < 3; i++) /* the PID's joint j alone, in every row */
            onep.Kp[i] = cfg->pid.Kp[j], onep.Kd[i] = cfg->pid.Kd[j];
        /* the sampled loop passed: a PD joint refused with that code fails its velocity loop */
        const int fails = pid ? rrr_pid_check_velocity_loop(&onep, h, wb) != RRR_OK
                              : rrr_pd_check_joint(&cfg->pd, m, h, wb, rrr_est_kmin(cfg->est.K), j) == RRR_E_GAINS_RATE;
        if (!fails)
            continue;
        kd_probe_t p;
        probe_init(&p, cfg, m, j);
        const double kp = rr_to_double(pid ? cfg->pid.Kp[j] : cfg->pd.Kp[j]);
        const double kd = rr_to_double(pid ? cfg->pid.Kd[j] : cfg->pd.Kd[j]);
        double lo, hi;
        const char *law = pid ? "PID" : "PD";
        /* the PD's check asks for a gain margin of 2 (gains_sampled.h), the PID's for stability */
        const char *margin = pid ? "" : " with a gain margin of 2 (at twice Kp and Kd)";
        if (!kd_range(&p, &lo, &hi))
            snprintf(why, len,
                     "%s joint %d with the velocity it is given (the sensing's tracking loop, %g rad/s) is "
                     "unstable at this tick%s for every Kd at Kp %g: lower Kp",
                     law, j + 1, rr_to_double(wb), margin, kp);
        else
            snprintf(why, len,
                     "%s joint %d with the velocity it is given (the sensing's tracking loop, %g rad/s) is "
                     "unstable at this tick%s: Kd %g, stable from %.3g to %.4g at Kp %g",
                     law, j + 1, rr_to_double(wb), margin, kd, lo, hi > 0 ? hi : 1e5, kp);
        return 1;
    }
    return 0;
}

int gains_words_pd_velocity(const rrr_pd_gains_t *g, const rrr_model_t *m, const rrr_config_t *cfg, char *why,
                            size_t len)
{
    rrr_config_t c = *cfg;
    c.law = RRR_LAW_PD;
    c.pd = *g;
    return velocity_words(&c, m, why, len);
}

int gains_words_pid(const rrr_pid_gains_t *g, const rrr_config_t *cfg, char *why, size_t len)
{
    rrr_config_t c = *cfg;
    c.law = RRR_LAW_PID;
    c.pid = *g;
    return velocity_words(&c, NULL, why, len);
}

int gains_words_config(const rrr_config_t *cfg, const rrr_model_t *m, rrr_err_t e, char *why, size_t len)
{
    for (int i = 0; i < RRR_NLEG && e == RRR_E_CONFIG; i++) { /* a wiring sign neither +1 nor -1 */
        const int ms = cfg->wiring.motor_sign[i], es = cfg->wiring.encoder_sign[i];
        if ((ms != 1 && ms != -1) || (es != 1 && es != -1)) {
            snprintf(why, len, "wiring: joint %d's %s is %d: each motor's and encoder's sign must be 1 or -1", i + 1,
                     ms != 1 && ms != -1 ? "motor_sign" : "encoder_sign", ms != 1 && ms != -1 ? ms : es);
            return 1;
        }
    }
    const real_t h = rr_div(RR(1.0), cfg->tick_hz);
    if (e == RRR_E_GAINS && rrr_est_check_rate(&cfg->est, h) != RRR_OK) {
        int k = 0; /* the first gain whose K h is not below 2 */
        while (k < RRR_NY - 1 && rr_mul(cfg->est.K[k], h) < RR(2.0))
            k++;
        snprintf(why, len,
                 "estimator K[%d] = %g /s at %g Hz is K h = %g: the discretisation of (23) needs K h < 2 "
                 "(K below %g /s at this tick)",
                 k + 1, rr_to_double(cfg->est.K[k]), rr_to_double(cfg->tick_hz),
                 rr_to_double(cfg->est.K[k]) / rr_to_double(cfg->tick_hz), 2.0 * rr_to_double(cfg->tick_hz));
        return 1;
    }
    if (cfg->law == RRR_LAW_PD)
        return (e == RRR_E_GAINS && gains_words_pd(&cfg->pd, m, cfg, why, len)) ||
               (e == RRR_E_GAINS_RATE && velocity_words(cfg, m, why, len));
    return e == RRR_E_GAINS_RATE && velocity_words(cfg, m, why, len);
}

int gains_words_command(const rrr_cmd_t *c, const rrr_model_t *m, const rrr_config_t *cfg, rrr_err_t e, char *reason,
                        size_t len)
{
    if ((e != RRR_E_GAINS && e != RRR_E_GAINS_RATE) || c->type != RRR_CMD_GAINS ||
        (c->law != RRR_LAW_PD && c->law != RRR_LAW_PID))
        return 0;
    char why[300];
    rrr_config_t d;
    rrr_config_default(&d); /* a board's K, tick and sensing unless the caller knows its own */
    if (!cfg)
        cfg = &d;
    if (e == RRR_E_GAINS_RATE) {
        if (!(c->law == RRR_LAW_PID ? gains_words_pid(&c->pid, cfg, why, sizeof why)
                                    : m && gains_words_pd_velocity(&c->pd, m, cfg, why, sizeof why)))
            return 0;
        snprintf(reason, len, "gains unstable at this tick: %s", why); /* not only too high: too low too */
        return 1;
    }
    if (c->law == RRR_LAW_PID) {
        snprintf(reason, len, "%s: the PID needs Kp, Ki, Kd > 0 and Kd Kp > Ki (17)", rrr_strerror(e));
        return 1;
    }
    if (m && gains_words_pd(&c->pd, m, cfg, why, sizeof why))
        snprintf(reason, len, "%s: %s", rrr_strerror(e), why);
    else
        snprintf(reason, len,
                 "%s: the PD needs Kp, Kd > 0, each joint damped at least %.2f, "
                 "(Kd + D_s) / (2 sqrt(Kp r^2 Jm)), and its ringing within the estimate's reach",
                 rrr_strerror(e), rr_to_double(RRR_PD_ZETA_MIN));
    return 1;
}
