/* sim_csv.c - rrr-sim's CSV output, also written by the bench plant (sim_csv.h). */
#include "sim_csv.h"



void csv_header(csv_t *c)
{
    fprintf(c->f, "t,theta1,theta2,theta3,beta1,beta2,beta3,x,y,phi,u1,u2,u3");
    if (c->closed_loop)
        fprintf(c->f, ",beta1_hat,beta2_hat,beta3_hat,x_hat,y_hat,phi_hat,theta1_d,theta2_d,theta3_d,"
                      "x_d,y_d,phi_d,mode,fault,compute_ns");
    fprintf(c->f, "\n");
}

void csv_row(void *user, const scenario_row_t *r)
{
    csv_t *c = user;
    if (r->t + 1e-9 < c->next)
        return;
    c->next += c->every;
    fprintf(c->f, "%.6f", r->t);
    for (int k = 0; k < 9; k++)
        fprintf(c->f, ",%.15g", r->q[k]);
    for (int k = 0; k < 3; k++)
        fprintf(c->f, ",%.10g", r->u[k]);
    if (c->closed_loop) {
        const rrr_telemetry_frame_t *f = r->frame;
        for (int k = 0; k < 6; k++)
            fprintf(c->f, ",%.10g", rr_to_double(f->yhat[k]));
        for (int k = 0; k < 3; k++)
            fprintf(c->f, ",%.10g", rr_to_double(f->theta_d[k]));
        for (int k = 0; k < 3; k++)
            fprintf(c->f, ",%.10g", rr_to_double(f->x_d[k]));
        fprintf(c->f, ",%u,%u,%u", f->mode, f->fault, f->compute_ns);
    }
    fprintf(c->f, "\n");
}


