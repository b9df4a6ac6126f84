/* homing_path.c - the start's assemblies and homing's path through them (homing_path.h). */
#include "runtime/homing_path.h"

#include <stddef.h>

#include "robot/kinematics.h"

#define PI RR(3.14159265358979323846)
#define SAME_POS RR(1e-3) /* [m] two solutions this close are one ... */
#define SAME_PHI RR(1e-2) /* [rad] ... (and the path's end is where step 4 put the platform) */

void rrr_homing_trace_start(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG])
{
    for (int k = 0; k < RRR_HOMING_TRACE; k++) /* every sample written before any is read */
        for (int i = 0; i < RRR_NLEG; i++)
            tr->theta[k][i] = RR(0.0);
    tr->n = 0;
    rrr_homing_trace_add(tr, theta, 1);
}

/* How far sample p lies off the chord from a to b [rad, the largest joint's]: the chord's point
 * at p's share of the way along its longest joint. */
static real_t off_chord(const real_t a[RRR_NLEG], const real_t p[RRR_NLEG], const real_t b[RRR_NLEG])
{
    int j = 0;
    for (int i = 1; i < RRR_NLEG; i++)
        if (rr_fabs(rr_sub(b[i], a[i])) > rr_fabs(rr_sub(b[j], a[j])))
            j = i;
    const real_t len = rr_sub(b[j], a[j]);
    real_t t = rr_fabs(len) > RR(0.0) ? rr_div(rr_sub(p[j], a[j]), len) : RR(0.0);
    t = rr_min(RR(1.0), rr_max(RR(0.0), t));
    real_t off = RR(0.0);
    for (int i = 0; i < RRR_NLEG; i++)
        off = rr_max(off, rr_fabs(rr_sub(p[i], rr_add(a[i], rr_mul(t, rr_sub(b[i], a[i]))))));
    return off;
}

void rrr_homing_trace_add(rrr_homing_trace_t *tr, const real_t theta[RRR_NLEG], int force)
{
    if (tr->n < 0 || tr->n > RRR_HOMING_TRACE)
        tr->n = 0;             /* not a state trace_start leaves (make prove draws any) */
    if (!force && tr->n > 0) { /* a sample each RRR_HOMING_TRACE_STEP a joint moves */
        real_t most = RR(0.0);
        for (int i = 0; i < RRR_NLEG; i++)
            most = rr_max(most, rr_fabs(rr_sub(theta[i], tr->theta[tr->n - 1][i])));
        if (most < RRR_HOMING_TRACE_STEP)
            return;
    }
    if (tr->n == RRR_HOMING_TRACE) {
        /* full: the sample nearest the chord of its neighbours goes (a straight run's before a
         * corner's), never the first or the last */
        int drop = 1;
        real_t least = RR(0.0);
        for (int k = 1; k < RRR_HOMING_TRACE - 1; k++) {
            const real_t off = off_chord(tr->theta[k - 1], tr->theta[k], tr->theta[k + 1]);
            if (k == 1 || off < least)
                least = off, drop = k;
        }
        for (int k = drop; k < RRR_HOMING_TRACE - 1; k++)
            for (int i = 0; i < RRR_NLEG; i++)
                tr->theta[k][i] = tr->theta[k + 1][i];
        tr->n = RRR_HOMING_TRACE - 1;
    }
    for (int i = 0; i < RRR_NLEG; i++)
        tr->theta[tr->n][i] = theta[i];
    tr->n++;
}

void rrr_homing_path_start(rrr_homing_path_t *pc)
{
    pc->phase = pc->k = pc->nstart = pc->cand = pc->seg = 0;
    pc->s = RR(0.0);
    pc->measure = RR(1.0);
    for (int k = 0; k < RRR_NY; k++) {
        pc->y[k] = RR(0.0);
        for (int c = 0; c < RRR_HOMING_STARTS; c++)
            pc->start[c][k] = RR(0.0);
    }
    for (int i = 0; i < RRR_NLEG; i++)
        pc->elbow[i][0] = pc->elbow[i][1] = RR(0.0);
    pc->have[0] = pc->have[1] = 0;
    pc->fprev[0] = pc->fprev[1] = RR(0.0);
}

static void referenced(const rrr_homing_trace_t *tr, int k, const real_t offset[RRR_NLEG], real_t th[RRR_NLEG])
{
    for (int i = 0; i < RRR_NLEG; i++)
        th[i] = rr_add(tr->theta[k][i], offset[i]);
}

static int same(const real_t a[RRR_NY], const real_t b[RRR_NY])
{
    return rr_fabs(rr_sub(a[3], b[3])) <= SAME_POS && rr_fabs(rr_sub(a[4], b[4])) <= SAME_POS &&
           rr_fabs(rr_wrap_angle(rr_sub(a[5], b[5]))) <= SAME_PHI;
}

/* A zero of the sweep near guess y: refined, and kept when it is in the working mode. */
static rrr_err_t refine(rrr_homing_path_t *pc, const rrr_model_t *m, const real_t th[RRR_NLEG], real_t y[RRR_NY])
{
    const rrr_err_t err = rrr_kin_fk(m, th, y, RR(1e-5), 30);
    if (err == RRR_E_ASSEMBLY || err == RRR_E_BRANCH)
        return RRR_OK; /* another assembly or working mode: not where the robot is */
    if (err != RRR_OK)
        return RRR_E_HOME_PATH; /* near a singularity, or unsettled: which one, no one can tell */
    for (int c = 0; c < pc->nstart; c++)
        if (same(pc->start[c], y))
            return RRR_OK;
    if (pc->nstart == RRR_HOMING_STARTS)
        return RRR_E_HOME_PATH;
    for (int k = 0; k < RRR_NY; k++)
        pc->start[pc->nstart][k] = y[k];
    pc->nstart++;
    return RRR_OK;
}

/* The zero near orientation phi on branch b (a guess there), refined. */
static rrr_err_t zero_at(rrr_homing_path_t *pc, const rrr_model_t *m, const real_t th[RRR_NLEG], real_t phi, int b)
{
    real_t f, y[RRR_NY] = {RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0), RR(0.0)};
    if (!rrr_kin_fk_residual(m, th, pc->elbow, phi, b ? 1 : -1, &f, y))
        return RRR_E_HOME_PATH; /* (the sample met the branch a moment ago: no guess, no vouching) */
    return refine(pc, m, th, y);
}

/* Orientations k of the sweep at the start th: a zero of leg 3's residual between two samples of
 * a branch, or between the two branches where they join (the circles touch between a sample
 * where they meet and one where they do not: the residuals' signs there differ). */
static rrr_err_t sweep(rrr_homing_path_t *pc, const rrr_model_t *m, const real_t th[RRR_NLEG])
{
    const real_t dphi = rr_div(rr_mul(RR(2.0), PI), rr_from_int(RRR_HOMING_SWEEP));
    const int end = pc->k + RRR_HOMING_SWEEP_TICK;
    for (; pc->k <= RRR_HOMING_SWEEP && pc->k < end; pc->k++) {
        const real_t phi = rr_sub(rr_mul(rr_from_int(pc->k), dphi), PI);
        real_t f[2] = {RR(0.0), RR(0.0)};
        int ok[2];
        for (int b = 0; b < 2; b++)
            ok[b] = rrr_kin_fk_residual(m, th, pc->elbow, phi, b ? 1 : -1, &f[b], NULL);
        rrr_err_t err = RRR_OK;
        /* a zero on either branch (both in one step of the sweep: each its own) */
        for (int b = 0; b < 2 && err == RRR_OK; b++)
            if (ok[b] && pc->have[b] && (f[b] < RR(0.0)) != (pc->fprev[b] < RR(0.0)))
                err = zero_at(pc, m, th, phi, b);
        if (err == RRR_OK && ok[0] != pc->have[0] && pc->k > 0) { /* the branches join here */
            const real_t *fv = ok[0] ? f : pc->fprev;
            if ((fv[0] < RR(0.0)) != (fv[1] < RR(0.0))) /* from the sample where they met */
                err = zero_at(pc, m, th, ok[0] ? phi : rr_sub(phi, dphi), 0);
        }
        if (err != RRR_OK)
            return err;
        for (int b = 0; b < 2; b++)
            pc->have[b] = ok[b], pc->fprev[b] = f[b];
    }
    return RRR_OK;
}

rrr_err_t rrr_homing_path_update(rrr_homing_path_t *pc, const rrr_homing_trace_t *tr, const rrr_model_t *m,
                                 const real_t offset[RRR_NLEG], const real_t y_end[RRR_NY])
{
    if (tr->n < 1 || tr->n > RRR_HOMING_TRACE || pc->nstart < 0 || pc->nstart > RRR_HOMING_STARTS || pc->k < 0 ||
        pc->k > RRR_HOMING_SWEEP + 1)
        return RRR_E_STATE; /* not a state trace_start and path_start leave (make prove draws any) */
    real_t a[RRR_NLEG];
    if (pc->phase == 0) {
        referenced(tr, 0, offset, a);
        if (pc->k == 0)
            rrr_kin_elbows(m, a, pc->elbow);
        const rrr_err_t err = sweep(pc, m, a);
        if (err != RRR_OK)
            return err;
        if (pc->k <= RRR_HOMING_SWEEP)
            return RRR_E__COUNT;
        if (pc->nstart == 0)
            return RRR_E_HOME_PATH; /* the start does not assemble in the working mode */
        pc->phase = 1;
        pc->cand = pc->seg = 0;
        pc->s = RR(0.0);
        for (int k = 0; k < RRR_NY; k++)
            pc->y[k] = pc->start[0][k];
        return RRR_E__COUNT;
    }
    if (pc->phase != 1)
        return pc->phase == 2 ? RRR_OK : RRR_E_STATE;
    if (pc->cand < 0 || pc->cand >= pc->nstart || pc->seg < 0 || pc->seg >= tr->n)
        return RRR_E_STATE;
    if (pc->seg < tr->n - 1) {
        /* RRR_HOMING_FOLLOW_TICK of joint motion a tick, from fraction s of segment seg on, over
         * as many segments as that takes (and RRR_HOMING_FOLLOW_STEPS steps at most) */
        real_t budget = RRR_HOMING_FOLLOW_TICK;
        for (int steps = 0; steps < RRR_HOMING_FOLLOW_STEPS && budget > RR(0.0) && pc->seg < tr->n - 1; steps++) {
            real_t b[RRR_NLEG], from[RRR_NLEG], to[RRR_NLEG], span = RR(0.0);
            referenced(tr, pc->seg, offset, a);
            referenced(tr, pc->seg + 1, offset, b);
            for (int i = 0; i < RRR_NLEG; i++)
                span = rr_max(span, rr_fabs(rr_sub(b[i], a[i])));
            const real_t left = rr_mul(rr_sub(RR(1.0), pc->s), span); /* of this segment */
            const real_t s1 = left > budget ? rr_min(RR(1.0), rr_add(pc->s, rr_div(budget, span))) : RR(1.0);
            budget = left > budget ? RR(0.0) : rr_sub(budget, left);
            for (int i = 0; i < RRR_NLEG; i++) {
                const real_t d = rr_sub(b[i], a[i]);
                from[i] = rr_add(a[i], rr_mul(pc->s, d));
                to[i] = s1 < RR(1.0) ? rr_add(a[i], rr_mul(s1, d)) : b[i];
            }
            rrr_kin_eval_t ev;
            if (rrr_kin_follow_clear(m, from, to, pc->y, 1, RRR_HOMING_SING_MIN) != RRR_OK ||
                rrr_kin_eval(m, to, pc->y, &ev) != RRR_OK) {
                pc->measure = RR(0.0);
                return RRR_E_HOME_PATH;
            }
            pc->measure = rr_min(pc->measure, ev.sing_phiy);
            pc->s = s1;
            if (!(s1 < RR(1.0)))
                pc->seg++, pc->s = RR(0.0);
        }
        return RRR_E__COUNT;
    }
    if (!same(pc->y, y_end))
        return RRR_E_HOME_PATH; /* this start comes out on another branch than the corner's */
    pc->cand++;
    if (pc->cand >= pc->nstart || pc->cand >= RRR_HOMING_STARTS) {
        pc->phase = 2;
        return RRR_OK;
    }
    pc->seg = 0;
    pc->s = RR(0.0);
    for (int k = 0; k < RRR_NY; k++)
        pc->y[k] = pc->start[pc->cand][k];
    return RRR_E__COUNT;
}
