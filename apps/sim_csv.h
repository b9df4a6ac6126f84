/* sim_csv.h - rrr-sim's CSV output (also written by the bench plant). */
#ifndef RRR_SIM_CSV_H
#define RRR_SIM_CSV_H

#include <stdio.h>

#include "scenario.h"

typedef struct {
    FILE *f;
    double every, next;
    int closed_loop;
} csv_t;

void csv_header(csv_t *c);
/* One row when the row interval has passed (user: csv_t *). */
void csv_row(void *user, const scenario_row_t *r);

#endif
