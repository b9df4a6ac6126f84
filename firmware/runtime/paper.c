/* paper.c - the paper's two scenarios, defined once (paper.h). */
#include "runtime/paper.h"

#include "runtime/runtime.h"

void rrr_paper_scenario(int pid, rrr_paper_scenario_t *s)
{
    static const double err0[RRR_NY] = {0.02, -0.02, 0.02, 0.005, -0.005, 0.02};
    for (int k = 0; k < RRR_NY; k++)
        s->est_init_error[k] = err0[k];
    rrr_traj_spec_t *t = &s->traj;
    t->kind = RRR_TRAJ_HOLD;
    for (int i = 0; i < RRR_NLEG; i++)
        t->x0[i] = t->x1[i] = RR(0.0);
    t->T = t->centre[0] = t->centre[1] = t->radius = t->omega = t->phase = t->phi = RR(0.0);
    if (pid) {
        s->x0[0] = 0.40, s->x0[1] = 0.38, s->x0[2] = 0.02;
        s->law = RRR_LAW_PID;
        s->duration = 5.0;
        s->metrics_from = 1.0;
        t->kind = RRR_TRAJ_CIRCLE;
        t->centre[0] = RR(0.30);
        t->centre[1] = RR(0.40);
        t->radius = RR(0.12);
        t->omega = RR(1.5707963267948966); /* pi/2 rad/s, counter-clockwise */
    } else {
        s->x0[0] = 0.36, s->x0[1] = 0.38, s->x0[2] = 0.2;
        s->law = RRR_LAW_PD;
        s->duration = 3.0;
        s->metrics_from = 0.0;
        t->x1[0] = RR(0.45);
        t->x1[1] = RR(0.51);
        t->x1[2] = RR(0.0);
    }
}
